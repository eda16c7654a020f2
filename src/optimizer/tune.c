/* The range of one design variable around an optimum within which the objective stays below a
 * threshold (the tolerance range of `eqtune tune`, and Problem.tune() of the Python binding):
 * from the optimum toward each bound in steps of 2 % of the variable's range until the objective
 * exceeds the threshold or a service limit stops holding, then bisection to 1e-3 of the range. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/optimizer.h"
#include "eqtune/robust.h"
#include "objective/objective_internal.h"

/* Objective with variable i set to v, the others at x (y, eq: caller's scratch); +inf where a
 * service limit of `limits` (NULL: none) fails, the stroke from the objective's own comfort pass
 * when it has one. */
static eqtune_status eval_at(const eqtune_design *d, const eqtune_analysis *an,
                             const eqtune_objective_spec *obj, const eqtune_constraint_spec *limits,
                             const double *x, size_t i, double v, double *y, eqtune_equipment *eq,
                             double *value, eqtune_error *err) {
  const size_t n = eqtune_design_dimension(d);
  memcpy(y, x, n * sizeof *y);
  y[i] = v;
  eqtune_vehicle veh;
  eqtune_design_apply(d, y, &veh, eq);
  if (!limits || !eqtune_constraints_have_service_limits(limits))
    return eqtune_objective_evaluate(&veh, an, obj, value, NULL, err);
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(obj->kind);
  const eqtune_objective_spec *pass = k && (k->needs & EQTUNE_NEEDS_COMFORT) ? obj
                                      : !isnan(limits->max_mount_stroke_mm) ? &limits->stroke_settings
                                                                            : NULL;
  eqtune_objective_evaluation ev;
  eqtune_status st = eqtune_objective_evaluate_all(&veh, an, pass, &ev, NULL, 0, NULL, err);
  if (st == EQTUNE_OK) st = eqtune_objective_robust(obj->robust, &veh, &ev, err); /* robust */
  if (st != EQTUNE_OK) return st;
  /* equal to eqtune_objective_evaluate's value bit for bit (objective.h) */
  *value = eqtune_objective_value_of(obj, &ev);
  eqtune_constraint_value c[3];
  eqtune_constraints_eval_with(limits, &veh, &ev, c);
  if (!eqtune_constraints_satisfied(eqtune_constraint_count(limits, veh.equipment_count), c)) *value = INFINITY;
  return EQTUNE_OK;
}

/* The edge on one side: the last v (from x[i] toward `limit`) with f(v) <= threshold. */
static eqtune_status band_edge(const eqtune_design *d, const eqtune_analysis *an,
                               const eqtune_objective_spec *obj, const eqtune_constraint_spec *limits,
                               const double *x, size_t i,
                               double limit, double threshold, volatile const sig_atomic_t *stop,
                               double *y, eqtune_equipment *eq, double *edge, eqtune_error *err) {
  const eqtune_variable_spec *var = eqtune_design_variable(d, i);
  const double range = var->max - var->min, step = 0.02 * range * (limit > x[i] ? 1 : -1);
  double inside = x[i], outside = NAN, f;
  eqtune_status st;
  for (;;) {
    if (stop && *stop) return eqtune_error_set(err, EQTUNE_EINTERRUPTED, "interrupted");
    double v = inside + step;
    if ((step > 0 && v >= limit) || (step < 0 && v <= limit)) v = limit;
    if ((st = eval_at(d, an, obj, limits, x, i, v, y, eq, &f, err)) != EQTUNE_OK) return st;
    if (f > threshold) {
      outside = v;
      break;
    }
    inside = v;
    if (v == limit) break;
  }
  if (!isnan(outside)) {
    while (fabs(outside - inside) > 1e-3 * range) {
      if (stop && *stop) return eqtune_error_set(err, EQTUNE_EINTERRUPTED, "interrupted");
      const double mid = 0.5 * (inside + outside);
      if ((st = eval_at(d, an, obj, limits, x, i, mid, y, eq, &f, err)) != EQTUNE_OK) return st;
      if (f > threshold) outside = mid;
      else inside = mid;
    }
  }
  *edge = inside;
  return EQTUNE_OK;
}

eqtune_status eqtune_tune_range(const eqtune_design *design, const eqtune_analysis *analysis,
                                const eqtune_objective_spec *objective, const double *x, size_t i,
                                double threshold, volatile const sig_atomic_t *stop, double *low,
                                double *high, eqtune_error *err) {
  return eqtune_tune_range_limited(design, analysis, objective, NULL, x, i, threshold, stop, low, high, err);
}

eqtune_status eqtune_tune_range_limited(const eqtune_design *design, const eqtune_analysis *analysis,
                                        const eqtune_objective_spec *objective,
                                        const eqtune_constraint_spec *limits, const double *x, size_t i,
                                        double threshold, volatile const sig_atomic_t *stop, double *low,
                                        double *high, eqtune_error *err) {
  if (!design || !analysis || !objective || !x || !low || !high ||
      i >= eqtune_design_dimension(design))
    return eqtune_error_set(err, EQTUNE_EINVAL, "eqtune_tune_range: invalid argument");
  const eqtune_vehicle *base = eqtune_design_base(design);
  const size_t n = eqtune_design_dimension(design);
  double *y = malloc(n * sizeof *y);
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  eqtune_status st = EQTUNE_OK;
  double lo = NAN, hi = NAN;
  if (!y || !eq) st = eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory");
  const eqtune_variable_spec *var = eqtune_design_variable(design, i);
  if (st == EQTUNE_OK)
    st = band_edge(design, analysis, objective, limits, x, i, var->min, threshold, stop, y, eq, &lo, err);
  if (st == EQTUNE_OK)
    st = band_edge(design, analysis, objective, limits, x, i, var->max, threshold, stop, y, eq, &hi, err);
  free(y);
  free(eq);
  if (st == EQTUNE_OK) {
    *low = lo;
    *high = hi;
  }
  return st;
}
