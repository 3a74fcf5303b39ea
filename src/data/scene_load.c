/* scene_load.c: which reader a dataset path needs. */
#include "data/scene_load.h"

#include <string.h>

#include "core/fileio.h"
#include "data/colmap.h"
#include "data/transforms_json.h"

static int has_transforms(const char *dir) {
    static const char *const names[] = {"transforms.json", "transforms_train.json", "transforms_val.json",
                                        "transforms_test.json"};
    char p[VW_PATH_MAX];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (vw_path_join(p, sizeof p, dir, names[i], NULL) == VW_OK && (vw_path_is_file(p) || vw_path_is_dir(p)))
            return 1; /* a folder in its place is reported by the reader */
    return 0;
}

/* A COLMAP model here, in sparse/0 or in sparse (what vw_colmap_load looks for). */
static int has_colmap(const char *dir) {
    static const char *const names[] = {"cameras.bin",          "cameras.txt",        "sparse/0/cameras.bin",
                                        "sparse/0/cameras.txt", "sparse/cameras.bin", "sparse/cameras.txt"};
    char p[VW_PATH_MAX];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (vw_path_join(p, sizeof p, dir, names[i], NULL) == VW_OK && vw_path_is_file(p)) return 1;
    return 0;
}

static int is_colmap_file(const char *path) {
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    return strcmp(base, "cameras.bin") == 0 || strcmp(base, "cameras.txt") == 0 || strcmp(base, "images.bin") == 0 ||
           strcmp(base, "images.txt") == 0;
}

int vw_scene_is_dataset(const char *path) {
    if (vw_path_has_ext(path, "json")) return vw_path_is_file(path) || vw_path_is_dir(path);
    if (vw_path_is_file(path)) return is_colmap_file(path);
    return vw_path_is_dir(path) && (has_transforms(path) || has_colmap(path));
}

vw_status vw_scene_load(vw_scene *scene, const char *path, const vw_scene_options *opt, vw_error *err) {
    memset(scene, 0, sizeof *scene);
    if (vw_path_is_file(path) || (vw_path_is_dir(path) && vw_path_has_ext(path, "json"))) {
        if (vw_path_has_ext(path, "json")) return vw_transforms_load(scene, path, opt, err);
        if (is_colmap_file(path)) { /* a file of the model: load its folder */
            char dir[VW_PATH_MAX];
            vw_status s = vw_path_dirname(dir, sizeof dir, path, err);
            return s != VW_OK ? s : vw_colmap_load(scene, dir, opt, err);
        }
        return vw_error_set(err, VW_ERR_UNSUPPORTED, path,
                            "not a dataset: expected a transforms.json file, a COLMAP model or a dataset folder");
    }
    if (!vw_path_is_dir(path)) return vw_error_set(err, VW_ERR_IO, path, "no such file or folder");
    if (has_transforms(path)) return vw_transforms_load(scene, path, opt, err);
    if (has_colmap(path)) return vw_colmap_load(scene, path, opt, err);
    return vw_error_set(err, VW_ERR_FORMAT, path,
                        "no dataset found: expected transforms.json, transforms_{train,val,test}.json, or a COLMAP "
                        "model (cameras.bin/.txt here, in sparse/0 or in sparse)");
}
