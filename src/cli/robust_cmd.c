/* eqtune robust (interface spec §5): the design as given under the problem's operating cases
 * and scatter — per case the nominal and robust value of every objective kind, quantiles,
 * the sensitivity ranking and every sample with its factors. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/mpi_support.h"
#include "cli/record.h"
#include "cli/report_robust.h"
#include "cli/session.h"
#include "eqtune/robust.h"
#include "eqtune/sweep.h"
#include "util/sort.h"
#include "objective/objective_internal.h"

static const cli_option THREADS = {
    "threads", 1, option_threads, offsetof(cli_options, threads), 0, 1024, "an integer from 0 (every processor) to 1024",
    "  --threads N            evaluate the samples on N threads (default 1; 0 = every\n"
    "                         processor); the output is the same for any N\n"};

static const cli_option REPORT = {
    "report", 1, option_path, offsetof(cli_options, report_dir), 0, 0, "directory name",
    "  --report DIR           also write index.html, result.json, band.csv and band.svg (the\n"
    "                         envelope's p05, p50, p95 over the samples and the nominal, per\n"
    "                         case) and ecdf.svg (the optimised kind's empirical CDF); needs\n"
    "                         scatter\n"};

static const cli_option *const OPTIONS[] = {&THREADS, &REPORT, NULL};
const command_info robust_info = {
    "robust", "[--threads N] [--report DIR] [options]",
    "The design as given (after --set) under the problem's operating cases (cases) and\n"
    "production scatter (scatter): per case every objective kind's nominal value and its\n"
    "statistic over the Latin hypercube samples (scatter.statistic), the quantiles, the\n"
    "parameters ranked by Spearman's rank correlation with the optimised kind, and every\n"
    "sample with its factors and values. The value is the optimised kind's worst case\n"
    "(optimize.cases = \"max\") or weighted mean (\"mean\"). Each sample is reproducible:\n"
    "eqtune peaks PROBLEM.cfg --set with its case's \"set\" and its \"values\" gives its\n"
    "envelope_max, peak1 and peak2.",
    OPTIONS, ""};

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
  eqt_sort_ascending(scratch, n); /* sorted copy for the quantiles */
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

/* The robust evaluation and the scratch its rendering uses. */
typedef struct {
  const eqtune_problem *p;
  const eqtune_robust_result *r;
  const eqtune_scatter_spec *scatter; /* NULL: no scatter (nominal values only) */
  size_t n, np;                       /* samples, scattered parameters */
  eqtune_objective_kind opt_kind;
  const char *opt_name;
  double *buf;  /* [4n + 4]: the quantiles' and the rank correlation's scratch */
  double *vals; /* [n np]: the scattered values of each sample */
  size_t *index;
  ranked *rank; /* [np] */
  eqtune_equipment *eq;
} robust_view;

static int is_reported(const robust_view *v, int k) {
  return reported((eqtune_objective_kind)k, v->opt_kind, v->r->has_comfort);
}

/* Sensitivity of case c: each parameter's factor against the optimised kind, ranked by
 * |Spearman| into v->rank. */
static void rank_case(robust_view *v, size_t c) {
  const eqtune_robust_case_result *cr = &v->r->cases[c];
  for (size_t k = 0; k < v->np; k++) {
    double *f = v->buf + 2 * v->n + 2, *y = f + v->n;
    for (size_t i = 0; i < v->n; i++) {
      f[i] = v->r->factors[i * v->r->draw_count + v->scatter->params[k].draw];
      y[i] = cr->values[i * EQTUNE_OBJECTIVE_COUNT + v->opt_kind];
    }
    /* eqtune_spearman uses 2n of scratch (the ranks); f and y lie beyond it */
    v->rank[k].param = k;
    v->rank[k].r = eqtune_spearman(f, y, v->n, v->buf, v->index);
  }
  qsort(v->rank, v->np, sizeof *v->rank, cmp_ranked);
}

/* The scattered values of each sample of case c: exactly what the evaluation multiplied. */
static void sample_values(robust_view *v, size_t c) {
  const eqtune_robust_case *cs = &v->p->cases[c];
  const size_t ne = v->p->vehicle.equipment_count;
  for (size_t i = 0; i < v->n; i++) {
    eqtune_vehicle veh = cs->vehicle;
    if (ne) memcpy(v->eq, cs->vehicle.equipment, ne * sizeof *v->eq);
    veh.equipment = v->eq;
    eqtune_scatter_apply(v->scatter, &v->r->factors[i * v->r->draw_count], &veh, v->eq);
    for (size_t k = 0; k < v->np; k++)
      v->vals[i * v->np + k] =
          *eqtune_vehicle_field_of(&veh, v->eq, v->scatter->params[k].field, v->scatter->params[k].unit);
  }
}

/* {KIND: value, ...} of the reported kinds, values[k] */
static void json_kinds(json_writer *w, const robust_view *v, const double *values, size_t stride) {
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    if (is_reported(v, k)) json_key_number(w, eqtune_objective_kind_name((eqtune_objective_kind)k), values[(size_t)k * stride]);
}

static void json_quantiles(json_writer *w, const robust_view *v, const eqtune_robust_case_result *cr) {
  json_key(w, "quantiles");
  json_begin_object(w);
  for (int k = 0; v->n && k < EQTUNE_OBJECTIVE_COUNT; k++) {
    if (!is_reported(v, k)) continue;
    const summary q = summarise(cr->values + k, v->n, EQTUNE_OBJECTIVE_COUNT, v->buf, v->buf + v->n);
    json_key(w, eqtune_objective_kind_name((eqtune_objective_kind)k));
    json_begin_object(w);
    json_key_number(w, "min", q.min);
    json_key_number(w, "p05", q.p05);
    json_key_number(w, "p50", q.p50);
    json_key_number(w, "p95", q.p95);
    json_key_number(w, "max", q.max);
    json_key_number(w, "mean", q.mean);
    json_key_number(w, "std", q.std);
    json_end_object(w);
  }
  json_end_object(w);
}

static void json_samples(json_writer *w, const robust_view *v, const eqtune_robust_case_result *cr) {
  const eqtune_scatter_spec *sc = v->scatter;
  json_key(w, "samples");
  json_begin_array_lines(w);
  for (size_t i = 0; i < v->n; i++) {
    json_begin_object(w);
    json_key(w, "factors");
    json_begin_object(w);
    for (size_t k = 0; k < v->np; k++)
      json_key_number(w, sc->params[k].key, v->r->factors[i * v->r->draw_count + sc->params[k].draw]);
    json_end_object(w);
    json_key(w, "values");
    json_begin_object(w);
    for (size_t k = 0; k < v->np; k++) json_key_number(w, sc->params[k].key, v->vals[i * v->np + k]);
    json_end_object(w);
    json_kinds(w, v, cr->values + i * EQTUNE_OBJECTIVE_COUNT, 1);
    json_end_object(w);
  }
  json_end_array(w);
}

static void json_case(json_writer *w, robust_view *v, size_t c) {
  const eqtune_robust_case_result *cr = &v->r->cases[c];
  const eqtune_robust_case *cs = &v->p->cases[c];
  sample_values(v, c);
  rank_case(v, c);
  json_begin_object(w);
  json_key_string(w, "name", cs->name);
  json_key_number(w, "weight", cs->weight);
  json_key(w, "set");
  json_begin_array(w);
  for (size_t k = 0; k < v->p->case_sets[c].count; k++) json_string(w, v->p->case_sets[c].entries[k]);
  json_end_array(w);
  json_key(w, "nominal");
  json_begin_object(w);
  json_kinds(w, v, cr->nominal, 1);
  json_end_object(w);
  json_key(w, "robust");
  json_begin_object(w);
  json_kinds(w, v, cr->robust, 1);
  json_end_object(w);
  json_quantiles(w, v, cr);
  json_key(w, "sensitivity");
  json_begin_array(w);
  for (size_t k = 0; k < v->np; k++) {
    json_begin_object(w);
    json_key_string(w, "parameter", v->scatter->params[v->rank[k].param].key);
    json_key_number(w, "spearman", v->rank[k].r); /* null when the kind does not vary */
    json_end_object(w);
  }
  json_end_array(w);
  json_samples(w, v, cr);
  json_end_object(w);
}

static void robust_json(output *o, robust_view *v) {
  const eqtune_problem *p = v->p;
  json_writer w;
  json_init(&w, o);
  json_begin_object(&w);
  json_key_string(&w, "statistic", p->statistic.name);
  json_key_integer(&w, "samples", (long long)v->n);
  json_key_string(&w, "objective", v->opt_name);
  json_key_string(&w, "cases_mode", p->cases_mean ? "mean" : "max");
  json_key(&w, "cases");
  json_begin_array(&w);
  for (size_t c = 0; c < v->r->case_count; c++) json_case(&w, v, c);
  json_end_array(&w);
  json_key_number(&w, "value", v->r->value);
  json_end_object(&w);
  json_finish(&w);
}

/* One row per case and reported kind: nominal, robust and the sample summary. */
static void robust_rows(output *o, output_format format, robust_view *v) {
  static const record_column cols[] = {
      {"case", NULL, 1, 8},       {"kind", NULL, 1, 12},     {"nominal", "%.6e", 0, 13},
      {"robust", "%.6e", 0, 13},  {"min", "%.6e", 0, 13},    {"p05", "%.6e", 0, 13},
      {"p50", "%.6e", 0, 13},     {"p95", "%.6e", 0, 13},    {"max", "%.6e", 0, 13},
      {"mean", "%.6e", 0, 13},    {"std", "%.6e", 0, 13}};
  record_table t;
  record_begin(&t, o, format, 11, cols, 0);
  for (size_t c = 0; c < v->r->case_count; c++) {
    const eqtune_robust_case_result *cr = &v->r->cases[c];
    for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
      if (!is_reported(v, k)) continue;
      record_text(&t, v->p->cases[c].name);
      record_text(&t, eqtune_objective_kind_name((eqtune_objective_kind)k));
      record_number(&t, cr->nominal[k]);
      record_number(&t, cr->robust[k]);
      if (v->n) {
        const summary q = summarise(cr->values + k, v->n, EQTUNE_OBJECTIVE_COUNT, v->buf, v->buf + v->n);
        const double cells[] = {q.min, q.p05, q.p50, q.p95, q.max, q.mean, q.std};
        for (size_t j = 0; j < 7; j++) record_number(&t, cells[j]);
      } else {
        for (size_t j = 0; j < 7; j++) record_empty(&t);
      }
      record_end_row(&t);
    }
  }
  record_end(&t);
}

/* The table for people: the rows, the three parameters that drive the optimised kind most per
 * case, and the value. */
static void robust_table(output *o, robust_view *v) {
  const eqtune_problem *p = v->p;
  fprintf(o->mem, "# %s: %zu case%s (%s), %s over %zu sample%s; optimised kind %s\n", p->path, p->case_count,
          p->case_count == 1 ? "" : "s", p->cases_mean ? "weighted mean" : "worst case",
          v->scatter ? p->statistic.name : "nominal values", v->n, v->n == 1 ? "" : "s", v->opt_name);
  robust_rows(o, FORMAT_TABLE, v);
  for (size_t c = 0; v->np && c < v->r->case_count; c++) {
    rank_case(v, c);
    fprintf(o->mem, "%s: %s driven by", p->cases[c].name, v->opt_name);
    for (size_t k = 0; k < v->np && k < 3; k++) {
      const char *key = v->scatter->params[v->rank[k].param].key;
      if (isnan(v->rank[k].r)) fprintf(o->mem, "%s %s (constant)", k ? "," : "", key);
      else fprintf(o->mem, "%s %s (Spearman %+.3f)", k ? "," : "", key, v->rank[k].r);
    }
    fputc('\n', o->mem);
  }
  fprintf(o->mem, "value = %.6e (%s %s, %s over the cases)\n", v->r->value, v->scatter ? p->statistic.name : "nominal",
          v->opt_name, p->case_count == 1 ? "one case" : p->cases_mean ? "weighted mean" : "worst");
}

/* The objective of the optimize section (default envelope_max), with the comfort kinds when the
 * problem can compute them (a track and a speed). */
static eqtune_objective_spec robust_objective(const eqtune_problem *p) {
  eqtune_objective_spec objective = {EQTUNE_OBJECTIVE_ENVELOPE_MAX, {1.0, 1.0}, NULL, NULL, 0, NULL};
  if (p->optimize.present) {
    eqtune_objective_kind_from_name(p->optimize.objective, &objective.kind);
    objective.weights[0] = p->optimize.weights[0];
    objective.weights[1] = p->optimize.weights[1];
  }
  if (p->has_track && (p->comfort.speed_count > 0 || !p->vehicle.excitation.coherent)) {
    objective.track = &p->track;
    objective.comfort = &p->comfort;
  }
  return objective;
}

/* --report DIR: the band and the ECDF from the evaluation, result.json = the JSON document.
 * 0, or an exit status after a message (2: DIR cannot be written). */
static int robust_report(session *s, robust_view *v) {
  output j = {0};
  if (output_open(&j) != 0) return EXIT_FAILURE_OTHER;
  robust_json(&j, v);
  const int bad = ferror(j.mem);
  if (fclose(j.mem) != 0 || bad) {
    j.mem = NULL;
    output_discard(&j);
    error_msg("%s: out of memory", s->opt.report_dir);
    return EXIT_FAILURE_OTHER;
  }
  j.mem = NULL;
  char title[1200], msg[1400];
  snprintf(title, sizeof title, "eqtune robust %s", v->p->path);
  const report_robust_input in = {title, &v->p->analysis, v->p->cases, v->scatter, v->r,
                                  v->opt_kind, v->p->statistic.name, j.buf};
  int dir_failed = 0;
  const int rc = report_robust_write(s->opt.report_dir, &in, msg, sizeof msg, &dir_failed);
  free(j.buf);
  if (rc == 0) return 0;
  error_msg("%s", msg);
  return dir_failed ? EXIT_USAGE : EXIT_FAILURE_OTHER;
}

/* Under mpirun (cli_mpi_robust_share) every rank reads the problem and then evaluates its share
 * of the samples; only rank 0 writes. The ranks first compare where they stopped (-1: ready),
 * so that one rank's different view (a file missing on its machine, stdin, which reaches rank 0
 * only) stops all of them instead of leaving them waiting. Returns -1 when all are ready, else
 * the status to stop with (rank 0's, or another rank's when rank 0 went on). */
static int ranks_agree(int rc) {
  const int n = cli_mpi_size();
  int *all = malloc((size_t)n * sizeof *all);
  if (!all) cli_mpi_abort(EXIT_FAILURE_OTHER); /* stopping alone would leave the rest waiting */
  cli_mpi_allgather(&rc, all, sizeof rc);
  int out = all[0];
  for (int r = 1; r < n && out < 0; r++)
    if (all[r] >= 0) {
      out = all[r];
      if (cli_mpi_rank() == 0)
        error_msg("eqtune robust: rank %d of %d stopped with exit status %d where rank 0 went on "
                  "(its messages are not shown): every rank must read the same problem file (a "
                  "path every machine sees; not '-': stdin reaches rank 0 only)", r, n, out);
    }
  free(all);
  return out;
}

int cmd_robust(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &robust_info, NULL);
  eqtune_robust_share share;
  const int distributed = cli_mpi_robust_share(&share);
  if (rc >= 0) {
    if (distributed) (void)ranks_agree(rc);
    return rc;
  }
  const eqtune_problem *p = s.problem;
  output o = {0};
  eqtune_error err;
  eqtune_robust_result *r = NULL;
  const eqtune_objective_spec objective = robust_objective(p);
  const eqtune_scatter_spec *scatter = p->has_scatter ? &p->scatter : NULL;
  robust_view v = {.p = p, .scatter = scatter, .n = scatter ? scatter->samples : 0,
                   .np = scatter ? scatter->param_count : 0, .opt_kind = objective.kind,
                   .opt_name = eqtune_objective_kind_name(objective.kind)};
  const char *keys = "scatter.samples and cases (each sample and the nominal, once per case)";
  if (s.opt.report_dir && !scatter) {
    error_msg("%s: --report %s: found no scatter section, expected one (the envelope's band and the "
              "ECDF are over the scatter samples)", p->path, s.opt.report_dir);
    rc = EXIT_USAGE;
  } else {
    rc = check_work(&s, objective.track ? &objective : NULL, (double)((v.n + 1) * p->case_count), keys);
  }
  if (distributed && (rc = ranks_agree(rc != 0 ? rc : -1)) < 0) rc = 0;
  if (rc != 0) goto done;
  const eqtune_robust_spec spec = {p->case_count,  p->cases,  p->cases_mean,
                                   scatter,        p->statistic, &p->analysis,
                                   &objective,     eqtune_sweep_threads((int)s.opt.threads),
                                   distributed ? &share : NULL};
  s.progress.what = "robust evaluation";
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_robust_evaluate(&spec, NULL, NULL, &r, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  if (cli_mpi_rank() > 0) { /* rank 0 writes the result (mpi_support.h) */
    output_discard(&o);
    rc = 0;
    goto done;
  }
  v.r = r;
  v.buf = malloc((4 * v.n + 4) * sizeof *v.buf);
  v.vals = malloc((v.n * v.np + 1) * sizeof *v.vals);
  v.index = malloc((v.n + 1) * sizeof *v.index);
  v.rank = malloc((v.np + 1) * sizeof *v.rank);
  v.eq = malloc((p->vehicle.equipment_count + 1) * sizeof *v.eq);
  if (!v.buf || !v.vals || !v.index || !v.rank || !v.eq) {
    output_discard(&o);
    error_msg("%s: out of memory", s.opt.problem);
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (s.opt.format == FORMAT_JSON) robust_json(&o, &v);
  else if (s.opt.format == FORMAT_CSV) robust_rows(&o, FORMAT_CSV, &v);
  else robust_table(&o, &v);
  if (s.opt.report_dir && (rc = robust_report(&s, &v)) != 0) {
    output_discard(&o);
    goto done;
  }
  rc = finish(&s, &o);
done:
  eqtune_robust_result_destroy(r);
  free(v.buf);
  free(v.vals);
  free(v.index);
  free(v.rank);
  free(v.eq);
  session_end(&s);
  return rc;
}
