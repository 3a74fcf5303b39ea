/* select.h: which Gaussians become vegetables (select.c). Filters run in a fixed order: vegetable,
 * opacity, crop boxes, size, automatic subject isolation (isolate.h), then the budget.
 */
#ifndef VW_WORLD_SELECT_H
#define VW_WORLD_SELECT_H

#include "core/assignment.h"
#include "core/gaussians.h"
#include "core/status.h"
#include "data/scene.h"
#include "world/isolate.h"
#include "world/outliers.h"

typedef struct vw_select_options {
    float opacity_min; /* keep sigmoid(opacity logit) >= this; 0: keep all */
    int has_crop;      /* axis-aligned crop box on the means */
    float crop_lo[3], crop_hi[3];
    int has_obox; /* oriented crop box: centre, rotation (row-major, columns = box axes),
                     half sizes */
    float obox_center[3], obox_rot[9], obox_half[3];
    float size_min, size_max; /* limits on the largest standard deviation; 0: none */
    int max_instances;        /* > 0: keep the most important this many (opacity * volume^(2/3)) */
    int keep_hidden;          /* 1: keep the Gaussians none of the cameras shows (splat/visibility.h); 0: with
                                 cameras they go */
    int isolate;              /* automatic subject isolation (isolate.h, vw_isolate) */
    float isolate_radius;     /* > 0: the kept sphere's radius about the subject's centre; 0: chosen
                                 automatically */
    float outlier_std;        /* statistical outlier removal threshold in standard deviations of
                                 the mean neighbour distance (outliers.h); 0: VW_OUTLIER_STD_DEFAULT */
} vw_select_options;

/* Isolation also drops a Gaussian whose largest sigma exceeds this share of the subject's radius:
 * on trained splats of the demo, the fox and the figurine (from points and from random starts) the
 * largest kept is 0.05-0.18 of it, the 99.9th percentile 0.03-0.08. */
#define VW_SUBJECT_SIZE_MAX 0.25f

typedef struct vw_select_stats {
    int n_in;
    int n_no_veggie; /* veggie < 0 */
    int n_hidden;    /* shown by none of the cameras */
    int n_opacity;   /* removed by the opacity threshold */
    int n_crop;      /* removed by a crop box */
    int n_size;      /* removed by size limits */
    int n_giant;     /* removed by isolation as too large for the subject (VW_SUBJECT_SIZE_MAX) */
    int n_budget;    /* removed by max_instances */
    int n_kept;
    vw_isolate_stats iso; /* what isolation removed and found */
} vw_select_stats;

/* Fills keep [g->n] (caller-allocated) with the kept indices in increasing order, *n_keep their
 * count. assign [g->n] may be NULL (then no vegetable filter). cams [n_cams] may be NULL / 0.
 * stats may be NULL. Fails only on bad options (an inverted crop box, a negative size) or memory. */
vw_status vw_select(int *keep, int *n_keep, vw_select_stats *stats, const vw_gaussians *g, const vw_assignment *assign,
                    const vw_camera *cams, int n_cams, const vw_select_options *o, vw_error *err);

/* Importance used by max_instances: opacity * (sx*sy*sz)^(2/3). */
float vw_gaussian_importance(const vw_gaussians *g, int i);

#endif
