/* scene_load.h: load a dataset whatever its format (the readers: transforms_json.h, colmap.h). */
#ifndef VW_SCENE_LOAD_H
#define VW_SCENE_LOAD_H

#include "core/status.h"
#include "data/scene.h"

/* Loads a dataset: a folder with transforms.json or transforms_{train,val,test}.json, a .json file,
 * a COLMAP workspace (sparse/0, sparse, or a folder with cameras.bin/.txt), with images beside.
 * opt may be NULL for defaults. On failure the scene is left empty and err names file and problem. */
vw_status vw_scene_load(vw_scene *scene, const char *path, const vw_scene_options *opt, vw_error *err);

/* Whether path looks like what vw_scene_load reads (a .json file, a COLMAP model file, a folder
 * with transforms*.json or a COLMAP model), by names only: a posed dataset rather than photos or
 * a video. vw_scene_load still decides whether it reads. */
int vw_scene_is_dataset(const char *path);

#endif
