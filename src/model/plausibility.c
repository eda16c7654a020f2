/* Plausibility of a valid vehicle (model.h, eqtune_vehicle_plausibility): values a real rail
 * vehicle does not have, each with the slip of units that most likely produced it. These are
 * warnings, not rules: eqtune computes any vehicle eqtune_vehicle_check accepts. The ranges are
 * wide (an order of magnitude around what passenger cars, metro cars and locomotives have: the
 * seed paper's Table 2 car body, "Research on the Influence of Under-Chassis Equipment
 * Parameters and Distribution on Car Body Vibration of High-Speed Railway Vehicle", is 25 m,
 * 1200 kg/m, EI 3.96e9 N·m², 2200 kg bogie frames, 8 Hz mounts), so that a warning means a
 * typing or unit slip, a factor of 1000 or 2π, not an unusual design. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "eqtune/model.h"
#include "util/format.h"

typedef struct {
  double factor;    /* the value times this falls in the range ... */
  const char *slip; /* ... when this slip happened */
} slip;

/* One warning if v is outside [lo, hi]: what was found, the range with its unit and the first
 * slip that brings v into the range. Returns 1 if a warning was written. */
static int check_range(eqtune_issue *out, const char *key, double v, const char *found_extra,
                       double lo, double hi, const char *what, const slip *slips, size_t n_slips) {
  if (!(v < lo || v > hi)) return 0;
  char found[96], range_lo[32], range_hi[32], expected[160], hint[80] = "";
  eqt_format_real(found, sizeof found, v);
  if (found_extra) {
    const size_t len = strlen(found);
    snprintf(found + len, sizeof found - len, "%s", found_extra);
  }
  eqt_format_real(range_lo, sizeof range_lo, lo);
  eqt_format_real(range_hi, sizeof range_hi, hi);
  for (size_t i = 0; i < n_slips; i++) {
    const double w = v * slips[i].factor;
    if (w >= lo && w <= hi) {
      snprintf(hint, sizeof hint, ": %s", slips[i].slip);
      break;
    }
  }
  snprintf(expected, sizeof expected, "%s from %s to %s%s", what, range_lo, range_hi, hint);
  eqtune_issue_set(out, key, found, expected);
  return 1;
}

size_t eqtune_vehicle_plausibility(const eqtune_vehicle *v, eqtune_issue *out, size_t max) {
  static const slip MM_AS_M[] = {{1e-3, "mm as m?"}, {1e-2, "cm as m?"}};
  static const slip TONNES[] = {{1e3, "tonnes as kg?"}, {1e-3, "g as kg?"}};
  static const slip EI_UNITS[] = {{1e3, "kN·m² as N·m²?"}, {1e6, "MN·m² as N·m²?"},
                                  {1e9, "GN·m² as N·m²?"}, {1e-3, "N·mm² as N·m²?"}};
  static const slip STIFFNESS[] = {{1e3, "kN/m (or N/mm) as N/m?"}, {1e6, "MN/m as N/m?"}};
  static const slip RAD_S[] = {{1.0 / 6.283185307179586, "rad/s as Hz?"}, {6.283185307179586, "Hz as rad/s?"}};
#define N_OF(a) (sizeof a / sizeof a[0])
  eqtune_issue scratch;
  size_t n = 0;
#define NEXT (n < max ? &out[n] : &scratch)
  const eqtune_body *b = &v->body;
  n += (size_t)check_range(NEXT, "body.length_m", b->length_m, NULL, 5.0, 60.0,
                           "a car body length (m)", MM_AS_M, N_OF(MM_AS_M));
  if (b->length_m > 0) {
    char extra[64], mpl[32];
    eqt_format_real(mpl, sizeof mpl, b->mass_kg / b->length_m);
    snprintf(extra, sizeof extra, " (%s kg per metre of body)", mpl);
    /* the range is per metre; the slip is the same factor on the whole mass */
    const double per_m = b->mass_kg / b->length_m;
    if (per_m < 100.0 || per_m > 10000.0) {
      slip s[N_OF(TONNES)];
      memcpy(s, TONNES, sizeof s);
      char found[96], expected[160], hint[40] = "";
      eqt_format_real(found, sizeof found, b->mass_kg);
      snprintf(found + strlen(found), sizeof found - strlen(found), "%s", extra);
      for (size_t i = 0; i < N_OF(TONNES); i++)
        if (per_m * s[i].factor >= 100.0 && per_m * s[i].factor <= 10000.0) {
          snprintf(hint, sizeof hint, ": %s", s[i].slip);
          break;
        }
      snprintf(expected, sizeof expected, "a body mass of 100 to 10000 kg per metre of body%s", hint);
      eqtune_issue_set(NEXT, "body.mass_kg", found, expected);
      n++;
    }
  }
  n += (size_t)check_range(NEXT, "body.bending_stiffness_Nm2", b->bending_stiffness_Nm2, NULL, 1e7,
                           1e12, "a car body's bending stiffness (N·m²)", EI_UNITS, N_OF(EI_UNITS));
  n += (size_t)check_range(NEXT, "bogies.mass_kg", v->bogies.mass_kg, NULL, 200.0, 20000.0,
                           "a bogie frame mass (kg)", TONNES, N_OF(TONNES));
  n += (size_t)check_range(NEXT, "bogies.primary.stiffness_N_m", v->bogies.primary.stiffness_N_m,
                           NULL, 1e4, 1e9, "a primary stiffness per wheelset (N/m)", STIFFNESS,
                           N_OF(STIFFNESS));
  n += (size_t)check_range(NEXT, "bogies.secondary.stiffness_N_m", v->bogies.secondary.stiffness_N_m,
                           NULL, 1e4, 1e9, "a secondary stiffness per bogie (N/m)", STIFFNESS,
                           N_OF(STIFFNESS));
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    char key[128];
    if (e->spring == EQTUNE_SPRING_BY_STIFFNESS) {
      /* the stated number is the stiffness: the frequency it gives on the unit's mass is judged,
       * under the key the user wrote (a unit slip in k moves f by its square root) */
      snprintf(key, sizeof key, "equipment.%s.stiffness_N_m", e->name);
      char extra[96], k[32];
      eqt_format_real(k, sizeof k, e->stiffness_N_m);
      snprintf(extra, sizeof extra, " Hz (from stiffness_N_m = %s on mass_kg)", k);
      n += (size_t)check_range(NEXT, key, eqtune_equipment_mount_values(e).frequency_Hz, extra, 1.0,
                               40.0, "an under-floor unit's mount frequency (Hz)", NULL, 0);
      continue;
    }
    snprintf(key, sizeof key, "equipment.%s.frequency_Hz", e->name);
    n += (size_t)check_range(NEXT, key, e->frequency_Hz, NULL, 1.0, 40.0,
                             "an under-floor unit's mount frequency (Hz)", RAD_S, N_OF(RAD_S));
  }
#undef NEXT
#undef N_OF
  return n;
}
