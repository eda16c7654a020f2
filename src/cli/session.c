/* What every command shares: option parsing, loading the problem, progress on a terminal,
 * and the output document (session.h). */
#define _POSIX_C_SOURCE 200809L
#include "cli/session.h"
#include "cli/mpi_support.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli/output.h"
#include "eqtune/config.h"
#include "eqtune/envelope.h"
#include "eqtune/objective.h"
#include "eqtune/solver.h"
#include "util/format.h"
#include "util/names.h"
#include "objective/objective_internal.h"

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
void error_msg(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("eqtune: error: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

/* ---- options shared by the commands -------------------------------------------------- */

volatile sig_atomic_t cli_stop_requested = 0;

/* SIGINT, SIGTERM and SIGHUP (the terminal gone) ask the long commands to stop after the current
 * block or evaluation; they then remove their temporary --output file and exit 1. A second such
 * signal means "now": the temporaries are removed here (output_remove_temporaries is
 * async-signal-safe) and the process dies of the signal, as it would have without a handler. */
static void on_stop_signal(int sig) {
  if (cli_stop_requested) {
    output_remove_temporaries();
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  cli_stop_requested = 1;
}

void cli_install_stop_handlers(void) {
  static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESTART; /* a write under way when the signal comes must not fail with EINTR */
  sigemptyset(&sa.sa_mask);
  for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) sigaddset(&sa.sa_mask, sigs[i]);
  for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
    struct sigaction old;
    /* a signal ignored by whoever started us (nohup: SIGHUP) stays ignored */
    if (sigaction(sigs[i], NULL, &old) == 0 && !(old.sa_flags & SA_SIGINFO) &&
        old.sa_handler == SIG_IGN)
      continue;
    sigaction(sigs[i], &sa, NULL);
  }
}

int option_threads(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  const int rc = option_integer(opt, command, value, o);
  if (rc == 0) o->threads_given = 1;
  return rc;
}

/* Parse "a,b,c" into a new array; EXIT_USAGE with a message on failure. */
int parse_list(const char *command, const char *option, const char *text, double lo,
                      double hi, const char *what, double **out, size_t *n_out) {
  size_t cap = 1;
  for (const char *p = text; *p; p++) cap += *p == ',';
  double *v = malloc(cap * sizeof *v);
  if (!v) {
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  size_t n = 0;
  const char *p = text;
  for (;;) {
    char *end;
    errno = 0;
    const double x = strtod(p, &end);
    const char *stop = strchr(p, ',');
    const size_t len = stop ? (size_t)(stop - p) : strlen(p);
    if (end == p || (size_t)(end - p) != len || errno == ERANGE || !isfinite(x)) {
      error_msg("eqtune %s: %s: found '%.*s', expected a comma-separated list of numbers (%s)",
                command, option, (int)len, p, what);
      free(v);
      return EXIT_USAGE;
    }
    if (!(x >= lo && x <= hi)) {
      error_msg("eqtune %s: %s: found %g, expected %s (%g to %g)", command, option, x, what, lo,
                hi);
      free(v);
      return EXIT_USAGE;
    }
    v[n++] = x;
    if (!stop) break;
    p = stop + 1;
  }
  *out = v;
  *n_out = n;
  return 0;
}

/* ---- progress on a terminal ---------------------------------------------------------- */

double elapsed_s(const struct timespec *t0) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)(t.tv_sec - t0->tv_sec) + 1e-9 * (double)(t.tv_nsec - t0->tv_nsec);
}

int progress_cb(void *user, size_t done, size_t total) {
  progress_state *p = user;
  const double t = elapsed_s(&p->start);
  if (t < 0.5) return 0; /* short runs stay silent */
  const double eta = done ? t * (double)(total - done) / (double)done : 0.0;
  fprintf(stderr, "\reqtune: %s %zu/%zu, %.1f s elapsed, %.1f s left   ", p->what, done, total, t,
          eta);
  p->shown = 1;
  return 0;
}

void progress_end(progress_state *p) {
  if (p->shown) fputs("\r\033[K", stderr);
}

/* ---- the shared set-up ------------------------------------------------------------------ */

/* The directory part of a path ("." for a bare name). */
static void dir_of(const char *path, char *dir, size_t size) {
  const char *slash = strrchr(path, '/');
  if (!slash) snprintf(dir, size, ".");
  else if (slash == path) snprintf(dir, size, "/");
  else snprintf(dir, size, "%.*s", (int)(slash - path), path);
}

/* Refuse, before any computation, an --output or --report destination that cannot be written
 * (a search of minutes must not end in "cannot write"). A file: an existing directory
 * is refused, an existing file must be writable (a FIFO or a device is written directly), a new
 * one needs a writable directory. A report directory: an existing one must be a writable
 * directory, a new one needs a writable parent. Returns 0 or EXIT_USAGE after a message. */
static int check_destination(const char *command, const char *option, const char *path, int is_dir) {
  struct stat st;
  char dir[4096];
  if (!is_dir && strcmp(path, "-") == 0) return 0;
  if (stat(path, &st) == 0) {
    if (!is_dir && S_ISDIR(st.st_mode)) {
      error_msg("eqtune %s: %s %s: is a directory, expected a file to write", command, option, path);
      return EXIT_USAGE;
    }
    if (is_dir && !S_ISDIR(st.st_mode)) {
      error_msg("eqtune %s: %s %s: exists and is not a directory", command, option, path);
      return EXIT_USAGE;
    }
    if (access(path, W_OK | (is_dir ? X_OK : 0)) != 0) {
      error_msg("eqtune %s: %s %s: cannot write: %s", command, option, path, strerror(errno));
      return EXIT_USAGE;
    }
    return 0;
  }
  if (errno != ENOENT) {
    error_msg("eqtune %s: %s %s: %s", command, option, path, strerror(errno));
    return EXIT_USAGE;
  }
  dir_of(path, dir, sizeof dir);
  if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
    error_msg("eqtune %s: %s %s: cannot create: the directory %s does not exist", command, option,
              path, dir);
    return EXIT_USAGE;
  }
  if (access(dir, W_OK | X_OK) != 0) {
    error_msg("eqtune %s: %s %s: cannot create in %s: %s", command, option, path, dir, strerror(errno));
    return EXIT_USAGE;
  }
  return 0;
}

void session_end(session *s) {
  eqtune_envelope_ws_destroy(s->ws);
  eqtune_model_destroy(s->model);
  eqtune_problem_destroy(s->problem);
  cli_options_free(&s->opt);
  s->ws = NULL;
  s->model = NULL;
  s->problem = NULL;
}

/* Parse options, load and validate the problem, build the model and the envelope workspace.
 * Returns -1 to go on, else the exit status (after --help or an error). */
static int session_open(session *s, int argc, char **argv, const command_info *ci, void *own);

int session_begin(session *s, int argc, char **argv, const command_info *ci, void *own) {
  memset(s, 0, sizeof *s);
  const int rc = session_open(s, argc, argv, ci, own);
  if (rc >= 0) session_end(s);
  return rc;
}

static int session_open(session *s, int argc, char **argv, const command_info *ci, void *own) {
  int done;
  int rc = cli_parse(argc, argv, ci, own, &s->opt, &done);
  if (rc != 0) return rc;
  if (done) return EXIT_OK;
  if (s->opt.output_path && (rc = check_destination(ci->name, "--output", s->opt.output_path, 0)))
    return rc;
  if (s->opt.report_dir && (rc = check_destination(ci->name, "--report", s->opt.report_dir, 1)))
    return rc;
  eqtune_error err;
  eqtune_error_clear(&err);
  eqtune_status st =
      eqtune_problem_load(s->opt.problem, s->opt.set_count, s->opt.sets, &s->problem, &err);
  if (st != EQTUNE_OK) {
    error_msg("%s", err.msg);
    return st == EQTUNE_ENOMEM ? EXIT_FAILURE_OTHER : EXIT_USAGE;
  }
  /* values no rail vehicle has: computed anyway, said once, on stderr */
  for (size_t i = 0; i < s->problem->warning_count && i < EQTUNE_PROBLEM_WARNINGS; i++)
    fprintf(stderr, "eqtune: warning: %s\n", s->problem->warnings[i]);
  if (s->problem->warning_count > EQTUNE_PROBLEM_WARNINGS)
    fprintf(stderr, "eqtune: warning: %s: %zu more values outside the range of rail vehicles\n",
            s->problem->path, s->problem->warning_count - EQTUNE_PROBLEM_WARNINGS);
  if ((st = eqtune_model_create(&s->problem->vehicle, &s->model, &err)) != EQTUNE_OK) {
    error_msg("%s: %s", s->opt.problem, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  if ((st = eqtune_envelope_ws_create(s->model, &s->problem->analysis, &s->ws, &err)) != EQTUNE_OK) {
    error_msg("%s: %s", s->opt.problem, err.msg);
    return st == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
  }
  if ((rc = check_work(s, NULL, 1.0, "analysis.step_Hz, analysis.response_step_m")) != 0) return rc;
  clock_gettime(CLOCK_MONOTONIC, &s->progress.start);
  if (!s->opt.quiet && isatty(STDERR_FILENO))
    eqtune_envelope_ws_set_progress(s->ws, progress_cb, &s->progress);
  return -1;
}

/* CPU seconds of this thread: the work limit is time on one core, and a machine busy with other
 * processes stretches the wall clock, not this */
static double cpu_now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Seconds of one envelope evaluation, for the guard before a single evaluation (which cannot be
 * timed without doing it): the frequencies the scan will solve at (eqtune_envelope_summarize_cost:
 * the grid, or the adaptive scan's estimate) times the cost of one solve, timed at 16
 * frequencies across the band (the fastest of two passes). Without a workspace, or when the
 * timing fails, the cost of a solve is counted instead: ~1 us per frequency, 25 ns per response
 * point and frequency, and the (2+n)^3 attachment solve (docs/performance.md; an upper figure). */
static double counted_evaluation_seconds(const session *s) {
  const eqtune_problem *p = s->problem;
  const double *band = p->analysis.band_Hz;
  const double freqs = s->ws ? eqtune_envelope_summarize_cost(s->ws) : (band[1] - band[0]) / p->analysis.step_Hz + 2.0;
  if (!isfinite(freqs)) return freqs;
  enum { PROBES = 16 };
  double f[PROBES], value[PROBES], position[PROBES], per_solve = INFINITY;
  for (int k = 0; k < PROBES; k++) f[k] = band[0] + (band[1] - band[0]) * (k + 0.5) / PROBES;
  for (int pass = 0; s->ws && pass < 2; pass++) {
    eqtune_error err;
    const double t0 = cpu_now_s();
    if (eqtune_envelope_at(s->ws, PROBES, f, value, position, &err) != EQTUNE_OK) break;
    const double dt = (cpu_now_s() - t0) / PROBES;
    if (dt < per_solve) per_solve = dt;
  }
  if (!isfinite(per_solve)) {
    const double points = p->vehicle.body.length_m / p->analysis.response_step_m + 2.0;
    const double A = 2.0 + (double)p->vehicle.equipment_count;
    per_solve = 1.0e-6 + 25e-9 * points + 3e-9 * A * A * A;
  }
  return freqs * per_solve;
}

/* Seconds of one evaluation as the searches and sweeps make it (the model built, the envelope and
 * its peaks, the comfort indices when `comfort` is given), timed on the problem's own design: the
 * fastest of up to three runs (the first also touches the memory), or of one run when it alone
 * takes more than 0.1 s. NAN if the evaluation fails (the command then reports why). */
static double timed_evaluation_seconds(const session *s, const eqtune_objective_spec *comfort) {
  const eqtune_problem *p = s->problem;
  double best = INFINITY, spent = 0.0;
  for (int run = 0; run < 3 && spent < 0.1; run++) {
    eqtune_objective_evaluation ev;
    eqtune_error err;
    const double t0 = cpu_now_s();
    if (eqtune_objective_evaluate_all(&p->vehicle, &p->analysis, comfort, &ev, NULL, 0, NULL, &err) != EQTUNE_OK)
      return NAN;
    const double dt = cpu_now_s() - t0;
    spent += dt;
    if (dt < best) best = dt;
  }
  return best;
}

int check_work(const session *s, const eqtune_objective_spec *comfort, double evaluations, const char *keys) {
  /* distributed: rank 0's judgement (its timing) is every rank's, through the agreement that
   * follows; each rank would time differently */
  if (cli_mpi_rank() > 0) return 0;
  const double counted = counted_evaluation_seconds(s);
  if (!isfinite(counted)) {
    error_msg("%s: analysis.scan: found an adaptive scan of more than %d samples for this "
              "damping and speed, expected at most %d; use analysis.scan = \"grid\", a narrower "
              "analysis.band_Hz or a higher excitation.speed_kmh",
              s->problem->path, EQTUNE_SCAN_MAX_SAMPLES, EQTUNE_SCAN_MAX_SAMPLES);
    return EXIT_USAGE;
  }
  /* many evaluations: one timed (cheap beside them), unless one alone is counted above 50 ms
   * (then the count's answer comes at once; a slow train's many peaks, say) */
  const int timed = evaluations > 1.0 && counted <= 0.05;
  double per = timed ? timed_evaluation_seconds(s, comfort) : counted;
  if (timed && isnan(per)) return 0; /* the evaluation fails: the command itself says why */
  const double total = per * evaluations;
  char est[40], lim[40], one[40];
  snprintf(est, sizeof est, "%.3g", total);
  eqt_format_real(lim, sizeof lim, s->opt.max_work_s);
  if (per < 1.0) snprintf(one, sizeof one, "%.3g ms", 1e3 * per);
  else snprintf(one, sizeof one, "%.3g s", per);
  if (total <= s->opt.max_work_s) {
    /* a long run says so once, before it starts, terminal or not */
    if (total > 5.0 && !s->opt.quiet)
      fprintf(stderr, "eqtune: about %s s of work on one core (%.3g evaluation%s of %s each); Ctrl-C stops it "
              "with the best so far\n", est, evaluations, evaluations == 1.0 ? "" : "s", one);
    return 0;
  }
  if (timed) {
    error_msg("%s: %s: found work of about %s s on one core (%.3g evaluations of %s each, as one "
              "evaluation of the problem's design took here), expected at most %s s; reduce it, or "
              "raise the limit with --max-work SECONDS",
              s->problem->path, keys, est, evaluations, one, lim);
  } else {
    error_msg("%s: %s: found work of about %s s on one core (%.3g evaluation%s of %s each: the "
              "frequencies analysis.band_Hz and analysis.step_Hz or the adaptive scan take, times "
              "one solve at analysis.response_step_m's points, timed here), expected at most %s s; "
              "reduce it, or raise the limit with --max-work SECONDS",
              s->problem->path, keys, est, evaluations, evaluations == 1.0 ? "" : "s", one, lim);
  }
  return EXIT_USAGE;
}

int finish(session *s, output *o) {
  char msg[512];
  progress_end(&s->progress);
  if (output_commit(o, s->opt.output_path, msg, sizeof msg) != 0) {
    error_msg("%s", msg);
    return EXIT_FAILURE_OTHER;
  }
  return EXIT_OK;
}

int compute_failed(session *s, output *o, const eqtune_error *err) {
  progress_end(&s->progress);
  output_discard(o);
  error_msg("%s: %s", s->opt.problem, err->msg);
  return EXIT_FAILURE_OTHER;
}

/* The frequencies of --freq, or the band grid. */
int frequencies(session *s, double **f, size_t *n) {
  if (s->opt.freq)
    return parse_list(s->opt.command, "--freq", s->opt.freq, 1e-3, 1e4, "frequencies in Hz", f, n);
  size_t count;
  const double *grid = eqtune_envelope_ws_grid(s->ws, &count);
  *f = malloc(count * sizeof **f);
  if (!*f) {
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  memcpy(*f, grid, count * sizeof **f);
  *n = count;
  return 0;
}

double phase_deg(double re, double im) {
  return atan2(im, re) * (180.0 / 3.14159265358979323846);
}

void json_write_peak(json_writer *w, const eqtune_peak *p) {
  json_begin_object(w);
  json_key_number(w, "frequency_Hz", p->frequency_Hz);
  json_key_number(w, "value", p->value);
  json_key_number(w, "position_m", p->position_m);
  json_key_number(w, "prominence", p->prominence);
  json_end_object(w);
}

void json_write_peak_pair(json_writer *w, const eqtune_envelope_summary *r) {
  json_key(w, "peak1");
  if (r->has_peak1) json_write_peak(w, &r->peak1);
  else json_null(w);
  json_key(w, "peak2");
  if (r->has_peak2) json_write_peak(w, &r->peak2);
  else json_null(w);
}

static int same_peak(const eqtune_peak *a, const eqtune_peak *b) {
  return a->frequency_Hz == b->frequency_Hz && a->value == b->value;
}

const char *peak_label(const eqtune_envelope_summary *r, const eqtune_peak *p) {
  if (r->has_peak1 && same_peak(p, &r->peak1)) return "peak1";
  if (r->has_peak2 && same_peak(p, &r->peak2)) return "peak2";
  return "";
}

size_t envelope_warnings(const eqtune_analysis *an, const eqtune_envelope_summary *r,
                         const eqtune_peak *peaks, const band_edge_finding *edge,
                         const eqtune_objective_spec *objective, char (*warnings)[WARNING_SIZE],
                         size_t max) {
  size_t n = 0;
  const eqtune_objective_kind_info *k = objective ? eqtune_objective_kind_info_of(objective->kind) : NULL;
  const int comfort = k && (k->needs & EQTUNE_NEEDS_COMFORT);
  /* the band-edge rule (docs/model.md): never for a comfort objective, which does not use the
   * envelope's maximum */
  if (n < max && edge && edge->at_edge && !comfort)
    band_edge_sentence(edge, an, objective, warnings[n++], WARNING_SIZE);
  size_t unlisted = 0; /* such peaks beyond the last slot */
  for (size_t p = 0; p < r->peak_count; p++) {
    const char *label = peak_label(r, &peaks[p]);
    if (label[0]) continue;
    const int over1 = r->has_peak1 && peaks[p].value > r->peak1.value;
    const int over2 = r->has_peak2 && peaks[p].value > r->peak2.value;
    if (!over1 && !over2) continue;
    if (n >= max) {
      unlisted++;
      continue;
    }
    if (an->peak_pair == EQTUNE_PEAK_PAIR_BENDING_SPLIT)
      snprintf(warnings[n++], WARNING_SIZE,
               "the peak at %.4f Hz (%.6g) is higher than %s but not counted as peak1/peak2 "
               "(analysis.peak_pair = bending_split: the highest below and above the first "
               "bending frequency)",
               peaks[p].frequency_Hz, peaks[p].value,
               over1 && over2 ? "peak1 and peak2" : over1 ? "peak1" : "peak2");
    else
      snprintf(warnings[n++], WARNING_SIZE,
               "the peak at %.4f Hz (%.6g) is higher than %s but less prominent, so it is not "
               "counted as peak1/peak2 (prominence %.3g)",
               peaks[p].frequency_Hz, peaks[p].value,
               over1 && over2 ? "peak1 and peak2" : over1 ? "peak1" : "peak2", peaks[p].prominence);
  }
  /* thousands of them (a slow train's wheelbase filter): the last line counts the rest */
  if (unlisted > 0 && max > 0)
    snprintf(warnings[max - 1], WARNING_SIZE,
             "%zu more peaks are higher than peak1 or peak2 but not counted as peak1/peak2 "
             "(every peak is listed by `eqtune peaks`)", unlisted + 1);
  return n;
}

void print_warnings(const char *path, size_t n, char (*warnings)[WARNING_SIZE]) {
  for (size_t i = 0; i < n; i++) fprintf(stderr, "eqtune: warning: %s: %s\n", path, warnings[i]);
}

void json_write_warnings(json_writer *w, size_t n, char (*warnings)[WARNING_SIZE]) {
  json_key(w, "warnings");
  json_begin_array(w);
  for (size_t i = 0; i < n; i++) json_string(w, warnings[i]);
  json_end_array(w);
}
