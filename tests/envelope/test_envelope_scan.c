/* The adaptive band scan against the step_Hz grid at a fine step: on every shared
 * reference case and on generated vehicles (0-10 units, rigid and elastic, light damping of
 * every model, coherent and 50-400 km/h, every quantity, coarse and fine response points), the
 * adaptive scan must find the same peaks (every peak of prominence >= 1e-3 envelope_max that
 * one finds, the other finds at the same frequency to 1e-4 Hz and height to 1e-6), the same
 * envelope_max (1e-6) and the same peak1/peak2 (unless the spec's choice is fragile).
 * Also: names, validation, the scan over given points (ws_create_at), zero damping (the
 * floor), and the evaluation counts. Prints the counts compared. */
#define _POSIX_C_SOURCE 200809L
#include <glob.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "test_util.h"
#include "test_vehicles.h"

/* peaks below this fraction of envelope_max in prominence are not compared: they are
 * numerical ripples of a shoulder whose existence depends on rounding */
static const double MIN_COMPARED_PROMINENCE = 1e-3;

typedef struct {
  size_t vehicles, peaks_compared, fragile, evals_adaptive, evals_grid;
  double worst_df, worst_dh, worst_dmax, worst_dprom;
  double worst_prom_below; /* how much smaller an adaptive prominence is than the grid's */
  size_t max_evals_adaptive;
  /* peaks below MIN_COMPARED_PROMINENCE (not a failure): how many of the fine grid's the
   * adaptive scan misses, and how many the default 0.01 Hz grid misses */
  size_t small_fine, small_missed_adaptive, small_missed_coarse;
  size_t only_adaptive; /* genuine peaks (>= 1e-3) the fine grid steps over */
} tally;

typedef struct {
  eqtune_envelope_summary r;
  eqtune_peak *peaks; /* copy, r.peak_count entries */
} evaluation;

static int evaluate(const eqtune_model *m, eqtune_analysis an, size_t n_at, const double *at,
                    evaluation *out) {
  eqtune_envelope_ws *ws = NULL;
  eqtune_error err;
  const eqtune_peak *pk = NULL;
  out->peaks = NULL;
  if (eqtune_envelope_ws_create_at(m, &an, n_at, at, &ws, &err) != EQTUNE_OK ||
      eqtune_envelope_summarize(ws, &out->r, &pk, &err) != EQTUNE_OK) {
    printf("evaluation failed: %s\n", err.msg);
    eqtune_envelope_ws_destroy(ws);
    return 0;
  }
  out->peaks = malloc((out->r.peak_count + 1) * sizeof *out->peaks);
  memcpy(out->peaks, pk, out->r.peak_count * sizeof *pk);
  eqtune_envelope_ws_destroy(ws);
  return 1;
}

/* Is p a genuine local maximum of E (higher than E 1e-5 Hz either side)? The fine grid's
 * 0.002 Hz can step over a peak that sits between two kinks; the adaptive scan, which locates
 * kinks to 1/64 of its spacing, then finds a peak the grid does not. */
static int genuine_peak(eqtune_envelope_ws *ws, const eqtune_peak *p) {
  const double f[2] = {p->frequency_Hz - 1e-5, p->frequency_Hz + 1e-5};
  double v[2], x[2];
  return ws && eqtune_envelope_at(ws, 2, f, v, x, NULL) == EQTUNE_OK && v[0] < p->value &&
         v[1] < p->value;
}

/* Every peak of `a` with prominence >= MIN_COMPARED_PROMINENCE·emax is in `b`; with `ws` (a
 * is the adaptive scan) a peak of `a` that `b` lacks passes if it is a genuine maximum. */
static void peaks_contained(const evaluation *a, const evaluation *b, const char *what,
                            const char *label, eqtune_envelope_ws *ws, tally *t) {
  const double emax = a->r.envelope_max;
  for (size_t i = 0; i < a->r.peak_count; i++) {
    const eqtune_peak *p = &a->peaks[i];
    if (p->prominence < MIN_COMPARED_PROMINENCE * emax) continue;
    const eqtune_peak *best = NULL;
    for (size_t j = 0; j < b->r.peak_count; j++)
      if (!best || fabs(b->peaks[j].frequency_Hz - p->frequency_Hz) <
                       fabs(best->frequency_Hz - p->frequency_Hz))
        best = &b->peaks[j];
    const double df = best ? fabs(best->frequency_Hz - p->frequency_Hz) : INFINITY;
    const double dh = best ? fabs(best->value - p->value) / p->value : INFINITY;
    if (ws && !(df <= 1e-4 && dh <= 1e-6) && genuine_peak(ws, p)) {
      t->only_adaptive++;
      test_passed_count++;
      continue;
    }
    t->peaks_compared++;
    if (df > t->worst_df) t->worst_df = df;
    if (dh > t->worst_dh) t->worst_dh = dh;
    if (best) {
      const double dp = fabs(best->prominence - p->prominence) / emax;
      if (dp > t->worst_dprom) t->worst_dprom = dp;
    }
    if (best && !ws && df <= 1e-4) {
      /* the grid's valley is a refined minimum of E on the walk, so the adaptive scan's
       * lowest point there is no higher: its prominence is not smaller (beyond the Brent
       * tolerance on a V-shaped kink, slope x 1e-6 Hz; seen: < 1e-6) */
      const double below = (p->prominence - best->prominence) / emax;
      if (below > t->worst_prom_below) t->worst_prom_below = below;
      if (below > 1e-5) {
        printf("FAIL %s: peak at %.6f Hz: prominence %.9e with the adaptive scan, %.9e on the "
               "grid\n", label, p->frequency_Hz, best->prominence, p->prominence);
        test_failed_count++;
      } else {
        test_passed_count++;
      }
    }
    if (!(df <= 1e-4 && dh <= 1e-6)) {
      printf("FAIL %s: peak at %.6f Hz (value %.6e, prominence %.3e of envelope_max) found by "
             "the %s scan; nearest of the other at %.6f Hz (value %.6e)\n",
             label, p->frequency_Hz, p->value, p->prominence / emax, what,
             best ? best->frequency_Hz : NAN, best ? best->value : NAN);
      test_failed_count++;
    } else {
      test_passed_count++;
    }
  }
}

/* Peaks of `fine` (any prominence) with no peak of `b` within 1e-4 Hz. */
static size_t missed(const evaluation *fine, const evaluation *b, size_t *small) {
  size_t count = 0;
  for (size_t i = 0; i < fine->r.peak_count; i++) {
    const eqtune_peak *p = &fine->peaks[i];
    if (p->prominence >= MIN_COMPARED_PROMINENCE * fine->r.envelope_max) continue;
    if (small) (*small)++;
    int found = 0;
    for (size_t j = 0; j < b->r.peak_count && !found; j++)
      found = fabs(b->peaks[j].frequency_Hz - p->frequency_Hz) <= 1e-4;
    count += !found;
  }
  return count;
}

/* Is the choice of peak1/peak2 fragile: the 2nd and 3rd prominences within 10 %? */
static int fragile(const evaluation *e) {
  double p[3] = {-1, -1, -1};
  for (size_t i = 0; i < e->r.peak_count; i++) {
    double x = e->peaks[i].prominence;
    for (int k = 0; k < 3; k++)
      if (x > p[k]) { double tmp = p[k]; p[k] = x; x = tmp; }
  }
  return p[2] > 0 && p[2] >= 0.9 * p[1];
}

static void compare(const eqtune_model *m, const eqtune_analysis *an, double fine_step,
                    size_t n_at, const double *at, const char *label, tally *t) {
  eqtune_analysis ad = *an, gr = *an;
  ad.scan = EQTUNE_SCAN_ADAPTIVE;
  gr.scan = EQTUNE_SCAN_GRID;
  gr.step_Hz = fine_step;
  evaluation A, G;
  const int ok_a = evaluate(m, ad, n_at, at, &A), ok_g = evaluate(m, gr, n_at, at, &G);
  TEST_COND(label, ok_a && ok_g);
  if (!ok_a || !ok_g) {
    free(A.peaks);
    free(G.peaks);
    return;
  }
  t->vehicles++;
  t->evals_adaptive += A.r.evaluations;
  t->evals_grid += G.r.evaluations;
  if (A.r.evaluations > t->max_evals_adaptive) t->max_evals_adaptive = A.r.evaluations;
  const double dmax = fabs(A.r.envelope_max - G.r.envelope_max) / G.r.envelope_max;
  if (dmax > t->worst_dmax) t->worst_dmax = dmax;
  CHECK_CLOSE(A.r.envelope_max, G.r.envelope_max, 1e-6, 0.0, "%s: envelope_max", label);
  eqtune_envelope_ws *ws = NULL;
  eqtune_envelope_ws_create_at(m, &ad, n_at, at, &ws, NULL);
  peaks_contained(&G, &A, "grid", label, NULL, t);
  peaks_contained(&A, &G, "adaptive", label, ws, t);
  eqtune_envelope_ws_destroy(ws);
  eqtune_analysis co = *an;
  co.scan = EQTUNE_SCAN_GRID;
  co.step_Hz = 0.01;
  evaluation C;
  if (an->min_prominence == 0.0 && evaluate(m, co, n_at, at, &C)) {
    t->small_missed_adaptive += missed(&G, &A, &t->small_fine);
    t->small_missed_coarse += missed(&G, &C, NULL);
    free(C.peaks);
  }
  if (fragile(&G) || fragile(&A)) {
    t->fragile++;
  } else {
    TEST_COND("peak1 exists in both or neither", A.r.has_peak1 == G.r.has_peak1);
    TEST_COND("peak2 exists in both or neither", A.r.has_peak2 == G.r.has_peak2);
    if (A.r.has_peak1 && G.r.has_peak1)
      CHECK_CLOSE(A.r.peak1.frequency_Hz, G.r.peak1.frequency_Hz, 0.0, 1e-4, "%s: peak1", label);
    if (A.r.has_peak2 && G.r.has_peak2)
      CHECK_CLOSE(A.r.peak2.frequency_Hz, G.r.peak2.frequency_Hz, 0.0, 1e-4, "%s: peak2", label);
  }
  free(A.peaks);
  free(G.peaks);
}

static double log_uniform(uint64_t *rng, double lo, double hi) {
  return exp(test_uniform(rng, log(lo), log(hi)));
}

/* A generated vehicle: harder than test_vehicles.h's random_vehicle (lighter damping, up to
 * ten units, the whole speed range), every combination cycling with `index`. */
static eqtune_vehicle generated(uint64_t *rng, int index, eqtune_equipment *eq,
                                eqtune_analysis *an) {
  eqtune_vehicle v = eqtune_vehicle_default();
  const double L = test_uniform(rng, 18.0, 27.0);
  v.body.length_m = L;
  v.body.mass_kg = test_uniform(rng, 20000.0, 38000.0);
  v.body.bending_stiffness_Nm2 = test_uniform(rng, 2.5e9, 5.5e9);
  v.body.damping_model = (eqtune_damping_model)(index % 3);
  v.body.damping_reference_Hz = test_uniform(rng, 8.0, 11.0);
  const double eta = log_uniform(rng, 0.003, 0.03); /* loss factor at ~10 Hz */
  switch (v.body.damping_model) {
  case EQTUNE_DAMPING_KELVIN_VOIGT: /* η = ω μI / EI at 10 Hz */
    v.body.damping_value = eta * v.body.bending_stiffness_Nm2 / (6.283185307179586 * 10.0);
    break;
  case EQTUNE_DAMPING_MODAL_RATIO: v.body.damping_value = 0.5 * eta; break;
  default: v.body.damping_value = eta; break;
  }
  random_bogies(rng, L, &v.bogies, log_uniform, 3e3, 5e3); /* lighter dampers than usual */
  const int n = (index * 7 + index / 11) % 11;
  random_units(rng, L, index, n, eq, n > 5 ? 2500.0 : 6000.0, log_uniform, 0.005);
  v.equipment = eq;
  v.equipment_count = (size_t)n;
  v.excitation.coherent = index % 4 == 0;
  v.excitation.speed_kmh = test_uniform(rng, 50.0, 400.0);
  *an = eqtune_analysis_default();
  an->quantity = (eqtune_quantity)((index / 3) % 3);
  const double steps[] = {0.1, 0.25, 0.5, 1.0, 0.3, 0.7};
  an->response_step_m = steps[(index / 2) % 6];
  if (index % 5 == 4) { /* other bands, edges through the rigid-body tails */
    an->band_Hz[0] = test_uniform(rng, 1.0, 4.0);
    an->band_Hz[1] = test_uniform(rng, 15.0, 30.0);
  }
  return v;
}

static void test_names_and_checks(void) {
  eqtune_scan s;
  TEST_COND("default scan is adaptive", eqtune_analysis_default().scan == EQTUNE_SCAN_ADAPTIVE);
  TEST_COND("names", strcmp(eqtune_scan_name(EQTUNE_SCAN_ADAPTIVE), "adaptive") == 0 &&
                         strcmp(eqtune_scan_name(EQTUNE_SCAN_GRID), "grid") == 0 &&
                         eqtune_scan_name(EQTUNE_SCAN_COUNT) == NULL);
  TEST_COND("from name", eqtune_scan_from_name("grid", &s) && s == EQTUNE_SCAN_GRID &&
                             eqtune_scan_from_name("adaptive", &s) && s == EQTUNE_SCAN_ADAPTIVE &&
                             !eqtune_scan_from_name("fine", &s));
  eqtune_analysis an = eqtune_analysis_default();
  an.scan = (eqtune_scan)7;
  eqtune_issue is;
  TEST_COND("an unknown scan is refused, naming analysis.scan",
            !eqtune_analysis_check(&an, 25.0, &is) && strcmp(is.key, "analysis.scan") == 0);
}

/* The paper vehicle: the scan's budget (<= 250 evaluations including refinements) and the
 * grid mode's count (2201 + refinements). */
static void test_paper_budget(tally *t) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m;
  TEST_COND("paper model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
  eqtune_analysis an = eqtune_analysis_default();
  evaluation A, G;
  an.scan = EQTUNE_SCAN_GRID;
  TEST_COND("paper, grid", evaluate(m, an, 0, NULL, &G));
  an.scan = EQTUNE_SCAN_ADAPTIVE;
  TEST_COND("paper, adaptive", evaluate(m, an, 0, NULL, &A));
  printf("paper vehicle: %zu envelope evaluations adaptive, %zu grid (0.01 Hz)\n",
         A.r.evaluations, G.r.evaluations);
  TEST_COND("paper vehicle: the adaptive scan takes at most 250 evaluations",
            A.r.evaluations <= 250);
  TEST_COND("paper vehicle: the grid takes its 2201 frequencies and some refinement",
            G.r.evaluations > 2201 && G.r.evaluations < 2201 + 400);
  free(A.peaks);
  free(G.peaks);
  compare(m, &an, 0.001, 0, NULL, "paper vehicle", t);
  eqtune_model_destroy(m);
}

static void test_reference_cases(tally *t) {
  glob_t g;
  const int found = glob(EQTUNE_TEST_DATA_DIR "/reference/case*.cfg", 0, NULL, &g) == 0;
  TEST_COND("reference cases found", found && g.gl_pathc >= 10);
  for (size_t i = 0; found && i < g.gl_pathc; i++) {
    eqtune_problem *p = NULL;
    eqtune_error err;
    eqtune_model *m = NULL;
    if (eqtune_problem_load(g.gl_pathv[i], 0, NULL, &p, &err) != EQTUNE_OK ||
        eqtune_model_create(&p->vehicle, &m, &err) != EQTUNE_OK) {
      printf("FAIL %s: %s\n", g.gl_pathv[i], err.msg);
      test_failed_count++;
      eqtune_problem_destroy(p);
      continue;
    }
    const char *name = strrchr(g.gl_pathv[i], '/') + 1;
    compare(m, &p->analysis, 0.001, 0, NULL, name, t);
    eqtune_model_destroy(m);
    eqtune_problem_destroy(p);
  }
  if (found) globfree(&g);
}

static void test_generated(int count, uint64_t seed, tally *t, tally *t_at) {
  uint64_t rng = seed;
  for (int i = 0; i < count; i++) {
    eqtune_equipment eq[10];
    eqtune_analysis an;
    eqtune_vehicle v = generated(&rng, i, eq, &an);
    eqtune_model *m;
    eqtune_error err;
    char label[64];
    snprintf(label, sizeof label, "generated vehicle %d", i);
    if (eqtune_model_create(&v, &m, &err) != EQTUNE_OK) {
      printf("FAIL %s: %s\n", label, err.msg);
      test_failed_count++;
      continue;
    }
    compare(m, &an, 0.002, 0, NULL, label, t);
    if (i % 4 == 1) { /* one response curve (the `peaks --at` of the paper's figures) */
      const double at[1] = {test_uniform(&rng, 0.0, v.body.length_m)};
      snprintf(label, sizeof label, "generated vehicle %d at x = %.3f m", i, at[0]);
      compare(m, &an, 0.002, 1, at, label, t_at);
    }
    eqtune_model_destroy(m);
  }
}

/* No damping anywhere but the primary suspension: the floor keeps the spacing finite and the
 * scan finishes with a bounded count; its peaks are still local maxima. */
static void test_zero_damping(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  v.body.damping_value = 0.0;
  v.bogies.secondary.damping_Ns_m = 0.0;
  for (int j = 0; j < 3; j++) eq[j].damping_ratio = 0.0;
  eqtune_model *m;
  TEST_COND("undamped model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
  evaluation A;
  eqtune_analysis an = eqtune_analysis_default();
  TEST_COND("undamped vehicle: the adaptive scan finishes", evaluate(m, an, 0, NULL, &A));
  printf("undamped body and mounts: %zu evaluations, %zu peaks\n", A.r.evaluations,
         A.r.peak_count);
  TEST_COND("undamped: bounded work (the floor)", A.r.evaluations > 0 && A.r.evaluations < 20000);
  TEST_COND("undamped: peaks found", A.r.peak_count >= 1);
  free(A.peaks);
  eqtune_model_destroy(m);
}

static void print_tally(const char *what, const tally *t) {
  printf("%s: %zu compared, %zu peaks compared (%zu with a fragile peak1/peak2 choice), "
         "evaluations per scan: adaptive %.1f (max %zu), fine grid %.1f; worst |df| %.2e Hz, "
         "|dh| %.2e, |d envelope_max| %.2e, |d prominence| %.2e of envelope_max\n",
         what, t->vehicles, t->peaks_compared, t->fragile,
         t->vehicles ? (double)t->evals_adaptive / (double)t->vehicles : 0.0,
         t->max_evals_adaptive, t->vehicles ? (double)t->evals_grid / (double)t->vehicles : 0.0,
         t->worst_df, t->worst_dh, t->worst_dmax, t->worst_dprom);
  printf("  adaptive prominences below the grid's by at most %.2e of envelope_max\n",
         t->worst_prom_below);
  printf("  genuine peaks (prominence >= %.0e) found by the adaptive scan only: %zu\n",
         MIN_COMPARED_PROMINENCE, t->only_adaptive);
  printf("  peaks of prominence below %.0e envelope_max on the fine grid: %zu; missed by the "
         "adaptive scan %zu, by the 0.01 Hz grid %zu\n",
         MIN_COMPARED_PROMINENCE, t->small_fine, t->small_missed_adaptive,
         t->small_missed_coarse);
}

int main(int argc, char **argv) {
  /* test_envelope_scan [COUNT [SEED]]: more or other generated vehicles (ctest runs the default) */
#ifdef __SANITIZE_ADDRESS__
  /* an AddressSanitizer build (EQTUNE_SANITIZE, unoptimised) runs ~10x slower: a quarter of
   * the vehicles keeps it inside the ctest timeout; the Release build runs them all */
  const int default_count = 60;
#else
  const int default_count = 240;
#endif
  const int count = argc > 1 ? atoi(argv[1]) : default_count;
  const uint64_t seed = argc > 2 ? strtoull(argv[2], NULL, 0) : 0x5ca9e11ab1e5eedULL;
  tally paper = {0}, ref = {0}, gen = {0}, at = {0};
  test_names_and_checks();
  test_paper_budget(&paper);
  test_reference_cases(&ref);
  test_generated(count, seed, &gen, &at);
  test_zero_damping();
  print_tally("paper vehicle (grid 0.001 Hz)", &paper);
  print_tally("reference cases (grid 0.001 Hz)", &ref);
  print_tally("generated vehicles (grid 0.002 Hz)", &gen);
  print_tally("generated, single response point (grid 0.002 Hz)", &at);
  TEST_COND("every generated vehicle compared", gen.vehicles == (size_t)count);
  return test_report();
}
