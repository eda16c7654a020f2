/* The vehicle and analysis sections of a problem file: body, bogies, equipment, excitation,
 * analysis (docs/problem-format.md). Types and presence are checked here; the physical rules
 * are eqtune_vehicle_check's (model.c) and eqtune_analysis_check's (envelope/analysis.c), whose
 * findings are pointed at their line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"

/* ---- the sections ------------------------------------------------------------------------ */

static int read_body(const eqtune_cfg_section *top, eqtune_body *b) {
  static const char *const known[] = {"length_m", "mass_kg", "bending_stiffness_Nm2", "damping",
                                      NULL};
  static const char *const damping_known[] = {"model", "value", "reference_Hz", NULL};
  const char *models[EQTUNE_DAMPING_COUNT];
  eqtune_cfg_section sec, d;
  int model = 0;
  double ignored = 0.0;
  for (int i = 0; i < EQTUNE_DAMPING_COUNT; i++)
    models[i] = eqtune_damping_model_name((eqtune_damping_model)i);
  if (!eqt_cfg_sec_open(&sec, top, "body", 1,
                "a group body = { length_m = ...; mass_kg = ...; bending_stiffness_Nm2 = ...; "
                "damping = { ... }; }") ||
      !eqt_cfg_sec_known(&sec, known) || !eqt_cfg_get_real(&sec, "length_m", 1, " (m)", &b->length_m) ||
      !eqt_cfg_get_real(&sec, "mass_kg", 1, " (kg)", &b->mass_kg) ||
      !eqt_cfg_get_real(&sec, "bending_stiffness_Nm2", 1, " (N*m^2)", &b->bending_stiffness_Nm2))
    return 0;
  /* Required: a body without a stated damping reading would be ambiguous. */
  if (!eqt_cfg_sec_open(&d, &sec, "damping", 1,
                "a group such as damping = { model = \"loss_factor\"; value = 0.015; }") ||
      !eqt_cfg_sec_known(&d, damping_known) ||
      !eqt_cfg_get_enum(&d, "model", 1, models, EQTUNE_DAMPING_COUNT, NULL, &model))
    return 0;
  b->damping_model = (eqtune_damping_model)model;
  const char *value_unit = model == EQTUNE_DAMPING_KELVIN_VOIGT ? " (mu*I, N*m^2*s)"
                           : model == EQTUNE_DAMPING_LOSS_FACTOR
                               ? " (loss factor, dimensionless)"
                               : " (damping ratio, dimensionless)";
  if (!eqt_cfg_get_real(&d, "value", 1, value_unit, &b->damping_value)) return 0;
  /* reference_Hz belongs to modal_ratio; with another model it is type-checked and ignored, so
   * that `--set body.damping.model=loss_factor` works on a modal_ratio file. */
  if (model == EQTUNE_DAMPING_MODAL_RATIO) {
    if (!eqt_cfg_member(&d, "reference_Hz"))
      return eqt_cfg_sec_fail_missing(&d, "reference_Hz", "model",
                              "a number (Hz), required with model = \"modal_ratio\"");
    return eqt_cfg_get_real(&d, "reference_Hz", 1, " (Hz)", &b->damping_reference_Hz);
  }
  b->damping_reference_Hz = 0.0;
  return eqt_cfg_get_real(&d, "reference_Hz", 0, " (Hz)", &ignored);
}

static int read_suspension(const eqtune_cfg_section *bogies, const char *name, eqtune_suspension *s) {
  static const char *const known[] = {"stiffness_N_m", "damping_Ns_m", NULL};
  eqtune_cfg_section sec;
  char expected[160];
  snprintf(expected, sizeof expected, "a group %s = { stiffness_N_m = ...; damping_Ns_m = ...; }",
           name);
  return eqt_cfg_sec_open(&sec, bogies, name, 1, expected) && eqt_cfg_sec_known(&sec, known) &&
         eqt_cfg_get_real(&sec, "stiffness_N_m", 1, " (N/m)", &s->stiffness_N_m) &&
         eqt_cfg_get_real(&sec, "damping_Ns_m", 1, " (N*s/m)", &s->damping_Ns_m);
}

static int read_bogies(const eqtune_cfg_section *top, eqtune_bogies *b) {
  static const char *const known[] = {"positions_m", "mass_kg",   "wheelset_half_spacing_m",
                                      "primary",     "secondary", NULL};
  eqtune_cfg_section sec;
  return eqt_cfg_sec_open(&sec, top, "bogies", 1,
                  "a group bogies = { positions_m = [..., ...]; mass_kg = ...; "
                  "wheelset_half_spacing_m = ...; primary = { ... }; secondary = { ... }; }") &&
         eqt_cfg_sec_known(&sec, known) &&
         eqt_cfg_get_pair(&sec, "positions_m", 1, "an array of exactly 2 numbers (m), e.g. [21.5, 3.5]",
                  b->positions_m) &&
         eqt_cfg_get_real(&sec, "mass_kg", 1, " (kg)", &b->mass_kg) &&
         eqt_cfg_get_real(&sec, "wheelset_half_spacing_m", 1, " (m)", &b->wheelset_half_spacing_m) &&
         read_suspension(&sec, "primary", &b->primary) &&
         read_suspension(&sec, "secondary", &b->secondary);
}

static const char UNIT_NAME_RULE[] = "a name of 1 to 63 letters, digits, '_' or '-'";

/* The unit's key `a` or `b` (a pair that states one quantity two ways): 0 when it gives both,
 * refused at the second one's line; else *which is 1 when it gives b. */
static int read_either(const eqtune_cfg_section *sec, const char *a, const char *b, int *which) {
  const config_setting_t *sa = eqt_cfg_member(sec, a), *sb = eqt_cfg_member(sec, b);
  char found[96];
  *which = sb != NULL;
  if (!sa || !sb) return 1;
  const int b_later = config_setting_source_line(sb) >= config_setting_source_line(sa);
  const config_setting_t *second = b_later ? sb : sa;
  eqt_cfg_describe(second, found, sizeof found);
  return eqt_cfg_sec_fail(sec, b_later ? b : a, found, "either %s or %s, not both (%s is given)",
                             a, b, b_later ? a : b);
}

static int read_unit(const eqtune_cfg_reader *rd, const config_setting_t *s, unsigned index,
                     eqtune_equipment *e) {
  static const char *const known[] = {"name",          "mass_kg",       "position_m",
                                      "length_m",      "mount",         "frequency_Hz",
                                      "stiffness_N_m", "damping_ratio", "damping_Ns_m",
                                      NULL};
  /* the keys that describe a spring or a damper, in the order a message names them */
  static const char *const elastic_keys[] = {"frequency_Hz", "stiffness_N_m", "damping_ratio",
                                             "damping_Ns_m", NULL};
  const char *mounts[2] = {eqtune_mount_name(EQTUNE_MOUNT_RIGID),
                           eqtune_mount_name(EQTUNE_MOUNT_ELASTIC)};
  char prefix[96], found[96];
  const char *name = NULL;
  eqtune_cfg_section sec;
  int mount = EQTUNE_MOUNT_RIGID, mount_given = 0, by_stiffness = 0, by_coefficient = 0;
  /* Keys name the unit when it has a usable name, else its 0-based index. */
  if (config_setting_is_group(s) && config_setting_lookup_string(s, "name", &name) &&
      eqt_cfg_valid_unit_name(name))
    snprintf(prefix, sizeof prefix, "equipment.%s", name);
  else
    snprintf(prefix, sizeof prefix, "equipment.[%u]", index);
  if (!config_setting_is_group(s)) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_fail_at(rd, s, prefix, found,
                   "a group { name = \"...\"; mass_kg = ...; position_m = ...; }");
  }
  eqt_cfg_sec_init(&sec, rd, s, prefix);
  *e = eqtune_equipment_default();
  e->mass_kg = 0.0;
  if (!eqt_cfg_sec_known(&sec, known) || !eqt_cfg_get_string(&sec, "name", 1, UNIT_NAME_RULE, &name)) return 0;
  if (!eqt_cfg_valid_unit_name(name)) {
    eqt_cfg_describe(eqt_cfg_member(&sec, "name"), found, sizeof found);
    return eqt_cfg_sec_fail(&sec, "name", found, "%s", UNIT_NAME_RULE);
  }
  memcpy(e->name, name, strlen(name) + 1);
  if (!eqt_cfg_get_real(&sec, "mass_kg", 1, " (kg)", &e->mass_kg) ||
      !eqt_cfg_get_real(&sec, "position_m", 1, " (m)", &e->position_m) ||
      !eqt_cfg_get_real(&sec, "length_m", 0, " (m)", &e->length_m) ||
      !eqt_cfg_get_enum(&sec, "mount", 0, mounts, 2, &mount_given, &mount) ||
      !eqt_cfg_get_real(&sec, "frequency_Hz", 0, " (Hz)", &e->frequency_Hz) ||
      !eqt_cfg_get_real(&sec, "stiffness_N_m", 0, " (N/m)", &e->stiffness_N_m) ||
      !eqt_cfg_get_real(&sec, "damping_ratio", 0, " (dimensionless)", &e->damping_ratio) ||
      !eqt_cfg_get_real(&sec, "damping_Ns_m", 0, " (N*s/m)", &e->damping_Ns_m) ||
      !read_either(&sec, "frequency_Hz", "stiffness_N_m", &by_stiffness) ||
      !read_either(&sec, "damping_ratio", "damping_Ns_m", &by_coefficient))
    return 0;
  const int has_spring = eqt_cfg_member(&sec, "frequency_Hz") || eqt_cfg_member(&sec, "stiffness_N_m");
  const char *cause = NULL;
  for (int k = 0; elastic_keys[k] && !cause; k++)
    if (eqt_cfg_member(&sec, elastic_keys[k])) cause = elastic_keys[k];
  /* mount defaults to "rigid". A unit that gives elastic parameters without saying how it is
   * mounted is ambiguous (forgot mount = "elastic"?), so it is refused rather than guessed. */
  if (!mount_given && cause)
    return eqt_cfg_sec_fail_missing(&sec, "mount", cause,
                            "mount = \"elastic\" or \"rigid\" stated, since %s is given (mount "
                            "defaults to \"rigid\", which has no spring)",
                            cause);
  e->mount = (eqtune_mount)mount;
  e->spring = by_stiffness ? EQTUNE_SPRING_BY_STIFFNESS : EQTUNE_SPRING_BY_FREQUENCY;
  e->damper = by_coefficient ? EQTUNE_DAMPER_BY_COEFFICIENT : EQTUNE_DAMPER_BY_RATIO;
  if (e->mount == EQTUNE_MOUNT_ELASTIC && !has_spring)
    return eqt_cfg_sec_fail_missing(&sec, "frequency_Hz", "mount",
                                       "a number (Hz) for an elastic mount, or stiffness_N_m "
                                       "(N/m) in its place");
  return 1;
}

static int read_equipment(const eqtune_cfg_reader *rd, eqtune_problem *p) {
  const config_setting_t *list = config_setting_get_member(rd->root, "equipment");
  char found[96];
  if (!list) return 1;
  /* `equipment = []` (an empty array) is accepted as well as `()`. */
  if (!(config_setting_is_list(list) ||
        (config_setting_is_array(list) && config_setting_length(list) == 0))) {
    eqt_cfg_describe(list, found, sizeof found);
    return eqt_cfg_fail_at(rd, list, "equipment", found,
                   "a list of units ( { name = \"eq1\"; mass_kg = ...; position_m = ...; }, ... ),"
                   " or () for none");
  }
  const unsigned n = (unsigned)config_setting_length(list);
  if (n == 0) return 1;
  eqtune_equipment *units = calloc(n, sizeof *units);
  if (!units) {
    eqtune_error_set(rd->err, EQTUNE_ENOMEM, "%s: out of memory", rd->src->files[0]);
    return 0;
  }
  p->vehicle.equipment = units;
  p->vehicle.equipment_count = n;
  for (unsigned i = 0; i < n; i++)
    if (!read_unit(rd, config_setting_get_elem(list, i), i, &units[i])) return 0;
  return 1;
}

static int read_excitation(const eqtune_cfg_section *top, eqtune_excitation *x) {
  static const char *const known[] = {"coherent", "speed_kmh", NULL};
  eqtune_cfg_section sec;
  int has_coherent = 0, coherent = 1;
  double speed = 0.0;
  char found[40];
  if (!eqt_cfg_sec_open(&sec, top, "excitation", 0,
                "a group excitation = { coherent = true; } or { speed_kmh = ...; }") ||
      !eqt_cfg_sec_known(&sec, known) || !eqt_cfg_get_bool(&sec, "coherent", &has_coherent, &coherent) ||
      !eqt_cfg_get_real(&sec, "speed_kmh", 0, " (km/h)", &speed))
    return 0;
  const int has_speed = eqt_cfg_member(&sec, "speed_kmh") != NULL;
  if (has_coherent && coherent && has_speed) {
    eqt_format_real(found, sizeof found, speed);
    return eqt_cfg_sec_fail(&sec, "speed_kmh", found, "either coherent = true or speed_kmh, not both");
  }
  if (has_coherent && !coherent && !has_speed)
    return eqt_cfg_sec_fail_missing(&sec, "speed_kmh", "coherent", "a number (km/h) when coherent = false");
  x->coherent = !has_speed; /* default: coherent */
  x->speed_kmh = has_speed ? speed : 0.0;
  return 1;
}

static int read_analysis_keys(const eqtune_cfg_section *top, eqtune_analysis *a) {
  static const char *const known[] = {"band_Hz",  "step_Hz",        "response_step_m",
                                      "quantity", "min_prominence", "scan", "peak_pair", NULL};
  const char *quantities[EQTUNE_QUANTITY_COUNT], *scans[EQTUNE_SCAN_COUNT],
      *pairs[EQTUNE_PEAK_PAIR_COUNT];
  eqtune_cfg_section sec;
  int q = (int)a->quantity, scan = (int)a->scan, pair = (int)a->peak_pair;
  for (int i = 0; i < EQTUNE_PEAK_PAIR_COUNT; i++) pairs[i] = eqtune_peak_pair_name((eqtune_peak_pair)i);
  for (int i = 0; i < EQTUNE_QUANTITY_COUNT; i++)
    quantities[i] = eqtune_quantity_name((eqtune_quantity)i);
  for (int i = 0; i < EQTUNE_SCAN_COUNT; i++) scans[i] = eqtune_scan_name((eqtune_scan)i);
  if (!eqt_cfg_sec_open(&sec, top, "analysis", 0, "a group analysis = { band_Hz = [3.0, 25.0]; ... }") ||
      !eqt_cfg_sec_known(&sec, known) ||
      !eqt_cfg_get_pair(&sec, "band_Hz", 0, "an array of exactly 2 numbers (Hz), e.g. [3.0, 25.0]",
                a->band_Hz) ||
      !eqt_cfg_get_real(&sec, "step_Hz", 0, " (Hz)", &a->step_Hz) ||
      !eqt_cfg_get_real(&sec, "response_step_m", 0, " (m)", &a->response_step_m) ||
      !eqt_cfg_get_enum(&sec, "quantity", 0, quantities, EQTUNE_QUANTITY_COUNT, NULL, &q) ||
      !eqt_cfg_get_real(&sec, "min_prominence", 0, " (fraction of envelope_max)", &a->min_prominence) ||
      !eqt_cfg_get_enum(&sec, "scan", 0, scans, EQTUNE_SCAN_COUNT, NULL, &scan) ||
      !eqt_cfg_get_enum(&sec, "peak_pair", 0, pairs, EQTUNE_PEAK_PAIR_COUNT, NULL, &pair))
    return 0;
  a->peak_pair = (eqtune_peak_pair)pair;
  a->quantity = (eqtune_quantity)q;
  a->scan = (eqtune_scan)scan;
  return 1;
}


int eqt_cfg_read_vehicle(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                            eqtune_problem *p) {
  eqtune_issue is;
  if (!read_body(top, &p->vehicle.body) || !read_bogies(top, &p->vehicle.bogies) ||
      !read_equipment(rd, p) || !read_excitation(top, &p->vehicle.excitation))
    return 0;
  if (!eqtune_vehicle_check(&p->vehicle, &is)) return eqt_cfg_fail_issue(rd, &is);
  /* valid, but is it a rail vehicle? warnings at the lines of the values */
  eqtune_issue w[EQTUNE_PROBLEM_WARNINGS];
  p->warning_count = eqtune_vehicle_plausibility(&p->vehicle, w, EQTUNE_PROBLEM_WARNINGS);
  for (size_t i = 0; i < p->warning_count && i < EQTUNE_PROBLEM_WARNINGS; i++)
    eqt_cfg_warn_issue(rd, &w[i], p->warnings[i], sizeof p->warnings[i]);
  return 1;
}

int eqt_cfg_read_analysis(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                             eqtune_problem *p) {
  eqtune_issue is;
  if (!read_analysis_keys(top, &p->analysis)) return 0;
  if (!eqtune_analysis_check(&p->analysis, p->vehicle.body.length_m, &is)) {
    /* A refusal of the response step the file does not set (the default 0.1 m) is the body
     * length's doing: name the key the user wrote. */
    const config_setting_t *step_at = eqt_cfg_resolve_key(rd->root, "analysis.response_step_m");
    const int step_written = step_at && config_setting_name(step_at) &&
                             strcmp(config_setting_name(step_at), "response_step_m") == 0;
    if (strcmp(is.key, "analysis.response_step_m") == 0 && !step_written) {
      char found[48], most[48], step[48], expected[240];
      const double L = p->vehicle.body.length_m;
      eqt_format_real(found, sizeof found, L);
      eqt_format_real(step, sizeof step, p->analysis.response_step_m);
      eqt_format_real(most, sizeof most, p->analysis.response_step_m * EQTUNE_MAX_RESPONSE_POINTS);
      snprintf(expected, sizeof expected,
               "at most %s m, %d response points every %s m (the default analysis.response_step_m)%s",
               most, EQTUNE_MAX_RESPONSE_POINTS, step, L > 1000.0 ? ": mm as m?" : "");
      eqtune_issue_set(&is, "body.length_m", found, expected);
    }
    return eqt_cfg_fail_issue(rd, &is);
  }
  return 1;
}
