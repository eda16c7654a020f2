/* The vehicle model: defaults, physical validation, and the immutable model object. */
#include "model/model_internal.h"
#include "util/format.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const double TWO_PI = 6.283185307179586476925286766559;

eqtune_vehicle eqtune_vehicle_default(void) {
  /* Table 2 of the seed paper. */
  eqtune_vehicle v;
  memset(&v, 0, sizeof v);
  v.body.length_m = 25.0;
  v.body.mass_kg = 30000.0;
  v.body.bending_stiffness_Nm2 = 3.96e9;
  v.body.damping_model = EQTUNE_DAMPING_LOSS_FACTOR;
  v.body.damping_value = 0.015;
  v.body.damping_reference_Hz = 0.0;
  v.bogies.positions_m[0] = 21.5;
  v.bogies.positions_m[1] = 3.5;
  v.bogies.mass_kg = 2200.0;
  v.bogies.wheelset_half_spacing_m = 1.25;
  v.bogies.primary.stiffness_N_m = 2.0e6;
  v.bogies.primary.damping_Ns_m = 2.0e4;
  v.bogies.secondary.stiffness_N_m = 2.6e5;
  v.bogies.secondary.damping_Ns_m = 2.0e4;
  v.equipment_count = 0;
  v.equipment = NULL;
  v.excitation.coherent = 1;
  v.excitation.speed_kmh = 0.0;
  return v;
}

eqtune_equipment eqtune_equipment_default(void) {
  eqtune_equipment e;
  memset(&e, 0, sizeof e);
  e.mass_kg = 1000.0;
  e.mount = EQTUNE_MOUNT_RIGID;
  e.damping_ratio = 0.06;
  return e;
}

const char *eqtune_damping_model_name(eqtune_damping_model m) {
  switch (m) {
  case EQTUNE_DAMPING_LOSS_FACTOR: return "loss_factor";
  case EQTUNE_DAMPING_KELVIN_VOIGT: return "kelvin_voigt";
  case EQTUNE_DAMPING_MODAL_RATIO: return "modal_ratio";
  default: return NULL;
  }
}

const char *eqtune_quantity_name(eqtune_quantity q) {
  switch (q) {
  case EQTUNE_QUANTITY_DISPLACEMENT: return "displacement";
  case EQTUNE_QUANTITY_VELOCITY: return "velocity";
  case EQTUNE_QUANTITY_ACCELERATION: return "acceleration";
  default: return NULL;
  }
}

const char *eqtune_quantity_unit(eqtune_quantity q) {
  switch (q) {
  case EQTUNE_QUANTITY_DISPLACEMENT: return "m/m";
  case EQTUNE_QUANTITY_VELOCITY: return "(m/s)/m";
  case EQTUNE_QUANTITY_ACCELERATION: return "(m/s\xc2\xb2)/m";
  default: return NULL;
  }
}

const char *eqtune_mount_name(eqtune_mount m) {
  switch (m) {
  case EQTUNE_MOUNT_RIGID: return "rigid";
  case EQTUNE_MOUNT_ELASTIC: return "elastic";
  default: return NULL;
  }
}

/* ---- validation ------------------------------------------------------------------------ */

int eqtune_issue_set(eqtune_issue *out, const char *key, const char *found, const char *expected) {
  if (out) {
    snprintf(out->key, sizeof out->key, "%s", key);
    snprintf(out->found, sizeof out->found, "%s", found);
    snprintf(out->expected, sizeof out->expected, "%s", expected);
  }
  return 0;
}

static int issue(eqtune_issue *out, const char *key, double found, const char *expected) {
  if (out) {
    snprintf(out->key, sizeof out->key, "%s", key);
    snprintf(out->found, sizeof out->found, "%.17g", found);
    snprintf(out->expected, sizeof out->expected, "%s", expected);
  }
  return 0;
}

/* x must be finite and > 0 (strict) or >= 0 (!strict). */
static int check_positive(eqtune_issue *out, const char *key, double x, int strict,
                          const char *unit) {
  char expected[160];
  if (isfinite(x) && (strict ? x > 0.0 : x >= 0.0)) return 1;
  snprintf(expected, sizeof expected, "a finite number %s 0%s%s%s", strict ? ">" : ">=",
           unit[0] ? " (" : "", unit, unit[0] ? ")" : "");
  return issue(out, key, x, expected);
}

static int check_on_body(eqtune_issue *out, const char *key, double x, double length_m) {
  char expected[160];
  if (isfinite(x) && x >= 0.0 && x <= length_m) return 1;
  snprintf(expected, sizeof expected, "a position on the body, 0 <= x <= %.17g (m)", length_m);
  return issue(out, key, x, expected);
}

int eqtune_vehicle_check(const eqtune_vehicle *v, eqtune_issue *out) {
  char key[128];
  const double L = v->body.length_m;
  if (!check_positive(out, "body.length_m", L, 1, "m")) return 0;
  if (!check_positive(out, "body.mass_kg", v->body.mass_kg, 1, "kg")) return 0;
  if (!check_positive(out, "body.bending_stiffness_Nm2", v->body.bending_stiffness_Nm2, 1,
                      "N*m^2"))
    return 0;
  if ((unsigned)v->body.damping_model >= EQTUNE_DAMPING_COUNT)
    return issue(out, "body.damping.model", (double)v->body.damping_model,
                 "one of \"loss_factor\", \"kelvin_voigt\", \"modal_ratio\"");
  if (!check_positive(out, "body.damping.value", v->body.damping_value, 0,
                      v->body.damping_model == EQTUNE_DAMPING_KELVIN_VOIGT ? "N*m^2*s" : ""))
    return 0;
  if (v->body.damping_model == EQTUNE_DAMPING_MODAL_RATIO &&
      !check_positive(out, "body.damping.reference_Hz", v->body.damping_reference_Hz, 1, "Hz"))
    return 0;

  for (int i = 0; i < 2; i++) {
    if (!check_on_body(out, "bogies.positions_m", v->bogies.positions_m[i], L)) return 0;
  }
  if (v->bogies.positions_m[0] == v->bogies.positions_m[1])
    return issue(out, "bogies.positions_m", v->bogies.positions_m[1],
                 "two different bogie positions");
  if (!check_positive(out, "bogies.mass_kg", v->bogies.mass_kg, 1, "kg")) return 0;
  if (!check_positive(out, "bogies.wheelset_half_spacing_m", v->bogies.wheelset_half_spacing_m,
                      1, "m"))
    return 0;
  /* a bogie's wheelbase cannot exceed the body: beyond that the input is a typo, and the
   * wheelbase filter's delays (and with them the peaks of the response) would grow without
   * bound */
  if (!(v->bogies.wheelset_half_spacing_m <= 0.5 * L)) {
    char expected[160];
    char half[40];
    eqt_format_real(half, sizeof half, 0.5 * L);
    snprintf(expected, sizeof expected, "at most half the body length, %s (m)", half);
    return issue(out, "bogies.wheelset_half_spacing_m", v->bogies.wheelset_half_spacing_m, expected);
  }
  if (!check_positive(out, "bogies.primary.stiffness_N_m", v->bogies.primary.stiffness_N_m, 1,
                      "N/m"))
    return 0;
  if (!check_positive(out, "bogies.primary.damping_Ns_m", v->bogies.primary.damping_Ns_m, 0,
                      "N*s/m"))
    return 0;
  if (!check_positive(out, "bogies.secondary.stiffness_N_m", v->bogies.secondary.stiffness_N_m,
                      1, "N/m"))
    return 0;
  if (!check_positive(out, "bogies.secondary.damping_Ns_m", v->bogies.secondary.damping_Ns_m, 0,
                      "N*s/m"))
    return 0;

  if (v->equipment_count > EQTUNE_MAX_UNITS) {
    if (out) {
      snprintf(out->key, sizeof out->key, "equipment");
      snprintf(out->found, sizeof out->found, "%zu units", v->equipment_count);
      snprintf(out->expected, sizeof out->expected,
               "at most %d units (the dense attachment system costs (2+n)^3 per frequency)",
               EQTUNE_MAX_UNITS);
    }
    return 0;
  }
  if (v->equipment_count > 0 && !v->equipment)
    return issue(out, "equipment", (double)v->equipment_count, "an equipment array");
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const char *name = e->name;
    if (!name[0] || memchr(name, '\0', EQTUNE_NAME_SIZE) == NULL) {
      snprintf(key, sizeof key, "equipment.[%zu].name", j);
      if (out) {
        snprintf(out->key, sizeof out->key, "%s", key);
        snprintf(out->found, sizeof out->found, "\"\"");
        snprintf(out->expected, sizeof out->expected, "a non-empty unique name");
      }
      return 0;
    }
    for (size_t k = 0; k < j; k++) {
      if (strcmp(v->equipment[k].name, name) == 0) {
        if (out) {
          snprintf(out->key, sizeof out->key, "equipment.%s.name", name);
          snprintf(out->found, sizeof out->found, "\"%.60s\" used by two units", name);
          snprintf(out->expected, sizeof out->expected, "a name no other unit has");
        }
        return 0;
      }
    }
#define EQ_KEY(leaf) (snprintf(key, sizeof key, "equipment.%s." leaf, name), key)
    if (!check_positive(out, EQ_KEY("mass_kg"), e->mass_kg, 1, "kg")) return 0;
    if (!check_on_body(out, EQ_KEY("position_m"), e->position_m, L)) return 0;
    if (!check_positive(out, EQ_KEY("length_m"), e->length_m, 0, "m")) return 0;
    if (e->mount != EQTUNE_MOUNT_RIGID && e->mount != EQTUNE_MOUNT_ELASTIC)
      return issue(out, EQ_KEY("mount"), (double)e->mount, "\"rigid\" or \"elastic\"");
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      if (e->spring != EQTUNE_SPRING_BY_FREQUENCY && e->spring != EQTUNE_SPRING_BY_STIFFNESS)
        return issue(out, EQ_KEY("frequency_Hz"), (double)e->spring,
                     "frequency_Hz or stiffness_N_m stated");
      if (e->damper != EQTUNE_DAMPER_BY_RATIO && e->damper != EQTUNE_DAMPER_BY_COEFFICIENT)
        return issue(out, EQ_KEY("damping_ratio"), (double)e->damper,
                     "damping_ratio or damping_Ns_m stated");
      if (e->spring == EQTUNE_SPRING_BY_FREQUENCY
              ? !check_positive(out, EQ_KEY("frequency_Hz"), e->frequency_Hz, 1, "Hz")
              : !check_positive(out, EQ_KEY("stiffness_N_m"), e->stiffness_N_m, 1, "N/m"))
        return 0;
      if (e->damper == EQTUNE_DAMPER_BY_RATIO
              ? !check_positive(out, EQ_KEY("damping_ratio"), e->damping_ratio, 0, "dimensionless")
              : !check_positive(out, EQ_KEY("damping_Ns_m"), e->damping_Ns_m, 0, "N*s/m"))
        return 0;
    }
#undef EQ_KEY
  }
  if (!v->excitation.coherent &&
      !check_positive(out, "excitation.speed_kmh", v->excitation.speed_kmh, 1, "km/h"))
    return 0;
  return 1;
}

/* ---- the model object ------------------------------------------------------------------- */

void eqtune_model_destroy(eqtune_model *m) {
  if (!m) return;
  free(m->equipment);
  free(m->attachment_x_m);
  free(m->attachment_order);
  free(m);
}

eqtune_status eqtune_model_create(const eqtune_vehicle *v, eqtune_model **out,
                                  eqtune_error *err) {
  eqtune_issue is;
  if (!v || !out) return eqtune_error_set(err, EQTUNE_EINVAL, "model: NULL argument");
  if (!eqtune_vehicle_check(v, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "%s: found %s, expected %s", is.key, is.found,
                            is.expected);
  eqtune_model *m = calloc(1, sizeof *m);
  if (!m) return eqtune_error_set(err, EQTUNE_ENOMEM, "model: out of memory");
  const size_t n = v->equipment_count;
  m->vehicle = *v;
  m->attachment_count = EQTUNE_BOGIE_COUNT + n;
  m->equipment = n ? malloc(n * sizeof *m->equipment) : NULL;
  m->attachment_x_m = malloc(m->attachment_count * sizeof *m->attachment_x_m);
  m->attachment_order = malloc(m->attachment_count * sizeof *m->attachment_order);
  if ((n && !m->equipment) || !m->attachment_x_m || !m->attachment_order) {
    eqtune_model_destroy(m);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "model: out of memory");
  }
  if (n) memcpy(m->equipment, v->equipment, n * sizeof *m->equipment);
  for (size_t j = 0; j < n; j++) {
    eqtune_equipment *e = &m->equipment[j];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    const eqtune_mount_values mv = eqtune_equipment_mount_values(e);
    e->frequency_Hz = mv.frequency_Hz;
    e->stiffness_N_m = mv.stiffness_N_m;
    e->damping_ratio = mv.damping_ratio;
    e->damping_Ns_m = mv.damping_Ns_m;
  }
  m->vehicle.equipment = m->equipment;
  m->rho_kg_m = v->body.mass_kg / v->body.length_m;

  for (size_t a = 0; a < m->attachment_count; a++) {
    m->attachment_x_m[a] = a < EQTUNE_BOGIE_COUNT ? v->bogies.positions_m[a]
                                                  : v->equipment[a - EQTUNE_BOGIE_COUNT].position_m;
    m->attachment_order[a] = a;
  }
  /* Insertion sort (stable): attachment counts are small. */
  for (size_t i = 1; i < m->attachment_count; i++) {
    size_t k = m->attachment_order[i], j = i;
    while (j > 0 && m->attachment_x_m[m->attachment_order[j - 1]] > m->attachment_x_m[k]) {
      m->attachment_order[j] = m->attachment_order[j - 1];
      j--;
    }
    m->attachment_order[j] = k;
  }

  /* Wheelsets and their delays behind the leading wheelset (largest x), interface spec §1. */
  double x_lead = -INFINITY;
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++) {
    m->wheelset_x_m[i][0] = v->bogies.positions_m[i] + v->bogies.wheelset_half_spacing_m;
    m->wheelset_x_m[i][1] = v->bogies.positions_m[i] - v->bogies.wheelset_half_spacing_m;
    for (int w = 0; w < 2; w++) x_lead = fmax(x_lead, m->wheelset_x_m[i][w]);
  }
  const double speed_m_s = v->excitation.speed_kmh / 3.6;
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++)
    for (int w = 0; w < 2; w++)
      m->wheelset_delay_s[i][w] =
          v->excitation.coherent ? 0.0 : (x_lead - m->wheelset_x_m[i][w]) / speed_m_s;
  *out = m;
  return EQTUNE_OK;
}

const eqtune_vehicle *eqtune_model_vehicle(const eqtune_model *m) { return &m->vehicle; }

double complex eqt_model_bending_stiffness(const eqtune_model *m, double omega) {
  const eqtune_body *b = &m->vehicle.body;
  const double EI = b->bending_stiffness_Nm2;
  switch (b->damping_model) {
  case EQTUNE_DAMPING_KELVIN_VOIGT:
    return CMPLX(EI, omega * b->damping_value);
  case EQTUNE_DAMPING_MODAL_RATIO:
    return CMPLX(EI, EI * omega * 2.0 * b->damping_value / (TWO_PI * b->damping_reference_Hz));
  case EQTUNE_DAMPING_LOSS_FACTOR:
  default:
    return CMPLX(EI, EI * b->damping_value);
  }
}

double complex eqt_model_bogie_input(const eqtune_model *m, int bogie, double omega) {
  if (m->vehicle.excitation.coherent) return 2.0;
  double complex s = 0.0;
  for (int w = 0; w < 2; w++) {
    const double phase = -omega * m->wheelset_delay_s[bogie][w];
    s += CMPLX(cos(phase), sin(phase));
  }
  return s;
}

eqtune_mount_values eqtune_equipment_mount_values(const eqtune_equipment *e) {
  /* Paper eqs. (33) and (34): k = m (2π f)², c = 2 ζ √(k m), solved for whichever of each pair
   * the unit does not state. */
  eqtune_mount_values mv;
  if (e->spring == EQTUNE_SPRING_BY_STIFFNESS) {
    mv.stiffness_N_m = e->stiffness_N_m;
    mv.frequency_Hz = sqrt(e->stiffness_N_m / e->mass_kg) / TWO_PI;
  } else {
    const double w = TWO_PI * e->frequency_Hz;
    mv.frequency_Hz = e->frequency_Hz;
    mv.stiffness_N_m = e->mass_kg * w * w;
  }
  const double critical = sqrt(mv.stiffness_N_m * e->mass_kg); /* half the critical damping */
  if (e->damper == EQTUNE_DAMPER_BY_COEFFICIENT) {
    mv.damping_Ns_m = e->damping_Ns_m;
    mv.damping_ratio = e->damping_Ns_m / (2.0 * critical);
  } else {
    mv.damping_ratio = e->damping_ratio;
    mv.damping_Ns_m = 2.0 * e->damping_ratio * critical;
  }
  return mv;
}

void eqt_equipment_spring(const eqtune_equipment *e, double *k_N_m, double *c_Ns_m) {
  const eqtune_mount_values mv = eqtune_equipment_mount_values(e);
  *k_N_m = mv.stiffness_N_m;
  *c_Ns_m = mv.damping_Ns_m;
}
