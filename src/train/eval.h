/* eval.h: a splat against held-out photos: PSNR and SSIM per view and their means, eval.json, and
 * side-by-side PNGs (photo | render | error).
 *
 * Renders are clamped to [0, 1] before the metrics, as 3DGS's evaluation does. SSIM is the
 * trainer's (loss.h: 11x11 Gaussian window, sigma 1.5). The error panel shows the mean absolute
 * difference over the channels, times VW_EVAL_ERROR_GAIN, in grey.
 */
#ifndef VW_EVAL_H
#define VW_EVAL_H

#include "core/gaussians.h"
#include "core/pool.h"
#include "core/status.h"
#include "splat/raster.h"
#include "train/loss.h"
#include "train/train_data.h"

#define VW_EVAL_ERROR_GAIN 4.0f /* so that a 1/16 error is a quarter grey */

/* One evaluation of a run's history (eval.json's "history", the trainer's evals). */
typedef struct vw_eval_point {
    long step;
    double seconds;
    int n_gaussians;
    float psnr, ssim; /* means over the held-out views */
} vw_eval_point;

typedef struct vw_eval_view_result {
    int view; /* index into the data's views */
    float psnr, ssim, l1;
} vw_eval_view_result;

typedef struct vw_eval_result {
    long step;
    int n_gaussians;
    int n;
    vw_eval_view_result *views;
    float mean_psnr, mean_ssim, mean_l1;
    double ms_per_view; /* render time */
} vw_eval_result;

/* Work buffers an evaluation may borrow (a trainer's, between steps) instead of allocating its
 * own second set beside them. */
typedef struct vw_eval_scratch {
    vw_raster *raster; /* replaces pool for the rasterizer */
    vw_raster_tape *tape;
    vw_loss_tape *loss;
} vw_eval_scratch;

/* Evaluates g on the listed views. png_dir: where "<i>_<name>.png" side-by-sides go (created;
 * i the view's position in `views`, three digits), or NULL for none. scratch: buffers to use, or NULL for the
 * evaluation's own. */
vw_status vw_eval_views(vw_eval_result *r, const vw_gaussians *g, const vw_train_data *d, const int *views, int n,
                        int sh_degree, const float background[3], const char *png_dir, vw_pool *pool,
                        vw_eval_scratch *scratch, vw_error *err);
void vw_eval_result_free(vw_eval_result *r);

/* eval.json: {"step", "gaussians", "mean_psnr", "mean_ssim", "mean_l1", "views": [{"name", "psnr",
 * "ssim", "l1"}], "history": [{"step", "seconds", "gaussians", "psnr", "ssim"}]}, atomically. */
vw_status vw_eval_write_json(const char *path, const vw_eval_result *r, const vw_train_data *d,
                             const vw_eval_point *history, int n_history, vw_error *err);

#endif
