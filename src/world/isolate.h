/* isolate.h: automatic subject isolation (isolate.c, whose header says how and why): keep the
 * object the cameras look at, drop floaters (outliers.h), small separate pieces (components.h) and
 * the far background, with no hand-drawn crop box.
 */
#ifndef VW_WORLD_ISOLATE_H
#define VW_WORLD_ISOLATE_H

#include "core/gaussians.h"
#include "core/status.h"
#include "data/scene.h"

typedef struct vw_isolate_stats {
    int n_unseen;     /* removed as seen by too few views */
    int n_region;     /* removed as outside the subject's sphere */
    int n_background; /* removed as on or behind the background plane */
    int n_pieces;     /* removed as separate pieces: small, or not looked at (isolate.c step 6) */
    float piece_cell; /* the grid cell the pieces were found on */
    int n_outlier;    /* removed as floaters */
    int n_hits;       /* surface hits in the views' central cells */
    float center[3];  /* the subject's centre (median of the hits) */
    float extent;     /* the hits' quantile distance to the centre */
    float radius;     /* the kept sphere's radius (0: no cameras, no sphere) */
    int has_plane;    /* a background plane was found and cut */
    float plane[4];   /* its n.x + d = 0, the subject on the positive side */
    float plane_cut;  /* what lay within this of the plane (or behind it) went with it */
} vw_isolate_stats;

/* Narrows keep [*n] (indices into g) in place, in increasing order, to the subject the cameras
 * [n_cams] look at, and adds to st's counts and sets its fields. Without cameras (NULL or
 * n_cams < 2) only the floaters and pieces go. radius > 0 sets the sphere's radius; outlier_std 0:
 * VW_OUTLIER_STD_DEFAULT. Fails only without memory. */
vw_status vw_isolate(int *keep, int *n, vw_isolate_stats *st, const vw_gaussians *g, const vw_camera *cams, int n_cams,
                     float radius, float outlier_std, vw_error *err);

/* Least-squares point nearest all the cameras' optical axes into focus. Fails (VW_ERR_VALUE,
 * focus untouched) when n_cams < 2 or the axes are all parallel, when there is no such point; a
 * caller with a fallback passes err NULL. */
vw_status vw_cameras_focus(float focus[3], const vw_camera *cams, int n_cams, vw_error *err);

#endif
