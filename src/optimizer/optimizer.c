/* The search: NLopt's global and local algorithms under the layout constraints, each run as a
 * job of the search engine (search_internal.h, ES_JOB_NLOPT).
 *
 * Every evaluation goes through the engine's callbacks, which apply the design to the base
 * vehicle, evaluate the objective (objective.h) and the constraints (constraints.c) and archive
 * it; the best feasible design is taken from the archive, never from the point NLopt returns:
 * COBYLA has been reported to return success with violated constraints, AUGLAG and the global
 * algorithms evaluate infeasible points, and maxeval is not a strict cap. The outcome, with the
 * constraints evaluated again at the reported design, is assembled by outcome.c.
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
#include <stdint.h>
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

/* ---- a named algorithm as a job of the engine ------------------------------------------------ */

/* One stage: the global algorithm (with its subsidiary) or the local polish. */
typedef struct {
  const es_problem *pb;
  const char *role, *name, *local_name; /* local_name: the subsidiary of MLSL/AUGLAG, or NULL */
  nlopt_algorithm alg;
  long budget;   /* evaluations */
  double time_s; /* NLopt's maxtime, 0 = none */
  char descr[128];
} named_stage;

/* The NLopt object for a stage (es_job.make), wrapping the algorithm in AUGLAG when it cannot
 * take the constraints; the engine adds the bounds, the objective and the constraints. */
static nlopt_opt make_stage(void *user, eqtune_error *err) {
  named_stage *ns = user;
  const es_problem *pb = ns->pb;
  const unsigned n = (unsigned)pb->n;
  const nlopt_algorithm alg = ns->alg;
  const int has_cons = pb->n_ineq > 0 || pb->n_eq > 0;
  const int wrap = has_cons && !is_auglag(alg) &&
                   (!takes_inequalities(alg) || (pb->n_eq > 0 && !takes_equalities(alg)));
  nlopt_opt opt = nlopt_create(wrap ? NLOPT_AUGLAG : alg, n);
  if (!opt) goto fail;
  if (wrap || needs_local(alg)) {
    /* the subsidiary: the algorithm itself under AUGLAG, or a local polish for MLSL/AUGLAG */
    nlopt_algorithm sub_alg = wrap ? alg : NLOPT_LN_COBYLA;
    if (!wrap) {
      nlopt_algorithm la;
      const char *ln = ns->local_name;
      if (ln && ln[0] && algorithm_lookup(ln, &la) && la != alg && !needs_local(la)) sub_alg = la;
      if (!is_auglag(alg) && sub_alg == NLOPT_LN_COBYLA) sub_alg = NLOPT_LN_BOBYQA; /* MLSL: bounds only */
    }
    nlopt_opt sub = nlopt_create(sub_alg, n);
    if (!sub) {
      nlopt_destroy(opt);
      goto fail;
    }
    nlopt_set_xtol_rel(sub, 1e-6);
    nlopt_set_ftol_rel(sub, 1e-9);
    /* each subproblem gets a bounded share, so that AUGLAG and MLSL iterate */
    nlopt_set_maxeval(sub, maxeval_int(ns->budget / 5 > 50 ? ns->budget / 5 : 50));
    if (needs_local(sub_alg)) { /* e.g. MLSL inside AUGLAG needs its own local optimiser */
      nlopt_opt subsub = nlopt_create(NLOPT_LN_BOBYQA, n);
      nlopt_set_local_optimizer(sub, subsub);
      nlopt_destroy(subsub);
    }
    nlopt_set_local_optimizer(opt, sub);
    snprintf(ns->descr, sizeof ns->descr, wrap ? "%s in AUGLAG" : "%s with %s", nlopt_algorithm_to_string(alg),
             nlopt_algorithm_to_string(sub_alg));
    nlopt_destroy(sub);
  } else {
    snprintf(ns->descr, sizeof ns->descr, "%s", nlopt_algorithm_to_string(alg));
  }
  nlopt_set_maxeval(opt, maxeval_int(ns->budget));
  if (ns->time_s > 0) nlopt_set_maxtime(opt, ns->time_s);
  if (ns->role[0] == 'l') {
    nlopt_set_xtol_rel(opt, 1e-7);
    nlopt_set_ftol_rel(opt, 1e-10);
  }
  return opt;
fail:
  eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: cannot create %s", ns->name);
  return NULL;
}

/* Run one stage from x0 as an engine job; its description gets the evaluations it spent. */
static eqtune_status run_stage(es_main *m, const es_scalar *s, const es_best_tracker *t, named_stage *ns,
                               const double *x0, eqtune_error *err) {
  eqtune_status st = check_algorithm(ns->role, ns->name, &ns->alg, err);
  if (st != EQTUNE_OK) return st;
  es_job j = {.kind = ES_JOB_NLOPT, .scal = *s, .x0 = x0, .budget = es_clamp_budget(ns->budget),
              .make = make_stage, .user = ns, .live = t};
  st = es_run_jobs(m, &j, 1, err);
  char tail[64];
  snprintf(tail, sizeof tail, ", %zu evaluations", j.used);
  strncat(ns->descr, tail, sizeof ns->descr - strlen(ns->descr) - 1);
  if (st != EQTUNE_OK) return st;
  const nlopt_result r = (nlopt_result)j.nlopt_result;
  if (r < 0 && r != NLOPT_FORCED_STOP && r != NLOPT_ROUNDOFF_LIMITED)
    return eqtune_error_set(err, EQTUNE_EINVAL, "optimize.algorithm.%s: NLopt refused %s (%s)", ns->role, ns->name,
                            nlopt_result_to_string(r));
  return EQTUNE_OK;
}

/* The global stage on 4/5 of the budget after the start (all of it without a local algorithm),
 * then the local polish from the best design on what is left. */
static eqtune_status run_stages(es_main *m, const es_scalar *s, const es_best_tracker *t,
                                const eqtune_optimizer_settings *set, double *x, eqtune_optimizer_outcome *out,
                                eqtune_error *err) {
  const long total = set->max_evaluations - 1;
  const int both = set->global_algorithm[0] && set->local_algorithm[0];
  /* 4/5 without forming 4 * total, which overflows near LONG_MAX */
  const long global_budget = set->global_algorithm[0] ? (both ? total - total / 5 : total) : 0;
  named_stage g = {.pb = m->pb, .role = "global", .name = set->global_algorithm, .local_name = set->local_algorithm,
                   .budget = global_budget, .time_s = set->max_time_s > 0 ? (both ? 0.8 : 1.0) * set->max_time_s : 0.0};
  named_stage l = {.pb = m->pb, .role = "local", .name = set->local_algorithm,
                   .time_s = set->max_time_s > 0 ? 0.2 * set->max_time_s : 0.0};
  eqtune_status st;
  if (global_budget > 0 && (st = run_stage(m, s, t, &g, x, err)) != EQTUNE_OK) return st;
  if (set->local_algorithm[0] && !m->interrupted) {
    memcpy(x, es_x(&m->arch, t->best), m->pb->n * sizeof *x);
    l.budget = set->max_evaluations - (long)m->evaluations;
    if (l.budget > 0 && (st = run_stage(m, s, t, &l, x, err)) != EQTUNE_OK) return st;
  }
  snprintf(out->stages, sizeof out->stages, "%s%s%s", g.descr, g.descr[0] && l.descr[0] ? "; " : "", l.descr);
  return EQTUNE_OK;
}

/* A named global and/or local algorithm: the start evaluated, the stages, the outcome. */
static eqtune_status optimize_named(const eqtune_design *d, const eqtune_analysis *an,
                                    const eqtune_optimizer_settings *set, eqtune_optimizer_outcome *out,
                                    eqtune_error *err) {
  es_problem pb;
  es_main m;
  es_scalar s;
  es_best_tracker t;
  /* one evaluation for the objective and the constraints: a comfort kind's pass, or a stroke
   * limit's, gives the stroke to both; the time limit is NLopt's, per stage */
  eqtune_status st = es_single_init(&pb, &m, &s, &t, d, an, set, ES_SINGLE_STROKE_PASS | ES_SINGLE_LIVE, err);
  if (st != EQTUNE_OK) return st;
  double *x = malloc((pb.n ? pb.n : 1) * sizeof *x);
  if (!x) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  /* the start design, evaluated: the "before" of every report */
  eqtune_design_start(d, x);
  es_job j0 = {.kind = ES_JOB_EVAL, .scal = s, .x0 = x, .budget = 1, .live = &t};
  if ((st = es_run_jobs(&m, &j0, 1, err)) != EQTUNE_OK) goto done;
  if (j0.best == SIZE_MAX) {
    st = eqtune_error_set(err, EQTUNE_EINTERRUPTED, "optimizer: interrupted before the first evaluation");
    goto done;
  }
  if (pb.n > 0 && (st = run_stages(&m, &s, &t, set, x, out, err)) != EQTUNE_OK) goto done;
  const es_outcome_spec spec = {.start = j0.best, .best = t.best, .recheck = pb.constraints,
                                .alternatives = set->alternatives};
  st = es_outcome_fill(&m, &s, &spec, out, err);
done:
  if (st != EQTUNE_OK) eqtune_optimizer_outcome_free(out);
  free(x);
  es_main_free(&m);
  es_problem_free(&pb);
  return st;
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
  nlopt_algorithm tmp;
  eqtune_status st;
  if (named.global_algorithm[0] && (st = check_algorithm("global", named.global_algorithm, &tmp, err)) != EQTUNE_OK)
    return st;
  if (named.local_algorithm[0] && (st = check_algorithm("local", named.local_algorithm, &tmp, err)) != EQTUNE_OK)
    return st;
  return optimize_named(d, an, &named, out, err);
}
