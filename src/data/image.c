/* image.c: PNG/JPEG reading and PNG writing through stb_image / stb_image_write.
 *
 * Debian's libstb (pkg-config stb, linked by CMake) already contains the implementations of both
 * stb_image and stb_image_write (nm -D libstb.so lists stbi_load_16_from_memory and
 * stbi_write_png_to_func), so this file only includes the headers: defining STB_*_IMPLEMENTATION
 * here as well would give duplicate symbols. That build keeps stbi_failure_reason thread-local, so
 * images can be decoded in parallel.
 */
#include "data/image.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image.h>
#include <stb_image_write.h>

#include "core/fileio.h"

/* Refuse files and images so large that they are surely not photos (and would overflow int sizes
 * in stb): 1 GiB of file, 2^28 pixels (16k x 16k). */
static const size_t VW_IMAGE_MAX_FILE_BYTES = (size_t)1 << 30;
static const long long VW_IMAGE_MAX_PIXELS = 1LL << 28;

void vw_image_free(vw_image *img) {
    if (!img) return;
    free(img->rgb);
    free(img->alpha);
    memset(img, 0, sizeof *img);
}

vw_status vw_image_alloc(vw_image *img, int width, int height, int with_alpha, vw_error *err) {
    memset(img, 0, sizeof *img);
    if (width <= 0 || height <= 0 || (long long)width * height > VW_IMAGE_MAX_PIXELS)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "image size %dx%d out of range", width, height);
    size_t n = (size_t)width * (size_t)height;
    img->rgb = malloc(n * 3 * sizeof(float));
    img->alpha = with_alpha ? malloc(n * sizeof(float)) : NULL;
    if (!img->rgb || (with_alpha && !img->alpha)) {
        vw_image_free(img);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate a %dx%d image", width, height);
    }
    img->width = width;
    img->height = height;
    return VW_OK;
}

/* Copies decoded pixels (8 or 16 bit, 1 to 4 channels) into float RGB (+ alpha). */
static void unpack_pixels(vw_image *img, const void *pix, int is16, int comp) {
    size_t n = (size_t)img->width * (size_t)img->height;
    const uint8_t *p8 = pix;
    const uint16_t *p16 = pix;
    float maxv = is16 ? 65535.0f : 255.0f; /* divide, not multiply by 1/max: exact v / max */
    int has_alpha = comp == 2 || comp == 4;
    int color = comp >= 3;
    for (size_t i = 0; i < n; i++) {
        float v[4];
        for (int c = 0; c < comp; c++)
            v[c] = (float)(is16 ? p16[i * comp + c] : p8[i * comp + c]) / maxv;
        for (int c = 0; c < 3; c++)
            img->rgb[i * 3 + c] = color ? v[c] : v[0];
        if (has_alpha) img->alpha[i] = v[comp - 1];
    }
}

vw_status vw_image_read(vw_image *img, const char *path, vw_error *err) {
    memset(img, 0, sizeof *img);
    char *data;
    size_t size;
    vw_status s = vw_read_file(&data, &size, path, VW_IMAGE_MAX_FILE_BYTES, err);
    if (s != VW_OK) return s;
    if (size == 0) {
        free(data);
        return vw_error_set(err, VW_ERR_FORMAT, path, "is empty, expected a PNG or JPEG image");
    }
    const stbi_uc *buf = (const stbi_uc *)data;
    int len = (int)size, w, h, comp;
    if (!stbi_info_from_memory(buf, len, &w, &h, &comp)) {
        free(data);
        return vw_error_set(err, VW_ERR_FORMAT, path, "not a readable PNG or JPEG image (%s)", stbi_failure_reason());
    }
    if (w <= 0 || h <= 0 || (long long)w * h > VW_IMAGE_MAX_PIXELS) {
        free(data);
        return vw_error_set(err, VW_ERR_VALUE, path, "image size %dx%d out of range", w, h);
    }
    int is16 = stbi_is_16_bit_from_memory(buf, len);
    void *pix = is16 ? (void *)stbi_load_16_from_memory(buf, len, &w, &h, &comp, 0)
                     : (void *)stbi_load_from_memory(buf, len, &w, &h, &comp, 0);
    free(data);
    if (!pix) return vw_error_set(err, VW_ERR_FORMAT, path, "cannot decode the image (%s)", stbi_failure_reason());
    if (comp < 1 || comp > 4) {
        stbi_image_free(pix);
        return vw_error_set(err, VW_ERR_UNSUPPORTED, path, "%d channels per pixel, expected 1 to 4", comp);
    }
    s = vw_image_alloc(img, w, h, comp == 2 || comp == 4, err);
    if (s != VW_OK) {
        stbi_image_free(pix);
        vw_error_prefix(err, path);
        return s;
    }
    unpack_pixels(img, pix, is16, comp);
    stbi_image_free(pix);
    return VW_OK;
}

vw_status vw_image_read_size(int *width, int *height, const char *path, vw_error *err) {
    *width = *height = 0;
    if (vw_path_is_dir(path)) return vw_error_set(err, VW_ERR_IO, path, "is a directory, expected an image file");
    FILE *fp = fopen(path, "rb");
    if (!fp) return vw_error_set(err, VW_ERR_IO, path, "cannot open: %s", strerror(errno));
    int comp;
    int ok = stbi_info_from_file(fp, width, height, &comp);
    fclose(fp);
    if (!ok)
        return vw_error_set(err, VW_ERR_FORMAT, path, "not a readable PNG or JPEG image (%s)", stbi_failure_reason());
    if (*width <= 0 || *height <= 0 || (long long)*width * *height > VW_IMAGE_MAX_PIXELS)
        return vw_error_set(err, VW_ERR_VALUE, path, "image size %dx%d out of range", *width, *height);
    return VW_OK;
}

static void write_to_file(void *ctx, void *data, int size) {
    FILE *fp = ctx;
    if (size > 0) fwrite(data, 1, (size_t)size, fp); /* a short write sets ferror: commit sees it */
}

vw_status vw_png_write_u8(const char *path, const uint8_t *pixels, int width, int height, int channels, vw_error *err) {
    if (width <= 0 || height <= 0 || (long long)width * height > VW_IMAGE_MAX_PIXELS)
        return vw_error_set(err, VW_ERR_VALUE, path, "cannot write a %dx%d image", width, height);
    if (channels != 1 && channels != 3 && channels != 4)
        return vw_error_set(err, VW_ERR_ARG, path, "cannot write %d channels, expected 1, 3 or 4", channels);
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    if (!stbi_write_png_to_func(write_to_file, f.fp, width, height, channels, pixels, width * channels)) {
        vw_atomic_abort(&f);
        return vw_error_set(err, VW_ERR_NOMEM, path, "PNG encoding failed");
    }
    return vw_atomic_commit(&f, err);
}

static uint8_t to_u8(float v) {
    if (!(v > 0.0f)) return 0; /* also NaN */
    if (v >= 1.0f) return 255;
    return (uint8_t)(v * 255.0f + 0.5f);
}

vw_status vw_image_write_png(const char *path, const vw_image *img, vw_error *err) {
    int ch = img->alpha ? 4 : 3;
    size_t n = (size_t)img->width * (size_t)img->height;
    if (img->width <= 0 || img->height <= 0 || !img->rgb)
        return vw_error_set(err, VW_ERR_VALUE, path, "cannot write an empty image");
    uint8_t *px = malloc(n * (size_t)ch);
    if (!px) return vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate %zu bytes", n * (size_t)ch);
    for (size_t i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++)
            px[i * ch + c] = to_u8(img->rgb[i * 3 + c]);
        if (img->alpha) px[i * ch + 3] = to_u8(img->alpha[i]);
    }
    vw_status s = vw_png_write_u8(path, px, img->width, img->height, ch, err);
    free(px);
    return s;
}
