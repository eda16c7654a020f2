/* The command line's options: each command declares the options it takes in a table of
 * cli_option (name, whether it takes a value, the typed parser that stores it, its --help
 * lines), next to the command; the options every command takes (--set, --format, --output,
 * --quiet, --max-work, --help) are declared once here. cli_parse parses argv against the
 * command's table; an option that another command declares is refused as "does not apply to
 * this command", an unknown one with the nearest option name of every command. */
#ifndef EQTUNE_CLI_OPTIONS_H
#define EQTUNE_CLI_OPTIONS_H

#include <stddef.h>
#include <stdio.h>

#include "cli/output.h"

/* The parsed command line: the typed fields the option tables store into. */
typedef struct cli_options {
  const char *command;
  const char *problem;
  const char **sets;      /* --set KEY=VALUE as given, in order; then implied_set */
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
  char *implied_set;      /* a --set that an option stands for (comfort --speeds), applied after
                           * every --set so that it wins; owned */
  int argc;               /* the capacity of the lists: every argument could be one */
  void *own;              /* the command's own options (its own struct, defaults set), or NULL */
} cli_options;

/* One option of a command. parse stores `value` (NULL for an option without one) into the
 * field at offset `field` of cli_options (option_*: options several commands share) or of the
 * command's own options struct (own_*: an option of one command, the struct passed to
 * session_begin); 0, or EXIT_USAGE after a message naming the option, what was found and what
 * is expected. */
typedef struct cli_option {
  const char *name; /* without "--" */
  int takes_value;
  int (*parse)(const struct cli_option *opt, const char *command, const char *value, cli_options *o);
  size_t field;         /* offsetof(cli_options, ...) */
  double min, max;      /* numbers: the accepted range (option_real: min excluded) */
  const char *expected; /* the message's "expected ..." (option_path: what an empty value is) */
  const char *help;     /* its lines in --help, each "  --NAME ...\n" */
} cli_option;

/* The typed parsers: into cli_options (option_*) or the command's own struct (own_*). flag: an
 * int set to 1; text: a const char *; path: a non-empty const char *; integer: a long in
 * [min, max]; real: a double in (min, max]. */
int option_flag(const cli_option *opt, const char *command, const char *value, cli_options *o);
int option_text(const cli_option *opt, const char *command, const char *value, cli_options *o);
int option_path(const cli_option *opt, const char *command, const char *value, cli_options *o);
int option_integer(const cli_option *opt, const char *command, const char *value, cli_options *o);
int option_real(const cli_option *opt, const char *command, const char *value, cli_options *o);
int own_flag(const cli_option *opt, const char *command, const char *value, cli_options *o);
int own_text(const cli_option *opt, const char *command, const char *value, cli_options *o);
int own_path(const cli_option *opt, const char *command, const char *value, cli_options *o);
int own_integer(const cli_option *opt, const char *command, const char *value, cli_options *o);
int own_real(const cli_option *opt, const char *command, const char *value, cli_options *o);

typedef struct {
  const char *name;
  const char *usage; /* after "eqtune NAME PROBLEM.cfg" */
  const char *description;
  const cli_option *const *options; /* the command's own, NULL-terminated, in --help order */
  const char *notes;                /* after the option lines: "" or "\n" and paragraphs */
} command_info;

void print_help(FILE *f, const command_info *ci);
/* 0 on success, EXIT_USAGE after printing a message (EXIT_FAILURE_OTHER out of memory); *done
 * set after --help. `own`: the command's own options (own_* parsers), NULL when it has none.
 * The options of the other commands (commands.h) are known for "does not apply to this
 * command" and the nearest name. */
int cli_parse(int argc, char **argv, const command_info *ci, void *own, cli_options *o, int *done);
void cli_options_free(cli_options *o);

#endif
