/* frames_out.h: writers for rendered frames: PNG (atomic), animated GIF (giflib) and H.264 MP4
 * through an ffmpeg process (frames_out.c). */
#ifndef VW_REPORT_FRAMES_OUT_H
#define VW_REPORT_FRAMES_OUT_H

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

/* Joins dir/frame_0000.png, frame_0001.png, ... (every number up to the highest present, one
 * size) into dir/turntable.gif (gif) and dir/turntable.mp4 (mp4, needs ffmpeg), in order, at fps
 * (0: 25). A missing frame or a different size is an error naming the file; nothing is written
 * then. *n_out: the frames joined. For turntables rendered in pieces (--frame-range). */
vw_status vw_frames_assemble(int *n_out, const char *dir, int gif, int mp4, float fps, vw_error *err);

#endif
