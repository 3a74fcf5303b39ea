/* frames_assemble.c: the orbit manifest beside rendered frames, and a folder of frames joined into
 * a GIF and an MP4 (frames_out.h), for turntables whose frames were rendered in pieces (veggie
 * render --frame-range, a render farm). */
#include <dirent.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "data/image.h"
#include "report/frames_out.h"

vw_status vw_turntable_temp(char *path, size_t size, const char *dir, const char *name, vw_error *err) {
    char tmp[256];
    const char *dot = strrchr(name, '.');
    int stem = dot ? (int)(dot - name) : (int)strlen(name);
    snprintf(tmp, sizeof tmp, "%.*s.part.%ld%s", stem, name, (long)getpid(), dot ? dot : "");
    return vw_path_join(path, size, dir, tmp, err);
}

vw_status vw_turntable_commit(const char *dir, int gif, int mp4, int ok, vw_error *err) {
    const char *names[2] = {"turntable.gif", "turntable.mp4"};
    int on[2] = {gif, mp4};
    vw_status s = VW_OK;
    for (int i = 0; i < 2; i++) {
        char tmp[VW_PATH_MAX], path[VW_PATH_MAX];
        if (!on[i] || vw_turntable_temp(tmp, sizeof tmp, dir, names[i], err) != VW_OK) continue;
        if (ok && s == VW_OK && (s = vw_path_join(path, sizeof path, dir, names[i], err)) == VW_OK &&
            rename(tmp, path) != 0)
            s = vw_error_set(err, VW_ERR_IO, path, "cannot rename %s into place", tmp);
        if (!ok || s != VW_OK) remove(tmp);
    }
    return s;
}

static void key_hex(char out[17], uint64_t key) {
    snprintf(out, 17, "%016" PRIx64, key);
}

vw_status vw_frames_manifest_write(const char *dir, const vw_frames_manifest *m, int first, int end, vw_error *err) {
    char text[256], name[64], path[VW_PATH_MAX], key[17];
    key_hex(key, m->key);
    int n = snprintf(text, sizeof text, "{\"frames\": %d, \"width\": %d, \"height\": %d, \"key\": \"%s\"}\n", m->frames,
                     m->width, m->height, key);
    vw_status s = vw_path_join(path, sizeof path, dir, VW_ORBIT_MANIFEST, err);
    if (s == VW_OK) s = vw_write_file(path, text, (size_t)n, err);
    n = snprintf(text, sizeof text, "{\"first\": %d, \"end\": %d, \"key\": \"%s\"}\n", first, end, key);
    snprintf(name, sizeof name, "orbit_%04d-%04d.json", first, end - 1);
    if (s == VW_OK) s = vw_path_join(path, sizeof path, dir, name, err);
    return s == VW_OK ? vw_write_file(path, text, (size_t)n, err) : s;
}

/* dir/orbit.json into m. */
static vw_status read_manifest(vw_frames_manifest *m, const char *dir, vw_error *err) {
    char path[VW_PATH_MAX], *d = NULL, key[17] = {0};
    size_t n;
    vw_status s = vw_path_join(path, sizeof path, dir, VW_ORBIT_MANIFEST, err);
    if (s == VW_OK && !vw_path_is_file(path))
        return vw_error_set(err, VW_ERR_IO, path,
                            "missing: every orbit render (whole or a --frame-range piece) writes it beside its frames; "
                            "render the frames again");
    if (s == VW_OK) s = vw_read_file(&d, &n, path, 4096, err);
    if (s != VW_OK) return s;
    int ok = sscanf(d, "{\"frames\": %d, \"width\": %d, \"height\": %d, \"key\": \"%16[0-9a-f]\"}", &m->frames,
                    &m->width, &m->height, key) == 4 &&
             strlen(key) == 16 && m->frames > 0 && m->width > 0 && m->height > 0;
    free(d);
    if (!ok) return vw_error_set(err, VW_ERR_FORMAT, path, "not an orbit manifest (frames, width, height, key)");
    m->key = strtoull(key, NULL, 16);
    return VW_OK;
}

/* A piece record dir/name (orbit_AAAA-BBBB.json): its key must be the manifest's; marks its
 * frames in covered[0..frames-1]. */
static vw_status check_piece(uint8_t *covered, const vw_frames_manifest *m, const char *dir, const char *name,
                             vw_error *err) {
    char path[VW_PATH_MAX], *d = NULL, key[17] = {0}, want[17];
    size_t n;
    int first = 0, end = 0;
    vw_status s = vw_path_join(path, sizeof path, dir, name, err);
    if (s == VW_OK) s = vw_read_file(&d, &n, path, 4096, err);
    if (s != VW_OK) return s;
    int ok = sscanf(d, "{\"first\": %d, \"end\": %d, \"key\": \"%16[0-9a-f]\"}", &first, &end, key) == 3;
    free(d);
    if (!ok) return vw_error_set(err, VW_ERR_FORMAT, path, "not an orbit piece record (first, end, key)");
    key_hex(want, m->key);
    if (strcmp(key, want) != 0)
        return vw_error_set(err, VW_ERR_VALUE, path,
                            "rendered with other settings than %s (key %s, not %s): pieces of two orbits in one "
                            "folder; render every piece again into an empty folder",
                            VW_ORBIT_MANIFEST, key, want);
    for (int f = first < 0 ? 0 : first; f < end && f < m->frames; f++)
        covered[f] = 1;
    return VW_OK;
}

/* Every file of dir: a frame_NNNN.png beyond the manifest's frames is refused, every piece record
 * checked (check_piece); *any: whether there is a frame at all. */
static vw_status scan_folder(uint8_t *covered, int *any, const vw_frames_manifest *m, const char *dir, vw_error *err) {
    DIR *d = opendir(dir);
    if (!d) return m ? vw_error_set(err, VW_ERR_IO, dir, "cannot open the folder") : VW_OK; /* no frames */
    vw_status s = VW_OK;
    int beyond = -1;
    for (struct dirent *e; s == VW_OK && (e = readdir(d));) {
        int f, a, b, len = 0;
        size_t L = strlen(e->d_name);
        if (sscanf(e->d_name, "frame_%d.png%n", &f, &len) == 1 && len == (int)L) {
            *any = 1;
            if (m && f >= m->frames && (beyond < 0 || f < beyond)) beyond = f;
        } else if (m && sscanf(e->d_name, "orbit_%d-%d.json%n", &a, &b, &len) == 2 && len == (int)L) {
            s = check_piece(covered, m, dir, e->d_name, err);
        }
    }
    closedir(d);
    if (s == VW_OK && beyond >= 0) {
        char path[VW_PATH_MAX], name[32];
        snprintf(name, sizeof name, "frame_%04d.png", beyond);
        if ((s = vw_path_join(path, sizeof path, dir, name, err)) == VW_OK)
            s = vw_error_set(err, VW_ERR_VALUE, path,
                             "beyond the %d frames of %s: a frame of another orbit? Remove it, or render into an "
                             "empty folder",
                             m->frames, VW_ORBIT_MANIFEST);
    }
    return s;
}

/* Frame f as 8-bit RGB of the manifest's size (the PNG holds exactly these bytes: k / 255 read back
 * and rounded gives k); it must be there and a piece of this orbit must have written it. */
static vw_status read_frame(uint8_t *rgb, const vw_frames_manifest *m, const uint8_t *covered, const char *dir, int f,
                            vw_error *err) {
    char name[32], path[VW_PATH_MAX];
    snprintf(name, sizeof name, "frame_%04d.png", f);
    vw_status s = vw_path_join(path, sizeof path, dir, name, err);
    if (s == VW_OK && !vw_path_is_file(path))
        s = vw_error_set(err, VW_ERR_IO, path, "missing: %s lists frames 0 to %d", VW_ORBIT_MANIFEST, m->frames - 1);
    if (s == VW_OK && !covered[f])
        s = vw_error_set(err, VW_ERR_VALUE, path,
                         "no piece of this orbit wrote it (no orbit_AAAA-BBBB.json with the key of %s covers it)",
                         VW_ORBIT_MANIFEST);
    vw_image img;
    if (s == VW_OK) s = vw_image_read(&img, path, err);
    if (s != VW_OK) return s;
    if (img.width != m->width || img.height != m->height)
        s = vw_error_set(err, VW_ERR_VALUE, path, "is %dx%d, the orbit's frames %dx%d (%s)", img.width, img.height,
                         m->width, m->height, VW_ORBIT_MANIFEST);
    else if (rgb)
        for (size_t i = 0; i < (size_t)img.width * img.height * 3; i++)
            rgb[i] = (uint8_t)(img.rgb[i] * 255.0f + 0.5f);
    vw_image_free(&img);
    return s;
}

static vw_status add_all(vw_gif_writer *gif, vw_mp4_writer *mp4, const vw_frames_manifest *m, const uint8_t *covered,
                         const char *dir, vw_error *err) {
    uint8_t *rgb = malloc((size_t)m->width * m->height * 3);
    if (!rgb) return vw_error_set(err, VW_ERR_NOMEM, dir, "a %dx%d frame", m->width, m->height);
    vw_status s = VW_OK;
    for (int f = 0; s == VW_OK && f < m->frames; f++) {
        s = read_frame(rgb, m, covered, dir, f, err);
        if (s == VW_OK && gif) s = vw_gif_add(gif, rgb, err);
        if (s == VW_OK && mp4) s = vw_mp4_add(mp4, rgb, err);
    }
    free(rgb);
    return s;
}

/* The manifest, the folder's records and every frame checked before anything is written. */
static vw_status check_all(vw_frames_manifest *m, uint8_t **covered, const char *dir, vw_error *err) {
    int any = 0;
    vw_status s = scan_folder(NULL, &any, NULL, dir, err);
    if (s == VW_OK && !any) return vw_error_set(err, VW_ERR_IO, dir, "has no frame_NNNN.png to assemble");
    if (s == VW_OK) s = read_manifest(m, dir, err);
    if (s != VW_OK) return s;
    if (!(*covered = calloc((size_t)m->frames, 1))) return vw_error_set(err, VW_ERR_NOMEM, dir, "%d frames", m->frames);
    s = scan_folder(*covered, &any, m, dir, err);
    for (int f = 0; s == VW_OK && f < m->frames; f++)
        s = read_frame(NULL, m, *covered, dir, f, err);
    return s;
}

vw_status vw_frames_assemble(int *n_out, const char *dir, int gif, int mp4, float fps, vw_error *err) {
    *n_out = 0;
    if (!(fps > 0)) fps = 25;
    vw_frames_manifest m = {0};
    uint8_t *covered = NULL;
    vw_status s = check_all(&m, &covered, dir, err);
    char path[VW_PATH_MAX];
    vw_gif_writer *g = NULL;
    vw_mp4_writer *mp = NULL;
    if (s == VW_OK && gif && (s = vw_turntable_temp(path, sizeof path, dir, "turntable.gif", err)) == VW_OK)
        s = vw_gif_open(&g, path, m.width, m.height, fps, err);
    if (s == VW_OK && mp4 && (s = vw_turntable_temp(path, sizeof path, dir, "turntable.mp4", err)) == VW_OK)
        s = vw_mp4_open(&mp, path, m.width, m.height, fps, err);
    if (s == VW_OK) s = add_all(g, mp, &m, covered, dir, err);
    if (s == VW_OK && g) s = vw_gif_close(g, err), g = NULL;
    if (s == VW_OK && mp) s = vw_mp4_close(mp, err), mp = NULL;
    vw_gif_abort(g);
    vw_mp4_abort(mp);
    vw_error cerr;
    vw_status c = vw_turntable_commit(dir, gif, mp4, s == VW_OK, &cerr);
    if (s == VW_OK && c != VW_OK) s = c, *err = cerr;
    free(covered);
    if (s == VW_OK) *n_out = m.frames;
    return s;
}
