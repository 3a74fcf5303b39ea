/* components.h: connected components of points on a voxel grid (components.c). */
#ifndef VW_WORLD_COMPONENTS_H
#define VW_WORLD_COMPONENTS_H

#include "core/alloc.h"
#include "core/status.h"

/* Connected components of pts [m][3] on a grid of cubes of side `cell`: two points are connected
 * when their cubes touch (26-neighbourhood). label [m] gets 0..*n_labels-1, and sizes (NULL, or
 * room for m) the points per label. alloc: where its work buffers come from (NULL: malloc); all are
 * handed back before it returns. Fails only without memory (VW_ERR_NOMEM, *n_labels 0). */
vw_status vw_components(int *label, int *n_labels, int *sizes, const float *pts, int m, float cell,
                        const vw_allocator *alloc, vw_error *err);

#endif
