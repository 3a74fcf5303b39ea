/* train_run.h: the training stage of a run, as `veggie train`, `veggie demo` and any one-shot run
 * call it: DATA -> RUN/{config.json, metrics.csv, checkpoint.bin, splat.ply, eval.json, eval/}.
 *
 * vw_run_train loads the posed scene (with the --max-memory check before any photo), chooses the
 * initial Gaussians (--init-points, else the dataset's points, else a points3D.ply beside it, else
 * random in a cube about the cameras' focus), caps the Gaussian count by the memory limit, writes
 * config.json (every option by its command-line name, and the values resolved from them), trains,
 * and writes the outputs. With `resume` set it goes on from RUN/checkpoint.bin (removing the
 * temporaries an interrupted write left); vw_run_train_resume_options reads RUN/config.json into
 * the options first, so the saved options are the defaults the caller's own settings override.
 *
 * Progress and notes go to `log` ("veggie train: ..." lines); nothing is printed to stdout.
 */
#ifndef VW_PIPELINE_TRAIN_RUN_H
#define VW_PIPELINE_TRAIN_RUN_H

#include <signal.h>
#include <stdio.h>

#include "core/status.h"
#include "pipeline/options.h"
#include "pipeline/run_folder.h"
#include "train/train.h"

#define VW_RUN_INIT_BOX_FRACTION 0.32            /* the random cube's half-side over the cameras' median distance */
#define VW_RUN_INIT_POINTS_BESIDE "points3D.ply" /* a point cloud the dataset ships beside it */
/* Random starts: VW_RUN_INIT_RAY_SHARE of them on the training views' pixel rays, from the cube
 * out to VW_RUN_INIT_RAY_DEPTH times its chord, coloured by the pixel; the rest uniform in the
 * cube. 2000 steps from 100k random starts, held-out PSNR, all in the cube -> all on the rays to
 * 1, 4, 8, 16 chords: the fox (1/8, no points3D.ply) 23.77 -> 14.95, 21.01, 28.12, 30.48 dB (31.46
 * from its points); the phone demo scene (30k starts) 19.39 -> 14.76, 26.04, 26.67; the COLMAP
 * figurine (1/4, no points) 12.51 -> 12.39, 13.97, 15.49, 16.37 (17.46 from its points). At 16
 * chords, a share of 1, 0.75, 0.5 on the rays: the figurine 16.13, 14.02, 13.03; the lego (1/2,
 * black around it; 24.06 in the cube alone) 22.34 (1 at 8 chords), 24.22, 24.49; the fox 29.72,
 * 29.47, 29.69; the phone scene 27.23, 26.93, 26.89. 0.75: every scene above the
 * cube alone. */
#define VW_RUN_INIT_RAY_DEPTH 16.0f
#define VW_RUN_INIT_RAY_SHARE 0.75f

typedef struct vw_run_train_options {
    const char *run;         /* RUN: the folder written (-o) */
    const char *resume;      /* RUN to go on from (its checkpoint.bin); the run folder unless `run` is set */
    const char *data;        /* the posed scene (transforms.json, a nerfstudio or COLMAP folder) */
    int downscale;           /* photos at 1/downscale of their size */
    int holdout_every;       /* every Nth view held out when the data names no split; -1: none */
    int threads;             /* 0: every online CPU */
    const char *init_points; /* a PLY point cloud to start from; NULL: the policy above */
    int init_random;         /* random points when there is no point cloud */
    const char *max_memory;  /* "2G", "512M": caps the Gaussian count, refuses photos that do not fit; NULL: none */
    const char *assets;      /* vegetable assets instead of the built-in catalog */
    int no_eval_images;      /* no side-by-side PNGs in RUN/eval/ */
    vw_train_options train;  /* catalog, run_dir, progress and interrupt are set by vw_run_train */
    const volatile sig_atomic_t *interrupt; /* set by a signal handler: checkpoint and stop; may be NULL */
    FILE *log;                              /* NULL: silent */
} vw_run_train_options;

/* The defaults: vw_train_defaults, downscale 1, every 8th view held out, 100000 random points. */
void vw_run_train_defaults(vw_run_train_options *o);

/* The table of the options above, by their command-line names (`veggie train`, config.json). */
#define VW_RUN_TRAIN_N_OPTS 51
extern const vw_opt vw_run_train_opts[VW_RUN_TRAIN_N_OPTS];

/* Applies RUN/config.json's options to o (but -o, --resume and --stop-after) and keeps the file in
 * cfg, which must outlive o's strings. Refuses a folder that is not a run, saying what one holds. */
vw_status vw_run_train_resume_options(vw_run_train_options *o, vw_run_config *cfg, const char *run, vw_error *err);

typedef struct vw_run_train_result {
    long step;        /* the last step done */
    int iterations;   /* the run's length */
    int finished;     /* 1: step == iterations and the outputs are written; 0: stopped (--stop-after) */
    double seconds;   /* training wall time, resumes included */
    int n_gaussians;  /* at the end */
    int n_eval;       /* held-out views evaluated */
    float psnr, ssim; /* their means (when n_eval > 0) */
} vw_run_train_result;

/* Trains RUN from DATA (or goes on with it). VW_ERR_INTERRUPTED after a signal, with the checkpoint
 * written; VW_OK with finished 0 when stop_after stopped it. */
vw_status vw_run_train(vw_run_train_result *res, const vw_run_train_options *o, vw_error *err);

#endif
