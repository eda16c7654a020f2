/* eqtune: objectives — one number that says how much a vehicle's body vibrates.
 *
 * The objective module is one entry point over the solver: a vehicle and its analysis in, the
 * envelope/peak evaluation and the objective value out. Ride-comfort objectives (interface spec
 * §4) also evaluate the comfort indices under the track spectrum at the comfort speeds; the
 * objective module is where the track (spectra) and comfort (indices) modules meet.
 */
#ifndef EQTUNE_OBJECTIVE_H
#define EQTUNE_OBJECTIVE_H

#include "eqtune/comfort.h"
#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/track.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  EQTUNE_OBJECTIVE_ENVELOPE_MAX = 0, /* envelope_max */
  EQTUNE_OBJECTIVE_PEAK1 = 1,        /* height of peak1 */
  EQTUNE_OBJECTIVE_PEAK2 = 2,        /* height of peak2 */
  EQTUNE_OBJECTIVE_WEIGHTED = 3,     /* w1·peak1 + w2·peak2 */
  EQTUNE_OBJECTIVE_SPERLING_MAX = 4, /* the worst Sperling Wz over points and speeds (spec §4) */
  EQTUNE_OBJECTIVE_WB_RMS_MAX = 5,   /* the worst EN 12299 W_b rms, m/s² */
  EQTUNE_OBJECTIVE_WK_RMS_MAX = 6,   /* the worst ISO 2631-1 W_k rms, m/s² */
  /* the highest peak strictly inside the band (spec §1's peaks); with no peak, envelope_max:
   * unlike envelope_max it cannot be set by a band edge, i.e. by the tail of a resonance
   * outside the band (docs/model.md, "Objectives and the band edge") */
  EQTUNE_OBJECTIVE_PEAK_MAX = 7,
  EQTUNE_OBJECTIVE_STROKE_MAX_MM = 8, /* the largest 3σ mount stroke over units and speeds, mm (§5) */
  EQTUNE_OBJECTIVE_COUNT
} eqtune_objective_kind;

struct eqtune_robust_objective; /* robust.h */

typedef struct {
  eqtune_objective_kind kind;
  double weights[2]; /* WEIGHTED only, >= 0 */
  /* Comfort kinds only (EQTUNE_NEEDS_COMFORT): the track spectrum and the comfort settings,
   * borrowed for the duration of each call; NULL otherwise. */
  const eqtune_track_spec *track;
  const eqtune_comfort_spec *comfort;
  /* With the comfort pass, also compute the mount strokes (the stroke_max_mm kind always
   * does): set when a stroke limit is searched with a comfort objective, one pass for both. */
  int strokes;
  /* optimize.robust (interface spec §5): NULL for the nominal value. Else
   * eqtune_objective_evaluate gives the robust value, and a search's evaluations get it
   * through eqtune_objective_robust (robust.h); borrowed. */
  const struct eqtune_robust_objective *robust;
} eqtune_objective_spec;

/* What an objective needs computed for a vehicle (bit set). */
enum { EQTUNE_NEEDS_ENVELOPE = 1u << 0, EQTUNE_NEEDS_COMFORT = 1u << 1 };

/* The largest mount stroke of a vehicle under the track (interface spec §5, "Service limits"):
 * 3 · sqrt(∫ |H_u − H(x_u)|² S_t df) in mm, the largest over the elastic units and the comfort
 * speeds, which unit and at which speed (ties: the lower unit index, the earlier speed). */
typedef struct {
  double stroke_mm;  /* 0 with no elastic unit */
  size_t unit;       /* index into the vehicle's equipment; SIZE_MAX with no elastic unit */
  double speed_kmh;
} eqtune_stroke_worst;

/* The objective kinds, in one table: the problem-file reader, the optimiser, sweeps, reports
 * and the help texts all take their names and values from here (docs/architecture.md: a new
 * kind is one entry of this table plus its evaluation). The entry is opaque: ask it with the
 * functions below, by kind. */
typedef struct eqtune_objective_kind_info eqtune_objective_kind_info;

/* The table entry of `kind`; NULL when out of range (a check that a kind is known). */
const eqtune_objective_kind_info *eqtune_objective_kind_info_of(eqtune_objective_kind kind);
/* One line for help texts, e.g. "the height of peak1 (...)"; NULL when out of range. */
const char *eqtune_objective_kind_description(eqtune_objective_kind kind);
/* What the kind needs computed (EQTUNE_NEEDS_*); 0 when out of range. */
unsigned eqtune_objective_kind_needs(eqtune_objective_kind kind);

/* Problem-file spelling <-> kind; returns 0 / NULL when unknown. */
int eqtune_objective_kind_from_name(const char *name, eqtune_objective_kind *kind);
const char *eqtune_objective_kind_name(eqtune_objective_kind kind);

/* The value of an envelope objective for an evaluated envelope. A missing peak (reported as null,
 * or for peak_max no peak in the band) counts as envelope_max: an optimiser must not be able to win by making a peak disappear into
 * a shoulder of the other one. A comfort kind needs the comfort evaluation: NAN here (use
 * eqtune_objective_evaluate). */
double eqtune_objective_value(const eqtune_objective_spec *spec,
                              const eqtune_envelope_summary *result);

/* Evaluate a vehicle: build its model, compute the envelope over the analysis band, its peaks,
 * (comfort kinds: the comfort indices at the analysis' response points, under spec->track at
 * spec->comfort's speeds) and the objective. `result` (the envelope's) may be NULL.
 * Thread-safe (no shared state). A comfort kind without spec->track or spec->comfort, or with
 * no speed, is EQTUNE_EINVAL. */
eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle,
                                        const eqtune_analysis *analysis,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_envelope_summary *result, eqtune_error *err);

/* What one evaluation computed, for callers that apply several objective kinds to it afterwards
 * (the optimiser's archive of evaluations, a Pareto front of two kinds). */
typedef struct {
  eqtune_envelope_summary envelope; /* envelope_max, peak1, peak2 (eqtune_envelope_summarize) */
  int has_comfort;                  /* comfort_worst computed */
  eqtune_comfort_worst comfort_worst[EQTUNE_COMFORT_INDEX_COUNT];
  int has_stroke;                   /* stroke computed (a stroke_max_mm kind or spec.strokes) */
  eqtune_stroke_worst stroke;       /* the largest mount stroke (same pass as the comfort) */
  /* eqtune_objective_robust: each kind's robust value over the cases and samples (spec §5);
   * eqtune_objective_value_of then gives these instead of the nominal ones */
  int has_robust;
  double robust[EQTUNE_OBJECTIVE_COUNT];
} eqtune_objective_evaluation;

/* Evaluate a vehicle once for every objective kind: its model, the envelope over the analysis
 * band and its peaks; with `comfort` non-NULL (a spec whose track and comfort are the comfort
 * kinds' settings; its kind is not used) also the worst of each comfort index, as
 * eqtune_objective_evaluate computes it (EQTUNE_EINVAL when comfort->track or ->comfort is NULL
 * or has no speed). `peaks` (may be NULL; then peaks_cap is 0): the peaks_cap most prominent
 * of the envelope's peaks (ties: the lower frequency), in ascending frequency like the full
 * list, their number in *peak_count. Thread-safe (no shared state). */
eqtune_status eqtune_objective_evaluate_all(const eqtune_vehicle *vehicle,
                                            const eqtune_analysis *analysis,
                                            const eqtune_objective_spec *comfort,
                                            eqtune_objective_evaluation *out, eqtune_peak *peaks,
                                            size_t peaks_cap, size_t *peak_count,
                                            eqtune_error *err);

/* The largest mount stroke of `vehicle` under spec->track at spec->comfort's speeds (its kind
 * is not used), from one comfort pass at a single response point: what
 * eqtune_objective_evaluate_all reports as `stroke`, bit for bit. With `per_unit_mm` non-NULL
 * (speed_count × equipment_count doubles, speed-major) also each unit's 3σ stroke in mm at each
 * speed (0 for a rigid unit); *speed_count (may be NULL) receives the number of speeds.
 * EQTUNE_EINVAL as for the comfort kinds. Thread-safe. */
eqtune_status eqtune_objective_stroke(const eqtune_vehicle *vehicle, const eqtune_objective_spec *spec,
                                      eqtune_stroke_worst *worst, double *per_unit_mm,
                                      size_t per_unit_cap, size_t *speed_count, eqtune_error *err);

/* The largest stroke of a comfort result (3σ, mm), as the evaluation reports it. */
eqtune_stroke_worst eqtune_objective_stroke_of(const eqtune_comfort_result *r,
                                               const eqtune_vehicle *vehicle);

/* The value of `spec` for an evaluation; a comfort kind of an evaluation without comfort is
 * NAN. Equals eqtune_objective_evaluate's value for the same vehicle, bit for bit. With the
 * robust values (has_robust), the kind's robust value. */
double eqtune_objective_value_of(const eqtune_objective_spec *spec,
                                 const eqtune_objective_evaluation *evaluation);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_OBJECTIVE_H */
