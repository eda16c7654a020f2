/* --report DIR of eqtune robust: the envelope's band over the scatter samples and the
 * distribution of the optimised kind, per operating case (interface spec §5).
 *
 * Writes into DIR, whole or not at all (report_write_files): result.json (the command's JSON),
 * band.csv (case, frequency_Hz, p05, p50, p95, nominal: the envelope E(f) on the analysis grid,
 * its quantiles over the samples at each frequency and the nominal envelope), band.svg (those
 * curves, one panel per case), ecdf.svg (the empirical CDF of the optimised kind's sample values
 * per case with the robust value marked) and index.html, which shows both plots and links the
 * files. Each sample's vehicle is rebuilt from its factors as the robust evaluation builds it
 * (the case's vehicle, eqtune_scatter_apply). */
#ifndef EQTUNE_CLI_REPORT_ROBUST_H
#define EQTUNE_CLI_REPORT_ROBUST_H

#include <stddef.h>

#include "eqtune/robust.h"

typedef struct {
  const char *title;                   /* "eqtune robust PROBLEM" */
  const eqtune_analysis *analysis;     /* the band grid */
  const eqtune_robust_case *cases;     /* [r->case_count] */
  const eqtune_scatter_spec *scatter;  /* not NULL */
  const eqtune_robust_result *r;       /* with samples */
  eqtune_objective_kind kind;          /* the optimised kind */
  const char *statistic;               /* "p95" */
  const char *json;                    /* result.json, NUL-terminated */
} report_robust_input;

/* 0; or -1 with a one-sentence message: *dir_failed is 1 when DIR could not be written (bad
 * input), 0 when the computation or memory failed. */
int report_robust_write(const char *dir, const report_robust_input *in, char *msg, size_t msg_size,
                        int *dir_failed);

#endif
