#include "report/world_eval.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/scene.h"
#include "render/composite.h"
#include "train/loss.h"
#include "splat/raster.h"

typedef struct work {
    uint8_t *rgb, *panel;
    float *cov, *world, *alpha, *crop_a, *crop_b; /* alpha: the subject's [px]; crops [px][3] */
    vw_raster *raster;
    vw_raster_tape *tape;
    vw_loss_tape loss;
} work;

static vw_status work_init(work *w, int px, vw_pool *pool, vw_error *err) {
    memset(w, 0, sizeof *w);
    vw_loss_tape_init(&w->loss);
    w->rgb = malloc((size_t)px * 3);
    w->panel = malloc((size_t)px * 9);
    w->cov = malloc((size_t)px * sizeof(float));
    w->world = malloc((size_t)px * 3 * sizeof(float));
    w->alpha = malloc((size_t)px * sizeof(float));
    w->crop_a = malloc((size_t)px * 3 * sizeof(float));
    w->crop_b = malloc((size_t)px * 3 * sizeof(float));
    vw_raster_desc rd = vw_raster_desc_defaults();
    rd.pool = pool;
    vw_status s = vw_raster_new(&w->raster, &rd, err);
    if (s != VW_OK) return s;
    w->tape = vw_raster_tape_new(w->raster);
    if (!w->rgb || !w->panel || !w->cov || !w->world || !w->alpha || !w->crop_a || !w->crop_b || !w->tape)
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the evaluation buffers");
    return VW_OK;
}

static void work_free(work *w) {
    free(w->rgb);
    free(w->panel);
    free(w->cov);
    free(w->world);
    free(w->alpha), free(w->crop_a), free(w->crop_b);
    vw_raster_tape_free(w->tape);
    vw_raster_free(w->raster);
    vw_loss_tape_free(&w->loss);
}

static float iou(const float *a, const float *b, int px, float *mean_a, float *mean_b) {
    long inter = 0, uni = 0;
    double sa = 0, sb = 0;
    for (int p = 0; p < px; p++) {
        int ia = a[p] > VW_SILHOUETTE_ALPHA, ib = b[p] > VW_SILHOUETTE_ALPHA;
        inter += ia && ib;
        uni += ia || ib;
        sa += a[p];
        sb += b[p];
    }
    *mean_a = (float)(sa / px);
    *mean_b = (float)(sb / px);
    return uni ? (float)inter / (float)uni : 1.0f;
}

static uint8_t to8(float v) {
    return (uint8_t)lrintf(255.0f * fminf(1.0f, fmaxf(0.0f, v)));
}

static const char *input_name(const void *in, int k) {
    const vw_world_eval_input *e = in;
    return e->names && e->names[k] ? e->names[k] : "view";
}

static vw_status write_panel(const vw_world_eval_input *in, int i, const float *splat_rgb, work *w, vw_error *err) {
    const vw_camera *c = &in->cams[i];
    int W = c->width, H = c->height;
    const float *panels[3] = {in->photos[i].rgb, splat_rgb, w->world};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int k = 0; k < 3; k++)
                for (int ch = 0; ch < 3; ch++)
                    w->panel[3 * ((size_t)y * 3 * W + (size_t)k * W + x) + ch] =
                        to8(panels[k][3 * ((size_t)y * W + x) + ch]);
    /* the view's file stem: "./test/r_3.png" -> "r_3", or "test_r_3" beside a "val/r_3" */
    char name[512], path[VW_PATH_MAX];
    vw_view_stem(name, sizeof name - 4, input_name, in, in->n, i);
    strncat(name, ".png", sizeof name - strlen(name) - 1);
    vw_status s = vw_path_join(path, sizeof path, in->png_dir, name, err);
    return s != VW_OK ? s : vw_png_write_u8(path, w->panel, 3 * W, H, 3, err);
}

/* CIE L*a*b* (D65 white) of an sRGB colour in [0, 1]. */
static void srgb_to_lab(double lab[3], const float *rgb) {
    double l[3], f[3];
    for (int c = 0; c < 3; c++) {
        double v = rgb[c] < 0 ? 0 : rgb[c] > 1 ? 1 : rgb[c];
        l[c] = v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
    }
    const double xyz[3] = {(0.4124564 * l[0] + 0.3575761 * l[1] + 0.1804375 * l[2]) / 0.95047,
                           0.2126729 * l[0] + 0.7151522 * l[1] + 0.0721750 * l[2],
                           (0.0193339 * l[0] + 0.1191920 * l[1] + 0.9503041 * l[2]) / 1.08883};
    const double d = 6.0 / 29.0;
    for (int c = 0; c < 3; c++)
        f[c] = xyz[c] > d * d * d ? cbrt(xyz[c]) : xyz[c] / (3 * d * d) + 4.0 / 29.0;
    lab[0] = 116 * f[1] - 16, lab[1] = 500 * (f[0] - f[1]), lab[2] = 200 * (f[1] - f[2]);
}

/* CIE76 colour difference: the distance in L*a*b*. */
static double delta_e76(const float *a, const float *b) {
    double la[3], lb[3];
    srgb_to_lab(la, a), srgb_to_lab(lb, b);
    return sqrt((la[0] - lb[0]) * (la[0] - lb[0]) + (la[1] - lb[1]) * (la[1] - lb[1]) +
                (la[2] - lb[2]) * (la[2] - lb[2]));
}

/* The subject-mask figures of view i: PSNR over the mask's pixels, SSIM over its bounding box. */
static vw_status eval_mask(vw_world_eval_view *v, const vw_world_eval_input *in, int i, work *w, vw_pool *pool,
                           vw_error *err) {
    const vw_camera *c = &in->cams[i];
    const float *photo = in->photos[i].rgb;
    int W = c->width, H = c->height, x0 = W, y0 = H, x1 = -1, y1 = -1;
    double se = 0, de = 0;
    long n = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t p = (size_t)y * W + x;
            if (!(w->alpha[p] > VW_SILHOUETTE_ALPHA)) continue;
            for (int ch = 0; ch < 3; ch++)
                se += (w->world[3 * p + ch] - photo[3 * p + ch]) * (w->world[3 * p + ch] - photo[3 * p + ch]);
            de += delta_e76(w->world + 3 * p, photo + 3 * p);
            n++;
            x0 = x < x0 ? x : x0, x1 = x > x1 ? x : x1, y0 = y < y0 ? y : y0, y1 = y > y1 ? y : y1;
        }
    v->mask_share = (float)n / (float)(W * H);
    if (n == 0) return VW_OK;
    v->mask_psnr = vw_psnr((float)(se / (3.0 * n)));
    v->mask_delta_e = (float)(de / (double)n);
    int cw = x1 - x0 + 1, ch = y1 - y0 + 1;
    for (int y = 0; y < ch; y++) {
        memcpy(w->crop_a + 3 * (size_t)y * cw, w->world + 3 * ((size_t)(y0 + y) * W + x0),
               3 * (size_t)cw * sizeof(float));
        memcpy(w->crop_b + 3 * (size_t)y * cw, photo + 3 * ((size_t)(y0 + y) * W + x0), 3 * (size_t)cw * sizeof(float));
    }
    vw_loss_value lv;
    vw_status s = vw_loss_forward(&lv, &w->loss, w->crop_a, w->crop_b, cw, ch, VW_LOSS_SSIM_LAMBDA, pool, err);
    if (s == VW_OK) v->mask_ssim = lv.ssim;
    return s;
}

static vw_status eval_view(vw_world_eval_view *v, const vw_world_eval_input *in, int i, work *w, vw_pool *pool,
                           vw_error *err) {
    const vw_camera *c = &in->cams[i];
    int px = c->width * c->height;
    vw_render_options ro = in->render;
    ro.transparent = 1;
    vw_status s = vw_render_view(w->rgb, w->cov, NULL, in->renderer, c, &ro, pool, NULL, err);
    if (s != VW_OK) return s;
    vw_render_over(w->world, w->rgb, w->cov, px, in->background);
    vw_raster_settings rs = {.sh_degree = in->sh_degree, .no_backward = 1};
    memcpy(rs.background, in->background, sizeof rs.background);
    vw_raster_out so;
    if (in->subject) { /* the subject's alpha first: the splat's forward below keeps the tape for the panel */
        s = vw_raster_forward(w->raster, &so, w->tape, in->subject, c, &rs, err);
        if (s != VW_OK) return s;
        memcpy(w->alpha, so.alpha, (size_t)px * sizeof *w->alpha);
    }
    s = vw_raster_forward(w->raster, &so, w->tape, in->splat, c, &rs, err);
    if (s != VW_OK) return s;
    if (!in->subject) memcpy(w->alpha, so.alpha, (size_t)px * sizeof *w->alpha);
    v->iou = iou(w->cov, w->alpha, px, &v->coverage, &v->splat_alpha);
    vw_loss_value lv;
    s = vw_loss_forward(&lv, &w->loss, w->world, in->photos[i].rgb, c->width, c->height, VW_LOSS_SSIM_LAMBDA, pool,
                        err);
    if (s != VW_OK) return s;
    v->ssim = lv.ssim;
    v->psnr = vw_psnr(lv.mse);
    if ((s = eval_mask(v, in, i, w, pool, err)) != VW_OK) return s;
    return in->png_dir ? write_panel(in, i, so.rgb, w, err) : VW_OK;
}

vw_status vw_world_eval_views(vw_world_eval *out, const vw_world_eval_input *in, vw_pool *pool, vw_error *err) {
    memset(out, 0, sizeof *out);
    int max_px = 1;
    for (int i = 0; i < in->n; i++) {
        if (in->photos[i].width != in->cams[i].width || in->photos[i].height != in->cams[i].height)
            return vw_error_set(err, VW_ERR_VALUE, in->names ? in->names[i] : NULL, "photo is %dx%d, camera %dx%d",
                                in->photos[i].width, in->photos[i].height, in->cams[i].width, in->cams[i].height);
        int px = in->cams[i].width * in->cams[i].height;
        max_px = px > max_px ? px : max_px;
    }
    if (in->png_dir) {
        vw_status s = vw_mkdir_p(in->png_dir, err);
        if (s != VW_OK) return s;
    }
    out->views = calloc((size_t)(in->n ? in->n : 1), sizeof *out->views);
    work w;
    vw_status s = work_init(&w, max_px, pool, err);
    if (!out->views && s == VW_OK) s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the results");
    double t0 = vw_time_now(), sum[6] = {0, 0, 0, 0, 0, 0};
    int n_masked = 0;
    for (int i = 0; s == VW_OK && i < in->n; i++) {
        s = eval_view(&out->views[i], in, i, &w, pool, err);
        sum[0] += out->views[i].iou;
        sum[1] += out->views[i].ssim;
        sum[2] += out->views[i].psnr;
        if (out->views[i].mask_share > 0) {
            sum[3] += out->views[i].mask_psnr, sum[4] += out->views[i].mask_ssim;
            sum[5] += out->views[i].mask_delta_e;
            n_masked++;
        }
    }
    if (n_masked) {
        out->mean_mask_psnr = (float)(sum[3] / n_masked), out->mean_mask_ssim = (float)(sum[4] / n_masked);
        out->mean_mask_delta_e = (float)(sum[5] / n_masked);
    }
    work_free(&w);
    if (s != VW_OK) {
        vw_world_eval_free(out);
        return s;
    }
    out->n = in->n;
    if (in->n) {
        out->mean_iou = (float)(sum[0] / in->n);
        out->mean_ssim = (float)(sum[1] / in->n);
        out->mean_psnr = (float)(sum[2] / in->n);
    }
    out->seconds = vw_time_now() - t0;
    return VW_OK;
}

void vw_world_eval_free(vw_world_eval *e) {
    free(e->views);
    memset(e, 0, sizeof *e);
}

vw_status vw_world_eval_write_json(const char *path, const vw_world_eval *e, const char *const *names, vw_error *err) {
    cJSON *root = cJSON_CreateObject(), *views = cJSON_CreateArray();
    cJSON_AddStringToObject(root, "color", e->color[0] ? e->color : "own");
    cJSON_AddStringToObject(root, "light", e->light[0] ? e->light : "sun");
    int own = !e->color[0] || strcmp(e->color, "own") == 0;
    cJSON_AddStringToObject(root, "colors_from", own ? "own" : e->fitted ? "photos" : "splat");
    if (e->k > 0) cJSON_AddNumberToObject(root, "k", e->k);
    if (e->flatten > 0) cJSON_AddNumberToObject(root, "flatten", e->flatten);
    cJSON_AddNumberToObject(root, "mean_iou", e->mean_iou);
    cJSON_AddNumberToObject(root, "mean_ssim", e->mean_ssim);
    cJSON_AddNumberToObject(root, "mean_psnr", e->mean_psnr);
    cJSON_AddNumberToObject(root, "mean_mask_psnr", e->mean_mask_psnr);
    cJSON_AddNumberToObject(root, "mean_mask_ssim", e->mean_mask_ssim);
    cJSON_AddNumberToObject(root, "mean_mask_delta_e", e->mean_mask_delta_e);
    cJSON_AddNumberToObject(root, "seconds", e->seconds);
    for (int i = 0; i < e->n; i++) {
        cJSON *v = cJSON_CreateObject();
        cJSON_AddStringToObject(v, "name", names && names[i] ? names[i] : "");
        cJSON_AddNumberToObject(v, "iou", e->views[i].iou);
        cJSON_AddNumberToObject(v, "ssim", e->views[i].ssim);
        cJSON_AddNumberToObject(v, "psnr", e->views[i].psnr);
        cJSON_AddNumberToObject(v, "mask_share", e->views[i].mask_share);
        cJSON_AddNumberToObject(v, "mask_psnr", e->views[i].mask_psnr);
        cJSON_AddNumberToObject(v, "mask_ssim", e->views[i].mask_ssim);
        cJSON_AddNumberToObject(v, "mask_delta_e", e->views[i].mask_delta_e);
        cJSON_AddNumberToObject(v, "coverage", e->views[i].coverage);
        cJSON_AddNumberToObject(v, "splat_alpha", e->views[i].splat_alpha);
        cJSON_AddItemToArray(views, v);
    }
    cJSON_AddItemToObject(root, "views", views);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    vw_status s = text ? vw_write_file(path, text, strlen(text), err) : vw_error_set(err, VW_ERR_NOMEM, path, "json");
    free(text);
    return s;
}
