/* transforms_json.h: transforms.json (nerfstudio, instant-ngp, NeRF-synthetic) as a vw_scene (one
 * reader behind vw_scene_load). */
#ifndef VW_TRANSFORMS_JSON_H
#define VW_TRANSFORMS_JSON_H

#include "core/status.h"
#include "data/scene.h"

/* path: a .json file, or a folder with transforms.json or transforms_{train,val,test}.json. */
vw_status vw_transforms_load(vw_scene *scene, const char *path, const vw_scene_options *opt, vw_error *err);

#endif
