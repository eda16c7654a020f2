/* eqtune: where to put the equipment under a car body and how stiffly to suspend it.
 * The command-line entry point: dispatches to the commands of commands.c. Under mpirun (an
 * -DEQTUNE_MPI=ON build) `sweep` runs on every rank and splits its grid, `robust` its samples,
 * and optimize, tune and pareto of a robust problem the samples of every robust evaluation;
 * any other command runs on rank 0 only, and every rank exits with rank 0's status (mpi_support.h). */
#define _GNU_SOURCE /* RTLD_DEFAULT */
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "cli/mpi_support.h"
#include "eqtune/error.h"
#include "util/names.h"

static void usage(FILE *f) {
  fputs("usage: eqtune COMMAND PROBLEM.cfg [options]\n"
        "       eqtune --version | --help\n\ncommands:\n", f);
  for (int i = 0; i < eqtune_command_count; i++)
    fprintf(f, "  %-10s %s\n", eqtune_commands[i].name, eqtune_commands[i].summary);
  fputs("\n'eqtune COMMAND --help' describes each command; docs/cli.md has them all.\n", f);
}

static int dispatch(int argc, char **argv) {
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("eqtune %s\n", eqtune_version());
    return EXIT_OK;
  }
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
    usage(stdout);
    return EXIT_OK;
  }
  for (int i = 0; i < eqtune_command_count; i++)
    if (strcmp(argv[1], eqtune_commands[i].name) == 0)
      return eqtune_commands[i].run(argc - 1, argv + 1);
  const char *names[64] = {0};
  int n = 0;
  for (int i = 0; i < eqtune_command_count && n < 64; i++) names[n++] = eqtune_commands[i].name;
  const char *near = eqt_suggest_name(argv[1], names, (size_t)n);
  if (near) {
    fprintf(stderr, "eqtune: error: unknown command '%s' (did you mean %s? see eqtune --help)\n",
            argv[1], near);
    return EXIT_USAGE;
  }
  fprintf(stderr, "eqtune: error: unknown command '%s' (commands: ", argv[1]);
  for (int i = 0; i < eqtune_command_count; i++)
    fprintf(stderr, "%s%s", i ? ", " : "", eqtune_commands[i].name);
  fputs("; see eqtune --help)\n", stderr);
  return EXIT_USAGE;
}

/* eqtune never needs BLAS threads: its matrices have at most (2 + n)^2 entries (docs/performance.md).
 * When the LAPACK it runs on is OpenBLAS (a shared build on a machine whose BLAS alternative is
 * OpenBLAS), its worker threads only spin: one thread, as OPENBLAS_NUM_THREADS=1 would set. The
 * command owns its process, so it may; the library never touches another library's settings. */
static void blas_single_threaded(void) {
  void (*set_threads)(int) = (void (*)(int))dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
  if (set_threads) set_threads(1);
}

int main(int argc, char **argv) {
  blas_single_threaded();
  cli_mpi_init(&argc, &argv);
  /* sweep and robust spread their work over the ranks, and so do optimize, tune and pareto of a
   * robust problem (opt_common.c: they start everywhere and decide once the problem is read);
   * the others run on rank 0 alone */
  static const char *const everywhere_commands[] = {"sweep", "robust", "optimize", "tune", "pareto"};
  int everywhere = 0;
  for (size_t i = 0; argc >= 2 && i < sizeof everywhere_commands / sizeof everywhere_commands[0]; i++)
    everywhere |= strcmp(argv[1], everywhere_commands[i]) == 0;
  const int rc = everywhere || cli_mpi_rank() == 0 ? dispatch(argc, argv) : EXIT_OK;
  return cli_mpi_finish(rc);
}
