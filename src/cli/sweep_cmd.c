/* The sweep command (interface spec §3 `sweep`): the envelope peaks on every point of
 * a grid of designs, streamed out in grid order.
 *
 * A sweep can have a million rows, so unlike the other commands it does not build its document
 * in memory: it validates everything first (options, targets, values, grid size, problem), so
 * that bad input still exits 2 with nothing on stdout, then computes the grid block by block
 * (eqtune_sweep_eval, on --threads threads) and writes each block, in order, before computing
 * the next. Memory stays bounded by the block, and the bytes do not depend on the number of
 * threads. With --output the rows go to a temporary file beside FILE (output_dest_open) that is
 * renamed when the last row is written and removed on any failure or stop signal: the file is
 * written whole or not at all (a FIFO or device is written in place).
 *
 * compute_block and write_rows are separate so that a distributed run (MPI,
 * "many ranks" below) computes blocks on other ranks and hands them to the same writer on
 * rank 0. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/robust_block.h"
#include "cli/mpi_support.h"
#include "cli/opt_common.h"
#include "cli/record.h"
#include "cli/session.h"
#include "eqtune/sweep.h"
#include "objective/objective_internal.h"

/* Rows per block and thread: a block of the paper's vehicle takes about 0.4 s, short enough
 * for Ctrl-C and progress, long enough that the threads rarely wait for each other. */
enum { ROWS_PER_THREAD = 64 };

/* --vary TARGET=VALUES, repeatable: kept as given, in order (the list has room for every
 * argument); read_axes parses them */
static int option_vary(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)opt;
  (void)command;
  o->varies[o->vary_count++] = value;
  return 0;
}

static const cli_option VARY = {
    "vary", 1, option_vary, offsetof(cli_options, varies), 0, 0, NULL,
    "  --vary TARGET=START:STOP:STEP  vary TARGET over START, START+STEP, ... up to STOP\n"
    "                         (within 1e-9 STEP; repeatable, at most 5; TARGET as in the\n"
    "                         optimize section: eq1.position_m, *.frequency_Hz,\n"
    "                         eq2.stiffness_N_m, eq1,eq3.mass_kg)\n"
    "  --vary TARGET=v1,v2,...  vary TARGET over the values listed\n"};

static const cli_option AT = {
    "at", 1, option_text, offsetof(cli_options, at), 0, 0, NULL,
    "  --at X,...             also the largest response at these body positions (m) over the\n"
    "                         band grid, and its frequency\n"};

static const cli_option THREADS = {
    "threads", 1, option_threads, offsetof(cli_options, threads), 0, 1024, "an integer from 0 (every processor) to 1024",
    "  --threads N            compute on N threads (default 1; 0 = every processor); the\n"
    "                         output is the same for any N\n"};

static const cli_option *const OPTIONS[] = {&VARY, &AT, &THREADS, NULL};
const command_info sweep_info = {
    "sweep", "--vary TARGET=START:STOP:STEP [--vary ...] [--at X,...] [--threads N] [options]",
    "The envelope peaks on every point of a grid of designs: envelope_max, peak1 and peak2\n"
    "(frequency, value, position, prominence) and whether the point satisfies the problem's\n"
    "layout constraints, one row per grid point, in grid order (the last --vary fastest).",
    OPTIONS,
    "\nThe grid has at most 1e9 points (1e7 values per axis). Rows are streamed: memory stays\n"
    "bounded for any grid, --output FILE is still written whole or not at all. feasible is\n"
    "true when the problem has no optimize section. Ctrl-C stops after the current block of\n"
    "rows (exit 1; the output is then incomplete, and --output leaves no file).\n"
    "Example: eqtune sweep problems/paper.cfg --vary eq1.position_m=13.5:20.5:0.5 \\\n"
    "           --vary '*.frequency_Hz=6,8,10' --format csv --threads 0\n"};


/* ---- the streamed document ----------------------------------------------------------------- */

enum { SWEEP_MAX_COLUMNS = EQTUNE_SWEEP_MAX_AXES + 8 + 2 * 64 };

/* The rows go out through the record writer as they are computed: JSON as an array with a row
 * per line, CSV and the table as streamed records (the table's widths fixed by the header). */
typedef struct {
  output o;                 /* o.mem is the stream (stdout or the temporary file) */
  output_format format;
  const eqtune_sweep *sweep;
  json_writer json;
  record_table table;
  record_column cols[SWEEP_MAX_COLUMNS];
  char names[2 * 64][64];   /* --at column names */
  const char *objective;    /* the objective's kind (the column is "objective"), NULL without one */
  eqtune_constraint_value *cons; /* the constraints at the problem's vehicle: their names, by
                                  * index (a row names its first violated one); NULL: none */
  size_t written;           /* rows written so far */
  size_t at_edge;           /* rows whose envelope_max lies at a band edge */
  double edge_Hz;           /* the edge of the first of them */
  const eqtune_analysis *analysis;
} writer;

static void write_header(writer *w, const eqtune_problem *pb) {
  FILE *f = w->o.mem;
  const eqtune_sweep *sw = w->sweep;
  const size_t na = eqtune_sweep_axis_count(sw);
  size_t nat = eqtune_sweep_at_count(sw);
  if (nat > 64) nat = 64; /* the command refuses more (parse_list is bounded by the body) */
  const double *at = eqtune_sweep_at_points(sw);
  if (w->format == FORMAT_JSON) {
    json_init(&w->json, &w->o);
    json_begin_object(&w->json);
    json_key(&w->json, "variables");
    json_begin_array(&w->json);
    for (size_t a = 0; a < na; a++) json_string(&w->json, eqtune_sweep_axis_at(sw, a)->target);
    json_end_array(&w->json);
    if (w->objective) json_key_string(&w->json, "objective", w->objective);
    json_key(&w->json, "rows");
    json_begin_array_lines(&w->json);
    return;
  }
  const int csv = w->format == FORMAT_CSV;
  size_t c = 0;
  for (size_t a = 0; a < na; a++)
    w->cols[c++] = (record_column){eqtune_sweep_axis_at(sw, a)->target, "%.6g", 0, 12};
  /* the same names in the table and the CSV; the objective is "objective" (its kind in the
   * title line), so that it cannot take the name of another column (envelope_max) */
  static const record_column table_cols[] = {
      {"envelope_max", "%.6e", 0, 13}, {"peak1_frequency_Hz", "%.4f", 0, 9}, {"peak1", "%.6e", 0, 13},
      {"peak1_position_m", "%.3f", 0, 8}, {"peak2_frequency_Hz", "%.4f", 0, 9}, {"peak2", "%.6e", 0, 13},
      {"peak2_position_m", "%.3f", 0, 8}, {"feasible", NULL, 0, 8}};
  for (size_t k = 0; k < 8; k++) w->cols[c++] = table_cols[k];
  for (size_t k = 0; k < nat; k++) {
    char num[40];
    format_number(num, sizeof num, at[k]);
    snprintf(w->names[2 * k], sizeof w->names[0], "at_%s_max", num);
    snprintf(w->names[2 * k + 1], sizeof w->names[0], "at_%s_frequency_Hz", num);
    w->cols[c++] = (record_column){w->names[2 * k], "%.6e", 0, 13};
    w->cols[c++] = (record_column){w->names[2 * k + 1], "%.4f", 0, 9};
  }
  if (w->objective) w->cols[c++] = (record_column){"objective", "%.6e", 0, 13};
  if (w->cons) w->cols[c++] = (record_column){"violated", NULL, 1, 8};
  if (!csv) {
    const eqtune_quantity q = pb->analysis.quantity;
    fprintf(f, "# eqtune sweep %s: %zu rows (grid ", pb->path, eqtune_sweep_row_count(sw));
    for (size_t a = 0; a < na; a++)
      fprintf(f, "%s%zu", a ? " x " : "", eqtune_sweep_axis_at(sw, a)->count);
    fprintf(f, "); envelope %s [%s], peaks: frequency_Hz, value, position_m", eqtune_quantity_name(q),
            eqtune_quantity_unit(q));
    if (eqtune_sweep_has_constraints(sw))
      fputs("; feasible: the optimize constraints, violated: the first that fails", f);
    if (w->objective) fprintf(f, "; objective: %s", w->objective);
    fputc('\n', f);
  }
  record_begin(&w->table, &w->o, w->format, c, w->cols, 1);
}

static void write_rows(writer *w, size_t n, const eqtune_sweep_row *rows,
                       const eqtune_sweep_at *at) {
  const eqtune_sweep *sw = w->sweep;
  const size_t na = eqtune_sweep_axis_count(sw), nat = eqtune_sweep_at_count(sw);
  const double *xs = eqtune_sweep_at_points(sw);
  for (size_t i = 0; i < n; i++) {
    const eqtune_sweep_row *r = &rows[i];
    const eqtune_envelope_summary *res = &r->result;
    const eqtune_sweep_at *ra = nat ? &at[i * nat] : NULL;
    if (res->envelope_max_frequency_Hz == w->analysis->band_Hz[0] ||
        res->envelope_max_frequency_Hz == w->analysis->band_Hz[1]) {
      if (!w->at_edge) w->edge_Hz = res->envelope_max_frequency_Hz;
      w->at_edge++;
    }
    if (w->format == FORMAT_JSON) {
      json_writer *j = &w->json;
      json_begin_object(j);
      json_key(j, "values");
      json_numbers(j, na, r->values, 1);
      json_key_number(j, "envelope_max", res->envelope_max);
      json_write_peak_pair(j, res);
      json_key_bool(j, "feasible", r->feasible);
      if (w->objective) json_key_number(j, "objective", r->objective);
      if (w->cons) {
        json_key(j, "violated");
        if (r->violated_first >= 0) json_string(j, w->cons[r->violated_first].name);
        else json_null(j);
      }
      if (nat) {
        json_key(j, "at");
        json_begin_array(j);
        for (size_t k = 0; k < nat; k++) {
          json_begin_object(j);
          json_key_number(j, "x_m", xs[k]);
          json_key_number(j, "max", ra[k].max);
          json_key_number(j, "frequency_Hz", ra[k].frequency_Hz);
          json_end_object(j);
        }
        json_end_array(j);
      }
      json_end_object(j);
    } else {
      record_table *t = &w->table;
      for (size_t a = 0; a < na; a++) record_number(t, r->values[a]);
      record_number(t, res->envelope_max);
      const eqtune_peak *pk[2] = {res->has_peak1 ? &res->peak1 : NULL,
                                  res->has_peak2 ? &res->peak2 : NULL};
      for (int p = 0; p < 2; p++) {
        record_number(t, pk[p] ? pk[p]->frequency_Hz : NAN);
        record_number(t, pk[p] ? pk[p]->value : NAN);
        record_number(t, pk[p] ? pk[p]->position_m : NAN);
      }
      record_text(t, w->format == FORMAT_CSV ? (r->feasible ? "true" : "false")
                                             : (r->feasible ? "yes" : "no"));
      for (size_t k = 0; k < nat && k < 64; k++) {
        record_number(t, ra[k].max);
        record_number(t, ra[k].frequency_Hz);
      }
      if (w->objective) record_number(t, r->objective);
      if (w->cons) {
        char text[EQTUNE_CONSTRAINT_NAME_SIZE + 32] = "";
        if (r->violated_first >= 0)
          snprintf(text, sizeof text, r->violated_count > 1 ? "%s (and %zu more)" : "%s",
                   w->cons[r->violated_first].name, r->violated_count - 1);
        record_text(t, text);
      }
      record_end_row(t);
    }
    w->written++;
  }
}

static void write_footer(writer *w) {
  if (w->format == FORMAT_JSON) {
    json_end_array(&w->json);
    json_end_object(&w->json);
    json_finish(&w->json);
  } else {
    record_end(&w->table);
  }
}

/* ---- validation: everything before the first byte of output ------------------------------- */

/* The layout constraints of the optimize section, as optimize uses them (optimize_cmds.c). */
static eqtune_constraint_spec constraints_of(const eqtune_problem *pb) {
  const eqtune_optimize_spec *o = &pb->optimize;
  eqtune_constraint_spec c = eqtune_constraint_spec_default();
  c.min_gap_m = o->min_gap_m;
  c.balance_tolerance_m = o->balance_tolerance_m;
  c.total_mass_kg = o->total_mass_kg;
  c.keep_out_count = o->keep_out_count;
  c.keep_out_m = (const double (*)[2])o->keep_out_m;
  c.max_static_deflection_mm = o->max_static_deflection_mm;
  c.max_mount_stroke_mm = o->max_mount_stroke_mm;
  c.min_bending_frequency_Hz = o->min_bending_frequency_Hz;
  c.stroke_settings.track = pb->has_track ? &pb->track : NULL;
  c.stroke_settings.comfort = &pb->comfort;
  c.stroke_settings.strokes = 1;
  c.cases = pb->robust && pb->case_count > 1 ? &pb->robust_objective : NULL; /* in every case */
  return c;
}

struct sweep_job;
static void prepare_constraints(eqtune_constraint_spec *c, const eqtune_problem *pb,
                                const struct sweep_job *j);

typedef struct sweep_job {
  eqtune_sweep_axis axes[EQTUNE_SWEEP_MAX_AXES];
  size_t axis_count;
  double *at;
  size_t at_count;
  eqtune_sweep *sweep;
  int threads;              /* resolved */
  int has_objective;
  eqtune_objective_spec objective;
} sweep_job;

/* What every row's constraints share, computed once (eqtune_constraints_prepare on a design of
 * the axes' targets): the bending frequency when no axis moves or weighs a unit. */
static void prepare_constraints(eqtune_constraint_spec *c, const eqtune_problem *pb,
                                const struct sweep_job *j) {
  if (isnan(c->min_bending_frequency_Hz) || j->axis_count == 0) return;
  eqtune_variable_spec vars[EQTUNE_SWEEP_MAX_AXES];
  for (size_t a = 0; a < j->axis_count; a++) {
    snprintf(vars[a].target, sizeof vars[a].target, "%s", j->axes[a].target);
    /* only what the targets set matters here; the bounds are the axis' own values */
    double lo = j->axes[a].values[0], hi = lo;
    for (size_t k = 1; k < j->axes[a].count; k++) {
      lo = fmin(lo, j->axes[a].values[k]);
      hi = fmax(hi, j->axes[a].values[k]);
    }
    vars[a].min = lo;
    vars[a].max = hi > lo ? hi : lo * (1.0 + 1e-9) + 1e-9;
  }
  eqtune_design *d = NULL;
  eqtune_error err;
  if (eqtune_design_create(&pb->vehicle, j->axis_count, vars, &d, &err) != EQTUNE_OK) return;
  eqtune_constraints_prepare(c, d);
  eqtune_design_destroy(d);
}

static void job_free(sweep_job *j) {
  for (size_t a = 0; a < j->axis_count; a++) eqtune_sweep_axis_free(&j->axes[a]);
  free(j->at);
  eqtune_sweep_destroy(j->sweep);
}

static int prepare(session *s, sweep_job *j) {
  const cli_options *opt = &s->opt;
  const eqtune_problem *pb = s->problem;
  eqtune_error err;
  if (opt->vary_count == 0) {
    error_msg("eqtune sweep: no --vary given, expected at least one --vary TARGET=START:STOP:STEP "
              "(e.g. --vary eq1.position_m=13.5:20.5:0.5)");
    return EXIT_USAGE;
  }
  if (opt->vary_count > EQTUNE_SWEEP_MAX_AXES) {
    error_msg("eqtune sweep: --vary given %zu times, expected at most %d varied targets",
              opt->vary_count, EQTUNE_SWEEP_MAX_AXES);
    return EXIT_USAGE;
  }
  for (size_t a = 0; a < opt->vary_count; a++) {
    const eqtune_status st = eqtune_sweep_axis_parse(opt->varies[a], &j->axes[a], &err);
    if (st != EQTUNE_OK) {
      error_msg("eqtune sweep: --vary %s: %s", opt->varies[a], err.msg);
      return st == EQTUNE_ENOMEM ? EXIT_FAILURE_OTHER : EXIT_USAGE;
    }
    j->axis_count = a + 1;
  }
  if (opt->at) {
    const int rc = parse_list("sweep", "--at", opt->at, 0.0, pb->vehicle.body.length_m,
                              "positions on the body in m", &j->at, &j->at_count);
    if (rc) return rc;
    if (j->at_count > 64) {
      error_msg("eqtune sweep: --at: found %zu positions, expected at most 64", j->at_count);
      return EXIT_USAGE;
    }
  }
  eqtune_constraint_spec cons = constraints_of(pb);
  prepare_constraints(&cons, pb, j);
  eqtune_sweep_spec spec = eqtune_sweep_spec_default();
  spec.vehicle = &pb->vehicle;
  spec.analysis = &pb->analysis;
  spec.constraints = pb->optimize.present ? &cons : NULL;
  spec.axis_count = j->axis_count;
  spec.axes = j->axes;
  spec.at_count = j->at_count;
  spec.at_m = j->at;
  /* with an optimize section, the row's objective too (any kind of the objective table) */
  if (pb->optimize.present) {
    eqtune_optimizer_settings set;
    const int rc = opt_settings_from_problem(pb, &set);
    if (rc) return rc;
    j->objective = set.objective;
    j->has_objective = 1;
    spec.objective = &j->objective;
  }
  const eqtune_status st = eqtune_sweep_create(&spec, &j->sweep, &err);
  if (st != EQTUNE_OK) {
    error_msg("%s: eqtune sweep: --vary: %s", pb->path, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  {
    eqtune_objective_spec work;
    const int rc = check_work(s, j->has_objective ? opt_work_spec(&j->objective, spec.constraints, &work) : NULL,
                             robust_block_work(j->has_objective ? pb : NULL, (double)eqtune_sweep_row_count(j->sweep)),
                             robust_block_work_keys(j->has_objective ? pb : NULL, "--vary (the grid's points)"));
    if (rc) return rc;
  }
  j->threads = eqtune_sweep_threads((int)opt->threads);
  if (opt->threads != 1 && eqtune_sweep_threads(2) == 1 && !opt->quiet)
    fputs("eqtune: note: this eqtune was built without OpenMP: the sweep runs on one thread\n",
          stderr);
  return 0;
}

/* ---- the run ----------------------------------------------------------------------------- */

/* Where the rows go: stdout, or --output FILE through output.c's destination (a temporary file
 * renamed over FILE at the end, or a FIFO or device written in place). */
typedef output_dest destination;

static int open_destination(destination *d, const char *path) {
  char msg[1024];
  if (output_dest_open(d, path, msg, sizeof msg) != 0) {
    error_msg("%s", msg);
    return EXIT_FAILURE_OTHER;
  }
  /* a pipe or file gets big writes; a terminal keeps its line buffering */
  if (d->f == stdout && !isatty(STDOUT_FILENO)) setvbuf(stdout, NULL, _IOFBF, 1 << 16);
  return 0;
}

/* Finish: flush and, for a file, close and rename (ok) or close and remove (!ok). A failure
 * here is reported only when the caller had none to report already. Returns 0 or 1. */
static int close_destination(destination *d, int ok) {
  char msg[1024];
  if (!ok) {
    output_dest_abandon(d);
    return EXIT_FAILURE_OTHER;
  }
  if (output_dest_commit(d, msg, sizeof msg) != 0) {
    error_msg("%s", msg);
    return EXIT_FAILURE_OTHER;
  }
  return 0;
}

/* Compute rows [i0, i1) (the part a distributed run farms out). */
static eqtune_status compute_block(const sweep_job *j, size_t i0, size_t i1, eqtune_sweep_row *rows,
                                   eqtune_sweep_at *at, eqtune_error *err) {
  return eqtune_sweep_eval(j->sweep, i0, i1, j->threads, rows, at, err);
}

/* ---- many ranks (MPI, -DEQTUNE_MPI=ON) ----------------------------------------------------
 *
 * Under mpirun with N > 1 ranks every rank runs this command on the same arguments and builds
 * the same sweep (creation is deterministic, sweep.h). The grid is cut into blocks of B rows as
 * in the serial run, B taken from rank 0 (--threads 0 may resolve differently on each machine);
 * the blocks go round-robin: in round k, rank r computes block k·N + r (on its --threads
 * threads) and sends it to rank 0, which writes its own block and then receives and writes the
 * others in rank order, i.e. in grid order, through the writer of the serial run: the bytes are
 * the serial ones. After every round the ranks agree (one MPI_Allreduce) whether to go on, so a
 * failing row, a write error or a Ctrl-C on any rank stops all of them after the same round;
 * rank 0 keeps one block in memory, the others one each.
 *
 * Failures before the first row: every rank validates the same input and decides alike; the
 * ranks then compare their decisions (agree) so that one rank's different view (a problem file
 * missing on its machine, memory) stops all of them instead of leaving them waiting. Only rank
 * 0 prints (the other ranks' stderr is /dev/null, mpi_support.h); every rank exits with rank
 * 0's status. */

typedef struct {
  int rc;                   /* -1: ready, else the exit status this rank stopped with */
  int unused;               /* zeroed: the struct goes out as bytes */
  unsigned long long rows;  /* the grid size this rank built (0 if none) */
  unsigned long long block; /* rows per block this rank would use */
} rank_state;

/* Compare every rank's state; returns -1 when all are ready (and sets *block to rank 0's),
 * else the status to stop with, after rank 0 has said why when it was another rank's doing. */
static int agree(int rc, const sweep_job *j, size_t *block, const char *stage) {
  const int n = cli_mpi_size(), me = cli_mpi_rank();
  rank_state mine, *all = malloc((size_t)n * sizeof *all);
  if (!all) {
    /* this rank cannot take part in the decision; stopping alone would leave the rest waiting */
    error_msg("out of memory");
    cli_mpi_abort(EXIT_FAILURE_OTHER);
  }
  memset(&mine, 0, sizeof mine);
  mine.rc = rc;
  mine.rows = j->sweep ? eqtune_sweep_row_count(j->sweep) : 0;
  mine.block = *block;
  cli_mpi_allgather(&mine, all, sizeof mine);
  int out = all[0].rc;
  if (out < 0) {
    for (int r = 1; r < n && out < 0; r++) {
      if (all[r].rc >= 0) {
        out = all[r].rc;
        if (me == 0)
          error_msg("eqtune sweep: rank %d of %d stopped %s with exit status %d where rank 0 "
                    "went on (its messages are not shown): every rank must read the same "
                    "problem file (a path every machine sees; not '-': stdin reaches rank 0 "
                    "only) and have the memory for a block", r, n, stage, out);
      } else if (all[r].rows != all[0].rows) {
        out = EXIT_FAILURE_OTHER;
        if (me == 0)
          error_msg("eqtune sweep: rank %d of %d built a grid of %llu rows, rank 0 one of %llu: "
                    "the problem file differs between the machines", r, n, all[r].rows,
                    all[0].rows);
      }
    }
  }
  if (out < 0) *block = (size_t)all[0].block;
  free(all);
  return out;
}

/* What rank r sends rank 0 before each block: whether the block was computed, and if not why. */
typedef struct {
  eqtune_status status;
  eqtune_error err;
} block_header;

/* ---- the run ----------------------------------------------------------------------------- */

/* Buffers and destination of a run, set up before the first row (run_begin) so that a failure
 * there is known, on every rank, before anything is written. */
typedef struct {
  size_t block;             /* rows per block */
  eqtune_sweep_row *rows;   /* [block] */
  eqtune_sweep_at *at;      /* [block · at_count], NULL without --at */
  destination d;            /* rank 0 only */
  int open;                 /* d is open */
} run_state;

static void run_free(run_state *r) {
  free(r->rows);
  free(r->at);
  r->rows = NULL;
  r->at = NULL;
}

/* Allocate and open the destination (rank 0). Returns -1 when ready, else the exit status. */
static int run_begin(session *s, const sweep_job *j, run_state *r) {
  const size_t nat = eqtune_sweep_at_count(j->sweep);
  r->rows = malloc(r->block * sizeof *r->rows);
  r->at = nat ? malloc(r->block * nat * sizeof *r->at) : NULL;
  if (!r->rows || (nat && !r->at)) {
    run_free(r);
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  cli_install_stop_handlers(); /* before the temporary file exists: a Ctrl-C must not leave it behind */
  if (cli_mpi_rank() == 0) {
    const int rc = open_destination(&r->d, s->opt.output_path);
    if (rc) {
      run_free(r);
      return rc;
    }
    r->open = 1;
  }
  return -1;
}

/* Abandon a run that run_begin readied (another rank failed): no output, no file. */
static void run_abandon(run_state *r) {
  if (r->open) close_destination(&r->d, 0);
  r->open = 0;
  run_free(r);
}

/* The band-edge rule (docs/model.md), once for the whole grid: how many rows have envelope_max at
 * a band edge, with the remedy computed for the vehicle as given; not for a comfort objective. */
static void edge_warning(const session *s, const sweep_job *j, const writer *w, size_t total) {
  const eqtune_objective_kind_info *k = j->has_objective ? eqtune_objective_kind_info_of(j->objective.kind) : NULL;
  if (k && (k->needs & EQTUNE_NEEDS_COMFORT)) return;
  eqtune_envelope_summary r;
  memset(&r, 0, sizeof r);
  r.envelope_max_frequency_Hz = w->edge_Hz;
  band_edge_finding edge;
  band_edge_find(s->model, s->ws, w->analysis, &r, &edge);
  edge.value = NAN; /* many rows: no one value */
  char sentence[WARNING_SIZE - 48], msg[WARNING_SIZE];
  band_edge_sentence(&edge, w->analysis, j->has_objective ? &j->objective : NULL, sentence, sizeof sentence);
  snprintf(msg, sizeof msg, "in %zu of %zu rows %s", w->at_edge, total, sentence);
  print_warnings(s->problem->path, 1, &msg);
}

static int run(session *s, const sweep_job *j, run_state *r) {
  const eqtune_sweep *sw = j->sweep;
  const size_t total = eqtune_sweep_row_count(sw);
  const size_t nat = eqtune_sweep_at_count(sw);
  const size_t block = r->block;
  const size_t nblocks = total / block + (total % block != 0);
  const int n_ranks = cli_mpi_size(), me = cli_mpi_rank();
  destination *d = &r->d;
  writer w;
  memset(&w, 0, sizeof w);
  const int show = me == 0 && !s->opt.quiet && isatty(STDERR_FILENO);
  if (me == 0) {
    w.o.mem = d->f;
    w.format = s->opt.format;
    w.sweep = sw;
    w.objective = j->has_objective ? eqtune_objective_kind_name(j->objective.kind) : NULL;
    w.analysis = &s->problem->analysis;
    if (eqtune_sweep_has_constraints(sw)) {
      /* the names of the constraints, from the problem's vehicle (a name does not depend on
       * where the units are) */
      const eqtune_problem *pb = s->problem;
      const eqtune_constraint_spec cons = constraints_of(pb);
      const size_t nc = eqtune_constraint_count(&cons, pb->vehicle.equipment_count);
      w.cons = calloc(nc ? nc : 1, sizeof *w.cons);
      if (w.cons) eqtune_constraints_eval(&cons, &pb->vehicle, w.cons);
    }
    s->progress.what = "sweep, row";
    clock_gettime(CLOCK_MONOTONIC, &s->progress.start);
    write_header(&w, s->problem);
  }
  int ok = 1;
  for (size_t round = 0; round * (size_t)n_ranks < nblocks; round++) {
    /* this rank's block of the round */
    const size_t b = round * (size_t)n_ranks + (size_t)me;
    block_header mine;
    memset(&mine, 0, sizeof mine);
    if (b < nblocks) {
      const size_t i0 = b * block, i1 = total - i0 < block ? total : i0 + block;
      mine.status = compute_block(j, i0, i1, r->rows, r->at, &mine.err);
      if (me > 0) {
        cli_mpi_send(0, &mine, sizeof mine);
        if (mine.status == EQTUNE_OK) {
          cli_mpi_send(0, r->rows, (i1 - i0) * sizeof *r->rows);
          if (nat) cli_mpi_send(0, r->at, (i1 - i0) * nat * sizeof *r->at);
        }
      }
    }
    if (me == 0) {
      /* the round's blocks in grid order: rank 0's own, then those of ranks 1, 2, ...; all
       * of them are received even after a failure, so that no rank waits in a send */
      for (int q = 0; q < n_ranks && round * (size_t)n_ranks + (size_t)q < nblocks; q++) {
        const size_t i0 = (round * (size_t)n_ranks + (size_t)q) * block;
        const size_t i1 = total - i0 < block ? total : i0 + block;
        block_header h = mine;
        if (q > 0) {
          cli_mpi_recv(q, &h, sizeof h);
          if (h.status == EQTUNE_OK) {
            cli_mpi_recv(q, r->rows, (i1 - i0) * sizeof *r->rows);
            if (nat) cli_mpi_recv(q, r->at, (i1 - i0) * nat * sizeof *r->at);
          }
        }
        if (!ok) continue;
        if (h.status != EQTUNE_OK) {
          progress_end(&s->progress);
          error_msg("%s: %s%s", s->problem->path, h.err.msg,
                    d->path ? "" : " (the output on standard output is incomplete)");
          ok = 0;
          continue;
        }
        write_rows(&w, i1 - i0, r->rows, r->at);
        if (ferror(d->f)) {
          progress_end(&s->progress);
          if (d->path) error_msg("%s: cannot write: %s", d->path, strerror(errno));
          else error_msg("cannot write to standard output: %s", strerror(errno));
          ok = 0;
          continue;
        }
        if (show) progress_cb(&s->progress, i1, total);
      }
    }
    /* go on only if every rank can: a failure on rank 0 or a Ctrl-C on any rank stops all */
    const int stop = cli_mpi_max(!ok || cli_stop_requested);
    if (stop && ok && me == 0 && w.written < total) {
      progress_end(&s->progress);
      if (d->path)
        error_msg("sweep interrupted after %zu of %zu rows: %s not written", w.written, total,
                  d->path);
      else
        error_msg("sweep interrupted after %zu of %zu rows: the output on standard output is "
                  "incomplete", w.written, total);
      ok = 0;
    }
    if (stop) break;
  }
  int rc = 0;
  if (me == 0) {
    if (ok) {
      write_footer(&w);
      progress_end(&s->progress);
    }
    rc = close_destination(d, ok);
    r->open = 0;
    if (ok && rc == 0 && w.at_edge) edge_warning(s, j, &w, total);
  } else {
    rc = ok ? 0 : EXIT_FAILURE_OTHER; /* not used: every rank exits with rank 0's status */
  }
  free(w.cons);
  run_free(r);
  return rc;
}

int cmd_sweep(int argc, char **argv) {
  session s;
  const int distributed = cli_mpi_size() > 1;
  int rc = session_begin(&s, argc, argv, &sweep_info, NULL);
  sweep_job j;
  memset(&j, 0, sizeof j);
  if (rc < 0) {
    rc = prepare(&s, &j);
    if (rc == 0) rc = -1;
  }
  run_state r;
  memset(&r, 0, sizeof r);
  r.block = ROWS_PER_THREAD * (size_t)(j.threads > 0 ? j.threads : 1);
  if (distributed) rc = agree(rc, &j, &r.block, "validating the input");
  if (rc < 0) rc = run_begin(&s, &j, &r);
  if (distributed) {
    const int was = rc;
    rc = agree(rc, &j, &r.block, "setting up its block buffers");
    if (was < 0 && rc >= 0) run_abandon(&r);
  }
  if (rc < 0) rc = run(&s, &j, &r);
  job_free(&j);
  session_end(&s);
  return rc;
}
