/* Peaks of the envelope: detection on the band grid, refinement to 1e-4 Hz, topographic
 * prominence, and the objective evaluation (interface spec §1, "Peaks", "envelope_max"). */
#include <math.h>
#include <stdlib.h>

#include "envelope/envelope_internal.h"

/* Refinement tolerance in frequency. The spec asks for 1e-4 Hz; Brent's method reaches this
 * absolute tolerance in ~15–25 evaluations, so we ask for 100x better at little cost. */
static const double PEAK_TOL_HZ = 1e-6;

typedef struct {
  double f, value, position;
} sample;

static eqtune_status eval(eqtune_envelope_ws *ws, double f, sample *s, eqtune_error *err) {
  s->f = f;
  return eqtune_envelope_point(ws, f, &s->value, &s->position, err);
}

/* Maximise (sign = +1) or minimise (sign = −1) E on [a, b] around the grid extremum `best`
 * (a < best.f < b) by Brent's minimisation of −sign·E (golden section with parabolic steps;
 * R. P. Brent, Algorithms for Minimization without Derivatives, 1973, ch. 5). E is continuous
 * but has kinks where the maximising response point changes; Brent's method falls back to
 * golden-section steps there. The result is never worse than the grid value. */
static eqtune_status refine_extremum(eqtune_envelope_ws *ws, double a, double b, double sign,
                                     sample *best, eqtune_error *err) {
  const double golden = 0.3819660112501051;
  sample x = *best, w = *best, v = *best, u;
  double d = 0.0, e = 0.0;
  for (int iter = 0; iter < 100; iter++) {
    const double m = 0.5 * (a + b);
    const double tol = PEAK_TOL_HZ + 1e-12 * fabs(x.f), tol2 = 2.0 * tol;
    if (fabs(x.f - m) <= tol2 - 0.5 * (b - a)) break;
    int golden_step = 1;
    if (fabs(e) > tol) {
      /* parabola through x, w, v (on −E) */
      const double fx = -sign * x.value, fw = -sign * w.value, fv = -sign * v.value;
      double r = (x.f - w.f) * (fx - fv);
      double q = (x.f - v.f) * (fx - fw);
      double p = (x.f - v.f) * q - (x.f - w.f) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = fabs(q);
      const double etemp = e;
      e = d;
      if (fabs(p) < fabs(0.5 * q * etemp) && p > q * (a - x.f) && p < q * (b - x.f)) {
        d = p / q;
        const double uf = x.f + d;
        if (uf - a < tol2 || b - uf < tol2) d = x.f < m ? tol : -tol;
        golden_step = 0;
      }
    }
    if (golden_step) {
      e = (x.f >= m ? a : b) - x.f;
      d = golden * e;
    }
    const double uf = fabs(d) >= tol ? x.f + d : x.f + (d > 0 ? tol : -tol);
    eqtune_status st = eval(ws, uf, &u, err);
    if (st != EQTUNE_OK) return st;
    if (sign * u.value >= sign * x.value) {
      if (u.f >= x.f) a = x.f; else b = x.f;
      v = w; w = x; x = u;
    } else {
      if (u.f < x.f) a = u.f; else b = u.f;
      if (sign * u.value >= sign * w.value || w.f == x.f) {
        v = w; w = u;
      } else if (sign * u.value >= sign * v.value || v.f == x.f || v.f == w.f) {
        v = u;
      }
    }
  }
  *best = x;
  return EQTUNE_OK;
}

/* The lowest envelope value near grid index j, refined between the neighbouring grid points
 * (at a band edge, between the edge and its neighbour: the minimum may be the edge itself).
 * Valleys are often kinks where the maximising point changes, so the grid value can sit well
 * above the true minimum. `valley` caches refined minima by grid index (NAN = not yet). */
static eqtune_status valley_value(eqtune_envelope_ws *ws, size_t j, double *valley, double *out,
                                  eqtune_error *err) {
  const size_t n = ws->grid_count;
  if (isnan(valley[j])) {
    sample low = {ws->grid_Hz[j], ws->value[j], ws->position_m[j]};
    const double a = ws->grid_Hz[j > 0 ? j - 1 : 0], b = ws->grid_Hz[j + 1 < n ? j + 1 : n - 1];
    eqtune_status st = refine_extremum(ws, a, b, -1.0, &low, err);
    if (st != EQTUNE_OK) return st;
    valley[j] = low.value;
  }
  *out = valley[j];
  return EQTUNE_OK;
}

/* Topographic prominence of each peak within the band: its height above the higher of the two
 * lowest points reached, on either side, before E rises above the peak (or the band edge).
 * "Rises above" compares with the refined heights of the other peaks. */
static eqtune_status prominences(eqtune_envelope_ws *ws, eqtune_error *err) {
  const size_t n = ws->grid_count;
  double *h = ws->work;
  for (size_t i = 0; i < n; i++) h[i] = ws->value[i];
  for (size_t p = 0; p < ws->peak_count; p++) h[ws->peak_index[p]] = ws->peaks[p].value;
  double *valley = ws->valley;
  for (size_t i = 0; i < n; i++) valley[i] = NAN;
  for (size_t p = 0; p < ws->peak_count; p++) {
    const size_t ip = ws->peak_index[p];
    const double top = ws->peaks[p].value;
    size_t jl = ip, jr = ip;
    for (size_t j = ip; j-- > 0;) {
      if (h[j] > top) break;
      if (h[j] < h[jl]) jl = j;
    }
    for (size_t j = ip + 1; j < n; j++) {
      if (h[j] > top) break;
      if (h[j] < h[jr]) jr = j;
    }
    double low_left = top, low_right = top;
    eqtune_status st;
    if (jl != ip && (st = valley_value(ws, jl, valley, &low_left, err)) != EQTUNE_OK) return st;
    if (jr != ip && (st = valley_value(ws, jr, valley, &low_right, err)) != EQTUNE_OK) return st;
    ws->peaks[p].prominence = top - fmax(low_left, low_right);
  }
  return EQTUNE_OK;
}

eqtune_status eqtune_objective_eval(eqtune_envelope_ws *ws, eqtune_objective_result *res,
                                    const eqtune_peak **peaks_out, eqtune_error *err) {
  eqtune_status st = eqtune_envelope_compute(ws, NULL, NULL, NULL, NULL, err);
  if (st != EQTUNE_OK) return st;
  const size_t n = ws->grid_count;
  const double *E = ws->value;
  ws->peak_count = 0;

  /* Interior local maxima of the grid envelope; a plateau counts once, refined over its whole
   * extent. */
  for (size_t i = 1; i + 1 < n;) {
    if (!(E[i] > E[i - 1])) { i++; continue; }
    size_t j = i;
    while (j + 1 < n && E[j + 1] == E[i]) j++;
    if (j + 1 < n && E[j + 1] < E[i]) {
      sample best = {ws->grid_Hz[i], E[i], ws->position_m[i]};
      if ((st = refine_extremum(ws, ws->grid_Hz[i - 1], ws->grid_Hz[j + 1], 1.0, &best, err)) != EQTUNE_OK)
        return st;
      ws->peak_index[ws->peak_count] = i;
      ws->peaks[ws->peak_count++] =
          (eqtune_peak){.frequency_Hz = best.f, .value = best.value, .position_m = best.position};
    }
    i = j + 1;
  }
  if ((st = prominences(ws, err)) != EQTUNE_OK) return st;

  /* envelope_max over the closed band: the band edges or a refined interior peak. */
  res->envelope_max = E[0];
  res->envelope_max_frequency_Hz = ws->grid_Hz[0];
  res->envelope_max_position_m = ws->position_m[0];
  if (E[n - 1] > res->envelope_max) {
    res->envelope_max = E[n - 1];
    res->envelope_max_frequency_Hz = ws->grid_Hz[n - 1];
    res->envelope_max_position_m = ws->position_m[n - 1];
  }
  for (size_t p = 0; p < ws->peak_count; p++) {
    if (ws->peaks[p].value > res->envelope_max) {
      res->envelope_max = ws->peaks[p].value;
      res->envelope_max_frequency_Hz = ws->peaks[p].frequency_Hz;
      res->envelope_max_position_m = ws->peaks[p].position_m;
    }
  }

  /* Drop peaks below the prominence threshold (relative to envelope_max). */
  const double threshold = ws->analysis.min_prominence * res->envelope_max;
  size_t kept = 0;
  for (size_t p = 0; p < ws->peak_count; p++) {
    if (ws->peaks[p].prominence >= threshold) {
      ws->peaks[kept] = ws->peaks[p];
      ws->peak_index[kept] = ws->peak_index[p];
      kept++;
    }
  }
  ws->peak_count = kept;

  /* peak1, peak2: the two most prominent (ties: the higher, then the lower frequency), ordered
   * by frequency. */
  long first = -1, second = -1;
  for (size_t p = 0; p < kept; p++) {
    const eqtune_peak *c = &ws->peaks[p];
#define BETTER(a, b) ((a)->prominence > (b)->prominence || \
                      ((a)->prominence == (b)->prominence && (a)->value > (b)->value))
    if (first < 0 || BETTER(c, &ws->peaks[first])) {
      second = first;
      first = (long)p;
    } else if (second < 0 || BETTER(c, &ws->peaks[second])) {
      second = (long)p;
    }
#undef BETTER
  }
  res->has_peak1 = first >= 0;
  res->has_peak2 = second >= 0;
  if (first >= 0 && second >= 0 && second < first) {
    long t = first; first = second; second = t;
  }
  if (first >= 0) res->peak1 = ws->peaks[first];
  if (second >= 0) res->peak2 = ws->peaks[second];
  res->peak_count = kept;
  if (peaks_out) *peaks_out = ws->peaks;
  return EQTUNE_OK;
}
