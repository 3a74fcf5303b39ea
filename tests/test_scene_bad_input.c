/* Bad input to the scene readers: each kind gets one message naming the file and the problem, a
 * non-OK status and an empty scene, never a crash. */
#include <sys/stat.h>
#include <unistd.h>

#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "scene_fixtures.h"
#include "vw_test.h"

static char g_dir[4096];

/* A 4x4 camera-to-world identity, as JSON text. */
#define IDENT "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"

static void setup(void) {
    const char *d = vw_test_tmpdir("test_scene_bad_input");
    snprintf(g_dir, sizeof g_dir, "%s", d ? d : "");
    fx_write_png(g_dir, "a.png", 16, 12, 3, 0);
    fx_write_png(g_dir, "b.png", 16, 12, 3, 1);
}

/* Writes text as transforms.json, loads the folder, expects failure with `needle` in the message. */
static void expect_fail(const char *text, vw_status code, const char *needle, int line) {
    fx_write_text(g_dir, "transforms.json", text);
    vw_scene sc;
    vw_error err;
    vw_status s = vw_scene_load(&sc, g_dir, NULL, &err);
    if (s == code && strstr(err.msg, needle) && strstr(err.msg, "transforms.json") && sc.n_views == 0 && !sc.views)
        vw_test_passed_checks++;
    else
        vw_test_fail(__FILE__, line, "expected %s with \"%s\", got %s: \"%s\"", vw_status_string(code), needle,
                     vw_status_string(s), s == VW_OK ? "(loaded)" : err.msg);
    if (s == VW_OK) vw_scene_free(&sc);
}
#define EXPECT_FAIL(text, code, needle) expect_fail(text, code, needle, __LINE__)

static void test_truncated_json(void) {
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_ma",
                VW_ERR_FORMAT, "ends early (truncated?)");
    EXPECT_FAIL("{\"frames\": [", VW_ERR_FORMAT, "line 1");
    EXPECT_FAIL("", VW_ERR_FORMAT, "is empty");
}

static void test_garbled_json(void) {
    EXPECT_FAIL("{\n  \"fl_x\": 10,\n  \"frames\" [1]\n}", VW_ERR_FORMAT, "bad JSON at line 3, column 12");
    EXPECT_FAIL("{\"frames\": []} trailing", VW_ERR_FORMAT, "bad JSON at line 1, column 16, near 'trailing'");
    EXPECT_FAIL("[1, 2, 3]", VW_ERR_FORMAT, "top level is an array, expected a JSON object");
    EXPECT_FAIL("\xff\xfe binary", VW_ERR_FORMAT, "bad JSON at line 1, column 1");
}

static void test_nan_and_inf(void) {
    EXPECT_FAIL("{\"fl_x\": NaN, \"frames\": []}", VW_ERR_VALUE, "non-finite number 'NaN' at line 1, column 10");
    EXPECT_FAIL("{\"fl_x\": -Infinity, \"frames\": []}", VW_ERR_VALUE, "non-finite number '-Infinity'");
    EXPECT_FAIL(
        "{\"fl_x\": 1e999, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT
        "}]}",
        VW_ERR_VALUE, "transforms.json: \"fl_x\" is not finite");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[1,0,0,0],[0,1,-1e400,0],[0,0,1,0],[0,0,0,1]]}]}",
                VW_ERR_VALUE, "frame 0 (a.png): \"transform_matrix\"[1][2] is not finite");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"cx\": 1e309, "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_VALUE, "frame 0 (a.png): \"cx\" is not finite");
}

static void test_matrix_shape(void) {
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}",
                VW_ERR_FORMAT, "frame 0 (a.png): \"transform_matrix\" has 3 rows, expected 4");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[1,0,0,0],[0,1,0,0],[0,0,1],[0,0,0,1]]}]}",
                VW_ERR_FORMAT, "\"transform_matrix\" row 2 has 3 values, expected 4");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}]}",
                VW_ERR_FORMAT, "\"transform_matrix\" is a flat list of 16 numbers, expected 4 rows of 4");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,\"x\",1]]}]}",
                VW_ERR_FORMAT, "\"transform_matrix\"[3][2] is a string, expected a number");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[2,0,0,0],[0,2,0,0],[0,0,2,0],[0,0,0,1]]}]}",
                VW_ERR_VALUE, "rotation is not orthonormal");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}",
                VW_ERR_VALUE, "is a reflection");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": "
                "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]}]}",
                VW_ERR_VALUE, "bottom row is (0 0 1 1), expected (0 0 0 1)");
}

static void test_wrong_types(void) {
    EXPECT_FAIL("{\"fl_x\": \"abc\", \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT "}]}",
                VW_ERR_FORMAT, "transforms.json: \"fl_x\" is a string, expected a number");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": 5, \"transform_matrix\": " IDENT
                "}]}",
                VW_ERR_FORMAT, "frame 0: \"file_path\" is a number, expected a string");
    EXPECT_FAIL("{\"fl_x\": 10, \"frames\": {\"a\": 1}}", VW_ERR_FORMAT, "\"frames\" is an object, expected an array");
    EXPECT_FAIL("{\"fl_x\": 10, \"frames\": [17]}", VW_ERR_FORMAT, "frame 0: is a number, expected an object");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"k2\": [1], "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_FORMAT, "frame 0 (a.png): \"k2\" is an array, expected a number");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"mask_path\": true, "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_FORMAT, "frame 0: \"mask_path\" is a boolean, expected a string");
    EXPECT_FAIL(
        "{\"fl_x\": 10, \"w\": 16.5, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT
        "}]}",
        VW_ERR_VALUE, "image size w=16.5 h=12");
    EXPECT_FAIL(
        "{\"fl_x\": -10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT
        "}]}",
        VW_ERR_VALUE, "focal length -10");
    EXPECT_FAIL("{\"camera_angle_x\": 4, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT "}]}",
                VW_ERR_VALUE, "\"camera_angle_x\" is 4, expected (0, pi)");
    EXPECT_FAIL("{\"fl_x\": 10, \"train_filenames\": \"a.png\", \"frames\": [{\"file_path\": \"a.png\", "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_FORMAT, "\"train_filenames\" is a string, expected an array of file names");
    EXPECT_FAIL("{\"camera_model\": 3, \"frames\": []}", VW_ERR_FORMAT,
                "\"camera_model\" is a number, expected a string");
}

static void test_missing_keys(void) {
    EXPECT_FAIL("{\"fl_x\": 10}", VW_ERR_FORMAT, "transforms.json: no \"frames\" array");
    EXPECT_FAIL("{\"fl_x\": 10, \"frames\": [{\"transform_matrix\": " IDENT "}]}", VW_ERR_FORMAT,
                "frame 0: no \"file_path\"");
    EXPECT_FAIL("{\"fl_x\": 10, \"frames\": [{\"file_path\": \"a.png\"}]}", VW_ERR_FORMAT,
                "frame 0 (a.png): no \"transform_matrix\"");
    EXPECT_FAIL("{\"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT "}]}", VW_ERR_FORMAT,
                "frame 0 (a.png): no focal length: need \"fl_x\" or \"camera_angle_x\"");
}

static void test_zero_frames(void) {
    EXPECT_FAIL("{\"fl_x\": 10, \"frames\": []}", VW_ERR_VALUE, "\"frames\" is empty: no views");
    EXPECT_FAIL(
        "{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"x.png\", \"transform_matrix\": " IDENT
        "}, {\"file_path\": \"y\", \"transform_matrix\": " IDENT "}]}",
        VW_ERR_IO, "none of the 2 listed images exists (first:");
}

static void test_unsupported_lens(void) {
    EXPECT_FAIL("{\"camera_model\": \"OPENCV_FISHEYE\", \"fl_x\": 10, \"frames\": [{\"file_path\": \"a.png\", "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_UNSUPPORTED, "camera_model \"OPENCV_FISHEYE\" is not supported");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"k4\": 0.1, \"frames\": [{\"file_path\": \"a.png\", "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_UNSUPPORTED, "\"k4\" is 0.1");
}

static void test_directories_and_missing_files(void) {
    char p[4096];
    vw_error err;
    vw_path_join(p, sizeof p, g_dir, "adir", NULL);
    VW_REQUIRE_OK(vw_mkdir_p(p, &err), &err);
    EXPECT_FAIL(
        "{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"adir\", \"transform_matrix\": " IDENT
        "}]}",
        VW_ERR_IO, "frame 0 (adir): ");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"mask_path\": \"adir\", "
                "\"transform_matrix\": " IDENT "}]}",
                VW_ERR_IO, "mask ");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"frames\": [{\"file_path\": \"a.png\", \"mask_path\": "
                "\"m/none.png\", \"transform_matrix\": " IDENT "}]}",
                VW_ERR_IO, "mask_path m/none.png: no such file");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"ply_file_path\": \"pc.ply\", \"frames\": [{\"file_path\": "
                "\"a.png\", \"transform_matrix\": " IDENT "}]}",
                VW_ERR_IO, "ply_file_path pc.ply: no such file");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"ply_file_path\": \"adir\", \"frames\": [{\"file_path\": "
                "\"a.png\", \"transform_matrix\": " IDENT "}]}",
                VW_ERR_IO, "ply_file_path adir is a directory");
    fx_write_text(g_dir, "bad.ply",
                  "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
                  "z\nend_header\n1 2 3\n");
    EXPECT_FAIL("{\"fl_x\": 10, \"w\": 16, \"h\": 12, \"ply_file_path\": \"bad.ply\", \"frames\": [{\"file_path\": "
                "\"a.png\", \"transform_matrix\": " IDENT "}]}",
                VW_ERR_FORMAT, "bad.ply");
    /* transforms.json itself a folder */
    const char *d2 = vw_test_tmpdir("test_scene_bad_input_dir");
    VW_REQUIRE(d2);
    char dir2[4096];
    snprintf(dir2, sizeof dir2, "%s", d2);
    vw_path_join(p, sizeof p, dir2, "transforms.json", NULL);
    VW_REQUIRE_OK(vw_mkdir_p(p, &err), &err);
    vw_scene sc;
    VW_CHECK_FAILS(vw_scene_load(&sc, dir2, NULL, &err), &err, VW_ERR_IO, "transforms.json: is a directory");
    VW_CHECK_FAILS(vw_scene_load(&sc, p, NULL, &err), &err, VW_ERR_IO, "transforms.json: is a directory");
    /* a missing .json */
    vw_path_join(p, sizeof p, dir2, "nothing.json", NULL);
    VW_CHECK_FAILS(vw_scene_load(&sc, p, NULL, &err), &err, VW_ERR_IO, "nothing.json: no such file");
    /* an image whose header cannot be read, when the size must come from it */
    fx_write_text(g_dir, "bad.png", "not a png");
    EXPECT_FAIL("{\"camera_angle_x\": 0.5, \"frames\": [{\"file_path\": \"bad.png\", \"transform_matrix\": " IDENT
                "}]}",
                VW_ERR_FORMAT, "frame 0 (bad.png): ");
}

static void test_unreadable_file(void) {
    /* A path through a file: unreadable even for root. */
    char p0[4096];
    vw_path_join(p0, sizeof p0, g_dir, "a.png/transforms.json", NULL);
    vw_scene sc0;
    vw_error err0;
    VW_CHECK_FAILS(vw_scene_load(&sc0, p0, NULL, &err0), &err0, VW_ERR_IO, "a.png/transforms.json: no such file");
    if (geteuid() == 0) { /* root reads anything: nothing to test */
        printf("  (skipped: running as root)\n");
        return;
    }
    fx_write_text(g_dir, "transforms.json", "{\"frames\": []}");
    char p[4096];
    vw_path_join(p, sizeof p, g_dir, "transforms.json", NULL);
    chmod(p, 0);
    vw_scene sc;
    vw_error err;
    VW_CHECK_FAILS(vw_scene_load(&sc, g_dir, NULL, &err), &err, VW_ERR_IO,
                   "transforms.json: cannot open: Permission denied");
    chmod(p, 0644);
}

/* The camera says 32x24, the photo is 16x12: loading the images names the image and both sizes. */
static void test_image_size_differs_from_camera(void) {
    fx_write_text(
        g_dir, "transforms.json",
        "{\"fl_x\": 10, \"w\": 32, \"h\": 24, \"frames\": [{\"file_path\": \"a.png\", \"transform_matrix\": " IDENT
        "}, {\"file_path\": \"b\", \"w\": 16, \"h\": 12, \"transform_matrix\": " IDENT "}]}");
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, g_dir, NULL, &err), &err);
    vw_image imgs[2];
    VW_CHECK_FAILS(vw_images_load(imgs, &sc, NULL, NULL, &err), &err, VW_ERR_VALUE,
                   "a.png: image is 16x12 but its camera (a.png) says 32x24");
    vw_scene_free(&sc);
}

int main(void) {
    setup();
    VW_RUN(test_truncated_json);
    VW_RUN(test_garbled_json);
    VW_RUN(test_nan_and_inf);
    VW_RUN(test_matrix_shape);
    VW_RUN(test_wrong_types);
    VW_RUN(test_missing_keys);
    VW_RUN(test_zero_frames);
    VW_RUN(test_unsupported_lens);
    VW_RUN(test_directories_and_missing_files);
    VW_RUN(test_unreadable_file);
    VW_RUN(test_image_size_differs_from_camera);
    return vw_test_finish();
}
