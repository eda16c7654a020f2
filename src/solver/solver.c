/* The exact frequency response of the coupled vehicle (paper eqs. (8)–(25), errata 1, 4, 5).
 *
 * Per frequency:
 *  1. the Green's function of the bare body (green.c);
 *  2. the attachment system (I − G T) Z = G C (errata 5, the rewriting of eq. (19)): T_a is the
 *     force attachment a exerts on the body per unit body displacement, C_a the force it
 *     passes on from the track; one LAPACK zgesv of size 2 + n;
 *  3. the attachment forces F = T Z + C, after which the body response is the superposition
 *     Z(x) = Σ_a F_a G(x, l_a) (eq. (18)).
 * Step 3 is swept along the body: with G in the decaying-exponential basis, the response is
 * c0 [A(x) + B(x) + C(x) + D(x)] where A, B collect the sources left of x (each decaying as
 * e^{−κ(x−s)}, e^{−iκ(x−s)}) and C, D those right of x. One pass from each end updates these
 * four running sums by multiplying with the exponentials of the gap to the previous event, so
 * the cost is O(points + attachments) multiplications and O(attachments) exponentials.
 */
#include "solver/solver_internal.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

void eqtune_solver_destroy(eqtune_solver *s) {
  if (!s) return;
  free(s->points_m);
  free(s->events);
  free(s->gap_re);
  free(s->gap_im);
  free(s->forward);
  free(s->backward);
  free(s->response);
  free(s->E);
  free(s->PE);
  free(s->system);
  free(s->G);
  free(s->T);
  free(s->C);
  free(s->Z);
  free(s->F);
  free(s->ipiv);
  free(s);
}

static int event_cmp(const void *pa, const void *pb) {
  const eqtune_sweep_event *a = pa, *b = pb;
  if (a->x_m < b->x_m) return -1;
  if (a->x_m > b->x_m) return 1;
  if (a->is_source != b->is_source) return a->is_source ? -1 : 1;
  return a->index < b->index ? -1 : (a->index > b->index);
}

eqtune_status eqtune_solver_create(const eqtune_model *m, size_t n, const double *x_m,
                                   eqtune_solver **out, eqtune_error *err) {
  if (!m || !out || (n && !x_m)) return eqtune_error_set(err, EQTUNE_EINVAL, "solver: NULL argument");
  const double L = m->vehicle.body.length_m;
  for (size_t k = 0; k < n; k++)
    if (!(x_m[k] >= 0.0 && x_m[k] <= L))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "response point %g m is off the body (expected 0 <= x <= %g m)",
                              x_m[k], L);
  eqtune_solver *s = calloc(1, sizeof *s);
  if (!s) return eqtune_error_set(err, EQTUNE_ENOMEM, "solver: out of memory");
  const size_t A = m->attachment_count;
  s->model = m;
  s->point_count = n;
  s->A = A;
  s->event_count = n + A;
  s->points_m = malloc((n ? n : 1) * sizeof *s->points_m);
  s->events = malloc(s->event_count * sizeof *s->events);
  s->gap_re = malloc(s->event_count * sizeof *s->gap_re);
  s->gap_im = malloc(s->event_count * sizeof *s->gap_im);
  s->forward = malloc(s->event_count * sizeof *s->forward);
  s->backward = malloc(s->event_count * sizeof *s->backward);
  s->response = malloc((n ? n : 1) * sizeof *s->response);
  s->E = malloc(4 * A * sizeof *s->E);
  s->PE = malloc(4 * A * sizeof *s->PE);
  s->system = malloc(A * A * sizeof *s->system);
  s->G = malloc(A * A * sizeof *s->G);
  s->T = malloc(A * sizeof *s->T);
  s->C = malloc(A * sizeof *s->C);
  s->Z = malloc(A * sizeof *s->Z);
  s->F = malloc(A * sizeof *s->F);
  s->ipiv = malloc(A * sizeof *s->ipiv);
  if (!s->points_m || !s->events || !s->gap_re || !s->gap_im || !s->forward || !s->backward || !s->response ||
      !s->E || !s->PE || !s->system || !s->G || !s->T || !s->C || !s->Z || !s->F || !s->ipiv) {
    eqtune_solver_destroy(s);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "solver: out of memory");
  }
  if (n) memcpy(s->points_m, x_m, n * sizeof *x_m);
  for (size_t k = 0; k < n; k++)
    s->events[k] = (eqtune_sweep_event){.x_m = x_m[k], .is_source = 0, .index = k};
  for (size_t a = 0; a < A; a++)
    s->events[n + a] = (eqtune_sweep_event){.x_m = m->attachment_x_m[a], .is_source = 1, .index = a};
  qsort(s->events, s->event_count, sizeof *s->events, event_cmp);

  /* The common gap (the response step on a uniform grid) gets its exponentials once per
   * frequency; every other gap its own. Gaps within 1e-12 L of it count as equal: the factor
   * then differs by |κ|·1e-12·L, far below the accuracy asked for. */
  s->common_step_m = 0.0;
  if (s->event_count > 1) {
    /* the most frequent gap between consecutive response points (first gap as tie-break) */
    double best = 0.0;
    size_t best_count = 0;
    for (size_t e = 1; e < s->event_count && e < 64; e++) {
      const double gap = s->events[e].x_m - s->events[e - 1].x_m;
      size_t c = 0;
      for (size_t f = 1; f < s->event_count; f++)
        if (fabs(s->events[f].x_m - s->events[f - 1].x_m - gap) <= 1e-12 * L) c++;
      if (gap > 0.0 && c > best_count) { best = gap; best_count = c; }
    }
    s->common_step_m = best;
  }
  for (size_t e = 0; e < s->event_count; e++) {
    const double gap = s->events[e].x_m - (e ? s->events[e - 1].x_m : 0.0);
    s->events[e].gap_class = gap == 0.0 ? 0
                             : (s->common_step_m > 0.0 && fabs(gap - s->common_step_m) <= 1e-12 * L)
                                 ? 1
                                 : 2;
  }
  /* uniform runs, for the tight loops of the sweep */
  for (size_t e = s->event_count; e-- > 0;) {
    eqtune_sweep_event *ev = &s->events[e];
    const int fwd_ok = !ev->is_source && ev->gap_class == 1;
    ev->forward_run = fwd_ok ? 1 + (e + 1 < s->event_count ? s->events[e + 1].forward_run : 0) : 0;
  }
  for (size_t e = 0; e < s->event_count; e++) {
    eqtune_sweep_event *ev = &s->events[e];
    const int bwd_ok = !ev->is_source && e + 1 < s->event_count && s->events[e + 1].gap_class == 1;
    ev->backward_run = bwd_ok ? 1 + (e > 0 ? s->events[e - 1].backward_run : 0) : 0;
  }
  s->have_solution = 0;
  *out = s;
  return EQTUNE_OK;
}

size_t eqtune_solver_point_count(const eqtune_solver *s) { return s->point_count; }
const double *eqtune_solver_points(const eqtune_solver *s) { return s->points_m; }

eqtune_status eqtune_solver_prepare_attachments(eqtune_solver *s, double omega, int undamped,
                                                eqtune_error *err) {
  const eqtune_model *m = s->model;
  const eqtune_vehicle *v = &m->vehicle;
  const size_t A = s->A;
  eqtune_status st =
      undamped ? eqtune_green_prepare_D(v->body.length_m, m->rho_kg_m, omega,
                                        v->body.bending_stiffness_Nm2, &s->green, err)
               : eqtune_green_prepare(m, omega, &s->green, err);
  if (st != EQTUNE_OK) return st;
  const eqtune_green_freq *g = &s->green;
  const double w2 = omega * omega;

  /* Basis at each attachment, and P·E for the boundary correction. */
  for (size_t a = 0; a < A; a++) {
    double complex *E = &s->E[4 * a], *PE = &s->PE[4 * a];
    eqtune_green_basis(g, m->attachment_x_m[a], E);
    for (int r = 0; r < 4; r++)
      PE[r] = g->P[r][0] * E[0] + g->P[r][1] * E[1] + g->P[r][2] * E[2] + g->P[r][3] * E[3];
  }
  /* G(l_a, l_b): the infinite-beam part from the basis itself: for l_a >= l_b,
   * e^{−κ(l_a−l_b)} = E1(a)/E1(b) = E1(a)·E3(b)/e^{−κL} (E3 = e^{−κL}/E1), exact in relative
   * terms, with no new exponential and no division per pair. */
  const double complex inv_eL = 1.0 / g->eL, inv_fL = 1.0 / g->fL;
  for (size_t b = 0; b < A; b++) {
    for (size_t a = b; a < A; a++) {
      const double complex *Ea = &s->E[4 * a], *Eb = &s->E[4 * b];
      double complex inf_part;
      if (m->attachment_x_m[a] >= m->attachment_x_m[b])
        inf_part = Ea[0] * Eb[2] * inv_eL + I * (Ea[1] * Eb[3] * inv_fL);
      else
        inf_part = Eb[0] * Ea[2] * inv_eL + I * (Eb[1] * Ea[3] * inv_fL);
      const double complex *PEb = &s->PE[4 * b];
      const double complex corr = Ea[0] * PEb[0] + Ea[1] * PEb[1] + Ea[2] * PEb[2] + Ea[3] * PEb[3];
      const double complex gab = g->c0 * (inf_part + corr);
      s->G[a + A * b] = gab;
      s->G[b + A * a] = gab; /* G is symmetric (Maxwell–Betti) */
    }
  }

  /* T and C (errata 5). Bogie: Z_b = K_s Z(l_b) + K_p Σ Z_w (eqs. (9), (13)), so the secondary
   * spring pushes the body with Λs (Z_b − Z) = Λs (K_s − 1) Z + Λs K_p Σ Z_w. */
  const eqtune_bogies *bg = &v->bogies;
  const double complex Ls = undamped ? bg->secondary.stiffness_N_m
                                     : CMPLX(bg->secondary.stiffness_N_m, omega * bg->secondary.damping_Ns_m);
  const double complex Lp = undamped ? bg->primary.stiffness_N_m
                                     : CMPLX(bg->primary.stiffness_N_m, omega * bg->primary.damping_Ns_m);
  const double complex den = Ls + 2.0 * Lp - bg->mass_kg * w2;
  const double complex Ks = Ls / den, Kp = Lp / den;
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++) {
    s->T[i] = Ls * (Ks - 1.0);
    s->C[i] = Ls * Kp * (undamped ? 0.0 : eqtune_model_bogie_input(m, i, omega));
  }
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const size_t a = EQTUNE_BOGIE_COUNT + j;
    s->C[a] = 0.0;
    if (e->mount == EQTUNE_MOUNT_RIGID) {
      s->T[a] = e->mass_kg * w2; /* the limit of the elastic T as k → ∞ */
    } else {
      double k, c;
      eqtune_equipment_spring(e, &k, &c);
      const double complex Lj = undamped ? k : CMPLX(k, omega * c);
      /* Λj (K_j − 1) with K_j = Λj / (Λj − m ω²) (eq. (13), errata 1) */
      s->T[a] = Lj * e->mass_kg * w2 / (Lj - e->mass_kg * w2);
    }
  }
  /* (I − G T) column-major */
  for (size_t b = 0; b < A; b++)
    for (size_t a = 0; a < A; a++)
      s->system[a + A * b] = (a == b ? 1.0 : 0.0) - s->G[a + A * b] * s->T[b];
  return EQTUNE_OK;
}

/* Solve the attachment system at ω and the attachment forces. */
static eqtune_status solve_attachments(eqtune_solver *s, double omega, eqtune_error *err) {
  if (s->have_solution && s->solved_omega == omega) return EQTUNE_OK;
  s->have_solution = 0;
  eqtune_status st = eqtune_solver_prepare_attachments(s, omega, 0, err);
  if (st != EQTUNE_OK) return st;
  const size_t A = s->A;
  for (size_t a = 0; a < A; a++) {
    double complex r = 0.0;
    for (size_t b = 0; b < EQTUNE_BOGIE_COUNT; b++) r += s->G[a + A * b] * s->C[b];
    s->Z[a] = r;
  }
  const int info = eqtune_dense_solve((int)A, 1, s->system, s->Z, s->ipiv);
  if (info != 0)
    return eqtune_error_set(err, EQTUNE_ENUMERIC,
                            "attachment system is singular at %.17g Hz (zgesv info %d)",
                            omega / 6.283185307179586, (int)info);
  for (size_t a = 0; a < A; a++) {
    s->F[a] = s->T[a] * s->Z[a] + s->C[a];
    if (!isfinite(creal(s->F[a])) || !isfinite(cimag(s->F[a])))
      return eqtune_error_set(err, EQTUNE_ENUMERIC, "non-finite attachment force at %.17g Hz",
                              omega / 6.283185307179586);
  }
  s->solved_omega = omega;
  s->have_solution = 1;
  return EQTUNE_OK;
}

/* One step of a running sum: (r, i) *= (gr, gi), in real arithmetic so that the compiler keeps
 * the sums in registers (C99 complex multiplication would also test for NaN/Inf). */
#define EQTUNE_CMUL_INPLACE(r, i, gr, gi) \
  do {                                    \
    const double t_ = (r) * (gr) - (i) * (gi); \
    (i) = (r) * (gi) + (i) * (gr);        \
    (r) = t_;                             \
  } while (0)

/* What a pass does at a response point: store the sum of its two running sums (`store`, two
 * doubles per event), or, in the right-to-left pass of an envelope, add the left-to-right part
 * `fwd` and keep only |Z/c0|² (`m2`, one double per event). Inlined with constant NULLs, so
 * each call site compiles to one branch-free loop. */
static inline void emit(size_t e, double re, double im, double *store, const double *fwd,
                        double *m2) {
  if (store) {
    store[2 * e] = re;
    store[2 * e + 1] = im;
  } else {
    const double zr = fwd[2 * e] + re, zi = fwd[2 * e + 1] + im;
    m2[e] = zr * zr + zi * zi;
  }
}

/* A uniform run of `n` point events starting at event e0 and going in direction dir (+1 or
 * −1): at each, z ← z·α and emit. The two running sums are advanced together as 2-lane
 * vectors (re of both, im of both: GCC/Clang vector extensions, plain SSE2 on x86-64), which
 * halves the multiplications. The multiplications of one sum form a dependency chain, so even
 * and odd points advance in two independent chains by α²: the loop is bound by the latency of
 * a multiply-add, and two chains halve it. */
typedef double eqtune_v2 __attribute__((vector_size(16)));

static inline void uniform_run(size_t n, double *z, const double *alpha, size_t e0, int dir,
                               double *store, const double *fwd, double *m2) {
  /* lanes: [0] the e^{−κ·} sum, [1] the e^{−iκ·} sum */
  eqtune_v2 ar = {z[0], z[2]}, ai = {z[1], z[3]};
  const eqtune_v2 gr = {alpha[0], alpha[2]}, gi = {alpha[1], alpha[3]};
#define EQTUNE_V2_STEP(xr, xi, fr, fi)              \
  do {                                              \
    const eqtune_v2 t_ = (xr) * (fr) - (xi) * (fi); \
    (xi) = (xr) * (fi) + (xi) * (fr);               \
    (xr) = t_;                                      \
  } while (0)
  EQTUNE_V2_STEP(ar, ai, gr, gi);
  emit(e0, ar[0] + ar[1], ai[0] + ai[1], store, fwd, m2);
  if (n >= 2) {
    /* odd chain one step ahead, both then step by α² */
    eqtune_v2 br = ar, bi = ai;
    EQTUNE_V2_STEP(br, bi, gr, gi);
    emit(e0 + (size_t)dir, br[0] + br[1], bi[0] + bi[1], store, fwd, m2);
    eqtune_v2 hr = gr, hi = gi;
    EQTUNE_V2_STEP(hr, hi, gr, gi);
    size_t k = 2;
    for (; k + 1 < n; k += 2) {
      EQTUNE_V2_STEP(ar, ai, hr, hi);
      EQTUNE_V2_STEP(br, bi, hr, hi);
      const size_t e = e0 + (size_t)dir * k; /* wraps correctly for dir = −1 */
      emit(e, ar[0] + ar[1], ai[0] + ai[1], store, fwd, m2);
      emit(e + (size_t)dir, br[0] + br[1], bi[0] + bi[1], store, fwd, m2);
    }
    if (k < n) { /* one more even point: the last */
      EQTUNE_V2_STEP(ar, ai, hr, hi);
      emit(e0 + (size_t)dir * k, ar[0] + ar[1], ai[0] + ai[1], store, fwd, m2);
    } else { /* the odd chain holds the last point */
      ar = br;
      ai = bi;
    }
  }
#undef EQTUNE_V2_STEP
  z[0] = ar[0]; z[1] = ai[0]; z[2] = ar[1]; z[3] = ai[1];
}

/* The sweep (see the file comment). With m2 == NULL it leaves, for every response-point event
 * e, forward[e] + backward[e] = Z(x)/c0; with m2 it leaves m2[e] = |Z(x)/c0|² instead of
 * backward[e] (−1 at source events). */
static void sweep(eqtune_solver *s, double *m2) {
  const eqtune_green_freq *g = &s->green;
  const size_t ne = s->event_count;
  const eqtune_sweep_event *ev = s->events;
  double *gr = (double *)s->gap_re, *gi = (double *)s->gap_im;
  double complex step_re = 1.0, step_im = 1.0;
  if (s->common_step_m > 0.0) eqtune_exp_pair(g->kappa, s->common_step_m, &step_re, &step_im);
  const double alpha[4] = {creal(step_re), cimag(step_re), creal(step_im), cimag(step_im)};
  /* factors of the gaps that are not the common step (around sources, the last point) */
  for (size_t e = 0; e < ne; e++) {
    if (ev[e].gap_class == 2) {
      double complex f1, f2;
      eqtune_exp_pair(g->kappa, ev[e].x_m - (e ? ev[e - 1].x_m : 0.0), &f1, &f2);
      gr[2 * e] = creal(f1); gr[2 * e + 1] = cimag(f1); gi[2 * e] = creal(f2); gi[2 * e + 1] = cimag(f2);
    }
  }
  /* W = P Σ_a F_a E(l_a): the boundary correction, four sources at the ends. */
  double complex W[4] = {0, 0, 0, 0};
  for (size_t a = 0; a < s->A; a++)
    for (int r = 0; r < 4; r++) W[r] += s->F[a] * s->PE[4 * a + r];
  const double *Fd = (const double *)s->F;
  double *fwd = (double *)s->forward, *bwd = (double *)s->backward;

  /* Left to right: sources at or left of x; ψ1, ψ2 start at x = 0. */
  double z[4] = {creal(W[0]), cimag(W[0]), creal(W[1]), cimag(W[1])};
  for (size_t e = 0; e < ne;) {
    if (ev[e].forward_run > 0) {
      const size_t n = ev[e].forward_run;
      uniform_run(n, z, alpha, e, +1, fwd, NULL, NULL);
      e += n;
      continue;
    }
    if (ev[e].gap_class == 1) {
      EQTUNE_CMUL_INPLACE(z[0], z[1], alpha[0], alpha[1]);
      EQTUNE_CMUL_INPLACE(z[2], z[3], alpha[2], alpha[3]);
    } else if (ev[e].gap_class == 2) {
      EQTUNE_CMUL_INPLACE(z[0], z[1], gr[2 * e], gr[2 * e + 1]);
      EQTUNE_CMUL_INPLACE(z[2], z[3], gi[2 * e], gi[2 * e + 1]);
    }
    if (ev[e].is_source) {
      const double fr = Fd[2 * ev[e].index], fi = Fd[2 * ev[e].index + 1];
      z[0] += fr; z[1] += fi;
      z[2] -= fi; z[3] += fr; /* + i·F */
    } else {
      emit(e, z[0] + z[2], z[1] + z[3], fwd, NULL, NULL);
    }
    e++;
  }
  /* Right to left: sources strictly right of x; ψ3, ψ4 start at x = L. The gap from an event
   * to its right neighbour is the one stored with that neighbour. */
  z[0] = creal(W[2]); z[1] = cimag(W[2]); z[2] = creal(W[3]); z[3] = cimag(W[3]);
  if (ev[ne - 1].x_m != g->length_m) {
    double complex f1, f2;
    eqtune_exp_pair(g->kappa, g->length_m - ev[ne - 1].x_m, &f1, &f2);
    EQTUNE_CMUL_INPLACE(z[0], z[1], creal(f1), cimag(f1));
    EQTUNE_CMUL_INPLACE(z[2], z[3], creal(f2), cimag(f2));
  }
  for (size_t e = ne; e-- > 0;) {
    if (ev[e].backward_run > 0) {
      const size_t n = ev[e].backward_run;
      if (m2) uniform_run(n, z, alpha, e, -1, NULL, fwd, m2);
      else uniform_run(n, z, alpha, e, -1, bwd, NULL, NULL);
      e -= n - 1;
      continue;
    }
    if (e + 1 < ne) {
      const int cls = ev[e + 1].gap_class;
      if (cls == 1) {
        EQTUNE_CMUL_INPLACE(z[0], z[1], alpha[0], alpha[1]);
        EQTUNE_CMUL_INPLACE(z[2], z[3], alpha[2], alpha[3]);
      } else if (cls == 2) {
        EQTUNE_CMUL_INPLACE(z[0], z[1], gr[2 * (e + 1)], gr[2 * (e + 1) + 1]);
        EQTUNE_CMUL_INPLACE(z[2], z[3], gi[2 * (e + 1)], gi[2 * (e + 1) + 1]);
      }
    }
    if (ev[e].is_source) {
      const double fr = Fd[2 * ev[e].index], fi = Fd[2 * ev[e].index + 1];
      z[0] += fr; z[1] += fi;
      z[2] -= fi; z[3] += fr;
      if (m2) m2[e] = -1.0;
    } else if (m2) {
      emit(e, z[0] + z[2], z[1] + z[3], NULL, fwd, m2);
    } else {
      emit(e, z[0] + z[2], z[1] + z[3], bwd, NULL, NULL);
    }
  }
}

/* Body displacement at every response point into s->response (in the order given). */
static void sweep_response(eqtune_solver *s) {
  sweep(s, NULL);
  const double c0r = creal(s->green.c0), c0i = cimag(s->green.c0);
  const double *fwd = (const double *)s->forward, *bwd = (const double *)s->backward;
  double *resp = (double *)s->response;
  for (size_t e = 0; e < s->event_count; e++) {
    if (s->events[e].is_source) continue;
    const double zr = fwd[2 * e] + bwd[2 * e], zi = fwd[2 * e + 1] + bwd[2 * e + 1];
    const size_t k = s->events[e].index;
    resp[2 * k] = c0r * zr - c0i * zi;
    resp[2 * k + 1] = c0r * zi + c0i * zr;
  }
}

/* Multiply by (iω)^p for velocity and acceleration. */
static double complex quantity_factor(eqtune_quantity q, double omega) {
  switch (q) {
  case EQTUNE_QUANTITY_VELOCITY: return CMPLX(0.0, omega);
  case EQTUNE_QUANTITY_ACCELERATION: return -omega * omega;
  default: return 1.0;
  }
}

static eqtune_status check_quantity(eqtune_quantity q, eqtune_error *err) {
  if ((unsigned)q >= EQTUNE_QUANTITY_COUNT)
    return eqtune_error_set(err, EQTUNE_EINVAL, "unknown quantity %d", (int)q);
  return EQTUNE_OK;
}

static const double TWO_PI = 6.283185307179586476925286766559;

eqtune_status eqtune_solver_frf(eqtune_solver *s, double f_Hz, eqtune_quantity q, double *h,
                                eqtune_error *err) {
  eqtune_status st = check_quantity(q, err);
  if (st != EQTUNE_OK) return st;
  const double omega = TWO_PI * f_Hz;
  if ((st = solve_attachments(s, omega, err)) != EQTUNE_OK) return st;
  sweep_response(s);
  const double complex qf = quantity_factor(q, omega);
  for (size_t k = 0; k < s->point_count; k++) {
    const double complex z = qf * s->response[k];
    h[2 * k] = creal(z);
    h[2 * k + 1] = cimag(z);
  }
  return EQTUNE_OK;
}

eqtune_status eqtune_solver_envelope(eqtune_solver *s, double f_Hz, eqtune_quantity q,
                                     double *value, double *position_m, eqtune_error *err) {
  eqtune_status st = check_quantity(q, err);
  if (st != EQTUNE_OK) return st;
  if (s->point_count == 0) return eqtune_error_set(err, EQTUNE_EINVAL, "no response points");
  const double omega = TWO_PI * f_Hz;
  if ((st = solve_attachments(s, omega, err)) != EQTUNE_OK) return st;
  /* |Z| = |c0|·|forward + backward|: the sweep leaves |Z/c0|² per event (−1 at sources);
   * scale once at the end. Values within 1e-12 (relative) of the best so far are ties, and a
   * tie goes to the point met first along the body: on a symmetric vehicle the two ends are
   * equal up to rounding, and the reported position must not depend on it. */
  double *m2 = (double *)s->backward; /* reused as |Z/c0|² per event */
  sweep(s, m2);
  double best = -1.0;
  size_t best_e = 0;
  for (size_t e = 0; e < s->event_count; e++)
    if (m2[e] > best * (1.0 + 2e-12)) { best = m2[e]; best_e = e; }
  const size_t best_k = s->events[best_e].index;
  best *= creal(s->green.c0) * creal(s->green.c0) + cimag(s->green.c0) * cimag(s->green.c0);
  const double scale = q == EQTUNE_QUANTITY_DISPLACEMENT ? 1.0
                       : q == EQTUNE_QUANTITY_VELOCITY   ? omega
                                                         : omega * omega;
  *value = scale * sqrt(best);
  if (position_m) *position_m = s->points_m[best_k];
  return EQTUNE_OK;
}

eqtune_status eqtune_solver_attachments(eqtune_solver *s, double f_Hz, eqtune_quantity q,
                                        double *bogie_reim, double *equipment_reim,
                                        double *body_reim, eqtune_error *err) {
  eqtune_status st = check_quantity(q, err);
  if (st != EQTUNE_OK) return st;
  const double omega = TWO_PI * f_Hz;
  if ((st = solve_attachments(s, omega, err)) != EQTUNE_OK) return st;
  const eqtune_model *m = s->model;
  const eqtune_vehicle *v = &m->vehicle;
  const double complex qf = quantity_factor(q, omega);
  const double w2 = omega * omega;
  const eqtune_bogies *bg = &v->bogies;
  const double complex Ls = CMPLX(bg->secondary.stiffness_N_m, omega * bg->secondary.damping_Ns_m);
  const double complex Lp = CMPLX(bg->primary.stiffness_N_m, omega * bg->primary.damping_Ns_m);
  const double complex den = Ls + 2.0 * Lp - bg->mass_kg * w2;
  for (int i = 0; i < EQTUNE_BOGIE_COUNT && bogie_reim; i++) {
    /* eq. (9) */
    const double complex zb = (Ls * s->Z[i] + Lp * eqtune_model_bogie_input(m, i, omega)) / den;
    bogie_reim[2 * i] = creal(qf * zb);
    bogie_reim[2 * i + 1] = cimag(qf * zb);
  }
  for (size_t j = 0; j < v->equipment_count && equipment_reim; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const double complex zb = s->Z[EQTUNE_BOGIE_COUNT + j];
    double complex ze = zb;
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      double k, c;
      eqtune_equipment_spring(e, &k, &c);
      const double complex Lj = CMPLX(k, omega * c);
      ze = Lj * zb / (Lj - e->mass_kg * w2); /* eq. (10) */
    }
    equipment_reim[2 * j] = creal(qf * ze);
    equipment_reim[2 * j + 1] = cimag(qf * ze);
  }
  for (size_t a = 0; a < s->A && body_reim; a++) {
    body_reim[2 * a] = creal(qf * s->Z[a]);
    body_reim[2 * a + 1] = cimag(qf * s->Z[a]);
  }
  return EQTUNE_OK;
}

eqtune_status eqtune_green(const eqtune_model *m, double f_Hz, double x, double xi, double *g,
                           eqtune_error *err) {
  eqtune_green_freq gf;
  eqtune_status st = eqtune_green_prepare(m, TWO_PI * f_Hz, &gf, err);
  if (st != EQTUNE_OK) return st;
  const double complex v = eqtune_green_eval(&gf, x, xi, 0);
  g[0] = creal(v);
  g[1] = cimag(v);
  return EQTUNE_OK;
}

eqtune_status eqtune_green_derivatives(const eqtune_model *m, double f_Hz, double x, double xi,
                                       double *g, eqtune_error *err) {
  eqtune_green_freq gf;
  eqtune_status st = eqtune_green_prepare(m, TWO_PI * f_Hz, &gf, err);
  if (st != EQTUNE_OK) return st;
  for (int n = 0; n < 4; n++) {
    const double complex v = eqtune_green_eval(&gf, x, xi, n);
    g[2 * n] = creal(v);
    g[2 * n + 1] = cimag(v);
  }
  return EQTUNE_OK;
}
