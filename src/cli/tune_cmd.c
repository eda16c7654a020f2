/* eqtune tune: recommended suspension frequencies for the layout as given, with the range
 * around each within which the objective stays within 5 % of the optimum. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"

static const command_info TUNE_INFO = {
    "tune", "[--report DIR] [options]",
    "Recommended suspension frequencies for the layout as given: optimises only the\n"
    "frequency_Hz variables of the optimize section (or, if there are none, one frequency\n"
    "shared by every elastic unit, 2-20 Hz), then scans each around its optimum and reports\n"
    "the range within which the objective stays within 5 % of the optimum. The layout\n"
    "constraints are those of the layout as given: if it violates one, no frequency helps\n"
    "(exit status 3, the constraint named).",
    NULL, 0, 0, 0, 0, 1, 0};

/* One row per frequency variable: its target, and the recommendation with its range (x NULL:
 * none, the row holds the target only). */
static void write_ranges(record_table *t, const eqtune_design *d, const double *x, const double *lo,
                         const double *hi) {
  for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
    record_text(t, eqtune_design_variable(d, i)->target);
    if (x) {
      record_number(t, x[i]);
      record_number(t, lo[i]);
      record_number(t, hi[i]);
    }
    record_end_row(t);
  }
}

int cmd_tune(int argc, char **argv) {
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &TUNE_INFO, 1);
  if (rc >= 0) return rc;
  eqtune_optimizer_outcome out;
  memset(&out, 0, sizeof out);
  const eqtune_design *d = os.design;
  const size_t n = eqtune_design_dimension(d);
  double *lo = calloc(n, sizeof *lo), *hi = calloc(n, sizeof *hi);
  output o = {0}, js = {0};
  opt_design_peaks bp = {0};
  if (!lo || !hi) { rc = EXIT_FAILURE_OTHER; goto done; }
  /* The layout is fixed in tune: a conflict of the layout as given is found before searching */
  char conflicts[2048] = "";
  size_t n_conflicts = 0;
  if ((rc = opt_precheck_and_search(&os, conflicts, sizeof conflicts, &n_conflicts, &out)) != 0) goto done;
  const int feasible = out.best.feasible && n_conflicts == 0;
  /* ranges only around a feasible optimum that the search reached */
  int have_ranges = feasible && !out.interrupted;
  const double threshold = 1.05 * out.best.value;
  for (size_t i = 0; i < n && have_ranges; i++) {
    eqtune_error err;
    const eqtune_status st = eqtune_tune_range(d, &os.s.problem->analysis, &os.set.objective,
                                               out.best.x, i, threshold, &cli_stop_requested,
                                               &lo[i], &hi[i], &err);
    if (st == EQTUNE_EINTERRUPTED) {
      out.interrupted = 1;
      have_ranges = 0;
    } else if (st != EQTUNE_OK) {
      error_msg("%s: %s", os.s.problem->path, err.msg);
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
  }
  const char *objective = eqtune_objective_kind_name(os.set.objective.kind);
  if ((rc = opt_design_peaks_at(&os, out.best.x, &bp)) != 0) goto done;
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    json_writer w;
    json_init(&w, &js);
    json_write_outcome_head(&w, objective, d, &out, feasible);
    json_key_number(&w, "tolerance", 0.05);
    json_key(&w, "ranges");
    if (have_ranges) {
      json_begin_object(&w);
      for (size_t i = 0; i < n; i++) {
        json_key(&w, eqtune_design_variable(d, i)->target);
        json_begin_object(&w);
        json_key_number(&w, "recommended", out.best.x[i]);
        json_key_number(&w, "low", lo[i]);
        json_key_number(&w, "high", hi[i]);
        json_end_object(&w);
      }
      json_end_object(&w);
    } else {
      json_null(&w); /* no recommendation: infeasible or interrupted */
    }
    json_write_search_tail(&w, d, &out, n_conflicts ? conflicts : NULL, &bp);
    json_key_string(&w, "algorithm", n_conflicts ? "not run (conflicts)" : out.stages);
    json_end_object(&w);
    json_finish(&w);
    fflush(js.mem);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (os.s.opt.format == FORMAT_CSV) {
    static const record_column cols[] = {{"target", NULL, 1, 0}, {"recommended", NULL, 0, 0},
                                         {"low", NULL, 0, 0}, {"high", NULL, 0, 0}};
    record_table t;
    record_begin(&t, &o, FORMAT_CSV, 4, cols, 1);
    write_ranges(&t, d, have_ranges ? out.best.x : NULL, lo, hi);
    record_end(&t);
  } else {
    fprintf(m, "# eqtune tune %s: objective %s, %zu evaluations%s\n", os.s.problem->path, objective,
            out.evaluations, out.interrupted ? " (INTERRUPTED: no recommendation)" : "");
    if (!feasible) {
      fputs("NO RECOMMENDATION: the layout as given violates its constraints\n", m);
      if (n_conflicts) fprintf(m, "conflicts: %s\n", conflicts);
    }
    static const record_column cols[] = {{"suspension frequency", NULL, 1, 32},
                                         {"recommended [Hz]", "%.3f", 0, 12},
                                         {"5 % range low [Hz]", "%.3f", 0, 0},
                                         {"high [Hz]", "%.3f", 0, 0}};
    record_table t;
    record_begin(&t, &o, FORMAT_TABLE, 4, cols, 0);
    write_ranges(&t, d, have_ranges ? out.best.x : NULL, lo, hi);
    record_end(&t);
    fprintf(m, "%s: %.6e (as given: %.6e)\n", objective, out.best.value, out.start.value);
    table_peak_line(m, "as given", &out.start.result);
    table_peak_line(m, "tuned", &out.best.result);
    table_design_peaks(&o, &bp, &out.best.result);
    if ((rc = table_mounts_at(&o, d, out.best.x, "tuned")) != 0) goto done;
    if (!feasible) table_constraints(&o, out.constraint_count, out.constraints);
  }
  if ((rc = opt_report(&os, out.best.x, js.buf, NULL, NULL)) != 0) goto done;
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK) print_warnings(os.s.problem->path, bp.warning_count, bp.warnings);
  if (rc == EXIT_OK && out.interrupted) {
    error_msg("%s: interrupted after %zu evaluations: no recommendation (the output shows the best "
              "design so far)", os.s.problem->path, out.evaluations);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && !feasible) {
    if (n_conflicts)
      error_msg("%s: no design satisfies the constraints: %s", os.s.problem->path, conflicts);
    else
      opt_say_violated(os.s.problem->path, "no design satisfies the constraints; the layout as given",
                       out.constraint_count, out.constraints);
    rc = EXIT_INFEASIBLE;
  }
done:
  opt_design_peaks_free(&bp);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  free(lo);
  free(hi);
  eqtune_optimizer_outcome_free(&out);
  opt_end(&os);
  return rc;
}
