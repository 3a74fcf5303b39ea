/* init.c: initial Gaussians from points or at random; k nearest neighbours on a uniform grid.
 *
 * The grid has about one point per cell. For each point the search visits shells of cells around
 * its own cell, r = 0, 1, 2, ...; once the k-th best distance is at most r * cell (every point
 * outside the visited shells is farther than that), the answer is final.
 */
#include "train/init.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"

#define GRID_MAX_DIM 1024 /* cells per axis */
#define KNN_MAX 16

typedef struct grid {
    int dim[3];
    float lo[3], cell;
    int *start; /* [cells + 1] first point of each cell in `order` */
    int *order; /* [n] point indices sorted by cell */
} grid;

static long cell_of(const grid *gr, const float *p, int c[3]) {
    for (int a = 0; a < 3; a++) {
        int v = (int)((p[a] - gr->lo[a]) / gr->cell);
        c[a] = v < 0 ? 0 : (v >= gr->dim[a] ? gr->dim[a] - 1 : v);
    }
    return ((long)c[2] * gr->dim[1] + c[1]) * gr->dim[0] + c[0];
}

static int grid_build(grid *gr, const float *xyz, int n) {
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            if (xyz[3 * i + a] < lo[a]) lo[a] = xyz[3 * i + a];
            if (xyz[3 * i + a] > hi[a]) hi[a] = xyz[3 * i + a];
        }
    double ext[3], vol = 1;
    for (int a = 0; a < 3; a++) {
        ext[a] = (double)hi[a] - lo[a];
        if (ext[a] < 1e-6) ext[a] = 1e-6;
        vol *= ext[a];
    }
    double cell = cbrt(vol / n);
    for (int a = 0; a < 3; a++)
        if (ext[a] / cell > GRID_MAX_DIM) cell = ext[a] / GRID_MAX_DIM;
    long cells = 1;
    for (int a = 0; a < 3; a++) {
        gr->dim[a] = (int)(ext[a] / cell) + 1;
        gr->lo[a] = lo[a];
        cells *= gr->dim[a];
    }
    while (cells > 4L * n + 64) { /* flat clouds: keep the grid's memory near n */
        cell *= 1.25;
        cells = 1;
        for (int a = 0; a < 3; a++) {
            gr->dim[a] = (int)(ext[a] / cell) + 1;
            cells *= gr->dim[a];
        }
    }
    gr->cell = (float)cell;
    gr->start = calloc((size_t)cells + 1, sizeof *gr->start);
    gr->order = malloc((size_t)n * sizeof *gr->order);
    long *of = malloc((size_t)n * sizeof *of);
    if (!gr->start || !gr->order || !of) {
        free(of);
        return -1;
    }
    int c[3];
    for (int i = 0; i < n; i++)
        gr->start[(of[i] = cell_of(gr, xyz + 3 * i, c)) + 1]++;
    for (long j = 0; j < cells; j++)
        gr->start[j + 1] += gr->start[j];
    int *fill = malloc((size_t)cells * sizeof *fill);
    if (!fill) {
        free(of);
        return -1;
    }
    memcpy(fill, gr->start, (size_t)cells * sizeof *fill);
    for (int i = 0; i < n; i++)
        gr->order[fill[of[i]]++] = i;
    free(fill);
    free(of);
    return 0;
}

/* Inserts d into the sorted list best[0..k) (largest last). */
static void insert_best(float *best, int k, float d) {
    if (d >= best[k - 1]) return;
    int j = k - 1;
    while (j > 0 && best[j - 1] > d) {
        best[j] = best[j - 1];
        j--;
    }
    best[j] = d;
}

static void visit_cell(float *best, int k, const grid *gr, const float *xyz, int self, int cx, int cy, int cz) {
    if (cx < 0 || cy < 0 || cz < 0 || cx >= gr->dim[0] || cy >= gr->dim[1] || cz >= gr->dim[2]) return;
    long cell = ((long)cz * gr->dim[1] + cy) * gr->dim[0] + cx;
    const float *p = xyz + 3 * self;
    for (int j = gr->start[cell]; j < gr->start[cell + 1]; j++) {
        int o = gr->order[j];
        if (o == self) continue;
        const float *q = xyz + 3 * o;
        float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        insert_best(best, k, dx * dx + dy * dy + dz * dz);
    }
}

vw_status vw_knn_mean_distance(float *out, const float *xyz, int n, int k, vw_error *err) {
    if (n <= 0) return VW_OK;
    if (k > n - 1) k = n - 1;
    if (k > KNN_MAX) k = KNN_MAX;
    grid gr = {0};
    if (grid_build(&gr, xyz, n) != 0) {
        free(gr.start);
        free(gr.order);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the neighbour grid for %d points", n);
    }
    int max_r = gr.dim[0] > gr.dim[1] ? gr.dim[0] : gr.dim[1];
    if (gr.dim[2] > max_r) max_r = gr.dim[2];
    float lone = VW_INIT_LONE_DIST * gr.cell *
                 sqrtf((float)(gr.dim[0] * gr.dim[0] + gr.dim[1] * gr.dim[1] + gr.dim[2] * gr.dim[2]));
    for (int i = 0; i < n; i++) {
        if (k == 0) {
            out[i] = lone;
            continue;
        }
        float best[KNN_MAX];
        for (int j = 0; j < k; j++)
            best[j] = FLT_MAX;
        int c[3];
        cell_of(&gr, xyz + 3 * i, c);
        for (int r = 0; r <= max_r; r++) {
            for (int z = -r; z <= r; z++)
                for (int y = -r; y <= r; y++) {
                    int on_face = z == -r || z == r || y == -r || y == r;
                    for (int x = -r; x <= r; x += (on_face ? 1 : 2 * r > 0 ? 2 * r : 1))
                        visit_cell(best, k, &gr, xyz, i, c[0] + x, c[1] + y, c[2] + z);
                }
            float reach = (float)r * gr.cell;
            if (best[k - 1] <= reach * reach) break;
        }
        double sum = 0;
        for (int j = 0; j < k; j++)
            sum += sqrt((double)best[j]);
        float d = (float)(sum / k);
        out[i] = d > VW_INIT_MIN_DIST ? d : VW_INIT_MIN_DIST;
    }
    free(gr.start);
    free(gr.order);
    return VW_OK;
}

static void set_common(vw_gaussians *g, int i) {
    float *q = vw_quats(g) + 4 * (size_t)i;
    q[0] = 1;
    q[1] = q[2] = q[3] = 0;
    vw_opacity(g)[i] = vw_logitf(VW_INIT_OPACITY);
}

static void set_color(vw_gaussians *g, int i, const float rgb[3]) {
    for (int c = 0; c < 3; c++)
        vw_sh_dc(g)[3 * (size_t)i + c] = (rgb[c] - 0.5f) / VW_SH_C0;
}

vw_status vw_init_from_points(vw_gaussians *g, const float *xyz, const uint8_t *rgb, int n, int capacity,
                              vw_error *err) {
    if (n <= 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "no points to start from");
    for (int i = 0; i < 3 * n; i++)
        if (!isfinite(xyz[i])) return vw_error_set(err, VW_ERR_VALUE, NULL, "point %d is not finite", i / 3);
    vw_status s = vw_gaussians_init(g, n, capacity, err);
    if (s != VW_OK) return s;
    float *dist = malloc((size_t)n * sizeof *dist);
    if (!dist) {
        vw_gaussians_free(g);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d distances", n);
    }
    if ((s = vw_knn_mean_distance(dist, xyz, n, VW_INIT_KNN, err)) != VW_OK) {
        free(dist);
        vw_gaussians_free(g);
        return s;
    }
    for (int i = 0; i < n; i++) {
        memcpy(vw_means(g) + 3 * (size_t)i, xyz + 3 * (size_t)i, 3 * sizeof(float));
        for (int a = 0; a < 3; a++)
            vw_log_scales(g)[3 * (size_t)i + a] = logf(dist[i]);
        set_common(g, i);
        float c[3] = {0.5f, 0.5f, 0.5f};
        if (rgb)
            for (int a = 0; a < 3; a++)
                c[a] = rgb[3 * (size_t)i + a] / 255.0f;
        set_color(g, i, c);
    }
    free(dist);
    return VW_OK;
}

vw_status vw_init_random(vw_gaussians *g, int n, const float lo[3], const float hi[3], int capacity, vw_rng *rng,
                         vw_error *err) {
    if (n <= 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "no points to start from");
    float *xyz = malloc((size_t)n * 3 * sizeof *xyz);
    uint8_t *rgb = malloc((size_t)n * 3);
    if (!xyz || !rgb) {
        free(xyz);
        free(rgb);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d random points", n);
    }
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            xyz[3 * i + a] = lo[a] + (hi[a] - lo[a]) * vw_rng_uniform(rng);
            rgb[3 * i + a] = (uint8_t)vw_rng_below(rng, 256);
        }
    vw_status s = vw_init_from_points(g, xyz, rgb, n, capacity, err);
    free(xyz);
    free(rgb);
    return s;
}

/* The ray of pixel (u, v) of c: origin o, direction d (world, not normalised). */
static void pixel_ray(double o[3], double d[3], const vw_camera *c, double u, double v) {
    const double dc[3] = {(u - c->cx) / c->fx, (v - c->cy) / c->fy, 1}; /* OpenCV axes: +z ahead */
    for (int a = 0; a < 3; a++)
        d[a] = c->R[a] * dc[0] + c->R[3 + a] * dc[1] + c->R[6 + a] * dc[2]; /* R^T dc */
    vw_camera_center(o, c);
}

/* Slab test: the ray's entry and exit of [lo, hi] (t >= 0); 0 when it misses. */
static int ray_box(double *t0, double *t1, const double o[3], const double d[3], const float lo[3], const float hi[3]) {
    double a0 = 0, a1 = DBL_MAX;
    for (int a = 0; a < 3; a++) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return 0;
            continue;
        }
        double p = (lo[a] - o[a]) / d[a], q = (hi[a] - o[a]) / d[a];
        if (p > q) {
            double x = p;
            p = q, q = x;
        }
        a0 = p > a0 ? p : a0, a1 = q < a1 ? q : a1;
    }
    *t0 = a0, *t1 = a1;
    return a1 > a0;
}

/* One point on a random pixel's ray and its colour; 0 when VW_INIT_RAY_TRIES rays missed. */
static int ray_point(float xyz[3], uint8_t rgb[3], const vw_camera *cams, const vw_image *photos, int n_views,
                     const float lo[3], const float hi[3], float depth_scale, vw_rng *rng) {
    for (int k = 0; k < VW_INIT_RAY_TRIES; k++) {
        int i = (int)vw_rng_below(rng, (uint32_t)n_views);
        const vw_camera *c = &cams[i];
        int px = (int)vw_rng_below(rng, (uint32_t)c->width), py = (int)vw_rng_below(rng, (uint32_t)c->height);
        double o[3], d[3], t0, t1;
        pixel_ray(o, d, c, px + 0.5, py + 0.5);
        if (!ray_box(&t0, &t1, o, d, lo, hi)) continue;
        double t = t0 + (t1 - t0) * depth_scale * vw_rng_uniform(rng);
        const float *p = photos[i].rgb + 3 * ((size_t)py * photos[i].width + px);
        for (int a = 0; a < 3; a++) {
            xyz[a] = (float)(o[a] + t * d[a]);
            rgb[a] = (uint8_t)lrintf(255.0f * (p[a] < 0 ? 0 : p[a] > 1 ? 1 : p[a]));
        }
        return 1;
    }
    return 0;
}

vw_status vw_init_rays(vw_gaussians *g, int n, const vw_camera *cams, const vw_image *photos, int n_views,
                       const float lo[3], const float hi[3], float depth_scale, float ray_share, int capacity,
                       vw_rng *rng, vw_error *err) {
    if (n <= 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "no points to start from");
    if (n_views <= 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "no views to cast the starting rays from");
    for (int i = 0; i < n_views; i++)
        if (photos[i].width != cams[i].width || photos[i].height != cams[i].height || cams[i].width < 1 ||
            cams[i].height < 1)
            return vw_error_set(err, VW_ERR_VALUE, NULL, "view %d: photo %dx%d, camera %dx%d", i, photos[i].width,
                                photos[i].height, cams[i].width, cams[i].height);
    float *xyz = malloc((size_t)n * 3 * sizeof *xyz);
    uint8_t *rgb = malloc((size_t)n * 3);
    if (!xyz || !rgb) {
        free(xyz), free(rgb);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d starting points", n);
    }
    for (int i = 0; i < n; i++)
        if (!(vw_rng_uniform(rng) < ray_share) ||
            !ray_point(xyz + 3 * i, rgb + 3 * i, cams, photos, n_views, lo, hi, depth_scale, rng))
            for (int a = 0; a < 3; a++) {
                xyz[3 * i + a] = lo[a] + (hi[a] - lo[a]) * vw_rng_uniform(rng);
                rgb[3 * i + a] = (uint8_t)vw_rng_below(rng, 256);
            }
    vw_status s = vw_init_from_points(g, xyz, rgb, n, capacity, err);
    free(xyz), free(rgb);
    return s;
}
