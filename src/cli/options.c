/* The option tables and their parser (options.h). */
#define _POSIX_C_SOURCE 200809L
#include "cli/options.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "cli/session.h"
#include "util/names.h"

/* The typed parsers store into the field at opt->field of a base: the common options (cli_options)
 * or the command's own (cli_options.own). */
#define FIELD(base, opt, type) ((type *)(void *)((char *)(base) + (opt)->field))

static int store_flag(const cli_option *opt, void *base) {
  *FIELD(base, opt, int) = 1;
  return 0;
}

static int store_text(const cli_option *opt, const char *value, void *base) {
  *FIELD(base, opt, const char *) = value;
  return 0;
}

static int store_path(const cli_option *opt, const char *command, const char *value, void *base) {
  if (!value[0]) {
    error_msg("eqtune %s: --%s: found an empty %s, expected a path", command, opt->name, opt->expected);
    return EXIT_USAGE;
  }
  *FIELD(base, opt, const char *) = value;
  return 0;
}

static int store_integer(const cli_option *opt, const char *command, const char *value, void *base) {
  char *end;
  errno = 0;
  const long v = strtol(value, &end, 10);
  if (errno || end == value || *end || (double)v < opt->min || (double)v > opt->max) {
    error_msg("eqtune %s: --%s: found '%s', expected %s", command, opt->name, value, opt->expected);
    return EXIT_USAGE;
  }
  *FIELD(base, opt, long) = v;
  return 0;
}

static int store_real(const cli_option *opt, const char *command, const char *value, void *base) {
  char *end;
  errno = 0;
  const double v = strtod(value, &end);
  if (end == value || *end || errno || !isfinite(v) || !(v > opt->min && v <= opt->max)) {
    error_msg("eqtune %s: --%s: found '%s', expected %s", command, opt->name, value, opt->expected);
    return EXIT_USAGE;
  }
  *FIELD(base, opt, double) = v;
  return 0;
}

int option_flag(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)command, (void)value;
  return store_flag(opt, o);
}
int option_text(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)command;
  return store_text(opt, value, o);
}
int option_path(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  return store_path(opt, command, value, o);
}
int option_integer(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  return store_integer(opt, command, value, o);
}
int option_real(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  return store_real(opt, command, value, o);
}
int own_flag(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)command, (void)value;
  return store_flag(opt, o->own);
}
int own_text(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)command;
  return store_text(opt, value, o->own);
}
int own_path(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  return store_path(opt, command, value, o->own);
}
int own_integer(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  return store_integer(opt, command, value, o->own);
}
int own_real(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  return store_real(opt, command, value, o->own);
}

/* --set KEY=VALUE, repeatable: the list has room for every argument (cli_parse) */
static int option_set(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)opt;
  (void)command;
  o->sets[o->set_count++] = value;
  return 0;
}

static int option_format(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  (void)opt;
  if (strcmp(value, "table") == 0) o->format = FORMAT_TABLE;
  else if (strcmp(value, "csv") == 0) o->format = FORMAT_CSV;
  else if (strcmp(value, "json") == 0) o->format = FORMAT_JSON;
  else {
    error_msg("eqtune %s: --format: found '%s', expected table, csv or json", command, value);
    return EXIT_USAGE;
  }
  return 0;
}

/* The options of every command, in their --help order (--help itself is printed last). */
static const cli_option SET = {
    "set", 1, option_set, 0, 0, 0, NULL,
    "  --set KEY=VALUE        override a problem-file value before validation (repeatable);\n"
    "                         KEY is a dotted path, equipment by name:\n"
    "                         equipment.eq1.position_m=17, excitation.speed_kmh=250\n"};
static const cli_option FORMAT = {"format", 1, option_format, 0, 0, 0, NULL,
                                  "  --format table|csv|json  output format (default table, for people)\n"};
static const cli_option OUTPUT = {"output", 1, option_path, offsetof(cli_options, output_path), 0, 0, "file name",
                                  "  --output FILE          write to FILE (whole or not at all) instead of stdout\n"};
static const cli_option QUIET = {"quiet", 0, option_flag, offsetof(cli_options, quiet), 0, 0, NULL,
                                 "  --quiet                no progress on stderr\n"};
static const cli_option MAX_WORK = {
    "max-work", 1, option_real, offsetof(cli_options, max_work_s), 0, INFINITY, "a number of seconds > 0",
    "  --max-work SECONDS     refuse work estimated beyond this on one core (default 1800)\n"};
static const cli_option HELP = {"help", 0, NULL, 0, 0, 0, NULL, "  --help                 this help\n"};
static const cli_option *const COMMON[] = {&SET, &FORMAT, &OUTPUT, &QUIET, &MAX_WORK, NULL};

void print_help(FILE *f, const command_info *ci) {
  fprintf(f, "usage: eqtune %s PROBLEM.cfg %s\n\n%s\n\noptions:\n", ci->name, ci->usage, ci->description);
  for (size_t k = 0; COMMON[k]; k++) fputs(COMMON[k]->help, f);
  for (size_t k = 0; ci->options && ci->options[k]; k++) fputs(ci->options[k]->help, f);
  fprintf(f, "%s%s\n", HELP.help, ci->notes ? ci->notes : "");
  fputs("PROBLEM.cfg is a libconfig problem file (docs/problem-format.md); '-' reads stdin.\n"
        "Exit status: 0 success, 2 bad command line or problem file, 1 other failure.\n", f);
}

/* The long options getopt knows: the common ones, the command's, then those only other commands
 * take (marked foreign: refused by name). */
typedef struct {
  struct option *longopts;
  const cli_option **entry;
  int *foreign;
  size_t count;
} option_set_table;

static int known(const option_set_table *t, const char *name) {
  for (size_t k = 0; k < t->count; k++)
    if (strcmp(t->longopts[k].name, name) == 0) return 1;
  return 0;
}

static void add_options(option_set_table *t, const cli_option *const *list, int foreign) {
  for (size_t k = 0; list && list[k]; k++) {
    if (known(t, list[k]->name)) continue;
    t->longopts[t->count] = (struct option){list[k]->name, list[k]->takes_value ? required_argument : no_argument,
                                            NULL, 1000 + (int)t->count};
    t->entry[t->count] = list[k];
    t->foreign[t->count] = foreign;
    t->count++;
  }
}

static int build_table(option_set_table *t, const command_info *ci) {
  size_t cap = 8;
  for (size_t k = 0; ci->options && ci->options[k]; k++) cap++;
  for (int c = 0; c < eqtune_command_count; c++)
    for (size_t k = 0; eqtune_commands[c].info->options && eqtune_commands[c].info->options[k]; k++) cap++;
  t->longopts = calloc(cap + 1, sizeof *t->longopts);
  t->entry = calloc(cap, sizeof *t->entry);
  t->foreign = calloc(cap, sizeof *t->foreign);
  t->count = 0;
  if (!t->longopts || !t->entry || !t->foreign) return -1;
  const cli_option *const help[] = {&HELP, NULL};
  add_options(t, COMMON, 0);
  add_options(t, help, 0);
  add_options(t, ci->options, 0);
  for (int c = 0; c < eqtune_command_count; c++) add_options(t, eqtune_commands[c].info->options, 1);
  return 0;
}

static void free_table(option_set_table *t) {
  free(t->longopts);
  free(t->entry);
  free(t->foreign);
}

/* An unknown option: named, with the nearest long option of every command. */
static void say_unknown(const option_set_table *t, const char *command, const char *opt) {
  const char **names = malloc((t->count + 1) * sizeof *names);
  char typed[64];
  snprintf(typed, sizeof typed, "%s", opt + strspn(opt, "-"));
  typed[strcspn(typed, "=")] = '\0';
  for (size_t k = 0; names && k < t->count; k++) names[k] = t->longopts[k].name;
  const char *near = names ? eqt_suggest_name(typed, names, t->count) : NULL;
  free(names);
  if (near)
    error_msg("eqtune %s: unknown option '%s' (did you mean --%s? see eqtune %s --help)", command, opt, near,
              command);
  else
    error_msg("eqtune %s: unknown option '%s' (see eqtune %s --help)", command, opt, command);
}

static int parse_with(const option_set_table *t, int argc, char **argv, const command_info *ci, cli_options *o,
                      int *done) {
  static const char SHORT[] = ":s:f:o:h";
  static const cli_option *const BY_SHORT[] = {&SET, &FORMAT, &OUTPUT, &HELP};
  opterr = 0;
  optind = 1;
  int c, index;
  while ((index = -1, c = getopt_long(argc, argv, SHORT, t->longopts, &index)) != -1) {
    if (c == ':') {
      error_msg("eqtune %s: option '%s' needs a value (see eqtune %s --help)", ci->name, argv[optind - 1],
                ci->name);
      return EXIT_USAGE;
    }
    const char *at = c < 1000 ? strchr(SHORT + 1, c) : NULL;
    if (c < 1000 && (!at || c == ':')) {
      say_unknown(t, ci->name, argv[optind - 1]);
      return EXIT_USAGE;
    }
    /* the short options in SHORT's order: s f o h */
    const cli_option *opt = c >= 1000 ? t->entry[c - 1000] : BY_SHORT[strchr("sfoh", c) - "sfoh"];
    if (c >= 1000 && t->foreign[c - 1000]) {
      error_msg("eqtune %s: option '--%s' does not apply to this command (see eqtune %s --help)", ci->name,
                opt->name, ci->name);
      return EXIT_USAGE;
    }
    if (opt == &HELP) {
      print_help(stdout, ci);
      *done = 1;
      return 0;
    }
    const int rc = opt->parse(opt, ci->name, opt->takes_value ? optarg : NULL, o);
    if (rc != 0) return rc;
  }
  if (optind >= argc) {
    error_msg("eqtune %s: no problem file given (usage: eqtune %s PROBLEM.cfg %s)", ci->name, ci->name,
              ci->usage);
    return EXIT_USAGE;
  }
  if (optind + 1 < argc) {
    error_msg("eqtune %s: unexpected argument '%s' after the problem file", ci->name, argv[optind + 1]);
    return EXIT_USAGE;
  }
  o->problem = argv[optind];
  if (o->implied_set) o->sets[o->set_count++] = o->implied_set;
  return 0;
}

int cli_parse(int argc, char **argv, const command_info *ci, void *own, cli_options *o, int *done) {
  memset(o, 0, sizeof *o);
  o->own = own;
  o->command = ci->name;
  o->count = 10;
  o->threads = 1;
  o->max_work_s = 1800.0;
  o->argc = argc;
  *done = 0;
  /* every argument could be a --set, a --vary, and one more --set an option implies */
  o->sets = calloc((size_t)argc + 2, sizeof *o->sets);
  o->varies = calloc((size_t)argc + 1, sizeof *o->varies);
  option_set_table t;
  if (!o->sets || !o->varies || build_table(&t, ci) != 0) {
    if (o->sets && o->varies) free_table(&t);
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  const int rc = parse_with(&t, argc, argv, ci, o, done);
  free_table(&t);
  return rc;
}

void cli_options_free(cli_options *o) {
  free(o->sets);
  free(o->varies);
  free(o->implied_set);
  o->sets = o->varies = NULL;
  o->implied_set = NULL;
}
