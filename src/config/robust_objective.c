/* optimize.robust (interface spec §5): the searches, sweeps and what-ifs of a problem take the
 * robust value of its objective (the statistic over the scatter samples per operating case,
 * then the worst case or the weighted mean) instead of the nominal one. Read after every other
 * section: it needs the cases, the scatter, the objective and the comfort settings. */
#include <string.h>

#include "config/config_internal.h"

static int needs_comfort(const char *name) {
  eqtune_objective_kind kind;
  if (!eqtune_objective_kind_from_name(name, &kind)) return 0;
  return (eqtune_objective_kind_needs(kind) & EQTUNE_NEEDS_COMFORT) != 0;
}

int eqt_cfg_read_robust_objective(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                                     eqtune_problem *p) {
  (void)rd;
  eqtune_cfg_section opt;
  int present = 0, robust = 0;
  if (!eqt_cfg_sec_open(&opt, top, "optimize", 0, "a group")) return 0;
  if (!opt.group || !eqt_cfg_get_bool(&opt, "robust", &present, &robust)) return opt.group == NULL;
  if (!present || !robust) return 1;
  if (!p->has_cases && !p->has_scatter)
    return eqt_cfg_sec_fail(&opt, "robust", "true", "false, or a problem with operating cases "
                               "(cases = ( { name = \"tare\"; }, ... );) or a scatter section: the "
                               "robust value is over them");
  /* a service limit must hold in every case (spec §5): the constraint spec of the searches
   * takes the cases (optimize_section.c) */
  const eqtune_optimize_spec *o = &p->optimize;
  eqtune_objective_spec *k = &p->robust_kinds;
  memset(k, 0, sizeof *k);
  if (!eqtune_objective_kind_from_name(o->objective, &k->kind)) k->kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX;
  k->weights[0] = o->weights[0];
  k->weights[1] = o->weights[1];
  /* the comfort pass per sample only when a searched kind needs it (forty times the cost) */
  if (p->has_track && (needs_comfort(o->objective) || needs_comfort(o->pareto_objectives[0]) ||
                       needs_comfort(o->pareto_objectives[1]))) {
    k->track = &p->track;
    k->comfort = &p->comfort;
  }
  eqtune_robust_spec *s = &p->robust_objective.spec;
  s->case_count = p->case_count;
  s->cases = p->cases;
  s->cases_mean = p->cases_mean;
  s->scatter = p->has_scatter ? &p->scatter : NULL;
  s->statistic = p->statistic;
  s->analysis = &p->analysis;
  s->objective = k;
  s->threads = 1; /* a search runs its evaluations on its own threads */
  p->robust_objective.base = &p->vehicle;
  p->robust = 1;
  return 1;
}
