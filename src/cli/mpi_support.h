/* The command line's use of MPI: only the CLI links MPI, the library stays
 * MPI-free. Without EQTUNE_HAVE_MPI (the normal build) every function here is a stub of a
 * run with one rank, so callers need no #ifdef.
 *
 * A run is distributed when the program was started by an MPI launcher (mpirun, srun: its
 * environment variables are set) with more than one rank. Started any other way, MPI is not
 * initialised at all (Open MPI's singleton start costs half a second and spawns a daemon), and
 * the MPI build behaves exactly as the normal one; mpirun -n 1 does too.
 *
 * In a distributed run the ranks other than 0 write nothing: their stdout and stderr are sent to
 * /dev/null by cli_mpi_init, so that messages of the validation that every rank repeats appear
 * once (rank 0's). `sweep` spreads its rows over the ranks, `robust` its samples
 * (cli_mpi_robust_share), and optimize, tune and pareto of a robust problem the samples of each
 * of their robust evaluations (cli_mpi_search_share; opt_common.c). Every other command, and
 * optimize, tune and pareto of a nominal problem, run on rank 0 alone while the other ranks
 * wait (asleep, not spinning) for its exit status. Every rank exits with rank 0's status
 * (cli_mpi_finish). */
#ifndef EQTUNE_CLI_MPI_SUPPORT_H
#define EQTUNE_CLI_MPI_SUPPORT_H

#include <signal.h>
#include <stddef.h>

#include "eqtune/robust.h"

/* Initialise MPI when started by a launcher; silence the output of ranks > 0 when distributed.
 * Call first thing in main. Exits with status 1 (and a message) if MPI_Init fails. */
void cli_mpi_init(int *argc, char ***argv);

/* This process' rank and the number of ranks: 0 and 1 when not distributed. */
int cli_mpi_rank(void);
int cli_mpi_size(void);

/* Finish: in a distributed run, give every rank rank 0's `status` (rank 0 passes its own; the
 * others wait for it without spinning), then MPI_Finalize. Returns the status to exit with. */
int cli_mpi_finish(int status);

/* Collectives and messages of raw bytes over all ranks (distributed runs only; every call must
 * be made by the ranks in the same order). They abort the MPI job on an MPI error: MPI's default
 * error handler does the same, and a rank that returned could only leave the others waiting. */

/* End the whole job (every rank) with `status`: MPI_Abort. */
_Noreturn void cli_mpi_abort(int status);
/* Every rank's `n` bytes at `mine`, gathered in rank order into all[size · n] on every rank. */
void cli_mpi_allgather(const void *mine, void *all, size_t n);
/* The largest `value` of all ranks, on every rank. */
int cli_mpi_max(int value);
/* Send / receive `n` bytes (any size: sent in pieces of at most 1 GiB) to / from `rank`. */
void cli_mpi_send(int rank, const void *buf, size_t n);
void cli_mpi_recv(int rank, void *buf, size_t n);

/* The share of this rank in a robust evaluation (eqtune_robust_share: rank r evaluates the
 * tasks t with t % size == r, and an MPI_Allreduce with a bitwise OR over MPI_COMM_WORLD gives
 * every rank the serial values) into *share; 0 (and *share untouched) when not distributed.
 * Every rank must then make the same robust evaluations in the same order, each on one
 * thread. */
int cli_mpi_robust_share(eqtune_robust_share *share);

/* The stop flag the ranks of a distributed search agree on (cli_mpi_search_share). */
typedef struct {
  volatile sig_atomic_t stop;
} cli_mpi_agreed_stop;

/* The share of this rank in the robust evaluations of a search (optimize, tune and pareto of a
 * robust problem under mpirun): as cli_mpi_robust_share, and every combination also agrees on
 * Ctrl-C: once cli_stop_requested is set on any rank, agreed->stop becomes 1 on every rank in
 * the same combination. A search that reads agreed->stop (never cli_stop_requested) therefore
 * stops after the same evaluation on every rank, and the collectives stay matched. 0 (and
 * nothing set) when not distributed. */
int cli_mpi_search_share(eqtune_robust_share *share, cli_mpi_agreed_stop *agreed);

#endif
