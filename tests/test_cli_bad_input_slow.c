/* The bad-input corpus: every case is a malformed file, folder or option fed to the `veggie` CLI.
 * Each must end with exit status 1 (bad input) or 2 (bad usage), never a signal; print a short
 * message that names the offending file or option; and leave no output behind (no -o target, no
 * temporary file). The inputs are generated here, so the corpus needs nothing from outside.
 * (Named _slow: it starts the binary some fifty times, which is slow under the sanitizers.) */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <unistd.h>

#include "core/fileio.h"
#include "data/image.h"
#include "vw_test.h"

static char root[4096];
static const char *veggie;

static const char *at(const char *name) {
    static char paths[4][4096];
    static int next;
    char *p = paths[next++ % 4];
    VW_CHECK_INT(vw_path_join(p, 4096, root, name, NULL), VW_OK);
    return p;
}

static void write_bytes(const char *name, const void *data, size_t n) {
    char dir[4096];
    vw_path_dirname(dir, sizeof dir, at(name), NULL);
    vw_error err;
    vw_mkdir_p(dir, &err);
    FILE *fp = fopen(at(name), "wb");
    if (!fp) return;
    fwrite(data, 1, n, fp);
    fclose(fp);
}

static void write_text(const char *name, const char *text) {
    write_bytes(name, text, strlen(text));
}

/* A valid minimal 3DGS PLY header + n records of 62 floats, with optional corruption. */
static void write_splat_ply(const char *name, int declared, int actual, float poison) {
    char header[4096];
    int len = snprintf(header, sizeof header, "ply\nformat binary_little_endian 1.0\nelement vertex %d\n", declared);
    const char *props[] = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
    for (int i = 0; i < 9; i++)
        len += snprintf(header + len, sizeof header - (size_t)len, "property float %s\n", props[i]);
    for (int i = 0; i < 45; i++)
        len += snprintf(header + len, sizeof header - (size_t)len, "property float f_rest_%d\n", i);
    len += snprintf(
        header + len, sizeof header - (size_t)len,
        "property float opacity\nproperty float scale_0\nproperty float scale_1\nproperty float scale_2\n"
        "property float rot_0\nproperty float rot_1\nproperty float rot_2\nproperty float rot_3\nend_header\n");
    size_t body = (size_t)actual * 62 * sizeof(float);
    uint8_t *buf = calloc(1, (size_t)len + body);
    memcpy(buf, header, (size_t)len);
    uint8_t *f = buf + len; /* floats at any byte offset after the header: stored with memcpy */
    const float one = 1.0f;
    for (int i = 0; i < actual; i++)
        memcpy(f + (62 * (size_t)i + 58) * sizeof(float), &one, sizeof one); /* rot_0 = 1 */
    if (actual > 0) memcpy(f, &poison, sizeof poison);
    write_bytes(name, buf, (size_t)len + body);
    free(buf);
}

static void write_png_header_only(const char *name) {
    static const uint8_t sig[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    write_bytes(name, sig, sizeof sig);
}

static const char *good_transforms =
    "{\"camera_angle_x\": 0.69, \"frames\": [{\"file_path\": \"./img/a\", \"transform_matrix\": "
    "[[1,0,0,0],[0,1,0,0],[0,0,1,4],[0,0,0,1]]}]}";

typedef struct bad_case {
    const char *what; /* what is wrong */
    void (*setup)(void);
    const char *args;   /* after "veggie "; {R} is the case folder */
    const char *needle; /* must appear in stderr */
    const char *output; /* path (relative to the case folder) that must not exist afterwards, or NULL */
} bad_case;

/* ---- setups ---- */
static void s_none(void) {}
static void s_empty_ply(void) {
    write_bytes("empty.ply", "", 0);
}
static void s_dir_ply(void) {
    vw_error e;
    vw_mkdir_p(at("dir.ply"), &e);
}
static void s_truncated_ply(void) {
    write_splat_ply("trunc.ply", 10, 5, 0.0f);
}
static void s_huge_count_ply(void) {
    write_splat_ply("huge.ply", 2000000000, 1, 0.0f);
}
static void s_nan_ply(void) {
    write_splat_ply("nan.ply", 2, 2, NAN);
}
static void s_inf_ply(void) {
    write_splat_ply("inf.ply", 2, 2, INFINITY);
}
static void s_garbage_ply(void) {
    write_text("garbage.ply", "plx\nthis is not a ply\n");
}
static void s_bad_format_ply(void) {
    write_text("fmt.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n");
}
static void s_no_end_header(void) {
    write_text("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
}
static void s_frest_ply(void) {
    write_text("frest.ply",
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
               "property float f_dc_0\nproperty float f_dc_1\nproperty float f_dc_2\nproperty float f_rest_0\n"
               "property float f_rest_1\nproperty float opacity\nproperty float scale_0\nproperty float scale_1\n"
               "property float scale_2\nproperty float rot_0\nproperty float rot_1\nproperty float rot_2\n"
               "property float rot_3\nend_header\n0 0 0 0 0 0 0 0 0 0 0 0 1 0 0 0\n");
}
static void s_ascii_short_ply(void) {
    write_text("short.ply",
               "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
               "end_header\n1 2 3\n4 5\n");
}
static void s_bad_json(void) {
    write_text("badjson/transforms.json", "{\"frames\": [ {\"file_path\": \"a\", }");
}
static void s_empty_json(void) {
    write_text("emptyjson/transforms.json", "");
}
static void s_frames_not_array(void) {
    write_text("notarray/transforms.json", "{\"camera_angle_x\": 0.7, \"frames\": 3}");
}
static void s_matrix_3x4(void) {
    write_text("m34/transforms.json", "{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"a.png\", "
                                      "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}");
}
static void s_matrix_inf(void) {
    write_text("minf/transforms.json", "{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"a.png\", "
                                       "\"transform_matrix\": [[1e999,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
}
static void s_no_intrinsics(void) {
    write_text("noK/transforms.json", "{\"frames\": [{\"file_path\": \"a.png\", "
                                      "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
}
static void s_all_missing(void) {
    write_text("allmissing/transforms.json", good_transforms);
}
static void s_corrupt_image(void) {
    write_text("corrupt/transforms.json", good_transforms);
    write_text("corrupt/img/a.png", "this is not a png at all");
}
static void s_header_only_png(void) {
    write_text("hdrpng/transforms.json", good_transforms);
    write_png_header_only("hdrpng/img/a.png");
}
static void s_wrong_size_image(void) {
    write_text("wrongsize/transforms.json", "{\"fl_x\": 50, \"fl_y\": 50, \"cx\": 32, \"cy\": 32, \"w\": 64, \"h\": "
                                            "64, \"frames\": [{\"file_path\": \"a.png\", "
                                            "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,4],[0,0,0,1]]}]}");
    uint8_t px[8 * 8] = {0};
    vw_error e;
    vw_png_write_u8(at("wrongsize/a.png"), px, 8, 8, 1, &e); /* 8x8, the camera says 64x64 */
}
static void s_cameras_truncated(void) {
    static const uint8_t cams[] = {1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0}; /* 1 camera, cut inside */
    write_bytes("coltrunc/sparse/0/cameras.bin", cams, sizeof cams);
    write_bytes("coltrunc/sparse/0/images.bin", "\0\0\0\0\0\0\0\0", 8);
    write_bytes("coltrunc/sparse/0/points3D.bin", "\0\0\0\0\0\0\0\0", 8);
}
static void s_cameras_unknown_model(void) {
    write_text("colmodel/sparse/0/cameras.txt", "1 FISHEYE_WHATEVER 100 100 50 50 50\n");
    write_text("colmodel/sparse/0/images.txt", "");
    write_text("colmodel/sparse/0/points3D.txt", "");
}
static void s_images_unknown_camera(void) {
    write_text("colcam/sparse/0/cameras.txt", "1 PINHOLE 100 100 50 50 50 50\n");
    write_text("colcam/sparse/0/images.txt", "1 1 0 0 0 0 0 0 7 a.png\n\n");
    write_text("colcam/sparse/0/points3D.txt", "");
}
static void s_colmap_huge_count(void) {
    uint8_t cams[8] = {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x0f};
    write_bytes("colhuge/sparse/0/cameras.bin", cams, sizeof cams);
    write_bytes("colhuge/sparse/0/images.bin", "\0\0\0\0\0\0\0\0", 8);
    write_bytes("colhuge/sparse/0/points3D.bin", "\0\0\0\0\0\0\0\0", 8);
}
static void s_colmap_text_bad_line(void) {
    write_text("coltxt/sparse/0/cameras.txt", "1 PINHOLE 100 abc 50 50 50 50\n");
    write_text("coltxt/sparse/0/images.txt", "");
    write_text("coltxt/sparse/0/points3D.txt", "");
}
static void s_colmap_nan(void) {
    write_text("colnan/sparse/0/cameras.txt", "1 PINHOLE 100 100 nan 50 50 50\n");
    write_text("colnan/sparse/0/images.txt", "");
    write_text("colnan/sparse/0/points3D.txt", "");
}
static void s_file_as_folder(void) {
    write_text("afile", "x");
}
static void s_good_splat(void) {
    write_splat_ply("good.ply", 3, 3, 0.0f);
}
static void s_empty_assets(void) {
    vw_error e;
    vw_mkdir_p(at("noassets"), &e);
}
static void s_corrupt_asset(void) {
    write_text("badassets/x.obj", "v 1 2\nf 1 2 3 4 5\nthis is junk\n");
}
static void s_run_without_config(void) {
    vw_error e;
    vw_mkdir_p(at("emptyrun"), &e);
}

static const bad_case cases[] = {
    {"unknown command", s_none, "frobnicate", "frobnicate", NULL},
    {"unknown option", s_none, "info --frobnicate x", "--frobnicate", NULL},
    {"info: missing path", s_none, "info {R}/nothing-here", "nothing-here", NULL},
    {"info: empty PLY", s_empty_ply, "info {R}/empty.ply", "empty.ply", NULL},
    {"info: directory named .ply", s_dir_ply, "info {R}/dir.ply", "dir.ply", NULL},
    {"info: truncated PLY", s_truncated_ply, "info {R}/trunc.ply", "trunc.ply", NULL},
    {"info: PLY count beyond the file", s_huge_count_ply, "info {R}/huge.ply", "huge.ply", NULL},
    {"info: NaN in a PLY", s_nan_ply, "info {R}/nan.ply", "nan.ply", NULL},
    {"info: infinity in a PLY", s_inf_ply, "info {R}/inf.ply", "inf.ply", NULL},
    {"info: not a PLY", s_garbage_ply, "info {R}/garbage.ply", "garbage.ply", NULL},
    {"info: unknown PLY format", s_bad_format_ply, "info {R}/fmt.ply", "fmt.ply", NULL},
    {"info: PLY header never ends", s_no_end_header, "info {R}/noend.ply", "noend.ply", NULL},
    {"veggify: wrong f_rest count", s_frest_ply, "veggify {R}/frest.ply -o {R}/v0.ply", "frest.ply", "v0.ply"},
    {"info: ASCII PLY cut short", s_ascii_short_ply, "info {R}/short.ply", "short.ply", NULL},
    {"info: bad JSON", s_bad_json, "info {R}/badjson", "transforms.json", NULL},
    {"info: empty JSON", s_empty_json, "info {R}/emptyjson", "transforms.json", NULL},
    {"info: frames not an array", s_frames_not_array, "info {R}/notarray", "frames", NULL},
    {"info: 3x4 transform", s_matrix_3x4, "info {R}/m34", "transform_matrix", NULL},
    {"info: infinite transform", s_matrix_inf, "info {R}/minf", "transforms.json", NULL},
    {"info: no intrinsics", s_no_intrinsics, "info {R}/noK", "transforms.json", NULL},
    {"info: every image missing", s_all_missing, "info {R}/allmissing", "transforms.json", NULL},
    {"info: COLMAP truncated", s_cameras_truncated, "info {R}/coltrunc", "cameras.bin", NULL},
    {"info: COLMAP unknown model", s_cameras_unknown_model, "info {R}/colmodel", "FISHEYE_WHATEVER", NULL},
    {"info: COLMAP unknown camera id", s_images_unknown_camera, "info {R}/colcam", "images.txt", NULL},
    {"info: COLMAP huge count", s_colmap_huge_count, "info {R}/colhuge", "cameras.bin", NULL},
    {"info: COLMAP bad text line", s_colmap_text_bad_line, "info {R}/coltxt", "cameras.txt", NULL},
    {"info: COLMAP NaN", s_colmap_nan, "info {R}/colnan", "cameras.txt", NULL},
    {"train: missing data", s_none, "train {R}/nodata -o {R}/run1", "nodata", "run1"},
    {"train: negative iterations", s_none, "train {R}/x -o {R}/run2 --iterations -5", "--iterations", "run2"},
    {"train: downscale 0", s_none, "train {R}/x -o {R}/run3 --downscale 0", "--downscale", "run3"},
    {"train: background of two numbers", s_none, "train {R}/x -o {R}/run4 --background 1,1", "--background", "run4"},
    {"train: corrupt image", s_corrupt_image, "train {R}/corrupt -o {R}/run5 --iterations 10", "a.png", "run5"},
    {"train: PNG cut after its header", s_header_only_png, "train {R}/hdrpng -o {R}/run6 --iterations 10", "a.png",
     "run6"},
    {"train: image of the wrong size", s_wrong_size_image, "train {R}/wrongsize -o {R}/run7 --iterations 10", "a.png",
     "run7"},
    {"train: bad init points", s_garbage_ply, "train {R}/x -o {R}/run8 --init-points {R}/garbage.ply", "", "run8"},
    {"train: output under a file", s_file_as_folder, "train {R}/x -o {R}/afile/run", "", NULL},
    {"train: resume from nothing", s_none, "train {R}/x -o {R}/run9 --resume {R}/norun", "norun", "run9"},
    {"veggify: missing splat", s_none, "veggify {R}/none.ply -o {R}/v1.ply", "none.ply", "v1.ply"},
    {"veggify: truncated splat", s_truncated_ply, "veggify {R}/trunc.ply -o {R}/v2.ply", "trunc.ply", "v2.ply"},
    {"veggify: rho out of range", s_good_splat, "veggify {R}/good.ply -o {R}/v3.ply --rho 2", "--rho", "v3.ply"},
    {"veggify: unknown dropout", s_good_splat, "veggify {R}/good.ply -o {R}/v4.ply --dropout bogus", "--dropout",
     "v4.ply"},
    {"veggify: output under a file", s_good_splat, "veggify {R}/good.ply -o {R}/afile/v.ply", "afile", NULL},
    {"veggify: empty assets folder", s_empty_assets, "veggify {R}/good.ply -o {R}/v5.ply --assets {R}/noassets",
     "noassets", "v5.ply"},
    {"veggify: corrupt asset", s_corrupt_asset, "veggify {R}/good.ply -o {R}/v6.ply --assets {R}/badassets", "x.obj",
     "v6.ply"},
    {"catalog: missing assets folder", s_none, "catalog --assets {R}/nowhere", "nowhere", NULL},
    {"catalog: assets is a file", s_file_as_folder, "catalog --assets {R}/afile", "afile", NULL},
    {"render: missing input", s_none, "render {R}/none.ply -o {R}/r1", "none.ply", "r1"},
    {"render: zero samples", s_good_splat, "render {R}/good.ply -o {R}/r2 --spp 0", "--spp", "r2"},
    {"render: negative width", s_good_splat, "render {R}/good.ply -o {R}/r3 --width -1", "--width", "r3"},
    {"render: output under a file", s_good_splat, "render {R}/good.ply -o {R}/afile/r", "afile", NULL},
    {"demo: output under a file", s_file_as_folder, "demo --quick -o {R}/afile/d", "afile", NULL},
    {"export: missing input", s_none, "export {R}/none.ply -o {R}/e1", "none.ply", "e1"},
    {"export: output under a file", s_good_splat, "export {R}/good.ply -o {R}/afile/e", "afile", NULL},
    {"eval: missing run", s_none, "eval {R}/norun", "norun", NULL},
    {"eval: run without config", s_run_without_config, "eval {R}/emptyrun", "emptyrun", NULL},
};
enum { N_CASES = sizeof cases / sizeof cases[0] };

static char *slurp(const char *path) {
    char *d = NULL;
    size_t n;
    vw_error e;
    if (vw_read_file(&d, &n, path, 0, &e) != VW_OK) return calloc(1, 1);
    return d;
}

static int count_lines(const char *s) {
    int n = 0;
    for (const char *p = s; *p; p++)
        n += *p == '\n';
    return n;
}

static void expand(char *out, size_t size, const char *args) {
    size_t o = 0;
    for (const char *p = args; *p && o + 1 < size; p++) {
        if (strncmp(p, "{R}", 3) == 0) {
            o += (size_t)snprintf(out + o, size - o, "%s", root);
            p += 2;
        } else {
            out[o++] = *p;
        }
    }
    out[o] = 0;
}

static int leftover_temporaries(void) {
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "find '%s' -name '*.tmp.*' | grep -q .", root);
    return system(cmd) == 0;
}

static void run_case(const bad_case *c) {
    vw_test_current = c->what;
    c->setup();
    char args[8192], cmd[16384], err_path[4300];
    expand(args, sizeof args, c->args);
    snprintf(err_path, sizeof err_path, "%s/stderr.txt", root);
    snprintf(cmd, sizeof cmd, "'%s' %s >/dev/null 2>'%s'", veggie, args, err_path);
    int status = system(cmd);
    char *err = slurp(err_path);
    int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    int before = vw_test_failed_checks;
    if (code != 1 && code != 2)
        vw_test_fail(__FILE__, __LINE__, "%s: exit %d (signal or success), stderr: %s", c->what, code, err);
    if (c->needle[0] && !strstr(err, c->needle))
        vw_test_fail(__FILE__, __LINE__, "%s: stderr does not name \"%s\": %s", c->what, c->needle, err);
    /* one message (bad usage may add the usage line) */
    if (count_lines(err) > (code == 2 ? 3 : 2))
        vw_test_fail(__FILE__, __LINE__, "%s: more than one message: %s", c->what, err);
    if (c->output && (vw_path_is_file(at(c->output)) || vw_path_is_dir(at(c->output))))
        vw_test_fail(__FILE__, __LINE__, "%s: left output %s behind", c->what, c->output);
    if (leftover_temporaries()) vw_test_fail(__FILE__, __LINE__, "%s: left a temporary file behind", c->what);
    if (vw_test_failed_checks == before) vw_test_passed_checks++;
    printf("%s %s\n", vw_test_failed_checks == before ? "ok  " : "FAIL", c->what);
    free(err);
}

int main(void) {
    veggie = getenv("VW_VEGGIE");
    if (!veggie) {
        printf("VW_VEGGIE is not set (ctest sets it to the built veggie binary)\n");
        return 1;
    }
    const char *dir = vw_test_tmpdir("test_cli_bad_input");
    if (!dir) return 1;
    snprintf(root, sizeof root, "%s", dir);
    if (root[0] != '/') {
        char cwd[2048];
        if (getcwd(cwd, sizeof cwd)) snprintf(root, sizeof root, "%s/%s", cwd, dir);
    }
    printf("%d bad inputs\n", N_CASES);
    for (int i = 0; i < N_CASES; i++)
        run_case(&cases[i]);
    return vw_test_finish();
}
