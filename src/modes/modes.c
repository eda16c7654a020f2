/* Undamped natural frequencies: roots of the characteristic function of the undamped
 * Green's-function system (interface spec §1 "modes").
 *
 * With every damper and the body damping removed, κ is real and the attachment system
 * (I − G T) Z = G C of solver.c has real coefficients. Its determinant has poles where G or T
 * do: at the free–free frequencies of the bare body (zeros of 1 − cosh κL cos κL, where G has
 * a simple pole of rank one), at each elastic unit's own frequency (k − mω² = 0) and at the
 * bogie frame's frequency on its springs (k_s + 2k_p − m_b ω² = 0). Multiplying by these pole
 * factors gives a continuous real function
 *     χ(ω) = det(I − G T) · ½(1 − cosh κL cos κL) · Π_j (1 − m_j ω²/k_j) · (1 − m_b ω²/(k_s+2k_p))²
 * whose zeros are the natural frequencies (a pole that does not appear in the determinant,
 * e.g. a unit at a node of a body mode, marks a mode in which that part moves alone: a true
 * natural frequency too).
 *
 * Roots are bracketed with the finite-element eigenvalues (src/fe/, an independent model accurate
 * to ~1e-8 at 100 elements): the k-th root lies between the midpoints to its neighbours, which
 * separates even the near-double bogie modes (7.003/7.006 Hz in Table 2). Each root is then
 * polished with Brent's zeroin to 1e-13 relative. On the high modes, where the FE values
 * are less accurate than the spacing of the modes, the root is the first sign change above the
 * previous root (see the loop). The FE value is kept only when χ shows no sign change at all
 * (an even-multiplicity root); that has not been seen in practice.
 *
 * The Green's function is evaluated only up to κL = 300 (green.c: beyond it e^{κL} nears the
 * double range), i.e. up to a frequency set by the body alone (solver_limit_Hz). The modes
 * above it are not computed: asked for more, eqtune_modes returns those below the limit (the
 * header's min(count, available)), and the caller can tell by *found < count.
 */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/fe.h"
#include "eqtune/modes.h"
#include "solver/solver_internal.h"

static const double TWO_PI = 6.283185307179586476925286766559;

/* The solver's limit κL <= MAX_KAPPA_L (green.c, which refuses a frequency beyond it) as a
 * frequency of the undamped body: κ = (ρω²/EI)^{1/4}, so ω = (κL/L)² √(EI/ρ). A hair below the
 * exact value, so that a bracket ending there is still accepted by green.c's test. */
static const double SOLVER_MAX_KAPPA_L = 300.0;

static double solver_limit_Hz(const eqtune_body *b) {
  const double rho = b->mass_kg / b->length_m;
  const double kappa = SOLVER_MAX_KAPPA_L / b->length_m;
  return kappa * kappa * sqrt(b->bending_stiffness_Nm2 / rho) / TWO_PI * (1.0 - 1e-9);
}

/* Element count of the FE model used to bracket the roots. */
enum { MODES_FE_ELEMENTS = 100 };

typedef struct {
  eqtune_solver *solver;
  eqtune_error *err;
  eqtune_status status;
} chi_ctx;

static double chi(chi_ctx *c, double f_Hz) {
  eqtune_solver *s = c->solver;
  const double omega = TWO_PI * f_Hz, w2 = omega * omega;
  eqtune_status st = eqt_solver_prepare_attachments(s, omega, 1, c->err);
  if (st != EQTUNE_OK) {
    c->status = st;
    return NAN;
  }
  s->have_solution = 0; /* the attachment state now holds the undamped system */
  const lapack_int A = (lapack_int)s->A;
  lapack_int info = LAPACKE_zgetrf_work(LAPACK_COL_MAJOR, A, A, (lapack_complex_double *)s->system,
                                        A, (lapack_int *)s->ipiv);
  double complex det = 1.0;
  if (info == 0) {
    for (lapack_int k = 0; k < A; k++) {
      det *= s->system[k + (size_t)A * k];
      if (s->ipiv[k] != k + 1) det = -det;
    }
  } else {
    det = 0.0; /* exactly singular: a root */
  }
  const eqtune_vehicle *v = &s->model->vehicle;
  const double kL = creal(s->green.kappa) * v->body.length_m;
  double factor = 0.5 * (1.0 - cosh(kL) * cos(kL));
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    const double wj = TWO_PI * e->frequency_Hz;
    factor *= 1.0 - w2 / (wj * wj);
  }
  const eqtune_bogies *b = &v->bogies;
  const double bogie = 1.0 - b->mass_kg * w2 / (b->secondary.stiffness_N_m + 2.0 * b->primary.stiffness_N_m);
  return creal(det) * factor * bogie * bogie;
}

/* Brent's zeroin (R. P. Brent, 1973, ch. 4) on [a, b] with f(a)·f(b) < 0. */
static double zeroin(chi_ctx *c, double a, double b, double fa, double fb) {
  double cc = a, fc = fa, d = b - a, e = d;
  for (int iter = 0; iter < 200 && c->status == EQTUNE_OK; iter++) {
    if ((fb > 0) == (fc > 0)) { cc = a; fc = fa; d = e = b - a; }
    if (fabs(fc) < fabs(fb)) { a = b; b = cc; cc = a; fa = fb; fb = fc; fc = fa; }
    const double tol = 2.0 * 1e-16 * fabs(b) + 1e-13 * fabs(b);
    const double m = 0.5 * (cc - b);
    if (fabs(m) <= tol || fb == 0.0) return b;
    if (fabs(e) >= tol && fabs(fa) > fabs(fb)) {
      double p, q, r, s = fb / fa;
      if (a == cc) {
        p = 2.0 * m * s; q = 1.0 - s;
      } else {
        q = fa / fc; r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q; else p = -p;
      if (2.0 * p < 3.0 * m * q - fabs(tol * q) && p < fabs(0.5 * e * q)) {
        e = d; d = p / q;
      } else {
        d = m; e = m;
      }
    } else {
      d = m; e = m;
    }
    a = b; fa = fb;
    b += fabs(d) > tol ? d : (m > 0 ? tol : -tol);
    fb = chi(c, b);
  }
  return b;
}

/* The first sign change of chi on [a, b], looked for on `parts` equal steps and polished with
 * zeroin. Returns 1 and sets *root when there is one. */
static int first_root(chi_ctx *c, double a, double b, int parts, double *root) {
  double x0 = a, f0 = chi(c, a);
  for (int p = 1; p <= parts && c->status == EQTUNE_OK; p++) {
    const double x1 = p == parts ? b : a + (b - a) * p / parts, f1 = chi(c, x1);
    if (c->status != EQTUNE_OK) break;
    if ((f0 > 0) != (f1 > 0)) {
      *root = zeroin(c, x0, x1, f0, f1);
      return c->status == EQTUNE_OK;
    }
    x0 = x1;
    f0 = f1;
  }
  return 0;
}

/* FE eigenvalues for the brackets. The FE mesh refuses attachments closer than a few mm (its
 * elements would be too short to converge, fe.h); the brackets do not need that precision, so
 * such a vehicle is bracketed with its close units moved onto their neighbour (by at most
 * 1e-3 L, which moves the frequencies far less than the distance between them). */
static eqtune_status fe_brackets(const eqtune_model *model, size_t count, double *fe,
                                 size_t *n_fe, eqtune_error *err) {
  eqtune_status st = eqtune_fe_modes(model, MODES_FE_ELEMENTS, count, fe, n_fe, err);
  if (st != EQTUNE_EINVAL) return st;
  const eqtune_vehicle *v = &model->vehicle;
  eqtune_equipment *eq = malloc((v->equipment_count ? v->equipment_count : 1) * sizeof *eq);
  if (!eq) return eqtune_error_set(err, EQTUNE_ENOMEM, "modes: out of memory");
  if (v->equipment_count) memcpy(eq, v->equipment, v->equipment_count * sizeof *eq);
  const double snap = 1e-3 * v->body.length_m;
  for (size_t j = 0; j < v->equipment_count; j++) {
    for (size_t a = 0; a < EQTUNE_BOGIE_COUNT + j; a++) {
      const double xa = a < EQTUNE_BOGIE_COUNT ? v->bogies.positions_m[a] : eq[a - EQTUNE_BOGIE_COUNT].position_m;
      if (fabs(eq[j].position_m - xa) < snap) {
        eq[j].position_m = xa;
        break;
      }
    }
  }
  eqtune_vehicle snapped = *v;
  snapped.equipment = eq;
  eqtune_model *m2 = NULL;
  st = eqtune_model_create(&snapped, &m2, err);
  if (st == EQTUNE_OK) st = eqtune_fe_modes(m2, MODES_FE_ELEMENTS, count, fe, n_fe, err);
  eqtune_model_destroy(m2);
  free(eq);
  return st;
}

eqtune_status eqtune_modes(const eqtune_model *model, size_t count, double max_Hz,
                           double *freq, size_t *found, eqtune_error *err) {
  if (!model || !found || (count && !freq))
    return eqtune_error_set(err, EQTUNE_EINVAL, "modes: NULL argument");
  *found = 0;
  if (count == 0) return EQTUNE_OK;
  double *fe = malloc((count + 1) * sizeof *fe);
  if (!fe) return eqtune_error_set(err, EQTUNE_ENOMEM, "modes: out of memory");
  size_t n_fe = 0;
  eqtune_status st = fe_brackets(model, count + 1, fe, &n_fe, err);
  eqtune_solver *s = NULL;
  if (st == EQTUNE_OK) st = eqtune_solver_create(model, 0, NULL, &s, err);
  if (st != EQTUNE_OK) {
    free(fe);
    return st;
  }
  chi_ctx c = {.solver = s, .err = err, .status = EQTUNE_OK};
  const double limit = solver_limit_Hz(&model->vehicle.body);
  size_t n = 0;
  for (size_t k = 0; k < n_fe && n < count && c.status == EQTUNE_OK; k++) {
    const double fk = fe[k];
    if (!(fk > 0.0)) continue;
    if (max_Hz > 0.0 && fk > max_Hz * (1.0 + 1e-6)) break;
    if (fk >= limit) {
      /* The FE value is at or beyond the solver's limit, but being an upper bound it can still
       * belong to a root below it: take the first sign change between the previous root and
       * the limit, if any; else the modes from here on are beyond the solver (not available). */
      double root;
      if (n == 0 || !first_root(&c, freq[n - 1] * (1.0 + 1e-9), limit, 64, &root)) break;
      if (max_Hz > 0.0 && root > max_Hz) break;
      freq[n++] = root;
      continue;
    }
    /* bracket: the midpoints to the neighbours, at most ±1e-3 relative, and below the limit */
    double lo = fk * (1.0 - 1e-3), hi = fk * (1.0 + 1e-3);
    if (k > 0 && fe[k - 1] > 0.0) lo = fmax(lo, 0.5 * (fe[k - 1] + fk));
    if (k + 1 < n_fe) hi = fmin(hi, 0.5 * (fk + fe[k + 1]));
    hi = fmin(hi, limit);
    double root = fk;
    int got = 0;
    if (n > 0) {
      /* The FE frequencies are upper bounds (Rayleigh-Ritz) whose error grows with the mode:
       * ~1 % at mode 60 of the 100 elements, as much as the spacing of the modes there, so the
       * k-th root can lie below the FE bracket. Look first between the previous root and the
       * bracket: the first sign change above the previous root is the next root. */
      const double a = freq[n - 1] * (1.0 + 1e-9);
      if (lo > a) got = first_root(&c, a, lo, 32, &root);
      else lo = a;
      if (!got && !(hi > lo)) hi = fmin(lo * (1.0 + 1e-3), limit);
    }
    if (c.status != EQTUNE_OK) break;
    double flo = got ? 0.0 : chi(&c, lo), fhi = got ? 0.0 : chi(&c, hi);
    if (c.status != EQTUNE_OK) break;
    if (got) {
      /* found below the bracket */
    } else if ((flo > 0) != (fhi > 0)) {
      root = zeroin(&c, lo, hi, flo, fhi);
    } else {
      /* no sign change over the bracket: look inside it */
      const int parts = 64;
      double a = lo, fa = flo;
      for (int p = 1; p <= parts && c.status == EQTUNE_OK; p++) {
        const double b = lo + (hi - lo) * p / parts, fb = chi(&c, b);
        if ((fa > 0) != (fb > 0)) {
          root = zeroin(&c, a, b, fa, fb);
          break;
        }
        a = b;
        fa = fb;
      }
    }
    if (max_Hz > 0.0 && root > max_Hz) break;
    freq[n++] = root;
  }
  st = c.status;
  eqtune_solver_destroy(s);
  free(fe);
  if (st != EQTUNE_OK) return st;
  /* roots are ascending because their brackets are */
  *found = n;
  return EQTUNE_OK;
}
