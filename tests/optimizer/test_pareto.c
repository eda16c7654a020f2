/* Pareto fronts (eqtune/optimizer.h, "Pareto fronts"): dominance and hypervolume against hand-computed cases, the
 * archive, and the front search against an exhaustive grid front computed here:
 *   problems/paper-pareto.cfg       2 variables, grid 0.25 m x 0.2 Hz over the bounds
 *   problems/paper-pareto-4var.cfg  4 variables, grid of 7 levels per variable
 * with max_evaluations = 3000 for the whole front: hypervolume >= 1.003 x the grid front's,
 * against the same reference point (1.05 x the worst of each objective over both fronts), and
 * the same front bit for bit for 1 and 2 threads.
 *   test_pareto          all of it
 *   test_pareto quick    the unit tests only
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/objective.h"
#include "eqtune/optimizer.h"
#include "search_problem.h"
#include "test_util.h"

static void test_dominance(void) {
  const double a[2] = {1, 2}, b[2] = {1, 3}, c[2] = {2, 1}, nan2[2] = {NAN, 0};
  TEST_COND("(1,2) dominates (1,3)", eqtune_pareto_dominates(2, a, b));
  TEST_COND("(1,3) does not dominate (1,2)", !eqtune_pareto_dominates(2, b, a));
  TEST_COND("(1,2) and (2,1) do not dominate each other",
            !eqtune_pareto_dominates(2, a, c) && !eqtune_pareto_dominates(2, c, a));
  TEST_COND("a point does not dominate itself", !eqtune_pareto_dominates(2, a, a));
  TEST_COND("NaN never dominates", !eqtune_pareto_dominates(2, nan2, b));
  /* filter: (3,3) dominated by (2,2); the second (1,3) a duplicate; NaN dropped */
  const double f[7][2] = {{1, 3}, {2, 2}, {3, 3}, {1, 3}, {3, 1}, {0.5, 4}, {NAN, 0}};
  int keep[7];
  const size_t k = eqtune_pareto_filter(7, 2, &f[0][0], keep);
  const int want[7] = {1, 1, 0, 0, 1, 1, 0};
  TEST_COND("filter keeps 4", k == 4);
  TEST_COND("filter keeps exactly the non-dominated, first of duplicates",
            memcmp(keep, want, sizeof keep) == 0);
}

static void test_hypervolume(void) {
  double hv = -1;
  /* staircase (1,3), (2,2), (3,1) under (4,4): 3·1 + 2·1 + 1·1 = 6 */
  const double p[5][2] = {{2, 2}, {1, 3}, {3, 1}, {3, 3}, {5, 0}};
  TEST_COND("2-D runs", eqtune_hypervolume(3, 2, &p[0][0], (const double[]){4, 4}, &hv, NULL) == EQTUNE_OK);
  CHECK_CLOSE(hv, 6.0, 1e-15, 0, "2-D staircase");
  eqtune_hypervolume(5, 2, &p[0][0], (const double[]){4, 4}, &hv, NULL);
  CHECK_CLOSE(hv, 6.0, 1e-15, 0, "a dominated point and one beyond the reference add nothing");
  eqtune_hypervolume(0, 2, NULL, (const double[]){4, 4}, &hv, NULL);
  TEST_COND("empty set: 0", hv == 0.0);
  /* on the reference boundary: no volume */
  eqtune_hypervolume(1, 2, (const double[]){4, 1}, (const double[]){4, 4}, &hv, NULL);
  TEST_COND("a point on the reference's boundary adds nothing", hv == 0.0);
  /* 1-D */
  eqtune_hypervolume(2, 1, (const double[]){3, 2}, (const double[]){5}, &hv, NULL);
  CHECK_CLOSE(hv, 3.0, 1e-15, 0, "1-D: ref - min");
  /* 3-D: (0,0,1) and (1,1,0) under (2,2,2): 4 + 2 - 1 = 5 */
  const double q[3][3] = {{0, 0, 1}, {1, 1, 0}, {1.5, 1.5, 1.5}};
  eqtune_hypervolume(3, 3, &q[0][0], (const double[]){2, 2, 2}, &hv, NULL);
  CHECK_CLOSE(hv, 5.0, 1e-15, 0, "3-D: two boxes minus their overlap");
  /* 3-D against brute force on a lattice: random points on a 0.1 grid, volume by counting cells */
  {
    uint64_t st = 12345;
    double r[12][3];
    for (int i = 0; i < 12; i++)
      for (int k = 0; k < 3; k++) {
        st ^= st << 13; st ^= st >> 7; st ^= st << 17;
        r[i][k] = (double)(st % 10) / 10.0;
      }
    long cells = 0;
    for (int a = 0; a < 10; a++)
      for (int b = 0; b < 10; b++)
        for (int c = 0; c < 10; c++) {
          const double y[3] = {a / 10.0 + 0.05, b / 10.0 + 0.05, c / 10.0 + 0.05};
          int dom = 0;
          for (int i = 0; i < 12 && !dom; i++) dom = r[i][0] <= y[0] && r[i][1] <= y[1] && r[i][2] <= y[2];
          cells += dom;
        }
    eqtune_hypervolume(12, 3, &r[0][0], (const double[]){1, 1, 1}, &hv, NULL);
    CHECK_CLOSE(hv, (double)cells / 1000.0, 1e-12, 0, "3-D against counting 0.1 cells");
  }
  eqtune_error err;
  hv = 42;
  TEST_COND("4 objectives refused",
            eqtune_hypervolume(1, 4, (const double[]){0, 0, 0, 0}, (const double[]){1, 1, 1, 1}, &hv, &err) ==
                    EQTUNE_EINVAL &&
                hv == 42 && strstr(err.msg, "4 objectives"));
}

static void test_archive(void) {
  eqtune_pareto_archive *a;
  TEST_COND("archive", eqtune_pareto_archive_create(1, 2, &a, NULL) == EQTUNE_OK);
  const double f[6][2] = {{3, 3}, {1, 4}, {2, 2}, {2, 2}, {4, 1}, {1.5, 1.5}};
  int added[6];
  for (size_t i = 0; i < 6; i++) {
    const double x = (double)i;
    eqtune_pareto_archive_offer(a, &x, f[i], 100 + i, &added[i], NULL);
  }
  const int want[6] = {1, 1, 1, 0, 1, 1};
  TEST_COND("offers: added unless dominated or equal", memcmp(added, want, sizeof want) == 0);
  /* (3,3) and (2,2) dominated by (1.5,1.5): left (1,4), (1.5,1.5), (4,1) */
  TEST_COND("three members", eqtune_pareto_archive_count(a) == 3);
  TEST_COND("sorted by the first objective, tags and x kept",
            eqtune_pareto_archive_f(a, 0)[0] == 1 && eqtune_pareto_archive_f(a, 1)[0] == 1.5 &&
                eqtune_pareto_archive_f(a, 2)[0] == 4 && eqtune_pareto_archive_tag(a, 1) == 105 &&
                eqtune_pareto_archive_x(a, 2)[0] == 4.0);
  eqtune_pareto_archive_destroy(a);
  eqtune_pareto_archive_destroy(NULL);
}

/* ---- against the grid --------------------------------------------------------------------------- */

typedef struct {
  double *f; /* [count][2] */
  size_t count;
} fset;

/* the grid's feasible points' objectives, levels[i] values per variable */
static fset grid_front(const loaded_problem *lp, const eqtune_analysis *an, const eqtune_pareto_settings *ps,
                       const size_t *levels, size_t *evaluated) {
  const size_t n = eqtune_design_dimension(lp->design);
  size_t total = 1;
  for (size_t i = 0; i < n; i++) total *= levels[i];
  fset g = {malloc(2 * total * sizeof(double)), 0};
  const size_t units = eqtune_design_base(lp->design)->equipment_count;
  const size_t nc = eqtune_constraint_count(&ps->search.constraints, units);
  eqtune_constraint_value *cv = malloc((nc ? nc : 1) * sizeof *cv);
  eqtune_equipment *eq = malloc(units * sizeof *eq);
  double x[8];
  *evaluated = 0;
  for (size_t r = 0; r < total; r++) {
    size_t q = r;
    for (size_t i = 0; i < n; i++) {
      const eqtune_variable_spec *v = eqtune_design_variable(lp->design, i);
      const size_t k = q % levels[i];
      q /= levels[i];
      x[i] = levels[i] > 1 ? v->min + (v->max - v->min) * (double)k / (double)(levels[i] - 1) : v->min;
    }
    eqtune_vehicle w;
    eqtune_design_apply(lp->design, x, &w, eq);
    eqtune_constraints_eval(&ps->search.constraints, &w, cv);
    if (!eqtune_constraints_satisfied(nc, cv)) continue;
    /* each objective through the public one-objective entry point (a comfort kind with the
     * problem's track and comfort settings) */
    int ok = 1;
    for (int k = 0; k < 2 && ok; k++) {
      eqtune_objective_spec s = ps->search.objective;
      s.kind = ps->objectives[k];
      ok = eqtune_objective_evaluate(&w, an, &s, &g.f[2 * g.count + k], NULL, NULL) == EQTUNE_OK;
    }
    if (!ok) continue;
    (*evaluated)++;
    g.count++;
  }
  /* its non-dominated points */
  int *keep = malloc((g.count ? g.count : 1) * sizeof *keep);
  eqtune_pareto_filter(g.count, 2, g.f, keep);
  size_t m = 0;
  for (size_t i = 0; i < g.count; i++)
    if (keep[i]) {
      g.f[2 * m] = g.f[2 * i];
      g.f[2 * m + 1] = g.f[2 * i + 1];
      m++;
    }
  g.count = m;
  free(keep);
  free(cv);
  free(eq);
  return g;
}

/* The grid's and the search's front hypervolumes against one reference: 1.05 x the worst of
 * each objective over both. */
static void hv_both(const fset *g, const eqtune_pareto_front *fr, double ref[2], double *hv_grid, double *hv_front) {
  double *ff = malloc((fr->count ? fr->count : 1) * 2 * sizeof *ff);
  for (size_t i = 0; i < fr->count; i++) ff[2 * i] = fr->points[i].f[0], ff[2 * i + 1] = fr->points[i].f[1];
  for (int k = 0; k < 2; k++) {
    ref[k] = 0.0;
    for (size_t i = 0; i < g->count; i++) ref[k] = fmax(ref[k], 1.05 * g->f[2 * i + k]);
    for (size_t i = 0; i < fr->count; i++) ref[k] = fmax(ref[k], 1.05 * ff[2 * i + k]);
  }
  *hv_grid = *hv_front = 0.0;
  eqtune_hypervolume(g->count, 2, g->f, ref, hv_grid, NULL);
  eqtune_hypervolume(fr->count, 2, ff, ref, hv_front, NULL);
  free(ff);
}

static void front_vs_grid(const char *file, const size_t *levels, const double *grid_step) {
  loaded_problem lp;
  if (load_problem(file, &lp)) {
    TEST_COND("problem loads", 0);
    return;
  }
  const size_t n = eqtune_design_dimension(lp.design);
  eqtune_pareto_settings ps = eqtune_pareto_settings_default();
  ps.search = lp.set;
  ps.search.max_evaluations = 3000;
  ps.search.seed = 1;
  const eqtune_analysis an = lp.pb->analysis;
  double t0 = wall_s();
  size_t grid_evals;
  fset g = grid_front(&lp, &an, &ps, levels, &grid_evals);
  const double t_grid = wall_s() - t0;
  eqtune_pareto_front fr[2];
  double t_front[2];
  for (int t = 0; t < 2; t++) {
    ps.search.threads = (size_t)t + 1;
    eqtune_error err;
    t0 = wall_s();
    const eqtune_status st = eqtune_pareto_search(lp.design, &an, &ps, &fr[t], &err);
    t_front[t] = wall_s() - t0;
    TEST_COND("front search runs", st == EQTUNE_OK);
    if (st != EQTUNE_OK) {
      printf("  %s\n", err.msg);
      unload_problem(&lp);
      free(g.f);
      return;
    }
  }
  double ref[2], hv_grid, hv_front;
  hv_both(&g, &fr[0], ref, &hv_grid, &hv_front);
  printf("  %s (%zu variables):\n    grid", file, n);
  for (size_t i = 0; i < n; i++) printf("%s%zu levels (step %g)", i ? " x " : " ", levels[i], grid_step[i]);
  printf(": %zu feasible points evaluated, %zu on its front, %.1f s\n", grid_evals, g.count, t_grid);
  printf("    search: %zu points on the front, %zu evaluations (%zu feasible), %.1f s (1 thread), %.1f s (2 threads)\n",
         fr[0].count, fr[0].evaluations, fr[0].feasible_evaluations, t_front[0], t_front[1]);
  printf("    stages: %s\n", fr[0].stages);
  printf("    reference (%.6g, %.6g): hypervolume grid %.6e, search %.6e, ratio %.4f; "
         "the search's own reference (%.6g, %.6g), hypervolume %.6e\n",
         ref[0], ref[1], hv_grid, hv_front, hv_front / hv_grid, fr[0].reference[0], fr[0].reference[1],
         fr[0].hypervolume);
  TEST_COND("front hypervolume >= 1.003 x the grid front's", hv_front >= 1.003 * hv_grid);
  TEST_COND("never more than 3000 evaluations", fr[0].evaluations <= 3000 && fr[1].evaluations <= 3000);
  int sorted = 1, nondom = 1;
  for (size_t i = 0; i + 1 < fr[0].count; i++) sorted &= fr[0].points[i].f[0] < fr[0].points[i + 1].f[0];
  for (size_t i = 0; i < fr[0].count; i++)
    for (size_t j = 0; j < fr[0].count; j++) nondom &= !eqtune_pareto_dominates(2, fr[0].points[j].f, fr[0].points[i].f);
  TEST_COND("front sorted by the first objective and mutually non-dominated", sorted && nondom);
  /* every front design feasible when re-checked, and its objectives as reported */
  {
    const size_t units = eqtune_design_base(lp.design)->equipment_count;
    const size_t nc = eqtune_constraint_count(&ps.search.constraints, units);
    eqtune_constraint_value *cv = malloc((nc ? nc : 1) * sizeof *cv);
    eqtune_equipment *eq = malloc(units * sizeof *eq);
    int ok = 1;
    for (size_t i = 0; i < fr[0].count; i += 1 + fr[0].count / 5) {
      eqtune_vehicle w;
      eqtune_design_apply(lp.design, fr[0].points[i].x, &w, eq);
      eqtune_constraints_eval(&ps.search.constraints, &w, cv);
      ok &= eqtune_constraints_satisfied(nc, cv);
      eqtune_objective_spec sp = {.kind = ps.objectives[1]};
      double v;
      eqtune_objective_evaluate(&w, &an, &sp, &v, NULL, NULL);
      ok &= v == fr[0].points[i].f[1];
    }
    TEST_COND("front designs re-checked: feasible, objectives as reported", ok);
    free(cv);
    free(eq);
  }
  int same = fr[0].count == fr[1].count && fr[0].evaluations == fr[1].evaluations &&
             fr[0].hypervolume == fr[1].hypervolume;
  for (size_t i = 0; same && i < fr[0].count; i++)
    same = memcmp(fr[0].points[i].f, fr[1].points[i].f, sizeof fr[0].points[i].f) == 0 &&
           memcmp(fr[0].points[i].x, fr[1].points[i].x, n * sizeof(double)) == 0;
  TEST_COND("same seed: the same front, bit for bit, for 1 and 2 threads", same);
  /* the dominated cloud: every feasible evaluation once, the front among it, nothing on it
   * that dominates a front point; the same for 1 and 2 threads */
  {
    int cloud_ok = fr[0].cloud_count == fr[0].feasible_evaluations && fr[0].cloud_count >= fr[0].count &&
                   fr[1].cloud_count == fr[0].cloud_count &&
                   memcmp(fr[0].cloud_f, fr[1].cloud_f, 2 * fr[0].cloud_count * sizeof(double)) == 0;
    size_t on_front = 0;
    for (size_t c = 0; cloud_ok && c < fr[0].cloud_count; c++) {
      const double *cf = &fr[0].cloud_f[2 * c];
      for (size_t i = 0; i < fr[0].count; i++) {
        cloud_ok &= !eqtune_pareto_dominates(2, cf, fr[0].points[i].f);
        on_front += cf[0] == fr[0].points[i].f[0] && cf[1] == fr[0].points[i].f[1];
      }
    }
    TEST_COND("cloud: every feasible evaluation, none dominating the front, the front within it, "
              "independent of threads", cloud_ok && on_front >= fr[0].count);
    printf("    cloud: %zu feasible evaluations, %zu of them on the front\n", fr[0].cloud_count, on_front);
  }
  free(g.f);
  eqtune_pareto_front_free(&fr[0]);
  eqtune_pareto_front_free(&fr[1]);
  unload_problem(&lp);
}

/* A comfort objective on a front (envelope_max vs sperling_max): every evaluation computes the
 * comfort indices too, so the front's sperling_max values are the designs' true ones (before,
 * the search evaluated the envelope only and failed on NAN designs). */
static void comfort_front(void) {
  loaded_problem lp;
  if (load_problem("tests/data/search/comfort-2var.cfg", &lp)) {
    TEST_COND("comfort problem loads", 0);
    return;
  }
  eqtune_pareto_settings ps = eqtune_pareto_settings_default();
  ps.search = lp.set;
  ps.objectives[0] = EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  ps.objectives[1] = EQTUNE_OBJECTIVE_SPERLING_MAX;
  const eqtune_analysis an = lp.pb->analysis;
  const size_t levels[2] = {41, 41}; /* 4..14 Hz by 0.25 Hz: 1681 evaluations */
  size_t grid_evals;
  fset g = grid_front(&lp, &an, &ps, levels, &grid_evals);
  /* [0]: the default budget, 3000, against the grid; [1], [2]: the file's 200 on 1 and 2 threads */
  eqtune_pareto_front fr[3];
  const long budget[3] = {3000, 200, 200};
  int ran = 0;
  for (int t = 0; t < 3; t++, ran++) {
    ps.search.max_evaluations = budget[t];
    ps.search.threads = t == 2 ? 2 : 1;
    eqtune_error err;
    const eqtune_status st = eqtune_pareto_search(lp.design, &an, &ps, &fr[t], &err);
    TEST_COND("comfort front: search runs", st == EQTUNE_OK);
    if (st != EQTUNE_OK) {
      printf("  %s\n", err.msg);
      break;
    }
  }
  if (ran == 3) {
    double ref[2], hv_grid, hv_front;
    hv_both(&g, &fr[0], ref, &hv_grid, &hv_front);
    printf("  comfort front (envelope_max vs sperling_max, 2 variables): %zu points, %zu evaluations; "
           "hypervolume %.6e against a %zu-point grid's %.6e (ratio %.4f)\n",
           fr[0].count, fr[0].evaluations, hv_front, grid_evals, hv_grid, hv_front / hv_grid);
    TEST_COND("comfort front: within the budget", fr[0].evaluations <= 3000 && fr[1].evaluations <= 200);
    TEST_COND("comfort front: hypervolume >= 1.003 x the exhaustive grid front's", hv_front >= 1.003 * hv_grid);
    int ok = fr[0].count > 1 && fr[1].count > 1, nondom = 1;
    for (int f = 0; f < 2; f++)
      for (size_t i = 0; i < fr[f].count; i++) {
        eqtune_vehicle w;
        eqtune_equipment eq[8];
        eqtune_design_apply(lp.design, fr[f].points[i].x, &w, eq);
        for (int k = 0; k < 2; k++) {
          eqtune_objective_spec s = ps.search.objective;
          s.kind = ps.objectives[k];
          double v = NAN;
          eqtune_objective_evaluate(&w, &an, &s, &v, NULL, NULL);
          ok &= isfinite(v) && v == fr[f].points[i].f[k];
        }
        for (size_t j = 0; j < fr[f].count; j++) nondom &= !eqtune_pareto_dominates(2, fr[f].points[j].f, fr[f].points[i].f);
      }
    TEST_COND("comfort front: both objectives of every point are the design's own, bit for bit", ok);
    TEST_COND("comfort front: mutually non-dominated", nondom);
    int same = fr[1].count == fr[2].count && fr[1].evaluations == fr[2].evaluations;
    for (size_t i = 0; same && i < fr[1].count; i++)
      same = memcmp(fr[1].points[i].f, fr[2].points[i].f, sizeof fr[1].points[i].f) == 0 &&
             memcmp(fr[1].points[i].x, fr[2].points[i].x, 2 * sizeof(double)) == 0;
    TEST_COND("comfort front: the same for 1 and 2 threads", same);
  }
  for (int t = 0; t < ran; t++) eqtune_pareto_front_free(&fr[t]);
  free(g.f);
  unload_problem(&lp);
}

static void test_settings(void) {
  eqtune_pareto_settings s = eqtune_pareto_settings_default();
  TEST_COND("default objectives peak1, peak2",
            s.objectives[0] == EQTUNE_OBJECTIVE_PEAK1 && s.objectives[1] == EQTUNE_OBJECTIVE_PEAK2);
  s.objectives[1] = EQTUNE_OBJECTIVE_PEAK1;
  eqtune_pareto_front f;
  eqtune_error err;
  TEST_COND("equal objectives refused",
            eqtune_pareto_search(NULL, NULL, &s, &f, &err) == EQTUNE_EINVAL && strstr(err.msg, "both objectives"));
}

int main(int argc, char **argv) {
  test_dominance();
  test_hypervolume();
  test_archive();
  test_settings();
  if (argc > 1 && strcmp(argv[1], "quick") == 0) return test_report();
  comfort_front();
  {
    /* eq3.position_m 6..11.5 by 0.25 m (23 levels), *.frequency_Hz 6..12 by 0.2 Hz (31) */
    const size_t levels[2] = {23, 31};
    const double step[2] = {0.25, 0.2};
    front_vs_grid("problems/paper-pareto.cfg", levels, step);
  }
  {
    const size_t levels[4] = {7, 7, 7, 7};
    const double step[4] = {5.5 / 6, 5.5 / 6, 1.0, 1.0};
    front_vs_grid("problems/paper-pareto-4var.cfg", levels, step);
  }
  return test_report();
}
