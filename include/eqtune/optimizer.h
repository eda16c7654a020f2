/* eqtune: the optimiser — design variables, layout constraints, and the NLopt search.
 *
 * A design is a vector x of the variables of the problem file's `optimize.variables`; each
 * variable sets one parameter (position_m, mass_kg, frequency_Hz, stiffness_N_m, damping_ratio) of one or
 * more equipment units (`NAME.param`, `*.param`, `a,b.param`), within [min, max]. Units and
 * parameters not named stay as in the base vehicle.
 *
 * Constraints are functions c_k(vehicle) with the convention "slack >= 0 is satisfied"
 * (equalities: |slack| <= tolerance). They are evaluated on the vehicle the design produces, so
 * they can be re-checked independently of the optimiser.
 */
#ifndef EQTUNE_OPTIMIZER_H
#define EQTUNE_OPTIMIZER_H

#include <signal.h>
#include <stddef.h>

#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/objective.h"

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
 * reported as violated, −DBL_MAX). Safe to call from several threads. */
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

/* ---- the search ------------------------------------------------------------------------ */

typedef struct {
  eqtune_objective_spec objective;
  eqtune_constraint_spec constraints;
  /* "auto" (the default): eqtune's own strategy (docs/search.md): Latin-hypercube samples and
   * MLSL-clustered local searches (a uniform grid and local polish in 1-D), then a polish; the
   * local method is LN_COBYLA when there are constraints, else LN_BOBYQA, or local_algorithm if
   * that names one of these two. Otherwise an NLopt name without "NLOPT_", e.g. "GN_ISRES",
   * run as a global stage (4/5 of the budget) followed by local_algorithm; "" = none. */
  char global_algorithm[64];
  char local_algorithm[64];    /* e.g. "LN_COBYLA"; "auto" = LN_COBYLA; "" = none */
  long max_evaluations;        /* strict cap over all stages, > 0 (any long; LONG_MAX = no cap
                                * in practice: stop by tolerance, max_time_s, stop or progress) */
  double max_time_s;           /* 0 = no limit */
  unsigned long seed;
  size_t alternatives;         /* how many distinct good designs to keep besides the best */
  /* "auto" only: threads for independent local searches and samples (OpenMP; 0 or 1 = one).
   * The result is the same bit for bit for any thread count. */
  size_t threads;
  /* Asynchronous stop (Ctrl-C): when *stop becomes nonzero the search stops and reports the
   * best design so far, marked interrupted. NULL = never. */
  volatile const sig_atomic_t *stop;
  /* Progress, called after each evaluation: (user, evaluations, best value so far). Returning
   * nonzero stops like *stop. */
  int (*progress)(void *user, size_t evaluations, double best_value);
  void *progress_user;
} eqtune_optimizer_settings;

eqtune_optimizer_settings eqtune_optimizer_settings_default(void);

/* 1 if NLopt knows the algorithm name (without the NLOPT_ prefix), or it is "auto". */
int eqtune_algorithm_known(const char *name);

typedef struct {
  double *x;                   /* [dimension] */
  double value;                /* objective */
  eqtune_objective_result result;
  int feasible;
} eqtune_design_point;

typedef struct {
  size_t dimension;
  eqtune_design_point best;    /* the best feasible design (or the least infeasible) */
  eqtune_design_point start;   /* the base design, evaluated */
  size_t alternative_count;
  eqtune_design_point *alternatives; /* distinct feasible designs, best first */
  size_t constraint_count;
  eqtune_constraint_value *constraints; /* at best.x, re-evaluated */
  size_t evaluations;
  int interrupted;
  char stages[384];            /* what ran, e.g. "GN_ISRES (AUGLAG) 2400 evaluations, LN_COBYLA 600" */
  /* "auto" only (0/NULL otherwise): the distinct local optima the local searches reached
   * (pairwise more than 5 % of some variable's range apart), best first; local_optima[0] is the
   * basin of `best`. local_optimum_distance[k]: distance of local_optima[k] from best.x,
   * sqrt(mean_i ((x_i − best_i)/(max_i − min_i))^2), i.e. 0..1 in units of the ranges. */
  size_t local_optimum_count;
  eqtune_design_point *local_optima;
  double *local_optimum_distance;
} eqtune_optimizer_outcome;

/* Search. Returns EQTUNE_OK also when no feasible design was found (outcome.best.feasible == 0;
 * the caller reports exit 3) and when interrupted (outcome.interrupted). */
eqtune_status eqtune_optimize(const eqtune_design *design, const eqtune_analysis *analysis,
                              const eqtune_optimizer_settings *settings,
                              eqtune_optimizer_outcome *outcome, eqtune_error *err);
void eqtune_optimizer_outcome_free(eqtune_optimizer_outcome *outcome);

/* The range of variable i around the design x (normally an optimum) within which the
 * objective stays at or below `threshold` (`eqtune tune`: 1.05 times the optimum's value): from
 * x[i] toward each bound of the variable in steps of 2 % of its range until the objective
 * exceeds the threshold, then bisection to 1e-3 of the range; the other variables stay at x.
 * *low and *high are the last values found inside (a bound when the objective stays below the
 * threshold up to it). EQTUNE_EINTERRUPTED when *stop becomes nonzero (stop may be NULL);
 * outputs untouched on failure. Thread-safe. */
eqtune_status eqtune_tune_range(const eqtune_design *design, const eqtune_analysis *analysis,
                                const eqtune_objective_spec *objective, const double *x, size_t i,
                                double threshold, volatile const sig_atomic_t *stop, double *low,
                                double *high, eqtune_error *err);
/* The same, where the range also stops where a service limit of `limits` (a constraint spec
 * holding only service limits, prepared with eqtune_constraints_prepare; NULL: none) stops
 * holding: every value in the range can be built (docs/constraints.md). */
eqtune_status eqtune_tune_range_limited(const eqtune_design *design, const eqtune_analysis *analysis,
                                        const eqtune_objective_spec *objective,
                                        const eqtune_constraint_spec *limits, const double *x, size_t i,
                                        double threshold, volatile const sig_atomic_t *stop, double *low,
                                        double *high, eqtune_error *err);

/* The evaluations eqtune_optimize is expected to spend on the design with these settings, for
 * work estimates before a run: max_evaluations, except for one variable under "auto", whose
 * search stops at its tolerance (at most about 200 evaluations, docs/search.md). */
size_t eqtune_optimizer_expected_evaluations(const eqtune_design *design,
                                             const eqtune_optimizer_settings *settings);

/* ---- Pareto fronts ----------------------------------------------------------------------
 *
 * (A capability of the optimiser module: the front search runs the optimiser's searches.
 * The module order puts a separate "pareto" module beside the optimiser, not above it, so the
 * declarations live here.)
 *
 * Dominance, hypervolume, an archive of non-dominated designs, and the
 * front search between two objective kinds (docs/search.md).
 *
 * Every objective is minimised. A point f dominates g when f_k <= g_k for every k and f_k < g_k
 * for at least one. The hypervolume of a set against a reference point r is the Lebesgue measure
 * of the region { y : y <= r, y dominated by or equal to some point of the set }; points not
 * strictly better than r in every objective contribute nothing.
 */

/* 1 if a dominates b (m objectives, minimised). NaN compares false: a NaN never dominates. */
int eqtune_pareto_dominates(size_t m, const double *a, const double *b);

/* The non-dominated points of f[count][m] (row-major): keep[i] = 1 when no other point dominates
 * point i and no earlier point is equal to it in every objective, else 0. Returns the number
 * kept. O(count^2 m); a point with a NaN objective is never kept. */
size_t eqtune_pareto_filter(size_t count, size_t m, const double *f, int *keep);

/* The hypervolume of f[count][m] against ref[m], exact for m = 1, 2, 3 (2-D: one sweep over the
 * points sorted by the first objective, O(count log count); 3-D: slabs along the third objective,
 * O(count^2 log count)). Dominated and duplicate points may be included (they add nothing).
 * m = 0 or m > 3: EQTUNE_EINVAL, *hv untouched (no approximation is offered). */
eqtune_status eqtune_hypervolume(size_t count, size_t m, const double *f, const double *ref,
                                 double *hv, eqtune_error *err);

/* ---- an archive of non-dominated points ------------------------------------------------------- */

typedef struct eqtune_pareto_archive eqtune_pareto_archive;

/* dimension: length of each design x (may be 0); m: objectives, 1..8. */
eqtune_status eqtune_pareto_archive_create(size_t dimension, size_t m, eqtune_pareto_archive **out,
                                           eqtune_error *err);
void eqtune_pareto_archive_destroy(eqtune_pareto_archive *a); /* NULL does nothing */

/* Offer a point (x and f are copied; tag is the caller's number kept with it, e.g. an index into
 * its own records). It is added (*added = 1) when no member dominates it or equals it in every
 * objective; the members it dominates are removed. A NaN objective is refused (*added = 0).
 * On EQTUNE_ENOMEM the archive is unchanged. added may be NULL. */
eqtune_status eqtune_pareto_archive_offer(eqtune_pareto_archive *a, const double *x,
                                          const double *f, size_t tag, int *added,
                                          eqtune_error *err);

/* Members, sorted by the first objective (then the second, ...). Pointers are borrowed until the
 * next offer. */
size_t eqtune_pareto_archive_count(const eqtune_pareto_archive *a);
const double *eqtune_pareto_archive_x(const eqtune_pareto_archive *a, size_t i);
const double *eqtune_pareto_archive_f(const eqtune_pareto_archive *a, size_t i);
size_t eqtune_pareto_archive_tag(const eqtune_pareto_archive *a, size_t i);

/* ---- the front search --------------------------------------------------------------------------- */

typedef struct {
  /* constraints, max_evaluations (the whole front, all stages together, strict), max_time_s,
   * seed, threads, stop, progress (evaluations, number of front points as a double) and
   * objective.weights (for a weighted objective) are used; objective.kind, the algorithm names
   * and alternatives are ignored. */
  eqtune_optimizer_settings search;
  eqtune_objective_kind objectives[2]; /* default peak1, peak2; must differ */
  /* hypervolume reference point; NAN (default) = per objective, the worst value on the front
   * plus 5 % of its magnitude (1.05 × worst for positive values, as `eqtune pareto` reports) */
  double reference[2];
} eqtune_pareto_settings;

eqtune_pareto_settings eqtune_pareto_settings_default(void);

typedef struct {
  double *x;                      /* [dimension] */
  double f[2];                    /* the two objectives */
  eqtune_objective_result result; /* the whole evaluation */
} eqtune_pareto_point;

typedef struct {
  size_t dimension;
  size_t count;
  eqtune_pareto_point *points; /* every non-dominated feasible design evaluated, by f[0] ascending */
  double reference[2];         /* the reference point used */
  double hypervolume;          /* of points against reference */
  size_t evaluations;          /* <= search.max_evaluations */
  size_t feasible_evaluations;
  /* both objectives of every feasible design evaluated (the front's among them), in the order
   * evaluated: the dominated cloud behind the front in a report; finite values only */
  size_t cloud_count;
  double *cloud_f;             /* [2 × cloud_count] */
  int interrupted;
  char stages[256];            /* what ran */
} eqtune_pareto_front;

/* Search for the front of objectives[0] vs objectives[1] over the design:
 *  1. the two single-objective extremes (the multistart of global = "auto", 1/5 of the budget
 *     each; the second reuses the first's samples from the evaluation cache);
 *  2. gap filling: augmented Chebyshev sub-searches (COBYLA, a few dozen evaluations each) aimed
 *     at the diagonal of the largest hypervolume gaps between neighbours on the archive front,
 *     ES_BATCH at a time;
 *  3. a polish of the knee (the point of the front nearest the ideal point, normalised).
 * Every evaluation of every stage is offered to the archive; the result is the archive.
 * Returns EQTUNE_OK also when no feasible design was found (count 0) or when interrupted.
 * For a given seed the front is the same bit for bit for any thread count (without max_time_s,
 * which makes it depend on the machine's speed). */
eqtune_status eqtune_pareto_search(const eqtune_design *design, const eqtune_analysis *analysis,
                                   const eqtune_pareto_settings *settings,
                                   eqtune_pareto_front *front, eqtune_error *err);
void eqtune_pareto_front_free(eqtune_pareto_front *front); /* NULL does nothing */

/* ---- a front for people ------------------------------------------------------------------
 *
 * A search keeps every non-dominated design it evaluates: hundreds of points, many a hair
 * apart. These pick the few an engineer reads (docs/cli.md, "eqtune pareto"). `use` (NULL: every
 * point) leaves out points, e.g. designs equal at the printed precision to a neighbour. */

/* The knee of f[count][2] (two minimised objectives, any order): the point nearest the ideal
 * point (the best value of each objective among the used points) in objectives normalised by
 * their range over the used points, in the Chebyshev distance max_k (f_k - best_k) / range_k
 * (an objective of zero range counts 0); the first such point on a tie. (size_t)-1 when no
 * point is used. */
size_t eqtune_pareto_knee(size_t count, const double *f, const int *use);

/* Up to max_shown used points of f[count][2], sorted by f[0] (a front), spread evenly along it:
 * the arc length of the front's polyline through the used points, in objectives normalised by
 * their range, is divided into max_shown - 1 equal parts, and the used point nearest each of
 * the max_shown division points (both ends included) is shown (shown[i] = 1, else 0); at most
 * max_shown points, fewer where two division points fall nearest the same point. Every used
 * point is shown when there are at most max_shown. Returns the number shown. */
size_t eqtune_pareto_spread(size_t count, const double *f, const int *use, size_t max_shown,
                            int *shown);

/* Neighbours on a front whose peak1 or peak2 is not the same peak: the labelling of the two
 * most prominent peaks changed between them (a third peak overtook one), so the objectives
 * jump without a trade-off. For points i and i+1 of the front (by f[0]), peak k changed
 * identity when one has it and the other not, or when its frequency moved by more than
 * 0.1 Hz + band_width_Hz * d, with d the largest change of a design variable as a fraction of
 * its range: a peak that follows the design moves at most about the band over the whole range
 * of a variable. jumps[i] gets bit 0 (peak1) and bit 1 (peak2) set for both points of such a
 * pair; check_mask selects the peaks looked at (bit 0 peak1, bit 1 peak2). */
void eqtune_pareto_peak_jumps(const eqtune_pareto_front *front, const eqtune_design *design,
                              double band_width_Hz, unsigned check_mask, unsigned *jumps);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_OPTIMIZER_H */
