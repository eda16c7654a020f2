/* eqtune tune: recommended suspension frequencies for the layout as given, with the range
 * around each within which the objective stays within a tolerance (--tolerance, default 5 %)
 * of the optimum, and what the recommendation means: range ends and optima at a variable's
 * bound, an objective that hardly depends on the frequencies, an optimum set by the band edge. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/robust_block.h"
#include "cli/opt_common.h"
#include "util/format.h"

static const command_info TUNE_INFO = {
    "tune", "[--tolerance PCT] [--report DIR] [options]",
    "Recommended suspension frequencies for the layout as given: optimises only the\n"
    "frequency_Hz variables of the optimize section (or, if there are none, one frequency\n"
    "shared by every elastic unit, 2-20 Hz), then scans each around its optimum and reports\n"
    "the range within which the objective stays within PCT % of the optimum (for Sperling's\n"
    "Wz, which goes as acceleration^0.3, within PCT % in the weighted acceleration) and the\n"
    "service limits hold, with the tuned-absorber (Den Hartog) estimate of each unit beside\n"
    "the recommendation. A range\n"
    "end or an optimum at a variable's bound is marked (widen the range); alternatives within\n"
    "1 % of the best say the objective hardly depends on the frequency; an optimum set by the\n"
    "band edge (envelope_max of a resonance outside the band) is no recommendation. The layout\n"
    "constraints are those of the layout as given: if it violates one, no frequency helps\n"
    "(exit status 3, the constraint named).",
    "  --tolerance PCT        the recommended range: the objective within PCT % of the optimum\n"
    "                         (default 5; comfort indices: PCT % in the underlying acceleration)\n",
    0, 0, 0, 0, 1, 0};

/* How the tolerance is applied: on the objective, or for Sperling's Wz (mean square to the power
 * 0.15: Wz goes as the acceleration to the power 0.3, docs/comfort.md) on the weighted
 * acceleration, so that the range means the same rise in acceleration for every index. */
typedef struct {
  double fraction;   /* --tolerance / 100 */
  double exponent;   /* the objective goes as (what the tolerance is on)^exponent */
  const char *on;    /* "objective" or "acceleration" */
  double threshold;  /* the objective's largest value inside the range */
} tune_tolerance;

static tune_tolerance tolerance_of(const opt_session *os, double best) {
  tune_tolerance t = {os->s.opt.tolerance_pct / 100.0, 1.0, "objective", NAN};
  if (os->set.objective.kind == EQTUNE_OBJECTIVE_SPERLING_MAX) {
    t.exponent = 0.3;
    t.on = "acceleration";
  } else if (os->set.objective.kind == EQTUNE_OBJECTIVE_WB_RMS_MAX ||
             os->set.objective.kind == EQTUNE_OBJECTIVE_WK_RMS_MAX) {
    t.on = "acceleration"; /* the weighted rms accelerations themselves */
  }
  t.threshold = best * pow(1.0 + t.fraction, t.exponent);
  return t;
}

/* The service limits of the problem alone (they depend on the frequencies, docs/constraints.md),
 * prepared for the fixed layout of tune: the range stops where one stops holding, so that every
 * frequency in it can be built. */
static eqtune_constraint_spec service_limits_of(const opt_session *os) {
  const eqtune_constraint_spec *c = &os->set.constraints;
  eqtune_constraint_spec only = eqtune_constraint_spec_default();
  only.footprints_on_body = 0;
  only.max_static_deflection_mm = c->max_static_deflection_mm;
  only.max_mount_stroke_mm = c->max_mount_stroke_mm;
  only.min_bending_frequency_Hz = c->min_bending_frequency_Hz;
  only.stroke_settings = c->stroke_settings;
  eqtune_constraints_prepare(&only, os->design);
  return only;
}

/* Where variable i's recommendation sits against its bounds: to 1e-3 of the range, the
 * precision of the range scan. */
enum { AT_NONE = 0, AT_LOWER = 1, AT_UPPER = 2 };
static int at_bound(const eqtune_variable_spec *v, double x) {
  const double eps = 1e-3 * (v->max - v->min);
  return x <= v->min + eps ? AT_LOWER : x >= v->max - eps ? AT_UPPER : AT_NONE;
}

/* The notes a recommendation needs (each one sentence, into notes[k], their number returned):
 * ends and optima at a bound, alternatives within 1 % of the best. */
enum { NOTE_SIZE = 480, NOTE_MAX = 12 };
static size_t tune_notes(const eqtune_design *d, const eqtune_optimizer_outcome *out, const double *lo,
                         const double *hi, int have_ranges, const char *tol_text, char notes[][NOTE_SIZE],
                         int *flat) {
  size_t k = 0;
  const size_t n = eqtune_design_dimension(d);
  for (size_t i = 0; i < n && have_ranges; i++) {
    const eqtune_variable_spec *v = eqtune_design_variable(d, i);
    char mn[40], mx[40];
    eqtune_format_real(mn, sizeof mn, v->min);
    eqtune_format_real(mx, sizeof mx, v->max);
    const int xb = at_bound(v, out->best.x[i]);
    if (xb && k < NOTE_MAX)
      snprintf(notes[k++], NOTE_SIZE, "%s: the optimum is at the %s bound %s Hz: widen the range (optimize.variables)",
               v->target, xb == AT_LOWER ? "lower" : "upper", xb == AT_LOWER ? mn : mx);
    if (lo[i] == v->min && hi[i] == v->max && !xb) {
      if (k < NOTE_MAX)
        snprintf(notes[k++], NOTE_SIZE,
                 "%s: the objective stays within %s %% over the whole range %s-%s Hz: it hardly depends on "
                 "this frequency", v->target, tol_text, mn, mx);
      continue;
    }
    if (lo[i] == v->min && xb != AT_LOWER && k < NOTE_MAX)
      snprintf(notes[k++], NOTE_SIZE, "%s: the range's low end is at the lower bound %s Hz: widen the range", v->target, mn);
    if (hi[i] == v->max && xb != AT_UPPER && k < NOTE_MAX)
      snprintf(notes[k++], NOTE_SIZE, "%s: the range's high end is at the upper bound %s Hz: widen the range", v->target, mx);
  }
  /* the other local optima the search found (1-D: the basins of the grid's minima) */
  size_t others = 0, close = 0;
  double worst = 0.0;
  for (size_t a = 1; a < out->local_optimum_count; a++) {
    if (!out->local_optima[a].feasible) continue;
    others++;
    const double rel = (out->local_optima[a].value - out->best.value) / fabs(out->best.value);
    if (rel <= 0.01) close++;
    if (rel > worst) worst = rel;
  }
  *flat = others > 0 && close == others;
  if (*flat && k < NOTE_MAX)
    snprintf(notes[k++], NOTE_SIZE,
             "the %zu other local optim%s %s within %.2g %% of the best: the objective hardly depends on "
             "the frequencies there", others, others == 1 ? "um" : "a", others == 1 ? "is" : "are", 100.0 * worst);
  return k;
}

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
  opt_fixed_points fp = {0};
  if (!lo || !hi) { rc = EXIT_FAILURE_OTHER; goto done; }
  /* The layout is fixed in tune: a conflict of the layout as given is found before searching */
  char conflicts[2048] = "";
  size_t n_conflicts = 0;
  if ((rc = opt_precheck_and_search(&os, conflicts, sizeof conflicts, &n_conflicts, &out)) != 0) goto done;
  const int feasible = out.best.feasible && n_conflicts == 0;
  /* ranges only around a feasible optimum that the search reached */
  int have_ranges = feasible && !out.interrupted;
  const tune_tolerance tol = tolerance_of(&os, out.best.value);
  const eqtune_constraint_spec limits = service_limits_of(&os);
  for (size_t i = 0; i < n && have_ranges; i++) {
    eqtune_error err;
    const eqtune_status st = eqtune_tune_range_limited(d, &os.s.problem->analysis, &os.set.objective, &limits,
                                                       out.best.x, i, tol.threshold, &cli_stop_requested,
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
  if ((rc = opt_fixed_points_at(&os, out.best.x, &fp)) != 0) goto done;
  /* an optimum set by the band edge is no recommendation (docs/model.md) */
  const int by_edge = feasible && band_edge_sets_objective(&os.set.objective, &os.s.problem->analysis, &out.best.result);
  char edge_note[WARNING_SIZE] = "";
  if (by_edge) band_edge_sentence(&bp.edge, &os.s.problem->analysis, &os.set.objective, edge_note, sizeof edge_note);
  char notes[NOTE_MAX][NOTE_SIZE];
  int flat = 0;
  char tol_text[40];
  eqtune_format_real(tol_text, sizeof tol_text, os.s.opt.tolerance_pct);
  const size_t n_notes = tune_notes(d, &out, lo, hi, have_ranges, tol_text, notes, &flat);
  const int recommendation = have_ranges && !by_edge;
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    json_writer w;
    json_init(&w, &js);
    json_write_outcome_head(&w, objective, d, &out, feasible);
    json_write_fixed_points(&w, &fp);
    json_key_number(&w, "tolerance", tol.fraction);
    json_key_string(&w, "tolerance_on", tol.on);
    json_key_number(&w, "threshold", have_ranges ? tol.threshold : NAN);
    json_key(&w, "ranges");
    if (have_ranges) {
      json_begin_object(&w);
      for (size_t i = 0; i < n; i++) {
        const eqtune_variable_spec *v = eqtune_design_variable(d, i);
        json_key(&w, v->target);
        json_begin_object(&w);
        json_key_number(&w, "recommended", out.best.x[i]);
        json_key_number(&w, "low", lo[i]);
        json_key_number(&w, "high", hi[i]);
        const int xb = at_bound(v, out.best.x[i]);
        json_key(&w, "recommended_at_bound");
        if (xb) json_string(&w, xb == AT_LOWER ? "lower" : "upper"); else json_null(&w);
        json_key_bool(&w, "low_at_bound", lo[i] == v->min);
        json_key_bool(&w, "high_at_bound", hi[i] == v->max);
        json_end_object(&w);
      }
      json_end_object(&w);
    } else {
      json_null(&w); /* no recommendation: infeasible or interrupted */
    }
    json_key_bool(&w, "recommendation", recommendation);
    json_key(&w, "band_edge");
    if (by_edge) json_string(&w, edge_note); else json_null(&w);
    json_key_bool(&w, "flat", flat);
    json_key(&w, "notes");
    json_begin_array(&w);
    for (size_t k = 0; k < n_notes; k++) json_string(&w, notes[k]);
    json_end_array(&w);
    json_write_search_tail(&w, d, &out, n_conflicts ? conflicts : NULL, &bp);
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
    if (by_edge) fprintf(m, "NOT A RECOMMENDATION: the optimum is set by the band edge: %s\n", edge_note);
    char range_head[64];
    snprintf(range_head, sizeof range_head, "%s %% range low [Hz]", tol_text);
    const record_column cols[] = {{"suspension frequency", NULL, 1, 32},
                                  {"recommended [Hz]", "%.4f", 0, 12},
                                  {range_head, "%.4f", 0, 0},
                                  {"high [Hz]", "%.4f", 0, 0}};
    record_table t;
    record_begin(&t, &o, FORMAT_TABLE, 4, cols, 0);
    write_ranges(&t, d, have_ranges ? out.best.x : NULL, lo, hi);
    record_end(&t);
    if (have_ranges && tol.exponent != 1.0)
      fprintf(m, "range: within %s %% in the weighted acceleration, i.e. %s <= %.6g (Sperling's Wz goes as "
                 "acceleration^0.3: %.3g %% in Wz)\n",
              tol_text, objective, tol.threshold, 100.0 * (tol.threshold / out.best.value - 1.0));
    else if (have_ranges && strcmp(tol.on, "acceleration") == 0)
      fprintf(m, "range: within %s %% in the weighted acceleration %s (<= %.6g m/s^2)\n", tol_text, objective,
              tol.threshold);
    for (size_t k = 0; k < n_notes; k++) fprintf(m, "note: %s\n", notes[k]);
    table_fixed_points(&o, &fp);
    fprintf(m, "%s: %.6e (as given: %.6e)\n", objective, out.best.value, out.start.value);
    if ((rc = robust_block_table(m, os.s.problem, d, out.best.x, &os.set.objective)) != 0) goto done; /* robust */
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
  opt_fixed_points_free(&fp);
  opt_design_peaks_free(&bp);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  free(lo);
  free(hi);
  eqtune_optimizer_outcome_free(&out);
  opt_end(&os);
  return rc;
}
