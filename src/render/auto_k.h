/* auto_k.h: the automatic hull scale k (auto_k.c), chosen one of two ways over a few of the
 * dataset's views: the Veggie World's coverage matched to the splat's alpha (--auto-k), or its
 * likeness to photos it was not coloured from (under the colour modes that take the scene's
 * colours). It traces the world (render.h) and rasterizes the splat (splat/raster.h).
 */
#ifndef VW_RENDER_AUTO_K_H
#define VW_RENDER_AUTO_K_H

#include "core/pool.h"
#include "core/status.h"
#include "data/scene.h"
#include "data/image.h"
#include "world/color.h"
#include "world/world.h"

/* The range the automatic k searches: from well inside one standard deviation to well past the
 * 3-sigma a splat rasterizer draws. */
#define VW_AUTO_K_LO 0.5f
#define VW_AUTO_K_HI 3.5f
#define VW_AUTO_K_MAX_PX 128 /* the compared views' long side */

typedef struct vw_auto_k_options {
    vw_scale_mode mode; /* how the worlds tried are scaled */
    int max_px;         /* the views are downscaled to at most this on the long side; 0: VW_AUTO_K_MAX_PX */
    float k_lo, k_hi;   /* the search range, 0 < k_lo < k_hi */
} vw_auto_k_options;

/* VW_SCALE_UNIFORM, VW_AUTO_K_MAX_PX, [VW_AUTO_K_LO, VW_AUTO_K_HI]. */
void vw_auto_k_defaults(vw_auto_k_options *o);

/* The k in [k_lo, k_hi] whose Veggie World coverage best matches the splat's alpha: up to 4 of the
 * cameras [n_cams] (spread over them, downscaled), the splat's alpha from the rasterizer
 * (splat/raster.h) over src's kept Gaussians, the world's coverage from the tracer (4 samples, no
 * lighting), mean |coverage - alpha| minimised by golden-section search (12 world builds).
 * mismatch_best may be NULL. */
vw_status vw_auto_k(float *k_best, double *mismatch_best, const vw_world_source *src, const vw_camera *cams, int n_cams,
                    const vw_auto_k_options *o, vw_pool *pool, vw_error *err);

/* The likeness search: the training views split in two, alternately; the world's colours fitted
 * on one half (color_fit.h), as they will be, and its error measured on the other half's subject
 * (the splat's alpha > VW_SILHOUETTE_ALPHA), the held-out views' figure (report/world_eval.h)
 * taken on views that are not held out. Big vegetables close the gaps a splat's small, half
 * transparent Gaussians leave; too big, they cover their neighbours: the error has one valley. */
#define VW_LIKENESS_VIEWS 24   /* views used, half to fit the colours and half to judge them */
#define VW_LIKENESS_MAX_PX 256 /* their long side */
#define VW_LIKENESS_STEPS 8    /* golden-section steps: the bracket shrinks to 0.618^8 = 2 % */

typedef struct vw_likeness_input {
    const vw_camera *cams;  /* the training views [n], n >= 2 (never held-out ones) */
    const vw_image *photos; /* [n], sRGB in [0, 1], each its camera's size */
    int n;
    const float *pattern_k; /* each vegetable's K, the catalog's colours rewritten (world/color.h vw_color_catalog) */
    const vw_color_options *color;
    vw_light light;
    float up[3];
    float background[3]; /* what the photos were composited over */
    int fit;             /* 1: the colours fitted to the photos (render/color_fit.h); 0: the Gaussians' */
} vw_likeness_input;

/* The k in [o->k_lo, o->k_hi] whose world, coloured as in describes, comes closest to the judge
 * views' photos on the subject: mean squared error minimised by golden-section search
 * (VW_LIKENESS_STEPS + 2 worlds, each built, coloured and traced). *psnr_best (may be NULL) gets
 * that error as PSNR. The views are brought to o->max_px on their long side (0:
 * VW_LIKENESS_MAX_PX; vw_auto_k_defaults sets the coverage rule's 128). *k_best is 0 when no
 * judged view shows the subject (nothing to choose by). */
vw_status vw_auto_k_likeness(float *k_best, double *psnr_best, const vw_world_source *src, const vw_likeness_input *in,
                             const vw_auto_k_options *o, vw_pool *pool, vw_error *err);

#endif
