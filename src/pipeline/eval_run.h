/* eval_run.h: the evaluation stage of a run: its held-out views (as config.json says it was
 * trained: the dataset, downscale, holdout, background) against the splat (eval.json, the eval/
 * side-by-sides as training names them, its history kept) and the Veggie World (veggie_eval.json,
 * eval_veggie/: silhouette IoU against the splat, SSIM and PSNR against the photos), then the run
 * report. The PNG folders are cleared first, so they hold this evaluation's images only.
 */
#ifndef VW_PIPELINE_EVAL_RUN_H
#define VW_PIPELINE_EVAL_RUN_H

#include <stdio.h>

#include "core/status.h"
#include "pipeline/world_run.h"

typedef struct vw_run_eval_options {
    vw_run_world_options world; /* world.data: another dataset than the run's */
    int spp;                    /* Veggie World samples per pixel; 0: the renderer's */
    int downscale;              /* 0: as trained */
    int no_images;              /* no eval/ and eval_veggie/ PNGs */
    FILE *log;                  /* NULL: silent */
} vw_run_eval_options;

void vw_run_eval_defaults(vw_run_eval_options *o);

vw_status vw_run_eval(const char *run, const vw_run_eval_options *o, vw_error *err);

#endif
