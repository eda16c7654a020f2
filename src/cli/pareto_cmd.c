/* eqtune pareto (interface spec §3): the non-dominated trade-off between peak1 and peak2. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"

static const command_info PARETO_INFO = {
    "pareto", "[--report DIR] [options]",
    "The non-dominated trade-off between peak1 and peak2 over the problem's design variables:\n"
    "an epsilon-constraint sweep (minimise peak1 subject to peak2 <= eps_k) between the two\n"
    "single-objective extremes, optimize.pareto.points designs in all, deduplicated and\n"
    "filtered for dominance, with the hypervolume against the stated reference point. Each\n"
    "point is a full search of optimize.algorithm.max_evaluations evaluations.",
    NULL, 0, 0, 0, 0, 1, 0};

typedef struct {
  double *x;
  double p1, p2;
} front_point;

/* peak1 or peak2 as the objectives count them (a missing peak is envelope_max) */
static double peak_or_max(const eqtune_objective_result *r, int which) {
  const eqtune_objective_spec spec = {.kind = which == 1 ? EQTUNE_OBJECTIVE_PEAK1 : EQTUNE_OBJECTIVE_PEAK2};
  return eqtune_objective_value(&spec, r);
}

int cmd_pareto(int argc, char **argv) {
  command_info ci = PARETO_INFO;
  ci.extra_help = OPT_ALGORITHM_HELP;
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &ci, 0);
  if (rc >= 0) {
    opt_end(&os);
    return rc;
  }
  const eqtune_design *d = os.design;
  const size_t n = eqtune_design_dimension(d);
  const int points = os.s.problem->optimize.pareto_points;
  front_point *pts = calloc((size_t)points + 2, sizeof *pts);
  size_t np = 0, infeasible_runs = 0, evaluations = 0;
  int interrupted = 0, feasible = 1;
  output o = {0}, js = {0};
  eqtune_constraint_value *violated = NULL; /* of the best infeasible extreme */
  size_t n_violated = 0;
  if (!pts) { rc = EXIT_FAILURE_OTHER; goto done; }
  char conflicts[2048] = "";
  const size_t n_conflicts =
      eqtune_constraints_precheck(&os.set.constraints, d, conflicts, sizeof conflicts);
  if (n_conflicts > 0) feasible = 0;
  double p2_lo = NAN, p2_hi = NAN;
  for (int k = 0; k < points && !interrupted && feasible; k++) {
    /* k = 0: min peak1; k = 1: min peak2; then peak1 under peak2 <= eps */
    eqtune_optimizer_settings set = os.set;
    if (k == 0) {
      set.objective.kind = EQTUNE_OBJECTIVE_PEAK1;
    } else if (k == 1) {
      set.objective.kind = EQTUNE_OBJECTIVE_PEAK2;
    } else {
      set.objective.kind = EQTUNE_OBJECTIVE_PEAK1;
      set.peak2_max = p2_lo + (p2_hi - p2_lo) * (double)(k - 1) / (double)(points - 1);
    }
    char what[64];
    snprintf(what, sizeof what, "pareto point %d/%d,", k + 1, points);
    opt_progress_install(&os, &set, what);
    eqtune_optimizer_outcome out;
    if ((rc = opt_run_search(&os, &set, &out)) != 0) goto done;
    evaluations += out.evaluations;
    interrupted = out.interrupted;
    if (out.best.feasible) {
      pts[np].x = malloc((n ? n : 1) * sizeof *pts[np].x);
      if (!pts[np].x) { eqtune_optimizer_outcome_free(&out); rc = EXIT_FAILURE_OTHER; goto done; }
      memcpy(pts[np].x, out.best.x, n * sizeof *pts[np].x);
      pts[np].p1 = peak_or_max(&out.best.result, 1);
      pts[np].p2 = peak_or_max(&out.best.result, 2);
      if (k == 0) p2_hi = pts[np].p2;
      if (k == 1) p2_lo = pts[np].p2;
      np++;
    } else {
      infeasible_runs++;
      if (k < 2 && !interrupted) {
        /* an extreme found no feasible design: no front; keep what it violated */
        feasible = 0;
        violated = malloc((out.constraint_count ? out.constraint_count : 1) * sizeof *violated);
        if (violated) {
          memcpy(violated, out.constraints, out.constraint_count * sizeof *violated);
          n_violated = out.constraint_count;
        }
      }
    }
    eqtune_optimizer_outcome_free(&out);
    if (k == 1 && !(p2_hi > p2_lo)) break; /* no trade-off: both extremes agree */
  }
  progress_end(&os.s.progress);
  if (!feasible) np = 0;
  /* deduplicate and drop dominated points, then sort by peak1 */
  size_t nf = 0;
  for (size_t i = 0; i < np; i++) {
    int keep = 1;
    for (size_t j = 0; j < np && keep; j++) {
      if (i == j) continue;
      const int dominates = pts[j].p1 <= pts[i].p1 && pts[j].p2 <= pts[i].p2 &&
                            (pts[j].p1 < pts[i].p1 || pts[j].p2 < pts[i].p2);
      const int duplicate = j < i && fabs(pts[j].p1 - pts[i].p1) <= 1e-9 * fabs(pts[i].p1) &&
                            fabs(pts[j].p2 - pts[i].p2) <= 1e-9 * fabs(pts[i].p2);
      if (dominates || duplicate) keep = 0;
    }
    if (keep) {
      front_point t = pts[nf]; pts[nf] = pts[i]; pts[i] = t;
      nf++;
    }
  }
  for (size_t i = 1; i < nf; i++) {
    front_point t = pts[i];
    size_t j = i;
    while (j > 0 && pts[j - 1].p1 > t.p1) { pts[j] = pts[j - 1]; j--; }
    pts[j] = t;
  }
  /* hypervolume (both minimised) against 5 % beyond the worst of each on the front */
  double ref[2] = {0.0, 0.0};
  for (size_t i = 0; i < nf; i++) {
    ref[0] = fmax(ref[0], 1.05 * pts[i].p1);
    ref[1] = fmax(ref[1], 1.05 * pts[i].p2);
  }
  double hv = 0.0;
  for (size_t i = 0; i < nf; i++) {
    const double next = i + 1 < nf ? pts[i + 1].p1 : ref[0];
    hv += (next - pts[i].p1) * (ref[1] - pts[i].p2);
  }
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    json_writer w;
    json_init(&w, &js);
    json_begin_object(&w);
    json_key(&w, "front");
    json_begin_array(&w);
    for (size_t i = 0; i < nf; i++) {
      json_begin_object(&w);
      json_key(&w, "design");
      json_write_design(&w, d, pts[i].x);
      json_key_number(&w, "peak1", pts[i].p1);
      json_key_number(&w, "peak2", pts[i].p2);
      json_end_object(&w);
    }
    json_end_array(&w);
    json_key_number(&w, "hypervolume", hv);
    json_key(&w, "reference_point");
    json_numbers(&w, 2, ref, 1);
    json_key_bool(&w, "feasible", feasible);
    json_key_integer(&w, "evaluations", (long long)evaluations);
    json_key_bool(&w, "interrupted", interrupted);
    json_key_integer(&w, "infeasible_runs", (long long)infeasible_runs);
    json_key(&w, "violated");
    json_write_violated(&w, n_violated, violated);
    json_key(&w, "conflicts");
    if (n_conflicts) json_string(&w, conflicts); else json_null(&w);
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
    cols[1] = (record_column){"peak1", "%.6e", 0, 14};
    cols[2] = (record_column){"peak2", "%.6e", 0, 14};
    for (size_t i = 0; i < n; i++)
      cols[3 + i] = (record_column){eqtune_design_variable(d, i)->target, "%.6g", 0, 16};
    if (!csv)
      fprintf(m, "# eqtune pareto %s: %zu non-dominated designs, %zu evaluations%s\n",
              os.s.problem->path, nf, evaluations, interrupted ? " (INTERRUPTED)" : "");
    if (!csv && !feasible)
      fprintf(m, "NO DESIGN SATISFIES THE CONSTRAINTS%s%s\n", n_conflicts ? ": " : "",
              n_conflicts ? conflicts : "");
    record_table t;
    record_begin(&t, &o, os.s.opt.format, 3 + n, cols, 0);
    for (size_t i = 0; i < nf; i++) {
      record_integer(&t, (long long)(i + 1));
      record_number(&t, pts[i].p1);
      record_number(&t, pts[i].p2);
      for (size_t v = 0; v < n; v++) record_number(&t, pts[i].x[v]);
      record_end_row(&t);
    }
    record_end(&t);
    free(cols);
    if (!csv) fprintf(m, "hypervolume %.6e against the reference point (%.6e, %.6e)\n", hv, ref[0], ref[1]);
  }
  {
    double *p1 = malloc((nf ? nf : 1) * sizeof *p1), *p2 = malloc((nf ? nf : 1) * sizeof *p2);
    if (!p1 || !p2) { free(p1); free(p2); rc = EXIT_FAILURE_OTHER; goto done; }
    for (size_t i = 0; i < nf; i++) { p1[i] = pts[i].p1; p2[i] = pts[i].p2; }
    rc = opt_report(&os, nf ? pts[0].x : NULL, js.buf, nf, p1, p2, ref);
    free(p1);
    free(p2);
    if (rc != 0) goto done;
  }
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK && interrupted) {
    error_msg("%s: interrupted after %zu evaluations: the front is what was found so far",
              os.s.problem->path, evaluations);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && !feasible) {
    if (n_conflicts)
      error_msg("%s: no design satisfies the constraints: %s", os.s.problem->path, conflicts);
    else
      opt_say_violated(os.s.problem->path, "no design satisfies the constraints; the best found",
                       n_violated, violated);
    rc = EXIT_INFEASIBLE;
  }
done:
  free(violated);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  for (size_t i = 0; pts && i < (size_t)points + 2; i++) free(pts[i].x);
  free(pts);
  opt_end(&os);
  return rc;
}
