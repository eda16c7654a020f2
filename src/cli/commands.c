/* The command table: every command of the eqtune program, one file each (cli/NAME_cmd.c). */
#include "cli/commands.h"

const command eqtune_commands[] = {
    {"frf", "complex frequency response at points of the body", cmd_frf, &frf_info},
    {"envelope", "upper envelope of the response over the body", cmd_envelope, &envelope_info},
    {"peaks", "envelope peaks, peak1/peak2, envelope_max", cmd_peaks, &peaks_info},
    {"modes", "undamped natural frequencies", cmd_modes, &modes_info},
    {"optimize", "best design under the layout constraints, with alternatives", cmd_optimize, &optimize_info},
    {"tune", "recommended suspension frequencies for the layout as given", cmd_tune, &tune_info},
    {"pareto", "the Pareto front between two objectives (default peak1 and peak2)", cmd_pareto, &pareto_info},
    {"whatif", "the same evaluation before and after --set changes", cmd_whatif, &whatif_info},
    {"sweep", "envelope peaks over a grid of designs (streamed, threads)", cmd_sweep, &sweep_info},
    {"comfort", "ride comfort under track irregularity (a_rms, W_b, W_k, Sperling)", cmd_comfort, &comfort_info},
    {"robust", "the design under operating cases and production scatter (quantiles, samples)", cmd_robust, &robust_info},
};
const int eqtune_command_count = (int)(sizeof eqtune_commands / sizeof eqtune_commands[0]);
