/* Fuzz target: the point-cloud PLY reader (initial points). */
#include "data/ply_points.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_write("points.ply", data, size);
    vw_points p;
    vw_error err;
    if (vw_points_read(&p, path, &err) == VW_OK) vw_points_free(&p);
    return 0;
}
