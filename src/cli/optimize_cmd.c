/* eqtune optimize (interface spec §3): the best design of the problem's optimize section. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"

static const cli_option *const OPTIONS[] = {&opt_report_option, &opt_threads_option, NULL};
const command_info optimize_info = {
    "optimize", "[--report DIR] [options]",
    "The best design of the problem's optimize section (variables, constraints, objective),\n"
    "with the envelope peaks before and after, every constraint's slack, and a few distinct\n"
    "alternative designs.",
    OPTIONS, NULL};

/* What optimize reports beyond the search (opt_searched first: opt_report_best takes it). */
typedef struct {
  opt_searched r;
  const eqtune_design *d;
  eqtune_constraint_value *start_c; /* the start design's own constraint values */
  double spread;                    /* the alternatives' largest distance from the best, relative */
  int flat;                         /* alternatives all within 1 % of the best */
} optimize_result;

/* The start design's constraint values (reported as such when it violates any), the spread of
 * the alternatives and the tuned-absorber estimate when the search sets a frequency. */
static int optimize_judge(opt_session *os, optimize_result *z) {
  const eqtune_optimizer_outcome *out = &z->r.out;
  z->start_c = malloc((out->constraint_count ? out->constraint_count : 1) * sizeof *z->start_c);
  const eqtune_vehicle *base = eqtune_design_base(z->d);
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  if (!z->start_c || !eq) {
    free(eq);
    return EXIT_FAILURE_OTHER;
  }
  eqtune_vehicle v;
  eqtune_design_apply(z->d, out->start.x, &v, eq);
  eqtune_constraints_eval(&os->set.constraints, &v, z->start_c);
  free(eq);
  /* alternatives all within 1 % of the best say that the objective hardly depends on the
   * variables there */
  for (size_t a = 0; a < out->alternative_count; a++)
    if ((out->alternatives[a].value - out->best.value) / fabs(out->best.value) > z->spread)
      z->spread = (out->alternatives[a].value - out->best.value) / fabs(out->best.value);
  z->flat = z->r.feasible && out->alternative_count > 0 && z->spread <= 0.01;
  if (opt_design_varies_frequency(z->d)) return opt_fixed_points_at(os, out->best.x, &z->r.fixed_points);
  return 0;
}

static void optimize_json(json_writer *w, const void *result) {
  const optimize_result *z = result;
  const eqtune_optimizer_outcome *out = &z->r.out;
  json_write_outcome_head(w, z->r.objective, z->d, out, z->r.feasible);
  if (z->r.fixed_points.computed) json_write_fixed_points(w, &z->r.fixed_points);
  json_write_search_tail(w, z->d, out, z->r.n_conflicts ? z->r.conflicts : NULL, &z->r.peaks);
  json_key(w, "start_violated");
  json_write_violated(w, out->constraint_count, z->start_c);
  json_key(w, "alternatives");
  json_begin_array(w);
  for (size_t a = 0; a < out->alternative_count; a++) json_write_point(w, z->d, &out->alternatives[a]);
  json_end_array(w);
  json_key_bool(w, "recommendation", z->r.feasible && !z->r.by_edge && !out->interrupted);
  json_write_band_edge(w, &z->r);
  json_key_bool(w, "flat", z->flat);
  json_write_algorithm(w, &z->r);
}

/* One row per design and variable: start, best, the alternatives, then the objective. */
static void optimize_csv(output *o, const optimize_result *z) {
  const eqtune_optimizer_outcome *out = &z->r.out;
  const size_t nv = eqtune_design_dimension(z->d);
  static const record_column cols[] = {{"design", NULL, 1, 0}, {"target", NULL, 1, 0}, {"value", NULL, 0, 0}};
  record_table t;
  record_begin(&t, o, FORMAT_CSV, 3, cols, 1);
  for (size_t i = 0; i < nv; i++) {
    record_text(&t, "start"); record_text(&t, eqtune_design_variable(z->d, i)->target);
    record_number(&t, out->start.x[i]); record_end_row(&t);
    record_text(&t, "best"); record_text(&t, eqtune_design_variable(z->d, i)->target);
    record_number(&t, out->best.x[i]); record_end_row(&t);
  }
  for (size_t a = 0; a < out->alternative_count; a++)
    for (size_t i = 0; i < nv; i++) {
      char name[32];
      snprintf(name, sizeof name, "alternative%zu", a + 1);
      record_text(&t, name); record_text(&t, eqtune_design_variable(z->d, i)->target);
      record_number(&t, out->alternatives[a].x[i]); record_end_row(&t);
    }
  record_text(&t, "start"); record_text(&t, z->r.objective); record_number(&t, out->start.value); record_end_row(&t);
  record_text(&t, "best"); record_text(&t, z->r.objective); record_number(&t, out->best.value); record_end_row(&t);
  record_end(&t);
}

/* The variables at the start and at the best design, then the objective (as every response
 * value of the tables: 7 significant digits). */
static void optimize_table_variables(output *o, const optimize_result *z) {
  const eqtune_optimizer_outcome *out = &z->r.out;
  static const record_column cols[] = {{"variable", NULL, 1, 32}, {"start", "%.6g", 0, 14}, {"best", "%.6g", 0, 14}};
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 3, cols, 0);
  for (size_t i = 0; i < eqtune_design_dimension(z->d); i++) {
    record_text(&t, eqtune_design_variable(z->d, i)->target);
    record_number(&t, out->start.x[i]);
    record_number(&t, out->best.x[i]);
    record_end_row(&t);
  }
  record_text(&t, z->r.objective);
  char a[40], b[40];
  snprintf(a, sizeof a, "%.6e", out->start.value);
  snprintf(b, sizeof b, "%.6e", out->best.value);
  record_text(&t, a);
  record_text(&t, b);
  record_end_row(&t);
  record_end(&t);
}

static void optimize_table_alternatives(FILE *m, const optimize_result *z) {
  const eqtune_optimizer_outcome *out = &z->r.out;
  if (!out->alternative_count) return;
  fputs("alternatives (distinct feasible designs):\n", m);
  for (size_t a = 0; a < out->alternative_count; a++) {
    fprintf(m, "  %zu. %s %.6e:", a + 1, z->r.objective, out->alternatives[a].value);
    for (size_t i = 0; i < eqtune_design_dimension(z->d); i++)
      fprintf(m, " %s=%.6g", eqtune_design_variable(z->d, i)->target, out->alternatives[a].x[i]);
    fputc('\n', m);
  }
  if (z->flat)
    fprintf(m, "note: the alternatives are within %.2g %% of the best: the objective hardly depends on the "
               "variables there\n", 100.0 * z->spread);
}

static int optimize_records(output *o, output_format format, const void *result) {
  const optimize_result *z = result;
  const eqtune_optimizer_outcome *out = &z->r.out;
  if (format == FORMAT_CSV) {
    optimize_csv(o, z);
    return 0;
  }
  FILE *m = o->mem;
  fprintf(m, "# eqtune optimize %s: objective %s, %zu evaluations%s\n", z->r.path, z->r.objective,
          out->evaluations, out->interrupted ? " (INTERRUPTED: best so far)" : "");
  fprintf(m, "%s\n", z->r.feasible ? "feasible design found" : "NO DESIGN SATISFIES THE CONSTRAINTS");
  if (z->r.n_conflicts) fprintf(m, "conflicts: %s\n", z->r.conflicts);
  if (z->r.by_edge) fprintf(m, "NOT A RECOMMENDATION: the optimum is set by the band edge: %s\n", z->r.edge_note);
  optimize_table_variables(o, z);
  table_fixed_points(o, &z->r.fixed_points);
  fputs("envelope peaks:\n", m);
  table_peak_line(m, "before", &out->start.result);
  table_peak_line(m, "after", &out->best.result);
  table_design_peaks(o, &z->r.peaks, &out->best.result);
  const int rc = table_mounts_at(o, z->d, out->best.x, "best");
  if (rc != 0) return rc;
  table_constraints(o, out->constraint_count, out->constraints);
  optimize_table_alternatives(m, z);
  fprintf(m, "algorithm: %s\n", z->r.n_conflicts ? "not run (the conflicts above)" : out->stages);
  return 0;
}

static void optimize_infeasible(const char *path, const void *result) {
  const optimize_result *z = result;
  opt_say_infeasible(path, &z->r, "no design satisfies the constraints; the best found");
  opt_say_violated(path, "the start design", z->r.out.constraint_count, z->start_c);
}

int cmd_optimize(int argc, char **argv) {
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &optimize_info, 0, NULL);
  if (rc >= 0) return rc;
  optimize_result z = {.d = os.design};
  if ((rc = opt_search_and_judge(&os, &z.r)) == 0 && (rc = optimize_judge(&os, &z)) == 0) {
    const opt_emit e = opt_emit_of_search(&z.r, &z, optimize_json, optimize_records,
                                          "the output is the best design so far", optimize_infeasible);
    rc = opt_emit_result(&os, &e);
  }
  free(z.start_c);
  opt_searched_free(&z.r);
  opt_end(&os);
  return rc;
}
