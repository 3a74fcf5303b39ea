/* render_run.h: the render stage of a run: INPUT (a veggie splat .ply or a run folder) -> the
 * world (world_run.h) -> frames from an orbit (PNG, and a GIF / MP4 turntable) or from the
 * dataset's cameras (views/, and compare/: photo | splat | Veggie World), into OUTDIR (default
 * INPUT's folder/render); a run folder's report is rewritten to show them.
 */
#ifndef VW_PIPELINE_RENDER_RUN_H
#define VW_PIPELINE_RENDER_RUN_H

#include <stdio.h>

#include "core/fileio.h"
#include "core/status.h"
#include "pipeline/options.h"
#include "pipeline/world_run.h"

enum { VW_RUN_VIEWS_ORBIT, VW_RUN_VIEWS_DATASET };

/* Zero in a renderer field means the renderer's own default (render.h, orbit.h). */
enum { VW_RUN_ORBIT_AUTO, VW_RUN_ORBIT_FULL, VW_RUN_ORBIT_SWEEP };

typedef struct vw_run_render_options {
    vw_run_world_options world;
    const char *out; /* NULL: INPUT's folder/render */
    int views;       /* VW_RUN_VIEWS_* */
    int frames, width, height, spp, no_adaptive, ao, no_shadows, gif, mp4, downscale, no_compare, shadow_rays, ao_rays;
    int orbit; /* VW_RUN_ORBIT_*: the turntable's path */
    /* "A:B": orbit frames A to B-1 only ("A:" to the end), under their usual names and with no
     * GIF / MP4: a render farm's piece (report/frames_out.h vw_frames_assemble joins them). A
     * frame's pixels depend only on its camera, the orbit options and the sample seed, never on
     * the frames before it, so a piece has the same bytes as those frames of a full run. NULL: all. */
    const char *frame_range;
    float radius, elevation, fov, fps, lod, up[3];
    FILE *log; /* NULL: silent */
} vw_run_render_options;

void vw_run_render_defaults(vw_run_render_options *o);

/* The render stage's own rows (the world's are vw_run_world_opts at offsetof(.., world)). */
#define VW_RUN_RENDER_N_OPTS 23
extern const vw_opt vw_run_render_opts[VW_RUN_RENDER_N_OPTS];

typedef struct vw_run_render_result {
    int n;          /* frames or views rendered */
    int first;      /* the first frame's number (--frame-range A; else 0) */
    double seconds; /* tracing time */
    long long rays; /* primary, shadow and AO */
    int gif, mp4;   /* written */
    float k;        /* the world's hull scale */
    char outdir[VW_PATH_MAX];
} vw_run_render_result;

vw_status vw_run_render(vw_run_render_result *res, const char *input, const vw_run_render_options *o, vw_error *err);

#endif
