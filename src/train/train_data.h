/* train_data.h: the views a run learns from and is evaluated on, as the trainer (train.h) and the
 * evaluation (eval.h) both read them; the caller owns the cameras and images. */
#ifndef VW_TRAIN_DATA_H
#define VW_TRAIN_DATA_H

#include "data/image.h"
#include "data/scene.h"

/* Image i matches camera i (same size). */
typedef struct vw_train_data {
    int n_views;
    const vw_camera *cams;
    const vw_image *images;
    const vw_split *split;    /* [n_views]: TRAIN views train; TEST (else VAL) views evaluate */
    const char *const *names; /* [n_views] for eval.json and the PNGs; may be NULL */
    float extent;             /* vw_scene_extent */
} vw_train_data;

#endif
