/* Problem files (src/config): a full file arrives field by field, defaults apply, integers stand
 * for reals, every bad file in data/bad is refused with FILE:LINE: KEY and what was expected,
 * libconfig's own test inputs are refused, and --set overrides do what docs/problem-format.md
 * says.
 */
#define _POSIX_C_SOURCE 200809L /* opendir: the bad-file table must cover the whole directory */

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/config.h"
#include "test_util.h"

#define DATA EQTUNE_TEST_DATA_DIR

static eqtune_status load(const char *path, size_t n, const char *const *ov, eqtune_problem **p,
                          eqtune_error *err) {
  *p = NULL;
  eqtune_error_clear(err);
  return eqtune_problem_load(path, n, ov, p, err);
}

static const eqtune_equipment *unit(const eqtune_problem *p, const char *name) {
  for (size_t i = 0; i < p->vehicle.equipment_count; i++)
    if (strcmp(p->vehicle.equipment[i].name, name) == 0) return &p->vehicle.equipment[i];
  return NULL;
}

/* Exact comparisons: every value below is written in the file and must arrive unchanged. */
#define EQ(got, want) CHECK_CLOSE((got), (want), 0.0, 0.0, "%s", #got)

static void test_full(void) {
  eqtune_problem *p;
  eqtune_error err;
  eqtune_status st = load(DATA "/good/full.cfg", 0, NULL, &p, &err);
  TEST_COND("full.cfg loads", st == EQTUNE_OK && p);
  if (!p) {
    printf("  %s\n", err.msg);
    return;
  }
  const eqtune_vehicle *v = &p->vehicle;
  TEST_COND("path is kept as given", strcmp(p->path, DATA "/good/full.cfg") == 0);
  EQ(v->body.length_m, 24.5);
  EQ(v->body.mass_kg, 31000.0);
  EQ(v->body.bending_stiffness_Nm2, 4.1e9);
  TEST_COND("damping model modal_ratio", v->body.damping_model == EQTUNE_DAMPING_MODAL_RATIO);
  EQ(v->body.damping_value, 0.02);
  EQ(v->body.damping_reference_Hz, 9.5);
  EQ(v->bogies.positions_m[0], 21.0);
  EQ(v->bogies.positions_m[1], 3.5);
  EQ(v->bogies.mass_kg, 2300.0);
  EQ(v->bogies.wheelset_half_spacing_m, 1.3);
  EQ(v->bogies.primary.stiffness_N_m, 2.1e6);
  EQ(v->bogies.primary.damping_Ns_m, 2.2e4);
  EQ(v->bogies.secondary.stiffness_N_m, 2.7e5);
  EQ(v->bogies.secondary.damping_Ns_m, 1.9e4);
  TEST_COND("three units in file order", v->equipment_count == 3 &&
                                             strcmp(v->equipment[0].name, "eq1") == 0 &&
                                             strcmp(v->equipment[1].name, "eq2") == 0 &&
                                             strcmp(v->equipment[2].name, "eq_3-b") == 0);
  if (v->equipment_count == 3) {
    const eqtune_equipment *e = v->equipment;
    EQ(e[0].mass_kg, 1000.0);
    EQ(e[0].position_m, 15.0);
    EQ(e[0].length_m, 2.0);
    TEST_COND("eq1 elastic", e[0].mount == EQTUNE_MOUNT_ELASTIC);
    EQ(e[0].frequency_Hz, 8.0);
    EQ(e[0].damping_ratio, 0.05);
    EQ(e[1].mass_kg, 5000.0);
    EQ(e[1].position_m, 12.5);
    EQ(e[1].length_m, 3.0);
    TEST_COND("eq2 rigid", e[1].mount == EQTUNE_MOUNT_RIGID);
    EQ(e[2].length_m, 0.0);       /* default */
    EQ(e[2].damping_ratio, 0.06); /* default: the paper's value */
    EQ(e[2].frequency_Hz, 10.5);
  }
  TEST_COND("speed given: not coherent", !v->excitation.coherent);
  EQ(v->excitation.speed_kmh, 250.0);
  const eqtune_analysis *a = &p->analysis;
  EQ(a->band_Hz[0], 2.5);
  EQ(a->band_Hz[1], 30.0);
  EQ(a->step_Hz, 0.02);
  EQ(a->response_step_m, 0.25);
  TEST_COND("quantity acceleration", a->quantity == EQTUNE_QUANTITY_ACCELERATION);
  EQ(a->min_prominence, 0.05);
  const eqtune_optimize_spec *o = &p->optimize;
  TEST_COND("optimize present", o->present == 1);
  TEST_COND("objective weighted", strcmp(o->objective, "weighted") == 0);
  EQ(o->weights[0], 0.7);
  EQ(o->weights[1], 0.3);
  TEST_COND("four variables", o->variable_count == 4);
  if (o->variable_count == 4) {
    TEST_COND("targets kept exactly as written",
              strcmp(o->variables[0].target, "eq1.position_m") == 0 &&
                  strcmp(o->variables[1].target, "*.frequency_Hz") == 0 &&
                  strcmp(o->variables[2].target, "eq1, eq_3-b.damping_ratio") == 0 &&
                  strcmp(o->variables[3].target, "eq2.mass_kg") == 0);
    EQ(o->variables[0].min, 13.5);
    EQ(o->variables[0].max, 20.5);
    EQ(o->variables[3].min, 4000.0);
    EQ(o->variables[3].max, 6000.0);
  }
  EQ(o->min_gap_m, 0.5);
  EQ(o->balance_tolerance_m, 0.3);
  EQ(o->total_mass_kg, 7200.0);
  TEST_COND("two keep-out intervals", o->keep_out_count == 2);
  if (o->keep_out_count == 2) {
    EQ(o->keep_out_m[0][0], 1.9);
    EQ(o->keep_out_m[0][1], 5.1);
    EQ(o->keep_out_m[1][0], 19.9);
    EQ(o->keep_out_m[1][1], 23.1);
  }
  TEST_COND("algorithms", strcmp(o->global_algorithm, "GN_DIRECT") == 0 &&
                              strcmp(o->local_algorithm, "LN_BOBYQA") == 0);
  TEST_COND("max_evaluations 5000", o->max_evaluations == 5000);
  EQ(o->max_time_s, 60.0);
  TEST_COND("seed 42", o->seed == 42);
  TEST_COND("pareto points 21", o->pareto_points == 21);
  eqtune_problem_destroy(p);
}

static void test_defaults(void) {
  eqtune_problem *p;
  eqtune_error err;
  TEST_COND("minimal.cfg loads", load(DATA "/good/minimal.cfg", 0, NULL, &p, &err) == EQTUNE_OK);
  if (!p) {
    printf("  %s\n", err.msg);
    return;
  }
  const eqtune_analysis d = eqtune_analysis_default();
  TEST_COND("analysis default is band 3-25 Hz, 0.01 Hz, 0.1 m, displacement, 0",
            d.band_Hz[0] == 3.0 && d.band_Hz[1] == 25.0 && d.step_Hz == 0.01 &&
                d.response_step_m == 0.1 && d.quantity == EQTUNE_QUANTITY_DISPLACEMENT &&
                d.min_prominence == 0.0);
  const eqtune_analysis *a = &p->analysis;
  TEST_COND("analysis defaults applied",
            a->band_Hz[0] == d.band_Hz[0] && a->band_Hz[1] == d.band_Hz[1] &&
                a->step_Hz == d.step_Hz && a->response_step_m == d.response_step_m &&
                a->quantity == d.quantity && a->min_prominence == d.min_prominence);
  TEST_COND("no equipment", p->vehicle.equipment_count == 0 && !p->vehicle.equipment);
  TEST_COND("excitation defaults to coherent", p->vehicle.excitation.coherent);
  TEST_COND("kelvin_voigt read", p->vehicle.body.damping_model == EQTUNE_DAMPING_KELVIN_VOIGT &&
                                     p->vehicle.body.damping_value == 1.5e5);
  const eqtune_optimize_spec *o = &p->optimize;
  TEST_COND("no optimize section", !o->present);
  TEST_COND("optimize defaults",
            strcmp(o->objective, "envelope_max") == 0 && o->weights[0] == 1.0 &&
                o->weights[1] == 1.0 && o->variable_count == 0 && o->keep_out_count == 0 &&
                strcmp(o->global_algorithm, "auto") == 0 &&
                strcmp(o->local_algorithm, "auto") == 0 && o->max_evaluations == 3000 &&
                o->max_time_s == 0.0 && o->seed == 1 && o->pareto_points == 15);
  TEST_COND("constraints not given are NAN",
            isnan(o->min_gap_m) && isnan(o->balance_tolerance_m) && isnan(o->total_mass_kg));
  eqtune_problem_destroy(p);

  /* A rigid unit's defaults: length 0, damping ratio 0.06. */
  const char *ov[] = {"equipment=({ name = \"u\"; mass_kg = 10; position_m = 1; })"};
  TEST_COND("unit with only the required keys",
            load(DATA "/good/minimal.cfg", 1, ov, &p, &err) == EQTUNE_OK);
  if (p) {
    const eqtune_equipment *e = unit(p, "u");
    TEST_COND("unit defaults: rigid, length 0, damping ratio 0.06",
              e && e->mount == EQTUNE_MOUNT_RIGID && e->length_m == 0.0 &&
                  e->damping_ratio == 0.06);
  } else {
    printf("  %s\n", err.msg);
  }
  eqtune_problem_destroy(p);
}

static void test_integers(void) {
  eqtune_problem *p;
  eqtune_error err;
  TEST_COND("integers.cfg loads", load(DATA "/good/integers.cfg", 0, NULL, &p, &err) == EQTUNE_OK);
  if (!p) {
    printf("  %s\n", err.msg);
    return;
  }
  const eqtune_vehicle *v = &p->vehicle;
  EQ(v->body.length_m, 25.0);
  EQ(v->body.mass_kg, 30000.0);
  EQ(v->body.bending_stiffness_Nm2, 5301000000.0); /* not wrapped to 32 bits */
  EQ(v->body.damping_value, 0.0);
  EQ(v->bogies.positions_m[0], 21.5); /* [21.5, 3]: mixed array */
  EQ(v->bogies.positions_m[1], 3.0);
  EQ(v->bogies.mass_kg, 2200.0);               /* 2200L */
  EQ(v->bogies.primary.damping_Ns_m, 20000.0); /* 0x4E20 */
  TEST_COND("equipment = [] is no equipment", v->equipment_count == 0);
  EQ(v->excitation.speed_kmh, 300.0);
  EQ(p->analysis.band_Hz[0], 3.0);
  EQ(p->analysis.step_Hz, 1.0);
  EQ(p->optimize.weights[0], 2.0);
  EQ(p->optimize.keep_out_m[0][0], 2.0);
  EQ(p->optimize.total_mass_kg, 9e9);
  TEST_COND("max_evaluations = 3e3 (an integral real)", p->optimize.max_evaluations == 3000);
  TEST_COND("pareto points = 10.0", p->optimize.pareto_points == 10);
  TEST_COND("seed = 7", p->optimize.seed == 7);
  eqtune_problem_destroy(p);

  TEST_COND("include.cfg (two levels of @include) loads",
            load(DATA "/good/include.cfg", 0, NULL, &p, &err) == EQTUNE_OK && p);
  if (p) {
    EQ(p->vehicle.body.bending_stiffness_Nm2, 3.96e9); /* integer rewrite in an included file */
    EQ(p->vehicle.bogies.positions_m[1], 3.0);
    TEST_COND("equipment from the top file", p->vehicle.equipment_count == 1);
  } else {
    printf("  %s\n", err.msg);
  }
  eqtune_problem_destroy(p);
}

typedef struct {
  const char *file;
  eqtune_status status;
  int line;             /* 0: no line (a missing top-level section) */
  const char *key;      /* what the message must name */
  const char *expected; /* a fragment of what the message says is expected */
  const char *at_file;  /* the file the line is in, when not `file` (an @include) */
} bad_case;

static const bad_case BAD[] = {
    {"negative-body-mass.cfg", EQTUNE_EINVAL, 4, "body.mass_kg", "> 0", NULL},
    {"zero-body-length.cfg", EQTUNE_EINVAL, 3, "body.length_m", "> 0", NULL},
    {"zero-bogie-mass.cfg", EQTUNE_EINVAL, 10, "bogies.mass_kg", "> 0", NULL},
    {"zero-primary-stiffness.cfg", EQTUNE_EINVAL, 12, "bogies.primary.stiffness_N_m", "> 0", NULL},
    {"negative-secondary-damping.cfg", EQTUNE_EINVAL, 13, "bogies.secondary.damping_Ns_m", ">= 0",
     NULL},
    {"bogie-off-body.cfg", EQTUNE_EINVAL, 9, "bogies.positions_m", "position on the body", NULL},
    {"wheelbase-longer-than-body.cfg", EQTUNE_EINVAL, 11, "bogies.wheelset_half_spacing_m",
     "at most half the body length, 12.5 (m)", NULL},
    {"equipment-off-body.cfg", EQTUNE_EINVAL, 18, "equipment.eq1.position_m",
     "position on the body", NULL},
    {"elastic-without-frequency.cfg", EQTUNE_EINVAL, 20, "equipment.eq1.frequency_Hz",
     "elastic mount", NULL},
    {"duplicate-equipment-name.cfg", EQTUNE_EINVAL, 23, "equipment.eq1.name", "no other unit",
     NULL},
    {"unknown-body-key.cfg", EQTUNE_EINVAL, 3, "body.lenght_m", "did you mean length_m?", NULL},
    {"unknown-top-key.cfg", EQTUNE_EINVAL, 1, "analysys", "did you mean analysis?", NULL},
    {"unknown-equipment-key.cfg", EQTUNE_EINVAL, 21, "equipment.eq1.frequency",
     "did you mean frequency_Hz?", NULL},
    {"unknown-damping-key.cfg", EQTUNE_EINVAL, 6, "body.damping.valeu", "did you mean value?",
     NULL},
    {"reversed-band.cfg", EQTUNE_EINVAL, 27, "analysis.band_Hz", "0 < lo < hi", NULL},
    {"response-step-too-long.cfg", EQTUNE_EINVAL, 29, "analysis.response_step_m",
     "at most the body length", NULL},
    /* the default response step refused because of the body length: the length is named */
    {"lengths-in-mm.cfg", EQTUNE_EINVAL, 4, "body.length_m", "mm as m?", NULL},
    {"step-wider-than-band.cfg", EQTUNE_EINVAL, 28, "analysis.step_Hz", "at most the band width",
     NULL},
    {"step-too-fine.cfg", EQTUNE_EINVAL, 28, "analysis.step_Hz", "at least", NULL},
    {"min-prominence-above-one.cfg", EQTUNE_EINVAL, 31, "analysis.min_prominence", "from 0 to 1",
     NULL},
    {"infinite-number.cfg", EQTUNE_EINVAL, 5, "body.bending_stiffness_Nm2", "finite number", NULL},
    {"string-for-number.cfg", EQTUNE_EINVAL, 3, "body.length_m", "a number (m)", NULL},
    {"bool-for-number.cfg", EQTUNE_EINVAL, 17, "equipment.eq1.mass_kg", "a number (kg)", NULL},
    {"integer-for-bool.cfg", EQTUNE_EINVAL, 25, "excitation.coherent", "true or false", NULL},
    {"scalar-for-group.cfg", EQTUNE_EINVAL, 12, "bogies.primary", "a group primary", NULL},
    {"group-for-scalar.cfg", EQTUNE_EINVAL, 10, "bogies.mass_kg", "a number (kg)", NULL},
    {"wrong-array-length.cfg", EQTUNE_EINVAL, 9, "bogies.positions_m", "exactly 2 numbers", NULL},
    {"string-for-array.cfg", EQTUNE_EINVAL, 27, "analysis.band_Hz", "exactly 2 numbers", NULL},
    {"string-in-array.cfg", EQTUNE_EINVAL, 27, "analysis.band_Hz.[0]", "a number", NULL},
    {"equipment-not-list.cfg", EQTUNE_EINVAL, 15, "equipment", "a list of units", NULL},
    {"equipment-unit-not-group.cfg", EQTUNE_EINVAL, 23, "equipment.[1]", "a group", NULL},
    {"unknown-damping-model.cfg", EQTUNE_EINVAL, 6, "body.damping.model", "\"kelvin_voigt\"", NULL},
    {"unknown-mount.cfg", EQTUNE_EINVAL, 20, "equipment.eq1.mount", "\"elastic\"", NULL},
    {"unknown-quantity.cfg", EQTUNE_EINVAL, 30, "analysis.quantity", "\"acceleration\"", NULL},
    {"unknown-scan.cfg", EQTUNE_EINVAL, 31, "analysis.scan", "\"adaptive\", \"grid\"", NULL},
    {"unknown-peak-pair.cfg", EQTUNE_EINVAL, 31, "analysis.peak_pair", "\"prominence\", \"bending_split\"", NULL},
    {"unknown-objective.cfg", EQTUNE_EINVAL, 34, "optimize.objective", "\"weighted\"", NULL},
    {"missing-body.cfg", EQTUNE_EINVAL, 0, "body", "a group body", NULL},
    {"missing-bogies.cfg", EQTUNE_EINVAL, 0, "bogies", "a group bogies", NULL},
    {"missing-wheelset-spacing.cfg", EQTUNE_EINVAL, 8, "bogies.wheelset_half_spacing_m",
     "a number (m)", NULL},
    {"missing-damping.cfg", EQTUNE_EINVAL, 2, "body.damping",
     "model = \"loss_factor\"; value = 0.015;", NULL},
    {"missing-equipment-mass.cfg", EQTUNE_EINVAL, 16, "equipment.eq1.mass_kg", "a number (kg)",
     NULL},
    {"modal-ratio-without-reference.cfg", EQTUNE_EINVAL, 6, "body.damping.reference_Hz",
     "modal_ratio", NULL},
    {"coherent-false-without-speed.cfg", EQTUNE_EINVAL, 25, "excitation.speed_kmh",
     "coherent = false", NULL},
    {"coherent-and-speed.cfg", EQTUNE_EINVAL, 25, "excitation.speed_kmh", "not both", NULL},
    {"negative-speed.cfg", EQTUNE_EINVAL, 25, "excitation.speed_kmh", "> 0", NULL},
    {"frequency-without-mount.cfg", EQTUNE_EINVAL, 21, "equipment.eq1.mount", "stated", NULL},
    {"negative-damping-ratio.cfg", EQTUNE_EINVAL, 22, "equipment.eq1.damping_ratio", ">= 0", NULL},
    {"frequency-and-stiffness.cfg", EQTUNE_EINVAL, 22, "equipment.eq1.stiffness_N_m",
     "either frequency_Hz or stiffness_N_m, not both", NULL},
    {"ratio-and-damping-coefficient.cfg", EQTUNE_EINVAL, 23, "equipment.eq1.damping_ratio",
     "either damping_ratio or damping_Ns_m, not both", NULL},
    {"zero-stiffness.cfg", EQTUNE_EINVAL, 21, "equipment.eq1.stiffness_N_m", "> 0 (N/m)", NULL},
    {"negative-damping-coefficient.cfg", EQTUNE_EINVAL, 22, "equipment.eq1.damping_Ns_m",
     ">= 0 (N*s/m)", NULL},
    {"stiffness-without-mount.cfg", EQTUNE_EINVAL, 21, "equipment.eq1.mount",
     "since stiffness_N_m is given", NULL},
    {"conflicting-spring-variables.cfg", EQTUNE_EINVAL, 39, "optimize.variables.[2].target",
     "one spring", NULL},
    {"name-too-long.cfg", EQTUNE_EINVAL, 16, "equipment.[0].name", "1 to 63", NULL},
    {"empty-name.cfg", EQTUNE_EINVAL, 16, "equipment.[0].name", "1 to 63", NULL},
    {"name-with-dot.cfg", EQTUNE_EINVAL, 16, "equipment.[0].name", "letters, digits", NULL},
    {"unknown-target.cfg", EQTUNE_EINVAL, 37, "optimize.variables.[0].target", "eq1, eq2", NULL},
    {"unknown-target-param.cfg", EQTUNE_EINVAL, 37, "optimize.variables.[0].target",
     "position_m, mass_kg", NULL},
    {"frequency-target-rigid.cfg", EQTUNE_EINVAL, 37, "optimize.variables.[0].target",
     "eq2 is rigid", NULL},
    {"conflicting-variables.cfg", EQTUNE_EINVAL, 38, "optimize.variables.[1].target", "already set",
     NULL},
    {"variable-min-above-max.cfg", EQTUNE_EINVAL, 37, "optimize.variables.[0].max",
     "greater than min", NULL},
    {"variable-bound-off-body.cfg", EQTUNE_EINVAL, 37, "optimize.variables.[0].max",
     "position on the body", NULL},
    {"variable-without-max.cfg", EQTUNE_EINVAL, 37, "optimize.variables.[0].max", "a number", NULL},
    {"keep-out-reversed.cfg", EQTUNE_EINVAL, 43, "optimize.constraints.keep_out_m.[0]", "lo < hi",
     NULL},
    {"keep-out-flat-array.cfg", EQTUNE_EINVAL, 43, "optimize.constraints.keep_out_m",
     "a list of [lo, hi]", NULL},
    {"negative-weight.cfg", EQTUNE_EINVAL, 35, "optimize.weights", ">= 0", NULL},
    {"negative-min-gap.cfg", EQTUNE_EINVAL, 41, "optimize.constraints.min_gap_m", ">= 0", NULL},
    {"keep-out-around-bogies-negative.cfg", EQTUNE_EINVAL, 43,
     "optimize.constraints.keep_out_around_bogies_m", "a number > 0", NULL},
    {"zero-total-mass.cfg", EQTUNE_EINVAL, 44, "optimize.constraints.total_mass_kg", "> 0", NULL},
    {"zero-deflection-limit.cfg", EQTUNE_EINVAL, 41, "optimize.constraints.max_static_deflection_mm",
     "> 0 (mm)", NULL},
    {"negative-stroke-limit.cfg", EQTUNE_EINVAL, 41, "optimize.constraints.max_mount_stroke_mm",
     "> 0 (mm)", NULL},
    {"negative-bending-limit.cfg", EQTUNE_EINVAL, 41, "optimize.constraints.min_bending_frequency_Hz",
     "> 0 (Hz)", NULL},
    {"stroke-limit-without-track.cfg", EQTUNE_EINVAL, 41, "optimize.constraints.max_mount_stroke_mm",
     "a track section", NULL},
    {"stroke-limit-without-speed.cfg", EQTUNE_EINVAL, 42, "optimize.constraints.max_mount_stroke_mm",
     "a speed to compute the stroke at", NULL},
    {"deflection-limit-all-rigid.cfg", EQTUNE_EINVAL, 39,
     "optimize.constraints.max_static_deflection_mm", "an elastic unit to limit", NULL},
    {"zero-max-evaluations.cfg", EQTUNE_EINVAL, 46, "optimize.algorithm.max_evaluations",
     "integer >= 1", NULL},
    {"fractional-max-evaluations.cfg", EQTUNE_EINVAL, 46, "optimize.algorithm.max_evaluations",
     "integer >= 1", NULL},
    {"negative-seed.cfg", EQTUNE_EINVAL, 46, "optimize.algorithm.seed", "integer >= 0", NULL},
    {"no-algorithm.cfg", EQTUNE_EINVAL, 46, "optimize.algorithm.local", "a global or a local",
     NULL},
    {"pareto-one-point.cfg", EQTUNE_EINVAL, 47, "optimize.pareto.points", "integer >= 2", NULL},
    {"syntax-error.cfg", EQTUNE_EPARSE, 10, "syntax error", "syntax error", NULL},
    {"mixed-list-in-array.cfg", EQTUNE_EPARSE, 9, "syntax error", "syntax error", NULL},
    {"hex-out-of-range.cfg", EQTUNE_EPARSE, 46, "syntax error", "out of range", NULL},
    {"unterminated-string.cfg", EQTUNE_EPARSE, 47, "syntax error", "never closed", NULL},
    {"unterminated-comment.cfg", EQTUNE_EPARSE, 40, "syntax error", "never closed", NULL},
    {"include-missing.cfg", EQTUNE_EPARSE, 1, "does-not-exist.cfg", "cannot open include file",
     NULL},
    {"include-self.cfg", EQTUNE_EPARSE, 2, "include-self.cfg", "nesting too deep", NULL},
    {"include-bad-value.cfg", EQTUNE_EINVAL, 3, "body.length_m", "included from",
     "body-negative-length.cfg"},
    /* operating cases and scatter (interface spec §5) */
    {"scatter-unknown-statistic.cfg", EQTUNE_EINVAL, 51, "scatter.statistic", "\"p95\"", NULL},
    {"scatter-unknown-distribution.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].distribution",
     "\"normal\", \"uniform\"", NULL},
    {"scatter-negative-relative.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].relative", ">= 0 and < 1",
     NULL},
    {"scatter-uniform-relative-one.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].relative",
     "< 1 for a uniform", NULL},
    {"scatter-normal-relative-third.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].relative",
     "< 1/3 for a normal", NULL},
    {"scatter-one-sample.cfg", EQTUNE_EINVAL, 50, "scatter.samples", "from 2 to 100000", NULL},
    {"scatter-too-many-samples.cfg", EQTUNE_EINVAL, 50, "scatter.samples", "from 2 to 100000", NULL},
    {"scatter-target-no-unit.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].target", "equipment names",
     NULL},
    {"scatter-rigid-frequency.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].target", "elastic units",
     NULL},
    {"case-unknown-key.cfg", EQTUNE_EINVAL, 51, "cases.[1].set.[0]", "a numeric key", NULL},
    {"case-sets-design-variable.cfg", EQTUNE_EINVAL, 51, "cases.[1].set.[0]",
     "no design variable sets", NULL},
    {"case-sets-optimize.cfg", EQTUNE_EINVAL, 51, "cases.[1].set.[0]", "outside optimize.*", NULL},
    {"case-malformed-factor.cfg", EQTUNE_EINVAL, 51, "cases.[1].set.[0]", "a factor", NULL},
    {"case-zero-factor.cfg", EQTUNE_EINVAL, 51, "cases.[1].set.[0]", "a factor > 0", NULL},
    {"case-duplicate-name.cfg", EQTUNE_EINVAL, 51, "cases.[1].name", "no other case", NULL},
    {"case-invalid-vehicle.cfg", EQTUNE_EINVAL, 51, "cases.[1].set", "for body.mass_kg in case", NULL},
    {"scatter-unstated-spring.cfg", EQTUNE_EINVAL, 52, "scatter.parameters.[0].target",
     "the number each unit states", NULL},
    {"case-unstated-key.cfg", EQTUNE_EINVAL, 51, "cases.[1].set.[0]", "a key that eq1 has", NULL},
    {"case-unknown-mode.cfg", EQTUNE_EINVAL, 35, "optimize.cases", "\"max\", \"mean\"", NULL},
    {"scatter-parameter-not-a-group.cfg", EQTUNE_EINVAL, 51, "scatter.parameters.[0]",
     "a group { target", NULL},
    {"scatter-empty-parameters.cfg", EQTUNE_EINVAL, 51, "scatter.parameters", "a non-empty list",
     NULL},
    {"pareto-same-objective.cfg", EQTUNE_EINVAL, 47, "optimize.pareto.objectives",
     "two different objectives", NULL},
};
#define BAD_COUNT (sizeof BAD / sizeof BAD[0])

static void test_bad_files(void) {
  eqtune_problem *p;
  eqtune_error err;
  char path[1024], where[256], d[512];
  TEST_COND("the base of the bad files is valid",
            load(DATA "/good/base.cfg", 0, NULL, &p, &err) == EQTUNE_OK);
  eqtune_problem_destroy(p);
  TEST_COND("at least 25 bad files", BAD_COUNT >= 25);
  for (size_t i = 0; i < BAD_COUNT; i++) {
    const bad_case *c = &BAD[i];
    snprintf(path, sizeof path, "%s/bad/%s", DATA, c->file);
    eqtune_status st = load(path, 0, NULL, &p, &err);
    int ok_where;
    if (c->line > 0) {
      snprintf(where, sizeof where, "%s:%d:", c->at_file ? c->at_file : c->file, c->line);
      ok_where = strstr(err.msg, where) != NULL;
    } else {
      /* No line: the message starts "PATH: KEY". */
      const size_t n = strlen(path);
      snprintf(where, sizeof where, "%s: (no line)", c->file);
      ok_where = strncmp(err.msg, path, n) == 0 && strncmp(err.msg + n, ": ", 2) == 0;
    }
    const int ok = st == c->status && !p && err.code == c->status && strstr(err.msg, c->file) &&
                   ok_where && strstr(err.msg, c->key) && strstr(err.msg, c->expected);
    snprintf(d, sizeof d, "bad/%s is refused at %s naming %s", c->file, where, c->key);
    TEST_COND(d, ok);
    if (!ok) printf("  status %d (want %d): %s\n", (int)st, (int)c->status, err.msg);
    eqtune_problem_destroy(p);
  }

  /* Every file in bad/ must be in the table, so none is silently left unchecked. */
  DIR *dir = opendir(DATA "/bad");
  size_t seen = 0;
  TEST_COND("bad/ can be listed", dir != NULL);
  for (struct dirent *ent; dir && (ent = readdir(dir));) {
    const size_t n = strlen(ent->d_name);
    if (n < 4 || strcmp(ent->d_name + n - 4, ".cfg") != 0) continue;
    size_t k = 0;
    while (k < BAD_COUNT && strcmp(BAD[k].file, ent->d_name) != 0) k++;
    snprintf(d, sizeof d, "bad/%s has an entry in the table", ent->d_name);
    TEST_COND(d, k < BAD_COUNT);
    seen++;
  }
  if (dir) closedir(dir);
  TEST_COND("the table has no entry without its file", seen == BAD_COUNT);
}

static void test_libconfig_testdata(void) {
  eqtune_problem *p;
  eqtune_error err;
  char path[1024], d[512];
  size_t count = 0;
  DIR *dir = opendir(DATA "/libconfig-testdata");
  TEST_COND("libconfig-testdata can be listed", dir != NULL);
  for (struct dirent *ent; dir && (ent = readdir(dir));) {
    if (ent->d_name[0] == '.') continue;
    snprintf(path, sizeof path, "%s/libconfig-testdata/%s", DATA, ent->d_name);
    eqtune_status st = load(path, 0, NULL, &p, &err);
    const int ok =
        (st == EQTUNE_EPARSE || st == EQTUNE_EINVAL) && !p && strstr(err.msg, ent->d_name) != NULL;
    snprintf(d, sizeof d, "libconfig-testdata/%s is refused with a message naming it", ent->d_name);
    TEST_COND(d, ok);
    if (!ok) printf("  status %d: %s\n", (int)st, err.msg);
    eqtune_problem_destroy(p);
    count++;
  }
  if (dir) closedir(dir);
  TEST_COND("all 14 libconfig test inputs were tried", count == 14);
}

static eqtune_problem *load_with(const char *file, size_t n, const char *const *ov,
                                 eqtune_error *err) {
  eqtune_problem *p;
  char path[1024];
  snprintf(path, sizeof path, "%s/good/%s", DATA, file);
  if (load(path, n, ov, &p, err) != EQTUNE_OK) printf("  (%s)\n", err->msg);
  return p;
}

static void test_overrides(void) {
  eqtune_error err;
  eqtune_problem *p;
  {
    const char *ov[] = {"equipment.eq1.position_m=17", "equipment.[1].mass_kg=4500",
                        "body.length_m = 26",          "analysis.quantity=velocity",
                        "analysis.band_Hz=[2, 30.5]",  "optimize.constraints.min_gap_m=1"};
    p = load_with("base.cfg", 6, ov, &err);
    TEST_COND("overrides by name, by index, with blanks, bare word, mixed array", p != NULL);
    if (p) {
      EQ(unit(p, "eq1")->position_m, 17.0);
      EQ(unit(p, "eq2")->mass_kg, 4500.0);
      EQ(p->vehicle.body.length_m, 26.0);
      TEST_COND("bare word velocity taken as a string",
                p->analysis.quantity == EQTUNE_QUANTITY_VELOCITY);
      EQ(p->analysis.band_Hz[0], 2.0);
      EQ(p->analysis.band_Hz[1], 30.5);
      EQ(p->optimize.min_gap_m, 1.0);
    }
    eqtune_problem_destroy(p);
  }
  {
    /* base.cfg says coherent = true: setting a speed must replace it. */
    const char *ov[] = {"excitation.speed_kmh=250"};
    p = load_with("base.cfg", 1, ov, &err);
    TEST_COND("--set excitation.speed_kmh removes coherent = true",
              p && !p->vehicle.excitation.coherent && p->vehicle.excitation.speed_kmh == 250.0);
    eqtune_problem_destroy(p);
  }
  {
    const char *ov[] = {"excitation.coherent=true"};
    p = load_with("full.cfg", 1, ov, &err);
    TEST_COND("--set excitation.coherent=true removes speed_kmh",
              p && p->vehicle.excitation.coherent);
    eqtune_problem_destroy(p);
  }
  {
    /* minimal.cfg has no excitation and no optimize: both are created. */
    const char *ov[] = {"excitation.speed_kmh=120", "optimize.pareto.points=5"};
    p = load_with("minimal.cfg", 2, ov, &err);
    TEST_COND("missing groups and leaves are created",
              p && !p->vehicle.excitation.coherent && p->vehicle.excitation.speed_kmh == 120.0 &&
                  p->optimize.present && p->optimize.pareto_points == 5);
    eqtune_problem_destroy(p);
  }
  {
    /* The alternative reading of the paper's damping (problems/paper.cfg). */
    const char *ov[] = {"body.damping.model=modal_ratio", "body.damping.reference_Hz=9.235"};
    p = load_with("base.cfg", 2, ov, &err);
    TEST_COND("type change of a string, creation of a leaf",
              p && p->vehicle.body.damping_model == EQTUNE_DAMPING_MODAL_RATIO &&
                  p->vehicle.body.damping_reference_Hz == 9.235);
    eqtune_problem_destroy(p);
  }
  {
    const char *ov[] = {"body.mass_kg=\"heavy\"", "body.mass_kg=31000", "bogies.mass_kg=2300L",
                        "body.bending_stiffness_Nm2=5301000000",
                        "body.damping={ model = \"loss_factor\"; value = 0.02; }"};
    p = load_with("base.cfg", 5, ov, &err);
    TEST_COND("later overrides win; int64; big integer; a whole group", p != NULL);
    if (p) {
      EQ(p->vehicle.body.mass_kg, 31000.0);
      EQ(p->vehicle.bogies.mass_kg, 2300.0);
      EQ(p->vehicle.body.bending_stiffness_Nm2, 5301000000.0);
      EQ(p->vehicle.body.damping_value, 0.02);
    }
    eqtune_problem_destroy(p);
  }
  {
    const char *ov[] = {"optimize.variables.[0].max=22", "equipment.eq1.frequency_Hz=9"};
    p = load_with("base.cfg", 2, ov, &err);
    TEST_COND("an element of a list by index",
              p && p->optimize.variables[0].max == 22.0 && unit(p, "eq1")->frequency_Hz == 9.0);
    eqtune_problem_destroy(p);
  }

  /* Bad overrides: refused before validation, one message starting with --set. */
  static const struct {
    const char *text, *fragment;
  } bad[] = {
      {"body.length_m", "KEY=VALUE"},
      {"=25", "empty key"},
      {" =25", "empty key"},
      {"equipment.eq9.mass_kg=1", "eq1, eq2"},
      {"equipment.[7].mass_kg=1", "no equipment"},
      {"body.length_m.x=1", "not a group"},
      {"body.length_m=[1,", "cannot parse"},
      {"body.length_m=", "empty value"},
      {"body.length_m=1 2", "cannot parse"},
      {"body.length_m=3; body = 4", "one value"},
      {"body.length_m=\"a\nb\"", "control character"},
      {"equipment.eq1=3", "whole unit"},
      {"analysis.band_Hz.[0]=3", "one element"},
      {"optimize.variables.x=1", "[N]"},
      {"body..length_m=1", "dotted key"},
      {"1body.length_m=1", "not a valid key name"},
      {"optimize.algorithm.seed=0x1FFFFFFFFFFFFFFFF", "out of range"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    const char *ov[] = {bad[i].text};
    char d[300];
    eqtune_status st = load(DATA "/good/base.cfg", 1, ov, &p, &err);
    const int ok = st == EQTUNE_EINVAL && !p && strncmp(err.msg, "--set ", 6) == 0 &&
                   strstr(err.msg, bad[i].fragment);
    snprintf(d, sizeof d, "bad override '%s' is refused with '--set ...%s'", bad[i].text,
             bad[i].fragment);
    TEST_COND(d, ok);
    if (!ok) printf("  status %d: %s\n", (int)st, err.msg);
    eqtune_problem_destroy(p);
  }
  {
    const char *ov[] = {"equipment.eq1.mass_kg=1"};
    eqtune_status st = load(DATA "/good/minimal.cfg", 1, ov, &p, &err);
    TEST_COND("equipment override on a problem without equipment",
              st == EQTUNE_EINVAL && strstr(err.msg, "has no equipment"));
  }

  /* An override that creates an unknown key is caught by validation, located at the --set. */
  {
    const char *ov[] = {"body.lenght_m=26"};
    eqtune_status st = load(DATA "/good/base.cfg", 1, ov, &p, &err);
    TEST_COND("unknown key from --set: named, nearest key, --set instead of a line",
              st == EQTUNE_EINVAL && strstr(err.msg, "base.cfg: --set body.lenght_m=26: ") &&
                  strstr(err.msg, "body.lenght_m: found an unknown key") &&
                  strstr(err.msg, "did you mean length_m?"));
    printf("  (%s)\n", err.msg);
  }
  {
    /* The requirement comes from the override: point at it. */
    const char *ov[] = {"excitation.coherent=false"};
    eqtune_status st = load(DATA "/good/base.cfg", 1, ov, &p, &err);
    TEST_COND("coherent=false from --set without a speed: named at the --set",
              st == EQTUNE_EINVAL &&
                  strstr(err.msg,
                         "--set excitation.coherent=false: excitation.speed_kmh: found nothing"));
  }
  {
    const char *ov[] = {"equipment.eq1.mount=rigid", "equipment.eq2.position_m=-1"};
    eqtune_status st = load(DATA "/good/base.cfg", 2, ov, &p, &err);
    TEST_COND("physical rule on an overridden value: located at the --set",
              st == EQTUNE_EINVAL && strstr(err.msg, "--set equipment.eq2.position_m=-1: ") &&
                  strstr(err.msg, "equipment.eq2.position_m: found -1"));
  }
}

static void write_file(const char *path, const char *text, size_t n) {
  FILE *f = fopen(path, "wb");
  if (f) {
    fwrite(text, 1, n, f);
    fclose(f);
  }
}

static void test_io_and_edges(void) {
  eqtune_error err;
  eqtune_problem *p;
  eqtune_status st = load(DATA "/no-such-file.cfg", 0, NULL, &p, &err);
  TEST_COND("missing file: EIO 'FILE: cannot read: ...'",
            st == EQTUNE_EIO && strstr(err.msg, "no-such-file.cfg: cannot read: "));
  st = load(DATA "/good", 0, NULL, &p, &err);
  TEST_COND("a directory: EIO", st == EQTUNE_EIO && strstr(err.msg, "cannot read"));
  TEST_COND("NULL arguments: EINVAL",
            eqtune_problem_load(NULL, 0, NULL, &p, &err) == EQTUNE_EINVAL &&
                eqtune_problem_load(DATA "/good/base.cfg", 0, NULL, NULL, &err) == EQTUNE_EINVAL &&
                eqtune_problem_load(DATA "/good/base.cfg", 1, NULL, &p, &err) == EQTUNE_EINVAL);
  TEST_COND("a NULL error record still gives the status",
            eqtune_problem_load(DATA "/bad/negative-body-mass.cfg", 0, NULL, &p, NULL) ==
                EQTUNE_EINVAL);
  eqtune_problem_destroy(NULL);

  /* A path longer than problem->path: stored truncated, message truncated, no overflow. */
  char long_path[3000];
  memset(long_path, 'a', sizeof long_path - 1);
  long_path[0] = '/';
  long_path[sizeof long_path - 1] = '\0';
  st = load(long_path, 0, NULL, &p, &err);
  TEST_COND("a 3000-character path fails cleanly",
            st == EQTUNE_EIO && strlen(err.msg) < sizeof err.msg);

  /* A NUL byte would end libconfig's text early and hide the rest of the file. */
  static const char nul_text[] = "body = {\n  length_m = 25.0;\0 mass_kg = 1; };\n";
  write_file("config-nul.cfg", nul_text, sizeof nul_text - 1);
  st = load("config-nul.cfg", 0, NULL, &p, &err);
  TEST_COND("a NUL byte is a syntax error at its line",
            st == EQTUNE_EPARSE && strstr(err.msg, "config-nul.cfg:2: syntax error"));
  remove("config-nul.cfg");

  /* A long list is fine up to EQTUNE_MAX_UNITS (1000) units, each with a long but valid name;
   * one more is refused with the key named (a hard bound on units). */
  for (size_t n = EQTUNE_MAX_UNITS; n <= EQTUNE_MAX_UNITS + 1; n++)
  {
    size_t cap = 4096 + n * 160, len = 0;
    char *text = malloc(cap);
    FILE *base = fopen(DATA "/good/minimal.cfg", "rb");
    if (text && base) {
      len = fread(text, 1, 4096, base);
      len += (size_t)snprintf(text + len, cap - len, "equipment = (\n");
      for (size_t i = 0; i < n; i++)
        len += (size_t)snprintf(text + len, cap - len,
                                "  { name = \"unit_%055zu\"; mass_kg = 10; position_m = %g; }%s\n",
                                i, (double)(i % 25), i + 1 < n ? "," : "");
      len += (size_t)snprintf(text + len, cap - len, ");\n");
      write_file("config-huge.cfg", text, len);
      st = load("config-huge.cfg", 0, NULL, &p, &err);
      if (n == EQTUNE_MAX_UNITS) {
        TEST_COND("1000 units load", st == EQTUNE_OK && p && p->vehicle.equipment_count == n);
        if (p)
          TEST_COND("the last one is there",
                    strcmp(p->vehicle.equipment[n - 1].name,
                           "unit_0000000000000000000000000000000000000000000000000000999") == 0);
      } else {
        TEST_COND("1001 units refused, naming the key and the bound",
                  st == EQTUNE_EINVAL && !p && strstr(err.msg, "equipment: found 1001 units") &&
                      strstr(err.msg, "at most 1000 units"));
        if (st != EQTUNE_EINVAL) printf("  %s\n", err.msg);
      }
      eqtune_problem_destroy(p);
      remove("config-huge.cfg");
    }
    if (base) fclose(base);
    free(text);
  }

  /* Standard input ("-"), messages name it <stdin>. */
  if (freopen(DATA "/bad/negative-body-mass.cfg", "rb", stdin)) {
    st = load("-", 0, NULL, &p, &err);
    TEST_COND("'-' reads standard input",
              st == EQTUNE_EINVAL && strstr(err.msg, "<stdin>:4: body.mass_kg"));
  }
  if (freopen(DATA "/good/full.cfg", "rb", stdin)) {
    st = load("-", 0, NULL, &p, &err);
    TEST_COND("a good problem from standard input",
              st == EQTUNE_OK && p && strcmp(p->path, "-") == 0);
    eqtune_problem_destroy(p);
  }
}

static void test_analysis_check(void) {
  eqtune_analysis a = eqtune_analysis_default();
  eqtune_issue is;
  TEST_COND("the default analysis is valid for a 25 m body", eqtune_analysis_check(&a, 25.0, &is));
  TEST_COND("response step 0.1 m is too long for a 0.05 m body",
            !eqtune_analysis_check(&a, 0.05, &is) &&
                strcmp(is.key, "analysis.response_step_m") == 0);
  a.band_Hz[0] = NAN;
  TEST_COND("NaN band refused",
            !eqtune_analysis_check(&a, 25.0, &is) && strcmp(is.key, "analysis.band_Hz") == 0);
  a = eqtune_analysis_default();
  a.quantity = EQTUNE_QUANTITY_COUNT;
  TEST_COND("out-of-range quantity refused", !eqtune_analysis_check(&a, 25.0, NULL));
  a = eqtune_analysis_default();
  a.min_prominence = -0.1;
  TEST_COND("negative min_prominence refused", !eqtune_analysis_check(&a, 25.0, &is) &&
                                                   strcmp(is.key, "analysis.min_prominence") == 0);
}

int main(void) {
  test_full();
  test_defaults();
  test_integers();
  test_bad_files();
  test_libconfig_testdata();
  test_overrides();
  test_io_and_edges();
  test_analysis_check();
  return test_report();
}
