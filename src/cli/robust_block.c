/* The "robust" block of optimize, tune, pareto, whatif (robust_block.h). */
#include "cli/robust_block.h"

#include <stdlib.h>
#include <string.h>

#include "cli/session.h"

int robust_block_of(const eqtune_problem *p, const eqtune_vehicle *v, const eqtune_objective_spec *objective,
                    const eqtune_objective_spec *second, robust_block *b) {
  memset(b, 0, sizeof *b);
  if (!p->robust) return 0;
  eqtune_error err;
  const eqtune_objective_spec *specs[2] = {objective, second};
  eqtune_status st = EQTUNE_OK;
  b->problem = p;
  b->kind_count = second ? 2 : 1;
  for (size_t k = 0; k < b->kind_count && st == EQTUNE_OK; k++) {
    eqtune_objective_spec nominal = *specs[k];
    nominal.robust = NULL; /* the design's own value, without cases and scatter */
    b->kinds[k] = nominal.kind;
    st = eqtune_objective_evaluate(v, &p->analysis, &nominal, &b->nominal[k], NULL, &err);
  }
  if (st == EQTUNE_OK) st = eqtune_robust_evaluate_design(&p->robust_objective, v, &b->result, &err);
  if (st != EQTUNE_OK) {
    error_msg("%s: the robust value of the design: %s", p->path, err.msg);
    return EXIT_FAILURE_OTHER;
  }
  for (size_t k = 0; k < b->kind_count; k++)
    b->value[k] = eqtune_robust_over_cases(&p->robust_objective.spec, b->result, b->kinds[k]);
  b->present = 1;
  return 0;
}

void robust_block_free(robust_block *b) {
  eqtune_robust_result_destroy(b->result);
  memset(b, 0, sizeof *b);
}

/* One number, or with two kinds the pair. */
static void json_values(json_writer *w, const robust_block *b, const double *v, size_t stride) {
  if (b->kind_count == 1) json_number(w, v[0]);
  else json_numbers(w, 2, (double[]){v[0], v[stride]}, 1);
}

void robust_block_write_json(json_writer *w, const robust_block *b) {
  if (!b->present) return;
  const eqtune_problem *p = b->problem;
  json_key(w, "robust");
  json_begin_object(w);
  json_key_string(w, "statistic", p->statistic.name);
  json_key_integer(w, "samples", (long long)b->result->samples);
  json_key(w, "cases");
  json_begin_array(w);
  for (size_t c = 0; c < b->result->case_count; c++) {
    const double *robust = b->result->cases[c].robust;
    const double v[2] = {robust[b->kinds[0]], robust[b->kinds[b->kind_count - 1]]};
    json_begin_object(w);
    json_key_string(w, "name", p->cases[c].name);
    json_key(w, "value");
    json_values(w, b, v, 1);
    json_end_object(w);
  }
  json_end_array(w);
  json_key(w, "value");
  json_values(w, b, b->value, 1);
  json_key(w, "nominal");
  json_values(w, b, b->nominal, 1);
  json_end_object(w);
}

void robust_block_write_line(FILE *m, const robust_block *b, const char *label) {
  if (!b->present) return;
  const eqtune_problem *p = b->problem;
  const eqtune_robust_result *r = b->result;
  for (size_t k = 0; k < b->kind_count; k++) {
    const eqtune_objective_kind kind = b->kinds[k];
    fprintf(m, "robust %s%s%s: nominal %.6e, robust %.6e (", eqtune_objective_kind_name(kind),
            label ? " " : "", label ? label : "", b->nominal[k], b->value[k]);
    if (r->samples) fprintf(m, "%s over %zu samples", p->statistic.name, r->samples);
    else fputs("no scatter", m);
    for (size_t c = 0; c < r->case_count; c++)
      fprintf(m, "%s%s %.6e", c == 0 ? "; " : ", ", p->cases[c].name, r->cases[c].robust[kind]);
    fprintf(m, "; %s)\n", r->case_count == 1 ? "one case" : p->cases_mean ? "weighted mean" : "worst case");
  }
}

/* The design x of d as a vehicle, then the block. */
int robust_block_at(const eqtune_problem *p, const eqtune_design *d, const double *x,
                      const eqtune_objective_spec *objective, const eqtune_objective_spec *second,
                      robust_block *b) {
  memset(b, 0, sizeof *b);
  if (!p->robust) return 0;
  const eqtune_vehicle *base = eqtune_design_base(d);
  eqtune_equipment *eq = malloc((base->equipment_count ? base->equipment_count : 1) * sizeof *eq);
  if (!eq) {
    error_msg("%s: out of memory", p->path);
    return EXIT_FAILURE_OTHER;
  }
  eqtune_vehicle v;
  eqtune_design_apply(d, x, &v, eq);
  const int rc = robust_block_of(p, &v, objective, second, b);
  free(eq);
  return rc;
}

double robust_block_work(const eqtune_problem *p, double evaluations) {
  if (!p || !p->robust) return evaluations;
  const double samples = p->has_scatter ? (double)p->scatter.samples : 0.0;
  return evaluations * (samples + 1.0) * (double)p->case_count;
}

const char *robust_block_work_keys(const eqtune_problem *p, const char *keys) {
  if (!p || !p->robust) return keys;
  return "optimize.robust (the evaluations times cases and scatter.samples + 1)";
}
