/* capture_scene.c: the generated phone capture (capture_scene.h). */
#include "demo/capture_scene.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/image.h"
#include "demo/sheep.h"
#include "render/orbit.h"
#include "render/render.h"
#include "veggie/catalog.h"
#include "world/world.h"

enum { DEFAULT_VIEWS = 36, DEFAULT_SIZE = 160, DEFAULT_SPP = 16, DEFAULT_DETAIL = 12 };
enum { FLOOR_TILES = 12 }; /* checker squares along a side */
static const float DEFAULT_ARC_DEG = 180.0f;
static const float DEFAULT_ELEV_LO = 20.0f, DEFAULT_ELEV_HI = 50.0f;
static const float DEFAULT_FLOOR_HALF = 2.5f;
static const float FLOOR_THICKNESS = 0.08f;
static const float CAMERA_DISTANCE = 3.4f; /* from the sheep's centre, as the demo's */
static const float FOV_DEG = 50.0f;        /* vertical, of the portrait frames (a phone's ~26 mm lens) */
static const uint8_t TILE_A[3] = {196, 170, 128}, TILE_B[3] = {120, 88, 60}; /* light and dark wood */

static void resolve(vw_capture_options *o, const vw_capture_options *in) {
    memset(o, 0, sizeof *o);
    if (in) *o = *in;
    if (o->n_views <= 0) o->n_views = DEFAULT_VIEWS;
    if (o->size <= 0) o->size = DEFAULT_SIZE;
    if (o->arc_deg <= 0) o->arc_deg = DEFAULT_ARC_DEG;
    if (o->elevation_lo == 0 && o->elevation_hi == 0)
        o->elevation_lo = DEFAULT_ELEV_LO, o->elevation_hi = DEFAULT_ELEV_HI;
    if (o->floor_half <= 0) o->floor_half = DEFAULT_FLOOR_HALF;
    if (o->spp <= 0) o->spp = DEFAULT_SPP;
    if (o->detail <= 0) o->detail = DEFAULT_DETAIL;
}

/* One axis-aligned quad (4 own vertices, so it has its own colour and normal): corners c0..c3
 * counter-clockwise seen from the side n points to. */
static void put_quad(vw_mesh *m, int *nv, int *nt, const float c[4][3], const float n[3], const uint8_t rgb[3]) {
    int v0 = *nv;
    for (int k = 0; k < 4; k++) {
        memcpy(m->positions + 3 * (v0 + k), c[k], 3 * sizeof(float));
        memcpy(m->normals + 3 * (v0 + k), n, 3 * sizeof(float));
        memcpy(m->colors + 3 * (v0 + k), rgb, 3);
    }
    const uint32_t ix[6] = {0, 1, 2, 0, 2, 3};
    for (int k = 0; k < 6; k++)
        m->indices[3 * *nt + k] = (uint32_t)v0 + ix[k];
    *nv += 4, *nt += 2;
}

/* The floor slab: a closed box [-h, h] x [-t, 0] x [-h, h] whose top is a checker board. */
static vw_status floor_mesh(vw_mesh *m, float h, vw_error *err) {
    int quads = FLOOR_TILES * FLOOR_TILES + 5;
    vw_status s = vw_mesh_alloc(m, 4 * quads, 2 * quads, err);
    if (s != VW_OK) return s;
    int nv = 0, nt = 0;
    float step = 2 * h / FLOOR_TILES, t = FLOOR_THICKNESS;
    for (int i = 0; i < FLOOR_TILES; i++)
        for (int j = 0; j < FLOOR_TILES; j++) {
            float x0 = -h + i * step, z0 = -h + j * step, x1 = x0 + step, z1 = z0 + step;
            const float c[4][3] = {{x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, {x0, 0, z0}}, n[3] = {0, 1, 0};
            put_quad(m, &nv, &nt, c, n, (i + j) % 2 ? TILE_A : TILE_B);
        }
    const float sides[5][4][3] = {
        {{-h, -t, -h}, {h, -t, -h}, {h, -t, h}, {-h, -t, h}}, /* bottom, facing -y */
        {{-h, -t, h}, {h, -t, h}, {h, 0, h}, {-h, 0, h}},     /* +z */
        {{h, -t, -h}, {-h, -t, -h}, {-h, 0, -h}, {h, 0, -h}}, /* -z */
        {{h, -t, h}, {h, -t, -h}, {h, 0, -h}, {h, 0, h}},     /* +x */
        {{-h, -t, -h}, {-h, -t, h}, {-h, 0, h}, {-h, 0, -h}}, /* -x */
    };
    const float normals[5][3] = {{0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}};
    for (int k = 0; k < 5; k++)
        put_quad(m, &nv, &nt, sides[k], normals[k], TILE_B);
    return VW_OK;
}

/* A two-item catalog (sheep, floor) and a world with the sheep's box centred at the origin and
 * the floor's top under its lowest point. */
static vw_status make_world(vw_catalog *c, vw_world *w, const vw_capture_options *o, vw_error *err) {
    memset(c, 0, sizeof *c);
    memset(w, 0, sizeof *w);
    c->items = calloc(2, sizeof *c->items);
    w->inst = calloc(2, sizeof *w->inst);
    if (!c->items || !w->inst) return vw_error_set(err, VW_ERR_NOMEM, "capture", "cannot allocate the scene");
    c->n = 2;
    snprintf(c->items[0].name, sizeof c->items[0].name, "sheep");
    snprintf(c->items[1].name, sizeof c->items[1].name, "floor");
    vw_status s = vw_demo_sheep_mesh(&c->items[0].mesh, o->detail, err);
    if (s == VW_OK) s = vw_vegetable_finish(&c->items[0], 0, err);
    if (s == VW_OK) s = floor_mesh(&c->items[1].mesh, o->floor_half, err);
    if (s == VW_OK) s = vw_vegetable_finish(&c->items[1], 0, err);
    if (s != VW_OK) return s;
    w->n = 2;
    w->catalog = c;
    for (int k = 0; k < 2; k++) {
        vw_instance *in = &w->inst[k];
        in->rot[0] = in->rot[4] = in->rot[8] = 1.0f;
        in->scale[0] = in->scale[1] = in->scale[2] = 1.0f;
        in->veggie = k;
    }
    /* vw_vegetable_finish centred both boxes: the floor's centre goes half its thickness under
     * the sheep's lowest point. */
    w->inst[1].pos[1] = -0.5f * c->items[0].extents[1] - 0.5f * FLOOR_THICKNESS;
    vw_world_update_bounds(w);
    return VW_OK;
}

void vw_capture_subject_box(float lo[3], float hi[3], int detail) {
    vw_vegetable v;
    vw_error err;
    memset(&v, 0, sizeof v);
    memset(lo, 0, 3 * sizeof *lo), memset(hi, 0, 3 * sizeof *hi);
    if (vw_demo_sheep_mesh(&v.mesh, detail > 0 ? detail : DEFAULT_DETAIL, &err) == VW_OK &&
        vw_vegetable_finish(&v, 0, &err) == VW_OK)
        for (int a = 0; a < 3; a++)
            lo[a] = -0.5f * v.extents[a], hi[a] = 0.5f * v.extents[a];
    vw_mesh_free(&v.mesh);
    vw_mesh_free(&v.mesh_low);
}

/* Camera i of n: azimuth over the arc, elevation cycling through three heights, portrait for even
 * i and landscape for odd i. */
static void capture_camera(vw_camera *cam, int i, const vw_capture_options *o) {
    float t = o->n_views > 1 ? (float)i / (float)(o->n_views - 1) : 0.5f;
    float az = (float)M_PI / 180.0f * (-0.5f * o->arc_deg + o->arc_deg * t);
    float el = (float)M_PI / 180.0f * (o->elevation_lo + (o->elevation_hi - o->elevation_lo) * 0.5f * (float)(i % 3));
    const float target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    float eye[3] = {CAMERA_DISTANCE * cosf(el) * sinf(az), CAMERA_DISTANCE * sinf(el),
                    CAMERA_DISTANCE * cosf(el) * cosf(az)};
    int lo = o->size * 3 / 4, portrait = i % 2 == 0;
    /* The same lens in both orientations: the portrait frame's vertical fov is FOV_DEG. */
    float f = 0.5f * (float)o->size / tanf(0.5f * FOV_DEG * (float)M_PI / 180.0f);
    int w = portrait ? lo : o->size, h = portrait ? o->size : lo;
    float fov_v = 2.0f * atanf(0.5f * (float)h / f) * 180.0f / (float)M_PI;
    vw_camera_look_at(cam, eye, target, up, fov_v, w, h);
}

/* transforms.json's camera-to-world (OpenGL axes) from our world-to-camera (OpenCV axes). */
static cJSON *c2w_json(const vw_camera *cam) {
    cJSON *rows = cJSON_CreateArray();
    for (int r = 0; r < 3; r++) {
        double centre = 0, row[4];
        for (int k = 0; k < 3; k++)
            centre -= cam->R[3 * k + r] * cam->t[k];
        row[0] = cam->R[r], row[1] = -cam->R[3 + r], row[2] = -cam->R[6 + r], row[3] = centre;
        cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(row, 4));
    }
    const double last[4] = {0, 0, 0, 1};
    cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(last, 4));
    return rows;
}

static cJSON *frame_json(const vw_camera *cam, const char *file) {
    cJSON *f = cJSON_CreateObject();
    cJSON_AddStringToObject(f, "file_path", file);
    cJSON_AddNumberToObject(f, "fl_x", cam->fx);
    cJSON_AddNumberToObject(f, "fl_y", cam->fy);
    cJSON_AddNumberToObject(f, "cx", cam->cx);
    cJSON_AddNumberToObject(f, "cy", cam->cy);
    cJSON_AddNumberToObject(f, "w", cam->width);
    cJSON_AddNumberToObject(f, "h", cam->height);
    cJSON_AddItemToObject(f, "transform_matrix", c2w_json(cam));
    return f;
}

static vw_status render_views(cJSON *frames, const char *dir, const vw_capture_options *o, vw_renderer *r,
                              vw_pool *pool, vw_error *err) {
    uint8_t *rgb = malloc((size_t)o->size * o->size * 3);
    if (!rgb) return vw_error_set(err, VW_ERR_NOMEM, dir, "cannot allocate a frame");
    vw_render_options ro = {.spp = o->spp, .up = {0, 1, 0}, .seed = 11};
    vw_progress prog;
    vw_progress_begin(&prog, o->progress, "capture", o->n_views, "views");
    vw_status s = VW_OK;
    for (int i = 0; s == VW_OK && i < o->n_views; i++) {
        vw_camera cam;
        capture_camera(&cam, i, o);
        s = vw_render_view(rgb, NULL, NULL, r, &cam, &ro, pool, NULL, err);
        char name[64], path[VW_PATH_MAX];
        snprintf(name, sizeof name, "images/frame_%03d.png", i);
        if (s == VW_OK) s = vw_path_join(path, sizeof path, dir, name, err);
        if (s == VW_OK) s = vw_png_write_u8(path, rgb, cam.width, cam.height, 3, err);
        cJSON_AddItemToArray(frames, frame_json(&cam, name));
        vw_progress_update(&prog, i + 1, NULL);
    }
    vw_progress_end(&prog, NULL);
    free(rgb);
    return s;
}

vw_status vw_capture_make(const char *dir, const vw_capture_options *opt, vw_pool *pool, vw_error *err) {
    vw_capture_options o;
    resolve(&o, opt);
    char images[VW_PATH_MAX], json[VW_PATH_MAX];
    vw_status s = vw_path_join(images, sizeof images, dir, "images", err);
    if (s == VW_OK) s = vw_path_join(json, sizeof json, dir, "transforms.json", err);
    if (s == VW_OK) s = vw_mkdir_p(images, err);
    if (s != VW_OK) return s;
    vw_catalog c;
    vw_world w;
    vw_renderer *r = NULL;
    s = make_world(&c, &w, &o, err);
    if (s == VW_OK) s = vw_renderer_new(&r, &w, err);
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "camera_model", "OPENCV");
    cJSON *frames = cJSON_AddArrayToObject(root, "frames");
    if (s == VW_OK) s = render_views(frames, dir, &o, r, pool, err);
    if (s == VW_OK) {
        char *text = cJSON_Print(root);
        s = text ? vw_write_file(json, text, strlen(text), err) : vw_error_set(err, VW_ERR_NOMEM, json, "json");
        free(text);
    }
    cJSON_Delete(root);
    vw_renderer_free(r);
    vw_world_free(&w);
    vw_catalog_free(&c);
    return s;
}
