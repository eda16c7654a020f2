/* Parameter sweeps (include/eqtune/sweep.h): axes, the grid, and the evaluation of blocks of
 * rows on OpenMP threads.
 *
 * The sweep object is immutable after eqtune_sweep_create; eqtune_sweep_eval reads it from any
 * number of threads and writes only the caller's buffers and per-thread scratch that it
 * allocates itself, so there is nothing to lock but the record of the first failing row. */
#include "eqtune/sweep.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "eqtune/objective.h"
#include "eqtune/solver.h"
#include "util/parallel.h"

/* The slack of the range rule, in steps: START + k·STEP <= STOP + RANGE_SLACK·STEP. */
static const double RANGE_SLACK = 1e-9;

/* ---- axes ------------------------------------------------------------------------------ */

/* Parse one number that fills [p, end) exactly (surrounding blanks allowed). */
static int parse_number(const char *p, const char *end, double *out) {
  while (p < end && (*p == ' ' || *p == '\t')) p++;
  while (end > p && (end[-1] == ' ' || end[-1] == '\t')) end--;
  if (p == end) return 0;
  char buf[128];
  const size_t len = (size_t)(end - p);
  if (len >= sizeof buf) return 0;
  memcpy(buf, p, len);
  buf[len] = '\0';
  char *stop;
  errno = 0;
  const double x = strtod(buf, &stop);
  if (stop != buf + len || errno == ERANGE || !isfinite(x)) return 0;
  *out = x;
  return 1;
}

static eqtune_status parse_range(const char *text, double **values, size_t *count,
                                 eqtune_error *err) {
  const char *c1 = strchr(text, ':');
  const char *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
  if (!c1 || !c2 || strchr(c2 + 1, ':'))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "values \"%s\": expected START:STOP:STEP (three numbers, e.g. "
                            "13.5:20.5:0.5) or a list v1,v2,...",
                            text);
  double start, stop, step;
  const char *names[3] = {"START", "STOP", "STEP"};
  const char *from[3] = {text, c1 + 1, c2 + 1};
  const char *to[3] = {c1, c2, c2 + 1 + strlen(c2 + 1)};
  double *dst[3] = {&start, &stop, &step};
  for (int k = 0; k < 3; k++)
    if (!parse_number(from[k], to[k], dst[k]))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "values \"%s\": %s \"%.*s\" is not a finite number, expected "
                              "START:STOP:STEP",
                              text, names[k], (int)(to[k] - from[k]), from[k]);
  if (!(step > 0))
    return eqtune_error_set(err, EQTUNE_EINVAL, "values \"%s\": STEP %g, expected STEP > 0",
                            text, step);
  if (!(start <= stop))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "values \"%s\": START %g > STOP %g, expected START <= STOP", text,
                            start, stop);
  /* Count first, in double, so that an absurd range is refused before anything is sized. */
  const double q = (stop - start) / step;
  if (!(q < (double)EQTUNE_SWEEP_MAX_AXIS_VALUES))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "values \"%s\": more than %d values, expected at most %d per axis",
                            text, EQTUNE_SWEEP_MAX_AXIS_VALUES, EQTUNE_SWEEP_MAX_AXIS_VALUES);
  const double limit = stop + RANGE_SLACK * step;
  size_t n = (size_t)floor(q + RANGE_SLACK) + 1;
  /* The estimate can be off by one in rounding: settle it by the rule itself. */
  while (n <= EQTUNE_SWEEP_MAX_AXIS_VALUES && start + (double)n * step <= limit) n++;
  while (n > 1 && start + (double)(n - 1) * step > limit) n--;
  if (n > EQTUNE_SWEEP_MAX_AXIS_VALUES)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "values \"%s\": %zu values, expected at most %d per axis", text, n,
                            EQTUNE_SWEEP_MAX_AXIS_VALUES);
  double *v = malloc(n * sizeof *v);
  if (!v) return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
  for (size_t k = 0; k < n; k++) {
    const double x = start + (double)k * step; /* from k, never accumulated */
    v[k] = x > stop ? stop : x;                /* rounding past STOP is STOP itself */
  }
  *values = v;
  *count = n;
  return EQTUNE_OK;
}

static eqtune_status parse_values_list(const char *text, double **values, size_t *count,
                                       eqtune_error *err) {
  size_t n = 1;
  for (const char *p = text; *p; p++) n += *p == ',';
  if (n > EQTUNE_SWEEP_MAX_AXIS_VALUES)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "values: %zu values listed, expected at most %d per axis", n,
                            EQTUNE_SWEEP_MAX_AXIS_VALUES);
  double *v = malloc(n * sizeof *v);
  if (!v) return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
  const char *p = text;
  for (size_t k = 0; k < n; k++) {
    const char *comma = strchr(p, ',');
    const char *end = comma ? comma : p + strlen(p);
    if (!parse_number(p, end, &v[k])) {
      const int len = (int)(end - p);
      eqtune_status st = eqtune_error_set(
          err, EQTUNE_EINVAL,
          "values \"%.200s\": item %zu \"%.*s\" is not a finite number, expected a list "
          "v1,v2,... or START:STOP:STEP",
          text, k + 1, len > 100 ? 100 : len, p);
      free(v);
      return st;
    }
    p = end + 1;
  }
  *values = v;
  *count = n;
  return EQTUNE_OK;
}

eqtune_status eqtune_sweep_values_parse(const char *text, double **values, size_t *count,
                                        eqtune_error *err) {
  if (!text || !values || !count)
    return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: NULL argument");
  if (!text[0])
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "values \"\": expected START:STOP:STEP or a list v1,v2,...");
  return strchr(text, ':') ? parse_range(text, values, count, err)
                           : parse_values_list(text, values, count, err);
}

eqtune_status eqtune_sweep_axis_parse(const char *text, eqtune_sweep_axis *axis,
                                      eqtune_error *err) {
  if (!text || !axis) return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: NULL argument");
  const char *eq = strchr(text, '=');
  if (!eq)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "found \"%.200s\", expected TARGET=START:STOP:STEP or "
                            "TARGET=v1,v2,... (e.g. eq1.position_m=13.5:20.5:0.5)",
                            text);
  const size_t len = (size_t)(eq - text);
  if (len == 0)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "found \"%.200s\": no target before '=', expected TARGET=VALUES "
                            "with TARGET like eq1.position_m or *.frequency_Hz",
                            text);
  if (len >= EQTUNE_SWEEP_TARGET_SIZE)
    return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%.60s...\": longer than %d characters",
                            text, EQTUNE_SWEEP_TARGET_SIZE - 1);
  double *v;
  size_t n;
  eqtune_status st = eqtune_sweep_values_parse(eq + 1, &v, &n, err);
  if (st != EQTUNE_OK) return st;
  memset(axis, 0, sizeof *axis);
  memcpy(axis->target, text, len);
  axis->target[len] = '\0';
  axis->values = v;
  axis->count = n;
  return EQTUNE_OK;
}

void eqtune_sweep_axis_free(eqtune_sweep_axis *axis) {
  if (!axis) return;
  free(axis->values);
  memset(axis, 0, sizeof *axis);
}

/* ---- the sweep --------------------------------------------------------------------------- */

struct eqtune_sweep {
  eqtune_design *design;       /* one variable per axis, over the base vehicle (owned copy) */
  eqtune_analysis analysis;
  int has_constraints;
  eqtune_constraint_spec constraints; /* keep_out_m points to keep_out (owned) */
  double (*keep_out)[2];
  size_t constraint_count;     /* for the base vehicle's unit count */
  size_t axis_count;
  eqtune_sweep_axis axes[EQTUNE_SWEEP_MAX_AXES]; /* values owned */
  size_t stride[EQTUNE_SWEEP_MAX_AXES];
  size_t rows;
  size_t at_count;
  double *at_m;                /* [at_count] */
  size_t grid_count;
  double *grid_Hz;             /* the band grid, for the --at maxima */
  int has_objective;
  eqtune_objective_spec objective;
};

eqtune_sweep_spec eqtune_sweep_spec_default(void) {
  eqtune_sweep_spec s;
  memset(&s, 0, sizeof s);
  return s;
}

void eqtune_sweep_destroy(eqtune_sweep *sw) {
  if (!sw) return;
  eqtune_design_destroy(sw->design);
  free(sw->keep_out);
  for (size_t a = 0; a < EQTUNE_SWEEP_MAX_AXES; a++) free(sw->axes[a].values);
  free(sw->at_m);
  free(sw->grid_Hz);
  free(sw);
}

/* Axis a at `value` with everything else as in the base: is the vehicle valid? The vehicle
 * rules (model.h) bound each field to an interval (> 0, >= 0, within [0, L]), and no two axes
 * set the same field, so checking every axis at its lowest and highest value alone checks
 * every row. */
static eqtune_status check_axis_value(const eqtune_sweep *sw, size_t a, double value,
                                      eqtune_equipment *equipment, eqtune_error *err) {
  const eqtune_vehicle *base = eqtune_design_base(sw->design);
  eqtune_vehicle v = *base;
  if (base->equipment_count)
    memcpy(equipment, base->equipment, base->equipment_count * sizeof *equipment);
  v.equipment = equipment;
  size_t nu;
  const size_t *units = eqtune_design_units(sw->design, a, &nu);
  const eqtune_param p = eqtune_design_param(sw->design, a);
  for (size_t k = 0; k < nu; k++) eqtune_equipment_set_param(&equipment[units[k]], p, value);
  eqtune_issue is;
  if (!eqtune_vehicle_check(&v, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": value %.17g: %s: found %s, expected %s",
                            sw->axes[a].target, value, is.key, is.found, is.expected);
  return EQTUNE_OK;
}

/* Validate the base vehicle and analysis the way a row will use them (model, workspace). */
static eqtune_status check_base(const eqtune_sweep_spec *spec, eqtune_error *err) {
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  eqtune_status st = eqtune_model_create(spec->vehicle, &m, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_ws_create(m, spec->analysis, &ws, err);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}

/* The spec's own shape: arguments, axis count, each axis's target and values. */
static eqtune_status check_spec(const eqtune_sweep_spec *spec, eqtune_sweep **out,
                                eqtune_error *err) {
  if (!spec || !out || !spec->vehicle || !spec->analysis || (spec->axis_count && !spec->axes) ||
      (spec->at_count && !spec->at_m))
    return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: NULL argument");
  if (spec->axis_count < 1 || spec->axis_count > EQTUNE_SWEEP_MAX_AXES)
    return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: %zu varied targets, expected 1 to %d",
                            spec->axis_count, EQTUNE_SWEEP_MAX_AXES);
  for (size_t a = 0; a < spec->axis_count; a++) {
    const eqtune_sweep_axis *ax = &spec->axes[a];
    if (!memchr(ax->target, '\0', sizeof ax->target) || !ax->target[0])
      return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: axis %zu has no target", a + 1);
    if (ax->count < 1 || ax->count > EQTUNE_SWEEP_MAX_AXIS_VALUES || !ax->values)
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "target \"%s\": %zu values, expected 1 to %d", ax->target,
                              ax->count, EQTUNE_SWEEP_MAX_AXIS_VALUES);
  }
  return EQTUNE_OK;
}

/* Axes: copy, find their ranges lo[a], hi[a] and the design variable of each (the design wants
 * bounds; they are not used to clip). */
static eqtune_status copy_axes(eqtune_sweep *sw, const eqtune_sweep_spec *spec,
                               eqtune_variable_spec *vars, double *lo, double *hi,
                               eqtune_error *err) {
  for (size_t a = 0; a < sw->axis_count; a++) {
    const eqtune_sweep_axis *ax = &spec->axes[a];
    sw->axes[a] = *ax;
    sw->axes[a].values = malloc(ax->count * sizeof *ax->values);
    if (!sw->axes[a].values) return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
    lo[a] = hi[a] = ax->values[0];
    for (size_t k = 0; k < ax->count; k++) {
      const double x = ax->values[k];
      if (!isfinite(x))
        return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": value %zu is not finite",
                                ax->target, k + 1);
      sw->axes[a].values[k] = x;
      if (x < lo[a]) lo[a] = x;
      if (x > hi[a]) hi[a] = x;
    }
    memset(&vars[a], 0, sizeof vars[a]);
    memcpy(vars[a].target, ax->target, sizeof vars[a].target);
    vars[a].min = lo[a];
    vars[a].max = hi[a];
    if (!(hi[a] > lo[a])) { /* one value: any finite bounds around it */
      if (lo[a] > -DBL_MAX) vars[a].min = nextafter(lo[a], -INFINITY);
      else vars[a].max = nextafter(hi[a], INFINITY);
    }
  }
  return EQTUNE_OK;
}

/* The grid: row-major, last axis fastest; refuse more than EQTUNE_SWEEP_MAX_ROWS points. */
static eqtune_status size_grid(eqtune_sweep *sw, eqtune_error *err) {
  sw->rows = 1;
  for (size_t a = sw->axis_count; a-- > 0;) {
    sw->stride[a] = sw->rows;
    if (sw->axes[a].count > EQTUNE_SWEEP_MAX_ROWS / sw->rows) {
      char sizes[160] = "";
      size_t used = 0;
      for (size_t b = 0; b < sw->axis_count && used < sizeof sizes; b++) {
        const int w = snprintf(sizes + used, sizeof sizes - used, "%s%zu", b ? " x " : "",
                               sw->axes[b].count);
        if (w < 0) break;
        used += (size_t)w;
      }
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "the grid has more than %d points (%s), expected at most %d",
                              EQTUNE_SWEEP_MAX_ROWS, sizes, EQTUNE_SWEEP_MAX_ROWS);
    }
    sw->rows *= sw->axes[a].count;
  }
  return EQTUNE_OK;
}

/* No two axes may set the same parameter of the same unit (frequency_Hz and stiffness_N_m are
 * one spring): the later would silently win. */
static eqtune_status check_distinct_axes(const eqtune_sweep *sw, const eqtune_vehicle *base,
                                         eqtune_error *err) {
  for (size_t a = 0; a < sw->axis_count; a++)
    for (size_t b = a + 1; b < sw->axis_count; b++) {
      if (!eqtune_param_same_property(eqtune_design_param(sw->design, a),
                                      eqtune_design_param(sw->design, b)))
        continue;
      size_t na, nb;
      const size_t *ua = eqtune_design_units(sw->design, a, &na);
      const size_t *ub = eqtune_design_units(sw->design, b, &nb);
      for (size_t i = 0; i < na; i++)
        for (size_t j = 0; j < nb; j++)
          if (ua[i] == ub[j])
            return eqtune_error_set(
                err, EQTUNE_EINVAL,
                "targets \"%s\" and \"%s\" both set %s.%s, expected each parameter of a unit "
                "varied by one target only",
                sw->axes[a].target, sw->axes[b].target, base->equipment[ua[i]].name,
                eqtune_param_name(eqtune_design_param(sw->design, a)));
    }
  return EQTUNE_OK;
}

/* Every value must give a valid vehicle (see check_axis_value for why two per axis do). */
static eqtune_status check_axis_ranges(const eqtune_sweep *sw, const eqtune_vehicle *base,
                                       const double *lo, const double *hi, eqtune_error *err) {
  eqtune_equipment *scratch =
      malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *scratch);
  if (!scratch) return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
  eqtune_status st = EQTUNE_OK;
  for (size_t a = 0; a < sw->axis_count && st == EQTUNE_OK; a++)
    if ((st = check_axis_value(sw, a, lo[a], scratch, err)) == EQTUNE_OK)
      st = check_axis_value(sw, a, hi[a], scratch, err);
  free(scratch);
  return st;
}

/* The --at points (on the body) and the band grid their maxima are taken over. */
static eqtune_status copy_at_points(eqtune_sweep *sw, const eqtune_sweep_spec *spec, double L,
                                    eqtune_error *err) {
  sw->at_count = spec->at_count;
  if (!sw->at_count) return EQTUNE_OK;
  sw->at_m = malloc(sw->at_count * sizeof *sw->at_m);
  sw->grid_count = eqtune_band_grid(sw->analysis.band_Hz, sw->analysis.step_Hz, NULL);
  sw->grid_Hz = malloc(sw->grid_count * sizeof *sw->grid_Hz);
  if (!sw->at_m || !sw->grid_Hz)
    return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
  for (size_t k = 0; k < sw->at_count; k++) {
    const double x = spec->at_m[k];
    if (!(x >= 0.0 && x <= L))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "response position %g m, expected a position on the body (0 to %g m)",
                              x, L);
    sw->at_m[k] = x;
  }
  eqtune_band_grid(sw->analysis.band_Hz, sw->analysis.step_Hz, sw->grid_Hz);
  return EQTUNE_OK;
}

/* The objective, and the constraints as a deep copy (keep-out zones are borrowed by the spec
 * type). */
static eqtune_status copy_objective_constraints(eqtune_sweep *sw, const eqtune_sweep_spec *spec,
                                                const eqtune_vehicle *base, eqtune_error *err) {
  if (spec->objective) {
    if (!eqtune_objective_kind_info_of(spec->objective->kind))
      return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: unknown objective kind %d",
                              (int)spec->objective->kind);
    sw->has_objective = 1;
    sw->objective = *spec->objective;
  }
  if (!spec->constraints) return EQTUNE_OK;
  sw->has_constraints = 1;
  sw->constraints = *spec->constraints;
  const size_t nz = spec->constraints->keep_out_m ? spec->constraints->keep_out_count : 0;
  sw->constraints.keep_out_count = nz;
  sw->constraints.keep_out_m = NULL;
  if (nz) {
    sw->keep_out = malloc(nz * sizeof *sw->keep_out);
    if (!sw->keep_out) return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
    memcpy(sw->keep_out, spec->constraints->keep_out_m, nz * sizeof *sw->keep_out);
    sw->constraints.keep_out_m = (const double (*)[2])sw->keep_out;
  }
  sw->constraint_count = eqtune_constraint_count(&sw->constraints, base->equipment_count);
  return EQTUNE_OK;
}

eqtune_status eqtune_sweep_create(const eqtune_sweep_spec *spec, eqtune_sweep **out,
                                  eqtune_error *err) {
  eqtune_status st = check_spec(spec, out, err);
  if (st == EQTUNE_OK) st = check_base(spec, err);
  if (st != EQTUNE_OK) return st;

  eqtune_sweep *sw = calloc(1, sizeof *sw);
  if (!sw) return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
  const eqtune_vehicle *base = spec->vehicle;
  eqtune_variable_spec vars[EQTUNE_SWEEP_MAX_AXES];
  double lo[EQTUNE_SWEEP_MAX_AXES], hi[EQTUNE_SWEEP_MAX_AXES];
  sw->axis_count = spec->axis_count;
  sw->analysis = *spec->analysis;
  if ((st = copy_axes(sw, spec, vars, lo, hi, err)) != EQTUNE_OK ||
      (st = size_grid(sw, err)) != EQTUNE_OK ||
      (st = eqtune_design_create(base, sw->axis_count, vars, &sw->design, err)) != EQTUNE_OK ||
      (st = check_distinct_axes(sw, base, err)) != EQTUNE_OK ||
      (st = check_axis_ranges(sw, base, lo, hi, err)) != EQTUNE_OK ||
      (st = copy_at_points(sw, spec, base->body.length_m, err)) != EQTUNE_OK ||
      (st = copy_objective_constraints(sw, spec, base, err)) != EQTUNE_OK) {
    eqtune_sweep_destroy(sw);
    return st;
  }
  *out = sw;
  return EQTUNE_OK;
}

size_t eqtune_sweep_row_count(const eqtune_sweep *sw) { return sw->rows; }
size_t eqtune_sweep_axis_count(const eqtune_sweep *sw) { return sw->axis_count; }
const eqtune_sweep_axis *eqtune_sweep_axis_at(const eqtune_sweep *sw, size_t a) {
  return a < sw->axis_count ? &sw->axes[a] : NULL;
}
size_t eqtune_sweep_at_count(const eqtune_sweep *sw) { return sw->at_count; }
const double *eqtune_sweep_at_points(const eqtune_sweep *sw) { return sw->at_m; }
int eqtune_sweep_has_constraints(const eqtune_sweep *sw) { return sw->has_constraints; }

void eqtune_sweep_row_decode(const eqtune_sweep *sw, size_t row, size_t *idx, double *values) {
  for (size_t a = 0; a < sw->axis_count; a++) {
    const size_t k = (row / sw->stride[a]) % sw->axes[a].count;
    if (idx) idx[a] = k;
    if (values) values[a] = sw->axes[a].values[k];
  }
}

int eqtune_sweep_threads(int threads) {
#ifdef _OPENMP
  if (threads > 0) return threads;
  const int p = omp_get_num_procs();
  return p > 0 ? p : 1;
#else
  (void)threads;
  return 1;
#endif
}

/* ---- evaluation -------------------------------------------------------------------------- */

/* What one thread needs besides the sweep: allocated once per eqtune_sweep_eval call. */
typedef struct {
  eqtune_equipment *equipment;       /* [equipment_count] */
  eqtune_constraint_value *constraints; /* [constraint_count] */
  double *h_reim;                    /* [2·at_count] */
} scratch;

/* Name a failing row in its error: "row 17 (eq1.position_m = 15.5, ...): ...". */
static eqtune_status row_error(const eqtune_sweep *sw, const eqtune_sweep_row *row,
                               const eqtune_error *inner, eqtune_status st, eqtune_error *err) {
  char where[256];
  size_t used = 0;
  for (size_t a = 0; a < sw->axis_count && used < sizeof where; a++) {
    const int w = snprintf(where + used, sizeof where - used, "%s%.60s = %.17g", a ? ", " : "",
                           sw->axes[a].target, row->values[a]);
    if (w < 0) break;
    used += (size_t)w;
  }
  return eqtune_error_set(err, st, "row %zu (%s): %.*s", row->index, where, 240, inner->msg);
}

/* Evaluate one row into *row and at[at_count]. Depends on nothing but the row index. */
static eqtune_status eval_row(const eqtune_sweep *sw, size_t i, eqtune_sweep_row *row,
                              eqtune_sweep_at *at, const scratch *sc, eqtune_error *err) {
  memset(row, 0, sizeof *row); /* padding too: rows compare with memcmp */
  row->violated_first = -1;
  row->index = i;
  eqtune_sweep_row_decode(sw, i, NULL, row->values);
  eqtune_vehicle v;
  eqtune_design_apply(sw->design, row->values, &v, sc->equipment);

  eqtune_error e;
  eqtune_error_clear(&e);
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  eqtune_solver *solver = NULL;
  eqtune_envelope_summary r;
  /* the steps of eqtune_objective_evaluate, keeping the model for the --at solver; with an
   * objective, eqtune_objective_evaluate itself (its kind may need more than the envelope) */
  eqtune_status st = eqtune_model_create(&v, &m, &e);
  row->objective = NAN;
  if (st == EQTUNE_OK && sw->has_objective)
    st = eqtune_objective_evaluate(&v, &sw->analysis, &sw->objective, &row->objective, &r, &e);
  else if (st == EQTUNE_OK) {
    st = eqtune_envelope_ws_create(m, &sw->analysis, &ws, &e);
    if (st == EQTUNE_OK) st = eqtune_envelope_summarize(ws, &r, NULL, &e);
  }
  if (st == EQTUNE_OK) {
    row->result = r;
    row->feasible = 1;
    row->violated_first = -1;
    row->violated_count = 0;
    if (sw->has_constraints) {
      eqtune_constraints_eval(&sw->constraints, &v, sc->constraints);
      row->feasible = eqtune_constraints_satisfied(sw->constraint_count, sc->constraints);
      /* which ones failed, for a reader of the row */
      for (size_t k = 0; k < sw->constraint_count; k++)
        if (!eqtune_constraints_satisfied(1, &sc->constraints[k])) {
          if (row->violated_count++ == 0) row->violated_first = (long)k;
        }
    }
  }
  if (st == EQTUNE_OK && sw->at_count) {
    st = eqtune_solver_create(m, sw->at_count, sw->at_m, &solver, &e);
    for (size_t j = 0; st == EQTUNE_OK && j < sw->grid_count; j++) {
      st = eqtune_solver_frf(solver, sw->grid_Hz[j], sw->analysis.quantity, sc->h_reim, &e);
      for (size_t k = 0; st == EQTUNE_OK && k < sw->at_count; k++) {
        const double mag = hypot(sc->h_reim[2 * k], sc->h_reim[2 * k + 1]);
        if (j == 0 || mag > at[k].max) {
          at[k].max = mag;
          at[k].frequency_Hz = sw->grid_Hz[j];
        }
      }
    }
  }
  eqtune_solver_destroy(solver);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  if (st != EQTUNE_OK) return row_error(sw, row, &e, st, err);
  return EQTUNE_OK;
}

/* The rows [i0, i1) of one eqtune_sweep_eval call as jobs of eqt_parallel_for: job j is row
 * i0 + j, with thread t's slice of the scratch. */
typedef struct {
  const eqtune_sweep *sw;
  size_t i0;
  size_t ne, nc, na;                 /* scratch slice sizes (ne, nc at least 1), at_count */
  eqtune_equipment *eq_all;
  eqtune_constraint_value *c_all;
  double *h_all;
  eqtune_sweep_row *rows;
  eqtune_sweep_at *at;
} eval_job;

static eqtune_status eval_job_run(void *user, size_t j, size_t t, eqtune_error *err) {
  const eval_job *jb = user;
  const scratch sc = {jb->eq_all + t * jb->ne, jb->c_all + t * jb->nc,
                      jb->h_all + t * 2 * (jb->na ? jb->na : 1)};
  return eval_row(jb->sw, jb->i0 + j, &jb->rows[j], jb->na ? &jb->at[j * jb->na] : NULL, &sc,
                  err);
}

eqtune_status eqtune_sweep_eval(const eqtune_sweep *sw, size_t i0, size_t i1, int threads,
                                eqtune_sweep_row *rows, eqtune_sweep_at *at, eqtune_error *err) {
  if (!sw) return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: NULL argument");
  if (i0 > i1 || i1 > sw->rows)
    return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: rows [%zu, %zu) outside the grid of %zu",
                            i0, i1, sw->rows);
  if (i0 == i1) return EQTUNE_OK;
  if (!rows || (sw->at_count && !at))
    return eqtune_error_set(err, EQTUNE_EINVAL, "sweep: NULL output buffer");
  size_t nt = (size_t)eqtune_sweep_threads(threads);
  if (nt > i1 - i0) nt = i1 - i0;
  if (nt < 1) nt = 1;

  const size_t ne = eqtune_design_base(sw->design)->equipment_count;
  const size_t nc = sw->constraint_count;
  const size_t na = sw->at_count;
  eqtune_equipment *eq_all = malloc(nt * (ne ? ne : 1) * sizeof *eq_all);
  eqtune_constraint_value *c_all = malloc(nt * (nc ? nc : 1) * sizeof *c_all);
  double *h_all = malloc(nt * 2 * (na ? na : 1) * sizeof *h_all);
  if (!eq_all || !c_all || !h_all) {
    free(eq_all);
    free(c_all);
    free(h_all);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "sweep: out of memory");
  }

  /* The lowest failing row reports: the message does not depend on the scheduling. */
  eval_job jb = {sw, i0, ne ? ne : 1, nc ? nc : 1, na, eq_all, c_all, h_all, rows, at};
  const eqtune_status st = eqt_parallel_for(i1 - i0, nt, eval_job_run, &jb, NULL, err);
  free(eq_all);
  free(c_all);
  free(h_all);
  return st;
}
