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

/* For a reported design or vehicle: robust_block_of computes (nothing without optimize.robust:
 * b->present 0), robust_block_write_json / _line write (nothing when not present),
 * robust_block_free frees. */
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
/* robust_block_of for the design x of d. */
int robust_block_at(const eqtune_problem *p, const eqtune_design *d, const double *x,
                    const eqtune_objective_spec *objective, const eqtune_objective_spec *second,
                    robust_block *b);
/* `"robust": {...}` (each value a pair, in the order of pareto's "objectives", when the block
 * has two kinds), and the table line "robust KIND: nominal ..., robust ... (STATISTIC over N
 * samples; CASE V, ...; worst case)" with `label` (may be NULL) */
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
