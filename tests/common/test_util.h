/* A small test harness (after Redis' testhelp.h and GSL's gsl_test_rel).
 *
 *   TEST_COND("sentence", expr)             one named check
 *   CHECK_CLOSE(got, want, rtol, atol, fmt, ...)  |got-want| <= atol + rtol*|want|, NaN fails
 *   return test_report();                   prints "N passed, N failed", exit status 1 on a
 *                                           failure or when no check ran at all
 */
#ifndef EQTUNE_TEST_UTIL_H
#define EQTUNE_TEST_UTIL_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

static int test_passed_count = 0, test_failed_count = 0;

#define TEST_COND(descr, expr)                                                     \
  do {                                                                             \
    if (expr) {                                                                    \
      test_passed_count++;                                                         \
    } else {                                                                       \
      test_failed_count++;                                                         \
      printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, descr);                       \
    }                                                                              \
  } while (0)

static inline int test_close_impl_tol(const char *file, int line, double got, double want,
                               double rtol, double atol, const char *label) {
  const int ok = isfinite(got) && isfinite(want) && fabs(got - want) <= atol + rtol * fabs(want);
  if (ok) {
    test_passed_count++;
  } else {
    test_failed_count++;
    printf("FAIL %s:%d: %s: got %.18g, want %.18g (rel err %.3g, rtol %.3g, atol %.3g)\n", file,
           line, label, got, want, want != 0 ? fabs(got - want) / fabs(want) : fabs(got - want),
           rtol, atol);
  }
  return ok;
}

#define CHECK_CLOSE(got, want, rtol, atol, ...)                                    \
  do {                                                                             \
    char check_label_[512];                                                        \
    snprintf(check_label_, sizeof check_label_, __VA_ARGS__);                      \
    test_close_impl_tol(__FILE__, __LINE__, (got), (want), (rtol), (atol), check_label_); \
  } while (0)

static inline int test_report(void) {
  printf("%d passed, %d failed\n", test_passed_count, test_failed_count);
  if (test_passed_count + test_failed_count == 0) {
    printf("FAIL no check ran\n"); /* a test that asserts nothing must not pass */
    return 1;
  }
  return test_failed_count == 0 ? 0 : 1;
}

#endif
