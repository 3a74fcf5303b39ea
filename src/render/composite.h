/* composite.h: turning the tracer's transparent renders (render.h, `transparent`: misses add
 * black, so a pixel is sRGB(coverage * linear colour)) into straight colour, and compositing them
 * over a background. Used by the demo's dataset (RGBA photos) and the Veggie World's evaluation
 * (renders over the photos' background). */
#ifndef VW_COMPOSITE_H
#define VW_COMPOSITE_H

#include <stdint.h>

float vw_srgb_to_linear(float c);
float vw_linear_to_srgb(float c);

/* rgba [px][4] 8-bit straight colour with coverage as alpha, from a transparent render. */
void vw_render_to_rgba(uint8_t *rgba, const uint8_t *rgb, const float *coverage, int px);

/* out [px][3] floats in [0, 1]: the transparent render over background (sRGB), blended in linear
 * light as the tracer's own samples are. */
void vw_render_over(float *out, const uint8_t *rgb, const float *coverage, int px, const float background[3]);

#endif
