/* Fuzz target: COLMAP binary sparse models. The input is split into cameras.bin, images.bin and
 * points3D.bin (see fuzz_split). */
#include "data/scene.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const uint8_t *part[3];
    size_t part_size[3];
    fuzz_split(part, part_size, 3, data, size);
    fuzz_write("cameras.bin", part[0], part_size[0]);
    fuzz_write("images.bin", part[1], part_size[1]);
    fuzz_write("points3D.bin", part[2], part_size[2]);
    vw_scene scene;
    vw_error err;
    if (vw_colmap_load(&scene, fuzz_dir(), NULL, &err) == VW_OK) vw_scene_free(&scene);
    return 0;
}
