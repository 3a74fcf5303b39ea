/* render.h: the Veggie World ray tracer (docs/method.md "Rendering the Veggie World").
 *
 * A vw_renderer holds the traced world (rt.h: Embree prototypes and the
 * instance scene); vw_render_view shades one camera's image: per-vertex colours interpolated (times
 * the instance's gain under a colour mode, world/color.h),
 * a sun with shadow rays, a sky with ambient occlusion, several stratified samples per pixel.
 *
 * "Fewer, smarter rays" (docs/benchmarks.md, Embree: the ray count, not the instance count, sets the time):
 * with `adaptive` on (the default), a pixel first takes 4 of its samples, one in each quadrant
 * (VW_ADAPTIVE_FIRST); when they all see the sky, or all hit the same instance and agree in
 * brightness as lit without shadows and occlusion within VW_ADAPTIVE_CONTRAST, the pixel is done;
 * otherwise it takes all spp samples. The decision never looks at the shadow and AO rays' random
 * outcomes, so a stopped pixel's mean (in linear light) is not biased by it.
 * Shading is decoupled from sampling (VW_SHADOW_RAYS_DEFAULT, VW_AO_RAYS_DEFAULT below).
 * Far instances are traced with their low-detail mesh (lod_pixels). Colours: meshes store sRGB,
 * shading is linear, the output is sRGB 8-bit.
 *
 * Threads: tiles of VW_RENDER_TILE pixels over vw_pool, flush-to-zero and denormals-are-zero set
 * in each task (docs/benchmarks.md, Embree). A pixel's samples depend only on (seed, pixel), so the image does not
 * depend on the thread count or timing.
 */
#ifndef VW_RENDER_H
#define VW_RENDER_H

#include <stdint.h>

#include "core/pool.h"
#include "core/progress.h"
#include "core/status.h"
#include "data/scene.h"
#include "world/world.h"

#define VW_RENDER_TILE 16
#define VW_ADAPTIVE_FIRST 4
#define VW_ADAPTIVE_CONTRAST 0.04f /* unshadowed linear luminance spread under which a pixel is "flat" */
#define VW_SPP_MAX 256
/* Decoupled shading: in a pixel, only the first this many samples (in stratified order) cast their
 * own shadow / AO rays; the others take the visibility of the nearest sample on the same instance
 * that has its own (a sample whose instance has none casts its own). Visibility varies slowly
 * across one vegetable, so 16 samples need not trace 16 shadows. */
#define VW_SHADOW_RAYS_DEFAULT 8
#define VW_AO_RAYS_DEFAULT 4

typedef struct vw_render_options {
    int spp;                 /* samples per pixel; 0: 16; at most VW_SPP_MAX */
    int adaptive;            /* -1: off; 0 or 1: on (the default) */
    int ao_samples;          /* ambient-occlusion rays per sample; 0: 1; -1: no AO */
    float ao_radius;         /* AO ray length; 0: 4x the median instance size */
    int no_shadows;          /* 1: the sun casts no shadows */
    int shadow_rays;         /* samples per pixel with their own shadow ray; 0: 8; -1: every sample */
    int ao_rays;             /* samples per pixel with their own AO rays; 0: 4; -1: every sample */
    float up[3];             /* world up; zero: +z */
    float sun_azimuth_deg;   /* around up, from the world x axis; default 35 (when both sun angles 0) */
    float sun_elevation_deg; /* default 50 */
    float sun_intensity;     /* 0: 2.2 */
    float sky_intensity;     /* 0: 0.9 */
    float lod_pixels;        /* low detail below this screen size; 0: 6; < 0: always full */
    unsigned seed;           /* sample pattern seed */
    int transparent;         /* 1: rays that miss add black instead of the sky, so a pixel is its
                                coverage times its vegetables' colour (RGBA output, the demo) */
} vw_render_options;

typedef struct vw_render_stats {
    long long rays_primary, rays_shadow, rays_ao;
    long long pixels_refined; /* pixels that took all samples */
    double seconds;
} vw_render_stats;

typedef struct vw_renderer vw_renderer;

/* Builds the tracer over w (w and its catalog must outlive the renderer). */
vw_status vw_renderer_new(vw_renderer **out, const vw_world *w, vw_error *err);
void vw_renderer_free(vw_renderer *r);
/* Bytes the tracer holds (Embree and our tables), and seconds its build took. */
size_t vw_renderer_bytes(const vw_renderer *r);
double vw_renderer_build_seconds(const vw_renderer *r);

/* Renders cam's view into rgb [cam->height][cam->width][3] (sRGB) and, when not NULL, coverage
 * [height][width] (share of a pixel's samples that hit a vegetable). progress may be NULL.
 * stats may be NULL. */
vw_status vw_render_view(uint8_t *rgb, float *coverage, vw_render_stats *stats, vw_renderer *r, const vw_camera *cam,
                         const vw_render_options *o, vw_pool *pool, vw_progress *progress, vw_error *err);

/* What a side x side grid of samples in every pixel of cam's view sees (the grid's cell centres;
 * fitting colours to photos, color_fit.h): inst [height][width][side*side] the instance hit (-1
 * for none) and rad [height][width][side*side][3] its radiance in linear light, shaded as
 * vw_render_view shades but without the colour mode's gains (world.tint): what a gain multiplies
 * (a miss: the sky, or black when transparent). side 1..16. */
vw_status vw_render_hits(int *inst, float *rad, vw_renderer *r, const vw_camera *cam, int side,
                         const vw_render_options *o, vw_pool *pool, vw_error *err);

#endif
