/* build.c: one vegetable instance per kept Gaussian (world.h). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "veggie/axis_perm.h"
#include "veggie/mesh.h"
#include "world/world.h"

const char *const vw_scale_mode_name[VW_SCALE_MODE_COUNT] = {"uniform", "axis"};
const char *const vw_light_name[VW_LIGHT_COUNT] = {"sun", "capture"};

void vw_instance_place(float rot[9], float scale[3], double *distortion, const float quat[4], const float sigma[3],
                       const float extents[3], int perm, float k, vw_scale_mode mode) {
    const unsigned char *p = vw_axis_perm[perm];
    float rg[9];
    vw_quat_to_mat3(rg, quat);
    /* Column p_j of the instance rotation is column j of the Gaussian's: local axis p_j -> axis j. */
    for (int j = 0; j < 3; j++)
        for (int r = 0; r < 3; r++)
            rot[r * 3 + p[j]] = rg[r * 3 + j];
    /* An odd permutation matrix has det -1: negate one column to make a rotation, not a mirror. */
    if (vw_axis_perm_is_odd(perm))
        for (int r = 0; r < 3; r++)
            rot[r * 3 + p[2]] = -rot[r * 3 + p[2]];
    /* The factor that makes local axis p_j span k standard deviations either side of the mean. */
    float fit[3], fmin = FLT_MAX, fmax = 0;
    double log_sum = 0;
    for (int j = 0; j < 3; j++) {
        float e = extents[p[j]] > 0 ? extents[p[j]] : 1e-6f;
        float f = 2.0f * k * sigma[j] / e;
        fit[p[j]] = f;
        fmin = fminf(fmin, f);
        fmax = fmaxf(fmax, f);
        log_sum += log(f);
    }
    /* The same figure for both modes: how far the vegetable's box is from the Gaussian's shape.
     * Per-axis scaling stretches the vegetable by it; uniform scaling leaves it as mismatch. */
    if (distortion) *distortion = fmin > 0 ? fmax / fmin - 1.0 : 0.0;
    if (mode == VW_SCALE_AXIS) {
        memcpy(scale, fit, sizeof fit);
    } else {
        float u = (float)exp(log_sum / 3.0); /* the geometric mean keeps the fitted volume */
        scale[0] = scale[1] = scale[2] = u;
    }
}

static int finite3(const float *v) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static void srgb_of_dc(uint8_t rgb[3], const float dc[3]) {
    for (int c = 0; c < 3; c++) {
        float v = 0.5f + VW_SH_C0 * dc[c];
        v = v < 0 ? 0 : v > 1 ? 1 : v;
        rgb[c] = (uint8_t)lrintf(v * 255.0f);
    }
}

vw_status vw_world_build(vw_world *w, int *n_skipped, const vw_world_source *src, const vw_build_options *o,
                         vw_error *err) {
    const vw_gaussians *g = src->g;
    const vw_catalog *c = src->catalog;
    const int *keep = src->keep;
    int n_keep = src->n_keep;
    const int16_t *veggie = src->assign ? src->assign->veggie : NULL;
    const uint8_t *perm = src->assign ? src->assign->perm : NULL;
    memset(w, 0, sizeof *w);
    w->catalog = c;
    if (n_skipped) *n_skipped = 0;
    if (!keep) n_keep = g->n;
    float k = o && o->k > 0 ? o->k : VW_K_DEFAULT;
    vw_scale_mode mode = o ? o->scale : VW_SCALE_UNIFORM;
    if (!isfinite(k)) return vw_error_set(err, VW_ERR_ARG, NULL, "hull scale k must be finite, got %g", k);
    w->inst = malloc((size_t)(n_keep > 0 ? n_keep : 1) * sizeof *w->inst);
    if (!w->inst) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d instances", n_keep);
    const float *mu = vw_means(g), *ls = vw_log_scales(g), *q = vw_quats(g), *dc = vw_sh_dc(g);
    double dist_sum = 0;
    for (int t = 0; t < n_keep; t++) {
        int i = keep ? keep[t] : t;
        int v = veggie ? veggie[i] : 0;
        int pm = perm ? perm[i] : 0;
        if (v < 0) continue;
        if (v >= c->n) {
            vw_world_free(w);
            return vw_error_set(err, VW_ERR_VALUE, NULL,
                                "Gaussian %d: vegetable %d outside the catalog (%d vegetables)", i, v, c->n);
        }
        if (pm >= VW_AXIS_PERM_COUNT) {
            vw_world_free(w);
            return vw_error_set(err, VW_ERR_VALUE, NULL, "Gaussian %d: veggie_perm %d outside 0..5", i, pm);
        }
        float sigma[3] = {expf(ls[3 * i]), expf(ls[3 * i + 1]), expf(ls[3 * i + 2])};
        const float *qi = q + 4 * i;
        float qn = qi[0] * qi[0] + qi[1] * qi[1] + qi[2] * qi[2] + qi[3] * qi[3];
        if (!finite3(mu + 3 * i) || !finite3(sigma) || !(qn > 0) || !isfinite(qn)) {
            if (n_skipped) (*n_skipped)++;
            continue;
        }
        vw_instance *in = &w->inst[w->n++];
        double d;
        memcpy(in->pos, mu + 3 * i, sizeof in->pos);
        vw_instance_place(in->rot, in->scale, &d, qi, sigma, c->items[v].extents, pm, k, mode);
        in->veggie = v;
        in->perm = (uint8_t)pm;
        srgb_of_dc(in->rgb, dc + 3 * i);
        dist_sum += d;
    }
    w->mean_distortion = w->n ? dist_sum / w->n : 0;
    vw_world_update_bounds(w);
    return VW_OK;
}

void vw_world_update_bounds(vw_world *w) {
    for (int a = 0; a < 3; a++)
        w->lo[a] = FLT_MAX, w->hi[a] = -FLT_MAX;
    int nv = w->catalog ? w->catalog->n : 0;
    float *box = malloc((size_t)(nv > 0 ? nv : 1) * 6 * sizeof *box);
    if (!box) return; /* bounds stay empty; callers treat that as "nothing to frame" */
    for (int v = 0; v < nv; v++)
        vw_mesh_bounds(box + 6 * v, box + 6 * v + 3, &w->catalog->items[v].mesh);
    for (int i = 0; i < w->n; i++) {
        const vw_instance *in = &w->inst[i];
        const float *mlo = box + 6 * in->veggie, *mhi = mlo + 3;
        /* The world box of a transformed box: centre plus |M| times the half size (Arvo). */
        for (int r = 0; r < 3; r++) {
            float cen = in->pos[r], half = 0;
            for (int cc = 0; cc < 3; cc++) {
                float m = in->rot[r * 3 + cc] * in->scale[cc];
                cen += m * 0.5f * (mlo[cc] + mhi[cc]);
                half += fabsf(m) * 0.5f * (mhi[cc] - mlo[cc]);
            }
            w->lo[r] = fminf(w->lo[r], cen - half);
            w->hi[r] = fmaxf(w->hi[r], cen + half);
        }
    }
    free(box);
}

void vw_world_free(vw_world *w) {
    free(w->inst);
    free(w->tint);
    w->inst = NULL;
    w->tint = NULL;
    w->n = 0;
}
