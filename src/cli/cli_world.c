/* cli_world.c: INPUT -> world for `veggie render` and `veggie export` (cli_world.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_world.h"
#include "cli/commands.h"
#include "core/csv.h"
#include "core/fileio.h"
#include "core/math3.h"
#include "data/scene_load.h"
#include "render/orbit.h"
#include "render/auto_k.h"
#include "veggie/regularizer.h"

void vw_cli_world_options_init(vw_cli_world_options *o) {
    memset(o, 0, sizeof *o);
    o->opacity_min = VW_CLI_OPACITY_MIN_DEFAULT;
}

static int fail(const char *cmd, vw_error *err, const char *where) {
    if (where) vw_error_prefix(err, where);
    return vw_cli_fail(cmd, err->msg);
}

static int resolve_input(char *out, size_t size, const char *input) {
    if (vw_path_is_dir(input)) {
        static const char *const names[] = {"splat.ply", "veggie.ply"};
        for (int i = 0; i < 2; i++)
            if (vw_path_join(out, size, input, names[i], NULL) == 0 && vw_path_is_file(out)) return 0;
        return -1;
    }
    snprintf(out, size, "%s", input);
    return vw_path_is_file(out) ? 0 : -1;
}

/* Vegetables for a splat without them, by shape with the default options (as `veggie veggify`). */
static vw_status assign_by_shape(vw_splat *sp, const vw_catalog *c, vw_pool *pool, vw_error *err) {
    vw_veggie_options vo;
    vw_veggie_options_default(&vo);
    vw_assignment_free(&sp->assign); /* a splat may carry a permutation without a vegetable */
    vw_status s = vw_assignment_reserve(&sp->assign, 1, err);
    return s == VW_OK ? vw_veggie_assign_once(&sp->assign, NULL, NULL, &sp->g, c, &vo, pool, err) : s;
}

int vw_cli_world_load(vw_cli_world *cw, const char *cmd, const char *input, const vw_cli_world_options *o,
                      vw_pool *pool, FILE *log) {
    memset(cw, 0, sizeof *cw);
    cw->up[2] = 1;
    vw_error err;
    char msg[VW_PATH_MAX + VW_ERROR_MSG_SIZE]; /* a path and a message about it */
    vw_select_options so;
    memset(&so, 0, sizeof so);
    so.opacity_min = o->opacity_min;
    so.size_min = o->size_min, so.size_max = o->size_max;
    so.max_instances = o->max_instances;
    so.isolate = o->isolate, so.isolate_radius = o->isolate_radius;
    if (o->crop) {
        float b[6];
        if (vw_csv_parse_floats(b, 6, o->crop, NULL) != VW_OK) {
            snprintf(msg, sizeof msg, "--crop wants six numbers x0,y0,z0,x1,y1,z1, got \"%s\"", o->crop);
            return vw_cli_fail(cmd, msg);
        }
        so.has_crop = 1;
        memcpy(so.crop_lo, b, 3 * sizeof *b), memcpy(so.crop_hi, b + 3, 3 * sizeof *b);
    }
    if (o->obox) {
        float b[9];
        if (vw_csv_parse_floats(b, 9, o->obox, NULL) != VW_OK || !(b[6] > 0 && b[7] > 0 && b[8] > 0)) {
            snprintf(msg, sizeof msg,
                     "--obox wants nine numbers cx,cy,cz,rx,ry,rz,hx,hy,hz (half sizes > 0), got \"%s\"", o->obox);
            return vw_cli_fail(cmd, msg);
        }
        so.has_obox = 1;
        memcpy(so.obox_center, b, 3 * sizeof *b);
        vw_mat3_from_euler_deg(so.obox_rot, b + 3);
        memcpy(so.obox_half, b + 6, 3 * sizeof *b);
    }
    if (resolve_input(cw->input, sizeof cw->input, input) != 0) {
        snprintf(msg, sizeof msg, "%s: no such file (expected a veggie splat .ply, or a run folder with splat.ply)",
                 input);
        return vw_cli_fail(cmd, msg);
    }
    if (vw_splat_read(&cw->splat, cw->input, &err) != VW_OK) return fail(cmd, &err, NULL);
    vw_status s =
        o->assets ? vw_catalog_load_assets(&cw->catalog, o->assets, &err) : vw_catalog_builtin(&cw->catalog, &err);
    if (s != VW_OK) return fail(cmd, &err, NULL);
    if (o->data) {
        if (vw_scene_load(&cw->scene, o->data, NULL, &err) != VW_OK) return fail(cmd, &err, NULL);
        cw->has_scene = 1;
        vw_camera *cams = malloc((size_t)(cw->scene.n_views > 0 ? cw->scene.n_views : 1) * sizeof *cams);
        if (!cams) return vw_cli_fail(cmd, "no memory");
        for (int i = 0; i < cw->scene.n_views; i++)
            cams[i] = cw->scene.views[i].cam;
        vw_cameras_up(cw->up, cams, cw->scene.n_views);
        free(cams);
    } else if (o->isolate && log) {
        fprintf(log, "note: --isolate without --data: no cameras, so only floaters are removed\n");
    }
    vw_gaussians *g = &cw->splat.g;
    if (!cw->splat.assign.veggie) {
        /* A plain 3DGS splat: assign vegetables by shape now, as `veggie veggify` would. */
        if (log)
            fprintf(log, "note: %s has no veggie field: assigning vegetables by shape (veggie veggify does the same)\n",
                    cw->input);
        if (assign_by_shape(&cw->splat, &cw->catalog, pool, &err) != VW_OK) return vw_cli_fail(cmd, err.msg);
    }
    const vw_camera *cams = NULL;
    vw_camera *cam_buf = NULL;
    if (cw->has_scene && cw->scene.n_views > 0) {
        cam_buf = malloc((size_t)cw->scene.n_views * sizeof *cam_buf);
        if (!cam_buf) return vw_cli_fail(cmd, "no memory");
        for (int i = 0; i < cw->scene.n_views; i++)
            cam_buf[i] = cw->scene.views[i].cam;
        cams = cam_buf;
    }
    int *keep = malloc((size_t)(g->n > 0 ? g->n : 1) * sizeof *keep), n_keep = 0;
    if (!keep) {
        free(cam_buf);
        return vw_cli_fail(cmd, "no memory");
    }
    s = vw_select(keep, &n_keep, &cw->sel, g, &cw->splat.assign, cams, cams ? cw->scene.n_views : 0, &so, &err);
    free(cam_buf);
    if (s != VW_OK) {
        free(keep);
        return fail(cmd, &err, NULL);
    }
    cw->k = o->k > 0 ? o->k : VW_K_DEFAULT;
    const vw_world_source src = {g, &cw->splat.assign, keep, n_keep, &cw->catalog};
    if (o->auto_k) {
        if (!cw->has_scene || cw->scene.n_views == 0) {
            free(keep);
            return vw_cli_fail(
                cmd, "--auto-k needs --data DATA (it compares with the splat's alpha on the dataset's views)");
        }
        vw_camera *vc = malloc((size_t)cw->scene.n_views * sizeof *vc);
        if (!vc) {
            free(keep);
            return vw_cli_fail(cmd, "no memory");
        }
        for (int i = 0; i < cw->scene.n_views; i++)
            vc[i] = cw->scene.views[i].cam;
        double mis = 0;
        vw_auto_k_options ko;
        vw_auto_k_defaults(&ko);
        ko.mode = (vw_scale_mode)o->scale_mode;
        s = vw_auto_k(&cw->k, &mis, &src, vc, cw->scene.n_views, &ko, pool, &err);
        free(vc);
        if (s != VW_OK) {
            free(keep);
            return fail(cmd, &err, NULL);
        }
        if (log)
            fprintf(log, "automatic k: %.3f (mean |coverage - alpha| %.4f on the dataset's views)\n", (double)cw->k,
                    mis);
    }
    vw_build_options bo = {cw->k, (vw_scale_mode)o->scale_mode};
    int skipped = 0;
    s = vw_world_build(&cw->world, &skipped, &src, &bo, &err);
    free(keep);
    if (s != VW_OK) return fail(cmd, &err, cw->input);
    if (log) {
        const vw_select_stats *t = &cw->sel;
        fprintf(log, "%s: %d Gaussians -> %d instances of %d vegetables (k %.2f, %s scale, mean distortion %.2f)\n",
                cw->input, t->n_in, cw->world.n, cw->catalog.n, (double)cw->k, vw_scale_mode_name[o->scale_mode],
                cw->world.mean_distortion);
        fprintf(log, "  dropped: %d no vegetable, %d opacity < %.3g, %d crop, %d size, %d over budget, %d non-finite\n",
                t->n_no_veggie, t->n_opacity, (double)o->opacity_min, t->n_crop, t->n_size, t->n_budget, skipped);
        if (o->isolate) {
            fprintf(log,
                    "  isolation dropped: %d seen by under half the views, %d outside the subject's sphere, "
                    "%d on or behind the background plane, %d in small separate pieces, %d floaters\n",
                    t->iso.n_unseen, t->iso.n_region, t->iso.n_background, t->iso.n_pieces, t->iso.n_outlier);
            if (t->iso.radius > 0)
                fprintf(log, "  isolation: centre (%.3f, %.3f, %.3f) from %d central surface hits, radius %.3f%s\n",
                        (double)t->iso.center[0], (double)t->iso.center[1], (double)t->iso.center[2], t->iso.n_hits,
                        (double)t->iso.radius, t->iso.has_plane ? "" : ", no background plane");
            else if (cw->has_scene)
                fprintf(log,
                        "  isolation: only %d surface hits in the views' centres, too few for the subject's extent: "
                        "no sphere, no plane (--isolate-radius R sets one about the cameras' look-at point)\n",
                        t->iso.n_hits);
            if (t->iso.has_plane)
                fprintf(log, "  isolation: background plane %.3f x + %.3f y + %.3f z + %.3f = 0\n",
                        (double)t->iso.plane[0], (double)t->iso.plane[1], (double)t->iso.plane[2],
                        (double)t->iso.plane[3]);
        }
    }
    if (cw->world.n == 0) {
        snprintf(msg, sizeof msg, "%s: no Gaussian is left after selection (see the counts above)", cw->input);
        return vw_cli_fail(cmd, msg);
    }
    return 0;
}

void vw_cli_world_free(vw_cli_world *cw) {
    vw_world_free(&cw->world);
    vw_splat_free(&cw->splat);
    vw_catalog_free(&cw->catalog);
    if (cw->has_scene) vw_scene_free(&cw->scene);
}
