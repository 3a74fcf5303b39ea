/* colmap.h: a COLMAP sparse model (binary or text) as a vw_scene (one reader behind vw_scene_load). */
#ifndef VW_COLMAP_H
#define VW_COLMAP_H

#include "core/status.h"
#include "data/scene.h"

/* path: the model folder, or a workspace with the model in sparse/0 or sparse; the photos are
 * found in the workspace's images/ folder. */
vw_status vw_colmap_load(vw_scene *scene, const char *path, const vw_scene_options *opt, vw_error *err);

#endif
