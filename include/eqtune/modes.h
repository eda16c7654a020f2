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

/* ---- Mode shapes, kinetic-energy shares and labels (src/modes/shapes.c) ------------------
 *
 * At an undamped natural frequency the attachment system (I − G T) Z = 0 is singular; its null
 * vector is the body displacement at the attachments, F = T Z the attachment forces, and the
 * body shape follows by superposition, Z(x) = Σ_a F_a G(x, l_a). The bogie frames move as
 * K_s Z(l_b), an elastic unit as K_j Z(l_j), a rigid unit with the body. The kinetic energy
 * ω²/2·m·z² of each part (body: ω²/2 ∫ρ Z(x)² dx) divided by the total gives its share (the
 * shares sum to 1). The label (docs/model.md, "Mode labels"):
 *   - the largest of three groups decides: the body (with the rigid units, which move with it),
 *     the two bogie frames together, the elastic units together;
 *   - a body mode is bounce or pitch when at least half of the body's own kinetic energy is in
 *     its rigid-body part (the ρ-weighted least-squares fit a + b (x − L/2)): bounce when the
 *     a part holds more than the b part, else pitch; otherwise it is bending, of order
 *     (nodes of the flexible part Z − a − b (x − L/2)) − 1, at least 1;
 *   - a bogie mode has order 1 or 2 (the frame in bogies.positions_m order) when that frame
 *     holds at least 2/3 of the bogie energy, else 0 with bogie_phase +1 (frames in phase) or
 *     −1 (in antiphase);
 *   - an equipment mode names the elastic unit with the largest share (ties within 1e-9:
 *     the lowest index).
 * Mixed modes get the dominant kind; besides, every elastic unit with at least 25 % of the
 * mode's kinetic energy is named (eqtune_mode_named_units, eqtune_mode_label): the split modes
 * of a heavy unit and the first bending are "body_bending 1 + transformer", the in-phase and
 * anti-phase modes of two equal units "eq1+eq3". */
typedef enum {
  EQTUNE_MODE_BODY_BOUNCE = 0,
  EQTUNE_MODE_BODY_PITCH = 1,
  EQTUNE_MODE_BODY_BENDING = 2,
  EQTUNE_MODE_BOGIE = 3,
  EQTUNE_MODE_EQUIPMENT = 4,
  EQTUNE_MODE_KIND_COUNT
} eqtune_mode_kind;

/* "body_bounce", "body_pitch", "body_bending", "bogie", "equipment"; NULL out of range. */
const char *eqtune_mode_kind_name(eqtune_mode_kind kind);

typedef struct {
  double frequency_Hz;
  eqtune_mode_kind kind;
  int order;             /* body_bending: 1, 2, ...; bogie: 1, 2 or 0 (both frames); else 0 */
  int unit;              /* equipment: the unit's index; else -1 */
  int bogie_phase;       /* bogie with order 0: +1 frames in phase, −1 in antiphase; else 0 */
  int body_nodes;        /* sign changes of the body's flexible part along the body */
  double body_rigid_share; /* part of the body's own kinetic energy in its rigid-body motion */
  double energy_body;    /* kinetic-energy shares, summing to 1 with the two below */
  double energy_bogie[2];  /* each frame, in bogies.positions_m order */
  double *energy_unit;   /* equipment_count shares, in the caller's buffer (NULL if none) */
} eqtune_mode_info;

/* Shapes, shares and labels of `count` undamped modes at frequencies_Hz (> 0, normally the
 * output of eqtune_modes). `unit_energy` holds count × equipment_count doubles (may be NULL
 * when there is no equipment); out[k].energy_unit points to its k-th row. A frequency that
 * is not a natural frequency gets the shape of the smallest singular vector of the system
 * (meaningless, but no error). EQTUNE_EINVAL for a bad argument, EQTUNE_ENOMEM,
 * EQTUNE_ELAPACK, EQTUNE_ENUMERIC (no finite shape). */
eqtune_status eqtune_modes_describe(const eqtune_model *model, size_t count,
                                    const double *frequencies_Hz, eqtune_mode_info *out,
                                    double *unit_energy, eqtune_error *err);

/* The units the label of `info` (a mode of `model`, from eqtune_modes_describe) names, in
 * index order: every elastic unit with at least 25 % of the mode's kinetic energy, and an
 * equipment mode's own unit. Writes their indices to `units` (room for equipment_count) and
 * returns their number. */
size_t eqtune_mode_named_units(const eqtune_model *model, const eqtune_mode_info *info,
                               size_t *units);

/* The label of `info` as text: the kind with its order when it has one ("body_bounce",
 * "body_bending 1", "bogie 2"), then " + " and the named units joined by "+"
 * ("body_bending 1 + transformer"); an equipment mode is its units alone ("eq1+eq3"). Writes
 * at most size bytes (cut, always terminated when size > 0) and returns the length of the
 * whole label, as snprintf does. */
size_t eqtune_mode_label(const eqtune_model *model, const eqtune_mode_info *info, char *buf,
                         size_t size);

/* The mode shape at the natural frequency frequency_Hz, mass-normalised (∫ρZ² + Σ m z² = 1 kg
 * times 1 m², i.e. modal mass 1) with the attachment of largest |Z| moving up: body
 * displacement at the n positions x_m (each in [0, L]) into body, the two bogie frames into
 * bogie (2 values) and the units into unit (equipment_count values). Any output may be NULL.
 * Errors as for eqtune_modes_describe. */
eqtune_status eqtune_mode_shape(const eqtune_model *model, double frequency_Hz, size_t n,
                                const double *x_m, double *body, double *bogie, double *unit,
                                eqtune_error *err);

/* The first body bending frequency with every unit rigid (the pairing frequency of
 * "bending_split"): the lowest undamped mode of a copy of the vehicle with mount = rigid
 * labelled body_bending of order 1 (Table 2: 9.235 Hz). EQTUNE_ENUMERIC when none is found
 * among the first 64 modes. */
eqtune_status eqtune_first_bending_Hz(const eqtune_model *model, double *f_Hz,
                                      eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_MODES_H */
