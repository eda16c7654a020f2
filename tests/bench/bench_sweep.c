/* eqtune sweep benchmark (a program, not a timed test): grid points per second of
 * eqtune_sweep_eval on 1 and 2 threads (and more if asked), on problems/paper.cfg's vehicle and
 * analysis with a 2-axis grid (eq1.position_m 13.5:20.5:1 x *.frequency_Hz 5:12:1, 64 points),
 * evaluated in the command's blocks of 64 rows per thread. Prints medians of repeated runs, the
 * speed-up over one thread, and checks that every thread count gives the serial rows.
 * Usage: eqtune_bench_sweep [repeats [max_threads [problem.cfg]]] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_timing.h"

#include "eqtune/config.h"
#include "eqtune/sweep.h"

#ifndef EQTUNE_SOURCE_DIR
#define EQTUNE_SOURCE_DIR "."
#endif

/* One pass over the grid in blocks of 64·threads rows; returns seconds. */
static double pass(const eqtune_sweep *sw, int threads, eqtune_sweep_row *rows) {
  const size_t n = eqtune_sweep_row_count(sw), block = 64 * (size_t)threads;
  const double t0 = bench_wall_s();
  for (size_t i0 = 0; i0 < n; i0 += block) {
    const size_t i1 = n - i0 < block ? n : i0 + block;
    eqtune_error err;
    if (eqtune_sweep_eval(sw, i0, i1, threads, rows + i0, NULL, &err) != EQTUNE_OK) {
      fprintf(stderr, "bench_sweep: %s\n", err.msg);
      exit(1);
    }
  }
  return bench_wall_s() - t0;
}

int main(int argc, char **argv) {
  const int repeats = argc > 1 ? atoi(argv[1]) : 5;
  const int max_threads = argc > 2 ? atoi(argv[2]) : 2;
  const char *path = argc > 3 ? argv[3] : EQTUNE_SOURCE_DIR "/problems/paper.cfg";
  if (repeats < 1 || max_threads < 1) {
    fprintf(stderr, "usage: eqtune_bench_sweep [repeats [max_threads [problem.cfg]]]\n");
    return 2;
  }
  eqtune_problem *pb = NULL;
  eqtune_error err;
  if (eqtune_problem_load(path, 0, NULL, &pb, &err) != EQTUNE_OK) {
    fprintf(stderr, "bench_sweep: %s\n", err.msg);
    return 1;
  }
  eqtune_sweep_axis axes[2];
  if (eqtune_sweep_axis_parse("eq1.position_m=13.5:20.5:1", &axes[0], &err) != EQTUNE_OK ||
      eqtune_sweep_axis_parse("*.frequency_Hz=5:12:1", &axes[1], &err) != EQTUNE_OK) {
    fprintf(stderr, "bench_sweep: %s\n", err.msg);
    return 1;
  }
  eqtune_sweep_spec spec = eqtune_sweep_spec_default();
  spec.vehicle = &pb->vehicle;
  spec.analysis = &pb->analysis;
  spec.axis_count = 2;
  spec.axes = axes;
  eqtune_sweep *sw = NULL;
  if (eqtune_sweep_create(&spec, &sw, &err) != EQTUNE_OK) {
    fprintf(stderr, "bench_sweep: %s\n", err.msg);
    return 1;
  }
  const size_t n = eqtune_sweep_row_count(sw);
  size_t nf = eqtune_band_grid(pb->analysis.band_Hz, pb->analysis.step_Hz, NULL);
  size_t np = eqtune_response_points(pb->vehicle.body.length_m, pb->analysis.response_step_m, NULL);
  printf("eqtune %s sweep benchmark: %s, %zu grid points (8 x 8), %zu frequencies x %zu points\n"
         "per row; median of %d passes; OpenMP %s\n",
         eqtune_version(), path, n, nf, np, repeats,
         eqtune_sweep_threads(2) == 2 ? "on" : "off (every thread count runs serially)");
  eqtune_sweep_row *serial = malloc(n * sizeof *serial), *rows = malloc(n * sizeof *rows);
  double *t = malloc((size_t)repeats * sizeof *t);
  if (!serial || !rows || !t) return 1;
  double t1 = 0.0;
  for (int threads = 1; threads <= max_threads; threads++) {
    pass(sw, threads, rows); /* warm-up */
    for (int r = 0; r < repeats; r++) t[r] = pass(sw, threads, rows);
    const double med = bench_median(t, repeats);
    if (threads == 1) {
      t1 = med;
      memcpy(serial, rows, n * sizeof *rows);
    }
    const int same = memcmp(serial, rows, n * sizeof *rows) == 0;
    printf("threads %d: %8.1f grid points/s  (%.2f ms per point, %.3f s per pass, min %.3f, "
           "max %.3f), speed-up %.2f, rows %s the serial rows\n",
           threads, (double)n / med, 1e3 * med / (double)n, med, t[0], t[repeats - 1], t1 / med,
           same ? "==" : "DIFFER FROM");
    if (!same) return 1;
  }
  free(serial);
  free(rows);
  free(t);
  eqtune_sweep_destroy(sw);
  eqtune_sweep_axis_free(&axes[0]);
  eqtune_sweep_axis_free(&axes[1]);
  eqtune_problem_destroy(pb);
  return 0;
}
