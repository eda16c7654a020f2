/* The tuned-absorber (fixed-point) estimate of a unit's mount (include/eqtune/modes.h).
 *
 * A suspended unit acts on the body's first bending mode as a tuned mass damper on a
 * single-degree-of-freedom primary system. Den Hartog's fixed-point tuning of an undamped
 * primary system under harmonic force gives, for the mass ratio μ of the absorber to the
 * primary's modal mass,
 *     f = f_b / (1 + μ),      ζ = sqrt(3 μ / (8 (1 + μ)³))
 * (J. P. Den Hartog, Mechanical Vibrations; the dynamic-vibration-absorber design that
 * "Research on the Influence of Under-Chassis Equipment Parameters and Distribution on Car
 * Body Vibration of High-Speed Railway Vehicle" cites among the studies of suspended
 * equipment, its Introduction). The primary system here is the whole vehicle without unit i and with every
 * other unit rigidly attached: its first bending mode (frequency f_b), mass-normalised, has
 * the value φ(x_i) at the unit's position, so its modal mass there is 1/φ(x_i)² and
 * μ = m_i φ(x_i)². */
#include <math.h>
#include <stdlib.h>

#include "eqtune/modes.h"

eqtune_status eqtune_fixed_point_estimate(const eqtune_vehicle *vehicle, size_t unit,
                                          eqtune_fixed_point *out, eqtune_error *err) {
  if (!vehicle || !out || unit >= vehicle->equipment_count)
    return eqtune_error_set(err, EQTUNE_EINVAL, "fixed point: bad argument");
  const size_t n = vehicle->equipment_count;
  const eqtune_equipment *u = &vehicle->equipment[unit];
  eqtune_equipment *eq = malloc((n ? n : 1) * sizeof *eq);
  if (!eq) return eqtune_error_set(err, EQTUNE_ENOMEM, "fixed point: out of memory");
  size_t k = 0;
  for (size_t j = 0; j < n; j++) {
    if (j == unit) continue;
    eq[k] = vehicle->equipment[j];
    eq[k].mount = EQTUNE_MOUNT_RIGID;
    k++;
  }
  eqtune_vehicle primary = *vehicle;
  primary.equipment = k ? eq : NULL;
  primary.equipment_count = k;
  eqtune_model *m = NULL;
  double f_b = NAN, phi = NAN;
  eqtune_status st = eqtune_model_create(&primary, &m, err);
  if (st == EQTUNE_OK) st = eqtune_first_bending_Hz(m, &f_b, err);
  if (st == EQTUNE_OK) st = eqtune_mode_shape(m, f_b, 1, &u->position_m, &phi, NULL, NULL, err);
  eqtune_model_destroy(m);
  free(eq);
  if (st != EQTUNE_OK) return st;
  const double mu = u->mass_kg * phi * phi;
  out->bending_Hz = f_b;
  out->modal_mass_kg = 1.0 / (phi * phi);
  out->mass_ratio = mu;
  out->frequency_Hz = f_b / (1.0 + mu);
  out->damping_ratio = sqrt(3.0 * mu / (8.0 * (1.0 + mu) * (1.0 + mu) * (1.0 + mu)));
  return EQTUNE_OK;
}
