/* Tests of the forward rasterizer: the tiled path against the double-precision reference on random
 * small scenes (Gaussians behind the camera, at the near plane, off screen, huge and tiny; SH
 * degrees 0..3; image sizes that are not multiples of the tile), culling, and thread invariance. */
#include <stdlib.h>
#include <string.h>

#include "core/pool.h"
#include "raster_scenes.h"
#include "splat/raster.h"
#include "splat/raster_composite.h"
#include "splat/raster_tape.h" /* the depth order */
#include "vw_test.h"

#define MATCH_TOL 1e-5

typedef struct diff3 {
    double rgb, alpha, depth;
} diff3;

static diff3 compare_to_reference(const vw_raster_out *out, const vw_gaussians *g, const vw_camera *cam,
                                  const vw_raster_settings *s) {
    size_t px = (size_t)cam->width * cam->height;
    diff3 d = {1e30, 1e30, 1e30};
    vw_raster *ref = scene_raster(VW_RASTER_REFERENCE, NULL);
    vw_raster_tape *tape = ref ? vw_raster_tape_new(ref) : NULL;
    vw_raster_out o;
    vw_error err;
    if (!tape || vw_raster_forward(ref, &o, tape, g, cam, s, &err) != VW_OK) goto done;
    d.rgb = d.alpha = d.depth = 0;
    for (size_t i = 0; i < px; i++) {
        for (int c = 0; c < 3; c++)
            d.rgb = fmax(d.rgb, fabs((double)o.rgb[3 * i + c] - out->rgb[3 * i + c]));
        d.alpha = fmax(d.alpha, fabs((double)o.alpha[i] - out->alpha[i]));
        d.depth = fmax(d.depth, fabs((double)o.depth[i] - out->depth[i]));
    }
done:
    vw_raster_tape_free(tape);
    vw_raster_free(ref);
    return d;
}

static void check_scene(int seed, int n, int width, int height, int degree, scene_kind kind, vw_pool *pool) {
    scene_rng r = {(uint64_t)seed * 7919u + 17u};
    vw_camera cam;
    scene_camera(&cam, &r, width, height);
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    scene_fill(&g, &r, &cam, kind, 4.0);
    vw_raster_settings s = {degree, {0.2f, 0.5f, 0.9f}, 0, 0};
    vw_raster *ras = scene_raster(VW_RASTER_CPU, pool);
    VW_REQUIRE(ras);
    vw_raster_tape *tape = vw_raster_tape_new(ras);
    VW_REQUIRE(tape);
    vw_raster_out out;
    VW_CHECK_OK(vw_raster_forward(ras, &out, tape, &g, &cam, &s, &err), &err);
    diff3 d = compare_to_reference(&out, &g, &cam, &s);
    printf("  seed %d n %d %dx%d deg %d kind %d: visible %d, max |diff| rgb %.2g alpha %.2g depth %.2g\n", seed, n,
           width, height, degree, (int)kind, out.n_visible, d.rgb, d.alpha, d.depth);
    VW_CHECK(d.rgb <= MATCH_TOL);
    VW_CHECK(d.alpha <= MATCH_TOL);
    VW_CHECK(d.depth <= MATCH_TOL);
    /* The scene is not trivial: something is drawn, something is culled. */
    double sum_alpha = 0;
    for (int i = 0; i < width * height; i++)
        sum_alpha += out.alpha[i];
    VW_CHECK(sum_alpha > 0.05 * width * height);
    VW_CHECK(out.n_visible > 0 && out.n_visible <= n);
    vw_raster_tape_free(tape);
    vw_raster_free(ras);
    vw_gaussians_free(&g);
}

static void test_tiled_matches_reference(void) {
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE(pool);
    int seed = 1;
    for (int degree = 0; degree <= 3; degree++) {
        check_scene(seed++, 40, 64, 48, degree, SCENE_PLAIN, pool);
        check_scene(seed++, 120, 77, 53, degree, SCENE_MIXED, pool);
    }
    check_scene(seed++, 400, 96, 80, 3, SCENE_MIXED, pool); /* dense: many pixels reach T < 1e-4 */
    check_scene(seed++, 60, 16, 16, 2, SCENE_MIXED, NULL);  /* one tile, serial */
    check_scene(seed++, 60, 5, 37, 1, SCENE_MIXED, pool);   /* thinner than a tile */
    vw_pool_free(pool);
}

/* max_weight: each Gaussian's largest blend weight matches the reference's, the image is the same
 * bits as without it, and a Gaussian hidden behind an opaque wall of others has none. */
static void check_max_weight(int seed, int n, int width, int height, scene_kind kind, vw_pool *pool) {
    scene_rng r = {(uint64_t)seed * 104729u + 3u};
    vw_camera cam;
    scene_camera(&cam, &r, width, height);
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    scene_fill(&g, &r, &cam, kind, 4.0);
    vw_raster_settings s = {2, {0.2f, 0.5f, 0.9f}, 1, 0}, sw = s;
    sw.max_weight = 1;
    vw_raster *cpu = scene_raster(VW_RASTER_CPU, pool), *ref = scene_raster(VW_RASTER_REFERENCE, NULL);
    VW_REQUIRE(cpu && ref);
    vw_raster_tape *t0 = vw_raster_tape_new(cpu), *t1 = vw_raster_tape_new(cpu), *tr = vw_raster_tape_new(ref);
    VW_REQUIRE(t0 && t1 && tr);
    vw_raster_out o0, o1, orf;
    VW_REQUIRE_OK(vw_raster_forward(cpu, &o0, t0, &g, &cam, &s, &err), &err);
    VW_REQUIRE_OK(vw_raster_forward(cpu, &o1, t1, &g, &cam, &sw, &err), &err);
    VW_REQUIRE_OK(vw_raster_forward(ref, &orf, tr, &g, &cam, &sw, &err), &err);
    VW_CHECK(o0.max_weight == NULL);
    VW_REQUIRE(o1.max_weight && orf.max_weight);
    VW_CHECK(memcmp(o0.rgb, o1.rgb, (size_t)width * height * 3 * sizeof(float)) == 0);
    double worst = 0;
    int seen = 0;
    for (int i = 0; i < n; i++) {
        worst = fmax(worst, fabs((double)o1.max_weight[i] - orf.max_weight[i]));
        seen += o1.max_weight[i] >= VW_ALPHA_MIN;
    }
    printf("  max_weight seed %d n %d %dx%d: %d of %d counted, max |diff| %.2g\n", seed, n, width, height, seen, n,
           worst);
    VW_CHECK(worst <= MATCH_TOL);
    VW_CHECK(seen > 0);
    vw_raster_tape_free(t0), vw_raster_tape_free(t1), vw_raster_tape_free(tr);
    vw_raster_free(cpu), vw_raster_free(ref);
    vw_gaussians_free(&g);
}

static void test_max_weight(void) {
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE(pool);
    check_max_weight(1, 60, 64, 48, SCENE_PLAIN, pool);
    check_max_weight(2, 400, 96, 80, SCENE_MIXED, pool); /* dense: pixels stop, later entries count 0 */
    check_max_weight(3, 60, 5, 37, SCENE_MIXED, NULL);
    /* Behind a wall: 200 opaque Gaussians tile a plane in front of 20 more. */
    vw_camera cam; /* at z = -3 looking along +z (OpenCV axes) */
    memset(&cam, 0, sizeof cam);
    cam.R[0] = cam.R[4] = cam.R[8] = 1, cam.t[2] = 3;
    cam.width = cam.height = 48, cam.fx = cam.fy = 40, cam.cx = cam.cy = 24;
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 220, 220, &err), &err);
    for (int i = 0; i < 220; i++) {
        float *m = vw_means(&g) + 3 * i;
        int wall = i < 200;
        m[0] = wall ? -1.5f + 3.0f * (float)(i % 20) / 19 : 0.1f * (float)(i % 5) - 0.2f;
        m[1] = wall ? -1.5f + 3.0f * (float)(i / 20) / 9 * 1.0f : 0.1f * (float)(i / 5 % 4) - 0.2f;
        m[2] = wall ? 0.0f : 1.0f;
        for (int a = 0; a < 3; a++)
            vw_log_scales(&g)[3 * i + a] = logf(wall ? 0.25f : 0.05f);
        vw_quats(&g)[4 * i] = 1;
        vw_opacity(&g)[i] = wall ? 8.0f : 4.0f;
    }
    vw_raster *cpu = scene_raster(VW_RASTER_CPU, pool);
    vw_raster_tape *t = vw_raster_tape_new(cpu);
    vw_raster_settings s = {0, {0, 0, 0}, 1, 1};
    vw_raster_out o;
    VW_REQUIRE_OK(vw_raster_forward(cpu, &o, t, &g, &cam, &s, &err), &err);
    int hidden_counted = 0, wall_counted = 0;
    for (int i = 0; i < 220; i++)
        *(i < 200 ? &wall_counted : &hidden_counted) += o.max_weight[i] >= VW_ALPHA_MIN;
    printf("  behind a wall: %d of 200 wall Gaussians and %d of 20 hidden ones count\n", wall_counted, hidden_counted);
    VW_CHECK_INT(hidden_counted, 0);
    VW_CHECK(wall_counted > 100);
    vw_raster_tape_free(t);
    vw_raster_free(cpu);
    vw_gaussians_free(&g);
    vw_pool_free(pool);
}

/* Culling: behind the camera, before the near plane, beyond the guard band, off the image. */
static void test_culling(void) {
    vw_camera cam;
    scene_rng r = {5};
    scene_camera(&cam, &r, 64, 64);
    cam.cx = 32, cam.cy = 32;
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 6, 6, &err), &err);
    const double p[6][3] = {
        {0, 0, 3},                      /* in view */
        {0, 0, -3},                     /* behind */
        {0, 0, 0.5 * VW_NEAR_PLANE},    /* before the near plane */
        {3.0 * 32 / cam.fx * 3, 0, 3},  /* beyond twice the frustum */
        {1.7 * 32 / cam.fx * 3, 0, 3},  /* off the image by more than its radius, inside the band */
        {0, 1.05 * 32 / cam.fy * 3, 3}, /* just off the image, its radius reaches in */
    };
    for (int i = 0; i < 6; i++) {
        scene_cam_to_world(vw_means(&g) + 3 * i, &cam, p[i]);
        for (int k = 0; k < 3; k++)
            vw_log_scales(&g)[3 * i + k] = logf(0.05f);
        vw_quats(&g)[4 * i] = 1;
        vw_opacity(&g)[i] = 2;
    }
    vw_raster_settings s = {0, {0, 0, 0}, 0, 0};
    vw_raster *ras = scene_raster(VW_RASTER_CPU, NULL);
    VW_REQUIRE(ras);
    vw_raster_tape *tape = vw_raster_tape_new(ras);
    vw_raster_out out;
    VW_REQUIRE_OK(vw_raster_forward(ras, &out, tape, &g, &cam, &s, &err), &err);
    VW_CHECK(out.radii[0] > 0);
    VW_CHECK_INT(out.radii[1], 0);
    VW_CHECK_INT(out.radii[2], 0);
    VW_CHECK_INT(out.radii[3], 0);
    VW_CHECK_INT(out.radii[4], 0);
    VW_CHECK(out.radii[5] > 0);
    VW_CHECK_INT(out.n_visible, 2);
    /* The centre pixel sees Gaussian 0 over the black background. */
    VW_CHECK(out.alpha[32 * 64 + 32] > 0.5f);
    vw_raster_tape_free(tape);
    vw_raster_free(ras);
    vw_gaussians_free(&g);
}

/* One scene rendered on 1 thread (no pool) and on a pool of 2, each into its own tape; 0 when
 * something failed. */
typedef struct two_renders {
    vw_pool *pool;
    vw_raster *r1, *r2;
    vw_raster_tape *t1, *t2;
    vw_raster_out o1, o2;
} two_renders;

static int render_on_1_and_2_threads(two_renders *r, const vw_gaussians *g, const vw_camera *cam,
                                     const vw_raster_settings *s) {
    vw_error err;
    r->pool = vw_pool_new(2);
    r->r1 = scene_raster(VW_RASTER_CPU, NULL), r->r2 = r->pool ? scene_raster(VW_RASTER_CPU, r->pool) : NULL;
    r->t1 = r->r1 ? vw_raster_tape_new(r->r1) : NULL, r->t2 = r->r2 ? vw_raster_tape_new(r->r2) : NULL;
    return r->t1 && r->t2 && vw_raster_forward(r->r1, &r->o1, r->t1, g, cam, s, &err) == VW_OK &&
           vw_raster_forward(r->r2, &r->o2, r->t2, g, cam, s, &err) == VW_OK;
}

static void two_renders_free(two_renders *r) {
    vw_raster_tape_free(r->t1);
    vw_raster_tape_free(r->t2);
    vw_raster_free(r->r1);
    vw_raster_free(r->r2);
    vw_pool_free(r->pool);
}

/* 1 and 2 threads, and a reused tape, give bit-identical images. */
static void test_threads_bitwise(void) {
    scene_rng r = {99};
    vw_camera cam;
    scene_camera(&cam, &r, 120, 90);
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 3000, 3000, &err), &err);
    scene_fill(&g, &r, &cam, SCENE_MIXED, 3.0);
    vw_raster_settings s = {3, {1, 1, 1}, 0, 0};
    two_renders tr;
    VW_REQUIRE(render_on_1_and_2_threads(&tr, &g, &cam, &s));
    vw_raster_out o1 = tr.o1, o2 = tr.o2;
    size_t px = (size_t)cam.width * cam.height;
    VW_CHECK(memcmp(o1.rgb, o2.rgb, 3 * px * sizeof(float)) == 0);
    VW_CHECK(memcmp(o1.alpha, o2.alpha, px * sizeof(float)) == 0);
    VW_CHECK(memcmp(o1.depth, o2.depth, px * sizeof(float)) == 0);
    VW_CHECK(memcmp(o1.radii, o2.radii, (size_t)g.n * sizeof(int)) == 0);
    /* Reuse a tape with fewer Gaussians, a different size, then the first again. */
    vw_gaussians small = g;
    small.n = 100;
    vw_camera cam2 = cam;
    cam2.width = 33, cam2.height = 20;
    VW_REQUIRE_OK(vw_raster_forward(tr.r2, &o2, tr.t2, &small, &cam2, &s, &err), &err);
    VW_REQUIRE_OK(vw_raster_forward(tr.r2, &o2, tr.t2, &g, &cam, &s, &err), &err);
    VW_CHECK(memcmp(o1.rgb, o2.rgb, 3 * px * sizeof(float)) == 0);
    two_renders_free(&tr);
    vw_gaussians_free(&g);
}

/* The depth order of n Gaussians in [z_lo, z_hi) (every fifth on one of 40 depths there, so ties
 * abound) is a permutation of the visible ones, sorted by depth with ties in index order, the
 * same on 1 and 2 threads. */
static void check_depth_order(int n, double z_lo, double z_hi) {
    vw_camera cam;
    memset(&cam, 0, sizeof cam);
    cam.width = cam.height = 64;
    cam.fx = cam.fy = 40, cam.cx = cam.cy = 32;
    cam.R[0] = cam.R[4] = cam.R[8] = 1;
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    scene_rng r = {7};
    for (int i = 0; i < n; i++) {
        double z = i % 5 ? rng_range(&r, z_lo, z_hi) : z_lo + (z_hi - z_lo) * (double)(i / 5 % 40) / 40;
        float *m = vw_means(&g) + 3 * i;
        m[0] = (float)(rng_range(&r, -0.6, 0.6) * z), m[1] = (float)(rng_range(&r, -0.6, 0.6) * z), m[2] = (float)z;
        for (int k = 0; k < 3; k++)
            vw_log_scales(&g)[3 * i + k] = -3.0f;
        vw_quats(&g)[4 * i] = 1.0f;
    }
    vw_raster_settings s = {0, {0, 0, 0}, 0, 0};
    two_renders tr;
    unsigned char *seen = calloc((size_t)n, 1);
    VW_REQUIRE(seen && render_on_1_and_2_threads(&tr, &g, &cam, &s));
    const vw_raster_tape *t1 = tr.t1, *t2 = tr.t2;
    VW_REQUIRE(t1->n_visible > n / 2 && t1->n_visible == t2->n_visible);
    VW_CHECK(memcmp(t1->order, t2->order, (size_t)t1->n_visible * sizeof *t1->order) == 0);
    int bad = 0;
    for (int k = 0; k < t2->n_visible; k++) {
        int b = t2->order[k];
        bad += b < 0 || b >= n || seen[b]++ || t2->radii[b] == 0; /* each visible one once */
        if (k == 0 || bad) continue;
        int a = t2->order[k - 1];
        float za = t2->splat[a].depth, zb = t2->splat[b].depth;
        bad += za > zb || (za == zb && a > b);
    }
    VW_CHECK_INT(bad, 0);
    free(seen);
    two_renders_free(&tr);
    vw_gaussians_free(&g);
}

/* Depths over many exponents (every byte of the keys varies: four radix passes) and within one
 * binade (the top byte is the same for all: three passes, the result copied back). */
static void test_depth_order(void) {
    check_depth_order(100000, 1, 30);
    check_depth_order(20000, 2, 4);
}

static void test_empty_and_bad_input(void) {
    vw_camera cam;
    scene_rng r = {3};
    scene_camera(&cam, &r, 20, 10);
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 0, 4, &err), &err);
    vw_raster_settings s = {0, {0.25f, 0.5f, 0.75f}, 0, 0};
    vw_raster *ras = scene_raster(VW_RASTER_CPU, NULL);
    VW_REQUIRE(ras);
    vw_raster_tape *tape = vw_raster_tape_new(ras);
    vw_raster_out out;
    VW_REQUIRE_OK(vw_raster_forward(ras, &out, tape, &g, &cam, &s, &err), &err);
    VW_CHECK_INT(out.n_visible, 0);
    VW_CHECK(out.rgb[0] == 0.25f && out.rgb[3 * 199 + 2] == 0.75f && out.alpha[57] == 0.0f);
    s.sh_degree = 4;
    VW_CHECK_FAILS(vw_raster_forward(ras, &out, tape, &g, &cam, &s, &err), &err, VW_ERR_ARG, "SH degree 4");
    s.sh_degree = 0;
    cam.width = 0;
    VW_CHECK_FAILS(vw_raster_forward(ras, &out, tape, &g, &cam, &s, &err), &err, VW_ERR_VALUE, "image size");
    vw_raster_tape_free(tape);
    vw_raster_free(ras);
    vw_gaussians_free(&g);
}

/* The handle: descriptors it refuses, the reference backend (forward only), tapes kept to their
 * backend, a backward after a render-only forward, and a handle's own threads giving the same bits. */
static void test_handle(void) {
    vw_error err;
    vw_raster *r = NULL;
    vw_raster_desc d = vw_raster_desc_defaults();
    d.backend = VW_RASTER_BACKEND_COUNT;
    VW_CHECK_FAILS(vw_raster_new(&r, &d, &err), &err, VW_ERR_ARG, "unknown backend");
    VW_CHECK(r == NULL);
    d = vw_raster_desc_defaults();
    d.threads = -1;
    VW_CHECK_FAILS(vw_raster_new(&r, &d, &err), &err, VW_ERR_ARG, "thread count");

    scene_rng rng = {5};
    vw_camera cam;
    scene_camera(&cam, &rng, 40, 30);
    vw_gaussians g, dg;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 200, 200, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&dg, 200, 200, &err), &err);
    scene_fill(&g, &rng, &cam, SCENE_MIXED, 3.0);
    vw_raster_settings s = {1, {0, 0, 0}, 0, 0};
    size_t px = (size_t)cam.width * cam.height;
    float *d_rgb = calloc(3 * px, sizeof(float));
    vw_raster *cpu = scene_raster(VW_RASTER_CPU, NULL), *ref = scene_raster(VW_RASTER_REFERENCE, NULL);
    d = vw_raster_desc_defaults();
    d.threads = 2;
    VW_REQUIRE_OK(vw_raster_new(&r, &d, &err), &err);
    VW_REQUIRE(cpu && ref && d_rgb);
    VW_CHECK(strcmp(vw_raster_name(cpu), "cpu") == 0 && strcmp(vw_raster_name(ref), "reference") == 0);
    VW_CHECK(vw_raster_has_backward(cpu) && !vw_raster_has_backward(ref));
    vw_raster_tape *tc = vw_raster_tape_new(cpu), *tr = vw_raster_tape_new(ref), *t2 = vw_raster_tape_new(r);
    VW_REQUIRE(tc && tr && t2);
    vw_raster_out oc, orf, o2;
    VW_REQUIRE_OK(vw_raster_forward(ref, &orf, tr, &g, &cam, &s, &err), &err);
    VW_CHECK(orf.n_visible > 0 && orf.width == cam.width && orf.height == cam.height);
    VW_CHECK_FAILS(vw_raster_backward(ref, &dg, NULL, d_rgb, NULL, tr, &g, &err), &err, VW_ERR_UNSUPPORTED,
                   "no backward");
    VW_CHECK_FAILS(vw_raster_forward(cpu, &oc, tr, &g, &cam, &s, &err), &err, VW_ERR_ARG, "a reference tape");
    VW_CHECK_FAILS(vw_raster_backward(cpu, &dg, NULL, d_rgb, NULL, tr, &g, &err), &err, VW_ERR_ARG, "reference tape");
    s.no_backward = 1;
    VW_REQUIRE_OK(vw_raster_forward(cpu, &oc, tc, &g, &cam, &s, &err), &err);
    VW_CHECK_FAILS(vw_raster_backward(cpu, &dg, NULL, d_rgb, NULL, tc, &g, &err), &err, VW_ERR_ARG, "no_backward");
    s.no_backward = 0;
    VW_REQUIRE_OK(vw_raster_forward(cpu, &oc, tc, &g, &cam, &s, &err), &err);
    VW_REQUIRE_OK(vw_raster_forward(r, &o2, t2, &g, &cam, &s, &err), &err);
    VW_CHECK(memcmp(oc.rgb, o2.rgb, 3 * px * sizeof(float)) == 0);
    VW_CHECK(memcmp(oc.radii, o2.radii, (size_t)g.n * sizeof(int)) == 0);
    vw_raster_tape_free(tc), vw_raster_tape_free(tr), vw_raster_tape_free(t2);
    vw_raster_free(cpu), vw_raster_free(ref), vw_raster_free(r);
    vw_gaussians_free(&g), vw_gaussians_free(&dg);
    free(d_rgb);
}

/* The tiled forward on the compositing's baseline (SSE) build, which this CPU would not pick. */
static void test_baseline_build(void) {
    vw__composite_force_baseline(1);
    test_tiled_matches_reference();
    test_threads_bitwise();
    test_max_weight();
    vw__composite_force_baseline(0);
}

int main(void) {
    VW_RUN(test_tiled_matches_reference);
    VW_RUN(test_max_weight);
    VW_RUN(test_handle);
    VW_RUN(test_baseline_build);
    VW_RUN(test_culling);
    VW_RUN(test_threads_bitwise);
    VW_RUN(test_depth_order);
    VW_RUN(test_empty_and_bad_input);
    return vw_test_finish();
}
