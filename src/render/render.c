/* render.c: the shading integrator (render.h). */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "core/simd.h"
#include "core/sort.h"
#include "render/render.h"
#include "render/rt.h"

/* Lighting defaults: a warm sun at 50 degrees and a blue-white sky, balanced by eye so that a
 * mid-grey lit face reads about 0.75 in sRGB and shadows keep detail. */
#define VW_SUN_INTENSITY_DEFAULT 2.2f
#define VW_SKY_INTENSITY_DEFAULT 0.9f
#define VW_SUN_ELEVATION_DEFAULT 50.0f
#define VW_SUN_AZIMUTH_DEFAULT 35.0f
#define VW_SUN_RADIUS_DEG 2.0f /* the sun's angular radius: soft shadow edges */
#define VW_LOD_PIXELS_DEFAULT 6.0f
#define VW_AO_RADIUS_SIZES 4.0f /* AO rays reach this many median instance sizes */
#define VW_SPP_DEFAULT 16
#define VW_SIZE_SAMPLE 10000 /* instances sampled for the median size */

static const float sun_color[3] = {1.0f, 0.95f, 0.85f};
static const float sky_zenith[3] = {0.45f, 0.62f, 0.90f};
static const float sky_horizon[3] = {0.85f, 0.90f, 0.96f};
static const float ground_color[3] = {0.35f, 0.32f, 0.28f};

struct vw_renderer {
    vw_rt *rt;
    const vw_world *w;
    float lin[256];    /* sRGB byte -> linear */
    float median_size; /* median instance radius, world units */
    float *veg_radius; /* [catalog n] half the largest extent */
    double build_s;
};

/* fminf / fmaxf are libm calls (NaN rules) at our -march; these are one instruction. */
static inline float min_f(float a, float b) {
    return a < b ? a : b;
}
static inline float max_f(float a, float b) {
    return a > b ? a : b;
}

static float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}
static float linear_to_srgb(float c) {
    c = c < 0 ? 0 : c > 1 ? 1 : c;
    return c <= 0.0031308f ? 12.92f * c : 1.055f * powf(c, 1.0f / 2.4f) - 0.055f;
}

vw_status vw_renderer_new(vw_renderer **out, const vw_world *w, vw_error *err) {
    *out = NULL;
    vw_renderer *r = calloc(1, sizeof *r);
    int nv = w->catalog->n;
    if (r) r->veg_radius = calloc((size_t)(nv > 0 ? nv : 1), sizeof *r->veg_radius);
    if (!r || !r->veg_radius) {
        free(r);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the renderer");
    }
    r->w = w;
    for (int i = 0; i < 256; i++)
        r->lin[i] = srgb_to_linear(i / 255.0f);
    for (int v = 0; v < nv; v++) {
        const float *e = w->catalog->items[v].extents;
        r->veg_radius[v] = 0.5f * fmaxf(e[0], fmaxf(e[1], e[2]));
    }
    int ns = w->n < VW_SIZE_SAMPLE ? w->n : VW_SIZE_SAMPLE;
    if (ns > 0) {
        float *s = malloc((size_t)ns * sizeof *s);
        if (!s) {
            vw_renderer_free(r);
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory");
        }
        for (int k = 0; k < ns; k++) {
            const vw_instance *in = &w->inst[(size_t)k * w->n / ns];
            s[k] = fmaxf(in->scale[0], fmaxf(in->scale[1], in->scale[2])) * r->veg_radius[in->veggie];
        }
        qsort(s, (size_t)ns, sizeof *s, vw_cmp_float);
        r->median_size = s[ns / 2];
        free(s);
    }
    double t0 = vw_time_now();
    vw_status st = vw_rt_new(&r->rt, w, err);
    r->build_s = vw_time_now() - t0;
    if (st != VW_OK) {
        vw_renderer_free(r);
        return st;
    }
    *out = r;
    return VW_OK;
}

void vw_renderer_free(vw_renderer *r) {
    if (!r) return;
    vw_rt_free(r->rt);
    free(r->veg_radius);
    free(r);
}

size_t vw_renderer_bytes(const vw_renderer *r) {
    return vw_rt_bytes(r->rt);
}
double vw_renderer_build_seconds(const vw_renderer *r) {
    return r->build_s;
}

/* --- per-sample random numbers: a hash of (seed, pixel, sample, dimension) --- */

static uint32_t hash32(uint32_t x) {
    x ^= x >> 16, x *= 0x7feb352du, x ^= x >> 15, x *= 0x846ca68bu, x ^= x >> 16;
    return x;
}

typedef struct rng {
    uint32_t s;
} rng;

static float rng_next(rng *g) {
    g->s = hash32(g->s + 0x9e3779b9u);
    return (g->s >> 8) * (1.0f / 16777216.0f);
}

/* --- the resolved settings --- */

typedef struct settings {
    int spp, first, cells_side, ao_n, shadows, transparent, shadow_budget, ao_budget;
    int capture;   /* the world's light is VW_LIGHT_CAPTURE: no sun, sky or occlusion rays */
    int unit_gain; /* the colour mode's gains left out (vw_render_hits: what a gain multiplies) */
    float ao_radius, sun_int, sky_int, lod;
    float up[3], sun[3], sun_u[3], sun_v[3], sun_cos;
    unsigned seed;
    int order[VW_SPP_MAX]; /* stratum of each sample */
} settings;

/* Unlike vw_vec3_normalize, multiplies by the reciprocal: the renderer's images are made so. */
static void normalize3(float v[3]) {
    float n = sqrtf(vw_vec3_dot(v, v));
    if (n > 0) {
        float k = 1.0f / n;
        v[0] *= k, v[1] *= k, v[2] *= k;
    }
}

static void basis(float u[3], float v[3], const float n[3]) {
    float a[3] = {fabsf(n[0]) < 0.9f ? 1.0f : 0.0f, fabsf(n[0]) < 0.9f ? 0.0f : 1.0f, 0};
    vw_vec3_cross(u, n, a);
    normalize3(u);
    vw_vec3_cross(v, n, u);
}

static vw_status resolve(settings *s, const vw_renderer *r, const vw_render_options *o, vw_error *err) {
    static const vw_render_options none;
    if (!o) o = &none;
    memset(s, 0, sizeof *s);
    s->spp = o->spp > 0 ? o->spp : VW_SPP_DEFAULT;
    if (s->spp > VW_SPP_MAX)
        return vw_error_set(err, VW_ERR_ARG, NULL, "samples per pixel %d > %d", s->spp, VW_SPP_MAX);
    s->first = o->adaptive < 0 || s->spp <= VW_ADAPTIVE_FIRST ? s->spp : VW_ADAPTIVE_FIRST;
    int m = 1;
    while (m * m < s->spp)
        m++;
    s->cells_side = m;
    /* The order of the strata. For 4 x 4: four "rook" patterns (one cell per row and column, one
     * per quadrant, centred on the pixel), so the adaptive first 4 and the first 8 that cast their
     * own shadows are unbiased and spread. Otherwise by the parity of (x, y), one per quadrant first. */
    static const int rook4[16][2] = {{1, 0}, {3, 1}, {0, 2}, {2, 3}, {2, 0}, {0, 1}, {3, 2}, {1, 3},
                                     {0, 0}, {2, 1}, {1, 2}, {3, 3}, {3, 0}, {1, 1}, {2, 2}, {0, 3}};
    int k = 0;
    if (m == 4)
        for (; k < 16; k++)
            s->order[k] = rook4[k][1] * 4 + rook4[k][0];
    else
        for (int cls = 0; cls < 4; cls++)
            for (int y = 0; y < m; y++)
                for (int x = 0; x < m; x++)
                    if ((x & 1) + 2 * (y & 1) == cls && k < VW_SPP_MAX) s->order[k++] = y * m + x;
    s->ao_n = o->ao_samples < 0 ? 0 : o->ao_samples > 0 ? o->ao_samples : 1;
    s->ao_radius = o->ao_radius > 0 ? o->ao_radius : VW_AO_RADIUS_SIZES * r->median_size;
    s->shadows = !o->no_shadows;
    s->shadow_budget = o->shadow_rays < 0 ? s->spp : o->shadow_rays > 0 ? o->shadow_rays : VW_SHADOW_RAYS_DEFAULT;
    s->ao_budget = o->ao_rays < 0 ? s->spp : o->ao_rays > 0 ? o->ao_rays : VW_AO_RAYS_DEFAULT;
    s->transparent = o->transparent;
    s->capture = r->w->light == VW_LIGHT_CAPTURE;
    s->sun_int = o->sun_intensity > 0 ? o->sun_intensity : VW_SUN_INTENSITY_DEFAULT;
    s->sky_int = o->sky_intensity > 0 ? o->sky_intensity : VW_SKY_INTENSITY_DEFAULT;
    s->lod = o->lod_pixels < 0 ? 0 : o->lod_pixels > 0 ? o->lod_pixels : VW_LOD_PIXELS_DEFAULT;
    s->seed = o->seed;
    memcpy(s->up, o->up, sizeof s->up);
    if (vw_vec3_dot(s->up, s->up) == 0) s->up[2] = 1;
    normalize3(s->up);
    float az = o->sun_azimuth_deg, el = o->sun_elevation_deg;
    if (az == 0 && el == 0) az = VW_SUN_AZIMUTH_DEFAULT, el = VW_SUN_ELEVATION_DEFAULT;
    /* Azimuth measured in the plane perpendicular to up, from the world x axis (or y when up is x). */
    float e1[3], e2[3], ref[3] = {1, 0, 0};
    if (fabsf(s->up[0]) > 0.9f) ref[0] = 0, ref[1] = 1;
    float d = vw_vec3_dot(ref, s->up);
    for (int a = 0; a < 3; a++)
        e1[a] = ref[a] - d * s->up[a];
    normalize3(e1);
    vw_vec3_cross(e2, s->up, e1);
    float ca = cosf(az * (float)M_PI / 180), sa = sinf(az * (float)M_PI / 180);
    float ce = cosf(el * (float)M_PI / 180), se = sinf(el * (float)M_PI / 180);
    for (int a = 0; a < 3; a++)
        s->sun[a] = ce * (ca * e1[a] + sa * e2[a]) + se * s->up[a];
    normalize3(s->sun);
    basis(s->sun_u, s->sun_v, s->sun);
    s->sun_cos = cosf(VW_SUN_RADIUS_DEG * (float)M_PI / 180);
    return VW_OK;
}

static void sky(float out[3], const settings *s, const float d[3]) {
    float h = vw_vec3_dot(d, s->up);
    if (h >= 0) {
        float t = sqrtf(h);
        for (int a = 0; a < 3; a++)
            out[a] = sky_horizon[a] + t * (sky_zenith[a] - sky_horizon[a]);
    } else {
        float t = min_f(1.0f, -4 * h);
        for (int a = 0; a < 3; a++)
            out[a] = sky_horizon[a] + t * (ground_color[a] - sky_horizon[a]);
    }
}

static float lum(const float c[3]) {
    return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}

typedef struct counts {
    long long primary, shadow, ao, refined;
} counts;

/* One sample: its primary hit, and the light it gets. */
typedef struct sample {
    int inst;     /* -1: sky */
    float sx, sy; /* position in the pixel's stratum grid, for "nearest" */
    float p[3], n[3], ng[3], alb[3];
    float col[3];          /* the radiance, once shaded (the sky for a miss) */
    float ndl;             /* n . sun direction (the disc's centre) */
    float vis_sun, vis_ao; /* visibilities, own or borrowed */
    float lum_open;        /* luminance as if nothing shadowed or occluded it (no random rays) */
    int own_sun, own_ao;   /* 1: from this sample's own rays */
    rng g;
} sample;

/* A sample's primary hit h (traced by the caller, h.inst -1 for a miss): fills the point, normals
 * and albedo, or the sky. */
static void primary(sample *sm, const vw_renderer *r, const settings *s, const float org[3], const float dir[3],
                    const vw_rt_hit *hp) {
    const vw_rt_hit h = *hp;
    sm->own_sun = sm->own_ao = 0;
    if (h.inst < 0) {
        sm->inst = -1;
        if (s->transparent)
            sm->col[0] = sm->col[1] = sm->col[2] = 0;
        else
            sky(sm->col, s, dir);
        sm->lum_open = lum(sm->col);
        return;
    }
    sm->inst = h.inst;
    const vw_instance *in = &r->w->inst[h.inst];
    const vw_mesh *m = vw_rt_hit_mesh(r->rt, &h);
    const uint32_t *tri = m->indices + 3 * (size_t)h.prim;
    float b0 = 1 - h.u - h.v, b[3] = {b0, h.u, h.v}, nl[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++)
        sm->alb[a] = 0;
    for (int k = 0; k < 3; k++) {
        const float *n = m->normals + 3 * (size_t)tri[k];
        const uint8_t *col = m->colors + 3 * (size_t)tri[k];
        for (int a = 0; a < 3; a++)
            nl[a] += b[k] * n[a], sm->alb[a] += b[k] * r->lin[col[a]];
    }
    if (r->w->tint && !s->unit_gain) { /* a colour mode's gain (world/color.h); own has none, so its bits stay */
        const float *gain = r->w->tint + 3 * (size_t)h.inst;
        for (int a = 0; a < 3; a++)
            sm->alb[a] *= gain[a];
    }
    /* Normals go to the world by the inverse transpose of rot * diag(scale): rot * diag(1/scale). */
    float *n = sm->n, *ng = sm->ng, nls[3], ngs[3];
    for (int cc = 0; cc < 3; cc++) {
        float is = 1.0f / in->scale[cc];
        nls[cc] = nl[cc] * is, ngs[cc] = h.ng[cc] * is;
    }
    for (int a = 0; a < 3; a++) {
        const float *row = in->rot + 3 * a;
        n[a] = row[0] * nls[0] + row[1] * nls[1] + row[2] * nls[2];
        ng[a] = row[0] * ngs[0] + row[1] * ngs[1] + row[2] * ngs[2];
    }
    normalize3(n);
    normalize3(ng);
    if (vw_vec3_dot(ng, dir) > 0)
        for (int a = 0; a < 3; a++)
            ng[a] = -ng[a];
    if (vw_vec3_dot(n, ng) < 0)
        for (int a = 0; a < 3; a++)
            n[a] = ng[a];
    float size = max_f(in->scale[0], max_f(in->scale[1], in->scale[2])) * r->veg_radius[in->veggie];
    float eps = 1e-3f * size + 1e-6f * h.t;
    for (int a = 0; a < 3; a++)
        sm->p[a] = org[a] + h.t * dir[a] + eps * ng[a];
    sm->ndl = vw_vec3_dot(n, s->sun);
}

/* The sample's own shadow ray, towards a point of the sun's disc (soft edges over the samples). */
static void sun_ray(sample *sm, const vw_renderer *r, const settings *s, counts *c) {
    sm->own_sun = 1;
    float z = 1 - rng_next(&sm->g) * (1 - s->sun_cos), ph = 2 * (float)M_PI * rng_next(&sm->g);
    float rr = sqrtf(max_f(0, 1 - z * z)), L[3];
    for (int a = 0; a < 3; a++)
        L[a] = z * s->sun[a] + rr * (cosf(ph) * s->sun_u[a] + sinf(ph) * s->sun_v[a]);
    if (!(vw_vec3_dot(sm->n, L) > 0 && vw_vec3_dot(sm->ng, L) > 0)) {
        /* Facing away: unlit, but no visibility was measured, so it lends none. */
        sm->vis_sun = 0;
        sm->own_sun = 0;
        return;
    }
    if (!s->shadows) {
        sm->vis_sun = 1;
        return;
    }
    c->shadow++;
    sm->vis_sun = vw_rt_occluded(r->rt, sm->p, L, 0.0f, INFINITY) ? 0.0f : 1.0f;
}

/* The sample's own ambient-occlusion rays (cosine-weighted, VW_AO_RADIUS_SIZES long). */
static void ao_rays(sample *sm, const vw_renderer *r, const settings *s, counts *c) {
    sm->own_ao = 1;
    sm->vis_ao = 1;
    if (s->ao_n <= 0) return;
    float u[3], v[3];
    basis(u, v, sm->n);
    int open = 0;
    for (int k = 0; k < s->ao_n; k++) {
        float r1 = rng_next(&sm->g), r2 = rng_next(&sm->g), rr = sqrtf(r1), ph = 2 * (float)M_PI * r2,
              z = sqrtf(max_f(0, 1 - r1));
        float d[3];
        for (int a = 0; a < 3; a++)
            d[a] = rr * cosf(ph) * u[a] + rr * sinf(ph) * v[a] + z * sm->n[a];
        if (vw_vec3_dot(d, sm->ng) <= 0) continue;
        c->ao++;
        open += !vw_rt_occluded(r->rt, sm->p, d, 0.0f, s->ao_radius);
    }
    sm->vis_ao = (float)open / s->ao_n;
}

static void finish(sample *sm, const settings *s) {
    if (sm->inst < 0) return;
    if (s->capture) { /* the photos' light is in the albedo already (world.h, vw_light) */
        memcpy(sm->col, sm->alb, sizeof sm->col);
        sm->lum_open = lum(sm->alb);
        return;
    }
    float up_t = 0.5f + 0.5f * vw_vec3_dot(sm->n, s->up), sun_open = s->sun_int * max_f(0, sm->ndl),
          sun = sun_open * sm->vis_sun;
    float open[3];
    for (int a = 0; a < 3; a++) {
        float skyc = ground_color[a] + up_t * (sky_zenith[a] - ground_color[a]);
        sm->col[a] = sm->alb[a] * (sun * sun_color[a] + s->sky_int * sm->vis_ao * skyc);
        open[a] = sm->alb[a] * (sun_open * sun_color[a] + s->sky_int * skyc);
    }
    sm->lum_open = lum(open);
}

/* The nearest of the samples listed in own [n_own] (those with their own rays of one kind) on the
 * same instance as `to`, or -1. */
static int donor(const sample *sm, const int *own, int n_own, const sample *to) {
    int best = -1;
    float bd = INFINITY;
    for (int i = 0; i < n_own; i++) {
        const sample *q = &sm[own[i]];
        if (q->inst != to->inst) continue;
        float dx = q->sx - to->sx, dy = q->sy - to->sy, d = dx * dx + dy * dy;
        if (d < bd) bd = d, best = own[i];
    }
    return best;
}

/* Secondary rays for samples [from, to): own rays within the pixel's budgets, else borrowed from
 * the nearest sample on the same instance that has its own (decoupled shading). The samples with
 * their own rays are kept in two lists, so a borrower looks only at them. */
static void light_samples(sample *sm, int from, int to, const vw_renderer *r, const settings *s, counts *c) {
    int own_sun[VW_SPP_MAX], own_ao[VW_SPP_MAX], n_sun = 0, n_ao = 0;
    for (int k = 0; k < from; k++) {
        if (sm[k].inst < 0) continue;
        if (sm[k].own_sun) own_sun[n_sun++] = k;
        if (sm[k].own_ao) own_ao[n_ao++] = k;
    }
    for (int k = from; k < to; k++) {
        sample *x = &sm[k];
        if (x->inst < 0) continue;
        if (s->capture) {
            finish(x, s);
            continue;
        }
        int d;
        if (k < s->shadow_budget || (d = donor(sm, own_sun, n_sun, x)) < 0)
            sun_ray(x, r, s, c);
        else
            x->vis_sun = sm[d].vis_sun;
        if (x->own_sun) own_sun[n_sun++] = k;
        if (k < s->ao_budget || (d = donor(sm, own_ao, n_ao, x)) < 0)
            ao_rays(x, r, s, c);
        else
            x->vis_ao = sm[d].vis_ao;
        if (x->own_ao) own_ao[n_ao++] = k;
        finish(x, s);
    }
}

typedef struct job {
    const vw_renderer *r;
    const settings *s;
    const vw_camera *cam;
    uint8_t *rgb;
    float *coverage;
    int tiles_x, n_tiles;
    counts *per_tile;
    atomic_int done;
    vw_progress *progress;
    long progress_base;
    float eye[3], Rt[9]; /* camera centre, camera-to-world rotation (row-major) */
} job;

static void render_pixel(job *j, int x, int y, counts *c) {
    const settings *s = j->s;
    const vw_camera *cam = j->cam;
    sample sm[VW_SPP_MAX];
    float dirs[VW_SPP_MAX][3];
    vw_rt_hit pk[VW_RT_PACKET];
    int m = s->cells_side, taken = s->first;
    uint32_t pixel_key = hash32(s->seed ^ 0x51ed27u) ^ hash32((uint32_t)(y * cam->width + x));
    for (int pass = 0; pass < 2; pass++) {
        int from = pass == 0 ? 0 : s->first, to = pass == 0 ? s->first : s->spp;
        for (int k = from; k < to; k++) {
            sample *q = &sm[k];
            q->g.s = hash32(pixel_key ^ (uint32_t)k * 0x632be5abu);
            int cell = s->order[k];
            q->sx = ((cell % m) + rng_next(&q->g)) / m, q->sy = ((cell / m) + rng_next(&q->g)) / m;
            float dc[3] = {(float)((x + q->sx - cam->cx) / cam->fx), (float)((y + q->sy - cam->cy) / cam->fy), 1};
            float *d = dirs[k - from];
            for (int a = 0; a < 3; a++)
                d[a] = j->Rt[3 * a] * dc[0] + j->Rt[3 * a + 1] * dc[1] + j->Rt[3 * a + 2] * dc[2];
            normalize3(d);
        }
        /* The pass's primary rays as packets: they share the eye and nearly the direction. */
        for (int k0 = from; k0 < to; k0 += VW_RT_PACKET) {
            int nk = to - k0 < VW_RT_PACKET ? to - k0 : VW_RT_PACKET;
            vw_rt_intersect_n(j->r->rt, pk, nk, j->eye, (const float(*)[3])dirs[k0 - from], 0.0f, INFINITY);
            for (int i = 0; i < nk; i++)
                primary(&sm[k0 + i], j->r, s, j->eye, dirs[k0 - from + i], &pk[i]);
        }
        c->primary += to - from;
        light_samples(sm, from, to, j->r, s, c);
        taken = to;
        if (pass == 1 || s->first == s->spp) break;
        /* Flat: every first sample on the sky, or all on one instance, close in brightness as lit
         * without shadows and occlusion. Deciding on the shadow and AO rays' outcomes would bias:
         * where a pixel is 20% open to the sky, all 4 first AO rays are blocked 41% of the time,
         * and stopping then makes the crevice darker on average (bench_render --full showed
         * 16x16 blocks up to 8 levels darker than the brute-force image). */
        int same = 1;
        float lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < s->first; k++) {
            same &= sm[k].inst == sm[0].inst;
            float l = sm[k].lum_open;
            lo = min_f(lo, l), hi = max_f(hi, l);
        }
        if (same && hi - lo <= VW_ADAPTIVE_CONTRAST) break;
        c->refined++;
    }
    float acc[3] = {0, 0, 0};
    int hits = 0;
    for (int k = 0; k < taken; k++) {
        hits += sm[k].inst >= 0;
        for (int a = 0; a < 3; a++)
            acc[a] += sm[k].col[a];
    }
    uint8_t *o = j->rgb + 3 * ((size_t)y * cam->width + x);
    for (int a = 0; a < 3; a++)
        o[a] = (uint8_t)lrintf(255.0f * linear_to_srgb(acc[a] / taken));
    if (j->coverage) j->coverage[(size_t)y * cam->width + x] = (float)hits / taken;
}

static void render_tile(void *ctx, int task, int thread) {
    job *j = ctx;
    /* docs/benchmarks.md (Embree): denormals slow its traversal; FTZ and DAZ for the tile, then the
     * thread's own mode back, so that no later stage on this pool (the rasterizer, the loss, a
     * training run) runs in the renderer's mode. */
    vw_fp_mode fp = vw_fp_denormals_off();
    int tx = task % j->tiles_x, ty = task / j->tiles_x;
    int x0 = tx * VW_RENDER_TILE, y0 = ty * VW_RENDER_TILE;
    int x1 = x0 + VW_RENDER_TILE < j->cam->width ? x0 + VW_RENDER_TILE : j->cam->width;
    int y1 = y0 + VW_RENDER_TILE < j->cam->height ? y0 + VW_RENDER_TILE : j->cam->height;
    counts c = {0, 0, 0, 0};
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            render_pixel(j, x, y, &c);
    j->per_tile[task] = c;
    int d = atomic_fetch_add(&j->done, 1) + 1;
    if (thread == 0 && j->progress) vw_progress_update(j->progress, j->progress_base + d, NULL);
    vw_fp_mode_restore(fp);
}

/* The camera's centre and camera-to-world rotation into j. */
static void camera_frame(job *j, const vw_camera *cam) {
    for (int a = 0; a < 3; a++) {
        j->eye[a] = (float)-(cam->R[a] * cam->t[0] + cam->R[3 + a] * cam->t[1] + cam->R[6 + a] * cam->t[2]);
        for (int b = 0; b < 3; b++)
            j->Rt[3 * a + b] = (float)cam->R[3 * b + a];
    }
}

/* --- hits: what each sample of a pixel grid sees, for fitting colours to photos --- */

typedef struct hits_job {
    const job *j; /* the camera, eye and rotation; rgb and coverage unused */
    int side;
    int *inst;
    float *rad;
} hits_job;

static void hits_row(void *ctx, int y, int thread) {
    (void)thread;
    hits_job *h = ctx;
    const job *j = h->j;
    const vw_camera *cam = j->cam;
    vw_fp_mode fp = vw_fp_denormals_off();
    int n = h->side * h->side;
    counts c = {0, 0, 0, 0};
    for (int x = 0; x < cam->width; x++) {
        size_t base = ((size_t)y * cam->width + x) * n;
        uint32_t pixel_key = hash32(j->s->seed ^ 0x51ed27u) ^ hash32((uint32_t)(y * cam->width + x));
        for (int k = 0; k < n; k++) {
            sample q;
            q.g.s = hash32(pixel_key ^ (uint32_t)k * 0x632be5abu);
            q.sx = ((k % h->side) + 0.5f) / h->side, q.sy = ((k / h->side) + 0.5f) / h->side;
            float dc[3] = {(float)((x + q.sx - cam->cx) / cam->fx), (float)((y + q.sy - cam->cy) / cam->fy), 1}, d[3];
            for (int a = 0; a < 3; a++)
                d[a] = j->Rt[3 * a] * dc[0] + j->Rt[3 * a + 1] * dc[1] + j->Rt[3 * a + 2] * dc[2];
            normalize3(d);
            vw_rt_hit hit;
            vw_rt_intersect_n(j->r->rt, &hit, 1, j->eye, (const float(*)[3])d, 0.0f, INFINITY);
            primary(&q, j->r, j->s, j->eye, d, &hit);
            if (q.inst >= 0 && !j->s->capture) sun_ray(&q, j->r, j->s, &c), ao_rays(&q, j->r, j->s, &c);
            finish(&q, j->s);
            h->inst[base + k] = q.inst;
            memcpy(h->rad + 3 * (base + k), q.col, sizeof q.col);
        }
    }
    vw_fp_mode_restore(fp);
}

vw_status vw_render_hits(int *inst, float *rad, vw_renderer *r, const vw_camera *cam, int side,
                         const vw_render_options *o, vw_pool *pool, vw_error *err) {
    if (cam->width <= 0 || cam->height <= 0 || !(cam->fx > 0) || !(cam->fy > 0) || side < 1 || side > 16)
        return vw_error_set(err, VW_ERR_ARG, NULL, "camera: bad size %dx%d, focal %g %g or grid %d", cam->width,
                            cam->height, cam->fx, cam->fy, side);
    settings s;
    vw_status st = resolve(&s, r, o, err);
    if (st != VW_OK) return st;
    s.unit_gain = 1;
    job j;
    memset(&j, 0, sizeof j);
    j.r = r, j.s = &s, j.cam = cam;
    camera_frame(&j, cam);
    vw_rt_set_view(r->rt, j.eye, (float)fmax(cam->fx, cam->fy), s.lod);
    hits_job h = {&j, side, inst, rad};
    vw_pool_run(pool, cam->height, hits_row, &h);
    return VW_OK;
}

vw_status vw_render_view(uint8_t *rgb, float *coverage, vw_render_stats *stats, vw_renderer *r, const vw_camera *cam,
                         const vw_render_options *o, vw_pool *pool, vw_progress *progress, vw_error *err) {
    if (cam->width <= 0 || cam->height <= 0 || !(cam->fx > 0) || !(cam->fy > 0))
        return vw_error_set(err, VW_ERR_ARG, NULL, "camera: bad size %dx%d or focal %g %g", cam->width, cam->height,
                            cam->fx, cam->fy);
    settings s;
    vw_status st = resolve(&s, r, o, err);
    if (st != VW_OK) return st;
    double t0 = vw_time_now();
    job j;
    memset(&j, 0, sizeof j);
    j.r = r, j.s = &s, j.cam = cam, j.rgb = rgb, j.coverage = coverage;
    j.tiles_x = (cam->width + VW_RENDER_TILE - 1) / VW_RENDER_TILE;
    j.n_tiles = j.tiles_x * ((cam->height + VW_RENDER_TILE - 1) / VW_RENDER_TILE);
    j.per_tile = calloc((size_t)j.n_tiles, sizeof *j.per_tile);
    if (!j.per_tile) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory");
    atomic_init(&j.done, 0);
    j.progress = progress;
    j.progress_base = progress ? progress->done : 0;
    camera_frame(&j, cam);
    vw_rt_set_view(r->rt, j.eye, (float)fmax(cam->fx, cam->fy), s.lod);
    vw_pool_run(pool, j.n_tiles, render_tile, &j);
    if (progress) vw_progress_update(progress, j.progress_base + j.n_tiles, NULL);
    if (stats) {
        memset(stats, 0, sizeof *stats);
        for (int t = 0; t < j.n_tiles; t++) {
            stats->rays_primary += j.per_tile[t].primary;
            stats->rays_shadow += j.per_tile[t].shadow;
            stats->rays_ao += j.per_tile[t].ao;
            stats->pixels_refined += j.per_tile[t].refined;
        }
        stats->seconds = vw_time_now() - t0;
    }
    free(j.per_tile);
    return VW_OK;
}
