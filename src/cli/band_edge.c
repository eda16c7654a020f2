/* The band-edge rule and its computed remedy (band_edge.h). */
#include "cli/band_edge.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/modes.h"
#include "util/format.h"
#include "objective/objective_internal.h"

/* The body's rigid-body modes (bounce, pitch) below f_Hz: the first modes of the system. */
static size_t rigid_modes_below(const eqtune_model *model, double f_Hz, double out[2]) {
  enum { COUNT = 8 };
  double freq[COUNT];
  size_t found = 0, n = 0;
  if (eqtune_modes(model, COUNT, f_Hz, freq, &found, NULL) != EQTUNE_OK || found == 0) return 0;
  eqtune_mode_info info[COUNT];
  const size_t units = eqtune_model_vehicle(model)->equipment_count;
  double *unit_energy = malloc((units ? units : 1) * found * sizeof *unit_energy);
  if (!unit_energy) return 0;
  if (eqtune_modes_describe(model, found, freq, info, unit_energy, NULL) == EQTUNE_OK)
    for (size_t k = 0; k < found && n < 2; k++)
      if (info[k].kind == EQTUNE_MODE_BODY_BOUNCE || info[k].kind == EQTUNE_MODE_BODY_PITCH)
        out[n++] = info[k].frequency_Hz;
  free(unit_energy);
  return n;
}

/* The first local minimum of the envelope above f0 (on the step_Hz grid, below f1), or NAN. */
static double first_valley(eqtune_envelope_ws *ws, double f0, double f1, double step) {
  enum { CHUNK = 256 };
  double f[CHUNK], E[CHUNK], pos[CHUNK];
  double prev = NAN, prev_f = NAN;
  for (double start = f0; start < f1;) {
    size_t n = 0;
    while (n < CHUNK && start + (double)n * step <= f1) {
      f[n] = start + (double)n * step;
      n++;
    }
    if (n == 0 || eqtune_envelope_at(ws, n, f, E, pos, NULL) != EQTUNE_OK) return NAN;
    for (size_t i = 0; i < n; i++) {
      if (!isnan(prev) && E[i] > prev) return prev_f;
      prev = E[i];
      prev_f = f[i];
    }
    start += (double)n * step;
  }
  return NAN;
}

void band_edge_find(const eqtune_model *model, const eqtune_envelope_ws *ws, const eqtune_analysis *an,
                    const eqtune_envelope_summary *r, band_edge_finding *f) {
  memset(f, 0, sizeof *f);
  f->remedy_low_Hz = NAN;
  const double fm = r->envelope_max_frequency_Hz;
  f->at_edge = fm == an->band_Hz[0] || fm == an->band_Hz[1];
  if (!f->at_edge) return;
  f->lower = fm == an->band_Hz[0];
  f->edge_Hz = fm;
  f->value = r->envelope_max;
  if (!f->lower) return;
  f->rigid_count = rigid_modes_below(model, an->band_Hz[1], f->rigid_Hz);
  double start = an->band_Hz[0];
  for (size_t k = 0; k < f->rigid_count; k++) start = fmax(start, f->rigid_Hz[k]);
  /* a workspace of its own over the same points: the caller's keeps its peaks */
  size_t np = 0;
  const double *points = eqtune_envelope_ws_points(ws, &np);
  eqtune_envelope_ws *own = NULL;
  if (eqtune_envelope_ws_create_at(model, an, np, points, &own, NULL) != EQTUNE_OK) return;
  const double valley = first_valley(own, start, an->band_Hz[1], an->step_Hz);
  eqtune_envelope_ws_destroy(own);
  if (isnan(valley)) return;
  /* rounded up to 0.1 Hz while the envelope still rises toward the next peak; the check below
   * catches the rare case where that passes the peak */
  double F = ceil(valley * 10.0 - 1e-9) / 10.0;
  if (!(F < an->band_Hz[1])) return;
  eqtune_analysis a2 = *an;
  a2.band_Hz[0] = F;
  if (a2.step_Hz > a2.band_Hz[1] - a2.band_Hz[0]) return;
  eqtune_envelope_ws *w2 = NULL;
  eqtune_envelope_summary r2;
  if (eqtune_envelope_ws_create_at(model, &a2, np, points, &w2, NULL) == EQTUNE_OK &&
      eqtune_envelope_summarize(w2, &r2, NULL, NULL) == EQTUNE_OK && r2.envelope_max_frequency_Hz != F)
    f->remedy_low_Hz = F;
  eqtune_envelope_ws_destroy(w2);
}

void band_edge_find_vehicle(const eqtune_vehicle *v, const eqtune_analysis *an,
                            const eqtune_envelope_summary *r, band_edge_finding *f) {
  memset(f, 0, sizeof *f);
  f->remedy_low_Hz = NAN;
  const double fm = r->envelope_max_frequency_Hz;
  if (fm != an->band_Hz[0] && fm != an->band_Hz[1]) return;
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  if (eqtune_model_create(v, &m, NULL) == EQTUNE_OK && eqtune_envelope_ws_create(m, an, &ws, NULL) == EQTUNE_OK) {
    band_edge_find(m, ws, an, r, f);
  } else { /* no remedy computed, the finding itself stands */
    f->at_edge = 1;
    f->lower = fm == an->band_Hz[0];
    f->edge_Hz = fm;
    f->value = r->envelope_max;
  }
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
}

int band_edge_sets_objective(const eqtune_objective_spec *spec, const eqtune_analysis *an,
                             const eqtune_envelope_summary *r) {
  if (!spec || !r) return 0;
  const double fm = r->envelope_max_frequency_Hz;
  if (fm != an->band_Hz[0] && fm != an->band_Hz[1]) return 0;
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(spec->kind);
  if (!k || (k->needs & EQTUNE_NEEDS_COMFORT)) return 0;
  if (spec->kind == EQTUNE_OBJECTIVE_WEIGHTED) return !r->has_peak1 && !r->has_peak2;
  return eqtune_objective_value(spec, r) == r->envelope_max;
}

void band_edge_sentence(const band_edge_finding *f, const eqtune_analysis *an,
                        const eqtune_objective_spec *objective, char *buf, size_t size) {
  char v[40], e[40], hi[40], cause[160] = "", remedy[200] = "";
  if (isnan(f->value)) v[0] = '\0';
  else snprintf(v, sizeof v, "%.6g ", f->value);
  eqt_format_real(e, sizeof e, f->edge_Hz);
  eqt_format_real(hi, sizeof hi, an->band_Hz[1]);
  if (f->lower && f->rigid_count == 2)
    snprintf(cause, sizeof cause, "the tail of the body's rigid-body bounce and pitch (%.3g and %.3g Hz) below the band",
             f->rigid_Hz[0], f->rigid_Hz[1]);
  else if (f->lower && f->rigid_count == 1)
    snprintf(cause, sizeof cause, "the tail of the body's rigid-body mode at %.3g Hz below the band", f->rigid_Hz[0]);
  else
    snprintf(cause, sizeof cause, "the tail of a resonance %s the band", f->lower ? "below" : "above");
  const eqtune_objective_kind kind = objective ? objective->kind : EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  const int uses = kind == EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  if (!isnan(f->remedy_low_Hz)) {
    char F[40];
    eqt_format_real(F, sizeof F, f->remedy_low_Hz);
    snprintf(remedy, sizeof remedy,
             ", or --set analysis.band_Hz=[%s,%s] (the band from the envelope's first minimum above them)", F, hi);
  }
  if (uses)
    snprintf(buf, size,
             "envelope_max %slies at the band edge %s Hz: it is %s, and an objective set by it hardly "
             "depends on the layout or the mounts; use --set optimize.objective=peak_max (the highest "
             "peak inside the band)%s",
             v, e, cause, remedy);
  else
    snprintf(buf, size, "envelope_max %slies at the band edge %s Hz: it is %s; the objective %s does not use it",
             v, e, cause, eqtune_objective_kind_name(kind));
}
