/* The tuned-absorber (Den Hartog fixed-point) estimate beside a recommendation of tune and
 * optimize (docs/constraints.md, "Why a frequency is recommended"): per elastic unit of the
 * reported design, the mass ratio on the primary system's first bending mode, the estimated
 * frequency and damping ratio, and how far the recommendation is from them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"
#include "eqtune/modes.h"

int opt_design_varies_frequency(const eqtune_design *d) {
  for (size_t i = 0; i < eqtune_design_dimension(d); i++)
    if (eqtune_design_param(d, i) == EQTUNE_PARAM_FREQUENCY) return 1;
  return 0;
}

int opt_fixed_points_at(const opt_session *os, const double *x, opt_fixed_points *out) {
  memset(out, 0, sizeof *out);
  const eqtune_vehicle *base = eqtune_design_base(os->design);
  const size_t n = base->equipment_count;
  out->equipment = malloc((n ? n : 1) * sizeof *out->equipment);
  out->estimate = malloc((n ? n : 1) * sizeof *out->estimate);
  if (!out->equipment || !out->estimate) {
    error_msg("out of memory");
    opt_fixed_points_free(out);
    return EXIT_FAILURE_OTHER;
  }
  eqtune_design_apply(os->design, x, &out->vehicle, out->equipment);
  out->count = n;
  for (size_t j = 0; j < n; j++) {
    if (out->equipment[j].mount != EQTUNE_MOUNT_ELASTIC) continue;
    eqtune_error err;
    if (eqtune_fixed_point_estimate(&out->vehicle, j, &out->estimate[j], &err) != EQTUNE_OK) {
      error_msg("%s: the fixed-point estimate of %s: %s", os->s.problem->path,
                out->equipment[j].name, err.msg);
      opt_fixed_points_free(out);
      return EXIT_FAILURE_OTHER;
    }
  }
  out->computed = 1;
  return 0;
}

void opt_fixed_points_free(opt_fixed_points *fp) {
  free(fp->equipment);
  free(fp->estimate);
  memset(fp, 0, sizeof *fp);
}

/* (recommended − estimate) / estimate in per cent */
static double percent(double recommended, double estimate) {
  return 100.0 * (recommended - estimate) / estimate;
}

void json_write_fixed_points(json_writer *w, const opt_fixed_points *fp) {
  json_key(w, "fixed_point");
  json_begin_object(w);
  for (size_t j = 0; fp->computed && j < fp->count; j++) {
    const eqtune_equipment *e = &fp->equipment[j];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    const eqtune_fixed_point *f = &fp->estimate[j];
    json_key(w, e->name);
    json_begin_object(w);
    json_key_number(w, "mass_ratio", f->mass_ratio);
    json_key_number(w, "frequency_Hz", f->frequency_Hz);
    json_key_number(w, "damping_ratio", f->damping_ratio);
    json_key_number(w, "bending_Hz", f->bending_Hz);
    json_key_number(w, "modal_mass_kg", f->modal_mass_kg);
    json_key_number(w, "recommended_frequency_Hz", e->frequency_Hz);
    json_key_number(w, "frequency_difference_percent", percent(e->frequency_Hz, f->frequency_Hz));
    json_key_number(w, "recommended_damping_ratio", e->damping_ratio);
    json_key_number(w, "damping_difference_percent", percent(e->damping_ratio, f->damping_ratio));
    json_end_object(w);
  }
  json_end_object(w);
}

void table_fixed_points(output *o, const opt_fixed_points *fp) {
  if (!fp->computed) return;
  static const record_column cols[] = {
      {"tuned-absorber estimate", NULL, 1, 24}, {"mass ratio", "%.4g", 0, 10},
      {"f_b [Hz]", "%.4f", 0, 9},               {"estimate [Hz]", "%.4f", 0, 13},
      {"recommended [Hz]", "%.4f", 0, 16},      {"f diff %", "%+.1f", 0, 8},
      {"zeta estimate", "%.4g", 0, 13},         {"zeta", "%.4g", 0, 7},
      {"zeta diff %", "%+.1f", 0, 11}};
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 9, cols, 0);
  for (size_t j = 0; j < fp->count; j++) {
    const eqtune_equipment *e = &fp->equipment[j];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    const eqtune_fixed_point *f = &fp->estimate[j];
    record_text(&t, e->name);
    record_number(&t, f->mass_ratio);
    record_number(&t, f->bending_Hz);
    record_number(&t, f->frequency_Hz);
    record_number(&t, e->frequency_Hz);
    record_number(&t, percent(e->frequency_Hz, f->frequency_Hz));
    record_number(&t, f->damping_ratio);
    record_number(&t, e->damping_ratio);
    record_number(&t, percent(e->damping_ratio, f->damping_ratio));
    record_end_row(&t);
  }
  record_end(&t);
  fputs("(Den Hartog: f = f_b/(1+mu), zeta = sqrt(3 mu/(8 (1+mu)^3)); one unit on one mode, "
        "docs/constraints.md)\n", o->mem);
}
