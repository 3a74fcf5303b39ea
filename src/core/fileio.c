#include "core/fileio.h"

#include <assert.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

vw_status vw_read_file(char **data, size_t *size, const char *path, size_t max_bytes, vw_error *err) {
    *data = NULL;
    *size = 0;
    if (vw_path_is_dir(path)) return vw_error_set(err, VW_ERR_IO, path, "is a directory, expected a file");
    FILE *fp = fopen(path, "rb");
    if (!fp) return vw_error_set(err, VW_ERR_IO, path, "cannot open: %s", strerror(errno));
    if (fseek(fp, 0, SEEK_END) != 0) {
        fclose(fp);
        return vw_error_set(err, VW_ERR_IO, path, "cannot seek: %s", strerror(errno));
    }
    long len = ftell(fp);
    rewind(fp);
    if (len < 0) {
        fclose(fp);
        return vw_error_set(err, VW_ERR_IO, path, "cannot tell its size");
    }
    if (max_bytes && (size_t)len > max_bytes) {
        fclose(fp);
        return vw_error_set(err, VW_ERR_VALUE, path, "is %ld bytes, more than the %zu allowed", len, max_bytes);
    }
    char *buf = malloc((size_t)len + 1);
    if (!buf) {
        fclose(fp);
        return vw_error_set(err, VW_ERR_NOMEM, path, "cannot allocate %ld bytes", len);
    }
    size_t got = fread(buf, 1, (size_t)len, fp);
    fclose(fp);
    if (got != (size_t)len) {
        free(buf);
        return vw_error_set(err, VW_ERR_IO, path, "short read (%zu of %ld bytes)", got, len);
    }
    buf[len] = 0;
    *data = buf;
    *size = (size_t)len;
    return VW_OK;
}

vw_status vw_atomic_open(vw_atomic_file *f, const char *path, vw_error *err) {
    memset(f, 0, sizeof *f);
    if (strlen(path) >= sizeof f->path)
        return vw_error_set(err, VW_ERR_ARG, path, "path is %zu bytes, more than the %zu allowed", strlen(path),
                            sizeof f->path - 1);
    strcpy(f->path, path);
    int n = snprintf(f->tmp_path, sizeof f->tmp_path, "%s.tmp.%ld", path, (long)getpid());
    assert(n > 0 && (size_t)n < sizeof f->tmp_path); /* room for ".tmp." and any pid is reserved */
    (void)n;
    if (vw_path_is_dir(path)) return vw_error_set(err, VW_ERR_IO, path, "is a directory, cannot write a file there");
    f->fp = fopen(f->tmp_path, "wb");
    if (!f->fp) return vw_error_set(err, VW_ERR_IO, path, "cannot write: %s", strerror(errno));
    return VW_OK;
}

vw_status vw_atomic_commit(vw_atomic_file *f, vw_error *err) {
    if (!f->fp) return vw_error_set(err, VW_ERR_IO, f->path, "not open");
    int bad = ferror(f->fp) || fflush(f->fp) != 0 || fsync(fileno(f->fp)) != 0;
    int saved = errno;
    bad |= fclose(f->fp) != 0;
    f->fp = NULL;
    if (bad) {
        remove(f->tmp_path);
        return vw_error_set(err, VW_ERR_IO, f->path, "write failed: %s", strerror(saved));
    }
    if (rename(f->tmp_path, f->path) != 0) {
        saved = errno;
        remove(f->tmp_path);
        return vw_error_set(err, VW_ERR_IO, f->path, "cannot rename into place: %s", strerror(saved));
    }
    return VW_OK;
}

void vw_atomic_abort(vw_atomic_file *f) {
    if (f->fp) fclose(f->fp);
    f->fp = NULL;
    if (f->tmp_path[0]) remove(f->tmp_path);
}

vw_status vw_write_file(const char *path, const void *data, size_t size, vw_error *err) {
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    if (size && fwrite(data, 1, size, f.fp) != size) {
        vw_atomic_abort(&f);
        return vw_error_set(err, VW_ERR_IO, path, "write failed: %s", strerror(errno));
    }
    return vw_atomic_commit(&f, err);
}

vw_status vw_path_join(char *out, size_t out_size, const char *dir, const char *name, vw_error *err) {
    assert(out && out_size > 0 && name && out != name && out != dir);
    int n;
    if (!dir || !dir[0] || name[0] == '/')
        n = snprintf(out, out_size, "%s", name);
    else if (dir[strlen(dir) - 1] == '/')
        n = snprintf(out, out_size, "%s%s", dir, name);
    else
        n = snprintf(out, out_size, "%s/%s", dir, name);
    if (n >= 0 && (size_t)n < out_size) return VW_OK;
    out[0] = 0;
    /* A name too long to show whole (one past VW_PATH_MAX) by its ends, as vw_error_set shows where. */
    enum { NAME_HEAD = 120, NAME_TAIL = 60 };
    size_t len = strlen(name);
    int cut = len > NAME_HEAD + NAME_TAIL + 3;
    return vw_error_set(err, VW_ERR_ARG, dir && dir[0] ? dir : NULL,
                        "path to %.*s%s%s is %d bytes, more than the %zu allowed", cut ? NAME_HEAD : (int)len, name,
                        cut ? "..." : "", cut ? name + len - NAME_TAIL : "", n, out_size - 1);
}

vw_status vw_path_dirname(char *out, size_t out_size, const char *path, vw_error *err) {
    assert(out && out_size > 0 && path && out != path);
    const char *slash = strrchr(path, '/');
    const char *src = slash ? path : ".";
    size_t len = !slash || slash == path ? 1 : (size_t)(slash - path); /* "." for "file", "/" for "/file" */
    if (len >= out_size) {
        out[0] = 0;
        return vw_error_set(err, VW_ERR_ARG, path, "folder part is %zu bytes, more than the %zu allowed", len,
                            out_size - 1);
    }
    memcpy(out, src, len);
    out[len] = 0;
    return VW_OK;
}

int vw_path_is_file(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int vw_path_is_dir(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

vw_status vw_mkdir_p(const char *path, vw_error *err) {
    char buf[VW_PATH_MAX];
    if (strlen(path) >= sizeof buf)
        return vw_error_set(err, VW_ERR_ARG, path, "path is %zu bytes, more than the %zu allowed", strlen(path),
                            sizeof buf - 1);
    strcpy(buf, path);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return vw_error_set(err, VW_ERR_IO, buf, "cannot create folder: %s", strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return vw_error_set(err, VW_ERR_IO, path, "cannot create folder: %s", strerror(errno));
    if (!vw_path_is_dir(path)) return vw_error_set(err, VW_ERR_IO, path, "exists and is not a folder");
    if (access(path, W_OK) != 0) return vw_error_set(err, VW_ERR_IO, path, "folder is not writable");
    return VW_OK;
}

vw_status vw_path_check_creatable(const char *path, vw_error *err) {
    char buf[VW_PATH_MAX];
    if (strlen(path) >= sizeof buf)
        return vw_error_set(err, VW_ERR_ARG, path, "path is %zu bytes, more than the %zu allowed", strlen(path),
                            sizeof buf - 1);
    strcpy(buf, path);
    struct stat st;
    while (stat(buf, &st) != 0) {
        char *slash = strrchr(buf, '/');
        if (!slash) {
            strcpy(buf, ".");
            break;
        }
        if (slash == buf)
            slash[1] = 0;
        else
            *slash = 0;
    }
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        return vw_error_set(err, VW_ERR_IO, path, "cannot create it: %s is not a folder", buf);
    if (access(buf, W_OK) != 0) return vw_error_set(err, VW_ERR_IO, path, "cannot create it: %s is not writable", buf);
    return VW_OK;
}

int vw_path_has_ext(const char *path, const char *ext) {
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash)) return 0;
    return strcasecmp(dot + 1, ext) == 0;
}
