/* eqtune: objectives — one number that says how much a vehicle's body vibrates.
 *
 * The objective module is one entry point over the solver: a vehicle and its analysis in, the
 * envelope/peak evaluation and the objective value out. Objectives that need more than the
 * envelope peaks (ride comfort under a track spectrum, later) slot in beside these kinds.
 */
#ifndef EQTUNE_OBJECTIVE_H
#define EQTUNE_OBJECTIVE_H

#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  EQTUNE_OBJECTIVE_ENVELOPE_MAX = 0, /* envelope_max */
  EQTUNE_OBJECTIVE_PEAK1 = 1,        /* height of peak1 */
  EQTUNE_OBJECTIVE_PEAK2 = 2,        /* height of peak2 */
  EQTUNE_OBJECTIVE_WEIGHTED = 3,     /* w1·peak1 + w2·peak2 */
  EQTUNE_OBJECTIVE_COUNT
} eqtune_objective_kind;

typedef struct {
  eqtune_objective_kind kind;
  double weights[2]; /* WEIGHTED only, >= 0 */
} eqtune_objective_spec;

/* What an objective needs computed for a vehicle (bit set). */
enum { EQTUNE_NEEDS_ENVELOPE = 1u << 0 };

/* The objective kinds, in one table: the problem-file reader, the optimiser, sweeps, reports
 * and the help texts all take their names and values from here (docs/architecture.md: a new
 * kind is one entry of this table plus its evaluation). */
typedef struct {
  eqtune_objective_kind kind;
  const char *name;        /* the problem-file spelling, e.g. "peak1" */
  const char *description; /* one line for help texts */
  unsigned needs;          /* EQTUNE_NEEDS_* */
  /* The value for an evaluated vehicle (spec: weights of WEIGHTED). */
  double (*value)(const eqtune_objective_spec *spec, const eqtune_objective_result *result);
} eqtune_objective_kind_info;

/* The table entry of `kind`; NULL when out of range. Entries are indexed by kind. */
const eqtune_objective_kind_info *eqtune_objective_kind_info_of(eqtune_objective_kind kind);

/* Problem-file spelling <-> kind; returns 0 / NULL when unknown. */
int eqtune_objective_kind_from_name(const char *name, eqtune_objective_kind *kind);
const char *eqtune_objective_kind_name(eqtune_objective_kind kind);

/* The value of an objective for an evaluated envelope. A missing peak (reported as null) counts
 * as envelope_max: an optimiser must not be able to win by making a peak disappear into a
 * shoulder of the other one. */
double eqtune_objective_value(const eqtune_objective_spec *spec,
                              const eqtune_objective_result *result);

/* Evaluate a vehicle: build its model, compute the envelope over the analysis band, its peaks,
 * and the objective. `result` may be NULL. Thread-safe (no shared state). */
eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle,
                                        const eqtune_analysis *analysis,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_objective_result *result, eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_OBJECTIVE_H */
