/* Fuzz target: COLMAP text sparse models (cameras.txt, images.txt, points3D.txt). */
#include "fuzz_colmap.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fuzz_colmap(data, size, "txt");
}
