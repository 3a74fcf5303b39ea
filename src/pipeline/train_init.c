/* train_init.c: the training stage's initial Gaussians (train_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "core/sort.h"
#include "data/ply_points.h"
#include "data/splat_ply.h"
#include "pipeline/train_internal.h"
#include "train/init.h"
#include "world/isolate.h"

/* The cameras' focus (their mean centre when their axes are parallel). */
static void cameras_focus(float focus[3], const vw_camera *cams, int n) {
    if (vw_cameras_focus(focus, cams, n, NULL) == VW_OK && isfinite(focus[0] + focus[1] + focus[2])) return;
    memset(focus, 0, 3 * sizeof *focus);
    for (int i = 0; i < n; i++) {
        double ctr[3];
        vw_camera_center(ctr, &cams[i]);
        for (int a = 0; a < 3; a++)
            focus[a] += (float)(ctr[a] / n);
    }
}

/* The cube random points start in: around the cameras' focus, of half-side
 * VW_RUN_INIT_BOX_FRACTION times their median distance to it (3DGS's cube of half-side 1.3 for
 * NeRF-synthetic cameras 4.03 away). A cube around the cameras themselves (an earlier rule) filled
 * the lego's views with floaters near the lens. */
static void random_box(float lo[3], float hi[3], const vw_scene *scene) {
    int n = scene->n_views;
    vw_camera *cams = malloc((size_t)(n > 0 ? n : 1) * sizeof *cams);
    double *dist = malloc((size_t)(n > 0 ? n : 1) * sizeof *dist);
    float focus[3] = {0, 0, 0};
    double half = 1.0;
    if (cams && dist && n > 0) {
        for (int i = 0; i < n; i++)
            cams[i] = scene->views[i].cam;
        cameras_focus(focus, cams, n);
        for (int i = 0; i < n; i++) {
            double ctr[3], d = 0;
            vw_camera_center(ctr, &cams[i]);
            for (int a = 0; a < 3; a++)
                d += (ctr[a] - focus[a]) * (ctr[a] - focus[a]);
            dist[i] = sqrt(d);
        }
        qsort(dist, (size_t)n, sizeof *dist, vw_cmp_double);
        if (dist[n / 2] > 0) half = VW_RUN_INIT_BOX_FRACTION * dist[n / 2];
    }
    for (int a = 0; a < 3; a++) {
        lo[a] = focus[a] - (float)half;
        hi[a] = focus[a] + (float)half;
    }
    free(cams);
    free(dist);
}

static vw_status init_from_ply(vw_gaussians *g, const char *path, vw_error *err) {
    vw_points pts;
    vw_status s = vw_points_read(&pts, path, err);
    if (s != VW_OK) return s;
    s = vw_init_from_points(g, pts.xyz, pts.rgb, pts.n, pts.n, err);
    vw_points_free(&pts);
    if (s != VW_OK) vw_error_prefix(err, path);
    return s;
}

/* DATA/points3D.ply when DATA is a folder (or DATA's folder when it is a file) that has one. */
static int points_beside(char *path, size_t size, const char *data_path) {
    char dir[VW_PATH_MAX];
    /* A path too long to take apart has nothing beside it (and must not fall back to ./). */
    if (vw_path_is_dir(data_path) ? vw_path_join(dir, sizeof dir, NULL, data_path, NULL) != VW_OK
                                  : vw_path_dirname(dir, sizeof dir, data_path, NULL) != VW_OK)
        return 0;
    return vw_path_join(path, size, dir, VW_RUN_INIT_POINTS_BESIDE, NULL) == VW_OK && vw_path_is_file(path);
}

/* Random starts: on the training views' rays (vw_init_rays); uniform in the cube without any. */
static vw_status random_starts(vw_gaussians *g, const vw_run_train_options *o, const vw_dataset *d, vw_error *err) {
    float lo[3], hi[3];
    random_box(lo, hi, &d->scene);
    vw_rng rng;
    vw_rng_seed(&rng, o->train.seed, 0x696e6974ULL /* "init" */);
    int nv = d->scene.n_views;
    vw_camera *cams = malloc((size_t)(nv > 0 ? nv : 1) * sizeof *cams);
    vw_image *photos = malloc((size_t)(nv > 0 ? nv : 1) * sizeof *photos);
    if (!cams || !photos) {
        free(cams), free(photos);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d views' starting rays", nv);
    }
    int n = d->images && d->split ? vw_dataset_training_views(cams, photos, d) : 0;
    vw_status s = n > 0 ? vw_init_rays(g, o->init_random, cams, photos, n, lo, hi, VW_RUN_INIT_RAY_DEPTH,
                                       VW_RUN_INIT_RAY_SHARE, o->init_random, &rng, err)
                        : vw_init_random(g, o->init_random, lo, hi, o->init_random, &rng, err);
    free(cams), free(photos);
    return s;
}

vw_status vw_run_initial_gaussians(vw_gaussians *g, const vw_run_train_options *o, const vw_dataset *d, vw_error *err) {
    if (o->init_points) return init_from_ply(g, o->init_points, err);
    const vw_scene *scene = &d->scene;
    char beside[VW_PATH_MAX];
    if (scene->n_points == 0 && points_beside(beside, sizeof beside, o->data)) {
        vw_note("starting from %s (the dataset names no points; --init-points overrides)", beside);
        return init_from_ply(g, beside, err);
    }
    if (scene->n_points > 0)
        return vw_init_from_points(g, scene->points, scene->point_rgb, scene->n_points, scene->n_points, err);
    return random_starts(g, o, d, err);
}
