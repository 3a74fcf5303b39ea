/* Tests of src/veggie/regularizer.c: D against a naive twin, the gradient by finite differences,
 * the three dropout rules, colour-aware assignment, thread-count independence. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/gaussians.h"
#include "core/pool.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"
#include "vw_test.h"

static vw_catalog CAT;

static float frand(unsigned *state) {
    *state = *state * 1664525u + 1013904223u;
    return (float)(*state >> 8) / (float)(1u << 24);
}

/* n Gaussians with log-scales: thin_frac of them long and thin (one axis 5-9x the others), the
 * rest random in [-1, 1] per axis. */
static int make_gaussians(vw_gaussians *g, int n, float thin_frac, unsigned seed) {
    vw_error err;
    if (vw_gaussians_init(g, n, n, &err)) return 0;
    float *ls = vw_log_scales(g), *q = vw_quats(g);
    for (int i = 0; i < n; i++) {
        float base = -3.0f + frand(&seed);
        for (int k = 0; k < 3; k++)
            ls[3 * i + k] = base + 0.3f * (frand(&seed) - 0.5f);
        if (frand(&seed) < thin_frac)
            ls[3 * i + (i % 3)] += logf(5.0f + 4.0f * frand(&seed));
        else
            for (int k = 0; k < 3; k++)
                ls[3 * i + k] = base + 2.0f * (frand(&seed) - 0.5f);
        q[4 * i] = 1.0f;
    }
    return 1;
}

/* One regularizer step on the caller's arrays veg, perm [g->n]: assign (and the backward into grad
 * when not NULL, the statistics into st when not NULL) with a context made for it. Returns the loss. */
static float step(float *grad, int16_t *veg, uint8_t *perm, vw_veggie_stats *st, const vw_gaussians *g,
                  const vw_veggie_options *o, vw_pool *pool) {
    vw_error err;
    vw_veggie_ctx *x;
    vw_assignment a = {0, g->n, veg, perm};
    float loss = NAN;
    if (vw_veggie_ctx_new(&x, &CAT, o, g->n, NULL, &err) != VW_OK) {
        vw_test_fail(__FILE__, __LINE__, "%s", err.msg);
        return NAN;
    }
    vw_status s = vw_veggie_assign(&a, &loss, x, g, pool, &err);
    if (s == VW_OK && grad) s = vw_veggie_backward(grad, x, &a, g, pool, &err);
    if (s != VW_OK) vw_test_fail(__FILE__, __LINE__, "%s", err.msg);
    if (st) vw_veggie_stats_get(st, x);
    vw_veggie_ctx_free(x);
    return loss;
}

/* The naive twin: D by brute force over the 6 permutations written out, in double. */
static double naive_d(int *best_p, const float *ls, const float S[3]) {
    static const int P[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    double s[3] = {exp(ls[0]), exp(ls[1]), exp(ls[2])}, best = INFINITY;
    for (int p = 0; p < 6; p++) {
        double a = S[P[p][0]], b = S[P[p][1]], c = S[P[p][2]];
        double d0 = s[0] / s[1] - a / b, d1 = s[0] / s[2] - a / c, d2 = s[1] / s[2] - b / c;
        double d = sqrt(d0 * d0 + d1 * d1 + d2 * d2);
        if (d < best) {
            best = d;
            *best_p = p;
        }
    }
    return best;
}

static int cmp_f(const void *a, const void *b) {
    float x = *(const float *)a, y = *(const float *)b;
    return x < y ? -1 : x > y;
}

static void test_distance_and_loss_match_naive(void) {
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, 300, 0.3f, 1));
    int16_t *veg = malloc(300 * sizeof *veg);
    uint8_t *perm = malloc(300);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    o.dropout = VW_DROPOUT_NONE;
    o.lambda = 0.7f;
    vw_veggie_stats st;
    float loss = step(NULL, veg, perm, &st, &g, &o, NULL);
    double sum2 = 0, sum = 0;
    float all_d[300];
    for (int i = 0; i < g.n; i++) {
        const float *ls = vw_log_scales(&g) + 3 * i;
        double best = INFINITY;
        int bv = -1, bp = -1;
        for (int v = 0; v < CAT.n; v++) {
            int p;
            double d = naive_d(&p, ls, CAT.items[v].extents);
            if (d < best) {
                best = d;
                bv = v;
                bp = p;
            }
        }
        VW_CHECK_INT(veg[i], bv);
        VW_CHECK_INT(perm[i], bp);
        sum2 += best * best;
        sum += best;
        all_d[i] = (float)best;
    }
    qsort(all_d, 300, sizeof all_d[0], cmp_f);
    VW_CHECK_NEAR(st.median_d, 0.5 * (all_d[149] + all_d[150]), 1e-5);
    g.n = 299; /* odd count */
    vw_veggie_stats st_odd;
    step(NULL, veg, perm, &st_odd, &g, &o, NULL);
    float odd[299];
    for (int i = 0; i < 299; i++) {
        int p;
        double best = INFINITY;
        for (int v = 0; v < CAT.n; v++) {
            double d = naive_d(&p, vw_log_scales(&g) + 3 * i, CAT.items[v].extents);
            if (d < best) best = d;
        }
        odd[i] = (float)best;
    }
    qsort(odd, 299, sizeof odd[0], cmp_f);
    VW_CHECK_NEAR(st_odd.median_d, odd[149], 1e-5);
    g.n = 300;
    step(NULL, veg, perm, NULL, &g, &o, NULL); /* veg, perm of all 300 again */
    VW_CHECK_NEAR(loss, 0.7 * sqrt(sum2 / g.n), 1e-5 * loss + 1e-7);
    VW_CHECK_NEAR(st.loss, loss, 0);
    VW_CHECK_NEAR(st.mean_d, sum / g.n, 1e-5);
    VW_CHECK_INT(st.n_rounds, 1);
    int total = 0;
    for (int v = 0; v < CAT.n; v++)
        total += st.counts[v];
    VW_CHECK_INT(total, g.n);
    free(veg);
    free(perm);
    vw_gaussians_free(&g);
}

static void test_vegetable_shaped_gaussian_fits_exactly(void) {
    /* A Gaussian whose sizes are the carrot's extents under permutation p matches with D = 0, p. */
    int carrot = vw_catalog_find(&CAT, "carrot");
    VW_REQUIRE(carrot >= 0);
    const float *S = CAT.items[carrot].extents;
    for (int p = 0; p < VW_VEGGIE_N_PERMS; p++) {
        float s[3], r[3];
        for (int j = 0; j < 3; j++)
            s[j] = 0.01f * S[vw_axis_perm[p][j]];
        vw_veggie_ratios(r, s);
        int got;
        VW_CHECK_NEAR(vw_veggie_distance(&got, r, S), 0.0, 1e-5);
        float sp[3] = {S[vw_axis_perm[got][0]], S[vw_axis_perm[got][1]], S[vw_axis_perm[got][2]]};
        for (int j = 0; j < 3; j++)
            VW_CHECK_NEAR(sp[j] * 0.01f, s[j], 1e-6);
    }
}

/* The loss in double with the assignment (veg, perm) frozen: the twin the gradient is checked on. */
static double loss_frozen(const double *ls, int n, const int16_t *veg, const uint8_t *perm, double lambda) {
    double sum2 = 0;
    for (int i = 0; i < n; i++) {
        const float *S = CAT.items[veg[i]].extents;
        const unsigned char *P = vw_axis_perm[perm[i]];
        double a = S[P[0]], b = S[P[1]], c = S[P[2]];
        double d0 = exp(ls[3 * i] - ls[3 * i + 1]) - a / b, d1 = exp(ls[3 * i] - ls[3 * i + 2]) - a / c;
        double d2 = exp(ls[3 * i + 1] - ls[3 * i + 2]) - b / c;
        sum2 += d0 * d0 + d1 * d1 + d2 * d2;
    }
    return lambda * sqrt(sum2) / sqrt((double)n);
}

static void fd_check(vw_dropout dropout, float color_weight) {
    enum { N = 60 };
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, N, 0.5f, 7));
    float *dc = vw_sh_dc(&g);
    unsigned seed = 3;
    for (int i = 0; i < 3 * N; i++)
        dc[i] = 2.0f * (frand(&seed) - 0.5f);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    o.dropout = dropout;
    o.color_weight = color_weight;
    o.lambda = 0.5f;
    float grad[3 * N];
    memset(grad, 0, sizeof grad);
    int16_t veg[N], veg2[N];
    uint8_t perm[N], perm2[N];
    float loss = step(grad, veg, perm, NULL, &g, &o, NULL);
    float *ls = vw_log_scales(&g);
    double lsd[3 * N];
    for (int i = 0; i < 3 * N; i++)
        lsd[i] = ls[i];
    VW_CHECK_NEAR(loss, loss_frozen(lsd, N, veg, perm, o.lambda), 1e-5 * loss);
    const double eps = 1e-5;
    for (int i = 0; i < 3 * N; i++) {
        double keep = lsd[i];
        lsd[i] = keep + eps;
        double lp = loss_frozen(lsd, N, veg, perm, o.lambda);
        lsd[i] = keep - eps;
        double lm = loss_frozen(lsd, N, veg, perm, o.lambda);
        lsd[i] = keep;
        double fd = (lp - lm) / (2 * eps);
        VW_CHECK_NEAR(grad[i], fd, 1e-3 * fabs(fd) + 1e-7);
    }
    /* The frozen assignment is the step's: a small move of the scales keeps it (away from ties). */
    for (int i = 0; i < 3 * N; i++)
        ls[i] += 1e-6f;
    step(NULL, veg2, perm2, NULL, &g, &o, NULL);
    for (int i = 0; i < 3 * N; i++)
        ls[i] -= 1e-6f;
    int same = 0;
    for (int i = 0; i < N; i++)
        same += veg[i] == veg2[i] && perm[i] == perm2[i];
    VW_CHECK(same >= N - 1);
    /* Gradients accumulate into what is there. */
    float grad2[3 * N];
    for (int i = 0; i < 3 * N; i++)
        grad2[i] = 1.0f;
    step(grad2, veg, perm, NULL, &g, &o, NULL);
    for (int i = 0; i < 3 * N; i += 17)
        VW_CHECK_NEAR(grad2[i], 1.0f + grad[i], 1e-6);
    vw_gaussians_free(&g);
}

static void test_gradient_matches_finite_differences(void) {
    fd_check(VW_DROPOUT_NONE, 0.0f);
    fd_check(VW_DROPOUT_REPEATED, 0.0f);
    fd_check(VW_DROPOUT_SINGLE, 0.5f);
}

typedef struct run_result {
    vw_veggie_stats st;
} run_result;

static void run(vw_veggie_stats *st, vw_dropout dropout, const vw_gaussians *g) {
    int16_t *veg = malloc((size_t)g->n * sizeof *veg);
    uint8_t *perm = malloc((size_t)g->n);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    o.dropout = dropout;
    step(NULL, veg, perm, st, g, &o, NULL);
    /* The counts are those of the returned assignment, and no Gaussian is on a dropped vegetable. */
    int counts[VW_CATALOG_MAX] = {0};
    for (int i = 0; i < g->n; i++) {
        counts[veg[i]]++;
        if (dropout == VW_DROPOUT_SINGLE && st->dropped[veg[i]])
            vw_test_fail(__FILE__, __LINE__, "Gaussian %d on dropped vegetable %d", i, veg[i]);
    }
    for (int v = 0; v < CAT.n; v++)
        VW_CHECK_INT(st->counts[v], counts[v]);
    free(veg);
    free(perm);
}

static int thinnest(void) {
    int best = -1;
    float best_r = 2;
    for (int i = 0; i < CAT.n; i++) {
        float s[3], r[3];
        vw_vegetable_sorted_ratios(s, r, &CAT.items[i]);
        if (r[1] < best_r) {
            best_r = r[1];
            best = i;
        }
    }
    return best;
}

static void test_dropout_figure3(void) {
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, 20000, 0.6f, 11));
    vw_veggie_stats none, single, rep;
    run(&none, VW_DROPOUT_NONE, &g);
    run(&single, VW_DROPOUT_SINGLE, &g);
    run(&rep, VW_DROPOUT_REPEATED, &g);
    int thin = thinnest();
    float rho = VW_VEGGIE_DEFAULT_RHO;
    printf(
        "  thinnest %s: share none %.3f single %.3f repeated %.3f; entropy %.3f %.3f %.3f; max share %.3f %.3f %.3f\n",
        CAT.items[thin].name, (double)none.counts[thin] / g.n, (double)single.counts[thin] / g.n,
        (double)rep.counts[thin] / g.n, (double)none.entropy_norm, (double)single.entropy_norm,
        (double)rep.entropy_norm, (double)none.max_share, (double)single.max_share, (double)rep.max_share);
    /* Without dropout the thinnest vegetable takes more than 1/6. */
    VW_CHECK((float)none.counts[thin] / g.n > rho);
    VW_CHECK_INT(none.n_dropped, 0);
    VW_CHECK_INT(none.n_rounds, 1);
    /* Repeated: nobody over the cap, entropy up. */
    VW_CHECK(rep.max_share <= rho + 1e-6f);
    VW_CHECK(rep.entropy_norm > none.entropy_norm);
    VW_CHECK(rep.n_rounds == 1 + rep.n_dropped);
    VW_CHECK(rep.counts[thin] > 0); /* capped, not removed */
    for (int v = 0; v < CAT.n; v++)
        if (rep.dropped[v]) VW_CHECK(abs(rep.counts[v] - (int)(rho * g.n)) <= 1); /* full ones are at the cap */
    /* Single: exactly one round, dropping exactly those over the cap without dropout; they end
     * with no Gaussian (the paper's D = infinity for all). Others may then exceed the cap. */
    VW_CHECK_INT(single.n_rounds, 2);
    for (int v = 0; v < CAT.n; v++)
        VW_CHECK_INT(single.dropped[v], none.counts[v] > rho * g.n);
    VW_CHECK(single.n_dropped >= 1);
    VW_CHECK_INT(single.counts[thin], 0);
    vw_gaussians_free(&g);
}

static void test_repeated_when_cap_impossible(void) {
    /* rho = 0.05 with 16 vegetables: 16 * 0.05 < 1, the cap cannot hold; the rounds stop with one
     * vegetable open, every closed one at the cap. rho = 0.1: 16 * 0.1 >= 1, the cap holds. */
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, 2000, 0.6f, 5));
    int16_t *veg = malloc(2000 * sizeof *veg);
    uint8_t *perm = malloc(2000);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    o.rho = 0.05f;
    vw_veggie_stats st;
    step(NULL, veg, perm, &st, &g, &o, NULL);
    VW_CHECK(st.n_dropped <= CAT.n - 1);
    int over = 0;
    for (int v = 0; v < CAT.n; v++) {
        if (st.dropped[v]) VW_CHECK_INT(st.counts[v], 100);
        over += st.counts[v] > 100;
    }
    VW_CHECK(over <= 1);
    o.rho = 0.1f;
    step(NULL, veg, perm, &st, &g, &o, NULL);
    VW_CHECK(st.max_share <= 0.1f + 1e-6f);
    free(veg);
    free(perm);
    vw_gaussians_free(&g);
}

static void test_colour_aware_moves_red_to_red_vegetable(void) {
    /* A round Gaussian (near-equal scales): by shape alone not an apple-like red vegetable for
     * sure; with colour weight 1, a red one goes to a red vegetable and a green one to a green. */
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 2, 2, &err), &err);
    float *ls = vw_log_scales(&g), *dc = vw_sh_dc(&g);
    const float s[3] = {-2.0f, -2.03f, -2.09f}; /* nearly round: shape says orange, peach or garlic */
    memcpy(ls, s, sizeof s);
    memcpy(ls + 3, s, sizeof s);
    const float red[3] = {0.75f, 0.06f, 0.07f}, green[3] = {0.2f, 0.42f, 0.15f};
    for (int k = 0; k < 3; k++) {
        dc[k] = (red[k] - 0.5f) / VW_SH_C0;
        dc[3 + k] = (green[k] - 0.5f) / VW_SH_C0;
    }
    int16_t veg[2];
    uint8_t perm[2];
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    o.dropout = VW_DROPOUT_NONE;
    vw_veggie_stats st0, st1;
    step(NULL, veg, perm, &st0, &g, &o, NULL);
    const char *shape_red = CAT.items[veg[0]].name;
    VW_CHECK(CAT.items[veg[0]].mean_color[1] > 0.3f); /* by shape: not a red vegetable */
    o.color_weight = 1.0f;
    step(NULL, veg, perm, &st1, &g, &o, NULL);
    VW_CHECK(st1.mean_color_d < 0.5f * st0.mean_color_d);
    VW_CHECK(st1.mean_d >= st0.mean_d); /* colour costs shape fit */
    const float *m0 = CAT.items[veg[0]].mean_color, *m1 = CAT.items[veg[1]].mean_color;
    printf("  shape only: %s; colour-aware: red -> %s, green -> %s\n", shape_red, CAT.items[veg[0]].name,
           CAT.items[veg[1]].name);
    VW_CHECK(m0[0] > 2 * m0[1] && m0[0] > 2 * m0[2]);
    VW_CHECK(m1[1] > m1[0] && m1[1] > m1[2]);
    vw_gaussians_free(&g);
}

static void test_threads_do_not_change_results(void) {
    int n = 3 * VW_VEGGIE_CHUNK + 17;
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, n, 0.5f, 21));
    int16_t *v1 = malloc((size_t)n * sizeof *v1), *v2 = malloc((size_t)n * sizeof *v2);
    uint8_t *p1 = malloc((size_t)n), *p2 = malloc((size_t)n);
    float *g1 = calloc((size_t)n * 3, sizeof *g1), *g2 = calloc((size_t)n * 3, sizeof *g2);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    vw_veggie_stats s1, s2;
    vw_pool *pool = vw_pool_new(3);
    VW_REQUIRE(pool);
    float l1 = step(g1, v1, p1, &s1, &g, &o, NULL);
    float l2 = step(g2, v2, p2, &s2, &g, &o, pool);
    VW_CHECK(l1 == l2);
    VW_CHECK(!memcmp(v1, v2, (size_t)n * sizeof *v1));
    VW_CHECK(!memcmp(p1, p2, (size_t)n));
    VW_CHECK(!memcmp(g1, g2, (size_t)n * 3 * sizeof *g1));
    VW_CHECK(s1.median_d == s2.median_d && s1.mean_d == s2.mean_d);
    vw_pool_free(pool);
    free(v1);
    free(v2);
    free(p1);
    free(p2);
    free(g1);
    free(g2);
    vw_gaussians_free(&g);
}

static void test_empty_and_stats(void) {
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 0, 4, &err), &err);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    vw_veggie_stats st;
    VW_CHECK_NEAR(step(NULL, NULL, NULL, &st, &g, &o, NULL), 0.0, 0);
    VW_CHECK_INT(st.n_veggies, CAT.n);
    /* Three Gaussians exactly shaped like three vegetables: D = 0, all fit, median 0. */
    g.n = 3;
    float *ls = vw_log_scales(&g);
    const char *names[3] = {"carrot", "pumpkin", "gourd"};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            ls[3 * i + k] = logf(CAT.items[vw_catalog_find(&CAT, names[i])].extents[k]);
    int16_t veg[3];
    uint8_t perm[3];
    o.dropout = VW_DROPOUT_NONE;
    step(NULL, veg, perm, &st, &g, &o, NULL);
    for (int i = 0; i < 3; i++)
        VW_CHECK_STR(CAT.items[veg[i]].name, names[i]);
    VW_CHECK_NEAR(st.mean_d, 0.0, 1e-5);
    VW_CHECK_NEAR(st.frac_fit, 1.0, 0);
    VW_CHECK_NEAR(st.max_share, 1.0 / 3.0, 1e-6);
    VW_CHECK_NEAR(st.entropy_norm, log(3.0) / log((double)CAT.n), 1e-5);
    vw_gaussians_free(&g);
}

/* The context allocates when made and when grown, never in a step: assign, backward and the
 * statistics ask for nothing, at any count up to the capacity, under every dropout rule; past the
 * capacity assign refuses (VW_ERR_ARG) instead of allocating. Results equal a fresh context's. */
static void test_no_allocation_per_step(void) {
    enum { N = 3 * VW_VEGGIE_CHUNK / 2 };
    vw_gaussians g;
    VW_REQUIRE(make_gaussians(&g, 3 * N, 0.6f, 13));
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE(pool);
    vw_error err;
    int16_t *veg = malloc(3 * N * sizeof *veg);
    uint8_t *perm = malloc(3 * N);
    float *grad = calloc(3 * 3 * N, sizeof *grad), *grad_ref = calloc(3 * 3 * N, sizeof *grad_ref);
    VW_REQUIRE(veg && perm && grad && grad_ref);
    for (int d = 0; d < VW_DROPOUT_COUNT; d++) {
        memset(grad, 0, 3 * 3 * N * sizeof *grad);
        memset(grad_ref, 0, 3 * 3 * N * sizeof *grad_ref);
        vw_test_counting cnt = {0, 0, 0};
        vw_allocator alloc = vw_test_counting_allocator(&cnt);
        vw_veggie_options o;
        vw_veggie_options_default(&o);
        o.dropout = (vw_dropout)d;
        vw_assignment a = {0};
        vw_veggie_ctx *x;
        VW_REQUIRE_OK(vw_assignment_reserve(&a, 3 * N, &err), &err);
        VW_REQUIRE_OK(vw_veggie_ctx_new(&x, &CAT, &o, N, &alloc, &err), &err);
        long made = cnt.calls;
        VW_CHECK(made > 0);
        vw_veggie_stats st, st_ref;
        const int counts[4] = {N, N / 3, 1, N};
        for (int k = 0; k < 4; k++) {
            g.n = counts[k];
            float loss;
            VW_CHECK_INT(vw_veggie_assign(&a, &loss, x, &g, pool, &err), VW_OK);
            VW_CHECK_INT(vw_veggie_backward(grad, x, &a, &g, pool, &err), VW_OK);
            vw_veggie_stats_get(&st, x);
            VW_CHECK_INT(cnt.calls, made);
            float ref = step(grad_ref, veg, perm, &st_ref, &g, &o, pool);
            VW_CHECK(loss == ref && st.median_d == st_ref.median_d && st.n_rounds == st_ref.n_rounds);
            VW_CHECK(!memcmp(a.veggie, veg, (size_t)g.n * sizeof *veg) && !memcmp(a.perm, perm, (size_t)g.n));
            VW_CHECK(!memcmp(grad, grad_ref, (size_t)g.n * 3 * sizeof *grad));
        }
        g.n = 3 * N;
        float loss;
        VW_CHECK_INT(vw_veggie_assign(&a, &loss, x, &g, pool, &err), VW_ERR_ARG);
        VW_CHECK_INT(cnt.calls, made);
        VW_CHECK_INT(vw_veggie_ctx_reserve(x, 3 * N, &err), VW_OK);
        VW_CHECK(cnt.calls > made);
        made = cnt.calls;
        VW_CHECK_INT(vw_veggie_ctx_capacity(x), 3 * N);
        for (int k = 0; k < 2; k++) {
            VW_CHECK_INT(vw_veggie_assign(&a, &loss, x, &g, pool, &err), VW_OK);
            VW_CHECK_INT(vw_veggie_backward(grad, x, &a, &g, pool, &err), VW_OK);
            vw_veggie_stats_get(&st, x);
        }
        VW_CHECK_INT(cnt.calls, made);
        /* the backward wants the assignment it follows */
        g.n = N;
        VW_CHECK_INT(vw_veggie_backward(grad, x, &a, &g, pool, &err), VW_ERR_ARG);
        vw_veggie_ctx_free(x);
        VW_CHECK_INT(cnt.live, 0);
        vw_assignment_free(&a);
    }
    /* Without memory: a clear status at every block, nothing left allocated. */
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    for (long f = 1; f <= 9; f++) {
        vw_test_counting cnt = {0, 0, f};
        vw_allocator alloc = vw_test_counting_allocator(&cnt);
        vw_veggie_ctx *x = NULL;
        vw_status s = vw_veggie_ctx_new(&x, &CAT, &o, N, &alloc, &err);
        VW_CHECK_INT(s, VW_ERR_NOMEM);
        VW_CHECK(x == NULL);
        VW_CHECK_INT(cnt.live, 0);
    }
    g.n = 3 * N;
    vw_pool_free(pool);
    free(veg);
    free(perm);
    free(grad);
    free(grad_ref);
    vw_gaussians_free(&g);
}

int main(void) {
    vw_error err;
    if (vw_catalog_builtin(&CAT, &err)) {
        fprintf(stderr, "catalog: %s\n", err.msg);
        return 1;
    }
    VW_RUN(test_distance_and_loss_match_naive);
    VW_RUN(test_vegetable_shaped_gaussian_fits_exactly);
    VW_RUN(test_gradient_matches_finite_differences);
    VW_RUN(test_dropout_figure3);
    VW_RUN(test_repeated_when_cap_impossible);
    VW_RUN(test_colour_aware_moves_red_to_red_vegetable);
    VW_RUN(test_threads_do_not_change_results);
    VW_RUN(test_empty_and_stats);
    VW_RUN(test_no_allocation_per_step);
    vw_catalog_free(&CAT);
    return vw_test_finish();
}
