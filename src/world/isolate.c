/* isolate.c: automatic subject isolation (isolate.h, vw_isolate): keep the object the cameras look
 * at, drop floaters and the far background, with no hand-drawn crop box (the paper's limitation,
 * section 4.4). Six steps, each on what the previous left:
 *
 *   1. seen:       a Gaussian stays when it lies in front of the camera and inside the frame in at
 *                  least VW_ISOLATE_SEEN of the views (what most cameras do not see is not the
 *                  subject: background beside the views, floaters behind the cameras);
 *   2. centre:     what the cameras look at. In every view, the central VW_ISOLATE_CENTRAL of the
 *                  frame (of the width and of the height) is cut into cells of 1/VW_ISOLATE_GRID of
 *                  the width; in each cell the VW_ISOLATE_HIT_RANK-th nearest opaque Gaussian is the
 *                  surface that cell sees (the rank skips a lone floater in front); the nearer
 *                  VW_ISOLATE_NEAR_SHARE of a view's cells count (the subject is in front of what
 *                  is seen around it: all the hits put the fox's centre 0.67 further back, half
 *                  way to the wall). The subject's centre is the coordinate-wise median of these
 *                  surface hits over all views, its extent the VW_ISOLATE_HIT_QUANTILE quantile
 *                  of the hits' distances to it. (The
 *                  least-squares point nearest the optical axes is not the subject: on the fox the
 *                  cameras turn about a point 1.5 behind the head's surface, in the wall.)
 *   3. region:     a sphere about the centre, VW_ISOLATE_RADIUS_FACTOR times that extent;
 *   4. background: the dominant plane (RANSAC over the opaque Gaussians within
 *                  VW_ISOLATE_PLANE_REACH radii) is a wall or a table and not part of the subject
 *                  when it is behind the centre for nearly every camera and reaches well past the
 *                  subject's surface hits (a subject's own flat base stays within them); then what
 *                  lies on it or behind it goes;
 *   5. floaters:   statistical outlier removal on what is left (PCL's SOR, outliers.h);
 *   6. pieces:     connected components on a grid whose cell follows the points' spacing, and
 *                  is at least 1/VW_ISOLATE_CC_CELLS of the radius (components.c); pieces under VW_ISOLATE_CC_KEEP of
 * the biggest go (floaters that hold together, which SOR keeps), and so do pieces that hold under
 * VW_ISOLATE_CC_HITS of the surface hits of step 2 that the most looked-at piece holds (what the
 * views' centres do not look at is not the subject, however big: a phone capture's sky, which the
 * splat fakes with a cloud of pale Gaussians above the subject). Without cameras only steps 5 and 6 run. Deterministic:
 * RANSAC draws from a fixed-seed generator.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "core/sort.h"
#include "world/components.h"
#include "world/isolate.h"
#include "world/outliers.h"

/* Step 1: share of the views that must see a Gaussian. Half: of the hand-set fox box's 4,559
 * Gaussians none is in the frame of fewer than 40 % of the 50 views, 2 % of 40-50 % (close-ups cut
 * parts of the head off). */
#define VW_ISOLATE_SEEN 0.5f
/* Step 2: the central window (photographers centre their subject), its cell size (1/32 of the
 * width: 34 px cells on the fox's 1080 px), the rank of the hit in a cell, the opacity that makes a
 * Gaussian a surface (an opaque one: alpha 1/2 at its centre), and the extent's quantile. */
#define VW_ISOLATE_CENTRAL 0.5f
#define VW_ISOLATE_GRID 32
#define VW_ISOLATE_HIT_RANK 3
#define VW_ISOLATE_OPAQUE 0.5f
#define VW_ISOLATE_HIT_QUANTILE 0.9f
#define VW_ISOLATE_NEAR_SHARE 0.5f
/* The fewest hits that set a centre and an extent (a median and a 90 % quantile of fewer than 32
 * points move by a tenth of the extent from one point to the next). The scenes here gave 969
 * (COLMAP figurine, 2.1k Gaussians) to 6,268 (lego); a 200-Gaussian ring in two 64x48 views, 2. */
#define VW_ISOLATE_MIN_HITS 32
/* Step 3: the sphere's radius over the hits' extent. The hits lie on the subject's visible front
 * only: for a ball of radius a seen from one side (the fox, test_isolation_wall) their median is
 * about a/2 in front of its centre and their 90 % distance about 0.9 a, so the far side is 1.5 a /
 * 0.9 a = 1.67 extents away; 1.75 with a margin (1.25 lost 13 % of that test's subject). */
#define VW_ISOLATE_RADIUS_FACTOR 1.75f
/* Step 4: RANSAC. Plane tolerance as a share of the radius; the reach of the points it fits; the
 * share of cameras that must be on the centre's side; the share of its inliers that must lie
 * outside the hits' extent for a plane to be background (measured: the fox's wall 0.70, the
 * generated wall 1.0, a subject's own flat base 0.15, test_isolation_keeps_flat_base); the least
 * share of the points it must hold. */
/* Iterations: a plane holding the least share 0.1 of the points is missed with probability
 * (1 - 0.1^3)^4096 = 1.7 %, one holding 0.2 with 6e-15; scored on at most 2048 points. */
#define VW_ISOLATE_PLANE_ITERS 4096
#define VW_ISOLATE_PLANE_SAMPLE 2048
#define VW_ISOLATE_PLANE_TOL 0.04f
#define VW_ISOLATE_PLANE_REACH 2.0f
#define VW_ISOLATE_PLANE_CAMS 0.9f
#define VW_ISOLATE_PLANE_OUTSIDE 0.3f
#define VW_ISOLATE_PLANE_MIN_SHARE 0.1f
#define VW_ISOLATE_SEED 0x5eedu
/* What goes with the plane: what lies behind it, and in front of it up to its own thickness (this
 * quantile of its inliers' distances, times the margin; at most the RANSAC tolerance): a subject
 * standing on a thin floor keeps all but its very bottom (a fixed 0.04 radii cut 8 % of a
 * generated subject's shell, test_subject.c). */
#define VW_ISOLATE_CUT_QUANTILE 0.95f
#define VW_ISOLATE_CUT_MARGIN 1.5f
#define VW_ISOLATE_REFINE_ITERS 3
/* Step 6: the connected pieces' cell: this many times the median distance of a point to its
 * VW_OUTLIER_NEIGHBOURS nearest (from SOR: the cell follows the splat's density; r/16 split the
 * sparse lego splat here into pieces, 110 of its 496 Gaussians lost), and at least the sphere's
 * radius over VW_ISOLATE_CC_CELLS (the median spacing of a clumpy splat is far below the gaps
 * inside its subject: the fox's Gaussians copied 44 times with 0.02 of jitter lost 16 % of the
 * kept as pieces). On the fox r/8 to r/32 split off the same 24-Gaussian floater by the picture
 * frame and nothing else. The least size of a kept piece is a share of the biggest. */
#define VW_ISOLATE_CC_KNN 2.0f
#define VW_ISOLATE_CC_CELLS 16.0f
#define VW_ISOLATE_CC_KEEP 0.05f
/* Step 6's second rule: on the phone demo the cloud above the sheep (226 Gaussians, 5.1 % of the
 * sheep's piece) holds 3 of the 4,383 hits (0.07 % of the sheep's 4,192); the pieces the fox, the
 * figurine and the demo keep hold all but none of theirs. */
#define VW_ISOLATE_CC_HITS 0.05f

static void cam_center(double c[3], const vw_camera *cam) {
    for (int a = 0; a < 3; a++)
        c[a] = -(cam->R[a] * cam->t[0] + cam->R[3 + a] * cam->t[1] + cam->R[6 + a] * cam->t[2]);
}

/* Projects p into cam: returns 0 when behind the camera, else 1 with pixel (u, v) and depth z. */
static int project(double *u, double *v, double *z, const vw_camera *c, const float *p) {
    double q[3];
    for (int a = 0; a < 3; a++)
        q[a] = c->R[3 * a] * p[0] + c->R[3 * a + 1] * p[1] + c->R[3 * a + 2] * p[2] + c->t[a];
    if (!(q[2] > 0)) return 0;
    *u = c->fx * q[0] / q[2] + c->cx, *v = c->fy * q[1] / q[2] + c->cy, *z = q[2];
    return 1;
}

/* Step 1: keeps the Gaussians in front and inside the frame of at least VW_ISOLATE_SEEN of views. */
static int filter_seen(int *keep, int m, const float *mu, const vw_camera *cams, int n_cams) {
    int need = (int)ceilf(VW_ISOLATE_SEEN * n_cams), w = 0;
    for (int t = 0; t < m; t++) {
        int seen = 0;
        for (int i = 0; i < n_cams && seen < need; i++) {
            double u, v, z;
            if (project(&u, &v, &z, &cams[i], mu + 3 * keep[t]))
                seen += u >= 0 && u < cams[i].width && v >= 0 && v < cams[i].height;
        }
        if (seen >= need) keep[w++] = keep[t];
    }
    return w;
}

/* One cell's VW_ISOLATE_HIT_RANK nearest depths and their Gaussians. */
typedef struct hit_cell {
    float z[VW_ISOLATE_HIT_RANK];
    int idx[VW_ISOLATE_HIT_RANK];
    int n;
} hit_cell;

static void cell_insert(hit_cell *c, float z, int idx) {
    int s;
    if (c->n < VW_ISOLATE_HIT_RANK)
        s = c->n++;
    else if (z < c->z[VW_ISOLATE_HIT_RANK - 1])
        s = VW_ISOLATE_HIT_RANK - 1;
    else
        return;
    while (s > 0 && c->z[s - 1] > z)
        c->z[s] = c->z[s - 1], c->idx[s] = c->idx[s - 1], s--;
    c->z[s] = z, c->idx[s] = idx;
}

/* Step 2: the surface hits of every view's central cells, appended to hits [cap][3], and counted
 * per Gaussian in per_gaussian (may be NULL). Returns their count, or -1 without memory. */
static int central_hits(float **hits_out, int *per_gaussian, const int *keep, int m, const float *mu,
                        const float *op_logit, const vw_camera *cams, int n_cams) {
    int cap = 0;
    float *hits = NULL;
    int n_hits = 0;
    for (int i = 0; i < n_cams; i++) {
        const vw_camera *c = &cams[i];
        double cell = (double)c->width / VW_ISOLATE_GRID;
        double u0 = 0.5 * c->width * (1 - VW_ISOLATE_CENTRAL), v0 = 0.5 * c->height * (1 - VW_ISOLATE_CENTRAL);
        int gw = (int)ceil(VW_ISOLATE_CENTRAL * c->width / cell), gh = (int)ceil(VW_ISOLATE_CENTRAL * c->height / cell);
        if (gw < 1 || gh < 1) continue;
        hit_cell *cells = calloc((size_t)gw * gh, sizeof *cells);
        if (!cells) {
            free(hits);
            return -1;
        }
        for (int t = 0; t < m; t++) {
            int g = keep[t];
            if (vw_sigmoidf(op_logit[g]) < VW_ISOLATE_OPAQUE) continue;
            double u, v, z;
            if (!project(&u, &v, &z, c, mu + 3 * g)) continue;
            int cx = (int)floor((u - u0) / cell), cy = (int)floor((v - v0) / cell);
            if (cx < 0 || cy < 0 || cx >= gw || cy >= gh) continue;
            cell_insert(&cells[cy * gw + cx], (float)z, g);
        }
        /* The nearer VW_ISOLATE_NEAR_SHARE of this view's hits: the subject is in front of what
         * the window sees around it. */
        int n_cell = 0;
        for (int k = 0; k < gw * gh; k++)
            if (cells[k].n == VW_ISOLATE_HIT_RANK) cells[n_cell++] = cells[k];
        if (n_cell == 0) {
            free(cells);
            continue;
        }
        float *zs = malloc((size_t)n_cell * sizeof *zs);
        if (!zs) {
            free(hits), free(cells);
            return -1;
        }
        for (int k = 0; k < n_cell; k++)
            zs[k] = cells[k].z[VW_ISOLATE_HIT_RANK - 1];
        qsort(zs, (size_t)n_cell, sizeof *zs, vw_cmp_float);
        float z_cut = zs[(int)(VW_ISOLATE_NEAR_SHARE * (n_cell - 1))];
        free(zs);
        for (int k = 0; k < n_cell; k++) {
            if (cells[k].z[VW_ISOLATE_HIT_RANK - 1] > z_cut) continue;
            if (n_hits == cap) {
                cap = cap ? 2 * cap : 1024;
                float *h = realloc(hits, (size_t)cap * 3 * sizeof *h);
                if (!h) {
                    free(hits), free(cells);
                    return -1;
                }
                hits = h;
            }
            int g = cells[k].idx[VW_ISOLATE_HIT_RANK - 1];
            if (per_gaussian) per_gaussian[g]++;
            memcpy(hits + 3 * n_hits++, mu + 3 * g, 3 * sizeof(float));
        }
        free(cells);
    }
    *hits_out = hits;
    return n_hits;
}

/* Coordinate-wise median of hits [n][3] into centre; returns the q-quantile distance to it. */
static float hits_centre(float centre[3], const float *hits, int n, float *tmp) {
    for (int a = 0; a < 3; a++) {
        for (int k = 0; k < n; k++)
            tmp[k] = hits[3 * k + a];
        qsort(tmp, (size_t)n, sizeof *tmp, vw_cmp_float);
        centre[a] = tmp[n / 2];
    }
    for (int k = 0; k < n; k++) {
        float e2 = 0;
        for (int a = 0; a < 3; a++)
            e2 += (hits[3 * k + a] - centre[a]) * (hits[3 * k + a] - centre[a]);
        tmp[k] = sqrtf(e2);
    }
    qsort(tmp, (size_t)n, sizeof *tmp, vw_cmp_float);
    return tmp[(int)(VW_ISOLATE_HIT_QUANTILE * (n - 1))];
}

static uint32_t lcg(uint32_t *s) {
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

/* Plane n.x + d = 0 through three points; returns 0 when they are (nearly) collinear. */
static int plane_of(float pl[4], const float *a, const float *b, const float *c) {
    float e[3], f[3], n[3];
    for (int k = 0; k < 3; k++)
        e[k] = b[k] - a[k], f[k] = c[k] - a[k];
    n[0] = e[1] * f[2] - e[2] * f[1], n[1] = e[2] * f[0] - e[0] * f[2], n[2] = e[0] * f[1] - e[1] * f[0];
    float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 1e-12f)) return 0;
    for (int k = 0; k < 3; k++)
        pl[k] = n[k] / len;
    pl[3] = -(pl[0] * a[0] + pl[1] * a[1] + pl[2] * a[2]);
    return 1;
}

static float plane_dist(const float pl[4], const float *p) {
    return pl[0] * p[0] + pl[1] * p[1] + pl[2] * p[2] + pl[3];
}

/* Least-squares refit of the plane pl to the points of pts [n][3] within tol of it (the RANSAC
 * winner passes through three samples only), keeping its orientation. */
static void refine_plane(float pl[4], const float *pts, int n, float tol) {
    for (int iter = 0; iter < VW_ISOLATE_REFINE_ITERS; iter++) {
        double c[3] = {0, 0, 0}, cov[9] = {0};
        int m = 0;
        for (int k = 0; k < n; k++)
            if (fabsf(plane_dist(pl, pts + 3 * k)) <= tol) {
                for (int a = 0; a < 3; a++)
                    c[a] += pts[3 * k + a];
                m++;
            }
        if (m < 3) return;
        for (int a = 0; a < 3; a++)
            c[a] /= m;
        for (int k = 0; k < n; k++)
            if (fabsf(plane_dist(pl, pts + 3 * k)) <= tol)
                for (int a = 0; a < 3; a++)
                    for (int b = 0; b < 3; b++)
                        cov[3 * a + b] += (pts[3 * k + a] - c[a]) * (pts[3 * k + b] - c[b]);
        double vals[3], vecs[9], nv[3];
        vw_sym3_eigen(vals, vecs, cov);
        for (int a = 0; a < 3; a++)
            nv[a] = vecs[3 * a]; /* the smallest eigenvalue's */
        double side = nv[0] * pl[0] + nv[1] * pl[1] + nv[2] * pl[2] < 0 ? -1 : 1;
        for (int a = 0; a < 3; a++)
            pl[a] = (float)(side * nv[a]);
        pl[3] = -(float)(pl[0] * c[0] + pl[1] * c[1] + pl[2] * c[2]);
    }
}

/* The VW_ISOLATE_CUT_QUANTILE quantile of |distance| to the plane over the points of pts [n][3]
 * within tol of it (the plane's own thickness); tol when there are none. */
static float inlier_quantile(const float pl[4], const float *pts, int n, float tol) {
    float *d = malloc((size_t)n * sizeof *d);
    if (!d) return tol;
    int m = 0;
    for (int k = 0; k < n; k++) {
        float a = fabsf(plane_dist(pl, pts + 3 * k));
        if (a <= tol) d[m++] = a;
    }
    float q = tol;
    if (m > 0) {
        qsort(d, (size_t)m, sizeof *d, vw_cmp_float);
        q = d[(int)(VW_ISOLATE_CUT_QUANTILE * (m - 1))];
    }
    free(d);
    return q;
}

/* Step 4: finds the background plane among pts [n][3] (opaque Gaussians near the subject);
 * returns 1 with pl oriented so the centre is on its positive side, else 0. */
static int background_plane(float pl[4], float *thickness, const float *pts, int n, const float centre[3], float radius,
                            float extent, const vw_camera *cams, int n_cams) {
    if (n < 3) return 0;
    float tol = VW_ISOLATE_PLANE_TOL * radius, best[4] = {0};
    /* Candidates are scored on an evenly strided sample: the cost does not grow with the splat. */
    int stride = n > VW_ISOLATE_PLANE_SAMPLE ? (n + VW_ISOLATE_PLANE_SAMPLE - 1) / VW_ISOLATE_PLANE_SAMPLE : 1;
    int best_in = 0;
    uint32_t seed = VW_ISOLATE_SEED;
    for (int it = 0; it < VW_ISOLATE_PLANE_ITERS; it++) {
        int a = (int)(lcg(&seed) % (uint32_t)n), b = (int)(lcg(&seed) % (uint32_t)n),
            c = (int)(lcg(&seed) % (uint32_t)n);
        float p[4];
        if (a == b || b == c || a == c || !plane_of(p, pts + 3 * a, pts + 3 * b, pts + 3 * c)) continue;
        int in = 0;
        for (int k = 0; k < n; k += stride)
            in += fabsf(plane_dist(p, pts + 3 * k)) <= tol;
        if (in > best_in) best_in = in, memcpy(best, p, sizeof best);
    }
    best_in = 0;
    for (int k = 0; k < n; k++)
        best_in += fabsf(plane_dist(best, pts + 3 * k)) <= tol;
    if (best_in < VW_ISOLATE_PLANE_MIN_SHARE * n) return 0;
    refine_plane(best, pts, n, tol);
    float side = plane_dist(best, centre);
    if (!(fabsf(side) > tol)) return 0; /* the centre is on the plane: a subject's own face */
    if (side < 0)
        for (int k = 0; k < 4; k++)
            best[k] = -best[k];
    int front = 0;
    for (int i = 0; i < n_cams; i++) {
        double cc[3];
        cam_center(cc, &cams[i]);
        float c[3] = {(float)cc[0], (float)cc[1], (float)cc[2]};
        front += plane_dist(best, c) > 0;
    }
    if (front < VW_ISOLATE_PLANE_CAMS * n_cams) return 0;
    int outside = 0;
    for (int k = 0; k < n; k++)
        if (fabsf(plane_dist(best, pts + 3 * k)) <= tol)
            outside += vw_vec3_dist2(pts + 3 * k, centre) > extent * extent;
    if (outside < VW_ISOLATE_PLANE_OUTSIDE * best_in) return 0;
    memcpy(pl, best, sizeof best);
    *thickness = fminf(tol, VW_ISOLATE_CUT_MARGIN * inlier_quantile(best, pts, n, tol));
    return 1;
}

/* Keeps, at the front of hits [n][3], those more than tol above the plane (on the centre's side);
 * returns their count. */
static int hits_off_plane(float *hits, int n, const float pl[4], float tol) {
    int w = 0;
    for (int k = 0; k < n; k++)
        if (plane_dist(pl, hits + 3 * k) > tol) memmove(hits + 3 * w++, hits + 3 * k, 3 * sizeof *hits);
    return w;
}

/* The centre and extent of hits [n][3] into st; returns -1 without memory. */
static int refit_centre(vw_isolate_stats *st, const float *hits, int n, int m) {
    float *tmp = malloc((size_t)(n > m ? n : m) * 3 * sizeof *tmp);
    if (!tmp) return -1;
    st->extent = hits_centre(st->center, hits, n, tmp);
    free(tmp);
    return 0;
}

/* Steps 1-4 with cameras, step 2's hits counted per Gaussian into hit_count (may be NULL); returns
 * the new count or -1 without memory. */
static int isolate_region(int *keep, int m, vw_isolate_stats *st, const float *mu, const float *op,
                          const vw_camera *cams, int n_cams, float radius_set, int *hit_count) {
    int m0 = m;
    m = filter_seen(keep, m, mu, cams, n_cams);
    st->n_unseen += m0 - m;
    if (m == 0) return 0;
    float *hits = NULL;
    int n_hits = central_hits(&hits, hit_count, keep, m, mu, op, cams, n_cams);
    if (n_hits < 0) return -1;
    st->n_hits = n_hits;
    if (n_hits < VW_ISOLATE_MIN_HITS) {
        /* Too little seen in the views' centres to tell the subject's extent: no sphere or plane
         * (keeping too much beats losing the subject), unless a radius is set: then about the
         * look-at point. */
        free(hits);
        hits = NULL;
        if (vw_cameras_focus(st->center, cams, n_cams, NULL) != VW_OK || !(radius_set > 0)) {
            memset(st->center, 0, sizeof st->center);
            return m;
        }
    } else {
        float *tmp = malloc((size_t)(n_hits > m ? n_hits : m) * 3 * sizeof *tmp);
        if (!tmp) {
            free(hits);
            return -1;
        }
        st->extent = hits_centre(st->center, hits, n_hits, tmp);
        free(tmp);
    }
    float r = radius_set > 0 ? radius_set : VW_ISOLATE_RADIUS_FACTOR * st->extent;
    st->radius = r;
    /* Step 4 before 3, on the wider reach: the plane must be seen extending past the sphere. */
    float *pts = malloc((size_t)m * 3 * sizeof *pts);
    if (!pts) {
        free(hits);
        return -1;
    }
    int np = 0;
    float reach2 = VW_ISOLATE_PLANE_REACH * r * VW_ISOLATE_PLANE_REACH * r;
    for (int t = 0; t < m; t++) {
        const float *p = mu + 3 * keep[t];
        if (vw_sigmoidf(op[keep[t]]) >= VW_ISOLATE_OPAQUE && vw_vec3_dist2(p, st->center) <= reach2)
            memcpy(pts + 3 * np++, p, 3 * sizeof(float));
    }
    float cut = VW_ISOLATE_PLANE_TOL * r;
    st->has_plane =
        background_plane(st->plane, &cut, pts, np, st->center, r, st->extent > 0 ? st->extent : r, cams, n_cams);
    free(pts);
    if (st->has_plane && n_hits >= VW_ISOLATE_MIN_HITS && !(radius_set > 0)) {
        /* The views' centres see the floor or wall around the subject too: the subject is what
         * they see off that plane. */
        int n_off = hits_off_plane(hits, n_hits, st->plane, VW_ISOLATE_PLANE_TOL * r);
        if (n_off >= VW_ISOLATE_MIN_HITS && refit_centre(st, hits, n_off, m) == 0)
            r = st->radius = VW_ISOLATE_RADIUS_FACTOR * st->extent;
    }
    free(hits);
    st->plane_cut = cut;
    int w = 0, n_bg = 0;
    for (int t = 0; t < m; t++) {
        const float *p = mu + 3 * keep[t];
        if (vw_vec3_dist2(p, st->center) > r * r) continue;
        if (st->has_plane && plane_dist(st->plane, p) <= cut) {
            n_bg++;
            continue;
        }
        keep[w++] = keep[t];
    }
    st->n_background += n_bg;
    st->n_region += m - w - n_bg;
    return w;
}

/* Which of the pieces lab [n] (sizes [n_lab]) stay: at least VW_ISOLATE_CC_KEEP of the biggest,
 * and, with hit counts (hit_count per Gaussian, NULL: none), at least VW_ISOLATE_CC_HITS of the
 * most looked-at piece's hits. */
static void pieces_kept(uint8_t *kept, const int *lab, int n, const int *sizes, int n_lab, const int *keep,
                        const int *hit_count, int *hits) {
    int biggest = 0, top = 0;
    for (int l = 0; l < n_lab; l++)
        biggest = sizes[l] > biggest ? sizes[l] : biggest, hits[l] = 0;
    for (int t = 0; hit_count && t < n; t++)
        hits[lab[t]] += hit_count[keep[t]];
    for (int l = 0; l < n_lab; l++)
        top = hits[l] > top ? hits[l] : top;
    for (int l = 0; l < n_lab; l++)
        kept[l] = sizes[l] >= VW_ISOLATE_CC_KEEP * biggest && (top == 0 || hits[l] >= VW_ISOLATE_CC_HITS * top);
}

/* Step 6: keeps the pieces of keep [*m] that pieces_kept keeps. */
static vw_status drop_pieces(int *keep, int *m, vw_isolate_stats *st, const float *mu, float cell, const int *hit_count,
                             vw_error *err) {
    int n = *m;
    int *lab = malloc((size_t)n * sizeof *lab), *sizes = malloc((size_t)n * sizeof *sizes), n_lab = 0;
    int *hits = malloc((size_t)n * sizeof *hits);
    uint8_t *kept = malloc((size_t)n);
    float *cp = malloc((size_t)n * 3 * sizeof *cp);
    vw_status s = VW_OK;
    if (!lab || !sizes || !cp || !hits || !kept)
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory to find the pieces of %d Gaussians", n);
    for (int t = 0; t < n && s == VW_OK; t++)
        memcpy(cp + 3 * t, mu + 3 * keep[t], 3 * sizeof(float));
    if (s == VW_OK) s = vw_components(lab, &n_lab, sizes, cp, n, cell, NULL, err);
    if (s == VW_OK) {
        pieces_kept(kept, lab, n, sizes, n_lab, keep, hit_count, hits);
        int w = 0;
        for (int t = 0; t < n; t++)
            if (kept[lab[t]]) keep[w++] = keep[t];
        st->n_pieces += n - w;
        st->piece_cell = cell;
        *m = w;
    }
    free(lab), free(sizes), free(cp), free(hits), free(kept);
    return s;
}

vw_status vw_cameras_focus(float focus[3], const vw_camera *cams, int n_cams, vw_error *err) {
    /* Minimise sum_i |(I - d_i d_i^T)(x - c_i)|^2: (sum A_i) x = sum A_i c_i, A_i = I - d_i d_i^T. */
    double A[9] = {0}, b[3] = {0};
    if (n_cams < 2)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "%d camera%s: a look-at point needs at least 2", n_cams,
                            n_cams == 1 ? "" : "s");
    for (int i = 0; i < n_cams; i++) {
        double c[3], d[3];
        cam_center(c, &cams[i]);
        /* The optical axis (camera +z) in the world is row 2 of the world-to-camera rotation. */
        for (int a = 0; a < 3; a++)
            d[a] = cams[i].R[6 + a];
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int a = 0; a < 3; a++)
            d[a] /= n;
        for (int r = 0; r < 3; r++)
            for (int s = 0; s < 3; s++) {
                double a = (r == s) - d[r] * d[s];
                A[3 * r + s] += a;
                b[r] += a * c[s];
            }
    }
    double det =
        A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
    double tr = A[0] + A[4] + A[8];
    if (!(fabs(det) > 1e-9 * tr * tr * tr))
        return vw_error_set(err, VW_ERR_VALUE, NULL,
                            "the %d cameras look along parallel axes: no point is nearest them all", n_cams);
    double inv[9] = {
        A[4] * A[8] - A[5] * A[7], A[2] * A[7] - A[1] * A[8], A[1] * A[5] - A[2] * A[4],
        A[5] * A[6] - A[3] * A[8], A[0] * A[8] - A[2] * A[6], A[2] * A[3] - A[0] * A[5],
        A[3] * A[7] - A[4] * A[6], A[1] * A[6] - A[0] * A[7], A[0] * A[4] - A[1] * A[3],
    };
    for (int r = 0; r < 3; r++)
        focus[r] = (float)((inv[3 * r] * b[0] + inv[3 * r + 1] * b[1] + inv[3 * r + 2] * b[2]) / det);
    return VW_OK;
}

vw_status vw_isolate(int *keep, int *n, vw_isolate_stats *st, const vw_gaussians *g, const vw_camera *cams, int n_cams,
                     float radius, float outlier_std, vw_error *err) {
    const float *mu = vw_means(g), *op = vw_opacity(g);
    int m = *n;
    if (m == 0) return VW_OK;
    int *hit_count = NULL;
    if (cams && n_cams >= 2) {
        hit_count = calloc((size_t)g->n, sizeof *hit_count);
        m = hit_count ? isolate_region(keep, m, st, mu, op, cams, n_cams, radius, hit_count) : -1;
        if (m < 0) {
            free(hit_count);
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory to isolate %d Gaussians", *n);
        }
    }
    if (m == 0) {
        free(hit_count);
        *n = 0;
        return VW_OK;
    }
    float *pts = malloc((size_t)m * 3 * sizeof *pts), knn = 0;
    uint8_t *drop = malloc((size_t)m);
    if (!pts || !drop) {
        free(pts), free(drop), free(hit_count);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the outlier filter");
    }
    for (int t = 0; t < m; t++)
        memcpy(pts + 3 * t, mu + 3 * keep[t], 3 * sizeof(float));
    vw_status s = vw_outliers(drop, &knn, pts, m, outlier_std > 0 ? outlier_std : VW_OUTLIER_STD_DEFAULT, NULL, err);
    if (s != VW_OK) {
        free(pts), free(drop), free(hit_count);
        return s;
    }
    int w = 0;
    for (int t = 0; t < m; t++)
        if (!drop[t]) keep[w++] = keep[t];
    st->n_outlier += m - w;
    free(pts), free(drop);
    float cell = fmaxf(VW_ISOLATE_CC_KNN * knn, st->radius / VW_ISOLATE_CC_CELLS);
    if (w > 0 && cell > 0)
        s = drop_pieces(keep, &w, st, mu, cell, st->n_hits >= VW_ISOLATE_MIN_HITS ? hit_count : NULL, err);
    free(hit_count);
    if (s != VW_OK) return s;
    *n = w;
    return VW_OK;
}
