/* The free–free Green's function of the bare body at one frequency, in the decaying
 * exponential basis used by the solver (docs/model.md, "Green's function").
 *
 * G(x, ξ) = c0 [ e^{−κ|x−ξ|} + i e^{−iκ|x−ξ|} + E(x)ᵀ P E(ξ) ],   c0 = −1 / (4 κ³ D),
 * E(x) = ( e^{−κx}, e^{−iκx}, e^{−κ(L−x)}, e^{−iκ(L−x)} ).
 *
 * The first two terms are the infinite-beam Green's function (they carry the unit jump of
 * D·G''' at ξ); E(x)ᵀ P E(ξ) is the homogeneous correction that makes G'' = G''' = 0 at both
 * free ends. Every exponential has modulus <= 1 for Re κ > 0 >= Im κ, so nothing grows with κL
 * (unlike the cosh/sinh form of paper eq. (32)), and P depends on κL only.
 */
#ifndef EQTUNE_GREEN_INTERNAL_H
#define EQTUNE_GREEN_INTERNAL_H

#include <complex.h>
#include <math.h>

#include "eqtune/error.h"
#include "model/model_internal.h"

/* The per-frequency scalar code (Green's function, attachment system, its solve, the segment
 * coefficients) is compiled twice, for the x86-64 baseline and for AVX2, and the loader picks
 * one (GCC's target_clones, an ifunc): the three-operand VEX forms and the wider
 * auto-vectorised loops make the envelope about 10 % faster per frequency (docs/performance.md).
 * No FMA is enabled (and -ffp-contract=off holds), so both clones do the same IEEE operations in
 * the same order: the same bytes on every x86-64. The attribute goes on the definitions only.
 * Not with Clang (with 14, calls between clones in different files returned garbage here) and
 * not under the sanitizers, whose run-time must start before any ifunc resolver runs.
 * -DEQTUNE_CLONES=OFF (CMake) builds the baseline only: CI compares its output with the default
 * build's, byte for byte. */
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(EQTUNE_NO_CLONES)
#define EQTUNE_PER_FREQUENCY __attribute__((target_clones("avx2", "default")))
#else
#define EQTUNE_PER_FREQUENCY
#endif

typedef struct {
  double omega_rad_s;
  double length_m;
  double complex D;       /* complex bending stiffness D(ω), N·m² */
  double complex kappa;   /* κ = (ρω²/D)^{1/4}, principal root: Re κ > 0, Im κ <= 0 */
  double complex c0;      /* −1/(4κ³D), m/N */
  double complex P[4][4]; /* boundary correction, symmetric */
  /* The same correction split by the body's mirror symmetry: with σ = (E1 + E3, E2 + E4) and
   * δ = (E1 − E3, E2 − E4), P E = ½ (Ps σ + Pd δ, Ps σ − Pd δ) (rows 1, 2 then 3, 4), so one
   * product P E costs 8 complex multiplications instead of 16. */
  double complex Ps[2][2], Pd[2][2];
  double complex eL, fL;  /* e^{−κL}, e^{−iκL} */
} eqtune_green_freq;

/* P·E through the split form above (E, PE: 4 entries each). */
static inline void eqtune_green_apply_P(const eqtune_green_freq *g, const double complex E[4],
                                        double complex PE[4]) {
  const double complex s1 = E[0] + E[2], s2 = E[1] + E[3], d1 = E[0] - E[2], d2 = E[1] - E[3];
  const double complex ps1 = g->Ps[0][0] * s1 + g->Ps[0][1] * s2, ps2 = g->Ps[1][0] * s1 + g->Ps[1][1] * s2;
  const double complex pd1 = g->Pd[0][0] * d1 + g->Pd[0][1] * d2, pd2 = g->Pd[1][0] * d1 + g->Pd[1][1] * d2;
  PE[0] = 0.5 * (ps1 + pd1);
  PE[1] = 0.5 * (ps2 + pd2);
  PE[2] = 0.5 * (ps1 - pd1);
  PE[3] = 0.5 * (ps2 - pd2);
}

/* i·z without a multiplication: C's I * z multiplies by (0, 1) in full (0·x is not folded,
 * for the sake of NaN and −0), 4 multiplications for nothing in the hot loops. */
static inline double complex eqtune_mul_i(double complex z) { return CMPLX(-cimag(z), creal(z)); }

/* sin x and cos x for |x| <= 0.25 by their Taylor polynomials (Horner): the first omitted terms
 * are below 1e-17 relative, so both are within an ulp, like libm's, at a third of the cost of a
 * sincos call (~110 instructions with glibc). Im(κ)·d is this small for every realistic damping
 * (|Im κ| / Re κ = tan(arg D / 4) <= 0.02 for loss factors up to 0.08). */
static inline void eqtune_sincos_small(double x, double *s, double *c) {
  const double x2 = x * x;
  *s = x + x * x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800)))));
  *c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 +
                   x2 * (-1.0 / 3628800 + x2 * (1.0 / 479001600))))));
}

static inline void eqtune_sincos(double x, double *s, double *c) {
  if (fabs(x) <= 0.25) {
    eqtune_sincos_small(x, s, c);
  } else {
    *s = sin(x);
    *c = cos(x);
  }
}

/* e^{−κd} and e^{−iκd} (two real exp and two sincos, one of them usually the polynomial). */
static inline void eqtune_exp_pair(double complex kappa, double d, double complex *e_real_arg,
                                   double complex *e_imag_arg) {
  const double a = creal(kappa) * d, b = cimag(kappa) * d;
  /* −κd = −a − ib ; −iκd = b − ia */
  const double ea = exp(-a), eb = exp(b);
  double sa, ca, sb, cb;
  eqtune_sincos(a, &sa, &ca);
  eqtune_sincos(b, &sb, &cb);
  *e_real_arg = CMPLX(ea * cb, -ea * sb);
  *e_imag_arg = CMPLX(eb * ca, -eb * sa);
}

/* The basis vector E(x). The waves from the right end are e^{−κL}/e^{−κx}: one exponential
 * pair instead of two, exact in relative terms (κL <= 300 keeps both far from underflow). */
static inline void eqtune_green_basis(const eqtune_green_freq *g, double x, double complex E[4]) {
  eqtune_exp_pair(g->kappa, x, &E[0], &E[1]);
  E[2] = g->eL / E[0];
  E[3] = g->fL / E[1];
}

/* Solve the dense complex system M X = B in place (column-major, n x n, nrhs right-hand sides,
 * leading dimensions n). Small systems (n <= EQTUNE_SMALL_SOLVE_MAX) use Gaussian elimination
 * with partial pivoting written here: LAPACK's zgesv spends most of its time in the recursion
 * and BLAS-3 calls of zgetrf2 at n = 4..8, measured at ~40 % of the whole per-frequency cost.
 * Larger systems go to LAPACK's zgesv. Returns 0, or k > 0 if the pivot of column k is zero (−1:
 * more than EQTUNE_SMALL_SOLVE_MAX right-hand sides on the small path).
 * `ipiv` needs n entries. */
enum { EQTUNE_SMALL_SOLVE_MAX = 16 };
int eqt_dense_solve(int n, int nrhs, double complex *M, double complex *B, int *ipiv);

/* Prepare the Green's function of `model`'s body at ω > 0 (one 4x4 LAPACK solve). */
eqtune_status eqt_green_prepare(const eqtune_model *model, double omega_rad_s,
                                   eqtune_green_freq *g, eqtune_error *err);

/* Same for an arbitrary complex bending stiffness (used for the undamped system). */
eqtune_status eqt_green_prepare_D(double length_m, double rho_kg_m, double omega_rad_s,
                                     double complex D, eqtune_green_freq *g, eqtune_error *err);

/* d^n G / dx^n (x, ξ), n = 0..3. At x = ξ the right-hand limit is returned. */
double complex eqt_green_eval(const eqtune_green_freq *g, double x, double xi, int n);

/* The paper's closed form, eq. (32) with errata 2 and 3, with the φ functions evaluated by
 * their series for small arguments. Accurate while cosh κL is moderate; a test oracle. */
double complex eqt_green_paper_form(const eqtune_green_freq *g, double x, double xi);

/* φ1..φ4 of paper eq. (28) at complex z (k = 1..4), series for |z| < 2. */
double complex eqt_phi(int k, double complex z);

#endif
