/* cmd_info.c: `veggie info PATH`: what a dataset holds (views found / listed / missing, splits,
 * resolutions, intrinsics, distortion, points, extent, image sizes checked against the cameras),
 * what a splat or point-cloud .ply holds (count, SH degree, extra properties, vegetable counts,
 * bounds), and what a run folder (config.json + splat.ply) holds. */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "core/sort.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/ply_points.h"
#include "data/scene_load.h"
#include "data/splat_ply.h"
#include "pipeline/run_folder.h"
#include "veggie/catalog.h"

#include <cJSON.h>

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
        while (k < n && !(w[k] == c->width && h[k] == c->height))
            k++;
        if (k < n)
            count[k]++;
        else if (n < INFO_MAX_SIZES)
            w[n] = c->width, h[n] = c->height, count[n++] = 1;
        else
            more++;
    }
    printf("resolution:  ");
    if (n == 1)
        printf("%dx%d (all views)\n", w[0], h[0]);
    else {
        for (int k = 0; k < n; k++)
            printf("%s%dx%d (%d view%s)", k ? ", " : "", w[k], h[k], count[k], count[k] == 1 ? "" : "s");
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
    } keys[4] = {{"fx", offsetof(vw_camera, fx)},
                 {"fy", offsetof(vw_camera, fy)},
                 {"cx", offsetof(vw_camera, cx)},
                 {"cy", offsetof(vw_camera, cy)}};
    int shared = 1;
    printf("intrinsics: ");
    for (int k = 0; k < 4; k++) {
        double lo, hi;
        value_range(&lo, &hi, sc, keys[k].offset);
        if (hi - lo <= 1e-9 * fmax(1.0, fabs(hi)))
            printf(" %s %.4f", keys[k].name, lo);
        else
            printf(" %s %.4f..%.4f", keys[k].name, lo, hi), shared = 0;
    }
    printf(" px (%s)\n", shared ? "shared by all views" : "per view");
    int n_dist = 0;
    const vw_distortion *d0 = NULL;
    int same = 1;
    for (int i = 0; i < sc->n_views; i++) {
        const vw_distortion *d = &sc->views[i].cam.dist;
        if (!d->active) continue;
        if (!d0)
            d0 = d;
        else
            same &= memcmp(&d->k1, &d0->k1, 5 * sizeof(double)) == 0;
        n_dist++;
    }
    if (!d0)
        printf("distortion:  none (pinhole)\n");
    else if (same)
        printf("distortion:  OpenCV k1 %g k2 %g k3 %g p1 %g p2 %g on %d of %d views (undistorted at load)\n", d0->k1,
               d0->k2, d0->k3, d0->p1, d0->p2, n_dist, sc->n_views);
    else
        printf("distortion:  OpenCV, per view, on %d of %d views (undistorted at load)\n", n_dist, sc->n_views);
}

static void print_points(const vw_scene *sc) {
    if (sc->n_points <= 0 || !sc->points) {
        printf("points:      none in the dataset (training starts from random points unless given some)\n");
        /* A cloud lying beside the dataset that it does not reference (the fox's points3D.ply). */
        static const char *const beside[] = {"points3D.ply", "sparse_pc.ply"};
        char dir[VW_PATH_MAX], p[VW_PATH_MAX];
        /* A path too long for a folder to be joined to has nothing beside it to find. */
        if (vw_path_is_dir(sc->path) ? vw_path_join(dir, sizeof dir, NULL, sc->path, NULL) != VW_OK
                                     : vw_path_dirname(dir, sizeof dir, sc->path, NULL) != VW_OK)
            return;
        for (size_t i = 0; i < sizeof beside / sizeof beside[0]; i++)
            if (vw_path_join(p, sizeof p, dir, beside[i], NULL) == 0 && vw_path_is_file(p))
                printf("             %s lies beside it, unreferenced: pass it to training explicitly\n", p);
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
    if (sc.n_views == 0) {
        /* no intrinsics, extent or images to summarise: a dataset without its photos is no dataset */
        vw_error_set(&err, VW_ERR_VALUE, path,
                     "no images found: %d listed, none there (COLMAP's go in images/ beside sparse/, a "
                     "transforms.json's where its file_path entries say)",
                     sc.n_listed);
        vw_scene_free(&sc);
        return vw_cli_fail("info", err.msg);
    }
    printf("dataset:     %s\n", path);
    printf("format:      %s\n", vw_scene_format_name[sc.format]);
    print_views(&sc);
    print_resolutions(&sc);
    print_intrinsics(&sc);
    print_points(&sc);
    printf("extent:      %.4f (1.1 x the largest distance of a training camera from their mean)\n",
           vw_scene_extent(&sc));
    vw_status s = check_images(&sc, &err);
    if (s == VW_OK) {
        vw_image_load_options lo = {.downscale = o->downscale};
        double bytes = (double)vw_images_bytes(&sc, &lo);
        printf("memory:      %.1f %s for the images as float at downscale %d\n",
               bytes >= 1e6 ? bytes / 1e6 : bytes / 1e3, bytes >= 1e6 ? "MB" : "kB", o->downscale);
    }
    vw_scene_free(&sc);
    return s == VW_OK ? 0 : vw_cli_fail("info", err.msg);
}

/* ---- .ply files ---- */

/* Bounds of n points [n][3]: the full box, and the 1st..99th percentile box (outliers are common). */
static void print_bounds(const char *label, const float *xyz, int n) {
    if (n <= 0) return;
    float *axis = malloc((size_t)n * sizeof *axis);
    if (!axis) return;
    float lo[3], hi[3], p1[3], p99[3];
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < n; i++)
            axis[i] = xyz[(size_t)i * 3 + k];
        qsort(axis, (size_t)n, sizeof *axis, vw_cmp_float);
        lo[k] = axis[0], hi[k] = axis[n - 1];
        p1[k] = axis[(size_t)((n - 1) * 0.01)], p99[k] = axis[(size_t)((n - 1) * 0.99)];
    }
    free(axis);
    printf("%-12s (%.3f %.3f %.3f) .. (%.3f %.3f %.3f); 1st..99th percentile (%.3f %.3f %.3f) .. (%.3f %.3f %.3f)\n",
           label, (double)lo[0], (double)lo[1], (double)lo[2], (double)hi[0], (double)hi[1], (double)hi[2],
           (double)p1[0], (double)p1[1], (double)p1[2], (double)p99[0], (double)p99[1], (double)p99[2]);
}

/* The vegetable counts, named from pantry (a run's --assets; NULL: a splat of no known run, named
 * from the full built-in pantry, whose first sixteen are the default's). */
static void print_veggies(const vw_splat *sp, const char *pantry) {
    if (!sp->assign.veggie) {
        printf("vegetables:  none assigned (no 'veggie' property)\n");
        return;
    }
    int counts[VW_CATALOG_MAX] = {0}, none = 0, top = -1, bad = 0;
    for (int i = 0; i < sp->g.n; i++) {
        int v = sp->assign.veggie[i];
        if (v < 0)
            none++;
        else if (v >= VW_CATALOG_MAX)
            bad++;
        else
            counts[v]++, top = v > top ? v : top;
    }
    vw_catalog cat;
    vw_error err;
    int have_names = vw_catalog_open(&cat, pantry ? pantry : "builtin:full", &err) == VW_OK;
    int named = have_names && top < cat.n;
    char from[VW_PATH_MAX + 64];
    if (named)
        snprintf(from, sizeof from, " (names from %s%s)", pantry ? "the run's pantry, " : "the built-in catalog",
                 pantry ? pantry : "");
    else
        snprintf(from, sizeof from, " (indices into the catalog used%s%s)", have_names ? "" : ": ",
                 have_names ? "" : err.msg);
    printf("vegetables:  %d assigned, %d none%s%s\n", sp->g.n - none - bad, none, from,
           bad ? ", some out of range" : "");
    for (int v = 0; v <= top; v++)
        if (counts[v])
            printf("  %3d %-16s %9d  %5.1f %%\n", v, named ? cat.items[v].name : "", counts[v],
                   100.0 * counts[v] / sp->g.n);
    if (have_names) vw_catalog_free(&cat);
}

static void print_splat(const vw_splat *sp, const char *pantry) {
    const vw_gaussians *g = &sp->g;
    printf("gaussians:   %d\n", g->n);
    printf("sh degree:   %d\n", sp->sh_degree);
    if (sp->n_extra) {
        printf("extra props: %d (", sp->n_extra);
        for (int k = 0; k < sp->n_extra; k++)
            printf("%s%s", k ? " " : "", sp->extra_names[k]);
        printf(")\n");
    }
    print_bounds("bounds:", vw_means(g), g->n);
    if (g->n > 0) {
        double mean_op = 0;
        int opaque = 0;
        const float *op = vw_opacity(g);
        for (int i = 0; i < g->n; i++) {
            double o = 1.0 / (1.0 + exp(-(double)op[i]));
            mean_op += o / g->n;
            opaque += o >= 0.1; /* 3DGS's pruning threshold */
        }
        float *sc = malloc((size_t)g->n * sizeof *sc);
        if (sc) {
            const float *ls = vw_log_scales(g);
            for (int i = 0; i < g->n; i++) {
                float m = ls[(size_t)i * 3];
                for (int k = 1; k < 3; k++)
                    m = ls[(size_t)i * 3 + k] > m ? ls[(size_t)i * 3 + k] : m;
                sc[i] = m;
            }
            qsort(sc, (size_t)g->n, sizeof *sc, vw_cmp_float);
            printf("scales:      largest standard deviation per Gaussian: median %.4g, 99th percentile %.4g\n",
                   exp((double)sc[g->n / 2]), exp((double)sc[(size_t)((g->n - 1) * 0.99)]));
            free(sc);
        }
        printf("opacity:     mean %.3f, %d (%.1f %%) at 0.1 or more\n", mean_op, opaque, 100.0 * opaque / g->n);
    }
    print_veggies(sp, pantry);
}

/* pantry: as print_veggies. */
static int info_ply(const char *path, const char *pantry) {
    vw_splat sp;
    vw_error err, err_points;
    if (vw_splat_read(&sp, path, &err) == VW_OK) {
        printf("splat:       %s\n", path);
        print_splat(&sp, pantry);
        vw_splat_free(&sp);
        return 0;
    }
    /* Not a splat: perhaps a point cloud (points3D.ply, sparse_pc.ply). */
    vw_points pts;
    if (vw_points_read(&pts, path, &err_points) != VW_OK) return vw_cli_fail("info", err.msg);
    printf("points:      %s\n", path);
    printf("count:       %d%s (a point cloud, not a splat: %s)\n", pts.n, pts.rgb ? " with colours" : "",
           strchr(err.msg, ':') ? strchr(err.msg, ':') + 2 : err.msg);
    print_bounds("bounds:", pts.xyz, pts.n);
    vw_points_free(&pts);
    return 0;
}

/* ---- run folders ---- */

static void print_scalar(const char *prefix, const cJSON *it) {
    if (cJSON_IsString(it))
        printf("  %s%s: %s\n", prefix, it->string, it->valuestring);
    else if (cJSON_IsNumber(it))
        printf("  %s%s: %g\n", prefix, it->string, it->valuedouble);
    else if (cJSON_IsBool(it))
        printf("  %s%s: %s\n", prefix, it->string, cJSON_IsTrue(it) ? "true" : "false");
}

/* config.json's settings: the top level's and one level down (e.g. "resolved"). */
static int print_config(const char *path) {
    char *text;
    size_t n;
    vw_error err;
    if (vw_read_file(&text, &n, path, 64 << 20, &err) != VW_OK) return vw_cli_fail("info", err.msg);
    cJSON *root = cJSON_ParseWithLength(text, n);
    free(text);
    if (!cJSON_IsObject(root)) {
        cJSON_Delete(root);
        char msg[4200];
        snprintf(msg, sizeof msg, "%s: not a JSON object", path);
        return vw_cli_fail("info", msg);
    }
    printf("config:      %s\n", path);
    const cJSON *it;
    cJSON_ArrayForEach(it, root) print_scalar("", it);
    cJSON_ArrayForEach(it, root) {
        if (!cJSON_IsObject(it)) continue;
        char prefix[128];
        snprintf(prefix, sizeof prefix, "%s.", it->string);
        const cJSON *sub;
        cJSON_ArrayForEach(sub, it) print_scalar(prefix, sub);
    }
    cJSON_Delete(root);
    return 0;
}

static int info_run(const char *dir) {
    char cfg[VW_PATH_MAX], splat[VW_PATH_MAX];
    vw_error err;
    if (vw_path_join(splat, sizeof splat, dir, "splat.ply", &err) != VW_OK) return vw_cli_fail("info", err.msg);
    printf("run:         %s\n", dir);
    /* config.json is optional: a path too long to join names no file. */
    if (vw_path_join(cfg, sizeof cfg, dir, "config.json", NULL) == VW_OK && vw_path_is_file(cfg)) {
        int rc = print_config(cfg);
        if (rc) return rc;
    }
    char pantry[VW_PATH_MAX];
    /* info describes what is there: a config that cannot name the pantry is said, not fatal. */
    if (vw_run_assets(pantry, sizeof pantry, dir, &err) != VW_OK)
        fprintf(stderr, "veggie info: warning: %s; vegetables named from the built-in pantry\n", err.msg);
    return info_ply(splat, pantry[0] ? pantry : "builtin");
}

static int is_run(const char *dir) {
    char p[VW_PATH_MAX];
    return vw_path_join(p, sizeof p, dir, "splat.ply", NULL) == 0 && vw_path_is_file(p);
}

static const vw_opt info_opts_table[] = {
    {"holdout-every", 0, VW_OPT_INT, offsetof(info_opts, holdout_every), "N",
     "for datasets without named splits: every Nth view (by name) is a test view; -1 none", -1, 1e6, NULL, 0},
    {"downscale", 0, VW_OPT_INT, offsetof(info_opts, downscale), "N", "downscale factor for the image memory estimate",
     1, 64, NULL, 0},
};
static const vw_opt_group info_groups[] = {VW_OPT_GROUP(info_opts_table, 0)};

int vw_cmd_info(int argc, char **argv) {
    info_opts o = {VW_DEFAULT_HOLDOUT_EVERY, 1}, defaults = o;
    const vw_cmd_spec spec = {
        "info",
        "PATH [options]",
        "Summarise PATH: a dataset (transforms.json in its three dialects, or a COLMAP model: views "
        "found, listed and missing, splits, resolutions, intrinsics, distortion, points, scene "
        "extent), a splat or point-cloud .ply (count, SH degree, extra properties, vegetable counts, "
        "bounds), or a run folder (config.json + splat.ply).",
        info_groups,
        1,
        1,
        1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &o, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    const char *path = args.positional[0];
    if (vw_path_has_ext(path, "ply")) {
        if (vw_path_is_dir(path)) {
            fprintf(stderr, "veggie info: %s: is a directory, expected a PLY file\n", path);
            return 1;
        }
        return info_ply(path, NULL);
    }
    if (vw_path_is_dir(path) && is_run(path)) return info_run(path);
    return info_dataset(path, &o);
}
