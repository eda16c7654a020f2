/* eqtune: an independent finite-element model of the vehicle (interface spec section 1), for
 * cross-checking the exact Green's-function solver (solver.h) and for studies.
 *
 * Model. The body is a free–free Euler–Bernoulli beam meshed with Hermite cubic elements
 * (consistent mass); its bending stiffness is D(ω)/EI times the undamped stiffness, which
 * represents every damping model of the spec exactly. Bogie frames (bounce), elastic equipment
 * (spring k = m(2πf)², damper c = 2ζ√(km)) are extra degrees of freedom; rigid equipment is a
 * point mass on the body node at its position. Wheelsets follow the track: wheelset w of bogie
 * i moves as Z_w e^{−iωτ_iw}, so the primary suspension pushes the bogie with
 * (k_p + iωc_p)·Σ_w e^{−iωτ_iw}. Harmonic convention z(t) = Re(Z e^{iωt}); SI units.
 *
 * Mesh. Nodes sit at both ends, at every attachment (bogies, equipment) and at every extra
 * position the caller asks for, so responses there are nodal values, not interpolations. Each
 * gap between consecutive such positions gets max(1, round(gap / (L / element_count_target)))
 * equal elements, so the element count is close to, not exactly, the target. Positions within
 * 1e-9·L of each other are one node. Very short elements make the solve ill-conditioned, so
 * distinct positions must keep a minimum gap g = max(1e-4·L, (1200·eps·EI/k_s)^(1/3)) (2.5 mm
 * for the paper's vehicle; eps = DBL_EPSILON, k_s the secondary stiffness): two attachments (or
 * an attachment and a body end) closer than g but not within 1e-9·L are refused, and an extra
 * position closer than g to another node gets no node of its own (eqtune_fe_frf interpolates
 * there, 1e-4 of the way into an element or less, which is as accurate as the node).
 *
 * Accuracy. Measured against an exact dynamic-stiffness solution (tests/fe/test_fe.c --measure):
 * the paper's Table 2 vehicle with the three units elastic at 8 Hz (rigid: in parentheses),
 * coherent excitation, 591 frequencies 0.5–30 Hz, at the body ends, bogies, equipment and
 * centre. "envelope" = max over points of |H_fe − H| / max over points of |H|, worst frequency;
 * "pointwise" = worst |H_fe − H| / |H| (large where one point sits near its own anti-resonance;
 * near a resonance peak the error is the mode's frequency error times ~2/η).
 *     elements (target)     25       50       100      200      400      800
 *     FRF envelope        1.1e-5   1.2e-6   7.2e-8   4.5e-9   2.8e-10  1.8e-11
 *                        (2.3e-5   2.5e-6   1.5e-7   9.6e-9   6.0e-10  3.8e-11)
 *     FRF pointwise       2.6e-4   3.5e-5   2.2e-6   1.4e-7   8.7e-9   5.4e-10
 *     modes (first 10)    1.6e-5   1.6e-6   1.0e-7   6.4e-9   4.0e-10  2.5e-11
 *     (first 7, rigid)    1.2e-5   1.1e-6   7.0e-8   4.4e-9   2.7e-10  1.7e-11
 * i.e. h^4 convergence with no round-off floor up to 800 elements (target 25 gives 28 elements
 * on this vehicle). The body is solved in a floating frame: its motion is split into a rigid-body
 * part (the displacements of the two ends) and a flexible part vanishing at both ends, and the
 * bending stiffness only ever acts on the flexible part. A plain nodal formulation recovers the
 * rigid-body motion on the soft suspension from a matrix with entries ~12EI/h³ and loses digits
 * to cancellation as h shrinks: measured FRF 3.0e-7, 7.5e-6, 1.2e-4, 2.2e-3 and modes 8.6e-7,
 * 5.3e-5, 1.0e-3, 3.5e-3 at 100, 200, 400, 800 elements (src/fe/fe_mesh.h explains why and how).
 * For a cross-check at 1e-6, use 200 elements (or more): 100 meets 1e-6 relative to the
 * envelope but not pointwise near peaks. Cost: ~0.1 ms per frequency at 250 elements, 0.4 ms at
 * 750 (optimised build); modes 0.01 s at 100 elements, 0.4 s at 400, 2.5 s at 800.
 * Between nodes eqtune_fe_frf interpolates with the element's Hermite shape functions, whose
 * own error is O(h^4) too (2.3e-7 relative at 100 elements); nodes are exact to the figures
 * above, so pass the points you care about as extra nodes.
 *
 * Thread safety: an eqtune_fe is a workspace used by one thread at a time; the model it reads
 * may be shared. Complex numbers cross the API as interleaved (re, im) pairs of doubles.
 */
#ifndef EQTUNE_FE_H
#define EQTUNE_FE_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct eqtune_fe eqtune_fe;

/* Mesh `model` with about `element_count_target` (>= 1, <= 1000000) body elements, nodes at
 * every attachment and at the `extra_node_count` positions extra_nodes_x_m (any order, each
 * in [0, L]; read during the call only; merged as described under "Mesh" above). Allocates
 * every workspace the frequency solves need. The model is borrowed and must outlive the FE
 * object. On failure *out is untouched: EQTUNE_EINVAL for a bad argument or two attachments
 * closer than the minimum gap (the message names both positions), EQTUNE_ENOMEM. */
eqtune_status eqtune_fe_create(const eqtune_model *model, size_t element_count_target,
                               size_t extra_node_count, const double *extra_nodes_x_m,
                               eqtune_fe **out, eqtune_error *err);
/* NULL does nothing. */
void eqtune_fe_destroy(eqtune_fe *fe);

/* The mesh: node positions (m, ascending, borrowed until eqtune_fe_destroy) and the number of
 * body elements (node count − 1). */
size_t eqtune_fe_node_count(const eqtune_fe *fe);
const double *eqtune_fe_nodes(const eqtune_fe *fe);
size_t eqtune_fe_element_count(const eqtune_fe *fe);

/* Complex body displacement H(x_k, f) per unit track amplitude Z_w (dimensionless) at the `n`
 * positions x_m (each in [0, L]), written to h_reim[2k], h_reim[2k+1] (2n doubles). A position
 * within 1e-9·L of a node gets the nodal value; any other is interpolated within its element
 * with the Hermite shape functions (see the accuracy note above). Velocity and acceleration
 * are iωH and −ω²H. frequency_Hz finite and >= 0 (at 0 the static response, H = 1). One
 * factorisation per frequency: calls at the frequency of the previous solve reuse it.
 * On failure h_reim is untouched: EQTUNE_EINVAL for a bad argument, EQTUNE_ENUMERIC for a
 * singular or non-finite system (only at an undamped resonance) or a refinement that does not
 * converge (not seen up to 4000 elements), EQTUNE_ELAPACK if LAPACK refuses its arguments. */
eqtune_status eqtune_fe_frf(eqtune_fe *fe, double frequency_Hz, size_t n, const double *x_m,
                            double *h_reim, eqtune_error *err);

/* Complex displacements per unit track amplitude at one frequency, the convention of
 * eqtune_solver_attachments with quantity = displacement: bogie frames (2 values, in the order
 * of bogies.positions_m), equipment units (equipment_count values; a rigid unit moves with the
 * body node it sits on), and the body at each attachment (2 + equipment_count values, bogies
 * first). Any output may be NULL. Failure as for eqtune_fe_frf; outputs untouched. */
eqtune_status eqtune_fe_attachments(eqtune_fe *fe, double frequency_Hz, double *bogie_reim,
                                    double *equipment_reim, double *body_at_attachment_reim,
                                    eqtune_error *err);

/* Undamped natural frequencies of the whole system (body, bogies, elastic equipment;
 * wheelsets fixed; every damper and the body damping removed), in Hz, ascending, from a mesh
 * of about `element_count` elements (1..2000; nodes at the attachments). Writes
 * min(count, degrees of freedom) values to frequencies_Hz and their number to *found. Only
 * frequencies well below the mesh cut-off are meaningful (accuracy note above: the first ten
 * modes of the Table 2 vehicle to 1e-7 at 100 elements, 6e-9 at 200). Dense LAPACK dsygvx on
 * the floating-frame matrices: O(n³) time and 2n² doubles of memory for n ≈ 2·element_count
 * degrees of freedom, allocated and freed inside the call. On failure the outputs are
 * untouched (EQTUNE_EINVAL, EQTUNE_ENOMEM, EQTUNE_ELAPACK, EQTUNE_ENUMERIC). */
eqtune_status eqtune_fe_modes(const eqtune_model *model, size_t element_count, size_t count,
                              double *frequencies_Hz, size_t *found, eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_FE_H */
