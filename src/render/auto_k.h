/* auto_k.h: the automatic hull scale k, chosen by matching the Veggie World's coverage to the
 * splat's alpha over a few views (auto_k.c): it traces the world (render.h) and rasterizes the splat (splat/raster.h).
 */
#ifndef VW_RENDER_AUTO_K_H
#define VW_RENDER_AUTO_K_H

#include "core/pool.h"
#include "core/status.h"
#include "data/scene.h"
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

#endif
