/* The free–free Green's function (paper eqs. (16)–(32), errata 2–3), in a stable basis. */
#include "solver/green_internal.h"

#include <lapacke.h>
#include <math.h>

static const double TWO_PI = 6.283185307179586476925286766559;

/* Re(κ)·L beyond this would make |e^{−κL}|² underflow in the complex divisions of the solver
 * (compiled with -fcx-limited-range); at 100 Hz real car bodies have κL of 10–25. */
static const double MAX_KAPPA_L = 300.0;

EQTUNE_PER_FREQUENCY int eqt_dense_solve(int n, int nrhs, double complex *M, double complex *B, int *ipiv) {
  if (n > EQTUNE_SMALL_SOLVE_MAX) {
    _Static_assert(sizeof(lapack_int) == sizeof(int), "LP64 LAPACK expected");
    lapack_int *lp = (lapack_int *)ipiv;
    return (int)LAPACKE_zgesv_work(LAPACK_COL_MAJOR, n, nrhs, (lapack_complex_double *)M, n, lp,
                                   (lapack_complex_double *)B, n);
  }
  /* Column-oriented elimination (LAPACK's zgetf2 order: the inner loops run down contiguous
   * columns) in real arithmetic on the (re, im) pairs, with the right-hand sides as columns
   * n .. n+nrhs−1 of the same loops. The factors below the diagonal are not kept (only X is
   * wanted), so a row swap touches columns k.. only. */
  double *col[2 * EQTUNE_SMALL_SOLVE_MAX];
  const int nc = n + nrhs;
  if (nrhs > EQTUNE_SMALL_SOLVE_MAX) return -1;
  for (int c = 0; c < n; c++) col[c] = (double *)&M[(size_t)n * c];
  for (int c = 0; c < nrhs; c++) col[n + c] = (double *)&B[(size_t)n * c];
  double lr[EQTUNE_SMALL_SOLVE_MAX], li[EQTUNE_SMALL_SOLVE_MAX];
  for (int k = 0; k < n; k++) {
    double *ck = col[k];
    /* pivot by |re| + |im|, as LAPACK's izamax does: the same choice in practice, no hypot */
    int p = k;
    double best = fabs(ck[2 * k]) + fabs(ck[2 * k + 1]);
    for (int r = k + 1; r < n; r++) {
      const double v = fabs(ck[2 * r]) + fabs(ck[2 * r + 1]);
      if (v > best) { best = v; p = r; }
    }
    ipiv[k] = p;
    if (best == 0.0) return k + 1;
    if (p != k) {
      for (int c = k; c < nc; c++) {
        double *cc = col[c];
        const double tr = cc[2 * k], ti = cc[2 * k + 1];
        cc[2 * k] = cc[2 * p];
        cc[2 * k + 1] = cc[2 * p + 1];
        cc[2 * p] = tr;
        cc[2 * p + 1] = ti;
      }
    }
    /* multipliers l_r = a_rk / a_kk, with 1 / a_kk = conj(a_kk) / |a_kk|²; 1 / a_kk is kept on
     * the diagonal for the back substitution */
    const double pr = ck[2 * k], pi = ck[2 * k + 1], d = 1.0 / (pr * pr + pi * pi);
    const double ir = pr * d, ii = -pi * d;
    ck[2 * k] = ir;
    ck[2 * k + 1] = ii;
    for (int r = k + 1; r < n; r++) {
      lr[r] = ck[2 * r] * ir - ck[2 * r + 1] * ii;
      li[r] = ck[2 * r] * ii + ck[2 * r + 1] * ir;
    }
    for (int c = k + 1; c < nc; c++) {
      double *cc = col[c];
      const double ur = cc[2 * k], ui = cc[2 * k + 1];
      for (int r = k + 1; r < n; r++) {
        cc[2 * r] -= lr[r] * ur - li[r] * ui;
        cc[2 * r + 1] -= lr[r] * ui + li[r] * ur;
      }
    }
  }
  /* back substitution, column by column: x_j = b_j / u_jj, then b_r −= u_rj x_j above it */
  for (int c = n; c < nc; c++) {
    double *x = col[c];
    for (int j = n; j-- > 0;) {
      const double *cj = col[j];
      const double br = x[2 * j], bi = x[2 * j + 1];
      const double xr = br * cj[2 * j] - bi * cj[2 * j + 1], xi = br * cj[2 * j + 1] + bi * cj[2 * j];
      x[2 * j] = xr;
      x[2 * j + 1] = xi;
      for (int r = 0; r < j; r++) {
        x[2 * r] -= cj[2 * r] * xr - cj[2 * r + 1] * xi;
        x[2 * r + 1] -= cj[2 * r] * xi + cj[2 * r + 1] * xr;
      }
    }
  }
  return 0;
}

/* √z for Re z > 0 (here z = ρω²/D and its root, arg z in (−π/2, 0]): t = √((|z| + Re z)/2),
 * √z = t + i Im z/(2t), with no cancellation for Re z > 0. The magnitudes (1e-8..1e4 for any
 * car body) need none of csqrt's scaling, which costs a hypot per call. */
static double complex principal_sqrt(double complex z) {
  const double x = creal(z), y = cimag(z);
  const double t = sqrt(0.5 * (sqrt(x * x + y * y) + x));
  return CMPLX(t, y / (2.0 * t));
}

EQTUNE_PER_FREQUENCY eqtune_status eqt_green_prepare_D(double L, double rho, double omega, double complex D,
                                     eqtune_green_freq *g, eqtune_error *err) {
  if (!(omega > 0.0) || !isfinite(omega))
    return eqtune_error_set(err, EQTUNE_EINVAL, "frequency must be finite and > 0, found %g Hz",
                            omega / TWO_PI);
  g->omega_rad_s = omega;
  g->length_m = L;
  g->D = D;
  /* κ⁴ = ρω²/D (eq. (11)); two principal square roots give the principal fourth root, with
   * arg κ in (−π/8, 0] because arg D is in [0, π/2). */
  g->kappa = principal_sqrt(principal_sqrt(rho * omega * omega / D));
  if (creal(g->kappa) * L > MAX_KAPPA_L)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "frequency %g Hz is too high for this body (kappa*L = %g > %g)",
                            omega / TWO_PI, creal(g->kappa) * L, MAX_KAPPA_L);
  const double complex k3 = g->kappa * g->kappa * g->kappa;
  g->c0 = -1.0 / (4.0 * k3 * D);

  /* Free-end conditions G'' = G''' = 0 at x = 0 and x = L, divided by κ² and κ³, for the
   * correction coefficients b = P E(ξ):
   *   (1)  b1 −   b2 + e b3 −    f b4 = −(E1 − iE2)      G''(0)
   *   (2) −b1 +  ib2 + e b3 −  i f b4 = −(E1 + E2)       G'''(0)
   *   (3) e b1 −  f b2 +  b3 −     b4 = −(E3 − iE4)      G''(L)
   *   (4) −e b1 + i f b2 + b3 −   i b4 =   E3 + E4        G'''(L)
   * with e = e^{−κL}, f = e^{−iκL}. The body's mirror symmetry splits it: with S = b1 + b3,
   * b2 + b4 and D = b1 − b3, b2 − b4, (1)±(3) and (2)∓(4) are two 2×2 systems,
   *   (1+e) S1 − (1+f) S2 = r1 + r3,   −(1−e) S1 + i(1−f) S2 = r2 − r4,
   *   (1−e) D1 − (1−f) D2 = r1 − r3,   −(1+e) D1 + i(1+f) D2 = r2 + r4,
   * solved in closed form. 1 − e and 1 − f are formed with expm1, so the small-κL end (low
   * frequency, where the system approaches the rigid-body singularity) keeps its digits. */
  const double a = creal(g->kappa) * L, b = cimag(g->kappa) * L; /* κL = a + ib, b <= 0 */
  /* e = e^{−a}(cos b − i sin b), f = e^{b}(cos a − i sin a), and 1 − e, 1 − f without
   * cancellation, from one exponential-type call per real argument and one sincos each (what
   * eqtune_exp_pair(κ, L) alone costs): 1 − e^{−a} is expm1 where the difference would cancel
   * (a < ln 2) and plain 1 − e^{−a} where it cannot lose more than a bit; e^{−a} is then
   * 1 + expm1(−a), exact to an ulp. Likewise for b. 1 − cos θ = 2 sin²(θ/2) is written
   * sin²θ / (1 + cos θ) where cos θ > 0 (near θ = 2πn, where 1 − cos θ cancels, sin θ keeps its
   * relative accuracy), else 1 − cos θ (no cancellation). */
  double ea, ema, eb, emb; /* e^{−a}, e^{−a} − 1, e^{b}, e^{b} − 1 */
  if (a < 0.6931471805599453) { ema = expm1(-a); ea = 1.0 + ema; }
  else { ea = exp(-a); ema = ea - 1.0; }
  if (b > -0.6931471805599453) { emb = expm1(b); eb = 1.0 + emb; }
  else { eb = exp(b); emb = eb - 1.0; }
  double sa, ca, sb, cb;
  eqtune_sincos(a, &sa, &ca);
  eqtune_sincos(b, &sb, &cb);
  const double vers_a = ca > 0.0 ? sa * sa / (1.0 + ca) : 1.0 - ca; /* 1 − cos a */
  const double vers_b = cb > 0.0 ? sb * sb / (1.0 + cb) : 1.0 - cb;
  const double complex e = CMPLX(ea * cb, -ea * sb), f = CMPLX(eb * ca, -eb * sa);
  g->eL = e;
  g->fL = f;
  /* 1 − e^{−a−ib} = (1 − e^{−a}) cos b + (1 − cos b) + i e^{−a} sin b; likewise 1 − f */
  const double complex one_minus_e = CMPLX(-ema * cb + vers_b, ea * sb);
  const double complex one_minus_f = CMPLX(-emb * ca + vers_a, eb * sa);
  const double complex one_plus_e = 2.0 - one_minus_e, one_plus_f = 2.0 - one_minus_f;
  const double complex det_S = eqtune_mul_i(one_plus_e * one_minus_f) - one_plus_f * one_minus_e;
  const double complex det_D = eqtune_mul_i(one_minus_e * one_plus_f) - one_minus_f * one_plus_e;
  if (det_S == 0.0 || det_D == 0.0 || !isfinite(creal(det_S * det_D)) || !isfinite(cimag(det_S * det_D)))
    return eqtune_error_set(err, EQTUNE_ENUMERIC,
                            "free-free boundary system is singular at %g Hz", omega / TWO_PI);
  /* The right-hand side is linear in E(ξ): r = R E with the columns
   *   E1: (−1, −1, 0, 0), E2: (i, −1, 0, 0), E3: (0, 0, −1, 1), E4: (0, 0, i, 1),
   * so (r1 + r3, r2 − r4) is (−1, −1) σ1 + (i, −1) σ2 and (r1 − r3, r2 + r4) is
   * (−1, −1) δ1 + (i, −1) δ2 (σ, δ as in green_internal.h). Solving the two 2×2 systems above
   * for these two right-hand sides gives the columns of Ps and Pd (Cramer's rule):
   *   Ps = [ −(i(1−f) + (1+f)), −2 ; −2, i(1−e) − (1+e) ] / det_S,
   *   Pd = [ −(i(1+f) + (1−f)), −2 ; −2, i(1+e) − (1−e) ] / det_D. */
  const double complex inv_S = 1.0 / det_S, inv_D = 1.0 / det_D;
  g->Ps[0][0] = -(eqtune_mul_i(one_minus_f) + one_plus_f) * inv_S;
  g->Ps[0][1] = g->Ps[1][0] = -2.0 * inv_S;
  g->Ps[1][1] = (eqtune_mul_i(one_minus_e) - one_plus_e) * inv_S;
  g->Pd[0][0] = -(eqtune_mul_i(one_plus_f) + one_minus_f) * inv_D;
  g->Pd[0][1] = g->Pd[1][0] = -2.0 * inv_D;
  g->Pd[1][1] = (eqtune_mul_i(one_plus_e) - one_minus_e) * inv_D;
  /* P itself (for eqt_green_eval): P E = ½ (Ps σ + Pd δ, Ps σ − Pd δ) for every E. */
  for (int r = 0; r < 2; r++) {
    for (int c = 0; c < 2; c++) {
      const double complex sum = 0.5 * (g->Ps[r][c] + g->Pd[r][c]), dif = 0.5 * (g->Ps[r][c] - g->Pd[r][c]);
      g->P[r][c] = sum;
      g->P[r][c + 2] = dif;
      g->P[r + 2][c] = dif;
      g->P[r + 2][c + 2] = sum;
    }
  }
  return EQTUNE_OK;
}

eqtune_status eqt_green_prepare(const eqtune_model *m, double omega, eqtune_green_freq *g,
                                   eqtune_error *err) {
  return eqt_green_prepare_D(m->vehicle.body.length_m, m->rho_kg_m, omega,
                                eqt_model_bending_stiffness(m, omega), g, err);
}

/* (base)^n for small integer n >= 0 */
static double complex cpowi(double complex base, int n) {
  double complex r = 1.0;
  for (int i = 0; i < n; i++) r *= base;
  return r;
}

double complex eqt_green_eval(const eqtune_green_freq *g, double x, double xi, int n) {
  const double complex k = g->kappa, ik = I * g->kappa;
  const double r = x - xi;
  double complex e1, e2;
  double complex inf_part;
  if (r >= 0.0) {
    eqtune_exp_pair(k, r, &e1, &e2);
    inf_part = cpowi(-k, n) * e1 + I * cpowi(-ik, n) * e2;
  } else {
    eqtune_exp_pair(k, -r, &e1, &e2);
    inf_part = cpowi(k, n) * e1 + I * cpowi(ik, n) * e2;
  }
  double complex Ex[4], Exi[4];
  eqtune_green_basis(g, x, Ex);
  eqtune_green_basis(g, xi, Exi);
  const double complex dn[4] = {cpowi(-k, n), cpowi(-ik, n), cpowi(k, n), cpowi(ik, n)};
  double complex corr = 0.0;
  for (int a = 0; a < 4; a++) {
    double complex b = 0.0;
    for (int c = 0; c < 4; c++) b += g->P[a][c] * Exi[c];
    corr += b * dn[a] * Ex[a];
  }
  return g->c0 * (inf_part + corr);
}

/* ---- the paper's form, a test oracle ----------------------------------------------------- */

double complex eqt_phi(int k, double complex z) {
  if (cabs(z) < 2.0) {
    /* φ_k(z) = Σ_j z^{4j+k−1} / (4j+k−1)!  (eq. (28) expanded): no cancellation for small z,
     * where cosh z − cos z loses every digit. */
    const double complex z4 = z * z * z * z;
    double complex term = cpowi(z, k - 1);
    double fact = 1.0;
    for (int i = 2; i <= k - 1; i++) fact *= i;
    term /= fact;
    double complex sum = term;
    for (int j = 1; j < 30; j++) {
      const int p = 4 * j + k - 1;
      term *= z4 / ((double)(p - 3) * (p - 2) * (p - 1) * p);
      sum += term;
      if (cabs(term) < 1e-18 * cabs(sum)) break;
    }
    return sum;
  }
  switch (k) {
  case 1: return 0.5 * (ccosh(z) + ccos(z));
  case 2: return 0.5 * (csinh(z) + csin(z));
  case 3: return 0.5 * (ccosh(z) - ccos(z));
  default: return 0.5 * (csinh(z) - csin(z));
  }
}

double complex eqt_green_paper_form(const eqtune_green_freq *g, double x, double xi) {
  const double complex k = g->kappa;
  const double L = g->length_m;
  const double complex pL2 = eqt_phi(2, k * L), pL3 = eqt_phi(3, k * L),
                       pL4 = eqt_phi(4, k * L);
  const double complex a1 = eqt_phi(1, k * (L - xi)), a2 = eqt_phi(2, k * (L - xi));
  /* φ3(L)² − φ4(L)φ2(L) = (1 − cosh κL cos κL)/2: the identity avoids subtracting two numbers
   * of size e^{2κL}/16. */
  const double complex den = 0.5 * (1.0 - ccosh(k * L) * ccos(k * L));
  const double complex N1 = (pL4 * a1 - a2 * pL3) / den;
  const double complex N2 = (pL2 * a2 - pL3 * a1) / den;
  const double complex step = x > xi ? eqt_phi(4, k * (x - xi)) : 0.0;
  return (step + eqt_phi(1, k * x) * N1 + eqt_phi(2, k * x) * N2) / (k * k * k * g->D);
}
