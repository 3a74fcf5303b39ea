/* assignment.h: which vegetable each Gaussian becomes, and how it is turned.
 *
 * For Gaussian i: veggie[i] is its catalog index (-1: none) and perm[i] the axis permutation
 * (0..5, veggie/axis_perm.h) that lays the vegetable's axes onto the Gaussian's. The regularizer
 * writes it, the splat PLY carries it (`veggie`, `veggie_perm`), selection and the world builder
 * read it. A splat file may hold `veggie` without `veggie_perm`: then perm is NULL, which the world
 * builder reads as the identity.
 */
#ifndef VW_ASSIGNMENT_H
#define VW_ASSIGNMENT_H

#include <stdint.h>

#include "core/status.h"

typedef struct vw_assignment {
    int n;           /* Gaussians assigned */
    int capacity;    /* room in both arrays */
    int16_t *veggie; /* [capacity] catalog index, -1 for none */
    uint8_t *perm;   /* [capacity] axis permutation 0..5 */
} vw_assignment;

/* Room for at least capacity Gaussians, keeping the first n entries; n is unchanged. A zeroed
 * struct is an empty assignment. Fails only without memory (then a is as it was). */
vw_status vw_assignment_reserve(vw_assignment *a, int capacity, vw_error *err);
/* Frees both arrays and zeroes a. */
void vw_assignment_free(vw_assignment *a);

#endif
