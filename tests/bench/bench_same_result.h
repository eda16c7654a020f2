/* What the robust benchmark programs (bench_robust.c, bench_robust_mpi.c) check of two robust
 * evaluations of one design: the same result bit for bit. Header only. */
#ifndef EQTUNE_BENCH_SAME_RESULT_H
#define EQTUNE_BENCH_SAME_RESULT_H

#include <string.h>

#include "eqtune/robust.h"

/* 1 when the two results are the same bit for bit (value, each case's nominal and robust
 * values, every sample). */
static inline int bench_same_robust_result(const eqtune_robust_result *a, const eqtune_robust_result *b) {
  if (a->case_count != b->case_count || a->samples != b->samples ||
      memcmp(&a->value, &b->value, sizeof a->value) != 0)
    return 0;
  for (size_t c = 0; c < a->case_count; c++) {
    const eqtune_robust_case_result *x = &a->cases[c], *y = &b->cases[c];
    if (memcmp(x->nominal, y->nominal, sizeof x->nominal) != 0 ||
        memcmp(x->robust, y->robust, sizeof x->robust) != 0 ||
        (x->values && memcmp(x->values, y->values,
                             a->samples * EQTUNE_OBJECTIVE_COUNT * sizeof *x->values) != 0))
      return 0;
  }
  return 1;
}

#endif
