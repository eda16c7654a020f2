/* Ride-comfort indices (include/eqtune/comfort.h, interface spec §4):
 *   - the weightings against the EN 12299 values quoted in §4 and an independent evaluation;
 *   - every case of tests/data/comfort (an independent implementation): each index at each
 *     point and speed within 2e-3 relative, the worst seat and speed exact;
 *   - the quadrature: a finer grid, and composite Simpson done here on the solver's FRF, for
 *     the reference cases and every shipped problem with a track;
 *   - a rigid-body limit with a closed-form FRF;
 *   - the speed rules (coherent excitation without speeds) and the problem-file errors.
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, for the cost figures */
#define _DEFAULT_SOURCE /* strdup, dirent */
#include <complex.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "eqtune/comfort.h"
#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "eqtune/solver.h"
#include "eqtune/track.h"
#include "test_util.h"

#define DATA EQTUNE_TEST_DATA_DIR
#define TWO_PI 6.283185307179586476925286766559
#define NI EQTUNE_COMFORT_INDEX_COUNT

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* ---- weightings ----------------------------------------------------------------------------- */

static void test_weightings(void) {
  /* §4: |W_b| = 0.3911, 0.8218, 1.0559, 0.9183 at 1, 4, 8, 16 Hz (4 decimals) */
  const double f[4] = {1, 4, 8, 16}, wb[4] = {0.3911, 0.8218, 1.0559, 0.9183};
  for (int i = 0; i < 4; i++)
    CHECK_CLOSE(eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, f[i]), wb[i], 0, 5.1e-5, "|W_b| at %g Hz", f[i]);
  /* evaluated independently (Python complex arithmetic on the §4 formulas); the W_k values
   * agree with the ISO 2631-1 Table 3 factors 0.418, 0.482, 0.531, 0.967, 1.054, 1.036, 0.768,
   * 0.405 to their 3 decimals */
  const double g[8] = {0.5, 1, 2, 4, 6.3, 8, 16, 31.5};
  const double wb8[8] = {0.335405, 0.391077, 0.436675, 0.821789, 1.030930, 1.055925, 0.918252, 0.530900};
  const double wk8[8] = {0.418246, 0.482473, 0.531411, 0.967181, 1.054377, 1.036366, 0.768699, 0.404751};
  const double b8[8] = {0.336594, 0.489125, 0.610080, 0.772803, 0.775144, 0.639335, 0.276777, 0.130531};
  for (int i = 0; i < 8; i++) {
    CHECK_CLOSE(eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, g[i]), wb8[i], 0, 1e-6, "W_b at %g", g[i]);
    CHECK_CLOSE(eqtune_weighting_gain(EQTUNE_WEIGHTING_WK, g[i]), wk8[i], 0, 1e-6, "W_k at %g", g[i]);
    CHECK_CLOSE(eqtune_weighting_gain(EQTUNE_WEIGHTING_SPERLING, g[i]), b8[i], 0, 1e-6, "B at %g", g[i]);
  }
  double reim[2];
  eqtune_weighting_value(EQTUNE_WEIGHTING_WK, 4.0, reim);
  CHECK_CLOSE(hypot(reim[0], reim[1]), wk8[3], 0, 1e-6, "complex W_k magnitude");
  TEST_COND("gain 0 at f <= 0", eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, 0.0) == 0.0);
  TEST_COND("index names", strcmp(eqtune_comfort_index_name(EQTUNE_COMFORT_SPERLING), "sperling_wz") == 0 &&
                               eqtune_comfort_index_name(NI) == NULL);
}

/* ---- the expected files (a tiny reader for their fixed layout) ------------------------------ */

typedef struct {
  size_t point_count, speed_count;
  double points[256];
  double speeds[8];
  double v[8][NI][256];
} expected;

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *s = malloc((size_t)n + 1);
  if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
    free(s);
    s = NULL;
  }
  if (s) s[n] = '\0';
  fclose(f);
  return s;
}

/* After "key": at or after *pos, read a number or an array of numbers. */
static size_t read_key(const char *text, const char **pos, const char *key, double *out, size_t max) {
  char pat[64];
  snprintf(pat, sizeof pat, "\"%s\"", key);
  const char *p = strstr(*pos, pat);
  if (!p) return 0;
  p = strchr(p + strlen(pat), ':') + 1;
  while (*p == ' ' || *p == '\n') p++;
  size_t n = 0;
  if (*p == '[') {
    p++;
    for (;;) {
      char *end;
      const double x = strtod(p, &end);
      if (end == p) break;
      if (n < max) out[n] = x;
      n++;
      p = end;
      while (*p == ' ' || *p == '\n' || *p == ',') p++;
      if (*p == ']') break;
    }
  } else {
    char *end;
    out[0] = strtod(p, &end);
    n = end != p;
    p = end;
  }
  (void)text;
  *pos = p;
  return n;
}

static int load_expected(const char *path, expected *e) {
  char *s = slurp(path);
  if (!s) return 0;
  const char *p = s;
  e->point_count = read_key(s, &p, "points_m", e->points, 256);
  e->speed_count = 0;
  while (e->speed_count < 8) {
    const char *q = p;
    double sp;
    if (!read_key(s, &q, "speed_kmh", &sp, 1)) break;
    p = q;
    e->speeds[e->speed_count] = sp;
    for (int i = 0; i < NI; i++)
      if (read_key(s, &p, eqtune_comfort_index_name((eqtune_comfort_index)i),
                   e->v[e->speed_count][i], 256) != e->point_count) {
        free(s);
        return 0;
      }
    e->speed_count++;
  }
  free(s);
  return e->point_count > 0 && e->speed_count > 0;
}

/* ---- evaluation from a problem ---------------------------------------------------------------- */

typedef struct {
  eqtune_problem *problem;
  eqtune_track *track;
  eqtune_comfort_ws *ws;
  size_t point_count;
  double *points;
  double breaks[64];
} setup;

static void setup_free(setup *s) {
  eqtune_comfort_ws_destroy(s->ws);
  eqtune_track_destroy(s->track);
  eqtune_problem_destroy(s->problem);
  free(s->points);
  memset(s, 0, sizeof *s);
}

/* Load `path`, build its track and a comfort workspace over the analysis' response points;
 * `step_Hz` > 0 overrides the comfort grid step. `use_support`: pass the spectrum's support
 * (its cut-offs become grid nodes), with the default quadrature unless `rule` >= 0 sets it;
 * 0: sample the spectrum on the plain grid with the trapezoid rule, as the reference
 * implementation does. */
static int setup_load_over(setup *s, const char *path, size_t nov, const char *const *ov,
                           double step_Hz, int use_support, int rule) {
  eqtune_error err;
  memset(s, 0, sizeof *s);
  if (eqtune_problem_load(path, nov, ov, &s->problem, &err) != EQTUNE_OK) {
    printf("load %s: %s\n", path, err.msg);
    return 0;
  }
  const eqtune_problem *p = s->problem;
  /* the comfort points of the file (comfort.points, points_m, passenger_area_m) */
  s->point_count = eqtune_comfort_points(&p->comfort, &p->vehicle, p->analysis.response_step_m, NULL);
  s->points = malloc(s->point_count * sizeof *s->points);
  eqtune_comfort_points(&p->comfort, &p->vehicle, p->analysis.response_step_m, s->points);
  if (eqtune_track_create(&p->track, &s->track, &err) != EQTUNE_OK) {
    printf("track %s: %s\n", path, err.msg);
    return 0;
  }
  eqtune_comfort_spec spec = p->comfort;
  if (step_Hz > 0) spec.step_Hz = step_Hz;
  if (!use_support) spec.quadrature = EQTUNE_COMFORT_QUADRATURE_TRAPEZOID;
  if (rule >= 0) spec.quadrature = (eqtune_comfort_quadrature)rule;
  double support[2];
  eqtune_track_support_n_per_m(s->track, support);
  spec.spectrum_break_count = eqtune_track_breaks_n_per_m(s->track, 64, s->breaks);
  spec.spectrum_breaks_n_per_m = s->breaks;
  if (spec.spectrum_break_count > 64) {
    printf("%s: more than 64 spectrum breaks\n", path);
    return 0;
  }
  if (eqtune_comfort_ws_create(&spec, &p->vehicle.excitation, s->point_count, s->points,
                               eqtune_track_psd_cb, s->track, use_support ? support : NULL, &s->ws, &err) != EQTUNE_OK) {
    printf("ws %s: %s\n", path, err.msg);
    return 0;
  }
  return 1;
}

static int setup_load_rule(setup *s, const char *path, double step_Hz, int use_support, int rule) {
  return setup_load_over(s, path, 0, NULL, step_Hz, use_support, rule);
}

static int setup_load(setup *s, const char *path, double step_Hz, int use_support) {
  return setup_load_rule(s, path, step_Hz, use_support, -1);
}

static double worst_dev[2][NI];

/* One reference case: the library's default (adaptive Gauss-Kronrod split at the cut-offs,
 * Sperling's range and the spectrum's breaks), and the plain 0.01 Hz grid with the trapezoid
 * rule (zero outside the wavelength range). */
static void test_reference_case(int c, int use_support) {
  /* The library's adaptive rule: 1e-5. The reference is converged to about 1e-6 where its
   * Simpson pieces are smooth; in case03 (china_ballastless) they straddle the spectrum's
   * breaks, where the published pieces jump by up to 0.4 %, which leaves about 5e-6 in the
   * reference (test_converged reproduces this case to 1e-8 with pieces split there). The plain
   * 0.01 Hz grid with the trapezoid rule straddles the cut-offs: within the 2e-3 the reference
   * README quotes, no better. */
  const double rtol = use_support ? 1e-5 : 2e-3;
  char cfg[1024], js[1024];
  snprintf(cfg, sizeof cfg, "%s/comfort/case%02d.cfg", DATA, c);
  snprintf(js, sizeof js, "%s/comfort/case%02d.expected.json", DATA, c);
  static expected e;
  TEST_COND("expected file read", load_expected(js, &e));
  setup s;
  if (!setup_load(&s, cfg, 0, use_support)) {
    TEST_COND("case loads", 0);
    setup_free(&s);
    return;
  }
  eqtune_error err;
  const eqtune_comfort_result *r = NULL;
  const double t0 = now_s();
  const eqtune_status st = eqtune_comfort_eval(s.ws, &s.problem->vehicle, &r, &err);
  const double t1 = now_s();
  TEST_COND("comfort eval", st == EQTUNE_OK);
  if (st != EQTUNE_OK) {
    printf("  %s\n", err.msg);
    setup_free(&s);
    return;
  }
  TEST_COND("point count", r->point_count == e.point_count);
  TEST_COND("speed count", r->speed_count == e.speed_count);
  if (r->point_count != e.point_count || r->speed_count != e.speed_count) {
    setup_free(&s);
    return;
  }
  double dev[NI] = {0};
  for (size_t k = 0; k < e.point_count; k++)
    CHECK_CLOSE(r->points_m[k], e.points[k], 1e-12, 1e-12, "case%02d point %zu", c, k);
  double best[NI] = {-1, -1, -1, -1}, best_x[NI], best_v[NI];
  for (size_t sp = 0; sp < e.speed_count; sp++) {
    CHECK_CLOSE(r->speeds_kmh[sp], e.speeds[sp], 0, 0, "case%02d speed %zu", c, sp);
    for (int i = 0; i < NI; i++) {
      size_t kmax = 0;
      for (size_t k = 0; k < e.point_count; k++) {
        const double want = e.v[sp][i][k], got = eqtune_comfort_value(r, sp, (eqtune_comfort_index)i, k);
        CHECK_CLOSE(got, want, rtol, 0, "case%02d (%s) %.0f km/h %s at x = %g", c,
                    use_support ? "support" : "plain grid", e.speeds[sp],
                    eqtune_comfort_index_name((eqtune_comfort_index)i), e.points[k]);
        const double d = fabs(got - want) / fabs(want);
        if (d > dev[i]) dev[i] = d;
        if (want > e.v[sp][i][kmax]) kmax = k;
      }
      const eqtune_comfort_worst *w = &r->per_speed[sp * NI + i];
      TEST_COND("worst seat per speed is the reference's", w->position_m == e.points[kmax]);
      if (w->position_m != e.points[kmax])
        printf("  case%02d %s: worst at %g, reference %g\n", c,
               eqtune_comfort_index_name((eqtune_comfort_index)i), w->position_m, e.points[kmax]);
      TEST_COND("worst value is the point's", w->value == eqtune_comfort_value(r, sp, (eqtune_comfort_index)i, kmax) ||
                                                  w->position_m != e.points[kmax]);
      if (e.v[sp][i][kmax] > best[i]) {
        best[i] = e.v[sp][i][kmax];
        best_x[i] = e.points[kmax];
        best_v[i] = e.speeds[sp];
      }
    }
  }
  for (int i = 0; i < NI; i++) {
    TEST_COND("worst over speeds: position and speed exact",
              r->worst[i].position_m == best_x[i] && r->worst[i].speed_kmh == best_v[i]);
    if (dev[i] > worst_dev[use_support][i]) worst_dev[use_support][i] = dev[i];
  }
  printf("case%02d %s (%s, %zu points x %zu speeds, %zu FRFs, %.3f s): max rel dev a %.2e wb %.2e "
         "wk %.2e wz %.2e\n",
         c, use_support ? "support   " : "plain grid", eqtune_spectrum_name(s.problem->track.kind), r->point_count, r->speed_count,
         eqtune_comfort_ws_frequency_count(s.ws), t1 - t0, dev[0], dev[1], dev[2], dev[3]);

  if (c == 1 && use_support) {
    /* cost against one envelope evaluation (objective_eval: the envelope over the analysis
     * band and the peak refinement) of the same vehicle; best of 5 of each */
    eqtune_envelope_ws *ews = NULL;
    eqtune_envelope_summary o;
    eqtune_model *m = NULL;
    double tc = 1e9, te = 1e9;
    for (int rep = 0; rep < 5; rep++) {
      const double a0 = now_s();
      eqtune_comfort_eval(s.ws, &s.problem->vehicle, &r, &err);
      const double a1 = now_s();
      if (a1 - a0 < tc) tc = a1 - a0;
    }
    if (eqtune_model_create(&s.problem->vehicle, &m, &err) == EQTUNE_OK &&
        eqtune_envelope_ws_create(m, &s.problem->analysis, &ews, &err) == EQTUNE_OK) {
      for (int rep = 0; rep < 5; rep++) {
        const double e0 = now_s();
        eqtune_envelope_summarize(ews, &o, NULL, &err);
        const double e1 = now_s();
        if (e1 - e0 < te) te = e1 - e0;
      }
      size_t ng = 0;
      eqtune_envelope_ws_grid(ews, &ng);
      printf("cost (case01, %zu points): comfort %.2f ms for %zu FRFs (%zu speeds) vs envelope+peaks "
             "%.2f ms for a %zu-frequency band: ratio %.1f\n",
             r->point_count, 1e3 * tc, eqtune_comfort_ws_frequency_count(s.ws), r->speed_count, 1e3 * te, ng, tc / te);
    }
    eqtune_envelope_ws_destroy(ews);
    eqtune_model_destroy(m);
  }
  setup_free(&s);
}

/* ---- quadrature: a finer trapezoid grid and an independent Simpson --------------------------- */

/* Composite Simpson of the §4 integrals at every point over [a, b] for one speed, done here
 * from the solver's FRF, the track and the weightings (not the workspace). */
static void simpson_indices(eqtune_solver *solver, size_t np, const eqtune_track *track, double v,
                            double a, double b, double h_target, int sperling_only, double *acc) {
  size_t m = (size_t)ceil((b - a) / h_target);
  if (m % 2) m++;
  const double h = (b - a) / m;
  double sup[2];
  eqtune_track_support_n_per_m(track, sup);
  double *hr = malloc(2 * np * sizeof *hr);
  for (size_t j = 0; j <= m; j++) {
    const double f = j == m ? b : a + j * h;
    /* the spectrum at the ends is its limit from inside [a, b]: at a break of a piecewise
     * spectrum f/v could round to the other piece, an O(h) error */
    const double fs = j == 0 ? a + 1e-9 * (b - a) : j == m ? b - 1e-9 * (b - a) : f;
    double n = fs / v;
    if (n < sup[0]) n = sup[0]; /* the edges of the support are included */
    if (n > sup[1]) n = sup[1];
    const double st = eqtune_track_psd(track, n) / v;
    const double wsimp = (j == 0 || j == m ? 1.0 : (j % 2 ? 4.0 : 2.0)) * h / 3.0;
    const double wb = eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, f);
    const double wk = eqtune_weighting_gain(EQTUNE_WEIGHTING_WK, f);
    const double bs = 100.0 * eqtune_weighting_gain(EQTUNE_WEIGHTING_SPERLING, f);
    eqtune_solver_frf(solver, f, EQTUNE_QUANTITY_ACCELERATION, hr, NULL);
    for (size_t k = 0; k < np; k++) {
      const double sa = (hr[2 * k] * hr[2 * k] + hr[2 * k + 1] * hr[2 * k + 1]) * st * wsimp;
      if (sperling_only) {
        acc[3 * np + k] += 2.0 * bs * bs * sa;
      } else {
        acc[0 * np + k] += sa;
        acc[1 * np + k] += wb * wb * sa;
        acc[2 * np + k] += wk * wk * sa;
      }
    }
  }
  free(hr);
}

static void test_quadrature(void) {
  char cfg[1024];
  /* case02: german_high with wavelength_m = [3.28, 185]: the short-wave cut-off 337/3.6/3.28
   * = 28.5 Hz lies inside the band and inside Sperling's range */
  snprintf(cfg, sizeof cfg, "%s/comfort/case02.cfg", DATA);
  setup s, fine, simp01;
  eqtune_error err;
  if (!setup_load(&s, cfg, 0, 1) ||
      !setup_load_rule(&simp01, cfg, 0, 1, EQTUNE_COMFORT_QUADRATURE_SIMPSON) ||
      !setup_load_rule(&fine, cfg, 0.0025, 1, EQTUNE_COMFORT_QUADRATURE_SIMPSON)) {
    TEST_COND("quadrature setups", 0);
    return;
  }
  const eqtune_comfort_result *r = NULL, *rf = NULL, *r01 = NULL;
  TEST_COND("eval", eqtune_comfort_eval(s.ws, &s.problem->vehicle, &r, &err) == EQTUNE_OK);
  TEST_COND("eval simpson", eqtune_comfort_eval(simp01.ws, &simp01.problem->vehicle, &r01, &err) == EQTUNE_OK);
  TEST_COND("eval fine", eqtune_comfort_eval(fine.ws, &fine.problem->vehicle, &rf, &err) == EQTUNE_OK);
  const size_t np = s.point_count;
  double conv = 0, simp = 0;
  for (size_t k = 0; k < np; k++)
    for (int i = 0; i < NI; i++) {
      const double a = eqtune_comfort_value(r01, 0, i, k), b = eqtune_comfort_value(rf, 0, i, k);
      CHECK_CLOSE(a, b, 1e-5, 0, "simpson: 0.01 vs 0.0025 Hz grid, %s at %g",
                  eqtune_comfort_index_name(i), s.points[k]);
      if (fabs(a - b) / b > conv) conv = fabs(a - b) / b;
    }
  /* Simpson on a uniform grid per piece, h ≈ 0.005 Hz, split at the cut-off f_c = v/λ_min and
   * at 30 Hz */
  const double v = s.problem->comfort.speeds_kmh[0] / 3.6;
  double sup[2];
  eqtune_track_support_n_per_m(s.track, sup);
  const double lo = fmax(s.problem->comfort.band_Hz[0], v * sup[0]);
  const double hi = fmin(s.problem->comfort.band_Hz[1], v * sup[1]);
  eqtune_vehicle veh = s.problem->vehicle;
  veh.excitation.coherent = 0;
  veh.excitation.speed_kmh = s.problem->comfort.speeds_kmh[0];
  eqtune_model *m = NULL;
  eqtune_solver *sol = NULL;
  double *acc = calloc(NI * np, sizeof *acc);
  if (eqtune_model_create(&veh, &m, &err) == EQTUNE_OK &&
      eqtune_solver_create(m, np, s.points, &sol, &err) == EQTUNE_OK) {
    simpson_indices(sol, np, s.track, v, lo, hi, 0.005, 0, acc);
    simpson_indices(sol, np, s.track, v, fmax(lo, 0.5), fmin(hi, 30.0), 0.005, 1, acc);
    for (size_t k = 0; k < np; k++)
      for (int i = 0; i < NI; i++) {
        const double want = i == 3 ? pow(acc[3 * np + k], 0.15) : sqrt(acc[i * np + k]);
        const double got = eqtune_comfort_value(r, 0, i, k);
        CHECK_CLOSE(got, want, 1e-5, 0, "library vs Simpson here, %s at %g",
                    eqtune_comfort_index_name(i), s.points[k]);
        if (fabs(got - want) / want > simp) simp = fabs(got - want) / want;
      }
  }
  /* the plain-grid trapezoid (the reference's quadrature) straddles the cut-off: its error is
   * about 1e-3 here, which is why the library puts the cut-off on a node */
  setup plain;
  double plain_dev = 0;
  const eqtune_comfort_result *rp = NULL;
  if (setup_load(&plain, cfg, 0, 0) &&
      eqtune_comfort_eval(plain.ws, &plain.problem->vehicle, &rp, &err) == EQTUNE_OK)
    for (size_t k = 0; k < np; k++)
      for (int i = 0; i < NI; i++) {
        const double want = i == 3 ? pow(acc[3 * np + k], 0.15) : sqrt(acc[i * np + k]);
        const double d = fabs(eqtune_comfort_value(rp, 0, i, k) - want) / want;
        if (d > plain_dev) plain_dev = d;
      }
  TEST_COND("plain grid within the 2e-3 of the reference agreement", plain_dev < 2e-3);
  setup_free(&plain);
  /* the trapezoid rule with the cut-offs as nodes: §4's 1e-4, with less margin */
  double trap_dev = 0;
  if (setup_load_rule(&plain, cfg, 0, 1, EQTUNE_COMFORT_QUADRATURE_TRAPEZOID) &&
      eqtune_comfort_eval(plain.ws, &plain.problem->vehicle, &rp, &err) == EQTUNE_OK)
    for (size_t k = 0; k < np; k++)
      for (int i = 0; i < NI; i++) {
        const double want = i == 3 ? pow(acc[3 * np + k], 0.15) : sqrt(acc[i * np + k]);
        const double d = fabs(eqtune_comfort_value(rp, 0, i, k) - want) / want;
        if (d > trap_dev) trap_dev = d;
      }
  TEST_COND("trapezoid with the cut-offs as nodes within 1e-4", trap_dev < 1e-4);
  setup_free(&plain);
  printf("quadrature (case02): simpson 0.01 vs 0.0025 Hz max rel %.2e; library vs Simpson here %.2e; "
         "trapezoid, cut-offs as nodes %.2e; plain 0.01 Hz trapezoid, as the reference %.2e\n",
         conv, simp, trap_dev, plain_dev);
  free(acc);
  eqtune_solver_destroy(sol);
  eqtune_model_destroy(m);
  setup_free(&s);
  setup_free(&simp01);
  setup_free(&fine);
}

/* ---- the library's integrals against converged ones ------------------------------------------
 * Composite Simpson here (simpson_indices: the solver's FRF, the track and the weightings, not
 * the workspace) at about 0.0025 Hz on every piece between the cut-offs, Sperling's 0.5 and
 * 30 Hz and the spectrum's breaks: smooth pieces, so converged to about 1e-8 (Simpson's h⁴:
 * 0.01 Hz gives about 1e-6 on case02). The library's adaptive default must agree to 1e-6 on
 * every integral (the integrals: rms², Wz^(1/0.15)); measured: below 1e-7. */
static double worst_converged = 0.0;

static void test_converged(const char *path, size_t nov, const char *const *ov) {
  setup s;
  eqtune_error err;
  if (!setup_load_over(&s, path, nov, ov, 0, 1, -1)) {
    TEST_COND("converged: setup", 0);
    setup_free(&s);
    return;
  }
  const eqtune_comfort_result *r = NULL;
  if (eqtune_comfort_eval(s.ws, &s.problem->vehicle, &r, &err) != EQTUNE_OK) {
    printf("  %s\n", err.msg);
    TEST_COND("converged: eval", 0);
    setup_free(&s);
    return;
  }
  const size_t np = s.point_count;
  double sup[2], brk_n[64];
  eqtune_track_support_n_per_m(s.track, sup);
  const size_t nbn = eqtune_track_breaks_n_per_m(s.track, 64, brk_n);
  double *acc = malloc(NI * np * sizeof *acc);
  double dev = 0.0;
  for (size_t sp = 0; sp < r->speed_count; sp++) {
    const double v = r->speeds_kmh[sp] / 3.6;
    const double lo = fmax(s.problem->comfort.band_Hz[0], v * sup[0]);
    const double hi = fmin(s.problem->comfort.band_Hz[1], v * sup[1]);
    double b[80];
    size_t nb = 0;
    b[nb++] = lo;
    for (size_t i = 0; i < nbn && nb < 78; i++)
      if (v * brk_n[i] > lo && v * brk_n[i] < hi) b[nb++] = v * brk_n[i];
    if (0.5 > lo && 0.5 < hi) b[nb++] = 0.5;
    if (30.0 > lo && 30.0 < hi) b[nb++] = 30.0;
    b[nb++] = hi;
    for (size_t i = 1; i < nb; i++) /* insertion sort: a few entries */
      for (size_t j = i; j > 0 && b[j] < b[j - 1]; j--) {
        const double t = b[j];
        b[j] = b[j - 1];
        b[j - 1] = t;
      }
    eqtune_vehicle veh = s.problem->vehicle;
    veh.excitation.coherent = 0;
    veh.excitation.speed_kmh = r->speeds_kmh[sp];
    eqtune_model *m = NULL;
    eqtune_solver *sol = NULL;
    memset(acc, 0, NI * np * sizeof *acc);
    if (eqtune_model_create(&veh, &m, &err) == EQTUNE_OK &&
        eqtune_solver_create(m, np, s.points, &sol, &err) == EQTUNE_OK)
      for (size_t i = 0; i + 1 < nb; i++) {
        simpson_indices(sol, np, s.track, v, b[i], b[i + 1], 0.0025, 0, acc);
        if (b[i] >= 0.5 && b[i + 1] <= 30.0)
          simpson_indices(sol, np, s.track, v, b[i], b[i + 1], 0.0025, 1, acc);
      }
    else
      TEST_COND("converged: model", 0);
    for (size_t k = 0; k < np; k++)
      for (int i = 0; i < NI; i++) {
        const double x = eqtune_comfort_value(r, sp, (eqtune_comfort_index)i, k);
        const double got = i == EQTUNE_COMFORT_SPERLING ? pow(x, 1.0 / 0.15) : x * x;
        const double want = acc[i * np + k];
        CHECK_CLOSE(got, want, 1e-6, 0, "%s %.0f km/h: integral of %s at x = %g", path,
                    r->speeds_kmh[sp], eqtune_comfort_index_name((eqtune_comfort_index)i),
                    s.points[k]);
        const double d = fabs(got - want) / fabs(want);
        if (d > dev) dev = d;
      }
    eqtune_solver_destroy(sol);
    eqtune_model_destroy(m);
  }
  if (dev > worst_converged) worst_converged = dev;
  printf("converged (%s, %zu points x %zu speeds): library %zu FRFs, max rel dev of the integrals "
         "%.2e\n",
         path, np, r->speed_count, eqtune_comfort_ws_frequency_count(s.ws), dev);
  free(acc);
  setup_free(&s);
}

/* Every shipped problem with a track (the .cfg files of problems/: those whose comfort the
 * commands compute), in name order, against the converged integrals; the known comfort
 * problems must be among them, so that a renamed directory cannot make the loop pass on
 * nothing. */
static int cmp_name(const void *a, const void *b) {
  return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void test_shipped_converged(void) {
  char dir[1024], path[1400];
  snprintf(dir, sizeof dir, "%s/../../problems", DATA);
  DIR *d = opendir(dir);
  TEST_COND("problems/ can be listed", d != NULL);
  if (!d) return;
  char *names[256];
  size_t n = 0;
  for (struct dirent *e; (e = readdir(d)) != NULL && n < 256;) {
    const size_t len = strlen(e->d_name);
    if (len > 4 && strcmp(e->d_name + len - 4, ".cfg") == 0) names[n++] = strdup(e->d_name);
  }
  closedir(d);
  qsort(names, n, sizeof *names, cmp_name);
  int tested = 0, comfort = 0, comfort_tune = 0;
  for (size_t i = 0; i < n; i++) {
    snprintf(path, sizeof path, "%s/%s", dir, names[i]);
    eqtune_problem *p = NULL;
    const int with_track = eqtune_problem_load(path, 0, NULL, &p, NULL) == EQTUNE_OK && p->has_track;
    eqtune_problem_destroy(p);
    if (with_track) {
      test_converged(path, 0, NULL);
      tested++;
      comfort += strcmp(names[i], "paper-comfort.cfg") == 0;
      comfort_tune += strcmp(names[i], "paper-comfort-tune.cfg") == 0;
    }
    free(names[i]);
  }
  printf("converged: %d shipped problems with a track\n", tested);
  TEST_COND("the shipped comfort problems are among those tested", comfort && comfort_tune);
}

/* ---- comfort at the seats ------------------------------------------------------------------------
 * comfort.points = "en12299" (problems/paper-comfort.cfg's; bogies at 21.5 and 3.5 m, body
 * 25 m): the points are the bogie centres and exactly L/2, computed here from the vehicle; the
 * values equal those of the same positions given as a points_m list (the same points, the same
 * quadrature: bit for bit) and, to 1e-7, those at the same x among the analysis' 0.1 m response
 * points (the adaptive panels depend on the whole set of points, to the rule's ~1e-8); and the
 * integrals at the seats agree with composite Simpson from the solver's FRF at those x
 * (test_converged). A passenger area keeps the grid points inside it and adds its ends. */
static void test_seats(void) {
  char path[1024];
  snprintf(path, sizeof path, "%s/../../problems/paper-comfort.cfg", DATA);
  const char *en[] = {"comfort.points=\"en12299\""};
  setup a, b, g;
  if (!setup_load_over(&a, path, 1, en, 0, 1, -1)) {
    TEST_COND("seats: en12299 loads", 0);
    return;
  }
  const eqtune_vehicle *v = &a.problem->vehicle;
  const double L = v->body.length_m;
  double want[3] = {v->bogies.positions_m[0], v->bogies.positions_m[1], 0.5 * L};
  if (want[0] > want[1]) {
    const double t = want[0];
    want[0] = want[1];
    want[1] = t;
  }
  const double tmp = want[1]; /* ascending: front bogie, centre, rear bogie */
  want[1] = want[2];
  want[2] = tmp;
  TEST_COND("en12299: three points", a.point_count == 3);
  if (a.point_count == 3)
    TEST_COND("en12299: the bogie centres and exactly L/2",
              a.points[0] == want[0] && a.points[1] == want[1] && a.points[2] == want[2] &&
                  a.points[1] == 12.5);
  char list[128];
  snprintf(list, sizeof list, "comfort.points_m=[%.17g, %.17g, %.17g]", want[0], want[1], want[2]);
  const char *lo[] = {"comfort.points=\"list\"", list};
  const char *grid[] = {"comfort.points=\"analysis\""};
  eqtune_error err;
  const eqtune_comfort_result *ra = NULL, *rb = NULL, *rg = NULL;
  if (setup_load_over(&b, path, 2, lo, 0, 1, -1) && setup_load_over(&g, path, 1, grid, 0, 1, -1) &&
      eqtune_comfort_eval(a.ws, &a.problem->vehicle, &ra, &err) == EQTUNE_OK &&
      eqtune_comfort_eval(b.ws, &b.problem->vehicle, &rb, &err) == EQTUNE_OK &&
      eqtune_comfort_eval(g.ws, &g.problem->vehicle, &rg, &err) == EQTUNE_OK) {
    double dev = 0.0;
    for (size_t k = 0; k < 3; k++) {
      size_t kg = g.point_count;
      for (size_t j = 0; j < g.point_count; j++)
        if (fabs(g.points[j] - want[k]) < 1e-9) kg = j;
      TEST_COND("seat is on the 0.1 m grid", kg < g.point_count);
      if (kg == g.point_count) continue;
      for (size_t sp = 0; sp < ra->speed_count; sp++)
        for (int i = 0; i < NI; i++) {
          const double x = eqtune_comfort_value(ra, sp, (eqtune_comfort_index)i, k);
          TEST_COND("en12299 = the same points as a list, bit for bit",
                    x == eqtune_comfort_value(rb, sp, (eqtune_comfort_index)i, k));
          const double y = eqtune_comfort_value(rg, sp, (eqtune_comfort_index)i, kg);
          CHECK_CLOSE(x, y, 1e-7, 0, "en12299 vs the grid at x = %g, %.0f km/h %s", want[k],
                      ra->speeds_kmh[sp], eqtune_comfort_index_name((eqtune_comfort_index)i));
          if (fabs(x - y) / y > dev) dev = fabs(x - y) / y;
        }
    }
    /* the worst seat among the three: the body ends are not among them */
    for (int i = 0; i < NI; i++)
      TEST_COND("worst seat is a seat", ra->worst[i].position_m == want[0] ||
                                            ra->worst[i].position_m == want[1] ||
                                            ra->worst[i].position_m == want[2]);
    printf("seats (paper-comfort.cfg, en12299 at %g, %g, %g m): vs the 0.1 m grid at those x, max "
           "rel %.2e; worst Wz %.4f at %g m (grid: %.4f at %g m)\n",
           want[0], want[1], want[2], dev, ra->worst[EQTUNE_COMFORT_SPERLING].value,
           ra->worst[EQTUNE_COMFORT_SPERLING].position_m, rg->worst[EQTUNE_COMFORT_SPERLING].value,
           rg->worst[EQTUNE_COMFORT_SPERLING].position_m);
  } else
    TEST_COND("seats: setups and evaluations", 0);
  setup_free(&a);
  setup_free(&b);
  setup_free(&g);
  test_converged(path, 1, en);
  /* a passenger area: the 0.1 m grid points inside [2.05, 23.0] and both ends */
  const char *ar[] = {"comfort.points=\"analysis\"", "comfort.passenger_area_m=[2.05, 23.0]"};
  if (setup_load_over(&a, path, 2, ar, 0, 1, -1)) {
    /* 2.05, then 2.1, 2.2, ..., 22.9 (209 points), then 23.0 */
    TEST_COND("passenger area: count", a.point_count == 1 + 209 + 1);
    if (a.point_count == 211) {
      TEST_COND("passenger area: ends", a.points[0] == 2.05 && a.points[210] == 23.0);
      CHECK_CLOSE(a.points[1], 2.1, 1e-12, 0, "passenger area: first grid point");
      CHECK_CLOSE(a.points[209], 22.9, 1e-12, 0, "passenger area: last grid point");
    }
  } else
    TEST_COND("passenger area loads", 0);
  setup_free(&a);
}

/* ---- rigid-body limit ---------------------------------------------------------------------------
 * A very stiff body (first bending mode near 2 kHz) without damping, nearly massless bogies on
 * very stiff primary suspensions, no equipment, bogies symmetric about the body centre. At the
 * centre (the centre of mass) pitch does not show, and the body is one mass M on the two
 * secondary suspensions driven by the bogies, each the mean of its two wheelsets:
 *   H(L/2) = (2k + 2iωc)/(2k − ω²M + 2iωc) · (1/4) Σ_w exp(−iω τ_w),  τ_w = (x_lead − x_w)/v.
 * The indices at the centre are then integrated here with this closed form (Simpson, fine). */
static void test_rigid_limit(void) {
  eqtune_vehicle veh = eqtune_vehicle_default();
  const double L = 24.0, M = 30000.0, k2 = 3.0e5, c2 = 2.5e4, a = 8.75, hs = 1.25;
  veh.body.length_m = L;
  veh.body.mass_kg = M;
  veh.body.bending_stiffness_Nm2 = 1e14;
  veh.body.damping_model = EQTUNE_DAMPING_LOSS_FACTOR;
  veh.body.damping_value = 0.0;
  veh.bogies.positions_m[0] = L / 2 + a;
  veh.bogies.positions_m[1] = L / 2 - a;
  veh.bogies.mass_kg = 1e-3;
  veh.bogies.wheelset_half_spacing_m = hs;
  veh.bogies.primary.stiffness_N_m = 1e10;
  veh.bogies.primary.damping_Ns_m = 0.0;
  veh.bogies.secondary.stiffness_N_m = k2;
  veh.bogies.secondary.damping_Ns_m = c2;
  veh.equipment_count = 0;
  veh.excitation.coherent = 1; /* ignored: comfort uses the speeds */
  const double speed_kmh = 250.0, v = speed_kmh / 3.6;
  eqtune_track_spec ts = eqtune_track_spec_default(); /* german_low, 3–150 m */
  eqtune_track *track = NULL;
  eqtune_error err;
  if (eqtune_track_create(&ts, &track, &err) != EQTUNE_OK) return;
  double sup[2];
  eqtune_track_support_n_per_m(track, sup);
  eqtune_comfort_spec spec = eqtune_comfort_spec_default();
  spec.speed_count = 1;
  spec.speeds_kmh = &speed_kmh;
  const double x[3] = {L / 2, 0.0, L};
  eqtune_comfort_ws *ws = NULL;
  const eqtune_comfort_result *r = NULL;
  TEST_COND("rigid ws", eqtune_comfort_ws_create(&spec, &veh.excitation, 3, x, eqtune_track_psd_cb,
                                                 track, sup, &ws, &err) == EQTUNE_OK);
  TEST_COND("rigid eval", ws && eqtune_comfort_eval(ws, &veh, &r, &err) == EQTUNE_OK);
  if (!r) {
    printf("  %s\n", err.msg);
    eqtune_comfort_ws_destroy(ws);
    eqtune_track_destroy(track);
    return;
  }
  const double xw[4] = {L / 2 + a + hs, L / 2 + a - hs, L / 2 - a + hs, L / 2 - a - hs};
  double acc[NI] = {0};
  const double lo = fmax(0.5, v * sup[0]), hi = fmin(40.0, v * sup[1]);
  for (int part = 0; part < 2; part++) {
    const double pa = part ? fmax(lo, 0.5) : lo, pb = part ? fmin(hi, 30.0) : hi;
    const size_t m = 40000;
    const double h = (pb - pa) / m;
    for (size_t j = 0; j <= m; j++) {
      const double f = pa + j * h, w = TWO_PI * f;
      double complex sum = 0;
      for (int q = 0; q < 4; q++) sum += cexp(-I * w * (xw[0] - xw[q]) / v);
      const double complex hz = (2 * k2 + 2 * I * w * c2) / (2 * k2 - w * w * M + 2 * I * w * c2) * sum / 4.0;
      const double ha2 = w * w * w * w * creal(hz * conj(hz)); /* |−ω² H|² */
      double n = f / v;
      n = fmin(fmax(n, sup[0]), sup[1]);
      const double sa = ha2 * eqtune_track_psd(track, n) / v *
                        (j == 0 || j == m ? 1.0 : (j % 2 ? 4.0 : 2.0)) * h / 3.0;
      if (part) {
        const double b = 100.0 * eqtune_weighting_gain(EQTUNE_WEIGHTING_SPERLING, f);
        acc[3] += 2.0 * b * b * sa;
      } else {
        const double wb = eqtune_weighting_gain(EQTUNE_WEIGHTING_WB, f);
        const double wk = eqtune_weighting_gain(EQTUNE_WEIGHTING_WK, f);
        acc[0] += sa;
        acc[1] += wb * wb * sa;
        acc[2] += wk * wk * sa;
      }
    }
  }
  for (int i = 0; i < NI; i++) {
    const double want = i == 3 ? pow(acc[3], 0.15) : sqrt(acc[i]);
    CHECK_CLOSE(eqtune_comfort_value(r, 0, i, 0), want, 1e-4, 0, "rigid limit %s at the centre",
                eqtune_comfort_index_name(i));
    printf("rigid limit %s: %.6g (closed form %.6g)\n", eqtune_comfort_index_name(i),
           eqtune_comfort_value(r, 0, i, 0), want);
  }
  /* pitch adds at the ends */
  TEST_COND("ends ride worse than the centre",
            eqtune_comfort_value(r, 0, EQTUNE_COMFORT_A_RMS, 1) > eqtune_comfort_value(r, 0, EQTUNE_COMFORT_A_RMS, 0));
  eqtune_comfort_ws_destroy(ws);
  eqtune_track_destroy(track);
}

/* ---- speeds and errors ------------------------------------------------------------------------- */

static double flat_psd(const void *user, double n) {
  (void)user;
  return n > 0 ? 1e-6 : 0.0;
}

static double nan_psd(const void *user, double n) {
  (void)user;
  return n > 0.1 ? NAN : 1e-6;
}

static void test_speed_rules(void) {
  eqtune_comfort_spec spec = eqtune_comfort_spec_default();
  eqtune_excitation coherent = {1, 0.0}, moving = {0, 200.0};
  eqtune_issue is;
  eqtune_error err;
  eqtune_comfort_ws *ws = NULL;
  const double x[2] = {0.0, 12.0};
  TEST_COND("coherent and no speeds refused", !eqtune_comfort_check(&spec, &coherent, &is) &&
                                                  strcmp(is.key, "comfort.speeds_kmh") == 0);
  TEST_COND("ws refuses it too", eqtune_comfort_ws_create(&spec, &coherent, 2, x, flat_psd, NULL, NULL,
                                                          &ws, &err) == EQTUNE_EINVAL &&
                                     !ws && strstr(err.msg, "comfort.speeds_kmh") == err.msg);
  TEST_COND("no excitation and no speeds refused", !eqtune_comfort_check(&spec, NULL, &is));
  TEST_COND("the excitation's speed is the default", eqtune_comfort_check(&spec, &moving, &is));
  const double bad_speed = -5.0;
  spec.speed_count = 1;
  spec.speeds_kmh = &bad_speed;
  TEST_COND("negative speed refused", !eqtune_comfort_check(&spec, &moving, &is) &&
                                          strcmp(is.key, "comfort.speeds_kmh.[0]") == 0);
  spec = eqtune_comfort_spec_default();
  spec.band_Hz[0] = 40;
  spec.band_Hz[1] = 0.5;
  TEST_COND("inverted band refused", !eqtune_comfort_check(&spec, &moving, &is) &&
                                         strcmp(is.key, "comfort.band_Hz") == 0);
  spec = eqtune_comfort_spec_default();
  spec.step_Hz = 0;
  TEST_COND("zero step refused", !eqtune_comfort_check(&spec, &moving, &is) &&
                                     strcmp(is.key, "comfort.step_Hz") == 0);
  /* with the excitation's speed: one result at that speed */
  spec = eqtune_comfort_spec_default();
  eqtune_vehicle veh = eqtune_vehicle_default();
  veh.excitation = coherent; /* the vehicle's own excitation is ignored by eval */
  const eqtune_comfort_result *r = NULL;
  TEST_COND("ws with the excitation's speed",
            eqtune_comfort_ws_create(&spec, &moving, 2, x, flat_psd, NULL, NULL, &ws, &err) == EQTUNE_OK);
  TEST_COND("eval", ws && eqtune_comfort_eval(ws, &veh, &r, &err) == EQTUNE_OK);
  TEST_COND("one speed, the excitation's", r && r->speed_count == 1 && r->speeds_kmh[0] == 200.0);
  if (r) {
    int positive = 1;
    for (int i = 0; i < NI; i++)
      for (size_t k = 0; k < 2; k++) positive &= eqtune_comfort_value(r, 0, i, k) > 0;
    TEST_COND("all indices positive", positive);
    /* the same vehicle with a coherent excitation declared gives the same numbers: the
     * speed's delays are used whatever it says (§4) */
    const double a0 = eqtune_comfort_value(r, 0, EQTUNE_COMFORT_WB_RMS, 1);
    veh.excitation = moving;
    eqtune_comfort_eval(ws, &veh, &r, &err);
    CHECK_CLOSE(eqtune_comfort_value(r, 0, EQTUNE_COMFORT_WB_RMS, 1), a0, 0, 0, "excitation ignored");
  }
  eqtune_comfort_ws_destroy(ws);
  eqtune_comfort_ws_destroy(NULL);
  ws = NULL;
  TEST_COND("a spectrum giving NaN is refused, nothing built",
            eqtune_comfort_ws_create(&spec, &moving, 2, x, nan_psd, NULL, NULL, &ws, &err) == EQTUNE_EINVAL &&
                !ws && strstr(err.msg, "track spectrum: found nan"));
}

/* Problem files with bad track/comfort sections: exit-2 errors naming the key and the line. */
static void test_bad_files(void) {
  static const struct {
    const char *file, *key;
    long line; /* the line of the offending key (or of its group when the key is missing) */
  } bad[] = {
      {"comfort-unknown-spectrum.cfg", "track.spectrum", 22},
      {"comfort-table-not-ascending.cfg", "track.table_n_per_m", 23},
      {"comfort-table-non-positive.cfg", "track.table_psd_m2_per_cycle_m", 24},
      {"comfort-table-lengths.cfg", "track.table_psd_m2_per_cycle_m", 24},
      {"comfort-wavelength-inverted.cfg", "track.wavelength_m", 23},
      {"comfort-coherent-no-speed.cfg", "comfort.speeds_kmh", 22},
      {"comfort-negative-speed.cfg", "comfort.speeds_kmh.[1]", 23},
      {"comfort-unknown-key.cfg", "comfort.speed_kmh", 23},
      {"comfort-point-off-body.cfg", "comfort.points_m.[2]", 23},
      {"comfort-points-twice.cfg", "comfort.points_m", 24},
      {"comfort-points-unknown.cfg", "comfort.points", 23},
      {"comfort-area-off-body.cfg", "comfort.passenger_area_m", 23},
      {"comfort-area-with-points.cfg", "comfort.passenger_area_m", 24},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char path[1024], head[1100];
    snprintf(path, sizeof path, "%s/bad/comfort/%s", DATA, bad[i].file);
    eqtune_problem *p = NULL;
    eqtune_error err;
    const eqtune_status st = eqtune_problem_load(path, 0, NULL, &p, &err);
    snprintf(head, sizeof head, "%s:", path);
    /* FILE:LINE: KEY: found X, expected Y */
    const char *after = strncmp(err.msg, head, strlen(head)) == 0 ? err.msg + strlen(head) : NULL;
    int line_ok = 0;
    if (after) {
      char *end;
      const long line = strtol(after, &end, 10);
      line_ok = line == bad[i].line && strncmp(end, ": ", 2) == 0 && strncmp(end + 2, bad[i].key, strlen(bad[i].key)) == 0 &&
                strstr(end, ": found ") && strstr(end, ", expected ");
    }
    TEST_COND(bad[i].file, st == EQTUNE_EINVAL && !p && line_ok);
    if (!(st == EQTUNE_EINVAL && line_ok)) printf("  %s: status %d: %s\n", bad[i].file, (int)st, err.msg);
    eqtune_problem_destroy(p);
  }
  /* without the sections: absent, and the defaults of the modules */
  {
    char path0[1024];
    snprintf(path0, sizeof path0, "%s/good/base.cfg", DATA);
    eqtune_problem *p0 = NULL;
    TEST_COND("a problem without track/comfort loads", eqtune_problem_load(path0, 0, NULL, &p0, NULL) == EQTUNE_OK);
    if (p0)
      TEST_COND("sections absent, defaults", !p0->has_track && !p0->has_comfort &&
                                                 p0->track.kind == EQTUNE_SPECTRUM_GERMAN_LOW &&
                                                 p0->comfort.band_Hz[0] == 0.5 && p0->comfort.band_Hz[1] == 40.0 &&
                                                 p0->comfort.step_Hz == 0.01 && p0->comfort.speed_count == 0);
    eqtune_problem_destroy(p0);
  }
  /* and the good ones read back their keys */
  char path[1024];
  snprintf(path, sizeof path, "%s/comfort/case06.cfg", DATA);
  eqtune_problem *p = NULL;
  TEST_COND("case06 loads", eqtune_problem_load(path, 0, NULL, &p, NULL) == EQTUNE_OK);
  if (p) {
    TEST_COND("track present, table of 25", p->has_track && p->track.kind == EQTUNE_SPECTRUM_TABLE &&
                                                p->track.table_count == 25);
    TEST_COND("comfort present, one speed", p->has_comfort && p->comfort.speed_count == 1 &&
                                                p->comfort.speeds_kmh[0] == 181.0);
    TEST_COND("default wavelength range", p->track.wavelength_m[0] == 0 && p->track.wavelength_m[1] == 0);
  }
  eqtune_problem_destroy(p);
  snprintf(path, sizeof path, "%s/comfort/case02.cfg", DATA);
  const char *ov[] = {"comfort.band_Hz=[1.0, 20.0]"};
  p = NULL;
  TEST_COND("--set of a comfort key", eqtune_problem_load(path, 1, ov, &p, NULL) == EQTUNE_OK && p &&
                                          p->comfort.band_Hz[0] == 1.0 && p->comfort.band_Hz[1] == 20.0);
  if (p) CHECK_CLOSE(p->track.wavelength_m[0], 3.28, 0, 0, "wavelength read");
  eqtune_problem_destroy(p);
}

int main(void) {
  test_weightings();
  test_speed_rules();
  test_bad_files();
  for (int c = 1; c <= 6; c++) {
    test_reference_case(c, 1);
    test_reference_case(c, 0);
  }
  for (int u = 1; u >= 0; u--)
    printf("worst relative deviation over all cases (%s): a_rms %.2e, wb_rms %.2e, "
           "wk_rms %.2e, sperling %.2e\n",
           u ? "support" : "plain grid", worst_dev[u][0], worst_dev[u][1], worst_dev[u][2],
           worst_dev[u][3]);
  test_quadrature();
  {
    char path[1024];
    for (int c = 1; c <= 6; c++) {
      snprintf(path, sizeof path, "%s/comfort/case%02d.cfg", DATA, c);
      test_converged(path, 0, NULL);
    }
    test_shipped_converged();
    test_seats();
    printf("converged: worst relative deviation of the library's integrals %.2e\n", worst_converged);
  }
  test_rigid_limit();
  return test_report();
}
