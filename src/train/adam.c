#include "train/adam.h"

#include <math.h>
#include <string.h>

#include "core/simd.h" /* VW_SIMD_CLONES: the update's AVX2 clone (no FMA: the same bits) */

#define GAUSSIANS_PER_TASK                                                                                             \
    2048 /* the fox's 28k make 14 tasks, so two threads end within a small task of each other; each still streams ~1.9 \
            MB */

vw_status vw_adam_init(vw_adam *a, int n, int capacity, float beta1, float beta2, float eps, vw_error *err) {
    a->t = 0;
    a->sh_rest_live = 0;
    a->beta1 = beta1 > 0 ? beta1 : VW_ADAM_BETA1;
    a->beta2 = beta2 > 0 ? beta2 : VW_ADAM_BETA2;
    a->eps = eps > 0 ? eps : VW_ADAM_EPS;
    vw_status s = vw_gaussians_init(&a->m, n, capacity, err);
    if (s != VW_OK) return s;
    s = vw_gaussians_init(&a->v, n, capacity, err);
    if (s != VW_OK) vw_gaussians_free(&a->m);
    return s;
}

void vw_adam_free(vw_adam *a) {
    vw_gaussians_free(&a->m);
    vw_gaussians_free(&a->v);
}

typedef struct step_ctx {
    vw_gaussians *p;
    vw_adam *a;
    const vw_gaussians *g;
    vw_gaussians *consume;       /* g itself, to zero what was read (vw_adam_step_consume), or NULL */
    float step_size[VW_G_COUNT]; /* lr / (1 - b1^t) */
    float inv_sqrt_bc2;          /* 1 / sqrt(1 - b2^t) */
    int rest_floats;             /* SH-rest floats updated per Gaussian (a prefix of its 45) */
} step_ctx;

/* The update of floats [j0, j1) of one group; with `consume` also g[j] = +0 in the same pass,
 * while the gradient is in cache (only then is g written). The flag is a constant at each call
 * below, so each call inlines to its own loop. CMakeLists.txt builds this file with
 * -fno-math-errno: v >= 0 here and sqrt is correctly rounded either way, but with errno the loop
 * stayed scalar (27 instructions a float); now it vectorises, with an AVX2 clone. */
static inline void update_range(float *restrict x, float *restrict m, float *restrict v, float *restrict g, size_t j0,
                                size_t j1, float b1, float b2, float eps, float ss, float ib, int consume) {
    for (size_t j = j0; j < j1; j++) {
        float gj = g[j];
        m[j] = b1 * m[j] + (1 - b1) * gj;
        v[j] = b2 * v[j] + (1 - b2) * gj * gj;
        x[j] -= ss * m[j] / (sqrtf(v[j]) * ib + eps);
        if (consume) g[j] = 0;
    }
}

/* Floats [j0, j1) of one group, consuming the gradient or not (the plain step never writes the
 * const gradient it was given). */
static inline void update(const step_ctx *c, float *x, float *m, float *v, int k, size_t j0, size_t j1, float b1,
                          float b2, float eps, float ss, float ib) {
    if (c->consume)
        update_range(x, m, v, c->consume->group[k], j0, j1, b1, b2, eps, ss, ib, 1);
    else
        update_range(x, m, v, (float *)c->g->group[k], j0, j1, b1, b2, eps, ss, ib, 0);
}

VW_SIMD_CLONES static void step_task(void *p, int task, int thread) {
    const step_ctx *c = p;
    int i0 = task * GAUSSIANS_PER_TASK;
    int i1 = i0 + GAUSSIANS_PER_TASK < c->p->n ? i0 + GAUSSIANS_PER_TASK : c->p->n;
    float b1 = c->a->beta1, b2 = c->a->beta2, eps = c->a->eps;
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t w = (size_t)vw_group_width[k];
        if (c->step_size[k] == 0) { /* frozen: no update, but a consumed gradient is still zeroed */
            size_t read = k == VW_G_SH_REST ? (size_t)c->rest_floats : w;
            for (int i = i0; c->consume && read > 0 && i < i1; i++)
                memset(c->consume->group[k] + (size_t)i * w, 0, read * sizeof(float));
            continue;
        }
        float *x = c->p->group[k], *m = c->a->m.group[k], *v = c->a->v.group[k];
        float ss = c->step_size[k], ib = c->inv_sqrt_bc2;
        if (k != VW_G_SH_REST || (size_t)c->rest_floats == w) {
            update(c, x, m, v, k, (size_t)i0 * w, (size_t)i1 * w, b1, b2, eps, ss, ib);
        } else if (c->rest_floats > 0) {
            for (int i = i0; i < i1; i++)
                update(c, x, m, v, k, (size_t)i * w, (size_t)i * w + (size_t)c->rest_floats, b1, b2, eps, ss, ib);
        }
    }
}

static void adam_step(vw_gaussians *params, vw_adam *a, const vw_gaussians *grad, vw_gaussians *consume,
                      const float lr[VW_G_COUNT], int sh_rest_coeffs, vw_pool *pool) {
    a->t++;
    if (sh_rest_coeffs < 0) sh_rest_coeffs = 0;
    if (sh_rest_coeffs > VW_SH_REST_COEFFS) sh_rest_coeffs = VW_SH_REST_COEFFS;
    if (sh_rest_coeffs > a->sh_rest_live) a->sh_rest_live = sh_rest_coeffs;
    step_ctx c = {.p = params, .a = a, .g = grad, .consume = consume, .rest_floats = 3 * sh_rest_coeffs};
    double bc1 = 1.0 - pow((double)a->beta1, (double)a->t), bc2 = 1.0 - pow((double)a->beta2, (double)a->t);
    for (int k = 0; k < VW_G_COUNT; k++)
        c.step_size[k] = (float)(lr[k] / bc1);
    c.inv_sqrt_bc2 = (float)(1.0 / sqrt(bc2));
    int tasks = (params->n + GAUSSIANS_PER_TASK - 1) / GAUSSIANS_PER_TASK;
    vw_pool_run(pool, tasks, step_task, &c);
}

void vw_adam_step(vw_gaussians *params, vw_adam *a, const vw_gaussians *grad, const float lr[VW_G_COUNT],
                  int sh_rest_coeffs, vw_pool *pool) {
    adam_step(params, a, grad, NULL, lr, sh_rest_coeffs, pool);
}

void vw_adam_step_consume(vw_gaussians *params, vw_adam *a, vw_gaussians *grad, const float lr[VW_G_COUNT],
                          int sh_rest_coeffs, vw_pool *pool) {
    adam_step(params, a, grad, grad, lr, sh_rest_coeffs, pool);
}

float vw_means_lr(float init, float final, float extent, long step, long max_steps) {
    double f = max_steps > 0 ? (double)step / (double)max_steps : 1.0;
    if (f < 0) f = 0;
    if (f > 1) f = 1;
    return (float)((double)extent * exp(log((double)init) * (1 - f) + log((double) final) * f));
}
