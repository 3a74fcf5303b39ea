/* auto_k.h: the automatic hull scale k, chosen by matching the Veggie World's coverage to the
 * splat's alpha over a few views (auto_k.c): it traces the world (render.h) and rasterizes the splat (splat/raster.h).
 */
#ifndef VW_RENDER_AUTO_K_H
#define VW_RENDER_AUTO_K_H

#include <stdint.h>

#include "core/gaussians.h"
#include "core/pool.h"
#include "core/status.h"
#include "data/scene.h"
#include "veggie/catalog.h"
#include "world/world.h"

/* The k in [k_lo, k_hi] whose Veggie World coverage best matches the splat's alpha: up to 4 of the
 * cameras (spread over them, downscaled to at most max_px on the long side; 0: 128), the splat's
 * alpha from the rasterizer (train/raster.h) over the kept Gaussians, the world's coverage from
 * the tracer (4 samples, no lighting), mean |coverage - alpha| minimised by golden-section search
 * (12 world builds). keep [n_keep] as for vw_world_build (NULL: all). mismatch_best may be NULL. */
vw_status vw_auto_k(float *k_best, double *mismatch_best, const vw_gaussians *g, const int16_t *veggie,
                    const uint8_t *perm, const int *keep, int n_keep, const vw_catalog *c, vw_scale_mode mode,
                    const vw_camera *cams, int n_cams, int max_px, float k_lo, float k_hi, vw_pool *pool,
                    vw_error *err);

#endif
