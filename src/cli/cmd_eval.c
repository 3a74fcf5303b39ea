/* cmd_eval.c: `veggie eval RUN`: the evaluation stage (pipeline/eval_run.h) from the command line:
 * the splat and the Veggie World on the run's held-out views; eval.json, veggie_eval.json, report.html. */
#include <stddef.h>
#include <stdio.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "pipeline/eval_run.h"

#define E(field) offsetof(vw_run_eval_options, field)
static const vw_opt eval_opts[] = {
    {"spp", 0, VW_OPT_INT, E(spp), "N", "Veggie World samples per pixel (default 16)", 1, 256,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"downscale", 0, VW_OPT_INT, E(downscale), "F", "photos at 1/F size (default: as trained)", 1, 64,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"no-images", 0, VW_OPT_FLAG, E(no_images), NULL, "skip the eval/ and eval_veggie/ side-by-side PNGs", 0, 0, NULL,
     0},
};
static const vw_opt_group eval_groups[] = {VW_OPT_GROUP(eval_opts, 0), VW_OPT_GROUP(vw_run_world_opts, E(world))};

int vw_cmd_eval(int argc, char **argv) {
    vw_run_eval_options o, defaults;
    vw_run_eval_defaults(&o);
    defaults = o;
    const vw_cmd_spec spec = {"eval",
                              "RUN [options]",
                              "Evaluate a run on its held-out views: the splat (PSNR, SSIM) and the Veggie World "
                              "(silhouette IoU against the splat, SSIM and PSNR against the photos); rewrites "
                              "eval.json, veggie_eval.json and report.html. --data overrides the run's dataset.",
                              eval_groups,
                              2,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &o, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    o.log = stderr;
    const char *run = args.positional[0];
    vw_error err;
    if (vw_run_eval(run, &o, &err) != VW_OK) return vw_cli_fail("eval", err.msg);
    printf("wrote %s/eval.json, %s/veggie_eval.json and %s/report.html\n", run, run, run);
    return 0;
}
