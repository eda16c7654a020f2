/* The adaptive quadrature of the comfort integrals (docs/comfort.md, "Integration"):
 * Gauss-Kronrod 7-15 panels between the integrand's breaks, halved where the 7-point Gauss
 * rule disagrees; one evaluation of the integrand per node serves every value of the family
 * (every index at every point). Used by comfort.c for the comfort indices and the mount
 * strokes. */
#include "comfort/quadrature.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Gauss-Kronrod 7-15 on [-1, 1] (the QUADPACK qk15 rule): the 15 Kronrod nodes ±x[i] with
 * weights wk[i] (x[7] = 0), and the 7-point Gauss rule on the odd ones x[1], x[3], x[5], x[7]
 * with weights wg[]. Kronrod integrates polynomials of degree 22 exactly, Gauss of degree 13. */
static const double gk_x[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                               0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                               0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                               0.207784955007898467600689403773245, 0.0};
static const double gk_wk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
static const double gk_wg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                                0.381830050505118944950369775488975, 0.417959183673469387755102040816327};
#define GK_NODES 15

/* The adaptive rule (docs/comfort.md, "Integration"): each piece between breaks starts as
 * panels of at most ADAPTIVE_PANEL_HZ; a panel is halved while its |Kronrod − Gauss| exceeds
 * its share (width / total width) of ADAPTIVE_TOL times the current total, for any of the
 * integrals; halving stops at ADAPTIVE_MIN_PANEL_HZ and at ADAPTIVE_MAX_PANELS panels. */
#define ADAPTIVE_PANEL_HZ 2.0
#define ADAPTIVE_TOL 3e-3
#define ADAPTIVE_MIN_PANEL_HZ 1e-5
#define ADAPTIVE_MAX_PANELS 16384

/* Kronrod and Gauss sums of one panel [a, b] into kron[nc·np] and gauss[nc·np]. */
static eqtune_status panel_sums(comfort_quad *q, size_t nc, size_t np, comfort_integrand_fn fn,
                                void *ctx, double a, double b, double *kron, double *gauss,
                                eqtune_error *err) {
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  const size_t nval = nc * np;
  double coef[EQTUNE_COMFORT_INDEX_COUNT];
  memset(kron, 0, nval * sizeof *kron);
  memset(gauss, 0, nval * sizeof *gauss);
  for (int node = 0; node < GK_NODES; node++) {
    /* nodes 0..7: mid − x[i]·half; 8..14: mid + */
    const int i = node < 8 ? node : GK_NODES - 1 - node;
    const double f = node < 8 ? mid - half * gk_x[i] : mid + half * gk_x[i];
    double *r = q->fval;
    const eqtune_status st = fn(ctx, f, coef, r, err);
    if (st != EQTUNE_OK) return st;
    q->frequency_count++;
    for (size_t c = 0; c < nc; c++) {
      const double wk = half * gk_wk[i] * coef[c];
      double *kc = kron + c * np;
      for (size_t k = 0; k < np; k++) kc[k] += wk * r[k];
      if (i % 2) {
        const double wg = half * gk_wg[i / 2] * coef[c];
        double *gc = gauss + c * np;
        for (size_t k = 0; k < np; k++) gc[k] += wg * r[k];
      }
    }
  }
  return EQTUNE_OK;
}

enum { PANEL_NEW = 0, PANEL_DONE = 1, PANEL_SPLIT = 2 };

static eqtune_status grow_panels(comfort_quad *q, size_t need, size_t nval, eqtune_error *err) {
  /* the strokes' integrals have their own count of values: the sums grow to the larger */
  if (need <= q->panel_cap && nval <= q->panel_nval) return EQTUNE_OK;
  size_t cap = q->panel_cap ? q->panel_cap : 64;
  while (cap < need) cap *= 2;
  if (nval < q->panel_nval) nval = q->panel_nval;
  comfort_panel *p = realloc(q->panels, cap * sizeof *p);
  if (p) q->panels = p;
  double *k = p ? realloc(q->kron, cap * nval * sizeof *k) : NULL;
  if (k) q->kron = k;
  double *g = k ? realloc(q->gsum, cap * nval * sizeof *g) : NULL;
  if (g) q->gsum = g;
  if (!p || !k || !g) return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort quadrature");
  q->panel_cap = cap;
  q->panel_nval = nval;
  return EQTUNE_OK;
}

/* ∫ over the pieces between breaks[0..nbreak-1] of the nc × np integrands c_i(f) r_k(f) of fn,
 * into out[i·np + k]: the one quadrature of this module, for any response squared against the
 * spectrum (the comfort indices; another response, e.g. a relative displacement, reuses it
 * with its own fn). The reserved responses (eqt_comfort_quad_reserve) must hold np values.
 * Rounds: every new panel is evaluated (Kronrod and Gauss sums) and its Kronrod sums added to
 * the running totals; a new panel whose |Kronrod − Gauss| exceeds its share (width / total
 * width) of ADAPTIVE_TOL × |total| for any integrand is replaced by its halves (its sums taken
 * off the totals), new in the next round. The panels are visited in a fixed order and the
 * result is the sum over the final panels in that order: an evaluation is reproducible. */
eqtune_status eqt_comfort_integrate_adaptive(comfort_quad *q, const double *breaks,
                                               size_t nbreak, size_t nc, size_t np,
                                               comfort_integrand_fn fn, void *ctx, double *out,
                                               eqtune_error *err) {
  const size_t nval = nc * np;
  memset(out, 0, nval * sizeof *out);
  if (nbreak < 2) return EQTUNE_OK;
  const double width = breaks[nbreak - 1] - breaks[0];
  size_t n = 0;
  for (size_t b = 0; b + 1 < nbreak; b++) {
    const double a = breaks[b], len = breaks[b + 1] - a;
    const size_t m = (size_t)fmax(1.0, ceil(len / ADAPTIVE_PANEL_HZ - 1e-9));
    const eqtune_status st = grow_panels(q, n + m, nval, err);
    if (st != EQTUNE_OK) return st;
    for (size_t i = 0; i < m; i++) {
      q->panels[n].a = a + len * (double)i / (double)m;
      q->panels[n].b = i + 1 == m ? breaks[b + 1] : a + len * (double)(i + 1) / (double)m;
      q->panels[n].state = PANEL_NEW;
      n++;
    }
  }
  size_t first_new = 0;
  while (first_new < n) {
    for (size_t p = first_new; p < n; p++) {
      double *k = q->kron + p * nval;
      const eqtune_status st = panel_sums(q, nc, np, fn, ctx, q->panels[p].a, q->panels[p].b,
                                          k, q->gsum + p * nval, err);
      if (st != EQTUNE_OK) return st;
      for (size_t v = 0; v < nval; v++) out[v] += k[v];
    }
    const size_t n_round = n;
    for (size_t p = first_new; p < n_round; p++) {
      const double a = q->panels[p].a, b = q->panels[p].b;
      const double limit = ADAPTIVE_TOL * (b - a) / width;
      const double *k = q->kron + p * nval, *g = q->gsum + p * nval;
      int fails = 0;
      for (size_t v = 0; v < nval && !fails; v++) fails = fabs(k[v] - g[v]) > limit * fabs(out[v]);
      if (!fails || b - a < 2.0 * ADAPTIVE_MIN_PANEL_HZ || n + 2 > ADAPTIVE_MAX_PANELS) {
        q->panels[p].state = PANEL_DONE;
        continue;
      }
      const eqtune_status st = grow_panels(q, n + 2, nval, err);
      if (st != EQTUNE_OK) return st;
      q->panels[p].state = PANEL_SPLIT;
      q->panels[n] = (comfort_panel){a, 0.5 * (a + b), PANEL_NEW};
      q->panels[n + 1] = (comfort_panel){0.5 * (a + b), b, PANEL_NEW};
      n += 2;
      const double *kp = q->kron + p * nval;
      for (size_t v = 0; v < nval; v++) out[v] -= kp[v];
    }
    first_new = n_round;
  }
  /* the result: the final panels' sums in panel order (not the running totals, whose
   * subtractions leave rounding behind) */
  memset(out, 0, nval * sizeof *out);
  for (size_t p = 0; p < n; p++)
    if (q->panels[p].state == PANEL_DONE) {
      const double *k = q->kron + p * nval;
      for (size_t v = 0; v < nval; v++) out[v] += k[v];
    }
  return EQTUNE_OK;
}

eqtune_status eqt_comfort_quad_reserve(comfort_quad *q, size_t np, eqtune_error *err) {
  if (np <= q->fval_cap) return EQTUNE_OK;
  double *fv = realloc(q->fval, np * sizeof *fv);
  if (!fv) return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort quadrature");
  q->fval = fv;
  q->fval_cap = np;
  return EQTUNE_OK;
}

void eqt_comfort_quad_free(comfort_quad *q) {
  free(q->panels);
  free(q->kron);
  free(q->gsum);
  free(q->fval);
  memset(q, 0, sizeof *q);
}
