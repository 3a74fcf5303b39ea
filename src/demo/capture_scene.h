/* capture_scene.h: a generated phone capture with known truth, for the subject tests.
 *
 * What users' phone captures do that the NeRF-synthetic demo does not: the subject stands on a
 * textured floor that fills much of every frame, the cameras cover only part of a circle at a few
 * heights (so the mean of their "up" axes leans against the floor's normal), portrait and landscape
 * frames are mixed, the background is the sky rather than transparent, and no points come with the
 * poses (training starts from random points, some of which end up under the floor where no view
 * sees them). The demo sheep (sheep.h) on a checkered floor slab, rendered by our ray tracer into
 * DIR/images/frame_NNN.png and DIR/transforms.json (nerfstudio layout, intrinsics per frame).
 *
 * Truth: the world is y up, the sheep fills vw_capture_subject_box() (its box centre at the
 * origin, where every camera looks) and the floor's top face is the plane y = that box's lo[1].
 */
#ifndef VW_DEMO_CAPTURE_SCENE_H
#define VW_DEMO_CAPTURE_SCENE_H

#include <stdio.h>

#include "core/pool.h"
#include "core/status.h"

typedef struct vw_capture_options {
    int n_views;        /* 0: 36 */
    int size;           /* the long side of a frame in pixels; the short side is 3/4 of it; 0: 160 */
    float arc_deg;      /* the cameras' azimuths span this arc; 0: 180 (half a circle) */
    float elevation_lo; /* degrees above the floor; 0 and 0: 20 to 50 */
    float elevation_hi;
    float floor_half; /* half the floor slab's side (the sheep is ~1.6 long); 0: 2.5 */
    int spp;          /* ray-tracer samples per pixel; 0: 16 */
    int detail;       /* sheep mesh rings per part; 0: 12 */
    FILE *progress;   /* NULL: silent */
} vw_capture_options;

/* The sheep's box in the capture's world (the floor touches its lowest point). */
void vw_capture_subject_box(float lo[3], float hi[3], int detail);

/* Writes the capture into dir (created). Portrait frames alternate with landscape ones. */
vw_status vw_capture_make(const char *dir, const vw_capture_options *opt, vw_pool *pool, vw_error *err);

#endif
