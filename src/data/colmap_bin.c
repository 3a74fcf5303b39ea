/* colmap_bin.c: COLMAP's binary cameras.bin, images.bin and points3D.bin (layout in colmap_model.h).
 *
 * Every read goes through a cursor that checks the bytes left, and every declared count is checked
 * against the bytes left (times the smallest record) before anything is allocated, so a truncated
 * file or a count of 2^60 gives a message naming the file, the record and the byte offset.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/colmap_model.h"

/* Smallest record sizes in bytes (no params, empty name, no 2D points, empty track). */
#define CAMERA_MIN_BYTES 24 /* i32 id, i32 model, u64 width, u64 height */
#define IMAGE_MIN_BYTES 73  /* u32 id, 7 f64, u32 camera, '\0', u64 n2d */
#define POINT2D_BYTES 24    /* f64 x, f64 y, i64 point3D_id */
#define POINT_MIN_BYTES 51  /* u64 id, 3 f64, 3 u8, f64 error, u64 track length */
#define TRACK_BYTES 8       /* i32 image_id, i32 point2D_idx */
#define NAME_MAX_BYTES 4096 /* a longer image name is a corrupt file */

typedef struct cursor {
    const uint8_t *p;
    size_t size, pos;
    const char *path;
    char what[96]; /* the record being read, for messages */
} cursor;

static vw_status truncated(cursor *c, size_t need, vw_error *err) {
    return vw_error_set(err, VW_ERR_FORMAT, c->path, "truncated at byte %zu in %s: needs %zu more bytes, %zu left",
                        c->pos, c->what, need, c->size - c->pos);
}

static vw_status take(cursor *c, const uint8_t **out, size_t n, vw_error *err) {
    if (c->size - c->pos < n) return truncated(c, n, err);
    *out = c->p + c->pos;
    c->pos += n;
    return VW_OK;
}

static uint64_t le_u64(const uint8_t *b) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = (v << 8) | b[i];
    return v;
}

static uint32_t le_u32(const uint8_t *b) {
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static vw_status get_u64(cursor *c, uint64_t *v, vw_error *err) {
    const uint8_t *b = NULL;
    vw_status s = take(c, &b, 8, err);
    if (s == VW_OK) *v = le_u64(b);
    return s;
}

static vw_status get_u32(cursor *c, uint32_t *v, vw_error *err) {
    const uint8_t *b = NULL;
    vw_status s = take(c, &b, 4, err);
    if (s == VW_OK) *v = le_u32(b);
    return s;
}

static vw_status get_f64(cursor *c, double *v, int n, vw_error *err) {
    const uint8_t *b = NULL;
    vw_status s = take(c, &b, (size_t)n * 8, err);
    for (int i = 0; s == VW_OK && i < n; i++) {
        uint64_t bits = le_u64(b + 8 * (size_t)i);
        memcpy(&v[i], &bits, 8);
    }
    return s;
}

/* Skips count records of `bytes` each, refusing counts the file cannot hold. */
static vw_status skip_records(cursor *c, uint64_t count, size_t bytes, const char *kind, vw_error *err) {
    size_t left = c->size - c->pos;
    if (count > left / bytes)
        return vw_error_set(
            err, VW_ERR_FORMAT, c->path,
            "truncated or corrupt: %s declares %llu %s (%llu bytes) but only %zu bytes are left at byte %zu", c->what,
            (unsigned long long)count, kind, (unsigned long long)count * bytes, left, c->pos);
    c->pos += (size_t)count * bytes;
    return VW_OK;
}

/* Reads the leading record count and checks the file can hold that many records. */
static vw_status open_file(cursor *c, char **data, const char *path, size_t min_record, const char *kind,
                           uint64_t *count, vw_error *err) {
    size_t size;
    vw_status s = vw_read_file(data, &size, path, 0, err);
    if (s != VW_OK) return s;
    memset(c, 0, sizeof *c);
    c->p = (const uint8_t *)*data;
    c->size = size;
    c->path = path;
    snprintf(c->what, sizeof c->what, "the %s count", kind);
    s = get_u64(c, count, err);
    if (s != VW_OK) return s;
    size_t left = c->size - c->pos;
    if (*count > left / min_record || *count > INT_MAX)
        return vw_error_set(err, VW_ERR_FORMAT, path,
                            "declares %llu %s but its %zu bytes hold at most %zu (each needs at least %zu bytes)",
                            (unsigned long long)*count, kind, size, left / min_record, min_record);
    return VW_OK;
}

static vw_status finish(cursor *c, vw_error *err) {
    if (c->pos != c->size)
        return vw_error_set(err, VW_ERR_FORMAT, c->path, "%zu bytes left after the last record (counts do not add up)",
                            c->size - c->pos);
    return VW_OK;
}

static vw_status read_camera(cursor *c, vw__colmap_camera *cam, vw_error *err) {
    uint32_t id, model;
    uint64_t wh[2];
    vw_status s = get_u32(c, &id, err);
    if (s == VW_OK) s = get_u32(c, &model, err);
    if (s == VW_OK) s = get_u64(c, &wh[0], err);
    if (s == VW_OK) s = get_u64(c, &wh[1], err);
    if (s != VW_OK) return s;
    cam->id = id;
    cam->model = vw__colmap_model_by_id((int32_t)model);
    char where[4200];
    snprintf(where, sizeof where, "%s: camera %lld", c->path, cam->id);
    if (!cam->model) return vw_error_set(err, VW_ERR_UNSUPPORTED, where, "unknown camera model id %d", (int32_t)model);
    s = get_f64(c, cam->params, cam->model->n_params, err);
    if (s != VW_OK) return s;
    long long w = wh[0] > (uint64_t)LLONG_MAX ? -1 : (long long)wh[0];
    long long h = wh[1] > (uint64_t)LLONG_MAX ? -1 : (long long)wh[1];
    s = vw__colmap_check_camera(cam, w, h, where, err);
    if (s != VW_OK) return s;
    cam->width = (int)w;
    cam->height = (int)h;
    return VW_OK;
}

vw_status vw__colmap_read_cameras_bin(vw__colmap_model *m, const char *path, vw_error *err) {
    cursor c;
    char *data = NULL;
    uint64_t n = 0;
    vw_status s = open_file(&c, &data, path, CAMERA_MIN_BYTES, "cameras", &n, err);
    if (s == VW_OK) {
        m->cameras = calloc(n ? (size_t)n : 1, sizeof *m->cameras);
        if (!m->cameras)
            s = vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate %llu cameras", (unsigned long long)n);
    }
    for (uint64_t i = 0; s == VW_OK && i < n; i++) {
        snprintf(c.what, sizeof c.what, "camera %llu of %llu", (unsigned long long)i + 1, (unsigned long long)n);
        s = read_camera(&c, &m->cameras[i], err);
        if (s == VW_OK) m->n_cameras++;
    }
    if (s == VW_OK) s = finish(&c, err);
    free(data);
    return s;
}

static vw_status read_name(cursor *c, char **name, vw_error *err) {
    size_t left = c->size - c->pos;
    const uint8_t *start = c->p + c->pos;
    const uint8_t *nul = memchr(start, 0, left < NAME_MAX_BYTES ? left : NAME_MAX_BYTES);
    if (!nul) {
        if (left < NAME_MAX_BYTES) return truncated(c, left + 1, err);
        return vw_error_set(err, VW_ERR_FORMAT, c->path, "%s at byte %zu: the image name has no end within %d bytes",
                            c->what, c->pos, NAME_MAX_BYTES);
    }
    size_t len = (size_t)(nul - start);
    if (len == 0) return vw_error_set(err, VW_ERR_FORMAT, c->path, "%s at byte %zu: empty image name", c->what, c->pos);
    *name = malloc(len + 1);
    if (!*name) return vw_error_set(err, VW_ERR_NOMEM, c->path, "out of memory");
    memcpy(*name, start, len + 1);
    c->pos += len + 1;
    return VW_OK;
}

static vw_status read_image(cursor *c, vw__colmap_image *im, vw_error *err) {
    uint32_t id, cam;
    double qt[7];
    uint64_t n2d;
    vw_status s = get_u32(c, &id, err);
    if (s == VW_OK) s = get_f64(c, qt, 7, err);
    if (s == VW_OK) s = get_u32(c, &cam, err);
    if (s == VW_OK) s = read_name(c, &im->name, err);
    if (s == VW_OK) s = get_u64(c, &n2d, err);
    if (s != VW_OK) return s;
    im->id = id;
    im->camera_id = cam;
    memcpy(im->q, qt, sizeof im->q);
    memcpy(im->t, qt + 4, sizeof im->t);
    snprintf(c->what + strlen(c->what), sizeof c->what - strlen(c->what), " (%s)", im->name);
    s = skip_records(c, n2d, POINT2D_BYTES, "2D points", err);
    if (s != VW_OK) return s;
    char where[4200];
    snprintf(where, sizeof where, "%s: image %lld (%s)", c->path, im->id, im->name);
    return vw__colmap_check_pose(im, where, err);
}

vw_status vw__colmap_read_images_bin(vw__colmap_model *m, const char *path, vw_error *err) {
    cursor c;
    char *data = NULL;
    uint64_t n = 0;
    vw_status s = open_file(&c, &data, path, IMAGE_MIN_BYTES, "images", &n, err);
    if (s == VW_OK) {
        m->images = calloc(n ? (size_t)n : 1, sizeof *m->images);
        if (!m->images) s = vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate %llu images", (unsigned long long)n);
    }
    for (uint64_t i = 0; s == VW_OK && i < n; i++) {
        snprintf(c.what, sizeof c.what, "image %llu of %llu", (unsigned long long)i + 1, (unsigned long long)n);
        m->n_images++; /* counted before reading so that a half-read name is freed */
        s = read_image(&c, &m->images[i], err);
    }
    if (s == VW_OK) s = finish(&c, err);
    free(data);
    return s;
}

static vw_status read_point(cursor *c, float xyz[3], uint8_t rgb[3], vw_error *err) {
    uint64_t id, track;
    double p[3], error;
    const uint8_t *b = NULL;
    vw_status s = get_u64(c, &id, err);
    if (s == VW_OK) s = get_f64(c, p, 3, err);
    if (s == VW_OK) s = take(c, &b, 3, err);
    if (s == VW_OK) memcpy(rgb, b, 3);
    if (s == VW_OK) s = get_f64(c, &error, 1, err);
    if (s == VW_OK) s = get_u64(c, &track, err);
    if (s == VW_OK) s = skip_records(c, track, TRACK_BYTES, "track elements", err);
    if (s != VW_OK) return s;
    for (int k = 0; k < 3; k++) {
        if (!isfinite(p[k]) || fabs(p[k]) > 3e38)
            return vw_error_set(err, VW_ERR_VALUE, c->path, "point %llu: coordinate %d is not a finite float (%g)",
                                (unsigned long long)id, k, p[k]);
        xyz[k] = (float)p[k];
    }
    return VW_OK;
}

vw_status vw__colmap_read_points_bin(vw__colmap_model *m, const char *path, vw_error *err) {
    cursor c;
    char *data = NULL;
    uint64_t n = 0;
    vw_status s = open_file(&c, &data, path, POINT_MIN_BYTES, "points", &n, err);
    if (s == VW_OK) {
        m->xyz = malloc((n ? (size_t)n : 1) * 3 * sizeof *m->xyz);
        m->rgb = malloc((n ? (size_t)n : 1) * 3);
        if (!m->xyz || !m->rgb)
            s = vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate %llu points", (unsigned long long)n);
    }
    for (uint64_t i = 0; s == VW_OK && i < n; i++) {
        snprintf(c.what, sizeof c.what, "point %llu of %llu", (unsigned long long)i + 1, (unsigned long long)n);
        s = read_point(&c, m->xyz + 3 * i, m->rgb + 3 * i, err);
    }
    if (s == VW_OK) s = finish(&c, err);
    if (s == VW_OK) m->n_points = (int)n;
    free(data);
    return s;
}
