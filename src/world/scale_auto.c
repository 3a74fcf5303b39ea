/* scale_auto.c: the hull scale k from coverage matching (scale_auto.h).
 *
 * An opaque Gaussian seen along direction d leaves an alpha image whose integral (its "alpha mass")
 * is 2*pi*sqrt(det Sigma_2D), Sigma_2D the covariance projected on the view plane. A vegetable
 * scaled by k covers k^2 times its area at k = 1. Matching the two, averaged over directions, gives
 * k = sqrt(mean mass / mean area(k=1)). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "world/scale_auto.h"

static unsigned next_rand(unsigned *s) {
    *s = *s * 1664525u + 1013904223u;
    return *s;
}

static float uniform01(unsigned *s) {
    return (next_rand(s) >> 8) * (1.0f / 16777216.0f);
}

static void basis_of(float u[3], float w[3], const float d[3]) {
    float a[3] = {fabsf(d[0]) < 0.9f ? 1.0f : 0.0f, fabsf(d[0]) < 0.9f ? 0.0f : 1.0f, 0};
    u[0] = a[1] * d[2] - a[2] * d[1], u[1] = a[2] * d[0] - a[0] * d[2], u[2] = a[0] * d[1] - a[1] * d[0];
    float n = sqrtf(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int i = 0; i < 3; i++)
        u[i] /= n;
    w[0] = d[1] * u[2] - d[2] * u[1], w[1] = d[2] * u[0] - d[0] * u[2], w[2] = d[0] * u[1] - d[1] * u[0];
}

/* Area of the union of the projected triangles (xy [nv][2]) on a grid x grid raster of their box. */
static double silhouette_area(const float *xy, const vw_mesh *m, int grid, uint8_t *cov) {
    float lo[2] = {xy[0], xy[1]}, hi[2] = {xy[0], xy[1]};
    for (int v = 1; v < m->n_vertices; v++)
        for (int a = 0; a < 2; a++)
            lo[a] = fminf(lo[a], xy[2 * v + a]), hi[a] = fmaxf(hi[a], xy[2 * v + a]);
    float cw = (hi[0] - lo[0]) / grid, ch = (hi[1] - lo[1]) / grid;
    if (!(cw > 0) || !(ch > 0)) return 0;
    memset(cov, 0, (size_t)grid * grid);
    for (int t = 0; t < m->n_triangles; t++) {
        const float *p0 = xy + 2 * m->indices[3 * t], *p1 = xy + 2 * m->indices[3 * t + 1],
                    *p2 = xy + 2 * m->indices[3 * t + 2];
        float area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]);
        if (area == 0) continue;
        float sg = area > 0 ? 1.0f : -1.0f;
        int x0 = (int)((fminf(p0[0], fminf(p1[0], p2[0])) - lo[0]) / cw),
            x1 = (int)((fmaxf(p0[0], fmaxf(p1[0], p2[0])) - lo[0]) / cw);
        int y0 = (int)((fminf(p0[1], fminf(p1[1], p2[1])) - lo[1]) / ch),
            y1 = (int)((fmaxf(p0[1], fmaxf(p1[1], p2[1])) - lo[1]) / ch);
        if (x1 >= grid) x1 = grid - 1;
        if (y1 >= grid) y1 = grid - 1;
        for (int y = y0; y <= y1; y++)
            for (int x = x0; x <= x1; x++) {
                float px = lo[0] + (x + 0.5f) * cw, py = lo[1] + (y + 0.5f) * ch;
                float e0 = sg * ((p1[0] - p0[0]) * (py - p0[1]) - (p1[1] - p0[1]) * (px - p0[0]));
                float e1 = sg * ((p2[0] - p1[0]) * (py - p1[1]) - (p2[1] - p1[1]) * (px - p1[0]));
                float e2 = sg * ((p0[0] - p2[0]) * (py - p2[1]) - (p0[1] - p2[1]) * (px - p2[0]));
                if (e0 >= 0 && e1 >= 0 && e2 >= 0) cov[y * grid + x] = 1;
            }
    }
    long n = 0;
    for (int i = 0; i < grid * grid; i++)
        n += cov[i];
    return (double)n * cw * ch;
}

float vw_k_area_match(const vw_mesh *mesh, const float extents[3], const float sigma[3], int perm, vw_scale_mode mode,
                      int n_dirs, int grid, unsigned seed) {
    static const float identity[4] = {1, 0, 0, 0};
    float rot[9], scale[3];
    vw_instance_place(rot, scale, NULL, identity, sigma, extents, perm, 1.0f, mode);
    float *world = malloc((size_t)mesh->n_vertices * 3 * sizeof *world);
    float *xy = malloc((size_t)mesh->n_vertices * 2 * sizeof *xy);
    uint8_t *cov = malloc((size_t)grid * grid);
    if (!world || !xy || !cov || mesh->n_vertices == 0) {
        free(world), free(xy), free(cov);
        return 0;
    }
    for (int v = 0; v < mesh->n_vertices; v++)
        for (int r = 0; r < 3; r++) {
            float acc = 0;
            for (int c = 0; c < 3; c++)
                acc += rot[3 * r + c] * scale[c] * mesh->positions[3 * v + c];
            world[3 * v + r] = acc;
        }
    double sum_area = 0, sum_mass = 0;
    for (int k = 0; k < n_dirs; k++) {
        /* Uniform direction on the sphere (Archimedes: z uniform in [-1, 1]). */
        float z = 2 * uniform01(&seed) - 1, ph = 6.2831853f * uniform01(&seed), rr = sqrtf(fmaxf(0, 1 - z * z));
        float d[3] = {rr * cosf(ph), rr * sinf(ph), z}, u[3], w[3];
        basis_of(u, w, d);
        for (int v = 0; v < mesh->n_vertices; v++) {
            const float *p = world + 3 * v;
            xy[2 * v] = p[0] * u[0] + p[1] * u[1] + p[2] * u[2];
            xy[2 * v + 1] = p[0] * w[0] + p[1] * w[1] + p[2] * w[2];
        }
        sum_area += silhouette_area(xy, mesh, grid, cov);
        /* Sigma_2D = P diag(sigma^2) P^T with the Gaussian's axes on the world axes. */
        double a = 0, b = 0, c = 0;
        for (int j = 0; j < 3; j++) {
            double s2 = (double)sigma[j] * sigma[j];
            a += u[j] * u[j] * s2, b += u[j] * w[j] * s2, c += w[j] * w[j] * s2;
        }
        sum_mass += 2 * M_PI * sqrt(fmax(0, a * c - b * b));
    }
    free(world), free(xy), free(cov);
    return sum_area > 0 ? (float)sqrt(sum_mass / sum_area) : 0;
}
