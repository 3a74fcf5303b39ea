/* world.h: from Gaussians to vegetable instances (docs/method.md "From Gaussian to vegetable").
 *
 * Three steps, one file each:
 *   select.c     which Gaussians become vegetables: opacity threshold, axis-aligned and oriented
 *                crop boxes, size limits, automatic subject isolation, an optional target count
 *                that keeps the most important Gaussians (never "every n-th");
 *   build.c      each kept Gaussian -> one instance of its vegetable v = veggie[i] with the matched
 *                axis permutation perm[i] (veggie/axis_perm.h): placed at the mean, vegetable axis
 *                p_j onto the Gaussian's axis j, one axis flipped for odd permutations so the
 *                rotation is proper, sized to k standard deviations (uniform or per axis);
 *   scale_auto.c the default k, chosen by matching the vegetables' coverage to the splat's alpha.
 *
 * An instance maps a vegetable's canonical (local) frame to the world:
 *   x_world = pos + rot * (scale .* x_local)      rot row-major, det +1.
 */
#ifndef VW_WORLD_H
#define VW_WORLD_H

#include <stdint.h>

#include "core/gaussians.h"
#include "core/status.h"
#include "data/scene.h"
#include "veggie/catalog.h"

typedef enum vw_scale_mode {
    VW_SCALE_UNIFORM, /* one factor for all three axes: the vegetable keeps its shape (default) */
    VW_SCALE_AXIS,    /* one factor per axis: the vegetable's box fits the Gaussian exactly */
    VW_SCALE_MODE_COUNT
} vw_scale_mode;

extern const char *const vw_scale_mode_name[VW_SCALE_MODE_COUNT];

/* The default hull scale: a vegetable's half-extent along each axis is k standard deviations.
 * 1.5 by measurement (bench/bench_scale_k.c): the k at which a vegetable's mean silhouette area
 * (256 random directions) equals the alpha mass 2*pi*s_a*s_b of an opaque Gaussian of its own
 * shape is 1.39 (peach) to 1.81 (carrot) over the built-in sixteen, mean 1.51, median 1.46
 * (a sphere: sqrt 2). */
#define VW_K_DEFAULT 1.5f

typedef struct vw_instance {
    float pos[3];   /* world position of the vegetable's box centre (the Gaussian's mean) */
    float rot[9];   /* row-major proper rotation: column c is local axis c in the world */
    float scale[3]; /* factor per local axis */
    int32_t veggie; /* catalog index */
    uint8_t rgb[3]; /* the Gaussian's own (degree 0) colour, sRGB; the exports carry it */
    uint8_t perm;   /* the permutation it was placed with */
} vw_instance;

typedef struct vw_world {
    int n;
    vw_instance *inst;         /* [n] */
    const vw_catalog *catalog; /* not owned: must outlive the world */
    float lo[3], hi[3];        /* bounds of the instances' world boxes (empty world: lo > hi) */
    double mean_distortion;    /* mean over instances of max(scale)/min(scale) - 1 that per-axis
                                  scaling applies (0 for uniform), or that uniform scaling leaves
                                  between the Gaussian's and the vegetable's box (see build.c) */
} vw_world;

typedef struct vw_build_options {
    float k; /* half-extent in standard deviations; 0: VW_K_DEFAULT */
    vw_scale_mode scale;
} vw_build_options;

/* Builds one instance per index in keep [n_keep] (indices into g). veggie [g->n] (catalog index;
 * negative: no vegetable, skipped) and perm [g->n] (0..5; NULL: identity). keep may be NULL for
 * all Gaussians. Fails on a vegetable index outside the catalog or a permutation > 5, naming the
 * Gaussian. Non-finite means or scales are skipped (counted in *n_skipped when not NULL). */
vw_status vw_world_build(vw_world *w, int *n_skipped, const vw_gaussians *g, const int16_t *veggie, const uint8_t *perm,
                         const int *keep, int n_keep, const vw_catalog *c, const vw_build_options *o, vw_error *err);
void vw_world_free(vw_world *w);

/* The instance transform of one Gaussian (the core of vw_world_build, exposed for tests):
 * quat wxyz (any norm), sigma = standard deviations, extents = the vegetable's box size, perm 0..5. */
void vw_instance_place(float rot[9], float scale[3], double *distortion, const float quat[4], const float sigma[3],
                       const float extents[3], int perm, float k, vw_scale_mode mode);

/* Recomputes w->lo, w->hi from the instances and the catalog's mesh bounds. */
void vw_world_update_bounds(vw_world *w);

/* --- selection (select.c) --- */

typedef struct vw_select_options {
    float opacity_min; /* keep sigmoid(opacity logit) >= this; 0: keep all */
    int has_crop;      /* axis-aligned crop box on the means */
    float crop_lo[3], crop_hi[3];
    int has_obox; /* oriented crop box: centre, rotation (row-major, columns = box axes),
                     half sizes */
    float obox_center[3], obox_rot[9], obox_half[3];
    float size_min, size_max; /* limits on the largest standard deviation; 0: none */
    int max_instances;        /* > 0: keep the most important this many (opacity * volume^(2/3)) */
    int isolate;              /* automatic subject isolation (isolate.c, vw_isolate) */
    float isolate_radius;     /* > 0: the kept sphere's radius about the subject's centre; 0: chosen
                                 automatically */
    float outlier_std;        /* statistical outlier removal threshold in standard deviations of
                                 the mean neighbour distance; 0: VW_OUTLIER_STD_DEFAULT */
} vw_select_options;

/* Statistical outlier removal (PCL's SOR filter): a point is a floater when its mean distance to
 * its VW_OUTLIER_NEIGHBOURS nearest neighbours exceeds the mean of that over all points by more
 * than this many standard deviations. 2 is PCL's usual setting. */
#define VW_OUTLIER_STD_DEFAULT 2.0f
#define VW_OUTLIER_NEIGHBOURS 8

typedef struct vw_select_stats {
    int n_in;
    int n_no_veggie;  /* veggie < 0 */
    int n_opacity;    /* removed by the opacity threshold */
    int n_crop;       /* removed by a crop box */
    int n_size;       /* removed by size limits */
    int n_unseen;     /* isolation: removed as seen by too few views */
    int n_region;     /* isolation: removed as outside the subject's sphere */
    int n_background; /* isolation: removed as on or behind the background plane */
    int n_pieces;     /* isolation: removed as small separate pieces */
    float piece_cell; /* isolation: the grid cell the pieces were found on */
    int n_outlier;    /* isolation: removed as floaters */
    int n_budget;     /* removed by max_instances */
    int n_kept;
    int n_hits;      /* isolation: surface hits in the views' central cells */
    float center[3]; /* isolation: the subject's centre (median of the hits) */
    float extent;    /* isolation: the hits' quantile distance to the centre */
    float radius;    /* isolation: the kept sphere's radius (0: no cameras, no sphere) */
    int has_plane;   /* isolation: a background plane was found and cut */
    float plane[4];  /* its n.x + d = 0, the subject on the positive side */
} vw_select_stats;

/* Fills keep [g->n] (caller-allocated) with the kept indices in increasing order, *n_keep their
 * count. veggie may be NULL (then no vegetable filter). cams [n_cams] may be NULL / 0. stats may be
 * NULL. Fails only on bad options (an inverted crop box, a negative size) or memory. */
vw_status vw_select(int *keep, int *n_keep, vw_select_stats *stats, const vw_gaussians *g, const int16_t *veggie,
                    const vw_camera *cams, int n_cams, const vw_select_options *o, vw_error *err);

/* Automatic subject isolation (isolate.c, whose header says how and why): narrows keep [*n]
 * (indices into g) in place, in increasing order, to the subject the cameras [n_cams] look at,
 * and adds to st's isolation counts and fields. Without cameras (NULL or n_cams < 2) only the
 * floaters go. radius > 0 sets the sphere's radius; outlier_std 0: VW_OUTLIER_STD_DEFAULT. */
vw_status vw_isolate(int *keep, int *n, vw_select_stats *st, const vw_gaussians *g, const vw_camera *cams, int n_cams,
                     float radius, float outlier_std, vw_error *err);

/* Statistical outlier removal (outliers.c) over pts [m][3]: out[i] = 1 marks a floater;
 * median_knn (NULL: not wanted) gets the median over the points of their mean distance to their
 * VW_OUTLIER_NEIGHBOURS nearest (0 for m <= that). Returns 0, or -1 without memory. */
int vw_outliers(uint8_t *out, float *median_knn, const float *pts, int m, float n_std);

/* Connected components (components.c) of pts [m][3] on a grid of cubes of side `cell`: two points
 * are connected when their cubes touch (26-neighbourhood). label [m] gets 0..*n_labels-1, and
 * sizes (NULL, or room for m) the points per label. Returns 0, or -1 without memory. */
int vw_components(int *label, int *n_labels, int *sizes, const float *pts, int m, float cell);

/* Least-squares point nearest all the cameras' optical axes (returns -1 when they are all
 * parallel or n_cams < 2, else 0). */
int vw_cameras_focus(float focus[3], const vw_camera *cams, int n_cams);

/* Importance used by max_instances: opacity * (sx*sy*sz)^(2/3). */
float vw_gaussian_importance(const vw_gaussians *g, int i);

/* --- automatic k (scale_auto.c) --- */

/* The k at which the vegetable's mean projected silhouette area over n_dirs random directions
 * (seeded) equals the alpha mass 2*pi*s_a*s_b of an opaque Gaussian with standard deviations sigma
 * seen from the same directions, with the vegetable placed as vw_instance_place does. Silhouettes are
 * rasterised on a grid of `grid` x `grid` cells. */
float vw_k_area_match(const vw_mesh *mesh, const float extents[3], const float sigma[3], int perm, vw_scale_mode mode,
                      int n_dirs, int grid, unsigned seed);

#endif
