/* Objectives over the envelope evaluation (include/eqtune/objective.h): the table of kinds and
 * the one evaluation entry point. */
#include "eqtune/objective.h"
#include "eqtune/robust.h"
#include "objective/objective_internal.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* peak1/peak2 as the objectives count them: a missing peak is envelope_max (objective.h). */
static double peak1_of(const eqtune_envelope_summary *r) {
  return r->has_peak1 ? r->peak1.value : r->envelope_max;
}
static double peak2_of(const eqtune_envelope_summary *r) {
  return r->has_peak2 ? r->peak2.value : r->envelope_max;
}

static double value_envelope_max(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return in->envelope->envelope_max;
}
static double value_peak1(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return peak1_of(in->envelope);
}
static double value_peak2(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return peak2_of(in->envelope);
}
static double value_weighted(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  return s->weights[0] * peak1_of(in->envelope) + s->weights[1] * peak2_of(in->envelope);
}
static double value_peak_max(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return in->envelope->has_peak_max ? in->envelope->peak_max.value : in->envelope->envelope_max;
}
static double comfort_worst(const eqtune_objective_inputs *in, eqtune_comfort_index i) {
  return in->comfort_worst ? in->comfort_worst[i].value : NAN;
}
static double value_sperling(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return comfort_worst(in, EQTUNE_COMFORT_SPERLING);
}
static double value_wb(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return comfort_worst(in, EQTUNE_COMFORT_WB_RMS);
}
static double value_wk(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return comfort_worst(in, EQTUNE_COMFORT_WK_RMS);
}

static double value_stroke(const eqtune_objective_spec *s, const eqtune_objective_inputs *in) {
  (void)s;
  return in->stroke ? in->stroke->stroke_mm : NAN;
}

static const eqtune_objective_kind_info KINDS[EQTUNE_OBJECTIVE_COUNT] = {
    {EQTUNE_OBJECTIVE_ENVELOPE_MAX, "envelope_max",
     "the largest envelope value over the closed band", EQTUNE_NEEDS_ENVELOPE, value_envelope_max},
    {EQTUNE_OBJECTIVE_PEAK1, "peak1", "the height of peak1 (a missing peak counts as envelope_max)",
     EQTUNE_NEEDS_ENVELOPE, value_peak1},
    {EQTUNE_OBJECTIVE_PEAK2, "peak2", "the height of peak2 (a missing peak counts as envelope_max)",
     EQTUNE_NEEDS_ENVELOPE, value_peak2},
    {EQTUNE_OBJECTIVE_WEIGHTED, "weighted", "w1*peak1 + w2*peak2 (optimize.weights = [w1, w2])",
     EQTUNE_NEEDS_ENVELOPE, value_weighted},
    /* ride comfort (spec §4): the envelope too, so that reports keep the design's peaks */
    {EQTUNE_OBJECTIVE_SPERLING_MAX, "sperling_max",
     "the worst Sperling Wz over points and comfort speeds (needs track, comfort)",
     EQTUNE_NEEDS_ENVELOPE | EQTUNE_NEEDS_COMFORT, value_sperling},
    {EQTUNE_OBJECTIVE_WB_RMS_MAX, "wb_rms_max",
     "the worst EN 12299 W_b weighted rms acceleration (m/s^2) over points and speeds",
     EQTUNE_NEEDS_ENVELOPE | EQTUNE_NEEDS_COMFORT, value_wb},
    {EQTUNE_OBJECTIVE_WK_RMS_MAX, "wk_rms_max",
     "the worst ISO 2631-1 W_k weighted rms acceleration (m/s^2) over points and speeds",
     EQTUNE_NEEDS_ENVELOPE | EQTUNE_NEEDS_COMFORT, value_wk},
    {EQTUNE_OBJECTIVE_PEAK_MAX, "peak_max",
     "the highest peak strictly inside the band (no peak: envelope_max); immune to the band edge",
     EQTUNE_NEEDS_ENVELOPE, value_peak_max},
    /* service limits (spec §5): the stroke comes from the comfort pass */
    {EQTUNE_OBJECTIVE_STROKE_MAX_MM, "stroke_max_mm",
     "the largest 3-sigma mount stroke (mm) over elastic units and comfort speeds (needs track)",
     EQTUNE_NEEDS_ENVELOPE | EQTUNE_NEEDS_COMFORT, value_stroke},
};

const eqtune_objective_kind_info *eqtune_objective_kind_info_of(eqtune_objective_kind kind) {
  return (unsigned)kind < EQTUNE_OBJECTIVE_COUNT ? &KINDS[kind] : NULL;
}

int eqtune_objective_kind_from_name(const char *name, eqtune_objective_kind *kind) {
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    if (strcmp(name, KINDS[k].name) == 0) {
      *kind = (eqtune_objective_kind)k;
      return 1;
    }
  return 0;
}

const char *eqtune_objective_kind_name(eqtune_objective_kind kind) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(kind);
  return k ? k->name : NULL;
}

const char *eqtune_objective_kind_description(eqtune_objective_kind kind) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(kind);
  return k ? k->description : NULL;
}

unsigned eqtune_objective_kind_needs(eqtune_objective_kind kind) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(kind);
  return k ? k->needs : 0u;
}

double eqtune_objective_value(const eqtune_objective_spec *spec, const eqtune_envelope_summary *r) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  const eqtune_objective_inputs in = {r, NULL, NULL};
  return k ? k->value(spec, &in) : r->envelope_max;
}

/* The stroke per unit track amplitude is a displacement ratio; 3σ in mm (spec §5). */
static double stroke_mm(double rms_m) { return 3.0 * 1000.0 * rms_m; }

eqtune_stroke_worst eqtune_objective_stroke_of(const eqtune_comfort_result *r,
                                               const eqtune_vehicle *v) {
  eqtune_stroke_worst w = {0.0, SIZE_MAX, NAN};
  for (size_t s = 0; s < r->speed_count; s++)
    for (size_t u = 0; u < r->unit_count && u < v->equipment_count; u++) {
      if (v->equipment[u].mount != EQTUNE_MOUNT_ELASTIC) continue;
      const double mm = stroke_mm(r->stroke_rms_m[s * r->unit_count + u]);
      if (w.unit == SIZE_MAX || mm > w.stroke_mm) {
        w.stroke_mm = mm;
        w.unit = u;
        w.speed_kmh = r->speeds_kmh[s];
      }
    }
  return w;
}

/* The comfort indices of a vehicle at the response points x (n of them): the worst of each,
 * and the largest mount stroke; with per_unit_mm each unit's stroke at each speed. */
static eqtune_status comfort_at(const eqtune_vehicle *v, size_t n, const double *x,
                                const eqtune_objective_spec *spec,
                                eqtune_comfort_worst worst[EQTUNE_COMFORT_INDEX_COUNT],
                                eqtune_stroke_worst *stroke, double *per_unit_mm,
                                size_t per_unit_cap, size_t *speed_count, eqtune_error *err) {
  eqtune_track *track = NULL;
  eqtune_comfort_ws *ws = NULL;
  const eqtune_comfort_result *r = NULL;
  double *breaks = NULL;
  eqtune_status st = eqtune_track_create(spec->track, &track, err);
  if (st == EQTUNE_OK) {
    /* the spectrum's support and breaks: the comfort quadrature splits there (comfort.h) */
    double support[2];
    eqtune_track_support_n_per_m(track, support);
    eqtune_comfort_spec cs = *spec->comfort;
    cs.spectrum_break_count = eqtune_track_breaks_n_per_m(track, 0, NULL);
    if (cs.spectrum_break_count > 0 &&
        !(breaks = malloc(cs.spectrum_break_count * sizeof *breaks)))
      st = eqtune_error_set(err, EQTUNE_ENOMEM, "objective: out of memory");
    if (st == EQTUNE_OK) {
      eqtune_track_breaks_n_per_m(track, cs.spectrum_break_count, breaks);
      cs.spectrum_breaks_n_per_m = breaks;
      st = eqtune_comfort_ws_create(&cs, &v->excitation, n, x, eqtune_track_psd_cb, track,
                                    support, &ws, err);
    }
  }
  if (st == EQTUNE_OK) {
    eqtune_comfort_ws_set_strokes(ws, stroke != NULL);
    st = eqtune_comfort_eval(ws, v, &r, err);
  }
  if (st == EQTUNE_OK) {
    if (worst) memcpy(worst, r->worst, sizeof r->worst);
    if (stroke) *stroke = eqtune_objective_stroke_of(r, v);
    if (speed_count) *speed_count = r->speed_count;
    for (size_t k = 0; per_unit_mm && k < r->speed_count * r->unit_count && k < per_unit_cap; k++)
      per_unit_mm[k] = stroke_mm(r->stroke_rms_m[k]);
  }
  eqtune_comfort_ws_destroy(ws);
  eqtune_track_destroy(track);
  free(breaks);
  return st;
}

static eqtune_status need_settings(const eqtune_objective_spec *spec, eqtune_error *err) {
  if (!spec->track || !spec->comfort)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "optimize.objective: a comfort objective needs a track section and "
                            "comfort speeds");
  return EQTUNE_OK;
}

/* The comfort indices of a vehicle at the comfort points (the analysis' response points by
 * default, or the seats of comfort.points): the worst of each, and the largest stroke. */
static eqtune_status comfort_eval(const eqtune_vehicle *v, const eqtune_analysis *an,
                                  const eqtune_objective_spec *spec,
                                  eqtune_comfort_worst worst[EQTUNE_COMFORT_INDEX_COUNT],
                                  eqtune_stroke_worst *stroke, eqtune_error *err) {
  eqtune_status st = need_settings(spec, err);
  if (st != EQTUNE_OK) return st;
  eqtune_issue is;
  if (!eqtune_comfort_check_points(spec->comfort, v, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "%s: found %s, expected %s", is.key, is.found,
                            is.expected);
  const size_t n = eqtune_comfort_points(spec->comfort, v, an->response_step_m, NULL);
  double *x = malloc(n * sizeof *x);
  if (!x) return eqtune_error_set(err, EQTUNE_ENOMEM, "objective: out of memory");
  eqtune_comfort_points(spec->comfort, v, an->response_step_m, x);
  st = comfort_at(v, n, x, spec, worst, stroke, NULL, 0, NULL, err);
  free(x);
  return st;
}

eqtune_status eqtune_objective_stroke(const eqtune_vehicle *v, const eqtune_objective_spec *spec,
                                      eqtune_stroke_worst *worst, double *per_unit_mm,
                                      size_t per_unit_cap, size_t *speed_count, eqtune_error *err) {
  /* The strokes do not depend on the response points: one point, the body centre. */
  const double centre = 0.5 * v->body.length_m;
  eqtune_stroke_worst w;
  eqtune_status st = need_settings(spec, err);
  if (st != EQTUNE_OK) return st;
  st = comfort_at(v, 1, &centre, spec, NULL, &w, per_unit_mm, per_unit_cap,
                                      speed_count, err);
  if (st == EQTUNE_OK && worst) *worst = w;
  return st;
}

/* The cap most prominent of the count peaks (ties: the lower frequency), in ascending frequency
 * like the list itself: peak i is kept when fewer than cap peaks rank before it. No allocation
 * (the lists are short: a few peaks per band). */
static size_t most_prominent(const eqtune_peak *all, size_t count, eqtune_peak *out, size_t cap) {
  size_t kept = 0;
  for (size_t i = 0; i < count && kept < cap; i++) {
    size_t before = 0;
    for (size_t j = 0; j < count && before < cap; j++)
      before += all[j].prominence > all[i].prominence || (all[j].prominence == all[i].prominence && j < i);
    if (before < cap) out[kept++] = all[i];
  }
  return kept;
}

eqtune_status eqtune_objective_evaluate_all(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                                            const eqtune_objective_spec *comfort,
                                            eqtune_objective_evaluation *out, eqtune_peak *peaks,
                                            size_t peaks_cap, size_t *peak_count, eqtune_error *err) {
  memset(out, 0, sizeof *out);
  if (peak_count) *peak_count = 0;
  if (!peaks) peaks_cap = 0;
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  const eqtune_peak *all = NULL;
  eqtune_status st = eqtune_model_create(vehicle, &m, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_ws_create(m, an, &ws, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_summarize(ws, &out->envelope, &all, err);
  if (st == EQTUNE_OK && peaks_cap) {
    const size_t kept = most_prominent(all, out->envelope.peak_count, peaks, peaks_cap);
    if (peak_count) *peak_count = kept;
  }
  if (st == EQTUNE_OK && comfort) {
    const int strokes = comfort->strokes || comfort->kind == EQTUNE_OBJECTIVE_STROKE_MAX_MM;
    st = comfort_eval(vehicle, an, comfort, out->comfort_worst, strokes ? &out->stroke : NULL, err);
    out->has_comfort = st == EQTUNE_OK;
    out->has_stroke = strokes && st == EQTUNE_OK;
  }
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}

double eqtune_objective_value_of(const eqtune_objective_spec *spec,
                                 const eqtune_objective_evaluation *ev) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  if (ev->has_robust && k) return ev->robust[spec->kind];
  const eqtune_objective_inputs in = {&ev->envelope, ev->has_comfort ? ev->comfort_worst : NULL,
                                      ev->has_stroke ? &ev->stroke : NULL};
  return k ? k->value(spec, &in) : ev->envelope.envelope_max;
}

eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_envelope_summary *result, eqtune_error *err) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  if (!k) return eqtune_error_set(err, EQTUNE_EINVAL, "objective: unknown kind %d", (int)spec->kind);
  /* every kind needs the envelope (the comfort kinds keep the design's peaks for reports) */
  eqtune_objective_evaluation ev;
  eqtune_status st = eqtune_objective_evaluate_all(
      vehicle, an, (k->needs & EQTUNE_NEEDS_COMFORT) ? spec : NULL, &ev, NULL, 0, NULL, err);
  if (st != EQTUNE_OK) return st;
  /* optimize.robust: the robust value (the reported envelope stays the nominal one) */
  if (spec->robust && (st = eqtune_objective_robust(spec->robust, vehicle, &ev, err)) != EQTUNE_OK) return st;
  if (value) *value = eqtune_objective_value_of(spec, &ev);
  if (result) *result = ev.envelope;
  return EQTUNE_OK;
}
