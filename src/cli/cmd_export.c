/* cmd_export.c: `veggie export INPUT -o OUTDIR`: world.glb, instances.ply, prototypes/ and
 * build_scene.py (export.h). */
#include <stdio.h>
#include <string.h>

#include "cli/args.h"
#include "cli/cli_world.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "export/export.h"

int vw_cmd_export(int argc, char **argv) {
    vw_cli_world_options wo;
    vw_cli_world_options_init(&wo);
    const char *out = NULL;
    int samples = 0, width = 0, height = 0;
    float up[3] = {0, 0, 0};
    const vw_opt opts[] = {
        {"output", 'o', VW_OPT_STRING, &out, "OUTDIR", "where the files go (required)", 0, 0, NULL},
        {"up", 0, VW_OPT_FLOAT3, up, "x,y,z", "world up for the Blender script (default: from --data, else +z)", 0, 0,
         NULL},
        {"samples", 0, VW_OPT_INT, &samples, "N", "Cycles samples the Blender script renders with (default 16)", 1,
         100000, NULL},
        {"width", 0, VW_OPT_INT, &width, "W", "the Blender script's render width (default 512)", 1, 16384, NULL},
        {"height", 0, VW_OPT_INT, &height, "H", "the Blender script's render height (default 512)", 1, 16384, NULL},
        VW_CLI_WORLD_OPTS(wo),
    };
    const vw_cmd_spec spec = {"export",
                              "INPUT -o OUTDIR [options]   (INPUT: a veggie splat .ply or a run folder)",
                              "Export the Veggie World: glTF (EXT_mesh_gpu_instancing), instance PLY, Blender script.",
                              opts,
                              (int)(sizeof opts / sizeof opts[0]),
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    if (!out) {
        fprintf(stderr, "veggie export: -o OUTDIR is required\n");
        vw_args_print_help(&spec, stderr);
        return 2;
    }
    vw_error err;
    if (vw_path_check_creatable(out, &err) != VW_OK) return vw_cli_fail("export", err.msg);
    vw_pool *pool = vw_pool_new(wo.threads);
    if (!pool) return vw_cli_fail("export", "cannot start threads");
    vw_cli_world cw;
    rc = vw_cli_world_load(&cw, "export", args.positional[0], &wo, pool, stderr);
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
    vw_cli_world_free(&cw);
    vw_pool_free(pool);
    return rc;
}
