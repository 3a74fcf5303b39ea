/* frames_out.c: PNG frames, animated GIF (giflib) and MP4 (an ffmpeg pipe) (render.h). */
#include <errno.h>
#include <gif_lib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "report/frames_out.h"

/* libstb's (Debian) implementation of stb_image_write. */
unsigned char *stbi_write_png_to_mem(const unsigned char *pixels, int stride_bytes, int x, int y, int n, int *out_len);

vw_status vw_render_write_png(const char *path, const uint8_t *rgb, int width, int height, vw_error *err) {
    int len = 0;
    unsigned char *png = stbi_write_png_to_mem(rgb, width * 3, width, height, 3, &len);
    if (!png) return vw_error_set(err, VW_ERR_NOMEM, path, "PNG encoding failed");
    vw_status s = vw_write_file(path, png, (size_t)len, err);
    free(png);
    return s;
}

/* --- GIF --- */

struct vw_gif_writer {
    vw_atomic_file file;
    GifFileType *gif;
    int width, height, delay_cs, write_failed;
    uint8_t *r, *g, *b, *index; /* [height][width] planes and the quantised frame */
};

static int gif_out(GifFileType *gif, const GifByteType *data, int len) {
    vw_gif_writer *w = gif->UserData;
    if (fwrite(data, 1, (size_t)len, w->file.fp) != (size_t)len) {
        w->write_failed = 1;
        return 0;
    }
    return len;
}

static void gif_free(vw_gif_writer *w) {
    free(w->r), free(w->g), free(w->b), free(w->index);
    free(w);
}

vw_status vw_gif_open(vw_gif_writer **out, const char *path, int width, int height, float fps, vw_error *err) {
    *out = NULL;
    if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
        return vw_error_set(err, VW_ERR_ARG, path, "GIF size %dx%d out of range", width, height);
    vw_gif_writer *w = calloc(1, sizeof *w);
    size_t np = (size_t)width * height;
    if (w) w->r = malloc(np), w->g = malloc(np), w->b = malloc(np), w->index = malloc(np);
    if (!w || !w->r || !w->g || !w->b || !w->index) {
        if (w) gif_free(w);
        return vw_error_set(err, VW_ERR_NOMEM, path, "no memory for a %dx%d GIF", width, height);
    }
    w->width = width, w->height = height;
    w->delay_cs = (int)(100.0f / (fps > 0 ? fps : 25.0f) + 0.5f);
    vw_status s = vw_atomic_open(&w->file, path, err);
    if (s != VW_OK) {
        gif_free(w);
        return s;
    }
    int ge = 0;
    w->gif = EGifOpen(w, gif_out, &ge);
    if (!w->gif) {
        vw_atomic_abort(&w->file);
        gif_free(w);
        return vw_error_set(err, VW_ERR_IO, path, "giflib: %s", GifErrorString(ge));
    }
    EGifSetGifVersion(w->gif, true);
    if (EGifPutScreenDesc(w->gif, width, height, 8, 0, NULL) == GIF_ERROR) goto fail;
    /* The NETSCAPE2.0 application extension: loop forever. */
    static const GifByteType loop[3] = {1, 0, 0};
    if (EGifPutExtensionLeader(w->gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
        EGifPutExtensionBlock(w->gif, 11, "NETSCAPE2.0") == GIF_ERROR ||
        EGifPutExtensionBlock(w->gif, 3, loop) == GIF_ERROR || EGifPutExtensionTrailer(w->gif) == GIF_ERROR)
        goto fail;
    *out = w;
    return VW_OK;
fail:
    s = vw_error_set(err, VW_ERR_IO, path, "giflib: %s", GifErrorString(w->gif->Error));
    vw_gif_abort(w);
    return s;
}

vw_status vw_gif_add(vw_gif_writer *w, const uint8_t *rgb, vw_error *err) {
    size_t np = (size_t)w->width * w->height;
    for (size_t i = 0; i < np; i++)
        w->r[i] = rgb[3 * i], w->g[i] = rgb[3 * i + 1], w->b[i] = rgb[3 * i + 2];
    int n_colors = 256;
    GifColorType pal[256];
    memset(pal, 0, sizeof pal);
    if (GifQuantizeBuffer((unsigned)w->width, (unsigned)w->height, &n_colors, w->r, w->g, w->b, w->index, pal) ==
        GIF_ERROR)
        return vw_error_set(err, VW_ERR_NOMEM, w->file.path, "GIF colour quantisation failed");
    ColorMapObject *map = GifMakeMapObject(256, pal);
    if (!map) return vw_error_set(err, VW_ERR_NOMEM, w->file.path, "no memory for a GIF palette");
    GraphicsControlBlock gcb = {DISPOSAL_UNSPECIFIED, false, w->delay_cs, NO_TRANSPARENT_COLOR};
    GifByteType ext[4];
    size_t ext_len = EGifGCBToExtension(&gcb, ext);
    int bad = EGifPutExtension(w->gif, GRAPHICS_EXT_FUNC_CODE, (int)ext_len, ext) == GIF_ERROR ||
              EGifPutImageDesc(w->gif, 0, 0, w->width, w->height, false, map) == GIF_ERROR;
    for (int y = 0; !bad && y < w->height; y++)
        bad = EGifPutLine(w->gif, w->index + (size_t)y * w->width, w->width) == GIF_ERROR;
    GifFreeMapObject(map);
    if (bad || w->write_failed)
        return vw_error_set(err, VW_ERR_IO, w->file.path, "writing a GIF frame failed: %s",
                            w->write_failed ? strerror(errno) : GifErrorString(w->gif->Error));
    return VW_OK;
}

vw_status vw_gif_close(vw_gif_writer *w, vw_error *err) {
    int ge = 0;
    int bad = EGifCloseFile(w->gif, &ge) == GIF_ERROR || w->write_failed;
    w->gif = NULL;
    vw_status s;
    if (bad) {
        s = vw_error_set(err, VW_ERR_IO, w->file.path, "closing the GIF failed: %s", GifErrorString(ge));
        vw_atomic_abort(&w->file);
    } else {
        s = vw_atomic_commit(&w->file, err);
    }
    gif_free(w);
    return s;
}

void vw_gif_abort(vw_gif_writer *w) {
    if (!w) return;
    if (w->gif) EGifCloseFile(w->gif, NULL);
    vw_atomic_abort(&w->file);
    gif_free(w);
}

/* --- MP4 through ffmpeg --- */

int vw_ffmpeg_available(void) {
    const char *path = getenv("PATH");
    if (!path) return 0;
    char buf[VW_PATH_MAX];
    while (*path) {
        size_t n = strcspn(path, ":");
        if (n > 0 && n + 8 < sizeof buf) {
            memcpy(buf, path, n);
            memcpy(buf + n, "/ffmpeg", 8);
            if (access(buf, X_OK) == 0) return 1;
        }
        path += n + (path[n] == ':');
    }
    return 0;
}

struct vw_mp4_writer {
    FILE *pipe;
    char path[VW_PATH_MAX], tmp[VW_PATH_MAX + 32]; /* path + ".tmp.<pid>.mp4" */
    int width, height;
};

vw_status vw_mp4_open(vw_mp4_writer **out, const char *path, int width, int height, float fps, vw_error *err) {
    *out = NULL;
    if (strlen(path) >= VW_PATH_MAX)
        return vw_error_set(err, VW_ERR_ARG, path, "path is %zu bytes, more than the %d allowed", strlen(path),
                            VW_PATH_MAX - 1);
    if (!vw_ffmpeg_available()) return vw_error_set(err, VW_ERR_UNSUPPORTED, path, "ffmpeg is not installed");
    if (strchr(path, '\'')) return vw_error_set(err, VW_ERR_ARG, path, "an MP4 path may not contain a quote");
    vw_mp4_writer *m = calloc(1, sizeof *m);
    if (!m) return vw_error_set(err, VW_ERR_NOMEM, path, "no memory");
    snprintf(m->path, sizeof m->path, "%s", path);
    snprintf(m->tmp, sizeof m->tmp, "%s.tmp.%d.mp4", path, (int)getpid());
    m->width = width, m->height = height;
    char cmd[VW_PATH_MAX + 512];
    /* yuv420p wants even sizes: pad by a pixel where needed. */
    snprintf(cmd, sizeof cmd,
             "ffmpeg -nostdin -y -loglevel error -f rawvideo -pix_fmt rgb24 -s %dx%d -r %g -i - "
             "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -crf 20 -movflags +faststart '%s'",
             width, height, fps > 0 ? fps : 25.0f, m->tmp);
    m->pipe = popen(cmd, "w");
    if (!m->pipe) {
        free(m);
        return vw_error_set(err, VW_ERR_IO, path, "cannot start ffmpeg: %s", strerror(errno));
    }
    *out = m;
    return VW_OK;
}

vw_status vw_mp4_add(vw_mp4_writer *m, const uint8_t *rgb, vw_error *err) {
    size_t n = (size_t)m->width * m->height * 3;
    if (fwrite(rgb, 1, n, m->pipe) != n) return vw_error_set(err, VW_ERR_IO, m->path, "ffmpeg stopped taking frames");
    return VW_OK;
}

vw_status vw_mp4_close(vw_mp4_writer *m, vw_error *err) {
    int rc = pclose(m->pipe);
    vw_status s = VW_OK;
    if (rc != 0) {
        s = vw_error_set(err, VW_ERR_IO, m->path, "ffmpeg failed (exit status %d)", rc);
        remove(m->tmp);
    } else if (rename(m->tmp, m->path) != 0) {
        s = vw_error_set(err, VW_ERR_IO, m->path, "cannot rename %s: %s", m->tmp, strerror(errno));
        remove(m->tmp);
    }
    free(m);
    return s;
}

void vw_mp4_abort(vw_mp4_writer *m) {
    if (!m) return;
    pclose(m->pipe);
    remove(m->tmp);
    free(m);
}
