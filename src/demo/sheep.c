#include "demo/sheep.h"

#include <math.h>
#include <string.h>

#include "core/math3.h"

/* One part of the sheep: an ellipsoid (centre, radii, rotation about x), lumpiness and a colour
 * rule. */
typedef struct part {
    float centre[3];
    float radii[3];
    float tilt; /* rotation about the x axis, radians (for the head and ears) */
    float lump; /* relative amplitude of the wool lumps, 0 for smooth parts */
    unsigned char rgb[3];
    float shade_jitter; /* per-lump colour variation */
} part;

enum { N_PARTS = 12 };

static const part sheep_parts[N_PARTS] = {
    /* body: cream wool */
    {{0.00f, 0.78f, 0.00f}, {0.48f, 0.40f, 0.72f}, 0.0f, 0.10f, {236, 228, 205}, 0.10f},
    /* tuft on the head */
    {{0.00f, 1.18f, 0.74f}, {0.17f, 0.11f, 0.15f}, 0.0f, 0.12f, {240, 233, 214}, 0.08f},
    /* head: dark grey-brown, tilted down */
    {{0.00f, 1.00f, 0.86f}, {0.17f, 0.20f, 0.27f}, 0.55f, 0.0f, {58, 48, 44}, 0.0f},
    /* muzzle */
    {{0.00f, 0.86f, 1.06f}, {0.11f, 0.09f, 0.10f}, 0.3f, 0.0f, {78, 64, 58}, 0.0f},
    /* ears */
    {{0.20f, 1.08f, 0.80f}, {0.14f, 0.045f, 0.07f}, -0.3f, 0.0f, {64, 52, 47}, 0.0f},
    {{-0.20f, 1.08f, 0.80f}, {0.14f, 0.045f, 0.07f}, -0.3f, 0.0f, {64, 52, 47}, 0.0f},
    /* eyes */
    {{0.11f, 1.07f, 0.99f}, {0.035f, 0.035f, 0.035f}, 0.0f, 0.0f, {18, 16, 14}, 0.0f},
    {{-0.11f, 1.07f, 0.99f}, {0.035f, 0.035f, 0.035f}, 0.0f, 0.0f, {18, 16, 14}, 0.0f},
    /* legs: long thin dark ellipsoids standing on y = 0 */
    {{0.24f, 0.26f, 0.42f}, {0.075f, 0.27f, 0.075f}, 0.0f, 0.0f, {50, 42, 38}, 0.0f},
    {{-0.24f, 0.26f, 0.42f}, {0.075f, 0.27f, 0.075f}, 0.0f, 0.0f, {50, 42, 38}, 0.0f},
    {{0.24f, 0.26f, -0.42f}, {0.075f, 0.27f, 0.075f}, 0.0f, 0.0f, {50, 42, 38}, 0.0f},
    {{-0.24f, 0.26f, -0.42f}, {0.075f, 0.27f, 0.075f}, 0.0f, 0.0f, {50, 42, 38}, 0.0f},
};

/* Smooth deterministic lumps on the unit sphere: a sum of a few products of sines. */
static float lumps(const float d[3]) {
    float v = sinf(9.0f * d[0] + 1.3f) * sinf(8.0f * d[1] + 0.7f) * sinf(10.0f * d[2] + 2.1f);
    v += 0.5f * sinf(17.0f * d[0] + 4.0f) * sinf(15.0f * d[2] + 1.0f) * sinf(13.0f * d[1]);
    return v;
}

static void part_vertex(float pos[3], float nrm[3], unsigned char rgb[3], const part *p, float theta, float phi) {
    float d[3] = {sinf(theta) * cosf(phi), cosf(theta), sinf(theta) * sinf(phi)};
    float bump = 1.0f + p->lump * lumps(d);
    float local[3] = {p->radii[0] * d[0] * bump, p->radii[1] * d[1] * bump, p->radii[2] * d[2] * bump};
    float n[3] = {d[0] / p->radii[0], d[1] / p->radii[1], d[2] / p->radii[2]};
    float c = cosf(p->tilt), s = sinf(p->tilt);
    float ly = local[1] * c - local[2] * s, lz = local[1] * s + local[2] * c;
    float ny = n[1] * c - n[2] * s, nz = n[1] * s + n[2] * c;
    pos[0] = p->centre[0] + local[0];
    pos[1] = p->centre[1] + ly;
    pos[2] = p->centre[2] + lz;
    float len = sqrtf(n[0] * n[0] + ny * ny + nz * nz);
    nrm[0] = n[0] / len;
    nrm[1] = ny / len;
    nrm[2] = nz / len;
    float shade = 1.0f + p->shade_jitter * lumps(d) - (p->lump > 0 ? 0.12f * (1.0f - d[1]) : 0.0f);
    for (int k = 0; k < 3; k++) {
        float v = (float)p->rgb[k] * shade;
        rgb[k] = (unsigned char)(v < 0 ? 0 : v > 255 ? 255 : v);
    }
}

/* A UV sphere of `rings` latitude bands and 2*rings longitude segments: closed, outward facing. */
static void emit_part(vw_mesh *m, int *v, int *t, const part *p, int rings) {
    int segs = 2 * rings, base = *v;
    for (int i = 0; i <= rings; i++) {
        for (int j = 0; j < segs; j++) {
            float theta = (float)M_PI * (float)i / (float)rings, phi = 2.0f * (float)M_PI * (float)j / (float)segs;
            part_vertex(m->positions + 3 * *v, m->normals + 3 * *v, m->colors + 3 * *v, p, theta, phi);
            (*v)++;
        }
    }
    for (int i = 0; i < rings; i++) {
        for (int j = 0; j < segs; j++) {
            uint32_t a = (uint32_t)(base + i * segs + j), b = (uint32_t)(base + i * segs + (j + 1) % segs);
            uint32_t c = a + (uint32_t)segs, d = b + (uint32_t)segs;
            uint32_t *ix = m->indices + 3 * *t;
            if (i > 0) {
                ix[0] = a;
                ix[1] = b;
                ix[2] = c;
                ix += 3;
                (*t)++;
            }
            if (i < rings - 1) {
                ix[0] = b;
                ix[1] = d;
                ix[2] = c;
                (*t)++;
            }
        }
    }
}

vw_status vw_demo_sheep_mesh(vw_mesh *out, int detail, vw_error *err) {
    int rings = detail < 4 ? 4 : detail;
    int segs = 2 * rings;
    int nv = N_PARTS * (rings + 1) * segs, nt = N_PARTS * 2 * segs * (rings - 1);
    vw_status s = vw_mesh_alloc(out, nv, nt, err);
    if (s != VW_OK) return s;
    int v = 0, t = 0;
    for (int k = 0; k < N_PARTS; k++) {
        emit_part(out, &v, &t, &sheep_parts[k], rings);
    }
    out->n_vertices = v;
    out->n_triangles = t;
    return VW_OK;
}
