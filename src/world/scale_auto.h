/* scale_auto.h: the hull scale k from coverage matching (scale_auto.c), for one vegetable and one
 * Gaussian shape: how VW_K_DEFAULT was measured (bench/bench_scale_k.c).
 */
#ifndef VW_WORLD_SCALE_AUTO_H
#define VW_WORLD_SCALE_AUTO_H

#include "veggie/mesh.h"
#include "world/world.h"

/* The k at which the vegetable's mean projected silhouette area over n_dirs random directions
 * (seeded) equals the alpha mass 2*pi*s_a*s_b of an opaque Gaussian with standard deviations sigma
 * seen from the same directions, with the vegetable placed as vw_instance_place does. Silhouettes are
 * rasterised on a grid of `grid` x `grid` cells. */
float vw_k_area_match(const vw_mesh *mesh, const float extents[3], const float sigma[3], int perm, vw_scale_mode mode,
                      int n_dirs, int grid, unsigned seed);

#endif
