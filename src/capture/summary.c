/* summary.c: after the mapper: each model COLMAP made measured by `colmap model_analyzer`, the
 * one with the most registered images moved to sparse/0, and the images it left out named. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "capture/capture_internal.h"
#include "core/fileio.h"
#include "data/scene.h"
#include "data/scene_load.h"

typedef struct model_stats {
    long registered, points;
    double reproj;
} model_stats;

/* The number after "key" in text (model_analyzer's "Registered images: 32"), or -1. */
static double after(const char *text, const char *key) {
    const char *at = strstr(text, key);
    return at ? strtod(at + strlen(key), NULL) : -1;
}

static vw_status analyze(model_stats *st, vw__capture *c, const char *model, vw_error *err) {
    enum { OUT_SIZE = 16384 };
    char *out = malloc(OUT_SIZE);
    if (!out) return vw_error_set(err, VW_ERR_NOMEM, model, "model_analyzer output");
    char *argv[] = {"colmap", "model_analyzer", "--path", (char *)model, NULL};
    vw_spawn sp = {.argv = argv, .log = c->log, .capture = out, .capture_size = OUT_SIZE};
    vw_status s = vw_spawn_run(&sp, err);
    st->registered = (long)after(out, "Registered images:");
    st->points = (long)after(out, "Points:");
    st->reproj = after(out, "Mean reprojection error:");
    free(out);
    if (s != VW_OK) return s;
    if (st->registered < 0 || st->points < 0)
        return vw_error_set(err, VW_ERR_FORMAT, model, "colmap model_analyzer printed no counts (see colmap/log.txt)");
    return VW_OK;
}

vw_status vw__capture_no_model(const vw__capture *c, vw_error *err) {
    return vw_error_set(err, VW_ERR_VALUE, c->images,
                        "COLMAP could not build a model from these %d images: too few good matches between them "
                        "(more overlap between neighbouring photos, about 10-20 degrees apart; more texture; less "
                        "blur); its reasons are in %s/log.txt",
                        c->n_images, c->colmap);
}

/* Measures colmap/sparse/<k> for every k; best is the one with the most registered images. */
static vw_status pick_largest(char *best, size_t size, model_stats *bs, int *n_models, vw__capture *c, vw_error *err) {
    char sparse[VW_PATH_MAX];
    *n_models = 0;
    bs->registered = -1;
    vw_status s = vw_path_join(sparse, sizeof sparse, c->colmap, "sparse", err);
    for (int k = 0; s == VW_OK; k++) {
        char name[16], model[VW_PATH_MAX];
        snprintf(name, sizeof name, "%d", k);
        if ((s = vw_path_join(model, sizeof model, sparse, name, err)) != VW_OK || !vw_path_is_dir(model)) break;
        model_stats st = {0, 0, 0};
        s = analyze(&st, c, model, err);
        if (s == VW_OK && st.registered > bs->registered) *bs = st, snprintf(best, size, "%s", model);
        ++*n_models;
    }
    return s == VW_OK && *n_models == 0 ? vw__capture_no_model(c, err) : s;
}

/* The images of c->names that the kept model has no pose for. */
static vw_status list_unregistered(vw__capture *c, vw_process_result *res, vw_error *err) {
    vw_scene scene;
    vw_scene_options so = {.holdout_every = -1};
    vw_status s = vw_scene_load(&scene, c->work, &so, err);
    if (s != VW_OK) return s;
    res->n_unregistered = 0;
    for (int i = 0; i < c->n_images; i++) {
        int found = 0;
        for (int v = 0; v < scene.n_views && !found; v++)
            found = strcmp(scene.views[v].name, c->names[i]) == 0;
        if (found) continue;
        if (res->n_unregistered < VW_CAPTURE_MAX_LISTED)
            snprintf(res->unregistered[res->n_unregistered], sizeof res->unregistered[0], "%s", c->names[i]);
        res->n_unregistered++;
    }
    vw_scene_free(&scene);
    return VW_OK;
}

vw_status vw__capture_summary(vw__capture *c, vw_process_result *res, vw_error *err) {
    char best[VW_PATH_MAX], dst[VW_PATH_MAX];
    model_stats st = {0, 0, 0};
    vw_status s = pick_largest(best, sizeof best, &st, &res->n_models, c, err);
    if (s != VW_OK) return s;
    res->n_given = c->n_images;
    res->n_registered = (int)st.registered;
    res->n_points = st.points;
    res->mean_reproj_px = st.reproj;
    s = vw_path_join(dst, sizeof dst, c->work, "sparse", err);
    if (s == VW_OK) s = vw_mkdir_p(dst, err);
    if (s == VW_OK) s = vw_path_join(dst, sizeof dst, c->work, "sparse/0", err);
    if (s != VW_OK) return s;
    if (rename(best, dst) != 0) return vw_error_set(err, VW_ERR_IO, best, "cannot move it to %s", dst);
    return list_unregistered(c, res, err);
}
