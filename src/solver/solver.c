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
#include <stdlib.h>
#include <string.h>

void eqtune_solver_destroy(eqtune_solver *s) {
  if (!s) return;
  free(s->points_m);
  free(s->events);
  free(s->gap_re);
  free(s->gap_im);
  free(s->forward);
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
  if (!s->points_m || !s->events || !s->gap_re || !s->gap_im || !s->forward || !s->response ||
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
  s->solved_omega = 0.0;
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
  /* G(l_a, l_b): the infinite-beam part from ratios of the basis (e^{−κ|l_a−l_b|} =
   * E1(a)/E1(b) for l_a >= l_b), exact in relative terms and free of new exponentials. */
  for (size_t b = 0; b < A; b++) {
    for (size_t a = b; a < A; a++) {
      const double complex *Ea = &s->E[4 * a], *Eb = &s->E[4 * b];
      double complex inf_part;
      if (m->attachment_x_m[a] >= m->attachment_x_m[b])
        inf_part = Ea[0] / Eb[0] + I * (Ea[1] / Eb[1]);
      else
        inf_part = Eb[0] / Ea[0] + I * (Eb[1] / Ea[1]);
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
  if (s->solved_omega == omega) return EQTUNE_OK;
  s->solved_omega = 0.0;
  eqtune_status st = eqtune_solver_prepare_attachments(s, omega, 0, err);
  if (st != EQTUNE_OK) return st;
  const size_t A = s->A;
  for (size_t a = 0; a < A; a++) {
    double complex r = 0.0;
    for (size_t b = 0; b < EQTUNE_BOGIE_COUNT; b++) r += s->G[a + A * b] * s->C[b];
    s->Z[a] = r;
  }
  lapack_int info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, (lapack_int)A, 1,
                                       (lapack_complex_double *)s->system, (lapack_int)A, s->ipiv,
                                       (lapack_complex_double *)s->Z, (lapack_int)A);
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
  return EQTUNE_OK;
}

/* The sweep: body displacement at every response point into s->response. */
static void sweep_response(eqtune_solver *s) {
  const eqtune_green_freq *g = &s->green;
  const size_t ne = s->event_count;
  const eqtune_sweep_event *ev = s->events;
  double complex *gr = s->gap_re, *gi = s->gap_im;
  double complex step_re = 1.0, step_im = 1.0;
  if (s->common_step_m > 0.0) eqtune_exp_pair(g->kappa, s->common_step_m, &step_re, &step_im);
  for (size_t e = 0; e < ne; e++) {
    switch (ev[e].gap_class) {
    case 0: gr[e] = 1.0; gi[e] = 1.0; break;
    case 1: gr[e] = step_re; gi[e] = step_im; break;
    default:
      eqtune_exp_pair(g->kappa, ev[e].x_m - (e ? ev[e - 1].x_m : 0.0), &gr[e], &gi[e]);
    }
  }
  /* W = P Σ_a F_a E(l_a): the boundary correction expressed as four sources at the ends. */
  double complex W[4] = {0, 0, 0, 0};
  for (size_t a = 0; a < s->A; a++)
    for (int r = 0; r < 4; r++) W[r] += s->F[a] * s->PE[4 * a + r];

  /* Left to right: sources at or left of x. The ψ1, ψ2 corrections start at x = 0. */
  double complex a1 = W[0], a2 = W[1];
  for (size_t e = 0; e < ne; e++) {
    a1 *= gr[e];
    a2 *= gi[e];
    if (ev[e].is_source) {
      const double complex f = s->F[ev[e].index];
      a1 += f;
      a2 += I * f;
    } else {
      s->forward[e] = a1 + a2;
    }
  }
  /* Right to left: sources strictly right of x, and the ψ3, ψ4 corrections from x = L. */
  const double L = g->length_m;
  double complex r1 = W[2], r2 = W[3];
  double x_prev = L;
  for (size_t e = ne; e-- > 0;) {
    const double x = ev[e].x_m;
    /* gap from x to the event on the right: the factor stored with that event */
    if (e + 1 < ne) {
      r1 *= gr[e + 1];
      r2 *= gi[e + 1];
    } else if (x_prev != x) {
      double complex f1, f2;
      eqtune_exp_pair(g->kappa, x_prev - x, &f1, &f2);
      r1 *= f1;
      r2 *= f2;
    }
    if (ev[e].is_source) {
      const double complex f = s->F[ev[e].index];
      r1 += f;
      r2 += I * f;
    } else {
      s->response[ev[e].index] = g->c0 * (s->forward[e] + r1 + r2);
    }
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
  sweep_response(s);
  /* compare |Z|², take one square root */
  double best = -1.0;
  size_t best_k = 0;
  for (size_t k = 0; k < s->point_count; k++) {
    const double complex z = s->response[k];
    const double m2 = creal(z) * creal(z) + cimag(z) * cimag(z);
    if (m2 > best) { best = m2; best_k = k; }
  }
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
