/* colmap.c: a COLMAP sparse model (binary or text) as a vw_scene.
 *
 * The readers (colmap_bin.c, colmap_text.c) give the raw model; here each image becomes a view:
 * its camera's intrinsics (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV; distortion kept
 * in cam.dist for image.c), its pose (COLMAP's world-to-camera in OpenCV axes is ours: R from the
 * quaternion, t as is), and its photo in the workspace's images/ folder. Views are sorted by name
 * and every holdout_every-th one is the test split, so the split does not depend on COLMAP's order.
 */
#include "data/colmap.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/colmap_model.h"
#include "data/scene.h"

/* COLMAP's camera models (src/colmap/sensor/models.h), ids as written in cameras.bin. */
static const vw__colmap_model_info model_table[] = {
    {0, "SIMPLE_PINHOLE", 3, 1},
    {1, "PINHOLE", 4, 1},
    {2, "SIMPLE_RADIAL", 4, 1},
    {3, "RADIAL", 5, 1},
    {4, "OPENCV", 8, 1},
    {5, "OPENCV_FISHEYE", 8, 0},
    {6, "FULL_OPENCV", 12, 0},
    {7, "FOV", 5, 0},
    {8, "SIMPLE_RADIAL_FISHEYE", 4, 0},
    {9, "RADIAL_FISHEYE", 5, 0},
    {10, "THIN_PRISM_FISHEYE", 12, 0},
};
#define N_MODELS ((int)(sizeof model_table / sizeof model_table[0]))

const vw__colmap_model_info *vw__colmap_model_by_id(int id) {
    for (int i = 0; i < N_MODELS; i++)
        if (model_table[i].id == id) return &model_table[i];
    return NULL;
}

const vw__colmap_model_info *vw__colmap_model_by_name(const char *name) {
    for (int i = 0; i < N_MODELS; i++)
        if (strcmp(model_table[i].name, name) == 0) return &model_table[i];
    return NULL;
}

void vw__colmap_model_free(vw__colmap_model *m) {
    for (int i = 0; i < m->n_images; i++)
        free(m->images[i].name);
    free(m->images);
    free(m->cameras);
    free(m->xyz);
    free(m->rgb);
    memset(m, 0, sizeof *m);
}

vw_status vw__colmap_check_camera(const vw__colmap_camera *c, long long width, long long height, const char *where,
                                  vw_error *err) {
    if (!c->model->supported)
        return vw_error_set(err, VW_ERR_UNSUPPORTED, where,
                            "camera model %s is not supported (supported: SIMPLE_PINHOLE, PINHOLE, "
                            "SIMPLE_RADIAL, RADIAL, OPENCV)",
                            c->model->name);
    if (width < 1 || height < 1 || width > VW__COLMAP_MAX_SIDE || height > VW__COLMAP_MAX_SIDE)
        return vw_error_set(err, VW_ERR_VALUE, where, "image size %lldx%lld is out of range 1..%d", width, height,
                            VW__COLMAP_MAX_SIDE);
    for (int k = 0; k < c->model->n_params; k++)
        if (!isfinite(c->params[k]))
            return vw_error_set(err, VW_ERR_VALUE, where, "parameter %d of %s is not finite (%g)", k, c->model->name,
                                c->params[k]);
    /* Every supported model starts with f (or fx, fy) then cx, cy. */
    int n_focal = (c->model->id == 1 || c->model->id == 4) ? 2 : 1;
    for (int k = 0; k < n_focal; k++)
        if (!(c->params[k] > 0))
            return vw_error_set(err, VW_ERR_VALUE, where, "focal length %g is not positive", c->params[k]);
    return VW_OK;
}

vw_status vw__colmap_check_pose(const vw__colmap_image *im, const char *where, vw_error *err) {
    double norm2 = 0;
    for (int k = 0; k < 4; k++) {
        if (!isfinite(im->q[k]))
            return vw_error_set(err, VW_ERR_VALUE, where, "quaternion component %d is not finite (%g)", k, im->q[k]);
        norm2 += im->q[k] * im->q[k];
    }
    for (int k = 0; k < 3; k++)
        if (!isfinite(im->t[k]))
            return vw_error_set(err, VW_ERR_VALUE, where, "translation component %d is not finite (%g)", k, im->t[k]);
    if (!(norm2 > 1e-12)) return vw_error_set(err, VW_ERR_VALUE, where, "quaternion is zero");
    return VW_OK;
}

/* Pinhole intrinsics and OpenCV distortion from a supported COLMAP camera. */
static void camera_intrinsics(vw_camera *cam, const vw__colmap_camera *c) {
    const double *p = c->params;
    cam->width = c->width;
    cam->height = c->height;
    memset(&cam->dist, 0, sizeof cam->dist);
    switch (c->model->id) {
    case 0: /* SIMPLE_PINHOLE: f cx cy */
    case 2: /* SIMPLE_RADIAL: f cx cy k */
    case 3: /* RADIAL: f cx cy k1 k2 */
        cam->fx = cam->fy = p[0];
        cam->cx = p[1];
        cam->cy = p[2];
        if (c->model->id >= 2) cam->dist.k1 = p[3];
        if (c->model->id == 3) cam->dist.k2 = p[4];
        break;
    default: /* PINHOLE: fx fy cx cy; OPENCV: fx fy cx cy k1 k2 p1 p2 */
        cam->fx = p[0];
        cam->fy = p[1];
        cam->cx = p[2];
        cam->cy = p[3];
        if (c->model->id == 4) {
            cam->dist.k1 = p[4];
            cam->dist.k2 = p[5];
            cam->dist.p1 = p[6];
            cam->dist.p2 = p[7];
        }
        break;
    }
    const vw_distortion *d = &cam->dist;
    cam->dist.active = d->k1 != 0 || d->k2 != 0 || d->k3 != 0 || d->p1 != 0 || d->p2 != 0;
}

/* Row-major rotation of the unit quaternion q / |q| (w x y z), as Eigen's toRotationMatrix. */
static void quat_to_matrix(double R[9], const double q_in[4]) {
    double n = sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
    double w = q_in[0] / n, x = q_in[1] / n, y = q_in[2] / n, z = q_in[3] / n;
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}

static int cmp_camera_id(const void *a, const void *b) {
    long long x = ((const vw__colmap_camera *)a)->id, y = ((const vw__colmap_camera *)b)->id;
    return (x > y) - (x < y);
}

static int cmp_view_name(const void *a, const void *b) {
    return strcmp(((const vw_view *)a)->name, ((const vw_view *)b)->name);
}

/* Sorts cameras by id and refuses duplicates, so images can find theirs by binary search. */
static vw_status index_cameras(vw__colmap_model *m, const char *file, vw_error *err) {
    if (m->n_cameras == 0) return VW_OK; /* qsort and bsearch want a non-NULL array */
    qsort(m->cameras, (size_t)m->n_cameras, sizeof *m->cameras, cmp_camera_id);
    for (int i = 1; i < m->n_cameras; i++)
        if (m->cameras[i].id == m->cameras[i - 1].id)
            return vw_error_set(err, VW_ERR_FORMAT, file, "camera id %lld is listed twice", m->cameras[i].id);
    return VW_OK;
}

static const vw__colmap_camera *find_camera(const vw__colmap_model *m, long long id) {
    vw__colmap_camera key;
    if (m->n_cameras == 0) return NULL;
    key.id = id;
    return bsearch(&key, m->cameras, (size_t)m->n_cameras, sizeof *m->cameras, cmp_camera_id);
}

static char *dup_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* The workspace's images/ folder: beside sparse/ (model in sparse/0 or in sparse), or beside the
 * model itself (dense/0 keeps images/ and sparse/ side by side). Empty when none exists.
 * (This and the other lookups below are probes: a path too long to build cannot exist.) */
static void find_images_dir(char *out, size_t size, const char *model_dir) {
    static const char *const candidates[] = {"../images", "../../images", "images"};
    for (size_t i = 0; i < sizeof candidates / sizeof candidates[0]; i++)
        if (vw_path_join(out, size, model_dir, candidates[i], NULL) == VW_OK && vw_path_is_dir(out)) return;
    out[0] = 0;
}

/* One view per image whose photo exists; counts the missing ones. */
static vw_status build_views(vw_scene *s, const vw__colmap_model *m, const char *images_file, const char *images_dir,
                             vw_error *err) {
    s->views = calloc((size_t)(m->n_images > 0 ? m->n_images : 1), sizeof *s->views);
    if (!s->views) return vw_error_set(err, VW_ERR_NOMEM, images_file, "cannot allocate %d views", m->n_images);
    s->n_listed = m->n_images;
    for (int i = 0; i < m->n_images; i++) {
        const vw__colmap_image *im = &m->images[i];
        const vw__colmap_camera *c = find_camera(m, im->camera_id);
        if (!c)
            return vw_error_set(err, VW_ERR_FORMAT, images_file,
                                "image %lld (%s) refers to camera %lld, which the cameras file does not list", im->id,
                                im->name, im->camera_id);
        char path[VW_PATH_MAX];
        if (!images_dir[0] || vw_path_join(path, sizeof path, images_dir, im->name, NULL) != VW_OK ||
            !vw_path_is_file(path)) {
            s->n_missing++;
            continue;
        }
        vw_view *v = &s->views[s->n_views];
        camera_intrinsics(&v->cam, c);
        quat_to_matrix(v->cam.R, im->q);
        memcpy(v->cam.t, im->t, sizeof v->cam.t);
        v->name = dup_string(im->name);
        v->image_path = dup_string(path);
        s->n_views++;
        if (!v->name || !v->image_path) return vw_error_set(err, VW_ERR_NOMEM, images_file, "out of memory");
    }
    return VW_OK;
}

/* Views in name order (stable whatever COLMAP's order), then the shared holdout rule. */
static void assign_split(vw_scene *s, const vw_scene_options *opt) {
    qsort(s->views, (size_t)s->n_views, sizeof *s->views, cmp_view_name);
    vw_scene_apply_holdout(s, opt);
}

/* Which files hold the model: "<dir>/cameras.bin" etc., binary preferred. Returns 0 if neither. */
static int find_model_files(char files[3][VW_PATH_MAX], const char *dir, int *binary) {
    static const char *const names[2][3] = {{"cameras.bin", "images.bin", "points3D.bin"},
                                            {"cameras.txt", "images.txt", "points3D.txt"}};
    for (int kind = 0; kind < 2; kind++) {
        for (int k = 0; k < 3; k++)
            if (vw_path_join(files[k], VW_PATH_MAX, dir, names[kind][k], NULL) != VW_OK) return 0;
        if (vw_path_is_file(files[0]) && vw_path_is_file(files[1])) {
            *binary = kind == 0;
            return 1;
        }
    }
    return 0;
}

/* The model folder: path itself, or path/sparse/0 or path/sparse when given the workspace. */
static int find_model_dir(char *out, size_t size, char files[3][VW_PATH_MAX], const char *path, int *binary) {
    static const char *const subdirs[] = {"", "sparse/0", "sparse"};
    for (size_t i = 0; i < sizeof subdirs / sizeof subdirs[0]; i++) {
        const char *dir = subdirs[i][0] ? path : NULL, *name = subdirs[i][0] ? subdirs[i] : path; /* "": path */
        if (vw_path_join(out, size, dir, name, NULL) != VW_OK) return 0;
        if (find_model_files(files, out, binary)) return 1;
    }
    return 0;
}

static vw_status read_model(vw__colmap_model *m, char files[3][VW_PATH_MAX], int binary, vw_error *err) {
    vw_status s =
        binary ? vw__colmap_read_cameras_bin(m, files[0], err) : vw__colmap_read_cameras_txt(m, files[0], err);
    if (s == VW_OK) s = index_cameras(m, files[0], err);
    if (s == VW_OK)
        s = binary ? vw__colmap_read_images_bin(m, files[1], err) : vw__colmap_read_images_txt(m, files[1], err);
    if (s != VW_OK) return s;
    if (!vw_path_is_file(files[2])) {
        vw_warn("%s: not found, the scene has no initial points", files[2]);
        return VW_OK;
    }
    return binary ? vw__colmap_read_points_bin(m, files[2], err) : vw__colmap_read_points_txt(m, files[2], err);
}

static vw_status load(vw_scene *s, const char *path, const vw_scene_options *opt, vw_error *err) {
    char dir[VW_PATH_MAX], files[3][VW_PATH_MAX];
    int binary = 0;
    if (!vw_path_is_dir(path))
        return vw_error_set(err, VW_ERR_IO, path, "is not a folder (expected a COLMAP sparse model folder)");
    if (!find_model_dir(dir, sizeof dir, files, path, &binary))
        return vw_error_set(err, VW_ERR_IO, path,
                            "no COLMAP model: expected cameras.bin and images.bin (or cameras.txt and "
                            "images.txt) here or in sparse/0 or sparse");
    vw__colmap_model m;
    memset(&m, 0, sizeof m);
    vw_status st = read_model(&m, files, binary, err);
    char images_dir[VW_PATH_MAX];
    find_images_dir(images_dir, sizeof images_dir, dir);
    s->path = dup_string(path);
    s->format = binary ? VW_SCENE_COLMAP_BINARY : VW_SCENE_COLMAP_TEXT;
    if (st == VW_OK && !s->path) st = vw_error_set(err, VW_ERR_NOMEM, path, "out of memory");
    if (st == VW_OK) st = build_views(s, &m, files[1], images_dir, err);
    if (st == VW_OK) {
        if (s->n_missing)
            vw_warn("%s: %d of %d images are missing from %s (skipped)", files[1], s->n_missing, s->n_listed,
                    images_dir[0] ? images_dir : "the images folder (none found beside the model)");
        assign_split(s, opt);
        s->points = m.xyz;
        s->point_rgb = m.rgb;
        s->n_points = m.n_points;
        m.xyz = NULL;
        m.rgb = NULL;
    }
    vw__colmap_model_free(&m);
    return st;
}

vw_status vw_colmap_load(vw_scene *scene, const char *path, const vw_scene_options *opt, vw_error *err) {
    memset(scene, 0, sizeof *scene);
    vw_status s = load(scene, path, opt, err);
    if (s != VW_OK) vw_scene_free(scene);
    return s;
}
