/* test_subject.c: the Veggie World of a capture is its subject, upright (subject_scenes.h).
 *
 * On each generated scene: the cameras alone drop the hidden Gaussians (<= 2 % left, the truth from
 * geometry: under the floor, inside or behind the subject) and keep every subject Gaussian a view
 * shows; isolation keeps >= 95 % of those and <= 2 % of the floor or wall and of the
 * hidden Gaussians; the up axis is within 3 degrees of the truth; the turntable path
 * stays on the side the cameras covered. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "render/orbit.h"
#include "splat/visibility.h"
#include "subject_scenes.h"
#include "vw_test.h"
#include "world/upright.h"
#include "world/select.h"
#include "world/world.h"

static float angle_deg(const float a[3], const float b[3]) {
    float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    float na = sqrtf(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), nb = sqrtf(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    return acosf(fmaxf(-1.0f, fminf(1.0f, d / (na * nb)))) * 180.0f / (float)M_PI;
}

/* The subject's Gaussians that some view shows (the rest are its own hidden back, covered by its
 * front: no pipeline can be asked to keep them), as visible [n] flags, and their count. */
static void visible_subject(unsigned char *visible, int *count, const subject_scene *s) {
    vw_raster_desc desc = vw_raster_desc_defaults();
    vw_raster *r = NULL;
    vw_error err;
    VW_REQUIRE_OK(vw_raster_new(&r, &desc, &err), &err);
    vw_raster_tape *tape = vw_raster_tape_new(r);
    float *w = malloc((size_t)s->g.n * sizeof *w);
    VW_REQUIRE(tape && w);
    VW_REQUIRE_OK(vw_splat_max_weight(w, r, tape, &s->g, s->cams, s->n_cams, 0, &err), &err);
    int k = 0;
    for (int i = 0; i < s->g.n; i++)
        k += visible[i] = i >= s->start[GROUP_SUBJECT] && i < s->start[GROUP_SUBJECT + 1] && w[i] >= VW_HIDDEN_WEIGHT;
    free(w);
    vw_raster_tape_free(tape);
    vw_raster_free(r);
    *count = k;
}

/* Isolates scene `which`; fills kept per group and the up the selection implies. */
static void isolate_scene(const subject_scene *s, int kept[GROUP_COUNT], float up[3], vw_up_source *src,
                          vw_select_stats *st, int isolate) {
    int n = s->g.n, nk = 0;
    int *keep = malloc((size_t)n * sizeof *keep);
    VW_REQUIRE(keep);
    vw_select_options o;
    vw_error err;
    memset(&o, 0, sizeof o);
    o.isolate = isolate;
    VW_REQUIRE_OK(vw_select(keep, &nk, st, &s->g, NULL, s->cams, s->n_cams, &o, &err), &err);
    subject_scene_count(kept, s, keep, nk);
    unsigned char *visible = malloc((size_t)n);
    VW_REQUIRE(visible);
    int n_visible;
    visible_subject(visible, &n_visible, s);
    kept[GROUP_SUBJECT] = 0;
    for (int t = 0; t < nk; t++)
        kept[GROUP_SUBJECT] += visible[keep[t]];
    free(visible);
    *src = vw_choose_up(up, NULL, st->iso.has_plane, st->iso.plane, s->cams, s->n_cams);
    free(keep);
}

static void check_scene(int which) {
    subject_scene s;
    VW_REQUIRE(subject_scene_make(&s, which) == 0);
    unsigned char *visible = malloc((size_t)s.g.n);
    VW_REQUIRE(visible);
    int n_subject, n_facing = s.start[GROUP_SUBJECT + 1] - s.start[GROUP_SUBJECT];
    visible_subject(visible, &n_subject, &s);
    free(visible);
    printf("%s: %d of the %d subject Gaussians facing a camera are shown by one\n", scene_name[which], n_subject,
           n_facing);
    VW_CHECK(n_subject >= 95 * n_facing / 100);
    int kept[GROUP_COUNT];
    float up[3], cam_up[3];
    vw_up_source src = VW_UP_DEFAULT;
    vw_select_stats st;
    /* Without isolation, the cameras alone take the hidden Gaussians away. */
    isolate_scene(&s, kept, up, &src, &st, 0);
    printf("%s, no isolation: kept subject %d, hidden %d of %d (%d dropped as hidden)\n", scene_name[which],
           kept[GROUP_SUBJECT], kept[GROUP_HIDDEN], s.start[GROUP_HIDDEN + 1] - s.start[GROUP_HIDDEN], st.n_hidden);
    VW_CHECK_INT(kept[GROUP_SUBJECT], n_subject);
    VW_CHECK(kept[GROUP_HIDDEN] <= 2 * (s.start[GROUP_HIDDEN + 1] - s.start[GROUP_HIDDEN]) / 100);
    isolate_scene(&s, kept, up, &src, &st, 1);
    vw_choose_up(cam_up, NULL, 0, NULL, s.cams, s.n_cams);
    printf("%s: kept subject %d/%d shown", scene_name[which], kept[GROUP_SUBJECT], n_subject);
    for (int k = GROUP_PLANE; k < GROUP_COUNT; k++)
        printf(" %s %d/%d", group_name[k], kept[k], s.start[k + 1] - s.start[k]);
    printf("; dropped %d unseen, %d region, %d background, %d pieces, %d floaters; radius %.2f", st.iso.n_unseen,
           st.iso.n_region, st.iso.n_background, st.iso.n_pieces, st.iso.n_outlier, (double)st.iso.radius);
    printf("; plane %d; up from %s, %.2f deg off (the cameras' mean up: %.1f deg off)\n", st.iso.has_plane,
           vw_up_source_name[src], (double)angle_deg(up, s.up), (double)angle_deg(cam_up, s.up));
    VW_CHECK(kept[GROUP_SUBJECT] >= 95 * n_subject / 100);
    for (int k = GROUP_PLANE; k <= GROUP_HIDDEN; k++)
        VW_CHECK(kept[k] <= 2 * (s.start[k + 1] - s.start[k]) / 100);
    VW_CHECK(angle_deg(up, s.up) <= 3.0f);
    VW_CHECK_INT(src, which == SCENE_WALL ? VW_UP_CAMERAS : VW_UP_SUPPORT);
    subject_scene_free(&s);
}

static void test_sheet(void) {
    check_scene(SCENE_SHEET);
}
static void test_floor(void) {
    check_scene(SCENE_FLOOR);
}
static void test_wall(void) {
    check_scene(SCENE_WALL);
}

/* Cameras all on one side (a vertical sweep, pitch 0 to 80 degrees, their azimuths within 0.3 and
 * their rolls within 3 degrees, 20 random sets): their x axes do not fix a vertical, so the floor
 * under the subject is taken as it was before the horizons were asked (two near-zero eigenvalues
 * gave a "vertical" far off, and the floor was refused). */
static void test_one_way_cameras_keep_the_floor(void) {
    enum { NC = 12, SETS = 20 };
    vw_camera cams[NC];
    const float target[3] = {0, 0, 0}, zup[3] = {0, 0, 1}, floor_plane[4] = {0, 0, 1, 0};
    unsigned seed = 11;
    int support = 0;
    for (int set = 0; set < SETS; set++) {
        for (int i = 0; i < NC; i++) {
            float r[2];
            for (int k = 0; k < 2; k++) {
                seed = seed * 1103515245u + 12345u;
                r[k] = (float)((seed >> 8) & 0xffff) / 65535.0f * 2 - 1;
            }
            float pitch = 80.0f * i / (NC - 1) * (float)M_PI / 180, az = 0.3f * r[0] * (float)M_PI / 180;
            float eye[3] = {4 * cosf(pitch) * cosf(az), 4 * cosf(pitch) * sinf(az), 4 * sinf(pitch) + 0.01f};
            vw_camera_look_at(&cams[i], eye, target, zup, 50, 64, 48);
            double roll = 3.0 * r[1] * M_PI / 180, c = cos(roll), sn = sin(roll), *R = cams[i].R;
            for (int a = 0; a < 3; a++) {
                double x = R[a], y = R[3 + a];
                R[a] = c * x + sn * y, R[3 + a] = -sn * x + c * y;
            }
        }
        float up[3];
        support += vw_choose_up(up, NULL, 1, floor_plane, cams, NC) == VW_UP_SUPPORT && up[2] > 0.999f;
    }
    printf("one-way cameras over a floor: the floor taken as the support in %d of %d camera sets\n", support, SETS);
    VW_CHECK_INT(support, SETS);
}

/* One subject Gaussian grown to 0.4 of the subject's radius is dropped by isolation as too large
 * (it would be one vegetable the size of half the subject); nearly all the rest are kept. */
static void test_giant_dropped(void) {
    subject_scene s;
    VW_REQUIRE(subject_scene_make(&s, SCENE_FLOOR) == 0);
    int n = s.g.n, nk = 0, nk2 = 0, *keep = malloc((size_t)n * sizeof *keep);
    VW_REQUIRE(keep);
    vw_select_options o;
    memset(&o, 0, sizeof o);
    o.isolate = 1;
    vw_select_stats st;
    vw_error err;
    VW_REQUIRE_OK(vw_select(keep, &nk, &st, &s.g, NULL, s.cams, s.n_cams, &o, &err), &err);
    VW_CHECK_INT(st.n_giant, 0);
    VW_REQUIRE(nk > 10 && st.iso.radius > 0);
    int big = keep[nk / 2];
    for (int a = 0; a < 3; a++)
        vw_log_scales(&s.g)[3 * big + a] = logf(0.4f * st.iso.radius);
    VW_REQUIRE_OK(vw_select(keep, &nk2, &st, &s.g, NULL, s.cams, s.n_cams, &o, &err), &err);
    int found = 0;
    for (int t = 0; t < nk2; t++)
        found |= keep[t] == big;
    printf("a Gaussian of 0.4 the subject's radius: %d too large, kept %d of %d before\n", st.n_giant, nk2, nk);
    VW_CHECK_INT(st.n_giant, 1);
    VW_CHECK(!found);
    VW_CHECK(nk2 >= 97 * nk / 100 && nk2 < nk); /* a few it hides from every camera go too */
    free(keep);
    subject_scene_free(&s);
}

/* A plane tilted 33 degrees off the vertical is no support, though the floor scene's cameras see it
 * as a floor (their ups within 65 degrees of its normal): their horizons say where the vertical is
 * (a figurine's random-start splat gave such a plane, and its world leaned). One tilted 10 degrees
 * still is. */
static void test_tilted_plane_is_no_support(void) {
    subject_scene s;
    VW_REQUIRE(subject_scene_make(&s, SCENE_FLOOR) == 0);
    float side[3], up[3], e2[3];
    vw_up_basis(side, e2, s.up);
    const float tilts[2] = {33, 10};
    const vw_up_source want[2] = {VW_UP_CAMERAS, VW_UP_SUPPORT};
    for (int t = 0; t < 2; t++) {
        float a = tilts[t] * (float)M_PI / 180, plane[4] = {0, 0, 0, 0};
        for (int k = 0; k < 3; k++)
            plane[k] = cosf(a) * s.up[k] + sinf(a) * side[k];
        float med = vw_cameras_up_angle(s.cams, s.n_cams, plane);
        vw_up_source src = vw_choose_up(up, NULL, 1, plane, s.cams, s.n_cams);
        printf("a plane %.0f deg off the vertical (cameras' ups %.1f deg off its normal): up from the %s\n",
               (double)tilts[t], (double)med, vw_up_source_name[src]);
        VW_CHECK(med <= VW_SUPPORT_MAX_ANGLE_DEG);
        VW_CHECK_INT(src, want[t]);
    }
    subject_scene_free(&s);
}

/* The cameras of the floor scene cover 190 degrees: the path sweeps that arc, and every frame's
 * eye stays within the cameras' azimuths and heights; a full ring of cameras gives a full turn. */
static void test_orbit_follows_coverage(void) {
    subject_scene s;
    VW_REQUIRE(subject_scene_make(&s, SCENE_FLOOR) == 0);
    vw_view_coverage c;
    vw_error err;
    VW_REQUIRE_OK(vw_view_coverage_of(&c, s.cams, s.n_cams, s.up, s.centre, &err), &err);
    printf("coverage: arc %.1f deg from %.1f, gap %.1f, elevation %.1f..%.1f\n", (double)c.az_arc_deg,
           (double)c.az_start_deg, (double)c.largest_gap_deg, (double)c.elevation_lo_deg, (double)c.elevation_hi_deg);
    VW_CHECK_NEAR(c.az_arc_deg, 190.0, 0.5);
    VW_CHECK_NEAR(c.elevation_lo_deg, 30.0, 0.5);
    vw_orbit_options o = {.frames = 24, .has_center = 1};
    memcpy(o.center, s.centre, sizeof o.center);
    memcpy(o.up, s.up, sizeof o.up);
    vw_orbit_fit_coverage(&o, &c);
    VW_CHECK_NEAR(o.sweep_deg, 190.0, 0.5);
    vw_camera path[24];
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    VW_REQUIRE_OK(vw_orbit_cameras(path, &o, lo, hi, &err), &err);
    vw_view_coverage pc;
    VW_REQUIRE_OK(vw_view_coverage_of(&pc, path, 24, s.up, s.centre, &err), &err);
    printf("path: arc %.1f deg from %.1f\n", (double)pc.az_arc_deg, (double)pc.az_start_deg);
    VW_CHECK(pc.az_arc_deg <= c.az_arc_deg + 0.5f);
    float d = fabsf(pc.az_start_deg - c.az_start_deg);
    VW_CHECK(d < 0.5f || d > 359.5f);
    /* Every frame is level: its right axis (camera x) is horizontal. */
    for (int f = 0; f < 24; f++)
        VW_CHECK_NEAR(path[f].R[0] * s.up[0] + path[f].R[1] * s.up[1] + path[f].R[2] * s.up[2], 0.0, 1e-5);
    subject_scene_free(&s);
    /* All round: 12 cameras on a ring. */
    vw_camera ring[12];
    const float zero[3] = {0, 0, 0}, zup[3] = {0, 0, 1};
    for (int k = 0; k < 12; k++) {
        float a = 2 * (float)M_PI * k / 12, eye[3] = {3 * cosf(a), 3 * sinf(a), 1};
        vw_camera_look_at(&ring[k], eye, zero, zup, 40, 64, 64);
    }
    VW_REQUIRE_OK(vw_view_coverage_of(&c, ring, 12, zup, zero, &err), &err);
    vw_orbit_options full = {0};
    vw_orbit_fit_coverage(&full, &c);
    VW_CHECK_NEAR(full.sweep_deg, 0.0, 0);
    VW_CHECK_NEAR(full.elevation_deg, atan(1.0 / 3.0) * 180 / M_PI, 0.01);
}

int main(void) {
    VW_RUN(test_sheet);
    VW_RUN(test_floor);
    VW_RUN(test_wall);
    VW_RUN(test_tilted_plane_is_no_support);
    VW_RUN(test_giant_dropped);
    VW_RUN(test_one_way_cameras_keep_the_floor);
    VW_RUN(test_orbit_follows_coverage);
    return vw_test_finish();
}
