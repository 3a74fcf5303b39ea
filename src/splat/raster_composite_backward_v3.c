/* raster_composite_backward_v3.c: raster_composite_backward.c built for x86-64-v3 (AVX2 + FMA; the flags
 * are in CMakeLists.txt), its functions named with a _v3 suffix. */
#define VW__COMPOSITE_V3 1
#include "raster_composite_backward.c"
