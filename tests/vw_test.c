#include "vw_test.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "core/fileio.h"

int vw_test_failed_checks;
int vw_test_passed_checks;
const char *vw_test_current = "";

void vw_test_fail(const char *file, int line, const char *fmt, ...) {
    vw_test_failed_checks++;
    fprintf(stdout, "  %s:%d: in %s: ", file, line, vw_test_current);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stdout, fmt, ap);
    va_end(ap);
    fputc('\n', stdout);
    fflush(stdout);
}

int vw_test_finish(void) {
    printf("%d checks passed, %d failed\n", vw_test_passed_checks, vw_test_failed_checks);
    return vw_test_failed_checks ? 1 : 0;
}

const char *vw_test_tmpdir(const char *name) {
    static char path[4096];
    snprintf(path, sizeof path, "tmp/%s", name);
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", path);
    if (system(cmd) != 0) return NULL;
    vw_error err;
    if (vw_mkdir_p(path, &err) != VW_OK) {
        fprintf(stdout, "cannot create %s: %s\n", path, err.msg);
        return NULL;
    }
    return path;
}

const char *vw_test_data(const char *relative) {
    static char path[4096];
    const char *root = getenv("VW_DATA");
    if (!root || !*root) return NULL;
    snprintf(path, sizeof path, "%s/%s", root, relative);
    struct stat st;
    return stat(path, &st) == 0 ? path : NULL;
}

int vw_test_file_has(const char *path, const char *needle) {
    char *d;
    size_t n;
    vw_error err;
    if (vw_read_file(&d, &n, path, 0, &err) != VW_OK) return 0;
    int found = strstr(d, needle) != NULL;
    free(d);
    return found;
}

char *vw_test_read(const char *path) {
    char *d = NULL;
    size_t n;
    vw_error err;
    return vw_read_file(&d, &n, path, 0, &err) == VW_OK ? d : NULL;
}

int vw_test_same_file(const char *a, const char *b) {
    char *da = NULL, *db = NULL;
    size_t na = 0, nb = 0;
    vw_error err;
    int ok = vw_read_file(&da, &na, a, 0, &err) == VW_OK && vw_read_file(&db, &nb, b, 0, &err) == VW_OK;
    int same = ok && na == nb && memcmp(da, db, na) == 0;
    free(da);
    free(db);
    return same;
}

int vw_test_veggie(const char *args, const char *log) {
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "'%s' %s >'%s' 2>&1", getenv("VW_VEGGIE"), args, log);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void *counting_alloc(void *user, size_t bytes) {
    vw_test_counting *c = user;
    c->calls++;
    if (c->fail_at > 0 && c->calls >= c->fail_at) return NULL;
    void *p = malloc(bytes);
    if (p) c->live++;
    return p;
}

static void counting_free(void *user, void *p) {
    vw_test_counting *c = user;
    if (p) c->live--;
    free(p);
}

vw_allocator vw_test_counting_allocator(vw_test_counting *c) {
    return (vw_allocator){counting_alloc, counting_free, c};
}
