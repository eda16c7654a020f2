/* Operating cases, scatter and optimize.cases (interface spec §5; docs/problem-format.md).
 *
 * A case is the vehicle read above (after --set) with its `set` entries applied: KEY=VALUE or
 * KEY*=FACTOR on the numeric keys of the body, the bogies, the equipment (equipment.*. = every
 * unit that has the key) and excitation.speed_kmh. The case's vehicle is then checked by
 * eqtune_vehicle_check like the file's, and a finding is pointed at the case's `set` line.
 * A scatter parameter's target is resolved here into concrete keys (one draw per unit, or one
 * shared draw), so that the library's robust evaluation only multiplies fields.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"

/* ---- case keys ------------------------------------------------------------------------------ */

typedef enum {
  K_BODY_LENGTH, K_BODY_MASS, K_BODY_EI, K_BODY_DAMPING, K_BODY_DAMPING_REF, K_BOGIE_MASS,
  K_BOGIE_HALF_SPACING, K_PRIMARY_K, K_PRIMARY_C, K_SECONDARY_K, K_SECONDARY_C, K_SPEED,
  K_VEHICLE_COUNT
} vehicle_key;

static const char *const VEHICLE_KEYS[K_VEHICLE_COUNT] = {
    "body.length_m", "body.mass_kg", "body.bending_stiffness_Nm2", "body.damping.value",
    "body.damping.reference_Hz", "bogies.mass_kg", "bogies.wheelset_half_spacing_m",
    "bogies.primary.stiffness_N_m", "bogies.primary.damping_Ns_m", "bogies.secondary.stiffness_N_m",
    "bogies.secondary.damping_Ns_m", "excitation.speed_kmh"};

static double *vehicle_key_field(eqtune_vehicle *v, vehicle_key k) {
  switch (k) {
  case K_BODY_LENGTH: return &v->body.length_m;
  case K_BODY_MASS: return &v->body.mass_kg;
  case K_BODY_EI: return &v->body.bending_stiffness_Nm2;
  case K_BODY_DAMPING: return &v->body.damping_value;
  case K_BODY_DAMPING_REF: return &v->body.damping_reference_Hz;
  case K_BOGIE_MASS: return &v->bogies.mass_kg;
  case K_BOGIE_HALF_SPACING: return &v->bogies.wheelset_half_spacing_m;
  case K_PRIMARY_K: return &v->bogies.primary.stiffness_N_m;
  case K_PRIMARY_C: return &v->bogies.primary.damping_Ns_m;
  case K_SECONDARY_K: return &v->bogies.secondary.stiffness_N_m;
  case K_SECONDARY_C: return &v->bogies.secondary.damping_Ns_m;
  default: return &v->excitation.speed_kmh;
  }
}

#define CASE_KEYS_TEXT                                                                          \
  "a numeric key of body, bogies or equipment (body.mass_kg, body.bending_stiffness_Nm2, "      \
  "body.damping.value, bogies.primary.stiffness_N_m, equipment.NAME.frequency_Hz, "             \
  "equipment.*.mass_kg, ...) or excitation.speed_kmh, followed by =VALUE or *=FACTOR"

/* One applied entry, for the case's resolved `set` list: the last value of each key. */
static int record_set(eqtune_case_sets *cs, const char *key, double value, eqtune_error *err,
                      const char *file) {
  char num[40], line[192];
  eqt_format_real(num, sizeof num, value);
  snprintf(line, sizeof line, "%s=%s", key, num);
  const size_t klen = strlen(key);
  for (size_t i = 0; i < cs->count; i++)
    if (strncmp(cs->entries[i], key, klen) == 0 && cs->entries[i][klen] == '=') {
      memcpy(cs->entries[i], line, sizeof line);
      return 1;
    }
  void *grown = realloc(cs->entries, (cs->count + 1) * sizeof *cs->entries);
  if (!grown) {
    eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", file);
    return 0;
  }
  cs->entries = grown;
  memcpy(cs->entries[cs->count++], line, sizeof line);
  return 1;
}

/* Strict number: the whole text, finite. */
static int parse_number(const char *a, const char *b, double *out) {
  char buf[64];
  while (a < b && isspace((unsigned char)*a)) a++;
  while (b > a && isspace((unsigned char)b[-1])) b--;
  if (a == b || (size_t)(b - a) >= sizeof buf) return 0;
  memcpy(buf, a, (size_t)(b - a));
  buf[b - a] = '\0';
  char *end;
  errno = 0;
  const double v = strtod(buf, &end);
  if (*end || errno == ERANGE || !isfinite(v)) return 0;
  *out = v;
  return 1;
}

/* The field of `u` that an equipment key names, when the unit has it: the mount's numbers only
 * in the form the unit states them (frequency_Hz or stiffness_N_m, damping_ratio or
 * damping_Ns_m); NULL otherwise. */
static double *unit_key_field(eqtune_equipment *u, const char *key) {
  const int elastic = u->mount == EQTUNE_MOUNT_ELASTIC;
  if (strcmp(key, "mass_kg") == 0) return &u->mass_kg;
  if (strcmp(key, "position_m") == 0) return &u->position_m;
  if (strcmp(key, "length_m") == 0) return &u->length_m;
  if (strcmp(key, "frequency_Hz") == 0)
    return elastic && u->spring == EQTUNE_SPRING_BY_FREQUENCY ? &u->frequency_Hz : NULL;
  if (strcmp(key, "stiffness_N_m") == 0)
    return elastic && u->spring == EQTUNE_SPRING_BY_STIFFNESS ? &u->stiffness_N_m : NULL;
  if (strcmp(key, "damping_ratio") == 0)
    return elastic && u->damper == EQTUNE_DAMPER_BY_RATIO ? &u->damping_ratio : NULL;
  if (strcmp(key, "damping_Ns_m") == 0)
    return elastic && u->damper == EQTUNE_DAMPER_BY_COEFFICIENT ? &u->damping_Ns_m : NULL;
  return NULL;
}

/* What an equipment key is, for messages and the design-variable check (-1: no design
 * parameter: length_m). */
static int key_param(const char *key) {
  if (strcmp(key, "damping_Ns_m") == 0) return EQTUNE_PARAM_DAMPING; /* the damper, either form */
  for (int k = 0; k < EQTUNE_PARAM_COUNT; k++)
    if (strcmp(key, eqtune_param_name((eqtune_param)k)) == 0) return k;
  return -1;
}

static int known_unit_key(const char *key) {
  static const char *const KEYS[] = {"mass_kg", "position_m", "length_m", "frequency_Hz", "stiffness_N_m",
                                     "damping_ratio", "damping_Ns_m", NULL};
  for (size_t i = 0; KEYS[i]; i++)
    if (strcmp(key, KEYS[i]) == 0) return 1;
  return 0;
}

typedef struct {
  const eqtune_cfg_reader *rd;
  const config_setting_t *at; /* the entry, for its line */
  const char *key;            /* "cases.[1].set.[0]" */
  const char *text;           /* the entry as written */
  const eqtune_problem *p;
} entry_ctx;

static int entry_fail(const entry_ctx *e, const char *fmt, ...) EQTUNE_PRINTF(2, 3);
static int entry_fail(const entry_ctx *e, const char *fmt, ...) {
  char found[240], shown[200];
  eqt_escape_text(shown, sizeof shown, e->text);
  snprintf(found, sizeof found, "\"%s\"", shown);
  va_list ap;
  va_start(ap, fmt);
  eqt_cfg_vfail_at(e->rd, e->at, e->key, found, fmt, ap);
  va_end(ap);
  return 0;
}

/* Which design variable sets parameter `param` of unit `unit`; -1 if none. */
static long design_variable_of(const eqtune_problem *p, size_t unit, eqtune_param param, size_t *scratch) {
  for (size_t i = 0; i < p->optimize.variable_count; i++) {
    eqtune_param vp;
    size_t n = 0;
    if (!eqtune_target_resolve(&p->vehicle, p->optimize.variables[i].target, &vp, scratch, &n, NULL)) continue;
    if (!eqtune_param_same_property(vp, param)) continue;
    for (size_t k = 0; k < n; k++)
      if (scratch[k] == unit) return (long)i;
  }
  return -1;
}

/* Apply one entry to the case's vehicle `v` (equipment `eq`, writable). */
static int apply_entry(const entry_ctx *e, eqtune_vehicle *v, eqtune_equipment *eq, eqtune_case_sets *cs,
                       size_t *scratch) {
  const char *text = e->text, *eqs = strchr(text, '=');
  if (!eqs) return entry_fail(e, "KEY=VALUE or KEY*=FACTOR, e.g. \"body.mass_kg*=1.2\" (no '=' found)");
  const char *ka = text, *kb = eqs;
  int multiply = 0;
  if (kb > ka && kb[-1] == '*') {
    multiply = 1;
    kb--;
  }
  while (ka < kb && isspace((unsigned char)*ka)) ka++;
  while (kb > ka && isspace((unsigned char)kb[-1])) kb--;
  char key[128];
  if (ka == kb || (size_t)(kb - ka) >= sizeof key) return entry_fail(e, "%s", CASE_KEYS_TEXT);
  memcpy(key, ka, (size_t)(kb - ka));
  key[kb - ka] = '\0';
  double value;
  if (!parse_number(eqs + 1, eqs + strlen(eqs), &value))
    return entry_fail(e, "%s after the '=' (a finite number)", multiply ? "a factor" : "a value");
  if (multiply && !(value > 0.0))
    return entry_fail(e, "a factor > 0 after the '*=' (found %g)", value);
  if (strcmp(key, "optimize") == 0 || strncmp(key, "optimize.", 9) == 0)
    return entry_fail(e, "a key outside optimize.* (a case changes the vehicle, not the search)");

  for (int k = 0; k < K_VEHICLE_COUNT; k++) {
    if (strcmp(key, VEHICLE_KEYS[k]) != 0) continue;
    double *x = vehicle_key_field(v, (vehicle_key)k);
    if (k == K_SPEED) {
      if (multiply && v->excitation.coherent)
        return entry_fail(e, "a speed to multiply (the excitation is coherent; set excitation.speed_kmh=VALUE)");
      v->excitation.coherent = 0; /* as --set excitation.speed_kmh does */
    }
    *x = multiply ? *x * value : value;
    return record_set(cs, key, *x, e->rd->err, e->rd->src->files[0]);
  }
  if (strncmp(key, "equipment.", 10) == 0) {
    const char *unit = key + 10, *dot = strchr(unit, '.');
    if (!dot || strchr(dot + 1, '.') || dot == unit) return entry_fail(e, "%s", CASE_KEYS_TEXT);
    const char *param_name = dot + 1;
    if (!known_unit_key(param_name))
      return entry_fail(e, "an equipment key mass_kg, position_m, length_m, frequency_Hz, stiffness_N_m, "
                        "damping_ratio or damping_Ns_m");
    const int param = key_param(param_name);
    const int all = dot - unit == 1 && *unit == '*';
    size_t hits = 0;
    for (size_t j = 0; j < v->equipment_count; j++) {
      const size_t nlen = strlen(eq[j].name);
      if (!all && !(nlen == (size_t)(dot - unit) && strncmp(eq[j].name, unit, nlen) == 0)) continue;
      double *x = unit_key_field(&eq[j], param_name);
      if (!x) {
        if (all) continue; /* equipment.*.: the units that have the key */
        return entry_fail(e, "a key that %s has (%s is %s)", eq[j].name, param_name,
                          eq[j].mount != EQTUNE_MOUNT_ELASTIC ? "for elastic mounts; the unit is rigid"
                          : "not the form its mount is stated in");
      }
      if (param >= 0) {
        const long var = design_variable_of(e->p, j, (eqtune_param)param, scratch);
        if (var >= 0)
          return entry_fail(e, "a key that no design variable sets (optimize.variables.[%ld] sets %s.%s; "
                            "the search chooses it)", var, eq[j].name, param_name);
      }
      *x = multiply ? *x * value : value;
      char full[128];
      snprintf(full, sizeof full, "equipment.%s.%s", eq[j].name, param_name);
      if (!record_set(cs, full, *x, e->rd->err, e->rd->src->files[0])) return 0;
      hits++;
    }
    if (hits == 0)
      return entry_fail(e, "equipment.NAME.%s with NAME a unit of the problem%s, or equipment.*.%s", param_name,
                        all ? " that has the key" : "", param_name);
    return 1;
  }
  return entry_fail(e, "%s", CASE_KEYS_TEXT);
}

static int oom(const eqtune_cfg_reader *rd) {
  eqtune_error_set(rd->err, EQTUNE_ENOMEM, "%s: out of memory", rd->src->files[0]);
  return 0;
}

/* A case starts as a copy of the file's vehicle with its own equipment. */
static int new_case(const eqtune_cfg_reader *rd, eqtune_problem *p, const char *name, double weight) {
  const size_t ne = p->vehicle.equipment_count;
  eqtune_robust_case *c = &p->cases[p->case_count];
  eqtune_equipment *eq = malloc((ne ? ne : 1) * sizeof *eq);
  if (!eq) return oom(rd);
  if (ne) memcpy(eq, p->vehicle.equipment, ne * sizeof *eq);
  c->vehicle = p->vehicle;
  c->vehicle.equipment = eq;
  snprintf(c->name, sizeof c->name, "%s", name);
  c->weight = weight;
  p->case_count++;
  return 1;
}

static int read_cases(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top, eqtune_problem *p) {
  static const char *const known[] = {"name", "set", "weight", NULL};
  const config_setting_t *list = eqt_cfg_member(top, "cases");
  char found[96], prefix[64], key[96];
  size_t n = 1;
  if (list) {
    if (!config_setting_is_list(list) || config_setting_length(list) == 0) {
      eqt_cfg_describe(list, found, sizeof found);
      return eqt_cfg_sec_fail(top, "cases", found,
                                 "a non-empty list ( { name = \"tare\"; }, { name = \"laden\"; set = "
                                 "[\"body.mass_kg*=1.2\"]; weight = 1.0; }, ... )");
    }
    n = (size_t)config_setting_length(list);
  }
  p->has_cases = list != NULL;
  p->cases = calloc(n, sizeof *p->cases);
  p->case_sets = calloc(n, sizeof *p->case_sets);
  size_t *scratch = malloc((p->vehicle.equipment_count + 1) * sizeof *scratch);
  int ok = 0;
  if (!p->cases || !p->case_sets || !scratch) {
    free(scratch);
    return oom(rd);
  }
  if (!list) {
    ok = new_case(rd, p, "nominal", 1.0);
    free(scratch);
    return ok;
  }
  for (size_t i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(list, (unsigned)i);
    eqtune_cfg_section cs;
    const char *name = NULL;
    double weight = 1.0;
    snprintf(prefix, sizeof prefix, "cases.[%zu]", i);
    if (!config_setting_is_group(s)) {
      eqt_cfg_describe(s, found, sizeof found);
      eqt_cfg_fail_at(rd, s, prefix, found, "a group { name = \"laden\"; set = [ ... ]; weight = 1.0; }");
      goto done;
    }
    eqt_cfg_sec_init(&cs, rd, s, prefix);
    if (!eqt_cfg_sec_known(&cs, known) ||
        !eqt_cfg_get_string(&cs, "name", 1, "a case name such as \"laden\" (letters, digits, '_', '-')", &name) ||
        !eqt_cfg_get_real(&cs, "weight", 0, " (the case's weight for optimize.cases = \"mean\")", &weight))
      goto done;
    if (!eqt_cfg_valid_unit_name(name) || strlen(name) >= sizeof p->cases[0].name) {
      eqt_cfg_describe(eqt_cfg_member(&cs, "name"), found, sizeof found);
      eqt_cfg_sec_fail(&cs, "name", found, "a case name of 1 to %zu letters, digits, '_' or '-'",
                          sizeof p->cases[0].name - 1);
      goto done;
    }
    for (size_t k = 0; k < p->case_count; k++)
      if (strcmp(p->cases[k].name, name) == 0) {
        eqt_cfg_describe(eqt_cfg_member(&cs, "name"), found, sizeof found);
        eqt_cfg_sec_fail(&cs, "name", found, "a name no other case has (cases.[%zu] is \"%s\" too)", k, name);
        goto done;
      }
    if (!(weight > 0.0)) {
      eqt_cfg_sec_fail_real(&cs, "weight", weight, "a number > 0");
      goto done;
    }
    if (!new_case(rd, p, name, weight)) goto done;
    eqtune_robust_case *c = &p->cases[p->case_count - 1];
    eqtune_equipment *eq = (eqtune_equipment *)(uintptr_t)c->vehicle.equipment;
    const config_setting_t *set = eqt_cfg_member(&cs, "set");
    if (set) {
      if (!(config_setting_is_array(set) || config_setting_is_list(set))) {
        eqt_cfg_describe(set, found, sizeof found);
        eqt_cfg_sec_fail(&cs, "set", found, "an array of strings [\"KEY=VALUE\", \"KEY*=FACTOR\", ...]");
        goto done;
      }
      const int ns = config_setting_length(set);
      for (int j = 0; j < ns; j++) {
        const config_setting_t *el = config_setting_get_elem(set, (unsigned)j);
        snprintf(key, sizeof key, "%s.set.[%d]", prefix, j);
        if (config_setting_type(el) != CONFIG_TYPE_STRING) {
          eqt_cfg_describe(el, found, sizeof found);
          eqt_cfg_fail_at(rd, el, key, found, "a string \"KEY=VALUE\" or \"KEY*=FACTOR\"");
          goto done;
        }
        const entry_ctx e = {rd, el, key, config_setting_get_string(el), p};
        if (!apply_entry(&e, &c->vehicle, eq, &p->case_sets[p->case_count - 1], scratch)) goto done;
      }
    }
    eqtune_issue is;
    if (!eqtune_vehicle_check(&c->vehicle, &is)) {
      snprintf(key, sizeof key, "%s.set", prefix);
      eqt_cfg_fail_at(rd, set ? set : s, key, is.found, "%s for %s in case \"%s\"", is.expected, is.key, name);
      goto done;
    }
  }
  ok = 1;
done:
  free(scratch);
  return ok;
}

/* ---- scatter -------------------------------------------------------------------------------- */

static const char *const BODY_TARGETS[] = {"body.mass_kg", "body.bending_stiffness_Nm2", "body.damping.value"};

static int add_param(const eqtune_cfg_reader *rd, eqtune_problem *p, const eqtune_cfg_section *ps,
                     const char *key, eqtune_vehicle_field field, size_t unit, size_t draw,
                     eqtune_scatter_param **params) {
  for (size_t k = 0; k < p->scatter.param_count; k++)
    if (strcmp((*params)[k].key, key) == 0) {
      char found[160];
      snprintf(found, sizeof found, "%s a second time", key);
      return eqt_cfg_sec_fail(ps, "target", found, "each value scattered by one parameter only");
    }
  void *grown = realloc(*params, (p->scatter.param_count + 1) * sizeof **params);
  if (!grown) return oom(rd);
  *params = grown;
  eqtune_scatter_param *sp = &(*params)[p->scatter.param_count++];
  memset(sp, 0, sizeof *sp);
  snprintf(sp->key, sizeof sp->key, "%s", key);
  sp->field = field;
  sp->unit = unit;
  sp->draw = draw;
  p->scatter.params = *params;
  return 1;
}

static int add_draw(const eqtune_cfg_reader *rd, eqtune_problem *p, eqtune_scatter_draw d,
                    eqtune_scatter_draw **draws, size_t *index) {
  void *grown = realloc(*draws, (p->scatter.draw_count + 1) * sizeof **draws);
  if (!grown) return oom(rd);
  *draws = grown;
  *index = p->scatter.draw_count;
  (*draws)[p->scatter.draw_count++] = d;
  p->scatter.draws = *draws;
  return 1;
}

/* The vehicle field a unit parameter's factor multiplies. */
static eqtune_vehicle_field unit_field(eqtune_param param) {
  switch (param) {
  case EQTUNE_PARAM_POSITION: return EQTUNE_FIELD_UNIT_POSITION;
  case EQTUNE_PARAM_MASS: return EQTUNE_FIELD_UNIT_MASS;
  case EQTUNE_PARAM_FREQUENCY: return EQTUNE_FIELD_UNIT_FREQUENCY;
  case EQTUNE_PARAM_STIFFNESS: return EQTUNE_FIELD_UNIT_STIFFNESS;
  default: return EQTUNE_FIELD_UNIT_DAMPING;
  }
}

/* A parameter's target resolved into its keys: a body key (one draw), or the units it names
 * (one draw per unit, or one shared draw). units: scratch of equipment_count + 1. */
static int add_target(const eqtune_cfg_reader *rd, eqtune_problem *p, const eqtune_cfg_section *ps,
                      const char *target, eqtune_scatter_draw d, int shared, size_t *units,
                      eqtune_scatter_param **params, eqtune_scatter_draw **draws) {
  size_t draw = 0;
  for (int b = 0; b < 3; b++)
    if (strcmp(target, BODY_TARGETS[b]) == 0)
      return add_draw(rd, p, d, draws, &draw) &&
             add_param(rd, p, ps, target, (eqtune_vehicle_field)b, 0, draw, params);
  const char *t = strncmp(target, "equipment.", 10) == 0 ? target + 10 : target;
  eqtune_param param;
  size_t n = 0;
  eqtune_issue is;
  if (!eqtune_target_resolve(&p->vehicle, t, &param, units, &n, &is))
    return eqt_cfg_sec_fail(ps, "target", is.found, "%s; or body.mass_kg, body.bending_stiffness_Nm2, "
                               "body.damping.value", is.expected);
  const eqtune_vehicle_field field = unit_field(param);
  for (size_t k = 0; k < n; k++) {
    char key[128];
    eqtune_equipment *u = (eqtune_equipment *)(uintptr_t)&p->vehicle.equipment[units[k]];
    if (!unit_key_field(u, eqtune_param_name(param))) {
      /* a factor on the unstated number of a mount would change the stated one by another
       * law (k = m (2 pi f)^2); scatter the number the unit states */
      char found[160];
      snprintf(found, sizeof found, "\"%s\" (%s states its mount's %s by %s)", target, u->name,
               param == EQTUNE_PARAM_DAMPING ? "damper" : "spring",
               param == EQTUNE_PARAM_DAMPING ? "damping_Ns_m"
               : u->spring == EQTUNE_SPRING_BY_STIFFNESS ? "stiffness_N_m" : "frequency_Hz");
      return eqt_cfg_sec_fail(ps, "target", found, "a target on the number each unit states (frequency_Hz or "
                                 "stiffness_N_m, damping_ratio)");
    }
    snprintf(key, sizeof key, "equipment.%s.%s", p->vehicle.equipment[units[k]].name, eqtune_param_name(param));
    if ((k == 0 || !shared) && !add_draw(rd, p, d, draws, &draw)) return 0;
    if (!add_param(rd, p, ps, key, field, units[k], draw, params)) return 0;
  }
  return 1;
}

/* scatter.parameters.[i]: target, distribution, relative, shared. */
static int read_scatter_param(const eqtune_cfg_reader *rd, eqtune_problem *p, int i,
                              const config_setting_t *s, size_t *units,
                              eqtune_scatter_param **params, eqtune_scatter_draw **draws) {
  static const char *const pknown[] = {"target", "distribution", "relative", "shared", NULL};
  static const char *const dists[] = {"normal", "uniform"};
  eqtune_cfg_section ps;
  const char *target = NULL;
  int dist = 0, shared = 0, has_shared = 0;
  double relative = NAN;
  char found[96], prefix[64];
  snprintf(prefix, sizeof prefix, "scatter.parameters.[%d]", i);
  if (!config_setting_is_group(s)) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_fail_at(rd, s, prefix, found, "a group { target = \"*.frequency_Hz\"; distribution = \"normal\"; "
                              "relative = 0.08; }");
  }
  eqt_cfg_sec_init(&ps, rd, s, prefix);
  if (!eqt_cfg_sec_known(&ps, pknown) ||
      !eqt_cfg_get_string(&ps, "target", 1, "a target such as \"*.frequency_Hz\" or \"body.mass_kg\"", &target) ||
      !eqt_cfg_get_enum(&ps, "distribution", 1, dists, 2, NULL, &dist) ||
      !eqt_cfg_get_real(&ps, "relative", 1, " (the relative standard deviation or half-width)", &relative) ||
      !eqt_cfg_get_bool(&ps, "shared", &has_shared, &shared))
    return 0;
  /* a factor must stay > 0: uniform 1 − relative > 0; normal 1 − 3·relative > 0 (±3σ) */
  if (!(relative >= 0.0) || (dist == EQTUNE_SCATTER_UNIFORM && relative >= 1.0) ||
      (dist == EQTUNE_SCATTER_NORMAL && relative >= 1.0 / 3.0))
    return eqt_cfg_sec_fail_real(&ps, "relative", relative,
                                    dist == EQTUNE_SCATTER_UNIFORM
                                        ? "a number >= 0 and < 1 for a uniform distribution (factors in [1 - relative, 1 + relative] stay > 0)"
                                        : "a number >= 0 and < 1/3 for a normal distribution (factors within ±3 sigma stay > 0)");
  const eqtune_scatter_draw d = {(eqtune_scatter_distribution)dist, relative};
  return add_target(rd, p, &ps, target, d, shared, units, params, draws);
}

static int read_scatter(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top, eqtune_problem *p) {
  static const char *const known[] = {"samples", "seed", "statistic", "parameters", NULL};
  eqtune_cfg_section sec;
  long long samples = 64, seed = 1;
  char found[96];
  const char *stat = NULL;
  eqtune_statistic_parse("p95", &p->statistic);
  if (!eqt_cfg_sec_open(&sec, top, "scatter", 0, "a group scatter = { samples = 64; parameters = ( ... ); }"))
    return 0;
  p->has_scatter = sec.group != NULL;
  if (!sec.group) return 1;
  char limit[96];
  snprintf(limit, sizeof limit, "an integer from 2 to %d", EQTUNE_SCATTER_MAX_SAMPLES);
  if (!eqt_cfg_sec_known(&sec, known) ||
      !eqt_cfg_get_integer(&sec, "samples", 2, EQTUNE_SCATTER_MAX_SAMPLES, limit, &samples) ||
      !eqt_cfg_get_integer(&sec, "seed", 0, 0xFFFFFFFFll, "an integer from 0 to 4294967295", &seed) ||
      !eqt_cfg_get_string(&sec, "statistic", 0, "one of mean, max, p50, p90, p95, p99, mean+1std, "
                             "mean+2std, mean+3std", &stat))
    return 0;
  if (stat && !eqtune_statistic_parse(stat, &p->statistic)) {
    eqt_cfg_describe(eqt_cfg_member(&sec, "statistic"), found, sizeof found);
    return eqt_cfg_sec_fail(&sec, "statistic", found, "one of \"mean\", \"max\", \"p50\", \"p90\", \"p95\", "
                               "\"p99\", \"mean+1std\", \"mean+2std\", \"mean+3std\"");
  }
  p->scatter.samples = (size_t)samples;
  p->scatter.seed = (unsigned long)seed;
  const config_setting_t *list = eqt_cfg_member(&sec, "parameters");
  if (!list || !config_setting_is_list(list) || config_setting_length(list) == 0) {
    if (list) eqt_cfg_describe(list, found, sizeof found);
    return eqt_cfg_sec_fail(&sec, "parameters", list ? found : "nothing",
                               "a non-empty list ( { target = \"*.frequency_Hz\"; distribution = \"normal\"; "
                               "relative = 0.08; }, ... )");
  }
  eqtune_scatter_param *params = NULL;
  eqtune_scatter_draw *draws = NULL;
  size_t *units = malloc((p->vehicle.equipment_count + 1) * sizeof *units);
  if (!units) return oom(rd);
  int ok = 1;
  for (int i = 0; ok && i < config_setting_length(list); i++)
    ok = read_scatter_param(rd, p, i, config_setting_get_elem(list, (unsigned)i), units, &params,
                            &draws);
  free(units);
  return ok;
}

/* ---- the section ---------------------------------------------------------------------------- */

int eqt_cfg_read_robust(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top, eqtune_problem *p) {
  static const char *const modes[] = {"max", "mean"};
  eqtune_cfg_section opt;
  if (!eqt_cfg_sec_open(&opt, top, "optimize", 0, "a group")) return 0;
  if (opt.group && !eqt_cfg_get_enum(&opt, "cases", 0, modes, 2, NULL, &p->cases_mean)) return 0;
  return read_cases(rd, top, p) && read_scatter(rd, top, p);
}

void eqt_cfg_robust_free(eqtune_problem *p) {
  for (size_t i = 0; p->cases && i < p->case_count; i++)
    free((void *)(uintptr_t)p->cases[i].vehicle.equipment);
  if (p->case_sets)
    for (size_t i = 0; i < p->case_count; i++) free(p->case_sets[i].entries);
  free(p->cases);
  free(p->case_sets);
  free((void *)(uintptr_t)p->scatter.params);
  free((void *)(uintptr_t)p->scatter.draws);
}
