/* eqtune: the undamped natural frequencies of the whole system (interface spec §1 "modes").
 *
 * The modes module sits above both the exact solver (solver.h) and the finite-element model
 * (fe.h): the roots of the exact characteristic function are bracketed by the FE eigenvalues,
 * so neither of those two peers depends on the other (docs/architecture.md).
 */
#ifndef EQTUNE_MODES_H
#define EQTUNE_MODES_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Undamped natural frequencies of the whole system (body, bogies, elastic equipment;
 * wheelsets fixed), ascending: the roots of the characteristic determinant of the undamped
 * Green's-function system. Writes min(count, available) values to frequencies_Hz and their
 * number to *found, where the available modes are those below max_Hz (when > 0) and below the
 * highest frequency the solver handles for this body (κL = 300, about 42 kHz for the paper's
 * body): asking for more than there are is not an error, *found < count tells. */
eqtune_status eqtune_modes(const eqtune_model *model, size_t count, double max_Hz,
                           double *frequencies_Hz, size_t *found, eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_MODES_H */
