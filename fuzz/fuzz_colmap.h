/* fuzz_colmap.h: the body of the two COLMAP fuzz targets. The input is split into cameras.EXT,
 * images.EXT and points3D.EXT (see fuzz_split) and the model folder is read. */
#ifndef VW_FUZZ_COLMAP_H
#define VW_FUZZ_COLMAP_H

#include "data/colmap.h"
#include "data/scene.h"
#include "fuzz_common.h"

static inline int fuzz_colmap(const uint8_t *data, size_t size, const char *ext) {
    static const char *const names[3] = {"cameras", "images", "points3D"};
    const uint8_t *part[3];
    size_t part_size[3];
    fuzz_split(part, part_size, 3, data, size);
    for (int i = 0; i < 3; i++) {
        char name[64];
        snprintf(name, sizeof name, "%s.%s", names[i], ext);
        fuzz_write(name, part[i], part_size[i]);
    }
    vw_scene scene;
    vw_error err;
    if (vw_colmap_load(&scene, fuzz_dir(), NULL, &err) == VW_OK) vw_scene_free(&scene);
    return 0;
}

#endif
