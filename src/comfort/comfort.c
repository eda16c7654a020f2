/* Ride-comfort indices under track irregularity (interface spec §4; formulas, sources and the
 * integration accuracy in docs/comfort.md).
 *
 * Cost model: for each speed, one model and one solver; one acceleration FRF per frequency of
 * the speed's grid, reused for every point. The spectrum and the weightings do not depend on
 * the vehicle, so the workspace samples them once (at creation) per speed per frequency,
 * folded with the quadrature weights into one coefficient per index per node: an evaluation
 * is then sum_j c[i][j] |H_a(x_k, f_j)|².
 */
#include "eqtune/comfort.h"

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/format.h"

#include "eqtune/envelope.h"
#include "eqtune/solver.h"

#define TWO_PI 6.283185307179586476925286766559
#define NI EQTUNE_COMFORT_INDEX_COUNT
/* eqtune_solver_attachments gives the body at the two bogies first, then at each unit. */
#define BOGIES 2

/* Sperling's weighting is defined over 0.5–30 Hz (§4). */
#define SPERLING_LO_HZ 0.5
#define SPERLING_HI_HZ 30.0

static const char *const quadrature_names[EQTUNE_COMFORT_QUADRATURE_COUNT] = {"simpson",
                                                                             "trapezoid"};

const char *eqtune_comfort_quadrature_name(eqtune_comfort_quadrature q) {
  return (q >= 0 && q < EQTUNE_COMFORT_QUADRATURE_COUNT) ? quadrature_names[q] : NULL;
}

static const char *const index_names[NI] = {"a_rms_m_s2", "wb_rms_m_s2", "wk_rms_m_s2",
                                            "sperling_wz"};

const char *eqtune_comfort_index_name(eqtune_comfort_index index) {
  return (index >= 0 && index < NI) ? index_names[index] : NULL;
}

/* ---- weightings --------------------------------------------------------------------------- */

/* The band-limiting, transition and step filters shared by W_b and W_k (EN 12299 Annex A,
 * ISO 2631-1 Annex A; constants as in §4). `k_step`: the step's gain K; `step_normalised`:
 * the step written as K(1 + s/(Q5ω5) + s²/ω5²)/(1 + s/(Q6ω6) + s²/ω6²) (EN 12299) rather
 * than (s² + sω5/Q5 + ω5²)/(s² + sω6/Q6 + ω6²) (ISO 2631-1, §4). */
static double complex weighting_filter(double f, double f3, double f4, double q4, double f5,
                                       double f6, double q5, double q6, double k_step,
                                       int step_normalised) {
  const double q1 = 1.0 / sqrt(2.0), q2 = 1.0 / sqrt(2.0);
  const double w1 = TWO_PI * 0.4, w2 = TWO_PI * 100.0;
  const double w3 = TWO_PI * f3, w4 = TWO_PI * f4, w5 = TWO_PI * f5, w6 = TWO_PI * f6;
  const double complex s = I * (TWO_PI * f);
  const double complex s2 = s * s;
  const double complex hh = s2 / (s2 + s * w1 / q1 + w1 * w1);     /* high-pass */
  const double complex hl = w2 * w2 / (s2 + s * w2 / q2 + w2 * w2); /* low-pass */
  const double complex ht = (1.0 + s / w3) / (1.0 + s / (q4 * w4) + s2 / (w4 * w4));
  double complex hs;
  if (step_normalised)
    hs = k_step * (1.0 + s / (q5 * w5) + s2 / (w5 * w5)) / (1.0 + s / (q6 * w6) + s2 / (w6 * w6));
  else
    hs = k_step * (s2 + s * w5 / q5 + w5 * w5) / (s2 + s * w6 / q6 + w6 * w6);
  return hh * hl * ht * hs;
}

/* Sperling's vertical weighting B(f) (§4). */
static double sperling_b(double f) {
  const double f2 = f * f;
  const double num = 1.911 * f2 + (0.25 * f2) * (0.25 * f2);
  const double a = 1.0 - 0.277 * f2, b = 1.563 * f - 0.0368 * f2 * f;
  return 0.588 * sqrt(num / (a * a + b * b));
}

static double complex weighting_complex(eqtune_weighting w, double f) {
  switch (w) {
  case EQTUNE_WEIGHTING_WB: /* EN 12299: f3 = f4 = 16, Q4 = 0.63, f5 = 2.5, f6 = 4, Q = 0.8, K = 0.4 */
    return weighting_filter(f, 16.0, 16.0, 0.63, 2.5, 4.0, 0.8, 0.8, 0.4, 1);
  case EQTUNE_WEIGHTING_WK: /* ISO 2631-1: f3 = f4 = 12.5, Q4 = 0.63, f5 = 2.37, f6 = 3.35, Q = 0.91 */
    return weighting_filter(f, 12.5, 12.5, 0.63, 2.37, 3.35, 0.91, 0.91, 1.0, 0);
  case EQTUNE_WEIGHTING_SPERLING: return sperling_b(f);
  default: return 0.0;
  }
}

double eqtune_weighting_gain(eqtune_weighting w, double f_Hz) {
  if (!(f_Hz > 0.0)) return 0.0;
  return cabs(weighting_complex(w, f_Hz));
}

void eqtune_weighting_value(eqtune_weighting w, double f_Hz, double reim[2]) {
  const double complex v = f_Hz > 0.0 ? weighting_complex(w, f_Hz) : 0.0;
  reim[0] = creal(v);
  reim[1] = cimag(v);
}

/* ---- spec ---------------------------------------------------------------------------------- */

eqtune_comfort_spec eqtune_comfort_spec_default(void) {
  eqtune_comfort_spec s;
  memset(&s, 0, sizeof s);
  s.band_Hz[0] = 0.5; /* §4: comfort.band_Hz default [0.5, 40.0] */
  s.band_Hz[1] = 40.0;
  s.step_Hz = 0.01;   /* the reference's grid (§4) */
  s.quadrature = EQTUNE_COMFORT_QUADRATURE_SIMPSON;
  return s;
}

/* Shortest text of x for "found ..." (util/format.h). */
static const char *num(char *buf, size_t size, double x) {
  eqtune_format_real(buf, size, x);
  return buf;
}

/* the problem-file terms of a finding (model.h) */
#define issue_set eqtune_issue_set

int eqtune_comfort_check(const eqtune_comfort_spec *spec, const eqtune_excitation *excitation,
                         eqtune_issue *issue) {
  char found[96], t1[40], t2[40];
  const double lo = spec->band_Hz[0], hi = spec->band_Hz[1];
  if (!(isfinite(lo) && isfinite(hi) && lo > 0.0 && lo < hi)) {
    snprintf(found, sizeof found, "[%s, %s]", num(t1, sizeof t1, lo), num(t2, sizeof t2, hi));
    return issue_set(issue, "comfort.band_Hz", found, "[lo, hi] with 0 < lo < hi (Hz)");
  }
  if (!(isfinite(spec->step_Hz) && spec->step_Hz > 0.0 && spec->step_Hz <= hi - lo &&
        (hi - lo) / spec->step_Hz <= 1e7)) {
    num(found, sizeof found, spec->step_Hz);
    return issue_set(issue, "comfort.step_Hz", found,
                     "a number > 0, at most the band width and at least 1e-7 of it (Hz)");
  }
  if (!(spec->quadrature >= 0 && spec->quadrature < EQTUNE_COMFORT_QUADRATURE_COUNT)) {
    snprintf(found, sizeof found, "%d", (int)spec->quadrature);
    return issue_set(issue, "comfort.quadrature", found, "\"simpson\" or \"trapezoid\"");
  }
  if (spec->speed_count > 0) {
    if (!spec->speeds_kmh) return issue_set(issue, "comfort.speeds_kmh", "nothing", "speeds > 0 (km/h)");
    for (size_t i = 0; i < spec->speed_count; i++) {
      const double v = spec->speeds_kmh[i];
      if (!(isfinite(v) && v > 0.0)) {
        char key[64];
        snprintf(key, sizeof key, "comfort.speeds_kmh.[%zu]", i);
        return issue_set(issue, key, num(t1, sizeof t1, v), "a speed > 0 (km/h)");
      }
    }
    return 1;
  }
  if (!excitation || excitation->coherent)
    return issue_set(issue, "comfort.speeds_kmh", "nothing (and a coherent excitation, which has no speed)",
                     "at least one running speed > 0 (km/h), or excitation.speed_kmh");
  if (!(isfinite(excitation->speed_kmh) && excitation->speed_kmh > 0.0)) {
    snprintf(found, sizeof found, "nothing (and excitation.speed_kmh = %s)",
             num(t1, sizeof t1, excitation->speed_kmh));
    return issue_set(issue, "comfort.speeds_kmh", found,
                     "at least one running speed > 0 (km/h), or excitation.speed_kmh");
  }
  return 1;
}

/* ---- workspace ------------------------------------------------------------------------------ */

typedef struct {
  double speed_kmh;
  size_t count;   /* nodes of this speed's grid (0: the spectrum misses the band) */
  double *f_Hz;   /* [count] */
  double *coef;   /* [NI][count]: quadrature weight × weighting² × S_t (× 2·100² for Sperling) */
} speed_grid;

struct eqtune_comfort_ws {
  size_t point_count, speed_count;
  double *points_m;
  double *speeds_kmh;
  speed_grid *grids;
  double *hbuf;   /* 2 × point_count */
  double *acc;    /* NI × point_count accumulators */
  double *values; /* speed_count × NI × point_count */
  eqtune_comfort_worst *per_speed;
  /* mount strokes (docs/constraints.md): grown to the vehicle's unit count on evaluation */
  size_t unit_cap;
  double *unit_reim, *body_reim; /* 2 × unit_cap, 2 × (2 + unit_cap) */
  double *stroke_acc;            /* unit_cap accumulators */
  double *stroke_rms;            /* speed_count × unit_cap */
  eqtune_comfort_result result;
};

void eqtune_comfort_ws_destroy(eqtune_comfort_ws *ws) {
  if (!ws) return;
  if (ws->grids)
    for (size_t s = 0; s < ws->speed_count; s++) {
      free(ws->grids[s].f_Hz);
      free(ws->grids[s].coef);
    }
  free(ws->grids);
  free(ws->points_m);
  free(ws->speeds_kmh);
  free(ws->hbuf);
  free(ws->acc);
  free(ws->values);
  free(ws->per_speed);
  free(ws->unit_reim);
  free(ws->body_reim);
  free(ws->stroke_acc);
  free(ws->stroke_rms);
  free(ws);
}

size_t eqtune_comfort_ws_frequency_count(const eqtune_comfort_ws *ws) {
  size_t n = 0;
  for (size_t s = 0; s < ws->speed_count; s++) n += ws->grids[s].count;
  return n;
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Index of the node nearest to f in the sorted grid. */
static size_t nearest_node(const double *f, size_t n, double x) {
  size_t best = 0;
  for (size_t j = 1; j < n; j++)
    if (fabs(f[j] - x) < fabs(f[best] - x)) best = j;
  return best;
}

/* Quadrature weights of the nodes a..b (inclusive) of the sorted grid f, times `scale`·g[j],
 * added to coef[j]. Trapezoid: the reference's rule (§4). Simpson: the three-point rule on
 * pairs of panels, for unequal panels h0, h1 the interpolating-parabola weights
 *   (h0+h1)/6·(2 − h1/h0),  (h0+h1)³/(6 h0 h1),  (h0+h1)/6·(2 − h0/h1),
 * used only when the panels differ by at most a factor 2 (else the weights grow without
 * bound); a panel left over (an odd count, or next to a short panel at an inserted node)
 * takes the trapezoid rule, whose O(h³) local error is negligible for one panel. On the
 * uniform 0.01 Hz grid this takes the h² error of the trapezoid (≈ 7e-5 on case02) to ≈ 1e-6
 * at the same number of FRFs (docs/comfort.md, "Integration"). */
static void add_quadrature(const double *f, size_t a, size_t b, const double *g, double scale,
                           eqtune_comfort_quadrature rule, double *coef) {
  if (b <= a) return; /* one node or none: a zero-width range integrates to 0 */
  size_t j = a;
  while (j < b) {
    const double h0 = f[j + 1] - f[j];
    if (rule == EQTUNE_COMFORT_QUADRATURE_SIMPSON && j + 2 <= b) {
      const double h1 = f[j + 2] - f[j + 1];
      if (h1 <= 2.0 * h0 && h0 <= 2.0 * h1) {
        const double w = (h0 + h1) / 6.0;
        coef[j] += scale * w * (2.0 - h1 / h0) * g[j];
        coef[j + 1] += scale * w * (h0 + h1) * (h0 + h1) / (h0 * h1) * g[j + 1];
        coef[j + 2] += scale * w * (2.0 - h0 / h1) * g[j + 2];
        j += 2;
        continue;
      }
    }
    coef[j] += scale * 0.5 * h0 * g[j];
    coef[j + 1] += scale * 0.5 * h0 * g[j + 1];
    j += 1;
  }
}

/* The grid of one speed and its coefficients (see the file comment). Nodes: the band grid
 * f_lo + i·step (eqtune_band_grid) restricted to where the spectrum is nonzero, with the
 * support edges v·n_lo, v·n_hi and Sperling's 0.5 and 30 Hz added as nodes, so that no
 * quadrature panel straddles a discontinuity (docs/comfort.md, "Integration"). */
static eqtune_status build_grid(speed_grid *g, const eqtune_comfort_spec *spec, double v_m_s,
                                const double support[2], eqtune_spatial_psd_fn psd,
                                const void *user, eqtune_error *err) {
  const double lo = spec->band_Hz[0], hi = spec->band_Hz[1], step = spec->step_Hz;
  const double flo = fmax(lo, v_m_s * support[0]);
  const double fhi = isfinite(support[1]) ? fmin(hi, v_m_s * support[1]) : hi;
  g->count = 0;
  if (!(flo < fhi)) return EQTUNE_OK; /* the spectrum is zero over the whole band */
  const size_t nb = eqtune_band_grid(spec->band_Hz, step, NULL);
  double *band = malloc(nb * sizeof *band);
  double *f = malloc((nb + 4) * sizeof *f);
  if (!band || !f) {
    free(band);
    free(f);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort grid");
  }
  eqtune_band_grid(spec->band_Hz, step, band);
  const double slo = fmax(SPERLING_LO_HZ, lo), shi = fmin(SPERLING_HI_HZ, hi);
  size_t n = 0;
  f[n++] = flo;
  f[n++] = fhi;
  if (slo > flo && slo < fhi) f[n++] = slo;
  if (shi > flo && shi < fhi) f[n++] = shi;
  const double tol = 1e-6 * step; /* closer nodes than this are one node */
  for (size_t i = 0; i < nb; i++)
    if (band[i] > flo + tol && band[i] < fhi - tol) f[n++] = band[i];
  free(band);
  qsort(f, n, sizeof *f, cmp_double);
  size_t m = 1;
  for (size_t j = 1; j < n; j++)
    if (f[j] - f[m - 1] > tol) f[m++] = f[j];
  n = m;

  double *coef = calloc(NI * n, sizeof *coef);
  double *gv = malloc(n * sizeof *gv);
  double *st = malloc(n * sizeof *st);
  if (!coef || !gv || !st) {
    free(f);
    free(coef);
    free(gv);
    free(st);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort grid");
  }
  /* S_t(f) = S_n(f/v)/v (§4). Every node lies in the support; n = f/v is clamped into it so
   * that rounding at the edge nodes cannot drop them to the zero outside. */
  for (size_t j = 0; j < n; j++) {
    double nn = f[j] / v_m_s;
    if (nn < support[0]) nn = support[0];
    if (nn > support[1]) nn = support[1];
    const double sn = psd(user, nn);
    if (!(isfinite(sn) && sn >= 0.0)) {
      char t1[40], t2[40];
      free(f);
      free(coef);
      free(gv);
      free(st);
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "track spectrum: found %s at n = %s cycle/m, expected a finite "
                              "value >= 0 (m^2/(cycle/m))",
                              num(t1, sizeof t1, sn), num(t2, sizeof t2, nn));
    }
    st[j] = sn / v_m_s;
  }
  /* a_rms: unweighted */
  for (size_t j = 0; j < n; j++) gv[j] = st[j];
  add_quadrature(f, 0, n - 1, gv, 1.0, spec->quadrature, coef + EQTUNE_COMFORT_A_RMS * n);
  for (size_t j = 0; j < n; j++) {
    const double w = eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, f[j]);
    gv[j] = w * w * st[j];
  }
  add_quadrature(f, 0, n - 1, gv, 1.0, spec->quadrature, coef + EQTUNE_COMFORT_WB_RMS * n);
  for (size_t j = 0; j < n; j++) {
    const double w = eqtune_weighting_gain(EQTUNE_WEIGHTING_WK, f[j]);
    gv[j] = w * w * st[j];
  }
  add_quadrature(f, 0, n - 1, gv, 1.0, spec->quadrature, coef + EQTUNE_COMFORT_WK_RMS * n);
  /* Sperling: (2 ∫ (100 B)² S_a df)^0.15 over 0.5–30 Hz within the band (§4) */
  if (shi > flo && slo < fhi) {
    const size_t a = slo > flo ? nearest_node(f, n, slo) : 0;
    const size_t b = shi < fhi ? nearest_node(f, n, shi) : n - 1;
    for (size_t j = 0; j < n; j++) {
      const double bw = 100.0 * sperling_b(f[j]);
      gv[j] = bw * bw * st[j];
    }
    add_quadrature(f, a, b, gv, 2.0, spec->quadrature, coef + EQTUNE_COMFORT_SPERLING * n);
  }
  free(gv);
  free(st);
  g->count = n;
  g->f_Hz = f;
  g->coef = coef;
  return EQTUNE_OK;
}

eqtune_status eqtune_comfort_ws_create(const eqtune_comfort_spec *spec,
                                       const eqtune_excitation *excitation, size_t point_count,
                                       const double *x_m, eqtune_spatial_psd_fn psd,
                                       const void *psd_user, const double *support_n_per_m,
                                       eqtune_comfort_ws **out, eqtune_error *err) {
  eqtune_issue is;
  if (!spec || !out || !psd || (point_count > 0 && !x_m))
    return eqtune_error_set(err, EQTUNE_EINVAL, "eqtune_comfort_ws_create: NULL argument");
  if (!eqtune_comfort_check(spec, excitation, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "%s: found %s, expected %s", is.key, is.found,
                            is.expected);
  if (point_count == 0)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "comfort: found no response point, expected at least one");
  double support[2] = {0.0, INFINITY};
  if (support_n_per_m) {
    if (!(support_n_per_m[0] >= 0.0 && support_n_per_m[0] < support_n_per_m[1]))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "comfort: spectrum support found [%.17g, %.17g], expected "
                              "0 <= lo < hi (cycles/m)",
                              support_n_per_m[0], support_n_per_m[1]);
    support[0] = support_n_per_m[0];
    support[1] = support_n_per_m[1];
  }
  eqtune_comfort_ws *ws = calloc(1, sizeof *ws);
  if (!ws) return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort workspace");
  const size_t ns = spec->speed_count > 0 ? spec->speed_count : 1;
  ws->point_count = point_count;
  ws->speed_count = ns;
  ws->points_m = malloc(point_count * sizeof *ws->points_m);
  ws->speeds_kmh = malloc(ns * sizeof *ws->speeds_kmh);
  ws->grids = calloc(ns, sizeof *ws->grids);
  ws->hbuf = malloc(2 * point_count * sizeof *ws->hbuf);
  ws->acc = malloc(NI * point_count * sizeof *ws->acc);
  ws->values = malloc(ns * NI * point_count * sizeof *ws->values);
  ws->per_speed = malloc(ns * NI * sizeof *ws->per_speed);
  if (!ws->points_m || !ws->speeds_kmh || !ws->grids || !ws->hbuf || !ws->acc || !ws->values ||
      !ws->per_speed) {
    eqtune_comfort_ws_destroy(ws);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort workspace");
  }
  memcpy(ws->points_m, x_m, point_count * sizeof *x_m);
  for (size_t s = 0; s < ns; s++)
    ws->speeds_kmh[s] = spec->speed_count > 0 ? spec->speeds_kmh[s] : excitation->speed_kmh;
  for (size_t s = 0; s < ns; s++) {
    ws->grids[s].speed_kmh = ws->speeds_kmh[s];
    const eqtune_status st =
        build_grid(&ws->grids[s], spec, ws->speeds_kmh[s] / 3.6, support, psd, psd_user, err);
    if (st != EQTUNE_OK) {
      eqtune_comfort_ws_destroy(ws);
      return st;
    }
  }
  *out = ws;
  return EQTUNE_OK;
}

/* ---- evaluation ----------------------------------------------------------------------------- */

/* The weight of node j in an unweighted integral ∫ X(f) S_t(f) df over the comfort band: the
 * quadrature weight times the track spectrum, i.e. the a_rms coefficient. The mount stroke
 * (∫ |H_u − H(x_u)|² S_t df) is integrated with it, so that the stroke and the comfort
 * indices share one grid and one quadrature whatever the rule is. */
static double plain_weight(const speed_grid *g, size_t j) {
  return g->coef[EQTUNE_COMFORT_A_RMS * g->count + j];
}

/* Room for the strokes of `units` units. */
static eqtune_status stroke_buffers(eqtune_comfort_ws *ws, size_t units, eqtune_error *err) {
  if (units <= ws->unit_cap && ws->stroke_rms) return EQTUNE_OK;
  const size_t cap = units > 0 ? units : 1;
  double *u = realloc(ws->unit_reim, 2 * cap * sizeof *u);
  if (u) ws->unit_reim = u;
  double *b = realloc(ws->body_reim, 2 * (BOGIES + cap) * sizeof *b);
  if (b) ws->body_reim = b;
  double *a = realloc(ws->stroke_acc, cap * sizeof *a);
  if (a) ws->stroke_acc = a;
  double *r = realloc(ws->stroke_rms, ws->speed_count * cap * sizeof *r);
  if (r) ws->stroke_rms = r;
  if (!u || !b || !a || !r)
    return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the mount strokes");
  ws->unit_cap = cap;
  return EQTUNE_OK;
}

static eqtune_status eval_speed(eqtune_comfort_ws *ws, size_t s, const eqtune_vehicle *vehicle,
                                eqtune_error *err) {
  const size_t np = ws->point_count;
  const speed_grid *g = &ws->grids[s];
  memset(ws->acc, 0, NI * np * sizeof *ws->acc);
  if (g->count > 0) {
    /* the wheelset delays at this speed (§4: never coherent), whatever the vehicle says */
    eqtune_vehicle v = *vehicle;
    v.excitation.coherent = 0;
    v.excitation.speed_kmh = g->speed_kmh;
    eqtune_model *model = NULL;
    eqtune_solver *solver = NULL;
    eqtune_status st = eqtune_model_create(&v, &model, err);
    if (st == EQTUNE_OK) st = eqtune_solver_create(model, np, ws->points_m, &solver, err);
    const size_t nu = vehicle->equipment_count;
    for (size_t u = 0; u < nu; u++) ws->stroke_acc[u] = 0.0;
    for (size_t j = 0; st == EQTUNE_OK && j < g->count; j++) {
      st = eqtune_solver_frf(solver, g->f_Hz[j], EQTUNE_QUANTITY_ACCELERATION, ws->hbuf, err);
      if (st != EQTUNE_OK) break;
      if (nu > 0) {
        /* The unit's own displacement H_u and the body's under it H(x_u) come from the same
         * attachment solution as the FRF (cached per frequency by the solver): the stroke
         * H_u − H(x_u) per unit track amplitude, integrated like a_rms. */
        st = eqtune_solver_attachments(solver, g->f_Hz[j], EQTUNE_QUANTITY_DISPLACEMENT, NULL,
                                       ws->unit_reim, ws->body_reim, err);
        if (st != EQTUNE_OK) break;
        const double w = plain_weight(g, j);
        for (size_t u = 0; u < nu; u++) {
          const double re = ws->unit_reim[2 * u] - ws->body_reim[2 * (BOGIES + u)];
          const double im = ws->unit_reim[2 * u + 1] - ws->body_reim[2 * (BOGIES + u) + 1];
          ws->stroke_acc[u] += w * (re * re + im * im);
        }
      }
      const double c0 = g->coef[0 * g->count + j], c1 = g->coef[1 * g->count + j],
                   c2 = g->coef[2 * g->count + j], c3 = g->coef[3 * g->count + j];
      for (size_t k = 0; k < np; k++) {
        const double re = ws->hbuf[2 * k], im = ws->hbuf[2 * k + 1];
        const double m2 = re * re + im * im; /* |H_a|²: S_a = |H_a|² S_t (§4) */
        ws->acc[0 * np + k] += c0 * m2;
        ws->acc[1 * np + k] += c1 * m2;
        ws->acc[2 * np + k] += c2 * m2;
        ws->acc[3 * np + k] += c3 * m2;
      }
    }
    eqtune_solver_destroy(solver);
    eqtune_model_destroy(model);
    if (st != EQTUNE_OK) return st;
  }
  double *val = ws->values + s * NI * np;
  for (size_t k = 0; k < np; k++) {
    val[EQTUNE_COMFORT_A_RMS * np + k] = sqrt(ws->acc[EQTUNE_COMFORT_A_RMS * np + k]);
    val[EQTUNE_COMFORT_WB_RMS * np + k] = sqrt(ws->acc[EQTUNE_COMFORT_WB_RMS * np + k]);
    val[EQTUNE_COMFORT_WK_RMS * np + k] = sqrt(ws->acc[EQTUNE_COMFORT_WK_RMS * np + k]);
    val[EQTUNE_COMFORT_SPERLING * np + k] = pow(ws->acc[EQTUNE_COMFORT_SPERLING * np + k], 0.15);
  }
  for (size_t u = 0; u < vehicle->equipment_count; u++)
    ws->stroke_rms[s * vehicle->equipment_count + u] =
        vehicle->equipment[u].mount == EQTUNE_MOUNT_ELASTIC && g->count > 0
            ? sqrt(ws->stroke_acc[u]) : 0.0;
  return EQTUNE_OK;
}

eqtune_status eqtune_comfort_eval(eqtune_comfort_ws *ws, const eqtune_vehicle *vehicle,
                                  const eqtune_comfort_result **result, eqtune_error *err) {
  if (!ws || !vehicle || !result)
    return eqtune_error_set(err, EQTUNE_EINVAL, "eqtune_comfort_eval: NULL argument");
  const size_t np = ws->point_count;
  eqtune_status sb = stroke_buffers(ws, vehicle->equipment_count, err);
  if (sb != EQTUNE_OK) return sb;
  for (size_t s = 0; s < ws->speed_count; s++) {
    const eqtune_status st = eval_speed(ws, s, vehicle, err);
    if (st != EQTUNE_OK) return st;
  }
  eqtune_comfort_result *r = &ws->result;
  r->point_count = np;
  r->speed_count = ws->speed_count;
  r->points_m = ws->points_m;
  r->speeds_kmh = ws->speeds_kmh;
  r->values = ws->values;
  r->per_speed = ws->per_speed;
  r->unit_count = vehicle->equipment_count;
  r->stroke_rms_m = ws->stroke_rms;
  for (size_t i = 0; i < NI; i++) {
    r->worst[i].value = -1.0;
    r->worst[i].position_m = NAN;
    r->worst[i].speed_kmh = NAN;
  }
  for (size_t s = 0; s < ws->speed_count; s++)
    for (size_t i = 0; i < NI; i++) {
      const double *val = ws->values + (s * NI + i) * np;
      eqtune_comfort_worst w = {val[0], ws->points_m[0], ws->speeds_kmh[s]};
      for (size_t k = 1; k < np; k++)
        /* strict: a tie keeps the smaller x (the points need not be sorted) */
        if (val[k] > w.value || (val[k] == w.value && ws->points_m[k] < w.position_m)) {
          w.value = val[k];
          w.position_m = ws->points_m[k];
        }
      ws->per_speed[s * NI + i] = w;
      if (w.value > r->worst[i].value) r->worst[i] = w; /* a tie keeps the earlier speed */
    }
  *result = r;
  return EQTUNE_OK;
}
