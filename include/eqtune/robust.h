/* eqtune: designs for the vehicle in service (interface spec §5) — operating cases, production
 * scatter and robust values.
 *
 * A robust evaluation takes a design (a vehicle per operating case) and evaluates it, in every
 * case, once as given (the nominal values) and once per scatter sample: the sample's relative
 * factors multiply the scattered parameters of the case's vehicle. Every objective kind of the
 * objective table is computed per evaluation; the robust value of a kind in a case is the
 * statistic over the samples (without scatter, the nominal value), and over the cases the worst
 * or the weighted mean.
 *
 * The samples are a Latin hypercube drawn from the seed alone, so every design sees the same
 * factors (common random numbers): the robust value is a deterministic function of the design.
 */
#ifndef EQTUNE_ROBUST_H
#define EQTUNE_ROBUST_H

#include <stddef.h>

#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/objective.h"

#ifdef __cplusplus
extern "C" {
#endif

/* At most this many scatter samples (each is one evaluation per case). */
#define EQTUNE_SCATTER_MAX_SAMPLES 100000

typedef enum {
  EQTUNE_SCATTER_NORMAL = 0,  /* factor 1 + relative·z, z standard normal truncated at ±3 */
  EQTUNE_SCATTER_UNIFORM = 1, /* factor uniform on [1 − relative, 1 + relative] */
  EQTUNE_SCATTER_DISTRIBUTION_COUNT
} eqtune_scatter_distribution;

/* The vehicle field a scattered parameter multiplies. */
typedef enum {
  EQTUNE_FIELD_BODY_MASS = 0,     /* body.mass_kg */
  EQTUNE_FIELD_BODY_BENDING = 1,  /* body.bending_stiffness_Nm2 */
  EQTUNE_FIELD_BODY_DAMPING = 2,  /* body.damping.value */
  EQTUNE_FIELD_UNIT_POSITION = 3, /* equipment.NAME.position_m */
  EQTUNE_FIELD_UNIT_MASS = 4,     /* equipment.NAME.mass_kg */
  EQTUNE_FIELD_UNIT_FREQUENCY = 5,/* equipment.NAME.frequency_Hz */
  EQTUNE_FIELD_UNIT_DAMPING = 6,  /* equipment.NAME.damping_ratio */
  EQTUNE_FIELD_UNIT_STIFFNESS = 7,/* equipment.NAME.stiffness_N_m */
  EQTUNE_FIELD_COUNT
} eqtune_vehicle_field;

/* The field `f` of `v` (unit `unit` for the unit fields); `equipment` is v's equipment,
 * writable. A mount's field is the number its unit states (eqtune_equipment.spring, .damper):
 * the problem-file reader only scatters stated numbers, so that a factor changes the mount as
 * the file would, and the mass keeps whichever the unit states. */
double *eqtune_vehicle_field_of(eqtune_vehicle *v, eqtune_equipment *equipment,
                                eqtune_vehicle_field f, size_t unit);

/* One scattered value: a concrete key, the field and unit it multiplies, and the draw (column
 * of the Latin hypercube) whose factor it takes; parameters with `shared = true` share one
 * draw. */
typedef struct {
  char key[128];              /* "equipment.eq1.frequency_Hz", "body.mass_kg" */
  eqtune_vehicle_field field;
  size_t unit;                /* unit fields only: index into the vehicle's equipment */
  size_t draw;                /* < draw_count */
} eqtune_scatter_param;

/* One draw (column): its distribution and relative size. */
typedef struct {
  eqtune_scatter_distribution distribution;
  double relative; /* normal: σ in [0, 1/3); uniform: half-width in [0, 1) */
} eqtune_scatter_draw;

typedef struct {
  size_t samples;     /* >= 2 */
  unsigned long seed;
  size_t draw_count;
  const eqtune_scatter_draw *draws;
  size_t param_count;
  const eqtune_scatter_param *params;
} eqtune_scatter_spec;

/* The statistic over the samples (spec §5). */
typedef enum {
  EQTUNE_STAT_MEAN = 0,
  EQTUNE_STAT_MAX = 1,
  EQTUNE_STAT_QUANTILE = 2,  /* p50, p90, p95, p99: linear interpolation (NumPy's default) */
  EQTUNE_STAT_MEAN_KSTD = 3  /* mean+1std, mean+2std, mean+3std (n − 1) */
} eqtune_statistic_kind;

typedef struct {
  eqtune_statistic_kind kind;
  double q; /* quantile in (0, 1) */
  double k; /* multiple of the standard deviation */
  char name[16];
} eqtune_statistic;

/* "p95" etc. into *out; 0 if unknown. `names` (may be NULL) gets the accepted spellings. */
int eqtune_statistic_parse(const char *name, eqtune_statistic *out);
extern const char *const eqtune_statistic_names[]; /* NULL-terminated */

/* The statistic of values[0..n) (n >= 1). `scratch` holds n doubles. All values equal give that
 * value exactly. Sums are NumPy's pairwise sums, divided by n (n − 1 for the variance), so
 * that mean, std and the quantiles equal NumPy's for the same values. */
double eqtune_statistic_value(const eqtune_statistic *s, const double *values, size_t n,
                              double *scratch);
double eqtune_sample_mean(const double *values, size_t n);
double eqtune_sample_std(const double *values, size_t n, double *scratch); /* n − 1; n >= 2 */
/* The q-quantile of sorted[0..n), linear interpolation between order statistics. */
double eqtune_quantile_sorted(const double *sorted, size_t n, double q);
/* Spearman's rank correlation of a and b (average ranks for ties); NAN when either is
 * constant. `scratch` holds 4n doubles and n size_t (index). */
double eqtune_spearman(const double *a, const double *b, size_t n, double *scratch,
                       size_t *index);

/* The factors of the Latin hypercube: factors[i * draw_count + j] for sample i, draw j. */
eqtune_status eqtune_scatter_factors(const eqtune_scatter_spec *s, double *factors,
                                     eqtune_error *err);

/* Apply sample factors (draw_count of them) to `v`, whose equipment is `equipment`
 * (writable). */
void eqtune_scatter_apply(const eqtune_scatter_spec *s, const double *factors,
                          eqtune_vehicle *v, eqtune_equipment *equipment);

/* One operating case: its vehicle (equipment borrowed) and weight. */
typedef struct {
  char name[64];
  double weight; /* > 0 */
  eqtune_vehicle vehicle;
} eqtune_robust_case;

/* Optional: the evaluations of eqtune_robust_evaluate shared out over `size` cooperating
 * processes (the command line's MPI ranks; the library itself knows no MPI). Every process
 * calls eqtune_robust_evaluate on the same spec and design; this one, number `rank`, evaluates
 * the tasks t (t = case·(samples + 1) + sample + 1, the nominal being sample −1) with
 * t % size == rank, and then calls combine once on an array of `count` doubles in which it has
 * filled its tasks' entries and left every other entry all-zero bits. combine must give every
 * process, in every entry, the bits of the one process that filled it (an MPI_Allreduce with a
 * bitwise OR of the 64-bit patterns: exact, where a sum would turn −0 into +0), so that every
 * process ends with the values of the serial run, bit for bit. combine is a collective: every
 * process must make the same sequence of evaluations, on one thread each. */
typedef eqtune_status (*eqtune_robust_combine_fn)(void *user, double *values, size_t count,
                                                  eqtune_error *err);
typedef struct {
  size_t rank, size; /* rank < size; size 1 = every task here, combine not called */
  eqtune_robust_combine_fn combine;
  void *user;
} eqtune_robust_share;

typedef struct {
  size_t case_count;               /* >= 1 */
  const eqtune_robust_case *cases;
  int cases_mean;                  /* 0: worst case; 1: weighted mean */
  const eqtune_scatter_spec *scatter; /* NULL: no scatter */
  eqtune_statistic statistic;
  const eqtune_analysis *analysis;
  /* The optimised kind (and the weights of "weighted"); its track and comfort, when both are
   * set, also make every sample compute the comfort kinds. */
  const eqtune_objective_spec *objective;
  long threads; /* samples on this many threads (1 = serial); same results for any count */
  const eqtune_robust_share *share; /* NULL: every evaluation in this process */
} eqtune_robust_spec;

typedef struct {
  double nominal[EQTUNE_OBJECTIVE_COUNT]; /* NAN for comfort kinds without comfort */
  double robust[EQTUNE_OBJECTIVE_COUNT];
  double *values; /* [samples][EQTUNE_OBJECTIVE_COUNT]; NULL without scatter */
} eqtune_robust_case_result;

typedef struct {
  size_t case_count, samples, draw_count;
  int has_comfort;
  double *factors;                    /* [samples][draw_count]; NULL without scatter */
  eqtune_robust_case_result *cases;
  double value; /* the optimised kind's robust value over the cases */
} eqtune_robust_result;

/* A design: called on a writable copy of each case's vehicle (equipment writable) before the
 * scatter; NULL = the cases as given. */
typedef void (*eqtune_design_fn)(void *user, eqtune_vehicle *vehicle, eqtune_equipment *equipment);

/* Evaluate a design under the cases and the scatter. Thread-safe; the result does not depend
 * on spec->threads. Free with eqtune_robust_result_destroy. */
eqtune_status eqtune_robust_evaluate(const eqtune_robust_spec *spec, eqtune_design_fn design,
                                     void *user, eqtune_robust_result **out, eqtune_error *err);
void eqtune_robust_result_destroy(eqtune_robust_result *r); /* NULL does nothing */

/* The robust objective of a search (optimize.robust = true): the cases and scatter, and the
 * vehicle the cases were made from. A design reaches the cases as the fields in which its
 * vehicle differs from `base` (a case may not change a design variable's target, so these are
 * the design's own values; every other field is the case's). spec.objective gives the
 * weights of "weighted" and, with track and comfort set, the comfort kinds. */
typedef struct eqtune_robust_objective {
  eqtune_robust_spec spec;
  const eqtune_vehicle *base;
} eqtune_robust_objective;

/* Evaluate `design` (a vehicle made from ro->base by a design's variables) under the cases and
 * the scatter. Free with eqtune_robust_result_destroy. Thread-safe. */
eqtune_status eqtune_robust_evaluate_design(const eqtune_robust_objective *ro,
                                            const eqtune_vehicle *design,
                                            eqtune_robust_result **out, eqtune_error *err);

/* Case c's vehicle (c < ro->spec.case_count) with the design's values (the fields in which
 * `design` differs from ro->base), as the robust evaluation builds it before the scatter, into
 * *vehicle, its units written to equipment[design->equipment_count]. The service limits of a
 * robust problem hold in each such vehicle (constraints.h). */
void eqtune_robust_case_vehicle(const eqtune_robust_objective *ro, const eqtune_vehicle *design, size_t c,
                                eqtune_vehicle *vehicle, eqtune_equipment *equipment);

/* The robust value of every kind over the cases of `r`: the worst case, or with cases_mean
 * the weighted mean (one case: its own value); NAN for a kind not computed. */
double eqtune_robust_over_cases(const eqtune_robust_spec *spec, const eqtune_robust_result *r,
                                eqtune_objective_kind kind);

/* For an evaluation `ev` of `design` (eqtune_objective_evaluate_all): fill ev->robust with
 * every kind's robust value over the cases and set ev->has_robust, so that
 * eqtune_objective_value_of gives robust values. `ro` NULL does nothing (the nominal values
 * stay): the one call a search makes after each evaluation. Thread-safe. */
eqtune_status eqtune_objective_robust(const eqtune_robust_objective *ro, const eqtune_vehicle *design,
                                      eqtune_objective_evaluation *ev, eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_ROBUST_H */
