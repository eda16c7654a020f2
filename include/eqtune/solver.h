/* eqtune: the exact frequency-response solver (Green's-function method of the seed paper,
 * Section II, with the corrections of docs/model.md §5).
 *
 * A solver is a workspace bound to one model and one sorted set of response points. All
 * per-frequency work (the Green's function between attachments, the attachment system
 * (I − G T) Z = G C, the attachment forces) is done once per frequency and reused for every
 * response point; the response at the points is then swept along the body at O(points +
 * attachments) cost (docs/model.md, "Evaluation").
 *
 * Thread safety: a solver is not shared between threads; the model it reads is. Complex numbers
 * cross the API as interleaved (re, im) pairs of doubles.
 */
#ifndef EQTUNE_SOLVER_H
#define EQTUNE_SOLVER_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct eqtune_solver eqtune_solver;

/* Create a workspace for `model` and `point_count` response positions x_m (any order, each in
 * [0, L]; copied). The model must outlive the solver. */
eqtune_status eqtune_solver_create(const eqtune_model *model, size_t point_count,
                                   const double *x_m, eqtune_solver **out, eqtune_error *err);
void eqtune_solver_destroy(eqtune_solver *solver); /* NULL does nothing */

size_t eqtune_solver_point_count(const eqtune_solver *solver);
const double *eqtune_solver_points(const eqtune_solver *solver); /* as given, borrowed */

/* Complex response H(x_k, f) of `quantity` at every response point, written to
 * h_reim[2k], h_reim[2k+1] (2·point_count doubles). frequency_Hz > 0. */
eqtune_status eqtune_solver_frf(eqtune_solver *solver, double frequency_Hz,
                                eqtune_quantity quantity, double *h_reim, eqtune_error *err);

/* Envelope at one frequency: max_k |H(x_k, f)| and the x_k where it sits. Values equal within
 * 1e-12 (relative) are ties, resolved to the smallest x, so that a symmetric vehicle reports
 * a position that does not depend on rounding. */
eqtune_status eqtune_solver_envelope(eqtune_solver *solver, double frequency_Hz,
                                     eqtune_quantity quantity, double *value,
                                     double *position_m, eqtune_error *err);

/* Responses of the rigid bodies at one frequency, per unit track amplitude, for `quantity`:
 * bogie frames (2 complex values, in the order of bogies.positions_m), equipment units
 * (equipment_count complex values; a rigid unit moves with the body), and the body itself at
 * each attachment (2 + equipment_count values, bogies first). Any output may be NULL. */
eqtune_status eqtune_solver_attachments(eqtune_solver *solver, double frequency_Hz,
                                        eqtune_quantity quantity, double *bogie_reim,
                                        double *equipment_reim, double *body_at_attachment_reim,
                                        eqtune_error *err);

/* The free–free Green's function G(x, ξ) of the bare body at one frequency (paper eq. (32),
 * errata 2–3): displacement at x per unit force at ξ, in m/N. For tests and studies. */
eqtune_status eqtune_green(const eqtune_model *model, double frequency_Hz, double x_m,
                           double xi_m, double *g_reim, eqtune_error *err);
/* Its x-derivatives of order 0..3 at x (d^n G / dx^n), g_reim[2n], g_reim[2n+1]. */
eqtune_status eqtune_green_derivatives(const eqtune_model *model, double frequency_Hz,
                                       double x_m, double xi_m, double *g_reim,
                                       eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_SOLVER_H */
