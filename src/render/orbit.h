/* orbit.h: camera paths around a Veggie World (orbit.c): a turntable or a sweep about its bounds,
 * fitted to what a dataset's cameras covered, a pinhole camera looking at a point, and the world's
 * up as the cameras see it. Pure geometry: no tracing (render.h draws the frames).
 */
#ifndef VW_RENDER_ORBIT_H
#define VW_RENDER_ORBIT_H

#include "core/status.h"
#include "data/scene.h"
#include "world/upright.h"

typedef struct vw_orbit_options {
    int frames;          /* 0: 60 */
    float radius;        /* 0: frame the bounds' sphere */
    float elevation_deg; /* above the horizontal plane; default 20 (when 0, use VW_ORBIT_FLAT for 0) */
    int flat;            /* 1: elevation exactly 0 */
    float fov_deg;       /* vertical field of view; 0: 40 */
    int width, height;   /* 0: 512 x 512 */
    int has_center;
    float center[3];           /* default: centre of the bounds */
    float up[3];               /* zero: +z */
    float start_azimuth_deg;   /* from e1 of vw_up_basis (world/upright.h) toward e2 */
    float sweep_deg;           /* > 0: sweep there and back over this arc from start_azimuth_deg instead of a full
                                  turn (the side the cameras saw) */
    float elevation_swing_deg; /* sweep only: the elevation moves this much about elevation_deg */
} vw_orbit_options;

/* Fills cams [frames] with a turntable around the world box (lo, hi). Fails on an empty box with no
 * centre and radius given, or a bad size. */
vw_status vw_orbit_cameras(vw_camera *cams, const vw_orbit_options *o, const float lo[3], const float hi[3],
                           vw_error *err);
int vw_orbit_frames(const vw_orbit_options *o);

/* Sets o's azimuths and elevations to follow what the cameras covered (c, from
 * vw_view_coverage_of about o's up and centre): a full turn at their median elevation when they
 * went all round, else a sweep over their arc and heights. Other fields are left as they are. */
void vw_orbit_fit_coverage(vw_orbit_options *o, const vw_view_coverage *c);

/* A pinhole camera at eye looking at target (OpenCV axes: x right, y down), vertical fov in degrees. */
void vw_camera_look_at(vw_camera *cam, const float eye[3], const float target[3], const float up[3], float fov_deg,
                       int width, int height);

/* World up as the cameras see it: the mean of their "up" (-y) axes, normalised. Fails
 * (VW_ERR_VALUE, up untouched) when there are none or they cancel out; a caller with a fallback
 * passes err NULL. */
vw_status vw_cameras_up(float up[3], const vw_camera *cams, int n_cams, vw_error *err);

#endif
