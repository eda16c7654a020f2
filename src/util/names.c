/* Names a user mistyped (names.h). */
#include "util/names.h"

#include <limits.h>
#include <string.h>

int eqt_name_distance(const char *a, const char *b) {
  enum { N = 64 };
  int d[N][N];
  size_t m = strlen(a), n = strlen(b);
  if (m > N - 1) m = N - 1;
  if (n > N - 1) n = N - 1;
  for (size_t i = 0; i <= m; i++) d[i][0] = (int)i;
  for (size_t j = 0; j <= n; j++) d[0][j] = (int)j;
  for (size_t i = 1; i <= m; i++) {
    for (size_t j = 1; j <= n; j++) {
      const int cost = a[i - 1] != b[j - 1];
      int v = d[i - 1][j] + 1;
      if (d[i][j - 1] + 1 < v) v = d[i][j - 1] + 1;
      if (d[i - 1][j - 1] + cost < v) v = d[i - 1][j - 1] + cost;
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && d[i - 2][j - 2] + 1 < v)
        v = d[i - 2][j - 2] + 1;
      d[i][j] = v;
    }
  }
  return d[m][n];
}

const char *eqt_nearest_name(const char *typed, const char *const *names, size_t n, int *distance) {
  const char *nearest = NULL;
  int best = INT_MAX;
  const size_t len = strlen(typed);
  for (size_t k = 0; k < n; k++) {
    /* "mass" for "mass_kg": the name without its unit, or the start of a longer one */
    const int prefix = len >= 3 && strncmp(names[k], typed, len) == 0 && names[k][len] != '\0';
    const int dist = prefix ? 0 : eqt_name_distance(typed, names[k]);
    if (dist < best) best = dist, nearest = names[k];
  }
  if (distance) *distance = best;
  return nearest;
}

const char *eqt_suggest_name(const char *typed, const char *const *names, size_t n) {
  int dist;
  const char *nearest = eqt_nearest_name(typed, names, n, &dist);
  return nearest && dist <= 2 && 2 * (size_t)dist < strlen(typed) ? nearest : NULL;
}
