/* The solver's fast paths against an independent slow evaluation.
 *
 * The oracle builds the attachment system itself, G_ab = G(l_a, l_b) from eqt_green_eval
 * (one Green's-function evaluation per pair, no shared basis), T and C from the formulas of
 * docs/model.md section 2 re-derived here, solves it with LAPACK's zgesv (not the solver's own
 * elimination), and superposes Z(x) = Σ_a F_a G(x, l_a) point by point (eq. (18)). The solver's
 * frf and envelope must agree with it to 1e-12 (relative to the largest |H| at that frequency)
 * on the Table 2 vehicle and generated vehicles (0-10 units, every damping model, coherent and
 * delayed excitation), on the envelope's uniform grids, grids with points at the attachments,
 * shifted grids, non-uniform and shuffled point sets, for all three quantities. The envelope's
 * position must follow the tie rule (values within 1e-12 are ties, the smallest x wins).
 * Finally the AVX2 and generic kernels must give the same bytes. */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/envelope.h"
#include "eqtune/solver.h"
#include "solver/green_internal.h"
#include "solver/solver_internal.h"
#include "test_util.h"
#include "test_vehicles.h"

static const double TWO_PI = 6.283185307179586476925286766559;

/* ---- the oracle ------------------------------------------------------------------------------ */

/* H(x_k) for `quantity` at every point, by direct superposition. Returns 0 on success. */
static int oracle_frf(const eqtune_model *m, double f, eqtune_quantity q, size_t n,
                      const double *x, double complex *h) {
  const double w = TWO_PI * f, w2 = w * w;
  eqtune_green_freq g;
  if (eqt_green_prepare(m, w, &g, NULL) != EQTUNE_OK) return 1;
  const eqtune_vehicle *v = &m->vehicle;
  const size_t A = m->attachment_count;
  const double *l = m->attachment_x_m;
  double complex *M = malloc(A * A * sizeof *M), *Z = malloc(A * sizeof *Z);
  double complex *T = malloc(A * sizeof *T), *C = malloc(A * sizeof *C);
  lapack_int *piv = malloc(A * sizeof *piv);
  /* T, C (docs/model.md section 2, errata 1 and 5) */
  const eqtune_bogies *b = &v->bogies;
  const double complex Ls = b->secondary.stiffness_N_m + I * w * b->secondary.damping_Ns_m;
  const double complex Lp = b->primary.stiffness_N_m + I * w * b->primary.damping_Ns_m;
  const double complex den = Ls + 2.0 * Lp - b->mass_kg * w2;
  for (int i = 0; i < 2; i++) {
    double complex input = 2.0;
    if (!v->excitation.coherent) {
      input = 0.0;
      for (int ws = 0; ws < 2; ws++) input += cexp(-I * w * m->wheelset_delay_s[i][ws]);
    }
    T[i] = Ls * (Ls / den - 1.0);
    C[i] = Ls * (Lp / den) * input;
  }
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    C[2 + j] = 0.0;
    if (e->mount == EQTUNE_MOUNT_RIGID) {
      T[2 + j] = e->mass_kg * w2;
    } else {
      const double k = e->mass_kg * pow(TWO_PI * e->frequency_Hz, 2);
      const double c = 2.0 * e->damping_ratio * sqrt(k * e->mass_kg);
      const double complex Lj = k + I * w * c;
      const double complex Kj = Lj / (Lj - e->mass_kg * w2);
      T[2 + j] = Lj * (Kj - 1.0);
    }
  }
  /* (I − G T) Z = G C */
  for (size_t a = 0; a < A; a++) {
    Z[a] = 0.0;
    for (size_t c = 0; c < A; c++) {
      const double complex gac = eqt_green_eval(&g, l[a], l[c], 0);
      M[a + A * c] = (a == c ? 1.0 : 0.0) - gac * T[c];
      Z[a] += gac * C[c];
    }
  }
  int bad = (int)LAPACKE_zgesv(LAPACK_COL_MAJOR, (lapack_int)A, 1, (lapack_complex_double *)M,
                               (lapack_int)A, piv, (lapack_complex_double *)Z, (lapack_int)A);
  const double complex qf = q == EQTUNE_QUANTITY_DISPLACEMENT ? 1.0
                            : q == EQTUNE_QUANTITY_VELOCITY   ? I * w
                                                              : -w2;
  for (size_t k = 0; k < n && !bad; k++) {
    double complex z = 0.0;
    for (size_t a = 0; a < A; a++) z += (T[a] * Z[a] + C[a]) * eqt_green_eval(&g, x[k], l[a], 0);
    h[k] = qf * z;
  }
  free(M);
  free(Z);
  free(T);
  free(C);
  free(piv);
  return bad;
}

/* The tie rule applied to oracle values: scan by ascending x (ties of x by index). */
static size_t oracle_argmax(size_t n, const double *x, const double complex *h, double *best_out) {
  size_t *ord = malloc(n * sizeof *ord);
  for (size_t i = 0; i < n; i++) ord[i] = i;
  for (size_t i = 1; i < n; i++) /* insertion sort by (x, index) */
    for (size_t j = i; j > 0 && x[ord[j - 1]] > x[ord[j]]; j--) {
      const size_t t = ord[j]; ord[j] = ord[j - 1]; ord[j - 1] = t;
    }
  double best = -1.0;
  size_t bi = 0;
  for (size_t i = 0; i < n; i++) {
    const double v = cabs(h[ord[i]]);
    if (v * v > best * (1.0 + 2e-12)) { best = v * v; bi = ord[i]; }
  }
  free(ord);
  *best_out = sqrt(best);
  return bi;
}

/* ---- point sets ------------------------------------------------------------------------------ */

enum { SET_GRID, SET_GRID_FINE, SET_GRID_ODD, SET_GRID_AND_SOURCES, SET_SHIFTED, SET_RANDOM,
       SET_SHUFFLED, SET_COUNT };
static const char *const set_name[SET_COUNT] = {"grid 0.1 m", "grid 0.05 m", "grid L/97+end",
                                                "grid + attachments", "shifted grid",
                                                "random points", "shuffled grid + duplicates"};

/* Fills x (capacity cap) with point set `kind` on a body of length L; returns the count. */
static size_t point_set(int kind, const eqtune_model *m, uint64_t *rng, double *x, size_t cap) {
  const double L = m->vehicle.body.length_m;
  size_t n = 0;
  switch (kind) {
  case SET_GRID: n = eqtune_response_points(L, 0.1, x); break;
  case SET_GRID_FINE: n = eqtune_response_points(L, 0.05, x); break;
  case SET_GRID_ODD: n = eqtune_response_points(L, L / 97.3, x); break; /* last gap short */
  case SET_GRID_AND_SOURCES:
    n = eqtune_response_points(L, 0.25, x);
    for (size_t a = 0; a < m->attachment_count && n < cap; a++) x[n++] = m->attachment_x_m[a];
    break;
  case SET_SHIFTED: /* x0 != 0 and the last point short of L */
    for (int k = 0; 1.3 + 0.2 * k <= L - 1.1 && n < cap; k++) x[n++] = 1.3 + 0.2 * k;
    break;
  case SET_RANDOM:
    for (int i = 0; i < 40; i++) x[n++] = test_uniform(rng, 0.0, L);
    x[n++] = 0.0;
    x[n++] = L;
    break;
  default: { /* SET_SHUFFLED */
    n = eqtune_response_points(L, 0.5, x);
    for (size_t i = n; i-- > 1;) {
      const size_t j = (size_t)test_uniform(rng, 0.0, (double)i + 0.999);
      const double t = x[i]; x[i] = x[j]; x[j] = t;
    }
    x[n] = x[3]; n++;
    x[n] = x[7]; n++;
  }
  }
  return n;
}

/* ---- the comparisons ------------------------------------------------------------------------- */

static double worst_frf = 0.0, worst_env = 0.0;
static int ambiguous_ties = 0, cases = 0;

/* kind: the point set (SET_*), for the path it must take: the grid kernel with one point per
 * grid index (uniform grids), the grid kernel plus points gathered (grids with extra points),
 * or every point on its own (random points). */
static void compare(const eqtune_model *m, int kind, size_t n, const double *x,
                    const double *freqs, size_t nf, const char *label) {
  eqtune_solver *s;
  if (eqtune_solver_create(m, n, x, &s, NULL) != EQTUNE_OK) {
    TEST_COND("solver", 0);
    return;
  }
  switch (kind) {
  case SET_GRID: case SET_GRID_FINE:
    /* one point per index when the step divides L (Table 2), else the end point is extra */
    TEST_COND("uniform grid: the grid kernel", s->grid_ok);
    if (m->vehicle.body.length_m == 25.0) TEST_COND("grid dividing L: one point per index", s->grid_dense);
    break;
  case SET_SHIFTED:
    TEST_COND("shifted grid: the grid kernel, one point per index", s->grid_ok && s->grid_dense);
    break;
  case SET_GRID_ODD: case SET_GRID_AND_SOURCES: case SET_SHUFFLED:
    TEST_COND("grid with extra points: the grid kernel, points gathered", s->grid_ok && !s->grid_dense);
    break;
  default:
    TEST_COND("random points: no grid", !s->grid_ok);
  }
  double *h = malloc(2 * n * sizeof *h);
  double complex *ho = malloc(n * sizeof *ho);
  for (size_t fi = 0; fi < nf; fi++) {
    for (int q = 0; q < EQTUNE_QUANTITY_COUNT; q++) {
      const double f = freqs[fi];
      if (oracle_frf(m, f, (eqtune_quantity)q, n, x, ho)) { TEST_COND("oracle", 0); continue; }
      double scale = 0.0;
      for (size_t k = 0; k < n; k++) scale = fmax(scale, cabs(ho[k]));
      TEST_COND("frf", eqtune_solver_frf(s, f, (eqtune_quantity)q, h, NULL) == EQTUNE_OK);
      double d = 0.0;
      for (size_t k = 0; k < n; k++) d = fmax(d, cabs(CMPLX(h[2 * k], h[2 * k + 1]) - ho[k]));
      worst_frf = fmax(worst_frf, d / scale);
      CHECK_CLOSE(d / scale, 0.0, 0.0, 1e-12, "frf vs oracle, %s, %g Hz, quantity %d", label, f, q);
      double val, pos, best;
      TEST_COND("envelope", eqtune_solver_envelope(s, f, (eqtune_quantity)q, &val, &pos, NULL) == EQTUNE_OK);
      const size_t bo = oracle_argmax(n, x, ho, &best);
      worst_env = fmax(worst_env, fabs(val - best) / best);
      CHECK_CLOSE(val, best, 1e-12, 0.0, "envelope vs oracle, %s, %g Hz, quantity %d", label, f, q);
      if (pos != x[bo]) {
        /* legitimate only when the rule is ambiguous at this rounding: both values at the edge
         * of the 1e-12 tie band */
        double at_pos = 0.0;
        for (size_t k = 0; k < n; k++)
          if (x[k] == pos) at_pos = fmax(at_pos, cabs(ho[k]));
        const int ambiguous = fabs(at_pos - best) <= 4e-12 * best;
        ambiguous_ties += ambiguous;
        CHECK_CLOSE(pos, x[bo], 0.0, 0.0, "envelope position, %s, %g Hz (ambiguous tie: %d)",
                    label, f, ambiguous);
      }
      cases++;
    }
    /* the body at each attachment is the sweep's response there */
    const size_t A = m->attachment_count;
    double complex *body = malloc(A * sizeof *body);
    double complex *hs = malloc(A * sizeof *hs);
    eqtune_solver *sa;
    eqtune_solver_create(m, A, m->attachment_x_m, &sa, NULL);
    eqtune_solver_attachments(sa, freqs[fi], EQTUNE_QUANTITY_DISPLACEMENT, NULL, NULL, (double *)body, NULL);
    eqtune_solver_frf(sa, freqs[fi], EQTUNE_QUANTITY_DISPLACEMENT, (double *)hs, NULL);
    double sc = 0.0, dd = 0.0;
    for (size_t a = 0; a < A; a++) { sc = fmax(sc, cabs(body[a])); dd = fmax(dd, cabs(body[a] - hs[a])); }
    CHECK_CLOSE(dd / sc, 0.0, 0.0, 1e-12, "attachments = frf at the attachments, %s, %g Hz", label, freqs[fi]);
    eqtune_solver_destroy(sa);
    free(body);
    free(hs);
  }
  free(h);
  free(ho);
  eqtune_solver_destroy(s);
}

static void test_against_oracle(void) {
  const double freqs[] = {0.5, 3.0, 5.37, 7.003, 8.0, 9.81, 12.5, 17.2, 25.0, 30.0, 63.0};
  const size_t nf = sizeof freqs / sizeof *freqs;
  double x[2048];
  uint64_t rng = 0x9e3779b97f4a7c15ULL;
  /* Table 2, rigid and elastic */
  for (int elastic = 0; elastic < 2; elastic++) {
    eqtune_equipment eq[3];
    eqtune_vehicle v = paper_vehicle(eq, elastic);
    eqtune_model *m;
    TEST_COND("model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
    for (int kind = 0; kind < SET_COUNT; kind++) {
      char label[128];
      snprintf(label, sizeof label, "Table 2 %s, %s", elastic ? "elastic" : "rigid", set_name[kind]);
      const size_t n = point_set(kind, m, &rng, x, 2048);
      compare(m, kind, n, x, freqs, nf, label);
    }
    eqtune_model_destroy(m);
  }
  /* 24 generated vehicles: 0..10 units, damping model and excitation cycling */
  for (int i = 0; i < 24; i++) {
    eqtune_equipment eq[10];
    eqtune_vehicle v = random_vehicle(&rng, i, eq, 10);
    eqtune_model *m;
    TEST_COND("random model", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK);
    const int kind = i % SET_COUNT;
    char label[160];
    snprintf(label, sizeof label, "vehicle %d (%zu units, damping %d, %s), %s", i, v.equipment_count,
             (int)v.body.damping_model, v.excitation.coherent ? "coherent" : "delayed", set_name[kind]);
    const size_t n = point_set(kind, m, &rng, x, 2048);
    const double fr[] = {test_uniform(&rng, 0.3, 3.0), test_uniform(&rng, 3.0, 12.0),
                         test_uniform(&rng, 12.0, 30.0), test_uniform(&rng, 30.0, 90.0)};
    compare(m, kind, n, x, fr, 4, label);
    /* and every vehicle on the envelope's own grid */
    if (kind != SET_GRID) compare(m, SET_GRID, point_set(SET_GRID, m, &rng, x, 2048), x, fr, 4, "grid 0.1 m");
    eqtune_model_destroy(m);
  }
  printf("oracle: %d cases, worst frf error %.2e, worst envelope error %.2e (relative), %d ambiguous ties\n",
         cases, worst_frf, worst_env, ambiguous_ties);
}

/* The comparison can fail: a frequency off by 1e-9 relative is detected at 1e-12. */
static void test_oracle_discriminates(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m;
  eqtune_model_create(&v, &m, NULL);
  double x[300];
  const size_t n = eqtune_response_points(25.0, 0.1, x);
  double complex ho[300];
  double h[600];
  eqtune_solver *s;
  eqtune_solver_create(m, n, x, &s, NULL);
  oracle_frf(m, 8.0, EQTUNE_QUANTITY_DISPLACEMENT, n, x, ho);
  eqtune_solver_frf(s, 8.0 * (1.0 + 1e-9), EQTUNE_QUANTITY_DISPLACEMENT, h, NULL);
  double d = 0.0, sc = 0.0;
  for (size_t k = 0; k < n; k++) {
    sc = fmax(sc, cabs(ho[k]));
    d = fmax(d, cabs(CMPLX(h[2 * k], h[2 * k + 1]) - ho[k]));
  }
  TEST_COND("a 1e-9 change of frequency exceeds the 1e-12 tolerance", d / sc > 1e-11);
  eqtune_solver_destroy(s);
  eqtune_model_destroy(m);
}

/* A symmetric vehicle: both ends equal up to rounding; the tie goes to x = 0. */
static void test_tie_rule(void) {
  eqtune_vehicle v = eqtune_vehicle_default(); /* bogies at 3.5 and 21.5 on 25 m, coherent */
  eqtune_model *m;
  eqtune_model_create(&v, &m, NULL);
  double x[300];
  const size_t n = eqtune_response_points(25.0, 0.1, x);
  eqtune_solver *s;
  eqtune_solver_create(m, n, x, &s, NULL);
  int end_ties = 0;
  for (double f = 3.0; f <= 25.0; f += 0.37) {
    double val, pos, h[600];
    eqtune_solver_envelope(s, f, EQTUNE_QUANTITY_DISPLACEMENT, &val, &pos, NULL);
    eqtune_solver_frf(s, f, EQTUNE_QUANTITY_DISPLACEMENT, h, NULL);
    const double h0 = hypot(h[0], h[1]), hL = hypot(h[2 * n - 2], h[2 * n - 1]);
    if (fabs(h0 - hL) <= 1e-13 * h0 && fabs(val - h0) <= 1e-13 * h0) {
      end_ties++;
      CHECK_CLOSE(pos, 0.0, 0.0, 0.0, "symmetric vehicle: the tie at both ends goes to x = 0 (%g Hz)", f);
    }
    /* mirror points are equal: the position is never right of the centre */
    TEST_COND("symmetric vehicle: position in the left half", pos <= 12.5);
  }
  TEST_COND("the symmetric vehicle has ties at its ends", end_ties > 0);
  eqtune_solver_destroy(s);
  eqtune_model_destroy(m);
}

/* The AVX2 and generic kernels give the same bytes (frf and envelope), on every point set. */
static void test_kernels_identical(void) {
  uint64_t rng = 12345;
  double x[2048];
  int compared = 0, have_avx2 = 0;
  for (int i = 0; i < 12; i++) {
    eqtune_equipment eq[10];
    eqtune_vehicle v = i == 0 ? paper_vehicle(eq, 1) : random_vehicle(&rng, i, eq, 10);
    eqtune_model *m;
    eqtune_model_create(&v, &m, NULL);
    const size_t n = point_set(i % SET_COUNT, m, &rng, x, 2048);
    eqtune_solver *sa, *sg;
    eqtune_solver_create(m, n, x, &sa, NULL);
    eqtune_solver_create(m, n, x, &sg, NULL);
    have_avx2 = eqt_solver_set_kernel(sa, EQTUNE_KERNEL_AVX2) == EQTUNE_KERNEL_AVX2;
    TEST_COND("generic kernel selectable", eqt_solver_set_kernel(sg, EQTUNE_KERNEL_GENERIC) == EQTUNE_KERNEL_GENERIC);
    double *ha = malloc(2 * n * sizeof *ha), *hg = malloc(2 * n * sizeof *hg);
    for (double f = 0.7; f < 40.0; f *= 1.13) {
      for (int q = 0; q < EQTUNE_QUANTITY_COUNT; q++) {
        double va, pa, vg, pg;
        eqtune_solver_envelope(sa, f, (eqtune_quantity)q, &va, &pa, NULL);
        eqtune_solver_envelope(sg, f, (eqtune_quantity)q, &vg, &pg, NULL);
        TEST_COND("envelope: same bytes from both kernels", memcmp(&va, &vg, sizeof va) == 0 && pa == pg);
        eqtune_solver_frf(sa, f, (eqtune_quantity)q, ha, NULL);
        eqtune_solver_frf(sg, f, (eqtune_quantity)q, hg, NULL);
        TEST_COND("frf: same bytes from both kernels", memcmp(ha, hg, 2 * n * sizeof *ha) == 0);
        compared++;
      }
    }
    free(ha);
    free(hg);
    eqtune_solver_destroy(sa);
    eqtune_solver_destroy(sg);
    eqtune_model_destroy(m);
  }
  printf("kernels: %d comparisons, AVX2 %s\n", compared,
         have_avx2 ? "available: compared with the generic kernel" : "NOT available on this CPU: generic only");
}

/* The oracle shares eqtune_exp_pair with the solver, so its sin/cos polynomial (|x| <= 0.25)
 * and the pair itself are checked against libm here: within 2 ulps. */
static void test_exp_pair(void) {
  uint64_t rng = 777;
  double worst_s = 0.0, worst_c = 0.0, worst_e = 0.0;
  for (int i = 0; i < 200000; i++) {
    const double x = test_uniform(&rng, -0.25, 0.25) * (i % 7 == 0 ? 1e-6 : 1.0);
    double s, c;
    eqtune_sincos(x, &s, &c);
    if (x != 0.0) worst_s = fmax(worst_s, fabs(s - sin(x)) / fabs(sin(x)));
    worst_c = fmax(worst_c, fabs(c - cos(x)) / fabs(cos(x)));
    const double complex k = CMPLX(test_uniform(&rng, 0.01, 3.0), -test_uniform(&rng, 0.0, 0.4));
    const double d = test_uniform(&rng, 0.0, 25.0);
    double complex e1, e2;
    eqtune_exp_pair(k, d, &e1, &e2);
    worst_e = fmax(worst_e, cabs(e1 - cexp(-k * d)) / cabs(cexp(-k * d)));
    worst_e = fmax(worst_e, cabs(e2 - cexp(-I * k * d)) / cabs(cexp(-I * k * d)));
  }
  printf("sincos polynomial: worst relative error sin %.2e, cos %.2e; exp pair vs cexp %.2e\n",
         worst_s, worst_c, worst_e);
  CHECK_CLOSE(worst_s, 0.0, 0.0, 4.5e-16, "sin polynomial within 2 ulps");
  CHECK_CLOSE(worst_c, 0.0, 0.0, 4.5e-16, "cos polynomial within 2 ulps");
  /* cexp's own argument rounding (|κd| up to 75) dominates: 1e-14 is ~100 ulps */
  CHECK_CLOSE(worst_e, 0.0, 0.0, 1e-14, "exponential pair vs cexp");
}

int main(void) {
  test_exp_pair();
  test_oracle_discriminates();
  test_against_oracle();
  test_tie_rule();
  test_kernels_identical();
  return test_report();
}
