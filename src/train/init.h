/* init.h: the Gaussians a training run starts from.
 *
 * From points (the dataset's COLMAP points, or --init-points PLY): one Gaussian per point, isotropic,
 * its standard deviation the mean distance to its 3 nearest neighbours (splatfacto; found with a
 * uniform grid, not O(n^2)), identity rotation, opacity 0.1, colour the point's RGB (grey without).
 * Without points: n random points uniform in a box, random colours.
 */
#ifndef VW_INIT_H
#define VW_INIT_H

#include <stdint.h>

#include "core/gaussians.h"
#include "core/status.h"
#include "data/image.h"
#include "data/scene.h"
#include "train/rng.h"

#define VW_INIT_KNN 3           /* splatfacto: mean distance to 3 nearest neighbours */
#define VW_INIT_OPACITY 0.1f    /* 3DGS / splatfacto: initial opacity */
#define VW_INIT_MIN_DIST 1e-7f  /* duplicate points: keeps log(scale) finite */
#define VW_INIT_LONE_DIST 0.01f /* of the bounding box diagonal, for a cloud of one point */

/* out [n]: mean distance from each point to its k nearest others (fewer when n <= k). */
vw_status vw_knn_mean_distance(float *out, const float *xyz, int n, int k, vw_error *err);

/* g: initialised here with room for capacity (>= n). xyz [n][3]; rgb [n][3] or NULL. */
vw_status vw_init_from_points(vw_gaussians *g, const float *xyz, const uint8_t *rgb, int n, int capacity,
                              vw_error *err);

/* n points uniform in [lo, hi]. */
vw_status vw_init_random(vw_gaussians *g, int n, const float lo[3], const float hi[3], int capacity, vw_rng *rng,
                         vw_error *err);

/* A ray that misses the cube is drawn again this many times before its point falls back to the
 * cube, uniform, with a random colour. */
#define VW_INIT_RAY_TRIES 16

/* n points on the rays of the views' pixels, view and pixel uniform at random, each coloured by
 * its pixel of the photo (photos [i] at cams [i]'s size): along the ray, uniform in distance from
 * where it enters the cube [lo, hi] to depth_scale times the cube's chord past that, so the floor,
 * the table and the walls around the subject get points too. Each point is such a ray's with
 * probability ray_share, else uniform in the cube with a random colour (the subject's own start). */
vw_status vw_init_rays(vw_gaussians *g, int n, const vw_camera *cams, const vw_image *photos, int n_views,
                       const float lo[3], const float hi[3], float depth_scale, float ray_share, int capacity,
                       vw_rng *rng, vw_error *err);

#endif
