/* eval.c: PSNR / SSIM on held-out views, eval.json, side-by-side PNGs (see eval.h). */
#include "train/eval.h"

#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"

static uint8_t to_u8(float v) {
    v = v < 0 ? 0 : (v > 1 ? 1 : v);
    return (uint8_t)(v * 255.0f + 0.5f);
}

/* photo | render | error, one row of three panels. */
static vw_status write_side_by_side(const char *dir, const char *name, int view, const float *photo,
                                    const float *render, int w, int h, vw_error *err) {
    uint8_t *px = malloc((size_t)w * 3 * h * 3);
    if (!px) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate a %dx%d side-by-side", 3 * w, h);
    for (int r = 0; r < h; r++)
        for (int c = 0; c < w; c++) {
            const float *a = photo + ((size_t)r * w + c) * 3, *b = render + ((size_t)r * w + c) * 3;
            uint8_t *row = px + (size_t)r * 3 * w * 3;
            float e = (fabsf(a[0] - b[0]) + fabsf(a[1] - b[1]) + fabsf(a[2] - b[2])) / 3.0f * VW_EVAL_ERROR_GAIN;
            for (int ch = 0; ch < 3; ch++) {
                row[(size_t)c * 3 + ch] = to_u8(a[ch]);
                row[(size_t)(w + c) * 3 + ch] = to_u8(b[ch]);
                row[(size_t)(2 * w + c) * 3 + ch] = to_u8(e);
            }
        }
    char file[512], path[VW_PATH_MAX];
    /* name may be a path ("test/r_0"): keep its last component */
    const char *base = name ? strrchr(name, '/') : NULL;
    base = base ? base + 1 : name;
    if (base && *base) {
        const char *dot = strrchr(base, '.');
        int len = dot && dot != base ? (int)(dot - base) : (int)strlen(base); /* "0001.jpg" -> "0001" */
        snprintf(file, sizeof file, "%03d_%.*s.png", view, len, base);
    } else {
        snprintf(file, sizeof file, "%03d.png", view);
    }
    for (char *p = file; *p; p++)
        if (*p == ' ' || *p == '\\') *p = '_';
    vw_status s = vw_path_join(path, sizeof path, dir, file, err);
    if (s == VW_OK) s = vw_png_write_u8(path, px, 3 * w, h, 3, err);
    free(px);
    return s;
}

vw_status vw_eval_views(vw_eval_result *r, const vw_gaussians *g, const vw_train_data *d, const int *views, int n,
                        int sh_degree, const float background[3], const char *png_dir, vw_pool *pool,
                        vw_eval_scratch *scratch, vw_error *err) {
    memset(r, 0, sizeof *r);
    r->n_gaussians = g->n;
    r->views = calloc((size_t)(n > 0 ? n : 1), sizeof *r->views);
    vw_raster *own_raster = NULL, *raster;
    vw_raster_tape *own_tape = NULL, *tape;
    vw_loss_tape own_lt, *lt;
    vw_loss_tape_init(&own_lt);
    float *clamped = NULL;
    size_t clamped_px = 0;
    vw_status s = VW_OK;
    if (scratch) {
        raster = scratch->raster, tape = scratch->tape, lt = scratch->loss;
    } else {
        vw_raster_desc rd = vw_raster_desc_defaults();
        rd.pool = pool;
        if ((s = vw_raster_new(&own_raster, &rd, err)) != VW_OK) goto done;
        raster = own_raster, tape = own_tape = vw_raster_tape_new(raster), lt = &own_lt;
    }
    if (!r->views || !tape) {
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the evaluation");
        goto done;
    }
    if (png_dir && (s = vw_mkdir_p(png_dir, err)) != VW_OK) goto done;
    vw_raster_settings rs = {.sh_degree = sh_degree, .no_backward = 1};
    memcpy(rs.background, background, sizeof rs.background);
    double t0 = vw_time_now();
    for (int i = 0; i < n; i++) {
        int v = views[i];
        const vw_camera *cam = &d->cams[v];
        vw_raster_out out;
        if ((s = vw_raster_forward(raster, &out, tape, g, cam, &rs, err)) != VW_OK) goto done;
        size_t px = (size_t)cam->width * cam->height;
        if (px > clamped_px) {
            free(clamped);
            clamped = malloc(px * 3 * sizeof *clamped);
            clamped_px = px;
            if (!clamped) {
                s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate an evaluation image");
                goto done;
            }
        }
        for (size_t j = 0; j < px * 3; j++)
            clamped[j] = out.rgb[j] < 0 ? 0 : (out.rgb[j] > 1 ? 1 : out.rgb[j]);
        vw_loss_value lv;
        if ((s = vw_loss_forward(&lv, lt, clamped, d->images[v].rgb, cam->width, cam->height, VW_LOSS_SSIM_LAMBDA, pool,
                                 err)) != VW_OK)
            goto done;
        r->views[i] = (vw_eval_view_result){v, vw_psnr(lv.mse), lv.ssim, lv.l1};
        r->mean_psnr += r->views[i].psnr / (float)n;
        r->mean_ssim += r->views[i].ssim / (float)n;
        r->mean_l1 += r->views[i].l1 / (float)n;
        r->n = i + 1;
        /* named by the position among the views evaluated (the held-out index), not by v: training
         * (all views loaded) and `veggie eval` (only the held-out ones) then name a view alike */
        if (png_dir && (s = write_side_by_side(png_dir, d->names ? d->names[v] : NULL, i, d->images[v].rgb, clamped,
                                               cam->width, cam->height, err)) != VW_OK)
            goto done;
    }
    r->ms_per_view = n > 0 ? (vw_time_now() - t0) * 1000.0 / n : 0;
done:
    free(clamped);
    vw_loss_tape_free(&own_lt);
    vw_raster_tape_free(own_tape);
    vw_raster_free(own_raster);
    if (s != VW_OK) vw_eval_result_free(r);
    return s;
}

void vw_eval_result_free(vw_eval_result *r) {
    free(r->views);
    memset(r, 0, sizeof *r);
}

vw_status vw_eval_write_json(const char *path, const vw_eval_result *r, const vw_train_data *d,
                             const vw_eval_point *history, int n_history, vw_error *err) {
    cJSON *root = cJSON_CreateObject();
    cJSON *views = cJSON_CreateArray(), *hist = cJSON_CreateArray();
    if (!root || !views || !hist) {
        cJSON_Delete(root);
        cJSON_Delete(views);
        cJSON_Delete(hist);
        return vw_error_set(err, VW_ERR_NOMEM, path, "cannot build the JSON");
    }
    cJSON_AddNumberToObject(root, "step", (double)r->step);
    cJSON_AddNumberToObject(root, "gaussians", r->n_gaussians);
    cJSON_AddNumberToObject(root, "n_views", r->n);
    cJSON_AddNumberToObject(root, "mean_psnr", r->mean_psnr);
    cJSON_AddNumberToObject(root, "mean_ssim", r->mean_ssim);
    cJSON_AddNumberToObject(root, "mean_l1", r->mean_l1);
    cJSON_AddNumberToObject(root, "ms_per_view", r->ms_per_view);
    for (int i = 0; i < r->n; i++) {
        cJSON *v = cJSON_CreateObject();
        const vw_eval_view_result *e = &r->views[i];
        cJSON_AddStringToObject(v, "name", d->names && d->names[e->view] ? d->names[e->view] : "");
        cJSON_AddNumberToObject(v, "view", e->view);
        cJSON_AddNumberToObject(v, "psnr", e->psnr);
        cJSON_AddNumberToObject(v, "ssim", e->ssim);
        cJSON_AddNumberToObject(v, "l1", e->l1);
        cJSON_AddItemToArray(views, v);
    }
    cJSON_AddItemToObject(root, "views", views);
    for (int i = 0; i < n_history; i++) {
        cJSON *h = cJSON_CreateObject();
        cJSON_AddNumberToObject(h, "step", (double)history[i].step);
        cJSON_AddNumberToObject(h, "seconds", history[i].seconds);
        cJSON_AddNumberToObject(h, "gaussians", history[i].n_gaussians);
        cJSON_AddNumberToObject(h, "psnr", history[i].psnr);
        cJSON_AddNumberToObject(h, "ssim", history[i].ssim);
        cJSON_AddItemToArray(hist, h);
    }
    cJSON_AddItemToObject(root, "history", hist);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text) return vw_error_set(err, VW_ERR_NOMEM, path, "cannot print the JSON");
    vw_status s = vw_write_file(path, text, strlen(text), err);
    free(text);
    return s;
}
