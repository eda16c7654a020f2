/* Design variables: targets resolved against the base vehicle, and applied to copies of it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/optimizer.h"

static const char *const PARAM_NAMES[EQTUNE_PARAM_COUNT] = {"position_m", "mass_kg",
                                                            "frequency_Hz", "damping_ratio"};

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

/* Resolve one target into its parameter and units. */
static eqtune_status resolve(const eqtune_vehicle *v, const char *target, variable *var,
                             eqtune_error *err) {
  const char *dot = strrchr(target, '.');
  if (!dot)
    return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": expected NAME.parameter", target);
  int p = -1;
  for (int k = 0; k < EQTUNE_PARAM_COUNT; k++)
    if (strcmp(dot + 1, PARAM_NAMES[k]) == 0) p = k;
  if (p < 0)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "target \"%s\": unknown parameter \"%s\", expected position_m, "
                            "mass_kg, frequency_Hz or damping_ratio",
                            target, dot + 1);
  var->param = (eqtune_param)p;
  var->units = malloc((v->equipment_count ? v->equipment_count : 1) * sizeof *var->units);
  if (!var->units) return eqtune_error_set(err, EQTUNE_ENOMEM, "design: out of memory");
  var->unit_count = 0;
  const size_t names_len = (size_t)(dot - target);
  if (names_len == 1 && target[0] == '*') {
    for (size_t j = 0; j < v->equipment_count; j++)
      if (has_param(&v->equipment[j], var->param)) var->units[var->unit_count++] = j;
    if (var->unit_count == 0)
      return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": no unit has %s", target,
                              PARAM_NAMES[p]);
    return EQTUNE_OK;
  }
  for (const char *s = target; s < dot;) {
    const char *comma = memchr(s, ',', (size_t)(dot - s));
    const size_t len = (size_t)((comma ? comma : dot) - s);
    size_t found = v->equipment_count;
    for (size_t j = 0; j < v->equipment_count; j++)
      if (strlen(v->equipment[j].name) == len && strncmp(v->equipment[j].name, s, len) == 0) found = j;
    if (found == v->equipment_count)
      return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": no unit named \"%.*s\"", target,
                              (int)len, s);
    if (!has_param(&v->equipment[found], var->param))
      return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": unit \"%.*s\" is rigid and has no %s",
                              target, (int)len, s, PARAM_NAMES[p]);
    for (size_t k = 0; k < var->unit_count; k++)
      if (var->units[k] == found)
        return eqtune_error_set(err, EQTUNE_EINVAL, "target \"%s\": unit \"%.*s\" named twice",
                                target, (int)len, s);
    var->units[var->unit_count++] = found;
    s = comma ? comma + 1 : dot;
  }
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

double *eqtune_equipment_param(eqtune_equipment *e, eqtune_param p) {
  switch (p) {
  case EQTUNE_PARAM_POSITION: return &e->position_m;
  case EQTUNE_PARAM_MASS: return &e->mass_kg;
  case EQTUNE_PARAM_FREQUENCY: return &e->frequency_Hz;
  default: return &e->damping_ratio;
  }
}

void eqtune_design_start(const eqtune_design *d, double *x) {
  for (size_t i = 0; i < d->count; i++) {
    const variable *v = &d->vars[i];
    double value = *eqtune_equipment_param(&d->equipment[v->units[0]], v->param);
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
      *eqtune_equipment_param(&equipment[d->vars[i].units[k]], d->vars[i].param) = x[i];
}
