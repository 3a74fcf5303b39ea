/* cmd_render.c: `veggie render INPUT`: the render stage (pipeline/render_run.h) from the command
 * line: the Veggie World from orbit paths or the dataset's cameras, to PNG frames, a GIF and an MP4. */
#include <stddef.h>
#include <stdio.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "pipeline/render_run.h"

static const vw_opt_group render_groups[] = {VW_OPT_GROUP(vw_run_render_opts, 0),
                                             VW_OPT_GROUP(vw_run_world_opts, offsetof(vw_run_render_options, world))};

int vw_cmd_render(int argc, char **argv) {
    vw_run_render_options o, defaults;
    vw_run_render_defaults(&o);
    defaults = o;
    const vw_cmd_spec spec = {"render",
                              "INPUT [options]   (INPUT: a veggie splat .ply or a run folder)",
                              "Render the Veggie World: turntables (PNG, GIF, MP4) or the dataset's views.",
                              render_groups,
                              2,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &o, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    o.log = stderr;
    vw_run_render_result r;
    vw_error err;
    if (vw_run_render(&r, args.positional[0], &o, &err) != VW_OK) return vw_cli_fail("render", err.msg);
    double t = r.seconds > 0 ? r.seconds : 1;
    printf("%d %s to %s/ in %.2f s (%.3f s a frame, %.1f Mrays/s)%s%s\n", r.n,
           o.views == VW_RUN_VIEWS_ORBIT ? "orbit frames" : "dataset views", r.outdir, r.seconds,
           r.seconds / (r.n ? r.n : 1), r.rays / 1e6 / t, r.gif ? ", turntable.gif" : "",
           r.mp4 ? ", turntable.mp4" : "");
    return 0;
}
