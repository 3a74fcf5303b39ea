/* image_resample.c: area-filter downscaling and lens undistortion of photos. */
#include <math.h>
#include <string.h>

#include "data/image.h"

static vw_status copy_image(vw_image *out, const vw_image *in, vw_error *err) {
    vw_status s = vw_image_alloc(out, in->width, in->height, in->alpha != NULL, err);
    if (s != VW_OK) return s;
    size_t n = (size_t)in->width * (size_t)in->height;
    memcpy(out->rgb, in->rgb, n * 3 * sizeof(float));
    if (in->alpha) memcpy(out->alpha, in->alpha, n * sizeof(float));
    return VW_OK;
}

vw_status vw_image_downscale(vw_image *out, const vw_image *in, int factor, vw_error *err) {
    memset(out, 0, sizeof *out);
    if (factor < 1) return vw_error_set(err, VW_ERR_ARG, NULL, "downscale factor %d, expected 1 or more", factor);
    if (factor == 1) return copy_image(out, in, err);
    int ow = in->width / factor, oh = in->height / factor;
    if (ow < 1 || oh < 1)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "a %dx%d image is smaller than the downscale factor %d", in->width,
                            in->height, factor);
    vw_status s = vw_image_alloc(out, ow, oh, in->alpha != NULL, err);
    if (s != VW_OK) return s;
    const float inv = 1.0f / (float)(factor * factor);
    for (int y = 0; y < oh; y++) {
        for (int x = 0; x < ow; x++) {
            float acc[4] = {0, 0, 0, 0};
            for (int dy = 0; dy < factor; dy++) {
                size_t row = (size_t)(y * factor + dy) * (size_t)in->width + (size_t)x * factor;
                for (int dx = 0; dx < factor; dx++) {
                    const float *p = in->rgb + (row + (size_t)dx) * 3;
                    acc[0] += p[0];
                    acc[1] += p[1];
                    acc[2] += p[2];
                    if (in->alpha) acc[3] += in->alpha[row + (size_t)dx];
                }
            }
            size_t o = (size_t)y * (size_t)ow + (size_t)x;
            for (int c = 0; c < 3; c++)
                out->rgb[o * 3 + c] = acc[c] * inv;
            if (out->alpha) out->alpha[o] = acc[3] * inv;
        }
    }
    return VW_OK;
}

/* Bilinear sample of in at pixel-index coordinates (sx, sy) (pixel i's centre at i), edges clamped. */
static void sample_bilinear(float rgb[3], float *alpha, const vw_image *in, double sx, double sy) {
    int w = in->width, h = in->height;
    double fx0 = floor(sx), fy0 = floor(sy);
    float tx = (float)(sx - fx0), ty = (float)(sy - fy0);
    int x0 = (int)fx0, y0 = (int)fy0, x1 = x0 + 1, y1 = y0 + 1;
    x0 = x0 < 0 ? 0 : (x0 >= w ? w - 1 : x0);
    x1 = x1 < 0 ? 0 : (x1 >= w ? w - 1 : x1);
    y0 = y0 < 0 ? 0 : (y0 >= h ? h - 1 : y0);
    y1 = y1 < 0 ? 0 : (y1 >= h ? h - 1 : y1);
    size_t i00 = (size_t)y0 * w + x0, i01 = (size_t)y0 * w + x1, i10 = (size_t)y1 * w + x0, i11 = (size_t)y1 * w + x1;
    float w00 = (1 - tx) * (1 - ty), w01 = tx * (1 - ty), w10 = (1 - tx) * ty, w11 = tx * ty;
    for (int c = 0; c < 3; c++)
        rgb[c] = w00 * in->rgb[i00 * 3 + c] + w01 * in->rgb[i01 * 3 + c] + w10 * in->rgb[i10 * 3 + c] +
                 w11 * in->rgb[i11 * 3 + c];
    if (alpha) *alpha = w00 * in->alpha[i00] + w01 * in->alpha[i01] + w10 * in->alpha[i10] + w11 * in->alpha[i11];
}

/* For each output pixel of the ideal pinhole: its ray in normalised coordinates, pushed through the
 * lens model forward, lands where the distorted photo saw it; sample there. Output pixels whose
 * source falls outside the photo take the nearest edge colour, and alpha 0 when the photo has an
 * alpha (a photo without alpha gets none: the outside band is a few pixels for real lenses).
 * With factor > 1 each output pixel averages the factor x factor full-size samples it covers, in
 * the order vw_image_downscale sums them: the same result as undistorting, then downscaling,
 * without the full-size intermediate (a 1080x1920 float photo is 25 MB). */
static void undistort_area(vw_image *out, const vw_image *in, const vw_camera *cam, int factor) {
    int w = in->width, h = in->height;
    const float inv = 1.0f / (float)(factor * factor);
    for (int oy = 0; oy < out->height; oy++) {
        for (int ox = 0; ox < out->width; ox++) {
            float acc[4] = {0, 0, 0, 0};
            for (int dy = 0; dy < factor; dy++) {
                int j = oy * factor + dy;
                double y = (j + 0.5 - cam->cy) / cam->fy;
                for (int dx = 0; dx < factor; dx++) {
                    int i = ox * factor + dx;
                    double x = (i + 0.5 - cam->cx) / cam->fx, xd, yd;
                    vw_distortion_apply(&xd, &yd, &cam->dist, x, y);
                    double u = cam->fx * xd + cam->cx, v = cam->fy * yd + cam->cy; /* continuous image coordinates */
                    float rgb[3], a = 1.0f;
                    sample_bilinear(rgb, in->alpha ? &a : NULL, in, u - 0.5, v - 0.5);
                    acc[0] += rgb[0];
                    acc[1] += rgb[1];
                    acc[2] += rgb[2];
                    if (in->alpha) acc[3] += (u >= 0 && u <= w && v >= 0 && v <= h) ? a : 0.0f;
                }
            }
            size_t o = (size_t)oy * (size_t)out->width + (size_t)ox;
            if (factor == 1) { /* no averaging: exactly the sample */
                for (int c = 0; c < 3; c++)
                    out->rgb[o * 3 + c] = acc[c];
                if (out->alpha) out->alpha[o] = acc[3];
            } else {
                for (int c = 0; c < 3; c++)
                    out->rgb[o * 3 + c] = acc[c] * inv;
                if (out->alpha) out->alpha[o] = acc[3] * inv;
            }
        }
    }
}

vw_status vw_image_undistort_downscale(vw_image *out, const vw_image *in, const vw_camera *cam, int factor,
                                       vw_error *err) {
    memset(out, 0, sizeof *out);
    if (in->width != cam->width || in->height != cam->height)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "image is %dx%d but its camera is %dx%d", in->width, in->height,
                            cam->width, cam->height);
    if (!cam->dist.active) return vw_image_downscale(out, in, factor, err);
    if (factor < 1) return vw_error_set(err, VW_ERR_ARG, NULL, "downscale factor %d, expected 1 or more", factor);
    int ow = in->width / factor, oh = in->height / factor;
    if (ow < 1 || oh < 1)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "a %dx%d image is smaller than the downscale factor %d", in->width,
                            in->height, factor);
    vw_status s = vw_image_alloc(out, ow, oh, in->alpha != NULL, err);
    if (s != VW_OK) return s;
    undistort_area(out, in, cam, factor);
    return VW_OK;
}

vw_status vw_image_undistort(vw_image *out, const vw_image *in, const vw_camera *cam, vw_error *err) {
    return vw_image_undistort_downscale(out, in, cam, 1, err);
}
