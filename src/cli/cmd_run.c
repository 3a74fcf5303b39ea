/* cmd_run.c: `veggie run INPUT -o OUT`: the whole pipeline (pipeline/run_all.h) from the command
 * line, for a folder of photos, a video or a posed dataset; a rerun skips the finished stages and
 * an interrupted one goes on from its training checkpoint. */
#include <stddef.h>
#include <stdio.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/progress.h"
#include "pipeline/run_all.h"

typedef struct run_cli {
    const char *out;
    vw_run_all_options o;
} run_cli;

static const vw_opt out_opts[] = {
    {"output", 'o', VW_OPT_STRING, offsetof(run_cli, out), "OUT", "the folder for everything (required)", 0, 0, NULL,
     0},
};
static const vw_opt_group run_groups[] = {
    VW_OPT_GROUP(out_opts, 0), VW_OPT_GROUP(vw_run_all_opts, offsetof(run_cli, o)),
    VW_OPT_GROUP_ONLY(vw_run_world_opts, offsetof(run_cli, o.world), "assets|color")};

static void print_result(const vw_run_all_result *r, double seconds) {
    int ran = 0, skipped = 0;
    for (int k = 0; k < VW_STAGE_COUNT; k++)
        ran += r->stage[k] == VW_RUN_STAGE_RAN, skipped += r->stage[k] == VW_RUN_STAGE_SKIPPED;
    char dur[32];
    vw_format_duration(dur, sizeof dur, seconds);
    printf("veggie run done in %s (%d stage%s run, %d done earlier%s): open %s/report.html; turntable "
           "%s/render/turntable.gif, world %s/world.glb\n",
           dur, ran, ran == 1 ? "" : "s", skipped,
           r->stage[VW_STAGE_EVAL] == VW_RUN_STAGE_NOT_NEEDED ? "; not evaluated: no held-out views" : "", r->run,
           r->run, r->export_dir);
}

int vw_cmd_run(int argc, char **argv) {
    run_cli c = {0}, defaults;
    vw_run_all_defaults(&c.o);
    defaults = c;
    const vw_cmd_spec spec = {"run",
                              "INPUT -o OUT [options]   (INPUT: a folder of photos, a video or a posed dataset)",
                              "The whole pipeline in one command: poses (COLMAP) when INPUT has none, training, the "
                              "subject's Veggie World, a turntable (GIF, MP4), the dataset views, export, evaluation "
                              "and report, into OUT. A rerun skips the finished stages; an interrupted one goes on "
                              "from its last training checkpoint.",
                              run_groups,
                              3,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &c, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    if (!c.out) {
        fprintf(stderr, "veggie run: -o OUT is required\n");
        vw_args_print_help(&spec, &defaults, stderr);
        return 2;
    }
    const char *input = args.positional[0];
    c.o.log = stderr;
    c.o.interrupt = vw_cli_catch_interrupts();
    double t0 = vw_time_now();
    vw_run_all_result r;
    vw_error err;
    vw_status s = vw_run_all(&r, input, c.out, &c.o, &err);
    vw_cli_release_interrupts();
    if (s == VW_OK) {
        print_result(&r, vw_time_now() - t0);
        return 0;
    }
    if (r.failed >= 0)
        fprintf(stderr, "veggie run: %s: %s\n", vw_run_stage_name[r.failed], err.msg);
    else
        vw_cli_fail("run", err.msg);
    if (s == VW_ERR_INTERRUPTED) fprintf(stderr, "veggie run: go on with: veggie run %s -o %s\n", input, c.out);
    return s == VW_ERR_INTERRUPTED ? 130 : 1;
}
