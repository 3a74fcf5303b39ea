/* transforms_json.c: transforms.json in its three dialects, into the scene's camera model.
 *
 *   nerfstudio      "camera_model", fl_x fl_y cx cy w h (global or per frame), k1 k2 (k3) p1 p2,
 *                   mask_path, ply_file_path (initial points, read with vw_points_read),
 *                   train/val/test_filenames
 *   instant-ngp     fl_x ... or camera_angle_x/y, k1 k2 p1 p2, aabb_scale (ignored: we keep the world)
 *   NeRF-synthetic  camera_angle_x only, file_path without extension, transforms_{train,val,test}.json
 *
 * Frame keys override global ones. Poses are camera-to-world in OpenGL axes (x right, y up, looking
 * down -z); we flip the y and z camera axes into OpenCV's and invert to world-to-camera. A focal from
 * camera_angle_x uses the real width of the image file, not a width the file may assume (the
 * 400-px lego lists the 800-px renders' angle, which is resolution-free; its focal is 555.6 px).
 */
#include "data/transforms_json.h"

#include <cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/ply_points.h"

/* A transforms.json over 256 MB is not one: refuse before parsing. */
static const size_t VW_TRANSFORMS_MAX_BYTES = (size_t)256 << 20;
/* Tolerances for a camera-to-world matrix: the bottom row must be (0 0 0 1) and the rotation
 * orthonormal to this much (float32-written files are good to ~1e-6; a scaled pose is refused). */
static const double VW_POSE_BOTTOM_TOL = 1e-4;
static const double VW_POSE_ORTHO_TOL = 1e-3;

/* Extensions tried, in order, when a file_path names no existing file. */
static const char *const image_exts[] = {".png", ".jpg", ".jpeg", ".JPG", ".PNG", ".JPEG"};

typedef struct tj_file {
    const char *path; /* the json file */
    char dir[VW_PATH_MAX];
    cJSON *root;
} tj_file;

/* One value that may be absent. */
typedef struct opt_num {
    int has;
    double v;
} opt_num;

enum { K_FL_X, K_FL_Y, K_CX, K_CY, K_W, K_H, K_ANGLE_X, K_ANGLE_Y, K_K1, K_K2, K_K3, K_K4, K_P1, K_P2, K_COUNT };
static const char *const intrinsic_keys[K_COUNT] = {"fl_x",           "fl_y", "cx", "cy", "w",  "h",  "camera_angle_x",
                                                    "camera_angle_y", "k1",   "k2", "k3", "k4", "p1", "p2"};

typedef struct tj_state {
    vw_scene *scene;
    int cap;
    int missing_total;
    char first_missing[VW_PATH_MAX];
    int n_files;
    char last_file[VW_PATH_MAX]; /* for messages about the whole dataset */
} tj_state;

/* Formats "<file>: frame N (name): " style context into err. */
static vw_status frame_error(vw_error *err, vw_status code, const tj_file *f, int frame, const char *name,
                             const char *fmt, ...) __attribute__((format(printf, 6, 7)));
static vw_status frame_error(vw_error *err, vw_status code, const tj_file *f, int frame, const char *name,
                             const char *fmt, ...) {
    char msg[VW_ERROR_MSG_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (frame < 0) return vw_error_set(err, code, f->path, "%s", msg);
    if (name) return vw_error_set(err, code, f->path, "frame %d (%s): %s", frame, name, msg);
    return vw_error_set(err, code, f->path, "frame %d: %s", frame, msg);
}

static const char *json_type_name(const cJSON *item) {
    if (cJSON_IsString(item)) return "a string";
    if (cJSON_IsNumber(item)) return "a number";
    if (cJSON_IsBool(item)) return "a boolean";
    if (cJSON_IsNull(item)) return "null";
    if (cJSON_IsArray(item)) return "an array";
    if (cJSON_IsObject(item)) return "an object";
    return "an invalid value";
}

/* ---- parsing ---- */

/* Whether the text stops inside a string (2) or with brackets still open (1): a truncated file. */
static int looks_truncated(const char *data, size_t size) {
    int depth = 0, in_string = 0;
    for (size_t i = 0; i < size; i++) {
        char c = data[i];
        if (in_string) {
            if (c == '\\')
                i++;
            else if (c == '"')
                in_string = 0;
        } else if (c == '"')
            in_string = 1;
        else if (c == '{' || c == '[')
            depth++;
        else if (c == '}' || c == ']')
            depth--;
    }
    return in_string ? 2 : depth > 0;
}

static vw_status parse_error(vw_error *err, const char *path, const char *data, size_t size, const char *at) {
    if (!at || at < data || at > data + size) at = data + size;
    int line = 1, col = 1;
    for (const char *p = data; p < at; p++) {
        if (*p == '\n')
            line++, col = 1;
        else
            col++;
    }
    int at_end = 1; /* only blanks after the error position */
    for (const char *p = at + 1; p < data + size; p++)
        at_end &= *p == ' ' || *p == '\n' || *p == '\r' || *p == '\t';
    int truncated = looks_truncated(data, size);
    if (truncated == 2 || (truncated && at_end))
        return vw_error_set(err, VW_ERR_FORMAT, path,
                            "bad JSON: the file ends early (truncated?), error at line %d, column %d", line, col);
    /* JSON has no NaN or Infinity, but Python's json module writes them: say so plainly. */
    static const char *const nonfinite[] = {"NaN", "-NaN", "Infinity", "-Infinity", "nan", "-nan", "inf", "-inf"};
    size_t left = (size_t)(data + size - at);
    for (size_t k = 0; k < sizeof nonfinite / sizeof nonfinite[0]; k++) {
        size_t len = strlen(nonfinite[k]);
        if (len <= left && strncmp(at, nonfinite[k], len) == 0)
            return vw_error_set(err, VW_ERR_VALUE, path,
                                "non-finite number '%s' at line %d, column %d (JSON has no NaN or Infinity)",
                                nonfinite[k], line, col);
    }
    char near[24];
    size_t k = 0;
    for (const char *p = at; p < data + size && k < sizeof near - 1 && *p != '\n'; p++)
        near[k++] = *p;
    near[k] = 0;
    return vw_error_set(err, VW_ERR_FORMAT, path, "bad JSON at line %d, column %d, near '%s'", line, col, near);
}

static vw_status read_json(tj_file *f, const char *path, vw_error *err) {
    memset(f, 0, sizeof *f);
    f->path = path;
    vw_status s = vw_path_dirname(f->dir, sizeof f->dir, path, err);
    if (s != VW_OK) return s;
    char *data;
    size_t size;
    s = vw_read_file(&data, &size, path, VW_TRANSFORMS_MAX_BYTES, err);
    if (s != VW_OK) return s;
    if (size == 0) {
        free(data);
        return vw_error_set(err, VW_ERR_FORMAT, path, "is empty, expected a JSON object");
    }
    const char *end = NULL;
    f->root = cJSON_ParseWithLengthOpts(data, size, &end, 0);
    if (!f->root) {
        s = parse_error(err, path, data, size, end);
        free(data);
        return s;
    }
    /* Trailing garbage after the object is an error too. */
    for (const char *p = end; p && p < data + size; p++)
        if (*p != ' ' && *p != '\n' && *p != '\r' && *p != '\t') {
            s = parse_error(err, path, data, size, p);
            free(data);
            cJSON_Delete(f->root);
            f->root = NULL;
            return s;
        }
    free(data);
    if (!cJSON_IsObject(f->root)) {
        s = vw_error_set(err, VW_ERR_FORMAT, path, "top level is %s, expected a JSON object", json_type_name(f->root));
        cJSON_Delete(f->root);
        f->root = NULL;
    }
    return s;
}

/* ---- values ---- */

static vw_status get_num(opt_num *out, const cJSON *obj, const char *key, const tj_file *f, int frame, const char *name,
                         vw_error *err) {
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!item) return VW_OK;
    if (!cJSON_IsNumber(item))
        return frame_error(err, VW_ERR_FORMAT, f, frame, name, "\"%s\" is %s, expected a number", key,
                           json_type_name(item));
    if (!isfinite(item->valuedouble))
        return frame_error(err, VW_ERR_VALUE, f, frame, name, "\"%s\" is not finite", key);
    out->has = 1;
    out->v = item->valuedouble;
    return VW_OK;
}

/* Global intrinsics, then the frame's on top. */
static vw_status read_intrinsics(opt_num k[K_COUNT], const cJSON *obj, const tj_file *f, int frame, const char *name,
                                 vw_error *err) {
    for (int i = 0; i < K_COUNT; i++) {
        vw_status s = get_num(&k[i], obj, intrinsic_keys[i], f, frame, name, err);
        if (s != VW_OK) return s;
    }
    return VW_OK;
}

static vw_status get_string(const char **out, const cJSON *obj, const char *key, int required, const tj_file *f,
                            int frame, vw_error *err) {
    *out = NULL;
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!item) {
        if (!required) return VW_OK;
        return frame_error(err, VW_ERR_FORMAT, f, frame, NULL, "no \"%s\"", key);
    }
    if (!cJSON_IsString(item) || !item->valuestring)
        return frame_error(err, VW_ERR_FORMAT, f, frame, NULL, "\"%s\" is %s, expected a string", key,
                           json_type_name(item));
    if (!item->valuestring[0]) return frame_error(err, VW_ERR_VALUE, f, frame, NULL, "\"%s\" is empty", key);
    *out = item->valuestring;
    return VW_OK;
}

/* ---- poses ---- */

static vw_status read_pose(vw_camera *cam, const cJSON *frame_obj, const tj_file *f, int frame, const char *name,
                           vw_error *err) {
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(frame_obj, "transform_matrix");
    if (!m) return frame_error(err, VW_ERR_FORMAT, f, frame, name, "no \"transform_matrix\"");
    if (!cJSON_IsArray(m))
        return frame_error(err, VW_ERR_FORMAT, f, frame, name,
                           "\"transform_matrix\" is %s, expected 4 rows of 4 numbers", json_type_name(m));
    int rows = cJSON_GetArraySize(m);
    if (rows > 0 && cJSON_IsNumber(cJSON_GetArrayItem(m, 0)))
        return frame_error(err, VW_ERR_FORMAT, f, frame, name,
                           "\"transform_matrix\" is a flat list of %d numbers, expected 4 rows of 4", rows);
    if (rows != 4)
        return frame_error(err, VW_ERR_FORMAT, f, frame, name, "\"transform_matrix\" has %d rows, expected 4", rows);
    double M[4][4];
    for (int r = 0; r < 4; r++) {
        const cJSON *row = cJSON_GetArrayItem(m, r);
        if (!cJSON_IsArray(row))
            return frame_error(err, VW_ERR_FORMAT, f, frame, name,
                               "\"transform_matrix\" row %d is %s, expected 4 numbers", r, json_type_name(row));
        int cols = cJSON_GetArraySize(row);
        if (cols != 4)
            return frame_error(err, VW_ERR_FORMAT, f, frame, name,
                               "\"transform_matrix\" row %d has %d values, expected 4", r, cols);
        for (int c = 0; c < 4; c++) {
            const cJSON *v = cJSON_GetArrayItem(row, c);
            if (!cJSON_IsNumber(v))
                return frame_error(err, VW_ERR_FORMAT, f, frame, name,
                                   "\"transform_matrix\"[%d][%d] is %s, expected a number", r, c, json_type_name(v));
            if (!isfinite(v->valuedouble))
                return frame_error(err, VW_ERR_VALUE, f, frame, name, "\"transform_matrix\"[%d][%d] is not finite", r,
                                   c);
            M[r][c] = v->valuedouble;
        }
    }
    static const double bottom[4] = {0, 0, 0, 1};
    for (int c = 0; c < 4; c++)
        if (fabs(M[3][c] - bottom[c]) > VW_POSE_BOTTOM_TOL)
            return frame_error(err, VW_ERR_VALUE, f, frame, name,
                               "\"transform_matrix\" bottom row is (%g %g %g %g), expected (0 0 0 1)", M[3][0], M[3][1],
                               M[3][2], M[3][3]);
    /* Camera-to-world rotation in OpenCV axes: OpenGL's y and z camera axes flipped. */
    double C[3][3];
    for (int r = 0; r < 3; r++) {
        C[r][0] = M[r][0];
        C[r][1] = -M[r][1];
        C[r][2] = -M[r][2];
    }
    double worst = 0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double dot = C[0][a] * C[0][b] + C[1][a] * C[1][b] + C[2][a] * C[2][b];
            double e = fabs(dot - (a == b ? 1.0 : 0.0));
            if (e > worst) worst = e;
        }
    if (worst > VW_POSE_ORTHO_TOL)
        return frame_error(
            err, VW_ERR_VALUE, f, frame, name,
            "\"transform_matrix\" rotation is not orthonormal (off by %.3g); scaled poses are not supported", worst);
    double det = C[0][0] * (C[1][1] * C[2][2] - C[1][2] * C[2][1]) - C[0][1] * (C[1][0] * C[2][2] - C[1][2] * C[2][0]) +
                 C[0][2] * (C[1][0] * C[2][1] - C[1][1] * C[2][0]);
    if (det < 0)
        return frame_error(err, VW_ERR_VALUE, f, frame, name, "\"transform_matrix\" is a reflection (determinant %.3g)",
                           -det);
    /* World-to-camera: R = C^T, t = -C^T p. */
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            cam->R[r * 3 + c] = C[c][r];
    for (int r = 0; r < 3; r++)
        cam->t[r] = -(cam->R[r * 3 + 0] * M[0][3] + cam->R[r * 3 + 1] * M[1][3] + cam->R[r * 3 + 2] * M[2][3]);
    return VW_OK;
}

/* ---- intrinsics ---- */

static int is_whole_positive(double v) {
    return v >= 1 && v <= 1e6 && v == floor(v);
}

static vw_status resolve_intrinsics(vw_camera *cam, const opt_num k[K_COUNT], const char *image_path, const tj_file *f,
                                    int frame, const char *name, vw_error *err) {
    int from_angle = !k[K_FL_X].has;
    if (from_angle && !k[K_ANGLE_X].has)
        return frame_error(err, VW_ERR_FORMAT, f, frame, name, "no focal length: need \"fl_x\" or \"camera_angle_x\"");
    int w = 0, h = 0;
    if (from_angle || !k[K_W].has || !k[K_H].has) {
        /* The real size, from the image file's header. */
        vw_status s = vw_image_read_size(&w, &h, image_path, err);
        if (s != VW_OK) return frame_error(err, s, f, frame, name, "%s", err ? err->msg : "cannot read the image size");
    } else {
        if (!is_whole_positive(k[K_W].v) || !is_whole_positive(k[K_H].v))
            return frame_error(err, VW_ERR_VALUE, f, frame, name,
                               "image size w=%g h=%g, expected positive whole numbers", k[K_W].v, k[K_H].v);
        w = (int)k[K_W].v;
        h = (int)k[K_H].v;
    }
    cam->width = w;
    cam->height = h;
    if (from_angle) {
        double a = k[K_ANGLE_X].v;
        if (!(a > 0 && a < M_PI))
            return frame_error(err, VW_ERR_VALUE, f, frame, name, "\"camera_angle_x\" is %g, expected (0, pi)", a);
        cam->fx = 0.5 * w / tan(0.5 * a);
    } else {
        cam->fx = k[K_FL_X].v;
    }
    if (k[K_FL_Y].has)
        cam->fy = k[K_FL_Y].v;
    else if (from_angle && k[K_ANGLE_Y].has) {
        double a = k[K_ANGLE_Y].v;
        if (!(a > 0 && a < M_PI))
            return frame_error(err, VW_ERR_VALUE, f, frame, name, "\"camera_angle_y\" is %g, expected (0, pi)", a);
        cam->fy = 0.5 * h / tan(0.5 * a);
    } else
        cam->fy = cam->fx;
    if (!(cam->fx > 0) || !(cam->fy > 0))
        return frame_error(err, VW_ERR_VALUE, f, frame, name, "focal length %g x %g, expected positive", cam->fx,
                           cam->fy);
    cam->cx = k[K_CX].has ? k[K_CX].v : 0.5 * w;
    cam->cy = k[K_CY].has ? k[K_CY].v : 0.5 * h;
    if (k[K_K4].has && k[K_K4].v != 0)
        return frame_error(err, VW_ERR_UNSUPPORTED, f, frame, name,
                           "\"k4\" is %g: the fisheye / rational lens models are not supported", k[K_K4].v);
    vw_distortion *d = &cam->dist;
    d->k1 = k[K_K1].has ? k[K_K1].v : 0;
    d->k2 = k[K_K2].has ? k[K_K2].v : 0;
    d->k3 = k[K_K3].has ? k[K_K3].v : 0;
    d->p1 = k[K_P1].has ? k[K_P1].v : 0;
    d->p2 = k[K_P2].has ? k[K_P2].v : 0;
    d->active = d->k1 != 0 || d->k2 != 0 || d->k3 != 0 || d->p1 != 0 || d->p2 != 0;
    return VW_OK;
}

/* ---- files ---- */

static char *dup_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* Resolves a listed path against the json's folder, trying image extensions when it names no
 * file. Returns 1 when found (out set), 0 when missing, -1 when it is a folder. */
static int resolve_image(char *out, size_t out_size, const char *dir, const char *listed) {
    if (vw_path_join(out, out_size, dir, listed, NULL) != VW_OK) return 0; /* too long to exist */
    if (vw_path_is_file(out)) return 1;
    if (vw_path_is_dir(out)) return -1;
    size_t len = strlen(out);
    for (size_t i = 0; i < sizeof image_exts / sizeof image_exts[0]; i++) {
        if (len + strlen(image_exts[i]) + 1 > out_size) break;
        strcpy(out + len, image_exts[i]);
        if (vw_path_is_file(out)) return 1;
    }
    out[len] = 0;
    return 0;
}

static vw_status push_view(tj_state *st, const vw_view *v, vw_error *err) {
    vw_scene *sc = st->scene;
    if (sc->n_views == st->cap) {
        int cap = st->cap ? 2 * st->cap : 64;
        vw_view *nv = realloc(sc->views, (size_t)cap * sizeof *nv);
        if (!nv) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d views", cap);
        sc->views = nv;
        st->cap = cap;
    }
    sc->views[sc->n_views++] = *v;
    return VW_OK;
}

static void free_view(vw_view *v) {
    free(v->name);
    free(v->image_path);
    free(v->mask_path);
}

/* nerfstudio's explicit split lists: "train_filenames", "val_filenames", "test_filenames". */
typedef struct split_lists {
    const cJSON *list[VW_SPLIT_COUNT];
    int any;
} split_lists;

static const char *strip_dot_slash(const char *s) {
    while (s[0] == '.' && s[1] == '/')
        s += 2;
    return s;
}

static vw_status read_split_lists(split_lists *sl, const tj_file *f, vw_error *err) {
    static const char *const keys[VW_SPLIT_COUNT] = {"train_filenames", "val_filenames", "test_filenames"};
    memset(sl, 0, sizeof *sl);
    for (int k = 0; k < VW_SPLIT_COUNT; k++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(f->root, keys[k]);
        if (!a) continue;
        if (!cJSON_IsArray(a))
            return vw_error_set(err, VW_ERR_FORMAT, f->path, "\"%s\" is %s, expected an array of file names", keys[k],
                                json_type_name(a));
        const cJSON *e;
        cJSON_ArrayForEach(e, a) {
            if (!cJSON_IsString(e) || !e->valuestring)
                return vw_error_set(err, VW_ERR_FORMAT, f->path, "\"%s\" holds %s, expected file names", keys[k],
                                    json_type_name(e));
        }
        sl->list[k] = a;
        sl->any = 1;
    }
    return VW_OK;
}

static vw_split split_of(const split_lists *sl, const char *file_path) {
    const char *p = strip_dot_slash(file_path);
    for (int k = VW_SPLIT_TEST; k >= VW_SPLIT_TRAIN; k--) {
        const cJSON *e;
        if (!sl->list[k]) continue;
        cJSON_ArrayForEach(e, sl->list[k]) {
            if (strcmp(strip_dot_slash(e->valuestring), p) == 0) return (vw_split)k;
        }
    }
    return VW_SPLIT_TRAIN;
}

static vw_scene_format detect_dialect(const cJSON *root) {
    static const char *const ns_keys[] = {"camera_model",    "ply_file_path", "applied_transform",
                                          "train_filenames", "val_filenames", "test_filenames"};
    for (size_t i = 0; i < sizeof ns_keys / sizeof ns_keys[0]; i++)
        if (cJSON_GetObjectItemCaseSensitive(root, ns_keys[i])) return VW_SCENE_NERFSTUDIO;
    if (cJSON_GetObjectItemCaseSensitive(root, "fl_x") || cJSON_GetObjectItemCaseSensitive(root, "aabb_scale") ||
        cJSON_GetObjectItemCaseSensitive(root, "w"))
        return VW_SCENE_INSTANT_NGP;
    if (cJSON_GetObjectItemCaseSensitive(root, "camera_angle_x")) return VW_SCENE_NERF_SYNTHETIC;
    return VW_SCENE_NERFSTUDIO; /* per-frame intrinsics only */
}

static vw_status check_camera_model(const tj_file *f, vw_error *err) {
    static const char *const ok[] = {"OPENCV", "PINHOLE", "SIMPLE_PINHOLE", "SIMPLE_RADIAL", "RADIAL"};
    const char *model;
    vw_status s = get_string(&model, f->root, "camera_model", 0, f, -1, err);
    if (s != VW_OK || !model) return s;
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++)
        if (strcmp(model, ok[i]) == 0) return VW_OK;
    return vw_error_set(
        err, VW_ERR_UNSUPPORTED, f->path,
        "camera_model \"%s\" is not supported (OPENCV, PINHOLE, SIMPLE_PINHOLE, SIMPLE_RADIAL, RADIAL are)", model);
}

static vw_status read_frame(tj_state *st, const tj_file *f, const cJSON *fr, int i, const opt_num global[K_COUNT],
                            const split_lists *sl, vw_split file_split, vw_error *err) {
    if (!cJSON_IsObject(fr))
        return frame_error(err, VW_ERR_FORMAT, f, i, NULL, "is %s, expected an object", json_type_name(fr));
    const char *file_path, *mask_path;
    vw_status s = get_string(&file_path, fr, "file_path", 1, f, i, err);
    if (s == VW_OK) s = get_string(&mask_path, fr, "mask_path", 0, f, i, err);
    if (s != VW_OK) return s;
    vw_view v;
    memset(&v, 0, sizeof v);
    if ((s = read_pose(&v.cam, fr, f, i, file_path, err)) != VW_OK) return s;
    opt_num k[K_COUNT];
    memcpy(k, global, sizeof k);
    if ((s = read_intrinsics(k, fr, f, i, file_path, err)) != VW_OK) return s;
    char path[VW_PATH_MAX];
    int found = resolve_image(path, sizeof path, f->dir, file_path);
    if (found < 0)
        return frame_error(err, VW_ERR_IO, f, i, file_path, "%s is a directory, expected an image file", path);
    if (found == 0) {
        if (st->missing_total++ == 0 &&
            vw_path_join(st->first_missing, sizeof st->first_missing, f->dir, file_path, NULL) != VW_OK)
            snprintf(st->first_missing, sizeof st->first_missing, "%s", file_path); /* only named in a message */
        return VW_OK;
    }
    if ((s = resolve_intrinsics(&v.cam, k, path, f, i, file_path, err)) != VW_OK) return s;
    char mpath[VW_PATH_MAX] = "";
    if (mask_path) {
        int m = resolve_image(mpath, sizeof mpath, f->dir, mask_path);
        if (m < 0)
            return frame_error(err, VW_ERR_IO, f, i, file_path, "mask %s is a directory, expected an image file",
                               mpath);
        if (m == 0) return frame_error(err, VW_ERR_IO, f, i, file_path, "mask_path %s: no such file", mask_path);
    }
    v.split = sl->any ? split_of(sl, file_path) : file_split;
    v.name = dup_string(file_path);
    v.image_path = dup_string(path);
    v.mask_path = mask_path ? dup_string(mpath) : NULL;
    if (!v.name || !v.image_path || (mask_path && !v.mask_path) || push_view(st, &v, err) != VW_OK) {
        free_view(&v);
        return vw_error_set(err, VW_ERR_NOMEM, f->path, "out of memory at frame %d", i);
    }
    return VW_OK;
}

/* nerfstudio's "ply_file_path": the initial point cloud, relative to the json's folder. */
static vw_status read_points(vw_scene *sc, const tj_file *f, vw_error *err) {
    const char *rel;
    vw_status s = get_string(&rel, f->root, "ply_file_path", 0, f, -1, err);
    if (s != VW_OK || !rel || sc->points) return s; /* the first split file that names one wins */
    char path[VW_PATH_MAX];
    if ((s = vw_path_join(path, sizeof path, f->dir, rel, err)) != VW_OK) {
        vw_error_prefix(err, f->path);
        return s;
    }
    if (vw_path_is_dir(path))
        return vw_error_set(err, VW_ERR_IO, f->path, "ply_file_path %s is a directory, expected a PLY file", rel);
    if (!vw_path_is_file(path)) return vw_error_set(err, VW_ERR_IO, f->path, "ply_file_path %s: no such file", rel);
    vw_points pts;
    if ((s = vw_points_read(&pts, path, err)) != VW_OK) {
        vw_error_prefix(err, f->path);
        return s;
    }
    sc->points = pts.xyz;
    sc->point_rgb = pts.rgb;
    sc->n_points = pts.n;
    return VW_OK;
}

static vw_status read_frames(tj_state *st, const tj_file *f, vw_split file_split, vw_error *err) {
    vw_status s = check_camera_model(f, err);
    if (s != VW_OK) return s;
    opt_num global[K_COUNT];
    memset(global, 0, sizeof global);
    if ((s = read_intrinsics(global, f->root, f, -1, NULL, err)) != VW_OK) return s;
    split_lists sl;
    if ((s = read_split_lists(&sl, f, err)) != VW_OK) return s;
    if ((s = read_points(st->scene, f, err)) != VW_OK) return s;
    if (sl.any) st->scene->has_explicit_split = 1;
    const cJSON *frames = cJSON_GetObjectItemCaseSensitive(f->root, "frames");
    if (!frames) return vw_error_set(err, VW_ERR_FORMAT, f->path, "no \"frames\" array");
    if (!cJSON_IsArray(frames))
        return vw_error_set(err, VW_ERR_FORMAT, f->path, "\"frames\" is %s, expected an array", json_type_name(frames));
    int n = cJSON_GetArraySize(frames);
    if (n == 0) return vw_error_set(err, VW_ERR_VALUE, f->path, "\"frames\" is empty: no views");
    st->scene->n_listed += n;
    int i = 0;
    const cJSON *fr;
    cJSON_ArrayForEach(fr, frames) {
        if ((s = read_frame(st, f, fr, i, global, &sl, file_split, err)) != VW_OK) return s;
        i++;
    }
    return VW_OK;
}

/* ---- the whole dataset ---- */

static vw_status load_file(tj_state *st, const char *path, vw_split split, int first, vw_error *err) {
    tj_file f;
    vw_status s = read_json(&f, path, err);
    if (s != VW_OK) return s;
    if (first) st->scene->format = detect_dialect(f.root);
    st->n_files++;
    snprintf(st->last_file, sizeof st->last_file, "%s", path);
    s = read_frames(st, &f, split, err);
    cJSON_Delete(f.root);
    return s;
}

/* A split file named transforms_<split>.json. */
static int split_from_name(vw_split *split, const char *path) {
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    for (int k = 0; k < VW_SPLIT_COUNT; k++) {
        char name[64];
        snprintf(name, sizeof name, "transforms_%s.json", vw_split_name[k]);
        if (strcmp(base, name) == 0) {
            *split = (vw_split)k;
            return 1;
        }
    }
    return 0;
}

static vw_status load_files(tj_state *st, const char *path, vw_error *err) {
    char p[VW_PATH_MAX];
    if (!vw_path_is_dir(path) || vw_path_has_ext(path, "json")) { /* a folder named .json: read_json says so */
        vw_split split = VW_SPLIT_TRAIN;
        if (split_from_name(&split, path)) st->scene->has_explicit_split = 1;
        return load_file(st, path, split, 1, err);
    }
    vw_status s = vw_path_join(p, sizeof p, path, "transforms.json", err);
    if (s != VW_OK) return s;
    if (vw_path_is_file(p) || vw_path_is_dir(p)) return load_file(st, p, VW_SPLIT_TRAIN, 1, err);
    int loaded = 0;
    for (int k = 0; k < VW_SPLIT_COUNT; k++) {
        char name[64];
        snprintf(name, sizeof name, "transforms_%s.json", vw_split_name[k]);
        if ((s = vw_path_join(p, sizeof p, path, name, err)) != VW_OK) return s;
        if (!vw_path_is_file(p) && !vw_path_is_dir(p)) continue;
        s = load_file(st, p, (vw_split)k, loaded == 0, err);
        if (s != VW_OK) return s;
        loaded++;
    }
    if (!loaded)
        return vw_error_set(err, VW_ERR_IO, path,
                            "no transforms.json or transforms_{train,val,test}.json in this folder");
    st->scene->has_explicit_split = 1;
    return VW_OK;
}

vw_status vw_transforms_load(vw_scene *scene, const char *path, const vw_scene_options *opt, vw_error *err) {
    memset(scene, 0, sizeof *scene);
    tj_state st = {scene, 0, 0, "", 0, ""};
    vw_status s = load_files(&st, path, err);
    if (s == VW_OK && scene->n_views == 0)
        s = vw_error_set(err, VW_ERR_IO, st.n_files == 1 ? st.last_file : path,
                         "none of the %d listed images exists (first: %s)", scene->n_listed, st.first_missing);
    if (s == VW_OK && !(scene->path = dup_string(path))) s = vw_error_set(err, VW_ERR_NOMEM, path, "out of memory");
    if (s != VW_OK) {
        vw_scene_free(scene);
        return s;
    }
    scene->n_missing = st.missing_total;
    if (st.missing_total)
        vw_warn("%s: %d of %d listed images are missing and their frames skipped (first: %s)", path, st.missing_total,
                scene->n_listed, st.first_missing);
    vw_scene_apply_holdout(scene, opt);
    return VW_OK;
}
