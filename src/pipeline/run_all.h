/* run_all.h: the whole pipeline in one call (`veggie run INPUT -o OUT`): from a folder of photos,
 * a video or a posed dataset (anything `veggie train` reads) to a Veggie World with its turntable,
 * its dataset views, its exported files, its evaluation and its report.
 *
 * Stages, in order, each one of the pipeline's own (no command is run as a process):
 *   process    photos or a video -> OUT/data, a COLMAP workspace (capture/capture.h); a posed
 *              dataset is used where it is and this stage does not apply
 *   train      OUT/data (or INPUT) -> OUT/run, a run folder (train_run.h)
 *   turntable  OUT/run/render/turntable.gif and .mp4 (and frame_NNNN.png) (render_run.h)
 *   views      OUT/run/render/views/ and compare/: the dataset's cameras
 *   export     OUT/export/: world.glb, instances.ply, prototypes/, build_scene.py (export_run.h)
 *   eval       OUT/run/eval.json, veggie_eval.json (eval_run.h); without held-out views (a lone
 *              transforms_train.json, --holdout-every -1) there is nothing to measure against: the
 *              stage says so, its stamp records it, and the report says "not evaluated"
 *   report     OUT/run/report.html with every stage's time (report/run_report.h)
 * The world of every stage after training is the subject alone: isolation on (world/isolate.h),
 * with the run's own dataset for its cameras, in the colour mode of o->world.color; the pantry
 * (o->world.assets) is training's and the world's. Their stamps name both when not the defaults,
 * so another --color reruns the world stages and not training, another --assets training too.
 *
 * Resumable. A stage is finished when its outputs exist and OUT/stamps/<stage> holds the settings
 * it ran with (one line, written after its outputs). A rerun skips finished stages; a stage whose
 * stamp is missing, or whose settings changed, runs again, and so does every stage after it (their
 * stamps are removed before it starts, so a run killed then never takes their old outputs for
 * new ones). Training interrupted (a signal, a kill) goes on from OUT/run/checkpoint.bin (written
 * every tenth of the run and at the interruption) when OUT/stamps/train.plan says it was started
 * with the same settings, else it starts over.
 */
#ifndef VW_PIPELINE_RUN_ALL_H
#define VW_PIPELINE_RUN_ALL_H

#include <signal.h>
#include <stdio.h>

#include "capture/capture.h"
#include "core/fileio.h"
#include "core/status.h"
#include "pipeline/options.h"
#include "pipeline/train_run.h"
#include "pipeline/world_run.h"

typedef enum vw_run_preset_id { VW_RUN_PRESET_QUICK, VW_RUN_PRESET_DEFAULT, VW_RUN_PRESET_BEST } vw_run_preset_id;
enum { VW_RUN_PRESET_COUNT = 3 };

/* What a preset sets; an option given explicitly (non-zero) wins over it. */
typedef struct vw_run_preset {
    const char *name;
    int iterations;    /* training steps */
    int max_side;      /* photos downscaled by the smallest power of two that brings their long side to this */
    int max_gaussians; /* the trainer's cap on the Gaussian count */
    int frames, frame_size, spp; /* the turntable; spp also for the dataset views and the evaluation */
} vw_run_preset;
extern const vw_run_preset vw_run_presets[VW_RUN_PRESET_COUNT];

typedef enum vw_run_stage {
    VW_STAGE_PROCESS,
    VW_STAGE_TRAIN,
    VW_STAGE_TURNTABLE,
    VW_STAGE_VIEWS,
    VW_STAGE_EXPORT,
    VW_STAGE_EVAL,
    VW_STAGE_REPORT,
    VW_STAGE_COUNT
} vw_run_stage;
extern const char *const vw_run_stage_name[VW_STAGE_COUNT];

typedef struct vw_run_all_options {
    int preset;                                                  /* vw_run_preset_id */
    int iterations, downscale, max_gaussians, frames, size, spp; /* 0: the preset's */
    int threads;                                                 /* 0: every core */
    int no_mp4;                                                  /* no turntable.mp4 even with ffmpeg */
    const char *max_memory;                                      /* the trainer's --max-memory; NULL: none */
    int holdout_every;          /* every Nth view held out when the data names no split; -1: none (no eval stage) */
    vw_process_options process; /* photos and video (threads: the above) */
    /* The world's --color and --assets (the CLI takes those rows of vw_run_world_opts), for every
     * stage after training; --assets for training too (its vegetables are the pantry's). The
     * other fields are the stages' own. */
    vw_run_world_options world;
    const volatile sig_atomic_t *interrupt; /* set: training checkpoints and stops, another stage stops when done */
    FILE *log;                              /* progress and notes; NULL: silent */
} vw_run_all_options;

void vw_run_all_defaults(vw_run_all_options *o);

#define VW_RUN_ALL_N_OPTS 13
extern const vw_opt vw_run_all_opts[VW_RUN_ALL_N_OPTS];

enum { VW_RUN_STAGE_NOT_NEEDED, VW_RUN_STAGE_RAN, VW_RUN_STAGE_SKIPPED };

typedef struct vw_run_all_result {
    int stage[VW_STAGE_COUNT]; /* VW_RUN_STAGE_* */
    double seconds[VW_STAGE_COUNT];
    int failed;                /* the stage that failed (when the call did not return VW_OK) */
    vw_run_train_result train; /* when training ran */
    int resumed;               /* training went on from its checkpoint (the log says from which step) */
    char data[VW_PATH_MAX], run[VW_PATH_MAX], export_dir[VW_PATH_MAX];
} vw_run_all_result;

/* Runs (or finishes) every stage for INPUT into OUT. OUT must be absent, empty or an earlier
 * `veggie run`'s folder. VW_ERR_INTERRUPTED when training was interrupted, its checkpoint
 * written; any other failure's message names the file and the problem. */
vw_status vw_run_all(vw_run_all_result *res, const char *input, const char *out, const vw_run_all_options *o,
                     vw_error *err);

#endif
