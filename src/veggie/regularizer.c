/* regularizer.c: vegetable assignment with dropout, the veggie loss and its gradient. */
#include "veggie/regularizer.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

static float dist2(const float a[3], const float b[3]) {
    float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}

float vw_veggie_distance(int *perm, const float r[3], const float extents[3]) {
    float table[VW_VEGGIE_N_PERMS][3];
    perm_ratios(table, extents);
    int best_p = 0;
    float best = INFINITY;
    for (int p = 0; p < VW_VEGGIE_N_PERMS; p++) {
        float d = dist2(r, table[p]);
        if (d < best) {
            best = d;
            best_p = p;
        }
    }
    if (perm) *perm = best_p;
    return sqrtf(best);
}

/* ---- the per-step work, split in chunks ---- */

typedef enum phase { PHASE_ASSIGN, PHASE_REASSIGN, PHASE_MEASURE, PHASE_GRAD } phase;

typedef struct step_ctx {
    const vw_gaussians *g;
    const vw_catalog *c;
    const vw_veggie_options *o;
    const float (*table)[VW_VEGGIE_N_PERMS][3]; /* [n_veggies][6][3] */
    const uint8_t *dropped;                     /* [n_veggies] */
    int16_t *veggie;
    uint8_t *perm;
    float *d_log_scales;
    float *d_out;     /* [n] shape D per Gaussian, or NULL */
    float *score;     /* [n] assignment score (D, plus colour term) of the current choice */
    uint8_t *pending; /* [n] 1: to be reassigned in the next PHASE_REASSIGN */
    int *counts;      /* [n_chunks][n_veggies] */
    double *sum_d2;   /* [n_chunks] */
    double *sum_d;    /* [n_chunks] */
    double *sum_col;  /* [n_chunks] */
    int *n_fit;       /* [n_chunks] */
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
static void assign_one(step_ctx *x, int i) {
    float r[3], col[3] = {0, 0, 0};
    gaussian_ratios(r, vw_log_scales(x->g) + 3 * (size_t)i);
    float cw = x->o->color_weight;
    if (cw > 0) base_color(col, vw_sh_dc(x->g) + 3 * (size_t)i);
    int best_v = -1, best_p = 0;
    float best = INFINITY;
    for (int v = 0; v < x->c->n; v++) {
        if (x->dropped[v]) continue;
        if (best_v < 0) best_v = v; /* a fallback when every distance is NaN */
        float dv = INFINITY;
        int pv = 0;
        for (int p = 0; p < VW_VEGGIE_N_PERMS; p++) {
            float d = dist2(r, x->table[v][p]);
            if (d < dv) {
                dv = d;
                pv = p;
            }
        }
        float total = sqrtf(dv);
        if (cw > 0) total += cw * sqrtf(dist2(col, x->c->items[v].mean_color));
        if (total < best) {
            best = total;
            best_v = v;
            best_p = pv;
        }
    }
    x->veggie[i] = (int16_t)best_v;
    x->perm[i] = (uint8_t)best_p;
    x->score[i] = best;
}

static void step_task(void *ctx, int task, int thread) {
    (void)thread;
    step_ctx *x = ctx;
    int n = x->g->n, V = x->c->n;
    int lo = task * VW_VEGGIE_CHUNK, hi = lo + VW_VEGGIE_CHUNK < n ? lo + VW_VEGGIE_CHUNK : n;
    int *counts = x->counts + (size_t)task * V;
    if (x->ph == PHASE_ASSIGN || x->ph == PHASE_REASSIGN) {
        memset(counts, 0, (size_t)V * sizeof *counts);
        for (int i = lo; i < hi; i++) {
            if (x->ph == PHASE_ASSIGN || x->pending[i]) {
                assign_one(x, i);
                x->pending[i] = 0;
            }
            counts[x->veggie[i]]++;
        }
        return;
    }
    const float *ls = vw_log_scales(x->g);
    double s2 = 0, s1 = 0, sc = 0;
    int fit = 0;
    for (int i = lo; i < hi; i++) {
        float r[3];
        gaussian_ratios(r, ls + 3 * (size_t)i);
        const float *t = x->table[x->veggie[i]][x->perm[i]];
        float d0 = r[0] - t[0], d1 = r[1] - t[1], d2 = r[2] - t[2];
        if (x->ph == PHASE_MEASURE) {
            float dd = d0 * d0 + d1 * d1 + d2 * d2, d = sqrtf(dd);
            s2 += dd;
            s1 += d;
            fit += d <= x->o->tolerance;
            if (x->d_out) x->d_out[i] = d;
            float col[3];
            base_color(col, vw_sh_dc(x->g) + 3 * (size_t)i);
            sc += sqrtf(dist2(col, x->c->items[x->veggie[i]].mean_color));
        } else {
            /* dL/d(diff) = grad_scale * diff; diff_k = R_k - T_k, dR_k/dlog as in the header. */
            float c = x->grad_scale, g0 = c * d0 * r[0], g1 = c * d1 * r[1], g2 = c * d2 * r[2];
            float *dl = x->d_log_scales + 3 * (size_t)i;
            dl[0] += g0 + g1;
            dl[1] += -g0 + g2;
            dl[2] += -g1 - g2;
        }
    }
    if (x->ph == PHASE_MEASURE) {
        x->sum_d2[task] = s2;
        x->sum_d[task] = s1;
        x->sum_col[task] = sc;
        x->n_fit[task] = fit;
    }
}

static void run_phase(step_ctx *x, phase ph, int n_chunks, vw_pool *pool, int *total_counts) {
    x->ph = ph;
    vw_pool_run(pool, n_chunks, step_task, x);
    if (!total_counts) return;
    int V = x->c->n;
    memset(total_counts, 0, (size_t)V * sizeof *total_counts);
    for (int t = 0; t < n_chunks; t++)
        for (int v = 0; v < V; v++)
            total_counts[v] += x->counts[(size_t)t * V + v];
}

static int most_used(const int *counts, const uint8_t *dropped, int V) {
    int best = -1;
    for (int v = 0; v < V; v++)
        if (!dropped[v] && (best < 0 || counts[v] > counts[best])) best = v;
    return best;
}

typedef struct scored {
    float score;
    int index;
} scored;

static int cmp_scored(const void *a, const void *b) {
    const scored *x = a, *y = b;
    if (x->score != y->score) return x->score < y->score ? -1 : 1;
    return (x->index > y->index) - (x->index < y->index);
}

/* SINGLE: every vegetable over the cap is dropped for all Gaussians, one reassignment. */
static int dropout_single(step_ctx *x, uint8_t *dropped, int *counts, int n_chunks, vw_pool *pool) {
    int V = x->c->n, n = x->g->n, n_allowed = V, any = 0;
    double cap = (double)x->o->rho * n;
    for (int v = 0; v < V; v++)
        if (counts[v] > cap && n_allowed > 1) {
            dropped[v] = 1;
            n_allowed--;
            any = 1;
        }
    if (!any) return 0;
    for (int i = 0; i < n; i++)
        x->pending[i] = dropped[x->veggie[i]];
    run_phase(x, PHASE_REASSIGN, n_chunks, pool, counts);
    return 1;
}

/* REPEATED: while the most used open vegetable exceeds the cap, it keeps its floor(rho N)
 * best-fitting Gaussians (lowest score, ties by index), is closed (dropped for everyone else) and
 * the rest fall to their next open choice. Closes at most V - 1 vegetables. */
static int dropout_repeated(step_ctx *x, uint8_t *closed, int *counts, int n_chunks, vw_pool *pool, scored *buf) {
    int V = x->c->n, n = x->g->n, n_open = V, rounds = 0;
    double cap = (double)x->o->rho * n;
    int keep = (int)floor(cap);
    for (;;) {
        int v = most_used(counts, closed, V);
        if (v < 0 || counts[v] <= cap || n_open <= 1) break;
        int m = 0;
        for (int i = 0; i < n; i++)
            if (x->veggie[i] == v) buf[m++] = (scored){x->score[i], i};
        qsort(buf, (size_t)m, sizeof *buf, cmp_scored);
        for (int j = keep; j < m; j++)
            x->pending[buf[j].index] = 1;
        closed[v] = 1;
        n_open--;
        run_phase(x, PHASE_REASSIGN, n_chunks, pool, counts);
        rounds++;
    }
    return rounds;
}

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

static void fill_stats(vw_veggie_stats *st, const int *counts, const uint8_t *dropped, float *d, int n, int V,
                       double sum_d, int n_fit) {
    st->n_veggies = V;
    int maxc = 0;
    double h = 0;
    st->n_dropped = 0;
    for (int v = 0; v < V; v++) {
        st->counts[v] = counts[v];
        st->dropped[v] = dropped[v];
        st->n_dropped += dropped[v];
        if (counts[v] > maxc) maxc = counts[v];
        if (counts[v] > 0) {
            double p = (double)counts[v] / n;
            h -= p * log(p);
        }
    }
    st->max_share = (float)maxc / n;
    st->entropy_norm = V > 1 ? (float)(h / log((double)V)) : 0.0f;
    st->mean_d = (float)(sum_d / n);
    st->frac_fit = (float)n_fit / n;
    st->median_d = median(d, n);
}

float vw_veggie_step(float *d_log_scales, int16_t *veggie, uint8_t *perm, vw_veggie_stats *stats, const vw_gaussians *g,
                     const vw_catalog *c, const vw_veggie_options *o, vw_pool *pool) {
    assert(c->n >= 1 && c->n <= VW_CATALOG_MAX);
    int n = g->n, V = c->n;
    if (stats) memset(stats, 0, sizeof *stats);
    if (stats) stats->n_veggies = V;
    if (n <= 0) return 0.0f;
    int n_chunks = (n + VW_VEGGIE_CHUNK - 1) / VW_VEGGIE_CHUNK;
    float(*table)[VW_VEGGIE_N_PERMS][3] = malloc((size_t)V * sizeof *table);
    int *chunk_counts = malloc((size_t)n_chunks * V * sizeof *chunk_counts);
    double *sums = malloc((size_t)n_chunks * 3 * sizeof *sums);
    int *n_fit = malloc((size_t)n_chunks * sizeof *n_fit);
    float *d = stats ? malloc((size_t)n * sizeof *d) : NULL;
    float *score = malloc((size_t)n * sizeof *score);
    uint8_t *pending = calloc((size_t)n, 1);
    scored *buf = o->dropout == VW_DROPOUT_REPEATED ? malloc((size_t)n * sizeof *buf) : NULL;
    float loss = NAN;
    if (!table || !chunk_counts || !sums || !n_fit || (stats && !d) || !score || !pending ||
        (o->dropout == VW_DROPOUT_REPEATED && !buf))
        goto done;
    for (int v = 0; v < V; v++)
        perm_ratios(table[v], c->items[v].extents);
    uint8_t dropped[VW_CATALOG_MAX] = {0};
    int counts[VW_CATALOG_MAX];
    step_ctx x = {g,
                  c,
                  o,
                  (const float(*)[VW_VEGGIE_N_PERMS][3])table,
                  dropped,
                  veggie,
                  perm,
                  d_log_scales,
                  d,
                  score,
                  pending,
                  chunk_counts,
                  sums,
                  sums + n_chunks,
                  sums + 2 * (size_t)n_chunks,
                  n_fit,
                  PHASE_ASSIGN,
                  0.0f};
    run_phase(&x, PHASE_ASSIGN, n_chunks, pool, counts);
    int rounds = 0;
    if (o->dropout == VW_DROPOUT_SINGLE)
        rounds = dropout_single(&x, dropped, counts, n_chunks, pool);
    else if (o->dropout == VW_DROPOUT_REPEATED)
        rounds = dropout_repeated(&x, dropped, counts, n_chunks, pool, buf);
    run_phase(&x, PHASE_MEASURE, n_chunks, pool, NULL);
    double s2 = 0, s1 = 0, sc = 0;
    int fit = 0;
    for (int t = 0; t < n_chunks; t++) {
        s2 += sums[t];
        s1 += sums[n_chunks + t];
        sc += sums[2 * (size_t)n_chunks + t];
        fit += n_fit[t];
    }
    double norm = sqrt(s2);
    loss = (float)(o->lambda * norm / sqrt((double)n));
    if (d_log_scales && norm > 0) {
        x.grad_scale = (float)(o->lambda / (sqrt((double)n) * norm));
        run_phase(&x, PHASE_GRAD, n_chunks, pool, NULL);
    }
    if (stats) {
        fill_stats(stats, counts, dropped, d, n, V, s1, fit);
        stats->n_rounds = 1 + rounds;
        stats->mean_color_d = (float)(sc / n);
        stats->loss = loss;
    }
done:
    free(table);
    free(chunk_counts);
    free(sums);
    free(n_fit);
    free(d);
    free(score);
    free(pending);
    free(buf);
    return loss;
}
