/* ply_format.c: PLY header parsing, body layout checks and element decoding (see ply_format.h). */
#include "data/ply_format.h"

#include <ctype.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"

#define HEADER_LINE_MAX 1024
#define ASCII_TOKEN_MAX 64 /* longer than any number written in full */

const int vw__ply_type_size[VW__PLY_TYPE_COUNT] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

static const struct {
    const char *name;
    vw__ply_type type;
} type_names[] = {
    {"char", VW__PLY_INT8},     {"int8", VW__PLY_INT8},       {"uchar", VW__PLY_UINT8},    {"uint8", VW__PLY_UINT8},
    {"short", VW__PLY_INT16},   {"int16", VW__PLY_INT16},     {"ushort", VW__PLY_UINT16},  {"uint16", VW__PLY_UINT16},
    {"int", VW__PLY_INT32},     {"int32", VW__PLY_INT32},     {"uint", VW__PLY_UINT32},    {"uint32", VW__PLY_UINT32},
    {"float", VW__PLY_FLOAT32}, {"float32", VW__PLY_FLOAT32}, {"double", VW__PLY_FLOAT64}, {"float64", VW__PLY_FLOAT64},
};

static vw__ply_type parse_type(const char *s) {
    for (size_t i = 0; i < sizeof type_names / sizeof type_names[0]; i++)
        if (strcmp(type_names[i].name, s) == 0) return type_names[i].type;
    return VW__PLY_NONE;
}

/* ---- header ---- */

typedef struct header_parser {
    vw__ply_file *f;
    size_t pos;
    int line_no;
    int have_format;
    int element_cap;
} header_parser;

/* The next header line as [*start, *start + *len) without "\r\n"; 0 when the file ends first. */
static int header_line(header_parser *h, const char **start, size_t *len) {
    const char *data = h->f->data;
    size_t end = h->pos;
    while (end < h->f->size && data[end] != '\n')
        end++;
    if (end >= h->f->size) return 0;
    *start = data + h->pos;
    *len = end - h->pos;
    if (*len && (*start)[*len - 1] == '\r') (*len)--;
    h->pos = end + 1;
    h->line_no++;
    return 1;
}

static int split_words(char *line, char **words, int max) {
    int n = 0;
    char *save = NULL;
    for (char *w = strtok_r(line, " \t", &save); w && n < max; w = strtok_r(NULL, " \t", &save))
        words[n++] = w;
    return n;
}

static vw_status header_error(const header_parser *h, vw_status code, const char *msg, const char *arg, vw_error *err) {
    return vw_error_set(err, code, h->f->path, "header line %d: %s%s%s%s", h->line_no, msg, arg ? " '" : "",
                        arg ? arg : "", arg ? "'" : "");
}

static vw_status parse_format(header_parser *h, char **w, int n, vw_error *err) {
    if (n != 3) return header_error(h, VW_ERR_FORMAT, "expected 'format <type> 1.0'", NULL, err);
    if (h->have_format) return header_error(h, VW_ERR_FORMAT, "a second format line", NULL, err);
    if (strcmp(w[1], "ascii") == 0)
        h->f->format = VW__PLY_ASCII;
    else if (strcmp(w[1], "binary_little_endian") == 0)
        h->f->format = VW__PLY_BINARY_LE;
    else if (strcmp(w[1], "binary_big_endian") == 0)
        h->f->format = VW__PLY_BINARY_BE;
    else
        return header_error(h, VW_ERR_UNSUPPORTED, "unknown format", w[1], err);
    if (strcmp(w[2], "1.0") != 0 && strcmp(w[2], "1") != 0)
        return header_error(h, VW_ERR_UNSUPPORTED, "unknown PLY version", w[2], err);
    h->have_format = 1;
    return VW_OK;
}

static vw_status parse_element(header_parser *h, char **w, int n, vw_error *err) {
    vw__ply_file *f = h->f;
    if (n != 3) return header_error(h, VW_ERR_FORMAT, "expected 'element <name> <count>'", NULL, err);
    if (strlen(w[1]) >= VW__PLY_NAME_MAX) return header_error(h, VW_ERR_FORMAT, "element name too long", w[1], err);
    char *end;
    if (!isdigit((unsigned char)w[2][0]))
        return header_error(h, VW_ERR_FORMAT, "element count is not a number:", w[2], err);
    unsigned long long count = strtoull(w[2], &end, 10);
    if (*end || count == ULLONG_MAX) return header_error(h, VW_ERR_FORMAT, "element count is not a number:", w[2], err);
    if (f->n_elements == VW__PLY_MAX_ELEMENTS)
        return header_error(h, VW_ERR_UNSUPPORTED, "too many elements", NULL, err);
    if (f->n_elements == h->element_cap) {
        int cap = h->element_cap ? 2 * h->element_cap : 2;
        vw__ply_element *p = realloc(f->elements, (size_t)cap * sizeof *p);
        if (!p) return vw_error_set(err, VW_ERR_NOMEM, f->path, "out of memory");
        f->elements = p;
        h->element_cap = cap;
    }
    vw__ply_element *e = &f->elements[f->n_elements++];
    memset(e, 0, sizeof *e);
    strcpy(e->name, w[1]);
    e->count = count;
    return VW_OK;
}

static vw_status parse_property(header_parser *h, char **w, int n, vw_error *err) {
    vw__ply_file *f = h->f;
    if (!f->n_elements) return header_error(h, VW_ERR_FORMAT, "property before any element", NULL, err);
    vw__ply_element *e = &f->elements[f->n_elements - 1];
    int is_list = n >= 2 && strcmp(w[1], "list") == 0;
    if (n != (is_list ? 5 : 3))
        return header_error(h, VW_ERR_FORMAT,
                            "expected 'property <type> <name>' or 'property list <type> <type> <name>'", NULL, err);
    const char *name = w[n - 1];
    if (strlen(name) >= VW__PLY_NAME_MAX) return header_error(h, VW_ERR_FORMAT, "property name too long", name, err);
    if (e->n_props == VW__PLY_MAX_PROPERTIES)
        return header_error(h, VW_ERR_UNSUPPORTED, "too many properties", NULL, err);
    if (e->n_props == e->cap_props) {
        int cap = e->cap_props ? 2 * e->cap_props : 16;
        vw__ply_property *grown = realloc(e->props, (size_t)cap * sizeof *grown);
        if (!grown) return vw_error_set(err, VW_ERR_NOMEM, f->path, "out of memory");
        e->props = grown;
        e->cap_props = cap;
    }
    vw__ply_property *p = &e->props[e->n_props];
    p->type = parse_type(w[n - 2]);
    p->count_type = is_list ? parse_type(w[2]) : VW__PLY_NONE;
    if (p->type == VW__PLY_NONE) return header_error(h, VW_ERR_FORMAT, "unknown property type", w[n - 2], err);
    if (is_list && (p->count_type == VW__PLY_NONE || p->count_type >= VW__PLY_FLOAT32))
        return header_error(h, VW_ERR_FORMAT, "a list count must have an integer type, not", w[2], err);
    for (int k = 0; k < e->n_props; k++)
        if (strcmp(e->props[k].name, name) == 0) return header_error(h, VW_ERR_FORMAT, "duplicate property", name, err);
    strcpy(p->name, name);
    e->has_lists |= is_list;
    e->n_props++;
    return VW_OK;
}

static int has_word(const char *line, size_t len, const char *word) {
    size_t n = strlen(word);
    return len >= n && memcmp(line, word, n) == 0 && (len == n || line[n] == ' ' || line[n] == '\t');
}

static vw_status parse_header(vw__ply_file *f, vw_error *err) {
    header_parser h = {.f = f};
    const char *line;
    size_t len;
    if (!header_line(&h, &line, &len) || len != 3 || memcmp(line, "ply", 3) != 0)
        return vw_error_set(err, VW_ERR_FORMAT, f->path, "not a PLY file: it does not start with a 'ply' line");
    for (;;) {
        if (!header_line(&h, &line, &len) || h.pos > VW__PLY_MAX_HEADER)
            return vw_error_set(err, VW_ERR_FORMAT, f->path, "the header has no end_header line");
        if (has_word(line, len, "comment") || has_word(line, len, "obj_info")) continue;
        if (len >= HEADER_LINE_MAX) return header_error(&h, VW_ERR_FORMAT, "line too long", NULL, err);
        char copy[HEADER_LINE_MAX], *w[6];
        memcpy(copy, line, len);
        copy[len] = 0;
        int n = split_words(copy, w, 6);
        vw_status s = VW_OK;
        if (n == 0) continue;
        if (strcmp(w[0], "end_header") == 0) break;
        if (strcmp(w[0], "format") == 0)
            s = parse_format(&h, w, n, err);
        else if (strcmp(w[0], "element") == 0)
            s = parse_element(&h, w, n, err);
        else if (strcmp(w[0], "property") == 0)
            s = parse_property(&h, w, n, err);
        else
            s = header_error(&h, VW_ERR_FORMAT, "unknown keyword", w[0], err);
        if (s != VW_OK) return s;
        if (!h.have_format && strcmp(w[0], "format") != 0)
            return header_error(&h, VW_ERR_FORMAT, "expected the format line first", NULL, err);
    }
    if (!h.have_format) return vw_error_set(err, VW_ERR_FORMAT, f->path, "the header has no format line");
    f->body = h.pos;
    return VW_OK;
}

/* ---- values ---- */

static int host_is_big_endian(void) {
    const uint16_t one = 1;
    uint8_t first;
    memcpy(&first, &one, 1);
    return first == 0;
}

/* A binary value of type t at p, in the file's byte order. */
static double decode(const uint8_t *p, vw__ply_type t, int swap) {
    uint8_t b[8];
    int n = vw__ply_type_size[t];
    for (int i = 0; i < n; i++)
        b[i] = swap ? p[n - 1 - i] : p[i];
    switch (t) {
    case VW__PLY_INT8: {
        int8_t v;
        memcpy(&v, b, 1);
        return v;
    }
    case VW__PLY_UINT8:
        return b[0];
    case VW__PLY_INT16: {
        int16_t v;
        memcpy(&v, b, 2);
        return v;
    }
    case VW__PLY_UINT16: {
        uint16_t v;
        memcpy(&v, b, 2);
        return v;
    }
    case VW__PLY_INT32: {
        int32_t v;
        memcpy(&v, b, 4);
        return v;
    }
    case VW__PLY_UINT32: {
        uint32_t v;
        memcpy(&v, b, 4);
        return v;
    }
    case VW__PLY_FLOAT32: {
        float v;
        memcpy(&v, b, 4);
        return v;
    }
    case VW__PLY_FLOAT64: {
        double v;
        memcpy(&v, b, 8);
        return v;
    }
    default:
        return 0;
    }
}

static int file_swaps(const vw__ply_file *f) {
    return (f->format == VW__PLY_BINARY_BE) != host_is_big_endian();
}

/* ---- binary layout ---- */

/* Walks one binary element's records from pos, checking every list count against the file. */
static vw_status binary_element_end(const vw__ply_file *f, const vw__ply_element *e, size_t pos, size_t *end,
                                    vw_error *err) {
    size_t left = f->size - pos;
    if (!e->has_lists) {
        size_t rec = 0;
        for (int k = 0; k < e->n_props; k++)
            rec += (size_t)vw__ply_type_size[e->props[k].type];
        if (rec && e->count > left / rec)
            return vw_error_set(err, VW_ERR_FORMAT, f->path,
                                "truncated: element '%s' declares %llu records of %zu bytes (%llu bytes) but only %zu "
                                "bytes follow at byte %zu",
                                e->name, (unsigned long long)e->count, rec, (unsigned long long)e->count * rec, left,
                                pos);
        *end = pos + (size_t)e->count * rec;
        return VW_OK;
    }
    const uint8_t *data = (const uint8_t *)f->data;
    int swap = file_swaps(f);
    for (uint64_t r = 0; r < e->count; r++) {
        for (int k = 0; k < e->n_props; k++) {
            const vw__ply_property *p = &e->props[k];
            size_t need = (size_t)vw__ply_type_size[p->count_type == VW__PLY_NONE ? p->type : p->count_type];
            if (f->size - pos < need) goto truncated;
            if (p->count_type != VW__PLY_NONE) {
                double n = decode(data + pos, p->count_type, swap);
                pos += need;
                if (n < 0)
                    return vw_error_set(err, VW_ERR_FORMAT, f->path,
                                        "element '%s' record %llu: negative list length %g", e->name,
                                        (unsigned long long)r, n);
                size_t item = (size_t)vw__ply_type_size[p->type];
                size_t items_left = (f->size - pos) / item;
                if (n > (double)items_left) goto truncated;
                pos += (size_t)n * item;
            } else {
                pos += need;
            }
        }
        continue;
    truncated:
        return vw_error_set(err, VW_ERR_FORMAT, f->path, "truncated in element '%s' record %llu of %llu at byte %zu",
                            e->name, (unsigned long long)r, (unsigned long long)e->count, pos);
    }
    *end = pos;
    return VW_OK;
}

static vw_status check_binary_layout(vw__ply_file *f, vw_error *err) {
    size_t pos = f->body;
    for (int i = 0; i < f->n_elements; i++) {
        f->elements[i].offset = pos;
        vw_status s = binary_element_end(f, &f->elements[i], pos, &pos, err);
        if (s != VW_OK) return s;
    }
    if (pos != f->size)
        return vw_error_set(err, VW_ERR_FORMAT, f->path,
                            "%zu bytes follow the last element: the element counts do not add up to the file size",
                            f->size - pos);
    return VW_OK;
}

/* ASCII: every value takes at least one character and one separator. */
static vw_status check_ascii_bound(const vw__ply_file *f, vw_error *err) {
    uint64_t tokens_left = (f->size - f->body + 1) / 2;
    for (int i = 0; i < f->n_elements; i++) {
        const vw__ply_element *e = &f->elements[i];
        uint64_t per = e->n_props ? (uint64_t)e->n_props : 1;
        if (e->count > tokens_left / per)
            return vw_error_set(
                err, VW_ERR_FORMAT, f->path,
                "truncated: element '%s' declares %llu records of %d values but the %zu bytes after the "
                "header hold at most %llu values",
                e->name, (unsigned long long)e->count, e->n_props, f->size - f->body,
                (unsigned long long)((f->size - f->body + 1) / 2));
        tokens_left -= e->count * per;
    }
    return VW_OK;
}

vw_status vw__ply_open(vw__ply_file *f, const char *path, vw_error *err) {
    memset(f, 0, sizeof *f);
    f->path = path;
    vw_status s = vw_read_file(&f->data, &f->size, path, 0, err);
    if (s == VW_OK && f->size == 0) s = vw_error_set(err, VW_ERR_FORMAT, path, "empty file, expected a PLY");
    if (s == VW_OK) s = parse_header(f, err);
    if (s == VW_OK) s = f->format == VW__PLY_ASCII ? check_ascii_bound(f, err) : check_binary_layout(f, err);
    if (s != VW_OK) vw__ply_close(f);
    f->path = path;
    return s;
}

void vw__ply_close(vw__ply_file *f) {
    for (int i = 0; i < f->n_elements; i++)
        free(f->elements[i].props);
    free(f->data);
    free(f->elements);
    memset(f, 0, sizeof *f);
}

/* Appends ", name" (or "name" first) to list [size], leaving it cut short rather than overrun. */
static void list_add(char *list, size_t size, const char *name) {
    size_t len = strlen(list);
    if (len + 1 < size) snprintf(list + len, size - len, "%s%s", len ? ", " : "", name);
}

vw_status vw__ply_find_element(int *index, const vw__ply_file *f, const char *name, vw_error *err) {
    *index = -1;
    for (int i = 0; i < f->n_elements; i++)
        if (strcmp(f->elements[i].name, name) == 0) return *index = i, VW_OK;
    if (!err) return VW_ERR_FORMAT;
    char have[256] = "";
    for (int i = 0; i < f->n_elements; i++)
        list_add(have, sizeof have, f->elements[i].name);
    return vw_error_set(err, VW_ERR_FORMAT, f->path, "no '%s' element (%s%s)", name,
                        have[0] ? "it has " : "it has none", have);
}

vw_status vw__ply_find_property(int *index, const vw__ply_file *f, const vw__ply_element *e, const char *name,
                                vw_error *err) {
    *index = -1;
    for (int k = 0; k < e->n_props; k++)
        if (strcmp(e->props[k].name, name) == 0) return *index = k, VW_OK;
    if (!err) return VW_ERR_FORMAT;
    char have[256] = "";
    for (int k = 0; k < e->n_props; k++)
        list_add(have, sizeof have, e->props[k].name);
    return vw_error_set(err, VW_ERR_FORMAT, f->path, "no %s property '%s' (%s%s)", e->name, name,
                        have[0] ? "it has " : "it has none", have);
}

/* ---- decoding ---- */

static vw_status store(const vw__ply_file *f, const vw__ply_element *e, int k, uint64_t i, double v,
                       const vw__ply_sink *s, vw_error *err) {
    const char *prop = e->props[k].name;
    if (s->kind == VW__PLY_SINK_SKIP) return VW_OK;
    if (!isfinite(v))
        return vw_error_set(err, VW_ERR_VALUE, f->path, "%s %llu: property '%s' is %s", e->name, (unsigned long long)i,
                            prop, isnan(v) ? "NaN" : "infinite");
    switch (s->kind) {
    case VW__PLY_SINK_F32:
        if (fabs(v) > FLT_MAX)
            return vw_error_set(err, VW_ERR_VALUE, f->path, "%s %llu: property '%s' = %g is beyond float range",
                                e->name, (unsigned long long)i, prop, v);
        ((float *)s->base)[i * s->stride] = (float)v;
        return VW_OK;
    case VW__PLY_SINK_U8_UNIT: {
        double c = v < 0 ? 0 : v > 1 ? 1 : v;
        ((uint8_t *)s->base)[i * s->stride] = (uint8_t)lrint(c * 255.0);
        return VW_OK;
    }
    default:
        if (v != floor(v) || v < s->lo || v > s->hi)
            return vw_error_set(err, VW_ERR_VALUE, f->path,
                                "%s %llu: property '%s' = %g, expected a whole number in %g..%g", e->name,
                                (unsigned long long)i, prop, v, s->lo, s->hi);
        if (s->kind == VW__PLY_SINK_I16)
            ((int16_t *)s->base)[i * s->stride] = (int16_t)v;
        else
            ((uint8_t *)s->base)[i * s->stride] = (uint8_t)v;
        return VW_OK;
    }
}

static vw_status read_binary(const vw__ply_file *f, const vw__ply_element *e, const vw__ply_sink *sinks,
                             vw_error *err) {
    const uint8_t *p = (const uint8_t *)f->data + e->offset; /* layout checked at open */
    int swap = file_swaps(f);
    for (uint64_t i = 0; i < e->count; i++)
        for (int k = 0; k < e->n_props; k++) {
            vw__ply_type t = e->props[k].type;
            if (!swap && t == VW__PLY_FLOAT32 && sinks[k].kind == VW__PLY_SINK_F32) {
                /* The common case (a 3DGS file on a little-endian host): a float to a float. */
                float v;
                memcpy(&v, p, 4);
                if (!isfinite(v)) return store(f, e, k, i, v, &sinks[k], err); /* names it */
                ((float *)sinks[k].base)[i * sinks[k].stride] = v;
            } else if (sinks[k].kind != VW__PLY_SINK_SKIP) {
                vw_status s = store(f, e, k, i, decode(p, t, swap), &sinks[k], err);
                if (s != VW_OK) return s;
            }
            p += vw__ply_type_size[t];
        }
    return VW_OK;
}

typedef struct ascii_cursor {
    const vw__ply_file *f;
    const char *p, *end;
} ascii_cursor;

/* The next whitespace-separated token, NUL-terminated into out; 0 at the end of the file. */
static int ascii_token(ascii_cursor *c, char out[ASCII_TOKEN_MAX], int *too_long) {
    while (c->p < c->end && isspace((unsigned char)*c->p))
        c->p++;
    if (c->p >= c->end) return 0;
    const char *start = c->p;
    while (c->p < c->end && !isspace((unsigned char)*c->p))
        c->p++;
    size_t n = (size_t)(c->p - start);
    *too_long = n >= ASCII_TOKEN_MAX;
    if (*too_long) n = ASCII_TOKEN_MAX - 1;
    memcpy(out, start, n);
    out[n] = 0;
    return 1;
}

static vw_status ascii_value(ascii_cursor *c, const vw__ply_element *e, uint64_t i, const char *prop, double *v,
                             vw_error *err) {
    char tok[ASCII_TOKEN_MAX], *end;
    int too_long = 0;
    if (!ascii_token(c, tok, &too_long))
        return vw_error_set(err, VW_ERR_FORMAT, c->f->path,
                            "truncated: the file ends in %s %llu of %llu (property '%s')", e->name,
                            (unsigned long long)i, (unsigned long long)e->count, prop);
    *v = strtod(tok, &end);
    if (too_long || end == tok || *end)
        return vw_error_set(err, VW_ERR_FORMAT, c->f->path, "%s %llu: property '%s': '%s' is not a number", e->name,
                            (unsigned long long)i, prop, tok);
    return VW_OK;
}

/* Reads (sinks != NULL) or skips one ASCII element. */
static vw_status ascii_element(ascii_cursor *c, const vw__ply_element *e, const vw__ply_sink *sinks, vw_error *err) {
    for (uint64_t i = 0; i < e->count; i++)
        for (int k = 0; k < e->n_props; k++) {
            const vw__ply_property *p = &e->props[k];
            double v = 0;
            vw_status s = ascii_value(c, e, i, p->name, &v, err);
            if (s != VW_OK) return s;
            if (p->count_type != VW__PLY_NONE) {
                if (v < 0 || v != floor(v) || v > (double)(c->end - c->p))
                    return vw_error_set(err, VW_ERR_FORMAT, c->f->path, "%s %llu: bad list length %g for '%s'", e->name,
                                        (unsigned long long)i, v, p->name);
                for (long n = (long)v; n > 0 && s == VW_OK; n--)
                    s = ascii_value(c, e, i, p->name, &v, err);
            } else if (sinks) {
                s = store(c->f, e, k, i, v, &sinks[k], err);
            }
            if (s != VW_OK) return s;
        }
    return VW_OK;
}

static vw_status read_ascii(const vw__ply_file *f, int element, const vw__ply_sink *sinks, vw_error *err) {
    ascii_cursor c = {f, f->data + f->body, f->data + f->size};
    vw_status s = VW_OK;
    for (int i = 0; i < f->n_elements && s == VW_OK; i++)
        s = ascii_element(&c, &f->elements[i], i == element ? sinks : NULL, err);
    if (s != VW_OK) return s;
    char tok[ASCII_TOKEN_MAX];
    int too_long;
    if (ascii_token(&c, tok, &too_long))
        return vw_error_set(err, VW_ERR_FORMAT, f->path,
                            "values follow the last element ('%s'...): the element counts do not add up", tok);
    return VW_OK;
}

vw_status vw__ply_read_element(const vw__ply_file *f, int element, const vw__ply_sink *sinks, vw_error *err) {
    const vw__ply_element *e = &f->elements[element];
    for (int k = 0; k < e->n_props; k++)
        if (e->props[k].count_type != VW__PLY_NONE)
            return vw_error_set(err, VW_ERR_UNSUPPORTED, f->path,
                                "element '%s' property '%s' is a list; expected scalars", e->name, e->props[k].name);
    return f->format == VW__PLY_ASCII ? read_ascii(f, element, sinks, err) : read_binary(f, e, sinks, err);
}
