#include "capture/exif.h"

#include <string.h>

enum { TAG_ORIENTATION = 0x0112, TAG_EXIF_IFD = 0x8769, TAG_FOCAL_35MM = 0xA405, TYPE_SHORT = 3, TYPE_LONG = 4 };

typedef struct tiff {
    const uint8_t *p;
    size_t n;
    int big_endian;
} tiff;

static unsigned rd16(const tiff *t, size_t at) {
    return t->big_endian ? (unsigned)(t->p[at] << 8 | t->p[at + 1]) : (unsigned)(t->p[at] | t->p[at + 1] << 8);
}

static uint32_t rd32(const tiff *t, size_t at) {
    uint32_t a = rd16(t, at), b = rd16(t, at + 2);
    return t->big_endian ? a << 16 | b : b << 16 | a;
}

/* The value of a SHORT or LONG entry with tag `tag` in the IFD at `off`; -1 when absent. */
static long ifd_find(const tiff *t, size_t off, unsigned tag) {
    if (off + 2 > t->n) return -1;
    unsigned count = rd16(t, off);
    for (unsigned i = 0; i < count; i++) {
        size_t e = off + 2 + 12 * (size_t)i;
        if (e + 12 > t->n) return -1;
        if (rd16(t, e) != tag) continue;
        unsigned type = rd16(t, e + 2);
        if (type == TYPE_SHORT) return (long)rd16(t, e + 8);
        if (type == TYPE_LONG) return (long)rd32(t, e + 8);
        return -1;
    }
    return -1;
}

static void parse_tiff(vw_exif *out, const uint8_t *p, size_t n) {
    if (n < 8) return;
    tiff t = {p, n, 0};
    if (p[0] == 'M' && p[1] == 'M')
        t.big_endian = 1;
    else if (!(p[0] == 'I' && p[1] == 'I'))
        return;
    if (rd16(&t, 2) != 42) return;
    size_t ifd0 = rd32(&t, 4);
    long o = ifd_find(&t, ifd0, TAG_ORIENTATION);
    if (o >= 1 && o <= 8) out->orientation = (int)o;
    long exif_ifd = ifd_find(&t, ifd0, TAG_EXIF_IFD);
    if (exif_ifd > 0) {
        long f = ifd_find(&t, (size_t)exif_ifd, TAG_FOCAL_35MM);
        if (f > 0 && f < 10000) out->focal_35mm = (int)f;
    }
}

void vw_exif_parse(vw_exif *out, const uint8_t *jpeg, size_t size) {
    out->orientation = 1;
    out->focal_35mm = 0;
    if (size < 4 || jpeg[0] != 0xFF || jpeg[1] != 0xD8) return;
    size_t at = 2;
    while (at + 4 <= size && jpeg[at] == 0xFF) {
        unsigned marker = jpeg[at + 1];
        size_t len = (size_t)jpeg[at + 2] << 8 | jpeg[at + 3];
        if (marker == 0xDA || marker == 0xD9 || len < 2 || at + 2 + len > size) return; /* image data */
        const uint8_t *seg = jpeg + at + 4;
        if (marker == 0xE1 && len >= 8 && memcmp(seg, "Exif\0\0", 6) == 0) {
            parse_tiff(out, seg + 6, len - 2 - 6);
            return;
        }
        at += 2 + len;
    }
}

void vw_orientation_size(int *out_w, int *out_h, int w, int h, int o) {
    int swap = o >= 5 && o <= 8;
    *out_w = swap ? h : w;
    *out_h = swap ? w : h;
}

/* Where output pixel (x, y) of the upright image comes from in the stored one. */
static void source_of(int *sx, int *sy, int x, int y, int w, int h, int o) {
    switch (o) {
    case 2:
        *sx = w - 1 - x, *sy = y;
        break;
    case 3:
        *sx = w - 1 - x, *sy = h - 1 - y;
        break;
    case 4:
        *sx = x, *sy = h - 1 - y;
        break;
    case 5:
        *sx = y, *sy = x;
        break;
    case 6:
        *sx = y, *sy = h - 1 - x;
        break;
    case 7:
        *sx = w - 1 - y, *sy = h - 1 - x;
        break;
    case 8:
        *sx = w - 1 - y, *sy = x;
        break;
    default:
        *sx = x, *sy = y;
        break;
    }
}

void vw_orientation_apply(uint8_t *out, const uint8_t *in, int w, int h, int channels, int o) {
    int ow, oh;
    vw_orientation_size(&ow, &oh, w, h, o);
    for (int y = 0; y < oh; y++)
        for (int x = 0; x < ow; x++) {
            int sx, sy;
            source_of(&sx, &sy, x, y, w, h, o);
            memcpy(out + ((size_t)y * ow + x) * channels, in + ((size_t)sy * w + sx) * channels, (size_t)channels);
        }
}
