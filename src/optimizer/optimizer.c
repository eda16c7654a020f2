/* The search: NLopt's global and local algorithms under the layout constraints.
 *
 * Every evaluation goes through one callback that applies the design to the base vehicle,
 * evaluates the objective (objective.h) and the constraints (constraints.c), and keeps its
 * own record of the best feasible design. The result is taken from that record, never from
 * the point NLopt returns: COBYLA has been reported to return success with violated
 * constraints, AUGLAG and the global algorithms evaluate infeasible points, and maxeval is not
 * a strict cap. The constraints are evaluated again at the reported design.
 *
 * NLopt's notes that shape this file (NLopt 2.7 source and issue tracker):
 *  - nonlinear inequality constraints are taken by COBYLA, ISRES, ORIG_DIRECT(_L), AGS, MMA,
 *    CCSAQ, SLSQP and AUGLAG; equalities by COBYLA, ISRES, SLSQP and AUGLAG. Any other
 *    algorithm gets the constraints through AUGLAG (with stopping tolerances on the
 *    subsidiary, without which AUGLAG may not converge);
 *  - MLSL needs a local optimiser and runs until maxeval/maxtime: always set one;
 *  - the random seed is per thread and carries over between runs: nlopt_srand before each.
 * eqtune computes no gradients, so derivative-based algorithms (LD_*, GD_*) are refused.
 */
#include <limits.h>
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/optimizer.h"
#include "optimizer/search_internal.h"
#include "objective/objective_internal.h"

/* NLopt counts evaluations in an int; our budgets are long. Our own count is the strict cap, so
 * NLopt's only needs to be at least as large (clamped, never wrapped). */
static int maxeval_int(long v) { return v <= 0 ? 1 : (v > INT_MAX ? INT_MAX : (int)v); }

eqtune_optimizer_settings eqtune_optimizer_settings_default(void) {
  eqtune_optimizer_settings s;
  memset(&s, 0, sizeof s);
  s.objective.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  s.objective.weights[0] = s.objective.weights[1] = 1.0;
  s.constraints = eqtune_constraint_spec_default();
  s.peak2_max = NAN;
  snprintf(s.global_algorithm, sizeof s.global_algorithm, "auto");
  snprintf(s.local_algorithm, sizeof s.local_algorithm, "auto");
  s.max_evaluations = 3000;
  s.seed = 1;
  s.alternatives = 3;
  s.threads = 1;
  return s;
}

static int algorithm_lookup(const char *name, nlopt_algorithm *out) {
  const int a = (int)nlopt_algorithm_from_string(name);
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS) return 0;
  *out = (nlopt_algorithm)a;
  return 1;
}

int eqtune_algorithm_known(const char *name) {
  if (name && strcmp(name, "auto") == 0) return 1;
  nlopt_algorithm a;
  return algorithm_lookup(name, &a);
}

static int takes_inequalities(nlopt_algorithm a) {
  switch (a) {
  case NLOPT_LN_COBYLA: case NLOPT_GN_ISRES: case NLOPT_GN_ORIG_DIRECT: case NLOPT_GN_ORIG_DIRECT_L:
  case NLOPT_GN_AGS: case NLOPT_AUGLAG: case NLOPT_AUGLAG_EQ: case NLOPT_LN_AUGLAG: case NLOPT_LN_AUGLAG_EQ:
    return 1;
  default: return 0;
  }
}

static int takes_equalities(nlopt_algorithm a) {
  switch (a) {
  case NLOPT_LN_COBYLA: case NLOPT_GN_ISRES: case NLOPT_AUGLAG: case NLOPT_AUGLAG_EQ:
  case NLOPT_LN_AUGLAG: case NLOPT_LN_AUGLAG_EQ:
    return 1;
  default: return 0;
  }
}

static int is_auglag(nlopt_algorithm a) {
  return a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_LN_AUGLAG || a == NLOPT_LN_AUGLAG_EQ;
}

static int needs_local(nlopt_algorithm a) {
  return a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS || a == NLOPT_GN_MLSL || a == NLOPT_GN_MLSL_LDS ||
         is_auglag(a);
}

/* Refuse what cannot run here, with the reason. */
static eqtune_status check_algorithm(const char *role, const char *name, nlopt_algorithm *out,
                                     eqtune_error *err) {
  if (!algorithm_lookup(name, out))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "optimize.algorithm.%s: found \"%s\", expected an NLopt algorithm name "
                            "such as GN_ISRES, GN_DIRECT_L, GN_CRS2_LM, GN_MLSL_LDS, LN_COBYLA, "
                            "LN_BOBYQA, LN_SBPLX or AUGLAG",
                            role, name);
  const char *descr = nlopt_algorithm_name(*out);
  if (strstr(descr, "NOT COMPILED"))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "optimize.algorithm.%s: %s is not compiled into this NLopt build", role,
                            name);
  if (name[1] == 'D' || strncmp(name, "LD_", 3) == 0 || strncmp(name, "GD_", 3) == 0)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "optimize.algorithm.%s: %s needs gradients, which eqtune does not "
                            "compute; use a derivative-free (GN_/LN_) algorithm",
                            role, name);
  return EQTUNE_OK;
}

/* ---- the evaluation callback ------------------------------------------------------------- */

typedef struct {
  double *x;
  double value;
  eqtune_objective_result result;
  int feasible;
  double violation; /* sum of constraint violations, 0 if feasible */
} record;

typedef struct {
  const eqtune_design *design;
  const eqtune_analysis *analysis;
  const eqtune_optimizer_settings *set;
  size_t n, n_ineq, n_eq, n_cons;
  int layout_varies; /* the layout constraints go to NLopt only if positions or masses vary */
  eqtune_constraint_spec cons; /* the settings', prepared (eqtune_constraints_prepare) */
  eqtune_vehicle vehicle;
  eqtune_equipment *equipment;
  eqtune_constraint_value *cvals;
  /* the last evaluation (NLopt asks for the objective and the constraints at the same x);
   * its index into the archive, or -1 */
  long last;
  /* every evaluation, for the best design and the alternatives */
  record *archive;
  size_t archive_count, archive_cap;
  long best_index; /* into archive */
  size_t evaluations;
  long budget;     /* hard cap on evaluations for the running stage */
  int stop;        /* 1: stop requested (interrupt, budget or error) */
  int interrupted;
  eqtune_status status;
  eqtune_error *err;
  nlopt_opt running;
} run_ctx;

/* peak2 as the objectives count it (a missing peak2 is envelope_max) */
static double peak2_of(const eqtune_objective_result *r) {
  const eqtune_objective_spec peak2 = {.kind = EQTUNE_OBJECTIVE_PEAK2};
  return eqtune_objective_value(&peak2, r);
}

static int better(const record *a, const record *b) {
  if (a->feasible != b->feasible) return a->feasible;
  if (!a->feasible) return a->violation < b->violation;
  return a->value < b->value;
}

static void request_stop(run_ctx *c) {
  c->stop = 1;
  if (c->running) nlopt_force_stop(c->running);
}

/* Evaluate x (or take the last evaluation if x is the same). Returns 0 if stopped. */
static int evaluate(run_ctx *c, const double *x) {
  if (c->last >= 0 && memcmp(c->archive[c->last].x, x, c->n * sizeof *x) == 0) return 1;
  if (c->stop) return 0;
  if ((c->set->stop && *c->set->stop) || (long)c->evaluations >= c->budget) {
    if (c->set->stop && *c->set->stop) c->interrupted = 1;
    request_stop(c);
    return 0;
  }
  eqtune_design_apply(c->design, x, &c->vehicle, c->equipment);
  record r = {0};
  /* one evaluation for the objective and the constraints: a comfort kind's pass, or a stroke
   * limit's, gives the stroke to both (eqtune_objective_evaluate's value, bit for bit) */
  const eqtune_objective_kind_info *kind = eqtune_objective_kind_info_of(c->set->objective.kind);
  const eqtune_objective_spec *pass =
      kind && (kind->needs & EQTUNE_NEEDS_COMFORT) ? &c->set->objective
      : !isnan(c->set->constraints.max_mount_stroke_mm) ? &c->set->constraints.stroke_settings
                                                        : NULL;
  eqtune_objective_evaluation ev;
  eqtune_status st = kind ? eqtune_objective_evaluate_all(&c->vehicle, c->analysis, pass, &ev, NULL,
                                                          0, NULL, c->err)
                          : eqtune_error_set(c->err, EQTUNE_EINVAL, "objective: unknown kind %d",
                                             (int)c->set->objective.kind);
  if (st != EQTUNE_OK) {
    c->status = st;
    request_stop(c);
    return 0;
  }
  r.value = eqtune_objective_value_of(&c->set->objective, &ev);
  r.result = ev.envelope;
  c->evaluations++;
  eqtune_constraints_eval_with(&c->cons, &c->vehicle, &ev, c->cvals);
  r.violation = 0.0;
  for (size_t k = 0; k < c->n_cons; k++) {
    const eqtune_constraint_value *v = &c->cvals[k];
    if (v->equality) r.violation += fmax(0.0, fabs(v->slack) - v->tolerance);
    else r.violation += fmax(0.0, -v->slack);
  }
  r.feasible = eqtune_constraints_satisfied(c->n_cons, c->cvals);
  if (!isnan(c->set->peak2_max)) {
    const double over = peak2_of(&r.result) - c->set->peak2_max;
    if (over > 0) {
      r.feasible = 0;
      /* in the unit of the response, scaled to be comparable with metres */
      r.violation += over / fmax(c->set->peak2_max, 1e-300);
    }
  }
  /* archive */
  if (c->archive_count == c->archive_cap) {
    const size_t cap = c->archive_cap ? 2 * c->archive_cap : 256;
    record *a = realloc(c->archive, cap * sizeof *a);
    double *xs = a ? malloc(cap * c->n * sizeof *xs) : NULL;
    if (!a || (c->n && !xs)) {
      if (a) c->archive = a;
      free(xs);
      c->status = eqtune_error_set(c->err, EQTUNE_ENOMEM, "optimizer: out of memory");
      request_stop(c);
      return 0;
    }
    /* keep x vectors in one block per growth; old ones stay where they are */
    for (size_t i = c->archive_cap; i < cap; i++) a[i].x = xs + (i - c->archive_cap) * c->n;
    c->archive = a;
    c->archive_cap = cap;
  }
  record *slot = &c->archive[c->archive_count];
  double *keep = slot->x;
  *slot = r;
  slot->x = keep;
  memcpy(slot->x, x, c->n * sizeof *x);
  if (c->best_index < 0 || better(slot, &c->archive[c->best_index])) c->best_index = (long)c->archive_count;
  c->last = (long)c->archive_count;
  c->archive_count++;
  if (c->set->progress &&
      c->set->progress(c->set->progress_user, c->evaluations, c->archive[c->best_index].value)) {
    c->interrupted = 1;
    request_stop(c);
  }
  return 1;
}

static double objective_cb(unsigned n, const double *x, double *grad, void *data) {
  (void)n;
  (void)grad;
  run_ctx *c = data;
  if (!evaluate(c, x)) return HUGE_VAL;
  return c->archive[c->last].value;
}

/* NLopt's convention: c(x) <= 0. */
static void inequality_cb(unsigned m, double *result, unsigned n, const double *x, double *grad,
                          void *data) {
  (void)n;
  (void)grad;
  run_ctx *c = data;
  if (!evaluate(c, x)) {
    for (unsigned i = 0; i < m; i++) result[i] = 0.0;
    return;
  }
  unsigned k = 0;
  for (size_t i = 0; i < c->n_cons && c->layout_varies; i++)
    if (!c->cvals[i].equality) result[k++] = -c->cvals[i].slack;
  if (!isnan(c->set->peak2_max)) {
    result[k++] = (peak2_of(&c->archive[c->last].result) - c->set->peak2_max) /
                  fmax(c->set->peak2_max, 1e-300);
  }
}

static void equality_cb(unsigned m, double *result, unsigned n, const double *x, double *grad,
                        void *data) {
  (void)n;
  (void)grad;
  run_ctx *c = data;
  if (!evaluate(c, x)) {
    for (unsigned i = 0; i < m; i++) result[i] = 0.0;
    return;
  }
  unsigned k = 0;
  for (size_t i = 0; i < c->n_cons && c->layout_varies; i++)
    if (c->cvals[i].equality) result[k++] = c->cvals[i].slack;
}

/* ---- one stage ----------------------------------------------------------------------------- */

/* Build the NLopt object for `alg`, wrapping it in AUGLAG when it cannot take the constraints. */
static nlopt_opt make_opt(run_ctx *c, nlopt_algorithm alg, const char *local_name, char *descr,
                          size_t descr_size, long stage_budget) {
  const unsigned n = (unsigned)c->n;
  const int has_cons = c->n_ineq > 0 || c->n_eq > 0;
  const int wrap = has_cons && !is_auglag(alg) &&
                   (!takes_inequalities(alg) || (c->n_eq > 0 && !takes_equalities(alg)));
  nlopt_opt opt = nlopt_create(wrap ? NLOPT_AUGLAG : alg, n);
  if (!opt) return NULL;
  nlopt_opt sub = NULL;
  if (wrap || needs_local(alg)) {
    /* the subsidiary: the algorithm itself under AUGLAG, or a local polish for MLSL/AUGLAG */
    nlopt_algorithm sub_alg = wrap ? alg : NLOPT_LN_COBYLA;
    if (!wrap) {
      nlopt_algorithm la;
      if (local_name && local_name[0] && algorithm_lookup(local_name, &la) && la != alg && !needs_local(la))
        sub_alg = la;
      if (!is_auglag(alg) && sub_alg == NLOPT_LN_COBYLA) sub_alg = NLOPT_LN_BOBYQA; /* MLSL: bounds only */
    }
    sub = nlopt_create(sub_alg, n);
    if (!sub) {
      nlopt_destroy(opt);
      return NULL;
    }
    nlopt_set_xtol_rel(sub, 1e-6);
    nlopt_set_ftol_rel(sub, 1e-9);
    /* each subproblem gets a bounded share, so that AUGLAG and MLSL iterate */
    nlopt_set_maxeval(sub, maxeval_int(stage_budget / 5 > 50 ? stage_budget / 5 : 50));
    if (needs_local(sub_alg)) { /* e.g. MLSL inside AUGLAG needs its own local optimiser */
      nlopt_opt subsub = nlopt_create(NLOPT_LN_BOBYQA, n);
      nlopt_set_local_optimizer(sub, subsub);
      nlopt_destroy(subsub);
    }
    nlopt_set_local_optimizer(opt, sub);
    snprintf(descr, descr_size, wrap ? "%s in AUGLAG" : "%s with %s", nlopt_algorithm_to_string(alg),
             nlopt_algorithm_to_string(sub_alg));
    nlopt_destroy(sub);
  } else {
    snprintf(descr, descr_size, "%s", nlopt_algorithm_to_string(alg));
  }
  if (c->n_ineq > 0) {
    double *tol = malloc(c->n_ineq * sizeof *tol);
    for (size_t i = 0; tol && i < c->n_ineq; i++) tol[i] = 1e-9;
    nlopt_add_inequality_mconstraint(opt, (unsigned)c->n_ineq, inequality_cb, c, tol);
    free(tol);
  }
  if (c->n_eq > 0) {
    double *tol = malloc(c->n_eq * sizeof *tol);
    for (size_t i = 0; tol && i < c->n_eq; i++) tol[i] = 1e-9;
    nlopt_add_equality_mconstraint(opt, (unsigned)c->n_eq, equality_cb, c, tol);
    free(tol);
  }
  return opt;
}

static eqtune_status run_stage(run_ctx *c, const char *role, const char *name, const char *local_name,
                               double *x, long stage_budget, double time_s, char *descr,
                               size_t descr_size) {
  nlopt_algorithm alg;
  eqtune_status st = check_algorithm(role, name, &alg, c->err);
  if (st != EQTUNE_OK) return st;
  nlopt_opt opt = make_opt(c, alg, local_name, descr, descr_size, stage_budget);
  if (!opt) return eqtune_error_set(c->err, EQTUNE_ENOMEM, "optimizer: cannot create %s", name);
  double *lb = malloc(c->n * sizeof *lb), *ub = malloc(c->n * sizeof *ub);
  if (!lb || !ub) {
    free(lb);
    free(ub);
    nlopt_destroy(opt);
    return eqtune_error_set(c->err, EQTUNE_ENOMEM, "optimizer: out of memory");
  }
  for (size_t i = 0; i < c->n; i++) {
    lb[i] = eqtune_design_variable(c->design, i)->min;
    ub[i] = eqtune_design_variable(c->design, i)->max;
  }
  nlopt_set_lower_bounds(opt, lb);
  nlopt_set_upper_bounds(opt, ub);
  nlopt_set_min_objective(opt, objective_cb, c);
  nlopt_set_maxeval(opt, maxeval_int(stage_budget));
  if (time_s > 0) nlopt_set_maxtime(opt, time_s);
  if (role[0] == 'l') {
    nlopt_set_xtol_rel(opt, 1e-7);
    nlopt_set_ftol_rel(opt, 1e-10);
  }
  /* saturating: stage_budget may be near LONG_MAX */
  c->budget = stage_budget > LONG_MAX - (long)c->evaluations ? LONG_MAX : (long)c->evaluations + stage_budget;
  c->running = opt;
  nlopt_srand(c->set->seed); /* per thread, carried over between runs: reseed every stage */
  double f = 0.0;
  const size_t before = c->evaluations;
  nlopt_result r = nlopt_optimize(opt, x, &f);
  c->running = NULL;
  const size_t used = c->evaluations - before;
  char tail[64];
  snprintf(tail, sizeof tail, ", %zu evaluations", used);
  strncat(descr, tail, descr_size - strlen(descr) - 1);
  free(lb);
  free(ub);
  nlopt_destroy(opt);
  if (c->status != EQTUNE_OK) return c->status;
  if (r < 0 && r != NLOPT_FORCED_STOP && r != NLOPT_ROUNDOFF_LIMITED)
    return eqtune_error_set(c->err, EQTUNE_EINVAL, "optimize.algorithm.%s: NLopt refused %s (%s)",
                            role, name, nlopt_result_to_string(r));
  c->stop = 0; /* a budget stop ends this stage only */
  return EQTUNE_OK;
}

/* ---- alternatives -------------------------------------------------------------------------- */

static int distinct(const eqtune_design *d, const double *a, const double *b) {
  /* more than 5 % of some variable's range apart */
  for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
    const eqtune_variable_spec *v = eqtune_design_variable(d, i);
    if (fabs(a[i] - b[i]) > 0.05 * (v->max - v->min)) return 1;
  }
  return 0;
}

static eqtune_status copy_point(const record *r, size_t n, eqtune_design_point *p) {
  p->x = malloc((n ? n : 1) * sizeof *p->x);
  if (!p->x) return EQTUNE_ENOMEM;
  if (n) memcpy(p->x, r->x, n * sizeof *p->x);
  p->value = r->value;
  p->result = r->result;
  p->feasible = r->feasible;
  return EQTUNE_OK;
}

eqtune_status eqtune_optimize(const eqtune_design *d, const eqtune_analysis *an,
                              const eqtune_optimizer_settings *set, eqtune_optimizer_outcome *out,
                              eqtune_error *err) {
  memset(out, 0, sizeof *out);
  if (!d || !an || !set) return eqtune_error_set(err, EQTUNE_EINVAL, "optimizer: NULL argument");
  if (set->max_evaluations <= 0)
    return eqtune_error_set(err, EQTUNE_EINVAL, "optimize.algorithm.max_evaluations: found %ld, expected > 0",
                            set->max_evaluations);
  if (!set->global_algorithm[0] && !set->local_algorithm[0])
    return eqtune_error_set(err, EQTUNE_EINVAL, "optimize.algorithm: neither a global nor a local algorithm");
  if (strcmp(set->global_algorithm, "auto") == 0) {
    const char *l = set->local_algorithm;
    if (l[0] && strcmp(l, "auto") != 0 && strcmp(l, "LN_COBYLA") != 0 && strcmp(l, "LN_BOBYQA") != 0)
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "optimize.algorithm.local: found \"%s\", expected \"auto\", LN_COBYLA "
                              "or LN_BOBYQA with global = \"auto\"", l);
    return es_optimize_auto(d, an, set, out, err);
  }
  /* local = "auto" beside a named global algorithm: the polish is COBYLA */
  eqtune_optimizer_settings named = *set;
  if (strcmp(named.local_algorithm, "auto") == 0)
    snprintf(named.local_algorithm, sizeof named.local_algorithm, "LN_COBYLA");
  set = &named;
  nlopt_algorithm tmp;
  eqtune_status st;
  if (set->global_algorithm[0] && (st = check_algorithm("global", set->global_algorithm, &tmp, err)) != EQTUNE_OK) return st;
  if (set->local_algorithm[0] && (st = check_algorithm("local", set->local_algorithm, &tmp, err)) != EQTUNE_OK) return st;

  const eqtune_vehicle *base = eqtune_design_base(d);
  run_ctx c;
  memset(&c, 0, sizeof c);
  c.design = d;
  c.analysis = an;
  c.set = set;
  c.err = err;
  c.status = EQTUNE_OK;
  c.n = eqtune_design_dimension(d);
  c.cons = set->constraints;
  eqtune_constraints_prepare(&c.cons, d);
  c.n_cons = eqtune_constraint_count(&c.cons, base->equipment_count);
  c.best_index = -1;
  c.last = -1;
  c.equipment = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *c.equipment);
  c.cvals = malloc((c.n_cons ? c.n_cons : 1) * sizeof *c.cvals);
  double *x = malloc((c.n ? c.n : 1) * sizeof *x);
  if (!c.equipment || !c.cvals || !x) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  /* how many of each kind NLopt is told about */
  eqtune_design_apply(d, (eqtune_design_start(d, x), x), &c.vehicle, c.equipment);
  eqtune_constraints_eval(&c.cons, &c.vehicle, c.cvals);
  /* Layout constraints depend on positions and masses only: when no variable moves or weighs a
   * unit they are constants, checked for feasibility but not handed to NLopt (which would
   * otherwise wrap every bound-only algorithm in AUGLAG for nothing). */
  c.layout_varies = 0;
  for (size_t i = 0; i < c.n; i++) {
    const eqtune_param p = eqtune_design_param(d, i);
    if (p == EQTUNE_PARAM_POSITION || p == EQTUNE_PARAM_MASS) c.layout_varies = 1;
  }
  /* the service limits depend on frequencies and damping too: always handed on */
  if (eqtune_constraints_have_service_limits(&set->constraints)) c.layout_varies = 1;
  for (size_t k = 0; k < c.n_cons && c.layout_varies; k++) {
    if (c.cvals[k].equality) c.n_eq++;
    else c.n_ineq++;
  }
  if (!isnan(set->peak2_max)) c.n_ineq++;

  /* the start design, evaluated: the "before" of every report */
  c.budget = 1;
  if (!evaluate(&c, x)) { st = c.status != EQTUNE_OK ? c.status : EQTUNE_EINTERRUPTED; goto done; }
  if ((st = copy_point(&c.archive[0], c.n, &out->start)) != EQTUNE_OK) goto done;

  {
    const long total = set->max_evaluations - 1;
    const int both = set->global_algorithm[0] && set->local_algorithm[0];
    /* 4/5 without forming 4 * total, which overflows near LONG_MAX */
    const long global_budget = set->global_algorithm[0] ? (both ? total - total / 5 : total) : 0;
    char descr[2][128] = {"", ""};
    if (c.n == 0) goto finish;
    if (global_budget > 0) {
      st = run_stage(&c, "global", set->global_algorithm, set->local_algorithm, x, global_budget,
                     set->max_time_s > 0 ? (both ? 0.8 : 1.0) * set->max_time_s : 0.0, descr[0],
                     sizeof descr[0]);
      if (st != EQTUNE_OK) goto done;
    }
    if (set->local_algorithm[0] && !c.interrupted) {
      /* polish from the best design so far */
      memcpy(x, c.archive[c.best_index].x, c.n * sizeof *x);
      const long left = set->max_evaluations - (long)c.evaluations;
      if (left > 0) {
        st = run_stage(&c, "local", set->local_algorithm, NULL, x, left,
                       set->max_time_s > 0 ? 0.2 * set->max_time_s : 0.0, descr[1], sizeof descr[1]);
        if (st != EQTUNE_OK) goto done;
      }
    }
    snprintf(out->stages, sizeof out->stages, "%s%s%s", descr[0], descr[0][0] && descr[1][0] ? "; " : "", descr[1]);
  }
finish:
  out->dimension = c.n;
  out->evaluations = c.evaluations;
  out->interrupted = c.interrupted;
  if ((st = copy_point(&c.archive[c.best_index], c.n, &out->best)) != EQTUNE_OK) goto done;
  /* the constraints again, at the reported design */
  out->constraint_count = c.n_cons;
  out->constraints = malloc((c.n_cons ? c.n_cons : 1) * sizeof *out->constraints);
  if (!out->constraints) { st = EQTUNE_ENOMEM; goto done; }
  eqtune_design_apply(d, out->best.x, &c.vehicle, c.equipment);
  eqtune_constraints_eval(&c.cons, &c.vehicle, out->constraints);
  out->best.feasible = eqtune_constraints_satisfied(c.n_cons, out->constraints) && out->best.feasible;
  /* alternatives: the best feasible evaluations, pairwise distinct and distinct from the best */
  if (set->alternatives > 0 && c.archive_count > 1) {
    size_t *idx = malloc(c.archive_count * sizeof *idx);
    out->alternatives = calloc(set->alternatives, sizeof *out->alternatives);
    if (!idx || !out->alternatives) { free(idx); st = EQTUNE_ENOMEM; goto done; }
    size_t m = 0;
    for (size_t i = 0; i < c.archive_count; i++)
      if (c.archive[i].feasible && (long)i != c.best_index) idx[m++] = i;
    /* selection by value (insertion sort of indices; archives are a few thousand) */
    for (size_t i = 1; i < m; i++) {
      size_t k = idx[i], j = i;
      while (j > 0 && c.archive[idx[j - 1]].value > c.archive[k].value) { idx[j] = idx[j - 1]; j--; }
      idx[j] = k;
    }
    for (size_t i = 0; i < m && out->alternative_count < set->alternatives; i++) {
      const record *r = &c.archive[idx[i]];
      int ok = distinct(d, r->x, out->best.x);
      for (size_t a = 0; ok && a < out->alternative_count; a++) ok = distinct(d, r->x, out->alternatives[a].x);
      if (ok) {
        if ((st = copy_point(r, c.n, &out->alternatives[out->alternative_count])) != EQTUNE_OK) { free(idx); goto done; }
        out->alternative_count++;
      }
    }
    free(idx);
  }
  st = EQTUNE_OK;
done:
  if (st == EQTUNE_ENOMEM) eqtune_error_set(err, st, "optimizer: out of memory");
  if (st != EQTUNE_OK) eqtune_optimizer_outcome_free(out);
  if (c.archive) {
    /* x blocks: one per growth, starting at capacities 0, 256, 512, ... */
    for (size_t cap = 0, next = 256; cap < c.archive_cap; cap = next, next *= 2) free(c.archive[cap].x);
  }
  free(c.archive);
  free(c.equipment);
  free(c.cvals);
  free(x);
  return st;
}

void eqtune_optimizer_outcome_free(eqtune_optimizer_outcome *o) {
  if (!o) return;
  free(o->best.x);
  free(o->start.x);
  for (size_t i = 0; i < o->alternative_count; i++) free(o->alternatives[i].x);
  free(o->alternatives);
  for (size_t i = 0; i < o->local_optimum_count; i++) free(o->local_optima[i].x);
  free(o->local_optima);
  free(o->local_optimum_distance);
  free(o->constraints);
  memset(o, 0, sizeof *o);
}
