/* Internal entry points of the FE module: formulation switches for accuracy studies and a bare
 * free–free beam for the analytic test. Not part of the public contract. */
#ifndef EQTUNE_FE_INTERNAL_H
#define EQTUNE_FE_INTERNAL_H

#include <stddef.h>

#include "eqtune/fe.h"

typedef struct {
  /* 1 (default): floating frame, the body's rigid-body motion carried by the two end
   * displacements and never multiplied by the bending stiffness (see fe_mesh.h). 0: the plain nodal
   * formulation, one banded solve (FRF) and dsygv(K, M) (modes), kept to show what goes wrong. */
  int floating_frame;
  /* 1 (default): rotations carried as s·θ with s the mean element length, so every entry of an
   * element matrix has the same scale. 0: θ in radians. */
  int scale_rotations;
  /* FRF: corrections after the first banded solve (floating frame only), >= 0. Default 20;
   * convergence takes 2–3 at 100 elements, 5–6 at 800 (fe_frf.c, fe_solve). */
  int max_refinements;
} eqtune_fe_options;

eqtune_fe_options eqt_fe_options_default(void);

/* eqtune_fe_create / eqtune_fe_modes with explicit options (NULL: defaults). */
eqtune_status eqt_fe_create_with(const eqtune_model *model, size_t element_count_target,
                                    size_t extra_node_count, const double *extra_nodes_x_m,
                                    const eqtune_fe_options *options, eqtune_fe **out,
                                    eqtune_error *err);
eqtune_status eqt_fe_modes_with(const eqtune_model *model, size_t element_count,
                                   size_t count, const eqtune_fe_options *options,
                                   double *frequencies_Hz, size_t *found, eqtune_error *err);

/* Corrections the last FRF solve used (0: the first solve was kept), or -1 before any solve. */
int eqt_fe_last_refinements(const eqtune_fe *fe);

/* Natural frequencies (Hz, ascending) of a bare uniform free–free beam (no suspension) with
 * `element_count` equal elements: the two rigid-body modes first (≈ 0: below 1e-13 Hz
 * measured), then the flexible ones. Floating frame with a spectral shift σ = ω₁² (the
 * free–free stiffness is singular) and Rayleigh quotients, as eqtune_fe_modes. */
eqtune_status eqt_fe_beam_modes(double length_m, double mass_kg, double bending_stiffness_Nm2,
                                   size_t element_count, size_t count, double *frequencies_Hz,
                                   size_t *found, eqtune_error *err);

#endif
