/* Tests of src/capture that need neither COLMAP nor ffmpeg: EXIF, orientation, sharpness,
 * the similarity alignment, the "auto" rules, spawning without a shell, and the messages for
 * missing tools and bad paths. (test_process_slow runs the real thing.) */
#include <stdlib.h>
#include <unistd.h>

#include "capture/align.h"
#include "capture/capture.h"
#include "capture/capture_internal.h"
#include "capture/exif.h"
#include "capture/sharpness.h"
#include "capture/spawn.h"
#include "core/fileio.h"
#include "data/image.h"
#include "vw_test.h"

/* A JPEG's start with an APP1 Exif block: IFD0 {Orientation, ExifIFD pointer}, Exif IFD
 * {FocalLengthIn35mmFilm}; big or little endian. Returns its size. */
static size_t fake_jpeg(uint8_t *b, int big, int orientation, int focal) {
    uint8_t t[64] = {0};
    size_t n = 0;
#define P16(v)                                                                                                         \
    (big ? (t[n++] = (uint8_t)((v) >> 8), t[n++] = (uint8_t)(v))                                                       \
         : (t[n++] = (uint8_t)(v), t[n++] = (uint8_t)((v) >> 8)))
#define P32(v) (big ? (P16((v) >> 16), P16((v)&0xffff)) : (P16((v)&0xffff), P16((v) >> 16)))
    t[n++] = big ? 'M' : 'I', t[n++] = big ? 'M' : 'I';
    P16(42), P32(8);
    P16(2); /* IFD0 at 8: two entries */
    P16(0x0112), P16(3), P32(1), P16(orientation), P16(0);
    P16(0x8769), P16(4), P32(1), P32(38); /* the Exif IFD at 8 + 2 + 24 + 4 = 38 */
    P32(0);                               /* no next IFD */
    P16(1), P16(0xA405), P16(3), P32(1), P16(focal), P16(0), P32(0);
#undef P16
#undef P32
    size_t len = 2 + 6 + n, k = 0;
    b[k++] = 0xFF, b[k++] = 0xD8, b[k++] = 0xFF, b[k++] = 0xE1, b[k++] = (uint8_t)(len >> 8), b[k++] = (uint8_t)len;
    memcpy(b + k, "Exif\0\0", 6), k += 6;
    memcpy(b + k, t, n), k += n;
    b[k++] = 0xFF, b[k++] = 0xDA; /* start of scan: the parser stops here */
    return k;
}

static void test_exif(void) {
    uint8_t b[128];
    vw_exif ex;
    for (int big = 0; big < 2; big++) {
        size_t n = fake_jpeg(b, big, 6, 26);
        vw_exif_parse(&ex, b, n);
        VW_CHECK_INT(ex.orientation, 6);
        VW_CHECK_INT(ex.focal_35mm, 26);
        vw_exif_parse(&ex, b, n - 20); /* cut inside the block: defaults, no crash */
        VW_CHECK_INT(ex.orientation, 1);
    }
    const uint8_t png[8] = {0x89, 'P', 'N', 'G', 13, 10, 26, 10};
    vw_exif_parse(&ex, png, sizeof png);
    VW_CHECK_INT(ex.orientation, 1);
    VW_CHECK_INT(ex.focal_35mm, 0);
}

static void test_orientation(void) {
    /* stored 3 x 2:  a b c / d e f (one channel) */
    const uint8_t in[6] = {'a', 'b', 'c', 'd', 'e', 'f'};
    uint8_t out[6];
    int w, h;
    vw_orientation_size(&w, &h, 3, 2, 6);
    VW_CHECK(w == 2 && h == 3);
    vw_orientation_apply(out, in, 3, 2, 1, 6); /* 90 clockwise: d a / e b / f c */
    VW_CHECK(memcmp(out, "daebfc", 6) == 0);
    vw_orientation_apply(out, in, 3, 2, 1, 8); /* 90 anticlockwise: c f / b e / a d */
    VW_CHECK(memcmp(out, "cfbead", 6) == 0);
    vw_orientation_apply(out, in, 3, 2, 1, 3);
    VW_CHECK(memcmp(out, "fedcba", 6) == 0);
    vw_orientation_apply(out, in, 3, 2, 1, 2);
    VW_CHECK(memcmp(out, "cbafed", 6) == 0);
    vw_orientation_apply(out, in, 3, 2, 1, 5); /* transpose: a d / b e / c f */
    VW_CHECK(memcmp(out, "adbecf", 6) == 0);
    vw_orientation_apply(out, in, 3, 2, 1, 1);
    VW_CHECK(memcmp(out, in, 6) == 0);
}

static void test_sharpness_picks_the_sharp_frame(void) {
    enum { W = 32, H = 24 };
    static float sharp[W * H * 3], blurred[W * H * 3];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int k = 0; k < 3; k++)
                sharp[(y * W + x) * 3 + k] = ((x / 2 + y / 2) & 1) ? 0.9f : 0.1f;
    for (int y = 0; y < H; y++) /* a 3 x 3 box blur */
        for (int x = 0; x < W; x++)
            for (int k = 0; k < 3; k++) {
                float acc = 0;
                int cnt = 0;
                for (int dy = -1; dy <= 1; dy++)
                    for (int dx = -1; dx <= 1; dx++)
                        if (x + dx >= 0 && x + dx < W && y + dy >= 0 && y + dy < H)
                            acc += sharp[((y + dy) * W + x + dx) * 3 + k], cnt++;
                blurred[(y * W + x) * 3 + k] = acc / cnt;
            }
    double vs = vw_laplacian_variance(sharp, W, H), vb = vw_laplacian_variance(blurred, W, H);
    VW_CHECK(vs > 4 * vb);
    const double score[7] = {1, 5, 2, 2, 2, 9, 3};
    uint8_t keep[7];
    VW_CHECK_INT(vw_select_sharpest(keep, score, 7, 3), 3);
    VW_CHECK(keep[1] && !keep[0] && !keep[2]);
    VW_CHECK(keep[5] && !keep[3] && !keep[4]);
    VW_CHECK(keep[6]);
}

static void rot_from_axis(double R[9], const double axis[3], double angle) {
    double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]), x = axis[0] / n, y = axis[1] / n,
           z = axis[2] / n, c = cos(angle), s = sin(angle), C = 1 - c;
    const double m[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s, y * x * C + z * s, c + y * y * C,
                         y * z * C - x * s, z * x * C - y * s, z * y * C + x * s, c + z * z * C};
    memcpy(R, m, sizeof m);
}

static void test_alignment_recovers_a_similarity(void) {
    enum { N = 12 };
    vw_camera truth[N], est[N];
    double Q[9], s = 0.37, d[3] = {4, -2, 7};
    rot_from_axis(Q, (const double[3]){0.3, -1, 0.5}, 2.1);
    for (int i = 0; i < N; i++) {
        memset(&truth[i], 0, sizeof truth[i]);
        rot_from_axis(truth[i].R, (const double[3]){sin(i), 1, cos(3.0 * i)}, 0.4 + 0.2 * i);
        for (int a = 0; a < 3; a++)
            truth[i].t[a] = sin(1.7 * i + a) * 3;
        /* the same camera in a frame where x_true = s Q x_est + d: R_est = R_true Q, centre
         * c_est = Q^T (c_true - d) / s, t_est = -R_est c_est */
        double c[3], ce[3];
        vw_camera_center(c, &truth[i]);
        est[i] = truth[i];
        memset(est[i].R, 0, sizeof est[i].R);
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < 3; j++)
                    est[i].R[3 * r + k] += truth[i].R[3 * r + j] * Q[3 * j + k];
        for (int a = 0; a < 3; a++)
            ce[a] = (Q[a] * (c[0] - d[0]) + Q[3 + a] * (c[1] - d[1]) + Q[6 + a] * (c[2] - d[2])) / s;
        for (int a = 0; a < 3; a++)
            est[i].t[a] = -(est[i].R[3 * a] * ce[0] + est[i].R[3 * a + 1] * ce[1] + est[i].R[3 * a + 2] * ce[2]);
    }
    vw_pose_errors pe;
    vw_error err;
    VW_REQUIRE_OK(vw_pose_compare(&pe, est, truth, N, &err), &err);
    VW_CHECK_NEAR(pe.sim.s, s, 1e-9);
    for (int k = 0; k < 9; k++)
        VW_CHECK_NEAR(pe.sim.R[k], Q[k], 1e-9);
    VW_CHECK(pe.rot_max_deg < 1e-5);
    VW_CHECK(pe.pos_max < 1e-8);
    /* a camera turned by 2 degrees shows as 2 degrees */
    double turn[9], R0[9], c3[3];
    memcpy(R0, est[3].R, sizeof R0);
    vw_camera_center(c3, &est[3]);
    rot_from_axis(turn, (const double[3]){0, 1, 0}, 2 * M_PI / 180);
    memset(est[3].R, 0, sizeof est[3].R);
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++)
                est[3].R[3 * r + k] += turn[3 * r + j] * R0[3 * j + k];
    for (int a = 0; a < 3; a++) /* the same centre */
        est[3].t[a] = -(est[3].R[3 * a] * c3[0] + est[3].R[3 * a + 1] * c3[1] + est[3].R[3 * a + 2] * c3[2]);
    VW_REQUIRE_OK(vw_pose_compare(&pe, est, truth, N, &err), &err);
    VW_CHECK_NEAR(pe.rot_max_deg, 2.0, 1e-6);
    VW_CHECK(vw_pose_compare(&pe, est, truth, 2, &err) == VW_ERR_VALUE);
}

static void test_auto_rules(void) {
    VW_CHECK_INT(vw_capture_pick_matcher(VW_CAPTURE_MATCHER_AUTO, 0, 40), VW_CAPTURE_MATCHER_EXHAUSTIVE);
    VW_CHECK_INT(vw_capture_pick_matcher(VW_CAPTURE_MATCHER_AUTO, 1, 40), VW_CAPTURE_MATCHER_SEQUENTIAL);
    VW_CHECK_INT(vw_capture_pick_matcher(VW_CAPTURE_MATCHER_AUTO, 0, VW_CAPTURE_EXHAUSTIVE_MAX + 1),
                 VW_CAPTURE_MATCHER_SEQUENTIAL);
    VW_CHECK_INT(vw_capture_pick_matcher(VW_CAPTURE_MATCHER_EXHAUSTIVE, 1, 40), VW_CAPTURE_MATCHER_EXHAUSTIVE);
    VW_CHECK_INT(vw_capture_pick_model(VW_CAPTURE_MODEL_AUTO, 0), VW_CAPTURE_MODEL_SIMPLE_RADIAL);
    VW_CHECK_INT(vw_capture_pick_model(VW_CAPTURE_MODEL_AUTO, 26), VW_CAPTURE_MODEL_OPENCV);
    VW_CHECK_INT(vw_capture_pick_model(VW_CAPTURE_MODEL_AUTO, 50), VW_CAPTURE_MODEL_SIMPLE_RADIAL);
    VW_CHECK_INT(vw_capture_pick_model(VW_CAPTURE_MODEL_PINHOLE, 26), VW_CAPTURE_MODEL_PINHOLE);
}

static void test_spawn_passes_arguments_verbatim(void) {
    const char *dir = vw_test_tmpdir("test_capture/spawn");
    VW_REQUIRE(dir);
    char marker[4096], arg[2 * 4096 + 64], out[2 * 4096 + 128];
    snprintf(marker, sizeof marker, "%s/injected", dir);
    snprintf(arg, sizeof arg, "a b; $(touch %s) `touch %s` 'q\"", marker, marker);
    char *argv[] = {"printf", "[%s]\n", arg, NULL};
    vw_spawn sp = {.argv = argv, .capture = out, .capture_size = sizeof out};
    vw_error err;
    VW_REQUIRE_OK(vw_spawn_run(&sp, &err), &err);
    char want[2 * 4096 + 128];
    snprintf(want, sizeof want, "[%s]\n", arg);
    VW_CHECK_STR(out, want);
    VW_CHECK(!vw_path_is_file(marker));
    char *fails[] = {"sh", "-c", "echo the reason; exit 3", NULL};
    vw_spawn sf = {.argv = fails};
    VW_CHECK(vw_spawn_run(&sf, &err) == VW_ERR_IO);
    VW_CHECK(strstr(err.msg, "exit status 3") && strstr(err.msg, "the reason"));
    char *missing[] = {"veggie-no-such-program", NULL};
    vw_spawn sm = {.argv = missing};
    VW_CHECK(vw_spawn_run(&sm, &err) == VW_ERR_IO);
    VW_CHECK(strstr(err.msg, "veggie-no-such-program") != NULL);
}

static void test_missing_tools_and_bad_paths(void) {
    const vw_tool tools[] = {{"veggie-no-colmap", "colmap"}, {"sh", "dash"}, {"veggie-no-ffmpeg", "ffmpeg"}};
    vw_error err;
    VW_CHECK(vw_tools_check(tools, 3, &err) == VW_ERR_UNSUPPORTED);
    VW_CHECK(strstr(err.msg, "veggie-no-colmap and veggie-no-ffmpeg are not installed") != NULL);
    VW_CHECK(strstr(err.msg, "sudo apt-get install colmap ffmpeg") != NULL);
    VW_CHECK_OK(vw_tools_check(tools + 1, 1, &err), &err);

    const char *dir = vw_test_tmpdir("test_capture/paths");
    VW_REQUIRE(dir);
    char photos[4096], out[4096], file[4096];
    snprintf(photos, sizeof photos, "%s/photos", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    snprintf(file, sizeof file, "%s/out/keep.txt", dir);
    vw_process_options o;
    vw_process_defaults(&o);
    vw_process_result r;
    VW_CHECK(vw_process_run(&r, photos, out, &o, &err) == VW_ERR_IO);
    VW_CHECK(strstr(err.msg, "no such folder of photos or video file") != NULL);
    VW_REQUIRE_OK(vw_mkdir_p(photos, &err), &err);
    VW_REQUIRE_OK(vw_mkdir_p(out, &err), &err);
    VW_REQUIRE_OK(vw_write_file(file, "x", 1, &err), &err);
    VW_CHECK(vw_process_run(&r, photos, out, &o, &err) == VW_ERR_IO);
    VW_CHECK(strstr(err.msg, "exists and is not empty") != NULL);
    /* no colmap on PATH: the one message with the apt-get line */
    const char *path = getenv("PATH");
    char saved[8192];
    snprintf(saved, sizeof saved, "%s", path ? path : "");
    setenv("PATH", dir, 1);
    o.overwrite = 1;
    VW_CHECK(vw_process_run(&r, photos, out, &o, &err) == VW_ERR_UNSUPPORTED);
    VW_CHECK(strstr(err.msg, "colmap is not installed") && strstr(err.msg, "sudo apt-get install colmap"));
    setenv("PATH", saved, 1);
    VW_CHECK(vw_path_is_file(file)); /* nothing of the old output touched */
}

int stbi_write_jpg_to_func(void (*fn)(void *, void *, int), void *ctx, int x, int y, int comp, const void *data,
                           int quality);

typedef struct mem_buf {
    uint8_t *p;
    size_t n;
} mem_buf;

static void to_mem(void *ctx, void *data, int size) {
    mem_buf *m = ctx;
    uint8_t *grown = realloc(m->p, m->n + (size_t)size);
    if (!grown) return;
    memcpy(grown + m->n, data, (size_t)size);
    m->p = grown, m->n += (size_t)size;
}

/* A sideways phone photo (EXIF orientation 6: turn 90 degrees clockwise to view) comes out of the
 * photos stage upright: sides swapped, the stored left column on top. */
static void test_photos_are_written_upright(void) {
    enum { W = 48, H = 32 };
    const char *dir = vw_test_tmpdir("test_capture/upright");
    VW_REQUIRE(dir);
    char in_dir[4096], photo[4200], plain[4200];
    snprintf(in_dir, sizeof in_dir, "%s/in", dir);
    snprintf(photo, sizeof photo, "%s/side.jpg", in_dir);
    snprintf(plain, sizeof plain, "%s/plain.jpg", in_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(in_dir, &err), &err);
    static uint8_t px[W * H * 3];
    for (int y = 0; y < H; y++) /* left third red, the rest grey */
        for (int x = 0; x < W; x++)
            for (int k = 0; k < 3; k++)
                px[(y * W + x) * 3 + k] = x < W / 3 ? (k == 0 ? 230 : 20) : 128;
    mem_buf jpg = {0};
    VW_REQUIRE(stbi_write_jpg_to_func(to_mem, &jpg, W, H, 3, px, 95) && jpg.n > 4);
    uint8_t app1[128];
    size_t n_app1 = fake_jpeg(app1, 0, 6, 0) - 2; /* its SOI and APP1, without the SOS stub */
    mem_buf both = {0};
    to_mem(&both, jpg.p, 2);                  /* SOI */
    to_mem(&both, app1 + 2, n_app1 - 2);      /* APP1 Exif */
    to_mem(&both, jpg.p + 2, (int)jpg.n - 2); /* the rest of stb's JPEG */
    VW_REQUIRE_OK(vw_write_file(photo, both.p, both.n, &err), &err);
    VW_REQUIRE_OK(vw_write_file(plain, jpg.p, jpg.n, &err), &err);
    free(jpg.p);
    free(both.p);
    vw_process_options o;
    vw_process_defaults(&o);
    vw__capture c = {.o = &o};
    snprintf(c.work, sizeof c.work, "%s", dir);
    snprintf(c.images, sizeof c.images, "%s/images", dir);
    VW_REQUIRE_OK(vw_mkdir_p(c.images, &err), &err);
    VW_REQUIRE_OK(vw__capture_photos(&c, in_dir, &err), &err);
    VW_CHECK_INT(c.n_images, 2);
    VW_CHECK(!c.same_size); /* 48x32 and 32x48: one camera each */
    vw_image img;
    snprintf(photo, sizeof photo, "%s/side.jpg", c.images);
    VW_REQUIRE_OK(vw_image_read(&img, photo, &err), &err);
    VW_CHECK(img.width == H && img.height == W);
    VW_CHECK(img.rgb[(1 * img.width + H / 2) * 3] > 0.8f);       /* top row: the stored left column, red */
    VW_CHECK(img.rgb[((W - 2) * img.width + H / 2) * 3] < 0.6f); /* bottom: grey */
    vw_image_free(&img);
    for (int i = 0; i < c.n_images; i++)
        free(c.names[i]);
    free(c.names);
}

int main(void) {
    VW_RUN(test_photos_are_written_upright);
    VW_RUN(test_exif);
    VW_RUN(test_orientation);
    VW_RUN(test_sharpness_picks_the_sharp_frame);
    VW_RUN(test_alignment_recovers_a_similarity);
    VW_RUN(test_auto_rules);
    VW_RUN(test_spawn_passes_arguments_verbatim);
    VW_RUN(test_missing_tools_and_bad_paths);
    return vw_test_finish();
}
