/* Tests of src/train/densify.c: clone, split and prune keep parameters and both Adam moments
 * aligned (one index list), new rows start with zero moments, split samples shrink and stay near
 * their source, the cap keeps the largest gradients, opacity reset, and the gradient units. */
#include <stdlib.h>

#include "core/math3.h"
#include "train/densify.h"
#include "vw_test.h"

#define N 8
#define EXTENT 2.0f

/* A value that names Gaussian i, group k, component j. */
static float tag(int i, int k, int j) {
    return (float)(i * 1000 + k * 100 + j);
}

/* Gaussians 0..7: 0 small+high grad (clone), 1 large+high grad (split), 2 low opacity (prune),
 * 3 small low grad (keep), 4 large high grad (split), 5 small highest grad (clone),
 * 6 invisible (keep), 7 low opacity and high grad (pruned, not densified). */
static void setup(vw_gaussians *p, vw_adam *a, vw_densify_state *st) {
    vw_error err;
    vw_gaussians_init(p, N, N, &err);
    vw_adam_init(a, N, N, 0, 0, 0, &err);
    vw_densify_state_init(st, N, &err);
    for (int k = 0; k < VW_G_COUNT; k++)
        for (int i = 0; i < N; i++)
            for (int j = 0; j < vw_group_width[k]; j++) {
                size_t at = (size_t)i * vw_group_width[k] + j;
                p->group[k][at] = tag(i, k, j);
                a->m.group[k][at] = tag(i, k, j) + 0.5f;
                a->v.group[k][at] = tag(i, k, j) + 0.25f;
            }
    a->sh_rest_live = VW_SH_REST_COEFFS; /* moments written here, not by vw_adam_step: all may be non-zero */
    const float max_scale[N] = {0.005f, 0.1f, 0.005f, 0.005f, 0.05f, 0.01f, 0.005f, 0.005f};
    const float opacity[N] = {0.5f, 0.5f, 0.05f, 0.5f, 0.5f, 0.5f, 0.5f, 0.01f};
    const float grad[N] = {3e-4f, 5e-4f, 1e-3f, 1e-4f, 4e-4f, 9e-4f, 0, 2e-3f};
    for (int i = 0; i < N; i++) {
        float *ls = vw_log_scales(p) + 3 * i, *q = vw_quats(p) + 4 * i;
        ls[0] = logf(max_scale[i] * EXTENT);
        ls[1] = ls[2] = ls[0] - 1.0f;
        q[0] = 1;
        q[1] = 0.2f;
        q[2] = -0.1f;
        q[3] = 0.3f;
        vw_opacity(p)[i] = vw_logitf(opacity[i]);
        st->grad_sum[i] = 2 * grad[i];
        st->vis_count[i] = i == 6 ? 0 : 2;
    }
}

static void free_all(vw_gaussians *p, vw_adam *a, vw_densify_state *st) {
    vw_gaussians_free(p);
    vw_adam_free(a);
    vw_densify_state_free(st);
}

/* Row r of every group of p equals source i's row (the moments with their own offsets). */
static int row_is(const vw_gaussians *g, int r, int i, float offset, int skip_geometry) {
    for (int k = 0; k < VW_G_COUNT; k++) {
        if (skip_geometry && (k == VW_G_MEANS || k == VW_G_LOG_SCALES)) continue;
        if (k == VW_G_LOG_SCALES || k == VW_G_QUATS || k == VW_G_OPACITY) {
            if (offset != 0) { /* moments carry the tags everywhere */
            } else
                continue; /* parameters: these groups were overwritten by setup */
        }
        for (int j = 0; j < vw_group_width[k]; j++)
            if (g->group[k][(size_t)r * vw_group_width[k] + j] != tag(i, k, j) + offset) return 0;
    }
    return 1;
}

static int row_is_zero(const vw_gaussians *g, int r) {
    for (int k = 0; k < VW_G_COUNT; k++)
        for (int j = 0; j < vw_group_width[k]; j++)
            if (g->group[k][(size_t)r * vw_group_width[k] + j] != 0) return 0;
    return 1;
}

static void test_clone_split_prune_aligned(void) {
    vw_gaussians p;
    vw_adam a;
    vw_densify_state st;
    setup(&p, &a, &st);
    vw_densify_options o;
    vw_densify_defaults(&o);
    vw_rng rng;
    vw_rng_seed(&rng, 1, 2);
    vw_densify_report rep;
    vw_error err;
    float old_means[N * 3], old_ls[N * 3];
    memcpy(old_means, vw_means(&p), sizeof old_means);
    memcpy(old_ls, vw_log_scales(&p), sizeof old_ls);
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 600, EXTENT, &rng, &err), &err);
    VW_CHECK_INT(rep.refined, 1);
    VW_CHECK_INT(rep.n_pruned, 2);
    VW_CHECK_INT(rep.n_cloned, 2);
    VW_CHECK_INT(rep.n_split, 2);
    /* kept: 0 3 5 6 (4), clones: 0 5 (2), split samples: 1 1 4 4 (4) */
    VW_REQUIRE(p.n == 10 && a.m.n == 10 && a.v.n == 10 && st.n == 10);
    VW_CHECK_INT(rep.n_after, 10);
    const int src[10] = {0, 3, 5, 6, 0, 5, 1, 1, 4, 4};
    for (int r = 0; r < 10; r++) {
        int i = src[r];
        VW_CHECK(row_is(&p, r, i, 0, r >= 6));
        VW_CHECK(vw_opacity(&p)[r] == vw_logitf(i == 1 || i == 4 ? 0.5f : 0.5f));
        if (r < 4) {
            VW_CHECK(row_is(&a.m, r, i, 0.5f, 0));
            VW_CHECK(row_is(&a.v, r, i, 0.25f, 0));
            VW_CHECK(memcmp(vw_means(&p) + 3 * r, old_means + 3 * i, 12) == 0);
        } else {
            VW_CHECK(row_is_zero(&a.m, r));
            VW_CHECK(row_is_zero(&a.v, r));
        }
        if (r >= 6) { /* split samples: smaller, within 5 sigma of the source */
            for (int ax = 0; ax < 3; ax++)
                VW_CHECK_NEAR(vw_log_scales(&p)[3 * r + ax], old_ls[3 * i + ax] - logf(1.6f), 1e-5);
            float d2 = 0;
            for (int ax = 0; ax < 3; ax++) {
                float d = vw_means(&p)[3 * r + ax] - old_means[3 * i + ax];
                d2 += d * d;
            }
            VW_CHECK(d2 > 0 && sqrtf(d2) < 5 * expf(old_ls[3 * i]));
        } else {
            VW_CHECK(memcmp(vw_log_scales(&p) + 3 * r, old_ls + 3 * i, 12) == 0);
        }
    }
    /* the two samples of one split differ */
    VW_CHECK(memcmp(vw_means(&p) + 18, vw_means(&p) + 21, 12) != 0);
    /* accumulators restarted */
    for (int i = 0; i < st.n; i++)
        VW_CHECK(st.grad_sum[i] == 0 && st.vis_count[i] == 0);
    free_all(&p, &a, &st);
}

/* With Adam's SH-rest prefix at one coefficient (degree 1 reached, as if the other moments had
 * stayed zero), a refinement copies the prefix of every kept row's SH-rest moments and leaves the
 * rest +0, exactly what a full remap of such moments gives. */
static void test_moment_prefix_remap(void) {
    vw_gaussians p;
    vw_adam a;
    vw_densify_state st;
    setup(&p, &a, &st);
    size_t w = (size_t)vw_group_width[VW_G_SH_REST];
    for (int i = 0; i < N; i++)
        for (size_t j = 3; j < w; j++)
            vw_sh_rest(&a.m)[i * w + j] = vw_sh_rest(&a.v)[i * w + j] = 0.0f;
    a.sh_rest_live = 1;
    vw_densify_options o;
    vw_densify_defaults(&o);
    vw_rng rng;
    vw_rng_seed(&rng, 1, 2);
    vw_densify_report rep;
    vw_error err;
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 600, EXTENT, &rng, &err), &err);
    VW_REQUIRE(a.m.n == 10);
    const int src[4] = {0, 3, 5, 6}; /* the kept rows (test_clone_split_prune_aligned) */
    for (int r = 0; r < 10; r++)
        for (size_t j = 0; j < w; j++) {
            float want_m = r < 4 && j < 3 ? tag(src[r], VW_G_SH_REST, (int)j) + 0.5f : 0.0f;
            float want_v = r < 4 && j < 3 ? tag(src[r], VW_G_SH_REST, (int)j) + 0.25f : 0.0f;
            VW_CHECK(vw_sh_rest(&a.m)[r * w + j] == want_m && vw_sh_rest(&a.v)[r * w + j] == want_v);
        }
    VW_CHECK(row_is(&a.m, 2, 5, 0.5f, 0) == 0); /* (the SH rest differs past the prefix) */
    VW_CHECK(vw_means(&a.m)[3 * 2] == tag(5, VW_G_MEANS, 0) + 0.5f);
    free_all(&p, &a, &st);
}

static void test_cap_keeps_largest_gradients(void) {
    vw_gaussians p;
    vw_adam a;
    vw_densify_state st;
    setup(&p, &a, &st);
    vw_densify_options o;
    vw_densify_defaults(&o);
    o.max_gaussians = 7; /* 6 kept + 1 */
    vw_rng rng;
    vw_rng_seed(&rng, 1, 2);
    vw_densify_report rep;
    vw_error err;
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 600, EXTENT, &rng, &err), &err);
    VW_CHECK_INT(p.n, 7);
    VW_CHECK_INT(rep.n_cloned, 1); /* Gaussian 5 has the largest gradient among the kept */
    VW_CHECK_INT(rep.n_split, 0);
    VW_CHECK_INT(rep.n_capped, 3);
    VW_CHECK(row_is(&p, 6, 5, 0, 0));
    free_all(&p, &a, &st);
    /* a cap at the count already kept: nothing grows */
    setup(&p, &a, &st);
    o.max_gaussians = 6;
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 600, EXTENT, &rng, &err), &err);
    VW_CHECK_INT(p.n, 6);
    free_all(&p, &a, &st);
}

static void test_schedule_and_reset(void) {
    vw_gaussians p;
    vw_adam a;
    vw_densify_state st;
    setup(&p, &a, &st);
    vw_densify_options o;
    vw_densify_defaults(&o);
    vw_rng rng;
    vw_rng_seed(&rng, 1, 2);
    vw_densify_report rep;
    vw_error err;
    /* not a refinement step: nothing moves */
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 550, EXTENT, &rng, &err), &err);
    VW_CHECK(!rep.refined && !rep.reset && p.n == N && st.grad_sum[0] > 0);
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 500, EXTENT, &rng, &err), &err);
    VW_CHECK(!rep.refined);
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 15100, EXTENT, &rng, &err), &err);
    VW_CHECK(!rep.refined && !rep.reset);
    /* the last refinement step (15000, a multiple of 3000) refines but does not reset (3DGS) */
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 15000, EXTENT, &rng, &err), &err);
    VW_CHECK(rep.refined && !rep.reset);
    /* a reset step clamps the opacities to 0.2 and zeroes their moments */
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 3000, EXTENT, &rng, &err), &err);
    VW_CHECK(rep.refined && rep.reset);
    for (int i = 0; i < p.n; i++) {
        VW_CHECK(vw_sigmoidf(vw_opacity(&p)[i]) <= 0.2f + 1e-6f);
        VW_CHECK(vw_opacity(&a.m)[i] == 0 && vw_opacity(&a.v)[i] == 0);
    }
    free_all(&p, &a, &st);
}

static void test_size_pruning_after_first_reset(void) {
    vw_gaussians p;
    vw_adam a;
    vw_densify_state st;
    setup(&p, &a, &st);
    /* Gaussian 3: world size 0.6 * extent; Gaussian 6: screen size 0.2 */
    vw_log_scales(&p)[9] = logf(0.6f * EXTENT);
    st.max_screen[6] = 0.2f;
    vw_densify_options o;
    vw_densify_defaults(&o);
    vw_rng rng;
    vw_rng_seed(&rng, 3, 4);
    vw_densify_report rep;
    vw_error err;
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 3100, EXTENT, &rng, &err), &err);
    VW_CHECK_INT(rep.n_pruned, 4);
    free_all(&p, &a, &st);
    setup(&p, &a, &st);
    vw_log_scales(&p)[9] = logf(0.6f * EXTENT);
    st.max_screen[6] = 0.2f;
    VW_REQUIRE_OK(vw_densify_step(&rep, &p, &a, &st, &o, 2900, EXTENT, &rng, &err), &err);
    VW_CHECK_INT(rep.n_pruned, 2); /* before the first reset, only by opacity */
    free_all(&p, &a, &st);
}

static void test_accumulate_units(void) {
    vw_densify_state st;
    vw_error err;
    VW_REQUIRE_OK(vw_densify_state_init(&st, 3, &err), &err);
    const float d_mean2d[6] = {1e-4f, 0, 0, 2e-4f, 5, 5};
    const int radii[3] = {4, 10, 0};
    vw_densify_accumulate(&st, d_mean2d, radii, 200, 100);
    VW_CHECK_NEAR(st.grad_sum[0], 1e-4 * 100, 1e-9); /* x scaled by W/2 */
    VW_CHECK_NEAR(st.grad_sum[1], 2e-4 * 50, 1e-9);  /* y scaled by H/2 */
    VW_CHECK(st.grad_sum[2] == 0 && st.vis_count[2] == 0);
    VW_CHECK_INT(st.vis_count[0], 1);
    VW_CHECK_NEAR(st.max_screen[1], 10.0 / 200, 1e-7);
    vw_densify_state_free(&st);
}

int main(void) {
    VW_RUN(test_clone_split_prune_aligned);
    VW_RUN(test_moment_prefix_remap);
    VW_RUN(test_cap_keeps_largest_gradients);
    VW_RUN(test_schedule_and_reset);
    VW_RUN(test_size_pruning_after_first_reset);
    VW_RUN(test_accumulate_units);
    return vw_test_finish();
}
