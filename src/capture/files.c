/* files.c: the folder work of veggie process: listing images/, removing a tree, copying. */
#define _XOPEN_SOURCE 700
#include <dirent.h>
#include <errno.h>
#include <ftw.h>
#include <stdlib.h>
#include <string.h>

#include "capture/capture_internal.h"
#include "core/fileio.h"
#include "data/image.h"

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st, (void)flag, (void)ftw;
    return remove(path) != 0 && errno != ENOENT ? -1 : 0;
}

vw_status vw__remove_tree(const char *path, vw_error *err) {
    if (!vw_path_is_dir(path) && !vw_path_is_file(path)) return VW_OK;
    if (nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0)
        return vw_error_set(err, VW_ERR_IO, path, "cannot remove: %s", strerror(errno));
    return VW_OK;
}

vw_status vw__copy_file(const char *dst, const char *src, vw_error *err) {
    char *data;
    size_t n;
    vw_status s = vw_read_file(&data, &n, src, 0, err);
    if (s != VW_OK) return s;
    s = vw_write_file(dst, data, n, err);
    free(data);
    return s;
}

static int cmp_names(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int is_image_name(const char *name) {
    return name[0] != '.' &&
           (vw_path_has_ext(name, "jpg") || vw_path_has_ext(name, "jpeg") || vw_path_has_ext(name, "png"));
}

vw_status vw__capture_list_images(vw__capture *c, vw_error *err) {
    DIR *d = opendir(c->images);
    if (!d) return vw_error_set(err, VW_ERR_IO, c->images, "cannot open the folder");
    int cap = 0;
    vw_status s = VW_OK;
    for (struct dirent *e; s == VW_OK && (e = readdir(d));) {
        if (!is_image_name(e->d_name)) continue;
        if (c->n_images == cap) {
            cap = cap ? 2 * cap : 64;
            char **grown = realloc(c->names, (size_t)cap * sizeof *c->names);
            if (!grown) {
                s = vw_error_set(err, VW_ERR_NOMEM, c->images, "too many files");
                break;
            }
            c->names = grown;
        }
        if (!(c->names[c->n_images] = strdup(e->d_name)))
            s = vw_error_set(err, VW_ERR_NOMEM, c->images, "names");
        else
            c->n_images++;
    }
    closedir(d);
    if (s != VW_OK) return s;
    qsort(c->names, (size_t)c->n_images, sizeof *c->names, cmp_names);
    c->same_size = 1;
    int w0 = 0, h0 = 0;
    for (int i = 0; s == VW_OK && i < c->n_images; i++) {
        char path[VW_PATH_MAX];
        int w, h;
        s = vw_path_join(path, sizeof path, c->images, c->names[i], err);
        if (s == VW_OK) s = vw_image_read_size(&w, &h, path, err);
        if (i == 0) w0 = w, h0 = h;
        if (w != w0 || h != h0) c->same_size = 0;
    }
    return s;
}
