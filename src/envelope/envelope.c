/* The upper envelope of the response over the body (paper Section IV; interface spec §1). */
#include "envelope/envelope_internal.h"

#include "eqtune/modes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

size_t eqtune_response_points(double L, double step, double *x) {
  /* x_k = k·step for k·step < L (by more than a rounding margin), then L itself: both ends are
   * always included, and a point closer than 1e-9·step to L is L. */
  size_t n = 0;
  for (size_t k = 0;; k++) {
    const double xk = (double)k * step;
    if (xk >= L - 1e-9 * step) break;
    if (x) x[n] = xk;
    n++;
  }
  if (x) x[n] = L;
  return n + 1;
}

size_t eqtune_band_grid(const double band[2], double step, double *f) {
  size_t n = 0;
  for (size_t i = 0;; i++) {
    const double fi = band[0] + (double)i * step;
    if (fi >= band[1] - 1e-9 * step) break;
    if (f) f[n] = fi;
    n++;
  }
  if (f) f[n] = band[1];
  return n + 1;
}

void eqtune_envelope_ws_destroy(eqtune_envelope_ws *ws) {
  if (!ws) return;
  eqtune_solver_destroy(ws->solver);
  free(ws->points_m);
  free(ws->grid_Hz);
  free(ws->value);
  free(ws->position_m);
  free(ws->work);
  free(ws->valley);
  free(ws->peaks);
  free(ws->peak_index);
  free(ws->iwork);
  free(ws->dwork);
  free(ws->scan);
  free(ws->merge);
  free(ws->scan_f);
  free(ws->scan_value);
  free(ws->scan_position);
  free(ws);
}

eqtune_status eqtune_envelope_ws_create(const eqtune_model *model, const eqtune_analysis *an,
                                        eqtune_envelope_ws **out, eqtune_error *err) {
  return eqtune_envelope_ws_create_at(model, an, 0, NULL, out, err);
}

eqtune_status eqtune_envelope_ws_create_at(const eqtune_model *model, const eqtune_analysis *an,
                                           size_t n_points, const double *x_m,
                                           eqtune_envelope_ws **out, eqtune_error *err) {
  if (!model || !an || !out || (n_points && !x_m))
    return eqtune_error_set(err, EQTUNE_EINVAL, "envelope: NULL argument");
  const double L = eqtune_model_vehicle(model)->body.length_m;
  eqtune_issue is;
  if (!eqtune_analysis_check(an, L, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "%s: found %s, expected %s", is.key, is.found,
                            is.expected);
  /* Grid sizes are bounded by the checks above only through the ratios; refuse the absurd
   * before allocating (1e8 frequencies or points would be hours of work and GBs). */
  const double n_points_est = L / an->response_step_m + 2.0;
  const double n_grid_est = (an->band_Hz[1] - an->band_Hz[0]) / an->step_Hz + 2.0;
  if (n_points_est > 1e7 || n_grid_est > 1e8)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "analysis grid too large (%.3g points x %.3g frequencies)",
                            n_points_est, n_grid_est);
  eqtune_envelope_ws *ws = calloc(1, sizeof *ws);
  if (!ws) return eqtune_error_set(err, EQTUNE_ENOMEM, "envelope: out of memory");
  ws->model = model;
  ws->analysis = *an;
  ws->point_count = n_points ? n_points : eqtune_response_points(L, an->response_step_m, NULL);
  ws->grid_count = eqtune_band_grid(an->band_Hz, an->step_Hz, NULL);
  ws->points_m = malloc(ws->point_count * sizeof *ws->points_m);
  ws->grid_Hz = malloc(ws->grid_count * sizeof *ws->grid_Hz);
  ws->value = malloc(ws->grid_count * sizeof *ws->value);
  ws->position_m = malloc(ws->grid_count * sizeof *ws->position_m);
  ws->scratch_count = ws->grid_count;
  ws->work = malloc(ws->grid_count * sizeof *ws->work);
  ws->valley = malloc(ws->grid_count * sizeof *ws->valley);
  ws->peaks = malloc((ws->grid_count / 2 + 1) * sizeof *ws->peaks);
  ws->peak_index = malloc((ws->grid_count / 2 + 1) * sizeof *ws->peak_index);
  if (!ws->points_m || !ws->grid_Hz || !ws->value || !ws->position_m || !ws->work || !ws->valley || !ws->peaks ||
      !ws->peak_index) {
    eqtune_envelope_ws_destroy(ws);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "envelope: out of memory");
  }
  if (n_points) memcpy(ws->points_m, x_m, n_points * sizeof *x_m);
  else eqtune_response_points(L, an->response_step_m, ws->points_m);
  eqtune_band_grid(an->band_Hz, an->step_Hz, ws->grid_Hz);
  eqtune_status st = eqtune_solver_create(model, ws->point_count, ws->points_m, &ws->solver, err);
  /* the paper's peak pairing needs the first bending frequency with the units rigid */
  if (st == EQTUNE_OK && an->peak_pair == EQTUNE_PEAK_PAIR_BENDING_SPLIT)
    st = eqtune_first_bending_Hz(model, &ws->first_bending_Hz, err);
  if (st != EQTUNE_OK) {
    eqtune_envelope_ws_destroy(ws);
    return st;
  }
  *out = ws;
  return EQTUNE_OK;
}

void eqtune_envelope_ws_set_progress(eqtune_envelope_ws *ws, eqtune_progress_fn fn, void *user) {
  ws->progress = fn;
  ws->progress_user = user;
}

const double *eqtune_envelope_ws_points(const eqtune_envelope_ws *ws, size_t *count) {
  if (count) *count = ws->point_count;
  return ws->points_m;
}

const double *eqtune_envelope_ws_grid(const eqtune_envelope_ws *ws, size_t *count) {
  if (count) *count = ws->grid_count;
  return ws->grid_Hz;
}

eqtune_solver *eqtune_envelope_ws_solver(eqtune_envelope_ws *ws) { return ws->solver; }

eqtune_status eqt_envelope_point(eqtune_envelope_ws *ws, double f, double *value,
                                    double *position_m, eqtune_error *err) {
  return eqtune_solver_envelope(ws->solver, f, ws->analysis.quantity, value, position_m, err);
}

eqtune_status eqtune_envelope_at(eqtune_envelope_ws *ws, size_t n, const double *f,
                                 double *value, double *position_m, eqtune_error *err) {
  for (size_t i = 0; i < n; i++) {
    eqtune_status st = eqt_envelope_point(ws, f[i], &value[i], &position_m[i], err);
    if (st != EQTUNE_OK) return st;
    if (ws->progress && (i + 1) % 256 == 0 && ws->progress(ws->progress_user, i + 1, n))
      return eqtune_error_set(err, EQTUNE_EINTERRUPTED, "interrupted");
  }
  return EQTUNE_OK;
}

eqtune_status eqtune_envelope_compute(eqtune_envelope_ws *ws, const double **f,
                                      const double **value, const double **position_m,
                                      size_t *count, eqtune_error *err) {
  eqtune_status st =
      eqtune_envelope_at(ws, ws->grid_count, ws->grid_Hz, ws->value, ws->position_m, err);
  if (st != EQTUNE_OK) return st;
  if (f) *f = ws->grid_Hz;
  if (value) *value = ws->value;
  if (position_m) *position_m = ws->position_m;
  if (count) *count = ws->grid_count;
  return EQTUNE_OK;
}
