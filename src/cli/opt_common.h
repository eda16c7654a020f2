/* What the optimisation commands (optimize, tune, pareto, whatif) share: the settings taken
 * from the problem's optimize section, the design variables, progress on a terminal, the
 * search itself, the --report, and the pieces of their documents (designs, peaks, constraint
 * slacks) in JSON and as records. */
#ifndef EQTUNE_CLI_OPT_COMMON_H
#define EQTUNE_CLI_OPT_COMMON_H

#include "cli/mpi_support.h"
#include "cli/record.h"
#include "cli/report.h"
#include "cli/robust_block.h"
#include "cli/session.h"
#include "eqtune/modes.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"

typedef struct {
  progress_state *state;
  long max_evaluations;
  const char *what;
} opt_progress;

typedef struct {
  session s;
  eqtune_design *design;
  eqtune_optimizer_settings set;
  opt_progress progress;
  command_info info;  /* the command's, with the shared notes (opt_notes) */
  char help[4096];
  /* under mpirun, a robust problem's share of this rank (opt_begin: every robust evaluation of
   * the search spreads its samples over the ranks) and the stop the ranks agree on */
  eqtune_robust_share mpi_share;
  cli_mpi_agreed_stop mpi_stop;
} opt_session;

/* The options optimize, tune and pareto share (after their own in their tables). */
extern const cli_option opt_report_option, opt_threads_option;
/* The notes of their --help: the algorithms, and the objectives listed from the objective
 * table. Writes into buf. */
const char *opt_notes(char *buf, size_t size);

/* Settings from the problem's optimize section (objective from the objective table). Returns 0
 * or EXIT_USAGE after a message. */
int opt_settings_from_problem(const eqtune_problem *pb, eqtune_optimizer_settings *s);
/* `f` when its kind needs the comfort indices (and it has a track), else NULL: what check_work
 * evaluates. */
const eqtune_objective_spec *opt_comfort_spec(const eqtune_objective_spec *f);
/* What one evaluation of a search or sweep computes beyond the envelope, for check_work: the
 * objective's comfort pass (opt_comfort_spec; with the strokes when `cons` has a
 * max_mount_stroke_mm limit, one pass for both), else the stroke pass of that limit, else NULL.
 * `buf` holds the spec returned. */
const eqtune_objective_spec *opt_work_spec(const eqtune_objective_spec *f, const eqtune_constraint_spec *cons,
                                           eqtune_objective_spec *buf);

/* session_begin (the command's --help gets the shared notes of opt_notes), then the
 * settings and the design of the optimize section: every variable, or with frequencies_only
 * the frequency_Hz ones (tune; none given: one shared frequency of every elastic unit,
 * 2-20 Hz). `own`: the command's own options (session_begin). Installs the stop handlers.
 * Returns -1 to go on; else the status, after opt_end. */
int opt_begin(opt_session *os, int argc, char **argv, const command_info *ci, int frequencies_only, void *own);
void opt_end(opt_session *os);
/* Progress for the search on a terminal (unless --quiet). */
void opt_progress_install(opt_session *os, eqtune_optimizer_settings *set, const char *what);

/* Run the search of os->design; exit status 2 if NLopt refuses the algorithm, 1 on another
 * failure (after a message), else 0. */
int opt_run_search(opt_session *os, const eqtune_optimizer_settings *set,
                   eqtune_optimizer_outcome *out);

/* The precheck of the layout constraints (eqtune_constraints_precheck, sentences into
 * conflicts[size], their number into *n_conflicts), then the search; when the precheck finds a
 * conflict no design can resolve, only the start design is evaluated (it is still reported,
 * with its violations). Returns as opt_run_search. */
int opt_precheck_and_search(opt_session *os, char *conflicts, size_t size, size_t *n_conflicts,
                            eqtune_optimizer_outcome *out);

/* --report DIR for a before/after pair (x_after NULL: after = before), with pareto.svg when
 * `front` is given (its objectives named by names[2]); json is the command's JSON document and
 * doc the same as values (report.h); 0 or EXIT_FAILURE_OTHER. */
int opt_report(opt_session *os, const double *x_after, const char *json, const report_doc *doc,
               const eqtune_pareto_front *front, const char *const *names);
/* The same for pareto: shown[front->count] marks the designs of the front table (NULL: all),
 * knee and chosen are 0-based indices into the front (the report's "after" is `chosen`). */
int opt_report_front(opt_session *os, const double *x_after, const char *json,
                     const report_doc *doc, const eqtune_pareto_front *front, const char *const *names,
                     const int *shown, size_t knee, size_t chosen);

/* Every kept peak of design x (a new array, free it) and its warnings (envelope_warnings):
 * optimize, tune and whatif list them for the reported design. Returns 0 or EXIT_FAILURE_OTHER
 * after a message. */
typedef struct {
  eqtune_peak *peaks;
  size_t count;
  char warnings[8][WARNING_SIZE];
  size_t warning_count;
  band_edge_finding edge; /* envelope_max at a band edge, and the remedy */
} opt_design_peaks;
/* `objective`: the one in use (the band-edge warning is not given for a comfort kind). */
int opt_design_peaks_of(const eqtune_vehicle *vehicle, const eqtune_analysis *an,
                        const eqtune_objective_spec *objective, const char *path, opt_design_peaks *out);
void opt_design_peaks_free(opt_design_peaks *p);
/* "peaks": [...] and "warnings": [...] */
void json_write_design_peaks(json_writer *w, const opt_design_peaks *p);
/* What optimize and tune both report after their own keys: "constraints", "violated",
 * "conflicts" (NULL: none), the design's "peaks" and "warnings", the "start" point, and the
 * "mounts" as given and at the best design (json_write_mounts). */
void json_write_search_tail(json_writer *w, const eqtune_design *d, const eqtune_optimizer_outcome *out,
                            const char *conflicts, const opt_design_peaks *peaks);
/* The peaks as a table for people (peak1/peak2 labelled); the warnings are the caller's to
 * print on stderr (print_warnings), once. */
void table_design_peaks(output *o, const opt_design_peaks *p, const eqtune_envelope_summary *r);

/* The same for design x of os->design (the vehicle it produces). */
int opt_design_peaks_at(const opt_session *os, const double *x, opt_design_peaks *out);

/* JSON pieces. */
/* The interface spec's keys of an optimisation result, in its order: "objective", "value",
 * "design", "envelope_max", "peak1", "peak2", "feasible", "evaluations", then "interrupted";
 * the caller adds its own keys. */
void json_write_outcome_head(json_writer *w, const char *objective, const eqtune_design *d,
                             const eqtune_optimizer_outcome *out, int feasible);
void json_write_design(json_writer *w, const eqtune_design *d, const double *x);
/* "envelope_max", "peak1", "peak2" of an evaluation (keys and values). */
void json_write_peaks_of(json_writer *w, const eqtune_envelope_summary *r);
/* {"value", "design", envelope_max/peak1/peak2, "feasible"} */
void json_write_point(json_writer *w, const eqtune_design *d, const eqtune_design_point *p);
/* [{"name", "slack", "unit", "satisfied"}, ...] */
void json_write_constraints(json_writer *w, size_t n, const eqtune_constraint_value *c);
/* ["name", ...] of the violated constraints */
void json_write_violated(json_writer *w, size_t n, const eqtune_constraint_value *c);

/* Table lines for people. */
void table_peak_line(FILE *m, const char *label, const eqtune_envelope_summary *r);
/* The constraint slacks as an aligned table (record writer). */
void table_constraints(output *o, size_t n, const eqtune_constraint_value *c);

/* The mounts of the elastic units of two vehicles with the same units (before: as given,
 * after: as changed or optimised), both forms of each: the frequency f and the stiffness k
 * (eqtune_equipment_mount_values), and which of them the unit states. A unit rigid on one
 * side has empty cells there; no elastic unit on either side: nothing is written. The column
 * heads name the sides ("as given", "tuned"). */
void table_mounts(output *o, const eqtune_vehicle *before, const eqtune_vehicle *after,
                  const char *before_name, const char *after_name);
/* "mounts": [{"unit", "before": {"stated": "frequency_Hz"|"stiffness_N_m", "frequency_Hz",
 * "stiffness_N_m", "damping_ratio", "damping_Ns_m"}|null, "after": {...}|null}, ...], one
 * entry per unit elastic on either side (null on a side where it is rigid). */
void json_write_mounts(json_writer *w, const eqtune_vehicle *before, const eqtune_vehicle *after);
/* The vehicle design x of d produces, its units in *equipment (free it); 0 or
 * EXIT_FAILURE_OTHER (out of memory, after a message). */
int opt_vehicle_at(const eqtune_design *d, const double *x, eqtune_vehicle *v,
                   eqtune_equipment **equipment);
/* table_mounts of the base of d (as given) and design x (named after_name). */
int table_mounts_at(output *o, const eqtune_design *d, const double *x, const char *after_name);
/* The tuned-absorber estimate of every elastic unit of design x (src/cli/fixed_point.c):
 * eqtune_fixed_point_estimate on the vehicle x produces, shown beside tune's and optimize's
 * recommendation. */
typedef struct {
  int computed;
  size_t count;                /* the vehicle's equipment count */
  eqtune_vehicle vehicle;      /* the design's */
  eqtune_equipment *equipment; /* [count] */
  eqtune_fixed_point *estimate;/* [count], set for the elastic units */
} opt_fixed_points;
/* 1 if a variable sets a frequency (then optimize shows the estimate). */
int opt_design_varies_frequency(const eqtune_design *d);
/* 0, or EXIT_FAILURE_OTHER after a message. */
int opt_fixed_points_at(const opt_session *os, const double *x, opt_fixed_points *out);
void opt_fixed_points_free(opt_fixed_points *fp);
/* "fixed_point": {"NAME": {"mass_ratio", "frequency_Hz", "damping_ratio", "bending_Hz",
 * "modal_mass_kg", "recommended_frequency_Hz", "frequency_difference_percent",
 * "recommended_damping_ratio", "damping_difference_percent"}, ...} */
void json_write_fixed_points(json_writer *w, const opt_fixed_points *fp);
/* The same as a table for people. */
void table_fixed_points(output *o, const opt_fixed_points *fp);

/* One line on stderr naming the violated constraints of `c` ("" when none). */
void opt_say_violated(const char *path, const char *what, size_t n, const eqtune_constraint_value *c);

/* The search of optimize and tune and what both report of it. */
typedef struct {
  const char *path;           /* the problem's */
  eqtune_optimizer_outcome out;
  char conflicts[2048];       /* the layout conflicts no design can resolve ("" when none) */
  size_t n_conflicts;
  int feasible;               /* the best design satisfies the constraints, and no conflict */
  const char *objective;      /* the objective's name */
  opt_design_peaks peaks;     /* every kept peak of the best design, and its warnings */
  opt_fixed_points fixed_points;
  int by_edge;                /* the optimum is set by the band edge: no recommendation */
  char edge_note[WARNING_SIZE];
  robust_block robust;        /* optimize.robust: the best design's robust values */
} opt_searched;
/* opt_precheck_and_search, then the best design's peaks and the band-edge rule
 * (docs/model.md). 0 or the exit status. */
int opt_search_and_judge(opt_session *os, opt_searched *r);
void opt_searched_free(opt_searched *r);
/* "band_edge": the note or null; "algorithm": the stages, or "not run (conflicts)" */
void json_write_band_edge(json_writer *w, const opt_searched *r);
void json_write_algorithm(json_writer *w, const opt_searched *r);
/* The exit tail's message when no design is feasible: the conflicts, or the violated
 * constraints of the best design (`what` names it). */
void opt_say_infeasible(const char *path, const opt_searched *r, const char *what);
/* --report DIR of the best design (opt_emit's report). */
int opt_report_best(opt_session *os, const char *json, const report_doc *doc, const void *searched);

/* What an optimisation command (optimize, tune, pareto, whatif) reports, described once: its
 * result, how its JSON object's keys and its CSV or table are written from it, its report, and
 * what its exit status depends on. opt_emit_result renders it. */
typedef struct {
  const void *result; /* the command's own result, passed to every function below */
  /* the keys of the JSON document's one object (opened and closed by opt_emit_result) */
  void (*json_keys)(json_writer *w, const void *result);
  /* the CSV (format FORMAT_CSV) or the table for people; 0 or an exit status */
  int (*records)(output *o, output_format format, const void *result);
  /* --report DIR from the JSON written, and the same document as values (NULL without
   * --report); NULL: no report; 0 or an exit status */
  int (*report)(opt_session *os, const char *json, const report_doc *doc, const void *result);
  /* warnings on stderr once the output is written (print_warnings) */
  size_t warning_count;
  char (*warnings)[WARNING_SIZE];
  /* the exit tail: interrupted -> "PATH: interrupted[ after N evaluations]: NOTE", status 1;
   * else infeasible -> say_infeasible's message, status 3 */
  int interrupted;
  int count_evaluations; /* say " after N evaluations" */
  size_t evaluations;
  const char *interrupted_note;
  int infeasible;
  void (*say_infeasible)(const char *path, const void *result);
  /* optimize.robust (NULL, or not present: nothing): the reported design's "robust" member,
   * after the command's keys, and its line at the end of the table */
  const robust_block *robust;
} opt_emit;
/* The description of optimize's and tune's result: `result` begins with the opt_searched r,
 * reported with its best design's report, peak warnings, interruption and feasibility. */
opt_emit opt_emit_of_search(const opt_searched *r, const void *result,
                            void (*json_keys)(json_writer *, const void *),
                            int (*records)(output *, output_format, const void *), const char *interrupted_note,
                            void (*say_infeasible)(const char *, const void *));
/* The JSON document (always built: it is also the report's result.json); stdout or --output
 * gets it, or the CSV or table; then the report, the warnings and the exit tail. Returns the
 * exit status. */
int opt_emit_result(opt_session *os, const opt_emit *e);

#endif
