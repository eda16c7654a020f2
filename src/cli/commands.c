/* The command table: every command of the eqtune program, one file each (cli/NAME_cmd.c). */
#include "cli/commands.h"

const command eqtune_commands[] = {
    {"frf", "complex frequency response at points of the body", cmd_frf},
    {"envelope", "upper envelope of the response over the body", cmd_envelope},
    {"peaks", "envelope peaks, peak1/peak2, envelope_max", cmd_peaks},
    {"modes", "undamped natural frequencies", cmd_modes},
    {"optimize", "best design under the layout constraints, with alternatives", cmd_optimize},
    {"tune", "recommended suspension frequencies for the layout as given", cmd_tune},
    {"pareto", "the Pareto front between two objectives (default peak1 and peak2)", cmd_pareto},
    {"whatif", "the same evaluation before and after --set changes", cmd_whatif},
    {"sweep", "envelope peaks over a grid of designs (streamed, threads)", cmd_sweep},
    {"comfort", "ride comfort under track irregularity (a_rms, W_b, W_k, Sperling)", cmd_comfort},
    {"robust", "the design under operating cases and production scatter (quantiles, samples)", cmd_robust},
};
const int eqtune_command_count = (int)(sizeof eqtune_commands / sizeof eqtune_commands[0]);
