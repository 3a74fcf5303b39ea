/* export_run.h: the export stage of a run: INPUT (a veggie splat .ply or a run folder) -> the
 * world (world_run.h) -> OUTDIR/world.glb (glTF, EXT_mesh_gpu_instancing), instances.ply,
 * prototypes/ (one mesh per vegetable) and build_scene.py (a Blender script that loads them;
 * export/export.h). `veggie export` and `veggie run` call it.
 */
#ifndef VW_PIPELINE_EXPORT_RUN_H
#define VW_PIPELINE_EXPORT_RUN_H

#include <stdio.h>

#include "core/status.h"
#include "pipeline/world_run.h"

typedef struct vw_run_export_options {
    vw_run_world_options world;
    int samples, width, height; /* the Blender script's render; 0: its defaults */
    float up[3];                /* the Blender script's up; 0,0,0: the world's (world_run.h) */
    FILE *log;                  /* NULL: silent */
} vw_run_export_options;

void vw_run_export_defaults(vw_run_export_options *o);

typedef struct vw_run_export_result {
    int n_instances, n_vegetables;
    float k; /* the world's hull scale */
} vw_run_export_result;

vw_status vw_run_export(vw_run_export_result *res, const char *input, const char *out, const vw_run_export_options *o,
                        vw_error *err);

#endif
