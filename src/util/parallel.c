#include "util/parallel.h"

#include <stdint.h>

#ifdef _OPENMP
#include <omp.h>
#endif

eqtune_status eqt_parallel_for(size_t n, size_t threads, eqtune_parallel_job job, void *user,
                                  size_t *failed, eqtune_error *err) {
  size_t fail_index = SIZE_MAX;
  eqtune_status fail_st = EQTUNE_OK;
  eqtune_error fail_err;
  eqtune_error_clear(&fail_err);
  if (threads > n) threads = n;
#ifdef _OPENMP
  if (threads > 1) {
#pragma omp parallel num_threads((int)threads)
    {
      const size_t thread = (size_t)omp_get_thread_num();
      eqtune_error e;
#pragma omp for schedule(dynamic, 1)
      for (size_t i = 0; i < n; i++) {
        size_t first_fail;
#pragma omp atomic read
        first_fail = fail_index;
        if (i > first_fail) continue; /* a lower index failed already; this one cannot matter */
        const eqtune_status st = job(user, i, thread, &e);
        if (st != EQTUNE_OK) {
#pragma omp critical(eqtune_parallel_fail)
          {
            if (i < fail_index) {
              fail_st = st;
              fail_err = e;
#pragma omp atomic write
              fail_index = i;
            }
          }
        }
      }
    }
  } else
#endif
  {
    for (size_t i = 0; i < n; i++) {
      const eqtune_status st = job(user, i, 0, &fail_err);
      if (st != EQTUNE_OK) {
        fail_st = st;
        fail_index = i;
        break;
      }
    }
  }
  if (fail_index == SIZE_MAX) return EQTUNE_OK;
  if (failed) *failed = fail_index;
  if (err) *err = fail_err;
  return fail_st;
}
