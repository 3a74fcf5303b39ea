/* safe_path.c: which file a URL path names, if any (view.h). */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "view/view.h"

typedef struct mime_row {
    const char *ext, *type;
    unsigned char assets, run; /* served from the page's folder / from the run */
} mime_row;

static const mime_row mime_rows[] = {
    {"html", "text/html; charset=utf-8", 1, 0},
    {"js", "text/javascript; charset=utf-8", 1, 0},
    {"mjs", "text/javascript; charset=utf-8", 1, 0},
    {"css", "text/css; charset=utf-8", 1, 0},
    {"map", "application/json", 1, 0},
    {"svg", "image/svg+xml", 1, 0},
    {"wasm", "application/wasm", 1, 0},
    {"json", "application/json", 1, 1},
    {"png", "image/png", 1, 1},
    {"csv", "text/csv; charset=utf-8", 0, 1},
    {"ply", "application/octet-stream", 0, 1},
    {"glb", "model/gltf-binary", 0, 1},
    {"jpg", "image/jpeg", 0, 1},
    {"jpeg", "image/jpeg", 0, 1},
    {"gif", "image/gif", 0, 1},
    {"mp4", "video/mp4", 0, 1},
};
enum { N_MIME = sizeof mime_rows / sizeof mime_rows[0] };

static const mime_row *mime_of(const char *name) {
    const char *slash = strrchr(name, '/'), *dot = strrchr(name, '.');
    if (!dot || (slash && dot < slash)) return NULL;
    for (int i = 0; i < N_MIME; i++)
        if (strcasecmp(dot + 1, mime_rows[i].ext) == 0) return &mime_rows[i];
    return NULL;
}

const char *vw_view_mime(const char *name) {
    const mime_row *m = mime_of(name);
    return m ? m->type : "application/octet-stream";
}

static int name_char_ok(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.' || c == '+';
}

/* Every segment non-empty, not starting with '.' (so no "." or "..", no hidden file), made of
 * name characters only (no backslash, colon, percent or control byte). */
static int rel_ok(const char *rel) {
    if (!rel[0]) return 0;
    for (const char *seg = rel; *seg;) {
        const char *end = strchr(seg, '/');
        size_t len = end ? (size_t)(end - seg) : strlen(seg);
        if (len == 0 || seg[0] == '.') return 0;
        for (size_t i = 0; i < len; i++)
            if (!name_char_ok(seg[i])) return 0;
        if (!end) break;
        seg = end + 1;
        if (!*seg) return 0; /* a trailing '/' asks for a folder */
    }
    return 1;
}

int vw_view_resolve(char *out, size_t size, const char *root_real, const char *rel, vw_view_files kind) {
    if (!root_real || !rel_ok(rel)) return 403;
    const mime_row *m = mime_of(rel);
    if (!m || !(kind == VW_VIEW_FILES_ASSETS ? m->assets : m->run)) return 404;
    char joined[PATH_MAX + 8], real[PATH_MAX];
    int n = snprintf(joined, sizeof joined, "%s/%s", root_real, rel);
    if (n < 0 || (size_t)n >= sizeof joined) return 404;
    if (!realpath(joined, real)) return 404;
    size_t root_len = strlen(root_real);
    if (strncmp(real, root_real, root_len) != 0 || real[root_len] != '/') return 403; /* a link out of the root */
    if (mime_of(real) != m) return 404; /* a link to a file of another kind */
    struct stat st;
    if (stat(real, &st) != 0 || !S_ISREG(st.st_mode)) return 404;
    if (strlen(real) >= size) return 404;
    memcpy(out, real, strlen(real) + 1);
    return 200;
}
