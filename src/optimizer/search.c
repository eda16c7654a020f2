/* The search engine (search_internal.h): the scalarisations and merits, the problem, the archive
 * of evaluations (also the cache), and the workers that run jobs on it: single evaluations, the
 * local searches (COBYLA, BOBYQA), the peak-tracked search (ES_JOB_TRACK) and the named NLopt
 * algorithms (ES_JOB_NLOPT, optimizer.c), with one set of NLopt callbacks. The strategies on top:
 * search_auto.c (`global = "auto"`), search_1d.c, optimizer.c (named algorithms), pareto.c. */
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

/* ---- scalarisation and merit ----------------------------------------------------------------- */

double es_scalar_value(const es_scalar *s, const eqtune_objective_evaluation *o) {
  const double f0 = eqtune_objective_value_of(&s->f[0], o);
  if (s->kind == ES_SCALAR_OBJECTIVE) return f0;
  const double f1 = eqtune_objective_value_of(&s->f[1], o);
  const double a = s->w[0] * (f0 - s->z[0]), b = s->w[1] * (f1 - s->z[1]);
  return fmax(a, b) + s->rho * (a + b);
}

es_merit es_merit_of(const es_problem *pb, const es_scalar *s, const es_eval *ev) {
  (void)pb;
  es_merit m;
  m.value = es_scalar_value(s, &ev->o);
  m.feasible = ev->layout_ok;
  m.violation = ev->violation;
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

eqtune_status es_single_init(es_problem *pb, es_main *m, es_scalar *s, es_best_tracker *t, const eqtune_design *d,
                             const eqtune_analysis *an, const eqtune_optimizer_settings *set, unsigned flags,
                             eqtune_error *err) {
  eqtune_status st = es_problem_init(pb, d, an, &set->constraints, err);
  if (st != EQTUNE_OK) return st;
  pb->seed = set->seed;
  if (flags & ES_SINGLE_THREADS) pb->threads = set->threads > 0 ? set->threads : 1;
  pb->stop_flag = set->stop;
  pb->comfort = es_needs_comfort(set->objective.kind) ? &set->objective : NULL;
  pb->robust = set->objective.robust; /* optimize.robust: the value over cases and scatter */
  /* a stroke limit: the stroke comes from the same comfort pass as the objective's */
  if ((flags & ES_SINGLE_STROKE_PASS) && !pb->comfort && !isnan(set->constraints.max_mount_stroke_mm))
    pb->comfort = &set->constraints.stroke_settings;
  if ((flags & ES_SINGLE_DEADLINE) && set->max_time_s > 0) pb->deadline = es_now() + set->max_time_s;
  es_main_init(m, pb, es_clamp_budget(set->max_evaluations), err);
  memset(s, 0, sizeof *s);
  s->kind = ES_SCALAR_OBJECTIVE;
  s->f[0] = set->objective;
  *t = (es_best_tracker){m, set, s, SIZE_MAX, {0, 0, 0}, (flags & ES_SINGLE_LIVE) != 0};
  m->on_record = es_best_on_record;
  m->user = t;
  return EQTUNE_OK;
}

void es_sort_by_merit(const es_main *m, const es_scalar *s, size_t *idx, size_t count) {
  for (size_t i = 1; i < count; i++) {
    const size_t t = idx[i];
    const es_merit mt = es_merit_of(m->pb, s, &m->arch.ev[t]);
    size_t j = i;
    while (j > 0) {
      const es_merit mp = es_merit_of(m->pb, s, &m->arch.ev[idx[j - 1]]);
      if (!es_better(&mt, &mp)) break;
      idx[j] = idx[j - 1];
      j--;
    }
    idx[j] = t;
  }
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
  m->last = SIZE_MAX;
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
  int fresh;                    /* ES_JOB_NLOPT: only the current point is cached (es_job_kind) */
  const es_best_tracker *live;  /* progress after every evaluation, or NULL */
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
  /* optimize.robust: the kinds' robust values beside the nominal ones (objective.h) */
  if (st == EQTUNE_OK) st = eqtune_objective_robust(pb->robust, &w->vehicle, &ev->o, &w->err);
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

/* The progress after an evaluation of an ES_JOB_NLOPT job: the evaluations so far and the best
 * value of the main archive and the job together. */
static void w_report_live(worker *w) {
  const es_best_tracker *t = w->live;
  const es_merit *b = t->best == SIZE_MAX || es_better(&w->best_m, &t->best_m) ? &w->best_m : &t->best_m;
  if (t->set->progress(t->set->progress_user, t->m->evaluations + w->evaluations, b->value)) {
    w->interrupted = 1;
    worker_stop(w);
  }
}

/* Make x the current point: from the cache or evaluated. 0 when stopped. */
static int w_evaluate(worker *w, const double *x) {
  const es_problem *pb = w->pb;
  if (w->have_cur && memcmp(w->cur_x, x, pb->n * sizeof *x) == 0) return 1;
  size_t i;
  es_eval ev;
  int evaluated = 0;
  if (!w->fresh && (i = es_find(&w->own, x)) != SIZE_MAX) {
    ev = w->own.ev[i];
  } else if (!w->fresh && w->shared && (i = es_find(w->shared, x)) != SIZE_MAX) {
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
    evaluated = 1;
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
  if (evaluated && w->live && w->live->set->progress) w_report_live(w);
  return 1;
}

static double w_objective(unsigned n, const double *x, double *grad, void *data) {
  (void)n;
  (void)grad;
  worker *w = data;
  if (!w_evaluate(w, x)) return HUGE_VAL;
  return w->cur_m.value;
}

/* The layout constraints at x in NLopt's convention, the inequalities c(x) <= 0 (`equality` 0)
 * or the equalities c(x) = 0 (1); the slacks are recomputed at x (cheap, and x may have come from
 * the cache). Zeros when stopped. */
static void w_constraints(worker *w, int equality, unsigned m, double *result, const double *x) {
  const es_problem *pb = w->pb;
  if (!w_evaluate(w, x)) {
    for (unsigned i = 0; i < m; i++) result[i] = 0.0;
    return;
  }
  eqtune_design_apply(pb->design, x, &w->vehicle, w->equipment);
  eqtune_constraints_eval_with(pb->constraints, &w->vehicle, &w->cur.o, w->cvals);
  unsigned k = 0;
  for (size_t i = 0; i < pb->n_cons && k < m; i++)
    if ((w->cvals[i].equality != 0) == equality) result[k++] = equality ? w->cvals[i].slack : -w->cvals[i].slack;
}

static void w_inequalities(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data) {
  (void)n;
  (void)grad;
  w_constraints(data, 0, m, result, x);
}

static void w_equalities(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data) {
  (void)n;
  (void)grad;
  w_constraints(data, 1, m, result, x);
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
  const eqtune_envelope_summary *r = &ev->o.envelope;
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
  const size_t n_ineq = (pb->layout_varies ? pb->n_ineq : 0) + t->nc;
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


/* The engine's part of every NLopt run: the bounds, the objective and the layout constraints
 * (n_ineq inequalities, n_eq equalities, tolerance 1e-9) through the worker's callbacks, the
 * seed, and the run from x. 0 when out of memory. */
static int w_run_nlopt(worker *w, nlopt_opt opt, double *x, size_t n_ineq, size_t n_eq, nlopt_result *r) {
  const es_problem *pb = w->pb;
  const size_t nt = n_ineq > n_eq ? n_ineq : n_eq;
  double *tol = malloc((nt ? nt : 1) * sizeof *tol);
  if (!tol) return 0;
  for (size_t i = 0; i < nt; i++) tol[i] = 1e-9;
  nlopt_set_lower_bounds(opt, pb->lb);
  nlopt_set_upper_bounds(opt, pb->ub);
  nlopt_set_min_objective(opt, w_objective, w);
  if (n_ineq) nlopt_add_inequality_mconstraint(opt, (unsigned)n_ineq, w_inequalities, w, tol);
  if (n_eq) nlopt_add_equality_mconstraint(opt, (unsigned)n_eq, w_equalities, w, tol);
  free(tol);
  nlopt_srand(pb->seed); /* per thread, carried over between runs: reseed every run */
  w->running = opt;
  double f;
  *r = w->stop ? NLOPT_FORCED_STOP : nlopt_optimize(opt, x, &f);
  w->running = NULL;
  return 1;
}

/* ES_JOB_NLOPT: the named algorithm from x0, charged for every point but a repeat of the last. */
static void run_nlopt_job(worker *w, es_job *j) {
  const es_problem *pb = w->pb;
  double *x = malloc(pb->n * sizeof *x);
  if (!x) {
    w->status = eqtune_error_set(&w->err, EQTUNE_ENOMEM, "optimizer: out of memory");
    return;
  }
  memcpy(x, j->x0, pb->n * sizeof *x);
  w->fresh = 1;
  nlopt_opt opt = j->make(j->user, &w->err);
  nlopt_result r = NLOPT_FAILURE;
  if (!opt) w->status = EQTUNE_ENOMEM;
  else if (!w_run_nlopt(w, opt, x, pb->layout_varies ? pb->n_ineq : 0, pb->layout_varies ? pb->n_eq : 0, &r))
    w->status = eqtune_error_set(&w->err, EQTUNE_ENOMEM, "optimizer: out of memory");
  j->nlopt_result = (int)r;
  nlopt_destroy(opt);
  free(x);
}

static void run_job(worker *w, es_job *j) {
  const es_problem *pb = w->pb;
  const size_t n = pb->n;
  w->scal = j->scal;
  w->budget = j->budget;
  w->live = j->live;
  if (j->kind == ES_JOB_EVAL || n == 0) {
    w_evaluate(w, j->x0);
    return;
  }
  if (j->kind == ES_JOB_NLOPT) {
    run_nlopt_job(w, j);
    return;
  }
  double *x = malloc(n * sizeof *x), *step = malloc(n * sizeof *step);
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
  const size_t n_ineq = pb->layout_varies ? pb->n_ineq : 0;
  const size_t n_eq = pb->layout_varies ? pb->n_eq : 0;
  nlopt_algorithm alg = j->kind == ES_JOB_BOBYQA ? NLOPT_LN_BOBYQA : NLOPT_LN_COBYLA;
  if (n_ineq || n_eq || n < 2) alg = NLOPT_LN_COBYLA; /* BOBYQA: bounds only, n >= 2 */
  opt = nlopt_create(alg, (unsigned)n);
  if (!opt) goto oom;
  nlopt_set_initial_step(opt, step);
  nlopt_set_xtol_rel(opt, j->xtol_rel);
  nlopt_set_ftol_rel(opt, 1e-10);
  /* our own count is the strict cap; NLopt's is only a backstop (int, so clamped) */
  nlopt_set_maxeval(opt, clamp_int(j->budget + 1));
  if (pb->deadline > 0) nlopt_set_maxtime(opt, fmax(1e-3, pb->deadline - es_now()));
  w_evaluate(w, x); /* the start, so that the job's best includes it */
  nlopt_result r;
  const int ok = w_run_nlopt(w, opt, x, n_ineq, n_eq, &r);
  nlopt_destroy(opt);
  free(x);
  free(step);
  if (ok) return;
  w->status = eqtune_error_set(&w->err, EQTUNE_ENOMEM, "optimizer: out of memory");
  return;
oom:
  nlopt_destroy(opt);
  free(x);
  free(step);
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
  for (size_t i = 0; i < count; i++) {
    ok &= worker_init(&ws[i], pb, &m->arch);
    /* the one point a named algorithm gets from the cache: the last one evaluated */
    if (ok && jobs[i].kind == ES_JOB_NLOPT && m->last != SIZE_MAX) {
      worker *w = &ws[i];
      memcpy(w->cur_x, es_x(&m->arch, m->last), pb->n * sizeof *w->cur_x);
      w->cur = m->arch.ev[m->last];
      w->cur_m = es_merit_of(pb, &jobs[i].scal, &w->cur);
      w->have_cur = 1;
    }
  }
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
    if (w->have_cur) m->last = es_find(&m->arch, w->cur_x);
  }
  for (size_t i = 0; i < count; i++) worker_free(&ws[i]);
  free(ws);
  return st;
}

eqtune_status es_eval_batch(es_main *m, const es_scalar *s, const double *pts, size_t count, size_t *idx,
                            eqtune_error *err) {
  const size_t n = m->pb->n;
  es_job *jobs = calloc(count ? count : 1, sizeof *jobs);
  if (!jobs) return eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
  for (size_t k = 0; k < count; k++) jobs[k] = (es_job){.kind = ES_JOB_EVAL, .scal = *s, .x0 = pts + k * n, .budget = 1};
  const eqtune_status st = es_run_jobs(m, jobs, count, err);
  for (size_t k = 0; idx && k < count; k++) idx[k] = jobs[k].best;
  free(jobs);
  return st;
}
