/* render_memory.c: see render_memory.h. */
#include "render/render_memory.h"

/* Measured by bench_render (docs/benchmarks.md, Rendering): 241 MB peak at 1M instances, i.e. ~241 bytes an
 * instance in all (68-byte instance, the tracer's 64-byte record, Embree's 8-wide BVH over them). */
#define INSTANCE_BYTES 241.0
/* The same bench peaked at 8.9 MB with 1k instances at 512x512 (program, libraries, meshes); the
 * CLI also holds the splat and the catalog: 16 MiB leaves room. */
#define BASE_BYTES (16.0 * 1024 * 1024)
/* Frame rgb8 (3), side-by-side (9), the photo and the splat as floats (24), the raster tape's
 * per-pixel buffers (28), GIF planes (4). */
#define PIXEL_BYTES (3.0 + 9 + 24 + 28 + 4)

double vw_render_memory_estimate(double n_instances, double max_pixels) {
    return BASE_BYTES + n_instances * INSTANCE_BYTES + max_pixels * PIXEL_BYTES;
}
