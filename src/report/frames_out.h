/* frames_out.h: writers for rendered frames: PNG (atomic), animated GIF (giflib) and H.264 MP4
 * through an ffmpeg process (frames_out.c). */
#ifndef VW_REPORT_FRAMES_OUT_H
#define VW_REPORT_FRAMES_OUT_H

#include <stddef.h>
#include <stdint.h>

#include "core/status.h"

/* Writes 8-bit RGB as PNG, atomically. */
vw_status vw_render_write_png(const char *path, const uint8_t *rgb, int width, int height, vw_error *err);

/* An animated GIF written frame by frame (giflib; each frame median-cut to 256 colours),
 * atomically: the file appears at close. */
typedef struct vw_gif_writer vw_gif_writer;
vw_status vw_gif_open(vw_gif_writer **out, const char *path, int width, int height, float fps, vw_error *err);
vw_status vw_gif_add(vw_gif_writer *g, const uint8_t *rgb, vw_error *err);
vw_status vw_gif_close(vw_gif_writer *g, vw_error *err); /* frees g */
void vw_gif_abort(vw_gif_writer *g);                     /* frees g, writes nothing */

/* An H.264 MP4 through an ffmpeg process (frames piped as raw RGB), atomically. */
int vw_ffmpeg_available(void);
typedef struct vw_mp4_writer vw_mp4_writer;
vw_status vw_mp4_open(vw_mp4_writer **out, const char *path, int width, int height, float fps, vw_error *err);
vw_status vw_mp4_add(vw_mp4_writer *m, const uint8_t *rgb, vw_error *err);
vw_status vw_mp4_close(vw_mp4_writer *m, vw_error *err);
void vw_mp4_abort(vw_mp4_writer *m);

/* dir/orbit.json: what every orbit render (whole or a --frame-range piece) writes beside its
 * frames, the same bytes from every piece of one orbit: {"frames": N, "width": W, "height": H,
 * "key": "<16 hex digits>"}, the key a hash of everything the frames' pixels depend on (the input's
 * world, every camera of the orbit, the render options). Beside it each render's record,
 * orbit_AAAA-BBBB.json (frames A to B): {"first": A, "end": B+1, "key": ...}. Both written
 * atomically (temp + rename), so pieces may run at once. */
#define VW_ORBIT_MANIFEST "orbit.json"
typedef struct vw_frames_manifest {
    int frames, width, height;
    uint64_t key;
} vw_frames_manifest;
vw_status vw_frames_manifest_write(const char *dir, const vw_frames_manifest *m, int first, int end, vw_error *err);

/* The GIF and the MP4 of a turntable are written under temp names (dir/turntable.part.<pid>.gif
 * for name "turntable.gif") and renamed together once both are complete (commit with ok), or
 * removed (ok 0): a failed MP4 leaves no GIF. gif / mp4: which of the two were written. */
vw_status vw_turntable_temp(char *path, size_t size, const char *dir, const char *name, vw_error *err);
vw_status vw_turntable_commit(const char *dir, int gif, int mp4, int ok, vw_error *err);

/* Joins dir/frame_0000.png ... frame_<N-1>.png, N the frames of dir/orbit.json, into
 * dir/turntable.gif (gif) and dir/turntable.mp4 (mp4, needs ffmpeg), in order, at fps (0: 25).
 * Refused, naming the file, with nothing written: no orbit.json, a missing frame, a frame numbered
 * N or more (of an older orbit), a frame of another size than orbit.json's, a piece record whose
 * key is not orbit.json's (pieces of two orbits), a frame no record of this orbit covers.
 * *n_out: the frames joined. For turntables rendered in pieces (--frame-range). */
vw_status vw_frames_assemble(int *n_out, const char *dir, int gif, int mp4, float fps, vw_error *err);

#endif
