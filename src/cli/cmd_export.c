/* cmd_export.c: `veggie export INPUT -o OUTDIR`: the export stage (pipeline/export_run.h) from the
 * command line: world.glb, instances.ply, prototypes/ and build_scene.py. */
#include <stddef.h>
#include <stdio.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "pipeline/export_run.h"

typedef struct export_cli {
    const char *out;
    vw_run_export_options o;
} export_cli;

static const vw_opt out_opts[] = {
    {"output", 'o', VW_OPT_STRING, offsetof(export_cli, out), "OUTDIR", "where the files go (required)", 0, 0, NULL, 0},
};
#define X(field) offsetof(vw_run_export_options, field)
static const vw_opt export_opts[] = {
    {"up", 0, VW_OPT_FLOAT3, X(up), "x,y,z", "world up for the Blender script (default: from --data, else +z)",
     .flags = VW_OPT_HIDE_DEFAULT},
    {"samples", 0, VW_OPT_INT, X(samples), "N", "Cycles samples the Blender script renders with (default 16)", 1,
     100000, .flags = VW_OPT_HIDE_DEFAULT},
    {"width", 0, VW_OPT_INT, X(width), "W", "the Blender script's render width (default 512)", 1, 16384,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"height", 0, VW_OPT_INT, X(height), "H", "the Blender script's render height (default 512)", 1, 16384,
     .flags = VW_OPT_HIDE_DEFAULT},
};
static const vw_opt_group export_groups[] = {VW_OPT_GROUP(out_opts, 0),
                                             VW_OPT_GROUP(export_opts, offsetof(export_cli, o)),
                                             VW_OPT_GROUP(vw_run_world_opts, offsetof(export_cli, o.world))};

int vw_cmd_export(int argc, char **argv) {
    export_cli c = {0}, defaults;
    vw_run_export_defaults(&c.o);
    defaults = c;
    const vw_cmd_spec spec = {"export",
                              "INPUT -o OUTDIR [options]   (INPUT: a veggie splat .ply or a run folder)",
                              "Export the Veggie World: glTF (EXT_mesh_gpu_instancing), instance PLY, Blender script.",
                              export_groups,
                              3,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &c, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    if (!c.out) {
        fprintf(stderr, "veggie export: -o OUTDIR is required\n");
        vw_args_print_help(&spec, &defaults, stderr);
        return 2;
    }
    c.o.log = stderr;
    vw_run_export_result r;
    vw_error err;
    if (vw_run_export(&r, args.positional[0], c.out, &c.o, &err) != VW_OK) return vw_cli_fail("export", err.msg);
    printf("exported %d instances of %d vegetables to %s/: world.glb, instances.ply, prototypes/, build_scene.py\n"
           "  Blender: blender -b --factory-startup --python %s/build_scene.py -- --out render.png\n",
           r.n_instances, r.n_vegetables, c.out, c.out);
    return 0;
}
