/* The one output path of the optimisation commands (opt_common.h, opt_emit): the JSON
 * document from the result, then the format asked for, the report, the warnings and the exit
 * status, in that order for every command. */
#define _POSIX_C_SOURCE 200809L
#include "cli/opt_common.h"

#include <string.h>

/* The JSON document; with doc, also as values for the report (report.h). */
static void emit_json(output *js, report_doc *doc, const opt_emit *e) {
  json_writer w;
  json_init(&w, js);
  w.doc = doc;
  json_begin_object(&w);
  e->json_keys(&w, e->result);
  /* keys every optimisation command reports go here, once */
  if (e->robust) robust_block_write_json(&w, e->robust);
  json_end_object(&w);
  json_finish(&w);
  fflush(js->mem);
}

static int exit_tail(const opt_session *os, const opt_emit *e) {
  const char *path = os->s.problem->path;
  if (e->interrupted) {
    /* the document is complete and says "interrupted": true, but the search is not */
    if (e->count_evaluations)
      error_msg("%s: interrupted after %zu evaluations: %s", path, e->evaluations, e->interrupted_note);
    else
      error_msg("%s: interrupted: %s", path, e->interrupted_note);
    return EXIT_FAILURE_OTHER;
  }
  if (e->infeasible) {
    e->say_infeasible(path, e->result);
    return EXIT_INFEASIBLE;
  }
  return EXIT_OK;
}

int opt_emit_result(opt_session *os, const opt_emit *e) {
  /* a distributed search (opt_begin) has given every rank the result; rank 0 writes it */
  if (cli_mpi_rank() > 0) return EXIT_OK;
  output o = {0}, js = {0};
  report_doc *doc = NULL; /* the document as values, for --report */
  int rc = EXIT_FAILURE_OTHER;
  if (output_open(&o) != 0 || output_open(&js) != 0) goto done;
  if (e->report && os->s.opt.report_dir && !(doc = report_doc_create())) {
    error_msg("%s: out of memory", os->s.opt.report_dir);
    goto done;
  }
  emit_json(&js, doc, e);
  if (os->s.opt.format == FORMAT_JSON) fwrite(js.buf, 1, js.len, o.mem);
  else if ((rc = e->records(&o, os->s.opt.format, e->result)) != 0) goto done;
  else if (os->s.opt.format == FORMAT_TABLE && e->robust) robust_block_write_line(o.mem, e->robust, NULL);
  if (e->report && (rc = e->report(os, js.buf, doc, e->result)) != 0) goto done;
  rc = finish(&os->s, &o);
  if (rc != EXIT_OK) goto done;
  print_warnings(os->s.problem->path, e->warning_count, e->warnings);
  rc = exit_tail(os, e);
done:
  report_doc_destroy(doc);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  return rc;
}

/* ---- what optimize and tune share --------------------------------------------------------- */

int opt_search_and_judge(opt_session *os, opt_searched *r) {
  memset(r, 0, sizeof *r);
  r->path = os->s.problem->path;
  int rc = opt_precheck_and_search(os, r->conflicts, sizeof r->conflicts, &r->n_conflicts, &r->out);
  if (rc != 0) return rc;
  r->feasible = r->out.best.feasible && r->n_conflicts == 0;
  r->objective = eqtune_objective_kind_name(os->set.objective.kind);
  if ((rc = opt_design_peaks_at(os, r->out.best.x, &r->peaks)) != 0) return rc;
  /* an optimum set by the band edge is no recommendation (docs/model.md) */
  const eqtune_analysis *an = &os->s.problem->analysis;
  r->by_edge = r->feasible && band_edge_sets_objective(&os->set.objective, an, &r->out.best.result);
  if (r->by_edge) band_edge_sentence(&r->peaks.edge, an, &os->set.objective, r->edge_note, sizeof r->edge_note);
  return robust_block_at(os->s.problem, os->design, r->out.best.x, &os->set.objective, NULL, &r->robust);
}

void opt_searched_free(opt_searched *r) {
  robust_block_free(&r->robust);
  opt_fixed_points_free(&r->fixed_points);
  opt_design_peaks_free(&r->peaks);
  eqtune_optimizer_outcome_free(&r->out);
}

void json_write_band_edge(json_writer *w, const opt_searched *r) {
  json_key(w, "band_edge");
  if (r->by_edge) json_string(w, r->edge_note);
  else json_null(w);
}

void json_write_algorithm(json_writer *w, const opt_searched *r) {
  json_key_string(w, "algorithm", r->n_conflicts ? "not run (conflicts)" : r->out.stages);
}

void opt_say_infeasible(const char *path, const opt_searched *r, const char *what) {
  if (r->n_conflicts) error_msg("%s: no design satisfies the constraints: %s", path, r->conflicts);
  else opt_say_violated(path, what, r->out.constraint_count, r->out.constraints);
}

int opt_report_best(opt_session *os, const char *json, const report_doc *doc, const void *searched) {
  /* searched: an opt_searched, or a command's result that begins with one */
  return opt_report(os, ((const opt_searched *)searched)->out.best.x, json, doc, NULL, NULL);
}

opt_emit opt_emit_of_search(const opt_searched *r, const void *result,
                            void (*json_keys)(json_writer *, const void *),
                            int (*records)(output *, output_format, const void *), const char *interrupted_note,
                            void (*say_infeasible)(const char *, const void *)) {
  const opt_emit e = {.result = result,
                      .json_keys = json_keys,
                      .records = records,
                      .report = opt_report_best,
                      .warning_count = r->peaks.warning_count,
                      .warnings = (char (*)[WARNING_SIZE])r->peaks.warnings,
                      .interrupted = r->out.interrupted,
                      .count_evaluations = 1,
                      .evaluations = r->out.evaluations,
                      .interrupted_note = interrupted_note,
                      .infeasible = !r->feasible,
                      .say_infeasible = say_infeasible,
                      .robust = &r->robust};
  return e;
}
