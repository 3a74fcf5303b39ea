/* world.h: the Veggie World (vegetable instances) and how it is built from Gaussians (build.c;
 * docs/method.md "From Gaussian to vegetable").
 *
 * From Gaussians to vegetables in three steps, a header each:
 *   select.h     which Gaussians become vegetables: opacity threshold, axis-aligned and oriented
 *                crop boxes, size limits, automatic subject isolation (isolate.h, with outliers.h
 *                and components.h), an optional target count that keeps the most important
 *                Gaussians (never "every n-th");
 *   world.h      (build.c) each kept Gaussian -> one instance of its vegetable v = veggie[i] with the
 *                matched axis permutation perm[i] (veggie/axis_perm.h): placed at the mean, vegetable
 *                axis p_j onto the Gaussian's axis j, one axis flipped for odd permutations so the
 *                rotation is proper, sized to k standard deviations (uniform or per axis);
 *   scale_auto.h the default k, chosen by matching the vegetables' coverage to the splat's alpha.
 *
 * An instance maps a vegetable's canonical (local) frame to the world:
 *   x_world = pos + rot * (scale .* x_local)      rot row-major, det +1.
 */
#ifndef VW_WORLD_H
#define VW_WORLD_H

#include <stdint.h>

#include "core/assignment.h"
#include "core/gaussians.h"
#include "core/status.h"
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

/* How the renderer lights the world (and the exports ask their clients to):
 *   sun      a sun with shadows and a sky with ambient occlusion (render.h): the vegetables' own
 *            colours, shaded as objects in daylight;
 *   capture  no light of ours: a vegetable's radiance is its albedo. Under a colour mode that takes
 *            the photos' colours (tint, mix) the light the photos were taken in is in those colours
 *            already, and lighting them again darkens the sides our sun does not reach. */
typedef enum vw_light { VW_LIGHT_SUN, VW_LIGHT_CAPTURE, VW_LIGHT_COUNT } vw_light;

extern const char *const vw_light_name[VW_LIGHT_COUNT];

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
    float *tint;               /* [n][3] linear gain on each instance's vertex colours (color.h: the
                                  colour modes); NULL: the vegetables' own colours */
    char color[24];            /* the colour mode's name ("tint", "mix:0.5") when tint is set, else "" */
    vw_light light;            /* VW_LIGHT_SUN unless set */
} vw_world;

typedef struct vw_build_options {
    float k; /* half-extent in standard deviations; 0: VW_K_DEFAULT */
    vw_scale_mode scale;
} vw_build_options;

/* What a world is built from. */
typedef struct vw_world_source {
    const vw_gaussians *g;
    const vw_assignment *assign; /* veggie [g->n] (negative: no vegetable, skipped) and perm [g->n]
                                    (0..5; perm NULL: identity); assign NULL: vegetable 0, identity */
    const int *keep;             /* [n_keep] indices into g; NULL: every Gaussian */
    int n_keep;
    const vw_catalog *catalog; /* the world keeps a pointer: it must outlive the world */
} vw_world_source;

/* Builds one instance per kept Gaussian of src. Fails on a vegetable index outside the catalog or a
 * permutation > 5, naming the Gaussian. Non-finite means or scales are skipped (counted in
 * *n_skipped when not NULL). o NULL: the defaults. */
vw_status vw_world_build(vw_world *w, int *n_skipped, const vw_world_source *src, const vw_build_options *o,
                         vw_error *err);
void vw_world_free(vw_world *w);

/* The instance transform of one Gaussian (the core of vw_world_build, exposed for tests):
 * quat wxyz (any norm), sigma = standard deviations, extents = the vegetable's box size, perm 0..5. */
void vw_instance_place(float rot[9], float scale[3], double *distortion, const float quat[4], const float sigma[3],
                       const float extents[3], int perm, float k, vw_scale_mode mode);

/* Recomputes w->lo, w->hi from the instances and the catalog's mesh bounds. */
void vw_world_update_bounds(vw_world *w);

#endif
