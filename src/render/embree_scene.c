/* embree_scene.c: every Embree call of the program (rt.h). */
#include <assert.h>
#include <embree3/rtcore.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <smmintrin.h> /* SSE4.1, in our -march=x86-64-v2 */
#include <sys/mman.h>

#include "render/rt.h"

typedef struct proto {
    RTCScene scene[2]; /* full, low (low == full when the vegetable has no low mesh) */
    const vw_mesh *mesh[2];
    float lo[3], hi[3];  /* local box of both meshes */
    float radius;        /* half the box diagonal: the size used for the level of detail */
    float cen[3], ax[3]; /* bounding ellipsoid of both meshes: centre, semi-axes along the local axes */
} proto;

/* One instance as the intersect callbacks read it, in one cache line: the map from the world to
 * the unit-sphere frame of the instance's bounding ellipsoid as four SSE columns (col[c][r] =
 * S[r][c], col[3] the translation), so x -> S x + t is three multiplies and three adds of four
 * lanes. Lane 3 is 0 in the three matrix columns and holds, in col[3], the prototype with the
 * level-of-detail bit (veggie << 1 | low, set by vw_rt_set_view) as an exact float. */
typedef struct inst_rec {
    _Alignas(16) float col[4][4];
} inst_rec;

static inline uint32_t rec_code(const inst_rec *q) {
    return (uint32_t)q->col[3][3];
}
static inline void rec_set_code(inst_rec *q, uint32_t code) {
    q->col[3][3] = (float)code;
}

struct vw_rt {
    RTCDevice device;
    RTCScene top;
    const vw_world *w;
    proto *protos; /* [catalog n] */
    inst_rec *rec; /* [n], 64-byte aligned */
    float eye[3], focal_px, lod_pixels;
    atomic_llong embree_bytes;
    size_t own_bytes;
};

/* Our context: Embree's first, so the callbacks can find the tracer from the one they are given. */
typedef struct rt_context {
    struct RTCIntersectContext ctx;
    const vw_rt *rt;
} rt_context;

/* fminf / fmaxf are calls into libm (NaN rules) at our -march; the callbacks want one instruction. */
static inline float min_f(float a, float b) {
    return a < b ? a : b;
}
static inline float max_f(float a, float b) {
    return a > b ? a : b;
}

/* An Embree ray from org along dir over [tnear, tfar], visible to every geometry. */
static inline void ray_init(struct RTCRay *r, const float org[3], const float dir[3], float tnear, float tfar) {
    r->org_x = org[0], r->org_y = org[1], r->org_z = org[2];
    r->dir_x = dir[0], r->dir_y = dir[1], r->dir_z = dir[2];
    r->tnear = tnear, r->tfar = tfar;
    r->mask = 0xFFFFFFFFu, r->flags = 0, r->time = 0, r->id = 0;
}

/* The same ray with no hit yet. */
static inline void ray_hit_init(struct RTCRayHit *rh, const float org[3], const float dir[3], float tnear, float tfar) {
    ray_init(&rh->ray, org, dir, tnear, tfar);
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

static bool memory_monitor(void *user, ssize_t bytes, bool post) {
    (void)post;
    atomic_fetch_add((atomic_llong *)user, (long long)bytes);
    return true;
}

static RTCScene mesh_scene(RTCDevice dev, const vw_mesh *m) {
    RTCScene s = rtcNewScene(dev);
    RTCGeometry geo = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    /* Embree reads vertices as 16-byte loads: the last vertex needs 4 bytes of padding after it,
     * which a shared buffer of our own (positions are packed xyz) cannot promise; copy instead. */
    float *v = rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                       (size_t)m->n_vertices);
    unsigned *t = rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                          (size_t)m->n_triangles);
    if (!v || !t) {
        rtcReleaseGeometry(geo);
        rtcReleaseScene(s);
        return NULL;
    }
    memcpy(v, m->positions, (size_t)m->n_vertices * 3 * sizeof(float));
    memcpy(t, m->indices, (size_t)m->n_triangles * 3 * sizeof(unsigned));
    rtcSetGeometryBuildQuality(geo, RTC_BUILD_QUALITY_HIGH); /* tiny meshes traced millions of times */
    rtcCommitGeometry(geo);
    rtcAttachGeometry(s, geo);
    rtcReleaseGeometry(geo);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    rtcCommitScene(s);
    return s;
}

static int use_low(const vw_rt *rt, const vw_instance *in, const proto *p) {
    if (rt->lod_pixels <= 0 || p->scene[1] == p->scene[0]) return 0;
    float dx = in->pos[0] - rt->eye[0], dy = in->pos[1] - rt->eye[1], dz = in->pos[2] - rt->eye[2];
    float s = fmaxf(in->scale[0], fmaxf(in->scale[1], in->scale[2])) * p->radius;
    float size = 2 * s * rt->focal_px;
    return size * size < rt->lod_pixels * rt->lod_pixels * (dx * dx + dy * dy + dz * dz);
}

static void inst_bounds(const struct RTCBoundsFunctionArguments *args) {
    const vw_rt *rt = args->geometryUserPtr;
    const vw_instance *in = &rt->w->inst[args->primID];
    const proto *p = &rt->protos[in->veggie];
    float lo[3], hi[3];
    /* Two boxes that both hold the mesh: the world box of the rotated local box, and that of the
     * rotated bounding ellipsoid (tight for round vegetables in oblique poses, where the first is up
     * to sqrt 3 too wide an axis); their intersection holds it too. Fewer rays reach the callbacks. */
    for (int r = 0; r < 3; r++) {
        float cbox = in->pos[r], hbox = 0, cell = in->pos[r], hell = 0;
        for (int c = 0; c < 3; c++) {
            float m = in->rot[3 * r + c] * in->scale[c];
            cbox += m * 0.5f * (p->lo[c] + p->hi[c]);
            hbox += fabsf(m) * 0.5f * (p->hi[c] - p->lo[c]);
            cell += m * p->cen[c];
            hell += (m * p->ax[c]) * (m * p->ax[c]);
        }
        hell = sqrtf(hell);
        lo[r] = max_f(cbox - hbox, cell - hell), hi[r] = min_f(cbox + hbox, cell + hell);
    }
    struct RTCBounds *b = args->bounds_o;
    b->lower_x = lo[0], b->lower_y = lo[1], b->lower_z = lo[2];
    b->upper_x = hi[0], b->upper_y = hi[1], b->upper_z = hi[2];
}

/* The ray in the instance's bounding-ellipsoid frame, where the ellipsoid is the unit sphere.
 * Returns 0 when it misses the sphere within (*t0, *t1); else narrows (*t0, *t1) to the chord
 * and sets the ray in the prototype's local frame. An affine map keeps the ray parameter. */
static int ellipsoid_clip(float o[3], float d[3], float *t0, float *t1, const inst_rec *q, const proto *p,
                          const float org[3], const float dir[3]) {
    __m128 c0 = _mm_load_ps(q->col[0]), c1 = _mm_load_ps(q->col[1]), c2 = _mm_load_ps(q->col[2]);
    __m128 so = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_set1_ps(org[0])), _mm_mul_ps(c1, _mm_set1_ps(org[1]))),
                           _mm_add_ps(_mm_mul_ps(c2, _mm_set1_ps(org[2])), _mm_load_ps(q->col[3])));
    __m128 sd = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_set1_ps(dir[0])), _mm_mul_ps(c1, _mm_set1_ps(dir[1]))),
                           _mm_mul_ps(c2, _mm_set1_ps(dir[2])));
    float a = _mm_cvtss_f32(_mm_dp_ps(sd, sd, 0x71));
    if (!(a > 0)) return 0;
    /* The closest point of the line to the centre, then half the chord: no cancellation of large
     * squares for rays from far away (b^2 - ac would lose it). */
    float tc = -_mm_cvtss_f32(_mm_dp_ps(so, sd, 0x71)) / a;
    __m128 l = _mm_add_ps(so, _mm_mul_ps(_mm_set1_ps(tc), sd));
    float h2 = 1.0f - _mm_cvtss_f32(_mm_dp_ps(l, l, 0x71));
    if (!(h2 >= 0)) return 0;
    float half = sqrtf(h2 / a), lo = max_f(*t0, tc - half), hi = min_f(*t1, tc + half);
    if (!(lo <= hi)) return 0;
    *t0 = lo, *t1 = hi;
    float sov[4], sdv[4];
    _mm_storeu_ps(sov, so), _mm_storeu_ps(sdv, sd);
    for (int r = 0; r < 3; r++)
        o[r] = p->cen[r] + p->ax[r] * sov[r], d[r] = p->ax[r] * sdv[r];
    return 1;
}

/* Packets of any width N arrive in Embree's SOA layout: field k of lane i at float k * N + i (ray:
 * org xyz, tnear, dir xyz, time, tfar, mask, id, flags; then the hit: Ng xyz, u, v, primID,
 * geomID, instID[0]). N = 1 is struct RTCRayHit itself. */
enum { R_OX, R_OY, R_OZ, R_TNEAR, R_DX, R_DY, R_DZ, R_TIME, R_TFAR, R_MASK, R_ID, R_FLAGS, R_FIELDS };
enum { H_NGX, H_NGY, H_NGZ, H_U, H_V, H_PRIM, H_GEOM, H_INST };

static void inst_intersect(const struct RTCIntersectFunctionNArguments *args) {
    const vw_rt *rt = ((const rt_context *)args->context)->rt;
    const unsigned N = args->N;
    float *ray = (float *)args->rayhit, *hit = ray + R_FIELDS * N;
    unsigned *rayu = (unsigned *)ray, *hitu = (unsigned *)hit;
    const inst_rec *q = &rt->rec[args->primID];
    uint32_t code = rec_code(q);
    const proto *p = &rt->protos[code >> 1];
    int low = (int)(code & 1);
    for (unsigned i = 0; i < N; i++) {
        if (!args->valid[i]) continue;
        float o[3], d[3], org[3] = {ray[R_OX * N + i], ray[R_OY * N + i], ray[R_OZ * N + i]};
        float dir[3] = {ray[R_DX * N + i], ray[R_DY * N + i], ray[R_DZ * N + i]};
        float t0 = ray[R_TNEAR * N + i], t1 = ray[R_TFAR * N + i];
        if (!ellipsoid_clip(o, d, &t0, &t1, q, p, org, dir)) continue;
        struct RTCRayHit loc;
        ray_hit_init(&loc, o, d, t0, t1);
        struct RTCIntersectContext inner;
        rtcInitIntersectContext(&inner);
        rtcIntersect1(p->scene[low], &inner, &loc);
        if (loc.hit.geomID == RTC_INVALID_GEOMETRY_ID || !(loc.ray.tfar < ray[R_TFAR * N + i])) continue;
        ray[R_TFAR * N + i] = loc.ray.tfar;
        hit[H_U * N + i] = loc.hit.u, hit[H_V * N + i] = loc.hit.v;
        hit[H_NGX * N + i] = loc.hit.Ng_x, hit[H_NGY * N + i] = loc.hit.Ng_y, hit[H_NGZ * N + i] = loc.hit.Ng_z;
        hitu[H_PRIM * N + i] = loc.hit.primID;
        hitu[H_GEOM * N + i] = args->geomID;
        hitu[H_INST * N + i] = args->primID; /* the instance */
        rayu[R_ID * N + i] = (unsigned)low;  /* which mesh was traced, for shading */
    }
}

static void inst_occluded(const struct RTCOccludedFunctionNArguments *args) {
    assert(args->N == 1);
    if (!args->valid[0]) return;
    const vw_rt *rt = ((const rt_context *)args->context)->rt;
    struct RTCRay *ray = (struct RTCRay *)args->ray;
    const inst_rec *q = &rt->rec[args->primID];
    uint32_t code = rec_code(q);
    const proto *p = &rt->protos[code >> 1];
    int low = (int)(code & 1);
    float o[3], d[3], org[3] = {ray->org_x, ray->org_y, ray->org_z}, dir[3] = {ray->dir_x, ray->dir_y, ray->dir_z};
    float t0 = ray->tnear, t1 = ray->tfar;
    if (!ellipsoid_clip(o, d, &t0, &t1, q, p, org, dir)) return;
    struct RTCRay loc;
    ray_init(&loc, o, d, t0, t1);
    struct RTCIntersectContext inner;
    rtcInitIntersectContext(&inner);
    rtcOccluded1(p->scene[low], &inner, &loc);
    if (loc.tfar < 0) ray->tfar = -INFINITY; /* Embree's "occluded" mark */
}

static void local_box(float lo[3], float hi[3], const vw_mesh *m) {
    for (int v = 0; v < m->n_vertices; v++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fminf(lo[a], m->positions[3 * v + a]);
            hi[a] = fmaxf(hi[a], m->positions[3 * v + a]);
        }
}

/* Squared largest of |v - cen| / ax over the mesh's vertices: the mesh lies in the ellipsoid
 * scaled by its root. */
static float ellipsoid_reach2(const vw_mesh *m, const float cen[3], const float ax[3]) {
    float f2 = 0;
    for (int v = 0; v < m->n_vertices; v++) {
        float s = 0;
        for (int a = 0; a < 3; a++) {
            float x = (m->positions[3 * v + a] - cen[a]) / ax[a];
            s += x * x;
        }
        f2 = fmaxf(f2, s);
    }
    return f2;
}

/* The centred ellipsoid along the local axes, proportional to the box (a flat axis floored at a
 * thousandth of the largest), grown to hold every vertex of both meshes, then by
 * VW_ELLIPSOID_MARGIN: so float rounding in the clip never cuts a true hit. */
#define VW_ELLIPSOID_MARGIN 1.001f
static void bounding_ellipsoid(proto *p) {
    float hmax = 0;
    for (int a = 0; a < 3; a++) {
        p->cen[a] = 0.5f * (p->lo[a] + p->hi[a]);
        p->ax[a] = 0.5f * (p->hi[a] - p->lo[a]);
        hmax = fmaxf(hmax, p->ax[a]);
    }
    for (int a = 0; a < 3; a++)
        p->ax[a] = fmaxf(p->ax[a], 1e-3f * hmax);
    float f2 = fmaxf(ellipsoid_reach2(p->mesh[0], p->cen, p->ax), ellipsoid_reach2(p->mesh[1], p->cen, p->ax));
    float f = sqrtf(f2) * VW_ELLIPSOID_MARGIN;
    for (int a = 0; a < 3; a++)
        p->ax[a] *= f;
}

/* The callbacks' record of instance i: world -> unit sphere = diag(1/ax) (M^-1 x - cen) with
 * M = rot * diag(scale), M^-1 = diag(1/scale) rot^T. */
static int make_record(inst_rec *q, const vw_instance *in, const proto *p, int veggie) {
    for (int c = 0; c < 3; c++)
        if (!(in->scale[c] > 0) || !isfinite(in->scale[c])) return -1;
    float inv[12];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            inv[3 * r + c] = in->rot[3 * c + r] / in->scale[r];
    for (int r = 0; r < 3; r++)
        inv[9 + r] = -(inv[3 * r] * in->pos[0] + inv[3 * r + 1] * in->pos[1] + inv[3 * r + 2] * in->pos[2]);
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++)
            q->col[c][r] = inv[3 * r + c] / p->ax[r];
        q->col[3][r] = (inv[9 + r] - p->cen[r]) / p->ax[r];
    }
    q->col[0][3] = q->col[1][3] = q->col[2][3] = 0;
    rec_set_code(q, (uint32_t)veggie << 1);
    return 0;
}

/* The instance records: 64 MB at 1M instances, first touched while they are filled. In 2 MiB
 * transparent huge pages (madvise; this kernel's THP mode) that is 32 page faults instead of 16k,
 * which cost ~0.2 CPU s at 1M in this VM (bench_render's build). */
#define VW_HUGE_PAGE ((size_t)2 << 20)
static inst_rec *records_alloc(size_t n) {
    size_t bytes = (n > 0 ? n : 1) * sizeof(inst_rec);
    if (bytes < 2 * VW_HUGE_PAGE) return aligned_alloc(64, (bytes + 63) / 64 * 64);
    bytes = (bytes + VW_HUGE_PAGE - 1) / VW_HUGE_PAGE * VW_HUGE_PAGE;
    inst_rec *r = aligned_alloc(VW_HUGE_PAGE, bytes);
    if (r) (void)madvise(r, bytes, MADV_HUGEPAGE); /* a hint: without it, 4k pages */
    return r;
}

/* Vegetable v's prototype: its meshes' Embree scenes (the low-detail one, when there is one, for
 * far hits), their joint box, radius and bounding ellipsoid. */
static vw_status build_proto(proto *p, RTCDevice device, const vw_vegetable *veg, int v, vw_error *err) {
    if (veg->mesh.n_triangles <= 0)
        return vw_error_set(err, VW_ERR_VALUE, veg->name, "vegetable %d has an empty mesh", v);
    for (int a = 0; a < 3; a++)
        p->lo[a] = INFINITY, p->hi[a] = -INFINITY;
    p->mesh[0] = &veg->mesh;
    p->scene[0] = mesh_scene(device, &veg->mesh);
    local_box(p->lo, p->hi, &veg->mesh);
    if (veg->mesh_low.n_triangles > 0) {
        p->mesh[1] = &veg->mesh_low;
        p->scene[1] = mesh_scene(device, &veg->mesh_low);
        local_box(p->lo, p->hi, &veg->mesh_low);
    } else {
        p->mesh[1] = p->mesh[0];
        p->scene[1] = p->scene[0];
    }
    float dx = p->hi[0] - p->lo[0], dy = p->hi[1] - p->lo[1], dz = p->hi[2] - p->lo[2];
    p->radius = 0.5f * sqrtf(dx * dx + dy * dy + dz * dz);
    bounding_ellipsoid(p);
    if (!p->scene[0] || !p->scene[1])
        return vw_error_set(err, VW_ERR_NOMEM, veg->name, "Embree: cannot build the prototype (error %d)",
                            (int)rtcGetDeviceError(device));
    return VW_OK;
}

/* A prototype for each vegetable some instance uses (the others stay empty). */
static vw_status build_protos(vw_rt *rt, vw_error *err) {
    const vw_world *w = rt->w;
    int nv = w->catalog->n;
    char *used = calloc((size_t)(nv > 0 ? nv : 1), 1);
    if (!used) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory");
    for (int i = 0; i < w->n; i++)
        used[w->inst[i].veggie] = 1;
    vw_status s = VW_OK;
    for (int v = 0; v < nv && s == VW_OK; v++)
        if (used[v]) s = build_proto(&rt->protos[v], rt->device, &w->catalog->items[v], v, err);
    free(used);
    return s;
}

static vw_status build_records(vw_rt *rt, vw_error *err) {
    const vw_world *w = rt->w;
    for (int i = 0; i < w->n; i++) {
        const vw_instance *in = &w->inst[i];
        if (make_record(&rt->rec[i], in, &rt->protos[in->veggie], in->veggie) != 0)
            return vw_error_set(err, VW_ERR_VALUE, NULL, "instance %d: scale %g %g %g is not positive and finite", i,
                                in->scale[0], in->scale[1], in->scale[2]);
    }
    return VW_OK;
}

/* The top-level scene: one user geometry whose primitives are the instances. */
static vw_status build_top(vw_rt *rt, vw_error *err) {
    const vw_world *w = rt->w;
    rt->top = rtcNewScene(rt->device);
    /* docs/benchmarks.md (Embree): a compact top-level scene saves 10-20 B an instance at no cost. */
    rtcSetSceneFlags(rt->top, RTC_SCENE_FLAG_COMPACT);
    rtcSetSceneBuildQuality(rt->top, RTC_BUILD_QUALITY_MEDIUM);
    if (w->n > 0) {
        RTCGeometry geo = rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryUserPrimitiveCount(geo, (unsigned)w->n);
        rtcSetGeometryUserData(geo, rt);
        rtcSetGeometryBoundsFunction(geo, inst_bounds, rt);
        rtcSetGeometryIntersectFunction(geo, inst_intersect);
        rtcSetGeometryOccludedFunction(geo, inst_occluded);
        rtcCommitGeometry(geo);
        rtcAttachGeometry(rt->top, geo);
        rtcReleaseGeometry(geo);
    }
    rtcCommitScene(rt->top);
    enum RTCError e = rtcGetDeviceError(rt->device);
    if (e != RTC_ERROR_NONE)
        return vw_error_set(err, e == RTC_ERROR_OUT_OF_MEMORY ? VW_ERR_NOMEM : VW_ERR_UNSUPPORTED, NULL,
                            "Embree: building the instance scene failed (error %d)", (int)e);
    return VW_OK;
}

vw_status vw_rt_new(vw_rt **out, const vw_world *w, vw_error *err) {
    *out = NULL;
    vw_rt *rt = calloc(1, sizeof *rt);
    if (!rt) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the ray tracer");
    rt->w = w;
    atomic_init(&rt->embree_bytes, 0);
    /* The instance boxes in an 8-wide BVH (Embree 3 picks BVH4 for user geometry): 3-5% less render
     * CPU at 1k-100k instances on this AVX-512 machine (bench_render), ~7 B more an instance.
     * Embree has BVH8 kernels only from AVX on: elsewhere its default. */
    rt->device = rtcNewDevice(__builtin_cpu_supports("avx") ? "verbose=0,object_accel=bvh8.object" : "verbose=0");
    if (!rt->device) {
        free(rt);
        return vw_error_set(err, VW_ERR_UNSUPPORTED, NULL, "Embree: cannot create a device (error %d)",
                            (int)rtcGetDeviceError(NULL));
    }
    rtcSetDeviceMemoryMonitorFunction(rt->device, memory_monitor, &rt->embree_bytes);
    int nv = w->catalog->n;
    vw_status s = VW_OK;
    if (nv > (1 << 22)) /* the record keeps veggie << 1 | low as an exact float */
        s = vw_error_set(err, VW_ERR_VALUE, NULL, "catalog of %d vegetables: at most %d", nv, 1 << 22);
    if (s == VW_OK) {
        rt->protos = calloc((size_t)(nv > 0 ? nv : 1), sizeof *rt->protos);
        rt->rec = records_alloc((size_t)w->n);
        if (!rt->protos || !rt->rec) s = vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d instances", w->n);
        rt->own_bytes = (size_t)nv * sizeof *rt->protos + (size_t)w->n * sizeof *rt->rec;
    }
    if (s == VW_OK) s = build_protos(rt, err);
    if (s == VW_OK) s = build_records(rt, err);
    if (s == VW_OK) s = build_top(rt, err);
    if (s != VW_OK) {
        vw_rt_free(rt);
        return s;
    }
    *out = rt;
    return VW_OK;
}

void vw_rt_free(vw_rt *rt) {
    if (!rt) return;
    if (rt->top) rtcReleaseScene(rt->top);
    if (rt->protos)
        for (int v = 0; v < rt->w->catalog->n; v++) {
            proto *p = &rt->protos[v];
            if (p->scene[1] && p->scene[1] != p->scene[0]) rtcReleaseScene(p->scene[1]);
            if (p->scene[0]) rtcReleaseScene(p->scene[0]);
        }
    free(rt->protos);
    free(rt->rec);
    if (rt->device) rtcReleaseDevice(rt->device);
    free(rt);
}

void vw_rt_set_view(vw_rt *rt, const float eye[3], float focal_px, float lod_pixels) {
    memcpy(rt->eye, eye, sizeof rt->eye);
    rt->focal_px = focal_px;
    rt->lod_pixels = lod_pixels;
    /* The level of detail of every instance for this view, once, instead of in every callback. */
    for (int i = 0; i < rt->w->n; i++) {
        const vw_instance *in = &rt->w->inst[i];
        rec_set_code(&rt->rec[i], (uint32_t)in->veggie << 1 | (uint32_t)use_low(rt, in, &rt->protos[in->veggie]));
    }
}

int vw_rt_intersect(const vw_rt *rt, vw_rt_hit *hit, const float org[3], const float dir[3], float tnear, float tfar) {
    struct RTCRayHit rh;
    ray_hit_init(&rh, org, dir, tnear, tfar);
    rt_context c;
    rtcInitIntersectContext(&c.ctx);
    c.rt = rt;
    rtcIntersect1(rt->top, &c.ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        hit->inst = -1;
        return 0;
    }
    hit->t = rh.ray.tfar;
    hit->inst = (int)rh.hit.instID[0];
    hit->prim = (int)rh.hit.primID;
    hit->low = (int)rh.ray.id;
    hit->u = rh.hit.u, hit->v = rh.hit.v;
    hit->ng[0] = rh.hit.Ng_x, hit->ng[1] = rh.hit.Ng_y, hit->ng[2] = rh.hit.Ng_z;
    return 1;
}

void vw_rt_intersect_n(const vw_rt *rt, vw_rt_hit *hits, int n, const float org[3], const float (*dir)[3], float tnear,
                       float tfar) {
    if (n <= 0) return;
    if (n == 1) {
        vw_rt_intersect(rt, hits, org, dir[0], tnear, tfar);
        return;
    }
    unsigned N = n <= 4 ? 4 : n <= 8 ? 8 : 16;
    _Alignas(64) float buf[(R_FIELDS + H_INST + 1) * 16];
    _Alignas(64) int valid[16];
    float *ray = buf, *hit = buf + R_FIELDS * N;
    unsigned *rayu = (unsigned *)ray, *hitu = (unsigned *)hit;
    for (unsigned i = 0; i < N; i++) {
        int k = (int)i < n ? (int)i : n - 1; /* idle lanes repeat the last ray, marked invalid */
        valid[i] = (int)i < n ? -1 : 0;
        ray[R_OX * N + i] = org[0], ray[R_OY * N + i] = org[1], ray[R_OZ * N + i] = org[2];
        ray[R_DX * N + i] = dir[k][0], ray[R_DY * N + i] = dir[k][1], ray[R_DZ * N + i] = dir[k][2];
        ray[R_TNEAR * N + i] = tnear, ray[R_TFAR * N + i] = tfar, ray[R_TIME * N + i] = 0;
        rayu[R_MASK * N + i] = 0xFFFFFFFFu, rayu[R_ID * N + i] = 0, rayu[R_FLAGS * N + i] = 0;
        hitu[H_GEOM * N + i] = RTC_INVALID_GEOMETRY_ID, hitu[H_INST * N + i] = RTC_INVALID_GEOMETRY_ID;
    }
    rt_context c;
    rtcInitIntersectContext(&c.ctx);
    c.rt = rt;
    if (N == 4)
        rtcIntersect4(valid, rt->top, &c.ctx, (struct RTCRayHit4 *)buf);
    else if (N == 8)
        rtcIntersect8(valid, rt->top, &c.ctx, (struct RTCRayHit8 *)buf);
    else
        rtcIntersect16(valid, rt->top, &c.ctx, (struct RTCRayHit16 *)buf);
    for (int i = 0; i < n; i++) {
        vw_rt_hit *h = &hits[i];
        if (hitu[H_GEOM * N + i] == RTC_INVALID_GEOMETRY_ID) {
            h->inst = -1;
            continue;
        }
        h->t = ray[R_TFAR * N + i];
        h->inst = (int)hitu[H_INST * N + i];
        h->prim = (int)hitu[H_PRIM * N + i];
        h->low = (int)rayu[R_ID * N + i];
        h->u = hit[H_U * N + i], h->v = hit[H_V * N + i];
        h->ng[0] = hit[H_NGX * N + i], h->ng[1] = hit[H_NGY * N + i], h->ng[2] = hit[H_NGZ * N + i];
    }
}

int vw_rt_occluded(const vw_rt *rt, const float org[3], const float dir[3], float tnear, float tfar) {
    struct RTCRay r;
    ray_init(&r, org, dir, tnear, tfar);
    rt_context c;
    rtcInitIntersectContext(&c.ctx);
    c.rt = rt;
    rtcOccluded1(rt->top, &c.ctx, &r);
    return r.tfar < 0;
}

size_t vw_rt_bytes(const vw_rt *rt) {
    long long e = atomic_load(&((vw_rt *)rt)->embree_bytes);
    return rt->own_bytes + (size_t)(e > 0 ? e : 0);
}

const vw_mesh *vw_rt_hit_mesh(const vw_rt *rt, const vw_rt_hit *hit) {
    return rt->protos[rt->w->inst[hit->inst].veggie].mesh[hit->low ? 1 : 0];
}
