/* The finite-element model of the vehicle (internal to src/fe/): Hermite cubic beam elements
 * for the body, one DOF per bogie frame and elastic unit, banded complex solves per frequency
 * (fe_frf.c), dense generalized eigenproblem for the undamped modes (fe_modes.c), on the mesh
 * built by fe_mesh.c. Physics: interface spec §1, paper eqs. (1)–(5).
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
 * Measured accuracy (exact dynamic-stiffness reference, tests/fe/test_fe.c --measure): fe.h.
 */
#ifndef EQTUNE_FE_MESH_H
#define EQTUNE_FE_MESH_H

#include <stddef.h>

#include "eqtune/fe.h"
#include "model/model_internal.h"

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

void fe_mesh_free(fe_mesh *m);

/* Index of the node within NODE_TOL·L of x, or SIZE_MAX. */
size_t fe_mesh_find_node(const fe_mesh *m, double x);

/* The mesh of a beam (length L, mass per length rho, bending stiffness EI) with A attachments
 * at attach_x and E extra nodes: see fe_mesh.c. */
eqtune_status fe_mesh_build(double L, double rho, double EI, size_t target, size_t A,
                            const double *attach_x, const int *attach_has_dof, size_t E,
                            const double *extra, double min_gap, int scale_rotations,
                            fe_mesh *m, eqtune_error *err);

/* The vehicle's mesh: its attachments in model order (bogies 0, 1; then equipment). */
eqtune_status fe_mesh_build_vehicle(const eqtune_model *model, size_t target, size_t E,
                                    const double *extra, int scale_rotations, fe_mesh *m,
                                    eqtune_error *err);

/* The four DOFs (w1, ϑ1, w2, ϑ2) of element e. */
static inline void fe_element_dofs(const fe_mesh *m, size_t e, size_t idx[4]) {
  idx[0] = m->dof[e];
  idx[1] = m->dof[e] + 1;
  idx[2] = m->dof[e + 1];
  idx[3] = m->dof[e + 1] + 1;
}

#endif
