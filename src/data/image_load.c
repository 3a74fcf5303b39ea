/* image_load.c: loading every photo of a scene, in parallel, ready for training.
 *
 * Per view (one pool task each): read, check the size against the camera, composite RGBA over the
 * background (alpha kept), apply the mask as alpha, undistort onto the pinhole, downscale. When all
 * succeeded, the scene's cameras are downscaled and their distortion cleared to match the images.
 */
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image.h>

#include "core/progress.h"
#include "data/image.h"

static int resolve_downscale(const vw_image_load_options *opt) {
    return opt && opt->downscale > 0 ? opt->downscale : 1;
}

/* Whether a view's image will carry an alpha: a mask, or an alpha channel in the file's header. */
static int view_has_alpha(const vw_view *v) {
    if (v->mask_path) return 1;
    int w, h, comp;
    return stbi_info(v->image_path, &w, &h, &comp) && (comp == 2 || comp == 4);
}

size_t vw_images_bytes(const vw_scene *scene, const vw_image_load_options *opt) {
    int f = resolve_downscale(opt);
    size_t total = 0;
    for (int i = 0; i < scene->n_views; i++) {
        const vw_view *v = &scene->views[i];
        size_t px = (size_t)(v->cam.width / f) * (size_t)(v->cam.height / f);
        total += px * (3 + (size_t)view_has_alpha(v)) * sizeof(float);
    }
    return total;
}

static void composite(vw_image *img, const float bg[3]) {
    if (!img->alpha) return;
    size_t n = (size_t)img->width * (size_t)img->height;
    for (size_t i = 0; i < n; i++) {
        float a = img->alpha[i];
        for (int c = 0; c < 3; c++)
            img->rgb[i * 3 + c] = img->rgb[i * 3 + c] * a + bg[c] * (1.0f - a);
    }
}

/* The mask's first channel (gray, or red) multiplies the image's alpha (or becomes it). */
static vw_status apply_mask(vw_image *img, const char *mask_path, vw_error *err) {
    vw_image mask;
    vw_status s = vw_image_read(&mask, mask_path, err);
    if (s != VW_OK) return s;
    if (mask.width != img->width || mask.height != img->height) {
        s = vw_error_set(err, VW_ERR_VALUE, mask_path, "mask is %dx%d but its image is %dx%d", mask.width, mask.height,
                         img->width, img->height);
        vw_image_free(&mask);
        return s;
    }
    size_t n = (size_t)img->width * (size_t)img->height;
    if (!img->alpha) {
        img->alpha = malloc(n * sizeof(float));
        if (!img->alpha) {
            vw_image_free(&mask);
            return vw_error_set(err, VW_ERR_NOMEM, mask_path, "cannot allocate the mask");
        }
        for (size_t i = 0; i < n; i++)
            img->alpha[i] = 1.0f;
    }
    for (size_t i = 0; i < n; i++)
        img->alpha[i] *= mask.rgb[i * 3];
    vw_image_free(&mask);
    return VW_OK;
}

/* Replaces *img by op(img); frees the old one either way. */
static vw_status replace(vw_image *img, vw_status s, vw_image *next) {
    vw_image_free(img);
    if (s == VW_OK) *img = *next;
    return s;
}

static vw_status load_one(vw_image *img, const vw_view *v, const vw_image_load_options *opt, vw_error *err) {
    vw_status s = vw_image_read(img, v->image_path, err);
    if (s != VW_OK) return s;
    const vw_camera *cam = &v->cam;
    if (img->width != cam->width || img->height != cam->height) {
        s = vw_error_set(err, VW_ERR_VALUE, v->image_path, "image is %dx%d but its camera (%s) says %dx%d", img->width,
                         img->height, v->name, cam->width, cam->height);
        vw_image_free(img);
        return s;
    }
    static const float black[3] = {0, 0, 0};
    composite(img, opt ? opt->background : black);
    if (v->mask_path && (s = apply_mask(img, v->mask_path, err)) != VW_OK) {
        vw_image_free(img);
        return s;
    }
    vw_image next;
    int f = resolve_downscale(opt);
    if (cam->dist.active || f > 1) {
        s = replace(img, vw_image_undistort_downscale(&next, img, cam, f, err), &next);
        if (s != VW_OK) vw_error_prefix(err, v->image_path);
    }
    return s;
}

typedef struct load_ctx {
    vw_image *images;
    const vw_scene *scene;
    const vw_image_load_options *opt;
    vw_status *status; /* [n_views] */
    vw_error *errors;  /* [n_views] */
    atomic_int done;
    vw_progress progress; /* drawn by thread 0 only */
} load_ctx;

static void load_task(void *p, int task, int thread) {
    load_ctx *c = p;
    c->status[task] = load_one(&c->images[task], &c->scene->views[task], c->opt, &c->errors[task]);
    int done = atomic_fetch_add(&c->done, 1) + 1;
    if (thread == 0) vw_progress_update(&c->progress, done, NULL);
}

static void print_estimate(FILE *fp, const vw_scene *scene, const vw_image_load_options *opt) {
    if (!fp || scene->n_views == 0) return;
    int f = resolve_downscale(opt);
    const vw_camera *c0 = &scene->views[0].cam;
    int same = 1;
    for (int i = 1; i < scene->n_views; i++)
        same &= scene->views[i].cam.width == c0->width && scene->views[i].cam.height == c0->height;
    size_t bytes = vw_images_bytes(scene, opt);
    if (same)
        fprintf(fp, "loading %d images of %dx%d (downscale %d): %.1f MB as float\n", scene->n_views, c0->width / f,
                c0->height / f, f, (double)bytes / 1e6);
    else
        fprintf(fp, "loading %d images of mixed sizes (downscale %d): %.1f MB as float\n", scene->n_views, f,
                (double)bytes / 1e6);
    fflush(fp);
}

vw_status vw_images_load(vw_image *images, vw_scene *scene, const vw_image_load_options *opt, vw_pool *pool,
                         vw_error *err) {
    int n = scene->n_views;
    if (opt && opt->downscale < 0)
        return vw_error_set(err, VW_ERR_ARG, NULL, "downscale factor %d, expected 1 or more", opt->downscale);
    memset(images, 0, (size_t)n * sizeof *images);
    if (n == 0) return VW_OK;
    print_estimate(opt ? opt->progress : NULL, scene, opt);
    load_ctx c = {images, scene, opt, calloc((size_t)n, sizeof(vw_status)), calloc((size_t)n, sizeof(vw_error)),
                  0,      {0}};
    if (!c.status || !c.errors) {
        free(c.status);
        free(c.errors);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the load state of %d images", n);
    }
    vw_progress_begin(&c.progress, opt ? opt->progress : NULL, "images", n, "images");
    vw_pool_run(pool, n, load_task, &c);
    vw_status s = VW_OK;
    for (int i = 0; i < n && s == VW_OK; i++)
        if (c.status[i] != VW_OK) {
            s = c.status[i];
            if (err) *err = c.errors[i];
        }
    if (s == VW_OK) {
        vw_progress_end(&c.progress, NULL);
        int f = resolve_downscale(opt);
        for (int i = 0; i < n; i++) {
            vw_camera *cam = &scene->views[i].cam;
            memset(&cam->dist, 0, sizeof cam->dist);
            vw_camera_downscale(cam, f);
        }
    } else {
        if (c.progress.out && c.progress.is_tty) fputc('\n', c.progress.out); /* end the bar's line */
        for (int i = 0; i < n; i++)
            vw_image_free(&images[i]);
    }
    free(c.status);
    free(c.errors);
    return s;
}
