/* eqtune benchmark (a program, not a timed test): the cost of one comfort-objective evaluation
 * (eqtune_objective_evaluate with the file's comfort objective: the envelope and peaks over the
 * analysis band plus the comfort indices at every response point and comfort speed), and of the
 * comfort part alone (eqtune_objective_evaluate_all with and without the comfort spec: the
 * difference). Medians (and minima) over `repeats` runs, wall clock and thread CPU time.
 * Public API only, so that the same file builds against an older tree for a before/after.
 * Usage: eqtune_bench_comfort [repeats [KEY=VALUE ...] [PROBLEM.cfg ...]]
 *        (KEY=VALUE: overrides as eqtune --set gives them, for every problem; default problems
 *        problems/paper-comfort.cfg and problems/paper-comfort-tune.cfg, relative to the
 *        working directory: run it from the repository root) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_timing.h"

#include "eqtune/config.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"

static int bench_problem(const char *path, int repeats, size_t nov, const char *const *ov) {
  eqtune_error err;
  eqtune_problem *p = NULL;
  if (eqtune_problem_load(path, nov, ov, &p, &err) != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", path, err.msg);
    return 1;
  }
  eqtune_optimizer_settings set;
  if (eqtune_problem_optimizer_settings(p, &set, &err) != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", path, err.msg);
    eqtune_problem_destroy(p);
    return 1;
  }
  eqtune_objective_spec comfort = set.objective;
  if (!(eqtune_objective_kind_needs(comfort.kind) & EQTUNE_NEEDS_COMFORT)) {
    /* an envelope objective in the file: evaluate the comfort kinds with its sections */
    comfort.kind = EQTUNE_OBJECTIVE_SPERLING_MAX;
    comfort.track = &p->track;
    comfort.comfort = &p->comfort;
  }
  double *t_all = malloc((size_t)repeats * sizeof *t_all);
  double *t_env = malloc((size_t)repeats * sizeof *t_env);
  double value = 0.0;
  eqtune_objective_evaluation ev;
  for (int r = 0; r < repeats; r++) {
    const double a0 = bench_cpu_s();
    if (eqtune_objective_evaluate(&p->vehicle, &p->analysis, &comfort, &value, NULL, &err) !=
        EQTUNE_OK) {
      fprintf(stderr, "%s: %s\n", path, err.msg);
      return 1;
    }
    const double a1 = bench_cpu_s();
    eqtune_objective_evaluate_all(&p->vehicle, &p->analysis, NULL, &ev, NULL, 0, NULL, &err);
    const double a2 = bench_cpu_s();
    t_all[r] = a1 - a0;
    t_env[r] = a2 - a1;
  }
  const double mins[2] = {bench_minimum(t_all, repeats), bench_minimum(t_env, repeats)};
  const double m_all = bench_median(t_all, repeats), m_env = bench_median(t_env, repeats);
  printf("%s (%s = %.9g): objective evaluation %.2f ms (min %.2f), of which envelope+peaks "
         "%.2f ms (min %.2f): comfort part %.2f ms (min %.2f); CPU time, %d runs\n",
         path, eqtune_objective_kind_name(comfort.kind), value, 1e3 * m_all, 1e3 * mins[0],
         1e3 * m_env, 1e3 * mins[1], 1e3 * (m_all - m_env), 1e3 * (mins[0] - mins[1]), repeats);
  free(t_all);
  free(t_env);
  eqtune_problem_destroy(p);
  return 0;
}

int main(int argc, char **argv) {
  const int repeats = argc > 1 ? atoi(argv[1]) : 11;
  if (repeats < 1) {
    fprintf(stderr, "usage: eqtune_bench_comfort [repeats [PROBLEM.cfg ...]]\n");
    return 2;
  }
  static const char *const defaults[] = {"problems/paper-comfort.cfg",
                                         "problems/paper-comfort-tune.cfg"};
  int rc = 0, first = 2, files = 0;
  const char *ov[64];
  size_t nov = 0;
  for (int i = 2; i < argc; i++)
    if (strchr(argv[i], '=') && nov < 64) ov[nov++] = argv[i];
  for (int i = first; i < argc; i++)
    if (!strchr(argv[i], '=')) {
      rc |= bench_problem(argv[i], repeats, nov, ov);
      files++;
    }
  if (!files)
    for (size_t i = 0; i < sizeof defaults / sizeof *defaults; i++)
      rc |= bench_problem(defaults[i], repeats, nov, ov);
  return rc;
}
