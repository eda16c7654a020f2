/* The search engine (search_internal.h) and the `global = "auto"` strategy of eqtune_optimize.
 *
 * Strategy (docs/search.md), n variables, budget B:
 *  - the start design is evaluated (the "before" of every report);
 *  - n >= 2: MLSL multistart on 20 % of the budget: a Latin hypercube of 20·n samples, local
 *    searches (COBYLA when NLopt has constraints to take, else BOBYQA) from the best samples that
 *    have no better sample and no found local optimum within the MLSL critical distance
 *    r = π^(−1/2) (Γ(1 + n/2) σ ln N / N)^(1/n), σ = 2, in the unit cube (Rinnooy Kan & Timmer
 *    1987), ES_BATCH starts per batch, 10·n more samples when none qualifies;
 *    coordinate scans from the best (each variable alone at 8 values, local searches from the 4
 *    best scan points); a CMA-ES race from the best designs of 2 basins (ES_RACE_RUNS;
 *    successive halving; differential evolution seeded by the archive for n > 32) and the
 *    (1+1)-CMA-ES final approach; basin hops (search_hop.c: the best and another basin's best
 *    refined, then pairs of variables on a grid, the units' orders, tracked searches from the
 *    best) when a round costs at most B/3, else a second, smaller scan; after the hops, the
 *    mount frequencies permuted among the units and other basins' best designs refined, on part
 *    of the reserve min(B/10, 50·n) and what the hops left; on the rest, the peak-tracked search,
 *    a compass search and a local polish;
 *  - n = 1: the MLSL stage with a uniform grid (refined by midpoints) instead of the hypercube
 *    and the grid's local minima as starts: a deterministic 1-D global search, then the polish.
 * The budget (max_evaluations) is a strict cap over all of it: every job gets a share of what is
 * left before it runs, and a worker stops at its share. The CMA-ES stages (the race and the
 * (1+1)-CMA-ES final approach) are in search_cma.c, the basin hops in search_hop.c, the
 * multistart in search_multistart.c, DE in search_de.c, the scans and the compass search in
 * search_local.c.
 */
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* the final compass search and polish: min(B/10, this × n) evaluations */
#define ES_RESERVE_PER_VARIABLE 50

/* ---- eqtune_optimize with global = "auto" -------------------------------------------------- */

int es_best_on_record(void *user, size_t index) {
  es_best_tracker *a = user;
  const es_merit mr = es_merit_of(a->m->pb, a->s, &a->m->arch.ev[index]);
  if (a->best == SIZE_MAX || es_better(&mr, &a->best_m)) {
    a->best = index;
    a->best_m = mr;
  }
  if (a->set->progress && !a->live)
    return a->set->progress(a->set->progress_user, a->m->arch.count, a->best_m.value);
  return 0;
}

/* ---- the stages ------------------------------------------------------------------------------ */

/* What the stages share: the engine, the settings' scalarisation and local method, and what one
 * stage leaves to the next (the running best design b, the budget plan, the optima). */
typedef struct {
  es_main *m;
  const es_problem *pb;
  const es_scalar *s;
  const es_best_tracker *ac;
  es_job_kind local;
  size_t n;
  int trackable; /* the peak-tracked search can run (objectives made of peaks, no equality) */
  size_t reserve; /* kept for the tracked search, the compass and the polish: min(B/10, 50 n) */
  int middle;     /* the stages between the multistart and the final ones run (n > 1, a best) */
  int hop;        /* basin hops after the race (a round costs at most B/3), else a second scan */
  size_t scan2, de_budget;
  size_t b; /* the middle stages' running best design */
  size_t *optima, optima_cap, n_opt;
  es_multistart_report rep;
  size_t race_runs, gens, hop_rounds, fin, nfin;
  double C[ES_CMA_MAX_N * ES_CMA_MAX_N], sigma;
  size_t final_budget;
  double *x; /* [n] */
} auto_ctx;

static size_t left_of(const auto_ctx *c) { return c->m->budget - c->m->evaluations; }

/* the final stages run while there is budget, no interruption and a best design */
static int final_may_run(const auto_ctx *c) {
  return c->m->budget > c->m->evaluations && !c->m->interrupted && c->ac->best != SIZE_MAX;
}

/* MLSL multistart on 20 % of the budget but the reserve */
static eqtune_status st_multistart(auto_ctx *c, eqtune_error *err) {
  const size_t left = left_of(c);
  c->reserve = left / 10;
  if (c->reserve > ES_RESERVE_PER_VARIABLE * c->n) c->reserve = ES_RESERVE_PER_VARIABLE * c->n;
  const size_t budget = (size_t)(0.2 * (double)(left - c->reserve));
  return es_multistart(c->m, c->s, budget, c->local, c->optima, c->optima_cap, &c->n_opt, &c->rep, err);
}

/* coordinate scans from the best (8 levels, local searches of 80), then the plan of the middle
 * stages: basin hops after the race when a round costs at most a third of the budget (n <= 6 at
 * B = 3000), else a second coordinate scan; the race gets what the hops or the second scan and
 * the reserve leave (ES_HOP_RACE_SHARE of it with hops) */
static eqtune_status st_scan(auto_ctx *c, eqtune_error *err) {
  c->middle = c->n > 1 && c->ac->best != SIZE_MAX;
  if (!c->middle) return EQTUNE_OK;
  c->b = c->ac->best;
  size_t used;
  eqtune_status st = es_scan(c->m, c->s, &c->b, 8, 80, c->local, &used, err);
  if (st != EQTUNE_OK) return st;
  const size_t l2b = left_of(c);
  const size_t hop_cost = c->n <= ES_CMA_MAX_N ? es_hop_round_cost(c->pb, c->trackable) : SIZE_MAX;
  c->hop = hop_cost <= c->m->budget / 3;
  c->scan2 = c->hop ? hop_cost : 6 * c->n + 4 * 40;
  c->de_budget = l2b > c->reserve + c->scan2 ? l2b - c->reserve - c->scan2 : 0;
  if (c->hop) c->de_budget = (size_t)(ES_HOP_RACE_SHARE * (double)c->de_budget);
  return EQTUNE_OK;
}

/* the race: CMA-ES from the ES_RACE_RUNS best designs in distinct basins, its final approach's
 * share kept for st_cma11; differential evolution beyond ES_CMA_MAX_N variables */
static eqtune_status st_race(auto_ctx *c, eqtune_error *err) {
  if (!c->middle) return EQTUNE_OK;
  if (c->n > ES_CMA_MAX_N) return es_de(c->m, c->s, c->de_budget, &c->b, &c->gens, err);
  size_t starts[ES_CMA_MAX_RUNS];
  c->race_runs = es_pick_starts(c->m, c->s, ES_RACE_RUNS, ES_RACE_MIN_DISTANCE, starts);
  size_t lambda = 4 + (size_t)(3.0 * log((double)c->n)); /* CMA-ES's default, or 2n if larger: */
  if (lambda < 2 * c->n) lambda = 2 * c->n;               /* measured better than 9 on emu-trailer-layout (n = 6) */
  c->final_budget = (size_t)(ES_FINAL_SHARE * (double)c->de_budget);
  c->sigma = ES_RACE_SIGMA0;
  c->fin = SIZE_MAX;
  return es_cma_race(c->m, c->s, starts, c->race_runs, ES_RACE_SIGMA0, lambda, c->de_budget - c->final_budget, &c->b,
                     &c->gens, 1, &c->fin, &c->nfin, c->C, &c->sigma, err);
}

/* the final approach from the race's best with what the winner has learnt */
static eqtune_status st_cma11(auto_ctx *c, eqtune_error *err) {
  if (!c->middle || c->n > ES_CMA_MAX_N) return EQTUNE_OK;
  size_t used;
  eqtune_status st = EQTUNE_OK;
  if (c->nfin == 1 && c->final_budget > 0)
    st = es_cma11(c->m, c->s, c->final_budget, c->sigma, c->C, &c->fin, &used, err);
  if (c->ac->best != SIZE_MAX) c->b = c->ac->best; /* the hops or the second scan from the best so far */
  return st;
}

static eqtune_status st_hops(auto_ctx *c, eqtune_error *err) {
  if (!c->middle || !c->hop || left_of(c) <= c->reserve) return EQTUNE_OK;
  size_t used;
  return es_hop(c->m, c->s, &c->b, left_of(c) - c->reserve, c->local, c->trackable, &c->hop_rounds, &used, err);
}

/* the mount frequencies permuted among the units: the assignment of frequencies to units is a
 * discrete choice no continuous step makes (metro-6var seed 3: 0.029831 -> 0.027588) */
static eqtune_status st_mounts(auto_ctx *c, eqtune_error *err) {
  const size_t cost = es_mount_permutation_cost(c->pb);
  if (!c->middle || !c->hop || !c->trackable || cost == 0 || left_of(c) < cost + ES_LATE_KEEP) return EQTUNE_OK;
  int imp;
  return es_permute_mounts(c->m, c->s, &c->b, ES_JOB_TRACK, &imp, err);
}

/* other basins refined on what is left of the reserve but ES_LATE_KEEP (up to ES_LATE_REFINE of
 * them): the compass and polish that would have it seldom change a design the tracked search
 * has finished */
static eqtune_status st_late(auto_ctx *c, eqtune_error *err) {
  if (!c->middle || !c->hop) return EQTUNE_OK;
  const size_t left = left_of(c);
  size_t k = left > ES_LATE_KEEP ? (left - ES_LATE_KEEP) / ES_LATE_LOCAL : 0;
  if (k > ES_LATE_REFINE) k = ES_LATE_REFINE;
  if (!c->trackable || k == 0) return EQTUNE_OK;
  int imp;
  return es_refine_basins(c->m, c->s, k + 1, 1, ES_LATE_LOCAL, ES_JOB_TRACK, &c->b, &imp, err);
}

/* the second, smaller coordinate scan when the hops do not run */
static eqtune_status st_scan2(auto_ctx *c, eqtune_error *err) {
  if (!c->middle || c->hop || c->scan2 == 0 || left_of(c) < c->reserve + c->scan2) return EQTUNE_OK;
  size_t used;
  return es_scan(c->m, c->s, &c->b, 6, 40, c->local, &used, err);
}

/* the peak-tracked search from the best design on the reserve: it converges onto the jumps
 * where the best designs of a peak objective lie (measured on seeds 1-20 of
 * emu-trailer-layout: 15 reach 0.128937, 7 with compass and polish instead; docs/search.md) */
static eqtune_status st_track(auto_ctx *c, eqtune_error *err) {
  if (!c->trackable || !final_may_run(c)) return EQTUNE_OK;
  memcpy(c->x, es_x(&c->m->arch, c->ac->best), c->n * sizeof *c->x);
  es_job jt = {.kind = ES_JOB_TRACK, .scal = *c->s, .x0 = c->x, .step_frac = 0.01, .budget = left_of(c),
               .xtol_rel = 1e-10};
  return es_run_jobs(c->m, &jt, 1, err);
}

/* compass search from the best on 3/4 of what is left */
static eqtune_status st_compass(auto_ctx *c, eqtune_error *err) {
  if (c->n < 2 || !final_may_run(c)) return EQTUNE_OK;
  size_t b = c->ac->best, used;
  const size_t left = left_of(c);
  return es_compass(c->m, c->s, left - left / 4, 0.02, &b, &used, err);
}

/* the local polish with what is left; it may have moved an optimum: the list's best kept up to date */
static eqtune_status st_polish(auto_ctx *c, eqtune_error *err) {
  if (!final_may_run(c)) return EQTUNE_OK;
  memcpy(c->x, es_x(&c->m->arch, c->ac->best), c->n * sizeof *c->x);
  es_job jp = {.kind = c->local, .scal = *c->s, .x0 = c->x, .step_frac = 0.01, .budget = left_of(c), .xtol_rel = 1e-9};
  eqtune_status st = es_run_jobs(c->m, &jp, 1, err);
  if (st != EQTUNE_OK) return st;
  const es_problem *pb = c->pb;
  if (c->n_opt > 0 && jp.best != SIZE_MAX && !es_distinct(pb, es_x(&c->m->arch, jp.best), es_x(&c->m->arch, c->optima[0]))) {
    const es_merit a = es_merit_of(pb, c->s, &c->m->arch.ev[jp.best]);
    const es_merit o = es_merit_of(pb, c->s, &c->m->arch.ev[c->optima[0]]);
    if (es_better(&a, &o)) c->optima[0] = jp.best;
  }
  return EQTUNE_OK;
}

static const char *local_name(const auto_ctx *c) { return c->local == ES_JOB_COBYLA ? "LN_COBYLA" : "LN_BOBYQA"; }

static void tx_multistart(const auto_ctx *c, size_t used, char *b, size_t size) {
  (void)used;
  snprintf(b, size, "LHS %zu; MLSL %zu %s searches (%zu evaluations, %zu optima)", c->rep.samples,
           c->rep.local_searches, local_name(c), c->rep.local_evaluations, c->n_opt);
}
static void tx_race(const auto_ctx *c, size_t used, char *b, size_t size) {
  if (c->race_runs) snprintf(b, size, "CMA-ES race of %zu runs, %zu generations (%zu)", c->race_runs, c->gens, used);
  else snprintf(b, size, "DE %zu generations (%zu)", c->gens, used);
}
static void tx_hops(const auto_ctx *c, size_t used, char *b, size_t size) {
  snprintf(b, size, "basin hops %zu rounds (%zu)", c->hop_rounds, used);
}
static void tx_polish(const auto_ctx *c, size_t used, char *b, size_t size) {
  snprintf(b, size, "%s polish %zu", local_name(c), used);
}

/* The auto strategy for n >= 2, in the order the stages run. A stage decides from the context
 * whether it runs and on what share of the budget (the shares depend on what the earlier stages
 * left: the reserve, the cost of a hop round). Its part of outcome.stages, given the evaluations
 * of every row of the same name: `report`'s text, or "label N"; a row with neither adds its
 * evaluations to the reported row of its name. */
typedef struct {
  const char *name;
  eqtune_status (*run)(auto_ctx *c, eqtune_error *err);
  void (*report)(const auto_ctx *c, size_t used, char *buf, size_t size);
  const char *label;
} auto_stage;

static const auto_stage AUTO_STAGES[] = {
    {"multistart", st_multistart, tx_multistart, NULL},
    {"scan", st_scan, NULL, "coordinate scans"},
    {"race", st_race, tx_race, NULL},
    {"cma11", st_cma11, NULL, "(1+1)-CMA-ES"},
    {"hops", st_hops, tx_hops, NULL},
    {"mounts", st_mounts, NULL, "mounts permuted"},
    {"late", st_late, NULL, "other basins refined"},
    {"scan", st_scan2, NULL, NULL},
    {"track", st_track, NULL, "peak-tracked SLSQP"},
    {"compass", st_compass, NULL, "compass"},
    {"polish", st_polish, tx_polish, NULL},
};
#define AUTO_STAGE_COUNT (sizeof AUTO_STAGES / sizeof *AUTO_STAGES)

/* outcome.stages: "auto: " and each reported row's part, "; " between them */
static void write_stages(const auto_ctx *c, const size_t *used, char *out, size_t size) {
  char part[160];
  size_t len = (size_t)snprintf(out, size, "auto: ");
  for (size_t k = 0; k < AUTO_STAGE_COUNT; k++) {
    const auto_stage *row = &AUTO_STAGES[k];
    if (!row->report && !row->label) continue;
    size_t total = 0;
    for (size_t j = 0; j < AUTO_STAGE_COUNT; j++)
      if (strcmp(AUTO_STAGES[j].name, row->name) == 0) total += used[j];
    if (row->report) row->report(c, total, part, sizeof part);
    else snprintf(part, sizeof part, "%s %zu", row->label, total);
    if (len < size) len += (size_t)snprintf(out + len, size - len, "%s%s", len > 6 ? "; " : "", part);
  }
}

/* the basin of the final best among the optima, first (the race, the hops and the polish may
 * have found a new one) */
static void best_first(auto_ctx *c) {
  const size_t best = c->ac->best;
  if (best == SIZE_MAX || c->n == 0) return;
  size_t k = 0;
  while (k < c->n_opt && es_distinct(c->pb, es_x(&c->m->arch, best), es_x(&c->m->arch, c->optima[k]))) k++;
  if (k == c->n_opt && c->n_opt < c->optima_cap) c->n_opt++;
  if (k < c->n_opt) {
    memmove(c->optima + 1, c->optima, k * sizeof *c->optima);
    c->optima[0] = best;
  }
}

/* the stages in turn, each one's evaluations counted */
static eqtune_status run_auto_stages(auto_ctx *c, size_t *used, eqtune_error *err) {
  for (size_t k = 0; k < AUTO_STAGE_COUNT; k++) {
    const size_t e0 = c->m->evaluations;
    const eqtune_status st = c->n > 0 ? AUTO_STAGES[k].run(c, err) : EQTUNE_OK;
    used[k] = c->m->evaluations - e0;
    if (st != EQTUNE_OK) return st;
  }
  best_first(c);
  return EQTUNE_OK;
}

eqtune_status es_optimize_auto_once(const eqtune_design *d, const eqtune_analysis *an,
                                    const eqtune_optimizer_settings *set,
                                    eqtune_optimizer_outcome *out, eqtune_error *err) {
  if (eqtune_design_dimension(d) == 1) return es_search_1d(d, an, set, out, err); /* search_1d.c */
  es_problem pb;
  es_main m;
  es_scalar s;
  es_best_tracker ac;
  eqtune_status st = es_single_init(&pb, &m, &s, &ac, d, an, set,
                                    ES_SINGLE_THREADS | ES_SINGLE_STROKE_PASS | ES_SINGLE_DEADLINE, err);
  if (st != EQTUNE_OK) return st;
  auto_ctx *c = calloc(1, sizeof *c);
  if (!c) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  *c = (auto_ctx){.m = &m, .pb = &pb, .s = &s, .ac = &ac, .n = pb.n, .optima_cap = 256};
  c->local = (pb.n_ineq || pb.n_eq || pb.n < 2) ? ES_JOB_COBYLA : ES_JOB_BOBYQA;
  if (strcmp(set->local_algorithm, "LN_COBYLA") == 0) c->local = ES_JOB_COBYLA;
  else if (strcmp(set->local_algorithm, "LN_BOBYQA") == 0) c->local = ES_JOB_BOBYQA;
  /* the peak-tracked search runs for the objectives made of peaks, not with an equality layout
   * constraint (almost every step would leave it) */
  const eqtune_objective_kind fk = s.f[0].kind;
  c->trackable = pb.n > 1 && pb.n <= ES_CMA_MAX_N && !(pb.layout_varies && pb.n_eq) &&
                 (fk == EQTUNE_OBJECTIVE_PEAK1 || fk == EQTUNE_OBJECTIVE_PEAK2 || fk == EQTUNE_OBJECTIVE_WEIGHTED ||
                  fk == EQTUNE_OBJECTIVE_ENVELOPE_MAX);
  c->x = malloc((pb.n ? pb.n : 1) * sizeof *c->x);
  c->optima = malloc(c->optima_cap * sizeof *c->optima);
  if (!c->x || !c->optima) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  eqtune_design_start(d, c->x);
  es_job j0 = {.kind = ES_JOB_EVAL, .scal = s, .x0 = c->x, .budget = 1};
  if ((st = es_run_jobs(&m, &j0, 1, err)) != EQTUNE_OK) goto done;
  if (j0.best == SIZE_MAX) {
    st = eqtune_error_set(err, EQTUNE_EINTERRUPTED, "optimizer: interrupted before the first evaluation");
    goto done;
  }
  size_t used[AUTO_STAGE_COUNT];
  if ((st = run_auto_stages(c, used, err)) != EQTUNE_OK) goto done;
  const es_outcome_spec spec = {.start = j0.best, .best = ac.best, .recheck = &set->constraints,
                                .alternatives = set->alternatives, .optima = c->optima, .optimum_count = c->n_opt};
  if ((st = es_outcome_fill(&m, &s, &spec, out, err)) != EQTUNE_OK) goto done;
  write_stages(c, used, out->stages, sizeof out->stages);
done:
  if (st != EQTUNE_OK) eqtune_optimizer_outcome_free(out);
  if (c) {
    free(c->optima);
    free(c->x);
  }
  free(c);
  es_main_free(&m);
  es_problem_free(&pb);
  return st;
}
