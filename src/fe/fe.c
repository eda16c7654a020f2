/* Finite-element model of the vehicle: Hermite cubic beam elements for the body, one DOF per
 * bogie frame and elastic unit, banded complex solves per frequency, dense generalized
 * eigenproblem for the undamped modes. Physics: interface spec §1, paper eqs. (1)–(5).
 *
 * Degrees of freedom. Body node i carries w_i (m) and the scaled rotation ϑ_i = s·θ_i (m),
 * s = mean element length, so that all entries of an element matrix share one scale (12EI/h³
 * and 4EI/h differ by h² otherwise) and the pivot search compares like with like. Measured: it
 * changes nothing in the accuracy below; the loss described next is not a scaling problem.
 * Bogie frames and elastic equipment get one DOF each, numbered right after the node they hang
 * on, so the matrix stays banded with half-bandwidth 3 + (the most units on one node).
 *
 * Why the plain formulation loses accuracy. A free–free beam has two rigid-body modes,
 * w = a + b x, that the bending stiffness K annihilates. On the vehicle they are held only by
 * the suspension (2 × 2.6e5 N/m in series with the primary), while the entries of K are
 * 12EI/h³ = 3e12 N/m at h = 0.25 m (100 elements) and 1.6e15 N/m at 800. Gaussian elimination
 * node by node forms the condensed stiffness of the beam left of the current node; that part is
 * free at its left end, so its condensed stiffness is zero plus inertia and suspension, and is
 * obtained by cancelling terms of size EI/h³. Every step leaves an error ~eps·EI/h³ in the
 * rigid-body directions, N steps ~N·eps·EI/h³ ∝ N⁴, against a rigid-body dynamic stiffness that
 * near the bounce (0.58 Hz) and pitch (0.80 Hz) resonances is only the damping, ~1e4–1e5 N/m.
 * Measured (plain banded LU vs the converged solution, relative to the envelope): 2.8e-7,
 * 6.2e-6, 8.3e-5, 5.7e-4 at 0.5 Hz for 100, 200, 400, 800 elements; 1e-10..1e-6 at 3–30 Hz.
 * The eigenproblem K φ = ω² M φ shows the same disease as dsygv's absolute error in ω²,
 * ~eps·ω²_max ∝ N⁴: the bounce mode has ω² = 13 s⁻² against ω²_max ~ 1e13 s⁻² at 800 elements
 * (measured 1.9 % error in the rigid-equipment modes at 800).
 *
 * Floating frame. The rigid-body motion gets its own coordinates and K never touches them:
 *   u = R q + f,   q = (w_0, w_N) the end displacements, R = the two straight lines that are 1
 *   at one end and 0 at the other (w = 1 − x/L, x/L; ϑ = ∓s/L), f = the rest (f = 0 at
 *   both end w's).
 * Since K R = 0 exactly (a straight beam does not bend), K u = K f: the bending stiffness only
 * multiplies the flexible part. (Floating-frame coordinates are the standard treatment of free
 * bodies in flexible multibody dynamics.) Two more things turned out to be needed:
 *  - The bending force K f is summed from element end moments and shears computed from the
 *    element deformations (bending_apply), which are in equilibrium by construction. With the
 *    matrix product K_e f_e instead, its round-off (eps·(EI/h³)|f|) still projects onto the
 *    rigid-body modes, and the refinement below stalled at 3e-10 (400 elements) to 2e-9 (800)
 *    of the response.
 *  - For the modes, the Rayleigh quotient of each eigenvector with the bending energy summed
 *    the same way (rayleigh_quotient). The Cholesky factor of K' still rounds entries of size
 *    EI/h³ in the flexible block; that put a floor under the eigenvalues growing like N⁴ (bare
 *    beam, first mode: 4e-9 at 200 elements, 1e-7 at 400, 4e-6 at 800). The quotient is
 *    stationary, so the eigenvector's error enters squared, and the floor disappears.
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
 * Modes. Spectral inversion: with K' = T'ᵀKT' (SPD: every suspension is > 0, wheelsets fixed)
 * and M' = T'ᵀMT' (T' = [R | the identity on f]), dsygvx solves M' φ = μ K' φ, μ = 1/ω², for
 * the largest μ. Its absolute error eps·μ_max = eps/ω²_min is relative eps·(ω/ω_min)² for mode
 * ω: 1e-12 for the 56 Hz mode, where dsygv(K, M) would give eps·ω²_max/ω². The Cholesky of K'
 * is exact in the rigid-body directions because K contributes nothing there. Dense, because
 * M' has the two dense rigid-body rows; 100–400 elements take 0.01–0.4 s.
 *
 * Measured accuracy (exact dynamic-stiffness reference, tests/fe/test_fe.c --measure): fe.h.
 */
#include "fe/fe_internal.h"

#include <complex.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "model/model_internal.h"

static const double TWO_PI = 6.283185307179586476925286766559;
/* Positions closer than this (times L) are one node: far below any physical length, far above
 * round-off in positions computed by callers (e.g. k·step). */
static const double NODE_TOL = 1e-9;
static const size_t MAX_ELEMENTS = 1000000;
static const size_t MAX_MODE_ELEMENTS = 2000;

typedef enum { FE_BOGIE, FE_ELASTIC, FE_RIGID } fe_kind;

/* One thing hung on the body. */
typedef struct {
  fe_kind kind;
  size_t node;     /* body node it acts on */
  size_t dof;      /* its own DOF (bogie, elastic); SIZE_MAX for rigid */
  double m_kg;     /* its mass */
  double k, c;     /* link to the body: N/m, N·s/m */
  double kg, cg;   /* link to the ground (the wheelsets): 2k_p, 2c_p for a bogie, else 0 */
} fe_attachment;

typedef struct {
  double L, rho, EI;
  double s;          /* rotation scale (m): ϑ = s·θ */
  size_t nodes;      /* element count + 1 */
  double *x;         /* [nodes] ascending, x[0] = 0, x[nodes−1] = L exactly */
  double *ke, *me;   /* [16·elements] column-major 4×4 element K (for EI) and M, scaled DOFs */
  size_t *dof;       /* [nodes] DOF of w_i; ϑ_i is dof[i] + 1 */
  size_t att_count;
  fe_attachment *att;
  size_t n;          /* DOF count */
  size_t kl;         /* half-bandwidth */
} fe_mesh;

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

/* ---- mesh --------------------------------------------------------------------------------- */

static void mesh_free(fe_mesh *m) {
  free(m->x);
  free(m->ke);
  free(m->me);
  free(m->dof);
  free(m->att);
  memset(m, 0, sizeof *m);
}

static int cmp_double(const void *pa, const void *pb) {
  const double a = *(const double *)pa, b = *(const double *)pb;
  return (a > b) - (a < b);
}

/* Index of the node within NODE_TOL·L of x, or SIZE_MAX. */
static size_t mesh_find_node(const fe_mesh *m, double x) {
  size_t lo = 0, hi = m->nodes - 1;
  while (hi - lo > 1) {
    const size_t mid = lo + (hi - lo) / 2;
    if (m->x[mid] <= x) lo = mid; else hi = mid;
  }
  const double tol = NODE_TOL * m->L;
  if (fabs(x - m->x[lo]) <= tol) return lo;
  if (fabs(x - m->x[hi]) <= tol) return hi;
  return SIZE_MAX;
}

/* Element matrices of a Hermite cubic beam element of length h in DOFs (w1, sθ1, w2, sθ2),
 * r = h/s: K_e = EI/h³ [12 6r −12 6r; 6r 4r² −6r 2r²; …], M_e = ρh/420 [156 22r 54 −13r; …]
 * (consistent mass; Przemieniecki, Theory of Matrix Structural Analysis, eqs. 5.115, 11.27). */
static void element_matrices(double h, double s, double EI, double rho, double *ke, double *me) {
  const double r = h / s, a = EI / (h * h * h), b = rho * h / 420.0;
  const double K[16] = {12, 6 * r, -12, 6 * r,       6 * r, 4 * r * r, -6 * r, 2 * r * r,
                        -12, -6 * r, 12, -6 * r,     6 * r, 2 * r * r, -6 * r, 4 * r * r};
  const double M[16] = {156, 22 * r, 54, -13 * r,    22 * r, 4 * r * r, 13 * r, -3 * r * r,
                        54, 13 * r, 156, -22 * r,    -13 * r, -3 * r * r, -22 * r, 4 * r * r};
  for (int k = 0; k < 16; k++) {
    ke[k] = a * K[k];
    me[k] = b * M[k];
  }
}

/* Build the mesh: nodes at 0, L, every attach_x[a] and every extra[e]; the gaps between them
 * divided into equal elements of about L/target. att[a].node and .dof are filled; the caller
 * fills the physics of each attachment (kind, masses, springs).
 *
 * Positions within NODE_TOL·L are one node. Otherwise two mandatory nodes (ends, attachments)
 * must be at least min_gap apart: a shorter element has stiffness 12EI/h³ out of all proportion
 * to the rest, and the banded LU that preconditions the FRF solve (fe_solve) loses eps·12EI/h³
 * against the suspension stiffness, so the refinement stops converging (measured: with k_s =
 * 2.6e5 N/m, 1 mm still converges in 9 corrections, 0.5 mm fails at some frequencies). An
 * extra position closer than min_gap to another node gets no node of its own: eqtune_fe_frf
 * interpolates there, within min_gap of a node, where the Hermite interpolation error is
 * (min_gap/h)² below its mid-element value. */
static eqtune_status mesh_build(double L, double rho, double EI, size_t target, size_t A,
                                const double *attach_x, const int *attach_has_dof, size_t E,
                                const double *extra, double min_gap, int scale_rotations,
                                fe_mesh *m, eqtune_error *err) {
  memset(m, 0, sizeof *m);
  m->L = L;
  m->rho = rho;
  m->EI = EI;
  const size_t P = 2 + A;
  double *bp = malloc((P + E) * sizeof *bp), *ex = E ? malloc(E * sizeof *ex) : NULL;
  size_t *per_gap = NULL;
  if (!bp || (E && !ex)) {
    free(bp);
    free(ex);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory");
  }
  double *mand = bp + E; /* the mandatory positions, sorted, at the end of bp */
  mand[0] = 0.0;
  mand[1] = L;
  for (size_t a = 0; a < A; a++) mand[2 + a] = attach_x[a];
  qsort(mand, P, sizeof *mand, cmp_double);
  if (E) {
    memcpy(ex, extra, E * sizeof *ex);
    qsort(ex, E, sizeof *ex, cmp_double);
  }
  const double tol = NODE_TOL * L;
  /* Merge the two sorted lists into bp (B kept); bp is written no faster than it is read
   * (B <= mandatory + extras consumed), so writing over `mand` from the front is safe. */
  size_t B = 0, im = 0, ie = 0;
  int last_mandatory = 0;
  while (im < P || ie < E) {
    const int take_mand = ie >= E || (im < P && mand[im] <= ex[ie]);
    const double p = take_mand ? mand[im++] : ex[ie++];
    if (B == 0) {
      bp[B++] = p;
      last_mandatory = take_mand;
      continue;
    }
    const double gap = p - bp[B - 1];
    if (take_mand) {
      if (gap <= tol) {
        /* the same node; the cluster at L keeps L itself, so the last node is exactly L */
        if (p == L) bp[B - 1] = L;
        last_mandatory = 1;
        continue;
      }
      if (gap + tol < min_gap && last_mandatory) {
        const double before = bp[B - 1];
        free(bp);
        free(ex);
        return eqtune_error_set(err, EQTUNE_EINVAL,
                                "fe: attachment positions (or a body end) %.17g m and %.17g m "
                                "are %.3g m apart; the FE model needs them at the same position "
                                "or at least %.3g m apart", before, p, gap, min_gap);
      }
      if (gap + tol < min_gap) B--; /* drop the extra node just before */
      bp[B++] = p;
      last_mandatory = 1;
    } else if (gap + tol >= min_gap) {
      bp[B++] = p;
      last_mandatory = 0;
    }
  }
  free(ex);
  /* gaps → element counts */
  per_gap = malloc((B > 1 ? B - 1 : 1) * sizeof *per_gap); /* B >= 2: both ends */
  if (!per_gap) {
    free(bp);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory");
  }
  const double h_target = L / (double)target;
  size_t elements = 0;
  for (size_t g = 0; g + 1 < B; g++) {
    const double c = floor((bp[g + 1] - bp[g]) / h_target + 0.5);
    per_gap[g] = c < 1.0 ? 1 : (size_t)c;
    elements += per_gap[g];
  }
  m->nodes = elements + 1;
  m->x = malloc(m->nodes * sizeof *m->x);
  m->dof = malloc(m->nodes * sizeof *m->dof);
  m->ke = malloc(16 * elements * sizeof *m->ke);
  m->me = malloc(16 * elements * sizeof *m->me);
  m->att_count = A;
  m->att = A ? calloc(A, sizeof *m->att) : NULL;
  if (!m->x || !m->dof || !m->ke || !m->me || (A && !m->att)) {
    free(bp);
    free(per_gap);
    mesh_free(m);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory (%zu elements)", elements);
  }
  size_t i = 0;
  for (size_t g = 0; g + 1 < B; g++) {
    const double a = bp[g], len = bp[g + 1] - bp[g];
    for (size_t j = 0; j < per_gap[g]; j++) m->x[i++] = a + len * ((double)j / (double)per_gap[g]);
  }
  m->x[i] = L;
  free(bp);
  free(per_gap);

  for (size_t a = 0; a < A; a++) {
    m->att[a].node = mesh_find_node(m, attach_x[a]);
    m->att[a].dof = SIZE_MAX;
  }
  /* DOFs node by node; a unit's DOF right after its node's two (keeps the band narrow). */
  size_t next = 0;
  for (size_t nd = 0; nd < m->nodes; nd++) {
    m->dof[nd] = next;
    next += 2;
    for (size_t a = 0; a < A; a++)
      if (attach_has_dof[a] && m->att[a].node == nd) m->att[a].dof = next++;
  }
  m->n = next;
  size_t kl = 1;
  for (size_t e = 0; e + 1 < m->nodes; e++)
    if (m->dof[e + 1] + 1 - m->dof[e] > kl) kl = m->dof[e + 1] + 1 - m->dof[e];
  for (size_t a = 0; a < A; a++)
    if (m->att[a].dof != SIZE_MAX && m->att[a].dof - m->dof[m->att[a].node] > kl)
      kl = m->att[a].dof - m->dof[m->att[a].node];
  m->kl = kl;
  m->s = scale_rotations ? L / (double)elements : 1.0;
  for (size_t e = 0; e < elements; e++)
    element_matrices(m->x[e + 1] - m->x[e], m->s, EI, rho, &m->ke[16 * e], &m->me[16 * e]);
  return EQTUNE_OK;
}

/* The shortest element the FRF solve tolerates (mesh_build): the larger of 1e-4·L and the
 * length at which eps·12EI/h³ reaches 1 % of the secondary stiffness. 2.5 mm for Table 2. */
static double min_gap_vehicle(const eqtune_vehicle *v) {
  const double EI = v->body.bending_stiffness_Nm2, ks = v->bogies.secondary.stiffness_N_m;
  return fmax(1e-4 * v->body.length_m, cbrt(1200.0 * DBL_EPSILON * EI / ks));
}

/* The vehicle's attachments, in model order (bogies 0, 1; then equipment). */
static eqtune_status mesh_build_vehicle(const eqtune_model *model, size_t target, size_t E,
                                        const double *extra, int scale_rotations, fe_mesh *m,
                                        eqtune_error *err) {
  const eqtune_vehicle *v = &model->vehicle;
  const size_t A = model->attachment_count;
  int *has_dof = calloc(A, sizeof *has_dof);
  if (!has_dof) return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory");
  for (size_t a = 0; a < A; a++)
    has_dof[a] = a < EQTUNE_BOGIE_COUNT ||
                 v->equipment[a - EQTUNE_BOGIE_COUNT].mount == EQTUNE_MOUNT_ELASTIC;
  eqtune_status st = mesh_build(v->body.length_m, model->rho_kg_m, v->body.bending_stiffness_Nm2,
                                target, A, model->attachment_x_m, has_dof, E, extra,
                                min_gap_vehicle(v), scale_rotations, m, err);
  free(has_dof);
  if (st != EQTUNE_OK) return st;
  for (size_t a = 0; a < A; a++) {
    fe_attachment *t = &m->att[a];
    if (a < EQTUNE_BOGIE_COUNT) {
      /* Paper eq. (4): secondary suspension to the body, two primary suspensions to the
       * wheelsets, whose motion is the load (fe_load). */
      t->kind = FE_BOGIE;
      t->m_kg = v->bogies.mass_kg;
      t->k = v->bogies.secondary.stiffness_N_m;
      t->c = v->bogies.secondary.damping_Ns_m;
      t->kg = 2.0 * v->bogies.primary.stiffness_N_m;
      t->cg = 2.0 * v->bogies.primary.damping_Ns_m;
    } else {
      const eqtune_equipment *e = &v->equipment[a - EQTUNE_BOGIE_COUNT];
      t->m_kg = e->mass_kg;
      if (e->mount == EQTUNE_MOUNT_ELASTIC) {
        t->kind = FE_ELASTIC; /* paper eqs. (3), (5), (33), (34) */
        eqtune_equipment_spring(e, &t->k, &t->c);
      } else {
        t->kind = FE_RIGID; /* the mass moves with the body node */
      }
    }
  }
  return EQTUNE_OK;
}

/* ---- operators ---------------------------------------------------------------------------- */

static inline void element_dofs(const fe_mesh *m, size_t e, size_t idx[4]) {
  idx[0] = m->dof[e];
  idx[1] = m->dof[e] + 1;
  idx[2] = m->dof[e + 1];
  idx[3] = m->dof[e + 1] + 1;
}

/* y += alpha · (Σ_e A_e) x for the element matrices `mat` (the mass me). */
static void body_apply(const fe_mesh *m, const double *mat, double complex alpha,
                       const double complex *x, double complex *y) {
  size_t idx[4];
  for (size_t e = 0; e + 1 < m->nodes; e++) {
    const double *A = &mat[16 * e];
    element_dofs(m, e, idx);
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
    element_dofs(m, e, idx);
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
    element_dofs(m, e, idx);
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
    F[m->att[i].dof] = zp * eqtune_model_bogie_input(model, i, omega);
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
      eqtune_model_bending_stiffness(fe->model, omega) / m->EI; /* K(ω) = (D/EI) K_EI */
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

eqtune_fe_options eqtune_fe_options_default(void) {
  eqtune_fe_options o;
  o.floating_frame = 1;
  o.scale_rotations = 1;
  o.max_refinements = 20;
  return o;
}

void eqtune_fe_destroy(eqtune_fe *fe) {
  if (!fe) return;
  mesh_free(&fe->mesh);
  free(fe->ab);
  free(fe->ipiv);
  free(fe->F);
  free(fe->u);
  free(fe->xf);
  free(fe->r);
  free(fe);
}

eqtune_status eqtune_fe_create_with(const eqtune_model *model, size_t target, size_t E,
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
  const eqtune_fe_options opt = options ? *options : eqtune_fe_options_default();
  if (opt.max_refinements < 0)
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: max_refinements %d < 0",
                            opt.max_refinements);
  eqtune_fe *fe = calloc(1, sizeof *fe);
  if (!fe) return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory");
  fe->model = model;
  fe->opt = opt;
  eqtune_status st = mesh_build_vehicle(model, target, E, extra, opt.scale_rotations, &fe->mesh,
                                        err);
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
  return eqtune_fe_create_with(model, target, E, extra, NULL, out, err);
}

size_t eqtune_fe_node_count(const eqtune_fe *fe) { return fe->mesh.nodes; }
const double *eqtune_fe_nodes(const eqtune_fe *fe) { return fe->mesh.x; }
size_t eqtune_fe_element_count(const eqtune_fe *fe) { return fe->mesh.nodes - 1; }
int eqtune_fe_last_refinements(const eqtune_fe *fe) { return fe->last_refinements; }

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
    const size_t node = mesh_find_node(m, x);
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
    element_dofs(m, e, idx);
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
    element_dofs(m, e, idx);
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
    element_dofs(m, e, idx);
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
  for (size_t i = 1; i < k_out; i++) {
    const double v = frequencies_Hz[i];
    size_t j = i;
    while (j > 0 && frequencies_Hz[j - 1] > v) {
      frequencies_Hz[j] = frequencies_Hz[j - 1];
      j--;
    }
    frequencies_Hz[j] = v;
  }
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

eqtune_status eqtune_fe_modes_with(const eqtune_model *model, size_t element_count, size_t count,
                                   const eqtune_fe_options *options, double *frequencies_Hz,
                                   size_t *found, eqtune_error *err) {
  if (!model || !found || (count && !frequencies_Hz))
    return eqtune_error_set(err, EQTUNE_EINVAL, "fe: NULL argument");
  if (element_count < 1 || element_count > MAX_MODE_ELEMENTS)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "fe: element count %zu out of range for modes (expected 1..%zu)",
                            element_count, MAX_MODE_ELEMENTS);
  const eqtune_fe_options opt = options ? *options : eqtune_fe_options_default();
  fe_mesh m;
  eqtune_status st = mesh_build_vehicle(model, element_count, 0, NULL, opt.scale_rotations, &m, err);
  if (st != EQTUNE_OK) return st;
  /* Undamped: springs and masses only (mesh_modes ignores c, cg and the body damping). */
  st = mesh_modes(&m, opt.floating_frame, 0.0, count, frequencies_Hz, found, err);
  mesh_free(&m);
  return st;
}

eqtune_status eqtune_fe_modes(const eqtune_model *model, size_t element_count, size_t count,
                              double *frequencies_Hz, size_t *found, eqtune_error *err) {
  return eqtune_fe_modes_with(model, element_count, count, NULL, frequencies_Hz, found, err);
}

eqtune_status eqtune_fe_beam_modes(double L, double mass_kg, double EI, size_t element_count,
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
      mesh_build(L, rho, EI, element_count, 0, NULL, NULL, 0, NULL, 1e-4 * L, 1, &m, err);
  if (st != EQTUNE_OK) return st;
  /* σ = ω₁² of the free–free beam, (β₁L)² √(EI/(ρL⁴)) with β₁L = 4.73: every mode then has
   * ω² + σ >= σ, and the flexible ones lose at most a factor (ω² + σ)²/(σω²) ~ 30 in relative
   * accuracy over eps for the first three. */
  const double w1 = 22.3733 * sqrt(EI / (rho * L * L * L * L));
  st = mesh_modes(&m, 1, w1 * w1, count, frequencies_Hz, found, err);
  mesh_free(&m);
  return st;
}
