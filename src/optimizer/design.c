/* Design variables: targets resolved against the base vehicle, and applied to copies of it. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/design.h"

static const char *const PARAM_NAMES[EQTUNE_PARAM_COUNT] = {
    "position_m", "mass_kg", "frequency_Hz", "damping_ratio", "stiffness_N_m"};

const char *eqtune_param_name(eqtune_param p) {
  return (unsigned)p < EQTUNE_PARAM_COUNT ? PARAM_NAMES[p] : NULL;
}

typedef struct {
  eqtune_variable_spec spec;
  eqtune_param param;
  size_t unit_count;
  size_t *units;
} variable;

struct eqtune_design {
  eqtune_vehicle base;         /* equipment points to `equipment` */
  eqtune_equipment *equipment; /* owned copy */
  size_t count;
  variable *vars;
};

void eqtune_design_destroy(eqtune_design *d) {
  if (!d) return;
  for (size_t i = 0; i < d->count; i++) free(d->vars[i].units);
  free(d->vars);
  free(d->equipment);
  free(d);
}

static int has_param(const eqtune_equipment *e, eqtune_param p) {
  return p == EQTUNE_PARAM_POSITION || p == EQTUNE_PARAM_MASS || e->mount == EQTUNE_MOUNT_ELASTIC;
}

static int is_blank(char c) { return c == ' ' || c == '\t'; }

/* [a, b) without the blanks around it. */
static void trim(const char **a, const char **b) {
  while (*a < *b && is_blank(**a)) (*a)++;
  while (*b > *a && is_blank((*b)[-1])) (*b)--;
}

/* The target as "found" text: quoted, cut, control characters escaped (a target is echoed in
 * messages and must not be able to move the user's cursor). */
static void quote_target(char *buf, size_t size, const char *t) {
  size_t used = 0;
  if (size < 8) { if (size) buf[0] = '\0'; return; }
  buf[used++] = '"';
  for (; *t && used + 6 < size; t++) {
    const unsigned char c = (unsigned char)*t;
    if (c < 0x20 || c == 0x7f) used += (size_t)snprintf(buf + used, size - used, "\\x%02x", c);
    else if (c == '"' || c == '\\') { buf[used++] = '\\'; buf[used++] = (char)c; }
    else buf[used++] = (char)c;
  }
  if (*t) { memcpy(buf + used, "...", 3); used += 3; }
  buf[used++] = '"';
  buf[used] = '\0';
}

/* "eq1, eq2" (the units that have the parameter when elastic_only), or "none". */
static void list_units(const eqtune_vehicle *v, int elastic_only, char *buf, size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  for (size_t i = 0; i < v->equipment_count && used + 1 < size; i++) {
    if (elastic_only && v->equipment[i].mount != EQTUNE_MOUNT_ELASTIC) continue;
    int w = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", v->equipment[i].name);
    if (w < 0) break;
    used += (size_t)w;
  }
  if (used >= size && size > 4) memcpy(buf + size - 4, "...", 4);
  if (!buf[0]) snprintf(buf, size, "none");
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static int target_issue(eqtune_issue *is, const char *target, const char *fmt, ...) {
  if (is) {
    va_list ap;
    snprintf(is->key, sizeof is->key, "target");
    quote_target(is->found, sizeof is->found, target);
    va_start(ap, fmt);
    vsnprintf(is->expected, sizeof is->expected, fmt, ap);
    va_end(ap);
  }
  return 0;
}

static const char PARAM_LIST[] = "position_m, mass_kg, frequency_Hz, stiffness_N_m, damping_ratio";

int eqtune_target_resolve(const eqtune_vehicle *v, const char *target, eqtune_param *param,
                          size_t *units, size_t *unit_count, eqtune_issue *issue) {
  char names[120];
  const char *dot = strchr(target, '.');
  if (!dot || strchr(dot + 1, '.'))
    return target_issue(issue, target, "NAME.param, *.param or NAME1,NAME2.param with param one of %s",
                        PARAM_LIST);
  const char *pa = dot + 1, *pb = dot + strlen(dot);
  trim(&pa, &pb);
  int p = -1;
  for (int k = 0; k < EQTUNE_PARAM_COUNT; k++)
    if (strlen(PARAM_NAMES[k]) == (size_t)(pb - pa) && strncmp(pa, PARAM_NAMES[k], (size_t)(pb - pa)) == 0)
      p = k;
  if (p < 0)
    return target_issue(issue, target, "a parameter after the '.' that is one of %s", PARAM_LIST);
  if (v->equipment_count == 0)
    return target_issue(issue, target, "a target that names equipment (the problem has none)");
  const int elastic_only = p == EQTUNE_PARAM_FREQUENCY || p == EQTUNE_PARAM_DAMPING ||
                           p == EQTUNE_PARAM_STIFFNESS;
  size_t n = 0;
  const char *ua = target, *ub = dot;
  trim(&ua, &ub);
  if (ub - ua == 1 && *ua == '*') {
    for (size_t j = 0; j < v->equipment_count; j++)
      if (has_param(&v->equipment[j], (eqtune_param)p)) units[n++] = j;
    if (n == 0)
      return target_issue(issue, target, "a target that matches at least one %s unit (the problem has none)",
                          elastic_only ? "elastic" : "equipment");
  } else {
    list_units(v, elastic_only, names, sizeof names);
    for (const char *s = target; s <= dot;) {
      const char *comma = memchr(s, ',', (size_t)(dot - s));
      const char *a = s, *b = comma ? comma : dot;
      trim(&a, &b);
      if (a == b)
        return target_issue(issue, target, "unit names separated by commas before the '.'");
      size_t found = v->equipment_count;
      for (size_t j = 0; j < v->equipment_count; j++)
        if (strlen(v->equipment[j].name) == (size_t)(b - a) &&
            strncmp(v->equipment[j].name, a, (size_t)(b - a)) == 0)
          found = j;
      if (found == v->equipment_count)
        return target_issue(issue, target, "equipment names from %s (or *) before the '.'", names);
      for (size_t k = 0; k < n; k++)
        if (units[k] == found)
          return target_issue(issue, target, "each unit named once (%s is repeated)",
                              v->equipment[found].name);
      if (!has_param(&v->equipment[found], (eqtune_param)p))
        return target_issue(issue, target, "elastic units for %s (%s is rigid; the elastic ones are %s)",
                            PARAM_NAMES[p], v->equipment[found].name, names);
      units[n++] = found;
      if (!comma) break;
      s = comma + 1;
    }
  }
  *param = (eqtune_param)p;
  *unit_count = n;
  return 1;
}

/* Resolve one target into its parameter and units. */
static eqtune_status resolve(const eqtune_vehicle *v, const char *target, variable *var,
                             eqtune_error *err) {
  eqtune_issue is;
  var->units = malloc((v->equipment_count ? v->equipment_count : 1) * sizeof *var->units);
  if (!var->units) return eqtune_error_set(err, EQTUNE_ENOMEM, "design: out of memory");
  var->unit_count = 0;
  if (!eqtune_target_resolve(v, target, &var->param, var->units, &var->unit_count, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "target %s: expected %s", is.found, is.expected);
  return EQTUNE_OK;
}

eqtune_status eqtune_design_create(const eqtune_vehicle *base, size_t n,
                                   const eqtune_variable_spec *specs, eqtune_design **out,
                                   eqtune_error *err) {
  if (!base || !out || (n && !specs)) return eqtune_error_set(err, EQTUNE_EINVAL, "design: NULL argument");
  eqtune_design *d = calloc(1, sizeof *d);
  if (!d) return eqtune_error_set(err, EQTUNE_ENOMEM, "design: out of memory");
  const size_t ne = base->equipment_count;
  d->base = *base;
  d->equipment = malloc((ne ? ne : 1) * sizeof *d->equipment);
  d->vars = calloc(n ? n : 1, sizeof *d->vars);
  if (!d->equipment || !d->vars) {
    eqtune_design_destroy(d);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "design: out of memory");
  }
  if (ne) memcpy(d->equipment, base->equipment, ne * sizeof *d->equipment);
  d->base.equipment = d->equipment;
  for (size_t i = 0; i < n; i++) {
    d->count = i + 1;
    d->vars[i].spec = specs[i];
    if (!(isfinite(specs[i].min) && isfinite(specs[i].max) && specs[i].min < specs[i].max)) {
      eqtune_design_destroy(d);
      return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": bounds [%g, %g], expected min < max",
                              specs[i].target, specs[i].min, specs[i].max);
    }
    eqtune_status st = resolve(&d->base, specs[i].target, &d->vars[i], err);
    if (st != EQTUNE_OK) {
      eqtune_design_destroy(d);
      return st;
    }
  }
  d->count = n;
  *out = d;
  return EQTUNE_OK;
}

size_t eqtune_design_dimension(const eqtune_design *d) { return d->count; }
const eqtune_variable_spec *eqtune_design_variable(const eqtune_design *d, size_t i) {
  return &d->vars[i].spec;
}
eqtune_param eqtune_design_param(const eqtune_design *d, size_t i) { return d->vars[i].param; }
const size_t *eqtune_design_units(const eqtune_design *d, size_t i, size_t *count) {
  if (count) *count = d->vars[i].unit_count;
  return d->vars[i].units;
}
const eqtune_vehicle *eqtune_design_base(const eqtune_design *d) { return &d->base; }

double eqtune_equipment_get_param(const eqtune_equipment *e, eqtune_param p) {
  switch (p) {
  case EQTUNE_PARAM_POSITION: return e->position_m;
  case EQTUNE_PARAM_MASS: return e->mass_kg;
  default: break;
  }
  if (e->mount != EQTUNE_MOUNT_ELASTIC)
    return p == EQTUNE_PARAM_FREQUENCY ? e->frequency_Hz
           : p == EQTUNE_PARAM_STIFFNESS ? e->stiffness_N_m
                                         : e->damping_ratio;
  const eqtune_mount_values mv = eqtune_equipment_mount_values(e);
  return p == EQTUNE_PARAM_FREQUENCY ? mv.frequency_Hz
         : p == EQTUNE_PARAM_STIFFNESS ? mv.stiffness_N_m
                                       : mv.damping_ratio;
}

void eqtune_equipment_set_param(eqtune_equipment *e, eqtune_param p, double value) {
  switch (p) {
  case EQTUNE_PARAM_POSITION: e->position_m = value; break;
  case EQTUNE_PARAM_MASS: e->mass_kg = value; break;
  case EQTUNE_PARAM_FREQUENCY:
    e->frequency_Hz = value;
    e->spring = EQTUNE_SPRING_BY_FREQUENCY;
    break;
  case EQTUNE_PARAM_STIFFNESS:
    e->stiffness_N_m = value;
    e->spring = EQTUNE_SPRING_BY_STIFFNESS;
    break;
  default:
    e->damping_ratio = value;
    e->damper = EQTUNE_DAMPER_BY_RATIO;
    break;
  }
}

int eqtune_param_same_property(eqtune_param p, eqtune_param q) {
  const int spring_p = p == EQTUNE_PARAM_FREQUENCY || p == EQTUNE_PARAM_STIFFNESS;
  const int spring_q = q == EQTUNE_PARAM_FREQUENCY || q == EQTUNE_PARAM_STIFFNESS;
  return p == q || (spring_p && spring_q);
}

void eqtune_design_start(const eqtune_design *d, double *x) {
  for (size_t i = 0; i < d->count; i++) {
    const variable *v = &d->vars[i];
    double value = eqtune_equipment_get_param(&d->equipment[v->units[0]], v->param);
    if (value < v->spec.min) value = v->spec.min;
    if (value > v->spec.max) value = v->spec.max;
    x[i] = value;
  }
}

void eqtune_design_apply(const eqtune_design *d, const double *x, eqtune_vehicle *vehicle,
                         eqtune_equipment *equipment) {
  *vehicle = d->base;
  if (d->base.equipment_count)
    memcpy(equipment, d->equipment, d->base.equipment_count * sizeof *equipment);
  vehicle->equipment = equipment;
  for (size_t i = 0; i < d->count; i++)
    for (size_t k = 0; k < d->vars[i].unit_count; k++)
      eqtune_equipment_set_param(&equipment[d->vars[i].units[k]], d->vars[i].param, x[i]);
}
