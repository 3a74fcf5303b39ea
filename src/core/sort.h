/* sort.h: the qsort comparators the stages share (sort.c). Ascending; NaN compares equal to
 * everything, as the stages' own copies did. */
#ifndef VW_SORT_H
#define VW_SORT_H

int vw_cmp_float(const void *a, const void *b);  /* const float * */
int vw_cmp_double(const void *a, const void *b); /* const double * */
int vw_cmp_int(const void *a, const void *b);    /* const int * */

#endif
