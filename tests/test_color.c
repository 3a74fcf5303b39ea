/* test_color.c: the world's colour modes (world/color.h): parsing --color, the gain's arithmetic,
 * and renders of a uniform blue Gaussian set: blue vegetables under tint that keep their pattern,
 * own untouched, mix:0 equal to own and mix:1 equal to tint bit for bit; the GLB's _COLOR_0 and
 * the instance PLY's tint columns carry the renderer's gains, and three.js reads them as instanceColor. */
#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "export/export.h"
#include "render/orbit.h"
#include "render/render.h"
#include "test_meshes.h"
#include "vw_test.h"
#include "world/color.h"
#include "world/world.h"

enum { N = 30, W = 96, H = 72 };

unsigned char *stbi_load(const char *filename, int *x, int *y, int *comp, int req_comp);
void stbi_image_free(void *p);

static void test_parse(void) {
    vw_color_options o;
    vw_error err;
    char name[VW_COLOR_NAME_MAX];
    VW_REQUIRE_OK(vw_color_parse(&o, NULL, &err), &err);
    VW_CHECK_INT(o.mode, VW_COLOR_OWN);
    VW_REQUIRE_OK(vw_color_parse(&o, "own", &err), &err);
    VW_CHECK_INT(o.mode, VW_COLOR_OWN);
    VW_CHECK(o.weight == 0);
    VW_REQUIRE_OK(vw_color_parse(&o, "tint", &err), &err);
    VW_CHECK_INT(o.mode, VW_COLOR_TINT);
    VW_CHECK(o.weight == 1);
    vw_color_name(name, &o);
    VW_CHECK_STR(name, "tint");
    VW_REQUIRE_OK(vw_color_parse(&o, "mix:0.25", &err), &err);
    VW_CHECK_INT(o.mode, VW_COLOR_MIX);
    VW_CHECK(o.weight == 0.25f);
    vw_color_name(name, &o);
    VW_CHECK_STR(name, "mix:0.25");
    /* the ends are the modes themselves */
    VW_REQUIRE_OK(vw_color_parse(&o, "mix:0", &err), &err);
    VW_CHECK(o.mode == VW_COLOR_OWN && o.weight == 0);
    vw_color_name(name, &o);
    VW_CHECK_STR(name, "own");
    VW_REQUIRE_OK(vw_color_parse(&o, "mix:1.0", &err), &err);
    VW_CHECK(o.mode == VW_COLOR_TINT && o.weight == 1);
    vw_color_name(name, &o);
    VW_CHECK_STR(name, "tint");
    static const char *const bad[] = {"blue", "mix:", "mix:1.5", "mix:-0.1", "mix:0.5x", "mix", "Tint", ""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        VW_CHECK_FAILS(vw_color_parse(&o, bad[i], &err), &err, VW_ERR_ARG, "--color");
}

static void test_gain(void) {
    /* gain = lin(base)^W / K: mix:0 exactly 1, mix:1 exactly tint's. */
    const uint8_t rgb[3] = {40, 90, 230};
    float g1[3], g0[3], gh[3], t[3];
    vw_color_gain(g1, rgb, 0.5f, 1);
    vw_color_gain(g0, rgb, 0.5f, 0);
    vw_color_gain(gh, rgb, 0.5f, 0.5f);
    for (int c = 0; c < 3; c++) {
        VW_CHECK_NEAR(g1[c] * 0.5f, vw_color_srgb_to_linear(rgb[c] / 255.0f), 1e-6);
        VW_CHECK(g0[c] == 1.0f);
        VW_CHECK_NEAR(gh[c], sqrt(vw_color_srgb_to_linear(rgb[c] / 255.0f)) / 0.5, 1e-6);
        t[c] = vw_color_srgb_to_linear(rgb[c] / 255.0f);
    }
    VW_CHECK_NEAR(vw_color_luminance(t), 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2], 1e-7);
    for (int i = 0; i < 256; i++)
        VW_CHECK_INT((int)lrintf(255 * vw_color_linear_to_srgb(vw_color_srgb_to_linear(i / 255.0f))), i);
    /* A linear mean of a uniformly coloured mesh is its colour. */
    vw_mesh m;
    memset(&m, 0, sizeof m);
    VW_REQUIRE(tm_icosphere(&m, 1, 200, 100, 50) == 0);
    float lm[3];
    vw_color_mesh_mean_linear(lm, &m);
    VW_CHECK_NEAR(lm[0], vw_color_srgb_to_linear(200 / 255.0f), 1e-5);
    VW_CHECK_NEAR(lm[2], vw_color_srgb_to_linear(50 / 255.0f), 1e-5);
    tm_mesh_free(&m);
}

/* N Gaussians of one colour (rgb in [0, 1]) on a 6 x 5 grid, all of vegetable `veggie` (-1: boxes and
 * balls alternating). */
static int world_of(vw_world *w, const vw_catalog *c, const float rgb[3], const float right[3], int veggie);

static int blue_world(vw_world *w, const vw_catalog *c, const float rgb[3], int veggie) {
    return world_of(w, c, rgb, rgb, veggie);
}

/* N Gaussians on a 6 x 4 grid in z = 0, the left three columns rgb, the right three `right`. */
static int world_of(vw_world *w, const vw_catalog *c, const float rgb[3], const float right[3], int veggie) {
    vw_gaussians g;
    vw_error err;
    if (vw_gaussians_init(&g, N, N, &err) != VW_OK) return -1;
    int16_t veg[N];
    for (int i = 0; i < N; i++) {
        float *q = vw_quats(&g) + 4 * i, *mu = vw_means(&g) + 3 * i;
        q[0] = 1, q[1] = q[2] = q[3] = 0;
        mu[0] = (float)(i % 6) - 2.5f, mu[1] = (float)(i / 6) - 2.0f, mu[2] = 0;
        for (int a = 0; a < 3; a++) {
            vw_log_scales(&g)[3 * i + a] = logf(a == 2 ? 0.1f : 0.25f);
            vw_sh_dc(&g)[3 * i + a] = ((i % 6 < 3 ? rgb : right)[a] - 0.5f) / VW_SH_C0;
        }
        veg[i] = (int16_t)(veggie >= 0 ? veggie : i % 2);
    }
    vw_assignment a = {N, N, veg, NULL};
    vw_world_source src = {&g, &a, NULL, 0, c};
    vw_status s = vw_world_build(w, NULL, &src, NULL, &err);
    vw_gaussians_free(&g);
    return s == VW_OK ? 0 : -1;
}

static int render(uint8_t *rgb, float *cov, const vw_world *w) {
    vw_renderer *r;
    vw_error err;
    if (vw_renderer_new(&r, w, &err) != VW_OK) return -1;
    vw_camera cam;
    const float eye[3] = {0, -2, 9}, target[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    vw_camera_look_at(&cam, eye, target, up, 50, W, H);
    vw_render_options o;
    memset(&o, 0, sizeof o);
    o.spp = 4;
    vw_status s = vw_render_view(rgb, cov, NULL, r, &cam, &o, NULL, NULL, &err);
    vw_renderer_free(r);
    return s == VW_OK ? 0 : -1;
}

/* Mean sRGB of the covered pixels, and how much they vary (mean |pixel - mean| over channels). */
static void covered_stats(double mean[3], double *spread, const uint8_t *rgb, const float *cov) {
    double n = 0, s[3] = {0, 0, 0}, d = 0;
    for (int p = 0; p < W * H; p++)
        if (cov[p] > 0.99f) {
            for (int c = 0; c < 3; c++)
                s[c] += rgb[3 * p + c];
            n++;
        }
    for (int c = 0; c < 3; c++)
        mean[c] = n > 0 ? s[c] / n : 0;
    for (int p = 0; p < W * H; p++)
        if (cov[p] > 0.99f)
            for (int c = 0; c < 3; c++)
                d += fabs(rgb[3 * p + c] - mean[c]);
    *spread = n > 0 ? d / (3 * n) : 0;
}

/* Sets the mode on a fresh copy of the catalog's colours: tm_catalog's (the modes rewrite them). */
static void set_mode(vw_world *w, vw_catalog *c, const char *mode) {
    vw_color_options o;
    vw_error err;
    tm_catalog_free(c);
    VW_REQUIRE(tm_catalog(c) == 0);
    w->catalog = c;
    VW_REQUIRE_OK(vw_color_parse(&o, mode, &err), &err);
    VW_REQUIRE_OK(vw_world_set_color(w, c, &o, &err), &err);
}

static void test_blue_gaussians(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_world w;
    const float blue[3] = {0.15f, 0.25f, 0.85f};
    VW_REQUIRE(blue_world(&w, &c, blue, 1) == 0);
    uint8_t *own = malloc(W * H * 3), *img = malloc(W * H * 3), *tint = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov);
    VW_REQUIRE(own && img && tint && cov);
    VW_REQUIRE(render(own, cov, &w) == 0);
    double m_own[3], m_tint[3], sp_own, sp_tint;
    covered_stats(m_own, &sp_own, own, cov);
    /* own: no gains, the same image as a world that never had a mode */
    set_mode(&w, &c, "own");
    VW_CHECK(w.tint == NULL);
    VW_REQUIRE(render(img, cov, &w) == 0);
    VW_CHECK(memcmp(img, own, W * H * 3) == 0);
    set_mode(&w, &c, "tint");
    VW_REQUIRE(w.tint != NULL);
    VW_CHECK_STR(w.color, "tint");
    VW_REQUIRE(render(tint, cov, &w) == 0);
    covered_stats(m_tint, &sp_tint, tint, cov);
    printf("own mean (%.0f %.0f %.0f) spread %.1f; tint mean (%.0f %.0f %.0f) spread %.1f\n", m_own[0], m_own[1],
           m_own[2], sp_own, m_tint[0], m_tint[1], m_tint[2], sp_tint);
    /* The balls are orange on their own; tinted, blue, and still shaded: the pixels differ. */
    VW_CHECK(m_own[0] > m_own[2] + 60);
    VW_CHECK(m_tint[2] > m_tint[0] + 60 && m_tint[2] > m_tint[1] + 40);
    VW_CHECK(sp_tint > 5);
    set_mode(&w, &c, "mix:0");
    VW_CHECK(w.tint == NULL);
    VW_REQUIRE(render(img, cov, &w) == 0);
    VW_CHECK(memcmp(img, own, W * H * 3) == 0);
    set_mode(&w, &c, "mix:1");
    VW_REQUIRE(render(img, cov, &w) == 0);
    VW_CHECK(memcmp(img, tint, W * H * 3) == 0);
    set_mode(&w, &c, "mix:0.5");
    VW_REQUIRE(render(img, cov, &w) == 0);
    double m_mix[3], sp_mix;
    covered_stats(m_mix, &sp_mix, img, cov);
    VW_CHECK(m_mix[2] - m_mix[0] > m_own[2] - m_own[0] && m_mix[2] - m_mix[0] < m_tint[2] - m_tint[0]);
    free(own), free(img), free(tint), free(cov);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

/* Each instance its own gain: red Gaussians on one side and blue on the other give red and blue
 * vegetables (a renderer that took one instance's gain for all would paint them one colour). */
static void test_two_colours(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_world w;
    const float red[3] = {0.85f, 0.15f, 0.15f}, blue[3] = {0.15f, 0.25f, 0.85f};
    VW_REQUIRE(world_of(&w, &c, red, blue, 1) == 0);
    set_mode(&w, &c, "tint");
    uint8_t *img = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov);
    VW_REQUIRE(img && cov);
    VW_REQUIRE(render(img, cov, &w) == 0);
    int n = 0, reds = 0, blues = 0;
    for (int p = 0; p < W * H; p++)
        if (cov[p] > 0.99f) {
            const uint8_t *q = img + 3 * p;
            n++;
            reds += q[0] > q[2] + 40;
            blues += q[2] > q[0] + 40;
        }
    printf("two colours: %d covered pixels, %d red, %d blue\n", n, reds, blues);
    VW_CHECK(n > 0 && reds > n / 4 && blues > n / 4);
    free(img), free(cov);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

static void test_white_gaussians_pale(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_world w;
    const float white[3] = {0.92f, 0.92f, 0.9f};
    VW_REQUIRE(blue_world(&w, &c, white, 1) == 0);
    set_mode(&w, &c, "tint");
    uint8_t *img = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov);
    VW_REQUIRE(img && cov && render(img, cov, &w) == 0);
    double m[3], sp;
    covered_stats(m, &sp, img, cov);
    printf("white Gaussians under tint: mean (%.0f %.0f %.0f)\n", m[0], m[1], m[2]);
    for (int ch = 0; ch < 3; ch++)
        VW_CHECK(m[ch] > 150);
    VW_CHECK(fabs(m[0] - m[2]) < 40);
    free(img), free(cov);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

/* A box's faces differ in colour (x red, y green, z blue; the negative sides darker): tinted by a
 * grey Gaussian, each vertex's albedo is the grey times its luminance over the box's mean
 * luminance (to the byte the pattern is stored in), and the faces still differ. */
static void test_pattern_kept(void) {
    vw_catalog c, orig;
    VW_REQUIRE(tm_catalog(&c) == 0 && tm_catalog(&orig) == 0);
    vw_world w;
    const float grey[3] = {0.6f, 0.6f, 0.6f};
    VW_REQUIRE(blue_world(&w, &c, grey, 0) == 0);
    set_mode(&w, &c, "tint");
    const uint8_t base[3] = {153, 153, 153};
    VW_CHECK(memcmp(w.inst[0].rgb, base, 3) == 0);
    float mean[3], b = vw_color_srgb_to_linear(153 / 255.0f), lo = 1e9f, hi = 0;
    vw_color_mesh_mean_linear(mean, &orig.items[0].mesh);
    const vw_mesh *now = &c.items[0].mesh, *was = &orig.items[0].mesh;
    for (int i = 0; i < now->n_vertices; i++) {
        float l[3], albedo[3];
        for (int ch = 0; ch < 3; ch++) {
            l[ch] = vw_color_srgb_to_linear(was->colors[3 * i + ch] / 255.0f);
            albedo[ch] = vw_color_srgb_to_linear(now->colors[3 * i + ch] / 255.0f) * w.tint[ch];
        }
        float want = b * vw_color_luminance(l) / vw_color_luminance(mean);
        for (int ch = 0; ch < 3; ch++)
            VW_CHECK_NEAR(albedo[ch], want, 0.02 * want);
        lo = fminf(lo, albedo[0]), hi = fmaxf(hi, albedo[0]);
    }
    VW_CHECK(hi > 1.5f * lo);
    vw_world_free(&w);
    tm_catalog_free(&c), tm_catalog_free(&orig);
}

/* The largest over the smallest linear luminance of m's vertex colours. */
static double luminance_range(const vw_mesh *m) {
    double lo = 1e9, hi = 0;
    for (int i = 0; i < m->n_vertices; i++) {
        float l[3];
        for (int c = 0; c < 3; c++)
            l[c] = vw_color_srgb_to_linear(m->colors[3 * i + c] / 255.0f);
        double y = vw_color_luminance(l);
        lo = fmin(lo, y), hi = fmax(hi, y);
    }
    return lo > 0 ? hi / lo : 1e9;
}

/* --flatten F takes the luminance ratio to the power 1 - F: tint's pattern keeps its contrast at 0,
 * has its square root at 0.5 (in the log, half of it) and none at 1, on the sixteen built-in
 * vegetables. */
static void test_flatten(void) {
    vw_catalog full, half, flat;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&full, &err), &err);
    VW_REQUIRE_OK(vw_catalog_builtin(&half, &err), &err);
    VW_REQUIRE_OK(vw_catalog_builtin(&flat, &err), &err);
    double worst_half = 0;
    int flat_ok = 1, checked = 0;
    for (int v = 0; v < full.n; v++) {
        float k0, k1, k2;
        vw_color_pattern(&k0, &full.items[v], 1, 0);
        vw_color_pattern(&k1, &half.items[v], 1, 0.5f);
        vw_color_pattern(&k2, &flat.items[v], 1, 1);
        const vw_mesh *f = &flat.items[v].mesh;
        for (int i = 0; i < f->n_vertices; i++)
            flat_ok &= memcmp(f->colors + 3 * i, f->colors, 3) == 0;
        double r_full = luminance_range(&full.items[v].mesh), r_half = luminance_range(&half.items[v].mesh);
        if (r_full < 1.5 || r_full > 50) continue; /* a nearly flat one, or one a byte cannot resolve */
        worst_half = fmax(worst_half, fabs(log(r_half) / log(r_full) - 0.5));
        checked++;
    }
    printf("flatten: 1 leaves every vegetable one colour (%s); 0.5 halves the log contrast to within %.3f (%d "
           "vegetables)\n",
           flat_ok ? "yes" : "no", worst_half, checked);
    VW_CHECK(flat_ok);
    VW_CHECK(checked >= 8 && worst_half < 0.08);
    vw_color_options o;
    VW_REQUIRE_OK(vw_color_parse(&o, "tint", &err), &err);
    VW_CHECK(o.flatten == 0); /* parsing sets it: --flatten is an option of its own */
    vw_catalog_free(&full), vw_catalog_free(&half), vw_catalog_free(&flat);
}

/* The pattern and gain mix:W rewrites and sets, against m's own colours (orig) and tint's for base
 * colour rgb: the worst amount by which the albedo pattern x gain falls outside [min, max] of the
 * two, allowing for the pattern's byte (the exact value lies within half a step of it); *old: the
 * same for the earlier definition ((1-W) own + W K r) ((1-W) + W lin(base) / K). */
static double outside(double *old, const vw_mesh *now, const vw_mesh *orig, const float mean[3], float k, float k_old,
                      const uint8_t rgb[3], float weight) {
    float gain[3], lm = vw_color_luminance(mean);
    vw_color_gain(gain, rgb, k, weight);
    double worst = 0;
    for (int i = 0; i < orig->n_vertices; i++) {
        float l[3];
        for (int c = 0; c < 3; c++)
            l[c] = vw_color_srgb_to_linear(orig->colors[3 * i + c] / 255.0f);
        float ratio = vw_color_luminance(l) / lm;
        for (int c = 0; c < 3; c++) {
            double b = vw_color_srgb_to_linear(rgb[c] / 255.0f), own = l[c], tint = b * ratio;
            double lo = fmin(own, tint) * (1 - 1e-5) - 1e-7, hi = fmax(own, tint) * (1 + 1e-5) + 1e-7;
            int q = now->colors[3 * i + c];
            double a_lo = vw_color_srgb_to_linear(fmaxf(q - 0.5f, 0) / 255.0f) * gain[c],
                   a_hi = vw_color_srgb_to_linear(fminf(q + 0.5f, 255) / 255.0f) * gain[c];
            worst = fmax(worst, fmax(lo - a_hi, a_lo - hi));
            double was = ((1 - weight) * own + weight * k_old * ratio) * ((1 - weight) + weight * b / k_old);
            *old = fmax(*old, fmax(lo - was, was - hi));
        }
    }
    return worst;
}

/* mix:W lies between own and tint channel by channel: own^(1-W) tint^W, on the sixteen built-in
 * vegetables (full and low detail), for W 0.25 / 0.5 / 0.75 and pale, dark and saturated bases. */
static void test_mix_between(void) {
    vw_catalog orig, now;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&orig, &err), &err);
    static const uint8_t bases[][3] = {{255, 255, 255}, {204, 204, 204}, {40, 90, 230},
                                       {250, 20, 10},   {10, 10, 10},    {128, 200, 60}};
    const float weights[] = {0.25f, 0.5f, 0.75f};
    double worst = 0, old = 0;
    for (int wi = 0; wi < 3; wi++) {
        VW_REQUIRE_OK(vw_catalog_builtin(&now, &err), &err);
        for (int v = 0; v < orig.n; v++) {
            float k, k_old = 1, mean[3];
            vw_color_pattern(&k, &now.items[v], weights[wi], 0);
            vw_color_mesh_mean_linear(mean, &orig.items[v].mesh);
            for (int m = 0; m < 2; m++) { /* the earlier K: 1 / the largest luminance ratio */
                const vw_mesh *o = m ? &orig.items[v].mesh_low : &orig.items[v].mesh;
                for (int i = 0; i < o->n_vertices; i++) {
                    float l[3];
                    for (int c = 0; c < 3; c++)
                        l[c] = vw_color_srgb_to_linear(o->colors[3 * i + c] / 255.0f);
                    k_old = fminf(k_old, vw_color_luminance(mean) / vw_color_luminance(l));
                }
            }
            for (size_t b = 0; b < sizeof bases / sizeof bases[0]; b++)
                for (int m = 0; m < 2; m++)
                    worst = fmax(worst, outside(&old, m ? &now.items[v].mesh_low : &now.items[v].mesh,
                                                m ? &orig.items[v].mesh_low : &orig.items[v].mesh, mean, k, k_old,
                                                bases[b], weights[wi]));
        }
        vw_catalog_free(&now);
    }
    printf("mix:W outside [own, tint]: at most %.3g (the earlier definition: %.3g)\n", worst, old);
    VW_CHECK(worst <= 0);
    VW_CHECK(old > 0.05); /* the check sees the overshoot the earlier definition had */
    vw_catalog_free(&orig);
}

static uint32_t rd32(const uint8_t *p) {
    return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The GLB's _COLOR_0 of every node: the renderer's gain of the instance its TRANSLATION is at. */
static void check_glb_colors(const char *path, const vw_world *w) {
    char *data;
    size_t size;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    const uint8_t *u = (const uint8_t *)data;
    uint32_t jlen = rd32(u + 12);
    cJSON *root = cJSON_ParseWithLength(data + 20, jlen);
    VW_REQUIRE(root != NULL);
    const uint8_t *bin = u + 28 + jlen;
    const cJSON *asset = cJSON_GetObjectItem(root, "asset");
    VW_CHECK_STR(cJSON_GetObjectItem(cJSON_GetObjectItem(asset, "extras"), "veggie_color")->valuestring, "tint");
    const cJSON *node;
    int checked = 0;
    cJSON_ArrayForEach(node, cJSON_GetObjectItem(root, "nodes")) {
        const cJSON *attr = cJSON_GetObjectItem(
            cJSON_GetObjectItem(cJSON_GetObjectItem(node, "extensions"), "EXT_mesh_gpu_instancing"), "attributes");
        const cJSON *ct = cJSON_GetObjectItem(attr, "_COLOR_0"), *tt = cJSON_GetObjectItem(attr, "TRANSLATION");
        VW_REQUIRE(ct != NULL && tt != NULL);
        const cJSON *ca = cJSON_GetArrayItem(cJSON_GetObjectItem(root, "accessors"), ct->valueint);
        const cJSON *ta = cJSON_GetArrayItem(cJSON_GetObjectItem(root, "accessors"), tt->valueint);
        VW_CHECK_STR(cJSON_GetObjectItem(ca, "type")->valuestring, "VEC3");
        int n = cJSON_GetObjectItem(ca, "count")->valueint;
        const cJSON *views = cJSON_GetObjectItem(root, "bufferViews");
        const float *col =
            (const float *)(bin + cJSON_GetObjectItem(
                                      cJSON_GetArrayItem(views, cJSON_GetObjectItem(ca, "bufferView")->valueint),
                                      "byteOffset")
                                      ->valueint);
        const float *tr =
            (const float *)(bin + cJSON_GetObjectItem(
                                      cJSON_GetArrayItem(views, cJSON_GetObjectItem(ta, "bufferView")->valueint),
                                      "byteOffset")
                                      ->valueint);
        for (int k = 0; k < n; k++) {
            int i = 0;
            while (i < w->n && memcmp(w->inst[i].pos, tr + 3 * k, 12) != 0)
                i++;
            VW_REQUIRE(i < w->n);
            VW_CHECK(memcmp(col + 3 * k, w->tint + 3 * (size_t)i, 12) == 0);
            checked++;
        }
    }
    VW_CHECK_INT(checked, w->n);
    cJSON_Delete(root);
    free(data);
}

/* three.js (the viewer page's GLTFLoader, tests/glb_colors.mjs) reads the GLB's _COLOR_0 as each
 * InstancedMesh's instanceColor: every instance's equals our gain (float32, printed in full); and
 * the meshes' materials are all of type `material` (MeshBasicMaterial for an unlit GLB). */
static void check_three_colors(const char *glb, const vw_world *w, const char *material) {
    const char *src = getenv("VW_SOURCE");
    char three[1024], cmd[3000], out[1024];
    snprintf(three, sizeof three, "%s/web/node_modules/three/build/three.module.js", src ? src : ".");
    if (!src || system("node --version >/dev/null 2>&1") != 0 || !vw_path_is_file(three)) {
        printf("skip: three.js not installed (node + make web)\n");
        return;
    }
    snprintf(out, sizeof out, "%s.three.txt", glb);
    snprintf(cmd, sizeof cmd, "node '%s/tests/glb_colors.mjs' '%s' > '%s'", src, glb, out);
    VW_REQUIRE(system(cmd) == 0);
    FILE *fp = fopen(out, "r");
    VW_REQUIRE(fp != NULL);
    char name[128];
    float p[3], c[3];
    int n = 0;
    double worst = 0;
    while (fscanf(fp, "%127s %f %f %f %f %f %f", name, &p[0], &p[1], &p[2], &c[0], &c[1], &c[2]) == 7) {
        int i = 0;
        while (i < w->n && memcmp(w->inst[i].pos, p, sizeof p) != 0)
            i++;
        VW_REQUIRE(i < w->n);
        for (int a = 0; a < 3; a++)
            worst = fmax(worst, fabs(c[a] - w->tint[3 * (size_t)i + a]));
        n++;
    }
    fclose(fp);
    printf("three.js: %d instances with instanceColor, largest difference from our gains %.3g\n", n, worst);
    VW_CHECK_INT(n, w->n);
    VW_CHECK(worst < 1e-6);
    char types[1100], want[160];
    snprintf(types, sizeof types, "%s.materials.txt", glb);
    snprintf(want, sizeof want, "%s\n", material);
    VW_CHECK(vw_test_file_has(types, want) && !vw_test_file_has(types, "\nMesh"));
}

static void test_exports_carry_the_gain(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_world w;
    const float blue[3] = {0.15f, 0.25f, 0.85f};
    VW_REQUIRE(blue_world(&w, &c, blue, -1) == 0);
    const char *dir = vw_test_tmpdir("test_color");
    char path[512];
    vw_error err;
    /* own: the instance PLY has no tint columns and no colour comment, as before the modes */
    snprintf(path, sizeof path, "%s/own.ply", dir);
    VW_REQUIRE_OK(vw_export_instance_ply(path, &w, &err), &err);
    char *data;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    VW_CHECK(strstr(data, "tint_r") == NULL && strstr(data, "comment color") == NULL);
    free(data);
    /* mix:0 is own: the same bytes in the instance PLY, the GLB and the prototypes */
    char own_glb[512], mix_glb[512], mix_ply[512], a[1024], b[1024];
    snprintf(own_glb, sizeof own_glb, "%s/own.glb", dir);
    snprintf(mix_glb, sizeof mix_glb, "%s/mix0.glb", dir);
    snprintf(mix_ply, sizeof mix_ply, "%s/mix0.ply", dir);
    VW_REQUIRE_OK(vw_export_glb(own_glb, &w, &err), &err);
    snprintf(a, sizeof a, "%s/own_prototypes", dir);
    VW_REQUIRE_OK(vw_export_prototypes(a, &c, &err), &err);
    set_mode(&w, &c, "mix:0");
    VW_REQUIRE_OK(vw_export_glb(mix_glb, &w, &err), &err);
    VW_REQUIRE_OK(vw_export_instance_ply(mix_ply, &w, &err), &err);
    snprintf(b, sizeof b, "%s/mix0_prototypes", dir);
    VW_REQUIRE_OK(vw_export_prototypes(b, &c, &err), &err);
    VW_CHECK(vw_test_same_file(own_glb, mix_glb));
    VW_CHECK(vw_test_same_file(path, mix_ply));
    char cmd[3000];
    snprintf(cmd, sizeof cmd, "diff -r '%s' '%s' >/dev/null", a, b);
    VW_CHECK(system(cmd) == 0);
    set_mode(&w, &c, "tint");
    snprintf(path, sizeof path, "%s/tint.glb", dir);
    VW_REQUIRE_OK(vw_export_glb(path, &w, &err), &err);
    check_glb_colors(path, &w);
    check_three_colors(path, &w, "MeshStandardMaterial");
    const char *src = getenv("VW_SOURCE");
    char val[1024], nm[1024];
    snprintf(val, sizeof val, "%s/tools/gltf-validator/validate.js", src ? src : ".");
    snprintf(nm, sizeof nm, "%s/tools/gltf-validator/node_modules/gltf-validator", src ? src : ".");
    if (src && system("node --version >/dev/null 2>&1") == 0 && vw_path_is_dir(nm)) {
        snprintf(cmd, sizeof cmd, "node '%s' '%s'", val, path);
        VW_CHECK_INT(system(cmd), 0); /* _COLOR_0 is a valid accessor (0 errors, 0 warnings) */
    } else {
        printf("skip: glTF validator not installed (node + cd tools/gltf-validator && npm ci)\n");
    }
    char unlit[600]; /* under light capture, KHR_materials_unlit: three.js draws it unlit, and it is valid */
    snprintf(unlit, sizeof unlit, "%s/tint_unlit.glb", dir);
    w.light = VW_LIGHT_CAPTURE;
    VW_REQUIRE_OK(vw_export_glb(unlit, &w, &err), &err);
    w.light = VW_LIGHT_SUN;
    check_three_colors(unlit, &w, "MeshBasicMaterial");
    if (src && system("node --version >/dev/null 2>&1") == 0 && vw_path_is_dir(nm)) {
        snprintf(cmd, sizeof cmd, "node '%s' '%s'", val, unlit);
        VW_CHECK_INT(system(cmd), 0);
    }
    snprintf(path, sizeof path, "%s/tint.ply", dir);
    VW_REQUIRE_OK(vw_export_instance_ply(path, &w, &err), &err);
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    VW_CHECK(strstr(data, "comment color tint:") != NULL);
    const char *end = strstr(data, "end_header\n");
    VW_REQUIRE(end && strstr(data, "property uchar blue\nproperty float tint_r\n") != NULL);
    const uint8_t *rec = (const uint8_t *)end + strlen("end_header\n");
    VW_REQUIRE((size_t)(rec - (const uint8_t *)data) + (size_t)w.n * 59 == size);
    for (int i = 0; i < w.n; i++)
        VW_CHECK(memcmp(rec + 59 * i + 47, w.tint + 3 * (size_t)i, 12) == 0);
    free(data);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

/* Blender's render of the exported script follows the mode: green Gaussians on orange balls give
 * green balls (the sky is blue, the balls' own colour orange: neither is green). */
static int is_green(const unsigned char *q) {
    return q[1] > q[0] + 20 && q[1] > q[2] + 20;
}

/* Blender's render of the script: the share of its pixels that are green (g well above r and b)
 * and the mean sRGB of those inside a green region (their four neighbours green too: an edge pixel
 * mixes in the sky); -1 when Blender failed. */
static int blender_green(double mean[3], double *share, vw_world *w, const vw_catalog *c, const char *dir,
                         const char *name) {
    char path[512], cmd[2000];
    vw_error err;
    snprintf(path, sizeof path, "%s/instances.ply", dir);
    if (vw_export_instance_ply(path, w, &err) != VW_OK) return -1;
    snprintf(path, sizeof path, "%s/prototypes", dir);
    if (vw_export_prototypes(path, c, &err) != VW_OK) return -1;
    vw_blender_options bo = {.instances = "instances.ply", .prototypes_dir = "prototypes", .samples = 4};
    bo.width = 128, bo.height = 96, bo.light = w->light;
    memcpy(bo.lo, w->lo, sizeof w->lo), memcpy(bo.hi, w->hi, sizeof w->hi);
    snprintf(path, sizeof path, "%s/build_scene.py", dir);
    if (vw_export_blender_script(path, &bo, &err) != VW_OK) return -1;
    snprintf(cmd, sizeof cmd, "blender -b --factory-startup --python '%s' -- --out '%s/%s.png' >'%s/blender.log' 2>&1",
             path, dir, name, dir);
    if (system(cmd) != 0) return -1;
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    int x, y, comp, n = 0;
    unsigned char *img = stbi_load(path, &x, &y, &comp, 3);
    if (!img) return -1;
    mean[0] = mean[1] = mean[2] = 0;
    int inner = 0;
    for (int p = 0; p < x * y; p++) {
        const unsigned char *q = img + 3 * p;
        if (!is_green(q)) continue;
        n++;
        int px = p % x, py = p / x;
        if (px == 0 || py == 0 || px == x - 1 || py == y - 1 || !is_green(q - 3) || !is_green(q + 3) ||
            !is_green(q - 3 * x) || !is_green(q + 3 * x))
            continue;
        inner++;
        for (int k = 0; k < 3; k++)
            mean[k] += q[k];
    }
    for (int k = 0; k < 3; k++)
        mean[k] = inner ? mean[k] / inner : 0;
    *share = (double)n / (x * y);
    stbi_image_free(img);
    return 0;
}

/* Blender follows tint (green Gaussians on orange balls give green balls), and under light capture
 * its emission gives our renderer's colours: the mean over the green pixels of both renders. */
static void test_blender_follows_tint(void) {
    if (system("blender --version >/dev/null 2>&1") != 0) {
        printf("skip: blender not installed (bench/bench_blender.sh installs it)\n");
        return;
    }
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_world w;
    const float green[3] = {0.3f, 0.75f, 0.2f};
    VW_REQUIRE(blue_world(&w, &c, green, 1) == 0);
    set_mode(&w, &c, "tint");
    const char *dir = vw_test_tmpdir("test_color/blender");
    double m[3], share;
    VW_REQUIRE(blender_green(m, &share, &w, &c, dir, "tint") == 0);
    printf("Blender, green Gaussians under tint: %.0f %% of the pixels green\n", 100 * share);
    VW_CHECK(share > 0.05);
    w.light = VW_LIGHT_CAPTURE;
    VW_REQUIRE(blender_green(m, &share, &w, &c, dir, "capture") == 0);
    uint8_t *ours = malloc(W * H * 3);
    float *cov = malloc(W * H * sizeof *cov);
    VW_REQUIRE(ours && cov);
    VW_REQUIRE(render(ours, cov, &w) == 0);
    double mo[3], spread;
    covered_stats(mo, &spread, ours, cov);
    printf("light capture: Blender's green pixels (%.0f %.0f %.0f) on %.0f %%, ours (%.0f %.0f %.0f)\n", m[0], m[1],
           m[2], 100 * share, mo[0], mo[1], mo[2]);
    VW_CHECK(share > 0.05);
    for (int k = 0; k < 3; k++)
        VW_CHECK_NEAR(m[k], mo[k], 12);
    free(ours), free(cov);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

int main(void) {
    VW_RUN(test_parse);
    VW_RUN(test_gain);
    VW_RUN(test_blue_gaussians);
    VW_RUN(test_two_colours);
    VW_RUN(test_white_gaussians_pale);
    VW_RUN(test_pattern_kept);
    VW_RUN(test_mix_between);
    VW_RUN(test_flatten);
    VW_RUN(test_exports_carry_the_gain);
    VW_RUN(test_blender_follows_tint);
    return vw_test_finish();
}
