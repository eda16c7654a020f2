/* Sorting small arrays of numbers in place. */
#ifndef EQTUNE_UTIL_SORT_H
#define EQTUNE_UTIL_SORT_H

#include <stddef.h>

/* v[0..n) into ascending order by insertion (stable, no allocation; for the short lists it is
 * used on: mode frequencies, a robust study's samples). */
void eqt_sort_ascending(double *v, size_t n);

#endif
