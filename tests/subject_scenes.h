/* subject_scenes.h: generated splats of phone captures with known truth, for the subject tests.
 *
 * Each scene is a set of Gaussians in labelled groups (the subject, the floor or wall, a hidden
 * block, floaters) and the cameras that photographed it, the whole scene turned by a rotation so
 * that no axis is up (the algorithms must not rely on the world's axes). The truth: which group
 * each Gaussian belongs to and the true up axis.
 *
 *   SCENE_SHEET:  a subject (the opaque shell of an ellipsoid, as a trained splat has it; its back
 *                 and a block of random starts inside it, which no view sees, are hidden) on a
 *                 textured floor, a random-start block under the floor, floaters; 24 cameras on a half dome (180
 * degrees of azimuth at 20-50 degrees of elevation), as a phone capture of an object on a table; SCENE_FLOOR:  a
 * subject on a wide floor seen from one ring of cameras over 190 degrees at 30 degrees of elevation (the mean of their
 * ups leans about 20 degrees); SCENE_WALL:   the fox's case: a relief in front of a wall, level cameras over 120
 * degrees.
 */
#ifndef VW_SUBJECT_SCENES_H
#define VW_SUBJECT_SCENES_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/gaussians.h"
#include "data/scene.h"
#include "render/orbit.h"

enum { SCENE_SHEET, SCENE_FLOOR, SCENE_WALL, SCENE_COUNT };
/* GROUP_EDGE: the subject's surface seen at a grazing angle, which no check counts (partly
 * visible: a Gaussian there may stick out past the silhouette or not). */
enum { GROUP_SUBJECT, GROUP_PLANE, GROUP_HIDDEN, GROUP_FLOATERS, GROUP_EDGE, GROUP_COUNT };
enum { SCENE_MAX_CAMS = 32 };

static const char *const scene_name[SCENE_COUNT] = {"sheet", "floor", "wall"};
static const char *const group_name[GROUP_COUNT] = {"subject", "plane", "hidden", "floaters", "edge"};

typedef struct subject_scene {
    vw_gaussians g;
    int start[GROUP_COUNT + 1]; /* group k holds Gaussians [start[k], start[k + 1]) */
    vw_camera cams[SCENE_MAX_CAMS];
    int n_cams;
    float up[3];     /* the true up */
    float centre[3]; /* the subject's centre */
    float rot[9];    /* the scene's turn, row-major: world = rot * local */
} subject_scene;

/* A Gaussian before the scene is assembled, in the local frame (z up). */
typedef struct scene_item {
    float p[3];
    float sigma, op;
    int flat; /* thin along the local z (the floor's layer) */
} scene_item;

typedef struct scene_list {
    scene_item *items[GROUP_COUNT];
    int n[GROUP_COUNT], cap[GROUP_COUNT];
} scene_list;

static unsigned scene_rng = 2024u;
static float scene_rand(void) {
    scene_rng = scene_rng * 1664525u + 1013904223u;
    return (float)(scene_rng >> 8) / 16777216.0f;
}

static void scene_add(scene_list *l, int group, const float p[3], float sigma, float op, int flat) {
    if (l->n[group] == l->cap[group]) {
        int cap = l->cap[group] ? 2 * l->cap[group] : 1024;
        scene_item *it = realloc(l->items[group], (size_t)cap * sizeof *it);
        if (!it) return; /* the scene comes out smaller; the counts stay true */
        l->items[group] = it, l->cap[group] = cap;
    }
    scene_item *it = &l->items[group][l->n[group]++];
    memcpy(it->p, p, sizeof it->p);
    it->sigma = sigma, it->op = op, it->flat = flat;
}

/* A fixed turn: 30 degrees about x, then 40 about z (no axis stays up). */
static void scene_rotation(float r[9]) {
    float a = 30 * (float)M_PI / 180, b = 40 * (float)M_PI / 180;
    float rx[9] = {1, 0, 0, 0, cosf(a), -sinf(a), 0, sinf(a), cosf(a)};
    float rz[9] = {cosf(b), -sinf(b), 0, sinf(b), cosf(b), 0, 0, 0, 1};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            r[3 * i + j] = 0;
            for (int k = 0; k < 3; k++)
                r[3 * i + j] += rz[3 * i + k] * rx[3 * k + j];
        }
}

static void scene_turn(float out[3], const float r[9], const float p[3]) {
    float q[3];
    for (int i = 0; i < 3; i++)
        q[i] = r[3 * i] * p[0] + r[3 * i + 1] * p[1] + r[3 * i + 2] * p[2];
    memcpy(out, q, sizeof q);
}

/* Gaussian i from item it, turned into the world (a flat one's thin axis stays the floor's normal). */
static void scene_put(subject_scene *s, int i, const scene_item *it) {
    scene_turn(vw_means(&s->g) + 3 * i, s->rot, it->p);
    for (int a = 0; a < 3; a++)
        vw_log_scales(&s->g)[3 * i + a] = logf(it->sigma);
    vw_opacity(&s->g)[i] = it->op;
    float *q = vw_quats(&s->g) + 4 * i;
    q[0] = 1, q[1] = q[2] = q[3] = 0;
    if (!it->flat) return;
    vw_log_scales(&s->g)[3 * i + 2] = logf(0.1f * it->sigma);
    const float *r = s->rot; /* the quaternion of the scene's turn */
    float w = 0.5f * sqrtf(fmaxf(0.0f, 1 + r[0] + r[4] + r[8]));
    q[0] = w, q[1] = (r[7] - r[5]) / (4 * w), q[2] = (r[2] - r[6]) / (4 * w), q[3] = (r[3] - r[1]) / (4 * w);
}

/* The local-frame eyes of the cameras, for the visibility of the subject's surface. */
typedef struct scene_eyes {
    float eye[SCENE_MAX_CAMS][3];
    int n;
} scene_eyes;

static void scene_camera(subject_scene *s, scene_eyes *e, float az_deg, float el_deg, float dist, const float target[3],
                         int w, int h) {
    float az = az_deg * (float)M_PI / 180, el = el_deg * (float)M_PI / 180;
    float *eye_l = e->eye[e->n++];
    eye_l[0] = target[0] + dist * cosf(el) * cosf(az), eye_l[1] = target[1] + dist * cosf(el) * sinf(az);
    eye_l[2] = target[2] + dist * sinf(el);
    float eye[3], tgt[3];
    scene_turn(eye, s->rot, eye_l);
    scene_turn(tgt, s->rot, target);
    vw_camera_look_at(&s->cams[s->n_cams++], eye, tgt, s->up, 50.0f, w, h);
}

/* Uniform in the unit ball; on its surface when shell. */
static void scene_ball(float d[3], int shell) {
    float len;
    do {
        for (int a = 0; a < 3; a++)
            d[a] = 2 * scene_rand() - 1;
        len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    } while (len > 1 || len < 1e-3f);
    if (shell)
        for (int a = 0; a < 3; a++)
            d[a] /= len;
}

/* The surface of the ellipsoid with centre c and semi-axes ax as a trained splat has it: n points,
 * those that face some camera (a convex surface: facing is seen) in the subject, the others (its
 * back, its underside on the floor) hidden; and n_inside random-start Gaussians inside, hidden. */
static void scene_subject(scene_list *l, const scene_eyes *e, int n, int n_inside, const float c[3],
                          const float ax[3]) {
    for (int i = 0; i < n; i++) {
        float d[3], p[3], nrm[3];
        scene_ball(d, 1);
        for (int a = 0; a < 3; a++)
            p[a] = c[a] + ax[a] * d[a], nrm[a] = d[a] / ax[a];
        float len = sqrtf(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]), facing = -1;
        for (int k = 0; k < e->n; k++) { /* the cosine of the most frontal view */
            float v[3] = {e->eye[k][0] - p[0], e->eye[k][1] - p[1], e->eye[k][2] - p[2]};
            float cs = (v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2]) /
                       (len * sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
            facing = cs > facing ? cs : facing;
        }
        int group = facing > 0.1f ? GROUP_SUBJECT : facing < -0.3f ? GROUP_HIDDEN : GROUP_EDGE;
        scene_add(l, group, p, 0.045f, 5.0f, 0); /* trained opaque: T behind it < 1/255 */
    }
    for (int i = 0; i < n_inside; i++) {
        float d[3], p[3];
        scene_ball(d, 0);
        for (int a = 0; a < 3; a++)
            p[a] = c[a] + 0.6f * ax[a] * d[a];
        scene_add(l, GROUP_HIDDEN, p, 0.05f, 0.5f, 0);
    }
}

/* The floor: n flat Gaussians on a jittered grid over [-half, half]^2 at z = 0 (a textured floor
 * trains into a dense opaque layer: one grid cell apart at opacity 0.99, a ray through it keeps
 * T < 0.003). */
static void scene_floor(scene_list *l, int n, float half) {
    int side = (int)ceilf(sqrtf((float)n));
    float cell = 2 * half / side;
    for (int i = 0; i < n; i++) {
        float p[3] = {-half + cell * ((float)(i % side) + scene_rand()),
                      -half + cell * ((float)(i / side) + scene_rand()), 0.004f * (scene_rand() - 0.5f)};
        scene_add(l, GROUP_PLANE, p, cell, 5.0f, 1);
    }
}

static void scene_floaters(scene_list *l, int n, float r_lo, float r_hi, float z_lo) {
    for (int i = 0; i < n; i++) {
        float d[3];
        scene_ball(d, 1);
        float r = r_lo + (r_hi - r_lo) * scene_rand();
        float p[3] = {r * d[0], r * d[1], z_lo + fabsf(r * d[2])};
        scene_add(l, GROUP_FLOATERS, p, 0.03f, 1.0f, 0);
    }
}

/* n random starts in the block [-half, half]^2 x [-0.85, -0.15] under the floor (3 sigmas below it). */
static void scene_under_floor(scene_list *l, int n, float half) {
    for (int i = 0; i < n; i++) {
        float p[3] = {2 * half * scene_rand() - half, 2 * half * scene_rand() - half, -0.15f - 0.7f * scene_rand()};
        scene_add(l, GROUP_HIDDEN, p, 0.05f, 0.5f, 0);
    }
}

static void scene_sheet(subject_scene *s, scene_list *l, scene_eyes *e) {
    const float target[3] = {0, 0, 0.35f}, ax[3] = {0.45f, 0.3f, 0.35f};
    for (int k = 0; k < 24; k++)
        scene_camera(s, e, -90 + 180.0f * k / 23, 20 + 15.0f * (float)(k % 3), 2.6f, target, k % 2 ? 96 : 72,
                     k % 2 ? 72 : 96);
    scene_subject(l, e, 2000, 400, target, ax);
    scene_floor(l, 4000, 2.0f);
    scene_under_floor(l, 2000, 1.2f);
    scene_floaters(l, 40, 1.0f, 1.8f, 0.3f);
}

static void scene_floor_ring(subject_scene *s, scene_list *l, scene_eyes *e) {
    const float target[3] = {0, 0, 0.45f}, ax[3] = {0.25f, 0.25f, 0.45f}; /* a can */
    for (int k = 0; k < 20; k++)
        scene_camera(s, e, -95 + 190.0f * k / 19, 30, 2.8f, target, k % 3 ? 96 : 72, k % 3 ? 72 : 96);
    scene_subject(l, e, 2000, 0, target, ax);
    scene_floor(l, 5000, 3.0f);
    scene_under_floor(l, 1000, 1.5f);
    scene_floaters(l, 30, 1.0f, 1.8f, 0.3f);
}

/* The wall is the plane x = -0.55 of the local frame (z up), the relief a ball in front of it. */
static void scene_wall(subject_scene *s, scene_list *l, scene_eyes *e) {
    const float target[3] = {-0.55f, 0, 0}, c[3] = {0, 0, 0}, ax[3] = {0.5f, 0.5f, 0.5f};
    for (int k = 0; k < 15; k++)
        scene_camera(s, e, -60 + 120.0f * k / 14, (float)(k % 3 - 1) * 15, 4.0f, target, 64, 64);
    scene_subject(l, e, 2000, 300, c, ax);
    for (int i = 0; i < 3000; i++) {
        float p[3] = {-0.55f, 8 * scene_rand() - 4, 8 * scene_rand() - 4};
        scene_add(l, GROUP_PLANE, p, 0.03f, 2.0f, 0);
    }
    for (int i = 0; i < 40; i++) {
        float r = 1.5f + 1.5f * scene_rand(), ang = (float)M_PI * (scene_rand() - 0.5f);
        float p[3] = {r * cosf(ang), r * sinf(ang), 2 * scene_rand() - 1};
        scene_add(l, GROUP_FLOATERS, p, 0.03f, 2.0f, 0);
    }
}

/* Makes scene `which`; returns -1 without memory. */
static int subject_scene_make(subject_scene *s, int which) {
    memset(s, 0, sizeof *s);
    scene_rng = 2024u + 17u * (unsigned)which;
    scene_rotation(s->rot);
    const float z[3] = {0, 0, 1};
    scene_turn(s->up, s->rot, z);
    scene_list l;
    scene_eyes e;
    memset(&l, 0, sizeof l);
    e.n = 0;
    if (which == SCENE_SHEET)
        scene_sheet(s, &l, &e);
    else if (which == SCENE_FLOOR)
        scene_floor_ring(s, &l, &e);
    else
        scene_wall(s, &l, &e);
    const float c_l[3] = {0, 0, which == SCENE_WALL ? 0.0f : which == SCENE_SHEET ? 0.35f : 0.45f};
    scene_turn(s->centre, s->rot, c_l);
    s->start[0] = 0;
    for (int k = 0; k < GROUP_COUNT; k++)
        s->start[k + 1] = s->start[k] + l.n[k];
    int n = s->start[GROUP_COUNT], rc = 0;
    vw_error err;
    if (vw_gaussians_init(&s->g, n, n, &err) != VW_OK) rc = -1;
    for (int k = 0; rc == 0 && k < GROUP_COUNT; k++)
        for (int i = 0; i < l.n[k]; i++)
            scene_put(s, s->start[k] + i, &l.items[k][i]);
    for (int k = 0; k < GROUP_COUNT; k++)
        free(l.items[k]);
    return rc;
}

static void subject_scene_free(subject_scene *s) {
    vw_gaussians_free(&s->g);
}

/* Kept counts per group of keep [nk]. */
static void subject_scene_count(int kept[GROUP_COUNT], const subject_scene *s, const int *keep, int nk) {
    memset(kept, 0, GROUP_COUNT * sizeof *kept);
    for (int t = 0; t < nk; t++)
        for (int k = 0; k < GROUP_COUNT; k++)
            if (keep[t] >= s->start[k] && keep[t] < s->start[k + 1]) kept[k]++;
}

#endif
