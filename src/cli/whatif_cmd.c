/* eqtune whatif: the same evaluation (or optimisation) before and after --set changes. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"
#include "cli/report.h"
#include "objective/objective_internal.h"

static const cli_option OPTIMIZE = {
    "optimize", 0, option_flag, offsetof(cli_options, optimize), 0, 0, NULL,
    "  --optimize             optimise before and after instead of evaluating as given\n"};

static const cli_option REPORT = {
    "report", 1, option_path, offsetof(cli_options, report_dir), 0, 0, "directory name",
    "  --report DIR           also write a report of the two vehicles (JSON, CSV, SVG plots)\n"};

static const cli_option *const OPTIONS[] = {&OPTIMIZE, &REPORT, NULL};
const command_info whatif_info = {
    "whatif", "--set KEY=VALUE [--set ...] [--optimize] [--report DIR] [options]",
    "The same evaluation before and after the --set changes, side by side, with the\n"
    "differences: the envelope peaks and the objective of the optimize section (default\n"
    "envelope_max); with --optimize, the optimisation of the optimize section before and after\n"
    "(e.g. \"if the converter must move 1.5 m toward bogie 2, what do we lose\").",
    OPTIONS,
    "\nExit status 3: with --optimize, no design satisfies the constraints before or after.\n"};

typedef struct {
  double value;
  eqtune_envelope_summary result;
  double *x;   /* optimised design, or NULL */
  int feasible;
  int interrupted;
  size_t evaluations;
} whatif_side;

static int whatif_side_run(opt_session *os, const eqtune_problem *pb, int optimize, whatif_side *w) {
  memset(w, 0, sizeof *w);
  eqtune_error err;
  eqtune_optimizer_settings set;
  int rc = opt_settings_from_problem(pb, &set);
  if (rc) return rc;
  if (!optimize) {
    w->feasible = 1;
    if (eqtune_objective_evaluate(&pb->vehicle, &pb->analysis, &set.objective, &w->value, &w->result, &err) != EQTUNE_OK) {
      error_msg("%s: %s", pb->path, err.msg);
      return EXIT_FAILURE_OTHER;
    }
    return 0;
  }
  eqtune_design *d = NULL;
  if (eqtune_design_create(&pb->vehicle, pb->optimize.variable_count, pb->optimize.variables, &d, &err) != EQTUNE_OK) {
    error_msg("%s: optimize.variables: %s", pb->path, err.msg);
    return EXIT_USAGE;
  }
  set.progress = os->set.progress;
  set.progress_user = os->set.progress_user;
  eqtune_optimizer_outcome out;
  eqtune_status st = eqtune_optimize(d, &pb->analysis, &set, &out, &err);
  progress_end(&os->s.progress);
  if (st == EQTUNE_EINTERRUPTED) {
    /* stopped before even the start design was evaluated */
    eqtune_design_destroy(d);
    w->interrupted = 1;
    w->value = NAN;
    return 0;
  }
  if (st != EQTUNE_OK) {
    eqtune_design_destroy(d);
    error_msg("%s: %s", pb->path, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  w->value = out.best.value;
  w->result = out.best.result;
  w->feasible = out.best.feasible;
  w->interrupted = out.interrupted;
  w->evaluations = out.evaluations;
  w->x = out.best.x;
  out.best.x = NULL;
  eqtune_optimizer_outcome_free(&out);
  eqtune_design_destroy(d);
  return 0;
}

/* The vehicle of one side: the problem's as given, or its optimised design (x). */
static int side_vehicle(const eqtune_problem *pb, const double *x, eqtune_vehicle *v,
                        eqtune_equipment **eq) {
  *eq = NULL;
  if (!x) {
    *v = pb->vehicle;
    return 0;
  }
  eqtune_design *d = NULL;
  eqtune_error err;
  if (eqtune_design_create(&pb->vehicle, pb->optimize.variable_count, pb->optimize.variables, &d,
                           &err) != EQTUNE_OK) {
    error_msg("%s: optimize.variables: %s", pb->path, err.msg);
    return EXIT_FAILURE_OTHER;
  }
  const int rc = opt_vehicle_at(d, x, v, eq);
  if (rc == 0) v->equipment = *eq;
  eqtune_design_destroy(d);
  return rc;
}

static void json_whatif_side(json_writer *w, const eqtune_problem *pb, const whatif_side *s,
                             const robust_block *rb) {
  json_begin_object(w);
  json_key_number(w, "value", s->value);
  json_write_peaks_of(w, &s->result);
  if (s->x) {
    json_key(w, "design");
    json_begin_object(w);
    for (size_t i = 0; i < pb->optimize.variable_count; i++)
      json_key_number(w, pb->optimize.variables[i].target, s->x[i]);
    json_end_object(w);
    json_key_bool(w, "feasible", s->feasible);
    json_key_integer(w, "evaluations", (long long)s->evaluations);
    json_key_bool(w, "interrupted", s->interrupted);
  }
  robust_block_write_json(w, rb); /* optimize.robust */
  json_end_object(w);
}

/* A peak's value or frequency, NAN when missing (an empty cell). */
static double peak_field(const eqtune_envelope_summary *r, int which, int frequency) {
  const int has = which == 1 ? r->has_peak1 : r->has_peak2;
  const eqtune_peak *p = which == 1 ? &r->peak1 : &r->peak2;
  return has ? (frequency ? p->frequency_Hz : p->value) : NAN;
}

/* The evaluations a search of the problem's optimize section is expected to take
 * (eqtune_optimizer_expected_evaluations); its budget when the design cannot be made (the
 * search itself then says why). */
static double expected_evaluations(const eqtune_problem *pb, const eqtune_optimizer_settings *set) {
  eqtune_design *d = NULL;
  if (eqtune_design_create(&pb->vehicle, pb->optimize.variable_count, pb->optimize.variables, &d, NULL) != EQTUNE_OK)
    return (double)set->max_evaluations;
  const double e = (double)eqtune_optimizer_expected_evaluations(d, set);
  eqtune_design_destroy(d);
  return e;
}

/* Both sides of the what-if and what is reported of them. */
typedef struct {
  const cli_options *opt;
  const eqtune_problem *before_problem, *after_problem;
  const eqtune_objective_spec *objective_spec;
  const eqtune_constraint_spec *constraints;
  whatif_side before, after;
  eqtune_vehicle vb, va;        /* the mounts of both sides, as evaluated */
  robust_block rb, ra;          /* optimize.robust: both sides' robust values */
  const char *objective;        /* its name */
  int interrupted;
  char warnings[1][WARNING_SIZE];
  size_t n_warnings;
} whatif_result;

/* The problem before the change, and the work of two searches (with --optimize). 0 or the exit
 * status. */
static int whatif_prepare(opt_session *os, eqtune_problem **before) {
  eqtune_error err;
  if (os->s.opt.set_count == 0) {
    error_msg("eqtune whatif: no --set given: a what-if needs at least one change, e.g. "
              "--set equipment.eq1.position_m=17");
    return EXIT_USAGE;
  }
  if (eqtune_problem_load(os->s.opt.problem, 0, NULL, before, &err) != EQTUNE_OK) {
    error_msg("%s", err.msg);
    return EXIT_USAGE;
  }
  const eqtune_problem *after = os->s.problem;
  if (os->s.opt.optimize && ((*before)->optimize.variable_count == 0 || after->optimize.variable_count == 0)) {
    error_msg("%s: whatif --optimize: optimize.variables: found none, expected the design variables to optimise",
              after->path);
    return EXIT_USAGE;
  }
  int rc = opt_settings_from_problem(after, &os->set);
  if (rc != 0 || !os->s.opt.optimize) return rc;
  /* two searches: the file's budget before the change, the changed one's after it */
  eqtune_optimizer_settings before_set;
  if ((rc = opt_settings_from_problem(*before, &before_set)) != 0) return rc;
  /* each as the search expects to spend it (one variable under "auto" stops at its tolerance) */
  const double e = expected_evaluations(*before, &before_set) + expected_evaluations(after, &os->set);
  eqtune_objective_spec work;
  return check_work(&os->s, opt_work_spec(&os->set.objective, &os->set.constraints, &work),
                    robust_block_work(after, e),
                    robust_block_work_keys(after, "optimize.algorithm.max_evaluations (before and after)"));
}

/* The band-edge rule (docs/model.md), once: the vehicle after the change, else before it. */
static void whatif_band_edge(whatif_result *z) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(z->objective_spec->kind);
  const int comfort = k && (k->needs & EQTUNE_NEEDS_COMFORT);
  band_edge_finding edge;
  int side = 0; /* 1 after, 2 before */
  if (!comfort && !z->after.interrupted) {
    band_edge_find_vehicle(&z->after_problem->vehicle, &z->after_problem->analysis, &z->after.result, &edge);
    if (edge.at_edge) side = 1;
  }
  if (!comfort && !side && !z->before.interrupted) {
    band_edge_find_vehicle(&z->before_problem->vehicle, &z->before_problem->analysis, &z->before.result, &edge);
    if (edge.at_edge) side = 2;
  }
  if (side) {
    char sentence[WARNING_SIZE - 24];
    band_edge_sentence(&edge, side == 1 ? &z->after_problem->analysis : &z->before_problem->analysis,
                       z->objective_spec, sentence, sizeof sentence);
    snprintf(z->warnings[0], WARNING_SIZE, "%s%s", side == 2 ? "before the change: " : "", sentence);
    z->n_warnings = 1;
  }
}

static void whatif_json(json_writer *w, const void *result) {
  const whatif_result *z = result;
  const whatif_side *wb = &z->before, *wa = &z->after;
  json_key_string(w, "objective", z->objective);
  json_key(w, "overrides");
  json_begin_array(w);
  for (size_t i = 0; i < z->opt->set_count; i++) json_string(w, z->opt->sets[i]);
  json_end_array(w);
  json_key_bool(w, "optimized", z->opt->optimize);
  json_key_bool(w, "interrupted", z->interrupted);
  json_key(w, "before");
  json_whatif_side(w, z->before_problem, wb, &z->rb);
  json_key(w, "after");
  json_whatif_side(w, z->after_problem, wa, &z->ra);
  json_key(w, "difference");
  json_begin_object(w);
  json_key_number(w, "value", wa->value - wb->value);
  json_key_number(w, "envelope_max", wa->result.envelope_max - wb->result.envelope_max);
  for (int p = 1; p <= 2; p++) {
    json_key(w, p == 1 ? "peak1" : "peak2");
    const double vb = peak_field(&wb->result, p, 0), va = peak_field(&wa->result, p, 0);
    if (isfinite(vb) && isfinite(va)) {
      json_begin_object(w);
      json_key_number(w, "value", va - vb);
      json_key_number(w, "frequency_Hz", peak_field(&wa->result, p, 1) - peak_field(&wb->result, p, 1));
      json_end_object(w);
    } else {
      json_null(w);
    }
  }
  json_end_object(w);
  json_write_mounts(w, &z->vb, &z->va);
  json_write_warnings(w, z->n_warnings, (char (*)[WARNING_SIZE])z->warnings);
}

/* The quantities before and after, with the difference (and, for people, the change in %). */
static void whatif_quantities(output *o, output_format format, const whatif_result *z) {
  const int csv = format == FORMAT_CSV;
  const eqtune_envelope_summary *rb = &z->before.result, *ra = &z->after.result;
  const double rows[][2] = {{z->before.value, z->after.value},
                            {rb->envelope_max, ra->envelope_max},
                            {peak_field(rb, 1, 0), peak_field(ra, 1, 0)},
                            {peak_field(rb, 1, 1), peak_field(ra, 1, 1)},
                            {peak_field(rb, 2, 0), peak_field(ra, 2, 0)},
                            {peak_field(rb, 2, 1), peak_field(ra, 2, 1)}};
  const char *names[] = {z->objective, "envelope_max", "peak1", "peak1_frequency_Hz", "peak2", "peak2_frequency_Hz"};
  static const record_column cols[] = {{"quantity", NULL, 1, 22}, {"before", "%.6e", 0, 14},
                                       {"after", "%.6e", 0, 14},  {"difference", "%+.6e", 0, 14},
                                       {"change", "%+.1f%%", 0, 8}};
  record_table t;
  record_begin(&t, o, format, csv ? 4 : 5, cols, 0);
  /* the objective row only when it is not envelope_max itself */
  for (int r = strcmp(z->objective, "envelope_max") == 0 ? 1 : 0; r < 6; r++) {
    record_text(&t, names[r]);
    if (!csv && (r == 3 || r == 5)) {
      /* frequencies as in every table: Hz with 4 decimals */
      char cell[3][40];
      snprintf(cell[0], sizeof cell[0], "%.4f", rows[r][0]);
      snprintf(cell[1], sizeof cell[1], "%.4f", rows[r][1]);
      snprintf(cell[2], sizeof cell[2], "%+.4f", rows[r][1] - rows[r][0]);
      const int have[3] = {isfinite(rows[r][0]), isfinite(rows[r][1]), isfinite(rows[r][0]) && isfinite(rows[r][1])};
      for (int k = 0; k < 3; k++) {
        if (have[k]) record_text(&t, cell[k]);
        else record_empty(&t);
      }
    } else {
      record_number(&t, rows[r][0]);
      record_number(&t, rows[r][1]);
      record_number(&t, rows[r][1] - rows[r][0]);
    }
    if (!csv) {
      const int relative = r != 3 && r != 5 && rows[r][0] != 0.0;
      if (relative) record_number(&t, 100.0 * (rows[r][1] - rows[r][0]) / rows[r][0]);
      else record_empty(&t);
    }
    record_end_row(&t);
  }
  record_end(&t);
}

/* Both optimised designs, side by side. */
static void whatif_designs(output *o, const whatif_result *z) {
  static const record_column dcols[] = {{"optimised design", NULL, 1, 22}, {"before", "%.6g", 0, 14},
                                        {"after", "%.6g", 0, 14}};
  const eqtune_optimize_spec *b = &z->before_problem->optimize, *a = &z->after_problem->optimize;
  record_table dt;
  record_begin(&dt, o, FORMAT_TABLE, 3, dcols, 0);
  const size_t nb = b->variable_count, na = a->variable_count;
  for (size_t i = 0; i < (nb > na ? nb : na); i++) {
    record_text(&dt, i < na ? a->variables[i].target : b->variables[i].target);
    if (i < nb && z->before.x) record_number(&dt, z->before.x[i]);
    else record_empty(&dt);
    if (i < na && z->after.x) record_number(&dt, z->after.x[i]);
    else record_empty(&dt);
    record_end_row(&dt);
  }
  record_text(&dt, "feasible");
  record_text(&dt, z->before.feasible ? "yes" : "NO");
  record_text(&dt, z->after.feasible ? "yes" : "NO");
  record_end_row(&dt);
  record_end(&dt);
}

static int whatif_records(output *o, output_format format, const void *result) {
  const whatif_result *z = result;
  const int optimized = z->opt->optimize;
  if (format == FORMAT_CSV) {
    whatif_quantities(o, format, z);
    return 0;
  }
  fprintf(o->mem, "# eqtune whatif %s%s:", z->after_problem->path, optimized ? " (optimised before and after)" : "");
  for (size_t i = 0; i < z->opt->set_count; i++) fprintf(o->mem, " %s", z->opt->sets[i]);
  fputc('\n', o->mem);
  whatif_quantities(o, format, z);
  robust_block_write_line(o->mem, &z->rb, "before");
  robust_block_write_line(o->mem, &z->ra, "after");
  table_mounts(o, &z->vb, &z->va, optimized ? "before, optimised" : "before", optimized ? "after, optimised" : "after");
  if (optimized) whatif_designs(o, z);
  return 0;
}

/* The report: before and after vehicles as evaluated. */
static int whatif_report(opt_session *os, const char *json, const report_doc *doc, const void *result) {
  const whatif_result *z = result;
  if (!os->s.opt.report_dir) return 0;
  eqtune_vehicle av = z->after_problem->vehicle;
  char title[1200];
  snprintf(title, sizeof title, "eqtune whatif %s", z->after_problem->path);
  report_input in = {.title = title, .before = &z->before_problem->vehicle, .after = &av,
                     .analysis = &z->after_problem->analysis, .constraints = z->constraints, .json = json,
                     .result = doc};
  char msg[512];
  if (report_write(os->s.opt.report_dir, &in, msg, sizeof msg) != 0) {
    error_msg("%s", msg);
    return EXIT_FAILURE_OTHER;
  }
  return 0;
}

static void whatif_infeasible(const char *path, const void *result) {
  const whatif_result *z = result;
  const int b = !z->before.feasible, a = !z->after.feasible;
  error_msg("%s: no design satisfies the constraints %s", path,
            b && a ? "before or after the change" : b ? "before the change" : "after the change");
}

/* Both sides evaluated or optimised, their band-edge warning and their mounts. 0 or the exit
 * status. */
static int whatif_run(opt_session *os, whatif_result *z, eqtune_equipment **eqb, eqtune_equipment **eqa) {
  int rc;
  opt_progress_install(os, &os->set, "whatif");
  cli_install_stop_handlers();
  if ((rc = whatif_side_run(os, z->before_problem, os->s.opt.optimize, &z->before)) != 0) return rc;
  if (z->before.interrupted) {
    z->after.interrupted = 1; /* Ctrl-C during the first search: the second is not run */
    z->after.value = NAN;
    z->after.result.envelope_max = NAN;
  } else if ((rc = whatif_side_run(os, z->after_problem, os->s.opt.optimize, &z->after)) != 0) {
    return rc;
  }
  z->interrupted = z->before.interrupted || z->after.interrupted;
  whatif_band_edge(z);
  z->objective = z->after_problem->optimize.present ? z->after_problem->optimize.objective : "envelope_max";
  /* the mounts of both sides, as evaluated: a mass change keeps the stated f or k */
  if ((rc = side_vehicle(z->before_problem, z->before.x, &z->vb, eqb)) != 0 ||
      (rc = side_vehicle(z->after_problem, z->after.x, &z->va, eqa)) != 0)
    return rc;
  if ((rc = robust_block_of(z->before_problem, &z->vb, &os->set.objective, NULL, &z->rb)) != 0) return rc;
  return robust_block_of(z->after_problem, &z->va, &os->set.objective, NULL, &z->ra);
}

int cmd_whatif(int argc, char **argv) {
  opt_session os;
  memset(&os, 0, sizeof os);
  int rc = session_begin(&os.s, argc, argv, &whatif_info, NULL);
  if (rc >= 0) return rc;
  eqtune_problem *before = NULL;
  eqtune_equipment *eqb = NULL, *eqa = NULL;
  whatif_result z = {.opt = &os.s.opt, .after_problem = os.s.problem, .objective_spec = &os.set.objective,
                     .constraints = &os.set.constraints};
  if ((rc = whatif_prepare(&os, &before)) == 0) {
    z.before_problem = before;
    if ((rc = whatif_run(&os, &z, &eqb, &eqa)) == 0) {
      const opt_emit e = {.result = &z,
                          .json_keys = whatif_json,
                          .records = whatif_records,
                          .report = whatif_report,
                          .warning_count = z.n_warnings,
                          .warnings = z.warnings,
                          .interrupted = z.interrupted,
                          .interrupted_note = "the output shows the best designs found so far",
                          .infeasible = os.s.opt.optimize && (!z.before.feasible || !z.after.feasible),
                          .say_infeasible = whatif_infeasible};
      rc = opt_emit_result(&os, &e);
    }
  }
  robust_block_free(&z.rb);
  robust_block_free(&z.ra);
  free(z.before.x);
  free(z.after.x);
  free(eqb);
  free(eqa);
  eqtune_problem_destroy(before);
  session_end(&os.s);
  return rc;
}
