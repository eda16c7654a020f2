/* The one-variable search of the `global = "auto"` strategy (search_internal.h, docs/search.md
 * "One variable"): a uniform grid over the range, then Brent's method on each of the grid's best
 * local minima, each stopped when it has located its minimum to ES_1D_XTOL of the range.
 *
 * Why not the multistart of search.c: a mount frequency's objective is a function of one
 * variable with a few broad basins (the frequency tuned to one body mode or to another, the
 * peaks trading places); a grid finds the basins and Brent's method (Brent 1973, "Algorithms for
 * Minimization without Derivatives", ch. 5: golden-section steps safeguarding parabolic
 * interpolation) converges superlinearly in each, so the search stops at the tolerance instead
 * of spending the budget (the multistart refined its grid by midpoints until the budget was
 * gone: ~1570 evaluations for a 1-D tune of problems/paper-tune.cfg, ~120 here). NLopt has no
 * one-dimensional method. The budget (max_evaluations) stays a strict cap; the evaluations go
 * through the search engine (es_run_jobs), so the cache, the stop flag, the deadline, the
 * progress report and the threads of the grid are those of the other stages.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* grid points over the range: spacing 2 % of it, the step of tune's range scan */
#define ES_1D_GRID 51
/* Brent runs from the grid's best local minima, at most */
#define ES_1D_MINIMA 4
/* each run stops when its minimum is located to this fraction of the range (the distance of the
 * returned point from the minimiser of a unimodal bracket is at most 2 tol: tol = 2.5e-5 gives
 * 5e-5, within the 1e-4 promised) */
#define ES_1D_XTOL 2.5e-5
/* a run's iterations at most (the golden-section bound from a bracket of two grid spacings,
 * log(0.04 / 5e-5) / log(1.618) = 14, plus parabolic steps that did not shrink it); with the
 * golden-section steps from a range end (at most 13) the whole search stays within
 * 1 + 51 + 4 (13 + 25) = 204 evaluations */
#define ES_1D_RUN_MAX 25

size_t es_search_1d_expected(long max_evaluations) {
  const size_t cap = 1 + ES_1D_GRID + ES_1D_MINIMA * 20; /* a run takes ~10-20 (measured) */
  const size_t b = es_clamp_budget(max_evaluations);
  return b < cap ? b : cap;
}

size_t eqtune_optimizer_expected_evaluations(const eqtune_design *d, const eqtune_optimizer_settings *set) {
  if (eqtune_design_dimension(d) == 1 && strcmp(set->global_algorithm, "auto") == 0)
    return es_search_1d_expected(set->max_evaluations);
  return es_clamp_budget(set->max_evaluations);
}

/* Evaluate x (the cache first); the archive index, or SIZE_MAX when the budget, a stop or the
 * deadline refused it. */
static eqtune_status eval_1d(es_main *m, const es_scalar *s, double x, size_t *index, eqtune_error *err) {
  es_job j = {.kind = ES_JOB_EVAL, .scal = *s, .x0 = &x, .budget = 1};
  const eqtune_status st = es_run_jobs(m, &j, 1, err);
  *index = st == EQTUNE_OK ? j.best : SIZE_MAX;
  return st;
}

/* The value Brent's method minimises: the objective where the design is feasible; elsewhere
 * worse than every value of the bracket (`worst`) by the violation, so that the run moves back
 * toward the feasible part and ends at its edge when the minimum lies there. */
static double brent_value(const es_main *m, const es_scalar *s, size_t i, double worst) {
  const es_merit me = es_merit_of(m->pb, s, &m->arch.ev[i]);
  if (me.feasible) return me.value;
  return worst + fabs(worst) * 1e-3 + 1.0 + me.violation;
}

/* Brent's localmin on [a, b] from its interior point x (value fx): the parabola through the best
 * three points when it falls well inside the bracket and shrinks the step, else a golden-section
 * step into the larger part; stops when the bracket around the best point is within 2 tol of it.
 * *used: evaluations spent (cache hits are free); *best_i the archive index of the best point. */
static eqtune_status brent(es_main *m, const es_scalar *s, double a, double b, double x, double fx, double worst,
                           double tol, size_t *best_i, size_t *runs_evals, eqtune_error *err) {
  const double golden = 0.3819660112501051; /* (3 − √5) / 2 */
  double w = x, v = x, fw = fx, fv = fx, d = 0.0, e = 0.0;
  eqtune_status st = EQTUNE_OK;
  const size_t e0 = m->evaluations;
  for (int it = 0; it < ES_1D_RUN_MAX && !m->interrupted && !m->stopped; it++) {
    const double xm = 0.5 * (a + b);
    if (fabs(x - xm) <= 2.0 * tol - 0.5 * (b - a)) break;
    int golden_step = 1;
    if (fabs(e) > tol) {
      /* the parabola through x, w, v */
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = fabs(q);
      const double e_prev = e;
      e = d;
      if (fabs(p) < fabs(0.5 * q * e_prev) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (u - a < 2.0 * tol || b - u < 2.0 * tol) d = xm >= x ? tol : -tol;
        golden_step = 0;
      }
    }
    if (golden_step) {
      e = x >= xm ? a - x : b - x;
      d = golden * e;
    }
    const double u = fabs(d) >= tol ? x + d : x + (d > 0 ? tol : -tol);
    size_t iu;
    if ((st = eval_1d(m, s, u, &iu, err)) != EQTUNE_OK) break;
    if (iu == SIZE_MAX) break; /* budget, stop or deadline */
    const double fu = brent_value(m, s, iu, worst);
    if (fu <= fx) {
      if (u >= x) a = x; else b = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
      *best_i = iu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  *runs_evals += m->evaluations - e0;
  return st;
}

static eqtune_status point_1d(const es_main *m, const es_scalar *s, size_t i, eqtune_design_point *p) {
  p->x = malloc(sizeof *p->x);
  if (!p->x) return EQTUNE_ENOMEM;
  p->x[0] = es_x(&m->arch, i)[0];
  const es_merit me = es_merit_of(m->pb, s, &m->arch.ev[i]);
  p->value = me.value;
  p->result = m->arch.ev[i].o.envelope;
  p->feasible = me.feasible;
  return EQTUNE_OK;
}

eqtune_status es_search_1d(const eqtune_design *d, const eqtune_analysis *an, const eqtune_optimizer_settings *set,
                           eqtune_optimizer_outcome *out, eqtune_error *err) {
  es_problem pb;
  es_main m;
  eqtune_status st = es_problem_init(&pb, d, an, &set->constraints, err);
  if (st != EQTUNE_OK) return st;
  pb.seed = set->seed;
  pb.threads = set->threads > 0 ? set->threads : 1;
  pb.stop_flag = set->stop;
  pb.comfort = es_needs_comfort(set->objective.kind) ? &set->objective : NULL;
  pb.robust = set->objective.robust; /* robust */
  if (set->max_time_s > 0) pb.deadline = es_now() + set->max_time_s;
  es_main_init(&m, &pb, es_clamp_budget(set->max_evaluations), err);
  es_scalar s;
  memset(&s, 0, sizeof s);
  s.kind = ES_SCALAR_OBJECTIVE;
  s.f[0] = set->objective;
  s.bound.kind = EQTUNE_OBJECTIVE_PEAK2;
  s.bound_max = set->peak2_max;
  es_best_tracker c = {&m, set, &s, SIZE_MAX, {0, 0, 0}};
  m.on_record = es_best_on_record;
  m.user = &c;
  const double lo = pb.lb[0], hi = pb.ub[0], range = hi - lo;
  double *grid = NULL;
  size_t *gi = NULL, minima[ES_1D_MINIMA], n_min = 0, runs = 0, run_evals = 0, optima[ES_1D_MINIMA], n_opt = 0;
  double x0;
  eqtune_design_start(d, &x0);
  size_t start;
  if ((st = eval_1d(&m, &s, x0, &start, err)) != EQTUNE_OK) goto done;
  if (start == SIZE_MAX) {
    st = eqtune_error_set(err, EQTUNE_EINTERRUPTED, "optimizer: interrupted before the first evaluation");
    goto done;
  }
  /* ---- the grid, one batch; with a small budget fewer points, so that Brent keeps a third */
  size_t g = ES_1D_GRID;
  const size_t left = m.budget - m.evaluations;
  if (g > 2 * left / 3) g = 2 * left / 3;
  if (g < 2) g = left < 2 ? left : 2;
  grid = malloc((g ? g : 1) * sizeof *grid);
  gi = malloc((g ? g : 1) * sizeof *gi);
  es_job *jobs = calloc(g ? g : 1, sizeof *jobs);
  if (!grid || !gi || !jobs) {
    free(jobs);
    goto oom;
  }
  for (size_t k = 0; k < g; k++) {
    grid[k] = g > 1 ? (k + 1 == g ? hi : lo + range * (double)k / (double)(g - 1)) : 0.5 * (lo + hi);
    jobs[k] = (es_job){.kind = ES_JOB_EVAL, .scal = s, .x0 = &grid[k], .budget = 1};
  }
  st = es_run_jobs(&m, jobs, g, err);
  free(jobs);
  if (st != EQTUNE_OK) goto done;
  for (size_t k = 0; k < g; k++) gi[k] = es_find(&m.arch, &grid[k]);
  const size_t after_grid = m.evaluations;
  /* ---- the grid's local minima (ends included), best first */
  for (size_t k = 0; k < g && !m.interrupted; k++) {
    if (gi[k] == SIZE_MAX) continue;
    const es_merit mk = es_merit_of(&pb, &s, &m.arch.ev[gi[k]]);
    int minimum = 1;
    for (int side = -1; side <= 1 && minimum; side += 2) {
      const size_t nb = k + (size_t)side; /* wraps past 0 to SIZE_MAX: out of range */
      if (nb >= g || gi[nb] == SIZE_MAX) continue;
      const es_merit mn = es_merit_of(&pb, &s, &m.arch.ev[gi[nb]]);
      if (es_better(&mn, &mk)) minimum = 0;
    }
    /* a plateau: its first point only */
    if (minimum && k > 0 && gi[k - 1] != SIZE_MAX) {
      const es_merit mp = es_merit_of(&pb, &s, &m.arch.ev[gi[k - 1]]);
      if (!es_better(&mk, &mp)) minimum = 0;
    }
    if (!minimum) continue;
    /* insert by merit; keep the ES_1D_MINIMA best */
    size_t pos = n_min;
    while (pos > 0) {
      const es_merit mp = es_merit_of(&pb, &s, &m.arch.ev[gi[minima[pos - 1]]]);
      if (!es_better(&mk, &mp)) break;
      pos--;
    }
    if (pos >= ES_1D_MINIMA) continue;
    const size_t last = n_min < ES_1D_MINIMA ? n_min : ES_1D_MINIMA - 1;
    memmove(minima + pos + 1, minima + pos, (last - pos) * sizeof *minima);
    minima[pos] = k;
    if (n_min < ES_1D_MINIMA) n_min++;
  }
  /* ---- Brent's method in the bracket of two grid spacings around each minimum */
  const double tol = ES_1D_XTOL * range;
  for (size_t q = 0; q < n_min && !m.interrupted && !m.stopped; q++) {
    const size_t k = minima[q];
    const es_merit mk = es_merit_of(&pb, &s, &m.arch.ev[gi[k]]);
    if (!mk.feasible) continue; /* nothing feasible here to refine */
    const double a = k > 0 ? grid[k - 1] : grid[k], b = k + 1 < g ? grid[k + 1] : grid[k];
    double worst = mk.value;
    for (size_t nb = k > 0 ? k - 1 : k; nb <= k + 1 && nb < g; nb++) {
      const es_merit mn = es_merit_of(&pb, &s, &m.arch.ev[gi[nb]]);
      if (mn.feasible && mn.value > worst) worst = mn.value;
    }
    size_t best_i = gi[k];
    double x = grid[k], fx = mk.value, lo_b = a, hi_b = b;
    /* a minimum at a range end may be the end itself (it stays a candidate through the
     * archive): golden-section steps from the end until a point inside beats it, which gives
     * Brent's method its interior start, or the bracket is within the tolerance of the end */
    while ((x <= lo_b || x >= hi_b) && hi_b - lo_b > 2.0 * tol) {
      const double golden = 0.3819660112501051;
      const double u = k == 0 ? lo_b + golden * (hi_b - lo_b) : hi_b - golden * (hi_b - lo_b);
      size_t iu;
      if ((st = eval_1d(&m, &s, u, &iu, err)) != EQTUNE_OK) goto done;
      if (iu == SIZE_MAX) break;
      const double fu = brent_value(&m, &s, iu, worst);
      if (fu <= fx) {
        x = u;
        fx = fu;
        best_i = iu;
      } else if (k == 0) {
        hi_b = u;
      } else {
        lo_b = u;
      }
    }
    if (x > lo_b && x < hi_b &&
        (st = brent(&m, &s, lo_b, hi_b, x, fx, worst, tol, &best_i, &run_evals, err)) != EQTUNE_OK)
      goto done;
    runs++;
    /* distinct optima (5 % of the range apart), best first */
    int same = 0;
    for (size_t o = 0; o < n_opt && !same; o++)
      if (!es_distinct(&pb, es_x(&m.arch, best_i), es_x(&m.arch, optima[o]))) {
        same = 1;
        const es_merit mb = es_merit_of(&pb, &s, &m.arch.ev[best_i]), mo = es_merit_of(&pb, &s, &m.arch.ev[optima[o]]);
        if (es_better(&mb, &mo)) optima[o] = best_i;
      }
    if (!same && n_opt < ES_1D_MINIMA) optima[n_opt++] = best_i;
  }
  run_evals = m.evaluations - after_grid;
  /* the overall best (a grid end, the start design) heads the optima */
  if (c.best != SIZE_MAX) {
    size_t k = 0;
    while (k < n_opt && es_distinct(&pb, es_x(&m.arch, c.best), es_x(&m.arch, optima[k]))) k++;
    if (k == n_opt && n_opt < ES_1D_MINIMA) n_opt++;
    if (k == n_opt) k = n_opt - 1; /* full: the last gives way */
    memmove(optima + 1, optima, k * sizeof *optima);
    optima[0] = c.best;
  }
  for (size_t i = 1; i < n_opt; i++) { /* the others by merit */
    const size_t t = optima[i];
    const es_merit mt = es_merit_of(&pb, &s, &m.arch.ev[t]);
    size_t j = i;
    while (j > 1) {
      const es_merit mp = es_merit_of(&pb, &s, &m.arch.ev[optima[j - 1]]);
      if (!es_better(&mt, &mp)) break;
      optima[j] = optima[j - 1];
      j--;
    }
    optima[j] = t;
  }
  /* ---- the outcome */
  out->dimension = 1;
  out->evaluations = m.evaluations;
  out->interrupted = m.interrupted;
  if (point_1d(&m, &s, start, &out->start) != EQTUNE_OK) goto oom;
  if (point_1d(&m, &s, c.best, &out->best) != EQTUNE_OK) goto oom;
  out->constraint_count = pb.n_cons;
  out->constraints = malloc((pb.n_cons ? pb.n_cons : 1) * sizeof *out->constraints);
  eqtune_equipment *eq = malloc((pb.units ? pb.units : 1) * sizeof *eq);
  if (!out->constraints || !eq) {
    free(eq);
    goto oom;
  }
  eqtune_vehicle v;
  eqtune_design_apply(d, out->best.x, &v, eq);
  eqtune_constraints_eval(&set->constraints, &v, out->constraints);
  free(eq);
  out->best.feasible = out->best.feasible && eqtune_constraints_satisfied(pb.n_cons, out->constraints);
  /* alternatives: the other optima, then the best other evaluations, pairwise distinct */
  if (set->alternatives > 0) {
    out->alternatives = calloc(set->alternatives, sizeof *out->alternatives);
    size_t *idx = malloc((m.arch.count ? m.arch.count : 1) * sizeof *idx);
    if (!out->alternatives || !idx) {
      free(idx);
      goto oom;
    }
    size_t cnt = 0;
    for (size_t i = 0; i < m.arch.count; i++) {
      const es_merit mi = es_merit_of(&pb, &s, &m.arch.ev[i]);
      if (!mi.feasible || i == c.best) continue;
      size_t j = cnt++;
      while (j > 0 && es_merit_of(&pb, &s, &m.arch.ev[idx[j - 1]]).value > mi.value) {
        idx[j] = idx[j - 1];
        j--;
      }
      idx[j] = i;
    }
    for (size_t i = 0; i < cnt && out->alternative_count < set->alternatives; i++) {
      const double *xr = es_x(&m.arch, idx[i]);
      int ok = es_distinct(&pb, xr, out->best.x);
      for (size_t a = 0; ok && a < out->alternative_count; a++) ok = es_distinct(&pb, xr, out->alternatives[a].x);
      if (ok) {
        if (point_1d(&m, &s, idx[i], &out->alternatives[out->alternative_count]) != EQTUNE_OK) {
          free(idx);
          goto oom;
        }
        out->alternative_count++;
      }
    }
    free(idx);
  }
  if (n_opt > 0) {
    out->local_optima = calloc(n_opt, sizeof *out->local_optima);
    out->local_optimum_distance = calloc(n_opt, sizeof *out->local_optimum_distance);
    if (!out->local_optima || !out->local_optimum_distance) goto oom;
    for (size_t k = 0; k < n_opt; k++) {
      if (point_1d(&m, &s, optima[k], &out->local_optima[k]) != EQTUNE_OK) goto oom;
      out->local_optimum_count++;
      out->local_optimum_distance[k] = es_distance(&pb, out->local_optima[k].x, out->best.x);
    }
  }
  snprintf(out->stages, sizeof out->stages,
           "auto (1-D): grid %zu points; Brent's method from %zu of its local minima (%zu evaluations, "
           "%zu optima, each to %g of the range)",
           g, runs, run_evals, n_opt, 2 * ES_1D_XTOL);
  st = EQTUNE_OK;
  goto done;
oom:
  st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
done:
  if (st != EQTUNE_OK) eqtune_optimizer_outcome_free(out);
  free(grid);
  free(gi);
  es_main_free(&m);
  es_problem_free(&pb);
  return st;
}
