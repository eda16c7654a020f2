/* The exact solver: Green's-function properties, the paper's closed form as an independent
 * evaluation, limits (rigid mount, no unit, low frequency), and consistency of the sweep. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>

#include "eqtune/envelope.h"
#include "eqtune/solver.h"
#include "solver/green_internal.h"
#include "test_util.h"
#include "test_vehicles.h"

static const double TWO_PI = 6.283185307179586;

static double complex green(const eqtune_green_freq *g, double x, double xi, int n) {
  return eqt_green_eval(g, x, xi, n);
}

static void test_green_properties(void) {
  eqtune_equipment eq[3];
  for (int dm = 0; dm < 3; dm++) {
    eqtune_vehicle v = paper_vehicle(eq, 1);
    v.body.damping_model = (eqtune_damping_model)dm;
    v.body.damping_value = dm == EQTUNE_DAMPING_KELVIN_VOIGT ? 1.2e6 : 0.015;
    v.body.damping_reference_Hz = 9.2;
    eqtune_model *m;
    TEST_COND("model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
    const double freqs[] = {0.1, 0.7, 3.0, 9.3, 25.0, 60.0, 100.0};
    const double xs[] = {0.0, 0.05, 3.5, 9.99, 12.5, 21.5, 24.9, 25.0};
    for (size_t fi = 0; fi < sizeof freqs / sizeof *freqs; fi++) {
      eqtune_green_freq g;
      TEST_COND("prepare", eqt_green_prepare(m, TWO_PI * freqs[fi], &g, NULL) == EQTUNE_OK);
      const double complex k = g.kappa;
      double scale = 0.0; /* |G| scale for this frequency */
      for (size_t a = 0; a < 8; a++)
        for (size_t b = 0; b < 8; b++) scale = fmax(scale, cabs(green(&g, xs[a], xs[b], 0)));
      for (size_t a = 0; a < 8; a++) {
        for (size_t b = 0; b < 8; b++) {
          const double complex gab = green(&g, xs[a], xs[b], 0), gba = green(&g, xs[b], xs[a], 0);
          CHECK_CLOSE(cabs(gab - gba), 0.0, 0.0, 1e-12 * scale,
                      "symmetry G(%g,%g) at %g Hz, damping %d", xs[a], xs[b], freqs[fi], dm);
          /* the paper's eq. (32) (errata 2-3) agrees wherever cosh(kL) is moderate */
          if (creal(k) * 25.0 < 8.0) {
            const double complex gp = eqt_green_paper_form(&g, xs[a], xs[b]);
            CHECK_CLOSE(cabs(gab - gp), 0.0, 0.0, 1e-9 * scale,
                        "paper form eq. (32) at x=%g xi=%g %g Hz damping %d", xs[a], xs[b], freqs[fi], dm);
          }
        }
        /* free ends: G'' = G''' = 0 at x = 0 and x = L, relative to the size of the terms */
        const double xi = xs[a];
        const double s2 = scale * cabs(k * k), s3 = scale * cabs(k * k * k);
        CHECK_CLOSE(cabs(green(&g, 0.0, xi, 2)), 0.0, 0.0, 1e-10 * s2, "G''(0) xi=%g f=%g", xi, freqs[fi]);
        if (xi > 0.0)
          CHECK_CLOSE(cabs(green(&g, 0.0, xi, 3)), 0.0, 0.0, 1e-10 * s3, "G'''(0) xi=%g f=%g", xi, freqs[fi]);
        else /* a unit force at the free end itself: D G'''(0+) = 1 */
          CHECK_CLOSE(cabs(green(&g, 0.0, 0.0, 3) * g.D - 1.0), 0.0, 0.0, 1e-10, "end force f=%g", freqs[fi]);
        CHECK_CLOSE(cabs(green(&g, 25.0, xi, 2)), 0.0, 0.0, 1e-10 * s2, "G''(L) xi=%g f=%g", xi, freqs[fi]);
        CHECK_CLOSE(cabs(green(&g, 25.0, xi, 3)), 0.0, 0.0, 1e-10 * s3, "G'''(L) xi=%g f=%g", xi, freqs[fi]);
        /* the jump of G''' at xi is 1/D (a unit force); G, G', G'' are continuous */
        if (xi > 0.0 && xi < 25.0) {
          const double d = 1e-7;
          const double complex jump = green(&g, xi + d, xi, 3) - green(&g, xi - d, xi, 3);
          CHECK_CLOSE(cabs(jump * g.D - 1.0), 0.0, 0.0, 1e-5, "jump of G''' at %g, %g Hz", xi, freqs[fi]);
          for (int n = 0; n < 3; n++)
            CHECK_CLOSE(cabs(green(&g, xi + d, xi, n) - green(&g, xi - d, xi, n)), 0.0, 0.0,
                        1e-5 * scale * pow(cabs(k), n), "continuity of G^(%d) at %g", n, xi);
        }
      }
      /* the differential equation away from xi: G'''' = kappa^4 G, checked by a difference of
       * G''' (the 4th derivative is not exposed) */
      const double h = 1e-4, x0 = 7.3, xi = 15.0;
      const double complex g4 = (green(&g, x0 + h, xi, 3) - green(&g, x0 - h, xi, 3)) / (2 * h);
      const double complex k4 = k * k * k * k;
      CHECK_CLOSE(cabs(g4 - k4 * green(&g, x0, xi, 0)), 0.0, 0.0,
                  1e-5 * cabs(k4) * scale, "G'''' = kappa^4 G at %g Hz", freqs[fi]);
    }
    eqtune_model_destroy(m);
  }
}

static void test_phi_series(void) {
  /* the series branch (|z| < 2) and the closed form agree at the switch-over */
  const double complex zs[] = {1.99, 1.99 * cexp(-0.3 * I), 2.01, 2.01 * cexp(-0.3 * I)};
  for (int k = 1; k <= 4; k++) {
    for (int i = 0; i < 4; i++) {
      const double complex z = zs[i];
      double complex direct;
      switch (k) {
      case 1: direct = 0.5 * (ccosh(z) + ccos(z)); break;
      case 2: direct = 0.5 * (csinh(z) + csin(z)); break;
      case 3: direct = 0.5 * (ccosh(z) - ccos(z)); break;
      default: direct = 0.5 * (csinh(z) - csin(z)); break;
      }
      CHECK_CLOSE(cabs(eqt_phi(k, z) - direct), 0.0, 0.0, 1e-14 * cabs(direct), "phi%d(%g%+gi)", k,
                  creal(z), cimag(z));
    }
    /* and the series keeps relative accuracy where the closed form cannot: phi4(z) ~ z^3/6 */
    const double complex z = 1e-6 * cexp(-0.1 * I);
    const double complex lead = cpow(z, k - 1) / (k == 1 ? 1 : k == 2 ? 1 : k == 3 ? 2 : 6);
    CHECK_CLOSE(cabs(eqt_phi(k, z) / lead - 1.0), 0.0, 0.0, 1e-12, "phi%d small argument", k);
  }
}

static double max_abs_diff(size_t n, const double *a, const double *b) {
  double d = 0.0;
  for (size_t i = 0; i < n; i++) d = fmax(d, hypot(a[2 * i] - b[2 * i], a[2 * i + 1] - b[2 * i + 1]));
  return d;
}

static double max_abs(size_t n, const double *a) {
  double d = 0.0;
  for (size_t i = 0; i < n; i++) d = fmax(d, hypot(a[2 * i], a[2 * i + 1]));
  return d;
}

static void frf_at(const eqtune_vehicle *v, size_t n, const double *x, double f, double *h) {
  eqtune_model *m;
  eqtune_solver *s;
  eqtune_model_create(v, &m, NULL);
  eqtune_solver_create(m, n, x, &s, NULL);
  eqtune_solver_frf(s, f, EQTUNE_QUANTITY_DISPLACEMENT, h, NULL);
  eqtune_solver_destroy(s);
  eqtune_model_destroy(m);
}

static void test_limits(void) {
  eqtune_equipment eq[3], eq_stiff[3];
  const double x[] = {0.0, 2.0, 10.0, 12.5, 15.0, 18.3, 25.0};
  const size_t nx = sizeof x / sizeof *x;
  double hr[14], he[14];
  /* rigid limit: an elastic mount tuned far above the band acts as a rigid one; the difference
   * falls like (f/f_eq)^2 */
  eqtune_vehicle rigid = paper_vehicle(eq, 0), stiff = paper_vehicle(eq_stiff, 1);
  double prev = INFINITY;
  for (int p = 0; p < 3; p++) {
    const double f_eq = 1e3 * pow(10.0, p);
    for (int i = 0; i < 3; i++) eq_stiff[i].frequency_Hz = f_eq;
    double worst = 0.0;
    for (double f = 3.0; f <= 25.0; f += 2.75) {
      frf_at(&rigid, nx, x, f, hr);
      frf_at(&stiff, nx, x, f, he);
      worst = fmax(worst, max_abs_diff(nx, hr, he) / max_abs(nx, hr));
    }
    TEST_COND("elastic mount approaches the rigid one as its frequency grows", worst < prev / 50.0);
    prev = worst;
    if (p == 2) CHECK_CLOSE(worst, 0.0, 0.0, 1e-6, "rigid limit at %g Hz mounts", f_eq);
  }
  /* no unit at all equals units of negligible mass */
  eqtune_vehicle bare = eqtune_vehicle_default(), light = paper_vehicle(eq, 1);
  for (int i = 0; i < 3; i++) eq[i].mass_kg = 1e-9;
  for (double f = 0.5; f <= 30.0; f += 3.7) {
    frf_at(&bare, nx, x, f, hr);
    frf_at(&light, nx, x, f, he);
    CHECK_CLOSE(max_abs_diff(nx, hr, he), 0.0, 0.0, 1e-9 * max_abs(nx, hr),
                "zero-unit vehicle = negligible units at %g Hz", f);
    /* the bare paper vehicle is symmetric about the centre under in-phase excitation */
    CHECK_CLOSE(hypot(hr[0] - hr[12], hr[1] - hr[13]), 0.0, 0.0, 1e-10 * max_abs(nx, hr),
                "symmetric response at %g Hz", f);
  }
  /* far below the suspension modes the body follows the track: H -> 1 */
  frf_at(&bare, nx, x, 0.01, hr);
  for (size_t k = 0; k < nx; k++)
    CHECK_CLOSE(hypot(hr[2 * k] - 1.0, hr[2 * k + 1]), 0.0, 0.0, 2e-3, "quasi-static H(%g) = 1", x[k]);
}

static void test_sweep_consistency(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  v.excitation.coherent = 0;
  v.excitation.speed_kmh = 250.0;
  eqtune_model *m;
  eqtune_model_create(&v, &m, NULL);
  /* the same points in two orders, including the attachments and both ends */
  const double xa[] = {0.0, 3.5, 10.0, 11.0, 12.5, 15.0, 21.5, 25.0, 6.123};
  const double xb[] = {25.0, 6.123, 21.5, 15.0, 0.0, 12.5, 11.0, 10.0, 3.5};
  const size_t n = 9;
  eqtune_solver *sa, *sb;
  eqtune_solver_create(m, n, xa, &sa, NULL);
  eqtune_solver_create(m, n, xb, &sb, NULL);
  double ha[18], hb[18], body[10];
  for (double f = 3.0; f <= 25.0; f += 1.9) {
    eqtune_solver_frf(sa, f, EQTUNE_QUANTITY_DISPLACEMENT, ha, NULL);
    eqtune_solver_frf(sb, f, EQTUNE_QUANTITY_DISPLACEMENT, hb, NULL);
    const double scale = max_abs(n, ha);
    for (size_t i = 0; i < n; i++)
      for (size_t j = 0; j < n; j++)
        if (xa[i] == xb[j])
          CHECK_CLOSE(hypot(ha[2 * i] - hb[2 * j], ha[2 * i + 1] - hb[2 * j + 1]), 0.0, 0.0,
                      1e-13 * scale, "point order does not matter (x=%g, %g Hz)", xa[i], f);
    /* the response at an attachment is the body displacement of the attachment system */
    eqtune_solver_attachments(sa, f, EQTUNE_QUANTITY_DISPLACEMENT, NULL, NULL, body, NULL);
    const double xatt[5] = {21.5, 3.5, 15.0, 12.5, 10.0};
    const size_t idx[5] = {6, 1, 5, 4, 2};
    for (int a = 0; a < 5; a++)
      CHECK_CLOSE(hypot(body[2 * a] - ha[2 * idx[a]], body[2 * a + 1] - ha[2 * idx[a] + 1]), 0.0, 0.0,
                  1e-12 * scale, "sweep at attachment %g m equals the attachment solution", xatt[a]);
    /* velocity and acceleration are i w H and -w^2 H */
    double hv[18], hacc[18];
    eqtune_solver_frf(sa, f, EQTUNE_QUANTITY_VELOCITY, hv, NULL);
    eqtune_solver_frf(sa, f, EQTUNE_QUANTITY_ACCELERATION, hacc, NULL);
    const double w = TWO_PI * f;
    CHECK_CLOSE(hv[0], -w * ha[1], 1e-14, 1e-300, "velocity re at %g Hz", f);
    CHECK_CLOSE(hacc[2], -w * w * ha[2], 1e-14, 1e-300, "acceleration at %g Hz", f);
    /* the envelope is the largest |H| and sits where it is largest */
    double env, pos;
    eqtune_solver_envelope(sa, f, EQTUNE_QUANTITY_DISPLACEMENT, &env, &pos, NULL);
    CHECK_CLOSE(env, max_abs(n, ha), 1e-13, 0.0, "envelope at %g Hz", f);
  }
  eqtune_solver_destroy(sa);
  eqtune_solver_destroy(sb);
  /* bad input */
  eqtune_solver *s = NULL;
  const double off[] = {26.0};
  eqtune_error err;
  TEST_COND("a point off the body is refused", eqtune_solver_create(m, 1, off, &s, &err) == EQTUNE_EINVAL && !s);
  eqtune_solver_create(m, 1, xa, &s, NULL);
  double h[2];
  TEST_COND("zero frequency is refused", eqtune_solver_frf(s, 0.0, EQTUNE_QUANTITY_DISPLACEMENT, h, &err) == EQTUNE_EINVAL);
  TEST_COND("NaN frequency is refused", eqtune_solver_frf(s, NAN, EQTUNE_QUANTITY_DISPLACEMENT, h, &err) == EQTUNE_EINVAL);
  eqtune_solver_destroy(s);
  eqtune_model_destroy(m);
}

static void test_grids(void) {
  TEST_COND("251 response points on 25 m at 0.1 m", eqtune_response_points(25.0, 0.1, NULL) == 251);
  TEST_COND("both ends when the step does not divide L", eqtune_response_points(25.05, 0.1, NULL) == 252);
  double x[300];
  eqtune_response_points(25.05, 0.1, x);
  TEST_COND("last point is L", x[251] == 25.05 && x[0] == 0.0);
  const double band[2] = {3.0, 25.0};
  TEST_COND("2201 frequencies on 3-25 Hz at 0.01 Hz", eqtune_band_grid(band, 0.01, NULL) == 2201);
  double f[2201];
  eqtune_band_grid(band, 0.01, f);
  TEST_COND("band grid ends on the band", f[0] == 3.0 && f[2200] == 25.0);
}

static void test_peak_refinement(void) {
  /* each refined peak is the maximum of a fine brute-force scan around it, to 1e-4 Hz */
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m;
  eqtune_model_create(&v, &m, NULL);
  eqtune_analysis an = eqtune_analysis_default();
  eqtune_envelope_ws *ws;
  TEST_COND("workspace", eqtune_envelope_ws_create(m, &an, &ws, NULL) == EQTUNE_OK);
  eqtune_envelope_summary r;
  const eqtune_peak *pk;
  TEST_COND("objective", eqtune_envelope_summarize(ws, &r, &pk, NULL) == EQTUNE_OK);
  TEST_COND("the paper vehicle has its two split bending peaks", r.has_peak1 && r.has_peak2 &&
            r.peak1.frequency_Hz < 8.0 && r.peak2.frequency_Hz > 8.0 && r.peak2.frequency_Hz < 14.0);
  for (size_t p = 0; p < r.peak_count; p++) {
    double best = -1, bf = 0;
    for (double f = pk[p].frequency_Hz - 0.012; f <= pk[p].frequency_Hz + 0.012; f += 2e-5) {
      double val, pos;
      eqtune_envelope_at(ws, 1, &f, &val, &pos, NULL);
      if (val > best) { best = val; bf = f; }
    }
    CHECK_CLOSE(pk[p].frequency_Hz, bf, 0.0, 1e-4, "peak %zu frequency vs fine scan", p);
    TEST_COND("refined peak is not below the fine scan", pk[p].value >= best * (1 - 1e-12));
  }
  TEST_COND("envelope_max is the highest peak", r.envelope_max >= r.peak1.value && r.envelope_max >= r.peak2.value);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
}

int main(void) {
  test_green_properties();
  test_phi_series();
  test_limits();
  test_sweep_consistency();
  test_grids();
  test_peak_refinement();
  return test_report();
}
