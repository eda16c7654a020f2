/* eqtune tune: recommended suspension frequencies for the layout as given, with the range
 * around each within which the objective stays within a tolerance (--tolerance, default 5 %)
 * of the optimum, and what the recommendation means: range ends and optima at a variable's
 * bound, an objective that hardly depends on the frequencies, an optimum set by the band edge. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"
#include "util/format.h"

/* tune's own options */
typedef struct {
  double tolerance_pct; /* --tolerance PCT: the recommended range, % (default 5) */
} tune_options;

static const cli_option TOLERANCE = {
    "tolerance", 1, own_real, offsetof(tune_options, tolerance_pct), 0, 100,
    "a percentage of the objective, more than 0 and at most 100",
    "  --tolerance PCT        the recommended range: the objective within PCT % of the optimum\n"
    "                         (default 5; comfort indices: PCT % in the underlying acceleration)\n"};

static const cli_option *const OPTIONS[] = {&TOLERANCE, &opt_report_option, &opt_threads_option, NULL};
const command_info tune_info = {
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
    OPTIONS, NULL};

/* How the tolerance is applied: on the objective, or for Sperling's Wz (mean square to the power
 * 0.15: Wz goes as the acceleration to the power 0.3, docs/comfort.md) on the weighted
 * acceleration, so that the range means the same rise in acceleration for every index. */
typedef struct {
  double fraction;   /* --tolerance / 100 */
  double exponent;   /* the objective goes as (what the tolerance is on)^exponent */
  const char *on;    /* "objective" or "acceleration" */
  double threshold;  /* the objective's largest value inside the range */
} tune_tolerance;

static tune_tolerance tolerance_of(const opt_session *os, double tolerance_pct, double best) {
  tune_tolerance t = {tolerance_pct / 100.0, 1.0, "objective", NAN};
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
  only.cases = c->cases;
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
    eqt_format_real(mn, sizeof mn, v->min);
    eqt_format_real(mx, sizeof mx, v->max);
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

/* What tune reports beyond the search (opt_searched first: opt_report_best takes it). */
typedef struct {
  opt_searched r;
  const eqtune_design *d;
  double *lo, *hi;   /* each variable's recommended range */
  int have_ranges;   /* only around a feasible optimum that the search reached */
  tune_tolerance tol;
  char tol_text[40];
  char notes[NOTE_MAX][NOTE_SIZE];
  size_t n_notes;
  int flat;
} tune_result;

/* The range of every variable around the optimum, then the notes. 0 or the exit status. */
static int tune_ranges(opt_session *os, const tune_options *own, tune_result *z) {
  const size_t n = eqtune_design_dimension(z->d);
  eqtune_optimizer_outcome *out = &z->r.out;
  z->lo = calloc(n ? n : 1, sizeof *z->lo);
  z->hi = calloc(n ? n : 1, sizeof *z->hi);
  if (!z->lo || !z->hi) return EXIT_FAILURE_OTHER;
  z->have_ranges = z->r.feasible && !out->interrupted;
  z->tol = tolerance_of(os, own->tolerance_pct, out->best.value);
  const eqtune_constraint_spec limits = service_limits_of(os);
  for (size_t i = 0; i < n && z->have_ranges; i++) {
    eqtune_error err;
    const eqtune_status st =
        eqtune_tune_range_limited(z->d, &os->s.problem->analysis, &os->set.objective, &limits, out->best.x, i,
                                  z->tol.threshold, &cli_stop_requested, &z->lo[i], &z->hi[i], &err);
    if (st == EQTUNE_EINTERRUPTED) {
      out->interrupted = 1;
      z->have_ranges = 0;
    } else if (st != EQTUNE_OK) {
      error_msg("%s: %s", os->s.problem->path, err.msg);
      return EXIT_FAILURE_OTHER;
    }
  }
  eqt_format_real(z->tol_text, sizeof z->tol_text, own->tolerance_pct);
  z->n_notes = tune_notes(z->d, out, z->lo, z->hi, z->have_ranges, z->tol_text, z->notes, &z->flat);
  return opt_fixed_points_at(os, out->best.x, &z->r.fixed_points);
}

/* "ranges": {TARGET: {"recommended", "low", "high", "recommended_at_bound", "low_at_bound",
 * "high_at_bound"}, ...}, or null without a recommendation (infeasible or interrupted) */
static void json_write_ranges(json_writer *w, const tune_result *z) {
  json_key(w, "ranges");
  if (!z->have_ranges) {
    json_null(w);
    return;
  }
  json_begin_object(w);
  for (size_t i = 0; i < eqtune_design_dimension(z->d); i++) {
    const eqtune_variable_spec *v = eqtune_design_variable(z->d, i);
    json_key(w, v->target);
    json_begin_object(w);
    json_key_number(w, "recommended", z->r.out.best.x[i]);
    json_key_number(w, "low", z->lo[i]);
    json_key_number(w, "high", z->hi[i]);
    const int xb = at_bound(v, z->r.out.best.x[i]);
    json_key(w, "recommended_at_bound");
    if (xb) json_string(w, xb == AT_LOWER ? "lower" : "upper");
    else json_null(w);
    json_key_bool(w, "low_at_bound", z->lo[i] == v->min);
    json_key_bool(w, "high_at_bound", z->hi[i] == v->max);
    json_end_object(w);
  }
  json_end_object(w);
}

static void tune_json(json_writer *w, const void *result) {
  const tune_result *z = result;
  json_write_outcome_head(w, z->r.objective, z->d, &z->r.out, z->r.feasible);
  json_write_fixed_points(w, &z->r.fixed_points);
  json_key_number(w, "tolerance", z->tol.fraction);
  json_key_string(w, "tolerance_on", z->tol.on);
  json_key_number(w, "threshold", z->have_ranges ? z->tol.threshold : NAN);
  json_write_ranges(w, z);
  json_key_bool(w, "recommendation", z->have_ranges && !z->r.by_edge);
  json_write_band_edge(w, &z->r);
  json_key_bool(w, "flat", z->flat);
  json_key(w, "notes");
  json_begin_array(w);
  for (size_t k = 0; k < z->n_notes; k++) json_string(w, z->notes[k]);
  json_end_array(w);
  json_write_search_tail(w, z->d, &z->r.out, z->r.n_conflicts ? z->r.conflicts : NULL, &z->r.peaks);
  json_write_algorithm(w, &z->r);
}

/* The ranges as a table for people, what the range is in, and the notes. */
static void tune_table_ranges(output *o, const tune_result *z) {
  FILE *m = o->mem;
  char range_head[64];
  snprintf(range_head, sizeof range_head, "%s %% range low [Hz]", z->tol_text);
  const record_column cols[] = {{"suspension frequency", NULL, 1, 32},
                                {"recommended [Hz]", "%.4f", 0, 12},
                                {range_head, "%.4f", 0, 0},
                                {"high [Hz]", "%.4f", 0, 0}};
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 4, cols, 0);
  write_ranges(&t, z->d, z->have_ranges ? z->r.out.best.x : NULL, z->lo, z->hi);
  record_end(&t);
  if (z->have_ranges && z->tol.exponent != 1.0)
    fprintf(m, "range: within %s %% in the weighted acceleration, i.e. %s <= %.6g (Sperling's Wz goes as "
               "acceleration^0.3: %.3g %% in Wz)\n",
            z->tol_text, z->r.objective, z->tol.threshold, 100.0 * (z->tol.threshold / z->r.out.best.value - 1.0));
  else if (z->have_ranges && strcmp(z->tol.on, "acceleration") == 0)
    fprintf(m, "range: within %s %% in the weighted acceleration %s (<= %.6g m/s^2)\n", z->tol_text,
            z->r.objective, z->tol.threshold);
  for (size_t k = 0; k < z->n_notes; k++) fprintf(m, "note: %s\n", z->notes[k]);
}

static int tune_records(output *o, output_format format, const void *result) {
  const tune_result *z = result;
  const eqtune_optimizer_outcome *out = &z->r.out;
  if (format == FORMAT_CSV) {
    static const record_column cols[] = {{"target", NULL, 1, 0}, {"recommended", NULL, 0, 0},
                                         {"low", NULL, 0, 0}, {"high", NULL, 0, 0}};
    record_table t;
    record_begin(&t, o, FORMAT_CSV, 4, cols, 1);
    write_ranges(&t, z->d, z->have_ranges ? out->best.x : NULL, z->lo, z->hi);
    record_end(&t);
    return 0;
  }
  FILE *m = o->mem;
  fprintf(m, "# eqtune tune %s: objective %s, %zu evaluations%s\n", z->r.path, z->r.objective, out->evaluations,
          out->interrupted ? " (INTERRUPTED: no recommendation)" : "");
  if (!z->r.feasible) {
    fputs("NO RECOMMENDATION: the layout as given violates its constraints\n", m);
    if (z->r.n_conflicts) fprintf(m, "conflicts: %s\n", z->r.conflicts);
  }
  if (z->r.by_edge) fprintf(m, "NOT A RECOMMENDATION: the optimum is set by the band edge: %s\n", z->r.edge_note);
  tune_table_ranges(o, z);
  table_fixed_points(o, &z->r.fixed_points);
  fprintf(m, "%s: %.6e (as given: %.6e)\n", z->r.objective, out->best.value, out->start.value);
  table_peak_line(m, "as given", &out->start.result);
  table_peak_line(m, "tuned", &out->best.result);
  table_design_peaks(o, &z->r.peaks, &out->best.result);
  const int rc = table_mounts_at(o, z->d, out->best.x, "tuned");
  if (rc != 0) return rc;
  if (!z->r.feasible) table_constraints(o, out->constraint_count, out->constraints);
  return 0;
}

static void tune_infeasible(const char *path, const void *result) {
  opt_say_infeasible(path, result, "no design satisfies the constraints; the layout as given");
}

int cmd_tune(int argc, char **argv) {
  opt_session os;
  tune_options own = {.tolerance_pct = 5.0};
  int rc = opt_begin(&os, argc, argv, &tune_info, 1, &own);
  if (rc >= 0) return rc;
  /* the layout is fixed in tune: a conflict of the layout as given is found before searching */
  tune_result z = {.d = os.design};
  if ((rc = opt_search_and_judge(&os, &z.r)) == 0 && (rc = tune_ranges(&os, &own, &z)) == 0) {
    const opt_emit e = opt_emit_of_search(&z.r, &z, tune_json, tune_records,
                                          "no recommendation (the output shows the best design so far)",
                                          tune_infeasible);
    rc = opt_emit_result(&os, &e);
  }
  free(z.lo);
  free(z.hi);
  opt_searched_free(&z.r);
  opt_end(&os);
  return rc;
}
