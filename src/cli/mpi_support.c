/* MPI for the command line (mpi_support.h). Built with EQTUNE_HAVE_MPI (-DEQTUNE_MPI=ON) it
 * calls MPI; without, it is the one-rank stub. */
#define _POSIX_C_SOURCE 200809L
#include "cli/mpi_support.h"
#include "cli/session.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef EQTUNE_HAVE_MPI
#include <limits.h>
#include <stdint.h>

#include <mpi.h>

static int initialised = 0; /* MPI_Init was called (started by a launcher) */
static int my_rank = 0, n_ranks = 1;

/* The variables an MPI launcher sets in each process it starts: Open MPI's mpirun (OMPI_*,
 * PMIX_*), Slurm's srun with PMIx or PMI-2, MPICH's Hydra (PMI_*). */
static int started_by_launcher(void) {
  static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"};
  for (size_t i = 0; i < sizeof vars / sizeof vars[0]; i++)
    if (getenv(vars[i])) return 1;
  return 0;
}

void cli_mpi_init(int *argc, char ***argv) {
  if (!started_by_launcher()) return;
  if (MPI_Init(argc, argv) != MPI_SUCCESS) {
    fputs("eqtune: error: MPI_Init failed\n", stderr);
    exit(EXIT_FAILURE);
  }
  initialised = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &my_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
  if (n_ranks > 1 && my_rank > 0) {
    /* Every rank validates the same input; rank 0 alone speaks (mpi_support.h). */
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) {
      /* nothing to report to: the stream is gone; rank 0 still reports everything */
    }
  }
}

int cli_mpi_rank(void) { return my_rank; }
int cli_mpi_size(void) { return n_ranks; }

int cli_mpi_finish(int status) {
  if (!initialised) return status;
  if (n_ranks > 1) {
    /* A non-blocking broadcast, tested every 10 ms: ranks waiting for a long `optimize` on
     * rank 0 sleep instead of spinning on a core (a blocking MPI call busy-polls). */
    int shared = my_rank == 0 ? status : 0;
    MPI_Request req;
    MPI_Ibcast(&shared, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
    int done = 0;
    while (MPI_Test(&req, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done) {
      const struct timespec pause = {0, 10 * 1000 * 1000};
      nanosleep(&pause, NULL);
    }
    status = shared;
  }
  MPI_Finalize();
  return status;
}

_Noreturn void cli_mpi_abort(int status) {
  MPI_Abort(MPI_COMM_WORLD, status);
  exit(status); /* not reached */
}

void cli_mpi_allgather(const void *mine, void *all, size_t n) {
  if (n_ranks == 1) {
    memcpy(all, mine, n);
    return;
  }
  if (n > INT_MAX) MPI_Abort(MPI_COMM_WORLD, EXIT_FAILURE);
  MPI_Allgather(mine, (int)n, MPI_BYTE, all, (int)n, MPI_BYTE, MPI_COMM_WORLD);
}

int cli_mpi_max(int value) {
  if (n_ranks == 1) return value; /* also when MPI was not initialised */
  int out = value;
  MPI_Allreduce(&value, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

enum { PIECE = 1 << 30 }; /* bytes per message: MPI counts are int */

void cli_mpi_send(int rank, const void *buf, size_t n) {
  const char *p = buf;
  do {
    const int k = n > PIECE ? PIECE : (int)n;
    MPI_Send(p, k, MPI_BYTE, rank, 0, MPI_COMM_WORLD);
    p += k;
    n -= (size_t)k;
  } while (n > 0);
}

void cli_mpi_recv(int rank, void *buf, size_t n) {
  char *p = buf;
  do {
    const int k = n > PIECE ? PIECE : (int)n;
    MPI_Recv(p, k, MPI_BYTE, rank, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    p += k;
    n -= (size_t)k;
  } while (n > 0);
}

/* The 64-bit patterns of the doubles OR-ed over the ranks, in place, in pieces of at most
 * INT_MAX: each entry is filled by one rank, the others' are zero bits (eqtune_robust_share). */
static eqtune_status combine_or(void *user, double *values, size_t count, eqtune_error *err) {
  (void)err;
  _Static_assert(sizeof(double) == sizeof(uint64_t), "a double is 64 bits");
  while (count > 0) {
    const int k = count > INT_MAX ? INT_MAX : (int)count;
    MPI_Allreduce(MPI_IN_PLACE, values, k, MPI_UINT64_T, MPI_BOR, MPI_COMM_WORLD);
    values += k;
    count -= (size_t)k;
  }
  cli_mpi_agreed_stop *agreed = user; /* a search's (cli_mpi_search_share), or NULL */
  if (agreed && cli_mpi_max(cli_stop_requested != 0)) agreed->stop = 1;
  return EQTUNE_OK;
}

int cli_mpi_robust_share(eqtune_robust_share *share) {
  if (n_ranks == 1) return 0;
  share->rank = (size_t)my_rank;
  share->size = (size_t)n_ranks;
  share->combine = combine_or;
  share->user = NULL;
  return 1;
}

int cli_mpi_search_share(eqtune_robust_share *share, cli_mpi_agreed_stop *agreed) {
  if (!cli_mpi_robust_share(share)) return 0;
  share->user = agreed;
  return 1;
}

#else /* one rank: nothing to distribute, nothing to call */

void cli_mpi_init(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
}
int cli_mpi_rank(void) { return 0; }
int cli_mpi_size(void) { return 1; }
int cli_mpi_finish(int status) { return status; }

_Noreturn void cli_mpi_abort(int status) { exit(status); }
void cli_mpi_allgather(const void *mine, void *all, size_t n) { memcpy(all, mine, n); }
int cli_mpi_max(int value) { return value; }
int cli_mpi_robust_share(eqtune_robust_share *share) {
  (void)share;
  return 0;
}
int cli_mpi_search_share(eqtune_robust_share *share, cli_mpi_agreed_stop *agreed) {
  (void)share;
  (void)agreed;
  return 0;
}
/* Never called with one rank: there is no other rank to talk to. */
void cli_mpi_send(int rank, const void *buf, size_t n) {
  (void)rank;
  (void)buf;
  (void)n;
  abort();
}
void cli_mpi_recv(int rank, void *buf, size_t n) {
  (void)rank;
  (void)buf;
  (void)n;
  abort();
}
#endif
