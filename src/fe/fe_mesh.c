/* The mesh of the FE model (fe_mesh.h): nodes, DOF numbering, element matrices and the
 * vehicle's attachments. */
#include "fe/fe_mesh.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Positions closer than this (times L) are one node: far below any physical length, far above
 * round-off in positions computed by callers (e.g. k·step). */
static const double NODE_TOL = 1e-9;

/* ---- mesh --------------------------------------------------------------------------------- */

void fe_mesh_free(fe_mesh *m) {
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

size_t fe_mesh_find_node(const fe_mesh *m, double x) {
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

/* The node positions bp[*count] (allocated), ascending: 0, L, every attach_x[a] and every
 * extra[e] that keeps its distance.
 *
 * Positions within NODE_TOL·L are one node. Otherwise two mandatory nodes (ends, attachments)
 * must be at least min_gap apart: a shorter element has stiffness 12EI/h³ out of all proportion
 * to the rest, and the banded LU that preconditions the FRF solve (fe_solve) loses eps·12EI/h³
 * against the suspension stiffness, so the refinement stops converging (measured: with k_s =
 * 2.6e5 N/m, 1 mm still converges in 9 corrections, 0.5 mm fails at some frequencies). An
 * extra position closer than min_gap to another node gets no node of its own: eqtune_fe_frf
 * interpolates there, within min_gap of a node, where the Hermite interpolation error is
 * (min_gap/h)² below its mid-element value. */
static eqtune_status mesh_positions(double L, size_t A, const double *attach_x, size_t E,
                                    const double *extra, double min_gap, double **bp_out,
                                    size_t *count, eqtune_error *err) {
  const size_t P = 2 + A;
  double *bp = malloc((P + E) * sizeof *bp), *ex = E ? malloc(E * sizeof *ex) : NULL;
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
  *bp_out = bp;
  *count = B;
  return EQTUNE_OK;
}

/* The nodes' DOFs, node by node, and the attachments' nodes and DOFs; the half-bandwidth. */
static void number_dofs(fe_mesh *m, size_t A, const double *attach_x,
                        const int *attach_has_dof) {
  for (size_t a = 0; a < A; a++) {
    m->att[a].node = fe_mesh_find_node(m, attach_x[a]);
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
}

/* Build the mesh: nodes at 0, L, every attach_x[a] and every extra[e] (mesh_positions); the
 * gaps between them divided into equal elements of about L/target. att[a].node and .dof are
 * filled; the caller fills the physics of each attachment (kind, masses, springs). */
eqtune_status fe_mesh_build(double L, double rho, double EI, size_t target, size_t A,
                            const double *attach_x, const int *attach_has_dof, size_t E,
                            const double *extra, double min_gap, int scale_rotations,
                            fe_mesh *m, eqtune_error *err) {
  memset(m, 0, sizeof *m);
  m->L = L;
  m->rho = rho;
  m->EI = EI;
  double *bp = NULL;
  size_t B = 0;
  eqtune_status st = mesh_positions(L, A, attach_x, E, extra, min_gap, &bp, &B, err);
  if (st != EQTUNE_OK) return st;
  /* gaps → element counts */
  size_t *per_gap = malloc((B > 1 ? B - 1 : 1) * sizeof *per_gap); /* B >= 2: both ends */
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
    fe_mesh_free(m);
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

  number_dofs(m, A, attach_x, attach_has_dof);
  m->s = scale_rotations ? L / (double)elements : 1.0;
  for (size_t e = 0; e < elements; e++)
    element_matrices(m->x[e + 1] - m->x[e], m->s, EI, rho, &m->ke[16 * e], &m->me[16 * e]);
  return EQTUNE_OK;
}

/* The shortest element the FRF solve tolerates (fe_mesh_build): the larger of 1e-4·L and the
 * length at which eps·12EI/h³ reaches 1 % of the secondary stiffness. 2.5 mm for Table 2. */
static double min_gap_vehicle(const eqtune_vehicle *v) {
  const double EI = v->body.bending_stiffness_Nm2, ks = v->bogies.secondary.stiffness_N_m;
  return fmax(1e-4 * v->body.length_m, cbrt(1200.0 * DBL_EPSILON * EI / ks));
}

/* The vehicle's attachments, in model order (bogies 0, 1; then equipment). */
eqtune_status fe_mesh_build_vehicle(const eqtune_model *model, size_t target, size_t E,
                                    const double *extra, int scale_rotations, fe_mesh *m,
                                    eqtune_error *err) {
  const eqtune_vehicle *v = &model->vehicle;
  const size_t A = model->attachment_count;
  int *has_dof = calloc(A, sizeof *has_dof);
  if (!has_dof) return eqtune_error_set(err, EQTUNE_ENOMEM, "fe: out of memory");
  for (size_t a = 0; a < A; a++)
    has_dof[a] = a < EQTUNE_BOGIE_COUNT ||
                 v->equipment[a - EQTUNE_BOGIE_COUNT].mount == EQTUNE_MOUNT_ELASTIC;
  eqtune_status st = fe_mesh_build(v->body.length_m, model->rho_kg_m, v->body.bending_stiffness_Nm2,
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
        eqt_equipment_spring(e, &t->k, &t->c);
      } else {
        t->kind = FE_RIGID; /* the mass moves with the body node */
      }
    }
  }
  return EQTUNE_OK;
}
