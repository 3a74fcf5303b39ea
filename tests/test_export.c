/* test_export.c: the GLB container and its JSON, a round trip of every instance transform through
 * the glTF buffers and the instance PLY, the Khronos validator (when node and
 * tools/gltf-validator/node_modules are present), the prototypes, and the Blender script: its
 * numpy check without Blender (python3 + numpy), a headless build and render with it. */
#include <cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/math3.h"
#include "export/export.h"
#include "test_meshes.h"
#include "vw_test.h"
#include "world/world.h"

static uint32_t rd32(const uint8_t *p) {
    return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static int make_world(vw_world *w, vw_catalog *c, int n) {
    if (tm_catalog(c)) return -1;
    vw_gaussians g;
    vw_error err;
    if (vw_gaussians_init(&g, n, n, &err) != VW_OK) return -1;
    int16_t *veg = malloc(n * sizeof *veg);
    uint8_t *perm = malloc(n);
    unsigned s = 3;
    for (int i = 0; i < n; i++) {
        for (int a = 0; a < 4; a++)
            s = s * 1664525u + 1013904223u, vw_quats(&g)[4 * i + a] = (s >> 8) / 16777216.0f - 0.5f;
        for (int a = 0; a < 3; a++) {
            s = s * 1664525u + 1013904223u;
            vw_means(&g)[3 * i + a] = (s >> 8) / 16777216.0f * 4 - 2;
            vw_log_scales(&g)[3 * i + a] = logf(0.05f + 0.1f * a);
            vw_sh_dc(&g)[3 * i + a] = (float)a - 1;
        }
        veg[i] = (int16_t)(i % 3 == 0 ? 0 : 1);
        perm[i] = (uint8_t)(i % 6);
    }
    vw_build_options bo = {1.5f, VW_SCALE_AXIS};
    vw_assignment a = {n, n, veg, perm};
    vw_world_source src = {&g, &a, NULL, 0, c};
    vw_status st = vw_world_build(w, NULL, &src, &bo, &err);
    vw_gaussians_free(&g);
    free(veg), free(perm);
    return st == VW_OK ? 0 : -1;
}

/* x_world of local point p under (rot, scale, pos). */
static void apply(float out[3], const float rot[9], const float scale[3], const float pos[3], const float p[3]) {
    for (int r = 0; r < 3; r++) {
        out[r] = pos[r];
        for (int c = 0; c < 3; c++)
            out[r] += rot[3 * r + c] * scale[c] * p[c];
    }
}

static const cJSON *arr_at(const cJSON *root, const char *name, int i) {
    return cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(root, name), i);
}

static int num(const cJSON *o, const char *name) {
    return (int)cJSON_GetObjectItemCaseSensitive(o, name)->valuedouble;
}

/* The floats of accessor a in the BIN chunk. */
static const float *acc_floats(const cJSON *root, const uint8_t *bin, int a, int *count) {
    const cJSON *acc = arr_at(root, "accessors", a);
    const cJSON *view = arr_at(root, "bufferViews", num(acc, "bufferView"));
    *count = num(acc, "count");
    return (const float *)(bin + num(view, "byteOffset"));
}

static void test_glb_roundtrip(void) {
    vw_catalog c;
    vw_world w;
    VW_REQUIRE(make_world(&w, &c, 60) == 0);
    const char *dir = vw_test_tmpdir("test_export/glb");
    char path[512];
    snprintf(path, sizeof path, "%s/world.glb", dir);
    vw_error err;
    VW_REQUIRE_OK(vw_export_glb(path, &w, &err), &err);
    char *data;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    const uint8_t *u = (const uint8_t *)data;
    VW_CHECK_INT(rd32(u), 0x46546C67u);
    VW_CHECK_INT(rd32(u + 4), 2);
    VW_CHECK_INT(rd32(u + 8), size);
    uint32_t jlen = rd32(u + 12);
    VW_CHECK_INT(rd32(u + 16), 0x4E4F534Au);
    VW_CHECK_INT(jlen % 4, 0);
    uint32_t blen = rd32(u + 20 + jlen);
    VW_CHECK_INT(rd32(u + 24 + jlen), 0x004E4942u);
    VW_CHECK_INT(blen % 4, 0);
    VW_CHECK_INT(28 + jlen + blen, size);
    char *json = malloc(jlen + 1);
    memcpy(json, u + 20, jlen);
    json[jlen] = 0;
    cJSON *root = cJSON_Parse(json);
    VW_REQUIRE(root != NULL);
    VW_CHECK_STR(cJSON_GetArrayItem(cJSON_GetObjectItem(root, "extensionsUsed"), 0)->valuestring,
                 "EXT_mesh_gpu_instancing");
    VW_CHECK(cJSON_GetObjectItem(root, "extensionsRequired") == NULL);
    const cJSON *nodes = cJSON_GetObjectItem(root, "nodes");
    VW_REQUIRE(cJSON_GetArraySize(nodes) == 2);
    const uint8_t *bin = u + 28 + jlen;
    int total = 0;
    double worst = 0;
    for (int k = 0; k < 2; k++) {
        const cJSON *node = cJSON_GetArrayItem(nodes, k);
        VW_CHECK_STR(cJSON_GetObjectItem(node, "name")->valuestring, c.items[k].name);
        const cJSON *attr = cJSON_GetObjectItem(
            cJSON_GetObjectItem(cJSON_GetObjectItem(node, "extensions"), "EXT_mesh_gpu_instancing"), "attributes");
        int nt, nr, ns;
        const float *T = acc_floats(root, bin, num(attr, "TRANSLATION"), &nt);
        const float *Q = acc_floats(root, bin, num(attr, "ROTATION"), &nr);
        const float *S = acc_floats(root, bin, num(attr, "SCALE"), &ns);
        VW_CHECK_INT(nt, nr);
        VW_CHECK_INT(nt, ns);
        /* The instances of vegetable k in world order: every box corner lands where it did. */
        int j = 0;
        for (int i = 0; i < w.n; i++) {
            if (w.inst[i].veggie != k) continue;
            float q[4] = {Q[4 * j + 3], Q[4 * j], Q[4 * j + 1], Q[4 * j + 2]}, R[9];
            VW_CHECK_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-5);
            vw_quat_to_mat3(R, q);
            for (int corner = 0; corner < 8; corner++) {
                float p[3] = {corner & 1 ? 1.f : -1.f, corner & 2 ? 1.f : -1.f, corner & 4 ? 1.f : -1.f}, a[3], b[3];
                apply(a, w.inst[i].rot, w.inst[i].scale, w.inst[i].pos, p);
                apply(b, R, S + 3 * j, T + 3 * j, p);
                for (int e = 0; e < 3; e++)
                    worst = fmax(worst, fabs(a[e] - b[e]));
            }
            j++;
        }
        VW_CHECK_INT(j, nt);
        total += nt;
    }
    VW_CHECK_INT(total, w.n);
    VW_CHECK(worst < 1e-5);
    cJSON_Delete(root);
    free(json);
    free(data);
    /* The Khronos validator, when it is installed (cd tools/gltf-validator && npm ci). */
    const char *src = getenv("VW_SOURCE");
    char val[1024], nm[1024];
    snprintf(val, sizeof val, "%s/tools/gltf-validator/validate.js", src ? src : ".");
    snprintf(nm, sizeof nm, "%s/tools/gltf-validator/node_modules/gltf-validator", src ? src : ".");
    if (src && system("node --version >/dev/null 2>&1") == 0 && vw_path_is_dir(nm)) {
        char cmd[3000];
        snprintf(cmd, sizeof cmd, "node '%s' '%s'", val, path);
        VW_CHECK_INT(system(cmd), 0);
        /* An empty world is a valid file too. */
        vw_world empty = {.catalog = &c};
        snprintf(path, sizeof path, "%s/empty.glb", dir);
        VW_REQUIRE_OK(vw_export_glb(path, &empty, &err), &err);
        snprintf(cmd, sizeof cmd, "node '%s' '%s'", val, path);
        VW_CHECK_INT(system(cmd), 0);
    } else {
        printf("skip: glTF validator not installed (node + cd tools/gltf-validator && npm ci)\n");
    }
    vw_world_free(&w);
    tm_catalog_free(&c);
}

static void test_instance_ply_roundtrip(void) {
    vw_catalog c;
    vw_world w;
    VW_REQUIRE(make_world(&w, &c, 25) == 0);
    const char *dir = vw_test_tmpdir("test_export/ply");
    char path[512];
    snprintf(path, sizeof path, "%s/instances.ply", dir);
    vw_error err;
    VW_REQUIRE_OK(vw_export_instance_ply(path, &w, &err), &err);
    char *data;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    const char *end = strstr(data, "end_header\n");
    VW_REQUIRE(end != NULL);
    VW_CHECK(strstr(data, "element vertex 25\n") != NULL);
    VW_CHECK(strstr(data, "property float qw\n") != NULL);
    const uint8_t *rec = (const uint8_t *)end + strlen("end_header\n");
    VW_REQUIRE((size_t)(rec - (const uint8_t *)data) + 25 * 47 == size);
    double worst = 0;
    for (int i = 0; i < w.n; i++, rec += 47) {
        float f[10], R[9];
        int32_t v;
        memcpy(f, rec, 40);
        memcpy(&v, rec + 40, 4);
        VW_CHECK_INT(v, w.inst[i].veggie);
        VW_CHECK(memcmp(rec + 44, w.inst[i].rgb, 3) == 0);
        vw_quat_to_mat3(R, f + 3);
        for (int corner = 0; corner < 8; corner++) {
            float p[3] = {corner & 1 ? 1.f : -1.f, corner & 2 ? 1.f : -1.f, corner & 4 ? 1.f : -1.f}, a[3], b[3];
            apply(a, w.inst[i].rot, w.inst[i].scale, w.inst[i].pos, p);
            apply(b, R, f + 7, f, p);
            for (int e = 0; e < 3; e++)
                worst = fmax(worst, fabs(a[e] - b[e]));
        }
    }
    VW_CHECK(worst < 1e-5);
    /* The Gaussian's colour: DC (-1, 0, 1) -> 0.5 + C0 * dc. */
    VW_CHECK_INT(w.inst[0].rgb[1], 128);
    free(data);
    vw_world_free(&w);
    tm_catalog_free(&c);
}

static void test_prototypes_and_blender_script(void) {
    vw_catalog c;
    vw_world w;
    VW_REQUIRE(make_world(&w, &c, 40) == 0);
    const char *dir = vw_test_tmpdir("test_export/blender");
    char path[512], proto[512], script[512];
    snprintf(path, sizeof path, "%s/instances.ply", dir);
    snprintf(proto, sizeof proto, "%s/prototypes", dir);
    snprintf(script, sizeof script, "%s/build_scene.py", dir);
    vw_error err;
    VW_REQUIRE_OK(vw_export_instance_ply(path, &w, &err), &err);
    VW_REQUIRE_OK(vw_export_prototypes(proto, &c, &err), &err);
    char name[128], p0[700];
    vw_export_prototype_name(name, sizeof name, &c, 1);
    VW_CHECK_STR(name, "01_ball.ply");
    snprintf(p0, sizeof p0, "%s/%s", proto, name);
    VW_CHECK(vw_path_is_file(p0));
    vw_blender_options bo;
    memset(&bo, 0, sizeof bo);
    bo.instances = "instances.ply", bo.prototypes_dir = "prototypes";
    memcpy(bo.lo, w.lo, sizeof w.lo), memcpy(bo.hi, w.hi, sizeof w.hi);
    bo.width = 48, bo.height = 32, bo.samples = 2;
    VW_REQUIRE_OK(vw_export_blender_script(script, &bo, &err), &err);
    char *text;
    size_t n;
    VW_REQUIRE_OK(vw_read_file(&text, &n, script, 0, &err), &err);
    VW_CHECK(strstr(text, "INSTANCES = os.path.join(HERE, 'instances.ply')") != NULL);
    VW_CHECK(strstr(text, "@") == NULL || strstr(text, "@INSTANCES@") == NULL);
    VW_CHECK(strstr(text, "GeometryNodeInstanceOnPoints") != NULL);
    free(text);
    bo.instances = "it's.ply";
    VW_CHECK_FAILS(vw_export_blender_script(script, &bo, &err), &err, VW_ERR_ARG, "quotes");
    bo.instances = "instances.ply";
    VW_REQUIRE_OK(vw_export_blender_script(script, &bo, &err), &err);
    char cmd[2000];
    /* Debian's python3 (the one Blender uses) may not be the first on PATH. */
    const char *py = system("python3 -c 'import numpy' >/dev/null 2>&1") == 0            ? "python3"
                     : system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0 ? "/usr/bin/python3"
                                                                                         : NULL;
    if (py) {
        snprintf(cmd, sizeof cmd, "%s '%s' --check", py, script);
        VW_CHECK_INT(system(cmd), 0);
    } else {
        printf("skip: python3 with numpy not installed, Blender script check untested\n");
    }
    if (system("blender --version >/dev/null 2>&1") == 0) {
        snprintf(cmd, sizeof cmd,
                 "blender -b --factory-startup --python '%s' -- --out '%s/blender.png' >'%s/blender.log' 2>&1", script,
                 dir, dir);
        VW_CHECK_INT(system(cmd), 0);
        snprintf(p0, sizeof p0, "%s/blender.png", dir);
        VW_CHECK(vw_path_is_file(p0));
    } else {
        printf("skip: blender not installed (bench/bench_blender.sh installs it)\n");
    }
    vw_world_free(&w);
    tm_catalog_free(&c);
}

int main(void) {
    VW_RUN(test_glb_roundtrip);
    VW_RUN(test_instance_ply_roundtrip);
    VW_RUN(test_prototypes_and_blender_script);
    return vw_test_finish();
}
