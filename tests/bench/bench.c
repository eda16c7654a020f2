/* eqtune benchmark (a program, not a timed test): µs per frequency of the envelope, ms per
 * objective evaluation, and how both grow with the number of units and response points;
 * the objective evaluation with the grid and the adaptive scan on problem files;
 * with --process, the whole-process time of `eqtune envelope PROBLEM [ARGS...]`.
 * Prints medians (and minima: on a shared machine the least disturbed run) of repeated runs.
 * Usage: eqtune_bench [repeats]
 *        eqtune_bench --scan [repeats [PROBLEM.cfg ...]]   grid vs adaptive on problem files
 *                     (default problems/paper.cfg and problems/paper-pareto.cfg, relative to
 *                     the working directory: run it from the repository root)
 *        eqtune_bench --envelope UNITS STEP_M [repeats [generic]]   one configuration (callgrind);
 *                     "generic" forces the x86-64 baseline kernel instead of AVX2
 *        eqtune_bench --process path/to/eqtune PROBLEM [repeats [ARGS...]] */
#define _DEFAULT_SOURCE /* wait4 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

/* Whole-process time of `exe envelope problem` (stdout to /dev/null), median of `repeats`. */
static void process_time(const char *exe, const char *problem, int repeats, int argc, char **argv);

#include "bench_timing.h"

#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "eqtune/model.h"
#ifndef EQTUNE_BENCH_NO_KERNEL_SWITCH /* defined to build this driver against older versions */
#include "solver/solver_internal.h" /* eqt_solver_set_kernel */
#endif

static int force_generic = 0;

/* The paper's vehicle with `units` elastic units spread over the body. */
static eqtune_vehicle vehicle(eqtune_equipment *eq, int units) {
  eqtune_vehicle v = eqtune_vehicle_default();
  for (int i = 0; i < units; i++) {
    eq[i] = eqtune_equipment_default();
    snprintf(eq[i].name, sizeof eq[i].name, "eq%d", i + 1);
    eq[i].mass_kg = i == units / 2 ? 5000.0 : 1000.0;
    eq[i].position_m = units == 3 ? 10.0 + 2.5 * i : 1.0 + 23.0 * (i + 0.5) / units;
    eq[i].mount = EQTUNE_MOUNT_ELASTIC;
    eq[i].frequency_Hz = 8.0;
  }
  v.equipment = eq;
  v.equipment_count = (size_t)units;
  return v;
}

static void run(int units, double step_m, int repeats, int objective) {
  eqtune_equipment eq[64];
  eqtune_vehicle v = vehicle(eq, units);
  eqtune_model *m;
  eqtune_envelope_ws *ws;
  eqtune_analysis an = eqtune_analysis_default(); /* 3-25 Hz at 0.01 Hz */
  an.response_step_m = step_m;
  an.scan = EQTUNE_SCAN_GRID; /* the per-frequency figures (scan_compare for both) */
  if (eqtune_model_create(&v, &m, NULL) != EQTUNE_OK || eqtune_envelope_ws_create(m, &an, &ws, NULL) != EQTUNE_OK) {
    fprintf(stderr, "bench: setup failed\n");
    exit(1);
  }
#ifndef EQTUNE_BENCH_NO_KERNEL_SWITCH
  if (force_generic) eqt_solver_set_kernel(eqtune_envelope_ws_solver(ws), EQTUNE_KERNEL_GENERIC);
#endif
  size_t nf, np;
  eqtune_envelope_ws_grid(ws, &nf);
  eqtune_envelope_ws_points(ws, &np);
  double *t = malloc((size_t)repeats * sizeof *t);
  eqtune_envelope_summary r;
  for (int i = 0; i < repeats; i++) {
    const double t0 = bench_wall_s();
    if (objective) eqtune_envelope_summarize(ws, &r, NULL, NULL);
    else eqtune_envelope_compute(ws, NULL, NULL, NULL, NULL, NULL);
    t[i] = bench_wall_s() - t0;
  }
  const double mn = bench_minimum(t, repeats), med = bench_median(t, repeats);
  if (objective)
    printf("objective  units=%2d points=%4zu freqs=%zu: %8.3f ms per evaluation (%.0f eval/s; min %.3f ms)\n",
           units, np, nf, 1e3 * med, 1.0 / med, 1e3 * mn);
  else
    printf("envelope   units=%2d points=%4zu freqs=%zu: %8.3f us per frequency (min %.3f)\n", units,
           np, nf, 1e6 * med / (double)nf, 1e6 * mn / (double)nf);
  free(t);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
}

/* One problem file's vehicle at its own analysis: eqtune_envelope_summarize with the grid and with
 * the adaptive scan, alternating (grid, adaptive, grid, ...) so that both see the same load on
 * this shared machine; medians, evaluations per scan and the ratio. */
static void scan_compare(const char *path, int repeats) {
  eqtune_problem *p = NULL;
  eqtune_error err;
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws[2] = {NULL, NULL};
  if (eqtune_problem_load(path, 0, NULL, &p, &err) != EQTUNE_OK ||
      eqtune_model_create(&p->vehicle, &m, &err) != EQTUNE_OK) {
    fprintf(stderr, "bench: %s: %s\n", path, err.msg);
    eqtune_problem_destroy(p);
    return;
  }
  const eqtune_scan scans[2] = {EQTUNE_SCAN_GRID, EQTUNE_SCAN_ADAPTIVE};
  for (int k = 0; k < 2; k++) {
    eqtune_analysis an = p->analysis;
    an.scan = scans[k];
    if (eqtune_envelope_ws_create(m, &an, &ws[k], &err) != EQTUNE_OK) {
      fprintf(stderr, "bench: %s: %s\n", path, err.msg);
      exit(1);
    }
  }
  double *t[2], *c[2];
  for (int k = 0; k < 2; k++) {
    t[k] = malloc((size_t)repeats * sizeof(double));
    c[k] = malloc((size_t)repeats * sizeof(double));
  }
  eqtune_envelope_summary r[2];
  for (int i = 0; i < repeats; i++)
    for (int k = 0; k < 2; k++) {
      const double t0 = bench_wall_s(), c0 = bench_cpu_s();
      if (eqtune_envelope_summarize(ws[k], &r[k], NULL, &err) != EQTUNE_OK) {
        fprintf(stderr, "bench: %s: %s\n", path, err.msg);
        exit(1);
      }
      c[k][i] = bench_cpu_s() - c0;
      t[k][i] = bench_wall_s() - t0;
    }
  const double med[2] = {bench_median(t[0], repeats), bench_median(t[1], repeats)};
  const double cmed[2] = {bench_median(c[0], repeats), bench_median(c[1], repeats)};
  size_t np;
  eqtune_envelope_ws_points(ws[0], &np);
  printf("scan       %s (%zu units, %zu points, step %g Hz):\n", path, p->vehicle.equipment_count,
         np, p->analysis.step_Hz);
  for (int k = 0; k < 2; k++)
    printf("             %-8s %8.3f ms per evaluation (cpu %8.3f ms), %5zu envelope evaluations "
           "(%.2f us each), envelope_max %.9e\n",
           eqtune_scan_name(scans[k]), 1e3 * med[k], 1e3 * cmed[k], r[k].evaluations,
           1e6 * cmed[k] / (double)r[k].evaluations, r[k].envelope_max);
  printf("             adaptive/grid: %.1fx faster (cpu %.1fx), %.1fx fewer evaluations\n",
         med[0] / med[1], cmed[0] / cmed[1], (double)r[0].evaluations / (double)r[1].evaluations);
  for (int k = 0; k < 2; k++) {
    free(t[k]);
    free(c[k]);
  }
  eqtune_envelope_ws_destroy(ws[0]);
  eqtune_envelope_ws_destroy(ws[1]);
  eqtune_model_destroy(m);
  eqtune_problem_destroy(p);
}

static void process_time(const char *exe, const char *problem, int repeats, int argc, char **argv) {
  double *t = malloc((size_t)repeats * sizeof *t), *cpu = malloc((size_t)repeats * sizeof *cpu);
  char **args = malloc((size_t)(argc + 4) * sizeof *args);
  args[0] = (char *)exe;
  args[1] = "envelope";
  args[2] = (char *)problem;
  for (int i = 0; i < argc; i++) args[3 + i] = argv[i];
  args[3 + argc] = NULL;
  for (int i = 0; i < repeats; i++) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    const double t0 = bench_wall_s();
    if (posix_spawn(&pid, exe, &fa, NULL, args, environ) != 0) {
      fprintf(stderr, "bench: cannot run %s\n", exe);
      exit(1);
    }
    int status;
    struct rusage ru;
    wait4(pid, &status, 0, &ru);
    t[i] = bench_wall_s() - t0;
    /* the child's own CPU time: less disturbed by other processes than the wall clock */
    cpu[i] = (double)ru.ru_utime.tv_sec + (double)ru.ru_stime.tv_sec +
             1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    posix_spawn_file_actions_destroy(&fa);
  }
  printf("process    %s envelope %s", exe, problem);
  for (int i = 0; i < argc; i++) printf(" %s", argv[i]);
  printf(" (stdout to /dev/null): %.2f ms median of %d (min %.2f); CPU user+sys %.2f ms median\n",
         1e3 * bench_median(t, repeats), repeats, 1e3 * bench_minimum(t, repeats), 1e3 * bench_median(cpu, repeats));
  free(cpu);
  free(args);
  free(t);
}

int main(int argc, char **argv) {
  if (argc > 3 && strcmp(argv[1], "--process") == 0) {
    process_time(argv[2], argv[3], argc > 4 ? atoi(argv[4]) : 21, argc > 5 ? argc - 5 : 0, argv + 5);
    return 0;
  }
  if (argc > 3 && strcmp(argv[1], "--envelope") == 0) {
    force_generic = argc > 5 && strcmp(argv[5], "generic") == 0;
    run(atoi(argv[2]), atof(argv[3]), argc > 4 ? atoi(argv[4]) : 21, 0);
    return 0;
  }
  if (argc > 1 && strcmp(argv[1], "--scan") == 0) {
    const int repeats = argc > 2 ? atoi(argv[2]) : 21;
    printf("eqtune %s benchmark, median of %d runs, one thread\n", eqtune_version(), repeats);
    if (argc > 3)
      for (int i = 3; i < argc; i++) scan_compare(argv[i], repeats);
    else {
      scan_compare("problems/paper.cfg", repeats);
      scan_compare("problems/paper-pareto.cfg", repeats);
    }
    return 0;
  }
  const int repeats = argc > 1 ? atoi(argv[1]) : 21;
  printf("eqtune %s benchmark, median of %d runs, one thread\n", eqtune_version(), repeats);
  printf("-- the paper vehicle (Table 2: 3 elastic units, 5 attachments, 251 points, 3-25 Hz at 0.01 Hz)\n");
  run(3, 0.1, repeats, 0);
  run(3, 0.1, repeats, 1);
  printf("-- grid vs adaptive scan (eqtune_bench --scan for other problem files)\n");
  scan_compare("problems/paper.cfg", repeats);
  scan_compare("problems/paper-pareto.cfg", repeats);
  printf("-- growth with the number of units (0.1 m points)\n");
  const int units[] = {0, 1, 3, 6, 12, 24};
  for (size_t i = 0; i < sizeof units / sizeof *units; i++) run(units[i], 0.1, repeats, 0);
  printf("-- growth with the number of response points (3 units)\n");
  const double steps[] = {1.0, 0.5, 0.1, 0.05, 0.01};
  for (size_t i = 0; i < sizeof steps / sizeof *steps; i++) run(3, steps[i], repeats, 0);
  return 0;
}
