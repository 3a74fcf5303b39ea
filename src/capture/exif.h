/* exif.h: the two EXIF fields veggie process needs from a JPEG: the orientation (which way the
 * camera was held; the pixels are stored as the sensor saw them) and the focal length in 35 mm
 * film terms (how wide the lens is, which picks the camera model).
 *
 * Reads the APP1 "Exif" segment's TIFF structure (either byte order): IFD0's Orientation (0x0112)
 * and, through its Exif IFD pointer (0x8769), FocalLengthIn35mmFilm (0xA405). Every offset is
 * checked against the segment; a malformed or absent EXIF block gives the defaults, not an error
 * (the photo itself is still good).
 */
#ifndef VW_CAPTURE_EXIF_H
#define VW_CAPTURE_EXIF_H

#include <stddef.h>
#include <stdint.h>

typedef struct vw_exif {
    int orientation; /* 1..8 as EXIF numbers them; 1 (upright) when absent */
    int focal_35mm;  /* millimetres; 0 when absent */
} vw_exif;

/* Parses a JPEG file's bytes (only the segments before the image data are looked at). */
void vw_exif_parse(vw_exif *out, const uint8_t *jpeg, size_t size);

/* The size of an image of w x h after applying orientation o (5..8 swap the sides). */
void vw_orientation_size(int *out_w, int *out_h, int w, int h, int o);

/* Writes the upright image: out [out_h][out_w][channels] from in [h][w][channels] stored with
 * EXIF orientation o (1: copy; 2: mirrored; 3: rotated 180; 4: flipped; 5: transposed;
 * 6: rotated 90 clockwise to view; 7: transverse; 8: rotated 90 anticlockwise to view). */
void vw_orientation_apply(uint8_t *out, const uint8_t *in, int w, int h, int channels, int o);

#endif
