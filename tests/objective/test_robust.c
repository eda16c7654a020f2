/* Operating cases, scatter and robust values (include/eqtune/robust.h, interface spec §5),
 * each against an independent computation: the case vehicles against the file's values times
 * the factors written out here, the Latin hypercube against its definition (one sample per
 * stratum, recovered through the normal CDF by erfc), the statistics against closed forms, the
 * robust evaluation against eqtune_objective_evaluate of the same vehicles, threads against
 * the serial run. NumPy's statistics on the same samples: tests/cli/robust_test.py. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/config.h"
#include "eqtune/objective.h"
#include "eqtune/robust.h"
#include "test_util.h"
#include "objective/objective_internal.h"

#define DATA EQTUNE_TEST_DATA_DIR
#define PROBLEMS SOURCE_DIR "/problems"

static eqtune_problem *load(const char *path, size_t n, const char *const *sets) {
  eqtune_problem *p = NULL;
  eqtune_error err;
  if (eqtune_problem_load(path, n, sets, &p, &err) != EQTUNE_OK) {
    printf("  %s\n", err.msg);
    return NULL;
  }
  return p;
}

static const eqtune_equipment *unit(const eqtune_vehicle *v, const char *name) {
  for (size_t i = 0; i < v->equipment_count; i++)
    if (strcmp(v->equipment[i].name, name) == 0) return &v->equipment[i];
  return NULL;
}

static void test_cases_read(void) {
  eqtune_problem *p = load(DATA "/good/robust-cases.cfg", 0, NULL);
  TEST_COND("robust-cases.cfg loads", p != NULL);
  if (!p) return;
  TEST_COND("three cases", p->has_cases && p->case_count == 3);
  TEST_COND("optimize.cases = mean", p->cases_mean == 1);
  const eqtune_vehicle *v0 = &p->vehicle;
  const eqtune_vehicle *tare = &p->cases[0].vehicle, *laden = &p->cases[1].vehicle, *fast = &p->cases[2].vehicle;
  TEST_COND("tare is the file's vehicle", tare->body.mass_kg == v0->body.mass_kg &&
                                              unit(tare, "eq1")->mass_kg == unit(v0, "eq1")->mass_kg);
  TEST_COND("laden: body.mass_kg*=1.2", laden->body.mass_kg == v0->body.mass_kg * 1.2);
  TEST_COND("laden: equipment.*.mass_kg*=1.1 on both units",
            unit(laden, "eq1")->mass_kg == unit(v0, "eq1")->mass_kg * 1.1 &&
                unit(laden, "eq2")->mass_kg == unit(v0, "eq2")->mass_kg * 1.1);
  TEST_COND("the file's own units are untouched", unit(v0, "eq1")->mass_kg == 1000.0);
  TEST_COND("weights 1, 3, 0.5", p->cases[0].weight == 1.0 && p->cases[1].weight == 3.0 && p->cases[2].weight == 0.5);
  TEST_COND("fast: a travelling excitation at 300 km/h",
            !fast->excitation.coherent && fast->excitation.speed_kmh == 300.0 && v0->excitation.coherent);
  TEST_COND("fast: entries in order (=31000 then *=1.5)", fast->body.mass_kg == 31000.0 * 1.5);
  TEST_COND("fast: eq1.frequency_Hz = 9.5", unit(fast, "eq1")->frequency_Hz == 9.5);
  /* the resolved set lists: the last value of each key, each unit named */
  const eqtune_case_sets *ls = &p->case_sets[1], *fs = &p->case_sets[2];
  TEST_COND("laden's set: body.mass_kg=36000, then each unit's mass",
            ls->count == 3 && strcmp(ls->entries[0], "body.mass_kg=36000") == 0 &&
                strcmp(ls->entries[1], "equipment.eq1.mass_kg=1100") == 0 &&
                strcmp(ls->entries[2], "equipment.eq2.mass_kg=5500") == 0);
  TEST_COND("fast's set: body.mass_kg once, with its final value",
            fs->count == 3 && strcmp(fs->entries[0], "excitation.speed_kmh=300") == 0 &&
                strcmp(fs->entries[2], "body.mass_kg=46500") == 0);
  TEST_COND("tare's set is empty", p->case_sets[0].count == 0);
  /* scatter: the shared mass draw is one column for both units */
  const eqtune_scatter_spec *s = &p->scatter;
  TEST_COND("scatter: 40 samples, seed 7, mean+2std", p->has_scatter && s->samples == 40 && s->seed == 7 &&
                                                           p->statistic.kind == EQTUNE_STAT_MEAN_KSTD && p->statistic.k == 2.0);
  TEST_COND("four concrete parameters over three draws", s->param_count == 4 && s->draw_count == 3);
  if (s->param_count == 4) {
    TEST_COND("keys in the file's order", strcmp(s->params[0].key, "equipment.eq1.mass_kg") == 0 &&
                                              strcmp(s->params[1].key, "equipment.eq2.mass_kg") == 0 &&
                                              strcmp(s->params[2].key, "equipment.eq1.frequency_Hz") == 0 &&
                                              strcmp(s->params[3].key, "body.bending_stiffness_Nm2") == 0);
    TEST_COND("shared = true: one draw", s->params[0].draw == s->params[1].draw);
    TEST_COND("the other parameters draw their own", s->params[2].draw != s->params[0].draw &&
                                                        s->params[3].draw != s->params[2].draw);
  }
  eqtune_problem_destroy(p);

  /* a file without the sections: one nominal case, no scatter */
  p = load(PROBLEMS "/paper-tune.cfg", 0, NULL);
  TEST_COND("paper-tune.cfg: one case \"nominal\", no scatter",
            p && !p->has_cases && p->case_count == 1 && strcmp(p->cases[0].name, "nominal") == 0 &&
                !p->has_scatter && p->cases[0].vehicle.body.mass_kg == p->vehicle.body.mass_kg);
  eqtune_problem_destroy(p);
  /* --set applies before the cases: a case multiplies the overridden value */
  const char *set[] = {"body.mass_kg=32000"};
  p = load(PROBLEMS "/paper-robust.cfg", 1, set);
  TEST_COND("--set before the cases: laden = 36000 (=VALUE), tare = 32000",
            p && p->cases[0].vehicle.body.mass_kg == 32000.0 && p->cases[1].vehicle.body.mass_kg == 36000.0);
  eqtune_problem_destroy(p);
}

static double std_normal_cdf(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

static void test_latin_hypercube(void) {
  enum { N = 200 };
  const eqtune_scatter_draw draws[] = {{EQTUNE_SCATTER_UNIFORM, 0.1}, {EQTUNE_SCATTER_NORMAL, 0.08},
                                       {EQTUNE_SCATTER_NORMAL, 0.2}};
  const eqtune_scatter_spec s = {N, 3, 3, draws, 0, NULL};
  double *f = malloc(N * 3 * sizeof *f), *g = malloc(N * 3 * sizeof *g);
  eqtune_error err;
  TEST_COND("factors", eqtune_scatter_factors(&s, f, &err) == EQTUNE_OK);
  const double plo = std_normal_cdf(-3.0), phi = std_normal_cdf(3.0);
  for (size_t j = 0; j < 3; j++) {
    int seen[N] = {0}, in_range = 1;
    for (size_t i = 0; i < N; i++) {
      const double r = draws[j].relative, z = (f[i * 3 + j] - 1.0) / r;
      double u;
      if (draws[j].distribution == EQTUNE_SCATTER_UNIFORM) {
        in_range &= fabs(z) <= 1.0;
        u = (z + 1.0) / 2.0;
      } else {
        in_range &= fabs(z) <= 3.0 + 1e-12;
        u = (std_normal_cdf(z) - plo) / (phi - plo);
      }
      /* the stratum, allowing for the rounding of a point that lies on its boundary */
      const double k = u * N;
      const long lo = (long)floor(k + 1e-9), hi = (long)floor(k - 1e-9);
      if (lo >= 0 && lo < N && (lo == hi || !seen[lo])) seen[lo]++;
      else if (hi >= 0 && hi < N) seen[hi]++;
    }
    int once = 1;
    for (size_t k = 0; k < N; k++) once &= seen[k] == 1;
    char d[120];
    snprintf(d, sizeof d, "draw %zu: every factor within its range", j);
    TEST_COND(d, in_range);
    snprintf(d, sizeof d, "draw %zu: one sample in each of the %d strata (Latin hypercube)", j, N);
    TEST_COND(d, once);
  }
  /* a truncated normal's moments: mean 0, variance 1 - 6 phi(3) / (2 Phi(3) - 1) = 0.97333 */
  double m = 0.0, v = 0.0;
  for (size_t i = 0; i < N; i++) m += (f[i * 3 + 1] - 1.0) / 0.08;
  m /= N;
  for (size_t i = 0; i < N; i++) v += pow((f[i * 3 + 1] - 1.0) / 0.08 - m, 2);
  v /= N - 1;
  const double var_tn = 1.0 - 6.0 * exp(-4.5) / sqrt(2.0 * 3.14159265358979323846) / (phi - plo);
  CHECK_CLOSE(m, 0.0, 0.0, 0.01, "normal draw: mean of z (stratified: error far below 1/sqrt(N))");
  CHECK_CLOSE(v, var_tn, 0.02, 0.0, "normal draw: variance of z against the truncated normal's");
  TEST_COND("the same seed gives the same factors", eqtune_scatter_factors(&s, g, &err) == EQTUNE_OK &&
                                                        memcmp(f, g, N * 3 * sizeof *f) == 0);
  const eqtune_scatter_spec s2 = {N, 4, 3, draws, 0, NULL};
  TEST_COND("another seed gives other factors", eqtune_scatter_factors(&s2, g, &err) == EQTUNE_OK &&
                                                    memcmp(f, g, N * 3 * sizeof *f) != 0);
  const eqtune_scatter_draw zero[] = {{EQTUNE_SCATTER_NORMAL, 0.0}, {EQTUNE_SCATTER_UNIFORM, 0.0}};
  const eqtune_scatter_spec sz = {N, 1, 2, zero, 0, NULL};
  int ones = eqtune_scatter_factors(&sz, g, &err) == EQTUNE_OK;
  for (size_t i = 0; i < 2 * N; i++) ones &= g[i] == 1.0;
  TEST_COND("relative = 0: every factor exactly 1", ones);
  free(f);
  free(g);
}

static void test_statistics(void) {
  const double x[] = {4.0, 1.0, 3.0, 2.0};
  double scratch[8];
  eqtune_statistic s;
  TEST_COND("names parse", eqtune_statistic_parse("p90", &s) && s.kind == EQTUNE_STAT_QUANTILE && s.q == 0.9);
  TEST_COND("unknown names do not", !eqtune_statistic_parse("p97", &s) && !eqtune_statistic_parse("mean+4std", &s));
  eqtune_statistic_parse("mean", &s);
  TEST_COND("mean of 1..4 = 2.5", eqtune_statistic_value(&s, x, 4, scratch) == 2.5);
  eqtune_statistic_parse("max", &s);
  TEST_COND("max of 1..4 = 4", eqtune_statistic_value(&s, x, 4, scratch) == 4.0);
  eqtune_statistic_parse("p50", &s);
  TEST_COND("p50 of 1..4 = 2.5 (between the middle order statistics)", eqtune_statistic_value(&s, x, 4, scratch) == 2.5);
  eqtune_statistic_parse("p90", &s);
  CHECK_CLOSE(eqtune_statistic_value(&s, x, 4, scratch), 3.7, 1e-15, 0.0, "p90 of 1..4: index 2.7 -> 3.7");
  eqtune_statistic_parse("mean+2std", &s);
  CHECK_CLOSE(eqtune_statistic_value(&s, x, 4, scratch), 2.5 + 2.0 * sqrt(5.0 / 3.0), 1e-15, 0.0,
              "mean+2std of 1..4: sample variance 5/3 (n - 1)");
  const double same[] = {0.3, 0.3, 0.3};
  eqtune_statistic_parse("mean+3std", &s);
  TEST_COND("equal values: mean+3std is the value exactly", eqtune_statistic_value(&s, same, 3, scratch) == 0.3);
  eqtune_statistic_parse("mean", &s);
  TEST_COND("equal values: the mean is the value exactly", eqtune_statistic_value(&s, same, 3, scratch) == 0.3);
  /* Spearman against 1 - 6 sum d^2 / (n (n^2 - 1)) (no ties) and a case with ties by hand */
  const double a[] = {1, 2, 3, 4, 5}, b[] = {2, 1, 4, 3, 5}, c[] = {5, 4, 3, 2, 1};
  double sc[20];
  size_t idx[5];
  CHECK_CLOSE(eqtune_spearman(a, b, 5, sc, idx), 1.0 - 6.0 * 4.0 / (5.0 * 24.0), 1e-14, 0.0, "spearman, no ties");
  CHECK_CLOSE(eqtune_spearman(a, c, 5, sc, idx), -1.0, 1e-14, 0.0, "spearman, reversed");
  const double t[] = {1, 1, 2, 3, 3};
  /* ranks of t: 1.5 1.5 3 4.5 4.5, of a: 1..5; Pearson of the ranks = 9 / sqrt(10 * 9) */
  CHECK_CLOSE(eqtune_spearman(a, t, 5, sc, idx), 9.0 / sqrt(10.0 * 9.0), 1e-14, 0.0, "spearman with ties");
  TEST_COND("spearman of a constant is NAN", isnan(eqtune_spearman(a, same, 3, sc, idx)));
}

/* Every kind's value of `v` by eqtune_objective_evaluate, one kind at a time. */
static int nominal_of(const eqtune_vehicle *v, const eqtune_analysis *an, const eqtune_objective_spec *base,
                      double *out, int comfort) {
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
    const eqtune_objective_kind_info *info = eqtune_objective_kind_info_of((eqtune_objective_kind)k);
    out[k] = NAN;
    if ((info->needs & EQTUNE_NEEDS_COMFORT) && !comfort) continue;
    eqtune_objective_spec s = *base;
    s.kind = (eqtune_objective_kind)k;
    eqtune_error err;
    if (eqtune_objective_evaluate(v, an, &s, &out[k], NULL, &err) != EQTUNE_OK) {
      printf("  %s\n", err.msg);
      return 0;
    }
  }
  return 1;
}

static int same_bits(const double *a, const double *b, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!(a[i] == b[i] || (isnan(a[i]) && isnan(b[i])))) return 0;
  return 1;
}

/* Zero scatter and one case: robust = nominal bit for bit, and both equal the objective's
 * own evaluation of each kind; with the comfort kinds on a problem with a track. */
static void test_zero_scatter(const char *path, int comfort) {
  eqtune_problem *p = load(path, 0, NULL);
  char d[300];
  snprintf(d, sizeof d, "%s loads", path);
  TEST_COND(d, p != NULL);
  if (!p) return;
  eqtune_objective_spec obj = {EQTUNE_OBJECTIVE_WEIGHTED, {0.7, 1.3}, NULL, NULL, 0, NULL};
  if (comfort) {
    obj.track = &p->track;
    obj.comfort = &p->comfort;
  }
  const eqtune_scatter_draw zero[] = {{EQTUNE_SCATTER_NORMAL, 0.0}, {EQTUNE_SCATTER_UNIFORM, 0.0}};
  const eqtune_scatter_param params[] = {{"equipment.eq1.frequency_Hz", EQTUNE_FIELD_UNIT_FREQUENCY, 0, 0},
                                         {"body.mass_kg", EQTUNE_FIELD_BODY_MASS, 0, 1}};
  const eqtune_scatter_spec sc = {3, 1, 2, zero, 2, params};
  static const char *const stats[] = {"mean", "max", "p50", "p95", "mean+3std"};
  double want[EQTUNE_OBJECTIVE_COUNT];
  TEST_COND("nominal by eqtune_objective_evaluate", nominal_of(&p->cases[0].vehicle, &p->analysis, &obj, want, comfort));
  for (size_t si = 0; si < sizeof stats / sizeof stats[0]; si++) {
    eqtune_robust_spec rs = {1, p->cases, 0, &sc, {0}, &p->analysis, &obj, 1, NULL};
    eqtune_statistic_parse(stats[si], &rs.statistic);
    eqtune_robust_result *r = NULL;
    eqtune_error err;
    const int ok = eqtune_robust_evaluate(&rs, NULL, NULL, &r, &err) == EQTUNE_OK;
    snprintf(d, sizeof d, "%s, zero scatter, %s: evaluates", path, stats[si]);
    TEST_COND(d, ok);
    if (!ok) {
      printf("  %s\n", err.msg);
      continue;
    }
    snprintf(d, sizeof d, "%s, zero scatter, %s: nominal = eqtune_objective_evaluate, every kind, bit for bit", path, stats[si]);
    TEST_COND(d, same_bits(r->cases[0].nominal, want, EQTUNE_OBJECTIVE_COUNT));
    snprintf(d, sizeof d, "%s, zero scatter, %s: robust = nominal, every kind, bit for bit", path, stats[si]);
    TEST_COND(d, same_bits(r->cases[0].robust, want, EQTUNE_OBJECTIVE_COUNT));
    snprintf(d, sizeof d, "%s, zero scatter, %s: the value is the weighted kind's nominal", path, stats[si]);
    TEST_COND(d, r->value == want[EQTUNE_OBJECTIVE_WEIGHTED]);
    snprintf(d, sizeof d, "%s: the comfort kinds %s", path, comfort ? "computed" : "absent (NAN)");
    TEST_COND(d, comfort ? r->has_comfort && isfinite(r->cases[0].nominal[EQTUNE_OBJECTIVE_SPERLING_MAX])
                         : !r->has_comfort && isnan(r->cases[0].nominal[EQTUNE_OBJECTIVE_SPERLING_MAX]));
    eqtune_robust_result_destroy(r);
  }
  eqtune_problem_destroy(p);
}

/* A scattered evaluation: each sample against eqtune_objective_evaluate of the vehicle built
 * here from the case and the factors; the statistic and the combination over the cases by
 * hand; 1 and 3 threads alike. */
static void test_scattered(void) {
  eqtune_problem *p = load(DATA "/good/robust-cases.cfg", 0, NULL);
  if (!p) return;
  eqtune_objective_spec obj = {EQTUNE_OBJECTIVE_PEAK1, {1.0, 1.0}, NULL, NULL, 0, NULL};
  eqtune_robust_spec rs = {p->case_count, p->cases, p->cases_mean, &p->scatter, p->statistic, &p->analysis, &obj, 1, NULL};
  eqtune_robust_result *r = NULL, *r3 = NULL;
  eqtune_error err;
  TEST_COND("robust-cases.cfg evaluates", eqtune_robust_evaluate(&rs, NULL, NULL, &r, &err) == EQTUNE_OK);
  rs.threads = 3;
  TEST_COND("and on 3 threads", eqtune_robust_evaluate(&rs, NULL, NULL, &r3, &err) == EQTUNE_OK);
  if (!r || !r3) {
    eqtune_robust_result_destroy(r);
    eqtune_robust_result_destroy(r3);
    eqtune_problem_destroy(p);
    return;
  }
  const size_t n = r->samples, K = EQTUNE_OBJECTIVE_COUNT;
  int threads_same = r->value == r3->value && memcmp(r->factors, r3->factors, n * r->draw_count * sizeof(double)) == 0;
  for (size_t c = 0; c < r->case_count; c++)
    threads_same &= same_bits(r->cases[c].values, r3->cases[c].values, n * K) &&
                    same_bits(r->cases[c].robust, r3->cases[c].robust, K);
  TEST_COND("3 threads give the serial values bit for bit", threads_same);
  /* samples 0, 17 and 39 of every case, rebuilt by hand */
  const size_t picks[] = {0, 17, 39};
  for (size_t c = 0; c < r->case_count; c++)
    for (size_t pi = 0; pi < 3; pi++) {
      const size_t i = picks[pi];
      const double *f = &r->factors[i * r->draw_count];
      eqtune_equipment eq[2];
      eqtune_vehicle v = p->cases[c].vehicle;
      memcpy(eq, v.equipment, 2 * sizeof *eq);
      v.equipment = eq;
      eq[0].mass_kg *= f[0];
      eq[1].mass_kg *= f[0]; /* shared */
      eq[0].frequency_Hz *= f[1];
      v.body.bending_stiffness_Nm2 *= f[2];
      double want[EQTUNE_OBJECTIVE_COUNT];
      char d[200];
      snprintf(d, sizeof d, "case %zu sample %zu: every kind equals eqtune_objective_evaluate of the vehicle built by hand", c, i);
      TEST_COND(d, nominal_of(&v, &p->analysis, &obj, want, 0) && same_bits(&r->cases[c].values[i * K], want, K));
    }
  /* mean+2std of peak1 by hand (two-pass, plain sums), and the weighted mean of the cases */
  double num = 0.0, den = 0.0;
  for (size_t c = 0; c < r->case_count; c++) {
    double m = 0.0, v = 0.0;
    for (size_t i = 0; i < n; i++) m += r->cases[c].values[i * K + EQTUNE_OBJECTIVE_PEAK1];
    m /= (double)n;
    for (size_t i = 0; i < n; i++) v += pow(r->cases[c].values[i * K + EQTUNE_OBJECTIVE_PEAK1] - m, 2);
    const double want = m + 2.0 * sqrt(v / (double)(n - 1));
    CHECK_CLOSE(r->cases[c].robust[EQTUNE_OBJECTIVE_PEAK1], want, 1e-13, 0.0, "case %zu: mean+2std of peak1", c);
    num += p->cases[c].weight * r->cases[c].robust[EQTUNE_OBJECTIVE_PEAK1];
    den += p->cases[c].weight;
  }
  CHECK_CLOSE(r->value, num / den, 1e-15, 0.0, "optimize.cases = mean: the weighted mean over the cases");
  /* the worst case */
  rs.cases_mean = 0;
  rs.threads = 1;
  eqtune_robust_result *rw = NULL;
  if (eqtune_robust_evaluate(&rs, NULL, NULL, &rw, &err) == EQTUNE_OK) {
    double worst = -INFINITY;
    for (size_t c = 0; c < rw->case_count; c++) worst = fmax(worst, rw->cases[c].robust[EQTUNE_OBJECTIVE_PEAK1]);
    TEST_COND("optimize.cases = max: the worst case", rw->value == worst);
  }
  eqtune_robust_result_destroy(rw);
  eqtune_robust_result_destroy(r);
  eqtune_robust_result_destroy(r3);
  eqtune_problem_destroy(p);
}

/* Mounts stated by stiffness and damping coefficient: a case multiplies the stated numbers
 * (equipment.*. skips the units that state the other form), the scatter multiplies the
 * stated stiffness, and a sample equals eqtune_objective_evaluate of the vehicle built by hand. */
static void test_stated_forms(void) {
  eqtune_problem *p = load(DATA "/good/robust-stiffness.cfg", 0, NULL);
  TEST_COND("robust-stiffness.cfg loads", p != NULL);
  if (!p) return;
  const eqtune_vehicle *v0 = &p->vehicle, *cold = &p->cases[1].vehicle;
  TEST_COND("cold: eq1's frequency times 1.15", unit(cold, "eq1")->frequency_Hz == unit(v0, "eq1")->frequency_Hz * 1.15);
  TEST_COND("cold: eq2's stiffness times 1.3225, its spring still stated by stiffness",
            unit(cold, "eq2")->stiffness_N_m == unit(v0, "eq2")->stiffness_N_m * 1.3225 &&
                unit(cold, "eq2")->spring == EQTUNE_SPRING_BY_STIFFNESS);
  TEST_COND("cold: eq2's damping coefficient times 1.5", unit(cold, "eq2")->damping_Ns_m == unit(v0, "eq2")->damping_Ns_m * 1.5);
  TEST_COND("cold: eq1's damping ratio untouched (equipment.*.damping_Ns_m: the units that state it)",
            unit(cold, "eq1")->damping_ratio == unit(v0, "eq1")->damping_ratio);
  const eqtune_case_sets *cs = &p->case_sets[1];
  TEST_COND("cold's set: eq1.frequency_Hz, eq2.stiffness_N_m, eq2.damping_Ns_m",
            cs->count == 3 && strncmp(cs->entries[0], "equipment.eq1.frequency_Hz=", 27) == 0 &&
                strncmp(cs->entries[1], "equipment.eq2.stiffness_N_m=", 28) == 0 &&
                strncmp(cs->entries[2], "equipment.eq2.damping_Ns_m=", 27) == 0);
  TEST_COND("scatter: eq2.stiffness_N_m multiplies the stiffness field",
            p->scatter.param_count == 5 && strcmp(p->scatter.params[0].key, "equipment.eq2.stiffness_N_m") == 0 &&
                p->scatter.params[0].field == EQTUNE_FIELD_UNIT_STIFFNESS);
  eqtune_objective_spec obj = {EQTUNE_OBJECTIVE_ENVELOPE_MAX, {1.0, 1.0}, NULL, NULL, 0, NULL};
  eqtune_robust_spec rs = {p->case_count, p->cases, 0, &p->scatter, p->statistic, &p->analysis, &obj, 2, NULL};
  eqtune_robust_result *r = NULL;
  eqtune_error err;
  if (eqtune_robust_evaluate(&rs, NULL, NULL, &r, &err) != EQTUNE_OK) {
    TEST_COND("robust-stiffness.cfg evaluates", 0);
    printf("  %s\n", err.msg);
    eqtune_problem_destroy(p);
    return;
  }
  for (size_t c = 0; c < 2; c++) {
    const size_t i = 5;
    const double *f = &r->factors[i * r->draw_count];
    eqtune_equipment eq[3];
    eqtune_vehicle v = p->cases[c].vehicle;
    memcpy(eq, v.equipment, 3 * sizeof *eq);
    v.equipment = eq;
    eq[1].stiffness_N_m *= f[0];
    eq[0].frequency_Hz *= f[1];
    eq[0].mass_kg *= f[2];
    eq[1].mass_kg *= f[3];
    eq[2].mass_kg *= f[4];
    double want[EQTUNE_OBJECTIVE_COUNT];
    char d[160];
    snprintf(d, sizeof d, "case %zu sample 5: every kind equals eqtune_objective_evaluate of the vehicle built by hand", c);
    TEST_COND(d, nominal_of(&v, &p->analysis, &obj, want, 0) &&
                     same_bits(&r->cases[c].values[i * EQTUNE_OBJECTIVE_COUNT], want, EQTUNE_OBJECTIVE_COUNT));
  }
  eqtune_robust_result_destroy(r);
  eqtune_problem_destroy(p);
}

/* optimize.robust: a design reaches the cases through eqtune_objective_robust (the fields its
 * vehicle changes), against the same problem loaded with the design's values as --set (its
 * cases then made by the reader, evaluated as given); and eqtune_objective_evaluate and
 * eqtune_objective_value_of give the robust values. */
static void test_robust_objective(void) {
  static const char *const base_sets[] = {"optimize.robust=true", "scatter.samples=4", "analysis.step_Hz=0.05",
                                          "analysis.response_step_m=0.5"};
  static const char *const design_sets[] = {"optimize.robust=true", "scatter.samples=4", "analysis.step_Hz=0.05",
                                            "analysis.response_step_m=0.5", "equipment.eq1.frequency_Hz=6.1",
                                            "equipment.eq2.frequency_Hz=6.1", "equipment.eq3.frequency_Hz=6.1"};
  eqtune_problem *p = load(PROBLEMS "/paper-robust.cfg", 4, base_sets);
  eqtune_problem *q = load(PROBLEMS "/paper-robust.cfg", 7, design_sets);
  TEST_COND("paper-robust.cfg with optimize.robust loads", p && q && p->robust && q->robust);
  if (!p || !q) {
    eqtune_problem_destroy(p);
    eqtune_problem_destroy(q);
    return;
  }
  /* the design: the problem's vehicle with every frequency at 6.1 Hz, as *.frequency_Hz sets it */
  eqtune_equipment eq[3];
  memcpy(eq, p->vehicle.equipment, sizeof eq);
  for (int u = 0; u < 3; u++) eq[u].frequency_Hz = 6.1;
  eqtune_vehicle design = p->vehicle;
  design.equipment = eq;
  eqtune_objective_evaluation ev;
  eqtune_error err;
  int ok = eqtune_objective_evaluate_all(&design, &p->analysis, NULL, &ev, NULL, 0, NULL, &err) == EQTUNE_OK &&
           eqtune_objective_robust(&p->robust_objective, &design, &ev, &err) == EQTUNE_OK;
  TEST_COND("eqtune_objective_robust evaluates", ok && ev.has_robust);
  eqtune_robust_result *r = NULL;
  ok = ok && eqtune_robust_evaluate(&q->robust_objective.spec, NULL, NULL, &r, &err) == EQTUNE_OK;
  TEST_COND("the --set problem's cases evaluate", ok && r && r->case_count == 2);
  if (ok && r) {
    int same = 1;
    for (int k = 0; k <= EQTUNE_OBJECTIVE_PEAK_MAX; k++) {
      if (k >= EQTUNE_OBJECTIVE_SPERLING_MAX && k <= EQTUNE_OBJECTIVE_WK_RMS_MAX) continue; /* no track */
      /* the worst case, by hand */
      const double a = r->cases[0].robust[k], b = r->cases[1].robust[k];
      const double want = a > b ? a : b;
      if (ev.robust[k] != want) {
        printf("  kind %d: %.17g, expected %.17g\n", k, ev.robust[k], want);
        same = 0;
      }
    }
    TEST_COND("the design's robust values = the --set problem's, worst case by hand, bit for bit", same);
    TEST_COND("the laden case keeps its body mass under the design", q->cases[1].vehicle.body.mass_kg == 36000.0);
    eqtune_objective_spec spec = {EQTUNE_OBJECTIVE_PEAK2, {1.0, 1.0}, NULL, NULL, 0, &p->robust_objective};
    double value = 0.0;
    ok = eqtune_objective_evaluate(&design, &p->analysis, &spec, &value, NULL, &err) == EQTUNE_OK;
    TEST_COND("eqtune_objective_evaluate with .robust: the robust peak2", ok && value == ev.robust[EQTUNE_OBJECTIVE_PEAK2]);
    TEST_COND("eqtune_objective_value_of: the robust value", eqtune_objective_value_of(&spec, &ev) == ev.robust[EQTUNE_OBJECTIVE_PEAK2]);
    spec.robust = NULL;
    ok = eqtune_objective_evaluate(&design, &p->analysis, &spec, &value, NULL, &err) == EQTUNE_OK;
    TEST_COND("without .robust: the nominal peak2, below the robust one", ok && value < ev.robust[EQTUNE_OBJECTIVE_PEAK2]);
  }
  eqtune_robust_result_destroy(r);
  eqtune_problem_destroy(p);
  eqtune_problem_destroy(q);
}

int main(void) {
  test_cases_read();
  test_latin_hypercube();
  test_statistics();
  test_zero_scatter(PROBLEMS "/paper-tune.cfg", 0);
  test_zero_scatter(PROBLEMS "/paper-comfort.cfg", 1);
  test_scattered();
  test_stated_forms();
  test_robust_objective();
  return test_report();
}
