/* eqtune benchmark (a program, not a timed test): the cost of a robust evaluation
 * (eqtune_robust_evaluate: every case's nominal vehicle and every scatter sample, one objective
 * evaluation each) of problems/paper-robust.cfg (the paper vehicle, 64 samples, 2 cases), per
 * evaluation and per sample, on 1 and 2 threads (the robust spec's `threads`), checking that 2
 * threads give the 1-thread result bit for bit; then one comfort-objective evaluation
 * (eqtune_objective_evaluate, the file's sperling_max) of problems/paper-comfort-tune.cfg with
 * the adaptive rule and with the 0.01 Hz Simpson grid (comfort.quadrature = "simpson"), at the
 * file's seats and at the analysis' 51 response points. Medians (and minima) over `repeats`
 * runs: wall clock, the thread's CPU time (1 thread) and the process's (2 threads).
 * Usage: eqtune_bench_robust [repeats [ROBUST.cfg [COMFORT.cfg]]]   (run from the repository
 *        root: the default problems are relative to the working directory) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_same_result.h"
#include "bench_timing.h"

#include "eqtune/config.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"
#include "eqtune/robust.h"

typedef struct {
  double wall_med, wall_min, cpu_med;
} timing;

/* The robust spec of the problem as `eqtune robust` builds it (src/cli/robust_cmd.c). */
static eqtune_robust_spec robust_spec(const eqtune_problem *p, eqtune_objective_spec *objective,
                                      long threads) {
  *objective = (eqtune_objective_spec){EQTUNE_OBJECTIVE_ENVELOPE_MAX, {1.0, 1.0}, NULL, NULL, 0, NULL};
  if (p->optimize.present) {
    eqtune_objective_kind_from_name(p->optimize.objective, &objective->kind);
    objective->weights[0] = p->optimize.weights[0];
    objective->weights[1] = p->optimize.weights[1];
  }
  if (p->has_track && (p->comfort.speed_count > 0 || !p->vehicle.excitation.coherent)) {
    objective->track = &p->track;
    objective->comfort = &p->comfort;
  }
  const eqtune_robust_spec spec = {p->case_count, p->cases, p->cases_mean,
                                   p->has_scatter ? &p->scatter : NULL, p->statistic,
                                   &p->analysis, objective, threads, NULL};
  return spec;
}

/* Time `repeats` robust evaluations on `threads` threads; *out keeps the last result. */
static int time_robust(const eqtune_problem *p, long threads, int repeats, timing *t,
                       eqtune_robust_result **out) {
  eqtune_objective_spec objective;
  const eqtune_robust_spec spec = robust_spec(p, &objective, threads);
  double *wall = malloc((size_t)repeats * sizeof *wall);
  double *cpu = malloc((size_t)repeats * sizeof *cpu);
  if (!wall || !cpu) return 1;
  eqtune_error err;
  for (int r = 0; r < repeats; r++) {
    eqtune_robust_result *res = NULL;
    const double w0 = bench_wall_s(), c0 = threads > 1 ? bench_process_cpu_s() : bench_cpu_s();
    const eqtune_status st = eqtune_robust_evaluate(&spec, NULL, NULL, &res, &err);
    cpu[r] = (threads > 1 ? bench_process_cpu_s() : bench_cpu_s()) - c0;
    wall[r] = bench_wall_s() - w0;
    if (st != EQTUNE_OK) {
      fprintf(stderr, "eqtune_robust_evaluate: %s\n", err.msg);
      return 1;
    }
    eqtune_robust_result_destroy(*out);
    *out = res;
  }
  t->wall_min = bench_minimum(wall, repeats);
  t->wall_med = bench_median(wall, repeats);
  t->cpu_med = bench_median(cpu, repeats);
  free(wall);
  free(cpu);
  return 0;
}

static int bench_robust(const char *path, int repeats) {
  eqtune_error err;
  eqtune_problem *p = NULL;
  if (eqtune_problem_load(path, 0, NULL, &p, &err) != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", path, err.msg);
    return 1;
  }
  const size_t samples = p->has_scatter ? p->scatter.samples : 0;
  /* every case evaluates its nominal vehicle and each sample: one objective evaluation each */
  const double evaluations = (double)(p->case_count * (samples + 1));
  eqtune_robust_result *r1 = NULL, *r2 = NULL;
  timing t1, t2;
  int rc = time_robust(p, 1, repeats, &t1, &r1) || time_robust(p, 2, repeats, &t2, &r2);
  if (!rc) {
    printf("%s: %zu cases x (%zu samples + nominal) = %.0f objective evaluations, value %.9g\n",
           path, p->case_count, samples, evaluations, r1->value);
    printf("  1 thread : %.2f ms per robust evaluation (min %.2f; thread CPU %.2f ms), "
           "%.3f ms per sample evaluation (CPU)\n",
           1e3 * t1.wall_med, 1e3 * t1.wall_min, 1e3 * t1.cpu_med, 1e3 * t1.cpu_med / evaluations);
    printf("  2 threads: %.2f ms per robust evaluation (min %.2f; process CPU %.2f ms), "
           "speed-up %.2f (wall medians), result %s\n",
           1e3 * t2.wall_med, 1e3 * t2.wall_min, 1e3 * t2.cpu_med, t1.wall_med / t2.wall_med,
           bench_same_robust_result(r1, r2) ? "== the 1-thread result" : "DIFFERS from the 1-thread result");
    printf("  (%d runs each)\n", repeats);
    rc = bench_same_robust_result(r1, r2) ? 0 : 1;
  }
  eqtune_robust_result_destroy(r1);
  eqtune_robust_result_destroy(r2);
  eqtune_problem_destroy(p);
  return rc;
}

/* Thread CPU time of one comfort-objective evaluation of `path` with the overrides; median. */
static int time_comfort(const char *path, size_t nov, const char *const *ov, int repeats,
                        double *med, double *value) {
  eqtune_error err;
  eqtune_problem *p = NULL;
  eqtune_optimizer_settings set;
  if (eqtune_problem_load(path, nov, ov, &p, &err) != EQTUNE_OK ||
      eqtune_problem_optimizer_settings(p, &set, &err) != EQTUNE_OK) {
    fprintf(stderr, "%s: %s\n", path, err.msg);
    eqtune_problem_destroy(p);
    return 1;
  }
  double *t = malloc((size_t)repeats * sizeof *t);
  if (!t) return 1;
  for (int r = 0; r < repeats; r++) {
    const double c0 = bench_cpu_s();
    if (eqtune_objective_evaluate(&p->vehicle, &p->analysis, &set.objective, value, NULL, &err) !=
        EQTUNE_OK) {
      fprintf(stderr, "%s: %s\n", path, err.msg);
      return 1;
    }
    t[r] = bench_cpu_s() - c0;
  }
  *med = bench_median(t, repeats);
  free(t);
  eqtune_problem_destroy(p);
  return 0;
}

static int bench_comfort_rules(const char *path, int repeats) {
  static const char *const simpson = "comfort.quadrature=\"simpson\"";
  static const char *const analysis = "comfort.points=\"analysis\"";
  const char *const seats_adaptive[] = {NULL};
  const char *const seats_simpson[] = {simpson};
  const char *const grid_adaptive[] = {analysis};
  const char *const grid_simpson[] = {analysis, simpson};
  struct {
    const char *what;
    size_t n;
    const char *const *ov;
  } runs[4] = {{"the file's seats, Simpson 0.01 Hz", 1, seats_simpson},
               {"the file's seats, adaptive", 0, seats_adaptive},
               {"analysis points, Simpson 0.01 Hz", 2, grid_simpson},
               {"analysis points, adaptive", 1, grid_adaptive}};
  double med[4], value[4];
  for (int i = 0; i < 4; i++)
    if (time_comfort(path, runs[i].n, runs[i].ov, repeats, &med[i], &value[i])) return 1;
  printf("%s: one comfort-objective evaluation (eqtune_objective_evaluate, thread CPU, median "
         "of %d)\n", path, repeats);
  for (int i = 0; i < 4; i++)
    printf("  %-36s %7.2f ms  (value %.9g)\n", runs[i].what, 1e3 * med[i], value[i]);
  printf("  adaptive against Simpson: %.1fx cheaper at the seats, %.1fx at the analysis points\n",
         med[0] / med[1], med[2] / med[3]);
  return 0;
}

int main(int argc, char **argv) {
  const int repeats = argc > 1 ? atoi(argv[1]) : 11;
  if (repeats < 1) {
    fprintf(stderr, "usage: eqtune_bench_robust [repeats [ROBUST.cfg [COMFORT.cfg]]]\n");
    return 2;
  }
  const char *robust = argc > 2 ? argv[2] : "problems/paper-robust.cfg";
  const char *comfort = argc > 3 ? argv[3] : "problems/paper-comfort-tune.cfg";
  int rc = bench_robust(robust, repeats);
  rc |= bench_comfort_rules(comfort, repeats);
  return rc;
}
