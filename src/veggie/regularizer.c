/* regularizer.c: vegetable assignment with dropout, the veggie loss and its gradient. */
#include "veggie/regularizer.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"

const char *const vw_dropout_name[VW_DROPOUT_COUNT] = {"repeated", "single", "none"};

void vw_veggie_options_default(vw_veggie_options *o) {
    o->lambda = VW_VEGGIE_DEFAULT_LAMBDA;
    o->start_step = VW_VEGGIE_DEFAULT_START;
    o->rho = VW_VEGGIE_DEFAULT_RHO;
    o->dropout = VW_DROPOUT_REPEATED;
    o->color_weight = 0.0f;
    o->tolerance = VW_VEGGIE_DEFAULT_TOLERANCE;
}

void vw_veggie_ratios(float r[3], const float s[3]) {
    r[0] = s[0] / s[1];
    r[1] = s[0] / s[2];
    r[2] = s[1] / s[2];
}

static void perm_ratios(float out[VW_VEGGIE_N_PERMS][3], const float extents[3]) {
    for (int p = 0; p < VW_VEGGIE_N_PERMS; p++) {
        float sp[3] = {extents[vw_axis_perm[p][0]], extents[vw_axis_perm[p][1]], extents[vw_axis_perm[p][2]]};
        vw_veggie_ratios(out[p], sp);
    }
}

float vw_veggie_distance(int *perm, const float r[3], const float extents[3]) {
    float table[VW_VEGGIE_N_PERMS][3];
    perm_ratios(table, extents);
    int best_p = 0;
    float best = INFINITY;
    for (int p = 0; p < VW_VEGGIE_N_PERMS; p++) {
        float d = vw_vec3_dist2(r, table[p]);
        if (d < best) {
            best = d;
            best_p = p;
        }
    }
    if (perm) *perm = best_p;
    return sqrtf(best);
}

/* ---- the context ---- */

typedef struct scored {
    float score;
    int index;
} scored;

struct vw_veggie_ctx {
    const vw_catalog *c;
    vw_veggie_options o;
    vw_allocator alloc;
    int capacity;
    float table[VW_CATALOG_MAX][VW_VEGGIE_N_PERMS][3]; /* [n_veggies][6][3] permuted ratio vectors */
    /* work, [capacity] each (order only with the repeated dropout) */
    float *d;           /* shape D per Gaussian */
    float *score;       /* assignment score (D, plus colour term) of the current choice */
    uint8_t *pending;   /* 1: to be reassigned in the next PHASE_REASSIGN */
    float *median_work; /* a copy of d the median reorders */
    scored *order;      /* the Gaussians of one vegetable, ranked by score */
    /* [n_chunks(capacity)] per chunk, reduced in chunk order */
    int *chunk_counts;  /* [n_chunks][n_veggies] */
    double *chunk_sums; /* [3][n_chunks]: D^2, D, colour distance */
    int *chunk_fit;     /* [n_chunks] */
    /* the last assignment */
    int n, n_rounds, n_fit;
    int counts[VW_CATALOG_MAX];
    uint8_t dropped[VW_CATALOG_MAX];
    double sum_d2, sum_d, sum_col;
    float loss;
};

static int n_chunks_of(int n) {
    return (n + VW_VEGGIE_CHUNK - 1) / VW_VEGGIE_CHUNK;
}

static void free_work(vw_veggie_ctx *x) {
    void *blocks[] = {x->d,     x->score,        x->pending,    x->median_work,
                      x->order, x->chunk_counts, x->chunk_sums, x->chunk_fit};
    for (size_t k = 0; k < sizeof blocks / sizeof blocks[0]; k++)
        vw_dealloc(&x->alloc, blocks[k]);
    x->d = x->score = x->median_work = NULL;
    x->pending = NULL;
    x->order = NULL;
    x->chunk_counts = x->chunk_fit = NULL;
    x->chunk_sums = NULL;
    x->capacity = 0;
}

/* Fresh work buffers for cap Gaussians (at least one chunk, so that none is a zero-size block). */
static vw_status alloc_work(vw_veggie_ctx *x, int cap, vw_error *err) {
    size_t n = (size_t)(cap > 0 ? cap : 1), chunks = (size_t)n_chunks_of((int)n), V = (size_t)x->c->n;
    vw_allocator *a = &x->alloc;
    x->d = vw_alloc(a, n * sizeof *x->d);
    x->score = vw_alloc(a, n * sizeof *x->score);
    x->pending = vw_alloc(a, n);
    x->median_work = vw_alloc(a, n * sizeof *x->median_work);
    x->order = x->o.dropout == VW_DROPOUT_REPEATED ? vw_alloc(a, n * sizeof *x->order) : NULL;
    x->chunk_counts = vw_alloc(a, chunks * V * sizeof *x->chunk_counts);
    x->chunk_sums = vw_alloc(a, chunks * 3 * sizeof *x->chunk_sums);
    x->chunk_fit = vw_alloc(a, chunks * sizeof *x->chunk_fit);
    if (!x->d || !x->score || !x->pending || !x->median_work || (x->o.dropout == VW_DROPOUT_REPEATED && !x->order) ||
        !x->chunk_counts || !x->chunk_sums || !x->chunk_fit) {
        free_work(x);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the regularizer's work for %d Gaussians", cap);
    }
    x->capacity = cap;
    return VW_OK;
}

vw_status vw_veggie_ctx_new(vw_veggie_ctx **out, const vw_catalog *c, const vw_veggie_options *o, int capacity,
                            const vw_allocator *alloc, vw_error *err) {
    assert(c->n >= 1 && c->n <= VW_CATALOG_MAX && capacity >= 0);
    *out = NULL;
    vw_veggie_ctx *x = vw_alloc(alloc, sizeof *x);
    if (!x) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the regularizer's context");
    memset(x, 0, sizeof *x);
    x->c = c;
    x->o = *o;
    if (alloc) x->alloc = *alloc;
    for (int v = 0; v < c->n; v++)
        perm_ratios(x->table[v], c->items[v].extents);
    vw_status s = alloc_work(x, capacity, err);
    if (s != VW_OK) {
        vw_veggie_ctx_free(x);
        return s;
    }
    *out = x;
    return VW_OK;
}

void vw_veggie_ctx_free(vw_veggie_ctx *x) {
    if (!x) return;
    free_work(x);
    vw_allocator a = x->alloc;
    vw_dealloc(&a, x);
}

vw_status vw_veggie_ctx_reserve(vw_veggie_ctx *x, int capacity, vw_error *err) {
    if (capacity <= x->capacity) return VW_OK;
    free_work(x);
    x->n = 0;
    return alloc_work(x, capacity, err);
}

int vw_veggie_ctx_capacity(const vw_veggie_ctx *x) {
    return x->capacity;
}

const float *vw_veggie_distances(const vw_veggie_ctx *x) {
    return x->d;
}

/* ---- the per-step work, split in chunks ---- */

typedef enum phase { PHASE_ASSIGN, PHASE_REASSIGN, PHASE_MEASURE, PHASE_GRAD } phase;

/* One phase's view of the step: the context, the Gaussians and the assignment it works on. */
typedef struct step_ctx {
    vw_veggie_ctx *x;
    const vw_gaussians *g;
    int16_t *veggie;
    uint8_t *perm;
    float *d_log_scales;
    phase ph;
    float grad_scale; /* lambda / (sqrt(N) |D|) */
} step_ctx;

static void gaussian_ratios(float r[3], const float *ls) {
    r[0] = expf(ls[0] - ls[1]);
    r[1] = expf(ls[0] - ls[2]);
    r[2] = expf(ls[1] - ls[2]);
}

static void base_color(float rgb[3], const float *dc) {
    for (int k = 0; k < 3; k++) {
        float x = 0.5f + VW_SH_C0 * dc[k];
        rgb[k] = x < 0 ? 0 : x > 1 ? 1 : x;
    }
}

/* The best allowed vegetable and permutation for Gaussian i. */
static void assign_one(step_ctx *s, int i) {
    const vw_veggie_ctx *x = s->x;
    float r[3], col[3] = {0, 0, 0};
    gaussian_ratios(r, vw_log_scales(s->g) + 3 * (size_t)i);
    float cw = x->o.color_weight;
    if (cw > 0) base_color(col, vw_sh_dc(s->g) + 3 * (size_t)i);
    int best_v = -1, best_p = 0;
    float best = INFINITY;
    for (int v = 0; v < x->c->n; v++) {
        if (x->dropped[v]) continue;
        if (best_v < 0) best_v = v; /* a fallback when every distance is NaN */
        float dv = INFINITY;
        int pv = 0;
        for (int p = 0; p < VW_VEGGIE_N_PERMS; p++) {
            float d = vw_vec3_dist2(r, x->table[v][p]);
            if (d < dv) {
                dv = d;
                pv = p;
            }
        }
        float total = sqrtf(dv);
        if (cw > 0) total += cw * sqrtf(vw_vec3_dist2(col, x->c->items[v].mean_color));
        if (total < best) {
            best = total;
            best_v = v;
            best_p = pv;
        }
    }
    s->veggie[i] = (int16_t)best_v;
    s->perm[i] = (uint8_t)best_p;
    x->score[i] = best;
}

static void assign_chunk(step_ctx *s, int task, int lo, int hi) {
    vw_veggie_ctx *x = s->x;
    int V = x->c->n;
    int *counts = x->chunk_counts + (size_t)task * V;
    memset(counts, 0, (size_t)V * sizeof *counts);
    for (int i = lo; i < hi; i++) {
        if (s->ph == PHASE_ASSIGN || x->pending[i]) {
            assign_one(s, i);
            x->pending[i] = 0;
        }
        counts[s->veggie[i]]++;
    }
}

static void measure_chunk(step_ctx *s, int task, int lo, int hi) {
    vw_veggie_ctx *x = s->x;
    const float *ls = vw_log_scales(s->g);
    double s2 = 0, s1 = 0, sc = 0;
    int fit = 0;
    for (int i = lo; i < hi; i++) {
        float r[3];
        gaussian_ratios(r, ls + 3 * (size_t)i);
        const float *t = x->table[s->veggie[i]][s->perm[i]];
        float d0 = r[0] - t[0], d1 = r[1] - t[1], d2 = r[2] - t[2];
        float dd = d0 * d0 + d1 * d1 + d2 * d2, d = sqrtf(dd);
        s2 += dd;
        s1 += d;
        fit += d <= x->o.tolerance;
        x->d[i] = d;
        float col[3];
        base_color(col, vw_sh_dc(s->g) + 3 * (size_t)i);
        sc += sqrtf(vw_vec3_dist2(col, x->c->items[s->veggie[i]].mean_color));
    }
    int n_chunks = n_chunks_of(s->g->n);
    x->chunk_sums[task] = s2;
    x->chunk_sums[n_chunks + task] = s1;
    x->chunk_sums[2 * (size_t)n_chunks + task] = sc;
    x->chunk_fit[task] = fit;
}

static void grad_chunk(const step_ctx *s, int lo, int hi) {
    const float *ls = vw_log_scales(s->g);
    for (int i = lo; i < hi; i++) {
        float r[3];
        gaussian_ratios(r, ls + 3 * (size_t)i);
        const float *t = s->x->table[s->veggie[i]][s->perm[i]];
        float d0 = r[0] - t[0], d1 = r[1] - t[1], d2 = r[2] - t[2];
        /* dL/d(diff) = grad_scale * diff; diff_k = R_k - T_k, dR_k/dlog as in the header. */
        float c = s->grad_scale, g0 = c * d0 * r[0], g1 = c * d1 * r[1], g2 = c * d2 * r[2];
        float *dl = s->d_log_scales + 3 * (size_t)i;
        dl[0] += g0 + g1;
        dl[1] += -g0 + g2;
        dl[2] += -g1 - g2;
    }
}

static void step_task(void *ctx, int task, int thread) {
    (void)thread;
    step_ctx *s = ctx;
    int n = s->g->n;
    int lo = task * VW_VEGGIE_CHUNK, hi = lo + VW_VEGGIE_CHUNK < n ? lo + VW_VEGGIE_CHUNK : n;
    if (s->ph == PHASE_ASSIGN || s->ph == PHASE_REASSIGN)
        assign_chunk(s, task, lo, hi);
    else if (s->ph == PHASE_MEASURE)
        measure_chunk(s, task, lo, hi);
    else
        grad_chunk(s, lo, hi);
}

/* Runs phase ph over the chunks; after an assignment phase, the per-vegetable totals into x->counts. */
static void run_phase(step_ctx *s, phase ph, vw_pool *pool) {
    vw_veggie_ctx *x = s->x;
    int n_chunks = n_chunks_of(s->g->n), V = x->c->n;
    s->ph = ph;
    vw_pool_run(pool, n_chunks, step_task, s);
    if (ph != PHASE_ASSIGN && ph != PHASE_REASSIGN) return;
    memset(x->counts, 0, (size_t)V * sizeof x->counts[0]);
    for (int t = 0; t < n_chunks; t++)
        for (int v = 0; v < V; v++)
            x->counts[v] += x->chunk_counts[(size_t)t * V + v];
}

static int most_used(const int *counts, const uint8_t *dropped, int V) {
    int best = -1;
    for (int v = 0; v < V; v++)
        if (!dropped[v] && (best < 0 || counts[v] > counts[best])) best = v;
    return best;
}

/* Lower score first, ties by index: a strict total order (scores are never NaN: assign_one keeps
 * a score only when it compares below the last). */
static int scored_less(scored a, scored b) {
    return a.score < b.score || (a.score == b.score && a.index < b.index);
}

/* Quickselect: afterwards b[0..k) are the k smallest of b [m] (in some order). With a strict total
 * order that is the set a full sort would put first, found without the C library's qsort, which
 * may allocate. */
static void select_smallest(scored *b, int m, int k) {
    int lo = 0, hi = m - 1;
    while (lo < hi) {
        scored pivot = b[lo + (hi - lo) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (scored_less(b[i], pivot))
                i++;
            while (scored_less(pivot, b[j]))
                j--;
            if (i <= j) {
                scored t = b[i];
                b[i] = b[j];
                b[j] = t;
                i++;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return;
    }
}

/* SINGLE: every vegetable over the cap is dropped for all Gaussians, one reassignment. */
static int dropout_single(step_ctx *s, vw_pool *pool) {
    vw_veggie_ctx *x = s->x;
    int V = x->c->n, n = s->g->n, n_allowed = V, any = 0;
    double cap = (double)x->o.rho * n;
    for (int v = 0; v < V; v++)
        if (x->counts[v] > cap && n_allowed > 1) {
            x->dropped[v] = 1;
            n_allowed--;
            any = 1;
        }
    if (!any) return 0;
    for (int i = 0; i < n; i++)
        x->pending[i] = x->dropped[s->veggie[i]];
    run_phase(s, PHASE_REASSIGN, pool);
    return 1;
}

/* REPEATED: while the most used open vegetable exceeds the cap, it keeps its floor(rho N)
 * best-fitting Gaussians (lowest score, ties by index), is closed (dropped for everyone else) and
 * the rest fall to their next open choice. Closes at most V - 1 vegetables. */
static int dropout_repeated(step_ctx *s, vw_pool *pool) {
    vw_veggie_ctx *x = s->x;
    int V = x->c->n, n = s->g->n, n_open = V, rounds = 0;
    double cap = (double)x->o.rho * n;
    int keep = (int)floor(cap);
    for (;;) {
        int v = most_used(x->counts, x->dropped, V);
        if (v < 0 || x->counts[v] <= cap || n_open <= 1) break;
        int m = 0;
        for (int i = 0; i < n; i++)
            if (s->veggie[i] == v) x->order[m++] = (scored){x->score[i], i};
        select_smallest(x->order, m, keep);
        for (int j = keep; j < m; j++)
            x->pending[x->order[j].index] = 1;
        x->dropped[v] = 1;
        n_open--;
        run_phase(s, PHASE_REASSIGN, pool);
        rounds++;
    }
    return rounds;
}

vw_status vw_veggie_assign(vw_assignment *a, float *loss, vw_veggie_ctx *x, const vw_gaussians *g, vw_pool *pool,
                           vw_error *err) {
    int n = g->n;
    if (n > x->capacity || n > a->capacity)
        return vw_error_set(err, VW_ERR_ARG, NULL,
                            "veggie assignment of %d Gaussians: room for %d (context), %d (assignment)", n, x->capacity,
                            a->capacity);
    memset(x->dropped, 0, sizeof x->dropped);
    memset(x->counts, 0, sizeof x->counts);
    x->n = a->n = n;
    x->n_rounds = 1;
    x->sum_d2 = x->sum_d = x->sum_col = 0;
    x->n_fit = 0;
    x->loss = *loss = 0.0f;
    if (n <= 0) return VW_OK;
    step_ctx s = {x, g, a->veggie, a->perm, NULL, PHASE_ASSIGN, 0.0f};
    run_phase(&s, PHASE_ASSIGN, pool); /* clears pending */
    if (x->o.dropout == VW_DROPOUT_SINGLE)
        x->n_rounds += dropout_single(&s, pool);
    else if (x->o.dropout == VW_DROPOUT_REPEATED)
        x->n_rounds += dropout_repeated(&s, pool);
    run_phase(&s, PHASE_MEASURE, pool);
    int n_chunks = n_chunks_of(n);
    for (int t = 0; t < n_chunks; t++) {
        x->sum_d2 += x->chunk_sums[t];
        x->sum_d += x->chunk_sums[n_chunks + t];
        x->sum_col += x->chunk_sums[2 * (size_t)n_chunks + t];
        x->n_fit += x->chunk_fit[t];
    }
    x->loss = *loss = (float)(x->o.lambda * sqrt(x->sum_d2) / sqrt((double)n));
    return VW_OK;
}

vw_status vw_veggie_backward(float *d_log_scales, const vw_veggie_ctx *x, const vw_assignment *a, const vw_gaussians *g,
                             vw_pool *pool, vw_error *err) {
    if (g->n != x->n || a->n != x->n)
        return vw_error_set(err, VW_ERR_ARG, NULL,
                            "veggie backward: %d Gaussians, assignment of %d, the last assign had %d", g->n, a->n,
                            x->n);
    double norm = sqrt(x->sum_d2);
    if (x->n <= 0 || !(norm > 0)) return VW_OK;
    step_ctx s = {(vw_veggie_ctx *)x, g, a->veggie, a->perm, d_log_scales, PHASE_GRAD, 0.0f};
    s.grad_scale = (float)(x->o.lambda / (sqrt((double)x->n) * norm));
    vw_pool_run(pool, n_chunks_of(x->n), step_task, &s);
    return VW_OK;
}

/* ---- statistics ---- */

/* Hoare-style quickselect: after it, d[k] is the k-th smallest and d[0..k) <= d[k] <= d(k..n).
 * O(n) on average (the median every logging step need not sort the whole array). */
static void select_kth(float *d, int n, int k) {
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        float pivot = d[lo + (hi - lo) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (d[i] < pivot)
                i++;
            while (d[j] > pivot)
                j--;
            if (i <= j) {
                float t = d[i];
                d[i] = d[j];
                d[j] = t;
                i++;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return;
    }
}

static float median(float *d, int n) {
    select_kth(d, n, n / 2);
    float hi = d[n / 2];
    if (n % 2) return hi;
    float lo = d[0];
    for (int i = 1; i < n / 2; i++)
        if (d[i] > lo) lo = d[i];
    return 0.5f * (lo + hi);
}

void vw_veggie_stats_get(vw_veggie_stats *st, vw_veggie_ctx *x) {
    int n = x->n, V = x->c->n;
    memset(st, 0, sizeof *st);
    st->n_veggies = V;
    if (n <= 0) return;
    int maxc = 0;
    double h = 0;
    for (int v = 0; v < V; v++) {
        st->counts[v] = x->counts[v];
        st->dropped[v] = x->dropped[v];
        st->n_dropped += x->dropped[v];
        if (x->counts[v] > maxc) maxc = x->counts[v];
        if (x->counts[v] > 0) {
            double p = (double)x->counts[v] / n;
            h -= p * log(p);
        }
    }
    st->max_share = (float)maxc / n;
    st->entropy_norm = V > 1 ? (float)(h / log((double)V)) : 0.0f;
    st->mean_d = (float)(x->sum_d / n);
    st->frac_fit = (float)x->n_fit / n;
    memcpy(x->median_work, x->d, (size_t)n * sizeof *x->d);
    st->median_d = median(x->median_work, n);
    st->n_rounds = x->n_rounds;
    st->mean_color_d = (float)(x->sum_col / n);
    st->loss = x->loss;
}

vw_status vw_veggie_assign_once(vw_assignment *a, float *loss, vw_veggie_stats *st, const vw_gaussians *g,
                                const vw_catalog *c, const vw_veggie_options *o, vw_pool *pool, vw_error *err) {
    vw_veggie_ctx *x;
    float l;
    vw_status s = vw_assignment_reserve(a, g->n, err);
    if (s == VW_OK) s = vw_veggie_ctx_new(&x, c, o, g->n, NULL, err);
    if (s != VW_OK) return s;
    s = vw_veggie_assign(a, &l, x, g, pool, err);
    if (s == VW_OK && st) vw_veggie_stats_get(st, x);
    if (s == VW_OK && loss) *loss = l;
    vw_veggie_ctx_free(x);
    return s;
}
