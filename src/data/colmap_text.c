/* colmap_text.c: COLMAP's cameras.txt, images.txt and points3D.txt.
 *
 * Lines starting with '#' and blank lines are comments, except that each image line of images.txt
 * is followed by exactly one line of 2D points (x y point3D_id triples), possibly empty, as COLMAP
 * writes and reads it. Every message names the file and the line.
 */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/colmap_model.h"

#define MAX_TOKENS 16 /* camera line: id model width height + up to 12 params */

typedef struct lines {
    char *data, *next;
    const char *path;
    int line_no;
} lines;

/* The next line, NUL-terminated in place without its '\r\n'; NULL at the end. */
static char *next_line(lines *L) {
    if (!L->next || !*L->next) return NULL;
    char *line = L->next;
    char *nl = strchr(line, '\n');
    if (nl) {
        *nl = 0;
        L->next = nl + 1;
    } else {
        L->next = NULL;
    }
    size_t len = strlen(line);
    if (len && line[len - 1] == '\r') line[len - 1] = 0;
    L->line_no++;
    return line;
}

static int is_comment(const char *line) {
    while (isspace((unsigned char)*line))
        line++;
    return *line == 0 || *line == '#';
}

/* Splits line in place; stores the first max tokens and returns how many there are in all. */
static int split(char *line, char **tok, int max) {
    int n = 0;
    char *p = line;
    for (;;) {
        while (isspace((unsigned char)*p))
            p++;
        if (!*p) return n;
        char *start = p;
        while (*p && !isspace((unsigned char)*p))
            p++;
        if (n < max) {
            tok[n] = start;
            if (*p) *p++ = 0;
        }
        n++;
    }
}

static vw_status parse_double(double *v, const char *tok, const lines *L, const char *what, vw_error *err) {
    char *end;
    errno = 0;
    *v = strtod(tok, &end);
    if (end == tok || *end)
        return vw_error_set(err, VW_ERR_FORMAT, L->path, "line %d: %s '%s' is not a number", L->line_no, what, tok);
    if (!isfinite(*v))
        return vw_error_set(err, VW_ERR_VALUE, L->path, "line %d: %s is not finite (%s)", L->line_no, what, tok);
    return VW_OK;
}

static vw_status parse_int(long long *v, const char *tok, const lines *L, const char *what, vw_error *err) {
    char *end;
    errno = 0;
    *v = strtoll(tok, &end, 10);
    if (end == tok || *end || errno == ERANGE)
        return vw_error_set(err, VW_ERR_FORMAT, L->path, "line %d: %s '%s' is not an integer", L->line_no, what, tok);
    return VW_OK;
}

/* Grows an array of `elem`-byte items to hold at least n + 1. */
static int grow(void **array, int *capacity, int n, size_t elem) {
    if (n < *capacity) return 0;
    if (*capacity > INT_MAX / 2) return -1;
    int cap = *capacity ? 2 * *capacity : 64;
    void *p = realloc(*array, (size_t)cap * elem);
    if (!p) return -1;
    *array = p;
    *capacity = cap;
    return 0;
}

static vw_status open_lines(lines *L, const char *path, vw_error *err) {
    memset(L, 0, sizeof *L);
    size_t size;
    vw_status s = vw_read_file(&L->data, &size, path, 0, err);
    if (s != VW_OK) return s;
    if (memchr(L->data, 0, size)) {
        free(L->data);
        L->data = NULL;
        return vw_error_set(err, VW_ERR_FORMAT, path, "contains NUL bytes: not a text file (a .bin file renamed?)");
    }
    L->next = L->data;
    L->path = path;
    return VW_OK;
}

static vw_status parse_camera(vw__colmap_camera *c, char *line, const lines *L, vw_error *err) {
    char *tok[MAX_TOKENS];
    int n = split(line, tok, MAX_TOKENS);
    if (n < 4)
        return vw_error_set(err, VW_ERR_FORMAT, L->path,
                            "line %d: expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS, got %d fields", L->line_no, n);
    long long w, h;
    vw_status s = parse_int(&c->id, tok[0], L, "camera id", err);
    if (s == VW_OK) s = parse_int(&w, tok[2], L, "width", err);
    if (s == VW_OK) s = parse_int(&h, tok[3], L, "height", err);
    if (s != VW_OK) return s;
    c->model = vw__colmap_model_by_name(tok[1]);
    if (!c->model)
        return vw_error_set(err, VW_ERR_UNSUPPORTED, L->path, "line %d: unknown camera model '%s'", L->line_no, tok[1]);
    if (n - 4 != c->model->n_params)
        return vw_error_set(err, VW_ERR_FORMAT, L->path, "line %d: %s takes %d parameters, got %d", L->line_no,
                            c->model->name, c->model->n_params, n - 4);
    for (int k = 0; k < c->model->n_params && s == VW_OK; k++)
        s = parse_double(&c->params[k], tok[4 + k], L, "parameter", err);
    if (s != VW_OK) return s;
    char where[4200];
    snprintf(where, sizeof where, "%s: line %d: camera %lld", L->path, L->line_no, c->id);
    s = vw__colmap_check_camera(c, w, h, where, err);
    if (s != VW_OK) return s;
    c->width = (int)w;
    c->height = (int)h;
    return VW_OK;
}

vw_status vw__colmap_read_cameras_txt(vw__colmap_model *m, const char *path, vw_error *err) {
    lines L;
    vw_status s = open_lines(&L, path, err);
    int cap = 0;
    char *line;
    while (s == VW_OK && (line = next_line(&L))) {
        if (is_comment(line)) continue;
        if (grow((void **)&m->cameras, &cap, m->n_cameras, sizeof *m->cameras) != 0)
            s = vw_error_set(err, VW_ERR_NOMEM, path, "out of memory");
        else
            s = parse_camera(&m->cameras[m->n_cameras], line, &L, err);
        if (s == VW_OK) m->n_cameras++;
    }
    free(L.data);
    return s;
}

static vw_status parse_image(vw__colmap_image *im, char *line, const lines *L, vw_error *err) {
    char *tok[10];
    int n = split(line, tok, 10);
    if (n != 10)
        return vw_error_set(err, VW_ERR_FORMAT, L->path,
                            "line %d: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got %d fields", L->line_no,
                            n);
    vw_status s = parse_int(&im->id, tok[0], L, "image id", err);
    for (int k = 0; k < 4 && s == VW_OK; k++)
        s = parse_double(&im->q[k], tok[1 + k], L, "quaternion component", err);
    for (int k = 0; k < 3 && s == VW_OK; k++)
        s = parse_double(&im->t[k], tok[5 + k], L, "translation component", err);
    if (s == VW_OK) s = parse_int(&im->camera_id, tok[8], L, "camera id", err);
    if (s != VW_OK) return s;
    im->name = malloc(strlen(tok[9]) + 1);
    if (!im->name) return vw_error_set(err, VW_ERR_NOMEM, L->path, "out of memory");
    strcpy(im->name, tok[9]);
    char where[4200];
    snprintf(where, sizeof where, "%s: line %d: image %lld", L->path, L->line_no, im->id);
    return vw__colmap_check_pose(im, where, err);
}

vw_status vw__colmap_read_images_txt(vw__colmap_model *m, const char *path, vw_error *err) {
    lines L;
    vw_status s = open_lines(&L, path, err);
    int cap = 0;
    char *line;
    while (s == VW_OK && (line = next_line(&L))) {
        if (is_comment(line)) continue;
        if (grow((void **)&m->images, &cap, m->n_images, sizeof *m->images) != 0) {
            s = vw_error_set(err, VW_ERR_NOMEM, path, "out of memory");
            break;
        }
        vw__colmap_image *im = &m->images[m->n_images++];
        memset(im, 0, sizeof *im);
        s = parse_image(im, line, &L, err);
        char *points = s == VW_OK ? next_line(&L) : NULL; /* may be absent after the last image */
        char *tok[1];
        if (points && split(points, tok, 0) % 3 != 0)
            s = vw_error_set(err, VW_ERR_FORMAT, path,
                             "line %d: 2D points of image %lld: expected X Y POINT3D_ID triples", L.line_no, im->id);
    }
    free(L.data);
    return s;
}

static vw_status parse_point(float xyz[3], uint8_t rgb[3], char *line, const lines *L, vw_error *err) {
    char *tok[8];
    int n = split(line, tok, 8);
    if (n < 8 || (n - 8) % 2 != 0)
        return vw_error_set(
            err, VW_ERR_FORMAT, L->path,
            "line %d: expected POINT3D_ID X Y Z R G B ERROR and (IMAGE_ID POINT2D_IDX) pairs, got %d fields",
            L->line_no, n);
    long long id, c;
    double p;
    vw_status s = parse_int(&id, tok[0], L, "point id", err);
    for (int k = 0; k < 3 && s == VW_OK; k++) {
        s = parse_double(&p, tok[1 + k], L, "coordinate", err);
        if (s == VW_OK && fabs(p) > 3e38)
            s = vw_error_set(err, VW_ERR_VALUE, L->path, "line %d: coordinate %s is beyond float range", L->line_no,
                             tok[1 + k]);
        xyz[k] = (float)p;
    }
    for (int k = 0; k < 3 && s == VW_OK; k++) {
        s = parse_int(&c, tok[4 + k], L, "colour", err);
        if (s == VW_OK && (c < 0 || c > 255))
            s = vw_error_set(err, VW_ERR_VALUE, L->path, "line %d: colour %lld is outside 0..255", L->line_no, c);
        rgb[k] = (uint8_t)c;
    }
    if (s == VW_OK) s = parse_double(&p, tok[7], L, "error", err);
    return s;
}

vw_status vw__colmap_read_points_txt(vw__colmap_model *m, const char *path, vw_error *err) {
    lines L;
    vw_status s = open_lines(&L, path, err);
    int cap = 0, cap_rgb = 0;
    char *line;
    while (s == VW_OK && (line = next_line(&L))) {
        if (is_comment(line)) continue;
        if (grow((void **)&m->xyz, &cap, m->n_points, 3 * sizeof *m->xyz) != 0 ||
            grow((void **)&m->rgb, &cap_rgb, m->n_points, 3) != 0)
            s = vw_error_set(err, VW_ERR_NOMEM, path, "out of memory");
        else
            s = parse_point(m->xyz + 3 * (size_t)m->n_points, m->rgb + 3 * (size_t)m->n_points, line, &L, err);
        if (s == VW_OK) m->n_points++;
    }
    free(L.data);
    return s;
}
