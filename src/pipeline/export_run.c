/* export_run.c: the export stage of a run (export_run.h). */
#include "pipeline/export_run.h"

#include <string.h>

#include "core/fileio.h"
#include "export/export.h"

void vw_run_export_defaults(vw_run_export_options *o) {
    memset(o, 0, sizeof *o);
    vw_run_world_defaults(&o->world);
}

static vw_status write_files(const vw_run_world *w, const char *out, const vw_run_export_options *o, vw_error *err) {
    char path[VW_PATH_MAX];
    vw_status s = vw_mkdir_p(out, err);
    if (s == VW_OK && (s = vw_path_join(path, sizeof path, out, "world.glb", err)) == VW_OK)
        s = vw_export_glb(path, &w->world, err);
    if (s == VW_OK && (s = vw_path_join(path, sizeof path, out, "instances.ply", err)) == VW_OK)
        s = vw_export_instance_ply(path, &w->world, err);
    if (s == VW_OK && (s = vw_path_join(path, sizeof path, out, "prototypes", err)) == VW_OK)
        s = vw_export_prototypes(path, &w->catalog, err);
    if (s != VW_OK || (s = vw_path_join(path, sizeof path, out, "build_scene.py", err)) != VW_OK) return s;
    vw_blender_options bo = {.instances = "instances.ply",
                             .prototypes_dir = "prototypes",
                             .samples = o->samples,
                             .width = o->width,
                             .height = o->height,
                             .light = w->world.light};
    int no_up = o->up[0] == 0 && o->up[1] == 0 && o->up[2] == 0;
    memcpy(bo.up, no_up ? w->up : o->up, sizeof bo.up);
    memcpy(bo.lo, w->world.lo, sizeof bo.lo);
    memcpy(bo.hi, w->world.hi, sizeof bo.hi);
    return vw_export_blender_script(path, &bo, err);
}

vw_status vw_run_export(vw_run_export_result *res, const char *input, const char *out, const vw_run_export_options *o,
                        vw_error *err) {
    memset(res, 0, sizeof *res);
    vw_status s = vw_path_check_creatable(out, err);
    if (s != VW_OK) return s;
    vw_pool *pool = vw_pool_new(o->world.threads);
    if (!pool) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot start threads");
    vw_run_world w;
    s = vw_run_world_build(&w, input, &o->world, pool, o->log, err);
    if (s == VW_OK) s = write_files(&w, out, o, err);
    if (s == VW_OK) res->n_instances = w.world.n, res->n_vegetables = w.catalog.n, res->k = w.k;
    vw_run_world_free(&w);
    vw_pool_free(pool);
    return s;
}
