/* eqt_parallel_for (src/util/parallel.h): every job runs once and writes its own result; a
 * failure reports the lowest failing index with that job's own status and message, not the
 * first failure in time, on any thread count; the thread index stays below the thread count. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "test_util.h"
#include "util/parallel.h"

enum { N = 200, MAX_THREADS = 8 };

typedef struct {
  long out[N];
  int runs[N];
  size_t thread_of[N];
  size_t fail[3];       /* failing indices (SIZE_MAX: unused) */
  size_t slow;          /* a job that takes much longer than the others */
} work;

static void spin(long iterations) {
  volatile long sink = 0;
  for (long k = 0; k < iterations; k++) sink += k;
  (void)sink;
}

static eqtune_status job(void *user, size_t i, size_t thread, eqtune_error *err) {
  work *w = user;
  w->runs[i]++;
  w->thread_of[i] = thread;
  spin(i == w->slow ? 20000000L : 20000L);
  w->out[i] = (long)(i * i) + 1;
  for (int k = 0; k < 3; k++)
    if (i == w->fail[k])
      return eqtune_error_set(err, k == 0 ? EQTUNE_ENUMERIC : EQTUNE_EINVAL, "job %zu failed", i);
  return EQTUNE_OK;
}

static void reset(work *w, size_t slow, size_t f0, size_t f1, size_t f2) {
  memset(w, 0, sizeof *w);
  w->slow = slow;
  w->fail[0] = f0;
  w->fail[1] = f1;
  w->fail[2] = f2;
}

int main(void) {
  static work w;
  const size_t threads[] = {1, 2, 3, 4, MAX_THREADS};
  for (size_t t = 0; t < sizeof threads / sizeof *threads; t++) {
    const size_t nt = threads[t];
    char what[160];

    /* every job succeeds: each runs once, results in index order, err and failed untouched */
    reset(&w, 3, SIZE_MAX, SIZE_MAX, SIZE_MAX);
    eqtune_error err;
    snprintf(err.msg, sizeof err.msg, "untouched");
    size_t failed = 12345;
    eqtune_status st = eqt_parallel_for(N, nt, job, &w, &failed, &err);
    int once = 1, values = 1, thread_ok = 1;
    for (size_t i = 0; i < N; i++) {
      once = once && w.runs[i] == 1;
      values = values && w.out[i] == (long)(i * i) + 1;
      thread_ok = thread_ok && w.thread_of[i] < nt;
    }
    snprintf(what, sizeof what, "%zu threads, no failure: EQTUNE_OK", nt);
    TEST_COND(what, st == EQTUNE_OK);
    snprintf(what, sizeof what, "%zu threads: every job ran exactly once", nt);
    TEST_COND(what, once);
    snprintf(what, sizeof what, "%zu threads: job i wrote i*i + 1", nt);
    TEST_COND(what, values);
    snprintf(what, sizeof what, "%zu threads: thread index < thread count", nt);
    TEST_COND(what, thread_ok);
    snprintf(what, sizeof what, "%zu threads, no failure: err and failed not written", nt);
    TEST_COND(what, failed == 12345 && strcmp(err.msg, "untouched") == 0);

    /* failures at 37 (slow: on several threads, 150 and 151 fail earlier in time) and at 150,
     * 151: the report is 37's, with its own status */
    reset(&w, 37, 37, 150, 151);
    st = eqt_parallel_for(N, nt, job, &w, &failed, &err);
    snprintf(what, sizeof what, "%zu threads: the lowest failing index's status (got %d)", nt,
             (int)st);
    TEST_COND(what, st == EQTUNE_ENUMERIC);
    snprintf(what, sizeof what, "%zu threads: failed = 37 (got %zu)", nt, failed);
    TEST_COND(what, failed == 37);
    snprintf(what, sizeof what, "%zu threads: the lowest failing index's message (got \"%.60s\")",
             nt, err.msg);
    TEST_COND(what, strcmp(err.msg, "job 37 failed") == 0);
    int below = 1, at_most_once = 1;
    for (size_t i = 0; i < N; i++) {
      if (i <= 37) below = below && w.runs[i] == 1;
      at_most_once = at_most_once && w.runs[i] <= 1;
    }
    snprintf(what, sizeof what, "%zu threads: every job up to the failing one ran once", nt);
    TEST_COND(what, below);
    snprintf(what, sizeof what, "%zu threads: no job ran twice", nt);
    TEST_COND(what, at_most_once);

    /* fewer jobs than threads; no job at all */
    reset(&w, SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX);
    st = eqt_parallel_for(2, nt, job, &w, NULL, NULL);
    snprintf(what, sizeof what, "%zu threads, 2 jobs: both ran once, threads 0 or 1", nt);
    TEST_COND(what, st == EQTUNE_OK && w.runs[0] == 1 && w.runs[1] == 1 && w.runs[2] == 0 &&
                        w.thread_of[0] < 2 && w.thread_of[1] < 2);
    reset(&w, SIZE_MAX, 0, SIZE_MAX, SIZE_MAX);
    st = eqt_parallel_for(0, nt, job, &w, NULL, NULL);
    snprintf(what, sizeof what, "%zu threads, 0 jobs: EQTUNE_OK, nothing ran", nt);
    TEST_COND(what, st == EQTUNE_OK && w.runs[0] == 0);
  }
  return test_report();
}
