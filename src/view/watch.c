/* watch.c: the run folder as the page sees it: the current splat, its world, the cameras and the
 * state the page polls (view.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cJSON.h>

#include "core/fileio.h"
#include "data/scene_load.h"
#include "data/splat_ply.h"
#include "render/orbit.h"
#include "train/train.h"
#include "view/view_internal.h"

static int stamp_of(vw_view_stamp *s, const char *path) {
    struct stat st;
    memset(s, 0, sizeof *s);
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) return -1;
    s->dev = st.st_dev, s->ino = st.st_ino, s->size = st.st_size;
    s->mtime_ns = (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
    return 0;
}

static int stamp_same(const vw_view_stamp *a, const vw_view_stamp *b) {
    return a->dev == b->dev && a->ino == b->ino && a->size == b->size && a->mtime_ns == b->mtime_ns;
}

/* The Gaussian count a PLY header declares (-1 when it cannot be read). */
static int ply_vertex_count(const char *path) {
    FILE *fp = fopen(path, "rb");
    if (!fp) return -1;
    char head[4097];
    size_t n = fread(head, 1, sizeof head - 1, fp);
    fclose(fp);
    head[n] = 0;
    const char *p = strstr(head, "element vertex ");
    return p ? atoi(p + 15) : -1;
}

/* The caches' folder: RUN/.view, or a fresh temporary one (a single file, a read-only run); made
 * when first needed, so that a run folder stays empty until its trainer has written to it. */
static vw_status make_cache(vw_viewer *v, vw_error *err) {
    if (v->cache[0]) return VW_OK;
    if (v->run[0] && vw_path_join(v->cache, sizeof v->cache, v->run, ".view", NULL) == VW_OK &&
        vw_mkdir_p(v->cache, NULL) == VW_OK && access(v->cache, W_OK) == 0)
        return VW_OK;
    const char *tmp = getenv("TMPDIR");
    snprintf(v->cache, sizeof v->cache, "%s/veggie-view-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    if (!mkdtemp(v->cache)) return vw_error_set(err, VW_ERR_IO, v->cache, "cannot create a cache folder");
    v->cache_is_temp = 1;
    return VW_OK;
}

/* RUN/checkpoint.bin -> cache/checkpoint.ply (the parameters only: a checkpoint holds no
 * vegetable assignment, so the world callback assigns by shape). */
static vw_status convert_checkpoint(vw_viewer *v, const char *ckpt, char *out, size_t size, long *step, int *n,
                                    vw_error *err) {
    vw_trainer t;
    memset(&t, 0, sizeof t);
    vw_status s = make_cache(v, err);
    if (s == VW_OK) s = vw_checkpoint_read(&t, ckpt, err);
    if (s == VW_OK) {
        vw_splat sp;
        memset(&sp, 0, sizeof sp);
        sp.g = t.params;
        sp.sh_degree = v->sh_degree;
        s = vw_path_join(out, size, v->cache, "checkpoint.ply", err);
        if (s == VW_OK) s = vw_splat_write(out, &sp, err);
        *step = t.step, *n = t.params.n;
    }
    vw_trainer_free(&t);
    return s;
}

/* The newest of RUN/splat.ply and RUN/checkpoint.bin (a finished run writes splat.ply last; a
 * running one only checkpoints), or the single input file. Returns 0, or -1 when there is none. */
static int pick_source(const vw_viewer *v, char *path, size_t size, vw_view_stamp *stamp, int *is_checkpoint) {
    *is_checkpoint = 0;
    if (!v->run[0]) {
        snprintf(path, size, "%s", v->file);
        return stamp_of(stamp, path);
    }
    char ply[PATH_MAX], ckpt[PATH_MAX];
    vw_view_stamp sp, sc;
    if (vw_path_join(ply, sizeof ply, v->run, "splat.ply", NULL) != VW_OK ||
        vw_path_join(ckpt, sizeof ckpt, v->run, "checkpoint.bin", NULL) != VW_OK)
        return -1;
    int has_ply = stamp_of(&sp, ply) == 0, has_ckpt = stamp_of(&sc, ckpt) == 0;
    if (!has_ply && !has_ckpt) return -1;
    *is_checkpoint = has_ckpt && (!has_ply || sc.mtime_ns > sp.mtime_ns);
    snprintf(path, size, "%s", *is_checkpoint ? ckpt : ply);
    *stamp = *is_checkpoint ? sc : sp;
    return 0;
}

static void set_error(vw_viewer *v, const char *msg) {
    pthread_mutex_lock(&v->lock);
    snprintf(v->error, sizeof v->error, "%s", msg);
    pthread_mutex_unlock(&v->lock);
}

/* Builds the world of the current splat into the cache; the old one stays on failure. */
static void rebuild_world(vw_viewer *v, const char *splat) {
    if (!v->o.world) return;
    vw_error err;
    if (make_cache(v, &err) != VW_OK) {
        set_error(v, err.msg);
        return;
    }
    char glb[PATH_MAX];
    if (vw_path_join(glb, sizeof glb, v->cache, "world.glb", &err) != VW_OK) {
        set_error(v, err.msg);
        return;
    }
    int n_instances = 0, n_veggies = 0;
    if (v->o.world(v->o.world_user, splat, glb, &n_instances, &n_veggies, &err) != VW_OK) {
        set_error(v, err.msg);
        return;
    }
    pthread_mutex_lock(&v->lock);
    snprintf(v->world, sizeof v->world, "%s", glb);
    v->world_version++;
    v->n_instances = n_instances, v->n_veggies = n_veggies;
    v->error[0] = 0;
    pthread_mutex_unlock(&v->lock);
}

static void late_cameras(vw_viewer *v);

int vw_view_refresh(vw_viewer *v) {
    late_cameras(v);
    char src[PATH_MAX], splat[PATH_MAX];
    vw_view_stamp stamp;
    int is_ckpt;
    if (pick_source(v, src, sizeof src, &stamp, &is_ckpt) != 0) return 0;
    pthread_mutex_lock(&v->lock);
    int same = v->splat_version > 0 && stamp_same(&stamp, &v->source);
    pthread_mutex_unlock(&v->lock);
    if (same) return 0;
    long step = -1;
    int n = -1;
    vw_error err;
    if (is_ckpt) {
        if (convert_checkpoint(v, src, splat, sizeof splat, &step, &n, &err) != VW_OK) {
            set_error(v, err.msg);
            pthread_mutex_lock(&v->lock);
            v->source = stamp; /* not again until it changes */
            pthread_mutex_unlock(&v->lock);
            return 0;
        }
    } else {
        snprintf(splat, sizeof splat, "%s", src);
        n = ply_vertex_count(splat);
    }
    pthread_mutex_lock(&v->lock);
    v->source = stamp;
    snprintf(v->splat, sizeof v->splat, "%s", splat);
    v->splat_version++;
    v->step = step, v->n_gaussians = n;
    v->splat_kind = is_ckpt ? "checkpoint" : v->run[0] ? "splat.ply" : "file";
    v->error[0] = 0;
    pthread_mutex_unlock(&v->lock);
    rebuild_world(v, splat);
    return 1;
}

static cJSON *float_array(const double *x, int n) {
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < n; i++)
        cJSON_AddItemToArray(a, cJSON_CreateNumber(x[i]));
    return a;
}

static cJSON *view_json(const vw_scene *scene, int i) {
    const vw_camera *c = &scene->views[i].cam;
    cJSON *o = cJSON_CreateObject();
    const char *name = strrchr(scene->views[i].name, '/');
    cJSON_AddStringToObject(o, "name", name ? name + 1 : scene->views[i].name);
    cJSON_AddStringToObject(o, "split", vw_split_name[scene->views[i].split]);
    cJSON_AddNumberToObject(o, "width", c->width);
    cJSON_AddNumberToObject(o, "height", c->height);
    const double k[4] = {c->fx, c->fy, c->cx, c->cy};
    cJSON_AddItemToObject(o, "fx_fy_cx_cy", float_array(k, 4));
    cJSON_AddItemToObject(o, "R", float_array(c->R, 9));
    cJSON_AddItemToObject(o, "t", float_array(c->t, 3));
    return o;
}

/* The dataset: --data, else the run's config.json "data"; also the SH degree the run trains to. */
static const char *run_config(vw_viewer *v, char *data, size_t size) {
    v->sh_degree = 3;
    if (!v->run[0]) return v->o.data;
    char path[PATH_MAX], *text = NULL;
    size_t n;
    if (vw_path_join(path, sizeof path, v->run, "config.json", NULL) != VW_OK) return v->o.data;
    if (vw_read_file(&text, &n, path, 1 << 20, NULL) != VW_OK) return v->o.data;
    cJSON *root = cJSON_Parse(text);
    free(text);
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(root, "data");
    const cJSON *sh = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(root, "options"), "sh-degree");
    if (cJSON_IsNumber(sh) && sh->valueint >= 0 && sh->valueint <= 3) v->sh_degree = sh->valueint;
    const char *out = v->o.data;
    if (!out && cJSON_IsString(d) && vw_path_is_dir(d->valuestring) + vw_path_is_file(d->valuestring) > 0) {
        snprintf(data, size, "%s", d->valuestring);
        out = data;
    }
    cJSON_Delete(root);
    return out;
}

/* The cameras' JSON and up axis of a loaded scene. */
static char *cameras_json(float up_out[3], const vw_scene *scene, const char *data) {
    float upf[3] = {0, 0, 1};
    cJSON *root = cJSON_CreateObject(), *views = cJSON_AddArrayToObject(root, "views");
    if (scene) {
        vw_camera *cams = malloc((size_t)(scene->n_views > 0 ? scene->n_views : 1) * sizeof *cams);
        if (!cams) {
            cJSON_Delete(root);
            return NULL;
        }
        for (int i = 0; i < scene->n_views; i++)
            cams[i] = scene->views[i].cam;
        (void)vw_cameras_up(upf, cams, scene->n_views, NULL); /* none: +z stays */
        free(cams);
        for (int i = 0; i < scene->n_views; i++)
            cJSON_AddItemToArray(views, view_json(scene, i));
        cJSON_AddStringToObject(root, "data", data);
    }
    const double up[3] = {upf[0], upf[1], upf[2]};
    cJSON_AddItemToObject(root, "up", float_array(up, 3));
    char *text = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    memcpy(up_out, upf, sizeof upf);
    return text;
}

vw_status vw_view_load_cameras(vw_viewer *v, vw_error *err) {
    char buf[PATH_MAX];
    const char *data = run_config(v, buf, sizeof buf);
    vw_scene scene;
    memset(&scene, 0, sizeof scene);
    if (data) {
        vw_status s = vw_scene_load(&scene, data, NULL, err);
        if (s != VW_OK) return s;
    }
    float up[3];
    char *json = cameras_json(up, data ? &scene : NULL, data);
    if (!json) {
        if (data) vw_scene_free(&scene);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the cameras' JSON");
    }
    pthread_mutex_lock(&v->lock);
    char *old = v->cameras_json;
    v->cameras_json = json;
    memcpy(v->up, up, sizeof up);
    if (data) v->scene = scene, v->has_scene = 1;
    pthread_mutex_unlock(&v->lock);
    free(old);
    return VW_OK;
}

/* A run started after the server: its config.json (and so its dataset) appears later. */
static void late_cameras(vw_viewer *v) {
    if (v->has_scene || !v->run[0] || v->o.data) return;
    char path[PATH_MAX];
    vw_view_stamp st;
    if (vw_path_join(path, sizeof path, v->run, "config.json", NULL) != VW_OK || stamp_of(&st, path) != 0 ||
        stamp_same(&st, &v->config))
        return;
    v->config = st;
    vw_error err;
    if (vw_view_load_cameras(v, &err) != VW_OK) set_error(v, err.msg);
}

char *vw_view_state_json(vw_viewer *v) {
    cJSON *o = cJSON_CreateObject();
    pthread_mutex_lock(&v->lock);
    cJSON_AddStringToObject(o, "mode", v->run[0] ? "run" : "file");
    cJSON_AddNumberToObject(o, "splat_version", v->splat_version);
    cJSON_AddNumberToObject(o, "world_version", v->world_version);
    cJSON_AddStringToObject(o, "splat_kind", v->splat_kind ? v->splat_kind : "none");
    cJSON_AddNumberToObject(o, "step", (double)v->step);
    cJSON_AddNumberToObject(o, "gaussians", v->n_gaussians);
    cJSON_AddNumberToObject(o, "instances", v->n_instances);
    cJSON_AddNumberToObject(o, "veggies", v->n_veggies);
    cJSON_AddBoolToObject(o, "has_world", v->o.world != NULL);
    cJSON_AddBoolToObject(o, "has_cameras", v->has_scene && v->scene.n_views > 0);
    cJSON_AddBoolToObject(o, "has_metrics", v->run[0] != 0);
    cJSON_AddStringToObject(o, "world_options", v->o.world_label ? v->o.world_label : "");
    cJSON_AddStringToObject(o, "error", v->error);
    const double up[3] = {v->up[0], v->up[1], v->up[2]};
    pthread_mutex_unlock(&v->lock);
    cJSON_AddItemToObject(o, "up", float_array(up, 3));
    char *text = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    return text;
}
