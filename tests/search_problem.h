/* Loading a problem file into a design and optimiser settings, as the CLI does
 * (src/cli/optimize_cmds.c settings_from_problem), for test_search.c and test_pareto.c. */
#ifndef EQTUNE_TEST_SEARCH_PROBLEM_H
#define EQTUNE_TEST_SEARCH_PROBLEM_H

#include <stdio.h>
#include <string.h>
#include <time.h>

#include "eqtune/config.h"
#include "eqtune/optimizer.h"

#ifndef EQTUNE_SOURCE_DIR
#define EQTUNE_SOURCE_DIR "."
#endif

typedef struct {
  eqtune_problem *pb;
  eqtune_design *design;
  eqtune_optimizer_settings set;
} loaded_problem;

/* path relative to the source tree; 0 on success */
static inline int load_problem(const char *rel, loaded_problem *lp) {
  char path[1024];
  snprintf(path, sizeof path, "%s/%s", EQTUNE_SOURCE_DIR, rel);
  eqtune_error err;
  memset(lp, 0, sizeof *lp);
  if (eqtune_problem_load(path, 0, NULL, &lp->pb, &err) != EQTUNE_OK) {
    printf("  cannot load %s: %s\n", path, err.msg);
    return 1;
  }
  const eqtune_optimize_spec *o = &lp->pb->optimize;
  eqtune_optimizer_settings *s = &lp->set;
  *s = eqtune_optimizer_settings_default();
  if (!eqtune_objective_kind_from_name(o->objective, &s->objective.kind)) return 1;
  s->objective.weights[0] = o->weights[0];
  s->objective.weights[1] = o->weights[1];
  s->constraints.min_gap_m = o->min_gap_m;
  s->constraints.balance_tolerance_m = o->balance_tolerance_m;
  s->constraints.total_mass_kg = o->total_mass_kg;
  s->constraints.keep_out_count = o->keep_out_count;
  s->constraints.keep_out_m = (const double (*)[2])o->keep_out_m;
  snprintf(s->global_algorithm, sizeof s->global_algorithm, "%s", o->global_algorithm);
  snprintf(s->local_algorithm, sizeof s->local_algorithm, "%s", o->local_algorithm);
  s->max_evaluations = o->max_evaluations;
  s->max_time_s = o->max_time_s;
  s->seed = o->seed;
  if (eqtune_design_create(&lp->pb->vehicle, o->variable_count, o->variables, &lp->design, &err) != EQTUNE_OK) {
    printf("  %s: %s\n", path, err.msg);
    return 1;
  }
  return 0;
}

static inline void unload_problem(loaded_problem *lp) {
  eqtune_design_destroy(lp->design);
  eqtune_problem_destroy(lp->pb);
  memset(lp, 0, sizeof *lp);
}

static inline double wall_s(void) {
  struct timespec ts;
  timespec_get(&ts, TIME_UTC);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
