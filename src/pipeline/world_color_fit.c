/* world_color_fit.c: the world stage's colours from the photos (world_run.h, render/color_fit.h):
 * the run's training views loaded as training loaded them, the world traced in each, its gains
 * refitted. */
#include <stdlib.h>

#include "pipeline/world_internal.h"
#include "render/color_fit.h"
#include "render/render.h"
#include "train/dataset.h"

vw_status vw__run_world_fit_colors(vw_run_world *w, const vw_dataset *d, vw_pool *pool, FILE *log, vw_error *err) {
    int nv = d->scene.n_views;
    vw_camera *cams = malloc((size_t)nv * sizeof *cams);
    vw_image *photos = malloc((size_t)nv * sizeof *photos);
    vw_renderer *r = NULL;
    vw_status s = cams && photos ? vw_renderer_new(&r, &w->world, err)
                                 : vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d views", nv);
    int n = s == VW_OK ? vw_dataset_training_views(cams, photos, d) : 0;
    vw_render_options ro = {0};
    for (int a = 0; a < 3; a++)
        ro.up[a] = w->up[a];
    vw_color_fit_stats st;
    if (s == VW_OK && n > 0) s = vw_color_fit(&w->world, r, cams, photos, n, &ro, pool, log, &st, err);
    if (s == VW_OK && n > 0) {
        w->fitted = 1;
        if (log)
            fprintf(log,
                    "  colours from %d training photos: %d of %d instances seen, rms %.4f -> %.4f (linear) in "
                    "%.1f s\n",
                    st.views, st.instances_seen, st.instances, st.rms_before, st.rms_after, st.seconds);
    } else if (s == VW_OK && log)
        fprintf(log, "  colours: the Gaussians' (the dataset has no training view)\n");
    vw_renderer_free(r);
    free(cams), free(photos);
    return s;
}

/* The run's training size; for a splat that is no run's, photos brought to at most
 * VW_FIT_LONG_SIDE pixels on their long side (a phone's 4000 px photos would take 250 MB each). */
static int fit_downscale(const vw_run_world *w) {
    if (w->run_downscale > 0) return w->run_downscale;
    int f = 1;
    const vw_scene *sc = vw__run_world_scene(w);
    for (int v = 0; v < sc->n_views; v++) {
        const vw_camera *c = &sc->views[v].cam;
        int side = c->width > c->height ? c->width : c->height;
        while (side > f * VW_FIT_LONG_SIDE)
            f++;
    }
    return f;
}

vw_status vw__run_world_photos(vw_dataset *d, const vw_run_world *w, vw_pool *pool, vw_error *err) {
    vw_dataset_options dso = {.holdout_every = w->run_holdout_every, .downscale = fit_downscale(w)};
    for (int k = 0; k < 3; k++)
        dso.background[k] = w->run_background[k];
    return vw_dataset_load(d, vw__run_world_data(w), &dso, pool, err);
}
