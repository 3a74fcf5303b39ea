/* malloc_policy.c: see malloc_policy.h. */
#include "core/malloc_policy.h"

#include <stdlib.h> /* defines __GLIBC__ on glibc */
#if defined(__GLIBC__)
#include <malloc.h>
#endif

void vw_malloc_policy(void) {
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, VW_MMAP_THRESHOLD); /* setting it stops glibc's dynamic raising */
#endif
}
