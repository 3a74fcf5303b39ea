/* color_fit.h: the Veggie World's colours fitted to the photos (docs/method.md "Colours from the
 * photos").
 *
 * Under a colour mode that takes the scene's colours (world/color.h: tint, mix) every instance
 * has one linear gain per channel on its vegetable's pattern. Taking the gain from the Gaussian's
 * own colour misses what the photos show: a Gaussian is one of several blended along a ray, and
 * the one whose vegetable ends up in front (an inner Gaussian poking through, a dark one the
 * splat kept nearly transparent) need not have the pixel's colour. So the gains are fitted to the
 * training photos instead, by least squares on what each instance shows:
 *
 *     gain_c = (sum_s shade_c(s) photo_c(s) + P m_c g0_c) / (sum_s shade_c(s)^2 + P m_c)
 *
 * over the samples s of a side x side grid in every pixel of every training view that hit the
 * instance first (render.h vw_render_hits), in linear light, with shade_c(s) the radiance the
 * sample would have at gain 1 (pattern times light), photo_c(s) the photo's pixel, g0 the gain
 * from the Gaussian's colour, m_c the instance's mean shade_c^2 and P (VW_COLOR_FIT_PRIOR) the
 * prior's weight in samples: an instance seen by a few samples stays near g0, one never seen keeps
 * it. The fit is for the world's light (world.h): under sun, a vegetable our sun leaves in shadow
 * gets a brighter gain. Held-out views are not to be passed in: what evaluates the fit must not
 * have fed it.
 */
#ifndef VW_COLOR_FIT_H
#define VW_COLOR_FIT_H

#include <stdio.h>

#include "core/pool.h"
#include "core/status.h"
#include "data/image.h"
#include "data/scene.h"
#include "render/render.h"
#include "world/world.h"

#define VW_COLOR_FIT_SIDE 2     /* samples per pixel: a 2 x 2 grid */
#define VW_COLOR_FIT_PRIOR 4.0f /* the Gaussian's colour counts as this many samples */

typedef struct vw_color_fit_stats {
    int views;
    int instances, instances_seen; /* of the world; those at least one sample hit */
    long long samples;             /* samples on an instance, all views */
    double rms_before, rms_after;  /* over those samples, linear light, the gains before and after */
    double seconds;
} vw_color_fit_stats;

/* Refits w->tint (which a colour mode must have set) on r, w's renderer, to the photos [n]
 * (sRGB in [0, 1], each the size of its camera cams [n]); progress goes to log (NULL: silent).
 * st may be NULL. */
vw_status vw_color_fit(vw_world *w, vw_renderer *r, const vw_camera *cams, const vw_image *photos, int n,
                       const vw_render_options *o, vw_pool *pool, FILE *log, vw_color_fit_stats *st, vw_error *err);

#endif
