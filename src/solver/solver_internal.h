/* The per-frequency solution of the coupled system, shared by the response sweep, the
 * attachment outputs and the characteristic function of modes.c. */
#ifndef EQTUNE_SOLVER_INTERNAL_H
#define EQTUNE_SOLVER_INTERNAL_H

#include <complex.h>
#include <lapacke.h>

#include "eqtune/solver.h"
#include "solver/green_internal.h"

/* One entry of the sweep along the body: a response point or an attachment (a source), in
 * ascending x; at equal x a source comes first, so that it counts as "left of" the point. */
typedef struct {
  double x_m;
  int is_source;
  size_t index;  /* response point index (as given) or attachment index */
  int gap_class; /* gap to the previous event: 0 none, 1 the common step, 2 its own */
  /* Lengths of the uniform runs that start here: forward_run = number of consecutive point
   * events e, e+1, ... each reached from its predecessor by the common step; backward_run =
   * number of consecutive point events e, e−1, ... each reached from its successor by the
   * common step. 0 where no such run starts. */
  size_t forward_run, backward_run;
} eqtune_sweep_event;

struct eqtune_solver {
  const eqtune_model *model;
  size_t point_count;
  double *points_m;              /* as given */
  size_t event_count;
  eqtune_sweep_event *events;
  double common_step_m;          /* most frequent gap between events, reused factor */
  double complex *gap_re, *gap_im; /* per event: e^{−κΔ}, e^{−iκΔ} to the previous event */
  double complex *forward;       /* per event: left-to-right part of Z/c0 */
  double complex *backward;      /* per event: right-to-left part of Z/c0 */
  double complex *response;      /* per point (as given): body displacement Z(x_k) */
  /* attachment system, A = attachment count */
  size_t A;
  double complex *E;             /* [A][4] basis at the attachments */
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

/* Green's function between attachments, T and C at ω (fills s->green, G, T, C). */
eqtune_status eqtune_solver_prepare_attachments(eqtune_solver *s, double omega,
                                                int undamped, eqtune_error *err);

#endif
