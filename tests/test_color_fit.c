/* test_color_fit.c: light capture (world.h vw_light), the renderer's sample hits (render.h
 * vw_render_hits) and the colours fitted to photos (render/color_fit.h, and the world stage's
 * use of it): capture ignores our sun and casts no secondary ray, hits agree with the render,
 * the fit recovers gains a world was photographed with and leaves an unseen instance alone, the
 * world stage fits on the training photos only, and the GLB says unlit under capture. */
#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "data/splat_ply.h"
#include "export/export.h"
#include "pipeline/world_run.h"
#include "render/auto_k.h"
#include "render/color_fit.h"
#include "render/composite.h"
#include "render/orbit.h"
#include "render/render.h"
#include "report/frames_out.h"
#include "scene_fixtures.h"
#include "test_meshes.h"
#include "vw_test.h"
#include "world/color.h"
#include "world/world.h"

enum { N = 24, W = 160, H = 120 };

/* N Gaussians on a 6 x 4 grid in z = 0, every one colour rgb; plus, when far, one more far off
 * to the side where no camera of cameras() looks. */
static int grid_world(vw_world *w, const vw_catalog *c, const float rgb[3], int far) {
    vw_gaussians g;
    vw_error err;
    int n = N + far;
    if (vw_gaussians_init(&g, n, n, &err) != VW_OK) return -1;
    int16_t veg[N + 1];
    for (int i = 0; i < n; i++) {
        float *q = vw_quats(&g) + 4 * i, *mu = vw_means(&g) + 3 * i;
        q[0] = 1, q[1] = q[2] = q[3] = 0;
        mu[0] = i < N ? (float)(i % 6) - 2.5f : 60, mu[1] = i < N ? (float)(i / 6) - 1.5f : 0, mu[2] = 0;
        for (int a = 0; a < 3; a++) {
            vw_log_scales(&g)[3 * i + a] = logf(a == 2 ? 0.1f : 0.3f);
            vw_sh_dc(&g)[3 * i + a] = (rgb[a] - 0.5f) / VW_SH_C0;
        }
        veg[i] = 1; /* the ball */
    }
    vw_assignment a = {n, n, veg, NULL};
    vw_world_source src = {&g, &a, NULL, 0, c};
    vw_status s = vw_world_build(w, NULL, &src, NULL, &err);
    vw_gaussians_free(&g);
    return s == VW_OK ? 0 : -1;
}

/* The test catalog and grid_world's grid on it, under tint (the light left to the caller). */
static void tinted_grid(vw_world *w, vw_catalog *c, const float rgb[3], int far) {
    VW_REQUIRE(tm_catalog(c) == 0);
    VW_REQUIRE(grid_world(w, c, rgb, far) == 0);
    vw_color_options o;
    vw_error err;
    VW_REQUIRE_OK(vw_color_parse(&o, "tint", &err), &err);
    VW_REQUIRE_OK(vw_world_set_color(w, c, &o, &err), &err);
}

/* Camera k of three looking down at the grid from above. */
static void camera(vw_camera *cam, int k) {
    const float eyes[3][3] = {{0, -2, 6}, {2, 1, 6}, {-1.5f, 1.5f, 6.5f}}, target[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    vw_camera_look_at(cam, eyes[k], target, up, 55, W, H);
}

static int render(uint8_t *rgb, float *cov, vw_render_stats *st, const vw_world *w, const vw_camera *cam,
                  float sun_azimuth) {
    vw_renderer *r;
    vw_error err;
    if (vw_renderer_new(&r, w, &err) != VW_OK) return -1;
    vw_render_options o;
    memset(&o, 0, sizeof o);
    o.spp = 16, o.adaptive = -1, o.sun_azimuth_deg = sun_azimuth, o.sun_elevation_deg = 40;
    vw_status s = vw_render_view(rgb, cov, st, r, cam, &o, NULL, NULL, &err);
    vw_renderer_free(r);
    return s == VW_OK ? 0 : -1;
}

static void test_capture_ignores_our_sun(void) {
    vw_catalog c;
    vw_world w;
    const float blue[3] = {0.2f, 0.3f, 0.8f};
    tinted_grid(&w, &c, blue, 0);
    uint8_t *a = malloc(W * H * 3), *b = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov);
    VW_REQUIRE(a && b && cov);
    vw_camera cam;
    camera(&cam, 0);
    vw_render_stats st;
    /* Our sun: the image moves with it. */
    VW_REQUIRE(render(a, cov, &st, &w, &cam, 30) == 0);
    VW_REQUIRE(render(b, cov, &st, &w, &cam, 200) == 0);
    VW_CHECK(memcmp(a, b, W * H * 3) != 0);
    VW_CHECK(st.rays_shadow > 0 && st.rays_ao > 0);
    /* Capture: no sun, no sky, no secondary ray; the covered pixels average the Gaussians' colour. */
    w.light = VW_LIGHT_CAPTURE;
    VW_REQUIRE(render(a, cov, &st, &w, &cam, 30) == 0);
    VW_REQUIRE(render(b, cov, &st, &w, &cam, 200) == 0);
    VW_CHECK(memcmp(a, b, W * H * 3) == 0);
    VW_CHECK(st.rays_shadow == 0 && st.rays_ao == 0);
    double sum[3] = {0, 0, 0}, n = 0;
    for (int p = 0; p < W * H; p++)
        if (cov[p] > 0.99f) {
            for (int k = 0; k < 3; k++)
                sum[k] += a[3 * p + k];
            n++;
        }
    VW_REQUIRE(n > 100);
    printf("capture: covered mean (%.0f %.0f %.0f) for the Gaussians' (%.0f %.0f %.0f)\n", sum[0] / n, sum[1] / n,
           sum[2] / n, 255.0 * blue[0], 255.0 * blue[1], 255.0 * blue[2]);
    for (int k = 0; k < 3; k++)
        VW_CHECK_NEAR(sum[k] / n, 255.0 * blue[k], 14);
    free(a), free(b), free(cov);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

/* Hits on a 4 x 4 grid agree with the render's coverage, and under capture their radiance times
 * the instance's gain is the render's colour. */
static void test_hits_agree_with_render(void) {
    vw_catalog c;
    vw_world w;
    const float green[3] = {0.3f, 0.7f, 0.2f};
    tinted_grid(&w, &c, green, 0);
    w.light = VW_LIGHT_CAPTURE;
    vw_camera cam;
    camera(&cam, 1);
    uint8_t *rgb = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov), *rad = malloc(W * H * 16 * 3 * sizeof *rad);
    int *inst = malloc(W * H * 16 * sizeof *inst);
    VW_REQUIRE(rgb && cov && rad && inst);
    VW_REQUIRE(render(rgb, cov, NULL, &w, &cam, 0) == 0);
    vw_renderer *r;
    vw_error err;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    VW_REQUIRE_OK(vw_render_hits(inst, rad, r, &cam, 4, NULL, NULL, &err), &err);
    double dcov = 0, dcol = 0;
    int full = 0;
    for (int p = 0; p < W * H; p++) {
        int hits = 0;
        double m[3] = {0, 0, 0};
        for (int k = 0; k < 16; k++) {
            int i = inst[16 * p + k];
            VW_CHECK(i >= -1 && i < w.n);
            if (i < 0) continue;
            hits++;
            for (int a = 0; a < 3; a++) /* hits leave the gains out: times its gain, the render's colour */
                m[a] += rad[3 * (16 * p + k) + a] * w.tint[3 * i + a] / 16;
        }
        dcov += fabs(hits / 16.0 - cov[p]);
        if (hits < 16 || cov[p] < 1) continue;
        full++;
        for (int a = 0; a < 3; a++)
            dcol += fabs(255.0 * vw_color_linear_to_srgb((float)m[a]) - rgb[3 * p + a]) / 3;
    }
    printf("hits: mean |coverage difference| %.4f; %d covered pixels, mean colour difference %.2f levels\n",
           dcov / (W * H), full, full ? dcol / full : 0);
    VW_CHECK(dcov / (W * H) < 0.02);
    VW_REQUIRE(full > 100);
    VW_CHECK(dcol / full < 3);
    VW_CHECK_FAILS(vw_render_hits(inst, rad, r, &cam, 0, NULL, NULL, &err), &err, VW_ERR_ARG, "grid");
    vw_renderer_free(r);
    free(rgb), free(cov), free(rad), free(inst);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

/* Photos of the grid taken with other gains (each instance its own colour) under capture: the fit
 * from the Gaussians' gains comes back to them; the far instance no camera sees keeps its gain. */
static void test_fit_recovers_the_photographed_gains(void) {
    vw_catalog c;
    vw_world w;
    const float grey[3] = {0.5f, 0.5f, 0.5f};
    tinted_grid(&w, &c, grey, 1);
    w.light = VW_LIGHT_CAPTURE;
    float *prior = malloc(w.n * 3 * sizeof *prior), *truth = malloc(w.n * 3 * sizeof *truth);
    VW_REQUIRE(prior && truth);
    memcpy(prior, w.tint, w.n * 3 * sizeof *prior);
    unsigned seed = 7;
    for (int j = 0; j < w.n * 3; j++) {
        seed = seed * 1103515245u + 12345u;
        truth[j] = prior[j] * (0.2f + 0.9f * (float)((seed >> 8) & 0xffff) / 65535.0f);
    }
    memcpy(w.tint, truth, w.n * 3 * sizeof *truth);
    vw_camera cams[3];
    vw_image photos[3];
    uint8_t *rgb = malloc(W * H * 3);
    VW_REQUIRE(rgb != NULL);
    vw_error err;
    for (int k = 0; k < 3; k++) {
        camera(&cams[k], k);
        VW_REQUIRE(render(rgb, NULL, NULL, &w, &cams[k], 0) == 0);
        VW_REQUIRE_OK(vw_image_alloc(&photos[k], W, H, 0, &err), &err);
        for (int i = 0; i < W * H * 3; i++)
            photos[k].rgb[i] = rgb[i] / 255.0f;
    }
    memcpy(w.tint, prior, w.n * 3 * sizeof *prior);
    vw_renderer *r;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    vw_color_fit_stats st;
    VW_REQUIRE_OK(vw_color_fit(&w, r, cams, photos, 3, NULL, NULL, NULL, &st, &err), &err);
    double rel = 0;
    for (int j = 0; j < N * 3; j++)
        rel += fabs(w.tint[j] - truth[j]) / truth[j] / (N * 3);
    printf("fit: %d of %d instances seen, %lld samples, rms %.4f -> %.4f, mean relative gain error %.3f\n",
           st.instances_seen, st.instances, st.samples, st.rms_before, st.rms_after, rel);
    VW_CHECK_INT(st.instances_seen, N);
    VW_CHECK(st.rms_after < st.rms_before / 3);
    VW_CHECK(rel < 0.06);
    for (int a = 0; a < 3; a++) /* the far one: never seen, its prior */
        VW_CHECK(w.tint[3 * N + a] == prior[3 * N + a]);
    photos[1].width = W / 2;
    VW_CHECK_FAILS(vw_color_fit(&w, r, cams, photos, 3, NULL, NULL, NULL, &st, &err), &err, VW_ERR_ARG, "photo 1");
    photos[1].width = W;
    vw_renderer_free(r);
    for (int k = 0; k < 3; k++)
        vw_image_free(&photos[k]);
    free(rgb), free(prior), free(truth);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

/* --- the automatic k by likeness (render/auto_k.h) --- */

/* 24 Gaussians of sigma 0.1 on a ring of radius 1, red and blue in turn, 0.26 apart: balls of 1.3
 * sigma touch, and past that each covers its neighbour's edge. */
static void ring_splat(vw_gaussians *g, int16_t *veg) {
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(g, N, N, &err), &err);
    for (int i = 0; i < N; i++) {
        float a = 6.2831853f * (float)i / N, rgb[3] = {0.9f, 0.1f, 0.1f};
        if (i % 2) rgb[0] = 0.1f, rgb[1] = 0.2f, rgb[2] = 0.9f;
        vw_means(g)[3 * i] = cosf(a), vw_means(g)[3 * i + 1] = sinf(a), vw_means(g)[3 * i + 2] = 0;
        vw_quats(g)[4 * i] = 1;
        for (int k = 0; k < 3; k++)
            vw_log_scales(g)[3 * i + k] = logf(0.1f), vw_sh_dc(g)[3 * i + k] = (rgb[k] - 0.5f) / VW_SH_C0;
        vw_opacity(g)[i] = 8;
        veg[i] = 1; /* the ball */
    }
}

/* Photos of the ring's world at hull scale k0, tinted, under capture, over white. */
static void ring_photos(vw_image *photos, vw_camera *cams, int n, const vw_world_source *src, const float *pk,
                        const vw_color_options *co, float k0) {
    vw_world w;
    vw_build_options bo = {k0, VW_SCALE_UNIFORM};
    vw_error err;
    VW_REQUIRE_OK(vw_world_build(&w, NULL, src, &bo, &err), &err);
    VW_REQUIRE_OK(vw_world_tint(&w, pk, co, &err), &err);
    w.light = VW_LIGHT_CAPTURE;
    vw_renderer *r;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    uint8_t *rgb = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov), white[3] = {1, 1, 1};
    VW_REQUIRE(rgb && cov);
    vw_render_options ro = {.spp = 16, .adaptive = -1, .transparent = 1, .up = {0, 0, 1}};
    for (int v = 0; v < n; v++) {
        float a = 6.2831853f * (float)v / n, eye[3] = {2.0f * cosf(a), 2.0f * sinf(a), 3.5f}, target[3] = {0, 0, 0};
        const float up[3] = {0, 0, 1};
        vw_camera_look_at(&cams[v], eye, target, up, 50, W, H);
        VW_REQUIRE_OK(vw_render_view(rgb, cov, NULL, r, &cams[v], &ro, NULL, NULL, &err), &err);
        VW_REQUIRE_OK(vw_image_alloc(&photos[v], W, H, 0, &err), &err);
        vw_render_over(photos[v].rgb, rgb, cov, W * H, white);
    }
    free(rgb), free(cov);
    vw_renderer_free(r);
    vw_world_free(&w);
}

static void test_likeness_k_recovers_the_photographed_k(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_gaussians g;
    int16_t veg[N];
    ring_splat(&g, veg);
    vw_assignment a = {g.n, g.n, veg, NULL};
    vw_world_source src = {&g, &a, NULL, 0, &c};
    vw_color_options co;
    vw_error err;
    VW_REQUIRE_OK(vw_color_parse(&co, "tint", &err), &err);
    float pk[2];
    vw_color_catalog(pk, &c, &co);
    enum { NV = 6 };
    vw_camera cams[NV];
    vw_image photos[NV];
    ring_photos(photos, cams, NV, &src, pk, &co, 2.2f);
    vw_likeness_input in = {cams, photos, NV, pk, &co, VW_LIGHT_CAPTURE, {0, 0, 1}, {1, 1, 1}, 1};
    vw_auto_k_options ko;
    vw_auto_k_defaults(&ko);
    ko.max_px = 0; /* the likeness rule's own size, as the world stage asks */
    for (int fit = 1; fit >= 0; fit--) {
        in.fit = fit;
        float k = 0;
        double psnr = 0;
        VW_REQUIRE_OK(vw_auto_k_likeness(&k, &psnr, &src, &in, &ko, NULL, &err), &err);
        printf("likeness k %.3f (photographed at 2.2), subject PSNR %.2f dB, colours %s\n", (double)k, psnr,
               fit ? "fitted" : "the Gaussians'");
        VW_CHECK(fabsf(k - 2.2f) < 0.12f);
        VW_CHECK(psnr > 22); /* 4 samples a pixel against the photos' 16 */
    }
    /* The coverage rule matches the splat's alpha instead, and lands near 1.2 on these balls. */
    float kc = 0;
    VW_REQUIRE_OK(vw_auto_k(&kc, NULL, &src, cams, NV, &ko, NULL, &err), &err);
    printf("coverage k %.3f\n", (double)kc);
    VW_CHECK(kc < 1.6f);
    /* Views that do not show the subject: nothing to choose by, k 0 (the world stage then takes the
     * coverage rule). */
    vw_camera away[NV];
    for (int v = 0; v < NV; v++)
        away[v] = cams[v], away[v].t[0] += 100;
    in.cams = away, in.fit = 1;
    float k0 = -1;
    VW_REQUIRE_OK(vw_auto_k_likeness(&k0, NULL, &src, &in, &ko, NULL, &err), &err);
    VW_CHECK(k0 == 0);
    in.cams = cams;
    in.n = 1;
    float k1;
    VW_CHECK_FAILS(vw_auto_k_likeness(&k1, NULL, &src, &in, &ko, NULL, &err), &err, VW_ERR_ARG, "two training views");
    for (int v = 0; v < NV; v++)
        vw_image_free(&photos[v]);
    vw_gaussians_free(&g);
    tm_catalog_free(&c);
}

/* --- the world stage: a splat file and a dataset with a training and a test split --- */

/* 40 grey Gaussians on a disc of radius 0.8 in z = 0. */
static int write_splat(const char *path) {
    vw_splat s;
    memset(&s, 0, sizeof s);
    vw_error err;
    int n = 40;
    if (vw_gaussians_init(&s.g, n, n, &err) != VW_OK) return -1;
    s.assign.veggie = calloc(n, sizeof *s.assign.veggie);
    s.assign.perm = calloc(n, 1);
    for (int i = 0; i < n; i++) {
        float a = 2.39996f * i, rr = 0.8f * sqrtf((i + 0.5f) / n);
        vw_means(&s.g)[3 * i] = rr * cosf(a), vw_means(&s.g)[3 * i + 1] = rr * sinf(a);
        vw_quats(&s.g)[4 * i] = 1;
        for (int k = 0; k < 3; k++)
            vw_log_scales(&s.g)[3 * i + k] = logf(0.12f), vw_sh_dc(&s.g)[3 * i + k] = 0;
        vw_opacity(&s.g)[i] = 4;
        s.assign.veggie[i] = (int16_t)(i % 16);
    }
    vw_status st = vw_splat_write(path, &s, &err);
    vw_splat_free(&s);
    return st == VW_OK ? 0 : -1;
}

/* A one-colour 64 x 48 photo. */
static int write_photo(const char *path, const uint8_t rgb[3]) {
    uint8_t px[64 * 48 * 3];
    for (int i = 0; i < 64 * 48; i++)
        memcpy(px + 3 * i, rgb, 3);
    vw_error err;
    return vw_render_write_png(path, px, 64, 48, &err) == VW_OK ? 0 : -1;
}

/* transforms_train.json (4 views) and transforms_test.json (1), their photos the colours given. */
static int write_dataset(const char *dir, const uint8_t train[3], const uint8_t test[3]) {
    char path[1024];
    vw_error err;
    snprintf(path, sizeof path, "%s/img", dir);
    if (vw_mkdir_p(path, &err) != VW_OK) return -1;
    const char *names[2] = {"transforms_train.json", "transforms_test.json"};
    for (int split = 0; split < 2; split++) {
        cJSON *root = cJSON_CreateObject(), *frames = cJSON_AddArrayToObject(root, "frames");
        cJSON_AddNumberToObject(root, "camera_angle_x", 0.8);
        for (int k = split ? 4 : 0; k < (split ? 5 : 4); k++) {
            char file[64];
            snprintf(file, sizeof file, "./img/v%d", k);
            cJSON_AddItemToArray(frames, fx_frame(file, k));
            snprintf(path, sizeof path, "%s/img/v%d.png", dir, k);
            if (write_photo(path, split ? test : train) != 0) return -1;
        }
        if (fx_write_json(dir, names[split], root) != 0) return -1;
    }
    return 0;
}

static void build_k(vw_run_world *w, const char *splat, const char *data, int color_from, float k) {
    vw_run_world_options o;
    vw_run_world_defaults(&o);
    o.data = data, o.color = "tint", o.color_from = color_from, o.opacity_min = 0.5f, o.k = k;
    vw_error err;
    VW_REQUIRE_OK(vw_run_world_build(w, splat, &o, NULL, stdout, &err), &err);
}

static void build(vw_run_world *w, const char *splat, const char *data, int color_from) {
    build_k(w, splat, data, color_from, 0);
}

static void test_world_stage_fits_training_photos_only(void) {
    const char *dir = vw_test_tmpdir("test_color_fit/stage");
    char splat[512], data[512];
    snprintf(splat, sizeof splat, "%s/splat.ply", dir);
    snprintf(data, sizeof data, "%s/data", dir);
    const uint8_t orange[3] = {230, 120, 30}, blue[3] = {20, 40, 220}, red[3] = {250, 0, 0};
    VW_REQUIRE(write_splat(splat) == 0);
    VW_REQUIRE(write_dataset(data, orange, blue) == 0);
    vw_run_world a, b, g;
    build(&a, splat, data, VW_RUN_COLOR_FROM_PHOTOS);
    VW_CHECK(a.fitted == 1);
    VW_CHECK(a.world.light == VW_LIGHT_CAPTURE);
    /* The grey Gaussians took the orange the training photos show (the test view is blue). */
    double m[3] = {0, 0, 0};
    for (int i = 0; i < a.world.n; i++)
        for (int k = 0; k < 3; k++)
            m[k] += a.world.tint[3 * i + k] / a.world.n;
    printf("fitted mean gain (%.3f %.3f %.3f)\n", m[0], m[1], m[2]);
    VW_CHECK(m[0] > 3 * m[2] && m[1] > 2 * m[2]);
    /* Another test photo changes nothing: it was not fitted on. */
    VW_REQUIRE(write_dataset(data, orange, red) == 0);
    build(&b, splat, data, VW_RUN_COLOR_FROM_PHOTOS);
    VW_REQUIRE(a.world.n == b.world.n);
    VW_CHECK(a.k == b.k); /* the likeness k saw no held-out photo either */
    VW_CHECK(memcmp(a.world.tint, b.world.tint, 3 * sizeof(float) * a.world.n) == 0);
    /* --color-from splat: the Gaussians' grey, equal in every channel. */
    build(&g, splat, data, VW_RUN_COLOR_FROM_SPLAT);
    VW_CHECK(g.fitted == 0);
    VW_CHECK_NEAR(g.world.tint[0], g.world.tint[2], 1e-6);
    /* k: automatic under tint with a dataset (1.31 for these balls, not the default 1.5), as given
     * with --k. */
    printf("automatic k %.3f\n", (double)a.k);
    VW_CHECK(fabsf(a.k - VW_K_DEFAULT) > 0.05f);
    vw_run_world h;
    build_k(&h, splat, data, VW_RUN_COLOR_FROM_PHOTOS, 2.0f);
    VW_CHECK(h.k == 2.0f);
    vw_run_world_free(&h);
    /* A training photo cut short (its header whole, so the views' sizes still read): the fit
     * cannot be made (an error naming it); under --color-from splat only the choice of k wanted
     * the photos, and the coverage rule stands in. */
    char photo[600];
    snprintf(photo, sizeof photo, "%s/img/v2.png", data);
    FILE *fp = fopen(photo, "r+b");
    VW_REQUIRE(fp != NULL);
    VW_REQUIRE(ftruncate(fileno(fp), 60) == 0);
    fclose(fp);
    vw_run_world_options o;
    vw_run_world_defaults(&o);
    o.data = data, o.color = "tint", o.opacity_min = 0.5f;
    vw_error err;
    vw_run_world f;
    VW_CHECK(vw_run_world_build(&f, splat, &o, NULL, NULL, &err) != VW_OK && strstr(err.msg, "v2") != NULL);
    vw_run_world_free(&f);
    o.color_from = VW_RUN_COLOR_FROM_SPLAT;
    VW_REQUIRE_OK(vw_run_world_build(&f, splat, &o, NULL, stdout, &err), &err);
    VW_CHECK(f.fitted == 0 && f.k > 0 && f.k != VW_K_DEFAULT);
    VW_CHECK(f.color.flatten == VW_COLOR_FLATTEN_DEFAULT); /* tint's default cut */
    vw_run_world_free(&f);
    /* --flatten reaches the colour mode, and own has none */
    o.flatten = 1, o.k = 1.5f;
    VW_REQUIRE_OK(vw_run_world_build(&f, splat, &o, NULL, NULL, &err), &err);
    VW_CHECK(f.color.flatten == 1);
    vw_run_world_free(&f);
    o.color = "own";
    VW_REQUIRE_OK(vw_run_world_build(&f, splat, &o, NULL, NULL, &err), &err);
    VW_CHECK(f.color.flatten == 0);
    vw_run_world_free(&f);
    vw_run_world_free(&a), vw_run_world_free(&b), vw_run_world_free(&g);
}

/* 2 when the GLB's JSON declares KHR_materials_unlit and its material has it, 0 when neither, 1
 * for one of the two, -1 for an unreadable file. */
static int unlit(const char *path) {
    char *d;
    size_t n;
    vw_error err;
    if (vw_read_file(&d, &n, path, 0, &err) != VW_OK || n < 20) return -1;
    uint32_t len;
    memcpy(&len, d + 12, 4); /* the JSON chunk's length, after the 12-byte header */
    cJSON *root = len <= n - 20 ? cJSON_ParseWithLength(d + 20, len) : NULL;
    free(d);
    if (!root) return -1;
    int k = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(root, "extensionsUsed")) k +=
        cJSON_IsString(e) && strcmp(e->valuestring, "KHR_materials_unlit") == 0;
    const cJSON *mat = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, "materials"), 0);
    k += cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(mat, "extensions"), "KHR_materials_unlit") !=
         NULL;
    cJSON_Delete(root);
    return k;
}

/* A splat file of a run folder (veggie view's checkpoints) with o.run the folder: the world takes
 * the run's dataset and training size from its config.json, and fits at that size. */
/* dir/run (its splat.ply, its config.json naming dir/data and holding options, a JSON object's
 * members) and dir/data (write_dataset: orange training photos, a blue test photo). */
static int write_run(char run[512], char data[512], const char *dir, const char *options) {
    const uint8_t orange[3] = {230, 120, 30}, blue[3] = {20, 40, 220};
    char text[1400];
    vw_error err;
    snprintf(run, 512, "%s/run", dir);
    snprintf(data, 512, "%s/data", dir);
    snprintf(text, sizeof text, "%s/splat.ply", run);
    if (vw_mkdir_p(run, &err) != VW_OK || write_splat(text) != 0 || write_dataset(data, orange, blue) != 0) return -1;
    snprintf(text, sizeof text, "{\"data\": \"%s\", \"options\": {%s}}", data, options);
    return fx_write_text(run, "config.json", text);
}

static void test_splat_file_of_a_run(void) {
    const char *dir = vw_test_tmpdir("test_color_fit/run");
    char splat[600], data[512], run[512], text[1400];
    VW_REQUIRE(write_run(run, data, dir, "\"downscale\": 2, \"holdout-every\": 8, \"background\": [1, 1, 1]") == 0);
    snprintf(splat, sizeof splat, "%s/splat.ply", run);
    vw_error err;
    vw_run_world_options o;
    vw_run_world_defaults(&o);
    o.color = "tint", o.opacity_min = 0.5f, o.run = run;
    vw_run_world w;
    VW_REQUIRE_OK(vw_run_world_build(&w, splat, &o, NULL, NULL, &err), &err);
    VW_CHECK(w.has_scene && w.data && strcmp(w.data, data) == 0);
    VW_CHECK_INT(w.run_downscale, 2);
    VW_CHECK(w.fitted == 1);
    vw_run_world_free(&w);
    /* The run's dataset moved away: the world is built without cameras, not refused. */
    snprintf(text, sizeof text, "{\"data\": \"%s/moved\", \"options\": {\"downscale\": 2}}", dir);
    VW_REQUIRE(fx_write_text(run, "config.json", text) == 0);
    VW_REQUIRE_OK(vw_run_world_build(&w, splat, &o, NULL, NULL, &err), &err);
    VW_CHECK(!w.has_scene && w.fitted == 0);
    vw_run_world_free(&w);
    o.run = NULL; /* the file alone: no dataset, the Gaussians' colours */
    VW_REQUIRE_OK(vw_run_world_build(&w, splat, &o, NULL, NULL, &err), &err);
    VW_CHECK(!w.has_scene && w.fitted == 0 && w.run_downscale == 0);
    vw_run_world_free(&w);
}

/* --data a split of the run's dataset (its transforms_test.json, as veggie demo's views stage
 * gives): only the views shown change; the world is made from the run's whole dataset, so its
 * colours come from the training photos (orange), not from the one test view (blue), and it is
 * the world of --data left out, bit for bit. */
static void test_split_data_keeps_the_runs_world(void) {
    const char *dir = vw_test_tmpdir("test_color_fit/split");
    char data[512], run[512], split[600];
    VW_REQUIRE(write_run(run, data, dir, "\"holdout-every\": 8") == 0);
    snprintf(split, sizeof split, "%s/transforms_test.json", data);
    vw_error err;
    vw_run_world_options o;
    vw_run_world_defaults(&o);
    o.color = "tint", o.opacity_min = 0.5f;
    vw_run_world whole, part;
    VW_REQUIRE_OK(vw_run_world_build(&whole, run, &o, NULL, NULL, &err), &err);
    o.data = split;
    VW_REQUIRE_OK(vw_run_world_build(&part, run, &o, NULL, stdout, &err), &err);
    VW_CHECK_INT(part.scene.n_views, 1); /* the views shown: the split's one */
    VW_CHECK(part.has_run_scene && part.run_scene.n_views == 5);
    VW_REQUIRE(whole.fitted && part.fitted && whole.world.n == part.world.n && whole.world.n > 0);
    VW_CHECK(whole.k == part.k);
    VW_CHECK(memcmp(whole.world.tint, part.world.tint, 3 * sizeof(float) * whole.world.n) == 0);
    VW_CHECK(part.world.tint[0] > 3 * part.world.tint[2]); /* orange, from the training photos */
    vw_run_world_free(&whole), vw_run_world_free(&part);
}

/* Under capture the GLB's material is unlit (KHR_materials_unlit), and declares it; under sun not. */
static void test_glb_unlit_under_capture(void) {
    vw_catalog c;
    vw_world w;
    const float grey[3] = {0.5f, 0.5f, 0.5f};
    tinted_grid(&w, &c, grey, 0);
    const char *dir = vw_test_tmpdir("test_color_fit/glb");
    char sun[512], cap[512];
    snprintf(sun, sizeof sun, "%s/sun.glb", dir);
    snprintf(cap, sizeof cap, "%s/capture.glb", dir);
    vw_error err;
    VW_REQUIRE_OK(vw_export_glb(sun, &w, &err), &err);
    w.light = VW_LIGHT_CAPTURE;
    VW_REQUIRE_OK(vw_export_glb(cap, &w, &err), &err);
    VW_CHECK(unlit(sun) == 0);
    VW_CHECK(unlit(cap) == 2);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

int main(void) {
    VW_RUN(test_capture_ignores_our_sun);
    VW_RUN(test_hits_agree_with_render);
    VW_RUN(test_fit_recovers_the_photographed_gains);
    VW_RUN(test_likeness_k_recovers_the_photographed_k);
    VW_RUN(test_world_stage_fits_training_photos_only);
    VW_RUN(test_splat_file_of_a_run);
    VW_RUN(test_split_data_keeps_the_runs_world);
    VW_RUN(test_glb_unlit_under_capture);
    return vw_test_finish();
}
