/* components.h: connected components of points on a voxel grid (components.c). */
#ifndef VW_WORLD_COMPONENTS_H
#define VW_WORLD_COMPONENTS_H

/* Connected components of pts [m][3] on a grid of cubes of side `cell`: two points are connected
 * when their cubes touch (26-neighbourhood). label [m] gets 0..*n_labels-1, and sizes (NULL, or
 * room for m) the points per label. Returns 0, or -1 without memory. */
int vw_components(int *label, int *n_labels, int *sizes, const float *pts, int m, float cell);

#endif
