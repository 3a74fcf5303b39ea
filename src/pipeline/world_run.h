/* world_run.h: the world stage of a run: INPUT (a veggie splat .ply, or a run folder with its
 * splat.ply) -> the vegetables assigned (by shape now when the splat has none, as `veggie veggify`
 * would) -> the selection (opacity, crop, size, budget, isolation with the dataset's cameras) ->
 * the hull scale k (given, or chosen against the splat's alpha on the dataset's views) -> the
 * world of placed vegetable instances, and its up axis (world/upright.h). A run folder names its
 * dataset in config.json: without --data the world takes the cameras from there; a --data whose
 * views are not the run's is refused. `veggie render`, `veggie export` and `veggie eval` start
 * here; so does anything that chains the stages.
 */
#ifndef VW_PIPELINE_WORLD_RUN_H
#define VW_PIPELINE_WORLD_RUN_H

#include <stdio.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "data/splat_ply.h"
#include "pipeline/options.h"
#include "veggie/catalog.h"
#include "world/select.h"
#include "world/color.h"
#include "world/upright.h"
#include "world/world.h"

typedef struct vw_run_world_options {
    const char *assets;       /* vegetable assets instead of the built-in catalog */
    const char *data;         /* a dataset: its cameras (isolation, auto-k, up); NULL: none */
    const char *crop;         /* "x0,y0,z0,x1,y1,z1": keep the means inside; NULL: none */
    const char *obox;         /* "cx,cy,cz,rx,ry,rz,hx,hy,hz": an oriented box; NULL: none */
    const char *color;        /* the colour mode, "own" (NULL), "tint" or "mix:W" (world/color.h) */
    float k;                  /* half-extent in standard deviations; 0: VW_K_DEFAULT */
    float opacity_min;        /* keep opacity >= this */
    float size_min, size_max; /* largest sigma bounds; 0: none */
    float isolate_radius;     /* 0: automatic */
    int scale_mode;           /* vw_scale_mode */
    int max_instances;        /* 0: no budget */
    int isolate, threads, auto_k;
    int keep_hidden; /* keep the Gaussians none of the cameras shows (splat/visibility.h) */
    int light;       /* VW_RUN_LIGHT_*: the world's light (world.h vw_light) */
    int color_from;  /* VW_RUN_COLOR_FROM_*: where tint and mix take each instance's colour */
    float flatten;   /* tint and mix: the share of the vegetables' contrast taken out (world/color.h) */
    const char *run; /* the run folder a splat file (INPUT) came from (veggie view's checkpoints): its
                        dataset, training size, held-out rule and background, as for the folder
                        itself; NULL: INPUT alone */
} vw_run_world_options;

/* --light: auto is capture under a colour mode that takes the scene's colours (tint, mix), sun
 * under own. */
enum { VW_RUN_LIGHT_AUTO, VW_RUN_LIGHT_SUN, VW_RUN_LIGHT_CAPTURE };
/* --color-from: photos fits the colours to the run's training photos (render/color_fit.h) when
 * there is a dataset, else takes the Gaussians'; splat always takes the Gaussians'. */
enum { VW_RUN_COLOR_FROM_PHOTOS, VW_RUN_COLOR_FROM_SPLAT };

/* The defaults: opacity_min the trainer's prune threshold, everything else off or automatic. */
void vw_run_world_defaults(vw_run_world_options *o);

#define VW_RUN_WORLD_N_OPTS 19
extern const vw_opt vw_run_world_opts[VW_RUN_WORLD_N_OPTS];

typedef struct vw_run_world {
    vw_splat splat;
    vw_catalog catalog;
    vw_scene scene; /* n_views == 0 when no data */
    int has_scene;
    vw_world world;
    vw_select_stats sel;
    int *keep, n_keep;       /* the selection: indices into splat.g */
    float up[3];             /* vw_choose_up: the support plane's normal, else the cameras' mean up, else +z */
    vw_up_source up_from;    /* which of those */
    float camera_tilt_deg;   /* the angle between up and the cameras' mean up (0 without cameras) */
    const char *data;        /* the dataset used: --data, else the run's (config.json); NULL for none */
    int run_downscale;       /* the run's --downscale (its training size); 0 when the input is no run */
    int run_holdout_every;   /* the run's --holdout-every (0: the default) */
    float run_background[3]; /* the run's --background (white when the input is no run) */
    int fitted;              /* 1: the colours were fitted to the photos (color_fit.h) */
    char data_path[VW_PATH_MAX];
    /* When --data is a split of the run's dataset (its transforms_test.json, say): the run's whole
     * dataset, from which the world is still made (selection, up, k, colours), so that it is the
     * same world whichever of its views are shown; scene and data stay the views to show. */
    vw_scene run_scene;
    int has_run_scene;
    char run_data_path[VW_PATH_MAX];
    float k;                            /* the hull scale used */
    vw_color_options color;             /* the colour mode (world.tint holds its gains) */
    char color_name[VW_COLOR_NAME_MAX]; /* "own", "tint", "mix:0.5" */
    char input[VW_PATH_MAX];
} vw_run_world;

/* Builds the world; the summary (counts dropped, k, isolation) goes to log (may be NULL). A world
 * with no instance left is an error naming the input. w is to be freed either way. */
vw_status vw_run_world_build(vw_run_world *w, const char *input, const vw_run_world_options *o, vw_pool *pool,
                             FILE *log, vw_error *err);
void vw_run_world_free(vw_run_world *w);

/* sub gets the selected Gaussians of w's splat (the world's subject), in order. */
vw_status vw_run_world_subject(vw_gaussians *sub, const vw_run_world *w, vw_error *err);

#endif
