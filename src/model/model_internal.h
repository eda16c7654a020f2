/* Internal layout of eqtune_model, shared by the solver and the FE module. */
#ifndef EQTUNE_MODEL_INTERNAL_H
#define EQTUNE_MODEL_INTERNAL_H

#include <complex.h>

#include "eqtune/model.h"

/* Attachments are the points where the body is loaded: index 0 and 1 are the bogies (in the
 * order of bogies.positions_m), index 2 + j is equipment unit j. */
enum { EQTUNE_BOGIE_COUNT = 2 };

struct eqtune_model {
  eqtune_vehicle vehicle;      /* vehicle.equipment points to `equipment` below */
  eqtune_equipment *equipment; /* owned copy */
  double rho_kg_m;             /* body mass per length */
  size_t attachment_count;     /* 2 + equipment_count */
  double *attachment_x_m;      /* [attachment_count] */
  size_t *attachment_order;    /* attachment indices sorted by position (stable) */
  /* Wheelset of bogie i at bogies.positions_m[i] + (w ? -1 : +1)·half spacing; its time delay
   * behind the leading wheelset (0 for coherent excitation). */
  double wheelset_x_m[EQTUNE_BOGIE_COUNT][2];
  double wheelset_delay_s[EQTUNE_BOGIE_COUNT][2];
};

/* Complex bending stiffness D(ω) for the body's damping model (interface spec §1). */
double complex eqt_model_bending_stiffness(const eqtune_model *m, double omega_rad_s);

/* Sum of the complex wheelset inputs of bogie i per unit track amplitude Z_w:
 * Σ_w e^{−iω τ_w} (2 for coherent excitation). */
double complex eqt_model_bogie_input(const eqtune_model *m, int bogie, double omega_rad_s);

/* Elastic equipment: k = m (2π f)² and c = 2 ζ √(k m) (paper eqs. (33), (34)). */
void eqt_equipment_spring(const eqtune_equipment *e, double *k_N_m, double *c_Ns_m);

#endif
