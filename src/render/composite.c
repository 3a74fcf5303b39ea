#include "render/composite.h"

#include <math.h>

float vw_srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

float vw_linear_to_srgb(float c) {
    if (c <= 0) return 0;
    if (c >= 1) return 1;
    return c <= 0.0031308f ? 12.92f * c : 1.055f * powf(c, 1.0f / 2.4f) - 0.055f;
}

/* Linear colour of the vegetables under pixel p (0 where nothing was hit). */
static float straight_linear(const uint8_t *rgb, const float *coverage, int p, int k) {
    float a = coverage[p];
    return a > 0 ? vw_srgb_to_linear((float)rgb[3 * p + k] / 255.0f) / a : 0;
}

void vw_render_to_rgba(uint8_t *rgba, const uint8_t *rgb, const float *coverage, int px) {
    for (int p = 0; p < px; p++) {
        for (int k = 0; k < 3; k++)
            rgba[4 * p + k] = (uint8_t)(255.0f * vw_linear_to_srgb(straight_linear(rgb, coverage, p, k)) + 0.5f);
        rgba[4 * p + 3] = (uint8_t)(255.0f * coverage[p] + 0.5f);
    }
}

void vw_render_over(float *out, const uint8_t *rgb, const float *coverage, int px, const float background[3]) {
    for (int p = 0; p < px; p++) {
        float a = coverage[p];
        for (int k = 0; k < 3; k++) {
            float lin = vw_srgb_to_linear((float)rgb[3 * p + k] / 255.0f) + (1 - a) * vw_srgb_to_linear(background[k]);
            out[3 * p + k] = vw_linear_to_srgb(lin);
        }
    }
}
