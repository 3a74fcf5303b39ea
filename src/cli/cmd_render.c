/* cmd_render.c: `veggie render INPUT`: the render stage (pipeline/render_run.h) from the command
 * line: the Veggie World from orbit paths or the dataset's cameras, to PNG frames, a GIF and an MP4.
 * `veggie render --assemble DIR` joins frames rendered in pieces (--frame-range) into the turntable. */
#include <stddef.h>
#include <stdio.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "pipeline/render_run.h"
#include "report/frames_out.h"

typedef struct render_cli {
    vw_run_render_options o;
    const char *assemble;
} render_cli;

#define C(field) offsetof(render_cli, field)
static const vw_opt assemble_opts[] = {
    {"assemble", 0, VW_OPT_STRING, C(assemble), "DIR",
     "join DIR/frame_*.png into turntable.gif and .mp4 (--gif / --mp4: only that one; --fps); no INPUT", 0, 0, NULL, 0},
};
static const vw_opt_group render_groups[] = {VW_OPT_GROUP(vw_run_render_opts, C(o)), VW_OPT_GROUP(assemble_opts, 0),
                                             VW_OPT_GROUP(vw_run_world_opts, C(o.world))};

/* Both files unless --gif or --mp4 names one (the MP4 only when ffmpeg is there). */
static int assemble(const render_cli *c) {
    const vw_run_render_options *o = &c->o;
    int gif = o->gif || !o->mp4, mp4 = o->mp4 || (!o->gif && vw_ffmpeg_available()), n;
    vw_error err;
    if (vw_frames_assemble(&n, c->assemble, gif, mp4, o->fps, &err) != VW_OK) return vw_cli_fail("render", err.msg);
    printf("%d frames of %s joined into%s%s\n", n, c->assemble, gif ? " turntable.gif" : "",
           mp4 ? (gif ? " and turntable.mp4" : " turntable.mp4") : "");
    return 0;
}

int vw_cmd_render(int argc, char **argv) {
    render_cli c = {0}, defaults;
    vw_run_render_defaults(&c.o);
    defaults = c;
    const vw_cmd_spec spec = {"render",
                              "INPUT [options]   (INPUT: a veggie splat .ply or a run folder; or --assemble DIR)",
                              "Render the Veggie World: turntables (PNG, GIF, MP4) or the dataset's views.",
                              render_groups,
                              3,
                              0,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &c, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    if (c.assemble) return args.n_positional ? vw_cli_fail("render", "--assemble DIR takes no INPUT") : assemble(&c);
    if (!args.n_positional) {
        fprintf(stderr, "veggie render: INPUT is required (a veggie splat .ply or a run folder)\n");
        vw_args_print_help(&spec, &defaults, stderr);
        return 2;
    }
    vw_run_render_options *o = &c.o;
    o->log = stderr;
    vw_run_render_result r;
    vw_error err;
    if (vw_run_render(&r, args.positional[0], o, &err) != VW_OK) return vw_cli_fail("render", err.msg);
    double t = r.seconds > 0 ? r.seconds : 1;
    printf("%d %s to %s/ in %.2f s (%.3f s a frame, %.1f Mrays/s)%s%s\n", r.n,
           o->views == VW_RUN_VIEWS_ORBIT ? "orbit frames" : "dataset views", r.outdir, r.seconds,
           r.seconds / (r.n ? r.n : 1), r.rays / 1e6 / t, r.gif ? ", turntable.gif" : "",
           r.mp4 ? ", turntable.mp4" : "");
    if (o->frame_range)
        printf("frames %d to %d; once every piece is there: veggie render --assemble %s\n", r.first, r.first + r.n - 1,
               r.outdir);
    return 0;
}
