/* eqtune pareto (interface spec §3): the non-dominated trade-off between two objectives
 * (default peak1 and peak2). The library's front search (optimizer.h, "Pareto fronts") does the
 * work under one budget and keeps every feasible design it evaluates in a non-dominated
 * archive; this file only prints it. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"

static const command_info PARETO_INFO = {
    "pareto", "[--threads N] [--report DIR] [options]",
    "The non-dominated trade-off between two objectives (optimize.pareto.objectives, default\n"
    "peak1 and peak2) over the problem's design variables: the two single-objective extremes,\n"
    "then sub-searches aimed at the largest hypervolume gaps of the front found so far, every\n"
    "evaluation kept in an archive of non-dominated feasible designs. The whole front costs at\n"
    "most optimize.algorithm.max_evaluations evaluations. Prints the archive front sorted by the\n"
    "first objective, its hypervolume and reference point.",
    NULL, 0, 0, 0, 0, 1, 0};

int cmd_pareto(int argc, char **argv) {
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &PARETO_INFO, 0);
  if (rc >= 0) return rc;
  const eqtune_design *d = os.design;
  const size_t n = eqtune_design_dimension(d);
  const eqtune_optimize_spec *spec = &os.s.problem->optimize;
  eqtune_pareto_front front;
  memset(&front, 0, sizeof front);
  output o = {0}, js = {0};
  eqtune_pareto_settings ps = eqtune_pareto_settings_default();
  ps.search = os.set;
  const char *names[2];
  for (int k = 0; k < 2; k++) {
    names[k] = spec->pareto_objectives[k];
    if (!eqtune_objective_kind_from_name(names[k], &ps.objectives[k])) {
      error_msg("%s: optimize.pareto.objectives: found \"%s\", expected a name of the objective table",
                os.s.problem->path, names[k]);
      rc = EXIT_USAGE;
      goto done;
    }
  }
  {
    /* the work: an evaluation computes comfort when either objective needs it */
    eqtune_objective_spec w[2] = {os.set.objective, os.set.objective};
    const eqtune_objective_spec *comfort = NULL;
    for (int k = 0; k < 2 && !comfort; k++) {
      w[k].kind = ps.objectives[k];
      comfort = opt_comfort_spec(&w[k]);
    }
    if ((rc = check_work(&os.s, comfort, (double)os.set.max_evaluations,
                         "optimize.algorithm.max_evaluations")) != 0)
      goto done;
  }
  char conflicts[2048] = "";
  const size_t n_conflicts =
      eqtune_constraints_precheck(&os.set.constraints, d, conflicts, sizeof conflicts);
  int interrupted = 0;
  if (n_conflicts == 0) {
    eqtune_error err;
    opt_progress_install(&os, &ps.search, "pareto");
    const eqtune_status st = eqtune_pareto_search(d, &os.s.problem->analysis, &ps, &front, &err);
    progress_end(&os.s.progress);
    if (st != EQTUNE_OK) {
      error_msg("%s: %s", os.s.problem->path, err.msg);
      rc = st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
      goto done;
    }
    interrupted = front.interrupted;
  }
  const int feasible = n_conflicts == 0 && front.count > 0;
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    json_writer w;
    json_init(&w, &js);
    json_begin_object(&w);
    json_key(&w, "front");
    json_begin_array(&w);
    for (size_t i = 0; i < front.count; i++) {
      json_begin_object(&w);
      json_key(&w, "design");
      json_write_design(&w, d, front.points[i].x);
      json_key_number(&w, names[0], front.points[i].f[0]);
      json_key_number(&w, names[1], front.points[i].f[1]);
      json_end_object(&w);
    }
    json_end_array(&w);
    json_key_number(&w, "hypervolume", front.hypervolume);
    json_key(&w, "reference_point");
    json_numbers(&w, 2, front.reference, 1);
    json_key(&w, "objectives");
    json_begin_array(&w);
    json_string(&w, names[0]);
    json_string(&w, names[1]);
    json_end_array(&w);
    json_key_bool(&w, "feasible", feasible);
    json_key_integer(&w, "evaluations", (long long)front.evaluations);
    json_key_integer(&w, "feasible_evaluations", (long long)front.feasible_evaluations);
    json_key_bool(&w, "interrupted", interrupted);
    json_key(&w, "conflicts");
    if (n_conflicts) json_string(&w, conflicts); else json_null(&w);
    json_key_string(&w, "algorithm", n_conflicts ? "not run (conflicts)" : front.stages);
    json_end_object(&w);
    json_finish(&w);
    fflush(js.mem);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else {
    record_column *cols = calloc(3 + n, sizeof *cols);
    if (!cols) { rc = EXIT_FAILURE_OTHER; goto done; }
    const int csv = os.s.opt.format == FORMAT_CSV;
    cols[0] = (record_column){csv ? "point" : "#", NULL, 0, 4};
    cols[1] = (record_column){names[0], "%.6e", 0, 14};
    cols[2] = (record_column){names[1], "%.6e", 0, 14};
    for (size_t i = 0; i < n; i++)
      cols[3 + i] = (record_column){eqtune_design_variable(d, i)->target, "%.6g", 0, 16};
    if (!csv) {
      fprintf(m, "# eqtune pareto %s: %s vs %s, %zu non-dominated designs, %zu evaluations%s\n",
              os.s.problem->path, names[0], names[1], front.count, front.evaluations,
              interrupted ? " (INTERRUPTED)" : "");
      if (!feasible)
        fprintf(m, "NO DESIGN SATISFIES THE CONSTRAINTS%s%s\n", n_conflicts ? ": " : "",
                n_conflicts ? conflicts : "");
    }
    record_table t;
    record_begin(&t, &o, os.s.opt.format, 3 + n, cols, 0);
    for (size_t i = 0; i < front.count; i++) {
      record_integer(&t, (long long)(i + 1));
      record_number(&t, front.points[i].f[0]);
      record_number(&t, front.points[i].f[1]);
      for (size_t v = 0; v < n; v++) record_number(&t, front.points[i].x[v]);
      record_end_row(&t);
    }
    record_end(&t);
    free(cols);
    if (!csv) {
      fprintf(m, "hypervolume %.6e against the reference point (%.6e, %.6e)\n", front.hypervolume,
              front.reference[0], front.reference[1]);
      if (!n_conflicts) fprintf(m, "algorithm: %s\n", front.stages);
    }
  }
  {
    rc = opt_report(&os, front.count ? front.points[0].x : NULL, js.buf, &front, names);
    if (rc != 0) goto done;
  }
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK && interrupted) {
    error_msg("%s: interrupted after %zu evaluations: the front is what was found so far",
              os.s.problem->path, front.evaluations);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && !feasible) {
    if (n_conflicts)
      error_msg("%s: no design satisfies the constraints: %s", os.s.problem->path, conflicts);
    else
      error_msg("%s: no design satisfies the constraints: none of the %zu evaluations was feasible",
                os.s.problem->path, front.evaluations);
    rc = EXIT_INFEASIBLE;
  }
done:
  eqtune_pareto_front_free(&front);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  opt_end(&os);
  return rc;
}
