/* The local searches of the auto strategy (search_internal.h): the starts of distinct basins
 * (es_pick_starts), coordinate scans, local searches from archive designs and the compass
 * search. */
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* Up to k starts (the race's, the basin hops' refinement): the archive's best designs by merit,
 * pairwise more than min_dist (RMS, unit cube) apart, so that each lies in another basin. */
size_t es_pick_starts(const es_main *m, const es_scalar *s, size_t k, double min_dist, size_t *out) {
  const size_t A = m->arch.count;
  size_t cnt = 0;
  es_merit *mer = malloc((A ? A : 1) * sizeof *mer);
  unsigned char *taken = calloc(A ? A : 1, 1);
  if (!mer || !taken) goto done;
  for (size_t i = 0; i < A; i++) mer[i] = es_merit_of(m->pb, s, &m->arch.ev[i]);
  while (cnt < k) {
    size_t b = SIZE_MAX;
    for (size_t i = 0; i < A; i++) {
      if (taken[i]) continue;
      if (b == SIZE_MAX || es_better(&mer[i], &mer[b])) b = i;
    }
    if (b == SIZE_MAX) break;
    taken[b] = 1;
    int far = 1;
    for (size_t q = 0; q < cnt && far; q++) far = es_distance(m->pb, es_x(&m->arch, b), es_x(&m->arch, out[q])) > min_dist;
    if (far) out[cnt++] = b;
  }
done:
  free(mer);
  free(taken);
  return cnt;
}
eqtune_status es_scan(es_main *m, const es_scalar *s, size_t *best_io, size_t levels,
                      size_t local_budget, es_job_kind local, size_t *used, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n, cnt = n * levels;
  const size_t before = m->evaluations;
  double *pts = malloc(cnt * n * sizeof *pts);
  size_t *idx = malloc((cnt ? cnt : 1) * sizeof *idx);
  eqtune_status st = EQTUNE_OK;
  if (!pts || !idx) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  const double *xb = es_x(&m->arch, *best_io);
  for (size_t i = 0; i < n; i++)
    for (size_t k = 0; k < levels; k++) {
      double *p = pts + (i * levels + k) * n;
      memcpy(p, xb, n * sizeof *p);
      p[i] = pb->lb[i] + (pb->ub[i] - pb->lb[i]) * ((double)k + 0.5) / (double)levels;
    }
  if ((st = es_eval_batch(m, s, pts, cnt, idx, err)) != EQTUNE_OK) goto done;
  /* the best scan points distinct from the best design and from each other */
  size_t pick[ES_BATCH], pick_var[ES_BATCH], take = 0;
  es_merit pm[ES_BATCH];
  const double *xbest = es_x(&m->arch, *best_io);
  /* candidates: scan points that moved their variable by more than a quarter of its range (a
   * jump to another basin, not a step a local search would make), at most one per variable */
  for (size_t c = 0; c < cnt; c++) {
    if (idx[c] == SIZE_MAX) continue;
    const size_t k = idx[c], var = c / levels;
    if (fabs(es_x(&m->arch, k)[var] - xbest[var]) <= 0.25 * (pb->ub[var] - pb->lb[var])) continue;
    const es_merit mk = es_merit_of(pb, s, &m->arch.ev[k]);
    int dup = 0; /* a better candidate of the same variable already picked */
    for (size_t q = 0; q < take && !dup; q++) {
      const size_t qv = pick_var[q];
      if (qv != var) continue;
      dup = 1;
      if (es_better(&mk, &pm[q])) { /* replace it: remove q, insert below */
        for (size_t r = q; r + 1 < take; r++) {
          pm[r] = pm[r + 1];
          pick[r] = pick[r + 1];
          pick_var[r] = pick_var[r + 1];
        }
        take--;
        dup = 0;
      }
    }
    if (dup) continue;
    size_t p = take < ES_BATCH ? take++ : ES_BATCH;
    if (p == ES_BATCH) {
      if (!es_better(&mk, &pm[ES_BATCH - 1])) continue;
      p = ES_BATCH - 1;
    }
    while (p > 0 && es_better(&mk, &pm[p - 1])) {
      pm[p] = pm[p - 1];
      pick[p] = pick[p - 1];
      pick_var[p] = pick_var[p - 1];
      p--;
    }
    pm[p] = mk;
    pick[p] = k;
    pick_var[p] = var;
  }
  int improved;
  st = es_local_from(m, s, pick, take, local, local_budget, best_io, &improved, err);
done:
  *used = m->evaluations - before;
  free(pts);
  free(idx);
  return st;
}

eqtune_status es_local_from(es_main *m, const es_scalar *s, const size_t *starts, size_t count, es_job_kind kind,
                            size_t budget, size_t *best_io, int *improved, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n;
  *improved = 0;
  if (count == 0) return EQTUNE_OK;
  double *x0s = malloc(count * n * sizeof *x0s); /* the starts' copies: the archive may grow */
  es_job *lj = calloc(count, sizeof *lj);
  eqtune_status st = EQTUNE_OK;
  if (!x0s || !lj) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  const int tracked = kind == ES_JOB_TRACK;
  for (size_t k = 0; k < count; k++) {
    memcpy(x0s + k * n, es_x(&m->arch, starts[k]), n * sizeof *x0s);
    lj[k] = (es_job){.kind = kind, .scal = *s, .x0 = x0s + k * n, .step_frac = tracked ? 0.01 : 0.05,
                     .budget = budget, .xtol_rel = tracked ? 1e-10 : 1e-6};
  }
  if ((st = es_run_jobs(m, lj, count, err)) != EQTUNE_OK) goto done;
  es_merit mb = es_merit_of(pb, s, &m->arch.ev[*best_io]);
  for (size_t k = 0; k < count; k++) {
    if (lj[k].best == SIZE_MAX) continue;
    const es_merit mk = es_merit_of(pb, s, &m->arch.ev[lj[k].best]);
    if (es_better(&mk, &mb)) {
      *best_io = lj[k].best;
      mb = mk;
      *improved = 1;
    }
  }
done:
  free(x0s);
  free(lj);
  return st;
}

/* Compass search (Kolda, Lewis & Torczon 2003) from the best design: the 2n points ±h along each
 * variable (h a fraction of its range) as one batch; move to the best if it is better (and try
 * the same step again), else halve h. Only comparisons, so it is not misled where the objective
 * jumps (a peak changing identity), where the optimum of a peak sum often sits. */
eqtune_status es_compass(es_main *m, const es_scalar *s, size_t budget, double h0,
                         size_t *best_io, size_t *used, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n, before = m->evaluations;
  const size_t limit = m->evaluations + (budget < m->budget - m->evaluations ? budget : m->budget - m->evaluations);
  double *pts = malloc(2 * n * n * sizeof *pts);
  size_t *idx = malloc((n ? 2 * n : 1) * sizeof *idx);
  eqtune_status st = EQTUNE_OK;
  if (!pts || !idx) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  double h = h0;
  while (h > 1e-6 && !m->stopped && !m->interrupted) {
    const size_t left = limit > m->evaluations ? limit - m->evaluations : 0;
    if (left == 0) break;
    const double *xb = es_x(&m->arch, *best_io);
    size_t cnt = 0;
    for (size_t i = 0; i < n; i++)
      for (int sg = -1; sg <= 1; sg += 2) {
        double *p = pts + cnt * n;
        memcpy(p, xb, n * sizeof *p);
        p[i] = fmin(pb->ub[i], fmax(pb->lb[i], xb[i] + sg * h * (pb->ub[i] - pb->lb[i])));
        if (p[i] == xb[i]) continue;
        cnt++;
      }
    if (cnt > left) cnt = left;
    if ((st = es_eval_batch(m, s, pts, cnt, idx, err)) != EQTUNE_OK) goto done;
    es_merit mb = es_merit_of(pb, s, &m->arch.ev[*best_io]);
    size_t nb = SIZE_MAX;
    for (size_t k = 0; k < cnt; k++) {
      if (idx[k] == SIZE_MAX) continue;
      const es_merit mk = es_merit_of(pb, s, &m->arch.ev[idx[k]]);
      if (es_better(&mk, &mb)) {
        mb = mk;
        nb = idx[k];
      }
    }
    if (nb != SIZE_MAX) *best_io = nb;
    else h *= 0.5;
  }
done:
  *used = m->evaluations - before;
  free(pts);
  free(idx);
  return st;
}
