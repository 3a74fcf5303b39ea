#include "demo/dataset.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/image.h"
#include "demo/backdrop.h"
#include "demo/sheep.h"
#include "render/composite.h"
#include "render/orbit.h"
#include "render/render.h"
#include "veggie/catalog.h"
#include "world/world.h"

enum { DEFAULT_TRAIN = 48, DEFAULT_TEST = 8, DEFAULT_SIZE = 160, DEFAULT_SPP = 16, DEFAULT_DETAIL = 16 };
enum { DEFAULT_POINTS = 8000 };
static const float DEFAULT_FOV_DEG = 40.0f;
static const float CAMERA_DISTANCE = 3.4f;    /* from the sheep's centre; it is ~1.7 long */
static const float LOWEST_ELEVATION = -0.15f; /* sin of the lowest camera elevation: a little below */
static const float TEST_ELEVATION_DEG = 25.0f;
/* The backdrop (backdrop.h): a wall 2.5 camera distances out with cells of ~0.4 units, a floor
 * under the hooves out past the cameras with cells of 0.15 units: both ~10-15 px in a 256 px view. */
static const float BACKDROP_RADIUS = 8.5f, BACKDROP_FLOOR_HALF = 4.5f;
enum { BACKDROP_RINGS = 64, BACKDROP_FLOOR_CELLS = 60, BACKDROP_BOXES = 9, BACKDROP_SEED = 2027 };

static void resolve(vw_demo_dataset_options *o, const vw_demo_dataset_options *in) {
    memset(o, 0, sizeof *o);
    if (in) *o = *in;
    if (o->n_train <= 0) o->n_train = DEFAULT_TRAIN;
    if (o->n_test <= 0) o->n_test = DEFAULT_TEST;
    if (o->size <= 0) o->size = DEFAULT_SIZE;
    if (o->spp <= 0) o->spp = DEFAULT_SPP;
    if (o->detail <= 0) o->detail = DEFAULT_DETAIL;
    if (o->fov_deg <= 0) o->fov_deg = DEFAULT_FOV_DEG;
    if (o->n_points == 0) o->n_points = DEFAULT_POINTS;
}

static vw_status add_backdrop(vw_catalog *c, vw_world *w, vw_error *err) {
    vw_vegetable *v = &c->items[1];
    snprintf(v->name, sizeof v->name, "backdrop");
    const vw_demo_backdrop b = {.radius = BACKDROP_RADIUS,
                                .rings = BACKDROP_RINGS,
                                .floor_y = -0.5f * c->items[0].extents[1], /* the sheep is centred */
                                .floor_half = BACKDROP_FLOOR_HALF,
                                .floor_cells = BACKDROP_FLOOR_CELLS,
                                .n_boxes = BACKDROP_BOXES,
                                .box_near = 1.3f, /* clear of the sheep (half length ~0.8) */
                                .box_far = 2.2f,  /* and of the cameras (3.4 out) */
                                .box_size = 0.45f,
                                .seed = BACKDROP_SEED};
    vw_status s = vw_demo_backdrop_mesh(&v->mesh, &b, err);
    if (s == VW_OK) s = vw_vegetable_finish(v, 0, err);
    if (s != VW_OK) return s;
    c->n = w->n = 2;
    vw_instance *in = &w->inst[1];
    in->rot[0] = in->rot[4] = in->rot[8] = 1.0f;
    in->scale[0] = in->scale[1] = in->scale[2] = 1.0f;
    in->veggie = 1;
    return VW_OK;
}

/* A catalog holding the sheep (and the backdrop when asked) and a world with one instance of each
 * at the origin. */
static vw_status make_world(vw_catalog *c, vw_world *w, int detail, int backdrop, vw_error *err) {
    memset(c, 0, sizeof *c);
    memset(w, 0, sizeof *w);
    c->items = calloc(2, sizeof *c->items);
    w->inst = calloc(2, sizeof *w->inst);
    if (!c->items || !w->inst) return vw_error_set(err, VW_ERR_NOMEM, "demo", "cannot allocate the sheep");
    c->n = 1;
    vw_vegetable *v = &c->items[0];
    snprintf(v->name, sizeof v->name, "sheep");
    vw_status s = vw_demo_sheep_mesh(&v->mesh, detail, err);
    if (s == VW_OK) s = vw_demo_sheep_mesh(&v->mesh_low, detail / 2, err);
    if (s == VW_OK) s = vw_vegetable_finish(v, 1, err);
    if (s != VW_OK) return s;
    w->n = 1;
    w->catalog = c;
    vw_instance *in = &w->inst[0];
    in->rot[0] = in->rot[4] = in->rot[8] = 1.0f;
    in->scale[0] = in->scale[1] = in->scale[2] = 1.0f;
    if (backdrop && (s = add_backdrop(c, w, err)) != VW_OK) return s;
    vw_world_update_bounds(w);
    return VW_OK;
}

/* Camera i of n on a Fibonacci spiral over the band of heights [LOWEST_ELEVATION, 1). */
static void spiral_eye(float eye[3], int i, int n) {
    const float golden = (float)M_PI * (3.0f - sqrtf(5.0f));
    float h = LOWEST_ELEVATION + (0.95f - LOWEST_ELEVATION) * ((float)i + 0.5f) / (float)n;
    float r = sqrtf(1.0f - h * h), a = golden * (float)i;
    eye[0] = CAMERA_DISTANCE * r * cosf(a);
    eye[1] = CAMERA_DISTANCE * h;
    eye[2] = CAMERA_DISTANCE * r * sinf(a);
}

static void ring_eye(float eye[3], int i, int n) {
    float e = TEST_ELEVATION_DEG * (float)M_PI / 180.0f, a = 2.0f * (float)M_PI * ((float)i + 0.25f) / (float)n;
    eye[0] = CAMERA_DISTANCE * cosf(e) * cosf(a);
    eye[1] = CAMERA_DISTANCE * sinf(e);
    eye[2] = CAMERA_DISTANCE * cosf(e) * sinf(a);
}

/* transforms.json's camera-to-world in OpenGL axes from our world-to-camera in OpenCV axes:
 * c2w = [R^T | -R^T t], then the camera's y and z axes negated. */
static cJSON *c2w_json(const vw_camera *cam) {
    double m[16] = {0};
    for (int r = 0; r < 3; r++) {
        double centre = 0;
        for (int k = 0; k < 3; k++)
            centre -= cam->R[3 * k + r] * cam->t[k];
        m[4 * r + 0] = cam->R[0 + r];
        m[4 * r + 1] = -cam->R[3 + r];
        m[4 * r + 2] = -cam->R[6 + r];
        m[4 * r + 3] = centre;
    }
    m[15] = 1;
    cJSON *rows = cJSON_CreateArray();
    for (int r = 0; r < 4; r++)
        cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(m + 4 * r, 4));
    return rows;
}

/* The "structure from motion" points a real capture would come with: n points spread over the
 * sheep's surface by area, with the colour under each, so training starts on the subject. */
static vw_status write_points(const char *dir, const vw_mesh *m, int n, vw_error *err) {
    char path[VW_PATH_MAX];
    vw_status s = vw_path_join(path, sizeof path, dir, "points3D.ply", err);
    if (s != VW_OK) return s;
    double total = vw_mesh_area(m);
    vw_atomic_file f;
    s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    fprintf(f.fp,
            "ply\nformat binary_little_endian 1.0\ncomment the demo sheep's surface (Veggie World)\n"
            "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
            n);
    uint32_t state = 12345u;
    double acc = 0, next = 0;
    int written = 0;
    for (int t = 0; t < m->n_triangles && written < n; t++) {
        const uint32_t *ix = m->indices + 3 * t;
        const float *a = m->positions + 3 * ix[0], *b = m->positions + 3 * ix[1], *c = m->positions + 3 * ix[2];
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        float cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
              cz = e1[0] * e2[1] - e1[1] * e2[0];
        acc += 0.5 * sqrt((double)cx * cx + (double)cy * cy + (double)cz * cz) / total * n;
        for (; next < acc && written < n; next += 1.0, written++) {
            /* a uniform point in the triangle from two hashed numbers */
            state = state * 1664525u + 1013904223u;
            float u = (float)(state >> 8) / 16777216.0f;
            state = state * 1664525u + 1013904223u;
            float v = (float)(state >> 8) / 16777216.0f;
            if (u + v > 1) u = 1 - u, v = 1 - v;
            float w = 1 - u - v, rec[3];
            unsigned char rgb[3];
            for (int k = 0; k < 3; k++) {
                rec[k] = w * a[k] + u * b[k] + v * c[k];
                rgb[k] = (unsigned char)(w * m->colors[3 * ix[0] + k] + u * m->colors[3 * ix[1] + k] +
                                         v * m->colors[3 * ix[2] + k] + 0.5f);
            }
            fwrite(rec, sizeof rec, 1, f.fp);
            fwrite(rgb, sizeof rgb, 1, f.fp);
        }
    }
    if (written < n) { /* rounding left a few: repeat the first vertex (keeps the header's count true) */
        float rec[3] = {m->positions[0], m->positions[1], m->positions[2]};
        for (; written < n; written++) {
            fwrite(rec, sizeof rec, 1, f.fp);
            fwrite(m->colors, 3, 1, f.fp);
        }
    }
    return vw_atomic_commit(&f, err);
}

typedef struct split_spec {
    const char *name; /* "train" or "test" */
    int n;
    void (*eye)(float eye[3], int i, int n);
} split_spec;

static vw_status render_split(const char *dir, const split_spec *sp, const vw_demo_dataset_options *o, vw_renderer *r,
                              vw_pool *pool, vw_progress *prog, long *done, vw_error *err) {
    char sub[VW_PATH_MAX], json_path[VW_PATH_MAX], json_name[64];
    snprintf(json_name, sizeof json_name, "transforms_%s.json", sp->name);
    vw_status s = vw_path_join(sub, sizeof sub, dir, sp->name, err);
    if (s == VW_OK) s = vw_path_join(json_path, sizeof json_path, dir, json_name, err);
    if (s == VW_OK) s = vw_mkdir_p(sub, err);
    if (s != VW_OK) return s;
    int px = o->size * o->size;
    uint8_t *rgb = malloc((size_t)px * 3), *rgba = malloc((size_t)px * 4);
    float *cov = malloc((size_t)px * sizeof(float));
    cJSON *root = cJSON_CreateObject(), *frames = cJSON_AddArrayToObject(root, "frames");
    if (!rgb || !rgba || !cov || !root) s = vw_error_set(err, VW_ERR_NOMEM, dir, "cannot allocate frames");
    double fov = o->fov_deg * M_PI / 180.0;
    cJSON_AddNumberToObject(root, "camera_angle_x", fov);
    if (o->n_points > 0) cJSON_AddStringToObject(root, "ply_file_path", "points3D.ply");
    const float target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    vw_render_options ro = {.spp = o->spp, .up = {0, 1, 0}, .seed = 7, .transparent = 1};
    if (o->backdrop) /* inside a closed room every shadow and AO ray would be blocked */
        ro.transparent = 0, ro.no_shadows = 1, ro.ao_samples = -1, ro.sun_intensity = 0.9f, ro.sky_intensity = 0.6f;
    for (int i = 0; s == VW_OK && i < sp->n; i++) {
        float eye[3];
        sp->eye(eye, i, sp->n);
        vw_camera cam;
        vw_camera_look_at(&cam, eye, target, up, o->fov_deg, o->size, o->size);
        s = vw_render_view(rgb, cov, NULL, r, &cam, &ro, pool, NULL, err);
        if (s != VW_OK) break;
        vw_render_to_rgba(rgba, rgb, cov, px);
        char name[64], png[64], path[VW_PATH_MAX];
        snprintf(name, sizeof name, "./%s/r_%d", sp->name, i);
        snprintf(png, sizeof png, "r_%d.png", i);
        s = vw_path_join(path, sizeof path, sub, png, err);
        if (s == VW_OK)
            s = o->backdrop ? vw_png_write_u8(path, rgb, o->size, o->size, 3, err)
                            : vw_png_write_u8(path, rgba, o->size, o->size, 4, err);
        cJSON *f = cJSON_CreateObject();
        cJSON_AddStringToObject(f, "file_path", name);
        cJSON_AddItemToObject(f, "transform_matrix", c2w_json(&cam));
        cJSON_AddItemToArray(frames, f);
        vw_progress_update(prog, ++*done, sp->name);
    }
    if (s == VW_OK) {
        char *text = cJSON_Print(root);
        s = text ? vw_write_file(json_path, text, strlen(text), err) : vw_error_set(err, VW_ERR_NOMEM, dir, "json");
        free(text);
    }
    cJSON_Delete(root);
    free(rgb);
    free(rgba);
    free(cov);
    return s;
}

vw_status vw_demo_make_dataset(const char *dir, const vw_demo_dataset_options *opt, vw_pool *pool, vw_error *err) {
    vw_demo_dataset_options o;
    resolve(&o, opt);
    vw_status s = vw_mkdir_p(dir, err);
    if (s != VW_OK) return s;
    vw_catalog c;
    vw_world w;
    vw_renderer *r = NULL;
    s = make_world(&c, &w, o.detail, o.backdrop, err);
    if (s == VW_OK) s = vw_renderer_new(&r, &w, err);
    vw_progress prog;
    vw_progress_begin(&prog, o.progress, "scene", o.n_train + o.n_test, "views");
    long done = 0;
    const split_spec splits[2] = {{"train", o.n_train, spiral_eye}, {"test", o.n_test, ring_eye}};
    if (s == VW_OK && o.n_points > 0) s = write_points(dir, &c.items[0].mesh, o.n_points, err);
    for (int k = 0; s == VW_OK && k < 2; k++)
        s = render_split(dir, &splits[k], &o, r, pool, &prog, &done, err);
    if (s == VW_OK) vw_progress_end(&prog, NULL);
    vw_renderer_free(r);
    vw_world_free(&w);
    vw_catalog_free(&c);
    return s;
}
