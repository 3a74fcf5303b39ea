/* Tier 2: real PLYs from other tools. train-1000.ply (1000 Gaussians of a 3DGS model, SH degree 3,
 * binary little endian, written by the INRIA code) and the fox's points3D.ply (15829 points,
 * uchar colours). */
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/ply_points.h"
#include "data/splat_ply.h"
#include "vw_test.h"

static size_t body_offset(const char *data) {
    const char *e = strstr(data, "end_header\n");
    return e ? (size_t)(e - data) + 11 : 0;
}

static void test_train_1000(void) {
    const char *path = vw_test_data("gsplat_ply_train1000/train-1000.ply");
    if (!path) {
        printf("skipped: no gsplat_ply_train1000\n");
        return;
    }
    vw_splat s, r;
    vw_error err;
    VW_REQUIRE_OK(vw_splat_read(&s, path, &err), &err);
    VW_CHECK_INT(s.g.n, 1000);
    VW_CHECK_INT(s.sh_degree, 3);
    VW_CHECK_INT(s.n_extra, 0); /* nx ny nz are dropped */
    VW_CHECK(s.assign.veggie == NULL && s.assign.perm == NULL);
    /* Against the raw file: 62 little-endian floats a vertex in the standard order. */
    char *data;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    size_t body = body_offset(data);
    VW_REQUIRE(size - body == 1000 * 62 * 4);
    int mismatches = 0;
    double min_norm = 1e30, max_norm = 0;
    for (int i = 0; i < 1000; i++) {
        float raw[62];
        memcpy(raw, data + body + (size_t)i * 62 * 4, sizeof raw);
        const vw_gaussians *g = &s.g;
        for (int k = 0; k < 3; k++) {
            mismatches += memcmp(&raw[k], &vw_means(g)[3 * i + k], 4) != 0;
            mismatches += memcmp(&raw[6 + k], &vw_sh_dc(g)[3 * i + k], 4) != 0;
            mismatches += memcmp(&raw[55 + k], &vw_log_scales(g)[3 * i + k], 4) != 0;
            for (int c = 0; c < 15; c++)
                mismatches += memcmp(&raw[9 + 15 * k + c], &vw_sh_rest(g)[45 * i + 3 * c + k], 4) != 0;
        }
        mismatches += memcmp(&raw[54], &vw_opacity(g)[i], 4) != 0;
        double n2 = 0;
        for (int k = 0; k < 4; k++) {
            mismatches += memcmp(&raw[58 + k], &vw_quats(g)[4 * i + k], 4) != 0;
            n2 += (double)raw[58 + k] * raw[58 + k];
        }
        if (n2 < min_norm) min_norm = n2;
        if (n2 > max_norm) max_norm = n2;
    }
    VW_CHECK_INT(mismatches, 0);
    printf("quaternion norms^2 %.3f..%.3f kept as read\n", min_norm, max_norm);
    VW_CHECK(min_norm < 0.9 && max_norm > 1.0); /* unnormalised in the file, and so in memory */
    /* Write and read back: every value bit-exact; the body is byte-identical to the original
     * (its nx ny nz are zeros, as ours). */
    const char *dir = vw_test_tmpdir("test_data_splat_ply");
    VW_REQUIRE(dir);
    char out[4096];
    vw_path_join(out, sizeof out, dir, "train-1000.ply", NULL);
    VW_REQUIRE_OK(vw_splat_write(out, &s, &err), &err);
    VW_REQUIRE_OK(vw_splat_read(&r, out, &err), &err);
    VW_REQUIRE(r.g.n == 1000 && r.sh_degree == 3);
    for (int k = 0; k < VW_G_COUNT; k++)
        VW_CHECK(memcmp(s.g.group[k], r.g.group[k], 1000 * sizeof(float) * (size_t)vw_group_width[k]) == 0);
    char *ours;
    size_t our_size;
    VW_REQUIRE_OK(vw_read_file(&ours, &our_size, out, 0, &err), &err);
    size_t our_body = body_offset(ours);
    VW_CHECK_INT(our_size - our_body, size - body);
    VW_CHECK(memcmp(ours + our_body, data + body, size - body) == 0);
    /* With veggie fields and an extra it still reads, and the standard part is unchanged. */
    vw_splat_free(&r);
    s.assign.veggie = calloc(1000, sizeof *s.assign.veggie);
    s.assign.perm = calloc(1000, 1);
    for (int i = 0; i < 1000; i++) {
        s.assign.veggie[i] = (int16_t)(i % 7 - 1);
        s.assign.perm[i] = (uint8_t)(i % 6);
    }
    VW_REQUIRE_OK(vw_splat_write(out, &s, &err), &err);
    VW_REQUIRE_OK(vw_splat_read(&r, out, &err), &err);
    for (int k = 0; k < VW_G_COUNT; k++)
        VW_CHECK(memcmp(s.g.group[k], r.g.group[k], 1000 * sizeof(float) * (size_t)vw_group_width[k]) == 0);
    VW_CHECK(r.assign.veggie && memcmp(r.assign.veggie, s.assign.veggie, 1000 * sizeof *s.assign.veggie) == 0);
    VW_CHECK(r.assign.perm && memcmp(r.assign.perm, s.assign.perm, 1000) == 0);
    free(ours);
    free(data);
    vw_splat_free(&r);
    vw_splat_free(&s);
}

static void test_fox_points(void) {
    const char *path = vw_test_data("fox/points3D.ply");
    if (!path) {
        printf("skipped: no fox\n");
        return;
    }
    vw_points p;
    vw_error err;
    VW_REQUIRE_OK(vw_points_read(&p, path, &err), &err);
    VW_CHECK_INT(p.n, 15829);
    VW_REQUIRE(p.rgb != NULL);
    /* First and last points as Python's struct reads them. */
    VW_CHECK(p.xyz[0] == 0.7699618339538574f);
    VW_CHECK(p.xyz[2] == 2.2249906063079834f);
    VW_CHECK_INT(p.rgb[0], 168);
    VW_CHECK_INT(p.rgb[2], 122);
    size_t last = 3 * (size_t)(p.n - 1);
    VW_CHECK(p.xyz[last + 2] == -4.070782661437988f);
    VW_CHECK_INT(p.rgb[last + 1], 64);
    VW_CHECK_INT(p.rgb[last + 2], 88);
    vw_points_free(&p);
    /* The splat reader refuses it with a clear message: it is not a splat. */
    vw_splat s;
    VW_CHECK_FAILS(vw_splat_read(&s, path, &err), &err, VW_ERR_FORMAT, "no vertex property 'f_dc_0'");
}

int main(void) {
    VW_RUN(test_train_1000);
    VW_RUN(test_fox_points);
    return vw_test_finish();
}
