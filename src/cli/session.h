/* The set-up every command shares: options, the problem, progress, output. */
#ifndef EQTUNE_CLI_SESSION_H
#define EQTUNE_CLI_SESSION_H

#include <signal.h>
#include <stdio.h>
#include <time.h>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/record.h"
#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "eqtune/objective.h"

enum { OPT_AT = 1000, OPT_FREQ, OPT_COUNT, OPT_COMPONENTS, OPT_QUIET, OPT_MAX_HZ, OPT_REPORT, OPT_OPTIMIZE,
       OPT_VARY, OPT_THREADS, OPT_MAX_WORK };

/* Options beyond command_info's allow_* flags, passed to parse_options_ext/session_begin_ext as
 * a bit set (a new command_info field would leave every existing positional initializer one
 * short: -Wmissing-field-initializers). */
enum { ALLOW_VARY = 1u << 0, ALLOW_THREADS = 1u << 1 };

typedef struct {
  const char *command;
  const char *problem;
  const char **sets;
  size_t set_count;
  output_format format;
  const char *output_path;
  const char *at;
  const char *freq;
  long count;
  double max_Hz;
  int components;
  int quiet;
  const char *report_dir; /* --report DIR */
  int optimize;           /* whatif --optimize */
  const char **varies;    /* --vary TARGET=VALUES as given, in order (sweep) */
  size_t vary_count;
  long threads;           /* --threads N (sweep): default 1; 0 = every processor */
  int threads_given;      /* --threads was on the command line */
  double max_work_s;      /* --max-work SECONDS: refuse estimated work beyond this (default 1800) */
} cli_options;

typedef struct {
  const char *name;
  const char *usage; /* after "eqtune NAME PROBLEM.cfg" */
  const char *description;
  const char *extra_help;
  int allow_at, allow_freq, allow_count, allow_components, allow_report, allow_optimize;
} command_info;

typedef struct {
  const char *what;
  struct timespec start;
  int shown;
} progress_state;

typedef struct {
  cli_options opt;
  eqtune_problem *problem;
  eqtune_model *model;
  eqtune_envelope_ws *ws;
  progress_state progress;
} session;

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
void error_msg(const char *fmt, ...);

/* Ctrl-C (SIGINT), SIGTERM and SIGHUP set cli_stop_requested: the long commands (optimize,
 * tune, pareto, whatif --optimize, sweep) stop cleanly, report what they have and exit 1; a
 * second such signal removes any temporary output file and kills at once. The flag and the
 * table of temporary file names (output.h) are the CLI's only global state: a signal handler
 * can reach nothing else. */
extern volatile sig_atomic_t cli_stop_requested;
void cli_install_stop_handlers(void);
void print_help(FILE *f, const command_info *ci);
/* 0 on success, EXIT_USAGE after printing a message; *done set after --help. */
int parse_options(int argc, char **argv, const command_info *ci, cli_options *o, int *done);
/* The same, also accepting the options of `extra` (ALLOW_VARY, ALLOW_THREADS). */
int parse_options_ext(int argc, char **argv, const command_info *ci, unsigned extra,
                      cli_options *o, int *done);
/* Parse "a,b,c" into a new array within [lo, hi]; EXIT_USAGE with a message on failure. */
int parse_list(const char *command, const char *option, const char *text, double lo, double hi,
               const char *what, double **out, size_t *n_out);
double elapsed_s(const struct timespec *t0);
int progress_cb(void *user, size_t done, size_t total);
void progress_end(progress_state *p);
void session_end(session *s);
/* Parse options, load and validate the problem, build the model and the envelope workspace.
 * Returns -1 to go on, else the exit status (after --help or an error). */
int session_begin(session *s, int argc, char **argv, const command_info *ci);
/* The same, with parse_options_ext's `extra` options. */
int session_begin_ext(session *s, int argc, char **argv, const command_info *ci, unsigned extra);
/* Refuse, before computing, work estimated beyond --max-work (default half an hour on one
 * core): `evaluations` evaluations of the problem's design (with the comfort indices when
 * `comfort`, a spec with track and comfort settings, is given). More than one: one evaluation is
 * timed and multiplied; one: counted from the grid, the points and the units (an upper
 * estimate). `keys` names what sets the count ("optimize.algorithm.max_evaluations"). Returns 0
 * or EXIT_USAGE after a message naming the keys, the estimate, its basis and how to raise the
 * limit. */
int check_work(const session *s, const eqtune_objective_spec *comfort, double evaluations, const char *keys);
int finish(session *s, output *o);
int compute_failed(session *s, output *o, const eqtune_error *err);
const char *quantity_unit(eqtune_quantity q);
/* The frequencies of --freq, or the band grid. */
int frequencies(session *s, double **f, size_t *n);
double phase_deg(double re, double im);
/* A peak as {"frequency_Hz", "value", "position_m", "prominence"}. */
void json_write_peak(json_writer *w, const eqtune_peak *p);
/* "peak1": {...}|null, "peak2": {...}|null of an evaluation. */
void json_write_peak_pair(json_writer *w, const eqtune_objective_result *r);
/* Warnings about an evaluation that an engineer must see (interface spec §1): envelope_max at a
 * band edge (set by a resonance outside the band), and a kept peak that is not peak1/peak2 but
 * higher than one of them (the prominence ranking passed it over). Writes up to `max` sentences
 * into warnings[i] and returns how many. */
enum { WARNING_SIZE = 320 };
size_t envelope_warnings(const eqtune_analysis *an, const eqtune_objective_result *r,
                         const eqtune_peak *peaks, char (*warnings)[WARNING_SIZE], size_t max);
/* Each warning on stderr ("eqtune: warning: ...") and as the JSON key "warnings". */
void print_warnings(const char *path, size_t n, char (*warnings)[WARNING_SIZE]);
void json_write_warnings(json_writer *w, size_t n, char (*warnings)[WARNING_SIZE]);
/* "peak1", "peak2" or "" for one of the listed peaks of r. */
const char *peak_label(const eqtune_objective_result *r, const eqtune_peak *p);

#endif
