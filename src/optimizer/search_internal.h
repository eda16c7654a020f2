/* The search engine behind `global = "auto"` and the Pareto front search (docs/search.md).
 *
 * One evaluation yields the whole objective result (envelope_max, peak1, peak2) and the layout
 * constraints; what is minimised (a scalarisation of it) is applied afterwards, so one archive of
 * evaluations serves every sub-search, and a design evaluated once is never paid for again (the
 * archive is also the evaluation cache, looked up by the exact bits of x).
 *
 * Threads: a batch of jobs (local searches or single evaluations) runs on OpenMP threads, each
 * job in its own worker with its own archive; the main archive is read-only during a batch (the
 * workers' cache) and the workers' archives are merged into it in job order afterwards. What a
 * job does depends only on its inputs and the main archive, never on the thread count, so the
 * results are the same bit for bit for any number of threads.
 */
#ifndef EQTUNE_SEARCH_INTERNAL_H
#define EQTUNE_SEARCH_INTERNAL_H

#include <nlopt.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "eqtune/optimizer.h"
#include "eqtune/robust.h"
#include "objective/objective_internal.h"

/* The peaks an evaluation keeps for the peak-tracked local search (ES_JOB_TRACK): the most
 * prominent ones, in ascending frequency. */
#define ES_PEAKS_KEPT 8

/* What one evaluation yields, independent of what is minimised. */
typedef struct {
  eqtune_objective_evaluation o;    /* the envelope result, and comfort when es_problem.comfort */
  eqtune_peak peaks[ES_PEAKS_KEPT]; /* the most prominent of the envelope's peaks, ascending frequency */
  unsigned peak_kept;
  double violation; /* layout constraints: sum of violations (m, kg); 0 when satisfied */
  int layout_ok;    /* every layout constraint satisfied */
} es_eval;

/* Every evaluation, in order; x in one block (use es_x, the block moves when it grows). */
typedef struct {
  size_t n, count, cap;
  double *x;   /* [cap * n] */
  es_eval *ev; /* [cap] */
  size_t *hash, hash_cap; /* open addressing on the bits of x; SIZE_MAX = empty */
} es_archive;

static inline const double *es_x(const es_archive *a, size_t i) { return a->x + i * a->n; }

/* What is minimised. OBJECTIVE: f[0]. CHEBYSHEV: max_k w_k (f_k − z_k) + rho Σ_k w_k (f_k − z_k). */
typedef enum { ES_SCALAR_OBJECTIVE = 0, ES_SCALAR_CHEBYSHEV = 1 } es_scalar_kind;

typedef struct {
  es_scalar_kind kind;
  eqtune_objective_spec f[2];
  double z[2], w[2], rho;
} es_scalar;

double es_scalar_value(const es_scalar *s, const eqtune_objective_evaluation *o);

/* Whether an objective kind needs the comfort indices computed (the objective table's needs). */
static inline int es_needs_comfort(eqtune_objective_kind kind) {
  const eqtune_objective_kind_info *k = eqtune_objective_kind_info_of(kind);
  return k && (k->needs & EQTUNE_NEEDS_COMFORT);
}

/* The problem, shared read-only by every worker. */
typedef struct {
  const eqtune_design *design;
  const eqtune_analysis *analysis;
  const eqtune_constraint_spec *constraints; /* &constraints_own */
  eqtune_constraint_spec constraints_own;    /* the caller's, prepared (eqtune_constraints_prepare) */
  volatile const sig_atomic_t *stop_flag;
  size_t n, n_cons, n_ineq, n_eq; /* n_ineq/n_eq: layout constraints handed to NLopt */
  int layout_varies;
  double *lb, *ub; /* [n] */
  size_t units;    /* equipment count of the base vehicle */
  /* The comfort kinds' track and comfort settings when a comfort objective is searched (every
   * evaluation then computes the comfort indices too, eqtune_objective_evaluate_all); NULL:
   * the envelope only. Set by the caller after es_problem_init; borrowed. */
  const eqtune_objective_spec *comfort;
  const eqtune_robust_objective *robust; /* optimize.robust: the objective's; NULL = nominal */
  unsigned long seed;
  size_t threads;  /* >= 1 */
  double deadline; /* monotonic seconds, 0 = none */
} es_problem;

eqtune_status es_problem_init(es_problem *p, const eqtune_design *d, const eqtune_analysis *an,
                              const eqtune_constraint_spec *cons, eqtune_error *err);
void es_problem_free(es_problem *p);

/* The main context: the archive, the evaluation count and budget, and a hook called for every
 * record appended (in a deterministic order) — the Pareto archive and the progress report. */
typedef struct {
  const es_problem *pb;
  es_archive arch;
  size_t evaluations;
  size_t budget; /* strict cap on evaluations */
  int interrupted;
  /* hook: returns nonzero to stop (progress asked to stop) */
  int (*on_record)(void *user, size_t index);
  void *user;
  int stopped;
  size_t last; /* archive index of the point the last job evaluated last (ES_JOB_NLOPT); SIZE_MAX */
} es_main;

eqtune_status es_main_init(es_main *m, const es_problem *pb, size_t budget, eqtune_error *err);
void es_main_free(es_main *m);
/* Index of x in the archive, or SIZE_MAX. */
size_t es_find(const es_archive *a, const double *x);

/* Merit under a scalarisation (feasible first by value, then by violation). */
typedef struct {
  double value, violation;
  int feasible;
} es_merit;
es_merit es_merit_of(const es_problem *pb, const es_scalar *s, const es_eval *ev);
int es_better(const es_merit *a, const es_merit *b);

/* One job: evaluate x0 only (algorithm 0), or run a local search from x0: COBYLA or BOBYQA on
 * the objective, or TRACK, the peak-tracked search (SLSQP on the smooth problem the objective is
 * near x0, search.c; peak1/peak2/weighted/envelope_max only, inequality layout constraints only:
 * it returns at once otherwise), or NLOPT, a named NLopt algorithm (optimizer.c) built by the
 * job's `make` hook.
 *
 * The cache: every job takes a design already in the archive (its own or the main one) without
 * paying for it, except NLOPT: a named algorithm is charged for every point it asks for but a
 * repeat of the last one (the point the engine evaluated last, also across jobs), the count
 * NLopt's own maxeval and a user's reading of "max_evaluations" of a named algorithm assume.
 * Its repeats are evaluated again (the same bits) and merged once. */
typedef enum { ES_JOB_EVAL = 0, ES_JOB_COBYLA = 1, ES_JOB_BOBYQA = 2, ES_JOB_TRACK = 3, ES_JOB_NLOPT = 4 } es_job_kind;

struct es_best_tracker;

typedef struct {
  es_job_kind kind;
  es_scalar scal;
  const double *x0;   /* [n], borrowed */
  double step_frac;   /* initial step as a fraction of each variable's range */
  const double *step; /* [n] absolute initial steps, overrides step_frac when non-NULL */
  size_t budget;      /* evaluations, >= 1 */
  double xtol_rel;
  /* ES_JOB_NLOPT: the optimiser without bounds, objective and constraints (the engine adds them),
   * or NULL with err set; user its data. live: the progress after every evaluation (the
   * tracker's settings' callback; the tracker's on_record then reports none), or NULL. */
  nlopt_opt (*make)(void *user, eqtune_error *err);
  void *user;
  const struct es_best_tracker *live;
  /* out */
  size_t best;        /* index into the main archive of the best point the job saw; SIZE_MAX */
  size_t used;        /* evaluations spent */
  int nlopt_result;   /* ES_JOB_NLOPT: what nlopt_optimize returned */
} es_job;

/* Run the jobs (their budgets must sum to at most what the main budget has left), merge their
 * evaluations into the main archive in job order. Returns the first error in job order. */
eqtune_status es_run_jobs(es_main *m, es_job *jobs, size_t count, eqtune_error *err);

/* The designs pts[0..count) (rows of n) evaluated as one batch of ES_JOB_EVAL jobs; idx[k] (when
 * idx is not NULL) the archive index of design k, SIZE_MAX when it was not evaluated (stopped). */
eqtune_status es_eval_batch(es_main *m, const es_scalar *s, const double *pts, size_t count, size_t *idx,
                            eqtune_error *err);

/* Multistart: space-filling samples (LHS; a uniform grid in 1-D), local searches from the best
 * samples that have no better sample and no found optimum within the MLSL critical distance,
 * batches of ES_BATCH starts, until `budget` (of the main's remaining) is spent or nothing is
 * left to start. optima: main-archive indices of the distinct local-search results (written up to
 * optima_cap, count returned in *optima_count). */
#define ES_BATCH 4
typedef struct {
  size_t samples, local_searches, sample_evaluations, local_evaluations, rounds;
  es_job_kind local;
} es_multistart_report;

eqtune_status es_multistart(es_main *m, const es_scalar *s, size_t budget, es_job_kind local,
                            size_t *optima, size_t optima_cap, size_t *optima_count,
                            es_multistart_report *rep, eqtune_error *err);

/* Coordinate scans from *best_io (search.c): each variable alone at `levels` evenly spaced values
 * over its range (one batch), then local searches from the best ES_BATCH scan points that are
 * distinct from the best design. The objective's basins are largely separable by variable (a
 * mount frequency tuned to one body mode or another, a unit on one side of a neighbour or the
 * other): a scan finds the other basins of one variable at the cost of a few evaluations.
 * *best_io becomes the best design seen; *used the evaluations spent. */
eqtune_status es_scan(es_main *m, const es_scalar *s, size_t *best_io, size_t levels,
                      size_t local_budget, es_job_kind local, size_t *used, eqtune_error *err);

/* Local searches of `budget` evaluations each (kind: COBYLA/BOBYQA, initial step 5 % of the ranges;
 * TRACK, 1 %) from the archive designs starts[0..count), as one batch; *best_io becomes the best
 * of their results when it is better (*improved says whether). */
eqtune_status es_local_from(es_main *m, const es_scalar *s, const size_t *starts, size_t count, es_job_kind kind,
                            size_t budget, size_t *best_io, int *improved, eqtune_error *err);

/* Compass search (search_local.c, Kolda, Lewis & Torczon 2003) from *best_io with initial step
 * h0 (fraction of the ranges) on `budget` evaluations; *used the evaluations spent. */
eqtune_status es_compass(es_main *m, const es_scalar *s, size_t budget, double h0, size_t *best_io, size_t *used,
                         eqtune_error *err);
/* Differential evolution seeded by the archive (search_de.c) on `budget` evaluations; *best_io the
 * best population member, *gens_out the generations. */
eqtune_status es_de(es_main *m, const es_scalar *s, size_t budget, size_t *best_io, size_t *gens_out,
                    eqtune_error *err);

/* The k best archive designs (by merit) that are pairwise more than min_dist apart (es_distance),
 * best first, into out; returns how many. */
size_t es_pick_starts(const es_main *m, const es_scalar *s, size_t k, double min_dist, size_t *out);

/* Distinct designs: more than 5 % of some variable's range apart. */
int es_distinct(const es_problem *pb, const double *a, const double *b);
/* Normalised distance sqrt(mean_i ((a_i − b_i)/range_i)^2). */
double es_distance(const es_problem *pb, const double *a, const double *b);

double es_now(void);
size_t es_clamp_budget(long v); /* long -> size_t, <= 0 -> 0 */

#define ES_CMA_MAX_N 32   /* the CMA-ES stages and the tracked search: at most this many variables */
#define ES_CMA_MAX_RUNS 8 /* CMA-ES race runs at most */

/* the race of the auto strategy: runs, their starts' minimum RMS distance (unit cube), initial
 * step (fraction of the ranges); measured on seeds 1-20 of emu-trailer-layout (docs/search.md):
 * with the active update and the final approach, 2 runs (one halving, decided after half the
 * race) beat 3, 4 and 6, which decide earlier on shorter runs */
#define ES_RACE_RUNS 2
#define ES_RACE_MIN_DISTANCE 0.1
#define ES_RACE_SIGMA0 0.2
/* the share of the race's budget left to the final approach (es_cma11) from the race's best:
 * 399 of 1596 evaluations on emu-trailer-layout at B = 3000 (measured on seeds 1-20 with 2 runs:
 * 0.25 and 0.375; with 4 runs 400, 600, 900 and 1200 evaluations, docs/search.md) */
#define ES_FINAL_SHARE 0.25

/* The CMA-ES stages (search_cma.c). The race: one CMA-ES run from each start (main-archive
 * indices, distinct basins), successive halving; *best_io the best design seen, *gens_out the
 * generations; up to fin_cap finalists' best designs in fin_best (their count in *fin_count) and
 * the winner's covariance (C_out, n × n, unit cube) and step. */
eqtune_status es_cma_race(es_main *m, const es_scalar *s, const size_t *starts, size_t nstarts,
                          double sigma0, size_t lambda, size_t budget, size_t *best_io,
                          size_t *gens_out, size_t fin_cap, size_t *fin_best, size_t *fin_count,
                          double *C_out, double *sigma_out, eqtune_error *err);
/* The final approach: a (1+1)-CMA-ES with constraint and wall handling from *best_io, started
 * with covariance C0 (NULL: identity) and step sigma0; *used the evaluations spent. */
eqtune_status es_cma11(es_main *m, const es_scalar *s, size_t budget, double sigma0, const double *C0,
                       size_t *best_io, size_t *used, eqtune_error *err);

/* Basin hops (search_hop.c), after the race. First the best design and the best design of
 * another basin (es_pick_starts, ES_RACE_MIN_DISTANCE apart) are refined, ES_HOP_REFINE local
 * searches of ES_HOP_LOCAL in one batch, and the rounds go on from the better. Then rounds: from
 * the best design a tracked search
 * (ES_HOP_LOCAL evaluations; trackable objectives only), then a grid over every pair of variables
 * (ES_HOP_LEVELS^2 cell centres, the others kept) and every permutation of the position variables'
 * values (all for up to 3 positions, pairwise swaps beyond) in one batch, then local searches
 * (tracked when trackable, else `local`) of ES_HOP_LOCAL from the ES_HOP_STARTS best grid points
 * and the permutation of the lowest value, all distinct from the best. Another round while one
 * improves, up to ES_HOP_ROUNDS, each only if its whole cost (es_hop_round_cost) fits in `budget`
 * and in what the main budget has left. Measured on seeds 1-60 of emu-trailer-layout and 1-20 of
 * metro-6var (docs/search.md "Basin hops"). */
#define ES_HOP_LEVELS 4
#define ES_HOP_STARTS 3
#define ES_HOP_LOCAL 100
#define ES_HOP_ROUNDS 3
#define ES_HOP_REFINE 2
/* the race keeps this share of what it would have had; the rest pays for the refinement and the
 * hop rounds after the first (and goes to the final tracked search when they do not run) */
#define ES_HOP_RACE_SHARE 0.75
size_t es_hop_round_cost(const es_problem *pb, int trackable);
/* what the refinement before the first round costs at most */
#define ES_HOP_REFINE_COST (ES_HOP_REFINE * ES_HOP_LOCAL)
/* Local searches (`kind`, `each` evaluations, one batch) from the k best archive designs that are
 * pairwise more than ES_RACE_MIN_DISTANCE apart (es_pick_starts), the first `skip` of them left
 * out; *best_io becomes the best they reach when it is better (*improved). k <= ES_CMA_MAX_RUNS. */
eqtune_status es_refine_basins(es_main *m, const es_scalar *s, size_t k, size_t skip, size_t each, es_job_kind kind,
                               size_t *best_io, int *improved, eqtune_error *err);
/* After the hops and the mount permutations (trackable objectives): tracked searches of
 * ES_LATE_LOCAL from the 2nd to the (k + 1)th best distinct designs, k as many as leave the final
 * tracked search ES_LATE_KEEP evaluations, at most ES_LATE_REFINE. Measured on emu-trailer-layout
 * seeds 1-90 (73 meet the target, as without) and metro-6var 1-40 (33, without 31), with 3
 * always; docs/search.md "Refine before choosing". */
#define ES_LATE_REFINE 3
#define ES_LATE_LOCAL 80
#define ES_LATE_KEEP 50
eqtune_status es_hop(es_main *m, const es_scalar *s, size_t *best_io, size_t budget, es_job_kind local,
                     int trackable, size_t *rounds, size_t *used, eqtune_error *err);
/* Mount frequencies permuted among the units (after the hops, before the late refinement;
 * trackable objectives): from *best_io, every non-identity permutation of the frequency
 * variables' values (5 for three units, pairwise swaps beyond; each clipped to its bounds) in one
 * batch, then local searches (`kind`, ES_MOUNT_LOCAL each, one batch) from the ES_MOUNT_STARTS of
 * the lowest value that are distinct from the best and from each other. Measured on metro-6var
 * seeds 1-100 (93 meet the target, without 78) and emu-trailer-layout 1-150 (119, the same),
 * docs/search.md "Mount frequencies permuted". es_mount_permutation_cost: what it spends at most
 * (0: fewer than two frequency variables, nothing to permute). */
#define ES_MOUNT_STARTS 3
#define ES_MOUNT_LOCAL 60
size_t es_mount_permutation_cost(const es_problem *pb);
eqtune_status es_permute_mounts(es_main *m, const es_scalar *s, size_t *best_io, es_job_kind kind, int *improved,
                                eqtune_error *err);

/* splitmix64: a seeded generator with its state on the stack (no global state). */
static inline uint64_t es_rng_next(uint64_t *s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

static inline double es_rng_uniform(uint64_t *s) { return (double)(es_rng_next(s) >> 11) * (1.0 / 9007199254740992.0); }

/* The best evaluation so far of a search and the caller's progress callback: es_best_on_record
 * is the es_main's on_record (search.c) for the auto strategy and the one-variable search. */
typedef struct es_best_tracker {
  es_main *m;
  const eqtune_optimizer_settings *set;
  const es_scalar *s;
  size_t best;
  es_merit best_m;
  int live; /* the progress is reported by the running ES_JOB_NLOPT job (es_job.live) */
} es_best_tracker;
int es_best_on_record(void *user, size_t index);

/* A single-objective search of the settings on the engine (search.c): the problem (seed, stop
 * flag, and as `flags` say the threads, the comfort pass of a stroke limit beside the one a
 * comfort objective needs, the settings' deadline), the main of the settings' budget, the
 * scalarisation (the objective alone) and the tracker of the best as the main's on_record (live:
 * the progress reported by ES_JOB_NLOPT jobs). After success, es_main_free(m), es_problem_free(pb). */
#define ES_SINGLE_THREADS 1u
#define ES_SINGLE_STROKE_PASS 2u
#define ES_SINGLE_DEADLINE 4u
#define ES_SINGLE_LIVE 8u
eqtune_status es_single_init(es_problem *pb, es_main *m, es_scalar *s, es_best_tracker *t, const eqtune_design *d,
                             const eqtune_analysis *an, const eqtune_optimizer_settings *set, unsigned flags,
                             eqtune_error *err);
/* Sort archive indices best first by merit (insertion sort: stable, the lists are short). */
void es_sort_by_merit(const es_main *m, const es_scalar *s, size_t *idx, size_t count);

/* The outcome of a search from the archive (outcome.c): the start and best designs (archive
 * indices), the constraints evaluated again at the best (recheck: the spec the caller's
 * constraints are checked under), up to `alternatives` alternatives (the best feasible
 * evaluations by value, pairwise distinct and distinct from the best) and the local optima
 * (archive indices, best first). On failure the outcome is freed and err set. */
typedef struct {
  size_t start, best;
  const eqtune_constraint_spec *recheck;
  size_t alternatives;
  const size_t *optima;
  size_t optimum_count;
} es_outcome_spec;
eqtune_status es_point_of(const es_main *m, const es_scalar *s, size_t i, eqtune_design_point *p);
eqtune_status es_outcome_fill(const es_main *m, const es_scalar *s, const es_outcome_spec *spec,
                              eqtune_optimizer_outcome *out, eqtune_error *err);

/* One auto search on the settings' budget (search.c). */
eqtune_status es_optimize_auto_once(const eqtune_design *d, const eqtune_analysis *an,
                                    const eqtune_optimizer_settings *set,
                                    eqtune_optimizer_outcome *out, eqtune_error *err);

/* The auto strategy of eqtune_optimize (search_restarts.c): one search up to ES_BASE_BUDGET
 * evaluations, independent searches of ES_BASE_BUDGET after it for a larger budget. */
#define ES_BASE_BUDGET 3000
eqtune_status es_optimize_auto(const eqtune_design *d, const eqtune_analysis *an,
                               const eqtune_optimizer_settings *set,
                               eqtune_optimizer_outcome *out, eqtune_error *err);

/* The auto strategy's one-variable search (search_1d.c): a grid, then Brent's method on its best
 * local minima, each run stopped at the tolerance; es_optimize_auto's first step for n = 1.
 * es_search_1d_expected: the evaluations it takes at most in practice for a budget (work
 * estimates before a run). */
eqtune_status es_search_1d(const eqtune_design *d, const eqtune_analysis *an, const eqtune_optimizer_settings *set,
                           eqtune_optimizer_outcome *out, eqtune_error *err);
size_t es_search_1d_expected(long max_evaluations);

#endif
