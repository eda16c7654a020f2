/* eqtune pareto (interface spec §3): the non-dominated trade-off between two objectives
 * (default peak1 and peak2). The library's front search (optimizer.h, "Pareto fronts") does the
 * work under one budget and keeps every feasible design it evaluates in a non-dominated
 * archive; this file prints it for people: designs equal at the printed precision merged, at
 * most FRONT_SHOWN of them spread evenly along the front plus the knee (eqtune_pareto_spread,
 * eqtune_pareto_knee), the neighbours whose peak1/peak2 is not the same peak flagged
 * (eqtune_pareto_peak_jumps); JSON and CSV keep every point, marked. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/robust_block.h"
#include "cli/opt_common.h"

enum { FRONT_SHOWN = 20 };

static const command_info PARETO_INFO = {
    "pareto", "[--threads N] [--all] [--design N] [--report DIR] [options]",
    "The non-dominated trade-off between two objectives (optimize.pareto.objectives, default\n"
    "peak1 and peak2) over the problem's design variables, searched under one budget\n"
    "(optimize.algorithm.max_evaluations): the two single-objective extremes, then\n"
    "sub-searches aimed at the largest hypervolume gaps of the front found so far, every\n"
    "evaluation kept in an archive of non-dominated feasible designs. The table shows designs\n"
    "that differ at the printed precision: at most 20 spread evenly along the front, and the\n"
    "knee (the design nearest the ideal point in objectives normalised by the front's range),\n"
    "numbered as in the whole front; then the hypervolume and a whatif command for the knee\n"
    "(or the --design). JSON and CSV have every design, marked shown and knee.",
    "  --all                  print every design of the front in the table\n"
    "  --design N             design N of the front (the # column) instead of the knee, for\n"
    "                         the report's \"after\" and the whatif command\n",
    0, 0, 0, 0, 1, 0};

/* The design variables of point x as the table prints them ("%.6g"), one string: designs
 * with the same text are the same design for a reader. */
static void design_text(char *buf, size_t size, const eqtune_design *d, const double *x) {
  size_t used = 0;
  buf[0] = '\0';
  for (size_t v = 0; v < eqtune_design_dimension(d) && used + 1 < size; v++) {
    const int w = snprintf(buf + used, size - used, "%s%.6g", v ? " " : "", x[v]);
    if (w < 0) break;
    used += (size_t)w;
  }
}

/* Append text to buf[size] (cut at the end). */
static void append(char *buf, size_t size, const char *text) {
  const size_t n = strlen(buf);
  if (n + 1 < size) snprintf(buf + n, size - n, "%s", text);
}

/* "eqtune whatif PROBLEM --set equipment.UNIT.PARAM=VALUE ...": design x as overrides of the
 * problem file (every unit a target sets), values in the shortest text that reads back as the
 * same number, so that whatif evaluates exactly this design. */
static void whatif_command(char *buf, size_t size, const char *path, const eqtune_design *d,
                           const double *x) {
  int plain = path[0] != '\0';
  for (const char *c = path; *c; c++)
    plain &= (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
             *c == '_' || *c == '-' || *c == '.' || *c == '/' || *c == '+' || *c == ',';
  snprintf(buf, size, plain ? "eqtune whatif %s" : "eqtune whatif '%s'", path);
  const eqtune_vehicle *base = eqtune_design_base(d);
  for (size_t v = 0; v < eqtune_design_dimension(d); v++) {
    size_t count = 0;
    const size_t *units = eqtune_design_units(d, v, &count);
    char num[40], piece[256];
    format_number(num, sizeof num, x[v]);
    for (size_t u = 0; u < count; u++) {
      snprintf(piece, sizeof piece, " --set equipment.%s.%s=%s", base->equipment[units[u]].name,
               eqtune_param_name(eqtune_design_param(d, v)), num);
      append(buf, size, piece);
    }
  }
}

/* The peaks of jumps[i] as text: "peak1", "peak2", "peak1 peak2" or "". */
static const char *jump_text(unsigned j) {
  static const char *const t[4] = {"", "peak1", "peak2", "peak1 peak2"};
  return t[j & 3u];
}

int cmd_pareto(int argc, char **argv) {
  opt_session os;
  int rc = opt_begin_ext(&os, argc, argv, &PARETO_INFO, 0, ALLOW_FRONT);
  if (rc >= 0) return rc;
  const eqtune_design *d = os.design;
  const size_t n = eqtune_design_dimension(d);
  const eqtune_optimize_spec *spec = &os.s.problem->optimize;
  eqtune_pareto_front front;
  memset(&front, 0, sizeof front);
  output o = {0}, js = {0};
  int *distinct = NULL, *shown = NULL;
  unsigned *jumps = NULL;
  eqtune_pareto_settings ps = eqtune_pareto_settings_default();
  ps.search = os.set;
  const char *names[2];
  for (int k = 0; k < 2; k++) {
    names[k] = spec->pareto_objectives[k];
    if (!eqtune_objective_kind_from_name(names[k], &ps.objectives[k])) {
      error_msg("%s: optimize.pareto.objectives: found \"%s\", expected a name of the objective table",
                os.s.problem->path, names[k]);
      rc = EXIT_USAGE;
      goto done;
    }
  }
  {
    /* the work: an evaluation computes comfort when either objective needs it */
    eqtune_objective_spec w[2] = {os.set.objective, os.set.objective};
    const eqtune_objective_spec *comfort = NULL;
    for (int k = 0; k < 2 && !comfort; k++) {
      w[k].kind = ps.objectives[k];
      comfort = opt_comfort_spec(&w[k]);
    }
    if ((rc = check_work(&os.s, comfort, robust_block_work(os.s.problem, (double)os.set.max_evaluations),
                         robust_block_work_keys(os.s.problem, "optimize.algorithm.max_evaluations"))) != 0)
      goto done;
  }
  char conflicts[2048] = "";
  const size_t n_conflicts =
      eqtune_constraints_precheck(&os.set.constraints, d, conflicts, sizeof conflicts);
  int interrupted = 0;
  if (n_conflicts == 0) {
    eqtune_error err;
    opt_progress_install(&os, &ps.search, "pareto");
    const eqtune_status st = eqtune_pareto_search(d, &os.s.problem->analysis, &ps, &front, &err);
    progress_end(&os.s.progress);
    if (st != EQTUNE_OK) {
      error_msg("%s: %s", os.s.problem->path, err.msg);
      rc = st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
      goto done;
    }
    interrupted = front.interrupted;
  }
  const int feasible = n_conflicts == 0 && front.count > 0;
  const size_t nf = front.count;
  distinct = calloc(nf ? nf : 1, sizeof *distinct);
  shown = calloc(nf ? nf : 1, sizeof *shown);
  jumps = calloc(nf ? nf : 1, sizeof *jumps);
  double *fv = malloc((nf ? 2 * nf : 1) * sizeof *fv);
  if (!distinct || !shown || !jumps || !fv) {
    free(fv);
    error_msg("out of memory");
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  /* designs that print the same as the previous distinct one are that design for a reader */
  size_t n_distinct = 0;
  {
    char prev[1024] = "", cur[1024];
    for (size_t i = 0; i < nf; i++) {
      fv[2 * i] = front.points[i].f[0];
      fv[2 * i + 1] = front.points[i].f[1];
      design_text(cur, sizeof cur, d, front.points[i].x);
      distinct[i] = i == 0 || strcmp(cur, prev) != 0;
      if (distinct[i]) {
        n_distinct++;
        memcpy(prev, cur, sizeof prev);
      }
    }
  }
  const size_t knee = nf ? eqtune_pareto_knee(nf, fv, distinct) : 0;
  eqtune_pareto_spread(nf, fv, distinct, FRONT_SHOWN, shown);
  free(fv);
  if (nf) shown[knee] = 1;
  if (os.s.opt.design > 0 && feasible && (size_t)os.s.opt.design > nf) {
    error_msg("%s: --design: found %ld, expected a design of the front, 1 to %zu (the # column)",
              os.s.problem->path, os.s.opt.design, nf);
    rc = EXIT_USAGE;
    goto done;
  }
  const size_t chosen = os.s.opt.design > 0 && feasible ? (size_t)os.s.opt.design - 1 : knee;
  if (nf) shown[chosen] = 1;
  size_t n_shown = 0;
  for (size_t i = 0; i < nf; i++) n_shown += (size_t)shown[i];
  {
    /* the peaks an objective is made of: their labelling can jump along the front */
    unsigned mask = 0;
    for (int k = 0; k < 2; k++) {
      if (ps.objectives[k] == EQTUNE_OBJECTIVE_PEAK1) mask |= 1u;
      if (ps.objectives[k] == EQTUNE_OBJECTIVE_PEAK2) mask |= 2u;
      if (ps.objectives[k] == EQTUNE_OBJECTIVE_WEIGHTED) mask |= 3u;
    }
    const eqtune_analysis *an = &os.s.problem->analysis;
    if (nf) eqtune_pareto_peak_jumps(&front, d, an->band_Hz[1] - an->band_Hz[0], mask, jumps);
  }
  size_t n_jumps = 0;
  for (size_t i = 0; i < nf; i++) n_jumps += jumps[i] != 0;
  char whatif[4096] = "";
  if (feasible) whatif_command(whatif, sizeof whatif, os.s.problem->path, d, front.points[chosen].x);

  eqtune_objective_spec robust_kinds[2] = {os.set.objective, os.set.objective}; /* robust */
  robust_kinds[0].kind = ps.objectives[0];
  robust_kinds[1].kind = ps.objectives[1];
  if (output_open(&o) != 0 || output_open(&js) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  {
    json_writer w;
    json_init(&w, &js);
    json_begin_object(&w);
    json_key(&w, "front");
    json_begin_array(&w);
    for (size_t i = 0; i < nf; i++) {
      json_begin_object(&w);
      json_key(&w, "design");
      json_write_design(&w, d, front.points[i].x);
      json_key_number(&w, names[0], front.points[i].f[0]);
      json_key_number(&w, names[1], front.points[i].f[1]);
      json_key_integer(&w, "number", (long long)(i + 1));
      json_key_bool(&w, "shown", shown[i]);
      json_key_bool(&w, "knee", i == knee);
      json_key(&w, "peak_jump");
      json_begin_array(&w);
      if (jumps[i] & 1u) json_string(&w, "peak1");
      if (jumps[i] & 2u) json_string(&w, "peak2");
      json_end_array(&w);
      if ((rc = robust_block_json_pair(&w, os.s.problem, d, front.points[i].x, &robust_kinds[0],
                                       &robust_kinds[1])) != 0) /* robust */
        goto done;
      json_end_object(&w);
    }
    json_end_array(&w);
    json_key_number(&w, "hypervolume", front.hypervolume);
    json_key(&w, "reference_point");
    json_numbers(&w, 2, front.reference, 1);
    json_key(&w, "objectives");
    json_begin_array(&w);
    json_string(&w, names[0]);
    json_string(&w, names[1]);
    json_end_array(&w);
    json_key_bool(&w, "feasible", feasible);
    json_key_integer(&w, "evaluations", (long long)front.evaluations);
    json_key_integer(&w, "feasible_evaluations", (long long)front.feasible_evaluations);
    json_key_bool(&w, "interrupted", interrupted);
    json_key(&w, "conflicts");
    if (n_conflicts) json_string(&w, conflicts); else json_null(&w);
    json_key_string(&w, "algorithm", n_conflicts ? "not run (conflicts)" : front.stages);
    json_key_integer(&w, "distinct", (long long)n_distinct);
    json_key(&w, "knee");
    if (feasible) json_integer(&w, (long long)(knee + 1)); else json_null(&w);
    json_key(&w, "chosen");
    if (feasible) json_integer(&w, (long long)(chosen + 1)); else json_null(&w);
    json_key(&w, "whatif");
    if (feasible) json_string(&w, whatif); else json_null(&w);
    json_end_object(&w);
    json_finish(&w);
    fflush(js.mem);
  }
  FILE *m = o.mem;
  const int csv = os.s.opt.format == FORMAT_CSV;
  if (os.s.opt.format == FORMAT_JSON) {
    fwrite(js.buf, 1, js.len, m);
  } else if (!csv && !feasible) {
    /* no front: say why, and no table of nothing */
    fprintf(m, "# eqtune pareto %s: %s vs %s, %zu evaluations%s\n", os.s.problem->path, names[0],
            names[1], front.evaluations, interrupted ? " (INTERRUPTED)" : "");
    if (n_conflicts)
      fprintf(m, "no design satisfies the constraints: %s\n", conflicts);
    else
      fprintf(m, "no design satisfies the constraints: none of the %zu evaluations was feasible\n",
              front.evaluations);
  } else {
    const size_t ncol = csv ? 6 + n : 4 + n;
    record_column *cols = calloc(ncol, sizeof *cols);
    if (!cols) { rc = EXIT_FAILURE_OTHER; goto done; }
    cols[0] = (record_column){csv ? "point" : "#", NULL, 0, 4};
    cols[1] = (record_column){names[0], "%.6e", 0, 14};
    cols[2] = (record_column){names[1], "%.6e", 0, 14};
    for (size_t i = 0; i < n; i++)
      cols[3 + i] = (record_column){eqtune_design_variable(d, i)->target, "%.6g", 0, 16};
    if (csv) {
      cols[3 + n] = (record_column){"shown", NULL, 0, 0};
      cols[4 + n] = (record_column){"knee", NULL, 0, 0};
      cols[5 + n] = (record_column){"peak_jump", NULL, 1, 0};
    } else {
      cols[3 + n] = (record_column){"note", NULL, 1, 0};
      fprintf(m, "# eqtune pareto %s: %s vs %s, %zu non-dominated designs (%zu distinct at the "
                 "printed precision), %zu evaluations%s\n",
              os.s.problem->path, names[0], names[1], nf, n_distinct, front.evaluations,
              interrupted ? " (INTERRUPTED)" : "");
    }
    record_table t;
    record_begin(&t, &o, os.s.opt.format, ncol, cols, 0);
    for (size_t i = 0; i < nf; i++) {
      if (!csv && !os.s.opt.all && !shown[i]) continue;
      record_integer(&t, (long long)(i + 1));
      record_number(&t, front.points[i].f[0]);
      record_number(&t, front.points[i].f[1]);
      for (size_t v = 0; v < n; v++) record_number(&t, front.points[i].x[v]);
      if (csv) {
        record_integer(&t, shown[i]);
        record_integer(&t, i == knee);
        record_text(&t, jump_text(jumps[i]));
      } else {
        char note[96] = "";
        if (i == knee) append(note, sizeof note, "knee");
        if (i == chosen && chosen != knee) append(note, sizeof note, "chosen");
        if (jumps[i]) {
          append(note, sizeof note, note[0] ? ", " : "");
          append(note, sizeof note, jump_text(jumps[i]));
          append(note, sizeof note, " jump");
        }
        record_text(&t, note);
      }
      record_end_row(&t);
    }
    record_end(&t);
    free(cols);
    if (!csv && feasible) { /* robust: the chosen design's nominal and robust values */
      char label[40];
      snprintf(label, sizeof label, "design %zu", chosen + 1);
      if ((rc = robust_block_table_pair(m, os.s.problem, d, front.points[chosen].x, &robust_kinds[0],
                                        &robust_kinds[1], label)) != 0)
        goto done;
    }
    if (!csv) {
      if (os.s.opt.all)
        fprintf(m, "shown: every design of the front\n");
      else
        fprintf(m, "shown: %zu of the %zu distinct designs, at most %d evenly along the front and "
                   "the knee (--all prints all %zu)\n", n_shown, n_distinct, FRONT_SHOWN, nf);
      fprintf(m, "knee: design %zu, the one nearest the ideal point (the best %s and the best %s) "
                 "in objectives normalised by their range on the front\n",
              knee + 1, names[0], names[1]);
      if (n_jumps)
        fprintf(m, "peak jump: %zu designs whose peak1 or peak2 is not the same peak as at the "
                   "neighbouring design (the two most prominent peaks changed): between them the "
                   "objectives jump, not trade off\n", n_jumps);
      fprintf(m, "hypervolume %.6e against the reference point (%.6e, %.6e)\n", front.hypervolume,
              front.reference[0], front.reference[1]);
      fprintf(m, "algorithm: %s\n", front.stages);
      fprintf(m, "design %zu (%s) in detail: %s\n", chosen + 1, chosen == knee ? "the knee" : "--design",
              whatif);
    }
  }
  if (feasible) {
    rc = opt_report_front(&os, front.points[chosen].x, js.buf, &front, names, shown, knee, chosen);
    if (rc != 0) goto done;
  }
  rc = finish(&os.s, &o);
  if (rc == EXIT_OK && interrupted) {
    error_msg("%s: interrupted after %zu evaluations: the front is what was found so far",
              os.s.problem->path, front.evaluations);
    rc = EXIT_FAILURE_OTHER;
  } else if (rc == EXIT_OK && !feasible) {
    if (n_conflicts)
      error_msg("%s: no design satisfies the constraints: %s", os.s.problem->path, conflicts);
    else
      error_msg("%s: no design satisfies the constraints: none of the %zu evaluations was feasible",
                os.s.problem->path, front.evaluations);
    if (os.s.opt.report_dir)
      error_msg("%s: no report written to %s: there is no design to report", os.s.problem->path,
                os.s.opt.report_dir);
    rc = EXIT_INFEASIBLE;
  }
done:
  free(distinct);
  free(shown);
  free(jumps);
  eqtune_pareto_front_free(&front);
  output_discard(&js);
  if (o.mem) output_discard(&o);
  opt_end(&os);
  return rc;
}
