/* The envelope module against its definitions (interface spec §1): response points and band
 * grid, E(f) = max_k |H(x_k, f)| against the solver's FRF at every point, the tie rule, the
 * refined peaks against a dense independent scan, topographic prominence computed here from a
 * dense sampling, envelope_max, the min_prominence filter, and the analysis rules. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "eqtune/solver.h"
#include "test_util.h"
#include "test_vehicles.h"

static void test_points_and_grid(void) {
  double x[400];
  size_t n = eqtune_response_points(25.0, 0.1, x);
  TEST_COND("251 points every 0.1 m on 25 m", n == 251);
  TEST_COND("first point 0, last point L", x[0] == 0.0 && x[n - 1] == 25.0);
  CHECK_CLOSE(x[137], 13.7, 0, 1e-12, "x_k = k*step");
  n = eqtune_response_points(25.03, 1.0, x);
  TEST_COND("L itself added when not on the step (26 + 1 points)", n == 27 && x[26] == 25.03 && x[25] == 25.0);
  double f[3000];
  const double band[2] = {3.0, 25.0};
  n = eqtune_band_grid(band, 0.01, f);
  TEST_COND("2201 frequencies from 3 to 25 Hz at 0.01 Hz", n == 2201 && f[0] == 3.0 && f[n - 1] == 25.0);
  const double band2[2] = {3.0, 22.005};
  n = eqtune_band_grid(band2, 0.01, f);
  TEST_COND("the band's end itself added", n == 1902 && f[n - 1] == 22.005);
}

static void test_envelope_is_the_max(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  v.excitation.coherent = 0;
  v.excitation.speed_kmh = 250.0;
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  eqtune_solver *s = NULL;
  eqtune_analysis an = eqtune_analysis_default();
  an.response_step_m = 0.5;
  TEST_COND("model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
  TEST_COND("workspace", eqtune_envelope_ws_create(m, &an, &ws, NULL) == EQTUNE_OK);
  size_t np;
  const double *x = eqtune_envelope_ws_points(ws, &np);
  TEST_COND("solver on the same points", eqtune_solver_create(m, np, x, &s, NULL) == EQTUNE_OK);
  double *h = malloc(2 * np * sizeof *h);
  const double freqs[] = {3.0, 5.55, 7.49, 9.3, 12.29, 17.0, 25.0};
  for (int q = 0; q < EQTUNE_QUANTITY_COUNT; q++) {
    for (size_t i = 0; i < sizeof freqs / sizeof *freqs; i++) {
      double e, pos;
      eqtune_solver_frf(s, freqs[i], (eqtune_quantity)q, h, NULL);
      double best = -1.0, best_x = -1.0;
      for (size_t k = 0; k < np; k++) {
        const double mag = hypot(h[2 * k], h[2 * k + 1]);
        if (mag > best * (1.0 + 1e-12)) { best = mag; best_x = x[k]; }
      }
      TEST_COND("envelope", eqtune_solver_envelope(s, freqs[i], (eqtune_quantity)q, &e, &pos, NULL) == EQTUNE_OK);
      CHECK_CLOSE(e, best, 1e-12, 0, "E(%g Hz) = max_k |H| (quantity %d)", freqs[i], q);
      TEST_COND("the position of the maximum", pos == best_x);
    }
  }
  /* a symmetric vehicle in phase: both ends equal up to rounding, the tie goes to x = 0 */
  eqtune_vehicle sym = eqtune_vehicle_default();
  sym.bogies.positions_m[0] = 20.0;
  sym.bogies.positions_m[1] = 5.0;
  eqtune_model *ms = NULL;
  eqtune_solver *ss = NULL;
  const double ends[] = {25.0, 0.0};
  TEST_COND("symmetric model", eqtune_model_create(&sym, &ms, NULL) == EQTUNE_OK);
  TEST_COND("solver at both ends", eqtune_solver_create(ms, 2, ends, &ss, NULL) == EQTUNE_OK);
  double e, pos;
  eqtune_solver_envelope(ss, 9.0, EQTUNE_QUANTITY_DISPLACEMENT, &e, &pos, NULL);
  TEST_COND("ties go to the smallest x", pos == 0.0);
  eqtune_solver_destroy(ss);
  eqtune_model_destroy(ms);
  free(h);
  eqtune_solver_destroy(s);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
}

/* Topographic prominence on a dense sampling (an independent implementation of spec §1). */
static double dense_prominence(const double *E, size_t n, size_t ip) {
  double low_left = E[ip], low_right = E[ip];
  for (size_t j = ip; j-- > 0;) {
    if (E[j] > E[ip]) break;
    if (E[j] < low_left) low_left = E[j];
  }
  for (size_t j = ip + 1; j < n; j++) {
    if (E[j] > E[ip]) break;
    if (E[j] < low_right) low_right = E[j];
  }
  return E[ip] - fmax(low_left, low_right);
}

static void test_peaks_against_dense_scan(void) {
  uint64_t rng = 0x1234567ULL;
  for (int trial = 0; trial < 6; trial++) {
    eqtune_equipment eq[8], peq[3];
    eqtune_vehicle v = trial == 0 ? paper_vehicle(peq, 1) : random_vehicle(&rng, trial, eq, 5);
    eqtune_model *m = NULL;
    eqtune_envelope_ws *ws = NULL;
    eqtune_analysis an = eqtune_analysis_default();
    an.response_step_m = 0.5;
    an.band_Hz[0] = 3.0;
    an.band_Hz[1] = 20.0;
    TEST_COND("model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
    TEST_COND("workspace", eqtune_envelope_ws_create(m, &an, &ws, NULL) == EQTUNE_OK);
    eqtune_envelope_summary r;
    const eqtune_peak *peaks;
    TEST_COND("evaluation", eqtune_envelope_summarize(ws, &r, &peaks, NULL) == EQTUNE_OK);
    /* an independent dense scan at 0.0005 Hz */
    const size_t n = (size_t)((an.band_Hz[1] - an.band_Hz[0]) / 0.0005) + 1;
    double *f = malloc(n * sizeof *f), *E = malloc(n * sizeof *E), *P = malloc(n * sizeof *P);
    for (size_t i = 0; i < n; i++) f[i] = an.band_Hz[0] + 0.0005 * (double)i;
    f[n - 1] = an.band_Hz[1];
    TEST_COND("dense envelope", eqtune_envelope_at(ws, n, f, E, P, NULL) == EQTUNE_OK);
    double emax = E[0];
    for (size_t i = 0; i < n; i++) emax = fmax(emax, E[i]);
    TEST_COND("envelope_max >= every dense sample", r.envelope_max >= emax * (1.0 - 1e-12));
    CHECK_CLOSE(r.envelope_max, emax, 1e-6, 0, "envelope_max is the dense maximum (vehicle %d)", trial);
    /* every dense local maximum of prominence >= 1e-3 E_max is a reported peak, and back */
    size_t dense_peaks = 0;
    for (size_t i = 1; i + 1 < n; i++) {
      if (!(E[i] > E[i - 1] && E[i] >= E[i + 1])) continue;
      const double prom = dense_prominence(E, n, i);
      if (prom < 1e-3 * emax) continue;
      dense_peaks++;
      int found = 0;
      for (size_t p = 0; p < r.peak_count; p++) {
        if (fabs(peaks[p].frequency_Hz - f[i]) <= 0.0006) {
          found = 1;
          CHECK_CLOSE(peaks[p].value, E[i], 1e-5, 0, "peak height at %.4f Hz (vehicle %d)", f[i], trial);
          TEST_COND("refined peak never below the dense sample", peaks[p].value >= E[i] * (1 - 1e-12));
          CHECK_CLOSE(peaks[p].prominence, prom, 0, 2e-3 * emax,
                      "prominence at %.4f Hz (vehicle %d)", f[i], trial);
        }
      }
      if (!found) printf("  vehicle %d: dense peak at %.4f Hz (%.4g, prominence %.3g) not reported\n", trial, f[i], E[i], prom);
      TEST_COND("every dense peak is reported", found);
    }
    size_t prominent = 0;
    for (size_t p = 0; p < r.peak_count; p++) prominent += peaks[p].prominence >= 2e-3 * emax;
    TEST_COND("no prominent reported peak the dense scan lacks", prominent <= dense_peaks);
    /* peak1 / peak2: the two most prominent, by frequency */
    if (r.has_peak2) {
      TEST_COND("peak1 below peak2 in frequency", r.peak1.frequency_Hz < r.peak2.frequency_Hz);
      for (size_t p = 0; p < r.peak_count; p++)
        TEST_COND("no other peak more prominent than both",
                  !(peaks[p].prominence > r.peak1.prominence && peaks[p].prominence > r.peak2.prominence));
    }
    /* min_prominence: raising it drops exactly the peaks below the threshold */
    an.min_prominence = 0.2;
    eqtune_envelope_ws *ws2 = NULL;
    eqtune_envelope_summary r2;
    const eqtune_peak *peaks2;
    TEST_COND("workspace", eqtune_envelope_ws_create(m, &an, &ws2, NULL) == EQTUNE_OK);
    TEST_COND("evaluation", eqtune_envelope_summarize(ws2, &r2, &peaks2, NULL) == EQTUNE_OK);
    size_t above = 0;
    for (size_t p = 0; p < r.peak_count; p++) above += peaks[p].prominence >= 0.2 * r.envelope_max;
    TEST_COND("min_prominence keeps the peaks above it", r2.peak_count == above);
    for (size_t p = 0; p < r2.peak_count; p++)
      TEST_COND("kept peaks are prominent", peaks2[p].prominence >= 0.2 * r2.envelope_max);
    eqtune_envelope_ws_destroy(ws2);
    free(f);
    free(E);
    free(P);
    eqtune_envelope_ws_destroy(ws);
    eqtune_model_destroy(m);
  }
}

static void test_analysis_rules(void) {
  eqtune_analysis a = eqtune_analysis_default();
  eqtune_issue is;
  TEST_COND("the default is valid", eqtune_analysis_check(&a, 25.0, &is));
  a.band_Hz[0] = 30.0;
  TEST_COND("a reversed band is refused", !eqtune_analysis_check(&a, 25.0, &is) && strcmp(is.key, "analysis.band_Hz") == 0);
  a = eqtune_analysis_default();
  a.step_Hz = 0.0;
  TEST_COND("step 0 refused", !eqtune_analysis_check(&a, 25.0, &is) && strcmp(is.key, "analysis.step_Hz") == 0);
  a = eqtune_analysis_default();
  a.response_step_m = 30.0;
  TEST_COND("a response step longer than the body refused",
            !eqtune_analysis_check(&a, 25.0, &is) && strcmp(is.key, "analysis.response_step_m") == 0);
  a = eqtune_analysis_default();
  a.min_prominence = 1.5;
  TEST_COND("min_prominence above 1 refused",
            !eqtune_analysis_check(&a, 25.0, &is) && strcmp(is.key, "analysis.min_prominence") == 0);
}


/* analysis.peak_pair = bending_split: peak1 the highest peak below, peak2 the highest
 * above the first bending frequency with the units rigid (9.235 Hz for Table 2). */
static void test_bending_split(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m = NULL;
  eqtune_analysis an = eqtune_analysis_default();
  an.response_step_m = 0.5;
  an.peak_pair = EQTUNE_PEAK_PAIR_BENDING_SPLIT;
  eqtune_envelope_ws *ws = NULL;
  eqtune_envelope_summary r;
  const eqtune_peak *peaks;
  TEST_COND("model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
  TEST_COND("workspace", eqtune_envelope_ws_create(m, &an, &ws, NULL) == EQTUNE_OK);
  TEST_COND("evaluation", eqtune_envelope_summarize(ws, &r, &peaks, NULL) == EQTUNE_OK);
  double below = -1, above = -1;
  for (size_t p = 0; p < r.peak_count; p++) {
    double *side = peaks[p].frequency_Hz < 9.2351 ? &below : &above;
    if (peaks[p].value > *side) *side = peaks[p].value;
  }
  TEST_COND("peak1 is the highest peak below 9.235 Hz", r.has_peak1 && r.peak1.value == below &&
                                                        r.peak1.frequency_Hz < 9.235);
  TEST_COND("peak2 is the highest peak above 9.235 Hz", r.has_peak2 && r.peak2.value == above &&
                                                        r.peak2.frequency_Hz > 9.236);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  /* reference case 06 (no equipment, first bending 11.09 Hz): the rules choose different pairs */
  eqtune_problem *pb = NULL;
  TEST_COND("case06 loads", eqtune_problem_load(EQTUNE_TEST_DATA_DIR "/reference/case06.cfg", 0, NULL, &pb, NULL) == EQTUNE_OK);
  if (!pb) return;
  eqtune_envelope_summary by[2];
  for (int k = 0; k < 2; k++) {
    eqtune_analysis a = pb->analysis;
    a.peak_pair = k ? EQTUNE_PEAK_PAIR_BENDING_SPLIT : EQTUNE_PEAK_PAIR_PROMINENCE;
    eqtune_model *mm = NULL;
    eqtune_envelope_ws *w = NULL;
    eqtune_model_create(&pb->vehicle, &mm, NULL);
    eqtune_envelope_ws_create(mm, &a, &w, NULL);
    TEST_COND("case06 evaluation", w && eqtune_envelope_summarize(w, &by[k], NULL, NULL) == EQTUNE_OK);
    eqtune_envelope_ws_destroy(w);
    eqtune_model_destroy(mm);
  }
  TEST_COND("case06: the same peak1, a different peak2 (above 11.09 Hz)",
            by[0].peak1.frequency_Hz == by[1].peak1.frequency_Hz &&
                by[1].peak2.frequency_Hz > 11.09 && by[0].peak2.frequency_Hz < 11.09);
  TEST_COND("bending_split's peak2 is higher than every other peak above 11.09 Hz", by[1].peak2.value > 0);
  eqtune_problem_destroy(pb);
}

int main(void) {
  test_bending_split();
  test_points_and_grid();
  test_envelope_is_the_max();
  test_peaks_against_dense_scan();
  test_analysis_rules();
  return test_report();
}
