/* The outcome of a search (eqtune_optimizer_outcome), assembled from the engine's archive in one
 * place for every strategy (the named NLopt algorithms, `global = "auto"` and its one-variable
 * search): the start and the best design, the constraints evaluated again at the best, the
 * alternatives and the local optima. */
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

eqtune_status es_point_of(const es_main *m, const es_scalar *s, size_t i, eqtune_design_point *p) {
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

/* The constraints at the reported design, evaluated again (the search's own record is of the
 * designs it asked for; the report states the design it returns). */
static eqtune_status recheck(const es_main *m, const eqtune_constraint_spec *cons, eqtune_optimizer_outcome *out) {
  const es_problem *pb = m->pb;
  out->constraint_count = pb->n_cons;
  out->constraints = malloc((pb->n_cons ? pb->n_cons : 1) * sizeof *out->constraints);
  eqtune_equipment *eq = malloc((pb->units ? pb->units : 1) * sizeof *eq);
  if (!out->constraints || !eq) {
    free(eq);
    return EQTUNE_ENOMEM;
  }
  eqtune_vehicle v;
  eqtune_design_apply(pb->design, out->best.x, &v, eq);
  eqtune_constraints_eval(cons, &v, out->constraints);
  free(eq);
  out->best.feasible = out->best.feasible && eqtune_constraints_satisfied(pb->n_cons, out->constraints);
  return EQTUNE_OK;
}

/* The alternatives: the best feasible evaluations by value (a stable order: the earlier of equal
 * values first), each distinct (es_distinct) from the best design and from the ones taken. */
static eqtune_status alternatives(const es_main *m, const es_scalar *s, size_t best, size_t want,
                                  eqtune_optimizer_outcome *out) {
  if (want == 0 || m->arch.count <= 1) return EQTUNE_OK;
  size_t *idx = malloc(m->arch.count * sizeof *idx);
  double *value = malloc(m->arch.count * sizeof *value);
  out->alternatives = calloc(want, sizeof *out->alternatives);
  eqtune_status st = idx && value && out->alternatives ? EQTUNE_OK : EQTUNE_ENOMEM;
  size_t cnt = 0;
  for (size_t i = 0; st == EQTUNE_OK && i < m->arch.count; i++) {
    const es_merit mi = es_merit_of(m->pb, s, &m->arch.ev[i]);
    value[i] = mi.value;
    if (!mi.feasible || i == best) continue;
    size_t j = cnt++;
    for (; j > 0 && value[idx[j - 1]] > mi.value; j--) idx[j] = idx[j - 1];
    idx[j] = i;
  }
  for (size_t i = 0; st == EQTUNE_OK && i < cnt && out->alternative_count < want; i++) {
    const double *xr = es_x(&m->arch, idx[i]);
    int ok = es_distinct(m->pb, xr, out->best.x);
    for (size_t a = 0; ok && a < out->alternative_count; a++) ok = es_distinct(m->pb, xr, out->alternatives[a].x);
    if (ok && (st = es_point_of(m, s, idx[i], &out->alternatives[out->alternative_count])) == EQTUNE_OK)
      out->alternative_count++;
  }
  free(idx);
  free(value);
  return st;
}

eqtune_status es_outcome_fill(const es_main *m, const es_scalar *s, const es_outcome_spec *spec,
                              eqtune_optimizer_outcome *out, eqtune_error *err) {
  out->dimension = m->pb->n;
  out->evaluations = m->evaluations;
  out->interrupted = m->interrupted;
  eqtune_status st = es_point_of(m, s, spec->start, &out->start);
  if (st == EQTUNE_OK) st = es_point_of(m, s, spec->best, &out->best);
  if (st == EQTUNE_OK) st = recheck(m, spec->recheck, out);
  if (st == EQTUNE_OK) st = alternatives(m, s, spec->best, spec->alternatives, out);
  if (st == EQTUNE_OK && spec->optimum_count > 0) {
    /* the distinct local optima, best first, and their distance from the best design */
    out->local_optima = calloc(spec->optimum_count, sizeof *out->local_optima);
    out->local_optimum_distance = calloc(spec->optimum_count, sizeof *out->local_optimum_distance);
    if (!out->local_optima || !out->local_optimum_distance) st = EQTUNE_ENOMEM;
    for (size_t k = 0; st == EQTUNE_OK && k < spec->optimum_count; k++) {
      if ((st = es_point_of(m, s, spec->optima[k], &out->local_optima[k])) != EQTUNE_OK) break;
      out->local_optimum_count++;
      out->local_optimum_distance[k] = es_distance(m->pb, out->local_optima[k].x, out->best.x);
    }
  }
  if (st != EQTUNE_OK) {
    eqtune_optimizer_outcome_free(out);
    return eqtune_error_set(err, st, "optimizer: out of memory");
  }
  return EQTUNE_OK;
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
