/* Track spectra (include/eqtune/track.h) against hand-evaluated formulas of interface spec §4,
 * the published TB/T 3352-2014 rms, continuity at the breaks, table interpolation, cut-offs
 * and validation. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "eqtune/track.h"
#include "test_util.h"

#define TWO_PI 6.283185307179586476925286766559

static eqtune_track *make(eqtune_track_spec spec) {
  eqtune_track *t = NULL;
  eqtune_error err;
  if (eqtune_track_create(&spec, &t, &err) != EQTUNE_OK) {
    printf("create failed: %s\n", err.msg);
    return NULL;
  }
  return t;
}

static eqtune_track *make_kind(eqtune_spectrum_kind k) {
  eqtune_track_spec s = eqtune_track_spec_default();
  s.kind = k;
  return make(s);
}

/* ∫ S dn over [a, b] by composite Simpson in log n (the spectra span decades), 20000 panels per
 * piece; breaks are passed as piece edges so that each piece is smooth. */
static double integrate_log(const eqtune_track *t, const double *edges, int pieces) {
  double total = 0.0;
  for (int p = 0; p < pieces; p++) {
    const double la = log(edges[p]), lb = log(edges[p + 1]);
    const int m = 20000;
    const double h = (lb - la) / m;
    double sum = 0.0;
    for (int i = 0; i <= m; i++) {
      const double u = la + i * h, n = exp(u);
      /* the edges themselves are evaluated just inside the piece (one-sided limits) */
      const double nn = i == 0 ? n * (1 + 1e-13) : (i == m ? n * (1 - 1e-13) : n);
      const double g = eqtune_track_psd(t, nn) * nn; /* dn = n du */
      sum += g * (i == 0 || i == m ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    total += sum * h / 3.0;
  }
  return total;
}

static void test_names(void) {
  for (int i = 0; i < EQTUNE_SPECTRUM_COUNT; i++) {
    eqtune_spectrum_kind k;
    const char *name = eqtune_spectrum_name((eqtune_spectrum_kind)i);
    TEST_COND("every spectrum has a name", name != NULL);
    TEST_COND("name -> kind -> name", name && eqtune_spectrum_from_name(name, &k) && (int)k == i);
  }
  eqtune_spectrum_kind k = EQTUNE_SPECTRUM_FRA3;
  TEST_COND("unknown name rejected", !eqtune_spectrum_from_name("german_medium", &k));
  TEST_COND("unknown name leaves kind", k == EQTUNE_SPECTRUM_FRA3);
  TEST_COND("out-of-range kind has no name", eqtune_spectrum_name(EQTUNE_SPECTRUM_COUNT) == NULL);
  TEST_COND("fra4 spelled", strcmp(eqtune_spectrum_name(EQTUNE_SPECTRUM_FRA4), "fra4") == 0);
}

static void test_german(void) {
  eqtune_track *lo = make_kind(EQTUNE_SPECTRUM_GERMAN_LOW);
  eqtune_track *hi = make_kind(EQTUNE_SPECTRUM_GERMAN_HIGH);
  if (!lo || !hi) return;
  /* hand evaluation at n = 0.1 cycle/m: Ω = 0.6283185 rad/m,
   * S_Ω = A Ωc²/((Ω²+Ωr²)(Ω²+Ωc²)) = A·0.67996516/((0.39478418+0.00042436)(0.39478418+0.67996516))
   *     = A·1.6008593 (evaluated independently); S_n = 2π S_Ω */
  const double n = 0.1, om = TWO_PI * n;
  const double want_ratio = 0.8246 * 0.8246 / ((om * om + 0.0206 * 0.0206) * (om * om + 0.8246 * 0.8246));
  CHECK_CLOSE(want_ratio, 1.6008593, 1e-6, 0, "german kernel at 0.1 cycle/m (hand value)");
  CHECK_CLOSE(eqtune_track_psd(lo, n), TWO_PI * 4.032e-7 * 1.6008593, 1e-6, 0, "german_low 0.1");
  CHECK_CLOSE(eqtune_track_psd(hi, n), TWO_PI * 1.080e-6 * 1.6008593, 1e-6, 0, "german_high 0.1");
  /* cut-offs: stated 3–150 m, n in [1/150, 1/3] */
  TEST_COND("german zero below 1/150", eqtune_track_psd(lo, 1.0 / 150.0 * 0.999) == 0.0);
  TEST_COND("german nonzero at 1/150", eqtune_track_psd(lo, 1.0 / 150.0 * 1.001) > 0.0);
  TEST_COND("german nonzero just below 1/3", eqtune_track_psd(lo, 0.3333) > 0.0);
  TEST_COND("german zero above 1/3", eqtune_track_psd(lo, 0.3334) == 0.0);
  TEST_COND("zero at n <= 0", eqtune_track_psd(lo, 0.0) == 0.0 && eqtune_track_psd(lo, -1) == 0.0);
  double sup[2];
  eqtune_track_support_n_per_m(lo, sup);
  CHECK_CLOSE(sup[0], 1.0 / 150.0, 1e-15, 0, "german support lo");
  CHECK_CLOSE(sup[1], 1.0 / 3.0, 1e-15, 0, "german support hi");
  eqtune_track_destroy(lo);
  eqtune_track_destroy(hi);
}

static void test_china(void) {
  eqtune_track *t = make_kind(EQTUNE_SPECTRUM_CHINA_BALLASTLESS);
  if (!t) return;
  /* §4 pieces by hand: S = A n^-k mm², ×1e-6 m² */
  CHECK_CLOSE(eqtune_track_psd(t, 0.01), 1e-6 * 1.0544e-5 * pow(0.01, -3.3891), 1e-12, 0, "piece 1");
  CHECK_CLOSE(eqtune_track_psd(t, 0.03), 1e-6 * 3.5588e-3 * pow(0.03, -1.9271), 1e-12, 0, "piece 2");
  CHECK_CLOSE(eqtune_track_psd(t, 0.1), 1e-6 * 1.9784e-2 * pow(0.1, -1.3643), 1e-12, 0, "piece 3");
  CHECK_CLOSE(eqtune_track_psd(t, 0.3), 1e-6 * 3.9488e-4 * pow(0.3, -3.4516), 1e-12, 0, "piece 4");
  /* the same as a number evaluated independently: 3.9488e-4·0.3^-3.4516 = 0.0251903 mm² */
  CHECK_CLOSE(eqtune_track_psd(t, 0.3), 0.0251903e-6, 2e-6, 0, "piece 4, hand value");
  /* continuity at the breaks: the published coefficients are rounded, so the pieces meet to
   * within 0.4 % (0.0187: 7.584 vs 7.614 mm²/(cycle/m)) */
  const double brk[3] = {0.0187, 0.0474, 0.1533};
  for (int i = 0; i < 3; i++) {
    const double l = eqtune_track_psd(t, brk[i] * (1 - 1e-9)), r = eqtune_track_psd(t, brk[i] * (1 + 1e-9));
    CHECK_CLOSE(r, l, 5e-3, 0, "continuity at break %g", brk[i]);
  }
  /* TB/T 3352-2014 vertical: rms over 0.005–0.5 cycle/m is 1.2203 mm (piecewise exact
   * integral ∫A n^-k = A n^(1-k)/(1-k): 1.22030 mm) */
  const double edges[5] = {0.005, 0.0187, 0.0474, 0.1533, 0.5};
  const double var = integrate_log(t, edges, 4);
  CHECK_CLOSE(sqrt(var) * 1e3, 1.2203, 5e-5, 0, "TB/T 3352 vertical rms (mm)");
  double exact = 0;
  const double a[4] = {1.0544e-5, 3.5588e-3, 1.9784e-2, 3.9488e-4};
  const double k[4] = {3.3891, 1.9271, 1.3643, 3.4516};
  for (int i = 0; i < 4; i++)
    exact += a[i] * (pow(edges[i + 1], 1 - k[i]) - pow(edges[i], 1 - k[i])) / (1 - k[i]);
  CHECK_CLOSE(var * 1e6, exact, 1e-9, 0, "Simpson vs closed-form variance (mm^2)");
  TEST_COND("china zero below 0.005", eqtune_track_psd(t, 0.00499) == 0.0);
  TEST_COND("china zero above 0.5", eqtune_track_psd(t, 0.50001) == 0.0);
  TEST_COND("china nonzero at 0.005 and 0.5",
            eqtune_track_psd(t, 0.005) > 0.0 && eqtune_track_psd(t, 0.5) > 0.0);
  eqtune_track_destroy(t);
}

static void test_fra(void) {
  const double av[6] = {1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339};
  for (int c = 0; c < 6; c++) {
    eqtune_track *t = make_kind((eqtune_spectrum_kind)(EQTUNE_SPECTRUM_FRA1 + c));
    if (!t) continue;
    /* S_Ω = 0.25 A Ωc²/(Ω²(Ω²+Ωc²)) cm²/(rad/m); at n = 0.05: Ω = 0.31415927,
     * Ω² = 0.09869604, Ωc² = 0.67980025: kernel 0.67980025/(0.09869604·0.77849629) = 8.847591;
     * S_n = 2π·1e-4·0.25·A·8.847736 m²/(cycle/m) */
    CHECK_CLOSE(eqtune_track_psd(t, 0.05), TWO_PI * 1e-4 * 0.25 * av[c] * 8.847591, 2e-7, 0,
                "fra%d at 0.05 cycle/m", c + 1);
    /* stated 1.524–304.8 m */
    TEST_COND("fra zero beyond 304.8 m", eqtune_track_psd(t, 1.0 / 305.0) == 0.0);
    TEST_COND("fra nonzero within", eqtune_track_psd(t, 1.0 / 304.0) > 0.0 &&
                                        eqtune_track_psd(t, 1.0 / 1.53) > 0.0);
    TEST_COND("fra zero below 1.524 m", eqtune_track_psd(t, 1.0 / 1.52) == 0.0);
    eqtune_track_destroy(t);
  }
}

/* The per-rad/m → per-cycle/m conversion keeps the variance: ∫ S_n dn over the stated range
 * (Simpson in log n, here) equals ∫ S_Ω dΩ over [2π/λ_max, 2π/λ_min] in closed form:
 *   german: A Ωc²/(Ωc² − Ωr²) [atan(Ω/Ωr)/Ωr − atan(Ω/Ωc)/Ωc]
 *   fra:    0.25 A [−1/Ω − atan(Ω/Ωc)/Ωc]   (Ωc²/(Ω²(Ω²+Ωc²)) = 1/Ω² − 1/(Ω²+Ωc²)), cm² */
static double german_prim(double a, double om) {
  const double oc = 0.8246, orr = 0.0206;
  return a * oc * oc / (oc * oc - orr * orr) * (atan(om / orr) / orr - atan(om / oc) / oc);
}
static double fra_prim_cm2(double a, double om) {
  const double oc = 0.8245;
  return 0.25 * a * (-1.0 / om - atan(om / oc) / oc);
}

static void test_variance(void) {
  eqtune_track *g = make_kind(EQTUNE_SPECTRUM_GERMAN_HIGH);
  eqtune_track *f = make_kind(EQTUNE_SPECTRUM_FRA5);
  if (g) {
    const double e[2] = {1.0 / 150.0, 1.0 / 3.0};
    const double want = german_prim(1.080e-6, TWO_PI * e[1]) - german_prim(1.080e-6, TWO_PI * e[0]);
    CHECK_CLOSE(integrate_log(g, e, 1), want, 1e-10, 0, "german_high variance 3-150 m (m^2)");
    printf("german_high rms over 3-150 m: %.4f mm\n", 1e3 * sqrt(want));
  }
  if (f) {
    const double e[2] = {1.0 / 304.8, 1.0 / 1.524};
    const double want = 1e-4 * (fra_prim_cm2(0.2095, TWO_PI * e[1]) - fra_prim_cm2(0.2095, TWO_PI * e[0]));
    CHECK_CLOSE(integrate_log(f, e, 1), want, 1e-10, 0, "fra5 variance 1.524-304.8 m (m^2)");
    printf("fra5 rms over 1.524-304.8 m: %.4f mm\n", 1e3 * sqrt(want));
  }
  eqtune_track_destroy(g);
  eqtune_track_destroy(f);
}

static void test_table_and_ranges(void) {
  const double n[3] = {0.01, 0.1, 1.0}, s[3] = {1e-4, 1e-6, 1e-9};
  eqtune_track_spec spec = eqtune_track_spec_default();
  spec.kind = EQTUNE_SPECTRUM_TABLE;
  spec.table_count = 3;
  spec.table_n_per_m = n;
  spec.table_psd_m2_per_cycle_m = s;
  eqtune_track *t = make(spec);
  if (t) {
    CHECK_CLOSE(eqtune_track_psd(t, 0.01), 1e-4, 1e-12, 0, "table node 0");
    CHECK_CLOSE(eqtune_track_psd(t, 0.1), 1e-6, 1e-12, 0, "table node 1");
    CHECK_CLOSE(eqtune_track_psd(t, 1.0), 1e-9, 1e-12, 0, "table node 2");
    /* log-log: the geometric midpoint gets the geometric mean */
    CHECK_CLOSE(eqtune_track_psd(t, sqrt(0.01 * 0.1)), 1e-5, 1e-12, 0, "table log-log midpoint");
    CHECK_CLOSE(eqtune_track_psd(t, 0.5), 1e-6 * pow(0.5 / 0.1, -3.0), 1e-12, 0, "table slope -3");
    TEST_COND("table zero outside", eqtune_track_psd(t, 0.0099) == 0.0 && eqtune_track_psd(t, 1.01) == 0.0);
    /* breaks strictly inside the support: the middle node only (the ends are the support's) */
    double b[4] = {0};
    TEST_COND("table: one break inside", eqtune_track_breaks_n_per_m(t, 4, b) == 1);
    CHECK_CLOSE(b[0], 0.1, 1e-14, 0, "table break at its middle node");
    eqtune_track_destroy(t);
  }
  /* a custom wavelength range cuts the table further: 2–50 m → n in [0.02, 0.5] */
  spec.wavelength_m[0] = 2.0;
  spec.wavelength_m[1] = 50.0;
  t = make(spec);
  if (t) {
    TEST_COND("cut table: the node 0.1 is still a break", eqtune_track_breaks_n_per_m(t, 0, NULL) == 1);
    TEST_COND("wavelength cut below", eqtune_track_psd(t, 0.0199) == 0.0 && eqtune_track_psd(t, 0.0201) > 0);
    TEST_COND("wavelength cut above", eqtune_track_psd(t, 0.501) == 0.0 && eqtune_track_psd(t, 0.499) > 0);
    eqtune_track_destroy(t);
  }
  /* a custom range wider than the stated one extends a formula spectrum */
  eqtune_track_spec g = eqtune_track_spec_default();
  g.wavelength_m[0] = 1.0;
  g.wavelength_m[1] = 300.0;
  t = make(g);
  if (t) {
    TEST_COND("german: no breaks", eqtune_track_breaks_n_per_m(t, 0, NULL) == 0);
    TEST_COND("extended german range", eqtune_track_psd(t, 0.9) > 0 && eqtune_track_psd(t, 1.0 / 290) > 0);
    eqtune_track_destroy(t);
  }
  /* china_ballastless: its three breaks where each piece meets the next (the value jumps
   * there: the upper piece differs from the lower one's limit), and only those inside a
   * narrower range (10–40 m: n in [0.025, 0.1] holds 0.0474 alone) */
  eqtune_track_spec c = eqtune_track_spec_default();
  c.kind = EQTUNE_SPECTRUM_CHINA_BALLASTLESS;
  t = make(c);
  if (t) {
    double b[3] = {0};
    TEST_COND("china: three breaks", eqtune_track_breaks_n_per_m(t, 3, b) == 3);
    TEST_COND("china: the breaks", b[0] == 0.0187 && b[1] == 0.0474 && b[2] == 0.1533);
    for (int i = 0; i < 3; i++)
      TEST_COND("china: the spectrum jumps at each break",
                eqtune_track_psd(t, b[i]) != eqtune_track_psd(t, b[i] * (1 - 1e-12)));
    eqtune_track_destroy(t);
  }
  c.wavelength_m[0] = 10.0;
  c.wavelength_m[1] = 40.0;
  t = make(c);
  if (t) {
    double b[3] = {0};
    TEST_COND("china 10-40 m: one break", eqtune_track_breaks_n_per_m(t, 3, b) == 1 && b[0] == 0.0474);
    eqtune_track_destroy(t);
  }
}

static void expect_issue(eqtune_track_spec spec, const char *key, const char *what) {
  eqtune_issue is;
  memset(&is, 0, sizeof is);
  const int ok = eqtune_track_check(&spec, &is);
  TEST_COND(what, !ok && strcmp(is.key, key) == 0 && is.found[0] && is.expected[0]);
  if (ok || strcmp(is.key, key) != 0) printf("  %s: key %s found %s\n", what, is.key, is.found);
  eqtune_track *t = NULL;
  eqtune_error err;
  TEST_COND("create refuses it", eqtune_track_create(&spec, &t, &err) == EQTUNE_EINVAL && !t &&
                                     strstr(err.msg, key) == err.msg);
}

static void test_validation(void) {
  const double n[3] = {0.01, 0.1, 1.0}, s[3] = {1e-4, 1e-6, 1e-9};
  const double n_desc[3] = {0.01, 0.1, 0.05}, n_neg[3] = {-0.01, 0.1, 1.0},
               s_zero[3] = {1e-4, 0.0, 1e-9};
  eqtune_track_spec spec = eqtune_track_spec_default();
  spec.kind = (eqtune_spectrum_kind)42;
  expect_issue(spec, "track.spectrum", "unknown kind");
  spec = eqtune_track_spec_default();
  spec.wavelength_m[0] = 150.0;
  spec.wavelength_m[1] = 3.0;
  expect_issue(spec, "track.wavelength_m", "inverted wavelength range");
  spec.wavelength_m[0] = -1.0;
  spec.wavelength_m[1] = 3.0;
  expect_issue(spec, "track.wavelength_m", "negative wavelength");
  spec = eqtune_track_spec_default();
  spec.kind = EQTUNE_SPECTRUM_TABLE;
  expect_issue(spec, "track.table_n_per_m", "table without entries");
  spec.table_count = 3;
  spec.table_n_per_m = n_desc;
  spec.table_psd_m2_per_cycle_m = s;
  expect_issue(spec, "track.table_n_per_m", "non-ascending table");
  spec.table_n_per_m = n_neg;
  expect_issue(spec, "track.table_n_per_m", "non-positive n");
  spec.table_n_per_m = n;
  spec.table_psd_m2_per_cycle_m = s_zero;
  expect_issue(spec, "track.table_psd_m2_per_cycle_m", "non-positive PSD");
  spec.table_psd_m2_per_cycle_m = s;
  TEST_COND("good table accepted", eqtune_track_check(&spec, NULL));
  double w[2];
  TEST_COND("stated range of german", eqtune_spectrum_stated_wavelength_m(EQTUNE_SPECTRUM_GERMAN_HIGH, w) &&
                                          w[0] == 3.0 && w[1] == 150.0);
  TEST_COND("table has no stated range", !eqtune_spectrum_stated_wavelength_m(EQTUNE_SPECTRUM_TABLE, w));
  eqtune_track_destroy(NULL);
}

int main(void) {
  test_names();
  test_german();
  test_china();
  test_fra();
  test_variance();
  test_table_and_ranges();
  test_validation();
  return test_report();
}
