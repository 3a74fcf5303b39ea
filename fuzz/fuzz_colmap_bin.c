/* Fuzz target: COLMAP binary sparse models (cameras.bin, images.bin, points3D.bin). */
#include "fuzz_colmap.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fuzz_colmap(data, size, "bin");
}
