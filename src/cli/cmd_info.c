/* cmd_info.c: `veggie info PATH`: what a dataset holds (views found / listed / missing, splits,
 * resolutions, intrinsics, distortion, points, extent, image sizes checked against the cameras). */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "data/image.h"
#include "data/scene.h"

/* Distinct image sizes listed before "and N more". */
enum { INFO_MAX_SIZES = 4 };

typedef struct info_opts {
    int holdout_every;
    int downscale;
} info_opts;

static void print_views(const vw_scene *sc) {
    printf("views:       %d found, %d listed, %d missing\n", sc->n_views, sc->n_listed, sc->n_missing);
    printf("splits:      train %d, val %d, test %d (%s)\n", vw_scene_count_split(sc, VW_SPLIT_TRAIN),
           vw_scene_count_split(sc, VW_SPLIT_VAL), vw_scene_count_split(sc, VW_SPLIT_TEST),
           sc->has_explicit_split ? "named by the dataset" : "held out by name order");
}

static void print_resolutions(const vw_scene *sc) {
    int w[INFO_MAX_SIZES], h[INFO_MAX_SIZES], count[INFO_MAX_SIZES], n = 0, more = 0;
    for (int i = 0; i < sc->n_views; i++) {
        const vw_camera *c = &sc->views[i].cam;
        int k = 0;
        while (k < n && !(w[k] == c->width && h[k] == c->height)) k++;
        if (k < n) count[k]++;
        else if (n < INFO_MAX_SIZES) w[n] = c->width, h[n] = c->height, count[n++] = 1;
        else more++;
    }
    printf("resolution:  ");
    if (n == 1) printf("%dx%d (all views)\n", w[0], h[0]);
    else {
        for (int k = 0; k < n; k++) printf("%s%dx%d (%d view%s)", k ? ", " : "", w[k], h[k], count[k], count[k] == 1 ? "" : "s");
        if (more) printf(", and %d view%s of other sizes", more, more == 1 ? "" : "s");
        printf("\n");
    }
}

/* min and max of one intrinsic over the views */
static void value_range(double *lo, double *hi, const vw_scene *sc, size_t offset) {
    *lo = DBL_MAX, *hi = -DBL_MAX;
    for (int i = 0; i < sc->n_views; i++) {
        double v = *(const double *)((const char *)&sc->views[i].cam + offset);
        if (v < *lo) *lo = v;
        if (v > *hi) *hi = v;
    }
}

static void print_intrinsics(const vw_scene *sc) {
    static const struct {
        const char *name;
        size_t offset;
    } keys[4] = {{"fx", offsetof(vw_camera, fx)}, {"fy", offsetof(vw_camera, fy)}, {"cx", offsetof(vw_camera, cx)},
                 {"cy", offsetof(vw_camera, cy)}};
    int shared = 1;
    printf("intrinsics: ");
    for (int k = 0; k < 4; k++) {
        double lo, hi;
        value_range(&lo, &hi, sc, keys[k].offset);
        if (hi - lo <= 1e-9 * fmax(1.0, fabs(hi))) printf(" %s %.4f", keys[k].name, lo);
        else printf(" %s %.4f..%.4f", keys[k].name, lo, hi), shared = 0;
    }
    printf(" px (%s)\n", shared ? "shared by all views" : "per view");
    int n_dist = 0;
    const vw_distortion *d0 = NULL;
    int same = 1;
    for (int i = 0; i < sc->n_views; i++) {
        const vw_distortion *d = &sc->views[i].cam.dist;
        if (!d->active) continue;
        if (!d0) d0 = d;
        else same &= memcmp(&d->k1, &d0->k1, 5 * sizeof(double)) == 0;
        n_dist++;
    }
    if (!d0) printf("distortion:  none (pinhole)\n");
    else if (same)
        printf("distortion:  OpenCV k1 %g k2 %g k3 %g p1 %g p2 %g on %d of %d views (undistorted at load)\n", d0->k1,
               d0->k2, d0->k3, d0->p1, d0->p2, n_dist, sc->n_views);
    else printf("distortion:  OpenCV, per view, on %d of %d views (undistorted at load)\n", n_dist, sc->n_views);
}

static void print_points(const vw_scene *sc) {
    if (sc->n_points <= 0 || !sc->points) {
        printf("points:      none in the dataset (training starts from random points unless given some)\n");
        return;
    }
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (int i = 0; i < sc->n_points; i++)
        for (int k = 0; k < 3; k++) {
            float v = sc->points[(size_t)i * 3 + k];
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
    printf("points:      %d%s, bounds (%.3f %.3f %.3f) .. (%.3f %.3f %.3f)\n", sc->n_points,
           sc->point_rgb ? " with colours" : "", (double)lo[0], (double)lo[1], (double)lo[2], (double)hi[0],
           (double)hi[1], (double)hi[2]);
}

/* Reads every image's header: each must exist, decode and match its camera. */
static vw_status check_images(const vw_scene *sc, vw_error *err) {
    for (int i = 0; i < sc->n_views; i++) {
        const vw_view *v = &sc->views[i];
        int w, h;
        vw_status s = vw_image_read_size(&w, &h, v->image_path, err);
        if (s != VW_OK) return s;
        if (w != v->cam.width || h != v->cam.height)
            return vw_error_set(err, VW_ERR_VALUE, v->image_path, "image is %dx%d but its camera (%s) says %dx%d", w, h,
                                v->name, v->cam.width, v->cam.height);
    }
    printf("images:      all %d headers read, sizes match their cameras\n", sc->n_views);
    return VW_OK;
}

static int info_dataset(const char *path, const info_opts *o) {
    vw_scene sc;
    vw_error err;
    vw_scene_options so = {.holdout_every = o->holdout_every};
    if (vw_scene_load(&sc, path, &so, &err) != VW_OK) return vw_cli_fail("info", err.msg);
    printf("dataset:     %s\n", path);
    printf("format:      %s\n", vw_scene_format_name[sc.format]);
    print_views(&sc);
    print_resolutions(&sc);
    print_intrinsics(&sc);
    print_points(&sc);
    printf("extent:      %.4f (1.1 x the largest distance of a training camera from their mean)\n", vw_scene_extent(&sc));
    vw_status s = check_images(&sc, &err);
    if (s == VW_OK) {
        vw_image_load_options lo = {.downscale = o->downscale};
        printf("memory:      %.1f MB for the images as float at downscale %d\n", (double)vw_images_bytes(&sc, &lo) / 1e6,
               o->downscale);
    }
    vw_scene_free(&sc);
    return s == VW_OK ? 0 : vw_cli_fail("info", err.msg);
}

int vw_cmd_info(int argc, char **argv) {
    info_opts o = {0, 1};
    const vw_opt opts[] = {
        {"holdout-every", 0, VW_OPT_INT, &o.holdout_every, "N",
         "for datasets without named splits: every Nth view (by name) is a test view; -1 none (default 8)", -1, 1e6, NULL},
        {"downscale", 0, VW_OPT_INT, &o.downscale, "N", "downscale factor for the image memory estimate (default 1)", 1, 64,
         NULL},
    };
    const vw_cmd_spec spec = {"info", "PATH [options]",
                              "Summarise a dataset (transforms.json in its three dialects, or a COLMAP model): views found, "
                              "listed and missing, splits, resolutions, intrinsics, distortion, points, scene extent.",
                              opts, (int)(sizeof opts / sizeof opts[0]), 1, 1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    return info_dataset(args.positional[0], &o);
}
