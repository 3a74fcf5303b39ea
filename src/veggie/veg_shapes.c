/* veg_shapes.c: the closed (u, v) surface generator and the parts made with it. */
#include "veggie/veg_shapes.h"

#include <math.h>
#include <string.h>

static uint8_t to_u8(float x) {
    if (!(x > 0.0f)) return 0;
    if (x >= 1.0f) return 255;
    return (uint8_t)lrintf(x * 255.0f);
}

static void put_vertex(vw_mesh *m, int i, const float p[3], const float rgb[3]) {
    memcpy(m->positions + 3 * i, p, 3 * sizeof(float));
    for (int k = 0; k < 3; k++)
        m->colors[3 * i + k] = to_u8(rgb[k]);
}

static void put_tri(vw_mesh *m, int *t, uint32_t a, uint32_t b, uint32_t c) {
    uint32_t *ix = m->indices + 3 * (*t)++;
    ix[0] = a;
    ix[1] = b;
    ix[2] = c;
}

vw_status vw_veg_surface(vw_mesh *out, int n_rings, int n_segs, vw_veg_surface_fn fn, const void *ctx, vw_error *err) {
    if (n_rings < 2 || n_segs < 3)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "surface with %d rings, %d segments", n_rings, n_segs);
    int nv = 2 + (n_rings - 1) * n_segs, nt = 2 * n_segs * (n_rings - 1);
    vw_status s = vw_mesh_alloc(out, nv, nt, err);
    if (s) return s;
    float p[3], c[3];
    fn(p, c, 0.0f, 0.0f, ctx);
    put_vertex(out, 0, p, c);
    for (int i = 1; i < n_rings; i++)
        for (int j = 0; j < n_segs; j++) {
            fn(p, c, (float)i / n_rings, (float)j / n_segs, ctx);
            put_vertex(out, 1 + (i - 1) * n_segs + j, p, c);
        }
    fn(p, c, 1.0f, 0.0f, ctx);
    put_vertex(out, nv - 1, p, c);
#define RING(i, j) (uint32_t)(1 + ((i)-1) * n_segs + ((j) % n_segs))
    int t = 0;
    for (int j = 0; j < n_segs; j++)
        put_tri(out, &t, 0, RING(1, j + 1), RING(1, j));
    for (int i = 1; i < n_rings - 1; i++)
        for (int j = 0; j < n_segs; j++) {
            put_tri(out, &t, RING(i, j), RING(i, j + 1), RING(i + 1, j + 1));
            put_tri(out, &t, RING(i, j), RING(i + 1, j + 1), RING(i + 1, j));
        }
    for (int j = 0; j < n_segs; j++)
        put_tri(out, &t, (uint32_t)(nv - 1), RING(n_rings - 1, j), RING(n_rings - 1, j + 1));
#undef RING
    if (vw_mesh_signed_volume(out) < 0) vw_mesh_flip(out);
    vw_mesh_compute_normals(out);
    return VW_OK;
}

void vw_veg_sphere_dir(float d[3], float u, float v) {
    float t = VW_PI * u, p = 2.0f * VW_PI * v;
    d[0] = sinf(t) * cosf(p);
    d[1] = sinf(t) * sinf(p);
    d[2] = -cosf(t);
}

typedef struct ellipsoid_ctx {
    float radii[3];
    float rgb[3];
    float noise_amp;
} ellipsoid_ctx;

static void ellipsoid_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    const ellipsoid_ctx *e = ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float n = 1.0f + e->noise_amp * vw_veg_noise3(4 * d[0], 4 * d[1], 4 * d[2], 7);
    for (int k = 0; k < 3; k++)
        pos[k] = e->radii[k] * d[k] * n;
    float shade = 1.0f + 0.6f * e->noise_amp * vw_veg_noise3(9 * d[0], 9 * d[1], 9 * d[2], 11);
    for (int k = 0; k < 3; k++)
        rgb[k] = e->rgb[k] * shade;
}

static vw_status append_part(vw_mesh *m, vw_mesh *part, const float R[9], const float t[3], vw_error *err) {
    vw_mesh_transform(part, R, t);
    vw_status s = vw_mesh_append(m, part, err);
    vw_mesh_free(part);
    return s;
}

vw_status vw_veg_add_ellipsoid(vw_mesh *m, int n_rings, int n_segs, const float radii[3], const float R[9],
                               const float centre[3], const float rgb[3], float noise_amp, vw_error *err) {
    ellipsoid_ctx e = {{radii[0], radii[1], radii[2]}, {rgb[0], rgb[1], rgb[2]}, noise_amp};
    vw_mesh part;
    vw_status s = vw_veg_surface(&part, n_rings, n_segs, ellipsoid_fn, &e, err);
    if (s) return s;
    return append_part(m, &part, R, centre, err);
}

typedef struct stalk_ctx {
    float r0, r1, len;
    float rgb[3];
} stalk_ctx;

/* Along z from 0 to len: a hemispherical cap of radius r0, a cone, a cap of radius r1. */
static void stalk_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    const stalk_ctx *s = ctx;
    float p = 2.0f * VW_PI * v, r, z;
    if (u < 0.25f) {
        float a = (u / 0.25f) * 0.5f * VW_PI;
        r = s->r0 * sinf(a);
        z = s->r0 * (1.0f - cosf(a));
    } else if (u > 0.75f) {
        float a = ((1.0f - u) / 0.25f) * 0.5f * VW_PI;
        r = s->r1 * sinf(a);
        z = s->len - s->r1 * (1.0f - cosf(a));
    } else {
        float t = (u - 0.25f) / 0.5f;
        r = s->r0 + (s->r1 - s->r0) * t;
        z = s->r0 + (s->len - s->r0 - s->r1) * t;
    }
    pos[0] = r * cosf(p);
    pos[1] = r * sinf(p);
    pos[2] = z;
    float shade = 0.85f + 0.15f * u;
    for (int k = 0; k < 3; k++)
        rgb[k] = s->rgb[k] * shade;
}

vw_status vw_veg_add_stalk(vw_mesh *m, int n_rings, int n_segs, const float a[3], const float b[3], float r0, float r1,
                           const float rgb[3], vw_error *err) {
    float d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > r0 + r1)) return vw_error_set(err, VW_ERR_VALUE, NULL, "stalk of length %g, radii %g %g", len, r0, r1);
    stalk_ctx c = {r0, r1, len, {rgb[0], rgb[1], rgb[2]}};
    if (n_rings < 4) n_rings = 4;
    vw_mesh part;
    vw_status s = vw_veg_surface(&part, n_rings, n_segs, stalk_fn, &c, err);
    if (s) return s;
    /* A rotation taking z to d / len: z' = d, x' any unit vector orthogonal to it. */
    float z[3] = {d[0] / len, d[1] / len, d[2] / len};
    float h[3] = {fabsf(z[0]) < 0.9f ? 1.0f : 0.0f, fabsf(z[0]) < 0.9f ? 0.0f : 1.0f, 0.0f};
    float x[3] = {h[1] * z[2] - h[2] * z[1], h[2] * z[0] - h[0] * z[2], h[0] * z[1] - h[1] * z[0]};
    float xl = sqrtf(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int k = 0; k < 3; k++)
        x[k] /= xl;
    float y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]};
    float R[9] = {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
    return append_part(m, &part, R, a, err);
}

void vw_veg_rot_x(float R[9], float a) {
    float c = cosf(a), s = sinf(a);
    float M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    memcpy(R, M, sizeof M);
}

void vw_veg_rot_y(float R[9], float a) {
    float c = cosf(a), s = sinf(a);
    float M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

void vw_veg_rot_z(float R[9], float a) {
    float c = cosf(a), s = sinf(a);
    float M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}

void vw_veg_mat_mul(float out[9], const float A[9], const float B[9]) {
    float M[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(out, M, sizeof M);
}

static float hash3(int x, int y, int z, int seed) {
    uint32_t h =
        (uint32_t)x * 73856093u ^ (uint32_t)y * 19349663u ^ (uint32_t)z * 83492791u ^ (uint32_t)seed * 2654435761u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return (float)(h & 0xffffff) / (float)0x7fffff - 1.0f;
}

float vw_veg_noise3(float x, float y, float z, int seed) {
    float fx = floorf(x), fy = floorf(y), fz = floorf(z);
    int ix = (int)fx, iy = (int)fy, iz = (int)fz;
    float tx = x - fx, ty = y - fy, tz = z - fz;
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    tz = tz * tz * (3 - 2 * tz);
    float c[2][2][2];
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            for (int d = 0; d < 2; d++)
                c[a][b][d] = hash3(ix + a, iy + b, iz + d, seed);
    float x00 = c[0][0][0] + (c[1][0][0] - c[0][0][0]) * tx, x10 = c[0][1][0] + (c[1][1][0] - c[0][1][0]) * tx;
    float x01 = c[0][0][1] + (c[1][0][1] - c[0][0][1]) * tx, x11 = c[0][1][1] + (c[1][1][1] - c[0][1][1]) * tx;
    float y0 = x00 + (x10 - x00) * ty, y1 = x01 + (x11 - x01) * ty;
    return y0 + (y1 - y0) * tz;
}

float vw_veg_smoothstep(float e0, float e1, float x) {
    float t = (x - e0) / (e1 - e0);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

void vw_veg_mix(float out[3], const float a[3], const float b[3], float t) {
    for (int k = 0; k < 3; k++)
        out[k] = a[k] + (b[k] - a[k]) * t;
}
