/* eqtune: the optimiser — the NLopt search over a design, within its constraints.
 *
 * The module's other headers, included here: <eqtune/design.h> (design variables and the
 * target grammar), <eqtune/constraints.h> (layout constraints and service limits) and
 * <eqtune/pareto.h> (dominance, hypervolume and the front search).
 */
#ifndef EQTUNE_OPTIMIZER_H
#define EQTUNE_OPTIMIZER_H

#include <signal.h>
#include <stddef.h>

#include "eqtune/constraints.h"
#include "eqtune/design.h"
#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/objective.h"

#ifdef __cplusplus
extern "C" {
#endif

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
  eqtune_envelope_summary result;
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

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_OPTIMIZER_H */

/* after the guard: the front search's settings hold the search's (pareto.h includes this file) */
#include "eqtune/pareto.h"
