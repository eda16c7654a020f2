/* The objective module: the table of kinds (names, values by the spec's definitions, a missing
 * peak counted as envelope_max) and the one evaluation entry point against the steps it
 * stands for (model, envelope workspace, evaluation). */
#include <math.h>
#include <string.h>

#include "eqtune/config.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"
#include "test_util.h"
#include "test_vehicles.h"
#include "objective/objective_internal.h"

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
  eqtune_envelope_summary r;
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
  /* peak_max: the highest peak in the band, not envelope_max (set by a band edge here) */
  s.kind = EQTUNE_OBJECTIVE_PEAK_MAX;
  r.has_peak_max = 1;
  r.peak_max.value = 0.6;
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 0.6, 0, 0, "peak_max");
  r.has_peak_max = 0; /* no peak in the band: envelope_max */
  CHECK_CLOSE(eqtune_objective_value(&s, &r), 0.9, 0, 0, "peak_max without a peak is envelope_max");
}

static void test_evaluate(void) {
  eqtune_equipment eq[3];
  const eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_analysis an = eqtune_analysis_default();
  an.response_step_m = 0.5;
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
    if (eqtune_objective_kind_info_of((eqtune_objective_kind)k)->needs & EQTUNE_NEEDS_COMFORT)
      continue; /* the comfort kinds: test_comfort_tuning */
    const eqtune_objective_spec spec = {.kind = (eqtune_objective_kind)k, .weights = {1.0, 0.5}};
    double value = NAN;
    eqtune_envelope_summary r;
    TEST_COND("evaluate", eqtune_objective_evaluate(&v, &an, &spec, &value, &r, NULL) == EQTUNE_OK);
    /* the same steps by hand */
    eqtune_model *m = NULL;
    eqtune_envelope_ws *ws = NULL;
    eqtune_envelope_summary r2;
    eqtune_model_create(&v, &m, NULL);
    eqtune_envelope_ws_create(m, &an, &ws, NULL);
    TEST_COND("by hand", eqtune_envelope_summarize(ws, &r2, NULL, NULL) == EQTUNE_OK);
    TEST_COND("the same evaluation, bit for bit", memcmp(&r.envelope_max, &r2.envelope_max, sizeof(double)) == 0 &&
              r.has_peak1 == r2.has_peak1 && r.peak1.value == r2.peak1.value && r.peak2.value == r2.peak2.value);
    CHECK_CLOSE(value, eqtune_objective_value(&spec, &r2), 0, 0, "the value of kind %d", k);
    /* one evaluation for every kind (the optimiser's archive): the same value, bit for bit */
    eqtune_objective_evaluation all;
    TEST_COND("evaluate_all", eqtune_objective_evaluate_all(&v, &an, NULL, &all, NULL, 0, NULL, NULL) == EQTUNE_OK);
    TEST_COND("evaluate_all: the same value, bit for bit, and no comfort",
              eqtune_objective_value_of(&spec, &all) == value && !all.has_comfort);
    eqtune_envelope_ws_destroy(ws);
    eqtune_model_destroy(m);
  }
  /* the paper vehicle in phase: the envelope maximum is peak1's (7.486 Hz, docs/cli.md) */
  const eqtune_objective_spec spec = {.kind = EQTUNE_OBJECTIVE_PEAK1};
  eqtune_envelope_summary r;
  double value;
  eqtune_objective_evaluate(&v, &an, &spec, &value, &r, NULL);
  CHECK_CLOSE(r.peak1.frequency_Hz, 7.4861, 0, 2e-4, "peak1 of the paper vehicle");
  CHECK_CLOSE(value, r.envelope_max, 1e-12, 0, "peak1 is envelope_max on the paper vehicle");
  /* evaluate_all's peaks: the most prominent ones in ascending frequency; the 2 most prominent
   * are peak1 and peak2 (spec §1), and a cap above the count gives the whole list */
  {
    eqtune_model *m = NULL;
    eqtune_envelope_ws *ws = NULL;
    const eqtune_peak *list = NULL;
    eqtune_envelope_summary rl;
    eqtune_model_create(&v, &m, NULL);
    eqtune_envelope_ws_create(m, &an, &ws, NULL);
    eqtune_envelope_summarize(ws, &rl, &list, NULL);
    eqtune_peak two[2], many[64];
    size_t n2 = 0, nm = 0;
    eqtune_objective_evaluation all;
    eqtune_objective_evaluate_all(&v, &an, NULL, &all, two, 2, &n2, NULL);
    const eqtune_peak *lo = rl.peak1.frequency_Hz < rl.peak2.frequency_Hz ? &rl.peak1 : &rl.peak2;
    const eqtune_peak *hi = lo == &rl.peak1 ? &rl.peak2 : &rl.peak1;
    TEST_COND("evaluate_all: the 2 most prominent peaks are peak1 and peak2, ascending",
              rl.peak_count >= 2 && n2 == 2 && two[0].frequency_Hz == lo->frequency_Hz &&
                  two[1].frequency_Hz == hi->frequency_Hz && two[0].value == lo->value);
    eqtune_objective_evaluate_all(&v, &an, NULL, &all, many, 64, &nm, NULL);
    int same = nm == rl.peak_count && rl.peak_count <= 64;
    for (size_t i = 0; same && i < nm; i++) same = memcmp(&many[i], &list[i], sizeof many[i]) == 0;
    TEST_COND("evaluate_all: a cap above the count keeps the whole list", same);
    /* peak_max is the highest of the whole list, found here by a walk over it */
    double highest = -1.0;
    for (size_t i = 0; i < rl.peak_count; i++) highest = list[i].value > highest ? list[i].value : highest;
    TEST_COND("peak_max is the highest listed peak", rl.has_peak_max && rl.peak_max.value == highest);
    {
      eqtune_equipment eq300[3];
      eqtune_vehicle v300 = paper_vehicle(eq300, 1);
      v300.excitation.coherent = 0;
      v300.excitation.speed_kmh = 300.0;
      const eqtune_objective_spec pm = {.kind = EQTUNE_OBJECTIVE_PEAK_MAX};
      eqtune_envelope_summary r300;
      double v_pm = NAN;
      eqtune_analysis an3 = an;
      TEST_COND("peak_max at 300 km/h", eqtune_objective_evaluate(&v300, &an3, &pm, &v_pm, &r300, NULL) == EQTUNE_OK);
      /* peak_max, the highest peak inside the band, does not depend on where the band starts
       * while the band holds that peak (envelope_max would, when set by the band edge) */
      an3.band_Hz[0] = 4.0;
      double v_pm4 = NAN;
      eqtune_objective_evaluate(&v300, &an3, &pm, &v_pm4, NULL, NULL);
      CHECK_CLOSE(v_pm4, v_pm, 1e-9, 0, "peak_max does not move with the band's lower edge (3 -> 4 Hz)");
      TEST_COND("peak_max <= envelope_max", v_pm <= r300.envelope_max);
    }
    eqtune_envelope_ws_destroy(ws);
    eqtune_model_destroy(m);
  }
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


/* A comfort objective through the optimiser: tune the shared suspension frequency of
 * problems/paper-comfort-tune.cfg for sperling_max, against a brute-force scan. */
static void test_comfort_tuning(void) {
  eqtune_problem *p = NULL;
  eqtune_error err;
  if (eqtune_problem_load(SOURCE_DIR "/problems/paper-comfort-tune.cfg", 0, NULL, &p, &err) != EQTUNE_OK) {
    printf("  %s\n", err.msg);
    TEST_COND("the comfort tuning problem loads", 0);
    return;
  }
  eqtune_objective_spec spec = {.kind = EQTUNE_OBJECTIVE_SPERLING_MAX, .track = &p->track, .comfort = &p->comfort};
  TEST_COND("the problem names sperling_max", strcmp(p->optimize.objective, "sperling_max") == 0);
  /* brute force: every 0.05 Hz from 4 to 14 Hz */
  eqtune_equipment eq[3];
  double best = INFINITY, best_f = NAN, values[201];
  for (int i = 0; i <= 200; i++) {
    const double f = 4.0 + 0.05 * i;
    eqtune_vehicle v = p->vehicle;
    memcpy(eq, p->vehicle.equipment, 3 * sizeof *eq);
    for (int j = 0; j < 3; j++) eq[j].frequency_Hz = f;
    v.equipment = eq;
    TEST_COND("comfort evaluation", eqtune_objective_evaluate(&v, &p->analysis, &spec, &values[i], NULL, &err) == EQTUNE_OK);
    if (values[i] < best) { best = values[i]; best_f = f; }
  }
  TEST_COND("Sperling Wz is a plausible number (1 to 4.5 scale)", best > 1.0 && best < 4.5);
  /* the optimiser on the same objective */
  eqtune_design *d = NULL;
  const eqtune_variable_spec var = {"*.frequency_Hz", 4.0, 14.0};
  TEST_COND("design", eqtune_design_create(&p->vehicle, 1, &var, &d, &err) == EQTUNE_OK);
  /* the file's algorithms (GN_DIRECT_L + LN_BOBYQA), then the default auto strategy, whose
   * archive evaluates comfort through eqtune_objective_evaluate_all (it evaluated the envelope
   * only, and failed on a NAN design, before) */
  for (int alg = 0; alg < 2; alg++) {
    eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
    s.objective = spec;
    if (alg == 0) {
      snprintf(s.global_algorithm, sizeof s.global_algorithm, "%s", p->optimize.global_algorithm);
      snprintf(s.local_algorithm, sizeof s.local_algorithm, "%s", p->optimize.local_algorithm);
    }
    s.max_evaluations = p->optimize.max_evaluations;
    eqtune_optimizer_outcome out;
    const eqtune_status st = eqtune_optimize(d, &p->analysis, &s, &out, &err);
    TEST_COND("search", st == EQTUNE_OK);
    if (st != EQTUNE_OK) {
      printf("  %s: %s\n", s.global_algorithm, err.msg);
      continue;
    }
    printf("  sperling_max: scan best %.6f at %.2f Hz, optimiser (%s) %.6f at %.3f Hz (%zu evaluations)\n", best,
           best_f, s.global_algorithm, out.best.value, out.best.x[0], out.evaluations);
    TEST_COND("the optimiser is at least as good as the 0.05 Hz scan", out.best.value <= best * (1.0 + 1e-9));
    /* ... and sits where the scan's values are within 1e-3 of its minimum */
    int near = 0;
    for (int i = 0; i <= 200; i++)
      if (values[i] <= best * (1.0 + 1e-3) && fabs(4.0 + 0.05 * i - out.best.x[0]) <= 0.05) near = 1;
    TEST_COND("the optimum lies where the scan is near its minimum", near);
    /* the same search twice: the same answer */
    eqtune_optimizer_outcome again;
    eqtune_optimize(d, &p->analysis, &s, &again, &err);
    TEST_COND("deterministic", again.best.value == out.best.value && again.best.x[0] == out.best.x[0]);
    eqtune_optimizer_outcome_free(&again);
    eqtune_optimizer_outcome_free(&out);
  }
  eqtune_design_destroy(d);
  /* no track: refused */
  eqtune_objective_spec bare = {.kind = EQTUNE_OBJECTIVE_SPERLING_MAX};
  double value;
  TEST_COND("a comfort objective without a track is EINVAL",
            eqtune_objective_evaluate(&p->vehicle, &p->analysis, &bare, &value, NULL, &err) == EQTUNE_EINVAL);
  eqtune_problem_destroy(p);
}

int main(void) {
  test_table();
  test_comfort_tuning();
  test_values();
  test_evaluate();
  return test_report();
}
