/* The commands optimize, tune, pareto and whatif (interface spec §3, issue 3): the optimiser
 * (optimizer.h) on the problem's `optimize` section, and what-if comparisons. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/report.h"
#include "cli/session.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"

typedef struct {
  progress_state *state;
  long max_evaluations;
  const char *what;
} opt_progress;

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

/* Settings from the problem's optimize section. */
static int settings_from_problem(const eqtune_problem *pb, eqtune_optimizer_settings *s) {
  const eqtune_optimize_spec *o = &pb->optimize;
  *s = eqtune_optimizer_settings_default();
  if (!eqtune_objective_kind_from_name(o->objective, &s->objective.kind)) {
    error_msg("%s: optimize.objective: found \"%s\", expected envelope_max, peak1, peak2 or weighted",
              pb->path, o->objective);
    return EXIT_USAGE;
  }
  s->objective.weights[0] = o->weights[0];
  s->objective.weights[1] = o->weights[1];
  s->constraints.min_gap_m = o->min_gap_m;
  s->constraints.balance_tolerance_m = o->balance_tolerance_m;
  s->constraints.total_mass_kg = o->total_mass_kg;
  s->constraints.keep_out_count = o->keep_out_count;
  s->constraints.keep_out_m = (const double (*)[2])o->keep_out_m;
  snprintf(s->global_algorithm, sizeof s->global_algorithm, "%s", o->global_algorithm);
  snprintf(s->local_algorithm, sizeof s->local_algorithm, "%s", o->local_algorithm);
  s->max_evaluations = o->max_evaluations;
  s->max_time_s = o->max_time_s;
  s->seed = o->seed;
  s->stop = &cli_stop_requested;
  return 0;
}

/* ---- output pieces ------------------------------------------------------------------------ */

static void json_design(output *o, const eqtune_design *d, const double *x) {
  fputc('{', o->mem);
  for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
    if (i) fputs(", ", o->mem);
    out_json_string(o, eqtune_design_variable(d, i)->target);
    fputs(": ", o->mem);
    out_num(o, x[i]);
  }
  fputc('}', o->mem);
}

static void json_peaks_of(output *o, const eqtune_objective_result *r) {
  fputs("\"envelope_max\": ", o->mem);
  out_num(o, r->envelope_max);
  fputs(", \"peak1\": ", o->mem);
  if (r->has_peak1) json_peak(o, &r->peak1); else fputs("null", o->mem);
  fputs(", \"peak2\": ", o->mem);
  if (r->has_peak2) json_peak(o, &r->peak2); else fputs("null", o->mem);
}

static void json_point(output *o, const eqtune_design *d, const eqtune_design_point *p) {
  fputs("{\"value\": ", o->mem);
  out_num(o, p->value);
  fputs(", \"design\": ", o->mem);
  json_design(o, d, p->x);
  fputs(", ", o->mem);
  json_peaks_of(o, &p->result);
  fprintf(o->mem, ", \"feasible\": %s}", p->feasible ? "true" : "false");
}

/* The interface spec's keys of an optimisation result, in its order: {"objective", "value",
 * "design", "envelope_max", "peak1", "peak2", "feasible", "evaluations" (+ "interrupted");
 * the caller adds its own keys and the closing brace. */
static void json_outcome_head(output *o, const char *objective, const eqtune_design *d,
                              const eqtune_optimizer_outcome *out, int feasible) {
  fputs("{\"objective\": ", o->mem);
  out_json_string(o, objective);
  fputs(", \"value\": ", o->mem);
  out_num(o, out->best.value);
  fputs(", \"design\": ", o->mem);
  json_design(o, d, out->best.x);
  fputs(", ", o->mem);
  json_peaks_of(o, &out->best.result);
  fprintf(o->mem, ", \"feasible\": %s, \"evaluations\": %zu, \"interrupted\": %s",
          feasible ? "true" : "false", out->evaluations, out->interrupted ? "true" : "false");
}

static void json_constraints(output *o, size_t n, const eqtune_constraint_value *c) {
  fputc('[', o->mem);
  for (size_t k = 0; k < n; k++) {
    if (k) fputs(", ", o->mem);
    fputs("{\"name\": ", o->mem);
    out_json_string(o, c[k].name);
    fputs(", \"slack\": ", o->mem);
    out_num(o, c[k].slack);
    fprintf(o->mem, ", \"unit\": \"%s\", \"satisfied\": %s}", c[k].unit,
            eqtune_constraints_satisfied(1, &c[k]) ? "true" : "false");
  }
  fputc(']', o->mem);
}

static void table_peak_line(FILE *m, const char *label, const eqtune_objective_result *r) {
  fprintf(m, "  %-8s envelope_max %.6e", label, r->envelope_max);
  if (r->has_peak1) fprintf(m, "  peak1 %.6e @ %.3f Hz", r->peak1.value, r->peak1.frequency_Hz);
  else fputs("  peak1 null", m);
  if (r->has_peak2) fprintf(m, "  peak2 %.6e @ %.3f Hz", r->peak2.value, r->peak2.frequency_Hz);
  else fputs("  peak2 null", m);
  fputc('\n', m);
}

static void table_constraints(FILE *m, size_t n, const eqtune_constraint_value *c) {
  if (n == 0) return;
  fputs("constraints (slack >= 0 is satisfied):\n", m);
  for (size_t k = 0; k < n; k++)
    fprintf(m, "  %-44s %12.6g %-3s %s\n", c[k].name, c[k].slack, c[k].unit,
            eqtune_constraints_satisfied(1, &c[k]) ? "ok" : "VIOLATED");
}

/* ---- the shared optimisation run ------------------------------------------------------------ */

typedef struct {
  session s;
  eqtune_design *design;
  eqtune_optimizer_settings set;
  opt_progress progress;
} opt_session;

static int opt_begin(opt_session *os, int argc, char **argv, const command_info *ci,
                     int frequencies_only) {
  memset(os, 0, sizeof *os);
  int rc = session_begin(&os->s, argc, argv, ci);
  if (rc >= 0) return rc;
  const eqtune_problem *pb = os->s.problem;
  if ((rc = settings_from_problem(pb, &os->set)) != 0) return rc;
  /* variables: all of them, or the frequency ones (tune) */
  size_t n = 0;
  eqtune_variable_spec *vars = calloc(pb->optimize.variable_count + 1, sizeof *vars);
  if (!vars) return EXIT_FAILURE_OTHER;
  for (size_t i = 0; i < pb->optimize.variable_count; i++) {
    const char *t = pb->optimize.variables[i].target;
    const char *dot = strrchr(t, '.');
    if (!frequencies_only || (dot && strcmp(dot + 1, "frequency_Hz") == 0)) vars[n++] = pb->optimize.variables[i];
  }
  if (n == 0 && frequencies_only) {
    /* no frequency variable given: tune one shared frequency of every elastic unit */
    int elastic = 0;
    for (size_t j = 0; j < pb->vehicle.equipment_count; j++) elastic |= pb->vehicle.equipment[j].mount == EQTUNE_MOUNT_ELASTIC;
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
              "eqtune optimize --help)", pb->path, os->set.global_algorithm);
    return EXIT_USAGE;
  }
  if (os->set.local_algorithm[0] && !eqtune_algorithm_known(os->set.local_algorithm)) {
    error_msg("%s: optimize.algorithm.local: found \"%s\", expected an NLopt algorithm name (see "
              "eqtune optimize --help)", pb->path, os->set.local_algorithm);
    return EXIT_USAGE;
  }
  os->progress.state = &os->s.progress;
  os->progress.max_evaluations = os->set.max_evaluations;
  os->progress.what = ci->name;
  if (!os->s.opt.quiet && isatty(STDERR_FILENO)) {
    os->set.progress = opt_progress_cb;
    os->set.progress_user = &os->progress;
  }
  cli_install_stop_handlers();
  return -1;
}

static void opt_end(opt_session *os) {
  eqtune_design_destroy(os->design);
  session_end(&os->s);
}

/* Run the search; on EINVAL from NLopt's side (algorithm refused) exit 2, else 1. */
static int run_search(opt_session *os, eqtune_optimizer_outcome *out) {
  eqtune_error err;
  eqtune_status st = eqtune_optimize(os->design, &os->s.problem->analysis, &os->set, out, &err);
  progress_end(&os->s.progress);
  if (st != EQTUNE_OK) {
    error_msg("%s: %s", os->s.problem->path, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  return 0;
}

static const char *const ALGORITHM_HELP =
    "  --report DIR           also write a report: JSON, CSV of the envelopes before and after,\n"
    "                         SVG plots of the envelopes and of the layout\n"
    "\nAlgorithms (optimize.algorithm.global / .local): any NLopt derivative-free algorithm by\n"
    "name, e.g. GN_ISRES, GN_DIRECT_L, GN_CRS2_LM, GN_MLSL_LDS, GN_ESCH, LN_COBYLA, LN_BOBYQA,\n"
    "LN_SBPLX, LN_NELDERMEAD, AUGLAG. ISRES and COBYLA take the constraints directly; every\n"
    "other algorithm is run inside AUGLAG when the problem has constraints. Gradient-based\n"
    "algorithms (LD_*, GD_*) are refused (eqtune computes no gradients), and so is GN_AGS,\n"
    "which Debian's NLopt does not compile. Default: GN_ISRES then LN_COBYLA from its best\n"
    "point, 4/5 and 1/5 of optimize.algorithm.max_evaluations. Runs are seeded\n"
    "(optimize.algorithm.seed): the same file gives the same output. Ctrl-C stops and reports\n"
    "the best design so far, marked interrupted.\n"
    "Exit status 3: no design satisfies the constraints (the output still says why).\n";

/* Write --report DIR for a before/after pair; returns 0 or EXIT_FAILURE_OTHER. */
static int maybe_report(opt_session *os, const double *x_after, output *doc, size_t pareto_count,
                        const double *p1, const double *p2, const double *ref) {
  if (!os->s.opt.report_dir) return 0;
  const eqtune_vehicle *base = eqtune_design_base(os->design);
  eqtune_vehicle after = *base;
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  if (!eq) return EXIT_FAILURE_OTHER;
  if (x_after) eqtune_design_apply(os->design, x_after, &after, eq);
  char title[1200];
  snprintf(title, sizeof title, "eqtune %s %s", os->s.opt.command, os->s.problem->path);
  fflush(doc->mem);
  report_input in = {.title = title, .before = base, .after = &after,
                     .analysis = &os->s.problem->analysis, .constraints = &os->set.constraints,
                     .pareto_count = pareto_count, .pareto_peak1 = p1, .pareto_peak2 = p2,
                     .reference_point = ref, .json = doc->buf};
  char msg[512];
  const int rc = report_write(os->s.opt.report_dir, &in, msg, sizeof msg);
  free(eq);
  if (rc != 0) {
    error_msg("%s", msg);
    return EXIT_FAILURE_OTHER;
  }
  return 0;
}

/* ---- optimize ------------------------------------------------------------------------------ */

static const command_info OPTIMIZE_INFO = {
    "optimize", "[--report DIR] [options]",
    "The best design of the problem's optimize section (variables, constraints, objective),\n"
    "with the envelope peaks before and after, every constraint's slack, and a few distinct\n"
    "alternative designs.",
    NULL, 0, 0, 0, 0, 1, 0};

int cmd_optimize(int argc, char **argv) {
  command_info ci = OPTIMIZE_INFO;
  ci.extra_help = ALGORITHM_HELP;
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &ci, 0);
  if (rc >= 0) {
    opt_end(&os);
    return rc;
  }
  eqtune_optimizer_outcome out;
  memset(&out, 0, sizeof out);
  char conflicts[2048] = "";
  const size_t n_conflicts =
      eqtune_constraints_precheck(&os.set.constraints, os.design, conflicts, sizeof conflicts);
  if (n_conflicts > 0) {
    /* no search can help: evaluate the start design only, and say why */
    os.set.global_algorithm[0] = '\0';
    snprintf(os.set.local_algorithm, sizeof os.set.local_algorithm, "LN_COBYLA");
    os.set.max_evaluations = 1;
  }
  if ((rc = run_search(&os, &out)) != 0) {
    opt_end(&os);
    return rc;
  }
  const eqtune_design *d = os.design;
  const int feasible = out.best.feasible && n_conflicts == 0;
  const char *objective = eqtune_objective_kind_name(os.set.objective.kind);
  output o = {0};
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  FILE *m = o.mem;
  /* the JSON document is always built: it is also the report's result.json */
  output js = {0};
  if (output_open(&js) != 0) {
    output_discard(&o);
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  {
    FILE *j = js.mem;
    json_outcome_head(&js, objective, d, &out, feasible);
    fputs(", \"constraints\": ", j);
    json_constraints(&js, out.constraint_count, out.constraints);
    fputs(", \"violated\": [", j);
    int first = 1;
    for (size_t k = 0; k < out.constraint_count; k++)
      if (!eqtune_constraints_satisfied(1, &out.constraints[k])) {
        if (!first) fputs(", ", j);
        first = 0;
        out_json_string(&js, out.constraints[k].name);
      }
    fputs("], \"conflicts\": ", j);
    if (n_conflicts) out_json_string(&js, conflicts); else fputs("null", j);
    fputs(", \"start\": ", j);
    json_point(&js, d, &out.start);
    fputs(", \"alternatives\": [", j);
    for (size_t a = 0; a < out.alternative_count; a++) {
      if (a) fputs(", ", j);
      json_point(&js, d, &out.alternatives[a]);
    }
    fputs("], \"algorithm\": ", j);
    out_json_string(&js, out.stages);
    fputs("}\n", j);
    fflush(j);
  }
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (os.s.opt.format == FORMAT_CSV) {
    fputs("design,target,value\n", m);
    for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
      fprintf(m, "start,%s,", eqtune_design_variable(d, i)->target);
      out_num(&o, out.start.x[i]);
      fprintf(m, "\nbest,%s,", eqtune_design_variable(d, i)->target);
      out_num(&o, out.best.x[i]);
      fputc('\n', m);
    }
    for (size_t a = 0; a < out.alternative_count; a++)
      for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
        fprintf(m, "alternative%zu,%s,", a + 1, eqtune_design_variable(d, i)->target);
        out_num(&o, out.alternatives[a].x[i]);
        fputc('\n', m);
      }
    fprintf(m, "start,%s,", objective); out_num(&o, out.start.value); fputc('\n', m);
    fprintf(m, "best,%s,", objective); out_num(&o, out.best.value); fputc('\n', m);
  } else {
    fprintf(m, "# eqtune optimize %s: objective %s, %zu evaluations%s\n", os.s.problem->path,
            objective, out.evaluations, out.interrupted ? " (INTERRUPTED: best so far)" : "");
    fprintf(m, "%s\n", feasible ? "feasible design found" : "NO DESIGN SATISFIES THE CONSTRAINTS");
    if (n_conflicts) fprintf(m, "conflicts: %s\n", conflicts);
    fprintf(m, "%-32s %14s %14s\n", "variable", "start", "best");
    for (size_t i = 0; i < eqtune_design_dimension(d); i++)
      fprintf(m, "%-32s %14.6g %14.6g\n", eqtune_design_variable(d, i)->target, out.start.x[i], out.best.x[i]);
    fprintf(m, "%-32s %14.6e %14.6e\n", objective, out.start.value, out.best.value);
    fputs("envelope peaks:\n", m);
    table_peak_line(m, "before", &out.start.result);
    table_peak_line(m, "after", &out.best.result);
    table_constraints(m, out.constraint_count, out.constraints);
    if (out.alternative_count) {
      fputs("alternatives (distinct feasible designs):\n", m);
      for (size_t a = 0; a < out.alternative_count; a++) {
        fprintf(m, "  %zu. %s %.6e:", a + 1, objective, out.alternatives[a].value);
        for (size_t i = 0; i < eqtune_design_dimension(d); i++)
          fprintf(m, " %s=%.6g", eqtune_design_variable(d, i)->target, out.alternatives[a].x[i]);
        fputc('\n', m);
      }
    }
    fprintf(m, "algorithm: %s\n", n_conflicts ? "not run (the conflicts above)" : out.stages);
  }
  if ((rc = maybe_report(&os, out.best.x, &js, 0, NULL, NULL, NULL)) != 0) {
    output_discard(&js);
    output_discard(&o);
    goto done;
  }
  output_discard(&js);
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK && out.interrupted) {
    /* the document is complete and says "interrupted": true, but the search is not */
    error_msg("%s: interrupted after %zu evaluations: the output is the best design so far",
              os.s.problem->path, out.evaluations);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && !feasible) {
    error_msg("%s: no design satisfies the constraints%s%s", os.s.problem->path,
              n_conflicts ? ": " : "", n_conflicts ? conflicts : "");
    rc = EXIT_INFEASIBLE;
  }
done:
  eqtune_optimizer_outcome_free(&out);
  opt_end(&os);
  return rc;
}

/* ---- tune ------------------------------------------------------------------------------------ */

static const command_info TUNE_INFO = {
    "tune", "[--report DIR] [options]",
    "Recommended suspension frequencies for the layout as given: optimises only the\n"
    "frequency_Hz variables of the optimize section (or, if there are none, one frequency\n"
    "shared by every elastic unit, 2-20 Hz), then scans each around its optimum and reports\n"
    "the range within which the objective stays within 5 % of the optimum.",
    NULL, 0, 0, 0, 0, 1, 0};

/* Objective with variable i set to v, the others at x. */
static int eval_at(opt_session *os, const double *x, size_t i, double v, double *value) {
  const eqtune_vehicle *base = eqtune_design_base(os->design);
  const size_t n = eqtune_design_dimension(os->design);
  double *y = malloc(n * sizeof *y);
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  int rc = 0;
  if (!y || !eq) rc = -1;
  if (!rc) {
    memcpy(y, x, n * sizeof *y);
    y[i] = v;
    eqtune_vehicle veh;
    eqtune_design_apply(os->design, y, &veh, eq);
    eqtune_error err;
    if (eqtune_objective_evaluate(&veh, &os->s.problem->analysis, &os->set.objective, value, NULL, &err) != EQTUNE_OK) {
      error_msg("%s: %s", os->s.problem->path, err.msg);
      rc = -1;
    }
  }
  free(y);
  free(eq);
  return rc;
}

/* The edge of the 5 % band on one side: the last v (from the optimum toward `limit`) with
 * f(v) <= threshold, located to 1e-3 of the variable's range by stepping then bisection. */
static int band_edge(opt_session *os, const double *x, size_t i, double limit, double threshold,
                     double *edge) {
  const eqtune_variable_spec *var = eqtune_design_variable(os->design, i);
  const double range = var->max - var->min, step = 0.02 * range * (limit > x[i] ? 1 : -1);
  double inside = x[i], outside = NAN, f;
  for (;;) {
    double v = inside + step;
    if ((step > 0 && v >= limit) || (step < 0 && v <= limit)) v = limit;
    if (eval_at(os, x, i, v, &f) != 0) return -1;
    if (f > threshold) { outside = v; break; }
    inside = v;
    if (v == limit) break;
  }
  if (!isnan(outside)) {
    while (fabs(outside - inside) > 1e-3 * range) {
      const double mid = 0.5 * (inside + outside);
      if (eval_at(os, x, i, mid, &f) != 0) return -1;
      if (f > threshold) outside = mid; else inside = mid;
    }
  }
  *edge = inside;
  return 0;
}

int cmd_tune(int argc, char **argv) {
  command_info ci = TUNE_INFO;
  ci.extra_help = ALGORITHM_HELP;
  opt_session os;
  int rc = opt_begin(&os, argc, argv, &ci, 1);
  if (rc >= 0) {
    opt_end(&os);
    return rc;
  }
  eqtune_optimizer_outcome out;
  memset(&out, 0, sizeof out);
  const eqtune_design *d = os.design;
  const size_t n = eqtune_design_dimension(d);
  double *lo = calloc(n, sizeof *lo), *hi = calloc(n, sizeof *hi);
  output o = {0}, js = {0};
  if (!lo || !hi) { rc = EXIT_FAILURE_OTHER; goto done; }
  if ((rc = run_search(&os, &out)) != 0) goto done;
  const double threshold = 1.05 * out.best.value;
  for (size_t i = 0; i < n && !out.interrupted; i++) {
    const eqtune_variable_spec *v = eqtune_design_variable(d, i);
    if (band_edge(&os, out.best.x, i, v->min, threshold, &lo[i]) != 0 ||
        band_edge(&os, out.best.x, i, v->max, threshold, &hi[i]) != 0) {
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
  }
  const char *objective = eqtune_objective_kind_name(os.set.objective.kind);
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    FILE *j = js.mem;
    json_outcome_head(&js, objective, d, &out, out.best.feasible);
    fputs(", \"tolerance\": 0.05", j);
    fputs(", \"ranges\": {", j);
    for (size_t i = 0; i < n; i++) {
      if (i) fputs(", ", j);
      out_json_string(&js, eqtune_design_variable(d, i)->target);
      fputs(": {\"recommended\": ", j);
      out_num(&js, out.best.x[i]);
      fputs(", \"low\": ", j);
      out_num(&js, lo[i]);
      fputs(", \"high\": ", j);
      out_num(&js, hi[i]);
      fputc('}', j);
    }
    fputs("}, \"start\": ", j);
    json_point(&js, d, &out.start);
    fputs(", \"algorithm\": ", j);
    out_json_string(&js, out.stages);
    fputs("}\n", j);
    fflush(j);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (os.s.opt.format == FORMAT_CSV) {
    fputs("target,recommended,low,high\n", m);
    for (size_t i = 0; i < n; i++) {
      fprintf(m, "%s,", eqtune_design_variable(d, i)->target);
      out_num(&o, out.best.x[i]); fputc(',', m);
      out_num(&o, lo[i]); fputc(',', m);
      out_num(&o, hi[i]); fputc('\n', m);
    }
  } else {
    fprintf(m, "# eqtune tune %s: objective %s, %zu evaluations%s\n", os.s.problem->path, objective,
            out.evaluations, out.interrupted ? " (INTERRUPTED)" : "");
    fprintf(m, "%-32s %12s   %s\n", "suspension frequency", "recommended", "within 5 % of the optimum");
    for (size_t i = 0; i < n; i++)
      fprintf(m, "%-32s %9.3f Hz   %.3f - %.3f Hz\n", eqtune_design_variable(d, i)->target,
              out.best.x[i], lo[i], hi[i]);
    fprintf(m, "%s: %.6e (as given: %.6e)\n", objective, out.best.value, out.start.value);
    table_peak_line(m, "as given", &out.start.result);
    table_peak_line(m, "tuned", &out.best.result);
  }
  if ((rc = maybe_report(&os, out.best.x, &js, 0, NULL, NULL, NULL)) != 0) {
    output_discard(&o);
    goto done;
  }
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK && !out.best.feasible) rc = EXIT_INFEASIBLE;
done:
  output_discard(&js);
  if (o.mem) output_discard(&o);
  free(lo);
  free(hi);
  eqtune_optimizer_outcome_free(&out);
  opt_end(&os);
  return rc;
}

/* ---- pareto -------------------------------------------------------------------------------- */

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
  ci.extra_help = ALGORITHM_HELP;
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
  int interrupted = 0;
  output o = {0}, js = {0};
  if (!pts) { rc = EXIT_FAILURE_OTHER; goto done; }
  char conflicts[2048] = "";
  if (eqtune_constraints_precheck(&os.set.constraints, d, conflicts, sizeof conflicts) > 0) {
    error_msg("%s: no design satisfies the constraints: %s", os.s.problem->path, conflicts);
    rc = EXIT_INFEASIBLE;
    goto done;
  }
  double p2_lo = NAN, p2_hi = NAN;
  for (int k = 0; k < points && !interrupted; k++) {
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
    os.progress.what = what;
    eqtune_optimizer_outcome out;
    eqtune_error err;
    eqtune_status st = eqtune_optimize(d, &os.s.problem->analysis, &set, &out, &err);
    if (st != EQTUNE_OK) {
      progress_end(&os.s.progress);
      error_msg("%s: %s", os.s.problem->path, err.msg);
      rc = st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
      goto done;
    }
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
      if (k < 2) {
        eqtune_optimizer_outcome_free(&out);
        progress_end(&os.s.progress);
        error_msg("%s: no design satisfies the constraints (the %s extreme found none)",
                  os.s.problem->path, k == 0 ? "peak1" : "peak2");
        rc = EXIT_INFEASIBLE;
        goto done;
      }
    }
    eqtune_optimizer_outcome_free(&out);
    if (k == 1 && !(p2_hi > p2_lo)) break; /* no trade-off: both extremes agree */
  }
  progress_end(&os.s.progress);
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
    FILE *j = js.mem;
    fputs("{\"front\": [", j);
    for (size_t i = 0; i < nf; i++) {
      fputs(i ? ", {\"design\": " : "{\"design\": ", j);
      json_design(&js, d, pts[i].x);
      fputs(", \"peak1\": ", j);
      out_num(&js, pts[i].p1);
      fputs(", \"peak2\": ", j);
      out_num(&js, pts[i].p2);
      fputc('}', j);
    }
    fputs("], \"hypervolume\": ", j);
    out_num(&js, hv);
    fputs(", \"reference_point\": [", j);
    out_num(&js, ref[0]);
    fputs(", ", j);
    out_num(&js, ref[1]);
    fprintf(j, "], \"evaluations\": %zu, \"interrupted\": %s, \"infeasible_runs\": %zu}\n", evaluations,
            interrupted ? "true" : "false", infeasible_runs);
    fflush(j);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (os.s.opt.format == FORMAT_CSV) {
    fputs("point,peak1,peak2", m);
    for (size_t i = 0; i < n; i++) fprintf(m, ",%s", eqtune_design_variable(d, i)->target);
    fputc('\n', m);
    for (size_t i = 0; i < nf; i++) {
      fprintf(m, "%zu,", i + 1);
      out_num(&o, pts[i].p1); fputc(',', m);
      out_num(&o, pts[i].p2);
      for (size_t v = 0; v < n; v++) { fputc(',', m); out_num(&o, pts[i].x[v]); }
      fputc('\n', m);
    }
  } else {
    fprintf(m, "# eqtune pareto %s: %zu non-dominated designs, %zu evaluations%s\n", os.s.problem->path,
            nf, evaluations, interrupted ? " (INTERRUPTED)" : "");
    fprintf(m, "%4s %14s %14s", "#", "peak1", "peak2");
    for (size_t i = 0; i < n; i++) fprintf(m, " %16s", eqtune_design_variable(d, i)->target);
    fputc('\n', m);
    for (size_t i = 0; i < nf; i++) {
      fprintf(m, "%4zu %14.6e %14.6e", i + 1, pts[i].p1, pts[i].p2);
      for (size_t v = 0; v < n; v++) fprintf(m, " %16.6g", pts[i].x[v]);
      fputc('\n', m);
    }
    fprintf(m, "hypervolume %.6e against the reference point (%.6e, %.6e)\n", hv, ref[0], ref[1]);
  }
  {
    double *p1 = malloc((nf ? nf : 1) * sizeof *p1), *p2 = malloc((nf ? nf : 1) * sizeof *p2);
    if (!p1 || !p2) { free(p1); free(p2); rc = EXIT_FAILURE_OTHER; goto done; }
    for (size_t i = 0; i < nf; i++) { p1[i] = pts[i].p1; p2[i] = pts[i].p2; }
    rc = maybe_report(&os, nf ? pts[0].x : NULL, &js, nf, p1, p2, ref);
    free(p1);
    free(p2);
    if (rc != 0) goto done;
  }
  rc = finish(&os.s, &o);
done:
  output_discard(&js);
  if (o.mem) output_discard(&o);
  for (size_t i = 0; pts && i < (size_t)points + 2; i++) free(pts[i].x);
  free(pts);
  opt_end(&os);
  return rc;
}

/* ---- whatif -------------------------------------------------------------------------------- */

static const command_info WHATIF_INFO = {
    "whatif", "--set KEY=VALUE [--set ...] [--optimize] [--report DIR] [options]",
    "The same evaluation before and after the --set changes, side by side, with the\n"
    "differences: the envelope peaks and the objective of the optimize section (default\n"
    "envelope_max); with --optimize, the optimisation of the optimize section before and after\n"
    "(e.g. \"if the converter must move 1.5 m toward bogie 2, what do we lose\").",
    "  --optimize             optimise before and after instead of evaluating as given\n",
    0, 0, 0, 0, 1, 1};

typedef struct {
  double value;
  eqtune_objective_result result;
  double *x;   /* optimised design, or NULL */
  int feasible;
  size_t evaluations;
} whatif_side;

static int whatif_side_run(opt_session *os, const eqtune_problem *pb, int optimize, whatif_side *w) {
  memset(w, 0, sizeof *w);
  eqtune_error err;
  eqtune_optimizer_settings set;
  int rc = settings_from_problem(pb, &set);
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
  if (st != EQTUNE_OK) {
    eqtune_design_destroy(d);
    error_msg("%s: %s", pb->path, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  w->value = out.best.value;
  w->result = out.best.result;
  w->feasible = out.best.feasible;
  w->evaluations = out.evaluations;
  w->x = out.best.x;
  out.best.x = NULL;
  eqtune_optimizer_outcome_free(&out);
  eqtune_design_destroy(d);
  return 0;
}

static void json_whatif_side(output *o, const eqtune_problem *pb, const whatif_side *w) {
  fputs("{\"value\": ", o->mem);
  out_num(o, w->value);
  fputs(", ", o->mem);
  json_peaks_of(o, &w->result);
  if (w->x) {
    fputs(", \"design\": {", o->mem);
    for (size_t i = 0; i < pb->optimize.variable_count; i++) {
      if (i) fputs(", ", o->mem);
      out_json_string(o, pb->optimize.variables[i].target);
      fputs(": ", o->mem);
      out_num(o, w->x[i]);
    }
    fprintf(o->mem, "}, \"feasible\": %s, \"evaluations\": %zu", w->feasible ? "true" : "false", w->evaluations);
  }
  fputc('}', o->mem);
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
  if ((rc = settings_from_problem(after, &os.set)) != 0) goto done;
  os.progress.state = &os.s.progress;
  os.progress.max_evaluations = os.set.max_evaluations;
  os.progress.what = "whatif";
  if (!os.s.opt.quiet && isatty(STDERR_FILENO)) {
    os.set.progress = opt_progress_cb;
    os.set.progress_user = &os.progress;
  }
  cli_install_stop_handlers();
  if ((rc = whatif_side_run(&os, before, os.s.opt.optimize, &wb)) != 0) goto done;
  if ((rc = whatif_side_run(&os, after, os.s.opt.optimize, &wa)) != 0) goto done;
  const char *objective = after->optimize.present ? after->optimize.objective : "envelope_max";
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    FILE *j = js.mem;
    fputs("{\"objective\": ", j);
    out_json_string(&js, objective);
    fputs(", \"overrides\": [", j);
    for (size_t i = 0; i < os.s.opt.set_count; i++) {
      if (i) fputs(", ", j);
      out_json_string(&js, os.s.opt.sets[i]);
    }
    fprintf(j, "], \"optimized\": %s, \"before\": ", os.s.opt.optimize ? "true" : "false");
    json_whatif_side(&js, before, &wb);
    fputs(", \"after\": ", j);
    json_whatif_side(&js, after, &wa);
    fputs(", \"difference\": {\"value\": ", j);
    out_num(&js, wa.value - wb.value);
    fputs(", \"envelope_max\": ", j);
    out_num(&js, wa.result.envelope_max - wb.result.envelope_max);
    for (int p = 1; p <= 2; p++) {
      const int hb = p == 1 ? wb.result.has_peak1 : wb.result.has_peak2;
      const int ha = p == 1 ? wa.result.has_peak1 : wa.result.has_peak2;
      const eqtune_peak *pb_ = p == 1 ? &wb.result.peak1 : &wb.result.peak2;
      const eqtune_peak *pa_ = p == 1 ? &wa.result.peak1 : &wa.result.peak2;
      fprintf(j, ", \"peak%d\": ", p);
      if (hb && ha) {
        fputs("{\"value\": ", j);
        out_num(&js, pa_->value - pb_->value);
        fputs(", \"frequency_Hz\": ", j);
        out_num(&js, pa_->frequency_Hz - pb_->frequency_Hz);
        fputc('}', j);
      } else {
        fputs("null", j);
      }
    }
    fputs("}}\n", j);
    fflush(j);
  }
  FILE *m = o.mem;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (os.s.opt.format == FORMAT_CSV) {
    fputs("quantity,before,after,difference\n", m);
    const double rows[][2] = {{wb.value, wa.value},
                              {wb.result.envelope_max, wa.result.envelope_max},
                              {wb.result.has_peak1 ? wb.result.peak1.value : NAN, wa.result.has_peak1 ? wa.result.peak1.value : NAN},
                              {wb.result.has_peak1 ? wb.result.peak1.frequency_Hz : NAN, wa.result.has_peak1 ? wa.result.peak1.frequency_Hz : NAN},
                              {wb.result.has_peak2 ? wb.result.peak2.value : NAN, wa.result.has_peak2 ? wa.result.peak2.value : NAN},
                              {wb.result.has_peak2 ? wb.result.peak2.frequency_Hz : NAN, wa.result.has_peak2 ? wa.result.peak2.frequency_Hz : NAN}};
    const char *names[] = {objective, "envelope_max", "peak1", "peak1_frequency_Hz", "peak2", "peak2_frequency_Hz"};
    for (int r = 0; r < 6; r++) {
      fprintf(m, "%s,", names[r]);
      if (isfinite(rows[r][0])) out_num(&o, rows[r][0]);
      fputc(',', m);
      if (isfinite(rows[r][1])) out_num(&o, rows[r][1]);
      fputc(',', m);
      if (isfinite(rows[r][0]) && isfinite(rows[r][1])) out_num(&o, rows[r][1] - rows[r][0]);
      fputc('\n', m);
    }
  } else {
    fprintf(m, "# eqtune whatif %s%s:", after->path, os.s.opt.optimize ? " (optimised before and after)" : "");
    for (size_t i = 0; i < os.s.opt.set_count; i++) fprintf(m, " %s", os.s.opt.sets[i]);
    fprintf(m, "\n%-22s %14s %14s %14s %9s\n", "", "before", "after", "difference", "change");
    const double vals[][2] = {{wb.value, wa.value}, {wb.result.envelope_max, wa.result.envelope_max}};
    const char *names[] = {objective, "envelope_max"};
    for (int r = strcmp(objective, "envelope_max") == 0 ? 1 : 0; r < 2; r++)
      fprintf(m, "%-22s %14.6e %14.6e %+14.6e %+8.1f%%\n", names[r], vals[r][0], vals[r][1],
              vals[r][1] - vals[r][0], 100.0 * (vals[r][1] - vals[r][0]) / vals[r][0]);
    for (int p = 1; p <= 2; p++) {
      const int hb = p == 1 ? wb.result.has_peak1 : wb.result.has_peak2;
      const int ha = p == 1 ? wa.result.has_peak1 : wa.result.has_peak2;
      const eqtune_peak *b = p == 1 ? &wb.result.peak1 : &wb.result.peak2;
      const eqtune_peak *a = p == 1 ? &wa.result.peak1 : &wa.result.peak2;
      if (hb && ha) {
        fprintf(m, "peak%d value %-10s %14.6e %14.6e %+14.6e %+8.1f%%\n", p, "", b->value, a->value,
                a->value - b->value, 100.0 * (a->value - b->value) / b->value);
        fprintf(m, "peak%d frequency_Hz %-3s %14.4f %14.4f %+14.4f\n", p, "", b->frequency_Hz,
                a->frequency_Hz, a->frequency_Hz - b->frequency_Hz);
      } else {
        fprintf(m, "peak%d %-16s %14s %14s\n", p, "", hb ? "present" : "null", ha ? "present" : "null");
      }
    }
  }
  if (os.s.opt.report_dir) {
    /* report: before and after vehicles as evaluated (the optimised ones with --optimize) */
    eqtune_vehicle av = after->vehicle;
    char title[1200];
    snprintf(title, sizeof title, "eqtune whatif %s", after->path);
    fflush(js.mem);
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
  if (rc == EXIT_OK && os.s.opt.optimize && (!wb.feasible || !wa.feasible)) rc = EXIT_INFEASIBLE;
done:
  output_discard(&js);
  if (o.mem) output_discard(&o);
  free(wb.x);
  free(wa.x);
  eqtune_problem_destroy(before);
  session_end(&os.s);
  return rc;
}
