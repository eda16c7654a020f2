/* The objective kinds' table entry and the inputs of their value functions: internal to the
 * library (the public header declares the entry opaque, read by kind through
 * eqtune_objective_kind_name, _description and _needs). Library code that walks the table
 * includes this. */
#ifndef EQTUNE_OBJECTIVE_INTERNAL_H
#define EQTUNE_OBJECTIVE_INTERNAL_H

#include "eqtune/objective.h"

/* What one evaluation computed: the envelope and its peaks, and with a comfort kind the worst
 * value of each comfort index over the response points and speeds and the largest stroke. */
typedef struct {
  const eqtune_envelope_summary *envelope;
  const eqtune_comfort_worst *comfort_worst; /* [EQTUNE_COMFORT_INDEX_COUNT] or NULL */
  const eqtune_stroke_worst *stroke;          /* NULL without the comfort evaluation */
} eqtune_objective_inputs;

/* One kind of objective (the table in objective.c, indexed by kind). */
struct eqtune_objective_kind_info {
  eqtune_objective_kind kind;
  const char *name;        /* the problem-file spelling, e.g. "peak1" */
  const char *description; /* one line for help texts */
  unsigned needs;          /* EQTUNE_NEEDS_* */
  /* The value for an evaluated vehicle (spec: weights of WEIGHTED). */
  double (*value)(const eqtune_objective_spec *spec, const eqtune_objective_inputs *in);
};

#endif /* EQTUNE_OBJECTIVE_INTERNAL_H */
