/* ply_format.h: the PLY container (internal to src/data): header, layout checks, vertex decoding.
 *
 * vw__ply_open reads a whole file, parses its header (format ascii / binary_little_endian /
 * binary_big_endian 1.0; elements; scalar properties of types char uchar short ushort int uint
 * float double and their int8..float64 aliases; list properties) and checks that the body holds
 * what the header declares before anything is allocated: for binary files the exact size of every
 * element (walking list counts where there are lists) and nothing left over; for ASCII a lower
 * bound. vw__ply_read_vertices then decodes one element of scalar properties through a table of
 * sinks, one per property, checking every value (NaN, infinity, range) on the way. Used by
 * splat_ply.c (Gaussians) and ply_points.c (point clouds).
 */
#ifndef VW_PLY_FORMAT_H
#define VW_PLY_FORMAT_H

#include <stddef.h>
#include <stdint.h>

#include "core/status.h"

#define VW__PLY_NAME_MAX 64 /* bytes of an element's or property's name, NUL included */
#define VW__PLY_MAX_ELEMENTS 64
#define VW__PLY_MAX_PROPERTIES 1024  /* per element; a 3DGS splat has 62 */
#define VW__PLY_MAX_HEADER (1 << 20) /* bytes; a header that long is not a PLY we know */

typedef enum vw__ply_type {
    VW__PLY_NONE, /* a scalar property's count type */
    VW__PLY_INT8,
    VW__PLY_UINT8,
    VW__PLY_INT16,
    VW__PLY_UINT16,
    VW__PLY_INT32,
    VW__PLY_UINT32,
    VW__PLY_FLOAT32,
    VW__PLY_FLOAT64,
    VW__PLY_TYPE_COUNT
} vw__ply_type;

extern const int vw__ply_type_size[VW__PLY_TYPE_COUNT];

typedef enum vw__ply_format { VW__PLY_ASCII, VW__PLY_BINARY_LE, VW__PLY_BINARY_BE } vw__ply_format;

typedef struct vw__ply_property {
    char name[VW__PLY_NAME_MAX];
    vw__ply_type type;       /* the value type (of each list item for a list) */
    vw__ply_type count_type; /* VW__PLY_NONE for a scalar */
} vw__ply_property;

typedef struct vw__ply_element {
    char name[VW__PLY_NAME_MAX];
    uint64_t count;
    vw__ply_property *props; /* [n_props] */
    int n_props, cap_props;
    size_t offset; /* binary: where its data starts in the file */
    int has_lists;
} vw__ply_element;

typedef struct vw__ply_file {
    const char *path;
    char *data; /* the whole file, NUL-terminated */
    size_t size;
    size_t body; /* offset of the first byte after "end_header\n" */
    vw__ply_format format;
    vw__ply_element *elements; /* [n_elements] */
    int n_elements;
} vw__ply_file;

/* Reads path, parses its header and checks the body against it. */
vw_status vw__ply_open(vw__ply_file *f, const char *path, vw_error *err);
void vw__ply_close(vw__ply_file *f);

/* *index: the element of f named name; the property of f's element e named name. When there is
 * none, *index is -1 and they fail with VW_ERR_FORMAT, err naming f's path, what is missing and
 * what is there; a caller probing for an optional one passes err NULL. */
vw_status vw__ply_find_element(int *index, const vw__ply_file *f, const char *name, vw_error *err);
vw_status vw__ply_find_property(int *index, const vw__ply_file *f, const vw__ply_element *e, const char *name,
                                vw_error *err);

/* Where each property's values go. Integer sinks take only whole values in [lo, hi]. */
typedef enum vw__ply_sink_kind {
    VW__PLY_SINK_SKIP,
    VW__PLY_SINK_F32,     /* float, refused beyond float range */
    VW__PLY_SINK_I16,     /* int16_t */
    VW__PLY_SINK_U8,      /* uint8_t */
    VW__PLY_SINK_U8_UNIT, /* uint8_t from a value in [0, 1] (clamped), times 255, rounded */
} vw__ply_sink_kind;

typedef struct vw__ply_sink {
    vw__ply_sink_kind kind;
    void *base; /* value of vertex i goes to base[i * stride] (in items of the sink's type) */
    size_t stride;
    double lo, hi; /* integer sinks */
} vw__ply_sink;

/* Decodes element `element` (scalar properties only) into sinks[0..n_props). */
vw_status vw__ply_read_element(const vw__ply_file *f, int element, const vw__ply_sink *sinks, vw_error *err);

#endif
