/* render_run.c: the render stage of a run (render_run.h). */
#include "pipeline/render_run.h"

#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "core/units.h"
#include "data/image.h"
#include "render/orbit.h"
#include "render/render.h"
#include "render/render_memory.h"
#include "report/frames_out.h"
#include "report/run_report.h"
#include "splat/raster.h"

void vw_run_render_defaults(vw_run_render_options *o) {
    memset(o, 0, sizeof *o);
    vw_run_world_defaults(&o->world);
}

#define R(field) offsetof(vw_run_render_options, field)
#define HIDE VW_OPT_HIDE_DEFAULT
const vw_opt vw_run_render_opts[] = {
    {"output", 'o', VW_OPT_STRING, R(out), "OUTDIR", "where frames go (default: INPUT's folder/render)", 0, 0, NULL, 0},
    {"views", 0, VW_OPT_CHOICE, R(views), "KIND", "orbit (turntable) or dataset (the dataset's cameras)",
     .choices = "orbit|dataset"},
    {"orbit", 0, VW_OPT_CHOICE, R(orbit), "PATH",
     "auto (a sweep over the arc the cameras covered when they left a gap over 90 degrees, else a turn), full, sweep",
     .choices = "auto|full|sweep"},
    {"frames", 0, VW_OPT_INT, R(frames), "N", "orbit frames (default 60)", 1, 100000, .flags = HIDE},
    {"radius", 0, VW_OPT_FLOAT, R(radius), "R", "orbit radius (default: frame the world)", 0, 1e9, .flags = HIDE},
    {"elevation", 0, VW_OPT_FLOAT, R(elevation), "DEG",
     "orbit elevation above the horizon (default: the cameras', else 20)", -89, 89, .flags = HIDE},
    {"fov", 0, VW_OPT_FLOAT, R(fov), "DEG", "orbit vertical field of view (default 40)", 1, 170, .flags = HIDE},
    {"width", 0, VW_OPT_INT, R(width), "W", "orbit frame width (default 512)", 1, 16384, .flags = HIDE},
    {"height", 0, VW_OPT_INT, R(height), "H", "orbit frame height (default 512)", 1, 16384, .flags = HIDE},
    {"downscale", 0, VW_OPT_INT, R(downscale), "F",
     "dataset views at 1/F of the photos' size (default: the run's training size)", 1, 64, .flags = HIDE},
    {"no-compare", 0, VW_OPT_FLAG, R(no_compare), NULL, "dataset views: skip the photo | splat | veggie images", 0, 0,
     NULL, 0},
    {"spp", 0, VW_OPT_INT, R(spp), "N", "samples per pixel (default 16)", 1, 256, .flags = HIDE},
    {"no-adaptive", 0, VW_OPT_FLAG, R(no_adaptive), NULL,
     "every pixel takes all samples (default: 4 first, all at edges)", 0, 0, NULL, 0},
    {"ao", 0, VW_OPT_INT, R(ao), "N", "ambient-occlusion rays per shaded sample (default 1; -1: none)", -1, 64,
     .flags = HIDE},
    {"shadow-rays", 0, VW_OPT_INT, R(shadow_rays), "N",
     "samples a pixel that cast their own shadow ray (default 8; -1: all)", -1, 256, .flags = HIDE},
    {"ao-rays", 0, VW_OPT_INT, R(ao_rays), "N", "samples a pixel that cast their own AO rays (default 4; -1: all)", -1,
     256, .flags = HIDE},
    {"no-shadows", 0, VW_OPT_FLAG, R(no_shadows), NULL, "no sun shadows", 0, 0, NULL, 0},
    {"lod-pixels", 0, VW_OPT_FLOAT, R(lod), "PX", "low-detail meshes below this size on screen (default 6; -1: never)",
     -1, 1e6, .flags = HIDE},
    {"up", 0, VW_OPT_FLOAT3, R(up), "x,y,z",
     "world up (default: the floor's normal, else the cameras' mean up, else +z)", .flags = HIDE},
    {"gif", 0, VW_OPT_FLAG, R(gif), NULL, "also write turntable.gif", 0, 0, NULL, 0},
    {"mp4", 0, VW_OPT_FLAG, R(mp4), NULL, "also write turntable.mp4 (needs ffmpeg)", 0, 0, NULL, 0},
    {"fps", 0, VW_OPT_FLOAT, R(fps), "FPS", "GIF/MP4 frame rate (default 25)", 1, 120, .flags = HIDE},
    {"frame-range", 0, VW_OPT_STRING, R(frame_range), "A:B",
     "orbit frames A to B-1 only, no GIF/MP4 (a render farm's piece: the same bytes as those frames of a full run)", 0,
     0, NULL, 0},
};
_Static_assert(sizeof vw_run_render_opts / sizeof vw_run_render_opts[0] == VW_RUN_RENDER_N_OPTS, "render options");

static const char *scene_view_name(const void *scene, int k) {
    return ((const vw_scene *)scene)->views[k].name;
}

/* The photo of view v at cam's size: undistorted, downscaled, composited over white; NULL when it
 * cannot be read (a note says why). */
static float *photo_for(const vw_view *v, const vw_camera *cam, int downscale) {
    vw_image img = {0}, tmp = {0};
    vw_error err;
    if (vw_image_read(&img, v->image_path, &err) != VW_OK) {
        vw_note("no photo beside the render: %s", err.msg);
        return NULL;
    }
    if (v->cam.dist.active && img.width == v->cam.width && img.height == v->cam.height &&
        vw_image_undistort(&tmp, &img, &v->cam, &err) == VW_OK) {
        vw_image_free(&img);
        img = tmp;
        memset(&tmp, 0, sizeof tmp);
    }
    if (downscale > 1 && vw_image_downscale(&tmp, &img, downscale, &err) == VW_OK) {
        vw_image_free(&img);
        img = tmp;
    }
    float *rgb = malloc((size_t)cam->width * cam->height * 3 * sizeof *rgb);
    if (!rgb) {
        vw_image_free(&img);
        return NULL;
    }
    for (int y = 0; y < cam->height; y++)
        for (int x = 0; x < cam->width; x++) {
            int sx = (int)((x + 0.5) * img.width / cam->width), sy = (int)((y + 0.5) * img.height / cam->height);
            size_t i = (size_t)sy * img.width + sx, o = (size_t)y * cam->width + x;
            float a = img.alpha ? img.alpha[i] : 1.0f;
            for (int c = 0; c < 3; c++)
                rgb[3 * o + c] = a * img.rgb[3 * i + c] + (1 - a);
        }
    vw_image_free(&img);
    return rgb;
}

/* photo | splat | Veggie World, three across; missing panels stay grey. */
static uint8_t *three_across(const float *photo, const float *splat, const uint8_t *veg, int w, int h) {
    uint8_t *o = malloc((size_t)3 * w * h * 3);
    if (!o) return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            uint8_t *row = o + 3 * ((size_t)y * 3 * w);
            for (int c = 0; c < 3; c++) {
                row[3 * x + c] = photo ? (uint8_t)lrintf(255 * fminf(1, fmaxf(0, photo[3 * i + c]))) : 128;
                row[3 * (w + x) + c] = splat ? (uint8_t)lrintf(255 * fminf(1, fmaxf(0, splat[3 * i + c]))) : 128;
                row[3 * (2 * w + x) + c] = veg[3 * i + c];
            }
        }
    return o;
}

/* What one render holds while it runs. */
typedef struct render_job {
    const vw_run_render_options *o;
    int downscale; /* dataset views: --downscale, else the run's training size */
    const char *input;
    vw_pool *pool;
    vw_run_world w;
    vw_renderer *r;
    vw_camera *cams;
    int n, first, end; /* frames first to end-1 of the n are rendered */
    uint8_t *rgb;
    long tiles;
    vw_gif_writer *gif;
    vw_mp4_writer *mp4;
    vw_raster *raster; /* the splat beside the world in compare/ (dataset views) */
    vw_raster_tape *tape;
    vw_render_options ro;
    char outdir[VW_PATH_MAX];
} render_job;

/* --frame-range A:B into j->first, j->end (frames A to B-1 of the orbit's n; "A:" to the end; a B
 * past the end stops there). Checked before the world is built: n depends on --frames only. */
static vw_status frame_range(render_job *j, vw_error *err) {
    const char *text = j->o->frame_range;
    int n = vw_orbit_frames(&(vw_orbit_options){.frames = j->o->frames});
    j->first = 0, j->end = n;
    if (!text) return VW_OK;
    if (j->o->views != VW_RUN_VIEWS_ORBIT)
        return vw_error_set(err, VW_ERR_ARG, NULL, "--frame-range is for orbits (--views orbit)");
    char *colon = NULL, *tail = NULL;
    long a = strtol(text, &colon, 10), b = n;
    int ok = colon != text && *colon == ':';
    if (ok && colon[1]) {
        b = strtol(colon + 1, &tail, 10);
        ok = tail != colon + 1 && *tail == 0;
    }
    if (!ok || a < 0 || a >= b || a >= n)
        return vw_error_set(err, VW_ERR_ARG, NULL,
                            "--frame-range %s: expected A:B with 0 <= A < B, A below the %d frames (frames A to B-1; "
                            "A: for A to the end)",
                            text, n);
    j->first = (int)a, j->end = (int)(b < n ? b : n);
    return VW_OK;
}

/* OUTDIR, or INPUT's folder/render. */
static vw_status output_folder(render_job *j, vw_error *err) {
    if (j->o->out) {
        snprintf(j->outdir, sizeof j->outdir, "%s", j->o->out);
        return vw_mkdir_p(j->outdir, err);
    }
    char base[VW_PATH_MAX];
    vw_status s = vw_path_is_dir(j->input) ? vw_path_join(base, sizeof base, NULL, j->input, err)
                                           : vw_path_dirname(base, sizeof base, j->w.input, err);
    if (s == VW_OK) s = vw_path_join(j->outdir, sizeof j->outdir, base, "render", err);
    return s == VW_OK ? vw_mkdir_p(j->outdir, err) : s;
}

static void log_estimate(const render_job *j) {
    const vw_run_render_options *o = j->o;
    if (!o->log) return;
    double px = (double)(o->width > 0 ? o->width : 512 /* render.h: 0 means 512 */) *
                (o->height > 0 ? o->height : 512 /* render.h: 0 means 512 */);
    if (o->views == VW_RUN_VIEWS_DATASET)
        for (int i = 0; i < j->w.scene.n_views; i++) {
            int f = j->downscale > 1 ? j->downscale : 1;
            double p = (double)(j->w.scene.views[i].cam.width / f) * (j->w.scene.views[i].cam.height / f);
            px = p > px || i == 0 ? p : px;
        }
    char est[32];
    vw_format_bytes(est, sizeof est, vw_render_memory_estimate(j->w.world.n, px));
    fprintf(o->log, "render: peak memory estimate %s (%d instances, %.0f-pixel frames)\n", est, j->w.world.n, px);
}

/* The turntable's azimuths and heights from what the dataset's cameras covered about up
 * (orbit.h vw_orbit_fit_coverage): a sweep over their arc when they left the subject's back
 * unseen, else a full turn; --orbit full / sweep choose, --elevation sets the height. */
static void fit_orbit(vw_orbit_options *oo, const render_job *j) {
    const vw_run_render_options *o = j->o;
    int n = j->w.scene.n_views;
    vw_camera *cams = malloc((size_t)(n > 0 ? n : 1) * sizeof *cams);
    if (!cams) return;
    for (int i = 0; i < n; i++)
        cams[i] = j->w.scene.views[i].cam;
    float c[3];
    for (int a = 0; a < 3; a++)
        c[a] = 0.5f * (j->w.world.lo[a] + j->w.world.hi[a]);
    vw_view_coverage cov;
    vw_error err;
    if (vw_view_coverage_of(&cov, cams, n, oo->up, c, &err) == VW_OK) {
        if (o->orbit == VW_RUN_ORBIT_SWEEP) cov.largest_gap_deg = 360; /* sweep whatever the gap */
        vw_orbit_fit_coverage(oo, &cov);
        if (o->elevation != 0) oo->elevation_deg = o->elevation, oo->elevation_swing_deg = 0;
        if (oo->sweep_deg > 0 && o->log)
            fprintf(o->log,
                    "orbit: a sweep over the %.0f degrees of azimuth the cameras covered, at %.0f-%.0f degrees "
                    "(--orbit full for a whole turn)\n",
                    (double)oo->sweep_deg, (double)(oo->elevation_deg - 0.5f * oo->elevation_swing_deg),
                    (double)(oo->elevation_deg + 0.5f * oo->elevation_swing_deg));
    }
    free(cams);
}

/* The frames' cameras (orbit or dataset), the frame buffer, the tile count for progress. */
static vw_status frame_cameras(render_job *j, const float up[3], vw_error *err) {
    const vw_run_render_options *o = j->o;
    int orbit = o->views == VW_RUN_VIEWS_ORBIT;
    j->n = orbit ? vw_orbit_frames(&(vw_orbit_options){.frames = o->frames}) : j->w.scene.n_views;
    if (!orbit) j->first = 0, j->end = j->n;
    j->cams = calloc((size_t)(j->n > 0 ? j->n : 1), sizeof *j->cams);
    if (!j->cams) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d cameras", j->n);
    if (orbit) {
        vw_orbit_options oo = {.frames = o->frames,
                               .radius = o->radius,
                               .elevation_deg = o->elevation,
                               .fov_deg = o->fov,
                               .width = o->width,
                               .height = o->height};
        memcpy(oo.up, up, sizeof oo.up);
        if (o->orbit != VW_RUN_ORBIT_FULL && j->w.has_scene && j->w.scene.n_views >= 2) fit_orbit(&oo, j);
        vw_status s = vw_orbit_cameras(j->cams, &oo, j->w.world.lo, j->w.world.hi, err);
        if (s != VW_OK) return s;
    } else {
        for (int i = 0; i < j->n; i++) {
            j->cams[i] = j->w.scene.views[i].cam;
            if (j->downscale > 1) vw_camera_downscale(&j->cams[i], j->downscale);
        }
    }
    int maxw = 0, maxh = 0;
    for (int i = 0; i < j->n; i++) {
        maxw = j->cams[i].width > maxw ? j->cams[i].width : maxw;
        maxh = j->cams[i].height > maxh ? j->cams[i].height : maxh;
        if (i >= j->first && i < j->end)
            j->tiles += (long)((j->cams[i].width + VW_RENDER_TILE - 1) / VW_RENDER_TILE) *
                        ((j->cams[i].height + VW_RENDER_TILE - 1) / VW_RENDER_TILE);
    }
    j->rgb = malloc((size_t)maxw * maxh * 3 + 1);
    return j->rgb ? VW_OK : vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for a %dx%d frame", maxw, maxh);
}

/* turntable.gif / .mp4 for a whole orbit of more than one frame (a --frame-range piece has none:
 * vw_frames_assemble joins the pieces). */
static vw_status open_turntable(render_job *j, vw_error *err) {
    const vw_run_render_options *o = j->o;
    if (o->views != VW_RUN_VIEWS_ORBIT || j->n < 2 || o->frame_range) return VW_OK;
    float fps = o->fps > 0 ? o->fps : 25;
    char path[VW_PATH_MAX];
    vw_status s = VW_OK;
    if (o->gif && (s = vw_turntable_temp(path, sizeof path, j->outdir, "turntable.gif", err)) == VW_OK)
        s = vw_gif_open(&j->gif, path, j->cams[0].width, j->cams[0].height, fps, err);
    if (s != VW_OK || !o->mp4) return s;
    if (!vw_ffmpeg_available()) {
        if (o->log)
            fprintf(o->log,
                    "note: ffmpeg is not installed: no MP4 (apt-get install ffmpeg); the PNG frames are written\n");
        return VW_OK;
    }
    if ((s = vw_turntable_temp(path, sizeof path, j->outdir, "turntable.mp4", err)) != VW_OK) return s;
    signal(SIGPIPE, SIG_IGN); /* a dying ffmpeg is reported as a write error, not a crash */
    return vw_mp4_open(&j->mp4, path, j->cams[0].width, j->cams[0].height, fps, err);
}

/* views/ and compare/ (with the rasterizer the splat panel needs) for dataset views. */
static vw_status open_dataset_folders(render_job *j, vw_error *err) {
    if (j->o->views != VW_RUN_VIEWS_DATASET) return VW_OK;
    char dir[VW_PATH_MAX];
    vw_status s = vw_path_join(dir, sizeof dir, j->outdir, "views", err);
    if (s == VW_OK) s = vw_mkdir_p(dir, err);
    if (s != VW_OK || j->o->no_compare) return s;
    if ((s = vw_path_join(dir, sizeof dir, j->outdir, "compare", err)) == VW_OK) s = vw_mkdir_p(dir, err);
    vw_raster_desc rd = vw_raster_desc_defaults();
    rd.pool = j->pool;
    vw_error ignored;
    if (s == VW_OK && vw_raster_new(&j->raster, &rd, &ignored) == VW_OK) j->tape = vw_raster_tape_new(j->raster);
    return s;
}

/* compare/<stem>.png: photo | splat | Veggie World. */
static vw_status write_compare(render_job *j, int f, const char *stem, vw_error *err) {
    const vw_camera *cam = &j->cams[f];
    float *photo = photo_for(&j->w.scene.views[f], cam, j->downscale);
    vw_raster_settings rs = {.sh_degree = j->w.splat.sh_degree, .background = {1, 1, 1}, .no_backward = 1};
    vw_raster_out ro_splat;
    vw_camera pin = *cam;
    pin.dist.active = 0;
    const float *splat = NULL;
    vw_error note;
    if (vw_raster_forward(j->raster, &ro_splat, j->tape, &j->w.splat.g, &pin, &rs, &note) == VW_OK)
        splat = ro_splat.rgb;
    else
        vw_note("no splat render beside the Veggie World: %s", note.msg);
    uint8_t *cmp = three_across(photo, splat, j->rgb, cam->width, cam->height);
    free(photo);
    if (!cmp) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the comparison");
    char name[VW_PATH_MAX], path[VW_PATH_MAX];
    vw_status s = vw_path_join(name, sizeof name, "compare", stem, err);
    if (s == VW_OK && (size_t)snprintf(path, sizeof path, "%s.png", name) >= sizeof path)
        s = vw_error_set(err, VW_ERR_ARG, name, "path too long");
    if (s == VW_OK) s = vw_path_join(name, sizeof name, j->outdir, path, err);
    if (s == VW_OK) s = vw_render_write_png(name, cmp, 3 * cam->width, cam->height, err);
    free(cmp);
    return s;
}

/* Frame f's files: frame_NNNN.png (and the turntable), or views/<stem>.png (and compare/). */
static vw_status write_frame(render_job *j, int f, vw_error *err) {
    const vw_camera *cam = &j->cams[f];
    char name[VW_PATH_MAX], path[VW_PATH_MAX], stem[512];
    if (j->o->views == VW_RUN_VIEWS_ORBIT) {
        snprintf(name, sizeof name, "frame_%04d.png", f);
    } else {
        vw_view_stem(stem, sizeof stem, scene_view_name, &j->w.scene, j->w.scene.n_views, f);
        if ((size_t)snprintf(name, sizeof name, "views/%s.png", stem) >= sizeof name)
            return vw_error_set(err, VW_ERR_ARG, stem, "view name too long");
    }
    vw_status s = vw_path_join(path, sizeof path, j->outdir, name, err);
    if (s == VW_OK) s = vw_render_write_png(path, j->rgb, cam->width, cam->height, err);
    if (s == VW_OK && j->gif) s = vw_gif_add(j->gif, j->rgb, err);
    if (s == VW_OK && j->mp4) s = vw_mp4_add(j->mp4, j->rgb, err);
    if (s == VW_OK && j->tape && j->o->views == VW_RUN_VIEWS_DATASET) s = write_compare(j, f, stem, err);
    return s;
}

/* FNV-1a over n bytes. */
static uint64_t fnv(uint64_t h, const void *p, size_t n) {
    for (size_t i = 0; i < n; i++)
        h = (h ^ ((const uint8_t *)p)[i]) * 0x100000001b3ull;
    return h;
}
#define HASH(h, x) ((h) = fnv((h), &(x), sizeof(x)))

static uint64_t mesh_key(uint64_t h, const vw_mesh *m) {
    HASH(h, m->n_vertices), HASH(h, m->n_triangles);
    h = fnv(h, m->positions, (size_t)m->n_vertices * 3 * sizeof *m->positions);
    h = m->colors ? fnv(h, m->colors, (size_t)m->n_vertices * 3) : h;
    return fnv(h, m->indices, (size_t)m->n_triangles * 3 * sizeof *m->indices);
}

/* The orbit manifest's key: a hash of what an orbit frame's pixels depend on: the world (its
 * instances, tints and vegetables), every camera of the orbit and the render options. The same on
 * every piece of one orbit, whatever the machine (field by field: no struct padding). */
static uint64_t orbit_key(const render_job *j) {
    uint64_t h = 0xcbf29ce484222325ull;
    const vw_world *w = &j->w.world;
    HASH(h, j->n), HASH(h, w->n);
    for (int i = 0; i < w->n; i++) {
        const vw_instance *in = &w->inst[i];
        HASH(h, in->pos), HASH(h, in->rot), HASH(h, in->scale), HASH(h, in->veggie), HASH(h, in->rgb),
            HASH(h, in->perm);
    }
    if (w->tint) h = fnv(h, w->tint, (size_t)w->n * 3 * sizeof *w->tint);
    HASH(h, w->light);
    for (int v = 0; w->catalog && v < w->catalog->n; v++)
        h = mesh_key(
            mesh_key(fnv(h, w->catalog->items[v].name, strlen(w->catalog->items[v].name)), &w->catalog->items[v].mesh),
            &w->catalog->items[v].mesh_low);
    for (int f = 0; f < j->n; f++) {
        const vw_camera *c = &j->cams[f];
        HASH(h, c->width), HASH(h, c->height), HASH(h, c->fx), HASH(h, c->fy), HASH(h, c->cx), HASH(h, c->cy);
        HASH(h, c->R), HASH(h, c->t), HASH(h, c->dist.active), HASH(h, c->dist.k1), HASH(h, c->dist.k2);
        HASH(h, c->dist.k3), HASH(h, c->dist.p1), HASH(h, c->dist.p2);
    }
    const vw_render_options *r = &j->ro;
    HASH(h, r->spp), HASH(h, r->adaptive), HASH(h, r->ao_samples), HASH(h, r->ao_radius), HASH(h, r->no_shadows);
    HASH(h, r->shadow_rays), HASH(h, r->ao_rays), HASH(h, r->up), HASH(h, r->sun_azimuth_deg);
    HASH(h, r->sun_elevation_deg), HASH(h, r->sun_intensity), HASH(h, r->sky_intensity), HASH(h, r->lod_pixels);
    HASH(h, r->seed), HASH(h, r->transparent);
    return h;
}

static vw_status render_frames(render_job *j, vw_run_render_result *res, vw_error *err) {
    vw_progress prog;
    vw_progress_begin(&prog, j->o->log, "render", j->tiles, "tiles");
    vw_status s = VW_OK;
    res->first = j->first;
    for (int f = j->first; s == VW_OK && f < j->end; f++) {
        vw_render_stats st;
        s = vw_render_view(j->rgb, NULL, &st, j->r, &j->cams[f], &j->ro, j->pool, &prog, err);
        if (s != VW_OK) break;
        res->seconds += st.seconds;
        res->rays += st.rays_primary + st.rays_shadow + st.rays_ao;
        s = write_frame(j, f, err);
        res->n = f + 1 - j->first;
    }
    vw_progress_end(&prog, NULL);
    int gif = j->gif != NULL, mp4 = j->mp4 != NULL;
    if (s == VW_OK && j->gif) res->gif = (s = vw_gif_close(j->gif, err)) == VW_OK, j->gif = NULL;
    if (s == VW_OK && j->mp4) res->mp4 = (s = vw_mp4_close(j->mp4, err)) == VW_OK, j->mp4 = NULL;
    vw_error cerr; /* both turntable files, or neither */
    vw_status c = vw_turntable_commit(j->outdir, gif, mp4, s == VW_OK, &cerr);
    if (s == VW_OK && c != VW_OK) s = c, *err = cerr, res->gif = res->mp4 = 0;
    if (s == VW_OK && j->o->views == VW_RUN_VIEWS_ORBIT) {
        vw_frames_manifest m = {
            .frames = j->n, .width = j->cams[0].width, .height = j->cams[0].height, .key = orbit_key(j)};
        s = vw_frames_manifest_write(j->outdir, &m, j->first, j->end, err);
    }
    return s;
}

/* The tracer over the world, the frames' cameras and files, the renderer's options. */
static vw_status prepare(render_job *j, vw_error *err) {
    const vw_run_render_options *o = j->o;
    if (o->views == VW_RUN_VIEWS_DATASET && !j->w.has_scene)
        return vw_error_set(err, VW_ERR_ARG, NULL,
                            "--views dataset needs --data DATA (the dataset whose cameras to render from)");
    vw_status s = output_folder(j, err);
    if (s != VW_OK) return s;
    log_estimate(j);
    double t0 = vw_time_now();
    if ((s = vw_renderer_new(&j->r, &j->w.world, err)) != VW_OK) {
        vw_error_prefix(err, j->w.input);
        return s;
    }
    if (o->log)
        fprintf(o->log, "ray tracer: %d instances built in %.2f s, %.1f MB\n", j->w.world.n, vw_time_now() - t0,
                vw_renderer_bytes(j->r) / 1e6);
    float up[3];
    memcpy(up, o->up, sizeof up);
    if (up[0] == 0 && up[1] == 0 && up[2] == 0) memcpy(up, j->w.up, sizeof up);
    j->ro = (vw_render_options){.spp = o->spp,
                                .adaptive = o->no_adaptive ? -1 : 1,
                                .ao_samples = o->ao,
                                .no_shadows = o->no_shadows,
                                .lod_pixels = o->lod,
                                .shadow_rays = o->shadow_rays,
                                .ao_rays = o->ao_rays};
    memcpy(j->ro.up, up, sizeof up);
    if ((s = frame_cameras(j, up, err)) == VW_OK && (s = open_turntable(j, err)) == VW_OK)
        s = open_dataset_folders(j, err);
    return s;
}

vw_status vw_run_render(vw_run_render_result *res, const char *input, const vw_run_render_options *o, vw_error *err) {
    memset(res, 0, sizeof *res);
    render_job j;
    memset(&j, 0, sizeof j);
    j.o = o, j.input = input;
    vw_status s = o->out ? vw_path_check_creatable(o->out, err) : VW_OK;
    if (s == VW_OK) s = frame_range(&j, err);
    if (s != VW_OK) return s;
    j.pool = vw_pool_new(o->world.threads);
    if (!j.pool) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot start threads");
    s = vw_run_world_build(&j.w, input, &o->world, j.pool, o->log, err);
    j.downscale = o->downscale > 0 ? o->downscale : j.w.run_downscale; /* the size the run trained at */
    if (s == VW_OK) s = prepare(&j, err);
    if (s == VW_OK) s = render_frames(&j, res, err);
    res->k = j.w.k;
    snprintf(res->outdir, sizeof res->outdir, "%s", j.outdir);
    vw_error rep; /* a run folder's report shows the new renders */
    if (s == VW_OK && vw_path_is_dir(input) && vw_run_report_write(input, &rep) != VW_OK)
        vw_warn("no report: %s", rep.msg);
    vw_gif_abort(j.gif);
    vw_mp4_abort(j.mp4);
    vw_raster_tape_free(j.tape);
    vw_raster_free(j.raster);
    free(j.rgb);
    free(j.cams);
    vw_renderer_free(j.r);
    vw_run_world_free(&j.w);
    vw_pool_free(j.pool);
    return s;
}
