/* capture.h: from a folder of photos or a video to a posed dataset (veggie process).
 *
 * COLMAP (Debian's colmap 3.8, CPU SIFT) does the structure from motion; ffmpeg splits videos.
 * Both are real dependencies driven as separate processes (spawn.h), not re-implemented. Stages:
 *
 *   input    photos copied into OUT/images (EXIF orientation applied, exif.h), or a video split
 *            into candidate frames of which the sharpest of each run of neighbours is kept
 *            (sharpness.h) as OUT/images/frame_<video frame number>.png
 *   features colmap feature_extractor: one camera shared by every image (unless the sizes differ
 *            or per_image_camera), model SIMPLE_RADIAL or OPENCV (vw_capture_pick_model)
 *   matching colmap exhaustive_matcher or sequential_matcher (vw_capture_pick_matcher)
 *   mapping  colmap mapper into OUT/colmap/sparse/N; the model with the most registered images
 *            becomes OUT/sparse/0 (the others stay where COLMAP wrote them)
 *   summary  colmap model_analyzer: registered images, points, mean reprojection error;
 *            OUT/process.json holds it with the images that did not register
 *
 * The result is a COLMAP workspace (images/, sparse/0) that vw_scene_load reads as it is.
 * COLMAP's own output goes to OUT/colmap/log.txt. Work happens in OUT.partial, renamed to OUT
 * when every stage has succeeded, so a failed run leaves no half-made dataset at OUT.
 */
#ifndef VW_CAPTURE_H
#define VW_CAPTURE_H

#include <stdio.h>

#include "core/status.h"

typedef enum vw_capture_matcher {
    VW_CAPTURE_MATCHER_AUTO,
    VW_CAPTURE_MATCHER_EXHAUSTIVE,
    VW_CAPTURE_MATCHER_SEQUENTIAL,
    VW_CAPTURE_MATCHER_COUNT
} vw_capture_matcher;
extern const char *const vw_capture_matcher_name[VW_CAPTURE_MATCHER_COUNT];

typedef enum vw_capture_model {
    VW_CAPTURE_MODEL_AUTO,
    VW_CAPTURE_MODEL_SIMPLE_RADIAL,
    VW_CAPTURE_MODEL_OPENCV,
    VW_CAPTURE_MODEL_PINHOLE,
    VW_CAPTURE_MODEL_COUNT
} vw_capture_model;
extern const char *const vw_capture_model_name[VW_CAPTURE_MODEL_COUNT]; /* COLMAP's names */

/* Photo sets up to this many images are matched exhaustively (every pair: n^2/2 pairs, ~2 min
 * for 300 images of 8k features on 2 cores); larger sets, and every video, sequentially (each
 * image with its `overlap` successors in name order, which is capture order for frames and for
 * most cameras' file names). */
#define VW_CAPTURE_EXHAUSTIVE_MAX 300
/* The 35 mm-equivalent focal length under which a lens counts as wide: phone main cameras
 * (24-28 mm) and wider, whose distortion needs OPENCV's k1 k2 p1 p2 rather than one k. */
#define VW_CAPTURE_WIDE_FOCAL_35MM 30

typedef struct vw_process_options {
    vw_capture_matcher matcher;
    vw_capture_model camera_model;
    int per_image_camera; /* 1: a camera per image (zoom, mixed phones) instead of one shared */
    int feature_size;     /* longest side SIFT sees, pixels (COLMAP's max_image_size) */
    int max_features;     /* per image */
    int overlap;          /* sequential matching: successors matched with each image */
    int frames;           /* video: frames kept */
    int candidates;       /* video: frames looked at per frame kept (the sharpest is kept) */
    int downscales;       /* also write images_2, images_4, ... up to 2^downscales (0: none) */
    int threads;          /* COLMAP's threads; 0: all cores */
    int overwrite;        /* 1: replace an existing OUT */
    FILE *progress;       /* NULL: silent */
} vw_process_options;

void vw_process_defaults(vw_process_options *o);

#define VW_CAPTURE_MAX_LISTED 8

typedef struct vw_process_result {
    int is_video;
    int n_given;      /* images handed to COLMAP */
    int n_registered; /* in the kept model */
    int n_models;     /* models the mapper made */
    long n_points;
    double mean_reproj_px; /* mean reprojection error of the kept model */
    int n_unregistered;
    char unregistered[VW_CAPTURE_MAX_LISTED][128]; /* the first few names */
    vw_capture_matcher matcher;                    /* as resolved */
    vw_capture_model camera_model;                 /* as resolved */
    int shared_camera;
    double seconds[5]; /* input, features, matching, mapping, summary */
} vw_process_result;

/* Runs every stage. input: a folder of photos (JPEG or PNG) or a video file. */
vw_status vw_process_run(vw_process_result *res, const char *input, const char *out_dir, const vw_process_options *o,
                         vw_error *err);

/* The rules behind "auto" (exposed for the tests and the docs). */
vw_capture_matcher vw_capture_pick_matcher(vw_capture_matcher asked, int is_video, int n_images);
/* focal_35mm: the first photo's EXIF value, 0 when unknown. */
vw_capture_model vw_capture_pick_model(vw_capture_model asked, int focal_35mm);

#endif
