/* The finite-element model (src/fe): analytic free–free beam frequencies, the errata's
 * frequencies (docs/model.md §5) of the paper's Table 2 vehicle, mesh convergence of the FRF
 * against an exact solution, the quasi-static limit, and the power balance.
 *
 * The exact solution used here is an independent dynamic-stiffness model written for this test
 * (not the Green's-function solver): between consecutive attachments (and body ends) the body
 * is one exact Euler–Bernoulli segment, whose end forces follow from the Krylov–Duncan functions
 *   S1 = Σ z^k/(4k)!, S2 = x Σ z^k/(4k+1)!, S3 = x² Σ z^k/(4k+2)!, S4 = x³ Σ z^k/(4k+3)!,
 *   z = κ⁴x⁴, κ⁴ = ρω²/D(ω)
 * (power series with terms of one sign for real z: no cancellation, unlike cos·cosh − 1), all
 * in long double, assembled with the same suspensions and solved by Gaussian elimination;
 * responses between nodes come from the same functions. Its own limit is the effect the FE
 * model is built to avoid, at long-double precision: eps_ld·12EI/ℓ³ against the suspension,
 * ~1e-13 for the segments here (but 1e-6 for a 2.5 mm segment, so no test puts two
 * attachments that close).
 *
 * `test_fe --measure` prints the accuracy tables quoted in include/eqtune/fe.h (sweeps
 * 0.5–30 Hz for 25..800 elements; about 15 s).
 */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "eqtune/fe.h"
#include "eqtune/model.h"
#include "fe/fe_internal.h"
#include "test_util.h"
#include "test_vehicles.h" /* paper_vehicle: Table 2 */

static const double TWO_PI = 6.283185307179586476925286766559;

typedef long double complex lcx;

/* ---- the paper's vehicle (Table 2) ------------------------------------------------------- */

static eqtune_model *make_model(const eqtune_vehicle *v) {
  eqtune_model *m = NULL;
  eqtune_error err;
  if (eqtune_model_create(v, &m, &err) != EQTUNE_OK) {
    printf("model_create failed: %s\n", err.msg);
    exit(1);
  }
  return m;
}

/* ---- exact dynamic-stiffness reference (long double) -------------------------------------- */

/* Krylov–Duncan functions at x for κ⁴ = k4. */
static void krylov(lcx k4, long double x, lcx S[4]) {
  const lcx z = k4 * x * x * x * x;
  long double xp = 1.0L, fact = 1.0L;
  for (int j = 0; j < 4; j++) {
    lcx t = xp / fact, sum = t;
    for (int k = 0; k < 200; k++) {
      const long double a = 4.0L * k + j;
      t *= z / ((a + 1) * (a + 2) * (a + 3) * (a + 4));
      sum += t;
      if (cabsl(t) <= 1e-24L * cabsl(sum)) break;
    }
    S[j] = sum;
    xp *= x;
    fact *= (long double)(j + 1);
  }
}

/* Exact dynamic stiffness of a segment of length l, DOFs (w1, θ1, w2, θ2), column-major. */
static void segment_stiffness(lcx D, lcx k4, long double l, lcx Ks[16]) {
  lcx S[4];
  krylov(k4, l, S);
  const lcx S1 = S[0], S2 = S[1], S3 = S[2], S4 = S[3];
  const lcx det = S3 * S3 - S4 * S2;
  for (int c = 0; c < 4; c++) {
    lcx d[4] = {0, 0, 0, 0};
    d[c] = 1;
    /* [S3 S4; S2 S3] (m0, v0) = (w(l) − S1 w0 − S2 θ0, θ(l) − κ⁴S4 w0 − S1 θ0) */
    const lcx r1 = d[2] - S1 * d[0] - S2 * d[1];
    const lcx r2 = d[3] - k4 * S4 * d[0] - S1 * d[1];
    const lcx m0 = (r1 * S3 - S4 * r2) / det, v0 = (S3 * r2 - S2 * r1) / det;
    const lcx m1 = k4 * S3 * d[0] + k4 * S4 * d[1] + S1 * m0 + S2 * v0;
    const lcx v1 = k4 * S2 * d[0] + k4 * S3 * d[1] + k4 * S4 * m0 + S1 * v0;
    Ks[0 + 4 * c] = D * v0;
    Ks[1 + 4 * c] = -D * m0;
    Ks[2 + 4 * c] = -D * v1;
    Ks[3 + 4 * c] = D * m1;
  }
}

static int cmp_ld(const void *pa, const void *pb) {
  const long double a = *(const long double *)pa, b = *(const long double *)pb;
  return (a > b) - (a < b);
}

/* Gaussian elimination with partial pivoting, A (n×n column-major) overwritten; returns the
 * determinant and, if b != NULL, solves A x = b in place. */
static lcx gauss(size_t n, lcx *A, lcx *b) {
  lcx det = 1;
  for (size_t k = 0; k < n; k++) {
    size_t p = k;
    for (size_t i = k + 1; i < n; i++)
      if (cabsl(A[i + k * n]) > cabsl(A[p + k * n])) p = i;
    if (p != k) {
      det = -det;
      for (size_t j = 0; j < n; j++) {
        lcx t = A[k + j * n];
        A[k + j * n] = A[p + j * n];
        A[p + j * n] = t;
      }
      if (b) {
        lcx t = b[k];
        b[k] = b[p];
        b[p] = t;
      }
    }
    const lcx piv = A[k + k * n];
    det *= piv;
    if (piv == 0) return 0;
    for (size_t i = k + 1; i < n; i++) {
      const lcx l = A[i + k * n] / piv;
      if (l == 0) continue;
      for (size_t j = k; j < n; j++) A[i + j * n] -= l * A[k + j * n];
      if (b) b[i] -= l * b[k];
    }
  }
  if (b)
    for (size_t k = n; k-- > 0;) {
      lcx s = b[k];
      for (size_t j = k + 1; j < n; j++) s -= A[k + j * n] * b[j];
      b[k] = s / A[k + k * n];
    }
  return det;
}

typedef struct {
  size_t nodes, n;
  long double x[128];
  size_t att_node[2 + 16], att_dof[2 + 16];
  lcx k4; /* κ⁴ = ρω²/D */
} exact_layout;

/* Assemble the exact dynamic stiffness S(ω) and load F of vehicle v with nodes at the ends and
 * the attachments. undamped: every damper and the body damping removed. */
static void exact_assemble(const eqtune_vehicle *v, double omega, int undamped,
                           exact_layout *lay, lcx **Sout, lcx **Fout) {
  const long double L = v->body.length_m, EI = v->body.bending_stiffness_Nm2;
  const long double rho = (long double)v->body.mass_kg / L;
  const size_t ne = v->equipment_count;
  long double pts[128];
  size_t P = 0;
  pts[P++] = 0;
  pts[P++] = L;
  for (int i = 0; i < 2; i++) pts[P++] = v->bogies.positions_m[i];
  for (size_t j = 0; j < ne; j++) pts[P++] = v->equipment[j].position_m;
  qsort(pts, P, sizeof *pts, cmp_ld);
  lay->nodes = 0;
  for (size_t p = 0; p < P; p++)
    if (lay->nodes == 0 || pts[p] > lay->x[lay->nodes - 1]) lay->x[lay->nodes++] = pts[p];
  size_t n = 2 * lay->nodes;
  for (size_t a = 0; a < 2 + ne; a++) {
    const long double xa = a < 2 ? v->bogies.positions_m[a] : v->equipment[a - 2].position_m;
    for (size_t i = 0; i < lay->nodes; i++)
      if (lay->x[i] == xa) lay->att_node[a] = i;
    const int has = a < 2 || v->equipment[a - 2].mount == EQTUNE_MOUNT_ELASTIC;
    lay->att_dof[a] = has ? n++ : (size_t)-1;
  }
  lay->n = n;
  lcx *S = calloc(n * n, sizeof *S), *F = calloc(n, sizeof *F);
  const long double w = omega;
  lcx D = EI;
  if (!undamped) {
    const long double val = v->body.damping_value;
    switch (v->body.damping_model) {
    case EQTUNE_DAMPING_KELVIN_VOIGT: D = EI + I * w * val; break;
    case EQTUNE_DAMPING_MODAL_RATIO:
      D = EI * (1 + I * w * 2 * val / (2 * 3.14159265358979323846264338327950288L *
                                       (long double)v->body.damping_reference_Hz));
      break;
    default: D = EI * (1 + I * val); break;
    }
  }
  const lcx k4 = rho * w * w / D;
  lay->k4 = k4;
  for (size_t i = 0; i + 1 < lay->nodes; i++) {
    lcx Ks[16];
    segment_stiffness(D, k4, lay->x[i + 1] - lay->x[i], Ks);
    const size_t idx[4] = {2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3};
    for (int a = 0; a < 4; a++)
      for (int b = 0; b < 4; b++) S[idx[a] + idx[b] * n] += Ks[a + 4 * b];
  }
  const eqtune_bogies *bg = &v->bogies;
  long double x_lead = -1e30L;
  for (int i = 0; i < 2; i++)
    x_lead = fmaxl(x_lead, (long double)bg->positions_m[i] + bg->wheelset_half_spacing_m);
  for (size_t a = 0; a < 2 + ne; a++) {
    const size_t b = 2 * lay->att_node[a], d = lay->att_dof[a];
    long double m, k, c, kg = 0, cg = 0;
    if (a < 2) {
      m = bg->mass_kg;
      k = bg->secondary.stiffness_N_m;
      c = bg->secondary.damping_Ns_m;
      kg = 2.0L * bg->primary.stiffness_N_m;
      cg = 2.0L * bg->primary.damping_Ns_m;
      lcx input = 0;
      for (int s = -1; s <= 1; s += 2) {
        const long double xw = (long double)bg->positions_m[a] + s * (long double)bg->wheelset_half_spacing_m;
        const long double tau = v->excitation.coherent ? 0 : (x_lead - xw) / (v->excitation.speed_kmh / 3.6L);
        input += cexpl(-I * w * tau);
      }
      F[d] = (bg->primary.stiffness_N_m + I * w * (undamped ? 0 : bg->primary.damping_Ns_m)) * input;
    } else {
      const eqtune_equipment *e = &v->equipment[a - 2];
      m = e->mass_kg;
      if (e->mount == EQTUNE_MOUNT_RIGID) {
        S[b + b * n] -= w * w * m;
        continue;
      }
      const long double we = 2 * 3.14159265358979323846264338327950288L * e->frequency_Hz;
      k = m * we * we;
      c = 2 * (long double)e->damping_ratio * sqrtl(k * m);
    }
    if (undamped) c = cg = 0;
    const lcx z = k + I * w * c;
    S[b + b * n] += z;
    S[b + d * n] -= z;
    S[d + b * n] -= z;
    S[d + d * n] += z + kg + I * w * cg - w * w * m;
  }
  *Sout = S;
  *Fout = F;
}

/* Exact body displacement at xp[k], bogies and equipment. A point inside a segment is reached
 * from the segment's left end with the Krylov–Duncan functions (no extra node: a short
 * segment would make the elimination lose eps·12EI/ℓ³ against the suspension, the very effect
 * the FE model is built to avoid). */
static void exact_frf(const eqtune_vehicle *v, double f_Hz, size_t np, const double *xp,
                      double complex *H, double complex *zb, double complex *zeq) {
  exact_layout lay;
  lcx *S, *F;
  exact_assemble(v, TWO_PI * f_Hz, 0, &lay, &S, &F);
  gauss(lay.n, S, F);
  for (size_t k = 0; k < np; k++) {
    const long double x = xp[k];
    size_t i = 0;
    while (i + 2 < lay.nodes && lay.x[i + 1] <= x) i++;
    if (x == lay.x[i] || x == lay.x[i + 1]) {
      H[k] = (double complex)F[2 * (x == lay.x[i] ? i : i + 1)];
      continue;
    }
    lcx Sl[4], T[4];
    krylov(lay.k4, lay.x[i + 1] - lay.x[i], Sl);
    const lcx w0 = F[2 * i], t0 = F[2 * i + 1], w1 = F[2 * i + 2], t1 = F[2 * i + 3];
    const lcx r1 = w1 - Sl[0] * w0 - Sl[1] * t0, r2 = t1 - lay.k4 * Sl[3] * w0 - Sl[0] * t0;
    const lcx det = Sl[2] * Sl[2] - Sl[3] * Sl[1];
    const lcx m0 = (r1 * Sl[2] - Sl[3] * r2) / det, v0 = (Sl[2] * r2 - Sl[1] * r1) / det;
    krylov(lay.k4, x - lay.x[i], T);
    H[k] = (double complex)(T[0] * w0 + T[1] * t0 + T[2] * m0 + T[3] * v0);
  }
  for (size_t a = 0; a < 2 + v->equipment_count; a++) {
    const size_t d = lay.att_dof[a];
    const lcx val = d == (size_t)-1 ? F[2 * lay.att_node[a]] : F[d];
    if (a < 2 && zb) zb[a] = (double complex)val;
    if (a >= 2 && zeq) zeq[a - 2] = (double complex)val;
  }
  free(S);
  free(F);
}

static long double exact_det(const eqtune_vehicle *v, long double f_Hz) {
  exact_layout lay;
  lcx *S, *F;
  exact_assemble(v, (double)(TWO_PI * f_Hz), 1, &lay, &S, &F);
  const lcx d = gauss(lay.n, S, NULL);
  free(S);
  free(F);
  return creall(d);
}

/* Undamped natural frequency of the exact model near `guess` (sign change of the exact
 * determinant, bisection); NAN if none is bracketed within 1 %. */
static double exact_mode_near(const eqtune_vehicle *v, double guess) {
  for (long double delta = 1e-6L; delta <= 1e-2L; delta *= 10) {
    long double a = guess * (1 - delta), b = guess * (1 + delta);
    long double fa = exact_det(v, a), fb = exact_det(v, b);
    if ((fa < 0) == (fb < 0)) continue;
    for (int it = 0; it < 80; it++) {
      const long double c = 0.5L * (a + b), fc = exact_det(v, c);
      if ((fc < 0) == (fa < 0)) { a = c; fa = fc; } else { b = c; }
    }
    return (double)(0.5L * (a + b));
  }
  return NAN;
}

/* ---- FE helpers ------------------------------------------------------------------------- */

static const double POINTS[] = {0.0, 3.5, 10.0, 12.5, 15.0, 21.5, 25.0};
enum { NPOINTS = sizeof POINTS / sizeof POINTS[0] };

/* max_k |H_fe − H_ex| / max_k |H_ex| over the points at one frequency (error relative to the
 * envelope: robust at the anti-resonances of single points), and the pointwise worst. */
static void fe_error(eqtune_fe *fe, const eqtune_vehicle *v, double f, double *env_err,
                     double *point_err) {
  double h[2 * NPOINTS];
  double complex ex[NPOINTS];
  eqtune_error err;
  if (eqtune_fe_frf(fe, f, NPOINTS, POINTS, h, &err) != EQTUNE_OK) {
    printf("fe_frf failed at %g Hz: %s\n", f, err.msg);
    *env_err = *point_err = INFINITY;
    return;
  }
  exact_frf(v, f, NPOINTS, POINTS, ex, NULL, NULL);
  double emax = 0, dmax = 0, pmax = 0;
  for (int k = 0; k < NPOINTS; k++) {
    const double d = cabs(CMPLX(h[2 * k], h[2 * k + 1]) - ex[k]);
    emax = fmax(emax, cabs(ex[k]));
    dmax = fmax(dmax, d);
    pmax = fmax(pmax, d / cabs(ex[k]));
  }
  *env_err = dmax / emax;
  *point_err = pmax;
}

static eqtune_fe *make_fe(const eqtune_model *m, size_t N, int floating) {
  eqtune_fe_options o = eqt_fe_options_default();
  o.floating_frame = floating;
  eqtune_fe *fe = NULL;
  eqtune_error err;
  if (eqt_fe_create_with(m, N, NPOINTS, POINTS, &o, &fe, &err) != EQTUNE_OK) {
    printf("fe_create failed: %s\n", err.msg);
    exit(1);
  }
  return fe;
}

/* ---- (a) bare free–free beam ------------------------------------------------------------ */

static void test_beam_modes(void) {
  /* β_n L of the free–free beam: cos βL cosh βL = 1 (Blevins, Formulas for Natural Frequency
   * and Mode Shape, table 8-1). */
  const double bl[3] = {4.73004074486, 7.85320462410, 10.9956078380};
  const double L = 25.0, mass = 30000.0, EI = 3.96e9, rho = mass / L;
  const size_t Ns[3] = {50, 100, 200};
  double prev_err[3] = {0, 0, 0};
  for (int t = 0; t < 3; t++) {
    double f[5];
    size_t found = 0;
    eqtune_error err;
    TEST_COND("beam modes computed",
              eqt_fe_beam_modes(L, mass, EI, Ns[t], 5, f, &found, &err) == EQTUNE_OK &&
                  found == 5);
    const double f1 = bl[0] * bl[0] * sqrt(EI / (rho * pow(L, 4))) / TWO_PI;
    CHECK_CLOSE(f[0], 0.0, 0, 1e-10 * f1, "beam %zu elements: rigid mode 1 ~ 0", Ns[t]);
    CHECK_CLOSE(f[1], 0.0, 0, 1e-10 * f1, "beam %zu elements: rigid mode 2 ~ 0", Ns[t]);
    for (int k = 0; k < 3; k++) {
      const double want = bl[k] * bl[k] * sqrt(EI / (rho * pow(L, 4))) / TWO_PI;
      const double e = fabs(f[2 + k] - want) / want;
      printf("beam %4zu elements: flexible mode %d  %.12f Hz (analytic %.12f, rel err %.2e)\n",
             Ns[t], k + 1, f[2 + k], want, e);
      /* measured: mode 3 (the worst) 1.6e-6, 1.0e-7, 6.3e-9 at 50, 100, 200 elements */
      const double tol = Ns[t] == 50 ? 2e-6 : Ns[t] == 100 ? 1.5e-7 : 1e-8;
      CHECK_CLOSE(f[2 + k], want, tol, 0, "beam %zu elements: flexible mode %d", Ns[t], k + 1);
      if (t > 0 && prev_err[k] > 1e-13)
        TEST_COND("beam frequency error falls at least 8x per halving of h (h^4)",
                  e < prev_err[k] / 8 || e < 1e-12);
      prev_err[k] = e;
    }
  }
}

/* ---- (b) the errata's frequencies of Table 2 (docs/model.md §5) ------------------------- */

/* x rounded to `decimals` places, as text. */
static void round_to(double x, int decimals, char *buf, size_t size) {
  snprintf(buf, size, "%.*f", decimals, x);
}

static void check_printed(double got, const char *printed, const char *what) {
  /* Match to the printed digits: got rounds to the printed text. The errata's 27.68 and 28.61 are
   * the exact 27.67497 and 28.60493 rounded twice (to 27.675 and 28.605 first, then to four
   * digits), so rounding via three decimals is accepted as well; every other value rounds
   * directly. */
  const char *dot = strchr(printed, '.');
  const int decimals = dot ? (int)strlen(dot + 1) : 0;
  char direct[32], via3[32], three[32];
  round_to(got, decimals, direct, sizeof direct);
  round_to(got, 3, three, sizeof three);
  round_to(atof(three) + (atof(three) >= 0 ? 1e-12 : -1e-12), decimals, via3, sizeof via3);
  const int ok = strcmp(direct, printed) == 0 || strcmp(via3, printed) == 0;
  char d[320];
  snprintf(d, sizeof d, "%s: %.6f Hz prints as %s (direct %s, via 3 decimals %s)", what, got,
           printed, direct, via3);
  TEST_COND(d, ok);
  if (!ok) printf("  %s\n", d);
}

static void test_paper_modes(void) {
  const char *rigid[7] = {"0.577", "0.797", "7.003", "7.006", "9.235", "27.68", "49.97"};
  const char *elastic[10] = {"0.577", "0.797", "6.998", "7.006", "7.502",
                             "8.005", "8.006", "12.230", "28.61", "56.15"};
  for (int el = 0; el < 2; el++) {
    eqtune_equipment eq[3];
    eqtune_vehicle v = paper_vehicle(eq, el);
    eqtune_model *m = make_model(&v);
    const int count = el ? 10 : 7;
    const char **printed = el ? elastic : rigid;
    double f[10];
    size_t found = 0;
    eqtune_error err;
    TEST_COND("paper modes computed",
              eqtune_fe_modes(m, 100, (size_t)count, f, &found, &err) == EQTUNE_OK &&
                  found == (size_t)count);
    for (int k = 0; k < count; k++) {
      char what[64];
      snprintf(what, sizeof what, "%s equipment, mode %d", el ? "elastic" : "rigid", k + 1);
      check_printed(f[k], printed[k], what);
      /* and against the exact model's own root, to the FE accuracy claimed in fe.h */
      const double exact = exact_mode_near(&v, f[k]);
      printf("%-26s FE(100) %.10f Hz  exact %.10f Hz  rel err %.2e\n", what, f[k], exact,
             fabs(f[k] - exact) / exact);
      CHECK_CLOSE(f[k], exact, 2e-7, 0, "%s vs the exact model (100 elements)", what);
    }
    for (int k = 1; k < count; k++) TEST_COND("modes ascending", f[k] >= f[k - 1]);
    eqtune_model_destroy(m);
  }
}

/* ---- (c) mesh convergence of the FRF ------------------------------------------------------ */

static void test_convergence(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m = make_model(&v);
  const double freqs[] = {0.5, 3.0, 7.5, 9.0, 12.23, 18.0, 30.0};
  const int nf = sizeof freqs / sizeof freqs[0];
  const size_t Ns[] = {25, 50, 100, 200, 400, 800};
  const int nN = sizeof Ns / sizeof Ns[0];
  double e[2][6];
  printf("FRF error vs exact (max over %d frequencies 0.5-30 Hz and the ends, bogies, "
         "equipment, centre; relative to the envelope):\n", nf);
  printf("  elements   floating frame   plain nodal\n");
  for (int t = 0; t < nN; t++) {
    for (int fl = 0; fl < 2; fl++) {
      eqtune_fe *fe = make_fe(m, Ns[t], !fl);
      double worst = 0;
      for (int i = 0; i < nf; i++) {
        double env, pt;
        fe_error(fe, &v, freqs[i], &env, &pt);
        worst = fmax(worst, env);
      }
      e[fl][t] = worst;
      eqtune_fe_destroy(fe);
    }
    printf("  %8zu   %14.2e   %11.2e\n", Ns[t], e[0][t], e[1][t]);
  }
  /* Hermite cubic nodal displacements converge like h^4: 16x per halving (measured 9x from
   * the 28-element mesh that target 25 gives, then 16x), asserted >= 8x, over the whole range:
   * with the floating frame there is no round-off floor up to 800 elements. */
  for (int t = 1; t < nN; t++) {
    char d[128];
    snprintf(d, sizeof d, "FRF error falls >= 8x from %zu to %zu elements", Ns[t - 1], Ns[t]);
    TEST_COND(d, e[0][t - 1] > 8 * e[0][t]);
  }
  TEST_COND("FRF within 1e-6 of exact from 100 elements", e[0][2] < 1e-6);
  TEST_COND("FRF within 1e-10 of exact at 800 elements", e[0][nN - 1] < 1e-10);
  TEST_COND("the plain formulation is what degrades at 800 elements (documented cause)",
            e[1][nN - 1] > 100 * e[0][nN - 1]);
  eqtune_model_destroy(m);
}

/* Other damping models, non-coherent excitation, attachments (pointwise relative: near the
 * 27.7 Hz peak the error is the frequency error times ~2/η, 3.6e-6 at 100 elements), at 200
 * elements; interpolation between nodes at 100. */
static void test_variants(void) {
  eqtune_equipment eq[3];
  for (int variant = 0; variant < 4; variant++) {
    eqtune_vehicle v = paper_vehicle(eq, variant != 1);
    const char *name = "";
    switch (variant) {
    case 0: name = "loss factor, coherent"; break;
    case 1: name = "rigid equipment, 300 km/h";
      v.excitation.coherent = 0;
      v.excitation.speed_kmh = 300.0;
      break;
    case 2: name = "Kelvin-Voigt";
      v.body.damping_model = EQTUNE_DAMPING_KELVIN_VOIGT;
      v.body.damping_value = 2 * 0.015 * 3.96e9 / (TWO_PI * 9.235);
      break;
    case 3: name = "modal ratio, 250 km/h";
      v.body.damping_model = EQTUNE_DAMPING_MODAL_RATIO;
      v.body.damping_value = 0.015;
      v.body.damping_reference_Hz = 9.0;
      v.excitation.coherent = 0;
      v.excitation.speed_kmh = 250.0;
      break;
    }
    eqtune_model *m = make_model(&v);
    eqtune_fe *fe = make_fe(m, 200, 1);
    double worst = 0, worst_att = 0;
    for (double f = 0.5; f <= 30.0; f += 0.5) {
      double env, pt;
      fe_error(fe, &v, f, &env, &pt);
      worst = fmax(worst, env);
      double zb[4], zq[6];
      double complex ezb[2], ezq[3], dummy[1];
      TEST_COND("attachments", eqtune_fe_attachments(fe, f, zb, zq, NULL, NULL) == EQTUNE_OK);
      exact_frf(&v, f, 0, NULL, dummy, ezb, ezq);
      for (int a = 0; a < 2; a++)
        worst_att = fmax(worst_att, cabs(CMPLX(zb[2 * a], zb[2 * a + 1]) - ezb[a]) / cabs(ezb[a]));
      for (int j = 0; j < 3; j++)
        worst_att = fmax(worst_att, cabs(CMPLX(zq[2 * j], zq[2 * j + 1]) - ezq[j]) / cabs(ezq[j]));
    }
    printf("%-26s 200 elements: FRF err %.2e, bogie/equipment err %.2e\n", name, worst, worst_att);
    CHECK_CLOSE(worst, 0, 0, 1e-6, "%s: FRF within 1e-6 of exact (200 elements)", name);
    CHECK_CLOSE(worst_att, 0, 0, 1e-6, "%s: attachments within 1e-6 of exact", name);
    eqtune_fe_destroy(fe);
    eqtune_model_destroy(m);
  }

  /* Between nodes: Hermite interpolation, O(h^4). */
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m = make_model(&v);
  eqtune_fe *fe = NULL;
  TEST_COND("fe without extra nodes", eqtune_fe_create(m, 100, 0, NULL, &fe, NULL) == EQTUNE_OK);
  const double xs[3] = {0.1234, 6.789, 17.3};
  double worst = 0;
  for (double f = 0.5; f <= 30.0; f += 0.5) {
    double h[6];
    double complex ex[3];
    eqtune_fe_frf(fe, f, 3, xs, h, NULL);
    exact_frf(&v, f, 3, xs, ex, NULL, NULL);
    for (int k = 0; k < 3; k++)
      worst = fmax(worst, cabs(CMPLX(h[2 * k], h[2 * k + 1]) - ex[k]) / cabs(ex[k]));
  }
  printf("interpolated between nodes, 100 elements: rel err %.2e\n", worst);
  CHECK_CLOSE(worst, 0, 0, 1e-6, "interpolated FRF within 1e-6 (100 elements)");
  eqtune_fe_destroy(fe);
  eqtune_model_destroy(m);
}

/* ---- (d) quasi-static limit ------------------------------------------------------------- */

static void test_low_frequency(void) {
  eqtune_equipment eq[3];
  for (int coherent = 0; coherent < 2; coherent++) {
    eqtune_vehicle v = paper_vehicle(eq, 1);
    v.excitation.coherent = coherent;
    v.excitation.speed_kmh = 300.0;
    eqtune_model *m = make_model(&v);
    eqtune_fe *fe = make_fe(m, 100, 1);
    const size_t nn = eqtune_fe_node_count(fe);
    const double *x = eqtune_fe_nodes(fe);
    double *h = malloc(2 * nn * sizeof *h);
    const double fs[3] = {0.0, 1e-4, 1e-2};
    for (int i = 0; i < 3; i++) {
      TEST_COND("low-frequency FRF", eqtune_fe_frf(fe, fs[i], nn, x, h, NULL) == EQTUNE_OK);
      double dev = 0;
      for (size_t k = 0; k < nn; k++) dev = fmax(dev, cabs(CMPLX(h[2 * k] - 1.0, h[2 * k + 1])));
      /* The body follows the track: H = 1 − O((f/f_bounce)²); at speed it also lags the
       * leading wheelset by about ω times the mean wheelset delay (< 0.25 s here). */
      const double max_delay_s = 20.5 / (300.0 / 3.6);
      const double tol = fs[i] == 0 ? 1e-12
                                    : 10 * pow(fs[i] / 0.577, 2) +
                                          (coherent ? 0 : 2 * TWO_PI * fs[i] * max_delay_s);
      printf("%s, f = %g Hz: max |H - 1| = %.2e\n", coherent ? "coherent" : "300 km/h", fs[i], dev);
      CHECK_CLOSE(dev, 0, 0, tol, "%s: |H - 1| small at %g Hz", coherent ? "coherent" : "300 km/h", fs[i]);
    }
    free(h);
    eqtune_fe_destroy(fe);
    eqtune_model_destroy(m);
  }
}

/* ---- (e) power balance ------------------------------------------------------------------- */

/* With no body damping, the mean power the wheelsets feed into the primary suspension equals
 * the mean power of all dampers: Σ ½ Re(F conj(V)) = Σ ½ c ω² |Δz|². Uses the public API
 * only (bogie, equipment and body-at-attachment displacements). */
static void test_power_balance(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  v.body.damping_value = 0.0;
  v.excitation.coherent = 0;
  v.excitation.speed_kmh = 300.0;
  eqtune_model *m = make_model(&v);
  eqtune_fe *fe = make_fe(m, 100, 1);
  const eqtune_bogies *b = &v.bogies;
  const double x_lead = fmax(b->positions_m[0], b->positions_m[1]) + b->wheelset_half_spacing_m;
  double worst = 0;
  for (double f = 0.25; f <= 30.0; f += 0.25) {
    const double w = TWO_PI * f;
    double zb[4], zq[6], zbody[10];
    TEST_COND("attachments for the power balance",
              eqtune_fe_attachments(fe, f, zb, zq, zbody, NULL) == EQTUNE_OK);
    double p_in = 0, p_out = 0;
    for (int i = 0; i < 2; i++) {
      const double complex Zb = CMPLX(zb[2 * i], zb[2 * i + 1]);
      const double complex Zbody = CMPLX(zbody[2 * i], zbody[2 * i + 1]);
      for (int s = -1; s <= 1; s += 2) {
        const double xw = b->positions_m[i] + s * b->wheelset_half_spacing_m;
        const double complex Zw = cexp(-I * w * (x_lead - xw) / (v.excitation.speed_kmh / 3.6));
        const double complex Fw = (b->primary.stiffness_N_m + I * w * b->primary.damping_Ns_m) * (Zw - Zb);
        p_in += 0.5 * creal(Fw * conj(I * w * Zw));
        p_out += 0.5 * b->primary.damping_Ns_m * w * w * pow(cabs(Zw - Zb), 2);
      }
      p_out += 0.5 * b->secondary.damping_Ns_m * w * w * pow(cabs(Zb - Zbody), 2);
    }
    for (int j = 0; j < 3; j++) {
      double k, c;
      const double we = TWO_PI * eq[j].frequency_Hz;
      k = eq[j].mass_kg * we * we;
      c = 2 * eq[j].damping_ratio * sqrt(k * eq[j].mass_kg);
      const double complex d = CMPLX(zq[2 * j], zq[2 * j + 1]) - CMPLX(zbody[4 + 2 * j], zbody[5 + 2 * j]);
      p_out += 0.5 * c * w * w * pow(cabs(d), 2);
    }
    worst = fmax(worst, fabs(p_in - p_out) / p_in);
  }
  printf("power balance, 0.25-30 Hz, 300 km/h: worst relative mismatch %.2e\n", worst);
  CHECK_CLOSE(worst, 0, 0, 1e-9, "input power = dissipated power");
  eqtune_fe_destroy(fe);
  eqtune_model_destroy(m);
}

/* ---- API contract ------------------------------------------------------------------------ */

static void test_api(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_model *m = make_model(&v);
  eqtune_fe *fe = NULL;
  eqtune_error err;
  const double bad_x[1] = {25.5};
  TEST_COND("target 0 refused", eqtune_fe_create(m, 0, 0, NULL, &fe, &err) == EQTUNE_EINVAL && !fe);
  TEST_COND("extra node off the body refused",
            eqtune_fe_create(m, 50, 1, bad_x, &fe, &err) == EQTUNE_EINVAL && !fe);
  const double extra[4] = {12.5, 7.25, 7.25 + 1e-12, 25.0};
  TEST_COND("create", eqtune_fe_create(m, 50, 4, extra, &fe, &err) == EQTUNE_OK && fe);
  const size_t nn = eqtune_fe_node_count(fe);
  const double *x = eqtune_fe_nodes(fe);
  TEST_COND("element count = nodes - 1", eqtune_fe_element_count(fe) == nn - 1);
  TEST_COND("mesh spans the body", x[0] == 0.0 && x[nn - 1] == 25.0);
  int has_extra = 0, has_bogie = 0;
  size_t dup = 0;
  for (size_t k = 0; k < nn; k++) {
    has_extra |= x[k] == 7.25;
    has_bogie |= x[k] == 21.5;
    if (fabs(x[k] - 7.25) < 1e-9) dup++;
  }
  TEST_COND("extra node and attachments are nodes", has_extra && has_bogie);
  TEST_COND("near-duplicate extra nodes merged", dup == 1);
  for (size_t k = 1; k < nn; k++) TEST_COND("nodes ascending", x[k] > x[k - 1]);
  double h[2] = {42.0, 42.0};
  TEST_COND("off-body response point refused",
            eqtune_fe_frf(fe, 5.0, 1, bad_x, h, &err) == EQTUNE_EINVAL && h[0] == 42.0);
  const double ok_x[1] = {12.5};
  TEST_COND("negative frequency refused",
            eqtune_fe_frf(fe, -1.0, 1, ok_x, h, &err) == EQTUNE_EINVAL && h[0] == 42.0);
  TEST_COND("NaN frequency refused", eqtune_fe_frf(fe, NAN, 1, ok_x, h, &err) == EQTUNE_EINVAL);
  TEST_COND("frf ok", eqtune_fe_frf(fe, 9.0, 1, ok_x, h, &err) == EQTUNE_OK);
  TEST_COND("refinement used a few corrections",
            eqt_fe_last_refinements(fe) >= 1 && eqt_fe_last_refinements(fe) <= 3);
  TEST_COND("attachments with NULL outputs", eqtune_fe_attachments(fe, 9.0, NULL, NULL, NULL, &err) == EQTUNE_OK);
  eqtune_fe_destroy(fe);
  eqtune_fe_destroy(NULL);

  /* Minimum gap (2.5 mm here): an extra position 1 mm from an attachment gets no node but an
   * accurate interpolated value; two attachments 1 mm apart are refused, at one place accepted. */
  const double near[1] = {12.501};
  fe = NULL;
  TEST_COND("extra node 1 mm from an attachment accepted",
            eqtune_fe_create(m, 200, 1, near, &fe, &err) == EQTUNE_OK);
  int has_near = 0;
  for (size_t k = 0; k < eqtune_fe_node_count(fe); k++)
    has_near |= fabs(eqtune_fe_nodes(fe)[k] - 12.501) < 1e-9;
  TEST_COND("... but gets no node of its own", !has_near);
  double worst = 0;
  for (double fq = 1.0; fq <= 30.0; fq += 1.0) {
    double complex ex;
    TEST_COND("frf there", eqtune_fe_frf(fe, fq, 1, near, h, &err) == EQTUNE_OK);
    exact_frf(&v, fq, 1, near, &ex, NULL, NULL);
    worst = fmax(worst, cabs(CMPLX(h[0], h[1]) - ex) / cabs(ex));
  }
  CHECK_CLOSE(worst, 0, 0, 1e-6, "interpolated 1 mm from a node, 200 elements");
  eqtune_fe_destroy(fe);
  eqtune_model_destroy(m);
  eqtune_vehicle v2 = v;
  eq[2].position_m = 12.501;
  m = make_model(&v2);
  fe = NULL;
  TEST_COND("attachments 1 mm apart refused",
            eqtune_fe_create(m, 100, 0, NULL, &fe, &err) == EQTUNE_EINVAL && !fe &&
                strstr(err.msg, "apart") != NULL);
  eqtune_model_destroy(m);
  eq[2].position_m = 12.5;
  m = make_model(&v2);
  TEST_COND("two attachments at one position accepted",
            eqtune_fe_create(m, 200, 0, NULL, &fe, &err) == EQTUNE_OK);
  worst = 0;
  for (double fq = 1.0; fq <= 30.0; fq += 1.0) {
    double zq[6];
    double complex ezq[3], dummy[1];
    TEST_COND("attachments", eqtune_fe_attachments(fe, fq, NULL, zq, NULL, &err) == EQTUNE_OK);
    exact_frf(&v2, fq, 0, NULL, dummy, NULL, ezq);
    for (int j = 0; j < 3; j++)
      worst = fmax(worst, cabs(CMPLX(zq[2 * j], zq[2 * j + 1]) - ezq[j]) / cabs(ezq[j]));
  }
  CHECK_CLOSE(worst, 0, 0, 1e-6, "two units on one node vs exact, 200 elements");
  eqtune_fe_destroy(fe);
  eq[2].position_m = 10.0;

  double f[3];
  size_t found = 99;
  TEST_COND("modes: 0 elements refused", eqtune_fe_modes(m, 0, 3, f, &found, &err) == EQTUNE_EINVAL && found == 99);
  TEST_COND("modes: too many elements refused",
            eqtune_fe_modes(m, 100000, 3, f, &found, &err) == EQTUNE_EINVAL && found == 99);
  TEST_COND("modes: NULL output refused",
            eqtune_fe_modes(m, 2, 1000, NULL, &found, &err) == EQTUNE_EINVAL);
  double many[64];
  TEST_COND("modes: count beyond the DOFs is clipped (1-element mesh)",
            eqtune_fe_modes(m, 1, 64, many, &found, &err) == EQTUNE_OK && found < 64 && found > 5);
  eqtune_model_destroy(m);
}

/* ---- --measure: the tables quoted in fe.h -------------------------------------------------- */

static void measure(void) {
  eqtune_equipment eq[3];
  for (int el = 0; el < 2; el++) {
    eqtune_vehicle v = paper_vehicle(eq, el);
    eqtune_model *m = make_model(&v);
    printf("\n%s equipment, FRF vs exact over 0.5..30 Hz step 0.05 at the 7 points\n",
           el ? "elastic 8 Hz" : "rigid");
    printf("  elements | floating: env-rel   pointwise  refinements | plain: env-rel   pointwise | ms/freq\n");
    const size_t Ns[] = {25, 50, 100, 200, 400, 800};
    for (int t = 0; t < 6; t++) {
      double res[2][2];
      int max_ref = 0;
      double ms = 0;
      for (int fl = 0; fl < 2; fl++) {
        eqtune_fe *fe = make_fe(m, Ns[t], !fl);
        double we = 0, wp = 0;
        clock_t c0 = clock();
        int nfreq = 0;
        for (int i = 0; i <= 590; i++) {
          const double f = 0.5 + 0.05 * i;
          double env, pt;
          fe_error(fe, &v, f, &env, &pt);
          if (!fl && eqt_fe_last_refinements(fe) > max_ref) max_ref = eqt_fe_last_refinements(fe);
          we = fmax(we, env);
          wp = fmax(wp, pt);
          nfreq++;
        }
        if (!fl) ms = 1000.0 * (double)(clock() - c0) / CLOCKS_PER_SEC / nfreq;
        res[fl][0] = we;
        res[fl][1] = wp;
        eqtune_fe_destroy(fe);
      }
      printf("  %8zu | %17.2e %10.2e %11d | %14.2e %10.2e | %.2f (incl. exact)\n", Ns[t],
             res[0][0], res[0][1], max_ref, res[1][0], res[1][1], ms);
    }
    printf("%s equipment, modes vs exact roots: max rel err over the first %d\n",
           el ? "elastic" : "rigid", el ? 10 : 7);
    printf("  elements | floating+inverted | plain dsygv(K,M) | s\n");
    const size_t Nm[] = {25, 50, 100, 200, 400, 800};
    const int count = el ? 10 : 7;
    double exact[10];
    {
      double f[10];
      size_t found;
      eqtune_fe_modes(m, 200, (size_t)count, f, &found, NULL);
      for (int k = 0; k < count; k++) exact[k] = exact_mode_near(&v, f[k]);
    }
    for (int t = 0; t < 6; t++) {
      double e[2] = {0, 0}, secs = 0;
      for (int fl = 0; fl < 2; fl++) {
        eqtune_fe_options o = eqt_fe_options_default();
        o.floating_frame = !fl;
        double f[10];
        size_t found;
        clock_t c0 = clock();
        eqt_fe_modes_with(m, Nm[t], (size_t)count, &o, f, &found, NULL);
        if (!fl) secs = (double)(clock() - c0) / CLOCKS_PER_SEC;
        for (int k = 0; k < count; k++) e[fl] = fmax(e[fl], fabs(f[k] - exact[k]) / exact[k]);
      }
      printf("  %8zu | %17.2e | %16.2e | %.2f\n", Nm[t], e[0], e[1], secs);
    }
    eqtune_model_destroy(m);
  }
}

int main(int argc, char **argv) {
  if (argc > 1 && strcmp(argv[1], "--measure") == 0) {
    measure();
    return 0;
  }
  test_api();
  test_beam_modes();
  test_paper_modes();
  test_convergence();
  test_variants();
  test_low_frequency();
  test_power_balance();
  return test_report();
}
