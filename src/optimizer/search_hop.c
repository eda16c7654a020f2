/* Basin hops of the auto strategy (search_internal.h, docs/search.md "Basin hops").
 *
 * Why. Where the race ends, the search is at the bottom of one basin; the nearest better basins
 * differ in two variables at once, and they look worse than where the search is until they are
 * refined. Measured on emu-trailer-layout (seeds 1-30 of the strategy before this stage): from the
 * ends of 11 missing runs, a grid over every pair of variables (4 x 4 levels, the others kept) and
 * tracked searches of 200 evaluations from its 3 best points reached the optimum (<= 0.128937)
 * from 7. Four of those ends (battery mount at 14 Hz, 0.1336) need the compressor's position and
 * the battery's mount frequency moved together: 0.1336 -> 0.1313 on the grid, 0.12868 after the
 * tracked search; no single-variable scan finds it. A grid point is usually *worse* than the best
 * (0.1309 against 0.1290 on seed 6) and is the optimum's basin all the same, so the local
 * searches start from the best grid points whatever their value.
 *
 * For layouts the other neighbour is the order of the units: on metro-6var two orders of the
 * three units end 0.3 % apart (0.027640 and the best known 0.027560), and no continuous move
 * joins them, as a unit cannot pass its neighbour without violating the gap. Swapping two units'
 * positions and a tracked search joins them in 60 evaluations. A swap usually violates a gap (the
 * units have other lengths), so the permutations are ranked by their objective value alone, and
 * the one of the lowest gets a local search of its own.
 *
 * Before the first round, the best design and the best of another basin are refined (local
 * searches of ES_HOP_LOCAL each, one batch), and the rounds start from the better. The right basin
 * looks worse than a wrong one until it is refined: on emu seed 2 the best after the race is
 * 0.13587 and a design of another basin 0.13793; tracked searches of 100 take them to 0.13587 and
 * 0.13377, and the round from the second reaches the optimum, 0.12869, where the round from the
 * first finds nothing. Measured over seeds 1-90 of emu-trailer-layout and 1-40 of metro-6var
 * (docs/search.md "Basin hops"): 73 and 31 meet the target, without the refinement 68 and 27.
 *
 * After the hops, search.c spends part of the final reserve the same way (es_refine_basins on the
 * 2nd to 4th of the best distinct designs, ES_LATE_REFINE of ES_LATE_LOCAL): the compass search
 * and the polish it takes from seldom change a design the tracked search has finished, and
 * another basin sometimes overtakes once refined (metro-6var seed 2: 0.029138 -> 0.027588).
 *
 * Before that, the mount frequencies are permuted among the units (es_permute_mounts). Which unit
 * is tuned to which frequency is a discrete choice like the order: two mounts cannot trade their
 * tunings by a continuous step without passing through each other's, where the design is worse.
 * On metro-6var seed 3 the search ended at 0.029831 with the battery's mount at 10.97 Hz and the
 * resistor's at 8.67 Hz; the best of that order of the units, 0.027588, has them the other way
 * round. The permutations are ranked by value as the orders are, but a permuted design is far from
 * its own optimum (the swap that works ranks second or third of five), so three of them get tracked
 * searches, not one; and not inside the rounds, where that cost more than it found on
 * emu-trailer-layout (docs/search.md "Mount frequencies permuted"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* the variables of one parameter kind: the units' order is permuted among the positions, the
 * mount assignment among the frequencies */
static size_t param_variables(const es_problem *pb, eqtune_param q, size_t *idx, size_t cap) {
  size_t np = 0;
  for (size_t i = 0; i < pb->n && np < cap; i++)
    if (eqtune_design_param(pb->design, i) == q) idx[np++] = i;
  return np;
}

static size_t position_variables(const es_problem *pb, size_t *idx, size_t cap) {
  return param_variables(pb, EQTUNE_PARAM_POSITION, idx, cap);
}

/* Non-identity permutations of np values (positions or mount frequencies): all of them for
 * np <= 3 (1 or 5), the pairwise swaps beyond (np(np-1)/2). */
static size_t permutation_count(size_t np) {
  if (np < 2) return 0;
  if (np == 2) return 1;
  if (np == 3) return 5;
  return np * (np - 1) / 2;
}

/* perm k of the np values (k < permutation_count(np)): target slot a takes the value of slot src[a] */
static void permutation(size_t np, size_t k, size_t *src) {
  for (size_t a = 0; a < np; a++) src[a] = a;
  if (np == 3 && k >= 3) { /* the two cycles */
    for (size_t a = 0; a < 3; a++) src[a] = (a + (k - 2)) % 3;
    return;
  }
  size_t c = 0; /* the k-th pair (a, b), a < b */
  for (size_t a = 0; a < np; a++)
    for (size_t b = a + 1; b < np; b++, c++)
      if (c == k) {
        src[a] = b;
        src[b] = a;
        return;
      }
}

/* p = xb with the values of the np variables idx permuted by permutation k, each clipped to its
 * variable's bounds */
static void permuted(const es_problem *pb, const double *xb, const size_t *idx, size_t np, size_t k, double *p) {
  size_t src[ES_CMA_MAX_N];
  memcpy(p, xb, pb->n * sizeof *p);
  permutation(np, k, src);
  for (size_t a = 0; a < np; a++) {
    const size_t i = idx[a];
    p[i] = fmin(pb->ub[i], fmax(pb->lb[i], xb[idx[src[a]]]));
  }
}

static size_t grid_points(size_t n) { return n * (n - 1) / 2 * ES_HOP_LEVELS * ES_HOP_LEVELS; }

size_t es_hop_round_cost(const es_problem *pb, int trackable) {
  size_t pos[ES_CMA_MAX_N];
  const size_t np = position_variables(pb, pos, ES_CMA_MAX_N), nperm = permutation_count(np);
  return (trackable ? ES_HOP_LOCAL : 0) + grid_points(pb->n) + nperm +
         (ES_HOP_STARTS + (nperm > 0)) * ES_HOP_LOCAL;
}

/* the best evaluated hop point distinct from the best design and from the starts taken; by merit
 * (pairs) or by objective value alone (permutations) */
static size_t pick(const es_main *m, const es_scalar *s, const size_t *idx, size_t from, size_t to,
                   size_t best, const size_t *taken, size_t ntaken, int by_value) {
  const es_problem *pb = m->pb;
  size_t bi = SIZE_MAX;
  es_merit bm = {0};
  for (size_t k = from; k < to; k++) {
    const size_t e = idx[k];
    if (e == SIZE_MAX || !es_distinct(pb, es_x(&m->arch, e), es_x(&m->arch, best))) continue;
    int dup = 0;
    for (size_t t = 0; t < ntaken && !dup; t++)
      dup = e == taken[t] || !es_distinct(pb, es_x(&m->arch, e), es_x(&m->arch, taken[t]));
    if (dup) continue;
    const es_merit me = es_merit_of(pb, s, &m->arch.ev[e]);
    if (isnan(me.value)) continue;
    if (bi == SIZE_MAX || (by_value ? me.value < bm.value : es_better(&me, &bm))) {
      bi = e;
      bm = me;
    }
  }
  return bi;
}

eqtune_status es_refine_basins(es_main *m, const es_scalar *s, size_t k, size_t skip, size_t each, es_job_kind kind,
                               size_t *best_io, int *improved, eqtune_error *err) {
  size_t starts[ES_CMA_MAX_RUNS];
  *improved = 0;
  if (k > ES_CMA_MAX_RUNS) k = ES_CMA_MAX_RUNS;
  const size_t cnt = es_pick_starts(m, s, k, ES_RACE_MIN_DISTANCE, starts);
  if (cnt <= skip) return EQTUNE_OK;
  return es_local_from(m, s, starts + skip, cnt - skip, kind, each, best_io, improved, err);
}

/* one round from *best_io; *improved whether it found a better design */
static eqtune_status hop_round(es_main *m, const es_scalar *s, size_t *best_io, es_job_kind local,
                               int trackable, int *improved, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n;
  size_t pos[ES_CMA_MAX_N];
  const size_t np = position_variables(pb, pos, ES_CMA_MAX_N), nperm = permutation_count(np);
  const size_t ngrid = grid_points(n), cnt = ngrid + nperm;
  const size_t nstarts = ES_HOP_STARTS + (nperm > 0);
  double *pts = malloc((cnt ? cnt : 1) * n * sizeof *pts);
  size_t *idx = malloc((cnt ? cnt : 1) * sizeof *idx);
  eqtune_status st = EQTUNE_OK;
  *improved = 0;
  if (!pts || !idx) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  /* a permutation is meaningful at a local optimum, not on the way to one: converge first */
  if (trackable) {
    const size_t from = *best_io;
    if ((st = es_local_from(m, s, &from, 1, ES_JOB_TRACK, ES_HOP_LOCAL, best_io, improved, err)) != EQTUNE_OK)
      goto done;
  }
  const double *xb = es_x(&m->arch, *best_io);
  size_t c = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++)
      for (size_t a = 0; a < ES_HOP_LEVELS; a++)
        for (size_t b = 0; b < ES_HOP_LEVELS; b++, c++) { /* cell centres, as es_scan */
          double *p = pts + c * n;
          memcpy(p, xb, n * sizeof *p);
          p[i] = pb->lb[i] + (pb->ub[i] - pb->lb[i]) * ((double)a + 0.5) / ES_HOP_LEVELS;
          p[j] = pb->lb[j] + (pb->ub[j] - pb->lb[j]) * ((double)b + 0.5) / ES_HOP_LEVELS;
        }
  for (size_t k = 0; k < nperm; k++, c++) permuted(pb, xb, pos, np, k, pts + c * n);
  if ((st = es_eval_batch(m, s, pts, cnt, idx, err)) != EQTUNE_OK) goto done;
  size_t starts[ES_HOP_STARTS + 1] = {0}, take = 0;
  if (nperm > 0) {
    const size_t e = pick(m, s, idx, ngrid, cnt, *best_io, starts, take, 1);
    if (e != SIZE_MAX) starts[take++] = e;
  }
  while (take < nstarts) {
    const size_t e = pick(m, s, idx, 0, ngrid, *best_io, starts, take, 0);
    if (e == SIZE_MAX) break;
    starts[take++] = e;
  }
  int found;
  if ((st = es_local_from(m, s, starts, take, trackable ? ES_JOB_TRACK : local, ES_HOP_LOCAL, best_io, &found, err)) !=
      EQTUNE_OK)
    goto done;
  if (found) *improved = 1;
done:
  free(pts);
  free(idx);
  return st;
}

eqtune_status es_hop(es_main *m, const es_scalar *s, size_t *best_io, size_t budget, es_job_kind local,
                     int trackable, size_t *rounds, size_t *used, eqtune_error *err) {
  const size_t before = m->evaluations, cost = es_hop_round_cost(m->pb, trackable);
  eqtune_status st = EQTUNE_OK;
  *rounds = 0;
  /* refine the best and another basin's best before choosing where the rounds start */
  if (ES_HOP_REFINE_COST + cost <= budget && m->budget - m->evaluations >= ES_HOP_REFINE_COST + cost) {
    int found;
    st = es_refine_basins(m, s, ES_HOP_REFINE, 0, ES_HOP_LOCAL, trackable ? ES_JOB_TRACK : local, best_io, &found, err);
    if (st != EQTUNE_OK) {
      *used = m->evaluations - before;
      return st;
    }
  }
  /* another round while the last one improved: the new best may have new neighbours */
  for (int improved = 1; improved && *rounds < ES_HOP_ROUNDS && !m->interrupted; (*rounds)++) {
    const size_t spent = m->evaluations - before;
    if (spent + cost > budget || m->budget - m->evaluations < cost) break;
    if ((st = hop_round(m, s, best_io, local, trackable, &improved, err)) != EQTUNE_OK) break;
  }
  *used = m->evaluations - before;
  return st;
}

size_t es_mount_permutation_cost(const es_problem *pb) {
  size_t fq[ES_CMA_MAX_N];
  const size_t nperm = permutation_count(param_variables(pb, EQTUNE_PARAM_FREQUENCY, fq, ES_CMA_MAX_N));
  return nperm ? nperm + (nperm < ES_MOUNT_STARTS ? nperm : ES_MOUNT_STARTS) * ES_MOUNT_LOCAL : 0;
}

eqtune_status es_permute_mounts(es_main *m, const es_scalar *s, size_t *best_io, es_job_kind kind, int *improved,
                                eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n;
  size_t fq[ES_CMA_MAX_N];
  const size_t nf = param_variables(pb, EQTUNE_PARAM_FREQUENCY, fq, ES_CMA_MAX_N), nperm = permutation_count(nf);
  *improved = 0;
  if (nperm == 0) return EQTUNE_OK;
  double *pts = malloc(nperm * n * sizeof *pts);
  size_t *idx = malloc(nperm * sizeof *idx);
  eqtune_status st = EQTUNE_OK;
  if (!pts || !idx) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  const double *xb = es_x(&m->arch, *best_io);
  for (size_t k = 0; k < nperm; k++) permuted(pb, xb, fq, nf, k, pts + k * n);
  if ((st = es_eval_batch(m, s, pts, nperm, idx, err)) != EQTUNE_OK) goto done;
  /* by value, as the units' orders: the permuted design is far from its own optimum, and the
   * ranking only needs to keep the right assignment among the first ES_MOUNT_STARTS */
  size_t starts[ES_MOUNT_STARTS], take = 0;
  while (take < ES_MOUNT_STARTS) {
    const size_t e = pick(m, s, idx, 0, nperm, *best_io, starts, take, 1);
    if (e == SIZE_MAX) break;
    starts[take++] = e;
  }
  st = es_local_from(m, s, starts, take, kind, ES_MOUNT_LOCAL, best_io, improved, err);
done:
  free(pts);
  free(idx);
  return st;
}
