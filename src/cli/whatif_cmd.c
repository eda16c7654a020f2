/* eqtune whatif: the same evaluation (or optimisation) before and after --set changes. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"
#include "cli/report.h"
#include "objective/objective_internal.h"

static const command_info WHATIF_INFO = {
    "whatif", "--set KEY=VALUE [--set ...] [--optimize] [--report DIR] [options]",
    "The same evaluation before and after the --set changes, side by side, with the\n"
    "differences: the envelope peaks and the objective of the optimize section (default\n"
    "envelope_max); with --optimize, the optimisation of the optimize section before and after\n"
    "(e.g. \"if the converter must move 1.5 m toward bogie 2, what do we lose\").",
    "  --optimize             optimise before and after instead of evaluating as given\n"
    "  --report DIR           also write a report of the two vehicles (JSON, CSV, SVG plots)\n"
    "\nExit status 3: with --optimize, no design satisfies the constraints before or after.\n",
    0, 0, 0, 0, 1, 1};

typedef struct {
  double value;
  eqtune_objective_result result;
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

static void json_whatif_side(json_writer *w, const eqtune_problem *pb, const whatif_side *s) {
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
  json_end_object(w);
}

/* A peak's value or frequency, NAN when missing (an empty cell). */
static double peak_field(const eqtune_objective_result *r, int which, int frequency) {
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

int cmd_whatif(int argc, char **argv) {
  opt_session os;
  memset(&os, 0, sizeof os);
  int rc = session_begin(&os.s, argc, argv, &WHATIF_INFO);
  if (rc >= 0) {
    session_end(&os.s);
    return rc;
  }
  eqtune_problem *before = NULL;
  whatif_side wb = {0}, wa = {0};
  eqtune_vehicle vb, va;
  eqtune_equipment *eqb = NULL, *eqa = NULL;
  output o = {0}, js = {0};
  eqtune_error err;
  if (os.s.opt.set_count == 0) {
    error_msg("eqtune whatif: no --set given: a what-if needs at least one change, e.g. "
              "--set equipment.eq1.position_m=17");
    rc = EXIT_USAGE;
    goto done;
  }
  if (eqtune_problem_load(os.s.opt.problem, 0, NULL, &before, &err) != EQTUNE_OK) {
    error_msg("%s", err.msg);
    rc = EXIT_USAGE;
    goto done;
  }
  const eqtune_problem *after = os.s.problem;
  if (os.s.opt.optimize && (before->optimize.variable_count == 0 || after->optimize.variable_count == 0)) {
    error_msg("%s: whatif --optimize: optimize.variables: found none, expected the design variables to optimise",
              after->path);
    rc = EXIT_USAGE;
    goto done;
  }
  if ((rc = opt_settings_from_problem(after, &os.set)) != 0) goto done;
  if (os.s.opt.optimize) {
    /* two searches: the file's budget before the change, the changed one's after it */
    eqtune_optimizer_settings before_set;
    if ((rc = opt_settings_from_problem(before, &before_set)) != 0) goto done;
    /* each as the search expects to spend it (one variable under "auto" stops at its tolerance) */
    const double e = expected_evaluations(before, &before_set) + expected_evaluations(after, &os.set);
    eqtune_objective_spec work;
    if ((rc = check_work(&os.s, opt_work_spec(&os.set.objective, &os.set.constraints, &work), e,
                         "optimize.algorithm.max_evaluations (before and after)")))
      goto done;
  }
  opt_progress_install(&os, &os.set, "whatif");
  cli_install_stop_handlers();
  if ((rc = whatif_side_run(&os, before, os.s.opt.optimize, &wb)) != 0) goto done;
  if (wb.interrupted) {
    wa.interrupted = 1; /* Ctrl-C during the first search: the second is not run */
    wa.value = NAN;
    wa.result.envelope_max = NAN;
  } else if ((rc = whatif_side_run(&os, after, os.s.opt.optimize, &wa)) != 0) {
    goto done;
  }
  const int interrupted = wb.interrupted || wa.interrupted;
  /* the band-edge rule (docs/model.md), once: the vehicle after the change, else before it */
  char warnings[1][WARNING_SIZE];
  size_t n_warnings = 0;
  {
    const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(os.set.objective.kind);
    const int comfort = k && (k->needs & EQTUNE_NEEDS_COMFORT);
    band_edge_finding edge;
    int side = 0; /* 1 after, 2 before */
    if (!comfort && !wa.interrupted) {
      band_edge_find_vehicle(&after->vehicle, &after->analysis, &wa.result, &edge);
      if (edge.at_edge) side = 1;
    }
    if (!comfort && !side && !wb.interrupted) {
      band_edge_find_vehicle(&before->vehicle, &before->analysis, &wb.result, &edge);
      if (edge.at_edge) side = 2;
    }
    if (side) {
      char sentence[WARNING_SIZE - 24];
      band_edge_sentence(&edge, side == 1 ? &after->analysis : &before->analysis, &os.set.objective, sentence,
                         sizeof sentence);
      snprintf(warnings[0], WARNING_SIZE, "%s%s", side == 2 ? "before the change: " : "", sentence);
      n_warnings = 1;
    }
  }
  const char *objective = after->optimize.present ? after->optimize.objective : "envelope_max";
  /* the mounts of both sides, as evaluated: a mass change keeps the stated f or k */
  if ((rc = side_vehicle(before, wb.x, &vb, &eqb)) != 0 || (rc = side_vehicle(after, wa.x, &va, &eqa)) != 0)
    goto done;
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    json_writer w;
    json_init(&w, &js);
    json_begin_object(&w);
    json_key_string(&w, "objective", objective);
    json_key(&w, "overrides");
    json_begin_array(&w);
    for (size_t i = 0; i < os.s.opt.set_count; i++) json_string(&w, os.s.opt.sets[i]);
    json_end_array(&w);
    json_key_bool(&w, "optimized", os.s.opt.optimize);
    json_key_bool(&w, "interrupted", interrupted);
    json_key(&w, "before");
    json_whatif_side(&w, before, &wb);
    json_key(&w, "after");
    json_whatif_side(&w, after, &wa);
    json_key(&w, "difference");
    json_begin_object(&w);
    json_key_number(&w, "value", wa.value - wb.value);
    json_key_number(&w, "envelope_max", wa.result.envelope_max - wb.result.envelope_max);
    for (int p = 1; p <= 2; p++) {
      json_key(&w, p == 1 ? "peak1" : "peak2");
      const double vb = peak_field(&wb.result, p, 0), va = peak_field(&wa.result, p, 0);
      if (isfinite(vb) && isfinite(va)) {
        json_begin_object(&w);
        json_key_number(&w, "value", va - vb);
        json_key_number(&w, "frequency_Hz", peak_field(&wa.result, p, 1) - peak_field(&wb.result, p, 1));
        json_end_object(&w);
      } else {
        json_null(&w);
      }
    }
    json_end_object(&w);
    json_write_mounts(&w, &vb, &va);
    json_write_warnings(&w, n_warnings, warnings);
    json_end_object(&w);
    json_finish(&w);
    fflush(js.mem);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else {
    const int csv = os.s.opt.format == FORMAT_CSV;
    const double rows[][2] = {{wb.value, wa.value},
                              {wb.result.envelope_max, wa.result.envelope_max},
                              {peak_field(&wb.result, 1, 0), peak_field(&wa.result, 1, 0)},
                              {peak_field(&wb.result, 1, 1), peak_field(&wa.result, 1, 1)},
                              {peak_field(&wb.result, 2, 0), peak_field(&wa.result, 2, 0)},
                              {peak_field(&wb.result, 2, 1), peak_field(&wa.result, 2, 1)}};
    const char *names[] = {objective, "envelope_max", "peak1", "peak1_frequency_Hz", "peak2", "peak2_frequency_Hz"};
    static const record_column cols[] = {{"quantity", NULL, 1, 22}, {"before", "%.6e", 0, 14},
                                         {"after", "%.6e", 0, 14},  {"difference", "%+.6e", 0, 14},
                                         {"change", "%+.1f%%", 0, 8}};
    if (!csv) {
      fprintf(m, "# eqtune whatif %s%s:", after->path, os.s.opt.optimize ? " (optimised before and after)" : "");
      for (size_t i = 0; i < os.s.opt.set_count; i++) fprintf(m, " %s", os.s.opt.sets[i]);
      fputc('\n', m);
    }
    record_table t;
    record_begin(&t, &o, os.s.opt.format, csv ? 4 : 5, cols, 0);
    /* the objective row only when it is not envelope_max itself */
    for (int r = strcmp(objective, "envelope_max") == 0 ? 1 : 0; r < 6; r++) {
      record_text(&t, names[r]);
      if (!csv && (r == 3 || r == 5)) {
        /* frequencies as in every table: Hz with 4 decimals */
        char cell[3][40];
        snprintf(cell[0], sizeof cell[0], "%.4f", rows[r][0]);
        snprintf(cell[1], sizeof cell[1], "%.4f", rows[r][1]);
        snprintf(cell[2], sizeof cell[2], "%+.4f", rows[r][1] - rows[r][0]);
        const int have[3] = {isfinite(rows[r][0]), isfinite(rows[r][1]),
                             isfinite(rows[r][0]) && isfinite(rows[r][1])};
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
    if (!csv) table_mounts(&o, &vb, &va, os.s.opt.optimize ? "before, optimised" : "before",
                           os.s.opt.optimize ? "after, optimised" : "after");
    if (!csv && os.s.opt.optimize) {
      /* both optimised designs, side by side */
      static const record_column dcols[] = {{"optimised design", NULL, 1, 22},
                                            {"before", "%.6g", 0, 14},
                                            {"after", "%.6g", 0, 14}};
      record_table dt;
      record_begin(&dt, &o, FORMAT_TABLE, 3, dcols, 0);
      const size_t nb = before->optimize.variable_count, na = after->optimize.variable_count;
      for (size_t i = 0; i < (nb > na ? nb : na); i++) {
        record_text(&dt, i < na ? after->optimize.variables[i].target : before->optimize.variables[i].target);
        if (i < nb && wb.x) record_number(&dt, wb.x[i]); else record_empty(&dt);
        if (i < na && wa.x) record_number(&dt, wa.x[i]); else record_empty(&dt);
        record_end_row(&dt);
      }
      record_text(&dt, "feasible");
      record_text(&dt, wb.feasible ? "yes" : "NO");
      record_text(&dt, wa.feasible ? "yes" : "NO");
      record_end_row(&dt);
      record_end(&dt);
    }
  }
  if (os.s.opt.report_dir) {
    /* report: before and after vehicles as evaluated */
    eqtune_vehicle av = after->vehicle;
    char title[1200];
    snprintf(title, sizeof title, "eqtune whatif %s", after->path);
    report_input in = {.title = title, .before = &before->vehicle, .after = &av,
                       .analysis = &after->analysis, .constraints = &os.set.constraints, .json = js.buf};
    char msg[512];
    if (report_write(os.s.opt.report_dir, &in, msg, sizeof msg) != 0) {
      error_msg("%s", msg);
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
  }
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK) print_warnings(after->path, n_warnings, warnings);
  if (rc == EXIT_OK && interrupted) {
    error_msg("%s: interrupted: the output shows the best designs found so far", after->path);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && os.s.opt.optimize && (!wb.feasible || !wa.feasible)) {
    error_msg("%s: no design satisfies the constraints %s", after->path,
              !wb.feasible && !wa.feasible ? "before or after the change"
              : !wb.feasible               ? "before the change"
                                           : "after the change");
    rc = EXIT_INFEASIBLE;
  }
done:
  output_discard(&js);
  if (o.mem) output_discard(&o);
  free(wb.x);
  free(wa.x);
  free(eqb);
  free(eqa);
  eqtune_problem_destroy(before);
  session_end(&os.s);
  return rc;
}
