/* The timers of the benchmark programs (the .c files of tests/bench): wall clock, the CPU
 * time of the calling thread and of the whole process, and the median and minimum of repeated
 * runs. On a shared machine the thread's CPU time is the figure least disturbed by other
 * processes (not by their cache traffic), the minimum the least disturbed run
 * (docs/performance.md). Header only, no library call: the programs that use only the public
 * API build against an older tree for a before/after. Needs _POSIX_C_SOURCE >= 199309L
 * before the first system header. */
#ifndef EQTUNE_BENCH_TIMING_H
#define EQTUNE_BENCH_TIMING_H

#include <stdlib.h>
#include <time.h>

/* Seconds of a monotonic wall clock. */
static inline double bench_wall_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU seconds of the calling thread (preemption does not inflate it). */
static inline double bench_cpu_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU seconds of the whole process, every thread (for work spread over threads). */
static inline double bench_process_cpu_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static inline int bench_cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The median of v[0..n) (n >= 1); sorts v. */
static inline double bench_median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The minimum of v[0..n) (n >= 1). */
static inline double bench_minimum(const double *v, int n) {
  double m = v[0];
  for (int i = 1; i < n; i++) m = v[i] < m ? v[i] : m;
  return m;
}

#endif
