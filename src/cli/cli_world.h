/* cli_world.h: what `veggie render` and `veggie export` share: reading INPUT (a veggie splat .ply
 * or a run folder), the catalog, an optional dataset, and turning them into a world with the
 * selection and placement options. */
#ifndef VW_CLI_WORLD_H
#define VW_CLI_WORLD_H

#include <stdio.h>

#include "cli/args.h"
#include "core/pool.h"
#include "data/scene.h"
#include "data/splat_ply.h"
#include "veggie/catalog.h"
#include "world/world.h"
#include "world/select.h"

/* Default opacity threshold: the trainer's prune threshold (docs/method.md: prune opacity < 0.1). */
#define VW_CLI_OPACITY_MIN_DEFAULT 0.1f

typedef struct vw_cli_world_options {
    const char *assets, *data, *crop, *obox;
    float k, opacity_min, size_min, size_max, isolate_radius;
    int scale_mode, max_instances, isolate, threads, auto_k;
} vw_cli_world_options;

/* The option rows both commands take (append to a command's table). */
#define VW_CLI_WORLD_OPTS(o)                                                                                            \
    {"data", 0, VW_OPT_STRING, &(o).data, "DATA", "dataset (cameras for --views dataset, --isolate and the up axis)",   \
     0,      0, NULL},                                                                                                  \
        {"assets",    0,     VW_OPT_STRING,                                                                             \
         &(o).assets, "DIR", "vegetable assets (OBJ/glTF/PLY/FBX) instead of the built-in set",                         \
         0,           0,     NULL},                                                                                     \
        {"k",  0,   VW_OPT_FLOAT, &(o).k, "K", "half-extent in standard deviations (default 1.5, by area matching)",    \
         0.01, 100, NULL},                                                                                              \
        {"auto-k",    0,    VW_OPT_FLAG,                                                                                \
         &(o).auto_k, NULL, "choose k so the vegetables' coverage matches the splat's alpha (needs --data)",            \
         0,           0,    NULL},                                                                                      \
        {"scale",                                                                                                       \
         0,                                                                                                             \
         VW_OPT_CHOICE,                                                                                                 \
         &(o).scale_mode,                                                                                               \
         "MODE",                                                                                                        \
         "uniform (vegetable undistorted) or axis (fits the Gaussian)",                                                 \
         0,                                                                                                             \
         0,                                                                                                             \
         "uniform|axis"},                                                                                               \
        {"opacity-min", 0, VW_OPT_FLOAT, &(o).opacity_min, "A", "keep Gaussians with opacity >= A (default 0.1)", 0, 1, \
         NULL},                                                                                                         \
        {"crop", 0, VW_OPT_STRING, &(o).crop, "x0,y0,z0,x1,y1,z1", "keep means inside this axis-aligned box",           \
         0,      0, NULL},                                                                                              \
        {"obox",                                                                                                        \
         0,                                                                                                             \
         VW_OPT_STRING,                                                                                                 \
         &(o).obox,                                                                                                     \
         "cx,cy,cz,rx,ry,rz,hx,hy,hz",                                                                                  \
         "oriented box: centre, XYZ Euler degrees, half sizes",                                                         \
         0,                                                                                                             \
         0,                                                                                                             \
         NULL},                                                                                                         \
        {"size-min", 0,   VW_OPT_FLOAT, &(o).size_min, "S", "drop Gaussians whose largest sigma is below S",            \
         0,          1e9, NULL},                                                                                        \
        {"size-max", 0,   VW_OPT_FLOAT, &(o).size_max, "S", "drop Gaussians whose largest sigma is above S",            \
         0,          1e9, NULL},                                                                                        \
        {"max-instances",                                                                                               \
         0,                                                                                                             \
         VW_OPT_INT,                                                                                                    \
         &(o).max_instances,                                                                                            \
         "N",                                                                                                           \
         "keep the N most important (opacity * volume^2/3)",                                                            \
         0,                                                                                                             \
         2e9,                                                                                                           \
         NULL},                                                                                                         \
        {"isolate",   0,                                                                                                \
         VW_OPT_FLAG, &(o).isolate,                                                                                     \
         NULL,        "keep what the cameras look at: drop the unseen, the far, the wall behind, floaters",             \
         0,           0,                                                                                                \
         NULL},                                                                                                         \
        {"isolate-radius",                                                                                              \
         0,                                                                                                             \
         VW_OPT_FLOAT,                                                                                                  \
         &(o).isolate_radius,                                                                                           \
         "R",                                                                                                           \
         "radius of the kept sphere about the subject (default: automatic)",                                            \
         0,                                                                                                             \
         1e9,                                                                                                           \
         NULL},                                                                                                         \
    {                                                                                                                   \
        "threads", 0, VW_OPT_INT, &(o).threads, "N", "threads (default: all cores)", 0, 1024, NULL                      \
    }

typedef struct vw_cli_world {
    vw_splat splat;
    vw_catalog catalog;
    vw_scene scene; /* n_views == 0 when no --data */
    int has_scene;
    vw_world world;
    vw_select_stats sel;
    float up[3]; /* from the dataset's cameras, else +z */
    float k;     /* the hull scale used */
    char input[4096];
} vw_cli_world;

/* Sets the defaults (opacity_min) before parsing. */
void vw_cli_world_options_init(vw_cli_world_options *o);

/* Loads everything and builds the world; prints a summary to `log`. Returns 0, or prints the error
 * as "veggie <cmd>: ..." and returns 1. */
int vw_cli_world_load(vw_cli_world *cw, const char *cmd, const char *input, const vw_cli_world_options *o,
                      vw_pool *pool, FILE *log);
void vw_cli_world_free(vw_cli_world *cw);

#endif
