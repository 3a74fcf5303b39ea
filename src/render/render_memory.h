/* render_memory.h: an estimate of `veggie render`'s peak memory from the instance count and the
 * frame size, printed before the ray tracer is built.
 *
 * Peak = base (program, libraries, catalog meshes) + instances x bytes per instance (our instance
 * record, its inverse transform and Embree's BVH over the instances) + pixels of the largest frame
 * x bytes per pixel (the frame, the photo | splat | veggie side-by-side, the splat's raster tape,
 * the GIF's planes). */
#ifndef VW_RENDER_MEMORY_H
#define VW_RENDER_MEMORY_H

double vw_render_memory_estimate(double n_instances, double max_pixels);

#endif
