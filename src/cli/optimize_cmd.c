/* eqtune optimize (interface spec §3): the best design of the problem's optimize section. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/robust_block.h"
#include "cli/opt_common.h"

static const command_info OPTIMIZE_INFO = {
    "optimize", "[--report DIR] [options]",
    "The best design of the problem's optimize section (variables, constraints, objective),\n"
    "with the envelope peaks before and after, every constraint's slack, and a few distinct\n"
    "alternative designs.",
    NULL, 0, 0, 0, 0, 1, 0};

int cmd_optimize(int argc, char **argv) {
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &OPTIMIZE_INFO, 0);
  if (rc >= 0) return rc;
  eqtune_optimizer_outcome out;
  memset(&out, 0, sizeof out);
  output o = {0}, js = {0};
  eqtune_constraint_value *start_c = NULL;
  opt_design_peaks bp = {0};
  opt_fixed_points fp = {0};
  char conflicts[2048] = "";
  size_t n_conflicts = 0;
  if ((rc = opt_precheck_and_search(&os, conflicts, sizeof conflicts, &n_conflicts, &out)) != 0) goto done;
  const eqtune_design *d = os.design;
  const size_t nv = eqtune_design_dimension(d);
  const int feasible = out.best.feasible && n_conflicts == 0;
  const char *objective = eqtune_objective_kind_name(os.set.objective.kind);
  /* the start design's own constraint values: reported as such when it violates any */
  start_c = malloc((out.constraint_count ? out.constraint_count : 1) * sizeof *start_c);
  if (!start_c) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    eqtune_vehicle v;
    const eqtune_vehicle *base = eqtune_design_base(d);
    eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
    if (!eq) { rc = EXIT_FAILURE_OTHER; goto done; }
    eqtune_design_apply(d, out.start.x, &v, eq);
    eqtune_constraints_eval(&os.set.constraints, &v, start_c);
    free(eq);
  }
  if ((rc = opt_design_peaks_at(&os, out.best.x, &bp)) != 0) goto done;
  /* an optimum set by the band edge is no recommendation (docs/model.md); alternatives all
   * within 1 % of the best say that the objective hardly depends on the variables there */
  const int by_edge = feasible && band_edge_sets_objective(&os.set.objective, &os.s.problem->analysis, &out.best.result);
  char edge_note[WARNING_SIZE] = "";
  if (by_edge) band_edge_sentence(&bp.edge, &os.s.problem->analysis, &os.set.objective, edge_note, sizeof edge_note);
  double spread = 0.0;
  for (size_t a = 0; a < out.alternative_count; a++)
    if ((out.alternatives[a].value - out.best.value) / fabs(out.best.value) > spread)
      spread = (out.alternatives[a].value - out.best.value) / fabs(out.best.value);
  const int flat = feasible && out.alternative_count > 0 && spread <= 0.01;
  /* the tuned-absorber estimate when the search sets a frequency */
  if (opt_design_varies_frequency(d) && (rc = opt_fixed_points_at(&os, out.best.x, &fp)) != 0) goto done;
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    /* the JSON document is always built: it is also the report's result.json */
    json_writer w;
    json_init(&w, &js);
    json_write_outcome_head(&w, objective, d, &out, feasible);
    if (fp.computed) json_write_fixed_points(&w, &fp);
    json_write_search_tail(&w, d, &out, n_conflicts ? conflicts : NULL, &bp);
    json_key(&w, "start_violated");
    json_write_violated(&w, out.constraint_count, start_c);
    json_key(&w, "alternatives");
    json_begin_array(&w);
    for (size_t a = 0; a < out.alternative_count; a++) json_write_point(&w, d, &out.alternatives[a]);
    json_end_array(&w);
    json_key_bool(&w, "recommendation", feasible && !by_edge && !out.interrupted);
    json_key(&w, "band_edge");
    if (by_edge) json_string(&w, edge_note); else json_null(&w);
    json_key_bool(&w, "flat", flat);
    if ((rc = robust_block_json(&w, os.s.problem, d, out.best.x, &os.set.objective)) != 0) goto done; /* robust */
    json_key_string(&w, "algorithm", n_conflicts ? "not run (conflicts)" : out.stages);
    json_end_object(&w);
    json_finish(&w);
    fflush(js.mem);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (os.s.opt.format == FORMAT_CSV) {
    static const record_column cols[] = {{"design", NULL, 1, 0}, {"target", NULL, 1, 0}, {"value", NULL, 0, 0}};
    record_table t;
    record_begin(&t, &o, FORMAT_CSV, 3, cols, 1);
    for (size_t i = 0; i < nv; i++) {
      record_text(&t, "start"); record_text(&t, eqtune_design_variable(d, i)->target);
      record_number(&t, out.start.x[i]); record_end_row(&t);
      record_text(&t, "best"); record_text(&t, eqtune_design_variable(d, i)->target);
      record_number(&t, out.best.x[i]); record_end_row(&t);
    }
    for (size_t a = 0; a < out.alternative_count; a++)
      for (size_t i = 0; i < nv; i++) {
        char name[32];
        snprintf(name, sizeof name, "alternative%zu", a + 1);
        record_text(&t, name); record_text(&t, eqtune_design_variable(d, i)->target);
        record_number(&t, out.alternatives[a].x[i]); record_end_row(&t);
      }
    record_text(&t, "start"); record_text(&t, objective); record_number(&t, out.start.value); record_end_row(&t);
    record_text(&t, "best"); record_text(&t, objective); record_number(&t, out.best.value); record_end_row(&t);
    record_end(&t);
  } else {
    fprintf(m, "# eqtune optimize %s: objective %s, %zu evaluations%s\n", os.s.problem->path,
            objective, out.evaluations, out.interrupted ? " (INTERRUPTED: best so far)" : "");
    fprintf(m, "%s\n", feasible ? "feasible design found" : "NO DESIGN SATISFIES THE CONSTRAINTS");
    if (n_conflicts) fprintf(m, "conflicts: %s\n", conflicts);
    if (by_edge) fprintf(m, "NOT A RECOMMENDATION: the optimum is set by the band edge: %s\n", edge_note);
    static const record_column cols[] = {{"variable", NULL, 1, 32}, {"start", "%.6g", 0, 14}, {"best", "%.6g", 0, 14}};
    record_table t;
    record_begin(&t, &o, FORMAT_TABLE, 3, cols, 0);
    for (size_t i = 0; i < nv; i++) {
      record_text(&t, eqtune_design_variable(d, i)->target);
      record_number(&t, out.start.x[i]);
      record_number(&t, out.best.x[i]);
      record_end_row(&t);
    }
    record_text(&t, objective);
    {
      /* the objective as every response value of the tables: 7 significant digits */
      char a[40], b[40];
      snprintf(a, sizeof a, "%.6e", out.start.value);
      snprintf(b, sizeof b, "%.6e", out.best.value);
      record_text(&t, a);
      record_text(&t, b);
    }
    record_end_row(&t);
    record_end(&t);
    if ((rc = robust_block_table(m, os.s.problem, d, out.best.x, &os.set.objective)) != 0) goto done; /* robust */
    table_fixed_points(&o, &fp);
    fputs("envelope peaks:\n", m);
    table_peak_line(m, "before", &out.start.result);
    table_peak_line(m, "after", &out.best.result);
    table_design_peaks(&o, &bp, &out.best.result);
    if ((rc = table_mounts_at(&o, d, out.best.x, "best")) != 0) goto done;
    table_constraints(&o, out.constraint_count, out.constraints);
    if (out.alternative_count) {
      fputs("alternatives (distinct feasible designs):\n", m);
      for (size_t a = 0; a < out.alternative_count; a++) {
        fprintf(m, "  %zu. %s %.6e:", a + 1, objective, out.alternatives[a].value);
        for (size_t i = 0; i < nv; i++)
          fprintf(m, " %s=%.6g", eqtune_design_variable(d, i)->target, out.alternatives[a].x[i]);
        fputc('\n', m);
      }
      if (flat)
        fprintf(m, "note: the alternatives are within %.2g %% of the best: the objective hardly depends on the "
                   "variables there\n", 100.0 * spread);
    }
    fprintf(m, "algorithm: %s\n", n_conflicts ? "not run (the conflicts above)" : out.stages);
  }
  if ((rc = opt_report(&os, out.best.x, js.buf, NULL, NULL)) != 0) goto done;
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK) print_warnings(os.s.problem->path, bp.warning_count, bp.warnings);
  if (rc == EXIT_OK && out.interrupted) {
    /* the document is complete and says "interrupted": true, but the search is not */
    error_msg("%s: interrupted after %zu evaluations: the output is the best design so far",
              os.s.problem->path, out.evaluations);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && !feasible) {
    if (n_conflicts)
      error_msg("%s: no design satisfies the constraints: %s", os.s.problem->path, conflicts);
    else
      opt_say_violated(os.s.problem->path, "no design satisfies the constraints; the best found", out.constraint_count, out.constraints);
    opt_say_violated(os.s.problem->path, "the start design", out.constraint_count, start_c);
    rc = EXIT_INFEASIBLE;
  }
done:
  opt_fixed_points_free(&fp);
  opt_design_peaks_free(&bp);
  free(start_c);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  eqtune_optimizer_outcome_free(&out);
  opt_end(&os);
  return rc;
}
