/* train_internal.h: the parts of the training stage (train_run.c) kept in their own files. */
#ifndef VW_PIPELINE_TRAIN_INTERNAL_H
#define VW_PIPELINE_TRAIN_INTERNAL_H

#include "pipeline/train_run.h"
#include "train/dataset.h"

/* Initial Gaussians (train_init.c): --init-points, else the dataset's points, else a points3D.ply
 * beside the dataset, else random on the training views' pixel rays (train/init.h vw_init_rays,
 * from a cube around the cameras' focus out to VW_RUN_INIT_RAY_DEPTH of its chord), coloured by
 * the training photos; d is loaded (its held-out photos are never read). */
vw_status vw_run_initial_gaussians(vw_gaussians *g, const vw_run_train_options *o, const vw_dataset *d, vw_error *err);

/* The memory limit (train_memory.c): the check before any photo is loaded (a
 * vw_dataset_options.before_images; user: a vw_run_memory_check), the Gaussian cap once they are,
 * and the estimates printed. */
typedef struct vw_run_memory_check {
    int downscale;
    double limit; /* bytes */
} vw_run_memory_check;

vw_status vw_run_images_fit(const vw_scene *scene, void *user, vw_error *err);
/* Lowers o->densify.max_gaussians to what `limit` allows for the loaded photos; refuses when n0
 * initial Gaussians do not fit. */
vw_status vw_run_memory_cap(vw_train_options *o, const vw_dataset *ds, double limit, const char *limit_text, int n0,
                            FILE *log, vw_error *err);
void vw_run_print_estimate(FILE *log, const vw_image *images, int n_views, int n0, int n_max);
void vw_run_print_peak(FILE *log, const vw_trainer *t);

#endif
