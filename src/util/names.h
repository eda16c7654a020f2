/* Names a user mistyped: the nearest of a list (did you mean ...?), for problem-file keys,
 * --set keys, options and commands. */
#ifndef EQTUNE_UTIL_NAMES_H
#define EQTUNE_UTIL_NAMES_H

#include <stddef.h>

/* Optimal-string-alignment distance (insertions, deletions, substitutions and transpositions
 * of neighbours each count 1), over the first 63 characters of each. */
int eqt_name_distance(const char *a, const char *b);

/* The name of names[n] nearest `typed`: a name that is `typed` with a unit suffix added
 * ("mass" -> "mass_kg", "frequency" -> "frequency_Hz") or that starts with it counts as
 * nearest, before any other (then the smallest distance; the first on a tie). *distance (if
 * not NULL) gets 0 for such a name, else the distance. NULL when n is 0. */
const char *eqt_nearest_name(const char *typed, const char *const *names, size_t n, int *distance);

/* The same, but only a plausible suggestion: NULL unless the distance is at most 2 and less
 * than half the typed length (so that "x" does not suggest "sweep"). */
const char *eqt_suggest_name(const char *typed, const char *const *names, size_t n);

#endif
