/* The undamped modes of the FE model (fe_mesh.h for the formulation).
 *
 * Modes. Spectral inversion: with K' = T'ᵀKT' (SPD: every suspension is > 0, wheelsets fixed)
 * and M' = T'ᵀMT' (T' = [R | the identity on f]), dsygvx solves M' φ = μ K' φ, μ = 1/ω², for
 * the largest μ. Its absolute error eps·μ_max = eps/ω²_min is relative eps·(ω/ω_min)² for mode
 * ω: 1e-12 for the 56 Hz mode, where dsygv(K, M) would give eps·ω²_max/ω². The Cholesky of K'
 * is exact in the rigid-body directions because K contributes nothing there. Dense, because
 * M' has the two dense rigid-body rows; 100–400 elements take 0.01–0.4 s.
 *
 */
#include "fe/fe_internal.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fe/fe_mesh.h"
#include "util/sort.h"

static const double TWO_PI = 6.283185307179586476925286766559;
static const size_t MAX_MODE_ELEMENTS = 2000;

/* ---- modes ------------------------------------------------------------------------------ */

/* Dense column-major n×n: A(i, j) = A[i + j·n]. */

/* A ← T'ᵀ A T', T' = identity with the columns of w_0 and w_N replaced by the rigid-body
 * lines R0 (1 − ξ; −s/L) and R1 (ξ; s/L). O(n²). */
static void dense_to_floating(const fe_mesh *m, double *A, double *t0, double *t1, double *r0,
                              double *r1) {
  const size_t n = m->n, w0 = m->dof[0], wN = m->dof[m->nodes - 1];
  memset(r0, 0, n * sizeof *r0);
  memset(r1, 0, n * sizeof *r1);
  for (size_t i = 0; i < m->nodes; i++) {
    const double xi = m->x[i] / m->L;
    r0[m->dof[i]] = 1.0 - xi;
    r1[m->dof[i]] = xi;
    r0[m->dof[i] + 1] = -m->s / m->L;
    r1[m->dof[i] + 1] = m->s / m->L;
  }
  /* columns: A R0, A R1 */
  for (size_t i = 0; i < n; i++) t0[i] = t1[i] = 0.0;
  for (size_t j = 0; j < n; j++) {
    if (r0[j] == 0.0 && r1[j] == 0.0) continue;
    const double *col = &A[j * n];
    for (size_t i = 0; i < n; i++) {
      t0[i] += col[i] * r0[j];
      t1[i] += col[i] * r1[j];
    }
  }
  memcpy(&A[w0 * n], t0, n * sizeof *t0);
  memcpy(&A[wN * n], t1, n * sizeof *t1);
  /* rows: R0ᵀ A, R1ᵀ A */
  for (size_t j = 0; j < n; j++) {
    double s0 = 0.0, s1 = 0.0;
    const double *col = &A[j * n];
    for (size_t i = 0; i < n; i++) {
      s0 += r0[i] * col[i];
      s1 += r1[i] * col[i];
    }
    t0[j] = s0;
    t1[j] = s1;
  }
  for (size_t j = 0; j < n; j++) {
    A[w0 + j * n] = t0[j];
    A[wN + j * n] = t1[j];
  }
}

/* A += the element matrices `mat` (dense, n×n); skip_end_w leaves out the rows and columns of
 * w_0 and w_N (the bending stiffness in floating-frame coordinates, where K R = 0). */
static void dense_add_body(const fe_mesh *m, const double *mat, double *A, int skip_end_w) {
  const size_t n = m->n, w0 = m->dof[0], wN = m->dof[m->nodes - 1];
  size_t idx[4];
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    fe_element_dofs(m, e, idx);
    for (int a = 0; a < 4; a++)
      for (int b = 0; b < 4; b++) {
        if (skip_end_w && (idx[a] == w0 || idx[a] == wN || idx[b] == w0 || idx[b] == wN))
          continue;
        A[idx[a] + idx[b] * n] += mat[16 * e + a + 4 * b];
      }
  }
}

static void dense_add_attachments(const fe_mesh *m, double *K, double *M) {
  const size_t n = m->n;
  for (size_t a = 0; a < m->att_count; a++) {
    const fe_attachment *t = &m->att[a];
    const size_t b = m->dof[t->node];
    if (t->kind == FE_RIGID) {
      M[b + b * n] += t->m_kg;
      continue;
    }
    const size_t d = t->dof;
    K[b + b * n] += t->k;
    K[b + d * n] -= t->k;
    K[d + b * n] -= t->k;
    K[d + d * n] += t->k + t->kg;
    M[d + d * n] += t->m_kg;
  }
}

/* Rayleigh quotient ω² = φᵀKφ / φᵀMφ of a mode given in floating-frame coordinates
 * (z: q at the end w's, f elsewhere; u = physical scratch). The bending energy is summed from
 * element deformations of f, (4EI/h)(p1² + p1p2 + p2²) (see bending_apply), so it carries
 * round-off relative to itself rather than to (EI/h³)|φ|²; suspensions and masses are sums of
 * squares. The quotient is stationary at an eigenvector: the eigenvector's own error, from the
 * Cholesky factor of the ill-conditioned K', enters squared. */
static double rayleigh_quotient(const fe_mesh *m, const double *z, double *u) {
  const size_t w0 = m->dof[0], wN = m->dof[m->nodes - 1];
  const double q0 = z[w0], q1 = z[wN], slope = (q1 - q0) * (m->s / m->L);
  memcpy(u, z, m->n * sizeof *u);
  u[w0] = u[wN] = 0.0; /* f */
  double bend = 0.0, mass = 0.0, spring = 0.0;
  size_t idx[4];
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    const double h = m->x[e + 1] - m->x[e];
    fe_element_dofs(m, e, idx);
    const double psi = (u[idx[2]] - u[idx[0]]) / h;
    const double p1 = u[idx[1]] / m->s - psi, p2 = u[idx[3]] / m->s - psi;
    bend += (4.0 * m->EI / h) * (p1 * p1 + p1 * p2 + p2 * p2);
  }
  for (size_t i = 0; i < m->nodes; i++) { /* u = R q + f */
    const double xi = m->x[i] / m->L;
    u[m->dof[i]] += q0 * (1.0 - xi) + q1 * xi;
    u[m->dof[i] + 1] += slope;
  }
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    const double *M = &m->me[16 * e];
    fe_element_dofs(m, e, idx);
    for (int a = 0; a < 4; a++)
      for (int b = 0; b < 4; b++) mass += u[idx[a]] * M[a + 4 * b] * u[idx[b]];
  }
  for (size_t a = 0; a < m->att_count; a++) {
    const fe_attachment *t = &m->att[a];
    const double ub = u[m->dof[t->node]];
    if (t->kind == FE_RIGID) {
      mass += t->m_kg * ub * ub;
      continue;
    }
    const double ud = u[t->dof];
    spring += t->k * (ub - ud) * (ub - ud) + t->kg * ud * ud;
    mass += t->m_kg * ud * ud;
  }
  return (bend + spring) / mass;
}

/* Eigenfrequencies of the mesh: floating frame, spectral inversion with shift sigma (0 for a
 * suspended body) and Rayleigh-quotient evaluation; or the plain dsygv(K, M). */
static eqtune_status mesh_modes(const fe_mesh *m, int floating, double sigma, size_t count,
                                double *frequencies_Hz, size_t *found, eqtune_error *err) {
  const size_t n = m->n;
  const size_t k_out = count < n ? count : n;
  double *K = calloc(n * n, sizeof *K), *M = calloc(n * n, sizeof *M);
  double *w = malloc(n * sizeof *w), *tmp = malloc(4 * n * sizeof *tmp);
  double *Z = floating && k_out ? malloc(n * k_out * sizeof *Z) : NULL;
  lapack_int *ifail = floating ? malloc(n * sizeof *ifail) : NULL;
  eqtune_status st = EQTUNE_OK;
  if (!K || !M || !w || !tmp || (floating && ((k_out && !Z) || !ifail))) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory (%zu degrees of freedom)", n);
    goto done;
  }
  if (k_out == 0) {
    *found = 0;
    goto done;
  }
  dense_add_body(m, m->me, M, 0);
  dense_add_attachments(m, K, M);
  lapack_int info;
  if (floating) {
    dense_to_floating(m, K, tmp, tmp + n, tmp + 2 * n, tmp + 3 * n);
    dense_to_floating(m, M, tmp, tmp + n, tmp + 2 * n, tmp + 3 * n);
    dense_add_body(m, m->ke, K, 1); /* K R = 0: bending acts on f only */
    for (size_t k = 0; k < n * n; k++) K[k] += sigma * M[k];
    /* M' φ = μ (K' + σM') φ, μ = 1/(ω² + σ): the k_out largest μ are the lowest modes.
     * dsygvx wants B (here K' + σM') SPD; abstol = 2·safmin asks for full accuracy. */
    lapack_int got = 0;
    info = LAPACKE_dsygvx(LAPACK_COL_MAJOR, 1, 'V', 'I', 'U', (lapack_int)n, M, (lapack_int)n,
                          K, (lapack_int)n, 0.0, 0.0, (lapack_int)(n - k_out + 1),
                          (lapack_int)n, 2.0 * LAPACKE_dlamch('S'), &got, w, Z, (lapack_int)n,
                          ifail);
    if (info == 0 && (size_t)got != k_out) info = 1;
  } else {
    dense_add_body(m, m->ke, K, 0);
    info = LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'N', 'U', (lapack_int)n, K, (lapack_int)n, M,
                         (lapack_int)n, w);
  }
  if (info < 0) {
    st = eqtune_error_set(err, EQTUNE_ELAPACK, "fe: dsygv%s rejected argument %d",
                          floating ? "x" : "", (int)-info);
    goto done;
  }
  if (info > 0) {
    st = eqtune_error_set(err, EQTUNE_ENUMERIC,
                          (size_t)info > n ? "fe: generalized eigensolver: the stiffness is not "
                                             "positive definite"
                                           : "fe: generalized eigensolver did not converge");
    goto done;
  }
  for (size_t k = 0; k < k_out; k++) {
    double omega2;
    if (floating) {
      /* w ascending over the selected μ: column k_out − 1 − k is the k-th lowest mode. */
      omega2 = rayleigh_quotient(m, &Z[(k_out - 1 - k) * n], tmp);
    } else {
      omega2 = w[k];
    }
    frequencies_Hz[k] = sqrt(omega2 > 0.0 ? omega2 : 0.0) / TWO_PI;
  }
  /* The quotients keep the order unless two modes agree to round-off; sort to be sure. */
  eqt_sort_ascending(frequencies_Hz, k_out);
  *found = k_out;
done:
  free(K);
  free(M);
  free(w);
  free(tmp);
  free(Z);
  free(ifail);
  return st;
}

eqtune_status eqt_fe_modes_with(const eqtune_model *model, size_t element_count, size_t count,
                                   const eqtune_fe_options *options, double *frequencies_Hz,
                                   size_t *found, eqtune_error *err) {
  if (!model || !found || (count && !frequencies_Hz))
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: NULL argument");
  if (element_count < 1 || element_count > MAX_MODE_ELEMENTS)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "fe: element count %zu out of range for modes (expected 1..%zu)",
                            element_count, MAX_MODE_ELEMENTS);
  const eqtune_fe_options opt = options ? *options : eqt_fe_options_default();
  fe_mesh m;
  eqtune_status st =
      fe_mesh_build_vehicle(model, element_count, 0, NULL, opt.scale_rotations, &m, err);
  if (st != EQTUNE_OK) return st;
  /* Undamped: springs and masses only (mesh_modes ignores c, cg and the body damping). */
  st = mesh_modes(&m, opt.floating_frame, 0.0, count, frequencies_Hz, found, err);
  fe_mesh_free(&m);
  return st;
}

eqtune_status eqtune_fe_modes(const eqtune_model *model, size_t element_count, size_t count,
                              double *frequencies_Hz, size_t *found, eqtune_error *err) {
  return eqt_fe_modes_with(model, element_count, count, NULL, frequencies_Hz, found, err);
}

eqtune_status eqt_fe_beam_modes(double L, double mass_kg, double EI, size_t element_count,
                                   size_t count, double *frequencies_Hz, size_t *found,
                                   eqtune_error *err) {
  if (!found || (count && !frequencies_Hz))
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: NULL argument");
  if (!(L > 0.0 && mass_kg > 0.0 && EI > 0.0 && isfinite(L) && isfinite(mass_kg) &&
        isfinite(EI)))
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: beam length, mass and EI must be > 0");
  if (element_count < 1 || element_count > MAX_MODE_ELEMENTS)
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: element count %zu out of range (1..%zu)",
                            element_count, MAX_MODE_ELEMENTS);
  const double rho = mass_kg / L;
  fe_mesh m;
  eqtune_status st =
      fe_mesh_build(L, rho, EI, element_count, 0, NULL, NULL, 0, NULL, 1e-4 * L, 1, &m, err);
  if (st != EQTUNE_OK) return st;
  /* σ = ω₁² of the free–free beam, (β₁L)² √(EI/(ρL⁴)) with β₁L = 4.73: every mode then has
   * ω² + σ >= σ, and the flexible ones lose at most a factor (ω² + σ)²/(σω²) ~ 30 in relative
   * accuracy over eps for the first three. */
  const double w1 = 22.3733 * sqrt(EI / (rho * L * L * L * L));
  st = mesh_modes(&m, 1, w1 * w1, count, frequencies_Hz, found, err);
  fe_mesh_free(&m);
  return st;
}
