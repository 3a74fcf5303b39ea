/* scene.c: the scene model every reader fills: camera helpers, the holdout split, the extent. */
#include "data/scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const vw_scene_format_name[VW_SCENE_FORMAT_COUNT] = {
    [VW_SCENE_NERFSTUDIO] = "nerfstudio transforms.json",
    [VW_SCENE_INSTANT_NGP] = "instant-ngp transforms.json",
    [VW_SCENE_NERF_SYNTHETIC] = "NeRF-synthetic transforms.json",
    [VW_SCENE_COLMAP_BINARY] = "COLMAP sparse model (binary)",
    [VW_SCENE_COLMAP_TEXT] = "COLMAP sparse model (text)",
};

const char *const vw_split_name[VW_SPLIT_COUNT] = {
    [VW_SPLIT_TRAIN] = "train",
    [VW_SPLIT_VAL] = "val",
    [VW_SPLIT_TEST] = "test",
};

/* 3DGS (Kerbl et al. 2023, getNerfppNorm): radius = 1.1 * the largest centre distance. */
static const double VW_EXTENT_MARGIN = 1.1;
/* 3DGS's llffhold: every 8th image is a test image. */

void vw_distortion_apply(double *xd, double *yd, const vw_distortion *d, double x, double y) {
    double r2 = x * x + y * y;
    double radial = 1.0 + r2 * (d->k1 + r2 * (d->k2 + r2 * d->k3));
    *xd = x * radial + 2.0 * d->p1 * x * y + d->p2 * (r2 + 2.0 * x * x);
    *yd = y * radial + d->p1 * (r2 + 2.0 * y * y) + 2.0 * d->p2 * x * y;
}

void vw_camera_downscale(vw_camera *cam, int factor) {
    if (factor <= 1) return;
    cam->width /= factor;
    cam->height /= factor;
    cam->fx /= factor;
    cam->fy /= factor;
    cam->cx /= factor;
    cam->cy /= factor;
}

void vw_camera_center(double c[3], const vw_camera *cam) {
    const double *R = cam->R, *t = cam->t;
    for (int i = 0; i < 3; i++)
        c[i] = -(R[0 + i] * t[0] + R[3 + i] * t[1] + R[6 + i] * t[2]);
}

int vw_scene_count_split(const vw_scene *scene, vw_split split) {
    int n = 0;
    for (int i = 0; i < scene->n_views; i++)
        n += scene->views[i].split == split;
    return n;
}

static void stem_of(char *out, size_t size, const char *name) {
    const char *b = strrchr(name, '/');
    b = b ? b + 1 : name;
    snprintf(out, size, "%s", b);
    char *dot = strrchr(out, '.');
    if (dot && dot != out) *dot = 0;
}

void vw_view_stem(char *out, size_t size, const char *(*name_at)(const void *ctx, int k), const void *ctx, int n,
                  int i) {
    char other[512];
    stem_of(out, size, name_at(ctx, i));
    int shared = 0;
    for (int k = 0; k < n && !shared; k++) {
        stem_of(other, sizeof other, name_at(ctx, k));
        shared = k != i && strcmp(other, out) == 0;
    }
    if (!shared) return;
    const char *name = name_at(ctx, i);
    while (name[0] == '.' && name[1] == '/')
        name += 2;
    snprintf(out, size, "%s", name);
    char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
    if (dot && (!slash || dot > slash + 1)) *dot = 0;
    for (char *c = out; *c; c++)
        if (*c == '/') *c = '_';
}

double vw_scene_extent(const vw_scene *scene) {
    int use_train = vw_scene_count_split(scene, VW_SPLIT_TRAIN) > 0;
    double mean[3] = {0, 0, 0};
    int n = 0;
    for (int i = 0; i < scene->n_views; i++) {
        if (use_train && scene->views[i].split != VW_SPLIT_TRAIN) continue;
        double c[3];
        vw_camera_center(c, &scene->views[i].cam);
        for (int k = 0; k < 3; k++)
            mean[k] += c[k];
        n++;
    }
    if (n == 0) return 0.0;
    for (int k = 0; k < 3; k++)
        mean[k] /= n;
    double max_d = 0.0;
    for (int i = 0; i < scene->n_views; i++) {
        if (use_train && scene->views[i].split != VW_SPLIT_TRAIN) continue;
        double c[3];
        vw_camera_center(c, &scene->views[i].cam);
        double d = sqrt((c[0] - mean[0]) * (c[0] - mean[0]) + (c[1] - mean[1]) * (c[1] - mean[1]) +
                        (c[2] - mean[2]) * (c[2] - mean[2]));
        if (d > max_d) max_d = d;
    }
    return VW_EXTENT_MARGIN * max_d;
}

typedef struct named_index {
    const char *name;
    int index;
} named_index;

static int cmp_named_index(const void *a, const void *b) {
    const named_index *x = a, *y = b;
    int c = strcmp(x->name, y->name);
    return c ? c : (x->index > y->index) - (x->index < y->index);
}

void vw_scene_apply_holdout(vw_scene *scene, const vw_scene_options *opt) {
    if (scene->has_explicit_split || scene->n_views == 0) return;
    int every = opt && opt->holdout_every ? opt->holdout_every : VW_DEFAULT_HOLDOUT_EVERY;
    for (int i = 0; i < scene->n_views; i++)
        scene->views[i].split = VW_SPLIT_TRAIN;
    if (every < 0) return;
    named_index *order = malloc((size_t)scene->n_views * sizeof *order);
    if (!order) { /* fall back to file order rather than fail a load over a split */
        for (int i = 0; i < scene->n_views; i += every)
            scene->views[i].split = VW_SPLIT_TEST;
        return;
    }
    for (int i = 0; i < scene->n_views; i++)
        order[i] = (named_index){scene->views[i].name, i};
    qsort(order, (size_t)scene->n_views, sizeof *order, cmp_named_index);
    for (int r = 0; r < scene->n_views; r += every)
        scene->views[order[r].index].split = VW_SPLIT_TEST;
    free(order);
}

void vw_scene_free(vw_scene *scene) {
    if (!scene) return;
    for (int i = 0; i < scene->n_views; i++) {
        free(scene->views[i].name);
        free(scene->views[i].image_path);
        free(scene->views[i].mask_path);
    }
    free(scene->views);
    free(scene->points);
    free(scene->point_rgb);
    free(scene->path);
    memset(scene, 0, sizeof *scene);
}
