/* The "robust" member of the optimisation commands' JSON and their table line (interface spec
 * §5, optimize.robust = true): for a reported design, the statistic, the sample count, each
 * operating case's robust value of the optimised kind, their worst case (or weighted mean)
 * and the nominal value of the design itself. */
#ifndef EQTUNE_CLI_ROBUST_BLOCK_H
#define EQTUNE_CLI_ROBUST_BLOCK_H

#include <stdio.h>

#include "cli/record.h"
#include "eqtune/config.h"
#include "eqtune/optimizer.h"
#include "eqtune/robust.h"

/* `"robust": {...}` for the design x of `d` and the objective `objective` (its kind; the
 * robust pointer is not used), when the problem has optimize.robust; nothing otherwise.
 * Returns 0, or EXIT_FAILURE_OTHER after a message naming the problem. */
int robust_block_json(json_writer *w, const eqtune_problem *p, const eqtune_design *d, const double *x,
                      const eqtune_objective_spec *objective);
/* The same as one table line "robust KIND: nominal V0, STATISTIC over N samples: CASE V, ...,
 * worst case V" into m; nothing without optimize.robust. */
int robust_block_table(FILE *m, const eqtune_problem *p, const eqtune_design *d, const double *x,
                       const eqtune_objective_spec *objective);
/* The same in two steps, for a vehicle (whatif's sides): robust_block_of computes (nothing
 * without optimize.robust: b->present 0), robust_block_write_json / _line write (nothing when
 * not present), robust_block_free frees. */
typedef struct {
  int present;
  const eqtune_problem *problem;
  size_t kind_count;                /* 1, or 2 for pareto (then each value is a pair) */
  eqtune_objective_kind kinds[2];
  double value[2], nominal[2];
  eqtune_robust_result *result;
} robust_block;
/* `second` (may be NULL): pareto's second objective, its kind also reported. */
int robust_block_of(const eqtune_problem *p, const eqtune_vehicle *v, const eqtune_objective_spec *objective,
                    const eqtune_objective_spec *second, robust_block *b);
/* pareto: "robust" of the design x of d for both objectives; each value a pair in the order of
 * the front's "objectives". */
int robust_block_json_pair(json_writer *w, const eqtune_problem *p, const eqtune_design *d, const double *x,
                           const eqtune_objective_spec *first, const eqtune_objective_spec *second);
int robust_block_table_pair(FILE *m, const eqtune_problem *p, const eqtune_design *d, const double *x,
                            const eqtune_objective_spec *first, const eqtune_objective_spec *second,
                            const char *label);
void robust_block_write_json(json_writer *w, const robust_block *b);
void robust_block_write_line(FILE *m, const robust_block *b, const char *label);
void robust_block_free(robust_block *b);
/* optimize.robust: evaluations times the evaluations per robust value (each case, once as given
 * and once per sample); else `evaluations` (also for p NULL). For the work limit. */
double robust_block_work(const eqtune_problem *p, double evaluations);
/* The keys of the work limit's message: `keys`, or with optimize.robust a text naming the
 * samples and cases as well. */
const char *robust_block_work_keys(const eqtune_problem *p, const char *keys);

#endif /* EQTUNE_CLI_ROBUST_BLOCK_H */
