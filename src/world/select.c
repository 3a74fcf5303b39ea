/* select.c: which Gaussians become vegetables (select.h). Filters run in a fixed order: vegetable,
 * opacity, crop boxes, size, isolation (isolate.c), then the budget. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "core/sort.h"
#include "splat/visibility.h"
#include "world/select.h"

float vw_gaussian_importance(const vw_gaussians *g, int i) {
    const float *ls = vw_log_scales(g) + 3 * i;
    float op = vw_sigmoidf(vw_opacity(g)[i]);
    /* volume^(2/3) = exp(2/3 * sum of log sigmas): the area the Gaussian shows. */
    return op * expf((2.0f / 3.0f) * (ls[0] + ls[1] + ls[2]));
}

/* --- the selection --- */

typedef struct ranked {
    float w;
    int idx;
} ranked;

/* The views' longer side when finding hidden Gaussians: a visibility, not a picture (the fox's
 * 1920-pixel photos at 480 take a sixteenth of the time; a Gaussian seen only below 4 pixels of
 * a full-size photo is a speck either way). */
#define VW_SELECT_VISIBILITY_SIDE 480

static int cmp_ranked(const void *a, const void *b) {
    const ranked *x = a, *y = b;
    if (x->w != y->w) return x->w < y->w ? 1 : -1; /* descending importance */
    return (x->idx > y->idx) - (x->idx < y->idx);
}

static int in_obox(const vw_select_options *o, const float *p) {
    for (int c = 0; c < 3; c++) {
        float d = 0;
        for (int r = 0; r < 3; r++)
            d += (p[r] - o->obox_center[r]) * o->obox_rot[3 * r + c];
        if (fabsf(d) > o->obox_half[c]) return 0;
    }
    return 1;
}

/* *hidden [g->n] (malloc'd) marks the Gaussians none of the cameras shows (splat/visibility.h), the
 * views rendered at most VW_SELECT_VISIBILITY_SIDE pixels on their longer side. */
static vw_status find_hidden(unsigned char **hidden, const vw_gaussians *g, const vw_camera *cams, int n_cams,
                             vw_error *err) {
    vw_raster_desc desc = vw_raster_desc_defaults();
    vw_raster *r = NULL;
    vw_raster_tape *tape = NULL;
    float *w = malloc((size_t)(g->n > 0 ? g->n : 1) * sizeof *w);
    *hidden = malloc((size_t)(g->n > 0 ? g->n : 1));
    vw_status s = w && *hidden ? vw_raster_new(&r, &desc, err)
                               : vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d Gaussians' visibility", g->n);
    if (s == VW_OK && !(tape = vw_raster_tape_new(r)))
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for a rasterizer tape");
    if (s == VW_OK) s = vw_splat_max_weight(w, r, tape, g, cams, n_cams, VW_SELECT_VISIBILITY_SIDE, err);
    if (s == VW_OK) vw_splat_hidden(*hidden, w, g->n);
    vw_raster_tape_free(tape);
    vw_raster_free(r);
    free(w);
    if (s != VW_OK) {
        free(*hidden);
        *hidden = NULL;
    }
    return s;
}

/* After isolation: a Gaussian whose largest sigma is over VW_SUBJECT_SIZE_MAX of the subject's
 * radius would be one vegetable the size of a good part of the subject (a splat trained 600 steps
 * on a phone video kept such a Gaussian inside the sphere, and it became a giant mango). Returns
 * the count left in keep. */
static int drop_giants(int *keep, int n, vw_select_stats *st, const vw_gaussians *g) {
    if (!(st->iso.radius > 0)) return n;
    float lim = logf(VW_SUBJECT_SIZE_MAX * st->iso.radius);
    int m = 0;
    for (int t = 0; t < n; t++) {
        const float *ls = vw_log_scales(g) + 3 * (size_t)keep[t];
        if (ls[0] > lim || ls[1] > lim || ls[2] > lim)
            st->n_giant++;
        else
            keep[m++] = keep[t];
    }
    return m;
}

vw_status vw_select(int *keep, int *n_keep, vw_select_stats *stats, const vw_gaussians *g, const vw_assignment *assign,
                    const vw_camera *cams, int n_cams, const vw_select_options *o, vw_error *err) {
    const int16_t *veggie = assign ? assign->veggie : NULL;
    vw_select_stats st;
    memset(&st, 0, sizeof st);
    static const vw_select_options none;
    if (!o) o = &none;
    *n_keep = 0;
    if (o->has_crop)
        for (int a = 0; a < 3; a++)
            if (!(o->crop_lo[a] <= o->crop_hi[a]))
                return vw_error_set(err, VW_ERR_ARG, NULL, "crop box: min %g > max %g on axis %d", o->crop_lo[a],
                                    o->crop_hi[a], a);
    if (o->size_min < 0 || o->size_max < 0 || (o->size_max > 0 && o->size_min > o->size_max))
        return vw_error_set(err, VW_ERR_ARG, NULL, "size limits: need 0 <= min <= max, got %g and %g", o->size_min,
                            o->size_max);
    if (o->max_instances < 0) return vw_error_set(err, VW_ERR_ARG, NULL, "max instances %d < 0", o->max_instances);
    st.n_in = g->n;
    unsigned char *hidden = NULL;
    if (cams && n_cams > 0 && !o->keep_hidden) {
        vw_status s = find_hidden(&hidden, g, cams, n_cams, err);
        if (s != VW_OK) return s;
    }
    const float *mu = vw_means(g), *ls = vw_log_scales(g), *op = vw_opacity(g);
    int n = 0;
    for (int i = 0; i < g->n; i++) {
        if (veggie && veggie[i] < 0) {
            st.n_no_veggie++;
            continue;
        }
        if (hidden && hidden[i]) {
            st.n_hidden++;
            continue;
        }
        if (o->opacity_min > 0 && !(vw_sigmoidf(op[i]) >= o->opacity_min)) {
            st.n_opacity++;
            continue;
        }
        const float *p = mu + 3 * i;
        if (o->has_crop && !(p[0] >= o->crop_lo[0] && p[0] <= o->crop_hi[0] && p[1] >= o->crop_lo[1] &&
                             p[1] <= o->crop_hi[1] && p[2] >= o->crop_lo[2] && p[2] <= o->crop_hi[2])) {
            st.n_crop++;
            continue;
        }
        if (o->has_obox && !in_obox(o, p)) {
            st.n_crop++;
            continue;
        }
        if (o->size_min > 0 || o->size_max > 0) {
            float s = expf(fmaxf(ls[3 * i], fmaxf(ls[3 * i + 1], ls[3 * i + 2])));
            if (s < o->size_min || (o->size_max > 0 && s > o->size_max)) {
                st.n_size++;
                continue;
            }
        }
        keep[n++] = i;
    }
    free(hidden);
    if (o->isolate) {
        vw_status s = vw_isolate(keep, &n, &st.iso, g, cams, n_cams, o->isolate_radius, o->outlier_std, err);
        if (s != VW_OK) return s;
        n = drop_giants(keep, n, &st, g);
    }
    if (o->max_instances > 0 && n > o->max_instances) {
        ranked *r = malloc((size_t)n * sizeof *r);
        if (!r) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory to rank %d Gaussians", n);
        for (int t = 0; t < n; t++)
            r[t] = (ranked){vw_gaussian_importance(g, keep[t]), keep[t]};
        qsort(r, (size_t)n, sizeof *r, cmp_ranked);
        for (int t = 0; t < o->max_instances; t++)
            keep[t] = r[t].idx;
        free(r);
        st.n_budget = n - o->max_instances;
        n = o->max_instances;
        qsort(keep, (size_t)n, sizeof *keep, vw_cmp_int);
    }
    st.n_kept = n;
    *n_keep = n;
    if (stats) *stats = st;
    return VW_OK;
}
