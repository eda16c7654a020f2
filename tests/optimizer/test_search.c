/* The "auto" search (docs/search.md).
 *
 *   test_search          quick checks: 1-D against a grid, the strict budget, thread-count
 *                        independence, max_evaluations near LONG_MAX (the global stage runs),
 *                        budgets above 3000 (restarts), the peak-tracked search (ES_JOB_TRACK)
 *                        against the reference optimum,
 *                        the basin hops (es_hop) from two ends of the search before them
 *   test_search emu [A B [T]]  problems/emu-trailer-layout.cfg, default settings (global =
 *                        "auto"), max_evaluations = 3000 (or $EQTUNE_TEST_EVALS), seeds A-B
 *                        (default 1-5) on T threads, each checked against 0.128937 (0.2 % above
 *                        pagmo2's 0.12868 with 15 000 evaluations)
 *   test_search emu-guard, metro-guard  the ctests: what a search promises at 3000 evaluations,
 *                        over seeds 1-20 (guard)
 *   test_search emu-file the same with the file's own algorithms (GN_ISRES + LN_COBYLA): before
 *   test_search own [S [A B]]  problems/metro-6var.cfg at 3000 evaluations (or S), seeds A-B
 *                        (default 1-5), printed; checked against METRO6_TARGET when that is set
 * Environment EQTUNE_TEST_STEP_HZ overrides the analysis step (to iterate faster; never for
 * the recorded figures).
 */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/objective.h"
#include "eqtune/optimizer.h"
#include "optimizer/search_internal.h"
#include "search_problem.h"
#include "test_util.h"
#include "test_vehicles.h"

/* problems/metro-6var.cfg: 0.5 % above the reference of docs/search.md (set after measuring) */
#ifndef METRO6_TARGET
#define METRO6_TARGET NAN
#endif

static eqtune_analysis coarse(void) {
  eqtune_analysis a = eqtune_analysis_default();
  a.band_Hz[0] = 4.0;
  a.band_Hz[1] = 16.0;
  a.step_Hz = 0.05;
  a.response_step_m = 0.5;
  return a;
}

static void test_1d(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_variable_spec var = {"*.frequency_Hz", 4.0, 14.0};
  eqtune_design *d;
  TEST_COND("1-D design", eqtune_design_create(&v, 1, &var, &d, NULL) == EQTUNE_OK);
  eqtune_analysis an = coarse();
  eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
  TEST_COND("auto is the default", strcmp(s.global_algorithm, "auto") == 0);
  double best = INFINITY, bx = NAN;
  for (double f = 4.0; f <= 14.0 + 1e-9; f += 0.02) {
    eqtune_vehicle w;
    eqtune_equipment weq[3];
    eqtune_design_apply(d, &f, &w, weq);
    double val;
    eqtune_objective_evaluate(&w, &an, &s.objective, &val, NULL, NULL);
    if (val < best) {
      best = val;
      bx = f;
    }
  }
  s.max_evaluations = 120;
  eqtune_optimizer_outcome out;
  eqtune_error err;
  TEST_COND("1-D auto runs", eqtune_optimize(d, &an, &s, &out, &err) == EQTUNE_OK);
  printf("  1-D auto: grid(0.02 Hz, 501 evaluations) %.8g at %.3f Hz; auto %.8g at %.4f Hz, %zu evaluations, "
         "%zu local optima\n  stages: %s\n",
         best, bx, out.best.value, out.best.x[0], out.evaluations, out.local_optimum_count, out.stages);
  TEST_COND("1-D auto at least as good as a 501-point grid", out.best.value <= best * (1 + 1e-9));
  TEST_COND("1-D within budget", out.evaluations <= 120);
  TEST_COND("1-D local optima reported, best first",
            out.local_optimum_count >= 1 && out.local_optima[0].value >= out.best.value &&
                out.local_optimum_distance[0] < 0.05);
  eqtune_optimizer_outcome_free(&out);
  eqtune_design_destroy(d);
}

/* The layout problem of the budget tests: the paper vehicle (eq1 and eq3 2 m long), eq1 and eq3
 * placed and every mount tuned, on the coarse band at 0.1 Hz, units at least 0.5 m apart. */
static eqtune_design *paper_layout(eqtune_analysis *an, eqtune_optimizer_settings *s) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[0].length_m = eq[2].length_m = 2.0;
  eqtune_variable_spec vars[3] = {{"eq1.position_m", 13.5, 20.5}, {"eq3.position_m", 4.5, 11.5},
                                  {"*.frequency_Hz", 6.0, 12.0}};
  eqtune_design *d = NULL;
  TEST_COND("the layout design", eqtune_design_create(&v, 3, vars, &d, NULL) == EQTUNE_OK);
  *an = coarse();
  an->step_Hz = 0.1;
  *s = eqtune_optimizer_settings_default();
  s->constraints.min_gap_m = 0.5;
  return d;
}

/* The width of variable i's range. */
static double span(const eqtune_design *d, size_t i) {
  return eqtune_design_variable(d, i)->max - eqtune_design_variable(d, i)->min;
}

/* a layout problem on the paper vehicle: budget strictness and thread independence */
static void test_budget_threads(void) {
  eqtune_analysis an;
  eqtune_optimizer_settings s;
  eqtune_design *d = paper_layout(&an, &s);
  const double keep[2][2] = {{1.9, 5.1}, {19.9, 23.1}};
  s.constraints.keep_out_count = 2;
  s.constraints.keep_out_m = keep;
  s.objective.kind = EQTUNE_OBJECTIVE_PEAK1;
  const long budgets[] = {1, 2, 7, 57, 301};
  eqtune_optimizer_outcome out[2];
  for (size_t b = 0; b < 5; b++) {
    s.max_evaluations = budgets[b];
    for (int t = 0; t < 2; t++) {
      s.threads = (size_t)t + 1;
      TEST_COND("auto runs", eqtune_optimize(d, &an, &s, &out[t], NULL) == EQTUNE_OK);
      TEST_COND("strict cap", out[t].evaluations <= (size_t)budgets[b]);
    }
    printf("  budget %ld: %zu evaluations, best %.8g (1 thread) / %.8g (2 threads); %zu local optima\n",
           budgets[b], out[0].evaluations, out[0].best.value, out[1].best.value, out[0].local_optimum_count);
    TEST_COND("1 and 2 threads: the same design, bit for bit",
              out[0].evaluations == out[1].evaluations && out[0].best.value == out[1].best.value &&
                  memcmp(out[0].best.x, out[1].best.x, 3 * sizeof(double)) == 0 &&
                  out[0].local_optimum_count == out[1].local_optimum_count &&
                  strcmp(out[0].stages, out[1].stages) == 0);
    if (budgets[b] == 301) printf("  stages: %s\n", out[0].stages);
    eqtune_optimizer_outcome_free(&out[0]);
    eqtune_optimizer_outcome_free(&out[1]);
  }
  eqtune_design_destroy(d);
}

/* Budgets above 3000: the 3000-evaluation search first, then independent searches of 3000
 * (search_restarts.c). For a seed, a larger budget never ends worse than a multiple of 3000
 * below it (6000 vs 3000, 7500 vs 6000), the cap holds, the alternatives stay away from the best
 * and no better than it, and 1 and 2 threads give the same design bit for bit. */
static void test_budget_more(void) {
  eqtune_analysis an;
  eqtune_optimizer_settings s;
  eqtune_design *d = paper_layout(&an, &s);
  s.objective.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  s.alternatives = 3;
  const long budgets[] = {3000, 6000, 7500};
  for (unsigned long seed = 1; seed <= 2; seed++) {
    s.seed = seed;
    double prev = INFINITY;
    for (size_t b = 0; b < 3; b++) {
      eqtune_optimizer_outcome out, out2;
      s.max_evaluations = budgets[b];
      s.threads = 1;
      TEST_COND("auto runs", eqtune_optimize(d, &an, &s, &out, NULL) == EQTUNE_OK);
      printf("  seed %lu, budget %ld: best %.10g, %zu evaluations%s%s\n", seed, budgets[b], out.best.value,
             out.evaluations, b ? "; " : "", b ? out.stages : "");
      TEST_COND("budget: strict cap", out.evaluations <= (size_t)budgets[b]);
      TEST_COND("budget: a larger budget is never worse than a multiple of 3000 below it", out.best.value <= prev);
      if (b > 0) TEST_COND("budget: the searches are named", strstr(out.stages, "independent searches") != NULL);
      int distinct = 1;
      for (size_t a = 0; a < out.alternative_count; a++) {
        double far = 0.0;
        for (size_t i = 0; i < 3; i++)
          far = fmax(far, fabs(out.alternatives[a].x[i] - out.best.x[i]) / span(d, i));
        distinct &= far > 0.05 && out.alternatives[a].value >= out.best.value;
      }
      TEST_COND("budget: alternatives away from the best and not better", distinct);
      if (b == 1) {
        s.threads = 2;
        TEST_COND("auto runs (2 threads)", eqtune_optimize(d, &an, &s, &out2, NULL) == EQTUNE_OK);
        TEST_COND("budget 6000: 1 and 2 threads, the same design bit for bit",
                  out.evaluations == out2.evaluations && out.best.value == out2.best.value &&
                      memcmp(out.best.x, out2.best.x, 3 * sizeof(double)) == 0 && strcmp(out.stages, out2.stages) == 0);
        eqtune_optimizer_outcome_free(&out2);
      }
      prev = out.best.value;
      eqtune_optimizer_outcome_free(&out);
    }
  }
  eqtune_design_destroy(d);
}

typedef struct {
  size_t stop_at;
  size_t seen;
} stop_after;

static int stop_cb(void *user, size_t evaluations, double best) {
  (void)best;
  stop_after *s = user;
  s->seen = evaluations;
  return evaluations >= s->stop_at;
}

/* max_evaluations near LONG_MAX: 4 * n and (int) casts used to wrap and skip the global stage */
static void test_huge_budget(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_variable_spec vars[2] = {{"eq1.position_m", 14.0, 18.0}, {"*.frequency_Hz", 6.0, 11.0}};
  eqtune_design *d;
  eqtune_design_create(&v, 2, vars, &d, NULL);
  eqtune_analysis an = coarse();
  an.step_Hz = 0.2;
  const long huge[] = {LONG_MAX, LONG_MAX - 1, (long)INT_MAX + 5, (long)UINT_MAX + 2};
  const char *algs[] = {"GN_ISRES", "GN_ESCH", "auto"};
  for (size_t a = 0; a < 3; a++)
    for (size_t h = 0; h < 4; h++) {
      eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
      snprintf(s.global_algorithm, sizeof s.global_algorithm, "%s", algs[a]);
      s.max_evaluations = huge[h];
      stop_after sa = {150, 0};
      s.progress = stop_cb;
      s.progress_user = &sa;
      eqtune_optimizer_outcome out;
      eqtune_error err;
      const eqtune_status st = eqtune_optimize(d, &an, &s, &out, &err);
      char descr[160];
      snprintf(descr, sizeof descr, "%s, max_evaluations %ld: the global stage runs until stopped", algs[a], huge[h]);
      const int ran = st == EQTUNE_OK && out.evaluations >= 150 &&
                      (strcmp(algs[a], "auto") == 0 ? strstr(out.stages, "auto") != NULL
                                                    : strstr(out.stages, algs[a]) != NULL);
      TEST_COND(descr, ran);
      if (!ran) printf("  %s: status %d, %zu evaluations, stages \"%s\"\n", descr, (int)st,
                       st == EQTUNE_OK ? out.evaluations : 0, st == EQTUNE_OK ? out.stages : err.msg);
      if (st == EQTUNE_OK) eqtune_optimizer_outcome_free(&out);
    }
  eqtune_design_destroy(d);
}

static void test_local_refused(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_variable_spec var = {"*.frequency_Hz", 4.0, 14.0};
  eqtune_design *d;
  eqtune_design_create(&v, 1, &var, &d, NULL);
  eqtune_analysis an = coarse();
  eqtune_optimizer_settings s = eqtune_optimizer_settings_default();
  snprintf(s.local_algorithm, sizeof s.local_algorithm, "LN_PRAXIS");
  eqtune_optimizer_outcome out;
  eqtune_error err;
  TEST_COND("auto with an unsupported local algorithm is refused, naming it",
            eqtune_optimize(d, &an, &s, &out, &err) == EQTUNE_EINVAL && strstr(err.msg, "LN_PRAXIS"));
  TEST_COND("auto is a known algorithm name", eqtune_algorithm_known("auto"));
  eqtune_design_destroy(d);
}

/* The peak-tracked search (search.c, ES_JOB_TRACK) from a design one job ends at; the result must
 * be the true objective of its design (re-evaluated here through the public API, not the tracked
 * model's value), feasible, within the job's budget and no worse than the start. */
/* The engine's problem and scalarisation for a loaded problem's own objective, for the stage
 * tests (seed 1). */
static void engine_problem(const loaded_problem *lp, size_t threads, es_problem *pb, es_scalar *sc) {
  eqtune_error err;
  TEST_COND("es_problem_init", es_problem_init(pb, lp->design, &lp->pb->analysis, &lp->set.constraints, &err) == EQTUNE_OK);
  pb->seed = 1;
  pb->threads = threads;
  memset(sc, 0, sizeof *sc);
  sc->kind = ES_SCALAR_OBJECTIVE;
  sc->f[0] = lp->set.objective;
}

/* engine_problem, an es_main of `budget` evaluations, and the `count` designs x (row by row)
 * evaluated into it; returns the first one's archive index. */
static size_t engine_with(const loaded_problem *lp, size_t threads, size_t budget, const double *x, size_t count,
                          es_problem *pb, es_main *m, es_scalar *sc) {
  eqtune_error err;
  engine_problem(lp, threads, pb, sc);
  es_main_init(m, pb, budget, &err);
  size_t first = SIZE_MAX;
  for (size_t k = 0; k < count; k++) {
    es_job start = {.kind = ES_JOB_EVAL, .scal = *sc, .x0 = x + k * pb->n, .budget = 1};
    TEST_COND("start evaluates", es_run_jobs(m, &start, 1, &err) == EQTUNE_OK && start.best != SIZE_MAX);
    if (k == 0) first = start.best;
  }
  return first;
}

/* the design's objective by the public API, to check a stage's reported value against */
static double true_value(const loaded_problem *lp, const double *x) {
  eqtune_vehicle v;
  eqtune_equipment eq[16];
  eqtune_design_apply(lp->design, x, &v, eq);
  double truth = NAN;
  eqtune_objective_evaluate(&v, &lp->pb->analysis, &lp->set.objective, &truth, NULL, NULL);
  return truth;
}

static double tracked_from(const char *file, const double *x0, size_t budget, double *x_out) {
  loaded_problem lp;
  if (load_problem(file, &lp)) {
    TEST_COND("problem loads", 0);
    return NAN;
  }
  es_problem pb;
  es_main m;
  es_scalar sc;
  eqtune_error err;
  double value = NAN;
  engine_problem(&lp, 1, &pb, &sc);
  es_main_init(&m, &pb, budget + 1, &err);
  es_job start = {.kind = ES_JOB_EVAL, .scal = sc, .x0 = x0, .budget = 1};
  es_job track = {.kind = ES_JOB_TRACK, .scal = sc, .x0 = x0, .step_frac = 0.01, .budget = budget, .xtol_rel = 1e-10};
  TEST_COND("start evaluates", es_run_jobs(&m, &start, 1, &err) == EQTUNE_OK && start.best != SIZE_MAX);
  TEST_COND("tracked search runs", es_run_jobs(&m, &track, 1, &err) == EQTUNE_OK && track.best != SIZE_MAX);
  if (start.best != SIZE_MAX && track.best != SIZE_MAX) {
    const es_merit m0 = es_merit_of(&pb, &sc, &m.arch.ev[start.best]), m1 = es_merit_of(&pb, &sc, &m.arch.ev[track.best]);
    const size_t n = pb.n;
    memcpy(x_out, es_x(&m.arch, track.best), n * sizeof *x_out);
    TEST_COND("tracked: within its budget", track.used <= budget);
    TEST_COND("tracked: feasible", m1.feasible);
    TEST_COND("tracked: no worse than the start", !es_better(&m0, &m1));
    TEST_COND("tracked: its value is the design's true objective", true_value(&lp, x_out) == m1.value);
    printf("  %s: tracked search %.6f -> %.6f in %zu evaluations\n", file, m0.value, m1.value, track.used);
    value = m1.value;
  }
  es_main_free(&m);
  es_problem_free(&pb);
  unload_problem(&lp);
  return value;
}

static void test_tracked(void) {
  /* emu-trailer-layout: where a 3000-evaluation run of the search before the tracked stage ended
   * (seed 1: 0.128989, 0.24 % above the reference); the reference optimum is pagmo2's 0.12868
   * (15 000 evaluations of DE, CMA-ES, SADE) at 14.54, 9.15, 18.75 m, 7.86, 9.44,
   * 6.99 Hz. Compass search and COBYLA from here do not improve it (docs/search.md). */
  const double emu0[6] = {14.67656975, 9.437210594, 18.17137995, 7.810168943, 9.389754095, 7.1830405};
  double x[8];
  const double v = tracked_from("problems/emu-trailer-layout.cfg", emu0, 400, x);
  TEST_COND("tracked: emu reaches the reference optimum (<= 0.12870)", v <= 0.12870);
  TEST_COND("tracked: emu ends at the reference design (battery at its 18.75 m bound, mount 6.99 Hz)",
            fabs(x[2] - 18.75) < 0.01 && fabs(x[5] - 6.99) < 0.03);
  /* metro-6var (envelope_max, the minimax form) from the problem file's own start design */
  loaded_problem lp;
  if (load_problem("problems/metro-6var.cfg", &lp) == 0) {
    double x0[8];
    eqtune_design_start(lp.design, x0);
    unload_problem(&lp);
    const double vm = tracked_from("problems/metro-6var.cfg", x0, 300, x);
    /* the start design is 0.047763; measured 0.033902 */
    TEST_COND("tracked: metro improves on its start by a fifth", vm < 0.8 * 0.047763);
  }
}


/* One run of an engine stage on 1 or 2 threads: what it reached, and what it spent. */
typedef struct {
  double value, x[8];
  size_t used;
} thread_run;

/* What a stage run from archive design `first` reached at `b`: checked to be feasible and better
 * than the start (`what` names the stage), and recorded in *r with the evaluations spent. */
static es_merit record_run(const es_main *m, const es_problem *pb, const es_scalar *sc, size_t first, size_t b,
                           int improved, const char *what, thread_run *r, es_merit *m0) {
  char descr[96];
  *m0 = es_merit_of(pb, sc, &m->arch.ev[first]);
  const es_merit m1 = es_merit_of(pb, sc, &m->arch.ev[b]);
  snprintf(descr, sizeof descr, "%s: improved, feasible", what);
  TEST_COND(descr, improved && m1.feasible && es_better(&m1, m0));
  r->value = m1.value;
  r->used = m->evaluations;
  memcpy(r->x, es_x(&m->arch, b), pb->n * sizeof(double));
  return m1;
}

static int same_runs(const thread_run r[2], size_t n) {
  return r[0].value == r[1].value && r[0].used == r[1].used && memcmp(r[0].x, r[1].x, n * sizeof(double)) == 0;
}

/* The basin hops (search_hop.c, es_hop) from where the search before them ended, against the
 * reference optima: emu seed 5 (0.133555, battery mount at its 14 Hz bound; the compressor's
 * position and the battery's mount must move together) and metro seed 5 (0.027640, the units in
 * another order than the best known 0.027560: resistor, battery, aux converter). Checked: the
 * reference reached, the budget kept, no worse than the start, the reported value the design's true
 * objective, the same result on 1 and 2 threads, and nothing run when a round does not fit.
 * `count` designs are evaluated first (the first is the best); `refine`: a budget that pays for the
 * refinement of the best and another basin's best before the round, else one round only. Returns
 * the value reached on one thread. */
static double hop_from(const char *file, const double *x0, size_t count, int refine) {
  loaded_problem lp;
  if (load_problem(file, &lp)) {
    TEST_COND("problem loads", 0);
    return NAN;
  }
  thread_run r[2];
  for (int t = 0; t < 2; t++) {
    es_problem pb;
    es_main m;
    es_scalar sc;
    eqtune_error err;
    /* the round's cost depends on the problem only: one round (and the refinement), 10 to spare */
    es_problem_init(&pb, lp.design, &lp.pb->analysis, &lp.set.constraints, &err);
    const size_t cost = es_hop_round_cost(&pb, 1), budget = cost + (refine ? ES_HOP_REFINE_COST : 0) + 10;
    es_problem_free(&pb);
    const size_t first = engine_with(&lp, (size_t)t + 1, budget + count, x0, count, &pb, &m, &sc);
    size_t b = first, rounds = 0, u = 0;
    /* a budget one evaluation short of a round: nothing runs */
    TEST_COND("hop: no round when it does not fit",
              es_hop(&m, &sc, &b, cost - 1, ES_JOB_COBYLA, 1, &rounds, &u, &err) == EQTUNE_OK && rounds == 0 && u == 0 &&
                  b == first);
    TEST_COND("hop runs", es_hop(&m, &sc, &b, budget, ES_JOB_COBYLA, 1, &rounds, &u, &err) == EQTUNE_OK && rounds == 1);
    const es_merit m0 = es_merit_of(&pb, &sc, &m.arch.ev[first]), m1 = es_merit_of(&pb, &sc, &m.arch.ev[b]);
    TEST_COND("hop: within its budget", u <= budget && m.evaluations <= budget + count);
    TEST_COND("hop: feasible and no worse than the start", m1.feasible && !es_better(&m0, &m1));
    memcpy(r[t].x, es_x(&m.arch, b), pb.n * sizeof(double));
    TEST_COND("hop: its value is the design's true objective", true_value(&lp, r[t].x) == m1.value);
    r[t].value = m1.value;
    r[t].used = u;
    if (t == 0)
      printf("  %s: basin hops%s %.6f -> %.6f in %zu evaluations (round cost %zu)\n", file,
             refine ? " with the refinement" : "", m0.value, m1.value, u, cost);
    es_main_free(&m);
    es_problem_free(&pb);
  }
  TEST_COND("hop: 1 and 2 threads give the same design, bit for bit",
            same_runs(r, 6));
  unload_problem(&lp);
  return r[0].value;
}

static void test_hop(void) {
  const double emu0[6] = {14.67151259, 9.7, 18.75, 7.783258477, 9.393331348, 14.0};
  TEST_COND("hop: emu from the 14 Hz battery mount reaches the reference optimum (<= 0.12870)",
            hop_from("problems/emu-trailer-layout.cfg", emu0, 1, 0) <= 0.12870);
  const double metro0[6] = {11.00019321, 8.600193214, 6.600193214, 9.240245737, 9.405229703, 11.78824774};
  TEST_COND("hop: metro from the other unit order reaches the best known 0.027560",
            hop_from("problems/metro-6var.cfg", metro0, 1, 0) <= 0.027565);
  /* emu seed 2 of the search before the refinement: the best after the race (0.13587) and the
   * best design of another basin (0.13793, battery mount 12.9 Hz). A round from the best finds
   * nothing; refined first, the other basin is the better (0.13377 against 0.13587) and the round
   * from it reaches the optimum. */
  const double emu2[12] = {14.961771058578876, 9.248896759157363, 18.0764868181544,
                           8.1119507119094099, 9.5479410394971485, 8.6568598026264869,
                           15.119252800921771, 9.5935992182099366, 18.440556193007865,
                           7.9085475123533477, 9.4383458257581818, 12.856262896239492};
  TEST_COND("hop: emu seed 2, one round from the best: stays in its basin (> 0.1350)",
            hop_from("problems/emu-trailer-layout.cfg", emu2, 2, 0) > 0.1350);
  TEST_COND("hop: emu seed 2, refined first: the other basin reaches the optimum (<= 0.12870)",
            hop_from("problems/emu-trailer-layout.cfg", emu2, 2, 1) <= 0.12870);
}

/* es_refine_basins (search_hop.c), as the auto strategy calls it after the hops: metro-6var seed
 * 2's best when the reserve began (0.029138, the order aux converter, resistor, battery) and the
 * best design of another basin (0.029873). Refining the other (the best left out: skip 1), with
 * the budget of one search, reaches 0.027588, the best known of that order, within 0.2 % of the
 * best known 0.027560; a tracked search from the best itself on the same budget does not. */
static void test_refine(void) {
  loaded_problem lp;
  if (load_problem("problems/metro-6var.cfg", &lp)) {
    TEST_COND("problem loads", 0);
    return;
  }
  const double x[12] = {8.1469785121397926, 12.346978512139959, 10.346978512139959,
                        9.1682645651922829, 12.49444517390887, 9.160392190610553,
                        9.8872050831174825, 7.4872050831287478, 12.087205083183632,
                        9.249389521676223, 8.2463551020387431, 12.347323357900096};
  thread_run r[2];
  for (int t = 0; t < 2; t++) {
    es_problem pb;
    es_main m;
    es_scalar sc;
    eqtune_error err;
    const size_t first = engine_with(&lp, (size_t)t + 1, 2 + ES_LATE_LOCAL, x, 2, &pb, &m, &sc);
    size_t b = first;
    int improved = 0;
    TEST_COND("refine runs", es_refine_basins(&m, &sc, 2, 1, ES_LATE_LOCAL, ES_JOB_TRACK, &b, &improved, &err) == EQTUNE_OK);
    TEST_COND("refine: one search, within its budget", m.evaluations <= 2 + ES_LATE_LOCAL);
    es_merit m0;
    const es_merit m1 = record_run(&m, &pb, &sc, first, b, improved, "refine", &r[t], &m0);
    if (t == 0) printf("  problems/metro-6var.cfg: other basin refined %.6f -> %.6f in %zu evaluations\n", m0.value, m1.value, m.evaluations - 2);
    es_main_free(&m);
    es_problem_free(&pb);
  }
  TEST_COND("refine: metro seed 2's other basin reaches 0.2 % of the best known (<= 0.027615)", r[0].value <= 0.027615);
  TEST_COND("refine: 1 and 2 threads give the same design, bit for bit",
            same_runs(r, 6));
  unload_problem(&lp);
  double xt[6];
  const double own = tracked_from("problems/metro-6var.cfg", x, ES_LATE_LOCAL, xt);
  printf("  problems/metro-6var.cfg: tracked search from the best itself, same budget: %.6f\n", own);
  TEST_COND("refine: the best's own tracked search does not get there (> 0.0285)", own > 0.0285);
}

/* es_permute_mounts (search_hop.c), as the auto strategy calls it after the hops: metro-6var
 * seed 3's end before it (0.029831; the order battery, aux converter, resistor, with
 * the battery and resistor mounts at 10.97 and 8.67 Hz). The best of that order, 0.027588, has them
 * the other way round (8.36 and 12.44 Hz): no continuous step joins the two assignments, as the
 * two mounts would have to pass through each other's tuning. The permutations and three tracked
 * searches of ES_MOUNT_LOCAL reach 0.2 % of the best known; a tracked search from the design
 * itself on the same budget does not. A problem with one frequency variable has nothing to
 * permute. */
static void test_mounts(void) {
  loaded_problem lp;
  if (load_problem("problems/metro-6var.cfg", &lp)) {
    TEST_COND("problem loads", 0);
    return;
  }
  const double x[6] = {9.25851975, 6.815553204, 11.45851975, 9.372532323, 10.97164369, 8.672466983};
  thread_run r[2];
  size_t cost = 0;
  for (int t = 0; t < 2; t++) {
    es_problem pb;
    es_main m;
    es_scalar sc;
    eqtune_error err;
    engine_problem(&lp, 1, &pb, &sc);
    cost = es_mount_permutation_cost(&pb);
    es_problem_free(&pb);
    TEST_COND("mounts: 5 permutations and 3 searches", cost == 5 + ES_MOUNT_STARTS * ES_MOUNT_LOCAL);
    const size_t first = engine_with(&lp, (size_t)t + 1, 1 + cost, x, 1, &pb, &m, &sc);
    size_t b = first;
    int improved = 0;
    TEST_COND("mounts run", es_permute_mounts(&m, &sc, &b, ES_JOB_TRACK, &improved, &err) == EQTUNE_OK);
    TEST_COND("mounts: within their cost", m.evaluations <= 1 + cost);
    es_merit m0;
    const es_merit m1 = record_run(&m, &pb, &sc, first, b, improved, "mounts", &r[t], &m0);
    if (t == 0) {
      TEST_COND("mounts: the value is the design's true objective", true_value(&lp, r[t].x) == m1.value);
      printf("  problems/metro-6var.cfg: mounts permuted %.6f -> %.6f in %zu evaluations (battery %.2f Hz, resistor %.2f Hz)\n",
             m0.value, m1.value, m.evaluations - 1, r[t].x[4], r[t].x[5]);
    }
    es_main_free(&m);
    es_problem_free(&pb);
  }
  TEST_COND("mounts: metro seed 3 reaches 0.2 % of the best known (<= 0.027615)", r[0].value <= 0.027615);
  TEST_COND("mounts: the battery's mount is now the softer (the other assignment)", r[0].x[4] < r[0].x[5]);
  TEST_COND("mounts: 1 and 2 threads give the same design, bit for bit", same_runs(r, 6));
  unload_problem(&lp);
  double xt[6];
  const double own = tracked_from("problems/metro-6var.cfg", x, cost, xt);
  printf("  problems/metro-6var.cfg: tracked search from the design itself, same budget: %.6f\n", own);
  TEST_COND("mounts: the design's own tracked search does not get there (> 0.0285)", own > 0.0285);
  /* one shared frequency variable (paper-pareto: eq3's position and *.frequency_Hz) */
  if (load_problem("problems/paper-pareto.cfg", &lp) == 0) {
    es_problem pb;
    es_scalar sc;
    engine_problem(&lp, 1, &pb, &sc);
    TEST_COND("mounts: nothing to permute with one frequency variable", es_mount_permutation_cost(&pb) == 0);
    es_problem_free(&pb);
    unload_problem(&lp);
  }
}

/* A comfort objective (sperling_max) under the default search: every evaluation computes the
 * comfort indices too (eqtune_objective_evaluate_all), so the search minimises the true comfort
 * value. Before, the auto strategy evaluated the envelope only: the comfort value was NAN and the
 * search handed NLopt NAN designs ("equipment.eq1.frequency_Hz: found -nan"). Checked against an
 * exhaustive grid of the public eqtune_objective_evaluate and against itself on 2 threads. */
static double comfort_at(const loaded_problem *lp, const double *x) {
  eqtune_vehicle v;
  eqtune_equipment eq[8];
  eqtune_design_apply(lp->design, x, &v, eq);
  double val = NAN;
  if (eqtune_objective_evaluate(&v, &lp->pb->analysis, &lp->set.objective, &val, NULL, NULL) != EQTUNE_OK) return NAN;
  return val;
}

static void comfort_case(const char *file, double grid_step) {
  loaded_problem lp;
  if (load_problem(file, &lp)) {
    TEST_COND("comfort problem loads", 0);
    return;
  }
  const size_t n = eqtune_design_dimension(lp.design);
  lp.set.global_algorithm[0] = lp.set.local_algorithm[0] = '\0';
  snprintf(lp.set.global_algorithm, sizeof lp.set.global_algorithm, "auto");
  snprintf(lp.set.local_algorithm, sizeof lp.set.local_algorithm, "auto");
  /* the exhaustive grid over the variables' ranges (n = 1 or 2) */
  double grid_best = INFINITY, gx[2] = {NAN, NAN};
  size_t grid_points = 0;
  const eqtune_variable_spec *v0 = eqtune_design_variable(lp.design, 0);
  const eqtune_variable_spec *v1 = n > 1 ? eqtune_design_variable(lp.design, 1) : v0;
  const int k0 = (int)lround((v0->max - v0->min) / grid_step), k1 = n > 1 ? (int)lround((v1->max - v1->min) / grid_step) : 0;
  for (int i = 0; i <= k0; i++)
    for (int j = 0; j <= k1; j++) {
      const double x[2] = {v0->min + i * grid_step, v1->min + j * grid_step};
      const double val = comfort_at(&lp, x);
      grid_points++;
      if (val < grid_best) grid_best = val, gx[0] = x[0], gx[1] = x[1];
    }
  eqtune_optimizer_outcome out[2];
  eqtune_error err;
  for (int t = 0; t < 2; t++) {
    lp.set.threads = (size_t)t + 1;
    const eqtune_status st = eqtune_optimize(lp.design, &lp.pb->analysis, &lp.set, &out[t], &err);
    TEST_COND("comfort objective: auto runs", st == EQTUNE_OK);
    if (st != EQTUNE_OK) {
      printf("  %s\n", err.msg);
      if (t == 1) eqtune_optimizer_outcome_free(&out[0]);
      unload_problem(&lp);
      return;
    }
  }
  const eqtune_optimizer_outcome *o = &out[0];
  const double truth = comfort_at(&lp, o->best.x);
  printf("  %s: sperling_max start %.6f, auto %.6f at", file, o->start.value, o->best.value);
  for (size_t i = 0; i < n; i++) printf(" %.4f", o->best.x[i]);
  printf(" (%zu evaluations); grid (%.2f Hz, %zu points) %.6f at", o->evaluations, grid_step, grid_points, grid_best);
  for (size_t i = 0; i < n; i++) printf(" %.2f", gx[i]);
  printf("\n");
  TEST_COND("comfort: the value is finite and feasible", isfinite(o->best.value) && o->best.feasible);
  TEST_COND("comfort: the value is the design's sperling_max (eqtune_objective_evaluate), bit for bit",
            truth == o->best.value);
  TEST_COND("comfort: better than the start", o->best.value < o->start.value);
  TEST_COND("comfort: at least as good as an exhaustive grid of more evaluations",
            o->best.value <= grid_best && grid_points > (size_t)lp.set.max_evaluations);
  TEST_COND("comfort: within the budget", o->evaluations <= (size_t)lp.set.max_evaluations);
  int same = out[1].best.value == o->best.value && out[1].evaluations == o->evaluations;
  for (size_t i = 0; i < n; i++) same = same && out[1].best.x[i] == o->best.x[i];
  TEST_COND("comfort: the same result on 2 threads", same);
  eqtune_optimizer_outcome_free(&out[0]);
  eqtune_optimizer_outcome_free(&out[1]);
  unload_problem(&lp);
}

static void test_comfort(void) {
  /* 1 variable: tests/objective/test_objective.c (auto and the file's algorithms against a 0.05 Hz scan) */
  comfort_case("tests/data/search/comfort-2var.cfg", 0.5); /* 2 variables, 200 evaluations */
}

/* ---- the long runs --------------------------------------------------------------------------- */

/* Returns how many seeds end at or below `count_below` (NAN: none counted); `target`, when not
 * NAN, is checked per seed. `values` (NULL: not wanted) gets each seed's best value, INFINITY
 * for a failed or infeasible run. */
static int run_seeds(const char *file, long evals, int first_seed, int last_seed, double target,
                     size_t threads, int file_algorithms, double count_below, double *values) {
  int met = 0;
  loaded_problem lp;
  if (load_problem(file, &lp)) {
    TEST_COND("problem loads", 0);
    return 0;
  }
  eqtune_analysis an = lp.pb->analysis;
  const char *step = getenv("EQTUNE_TEST_STEP_HZ");
  if (step) an.step_Hz = atof(step);
  eqtune_optimizer_settings s = lp.set;
  /* the default strategy, not the file's algorithm names */
  const eqtune_optimizer_settings def = eqtune_optimizer_settings_default();
  if (!file_algorithms) {
    memcpy(s.global_algorithm, def.global_algorithm, sizeof s.global_algorithm);
    memcpy(s.local_algorithm, def.local_algorithm, sizeof s.local_algorithm);
  }
  s.max_evaluations = evals;
  s.threads = threads;
  printf("  %s, %s analysis step %g Hz, max_evaluations %ld, threads %zu, global %s, local %s\n", file,
         step ? "OVERRIDDEN" : "the problem's", an.step_Hz, evals, threads, s.global_algorithm,
         s.local_algorithm);
  double worst = -INFINITY;
  for (int seed = first_seed; seed <= last_seed; seed++) {
    s.seed = (unsigned long)seed;
    eqtune_optimizer_outcome out;
    eqtune_error err;
    const double t0 = wall_s();
    const eqtune_status st = eqtune_optimize(lp.design, &an, &s, &out, &err);
    const double t1 = wall_s();
    TEST_COND("search runs", st == EQTUNE_OK);
    if (values) values[seed - first_seed] = st == EQTUNE_OK && out.best.feasible ? out.best.value : INFINITY;
    if (st != EQTUNE_OK) {
      printf("  %s\n", err.msg);
      continue;
    }
    printf("  seed %d: best %.6f (%s), %zu evaluations, %.1f s; x =", seed, out.best.value,
           out.best.feasible ? "feasible" : "INFEASIBLE", out.evaluations, t1 - t0);
    for (size_t i = 0; i < out.dimension; i++) printf(" %.10g", out.best.x[i]);
    printf("\n    %zu distinct local optima:", out.local_optimum_count);
    for (size_t k = 0; k < out.local_optimum_count && k < 8; k++)
      printf(" %.5f@%.3f", out.local_optima[k].value, out.local_optimum_distance[k]);
    printf("\n    stages: %s\n", out.stages);
    fflush(stdout);
    TEST_COND("within the budget", out.evaluations <= (size_t)evals);
    TEST_COND("feasible", out.best.feasible);
    if (!isnan(target)) {
      char descr[128];
      snprintf(descr, sizeof descr, "seed %d: best <= %.6f", seed, target);
      TEST_COND(descr, out.best.value <= target);
    }
    if (out.best.value > worst) worst = out.best.value;
    if (out.best.feasible && out.best.value <= count_below) met++;
    eqtune_optimizer_outcome_free(&out);
  }
  printf("  worst over the seeds: %.6f\n", worst);
  if (!isnan(count_below)) printf("  %d of %d seeds at or below %.6f\n", met, last_seed - first_seed + 1, count_below);
  unload_problem(&lp);
  return met;
}

/* The best known optima of the two 6-variable problems: pagmo2's with 15 000 evaluations
 * (emu-trailer-layout) and a 30 000-evaluation search (metro-6var); docs/search.md. */
#define EMU_BEST_KNOWN 0.12868
#define METRO_BEST_KNOWN 0.027560
#define GUARD_SEEDS 20

/* What a search of the default 3000 evaluations promises on a 6-variable layout problem, checked
 * on seeds 1-GUARD_SEEDS: at least 14 of 20 end within 0.2 % of the best known optimum, 16
 * within 1 %, and every one within 10 % (the rest are other basins: docs/search.md gives the
 * distribution over seeds 1-100, 81 and 92 within 0.2 %). The search is a function of the
 * problem and the seed alone (no BLAS in it), so these are the same runs on every machine; a
 * change that moves a few seeds between basins passes, one that makes the search worse on
 * average does not. */
static void guard(const char *file, double best_known) {
  double v[GUARD_SEEDS];
  run_seeds(file, 3000, 1, GUARD_SEEDS, NAN, 1, 0, NAN, v);
  int near = 0, within1 = 0, within10 = 0;
  for (int k = 0; k < GUARD_SEEDS; k++) {
    near += v[k] <= best_known * 1.002;
    within1 += v[k] <= best_known * 1.01;
    within10 += v[k] <= best_known * 1.10;
  }
  printf("  %s: of seeds 1-%d, %d within 0.2 %%, %d within 1 %%, %d within 10 %% of %.6f\n", file, GUARD_SEEDS, near,
         within1, within10, best_known);
  char descr[160];
  snprintf(descr, sizeof descr, "%s: at least 14 of seeds 1-20 within 0.2 %% of %.6f (%d)", file, best_known, near);
  TEST_COND(descr, near >= 14);
  snprintf(descr, sizeof descr, "%s: at least 16 of seeds 1-20 within 1 %% (%d)", file, within1);
  TEST_COND(descr, within1 >= 16);
  snprintf(descr, sizeof descr, "%s: every seed within 10 %% (%d of 20)", file, within10);
  TEST_COND(descr, within10 == GUARD_SEEDS);
}

int main(int argc, char **argv) {
  if (argc > 1 && strcmp(argv[1], "emu") == 0) {
    const int s0 = argc > 2 ? atoi(argv[2]) : 1, s1 = argc > 3 ? atoi(argv[3]) : 5;
    const size_t threads = argc > 4 ? (size_t)atoi(argv[4]) : 1;
    const char *ev = getenv("EQTUNE_TEST_EVALS"); /* a longer run: no target */
    run_seeds("problems/emu-trailer-layout.cfg", ev ? atol(ev) : 3000, s0, s1, ev ? NAN : 0.128937, threads, 0, 0.128937, NULL);
    return test_report();
  }
  /* ctests test_search_emu and test_search_metro: what the search promises at the default
   * budget (docs/search.md, "What a search promises"), over seeds 1-20 */
  if (argc > 1 && strcmp(argv[1], "emu-guard") == 0) {
    guard("problems/emu-trailer-layout.cfg", EMU_BEST_KNOWN);
    return test_report();
  }
  if (argc > 1 && strcmp(argv[1], "metro-guard") == 0) {
    guard("problems/metro-6var.cfg", METRO_BEST_KNOWN);
    return test_report();
  }
  if (argc > 1 && strcmp(argv[1], "emu-file") == 0) { /* the file's own algorithms: the "before" */
    const int s0 = argc > 2 ? atoi(argv[2]) : 1, s1 = argc > 3 ? atoi(argv[3]) : 5;
    run_seeds("problems/emu-trailer-layout.cfg", 3000, s0, s1, NAN, 1, 1, 0.128937, NULL);
    return test_report();
  }
  if (argc > 1 && strcmp(argv[1], "own") == 0) {
    const long ev = argc > 2 ? atol(argv[2]) : 3000;
    const int s0 = argc > 3 ? atoi(argv[3]) : 1, s1 = argc > 4 ? atoi(argv[4]) : 5;
    /* reference: docs/search.md (30 000 evaluations); the target 0.5 % above it */
    run_seeds("problems/metro-6var.cfg", ev, s0, s1, ev == 3000 ? METRO6_TARGET : NAN, 1, 0, 0.027615, NULL);
    return test_report();
  }
  test_local_refused();
  test_1d();
  test_budget_threads();
  test_budget_more();
  test_huge_budget();
  test_tracked();
  test_hop();
  test_refine();
  test_mounts();
  test_comfort();
  return test_report();
}
