/* Model validation: every physical rule of the interface spec refuses a bad value with the key
 * that names it; the default vehicle is valid. */
#include <math.h>
#include <string.h>

#include "eqtune/model.h"
#include "test_util.h"

static void expect_issue(const eqtune_vehicle *v, const char *key, const char *what) {
  eqtune_issue is;
  int ok = eqtune_vehicle_check(v, &is);
  char d[256];
  snprintf(d, sizeof d, "%s is refused with key %s", what, key);
  TEST_COND(d, !ok && strcmp(is.key, key) == 0);
  if (ok || strcmp(is.key, key) != 0) printf("  got ok=%d key=%s\n", ok, ok ? "" : is.key);
  eqtune_model *m = NULL;
  eqtune_error err;
  TEST_COND("model_create refuses it too", eqtune_model_create(v, &m, &err) == EQTUNE_EINVAL && !m);
}

int main(void) {
  eqtune_vehicle v = eqtune_vehicle_default();
  eqtune_equipment eq[2] = {eqtune_equipment_default(), eqtune_equipment_default()};
  strcpy(eq[0].name, "eq1");
  strcpy(eq[1].name, "eq2");
  eq[0].position_m = 10.0;
  eq[1].position_m = 15.0;
  eq[1].mount = EQTUNE_MOUNT_ELASTIC;
  eq[1].frequency_Hz = 8.0;
  v.equipment = eq;
  v.equipment_count = 2;

  TEST_COND("default vehicle with two units is valid", eqtune_vehicle_check(&v, NULL));
  eqtune_model *m = NULL;
  TEST_COND("model_create accepts it", eqtune_model_create(&v, &m, NULL) == EQTUNE_OK && m);
  TEST_COND("the model keeps its own copy of the equipment",
            eqtune_model_vehicle(m)->equipment != eq &&
                eqtune_model_vehicle(m)->equipment[1].frequency_Hz == 8.0);
  eqtune_model_destroy(m);
  eqtune_model_destroy(NULL);

  eqtune_vehicle b;
  b = v; b.body.length_m = -1; expect_issue(&b, "body.length_m", "negative length");
  b = v; b.body.mass_kg = 0; expect_issue(&b, "body.mass_kg", "zero mass");
  b = v; b.body.bending_stiffness_Nm2 = NAN; expect_issue(&b, "body.bending_stiffness_Nm2", "NaN EI");
  b = v; b.body.damping_model = EQTUNE_DAMPING_MODAL_RATIO; b.body.damping_reference_Hz = 0;
  expect_issue(&b, "body.damping.reference_Hz", "modal ratio without reference");
  b = v; b.bogies.positions_m[0] = 26; expect_issue(&b, "bogies.positions_m", "bogie off the body");
  b = v; b.bogies.positions_m[1] = b.bogies.positions_m[0];
  expect_issue(&b, "bogies.positions_m", "two bogies at one place");
  b = v; b.bogies.primary.stiffness_N_m = 0; expect_issue(&b, "bogies.primary.stiffness_N_m", "zero kp");
  b = v; b.bogies.secondary.damping_Ns_m = -1; expect_issue(&b, "bogies.secondary.damping_Ns_m", "negative cs");
  b = v; b.excitation.coherent = 0; b.excitation.speed_kmh = 0;
  expect_issue(&b, "excitation.speed_kmh", "zero speed");

  eqtune_equipment e2[2];
  memcpy(e2, eq, sizeof eq);
  b = v; b.equipment = e2;
  e2[1].frequency_Hz = 0; expect_issue(&b, "equipment.eq2.frequency_Hz", "elastic unit without frequency");
  memcpy(e2, eq, sizeof eq); e2[0].position_m = 25.5;
  expect_issue(&b, "equipment.eq1.position_m", "unit off the body");
  memcpy(e2, eq, sizeof eq); strcpy(e2[1].name, "eq1");
  expect_issue(&b, "equipment.eq1.name", "two units with one name");
  memcpy(e2, eq, sizeof eq); e2[0].mass_kg = INFINITY;
  expect_issue(&b, "equipment.eq1.mass_kg", "infinite mass");
  memcpy(e2, eq, sizeof eq); e2[0].frequency_Hz = 0; /* rigid: frequency not needed */
  TEST_COND("a rigid unit needs no frequency", eqtune_vehicle_check(&b, NULL));

  TEST_COND("names of enum values", strcmp(eqtune_quantity_name(EQTUNE_QUANTITY_VELOCITY), "velocity") == 0 &&
                                        eqtune_damping_model_name(EQTUNE_DAMPING_COUNT) == NULL);
  return test_report();
}
