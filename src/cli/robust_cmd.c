/* eqtune robust (interface spec §5): the design as given under the problem's operating cases
 * and scatter — per case the nominal and robust value of every objective kind, quantiles,
 * the sensitivity ranking and every sample with its factors. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cli/record.h"
#include "cli/session.h"
#include "eqtune/robust.h"
#include "eqtune/sweep.h"
#include "objective/objective_internal.h"

static const command_info ROBUST_INFO = {
    "robust", "[--threads N] [options]",
    "The design as given (after --set) under the problem's operating cases (cases) and\n"
    "production scatter (scatter): per case every objective kind's nominal value and its\n"
    "statistic over the Latin hypercube samples (scatter.statistic), the quantiles, the\n"
    "parameters ranked by Spearman's rank correlation with the optimised kind, and every\n"
    "sample with its factors and values. The value is the optimised kind's worst case\n"
    "(optimize.cases = \"max\") or weighted mean (\"mean\"). Each sample is reproducible:\n"
    "eqtune peaks PROBLEM.cfg --set with its case's \"set\" and its \"values\" gives its\n"
    "envelope_max, peak1 and peak2.",
    "  --threads N            evaluate the samples on N threads (default 1; 0 = every\n"
    "                         processor); the output is the same for any N\n",
    0, 0, 0, 0, 0, 0};

/* The kinds reported: the envelope kinds, the optimised one, the comfort ones when computed. */
static int reported(eqtune_objective_kind k, eqtune_objective_kind optimised, int comfort) {
  const eqtune_objective_kind_info *info = eqtune_objective_kind_info_of(k);
  if (k == optimised) return 1;
  if (info->needs & EQTUNE_NEEDS_COMFORT) return comfort;
  return k != EQTUNE_OBJECTIVE_WEIGHTED;
}

typedef struct {
  double min, p05, p50, p95, max, mean, std;
} summary;

static summary summarise(const double *values, size_t n, size_t stride, double *col, double *scratch) {
  summary s;
  for (size_t i = 0; i < n; i++) col[i] = values[i * stride];
  s.mean = eqtune_sample_mean(col, n);
  s.std = eqtune_sample_std(col, n, scratch);
  memcpy(scratch, col, n * sizeof *col);
  /* sorted copy for the quantiles */
  for (size_t i = 1; i < n; i++) {
    const double x = scratch[i];
    size_t j = i;
    while (j > 0 && scratch[j - 1] > x) {
      scratch[j] = scratch[j - 1];
      j--;
    }
    scratch[j] = x;
  }
  s.min = scratch[0];
  s.max = scratch[n - 1];
  s.p05 = eqtune_quantile_sorted(scratch, n, 0.05);
  s.p50 = eqtune_quantile_sorted(scratch, n, 0.5);
  s.p95 = eqtune_quantile_sorted(scratch, n, 0.95);
  return s;
}

typedef struct {
  size_t param;
  double r;
} ranked;

static int cmp_ranked(const void *a, const void *b) {
  const ranked *x = a, *y = b;
  const double ax = isnan(x->r) ? -1.0 : fabs(x->r), ay = isnan(y->r) ? -1.0 : fabs(y->r);
  if (ax != ay) return ax < ay ? 1 : -1;
  return (x->param > y->param) - (x->param < y->param); /* ties: the file's order */
}

int cmd_robust(int argc, char **argv) {
  session s;
  int rc = session_begin_ext(&s, argc, argv, &ROBUST_INFO, ALLOW_THREADS);
  if (rc >= 0) {
    session_end(&s);
    return rc;
  }
  const eqtune_problem *p = s.problem;
  output o = {0};
  eqtune_error err;
  eqtune_robust_result *r = NULL;
  ranked *rank = NULL;
  double *buf = NULL, *vals = NULL;
  size_t *index = NULL;
  eqtune_equipment *eq = NULL;

  eqtune_objective_spec objective = {EQTUNE_OBJECTIVE_ENVELOPE_MAX, {1.0, 1.0}, NULL, NULL, 0};
  if (p->optimize.present) {
    eqtune_objective_kind_from_name(p->optimize.objective, &objective.kind);
    objective.weights[0] = p->optimize.weights[0];
    objective.weights[1] = p->optimize.weights[1];
  }
  /* the comfort kinds too when the problem can compute them (a track and a speed) */
  if (p->has_track && (p->comfort.speed_count > 0 || !p->vehicle.excitation.coherent)) {
    objective.track = &p->track;
    objective.comfort = &p->comfort;
  }
  const eqtune_scatter_spec *scatter = p->has_scatter ? &p->scatter : NULL;
  const size_t n = scatter ? scatter->samples : 0, np = scatter ? scatter->param_count : 0;
  const char *keys = "scatter.samples and cases (each sample and the nominal, once per case)";
  if ((rc = check_work(&s, objective.track ? &objective : NULL, (double)((n + 1) * p->case_count), keys)) != 0)
    goto done;
  const eqtune_robust_spec spec = {p->case_count, p->cases, p->cases_mean, scatter, p->statistic,
                                   &p->analysis, &objective, eqtune_sweep_threads((int)s.opt.threads)};
  s.progress.what = "robust evaluation";
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_robust_evaluate(&spec, NULL, NULL, &r, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  const size_t ne = p->vehicle.equipment_count;
  buf = malloc((4 * n + 4) * sizeof *buf);
  vals = malloc((n * np + 1) * sizeof *vals);
  index = malloc((n + 1) * sizeof *index);
  rank = malloc((np + 1) * sizeof *rank);
  eq = malloc((ne + 1) * sizeof *eq);
  if (!buf || !vals || !index || !rank || !eq) {
    output_discard(&o);
    error_msg("%s: out of memory", s.opt.problem);
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  const eqtune_objective_kind opt_kind = objective.kind;
  const char *opt_name = eqtune_objective_kind_name(opt_kind);
  const int json = s.opt.format == FORMAT_JSON;
  json_writer w;
  record_table t;
  static const record_column cols[] = {
      {"case", NULL, 1, 8},       {"kind", NULL, 1, 12},     {"nominal", "%.6e", 0, 13},
      {"robust", "%.6e", 0, 13},  {"min", "%.6e", 0, 13},    {"p05", "%.6e", 0, 13},
      {"p50", "%.6e", 0, 13},     {"p95", "%.6e", 0, 13},    {"max", "%.6e", 0, 13},
      {"mean", "%.6e", 0, 13},    {"std", "%.6e", 0, 13}};
  if (json) {
    json_init(&w, &o);
    json_begin_object(&w);
    json_key_string(&w, "statistic", p->statistic.name);
    json_key_integer(&w, "samples", (long long)n);
    json_key_string(&w, "objective", opt_name);
    json_key_string(&w, "cases_mode", p->cases_mean ? "mean" : "max");
    json_key(&w, "cases");
    json_begin_array(&w);
  } else {
    if (s.opt.format == FORMAT_TABLE)
      fprintf(o.mem, "# %s: %zu case%s (%s), %s over %zu sample%s; optimised kind %s\n", p->path,
              p->case_count, p->case_count == 1 ? "" : "s", p->cases_mean ? "weighted mean" : "worst case",
              scatter ? p->statistic.name : "nominal values", n, n == 1 ? "" : "s", opt_name);
    record_begin(&t, &o, s.opt.format, 11, cols, 0);
  }
  for (size_t c = 0; c < r->case_count; c++) {
    const eqtune_robust_case_result *cr = &r->cases[c];
    const eqtune_robust_case *cs = &p->cases[c];
    /* the scattered values of each sample: exactly what the evaluation multiplied */
    for (size_t i = 0; i < n; i++) {
      eqtune_vehicle v = cs->vehicle;
      if (ne) memcpy(eq, cs->vehicle.equipment, ne * sizeof *eq);
      v.equipment = eq;
      eqtune_scatter_apply(scatter, &r->factors[i * r->draw_count], &v, eq);
      for (size_t k = 0; k < np; k++)
        vals[i * np + k] = *eqtune_vehicle_field_of(&v, eq, scatter->params[k].field, scatter->params[k].unit);
    }
    /* sensitivity: each parameter's factor against the optimised kind */
    for (size_t k = 0; k < np; k++) {
      double *f = buf + 2 * n + 2, *y = f + n;
      for (size_t i = 0; i < n; i++) {
        f[i] = r->factors[i * r->draw_count + scatter->params[k].draw];
        y[i] = cr->values[i * EQTUNE_OBJECTIVE_COUNT + opt_kind];
      }
      /* eqtune_spearman uses 2n of scratch (the ranks); f and y lie beyond it */
      rank[k].param = k;
      rank[k].r = eqtune_spearman(f, y, n, buf, index);
    }
    qsort(rank, np, sizeof *rank, cmp_ranked);
    if (json) {
      json_begin_object(&w);
      json_key_string(&w, "name", cs->name);
      json_key_number(&w, "weight", cs->weight);
      json_key(&w, "set");
      json_begin_array(&w);
      for (size_t k = 0; k < p->case_sets[c].count; k++) json_string(&w, p->case_sets[c].entries[k]);
      json_end_array(&w);
      json_key(&w, "nominal");
      json_begin_object(&w);
      for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
        if (reported((eqtune_objective_kind)k, opt_kind, r->has_comfort))
          json_key_number(&w, eqtune_objective_kind_name((eqtune_objective_kind)k), cr->nominal[k]);
      json_end_object(&w);
      json_key(&w, "robust");
      json_begin_object(&w);
      for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
        if (reported((eqtune_objective_kind)k, opt_kind, r->has_comfort))
          json_key_number(&w, eqtune_objective_kind_name((eqtune_objective_kind)k), cr->robust[k]);
      json_end_object(&w);
      json_key(&w, "quantiles");
      json_begin_object(&w);
      for (int k = 0; n && k < EQTUNE_OBJECTIVE_COUNT; k++) {
        if (!reported((eqtune_objective_kind)k, opt_kind, r->has_comfort)) continue;
        const summary q = summarise(cr->values + k, n, EQTUNE_OBJECTIVE_COUNT, buf, buf + n);
        json_key(&w, eqtune_objective_kind_name((eqtune_objective_kind)k));
        json_begin_object(&w);
        json_key_number(&w, "min", q.min);
        json_key_number(&w, "p05", q.p05);
        json_key_number(&w, "p50", q.p50);
        json_key_number(&w, "p95", q.p95);
        json_key_number(&w, "max", q.max);
        json_key_number(&w, "mean", q.mean);
        json_key_number(&w, "std", q.std);
        json_end_object(&w);
      }
      json_end_object(&w);
      json_key(&w, "sensitivity");
      json_begin_array(&w);
      for (size_t k = 0; k < np; k++) {
        json_begin_object(&w);
        json_key_string(&w, "parameter", scatter->params[rank[k].param].key);
        json_key_number(&w, "spearman", rank[k].r); /* null when the kind does not vary */
        json_end_object(&w);
      }
      json_end_array(&w);
      json_key(&w, "samples");
      json_begin_array_lines(&w);
      for (size_t i = 0; i < n; i++) {
        json_begin_object(&w);
        json_key(&w, "factors");
        json_begin_object(&w);
        for (size_t k = 0; k < np; k++)
          json_key_number(&w, scatter->params[k].key, r->factors[i * r->draw_count + scatter->params[k].draw]);
        json_end_object(&w);
        json_key(&w, "values");
        json_begin_object(&w);
        for (size_t k = 0; k < np; k++) json_key_number(&w, scatter->params[k].key, vals[i * np + k]);
        json_end_object(&w);
        for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
          if (reported((eqtune_objective_kind)k, opt_kind, r->has_comfort))
            json_key_number(&w, eqtune_objective_kind_name((eqtune_objective_kind)k),
                            cr->values[i * EQTUNE_OBJECTIVE_COUNT + (size_t)k]);
        json_end_object(&w);
      }
      json_end_array(&w);
      json_end_object(&w);
    } else {
      for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
        if (!reported((eqtune_objective_kind)k, opt_kind, r->has_comfort)) continue;
        record_text(&t, cs->name);
        record_text(&t, eqtune_objective_kind_name((eqtune_objective_kind)k));
        record_number(&t, cr->nominal[k]);
        record_number(&t, cr->robust[k]);
        if (n) {
          const summary q = summarise(cr->values + k, n, EQTUNE_OBJECTIVE_COUNT, buf, buf + n);
          const double cells[] = {q.min, q.p05, q.p50, q.p95, q.max, q.mean, q.std};
          for (size_t j = 0; j < 7; j++) record_number(&t, cells[j]);
        } else {
          for (size_t j = 0; j < 7; j++) record_empty(&t);
        }
        record_end_row(&t);
      }
    }
  }
  if (json) {
    json_end_array(&w);
    json_key_number(&w, "value", r->value);
    json_end_object(&w);
    json_finish(&w);
  } else {
    record_end(&t);
    if (s.opt.format == FORMAT_TABLE) {
      /* the three parameters that drive the optimised kind most, per case */
      for (size_t c = 0; np && c < r->case_count; c++) {
        const eqtune_robust_case_result *cr = &r->cases[c];
        for (size_t k = 0; k < np; k++) {
          double *f = buf + 2 * n + 2, *y = f + n;
          for (size_t i = 0; i < n; i++) {
            f[i] = r->factors[i * r->draw_count + scatter->params[k].draw];
            y[i] = cr->values[i * EQTUNE_OBJECTIVE_COUNT + opt_kind];
          }
          rank[k].param = k;
          rank[k].r = eqtune_spearman(f, y, n, buf, index);
        }
        qsort(rank, np, sizeof *rank, cmp_ranked);
        fprintf(o.mem, "%s: %s driven by", p->cases[c].name, opt_name);
        for (size_t k = 0; k < np && k < 3; k++) {
          if (isnan(rank[k].r)) fprintf(o.mem, "%s %s (constant)", k ? "," : "", scatter->params[rank[k].param].key);
          else fprintf(o.mem, "%s %s (Spearman %+.3f)", k ? "," : "", scatter->params[rank[k].param].key, rank[k].r);
        }
        fputc('\n', o.mem);
      }
      fprintf(o.mem, "value = %.6e (%s %s, %s over the cases)\n", r->value, scatter ? p->statistic.name : "nominal",
              opt_name, p->case_count == 1 ? "one case" : p->cases_mean ? "weighted mean" : "worst");
    }
  }
  rc = finish(&s, &o);
done:
  eqtune_robust_result_destroy(r);
  free(buf);
  free(vals);
  free(index);
  free(rank);
  free(eq);
  session_end(&s);
  return rc;
}
