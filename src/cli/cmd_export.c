/* cmd_export.c: `veggie export INPUT -o OUTDIR`: world.glb, instances.ply, prototypes/ and
 * build_scene.py (export.h). */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "cli/args.h"
#include "pipeline/world_run.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "export/export.h"

typedef struct export_cli {
    const char *out;
    int samples, width, height;
    float up[3];
    vw_run_world_options wo;
} export_cli;

#define X(field) offsetof(export_cli, field)
static const vw_opt export_opts[] = {
    {"output", 'o', VW_OPT_STRING, X(out), "OUTDIR", "where the files go (required)", 0, 0, NULL, 0},
    {"up", 0, VW_OPT_FLOAT3, X(up), "x,y,z", "world up for the Blender script (default: from --data, else +z)",
     .flags = VW_OPT_HIDE_DEFAULT},
    {"samples", 0, VW_OPT_INT, X(samples), "N", "Cycles samples the Blender script renders with (default 16)", 1,
     100000, .flags = VW_OPT_HIDE_DEFAULT},
    {"width", 0, VW_OPT_INT, X(width), "W", "the Blender script's render width (default 512)", 1, 16384,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"height", 0, VW_OPT_INT, X(height), "H", "the Blender script's render height (default 512)", 1, 16384,
     .flags = VW_OPT_HIDE_DEFAULT},
};
static const vw_opt_group export_groups[] = {VW_OPT_GROUP(export_opts, 0), VW_OPT_GROUP(vw_run_world_opts, X(wo))};

int vw_cmd_export(int argc, char **argv) {
    export_cli cli, defaults;
    memset(&cli, 0, sizeof cli);
    vw_run_world_defaults(&cli.wo);
    defaults = cli;
    const vw_cmd_spec spec = {"export",
                              "INPUT -o OUTDIR [options]   (INPUT: a veggie splat .ply or a run folder)",
                              "Export the Veggie World: glTF (EXT_mesh_gpu_instancing), instance PLY, Blender script.",
                              export_groups,
                              2,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &cli, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    const char *out = cli.out;
    int samples = cli.samples, width = cli.width, height = cli.height;
    const float *up = cli.up;
    vw_run_world_options wo = cli.wo;
    if (!out) {
        fprintf(stderr, "veggie export: -o OUTDIR is required\n");
        vw_args_print_help(&spec, &defaults, stderr);
        return 2;
    }
    vw_error err;
    if (vw_path_check_creatable(out, &err) != VW_OK) return vw_cli_fail("export", err.msg);
    vw_pool *pool = vw_pool_new(wo.threads);
    if (!pool) return vw_cli_fail("export", "cannot start threads");
    vw_run_world cw;
    rc = vw_run_world_build(&cw, args.positional[0], &wo, pool, stderr, &err) == VW_OK ? 0
                                                                                       : vw_cli_fail("export", err.msg);
    char path[4200];
    vw_status s = VW_OK;
    if (rc) goto done;
    s = vw_mkdir_p(out, &err);
    if (s == VW_OK && vw_path_join(path, sizeof path, out, "world.glb", NULL) == 0)
        s = vw_export_glb(path, &cw.world, &err);
    if (s == VW_OK && vw_path_join(path, sizeof path, out, "instances.ply", NULL) == 0)
        s = vw_export_instance_ply(path, &cw.world, &err);
    if (s == VW_OK && vw_path_join(path, sizeof path, out, "prototypes", NULL) == 0)
        s = vw_export_prototypes(path, &cw.catalog, &err);
    if (s == VW_OK && vw_path_join(path, sizeof path, out, "build_scene.py", NULL) == 0) {
        vw_blender_options bo = {.instances = "instances.ply",
                                 .prototypes_dir = "prototypes",
                                 .samples = samples,
                                 .width = width,
                                 .height = height};
        memcpy(bo.up, up[0] == 0 && up[1] == 0 && up[2] == 0 ? cw.up : up, sizeof bo.up);
        memcpy(bo.lo, cw.world.lo, sizeof bo.lo);
        memcpy(bo.hi, cw.world.hi, sizeof bo.hi);
        s = vw_export_blender_script(path, &bo, &err);
    }
    if (s != VW_OK) {
        rc = vw_cli_fail("export", err.msg);
        goto done;
    }
    printf("exported %d instances of %d vegetables to %s/: world.glb, instances.ply, prototypes/, build_scene.py\n"
           "  Blender: blender -b --factory-startup --python %s/build_scene.py -- --out render.png\n",
           cw.world.n, cw.catalog.n, out, out);
done:
    vw_run_world_free(&cw);
    vw_pool_free(pool);
    return rc;
}
