/* The harmonic solve of the FE model (fe_mesh.h for the formulation) and the FE object
 * (include/eqtune/fe.h).
 *
 * FRF solve. In (q, f) the system is banded plus two dense rows and columns (rigid-body
 * inertia couples every node). Rather than give up the banded solver, the plain banded LU of
 * S(ω) is the preconditioner and the residual is evaluated in (q, f):
 *     r = F − (D/EI)·K f − Q (R q + f),   Q = suspensions + iω dampers − ω² masses,
 *     (q, f) += split(S̃⁻¹ r).
 * The residual has no cancellation of the EI/h³ kind; each correction gains the plain LU's
 * error (3e-7 at 100 elements, 6e-4 at 800, at worst), so 2–3 corrections at 100 elements and
 * 5–6 at 800 reach round-off. Cost: O(N) per correction. (A Schur complement on the flexible
 * block would also be O(N), but that block is singular at the pinned–pinned frequencies of
 * the body, 4.6 and 18 Hz, inside the band; the full banded LU with partial pivoting is
 * singular only at an undamped resonance of the vehicle itself.)
 * LAPACK zgbtrf/zgbtrs: S(ω) is complex symmetric (not Hermitian, so no Cholesky) and LAPACK
 * has no complex-symmetric banded solver; partial pivoting copes with the indefinite matrix
 * above the first resonance; O(N·kl²) per frequency instead of the dense O(N³).
 *
 */
#include "fe/fe_internal.h"

#include <complex.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fe/fe_mesh.h"

static const double TWO_PI = 6.283185307179586476925286766559;
static const size_t MAX_ELEMENTS = 1000000;

struct eqtune_fe {
  const eqtune_model *model;
  eqtune_fe_options opt;
  fe_mesh mesh;
  size_t ldab;
  double complex *ab;      /* [ldab·n] band LU */
  lapack_int *ipiv;        /* [n] */
  double complex *F;       /* [n] load */
  double complex *u;       /* [n] physical solution */
  double complex *xf;      /* [n] flexible part f (0 at both end w's) and the units' DOFs */
  double complex *r;       /* [n] residual / correction */
  double complex q[2];     /* rigid-body coordinates: w_0, w_N */
  int solved;              /* u holds the solution at solved_omega */
  double solved_omega;
  int last_refinements;
};

/* ---- operators ---------------------------------------------------------------------------- */

/* y += alpha · (Σ_e A_e) x for the element matrices `mat` (the mass me). */
static void body_apply(const fe_mesh *m, const double *mat, double complex alpha,
                       const double complex *x, double complex *y) {
  size_t idx[4];
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    const double *A = &mat[16 * e];
    fe_element_dofs(m, e, idx);
    const double complex xe[4] = {x[idx[0]], x[idx[1]], x[idx[2]], x[idx[3]]};
    for (int a = 0; a < 4; a++) {
      double complex s = 0.0;
      for (int b = 0; b < 4; b++) s += A[a + 4 * b] * xe[b];
      y[idx[a]] += alpha * s;
    }
  }
}

/* y += alpha · K x for the bending stiffness K (EI, not D), evaluated element by element from
 * the deformations rather than as a matrix–vector product. Element e has the chord slope
 * ψ = (w2 − w1)/h and the end rotations relative to the chord p1 = θ1 − ψ, p2 = θ2 − ψ; its
 * strain energy is (2EI/h)(p1² + p1p2 + p2²), so its end moments are M1 = (2EI/h)(2p1 + p2),
 * M2 = (2EI/h)(p1 + 2p2) and its end shear V = (M1 + M2)/h, giving the nodal forces
 * (V, M1, −V, M2) — identical to K_e x_e in exact arithmetic (K_e = BᵀkB). In floating point
 * they differ in the way that matters: (V, M1, −V, M2) is in equilibrium by construction,
 * so its round-off is eps times the actual internal forces, EI w'' and EI w''', and it has no
 * component along the rigid-body modes beyond that. K_e x_e instead rounds terms of size
 * (EI/h³)|x| that cancel, and that noise, projected on the rigid-body modes, is held only by
 * the suspension: it sets a floor ~eps·(EI/h³)/k_s on the refined solution (with K_e x_e here
 * the corrections stalled at 3e-10 of the response at 400 elements and 2e-9 at 800). */
static void bending_apply(const fe_mesh *m, double complex alpha, const double complex *x,
                          double complex *y) {
  const double inv_s = 1.0 / m->s;
  size_t idx[4];
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    const double h = m->x[e + 1] - m->x[e], c = 2.0 * m->EI / h;
    fe_element_dofs(m, e, idx);
    const double complex psi = (x[idx[2]] - x[idx[0]]) / h;
    const double complex p1 = x[idx[1]] * inv_s - psi, p2 = x[idx[3]] * inv_s - psi;
    const double complex M1 = c * (2.0 * p1 + p2), M2 = c * (p1 + 2.0 * p2);
    const double complex V = (M1 + M2) / h;
    y[idx[0]] += alpha * V;
    y[idx[1]] += alpha * (M1 * inv_s);
    y[idx[2]] -= alpha * V;
    y[idx[3]] += alpha * (M2 * inv_s);
  }
}

/* y += alpha · Q u: the attachments' springs, dampers and masses at circular frequency omega
 * (paper eqs. (2)–(5) moved to the left-hand side). */
static void attachments_apply(const fe_mesh *m, double omega, double alpha,
                              const double complex *u, double complex *y) {
  const double w2 = omega * omega;
  for (size_t a = 0; a < m->att_count; a++) {
    const fe_attachment *t = &m->att[a];
    const size_t b = m->dof[t->node];
    if (t->kind == FE_RIGID) {
      y[b] += alpha * (-w2 * t->m_kg) * u[b];
      continue;
    }
    const size_t d = t->dof;
    const double complex z = CMPLX(t->k, omega * t->c);
    const double complex zg = CMPLX(t->kg - w2 * t->m_kg, omega * t->cg);
    y[b] += alpha * (z * (u[b] - u[d]));
    y[d] += alpha * (z * (u[d] - u[b]) + zg * u[d]);
  }
}

/* LAPACK band storage (column-major, kl sub- and ku super-diagonals, kl extra rows for the
 * LU fill): A(i, j) at ab[kl + ku + i − j + j·ldab]. */
static inline void band_add(double complex *ab, size_t ldab, size_t kl, size_t i, size_t j,
                            double complex v) {
  ab[2 * kl + i - j + j * ldab] += v;
}

/* S(ω) = (D/EI) K + Q, Q = −ω² M + attachments, into band storage. */
static void assemble_band(const fe_mesh *m, double omega, double complex d_ratio,
                          double complex *ab, size_t ldab) {
  const size_t kl = m->kl;
  const double w2 = omega * omega;
  memset(ab, 0, ldab * m->n * sizeof *ab);
  size_t idx[4];
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    const double *K = &m->ke[16 * e], *M = &m->me[16 * e];
    fe_element_dofs(m, e, idx);
    for (int a = 0; a < 4; a++)
      for (int b = 0; b < 4; b++)
        band_add(ab, ldab, kl, idx[a], idx[b], d_ratio * K[a + 4 * b] - w2 * M[a + 4 * b]);
  }
  for (size_t a = 0; a < m->att_count; a++) {
    const fe_attachment *t = &m->att[a];
    const size_t b = m->dof[t->node];
    if (t->kind == FE_RIGID) {
      band_add(ab, ldab, kl, b, b, -w2 * t->m_kg);
      continue;
    }
    const size_t d = t->dof;
    const double complex z = CMPLX(t->k, omega * t->c);
    const double complex zg = CMPLX(t->kg - w2 * t->m_kg, omega * t->cg);
    band_add(ab, ldab, kl, b, b, z);
    band_add(ab, ldab, kl, b, d, -z);
    band_add(ab, ldab, kl, d, b, -z);
    band_add(ab, ldab, kl, d, d, z + zg);
  }
}

/* The load per unit track amplitude: each primary suspension pushes its bogie with
 * (k_p + iωc_p) times its wheelset's motion e^{−iωτ} (paper eq. (4) with eqs. (23)–(25)). */
static void fe_load(const eqtune_model *model, const fe_mesh *m, double omega,
                    double complex *F) {
  const eqtune_bogies *b = &model->vehicle.bogies;
  memset(F, 0, m->n * sizeof *F);
  const double complex zp = CMPLX(b->primary.stiffness_N_m, omega * b->primary.damping_Ns_m);
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++)
    F[m->att[i].dof] = zp * eqt_model_bogie_input(model, i, omega);
}

/* ---- floating frame ----------------------------------------------------------------------- */

/* u = R q + f. R: w = q0 (1 − ξ) + q1 ξ, ϑ = s (q1 − q0) / L, ξ = x / L; the units' DOFs
 * are not part of the body and pass through. */
static void to_physical(const fe_mesh *m, const double complex *f, const double complex q[2],
                        double complex *u) {
  memcpy(u, f, m->n * sizeof *u);
  const double complex slope = (q[1] - q[0]) * (m->s / m->L);
  for (size_t i = 0; i < m->nodes; i++) {
    const double xi = m->x[i] / m->L;
    u[m->dof[i]] += q[0] * (1.0 - xi) + q[1] * xi;
    u[m->dof[i] + 1] += slope;
  }
}

/* The inverse: (q, f) from u, f exactly 0 at both end displacements. */
static void split_add(const fe_mesh *m, const double complex *du, double complex *f,
                      double complex q[2]) {
  const size_t w0 = m->dof[0], wN = m->dof[m->nodes - 1];
  const double complex q0 = du[w0], q1 = du[wN];
  const double complex slope = (q1 - q0) * (m->s / m->L);
  for (size_t k = 0; k < m->n; k++) f[k] += du[k];
  for (size_t i = 0; i < m->nodes; i++) {
    const double xi = m->x[i] / m->L;
    f[m->dof[i]] -= q0 * (1.0 - xi) + q1 * xi;
    f[m->dof[i] + 1] -= slope;
  }
  f[w0] = 0.0;
  f[wN] = 0.0;
  q[0] += q0;
  q[1] += q1;
}

static double max_abs(const double complex *v, size_t n) {
  double a = 0.0;
  for (size_t k = 0; k < n; k++) {
    const double t = cabs(v[k]);
    if (!(t <= a)) a = t; /* also propagates NaN */
  }
  return a;
}

/* Solve S(ω) u = F into fe->u (see the header comment: banded LU, then corrections with the
 * residual in floating-frame coordinates). */
static eqtune_status fe_solve(eqtune_fe *fe, double omega, eqtune_error *err) {
  if (fe->solved && fe->solved_omega == omega) return EQTUNE_OK;
  fe->solved = 0;
  const fe_mesh *m = &fe->mesh;
  const size_t n = m->n, kl = m->kl;
  const double complex d_ratio =
      eqt_model_bending_stiffness(fe->model, omega) / m->EI; /* K(ω) = (D/EI) K_EI */
  assemble_band(m, omega, d_ratio, fe->ab, fe->ldab);
  lapack_int info = LAPACKE_zgbtrf_work(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)n,
                                        (lapack_int)kl, (lapack_int)kl, fe->ab,
                                        (lapack_int)fe->ldab, fe->ipiv);
  if (info < 0)
    return eqtune_error_set(err, EQTUNE_ELAPACK, "fe: zgbtrf rejected argument %d",
                            (int)-info);
  if (info > 0)
    return eqtune_error_set(err, EQTUNE_ENUMERIC,
                            "fe: the system is singular at %.17g Hz (undamped resonance)",
                            omega / TWO_PI);
  fe_load(fe->model, m, omega, fe->F);

  if (!fe->opt.floating_frame) {
    memcpy(fe->u, fe->F, n * sizeof *fe->u);
    info = LAPACKE_zgbtrs_work(LAPACK_COL_MAJOR, 'N', (lapack_int)n, (lapack_int)kl,
                               (lapack_int)kl, 1, fe->ab, (lapack_int)fe->ldab, fe->ipiv, fe->u,
                               (lapack_int)n);
    if (info != 0)
      return eqtune_error_set(err, EQTUNE_ELAPACK, "fe: zgbtrs rejected argument %d",
                              (int)-info);
    if (!isfinite(max_abs(fe->u, n)))
      return eqtune_error_set(err, EQTUNE_ENUMERIC, "fe: non-finite response at %.17g Hz",
                              omega / TWO_PI);
    fe->last_refinements = 0;
    fe->solved_omega = omega;
    fe->solved = 1;
    return EQTUNE_OK;
  }

  /* (q, f) = 0, residual = F; then correct until the correction is at round-off level. */
  memset(fe->xf, 0, n * sizeof *fe->xf);
  fe->q[0] = fe->q[1] = 0.0;
  memcpy(fe->r, fe->F, n * sizeof *fe->r);
  double previous = INFINITY, last = INFINITY, size = 0.0;
  int it;
  for (it = 0;; it++) {
    info = LAPACKE_zgbtrs_work(LAPACK_COL_MAJOR, 'N', (lapack_int)n, (lapack_int)kl,
                               (lapack_int)kl, 1, fe->ab, (lapack_int)fe->ldab, fe->ipiv, fe->r,
                               (lapack_int)n);
    if (info != 0)
      return eqtune_error_set(err, EQTUNE_ELAPACK, "fe: zgbtrs rejected argument %d",
                              (int)-info);
    last = max_abs(fe->r, n);
    split_add(m, fe->r, fe->xf, fe->q);
    to_physical(m, fe->xf, fe->q, fe->u);
    size = max_abs(fe->u, n);
    if (!isfinite(size) || !isfinite(last))
      return eqtune_error_set(err, EQTUNE_ENUMERIC, "fe: non-finite response at %.17g Hz",
                              omega / TWO_PI);
    /* Done when the correction is at round-off level, or stops shrinking (round-off floor).
     * Each correction gains the preconditioner's error, ~3e-7 at 100 elements and 6e-4 at
     * 800 near the bounce resonance (measured), so this takes 2–3 corrections at 100
     * elements and 5–6 at 800. */
    if (last <= 16.0 * DBL_EPSILON * size || last > 0.5 * previous ||
        it >= fe->opt.max_refinements)
      break;
    previous = last;
    /* r = F − (D/EI) K f − Q u: K never sees the rigid-body part q. */
    memcpy(fe->r, fe->F, n * sizeof *fe->r);
    bending_apply(m, -d_ratio, fe->xf, fe->r);
    body_apply(m, m->me, omega * omega, fe->u, fe->r);
    attachments_apply(m, omega, -1.0, fe->u, fe->r);
  }
  /* A last correction above 1e-10 of the response means the preconditioner no longer
   * contracts (a mesh far finer than double precision supports; measured: fine up to 4000
   * elements on the Table 2 vehicle, failing at some frequencies at 6400). */
  if (it > 0 && last > 1e-10 * size)
    return eqtune_error_set(err, EQTUNE_ENUMERIC,
                            "fe: iterative refinement did not converge at %.17g Hz (last "
                            "correction %.3g of the response); use fewer elements",
                            omega / TWO_PI, last / size);
  fe->last_refinements = it;
  fe->solved_omega = omega;
  fe->solved = 1;
  return EQTUNE_OK;
}

/* ---- public API ------------------------------------------------------------------------- */

eqtune_fe_options eqt_fe_options_default(void) {
  eqtune_fe_options o;
  o.floating_frame = 1;
  o.scale_rotations = 1;
  o.max_refinements = 20;
  return o;
}

void eqtune_fe_destroy(eqtune_fe *fe) {
  if (!fe) return;
  fe_mesh_free(&fe->mesh);
  free(fe->ab);
  free(fe->ipiv);
  free(fe->F);
  free(fe->u);
  free(fe->xf);
  free(fe->r);
  free(fe);
}

eqtune_status eqt_fe_create_with(const eqtune_model *model, size_t target, size_t E,
                                    const double *extra, const eqtune_fe_options *options,
                                    eqtune_fe **out, eqtune_error *err) {
  if (!model || !out || (E && !extra))
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: NULL argument");
  const double L = model->vehicle.body.length_m;
  if (target < 1 || target > MAX_ELEMENTS)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "fe: element count target %zu out of range (expected 1..%zu)",
                            target, MAX_ELEMENTS);
  if (E > MAX_ELEMENTS)
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: %zu extra nodes (expected at most %zu)", E,
                            MAX_ELEMENTS);
  for (size_t e = 0; e < E; e++)
    if (!(extra[e] >= 0.0 && extra[e] <= L))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "fe: extra node %.17g m is off the body (expected 0 <= x <= %.17g m)",
                              extra[e], L);
  const eqtune_fe_options opt = options ? *options : eqt_fe_options_default();
  if (opt.max_refinements < 0)
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: max_refinements %d < 0",
                            opt.max_refinements);
  eqtune_fe *fe = calloc(1, sizeof *fe);
  if (!fe) return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory");
  fe->model = model;
  fe->opt = opt;
  eqtune_status st = fe_mesh_build_vehicle(model, target, E, extra, opt.scale_rotations,
                                           &fe->mesh, err);
  if (st != EQTUNE_OK) {
    free(fe);
    return st;
  }
  const size_t n = fe->mesh.n;
  fe->ldab = 3 * fe->mesh.kl + 1;
  if (n > (size_t)INT32_MAX / fe->ldab) {
    eqtune_fe_destroy(fe);
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: %zu degrees of freedom are too many", n);
  }
  fe->ab = malloc(fe->ldab * n * sizeof *fe->ab);
  fe->ipiv = malloc(n * sizeof *fe->ipiv);
  fe->F = malloc(n * sizeof *fe->F);
  fe->u = malloc(n * sizeof *fe->u);
  fe->xf = malloc(n * sizeof *fe->xf);
  fe->r = malloc(n * sizeof *fe->r);
  if (!fe->ab || !fe->ipiv || !fe->F || !fe->u || !fe->xf || !fe->r) {
    eqtune_fe_destroy(fe);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory (%zu degrees of freedom)", n);
  }
  fe->last_refinements = -1;
  *out = fe;
  return EQTUNE_OK;
}

eqtune_status eqtune_fe_create(const eqtune_model *model, size_t target, size_t E,
                               const double *extra, eqtune_fe **out, eqtune_error *err) {
  return eqt_fe_create_with(model, target, E, extra, NULL, out, err);
}

size_t eqtune_fe_node_count(const eqtune_fe *fe) { return fe->mesh.nodes; }
const double *eqtune_fe_nodes(const eqtune_fe *fe) { return fe->mesh.x; }
size_t eqtune_fe_element_count(const eqtune_fe *fe) { return fe->mesh.nodes - 1; }
int eqt_fe_last_refinements(const eqtune_fe *fe) { return fe->last_refinements; }

static eqtune_status check_frequency(double f, eqtune_error *err) {
  if (!(isfinite(f) && f >= 0.0))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "fe: frequency %.17g Hz (expected a finite number >= 0)", f);
  return EQTUNE_OK;
}

eqtune_status eqtune_fe_frf(eqtune_fe *fe, double frequency_Hz, size_t n, const double *x_m,
                            double *h_reim, eqtune_error *err) {
  if (!fe || (n && (!x_m || !h_reim)))
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: NULL argument");
  eqtune_status st = check_frequency(frequency_Hz, err);
  if (st != EQTUNE_OK) return st;
  const fe_mesh *m = &fe->mesh;
  for (size_t k = 0; k < n; k++)
    if (!(x_m[k] >= 0.0 && x_m[k] <= m->L))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "fe: response point %.17g m is off the body (expected 0 <= x <= "
                              "%.17g m)", x_m[k], m->L);
  st = fe_solve(fe, TWO_PI * frequency_Hz, err);
  if (st != EQTUNE_OK) return st;
  for (size_t k = 0; k < n; k++) {
    const double x = x_m[k];
    double complex h;
    const size_t node = fe_mesh_find_node(m, x);
    if (node != SIZE_MAX) {
      h = fe->u[m->dof[node]];
    } else {
      /* Hermite cubic interpolation in the element holding x (the element's own trial
       * function): w = N1 w1 + N2 h θ1 + N3 w2 + N4 h θ2, θ = ϑ / s. */
      size_t lo = 0, hi = m->nodes - 1;
      while (hi - lo > 1) {
        const size_t mid = lo + (hi - lo) / 2;
        if (m->x[mid] <= x) lo = mid; else hi = mid;
      }
      const double he = m->x[hi] - m->x[lo], t = (x - m->x[lo]) / he, r = he / m->s;
      const double t2 = t * t, t3 = t2 * t;
      const double N1 = 1.0 - 3.0 * t2 + 2.0 * t3, N2 = (t - 2.0 * t2 + t3) * r;
      const double N3 = 3.0 * t2 - 2.0 * t3, N4 = (t3 - t2) * r;
      h = N1 * fe->u[m->dof[lo]] + N2 * fe->u[m->dof[lo] + 1] + N3 * fe->u[m->dof[hi]] +
          N4 * fe->u[m->dof[hi] + 1];
    }
    h_reim[2 * k] = creal(h);
    h_reim[2 * k + 1] = cimag(h);
  }
  return EQTUNE_OK;
}

eqtune_status eqtune_fe_attachments(eqtune_fe *fe, double frequency_Hz, double *bogie_reim,
                                    double *equipment_reim, double *body_at_attachment_reim,
                                    eqtune_error *err) {
  if (!fe) return eqtune_error_set(err, EQTUNE_EINVAL, "fe: NULL argument");
  eqtune_status st = check_frequency(frequency_Hz, err);
  if (st != EQTUNE_OK) return st;
  st = fe_solve(fe, TWO_PI * frequency_Hz, err);
  if (st != EQTUNE_OK) return st;
  const fe_mesh *m = &fe->mesh;
  for (size_t a = 0; a < m->att_count; a++) {
    const fe_attachment *t = &m->att[a];
    const double complex body = fe->u[m->dof[t->node]];
    const double complex own = t->kind == FE_RIGID ? body : fe->u[t->dof];
    double *dst = a < EQTUNE_BOGIE_COUNT ? (bogie_reim ? &bogie_reim[2 * a] : NULL)
                                         : (equipment_reim ? &equipment_reim[2 * (a - EQTUNE_BOGIE_COUNT)]
                                                           : NULL);
    if (dst) {
      dst[0] = creal(own);
      dst[1] = cimag(own);
    }
    if (body_at_attachment_reim) {
      body_at_attachment_reim[2 * a] = creal(body);
      body_at_attachment_reim[2 * a + 1] = cimag(body);
    }
  }
  return EQTUNE_OK;
}
