/* downscale.c: images_2, images_4, ... beside images/ (nerfstudio's layout, which OpenSplat and
 * nerfstudio read; veggie train downscales by itself with --downscale): each image at 1/f of its
 * size by the area filter, under the same name and format. */
#include <stdlib.h>

#include <stb_image_write.h>

#include "capture/capture_internal.h"
#include "core/fileio.h"
#include "data/image.h"

enum { JPEG_QUALITY = 95 };

static void stb_to_file(void *ctx, void *data, int size) {
    fwrite(data, 1, (size_t)size, (FILE *)ctx);
}

static vw_status write_jpeg(const char *path, const vw_image *img, vw_error *err) {
    size_t n = (size_t)img->width * img->height * 3;
    uint8_t *px = malloc(n);
    if (!px) return vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate");
    for (size_t i = 0; i < n; i++) {
        float v = img->rgb[i] * 255.0f + 0.5f;
        px[i] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
    }
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s == VW_OK && !stbi_write_jpg_to_func(stb_to_file, f.fp, img->width, img->height, 3, px, JPEG_QUALITY)) {
        vw_atomic_abort(&f);
        s = vw_error_set(err, VW_ERR_IO, path, "cannot encode the JPEG");
    } else if (s == VW_OK) {
        s = vw_atomic_commit(&f, err);
    }
    free(px);
    return s;
}

static vw_status downscale_one(const char *dst, const char *src, int f, vw_error *err) {
    vw_image in, out;
    vw_status s = vw_image_read(&in, src, err);
    if (s != VW_OK) return s;
    s = vw_image_downscale(&out, &in, f, err);
    vw_image_free(&in);
    if (s != VW_OK) return s;
    s = vw_path_has_ext(dst, "png") ? vw_image_write_png(dst, &out, err) : write_jpeg(dst, &out, err);
    vw_image_free(&out);
    return s;
}

vw_status vw__capture_downscale(vw__capture *c, vw_error *err) {
    vw_status s = VW_OK;
    for (int level = 1; s == VW_OK && level <= c->o->downscales; level++) {
        int f = 1 << level;
        char dir[VW_PATH_MAX], name[32], label[32];
        snprintf(name, sizeof name, "images_%d", f);
        s = vw_path_join(dir, sizeof dir, c->work, name, err);
        if (s == VW_OK) s = vw_mkdir_p(dir, err);
        snprintf(label, sizeof label, "images/%d", f);
        vw_progress p;
        vw_progress_begin(&p, c->o->progress, label, c->n_images, "images");
        for (int i = 0; s == VW_OK && i < c->n_images; i++) {
            char src[VW_PATH_MAX], dst[VW_PATH_MAX];
            s = vw_path_join(src, sizeof src, c->images, c->names[i], err);
            if (s == VW_OK) s = vw_path_join(dst, sizeof dst, dir, c->names[i], err);
            if (s == VW_OK) s = downscale_one(dst, src, f, err);
            vw_progress_update(&p, i + 1, NULL);
        }
        if (s == VW_OK) vw_progress_end(&p, NULL);
    }
    return s;
}
