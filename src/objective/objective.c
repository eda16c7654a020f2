/* Objectives over the envelope evaluation (include/eqtune/objective.h). */
#include "eqtune/objective.h"

#include <string.h>

static const char *const NAMES[EQTUNE_OBJECTIVE_COUNT] = {"envelope_max", "peak1", "peak2",
                                                          "weighted"};

int eqtune_objective_kind_from_name(const char *name, eqtune_objective_kind *kind) {
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    if (strcmp(name, NAMES[k]) == 0) {
      *kind = (eqtune_objective_kind)k;
      return 1;
    }
  return 0;
}

const char *eqtune_objective_kind_name(eqtune_objective_kind kind) {
  return (unsigned)kind < EQTUNE_OBJECTIVE_COUNT ? NAMES[kind] : NULL;
}

double eqtune_objective_value(const eqtune_objective_spec *spec, const eqtune_objective_result *r) {
  const double p1 = r->has_peak1 ? r->peak1.value : r->envelope_max;
  const double p2 = r->has_peak2 ? r->peak2.value : r->envelope_max;
  switch (spec->kind) {
  case EQTUNE_OBJECTIVE_PEAK1: return p1;
  case EQTUNE_OBJECTIVE_PEAK2: return p2;
  case EQTUNE_OBJECTIVE_WEIGHTED: return spec->weights[0] * p1 + spec->weights[1] * p2;
  case EQTUNE_OBJECTIVE_ENVELOPE_MAX:
  default: return r->envelope_max;
  }
}

eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_objective_result *result, eqtune_error *err) {
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  eqtune_objective_result r;
  eqtune_status st = eqtune_model_create(vehicle, &m, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_ws_create(m, an, &ws, err);
  if (st == EQTUNE_OK) st = eqtune_objective_eval(ws, &r, NULL, err);
  if (st == EQTUNE_OK) {
    if (value) *value = eqtune_objective_value(spec, &r);
    if (result) *result = r;
  }
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}
