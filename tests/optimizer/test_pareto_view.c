/* The front for people (optimizer.h, "a front for people"): the knee against its closed form,
 * the even spread against a brute-force nearest-point search, and the peak-identity flags on
 * fronts built by hand. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/optimizer.h"
#include "test_util.h"
#include "test_vehicles.h"

/* knee of y = (1 - x)^2 on x in [0, 1]: both objectives span [0, 1], so the Chebyshev distance
 * to the ideal (0, 0) is max(x, (1 - x)^2), smallest where x = (1 - x)^2: x = (3 - sqrt 5) / 2 */
static void test_knee(void) {
  enum { N = 1001 };
  double *f = malloc(2 * N * sizeof *f);
  int *use = malloc(N * sizeof *use);
  for (int i = 0; i < N; i++) {
    const double x = i / (double)(N - 1);
    f[2 * i] = x;
    f[2 * i + 1] = (1 - x) * (1 - x);
    use[i] = 1;
  }
  const double want = 0.5 * (3 - sqrt(5.0));
  const size_t k = eqtune_pareto_knee(N, f, NULL);
  TEST_COND("knee found", k < N);
  CHECK_CLOSE(f[2 * k], want, 0, 0.5 / (N - 1), "knee of (1-x)^2 at x = (3 - sqrt 5)/2");
  /* the knee left out: a neighbour is the knee of what is left */
  use[k] = 0;
  const size_t k2 = eqtune_pareto_knee(N, f, use);
  TEST_COND("knee of the used points: a neighbour of the one left out", k2 == k - 1 || k2 == k + 1);
  /* scaled objectives give the same knee (normalised by their range) */
  for (int i = 0; i < N; i++) f[2 * i + 1] = 1e3 * f[2 * i + 1] + 7;
  TEST_COND("knee independent of the objectives' scale", eqtune_pareto_knee(N, f, NULL) == k);
  for (int i = 0; i < N; i++) use[i] = 0;
  TEST_COND("no used point: no knee", eqtune_pareto_knee(N, f, use) == (size_t)-1);
  use[17] = 1;
  TEST_COND("one used point is the knee", eqtune_pareto_knee(N, f, use) == 17);
  free(f);
  free(use);
}

/* Brute force: the point nearest (in normalised arc length) each of m equally spaced arc
 * lengths, by scanning every point for every division point. */
static void spread_brute(size_t count, const double *f, size_t m, int *shown) {
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (size_t i = 0; i < count; i++)
    for (int k = 0; k < 2; k++) lo[k] = fmin(lo[k], f[2 * i + k]), hi[k] = fmax(hi[k], f[2 * i + k]);
  double *s = malloc(count * sizeof *s);
  s[0] = 0;
  for (size_t i = 1; i < count; i++)
    s[i] = s[i - 1] + hypot((f[2 * i] - f[2 * i - 2]) / (hi[0] - lo[0]),
                            (f[2 * i + 1] - f[2 * i - 1]) / (hi[1] - lo[1]));
  memset(shown, 0, count * sizeof *shown);
  for (size_t j = 0; j < m; j++) {
    const double t = s[count - 1] * (double)j / (double)(m - 1);
    size_t best = 0;
    for (size_t i = 1; i < count; i++)
      if (fabs(s[i] - t) < fabs(s[best] - t)) best = i;
    shown[best] = 1;
  }
  free(s);
}

static void test_spread(void) {
  enum { N = 2000, M = 20 };
  double *f = malloc(2 * N * sizeof *f);
  int *shown = malloc(N * sizeof *shown), *brute = malloc(N * sizeof *brute);
  /* a front crowded at one end: x = u^3 on the quarter circle y = sqrt(1 - x^2) reversed */
  for (int i = 0; i < N; i++) {
    const double u = i / (double)(N - 1), x = u * u * u;
    f[2 * i] = x;
    f[2 * i + 1] = sqrt(1 - x * x);
  }
  const size_t got = eqtune_pareto_spread(N, f, NULL, M, shown);
  spread_brute(N, f, M, brute);
  size_t same = 0, nb = 0;
  for (int i = 0; i < N; i++) same += shown[i] == brute[i], nb += (size_t)brute[i];
  TEST_COND("spread: the points nearest the equally spaced arc lengths (brute force)", same == N);
  TEST_COND("spread: as many as the brute force, at most M", got == nb && got <= M);
  TEST_COND("spread: both ends shown", shown[0] && shown[N - 1]);
  /* the points shown are evenly spaced along the crowded front: no gap beyond 1.2 x ideal */
  double prev_s = 0, s = 0, worst = 0;
  for (int i = 1; i < N; i++) {
    s += hypot(f[2 * i] - f[2 * i - 2], f[2 * i + 1] - f[2 * i - 1]); /* ranges are 1 */
    if (shown[i]) worst = fmax(worst, s - prev_s), prev_s = shown[i] ? s : prev_s;
  }
  TEST_COND("spread: even along the arc (largest gap within 1.2 x total / (M - 1))",
            worst <= 1.2 * s / (M - 1));
  /* points left out are never shown; few used points are all shown */
  int *use = calloc(N, sizeof *use);
  for (int i = 0; i < N; i += 150) use[i] = 1; /* 14 points */
  const size_t few = eqtune_pareto_spread(N, f, use, M, shown);
  int ok = few == 14;
  for (int i = 0; i < N; i++) ok &= shown[i] == use[i];
  TEST_COND("spread: at most M used points are all shown, nothing else", ok);
  for (int i = 0; i < N; i++) use[i] = i % 3 == 0;
  eqtune_pareto_spread(N, f, use, M, shown);
  ok = 1;
  for (int i = 0; i < N; i++) ok &= !shown[i] || use[i];
  TEST_COND("spread: only used points shown", ok);
  TEST_COND("spread: max_shown 0 shows nothing", eqtune_pareto_spread(N, f, NULL, 0, shown) == 0);
  free(use);
  free(f);
  free(shown);
  free(brute);
}

/* A front by hand over one variable (eq1's position, range 10 m): peak1 and peak2 given. */
static void test_peak_jumps(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_variable_spec var = {"eq1.position_m", 10.0, 20.0};
  eqtune_design *d = NULL;
  eqtune_error err;
  TEST_COND("design", eqtune_design_create(&v, 1, &var, &d, &err) == EQTUNE_OK);
  if (!d) return;
  enum { N = 6 };
  double x[N] = {10, 11, 12, 12.001, 13, 14};
  /* peak1 follows the design smoothly (0.2 Hz per m) except between 12 and 12.001, where it is
   * another peak (1.5 Hz away); point 5 has no peak2 */
  double p1[N] = {7.0, 7.2, 7.4, 5.9, 6.1, 6.3};
  eqtune_pareto_point pts[N];
  memset(pts, 0, sizeof pts);
  for (int i = 0; i < N; i++) {
    pts[i].x = &x[i];
    pts[i].result.has_peak1 = 1;
    pts[i].result.peak1.frequency_Hz = p1[i];
    pts[i].result.has_peak2 = i != 5;
    pts[i].result.peak2.frequency_Hz = 12.0 + 0.5 * (x[i] - 10.0); /* 0.5 Hz per m: smooth */
  }
  eqtune_pareto_front fr;
  memset(&fr, 0, sizeof fr);
  fr.count = N;
  fr.points = pts;
  unsigned j[N];
  eqtune_pareto_peak_jumps(&fr, d, 22.0, 3u, j);
  TEST_COND("smooth neighbours are not flagged", j[0] == 0 && j[1] == 0);
  TEST_COND("peak1 of 12 m and 12.001 m is not the same peak: both flagged",
            j[2] == 1u && (j[3] & 1u));
  TEST_COND("peak1 then smooth again", !(j[4] & 1u) && !(j[5] & 1u));
  TEST_COND("peak2 lost at the last point: the last pair flagged for peak2",
            (j[4] & 2u) && (j[5] & 2u) && !(j[3] & 2u));
  eqtune_pareto_peak_jumps(&fr, d, 22.0, 2u, j);
  TEST_COND("only the peaks asked for are looked at", j[2] == 0 && j[3] == 0 && j[5] == 2u);
  /* a big move of the design may move a peak a lot: 1.5 Hz over 1 m (10 % of the range) is within
   * 0.1 + 22 * 0.1 Hz */
  x[3] = 13.0, x[4] = 14, x[5] = 15;
  eqtune_pareto_peak_jumps(&fr, d, 22.0, 1u, j);
  TEST_COND("a large design step explains a large peak move", j[2] == 0 && j[3] == 0);
  eqtune_design_destroy(d);
}

int main(void) {
  test_knee();
  test_spread();
  test_peak_jumps();
  return test_report();
}
