/* color_fit.c: the world's colour gains fitted to the photos (color_fit.h). */
#include "render/color_fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/progress.h"
#include "world/color.h"

/* Sums per instance and channel: shade * photo, shade^2, photo^2; samples per instance. */
typedef struct sums {
    double *sp, *ss, *pp;
    int *count;
} sums;

static void sums_free(sums *u) {
    free(u->sp), free(u->ss), free(u->pp), free(u->count);
}

static vw_status sums_alloc(sums *u, int n, vw_error *err) {
    u->sp = calloc((size_t)n * 3, sizeof *u->sp);
    u->ss = calloc((size_t)n * 3, sizeof *u->ss);
    u->pp = calloc((size_t)n * 3, sizeof *u->pp);
    u->count = calloc((size_t)n, sizeof *u->count);
    if (u->sp && u->ss && u->pp && u->count) return VW_OK;
    sums_free(u);
    return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the colour fit of %d instances", n);
}

/* Whether the pixel's samples all hit one instance (none of them the sky). */
static int pure(const int *inst, int side2) {
    for (int k = 1; k < side2; k++)
        if (inst[k] != inst[0]) return 0;
    return inst[0] >= 0;
}

/* One view's samples into the sums: those of pixels wholly on one instance into u[0], the others
 * (a pixel shared with another instance or the background, whose photo mixes both) into u[1]. */
static void add_view(sums u[2], const int *inst, const float *rad, const vw_image *photo, const float lin[256]) {
    const int side2 = VW_COLOR_FIT_SIDE * VW_COLOR_FIT_SIDE;
    size_t pixels = (size_t)photo->width * photo->height;
    for (size_t p = 0; p < pixels; p++) {
        float ph[3];
        for (int c = 0; c < 3; c++) {
            float v = photo->rgb[3 * p + c];
            int b = (int)(255.0f * (v < 0 ? 0 : v > 1 ? 1 : v) + 0.5f);
            ph[c] = lin[b];
        }
        sums *to = &u[!pure(inst + p * side2, side2)];
        for (int k = 0; k < side2; k++) {
            int i = inst[p * side2 + k];
            if (i < 0) continue;
            const float *s = rad + 3 * (p * side2 + k);
            to->count[i]++;
            for (int c = 0; c < 3; c++) {
                to->sp[3 * i + c] += (double)s[c] * ph[c];
                to->ss[3 * i + c] += (double)s[c] * s[c];
                to->pp[3 * i + c] += (double)ph[c] * ph[c];
            }
        }
    }
}

/* The fitted gains into tint (which holds the prior g0), and the error before and after: from an
 * instance's whole pixels when it has any, else from its shared ones. */
static void solve(float *tint, const sums u[2], int n, vw_color_fit_stats *st) {
    double before = 0, after = 0;
    for (int i = 0; i < n; i++) {
        const sums *v = &u[u[0].count[i] == 0];
        if (v->count[i] == 0) continue;
        st->instances_seen++;
        st->samples += v->count[i];
        for (int c = 0; c < 3; c++) {
            size_t j = 3 * (size_t)i + c;
            double g0 = tint[j], prior = VW_COLOR_FIT_PRIOR * v->ss[j] / v->count[i];
            double g = prior > 0 ? (v->sp[j] + prior * g0) / (v->ss[j] + prior) : g0;
            before += g0 * g0 * v->ss[j] - 2 * g0 * v->sp[j] + v->pp[j];
            after += g * g * v->ss[j] - 2 * g * v->sp[j] + v->pp[j];
            tint[j] = (float)g;
        }
    }
    double m = st->samples > 0 ? 3.0 * (double)st->samples : 1;
    st->rms_before = sqrt(before > 0 ? before / m : 0), st->rms_after = sqrt(after > 0 ? after / m : 0);
}

/* The samples of every view, each shaded at gain 1 (vw_render_hits leaves the gains out). */
static vw_status gather(sums u[2], vw_renderer *r, const vw_camera *cams, const vw_image *photos, int n,
                        const vw_render_options *o, vw_pool *pool, FILE *log, vw_error *err) {
    float lin[256];
    for (int b = 0; b < 256; b++)
        lin[b] = vw_color_srgb_to_linear((float)b / 255.0f);
    const int side2 = VW_COLOR_FIT_SIDE * VW_COLOR_FIT_SIDE;
    vw_progress pr;
    vw_progress_begin(&pr, log, "colours from the photos", n, "views");
    vw_status s = VW_OK;
    for (int v = 0; v < n && s == VW_OK; v++) {
        const vw_camera *cam = &cams[v];
        if (photos[v].width != cam->width || photos[v].height != cam->height) {
            s = vw_error_set(err, VW_ERR_ARG, NULL, "photo %d is %dx%d, its camera %dx%d", v, photos[v].width,
                             photos[v].height, cam->width, cam->height);
            break;
        }
        size_t m = (size_t)cam->width * cam->height * side2;
        int *inst = malloc(m * sizeof *inst);
        float *rad = malloc(3 * m * sizeof *rad);
        if (!inst || !rad)
            s = vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for a %dx%d view's samples", cam->width, cam->height);
        if (s == VW_OK) s = vw_render_hits(inst, rad, r, cam, VW_COLOR_FIT_SIDE, o, pool, err);
        if (s == VW_OK) add_view(u, inst, rad, &photos[v], lin);
        free(inst), free(rad);
        vw_progress_update(&pr, v + 1, NULL);
    }
    if (s == VW_OK) vw_progress_end(&pr, NULL);
    return s;
}

vw_status vw_color_fit(vw_world *w, vw_renderer *r, const vw_camera *cams, const vw_image *photos, int n,
                       const vw_render_options *o, vw_pool *pool, FILE *log, vw_color_fit_stats *st, vw_error *err) {
    if (!w->tint) return vw_error_set(err, VW_ERR_ARG, NULL, "the colour fit needs a colour mode (tint or mix)");
    vw_color_fit_stats local;
    if (!st) st = &local;
    memset(st, 0, sizeof *st);
    st->views = n, st->instances = w->n;
    double t0 = vw_time_now();
    sums u[2] = {{0}, {0}};
    vw_status s = sums_alloc(&u[0], w->n, err);
    if (s == VW_OK && (s = sums_alloc(&u[1], w->n, err)) != VW_OK) sums_free(&u[0]);
    if (s != VW_OK) return s;
    s = gather(u, r, cams, photos, n, o, pool, log, err);
    if (s == VW_OK) solve(w->tint, u, w->n, st);
    sums_free(&u[0]), sums_free(&u[1]);
    st->seconds = vw_time_now() - t0;
    return s;
}
