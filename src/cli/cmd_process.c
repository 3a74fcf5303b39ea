/* cmd_process.c: `veggie process PHOTOS_OR_VIDEO -o DATA`: structure from motion with COLMAP
 * (capture.h does the work), then what came of it. */
#include <stdio.h>

#include "capture/capture.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "core/progress.h"

static void print_result(const vw_process_result *r, const char *out) {
    char total[32];
    double t = 0;
    for (int k = 0; k < 5; k++)
        t += r->seconds[k];
    vw_format_duration(total, sizeof total, t);
    printf("%s: %d of %d images registered, %ld points, mean reprojection error %.2f px (%s camera%s, %s matching; "
           "%d model%s) in %s\n",
           out, r->n_registered, r->n_given, r->n_points, r->mean_reproj_px, vw_capture_model_name[r->camera_model],
           r->shared_camera ? ", shared" : "s, one per image", vw_capture_matcher_name[r->matcher], r->n_models,
           r->n_models == 1 ? "" : "s", total);
    if (r->n_unregistered > 0) {
        fprintf(stderr, "warning: %d image%s did not register (no pose, left out of training):", r->n_unregistered,
                r->n_unregistered == 1 ? "" : "s");
        for (int i = 0; i < r->n_unregistered && i < VW_CAPTURE_MAX_LISTED; i++)
            fprintf(stderr, " %s", r->unregistered[i]);
        fprintf(stderr, "%s\n", r->n_unregistered > VW_CAPTURE_MAX_LISTED ? " ... (all in process.json)" : "");
    }
    printf("next: veggie train %s -o RUN\n", out);
}

int vw_cmd_process(int argc, char **argv) {
    vw_process_options o;
    vw_process_defaults(&o);
    const char *out = NULL;
    int matcher = o.matcher, model = o.camera_model;
    const vw_opt opts[] = {
        {"output", 'o', VW_OPT_STRING, &out, "DATA", "the COLMAP workspace to write (images/, sparse/0)", 0, 0, NULL},
        {"matcher", 0, VW_OPT_CHOICE, &matcher, "M",
         "auto: exhaustive for photos up to 300, sequential for videos and larger sets", 0, 0,
         "auto|exhaustive|sequential"},
        {"camera-model", 0, VW_OPT_CHOICE, &model, "M",
         "auto: OPENCV for wide lenses (EXIF 35 mm focal < 30), else SIMPLE_RADIAL", 0, 0,
         "auto|simple_radial|opencv|pinhole"},
        {"per-image-camera", 0, VW_OPT_FLAG, &o.per_image_camera, NULL,
         "a camera per image (zoom, several cameras) instead of one shared", 0, 0, NULL},
        {"feature-size", 0, VW_OPT_INT, &o.feature_size, "PX", "longest image side SIFT sees (default 1600)", 64, 16384,
         NULL},
        {"max-features", 0, VW_OPT_INT, &o.max_features, "N", "SIFT features per image (default 8192)", 64, 1e6, NULL},
        {"overlap", 0, VW_OPT_INT, &o.overlap, "N", "sequential matching: the next N images (default 10)", 1, 1000,
         NULL},
        {"frames", 0, VW_OPT_INT, &o.frames, "N", "video: frames to keep (default 120)", 2, 100000, NULL},
        {"candidates", 0, VW_OPT_INT, &o.candidates, "N",
         "video: frames looked at per frame kept, the sharpest kept (default 3)", 1, 100, NULL},
        {"downscales", 0, VW_OPT_INT, &o.downscales, "N", "also write images_2 ... images_{2^N} (default 0)", 0, 6,
         NULL},
        {"threads", 'j', VW_OPT_INT, &o.threads, "N", "COLMAP's threads (0: every core)", 0, 1024, NULL},
        {"overwrite", 0, VW_OPT_FLAG, &o.overwrite, NULL, "replace DATA if it exists (only once the new one is done)",
         0, 0, NULL},
    };
    const vw_cmd_spec spec = {"process",
                              "PHOTOS_OR_VIDEO -o DATA [options]",
                              "Camera poses for a folder of photos or a video with COLMAP (structure from motion): "
                              "writes a COLMAP workspace that veggie train reads. Needs colmap (and ffmpeg for "
                              "video): sudo apt-get install colmap ffmpeg",
                              opts,
                              (int)(sizeof opts / sizeof opts[0]),
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    if (!out) return vw_cli_fail("process", "-o DATA is required (the folder to write)");
    o.matcher = (vw_capture_matcher)matcher;
    o.camera_model = (vw_capture_model)model;
    o.progress = stderr;
    vw_process_result r;
    vw_error err;
    if (vw_process_run(&r, args.positional[0], out, &o, &err) != VW_OK) return vw_cli_fail("process", err.msg);
    print_result(&r, out);
    return 0;
}
