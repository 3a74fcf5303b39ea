/* alloc.c: the allocator seam's two calls. */
#include "core/alloc.h"

#include <stdlib.h>

void *vw_alloc(const vw_allocator *a, size_t bytes) {
    if (a && a->alloc) return a->alloc(a->user, bytes);
    return malloc(bytes);
}

void vw_dealloc(const vw_allocator *a, void *p) {
    if (a && a->alloc) {
        if (a->free) a->free(a->user, p);
        return;
    }
    free(p);
}
