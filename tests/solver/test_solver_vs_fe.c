/* The exact Green's-function solution against the independent finite-element model (fe.c):
 * the paper's Table 2 vehicle and twelve generated vehicles (0-6 units, rigid and elastic
 * mounts, all three damping models, coherent and speed-delayed excitation) agree to 1e-6
 * relative over 0.5-30 Hz, at the ends, the centre, every attachment and a few other points;
 * the FE error falls at its h^4 rate as the mesh is refined; natural frequencies agree; and the
 * undamped frequencies of Table 2 listed in docs/model.md §5 are reproduced. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "eqtune/fe.h"
#include "eqtune/modes.h"
#include "eqtune/solver.h"
#include "test_util.h"
#include "test_vehicles.h"

enum { MAX_POINTS = 24 };

/* response points: ends, centre, attachments, and some others */
static size_t points_of(const eqtune_vehicle *v, double *x) {
  const double L = v->body.length_m;
  size_t n = 0;
  x[n++] = 0.0;
  x[n++] = L;
  x[n++] = 0.5 * L;
  x[n++] = 0.137 * L;
  x[n++] = 0.71 * L;
  x[n++] = v->bogies.positions_m[0];
  x[n++] = v->bogies.positions_m[1];
  for (size_t j = 0; j < v->equipment_count; j++) x[n++] = v->equipment[j].position_m;
  return n;
}

/* max |H_gf − H_fe| / max |H_gf| over the band sample */
static double gf_fe_error(const eqtune_vehicle *v, size_t elements, double *scale_out) {
  double x[MAX_POINTS], hg[2 * MAX_POINTS], hf[2 * MAX_POINTS];
  const size_t n = points_of(v, x);
  eqtune_model *m;
  eqtune_solver *s;
  eqtune_fe *fe;
  eqtune_error err;
  if (eqtune_model_create(v, &m, &err) != EQTUNE_OK) { printf("model: %s\n", err.msg); return INFINITY; }
  eqtune_solver_create(m, n, x, &s, NULL);
  if (eqtune_fe_create(m, elements, n, x, &fe, &err) != EQTUNE_OK) { printf("fe: %s\n", err.msg); return INFINITY; }
  double worst = 0.0, scale = 0.0;
  for (double f = 0.5; f <= 30.0; f += 0.37) {
    eqtune_solver_frf(s, f, EQTUNE_QUANTITY_DISPLACEMENT, hg, NULL);
    if (eqtune_fe_frf(fe, f, n, x, hf, &err) != EQTUNE_OK) { printf("fe_frf: %s\n", err.msg); worst = INFINITY; break; }
    double local_scale = 0.0, local = 0.0;
    for (size_t k = 0; k < n; k++) {
      local_scale = fmax(local_scale, hypot(hg[2 * k], hg[2 * k + 1]));
      local = fmax(local, hypot(hg[2 * k] - hf[2 * k], hg[2 * k + 1] - hf[2 * k + 1]));
    }
    /* relative to the largest response at this frequency */
    worst = fmax(worst, local / local_scale);
    scale = fmax(scale, local_scale);
  }
  if (scale_out) *scale_out = scale;
  eqtune_fe_destroy(fe);
  eqtune_solver_destroy(s);
  eqtune_model_destroy(m);
  return worst;
}

static void test_paper_vehicle(void) {
  eqtune_equipment eq[3];
  for (int elastic = 0; elastic < 2; elastic++) {
    eqtune_vehicle v = paper_vehicle(eq, elastic);
    const double e = gf_fe_error(&v, 100, NULL);
    CHECK_CLOSE(e, 0.0, 0.0, 1e-6, "Table 2 vehicle (%s units): GF vs FE at 100 elements",
                elastic ? "elastic" : "rigid");
    /* convergence: the FE error falls like h^4 (x16 per halving; at least x8 asserted) */
    const double e25 = gf_fe_error(&v, 25, NULL), e50 = gf_fe_error(&v, 50, NULL);
    printf("  Table 2 %s: GF-FE relative error 25 el %.2e, 50 el %.2e, 100 el %.2e\n",
           elastic ? "elastic" : "rigid", e25, e50, e);
    TEST_COND("FE error falls at least 8x from 25 to 50 elements", e50 < e25 / 8.0);
    TEST_COND("FE error falls at least 8x from 50 to 100 elements", e < e50 / 8.0);
  }
}

static void test_generated_vehicles(void) {
  uint64_t rng = 0x9E3779B97F4A7C15ULL;
  eqtune_equipment eq[6];
  for (int i = 0; i < 12; i++) {
    eqtune_vehicle v = random_vehicle(&rng, i, eq, 6);
    const double e = gf_fe_error(&v, 100, NULL);
    CHECK_CLOSE(e, 0.0, 0.0, 1e-6,
                "generated vehicle %d (%zu units, damping %d, %s): GF vs FE", i, v.equipment_count,
                (int)v.body.damping_model, v.excitation.coherent ? "coherent" : "delayed");
  }
}

static void test_modes(void) {
  eqtune_equipment eq[3];
  /* docs/model.md §5: Table 2, wheelsets fixed, to the digits given there */
  const double rigid[] = {0.577, 0.797, 7.003, 7.006, 9.235, 27.68, 49.97};
  const double elastic[] = {0.577, 0.797, 6.998, 7.006, 7.502, 8.005, 8.006, 12.230, 28.61, 56.15};
  for (int el = 0; el < 2; el++) {
    eqtune_vehicle v = paper_vehicle(eq, el);
    eqtune_model *m;
    eqtune_model_create(&v, &m, NULL);
    const double *want = el ? elastic : rigid;
    const size_t nwant = el ? 10 : 7;
    double exact[12], fe[12];
    size_t n_exact = 0, n_fe = 0;
    eqtune_error err;
    TEST_COND("exact modes", eqtune_modes(m, nwant, 0.0, exact, &n_exact, &err) == EQTUNE_OK && n_exact == nwant);
    TEST_COND("FE modes", eqtune_fe_modes(m, 150, nwant, fe, &n_fe, &err) == EQTUNE_OK && n_fe == nwant);
    for (size_t k = 0; k < nwant && k < n_exact && k < n_fe; k++) {
      /* half a unit in the last printed digit */
      const double digits = want[k] < 10 ? 1e-3 : want[k] < 100 ? 1e-2 : 1e-1;
      const double ulp = want[k] >= 10 && (el ? k == 7 : 0) ? 1e-3 : digits;
      /* half a unit in the last printed digit, plus the 1e-5 relative agreement that the
       * reference implementation states for its modes: 27.68 and 28.61 are printed from values
       * that sit on the rounding boundary (we find 27.67497 and 28.60493, FE agreeing to 1e-8) */
      CHECK_CLOSE(exact[k], want[k], 0.0, 0.5 * ulp + 1e-5 * want[k], "ERRATA mode %zu (%s)", k + 1,
                  el ? "elastic" : "rigid");
      CHECK_CLOSE(fe[k], exact[k], 1e-6, 0.0, "FE mode %zu vs exact (%s)", k + 1, el ? "elastic" : "rigid");
    }
    eqtune_model_destroy(m);
  }
  /* generated vehicles: exact roots vs FE eigenvalues */
  uint64_t rng = 12345;
  eqtune_equipment geq[6];
  for (int i = 0; i < 10; i++) {
    eqtune_vehicle v = random_vehicle(&rng, i, geq, 6);
    eqtune_model *m;
    eqtune_model_create(&v, &m, NULL);
    double exact[10], fe[10];
    size_t n_exact = 0, n_fe = 0;
    eqtune_modes(m, 10, 0.0, exact, &n_exact, NULL);
    eqtune_fe_modes(m, 150, 10, fe, &n_fe, NULL);
    TEST_COND("ten modes each", n_exact == 10 && n_fe == 10);
    for (size_t k = 0; k < n_exact && k < n_fe; k++)
      CHECK_CLOSE(fe[k], exact[k], 1e-6, 0.0, "vehicle %d mode %zu: FE vs exact", i, k + 1);
    eqtune_model_destroy(m);
  }
}

/* Units a millimetre apart (closer than the FE mesh accepts): modes still bracket and find
 * the exact roots, next to those of the vehicle with the units merged. */
static void test_modes_close_units(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[0].position_m = 21.5 + 1e-3; /* 1 mm from bogie 1 */
  eqtune_model *m;
  eqtune_model_create(&v, &m, NULL);
  double f[10], g[10];
  size_t n = 0, k = 0;
  eqtune_error err;
  double fe_f[10];
  size_t fe_n = 0;
  TEST_COND("the FE mesh refuses it (so the fallback is what is tested)",
            eqtune_fe_modes(m, 100, 10, fe_f, &fe_n, NULL) == EQTUNE_EINVAL);
  TEST_COND("modes of a vehicle with a unit 1 mm from a bogie",
            eqtune_modes(m, 10, 0.0, f, &n, &err) == EQTUNE_OK && n == 10);
  eqtune_model_destroy(m);
  eq[0].position_m = 21.5;
  eqtune_model_create(&v, &m, NULL);
  eqtune_modes(m, 10, 0.0, g, &k, NULL);
  for (size_t i = 0; i < n && i < k; i++)
    CHECK_CLOSE(f[i], g[i], 1e-3, 0.0, "mode %zu moves little when the unit moves 1 mm", i + 1);
  eqtune_model_destroy(m);
}

int main(void) {
  test_modes_close_units();
  test_paper_vehicle();
  test_generated_vehicles();
  test_modes();
  return test_report();
}
