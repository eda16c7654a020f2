/* The optimize section of a problem file: objective, design variables (targets resolved
 * against the vehicle just read), layout constraints, algorithm, pareto
 * (docs/problem-format.md, docs/constraints.md). */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"
#include "eqtune/objective.h"
#include "objective/objective_internal.h"

/* ---- optimize ------------------------------------------------------------------------------ */

/* the design parameters, spelled as in targets (optimizer.h) */
enum { PARAM_COUNT = EQTUNE_PARAM_COUNT };
#define PARAM_NAME(p) eqtune_param_name((eqtune_param)(p))

/* The slot of owner[] (read_variables) of a parameter: frequency_Hz and stiffness_N_m are the
 * same spring, so they share one. */
static size_t property_slot(int param) {
  return eqtune_param_same_property((eqtune_param)param, EQTUNE_PARAM_FREQUENCY)
             ? (size_t)EQTUNE_PARAM_FREQUENCY
             : (size_t)param;
}

/* A target (optimizer.h's grammar, eqtune_target_resolve) into the units it sets (hit[i] = 1)
 * and the parameter; the message points at the variable's target line. */
static int parse_target(const eqtune_cfg_section *var, const eqtune_vehicle *v, const char *target,
                        unsigned char *hit, size_t *units, int *param) {
  eqtune_issue is;
  eqtune_param p;
  size_t n = 0;
  if (!eqtune_target_resolve(v, target, &p, units, &n, &is))
    return eqt_cfg_sec_fail(var, "target", is.found, "%s", is.expected);
  memset(hit, 0, v->equipment_count);
  for (size_t k = 0; k < n; k++) hit[units[k]] = 1;
  *param = (int)p;
  return 1;
}

/* A bound must be a value the vehicle accepts; eqtune_vehicle_check decides, on a copy with the
 * targeted parameter set to the bound. */
static int check_bound(const eqtune_cfg_section *var, const char *which, const eqtune_vehicle *v,
                       eqtune_equipment *scratch, const unsigned char *hit, int param,
                       double bound) {
  eqtune_issue is;
  char found[40];
  eqtune_vehicle trial = *v;
  memcpy(scratch, v->equipment, v->equipment_count * sizeof *scratch);
  for (size_t i = 0; i < v->equipment_count; i++)
    if (hit[i]) eqtune_equipment_set_param(&scratch[i], (eqtune_param)param, bound);
  trial.equipment = scratch;
  if (eqtune_vehicle_check(&trial, &is)) return 1;
  eqt_format_real(found, sizeof found, bound);
  return eqt_cfg_sec_fail(var, which, found, "%s, as it sets %s", is.expected, is.key);
}

/* optimize.variables: each target resolved against the vehicle, its bounds checked by it */
static int read_variables(const eqtune_cfg_section *opt, eqtune_problem *p) {
  static const char *const known[] = {"target", "min", "max", NULL};
  const eqtune_vehicle *v = &p->vehicle;
  eqtune_optimize_spec *o = &p->optimize;
  const config_setting_t *list = eqt_cfg_member(opt, "variables");
  char found[96], prefix[64];
  int ok = 0;
  if (!list) return 1;
  if (!(config_setting_is_list(list) ||
        (config_setting_is_array(list) && config_setting_length(list) == 0))) {
    eqt_cfg_describe(list, found, sizeof found);
    return eqt_cfg_sec_fail(opt, "variables", found,
                    "a list ( { target = \"eq1.position_m\"; min = ...; max = ...; }, ... )");
  }
  const size_t n = (size_t)config_setting_length(list), units = v->equipment_count;
  if (n == 0) return 1;
  /* owner[u * PARAM_COUNT + param]: 1 + the variable that sets it, so that two variables
   * cannot fight over one parameter. */
  o->variables = calloc(n, sizeof *o->variables);
  int *owner = calloc(units * PARAM_COUNT + 1, sizeof *owner);
  unsigned char *hit = malloc(units + 1);
  size_t *unit_list = malloc((units + 1) * sizeof *unit_list);
  eqtune_equipment *scratch = malloc((units + 1) * sizeof *scratch);
  if (!o->variables || !owner || !hit || !unit_list || !scratch) {
    eqtune_error_set(opt->rd->err, EQTUNE_ENOMEM, "%s: out of memory", opt->rd->src->files[0]);
    goto done;
  }
  for (size_t i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(list, (unsigned)i);
    eqtune_variable_spec *var = &o->variables[o->variable_count];
    const char *target = NULL;
    eqtune_cfg_section vs;
    int param = 0;
    snprintf(prefix, sizeof prefix, "optimize.variables.[%zu]", i);
    if (!config_setting_is_group(s)) {
      eqt_cfg_describe(s, found, sizeof found);
      eqt_cfg_fail_at(opt->rd, s, prefix, found, "a group { target = \"...\"; min = ...; max = ...; }");
      goto done;
    }
    eqt_cfg_sec_init(&vs, opt->rd, s, prefix);
    var->min = var->max = NAN;
    if (!eqt_cfg_sec_known(&vs, known) ||
        !eqt_cfg_get_string(&vs, "target", 1, "a target string such as \"eq1.position_m\"", &target))
      goto done;
    if (strlen(target) >= sizeof var->target) {
      snprintf(found, sizeof found, "a string of %zu characters", strlen(target));
      eqt_cfg_sec_fail(&vs, "target", found, "a target of at most %zu characters", sizeof var->target - 1);
      goto done;
    }
    if (!parse_target(&vs, v, target, hit, unit_list, &param) ||
        !eqt_cfg_get_real(&vs, "min", 1, " (the lower bound)", &var->min) ||
        !eqt_cfg_get_real(&vs, "max", 1, " (the upper bound)", &var->max))
      goto done;
    memcpy(var->target, target, strlen(target) + 1);
    if (!(var->min < var->max)) {
      char lo[32];
      eqt_format_real(found, sizeof found, var->max);
      eqt_format_real(lo, sizeof lo, var->min);
      eqt_cfg_sec_fail(&vs, "max", found, "a number greater than min = %s", lo);
      goto done;
    }
    for (size_t u = 0; u < units; u++) {
      int *who = &owner[u * PARAM_COUNT + property_slot(param)];
      if (!hit[u]) continue;
      if (*who) {
        const int spring = property_slot(param) == (size_t)EQTUNE_PARAM_FREQUENCY;
        snprintf(found, sizeof found, "\"%.60s\"", target);
        eqt_cfg_sec_fail(&vs, "target", found,
                 "a parameter no other variable sets (%s.%s is already set by "
                 "optimize.variables.[%d]%s)",
                 v->equipment[u].name, PARAM_NAME(param), *who - 1,
                 spring ? ": frequency_Hz and stiffness_N_m are one spring" : "");
        goto done;
      }
      *who = (int)i + 1;
    }
    if (!check_bound(&vs, "min", v, scratch, hit, param, var->min) ||
        !check_bound(&vs, "max", v, scratch, hit, param, var->max))
      goto done;
    o->variable_count++;
  }
  ok = 1;
done:
  free(owner);
  free(hit);
  free(unit_list);
  free(scratch);
  return ok;
}

static int read_keep_out(const eqtune_cfg_section *con, eqtune_optimize_spec *o) {
  const config_setting_t *list = eqt_cfg_member(con, "keep_out_m");
  char found[96], key[64];
  static const char what[] = "a list of [lo, hi] intervals (m), e.g. ( [1.9, 5.1], [19.9, 23.1] )";
  if (!list) return 1;
  if (!(config_setting_is_list(list) ||
        (config_setting_is_array(list) && config_setting_length(list) == 0))) {
    eqt_cfg_describe(list, found, sizeof found);
    return eqt_cfg_sec_fail(con, "keep_out_m", found, "%s", what);
  }
  const size_t n = (size_t)config_setting_length(list);
  if (n == 0) return 1;
  if (!(o->keep_out_m = calloc(n, sizeof *o->keep_out_m))) {
    eqtune_error_set(con->rd->err, EQTUNE_ENOMEM, "%s: out of memory", con->rd->src->files[0]);
    return 0;
  }
  for (size_t i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(list, (unsigned)i);
    double pair[2];
    snprintf(key, sizeof key, "optimize.constraints.keep_out_m.[%zu]", i);
    if (!(config_setting_is_array(s) || config_setting_is_list(s)) ||
        config_setting_length(s) != 2) {
      eqt_cfg_describe(s, found, sizeof found);
      return eqt_cfg_fail_at(con->rd, s, key, found, "an interval [lo, hi] of 2 numbers (m)");
    }
    for (unsigned k = 0; k < 2; k++) {
      char elem_key[80];
      snprintf(elem_key, sizeof elem_key, "%s.[%u]", key, k);
      if (!eqt_cfg_read_number_at(con->rd, config_setting_get_elem(s, k), elem_key, " (m)", &pair[k]))
        return 0;
    }
    if (!(pair[0] < pair[1])) {
      char lo[32], hi[32];
      eqt_format_real(lo, sizeof lo, pair[0]);
      eqt_format_real(hi, sizeof hi, pair[1]);
      snprintf(found, sizeof found, "[%s, %s]", lo, hi);
      return eqt_cfg_fail_at(con->rd, s, key, found, "an interval [lo, hi] with lo < hi (m)");
    }
    o->keep_out_m[i][0] = pair[0];
    o->keep_out_m[i][1] = pair[1];
    o->keep_out_count++;
  }
  return 1;
}

/* keep_out_around_bogies_m = d: a keep-out zone [p - d, p + d] around each bogie centre p of
 * the vehicle as read (after --set), added to the keep_out_m zones: zones that follow the
 * bogies when they move. */
static int read_keep_out_bogies(const eqtune_cfg_section *con, const eqtune_problem *p,
                                eqtune_optimize_spec *o) {
  double d = NAN;
  if (!eqt_cfg_get_real(con, "keep_out_around_bogies_m", 0, " (m)", &d)) return 0;
  if (isnan(d)) return 1;
  if (!(d > 0.0))
    return eqt_cfg_sec_fail_real(con, "keep_out_around_bogies_m", d,
                                    "a number > 0 (m): the half width of a zone around each bogie centre");
  double(*zones)[2] = realloc(o->keep_out_m, (o->keep_out_count + 2) * sizeof *zones);
  if (!zones) {
    eqtune_error_set(con->rd->err, EQTUNE_ENOMEM, "%s: out of memory", con->rd->src->files[0]);
    return 0;
  }
  o->keep_out_m = zones;
  for (int b = 0; b < 2; b++) {
    zones[o->keep_out_count][0] = p->vehicle.bogies.positions_m[b] - d;
    zones[o->keep_out_count][1] = p->vehicle.bogies.positions_m[b] + d;
    o->keep_out_count++;
  }
  return 1;
}

/* objective and weights */
static int read_objective(const eqtune_cfg_section *sec, eqtune_problem *p) {
  eqtune_optimize_spec *o = &p->optimize;
  const char *objectives[EQTUNE_OBJECTIVE_COUNT]; /* the names of the objective table */
  int objective = 0;
  char found[96];
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    objectives[k] = eqtune_objective_kind_name((eqtune_objective_kind)k);
  if (!eqt_cfg_get_enum(sec, "objective", 0, objectives, EQTUNE_OBJECTIVE_COUNT, NULL, &objective) ||
      !eqt_cfg_get_pair(sec, "weights", 0, "an array of exactly 2 numbers [w1, w2]", o->weights))
    return 0;
  snprintf(o->objective, sizeof o->objective, "%s", objectives[objective]);
  if (!(o->weights[0] >= 0.0 && o->weights[1] >= 0.0 && o->weights[0] + o->weights[1] > 0.0)) {
    char a[32], b[32];
    eqt_format_real(a, sizeof a, o->weights[0]);
    eqt_format_real(b, sizeof b, o->weights[1]);
    snprintf(found, sizeof found, "[%s, %s]", a, b);
    return eqt_cfg_sec_fail(sec, "weights", found, "two numbers >= 0, not both 0");
  }
  return 1;
}

/* optimize.constraints: the layout constraints and the service limits (docs/constraints.md) */
static int read_constraints(const eqtune_cfg_section *sec, eqtune_problem *p) {
  static const char *const known[] = {"min_gap_m", "balance_tolerance_m", "keep_out_m",
                                      "keep_out_around_bogies_m", "total_mass_kg",
                                      "max_static_deflection_mm", "max_mount_stroke_mm",
                                      "min_bending_frequency_Hz", NULL};
  eqtune_optimize_spec *o = &p->optimize;
  eqtune_cfg_section con;
  if (!eqt_cfg_sec_open(&con, sec, "constraints", 0, "a group constraints = { min_gap_m = ...; ... }") ||
      !eqt_cfg_sec_known(&con, known) ||
      !eqt_cfg_get_real(&con, "min_gap_m", 0, " (m)", &o->min_gap_m) ||
      !eqt_cfg_get_real(&con, "balance_tolerance_m", 0, " (m)", &o->balance_tolerance_m) ||
      !eqt_cfg_get_real(&con, "total_mass_kg", 0, " (kg)", &o->total_mass_kg) || !read_keep_out(&con, o) ||
      !read_keep_out_bogies(&con, p, o))
    return 0;
  if (o->min_gap_m < 0.0)
    return eqt_cfg_sec_fail_real(&con, "min_gap_m", o->min_gap_m, "a number >= 0 (m)");
  if (o->balance_tolerance_m < 0.0)
    return eqt_cfg_sec_fail_real(&con, "balance_tolerance_m", o->balance_tolerance_m, "a number >= 0 (m)");
  if (o->total_mass_kg <= 0.0)
    return eqt_cfg_sec_fail_real(&con, "total_mass_kg", o->total_mass_kg, "a number > 0 (kg)");
  if (!eqt_cfg_get_real(&con, "max_static_deflection_mm", 0, " (mm)", &o->max_static_deflection_mm) ||
      !eqt_cfg_get_real(&con, "max_mount_stroke_mm", 0, " (mm)", &o->max_mount_stroke_mm) ||
      !eqt_cfg_get_real(&con, "min_bending_frequency_Hz", 0, " (Hz)", &o->min_bending_frequency_Hz))
    return 0;
  if (o->max_static_deflection_mm <= 0.0)
    return eqt_cfg_sec_fail_real(&con, "max_static_deflection_mm", o->max_static_deflection_mm,
                                    "a number > 0 (mm)");
  if (o->max_mount_stroke_mm <= 0.0)
    return eqt_cfg_sec_fail_real(&con, "max_mount_stroke_mm", o->max_mount_stroke_mm,
                                    "a number > 0 (mm)");
  if (o->min_bending_frequency_Hz <= 0.0)
    return eqt_cfg_sec_fail_real(&con, "min_bending_frequency_Hz", o->min_bending_frequency_Hz,
                                    "a number > 0 (Hz)");
  /* a deflection or stroke limit on a problem without an elastic unit would hold silently */
  int elastic = 0;
  for (size_t j = 0; j < p->vehicle.equipment_count; j++)
    elastic = elastic || p->vehicle.equipment[j].mount == EQTUNE_MOUNT_ELASTIC;
  const char *limits[2] = {"max_static_deflection_mm", "max_mount_stroke_mm"};
  const double values[2] = {o->max_static_deflection_mm, o->max_mount_stroke_mm};
  for (int k = 0; k < 2 && !elastic; k++)
    if (!isnan(values[k]))
      return eqt_cfg_sec_fail_real(&con, limits[k], values[k],
                                      "an elastic unit to limit (every unit of the problem is "
                                      "rigid), or no such limit");
  return 1;
}

/* optimize.algorithm. Algorithm names are checked by the optimizer module, which knows NLopt's
 * list. */
static int read_algorithm(const eqtune_cfg_section *sec, eqtune_problem *p) {
  static const char *const known[] = {"global",     "local", "max_evaluations",
                                      "max_time_s", "seed",  NULL};
  eqtune_optimize_spec *o = &p->optimize;
  eqtune_cfg_section alg;
  long long evaluations = o->max_evaluations, seed = (long long)o->seed;
  if (!eqt_cfg_sec_open(&alg, sec, "algorithm", 0, "a group algorithm = { global = \"auto\"; ... }") ||
      !eqt_cfg_sec_known(&alg, known) ||
      !eqt_cfg_get_string_buf(&alg, "global", "an NLopt algorithm name such as \"GN_ISRES\", or \"\"",
                      o->global_algorithm, sizeof o->global_algorithm) ||
      !eqt_cfg_get_string_buf(&alg, "local", "an NLopt algorithm name such as \"LN_COBYLA\", or \"\"",
                      o->local_algorithm, sizeof o->local_algorithm) ||
      !eqt_cfg_get_integer(&alg, "max_evaluations", 1, LONG_MAX, "an integer >= 1", &evaluations) ||
      !eqt_cfg_get_real(&alg, "max_time_s", 0, " (s)", &o->max_time_s) ||
      !eqt_cfg_get_integer(&alg, "seed", 0, LLONG_MAX, "an integer >= 0", &seed))
    return 0;
  /* the names NLopt knows (with the line: a typo is the file's fault, not the search's) */
  for (int role = 0; role < 2; role++) {
    const char *name = role ? o->local_algorithm : o->global_algorithm;
    const char *key = role ? "local" : "global";
    if (name[0] && strcmp(name, "auto") != 0 && !eqtune_algorithm_known(name)) {
      char found[96];
      eqt_cfg_describe(eqt_cfg_member(&alg, key), found, sizeof found);
      return eqt_cfg_sec_fail(&alg, key, found,
                                 "an NLopt algorithm name such as GN_ISRES, GN_DIRECT_L, GN_CRS2_LM, "
                                 "GN_MLSL_LDS, LN_COBYLA, LN_BOBYQA, LN_SBPLX or AUGLAG, or \"\"");
    }
  }
  if (!o->global_algorithm[0] && !o->local_algorithm[0])
    return eqt_cfg_sec_fail(&alg, eqt_cfg_member(&alg, "local") ? "local" : "global", "\"\"",
                    "a global or a local algorithm (both are empty)");
  if (o->max_time_s < 0.0)
    return eqt_cfg_sec_fail_real(&alg, "max_time_s", o->max_time_s, "a number >= 0 (s), 0 = no limit");
  o->max_evaluations = (long)evaluations;
  o->seed = (unsigned long)seed;
  return 1;
}

/* optimize.pareto: points, and objectives (two different names of the objective table) */
static int read_pareto(const eqtune_cfg_section *sec, eqtune_problem *p) {
  static const char *const known[] = {"points", "objectives", NULL};
  eqtune_optimize_spec *o = &p->optimize;
  eqtune_cfg_section par;
  long long points = o->pareto_points;
  char found[96];
  if (!eqt_cfg_sec_open(&par, sec, "pareto", 0, "a group pareto = { points = 15; }") ||
      !eqt_cfg_sec_known(&par, known) ||
      !eqt_cfg_get_integer(&par, "points", 2, INT_MAX, "an integer >= 2", &points))
    return 0;
  o->pareto_points = (int)points;
  const config_setting_t *po = eqt_cfg_member(&par, "objectives");
  if (!po) return 1;
  char list[300] = "";
  size_t used = 0;
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "",
                             eqtune_objective_kind_name((eqtune_objective_kind)k));
  if (!(config_setting_is_array(po) || config_setting_is_list(po)) || config_setting_length(po) != 2) {
    eqt_cfg_describe(po, found, sizeof found);
    return eqt_cfg_sec_fail(&par, "objectives", found, "two objective names, e.g. [\"peak1\", \"peak2\"] (%s)", list);
  }
  for (unsigned k = 0; k < 2; k++) {
    const config_setting_t *e = config_setting_get_elem(po, k);
    eqtune_objective_kind kind;
    const char *name = config_setting_type(e) == CONFIG_TYPE_STRING ? config_setting_get_string(e) : NULL;
    if (!name || !eqtune_objective_kind_from_name(name, &kind)) {
      eqt_cfg_describe(e, found, sizeof found);
      return eqt_cfg_sec_fail(&par, "objectives", found, "names of the objective table (%s)", list);
    }
    snprintf(o->pareto_objectives[k], sizeof o->pareto_objectives[k], "%s", name);
  }
  if (strcmp(o->pareto_objectives[0], o->pareto_objectives[1]) == 0)
    return eqt_cfg_sec_fail(&par, "objectives", "the same objective twice", "two different objectives");
  return 1;
}

/* The keys of the optimize section, each with its reader, read in this order after the check
 * that no other key is there (NULL: read with the key before it, or by another section's
 * reader). A new key is one line here. */
static const struct {
  const char *key;
  int (*read)(const eqtune_cfg_section *sec, eqtune_problem *p);
} OPTIMIZE_KEYS[] = {
    {"objective", read_objective},
    {"weights", NULL}, /* read_objective */
    {"variables", read_variables},
    {"constraints", read_constraints},
    {"algorithm", read_algorithm},
    {"pareto", read_pareto},
    {"cases", NULL},  /* eqt_cfg_read_robust */
    {"robust", NULL}, /* eqt_cfg_read_robust_objective */
};
enum { OPTIMIZE_KEY_COUNT = sizeof OPTIMIZE_KEYS / sizeof OPTIMIZE_KEYS[0] };

int eqt_cfg_read_optimize(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                             eqtune_problem *p) {
  (void)rd;
  const char *known[OPTIMIZE_KEY_COUNT + 1];
  for (size_t k = 0; k < OPTIMIZE_KEY_COUNT; k++) known[k] = OPTIMIZE_KEYS[k].key;
  known[OPTIMIZE_KEY_COUNT] = NULL;
  eqtune_cfg_section sec;
  if (!eqt_cfg_sec_open(&sec, top, "optimize", 0, "a group optimize = { objective = ...; ... }")) return 0;
  p->optimize.present = sec.group != NULL;
  if (!p->optimize.present) return 1;
  if (!eqt_cfg_sec_known(&sec, known)) return 0;
  for (size_t k = 0; k < OPTIMIZE_KEY_COUNT; k++)
    if (OPTIMIZE_KEYS[k].read && !OPTIMIZE_KEYS[k].read(&sec, p)) return 0;
  return 1;
}

void eqt_cfg_optimize_default(eqtune_optimize_spec *o) {
  memset(o, 0, sizeof *o);
  snprintf(o->objective, sizeof o->objective, "envelope_max");
  o->weights[0] = o->weights[1] = 1.0;
  o->min_gap_m = o->balance_tolerance_m = o->total_mass_kg = NAN;
  o->max_static_deflection_mm = o->max_mount_stroke_mm = o->min_bending_frequency_Hz = NAN;
  /* "auto": the optimiser chooses by the problem (docs/search.md): a deterministic 1-D global
   * method for one variable, sampling + clustered local searches + DE otherwise */
  snprintf(o->global_algorithm, sizeof o->global_algorithm, "auto");
  snprintf(o->local_algorithm, sizeof o->local_algorithm, "auto");
  o->max_evaluations = 3000;
  o->max_time_s = 0.0;
  o->seed = 1;
  o->pareto_points = 15;
  snprintf(o->pareto_objectives[0], sizeof o->pareto_objectives[0], "peak1");
  snprintf(o->pareto_objectives[1], sizeof o->pareto_objectives[1], "peak2");
}


static int has_elastic(const eqtune_problem *p) {
  for (size_t j = 0; j < p->vehicle.equipment_count; j++)
    if (p->vehicle.equipment[j].mount == EQTUNE_MOUNT_ELASTIC) return 1;
  return 0;
}

int eqt_cfg_check_objective_needs(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                                     eqtune_problem *p) {
  if (!p->optimize.present) return 1;
  const char *names[3] = {p->optimize.objective, p->optimize.pareto_objectives[0],
                          p->optimize.pareto_objectives[1]};
  for (int i = 0; i < 3; i++) {
    eqtune_objective_kind kind;
    if (!eqtune_objective_kind_from_name(names[i], &kind)) continue;
    const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(kind);
    if (!(k->needs & EQTUNE_NEEDS_COMFORT)) continue;
    eqtune_cfg_section opt, par;
    char found[96];
    if (!eqt_cfg_sec_open(&opt, top, "optimize", 0, "a group")) return 0;
    const eqtune_cfg_section *at = &opt;
    const char *key = "objective";
    if (i > 0) {
      if (!eqt_cfg_sec_open(&par, &opt, "pareto", 0, "a group")) return 0;
      at = &par;
      key = "objectives";
    }
    snprintf(found, sizeof found, "\"%s\"", k->name);
    if (!p->has_track)
      return eqt_cfg_sec_fail(at, key, found,
                                 "a track section (track = { spectrum = \"german_low\"; }) for the "
                                 "comfort objective, or an envelope objective");
    eqtune_issue is;
    if (!eqtune_comfort_check(&p->comfort, &p->vehicle.excitation, &is))
      return eqt_cfg_fail_issue(rd, &is);
    /* the stroke is the elastic units' */
    if (kind == EQTUNE_OBJECTIVE_STROKE_MAX_MM && !has_elastic(p))
      return eqt_cfg_sec_fail(at, key, found, "an objective of a problem with an elastic unit "
                                 "(every unit is rigid: no mount strokes)");
  }
  /* max_mount_stroke_mm is computed under the track at the comfort speeds (spec §5) */
  if (!isnan(p->optimize.max_mount_stroke_mm)) {
    eqtune_cfg_section opt, con;
    char found[64];
    if (!eqt_cfg_sec_open(&opt, top, "optimize", 0, "a group") ||
        !eqt_cfg_sec_open(&con, &opt, "constraints", 0, "a group"))
      return 0;
    eqt_format_real(found, sizeof found, p->optimize.max_mount_stroke_mm);
    if (!p->has_track)
      return eqt_cfg_sec_fail(&con, "max_mount_stroke_mm", found,
                                 "a track section (track = { spectrum = \"german_low\"; }) to "
                                 "compute the mount stroke under, or no stroke limit");
    eqtune_issue is;
    if (!eqtune_comfort_check(&p->comfort, &p->vehicle.excitation, &is)) {
      /* a bad comfort section is its own key's fault; no speed at all is the limit's need */
      if (strcmp(is.key, "comfort.speeds_kmh") != 0 || p->comfort.speed_count > 0)
        return eqt_cfg_fail_issue(rd, &is);
      return eqt_cfg_sec_fail(&con, "max_mount_stroke_mm", found,
                                 "a speed to compute the stroke at (comfort.speeds_kmh = [...], "
                                 "or excitation.speed_kmh), or no stroke limit");
    }
  }
  return 1;
}

eqtune_status eqtune_problem_optimizer_settings(const eqtune_problem *pb, eqtune_optimizer_settings *s,
                                               eqtune_error *err) {
  const eqtune_optimize_spec *o = &pb->optimize;
  *s = eqtune_optimizer_settings_default();
  if (!eqtune_objective_kind_from_name(o->objective, &s->objective.kind))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "%s: optimize.objective: found \"%s\", expected a name of the objective table",
                            pb->path, o->objective);
  s->objective.weights[0] = o->weights[0];
  s->objective.weights[1] = o->weights[1];
  /* the comfort objectives' track and speeds (the reader has checked they are there) */
  s->objective.track = pb->has_track ? &pb->track : NULL;
  s->objective.comfort = &pb->comfort;
  s->constraints.min_gap_m = o->min_gap_m;
  s->constraints.balance_tolerance_m = o->balance_tolerance_m;
  s->constraints.total_mass_kg = o->total_mass_kg;
  s->constraints.keep_out_count = o->keep_out_count;
  s->constraints.keep_out_m = (const double (*)[2])o->keep_out_m;
  s->constraints.max_static_deflection_mm = o->max_static_deflection_mm;
  s->constraints.max_mount_stroke_mm = o->max_mount_stroke_mm;
  s->constraints.min_bending_frequency_Hz = o->min_bending_frequency_Hz;
  /* the stroke under the problem's track at its comfort speeds: the objective's settings */
  s->constraints.stroke_settings.track = pb->has_track ? &pb->track : NULL;
  s->constraints.stroke_settings.comfort = &pb->comfort;
  s->constraints.stroke_settings.strokes = 1;
  /* a comfort objective's pass gives the stroke limit its strokes too */
  s->objective.strokes = !isnan(o->max_mount_stroke_mm);
  s->objective.robust = pb->robust ? &pb->robust_objective : NULL; /* optimize.robust */
  /* the service limits hold in every operating case (spec §5) */
  s->constraints.cases = pb->robust && pb->case_count > 1 ? &pb->robust_objective : NULL;
  snprintf(s->global_algorithm, sizeof s->global_algorithm, "%s", o->global_algorithm);
  snprintf(s->local_algorithm, sizeof s->local_algorithm, "%s", o->local_algorithm);
  s->max_evaluations = o->max_evaluations;
  s->max_time_s = o->max_time_s;
  s->seed = o->seed;
  return EQTUNE_OK;
}
