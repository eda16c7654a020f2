/* The band-edge rule (docs/model.md, "Objectives and the band edge"): when envelope_max lies at a
 * band edge it is the tail of a resonance outside the band (at speed, the body's rigid-body
 * bounce and pitch below the band), and an objective set by it hardly depends on the layout or
 * the mounts. Every command that computes envelope_max says so once, with the remedy computed
 * for the vehicle: the objective peak_max, or a band that starts just above those resonances. */
#ifndef EQTUNE_CLI_BAND_EDGE_H
#define EQTUNE_CLI_BAND_EDGE_H

#include <stddef.h>

#include "eqtune/envelope.h"
#include "eqtune/model.h"
#include "eqtune/objective.h"

typedef struct {
  int at_edge;         /* envelope_max lies at a band edge */
  int lower;           /* ... the lower one */
  double edge_Hz;      /* that edge */
  double value;        /* envelope_max (NAN: not named in the sentence) */
  size_t rigid_count;  /* the body's bounce and pitch modes below the edge (lower edge) */
  double rigid_Hz[2];
  /* the lower band edge of the remedy, F: the first minimum of the envelope above the lower edge
   * (and above the rigid-body modes), rounded up to 0.1 Hz, checked: with the band [F, upper]
   * envelope_max is not at F. NAN when there is none (upper edge, or the check failed). */
  double remedy_low_Hz;
} band_edge_finding;

/* Whether r (the envelope of `model` over `an`) has envelope_max at a band edge, and the remedy.
 * `ws`: the workspace of r, whose response points are used (it is not changed). */
void band_edge_find(const eqtune_model *model, const eqtune_envelope_ws *ws, const eqtune_analysis *an,
                    const eqtune_envelope_summary *r, band_edge_finding *f);
/* The same for a vehicle (a model and workspace built and freed here). */
void band_edge_find_vehicle(const eqtune_vehicle *v, const eqtune_analysis *an,
                            const eqtune_envelope_summary *r, band_edge_finding *f);

/* 1 when an objective of this kind is set by envelope_max at a band edge: envelope_max itself,
 * or a peak kind whose peaks are missing (they count as envelope_max). Never a comfort kind. */
int band_edge_sets_objective(const eqtune_objective_spec *spec, const eqtune_analysis *an,
                             const eqtune_envelope_summary *r);

/* The warning sentence for a finding with at_edge (`objective`: the kind in use; NULL for a
 * command without one, which is read as envelope_max). Writes at most size bytes. */
void band_edge_sentence(const band_edge_finding *f, const eqtune_analysis *an,
                        const eqtune_objective_spec *objective, char *buf, size_t size);

#endif
