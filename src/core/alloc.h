/* alloc.h: allocation passed in.
 *
 * A module that keeps work buffers (the veggie regularizer's context) takes an optional
 * vw_allocator so that a caller, or a test counting allocations, sees every block it asks for.
 * NULL, or a zeroed struct, means the C library's malloc and free.
 */
#ifndef VW_ALLOC_H
#define VW_ALLOC_H

#include <stddef.h>

typedef struct vw_allocator {
    void *(*alloc)(void *user, size_t bytes); /* NULL on failure */
    void (*free)(void *user, void *p);        /* p may be NULL */
    void *user;
} vw_allocator;

/* bytes from a (NULL or a->alloc NULL: malloc), NULL on failure. */
void *vw_alloc(const vw_allocator *a, size_t bytes);
/* Hands p (from vw_alloc with the same a; may be NULL) back. */
void vw_dealloc(const vw_allocator *a, void *p);

#endif
