/* run_folder.c: the run-folder rules (run_folder.h). */
#include "pipeline/run_folder.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"

/* The files a run's stages write, removed before a new run goes into an earlier one's folder. */
static const char *const run_files[] = {"checkpoint.bin",   "metrics.csv",  "splat.ply",  "eval.json",
                                        "veggie_eval.json", "timings.json", "report.html"};
/* The folders of held-out PNGs. */
static const char *const png_folders[] = {"eval", "eval_veggie"};

/* 1 when dir has an entry besides . and .. and veggie view's cache (.view: a viewer opened on an
 * empty folder waits there for the run a train into it starts). */
static int has_entries(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return 0;
    struct dirent *e;
    int any = 0;
    while (!any && (e = readdir(d)))
        any = strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0 && strcmp(e->d_name, ".view") != 0;
    closedir(d);
    return any;
}

vw_run_state vw_run_state_of(const char *dir) {
    char path[VW_PATH_MAX];
    if (!vw_path_is_dir(dir)) return access(dir, F_OK) == 0 ? VW_RUN_NOT_A_RUN : VW_RUN_ABSENT;
    if (vw_path_join(path, sizeof path, dir, "config.json", NULL) != 0 || !vw_path_is_file(path))
        return has_entries(dir) ? VW_RUN_NOT_A_RUN : VW_RUN_ABSENT;
    if (vw_path_join(path, sizeof path, dir, "splat.ply", NULL) != 0 || !vw_path_is_file(path)) return VW_RUN_STARTED;
    return VW_RUN_TRAINED;
}

vw_status vw_run_check(const char *dir, vw_error *err) {
    if (!vw_path_is_dir(dir)) {
        if (access(dir, F_OK) == 0)
            return vw_error_set(err, VW_ERR_IO, dir, "not a run folder but a file (%s)", VW_RUN_FOLDER_HOLDS);
        return vw_error_set(err, VW_ERR_IO, dir, "no such run folder (%s)", VW_RUN_FOLDER_HOLDS);
    }
    vw_run_state s = vw_run_state_of(dir);
    if (s == VW_RUN_STARTED || s == VW_RUN_TRAINED) return VW_OK;
    return vw_error_set(err, VW_ERR_IO, dir, "not a run folder: it has no config.json (%s)", VW_RUN_FOLDER_HOLDS);
}

vw_status vw_run_check_new(const char *dir, vw_error *err) {
    if (vw_run_state_of(dir) != VW_RUN_NOT_A_RUN) return VW_OK;
    if (!vw_path_is_dir(dir)) return vw_error_set(err, VW_ERR_IO, dir, "exists and is not a folder");
    return vw_error_set(err, VW_ERR_IO, dir,
                        "is a folder of other files, not a run (no config.json): a new run goes into an empty or new "
                        "folder, or an earlier run's (%s)",
                        VW_RUN_FOLDER_HOLDS);
}

static vw_status remove_file(const char *path, vw_error *err) {
    if (unlink(path) == 0 || errno == ENOENT) return VW_OK;
    return vw_error_set(err, VW_ERR_IO, path, "cannot remove: %s", strerror(errno));
}

vw_status vw_run_clear_pngs(const char *dir, vw_error *err) {
    DIR *d = opendir(dir);
    if (!d) return VW_OK;
    struct dirent *e;
    vw_status s = VW_OK;
    char path[VW_PATH_MAX];
    while (s == VW_OK && (e = readdir(d)))
        if (vw_path_has_ext(e->d_name, "png") && (s = vw_path_join(path, sizeof path, dir, e->d_name, err)) == VW_OK)
            s = remove_file(path, err);
    closedir(d);
    return s;
}

vw_status vw_run_clear_outputs(const char *dir, vw_error *err) {
    char path[VW_PATH_MAX];
    vw_status s = VW_OK;
    for (size_t i = 0; s == VW_OK && i < sizeof run_files / sizeof run_files[0]; i++)
        if ((s = vw_path_join(path, sizeof path, dir, run_files[i], err)) == VW_OK) s = remove_file(path, err);
    for (size_t i = 0; s == VW_OK && i < sizeof png_folders / sizeof png_folders[0]; i++)
        if ((s = vw_path_join(path, sizeof path, dir, png_folders[i], err)) == VW_OK) s = vw_run_clear_pngs(path, err);
    return s;
}

void vw_run_remove_stale_temporaries(const char *dir, FILE *log) {
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *tmp = strstr(e->d_name, ".tmp.");
        if (!tmp) continue;
        char *end;
        long pid = strtol(tmp + 5, &end, 10);
        if (*end || pid <= 0 || pid == (long)getpid() || kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue;
        char path[VW_PATH_MAX];
        if (vw_path_join(path, sizeof path, dir, e->d_name, NULL) == 0 && unlink(path) == 0 && log)
            fprintf(log, "veggie train: removed %s, left by an interrupted write\n", path);
    }
    closedir(d);
}

vw_status vw_run_config_read(vw_run_config *c, const char *dir, vw_error *err) {
    memset(c, 0, sizeof *c);
    vw_status s = vw_run_check(dir, err);
    if (s == VW_OK) s = vw_path_join(c->path, sizeof c->path, dir, "config.json", err);
    char *text = NULL;
    size_t size;
    if (s == VW_OK) s = vw_read_file(&text, &size, c->path, 16u << 20, err);
    if (s != VW_OK) return s;
    c->root = cJSON_Parse(text);
    free(text);
    const cJSON *data = cJSON_GetObjectItemCaseSensitive(c->root, "data");
    c->options = cJSON_GetObjectItemCaseSensitive(c->root, "options");
    if (!cJSON_IsString(data) || !cJSON_IsObject(c->options)) {
        vw_run_config_free(c);
        return vw_error_set(err, VW_ERR_FORMAT, c->path, "not a run's config.json (no \"data\" and \"options\")");
    }
    c->data = data->valuestring;
    return VW_OK;
}

void vw_run_config_free(vw_run_config *c) {
    cJSON_Delete(c->root);
    c->root = NULL;
    c->options = NULL;
    c->data = NULL;
}

vw_status vw_run_assets(char *spec, size_t size, const char *dir, vw_error *err) {
    spec[0] = 0;
    if (!dir || !vw_path_is_dir(dir) || vw_run_state_of(dir) < VW_RUN_STARTED) return VW_OK;
    vw_run_config rc;
    vw_status s = vw_run_config_read(&rc, dir, err);
    if (s != VW_OK) return s;
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(rc.options, "assets");
    if (cJSON_IsNull(a)) a = NULL; /* trained with the built-in pantry */
    if (a && !cJSON_IsString(a))
        s = vw_error_set(err, VW_ERR_FORMAT, rc.path, "\"assets\" is not a string");
    else if (a && (size_t)snprintf(spec, size, "%s", a->valuestring) >= size)
        s = vw_error_set(err, VW_ERR_ARG, rc.path, "\"assets\" is %zu bytes, more than the %zu allowed",
                         strlen(a->valuestring), size - 1);
    if (s != VW_OK) spec[0] = 0;
    vw_run_config_free(&rc);
    return s;
}

void vw_assets_canonical(char *out, size_t size, const char *spec) {
    if (!spec || !spec[0]) spec = "builtin";
    const char *dir = strncmp(spec, "kenney:", 7) == 0 ? spec + 7 : spec;
    char abs[PATH_MAX];
    if (strncmp(spec, "builtin", 7) == 0 || !realpath(dir, abs))
        snprintf(out, size, "%s", spec);
    else
        snprintf(out, size, "%s%s", dir == spec ? "" : "kenney:", abs);
}

int vw_assets_same(const char *a, const char *b) {
    char ca[PATH_MAX + 8], cb[PATH_MAX + 8];
    vw_assets_canonical(ca, sizeof ca, a);
    vw_assets_canonical(cb, sizeof cb, b);
    return strcmp(ca, cb) == 0;
}

vw_status vw_run_check_room(const char *dir, size_t room, vw_error *err) {
    size_t n = strlen(dir);
    if (n + room < VW_PATH_MAX) return VW_OK;
    return vw_error_set(err, VW_ERR_ARG, dir,
                        "path is %zu bytes: the files under it need %zu more, within the %d a path may have", n, room,
                        VW_PATH_MAX - 1);
}
