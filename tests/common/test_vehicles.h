/* Vehicles shared by the tests: the paper's Table 2 and a generator of random vehicles. */
#ifndef EQTUNE_TEST_VEHICLES_H
#define EQTUNE_TEST_VEHICLES_H

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "eqtune/model.h"

/* Table 2 of the seed paper; `elastic` selects the 8 Hz elastic mounts (else rigid). */
static inline eqtune_vehicle paper_vehicle(eqtune_equipment eq[3], int elastic) {
  eqtune_vehicle v = eqtune_vehicle_default();
  const double mass[3] = {1000.0, 5000.0, 1000.0}, pos[3] = {15.0, 12.5, 10.0};
  for (int i = 0; i < 3; i++) {
    eq[i] = eqtune_equipment_default();
    snprintf(eq[i].name, sizeof eq[i].name, "eq%d", i + 1);
    eq[i].mass_kg = mass[i];
    eq[i].position_m = pos[i];
    eq[i].mount = elastic ? EQTUNE_MOUNT_ELASTIC : EQTUNE_MOUNT_RIGID;
    eq[i].frequency_Hz = 8.0;
    eq[i].damping_ratio = 0.06;
  }
  v.equipment = eq;
  v.equipment_count = 3;
  return v;
}

/* xorshift64*: a fixed-seed generator, the same sequence on every machine. */
static inline double test_uniform(uint64_t *state, double lo, double hi) {
  uint64_t x = *state;
  x ^= x >> 12;
  x ^= x << 25;
  x ^= x >> 27;
  *state = x;
  const double u = (double)((x * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

/* A draw from [lo, hi): test_uniform, or a test's own distribution. */
typedef double (*test_draw)(uint64_t *state, double lo, double hi);

/* Random bogies under a body of length L (in this order of draws): centres 60-75 % of L apart,
 * symmetric; 2-3.2 t; wheelsets 1.1-1.35 m from the centre; the primary spring 1.1-2.5 MN/m and
 * its damper drawn by `damper` from [primary_damper_min, 36 kN s/m); the secondary spring
 * 0.2-0.4 MN/m and its damper from [secondary_damper_min, 40 kN s/m). */
static inline void random_bogies(uint64_t *rng, double L, eqtune_bogies *b, test_draw damper,
                                 double primary_damper_min, double secondary_damper_min) {
  const double spacing = test_uniform(rng, 0.6, 0.75) * L;
  b->positions_m[0] = 0.5 * (L + spacing);
  b->positions_m[1] = 0.5 * (L - spacing);
  b->mass_kg = test_uniform(rng, 2000.0, 3200.0);
  b->wheelset_half_spacing_m = test_uniform(rng, 1.1, 1.35);
  b->primary.stiffness_N_m = test_uniform(rng, 1.1e6, 2.5e6);
  b->primary.damping_Ns_m = damper(rng, primary_damper_min, 3.6e4);
  b->secondary.stiffness_N_m = test_uniform(rng, 2e5, 4e5);
  b->secondary.damping_Ns_m = damper(rng, secondary_damper_min, 4e4);
}

/* n random units unit1..unitN on a body of length L (in this order of draws, per unit): mass
 * 300 kg to mass_max_kg, anywhere on the body, rigid when (index + j) % 3 == 0 else elastic at
 * 4-15 Hz with a damping ratio drawn by `damping` from [damping_min, 0.15). */
static inline void random_units(uint64_t *rng, double L, int index, int n, eqtune_equipment *eq,
                                double mass_max_kg, test_draw damping, double damping_min) {
  for (int j = 0; j < n; j++) {
    eq[j] = eqtune_equipment_default();
    snprintf(eq[j].name, sizeof eq[j].name, "unit%d", j + 1);
    eq[j].mass_kg = test_uniform(rng, 300.0, mass_max_kg);
    eq[j].position_m = test_uniform(rng, 0.0, L);
    eq[j].mount = (index + j) % 3 == 0 ? EQTUNE_MOUNT_RIGID : EQTUNE_MOUNT_ELASTIC;
    eq[j].frequency_Hz = test_uniform(rng, 4.0, 15.0);
    eq[j].damping_ratio = damping(rng, damping_min, 0.15);
  }
}

/* A random but realistic vehicle: 18-27 m body, 0..max_units units (rigid or elastic),
 * damping model and excitation cycling with `index` so that every combination occurs. */
static inline eqtune_vehicle random_vehicle(uint64_t *rng, int index, eqtune_equipment *eq,
                                            int max_units) {
  eqtune_vehicle v = eqtune_vehicle_default();
  const double L = test_uniform(rng, 18.0, 27.0);
  v.body.length_m = L;
  v.body.mass_kg = test_uniform(rng, 20000.0, 38000.0);
  v.body.bending_stiffness_Nm2 = test_uniform(rng, 2.5e9, 5.5e9);
  v.body.damping_model = (eqtune_damping_model)(index % 3);
  if (v.body.damping_model == EQTUNE_DAMPING_KELVIN_VOIGT)
    v.body.damping_value = test_uniform(rng, 0.5e6, 2.0e6);
  else
    v.body.damping_value = test_uniform(rng, 0.01, 0.025);
  v.body.damping_reference_Hz = test_uniform(rng, 8.0, 11.0);
  random_bogies(rng, L, &v.bogies, test_uniform, 1e4, 1.3e4);
  const int n = index % (max_units + 1);
  random_units(rng, L, index, n, eq, 6000.0, test_uniform, 0.02);
  v.equipment = eq;
  v.equipment_count = (size_t)n;
  v.excitation.coherent = index % 2 == 0;
  v.excitation.speed_kmh = test_uniform(rng, 150.0, 360.0);
  return v;
}

#endif
