/* cmd_render.c: `veggie render INPUT`: the Veggie World from orbit paths or the dataset's cameras,
 * to PNG frames, a GIF and an MP4 (render.h). */
#include <math.h>
#include <stddef.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/args.h"
#include "pipeline/world_run.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "core/progress.h"
#include "data/image.h"
#include "render/orbit.h"
#include "render/render.h"
#include "report/frames_out.h"
#include "render/render_memory.h"
#include "report/run_report.h"
#include "core/units.h"
#include "splat/raster.h"

typedef struct render_cli {
    vw_run_world_options wo;
    const char *out;
    int views, frames, width, height, spp, no_adaptive, ao, no_shadows, gif, mp4, downscale, no_compare, shadow_rays,
        ao_rays;
    float radius, elevation, fov, fps, lod, up[3];
} render_cli;

enum { VIEWS_ORBIT, VIEWS_DATASET };

static void stem_of(char *out, size_t size, const char *name) {
    const char *b = strrchr(name, '/');
    b = b ? b + 1 : name;
    snprintf(out, size, "%s", b);
    char *dot = strrchr(out, '.');
    if (dot && dot != out) *dot = 0;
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

static int run(render_cli *o, const char *input) {
    vw_pool *pool = vw_pool_new(o->wo.threads);
    if (!pool) return vw_cli_fail("render", "cannot start threads");
    vw_run_world cw;
    vw_error out_err;
    if (o->out && vw_path_check_creatable(o->out, &out_err) != VW_OK) {
        vw_pool_free(pool);
        return vw_cli_fail("render", out_err.msg);
    }
    int rc = vw_run_world_build(&cw, input, &o->wo, pool, stderr, &out_err) == VW_OK
                 ? 0
                 : vw_cli_fail("render", out_err.msg);
    vw_renderer *r = NULL;
    vw_camera *cams = NULL;
    uint8_t *rgb = NULL;
    vw_gif_writer *gif = NULL;
    vw_mp4_writer *mp4 = NULL;
    vw_raster *raster = NULL;
    vw_raster_tape *tape = NULL;
    vw_error err;
    char msg[VW_PATH_MAX + VW_ERROR_MSG_SIZE], outdir[4096], path[4600];
    if (rc) goto done;
    rc = 1;
    if (o->views == VIEWS_DATASET && !cw.has_scene) {
        vw_cli_fail("render", "--views dataset needs --data DATA (the dataset whose cameras to render from)");
        goto done;
    }
    if (o->out)
        snprintf(outdir, sizeof outdir, "%s", o->out);
    else {
        char base[4096];
        if (vw_path_is_dir(input))
            snprintf(base, sizeof base, "%s", input);
        else
            vw_path_dirname(base, sizeof base, cw.input, NULL);
        if (vw_path_join(outdir, sizeof outdir, base, "render", NULL) != 0) outdir[0] = 0;
    }
    if (vw_mkdir_p(outdir, &err) != VW_OK) {
        vw_cli_fail("render", err.msg);
        goto done;
    }
    {
        double px = (double)(o->width > 0 ? o->width : 512 /* render.h: 0 means 512 */) *
                    (o->height > 0 ? o->height : 512 /* render.h: 0 means 512 */);
        if (o->views == VIEWS_DATASET)
            for (int i = 0; i < cw.scene.n_views; i++) {
                int f = o->downscale > 1 ? o->downscale : 1;
                double p = (double)(cw.scene.views[i].cam.width / f) * (cw.scene.views[i].cam.height / f);
                px = p > px || i == 0 ? p : px;
            }
        char est[32];
        vw_format_bytes(est, sizeof est, vw_render_memory_estimate(cw.world.n, px));
        fprintf(stderr, "render: peak memory estimate %s (%d instances, %.0f-pixel frames)\n", est, cw.world.n, px);
    }
    double t0 = vw_time_now();
    if (vw_renderer_new(&r, &cw.world, &err) != VW_OK) {
        vw_error_prefix(&err, cw.input);
        vw_cli_fail("render", err.msg);
        goto done;
    }
    fprintf(stderr, "ray tracer: %d instances built in %.2f s, %.1f MB\n", cw.world.n, vw_time_now() - t0,
            vw_renderer_bytes(r) / 1e6);
    float up[3];
    memcpy(up, o->up, sizeof up);
    if (up[0] == 0 && up[1] == 0 && up[2] == 0) memcpy(up, cw.up, sizeof up);
    int n = o->views == VIEWS_ORBIT ? vw_orbit_frames(&(vw_orbit_options){.frames = o->frames}) : cw.scene.n_views;
    cams = calloc((size_t)(n > 0 ? n : 1), sizeof *cams);
    if (!cams) {
        vw_cli_fail("render", "no memory");
        goto done;
    }
    if (o->views == VIEWS_ORBIT) {
        vw_orbit_options oo = {.frames = o->frames,
                               .radius = o->radius,
                               .elevation_deg = o->elevation,
                               .fov_deg = o->fov,
                               .width = o->width,
                               .height = o->height};
        memcpy(oo.up, up, sizeof up);
        if (vw_orbit_cameras(cams, &oo, cw.world.lo, cw.world.hi, &err) != VW_OK) {
            vw_cli_fail("render", err.msg);
            goto done;
        }
    } else {
        for (int i = 0; i < n; i++) {
            cams[i] = cw.scene.views[i].cam;
            if (o->downscale > 1) vw_camera_downscale(&cams[i], o->downscale);
        }
    }
    int maxw = 0, maxh = 0;
    long tiles = 0;
    for (int i = 0; i < n; i++) {
        maxw = cams[i].width > maxw ? cams[i].width : maxw;
        maxh = cams[i].height > maxh ? cams[i].height : maxh;
        tiles += (long)((cams[i].width + VW_RENDER_TILE - 1) / VW_RENDER_TILE) *
                 ((cams[i].height + VW_RENDER_TILE - 1) / VW_RENDER_TILE);
    }
    rgb = malloc((size_t)maxw * maxh * 3);
    if (!rgb) {
        vw_cli_fail("render", "no memory for the frame");
        goto done;
    }
    int anim = o->views == VIEWS_ORBIT && n > 1;
    float fps = o->fps > 0 ? o->fps : 25;
    if (anim && o->gif) {
        vw_path_join(path, sizeof path, outdir, "turntable.gif", NULL);
        if (vw_gif_open(&gif, path, cams[0].width, cams[0].height, fps, &err) != VW_OK) {
            vw_cli_fail("render", err.msg);
            goto done;
        }
    }
    if (anim && o->mp4) {
        if (!vw_ffmpeg_available()) {
            fprintf(stderr,
                    "note: ffmpeg is not installed: no MP4 (apt-get install ffmpeg); the PNG frames are written\n");
        } else {
            vw_path_join(path, sizeof path, outdir, "turntable.mp4", NULL);
            signal(SIGPIPE, SIG_IGN); /* a dying ffmpeg is reported as a write error, not a crash */
            if (vw_mp4_open(&mp4, path, cams[0].width, cams[0].height, fps, &err) != VW_OK) {
                vw_cli_fail("render", err.msg);
                goto done;
            }
        }
    }
    if (o->views == VIEWS_DATASET) {
        char views_dir[4200];
        vw_path_join(views_dir, sizeof views_dir, outdir, "views", NULL);
        if (vw_mkdir_p(views_dir, &err) != VW_OK) {
            vw_cli_fail("render", err.msg);
            goto done;
        }
        if (!o->no_compare) {
            vw_path_join(views_dir, sizeof views_dir, outdir, "compare", NULL);
            if (vw_mkdir_p(views_dir, &err) != VW_OK) {
                vw_cli_fail("render", err.msg);
                goto done;
            }
            vw_raster_desc rd = vw_raster_desc_defaults();
            rd.pool = pool;
            if (vw_raster_new(&raster, &rd, &err) == VW_OK) tape = vw_raster_tape_new(raster);
        }
    }
    vw_render_options ro = {.spp = o->spp,
                            .adaptive = o->no_adaptive ? -1 : 1,
                            .ao_samples = o->ao,
                            .no_shadows = o->no_shadows,
                            .lod_pixels = o->lod,
                            .shadow_rays = o->shadow_rays,
                            .ao_rays = o->ao_rays};
    memcpy(ro.up, up, sizeof up);
    vw_progress prog;
    vw_progress_begin(&prog, stderr, "render", tiles, "tiles");
    double t_render = 0;
    long long rays = 0;
    for (int f = 0; f < n; f++) {
        vw_render_stats st;
        if (vw_render_view(rgb, NULL, &st, r, &cams[f], &ro, pool, &prog, &err) != VW_OK) {
            vw_progress_end(&prog, NULL);
            vw_cli_fail("render", err.msg);
            goto done;
        }
        t_render += st.seconds;
        rays += st.rays_primary + st.rays_shadow + st.rays_ao;
        vw_status s = VW_OK;
        if (o->views == VIEWS_ORBIT) {
            char name[64];
            snprintf(name, sizeof name, "frame_%04d.png", f);
            vw_path_join(path, sizeof path, outdir, name, NULL);
            s = vw_render_write_png(path, rgb, cams[f].width, cams[f].height, &err);
            if (s == VW_OK && gif) s = vw_gif_add(gif, rgb, &err);
            if (s == VW_OK && mp4) s = vw_mp4_add(mp4, rgb, &err);
        } else {
            char stem[512], name[600];
            stem_of(stem, sizeof stem, cw.scene.views[f].name);
            snprintf(name, sizeof name, "views/%s.png", stem);
            vw_path_join(path, sizeof path, outdir, name, NULL);
            s = vw_render_write_png(path, rgb, cams[f].width, cams[f].height, &err);
            if (s == VW_OK && tape) {
                float *photo = photo_for(&cw.scene.views[f], &cams[f], o->downscale);
                vw_raster_settings rs = {.sh_degree = cw.splat.sh_degree, .background = {1, 1, 1}, .no_backward = 1};
                vw_raster_out ro_splat;
                vw_camera pin = cams[f];
                pin.dist.active = 0;
                const float *splat = NULL;
                if (vw_raster_forward(raster, &ro_splat, tape, &cw.splat.g, &pin, &rs, &err) == VW_OK)
                    splat = ro_splat.rgb;
                else
                    vw_note("no splat render beside the Veggie World: %s", err.msg);
                uint8_t *cmp = three_across(photo, splat, rgb, cams[f].width, cams[f].height);
                free(photo);
                if (!cmp)
                    s = vw_error_set(&err, VW_ERR_NOMEM, NULL, "no memory for the comparison");
                else {
                    snprintf(name, sizeof name, "compare/%s.png", stem);
                    vw_path_join(path, sizeof path, outdir, name, NULL);
                    s = vw_render_write_png(path, cmp, 3 * cams[f].width, cams[f].height, &err);
                    free(cmp);
                }
            }
        }
        if (s != VW_OK) {
            vw_progress_end(&prog, NULL);
            vw_cli_fail("render", err.msg);
            goto done;
        }
    }
    vw_progress_end(&prog, NULL);
    if (gif) {
        vw_status s = vw_gif_close(gif, &err);
        gif = NULL;
        if (s != VW_OK) {
            vw_cli_fail("render", err.msg);
            goto done;
        }
    }
    if (mp4) {
        vw_status s = vw_mp4_close(mp4, &err);
        mp4 = NULL;
        if (s != VW_OK) {
            vw_cli_fail("render", err.msg);
            goto done;
        }
    }
    snprintf(msg, sizeof msg, "%d %s to %s/ in %.2f s (%.3f s a frame, %.1f Mrays/s)%s%s", n,
             o->views == VIEWS_ORBIT ? "orbit frames" : "dataset views", outdir, t_render, t_render / (n ? n : 1),
             rays / 1e6 / (t_render > 0 ? t_render : 1), anim && o->gif ? ", turntable.gif" : "",
             anim && o->mp4 && vw_ffmpeg_available() ? ", turntable.mp4" : "");
    printf("%s\n", msg);
    /* a run folder's report shows the new renders */
    if (vw_path_is_dir(input) && vw_run_report_write(input, &err) != VW_OK) vw_warn("no report: %s", err.msg);
    rc = 0;
done:
    vw_gif_abort(gif);
    vw_mp4_abort(mp4);
    vw_raster_tape_free(tape);
    vw_raster_free(raster);
    free(rgb);
    free(cams);
    vw_renderer_free(r);
    vw_run_world_free(&cw);
    vw_pool_free(pool);
    return rc;
}

#define R(field) offsetof(render_cli, field)
#define HIDE VW_OPT_HIDE_DEFAULT
static const vw_opt render_opts[] = {
    {"output", 'o', VW_OPT_STRING, R(out), "OUTDIR", "where frames go (default: INPUT's folder/render)", 0, 0, NULL, 0},
    {"views", 0, VW_OPT_CHOICE, R(views), "KIND", "orbit (turntable) or dataset (the dataset's cameras)",
     .choices = "orbit|dataset"},
    {"frames", 0, VW_OPT_INT, R(frames), "N", "orbit frames (default 60)", 1, 100000, .flags = HIDE},
    {"radius", 0, VW_OPT_FLOAT, R(radius), "R", "orbit radius (default: frame the world)", 0, 1e9, .flags = HIDE},
    {"elevation", 0, VW_OPT_FLOAT, R(elevation), "DEG", "orbit elevation above the horizon (default 20)", -89, 89,
     .flags = HIDE},
    {"fov", 0, VW_OPT_FLOAT, R(fov), "DEG", "orbit vertical field of view (default 40)", 1, 170, .flags = HIDE},
    {"width", 0, VW_OPT_INT, R(width), "W", "orbit frame width (default 512)", 1, 16384, .flags = HIDE},
    {"height", 0, VW_OPT_INT, R(height), "H", "orbit frame height (default 512)", 1, 16384, .flags = HIDE},
    {"downscale", 0, VW_OPT_INT, R(downscale), "F", "dataset views at 1/F of the photos' size", 1, 64, .flags = HIDE},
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
    {"up", 0, VW_OPT_FLOAT3, R(up), "x,y,z", "world up (default: from the dataset's cameras, else +z)", .flags = HIDE},
    {"gif", 0, VW_OPT_FLAG, R(gif), NULL, "also write turntable.gif", 0, 0, NULL, 0},
    {"mp4", 0, VW_OPT_FLAG, R(mp4), NULL, "also write turntable.mp4 (needs ffmpeg)", 0, 0, NULL, 0},
    {"fps", 0, VW_OPT_FLOAT, R(fps), "FPS", "GIF/MP4 frame rate (default 25)", 1, 120, .flags = HIDE},
};
static const vw_opt_group render_groups[] = {VW_OPT_GROUP(render_opts, 0), VW_OPT_GROUP(vw_run_world_opts, R(wo))};

int vw_cmd_render(int argc, char **argv) {
    render_cli o;
    memset(&o, 0, sizeof o);
    vw_run_world_defaults(&o.wo);
    render_cli defaults = o;
    const vw_cmd_spec spec = {"render",
                              "INPUT [options]   (INPUT: a veggie splat .ply or a run folder)",
                              "Render the Veggie World: turntables (PNG, GIF, MP4) or the dataset's views.",
                              render_groups,
                              2,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &o, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    return run(&o, args.positional[0]);
}
