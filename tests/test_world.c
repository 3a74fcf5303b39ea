/* test_world.c: Gaussian -> instance placement, selection, isolation, the area-matched k. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "test_meshes.h"
#include "veggie/axis_perm.h"
#include "vw_test.h"
#include "world/world.h"
#include "world/scale_auto.h"
#include "world/select.h"

static float det3(const float m[9]) {
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

static unsigned rng = 12345u;
static float frand(void) {
    rng = rng * 1664525u + 1013904223u;
    return (rng >> 8) * (1.0f / 16777216.0f);
}

static void random_quat(float q[4]) {
    for (int i = 0; i < 4; i++)
        q[i] = 2 * frand() - 1;
    q[0] += 0.1f;
}

static void test_axis_perm_table(void) {
    /* Each row a permutation; parity by counting inversions agrees with the table's flag. */
    for (int p = 0; p < VW_AXIS_PERM_COUNT; p++) {
        const unsigned char *a = vw_axis_perm[p];
        VW_CHECK(a[0] != a[1] && a[1] != a[2] && a[0] != a[2]);
        int inv = (a[0] > a[1]) + (a[0] > a[2]) + (a[1] > a[2]);
        VW_CHECK_INT(inv % 2, vw_axis_perm_is_odd(p));
    }
}

static void test_place_proper_and_mapped(void) {
    const float ext[3] = {2.0f, 1.0f, 0.5f};
    for (int trial = 0; trial < 50; trial++) {
        float q[4], sigma[3] = {0.1f + frand(), 0.1f + frand(), 0.1f + frand()}, rg[9];
        random_quat(q);
        vw_quat_to_mat3(rg, q);
        for (int p = 0; p < 6; p++) {
            float rot[9], scale[3];
            double dist;
            vw_instance_place(rot, scale, &dist, q, sigma, ext, p, 1.5f, VW_SCALE_AXIS);
            VW_CHECK_NEAR(det3(rot), 1.0, 1e-4);
            /* Orthonormal: R^T R = I. */
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) {
                    float d = rot[a] * rot[b] + rot[3 + a] * rot[3 + b] + rot[6 + a] * rot[6 + b];
                    VW_CHECK_NEAR(d, a == b, 1e-4);
                }
            for (int j = 0; j < 3; j++) {
                int pj = vw_axis_perm[p][j];
                /* Local axis p_j lies along the Gaussian's axis j (up to sign)... */
                float dot = rot[pj] * rg[j] + rot[3 + pj] * rg[3 + j] + rot[6 + pj] * rg[6 + j];
                VW_CHECK_NEAR(fabsf(dot), 1.0, 1e-4);
                /* ...and spans k standard deviations either side of the mean. */
                VW_CHECK_NEAR(scale[pj] * ext[pj], 2 * 1.5f * sigma[j], 1e-4);
            }
            /* Even permutations keep every sign; odd ones flip exactly one axis. */
            int flips = 0;
            for (int j = 0; j < 3; j++) {
                int pj = vw_axis_perm[p][j];
                float dot = rot[pj] * rg[j] + rot[3 + pj] * rg[3 + j] + rot[6 + pj] * rg[6 + j];
                flips += dot < 0;
            }
            VW_CHECK_INT(flips, vw_axis_perm_is_odd(p));
        }
    }
}

static void test_place_uniform_and_distortion(void) {
    const float ext[3] = {2.0f, 1.0f, 0.5f}, q[4] = {1, 0, 0, 0};
    /* A Gaussian of the box's own shape, axes in order: no distortion, identity rotation. */
    float sigma[3] = {0.4f, 0.2f, 0.1f}, rot[9], scale[3];
    double dist;
    vw_instance_place(rot, scale, &dist, q, sigma, ext, 0, 2.0f, VW_SCALE_UNIFORM);
    VW_CHECK_NEAR(dist, 0.0, 1e-6);
    VW_CHECK_NEAR(scale[0], 0.8, 1e-5);
    VW_CHECK_NEAR(scale[1], 0.8, 1e-5);
    VW_CHECK_NEAR(rot[0], 1.0, 1e-6);
    /* A sphere-shaped Gaussian on a 2:1:0.5 box: fit factors 1/2, 1, 2 -> distortion 4 - 1 = 3,
     * uniform factor their geometric mean 1 (times 2k sigma = 1). */
    float s2[3] = {0.25f, 0.25f, 0.25f};
    vw_instance_place(rot, scale, &dist, q, s2, ext, 0, 2.0f, VW_SCALE_UNIFORM);
    VW_CHECK_NEAR(dist, 3.0, 1e-5);
    VW_CHECK_NEAR(scale[0], 1.0, 1e-5);
    VW_CHECK_NEAR(scale[2], 1.0, 1e-5);
    vw_instance_place(rot, scale, &dist, q, s2, ext, 0, 2.0f, VW_SCALE_AXIS);
    VW_CHECK_NEAR(scale[0], 0.5, 1e-5);
    VW_CHECK_NEAR(scale[2], 2.0, 1e-5);
}

static int make_gaussians(vw_gaussians *g, int n) {
    vw_error err;
    if (vw_gaussians_init(g, n, n, &err) != VW_OK) return -1;
    for (int i = 0; i < n; i++) {
        vw_quats(g)[4 * i] = 1;
        for (int a = 0; a < 3; a++)
            vw_log_scales(g)[3 * i + a] = logf(0.1f);
    }
    return 0;
}

static void test_build_world(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, 4) == 0);
    int16_t veg[4] = {0, 1, -1, 0};
    uint8_t perm[4] = {0, 3, 0, 5};
    float *mu = vw_means(&g);
    mu[0] = 1, mu[1] = 2, mu[2] = 3;
    mu[9] = NAN; /* Gaussian 3: skipped */
    vw_world w;
    vw_error err;
    int skipped;
    vw_build_options bo = {1.0f, VW_SCALE_AXIS};
    vw_assignment a = {4, 4, veg, perm};
    vw_world_source src = {&g, &a, NULL, 0, &c};
    VW_REQUIRE_OK(vw_world_build(&w, &skipped, &src, &bo, &err), &err);
    VW_CHECK_INT(w.n, 2);
    VW_CHECK_INT(skipped, 1);
    VW_CHECK_INT(w.inst[0].veggie, 0);
    VW_CHECK_INT(w.inst[1].veggie, 1);
    VW_CHECK_INT(w.inst[1].perm, 3);
    VW_CHECK_NEAR(w.inst[0].pos[2], 3.0, 0);
    /* Box (2, 1, 0.5) fitted to sigma 0.1, k 1: spans +-0.1 on every axis around (1, 2, 3). The
     * ball around the origin (radius 0.1): bounds from -0.1 to 3.1 on z. */
    VW_CHECK_NEAR(w.hi[0], 1.1, 1e-5);
    VW_CHECK_NEAR(w.lo[2], -0.1, 1e-5);
    VW_CHECK_NEAR(w.hi[2], 3.1, 1e-5);
    /* Distortion of the box: fit factors 0.1, 0.2, 0.4 -> 3; the ball: 0. Mean 1.5. */
    VW_CHECK_NEAR(w.mean_distortion, 1.5, 1e-5);
    vw_world_free(&w);
    /* A vegetable outside the catalog is an error naming the Gaussian. */
    veg[1] = 7;
    VW_CHECK_FAILS(vw_world_build(&w, NULL, &src, &bo, &err), &err, VW_ERR_VALUE, "Gaussian 1");
    veg[1] = 1, perm[0] = 6;
    VW_CHECK_FAILS(vw_world_build(&w, NULL, &src, &bo, &err), &err, VW_ERR_VALUE, "veggie_perm");
    vw_gaussians_free(&g);
    tm_catalog_free(&c);
}

static void test_select_filters(void) {
    vw_gaussians g;
    int n = 100;
    VW_REQUIRE(make_gaussians(&g, n) == 0);
    for (int i = 0; i < n; i++) {
        vw_means(&g)[3 * i] = (float)i; /* x = i */
        vw_opacity(&g)[i] = vw_logitf(0.005f + 0.99f * i / n);
        vw_log_scales(&g)[3 * i] = logf(0.02f * (1 + i % 10));
    }
    int *keep = malloc(n * sizeof *keep), nk;
    vw_select_stats st;
    vw_error err;
    vw_select_options o;
    memset(&o, 0, sizeof o);
    o.opacity_min = 0.5f;
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    /* 0.005 + 0.99 i / 100 >= 0.5  <=>  i >= 50. */
    VW_CHECK_INT(nk, 50);
    VW_CHECK_INT(keep[0], 50);
    VW_CHECK_INT(st.n_opacity, 50);
    memset(&o, 0, sizeof o);
    o.has_crop = 1;
    float lo[3] = {10, -1, -1}, hi[3] = {19.5f, 1, 1};
    memcpy(o.crop_lo, lo, sizeof lo), memcpy(o.crop_hi, hi, sizeof hi);
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    VW_CHECK_INT(nk, 10);
    VW_CHECK_INT(keep[9], 19);
    /* An oriented box: centre (50,0,0), its first axis along world y, half sizes (1, 5, 1):
     * world x within 5 of 50 -> 45..55. */
    memset(&o, 0, sizeof o);
    o.has_obox = 1;
    float c3[3] = {50, 0, 0}, R[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, h3[3] = {1, 5, 1};
    memcpy(o.obox_center, c3, sizeof c3), memcpy(o.obox_rot, R, sizeof R), memcpy(o.obox_half, h3, sizeof h3);
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    VW_CHECK_INT(nk, 11);
    VW_CHECK_INT(keep[0], 45);
    /* Size: the largest sigma is max(0.02 (1 + i%10), 0.1): at most 0.1 for i%10 <= 4. */
    memset(&o, 0, sizeof o);
    o.size_max = 0.0999f;
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    VW_CHECK_INT(nk, 0); /* every Gaussian has sigma_y = sigma_z = 0.1 */
    o.size_max = 0.1001f;
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    VW_CHECK_INT(nk, 50);
    /* The budget keeps exactly the most important, in index order. */
    memset(&o, 0, sizeof o);
    o.max_instances = 7;
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    VW_CHECK_INT(nk, 7);
    float min_kept = 1e30f;
    for (int t = 0; t < nk; t++)
        min_kept = fminf(min_kept, vw_gaussian_importance(&g, keep[t]));
    int above = 0;
    for (int i = 0; i < n; i++)
        above += vw_gaussian_importance(&g, i) > min_kept;
    VW_CHECK(above <= 6);
    for (int t = 1; t < nk; t++)
        VW_CHECK(keep[t] > keep[t - 1]);
    /* Bad options are refused. */
    memset(&o, 0, sizeof o);
    o.has_crop = 1;
    o.crop_lo[0] = 1;
    VW_CHECK_FAILS(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err, VW_ERR_ARG, "crop box");
    free(keep);
    vw_gaussians_free(&g);
}

static void look_at(vw_camera *cam, const double eye[3], const double target[3]) {
    double z[3], n = 0, up[3] = {0, 0, 1}, x[3], y[3];
    for (int a = 0; a < 3; a++)
        z[a] = target[a] - eye[a], n += z[a] * z[a];
    for (int a = 0; a < 3; a++)
        z[a] /= sqrt(n);
    x[0] = z[1] * up[2] - z[2] * up[1], x[1] = z[2] * up[0] - z[0] * up[2], x[2] = z[0] * up[1] - z[1] * up[0];
    n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int a = 0; a < 3; a++)
        x[a] /= n;
    y[0] = z[1] * x[2] - z[2] * x[1], y[1] = z[2] * x[0] - z[0] * x[2], y[2] = z[0] * x[1] - z[1] * x[0];
    memset(cam, 0, sizeof *cam);
    for (int a = 0; a < 3; a++)
        cam->R[a] = x[a], cam->R[3 + a] = y[a], cam->R[6 + a] = z[a];
    for (int r = 0; r < 3; r++)
        cam->t[r] = -(cam->R[3 * r] * eye[0] + cam->R[3 * r + 1] * eye[1] + cam->R[3 * r + 2] * eye[2]);
    cam->width = cam->height = 64;
    cam->fx = cam->fy = 64;
    cam->cx = cam->cy = 32;
}

static void test_isolation(void) {
    /* A subject: 2000 Gaussians in a ball of radius 0.5 at (1, 2, 0.5); 40 floaters scattered
     * between radius 1.5 and 3 (inside the camera ring), and 200 far background Gaussians at 20. */
    const double target[3] = {1, 2, 0.5};
    int n_sub = 2000, n_float = 40, n_bg = 200, n = n_sub + n_float + n_bg;
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, n) == 0);
    for (int i = 0; i < n; i++) {
        float d[3], len;
        do {
            for (int a = 0; a < 3; a++)
                d[a] = 2 * frand() - 1;
            len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        } while (len > 1 || len < 1e-3f);
        float r = i < n_sub ? 0.5f * len : i < n_sub + n_float ? 1.5f + 1.5f * frand() : 20.0f;
        if (i >= n_sub) len = len > 0 ? len : 1, r /= len; /* on the shell at r */
        for (int a = 0; a < 3; a++)
            vw_means(&g)[3 * i + a] = (float)target[a] + d[a] * r;
    }
    vw_camera cams[12];
    for (int k = 0; k < 12; k++) {
        double ang = 2 * M_PI * k / 12, eye[3] = {target[0] + 4 * cos(ang), target[1] + 4 * sin(ang), target[2] + 1.5};
        look_at(&cams[k], eye, target);
    }
    float focus[3];
    VW_REQUIRE(vw_cameras_focus(focus, cams, 12, NULL) == VW_OK);
    for (int a = 0; a < 3; a++)
        VW_CHECK_NEAR(focus[a], target[a], 1e-4);
    /* No look-at point from one camera, nor from cameras all looking one way. */
    vw_error err;
    VW_CHECK_FAILS(vw_cameras_focus(focus, cams, 1, &err), &err, VW_ERR_VALUE, "1 camera: a look-at point needs");
    vw_camera parallel[2] = {cams[0], cams[0]};
    parallel[1].t[0] += 1;
    VW_CHECK_FAILS(vw_cameras_focus(focus, parallel, 2, &err), &err, VW_ERR_VALUE, "parallel axes");
    VW_CHECK_NEAR(focus[0], target[0], 1e-4); /* untouched */
    int *keep = malloc(n * sizeof *keep), nk;
    vw_select_stats st;
    vw_select_options o;
    memset(&o, 0, sizeof o);
    o.isolate = 1;
    o.keep_hidden = 1; /* the isolation steps alone: these subjects are solid balls, their insides hidden */
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, cams, 12, &o, &err), &err);
    int sub_kept = 0, other_kept = 0;
    for (int t = 0; t < nk; t++)
        *(keep[t] < n_sub ? &sub_kept : &other_kept) += 1;
    printf("isolation: kept %d of %d subject, %d of %d others; radius %.2f; region dropped %d, floaters %d\n", sub_kept,
           n_sub, other_kept, n_float + n_bg, st.iso.radius, st.iso.n_region, st.iso.n_outlier);
    VW_CHECK(sub_kept >= n_sub * 95 / 100);
    VW_CHECK_INT(other_kept, 0);
    /* Without cameras only the floater filter runs: it still drops the far background. */
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    other_kept = 0;
    for (int t = 0; t < nk; t++)
        other_kept += keep[t] >= n_sub + n_float;
    VW_CHECK_INT(other_kept, 0);
    free(keep);
    vw_gaussians_free(&g);
}

/* Uniform point in the unit ball. */
static void ball_point(float d[3]) {
    float len;
    do {
        for (int a = 0; a < 3; a++)
            d[a] = 2 * frand() - 1;
        len = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    } while (len > 1);
}

/* Kept counts per group: group g holds indices [start[g], start[g + 1]). */
static void count_kept(int *kept, const int *keep, int nk, const int *start, int n_groups) {
    for (int gi = 0; gi < n_groups; gi++)
        kept[gi] = 0;
    for (int t = 0; t < nk; t++)
        for (int gi = 0; gi < n_groups; gi++)
            if (keep[t] >= start[gi] && keep[t] < start[gi + 1]) kept[gi]++;
}

/* A piece inside the subject's sphere, big enough to stay as a piece (7.5 % of the subject), that
 * no view's centre looks at (a phone capture's sky, faked by a cloud above the subject): it goes
 * with cameras, and stays without them (no hits to weigh it by). */
static void test_isolation_drops_unlooked_piece(void) {
    const double target[3] = {0, 0, 0};
    int n_sub = 2000, n_cloud = 150, n = n_sub + n_cloud;
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, n) == 0);
    for (int i = 0; i < n; i++) {
        float d[3];
        ball_point(d);
        for (int a = 0; a < 3; a++)
            vw_means(&g)[3 * i + a] = i < n_sub ? 0.5f * d[a] : 0.05f * d[a] + (a == 2 ? 0.72f : 0.0f);
        vw_opacity(&g)[i] = 3;
        for (int a = 0; a < 3; a++)
            vw_log_scales(&g)[3 * i + a] = logf(0.02f);
    }
    /* A ring at the subject's height, 2.5 away: the cloud, 15-17 degrees above the axis, is in
     * every frame but outside its central half (14 degrees). */
    vw_camera cams[12];
    for (int k = 0; k < 12; k++) {
        double ang = 2 * M_PI * k / 12, eye[3] = {2.5 * cos(ang), 2.5 * sin(ang), 0};
        look_at(&cams[k], eye, target);
    }
    int *keep = malloc(n * sizeof *keep), nk, kept[2];
    const int start[3] = {0, n_sub, n};
    vw_select_stats st;
    vw_select_options o;
    memset(&o, 0, sizeof o);
    o.isolate = 1;
    o.keep_hidden = 1;
    vw_error err;
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, cams, 12, &o, &err), &err);
    count_kept(kept, keep, nk, start, 2);
    printf("unlooked piece: kept %d of %d subject, %d of %d cloud; radius %.2f, %d hits, %d in pieces\n", kept[0],
           n_sub, kept[1], n_cloud, st.iso.radius, st.iso.n_hits, st.iso.n_pieces);
    VW_CHECK(st.iso.radius > 0.78f); /* the cloud is inside the sphere: step 6 is what drops it */
    VW_CHECK(kept[0] >= n_sub * 95 / 100);
    VW_CHECK_INT(kept[1], 0);
    VW_CHECK(st.iso.n_pieces >= n_cloud * 9 / 10);
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, NULL, 0, &o, &err), &err);
    count_kept(kept, keep, nk, start, 2);
    VW_CHECK(kept[1] >= n_cloud * 9 / 10);
    free(keep);
    vw_gaussians_free(&g);
}

static void test_isolation_wall(void) {
    /* The fox's case, generated: a subject (a ball of radius 0.5, 1500 Gaussians) 0.05 in front of a
     * wall (the plane x = -0.55, 8 x 8, 3000 Gaussians), 40 floaters between the cameras and the
     * subject, and 15 cameras on a 120-degree arc in front of the wall at distance 4 that all look at
     * a point on the wall behind the subject (as the fox's cameras turn about a point in the wall,
     * so their least-squares look-at point is not the subject). */
    const int start[5] = {0, 1500, 4500, 4540, 4560};
    int n = start[4];
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, n) == 0);
    float *mu = vw_means(&g);
    for (int i = 0; i < n; i++) {
        float d[3];
        vw_opacity(&g)[i] = 2.0f; /* opacity 0.88 */
        if (i < start[1]) {
            ball_point(d);
            for (int a = 0; a < 3; a++)
                mu[3 * i + a] = 0.5f * d[a];
        } else if (i < start[2]) {
            mu[3 * i] = -0.55f, mu[3 * i + 1] = 8 * frand() - 4, mu[3 * i + 2] = 8 * frand() - 4;
        } else if (i < start[3]) {
            float r = 1.5f + 1.5f * frand(), ang = (float)M_PI * (frand() - 0.5f);
            mu[3 * i] = r * cosf(ang), mu[3 * i + 1] = r * sinf(ang), mu[3 * i + 2] = 2 * frand() - 1;
        } else { /* a clump of 20 floaters within 0.05 of (0.3, 0.6, 0.6), past SOR's 8 neighbours */
            ball_point(d);
            mu[3 * i] = 0.3f + 0.05f * d[0], mu[3 * i + 1] = 0.6f + 0.05f * d[1], mu[3 * i + 2] = 0.6f + 0.05f * d[2];
        }
    }
    for (int i = 0; i < n; i++)
        vw_log_scales(&g)[3 * i] = vw_log_scales(&g)[3 * i + 1] = vw_log_scales(&g)[3 * i + 2] = logf(0.03f);
    vw_camera cams[15];
    const double target[3] = {-0.55, 0, 0};
    for (int k = 0; k < 15; k++) {
        double ang = M_PI / 180 * (-60 + 120.0 * k / 14), el = M_PI / 180 * (k % 3 - 1) * 15;
        double eye[3] = {4 * cos(ang) * cos(el), 4 * sin(ang) * cos(el), 4 * sin(el)};
        look_at(&cams[k], eye, target);
    }
    int *keep = malloc((size_t)n * sizeof *keep), nk, kept[4];
    vw_select_stats st;
    vw_select_options o;
    vw_error err;
    memset(&o, 0, sizeof o);
    o.isolate = 1;
    o.keep_hidden = 1; /* the isolation steps alone: these subjects are solid balls, their insides hidden */
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, cams, 15, &o, &err), &err);
    count_kept(kept, keep, nk, start, 4);
    printf("isolation, wall: kept %d of %d subject, %d of %d wall, %d of %d floaters; centre (%.2f, %.2f, %.2f), "
           "radius %.2f, plane %d (%.2f %.2f %.2f %.2f); dropped %d unseen, %d region, %d background, %d pieces, "
           "%d floaters; clump kept %d of %d\n",
           kept[0], start[1], kept[1], start[2] - start[1], kept[2], start[3] - start[2], (double)st.iso.center[0],
           (double)st.iso.center[1], (double)st.iso.center[2], (double)st.iso.radius, st.iso.has_plane,
           (double)st.iso.plane[0], (double)st.iso.plane[1], (double)st.iso.plane[2], (double)st.iso.plane[3],
           st.iso.n_unseen, st.iso.n_region, st.iso.n_background, st.iso.n_pieces, st.iso.n_outlier, kept[3],
           start[4] - start[3]);
    VW_CHECK(kept[0] >= start[1] * 95 / 100);
    VW_CHECK(kept[1] <= 3);
    VW_CHECK_INT(kept[2], 0);
    VW_CHECK_INT(kept[3], 0);
    VW_CHECK(st.iso.n_pieces >= start[4] - start[3]);
    VW_CHECK(st.iso.has_plane);
    VW_CHECK(st.iso.plane[0] > 0.99f); /* the wall's normal, towards the cameras */
    /* The least-squares look-at point is on the wall, behind the subject; the centre of the
     * central surface hits is on the subject. */
    VW_CHECK(st.iso.center[0] > -0.5f && st.iso.center[0] < 0.5f);
    free(keep);
    vw_gaussians_free(&g);
}

static void test_isolation_keeps_flat_base(void) {
    /* A lego-like subject on its own flat base, nothing else, cameras on a ring above: the base is
     * a plane behind the centre for every camera but does not reach past the sphere, so it stays. */
    const int start[3] = {0, 1500, 2300};
    int n = start[2];
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, n) == 0);
    float *mu = vw_means(&g);
    for (int i = 0; i < n; i++) {
        vw_opacity(&g)[i] = 2.0f;
        for (int a = 0; a < 3; a++)
            vw_log_scales(&g)[3 * i + a] = logf(0.03f);
        if (i < start[1]) {
            float d[3];
            ball_point(d);
            for (int a = 0; a < 3; a++)
                mu[3 * i + a] = 0.45f * d[a];
        } else {
            float r = 0.6f * sqrtf(frand()), ang = 2 * (float)M_PI * frand();
            mu[3 * i] = r * cosf(ang), mu[3 * i + 1] = r * sinf(ang), mu[3 * i + 2] = -0.5f;
        }
    }
    vw_camera cams[12];
    const double target[3] = {0, 0, 0};
    for (int k = 0; k < 12; k++) {
        double ang = 2 * M_PI * k / 12, eye[3] = {4 * cos(ang) * cos(0.5), 4 * sin(ang) * cos(0.5), 4 * sin(0.5)};
        look_at(&cams[k], eye, target);
    }
    int *keep = malloc((size_t)n * sizeof *keep), nk, kept[2];
    vw_select_stats st;
    vw_select_options o;
    vw_error err;
    memset(&o, 0, sizeof o);
    o.isolate = 1;
    o.keep_hidden = 1; /* the isolation steps alone: these subjects are solid balls, their insides hidden */
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &g, NULL, cams, 12, &o, &err), &err);
    count_kept(kept, keep, nk, start, 2);
    printf("isolation, flat base: kept %d of %d subject, %d of %d base; radius %.2f, plane %d\n", kept[0], start[1],
           kept[1], start[2] - start[1], (double)st.iso.radius, st.iso.has_plane);
    VW_CHECK(kept[0] >= start[1] * 95 / 100);
    VW_CHECK(kept[1] >= (start[2] - start[1]) * 95 / 100);
    free(keep);
    vw_gaussians_free(&g);
}

static void test_k_area_match_sphere(void) {
    /* A sphere of radius k sigma covers pi k^2 sigma^2; an opaque isotropic Gaussian's alpha mass
     * is 2 pi sigma^2: equal at k = sqrt(2). */
    vw_mesh m;
    VW_REQUIRE(tm_icosphere(&m, 4, 200, 200, 200) == 0);
    float ext[3] = {2, 2, 2}, sigma[3] = {0.3f, 0.3f, 0.3f};
    float k = vw_k_area_match(&m, ext, sigma, 0, VW_SCALE_UNIFORM, 16, 256, 1);
    VW_CHECK_NEAR(k, sqrtf(2.0f), 0.02);
    /* A flat Gaussian on a box of its own shape: seen edge-on both vanish; k stays finite. */
    vw_mesh b;
    VW_REQUIRE(tm_box(&b, 2, 1, 0.5f) == 0);
    float ext_b[3] = {2, 1, 0.5f}, sig_b[3] = {0.4f, 0.2f, 0.1f};
    float kb = vw_k_area_match(&b, ext_b, sig_b, 0, VW_SCALE_UNIFORM, 64, 128, 2);
    VW_CHECK(kb > 0.8f && kb < 1.6f);
    printf("area-matched k: sphere %.3f (sqrt 2 = 1.414), box %.3f\n", k, kb);
    tm_mesh_free(&m);
    tm_mesh_free(&b);
}

int main(void) {
    VW_RUN(test_axis_perm_table);
    VW_RUN(test_place_proper_and_mapped);
    VW_RUN(test_place_uniform_and_distortion);
    VW_RUN(test_build_world);
    VW_RUN(test_select_filters);
    VW_RUN(test_isolation);
    VW_RUN(test_isolation_wall);
    VW_RUN(test_isolation_drops_unlooked_piece);
    VW_RUN(test_isolation_keeps_flat_base);
    VW_RUN(test_k_area_match_sphere);
    return vw_test_finish();
}
