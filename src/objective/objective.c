/* Objectives over the envelope evaluation (include/eqtune/objective.h): the table of kinds and
 * the one evaluation entry point. */
#include "eqtune/objective.h"

#include <string.h>

/* peak1/peak2 as the objectives count them: a missing peak is envelope_max (objective.h). */
static double peak1_of(const eqtune_objective_result *r) {
  return r->has_peak1 ? r->peak1.value : r->envelope_max;
}
static double peak2_of(const eqtune_objective_result *r) {
  return r->has_peak2 ? r->peak2.value : r->envelope_max;
}

static double value_envelope_max(const eqtune_objective_spec *s, const eqtune_objective_result *r) {
  (void)s;
  return r->envelope_max;
}
static double value_peak1(const eqtune_objective_spec *s, const eqtune_objective_result *r) {
  (void)s;
  return peak1_of(r);
}
static double value_peak2(const eqtune_objective_spec *s, const eqtune_objective_result *r) {
  (void)s;
  return peak2_of(r);
}
static double value_weighted(const eqtune_objective_spec *s, const eqtune_objective_result *r) {
  return s->weights[0] * peak1_of(r) + s->weights[1] * peak2_of(r);
}

static const eqtune_objective_kind_info KINDS[EQTUNE_OBJECTIVE_COUNT] = {
    {EQTUNE_OBJECTIVE_ENVELOPE_MAX, "envelope_max",
     "the largest envelope value over the closed band", EQTUNE_NEEDS_ENVELOPE, value_envelope_max},
    {EQTUNE_OBJECTIVE_PEAK1, "peak1", "the height of peak1 (a missing peak counts as envelope_max)",
     EQTUNE_NEEDS_ENVELOPE, value_peak1},
    {EQTUNE_OBJECTIVE_PEAK2, "peak2", "the height of peak2 (a missing peak counts as envelope_max)",
     EQTUNE_NEEDS_ENVELOPE, value_peak2},
    {EQTUNE_OBJECTIVE_WEIGHTED, "weighted", "w1*peak1 + w2*peak2 (optimize.weights = [w1, w2])",
     EQTUNE_NEEDS_ENVELOPE, value_weighted},
};

const eqtune_objective_kind_info *eqtune_objective_kind_info_of(eqtune_objective_kind kind) {
  return (unsigned)kind < EQTUNE_OBJECTIVE_COUNT ? &KINDS[kind] : NULL;
}

int eqtune_objective_kind_from_name(const char *name, eqtune_objective_kind *kind) {
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    if (strcmp(name, KINDS[k].name) == 0) {
      *kind = (eqtune_objective_kind)k;
      return 1;
    }
  return 0;
}

const char *eqtune_objective_kind_name(eqtune_objective_kind kind) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(kind);
  return k ? k->name : NULL;
}

double eqtune_objective_value(const eqtune_objective_spec *spec, const eqtune_objective_result *r) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  return k ? k->value(spec, r) : r->envelope_max;
}

eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_objective_result *result, eqtune_error *err) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  if (!k) return eqtune_error_set(err, EQTUNE_EINVAL, "objective: unknown kind %d", (int)spec->kind);
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  eqtune_objective_result r;
  memset(&r, 0, sizeof r);
  eqtune_status st = eqtune_model_create(vehicle, &m, err);
  if (st == EQTUNE_OK && (k->needs & EQTUNE_NEEDS_ENVELOPE)) {
    st = eqtune_envelope_ws_create(m, an, &ws, err);
    if (st == EQTUNE_OK) st = eqtune_objective_eval(ws, &r, NULL, err);
  }
  if (st == EQTUNE_OK) {
    if (value) *value = k->value(spec, &r);
    if (result) *result = r;
  }
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}
