/* Differential evolution (search_internal.h, es_de): the population stage of the auto strategy
 * for more variables than the CMA-ES stages take (n > ES_CMA_MAX_N). */
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* Differential evolution seeded by the archive: the population is the best pairwise distinct
 * designs evaluated so far (samples and local-search points), then generations of
 * current-to-pbest/1/bin (JADE, Zhang & Sanderson 2009) with jDE's self-adapted F and CR
 * (Brest et al. 2006), selection by Deb's feasibility rules (es_better). A generation is one
 * batch of jobs. Returns the best population member in *best_io. */
eqtune_status es_de(es_main *m, const es_scalar *s, size_t budget, size_t *best_io,
                    size_t *gens_out, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n;
  const size_t limit = m->evaluations + (budget < m->budget - m->evaluations ? budget : m->budget - m->evaluations);
  size_t np = 8 * n;
  if (np < 8) np = 8;
  uint64_t rng = (uint64_t)pb->seed * 0xD6E8FEB86659FD93ULL + 0xA0761D6478BD642FULL;
  size_t *pop = malloc(np * sizeof *pop), *order = malloc(m->arch.count * sizeof *order);
  es_merit *mer = malloc(m->arch.count * sizeof *mer), *pm = malloc(np * sizeof *pm);
  double *F = malloc(np * sizeof *F), *CR = malloc(np * sizeof *CR), *tF = malloc(np * sizeof *tF),
         *tCR = malloc(np * sizeof *tCR), *trial = malloc(np * n * sizeof *trial);
  es_job *jobs = calloc(np, sizeof *jobs);
  eqtune_status st = EQTUNE_OK;
  size_t gens = 0;
  if (!pop || !order || !mer || !pm || !F || !CR || !tF || !tCR || !trial || !jobs) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  /* the initial population: the archive by merit, pairwise more than 2 % (RMS) apart */
  const size_t A = m->arch.count;
  for (size_t i = 0; i < A; i++) {
    order[i] = i;
    mer[i] = es_merit_of(pb, s, &m->arch.ev[i]);
  }
  for (size_t i = 1; i < A; i++) { /* insertion sort, ties by index */
    const size_t t = order[i];
    size_t j = i;
    while (j > 0 && es_better(&mer[t], &mer[order[j - 1]])) {
      order[j] = order[j - 1];
      j--;
    }
    order[j] = t;
  }
  size_t cnt = 0;
  for (size_t a = 0; a < A && cnt < np; a++) {
    int ok = 1;
    for (size_t b = 0; b < cnt && ok; b++) ok = es_distance(pb, es_x(&m->arch, order[a]), es_x(&m->arch, pop[b])) > 0.02;
    if (ok) pop[cnt++] = order[a];
  }
  if (cnt < 4) goto done;
  np = cnt;
  for (size_t i = 0; i < np; i++) {
    F[i] = 0.5;
    CR[i] = 0.9;
    pm[i] = mer[pop[i]];
  }
  const double pfrac = 0.2;
  while (!m->stopped && !m->interrupted) {
    const size_t left = limit > m->evaluations ? limit - m->evaluations : 0;
    if (left < np / 2 || left == 0) break;
    const size_t take = left < np ? left : np;
    /* the p best of the population */
    size_t rank[1024];
    const size_t nr = np < 1024 ? np : 1024;
    for (size_t i = 0; i < nr; i++) rank[i] = i;
    for (size_t i = 1; i < nr; i++) {
      const size_t t = rank[i];
      size_t j = i;
      while (j > 0 && es_better(&pm[t], &pm[rank[j - 1]])) {
        rank[j] = rank[j - 1];
        j--;
      }
      rank[j] = t;
    }
    size_t npb = (size_t)(pfrac * (double)np);
    if (npb < 2) npb = 2;
    for (size_t i = 0; i < take; i++) {
      tF[i] = es_rng_uniform(&rng) < 0.1 ? 0.1 + 0.9 * es_rng_uniform(&rng) : F[i];
      tCR[i] = es_rng_uniform(&rng) < 0.1 ? es_rng_uniform(&rng) : CR[i];
      const size_t b = rank[es_rng_next(&rng) % npb];
      size_t r1, r2;
      do r1 = (size_t)(es_rng_next(&rng) % np); while (r1 == i);
      do r2 = (size_t)(es_rng_next(&rng) % np); while (r2 == i || r2 == r1);
      const double *xi = es_x(&m->arch, pop[i]), *xb = es_x(&m->arch, pop[b]);
      const double *x1 = es_x(&m->arch, pop[r1]), *x2 = es_x(&m->arch, pop[r2]);
      const size_t jr = (size_t)(es_rng_next(&rng) % n);
      double *u = trial + i * n;
      for (size_t j = 0; j < n; j++) {
        double v = xi[j] + tF[i] * (xb[j] - xi[j]) + tF[i] * (x1[j] - x2[j]);
        if (v < pb->lb[j]) v = 0.5 * (pb->lb[j] + xi[j]);
        if (v > pb->ub[j]) v = 0.5 * (pb->ub[j] + xi[j]);
        u[j] = (j == jr || es_rng_uniform(&rng) < tCR[i]) ? v : xi[j];
      }
      memset(&jobs[i], 0, sizeof jobs[i]);
      jobs[i].kind = ES_JOB_EVAL;
      jobs[i].scal = *s;
      jobs[i].x0 = u;
      jobs[i].budget = 1;
    }
    if ((st = es_run_jobs(m, jobs, take, err)) != EQTUNE_OK) goto done;
    gens++;
    for (size_t i = 0; i < take; i++) {
      const size_t k = es_find(&m->arch, trial + i * n);
      if (k == SIZE_MAX) continue;
      const es_merit mk = es_merit_of(pb, s, &m->arch.ev[k]);
      if (!es_better(&pm[i], &mk)) { /* the trial is at least as good */
        pop[i] = k;
        pm[i] = mk;
        F[i] = tF[i];
        CR[i] = tCR[i];
      }
    }
  }
  {
    size_t b = 0;
    for (size_t i = 1; i < np; i++)
      if (es_better(&pm[i], &pm[b])) b = i;
    if (es_better(&pm[b], &mer[*best_io]) || 1) {
      const es_merit cur = es_merit_of(pb, s, &m->arch.ev[*best_io]);
      if (es_better(&pm[b], &cur)) *best_io = pop[b];
    }
  }
done:
  if (gens_out) *gens_out = gens;
  free(pop);
  free(order);
  free(mer);
  free(pm);
  free(F);
  free(CR);
  free(tF);
  free(tCR);
  free(trial);
  free(jobs);
  return st;
}
