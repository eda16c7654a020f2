/* The shared set-up of the optimisation commands (opt_common.h). */
#define _POSIX_C_SOURCE 200809L
#include "cli/robust_block.h"
#include "cli/opt_common.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/mpi_support.h"
#include "cli/report.h"
#include "eqtune/sweep.h"
#include "objective/objective_internal.h"

const cli_option opt_report_option = {
    "report", 1, option_path, offsetof(cli_options, report_dir), 0, 0, "directory name",
    "  --report DIR           also write a report: index.html with the result, JSON, CSV of the\n"
    "                         envelopes before and after, SVG plots of the envelopes and layout\n"};
const cli_option opt_threads_option = {
    "threads", 1, option_threads, offsetof(cli_options, threads), 0, 1024,
    "an integer from 0 (every processor) to 1024",
    "  --threads N            threads for the independent searches, or with optimize.robust\n"
    "                         the samples of each design (default every processor; under\n"
    "                         mpirun 1 per rank); the result is the same for any N\n"};

static const char *const OPT_ALGORITHM_HELP =
    "\nAlgorithms (optimize.algorithm.global / .local): any NLopt derivative-free algorithm by\n"
    "name, e.g. GN_ISRES, GN_DIRECT_L, GN_CRS2_LM, GN_MLSL_LDS, GN_ESCH, LN_COBYLA, LN_BOBYQA,\n"
    "LN_SBPLX, LN_NELDERMEAD, AUGLAG. ISRES and COBYLA take the constraints directly; every\n"
    "other algorithm is run inside AUGLAG when the problem has constraints. Gradient-based\n"
    "algorithms (LD_*, GD_*) are refused (eqtune computes no analytic gradients), and so is GN_AGS,\n"
    "which Debian's NLopt does not compile. Default \"auto\" (docs/search.md): one variable gets\n"
    "a grid and Brent's method from its best local minima, stopped at 5e-5 of the range (at most\n"
    "about 200 evaluations); more get a Latin hypercube\n"
    "with clustered local searches (COBYLA, BOBYQA), coordinate scans, a race of CMA-ES runs,\n"
    "a constrained (1+1)-CMA-ES final approach (differential evolution above 32 variables) and\n"
    "a peak-tracked SLSQP finish on the peaks' heights and prominences (finite differences),\n"
    "under one strict budget (optimize.algorithm.max_evaluations). Runs are seeded\n"
    "(optimize.algorithm.seed): the same file gives the same output. Ctrl-C stops and reports\n"
    "the best design so far, marked interrupted (exit status 1).\n"
    "With optimize.robust = true the value searched is the robust one: per operating case\n"
    "(cases) the statistic over the scatter samples, then the worst case or the weighted mean\n"
    "(optimize.cases); the JSON adds a \"robust\" block, the tables a robust line.\n"
    "Exit status 3: no design satisfies the constraints (the output still says why).\n";

const char *opt_notes(char *buf, size_t size) {
  size_t used = (size_t)snprintf(buf, size, "%s\nObjectives (optimize.objective):\n", OPT_ALGORITHM_HELP);
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT && used < size; k++) {
    const eqtune_objective_kind_info *info = eqtune_objective_kind_info_of((eqtune_objective_kind)k);
    used += (size_t)snprintf(buf + used, size - used, "  %-14s %s\n", info->name, info->description);
  }
  return buf;
}

static int opt_progress_cb(void *user, size_t evaluations, double best) {
  opt_progress *p = user;
  if (evaluations % 10 != 0) return 0;
  const double t = elapsed_s(&p->state->start);
  if (t < 0.5) return 0;
  const double eta = t * (double)((long)p->max_evaluations - (long)evaluations) / (double)evaluations;
  fprintf(stderr, "\reqtune: %s %zu/%ld evaluations, best %.6g, %.1f s elapsed, ~%.1f s left   ",
          p->what, evaluations, p->max_evaluations, best, t, eta > 0 ? eta : 0.0);
  p->state->shown = 1;
  return 0;
}

/* The evaluations a run of os->design is expected to take: the search's own expectation (one
 * variable under "auto" stops at its tolerance, at most about 200), and tune's range scans,
 * about 30 evaluations per variable. */
static double opt_expected_evaluations(const opt_session *os, const eqtune_optimizer_settings *set) {
  if (!os->design) return (double)set->max_evaluations;
  double e = (double)eqtune_optimizer_expected_evaluations(os->design, set);
  if (os->info.name && strcmp(os->info.name, "tune") == 0) e += 30.0 * (double)eqtune_design_dimension(os->design);
  return e;
}

void opt_progress_install(opt_session *os, eqtune_optimizer_settings *set, const char *what) {
  os->progress.state = &os->s.progress;
  /* the progress line's "of N" and time left: what the search is expected to take (pareto: its
   * budget, which the front search spends) */
  os->progress.max_evaluations = strcmp(what, "pareto") != 0 ? (long)opt_expected_evaluations(os, set)
                                                             : set->max_evaluations;
  os->progress.what = what;
  if (!os->s.opt.quiet && isatty(STDERR_FILENO)) {
    set->progress = opt_progress_cb;
    set->progress_user = &os->progress;
  }
}

int opt_settings_from_problem(const eqtune_problem *pb, eqtune_optimizer_settings *s) {
  eqtune_error err;
  if (eqtune_problem_optimizer_settings(pb, s, &err) != EQTUNE_OK) {
    error_msg("%s", err.msg);
    return EXIT_USAGE;
  }
  s->stop = &cli_stop_requested;
  return 0;
}

static int opt_begin_session(opt_session *os, int argc, char **argv, int frequencies_only, void *own);

/* Under mpirun with more than one rank, optimize, tune and pareto start on every rank
 * (main.c), and the ranks compare where they stopped and what they read (one allgather):
 * - rank 0 stopped: every rank stops, with rank 0's status (its message is the one shown);
 * - a nominal problem: rank 0 runs it alone, the others stop (exit status rank 0's);
 * - a robust problem: every rank runs the same search in step. Each robust evaluation gives
 *   every rank the share of the samples of cli_mpi_search_share, with the search's designs
 *   evaluated one at a time (opt_robust_threads), so its collectives come in the same order on
 *   every rank, and the ranks agree on Ctrl-C in those collectives. Rank 0 writes
 *   (opt_emit_result). A time limit is refused: each rank would stop its search after a
 *   different evaluation.
 * Returns rc (this rank's) unchanged when not distributed, else -1 to go on or the status. */
static int opt_mpi_agree(opt_session *os, int rc) {
  const int n = cli_mpi_size(), me = cli_mpi_rank();
  if (n == 1) return rc;
  const eqtune_problem *pb = os->s.problem;
  const int mine[2] = {rc, rc < 0 && pb && pb->robust};
  int *all = malloc((size_t)n * sizeof mine);
  if (!all) cli_mpi_abort(EXIT_FAILURE_OTHER); /* stopping alone would leave the rest waiting */
  cli_mpi_allgather(mine, all, sizeof mine);
  int out = all[0];
  const int robust = all[1];
  if (out < 0 && !robust) { /* rank 0 alone, whatever the others read ('-' reaches rank 0 only) */
    free(all);
    return me == 0 ? -1 : EXIT_OK;
  }
  for (int r = 1; r < n && out < 0; r++) {
    if (all[2 * r] >= 0 || all[2 * r + 1] != robust) {
      out = all[2 * r] >= 0 ? all[2 * r] : EXIT_USAGE;
      char what[96];
      if (all[2 * r] >= 0) snprintf(what, sizeof what, "stopped with exit status %d", out);
      else snprintf(what, sizeof what, "read a problem without optimize.robust");
      if (me == 0)
        error_msg("eqtune %s: rank %d of %d %s where rank 0 went on (its messages are not shown): "
                  "every rank must read the same problem file (a path every machine sees; not "
                  "'-': stdin reaches rank 0 only)", os->info.name, r, n, what);
    }
  }
  free(all);
  if (out >= 0 || !robust) return out;
  if (os->set.max_time_s > 0) {
    error_msg("%s: optimize.algorithm.max_time_s: found %g s under mpirun with optimize.robust, "
              "expected 0 (no limit): each rank would stop its search after a different "
              "evaluation; limit the search by optimize.algorithm.max_evaluations", pb->path,
              os->set.max_time_s);
    return EXIT_USAGE;
  }
  (void)cli_mpi_search_share(&os->mpi_share, &os->mpi_stop);
  os->s.problem->robust_objective.spec.share = &os->mpi_share;
  os->set.stop = &os->mpi_stop.stop;
  return -1;
}

/* A robust problem's threads evaluate the samples of each design, and the search's designs go
 * one at a time: measured on the robust tune of the paper vehicle (docs/performance.md), the
 * search's batches of designs on 2 threads ran 0.99x as fast as one thread (its local stages
 * evaluate one design at a time) and the samples 1.8x. Under mpirun the ranks are the
 * parallelism: --threads, when given, counts each rank's threads (default 1). The bytes are
 * the same for any count. */
static void opt_robust_threads(opt_session *os) {
  eqtune_problem *pb = os->s.problem;
  if (!pb || !pb->robust) return;
  const int given = os->s.opt.threads_given;
  pb->robust_objective.spec.threads =
      cli_mpi_size() > 1 ? (given ? eqtune_sweep_threads((int)os->s.opt.threads) : 1) : (long)os->set.threads;
  os->set.threads = 1;
}

int opt_begin(opt_session *os, int argc, char **argv, const command_info *ci, int frequencies_only, void *own) {
  memset(os, 0, sizeof *os);
  os->info = *ci;
  os->info.notes = opt_notes(os->help, sizeof os->help);
  const int rc = opt_mpi_agree(os, opt_begin_session(os, argc, argv, frequencies_only, own));
  if (rc >= 0) opt_end(os);
  else opt_robust_threads(os);
  return rc;
}

static int opt_begin_session(opt_session *os, int argc, char **argv, int frequencies_only, void *own) {
  int rc = session_begin(&os->s, argc, argv, &os->info, own);
  if (rc >= 0) return rc;
  const eqtune_problem *pb = os->s.problem;
  if ((rc = opt_settings_from_problem(pb, &os->set)) != 0) return rc;
  /* --threads N for the independent searches of "auto" and of the front (results do not
   * depend on N); default every processor */
  os->set.threads = (size_t)eqtune_sweep_threads(os->s.opt.threads_given ? (int)os->s.opt.threads : 0);
  /* variables: all of them, or the frequency ones (tune) */
  size_t n = 0;
  eqtune_variable_spec *vars = calloc(pb->optimize.variable_count + 1, sizeof *vars);
  if (!vars) return EXIT_FAILURE_OTHER;
  for (size_t i = 0; i < pb->optimize.variable_count; i++) {
    eqtune_param p;
    size_t units[1], count = 0;
    /* the reader resolved every target already; only its parameter matters here */
    const eqtune_vehicle *v = &pb->vehicle;
    size_t *buf = v->equipment_count > 1 ? malloc(v->equipment_count * sizeof *buf) : units;
    const int ok = buf && eqtune_target_resolve(v, pb->optimize.variables[i].target, &p, buf, &count, NULL);
    if (buf != units) free(buf);
    if (!frequencies_only || (ok && p == EQTUNE_PARAM_FREQUENCY)) vars[n++] = pb->optimize.variables[i];
  }
  if (n == 0 && frequencies_only) {
    /* no frequency variable given: tune one shared frequency of every elastic unit */
    int elastic = 0;
    for (size_t j = 0; j < pb->vehicle.equipment_count; j++)
      elastic |= pb->vehicle.equipment[j].mount == EQTUNE_MOUNT_ELASTIC;
    if (!elastic) {
      free(vars);
      error_msg("%s: tune: the vehicle has no elastically mounted unit to tune", pb->path);
      return EXIT_USAGE;
    }
    snprintf(vars[0].target, sizeof vars[0].target, "*.frequency_Hz");
    vars[0].min = 2.0;
    vars[0].max = 20.0;
    n = 1;
  }
  if (n == 0) {
    free(vars);
    error_msg("%s: optimize.variables: found none, expected at least one design variable, e.g. "
              "variables = ( { target = \"eq1.position_m\"; min = 13.5; max = 20.5; } );",
              pb->path);
    return EXIT_USAGE;
  }
  eqtune_error err;
  eqtune_status st = eqtune_design_create(&pb->vehicle, n, vars, &os->design, &err);
  free(vars);
  if (st != EQTUNE_OK) {
    error_msg("%s: optimize.variables: %s", pb->path, err.msg);
    return EXIT_USAGE;
  }
  if (os->set.global_algorithm[0] && !eqtune_algorithm_known(os->set.global_algorithm)) {
    error_msg("%s: optimize.algorithm.global: found \"%s\", expected an NLopt algorithm name (see "
              "eqtune %s --help)", pb->path, os->set.global_algorithm, os->info.name);
    return EXIT_USAGE;
  }
  if (os->set.local_algorithm[0] && !eqtune_algorithm_known(os->set.local_algorithm)) {
    error_msg("%s: optimize.algorithm.local: found \"%s\", expected an NLopt algorithm name (see "
              "eqtune %s --help)", pb->path, os->set.local_algorithm, os->info.name);
    return EXIT_USAGE;
  }
  eqtune_objective_spec work;
  if ((rc = check_work(&os->s, opt_work_spec(&os->set.objective, &os->set.constraints, &work),
                       robust_block_work(os->s.problem, opt_expected_evaluations(os, &os->set)),
                       robust_block_work_keys(os->s.problem, "optimize.algorithm.max_evaluations"))))
    return rc;
  opt_progress_install(os, &os->set, os->info.name);
  cli_install_stop_handlers();
  return -1;
}

const eqtune_objective_spec *opt_comfort_spec(const eqtune_objective_spec *f) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(f->kind);
  return k && (k->needs & EQTUNE_NEEDS_COMFORT) && f->track ? f : NULL;
}

const eqtune_objective_spec *opt_work_spec(const eqtune_objective_spec *f, const eqtune_constraint_spec *cons,
                                           eqtune_objective_spec *buf) {
  const int stroke = cons && !isnan(cons->max_mount_stroke_mm) && cons->stroke_settings.track;
  const eqtune_objective_spec *c = opt_comfort_spec(f);
  if (c) {
    *buf = *c;
    buf->strokes |= stroke;
    return buf;
  }
  if (stroke) {
    *buf = cons->stroke_settings;
    return buf;
  }
  return NULL;
}

void opt_end(opt_session *os) {
  eqtune_design_destroy(os->design);
  session_end(&os->s);
}

int opt_run_search(opt_session *os, const eqtune_optimizer_settings *set,
                   eqtune_optimizer_outcome *out) {
  eqtune_error err;
  eqtune_status st = eqtune_optimize(os->design, &os->s.problem->analysis, set, out, &err);
  progress_end(&os->s.progress);
  if (st != EQTUNE_OK) {
    error_msg("%s: %s", os->s.problem->path, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  return 0;
}

int opt_precheck_and_search(opt_session *os, char *conflicts, size_t size, size_t *n_conflicts,
                            eqtune_optimizer_outcome *out) {
  *n_conflicts = eqtune_constraints_precheck(&os->set.constraints, os->design, conflicts, size);
  eqtune_optimizer_settings set = os->set;
  if (*n_conflicts > 0) {
    /* no search can help: evaluate the start design only, and say why */
    set.global_algorithm[0] = '\0';
    snprintf(set.local_algorithm, sizeof set.local_algorithm, "LN_COBYLA");
    set.max_evaluations = 1;
  }
  return opt_run_search(os, &set, out);
}

int opt_report(opt_session *os, const double *x_after, const char *json, const report_doc *doc,
               const eqtune_pareto_front *front, const char *const *names) {
  return opt_report_front(os, x_after, json, doc, front, names, NULL, 0, 0);
}

int opt_report_front(opt_session *os, const double *x_after, const char *json,
                     const report_doc *doc, const eqtune_pareto_front *front,
                     const char *const *names, const int *shown, size_t knee, size_t chosen) {
  if (!os->s.opt.report_dir) return 0;
  if (!doc) {
    error_msg("%s: out of memory", os->s.opt.report_dir);
    return EXIT_FAILURE_OTHER;
  }
  const eqtune_vehicle *base = eqtune_design_base(os->design);
  eqtune_vehicle after = *base;
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  if (!eq) return EXIT_FAILURE_OTHER;
  if (x_after) eqtune_design_apply(os->design, x_after, &after, eq);
  char title[1200];
  snprintf(title, sizeof title, "eqtune %s %s", os->s.opt.command, os->s.problem->path);
  report_input in = {.title = title, .before = base, .after = &after,
                     .analysis = &os->s.problem->analysis, .constraints = &os->set.constraints,
                     .front = front,
                     .pareto_names = {names ? names[0] : NULL, names ? names[1] : NULL},
                     .json = json, .result = doc, .pareto_shown = shown,
                     .pareto_knee = front && front->count ? knee + 1 : 0,
                     .pareto_chosen = front && front->count ? chosen + 1 : 0};
  char msg[512];
  const int rc = report_write(os->s.opt.report_dir, &in, msg, sizeof msg);
  free(eq);
  if (rc != 0) {
    error_msg("%s", msg);
    return EXIT_FAILURE_OTHER;
  }
  return 0;
}

/* ---- document pieces ----------------------------------------------------------------------- */

void json_write_design(json_writer *w, const eqtune_design *d, const double *x) {
  json_begin_object(w);
  for (size_t i = 0; i < eqtune_design_dimension(d); i++)
    json_key_number(w, eqtune_design_variable(d, i)->target, x[i]);
  json_end_object(w);
}

void json_write_peaks_of(json_writer *w, const eqtune_envelope_summary *r) {
  json_key_number(w, "envelope_max", r->envelope_max);
  json_write_peak_pair(w, r);
}

void json_write_point(json_writer *w, const eqtune_design *d, const eqtune_design_point *p) {
  json_begin_object(w);
  json_key_number(w, "value", p->value);
  json_key(w, "design");
  json_write_design(w, d, p->x);
  json_write_peaks_of(w, &p->result);
  json_key_bool(w, "feasible", p->feasible);
  json_end_object(w);
}

void json_write_constraints(json_writer *w, size_t n, const eqtune_constraint_value *c) {
  json_begin_array(w);
  for (size_t k = 0; k < n; k++) {
    json_begin_object(w);
    json_key_string(w, "name", c[k].name);
    json_key_number(w, "slack", c[k].slack);
    json_key_string(w, "unit", c[k].unit);
    json_key_bool(w, "satisfied", eqtune_constraints_satisfied(1, &c[k]));
    json_end_object(w);
  }
  json_end_array(w);
}

void json_write_violated(json_writer *w, size_t n, const eqtune_constraint_value *c) {
  json_begin_array(w);
  for (size_t k = 0; k < n; k++)
    if (!eqtune_constraints_satisfied(1, &c[k])) json_string(w, c[k].name);
  json_end_array(w);
}

void table_peak_line(FILE *m, const char *label, const eqtune_envelope_summary *r) {
  fprintf(m, "  %-8s envelope_max %.6e", label, r->envelope_max);
  if (r->has_peak1) fprintf(m, "  peak1 %.6e @ %.4f Hz", r->peak1.value, r->peak1.frequency_Hz);
  else fputs("  peak1 null", m);
  if (r->has_peak2) fprintf(m, "  peak2 %.6e @ %.4f Hz", r->peak2.value, r->peak2.frequency_Hz);
  else fputs("  peak2 null", m);
  fputc('\n', m);
}

void table_constraints(output *o, size_t n, const eqtune_constraint_value *c) {
  if (n == 0) return;
  static const record_column cols[] = {
      {"constraints (slack >= 0 is satisfied)", NULL, 1, 0}, {"slack", "%.6g", 0, 12},
      {"unit", NULL, 1, 4}, {"status", NULL, 1, 0}};
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 4, cols, 0);
  for (size_t k = 0; k < n; k++) {
    record_text(&t, c[k].name);
    /* a slack satisfied within the constraint's tolerance is 0 for a reader (-1.4e-11 m, the
     * rounding of a design on the boundary, is on it); JSON keeps the number */
    const int ok = eqtune_constraints_satisfied(1, &c[k]);
    /* the slack in its quantity's style, as every other table prints the quantity: lengths in m
     * with 3 decimals, frequencies in Hz with 4, mount strokes and sags in mm with 7 significant
     * digits, masses as the design variables (6 significant digits) */
    const double slack = ok && c[k].slack < 0 ? 0.0 : c[k].slack;
    char cell[48];
    if (strcmp(c[k].unit, "m") == 0) snprintf(cell, sizeof cell, "%.3f", slack);
    else if (strcmp(c[k].unit, "Hz") == 0) snprintf(cell, sizeof cell, "%.4f", slack);
    else if (strcmp(c[k].unit, "mm") == 0) snprintf(cell, sizeof cell, "%.6e", slack);
    else snprintf(cell, sizeof cell, "%.6g", slack);
    record_text(&t, cell);
    record_text(&t, c[k].unit);
    record_text(&t, ok ? "ok" : "VIOLATED");
    record_end_row(&t);
  }
  record_end(&t);
}

void opt_say_violated(const char *path, const char *what, size_t n, const eqtune_constraint_value *c) {
  char list[1024];
  size_t used = 0, count = 0;
  list[0] = '\0';
  for (size_t k = 0; k < n; k++) {
    if (eqtune_constraints_satisfied(1, &c[k])) continue;
    count++;
    if (used + 1 < sizeof list) {
      char num[40];
      format_number(num, sizeof num, c[k].slack);
      const int w = snprintf(list + used, sizeof list - used, "%s%s (slack %s %s)",
                             count > 1 ? "; " : "", c[k].name, num, c[k].unit);
      if (w > 0) used += (size_t)w < sizeof list - used ? (size_t)w : sizeof list - 1 - used;
    }
  }
  if (count) error_msg("%s: %s violates %zu constraint%s: %s", path, what, count, count == 1 ? "" : "s", list);
}

int opt_design_peaks_of(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                        const eqtune_objective_spec *objective, const char *path, opt_design_peaks *out) {
  memset(out, 0, sizeof *out);
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  eqtune_envelope_summary r;
  const eqtune_peak *peaks = NULL;
  eqtune_error err;
  eqtune_status st = eqtune_model_create(vehicle, &m, &err);
  if (st == EQTUNE_OK) st = eqtune_envelope_ws_create(m, an, &ws, &err);
  if (st == EQTUNE_OK) st = eqtune_envelope_summarize(ws, &r, &peaks, &err);
  if (st == EQTUNE_OK) {
    out->peaks = malloc((r.peak_count ? r.peak_count : 1) * sizeof *out->peaks);
    if (!out->peaks) st = eqtune_error_set(&err, EQTUNE_ENOMEM, "out of memory");
  }
  if (st == EQTUNE_OK) {
    if (r.peak_count) memcpy(out->peaks, peaks, r.peak_count * sizeof *peaks);
    out->count = r.peak_count;
    band_edge_find(m, ws, an, &r, &out->edge);
    out->warning_count = envelope_warnings(an, &r, peaks, &out->edge, objective, out->warnings, 8);
  }
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  if (st != EQTUNE_OK) {
    error_msg("%s: %s", path, err.msg);
    return EXIT_FAILURE_OTHER;
  }
  return 0;
}

void opt_design_peaks_free(opt_design_peaks *p) {
  free(p->peaks);
  p->peaks = NULL;
  p->count = 0;
}

void json_write_design_peaks(json_writer *w, const opt_design_peaks *p) {
  json_key(w, "peaks");
  json_begin_array(w);
  for (size_t i = 0; i < p->count; i++) json_write_peak(w, &p->peaks[i]);
  json_end_array(w);
  json_write_warnings(w, p->warning_count, (char (*)[WARNING_SIZE])p->warnings);
}

void json_write_search_tail(json_writer *w, const eqtune_design *d, const eqtune_optimizer_outcome *out,
                            const char *conflicts, const opt_design_peaks *peaks) {
  json_key(w, "constraints");
  json_write_constraints(w, out->constraint_count, out->constraints);
  json_key(w, "violated");
  json_write_violated(w, out->constraint_count, out->constraints);
  json_key(w, "conflicts");
  if (conflicts) json_string(w, conflicts); else json_null(w);
  json_write_design_peaks(w, peaks);
  json_key(w, "start");
  json_write_point(w, d, &out->start);
  eqtune_vehicle best;
  eqtune_equipment *eq = NULL;
  if (opt_vehicle_at(d, out->best.x, &best, &eq) == 0) json_write_mounts(w, eqtune_design_base(d), &best);
  free(eq);
}

/* the mount of unit j of v, when it is elastic */
static const eqtune_equipment *elastic_unit(const eqtune_vehicle *v, size_t j) {
  return j < v->equipment_count && v->equipment[j].mount == EQTUNE_MOUNT_ELASTIC ? &v->equipment[j] : NULL;
}

static const char *stated_name(const eqtune_equipment *e) {
  return e->spring == EQTUNE_SPRING_BY_STIFFNESS ? "stiffness_N_m" : "frequency_Hz";
}

void table_mounts(output *o, const eqtune_vehicle *before, const eqtune_vehicle *after,
                  const char *before_name, const char *after_name) {
  const size_t n = before->equipment_count > after->equipment_count ? before->equipment_count
                                                                    : after->equipment_count;
  int any = 0;
  for (size_t j = 0; j < n; j++) any |= elastic_unit(before, j) || elastic_unit(after, j);
  if (!any) return;
  char h[4][48];
  snprintf(h[0], sizeof h[0], "f %s [Hz]", before_name);
  snprintf(h[1], sizeof h[1], "f %s [Hz]", after_name);
  snprintf(h[2], sizeof h[2], "k %s [N/m]", before_name);
  snprintf(h[3], sizeof h[3], "k %s [N/m]", after_name);
  const record_column cols[] = {{"mount (elastic units)", NULL, 1, 22}, {"stated", NULL, 1, 13},
                                {h[0], "%.4f", 0, 12}, {h[1], "%.4f", 0, 12},
                                {h[2], "%.6e", 0, 14}, {h[3], "%.6e", 0, 14}};
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 6, cols, 0);
  for (size_t j = 0; j < n; j++) {
    const eqtune_equipment *side[2] = {elastic_unit(before, j), elastic_unit(after, j)};
    if (!side[0] && !side[1]) continue;
    eqtune_mount_values mv[2];
    for (int s = 0; s < 2; s++)
      if (side[s]) mv[s] = eqtune_equipment_mount_values(side[s]);
    char stated[40];
    if (side[0] && side[1] && side[0]->spring != side[1]->spring)
      snprintf(stated, sizeof stated, "%s, then %s", stated_name(side[0]), stated_name(side[1]));
    else
      snprintf(stated, sizeof stated, "%s", stated_name(side[1] ? side[1] : side[0]));
    record_text(&t, (side[1] ? side[1] : side[0])->name);
    record_text(&t, stated);
    for (int q = 0; q < 2; q++)
      for (int s = 0; s < 2; s++) {
        if (side[s]) record_number(&t, q ? mv[s].stiffness_N_m : mv[s].frequency_Hz);
        else record_empty(&t);
      }
    record_end_row(&t);
  }
  record_end(&t);
}

static void json_mount_side(json_writer *w, const char *key, const eqtune_equipment *e) {
  json_key(w, key);
  if (!e) {
    json_null(w);
    return;
  }
  const eqtune_mount_values mv = eqtune_equipment_mount_values(e);
  json_begin_object(w);
  json_key_string(w, "stated", stated_name(e));
  json_key_number(w, "frequency_Hz", mv.frequency_Hz);
  json_key_number(w, "stiffness_N_m", mv.stiffness_N_m);
  json_key_number(w, "damping_ratio", mv.damping_ratio);
  json_key_number(w, "damping_Ns_m", mv.damping_Ns_m);
  json_end_object(w);
}

void json_write_mounts(json_writer *w, const eqtune_vehicle *before, const eqtune_vehicle *after) {
  const size_t n = before->equipment_count > after->equipment_count ? before->equipment_count
                                                                    : after->equipment_count;
  json_key(w, "mounts");
  json_begin_array(w);
  for (size_t j = 0; j < n; j++) {
    const eqtune_equipment *b = elastic_unit(before, j), *a = elastic_unit(after, j);
    if (!a && !b) continue;
    json_begin_object(w);
    json_key_string(w, "unit", (a ? a : b)->name);
    json_mount_side(w, "before", b);
    json_mount_side(w, "after", a);
    json_end_object(w);
  }
  json_end_array(w);
}

int opt_vehicle_at(const eqtune_design *d, const double *x, eqtune_vehicle *v,
                   eqtune_equipment **equipment) {
  const eqtune_vehicle *base = eqtune_design_base(d);
  *equipment = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof **equipment);
  if (!*equipment) {
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  eqtune_design_apply(d, x, v, *equipment);
  return 0;
}

int table_mounts_at(output *o, const eqtune_design *d, const double *x, const char *after_name) {
  eqtune_vehicle v;
  eqtune_equipment *eq = NULL;
  if (opt_vehicle_at(d, x, &v, &eq) != 0) return EXIT_FAILURE_OTHER;
  table_mounts(o, eqtune_design_base(d), &v, "as given", after_name);
  free(eq);
  return 0;
}

void table_design_peaks(output *o, const opt_design_peaks *p, const eqtune_envelope_summary *r) {
  static const record_column cols[] = {{"peaks of the design", NULL, 1, 20}, {"frequency_Hz", "%.4f", 0, 12},
                                       {"value", "%.6e", 0, 14}, {"position_m", "%.3f", 0, 10},
                                       {"prominence", "%.6e", 0, 14}};
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 5, cols, 0);
  for (size_t i = 0; i < p->count; i++) {
    record_text(&t, peak_label(r, &p->peaks[i]));
    record_number(&t, p->peaks[i].frequency_Hz);
    record_number(&t, p->peaks[i].value);
    record_number(&t, p->peaks[i].position_m);
    record_number(&t, p->peaks[i].prominence);
    record_end_row(&t);
  }
  record_end(&t);
  /* the warnings go to stderr once (print_warnings), as for peaks; not into the table too */
}

int opt_design_peaks_at(const opt_session *os, const double *x, opt_design_peaks *out) {
  const eqtune_vehicle *base = eqtune_design_base(os->design);
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  if (!eq) {
    memset(out, 0, sizeof *out);
    return EXIT_FAILURE_OTHER;
  }
  eqtune_vehicle v;
  eqtune_design_apply(os->design, x, &v, eq);
  const int rc = opt_design_peaks_of(&v, &os->s.problem->analysis, &os->set.objective, os->s.problem->path, out);
  free(eq);
  return rc;
}

void json_write_outcome_head(json_writer *w, const char *objective, const eqtune_design *d,
                             const eqtune_optimizer_outcome *out, int feasible) {
  json_key_string(w, "objective", objective);
  json_key_number(w, "value", out->best.value);
  json_key(w, "design");
  json_write_design(w, d, out->best.x);
  json_write_peaks_of(w, &out->best.result);
  json_key_bool(w, "feasible", feasible);
  json_key_integer(w, "evaluations", (long long)out->evaluations);
  json_key_bool(w, "interrupted", out->interrupted);
}
