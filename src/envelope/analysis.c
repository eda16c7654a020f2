/* Analysis settings: defaults and validation (envelope.h). The rules belong to the envelope
 * module that consumes the settings; the problem-file reader only points their findings
 * (an eqtune_issue, keys "analysis.band_Hz", ...) at a line.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/envelope.h"
#include "util/format.h"

/* Upper limits on the work one analysis may ask for. Without them a typo such as
 * step_Hz = 1e-12 passes every sign check and then asks the envelope module for 2e13
 * frequencies (and a size_t conversion of a count that may not fit). */
enum { MAX_BAND_FREQUENCIES = 1000000, MAX_RESPONSE_POINTS = EQTUNE_MAX_RESPONSE_POINTS };

static const char *const PEAK_PAIR_NAMES[EQTUNE_PEAK_PAIR_COUNT] = {"prominence", "bending_split"};

const char *eqtune_peak_pair_name(eqtune_peak_pair pair) {
  return (unsigned)pair < EQTUNE_PEAK_PAIR_COUNT ? PEAK_PAIR_NAMES[pair] : NULL;
}

int eqtune_peak_pair_from_name(const char *name, eqtune_peak_pair *pair) {
  for (int k = 0; k < EQTUNE_PEAK_PAIR_COUNT; k++)
    if (strcmp(name, PEAK_PAIR_NAMES[k]) == 0) {
      *pair = (eqtune_peak_pair)k;
      return 1;
    }
  return 0;
}

eqtune_analysis eqtune_analysis_default(void) {
  eqtune_analysis a;
  a.band_Hz[0] = 3.0;
  a.band_Hz[1] = 25.0;
  a.step_Hz = 0.01;
  a.response_step_m = 0.1;
  a.quantity = EQTUNE_QUANTITY_DISPLACEMENT;
  a.min_prominence = 0.0;
  a.scan = EQTUNE_SCAN_ADAPTIVE;
  a.peak_pair = EQTUNE_PEAK_PAIR_PROMINENCE;
  return a;
}

static const char *const SCAN_NAMES[EQTUNE_SCAN_COUNT] = {"adaptive", "grid"};

const char *eqtune_scan_name(eqtune_scan scan) {
  return (unsigned)scan < EQTUNE_SCAN_COUNT ? SCAN_NAMES[scan] : NULL;
}

int eqtune_scan_from_name(const char *name, eqtune_scan *scan) {
  for (int k = 0; name && k < EQTUNE_SCAN_COUNT; k++)
    if (strcmp(name, SCAN_NAMES[k]) == 0) {
      if (scan) *scan = (eqtune_scan)k;
      return 1;
    }
  return 0;
}

static int issue(eqtune_issue *out, const char *key, const char *found, const char *expected) {
  if (out) {
    snprintf(out->key, sizeof out->key, "%s", key);
    snprintf(out->found, sizeof out->found, "%s", found);
    snprintf(out->expected, sizeof out->expected, "%s", expected);
  }
  return 0;
}

static int issue_real(eqtune_issue *out, const char *key, double found, const char *expected) {
  char text[64];
  eqt_format_real(text, sizeof text, found);
  return issue(out, key, text, expected);
}

int eqtune_analysis_check(const eqtune_analysis *a, double body_length_m, eqtune_issue *out) {
  char found[96], expected[160], lo[32], hi[32];
  if (!isfinite(body_length_m) || body_length_m <= 0.0)
    return issue_real(out, "body.length_m", body_length_m, "a finite number > 0 (m)");

  const double f_lo = a->band_Hz[0], f_hi = a->band_Hz[1];
  if (!(isfinite(f_lo) && isfinite(f_hi) && f_lo > 0.0 && f_lo < f_hi)) {
    eqt_format_real(lo, sizeof lo, f_lo);
    eqt_format_real(hi, sizeof hi, f_hi);
    snprintf(found, sizeof found, "[%s, %s]", lo, hi);
    return issue(out, "analysis.band_Hz", found,
                 "an increasing pair [lo, hi] with 0 < lo < hi (Hz)");
  }
  const double width = f_hi - f_lo;
  if (!(isfinite(a->step_Hz) && a->step_Hz > 0.0 && a->step_Hz <= width)) {
    eqt_format_real(hi, sizeof hi, width);
    snprintf(expected, sizeof expected, "a number > 0 and at most the band width %s (Hz)", hi);
    return issue_real(out, "analysis.step_Hz", a->step_Hz, expected);
  }
  if (width / a->step_Hz > MAX_BAND_FREQUENCIES) {
    eqt_format_real(lo, sizeof lo, width / MAX_BAND_FREQUENCIES);
    snprintf(expected, sizeof expected,
             "a step of at least %s Hz (at most %d frequencies in the band)", lo,
             MAX_BAND_FREQUENCIES);
    return issue_real(out, "analysis.step_Hz", a->step_Hz, expected);
  }

  if (!(isfinite(a->response_step_m) && a->response_step_m > 0.0 &&
        a->response_step_m <= body_length_m)) {
    eqt_format_real(hi, sizeof hi, body_length_m);
    snprintf(expected, sizeof expected, "a number > 0 and at most the body length %s (m)", hi);
    return issue_real(out, "analysis.response_step_m", a->response_step_m, expected);
  }
  if (body_length_m / a->response_step_m > MAX_RESPONSE_POINTS) {
    eqt_format_real(lo, sizeof lo, body_length_m / MAX_RESPONSE_POINTS);
    snprintf(expected, sizeof expected, "a step of at least %s m (at most %d response points)", lo,
             MAX_RESPONSE_POINTS);
    return issue_real(out, "analysis.response_step_m", a->response_step_m, expected);
  }

  if ((unsigned)a->quantity >= EQTUNE_QUANTITY_COUNT) {
    snprintf(found, sizeof found, "quantity %d", (int)a->quantity);
    return issue(out, "analysis.quantity", found,
                 "one of \"displacement\", \"velocity\", \"acceleration\"");
  }
  if ((unsigned)a->scan >= EQTUNE_SCAN_COUNT) {
    snprintf(found, sizeof found, "scan %d", (int)a->scan);
    return issue(out, "analysis.scan", found, "one of \"adaptive\", \"grid\"");
  }
  /* A fraction of envelope_max: above 1 it would drop every peak, which is never meant. */
  if (!(isfinite(a->min_prominence) && a->min_prominence >= 0.0 && a->min_prominence <= 1.0))
    return issue_real(out, "analysis.min_prominence", a->min_prominence,
                      "a number from 0 to 1 (a fraction of envelope_max)");
  if ((unsigned)a->peak_pair >= EQTUNE_PEAK_PAIR_COUNT) {
    snprintf(found, sizeof found, "peak pair %d", (int)a->peak_pair);
    return issue(out, "analysis.peak_pair", found, "one of \"prominence\", \"bending_split\"");
  }
  return 1;
}
