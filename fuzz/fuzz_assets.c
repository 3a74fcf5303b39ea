/* Fuzz target: the asset loader's own code (assimp import, colour conversion, canonical frame) on
 * one file in a folder. The first byte picks the file type assimp is told by its extension. */
#include "fuzz_common.h"
#include "veggie/catalog.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const char *const names[] = {"a.obj", "a.ply", "a.stl", "a.glb", "a.gltf", "a.fbx"};
    if (size < 1) return 0;
    char dir[600];
    snprintf(dir, sizeof dir, "%s/assets", fuzz_dir());
    mkdir(dir, 0777);
    for (int i = 0; i < 6; i++) {
        char p[700];
        snprintf(p, sizeof p, "%s/%s", dir, names[i]);
        unlink(p);
    }
    char name[64];
    snprintf(name, sizeof name, "assets/%s", names[data[0] % 6]);
    fuzz_write(name, data + 1, size - 1);
    vw_catalog c;
    vw_error err;
    if (vw_catalog_load_assets(&c, dir, &err) == VW_OK) vw_catalog_free(&c);
    return 0;
}
