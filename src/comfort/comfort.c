/* Ride-comfort indices under track irregularity (interface spec §4; formulas, sources and the
 * integration accuracy in docs/comfort.md).
 *
 * Cost model: for each speed, one model and one solver; one acceleration FRF per quadrature
 * node, reused for every point. Every integral has the form ∫ c_i(f) |H(x_k, f)|² df with
 * c_i = weighting² × S_t: the default rule (eqt_comfort_integrate_adaptive, quadrature.c)
 * places Gauss-Kronrod panels between the breaks of the integrand (band edges, cut-offs,
 * Sperling's range, the spectrum's breaks) and halves them where the response needs it; the fixed rules (simpson, trapezoid)
 * fold spectrum, weightings and weights into one coefficient per index per grid node at
 * creation, and an evaluation is then sum_j c[i][j] |H_a(x_k, f_j)|².
 */
#include "eqtune/comfort.h"

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/format.h"
#include "comfort/quadrature.h"

#include "eqtune/envelope.h"
#include "eqtune/solver.h"

#define TWO_PI 6.283185307179586476925286766559
#define NI EQTUNE_COMFORT_INDEX_COUNT
/* eqtune_solver_attachments gives the body at the two bogies first, then at each unit. */
#define BOGIES 2

/* Sperling's weighting is defined over 0.5–30 Hz (§4). */
#define SPERLING_LO_HZ 0.5
#define SPERLING_HI_HZ 30.0

static const char *const quadrature_names[EQTUNE_COMFORT_QUADRATURE_COUNT] = {
    "simpson", "trapezoid", "adaptive"};

const char *eqtune_comfort_quadrature_name(eqtune_comfort_quadrature q) {
  return (q >= 0 && q < EQTUNE_COMFORT_QUADRATURE_COUNT) ? quadrature_names[q] : NULL;
}

static const char *const index_names[NI] = {"a_rms_m_s2", "wb_rms_m_s2", "wk_rms_m_s2",
                                            "sperling_wz"};

const char *eqtune_comfort_index_name(eqtune_comfort_index index) {
  return (index >= 0 && index < NI) ? index_names[index] : NULL;
}

static const char *const points_names[EQTUNE_COMFORT_POINTS_COUNT] = {"analysis", "list",
                                                                        "en12299"};

const char *eqtune_comfort_points_name(eqtune_comfort_points_kind kind) {
  return (kind >= 0 && kind < EQTUNE_COMFORT_POINTS_COUNT) ? points_names[kind] : NULL;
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
  s.quadrature = EQTUNE_COMFORT_QUADRATURE_ADAPTIVE;
  return s;
}

/* Shortest text of x for "found ..." (util/format.h). */
static const char *num(char *buf, size_t size, double x) {
  eqt_format_real(buf, size, x);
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
    return issue_set(issue, "comfort.quadrature", found, "\"adaptive\", \"simpson\" or \"trapezoid\"");
  }
  if (spec->spectrum_break_count > 0 && !spec->spectrum_breaks_n_per_m)
    return issue_set(issue, "comfort.spectrum_breaks_n_per_m", "nothing", "the spectrum's breaks (cycles/m)");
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

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* ---- response points ------------------------------------------------------------------------ */

int eqtune_comfort_check_points(const eqtune_comfort_spec *spec, const eqtune_vehicle *vehicle,
                                eqtune_issue *issue) {
  char found[96], expected[96], t1[40], t2[40];
  const double L = vehicle->body.length_m;
  const double a = spec->passenger_area_m[0], b = spec->passenger_area_m[1];
  const int has_area = !(a == 0.0 && b == 0.0);
  if (!(spec->points_kind >= 0 && spec->points_kind < EQTUNE_COMFORT_POINTS_COUNT)) {
    snprintf(found, sizeof found, "%d", (int)spec->points_kind);
    return issue_set(issue, "comfort.points", found, "\"analysis\", \"list\" or \"en12299\"");
  }
  if (has_area) {
    snprintf(found, sizeof found, "[%s, %s]", num(t1, sizeof t1, a), num(t2, sizeof t2, b));
    snprintf(expected, sizeof expected, "[a, b] with 0 <= a < b <= %s (the body length, m)",
             num(t1, sizeof t1, L));
    if (!(isfinite(a) && isfinite(b) && a >= 0.0 && a < b && b <= L))
      return issue_set(issue, "comfort.passenger_area_m", found, expected);
    if (spec->points_kind != EQTUNE_COMFORT_POINTS_ANALYSIS)
      return issue_set(issue, "comfort.passenger_area_m",
                       spec->points_kind == EQTUNE_COMFORT_POINTS_LIST
                           ? "a passenger area together with comfort.points_m"
                           : "a passenger area together with comfort.points = \"en12299\"",
                       "either the passenger area (the analysis' response points within it) or "
                       "a list of points, not both");
  }
  if (spec->points_kind == EQTUNE_COMFORT_POINTS_LIST) {
    if (spec->point_count == 0 || !spec->points_m)
      return issue_set(issue, "comfort.points_m", "no point", "at least one position on the body (m)");
    for (size_t i = 0; i < spec->point_count; i++) {
      const double x = spec->points_m[i];
      if (!(isfinite(x) && x >= 0.0 && x <= L)) {
        char key[64];
        snprintf(key, sizeof key, "comfort.points_m.[%zu]", i);
        snprintf(expected, sizeof expected, "a position on the body, 0 <= x <= %s (m)",
                 num(t1, sizeof t1, L));
        return issue_set(issue, key, num(t2, sizeof t2, x), expected);
      }
    }
  }
  return 1;
}

size_t eqtune_comfort_points(const eqtune_comfort_spec *spec, const eqtune_vehicle *vehicle,
                             double response_step_m, double *x_m) {
  const double L = vehicle->body.length_m;
  switch (spec->points_kind) {
  case EQTUNE_COMFORT_POINTS_LIST:
    if (x_m) memcpy(x_m, spec->points_m, spec->point_count * sizeof *x_m);
    return spec->point_count;
  case EQTUNE_COMFORT_POINTS_EN12299: {
    /* EN 12299: the floor over each bogie centre and at the body centre */
    double p[3] = {vehicle->bogies.positions_m[0], vehicle->bogies.positions_m[1], 0.5 * L};
    qsort(p, 3, sizeof *p, cmp_double);
    if (x_m) memcpy(x_m, p, sizeof p);
    return 3;
  }
  default: break;
  }
  const double a = spec->passenger_area_m[0], b = spec->passenger_area_m[1];
  if (a == 0.0 && b == 0.0) return eqtune_response_points(L, response_step_m, x_m);
  /* the analysis grid (k·step, then L: eqtune_response_points) strictly inside (a, b), with a
   * and b themselves as the ends; a grid point within 1e-9 m of an end is that end */
  size_t m = 0;
  if (x_m) x_m[m] = a;
  m++;
  for (size_t k = 0;; k++) {
    const double xk = (double)k * response_step_m;
    const int last = xk >= L - 1e-9 * response_step_m;
    const double x = last ? L : xk;
    if (x > a + 1e-9 && x < b - 1e-9) {
      if (x_m) x_m[m] = x;
      m++;
    }
    if (last || x >= b) break;
  }
  if (x_m) x_m[m] = b;
  m++;
  return m;
}

/* ---- workspace ------------------------------------------------------------------------------ */

/* The nodes of one speed and their quadrature weights. The spectrum and the weightings do not
 * depend on the vehicle, so they are folded with the weights into one coefficient per index
 * per node (comfort_coefficients); the weights stay for any further integrand. */
typedef struct {
  double speed_kmh;
  double v_m_s;
  size_t break_count; /* 0: the spectrum misses the band */
  double *breaks_Hz;   /* band edges / cut-offs, Sperling's 0.5, 30 Hz, the spectrum's breaks v·n,
                        * ascending, distinct */
  size_t count;   /* nodes of this speed's fixed grid (simpson, trapezoid; else 0) */
  double *f_Hz;   /* [count] */
  double *w;      /* [count] quadrature weights over the band within the spectrum's support */
  double *w_sp;   /* [count] the same over Sperling's 0.5–30 Hz within them */
  double *st;     /* [count] S_t(f) = S_n(f/v)/v (m²/Hz) */
  double *coef;   /* [NI][count]: weight × weighting² × S_t (× 2·100² for Sperling) */
} speed_grid;

struct eqtune_comfort_ws {
  size_t point_count, speed_count;
  eqtune_comfort_quadrature rule;
  eqtune_spatial_psd_fn psd; /* adaptive: called by eqtune_comfort_eval */
  const void *psd_user;
  double support[2];
  comfort_quad quad; /* the adaptive rule's work (src/comfort/quadrature.c) */
  double *points_m;
  double *speeds_kmh;
  speed_grid *grids;
  double *hbuf;   /* 2 × point_count */
  double *acc;    /* NI × point_count accumulators */
  double *values; /* speed_count × NI × point_count */
  eqtune_comfort_worst *per_speed;
  /* mount strokes (docs/constraints.md), when asked (eqtune_comfort_ws_set_strokes): grown to
   * the vehicle's unit count on evaluation */
  int strokes;
  size_t unit_cap;
  double *unit_reim, *body_reim; /* 2 × unit_cap, 2 × (2 + unit_cap) */
  double *stroke_acc;            /* unit_cap accumulators */
  double *stroke_rms;            /* speed_count × unit_cap */
  eqtune_comfort_result result;
};

static void grid_free(speed_grid *g) {
  free(g->breaks_Hz);
  free(g->f_Hz);
  free(g->w);
  free(g->w_sp);
  free(g->st);
  free(g->coef);
}

void eqtune_comfort_ws_destroy(eqtune_comfort_ws *ws) {
  if (!ws) return;
  if (ws->grids)
    for (size_t s = 0; s < ws->speed_count; s++) grid_free(&ws->grids[s]);
  free(ws->grids);
  eqt_comfort_quad_free(&ws->quad);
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

void eqtune_comfort_ws_set_strokes(eqtune_comfort_ws *ws, int on) {
  if (ws) ws->strokes = on != 0;
}

size_t eqtune_comfort_ws_frequency_count(const eqtune_comfort_ws *ws) {
  if (ws->rule == EQTUNE_COMFORT_QUADRATURE_ADAPTIVE) return ws->quad.frequency_count;
  size_t n = 0;
  for (size_t s = 0; s < ws->speed_count; s++) n += ws->grids[s].count;
  return n;
}

/* Index of the node nearest to f in the sorted grid. */
static size_t nearest_node(const double *f, size_t n, double x) {
  size_t best = 0;
  for (size_t j = 1; j < n; j++)
    if (fabs(f[j] - x) < fabs(f[best] - x)) best = j;
  return best;
}

/* Quadrature weights of the nodes a..b (inclusive) of the sorted grid f, added to w[j].
 * Trapezoid: the plain rule. Simpson: the three-point rule on pairs of panels, for unequal
 * panels h0, h1 the interpolating-parabola weights
 *   (h0+h1)/6·(2 − h1/h0),  (h0+h1)³/(6 h0 h1),  (h0+h1)/6·(2 − h0/h1),
 * used only when the panels differ by at most a factor 2 (else the weights grow without
 * bound); a panel left over (an odd count, or next to a short panel at an inserted node)
 * takes the trapezoid rule, whose O(h³) local error is negligible for one panel. */
static void add_grid_weights(const double *f, size_t a, size_t b, eqtune_comfort_quadrature rule,
                             double *w) {
  if (b <= a) return; /* one node or none: a zero-width range integrates to 0 */
  size_t j = a;
  while (j < b) {
    const double h0 = f[j + 1] - f[j];
    if (rule == EQTUNE_COMFORT_QUADRATURE_SIMPSON && j + 2 <= b) {
      const double h1 = f[j + 2] - f[j + 1];
      if (h1 <= 2.0 * h0 && h0 <= 2.0 * h1) {
        const double c = (h0 + h1) / 6.0;
        w[j] += c * (2.0 - h1 / h0);
        w[j + 1] += c * (h0 + h1) * (h0 + h1) / (h0 * h1);
        w[j + 2] += c * (2.0 - h0 / h1);
        j += 2;
        continue;
      }
    }
    w[j] += 0.5 * h0;
    w[j + 1] += 0.5 * h0;
    j += 1;
  }
}

/* The integrand's coefficients on one speed's nodes: out[j] = scale · weight_j · S_t(f_j) ·
 * gain2[j] (gain2 NULL: 1), with Sperling's weights (0.5–30 Hz) when `sperling`. Every §4
 * integral ∫ G(f) |H(x, f)|² S_t(f) df is then Σ_j out[j] |H(x, f_j)|²: the one quadrature of
 * this module, whatever response H is squared. */
static void comfort_coefficients(const speed_grid *g, const double *gain2, double scale,
                                 int sperling, double *out) {
  const double *w = sperling ? g->w_sp : g->w;
  for (size_t j = 0; j < g->count; j++)
    out[j] = scale * w[j] * g->st[j] * (gain2 ? gain2[j] : 1.0);
}

/* The nodes and weights of one speed for the fixed rules (simpson, trapezoid): the band grid
 * f_lo + i·step (eqtune_band_grid) within the support, with the cut-offs v·n_lo and v·n_hi
 * (where the spectrum jumps to zero) and Sperling's 0.5 and 30 Hz added as nodes, so that no
 * panel straddles one (§4: split there, docs/comfort.md, "Integration"). */
static eqtune_status grid_nodes(speed_grid *g, const eqtune_comfort_spec *spec, double flo,
                                double fhi, double slo, double shi, eqtune_error *err) {
  const double step = spec->step_Hz;
  double brk[4];
  size_t nbrk = 0;
  brk[nbrk++] = flo;
  if (slo > flo && slo < fhi) brk[nbrk++] = slo;
  if (shi > flo && shi < fhi) brk[nbrk++] = shi;
  brk[nbrk++] = fhi;
  double *f = NULL, *w = NULL, *wsp = NULL;
  size_t n = 0;
  {
    const size_t nb = eqtune_band_grid(spec->band_Hz, step, NULL);
    double *band = malloc(nb * sizeof *band);
    f = malloc((nb + 4) * sizeof *f);
    if (!band || !f) {
      free(band);
      goto nomem;
    }
    eqtune_band_grid(spec->band_Hz, step, band);
    for (size_t b = 0; b < nbrk; b++) f[n++] = brk[b];
    const double tol = 1e-6 * step; /* closer nodes than this are one node */
    for (size_t i = 0; i < nb; i++)
      if (band[i] > flo + tol && band[i] < fhi - tol) f[n++] = band[i];
    free(band);
    qsort(f, n, sizeof *f, cmp_double);
    size_t m = 1;
    for (size_t j = 1; j < n; j++)
      if (f[j] - f[m - 1] > tol) f[m++] = f[j];
    n = m;
    w = calloc(n, sizeof *w);
    wsp = calloc(n, sizeof *wsp);
    if (!w || !wsp) goto nomem;
    add_grid_weights(f, 0, n - 1, spec->quadrature, w);
    if (shi > flo && slo < fhi) {
      const size_t a = slo > flo ? nearest_node(f, n, slo) : 0;
      const size_t b = shi < fhi ? nearest_node(f, n, shi) : n - 1;
      add_grid_weights(f, a, b, spec->quadrature, wsp);
    }
  }
  g->count = n;
  g->f_Hz = f;
  g->w = w;
  g->w_sp = wsp;
  return EQTUNE_OK;
nomem:
  free(f);
  free(w);
  free(wsp);
  return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort grid");
}

/* S_n(f/v)/v: the temporal spectrum S_t (§4) at a node f of the support. n = f/v is clamped
 * into the support so that rounding at the edge nodes cannot drop them to the zero outside.
 * Returns 0 (and sets err) when the spectrum gives a negative or non-finite value. */
static int temporal_psd(eqtune_spatial_psd_fn psd, const void *user, const double support[2],
                        double v_m_s, double f, double *st, eqtune_error *err) {
  double nn = f / v_m_s;
  if (nn < support[0]) nn = support[0];
  if (nn > support[1]) nn = support[1];
  const double sn = psd(user, nn);
  if (!(isfinite(sn) && sn >= 0.0)) {
    char t1[40], t2[40];
    eqtune_error_set(err, EQTUNE_EINVAL,
                     "track spectrum: found %s at n = %s cycle/m, expected a finite value >= 0 "
                     "(m^2/(cycle/m))",
                     num(t1, sizeof t1, sn), num(t2, sizeof t2, nn));
    return 0;
  }
  *st = sn / v_m_s;
  return 1;
}

/* Nodes at which the adaptive rule checks the spectrum when the workspace is built (so that a
 * bad spectrum fails there, not in the middle of an optimisation): this many per piece. */
#define SPECTRUM_CHECKS_PER_PIECE 64

/* The grid of one speed, its spectrum and its coefficients (see the file comment). */
static eqtune_status build_grid(speed_grid *g, const eqtune_comfort_spec *spec, double v_m_s,
                                const double support[2], eqtune_spatial_psd_fn psd,
                                const void *user, eqtune_error *err) {
  const double lo = spec->band_Hz[0], hi = spec->band_Hz[1];
  const double flo = fmax(lo, v_m_s * support[0]);
  const double fhi = isfinite(support[1]) ? fmin(hi, v_m_s * support[1]) : hi;
  g->count = 0;
  g->break_count = 0;
  g->v_m_s = v_m_s;
  if (!(flo < fhi)) return EQTUNE_OK; /* the spectrum is zero over the whole band */
  const double slo = fmax(SPERLING_LO_HZ, lo), shi = fmin(SPERLING_HI_HZ, hi);
  g->breaks_Hz = malloc((4 + spec->spectrum_break_count) * sizeof *g->breaks_Hz);
  if (!g->breaks_Hz) return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort grid");
  size_t nb = 0;
  g->breaks_Hz[nb++] = flo;
  g->breaks_Hz[nb++] = fhi;
  if (slo > flo && slo < fhi) g->breaks_Hz[nb++] = slo;
  if (shi > flo && shi < fhi) g->breaks_Hz[nb++] = shi;
  for (size_t i = 0; i < spec->spectrum_break_count; i++) {
    const double fb = v_m_s * spec->spectrum_breaks_n_per_m[i];
    if (fb > flo && fb < fhi) g->breaks_Hz[nb++] = fb; /* NaN fails both tests */
  }
  qsort(g->breaks_Hz, nb, sizeof *g->breaks_Hz, cmp_double);
  /* breaks closer than 1e-9 of the band are one (a zero-width piece integrates to 0 anyway) */
  size_t m = 1;
  for (size_t j = 1; j < nb; j++)
    if (g->breaks_Hz[j] - g->breaks_Hz[m - 1] > 1e-9 * (fhi - flo)) g->breaks_Hz[m++] = g->breaks_Hz[j];
  g->breaks_Hz[m - 1] = fhi;
  g->break_count = m;
  if (spec->quadrature == EQTUNE_COMFORT_QUADRATURE_ADAPTIVE) {
    for (size_t b = 0; b + 1 < g->break_count; b++)
      for (int q = 0; q <= SPECTRUM_CHECKS_PER_PIECE; q++) {
        const double t = (double)q / SPECTRUM_CHECKS_PER_PIECE, a = g->breaks_Hz[b];
        double st;
        if (!temporal_psd(psd, user, support, v_m_s, a + t * (g->breaks_Hz[b + 1] - a), &st, err))
          return EQTUNE_EINVAL;
      }
    return EQTUNE_OK;
  }
  eqtune_status status = grid_nodes(g, spec, flo, fhi, slo, shi, err);
  if (status != EQTUNE_OK) return status;
  const size_t n = g->count;
  const double *f = g->f_Hz;
  g->st = malloc(n * sizeof *g->st);
  g->coef = malloc(NI * n * sizeof *g->coef);
  double *gv = malloc(n * sizeof *gv);
  if (!g->st || !g->coef || !gv) {
    free(gv);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort grid");
  }
  for (size_t j = 0; j < n; j++)
    if (!temporal_psd(psd, user, support, v_m_s, f[j], &g->st[j], err)) {
      free(gv);
      return EQTUNE_EINVAL;
    }
  comfort_coefficients(g, NULL, 1.0, 0, g->coef + EQTUNE_COMFORT_A_RMS * n); /* unweighted */
  for (size_t j = 0; j < n; j++) {
    const double wb = eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, f[j]);
    gv[j] = wb * wb;
  }
  comfort_coefficients(g, gv, 1.0, 0, g->coef + EQTUNE_COMFORT_WB_RMS * n);
  for (size_t j = 0; j < n; j++) {
    const double wk = eqtune_weighting_gain(EQTUNE_WEIGHTING_WK, f[j]);
    gv[j] = wk * wk;
  }
  comfort_coefficients(g, gv, 1.0, 0, g->coef + EQTUNE_COMFORT_WK_RMS * n);
  /* Sperling: (2 ∫ (100 B)² S_a df)^0.15 over 0.5–30 Hz within the band (§4) */
  for (size_t j = 0; j < n; j++) {
    const double bw = 100.0 * sperling_b(f[j]);
    gv[j] = bw * bw;
  }
  comfort_coefficients(g, gv, 2.0, 1, g->coef + EQTUNE_COMFORT_SPERLING * n);
  free(gv);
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
      !ws->per_speed || eqt_comfort_quad_reserve(&ws->quad, point_count, err) != EQTUNE_OK) {
    eqtune_comfort_ws_destroy(ws);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the comfort workspace");
  }
  memcpy(ws->points_m, x_m, point_count * sizeof *x_m);
  ws->rule = spec->quadrature;
  ws->psd = psd;
  ws->psd_user = psd_user;
  ws->support[0] = support[0];
  ws->support[1] = support[1];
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
  /* the adaptive rule's node values: the points' or the units' responses, whichever more */
  if (eqt_comfort_quad_reserve(&ws->quad, cap, err) != EQTUNE_OK) return EQTUNE_ENOMEM;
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

/* The comfort integrands at one frequency: the coefficients S_t, |W_b|² S_t, |W_k|² S_t and
 * 2·100² B² S_t (Sperling, within 0.5–30 Hz; else 0) and the responses |H_a(x_k, f)|². */
typedef struct {
  eqtune_comfort_ws *ws;
  const speed_grid *g;
  eqtune_solver *solver;
  size_t units; /* the strokes' integrand: the vehicle's units */
} comfort_ctx;

static eqtune_status comfort_integrand(void *vctx, double f, double *coef, double *resp,
                                       eqtune_error *err) {
  comfort_ctx *c = vctx;
  eqtune_comfort_ws *ws = c->ws;
  const size_t np = ws->point_count;
  double st;
  if (!temporal_psd(ws->psd, ws->psd_user, ws->support, c->g->v_m_s, f, &st, err))
    return EQTUNE_EINVAL;
  const eqtune_status s = eqtune_solver_frf(c->solver, f, EQTUNE_QUANTITY_ACCELERATION, ws->hbuf, err);
  if (s != EQTUNE_OK) return s;
  const double wb = eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, f);
  const double wk = eqtune_weighting_gain(EQTUNE_WEIGHTING_WK, f);
  /* the pieces split at 0.5 and 30 Hz: no node sits on either, a node is inside or outside */
  const double bs = (f >= SPERLING_LO_HZ && f <= SPERLING_HI_HZ) ? 100.0 * sperling_b(f) : 0.0;
  coef[EQTUNE_COMFORT_A_RMS] = st;
  coef[EQTUNE_COMFORT_WB_RMS] = wb * wb * st;
  coef[EQTUNE_COMFORT_WK_RMS] = wk * wk * st;
  coef[EQTUNE_COMFORT_SPERLING] = 2.0 * bs * bs * st;
  for (size_t k = 0; k < np; k++) {
    const double re = ws->hbuf[2 * k], im = ws->hbuf[2 * k + 1];
    resp[k] = re * re + im * im; /* |H_a|²: S_a = |H_a|² S_t (§4) */
  }
  return EQTUNE_OK;
}

/* The mount strokes' integrands at one frequency: the coefficient S_t (the a_rms integral's)
 * and the responses |H_u − H(x_u)|² of every unit, from the attachment solution of the
 * solver (its own unknowns include each unit's displacement, paper eq. (10)). */
static eqtune_status stroke_integrand(void *vctx, double f, double *coef, double *resp,
                                      eqtune_error *err) {
  comfort_ctx *c = vctx;
  eqtune_comfort_ws *ws = c->ws;
  double st;
  if (!temporal_psd(ws->psd, ws->psd_user, ws->support, c->g->v_m_s, f, &st, err))
    return EQTUNE_EINVAL;
  const eqtune_status s = eqtune_solver_attachments(c->solver, f, EQTUNE_QUANTITY_DISPLACEMENT,
                                                    NULL, ws->unit_reim, ws->body_reim, err);
  if (s != EQTUNE_OK) return s;
  coef[0] = st;
  for (size_t u = 0; u < c->units; u++) {
    const double re = ws->unit_reim[2 * u] - ws->body_reim[2 * (BOGIES + u)];
    const double im = ws->unit_reim[2 * u + 1] - ws->body_reim[2 * (BOGIES + u) + 1];
    resp[u] = re * re + im * im;
  }
  return EQTUNE_OK;
}

static eqtune_status eval_speed(eqtune_comfort_ws *ws, size_t s, const eqtune_vehicle *vehicle,
                                eqtune_error *err) {
  const size_t np = ws->point_count;
  const size_t nu = ws->strokes ? vehicle->equipment_count : 0;
  const speed_grid *g = &ws->grids[s];
  memset(ws->acc, 0, NI * np * sizeof *ws->acc);
  for (size_t u = 0; u < nu; u++) ws->stroke_acc[u] = 0.0;
  if (g->break_count > 0) {
    /* the wheelset delays at this speed (§4: never coherent), whatever the vehicle says */
    eqtune_vehicle v = *vehicle;
    v.excitation.coherent = 0;
    v.excitation.speed_kmh = g->speed_kmh;
    eqtune_model *model = NULL;
    eqtune_solver *solver = NULL;
    eqtune_status st = eqtune_model_create(&v, &model, err);
    if (st == EQTUNE_OK) st = eqtune_solver_create(model, np, ws->points_m, &solver, err);
    if (st == EQTUNE_OK && ws->rule == EQTUNE_COMFORT_QUADRATURE_ADAPTIVE) {
      comfort_ctx ctx = {ws, g, solver, nu};
      st = eqt_comfort_integrate_adaptive(&ws->quad, g->breaks_Hz, g->break_count, NI, np,
                                             comfort_integrand, &ctx, ws->acc, err);
      /* the strokes: the same rule over the same pieces, its own panels (their integrands are
       * not the comfort indices', and adapting the comfort panels to them would change the
       * indices) */
      if (st == EQTUNE_OK && nu > 0)
        st = eqt_comfort_integrate_adaptive(&ws->quad, g->breaks_Hz, g->break_count, 1, nu,
                                               stroke_integrand, &ctx, ws->stroke_acc, err);
    }
    for (size_t j = 0; st == EQTUNE_OK && ws->rule != EQTUNE_COMFORT_QUADRATURE_ADAPTIVE &&
                       j < g->count; j++) {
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
  for (size_t u = 0; u < nu; u++)
    ws->stroke_rms[s * nu + u] =
        vehicle->equipment[u].mount == EQTUNE_MOUNT_ELASTIC ? sqrt(ws->stroke_acc[u]) : 0.0;
  return EQTUNE_OK;
}

eqtune_status eqtune_comfort_eval(eqtune_comfort_ws *ws, const eqtune_vehicle *vehicle,
                                  const eqtune_comfort_result **result, eqtune_error *err) {
  if (!ws || !vehicle || !result)
    return eqtune_error_set(err, EQTUNE_EINVAL, "eqtune_comfort_eval: NULL argument");
  const size_t np = ws->point_count;
  ws->quad.frequency_count = 0;
  if (ws->strokes) {
    const eqtune_status sb = stroke_buffers(ws, vehicle->equipment_count, err);
    if (sb != EQTUNE_OK) return sb;
  }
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
  r->unit_count = ws->strokes ? vehicle->equipment_count : 0;
  r->stroke_rms_m = ws->strokes ? ws->stroke_rms : NULL;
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
