/* Tier 2: automatic subject isolation (world.h vw_isolate) on the fox (../shared/data/fox), fast:
 * the 15,829 COLMAP points of fox/points3D.ply made into opaque Gaussians (the trainer's initial
 * splat, opacity raised), the 50 cameras. Checked against the hand-set oriented box that holds the
 * fox's head in front of the mount and the wall (docs/benchmarks.md "Subject isolation", found by looking at
 * renders of a trained fox splat): the wall is found as the background plane, nearly everything
 * isolated lies in the box, and the two kept sets overlap. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/scene.h"
#include "data/ply_points.h"
#include "data/scene_load.h"
#include "train/init.h"
#include "vw_test.h"
#include "world/world.h"
#include "world/select.h"

/* The hand-set box (`--obox 1.476,-0.855,-0.073,0,0,-27.9,1.25,1.05,1.7`): the rotation is
 * 27.9 degrees about -z, so the box's x axis is the wall's normal in the horizontal plane. */
static void hand_box(vw_select_options *o) {
    const float c[3] = {1.476f, -0.855f, -0.073f}, half[3] = {1.25f, 1.05f, 1.7f}, ang = -27.9f * (float)M_PI / 180;
    o->has_obox = 1;
    memcpy(o->obox_center, c, sizeof c), memcpy(o->obox_half, half, sizeof half);
    const float R[9] = {cosf(ang), -sinf(ang), 0, sinf(ang), cosf(ang), 0, 0, 0, 1};
    memcpy(o->obox_rot, R, sizeof R);
}

static void test_fox_isolate(const char *fox_dir) {
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, fox_dir, NULL, &err), &err);
    const char *pts_path = vw_test_data("fox/points3D.ply");
    VW_REQUIRE(pts_path);
    vw_points pts;
    VW_REQUIRE_OK(vw_points_read(&pts, pts_path, &err), &err);
    vw_gaussians g;
    VW_REQUIRE_OK(vw_init_from_points(&g, pts.xyz, pts.rgb, pts.n, pts.n, &err), &err);
    for (int i = 0; i < g.n; i++)
        vw_opacity(&g)[i] = 2.0f; /* 0.88: every point a surface */
    vw_camera *cams = malloc((size_t)sc.n_views * sizeof *cams);
    int *iso = malloc((size_t)g.n * sizeof *iso), *box = malloc((size_t)g.n * sizeof *box), n_iso, n_box;
    VW_REQUIRE(cams && iso && box);
    for (int i = 0; i < sc.n_views; i++)
        cams[i] = sc.views[i].cam;
    vw_select_options o;
    vw_select_stats st;
    memset(&o, 0, sizeof o);
    o.isolate = 1;
    o.keep_hidden = 1; /* isolation alone: these are SfM points, not a splat whose views were rendered */
    double t0 = vw_time_now();
    VW_REQUIRE_OK(vw_select(iso, &n_iso, &st, &g, NULL, cams, sc.n_views, &o, &err), &err);
    double secs = vw_time_now() - t0;
    memset(&o, 0, sizeof o);
    hand_box(&o);
    VW_REQUIRE_OK(vw_select(box, &n_box, NULL, &g, NULL, NULL, 0, &o, &err), &err);
    int both = 0;
    for (int a = 0, b = 0; a < n_iso && b < n_box;) {
        if (iso[a] == box[b])
            both++, a++, b++;
        else if (iso[a] < box[b])
            a++;
        else
            b++;
    }
    double iou = (double)both / (n_iso + n_box - both);
    printf("fox points: %d; isolated %d in %.2f s (dropped %d unseen, %d outside the sphere r %.2f, %d background, "
           "%d floaters, %d pieces); box %d; both %d, IoU %.3f, %.3f of the isolated in the box; plane %d "
           "(%.3f %.3f %.3f %.3f)\n",
           g.n, n_iso, secs, st.iso.n_unseen, st.iso.n_region, (double)st.iso.radius, st.iso.n_background,
           st.iso.n_outlier, st.iso.n_pieces, n_box, both, iou, (double)both / n_iso, st.iso.has_plane,
           (double)st.iso.plane[0], (double)st.iso.plane[1], (double)st.iso.plane[2], (double)st.iso.plane[3]);
    /* The wall: on the trained splat the plane is (0.890, -0.441, -0.117); within 10 degrees. */
    VW_CHECK(st.iso.has_plane);
    VW_CHECK(st.iso.plane[0] * 0.890f - st.iso.plane[1] * 0.441f - st.iso.plane[2] * 0.117f >
             cosf(10 * (float)M_PI / 180));
    /* Measured on these points: IoU 0.889, 0.920 of the isolated set in the box (docs/benchmarks.md). */
    VW_CHECK(iou > 0.85);
    VW_CHECK(both > 0.9 * n_iso);
    free(cams), free(iso), free(box);
    vw_gaussians_free(&g);
    vw_points_free(&pts);
    vw_scene_free(&sc);
}

int main(void) {
    const char *fox = vw_test_data("fox/transforms.json");
    if (!fox) {
        printf("skipped: VW_DATA/fox not found\n");
        return 0;
    }
    char dir[4096];
    vw_path_dirname(dir, sizeof dir, fox, NULL);
    test_fox_isolate(dir);
    printf("%s test_fox_isolate\n", vw_test_failed_checks ? "FAIL" : "ok  ");
    return vw_test_finish();
}
