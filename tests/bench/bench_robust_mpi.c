/* eqtune benchmark (a program, not a timed test) for an -DEQTUNE_MPI=ON build, run under
 * mpirun: the robust evaluation of problems/paper-robust.cfg (2 cases x (64 samples + the
 * nominal vehicle), `envelope_max`) on rank 0 alone, then shared out over every rank as the
 * command line shares it (eqtune_robust_share: rank r evaluates the tasks t with t mod N = r,
 * then one MPI_Allreduce with a bitwise OR of the values' 64-bit patterns), checking that the
 * shared result is the serial one bit for bit. Times are rank 0's wall clock from a barrier to
 * the end of the evaluation (the MPI start-up, about 0.5 s, is not in them; while rank 0
 * evaluates alone the other ranks sleep), medians and minima over `repeats` runs, the serial
 * and the shared runs alternated.
 * Usage: mpirun -n 2 eqtune_bench_robust_mpi [repeats [ROBUST.cfg]]   (from the repository root) */
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mpi.h>

#include "bench_same_result.h"
#include "bench_timing.h"

#include "eqtune/config.h"
#include "eqtune/objective.h"
#include "eqtune/robust.h"

/* The command line's combination (src/cli/mpi_support.c): every entry is filled by one rank,
 * the others' are zero bits, so a bitwise OR gives every rank the filled bits. */
static eqtune_status combine_or(void *user, double *values, size_t count, eqtune_error *err) {
  (void)user;
  (void)err;
  _Static_assert(sizeof(double) == sizeof(uint64_t), "a double is 64 bits");
  while (count > 0) {
    const int k = count > INT_MAX ? INT_MAX : (int)count;
    MPI_Allreduce(MPI_IN_PLACE, values, k, MPI_UINT64_T, MPI_BOR, MPI_COMM_WORLD);
    values += k;
    count -= (size_t)k;
  }
  return EQTUNE_OK;
}

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int repeats = argc > 1 ? atoi(argv[1]) : 11;
  const char *path = argc > 2 ? argv[2] : "problems/paper-robust.cfg";
  eqtune_error err;
  eqtune_problem *p = NULL;
  if (repeats < 1 || eqtune_problem_load(path, 0, NULL, &p, &err) != EQTUNE_OK) {
    if (rank == 0)
      fprintf(stderr, repeats < 1 ? "usage: mpirun -n N eqtune_bench_robust_mpi [repeats [ROBUST.cfg]]\n"
                                  : "%s: %s\n", path, err.msg);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  /* the spec of `eqtune robust` (src/cli/robust_cmd.c) for an envelope objective */
  eqtune_objective_spec objective = {EQTUNE_OBJECTIVE_ENVELOPE_MAX, {1.0, 1.0}, NULL, NULL, 0, NULL};
  eqtune_robust_share share = {(size_t)rank, (size_t)size, combine_or, NULL};
  eqtune_robust_spec serial = {p->case_count, p->cases, p->cases_mean,
                               p->has_scatter ? &p->scatter : NULL, p->statistic,
                               &p->analysis, &objective, 1, NULL};
  eqtune_robust_spec shared = serial;
  shared.share = &share;
  const size_t samples = p->has_scatter ? p->scatter.samples : 0;
  double *t_serial = malloc((size_t)repeats * sizeof *t_serial);
  double *t_shared = malloc((size_t)repeats * sizeof *t_shared);
  eqtune_robust_result *r_serial = NULL, *r_shared = NULL;
  int ok = t_serial && t_shared;
  for (int k = 0; ok && k < repeats; k++) {
    /* rank 0 alone, the others asleep (a blocking MPI wait busy-polls, and its core's work
     * would slow rank 0 down), then every rank */
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank == 0) {
      eqtune_robust_result_destroy(r_serial);
      r_serial = NULL;
      const double w0 = bench_wall_s();
      ok = eqtune_robust_evaluate(&serial, NULL, NULL, &r_serial, &err) == EQTUNE_OK;
      t_serial[k] = bench_wall_s() - w0;
    }
    MPI_Request req;
    MPI_Ibcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
    for (int done = 0; MPI_Test(&req, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done;) {
      const struct timespec pause = {0, 1000 * 1000};
      nanosleep(&pause, NULL);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    eqtune_robust_result_destroy(r_shared);
    r_shared = NULL;
    const double w0 = bench_wall_s();
    ok = ok && eqtune_robust_evaluate(&shared, NULL, NULL, &r_shared, &err) == EQTUNE_OK;
    t_shared[k] = bench_wall_s() - w0;
  }
  int rc = ok ? 0 : 1;
  if (rank == 0 && ok) {
    const double evaluations = (double)(p->case_count * (samples + 1));
    const int same = bench_same_robust_result(r_serial, r_shared);
    const double s_med = bench_median(t_serial, repeats), s_min = bench_minimum(t_serial, repeats);
    const double m_min = bench_minimum(t_shared, repeats), m_med = bench_median(t_shared, repeats);
    printf("%s: %zu cases x (%zu samples + nominal) = %.0f objective evaluations, value %.9g\n",
           path, p->case_count, samples, evaluations, r_serial->value);
    printf("  rank 0 alone: %.2f ms per robust evaluation (min %.2f), %.3f ms per sample evaluation\n",
           1e3 * s_med, 1e3 * s_min, 1e3 * s_med / evaluations);
    printf("  %d ranks    : %.2f ms per robust evaluation (min %.2f), speed-up %.2f (medians), "
           "result %s\n", size, 1e3 * m_med, 1e3 * m_min, s_med / m_med,
           same ? "== the serial result" : "DIFFERS from the serial result");
    printf("  (%d runs each, alternated)\n", repeats);
    rc = same ? 0 : 1;
  } else if (!ok && rank == 0) {
    fprintf(stderr, "eqtune_robust_evaluate: %s\n", err.msg);
  }
  eqtune_robust_result_destroy(r_serial);
  eqtune_robust_result_destroy(r_shared);
  free(t_serial);
  free(t_shared);
  eqtune_problem_destroy(p);
  MPI_Finalize();
  return rc;
}
