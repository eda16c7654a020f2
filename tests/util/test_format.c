/* eqt_format_number (src/util/format.c) must write exactly the text of the snprintf/strtod
 * reference below (the printf-based implementation, kept here verbatim) for every double:
 * several million values from distributions that cover its fast path (1e-4 <= |x| < 1e15,
 * exact integer arithmetic) and the fallback, plus the edge cases (ties at 15-17 digits, powers
 * of 2 and 10 and their neighbours, the range limits, 0, -0, inf, nan, subnormals). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "test_util.h"
#include "util/format.h"

static void reference(char *buf, size_t size, double x) {
  if (!isfinite(x)) {
    snprintf(buf, size, "%s", isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
    return;
  }
  if (x == 0.0) x = 0.0; /* no "-0" */
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, x);
    if (prec == 17 || strtod(buf, NULL) == x) return;
  }
}

static uint64_t rng = 0x243f6a8885a308d3ULL;
static uint64_t next_u64(void) { /* xorshift64* */
  rng ^= rng >> 12;
  rng ^= rng << 25;
  rng ^= rng >> 27;
  return rng * 2685821657736338717ULL;
}
static double uniform(void) { return (double)(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

static long checked = 0, mismatches = 0;

static void check(double x) {
  char got[64], want[64];
  memset(got, 'x', sizeof got);
  eqt_format_number(got, sizeof got, x);
  reference(want, sizeof want, x);
  checked++;
  if (strcmp(got, want) != 0) {
    if (mismatches < 20) printf("MISMATCH %.17g (%a): got \"%s\", want \"%s\"\n", x, x, got, want);
    mismatches++;
  }
}

static void check_around(double x) { /* x and its 3 neighbours each side, both signs */
  double lo = x, hi = x;
  for (int i = 0; i < 3; i++) {
    lo = nextafter(lo, -INFINITY);
    hi = nextafter(hi, INFINITY);
    check(lo);
    check(hi);
    check(-lo);
    check(-hi);
  }
  check(x);
  check(-x);
}

int main(void) {
  /* edge cases */
  const double edges[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, DBL_MIN, DBL_MAX, DBL_TRUE_MIN,
                          DBL_EPSILON, 1e-4, 1e15, 0.1, 0.2, 0.3, 1.0 / 3.0, 2.0 / 3.0, 3.28,
                          0.1 + 0.2, 9.999999999999999e14, 9.9999999999999995e-5, 123456789012345.6,
                          5e-324, 1.7976931348623157e308};
  for (size_t i = 0; i < sizeof edges / sizeof *edges; i++) check_around(edges[i]);
  for (int e = -1074; e <= 1023; e++) check_around(ldexp(1.0, e)); /* powers of 2 */
  for (int e = -323; e <= 308; e++) check_around(pow(10.0, e));    /* powers of 10 */
  /* exact ties at the 16th-18th digit: dyadic numbers with short decimal expansions
   * (odd · 2^-n has n decimals ending in 5) scaled into every decade of the fast path */
  for (int n = 1; n <= 60; n++)
    for (int odd = 1; odd < 2000; odd += 2) {
      const double t = ldexp((double)odd, -n);
      check(t);
      check(t * 1024.0);
      check(-t);
    }
  /* decimal-looking values: k / 10^d, and band grids f0 + i·step (the envelope's frequencies) */
  for (int i = 0; i < 300000; i++) {
    const int d = (int)(uniform() * 19.0);
    const double k = floor(uniform() * 1e9);
    check(k / pow(10.0, d));
  }
  for (int i = 0; i < 200000; i++) check(3.0 + (double)i * 0.01);
  for (int i = 0; i < 50000; i++) check((double)i * 0.1);
  /* log-uniform over the fast path and beyond, random signs */
  for (int i = 0; i < 2000000; i++) {
    const double x = pow(10.0, -6.0 + 23.0 * uniform());
    check(next_u64() & 1 ? x : -x);
  }
  /* random bit patterns: every exponent (mostly the fallback) */
  for (int i = 0; i < 500000; i++) {
    const uint64_t u = next_u64();
    double x;
    memcpy(&x, &u, sizeof x);
    check(x);
  }
  printf("%ld values compared with the snprintf/strtod reference, %ld mismatches\n", checked, mismatches);
  TEST_COND("eqt_format_number writes the reference's text for every value", mismatches == 0);

  /* speed, for the record (not a test): the fast path against the reference */
  enum { NT = 200000 };
  double *v = malloc(NT * sizeof *v);
  for (int i = 0; i < NT; i++) v[i] = pow(10.0, -3.0 + 5.0 * uniform());
  char b[64];
  clock_t c0 = clock();
  for (int i = 0; i < NT; i++) eqt_format_number(b, sizeof b, v[i]);
  clock_t c1 = clock();
  for (int i = 0; i < NT; i++) reference(b, sizeof b, v[i]);
  clock_t c2 = clock();
  printf("per number: %.0f ns (reference %.0f ns)\n", 1e9 * (double)(c1 - c0) / CLOCKS_PER_SEC / NT,
         1e9 * (double)(c2 - c1) / CLOCKS_PER_SEC / NT);
  free(v);
  return test_report();
}
