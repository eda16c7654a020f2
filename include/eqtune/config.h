/* eqtune: problem files (libconfig syntax, keys of interface spec §2) and --set overrides.
 *
 * eqtune_problem_load reads a file, applies the overrides, validates everything, and either
 * returns a complete problem or fails with ONE message of the form
 *     FILE:LINE: KEY: found WHAT, expected WHAT
 * (":LINE" omitted when libconfig does not know it). Nothing is partially returned.
 */
#ifndef EQTUNE_CONFIG_H
#define EQTUNE_CONFIG_H

#include <stddef.h>

#include "eqtune/comfort.h"
#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/optimizer.h"
#include "eqtune/robust.h"
#include "eqtune/track.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One design variable of the `optimize` section: eqtune_variable_spec (optimizer.h). */

#define EQTUNE_PROBLEM_WARNINGS 16

typedef struct {
  int present;                  /* 1 if the file has an `optimize` section */
  char objective[32];           /* "envelope_max" (default), "peak1", "peak2", "weighted" */
  double weights[2];            /* for "weighted"; default [1, 1] */
  size_t variable_count;
  eqtune_variable_spec *variables;
  /* constraints: NAN when not given */
  double min_gap_m;
  double balance_tolerance_m;
  double total_mass_kg;
  size_t keep_out_count;
  double (*keep_out_m)[2];      /* [keep_out_count][2], each lo < hi */
  double max_static_deflection_mm; /* service limits (interface spec §5), each > 0 */
  double max_mount_stroke_mm;
  double min_bending_frequency_Hz;
  /* algorithm */
  char global_algorithm[64];    /* default "auto"; "" = no global stage */
  char local_algorithm[64];     /* default "auto"; "" = no local stage */
  long max_evaluations;         /* default 3000 */
  double max_time_s;            /* default 0 = no limit */
  unsigned long seed;           /* default 1 */
  int pareto_points;            /* default 15; kept for old files, the front search of
                                 * `eqtune pareto` places its own sub-searches */
  char pareto_objectives[2][32];/* default "peak1", "peak2": names of the objective table */
} eqtune_optimize_spec;

/* One operating case's `set` entries as applied: "KEY=VALUE" with the resulting value written
 * in the shortest form that reads back to the same double (KEY*=FACTOR resolved, and
 * equipment.*. expanded to every unit), so that `--set` with them gives the case's vehicle. */
typedef struct {
  size_t count;
  char (*entries)[192];
} eqtune_case_sets;

typedef struct eqtune_problem {
  const char *path;             /* the file as given, whole (owned by the problem) */
  eqtune_vehicle vehicle;       /* vehicle.equipment points into the problem (owned) */
  eqtune_analysis analysis;
  eqtune_optimize_spec optimize;
  /* Ride comfort (interface spec §4), src/config/comfort_section.c. Both sections are
   * optional; a comfort command or objective needs has_track and at least one speed. */
  int has_track;                /* 1 if the file has a `track` section */
  eqtune_track_spec track;      /* table arrays owned by the problem */
  int has_comfort;              /* 1 if the file has a `comfort` section */
  eqtune_comfort_spec comfort;  /* speeds_kmh owned by the problem; none = excitation's */
  /* Values outside the range of real rail vehicles (eqtune_vehicle_plausibility): warnings,
   * the problem is valid. Each is one message "FILE:LINE: KEY: found X, expected Y: SLIP?";
   * warning_count may exceed EQTUNE_PROBLEM_WARNINGS (the first ones are kept). */
  size_t warning_count;
  char warnings[EQTUNE_PROBLEM_WARNINGS][480];
  /* Operating cases and scatter (interface spec §5), src/config/robust_section.c. Without a
   * `cases` list there is one case, "nominal", the vehicle above. */
  int has_cases;                /* 1 if the file has a `cases` list */
  size_t case_count;            /* >= 1 */
  eqtune_robust_case *cases;    /* each vehicle's equipment owned by the problem */
  eqtune_case_sets *case_sets;  /* [case_count] */
  int cases_mean;               /* optimize.cases = "mean" (default "max") */
  int has_scatter;              /* 1 if the file has a `scatter` section */
  eqtune_scatter_spec scatter;  /* draws and params owned by the problem */
  eqtune_statistic statistic;   /* scatter.statistic; default p95 */
  /* optimize.robust = true: the searches, sweeps and what-ifs take robust values; the
   * objective of eqtune_problem_optimizer_settings then points at robust_objective (its
   * pointers into this problem; robust_kinds is its spec.objective). */
  int robust;
  eqtune_robust_objective robust_objective;
  eqtune_objective_spec robust_kinds;
} eqtune_problem;

/* Load and validate `path` ("-" reads standard input), after applying `override_count`
 * strings "KEY=VALUE" (KEY a dotted path; equipment by name: "equipment.eq1.position_m").
 * Errors: EQTUNE_EPARSE (syntax), EQTUNE_EINVAL (content), EQTUNE_EIO (cannot read). */
eqtune_status eqtune_problem_load(const char *path, size_t override_count,
                                  const char *const *overrides, eqtune_problem **out,
                                  eqtune_error *err);
void eqtune_problem_destroy(eqtune_problem *problem); /* NULL does nothing */

/* The optimiser settings the problem's optimize section asks for: objective (kind, weights,
 * and the track and comfort sections for the comfort objectives, borrowed from `problem`),
 * constraints (keep_out_m borrowed), algorithms, budget, time limit and seed; everything else
 * as eqtune_optimizer_settings_default(). EINVAL if the objective is not in the objective
 * table (the reader refuses such files already). */
eqtune_status eqtune_problem_optimizer_settings(const eqtune_problem *problem,
                                               eqtune_optimizer_settings *settings,
                                               eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_CONFIG_H */
