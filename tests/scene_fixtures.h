/* scene_fixtures.h: small generated datasets for the scene and image tests (no shared data needed).
 * Header-only (static functions): each test executable is one .c file plus vw_test.c. */
#ifndef VW_SCENE_FIXTURES_H
#define VW_SCENE_FIXTURES_H

#include <cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/image.h"

static inline int fx_write_text(const char *dir, const char *name, const char *text) {
    char p[4096];
    vw_path_join(p, sizeof p, dir, name, NULL);
    vw_error err;
    return vw_write_file(p, text, strlen(text), &err) == VW_OK ? 0 : -1;
}

/* A w x h PNG with `channels` (1..4) 8-bit channels, pixel (x, y) channel c = (x * 7 + y * 13 + c * 50 + seed) % 256.
 */
static inline int fx_write_png(const char *dir, const char *name, int w, int h, int channels, int seed) {
    char p[4096];
    vw_path_join(p, sizeof p, dir, name, NULL);
    uint8_t *px = malloc((size_t)w * h * channels);
    if (!px) return -1;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < channels; c++)
                px[((size_t)y * w + x) * channels + c] = (uint8_t)((x * 7 + y * 13 + c * 50 + seed) % 256);
    vw_error err;
    int rc = vw_png_write_u8(p, px, w, h, channels, &err) == VW_OK ? 0 : -1;
    free(px);
    return rc;
}

/* The 8-bit value fx_write_png stores. */
static inline int fx_png_value(int x, int y, int c, int seed) {
    return (x * 7 + y * 13 + c * 50 + seed) % 256;
}

/* A camera-to-world OpenGL transform_matrix for a camera at `pos` looking at `target`, world up +z. */
static inline cJSON *fx_look_at(const double pos[3], const double target[3]) {
    double f[3] = {target[0] - pos[0], target[1] - pos[1], target[2] - pos[2]};
    double n = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int i = 0; i < 3; i++)
        f[i] /= n;
    double up[3] = {0, 0, 1};
    double r[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
    n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int i = 0; i < 3; i++)
        r[i] /= n;
    double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
    /* OpenGL camera axes in world: x = r, y = u, z = -f. */
    double M[4][4] = {
        {r[0], u[0], -f[0], pos[0]}, {r[1], u[1], -f[1], pos[1]}, {r[2], u[2], -f[2], pos[2]}, {0, 0, 0, 1}};
    cJSON *m = cJSON_CreateArray();
    for (int i = 0; i < 4; i++)
        cJSON_AddItemToArray(m, cJSON_CreateDoubleArray(M[i], 4));
    return m;
}

/* A frame object {file_path, transform_matrix} for camera k of a ring of cameras around the origin. */
static inline cJSON *fx_frame(const char *file_path, int k) {
    double a = 0.7 * k, pos[3] = {4 * cos(a), 4 * sin(a), 1.0 + 0.1 * k}, target[3] = {0, 0, 0};
    cJSON *fr = cJSON_CreateObject();
    cJSON_AddStringToObject(fr, "file_path", file_path);
    cJSON_AddItemToObject(fr, "transform_matrix", fx_look_at(pos, target));
    return fr;
}

/* Writes a cJSON tree to dir/name and deletes it. */
static inline int fx_write_json(const char *dir, const char *name, cJSON *root) {
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text) return -1;
    int rc = fx_write_text(dir, name, text);
    free(text);
    return rc;
}

/* Maps a world point through a camera (OpenCV, no distortion) to pixel coordinates; returns depth. */
static inline double fx_project(double uv[2], const vw_camera *c, const double X[3]) {
    double x[3];
    for (int r = 0; r < 3; r++)
        x[r] = c->R[r * 3] * X[0] + c->R[r * 3 + 1] * X[1] + c->R[r * 3 + 2] * X[2] + c->t[r];
    uv[0] = c->fx * x[0] / x[2] + c->cx;
    uv[1] = c->fy * x[1] / x[2] + c->cy;
    return x[2];
}

#endif
