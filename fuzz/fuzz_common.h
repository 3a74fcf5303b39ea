/* fuzz_common.h: helpers for the libFuzzer targets. The readers take paths, so each target writes
 * its input to a file in a per-process folder on /dev/shm (tmpfs: no disk wear) and reads it back.
 * Every reader must return a status, never crash, leak or hang, whatever the bytes. */
#ifndef VW_FUZZ_COMMON_H
#define VW_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/progress.h"

static inline const char *fuzz_dir(void) {
    static char dir[256];
    if (!dir[0]) {
        const char *base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(dir, sizeof dir, "%s/vw-fuzz-%ld", base, (long)getpid());
        mkdir(dir, 0777);
        vw_log_set(NULL, NULL); /* readers' warnings would flood the fuzzer's output */
    }
    return dir;
}

/* Writes data to <fuzz_dir>/<name>; returns the path (static storage per name slot). */
static inline const char *fuzz_write(const char *name, const uint8_t *data, size_t size) {
    static char paths[8][512];
    static int next;
    char *path = paths[next++ % 8];
    snprintf(path, 512, "%s/%s", fuzz_dir(), name);
    FILE *fp = fopen(path, "wb");
    if (!fp) abort();
    if (size && fwrite(data, 1, size, fp) != size) abort();
    fclose(fp);
    return path;
}

/* Splits data into n parts: the first 2*(n-1) bytes are little-endian uint16 lengths of the first
 * n-1 parts (clamped), the rest goes to the last. */
static inline void fuzz_split(const uint8_t **part, size_t *part_size, int n, const uint8_t *data, size_t size) {
    size_t header = 2 * (size_t)(n - 1);
    size_t pos = header < size ? header : size;
    for (int i = 0; i < n; i++) {
        size_t want = size - pos;
        if (i < n - 1) {
            size_t declared = (2 * (size_t)i + 1 < size) ? (size_t)data[2 * i] | ((size_t)data[2 * i + 1] << 8) : 0;
            if (declared < want) want = declared;
        }
        part[i] = data + pos;
        part_size[i] = want;
        pos += want;
    }
}

#endif
