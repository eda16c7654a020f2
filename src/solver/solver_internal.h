/* The per-frequency solution of the coupled system, shared by the response sweep, the
 * attachment outputs and the characteristic function of modes.c. */
#ifndef EQTUNE_SOLVER_INTERNAL_H
#define EQTUNE_SOLVER_INTERNAL_H

#include <complex.h>
#include <lapacke.h>

#include "eqtune/solver.h"
#include "solver/green_internal.h"

/* Response points on a uniform grid x_k = x0 + k·h (k = 0..K) are evaluated by the grid
 * kernel; all others one by one (docs/model.md, "The sweep over response points"). */
enum { EQTUNE_OFF_GRID = -1 };

/* Which implementation of the grid kernel runs: the same arithmetic in both (no FMA:
 * -ffp-contract=off), so both give the same bytes; only the vector width differs. */
typedef enum { EQTUNE_KERNEL_GENERIC = 0, EQTUNE_KERNEL_AVX2 = 1 } eqtune_kernel_isa;

struct eqtune_solver {
  const eqtune_model *model;
  size_t point_count;
  double *points_m;              /* as given */
  size_t *order;                 /* point indices by ascending x (ties: by index) */
  size_t A;                      /* attachment count */
  size_t *src;                   /* attachment indices by ascending x (ties: by index) */
  /* Per point: its grid index or EQTUNE_OFF_GRID, and its segment: the number of attachments
   * at or left of it (an attachment at the point's own x counts as left of it). */
  long *point_k;
  size_t *point_seg;
  /* the grid (grid_ok = 0: every point is evaluated on its own) */
  int grid_ok;
  int grid_dense;                /* each k has exactly one point, and no point is off the grid */
  size_t grid_K;
  double grid_x0, grid_h;
  double grid_dev;               /* bound on |x − (x0 + k h)| over the points on the grid */
  double grid_right;             /* L − (x0 + K h) */
  size_t *grid_seg_begin;        /* [A + 2]: first grid index of segment i; [A+1] = K + 1 */
  size_t *grid_point;            /* [K + 1] point at k (grid_dense only) */
  size_t grid_stride;            /* length of each output row, 4 × the number of blocks */
  double *grid_init;             /* [A + 1][8] per segment: its chains at its first block */
  double *grid_out;              /* 3 rows: Re z, Im z, |z|² per grid index */
  eqtune_kernel_isa isa;
  /* per-frequency sweep state */
  double complex *coef;          /* [A + 1][4] segment coefficients, see solver.c */
  double *grid_coef;             /* [A + 1][8] the same in the grid's frame, re/im */
  double *point_m2;              /* [point_count] |Z/c0|² when points are gathered */
  double complex *response;      /* [point_count] Z/c0 at the points (frf) */
  /* attachment system */
  double *spring_k, *spring_c;   /* [A] elastic units' spring and damper (eqs. (33), (34)) */
  double complex *E;             /* [A][4] basis at the attachments */
  double complex *R;             /* [A][2] e^{κ l_a}, e^{iκ l_a} (1 / E1, 1 / E2) */
  double complex *PE;            /* [A][4] P·E(s_a) */
  double complex *system;        /* A×A, column-major: I − G T */
  double complex *G;             /* A×A, column-major: G(l_a, l_b) */
  double complex *T;             /* [A] force on the body per unit body displacement */
  double complex *C;             /* [A] force on the body from the track, per unit Z_w */
  double complex *Z;             /* [A] body displacement at the attachments */
  double complex *F;             /* [A] attachment forces T Z + C */
  int *ipiv;
  eqtune_green_freq green;
  double solved_omega;           /* frequency of the state above, if have_solution */
  int have_solution;             /* the damped solution at solved_omega is in Z, F */
};

/* Tests only: force the kernel implementation (EQTUNE_KERNEL_AVX2 is ignored where the CPU
 * lacks it). Returns the one now in use. */
eqtune_kernel_isa eqt_solver_set_kernel(eqtune_solver *s, eqtune_kernel_isa isa);

/* Green's function between attachments, T and C at ω (fills s->green, G, T, C). */
eqtune_status eqt_solver_prepare_attachments(eqtune_solver *s, double omega,
                                                int undamped, eqtune_error *err);

#endif
