/* test_rt.c: the instance tracer (render/rt.h) against brute force: every ray against every
 * triangle of every instance, in the instance's frame. The tracer culls with bounding ellipsoids
 * (tight world boxes, a ray-ellipsoid test before a prototype is traced); a cull that cut a true
 * hit would show here as a miss or a farther hit; packets must give what single rays give. Meshes: a box (corners far
 * outside its box's inscribed ellipsoid), an icosphere, and a flat off-centre quad (a zero-thickness axis). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/progress.h"
#include "render/rt.h"
#include "test_meshes.h"
#include "vw_test.h"
#include "world/world.h"

#define N_INST 200
#define N_RAYS 4000

static unsigned lcg(unsigned *s) {
    return *s = *s * 1664525u + 1013904223u;
}
static float u01(unsigned *s) {
    return (lcg(s) >> 8) / 16777216.0f;
}

static int quad_mesh(vw_mesh *m) {
    if (tm_mesh_alloc(m, 4, 2)) return -1;
    static const float p[4][3] = {{0.2f, -0.3f, 0}, {1.4f, -0.3f, 0}, {1.4f, 0.5f, 0}, {0.2f, 0.5f, 0}};
    memcpy(m->positions, p, sizeof p);
    for (int v = 0; v < 4; v++)
        m->normals[3 * v + 2] = 1;
    static const uint32_t t[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m->indices, t, sizeof t);
    return 0;
}

static int make_catalog(vw_catalog *c) {
    c->n = 3;
    c->items = calloc(3, sizeof *c->items);
    if (!c->items) return -1;
    if (tm_box(&c->items[0].mesh, 2.0f, 1.0f, 0.5f) || tm_icosphere(&c->items[1].mesh, 2, 200, 100, 50) ||
        quad_mesh(&c->items[2].mesh))
        return -1;
    for (int i = 0; i < 3; i++)
        tm_fill_extents(&c->items[i]);
    return 0;
}

/* Moller-Trumbore, double precision, both sides. */
static int tri_hit(double *t, const double o[3], const double d[3], const float *a, const float *b, const float *c) {
    double e1[3], e2[3], p[3], s[3], q[3];
    for (int k = 0; k < 3; k++)
        e1[k] = b[k] - a[k], e2[k] = c[k] - a[k], s[k] = o[k] - a[k];
    p[0] = d[1] * e2[2] - d[2] * e2[1], p[1] = d[2] * e2[0] - d[0] * e2[2], p[2] = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (fabs(det) < 1e-18) return 0;
    double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
    if (u < 0 || u > 1) return 0;
    q[0] = s[1] * e1[2] - s[2] * e1[1], q[1] = s[2] * e1[0] - s[0] * e1[2], q[2] = s[0] * e1[1] - s[1] * e1[0];
    double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    if (v < 0 || u + v > 1) return 0;
    *t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    return 1;
}

/* The nearest hit in (tnear, tfar) over all instances; *inst = -1 for none. */
static double brute(int *inst, const vw_world *w, const float org[3], const float dir[3], double tnear, double tfar) {
    double best = tfar;
    *inst = -1;
    for (int i = 0; i < w->n; i++) {
        const vw_instance *in = &w->inst[i];
        const vw_mesh *m = &w->catalog->items[in->veggie].mesh;
        double o[3], d[3]; /* local = diag(1/scale) rot^T (x - pos) */
        for (int r = 0; r < 3; r++) {
            o[r] = d[r] = 0;
            for (int k = 0; k < 3; k++) {
                o[r] += in->rot[3 * k + r] * ((double)org[k] - in->pos[k]);
                d[r] += in->rot[3 * k + r] * (double)dir[k];
            }
            o[r] /= in->scale[r], d[r] /= in->scale[r];
        }
        for (int f = 0; f < m->n_triangles; f++) {
            const uint32_t *t = m->indices + 3 * f;
            double th;
            if (tri_hit(&th, o, d, m->positions + 3 * t[0], m->positions + 3 * t[1], m->positions + 3 * t[2]) &&
                th > tnear && th < best)
                best = th, *inst = i;
        }
    }
    return best;
}

static void test_against_brute_force(void) {
    vw_catalog c;
    VW_REQUIRE(make_catalog(&c) == 0);
    vw_instance inst[N_INST];
    unsigned s = 2024u;
    for (int i = 0; i < N_INST; i++) {
        vw_instance *in = &inst[i];
        memset(in, 0, sizeof *in);
        float q[4] = {u01(&s) - 0.5f, u01(&s) - 0.5f, u01(&s) - 0.5f, u01(&s) - 0.5f}, sig[3];
        for (int a = 0; a < 3; a++)
            in->pos[a] = u01(&s) - 0.5f, sig[a] = 0.02f + 0.05f * u01(&s);
        in->veggie = i % 3;
        /* The flat quad is placed as if it were 0.8 thick (a zero extent has no scale to fit). */
        const float quad_ext[3] = {1.2f, 0.8f, 0.8f}, *ext = in->veggie == 2 ? quad_ext : c.items[in->veggie].extents;
        vw_instance_place(in->rot, in->scale, NULL, q, sig, ext, i % 6, 1.5f, i % 2 ? VW_SCALE_AXIS : VW_SCALE_UNIFORM);
    }
    vw_world w;
    memset(&w, 0, sizeof w);
    w.catalog = &c, w.inst = inst, w.n = N_INST;
    vw_world_update_bounds(&w);
    vw_rt *rt;
    vw_error err;
    VW_REQUIRE_OK(vw_rt_new(&rt, &w, &err), &err);
    float eye[3] = {0, 0, 3};
    vw_rt_set_view(rt, eye, 500, 0); /* full detail everywhere, as the brute force traces */
    int hits = 0, agree = 0, occl_agree = 0, n_occl = 0;
    double worst_t = 0;
    for (int k = 0; k < N_RAYS; k++) {
        float org[3], dir[3], target[3];
        /* Half from outside (cameras), half from inside the cloud (shadow and AO rays). */
        for (int a = 0; a < 3; a++)
            target[a] = 1.2f * (u01(&s) - 0.5f);
        if (k % 2) {
            for (int a = 0; a < 3; a++)
                org[a] = 1.2f * (u01(&s) - 0.5f);
        } else {
            float z = 2 * u01(&s) - 1, ph = 6.2831853f * u01(&s), r = sqrtf(1 - z * z);
            org[0] = 3 * r * cosf(ph), org[1] = 3 * r * sinf(ph), org[2] = 3 * z;
        }
        float n = 0;
        for (int a = 0; a < 3; a++)
            dir[a] = target[a] - org[a], n += dir[a] * dir[a];
        n = sqrtf(n);
        if (!(n > 1e-3f)) continue;
        for (int a = 0; a < 3; a++)
            dir[a] /= n;
        int ib;
        double tb = brute(&ib, &w, org, dir, 1e-4, INFINITY);
        vw_rt_hit h;
        int got = vw_rt_intersect(rt, &h, org, dir, 1e-4f, INFINITY);
        hits += ib >= 0;
        if (got == (ib >= 0) && (!got || (h.inst == ib && fabs(h.t - tb) <= 1e-4 * (1 + tb)))) agree++;
        if (got && ib >= 0) worst_t = fmax(worst_t, fabs(h.t - tb) / (1 + tb));
        /* Any hit within a finite reach (AO rays). */
        float reach = 0.3f;
        int ob;
        brute(&ob, &w, org, dir, 1e-4, reach);
        n_occl++;
        occl_agree += vw_rt_occluded(rt, org, dir, 1e-4f, reach) == (ob >= 0);
    }
    int n = N_RAYS;
    printf("rays %d: %d hit; nearest hit agrees on %d (worst t error %.2g), occlusion on %d of %d\n", n, hits, agree,
           worst_t, occl_agree, n_occl);
    VW_CHECK(hits > n / 4 && hits < n);
    /* Rays through a shared edge may go either way in float against double: a few in a thousand. */
    VW_CHECK(agree >= n - n / 1000);
    VW_CHECK(occl_agree >= n_occl - n_occl / 1000);
    /* Packets (a pixel's primary rays: one origin, 1 to 16 rays, so widths 4, 8 and 16 with idle
     * lanes): every ray as the single-ray trace, which matches brute force above. */
    int n_packet_rays = 0, packet_agree = 0;
    for (int k = 0; k < 300; k++) {
        int n_rays = 1 + k % VW_RT_PACKET;
        float org[3], dirs[VW_RT_PACKET][3];
        float z = 2 * u01(&s) - 1, ph = 6.2831853f * u01(&s), rr = sqrtf(1 - z * z);
        org[0] = 3 * rr * cosf(ph), org[1] = 3 * rr * sinf(ph), org[2] = 3 * z;
        for (int i = 0; i < n_rays; i++) {
            float len = 0;
            for (int a = 0; a < 3; a++)
                dirs[i][a] = 0.8f * (u01(&s) - 0.5f) - org[a], len += dirs[i][a] * dirs[i][a];
            for (int a = 0; a < 3; a++)
                dirs[i][a] /= sqrtf(len);
        }
        vw_rt_hit ph_hits[VW_RT_PACKET];
        vw_rt_intersect_n(rt, ph_hits, n_rays, org, (const float(*)[3])dirs, 1e-4f, INFINITY);
        for (int i = 0; i < n_rays; i++) {
            vw_rt_hit h1;
            int got = vw_rt_intersect(rt, &h1, org, dirs[i], 1e-4f, INFINITY);
            n_packet_rays++;
            packet_agree += got ? ph_hits[i].inst == h1.inst && ph_hits[i].prim == h1.prim &&
                                      fabsf(ph_hits[i].t - h1.t) <= 1e-5f * (1 + h1.t)
                                : ph_hits[i].inst == -1;
        }
    }
    printf("packets: %d of %d rays as the single-ray trace\n", packet_agree, n_packet_rays);
    VW_CHECK_INT(packet_agree, n_packet_rays);
    vw_rt_free(rt);
    tm_catalog_free(&c);
}

int main(void) {
    (void)tm_catalog; /* the shared two-vegetable catalog: this test builds its own */
    vw_log_set(NULL, NULL);
    VW_RUN(test_against_brute_force);
    return vw_test_finish();
}
