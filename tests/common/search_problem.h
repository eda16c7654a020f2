/* Loading a problem file into a design and optimiser settings, as the CLI does
 * (eqtune_problem_optimizer_settings), for test_search.c and test_pareto.c. */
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
  if (eqtune_problem_optimizer_settings(lp->pb, &lp->set, &err) != EQTUNE_OK) {
    printf("  %s\n", err.msg);
    return 1;
  }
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
