/* What the constraint evaluation (constraints.c) and the precheck (constraints_precheck.c)
 * share: the tolerances, the small geometry of the keep-out zones, and the precheck's context.
 * Internal to the optimiser module. */
#ifndef EQTUNE_OPTIMIZER_CONSTRAINTS_INTERNAL_H
#define EQTUNE_OPTIMIZER_CONSTRAINTS_INTERNAL_H

#include <float.h>
#include <math.h>
#include <stddef.h>

#include "eqtune/constraints.h"

/* Standard gravity (interface spec §5: static deflection 1000 g/(2π f)² mm). */
static const double GRAVITY_M_S2 = 9.80665;
static const double TWO_PI = 6.283185307179586476925286766559;

/* Service limits hold to this relative tolerance (rounding of a design exactly at its limit,
 * e.g. the frequency sqrt(1000 g / limit)/(2π) itself). */
static const double SERVICE_RTOL = 1e-9;

/* total_mass_kg is an equality; it holds to this relative tolerance (plus rounding). */
static const double TOTAL_MASS_RTOL = 1e-6;

/* Length comparisons hold to this times max(1, L) metres (2.5e-8 m on a 25 m body): a layout
 * exactly at a limit (units at 13.15 m and 16.15 m with 3 m + 2 m footprints and a 0.5 m gap)
 * computes its slack as -4e-16 in binary arithmetic and must still be feasible. The same
 * tolerance decides everywhere: the search's feasibility record, the re-check at the reported
 * design, the precheck and the sweep's feasible column (docs/constraints.md). */
static const double PRECHECK_RTOL = 1e-9;
#define LENGTH_TOLERANCE(L) (PRECHECK_RTOL * fmax(1.0, fabs(L)))

/* The static deflection of a unit of natural frequency f on its mount: the spring carries m g,
 * so it sags m g / k = g / (2π f)² (k = m (2π f)², spec §1), in mm. */
static inline double sag_mm(double frequency_Hz) {
  const double w = TWO_PI * frequency_Hz;
  return 1000.0 * GRAVITY_M_S2 / (w * w);
}

/* The lowest frequency whose sag is at most `limit_mm`. */
static inline double frequency_for_sag_Hz(double limit_mm) {
  return sqrt(1000.0 * GRAVITY_M_S2 / limit_mm) / TWO_PI;
}

/* A NULL interval array counts as no intervals, in the count and in the evaluation alike. */
static inline size_t zone_count(const eqtune_constraint_spec *s) {
  return s->keep_out_m ? s->keep_out_count : 0;
}

/* min/max that propagate NaN (fmin/fmax would drop it and hide a bad input). */
static inline double min2(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a < b ? a : b); }
static inline double max2(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a > b ? a : b); }

/* The keep-out interval k with its ends in order (NaN stays NaN). */
static inline void zone(const eqtune_constraint_spec *s, size_t k, double *lo, double *hi) {
  const double a = s->keep_out_m[k][0], b = s->keep_out_m[k][1];
  *lo = min2(a, b);
  *hi = max2(a, b);
}

/* Equality tolerance of the total mass: relative, plus the rounding of an n-term sum (a few
 * ulps for a handful of units). A non-finite target gets 0, so it is never satisfied. */
static inline double total_mass_tolerance(double total, double sum_abs, size_t n) {
  if (!isfinite(total)) return 0.0;
  const double t = TOTAL_MASS_RTOL * fabs(total) + (double)(n + 2) * DBL_EPSILON * (sum_abs + fabs(total));
  return isfinite(t) ? t : DBL_MAX;
}

/* The conflicts found so far, as "sentence; sentence" in a caller buffer (cut, still
 * NUL-terminated, when full). */
typedef struct {
  char *msg;
  size_t size, used, count;
} conflicts;

/* What every precheck sees. `longest` is the longest stretch of the body clear of the zones,
 * found by the length check and used by the unit check. */
typedef struct precheck_ctx {
  const eqtune_constraint_spec *s;
  const eqtune_design *d;
  double eps;
  double longest;
  conflicts *c;
} precheck_ctx;


/* The first bending frequency with every unit rigid (spec §5), NAN when it cannot be found. */
double eqt_constraints_bending_Hz(const eqtune_vehicle *v);

/* The kinds' prechecks (constraints_precheck.c), in the order of the table (constraints.c). */
void eqt_precheck_placement(precheck_ctx *x);
void eqt_precheck_pairs(precheck_ctx *x);
void eqt_precheck_balance(precheck_ctx *x);
void eqt_precheck_total_mass(precheck_ctx *x);
void eqt_precheck_deflection(precheck_ctx *x);
void eqt_precheck_stroke(precheck_ctx *x);
void eqt_precheck_bending(precheck_ctx *x);

#endif /* EQTUNE_OPTIMIZER_CONSTRAINTS_INTERNAL_H */
