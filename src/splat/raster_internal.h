/* raster_internal.h: the rasterizer's per-Gaussian kernels and their double-precision twins.
 *
 * Not a public interface: raster_forward.c / raster_backward.c call the float kernels, the tests
 * call both (the double twins are the oracles of the finite-difference checks). Every rule that the
 * tiled path and the reference must share (culling, guard band, radius, tile rect, the splat's
 * alpha) is written once here or beside its twin with the same constants.
 *
 * Conventions (3DGS / gsplat):
 * - Pixel (px, py) is sampled at its centre (px + 0.5, py + 0.5), in the same continuous pixel
 *   coordinates as the camera's cx, cy; the mean projects to (fx x/z + cx, fy y/z + cy) (gsplat).
 * - conic = (a, b, c) is the inverse 2D covariance [[a, b], [b, c]];
 *   power = -0.5 (a dx^2 + c dy^2) - b dx dy with (dx, dy) = mean2d - pixel centre.
 * - A Gaussian contributes to a pixel only when the pixel's 16x16 tile lies in the Gaussian's tile
 *   rect (the 3DGS rule: there is no per-pixel 3-sigma test), so the reference applies it too.
 */
#ifndef VW_RASTER_INTERNAL_H
#define VW_RASTER_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "core/gaussians.h"
#include "data/scene.h"
#include "splat/raster.h"

/* Guard band (3DGS / gsplat): the Jacobian uses x/z, y/z clamped to the frustum widened by this
 * fraction of its half-extent on each side ("1.3x the frustum"). */
#define VW_GUARD_CLAMP_FRAC 0.3f
/* Means projecting beyond the frustum widened by this fraction of its half-extent are culled
 * (twice the frustum: far beyond the clamp band, where the clamped Jacobian means little). */
#define VW_GUARD_CULL_FRAC 1.0f
/* 3DGS: the larger eigenvalue of the 2D covariance is at least mid + sqrt(0.1). */
#define VW_EIGEN_FLOOR 0.1f
/* 3DGS: the screen radius covers three standard deviations. */
#define VW_RADIUS_SIGMAS 3.0f

/* The camera in float for the tiled path, with the guard band limits resolved. */
typedef struct vw__cam {
    int width, height;
    float fx, fy, cx, cy;
    float R[9], t[3];
    double Rd[9], td[3], fxd, fyd, cxd, cyd; /* the same in double, for the projection */
    float center[3];                         /* camera centre in world coordinates, -R^T t */
    float clamp_xp, clamp_xn;                /* Jacobian clamp: -clamp_xn <= x/z <= clamp_xp */
    float clamp_yp, clamp_yn;
    float cull_xp, cull_xn; /* cull when x/z is outside [-cull_xn, cull_xp] */
    float cull_yp, cull_yn;
} vw__cam;

void vw__cam_from_camera(vw__cam *c, const vw_camera *cam);

/* One projected Gaussian: what compositing needs, plus what the backward recomputes from. */
typedef struct vw__proj {
    float mean2d[2]; /* pixels */
    float conic[3];  /* a, b, c */
    float cov2d[3];  /* with the low-pass, a b c */
    float depth;     /* camera z */
    int radius;      /* pixels; 0 when culled */
} vw__proj;

/* ---- batches: the per-Gaussian kernels run on VW__GB Gaussians at once, one per vector lane
 * (gauss_simd.h); the single-Gaussian functions below are batches of one, so the tests check the
 * code that runs. A Gaussian's result does not depend on the others in its batch. ---- */
#define VW__GB 8

/* Lanes 0..n-1 are Gaussians ids[0..n-1] (distinct), 1 <= n <= VW__GB. */
typedef struct vw__gbatch {
    int n;
    int ids[VW__GB];
} vw__gbatch;

/* What the kernels read, arrays indexed by Gaussian in the layout of vw_gaussians:
 * means [][3], log_scales [][3], quats [][4], dc [][3], rest [][15][3]. */
typedef struct vw__gparams {
    const float *means, *log_scales, *quats, *dc, *rest;
} vw__gparams;

/* The same layout for the gradients the backwards accumulate into. */
typedef struct vw__ggrads {
    float *means, *log_scales, *quats, *dc, *rest;
} vw__ggrads;

/* vw__project of each lane: p[l] (l < b->n) for Gaussian ids[l] (project_forward.c). */
void vw__project_batch(vw__proj *p, const vw__gbatch *b, const vw__gparams *g, const vw__cam *c);

/* vw__project_backward of each lane (project_backward.c): lane l's dL/dmean2d (x, y) then
 * dL/dconic (a, b, c) are the 5 floats at d_2d + l * d_stride; accumulates into d's means,
 * log_scales and quats. */
void vw__project_backward_batch(const vw__ggrads *d, const vw__gbatch *b, const float *d_2d, int d_stride,
                                const vw__gparams *g, const vw__cam *c);

/* vw__sh_color of each lane (sh_forward.c), the direction mean - center: rgb[l], and
 * clamped[ids[l]] gets the clamp bits. */
void vw__sh_color_batch(float (*rgb)[3], uint8_t *clamped, const vw__gbatch *b, int degree, const float center[3],
                        const vw__gparams *g);

/* vw__sh_color_backward of each lane (sh_backward.c): lane l's dL/drgb is d_rgb + l * d_stride,
 * its clamp bits clamped[ids[l]]; accumulates into d's dc, rest (first (degree+1)^2 - 1
 * coefficients) and means (the direction's gradient). */
void vw__sh_color_backward_batch(const vw__ggrads *d, const vw__gbatch *b, const float *d_rgb, int d_stride,
                                 const uint8_t *clamped, int degree, const float center[3], const vw__gparams *g);

/* EWA projection of one Gaussian (project_forward.c). Returns 0 (radius 0) when culled: z below
 * the near plane, the mean outside the cull band, or a singular 2D covariance. The tile rect is
 * not looked at here. */
int vw__project(vw__proj *p, const float mean[3], const float log_scale[3], const float quat[4], const vw__cam *c);

/* Backward of vw__project (project_backward.c): from dL/dmean2d and dL/dconic accumulates into
 * d_mean, d_log_scale, d_quat. Only for Gaussians vw__project kept. */
void vw__project_backward(float d_mean[3], float d_log_scale[3], float d_quat[4], const float d_mean2d[2],
                          const float d_conic[3], const float mean[3], const float log_scale[3], const float quat[4],
                          const vw__cam *c);

/* SH colour of degree `degree` (0..3) in direction dir = mean - camera centre (not normalised),
 * + 0.5, clamped at 0 (sh_forward.c). *clamped gets bit k set when channel k was clamped.
 * rest: [15][3] coefficient-major (only the first (degree+1)^2 - 1 are read). */
void vw__sh_color(float rgb[3], uint8_t *clamped, int degree, const float dir[3], const float dc[3], const float *rest);

/* Backward of vw__sh_color (sh_backward.c): accumulates into d_dc [3], d_rest [15][3] (the first
 * (degree+1)^2 - 1 coefficients) and d_dir [3] (the unnormalised direction, so d_mean += d_dir). */
void vw__sh_color_backward(float d_dc[3], float *d_rest, float d_dir[3], const float d_rgb[3], uint8_t clamped,
                           int degree, const float dir[3], const float *rest);

/* fminf(fmaxf(x, 0), hi) (NaN gives 0 as there) in comparisons: at our -march fminf and fmaxf
 * are libm calls. */
static inline float vw__clamp_grid(float x, float hi) {
    x = x > 0.0f ? x : 0.0f;
    return x < hi ? x : hi;
}

/* The tile rect [x0, x1) x [y0, y1) of a Gaussian at mean2d with the given radius (gsplat's
 * floor / ceil), clamped to the grid. Returns the number of tiles (0: off screen). */
static inline int vw__tile_rect(int rect[4], float mx, float my, int radius, int tiles_x, int tiles_y) {
    float r = (float)radius, ts = (float)VW_TILE_SIZE;
    float x0 = floorf((mx - r) / ts), x1 = ceilf((mx + r) / ts);
    float y0 = floorf((my - r) / ts), y1 = ceilf((my + r) / ts);
    x0 = vw__clamp_grid(x0, (float)tiles_x);
    x1 = vw__clamp_grid(x1, (float)tiles_x);
    y0 = vw__clamp_grid(y0, (float)tiles_y);
    y1 = vw__clamp_grid(y1, (float)tiles_y);
    rect[0] = (int)x0, rect[1] = (int)y0, rect[2] = (int)x1, rect[3] = (int)y1;
    int w = rect[2] - rect[0], h = rect[3] - rect[1];
    return w > 0 && h > 0 ? w * h : 0;
}

/* Half-extents in pixels of the region where opacity * exp(power) >= VW_ALPHA_MIN (the ellipse
 * q(d) <= 2 ln(255 opacity) has x half-extent sqrt(k cov_a)), plus one pixel of margin. Pixels
 * outside are skipped by the alpha rule anyway, so walking only this box changes no result.
 * Negative when the Gaussian can never pass the alpha rule. */
static inline void vw__alpha_extent(float ext[2], const float cov2d[3], float opacity) {
    float k = 2.0f * logf(opacity / VW_ALPHA_MIN);
    if (!(k > 0.0f)) {
        ext[0] = ext[1] = -1.0f;
        return;
    }
    ext[0] = sqrtf(k * cov2d[0]) + 1.0f;
    ext[1] = sqrtf(k * cov2d[2]) + 1.0f;
}

/* The double twins (raster_reference.c), same rules, used as oracles. */
typedef struct vw__proj_d {
    double mean2d[2], conic[3], cov2d[3], depth;
    int radius;
} vw__proj_d;

int vw__project_d(vw__proj_d *p, const double mean[3], const double log_scale[3], const double quat[4],
                  const vw_camera *cam);
void vw__sh_color_d(double rgb[3], int degree, const double dir[3], const double dc[3], const double *rest);

/* Composites one pixel over a depth-sorted list of 2D splats in double: the reference's inner loop,
 * also the forward of the compositing finite-difference test. ids: indices into the [n] arrays,
 * in depth order; a splat takes part only when its tile rect holds the pixel's tile. */
typedef struct vw__splats_d {
    const double *mean2d;  /* [n][2] */
    const double *conic;   /* [n][3] */
    const double *opacity; /* [n] */
    const double *color;   /* [n][3] */
    const double *depth;   /* [n] */
    const int *rect;       /* [n][4] */
} vw__splats_d;

/* The reference backend's image (VW_RASTER_REFERENCE) in double: rgb [h][w][3], alpha [h][w],
 * depth [h][w]; 0 when out of memory. */
int vw__raster_reference_d(double *rgb, double *alpha, double *depth, const vw_gaussians *g, const vw_camera *cam,
                           const vw_raster_settings *s);

void vw__composite_pixel_d(double rgb[3], double *alpha, double *depth, double *w_max, const vw__splats_d *s,
                           const int *ids, int n_ids, int px, int py, const float background[3]);

#endif
