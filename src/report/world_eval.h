/* world_eval.h: the Veggie World against the photos and the splat on held-out views.
 *
 * Per view: the world is ray traced with `transparent` on (render.h), so its coverage is its
 * alpha; the splat is rasterised (raster.h) for its alpha. The silhouette IoU compares the two
 * alphas thresholded at VW_SILHOUETTE_ALPHA; SSIM and PSNR compare the world, composited over the
 * photos' background, with the photo (SSIM as the trainer's loss computes it: 11x11 Gaussian
 * window); on the subject mask also the mean colour difference in CIE Lab (the likeness of colour,
 * which PSNR mixes with brightness). Optionally writes photo | splat | Veggie World PNGs.
 */
#ifndef VW_WORLD_EVAL_H
#define VW_WORLD_EVAL_H

#include "core/gaussians.h"
#include "core/pool.h"
#include "core/status.h"
#include "data/image.h"
#include "render/render.h"
#include "splat/raster.h"

typedef struct vw_world_eval_view {
    float iou;          /* silhouette IoU, world against the selected splat (subject) */
    float ssim, psnr;   /* world over the background against the photo, the whole frame */
    float mask_share;   /* the subject mask's share of the frame: the selected splat's alpha > VW_SILHOUETTE_ALPHA */
    float mask_psnr;    /* PSNR over the mask's pixels */
    float mask_ssim;    /* SSIM over the mask's bounding box (both images cropped to it); 0 for an empty mask */
    float mask_delta_e; /* mean CIE76 colour difference (Lab, D65) over the mask's pixels; 0 for an empty mask */
    float coverage;     /* mean alpha of the world */
    float splat_alpha;  /* mean alpha of the splat */
} vw_world_eval_view;

typedef struct vw_world_eval {
    int n;
    vw_world_eval_view *views;
    float mean_iou, mean_ssim, mean_psnr;
    float mean_mask_psnr, mean_mask_ssim, mean_mask_delta_e; /* over the views whose mask is not empty */
    char color[24]; /* the world's colour mode (world/color.h), "own" when empty; written as "color" */
    char light[16]; /* the world's light (world.h vw_light_name), "sun" when empty */
    int fitted;     /* 1: its colours were fitted to the photos (render/color_fit.h); written as "colors_from":
                       "photos", else "splat" (tint, mix) or "own" */
    float k;        /* the hull scale it was built with (0: not recorded) */
    float flatten;  /* the share of the vegetables' contrast taken out (world/color.h); written when > 0 */
    double seconds;
} vw_world_eval;

typedef struct vw_world_eval_input {
    vw_renderer *renderer;       /* the Veggie World */
    const vw_gaussians *splat;   /* for the middle panel */
    const vw_gaussians *subject; /* the splat under the world's own selection, for the silhouette and the mask;
                                    NULL: splat */
    int sh_degree;
    const vw_camera *cams;    /* [n] pinhole (undistorted), at the photos' size */
    const vw_image *photos;   /* [n] composited over background */
    const char *const *names; /* [n] view names, for the PNGs; may be NULL */
    int n;
    float background[3];
    vw_render_options render; /* transparent is forced on */
    const char *png_dir;      /* NULL: no images */
} vw_world_eval_input;

vw_status vw_world_eval_views(vw_world_eval *out, const vw_world_eval_input *in, vw_pool *pool, vw_error *err);
void vw_world_eval_free(vw_world_eval *e);

/* veggie_eval.json: {"color", "light", "colors_from", "k", ("flatten",) "mean_iou", "mean_ssim", "mean_psnr",
 * "mean_mask_psnr", "mean_mask_ssim", "mean_mask_delta_e", "seconds", "views": [{"name", "iou", "ssim", "psnr",
 * "mask_share", "mask_psnr", "mask_ssim", "mask_delta_e", "coverage", "splat_alpha"}]}, atomically. */
vw_status vw_world_eval_write_json(const char *path, const vw_world_eval *e, const char *const *names, vw_error *err);

#endif
