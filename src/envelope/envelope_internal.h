#ifndef EQTUNE_ENVELOPE_INTERNAL_H
#define EQTUNE_ENVELOPE_INTERNAL_H

#include "eqtune/envelope.h"

struct eqtune_envelope_ws {
  const eqtune_model *model;
  eqtune_analysis analysis;
  eqtune_solver *solver;
  size_t point_count;
  double *points_m;
  size_t grid_count;
  double *grid_Hz;
  double *value;      /* [grid_count] E(f_i) */
  double *position_m; /* [grid_count] */
  double *work;       /* [grid_count] scratch for prominence */
  double *valley;     /* [grid_count] refined minima by grid index, scratch */
  eqtune_peak *peaks; /* [grid_count / 2 + 1] */
  size_t *peak_index; /* grid index of each peak */
  size_t peak_count;
  eqtune_progress_fn progress;
  void *progress_user;
};

/* E(f) and its position at one frequency. */
eqtune_status eqtune_envelope_point(eqtune_envelope_ws *ws, double f_Hz, double *value,
                                    double *position_m, eqtune_error *err);

#endif
