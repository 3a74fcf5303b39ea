/* bench_isolate: automatic subject isolation (world.h vw_isolate) against a hand-set crop box on a
 * real splat and its dataset (issue 5: "show it on the fox against a hand-set box").
 *
 *   bench_isolate DATA SPLAT.ply [--box x0,y0,z0,x1,y1,z1] [--obox cx,cy,cz,rx,ry,rz,hx,hy,hz]
 *                 [--out DIR] [--view I]... [--downscale F] [--spp N] [--threads N] [--renders-only]
 *
 * Both selections start from the CLI's default opacity threshold (0.1). Prints the isolation's
 * steps and counts and its time; with a box, the box's count and the overlap of the two kept sets
 * (intersection, IoU, the share of each inside the other). With --out, for each --view (default:
 * the first, the middle and the last view) it writes DIR/isolate_VIEW.png, four across at 1/F
 * (default 8) of the photo's size: the photo with the isolated Gaussians' centres drawn red, the
 * photo with the box's drawn blue, the Veggie World of the isolated set, of the box's set (our
 * renderer, the dataset camera); --renders-only keeps the two renders (no photo: what goes into
 * the repository, docs/figures/isolate_fox.png).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "core/math3.h"
#include "core/pool.h"
#include "core/progress.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "data/splat_ply.h"
#include "render/render.h"
#include "report/frames_out.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"
#include "world/world.h"
#include "world/select.h"

#define BENCH_OPACITY_MIN 0.1f /* the CLI's default (cli_world.h: the trainer's prune threshold) */
#define BENCH_MAX_VIEWS 16

/* Photo of view v at cam's size (undistorted, downscaled), dimmed, with the kept centres drawn. */
static void draw_overlay(uint8_t *out, const vw_image *photo, const vw_camera *cam, const vw_gaussians *g,
                         const int *keep, int n_keep, const uint8_t colour[3]) {
    int w = cam->width, h = cam->height;
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++)
            out[3 * i + c] = (uint8_t)(255 * 0.6f * fminf(1, fmaxf(0, photo->rgb[3 * i + c])));
    for (int t = 0; t < n_keep; t++) {
        const float *p = vw_means(g) + 3 * keep[t];
        double q[3];
        for (int a = 0; a < 3; a++)
            q[a] = cam->R[3 * a] * p[0] + cam->R[3 * a + 1] * p[1] + cam->R[3 * a + 2] * p[2] + cam->t[a];
        if (!(q[2] > 0)) continue;
        int u = (int)floor(cam->fx * q[0] / q[2] + cam->cx), v = (int)floor(cam->fy * q[1] / q[2] + cam->cy);
        if (u < 0 || v < 0 || u >= w || v >= h) continue;
        memcpy(out + 3 * ((size_t)v * w + u), colour, 3);
    }
}

static int render_set(uint8_t *rgb, const vw_splat *s, const int *keep, int n_keep, const vw_catalog *cat,
                      const vw_camera *cam, int spp, vw_pool *pool) {
    vw_world w;
    vw_error err;
    vw_build_options bo = {0, VW_SCALE_UNIFORM};
    vw_world_source src = {&s->g, &s->assign, keep, n_keep, cat};
    if (vw_world_build(&w, NULL, &src, &bo, &err) != VW_OK) {
        fprintf(stderr, "bench_isolate: %s\n", err.msg);
        return -1;
    }
    vw_renderer *r;
    if (vw_renderer_new(&r, &w, &err) != VW_OK) {
        fprintf(stderr, "bench_isolate: %s\n", err.msg);
        vw_world_free(&w);
        return -1;
    }
    vw_render_options ro;
    memset(&ro, 0, sizeof ro);
    ro.spp = spp;
    vw_status st = vw_render_view(rgb, NULL, NULL, r, cam, &ro, pool, NULL, &err);
    vw_renderer_free(r);
    vw_world_free(&w);
    if (st != VW_OK) fprintf(stderr, "bench_isolate: %s\n", err.msg);
    return st == VW_OK ? 0 : -1;
}

static int write_figure(const char *dir, const vw_scene *sc, int v, int downscale, const vw_splat *s,
                        const vw_catalog *cat, const int *iso, int n_iso, const int *box, int n_box, int spp,
                        int renders_only, vw_pool *pool) {
    vw_camera cam = sc->views[v].cam;
    vw_image img = {0}, photo = {0};
    vw_error err;
    if (vw_image_read(&img, sc->views[v].image_path, &err) != VW_OK ||
        vw_image_undistort_downscale(&photo, &img, &cam, downscale, &err) != VW_OK) {
        fprintf(stderr, "bench_isolate: %s\n", err.msg);
        vw_image_free(&img);
        return -1;
    }
    vw_image_free(&img);
    vw_camera_downscale(&cam, downscale);
    cam.dist.active = 0;
    int w = cam.width, h = cam.height, panels = box ? 4 : 2, first = renders_only ? panels / 2 : 0;
    if (photo.width != w || photo.height != h) {
        fprintf(stderr, "bench_isolate: photo %dx%d, camera %dx%d\n", photo.width, photo.height, w, h);
        vw_image_free(&photo);
        return -1;
    }
    int across = panels - first;
    uint8_t *panel = malloc((size_t)w * h * 3), *fig = calloc((size_t)w * h * 3 * across, 1);
    int rc = panel && fig ? 0 : -1;
    static const uint8_t red[3] = {255, 40, 40}, blue[3] = {60, 140, 255};
    for (int p = first; p < panels && rc == 0; p++) {
        const int *k = p == 0 || p == 2 ? iso : box;
        int nk = p == 0 || p == 2 ? n_iso : n_box;
        if (panels == 2) k = iso, nk = n_iso;
        if (p < panels / 2)
            draw_overlay(panel, &photo, &cam, &s->g, k, nk, p == 0 ? red : blue);
        else
            rc = render_set(panel, s, k, nk, cat, &cam, spp, pool);
        for (int y = 0; y < h && rc == 0; y++)
            memcpy(fig + 3 * ((size_t)y * w * across + (size_t)(p - first) * w), panel + 3 * (size_t)y * w,
                   3 * (size_t)w);
    }
    char path[4096];
    const char *name = strrchr(sc->views[v].name, '/');
    name = name ? name + 1 : sc->views[v].name;
    snprintf(path, sizeof path, "%s/isolate_%.*s.png", dir, (int)strcspn(name, "."), name);
    if (rc == 0 && vw_render_write_png(path, fig, w * across, h, &err) != VW_OK) {
        fprintf(stderr, "bench_isolate: %s\n", err.msg);
        rc = -1;
    }
    if (rc == 0) printf("wrote %s\n", path);
    free(panel), free(fig);
    vw_image_free(&photo);
    return rc;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr,
                "usage: bench_isolate DATA SPLAT.ply [--box x0,y0,z0,x1,y1,z1] [--obox cx,cy,cz,rx,ry,rz,hx,hy,hz]\n"
                "                     [--out DIR] [--view I]... [--downscale F] [--spp N] [--threads N] "
                "[--renders-only]\n");
        return 2;
    }
    const char *data = argv[1], *splat_path = argv[2], *out = NULL;
    vw_select_options box_o;
    memset(&box_o, 0, sizeof box_o);
    box_o.opacity_min = BENCH_OPACITY_MIN;
    vw_error err;
    int has_box = 0, views[BENCH_MAX_VIEWS], n_views = 0, downscale = 8, spp = 16, threads = 0, renders_only = 0;
    for (int i = 3; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--renders-only")) {
            renders_only = 1;
            continue;
        }
        if (!v) {
            fprintf(stderr, "bench_isolate: %s needs a value\n", a);
            return 2;
        }
        i++;
        if (!strcmp(a, "--box")) {
            float b[6];
            if (vw_csv_parse_floats(b, 6, v, &err)) return fprintf(stderr, "bench_isolate: --box: %s\n", err.msg), 2;
            box_o.has_crop = has_box = 1;
            memcpy(box_o.crop_lo, b, sizeof box_o.crop_lo), memcpy(box_o.crop_hi, b + 3, sizeof box_o.crop_hi);
        } else if (!strcmp(a, "--obox")) {
            float b[9];
            if (vw_csv_parse_floats(b, 9, v, &err)) return fprintf(stderr, "bench_isolate: --obox: %s\n", err.msg), 2;
            box_o.has_obox = has_box = 1;
            memcpy(box_o.obox_center, b, sizeof box_o.obox_center);
            vw_mat3_from_euler_deg(box_o.obox_rot, b + 3);
            memcpy(box_o.obox_half, b + 6, sizeof box_o.obox_half);
        } else if (!strcmp(a, "--out"))
            out = v;
        else if (!strcmp(a, "--view") && n_views < BENCH_MAX_VIEWS)
            views[n_views++] = atoi(v);
        else if (!strcmp(a, "--downscale"))
            downscale = atoi(v);
        else if (!strcmp(a, "--spp"))
            spp = atoi(v);
        else if (!strcmp(a, "--threads"))
            threads = atoi(v);
        else
            return fprintf(stderr, "bench_isolate: unknown option %s\n", a), 2;
    }
    vw_scene sc;
    vw_splat s;
    if (vw_scene_load(&sc, data, NULL, &err) != VW_OK || vw_splat_read(&s, splat_path, &err) != VW_OK) {
        fprintf(stderr, "bench_isolate: %s\n", err.msg);
        return 1;
    }
    vw_camera *cams = malloc((size_t)sc.n_views * sizeof *cams);
    int *iso = malloc((size_t)s.g.n * sizeof *iso), *box = malloc((size_t)s.g.n * sizeof *box), n_iso = 0, n_box = 0;
    if (!cams || !iso || !box) return fprintf(stderr, "bench_isolate: no memory\n"), 1;
    for (int i = 0; i < sc.n_views; i++)
        cams[i] = sc.views[i].cam;
    vw_select_options o;
    memset(&o, 0, sizeof o);
    o.opacity_min = BENCH_OPACITY_MIN;
    o.isolate = 1;
    vw_select_stats st;
    double t0 = vw_time_now();
    if (vw_select(iso, &n_iso, &st, &s.g, NULL, cams, sc.n_views, &o, &err) != VW_OK) {
        fprintf(stderr, "bench_isolate: %s\n", err.msg);
        return 1;
    }
    double secs = vw_time_now() - t0;
    float focus[3] = {0};
    if (vw_cameras_focus(focus, cams, sc.n_views, &err) != VW_OK) printf("no look-at point: %s\n", err.msg);
    printf("%s: %d Gaussians, %d views; cameras' least-squares look-at point (%.3f, %.3f, %.3f)\n", splat_path, s.g.n,
           sc.n_views, (double)focus[0], (double)focus[1], (double)focus[2]);
    printf("isolation in %.2f s: %d opacity < %.1f, %d seen by under half the views, %d outside the sphere, "
           "%d on or behind the background plane, %d in small pieces, %d floaters; kept %d\n",
           secs, st.n_opacity, (double)BENCH_OPACITY_MIN, st.iso.n_unseen, st.iso.n_region, st.iso.n_background,
           st.iso.n_pieces, st.iso.n_outlier, n_iso);
    printf("  centre (%.3f, %.3f, %.3f) from %d hits, extent %.3f, radius %.3f, piece cell %.3f\n",
           (double)st.iso.center[0], (double)st.iso.center[1], (double)st.iso.center[2], st.iso.n_hits,
           (double)st.iso.extent, (double)st.iso.radius, (double)st.iso.piece_cell);
    if (st.iso.has_plane)
        printf("  background plane %.3f x + %.3f y + %.3f z + %.3f = 0\n", (double)st.iso.plane[0],
               (double)st.iso.plane[1], (double)st.iso.plane[2], (double)st.iso.plane[3]);
    if (has_box) {
        if (vw_select(box, &n_box, NULL, &s.g, NULL, NULL, 0, &box_o, &err) != VW_OK) {
            fprintf(stderr, "bench_isolate: %s\n", err.msg);
            return 1;
        }
        int both = 0;
        for (int a = 0, b = 0; a < n_iso && b < n_box;) {
            if (iso[a] == box[b])
                both++, a++, b++;
            else if (iso[a] < box[b])
                a++;
            else
                b++;
        }
        int uni = n_iso + n_box - both;
        printf("hand-set box: kept %d; both %d, IoU %.3f; %.3f of the isolated set is in the box, %.3f of the box's "
               "set was isolated\n",
               n_box, both, uni ? (double)both / uni : 1.0, n_iso ? (double)both / n_iso : 0.0,
               n_box ? (double)both / n_box : 0.0);
    }
    if (out) {
        vw_catalog cat;
        if (vw_catalog_builtin(&cat, &err) != VW_OK) return fprintf(stderr, "bench_isolate: %s\n", err.msg), 1;
        if (!s.assign.veggie) { /* a plain 3DGS splat: assign by shape, as `veggie render` does */
            vw_veggie_options vo;
            vw_veggie_options_default(&vo);
            vw_assignment_free(&s.assign);
            if (vw_veggie_assign_once(&s.assign, NULL, NULL, &s.g, &cat, &vo, NULL, &err) != VW_OK)
                return fprintf(stderr, "bench_isolate: %s\n", err.msg), 1;
        }
        if (n_views == 0) views[n_views++] = 0, views[n_views++] = sc.n_views / 2, views[n_views++] = sc.n_views - 1;
        vw_pool *pool = vw_pool_new(threads);
        for (int k = 0; k < n_views; k++) {
            if (views[k] < 0 || views[k] >= sc.n_views) continue;
            if (write_figure(out, &sc, views[k], downscale, &s, &cat, iso, n_iso, has_box ? box : NULL, n_box, spp,
                             renders_only, pool))
                return 1;
        }
        vw_pool_free(pool);
        vw_catalog_free(&cat);
    }
    free(cams), free(iso), free(box);
    vw_splat_free(&s);
    vw_scene_free(&sc);
    return 0;
}
