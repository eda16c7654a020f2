/* The design-target grammar (include/eqtune/optimizer.h, eqtune_target_resolve; the one parser
 * of optimize.variables, sweep axes and the scatter targets), tested directly:
 *
 *     TARGET = UNITS "." PARAM      PARAM one of position_m, mass_kg, frequency_Hz,
 *     UNITS  = "*" | NAME { "," NAME }            stiffness_N_m, damping_ratio
 *
 *   - every accepted form (one unit, a comma list in the order written, "*" over the units that
 *     have the parameter, blanks around every part, each parameter name) gives the parameter
 *     and the unit indices written out by hand below;
 *   - every refusal (no '.', two '.', an unknown or mistyped unit, an unknown field, an empty
 *     name, a unit named twice, a mount parameter of a rigid unit, "*" matching nothing, a
 *     vehicle without equipment) returns 0 with key "target", the target quoted (control
 *     characters escaped, a long one cut) and the exact "expected" text;
 *   - eqtune_design_create turns a refusal into "target \"...\": expected ...";
 *   - the scatter section adds body.mass_kg, body.bending_stiffness_Nm2 and body.damping.value and
 *     an optional "equipment." prefix (src/config/robust_section.c): a problem file with each
 *     form loads into the keys, fields and draws written out here, and each refusal names the
 *     file, the line, the key and what is expected.
 */
#define _POSIX_C_SOURCE 200809L /* mkstemp, fdopen */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "eqtune/config.h"
#include "eqtune/optimizer.h"
#include "eqtune/robust.h"
#include "test_util.h"

#define PARAMS "position_m, mass_kg, frequency_Hz, stiffness_N_m, damping_ratio"

/* eq1 elastic (by frequency), eq2 rigid, eq3 elastic (by stiffness), pump elastic */
static eqtune_vehicle four_units(eqtune_equipment eq[4]) {
  static const char *const names[4] = {"eq1", "eq2", "eq3", "pump"};
  eqtune_vehicle v = eqtune_vehicle_default();
  for (int i = 0; i < 4; i++) {
    eq[i] = eqtune_equipment_default();
    snprintf(eq[i].name, sizeof eq[i].name, "%s", names[i]);
    eq[i].mass_kg = 1000.0 * (i + 1);
    eq[i].position_m = 5.0 + 4.0 * i;
    eq[i].mount = i == 1 ? EQTUNE_MOUNT_RIGID : EQTUNE_MOUNT_ELASTIC;
    eq[i].frequency_Hz = 8.0;
    eq[i].damping_ratio = 0.06;
  }
  eq[2].spring = EQTUNE_SPRING_BY_STIFFNESS;
  eq[2].stiffness_N_m = 3.0e6;
  v.equipment = eq;
  v.equipment_count = 4;
  return v;
}

/* An accepted target: its parameter and its units, in order. */
static void accepts(const eqtune_vehicle *v, const char *target, eqtune_param want_param,
                    size_t want_count, const size_t *want_units) {
  eqtune_param param = EQTUNE_PARAM_COUNT;
  size_t units[8] = {99, 99, 99, 99, 99, 99, 99, 99}, n = 99;
  eqtune_issue is;
  memset(&is, 0, sizeof is);
  char what[400];
  const int ok = eqtune_target_resolve(v, target, &param, units, &n, &is);
  snprintf(what, sizeof what, "\"%s\" is accepted (%s)", target, ok ? "" : is.expected);
  TEST_COND(what, ok);
  if (!ok) return;
  snprintf(what, sizeof what, "\"%s\": parameter %s", target, eqtune_param_name(want_param));
  TEST_COND(what, param == want_param);
  int same = n == want_count;
  for (size_t k = 0; same && k < n; k++) same = units[k] == want_units[k];
  snprintf(what, sizeof what, "\"%s\": %zu units as written (got %zu)", target, want_count, n);
  TEST_COND(what, same);
}

/* A refused target: 0, key "target", found and expected exactly as given. */
static void refuses(const eqtune_vehicle *v, const char *target, const char *want_found,
                    const char *want_expected) {
  eqtune_param param = EQTUNE_PARAM_COUNT;
  size_t units[8], n = 0;
  eqtune_issue is;
  memset(&is, 0, sizeof is);
  char what[400];
  const int ok = eqtune_target_resolve(v, target, &param, units, &n, &is);
  snprintf(what, sizeof what, "\"%s\" is refused", want_found);
  TEST_COND(what, !ok);
  if (ok) return;
  snprintf(what, sizeof what, "%s: key \"target\" (got \"%s\")", want_found, is.key);
  TEST_COND(what, strcmp(is.key, "target") == 0);
  snprintf(what, sizeof what, "%s: found quoted (got %s)", want_found, is.found);
  TEST_COND(what, strcmp(is.found, want_found) == 0);
  snprintf(what, sizeof what, "%s: expected \"%s\" (got \"%s\")", want_found, want_expected,
           is.expected);
  TEST_COND(what, strcmp(is.expected, want_expected) == 0);
  /* the same refusal without an issue to fill */
  snprintf(what, sizeof what, "%s: refused with a NULL issue too", want_found);
  TEST_COND(what, !eqtune_target_resolve(v, target, &param, units, &n, NULL));
}

static void test_accepted(void) {
  eqtune_equipment eq[4];
  const eqtune_vehicle v = four_units(eq);
  static const size_t u0[] = {0}, u1[] = {1}, u3[] = {3}, all[] = {0, 1, 2, 3},
                      elastic[] = {0, 2, 3}, u20[] = {2, 0}, u02[] = {0, 2}, u310[] = {3, 1, 0};
  accepts(&v, "eq1.position_m", EQTUNE_PARAM_POSITION, 1, u0);
  accepts(&v, "eq2.mass_kg", EQTUNE_PARAM_MASS, 1, u1);
  accepts(&v, "pump.frequency_Hz", EQTUNE_PARAM_FREQUENCY, 1, u3);
  accepts(&v, "pump.damping_ratio", EQTUNE_PARAM_DAMPING, 1, u3);
  accepts(&v, "pump.stiffness_N_m", EQTUNE_PARAM_STIFFNESS, 1, u3);
  /* "*": position and mass of every unit, the mount's parameters of the elastic ones */
  accepts(&v, "*.position_m", EQTUNE_PARAM_POSITION, 4, all);
  accepts(&v, "*.mass_kg", EQTUNE_PARAM_MASS, 4, all);
  accepts(&v, "*.frequency_Hz", EQTUNE_PARAM_FREQUENCY, 3, elastic);
  accepts(&v, "*.stiffness_N_m", EQTUNE_PARAM_STIFFNESS, 3, elastic);
  accepts(&v, "*.damping_ratio", EQTUNE_PARAM_DAMPING, 3, elastic);
  /* comma lists, in the order written */
  accepts(&v, "eq3,eq1.mass_kg", EQTUNE_PARAM_MASS, 2, u20);
  accepts(&v, "pump,eq2,eq1.position_m", EQTUNE_PARAM_POSITION, 3, u310);
  accepts(&v, "eq1,eq3.frequency_Hz", EQTUNE_PARAM_FREQUENCY, 2, u02);
  /* blanks (spaces, tabs) around every name, "*" and the parameter */
  accepts(&v, "eq1, eq3.frequency_Hz", EQTUNE_PARAM_FREQUENCY, 2, u02);
  accepts(&v, " eq1 ,\teq3 . frequency_Hz ", EQTUNE_PARAM_FREQUENCY, 2, u02);
  accepts(&v, " * .frequency_Hz", EQTUNE_PARAM_FREQUENCY, 3, elastic);
  accepts(&v, "\t*\t.\tposition_m\t", EQTUNE_PARAM_POSITION, 4, all);
  /* the names of the parameters, both ways */
  static const char *const names[EQTUNE_PARAM_COUNT] = {"position_m", "mass_kg", "frequency_Hz",
                                                        "damping_ratio", "stiffness_N_m"};
  for (int p = 0; p < EQTUNE_PARAM_COUNT; p++) {
    char what[96];
    snprintf(what, sizeof what, "eqtune_param_name(%d) is %s", p, names[p]);
    TEST_COND(what, eqtune_param_name((eqtune_param)p) &&
                        strcmp(eqtune_param_name((eqtune_param)p), names[p]) == 0);
  }
  TEST_COND("eqtune_param_name(EQTUNE_PARAM_COUNT) is NULL",
            eqtune_param_name(EQTUNE_PARAM_COUNT) == NULL);
}

static void test_refused(void) {
  eqtune_equipment eq[4];
  eqtune_vehicle v = four_units(eq);
  const char *grammar = "NAME.param, *.param or NAME1,NAME2.param with param one of " PARAMS;
  const char *param = "a parameter after the '.' that is one of " PARAMS;
  const char *any_unit = "equipment names from eq1, eq2, eq3, pump (or *) before the '.'";
  const char *elastic_unit = "equipment names from eq1, eq3, pump (or *) before the '.'";
  const char *commas = "unit names separated by commas before the '.'";
  /* the shape */
  refuses(&v, "eq1", "\"eq1\"", grammar);
  refuses(&v, "", "\"\"", grammar);
  refuses(&v, "eq1.position_m.x", "\"eq1.position_m.x\"", grammar);
  refuses(&v, "equipment.eq1.mass_kg", "\"equipment.eq1.mass_kg\"", grammar);
  /* the parameter: unknown units and fields, case and spelling exactly */
  refuses(&v, "eq1.position_mm", "\"eq1.position_mm\"", param);
  refuses(&v, "eq1.position", "\"eq1.position\"", param);
  refuses(&v, "eq1.mass_g", "\"eq1.mass_g\"", param);
  refuses(&v, "eq1.frequency_hz", "\"eq1.frequency_hz\"", param);
  refuses(&v, "eq1.height_m", "\"eq1.height_m\"", param);
  refuses(&v, "eq1.", "\"eq1.\"", param);
  refuses(&v, "eq1.mass _kg", "\"eq1.mass _kg\"", param);
  /* the units */
  refuses(&v, "eq9.mass_kg", "\"eq9.mass_kg\"", any_unit);
  refuses(&v, "EQ1.mass_kg", "\"EQ1.mass_kg\"", any_unit);
  refuses(&v, "body.mass_kg", "\"body.mass_kg\"", any_unit); /* body targets are scatter's only */
  refuses(&v, "eq9.frequency_Hz", "\"eq9.frequency_Hz\"", elastic_unit);
  refuses(&v, "eq1,eq9.position_m", "\"eq1,eq9.position_m\"", any_unit);
  refuses(&v, "**.position_m", "\"**.position_m\"", any_unit);
  refuses(&v, "eq1,*.position_m", "\"eq1,*.position_m\"", any_unit);
  refuses(&v, ".mass_kg", "\".mass_kg\"", commas);
  refuses(&v, " .mass_kg", "\" .mass_kg\"", commas);
  refuses(&v, "eq1,,eq3.mass_kg", "\"eq1,,eq3.mass_kg\"", commas);
  refuses(&v, ",eq1.mass_kg", "\",eq1.mass_kg\"", commas);
  refuses(&v, "eq1,.mass_kg", "\"eq1,.mass_kg\"", commas);
  refuses(&v, "eq1,eq1.mass_kg", "\"eq1,eq1.mass_kg\"", "each unit named once (eq1 is repeated)");
  refuses(&v, "eq3, pump ,eq3.position_m", "\"eq3, pump ,eq3.position_m\"",
          "each unit named once (eq3 is repeated)");
  refuses(&v, "eq2.frequency_Hz", "\"eq2.frequency_Hz\"",
          "elastic units for frequency_Hz (eq2 is rigid; the elastic ones are eq1, eq3, pump)");
  refuses(&v, "eq1,eq2.damping_ratio", "\"eq1,eq2.damping_ratio\"",
          "elastic units for damping_ratio (eq2 is rigid; the elastic ones are eq1, eq3, pump)");
  refuses(&v, "eq2.stiffness_N_m", "\"eq2.stiffness_N_m\"",
          "elastic units for stiffness_N_m (eq2 is rigid; the elastic ones are eq1, eq3, pump)");
  /* a target is echoed in messages: control characters escaped, quotes and backslashes too,
   * and a long target cut */
  refuses(&v, "eq\x01.mass_kg", "\"eq\\x01.mass_kg\"", any_unit);
  refuses(&v, "e\"q\\1.mass_kg", "\"e\\\"q\\\\1.mass_kg\"", any_unit);
  char longname[300], want[96];
  memset(longname, 'x', 200);
  memcpy(longname + 200, ".mass_kg", 9);
  /* '"', as many x as fit before the 6 bytes kept for an escape, "...", '"' */
  want[0] = '"';
  memset(want + 1, 'x', 89);
  memcpy(want + 90, "...\"", 5);
  refuses(&v, longname, want, any_unit);
  /* "*" with nothing to match, a vehicle without equipment */
  for (int i = 0; i < 4; i++) eq[i].mount = EQTUNE_MOUNT_RIGID;
  refuses(&v, "*.frequency_Hz", "\"*.frequency_Hz\"",
          "a target that matches at least one elastic unit (the problem has none)");
  refuses(&v, "eq1.frequency_Hz", "\"eq1.frequency_Hz\"",
          "elastic units for frequency_Hz (eq1 is rigid; the elastic ones are none)");
  v.equipment_count = 0;
  refuses(&v, "*.position_m", "\"*.position_m\"",
          "a target that names equipment (the problem has none)");
  refuses(&v, "eq1.mass_kg", "\"eq1.mass_kg\"", "a target that names equipment (the problem has none)");
}

/* eqtune_design_create: the variables' units, and a refusal as one message naming the target */
static void test_design(void) {
  eqtune_equipment eq[4];
  const eqtune_vehicle v = four_units(eq);
  eqtune_variable_spec specs[2] = {{"eq3, eq1.mass_kg", 500.0, 1500.0}, {"*.frequency_Hz", 6.0, 12.0}};
  eqtune_design *d = NULL;
  eqtune_error err;
  eqtune_error_clear(&err);
  TEST_COND("design of two targets created",
            eqtune_design_create(&v, 2, specs, &d, &err) == EQTUNE_OK && d);
  if (d) {
    size_t n0 = 0, n1 = 0;
    const size_t *a = eqtune_design_units(d, 0, &n0), *b = eqtune_design_units(d, 1, &n1);
    TEST_COND("design: 2 variables", eqtune_design_dimension(d) == 2);
    TEST_COND("design: variable 0 sets eq3 then eq1", n0 == 2 && a[0] == 2 && a[1] == 0);
    TEST_COND("design: variable 1 sets eq1, eq3, pump", n1 == 3 && b[0] == 0 && b[1] == 2 && b[2] == 3);
    TEST_COND("design: parameters mass_kg, frequency_Hz",
              eqtune_design_param(d, 0) == EQTUNE_PARAM_MASS &&
                  eqtune_design_param(d, 1) == EQTUNE_PARAM_FREQUENCY);
    TEST_COND("design: the target kept as written",
              strcmp(eqtune_design_variable(d, 0)->target, "eq3, eq1.mass_kg") == 0);
    eqtune_design_destroy(d);
  }
  d = NULL;
  snprintf(specs[1].target, sizeof specs[1].target, "eq2.frequency_Hz");
  const eqtune_status st = eqtune_design_create(&v, 2, specs, &d, &err);
  TEST_COND("design: a rigid unit's frequency refused (EINVAL, nothing returned)",
            st == EQTUNE_EINVAL && d == NULL);
  TEST_COND("design: the message names the target and what is expected",
            strcmp(err.msg, "target \"eq2.frequency_Hz\": expected elastic units for frequency_Hz "
                            "(eq2 is rigid; the elastic ones are eq1, eq3, pump)") == 0);
  if (d) eqtune_design_destroy(d);
}

/* ---- the scatter targets, through a problem file ---- */

static const char VEHICLE[] =
    "body = { length_m = 25.0; mass_kg = 30000.0; bending_stiffness_Nm2 = 3.96e9;\n"
    "         damping = { model = \"loss_factor\"; value = 0.015; }; };\n"
    "bogies = { positions_m = [21.5, 3.5]; mass_kg = 2200.0; wheelset_half_spacing_m = 1.25;\n"
    "  primary = { stiffness_N_m = 2.0e6; damping_Ns_m = 2.0e4; };\n"
    "  secondary = { stiffness_N_m = 2.6e5; damping_Ns_m = 2.0e4; }; };\n"
    "equipment = (\n"
    "  { name = \"eq1\"; mass_kg = 1000.0; position_m = 15.0; mount = \"elastic\";\n"
    "    frequency_Hz = 8.0; damping_ratio = 0.06; },\n"
    "  { name = \"eq2\"; mass_kg = 5000.0; position_m = 12.5; mount = \"rigid\"; },\n"
    "  { name = \"eq3\"; mass_kg = 1000.0; position_m = 10.0; mount = \"elastic\";\n"
    "    stiffness_N_m = 3.0e6; damping_ratio = 0.06; }\n"
    ");\n"
    "excitation = { coherent = true; };\n"
    "analysis = { band_Hz = [3.0, 25.0]; step_Hz = 0.5; response_step_m = 1.0; };\n";

/* Writes VEHICLE and a scatter section with `parameters` (its line 16 on) to a temporary file
 * and loads it. */
static eqtune_status load_scatter(const char *parameters, char *path, size_t size,
                                  eqtune_problem **p, eqtune_error *err) {
  const char *tmp = getenv("TMPDIR");
  snprintf(path, size, "%s/eqtune-targets-XXXXXX", tmp && *tmp ? tmp : "/tmp");
  const int fd = mkstemp(path);
  FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
  *p = NULL;
  eqtune_error_clear(err);
  if (!f) return EQTUNE_EIO;
  fprintf(f, "%sscatter = { samples = 4; parameters = (\n%s\n); };\n", VEHICLE, parameters);
  fclose(f);
  const eqtune_status st = eqtune_problem_load(path, 0, NULL, p, err);
  unlink(path);
  return st;
}

typedef struct {
  const char *key;
  eqtune_vehicle_field field;
  size_t draw;
} scatter_key;

static void scatter_accepts(const char *parameters, size_t n, const scatter_key *want) {
  char path[256], what[1024];
  eqtune_problem *p;
  eqtune_error err;
  const eqtune_status st = load_scatter(parameters, path, sizeof path, &p, &err);
  snprintf(what, sizeof what, "scatter %s loads (%s)", parameters, err.msg);
  TEST_COND(what, st == EQTUNE_OK && p);
  if (!p) return;
  const eqtune_scatter_spec *s = &p->scatter;
  snprintf(what, sizeof what, "scatter %s: %zu values (got %zu)", parameters, n, s->param_count);
  TEST_COND(what, s->param_count == n);
  for (size_t k = 0; k < n && k < s->param_count; k++) {
    snprintf(what, sizeof what, "scatter %s: value %zu is %s, field %d, draw %zu (got %s, %d, %zu)",
             parameters, k, want[k].key, (int)want[k].field, want[k].draw, s->params[k].key,
             (int)s->params[k].field, s->params[k].draw);
    TEST_COND(what, strcmp(s->params[k].key, want[k].key) == 0 &&
                        s->params[k].field == want[k].field && s->params[k].draw == want[k].draw);
  }
  eqtune_problem_destroy(p);
}

static void scatter_refuses(const char *parameters, int index, const char *want_msg_tail) {
  char path[256], what[1400], want[600];
  eqtune_problem *p;
  eqtune_error err;
  const eqtune_status st = load_scatter(parameters, path, sizeof path, &p, &err);
  snprintf(what, sizeof what, "scatter %s is refused (EINVAL, nothing returned)", parameters);
  TEST_COND(what, st == EQTUNE_EINVAL && p == NULL);
  /* FILE:LINE: KEY: found WHAT, expected WHAT; the parameters begin on line 16 */
  snprintf(want, sizeof want, "%s:16: scatter.parameters.[%d].target: %s", path, index,
           want_msg_tail);
  snprintf(what, sizeof what, "scatter %s: message\n    %s\n  expected\n    %s", parameters, err.msg,
           want);
  TEST_COND(what, strcmp(err.msg, want) == 0);
  if (p) eqtune_problem_destroy(p);
}

#define SCATTER(target, extra) \
  "{ target = \"" target "\"; distribution = \"normal\"; relative = 0.05;" extra " }"

static void test_scatter(void) {
  const scatter_key body[] = {{"body.mass_kg", EQTUNE_FIELD_BODY_MASS, 0},
                              {"body.bending_stiffness_Nm2", EQTUNE_FIELD_BODY_BENDING, 1},
                              {"body.damping.value", EQTUNE_FIELD_BODY_DAMPING, 2}};
  scatter_accepts(SCATTER("body.mass_kg", "") "," SCATTER("body.bending_stiffness_Nm2", "") ","
                  SCATTER("body.damping.value", ""), 3, body);
  const scatter_key eq1f[] = {{"equipment.eq1.frequency_Hz", EQTUNE_FIELD_UNIT_FREQUENCY, 0}};
  scatter_accepts(SCATTER("eq1.frequency_Hz", ""), 1, eq1f);
  scatter_accepts(SCATTER("equipment.eq1.frequency_Hz", ""), 1, eq1f);
  /* "*" over the elastic units, each scattering the number it states; one draw per unit, or
   * one shared draw */
  const scatter_key mounts[] = {{"equipment.eq1.damping_ratio", EQTUNE_FIELD_UNIT_DAMPING, 0},
                                {"equipment.eq3.damping_ratio", EQTUNE_FIELD_UNIT_DAMPING, 1}};
  scatter_accepts(SCATTER("*.damping_ratio", ""), 2, mounts);
  const scatter_key shared[] = {{"equipment.eq1.damping_ratio", EQTUNE_FIELD_UNIT_DAMPING, 0},
                                {"equipment.eq3.damping_ratio", EQTUNE_FIELD_UNIT_DAMPING, 0}};
  scatter_accepts(SCATTER("*.damping_ratio", " shared = true;"), 2, shared);
  const scatter_key masses[] = {{"equipment.eq3.mass_kg", EQTUNE_FIELD_UNIT_MASS, 0},
                                {"equipment.eq2.mass_kg", EQTUNE_FIELD_UNIT_MASS, 1},
                                {"equipment.eq3.stiffness_N_m", EQTUNE_FIELD_UNIT_STIFFNESS, 2},
                                {"equipment.eq2.position_m", EQTUNE_FIELD_UNIT_POSITION, 3}};
  scatter_accepts(SCATTER("eq3, eq2.mass_kg", "") "," SCATTER("equipment.eq3.stiffness_N_m", "") ","
                  SCATTER("eq2.position_m", ""), 4, masses);

  const char *also = "; or body.mass_kg, body.bending_stiffness_Nm2, body.damping.value";
  char tail[400];
  snprintf(tail, sizeof tail,
           "found \"body.length_m\", expected a parameter after the '.' that is one of " PARAMS
           "%s", also);
  scatter_refuses(SCATTER("body.length_m", ""), 0, tail); /* not a scattered body value */
  snprintf(tail, sizeof tail,
           "found \"bogie.mass_kg\", expected equipment names from eq1, eq2, eq3 (or *) before "
           "the '.'%s", also);
  scatter_refuses(SCATTER("bogie.mass_kg", ""), 0, tail);
  snprintf(tail, sizeof tail,
           "found \"eq1.frequency_hz\", expected a parameter after the '.' that is one of " PARAMS
           "%s", also);
  scatter_refuses(SCATTER("eq1.frequency_hz", ""), 0, tail);
  snprintf(tail, sizeof tail,
           "found \"eq2.frequency_Hz\", expected elastic units for frequency_Hz (eq2 is rigid; the "
           "elastic ones are eq1, eq3)%s", also);
  scatter_refuses(SCATTER("eq2.frequency_Hz", ""), 0, tail);
  /* one value, one parameter: "eq1.mass_kg" and "*.mass_kg" both scatter eq1's mass */
  scatter_refuses(SCATTER("eq1.mass_kg", "") "," SCATTER("*.mass_kg", ""), 1,
                  "found equipment.eq1.mass_kg a second time, expected each value scattered by one "
                  "parameter only");
  scatter_refuses(SCATTER("body.mass_kg", "") "," SCATTER("body.mass_kg", ""), 1,
                  "found body.mass_kg a second time, expected each value scattered by one "
                  "parameter only");
  /* a factor on the number a unit does not state would change the stated one by another law */
  scatter_refuses(SCATTER("*.frequency_Hz", ""), 0,
                  "found \"*.frequency_Hz\" (eq3 states its mount's spring by stiffness_N_m), "
                  "expected a target on the number each unit states (frequency_Hz or "
                  "stiffness_N_m, damping_ratio)");
}

int main(void) {
  test_accepted();
  test_refused();
  test_design();
  test_scatter();
  return test_report();
}
