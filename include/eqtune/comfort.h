/* eqtune: ride comfort of the car body under track irregularity (interface spec §4).
 *
 * At speed v (m/s) a wheel sees the temporal spectrum S_t(f) = S_n(f/v)/v (m²/Hz); the body's
 * acceleration PSD at a response point x is S_a(x, f) = |H_a(x, f)|² S_t(f), H_a the
 * acceleration FRF of the solver with the wheelset delays at v. Four indices per point:
 *   a_rms_m_s2  = sqrt(∫ S_a df)
 *   wb_rms_m_s2 = sqrt(∫ |W_b|² S_a df)              EN 12299 W_b
 *   wk_rms_m_s2 = sqrt(∫ |W_k|² S_a df)              ISO 2631-1 W_k
 *   sperling_wz = (2 ∫ (100 B)² S_a df)^0.15         Sperling, vertical B(f), 0.5–30 Hz
 * over the comfort band (Sperling: over 0.5–30 Hz within it). Formulas, sources and the
 * integration accuracy: docs/comfort.md.
 *
 * The spectrum comes in as a callback, so that this module does not depend on track.h (the two
 * are peers); eqtune_track_psd_cb (track.h) has the right signature.
 *
 * Life cycle: eqtune_comfort_ws_create (spec, speeds, points, spectrum), then
 * eqtune_comfort_eval for any number of vehicles (one model per speed and one FRF per
 * quadrature node, reused for every point), eqtune_comfort_ws_destroy. The default rule is
 * adaptive (its nodes follow the vehicle's resonances), so the spectrum callback is called by
 * eqtune_comfort_eval as well. A workspace is used by one thread at a time.
 */
#ifndef EQTUNE_COMFORT_H
#define EQTUNE_COMFORT_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One-sided spatial PSD S_n(n) in m²/(cycle/m) at n cycles/m (>= 0, finite; 0 where the
 * spectrum is not defined). Must not fail. */
typedef double (*eqtune_spatial_psd_fn)(const void *user, double n_cycles_per_m);

/* The comfort indices, in the order of the `results` arrays of §4. */
typedef enum {
  EQTUNE_COMFORT_A_RMS = 0,    /* m/s² */
  EQTUNE_COMFORT_WB_RMS = 1,   /* m/s², EN 12299 W_b */
  EQTUNE_COMFORT_WK_RMS = 2,   /* m/s², ISO 2631-1 W_k */
  EQTUNE_COMFORT_SPERLING = 3, /* dimensionless Wz */
  EQTUNE_COMFORT_INDEX_COUNT
} eqtune_comfort_index;

/* "a_rms_m_s2", "wb_rms_m_s2", "wk_rms_m_s2", "sperling_wz"; NULL when out of range. */
const char *eqtune_comfort_index_name(eqtune_comfort_index index);

/* Frequency weightings of §4, as complex values (re, im) and magnitudes. */
typedef enum {
  EQTUNE_WEIGHTING_WB = 0,       /* EN 12299 W_b (complex transfer function) */
  EQTUNE_WEIGHTING_WK = 1,       /* ISO 2631-1 W_k (complex transfer function) */
  EQTUNE_WEIGHTING_SPERLING = 2, /* Sperling's vertical B(f) (a real gain) */
  EQTUNE_WEIGHTING_COUNT
} eqtune_weighting;

/* |W(f)| at f > 0 Hz; 0 for f <= 0 or an unknown weighting. */
double eqtune_weighting_gain(eqtune_weighting w, double f_Hz);
/* W(i2πf) as (re, im); Sperling's B is returned with im = 0. */
void eqtune_weighting_value(eqtune_weighting w, double f_Hz, double reim[2]);

/* The quadrature on the frequency grid (docs/comfort.md, "Integration"). */
typedef enum {
  EQTUNE_COMFORT_QUADRATURE_SIMPSON = 0,   /* three-point rule on pairs of step_Hz panels */
  EQTUNE_COMFORT_QUADRATURE_TRAPEZOID = 1, /* the trapezoid rule on the step_Hz grid */
  EQTUNE_COMFORT_QUADRATURE_ADAPTIVE = 2,  /* adaptive Gauss-Kronrod between the breaks (default) */
  EQTUNE_COMFORT_QUADRATURE_COUNT
} eqtune_comfort_quadrature;

/* "simpson", "trapezoid", "adaptive" (the problem-file spelling of comfort.quadrature); NULL if
 * unknown. */
const char *eqtune_comfort_quadrature_name(eqtune_comfort_quadrature q);

/* Where the comfort indices are evaluated (comfort.points / comfort.points_m). */
typedef enum {
  EQTUNE_COMFORT_POINTS_ANALYSIS = 0, /* the analysis' response points (default), or with
                                       * passenger_area_m those within it plus its ends */
  EQTUNE_COMFORT_POINTS_LIST = 1,     /* points_m as given */
  EQTUNE_COMFORT_POINTS_EN12299 = 2,  /* EN 12299's measuring positions: the floor over each
                                       * bogie centre and at the body centre L/2, ascending */
  EQTUNE_COMFORT_POINTS_COUNT
} eqtune_comfort_points_kind;

/* "analysis", "list", "en12299" (the spelling of comfort.points); NULL if unknown. */
const char *eqtune_comfort_points_name(eqtune_comfort_points_kind kind);

typedef struct {
  double band_Hz[2];         /* 0 < lo < hi; default [0.5, 40] */
  double step_Hz;            /* grid step of simpson and trapezoid, > 0, at most the band
                              * width; default 0.01 (checked, not used by adaptive) */
  eqtune_comfort_quadrature quadrature; /* default adaptive */
  size_t speed_count;        /* 0: the excitation's speed_kmh (coherent → EQTUNE_EINVAL) */
  const double *speeds_kmh;  /* speed_count entries, each > 0 (borrowed; the ws copies) */
  /* Spatial frequencies (cycles/m) where the spectrum is not smooth (eqtune_track_breaks_n_per_m);
   * the adaptive rule splits its pieces at v·n (borrowed; the ws copies). Not a problem-file key:
   * whoever connects the track sets it. */
  size_t spectrum_break_count;
  const double *spectrum_breaks_n_per_m;
  /* The response points (eqtune_comfort_points): kind, the list (LIST: point_count >= 1
   * positions on the body, borrowed) and the passenger area [a, b] (ANALYSIS only; {0, 0} =
   * none, else 0 <= a < b <= L). */
  eqtune_comfort_points_kind points_kind;
  size_t point_count;
  const double *points_m;
  double passenger_area_m[2];
} eqtune_comfort_spec;

/* band [0.5, 40] Hz, step 0.01 Hz, adaptive, no speeds (use the excitation's), no spectrum
 * breaks. */
eqtune_comfort_spec eqtune_comfort_spec_default(void);

/* Returns 1 if `spec` is valid and, with `excitation` as the fallback when it lists no speed,
 * gives at least one speed; else 0 and fills `issue` (keys "comfort.band_Hz",
 * "comfort.step_Hz", "comfort.quadrature", "comfort.speeds_kmh"). `excitation` may be NULL
 * (no fallback). */
int eqtune_comfort_check(const eqtune_comfort_spec *spec, const eqtune_excitation *excitation,
                         eqtune_issue *issue);

/* Returns 1 if the response points of `spec` fit `vehicle`'s body (LIST: at least one, each
 * in [0, L]; the passenger area 0 <= a < b <= L and only with the ANALYSIS kind), else 0 and
 * fills `issue` (keys "comfort.points_m", "comfort.points_m.[i]", "comfort.passenger_area_m"). */
int eqtune_comfort_check_points(const eqtune_comfort_spec *spec, const eqtune_vehicle *vehicle,
                                eqtune_issue *issue);

/* The comfort response points of `spec` for `vehicle` (checked by eqtune_comfort_check_points)
 * with the analysis' response step: writes them to x_m (may be NULL) and returns how many
 * there are. ANALYSIS: eqtune_response_points(L, response_step_m), with a passenger area the
 * points inside [a, b] and a and b themselves; LIST: points_m; EN12299: the two bogie centres
 * and exactly L/2, ascending. */
size_t eqtune_comfort_points(const eqtune_comfort_spec *spec, const eqtune_vehicle *vehicle,
                             double response_step_m, double *x_m);

/* The worst seat of one index: its value, where, and at which speed. */
typedef struct {
  double value;
  double position_m;
  double speed_kmh;
} eqtune_comfort_worst;

/* Everything one evaluation gives. Arrays are owned by the workspace (borrowed, valid until
 * the next eqtune_comfort_eval on it or its destruction). */
typedef struct {
  size_t point_count, speed_count;
  const double *points_m;   /* [point_count] */
  const double *speeds_kmh; /* [speed_count], in the order given */
  /* index i at speed s, point k: values[(s * EQTUNE_COMFORT_INDEX_COUNT + i) * point_count + k] */
  const double *values;
  /* worst point of index i at speed s: per_speed[s * EQTUNE_COMFORT_INDEX_COUNT + i] */
  const eqtune_comfort_worst *per_speed;
  /* worst over points and speeds; ties: to the smaller x within a speed, to the earlier speed
   * across speeds */
  eqtune_comfort_worst worst[EQTUNE_COMFORT_INDEX_COUNT];
} eqtune_comfort_result;

/* The value of index i at speed s and point k of `r`. */
static inline double eqtune_comfort_value(const eqtune_comfort_result *r, size_t s,
                                          eqtune_comfort_index i, size_t k) {
  return r->values[(s * EQTUNE_COMFORT_INDEX_COUNT + (size_t)i) * r->point_count + k];
}

typedef struct eqtune_comfort_ws eqtune_comfort_ws;

/* Build a workspace: the speeds (spec's, else excitation->speed_kmh) and, per speed, the
 * pieces of the band between the breaks (band edges, the cut-offs, Sperling's 0.5 and 30 Hz,
 * the spectrum's breaks v·n of spec->spectrum_breaks_n_per_m); the fixed rules (simpson,
 * trapezoid) also sample the spectrum psd(user, f/v)/v and the weightings on their grid here.
 * `psd` and `psd_user` must stay valid until the workspace is destroyed (the adaptive rule
 * calls psd in eqtune_comfort_eval; here it checks the spectrum at 65 points per piece).
 * `support_n_per_m` (may be NULL = [0, ∞)) is where the spectrum is nonzero: its edges
 * f = v·n are breaks, so that no quadrature panel straddles the cut-off (docs/comfort.md,
 * "Integration"). `x_m`: point_count response positions (copied). Errors: EQTUNE_EINVAL
 * ("comfort.speeds_kmh: ..." etc.), EQTUNE_ENOMEM. */
eqtune_status eqtune_comfort_ws_create(const eqtune_comfort_spec *spec,
                                       const eqtune_excitation *excitation, size_t point_count,
                                       const double *x_m, eqtune_spatial_psd_fn psd,
                                       const void *psd_user, const double *support_n_per_m,
                                       eqtune_comfort_ws **out, eqtune_error *err);
void eqtune_comfort_ws_destroy(eqtune_comfort_ws *ws); /* NULL does nothing */

/* Number of frequencies (FRF evaluations) one eqtune_comfort_eval costs, over all speeds
 * (adaptive rule: those of the last evaluation, 0 before the first). */
size_t eqtune_comfort_ws_frequency_count(const eqtune_comfort_ws *ws);

/* The indices of `vehicle` (its excitation is ignored: the workspace's speeds are used, with
 * the wheelset delays of §1). Every response position must lie on the body. Errors: those of
 * eqtune_model_create / eqtune_solver_*; on failure *result is untouched, but a result
 * borrowed from an earlier call on this ws is no longer valid. Cost: one model and solver per
 * speed, one FRF per frequency (eqtune_comfort_ws_frequency_count) for all points. */
eqtune_status eqtune_comfort_eval(eqtune_comfort_ws *ws, const eqtune_vehicle *vehicle,
                                  const eqtune_comfort_result **result, eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_COMFORT_H */
