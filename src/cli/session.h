/* The set-up every command shares: options, the problem, progress, output. */
#ifndef EQTUNE_CLI_SESSION_H
#define EQTUNE_CLI_SESSION_H

#include <signal.h>
#include <stdio.h>
#include <time.h>

#include "cli/band_edge.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/output.h"
#include "cli/record.h"
#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "eqtune/objective.h"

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
/* --threads N: an integer in [min, max], and threads_given set. */
int option_threads(const cli_option *opt, const char *command, const char *value, cli_options *o);
/* Parse "a,b,c" into a new array within [lo, hi]; EXIT_USAGE with a message on failure. */
int parse_list(const char *command, const char *option, const char *text, double lo, double hi,
               const char *what, double **out, size_t *n_out);
double elapsed_s(const struct timespec *t0);
int progress_cb(void *user, size_t done, size_t total);
void progress_end(progress_state *p);
/* Frees what the session holds; a second call does nothing. */
void session_end(session *s);
/* Parse options (`own`: the command's own options struct, its defaults set, or NULL), load and
 * validate the problem, build the model and the envelope workspace. Returns -1 to go on, else
 * the exit status (after --help or an error; the session is then ended already: session_end may
 * still be called). */
int session_begin(session *s, int argc, char **argv, const command_info *ci, void *own);
/* Refuse, before computing, work estimated beyond --max-work (default half an hour on one
 * core): `evaluations` evaluations of the problem's design (with the comfort indices when
 * `comfort`, a spec with track and comfort settings, is given). More than one: one evaluation is
 * timed and multiplied; one: counted from the grid, the points and the units (an upper
 * estimate). `keys` names what sets the count ("optimize.algorithm.max_evaluations"). Returns 0
 * or EXIT_USAGE after a message naming the keys, the estimate, its basis and how to raise the
 * limit. Under mpirun only rank 0 judges (the others return 0): the commands that run on every
 * rank then agree on rank 0's status. */
int check_work(const session *s, const eqtune_objective_spec *comfort, double evaluations, const char *keys);
int finish(session *s, output *o);
int compute_failed(session *s, output *o, const eqtune_error *err);
/* The frequencies of --freq, or the band grid. */
int frequencies(session *s, double **f, size_t *n);
double phase_deg(double re, double im);
/* A peak as {"frequency_Hz", "value", "position_m", "prominence"}. */
void json_write_peak(json_writer *w, const eqtune_peak *p);
/* "peak1": {...}|null, "peak2": {...}|null of an evaluation. */
void json_write_peak_pair(json_writer *w, const eqtune_envelope_summary *r);
/* Warnings about an evaluation that an engineer must see (interface spec §1): envelope_max at a
 * band edge (`edge`, band_edge.h: set by a resonance outside the band; with its remedy; not for a
 * comfort `objective`; objective NULL: none in use), and a kept peak that is not peak1/peak2 but
 * higher than one of them (the prominence ranking passed it over). Writes up to `max` sentences
 * into warnings[i] and returns how many. */
enum { WARNING_SIZE = 480 };
size_t envelope_warnings(const eqtune_analysis *an, const eqtune_envelope_summary *r,
                         const eqtune_peak *peaks, const band_edge_finding *edge,
                         const eqtune_objective_spec *objective, char (*warnings)[WARNING_SIZE],
                         size_t max);
/* Each warning on stderr ("eqtune: warning: ...") and as the JSON key "warnings". */
void print_warnings(const char *path, size_t n, char (*warnings)[WARNING_SIZE]);
void json_write_warnings(json_writer *w, size_t n, char (*warnings)[WARNING_SIZE]);
/* "peak1", "peak2" or "" for one of the listed peaks of r. */
const char *peak_label(const eqtune_envelope_summary *r, const eqtune_peak *p);

#endif
