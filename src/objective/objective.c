/* Objectives over the envelope evaluation (include/eqtune/objective.h): the table of kinds and
 * the one evaluation entry point. */
#include "eqtune/objective.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* peak1/peak2 as the objectives count them: a missing peak is envelope_max (objective.h). */
static double peak1_of(const eqtune_objective_result *r) {
  return r->has_peak1 ? r->peak1.value : r->envelope_max;
}
static double peak2_of(const eqtune_objective_result *r) {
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

double eqtune_objective_value(const eqtune_objective_spec *spec, const eqtune_objective_result *r) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  const eqtune_objective_inputs in = {r, NULL};
  return k ? k->value(spec, &in) : r->envelope_max;
}

/* The comfort indices of a vehicle at the analysis' response points: the worst of each. */
static eqtune_status comfort_eval(const eqtune_vehicle *v, const eqtune_analysis *an,
                                  const eqtune_objective_spec *spec,
                                  eqtune_comfort_worst worst[EQTUNE_COMFORT_INDEX_COUNT],
                                  eqtune_error *err) {
  if (!spec->track || !spec->comfort)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "optimize.objective: a comfort objective needs a track section and "
                            "comfort speeds");
  eqtune_track *track = NULL;
  eqtune_comfort_ws *ws = NULL;
  const eqtune_comfort_result *r = NULL;
  /* the comfort response points: the analysis' by default, or the seats (comfort.points) */
  eqtune_issue is;
  if (!eqtune_comfort_check_points(spec->comfort, v, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "%s: found %s, expected %s", is.key, is.found,
                            is.expected);
  const size_t n = eqtune_comfort_points(spec->comfort, v, an->response_step_m, NULL);
  double *x = malloc(n * sizeof *x);
  if (!x) return eqtune_error_set(err, EQTUNE_ENOMEM, "objective: out of memory");
  eqtune_comfort_points(spec->comfort, v, an->response_step_m, x);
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
  if (st == EQTUNE_OK) st = eqtune_comfort_eval(ws, v, &r, err);
  if (st == EQTUNE_OK) memcpy(worst, r->worst, sizeof r->worst);
  eqtune_comfort_ws_destroy(ws);
  eqtune_track_destroy(track);
  free(breaks);
  free(x);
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
  if (st == EQTUNE_OK) st = eqtune_objective_eval(ws, &out->envelope, &all, err);
  if (st == EQTUNE_OK && peaks_cap) {
    const size_t kept = most_prominent(all, out->envelope.peak_count, peaks, peaks_cap);
    if (peak_count) *peak_count = kept;
  }
  if (st == EQTUNE_OK && comfort) {
    st = comfort_eval(vehicle, an, comfort, out->comfort_worst, err);
    out->has_comfort = st == EQTUNE_OK;
  }
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}

double eqtune_objective_value_of(const eqtune_objective_spec *spec,
                                 const eqtune_objective_evaluation *ev) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  const eqtune_objective_inputs in = {&ev->envelope, ev->has_comfort ? ev->comfort_worst : NULL};
  return k ? k->value(spec, &in) : ev->envelope.envelope_max;
}

eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_objective_result *result, eqtune_error *err) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  if (!k) return eqtune_error_set(err, EQTUNE_EINVAL, "objective: unknown kind %d", (int)spec->kind);
  /* every kind needs the envelope (the comfort kinds keep the design's peaks for reports) */
  eqtune_objective_evaluation ev;
  const eqtune_status st = eqtune_objective_evaluate_all(
      vehicle, an, (k->needs & EQTUNE_NEEDS_COMFORT) ? spec : NULL, &ev, NULL, 0, NULL, err);
  if (st != EQTUNE_OK) return st;
  if (value) *value = eqtune_objective_value_of(spec, &ev);
  if (result) *result = ev.envelope;
  return EQTUNE_OK;
}
