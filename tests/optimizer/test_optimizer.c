/* The optimiser against brute force: on small problems the search reaches the optimum that an
 * exhaustive grid in this test finds (to the grid's resolution or better), its designs satisfy
 * every constraint when re-checked independently, the same seed gives the same answer, and
 * every algorithm name the parser accepts runs (or is refused with a reason). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/objective.h"
#include "eqtune/optimizer.h"
#include "test_util.h"
#include "test_vehicles.h"

/* A coarse analysis keeps the brute force cheap: the optimiser is tested, not the solver. */
static eqtune_analysis coarse(void) {
  eqtune_analysis a = eqtune_analysis_default();
  a.band_Hz[0] = 4.0;
  a.band_Hz[1] = 16.0;
  a.step_Hz = 0.05;
  a.response_step_m = 0.5;
  return a;
}

static double objective_at(const eqtune_design *d, const eqtune_analysis *an, const double *x,
                           const eqtune_objective_spec *spec) {
  const eqtune_vehicle *b = eqtune_design_base(d);
  eqtune_equipment eq[8];
  eqtune_vehicle v;
  (void)b;
  eqtune_design_apply(d, x, &v, eq);
  double val = NAN;
  eqtune_objective_evaluate(&v, an, spec, &val, NULL, NULL);
  return val;
}

static void test_tune_1d(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_variable_spec var = {"*.frequency_Hz", 4.0, 14.0};
  eqtune_design *d;
  eqtune_error err;
  TEST_COND("design", eqtune_design_create(&v, 1, &var, &d, &err) == EQTUNE_OK);
  eqtune_analysis an = coarse();
  eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
  /* brute force at 0.05 Hz */
  double best = INFINITY, best_x = NAN;
  for (double f = 4.0; f <= 14.0 + 1e-9; f += 0.05) {
    const double val = objective_at(d, &an, &f, &s.objective);
    if (val < best) { best = val; best_x = f; }
  }
  snprintf(s.global_algorithm, sizeof s.global_algorithm, "GN_DIRECT_L");
  s.max_evaluations = 150;
  eqtune_optimizer_outcome out;
  TEST_COND("optimize", eqtune_optimize(d, &an, &s, &out, &err) == EQTUNE_OK);
  printf("  1-D: grid best %.6g at %.3f Hz; optimiser %.6g at %.4f Hz (%zu evaluations)\n", best,
         best_x, out.best.value, out.best.x[0], out.evaluations);
  TEST_COND("1-D optimum at least as good as the 0.05 Hz grid", out.best.value <= best * (1 + 1e-9));
  CHECK_CLOSE(out.best.x[0], best_x, 0.0, 0.1, "1-D optimum where the grid has it");
  TEST_COND("evaluations within the budget", out.evaluations <= 150);
  TEST_COND("feasible", out.best.feasible);
  eqtune_optimizer_outcome_free(&out);
  eqtune_design_destroy(d);
}

/* What a named algorithm's progress callback saw: one call per evaluation, in order. */
typedef struct {
  size_t calls, out_of_order;
  double last_best, worst_rise;
} progress_log;

static int log_progress(void *user, size_t evaluations, double best) {
  progress_log *p = user;
  p->calls++;
  if (evaluations != p->calls) p->out_of_order++;
  if (p->calls > 1 && best - p->last_best > p->worst_rise) p->worst_rise = best - p->last_best;
  p->last_best = best;
  return 0;
}

/* A named global + local algorithm runs as jobs of the search engine: the progress is reported
 * after every evaluation (1, 2, ..., the outcome's count), the best value never rises (no
 * constraints: every design is feasible) and ends at the outcome's best, which the objective
 * evaluated afresh at the reported design reproduces. */
static void test_named_progress(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_variable_spec var = {"*.frequency_Hz", 4.0, 14.0};
  eqtune_design *d;
  eqtune_error err;
  TEST_COND("design", eqtune_design_create(&v, 1, &var, &d, &err) == EQTUNE_OK);
  eqtune_analysis an = coarse();
  eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
  snprintf(s.global_algorithm, sizeof s.global_algorithm, "GN_DIRECT_L");
  snprintf(s.local_algorithm, sizeof s.local_algorithm, "LN_COBYLA");
  s.max_evaluations = 80;
  progress_log log = {0, 0, 0.0, 0.0};
  s.progress = log_progress;
  s.progress_user = &log;
  eqtune_optimizer_outcome out;
  TEST_COND("optimize", eqtune_optimize(d, &an, &s, &out, &err) == EQTUNE_OK);
  printf("  named: %zu evaluations, %zu progress calls, best %.9g\n", out.evaluations, log.calls, out.best.value);
  TEST_COND("one progress call per evaluation", log.calls == out.evaluations && log.out_of_order == 0);
  TEST_COND("both stages ran within the budget", out.evaluations > 1 && out.evaluations <= 80 &&
                                                     strstr(out.stages, "; ") != NULL);
  TEST_COND("the best value never rises", log.worst_rise <= 0.0);
  CHECK_CLOSE(log.last_best, out.best.value, 0.0, 0.0, "the last progress is the outcome's best");
  CHECK_CLOSE(objective_at(d, &an, out.best.x, &s.objective), out.best.value, 1e-12, 0.0,
              "the best value is the objective at the best design");
  eqtune_optimizer_outcome_free(&out);
  eqtune_design_destroy(d);
}

static void test_layout_2d(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[0].length_m = 2.0;
  eq[1].length_m = 3.0;
  eq[2].length_m = 2.0;
  eqtune_variable_spec vars[2] = {{"eq1.position_m", 13.5, 20.5}, {"eq3.position_m", 4.5, 11.5}};
  eqtune_design *d;
  TEST_COND("design", eqtune_design_create(&v, 2, vars, &d, NULL) == EQTUNE_OK);
  eqtune_analysis an = coarse();
  eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
  const double keep[2][2] = {{1.9, 5.1}, {19.9, 23.1}};
  s.constraints.min_gap_m = 0.5;
  s.constraints.balance_tolerance_m = 0.3;
  s.constraints.keep_out_count = 2;
  s.constraints.keep_out_m = keep;
  s.max_evaluations = 500;
  const size_t nc = eqtune_constraint_count(&s.constraints, 3);
  eqtune_constraint_value *cv = malloc(nc * sizeof *cv);
  /* brute force over feasible grid points at 0.25 m */
  double best = INFINITY, bx[2] = {NAN, NAN};
  for (double a = 13.5; a <= 20.5 + 1e-9; a += 0.25)
    for (double b = 4.5; b <= 11.5 + 1e-9; b += 0.25) {
      double x[2] = {a, b};
      eqtune_vehicle w;
      eqtune_equipment weq[3];
      eqtune_design_apply(d, x, &w, weq);
      eqtune_constraints_eval(&s.constraints, &w, cv);
      if (!eqtune_constraints_satisfied(nc, cv)) continue;
      const double val = objective_at(d, &an, x, &s.objective);
      if (val < best) { best = val; bx[0] = a; bx[1] = b; }
    }
  eqtune_optimizer_outcome out;
  eqtune_error err;
  TEST_COND("optimize 2-D", eqtune_optimize(d, &an, &s, &out, &err) == EQTUNE_OK);
  printf("  2-D layout: grid best %.6g at (%.2f, %.2f); optimiser %.6g at (%.3f, %.3f), %zu evaluations\n",
         best, bx[0], bx[1], out.best.value, out.best.x[0], out.best.x[1], out.evaluations);
  /* the grid's resolution: the optimum may sit between grid points, never much above */
  TEST_COND("2-D optimum within 0.5 % of the best feasible grid point or better",
            out.best.value <= best * 1.005);
  /* independent re-check of the reported design */
  eqtune_vehicle w;
  eqtune_equipment weq[3];
  eqtune_design_apply(d, out.best.x, &w, weq);
  eqtune_constraints_eval(&s.constraints, &w, cv);
  TEST_COND("reported design satisfies every constraint", out.best.feasible && eqtune_constraints_satisfied(nc, cv));
  double m = 0, mx = 0;
  for (int j = 0; j < 3; j++) { m += weq[j].mass_kg; mx += weq[j].mass_kg * weq[j].position_m; }
  /* lengths hold to the stated tolerance 1e-9 * max(1, L) = 2.5e-8 m (docs/constraints.md) */
  TEST_COND("balance re-checked by hand", fabs(mx / m - 12.5) <= 0.3 + 2.5e-8);
  for (int j = 0; j < 3; j++)
    for (int k = 0; k < 2; k++)
      TEST_COND("keep-out re-checked by hand", weq[j].position_m + 0.5 * weq[j].length_m <= keep[k][0] + 2.5e-8 ||
                                                 weq[j].position_m - 0.5 * weq[j].length_m >= keep[k][1] - 2.5e-8);
  for (size_t a = 0; a < out.alternative_count; a++) {
    eqtune_design_apply(d, out.alternatives[a].x, &w, weq);
    eqtune_constraints_eval(&s.constraints, &w, cv);
    TEST_COND("alternatives are feasible and not better than the best",
              eqtune_constraints_satisfied(nc, cv) && out.alternatives[a].value >= out.best.value);
  }
  /* same seed, same answer (bit for bit) */
  eqtune_optimizer_outcome again;
  eqtune_optimize(d, &an, &s, &again, NULL);
  TEST_COND("same seed gives the same design", memcmp(again.best.x, out.best.x, 2 * sizeof(double)) == 0 &&
                                                   again.best.value == out.best.value &&
                                                   again.evaluations == out.evaluations);
  eqtune_optimizer_outcome_free(&again);
  eqtune_optimizer_outcome_free(&out);
  free(cv);
  eqtune_design_destroy(d);
}

static void test_algorithms(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[0].length_m = eq[2].length_m = 1.0;
  eqtune_variable_spec vars[2] = {{"eq1.position_m", 14.0, 18.0}, {"eq1,eq3.frequency_Hz", 6.0, 11.0}};
  eqtune_design *d;
  eqtune_design_create(&v, 2, vars, &d, NULL);
  eqtune_analysis an = coarse();
  an.step_Hz = 0.2;
  const char *ok[] = {"GN_ISRES", "GN_DIRECT", "GN_DIRECT_L", "GN_DIRECT_L_RAND", "GN_ORIG_DIRECT",
                      "GN_ORIG_DIRECT_L", "GN_CRS2_LM", "GN_MLSL", "GN_MLSL_LDS", "GN_ESCH",
                      "LN_COBYLA", "LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD", "LN_PRAXIS",
                      "LN_NEWUOA_BOUND", "AUGLAG", "LN_AUGLAG"};
  for (size_t i = 0; i < sizeof ok / sizeof *ok; i++) {
    eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
    s.constraints.min_gap_m = 0.3;
    snprintf(s.global_algorithm, sizeof s.global_algorithm, "%s", ok[i]);
    s.local_algorithm[0] = '\0';
    s.max_evaluations = 40;
    eqtune_optimizer_outcome out;
    eqtune_error err;
    const eqtune_status st = eqtune_optimize(d, &an, &s, &out, &err);
    char descr[128];
    snprintf(descr, sizeof descr, "%s runs within its budget and finds a feasible design", ok[i]);
    TEST_COND(descr, st == EQTUNE_OK && out.best.feasible && out.evaluations <= 40);
    if (st != EQTUNE_OK) printf("  %s: %s\n", ok[i], err.msg);
    if (st == EQTUNE_OK) eqtune_optimizer_outcome_free(&out);
  }
  const char *refused[] = {"LD_MMA", "GN_AGS", "NO_SUCH"};
  for (size_t i = 0; i < 3; i++) {
    eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
    snprintf(s.global_algorithm, sizeof s.global_algorithm, "%s", refused[i]);
    eqtune_optimizer_outcome out;
    eqtune_error err;
    TEST_COND("unusable algorithm refused with a reason",
              eqtune_optimize(d, &an, &s, &out, &err) == EQTUNE_EINVAL && strstr(err.msg, refused[i]));
  }
  eqtune_design_destroy(d);
}

static void test_design(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[2].mount = EQTUNE_MOUNT_RIGID;
  eqtune_design *d;
  eqtune_error err;
  eqtune_variable_spec star = {"*.frequency_Hz", 5, 12};
  TEST_COND("* takes only the units that have the parameter",
            eqtune_design_create(&v, 1, &star, &d, &err) == EQTUNE_OK);
  size_t n;
  const size_t *u = eqtune_design_units(d, 0, &n);
  TEST_COND("two elastic units", n == 2 && u[0] == 0 && u[1] == 1);
  double x = 9.5;
  eqtune_vehicle w;
  eqtune_equipment weq[3];
  eqtune_design_apply(d, &x, &w, weq);
  TEST_COND("apply sets both, leaves the base alone",
            weq[0].frequency_Hz == 9.5 && weq[1].frequency_Hz == 9.5 && eq[0].frequency_Hz == 8.0);
  eqtune_design_destroy(d);
  eqtune_variable_spec bad[] = {{"eq9.position_m", 0, 1}, {"eq3.frequency_Hz", 5, 9},
                                {"eq1.stiffness", 0, 1}, {"eq1,eq1.mass_kg", 1, 2}, {"eq1.mass_kg", 2, 1}};
  for (int i = 0; i < 5; i++) {
    eqtune_design *dd = NULL;
    TEST_COND("bad target refused, naming it",
              eqtune_design_create(&v, 1, &bad[i], &dd, &err) == EQTUNE_EINVAL && !dd &&
                  strstr(err.msg, bad[i].target));
  }
}

int main(void) {
  test_design();
  test_tune_1d();
  test_named_progress();
  test_layout_2d();
  test_algorithms();
  return test_report();
}
