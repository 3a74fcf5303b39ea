/* align.h: how close recovered cameras are to known ones, up to the similarity that structure from
 * motion cannot see (its world has its own origin, orientation and scale).
 *
 * vw_similarity_fit is Umeyama's least-squares similarity (1991) between matched points; the
 * rotation is found as Horn's (1987) unit quaternion, the largest eigenvector of a 4 x 4 symmetric
 * matrix, which is always a proper rotation (no reflection case to fix), then the scale and the
 * translation in closed form. vw_pose_compare fits it to the camera centres and reports, per
 * camera, the angle between the true and the aligned rotation and the distance between the true
 * and the aligned centre. Used by the tests and the fox benchmark, not by veggie process itself.
 */
#ifndef VW_CAPTURE_ALIGN_H
#define VW_CAPTURE_ALIGN_H

#include "core/status.h"
#include "data/scene.h"

typedef struct vw_similarity {
    double s;    /* scale */
    double R[9]; /* row-major rotation */
    double t[3];
} vw_similarity;

/* dst[i] ~ s R src[i] + t in the least-squares sense; src, dst [n][3], n >= 3 and not all on a
 * line (else VW_ERR_VALUE). */
vw_status vw_similarity_fit(vw_similarity *out, const double *src, const double *dst, int n, vw_error *err);

typedef struct vw_pose_errors {
    int n;
    double rot_mean_deg, rot_max_deg;
    double pos_mean, pos_max; /* in the true cameras' units */
    double spread;            /* mean distance of the true centres from their centroid (a scale for pos_*) */
    vw_similarity sim;        /* estimated -> true */
} vw_pose_errors;

/* est [n] and truth [n] are the same n cameras (matched by the caller), in two frames. */
vw_status vw_pose_compare(vw_pose_errors *out, const vw_camera *est, const vw_camera *truth, int n, vw_error *err);

#endif
