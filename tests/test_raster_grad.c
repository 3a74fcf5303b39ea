/* Finite-difference checks of the rasterizer's backward, each part alone and the whole:
 *   - SH colour backward against central differences of the double SH (vw__sh_color_d);
 *   - projection backward against the double EWA projection (vw__project_d), mean2d and conic
 *     losses apart, including the near plane and the guard-band clamp;
 *   - compositing backward against the double per-pixel compositing over the tape's 2D splats;
 *   - the whole rasterizer against the double reference renderer, per parameter group;
 *   - determinism: 1 and 2 threads give the same bits.
 * The loss is sum(w * rgb) + sum(u * alpha) (or its per-part analogue) with random weights.
 *
 * Compositing has discontinuities (the 1/255 skip, the T < 1e-4 stop, tile rects): an entry whose
 * differences at steps h and h/2 disagree crossed one and is skipped (and counted; at most 10% may
 * be). The rest must match: |analytic - fd| <= rtol |fd| + atol * (largest |fd| of the group),
 * tight enough to catch a wrong sign or a missing term. */
#include <stdlib.h>
#include <string.h>

#include "core/pool.h"
#include "raster_scenes.h"
#include "splat/raster.h"
#include "splat/raster_composite.h"
#include "splat/raster_tape.h"
#include "vw_test.h"

/* ---- the checker ---- */

typedef struct fd_target {
    void *ctx;
    int n;
    double (*get)(void *ctx, int i);
    double (*set)(void *ctx, int i, double v); /* returns the value actually stored */
    double (*loss)(void *ctx);
} fd_target;

static double fd_at(const fd_target *t, int i, double x0, double h) {
    double xp = t->set(t->ctx, i, x0 + h);
    double lp = t->loss(t->ctx);
    double xm = t->set(t->ctx, i, x0 - h);
    double lm = t->loss(t->ctx);
    t->set(t->ctx, i, x0);
    return (lp - lm) / (xp - xm);
}

/* Compares analytic[0..n) with central differences; returns the failures. */
static int fd_check(const char *name, const fd_target *t, const double *analytic, double h, double rtol, double atol) {
    double *fd = malloc((size_t)t->n * sizeof(double));
    unsigned char *ok = malloc((size_t)t->n);
    if (!fd || !ok) {
        free(fd), free(ok);
        vw_test_fail(__FILE__, __LINE__, "out of memory");
        return 1;
    }
    int skipped = 0;
    double scale = 0;
    for (int i = 0; i < t->n; i++) {
        double x0 = t->get(t->ctx, i);
        double f1 = fd_at(t, i, x0, h), f2 = fd_at(t, i, x0, 0.5 * h);
        ok[i] = fabs(f1 - f2) <= 1e-3 * (fabs(f1) + fabs(f2)) + 1e-9;
        fd[i] = f2;
        if (ok[i])
            scale = fmax(scale, fabs(f2));
        else
            skipped++;
    }
    int failed = 0, worst = -1;
    double worst_ratio = 0;
    for (int i = 0; i < t->n; i++) {
        if (!ok[i]) continue;
        double tol = rtol * fabs(fd[i]) + atol * scale + 1e-12;
        double ratio = fabs(analytic[i] - fd[i]) / tol;
        if (ratio > 1) failed++;
        if (ratio > worst_ratio) worst_ratio = ratio, worst = i;
    }
    printf("  %-28s %5d entries, %3d skipped (discontinuity), scale %.3g, worst #%d: analytic %.6g fd %.6g "
           "(%.2f of tolerance)%s\n",
           name, t->n, skipped, scale, worst, worst >= 0 ? analytic[worst] : 0.0, worst >= 0 ? fd[worst] : 0.0,
           worst_ratio, failed ? "  FAIL" : "");
    if (failed)
        vw_test_fail(__FILE__, __LINE__, "%s: %d of %d entries off", name, failed, t->n);
    else
        vw_test_passed_checks++;
    if (skipped > t->n / 10) vw_test_fail(__FILE__, __LINE__, "%s: %d of %d entries skipped", name, skipped, t->n);
    if (!(scale > 0)) vw_test_fail(__FILE__, __LINE__, "%s: all gradients are zero", name);
    free(fd), free(ok);
    return failed;
}

/* ---- SH ---- */

typedef struct sh_ctx {
    int degree;
    double p[3 + 45 + 3]; /* dc, rest, dir */
    double w[3];
} sh_ctx;

static double sh_get(void *c, int i) {
    return ((sh_ctx *)c)->p[i];
}
static double sh_set(void *c, int i, double v) {
    return ((sh_ctx *)c)->p[i] = v;
}
static double sh_loss(void *c) {
    sh_ctx *s = c;
    double rgb[3];
    vw__sh_color_d(rgb, s->degree, s->p + 48, s->p, s->p + 3);
    return s->w[0] * rgb[0] + s->w[1] * rgb[1] + s->w[2] * rgb[2];
}

static void test_sh_backward(void) {
    scene_rng r = {11};
    for (int trial = 0; trial < 8; trial++) {
        sh_ctx s;
        s.degree = trial % 4;
        for (int i = 0; i < 51; i++)
            s.p[i] = 0.4 * rng_normal(&r);
        s.p[48] = rng_normal(&r), s.p[49] = rng_normal(&r), s.p[50] = rng_normal(&r) + 2;
        if (trial >= 4) s.p[1] = -6; /* channel 1 clamped at 0 */
        for (int c = 0; c < 3; c++)
            s.w[c] = rng_range(&r, -1, 1);
        float f[51], d_f[51] = {0}, w[3] = {(float)s.w[0], (float)s.w[1], (float)s.w[2]}, rgb[3];
        for (int i = 0; i < 51; i++)
            f[i] = (float)s.p[i];
        uint8_t clamped;
        vw__sh_color(rgb, &clamped, s.degree, f + 48, f, f + 3);
        VW_CHECK(trial >= 4 ? (clamped & 2) != 0 : clamped == 0);
        vw__sh_color_backward(d_f, d_f + 3, d_f + 48, w, clamped, s.degree, f + 48, f + 3);
        double a[51];
        for (int i = 0; i < 51; i++)
            a[i] = d_f[i];
        /* Coefficients beyond the degree get exactly nothing. */
        int nb = (s.degree + 1) * (s.degree + 1);
        for (int i = 3 + 3 * (nb - 1); i < 48; i++)
            VW_CHECK(d_f[i] == 0.0f);
        fd_target t = {&s, 51, sh_get, sh_set, sh_loss};
        char name[64];
        snprintf(name, sizeof name, "sh degree %d%s", s.degree, trial >= 4 ? " clamped" : "");
        fd_check(name, &t, a, 1e-5, 1e-4, 1e-5);
    }
}

/* ---- projection ---- */

typedef struct proj_ctx {
    vw_camera cam;
    double p[10]; /* mean, log_scale, quat */
    double w[5];  /* weights of mean2d x y, conic a b c */
} proj_ctx;

static double proj_get(void *c, int i) {
    return ((proj_ctx *)c)->p[i];
}
static double proj_set(void *c, int i, double v) {
    return ((proj_ctx *)c)->p[i] = v;
}
static double proj_loss(void *c) {
    proj_ctx *s = c;
    vw__proj_d pr;
    if (!vw__project_d(&pr, s->p, s->p + 3, s->p + 6, &s->cam)) return NAN;
    return s->w[0] * pr.mean2d[0] + s->w[1] * pr.mean2d[1] + s->w[2] * pr.conic[0] + s->w[3] * pr.conic[1] +
           s->w[4] * pr.conic[2];
}

static void check_projection(const char *what, proj_ctx *s, scene_rng *r) {
    vw__cam cf;
    vw__cam_from_camera(&cf, &s->cam);
    float f[10];
    for (int i = 0; i < 10; i++)
        f[i] = (float)s->p[i];
    for (int i = 0; i < 10; i++)
        s->p[i] = f[i]; /* the FD starts where the float code is */
    vw__proj pr;
    VW_REQUIRE(vw__project(&pr, f, f + 3, f + 6, &cf));
    for (int part = 0; part < 2; part++) {
        for (int k = 0; k < 5; k++)
            s->w[k] = 0;
        /* conics are ~1/cov: scale their weights so that both losses are of order one */
        if (part == 0)
            s->w[0] = rng_range(r, -1, 1), s->w[1] = rng_range(r, -1, 1);
        else
            for (int k = 2; k < 5; k++)
                s->w[k] = rng_range(r, -1, 1) / fmax(fabs(pr.conic[0]), fabs(pr.conic[2]));
        float d[10] = {0};
        float dm2[2] = {(float)s->w[0], (float)s->w[1]}, dcon[3] = {(float)s->w[2], (float)s->w[3], (float)s->w[4]};
        vw__project_backward(d, d + 3, d + 6, dm2, dcon, f, f + 3, f + 6, &cf);
        double a[10];
        for (int i = 0; i < 10; i++)
            a[i] = d[i];
        fd_target t = {s, 10, proj_get, proj_set, proj_loss};
        char name[80];
        snprintf(name, sizeof name, "projection %s (%s)", what, part == 0 ? "mean2d" : "conic");
        fd_check(name, &t, a, 1e-5, 2e-3, 2e-4);
    }
}

static void test_projection_backward(void) {
    scene_rng r = {21};
    proj_ctx s;
    scene_camera(&s.cam, &r, 80, 60);
    for (int trial = 0; trial < 12; trial++) {
        double z = rng_range(&r, 1.5, 6);
        double u = rng_range(&r, -0.5, 0.5) * 40 / s.cam.fx, v = rng_range(&r, -0.5, 0.5) * 30 / s.cam.fy;
        const char *what = "plain";
        if (trial % 4 == 1) z = rng_range(&r, 0.02, 0.05), what = "near plane";
        if (trial % 4 == 2) u = 1.6 * (s.cam.width - s.cam.cx) / s.cam.fx, what = "x clamped";
        if (trial % 4 == 3) v = -1.6 * s.cam.cy / s.cam.fy, what = "y clamped";
        double pc[3] = {u * z, v * z, z};
        float m[3];
        scene_cam_to_world(m, &s.cam, pc);
        for (int k = 0; k < 3; k++)
            s.p[k] = m[k], s.p[3 + k] = rng_range(&r, log(0.03), log(0.5));
        for (int k = 0; k < 4; k++)
            s.p[6 + k] = rng_normal(&r);
        check_projection(what, &s, &r);
    }
}

/* ---- a rendered scene shared by the compositing and whole-rasterizer checks ---- */

typedef struct fixture {
    vw_camera cam;
    vw_gaussians g;
    vw_raster_settings s;
    vw_raster *raster; /* the CPU backend on the caller's thread */
    vw_raster_tape *tape;
    vw_raster_out out;
    float *w, *u; /* loss weights [h][w][3], [h][w] */
} fixture;

static int fixture_init(fixture *f, uint64_t seed, int n, int width, int height, int degree) {
    scene_rng r = {seed};
    scene_camera(&f->cam, &r, width, height);
    vw_error err;
    if (vw_gaussians_init(&f->g, n, n, &err) != VW_OK) return 0;
    scene_fill(&f->g, &r, &f->cam, SCENE_PLAIN, 3.0);
    /* bigger splats (several pixels) and one that is huge and off to the side (clamped Jacobian) */
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            vw_log_scales(&f->g)[3 * i + k] += 0.6f;
    double pc[3] = {1.5 * (width - f->cam.cx) / f->cam.fx * 3.0, 0.1, 3.0};
    scene_cam_to_world(vw_means(&f->g), &f->cam, pc);
    for (int k = 0; k < 3; k++)
        vw_log_scales(&f->g)[k] = logf(1.2f);
    f->s = (vw_raster_settings){degree, {0.3f, 0.6f, 0.1f}, 0, 0};
    f->raster = scene_raster(VW_RASTER_CPU, NULL);
    f->tape = f->raster ? vw_raster_tape_new(f->raster) : NULL;
    size_t px = (size_t)width * height;
    f->w = malloc(3 * px * sizeof(float));
    f->u = malloc(px * sizeof(float));
    if (!f->tape || !f->w || !f->u) return 0;
    for (size_t i = 0; i < 3 * px; i++)
        f->w[i] = (float)rng_range(&r, -1, 1);
    for (size_t i = 0; i < px; i++)
        f->u[i] = (float)rng_range(&r, -1, 1);
    return vw_raster_forward(f->raster, &f->out, f->tape, &f->g, &f->cam, &f->s, &err) == VW_OK;
}

static void fixture_free(fixture *f) {
    vw_raster_tape_free(f->tape);
    vw_raster_free(f->raster);
    vw_gaussians_free(&f->g);
    free(f->w), free(f->u);
}

/* ---- compositing ---- */

typedef struct comp_ctx {
    const fixture *f;
    double *mean2d, *conic, *opacity, *color, *depth; /* [n][..] */
    int *ids;                                         /* visible, front to back */
    int n_ids;
    int *param_g; /* parameter p belongs to Gaussian param_g[p], field param_k[p] of 9 */
    int *param_k;
} comp_ctx;

static double *comp_field(comp_ctx *c, int p) {
    int g = c->param_g[p], k = c->param_k[p];
    if (k < 2) return c->mean2d + 2 * g + k;
    if (k < 5) return c->conic + 3 * g + (k - 2);
    if (k == 5) return c->opacity + g;
    return c->color + 3 * g + (k - 6);
}
static double comp_get(void *c, int p) {
    return *comp_field(c, p);
}
static double comp_set(void *c, int p, double v) {
    return *comp_field(c, p) = v;
}
static double comp_loss(void *p) {
    comp_ctx *c = p;
    const fixture *f = c->f;
    vw__splats_d s = {c->mean2d, c->conic, c->opacity, c->color, c->depth, f->tape->rect};
    double L = 0;
    for (int y = 0; y < f->cam.height; y++)
        for (int x = 0; x < f->cam.width; x++) {
            size_t o = (size_t)y * f->cam.width + x;
            double rgb[3], a, d;
            vw__composite_pixel_d(rgb, &a, &d, NULL, &s, c->ids, c->n_ids, x, y, f->s.background);
            L += f->w[3 * o] * rgb[0] + f->w[3 * o + 1] * rgb[1] + f->w[3 * o + 2] * rgb[2] + f->u[o] * a;
        }
    return L;
}

static void test_compositing_backward(void) {
    fixture f;
    VW_REQUIRE(fixture_init(&f, 31, 24, 40, 36, 2));
    const vw_raster_tape *t = f.tape;
    int n = f.g.n;
    comp_ctx c;
    memset(&c, 0, sizeof c);
    c.f = &f;
    c.mean2d = calloc((size_t)n * 12, sizeof(double));
    c.ids = malloc((size_t)n * sizeof(int));
    c.param_g = malloc((size_t)n * 9 * sizeof(int));
    c.param_k = malloc((size_t)n * 9 * sizeof(int));
    float *d2d = malloc((size_t)n * VW__P_COUNT * sizeof(float));
    double *a = malloc((size_t)n * 9 * sizeof(double));
    VW_REQUIRE(c.mean2d && c.ids && c.param_g && c.param_k && d2d && a);
    c.conic = c.mean2d + 2 * n, c.opacity = c.conic + 3 * n, c.color = c.opacity + n, c.depth = c.color + 3 * n;
    for (int i = 0; i < n; i++) {
        const vw__splat *sp = t->splat + i;
        c.mean2d[2 * i] = sp->mx, c.mean2d[2 * i + 1] = sp->my;
        c.conic[3 * i] = sp->ca, c.conic[3 * i + 1] = sp->cb, c.conic[3 * i + 2] = sp->cc;
        c.color[3 * i] = sp->r, c.color[3 * i + 1] = sp->g, c.color[3 * i + 2] = sp->b;
        c.opacity[i] = sp->opacity, c.depth[i] = sp->depth;
    }
    c.n_ids = t->n_visible;
    memcpy(c.ids, t->order, (size_t)t->n_visible * sizeof(int));
    vw__raster_backward_2d(d2d, f.w, f.u, t, NULL);
    int np = 0;
    for (int v = 0; v < t->n_visible; v++)
        for (int k = 0; k < 9; k++) {
            int g = t->order[v];
            c.param_g[np] = g, c.param_k[np] = k;
            a[np] =
                d2d[(size_t)g * VW__P_COUNT + k]; /* the slots are in the same order: mean2d, conic, opacity, colour */
            np++;
        }
    fd_target tg = {&c, np, comp_get, comp_set, comp_loss};
    fd_check("compositing (2D splats)", &tg, a, 1e-6, 2e-3, 2e-4);
    /* d_mean2d of the full backward is the same sum. */
    vw_gaussians d;
    vw_error err;
    float *dm2 = calloc((size_t)n * 2, sizeof(float));
    VW_REQUIRE_OK(vw_gaussians_init(&d, n, n, &err), &err);
    VW_REQUIRE_OK(vw_raster_backward(f.raster, &d, dm2, f.w, f.u, t, &f.g, &err), &err);
    int same = 1;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 2; k++)
            same &= dm2[2 * i + k] == d2d[(size_t)i * VW__P_COUNT + k];
    VW_CHECK(same);
    vw_gaussians_free(&d);
    free(dm2), free(c.mean2d), free(c.ids), free(c.param_g), free(c.param_k), free(d2d), free(a);
    fixture_free(&f);
}

/* ---- the whole rasterizer, per parameter group ---- */

typedef struct whole_ctx {
    fixture *f;
    int group;
    double *img; /* [h][w][5] rgb alpha depth */
} whole_ctx;

static double whole_get(void *c, int i) {
    whole_ctx *w = c;
    return w->f->g.group[w->group][i];
}
static double whole_set(void *c, int i, double v) {
    whole_ctx *w = c;
    w->f->g.group[w->group][i] = (float)v;
    return w->f->g.group[w->group][i];
}
static double whole_loss(void *c) {
    whole_ctx *w = c;
    fixture *f = w->f;
    size_t px = (size_t)f->cam.width * f->cam.height;
    if (!vw__raster_reference_d(w->img, w->img + 3 * px, w->img + 4 * px, &f->g, &f->cam, &f->s)) return NAN;
    double L = 0;
    for (size_t i = 0; i < 3 * px; i++)
        L += f->w[i] * w->img[i];
    for (size_t i = 0; i < px; i++)
        L += f->u[i] * w->img[3 * px + i];
    return L;
}

static void check_whole(uint64_t seed, int degree) {
    fixture f;
    VW_REQUIRE(fixture_init(&f, seed, 16, 32, 30, degree));
    vw_gaussians d;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&d, f.g.n, f.g.n, &err), &err);
    VW_REQUIRE_OK(vw_raster_backward(f.raster, &d, NULL, f.w, f.u, f.tape, &f.g, &err), &err);
    whole_ctx w = {&f, 0, malloc((size_t)f.cam.width * f.cam.height * 5 * sizeof(double))};
    VW_REQUIRE(w.img);
    for (int grp = 0; grp < VW_G_COUNT; grp++) {
        int width = vw_group_width[grp];
        if (grp == VW_G_SH_REST && degree == 0) continue;
        int n = f.g.n * width;
        double *a = malloc((size_t)n * sizeof(double));
        VW_REQUIRE(a);
        for (int i = 0; i < n; i++)
            a[i] = d.group[grp][i];
        w.group = grp;
        fd_target t = {&w, n, whole_get, whole_set, whole_loss};
        char name[64];
        snprintf(name, sizeof name, "whole, degree %d, %s", degree, vw_group_name[grp]);
        fd_check(name, &t, a, 2e-5, 3e-3, 3e-4);
        free(a);
    }
    free(w.img);
    vw_gaussians_free(&d);
    fixture_free(&f);
}

static void test_whole_rasterizer(void) {
    check_whole(41, 3);
    check_whole(43, 1);
}

/* ---- determinism ---- */

static void test_backward_bitwise(void) {
    scene_rng r = {77};
    vw_camera cam;
    scene_camera(&cam, &r, 130, 100);
    vw_gaussians g, d1, d2, d3;
    vw_error err;
    int n = 4000;
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&d1, n, n, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&d2, n, n, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&d3, n, n, &err), &err);
    scene_fill(&g, &r, &cam, SCENE_MIXED, 3.0);
    size_t px = (size_t)cam.width * cam.height;
    float *w = malloc(3 * px * sizeof(float)), *u = malloc(px * sizeof(float));
    float *m1 = calloc(2 * (size_t)n, sizeof(float)), *m2 = calloc(2 * (size_t)n, sizeof(float));
    VW_REQUIRE(w && u && m1 && m2);
    for (size_t i = 0; i < 3 * px; i++)
        w[i] = (float)rng_range(&r, -1, 1);
    for (size_t i = 0; i < px; i++)
        u[i] = (float)rng_range(&r, -1, 1);
    vw_raster_settings s = {3, {0.5f, 0.5f, 0.5f}, 0, 0};
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE(pool);
    vw_raster *r1 = scene_raster(VW_RASTER_CPU, NULL), *r2 = scene_raster(VW_RASTER_CPU, pool);
    VW_REQUIRE(r1 && r2);
    vw_raster_tape *t1 = vw_raster_tape_new(r1), *t2 = vw_raster_tape_new(r2);
    VW_REQUIRE(t1 && t2);
    vw_raster_out o;
    VW_REQUIRE_OK(vw_raster_forward(r1, &o, t1, &g, &cam, &s, &err), &err);
    VW_REQUIRE_OK(vw_raster_backward(r1, &d1, m1, w, u, t1, &g, &err), &err);
    VW_REQUIRE_OK(vw_raster_forward(r2, &o, t2, &g, &cam, &s, &err), &err);
    VW_REQUIRE_OK(vw_raster_backward(r2, &d2, m2, w, u, t2, &g, &err), &err);
    VW_REQUIRE_OK(vw_raster_backward(r2, &d3, NULL, w, u, t2, &g, &err), &err);
    size_t bytes = (size_t)n * vw_gaussians_stride() * sizeof(float);
    VW_CHECK(memcmp(d1.block, d2.block, bytes) == 0);
    VW_CHECK(memcmp(d2.block, d3.block, bytes) == 0);
    VW_CHECK(memcmp(m1, m2, 2 * (size_t)n * sizeof(float)) == 0);
    double norm = 0;
    for (size_t i = 0; i < (size_t)n * vw_gaussians_stride(); i++)
        norm += fabs(d1.block[i]);
    VW_CHECK(norm > 0);
    /* Accumulation: a second backward into the same buffers doubles them (up to rounding: each
     * parameter sums several terms). */
    VW_REQUIRE_OK(vw_raster_backward(r2, &d3, NULL, w, u, t2, &g, &err), &err);
    double worst = 0;
    for (size_t i = 0; i < (size_t)n * vw_gaussians_stride(); i++)
        worst = fmax(worst, fabs(d3.block[i] - 2.0 * d2.block[i]) / (fabs(d2.block[i]) + 1e-6));
    VW_CHECK(worst < 1e-4);
    vw_raster_tape_free(t1), vw_raster_tape_free(t2), vw_raster_free(r1), vw_raster_free(r2), vw_pool_free(pool);
    vw_gaussians_free(&g), vw_gaussians_free(&d1), vw_gaussians_free(&d2), vw_gaussians_free(&d3);
    free(w), free(u), free(m1), free(m2);
}

/* The same checks on the compositing's baseline (SSE) build, which this CPU would not pick. */
static void test_baseline_build(void) {
    vw__composite_force_baseline(1);
    test_compositing_backward();
    test_whole_rasterizer();
    vw__composite_force_baseline(0);
}

int main(void) {
    VW_RUN(test_sh_backward);
    VW_RUN(test_projection_backward);
    VW_RUN(test_compositing_backward);
    VW_RUN(test_whole_rasterizer);
    VW_RUN(test_baseline_build);
    VW_RUN(test_backward_bitwise);
    return vw_test_finish();
}
