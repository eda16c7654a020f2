/* The objective module: the table of kinds (names, values by the spec's definitions, a missing
 * peak counted as envelope_max) and the one evaluation entry point against the steps it
 * stands for (model, envelope workspace, evaluation). */
#include <math.h>
#include <string.h>

#include "eqtune/objective.h"
#include "test_util.h"
#include "test_vehicles.h"

static void test_table(void) {
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
    const eqtune_objective_kind_info *info = eqtune_objective_kind_info_of((eqtune_objective_kind)k);
    TEST_COND("every kind has an entry, indexed by kind", info && (int)info->kind == k);
    TEST_COND("with a name, a description, what it needs and a value", info && info->name &&
              info->name[0] && info->description && info->needs && info->value);
    eqtune_objective_kind back;
    TEST_COND("names read back", info && eqtune_objective_kind_from_name(info->name, &back) && (int)back == k);
    for (int j = 0; j < k; j++)
      TEST_COND("names are distinct",
                strcmp(info->name, eqtune_objective_kind_name((eqtune_objective_kind)j)) != 0);
  }
  eqtune_objective_kind kind;
  TEST_COND("an unknown name is refused", !eqtune_objective_kind_from_name("peak3", &kind));
  TEST_COND("an out-of-range kind has no entry", eqtune_objective_kind_info_of(EQTUNE_OBJECTIVE_COUNT) == NULL);
  TEST_COND("the spec's names", strcmp(eqtune_objective_kind_name(EQTUNE_OBJECTIVE_ENVELOPE_MAX), "envelope_max") == 0 &&
            strcmp(eqtune_objective_kind_name(EQTUNE_OBJECTIVE_PEAK1), "peak1") == 0 &&
            strcmp(eqtune_objective_kind_name(EQTUNE_OBJECTIVE_PEAK2), "peak2") == 0 &&
            strcmp(eqtune_objective_kind_name(EQTUNE_OBJECTIVE_WEIGHTED), "weighted") == 0);
}

static void test_values(void) {
  eqtune_objective_result r;
  memset(&r, 0, sizeof r);
  r.envelope_max = 0.9;
  r.has_peak1 = 1;
  r.peak1.value = 0.5;
  r.has_peak2 = 1;
  r.peak2.value = 0.2;
  eqtune_objective_spec s = {.kind = EQTUNE_OBJECTIVE_WEIGHTED, .weights = {2.0, 3.0}};
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 2.0 * 0.5 + 3.0 * 0.2, 1e-15, 0, "weighted");
  s.kind = EQTUNE_OBJECTIVE_PEAK1;
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 0.5, 0, 0, "peak1");
  s.kind = EQTUNE_OBJECTIVE_PEAK2;
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 0.2, 0, 0, "peak2");
  s.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 0.9, 0, 0, "envelope_max");
  r.has_peak2 = 0; /* a missing peak counts as envelope_max: hiding a peak cannot win */
  s.kind = EQTUNE_OBJECTIVE_PEAK2;
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 0.9, 0, 0, "a missing peak2 is envelope_max");
  s.kind = EQTUNE_OBJECTIVE_WEIGHTED;
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 2.0 * 0.5 + 3.0 * 0.9, 1e-15, 0, "weighted with peak2 missing");
}

static void test_evaluate(void) {
  eqtune_equipment eq[3];
  const eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_analysis an = eqtune_analysis_default();
  an.response_step_m = 0.5;
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
    const eqtune_objective_spec spec = {.kind = (eqtune_objective_kind)k, .weights = {1.0, 0.5}};
    double value = NAN;
    eqtune_objective_result r;
    TEST_COND("evaluate", eqtune_objective_evaluate(&v, &an, &spec, &value, &r, NULL) == EQTUNE_OK);
    /* the same steps by hand */
    eqtune_model *m = NULL;
    eqtune_envelope_ws *ws = NULL;
    eqtune_objective_result r2;
    eqtune_model_create(&v, &m, NULL);
    eqtune_envelope_ws_create(m, &an, &ws, NULL);
    TEST_COND("by hand", eqtune_objective_eval(ws, &r2, NULL, NULL) == EQTUNE_OK);
    TEST_COND("the same evaluation, bit for bit", memcmp(&r.envelope_max, &r2.envelope_max, sizeof(double)) == 0 &&
              r.has_peak1 == r2.has_peak1 && r.peak1.value == r2.peak1.value && r.peak2.value == r2.peak2.value);
    CHECK_CLOSE(value, eqtune_objective_value(&spec, &r2), 0, 0, "the value of kind %d", k);
    eqtune_envelope_ws_destroy(ws);
    eqtune_model_destroy(m);
  }
  /* the paper vehicle in phase: the envelope maximum is peak1's (7.486 Hz, docs/cli.md) */
  const eqtune_objective_spec spec = {.kind = EQTUNE_OBJECTIVE_PEAK1};
  eqtune_objective_result r;
  double value;
  eqtune_objective_evaluate(&v, &an, &spec, &value, &r, NULL);
  CHECK_CLOSE(r.peak1.frequency_Hz, 7.4861, 0, 2e-4, "peak1 of the paper vehicle");
  CHECK_CLOSE(value, r.envelope_max, 1e-12, 0, "peak1 is envelope_max on the paper vehicle");
  /* errors: an unknown kind, an invalid vehicle */
  eqtune_error err;
  const eqtune_objective_spec bad = {.kind = EQTUNE_OBJECTIVE_COUNT};
  TEST_COND("an unknown kind is EINVAL", eqtune_objective_evaluate(&v, &an, &bad, &value, NULL, &err) == EQTUNE_EINVAL);
  eqtune_vehicle broken = v;
  broken.body.length_m = -1.0;
  value = 42.0;
  TEST_COND("an invalid vehicle is EINVAL and names the key",
            eqtune_objective_evaluate(&broken, &an, &spec, &value, NULL, &err) == EQTUNE_EINVAL &&
                strstr(err.msg, "body.length_m") && value == 42.0);
}

int main(void) {
  test_table();
  test_values();
  test_evaluate();
  return test_report();
}
