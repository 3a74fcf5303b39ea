/* orbit.c: turntable camera paths around the world (orbit.h). */
#include <math.h>
#include <string.h>

#include "core/math3.h"
#include "render/orbit.h"
#include "world/upright.h"

#define VW_ORBIT_FRAMES_DEFAULT 60
#define VW_ORBIT_ELEVATION_DEFAULT 20.0f
#define VW_ORBIT_FOV_DEFAULT 40.0f
#define VW_ORBIT_SIZE_DEFAULT 512
#define VW_ORBIT_MARGIN 1.05f /* the bounding sphere fills 1/1.05 of the narrower field of view */
/* A path from the cameras' coverage: a full turn when no azimuth gap between cameras is wider than
 * this (a quarter turn: an object photographed all round), else a sweep over the covered arc;
 * elevations are kept within [VW_ORBIT_ELEV_MIN, VW_ORBIT_ELEV_MAX] so the path neither grazes the
 * floor nor looks straight down. */
#define VW_ORBIT_SWEEP_GAP_DEG 90.0f
#define VW_ORBIT_ELEV_MIN 5.0f
#define VW_ORBIT_ELEV_MAX 60.0f

void vw_camera_look_at(vw_camera *cam, const float eye[3], const float target[3], const float up_in[3], float fov_deg,
                       int width, int height) {
    float z[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]}, x[3], y[3];
    float up[3] = {up_in[0], up_in[1], up_in[2]};
    vw_vec3_normalize(z);
    if (up[0] == 0 && up[1] == 0 && up[2] == 0) up[2] = 1;
    vw_vec3_normalize(up);
    /* OpenCV axes: x right = forward x up, y down = forward x right. */
    vw_vec3_cross(x, z, up);
    if (x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 1e-12f) { /* looking along up: pick any right */
        float alt[3] = {up[1], up[2], up[0]};
        vw_vec3_cross(x, z, alt);
    }
    vw_vec3_normalize(x);
    vw_vec3_cross(y, z, x);
    memset(cam, 0, sizeof *cam);
    cam->width = width, cam->height = height;
    cam->fy = cam->fx = 0.5 * height / tan(0.5 * fov_deg * M_PI / 180.0);
    cam->cx = 0.5 * width, cam->cy = 0.5 * height;
    for (int a = 0; a < 3; a++)
        cam->R[a] = x[a], cam->R[3 + a] = y[a], cam->R[6 + a] = z[a];
    for (int r = 0; r < 3; r++)
        cam->t[r] = -(cam->R[3 * r] * eye[0] + cam->R[3 * r + 1] * eye[1] + cam->R[3 * r + 2] * eye[2]);
}

int vw_orbit_frames(const vw_orbit_options *o) {
    return o && o->frames > 0 ? o->frames : VW_ORBIT_FRAMES_DEFAULT;
}

vw_status vw_cameras_up(float up[3], const vw_camera *cams, int n_cams, vw_error *err) {
    double s[3] = {0, 0, 0};
    for (int i = 0; i < n_cams; i++)
        for (int a = 0; a < 3; a++)
            s[a] -= cams[i].R[3 + a]; /* camera -y in the world */
    double n = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(n > 1e-9))
        return vw_error_set(err, VW_ERR_VALUE, NULL, "%d camera%s: their up axes cancel out, no common up", n_cams,
                            n_cams == 1 ? "" : "s");
    for (int a = 0; a < 3; a++)
        up[a] = (float)(s[a] / n);
    return VW_OK;
}

vw_status vw_orbit_cameras(vw_camera *cams, const vw_orbit_options *o, const float lo[3], const float hi[3],
                           vw_error *err) {
    static const vw_orbit_options none;
    if (!o) o = &none;
    int frames = vw_orbit_frames(o);
    int w = o->width > 0 ? o->width : VW_ORBIT_SIZE_DEFAULT, h = o->height > 0 ? o->height : VW_ORBIT_SIZE_DEFAULT;
    float fov = o->fov_deg > 0 ? o->fov_deg : VW_ORBIT_FOV_DEFAULT;
    if (!(fov < 179)) return vw_error_set(err, VW_ERR_ARG, NULL, "field of view %g must be below 179 degrees", fov);
    float elev = o->flat ? 0 : o->elevation_deg != 0 ? o->elevation_deg : VW_ORBIT_ELEVATION_DEFAULT;
    if (!(fabsf(elev) < 90)) return vw_error_set(err, VW_ERR_ARG, NULL, "elevation %g must be within (-90, 90)", elev);
    int empty = !(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2]);
    float c[3], rad = o->radius;
    if (o->has_center)
        memcpy(c, o->center, sizeof c);
    else if (!empty)
        for (int a = 0; a < 3; a++)
            c[a] = 0.5f * (lo[a] + hi[a]);
    else
        return vw_error_set(err, VW_ERR_VALUE, NULL, "orbit: the world is empty and no centre was given");
    if (!(rad > 0)) {
        if (empty) return vw_error_set(err, VW_ERR_VALUE, NULL, "orbit: the world is empty and no radius was given");
        float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
        float sphere = 0.5f * sqrtf(dx * dx + dy * dy + dz * dz);
        if (!(sphere > 0)) sphere = 1e-3f;
        float half = 0.5f * fov * (float)M_PI / 180;
        float hfov_half = atanf(tanf(half) * w / h);
        float narrow = fminf(half, hfov_half);
        rad = VW_ORBIT_MARGIN * sphere / sinf(narrow);
    }
    float up[3] = {o->up[0], o->up[1], o->up[2]};
    if (up[0] == 0 && up[1] == 0 && up[2] == 0) up[2] = 1;
    vw_vec3_normalize(up);
    float e1[3], e2[3];
    vw_up_basis(e1, e2, up);
    for (int f = 0; f < frames; f++) {
        float az_deg, el_deg = elev;
        if (o->sweep_deg > 0) { /* there and back, easing at the ends: the loop closes smoothly */
            float phase = 2.0f * (float)M_PI * f / frames;
            az_deg = o->start_azimuth_deg + o->sweep_deg * 0.5f * (1.0f - cosf(phase));
            el_deg = elev + 0.5f * o->elevation_swing_deg * sinf(phase);
        } else {
            az_deg = o->start_azimuth_deg + 360.0f * f / frames;
        }
        float az = az_deg * (float)M_PI / 180, ce = cosf(el_deg * (float)M_PI / 180),
              se = sinf(el_deg * (float)M_PI / 180);
        float eye[3];
        for (int a = 0; a < 3; a++)
            eye[a] = c[a] + rad * (ce * (cosf(az) * e1[a] + sinf(az) * e2[a]) + se * up[a]);
        vw_camera_look_at(&cams[f], eye, c, up, fov, w, h);
    }
    return VW_OK;
}

static float clampf(float x, float lo, float hi) {
    return x < lo ? lo : x > hi ? hi : x;
}

void vw_orbit_fit_coverage(vw_orbit_options *o, const vw_view_coverage *c) {
    float lo = clampf(c->elevation_lo_deg, VW_ORBIT_ELEV_MIN, VW_ORBIT_ELEV_MAX);
    float hi = clampf(c->elevation_hi_deg, VW_ORBIT_ELEV_MIN, VW_ORBIT_ELEV_MAX);
    if (c->largest_gap_deg > VW_ORBIT_SWEEP_GAP_DEG) {
        o->start_azimuth_deg = c->az_start_deg;
        o->sweep_deg = c->az_arc_deg;
        o->elevation_deg = 0.5f * (lo + hi);
        o->elevation_swing_deg = hi - lo;
    } else {
        o->sweep_deg = 0;
        o->elevation_deg = clampf(c->elevation_median_deg, VW_ORBIT_ELEV_MIN, VW_ORBIT_ELEV_MAX);
        o->elevation_swing_deg = 0;
    }
    o->flat = 0;
}
