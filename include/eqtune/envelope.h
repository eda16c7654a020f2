/* eqtune: the analysis settings, the upper envelope of the response over the body, its peaks,
 * and the objective evaluation that the optimiser calls (interface spec §1).
 */
#ifndef EQTUNE_ENVELOPE_H
#define EQTUNE_ENVELOPE_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/solver.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How eqtune_envelope_summarize finds the envelope's peaks (docs/model.md §3.1). */
typedef enum {
  /* Samples spaced by the narrowest possible resonance (a fraction of f·η_min(f), the modal
   * strain-energy bound on the half-power width, capped by the running-speed delays), bisected
   * where the samples suggest a hidden extremum; independent of step_Hz except for the floor
   * of the spacing. The default: ~10x fewer envelope evaluations than the grid. */
  EQTUNE_SCAN_ADAPTIVE = 0,
  /* Every frequency of the step_Hz band grid (what the adaptive scan is tested against). */
  EQTUNE_SCAN_GRID = 1,
  EQTUNE_SCAN_COUNT
} eqtune_scan;

/* "adaptive", "grid"; NULL when out of range. */
const char *eqtune_scan_name(eqtune_scan scan);
/* The inverse; returns 0 when the name is unknown. */
int eqtune_scan_from_name(const char *name, eqtune_scan *scan);

/* Which two of the kept peaks are peak1 and peak2.
 *  PROMINENCE     the two most prominent, by frequency (interface spec §1; the default).
 *  BENDING_SPLIT  the paper's reading of "first and second peak": the two peaks into which
 *                 the first vertical bending resonance splits. peak1 is the highest peak
 *                 below, peak2 the highest above, the first bending frequency of the vehicle
 *                 with every unit rigidly fixed (eqtune_first_bending_Hz, modes.h: 9.235 Hz
 *                 for Table 2). A side without a peak is null, as in the spec. Costs one modes
 *                 computation per workspace. */
typedef enum {
  EQTUNE_PEAK_PAIR_PROMINENCE = 0,
  EQTUNE_PEAK_PAIR_BENDING_SPLIT = 1,
  EQTUNE_PEAK_PAIR_COUNT
} eqtune_peak_pair;

/* "prominence", "bending_split"; NULL out of range. */
const char *eqtune_peak_pair_name(eqtune_peak_pair pair);
int eqtune_peak_pair_from_name(const char *name, eqtune_peak_pair *pair);

typedef struct {
  double band_Hz[2];      /* 0 < band_Hz[0] < band_Hz[1] */
  double step_Hz;         /* > 0, at most the band width */
  double response_step_m; /* > 0, at most the body length */
  eqtune_quantity quantity;
  double min_prominence;  /* >= 0, fraction of envelope_max */
  eqtune_scan scan;       /* how eqtune_envelope_summarize samples the band (envelope and frf
                           * output, eqtune_envelope_compute, always use the step_Hz grid) */
  eqtune_peak_pair peak_pair; /* which two peaks are peak1 and peak2 (default PROMINENCE) */
} eqtune_analysis;

/* band 3–25 Hz, 0.01 Hz, 0.1 m, displacement, min_prominence 0, adaptive scan. */
eqtune_analysis eqtune_analysis_default(void);

/* The most response points along the body eqtune_analysis_check accepts (body length over
 * response_step_m): more is a slip (a length in mm), not a finer analysis. */
#define EQTUNE_MAX_RESPONSE_POINTS 100000

/* Returns 1 if valid for a body of the given length, else 0 and fills `issue` (keys
 * "analysis.band_Hz", "analysis.step_Hz", ...). */
int eqtune_analysis_check(const eqtune_analysis *analysis, double body_length_m,
                          eqtune_issue *issue);

/* Response points x_k = k·step, k = 0, 1, … plus L itself (both ends always included).
 * Returns the count; writes the points when x_m is not NULL (call once with NULL to size). */
size_t eqtune_response_points(double body_length_m, double response_step_m, double *x_m);

/* Frequency grid of the band: f_i = f_lo + i·step while f_i < f_hi (within 1e-9 of a step),
 * then f_hi itself. Returns the count; writes when f_Hz is not NULL. */
size_t eqtune_band_grid(const double band_Hz[2], double step_Hz, double *f_Hz);

typedef struct {
  double frequency_Hz;
  double value;       /* envelope height, units of the analysis quantity */
  double position_m;  /* where on the body the envelope maximum sits */
  double prominence;  /* topographic prominence within the band */
} eqtune_peak;

/* The objective evaluation: what the optimiser and the `peaks` command need. */
typedef struct {
  double envelope_max;         /* max of E over the closed band, refined */
  double envelope_max_frequency_Hz;
  double envelope_max_position_m;
  int has_peak1, has_peak2;    /* 0 when the peak does not exist (reported as null) */
  eqtune_peak peak1, peak2;    /* the two most prominent peaks, peak1 the lower frequency */
  size_t peak_count;           /* all peaks kept after the prominence filter */
  size_t evaluations;          /* envelope evaluations E(f) this result took (scan, peak and
                                * valley refinement): the cost measure of the scan */
  int has_peak_max;            /* 0 when no peak is kept (then peak_max is not set) */
  eqtune_peak peak_max;        /* the highest kept peak, strictly inside the band */
} eqtune_envelope_summary;

typedef struct eqtune_envelope_ws eqtune_envelope_ws;

/* A workspace that evaluates envelopes and peaks for one model and analysis. */
eqtune_status eqtune_envelope_ws_create(const eqtune_model *model,
                                        const eqtune_analysis *analysis,
                                        eqtune_envelope_ws **out, eqtune_error *err);
/* The same over `n_points` given response points x_m (copied, each in [0, L]) instead of the
 * analysis' response_step_m grid: with one point, the "envelope" is that point's |H| and its
 * peaks are the peaks of a single response curve (the paper's Figures 2-5). */
eqtune_status eqtune_envelope_ws_create_at(const eqtune_model *model,
                                           const eqtune_analysis *analysis, size_t n_points,
                                           const double *x_m, eqtune_envelope_ws **out,
                                           eqtune_error *err);
void eqtune_envelope_ws_destroy(eqtune_envelope_ws *ws);

/* Optional progress report during long computations: called with (done, total) from the
 * thread that runs the computation, at most every few hundred frequencies. Returning nonzero
 * stops the computation with EQTUNE_EINTERRUPTED. NULL removes it. */
typedef int (*eqtune_progress_fn)(void *user, size_t done, size_t total);
void eqtune_envelope_ws_set_progress(eqtune_envelope_ws *ws, eqtune_progress_fn fn, void *user);

/* The response points and the band grid of this workspace (borrowed). */
const double *eqtune_envelope_ws_points(const eqtune_envelope_ws *ws, size_t *count);
const double *eqtune_envelope_ws_grid(const eqtune_envelope_ws *ws, size_t *count);
/* The solver bound to the workspace's response points (borrowed; for frf output). */
eqtune_solver *eqtune_envelope_ws_solver(eqtune_envelope_ws *ws);

/* Envelope over the band grid: `frequency_Hz`, `value`, `position_m` each of
 * eqtune_band_grid() entries (borrowed, valid until the next call on ws). */
eqtune_status eqtune_envelope_compute(eqtune_envelope_ws *ws, const double **frequency_Hz,
                                      const double **value, const double **position_m,
                                      size_t *count, eqtune_error *err);

/* Envelope at arbitrary frequencies (caller buffers of n entries). */
eqtune_status eqtune_envelope_at(eqtune_envelope_ws *ws, size_t n, const double *frequency_Hz,
                                 double *value, double *position_m, eqtune_error *err);

/* Envelope over the band (sampled as analysis.scan says), then its peaks refined to 1e-4 Hz,
 * prominences, peak1/peak2 and envelope_max. `peaks` (borrowed, valid until the next call on
 * ws) lists every kept peak in ascending frequency; either pointer may be NULL. After an
 * adaptive scan the envelope arrays of eqtune_envelope_compute are not touched. */
eqtune_status eqtune_envelope_summarize(eqtune_envelope_ws *ws, eqtune_envelope_summary *result,
                                    const eqtune_peak **peaks, eqtune_error *err);

/* The adaptive scan refuses (EINVAL) to start with more initial samples than this. */
#define EQTUNE_SCAN_MAX_SAMPLES 4000000

/* An estimate of the envelope evaluations E(f) one eqtune_envelope_summarize makes on ws, for work
 * limits before a run: the grid's frequencies and a tenth more for the refinement (scan =
 * grid), or 3.5 times the adaptive scan's initial samples (their spacing follows the damping
 * and the wheelbase filter's period, so a slow train with a long wheelbase needs far more than
 * the grid; the bisection and the refinement of the peaks make the whole 1.5 to 5.2 times the
 * initial samples on the shipped problems, more where the peaks are dense); INFINITY when the
 * adaptive scan would refuse (more than EQTUNE_SCAN_MAX_SAMPLES). */
double eqtune_envelope_summarize_cost(const eqtune_envelope_ws *ws);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_ENVELOPE_H */
