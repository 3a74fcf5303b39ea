/* train.h: the training loop of 3D Gaussian splatting with the veggie regularizer.
 *
 * One step: pick a training view at random (our own seeded PCG32), render it (raster.h), loss
 * 0.8 L1 + 0.2 (1 - SSIM) against the photo (loss.h), backward through the loss and the
 * rasterizer, add the veggie regularizer's gradient from its start step on (regularizer.h),
 * accumulate the screen-space gradients (densify.h), Adam with per-group rates (adam.h), then
 * densify / prune / reset on their schedule. The active SH degree rises by one every
 * sh_degree_every steps up to sh_degree.
 *
 * The whole state a run needs to go on (parameters, both moments, the step, the RNG, the
 * densification accumulators, the metrics and evaluation history) is in vw_trainer and is what a
 * checkpoint saves (checkpoint.c), so a resumed run computes exactly what the uninterrupted run
 * would have. Nothing here prints: progress goes to opt.progress (NULL: silent).
 *
 * The caller owns the data (cameras and images, see vw_train_data) and the pool.
 */
#ifndef VW_TRAIN_H
#define VW_TRAIN_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "core/gaussians.h"
#include "core/pool.h"
#include "core/status.h"
#include "data/image.h"
#include "data/scene.h"
#include "train/adam.h"
#include "train/densify.h"
#include "train/eval.h"
#include "train/loss.h"
#include "splat/raster.h"
#include "train/rng.h"
#include "train/train_data.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"

#define VW_TRAIN_ITERATIONS 30000 /* splatfacto / 3DGS */
#define VW_TRAIN_SH_DEGREE 3      /* splatfacto / 3DGS */
#define VW_TRAIN_SH_EVERY 1000    /* splatfacto / 3DGS: one SH degree more every 1000 steps of 30000 */
#define VW_TRAIN_SH_RUN_SHARE 30  /* a shorter run keeps the proportion: every iterations / 30 steps */
#define VW_TRAIN_CHECKPOINT_EVERY 2000
#define VW_TRAIN_METRICS_EVERY 10
#define VW_TRAIN_RANDOM_POINTS 100000 /* 3DGS's random init for NeRF-synthetic scenes */
#define VW_TRAIN_METRICS_MAX_VEGGIES 64

/* Hidden Gaussians (splat/visibility.h) go at refinements every this many steps, and at the end:
 * a pass over every training view costs about as much as that many training steps' forwards, a
 * few percent of the steps between two passes. */
#define VW_HIDDEN_PRUNE_EVERY 1000

/* Start from vw_train_defaults (the one place the defaults are set) and change what differs. Zero
 * is a value (sh_degree 0, ssim_lambda 0: L1 only, checkpoint_every 0: only at the end) except in
 * the four fields scheduled from the run's length, where 0 means "from iterations":
 * sh_degree_every, lr_means_steps, densify.start_step and densify.stop_step. */
typedef struct vw_train_options {
    int iterations;
    uint64_t seed;
    float background[3];
    int sh_degree;        /* the largest, 0..VW_SH_MAX_DEGREE */
    int sh_degree_every;  /* one degree more every this many steps; 0: a thirtieth of the run, at most 1000 */
    float ssim_lambda;    /* weight of (1 - SSIM); 0: L1 only */
    float lr[VW_G_COUNT]; /* per group; lr[VW_G_MEANS] is the initial means' rate before the extent */
    float lr_means_final;
    int lr_means_steps; /* the means' rate reaches lr_means_final here; 0: the run's length, at least
                           VW_LR_MEANS_STEPS (3DGS: a 1000-step run keeps 86% of the initial rate) */
    vw_densify_options densify;
    int use_veggie; /* 1: add the veggie regularizer (needs catalog) */
    vw_veggie_options veggie;
    const vw_catalog *catalog;
    int checkpoint_every; /* steps between checkpoints when run_dir is set; 0 or negative: only at the end */
    int metrics_every;    /* steps between metrics rows */
    int eval_every;       /* steps between evaluations on the held-out views; 0: only at the end */
    int stop_after;       /* > 0: stop (checkpointing) once this many steps are done, as if interrupted */
    const char *run_dir;  /* checkpoint.bin and metrics.csv go here; NULL: nowhere */
    FILE *progress;       /* NULL: silent */
    const volatile sig_atomic_t *interrupt; /* set by a signal handler: checkpoint and stop */
    int keep_hidden;    /* 1: keep the Gaussians no training view shows (splat/visibility.h); 0: prune them at the
                           refinements at multiples of VW_HIDDEN_PRUNE_EVERY and at the end of the run */
    long inject_nan_at; /* testing aid: > 0 poisons step inject_nan_at's gradient with a NaN (it
                           must be skipped, see vw_trainer_step); 0 in real runs */
} vw_train_options;

/* Every field's default (iterations 30000, SH degree 3, 3DGS's rates, splatfacto's densification,
 * the veggie regularizer on with vw_veggie_options_default, ...): the defines above, adam.h,
 * densify.h and regularizer.h. */
void vw_train_defaults(vw_train_options *o);

/* Derives the fields scheduled from the run's length where they are 0 (vw_trainer_init does it). */
void vw_train_options_resolve(vw_train_options *o);

typedef struct vw_metrics_row {
    long step;
    float loss, l1, ssim, psnr; /* of the step's training view */
    float veggie_loss;
    int n_gaussians, sh_degree;
    float lr_means;
    double seconds; /* wall time since the run began (resumes continue the clock) */
    int n_veggies;  /* 0 when the regularizer is off */
    int veggie_counts[VW_TRAIN_METRICS_MAX_VEGGIES];
    float max_share, mean_d, median_d, frac_fit, entropy_norm; /* vw_veggie_stats of the step */
} vw_metrics_row;

/* Where a step's time goes (wall seconds summed over the steps of this process, not saved). */
typedef enum vw_train_phase {
    VW_PHASE_FORWARD,  /* rasterizer forward */
    VW_PHASE_LOSS,     /* loss forward and backward */
    VW_PHASE_BACKWARD, /* rasterizer backward */
    VW_PHASE_VEGGIE,   /* regularizer */
    VW_PHASE_ADAM,     /* optimizer */
    VW_PHASE_DENSIFY,  /* accumulation and refinement */
    VW_PHASE_COUNT
} vw_train_phase;

extern const char *const vw_train_phase_name[VW_PHASE_COUNT];

typedef struct vw_trainer {
    vw_train_options opt; /* resolved */
    vw_train_data data;
    int *train_views, n_train;
    int *eval_views, n_eval;
    vw_pool *pool;
    /* state saved by checkpoints */
    long step;
    vw_rng rng;
    vw_gaussians params;
    vw_adam adam;
    vw_densify_state dens;
    vw_metrics_row *metrics;
    int n_metrics, cap_metrics;
    vw_eval_point *evals;
    int n_evals, cap_evals;
    double seconds; /* training wall time so far */
    /* work */
    vw_gaussians grads;
    float *d_mean2d;           /* [capacity][2] */
    float *d_rgb;              /* [h][w][3] of the largest view */
    vw_assignment veggie;      /* the regularizer's latest assignment */
    vw_veggie_ctx *veggie_ctx; /* the regularizer's work (NULL without use_veggie) */
    int work_capacity;
    unsigned char *finite_ok; /* [cap_finite] per-task results of the finite check */
    int cap_finite;
    vw_raster *raster; /* on pool */
    vw_raster_tape *tape;
    vw_loss_tape loss_tape;
    /* SH-rest coefficients (a prefix of the 15) that may have a non-zero gradient or Adam moment:
     * the most the active degree has reached (and whatever a checkpoint's moments hold). Beyond
     * it the gradients stay zero, so zeroing, the finite check and Adam skip them exactly. */
    int sh_rest_live;
    /* 1 when the whole gradient block (every row of its capacity) is +0: a fresh block, or the
     * last step's Adam consumed it (vw_adam_step_consume), so the next backward needs no zeroing */
    int grads_clean;
    vw_metrics_row last;  /* the latest step's figures */
    int last_skipped;     /* the latest step's update was skipped (non-finite loss or gradient) */
    long n_skipped;       /* skipped updates in this process (not saved) */
    long n_hidden_pruned; /* Gaussians pruned as hidden in this process (not saved) */
    long hidden_step;     /* the step of the last hidden-Gaussian pruning, -1 for none */
    double phase_seconds[VW_PHASE_COUNT];
} vw_trainer;

/* Sets up a run from initial Gaussians (copied). o is resolved into t->opt. data must outlive t. */
vw_status vw_trainer_init(vw_trainer *t, const vw_train_options *o, const vw_train_data *data, const vw_gaussians *init,
                          vw_pool *pool, vw_error *err);
void vw_trainer_free(vw_trainer *t);

/* One training step (t->step advances by one). When the loss or any gradient is NaN or infinite
 * the update is skipped: parameters, Adam moments and densification accumulators stay as the
 * previous step left them, t->last_skipped is set, one warning goes to vw_warn, and the step still
 * counts (so the schedule and the RNG go on as in a run without the fault). */
vw_status vw_trainer_step(vw_trainer *t, vw_error *err);

/* Steps until opt.iterations (or stop_after, or an interrupt: then VW_ERR_INTERRUPTED after a
 * checkpoint), with progress, metrics rows, evaluations every eval_every steps and checkpoints in
 * run_dir every checkpoint_every steps and at the end. */
vw_status vw_trainer_run(vw_trainer *t, vw_error *err);

/* The regularizer's assignment of the current parameters into t->veggie (with use_veggie; else
 * VW_ERR_ARG): what the splat is written with at the end of a run. */
vw_status vw_trainer_assign_veggies(vw_trainer *t, vw_error *err);

/* The active SH degree at the current step. */
int vw_trainer_sh_degree(const vw_trainer *t);

/* The trainer's held-out views at its current state (eval.h), in the trainer's own tapes (scratch
 * between steps: the next step rebuilds them), so an evaluation during training adds no peak memory. */
vw_status vw_trainer_eval(vw_eval_result *r, vw_trainer *t, const char *png_dir, vw_error *err);

/* Checkpoints (checkpoint.c): the saved state above, in one binary file written atomically, with a
 * checksum. Reading replaces t's state; the Gaussian count may differ from t's. */
vw_status vw_checkpoint_write(const char *path, const vw_trainer *t, vw_error *err);
vw_status vw_checkpoint_read(vw_trainer *t, const char *path, vw_error *err);

/* metrics.csv of the rows so far, atomically. */
vw_status vw_metrics_write_csv(const char *path, const vw_trainer *t, vw_error *err);

#endif
