/* ply_points.h: point-cloud PLYs (a COLMAP or nerfstudio export, our demo's points3D.ply), read
 * through the same checked PLY container as the splats.
 */
#ifndef VW_PLY_POINTS_H
#define VW_PLY_POINTS_H

#include <stdint.h>

#include "core/status.h"

/* A point cloud: x y z and optional red green blue (uchar, or float in [0,1]). */
typedef struct vw_points {
    int n;
    float *xyz;   /* [n][3] */
    uint8_t *rgb; /* [n][3], or NULL */
} vw_points;

vw_status vw_points_read(vw_points *p, const char *path, vw_error *err);
void vw_points_free(vw_points *p);

#endif
