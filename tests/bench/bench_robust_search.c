/* eqtune benchmark (a program, not a timed test): which threads a robust search scales with.
 * Two robust searches of problems/paper-robust.cfg (optimize.robust = true: 2 cases x (64
 * samples + the nominal vehicle) per design, 200 designs):
 *   - the file's own: one shared frequency, GN_DIRECT_L then LN_COBYLA (NLopt asks for one
 *     design at a time);
 *   - each unit's frequency (3 variables) under "auto" (multistart: independent local searches
 *     that the engine may run side by side);
 * each run with everything on one thread, with the search's batches of designs on 2 threads
 * (settings.threads = 2), and with the samples of each design on 2 threads (the robust spec's
 * threads = 2: what the command line does, src/cli/opt_common.c). Wall-clock medians over
 * `runs` runs, the three alternated; checks that every run finds the same design, bit for bit.
 * Usage: eqtune_bench_robust_search [runs [ROBUST.cfg]]   (from the repository root) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_timing.h"

#include "eqtune/config.h"
#include "eqtune/design.h"
#include "eqtune/optimizer.h"

enum { CONFIGS = 3 };
static const char *const CONFIG_NAMES[CONFIGS] = {"one thread", "designs on 2 threads",
                                                  "samples on 2 threads"};

typedef struct {
  const char *what;
  size_t variable_count;
  eqtune_variable_spec variables[3];
  const char *global; /* NULL: the file's */
} search_case;

/* One robust search of `sc` with the search's and the samples' thread counts; its wall time
 * and the best design found into *seconds, x[], *value. */
static int run_search(eqtune_problem *p, const search_case *sc, size_t search_threads, long sample_threads,
                      double *seconds, double *x, double *value, size_t *evaluations) {
  eqtune_error err;
  eqtune_optimizer_settings set;
  eqtune_design *d = NULL;
  if (eqtune_problem_optimizer_settings(p, &set, &err) != EQTUNE_OK ||
      eqtune_design_create(&p->vehicle, sc->variable_count, sc->variables, &d, &err) != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", sc->what, err.msg);
    return 1;
  }
  if (sc->global) {
    snprintf(set.global_algorithm, sizeof set.global_algorithm, "%s", sc->global);
    set.local_algorithm[0] = '\0';
  }
  set.threads = search_threads;
  p->robust_objective.spec.threads = sample_threads;
  eqtune_optimizer_outcome out;
  const double w0 = bench_wall_s();
  const eqtune_status st = eqtune_optimize(d, &p->analysis, &set, &out, &err);
  *seconds = bench_wall_s() - w0;
  if (st != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", sc->what, err.msg);
    eqtune_design_destroy(d);
    return 1;
  }
  memcpy(x, out.best.x, out.dimension * sizeof *x);
  *value = out.best.value;
  *evaluations = out.evaluations;
  eqtune_optimizer_outcome_free(&out);
  eqtune_design_destroy(d);
  return 0;
}

static int bench_case(eqtune_problem *p, const search_case *sc, int runs) {
  static const size_t search_threads[CONFIGS] = {1, 2, 1};
  static const long sample_threads[CONFIGS] = {1, 1, 2};
  double *t = malloc((size_t)(CONFIGS * runs) * sizeof *t);
  double x0[3], v0 = 0.0;
  size_t e0 = 0;
  int same = 1;
  if (!t) return 1;
  for (int r = 0; r < runs; r++)
    for (int c = 0; c < CONFIGS; c++) {
      double x[3], v;
      size_t e;
      if (run_search(p, sc, search_threads[c], sample_threads[c], &t[c * runs + r], x, &v, &e)) {
        free(t);
        return 1;
      }
      if (r == 0 && c == 0) {
        memcpy(x0, x, sizeof x0);
        v0 = v;
        e0 = e;
      } else {
        same &= memcmp(x0, x, sc->variable_count * sizeof *x) == 0 && memcmp(&v0, &v, sizeof v) == 0 && e0 == e;
      }
    }
  printf("%s: %zu evaluations, best %.9g\n", sc->what, e0, v0);
  double med[CONFIGS];
  for (int c = 0; c < CONFIGS; c++) {
    med[c] = bench_median(&t[c * runs], runs);
    printf("  %-22s %7.2f s  speed-up %.2f\n", CONFIG_NAMES[c], med[c], med[0] / med[c]);
  }
  printf("  every run found the same design: %s\n", same ? "yes" : "NO");
  free(t);
  return same ? 0 : 1;
}

int main(int argc, char **argv) {
  const int runs = argc > 1 ? atoi(argv[1]) : 3;
  const char *path = argc > 2 ? argv[2] : "problems/paper-robust.cfg";
  if (runs < 1) {
    fprintf(stderr, "usage: eqtune_bench_robust_search [runs [ROBUST.cfg]]\n");
    return 2;
  }
  static const char *const robust_on[] = {"optimize.robust=true"};
  eqtune_error err;
  eqtune_problem *p = NULL;
  if (eqtune_problem_load(path, 1, robust_on, &p, &err) != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", path, err.msg);
    return 1;
  }
  const search_case cases[2] = {
      {"the file's search (one shared frequency, GN_DIRECT_L + LN_COBYLA)", 1,
       {{"*.frequency_Hz", 4.0, 14.0}}, NULL},
      {"each unit's frequency, \"auto\"", 3,
       {{"eq1.frequency_Hz", 4.0, 14.0}, {"eq2.frequency_Hz", 4.0, 14.0}, {"eq3.frequency_Hz", 4.0, 14.0}},
       "auto"}};
  printf("%s with optimize.robust = true, wall-clock medians of %d runs\n", path, runs);
  int rc = 0;
  for (int i = 0; i < 2; i++) rc |= bench_case(p, &cases[i], runs);
  eqtune_problem_destroy(p);
  return rc;
}
