/* Fuzz target: transforms.json (all three dialects). Two tiny images, a.png and b.jpg, sit beside it
 * so frames can resolve; the input is the JSON. */
#include "data/image.h"
#include "data/scene.h"
#include "data/transforms_json.h"
#include "fuzz_common.h"

static void make_images(void) {
    static int done;
    if (done) return;
    done = 1;
    uint8_t px[4 * 4 * 4] = {0};
    char path[600];
    vw_error err;
    snprintf(path, sizeof path, "%s/a.png", fuzz_dir());
    vw_png_write_u8(path, px, 4, 4, 4, &err);
    snprintf(path, sizeof path, "%s/b.png", fuzz_dir());
    vw_png_write_u8(path, px, 4, 4, 3, &err);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    make_images();
    const char *path = fuzz_write("transforms.json", data, size);
    vw_scene scene;
    vw_error err;
    if (vw_transforms_load(&scene, path, NULL, &err) == VW_OK) vw_scene_free(&scene);
    return 0;
}
