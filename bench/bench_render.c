/* bench_render.c: the Veggie World ray tracer on N instances of 6 base meshes (32 to 256 triangles,
 * random poses in a unit cube), 512x512, 16 samples per pixel: world + BVH build time, render time,
 * rays, and the process's peak memory, one child process per size (so each peak is its own).
 * "process CPU s" is everything a size costs in its child (world generation, build, render, PNG),
 * the fair figure against Blender's whole run; "refined %" the pixels that took all samples.
 * The scene is the one of the Blender measurement (docs/benchmarks.md), which Blender 3.4 Cycles (Geometry Nodes)
 * renders in 19-29 s at 1M and 12 s at 100k on this 2-core machine.
 *
 *   bench_render [--sizes 1000,10000,100000,1000000] [--spp 16] [--res 512] [--threads 0]
 *                [--full] (also every pixel at all samples) [--turntable FRAMES] (1080p frames of 1M)
 *                [--shadow-rays N] [--ao-rays N] (decoupled shading budgets, render.h)
 *                [--export DIR] (writes DIR/<N>/instances.ply, prototypes/, build_scene.py for
 *                bench/bench_blender.sh to render the same worlds in Blender)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "core/progress.h"
#include "export/export.h"
#include "render/orbit.h"
#include "render/render.h"
#include "report/frames_out.h"
#include "world/world.h"

#define BENCH_MESHES 6
#define BENCH_AZIMUTH -60.0f /* src/export/blender_script.c: the camera at azimuth -60 degrees */

/* A UV ellipsoid with `slices` around and `stacks` bands: 2 * slices * (stacks - 1) triangles. */
static int uv_mesh(vw_mesh *m, int slices, int stacks, const float radii[3], const uint8_t rgb[3]) {
    int nv = slices * (stacks - 1) + 2, nt = 2 * slices * (stacks - 1);
    m->n_vertices = nv, m->n_triangles = nt;
    m->positions = malloc((size_t)nv * 12), m->normals = malloc((size_t)nv * 12), m->colors = malloc((size_t)nv * 3);
    m->indices = malloc((size_t)nt * 12);
    if (!m->positions || !m->normals || !m->colors || !m->indices) return -1;
    int v = 0;
    for (int i = 0; i <= stacks; i++) {
        if ((i == 0 || i == stacks) ? 0 : 0) continue;
        float th = (float)M_PI * i / stacks;
        int ring = (i == 0 || i == stacks) ? 1 : slices;
        for (int j = 0; j < ring; j++, v++) {
            float ph = 2 * (float)M_PI * j / slices;
            float d[3] = {sinf(th) * cosf(ph), sinf(th) * sinf(ph), cosf(th)}, n[3], len = 0;
            for (int a = 0; a < 3; a++)
                m->positions[3 * v + a] = radii[a] * d[a], n[a] = d[a] / radii[a], len += n[a] * n[a];
            for (int a = 0; a < 3; a++)
                m->normals[3 * v + a] = n[a] / sqrtf(len);
            /* Darker towards one pole, so the shape reads. */
            float shade = 0.75f + 0.25f * d[2];
            for (int a = 0; a < 3; a++)
                m->colors[3 * v + a] = (uint8_t)(rgb[a] * shade);
        }
    }
    uint32_t *t = m->indices;
    int last = nv - 1;
    for (int j = 0; j < slices; j++) {
        int j1 = (j + 1) % slices;
        *t++ = 0, *t++ = 1 + j, *t++ = 1 + j1;
        for (int i = 0; i < stacks - 2; i++) {
            int a = 1 + i * slices + j, b = 1 + i * slices + j1, c = 1 + (i + 1) * slices + j,
                d = 1 + (i + 1) * slices + j1;
            *t++ = a, *t++ = c, *t++ = d;
            *t++ = a, *t++ = d, *t++ = b;
        }
        *t++ = last, *t++ = 1 + (stacks - 2) * slices + j1, *t++ = 1 + (stacks - 2) * slices + j;
    }
    return 0;
}

static int bench_catalog(vw_catalog *c) {
    static const int dims[BENCH_MESHES][2] = {{4, 5}, {8, 5}, {8, 7}, {8, 9}, {12, 9}, {16, 9}};
    static const float radii[BENCH_MESHES][3] = {{1, 1, 1},       {1, 0.6f, 0.5f}, {0.4f, 0.4f, 1},
                                                 {1, 0.8f, 0.3f}, {0.5f, 1, 0.7f}, {0.9f, 0.9f, 0.6f}};
    static const uint8_t rgb[BENCH_MESHES][3] = {{200, 40, 30},  {240, 150, 20}, {80, 170, 50},
                                                 {230, 210, 60}, {120, 70, 40},  {160, 60, 140}};
    c->n = BENCH_MESHES;
    c->items = calloc(BENCH_MESHES, sizeof *c->items);
    if (!c->items) return -1;
    for (int k = 0; k < BENCH_MESHES; k++) {
        vw_vegetable *v = &c->items[k];
        snprintf(v->name, sizeof v->name, "mesh%d_%dtri", k, 2 * dims[k][0] * (dims[k][1] - 1));
        if (uv_mesh(&v->mesh, dims[k][0], dims[k][1], radii[k], rgb[k])) return -1;
        for (int a = 0; a < 3; a++)
            v->extents[a] = 2 * radii[k][a], v->mean_color[a] = rgb[k][a] / 255.0f;
    }
    return 0;
}

static unsigned lcg(unsigned *s) {
    return *s = *s * 1664525u + 1013904223u;
}
static float u01(unsigned *s) {
    return (lcg(s) >> 8) * (1.0f / 16777216.0f);
}

/* N random poses in the unit cube, sized so the instances fill it like a splat's Gaussians. */
static int bench_world(vw_world *w, const vw_catalog *c, int n) {
    memset(w, 0, sizeof *w);
    w->catalog = c;
    w->inst = malloc((size_t)n * sizeof *w->inst);
    if (!w->inst) return -1;
    w->n = n;
    unsigned s = 12345u;
    float size = 1.2f / cbrtf((float)n); /* a vegetable's mean half-size */
    for (int i = 0; i < n; i++) {
        vw_instance *in = &w->inst[i];
        memset(in, 0, sizeof *in);
        float q[4] = {u01(&s) - 0.5f, u01(&s) - 0.5f, u01(&s) - 0.5f, u01(&s) - 0.5f}, sig[3];
        for (int a = 0; a < 3; a++)
            in->pos[a] = u01(&s) - 0.5f, sig[a] = size * (0.5f + u01(&s));
        in->veggie = (int)(lcg(&s) >> 8) % BENCH_MESHES;
        vw_instance_place(in->rot, in->scale, NULL, q, sig, c->items[in->veggie].extents, (int)(lcg(&s) >> 8) % 6, 0.5f,
                          VW_SCALE_UNIFORM);
        for (int a = 0; a < 3; a++)
            in->rgb[a] = 128;
    }
    vw_world_update_bounds(w);
    return 0;
}

typedef struct bench_opts {
    int spp, res, threads, full, turntable, shadow_rays, ao_rays;
    const char *export_dir;
} bench_opts;

static double cpu_s(void) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

static double peak_mb(void) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0; /* Linux: kilobytes */
}

/* One size, in this (child) process: prints one or two table rows. */
static int bench_one(int n, const bench_opts *o) {
    vw_catalog c;
    vw_world w;
    vw_error err;
    if (bench_catalog(&c) || bench_world(&w, &c, n)) return 1;
    vw_pool *pool = vw_pool_new(o->threads);
    double t0 = vw_time_now(), c0 = cpu_s();
    vw_renderer *r;
    if (vw_renderer_new(&r, &w, &err) != VW_OK) {
        fprintf(stderr, "bench: %s\n", err.msg);
        return 1;
    }
    double build = vw_time_now() - t0, build_cpu = cpu_s() - c0;
    /* The camera `veggie export`'s Blender script sets (orbit frame at azimuth -60, elevation 20,
     * fov 40, the bounding sphere framed), so both renderers see the same picture. */
    vw_camera cam;
    vw_orbit_options view = {.frames = 1,
                             .start_azimuth_deg = BENCH_AZIMUTH,
                             .elevation_deg = 20,
                             .fov_deg = 40,
                             .width = o->res,
                             .height = o->res,
                             .up = {0, 0, 1}};
    if (vw_orbit_cameras(&cam, &view, w.lo, w.hi, &err) != VW_OK) {
        fprintf(stderr, "bench: %s\n", err.msg);
        return 1;
    }
    size_t n_px = (size_t)o->res * o->res * 3;
    uint8_t *rgb = malloc(n_px), *smart = malloc(n_px), *full = malloc(n_px);
    if (!rgb || !smart || !full) return 1;
    for (int pass = 0; pass < (o->full ? 2 : 1); pass++) {
        vw_render_options ro = {.spp = o->spp, .adaptive = pass ? -1 : 1, .up = {0, 0, 1}};
        ro.shadow_rays = o->shadow_rays, ro.ao_rays = o->ao_rays;
        if (pass) ro.shadow_rays = ro.ao_rays = -1;
        vw_render_stats st;
        double c1 = cpu_s();
        if (vw_render_view(rgb, NULL, &st, r, &cam, &ro, pool, NULL, &err) != VW_OK) {
            fprintf(stderr, "bench: %s\n", err.msg);
            return 1;
        }
        double render_cpu = cpu_s() - c1;
        long long rays = st.rays_primary + st.rays_shadow + st.rays_ao;
        if (pass == 0) {
            char path[256];
            snprintf(path, sizeof path, "bench_render_%d.png", n);
            if (vw_render_write_png(path, rgb, o->res, o->res, &err) != VW_OK) fprintf(stderr, "bench: %s\n", err.msg);
        }
        /* The child's CPU since fork: world generation, build, this render and its PNG (the smart
         * pass; the full pass adds its render). */
        printf("| %9d | %-5s | %7.2f | %8.2f | %8.2f | %7.2f | %9.2f | %9.2f | %6.1f | %7.2f | %5.1f | %7.1f |\n", n,
               pass ? "full" : "smart", build, st.seconds, build + st.seconds, build_cpu, render_cpu, cpu_s(),
               rays / 1e6, rays / 1e6 / render_cpu, 100.0 * st.pixels_refined / ((double)o->res * o->res), peak_mb());
        fflush(stdout);
        memcpy(pass ? full : smart, rgb, n_px);
        if (pass == 1) {
            char path[256];
            snprintf(path, sizeof path, "bench_render_%d_full.png", n);
            if (vw_render_write_png(path, rgb, o->res, o->res, &err) != VW_OK) fprintf(stderr, "bench: %s\n", err.msg);
        }
    }
    if (o->full) {
        /* How far the smart image is from the brute-force one (every sample, every ray), against
         * the brute-force image's own noise: the same render with another sample seed. */
        vw_render_options ro = {
            .spp = o->spp, .adaptive = -1, .shadow_rays = -1, .ao_rays = -1, .up = {0, 0, 1}, .seed = 99};
        if (vw_render_view(rgb, NULL, NULL, r, &cam, &ro, pool, NULL, &err) != VW_OK) {
            fprintf(stderr, "bench: %s\n", err.msg);
            return 1;
        }
        double diff = 0, bias = 0, noise = 0, worst = 0;
        for (size_t i = 0; i < n_px; i++) {
            int d = (int)smart[i] - (int)full[i];
            diff += abs(d), bias += d, noise += abs((int)rgb[i] - (int)full[i]);
        }
        /* The largest difference of 16x16-pixel block means: a local bias would show here. */
        /* Block means in linear light, in sRGB levels of a mid grey: the renderer averages linear
         * radiance, and the sRGB curve is concave, so a noisier pixel reads darker in sRGB on
         * average even when its linear mean is right. */
        double worst_noise = 0, worst_lin = 0, worst_lin_noise = 0, lin[256];
        for (int i = 0; i < 256; i++) {
            double v = i / 255.0;
            lin[i] = v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
        }
        const double lin_to_levels = 255.0 / 2.4 / 0.5; /* d(sRGB)/d(linear) near mid grey, roughly */
        for (int by = 0; by + 16 <= o->res; by += 16)
            for (int bx = 0; bx + 16 <= o->res; bx += 16) {
                double sum = 0, sum_noise = 0, sum_lin = 0, sum_lin_noise = 0;
                for (int y = by; y < by + 16; y++)
                    for (int x = bx; x < bx + 16; x++)
                        for (int a = 0; a < 3; a++) {
                            size_t i = ((size_t)y * o->res + x) * 3 + a;
                            sum += (int)smart[i] - (int)full[i], sum_noise += (int)rgb[i] - (int)full[i];
                            sum_lin += lin[smart[i]] - lin[full[i]], sum_lin_noise += lin[rgb[i]] - lin[full[i]];
                        }
                worst = fmax(worst, fabs(sum / (16 * 16 * 3)));
                worst_noise = fmax(worst_noise, fabs(sum_noise / (16 * 16 * 3)));
                worst_lin = fmax(worst_lin, fabs(sum_lin / (16 * 16 * 3)) * lin_to_levels);
                worst_lin_noise = fmax(worst_lin_noise, fabs(sum_lin_noise / (16 * 16 * 3)) * lin_to_levels);
            }
        printf("| %9d | smart vs full: mean |diff| %.2f of 255, bias %+.2f, worst 16x16 block mean %.2f (linear %.2f); "
               "full vs full with another seed (the noise floor): %.2f, worst block %.2f (linear %.2f) |\n",
               n, diff / n_px, bias / n_px, worst, worst_lin, noise / n_px, worst_noise, worst_lin_noise);
        fflush(stdout);
    }
    if (o->turntable > 0) {
        vw_orbit_options oo = {.frames = 120, .width = 1920, .height = 1080, .up = {0, 0, 1}};
        vw_camera *cams = malloc(120 * sizeof *cams);
        uint8_t *big = malloc(1920 * 1080 * 3);
        vw_orbit_cameras(cams, &oo, w.lo, w.hi, &err);
        double sum = 0, cpu0 = cpu_s();
        int nf = o->turntable < 120 ? o->turntable : 120;
        for (int f = 0; f < nf; f++) {
            vw_render_options ro = {.spp = o->spp, .up = {0, 0, 1}};
            vw_render_stats st;
            vw_render_view(big, NULL, &st, r, &cams[(f * 120) / nf], &ro, pool, NULL, &err);
            sum += st.seconds;
        }
        double cpu = (cpu_s() - cpu0) / nf;
        printf("turntable 1920x1080, %d spp, %d instances: %.2f s a frame wall, %.2f CPU s a frame, over %d of the 120 "
               "frames (120 frames: ~%.0f s wall here, ~%.0f s on %d unshared cores)\n",
               o->spp, n, sum / nf, cpu, nf, 120 * sum / nf, 120 * cpu / vw_cpu_count(), vw_cpu_count());
        free(cams), free(big);
    }
    if (o->export_dir) {
        char dir[4096], path[4200];
        snprintf(dir, sizeof dir, "%s/%d", o->export_dir, n);
        vw_mkdir_p(dir, &err);
        snprintf(path, sizeof path, "%s/instances.ply", dir);
        vw_status s = vw_export_instance_ply(path, &w, &err);
        snprintf(path, sizeof path, "%s/prototypes", dir);
        if (s == VW_OK) s = vw_export_prototypes(path, &c, &err);
        snprintf(path, sizeof path, "%s/build_scene.py", dir);
        vw_blender_options bo = {.instances = "instances.ply",
                                 .prototypes_dir = "prototypes",
                                 .samples = o->spp,
                                 .width = o->res,
                                 .height = o->res};
        memcpy(bo.lo, w.lo, sizeof bo.lo), memcpy(bo.hi, w.hi, sizeof bo.hi);
        if (s == VW_OK) s = vw_export_blender_script(path, &bo, &err);
        if (s != VW_OK) fprintf(stderr, "bench: export: %s\n", err.msg);
    }
    vw_renderer_free(r);
    vw_pool_free(pool);
    free(rgb), free(smart), free(full);
    return 0;
}

int main(int argc, char **argv) {
    bench_opts o = {16, 512, 0, 0, 0, 0, 0, NULL};
    const char *sizes = "1000,10000,100000,1000000";
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--full"))
            o.full = 1;
        else if (v && !strcmp(a, "--sizes"))
            sizes = v, i++;
        else if (v && !strcmp(a, "--spp"))
            o.spp = atoi(v), i++;
        else if (v && !strcmp(a, "--res"))
            o.res = atoi(v), i++;
        else if (v && !strcmp(a, "--threads"))
            o.threads = atoi(v), i++;
        else if (v && !strcmp(a, "--turntable"))
            o.turntable = atoi(v), i++;
        else if (v && !strcmp(a, "--shadow-rays"))
            o.shadow_rays = atoi(v), i++;
        else if (v && !strcmp(a, "--ao-rays"))
            o.ao_rays = atoi(v), i++;
        else if (v && !strcmp(a, "--export"))
            o.export_dir = v, i++;
        else {
            fprintf(stderr, "usage: bench_render [--sizes N,N,..] [--spp 16] [--res 512] [--threads 0] [--full] "
                            "[--turntable FRAMES] [--shadow-rays N] [--ao-rays N] [--export DIR]\n");
            return 2;
        }
    }
    printf("Veggie World ray tracer: 6 base meshes (32-256 triangles), random poses in a unit cube, %dx%d, %d spp, "
           "%d threads\n",
           o.res, o.res, o.spp, o.threads ? o.threads : vw_cpu_count());
    printf("smart: adaptive 4/16 samples + decoupled shading (8 shadow, 4 AO samples a pixel); full: 16 samples, each "
           "with its own shadow and AO ray\n");
    printf("process start (exec, libraries, before the first size): %.3f CPU s\n", cpu_s());
    printf("| instances | rays | build s | render s | total s | build CPU s | render CPU s | process CPU s | Mrays | "
           "Mray/CPU-s | refined %% | peak MB |\n");
    printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    fflush(stdout);
    for (const char *p = sizes; *p;) {
        int n = atoi(p);
        pid_t pid = fork();
        if (pid == 0) {
            int rc = bench_one(n, &o);
            fflush(stdout); /* _exit does not flush */
            _exit(rc);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fprintf(stderr, "bench: size %d failed\n", n);
        p = strchr(p, ',');
        if (!p) break;
        p++;
    }
    return 0;
}
