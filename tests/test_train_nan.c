/* A step whose loss or gradient is NaN or infinite is skipped (train.h, vw_trainer_step): the
 * parameters, Adam's moments and step count stay exactly as the previous step left them, one
 * warning is logged, and the next clean step trains on. Both a poisoned gradient (the testing
 * option inject_nan_at) and an infinite pixel in a photo (an infinite loss) are tried. */
#include <stdio.h>

#include "core/progress.h"
#include "train_fixtures.h"
#include "vw_test.h"

static int g_warnings;
static void count_warning(void *user, const char *msg) {
    (void)user;
    g_warnings += strstr(msg, "non-finite") != NULL;
}

typedef struct snapshot {
    vw_gaussians p, m, v;
    long adam_t;
} snapshot;

static int take(snapshot *s, const vw_trainer *t) {
    vw_error err;
    memset(s, 0, sizeof *s);
    s->adam_t = t->adam.t;
    return vw_gaussians_init(&s->p, 0, t->params.n + 1, &err) || vw_gaussians_copy(&s->p, &t->params, &err) ||
           vw_gaussians_init(&s->m, 0, t->params.n + 1, &err) || vw_gaussians_copy(&s->m, &t->adam.m, &err) ||
           vw_gaussians_init(&s->v, 0, t->params.n + 1, &err) || vw_gaussians_copy(&s->v, &t->adam.v, &err);
}

static int same_gaussians(const vw_gaussians *a, const vw_gaussians *b) {
    if (a->n != b->n) return 0;
    for (int k = 0; k < VW_G_COUNT; k++)
        if (memcmp(a->group[k], b->group[k], (size_t)a->n * (size_t)vw_group_width[k] * sizeof(float))) return 0;
    return 1;
}

static int unchanged(const snapshot *s, const vw_trainer *t) {
    return same_gaussians(&s->p, &t->params) && same_gaussians(&s->m, &t->adam.m) &&
           same_gaussians(&s->v, &t->adam.v) && s->adam_t == t->adam.t;
}

static int all_finite(const vw_gaussians *g) {
    for (int k = 0; k < VW_G_COUNT; k++)
        for (size_t i = 0; i < (size_t)g->n * (size_t)vw_group_width[k]; i++)
            if (!isfinite(g->group[k][i])) return 0;
    return 1;
}

static void drop(snapshot *s) {
    vw_gaussians_free(&s->p);
    vw_gaussians_free(&s->m);
    vw_gaussians_free(&s->v);
}

static void test_poisoned_gradient_is_skipped(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 60, 6, 32, 3) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 60, 0.05f, 4) == 0);
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = 50, o.seed = 2, o.checkpoint_every = -1, o.inject_nan_at = 6;
    o.densify.stop_step = -1;
    vw_trainer t;
    VW_REQUIRE_OK(vw_trainer_init(&t, &o, &f.data, &init, pool, &err), &err);
    for (int i = 0; i < 5; i++)
        VW_REQUIRE_OK(vw_trainer_step(&t, &err), &err);
    VW_CHECK(!t.last_skipped);
    snapshot s;
    VW_REQUIRE(take(&s, &t) == 0);
    g_warnings = 0;
    VW_CHECK_OK(vw_trainer_step(&t, &err), &err); /* step 6: poisoned */
    VW_CHECK_INT(t.step, 6);
    VW_CHECK(t.last_skipped);
    VW_CHECK_INT(t.n_skipped, 1);
    VW_CHECK_INT(g_warnings, 1);
    VW_CHECK(unchanged(&s, &t));
    VW_CHECK_OK(vw_trainer_step(&t, &err), &err); /* step 7: clean, trains on */
    VW_CHECK(!t.last_skipped);
    VW_CHECK(!unchanged(&s, &t));
    VW_CHECK_INT(t.adam.t, s.adam_t + 1);
    VW_CHECK(all_finite(&t.params) && all_finite(&t.adam.m) && all_finite(&t.adam.v));
    VW_CHECK_INT(g_warnings, 1);
    drop(&s);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_pool_free(pool);
    fixture_free(&f);
}

static void test_infinite_loss_is_skipped(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 60, 6, 32, 5) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 60, 0.05f, 6) == 0);
    for (int i = 0; i < f.n_views; i++)
        f.images[i].rgb[0] = INFINITY; /* a broken photo */
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = 20, o.seed = 2, o.checkpoint_every = -1;
    o.densify.stop_step = -1;
    vw_trainer t;
    VW_REQUIRE_OK(vw_trainer_init(&t, &o, &f.data, &init, pool, &err), &err);
    snapshot s;
    VW_REQUIRE(take(&s, &t) == 0);
    g_warnings = 0;
    for (int i = 0; i < 4; i++)
        VW_CHECK_OK(vw_trainer_step(&t, &err), &err);
    VW_CHECK_INT(t.n_skipped, 4);
    VW_CHECK_INT(g_warnings, 4);
    VW_CHECK(unchanged(&s, &t)); /* the model is not poisoned */
    drop(&s);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_pool_free(pool);
    fixture_free(&f);
}

/* Every float of the gradient block (its whole capacity) is +0 between steps: Adam consumes it
 * (vw_adam_step_consume), a skipped step zeroes it, and refinement (which changes the count) never
 * exposes a stale row, so the next backward may accumulate into it without a memset. */
static int block_is_zero(const vw_gaussians *g) {
    for (int k = 0; k < VW_G_COUNT; k++)
        for (size_t i = 0; i < (size_t)g->capacity * (size_t)vw_group_width[k]; i++)
            if (g->group[k][i] != 0 || signbit(g->group[k][i])) return 0;
    return 1;
}

static void test_gradient_block_is_zero_between_steps(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 60, 6, 32, 7) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 60, 0.05f, 8) == 0);
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = 40, o.seed = 3, o.checkpoint_every = -1, o.inject_nan_at = 12;
    o.densify.start_step = 4;
    o.densify.stop_step = 30;
    o.densify.refine_every = 5;
    o.densify.grad_threshold = 1e-7f; /* refine a lot: the count moves */
    vw_trainer t;
    VW_REQUIRE_OK(vw_trainer_init(&t, &o, &f.data, &init, pool, &err), &err);
    int zero = 1, counts_moved = 0, n0 = t.params.n;
    g_warnings = 0;
    for (int i = 0; i < 40; i++) {
        VW_REQUIRE_OK(vw_trainer_step(&t, &err), &err);
        zero &= block_is_zero(&t.grads) && t.grads_clean;
        counts_moved |= t.params.n != n0;
    }
    VW_CHECK(zero);
    VW_CHECK(counts_moved);
    VW_CHECK_INT(t.n_skipped, 1);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_pool_free(pool);
    fixture_free(&f);
}

int main(void) {
    vw_log_set(count_warning, NULL);
    VW_RUN(test_poisoned_gradient_is_skipped);
    VW_RUN(test_infinite_loss_is_skipped);
    VW_RUN(test_gradient_block_is_zero_between_steps);
    return vw_test_finish();
}
