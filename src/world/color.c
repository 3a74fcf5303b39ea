/* color.c: the colour modes' per-instance gain (color.h). */
#include "world/color.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

vw_status vw_color_parse(vw_color_options *o, const char *text, vw_error *err) {
    o->mode = VW_COLOR_OWN, o->weight = 0, o->flatten = 0;
    if (!text || strcmp(text, "own") == 0) return VW_OK;
    if (strcmp(text, "tint") == 0) {
        o->mode = VW_COLOR_TINT, o->weight = 1;
        return VW_OK;
    }
    char *end = NULL;
    double w = strncmp(text, "mix:", 4) == 0 && text[4] ? strtod(text + 4, &end) : NAN;
    if (!end || *end || !(w >= 0 && w <= 1))
        return vw_error_set(err, VW_ERR_ARG, NULL,
                            "--color wants own, tint or mix:W with W between 0 and 1 (the tint's share), got \"%s\"",
                            text);
    /* the ends are the modes themselves, so their files are those modes' files */
    o->mode = w == 0 ? VW_COLOR_OWN : w == 1 ? VW_COLOR_TINT : VW_COLOR_MIX, o->weight = (float)w;
    return VW_OK;
}

void vw_color_name(char out[VW_COLOR_NAME_MAX], const vw_color_options *o) {
    if (o->mode == VW_COLOR_MIX)
        snprintf(out, VW_COLOR_NAME_MAX, "mix:%g", (double)o->weight);
    else
        snprintf(out, VW_COLOR_NAME_MAX, "%s", o->mode == VW_COLOR_TINT ? "tint" : "own");
}

float vw_color_srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

void vw_color_mesh_mean_linear(float mean[3], const vw_mesh *m) {
    float lin[256];
    for (int i = 0; i < 256; i++)
        lin[i] = vw_color_srgb_to_linear((float)i / 255.0f);
    double sum[3] = {0, 0, 0}, total = 0;
    for (int t = 0; t < m->n_triangles; t++) {
        const uint32_t *tri = m->indices + 3 * (size_t)t;
        const float *a = m->positions + 3 * (size_t)tri[0], *b = m->positions + 3 * (size_t)tri[1],
                    *c = m->positions + 3 * (size_t)tri[2];
        double u[3], v[3];
        for (int k = 0; k < 3; k++)
            u[k] = b[k] - a[k], v[k] = c[k] - a[k];
        double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
        double area = 0.5 * sqrt(x * x + y * y + z * z);
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                sum[k] += area * lin[m->colors[3 * (size_t)tri[j] + k]] / 3.0;
        total += area;
    }
    for (int k = 0; k < 3; k++)
        mean[k] = total > 0 ? (float)(sum[k] / total) : 0.0f;
}

float vw_color_linear_to_srgb(float c) {
    c = c < 0 ? 0 : c > 1 ? 1 : c;
    return c <= 0.0031308f ? 12.92f * c : 1.055f * powf(c, 1.0f / 2.4f) - 0.055f;
}

float vw_color_luminance(const float lin[3]) {
    return 0.2126f * lin[0] + 0.7152f * lin[1] + 0.0722f * lin[2];
}

/* Vertex channel c's pattern before K: own^(1 - W) * (lum(vertex) / lum(mean))^W, l the vertex's
 * linear colour, ratio its luminance over the mean's. W = 1 is tint's grey ratio itself. */
/* The luminance ratio with its contrast cut by flatten (0: as it is, 1: flat). */
static float contrast(float ratio, float flatten) {
    return flatten == 0 ? ratio : powf(ratio, 1 - flatten);
}

static float blend(float l, float ratio, float weight) {
    return weight == 1 ? ratio : powf(l, 1 - weight) * powf(ratio, weight);
}

/* The largest pattern value before K over m's vertices and channels (at least 1). */
static float max_ratio(const vw_mesh *m, const float lin[256], float lum_mean, float weight, float flatten) {
    float r = 1;
    for (int i = 0; i < m->n_vertices; i++) {
        const uint8_t *c = m->colors + 3 * (size_t)i;
        float l[3] = {lin[c[0]], lin[c[1]], lin[c[2]]}, ratio = contrast(vw_color_luminance(l) / lum_mean, flatten);
        for (int a = 0; a < (weight == 1 ? 1 : 3); a++) {
            float x = blend(l[a], ratio, weight);
            r = x > r ? x : r;
        }
    }
    return r;
}

static void rewrite(vw_mesh *m, const float lin[256], float lum_mean, float k, float weight, float flatten) {
    for (int i = 0; i < m->n_vertices; i++) {
        uint8_t *c = m->colors + 3 * (size_t)i;
        float l[3] = {lin[c[0]], lin[c[1]], lin[c[2]]}, lum = vw_color_luminance(l);
        float ratio = contrast(lum / lum_mean, flatten);
        float grey = flatten == 0 ? k * lum / lum_mean : k * ratio; /* the first: tint's bits as ever */
        for (int a = 0; a < 3; a++) {
            float x = weight == 1 ? grey : k * blend(l[a], ratio, weight);
            c[a] = (uint8_t)lrintf(255.0f * vw_color_linear_to_srgb(x));
        }
    }
}

void vw_color_pattern(float *k, vw_vegetable *v, float weight, float flatten) {
    *k = 1;
    if (weight == 0) return;
    float lin[256], mean[3];
    for (int i = 0; i < 256; i++)
        lin[i] = vw_color_srgb_to_linear((float)i / 255.0f);
    vw_color_mesh_mean_linear(mean, &v->mesh);
    float lm = vw_color_luminance(mean);
    if (!(lm > 0)) return; /* a black vegetable has no pattern to carry: it stays as it is */
    float r = max_ratio(&v->mesh, lin, lm, weight, flatten), r_low = max_ratio(&v->mesh_low, lin, lm, weight, flatten);
    *k = 1.0f / (r > r_low ? r : r_low);
    rewrite(&v->mesh, lin, lm, *k, weight, flatten);
    if (v->mesh_low.colors != v->mesh.colors) rewrite(&v->mesh_low, lin, lm, *k, weight, flatten);
    vw_mesh_mean_color(v->mean_color, &v->mesh);
}

void vw_color_gain(float gain[3], const uint8_t rgb[3], float k, float weight) {
    for (int c = 0; c < 3; c++) {
        float b = vw_color_srgb_to_linear((float)rgb[c] / 255.0f);
        gain[c] = weight == 1 ? b / k : weight == 0 ? 1.0f : powf(b, weight) / k;
    }
}

void vw_color_catalog(float *k, vw_catalog *c, const vw_color_options *o) {
    for (int v = 0; v < c->n; v++) {
        k[v] = 1;
        if (o->mode != VW_COLOR_OWN) vw_color_pattern(&k[v], &c->items[v], o->weight, o->flatten);
    }
}

vw_status vw_world_tint(vw_world *w, const float *k, const vw_color_options *o, vw_error *err) {
    free(w->tint);
    w->tint = NULL;
    w->color[0] = 0;
    if (o->mode == VW_COLOR_OWN) return VW_OK;
    w->tint = malloc((size_t)(w->n > 0 ? w->n : 1) * 3 * sizeof *w->tint);
    if (!w->tint) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d instance colours", w->n);
    for (int i = 0; i < w->n; i++)
        vw_color_gain(w->tint + 3 * (size_t)i, w->inst[i].rgb, k[w->inst[i].veggie], o->weight);
    _Static_assert(sizeof w->color >= VW_COLOR_NAME_MAX, "colour name");
    vw_color_name(w->color, o);
    return VW_OK;
}

vw_status vw_world_set_color(vw_world *w, vw_catalog *c, const vw_color_options *o, vw_error *err) {
    float *k = malloc((size_t)(c->n > 0 ? c->n : 1) * sizeof *k);
    if (!k) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d vegetables' colours", c->n);
    vw_color_catalog(k, c, o);
    vw_status s = vw_world_tint(w, k, o, err);
    free(k);
    return s;
}
