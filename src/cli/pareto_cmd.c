/* eqtune pareto (interface spec §3): the non-dominated trade-off between two objectives
 * (default peak1 and peak2). The library's front search (optimizer.h, "Pareto fronts") does the
 * work under one budget and keeps every feasible design it evaluates in a non-dominated
 * archive; this file prints it for people: designs equal at the printed precision merged, at
 * most FRONT_SHOWN of them spread evenly along the front plus the knee (eqtune_pareto_spread,
 * eqtune_pareto_knee), the neighbours whose peak1/peak2 is not the same peak flagged
 * (eqtune_pareto_peak_jumps); JSON and CSV keep every point, marked. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/opt_common.h"

enum { FRONT_SHOWN = 20 };

/* pareto's own options */
typedef struct {
  int all;     /* --all: every point of the front in the table */
  long design; /* --design N: design N of the front (1-based); 0 = the knee */
} pareto_options;

static const cli_option ALL = {
    "all", 0, own_flag, offsetof(pareto_options, all), 0, 0, NULL,
    "  --all                  print every design of the front in the table\n"};

static const cli_option DESIGN = {
    "design", 1, own_integer, offsetof(pareto_options, design), 1, INFINITY,
    "a design number of the front (1, 2, ...: the # column)",
    "  --design N             design N of the front (the # column) instead of the knee, for\n"
    "                         the report's \"after\" and the whatif command\n"};

static const cli_option *const OPTIONS[] = {&ALL, &DESIGN, &opt_report_option, &opt_threads_option, NULL};
const command_info pareto_info = {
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
    OPTIONS, NULL};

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

/* The front and how pareto shows it. */
typedef struct {
  const eqtune_design *d;
  const char *path;
  const char *names[2];       /* the two objectives */
  eqtune_pareto_settings ps;
  eqtune_pareto_front front;
  char conflicts[2048];
  size_t n_conflicts;
  int feasible, interrupted, all;
  int *distinct, *shown;      /* [front.count]: differs at the printed precision; in the table */
  unsigned *jumps;            /* [front.count]: the peaks whose labelling jumps (1 peak1, 2 peak2) */
  size_t n_distinct, n_shown, n_jumps, knee, chosen;
  char whatif[4096];          /* the whatif command of the chosen design */
  robust_block *robust;       /* optimize.robust: [front.count], both objectives' robust values */
} pareto_result;

/* The two objectives by name, and the work the budget means (an evaluation computes comfort when
 * either objective needs it). 0 or the exit status. */
static int pareto_settings(opt_session *os, pareto_result *z) {
  const eqtune_optimize_spec *spec = &os->s.problem->optimize;
  z->ps = eqtune_pareto_settings_default();
  z->ps.search = os->set;
  for (int k = 0; k < 2; k++) {
    z->names[k] = spec->pareto_objectives[k];
    if (!eqtune_objective_kind_from_name(z->names[k], &z->ps.objectives[k])) {
      error_msg("%s: optimize.pareto.objectives: found \"%s\", expected a name of the objective table", z->path,
                z->names[k]);
      return EXIT_USAGE;
    }
  }
  eqtune_objective_spec w[2] = {os->set.objective, os->set.objective};
  const eqtune_objective_spec *comfort = NULL;
  for (int k = 0; k < 2 && !comfort; k++) {
    w[k].kind = z->ps.objectives[k];
    comfort = opt_comfort_spec(&w[k]);
  }
  const eqtune_problem *p = os->s.problem;
  return check_work(&os->s, comfort, robust_block_work(p, (double)os->set.max_evaluations),
                    robust_block_work_keys(p, "optimize.algorithm.max_evaluations"));
}

/* The front search, unless the layout constraints conflict. 0 or the exit status. */
static int pareto_run(opt_session *os, pareto_result *z) {
  z->n_conflicts = eqtune_constraints_precheck(&os->set.constraints, z->d, z->conflicts, sizeof z->conflicts);
  if (z->n_conflicts == 0) {
    eqtune_error err;
    opt_progress_install(os, &z->ps.search, "pareto");
    const eqtune_status st = eqtune_pareto_search(z->d, &os->s.problem->analysis, &z->ps, &z->front, &err);
    progress_end(&os->s.progress);
    if (st != EQTUNE_OK) {
      error_msg("%s: %s", z->path, err.msg);
      return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
    }
    z->interrupted = z->front.interrupted;
  }
  z->feasible = z->n_conflicts == 0 && z->front.count > 0;
  return 0;
}

/* The distinct designs (those that print the same as the previous distinct one are that design
 * for a reader), the knee, the designs shown, and the chosen one (--design or the knee). */
static int pareto_mark(long design, pareto_result *z) {
  const size_t nf = z->front.count;
  z->distinct = calloc(nf ? nf : 1, sizeof *z->distinct);
  z->shown = calloc(nf ? nf : 1, sizeof *z->shown);
  z->jumps = calloc(nf ? nf : 1, sizeof *z->jumps);
  double *fv = malloc((nf ? 2 * nf : 1) * sizeof *fv);
  if (!z->distinct || !z->shown || !z->jumps || !fv) {
    free(fv);
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  char prev[1024] = "", cur[1024];
  for (size_t i = 0; i < nf; i++) {
    fv[2 * i] = z->front.points[i].f[0];
    fv[2 * i + 1] = z->front.points[i].f[1];
    design_text(cur, sizeof cur, z->d, z->front.points[i].x);
    z->distinct[i] = i == 0 || strcmp(cur, prev) != 0;
    if (z->distinct[i]) {
      z->n_distinct++;
      memcpy(prev, cur, sizeof prev);
    }
  }
  z->knee = nf ? eqtune_pareto_knee(nf, fv, z->distinct) : 0;
  eqtune_pareto_spread(nf, fv, z->distinct, FRONT_SHOWN, z->shown);
  free(fv);
  if (nf) z->shown[z->knee] = 1;
  if (design > 0 && z->feasible && (size_t)design > nf) {
    error_msg("%s: --design: found %ld, expected a design of the front, 1 to %zu (the # column)", z->path, design,
              nf);
    return EXIT_USAGE;
  }
  z->chosen = design > 0 && z->feasible ? (size_t)design - 1 : z->knee;
  if (nf) z->shown[z->chosen] = 1;
  for (size_t i = 0; i < nf; i++) z->n_shown += (size_t)z->shown[i];
  return 0;
}

/* The peaks an objective is made of: their labelling can jump along the front. */
static void pareto_jumps(const opt_session *os, pareto_result *z) {
  unsigned mask = 0;
  for (int k = 0; k < 2; k++) {
    if (z->ps.objectives[k] == EQTUNE_OBJECTIVE_PEAK1) mask |= 1u;
    if (z->ps.objectives[k] == EQTUNE_OBJECTIVE_PEAK2) mask |= 2u;
    if (z->ps.objectives[k] == EQTUNE_OBJECTIVE_WEIGHTED) mask |= 3u;
  }
  const eqtune_analysis *an = &os->s.problem->analysis;
  if (z->front.count) eqtune_pareto_peak_jumps(&z->front, z->d, an->band_Hz[1] - an->band_Hz[0], mask, z->jumps);
  for (size_t i = 0; i < z->front.count; i++) z->n_jumps += z->jumps[i] != 0;
  if (z->feasible) whatif_command(z->whatif, sizeof z->whatif, z->path, z->d, z->front.points[z->chosen].x);
}

/* optimize.robust: every front design's robust values of both objectives. 0 or the exit status. */
static int pareto_robust(const opt_session *os, pareto_result *z) {
  const eqtune_problem *p = os->s.problem;
  if (!p->robust || !z->feasible) return 0;
  if (!(z->robust = calloc(z->front.count, sizeof *z->robust))) {
    error_msg("%s: out of memory", z->path);
    return EXIT_FAILURE_OTHER;
  }
  eqtune_objective_spec k[2] = {os->set.objective, os->set.objective};
  k[0].kind = z->ps.objectives[0];
  k[1].kind = z->ps.objectives[1];
  for (size_t i = 0; i < z->front.count; i++) {
    const int rc = robust_block_at(p, z->d, z->front.points[i].x, &k[0], &k[1], &z->robust[i]);
    if (rc != 0) return rc;
  }
  return 0;
}

static void json_write_front(json_writer *w, const pareto_result *z) {
  json_key(w, "front");
  json_begin_array(w);
  for (size_t i = 0; i < z->front.count; i++) {
    json_begin_object(w);
    json_key(w, "design");
    json_write_design(w, z->d, z->front.points[i].x);
    json_key_number(w, z->names[0], z->front.points[i].f[0]);
    json_key_number(w, z->names[1], z->front.points[i].f[1]);
    json_key_integer(w, "number", (long long)(i + 1));
    json_key_bool(w, "shown", z->shown[i]);
    json_key_bool(w, "knee", i == z->knee);
    json_key(w, "peak_jump");
    json_begin_array(w);
    if (z->jumps[i] & 1u) json_string(w, "peak1");
    if (z->jumps[i] & 2u) json_string(w, "peak2");
    json_end_array(w);
    if (z->robust) robust_block_write_json(w, &z->robust[i]);
    json_end_object(w);
  }
  json_end_array(w);
}

static void pareto_json(json_writer *w, const void *result) {
  const pareto_result *z = result;
  json_write_front(w, z);
  json_key_number(w, "hypervolume", z->front.hypervolume);
  json_key(w, "reference_point");
  json_numbers(w, 2, z->front.reference, 1);
  json_key(w, "objectives");
  json_begin_array(w);
  json_string(w, z->names[0]);
  json_string(w, z->names[1]);
  json_end_array(w);
  json_key_bool(w, "feasible", z->feasible);
  json_key_integer(w, "evaluations", (long long)z->front.evaluations);
  json_key_integer(w, "feasible_evaluations", (long long)z->front.feasible_evaluations);
  json_key_bool(w, "interrupted", z->interrupted);
  json_key(w, "conflicts");
  if (z->n_conflicts) json_string(w, z->conflicts);
  else json_null(w);
  json_key_string(w, "algorithm", z->n_conflicts ? "not run (conflicts)" : z->front.stages);
  json_key_integer(w, "distinct", (long long)z->n_distinct);
  json_key(w, "knee");
  if (z->feasible) json_integer(w, (long long)(z->knee + 1));
  else json_null(w);
  json_key(w, "chosen");
  if (z->feasible) json_integer(w, (long long)(z->chosen + 1));
  else json_null(w);
  json_key(w, "whatif");
  if (z->feasible) json_string(w, z->whatif);
  else json_null(w);
}

/* The table's note of design i: knee, chosen, the peaks that jump. */
static void front_note(const pareto_result *z, size_t i, char *note, size_t size) {
  note[0] = '\0';
  if (i == z->knee) append(note, size, "knee");
  if (i == z->chosen && z->chosen != z->knee) append(note, size, "chosen");
  if (z->jumps[i]) {
    append(note, size, note[0] ? ", " : "");
    append(note, size, jump_text(z->jumps[i]));
    append(note, size, " jump");
  }
}

/* The front's rows: every design in CSV (marked shown and knee), the shown ones in the table
 * (every one with --all). */
static int front_rows(output *o, output_format format, const pareto_result *z) {
  const int csv = format == FORMAT_CSV;
  const size_t n = eqtune_design_dimension(z->d);
  const size_t ncol = csv ? 6 + n : 4 + n;
  record_column *cols = calloc(ncol, sizeof *cols);
  if (!cols) return EXIT_FAILURE_OTHER;
  cols[0] = (record_column){csv ? "point" : "#", NULL, 0, 4};
  cols[1] = (record_column){z->names[0], "%.6e", 0, 14};
  cols[2] = (record_column){z->names[1], "%.6e", 0, 14};
  for (size_t i = 0; i < n; i++) cols[3 + i] = (record_column){eqtune_design_variable(z->d, i)->target, "%.6g", 0, 16};
  if (csv) {
    cols[3 + n] = (record_column){"shown", NULL, 0, 0};
    cols[4 + n] = (record_column){"knee", NULL, 0, 0};
    cols[5 + n] = (record_column){"peak_jump", NULL, 1, 0};
  } else {
    cols[3 + n] = (record_column){"note", NULL, 1, 0};
  }
  record_table t;
  record_begin(&t, o, format, ncol, cols, 0);
  for (size_t i = 0; i < z->front.count; i++) {
    if (!csv && !z->all && !z->shown[i]) continue;
    record_integer(&t, (long long)(i + 1));
    record_number(&t, z->front.points[i].f[0]);
    record_number(&t, z->front.points[i].f[1]);
    for (size_t v = 0; v < n; v++) record_number(&t, z->front.points[i].x[v]);
    if (csv) {
      record_integer(&t, z->shown[i]);
      record_integer(&t, i == z->knee);
      record_text(&t, jump_text(z->jumps[i]));
    } else {
      char note[96];
      front_note(z, i, note, sizeof note);
      record_text(&t, note);
    }
    record_end_row(&t);
  }
  record_end(&t);
  free(cols);
  return 0;
}

/* What the table shows, the knee, the jumps, the hypervolume and the whatif command. */
static void front_footer(FILE *m, const pareto_result *z) {
  if (z->all)
    fprintf(m, "shown: every design of the front\n");
  else
    fprintf(m, "shown: %zu of the %zu distinct designs, at most %d evenly along the front and "
               "the knee (--all prints all %zu)\n", z->n_shown, z->n_distinct, FRONT_SHOWN, z->front.count);
  fprintf(m, "knee: design %zu, the one nearest the ideal point (the best %s and the best %s) "
             "in objectives normalised by their range on the front\n",
          z->knee + 1, z->names[0], z->names[1]);
  if (z->n_jumps)
    fprintf(m, "peak jump: %zu designs whose peak1 or peak2 is not the same peak as at the "
               "neighbouring design (the two most prominent peaks changed): between them the "
               "objectives jump, not trade off\n", z->n_jumps);
  fprintf(m, "hypervolume %.6e against the reference point (%.6e, %.6e)\n", z->front.hypervolume,
          z->front.reference[0], z->front.reference[1]);
  fprintf(m, "algorithm: %s\n", z->front.stages);
  fprintf(m, "design %zu (%s) in detail: %s\n", z->chosen + 1, z->chosen == z->knee ? "the knee" : "--design",
          z->whatif);
}

static int pareto_records(output *o, output_format format, const void *result) {
  const pareto_result *z = result;
  FILE *m = o->mem;
  if (format == FORMAT_CSV) return front_rows(o, format, z);
  if (!z->feasible) {
    /* no front: say why, and no table of nothing */
    fprintf(m, "# eqtune pareto %s: %s vs %s, %zu evaluations%s\n", z->path, z->names[0], z->names[1],
            z->front.evaluations, z->interrupted ? " (INTERRUPTED)" : "");
    if (z->n_conflicts)
      fprintf(m, "no design satisfies the constraints: %s\n", z->conflicts);
    else
      fprintf(m, "no design satisfies the constraints: none of the %zu evaluations was feasible\n",
              z->front.evaluations);
    return 0;
  }
  fprintf(m, "# eqtune pareto %s: %s vs %s, %zu non-dominated designs (%zu distinct at the "
             "printed precision), %zu evaluations%s\n",
          z->path, z->names[0], z->names[1], z->front.count, z->n_distinct, z->front.evaluations,
          z->interrupted ? " (INTERRUPTED)" : "");
  const int rc = front_rows(o, format, z);
  if (rc != 0) return rc;
  if (z->robust) {
    char label[40];
    snprintf(label, sizeof label, "design %zu", z->chosen + 1);
    robust_block_write_line(m, &z->robust[z->chosen], label);
  }
  front_footer(m, z);
  return 0;
}

static int pareto_report(opt_session *os, const char *json, const report_doc *doc, const void *result) {
  const pareto_result *z = result;
  if (!z->feasible) return 0;
  return opt_report_front(os, z->front.points[z->chosen].x, json, doc, &z->front, z->names, z->shown, z->knee,
                          z->chosen);
}

static void pareto_infeasible(const char *path, const void *result) {
  const pareto_result *z = result;
  if (z->n_conflicts)
    error_msg("%s: no design satisfies the constraints: %s", path, z->conflicts);
  else
    error_msg("%s: no design satisfies the constraints: none of the %zu evaluations was feasible", path,
              z->front.evaluations);
}

int cmd_pareto(int argc, char **argv) {
  opt_session os;
  pareto_options own = {0, 0};
  int rc = opt_begin(&os, argc, argv, &pareto_info, 0, &own);
  if (rc >= 0) return rc;
  pareto_result z = {.d = os.design, .path = os.s.problem->path, .all = own.all};
  if ((rc = pareto_settings(&os, &z)) == 0 && (rc = pareto_run(&os, &z)) == 0 && (rc = pareto_mark(own.design, &z)) == 0 &&
      (rc = pareto_robust(&os, &z)) == 0) {
    pareto_jumps(&os, &z);
    const opt_emit e = {.result = &z,
                        .json_keys = pareto_json,
                        .records = pareto_records,
                        .report = pareto_report,
                        .interrupted = z.interrupted,
                        .count_evaluations = 1,
                        .evaluations = z.front.evaluations,
                        .interrupted_note = "the front is what was found so far",
                        .infeasible = !z.feasible,
                        .say_infeasible = pareto_infeasible};
    rc = opt_emit_result(&os, &e);
    if (rc == EXIT_INFEASIBLE && os.s.opt.report_dir)
      error_msg("%s: no report written to %s: there is no design to report", z.path, os.s.opt.report_dir);
  }
  for (size_t i = 0; z.robust && i < z.front.count; i++) robust_block_free(&z.robust[i]);
  free(z.robust);
  free(z.distinct);
  free(z.shown);
  free(z.jumps);
  eqtune_pareto_front_free(&z.front);
  opt_end(&os);
  return rc;
}
