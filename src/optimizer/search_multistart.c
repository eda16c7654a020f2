/* Sampling and multistart (search_internal.h, es_multistart): space-filling samples over the
 * bounds (a Latin hypercube; a uniform grid in 1-D) and MLSL-clustered local searches from the
 * best of them (Rinnooy Kan & Timmer 1987). */
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* ---- multistart --------------------------------------------------------------------------------- */

/* count points of a Latin hypercube over the bounds into pts[count * n]. */
static int lhs(const es_problem *pb, size_t count, uint64_t *rng, double *pts) {
  const size_t n = pb->n;
  size_t *perm = malloc((count ? count : 1) * sizeof *perm);
  if (!perm) return 0;
  for (size_t i = 0; i < n; i++) {
    for (size_t k = 0; k < count; k++) perm[k] = k;
    for (size_t k = count; k > 1; k--) { /* Fisher-Yates */
      const size_t r = (size_t)(es_rng_next(rng) % k);
      const size_t t = perm[k - 1];
      perm[k - 1] = perm[r];
      perm[r] = t;
    }
    for (size_t k = 0; k < count; k++) {
      const double u = ((double)perm[k] + es_rng_uniform(rng)) / (double)count;
      pts[k * n + i] = pb->lb[i] + (pb->ub[i] - pb->lb[i]) * u;
    }
  }
  free(perm);
  return 1;
}

typedef struct {
  size_t *idx; /* main-archive indices of the samples */
  unsigned char *used;
  size_t count, cap;
} sample_set;

static int sample_add(sample_set *s, size_t index) {
  for (size_t k = 0; k < s->count; k++)
    if (s->idx[k] == index) return 1;
  if (s->count == s->cap) {
    const size_t cap = s->cap ? 2 * s->cap : 64;
    size_t *i2 = realloc(s->idx, cap * sizeof *i2);
    if (!i2) return 0;
    s->idx = i2;
    unsigned char *u2 = realloc(s->used, cap);
    if (!u2) return 0;
    s->used = u2;
    s->cap = cap;
  }
  s->idx[s->count] = index;
  s->used[s->count] = 0;
  s->count++;
  return 1;
}

/* Evaluate the points as one batch of jobs and add them to the sample set. */
static eqtune_status eval_points(es_main *m, const es_scalar *s, const double *pts, size_t count,
                                 sample_set *ss, eqtune_error *err) {
  const size_t n = m->pb->n;
  eqtune_status st = es_eval_batch(m, s, pts, count, NULL, err);
  for (size_t k = 0; k < count && st == EQTUNE_OK; k++) {
    const size_t i = es_find(&m->arch, pts + k * n);
    if (i != SIZE_MAX && !sample_add(ss, i))
      st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  }
  return st;
}

/* insertion sort of sample positions by merit, ties by archive index (deterministic) */
static void rank_samples(const es_main *m, const es_scalar *s, const sample_set *ss, size_t *order,
                         es_merit *merit) {
  for (size_t k = 0; k < ss->count; k++) {
    order[k] = k;
    merit[k] = es_merit_of(m->pb, s, &m->arch.ev[ss->idx[k]]);
  }
  for (size_t i = 1; i < ss->count; i++) {
    const size_t t = order[i];
    size_t j = i;
    while (j > 0) {
      const size_t p = order[j - 1];
      const int t_better = es_better(&merit[t], &merit[p]) ||
                           (!es_better(&merit[p], &merit[t]) && ss->idx[t] < ss->idx[p]);
      if (!t_better) break;
      order[j] = p;
      j--;
    }
    order[j] = t;
  }
}

/* One variable: round 0 a uniform grid of `want` points over the range, each later round the
 * midpoints of the current grid (*grid points, *spacing apart in the unit interval). */
static void grid_samples(const es_problem *pb, int round, size_t want, size_t *grid, double *spacing, double *pts) {
  const double range = pb->ub[0] - pb->lb[0];
  if (round == 0) {
    for (size_t k = 0; k < want; k++)
      pts[k] = want > 1 ? pb->lb[0] + range * (double)k / (double)(want - 1) : 0.5 * (pb->lb[0] + pb->ub[0]);
    *spacing = want > 1 ? 1.0 / (double)(want - 1) : 1.0;
  } else {
    for (size_t k = 0; k < want; k++) pts[k] = pb->lb[0] + range * *spacing * ((double)k + 0.5);
    *spacing *= 0.5;
    *grid = 2 * *grid - 1;
  }
}

/* The samples that qualify as starts (MLSL): in merit order, not used yet, with no better
 * sample and no optimum found within rad (es_distance); up to ES_BATCH into pos; returns how many. */
static size_t qualifying_starts(const es_main *m, const sample_set *ss, const size_t *order, const size_t *optima,
                                size_t optima_count, double rad, size_t *pos) {
  const es_problem *pb = m->pb;
  size_t take = 0;
  for (size_t a = 0; a < ss->count && take < ES_BATCH; a++) {
    const size_t c = order[a];
    if (ss->used[c]) continue;
    const double *xc = es_x(&m->arch, ss->idx[c]);
    int near = 0;
    for (size_t b = 0; b < a && !near; b++) near = es_distance(pb, es_x(&m->arch, ss->idx[order[b]]), xc) < rad;
    for (size_t o = 0; o < optima_count && !near; o++) near = es_distance(pb, es_x(&m->arch, optima[o]), xc) < rad;
    if (near) continue;
    pos[take++] = c;
  }
  return take;
}

/* A local search's result bi among the distinct optima: it replaces the optimum it is not
 * distinct from when better, else it is added (up to cap). */
static void add_optimum(const es_main *m, const es_scalar *s, size_t bi, size_t *optima, size_t cap, size_t *count) {
  if (bi == SIZE_MAX) return;
  const es_problem *pb = m->pb;
  const es_merit mb = es_merit_of(pb, s, &m->arch.ev[bi]);
  int same = 0;
  for (size_t o = 0; o < *count && !same; o++) {
    if (es_distinct(pb, es_x(&m->arch, bi), es_x(&m->arch, optima[o]))) continue;
    same = 1;
    const es_merit mo = es_merit_of(pb, s, &m->arch.ev[optima[o]]);
    if (es_better(&mb, &mo)) optima[o] = bi;
  }
  if (!same && *count < cap) optima[(*count)++] = bi;
}

eqtune_status es_multistart(es_main *m, const es_scalar *s, size_t budget, es_job_kind local,
                            size_t *optima, size_t optima_cap, size_t *optima_count,
                            es_multistart_report *rep, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n;
  es_multistart_report r0 = {0};
  r0.local = local;
  *optima_count = 0;
  const size_t limit = m->evaluations + (budget < m->budget - m->evaluations ? budget : m->budget - m->evaluations);
#define LEFT (limit > m->evaluations ? limit - m->evaluations : 0)
  uint64_t rng = (uint64_t)pb->seed * 0x2545F4914F6CDD1DULL + 0x5851F42D4C957F2DULL;
  sample_set ss = {0};
  double *pts = NULL;
  size_t *order = NULL;
  es_merit *merit = NULL;
  es_job *jobs = NULL;
  eqtune_status st = EQTUNE_OK;
  if (n == 0) goto done;
  const size_t cap_local = n == 1 ? 30 : (40 * n > 60 ? 40 * n : 60);
  const size_t min_local = n == 1 ? 6 : 5 * n;
  size_t grid = 0; /* 1-D: current grid points (0..grid-1 over the range) */
  double spacing = 1.0; /* of the current samples in the unit cube (1-D) */
  jobs = calloc(ES_BATCH, sizeof *jobs);
  if (!jobs) goto oom;
  for (int round = 0; !m->stopped && !m->interrupted; round++) {
    /* ---- samples ---- */
    size_t want;
    if (n == 1) {
      if (round == 0) {
        want = LEFT / 4 < 8 ? 8 : (LEFT / 4 > 48 ? 48 : LEFT / 4);
        grid = want;
      } else {
        want = grid - 1; /* the midpoints */
      }
    } else {
      want = round == 0 ? 20 * n : 10 * n;
      if (want < 10) want = 10;
    }
    if (round > 0 && want + min_local > LEFT) break;
    if (want > LEFT) want = LEFT;
    if (want == 0) break;
    free(pts);
    pts = malloc(want * n * sizeof *pts);
    if (!pts) goto oom;
    if (n == 1) grid_samples(pb, round, want, &grid, &spacing, pts);
    else if (!lhs(pb, want, &rng, pts)) goto oom;
    const size_t before = m->evaluations;
    if ((st = eval_points(m, s, pts, want, &ss, err)) != EQTUNE_OK) goto done;
    r0.sample_evaluations += m->evaluations - before;
    r0.rounds++;
    /* ---- local searches from the samples that qualify, until none does ---- */
    free(order);
    free(merit);
    order = malloc(ss.count * sizeof *order);
    merit = malloc(ss.count * sizeof *merit);
    if (!order || !merit) goto oom;
    for (;;) {
      if (m->stopped || m->interrupted || LEFT < min_local) goto done;
      rank_samples(m, s, &ss, order, merit);
      double radius;
      if (n == 1) {
        radius = 1.5 * spacing; /* the grid's local minima */
      } else {
        const double N = (double)ss.count;
        radius = pow(tgamma(1.0 + 0.5 * (double)n) * 2.0 * log(N) / N, 1.0 / (double)n) / sqrt(3.14159265358979323846);
      }
      /* es_distance is an RMS over the coordinates: the unit-cube distance over sqrt(n) */
      const double rad = radius / sqrt((double)n);
      size_t pos[ES_BATCH];
      size_t take = qualifying_starts(m, &ss, order, optima, *optima_count, rad, pos);
      if (take == 0) break; /* next round of samples */
      size_t share = LEFT / take;
      while (take > 1 && share < min_local) share = LEFT / --take;
      if (share > cap_local) share = cap_local;
      for (size_t k = 0; k < take; k++) {
        es_job *j = &jobs[k];
        memset(j, 0, sizeof *j);
        j->kind = local;
        j->scal = *s;
        j->x0 = es_x(&m->arch, ss.idx[pos[k]]);
        j->step_frac = n == 1 ? spacing : 0.1;
        j->budget = share;
        j->xtol_rel = 1e-6;
        ss.used[pos[k]] = 1;
      }
      /* x0 points into the archive, which grows while merging: copy them first */
      double *x0s = malloc(take * n * sizeof *x0s);
      if (!x0s) goto oom;
      for (size_t k = 0; k < take; k++) {
        memcpy(x0s + k * n, jobs[k].x0, n * sizeof *x0s);
        jobs[k].x0 = x0s + k * n;
      }
      const size_t before_l = m->evaluations;
      st = es_run_jobs(m, jobs, take, err);
      free(x0s);
      if (st != EQTUNE_OK) goto done;
      r0.local_evaluations += m->evaluations - before_l;
      r0.local_searches += take;
      for (size_t k = 0; k < take; k++) add_optimum(m, s, jobs[k].best, optima, optima_cap, optima_count);
    }
  }
done:
#undef LEFT
  es_sort_by_merit(m, s, optima, *optima_count); /* best first */
  r0.samples = ss.count;
  if (rep) *rep = r0;
  free(ss.idx);
  free(ss.used);
  free(pts);
  free(order);
  free(merit);
  free(jobs);
  return st;
oom:
  st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  goto done;
}
