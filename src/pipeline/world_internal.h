/* world_internal.h: what the world stage's files share (world_run.c, world_color_fit.c): the
 * run's training photos, which both the colour fit and the likeness choice of k read. */
#ifndef VW_PIPELINE_WORLD_INTERNAL_H
#define VW_PIPELINE_WORLD_INTERNAL_H

#include "pipeline/world_run.h"
#include "train/dataset.h"

#define VW_FIT_LONG_SIDE 640

/* The views the world is made from and their dataset: the run's whole dataset when --data is a
 * split of it (world_run.h run_scene), else the dataset's. */
static inline const vw_scene *vw__run_world_scene(const vw_run_world *w) {
    return w->has_run_scene ? &w->run_scene : &w->scene;
}
static inline const char *vw__run_world_data(const vw_run_world *w) {
    return w->has_run_scene ? w->run_data_path : w->data;
}

/* w's dataset loaded at the run's size, held-out rule and background, as training loaded it (for a
 * splat that is no run's, photos at most VW_FIT_LONG_SIDE pixels on their long side). */
vw_status vw__run_world_photos(vw_dataset *d, const vw_run_world *w, vw_pool *pool, vw_error *err);

/* Refits the world's colour gains (a colour mode's: tint or mix) to d's training photos
 * (render/color_fit.h); sets w->fitted. */
vw_status vw__run_world_fit_colors(vw_run_world *w, const vw_dataset *d, vw_pool *pool, FILE *log, vw_error *err);

#endif
