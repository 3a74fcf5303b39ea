/* upright.h: which way is up in a capture, and what the cameras covered of the subject.
 *
 * Up: a phone capture's cameras usually cover part of a circle at a few heights, and the mean of
 * their "up" axes then leans against the true vertical (22 degrees on one capture: the horizontal
 * parts of the ups of cameras looking down do not cancel over half a circle). The floor or table
 * the subject stands on does not lean: when isolation (isolate.c) found a plane, and the cameras
 * see it as a support rather than as a wall behind the subject, its normal toward the cameras is
 * up. A plane is a support when the median angle between the cameras' up axes and its normal is
 * at most VW_SUPPORT_MAX_ANGLE_DEG: a camera's up makes its own elevation angle with a floor's
 * normal (20-60 degrees in captures), and 90 degrees minus its downward pitch with a wall's
 * (level cameras in front of the fox's wall: 80-90); and when its normal is within
 * VW_SUPPORT_MAX_TILT_DEG of the vertical the cameras' horizons give.
 *
 * Coverage: the azimuths (about up, around the subject's centre) and elevations of the cameras, so
 * that a turntable can stay on the side the cameras saw: a relief on a wall seen from the front
 * only is hollow behind, and a 360-degree orbit shows that back for half its frames.
 */
#ifndef VW_WORLD_UPRIGHT_H
#define VW_WORLD_UPRIGHT_H

#include "core/status.h"
#include "data/scene.h"

#define VW_SUPPORT_MAX_ANGLE_DEG 65.0f
/* A plane is no support either when its normal is more than this off the vertical the cameras'
 * horizons give (the direction all their x axes are perpendicular to; a camera's pitch does not
 * move its x axis): on a poorly trained random-start splat of the COLMAP figurine isolation found
 * a plane 36 degrees off it (and 33.5 off the cameras' mean up), and the world leaned. */
#define VW_SUPPORT_MAX_TILT_DEG 20.0f
/* The horizons give a vertical when the smallest eigenvalue of their x axes' scatter is below this
 * share of the next (the figurine's 23 cameras: 0.0003; the fox's 50 facing one wall: 0.07). */
#define VW_HORIZON_CONDITION 0.25
/* ... and when the next is at least this share of the whole scatter (x axes spread about 6 degrees
 * rms or more: the fox's 0.24; cameras all facing one way have two eigenvalues near zero). */
#define VW_HORIZON_SPREAD 0.01

typedef enum vw_up_source {
    VW_UP_DEFAULT, /* no cameras, no plane: +z */
    VW_UP_CAMERAS, /* the mean of the cameras' up axes */
    VW_UP_SUPPORT, /* the normal of the plane the subject stands on */
    VW_UP_GIVEN,   /* set by the user */
    VW_UP_SOURCE_COUNT
} vw_up_source;

/* "default", "cameras", "support plane", "given" */
extern const char *const vw_up_source_name[VW_UP_SOURCE_COUNT];

/* The median over cams [n] of the angle in degrees between camera -y (its up) and the unit
 * vector n3; 90 with no cameras. */
float vw_cameras_up_angle(const vw_camera *cams, int n, const float n3[3]);

/* Chooses up [3] (unit): given (non-zero) wins; else a support plane (plane [4] = n.x + d with the
 * cameras on its positive side, has_plane 1) whose normal passes the support test; else the
 * cameras' mean up; else +z. Returns the source. cams may be NULL with n 0. */
vw_up_source vw_choose_up(float up[3], const float given[3], int has_plane, const float plane[4], const vw_camera *cams,
                          int n);

/* What the cameras covered, seen from centre about the axis up (azimuth 0 along vw_up_basis's e1). */
typedef struct vw_view_coverage {
    int n;                  /* cameras counted (those not on the axis) */
    float az_start_deg;     /* the covered arc starts here ... */
    float az_arc_deg;       /* ... and spans this much counter-clockwise about up (360: all round) */
    float largest_gap_deg;  /* the widest azimuth range no camera is in */
    float elevation_lo_deg; /* the cameras' elevations above the plane through centre normal to up */
    float elevation_hi_deg;
    float elevation_median_deg;
} vw_view_coverage;

/* Two unit vectors e1, e2 with (e1, e2, up) a right-handed orthonormal basis; the orbit
 * (render.h) measures its azimuths from e1 toward e2. */
void vw_up_basis(float e1[3], float e2[3], const float up[3]);

/* Fills c from cams [n]. Fails (VW_ERR_VALUE) with fewer than two cameras off the axis. */
vw_status vw_view_coverage_of(vw_view_coverage *c, const vw_camera *cams, int n, const float up[3],
                              const float centre[3], vw_error *err);

#endif
