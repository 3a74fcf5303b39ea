/* Tests of the floating-point mode (core/simd.h): the FTZ/DAZ helper sets and restores MXCSR, and
 * neither a render (which composes its tiles in FTZ/DAZ) nor a rasterizer forward and backward
 * leaves a changed MXCSR behind, on the pool's worker or on the caller's thread. */
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "core/pool.h"
#include "core/progress.h"
#include "core/simd.h"
#include "raster_scenes.h"
#include "render/orbit.h"
#include "render/render.h"
#include "test_meshes.h"
#include "vw_test.h"
#include "world/world.h"

#define THREADS 2

/* Each thread's MXCSR mode (the exception flags left out: any arithmetic raises them): THREADS tasks that each wait
 * until all have started, so that every thread of the pool takes exactly one (the caller is thread 0). */
typedef struct modes {
    atomic_int started;
    unsigned mxcsr[THREADS];
    int seen[THREADS];
} modes;

static void read_mode(void *p, int task, int thread) {
    modes *m = p;
    atomic_fetch_add(&m->started, 1);
    for (long spin = 0; atomic_load(&m->started) < THREADS && spin < 100000000L; spin++)
        sched_yield();
    m->mxcsr[thread] = vw_fp_mode_get().mxcsr & ~VW_MXCSR_FLAGS;
    m->seen[thread] = 1;
}

static void pool_modes(modes *m, vw_pool *pool) {
    memset(m, 0, sizeof *m);
    atomic_init(&m->started, 0);
    vw_pool_run(pool, THREADS, read_mode, m);
}

/* The pool's threads have the modes of `before`, every one of them seen. */
static void check_modes_unchanged(const modes *before, vw_pool *pool, const char *after_what) {
    modes now;
    pool_modes(&now, pool);
    for (int t = 0; t < THREADS; t++) {
        VW_CHECK(before->seen[t] && now.seen[t]);
        if (now.mxcsr[t] != before->mxcsr[t])
            vw_test_fail(__FILE__, __LINE__, "after %s, thread %d's MXCSR is %#x, was %#x", after_what, t, now.mxcsr[t],
                         before->mxcsr[t]);
        else
            vw_test_passed_checks++;
    }
}

static void test_helper_round_trip(void) {
    vw_fp_mode before = vw_fp_mode_get();
    vw_fp_mode saved = vw_fp_denormals_off();
    VW_CHECK_INT((int)saved.mxcsr, (int)before.mxcsr);
#if VW_HAVE_MXCSR
    unsigned on = vw_fp_mode_get().mxcsr;
    VW_CHECK((on & (VW_MXCSR_FTZ | VW_MXCSR_DAZ)) == (VW_MXCSR_FTZ | VW_MXCSR_DAZ));
    volatile float tiny = 1e-39f; /* a denormal: read as zero under DAZ */
    VW_CHECK(tiny * 1.0f == 0.0f);
#endif
    vw_fp_mode_restore(saved);
    VW_CHECK_INT((int)(vw_fp_mode_get().mxcsr & ~VW_MXCSR_FLAGS), (int)(before.mxcsr & ~VW_MXCSR_FLAGS));
}

static void test_render_restores(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_instance inst;
    memset(&inst, 0, sizeof inst);
    inst.rot[0] = inst.rot[4] = inst.rot[8] = 1;
    inst.scale[0] = inst.scale[1] = inst.scale[2] = 1;
    vw_world w;
    memset(&w, 0, sizeof w);
    w.catalog = &c, w.inst = &inst, w.n = 1;
    vw_world_update_bounds(&w);
    vw_renderer *r;
    vw_error err;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    vw_camera cam;
    float eye[3] = {0, 0, 10}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    vw_camera_look_at(&cam, eye, target, up, 30, 64, 48);
    uint8_t *rgb = malloc(64 * 48 * 3);
    vw_pool *pool = vw_pool_new(THREADS);
    VW_REQUIRE(rgb && pool);
    vw_render_options o;
    memset(&o, 0, sizeof o);
    modes before;
    pool_modes(&before, pool);
    VW_REQUIRE_OK(vw_render_view(rgb, NULL, NULL, r, &cam, &o, pool, NULL, &err), &err);
    check_modes_unchanged(&before, pool, "a render");
    vw_pool_free(pool);
    free(rgb);
    vw_renderer_free(r);
    tm_catalog_free(&c);
}

static void test_raster_restores(void) {
    scene_rng rng = {11};
    vw_camera cam;
    scene_camera(&cam, &rng, 96, 64);
    vw_gaussians g, d;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 2000, 2000, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&d, 2000, 2000, &err), &err);
    scene_fill(&g, &rng, &cam, SCENE_MIXED, 3.0);
    size_t px = (size_t)cam.width * cam.height;
    float *d_rgb = malloc(3 * px * sizeof(float));
    vw_pool *pool = vw_pool_new(THREADS);
    vw_raster *ras = pool ? scene_raster(VW_RASTER_CPU, pool) : NULL;
    vw_raster_tape *tape = ras ? vw_raster_tape_new(ras) : NULL;
    VW_REQUIRE(d_rgb && tape);
    for (size_t i = 0; i < 3 * px; i++)
        d_rgb[i] = (float)rng_range(&rng, -1, 1);
    modes before;
    pool_modes(&before, pool);
    vw_raster_settings s = {.sh_degree = 3};
    vw_raster_out out;
    VW_REQUIRE_OK(vw_raster_forward(ras, &out, tape, &g, &cam, &s, &err), &err);
    check_modes_unchanged(&before, pool, "a forward");
    VW_REQUIRE_OK(vw_raster_backward(ras, &d, NULL, d_rgb, NULL, tape, &g, &err), &err);
    check_modes_unchanged(&before, pool, "a backward");
    vw_raster_tape_free(tape);
    vw_raster_free(ras);
    vw_pool_free(pool);
    vw_gaussians_free(&g), vw_gaussians_free(&d);
    free(d_rgb);
}

int main(void) {
    vw_log_set(NULL, NULL);
    VW_RUN(test_helper_round_trip);
    VW_RUN(test_render_restores);
    VW_RUN(test_raster_restores);
    return vw_test_finish();
}
