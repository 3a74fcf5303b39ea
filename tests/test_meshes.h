/* test_meshes.h: meshes the world, render and export tests make for themselves (a coloured box and
 * an icosphere), and a small catalog of them, so those tests do not wait for the built-in catalog.
 * Allocated with malloc; free with tm_catalog_free. */
#ifndef VW_TEST_MESHES_H
#define VW_TEST_MESHES_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "veggie/catalog.h"

static int tm_mesh_alloc(vw_mesh *m, int nv, int nt) {
    m->n_vertices = nv;
    m->n_triangles = nt;
    m->positions = calloc((size_t)nv * 3, sizeof(float));
    m->normals = calloc((size_t)nv * 3, sizeof(float));
    m->colors = calloc((size_t)nv * 3, 1);
    m->indices = calloc((size_t)nt * 3, sizeof(uint32_t));
    return m->positions && m->normals && m->colors && m->indices ? 0 : -1;
}

static void tm_mesh_free(vw_mesh *m) {
    free(m->positions), free(m->normals), free(m->colors), free(m->indices);
    memset(m, 0, sizeof *m);
}

/* An axis-aligned box of size sx, sy, sz centred at 0: 24 vertices (flat normals), faces coloured
 * by axis (x red, y green, z blue; the negative side darker). */
static int tm_box(vw_mesh *m, float sx, float sy, float sz) {
    if (tm_mesh_alloc(m, 24, 12)) return -1;
    float h[3] = {sx / 2, sy / 2, sz / 2};
    for (int f = 0; f < 6; f++) {
        int ax = f / 2, sg = f % 2 ? -1 : 1, u = (ax + 1) % 3, w = (ax + 2) % 3;
        static const int cu[4] = {-1, 1, 1, -1}, cw[4] = {-1, -1, 1, 1};
        for (int c = 0; c < 4; c++) {
            float *p = m->positions + 3 * (4 * f + c), *n = m->normals + 3 * (4 * f + c);
            uint8_t *col = m->colors + 3 * (4 * f + c);
            p[ax] = sg * h[ax];
            p[u] = cu[c] * h[u] * sg; /* flip the winding with the side: counter-clockwise outside */
            p[w] = cw[c] * h[w];
            n[ax] = (float)sg;
            col[ax] = sg > 0 ? 230 : 150;
            col[u] = col[w] = 40;
        }
        uint32_t b = 4 * f, *t = m->indices + 6 * f;
        t[0] = b, t[1] = b + 1, t[2] = b + 2, t[3] = b, t[4] = b + 2, t[5] = b + 3;
    }
    return 0;
}

/* A unit-radius icosphere subdivided `levels` times (20 * 4^levels triangles), one colour. */
static int tm_icosphere(vw_mesh *m, int levels, uint8_t r, uint8_t g, uint8_t b) {
    const float t = (1.0f + sqrtf(5.0f)) / 2.0f;
    float base[12][3] = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    static const uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                          {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                          {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                          {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    int nt = 20, nv = 12;
    for (int l = 0; l < levels; l++)
        nv += nt * 3, nt *= 4;
    float *pos = malloc((size_t)nv * 3 * sizeof *pos);
    uint32_t *idx = malloc((size_t)nt * 3 * sizeof *idx), *tmp = malloc((size_t)nt * 3 * sizeof *tmp);
    if (!pos || !idx || !tmp) return free(pos), free(idx), free(tmp), -1;
    memcpy(pos, base, sizeof base);
    memcpy(idx, faces, sizeof faces);
    int cv = 12, ct = 20;
    for (int l = 0; l < levels; l++) {
        /* Midpoints are made per triangle (not shared): the same endpoints give the same point, so
         * the surface stays closed; simple, and enough for tests. */
        int nt2 = 0;
        for (int f = 0; f < ct; f++) {
            uint32_t a = idx[3 * f], bb = idx[3 * f + 1], c = idx[3 * f + 2], mid[3];
            uint32_t e[3][2] = {{a, bb}, {bb, c}, {c, a}};
            for (int k = 0; k < 3; k++) {
                float *p = pos + 3 * cv;
                for (int q = 0; q < 3; q++)
                    p[q] = 0.5f * (pos[3 * e[k][0] + q] + pos[3 * e[k][1] + q]);
                mid[k] = (uint32_t)cv++;
            }
            uint32_t nf[4][3] = {
                {a, mid[0], mid[2]}, {bb, mid[1], mid[0]}, {c, mid[2], mid[1]}, {mid[0], mid[1], mid[2]}};
            memcpy(tmp + 3 * nt2, nf, sizeof nf);
            nt2 += 4;
        }
        memcpy(idx, tmp, (size_t)nt2 * 3 * sizeof *idx);
        ct = nt2;
    }
    if (tm_mesh_alloc(m, cv, ct)) return free(pos), free(idx), free(tmp), -1;
    for (int v = 0; v < cv; v++) {
        float *p = pos + 3 * v, n = sqrtf(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int q = 0; q < 3; q++)
            m->positions[3 * v + q] = m->normals[3 * v + q] = p[q] / n;
        m->colors[3 * v] = r, m->colors[3 * v + 1] = g, m->colors[3 * v + 2] = b;
    }
    memcpy(m->indices, idx, (size_t)ct * 3 * sizeof *idx);
    free(pos), free(idx), free(tmp);
    return 0;
}

static void tm_fill_extents(vw_vegetable *v) {
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f}, c[3] = {0, 0, 0};
    for (int i = 0; i < v->mesh.n_vertices; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fminf(lo[a], v->mesh.positions[3 * i + a]);
            hi[a] = fmaxf(hi[a], v->mesh.positions[3 * i + a]);
            c[a] += v->mesh.colors[3 * i + a] / 255.0f;
        }
    for (int a = 0; a < 3; a++) {
        v->extents[a] = hi[a] - lo[a];
        v->mean_color[a] = c[a] / (v->mesh.n_vertices ? v->mesh.n_vertices : 1);
    }
}

/* A two-vegetable catalog: 0 "box" (sizes 2, 1, 0.5), 1 "ball" (an icosphere, radius 1, orange);
 * the ball has a low-detail mesh too. */
static int tm_catalog(vw_catalog *c) {
    c->n = 2;
    c->items = calloc(2, sizeof *c->items);
    if (!c->items) return -1;
    strcpy(c->items[0].name, "box");
    strcpy(c->items[1].name, "ball");
    if (tm_box(&c->items[0].mesh, 2.0f, 1.0f, 0.5f)) return -1;
    if (tm_icosphere(&c->items[1].mesh, 3, 240, 140, 30)) return -1;
    if (tm_icosphere(&c->items[1].mesh_low, 1, 240, 140, 30)) return -1;
    for (int i = 0; i < 2; i++)
        tm_fill_extents(&c->items[i]);
    return 0;
}

static void tm_catalog_free(vw_catalog *c) {
    for (int i = 0; i < c->n; i++)
        tm_mesh_free(&c->items[i].mesh), tm_mesh_free(&c->items[i].mesh_low);
    free(c->items);
    c->items = NULL;
    c->n = 0;
}

#endif
