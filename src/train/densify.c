#include "train/densify.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"

void vw_densify_defaults(vw_densify_options *o) {
    o->refine_every = VW_DENSIFY_REFINE_EVERY;
    o->start_step = VW_DENSIFY_START;
    o->stop_step = VW_DENSIFY_STOP;
    o->grad_threshold = VW_DENSIFY_GRAD_THRESHOLD;
    o->size_threshold = VW_DENSIFY_SIZE_THRESHOLD;
    o->n_split = VW_DENSIFY_N_SPLIT;
    o->split_scale_div = VW_DENSIFY_SPLIT_SCALE_DIV;
    o->prune_opacity = VW_DENSIFY_PRUNE_OPACITY;
    o->reset_every = VW_DENSIFY_RESET_EVERY;
    o->reset_opacity = VW_DENSIFY_RESET_OPACITY;
    o->prune_world_scale = VW_DENSIFY_PRUNE_WORLD_SCALE;
    o->prune_screen_size = VW_DENSIFY_PRUNE_SCREEN;
    o->stop_screen_size_at = VW_DENSIFY_STOP_SCREEN;
    o->max_gaussians = VW_DENSIFY_MAX_GAUSSIANS;
}

void vw_densify_state_free(vw_densify_state *st) {
    free(st->grad_sum);
    free(st->vis_count);
    free(st->max_screen);
    memset(st, 0, sizeof *st);
}

vw_status vw_densify_state_reset(vw_densify_state *st, int n, vw_error *err) {
    if (n > st->capacity || !st->grad_sum) { /* never NULL, even for n = 0 */
        int cap = n + n / 4 + 16;
        float *g = realloc(st->grad_sum, (size_t)cap * sizeof *g);
        if (g) st->grad_sum = g;
        int *v = realloc(st->vis_count, (size_t)cap * sizeof *v);
        if (v) st->vis_count = v;
        float *m = realloc(st->max_screen, (size_t)cap * sizeof *m);
        if (m) st->max_screen = m;
        if (!g || !v || !m)
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate densification state for %d", n);
        st->capacity = cap;
    }
    st->n = n;
    memset(st->grad_sum, 0, (size_t)n * sizeof *st->grad_sum);
    memset(st->vis_count, 0, (size_t)n * sizeof *st->vis_count);
    memset(st->max_screen, 0, (size_t)n * sizeof *st->max_screen);
    return VW_OK;
}

vw_status vw_densify_state_init(vw_densify_state *st, int n, vw_error *err) {
    memset(st, 0, sizeof *st);
    return vw_densify_state_reset(st, n, err);
}

void vw_densify_accumulate(vw_densify_state *st, const float *d_mean2d, const int *radii, int width, int height) {
    float sx = 0.5f * (float)width, sy = 0.5f * (float)height;
    float inv_size = 1.0f / (float)(width > height ? width : height);
    for (int i = 0; i < st->n; i++) {
        if (radii[i] <= 0) continue;
        float gx = d_mean2d[2 * i] * sx, gy = d_mean2d[2 * i + 1] * sy;
        st->grad_sum[i] += sqrtf(gx * gx + gy * gy);
        st->vis_count[i]++;
        float r = (float)radii[i] * inv_size;
        if (r > st->max_screen[i]) st->max_screen[i] = r;
    }
}

static float max_log_scale(const vw_gaussians *g, int i) {
    const float *s = vw_log_scales(g) + 3 * (size_t)i;
    float m = s[0] > s[1] ? s[0] : s[1];
    return m > s[2] ? m : s[2];
}

typedef struct candidate {
    float grad;
    int index;
} candidate;

/* Largest gradient first; ties by index, so the order is total and the run reproducible. */
static int by_grad_desc(const void *a, const void *b) {
    const candidate *x = a, *y = b;
    if (x->grad != y->grad) return x->grad > y->grad ? -1 : 1;
    return x->index - y->index;
}

enum { KEEP = 0, PRUNE = 1, CLONE = 2, SPLIT = 3 };

/* Decides prune / clone / split for every Gaussian. */
static vw_status classify(unsigned char *what, vw_densify_report *rep, const vw_gaussians *p,
                          const vw_densify_state *st, const vw_densify_options *o, long step, float extent) {
    int n = p->n, n_keep = 0, n_cand = 0;
    int size_rules = o->reset_every > 0 && step > o->reset_every;
    float log_world_max = o->prune_world_scale > 0 ? logf(o->prune_world_scale * extent) : INFINITY;
    float log_split = logf(o->size_threshold * extent);
    candidate *cand = malloc((size_t)(n > 0 ? n : 1) * sizeof *cand);
    if (!cand) return VW_ERR_NOMEM;
    for (int i = 0; i < n; i++) {
        float opacity = vw_sigmoidf(vw_opacity(p)[i]);
        int prune = o->prune_opacity > 0 && opacity < o->prune_opacity;
        if (size_rules) {
            prune |= max_log_scale(p, i) > log_world_max;
            prune |=
                o->prune_screen_size > 0 && step < o->stop_screen_size_at && st->max_screen[i] > o->prune_screen_size;
        }
        what[i] = prune ? PRUNE : KEEP;
        if (prune) continue;
        n_keep++;
        float avg = st->vis_count[i] > 0 ? st->grad_sum[i] / (float)st->vis_count[i] : 0.0f;
        if (avg > o->grad_threshold) cand[n_cand++] = (candidate){avg, i};
    }
    qsort(cand, (size_t)n_cand, sizeof *cand, by_grad_desc);
    long budget = (long)o->max_gaussians - n_keep;
    for (int c = 0; c < n_cand; c++) {
        int i = cand[c].index, split = max_log_scale(p, i) > log_split;
        int cost = split ? o->n_split - 1 : 1;
        if (cost > budget) {
            rep->n_capped++;
            continue;
        }
        budget -= cost;
        what[i] = split ? SPLIT : CLONE;
        if (split)
            rep->n_split++;
        else
            rep->n_cloned++;
    }
    rep->n_pruned = n - n_keep;
    free(cand);
    return VW_OK;
}

/* One index list: kept originals (clone sources included) in order, then the clones, then
 * n_split samples of every split source. Returns the new count; *n_base = kept originals. */
static int build_index(int *index, int *n_base, const unsigned char *what, int n, int n_split) {
    int k = 0;
    for (int i = 0; i < n; i++)
        if (what[i] == KEEP || what[i] == CLONE) index[k++] = i;
    *n_base = k;
    for (int i = 0; i < n; i++)
        if (what[i] == CLONE) index[k++] = i;
    for (int i = 0; i < n; i++)
        if (what[i] == SPLIT)
            for (int s = 0; s < n_split; s++)
                index[k++] = i;
    return k;
}

/* Floats per Gaussian of group k that a moment block may hold non-zero: all, but of the SH rest
 * only the first rest_live coefficients (adam.h sh_rest_live). */
static size_t moment_width(int k, int rest_live) {
    return k == VW_G_SH_REST ? 3 * (size_t)rest_live : (size_t)vw_group_width[k];
}

/* vw_gaussians_remap for an Adam moment block: the SH-rest coefficients past rest_live are +0 in
 * every row, so only the live ones are copied (the rows they land in hold +0 there already). */
static vw_status remap_moments(vw_gaussians *g, const int *src_index, int n_new, int rest_live, vw_error *err) {
    size_t cw[VW_G_COUNT];
    for (int k = 0; k < VW_G_COUNT; k++)
        cw[k] = moment_width(k, rest_live);
    return vw_gaussians_remap_columns(g, src_index, n_new, cw, err);
}

/* Zeroes rows [from, to) of a moment block (the part that may be non-zero). */
static void zero_rows(vw_gaussians *g, int from, int to, int rest_live) {
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t w = (size_t)vw_group_width[k], cw = moment_width(k, rest_live);
        if (cw == w) {
            memset(g->group[k] + (size_t)from * w, 0, (size_t)(to - from) * w * sizeof(float));
            continue;
        }
        for (int i = from; cw > 0 && i < to; i++)
            memset(g->group[k] + (size_t)i * w, 0, cw * sizeof(float));
    }
}

/* Moves each split sample to a point drawn from its source Gaussian and shrinks it. */
static void place_split_samples(vw_gaussians *p, int from, int to, float scale_div, vw_rng *rng) {
    float log_div = logf(scale_div);
    for (int i = from; i < to; i++) {
        float *mu = vw_means(p) + 3 * (size_t)i, *ls = vw_log_scales(p) + 3 * (size_t)i, R[9], z[3], d[3];
        vw_quat_to_mat3(R, vw_quats(p) + 4 * (size_t)i);
        for (int a = 0; a < 3; a++)
            z[a] = vw_rng_normal(rng) * expf(ls[a]);
        vw_mat3_mul_vec(d, R, z);
        for (int a = 0; a < 3; a++) {
            mu[a] += d[a];
            ls[a] -= log_div;
        }
    }
}

/* Applies what [n] (KEEP / PRUNE / CLONE / SPLIT) to the parameters and both moments; index has
 * room for n * max(n_split, 2) + 1 entries. */
static vw_status apply(vw_densify_report *rep, vw_gaussians *params, vw_adam *adam, const unsigned char *what,
                       int *index, int n_split, float split_scale_div, vw_rng *rng, vw_error *err) {
    int n_base, n_new = build_index(index, &n_base, what, params->n, n_split);
    vw_status s;
    if ((s = vw_gaussians_remap(params, index, n_new, err)) != VW_OK) return s;
    if ((s = remap_moments(&adam->m, index, n_new, adam->sh_rest_live, err)) != VW_OK) return s;
    if ((s = remap_moments(&adam->v, index, n_new, adam->sh_rest_live, err)) != VW_OK) return s;
    zero_rows(&adam->m, n_base, n_new, adam->sh_rest_live);
    zero_rows(&adam->v, n_base, n_new, adam->sh_rest_live);
    place_split_samples(params, n_base + rep->n_cloned, n_new, split_scale_div, rng);
    rep->n_after = n_new;
    return VW_OK;
}

static vw_status refine(vw_densify_report *rep, vw_gaussians *params, vw_adam *adam, vw_densify_state *st,
                        const vw_densify_options *o, long step, float extent, vw_rng *rng, vw_error *err) {
    int n = params->n;
    unsigned char *what = malloc((size_t)(n > 0 ? n : 1));
    int *index = malloc(((size_t)n * (size_t)(o->n_split > 2 ? o->n_split : 2) + 1) * sizeof *index);
    vw_status s;
    if (!what || !index || classify(what, rep, params, st, o, step, extent) != VW_OK)
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate densification lists for %d Gaussians", n);
    else
        s = apply(rep, params, adam, what, index, o->n_split, o->split_scale_div, rng, err);
    free(what);
    free(index);
    return s;
}

vw_status vw_densify_prune(vw_densify_report *rep, vw_gaussians *params, vw_adam *adam, vw_densify_state *st,
                           const unsigned char *prune, vw_error *err) {
    int n = params->n;
    memset(rep, 0, sizeof *rep);
    rep->n_before = rep->n_after = n;
    unsigned char *what = malloc((size_t)(n > 0 ? n : 1));
    int *index = malloc(((size_t)n * 2 + 1) * sizeof *index);
    vw_status s;
    if (!what || !index) {
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate pruning lists for %d Gaussians", n);
    } else {
        for (int i = 0; i < n; i++)
            rep->n_pruned += (what[i] = prune[i] ? PRUNE : KEEP) == PRUNE;
        s = apply(rep, params, adam, what, index, 2, 1.0f, NULL, err);
    }
    free(what);
    free(index);
    return s == VW_OK ? vw_densify_state_reset(st, params->n, err) : s;
}

static void reset_opacity(vw_gaussians *params, vw_adam *adam, float value) {
    float cap = vw_logitf(value);
    float *op = vw_opacity(params);
    for (int i = 0; i < params->n; i++)
        if (op[i] > cap) op[i] = cap;
    memset(vw_opacity(&adam->m), 0, (size_t)params->n * sizeof(float));
    memset(vw_opacity(&adam->v), 0, (size_t)params->n * sizeof(float));
}

vw_status vw_densify_step(vw_densify_report *rep, vw_gaussians *params, vw_adam *adam, vw_densify_state *st,
                          const vw_densify_options *o, long step, float extent, vw_rng *rng, vw_error *err) {
    memset(rep, 0, sizeof *rep);
    rep->n_before = rep->n_after = params->n;
    int in_range = o->stop_step > 0 && step > o->start_step && step <= o->stop_step;
    int do_refine = in_range && step % o->refine_every == 0;
    /* 3DGS resets only while refinement goes on (iteration < densify_until_iter): a reset at the
     * last refinement step would have no refinement after it to prune what stays transparent, and
     * costs the rest of the run its recovery (the lego's 15000-step reset fell to 24.4 dB). */
    int do_reset = o->reset_every > 0 && o->stop_step > 0 && step < o->stop_step && step % o->reset_every == 0;
    if (do_refine) {
        vw_status s = refine(rep, params, adam, st, o, step, extent, rng, err);
        if (s != VW_OK) return s;
        rep->refined = 1;
    }
    if (do_reset) {
        reset_opacity(params, adam, o->reset_opacity);
        rep->reset = 1;
    }
    if (do_refine || do_reset) return vw_densify_state_reset(st, params->n, err);
    return VW_OK;
}
