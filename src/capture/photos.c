/* photos.c: the input stage for a folder of photos: each JPEG or PNG copied into images/, a JPEG
 * stored sideways (EXIF orientation 2-8) decoded, turned upright and written again, since neither
 * COLMAP 3.8 nor our loader reads the orientation. The rewritten JPEG loses its EXIF block, so
 * COLMAP takes no focal length from it (it starts from 1.2 x the longer side, as for any photo
 * without EXIF, and refines it). */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <stb_image.h>
#include <stb_image_write.h>

#include "capture/capture_internal.h"
#include "capture/exif.h"
#include "core/fileio.h"
#include "data/image.h"

enum { JPEG_QUALITY = 95, MAX_PHOTO_BYTES = 512 << 20 };

static int is_photo_name(const char *name) {
    return name[0] != '.' &&
           (vw_path_has_ext(name, "jpg") || vw_path_has_ext(name, "jpeg") || vw_path_has_ext(name, "png"));
}

static int cmp_names(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The photo file names in dir, sorted (caller frees each and the array). */
static vw_status list_photos(char ***out, int *n_out, const char *dir, vw_error *err) {
    *out = NULL;
    *n_out = 0;
    DIR *d = opendir(dir);
    if (!d) return vw_error_set(err, VW_ERR_IO, dir, "cannot open the folder");
    int n = 0, cap = 0;
    char **names = NULL;
    vw_status s = VW_OK;
    for (struct dirent *e; s == VW_OK && (e = readdir(d));) {
        if (!is_photo_name(e->d_name)) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char **grown = realloc(names, (size_t)cap * sizeof *names);
            if (!grown)
                s = vw_error_set(err, VW_ERR_NOMEM, dir, "too many files");
            else
                names = grown;
        }
        if (s == VW_OK && !(names[n++] = strdup(e->d_name))) s = vw_error_set(err, VW_ERR_NOMEM, dir, "names");
    }
    closedir(d);
    if (s == VW_OK) qsort(names, (size_t)n, sizeof *names, cmp_names);
    *out = names;
    *n_out = n;
    return s;
}

static void stb_to_file(void *ctx, void *data, int size) {
    fwrite(data, 1, (size_t)size, (FILE *)ctx);
}

/* Decodes a JPEG, turns it upright and writes it as a JPEG to dst (atomically). */
static vw_status write_upright(const char *dst, const char *src, const uint8_t *bytes, size_t n, int orientation,
                               vw_error *err) {
    int w, h, ch;
    uint8_t *px = stbi_load_from_memory(bytes, (int)n, &w, &h, &ch, 3);
    if (!px) return vw_error_set(err, VW_ERR_FORMAT, src, "cannot decode: %s", stbi_failure_reason());
    int ow, oh;
    vw_orientation_size(&ow, &oh, w, h, orientation);
    uint8_t *up = malloc((size_t)w * h * 3);
    if (!up) {
        stbi_image_free(px);
        return vw_error_set(err, VW_ERR_NOMEM, src, "cannot allocate %dx%d", w, h);
    }
    vw_orientation_apply(up, px, w, h, 3, orientation);
    stbi_image_free(px);
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, dst, err);
    if (s == VW_OK && !stbi_write_jpg_to_func(stb_to_file, f.fp, ow, oh, 3, up, JPEG_QUALITY)) {
        vw_atomic_abort(&f);
        s = vw_error_set(err, VW_ERR_IO, dst, "cannot encode the upright JPEG");
    } else if (s == VW_OK) {
        s = vw_atomic_commit(&f, err);
    }
    free(up);
    return s;
}

/* One photo into images/: copied, or turned upright. Sets *focal from its EXIF when still 0. */
static vw_status take_photo(vw__capture *c, const char *dir, const char *name, int *n_turned, vw_error *err) {
    char src[VW_PATH_MAX], dst[VW_PATH_MAX];
    vw_status s = vw_path_join(src, sizeof src, dir, name, err);
    if (s == VW_OK) s = vw_path_join(dst, sizeof dst, c->images, name, err);
    if (s != VW_OK) return s;
    char *bytes;
    size_t n;
    s = vw_read_file(&bytes, &n, src, MAX_PHOTO_BYTES, err);
    if (s != VW_OK) return s;
    vw_exif ex;
    vw_exif_parse(&ex, (const uint8_t *)bytes, n);
    if (!c->focal_35mm) c->focal_35mm = ex.focal_35mm;
    if (ex.orientation != 1) {
        s = write_upright(dst, src, (const uint8_t *)bytes, n, ex.orientation, err);
        ++*n_turned;
    } else {
        s = vw_write_file(dst, bytes, n, err);
    }
    free(bytes);
    return s;
}

vw_status vw__capture_photos(vw__capture *c, const char *dir, vw_error *err) {
    char **names;
    int n;
    vw_status s = list_photos(&names, &n, dir, err);
    if (s == VW_OK && n < 2)
        s = vw_error_set(err, VW_ERR_VALUE, dir,
                         "has %d photos (JPEG or PNG); structure from motion needs at least 2, "
                         "and 20 or more around the subject work well",
                         n);
    vw_progress p;
    vw_progress_begin(&p, c->o->progress, "photos", n, "photos");
    int turned = 0;
    for (int i = 0; s == VW_OK && i < n; i++) {
        s = take_photo(c, dir, names[i], &turned, err);
        vw_progress_update(&p, i + 1, NULL);
    }
    char extra[64];
    snprintf(extra, sizeof extra, "%d turned upright", turned);
    if (s == VW_OK) vw_progress_end(&p, extra);
    for (int i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return s == VW_OK ? vw__capture_list_images(c, err) : s;
}
