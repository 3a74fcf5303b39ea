/* rt.h: the ray-tracing core the renderer uses, behind which embree_scene.c holds EVERY rtc* call
 * (docs/style.md: the Embree 3 -> 4 move touches one file).
 *
 * One prototype scene per vegetable mesh (full and low detail), and one top
 * scene holding all instances as ONE user geometry of instance boxes whose intersect callback
 * transforms the ray into the instance's frame and traces the prototype. Chosen over native
 * RTC_GEOMETRY_TYPE_INSTANCE by the Embree probe (docs/benchmarks.md) at 1M instances: ~123 B and 0.54 s to build
 * per million against ~415 B and 2.0 s, for ~15% slower tracing, which our sampling (render.c)
 * makes the smaller cost. Culling: each prototype has a bounding ellipsoid (centred on its box,
 * proportional to it, grown to hold every vertex); an instance's box is the tighter of its rotated
 * local box and its rotated ellipsoid, and the callback traces the prototype only for rays that
 * cross the ellipsoid, over that chord. A pixel's primary rays go as one packet
 * (vw_rt_intersect_n): the instance BVH is walked once for all of them, and the callback takes
 * packets of any width, lane by lane. Most rays that reach a callback pass beside the vegetable
 * (bench_render: ~5 callbacks a ray, ~1 hit), so this halves the tracing time. Level of detail: an instance whose size
 * on screen (from the camera given to vw_rt_set_view) is under lod_pixels is traced with its low-detail mesh, by every
 * ray, so a surface never shadows its own other version.
 */
#ifndef VW_RT_H
#define VW_RT_H

#include "core/status.h"
#include "world/world.h"

typedef struct vw_rt vw_rt;

typedef struct vw_rt_hit {
    float t;
    int inst;    /* instance index into the world, -1 for a miss */
    int prim;    /* triangle of the mesh traced */
    int low;     /* 1 when the low-detail mesh was traced */
    float u, v;  /* barycentrics: weights of the triangle's second and third vertices */
    float ng[3]; /* geometric normal in the instance's local frame, unnormalised */
} vw_rt_hit;

/* Builds the prototypes and the instance scene for w (w must outlive it). */
vw_status vw_rt_new(vw_rt **out, const vw_world *w, vw_error *err);
void vw_rt_free(vw_rt *rt);

/* Level of detail for the next traces: the camera centre and focal length in pixels;
 * lod_pixels <= 0 traces full detail everywhere. Not to be called while tracing. */
void vw_rt_set_view(vw_rt *rt, const float eye[3], float focal_px, float lod_pixels);

/* Nearest hit along org + t dir, t in (tnear, tfar). Returns 1 on a hit. Thread-safe. */
int vw_rt_intersect(const vw_rt *rt, vw_rt_hit *hit, const float org[3], const float dir[3], float tnear, float tfar);
/* The nearest hits of n (at most VW_RT_PACKET) rays from one origin, t in (tnear, tfar), traced as
 * one Embree packet (a pixel's primary rays: coherent, so the instance BVH is walked once for
 * all). hits[i].inst = -1 for a miss. Thread-safe. */
#define VW_RT_PACKET 16
void vw_rt_intersect_n(const vw_rt *rt, vw_rt_hit *hits, int n, const float org[3], const float (*dir)[3], float tnear,
                       float tfar);
/* 1 when anything lies along org + t dir, t in (tnear, tfar). Thread-safe. */
int vw_rt_occluded(const vw_rt *rt, const float org[3], const float dir[3], float tnear, float tfar);

/* Bytes Embree and the instance tables hold (measured from the allocations we make plus Embree's
 * memory monitor). */
size_t vw_rt_bytes(const vw_rt *rt);

/* The mesh an instance's hit refers to. */
const vw_mesh *vw_rt_hit_mesh(const vw_rt *rt, const vw_rt_hit *hit);

#endif
