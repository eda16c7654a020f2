/* Budgets above ES_BASE_BUDGET: the auto search is run as a sequence of independent searches.
 *
 * One auto search divides its budget among its stages in proportion (the race, the hops, the
 * reserve), so with another budget it follows another path and can end in a worse basin: a
 * search of 15 000 evaluations was not always as good as one of 3000 with the same seed. Here a
 * larger budget first runs exactly the search of ES_BASE_BUDGET (the default budget) with the
 * given seed, then further searches of ES_BASE_BUDGET each with seeds derived from it (the last
 * one takes what is left), and reports the best of all. So for a given seed a budget of
 * k·ES_BASE_BUDGET or more is never worse than k·ES_BASE_BUDGET, and any budget above
 * ES_BASE_BUDGET never worse than ES_BASE_BUDGET; independent restarts are also what raises the
 * chance of reaching the best basin (docs/search.md: with per-search success p, k searches miss
 * it with probability (1 − p)^k). Each search is bit for bit the same for any thread count, so
 * the sequence is too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* the seed of the k-th search (k >= 1) of a sequence that starts with `seed` */
static unsigned long restart_seed(unsigned long seed, size_t k) {
  uint64_t s = (uint64_t)seed ^ ((uint64_t)k * 0xD1B54A32D192ED03ULL);
  return (unsigned long)es_rng_next(&s);
}

/* the progress of the whole sequence: evaluations so far and the best value of every search */
typedef struct {
  const eqtune_optimizer_settings *set;
  size_t offset;
  double best;
} restart_progress;

static int on_progress(void *user, size_t evaluations, double best_value) {
  restart_progress *r = user;
  const double b = best_value < r->best ? best_value : r->best;
  return r->set->progress(r->set->progress_user, r->offset + evaluations, b);
}

/* a is better than b: feasible first, then the lower value */
static int point_better(const eqtune_design_point *a, const eqtune_design_point *b) {
  if (a->feasible != b->feasible) return a->feasible > b->feasible;
  return a->value < b->value;
}

static int point_copy(eqtune_design_point *dst, const eqtune_design_point *src, size_t n) {
  *dst = *src;
  dst->x = malloc((n ? n : 1) * sizeof *dst->x);
  if (!dst->x) return 0;
  if (n) memcpy(dst->x, src->x, n * sizeof *dst->x);
  return 1;
}

/* the design points of several searches' lists merged: best first, pairwise distinct (the rule of
 * es_distinct), at most cap, none within the distinct radius of `exclude` (NULL: none). The
 * points are copied. Returns the count, or SIZE_MAX when out of memory. */
static size_t merge_points(const es_problem *pb, const eqtune_design_point *const *lists, const size_t *counts,
                           size_t nlists, const double *exclude, int feasible_only, size_t cap,
                           eqtune_design_point *out) {
  size_t total = 0;
  for (size_t l = 0; l < nlists; l++) total += counts[l];
  const eqtune_design_point **all = malloc((total ? total : 1) * sizeof *all);
  if (!all) return SIZE_MAX;
  size_t cnt = 0;
  for (size_t l = 0; l < nlists; l++)
    for (size_t i = 0; i < counts[l]; i++)
      if (!feasible_only || lists[l][i].feasible) all[cnt++] = &lists[l][i];
  for (size_t i = 1; i < cnt; i++) { /* stable: equal values keep the order of the searches */
    const eqtune_design_point *k = all[i];
    size_t j = i;
    while (j > 0 && point_better(k, all[j - 1])) {
      all[j] = all[j - 1];
      j--;
    }
    all[j] = k;
  }
  size_t kept = 0;
  for (size_t i = 0; i < cnt && kept < cap; i++) {
    int ok = !exclude || es_distinct(pb, all[i]->x, exclude);
    for (size_t a = 0; ok && a < kept; a++) ok = es_distinct(pb, all[i]->x, out[a].x);
    if (!ok) continue;
    if (!point_copy(&out[kept], all[i], pb->n)) {
      for (size_t a = 0; a < kept; a++) free(out[a].x);
      free(all);
      return SIZE_MAX;
    }
    kept++;
  }
  free(all);
  return kept;
}

/* The searches' outcomes as one: the best search's best design and constraint values, the first
 * search's start, the alternatives and local optima of all of them merged. Takes ownership of
 * runs[best]'s best, start and constraints. */
static eqtune_status combine(const es_problem *pb, const eqtune_optimizer_settings *set, eqtune_optimizer_outcome *runs,
                             size_t count, size_t best, eqtune_optimizer_outcome *out, eqtune_error *err) {
  const size_t n = pb->n;
  memset(out, 0, sizeof *out);
  out->dimension = n;
  for (size_t k = 0; k < count; k++) {
    out->evaluations += runs[k].evaluations;
    out->interrupted |= runs[k].interrupted;
  }
  out->best = runs[best].best;
  runs[best].best.x = NULL;
  out->start = runs[0].start;
  runs[0].start.x = NULL;
  out->constraint_count = runs[best].constraint_count;
  out->constraints = runs[best].constraints;
  runs[best].constraints = NULL;
  runs[best].constraint_count = 0;
  /* alternatives: each search's alternatives and the other searches' bests */
  const eqtune_design_point **lists = malloc(2 * count * sizeof *lists);
  size_t *counts = malloc(2 * count * sizeof *counts);
  if (!lists || !counts) goto oom;
  size_t nl = 0;
  for (size_t k = 0; k < count; k++) {
    lists[nl] = runs[k].alternatives;
    counts[nl++] = runs[k].alternative_count;
    if (k != best) {
      lists[nl] = &runs[k].best;
      counts[nl++] = 1;
    }
  }
  if (set->alternatives > 0) {
    out->alternatives = calloc(set->alternatives, sizeof *out->alternatives);
    if (!out->alternatives) goto oom;
    const size_t a = merge_points(pb, lists, counts, nl, out->best.x, 1, set->alternatives, out->alternatives);
    if (a == SIZE_MAX) goto oom;
    out->alternative_count = a;
  }
  /* local optima: the best design's basin first, then every search's optima */
  size_t total = 1;
  for (size_t k = 0; k < count; k++) total += runs[k].local_optimum_count;
  nl = 0;
  lists[nl] = &out->best;
  counts[nl++] = 1;
  for (size_t k = 0; k < count; k++) {
    lists[nl] = runs[k].local_optima;
    counts[nl++] = runs[k].local_optimum_count;
  }
  out->local_optima = calloc(total, sizeof *out->local_optima);
  out->local_optimum_distance = calloc(total, sizeof *out->local_optimum_distance);
  if (!out->local_optima || !out->local_optimum_distance) goto oom;
  const size_t lo = merge_points(pb, lists, counts, nl, NULL, 0, total, out->local_optima);
  if (lo == SIZE_MAX) goto oom;
  out->local_optimum_count = lo;
  for (size_t k = 0; k < lo; k++) out->local_optimum_distance[k] = es_distance(pb, out->local_optima[k].x, out->best.x);
  free(lists);
  free(counts);
  return EQTUNE_OK;
oom:
  free(lists);
  free(counts);
  eqtune_optimizer_outcome_free(out);
  return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
}

eqtune_status es_optimize_auto(const eqtune_design *d, const eqtune_analysis *an,
                               const eqtune_optimizer_settings *set,
                               eqtune_optimizer_outcome *out, eqtune_error *err) {
  const size_t budget = es_clamp_budget(set->max_evaluations);
  if (budget <= ES_BASE_BUDGET || eqtune_design_dimension(d) < 2) return es_optimize_auto_once(d, an, set, out, err);
  es_problem pb;
  eqtune_status st = es_problem_init(&pb, d, an, &set->constraints, err);
  if (st != EQTUNE_OK) return st;
  /* the searches' outcomes, grown as they run (a budget near LONG_MAX is a search until stopped) */
  const size_t count = budget / ES_BASE_BUDGET + (budget % ES_BASE_BUDGET != 0);
  size_t cap = count < 8 ? count : 8;
  eqtune_optimizer_outcome *runs = calloc(cap, sizeof *runs);
  if (!runs) {
    es_problem_free(&pb);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  }
  const double t0 = es_now();
  restart_progress rp = {set, 0, INFINITY};
  size_t done = 0, best = 0, used = 0;
  for (size_t k = 0; k < count; k++) {
    if (k == cap) {
      eqtune_optimizer_outcome *grown = realloc(runs, 2 * cap * sizeof *runs);
      if (!grown) {
        st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
        break;
      }
      runs = grown;
      memset(runs + cap, 0, cap * sizeof *runs);
      cap *= 2;
    }
    eqtune_optimizer_settings sk = *set;
    const size_t left = budget - used;
    sk.max_evaluations = (long)(left < ES_BASE_BUDGET ? left : ES_BASE_BUDGET);
    if (k > 0) sk.seed = restart_seed(set->seed, k);
    if (set->max_time_s > 0) {
      sk.max_time_s = set->max_time_s - (es_now() - t0);
      if (sk.max_time_s <= 0) break;
    }
    if (set->progress) {
      rp.offset = used;
      sk.progress = on_progress;
      sk.progress_user = &rp;
    }
    if ((st = es_optimize_auto_once(d, an, &sk, &runs[k], err)) != EQTUNE_OK) {
      /* stopped before a later search's first evaluation: the searches before it stand */
      if (st == EQTUNE_EINTERRUPTED && done > 0) {
        st = EQTUNE_OK;
        runs[done - 1].interrupted = 1;
      }
      break;
    }
    done++;
    used += runs[k].evaluations;
    if (k > 0 && point_better(&runs[k].best, &runs[best].best)) best = k;
    if (runs[k].best.value < rp.best) rp.best = runs[k].best.value;
    if (runs[k].interrupted) break;
  }
  if (st == EQTUNE_OK && done > 0) {
    char first[sizeof out->stages];
    snprintf(first, sizeof first, "%s", runs[best].stages);
    if ((st = combine(&pb, set, runs, done, best, out, err)) == EQTUNE_OK) {
      /* the best search's stages after the count; cut at the end of the field */
      int len = snprintf(out->stages, sizeof out->stages,
                         "%zu independent searches of up to %d evaluations, the best from search %zu: ", done,
                         ES_BASE_BUDGET, best + 1);
      if (len > 0 && (size_t)len < sizeof out->stages) {
        const size_t room = sizeof out->stages - (size_t)len - 1, fl = strlen(first);
        memcpy(out->stages + len, first, fl < room ? fl : room);
        out->stages[(size_t)len + (fl < room ? fl : room)] = '\0';
      }
    }
  }
  for (size_t k = 0; k < done; k++) eqtune_optimizer_outcome_free(&runs[k]);
  free(runs);
  es_problem_free(&pb);
  return st;
}
