#ifndef EQTUNE_CLI_COMMANDS_H
#define EQTUNE_CLI_COMMANDS_H

#include "cli/options.h"

/* Exit statuses of interface spec §3. */
enum { EXIT_OK = 0, EXIT_FAILURE_OTHER = 1, EXIT_USAGE = 2, EXIT_INFEASIBLE = 3 };


typedef struct {
  const char *name;
  const char *summary;
  int (*run)(int argc, char **argv);
  const command_info *info; /* its usage and its options (cli/NAME_cmd.c) */
} command;

/* one file per command: cli/NAME_cmd.c */
int cmd_frf(int argc, char **argv);
int cmd_envelope(int argc, char **argv);
int cmd_peaks(int argc, char **argv);
int cmd_modes(int argc, char **argv);
int cmd_optimize(int argc, char **argv);
int cmd_tune(int argc, char **argv);
int cmd_pareto(int argc, char **argv);
int cmd_whatif(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_comfort(int argc, char **argv);
int cmd_robust(int argc, char **argv);
extern const command_info frf_info, envelope_info, peaks_info, modes_info, optimize_info, tune_info,
    pareto_info, whatif_info, sweep_info, comfort_info, robust_info;

extern const command eqtune_commands[];
extern const int eqtune_command_count;

#endif
