/* assignment.c: the per-Gaussian vegetable assignment's storage. */
#include "core/assignment.h"

#include <stdlib.h>
#include <string.h>

vw_status vw_assignment_reserve(vw_assignment *a, int capacity, vw_error *err) {
    if (capacity <= a->capacity) return VW_OK;
    int16_t *v = realloc(a->veggie, (size_t)capacity * sizeof *v);
    if (v) a->veggie = v;
    uint8_t *p = v ? realloc(a->perm, (size_t)capacity) : NULL;
    if (p) a->perm = p;
    if (!v || !p)
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the assignment of %d Gaussians", capacity);
    a->capacity = capacity;
    return VW_OK;
}

void vw_assignment_free(vw_assignment *a) {
    free(a->veggie);
    free(a->perm);
    memset(a, 0, sizeof *a);
}
