/* dataset.h: a dataset in memory as training and evaluation use it: the scene, its photos loaded
 * (downscaled, undistorted, composited over the background), and the vw_train_data view of them.
 * `veggie train` and `veggie eval` both load through here. The struct owns everything in it. */
#ifndef VW_DATASET_H
#define VW_DATASET_H

#include <stdio.h>

#include "core/pool.h"
#include "core/status.h"
#include "data/image.h"
#include "data/scene.h"
#include "train/train.h"

typedef struct vw_dataset_options {
    int holdout_every; /* as vw_scene_options */
    int downscale;     /* as vw_image_load_options; 0: 1 */
    float background[3];
    int held_out_only; /* 1: keep only the views that are not VW_SPLIT_TRAIN (evaluation) */
    FILE *progress;    /* the memory estimate and loading progress; NULL: silent */
    /* Called once the scene is read, before any photo is loaded (a memory check); NULL: none. */
    vw_status (*before_images)(const vw_scene *scene, void *user, vw_error *err);
    void *user;
} vw_dataset_options;

typedef struct vw_dataset {
    vw_scene scene;
    vw_image *images;   /* [scene.n_views] */
    vw_camera *cams;    /* [scene.n_views] at the loaded size, undistorted */
    vw_split *split;    /* [scene.n_views] */
    const char **names; /* [scene.n_views], pointing into the scene */
    vw_train_data data; /* the trainer's view of the above */
} vw_dataset;

/* Fails, naming the path, when the dataset has no images (or, with held_out_only, no held-out
 * views). */
vw_status vw_dataset_load(vw_dataset *d, const char *path, const vw_dataset_options *o, vw_pool *pool, vw_error *err);
void vw_dataset_free(vw_dataset *d);

/* The training views of d into cams and photos [scene.n_views] (copies of its structs, the
 * photos' pixels shared); returns their count. */
int vw_dataset_training_views(vw_camera *cams, vw_image *photos, const vw_dataset *d);

#endif
