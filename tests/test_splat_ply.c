/* Tests of src/data/splat_ply.c, ply_points.c and ply_format.c: write/read round trips for SH
 * degrees 0..3 with extras and veggie fields (bit-exact), ASCII and big-endian files with shuffled,
 * mixed-type properties and other elements around the vertices (generated here by an independent
 * writer), point clouds, and every kind of bad input. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "data/ply_points.h"
#include "data/splat_ply.h"
#include "vw_test.h"

static const int rest_k[4] = {0, 3, 8, 15};

/* ---- deterministic values with awkward bit patterns ---- */

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint32_t next_u32(void) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}
static float any_float(void) {
    switch (next_u32() % 8) {
    case 0:
        return -0.0f;
    case 1:
        return 1e-42f; /* subnormal */
    case 2:
        return 3.0e38f;
    default:
        return ((float)next_u32() / 4294967296.0f - 0.5f) * 20.0f;
    }
}

static void make_splat(vw_splat *s, int n, int degree, int n_extra, int veggie) {
    vw_error err;
    memset(s, 0, sizeof *s);
    VW_CHECK_OK(vw_gaussians_init(&s->g, n, n + 3, &err), &err);
    s->sh_degree = degree;
    int K = rest_k[degree];
    for (int k = 0; k < VW_G_COUNT; k++)
        for (int i = 0; i < n; i++)
            for (int j = 0; j < vw_group_width[k]; j++) {
                /* Coefficients beyond the degree are not in the file: keep them zero. */
                int unused = k == VW_G_SH_REST && j / 3 >= K;
                s->g.group[k][i * vw_group_width[k] + j] = unused ? 0 : any_float();
            }
    if (n) {
        float *q = vw_quats(&s->g);
        q[0] = 2, q[1] = 0, q[2] = 0, q[3] = 0; /* unnormalised, kept as is */
    }
    s->n_extra = n_extra;
    if (n_extra) {
        s->extra_names = calloc((size_t)n_extra, sizeof *s->extra_names);
        s->extra = calloc((size_t)(n ? n : 1) * (size_t)n_extra, sizeof *s->extra);
        for (int j = 0; j < n_extra; j++)
            snprintf(s->extra_names[j], VW_PLY_NAME_MAX, "extra_%c", 'a' + j);
        for (int i = 0; i < n * n_extra; i++)
            s->extra[i] = any_float();
    }
    if (veggie) {
        s->assign.veggie = calloc((size_t)(n ? n : 1), sizeof *s->assign.veggie);
        s->assign.perm = calloc((size_t)(n ? n : 1), 1);
        for (int i = 0; i < n; i++) {
            s->assign.veggie[i] = (int16_t)(i % 5 == 0 ? -1 : (int)(next_u32() % 32768));
            s->assign.perm[i] = (uint8_t)(next_u32() % 6);
        }
        if (n > 1) s->assign.veggie[1] = 32767;
    }
}

static void check_same_splat(const vw_splat *a, const vw_splat *b) {
    VW_REQUIRE(a->g.n == b->g.n);
    VW_CHECK_INT(a->sh_degree, b->sh_degree);
    size_t n = (size_t)a->g.n;
    for (int k = 0; k < VW_G_COUNT; k++) {
        int same = memcmp(a->g.group[k], b->g.group[k], n * (size_t)vw_group_width[k] * sizeof(float)) == 0;
        if (!same)
            vw_test_fail(__FILE__, __LINE__, "group %s differs", vw_group_name[k]);
        else
            vw_test_passed_checks++;
    }
    VW_REQUIRE(a->n_extra == b->n_extra);
    for (int j = 0; j < a->n_extra; j++)
        VW_CHECK_STR(a->extra_names[j], b->extra_names[j]);
    if (a->n_extra) VW_CHECK(memcmp(a->extra, b->extra, n * (size_t)a->n_extra * sizeof(float)) == 0);
    VW_CHECK(!a->assign.veggie == !b->assign.veggie);
    VW_CHECK(!a->assign.perm == !b->assign.perm);
    if (a->assign.veggie && b->assign.veggie)
        VW_CHECK(memcmp(a->assign.veggie, b->assign.veggie, n * sizeof *a->assign.veggie) == 0);
    if (a->assign.perm && b->assign.perm) VW_CHECK(memcmp(a->assign.perm, b->assign.perm, n) == 0);
}

static char *tmp_path(const char *dir, const char *name) {
    static char path[4][4096];
    static int slot;
    slot = (slot + 1) % 4;
    vw_path_join(path[slot], sizeof path[slot], dir, name, NULL);
    return path[slot];
}

/* The body of a file we wrote: where "end_header\n" ends. */
static size_t body_offset(const char *data) {
    const char *e = strstr(data, "end_header\n");
    return e ? (size_t)(e - data) + 11 : 0;
}

static void test_round_trip_every_degree(void) {
    const char *dir = vw_test_tmpdir("test_splat_ply/round_trip");
    VW_REQUIRE(dir);
    for (int degree = 0; degree <= 3; degree++)
        for (int variant = 0; variant < 2; variant++) {
            vw_splat s, r;
            vw_error err;
            int n = variant ? 5000 : 7; /* 5000 crosses the writer's chunk size */
            make_splat(&s, n, degree, variant ? 0 : 3, !variant);
            const char *path = tmp_path(dir, "s.ply");
            VW_REQUIRE_OK(vw_splat_write(path, &s, &err), &err);
            VW_REQUIRE_OK(vw_splat_read(&r, path, &err), &err);
            check_same_splat(&s, &r);
            VW_CHECK_NEAR(vw_quats(&r.g)[0], 2.0, 0);
            /* The file itself: standard order, channel-major f_rest, 4-byte floats. */
            char *data;
            size_t size;
            VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
            int K = rest_k[degree];
            size_t rec = 4 * (size_t)(17 + 3 * K + s.n_extra) + (s.assign.veggie ? 5 : 0);
            size_t body = body_offset(data);
            VW_CHECK_INT(size, body + rec * (size_t)n);
            VW_CHECK(strstr(data, "property float x\nproperty float y\nproperty float z\nproperty float nx\n") != NULL);
            VW_CHECK(strstr(data, "property float opacity\nproperty float scale_0\n") != NULL);
            VW_CHECK(!s.assign.veggie || strstr(data, "property int veggie\nproperty uchar veggie_perm\nend_header\n"));
            if (K) {
                /* Vertex 1, blue channel, last coefficient: f_rest_{2K + K-1} at float 9 + 3K - 1. */
                float in_file;
                memcpy(&in_file, data + body + rec + 4 * (9 + 3 * K - 1), 4);
                VW_CHECK(memcmp(&in_file, &vw_sh_rest(&s.g)[45 + 3 * (K - 1) + 2], 4) == 0);
            }
            free(data);
            vw_splat_free(&r);
            vw_splat_free(&s);
        }
    /* An empty splat is a valid file. */
    vw_splat s, r;
    vw_error err;
    make_splat(&s, 0, 1, 0, 0);
    VW_REQUIRE_OK(vw_splat_write(tmp_path(dir, "empty.ply"), &s, &err), &err);
    VW_REQUIRE_OK(vw_splat_read(&r, tmp_path(dir, "empty.ply"), &err), &err);
    VW_CHECK_INT(r.g.n, 0);
    VW_CHECK_INT(r.sh_degree, 1);
    vw_splat_free(&r);
    vw_splat_free(&s);
}

/* ---- an independent PLY writer: any format, any types, any order, other elements ---- */

typedef struct t_prop {
    const char *name;
    const char *type; /* PLY type name */
} t_prop;

static int type_size(const char *t) {
    if (!strcmp(t, "char") || !strcmp(t, "uchar") || !strcmp(t, "int8") || !strcmp(t, "uint8")) return 1;
    if (!strcmp(t, "short") || !strcmp(t, "ushort") || !strcmp(t, "int16") || !strcmp(t, "uint16")) return 2;
    if (!strcmp(t, "double") || !strcmp(t, "float64")) return 8;
    return 4;
}

static void put_value(FILE *fp, const char *type, double v, int format /* 0 ascii, 1 LE, 2 BE */) {
    if (format == 0) {
        if (!strcmp(type, "float") || !strcmp(type, "float32"))
            fprintf(fp, "%.9g ", v);
        else
            fprintf(fp, "%.17g ", v);
        return;
    }
    uint8_t b[8];
    int n = type_size(type);
    if (!strcmp(type, "float") || !strcmp(type, "float32")) {
        float f = (float)v;
        memcpy(b, &f, 4);
    } else if (n == 8) {
        memcpy(b, &v, 8);
    } else {
        int64_t i = (int64_t)v;
        memcpy(b, &i, (size_t)n); /* little-endian host: the low bytes */
    }
    if (format == 2)
        for (int i = 0; i < n / 2; i++) {
            uint8_t t = b[i];
            b[i] = b[n - 1 - i];
            b[n - 1 - i] = t;
        }
    fwrite(b, 1, (size_t)n, fp);
}

static const char *const format_names[3] = {"ascii", "binary_little_endian", "binary_big_endian"};

/* Writes a "camera" element (2 scalars) before the vertices and a "face" list element after. */
static void write_generic(const char *path, int format, const t_prop *props, int n_props, const double *values, int n,
                          int with_others) {
    FILE *fp = fopen(path, "wb");
    fprintf(fp, "ply\r\nformat %s 1.0\r\ncomment made by test_splat_ply\r\nobj_info nothing\n", format_names[format]);
    if (with_others) fprintf(fp, "element camera 2\nproperty float view_px\nproperty uchar kind\n");
    fprintf(fp, "element vertex %d\n", n);
    for (int k = 0; k < n_props; k++)
        fprintf(fp, "property %s %s\n", props[k].type, props[k].name);
    if (with_others) fprintf(fp, "element face 3\nproperty list uchar int vertex_indices\n");
    fprintf(fp, "end_header\n");
    if (with_others)
        for (int c = 0; c < 2; c++) {
            put_value(fp, "float", 1.5 * c, format);
            put_value(fp, "uchar", c, format);
            if (!format) fprintf(fp, "\n");
        }
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < n_props; k++)
            put_value(fp, props[k].type, values[(size_t)i * n_props + k], format);
        if (!format) fprintf(fp, "\n");
    }
    if (with_others)
        for (int f = 0; f < 3; f++) {
            put_value(fp, "uchar", f + 1, format);
            for (int j = 0; j <= f; j++)
                put_value(fp, "int", j, format);
            if (!format) fprintf(fp, "\n");
        }
    fclose(fp);
}

/* The splat as a shuffled property table: rot first, f_rest backwards, x as double, veggie as
 * short, veggie_perm as uchar, an extra as int. Returns the property count. */
static int splat_table(t_prop *props, double *values, const vw_splat *s) {
    static char names[64][24];
    int K = rest_k[s->sh_degree], n = 0;
    for (int k = 0; k < 4; k++) {
        snprintf(names[n], sizeof names[n], "rot_%d", 3 - k);
        props[n] = (t_prop){names[n], "float32"};
        n++;
    }
    for (int j = 3 * K - 1; j >= 0; j--) {
        snprintf(names[n], sizeof names[n], "f_rest_%d", j);
        props[n] = (t_prop){names[n], "float"};
        n++;
    }
    static const t_prop rest[] = {
        {"opacity", "float"}, {"nx", "float"},      {"x", "double"},          {"y", "float"},      {"z", "float64"},
        {"scale_2", "float"}, {"scale_0", "float"}, {"scale_1", "float"},     {"f_dc_1", "float"}, {"f_dc_0", "float"},
        {"f_dc_2", "float"},  {"veggie", "short"},  {"veggie_perm", "uchar"}, {"label", "int"}};
    for (size_t k = 0; k < sizeof rest / sizeof rest[0]; k++)
        props[n++] = rest[k];
    const vw_gaussians *g = &s->g;
    for (int i = 0; i < g->n; i++) {
        double *v = values + (size_t)i * n;
        const float *q = vw_quats(g) + 4 * i, *r = vw_sh_rest(g) + 45 * i;
        int m = 0;
        for (int k = 0; k < 4; k++)
            v[m++] = q[3 - k];
        for (int j = 3 * K - 1; j >= 0; j--)
            v[m++] = r[3 * (j % K) + j / K];
        v[m++] = vw_opacity(g)[i];
        v[m++] = 0.25;
        for (int k = 0; k < 3; k++)
            v[m++] = vw_means(g)[3 * i + k];
        v[m++] = vw_log_scales(g)[3 * i + 2];
        v[m++] = vw_log_scales(g)[3 * i + 0];
        v[m++] = vw_log_scales(g)[3 * i + 1];
        v[m++] = vw_sh_dc(g)[3 * i + 1];
        v[m++] = vw_sh_dc(g)[3 * i + 0];
        v[m++] = vw_sh_dc(g)[3 * i + 2];
        v[m++] = s->assign.veggie[i];
        v[m++] = s->assign.perm[i];
        v[m++] = i * 1000 - 7;
    }
    return n;
}

static void test_ascii_and_big_endian(void) {
    const char *dir = vw_test_tmpdir("test_splat_ply/formats");
    VW_REQUIRE(dir);
    for (int degree = 0; degree <= 3; degree++)
        for (int format = 0; format < 3; format++)
            for (int others = 0; others < 2; others++) {
                vw_splat s, r;
                vw_error err;
                int n = 23;
                make_splat(&s, n, degree, 0, 1);
                t_prop props[80];
                double *values = malloc(sizeof(double) * 80 * (size_t)n);
                int n_props = splat_table(props, values, &s);
                const char *path = tmp_path(dir, "g.ply");
                write_generic(path, format, props, n_props, values, n, others);
                free(values);
                VW_REQUIRE_OK(vw_splat_read(&r, path, &err), &err);
                /* Same values; the one extra ("label") kept as float. */
                s.n_extra = 1;
                s.extra_names = calloc(1, sizeof *s.extra_names);
                strcpy(s.extra_names[0], "label");
                s.extra = calloc((size_t)n, sizeof(float));
                for (int i = 0; i < n; i++)
                    s.extra[i] = (float)(i * 1000 - 7);
                check_same_splat(&s, &r);
                vw_splat_free(&r);
                vw_splat_free(&s);
            }
}

/* ---- bad input ---- */

/* Bulk rewrites (a thousand small files) go to RAM when /dev/shm is there: rewriting a file in
 * place on this machine's ext4 took 2-4 ms, which made the every-byte loops take many seconds. */
static const char *scratch_dir(const char *name) {
    static char path[256];
    snprintf(path, sizeof path, "/dev/shm/vw_%s_%ld", name, (long)getpid());
    vw_error err;
    if (vw_path_is_dir("/dev/shm") && vw_mkdir_p(path, &err) == VW_OK) return path;
    return vw_test_tmpdir(name);
}

static void scratch_remove(const char *path) {
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", path);
    if (strncmp(path, "/dev/shm/vw_", 12) == 0 && system(cmd) != 0) printf("cannot remove %s\n", path);
}

static void write_text(const char *path, const char *text) {
    vw_error err;
    VW_CHECK_OK(vw_write_file(path, text, strlen(text), &err), &err);
}

static void expect_splat_fails(const char *path, vw_status code, const char *needle, int line) {
    vw_splat s;
    vw_error err;
    vw_status st = vw_splat_read(&s, path, &err);
    if (st == code && strstr(err.msg, needle) && strstr(err.msg, path) && s.g.block == NULL) {
        vw_test_passed_checks++;
    } else {
        vw_test_fail(__FILE__, line, "expected %s with \"%s\", got %s: \"%s\"", vw_status_string(code), needle,
                     vw_status_string(st), err.msg);
        if (st == VW_OK) vw_splat_free(&s);
    }
}

#define HEAD_MIN                                                                                                       \
    "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float f_dc_0\nproperty float "   \
    "f_dc_1\nproperty float f_dc_2\nproperty float opacity\nproperty float scale_0\nproperty float scale_1\nproperty " \
    "float scale_2\nproperty float rot_0\nproperty float rot_1\nproperty float rot_2\nproperty float rot_3\n"
#define ASCII_MIN "ply\nformat ascii 1.0\n" HEAD_MIN

static void test_bad_headers(void) {
    const char *dir = vw_test_tmpdir("test_splat_ply/bad_header");
    VW_REQUIRE(dir);
    const char *p = tmp_path(dir, "bad.ply");
    struct {
        const char *text;
        vw_status code;
        const char *needle;
    } cases[] = {
        {"", VW_ERR_FORMAT, "empty file"},
        {"\x89PNG\r\n\x1a\n garbage", VW_ERR_FORMAT, "not a PLY file"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", VW_ERR_FORMAT, "no end_header"},
        {"ply\nformat binary_middle_endian 1.0\nend_header\n", VW_ERR_UNSUPPORTED,
         "unknown format 'binary_middle_endian'"},
        {"ply\nformat ascii 2.0\nend_header\n", VW_ERR_UNSUPPORTED, "unknown PLY version '2.0'"},
        {"ply\nelement vertex 1\nformat ascii 1.0\nend_header\n", VW_ERR_FORMAT,
         "header line 2: expected the format line first"},
        {"ply\nformat ascii 1.0\nelement vertex many\nend_header\n", VW_ERR_FORMAT,
         "header line 3: element count is not a number"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n", VW_ERR_FORMAT,
         "unknown property type 'half'"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nend_header\n", VW_ERR_FORMAT,
         "duplicate property 'x'"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\nend_header\n", VW_ERR_FORMAT,
         "integer type"},
        {"ply\nformat ascii 1.0\nfrobnicate\nend_header\n", VW_ERR_FORMAT, "unknown keyword 'frobnicate'"},
        {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", VW_ERR_FORMAT, "property before any element"},
        {"ply\nformat ascii 1.0\nelement face 0\nend_header\n", VW_ERR_FORMAT, "no 'vertex' element"},
        {"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nend_header\n", VW_ERR_FORMAT,
         "no vertex property 'y'"},
        {ASCII_MIN "property float f_rest_0\nend_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 0\n", VW_ERR_FORMAT,
         "1 f_rest_* properties; expected 0, 9, 24 or 45"},
        {ASCII_MIN "property float f_rest_x\nend_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 0\n", VW_ERR_FORMAT,
         "malformed SH property name 'f_rest_x'"},
        {ASCII_MIN "property list uchar float nx\nend_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 0\n", VW_ERR_UNSUPPORTED,
         "vertex property 'nx' is a list"},
        {ASCII_MIN "end_header\n0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 1.0 0.5 0.5\n", VW_ERR_FORMAT,
         "file ends in vertex 0 of 1 (property 'rot_3')"},
        {ASCII_MIN "end_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 7\n", VW_ERR_FORMAT, "counts do not add up"},
        {ASCII_MIN "end_header\n0 0 0 0 0 0 abc 0 0 0 1 0 0 0\n", VW_ERR_FORMAT,
         "vertex 0: property 'opacity': 'abc' is not a number"},
        {ASCII_MIN "end_header\n0 0 0 0 0 0 nan 0 0 0 1 0 0 0\n", VW_ERR_VALUE, "vertex 0: property 'opacity' is NaN"},
        {ASCII_MIN "end_header\n0 0 0 0 0 0 0 0 -inf 0 1 0 0 0\n", VW_ERR_VALUE,
         "vertex 0: property 'scale_1' is infinite"},
        {ASCII_MIN "end_header\n0 0 1e39 0 0 0 0 0 0 0 1 0 0 0\n", VW_ERR_VALUE,
         "property 'z' = 1e+39 is beyond float range"},
        {ASCII_MIN "property uchar veggie_perm\nend_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 7\n", VW_ERR_VALUE,
         "property 'veggie_perm' = 7, expected a whole number in 0..5"},
        {ASCII_MIN "property float veggie\nend_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 1.5\n", VW_ERR_VALUE,
         "property 'veggie' = 1.5"},
        {"ply\nformat ascii 1.0\nelement vertex 1000000\nproperty float x\nend_header\n1\n", VW_ERR_FORMAT,
         "declares 1000000 records"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        write_text(p, cases[i].text);
        int before = vw_test_failed_checks;
        expect_splat_fails(p, cases[i].code, cases[i].needle, __LINE__);
        if (vw_test_failed_checks > before) printf("  (case %zu)\n", i);
    }
    expect_splat_fails(dir, VW_ERR_IO, "is a directory", __LINE__);
    expect_splat_fails(tmp_path(dir, "absent.ply"), VW_ERR_IO, "cannot open", __LINE__);
}

static void write_raw(const char *path, const void *data, size_t n) {
    FILE *fp = fopen(path, "wb"); /* no fsync: thousands of files */
    VW_REQUIRE(fp);
    fwrite(data, 1, n, fp);
    fclose(fp);
}

static void test_bad_binary(void) {
    char dir[256];
    const char *scratch = scratch_dir("test_splat_ply_bad_binary");
    VW_REQUIRE(scratch);
    snprintf(dir, sizeof dir, "%s", scratch);
    vw_splat s;
    vw_error err;
    make_splat(&s, 3, 2, 1, 1);
    const char *good = tmp_path(dir, "good.ply"), *bad = tmp_path(dir, "bad.ply");
    VW_REQUIRE_OK(vw_splat_write(good, &s, &err), &err);
    char *data;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&data, &size, good, 0, &err), &err);
    size_t body = body_offset(data);
    /* Every cut fails: in the header (no end_header) or in the body (truncated). */
    int before = vw_test_failed_checks;
    for (size_t cut = 0; cut < size && vw_test_failed_checks == before; cut++) {
        write_raw(bad, data, cut);
        expect_splat_fails(bad, VW_ERR_FORMAT, cut == 0 ? "empty" : cut < body ? "" : "truncated", __LINE__);
    }
    /* One byte more: the counts do not add up. */
    char *longer = malloc(size + 1);
    memcpy(longer, data, size);
    longer[size] = 0;
    VW_REQUIRE_OK(vw_write_file(bad, longer, size + 1, &err), &err);
    expect_splat_fails(bad, VW_ERR_FORMAT, "1 bytes follow the last element", __LINE__);
    /* A vertex count that the file cannot hold: refused before allocating. */
    char *count = strstr(longer, "element vertex 3\n");
    VW_REQUIRE(count);
    memcpy(count, "element vertex 9\n", 17);
    VW_REQUIRE_OK(vw_write_file(bad, longer, size, &err), &err);
    expect_splat_fails(bad, VW_ERR_FORMAT, "element 'vertex' declares 9 records", __LINE__);
    free(longer);
    /* NaN in vertex 2's opacity (float 9 + 3*8 of the record). */
    size_t rec = (size - body) / 3;
    char *nan_file = malloc(size);
    memcpy(nan_file, data, size);
    float nanf_ = NAN;
    memcpy(nan_file + body + 2 * rec + 4 * (9 + 24), &nanf_, 4);
    VW_REQUIRE_OK(vw_write_file(bad, nan_file, size, &err), &err);
    expect_splat_fails(bad, VW_ERR_VALUE, "vertex 2: property 'opacity' is NaN", __LINE__);
    free(nan_file);
    free(data);
    vw_splat_free(&s);
    scratch_remove(dir);
}

static void test_writer_refuses(void) {
    const char *dir = vw_test_tmpdir("test_splat_ply/writer");
    VW_REQUIRE(dir);
    vw_splat s;
    vw_error err;
    const char *path = tmp_path(dir, "w.ply");
    make_splat(&s, 4, 3, 2, 1);
    vw_means(&s.g)[7] = NAN;
    VW_CHECK_FAILS(vw_splat_write(path, &s, &err), &err, VW_ERR_VALUE, "Gaussian 2: a means value is not finite");
    VW_CHECK(!vw_path_is_file(path));
    vw_means(&s.g)[7] = 1;
    strcpy(s.extra_names[1], "has space");
    VW_CHECK_FAILS(vw_splat_write(path, &s, &err), &err, VW_ERR_ARG, "'has space'");
    strcpy(s.extra_names[1], "opacity");
    VW_CHECK_FAILS(vw_splat_write(path, &s, &err), &err, VW_ERR_ARG, "'opacity'");
    strcpy(s.extra_names[1], "extra_a");
    VW_CHECK_FAILS(vw_splat_write(path, &s, &err), &err, VW_ERR_ARG, "appears twice");
    strcpy(s.extra_names[1], "extra_b");
    s.assign.perm[3] = 6;
    VW_CHECK_FAILS(vw_splat_write(path, &s, &err), &err, VW_ERR_ARG, "Gaussian 3: veggie_perm 6");
    s.assign.perm[3] = 5;
    s.sh_degree = 4;
    VW_CHECK_FAILS(vw_splat_write(path, &s, &err), &err, VW_ERR_ARG, "SH degree 4");
    s.sh_degree = 3;
    VW_CHECK_FAILS(vw_splat_write(dir, &s, &err), &err, VW_ERR_IO, "is a directory");
    VW_CHECK(!vw_path_is_file(path));
    VW_CHECK_OK(vw_splat_write(path, &s, &err), &err);
    vw_splat_free(&s);
}

/* ---- point clouds ---- */

static void test_points(void) {
    const char *dir = vw_test_tmpdir("test_splat_ply/points");
    VW_REQUIRE(dir);
    const char *path = tmp_path(dir, "p.ply");
    vw_points p;
    vw_error err;
    for (int format = 0; format < 3; format++) {
        /* uchar colours, with a normal and other elements around. */
        t_prop props[] = {{"nx", "float"},  {"x", "float"},     {"y", "double"},  {"z", "float"},
                          {"red", "uchar"}, {"green", "uchar"}, {"blue", "uint8"}};
        double v[3 * 7] = {0, 1.5, -2, 3, 255, 0, 7, 0, -0.25, 8, 1e3, 1, 2, 3, 0, 0, 0, 0, 9, 9, 9};
        write_generic(path, format, props, 7, v, 3, 1);
        VW_REQUIRE_OK(vw_points_read(&p, path, &err), &err);
        VW_REQUIRE(p.n == 3 && p.rgb);
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                VW_CHECK(p.xyz[3 * i + k] == (float)v[7 * i + 1 + k]);
                VW_CHECK_INT(p.rgb[3 * i + k], v[7 * i + 4 + k]);
            }
        vw_points_free(&p);
        /* float colours in [0, 1], clamped outside. */
        t_prop fprops[] = {{"x", "float"},   {"y", "float"},     {"z", "float"},
                           {"red", "float"}, {"green", "float"}, {"blue", "double"}};
        double fv[2 * 6] = {1, 2, 3, 0.5, 1.0, 0.0, 4, 5, 6, -0.5, 2.0, 0.2};
        write_generic(path, format, fprops, 6, fv, 2, 0);
        VW_REQUIRE_OK(vw_points_read(&p, path, &err), &err);
        VW_REQUIRE(p.n == 2 && p.rgb);
        static const int expect[6] = {128, 255, 0, 0, 255, 51};
        for (int k = 0; k < 6; k++)
            VW_CHECK_INT(p.rgb[k], expect[k]);
        vw_points_free(&p);
        /* No colours. */
        write_generic(path, format, fprops, 3, fv, 1, 0);
        VW_REQUIRE_OK(vw_points_read(&p, path, &err), &err);
        VW_CHECK_INT(p.n, 1);
        VW_CHECK(p.rgb == NULL);
        vw_points_free(&p);
    }
    write_text(path, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                     "property uchar red\nend_header\n1 2 3 4\n");
    VW_CHECK_FAILS(vw_points_read(&p, path, &err), &err, VW_ERR_FORMAT, "1 of the 3 colour properties");
    write_text(path, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                     "property uchar red\nproperty uchar green\nproperty short blue\nend_header\n1 2 3 4 5 300\n");
    VW_CHECK_FAILS(vw_points_read(&p, path, &err), &err, VW_ERR_VALUE, "vertex 0: property 'blue' = 300");
    write_text(path, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                     "end_header\n1 2 3\n4 inf 6\n");
    VW_CHECK_FAILS(vw_points_read(&p, path, &err), &err, VW_ERR_VALUE, "vertex 1: property 'y' is infinite");
    VW_CHECK(p.xyz == NULL);
    write_text(path,
               "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float z\nend_header\n1 2\n3 4\n");
    VW_CHECK_FAILS(vw_points_read(&p, path, &err), &err, VW_ERR_FORMAT, "no vertex property 'y'");
    VW_CHECK_FAILS(vw_points_read(&p, dir, &err), &err, VW_ERR_IO, "is a directory");
}

/* ---- mutations: random byte changes and cuts never crash (ASan watches) and always either load
 * or fail with a message naming the file ---- */

static void mutate_and_read(const char *good, const char *bad, int rounds, int points) {
    char *data;
    size_t size;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&data, &size, good, 0, &err), &err);
    char *copy = malloc(size);
    int loaded = 0, refused = 0, unnamed = 0;
    for (int r = 0; r < rounds; r++) {
        memcpy(copy, data, size);
        size_t n = size;
        int edits = 1 + (int)(next_u32() % 4);
        for (int e = 0; e < edits; e++) {
            size_t at = next_u32() % size;
            static const char picks[] = {0, '\n', ' ', '9', '-', 'e', '.', (char)0xff, (char)0x7f, 'n'};
            copy[at] = next_u32() % 2 ? (char)next_u32() : picks[next_u32() % sizeof picks];
        }
        if (next_u32() % 4 == 0) n = next_u32() % size;
        write_raw(bad, copy, n);
        vw_status st;
        if (points) {
            vw_points p;
            st = vw_points_read(&p, bad, &err);
            if (st == VW_OK) vw_points_free(&p);
        } else {
            vw_splat s;
            st = vw_splat_read(&s, bad, &err);
            if (st == VW_OK) vw_splat_free(&s);
        }
        if (st == VW_OK)
            loaded++;
        else
            refused++, unnamed += strstr(err.msg, bad) == NULL;
    }
    printf("  %s: %d mutants loaded, %d refused\n", good, loaded, refused);
    VW_CHECK_INT(unnamed, 0);
    VW_CHECK(refused > 0);
    free(copy);
    free(data);
}

static void test_mutations(void) {
    char dir[256];
    const char *scratch = scratch_dir("test_splat_ply_mutations");
    VW_REQUIRE(scratch);
    snprintf(dir, sizeof dir, "%s", scratch);
    vw_splat s;
    vw_error err;
    make_splat(&s, 4, 1, 2, 1);
    const char *bin = tmp_path(dir, "good.ply"), *ascii = tmp_path(dir, "good_ascii.ply");
    const char *bad = tmp_path(dir, "bad.ply");
    VW_REQUIRE_OK(vw_splat_write(bin, &s, &err), &err);
    mutate_and_read(bin, bad, 1500, 0);
    t_prop props[80];
    double values[80 * 4];
    int n_props = splat_table(props, values, &s);
    write_generic(ascii, 0, props, n_props, values, 4, 1);
    mutate_and_read(ascii, bad, 1500, 0);
    write_generic(ascii, 2, props, n_props, values, 4, 1);
    mutate_and_read(ascii, bad, 1000, 1);
    vw_splat_free(&s);
    scratch_remove(dir);
}

int main(void) {
    VW_RUN(test_round_trip_every_degree);
    VW_RUN(test_ascii_and_big_endian);
    VW_RUN(test_bad_headers);
    VW_RUN(test_bad_binary);
    VW_RUN(test_writer_refuses);
    VW_RUN(test_points);
    VW_RUN(test_mutations);
    return vw_test_finish();
}
