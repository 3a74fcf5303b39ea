/* frames_assemble.c: a folder of rendered frames joined into a GIF and an MP4 (frames_out.h), for
 * turntables whose frames were rendered in pieces (veggie render --frame-range, a render farm). */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/image.h"
#include "report/frames_out.h"

/* The highest N of dir/frame_NNNN.png, or -1 when there is none. */
static int last_frame(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return -1;
    int last = -1;
    for (struct dirent *e; (e = readdir(d));) {
        int n, len = 0;
        if (sscanf(e->d_name, "frame_%d.png%n", &n, &len) == 1 && len == (int)strlen(e->d_name) && n > last) last = n;
    }
    closedir(d);
    return last;
}

/* Frame f as 8-bit RGB of the expected size (the PNG holds exactly these bytes: k / 255 read back
 * and rounded gives k). */
static vw_status read_frame(uint8_t *rgb, int *w, int *h, const char *dir, int f, vw_error *err) {
    char name[32], path[VW_PATH_MAX];
    snprintf(name, sizeof name, "frame_%04d.png", f);
    vw_status s = vw_path_join(path, sizeof path, dir, name, err);
    if (s == VW_OK && !vw_path_is_file(path))
        s = vw_error_set(err, VW_ERR_IO, path, "missing: the frames must run from frame_0000.png without a gap");
    vw_image img;
    if (s == VW_OK) s = vw_image_read(&img, path, err);
    if (s != VW_OK) return s;
    if (*w && (img.width != *w || img.height != *h))
        s = vw_error_set(err, VW_ERR_VALUE, path, "is %dx%d, the first frame %dx%d", img.width, img.height, *w, *h);
    else if (rgb)
        for (size_t i = 0; i < (size_t)img.width * img.height * 3; i++)
            rgb[i] = (uint8_t)(img.rgb[i] * 255.0f + 0.5f);
    *w = img.width, *h = img.height;
    vw_image_free(&img);
    return s;
}

static vw_status add_all(vw_gif_writer *gif, vw_mp4_writer *mp4, const char *dir, int n, int w, int h, vw_error *err) {
    uint8_t *rgb = malloc((size_t)w * h * 3);
    if (!rgb) return vw_error_set(err, VW_ERR_NOMEM, dir, "a %dx%d frame", w, h);
    vw_status s = VW_OK;
    for (int f = 0; s == VW_OK && f < n; f++) {
        s = read_frame(rgb, &w, &h, dir, f, err);
        if (s == VW_OK && gif) s = vw_gif_add(gif, rgb, err);
        if (s == VW_OK && mp4) s = vw_mp4_add(mp4, rgb, err);
    }
    free(rgb);
    return s;
}

vw_status vw_frames_assemble(int *n_out, const char *dir, int gif, int mp4, float fps, vw_error *err) {
    *n_out = 0;
    if (!(fps > 0)) fps = 25;
    int n = last_frame(dir) + 1, w = 0, h = 0;
    if (n < 1) return vw_error_set(err, VW_ERR_IO, dir, "has no frame_NNNN.png to assemble");
    vw_status s = read_frame(NULL, &w, &h, dir, 0, err);
    char path[VW_PATH_MAX];
    vw_gif_writer *g = NULL;
    vw_mp4_writer *m = NULL;
    if (s == VW_OK && gif && (s = vw_path_join(path, sizeof path, dir, "turntable.gif", err)) == VW_OK)
        s = vw_gif_open(&g, path, w, h, fps, err);
    if (s == VW_OK && mp4 && (s = vw_path_join(path, sizeof path, dir, "turntable.mp4", err)) == VW_OK)
        s = vw_mp4_open(&m, path, w, h, fps, err);
    if (s == VW_OK) s = add_all(g, m, dir, n, w, h, err);
    if (s == VW_OK && g) s = vw_gif_close(g, err), g = NULL;
    if (s == VW_OK && m) s = vw_mp4_close(m, err), m = NULL;
    vw_gif_abort(g);
    vw_mp4_abort(m);
    if (s == VW_OK) *n_out = n;
    return s;
}
