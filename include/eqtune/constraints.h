/* eqtune: layout constraints and service limits of a design (part of the optimiser module;
 * <eqtune/optimizer.h> includes it).
 *
 * Constraints are functions c_k(vehicle) with the convention "slack >= 0 is satisfied"
 * (equalities: |slack| <= tolerance). They are evaluated on the vehicle the design produces, so
 * they can be re-checked independently of the optimiser.
 */
#ifndef EQTUNE_CONSTRAINTS_H
#define EQTUNE_CONSTRAINTS_H

#include <stddef.h>

#include "eqtune/design.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/objective.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- constraints --------------------------------------------------------------------- */

typedef struct {
  double min_gap_m;           /* footprints at least this far apart; NAN = no constraint */
  double balance_tolerance_m; /* |centre of mass of the equipment − bogie midpoint| <= this; NAN */
  double total_mass_kg;       /* Σ equipment mass == this (equality); NAN */
  size_t keep_out_count;
  const double (*keep_out_m)[2]; /* [keep_out_count] intervals [a, b] no footprint may overlap
                                  * (touching allowed); NULL = none; borrowed, not copied */
  int footprints_on_body;     /* nonzero: every footprint lies on [0, L] (default on) */
  /* Service limits (interface spec §5; docs/constraints.md), NAN = none: */
  double max_static_deflection_mm; /* every elastic unit's sag 1000 g/(2π f)² mm <= this */
  double max_mount_stroke_mm;      /* every elastic unit's 3σ stroke at every speed <= this */
  double min_bending_frequency_Hz; /* first body bending, every unit rigid, >= this */
  /* The track and comfort settings the stroke is computed under (its kind is not used; track
   * and comfort borrowed); needed with max_mount_stroke_mm; track NULL = none. */
  eqtune_objective_spec stroke_settings;
  /* The first bending frequency when no variable moves or weighs a unit: then it is one number
   * for every design, set once by eqtune_constraints_prepare (the searches do); NAN (the
   * default): computed at each evaluation. */
  double fixed_bending_Hz;
  /* A robust problem's operating cases (optimize.robust with several cases; robust.h), NULL =
   * none: then the service limits must hold in every case (interface spec §5), and each
   * service limit's slack is the smallest over the design's own vehicle and every case's
   * vehicle with the design's values (eqtune_robust_case_vehicle); borrowed. */
  const struct eqtune_robust_objective *cases;
} eqtune_constraint_spec;

/* The static deflection of an elastic unit of natural frequency f on its mount (interface spec
 * §5): the spring carries m g, so it sags g / (2π f)², 1000 g/(2π f)² mm, g = 9.80665 m/s². */
double eqtune_static_deflection_mm(double frequency_Hz);

/* A constraint spec with nothing but footprints_on_body (no service limit). */
eqtune_constraint_spec eqtune_constraint_spec_default(void);

#define EQTUNE_CONSTRAINT_NAME_SIZE 128

typedef struct {
  char name[EQTUNE_CONSTRAINT_NAME_SIZE]; /* e.g. "gap eq1-eq2 >= 0.5 m", "eq1 outside keep-out [1.9, 5.1] m" */
  double slack;   /* >= -tolerance satisfied (equality: the signed residual, satisfied if
                   * |slack| <= tolerance) */
  int equality;
  double tolerance; /* in the constraint's unit: lengths 1e-9 * max(1, L) m (rounding of a
                     * layout exactly at its limit), total mass relative (docs/constraints.md) */
  char unit[8];   /* "m", "kg", "mm", "Hz" */
} eqtune_constraint_value;

/* Number of scalar constraints the spec produces for a vehicle with n units (fixed by the
 * spec and n, so NLopt can be told once). In this order (docs/constraints.md):
 *   footprints_on_body: n        "eq1 footprint within the body [0, 25] m"
 *   min_gap_m: n(n−1)/2, i < j   "gap eq1-eq2 >= 0.5 m"
 *   keep-out: n × zones, by unit then zone   "eq1 outside keep-out [1.9, 5.1] m"
 *   balance_tolerance_m: 1       "centre of mass within 0.3 m of bogie midpoint 12.5 m"
 *   total_mass_kg: 1 (equality)  "total equipment mass = 7000 kg"
 *   max_static_deflection_mm: 1  "static deflection <= 10 mm"  (the largest over the units)
 *   max_mount_stroke_mm: 1       "mount stroke <= 12 mm"  (the largest over units and speeds)
 *   min_bending_frequency_Hz: 1  "first bending frequency >= 10 Hz"
 * NULL spec: 0. */
size_t eqtune_constraint_count(const eqtune_constraint_spec *spec, size_t unit_count);

/* Evaluate every constraint on `vehicle`: writes eqtune_constraint_count(spec,
 * vehicle->equipment_count) values, names included (distinct, NUL-terminated). Slacks are
 * finite: an overflow saturates at ±DBL_MAX and a NaN (non-finite input) is reported as −DBL_MAX,
 * violated. The layout constraints and the static deflection allocate nothing; the bending
 * frequency computes the rigid-unit modes and the stroke a comfort pass (a failure there is
 * reported as violated, −DBL_MAX); with spec->cases the service limits are evaluated once more
 * per case, on a vehicle built in allocated memory. Safe to call from several threads. */
void eqtune_constraints_eval(const eqtune_constraint_spec *spec, const eqtune_vehicle *vehicle,
                             eqtune_constraint_value *values);
/* The same, taking the stroke from `evaluation` when it has the comfort pass (the search
 * evaluates the objective first, so the stroke is not computed twice); NULL = compute it. */
void eqtune_constraints_eval_with(const eqtune_constraint_spec *spec, const eqtune_vehicle *vehicle,
                                  const eqtune_objective_evaluation *evaluation,
                                  eqtune_constraint_value *values);
/* For a search of design d: computes what every design shares (the bending frequency when no
 * variable moves or weighs a unit) into s, so that each evaluation need not. Leaves s as it was
 * when nothing is shared or it cannot be computed. */
void eqtune_constraints_prepare(eqtune_constraint_spec *spec, const eqtune_design *d);

/* Whether the spec has a service limit (these depend on frequencies and masses as well as on
 * the layout, so the search passes them on whatever the variables are). */
int eqtune_constraints_have_service_limits(const eqtune_constraint_spec *spec);

/* 1 if every value is satisfied (slack >= -tolerance; equalities |slack| <= tolerance; NaN
 * never). */
int eqtune_constraints_satisfied(size_t n, const eqtune_constraint_value *values);

/* Conflicts that no design within the bounds can resolve, found before searching (e.g. the
 * footprints and gaps are longer than the free length of the body; a fixed unit inside a
 * keep-out zone; total_mass_kg outside the range the mass variables reach; a centre of mass
 * that cannot reach the tolerance band). Writes one sentence per conflict, "; " between, into
 * `msg` (cut to msg_size, always NUL-terminated when msg_size > 0; msg may be NULL) and returns
 * their number, 0 for NULL spec or design. Necessary conditions only: 0 does not promise a
 * feasible design, but a conflict means there is none, except for max_mount_stroke_mm, which is
 * checked at the stiffest mounts the variables allow (docs/constraints.md: softer mounts swing
 * further under a track spectrum below the mounts' frequencies, which is not a theorem). */
size_t eqtune_constraints_precheck(const eqtune_constraint_spec *spec, const eqtune_design *d,
                                   char *msg, size_t msg_size);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_CONSTRAINTS_H */
