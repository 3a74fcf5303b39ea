/* cmd_process.c: `veggie process PHOTOS_OR_VIDEO -o DATA`: structure from motion with COLMAP
 * (capture.h does the work), then what came of it. */
#include <stddef.h>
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

typedef struct process_cli {
    const char *out;
    vw_process_options o;
} process_cli;

#define P(field) offsetof(process_cli, field)
static const vw_opt process_opts[] = {
    {"output", 'o', VW_OPT_STRING, P(out), "DATA", "the COLMAP workspace to write (images/, sparse/0)", 0, 0, NULL, 0},
    {"matcher", 0, VW_OPT_CHOICE, P(o.matcher), "M",
     "auto: exhaustive for photos up to 300, sequential for videos and larger sets",
     .choices = "auto|exhaustive|sequential"},
    {"camera-model", 0, VW_OPT_CHOICE, P(o.camera_model), "M",
     "auto: OPENCV for wide lenses (EXIF 35 mm focal < 30), else SIMPLE_RADIAL",
     .choices = "auto|simple_radial|opencv|pinhole"},
    {"per-image-camera", 0, VW_OPT_FLAG, P(o.per_image_camera), NULL,
     "a camera per image (zoom, several cameras) instead of one shared", 0, 0, NULL, 0},
    {"feature-size", 0, VW_OPT_INT, P(o.feature_size), "PX", "longest image side SIFT sees", 64, 16384, NULL, 0},
    {"max-features", 0, VW_OPT_INT, P(o.max_features), "N", "SIFT features per image", 64, 1e6, NULL, 0},
    {"overlap", 0, VW_OPT_INT, P(o.overlap), "N", "sequential matching: the next N images", 1, 1000, NULL, 0},
    {"frames", 0, VW_OPT_INT, P(o.frames), "N", "video: frames to keep", 2, 100000, NULL, 0},
    {"candidates", 0, VW_OPT_INT, P(o.candidates), "N", "video: frames looked at per frame kept, the sharpest kept", 1,
     100, NULL, 0},
    {"downscales", 0, VW_OPT_INT, P(o.downscales), "N", "also write images_2 ... images_{2^N}", 0, 6, NULL, 0},
    {"threads", 'j', VW_OPT_INT, P(o.threads), "N", "COLMAP's threads (0: every core)", 0, 1024, NULL, 0},
    {"overwrite", 0, VW_OPT_FLAG, P(o.overwrite), NULL, "replace DATA if it exists (only once the new one is done)", 0,
     0, NULL, 0},
};
static const vw_opt_group process_groups[] = {VW_OPT_GROUP(process_opts, 0)};

int vw_cmd_process(int argc, char **argv) {
    process_cli c = {0};
    vw_process_defaults(&c.o);
    const process_cli defaults = c;
    const vw_cmd_spec spec = {"process",
                              "PHOTOS_OR_VIDEO -o DATA [options]",
                              "Camera poses for a folder of photos or a video with COLMAP (structure from motion): "
                              "writes a COLMAP workspace that veggie train reads. Needs colmap (and ffmpeg for "
                              "video): sudo apt-get install colmap ffmpeg",
                              process_groups,
                              1,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &c, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    if (!c.out) return vw_cli_fail("process", "-o DATA is required (the folder to write)");
    c.o.progress = stderr;
    vw_process_result r;
    vw_error err;
    if (vw_process_run(&r, args.positional[0], c.out, &c.o, &err) != VW_OK) return vw_cli_fail("process", err.msg);
    print_result(&r, c.out);
    return 0;
}
