/* splat_ply.c: 3DGS splats from and to the standard INRIA PLY layout (see splat_ply.h).
 *
 * Reading maps each vertex property by name, in any order: x y z, f_dc_0..2, f_rest_*, opacity,
 * scale_0..2, rot_0..3 (kept as read, not normalised), our veggie / veggie_perm; nx ny nz are
 * dropped (3DGS writes them as zeros and nothing reads them); any other property is kept, in file
 * order, as a float extra. f_rest is channel-major in the file (the K coefficients of red, then
 * of green, then of blue) and coefficient-major in memory: f_rest_{c*K + k} <-> sh_rest[k*3 + c].
 *
 * Writing is binary little endian in the standard order, nx ny nz as zeros, then the extras as
 * float, then `int veggie` and `uchar veggie_perm`: plain scalar types that every PLY viewer skips.
 */
#include "data/splat_ply.h"

#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/ply_format.h"

_Static_assert(VW_PLY_NAME_MAX == VW__PLY_NAME_MAX, "an unknown property's name is kept as the container read it");

#define VEGGIE_MAX 32767  /* int16_t catalog index */
#define VEGGIE_PERM_MAX 5 /* 3! - 1 axis permutations */
#define WRITE_CHUNK 4096  /* vertices per fwrite */

/* K rest coefficients per channel by SH degree. */
static const int rest_per_channel[VW_SH_MAX_DEGREE + 1] = {0, 3, 8, 15};

static int degree_of_rest_count(int n_rest) {
    for (int d = 0; d <= VW_SH_MAX_DEGREE; d++)
        if (3 * rest_per_channel[d] == n_rest) return d;
    return -1;
}

/* The fixed properties: name, group, component. */
typedef struct named_field {
    const char *name;
    vw_group group;
    int component;
} named_field;

static const named_field fixed_fields[] = {
    {"x", VW_G_MEANS, 0},
    {"y", VW_G_MEANS, 1},
    {"z", VW_G_MEANS, 2},
    {"f_dc_0", VW_G_SH_DC, 0},
    {"f_dc_1", VW_G_SH_DC, 1},
    {"f_dc_2", VW_G_SH_DC, 2},
    {"opacity", VW_G_OPACITY, 0},
    {"scale_0", VW_G_LOG_SCALES, 0},
    {"scale_1", VW_G_LOG_SCALES, 1},
    {"scale_2", VW_G_LOG_SCALES, 2},
    {"rot_0", VW_G_QUATS, 0},
    {"rot_1", VW_G_QUATS, 1},
    {"rot_2", VW_G_QUATS, 2},
    {"rot_3", VW_G_QUATS, 3},
};
#define N_FIXED ((int)(sizeof fixed_fields / sizeof fixed_fields[0]))
static const char *const dropped_fields[] = {"nx", "ny", "nz"};

static const named_field *fixed_field(const char *name) {
    for (int i = 0; i < N_FIXED; i++)
        if (strcmp(fixed_fields[i].name, name) == 0) return &fixed_fields[i];
    return NULL;
}

static int is_dropped(const char *name) {
    for (int i = 0; i < 3; i++)
        if (strcmp(dropped_fields[i], name) == 0) return 1;
    return 0;
}

/* f_rest_<j>: returns j, or -2 for a name that is not f_rest_*, -1 for a malformed index. */
static int rest_index(const char *name) {
    if (strncmp(name, "f_rest_", 7) != 0) return -2;
    const char *p = name + 7;
    if (!*p || strlen(p) > 3) return -1;
    for (const char *q = p; *q; q++)
        if (!isdigit((unsigned char)*q)) return -1;
    if (p[0] == '0' && p[1]) return -1;
    return atoi(p);
}

void vw_splat_free(vw_splat *s) {
    vw_gaussians_free(&s->g);
    vw_assignment_free(&s->assign);
    free(s->extra_names);
    free(s->extra);
    memset(s, 0, sizeof *s);
}

/* Checks the vertex properties and finds the SH degree and the extras. */
static vw_status plan_splat(vw_splat *s, const vw__ply_file *f, const vw__ply_element *e, vw_error *err) {
    int n_rest = 0, have_fixed[N_FIXED] = {0};
    for (int k = 0; k < e->n_props; k++) {
        const char *name = e->props[k].name;
        if (e->props[k].count_type != VW__PLY_NONE)
            return vw_error_set(err, VW_ERR_UNSUPPORTED, f->path,
                                "vertex property '%s' is a list; a splat has only scalars", name);
        const named_field *nf = fixed_field(name);
        int r = rest_index(name);
        if (nf)
            have_fixed[nf - fixed_fields] = 1;
        else if (r == -1)
            return vw_error_set(err, VW_ERR_FORMAT, f->path, "malformed SH property name '%s'", name);
        else if (r >= 0)
            n_rest++;
        else if (!is_dropped(name) && strcmp(name, "veggie") != 0 && strcmp(name, "veggie_perm") != 0)
            s->n_extra++;
    }
    for (int i = 0; i < N_FIXED; i++)
        if (!have_fixed[i])
            return vw_error_set(err, VW_ERR_FORMAT, f->path, "no vertex property '%s': not a 3D Gaussian splat",
                                fixed_fields[i].name);
    s->sh_degree = degree_of_rest_count(n_rest);
    if (s->sh_degree < 0)
        return vw_error_set(err, VW_ERR_FORMAT, f->path,
                            "%d f_rest_* properties; expected 0, 9, 24 or 45 (SH degree 0 to 3)", n_rest);
    for (int k = 0; k < e->n_props; k++) {
        int r = rest_index(e->props[k].name);
        if (r >= n_rest)
            return vw_error_set(err, VW_ERR_FORMAT, f->path, "property '%s' with only %d f_rest_* properties",
                                e->props[k].name, n_rest);
    }
    if (e->count > (uint64_t)(1 << 30))
        return vw_error_set(err, VW_ERR_UNSUPPORTED, f->path, "%llu Gaussians: more than the %d we handle",
                            (unsigned long long)e->count, 1 << 30);
    return VW_OK;
}

static vw_status alloc_splat(vw_splat *s, const vw__ply_file *f, const vw__ply_element *e, vw_error *err) {
    const char *path = f->path;
    int n = (int)e->count;
    vw_status st = vw_gaussians_init(&s->g, n, n, err);
    if (st != VW_OK) {
        vw_error_prefix(err, path);
        return st;
    }
    size_t nn = n ? (size_t)n : 1;
    vw_assignment *a = &s->assign;
    int k;
    if (vw__ply_find_property(&k, f, e, "veggie", NULL) == VW_OK && !(a->veggie = calloc(nn, sizeof *a->veggie)))
        goto nomem;
    if (vw__ply_find_property(&k, f, e, "veggie_perm", NULL) == VW_OK && !(a->perm = calloc(nn, 1))) goto nomem;
    if (a->veggie) a->n = n, a->capacity = (int)nn;
    if (s->n_extra) {
        s->extra_names = calloc((size_t)s->n_extra, sizeof *s->extra_names);
        s->extra = calloc(nn * (size_t)s->n_extra, sizeof *s->extra);
        if (!s->extra_names || !s->extra) goto nomem;
    }
    return VW_OK;
nomem:
    return vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate %d Gaussians", n);
}

/* One sink per property: where its value goes in the splat. */
static void make_sinks(vw__ply_sink *sinks, vw_splat *s, const vw__ply_element *e) {
    int K = rest_per_channel[s->sh_degree], n_extra = 0;
    for (int k = 0; k < e->n_props; k++) {
        const char *name = e->props[k].name;
        vw__ply_sink *sk = &sinks[k];
        memset(sk, 0, sizeof *sk);
        const named_field *nf = fixed_field(name);
        int r = rest_index(name);
        if (nf) {
            *sk = (vw__ply_sink){VW__PLY_SINK_F32, s->g.group[nf->group] + nf->component,
                                 (size_t)vw_group_width[nf->group], 0, 0};
        } else if (r >= 0) {
            int c = r / K, coeff = r % K;
            *sk = (vw__ply_sink){VW__PLY_SINK_F32, s->g.group[VW_G_SH_REST] + (size_t)coeff * 3 + (size_t)c,
                                 (size_t)vw_group_width[VW_G_SH_REST], 0, 0};
        } else if (strcmp(name, "veggie") == 0) {
            *sk = (vw__ply_sink){VW__PLY_SINK_I16, s->assign.veggie, 1, -1, VEGGIE_MAX};
        } else if (strcmp(name, "veggie_perm") == 0) {
            *sk = (vw__ply_sink){VW__PLY_SINK_U8, s->assign.perm, 1, 0, VEGGIE_PERM_MAX};
        } else if (!is_dropped(name)) {
            strcpy(s->extra_names[n_extra], name);
            *sk = (vw__ply_sink){VW__PLY_SINK_F32, s->extra + n_extra, (size_t)s->n_extra, 0, 0};
            n_extra++;
        }
    }
}

static vw_status read_splat(vw_splat *s, const vw__ply_file *f, vw_error *err) {
    int v;
    vw_status st = vw__ply_find_element(&v, f, "vertex", err);
    if (st != VW_OK) return st;
    const vw__ply_element *e = &f->elements[v];
    st = plan_splat(s, f, e, err);
    if (st == VW_OK) st = alloc_splat(s, f, e, err);
    if (st != VW_OK) return st;
    vw__ply_sink *sinks = calloc((size_t)e->n_props + 1, sizeof *sinks);
    if (!sinks) return vw_error_set(err, VW_ERR_NOMEM, f->path, "out of memory");
    make_sinks(sinks, s, e);
    st = vw__ply_read_element(f, v, sinks, err);
    free(sinks);
    return st;
}

vw_status vw_splat_read(vw_splat *s, const char *path, vw_error *err) {
    memset(s, 0, sizeof *s);
    vw__ply_file f;
    vw_status st = vw__ply_open(&f, path, err);
    if (st != VW_OK) return st;
    st = read_splat(s, &f, err);
    vw__ply_close(&f);
    if (st != VW_OK) vw_splat_free(s);
    return st;
}

/* ---- writing ---- */

static int valid_extra_name(const char *name) {
    if (!name[0] || strlen(name) >= VW_PLY_NAME_MAX) return 0;
    for (const char *p = name; *p; p++)
        if (!isgraph((unsigned char)*p)) return 0;
    return !fixed_field(name) && rest_index(name) == -2 && !is_dropped(name) && strcmp(name, "veggie") != 0 &&
           strcmp(name, "veggie_perm") != 0;
}

/* Refuses what the reader would refuse, so every file we write reads back. */
static vw_status check_writable(const vw_splat *s, const char *path, vw_error *err) {
    if (s->sh_degree < 0 || s->sh_degree > VW_SH_MAX_DEGREE)
        return vw_error_set(err, VW_ERR_ARG, path, "SH degree %d is outside 0..3", s->sh_degree);
    if (s->g.n < 0 || s->n_extra < 0) return vw_error_set(err, VW_ERR_ARG, path, "negative count");
    for (int j = 0; j < s->n_extra; j++) {
        if (!valid_extra_name(s->extra_names[j]))
            return vw_error_set(err, VW_ERR_ARG, path, "extra property name '%.*s' is empty, has spaces or is taken",
                                VW_PLY_NAME_MAX - 1, s->extra_names[j]);
        for (int k = 0; k < j; k++)
            if (strcmp(s->extra_names[j], s->extra_names[k]) == 0)
                return vw_error_set(err, VW_ERR_ARG, path, "extra property '%s' appears twice", s->extra_names[j]);
    }
    for (int i = 0; i < s->g.n; i++) {
        if (s->assign.veggie && (s->assign.veggie[i] < -1))
            return vw_error_set(err, VW_ERR_ARG, path, "Gaussian %d: veggie %d is below -1", i, s->assign.veggie[i]);
        if (s->assign.perm && s->assign.perm[i] > VEGGIE_PERM_MAX)
            return vw_error_set(err, VW_ERR_ARG, path, "Gaussian %d: veggie_perm %d is outside 0..5", i,
                                s->assign.perm[i]);
    }
    for (int k = 0; k < VW_G_COUNT; k++)
        for (size_t i = 0; i < (size_t)s->g.n * (size_t)vw_group_width[k]; i++)
            if (!isfinite(s->g.group[k][i]))
                return vw_error_set(err, VW_ERR_VALUE, path, "Gaussian %zu: a %s value is not finite",
                                    i / (size_t)vw_group_width[k], vw_group_name[k]);
    for (size_t i = 0; i < (size_t)s->g.n * (size_t)s->n_extra; i++)
        if (!isfinite(s->extra[i]))
            return vw_error_set(err, VW_ERR_VALUE, path, "Gaussian %zu: extra '%s' is not finite",
                                i / (size_t)s->n_extra, s->extra_names[i % (size_t)s->n_extra]);
    return VW_OK;
}

static void write_header(FILE *fp, const vw_splat *s) {
    fprintf(fp, "ply\nformat binary_little_endian 1.0\ncomment written by veggie (Veggie World)\n");
    fprintf(fp, "element vertex %d\n", s->g.n);
    static const char *const head[] = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
    for (int i = 0; i < 9; i++)
        fprintf(fp, "property float %s\n", head[i]);
    for (int j = 0; j < 3 * rest_per_channel[s->sh_degree]; j++)
        fprintf(fp, "property float f_rest_%d\n", j);
    static const char *const tail[] = {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"};
    for (int i = 0; i < 8; i++)
        fprintf(fp, "property float %s\n", tail[i]);
    for (int j = 0; j < s->n_extra; j++)
        fprintf(fp, "property float %s\n", s->extra_names[j]);
    if (s->assign.veggie) fprintf(fp, "property int veggie\n");
    if (s->assign.perm) fprintf(fp, "property uchar veggie_perm\n");
    fprintf(fp, "end_header\n");
}

static uint8_t *put_u32le(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
    return p + 4;
}

static uint8_t *put_f32le(uint8_t *p, float v) {
    uint32_t bits;
    memcpy(&bits, &v, 4);
    return put_u32le(p, bits);
}

/* One vertex record in the header's order; returns the end. */
static uint8_t *encode_vertex(uint8_t *p, const vw_splat *s, int i) {
    const vw_gaussians *g = &s->g;
    int K = rest_per_channel[s->sh_degree];
    for (int k = 0; k < 3; k++)
        p = put_f32le(p, vw_means(g)[3 * i + k]);
    for (int k = 0; k < 3; k++)
        p = put_f32le(p, 0.0f);
    for (int k = 0; k < 3; k++)
        p = put_f32le(p, vw_sh_dc(g)[3 * i + k]);
    const float *rest = vw_sh_rest(g) + (size_t)i * vw_group_width[VW_G_SH_REST];
    for (int c = 0; c < 3; c++)
        for (int k = 0; k < K; k++)
            p = put_f32le(p, rest[3 * k + c]);
    p = put_f32le(p, vw_opacity(g)[i]);
    for (int k = 0; k < 3; k++)
        p = put_f32le(p, vw_log_scales(g)[3 * i + k]);
    for (int k = 0; k < 4; k++)
        p = put_f32le(p, vw_quats(g)[4 * i + k]);
    for (int j = 0; j < s->n_extra; j++)
        p = put_f32le(p, s->extra[(size_t)i * s->n_extra + j]);
    if (s->assign.veggie) p = put_u32le(p, (uint32_t)(int32_t)s->assign.veggie[i]);
    if (s->assign.perm) *p++ = s->assign.perm[i];
    return p;
}

vw_status vw_splat_write(const char *path, const vw_splat *s, vw_error *err) {
    vw_status st = check_writable(s, path, err);
    if (st != VW_OK) return st;
    size_t record = 4 * (size_t)(17 + 3 * rest_per_channel[s->sh_degree] + s->n_extra) + (s->assign.veggie ? 4 : 0) +
                    (s->assign.perm ? 1 : 0);
    uint8_t *buf = malloc(record * WRITE_CHUNK);
    if (!buf) return vw_error_set(err, VW_ERR_NOMEM, path, "out of memory");
    vw_atomic_file f;
    st = vw_atomic_open(&f, path, err);
    if (st != VW_OK) {
        free(buf);
        return st;
    }
    write_header(f.fp, s);
    for (int start = 0; start < s->g.n; start += WRITE_CHUNK) {
        int end = start + WRITE_CHUNK < s->g.n ? start + WRITE_CHUNK : s->g.n;
        uint8_t *p = buf;
        for (int i = start; i < end; i++)
            p = encode_vertex(p, s, i);
        if (fwrite(buf, 1, (size_t)(p - buf), f.fp) != (size_t)(p - buf)) break; /* ferror: commit reports it */
    }
    free(buf);
    return vw_atomic_commit(&f, err);
}
