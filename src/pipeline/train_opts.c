/* train_opts.c: the training stage's options: their defaults and their table (train_run.h). */
#include <stddef.h>

#include "data/scene.h"
#include "pipeline/train_run.h"
#include "veggie/regularizer.h"

void vw_run_train_defaults(vw_run_train_options *o) {
    *o = (vw_run_train_options){
        .downscale = 1, .holdout_every = VW_DEFAULT_HOLDOUT_EVERY, .init_random = VW_TRAIN_RANDOM_POINTS};
    vw_train_defaults(&o->train);
}

#define F(field) offsetof(vw_run_train_options, field)
#define T(field) offsetof(vw_run_train_options, train.field)
#define D(field) offsetof(vw_run_train_options, train.densify.field)
#define V(field) offsetof(vw_run_train_options, train.veggie.field)
#define HIDE VW_OPT_HIDE_DEFAULT
#define NOT_RESUMED (VW_OPT_NOT_RESUMED | VW_OPT_HIDE_DEFAULT)

_Static_assert(sizeof(vw_dropout) == sizeof(int), "--veggie-dropout is stored as an int");
_Static_assert(VW_DROPOUT_COUNT == 3, "--veggie-dropout lists the three rules of vw_dropout_name");

const vw_opt vw_run_train_opts[] = {
    {"output", 'o', VW_OPT_STRING, F(run), "RUN", "run folder to write (required unless --resume)",
     .flags = NOT_RESUMED},
    {"resume", 0, VW_OPT_STRING, F(resume), "RUN", "go on from RUN/checkpoint.bin with RUN/config.json's options",
     .flags = NOT_RESUMED},
    {"iterations", 'n', VW_OPT_INT, T(iterations), "N", "training steps", 1, 1e8, NULL, 0},
    {"downscale", 0, VW_OPT_INT, F(downscale), "F", "divide the images' size by F (1, 2, 4, 8 ...)", 1, 64, NULL, 0},
    {"threads", 'j', VW_OPT_INT, F(threads), "N", "threads (0: every online CPU)", 0, 256, NULL, 0},
    {"seed", 0, VW_OPT_U64, T(seed), "N", "random seed (views, splits, random init)", 0, 2147483647, NULL, 0},
    {"background", 0, VW_OPT_FLOAT3, T(background), "R,G,B", "background colour in [0,1]", 0, 1, NULL, 0},
    {"holdout-every", 0, VW_OPT_INT, F(holdout_every), "N",
     "hold out every Nth image when the data names no split (-1: none)", -1, 1e6, NULL, 0},
    {"init-points", 0, VW_OPT_STRING, F(init_points), "PLY", "start from this point cloud instead of the dataset's", 0,
     0, NULL, 0},
    {"init-random", 0, VW_OPT_INT, F(init_random), "N", "random points when there is no point cloud", 1, 1e8, NULL, 0},
    {"max-gaussians", 0, VW_OPT_INT, D(max_gaussians), "N", "hard cap on the Gaussian count", 1, 2e8, NULL, 0},
    {"max-memory", 0, VW_OPT_STRING, F(max_memory), "SIZE",
     "memory limit (2G, 512M): caps the Gaussian count, refuses images that do not fit", 0, 0, NULL, 0},
    {"sh-degree", 0, VW_OPT_INT, T(sh_degree), "D", "largest SH degree (0..3)", 0, 3, NULL, 0},
    {"sh-degree-every", 0, VW_OPT_INT, T(sh_degree_every), "N",
     "raise the SH degree every N steps (0: 1000, or a thirtieth of a shorter run)", 0, 1e8, NULL, 0},
    {"ssim-lambda", 0, VW_OPT_FLOAT, T(ssim_lambda), "W", "weight of 1-SSIM in the loss", 0, 1, NULL, 0},
    {"lr-means", 0, VW_OPT_FLOAT, T(lr[VW_G_MEANS]), "LR", "means' initial rate, times the scene extent", 1e-12, 10,
     NULL, 0},
    {"lr-means-final", 0, VW_OPT_FLOAT, T(lr_means_final), "LR", "means' final rate, times the extent", 1e-12, 10, NULL,
     0},
    {"lr-means-steps", 0, VW_OPT_INT, T(lr_means_steps), "N",
     "steps of the means' decay (0: the run's length, at least 30000)", 0, 1e8, NULL, 0},
    {"lr-scales", 0, VW_OPT_FLOAT, T(lr[VW_G_LOG_SCALES]), "LR", "log-scales' rate", 0, 10, NULL, 0},
    {"lr-quats", 0, VW_OPT_FLOAT, T(lr[VW_G_QUATS]), "LR", "quaternions' rate", 0, 10, NULL, 0},
    {"lr-opacity", 0, VW_OPT_FLOAT, T(lr[VW_G_OPACITY]), "LR", "opacity logits' rate", 0, 10, NULL, 0},
    {"lr-sh-dc", 0, VW_OPT_FLOAT, T(lr[VW_G_SH_DC]), "LR", "SH degree-0 rate", 0, 10, NULL, 0},
    {"lr-sh-rest", 0, VW_OPT_FLOAT, T(lr[VW_G_SH_REST]), "LR", "higher SH rate", 0, 10, NULL, 0},
    {"densify-from", 0, VW_OPT_INT, D(start_step), "STEP",
     "first refinement after this step (0: 500, or a fifth of a shorter run)", 0, 1e8, NULL, 0},
    {"densify-until", 0, VW_OPT_INT, D(stop_step), "STEP",
     "last refinement step (0: half the iterations, at most 15000; -1: never densify)", -1, 1e8, NULL, 0},
    {"densify-every", 0, VW_OPT_INT, D(refine_every), "N", "steps between refinements", 1, 1e8, NULL, 0},
    {"densify-grad", 0, VW_OPT_FLOAT, D(grad_threshold), "G", "mean screen-space gradient threshold", 0, 1, NULL, 0},
    {"densify-size", 0, VW_OPT_FLOAT, D(size_threshold), "F", "clone at or below F x extent, split above", 0, 10, NULL,
     0},
    {"split-count", 0, VW_OPT_INT, D(n_split), "N", "samples a split Gaussian becomes", 2, 16, NULL, 0},
    {"split-scale-div", 0, VW_OPT_FLOAT, D(split_scale_div), "F", "split samples' scales divided by F", 1, 100, NULL,
     0},
    {"prune-opacity", 0, VW_OPT_FLOAT, D(prune_opacity), "A", "prune below this opacity (-1: off)", -1, 1, NULL, 0},
    {"reset-opacity-every", 0, VW_OPT_INT, D(reset_every), "N",
     "reset opacities every N steps while refining (-1: off)", -1, 1e8, NULL, 0},
    {"reset-opacity", 0, VW_OPT_FLOAT, D(reset_opacity), "A", "the opacity a reset clamps to", 0.001, 0.999, NULL, 0},
    {"prune-world-scale", 0, VW_OPT_FLOAT, D(prune_world_scale), "F", "prune larger than F x extent (-1: off)", -1, 100,
     NULL, 0},
    {"prune-screen-size", 0, VW_OPT_FLOAT, D(prune_screen_size), "F", "prune wider than F x image size (-1: off)", -1,
     100, NULL, 0},
    {"prune-screen-until", 0, VW_OPT_INT, D(stop_screen_size_at), "STEP", "screen-size pruning stops here", 1, 1e8,
     NULL, 0},
    {"no-veggie", 0, VW_OPT_FLAG_OFF, T(use_veggie), NULL, "train without the veggie regularizer", 0, 0, NULL, 0},
    {"keep-hidden", 0, VW_OPT_FLAG, T(keep_hidden), NULL,
     "keep the Gaussians no training view shows (default: pruned every 1000 steps and at the end)", 0, 0, NULL, 0},
    {"veggie-weight", 0, VW_OPT_FLOAT, V(lambda), "L", "veggie regularizer weight lambda", 0, 1e6, NULL, 0},
    {"veggie-start", 0, VW_OPT_INT, V(start_step), "STEP", "first step with the regularizer (paper: 100)", 0, 1e8, NULL,
     0},
    {"veggie-rho", 0, VW_OPT_FLOAT, V(rho), "R", "dropout cap on one vegetable's share (paper: 1/6)", 0.001, 1, NULL,
     0},
    {"veggie-dropout", 0, VW_OPT_CHOICE, V(dropout), "RULE", "veggie dropout rule", .choices = "repeated|single|none"},
    {"veggie-color-weight", 0, VW_OPT_FLOAT, V(color_weight), "W", "colour-aware assignment weight (0: shape only)", 0,
     1e6, NULL, 0},
    {"veggie-tolerance", 0, VW_OPT_FLOAT, V(tolerance), "D", "a Gaussian fits its vegetable when D <= this", 0, 1e6,
     NULL, 0},
    {"assets", 0, VW_OPT_STRING, F(assets), "SPEC",
     "vegetables: builtin (the default sixteen), builtin:full (27), kenney:DIR (the food kit) or a folder of meshes", 0,
     0, NULL, 0},
    {"checkpoint-every", 0, VW_OPT_INT, T(checkpoint_every), "N",
     "write RUN/checkpoint.bin every N steps (-1: only at the end)", -1, 1e8, NULL, 0},
    {"eval-every", 0, VW_OPT_INT, T(eval_every), "N", "evaluate on the held-out views every N steps (0: at the end)", 0,
     1e8, NULL, 0},
    {"metrics-every", 0, VW_OPT_INT, T(metrics_every), "N", "a metrics.csv row every N steps", 1, 1e8, NULL, 0},
    {"stop-after", 0, VW_OPT_INT, T(stop_after), "N", "stop with a checkpoint after N steps (resume later)", 0, 1e8,
     .flags = NOT_RESUMED},
    {"no-eval-images", 0, VW_OPT_FLAG, F(no_eval_images), NULL, "skip the RUN/eval/*.png side-by-sides", 0, 0, NULL, 0},
    {"inject-nan-at", 0, VW_OPT_LONG, T(inject_nan_at), "STEP",
     "testing aid: poison step STEP's gradient with a NaN (the step is skipped)", 0, 1e8, .flags = HIDE},
};

/* Its size is declared in train_run.h: a row more or less is a compile error, here and there. */
_Static_assert(sizeof vw_run_train_opts / sizeof vw_run_train_opts[0] == VW_RUN_TRAIN_N_OPTS,
               "a new training option needs its row here, its default in vw_run_train_defaults and a test");
