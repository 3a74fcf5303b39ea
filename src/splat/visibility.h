/* visibility.h: which Gaussians any view shows.
 *
 * A Gaussian's blend weight in a pixel is T * alpha, its share of that pixel's colour. One that
 * stays below VW_HIDDEN_WEIGHT in every pixel of every view is hidden: no photo constrains it, so
 * training never moves it and opacity pruning keeps it. Random starting points that end up inside
 * an object or under a floor are such Gaussians; left in, they become a solid block of vegetables.
 * The threshold is 3DGS's own: a contribution below one 8-bit level (1/255) is skipped in the
 * compositing, so below it a Gaussian changes no pixel of an 8-bit photo.
 */
#ifndef VW_SPLAT_VISIBILITY_H
#define VW_SPLAT_VISIBILITY_H

#include "core/gaussians.h"
#include "core/status.h"
#include "data/scene.h"
#include "splat/raster.h"

#define VW_HIDDEN_WEIGHT VW_ALPHA_MIN

/* w [g->n] gets each Gaussian's largest blend weight over the pixels of cams [n_cams], rendered
 * through r (a CPU handle) into tape. max_side > 0 renders each view downscaled by the smallest
 * integer factor that brings its longer side to at most max_side (a visibility, not a picture:
 * a dataset's full-size photos are not needed); 0 renders the views at their size. */
vw_status vw_splat_max_weight(float *w, vw_raster *r, vw_raster_tape *tape, const vw_gaussians *g,
                              const vw_camera *cams, int n_cams, int max_side, vw_error *err);

/* hidden [g->n] = 1 where w < VW_HIDDEN_WEIGHT; returns their count. */
int vw_splat_hidden(unsigned char *hidden, const float *w, int n);

#endif
