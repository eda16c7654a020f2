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
 * (1+1)-CMA-ES final approach) are in search_cma.c, the basin hops in search_hop.c.
 */
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "optimizer/search_internal.h"

double es_now(void) {
  struct timespec ts;
  timespec_get(&ts, TIME_UTC);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

size_t es_clamp_budget(long v) { return v <= 0 ? 0 : (size_t)v; }

/* the final compass search and polish: min(B/10, this × n) evaluations */
#define ES_RESERVE_PER_VARIABLE 50



/* ---- scalarisation and merit ----------------------------------------------------------------- */

double es_scalar_value(const es_scalar *s, const eqtune_objective_evaluation *o) {
  const double f0 = eqtune_objective_value_of(&s->f[0], o);
  if (s->kind == ES_SCALAR_OBJECTIVE) return f0;
  const double f1 = eqtune_objective_value_of(&s->f[1], o);
  const double a = s->w[0] * (f0 - s->z[0]), b = s->w[1] * (f1 - s->z[1]);
  return fmax(a, b) + s->rho * (a + b);
}

static double bound_excess(const es_scalar *s, const eqtune_objective_evaluation *o) {
  if (isnan(s->bound_max)) return 0.0;
  return (eqtune_objective_value_of(&s->bound, o) - s->bound_max) / fmax(fabs(s->bound_max), 1e-300);
}

es_merit es_merit_of(const es_problem *pb, const es_scalar *s, const es_eval *ev) {
  (void)pb;
  es_merit m;
  m.value = es_scalar_value(s, &ev->o);
  const double over = bound_excess(s, &ev->o);
  m.feasible = ev->layout_ok && !(over > 0);
  m.violation = ev->violation + (over > 0 ? over : 0.0);
  return m;
}

int es_better(const es_merit *a, const es_merit *b) {
  if (a->feasible != b->feasible) return a->feasible;
  if (!a->feasible) return a->violation < b->violation;
  return a->value < b->value;
}

int es_distinct(const es_problem *pb, const double *a, const double *b) {
  for (size_t i = 0; i < pb->n; i++)
    if (fabs(a[i] - b[i]) > 0.05 * (pb->ub[i] - pb->lb[i])) return 1;
  return 0;
}

double es_distance(const es_problem *pb, const double *a, const double *b) {
  double s = 0.0;
  for (size_t i = 0; i < pb->n; i++) {
    const double d = (a[i] - b[i]) / (pb->ub[i] - pb->lb[i]);
    s += d * d;
  }
  return pb->n ? sqrt(s / (double)pb->n) : 0.0;
}

/* ---- the problem ------------------------------------------------------------------------------ */

eqtune_status es_problem_init(es_problem *p, const eqtune_design *d, const eqtune_analysis *an,
                              const eqtune_constraint_spec *cons, eqtune_error *err) {
  memset(p, 0, sizeof *p);
  p->design = d;
  p->analysis = an;
  if (cons) {
    p->constraints_own = *cons;
    eqtune_constraints_prepare(&p->constraints_own, d);
    p->constraints = &p->constraints_own;
  }
  p->n = eqtune_design_dimension(d);
  p->threads = 1;
  p->seed = 1;
  const eqtune_vehicle *base = eqtune_design_base(d);
  p->units = base->equipment_count;
  p->n_cons = eqtune_constraint_count(cons, p->units);
  p->lb = malloc((p->n ? p->n : 1) * sizeof *p->lb);
  p->ub = malloc((p->n ? p->n : 1) * sizeof *p->ub);
  eqtune_equipment *eq = malloc((p->units ? p->units : 1) * sizeof *eq);
  eqtune_constraint_value *cv = malloc((p->n_cons ? p->n_cons : 1) * sizeof *cv);
  double *x = malloc((p->n ? p->n : 1) * sizeof *x);
  if (!p->lb || !p->ub || !eq || !cv || !x) {
    free(eq);
    free(cv);
    free(x);
    es_problem_free(p);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  }
  for (size_t i = 0; i < p->n; i++) {
    p->lb[i] = eqtune_design_variable(d, i)->min;
    p->ub[i] = eqtune_design_variable(d, i)->max;
    const eqtune_param q = eqtune_design_param(d, i);
    if (q == EQTUNE_PARAM_POSITION || q == EQTUNE_PARAM_MASS) p->layout_varies = 1;
  }
  /* the service limits depend on frequencies and damping too: always passed on */
  if (eqtune_constraints_have_service_limits(cons)) p->layout_varies = 1;
  /* as in optimizer.c: layout constraints go to NLopt only when positions or masses vary */
  eqtune_vehicle v;
  eqtune_design_start(d, x);
  eqtune_design_apply(d, x, &v, eq);
  eqtune_constraints_eval(cons, &v, cv);
  for (size_t k = 0; k < p->n_cons && p->layout_varies; k++) {
    if (cv[k].equality) p->n_eq++;
    else p->n_ineq++;
  }
  free(eq);
  free(cv);
  free(x);
  return EQTUNE_OK;
}

void es_problem_free(es_problem *p) {
  if (!p) return;
  free(p->lb);
  free(p->ub);
  p->lb = p->ub = NULL;
}

/* ---- the archive ------------------------------------------------------------------------------ */

static uint64_t hash_x(const double *x, size_t n) {
  uint64_t h = 1469598103934665603ULL; /* FNV-1a */
  const unsigned char *b = (const unsigned char *)x;
  for (size_t i = 0; i < n * sizeof *x; i++) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  return h;
}

size_t es_find(const es_archive *a, const double *x) {
  if (!a->hash_cap) return SIZE_MAX;
  size_t k = (size_t)hash_x(x, a->n) & (a->hash_cap - 1);
  for (;;) {
    const size_t i = a->hash[k];
    if (i == SIZE_MAX) return SIZE_MAX;
    if (memcmp(es_x(a, i), x, a->n * sizeof *x) == 0) return i;
    k = (k + 1) & (a->hash_cap - 1);
  }
}

static void hash_insert(es_archive *a, size_t i) {
  size_t k = (size_t)hash_x(es_x(a, i), a->n) & (a->hash_cap - 1);
  while (a->hash[k] != SIZE_MAX) k = (k + 1) & (a->hash_cap - 1);
  a->hash[k] = i;
}

/* Append (x, ev); 0 when out of memory (the archive is unchanged). */
static int arch_append(es_archive *a, const double *x, const es_eval *ev) {
  if (a->count == a->cap) {
    const size_t cap = a->cap ? 2 * a->cap : 64;
    double *nx = realloc(a->x, cap * (a->n ? a->n : 1) * sizeof *nx);
    if (!nx) return 0;
    a->x = nx;
    es_eval *ne = realloc(a->ev, cap * sizeof *ne);
    if (!ne) return 0;
    a->ev = ne;
    a->cap = cap;
  }
  if (2 * (a->count + 1) > a->hash_cap) {
    const size_t hc = a->hash_cap ? 4 * a->hash_cap : 256;
    size_t *h = malloc(hc * sizeof *h);
    if (!h) return 0;
    free(a->hash);
    a->hash = h;
    a->hash_cap = hc;
    for (size_t k = 0; k < hc; k++) h[k] = SIZE_MAX;
    for (size_t i = 0; i < a->count; i++) hash_insert(a, i);
  }
  memcpy(a->x + a->count * a->n, x, a->n * sizeof *x);
  a->ev[a->count] = *ev;
  hash_insert(a, a->count);
  a->count++;
  return 1;
}

static void arch_free(es_archive *a) {
  free(a->x);
  free(a->ev);
  free(a->hash);
  memset(a, 0, sizeof *a);
}

eqtune_status es_main_init(es_main *m, const es_problem *pb, size_t budget, eqtune_error *err) {
  (void)err;
  memset(m, 0, sizeof *m);
  m->pb = pb;
  m->arch.n = pb->n;
  m->budget = budget;
  return EQTUNE_OK;
}

void es_main_free(es_main *m) {
  if (m) arch_free(&m->arch);
}

static int main_append(es_main *m, const double *x, const es_eval *ev) {
  if (!arch_append(&m->arch, x, ev)) return 0;
  if (m->on_record && m->on_record(m->user, m->arch.count - 1)) {
    m->stopped = 1;
    m->interrupted = 1;
  }
  return 1;
}

/* ---- a worker: one job ------------------------------------------------------------------------- */

typedef struct {
  const es_problem *pb;
  const es_archive *shared; /* the main archive, read-only while jobs run */
  es_archive own;
  es_scalar scal;
  eqtune_vehicle vehicle;
  eqtune_equipment *equipment;
  eqtune_constraint_value *cvals;
  size_t evaluations, budget;
  int stop, interrupted;
  eqtune_status status;
  eqtune_error err;
  nlopt_opt running;
  double *cur_x; /* the point last asked for and its evaluation */
  es_eval cur;
  es_merit cur_m;
  int have_cur;
  double *best_x; /* the best point this job saw */
  es_merit best_m;
  int have_best;
  const struct es_track *track; /* ES_JOB_TRACK: the reference peaks, during a tracked run */
} worker;

static int worker_init(worker *w, const es_problem *pb, const es_archive *shared) {
  memset(w, 0, sizeof *w);
  w->pb = pb;
  w->shared = shared;
  w->own.n = pb->n;
  w->status = EQTUNE_OK;
  w->equipment = malloc((pb->units ? pb->units : 1) * sizeof *w->equipment);
  w->cvals = malloc((pb->n_cons ? pb->n_cons : 1) * sizeof *w->cvals);
  w->cur_x = malloc((pb->n ? pb->n : 1) * sizeof *w->cur_x);
  w->best_x = malloc((pb->n ? pb->n : 1) * sizeof *w->best_x);
  return w->equipment && w->cvals && w->cur_x && w->best_x;
}

static void worker_free(worker *w) {
  arch_free(&w->own);
  free(w->equipment);
  free(w->cvals);
  free(w->cur_x);
  free(w->best_x);
}

static void worker_stop(worker *w) {
  w->stop = 1;
  if (w->running) nlopt_force_stop(w->running);
}

/* The evaluation proper: objective result and layout constraints at x. */
static eqtune_status compute_eval(worker *w, const double *x, es_eval *ev) {
  const es_problem *pb = w->pb;
  eqtune_design_apply(pb->design, x, &w->vehicle, w->equipment);
  memset(ev, 0, sizeof *ev);
  size_t kept = 0;
  eqtune_status st = eqtune_objective_evaluate_all(&w->vehicle, pb->analysis, pb->comfort, &ev->o, ev->peaks,
                                                   ES_PEAKS_KEPT, &kept, &w->err);
  if (st == EQTUNE_OK) st = eqtune_objective_robust(pb->robust, &w->vehicle, &ev->o, &w->err); /* robust */
  if (st != EQTUNE_OK) return st;
  ev->peak_kept = (unsigned)kept;
  eqtune_constraints_eval_with(pb->constraints, &w->vehicle, &ev->o, w->cvals);
  ev->violation = 0.0;
  for (size_t k = 0; k < pb->n_cons; k++) {
    const eqtune_constraint_value *v = &w->cvals[k];
    if (v->equality) ev->violation += fmax(0.0, fabs(v->slack) - v->tolerance);
    else ev->violation += fmax(0.0, -v->slack);
  }
  ev->layout_ok = eqtune_constraints_satisfied(pb->n_cons, w->cvals);
  return EQTUNE_OK;
}

/* Make x the current point: from the cache or evaluated. 0 when stopped. */
static int w_evaluate(worker *w, const double *x) {
  const es_problem *pb = w->pb;
  if (w->have_cur && memcmp(w->cur_x, x, pb->n * sizeof *x) == 0) return 1;
  size_t i;
  es_eval ev;
  if ((i = es_find(&w->own, x)) != SIZE_MAX) {
    ev = w->own.ev[i];
  } else if (w->shared && (i = es_find(w->shared, x)) != SIZE_MAX) {
    ev = w->shared->ev[i];
  } else {
    if (w->stop) return 0;
    if (pb->stop_flag && *pb->stop_flag) {
      w->interrupted = 1;
      worker_stop(w);
      return 0;
    }
    if (w->evaluations >= w->budget || (pb->deadline > 0 && es_now() > pb->deadline)) {
      worker_stop(w);
      return 0;
    }
    const eqtune_status st = compute_eval(w, x, &ev);
    if (st != EQTUNE_OK) {
      w->status = st;
      worker_stop(w);
      return 0;
    }
    w->evaluations++;
    if (!arch_append(&w->own, x, &ev)) {
      w->status = eqtune_error_set(&w->err, EQTUNE_ENOMEM, "optimizer: out of memory");
      worker_stop(w);
      return 0;
    }
  }
  memcpy(w->cur_x, x, pb->n * sizeof *x);
  w->cur = ev;
  w->cur_m = es_merit_of(pb, &w->scal, &ev);
  w->have_cur = 1;
  if (!w->have_best || es_better(&w->cur_m, &w->best_m)) {
    memcpy(w->best_x, x, pb->n * sizeof *x);
    w->best_m = w->cur_m;
    w->have_best = 1;
  }
  return 1;
}

static double w_objective(unsigned n, const double *x, double *grad, void *data) {
  (void)n;
  (void)grad;
  worker *w = data;
  if (!w_evaluate(w, x)) return HUGE_VAL;
  return w->cur_m.value;
}

/* NLopt's convention c(x) <= 0; the layout slacks are recomputed at x (cheap, and x may have
 * come from the cache). */
static void w_inequalities(unsigned m, double *result, unsigned n, const double *x, double *grad,
                           void *data) {
  (void)n;
  (void)grad;
  worker *w = data;
  const es_problem *pb = w->pb;
  if (!w_evaluate(w, x)) {
    for (unsigned i = 0; i < m; i++) result[i] = 0.0;
    return;
  }
  unsigned k = 0;
  if (pb->layout_varies && pb->n_ineq > 0) {
    eqtune_design_apply(pb->design, x, &w->vehicle, w->equipment);
    eqtune_constraints_eval_with(pb->constraints, &w->vehicle, &w->cur.o, w->cvals);
    for (size_t i = 0; i < pb->n_cons; i++)
      if (!w->cvals[i].equality) result[k++] = -w->cvals[i].slack;
  }
  if (!isnan(w->scal.bound_max)) result[k++] = bound_excess(&w->scal, &w->cur.o);
}

static void w_equalities(unsigned m, double *result, unsigned n, const double *x, double *grad,
                         void *data) {
  (void)n;
  (void)grad;
  worker *w = data;
  const es_problem *pb = w->pb;
  if (!w_evaluate(w, x)) {
    for (unsigned i = 0; i < m; i++) result[i] = 0.0;
    return;
  }
  eqtune_design_apply(pb->design, x, &w->vehicle, w->equipment);
  eqtune_constraints_eval_with(pb->constraints, &w->vehicle, &w->cur.o, w->cvals);
  unsigned k = 0;
  for (size_t i = 0; i < pb->n_cons; i++)
    if (w->cvals[i].equality) result[k++] = w->cvals[i].slack;
}

static int clamp_int(size_t v) { return v > (size_t)INT32_MAX ? INT32_MAX : (int)v; }

/* ---- the peak-tracked local search (ES_JOB_TRACK) --------------------------------------------
 *
 * peak1 and peak2 are the two most prominent peaks (spec §1): where another peak becomes more
 * prominent than one of them the objective jumps, since it then sums another peak's height. The
 * best designs of a peak objective sit exactly there: emu-trailer-layout's optimum (0.12868) has
 * three peaks of equal prominence (6.31, 9.19 and 10.82 Hz, 0.021460), and the highest of them
 * (6.31 Hz) is not counted. A search on the objective alone stalls at these jumps. Each peak's
 * height and prominence, though, are smooth in the design while the peak exists. The tracked
 * search takes the kept peaks of a reference design (es_eval.peaks), follows them to nearby
 * designs by frequency, and hands NLopt's SLSQP the smooth problem that the objective is inside
 * the reference's region: minimise the chosen peaks' weighted heights subject to every other
 * tracked peak being less prominent than each chosen one (two constraints per peak: the chosen
 * peaks' prominences are equal at the optimum too, and their minimum has a kink there), with the
 * layout constraints. For envelope_max (the highest point of the envelope) it is the minimax form
 * over (x, t): minimise t subject to every tracked peak's height <= t. Gradients are forward
 * differences; every evaluation, those included, is a true one, counted and archived, and the
 * job's result is its best design by the true objective, so the tracked model cannot report a
 * value the design does not have. When a run ends in another region (it found a design across a
 * downward jump), the next run starts there. */
#define ES_TRACK_MATCH_HZ 0.5 /* a peak is followed within this (or half the gap to a neighbour) */
#define ES_TRACK_MARGIN 1e-7  /* relative prominence margin: ends on the region's side of a jump */
#define ES_TRACK_HOPS 6       /* tracked runs per job at most */
#define ES_TRACK_MAX_CONS 256 /* inequalities handed to NLopt at most (layout + tracked) */

typedef struct es_track {
  size_t count;                 /* tracked peaks */
  double f_Hz[ES_PEAKS_KEPT];   /* their reference frequencies, ascending */
  double tol_Hz[ES_PEAKS_KEPT]; /* matching window of each */
  int chosen[2];                /* peak1, peak2 among them (-1 when missing) */
  int minimax;                  /* envelope_max: variables (x, t) */
  double scale;                 /* normalisation of values and prominences */
  double w[2];                  /* weights of chosen[0], chosen[1] */
  unsigned m;                   /* inequality count handed to NLopt */
  size_t nc;                    /* tracked constraints: count (minimax) or 2 count */
  double f, c[ES_TRACK_MAX_CONS], df[ES_CMA_MAX_N + 1], dc[ES_TRACK_MAX_CONS * (ES_CMA_MAX_N + 1)]; /* track_eval */
} es_track;

static int track_init(es_track *t, const es_eval *ev, const eqtune_objective_spec *f) {
  memset(t, 0, sizeof *t);
  t->chosen[0] = t->chosen[1] = -1;
  t->count = ev->peak_kept;
  for (size_t i = 0; i < t->count; i++) t->f_Hz[i] = ev->peaks[i].frequency_Hz;
  for (size_t i = 0; i < t->count; i++) {
    double tol = ES_TRACK_MATCH_HZ;
    if (i > 0) tol = fmin(tol, 0.5 * (t->f_Hz[i] - t->f_Hz[i - 1]));
    if (i + 1 < t->count) tol = fmin(tol, 0.5 * (t->f_Hz[i + 1] - t->f_Hz[i]));
    t->tol_Hz[i] = tol;
  }
  const eqtune_objective_result *r = &ev->o.envelope;
  switch (f->kind) {
  case EQTUNE_OBJECTIVE_ENVELOPE_MAX:
    t->minimax = 1;
    t->nc = t->count;
    t->scale = r->envelope_max;
    return t->count > 0 && t->scale > 0;
  case EQTUNE_OBJECTIVE_PEAK1:
  case EQTUNE_OBJECTIVE_PEAK2:
  case EQTUNE_OBJECTIVE_WEIGHTED:
    break;
  default:
    return 0;
  }
  if (!r->has_peak1 || !r->has_peak2) return 0;
  for (size_t i = 0; i < t->count; i++) {
    if (ev->peaks[i].frequency_Hz == r->peak1.frequency_Hz) t->chosen[0] = (int)i;
    if (ev->peaks[i].frequency_Hz == r->peak2.frequency_Hz) t->chosen[1] = (int)i;
  }
  if (t->chosen[0] < 0 || t->chosen[1] < 0) return 0;
  t->nc = 2 * t->count;
  t->w[0] = f->kind == EQTUNE_OBJECTIVE_PEAK2 ? 0.0 : (f->kind == EQTUNE_OBJECTIVE_WEIGHTED ? f->weights[0] : 1.0);
  t->w[1] = f->kind == EQTUNE_OBJECTIVE_PEAK1 ? 0.0 : (f->kind == EQTUNE_OBJECTIVE_WEIGHTED ? f->weights[1] : 1.0);
  t->scale = fmin(ev->peaks[t->chosen[0]].prominence, ev->peaks[t->chosen[1]].prominence);
  return t->scale > 0;
}

/* The evaluation's peak nearest each tracked one within its window: index or -1. */
static void track_match(const es_track *t, const es_eval *ev, int *match) {
  for (size_t i = 0; i < t->count; i++) {
    int b = -1;
    double bd = t->tol_Hz[i];
    for (unsigned k = 0; k < ev->peak_kept; k++) {
      const double d = fabs(ev->peaks[k].frequency_Hz - t->f_Hz[i]);
      if (d <= bd) bd = d, b = (int)k;
    }
    match[i] = b;
  }
}

/* The tracked problem at x (n design variables; the minimax t is not part of x here): f the
 * tracked objective (minimax: unused), c[0..nl) the layout inequalities (and an ε bound), then one
 * per tracked peak (minimax: the peak's height over t, with t = 0; the caller subtracts t).
 * 0 when the worker stopped. */
static int track_values(worker *w, const double *x, unsigned nl, double *f, double *c) {
  const es_track *t = w->track;
  const es_problem *pb = w->pb;
  if (nl) w_inequalities(nl, c, (unsigned)pb->n, x, NULL, w);
  if (!w_evaluate(w, x)) return 0;
  int match[ES_PEAKS_KEPT] = {0};
  track_match(t, &w->cur, match);
  double *ct = c + nl;
  if (t->minimax) {
    *f = 0.0;
    for (size_t i = 0; i < t->count; i++) ct[i] = match[i] < 0 ? -1.0 : w->cur.peaks[match[i]].value / t->scale;
    return 1;
  }
  const int a = match[t->chosen[0]], b = match[t->chosen[1]];
  if (a < 0 || b < 0) { /* a chosen peak is gone: the true value, and infeasible */
    *f = w->cur_m.value;
    for (size_t i = 0; i < 2 * t->count; i++) ct[i] = 1.0;
    return 1;
  }
  *f = t->w[0] * w->cur.peaks[a].value + t->w[1] * w->cur.peaks[b].value;
  /* two smooth constraints per competitor (one per chosen peak), not one against their minimum:
   * at the optimum the chosen peaks' prominences are equal too, and the minimum has a kink there */
  const double pa = w->cur.peaks[a].prominence, pb_ = w->cur.peaks[b].prominence;
  for (size_t i = 0; i < t->count; i++) {
    double *ci = ct + 2 * i;
    if ((int)i == t->chosen[0] || (int)i == t->chosen[1]) {
      ci[0] = ci[1] = -1.0;
    } else if (match[i] < 0) {
      ci[0] = -pa / t->scale, ci[1] = -pb_ / t->scale;
    } else {
      const double pj = w->cur.peaks[match[i]].prominence;
      ci[0] = (pj - pa) / t->scale + ES_TRACK_MARGIN;
      ci[1] = (pj - pb_) / t->scale + ES_TRACK_MARGIN;
    }
  }
  return 1;
}

#define ES_TRACK_FD 1e-6 /* forward-difference step, fraction of each variable's range */

/* Values at x and, when grad is asked for, forward differences (each a true evaluation, kept in
 * the archive like any other). Into w->track's scratch: f, c[m], df[n], dc[m*n]. */
static int track_eval(worker *w, unsigned nn, const double *x, unsigned m, int want_grad) {
  es_track *t = (es_track *)w->track;
  const es_problem *pb = w->pb;
  const size_t n = pb->n;
  const unsigned nl = m - (unsigned)t->nc;
  if (!track_values(w, x, nl, &t->f, t->c)) return 0;
  if (t->minimax)
    for (size_t i = 0; i < t->count; i++) t->c[nl + i] -= x[n] / t->scale;
  if (!want_grad) return 1;
  double xh[ES_CMA_MAX_N + 1], fh, ch[ES_TRACK_MAX_CONS];
  memcpy(xh, x, n * sizeof *xh);
  for (size_t i = 0; i < n; i++) {
    const double r = pb->ub[i] - pb->lb[i];
    double h = ES_TRACK_FD * r;
    if (x[i] + h > pb->ub[i]) h = -h;
    if (!(fabs(h) > 0) || !isfinite(h)) { /* a fixed variable (min = max): nothing to differentiate */
      t->df[i] = 0.0;
      for (unsigned k = 0; k < m; k++) t->dc[k * nn + i] = 0.0;
      continue;
    }
    xh[i] = x[i] + h;
    if (!track_values(w, xh, nl, &fh, ch)) return 0;
    xh[i] = x[i];
    t->df[i] = (fh - t->f) / h;
    for (unsigned k = 0; k < m; k++) {
      double ck = ch[k];
      if (t->minimax && k >= nl) ck -= x[n] / t->scale;
      t->dc[k * nn + i] = (ck - t->c[k]) / h;
    }
  }
  if (t->minimax) {
    t->df[n] = 1.0 / t->scale;
    for (unsigned k = 0; k < m; k++) t->dc[k * nn + n] = k >= nl ? -1.0 / t->scale : 0.0;
  }
  w_evaluate(w, x); /* x the current point again (cached) */
  return 1;
}

static double track_objective(unsigned nn, const double *x, double *grad, void *data) {
  worker *w = data;
  es_track *t = (es_track *)w->track;
  if (!track_eval(w, nn, x, t->m, grad != NULL)) return HUGE_VAL;
  if (grad) memcpy(grad, t->df, nn * sizeof *grad);
  if (t->minimax) return x[nn - 1] / t->scale;
  return t->f;
}

static void track_constraints(unsigned m, double *result, unsigned nn, const double *x, double *grad,
                              void *data) {
  worker *w = data;
  es_track *t = (es_track *)w->track;
  if (!track_eval(w, nn, x, m, grad != NULL)) {
    for (unsigned i = 0; i < m; i++) result[i] = 0.0;
    if (grad) memset(grad, 0, (size_t)m * nn * sizeof *grad);
    return;
  }
  memcpy(result, t->c, m * sizeof *result);
  if (grad) memcpy(grad, t->dc, (size_t)m * nn * sizeof *grad);
}

/* One tracked SLSQP run from x (the worker's current point), on what the worker's budget has left.
 * 0 when the reference cannot be tracked (kind, missing peak) or out of memory. */
static int track_run(worker *w, double *x, const double *step, double xtol_rel) {
  const es_problem *pb = w->pb;
  const size_t n = pb->n;
  es_track *t = malloc(sizeof *t);
  if (!t) {
    w->status = eqtune_error_set(&w->err, EQTUNE_ENOMEM, "optimizer: out of memory");
    worker_stop(w);
    return 0;
  }
  if (n > ES_CMA_MAX_N || !track_init(t, &w->cur, &w->scal.f[0])) {
    free(t);
    return 0;
  }
  const size_t nn = n + (size_t)t->minimax;
  double lb[ES_CMA_MAX_N + 1], ub[ES_CMA_MAX_N + 1], xs[ES_CMA_MAX_N + 1], st[ES_CMA_MAX_N + 1];
  double tol[ES_TRACK_MAX_CONS];
  for (size_t i = 0; i < n; i++) lb[i] = pb->lb[i], ub[i] = pb->ub[i], xs[i] = x[i], st[i] = step[i];
  if (t->minimax) lb[n] = 0.0, ub[n] = 4.0 * t->scale, xs[n] = t->scale, st[n] = 0.05 * t->scale;
  const size_t n_ineq = (pb->layout_varies ? pb->n_ineq : 0) + (isnan(w->scal.bound_max) ? 0 : 1) + t->nc;
  t->m = (unsigned)n_ineq;
  /* equality layout constraints (total mass) are not tracked: es_optimize_auto does not run it */
  nlopt_opt opt = n_ineq <= ES_TRACK_MAX_CONS && !(pb->layout_varies && pb->n_eq) ? nlopt_create(NLOPT_LD_SLSQP, (unsigned)nn) : NULL;
  if (!opt) {
    free(t);
    return 0;
  }
  for (size_t i = 0; i < n_ineq; i++) tol[i] = 1e-9;
  w->track = t;
  nlopt_set_lower_bounds(opt, lb);
  nlopt_set_upper_bounds(opt, ub);
  nlopt_set_min_objective(opt, track_objective, w);
  nlopt_add_inequality_mconstraint(opt, (unsigned)n_ineq, track_constraints, w, tol);
  nlopt_set_initial_step(opt, st);
  nlopt_set_xtol_rel(opt, xtol_rel);
  nlopt_set_ftol_rel(opt, 1e-12);
  nlopt_set_maxeval(opt, clamp_int(w->budget - w->evaluations + 1));
  if (pb->deadline > 0) nlopt_set_maxtime(opt, fmax(1e-3, pb->deadline - es_now()));
  w->running = opt;
  double f;
  nlopt_optimize(opt, xs, &f);
  w->running = NULL;
  nlopt_destroy(opt);
  w->track = NULL;
  free(t);
  return 1;
}

/* ES_JOB_TRACK: tracked runs from x0, the next one from the job's best design with half the step
 * while a run improves on it (up to ES_TRACK_HOPS runs). */
static void run_track_job(worker *w, const es_job *j, double *x, double *step) {
  const size_t n = w->pb->n;
  w_evaluate(w, x);
  for (int hop = 0; hop < ES_TRACK_HOPS && !w->stop && w->evaluations < w->budget; hop++) {
    const es_merit before = w->best_m;
    if (!w_evaluate(w, w->best_x)) break;
    memcpy(x, w->best_x, n * sizeof *x);
    if (!track_run(w, x, step, j->xtol_rel)) break;
    if (!es_better(&w->best_m, &before) && hop > 0) break;
    for (size_t i = 0; i < n; i++) step[i] *= 0.5;
  }
}


static void run_job(worker *w, es_job *j) {
  const es_problem *pb = w->pb;
  const size_t n = pb->n;
  w->scal = j->scal;
  w->budget = j->budget;
  if (j->kind == ES_JOB_EVAL || n == 0) {
    w_evaluate(w, j->x0);
    return;
  }
  double *x = malloc(n * sizeof *x), *step = malloc(n * sizeof *step), *tol = NULL;
  nlopt_opt opt = NULL;
  if (!x || !step) goto oom;
  for (size_t i = 0; i < n; i++) {
    x[i] = fmin(pb->ub[i], fmax(pb->lb[i], j->x0[i]));
    const double r = pb->ub[i] - pb->lb[i];
    step[i] = j->step ? j->step[i] : j->step_frac * r;
    if (!(step[i] > 0)) step[i] = 1e-3 * r;
  }
  if (j->kind == ES_JOB_TRACK) {
    run_track_job(w, j, x, step);
    free(x);
    free(step);
    return;
  }
  const size_t n_ineq = (pb->layout_varies ? pb->n_ineq : 0) + (isnan(j->scal.bound_max) ? 0 : 1);
  const size_t n_eq = pb->layout_varies ? pb->n_eq : 0;
  nlopt_algorithm alg = j->kind == ES_JOB_BOBYQA ? NLOPT_LN_BOBYQA : NLOPT_LN_COBYLA;
  if (n_ineq || n_eq || n < 2) alg = NLOPT_LN_COBYLA; /* BOBYQA: bounds only, n >= 2 */
  opt = nlopt_create(alg, (unsigned)n);
  if (!opt) goto oom;
  nlopt_set_lower_bounds(opt, pb->lb);
  nlopt_set_upper_bounds(opt, pb->ub);
  nlopt_set_min_objective(opt, w_objective, w);
  const size_t nt = n_ineq > n_eq ? n_ineq : n_eq;
  tol = malloc((nt ? nt : 1) * sizeof *tol);
  if (!tol) goto oom;
  for (size_t i = 0; i < nt; i++) tol[i] = 1e-9;
  if (n_ineq) nlopt_add_inequality_mconstraint(opt, (unsigned)n_ineq, w_inequalities, w, tol);
  if (n_eq) nlopt_add_equality_mconstraint(opt, (unsigned)n_eq, w_equalities, w, tol);
  nlopt_set_initial_step(opt, step);
  nlopt_set_xtol_rel(opt, j->xtol_rel);
  nlopt_set_ftol_rel(opt, 1e-10);
  /* our own count is the strict cap; NLopt's is only a backstop (int, so clamped) */
  nlopt_set_maxeval(opt, clamp_int(j->budget + 1));
  if (pb->deadline > 0) nlopt_set_maxtime(opt, fmax(1e-3, pb->deadline - es_now()));
  nlopt_srand(pb->seed); /* per thread, carried over between runs: reseed every run */
  w->running = opt;
  double f;
  w_evaluate(w, x); /* the start, so that the job's best includes it */
  if (!w->stop) nlopt_optimize(opt, x, &f);
  w->running = NULL;
  nlopt_destroy(opt);
  free(x);
  free(step);
  free(tol);
  return;
oom:
  nlopt_destroy(opt);
  free(x);
  free(step);
  free(tol);
  w->status = eqtune_error_set(&w->err, EQTUNE_ENOMEM, "optimizer: out of memory");
}

eqtune_status es_run_jobs(es_main *m, es_job *jobs, size_t count, eqtune_error *err) {
  const es_problem *pb = m->pb;
  /* shares of what is left, in job order: the strict cap */
  size_t left = m->budget > m->evaluations ? m->budget - m->evaluations : 0;
  for (size_t i = 0; i < count; i++) {
    jobs[i].best = SIZE_MAX;
    jobs[i].used = 0;
    if (m->stopped || m->interrupted) jobs[i].budget = 0;
    if (jobs[i].budget > left) jobs[i].budget = left;
    left -= jobs[i].budget;
  }
  if (count == 0) return EQTUNE_OK;
  worker *ws = calloc(count, sizeof *ws);
  if (!ws) return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  int ok = 1;
  for (size_t i = 0; i < count; i++) ok &= worker_init(&ws[i], pb, &m->arch);
  if (!ok) {
    for (size_t i = 0; i < count; i++) worker_free(&ws[i]);
    free(ws);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  }
  size_t nt = pb->threads < count ? pb->threads : count;
  if (nt < 1) nt = 1;
#ifdef _OPENMP
#pragma omp parallel for num_threads((int)nt) schedule(dynamic, 1) if (nt > 1)
  for (size_t i = 0; i < count; i++)
    if (jobs[i].budget > 0 || jobs[i].kind == ES_JOB_EVAL) run_job(&ws[i], &jobs[i]);
#else
  (void)nt;
  for (size_t i = 0; i < count; i++)
    if (jobs[i].budget > 0 || jobs[i].kind == ES_JOB_EVAL) run_job(&ws[i], &jobs[i]);
#endif
  eqtune_status st = EQTUNE_OK;
  for (size_t i = 0; i < count && st == EQTUNE_OK; i++) {
    worker *w = &ws[i];
    if (w->status != EQTUNE_OK) {
      st = w->status;
      if (err) *err = w->err;
      break;
    }
    for (size_t r = 0; r < w->own.count; r++) {
      if (es_find(&m->arch, es_x(&w->own, r)) != SIZE_MAX) continue; /* two jobs met */
      if (!main_append(m, es_x(&w->own, r), &w->own.ev[r])) {
        st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
        break;
      }
    }
    m->evaluations += w->evaluations;
    if (w->interrupted) m->interrupted = 1;
    jobs[i].used = w->evaluations;
    if (w->have_best) jobs[i].best = es_find(&m->arch, w->best_x);
  }
  for (size_t i = 0; i < count; i++) worker_free(&ws[i]);
  free(ws);
  return st;
}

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
  es_job *jobs = calloc(count ? count : 1, sizeof *jobs);
  if (!jobs) return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  for (size_t k = 0; k < count; k++) {
    jobs[k].kind = ES_JOB_EVAL;
    jobs[k].scal = *s;
    jobs[k].x0 = pts + k * n;
    jobs[k].budget = 1;
  }
  eqtune_status st = es_run_jobs(m, jobs, count, err);
  for (size_t k = 0; k < count && st == EQTUNE_OK; k++) {
    const size_t i = es_find(&m->arch, pts + k * n);
    if (i != SIZE_MAX && !sample_add(ss, i))
      st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  }
  free(jobs);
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
    if (n == 1) {
      const double range = pb->ub[0] - pb->lb[0];
      if (round == 0) {
        for (size_t k = 0; k < want; k++)
          pts[k] = want > 1 ? pb->lb[0] + range * (double)k / (double)(want - 1) : 0.5 * (pb->lb[0] + pb->ub[0]);
        spacing = want > 1 ? 1.0 / (double)(want - 1) : 1.0;
      } else {
        /* midpoints of the current grid */
        for (size_t k = 0; k < want; k++) pts[k] = pb->lb[0] + range * spacing * ((double)k + 0.5);
        spacing *= 0.5;
        grid = 2 * grid - 1;
      }
    } else if (!lhs(pb, want, &rng, pts)) {
      goto oom;
    }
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
      size_t take = 0, pos[ES_BATCH];
      for (size_t a = 0; a < ss.count && take < ES_BATCH; a++) {
        const size_t c = order[a];
        if (ss.used[c]) continue;
        const double *xc = es_x(&m->arch, ss.idx[c]);
        int near = 0;
        for (size_t b = 0; b < a && !near; b++)
          near = es_distance(pb, es_x(&m->arch, ss.idx[order[b]]), xc) < rad;
        for (size_t o = 0; o < *optima_count && !near; o++)
          near = es_distance(pb, es_x(&m->arch, optima[o]), xc) < rad;
        if (near) continue;
        pos[take++] = c;
      }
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
      for (size_t k = 0; k < take; k++) {
        const size_t bi = jobs[k].best;
        if (bi == SIZE_MAX) continue;
        const es_merit mb = es_merit_of(pb, s, &m->arch.ev[bi]);
        int same = 0;
        for (size_t o = 0; o < *optima_count && !same; o++) {
          if (es_distinct(pb, es_x(&m->arch, bi), es_x(&m->arch, optima[o]))) continue;
          same = 1;
          const es_merit mo = es_merit_of(pb, s, &m->arch.ev[optima[o]]);
          if (es_better(&mb, &mo)) optima[o] = bi;
        }
        if (!same && *optima_count < optima_cap) optima[(*optima_count)++] = bi;
      }
    }
  }
done:
#undef LEFT
  /* optima best first */
  for (size_t i = 1; i < *optima_count; i++) {
    const size_t t = optima[i];
    const es_merit mt = es_merit_of(pb, s, &m->arch.ev[t]);
    size_t j = i;
    while (j > 0) {
      const es_merit mp = es_merit_of(pb, s, &m->arch.ev[optima[j - 1]]);
      if (!es_better(&mt, &mp)) break;
      optima[j] = optima[j - 1];
      j--;
    }
    optima[j] = t;
  }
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

/* Differential evolution seeded by the archive: the population is the best pairwise distinct
 * designs evaluated so far (samples and local-search points), then generations of
 * current-to-pbest/1/bin (JADE, Zhang & Sanderson 2009) with jDE's self-adapted F and CR
 * (Brest et al. 2006), selection by Deb's feasibility rules (es_better). A generation is one
 * batch of jobs. Returns the best population member in *best_io. */
static eqtune_status es_de(es_main *m, const es_scalar *s, size_t budget, size_t *best_io,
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
  es_job *jobs = calloc(cnt, sizeof *jobs);
  eqtune_status st = EQTUNE_OK;
  if (!pts || !jobs) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  const double *xb = es_x(&m->arch, *best_io);
  for (size_t i = 0; i < n; i++)
    for (size_t k = 0; k < levels; k++) {
      double *p = pts + (i * levels + k) * n;
      memcpy(p, xb, n * sizeof *p);
      p[i] = pb->lb[i] + (pb->ub[i] - pb->lb[i]) * ((double)k + 0.5) / (double)levels;
      jobs[i * levels + k] = (es_job){.kind = ES_JOB_EVAL, .scal = *s, .x0 = p, .budget = 1};
    }
  if ((st = es_run_jobs(m, jobs, cnt, err)) != EQTUNE_OK) goto done;
  /* the best scan points distinct from the best design and from each other */
  size_t pick[ES_BATCH], pick_var[ES_BATCH], take = 0;
  es_merit pm[ES_BATCH];
  const double *xbest = es_x(&m->arch, *best_io);
  /* candidates: scan points that moved their variable by more than a quarter of its range (a
   * jump to another basin, not a step a local search would make), at most one per variable */
  for (size_t c = 0; c < cnt; c++) {
    if (jobs[c].best == SIZE_MAX) continue;
    const size_t k = jobs[c].best, var = c / levels;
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
  free(jobs);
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
static eqtune_status es_compass(es_main *m, const es_scalar *s, size_t budget, double h0,
                                size_t *best_io, size_t *used, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n, before = m->evaluations;
  const size_t limit = m->evaluations + (budget < m->budget - m->evaluations ? budget : m->budget - m->evaluations);
  double *pts = malloc(2 * n * n * sizeof *pts);
  es_job *jobs = calloc(2 * n, sizeof *jobs);
  eqtune_status st = EQTUNE_OK;
  if (!pts || !jobs) {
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
        jobs[cnt] = (es_job){.kind = ES_JOB_EVAL, .scal = *s, .x0 = p, .budget = 1};
        cnt++;
      }
    if (cnt > left) cnt = left;
    if ((st = es_run_jobs(m, jobs, cnt, err)) != EQTUNE_OK) goto done;
    es_merit mb = es_merit_of(pb, s, &m->arch.ev[*best_io]);
    size_t nb = SIZE_MAX;
    for (size_t k = 0; k < cnt; k++) {
      if (jobs[k].best == SIZE_MAX) continue;
      const es_merit mk = es_merit_of(pb, s, &m->arch.ev[jobs[k].best]);
      if (es_better(&mk, &mb)) {
        mb = mk;
        nb = jobs[k].best;
      }
    }
    if (nb != SIZE_MAX) *best_io = nb;
    else h *= 0.5;
  }
done:
  *used = m->evaluations - before;
  free(pts);
  free(jobs);
  return st;
}

/* ---- eqtune_optimize with global = "auto" -------------------------------------------------- */

int es_best_on_record(void *user, size_t index) {
  es_best_tracker *a = user;
  const es_merit mr = es_merit_of(a->m->pb, a->s, &a->m->arch.ev[index]);
  if (a->best == SIZE_MAX || es_better(&mr, &a->best_m)) {
    a->best = index;
    a->best_m = mr;
  }
  if (a->set->progress)
    return a->set->progress(a->set->progress_user, a->m->arch.count, a->best_m.value);
  return 0;
}

static eqtune_status point_of(const es_main *m, const es_scalar *s, size_t i, eqtune_design_point *p) {
  const size_t n = m->pb->n;
  p->x = malloc((n ? n : 1) * sizeof *p->x);
  if (!p->x) return EQTUNE_ENOMEM;
  if (n) memcpy(p->x, es_x(&m->arch, i), n * sizeof *p->x);
  const es_merit me = es_merit_of(m->pb, s, &m->arch.ev[i]);
  p->value = me.value;
  p->result = m->arch.ev[i].o.envelope;
  p->feasible = me.feasible;
  return EQTUNE_OK;
}

eqtune_status es_optimize_auto_once(const eqtune_design *d, const eqtune_analysis *an,
                                    const eqtune_optimizer_settings *set,
                                    eqtune_optimizer_outcome *out, eqtune_error *err) {
  if (eqtune_design_dimension(d) == 1) return es_search_1d(d, an, set, out, err); /* search_1d.c */
  es_problem pb;
  es_main m;
  eqtune_status st = es_problem_init(&pb, d, an, &set->constraints, err);
  if (st != EQTUNE_OK) return st;
  pb.seed = set->seed;
  pb.threads = set->threads > 0 ? set->threads : 1;
  pb.stop_flag = set->stop;
  pb.comfort = es_needs_comfort(set->objective.kind) ? &set->objective : NULL;
  pb.robust = set->objective.robust; /* robust */
  /* a stroke limit: the stroke comes from the same comfort pass */
  if (!pb.comfort && !isnan(set->constraints.max_mount_stroke_mm))
    pb.comfort = &set->constraints.stroke_settings;
  const double t0 = es_now();
  if (set->max_time_s > 0) pb.deadline = t0 + set->max_time_s;
  es_main_init(&m, &pb, es_clamp_budget(set->max_evaluations), err);
  es_scalar s;
  memset(&s, 0, sizeof s);
  s.kind = ES_SCALAR_OBJECTIVE;
  s.f[0] = set->objective;
  s.bound.kind = EQTUNE_OBJECTIVE_PEAK2;
  s.bound_max = set->peak2_max;
  es_best_tracker ac = {&m, set, &s, SIZE_MAX, {0, 0, 0}};
  m.on_record = es_best_on_record;
  m.user = &ac;
  const size_t n = pb.n;
  size_t *optima = NULL;
  double *x = malloc((n ? n : 1) * sizeof *x);
  es_multistart_report rep = {0};
  size_t track_used = 0, cma11_used = 0, race_used = 0, race_runs = 0, n_opt = 0, polish_used = 0, gens = 0, de_used = 0, scan_used = 0, compass_used = 0, hop_rounds = 0, hop_used = 0, late_used = 0,
         mount_used = 0;
  es_job_kind local = (pb.n_ineq || pb.n_eq || !isnan(set->peak2_max) || n < 2) ? ES_JOB_COBYLA : ES_JOB_BOBYQA;
  if (strcmp(set->local_algorithm, "LN_COBYLA") == 0) local = ES_JOB_COBYLA;
  else if (strcmp(set->local_algorithm, "LN_BOBYQA") == 0) local = ES_JOB_BOBYQA;
  if (!x) goto oom;
  eqtune_design_start(d, x);
  es_job j0 = {.kind = ES_JOB_EVAL, .scal = s, .x0 = x, .budget = 1};
  if ((st = es_run_jobs(&m, &j0, 1, err)) != EQTUNE_OK) goto done;
  if (j0.best == SIZE_MAX) {
    st = eqtune_error_set(err, EQTUNE_EINTERRUPTED, "optimizer: interrupted before the first evaluation");
    goto done;
  }
  const size_t start = j0.best;
  const size_t optima_cap = 256;
  optima = malloc(optima_cap * sizeof *optima);
  if (!optima) goto oom;
  /* the peak-tracked search runs for the objectives made of peaks, not with an equality layout
   * constraint (almost every step would leave it) */
  const eqtune_objective_kind fk = s.f[0].kind;
  const int trackable = n > 1 && n <= ES_CMA_MAX_N && !(pb.layout_varies && pb.n_eq) &&
                        (fk == EQTUNE_OBJECTIVE_PEAK1 || fk == EQTUNE_OBJECTIVE_PEAK2 ||
                         fk == EQTUNE_OBJECTIVE_WEIGHTED || fk == EQTUNE_OBJECTIVE_ENVELOPE_MAX);
  if (n > 0) {
    const size_t left = m.budget - m.evaluations;
    size_t reserve = left / 10;
    if (reserve > ES_RESERVE_PER_VARIABLE * n) reserve = ES_RESERVE_PER_VARIABLE * n;
    const double frac = n == 1 ? 1.0 : 0.2;
    const size_t ms_budget = (size_t)(frac * (double)(left - reserve));
    if ((st = es_multistart(&m, &s, ms_budget, local, optima, optima_cap, &n_opt, &rep, err)) != EQTUNE_OK)
      goto done;
    if (n > 1 && ac.best != SIZE_MAX) {
      size_t b = ac.best;
      if ((st = es_scan(&m, &s, &b, 8, 80, local, &scan_used, err)) != EQTUNE_OK) goto done;
      const size_t l2b = m.budget - m.evaluations;
      /* basin hops after the race when a round costs at most a third of the budget (n <= 6 at
       * B = 3000), else the second coordinate scan of before */
      const size_t hop_cost = n <= ES_CMA_MAX_N ? es_hop_round_cost(&pb, trackable) : SIZE_MAX;
      const int hop = hop_cost <= m.budget / 3;
      const size_t scan2 = hop ? hop_cost : 6 * n + 4 * 40;
      size_t de_budget = l2b > reserve + scan2 ? l2b - reserve - scan2 : 0;
      if (hop) de_budget = (size_t)(ES_HOP_RACE_SHARE * (double)de_budget);
      if (n <= ES_CMA_MAX_N) {
        /* the race: CMA-ES from the ES_RACE_RUNS best designs in distinct basins */
        size_t starts[ES_CMA_MAX_RUNS];
        race_runs = es_pick_starts(&m, &s, ES_RACE_RUNS, ES_RACE_MIN_DISTANCE, starts);
        size_t lambda = 4 + (size_t)(3.0 * log((double)n)); /* CMA-ES's default, or 2n if larger: */
        if (lambda < 2 * n) lambda = 2 * n; /* measured better than 9 on emu-trailer-layout (n = 6) */
        /* the race, then the final approach from its best with what the winner has learnt */
        const size_t final_budget = (size_t)(ES_FINAL_SHARE * (double)de_budget);
        double C[ES_CMA_MAX_N * ES_CMA_MAX_N], sig = ES_RACE_SIGMA0;
        size_t fin = SIZE_MAX, nfin = 0;
        if ((st = es_cma_race(&m, &s, starts, race_runs, ES_RACE_SIGMA0, lambda, de_budget - final_budget, &b,
                              &gens, 1, &fin, &nfin, C, &sig, err)) != EQTUNE_OK)
          goto done;
        race_used = m.evaluations - (m.budget - l2b);
        if (nfin == 1 && final_budget > 0) {
          if ((st = es_cma11(&m, &s, final_budget, sig, C, &fin, &cma11_used, err)) != EQTUNE_OK) goto done;
        }
        if (ac.best != SIZE_MAX) b = ac.best; /* the second scan from the best so far */
      } else if ((st = es_de(&m, &s, de_budget, &b, &gens, err)) != EQTUNE_OK) {
        goto done;
      }
      if (!race_runs) de_used = m.evaluations - (m.budget - l2b);
      else de_used = race_used;
      if (hop) {
        const size_t left_now = m.budget - m.evaluations;
        if (left_now > reserve &&
            (st = es_hop(&m, &s, &b, left_now - reserve, local, trackable, &hop_rounds, &hop_used, err)) != EQTUNE_OK)
          goto done;
        /* the mount frequencies permuted among the units: the assignment of frequencies to units
         * is a discrete choice no continuous step makes (metro-6var seed 3: 0.029831 -> 0.027588) */
        const size_t mount_cost = es_mount_permutation_cost(&pb);
        if (trackable && mount_cost > 0 && m.budget - m.evaluations >= mount_cost + ES_LATE_KEEP) {
          const size_t e0 = m.evaluations;
          int imp;
          if ((st = es_permute_mounts(&m, &s, &b, ES_JOB_TRACK, &imp, err)) != EQTUNE_OK) goto done;
          mount_used = m.evaluations - e0;
        }
        /* other basins refined on what is left of the reserve but ES_LATE_KEEP (up to
         * ES_LATE_REFINE of them): the compass and polish that would have it seldom change a
         * design the tracked search has finished */
        const size_t left_late = m.budget - m.evaluations;
        size_t late_k = left_late > ES_LATE_KEEP ? (left_late - ES_LATE_KEEP) / ES_LATE_LOCAL : 0;
        if (late_k > ES_LATE_REFINE) late_k = ES_LATE_REFINE;
        if (trackable && late_k > 0) {
          const size_t e0 = m.evaluations;
          int imp;
          if ((st = es_refine_basins(&m, &s, late_k + 1, 1, ES_LATE_LOCAL, ES_JOB_TRACK, &b, &imp, err)) != EQTUNE_OK)
            goto done;
          late_used = m.evaluations - e0;
        }
      } else if (scan2 > 0 && m.budget - m.evaluations >= reserve + scan2) {
        size_t u2 = 0;
        if ((st = es_scan(&m, &s, &b, 6, 40, local, &u2, err)) != EQTUNE_OK) goto done;
        scan_used += u2;
      }
    }
    /* the peak-tracked search from the best design on the reserve: it converges onto the jumps
     * where the best designs of a peak objective lie (measured on seeds 1-20 of
     * emu-trailer-layout: 15 reach 0.128937, 7 with compass and polish instead; docs/search.md) */
    if (trackable && m.budget > m.evaluations && !m.interrupted && ac.best != SIZE_MAX) {
      memcpy(x, es_x(&m.arch, ac.best), n * sizeof *x);
      es_job jt = {.kind = ES_JOB_TRACK, .scal = s, .x0 = x, .step_frac = 0.01, .budget = m.budget - m.evaluations,
                   .xtol_rel = 1e-10};
      if ((st = es_run_jobs(&m, &jt, 1, err)) != EQTUNE_OK) goto done;
      track_used = jt.used;
    }
    /* compass search from the best, then the local polish with what is left */
    if (n > 1 && m.budget > m.evaluations && !m.interrupted && ac.best != SIZE_MAX) {
      size_t b = ac.best;
      const size_t l4 = m.budget - m.evaluations;
      if ((st = es_compass(&m, &s, l4 - l4 / 4, 0.02, &b, &compass_used, err)) != EQTUNE_OK) goto done;
    }
    if (m.budget > m.evaluations && !m.interrupted && ac.best != SIZE_MAX) {
      memcpy(x, es_x(&m.arch, ac.best), n * sizeof *x);
      es_job jp = {.kind = local, .scal = s, .x0 = x, .step_frac = 0.01, .budget = m.budget - m.evaluations, .xtol_rel = 1e-9};
      if ((st = es_run_jobs(&m, &jp, 1, err)) != EQTUNE_OK) goto done;
      polish_used = jp.used;
      /* the polish may have moved an optimum: keep the list's best up to date */
      if (n_opt > 0 && jp.best != SIZE_MAX && !es_distinct(&pb, es_x(&m.arch, jp.best), es_x(&m.arch, optima[0]))) {
        const es_merit a = es_merit_of(&pb, &s, &m.arch.ev[jp.best]), b = es_merit_of(&pb, &s, &m.arch.ev[optima[0]]);
        if (es_better(&a, &b)) optima[0] = jp.best;
      }
    }
  }
  /* the basin of the final best among the optima (DE, hops and polish may have found a new one) */
  if (ac.best != SIZE_MAX && n > 0 && optima) {
    size_t k = 0;
    while (k < n_opt && es_distinct(&pb, es_x(&m.arch, ac.best), es_x(&m.arch, optima[k]))) k++;
    if (k == n_opt && n_opt < optima_cap) n_opt++;
    if (k < n_opt) {
      memmove(optima + 1, optima, k * sizeof *optima);
      optima[0] = ac.best;
    }
  }
  /* ---- the outcome ---- */
  out->dimension = n;
  out->evaluations = m.evaluations;
  out->interrupted = m.interrupted;
  if ((st = point_of(&m, &s, start, &out->start)) != EQTUNE_OK) goto oom;
  if ((st = point_of(&m, &s, ac.best, &out->best)) != EQTUNE_OK) goto oom;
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
  /* alternatives: as optimizer.c, the best feasible evaluations pairwise distinct */
  if (set->alternatives > 0 && m.arch.count > 1) {
    size_t *idx = malloc(m.arch.count * sizeof *idx);
    es_merit *mv = malloc(m.arch.count * sizeof *mv);
    out->alternatives = calloc(set->alternatives, sizeof *out->alternatives);
    if (!idx || !mv || !out->alternatives) {
      free(idx);
      free(mv);
      goto oom;
    }
    size_t cnt = 0;
    for (size_t i = 0; i < m.arch.count; i++) {
      mv[i] = es_merit_of(&pb, &s, &m.arch.ev[i]);
      if (mv[i].feasible && i != ac.best) idx[cnt++] = i;
    }
    for (size_t i = 1; i < cnt; i++) {
      const size_t k = idx[i];
      size_t jj = i;
      while (jj > 0 && mv[idx[jj - 1]].value > mv[k].value) {
        idx[jj] = idx[jj - 1];
        jj--;
      }
      idx[jj] = k;
    }
    for (size_t i = 0; i < cnt && out->alternative_count < set->alternatives; i++) {
      const double *xr = es_x(&m.arch, idx[i]);
      int ok = es_distinct(&pb, xr, out->best.x);
      for (size_t a = 0; ok && a < out->alternative_count; a++) ok = es_distinct(&pb, xr, out->alternatives[a].x);
      if (ok) {
        if (point_of(&m, &s, idx[i], &out->alternatives[out->alternative_count]) != EQTUNE_OK) {
          free(idx);
          free(mv);
          goto oom;
        }
        out->alternative_count++;
      }
    }
    free(idx);
    free(mv);
  }
  /* the distinct local optima, best first, and their distance from the best design */
  if (n_opt > 0) {
    out->local_optima = calloc(n_opt, sizeof *out->local_optima);
    out->local_optimum_distance = calloc(n_opt, sizeof *out->local_optimum_distance);
    if (!out->local_optima || !out->local_optimum_distance) goto oom;
    for (size_t k = 0; k < n_opt; k++) {
      if (point_of(&m, &s, optima[k], &out->local_optima[k]) != EQTUNE_OK) goto oom;
      out->local_optimum_count++;
      out->local_optimum_distance[k] = es_distance(&pb, out->local_optima[k].x, out->best.x);
    }
  }
  {
    const char *ln = local == ES_JOB_COBYLA ? "LN_COBYLA" : "LN_BOBYQA";
    if (n == 1)
      snprintf(out->stages, sizeof out->stages,
               "auto (1-D): grid %zu points; %zu %s searches from its local minima (%zu evaluations, "
               "%zu optima); %s polish %zu evaluations",
               rep.samples, rep.local_searches, ln, rep.local_evaluations, n_opt, ln, polish_used);
    else {
      char pop_label[48];
      if (race_runs) snprintf(pop_label, sizeof pop_label, "CMA-ES race of %zu runs,", race_runs);
      else snprintf(pop_label, sizeof pop_label, "DE");
      snprintf(out->stages, sizeof out->stages,
               "auto: LHS %zu; MLSL %zu %s searches (%zu evaluations, %zu optima); coordinate scans "
               "%zu; %s %zu generations (%zu); (1+1)-CMA-ES %zu; basin hops %zu rounds (%zu); "
               "mounts permuted %zu; other basins refined %zu; peak-tracked SLSQP %zu; compass %zu; %s polish %zu",
               rep.samples, rep.local_searches, ln, rep.local_evaluations, n_opt, scan_used,
               pop_label, gens,
               de_used, cma11_used, hop_rounds, hop_used, mount_used, late_used, track_used, compass_used, ln, polish_used);
    }
  }
  st = EQTUNE_OK;
  goto done;
oom:
  st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
done:
  if (st != EQTUNE_OK) eqtune_optimizer_outcome_free(out);
  free(optima);
  free(x);
  es_main_free(&m);
  es_problem_free(&pb);
  return st;
}
