#ifndef EQTUNE_ENVELOPE_INTERNAL_H
#define EQTUNE_ENVELOPE_INTERNAL_H

#include "eqtune/envelope.h"

struct eqtune_envelope_ws {
  double first_bending_Hz; /* BENDING_SPLIT: the first bending frequency, units rigid */
  const eqtune_model *model;
  eqtune_analysis analysis;
  eqtune_solver *solver;
  size_t point_count;
  double *points_m;
  size_t grid_count;
  double *grid_Hz;
  double *value;      /* [grid_count] E(f_i) */
  double *position_m; /* [grid_count] */
  /* scratch of the peak search, indexed like the samples it runs on (the band grid or the
   * adaptive scan's samples); sized for `scratch_count` samples, grown on demand */
  size_t scratch_count;
  double *work;       /* [scratch_count] heights for prominence */
  double *valley;     /* [scratch_count] refined minima by sample index */
  eqtune_peak *peaks; /* [scratch_count / 2 + 1] */
  size_t *peak_index; /* sample index of each peak */
  /* the prominence pass's scratch, for prom_capacity samples, allocated on first use */
  size_t prom_capacity;
  size_t *iwork;      /* [9 prom_capacity + 16] */
  double *dwork;      /* [prom_capacity] valley keys */
  size_t peak_count;
  /* the adaptive scan's samples (EQTUNE_SCAN_ADAPTIVE), grown on demand and kept between
   * evaluations so that an optimiser's calls do not allocate */
  size_t scan_capacity, scan_count; /* scan_count: samples of the last adaptive scan */
  struct eqtune_scan_sample *scan;  /* [scan_capacity] */
  struct eqtune_scan_sample *merge; /* [scan_capacity] the next pass's samples, swapped in */
  double *scan_f, *scan_value, *scan_position; /* [scan_capacity] the samples, sorted by f */
  size_t evaluations; /* envelope evaluations since the objective evaluation started */
  eqtune_progress_fn progress;
  void *progress_user;
};

/* One envelope sample of the adaptive scan. */
struct eqtune_scan_sample {
  double f, value, position;
};

/* E(f) and its position at one frequency. */
eqtune_status eqt_envelope_point(eqtune_envelope_ws *ws, double f_Hz, double *value,
                                    double *position_m, eqtune_error *err);

#endif
