/* test_cli_render.c: `veggie render` and `veggie export` end to end on a small veggie splat and a
 * two-view dataset made here: outputs exist and read back, bad input gives exit 1 with a message
 * naming the file and no output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/fileio.h"
#include "data/splat_ply.h"
#include "render/render.h"
#include "report/frames_out.h"
#include "vw_test.h"

unsigned char *stbi_load(const char *filename, int *x, int *y, int *comp, int req_comp);
void stbi_image_free(void *p);

/* A ring of 200 Gaussians (radius 1 around the origin, z up), with vegetables and permutations. */
static int write_splat(const char *path, int with_veggie) {
    vw_splat s;
    memset(&s, 0, sizeof s);
    vw_error err;
    int n = 200;
    if (vw_gaussians_init(&s.g, n, n, &err) != VW_OK) return -1;
    if (with_veggie) {
        s.assign.veggie = malloc(n * sizeof *s.assign.veggie);
        s.assign.perm = malloc(n);
    }
    for (int i = 0; i < n; i++) {
        float a = 6.2831853f * i / n;
        vw_means(&s.g)[3 * i] = cosf(a), vw_means(&s.g)[3 * i + 1] = sinf(a),
                           vw_means(&s.g)[3 * i + 2] = 0.1f * (i % 5);
        vw_quats(&s.g)[4 * i] = 1, vw_quats(&s.g)[4 * i + 3] = 0.3f * (i % 7);
        vw_log_scales(&s.g)[3 * i] = logf(0.03f), vw_log_scales(&s.g)[3 * i + 1] = logf(0.02f),
                                vw_log_scales(&s.g)[3 * i + 2] = logf(0.015f);
        vw_opacity(&s.g)[i] = i % 10 == 0 ? -5.0f : 3.0f; /* every 10th nearly transparent: dropped */
        for (int c = 0; c < 3; c++)
            vw_sh_dc(&s.g)[3 * i + c] = 0.5f;
        if (with_veggie) s.assign.veggie[i] = (int16_t)(i % 16), s.assign.perm[i] = (uint8_t)(i % 6);
    }
    vw_status st = vw_splat_write(path, &s, &err);
    vw_splat_free(&s);
    return st == VW_OK ? 0 : -1;
}

/* A NeRF-synthetic dataset of two 64x48 views looking at the origin (OpenGL camera-to-world). */
static int write_dataset(const char *dir) {
    char path[1024];
    vw_error err;
    snprintf(path, sizeof path, "%s/train", dir);
    if (vw_mkdir_p(path, &err) != VW_OK) return -1;
    snprintf(path, sizeof path, "%s/transforms_train.json", dir);
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f, "{\"camera_angle_x\": 0.8, \"frames\": [\n");
    for (int k = 0; k < 2; k++) {
        float a = k * 1.2f, ex = 4 * cosf(a), ey = 4 * sinf(a), ez = 2;
        float cam[3], back[3] = {ex, ey, ez}, n = sqrtf(ex * ex + ey * ey + ez * ez);
        for (int i = 0; i < 3; i++)
            back[i] /= n; /* camera +z (OpenGL looks down -z) */
        float right[3] = {-back[1], back[0], 0}, rn = sqrtf(right[0] * right[0] + right[1] * right[1]);
        right[0] /= rn, right[1] /= rn;
        float up[3] = {back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
                       back[0] * right[1] - back[1] * right[0]};
        cam[0] = ex, cam[1] = ey, cam[2] = ez;
        fprintf(f,
                "%s{\"file_path\": \"./train/r_%d\", \"transform_matrix\": "
                "[[%g,%g,%g,%g],[%g,%g,%g,%g],[%g,%g,%g,%g],[0,0,0,1]]}\n",
                k ? "," : "", k, right[0], up[0], back[0], cam[0], right[1], up[1], back[1], cam[1], right[2], up[2],
                back[2], cam[2]);
    }
    fprintf(f, "]}\n");
    fclose(f);
    uint8_t px[64 * 48 * 3];
    for (int i = 0; i < 64 * 48 * 3; i++)
        px[i] = (uint8_t)(i % 251);
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/train/r_%d.png", dir, k);
        if (vw_render_write_png(path, px, 64, 48, &err) != VW_OK) return -1;
    }
    return 0;
}

static int png_size(const char *path, int *w, int *h) {
    int c;
    unsigned char *p = stbi_load(path, w, h, &c, 3);
    if (!p) return -1;
    stbi_image_free(p);
    return 0;
}

static void test_render_and_export_cli(void) {
    if (!getenv("VW_VEGGIE")) {
        printf("skip: VW_VEGGIE not set\n");
        return;
    }
    const char *dir = vw_test_tmpdir("test_cli_render/run");
    char splat[512], plain[512], data[512], out[512], log[512], args[3000], p[1024];
    snprintf(splat, sizeof splat, "%s/splat.ply", dir);
    snprintf(plain, sizeof plain, "%s/plain.ply", dir);
    snprintf(data, sizeof data, "%s/data", dir);
    snprintf(log, sizeof log, "%s/log.txt", dir);
    VW_REQUIRE(write_splat(splat, 1) == 0);
    VW_REQUIRE(write_splat(plain, 0) == 0);
    VW_REQUIRE(write_dataset(data) == 0);
    /* A turntable of 3 frames with a GIF, from the run folder. */
    snprintf(out, sizeof out, "%s/orbit", dir);
    snprintf(args, sizeof args, "render '%s' -o '%s' --frames 3 --width 40 --height 30 --spp 4 --gif --threads 2", dir,
             out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "-> 180 instances")); /* 20 of 200 below the opacity threshold */
    int w, h;
    snprintf(p, sizeof p, "%s/frame_0002.png", out);
    VW_CHECK(png_size(p, &w, &h) == 0 && w == 40 && h == 30);
    snprintf(p, sizeof p, "%s/turntable.gif", out);
    VW_CHECK(vw_path_is_file(p));
    /* The dataset's views, with photo | splat | veggie beside each other; crop to half the ring. */
    snprintf(out, sizeof out, "%s/views", dir);
    snprintf(args, sizeof args, "render '%s' --views dataset --data '%s' -o '%s' --spp 2 --crop 0,-2,-1,2,2,1", splat,
             data, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "-> 90 instances"));
    snprintf(p, sizeof p, "%s/views/r_1.png", out);
    VW_CHECK(png_size(p, &w, &h) == 0 && w == 64 && h == 48);
    snprintf(p, sizeof p, "%s/compare/r_0.png", out);
    VW_CHECK(png_size(p, &w, &h) == 0 && w == 3 * 64 && h == 48);
    /* The automatic k, on the dataset's views. */
    snprintf(args, sizeof args, "export '%s' --data '%s' --auto-k -o '%s/autok'", splat, data, dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "automatic k: "));
    snprintf(args, sizeof args, "export '%s' --auto-k -o '%s/autok'", splat, dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "--auto-k needs --data"));
    /* Isolation: with the dataset's cameras every step's count and the subject are reported;
     * without them only the floater steps run, and a note says so. */
    snprintf(args, sizeof args, "export '%s' --data '%s' --isolate -o '%s/iso'", splat, data, dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "isolation dropped: "));
    VW_CHECK(vw_test_file_has(log, "too few for the subject's extent")); /* 2 views of 64x48: 2 hits */
    snprintf(args, sizeof args, "export '%s' --data '%s' --isolate --isolate-radius 1.2 -o '%s/iso'", splat, data, dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "isolation: centre ("));
    snprintf(args, sizeof args, "export '%s' --isolate -o '%s/iso2'", splat, dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "--isolate without --data"));
    /* A plain 3DGS splat gets vegetables assigned on the fly. */
    snprintf(out, sizeof out, "%s/plain_out", dir);
    snprintf(args, sizeof args, "export '%s' -o '%s'", plain, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "assigning vegetables"));
    const char *names[] = {"world.glb", "instances.ply", "build_scene.py", "prototypes/00_apple.ply"};
    for (int i = 0; i < 4; i++) {
        snprintf(p, sizeof p, "%s/%s", out, names[i]);
        VW_CHECK(vw_path_is_file(p));
    }
    /* Bad input: a missing file, a bad crop box, a truncated PLY, dataset views without data. */
    snprintf(out, sizeof out, "%s/bad", dir);
    snprintf(args, sizeof args, "render '%s/nope.ply' -o '%s'", dir, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "nope.ply"));
    snprintf(args, sizeof args, "export '%s' -o '%s' --crop 1,2,3", splat, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "--crop"));
    char trunc[512];
    snprintf(trunc, sizeof trunc, "%s/trunc.ply", dir);
    {
        char *d;
        size_t n;
        vw_error err;
        VW_REQUIRE_OK(vw_read_file(&d, &n, splat, 0, &err), &err);
        VW_REQUIRE_OK(vw_write_file(trunc, d, n / 2, &err), &err);
        free(d);
    }
    snprintf(args, sizeof args, "export '%s' -o '%s'", trunc, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "trunc.ply"));
    snprintf(args, sizeof args, "render '%s' --views dataset -o '%s'", splat, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "--data"));
    snprintf(p, sizeof p, "%s/world.glb", out);
    VW_CHECK(!vw_path_is_file(p));
}

/* A dataset whose train and test views share file names (the NeRF-synthetic layout: train/r_0 and
 * test/r_0): the dataset views go to distinct PNGs, the colliding ones named by their folder too. */
static void test_render_dataset_names(void) {
    if (!getenv("VW_VEGGIE")) {
        printf("skip: VW_VEGGIE not set\n");
        return;
    }
    const char *dir = vw_test_tmpdir("test_cli_render/names");
    char splat[512], data[512], out[512], log[512], args[3000], p[1024], cmd[2048];
    snprintf(splat, sizeof splat, "%s/splat.ply", dir);
    snprintf(data, sizeof data, "%s/data", dir);
    snprintf(log, sizeof log, "%s/log.txt", dir);
    VW_REQUIRE(write_splat(splat, 1) == 0);
    VW_REQUIRE(write_dataset(data) == 0);
    snprintf(cmd, sizeof cmd,
             "cd '%s' && cp -r train test && sed 's|/train/|/test/|' transforms_train.json > transforms_test.json && "
             "rm test/r_1.png && sed -i 's|,{\"file_path\": \"./test/r_1\".*||' transforms_test.json",
             data);
    VW_REQUIRE(system(cmd) == 0);
    snprintf(out, sizeof out, "%s/views", dir);
    snprintf(args, sizeof args, "render '%s' --views dataset --data '%s' -o '%s' --spp 1 --no-compare", splat, data,
             out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    const char *names[] = {"train_r_0", "test_r_0", "r_1"}; /* r_1 is the train split's alone */
    for (int i = 0; i < 3; i++) {
        snprintf(p, sizeof p, "%s/views/%s.png", out, names[i]);
        if (!vw_path_is_file(p)) printf("  missing %s\n", p);
        VW_CHECK(vw_path_is_file(p));
    }
    snprintf(p, sizeof p, "%s/views/r_0.png", out);
    VW_CHECK(!vw_path_is_file(p));
}

static void copy_file(const char *to, const char *from, const char *name) {
    char a[1024], b[1024], *d;
    size_t n;
    vw_error err;
    snprintf(a, sizeof a, "%s/%s", from, name);
    snprintf(b, sizeof b, "%s/%s", to, name);
    VW_REQUIRE_OK(vw_read_file(&d, &n, a, 0, &err), &err);
    VW_CHECK_OK(vw_write_file(b, d, n, &err), &err);
    free(d);
}

static void copy_frame(const char *to, const char *from, int f) {
    char name[32];
    snprintf(name, sizeof name, "frame_%04d.png", f);
    copy_file(to, from, name);
}

/* A render farm's pieces: --frame-range 0:3 and 3: into two folders, on different thread counts
 * as two machines would be, give the bytes of those frames of the full run and nothing else;
 * --assemble refuses a folder with a gap (naming the first missing frame, writing nothing), and
 * joins the complete set into the very GIF the full run wrote. */
static void test_frame_range_and_assemble(void) {
    if (!getenv("VW_VEGGIE")) {
        printf("skip: VW_VEGGIE not set\n");
        return;
    }
    const char *dir = vw_test_tmpdir("test_cli_render/farm");
    char splat[512], full[512], pa[512], pb[512], log[512], args[3000], a[1024], b[1024];
    snprintf(splat, sizeof splat, "%s/splat.ply", dir);
    snprintf(full, sizeof full, "%s/full", dir);
    snprintf(pa, sizeof pa, "%s/piece a", dir);
    snprintf(pb, sizeof pb, "%s/piece b", dir);
    snprintf(log, sizeof log, "%s/log.txt", dir);
    VW_REQUIRE(write_splat(splat, 1) == 0);
    const char *common = "--frames 6 --width 40 --height 30 --spp 4";
    snprintf(args, sizeof args, "render '%s' -o '%s' %s --gif --threads 2", splat, full, common);
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    snprintf(args, sizeof args, "render '%s' -o '%s' %s --gif --frame-range 0:3 --threads 1", splat, pa, common);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "3 orbit frames"));
    VW_CHECK(vw_test_file_has(log, "frames 0 to 2; once every piece is there: veggie render --assemble"));
    snprintf(args, sizeof args, "render '%s' -o '%s' %s --frame-range 3: --threads 2", splat, pb, common);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    for (int f = 0; f < 6; f++) {
        snprintf(a, sizeof a, "%s/frame_%04d.png", full, f);
        snprintf(b, sizeof b, "%s/frame_%04d.png", f < 3 ? pa : pb, f);
        VW_CHECK(vw_test_same_file(a, b));
        snprintf(b, sizeof b, "%s/frame_%04d.png", f < 3 ? pb : pa, f);
        VW_CHECK(!vw_path_is_file(b)); /* each piece only its own frames */
    }
    snprintf(b, sizeof b, "%s/turntable.gif", pa);
    VW_CHECK(!vw_path_is_file(b)); /* a piece writes no turntable, even with --gif */
    /* frames 0 to 2 missing: assemble names the first and writes nothing */
    snprintf(args, sizeof args, "render --assemble '%s'", pb);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "frame_0000.png: missing"));
    snprintf(b, sizeof b, "%s/turntable.gif", pb);
    VW_CHECK(!vw_path_is_file(b));
    snprintf(b, sizeof b, "%s/turntable.mp4", pb);
    VW_CHECK(!vw_path_is_file(b));
    /* every piece writes the same orbit.json, whatever its thread count */
    snprintf(a, sizeof a, "%s/orbit.json", full);
    snprintf(b, sizeof b, "%s/orbit.json", pa);
    VW_CHECK(vw_test_file_has(a, "\"frames\": 6, \"width\": 40, \"height\": 30"));
    VW_CHECK(vw_test_same_file(a, b));
    snprintf(b, sizeof b, "%s/orbit.json", pb);
    VW_CHECK(vw_test_same_file(a, b));
    /* frames copied without their piece's record: no piece of this orbit wrote them */
    for (int f = 0; f < 3; f++)
        copy_frame(pb, pa, f);
    snprintf(args, sizeof args, "render --assemble '%s' --gif", pb);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "frame_0000.png: no piece of this orbit wrote it"));
    copy_file(pb, pa, "orbit_0000-0002.json");
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "6 frames of"));
    snprintf(a, sizeof a, "%s/turntable.gif", full);
    snprintf(b, sizeof b, "%s/turntable.gif", pb);
    VW_CHECK(vw_test_same_file(a, b));
    snprintf(b, sizeof b, "%s/turntable.mp4", pb);
    VW_CHECK(!vw_path_is_file(b)); /* --gif: only the GIF */
    if (vw_ffmpeg_available()) {
        snprintf(args, sizeof args, "render --assemble '%s' --mp4", pb);
        VW_CHECK_INT(vw_test_veggie(args, log), 0);
        VW_CHECK(vw_path_is_file(b));
    }
    /* bad ranges and uses: each one message, exit 1 */
    const char *bad[][2] = {{"--frame-range 5:3", "--frame-range 5:3: expected A:B"},
                            {"--frame-range 6:9", "A below the 6 frames"},
                            {"--frame-range x", "--frame-range x: expected"},
                            {"--frame-range 0:2 --views dataset", "--frame-range is for orbits"}};
    for (int i = 0; i < 4; i++) {
        snprintf(args, sizeof args, "render '%s' -o '%s/bad' %s %s", splat, dir, common, bad[i][0]);
        VW_CHECK_INT(vw_test_veggie(args, log), 1);
        VW_CHECK(vw_test_file_has(log, bad[i][1]));
    }
    snprintf(args, sizeof args, "render '%s' --assemble '%s'", splat, pb);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "--assemble DIR takes no INPUT"));
    snprintf(args, sizeof args, "render --assemble '%s/nothing here'", dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "has no frame_NNNN.png to assemble"));
}

/* Incomplete and mixed frame sets: a 6-frame orbit with only its first piece rendered names the
 * first missing frame; pieces of a 4-frame orbit rendered over an older 6-frame orbit are refused
 * (the older orbit's record, then its frames 4 and 5) until only the new orbit is left. Nothing is
 * written while refused. */
static void test_assemble_refuses_mixed(void) {
    if (!getenv("VW_VEGGIE")) {
        printf("skip: VW_VEGGIE not set\n");
        return;
    }
    const char *dir = vw_test_tmpdir("test_cli_render/mixed");
    char splat[512], out[512], log[512], args[3000], p[1024];
    snprintf(splat, sizeof splat, "%s/splat.ply", dir);
    snprintf(out, sizeof out, "%s/farm", dir);
    snprintf(log, sizeof log, "%s/log.txt", dir);
    VW_REQUIRE(write_splat(splat, 1) == 0);
    const char *common = "--width 24 --height 16 --spp 1 --threads 2";
    snprintf(args, sizeof args, "render '%s' -o '%s' --frames 6 --frame-range 0:3 %s", splat, out, common);
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    snprintf(args, sizeof args, "render --assemble '%s' --gif", out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "frame_0003.png: missing: orbit.json lists frames 0 to 5"));
    snprintf(p, sizeof p, "%s/turntable.gif", out);
    VW_CHECK(!vw_path_is_file(p));
    /* the rest of the 6 frames, then a 4-frame orbit's pieces over them */
    snprintf(args, sizeof args, "render '%s' -o '%s' --frames 6 --frame-range 3: %s", splat, out, common);
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    for (int k = 0; k < 2; k++) {
        snprintf(args, sizeof args, "render '%s' -o '%s' --frames 4 --frame-range %s %s", splat, out, k ? "2:" : "0:2",
                 common);
        VW_REQUIRE(vw_test_veggie(args, log) == 0);
    }
    snprintf(p, sizeof p, "%s/orbit.json", out);
    VW_CHECK(vw_test_file_has(p, "\"frames\": 4,"));
    snprintf(args, sizeof args, "render --assemble '%s' --gif", out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "rendered with other settings than orbit.json"));
    snprintf(p, sizeof p, "%s/orbit_0000-0002.json", out);
    VW_REQUIRE(remove(p) == 0);
    snprintf(p, sizeof p, "%s/orbit_0003-0005.json", out);
    VW_REQUIRE(remove(p) == 0);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "frame_0004.png: beyond the 4 frames of orbit.json"));
    snprintf(p, sizeof p, "%s/turntable.gif", out);
    VW_CHECK(!vw_path_is_file(p));
    for (int f = 4; f < 6; f++) {
        snprintf(p, sizeof p, "%s/frame_%04d.png", out, f);
        VW_REQUIRE(remove(p) == 0);
    }
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "4 frames of"));
    snprintf(p, sizeof p, "%s/turntable.gif", out);
    VW_CHECK(vw_path_is_file(p));
    /* an MP4 that fails after the GIF (an ffmpeg that exits 1) leaves no GIF either */
    VW_REQUIRE(remove(p) == 0);
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "mkdir -p '%s/bin' && printf '#!/bin/sh\\ncat >/dev/null\\nexit 1\\n' > '%s/bin/ffmpeg' && "
             "chmod +x '%s/bin/ffmpeg' && PATH='%s/bin':\"$PATH\" '%s' render --assemble '%s' --gif --mp4 >'%s' 2>&1",
             dir, dir, dir, dir, getenv("VW_VEGGIE"), out, log);
    int rc = system(cmd);
    VW_CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 1);
    VW_CHECK(vw_test_file_has(log, "ffmpeg failed"));
    VW_CHECK(!vw_path_is_file(p));
    snprintf(cmd, sizeof cmd, "ls '%s' | grep -c part >'%s'", out, log);
    VW_CHECK(system(cmd) != -1 && vw_test_file_has(log, "0"));
}

int main(void) {
    VW_RUN(test_render_and_export_cli);
    VW_RUN(test_render_dataset_names);
    VW_RUN(test_frame_range_and_assemble);
    VW_RUN(test_assemble_refuses_mixed);
    return vw_test_finish();
}
