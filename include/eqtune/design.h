/* eqtune: design variables — the parameters of the equipment units an optimisation or a sweep
 * varies (part of the optimiser module; <eqtune/optimizer.h> includes it).
 *
 * A design is a vector x of the variables of the problem file's `optimize.variables`; each
 * variable sets one parameter (position_m, mass_kg, frequency_Hz, stiffness_N_m, damping_ratio) of one or
 * more equipment units (`NAME.param`, `*.param`, `a,b.param`), within [min, max]. Units and
 * parameters not named stay as in the base vehicle.
 */
#ifndef EQTUNE_DESIGN_H
#define EQTUNE_DESIGN_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- design variables ------------------------------------------------------------------ */

typedef enum {
  EQTUNE_PARAM_POSITION = 0, /* position_m */
  EQTUNE_PARAM_MASS = 1,     /* mass_kg */
  EQTUNE_PARAM_FREQUENCY = 2,/* frequency_Hz (elastic units only) */
  EQTUNE_PARAM_DAMPING = 3,  /* damping_ratio (elastic units only) */
  EQTUNE_PARAM_STIFFNESS = 4,/* stiffness_N_m (elastic units only) */
  EQTUNE_PARAM_COUNT
} eqtune_param;

const char *eqtune_param_name(eqtune_param p); /* "position_m", ... */
/* Parameter p of `unit` (p < EQTUNE_PARAM_COUNT): for an elastic unit's mount, the stated
 * number or the one derived from it (eqtune_equipment_mount_values). */
double eqtune_equipment_get_param(const eqtune_equipment *unit, eqtune_param p);
/* Set parameter p of `unit`. Setting frequency_Hz or stiffness_N_m makes it the stated number
 * of the spring (the other follows from the mass), and damping_ratio the stated number of the
 * damper; a mass keeps whichever the unit states. */
void eqtune_equipment_set_param(eqtune_equipment *unit, eqtune_param p, double value);
/* Whether p and q set the same property of a unit (equal, or frequency_Hz and stiffness_N_m,
 * the two forms of its spring): two variables or sweep axes may not share one. */
int eqtune_param_same_property(eqtune_param p, eqtune_param q);

/* The target grammar, in one place (the problem-file reader, the optimiser and sweeps all
 * resolve targets here):
 *     TARGET = UNITS "." PARAM        PARAM one of position_m, mass_kg, frequency_Hz,
 *                                     stiffness_N_m, damping_ratio
 *     UNITS  = "*" | NAME { "," NAME }
 * Blanks (spaces, tabs) are allowed around every NAME, "*" and PARAM: "eq1, eq3.mass_kg" is
 * "eq1,eq3.mass_kg". "*" is every unit that has the parameter (frequency_Hz, stiffness_N_m
 * and damping_ratio: the elastic units). Each unit may be named once; frequency_Hz,
 * stiffness_N_m and damping_ratio need elastic units. `units` receives the indices (into v->equipment, in the order named; v->equipment_count
 * entries must fit) and *unit_count their number. On failure returns 0 and, when `issue` is not
 * NULL, fills issue->found (the target, quoted, control characters escaped) and
 * issue->expected; issue->key is "target". */
int eqtune_target_resolve(const eqtune_vehicle *v, const char *target, eqtune_param *param,
                          size_t *units, size_t *unit_count, eqtune_issue *issue);

typedef struct {
  char target[256]; /* exactly as written: "eq1.position_m", "*.frequency_Hz", "eq1,eq3.mass_kg" */
  double min, max;  /* bounds, min < max */
} eqtune_variable_spec;

typedef struct eqtune_design eqtune_design;

/* Resolve the targets against `base` (copied). Errors name the target. */
eqtune_status eqtune_design_create(const eqtune_vehicle *base, size_t variable_count,
                                   const eqtune_variable_spec *variables, eqtune_design **out,
                                   eqtune_error *err);
void eqtune_design_destroy(eqtune_design *d); /* NULL does nothing */

size_t eqtune_design_dimension(const eqtune_design *d);
const eqtune_variable_spec *eqtune_design_variable(const eqtune_design *d, size_t i);
eqtune_param eqtune_design_param(const eqtune_design *d, size_t i);
/* The units (indices into the base vehicle's equipment) that variable i sets. */
const size_t *eqtune_design_units(const eqtune_design *d, size_t i, size_t *count);
const eqtune_vehicle *eqtune_design_base(const eqtune_design *d);

/* The base vehicle's values (the first unit of each target), clamped into the bounds. */
void eqtune_design_start(const eqtune_design *d, double *x);

/* The vehicle a design x produces: `vehicle` gets the base with x applied; its equipment
 * points to `equipment`, which must hold the base's equipment_count entries. */
void eqtune_design_apply(const eqtune_design *d, const double *x, eqtune_vehicle *vehicle,
                         eqtune_equipment *equipment);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_DESIGN_H */
