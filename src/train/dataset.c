#include "data/scene_load.h"
#include "train/dataset.h"

#include <stdlib.h>
#include <string.h>

/* Drops the training views from the scene (their strings freed), keeping the held-out ones. */
static void keep_held_out(vw_scene *s) {
    int n = 0;
    for (int i = 0; i < s->n_views; i++) {
        vw_view *v = &s->views[i];
        if (v->split != VW_SPLIT_TRAIN) {
            s->views[n++] = *v;
            continue;
        }
        free(v->name);
        free(v->image_path);
        free(v->mask_path);
    }
    s->n_views = n;
}

static vw_status alloc_views(vw_dataset *d, vw_error *err) {
    size_t n = (size_t)d->scene.n_views;
    d->images = calloc(n, sizeof *d->images);
    d->cams = calloc(n, sizeof *d->cams);
    d->split = calloc(n, sizeof *d->split);
    d->names = calloc(n, sizeof *d->names);
    if (!d->images || !d->cams || !d->split || !d->names)
        return vw_error_set(err, VW_ERR_NOMEM, d->scene.path, "cannot allocate %zu views", n);
    return VW_OK;
}

vw_status vw_dataset_load(vw_dataset *d, const char *path, const vw_dataset_options *o, vw_pool *pool, vw_error *err) {
    memset(d, 0, sizeof *d);
    vw_scene_options so = {.holdout_every = o->holdout_every};
    vw_status s = vw_scene_load(&d->scene, path, &so, err);
    if (s != VW_OK) return s;
    if (d->scene.n_views == 0) {
        s = vw_error_set(err, VW_ERR_VALUE, path, "no images found (%d listed, all missing)", d->scene.n_listed);
        goto fail;
    }
    if (o->held_out_only) {
        keep_held_out(&d->scene);
        if (d->scene.n_views == 0) {
            s = vw_error_set(err, VW_ERR_VALUE, path, "no held-out views (every view is a training view)");
            goto fail;
        }
    }
    if (o->before_images && (s = o->before_images(&d->scene, o->user, err)) != VW_OK) goto fail;
    if ((s = alloc_views(d, err)) != VW_OK) goto fail;
    vw_image_load_options lo = {.downscale = o->downscale, .progress = o->progress};
    memcpy(lo.background, o->background, sizeof lo.background);
    if ((s = vw_images_load(d->images, &d->scene, &lo, pool, err)) != VW_OK) goto fail;
    for (int i = 0; i < d->scene.n_views; i++) {
        d->cams[i] = d->scene.views[i].cam;
        d->split[i] = d->scene.views[i].split;
        d->names[i] = d->scene.views[i].name;
    }
    d->data =
        (vw_train_data){d->scene.n_views, d->cams, d->images, d->split, d->names, (float)vw_scene_extent(&d->scene)};
    return VW_OK;
fail:
    vw_dataset_free(d);
    return s;
}

void vw_dataset_free(vw_dataset *d) {
    if (d->images)
        for (int i = 0; i < d->scene.n_views; i++)
            vw_image_free(&d->images[i]);
    free(d->images);
    free(d->cams);
    free(d->split);
    free(d->names);
    vw_scene_free(&d->scene);
    memset(d, 0, sizeof *d);
}

int vw_dataset_training_views(vw_camera *cams, vw_image *photos, const vw_dataset *d) {
    int n = 0;
    for (int v = 0; v < d->scene.n_views; v++)
        if (d->split[v] == VW_SPLIT_TRAIN) cams[n] = d->cams[v], photos[n++] = d->images[v];
    return n;
}
