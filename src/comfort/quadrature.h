/* The adaptive quadrature of the comfort module (src/comfort/quadrature.c; docs/comfort.md,
 * "Integration"): ∫ c_i(f) r_k(f) df over the pieces between breaks, for a family of nc
 * spectral coefficients c_i and np responses r_k evaluated together at each node. Internal to
 * src/comfort. */
#ifndef EQTUNE_COMFORT_QUADRATURE_H
#define EQTUNE_COMFORT_QUADRATURE_H

#include <stddef.h>

#include "eqtune/comfort.h"
#include "eqtune/error.h"

/* An integrand family of the form c_i(f) · r_k(f): at frequency f the nc spectral
 * coefficients (e.g. weighting² × S_t) into coef[nc] and the np responses (e.g. |H_a(x_k, f)|²)
 * into resp[np]. Returns EQTUNE_OK or an error (err set). */
typedef eqtune_status (*comfort_integrand_fn)(void *ctx, double f_Hz, double *coef,
                                              double *resp, eqtune_error *err);

/* A panel of the adaptive rule: [a, b] and its Kronrod sums (nval values, in kron). */
typedef struct {
  double a, b;
  int state; /* PANEL_NEW, PANEL_DONE, PANEL_SPLIT */
} comfort_panel;

/* The rule's work, kept between evaluations (zero-initialised before the first): the panels,
 * their Kronrod and Gauss sums [panel_cap][nval], the responses at one node [fval_cap]. */
typedef struct {
  size_t panel_cap, panel_nval;
  comfort_panel *panels;
  double *kron, *gsum;
  double *fval;
  size_t fval_cap;
  size_t frequency_count; /* integrand evaluations since the caller last set it to 0 */
} comfort_quad;

/* Room for np responses per node (the integrand's resp). */
eqtune_status eqt_comfort_quad_reserve(comfort_quad *q, size_t np, eqtune_error *err);
void eqt_comfort_quad_free(comfort_quad *q);

/* ∫ over the pieces between breaks[0..nbreak-1] of the nc × np integrands c_i(f) r_k(f) of fn,
 * into out[i·np + k]; nc <= EQTUNE_COMFORT_INDEX_COUNT, np <= the reserved count. */
eqtune_status eqt_comfort_integrate_adaptive(comfort_quad *q, const double *breaks,
                                               size_t nbreak, size_t nc, size_t np,
                                               comfort_integrand_fn fn, void *ctx, double *out,
                                               eqtune_error *err);

#endif
