/* The exact frequency response of the coupled vehicle (paper eqs. (8)–(25), errata 1, 4, 5).
 *
 * Per frequency:
 *  1. the Green's function of the bare body (green.c);
 *  2. the attachment system (I − G T) Z = G C (errata 5, the rewriting of eq. (19)): T_a is the
 *     force attachment a exerts on the body per unit body displacement, C_a the force it
 *     passes on from the track; one dense solve of size 2 + n;
 *  3. the attachment forces F = T Z + C, after which the body response is the superposition
 *     Z(x) = Σ_a F_a G(x, l_a) (eq. (18)).
 *
 * Step 3 (docs/model.md, "The sweep over response points"). With G in the decaying-exponential
 * basis, between two neighbouring attachments ("segment" i: the i attachments at or left of x
 * are the same for every x in it) the response is
 *
 *   Z(x)/c0 = e^{−κx} A1_i + e^{−iκx} A2_i + e^{−κ(L−x)} B1_i + e^{−iκ(L−x)} B2_i,
 *
 *   A1_i = W1 + Σ_{left} F_a e^{κ l_a},        A2_i = W2 + i Σ_{left} F_a e^{iκ l_a},
 *   B1_i = W3 + Σ_{right} F_a e^{κ(L−l_a)},    B2_i = W4 + i Σ_{right} F_a e^{iκ(L−l_a)},
 *
 * W = P Σ_a F_a E(l_a): four coefficients per segment, O(attachments) work per frequency. Each
 * term is the same sum as in the physical frame times one common factor, so its rounding is
 * relative to the same largest term and nothing cancels that did not cancel there; with
 * κL <= 300 the factors stay far inside the double range.
 *
 * On a uniform grid x_k = x0 + k h (the envelope's response points), e^{−κ x_k} = e^{−κ x0} α1^k
 * and e^{−κ(L−x_k)} = e^{−κ(L − x0 − Kh)} α1^{K−k} with α1 = e^{−κh} (α2 = e^{−iκh} likewise),
 *
 *   Z(x_k)/c0 = α1^k a1 + α2^k a2 + α1^{K−k} b1 + α2^{K−k} b2      (a, b: A, B in that frame),
 *
 * so each of the four terms is geometric in k: carried block by block (4 points) as a 4-lane
 * vector times α^4 (left terms) or α^−4 (right terms), four chains independent of one another,
 * a loop bound by throughput, four points per AVX2 instruction, instead of the running sums'
 * chain of dependent multiplications (see "the grid kernel" below). One exponential pair per
 * frequency (α) replaces the two per attachment of the gaps around it. Points off the grid (or
 * any point set that is not one) are evaluated one by one from the same coefficients, one
 * exponential pair each.
 */
#include "solver/solver_internal.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define EQTUNE_HAVE_AVX2_KERNEL 1
#else
#define EQTUNE_HAVE_AVX2_KERNEL 0
#endif

void eqtune_solver_destroy(eqtune_solver *s) {
  if (!s) return;
  free(s->points_m);
  free(s->order);
  free(s->src);
  free(s->point_k);
  free(s->point_seg);
  free(s->grid_seg_begin);
  free(s->grid_point);
  free(s->grid_init);
  free(s->grid_out);
  free(s->coef);
  free(s->grid_coef);
  free(s->point_m2);
  free(s->response);
  free(s->spring_k);
  free(s->spring_c);
  free(s->E);
  free(s->R);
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

/* Sorting points by (x, index): the order in which the envelope's tie rule meets them. */
typedef struct {
  double x;
  size_t index;
} keyed_point;

static int keyed_cmp(const void *pa, const void *pb) {
  const keyed_point *a = pa, *b = pb;
  if (a->x < b->x) return -1;
  if (a->x > b->x) return 1;
  return a->index < b->index ? -1 : (a->index > b->index);
}

static eqtune_kernel_isa detect_isa(void) {
#if EQTUNE_HAVE_AVX2_KERNEL
  /* libgcc's check includes the OS support for the AVX state (XGETBV) */
  if (__builtin_cpu_supports("avx2")) return EQTUNE_KERNEL_AVX2;
#endif
  return EQTUNE_KERNEL_GENERIC;
}

eqtune_kernel_isa eqt_solver_set_kernel(eqtune_solver *s, eqtune_kernel_isa isa) {
  s->isa = isa == EQTUNE_KERNEL_AVX2 ? detect_isa() : EQTUNE_KERNEL_GENERIC;
  return s->isa;
}

/* Find the uniform grid x_k = x0 + k h that the sorted points lie on, if any, and set
 * point_k, grid_*. A point is on the grid when it is within a few ulps of x0 + k h: the kernel
 * evaluates at x0 + k h exactly, which changes Z by about |κ|·grid_dev relative, and the
 * envelope checks that bound per frequency (grid_usable). `xs` are the points in order. */
static eqtune_status grid_detect(eqtune_solver *s, const double *xs) {
  const size_t n = s->point_count;
  const double L = s->model->vehicle.body.length_m;
  for (size_t p = 0; p < n; p++) s->point_k[p] = EQTUNE_OFF_GRID;
  s->grid_ok = 0;
  s->grid_dense = 0;
  if (n < 2) return EQTUNE_OK;
  /* the most frequent gap between distinct neighbours (candidates: the first 64 gaps) */
  double h0 = 0.0;
  size_t best_count = 0;
  for (size_t e = 1; e < n && e < 64; e++) {
    const double gap = xs[e] - xs[e - 1];
    if (!(gap > 0.0)) continue;
    size_t c = 0;
    for (size_t f = 1; f < n; f++)
      if (fabs(xs[f] - xs[f - 1] - gap) <= 1e-9 * gap) c++;
    if (c > best_count) { best_count = c; h0 = gap; }
  }
  if (!(h0 > 0.0)) return EQTUNE_OK;
  const double x0 = xs[0];
  /* the last point on the coarse grid fixes h = (x_K − x0)/K, good to an ulp over the grid */
  double kmax = 0.0, xK = x0;
  for (size_t i = 0; i < n; i++) {
    const double t = (xs[i] - x0) / h0, kk = nearbyint(t);
    if (fabs(t - kk) <= 1e-6 && kk > kmax) { kmax = kk; xK = xs[i]; }
  }
  /* a grid far sparser than the points (or absurdly long) is not worth sweeping */
  if (kmax < 1.0 || kmax > 4.0 * (double)n + 64.0) return EQTUNE_OK;
  const size_t K = (size_t)kmax;
  const double h = (xK - x0) / (double)K;
  const double xmax = fmax(fabs(x0), fmax(fabs(xK), L));
  const double tol = 8.0 * DBL_EPSILON * xmax;
  double dev = 0.0;
  size_t on = 0;
  for (size_t p = 0; p < n; p++) {
    const double x = s->points_m[p], t = (x - x0) / h, kk = nearbyint(t);
    if (!(kk >= 0.0 && kk <= kmax)) continue;
    const double d = fabs(x - (x0 + kk * h));
    if (d <= tol) {
      s->point_k[p] = (long)kk;
      dev = fmax(dev, d);
      on++;
    }
  }
  if (on < 4 || (double)K + 1.0 > 4.0 * (double)on + 64.0) {
    for (size_t p = 0; p < n; p++) s->point_k[p] = EQTUNE_OFF_GRID;
    return EQTUNE_OK;
  }
  double right = L - (x0 + (double)K * h);
  if (fabs(right) <= tol) { dev += fabs(right); right = 0.0; }
  s->grid_x0 = x0;
  s->grid_h = h;
  s->grid_K = K;
  s->grid_right = right;
  /* + the rounding of the deviations computed above */
  s->grid_dev = dev + 4.0 * DBL_EPSILON * xmax;
  s->grid_stride = (K + 1 + 3) / 4 * 4;
  const size_t A = s->A, S = s->grid_stride;
  s->grid_seg_begin = malloc((A + 2) * sizeof *s->grid_seg_begin);
  s->grid_init = malloc(8 * (A + 1) * sizeof *s->grid_init);
  s->grid_out = malloc(3 * S * sizeof *s->grid_out);
  double *gx = malloc((K + 1) * sizeof *gx);
  size_t *hits = calloc(K + 1, sizeof *hits);
  if (!s->grid_seg_begin || !s->grid_init || !s->grid_out || !gx || !hits) {
    free(gx);
    free(hits);
    return EQTUNE_ENOMEM;
  }
  /* x of each grid index: the smallest point on it, else x0 + k h; segments by these */
  for (size_t k = 0; k <= K; k++) gx[k] = NAN;
  for (size_t i = 0; i < n; i++) {
    const size_t p = s->order[i];
    if (s->point_k[p] == EQTUNE_OFF_GRID) continue;
    const size_t k = (size_t)s->point_k[p];
    if (hits[k]++ == 0) gx[k] = s->points_m[p];
  }
  for (size_t k = 0; k <= K; k++)
    if (isnan(gx[k])) gx[k] = x0 + (double)k * h;
  /* segment i: grid indices with exactly i attachments at or left of them */
  const double *lx = s->model->attachment_x_m;
  s->grid_seg_begin[0] = 0;
  size_t k = 0;
  for (size_t i = 0; i < A; i++) {
    while (k <= K && gx[k] < lx[s->src[i]]) k++;
    s->grid_seg_begin[i + 1] = k;
  }
  s->grid_seg_begin[A + 1] = K + 1;
  int dense = on == n && n == K + 1;
  for (size_t kk = 0; dense && kk <= K; kk++) dense = hits[kk] == 1;
  if (dense) {
    s->grid_point = malloc((K + 1) * sizeof *s->grid_point);
    if (!s->grid_point) {
      free(gx);
      free(hits);
      return EQTUNE_ENOMEM;
    }
    for (size_t p = 0; p < n; p++) s->grid_point[s->point_k[p]] = p;
  }
  free(gx);
  free(hits);
  s->grid_dense = dense;
  s->grid_ok = 1;
  return EQTUNE_OK;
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
  const size_t n1 = n ? n : 1;
  s->model = m;
  s->point_count = n;
  s->A = A;
  s->points_m = malloc(n1 * sizeof *s->points_m);
  s->order = malloc(n1 * sizeof *s->order);
  s->src = malloc(A * sizeof *s->src);
  s->point_k = malloc(n1 * sizeof *s->point_k);
  s->point_seg = malloc(n1 * sizeof *s->point_seg);
  s->coef = malloc(4 * (A + 1) * sizeof *s->coef);
  s->grid_coef = malloc(8 * (A + 1) * sizeof *s->grid_coef);
  s->point_m2 = malloc(n1 * sizeof *s->point_m2);
  s->response = malloc(n1 * sizeof *s->response);
  s->spring_k = malloc(A * sizeof *s->spring_k);
  s->spring_c = malloc(A * sizeof *s->spring_c);
  s->E = malloc(4 * A * sizeof *s->E);
  s->R = malloc(2 * A * sizeof *s->R);
  s->PE = malloc(4 * A * sizeof *s->PE);
  s->system = malloc(A * A * sizeof *s->system);
  s->G = malloc(A * A * sizeof *s->G);
  s->T = malloc(A * sizeof *s->T);
  s->C = malloc(A * sizeof *s->C);
  s->Z = malloc(A * sizeof *s->Z);
  s->F = malloc(A * sizeof *s->F);
  s->ipiv = malloc(A * sizeof *s->ipiv);
  keyed_point *kp = malloc(n1 * sizeof *kp);
  if (!s->points_m || !s->order || !s->src || !s->point_k || !s->point_seg || !s->coef ||
      !s->grid_coef || !s->point_m2 || !s->response || !s->spring_k || !s->spring_c || !s->E ||
      !s->R || !s->PE || !s->system || !s->G || !s->T || !s->C || !s->Z || !s->F || !s->ipiv ||
      !kp) {
    free(kp);
    eqtune_solver_destroy(s);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "solver: out of memory");
  }
  if (n) memcpy(s->points_m, x_m, n * sizeof *x_m);
  for (size_t k = 0; k < n; k++) kp[k] = (keyed_point){.x = x_m[k], .index = k};
  qsort(kp, n, sizeof *kp, keyed_cmp);
  double *xs = (double *)s->point_m2; /* scratch: the sorted positions */
  for (size_t i = 0; i < n; i++) {
    s->order[i] = kp[i].index;
    xs[i] = kp[i].x;
  }
  free(kp);
  /* attachments by position (the model's stable order: ties by index) */
  for (size_t a = 0; a < A; a++) s->src[a] = m->attachment_order[a];
  /* segment of each point: attachments at or left of it */
  for (size_t i = 0, a = 0; i < n; i++) {
    while (a < A && m->attachment_x_m[s->src[a]] <= xs[i]) a++;
    s->point_seg[s->order[i]] = a;
  }
  /* the units' springs do not change with frequency */
  for (size_t a = 0; a < A; a++) {
    s->spring_k[a] = s->spring_c[a] = 0.0;
    if (a >= EQTUNE_BOGIE_COUNT)
      eqt_equipment_spring(&m->vehicle.equipment[a - EQTUNE_BOGIE_COUNT], &s->spring_k[a],
                              &s->spring_c[a]);
  }
  if (grid_detect(s, xs) != EQTUNE_OK) {
    eqtune_solver_destroy(s);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "solver: out of memory");
  }
  s->isa = detect_isa();
  s->have_solution = 0;
  *out = s;
  return EQTUNE_OK;
}

size_t eqtune_solver_point_count(const eqtune_solver *s) { return s->point_count; }
const double *eqtune_solver_points(const eqtune_solver *s) { return s->points_m; }

EQTUNE_PER_FREQUENCY eqtune_status eqt_solver_prepare_attachments(eqtune_solver *s, double omega, int undamped,
                                                eqtune_error *err) {
  const eqtune_model *m = s->model;
  const eqtune_vehicle *v = &m->vehicle;
  const size_t A = s->A;
  eqtune_status st =
      undamped ? eqt_green_prepare_D(v->body.length_m, m->rho_kg_m, omega,
                                        v->body.bending_stiffness_Nm2, &s->green, err)
               : eqt_green_prepare(m, omega, &s->green, err);
  if (st != EQTUNE_OK) return st;
  const eqtune_green_freq *g = &s->green;
  const double w2 = omega * omega;

  /* Basis at each attachment: e^{−κl}, e^{−iκl} (one exponential pair), their reciprocals
   * e^{κl}, e^{iκl} (the left-segment factors of the sweep and the infinite-beam part below),
   * and the waves from the right end E3 = e^{−κL}·e^{κl}, E4 likewise (exact in relative
   * terms: κL <= 300 keeps every factor far from overflow); then P·E. */
  for (size_t a = 0; a < A; a++) {
    double complex *E = &s->E[4 * a], *R = &s->R[2 * a];
    eqtune_exp_pair(g->kappa, m->attachment_x_m[a], &E[0], &E[1]);
    R[0] = 1.0 / E[0];
    R[1] = 1.0 / E[1];
    E[2] = g->eL * R[0];
    E[3] = g->fL * R[1];
    eqtune_green_apply_P(g, E, &s->PE[4 * a]);
  }
  /* G(l_a, l_b): for l_a >= l_b the infinite-beam part is e^{−κ(l_a−l_b)} = E1(a)·e^{κ l_b},
   * with no new exponential and no division per pair. */
  for (size_t b = 0; b < A; b++) {
    for (size_t a = b; a < A; a++) {
      const double complex *Ea = &s->E[4 * a], *Eb = &s->E[4 * b];
      double complex inf_part;
      if (m->attachment_x_m[a] >= m->attachment_x_m[b])
        inf_part = Ea[0] * s->R[2 * b] + eqtune_mul_i(Ea[1] * s->R[2 * b + 1]);
      else
        inf_part = Eb[0] * s->R[2 * a] + eqtune_mul_i(Eb[1] * s->R[2 * a + 1]);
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
    s->C[i] = Ls * Kp * (undamped ? 0.0 : eqt_model_bogie_input(m, i, omega));
  }
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const size_t a = EQTUNE_BOGIE_COUNT + j;
    s->C[a] = 0.0;
    if (e->mount == EQTUNE_MOUNT_RIGID) {
      s->T[a] = e->mass_kg * w2; /* the limit of the elastic T as k → ∞ */
    } else {
      const double complex Lj = undamped ? s->spring_k[a] : CMPLX(s->spring_k[a], omega * s->spring_c[a]);
      /* Λj (K_j − 1) with K_j = Λj / (Λj − m ω²) (eq. (13), errata 1) */
      s->T[a] = Lj * e->mass_kg * w2 / (Lj - e->mass_kg * w2);
    }
  }
  /* (I − G T) column-major, in real arithmetic (column b scaled by T_b) */
  const double *Gd = (const double *)s->G;
  double *Md = (double *)s->system;
  for (size_t b = 0; b < A; b++) {
    const double tr = creal(s->T[b]), ti = cimag(s->T[b]);
    for (size_t a = 0; a < A; a++) {
      const double gr = Gd[2 * (a + A * b)], gi = Gd[2 * (a + A * b) + 1];
      Md[2 * (a + A * b)] = -(gr * tr - gi * ti);
      Md[2 * (a + A * b) + 1] = -(gr * ti + gi * tr);
    }
    Md[2 * (b + A * b)] += 1.0;
  }
  return EQTUNE_OK;
}

/* Solve the attachment system at ω and the attachment forces. */
EQTUNE_PER_FREQUENCY static eqtune_status solve_attachments(eqtune_solver *s, double omega, eqtune_error *err) {
  if (s->have_solution && s->solved_omega == omega) return EQTUNE_OK;
  s->have_solution = 0;
  eqtune_status st = eqt_solver_prepare_attachments(s, omega, 0, err);
  if (st != EQTUNE_OK) return st;
  const size_t A = s->A;
  for (size_t a = 0; a < A; a++) {
    double complex r = 0.0;
    for (size_t b = 0; b < EQTUNE_BOGIE_COUNT; b++) r += s->G[a + A * b] * s->C[b];
    s->Z[a] = r;
  }
  const int info = eqt_dense_solve((int)A, 1, s->system, s->Z, s->ipiv);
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

/* The segment coefficients A1, A2, B1, B2 of the file comment, coef[4 i + 0..3], from the
 * attachment forces of the current solution. */
EQTUNE_PER_FREQUENCY static void segment_coefficients(eqtune_solver *s) {
  const eqtune_green_freq *g = &s->green;
  const size_t A = s->A;
  double complex *c = s->coef;
  /* per attachment in x order: F e^{κl}, F e^{iκl} (left) and F e^{−κl}, F e^{−iκl} (right),
   * parked in the coefficient slots they will be summed into */
  for (size_t i = 0; i < A; i++) {
    const size_t a = s->src[i];
    const double complex Fa = s->F[a];
    c[4 * (i + 1) + 0] = Fa * s->R[2 * a];
    c[4 * (i + 1) + 1] = Fa * s->R[2 * a + 1];
    c[4 * i + 2] = Fa * s->E[4 * a];
    c[4 * i + 3] = Fa * s->E[4 * a + 1];
  }
  c[0] = c[1] = 0.0;
  c[4 * A + 2] = c[4 * A + 3] = 0.0;
  /* prefix sums from the left end, suffix sums from the right end */
  for (size_t i = 1; i <= A; i++) {
    c[4 * i + 0] += c[4 * (i - 1) + 0];
    c[4 * i + 1] += c[4 * (i - 1) + 1];
  }
  for (size_t i = A; i-- > 0;) {
    c[4 * i + 2] += c[4 * (i + 1) + 2];
    c[4 * i + 3] += c[4 * (i + 1) + 3];
  }
  /* W = P Σ F_a E(l_a), with Σ F E3 = e^{−κL} Σ F e^{κl} and Σ F E4 likewise */
  const double complex sumFE[4] = {c[2], c[3], g->eL * c[4 * A + 0], g->fL * c[4 * A + 1]};
  double complex W[4];
  eqtune_green_apply_P(g, sumFE, W);
  const double complex inv_eL = 1.0 / g->eL, inv_fL = 1.0 / g->fL;
  for (size_t i = 0; i <= A; i++) {
    c[4 * i + 0] = W[0] + c[4 * i + 0];
    c[4 * i + 1] = W[1] + eqtune_mul_i(c[4 * i + 1]);
    c[4 * i + 2] = W[2] + inv_eL * c[4 * i + 2];
    c[4 * i + 3] = W[3] + eqtune_mul_i(inv_fL * c[4 * i + 3]);
  }
}

/* Z/c0 at one point x of segment `seg`, straight from the coefficients. */
static double complex point_response(const eqtune_solver *s, double x, size_t seg) {
  const eqtune_green_freq *g = &s->green;
  double complex e1, e2;
  eqtune_exp_pair(g->kappa, x, &e1, &e2);
  const double complex *c = &s->coef[4 * seg];
  const double complex left = e1 * c[0] + e2 * c[1];
  const double complex right = g->eL / e1 * c[2] + g->fL / e2 * c[3];
  return left + right;
}

/* ---- the grid kernel -------------------------------------------------------------------------
 * The grid is cut into blocks of 4 consecutive indices (block b: k = 4b .. 4b+3). Within a
 * segment the four terms of Z(x_k)/c0 are geometric in k, so each is carried from block to
 * block as a 4-lane vector multiplied by one constant: the left terms α^k a by β = α^4, the
 * right terms α^{K−k} b by β⁻¹ (growing toward the right end: multiplications only, so the
 * relative rounding stays ~ε per step, as in a pass from the right). The four chains are
 * independent, so the loop is bound by throughput, not by the latency of a chain. Where a
 * segment starts, its chains are set from the segment's coefficients times β^b and α^{K−4b}
 * (binary powers, computed by grid_sweep), blended lane by lane with the previous segment's in
 * the block the boundary falls in.
 *
 * Written once with GCC/Clang vector extensions (4 doubles) and compiled twice: for AVX2 and for
 * the x86-64 baseline (where each 4-lane operation becomes two SSE2 ones). Every lane does the
 * same IEEE operations in the same order, and there is no FMA (-ffp-contract=off), so the two
 * builds give the same bytes. Vector values never cross a function boundary (no ABI
 * dependence): the helpers are macros. */
typedef double eqtune_v4 __attribute__((vector_size(32)));
typedef long long eqtune_v4l __attribute__((vector_size(32)));

typedef struct {
  size_t K, nb, nseg;
  double pw[2][8];          /* per family (α1, α2): lanes of α^0..α^3, re[4] then im[4] */
  double pwinv[2][8];       /* α^0, α^−1, α^−2, α^−3 */
  double beta[2][2];        /* α^4 (re, im) */
  double beta_inv[2][2];    /* α^−4 */
  const size_t *seg_begin;  /* [nseg + 1] first grid index of each segment */
  const double *init;       /* [nseg][8]: a1, a2, b1·α1^K, b2·α2^K (re, im) */
  double *zre, *zim, *m2;   /* outputs per grid index: z, or |z|² (m2_only) */
  int m2_only;
  int scan;                 /* with m2: also find the envelope's maximum (dense grid) */
  double best;              /* out: largest |z|² by the tie rule, and its grid index */
  size_t best_k;
} grid_job;

typedef double eqtune_v2 __attribute__((vector_size(16)));
typedef long long eqtune_v2l __attribute__((vector_size(16)));

#if EQTUNE_HAVE_AVX2_KERNEL
#define GK_NL 4
#define GK_T eqtune_v4
#define GK_TL eqtune_v4l
#define GK_FN grid_pass_avx2
#define GK_SCAN grid_scan_avx2
#define GK_ATTR __attribute__((target("avx2")))
#include "solver/grid_kernel.inc"
#undef GK_NL
#undef GK_T
#undef GK_TL
#undef GK_FN
#undef GK_SCAN
#undef GK_ATTR

/* 16 registers of 4 doubles: the four chains in one pass */
__attribute__((target("avx2"))) static void grid_kernel_avx2(grid_job *j) {
  if (!j->m2_only) {
    grid_pass_avx2(j, 0, 0, 0);
  } else {
    grid_pass_avx2(j, 1, 0, 0);
    if (j->scan) j->best_k = grid_scan_avx2(j->m2, j->K + 1, &j->best);
  }
}
#endif

#define GK_NL 2
#define GK_T eqtune_v2
#define GK_TL eqtune_v2l
#define GK_FN grid_pass_generic
#define GK_SCAN grid_scan_generic
#define GK_ATTR
#include "solver/grid_kernel.inc"
#undef GK_NL
#undef GK_T
#undef GK_TL
#undef GK_FN
#undef GK_SCAN
#undef GK_ATTR

/* 16 registers of 2 doubles: each half of the blocks, left chains then right chains */
static void grid_kernel_generic(grid_job *j) {
  const int mode = j->m2_only ? 1 : 0;
  for (int lane0 = 0; lane0 < 4; lane0 += 2) {
    grid_pass_generic(j, mode, 1, lane0);
    grid_pass_generic(j, mode, 2, lane0);
  }
  if (j->m2_only && j->scan) j->best_k = grid_scan_generic(j->m2, j->K + 1, &j->best);
}

/* The grid kernel can stand in for the exact positions at this frequency: moving a point by
 * grid_dev changes Z by about |κ|·grid_dev relative; keep that below 5e-14. */
static int grid_usable(const eqtune_solver *s) {
  if (!s->grid_ok) return 0;
  const double kr = creal(s->green.kappa), ki = cimag(s->green.kappa), lim = 5e-14 / s->grid_dev;
  return kr * kr + ki * ki <= lim * lim;
}

/* complex helpers in real arithmetic for the setup below */
static inline void cmul(const double x[2], const double y[2], double out[2]) {
  const double r = x[0] * y[0] - x[1] * y[1], i = x[0] * y[1] + x[1] * y[0];
  out[0] = r;
  out[1] = i;
}

/* Run the grid kernel for the current solution: z (Z/c0) per grid index into grid_out rows 0,
 * 1 (m2_only = 0), or |z|² into row 2 (and, with scan, the envelope maximum: returned in
 * *best, its grid index in *best_k). */
EQTUNE_PER_FREQUENCY static void grid_sweep(eqtune_solver *s, int m2_only, int scan, double *best, size_t *best_k) {
  const eqtune_green_freq *g = &s->green;
  const size_t A = s->A, S = s->grid_stride, K = s->grid_K;
  grid_job j = {.K = K,
                .nb = S / 4,
                .nseg = A + 1,
                .seg_begin = s->grid_seg_begin,
                .init = s->grid_init,
                .zre = s->grid_out, /* z, or scratch when only |z|² is wanted */
                .zim = s->grid_out + S,
                .m2_only = m2_only,
                .m2 = s->grid_out + 2 * S,
                .scan = m2_only && scan};
  /* the coefficients in the grid's frame: × e^{−κ x0} (left), × e^{−κ(L − x0 − Kh)} (right) */
  double complex fl[2] = {1.0, 1.0}, fr[2] = {1.0, 1.0}, al[2];
  if (s->grid_x0 != 0.0) eqtune_exp_pair(g->kappa, s->grid_x0, &fl[0], &fl[1]);
  if (s->grid_right != 0.0) eqtune_exp_pair(g->kappa, s->grid_right, &fr[0], &fr[1]);
  eqtune_exp_pair(g->kappa, s->grid_h, &al[0], &al[1]);
  const int shift = s->grid_x0 != 0.0 || s->grid_right != 0.0;
  /* per family: α^0..α^3, α^0..α^−3, β = α^4, β⁻¹, and α^K = α^(K mod 4)·β^(K div 4) by
   * squaring */
  double aK[2][2];
  for (int f = 0; f < 2; f++) {
    const double a[2] = {creal(al[f]), cimag(al[f])};
    const double d = 1.0 / (a[0] * a[0] + a[1] * a[1]), ia[2] = {a[0] * d, -a[1] * d};
    double p[4][2] = {{1.0, 0.0}, {a[0], a[1]}}, q[4][2] = {{1.0, 0.0}, {ia[0], ia[1]}};
    for (int e = 2; e < 4; e++) {
      cmul(p[e - 1], a, p[e]);
      cmul(q[e - 1], ia, q[e]);
    }
    for (int e = 0; e < 4; e++) {
      j.pw[f][e] = p[e][0];
      j.pw[f][4 + e] = p[e][1];
      j.pwinv[f][e] = q[e][0];
      j.pwinv[f][4 + e] = q[e][1];
    }
    cmul(p[3], a, j.beta[f]);
    cmul(q[3], ia, j.beta_inv[f]);
    double r[2] = {p[K % 4][0], p[K % 4][1]}, sq[2] = {j.beta[f][0], j.beta[f][1]};
    for (size_t e = K / 4; e; e >>= 1) {
      if (e & 1) cmul(r, sq, r);
      if (e > 1) cmul(sq, sq, sq);
    }
    aK[f][0] = r[0];
    aK[f][1] = r[1];
  }
  /* per segment: a1, a2 and b1·α1^K, b2·α2^K (the kernel multiplies by α^{±4b}) */
  for (size_t i = 0; i <= A; i++) {
    double *in = &s->grid_init[8 * i];
    const double complex *c = &s->coef[4 * i];
    for (int f = 0; f < 2; f++) {
      double complex left = c[f], right = c[2 + f];
      if (shift) {
        left *= fl[f];
        right *= fr[f];
      }
      in[2 * f] = creal(left);
      in[2 * f + 1] = cimag(left);
      const double rc[2] = {creal(right), cimag(right)};
      cmul(rc, aK[f], &in[4 + 2 * f]);
    }
  }
#if EQTUNE_HAVE_AVX2_KERNEL
  if (s->isa == EQTUNE_KERNEL_AVX2) grid_kernel_avx2(&j);
  else
#endif
    grid_kernel_generic(&j);
  if (best) *best = j.best;
  if (best_k) *best_k = j.best_k;
}

/* Z/c0 at every point (in the order given) into s->response. */
static void sweep_response(eqtune_solver *s) {
  const int use_grid = grid_usable(s);
  segment_coefficients(s);
  if (use_grid) grid_sweep(s, 0, 0, NULL, NULL);
  const double *zr = s->grid_out, *zi = use_grid ? s->grid_out + s->grid_stride : NULL;
  for (size_t p = 0; p < s->point_count; p++) {
    const long k = s->point_k[p];
    if (use_grid && k != EQTUNE_OFF_GRID) s->response[p] = CMPLX(zr[k], zi[k]);
    else s->response[p] = point_response(s, s->points_m[p], s->point_seg[p]);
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
  const double complex qf = quantity_factor(q, omega), c0 = s->green.c0;
  for (size_t k = 0; k < s->point_count; k++) {
    const double complex z = qf * (c0 * s->response[k]);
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
  /* |Z| = |c0|·|Z/c0|: the sweep leaves |Z/c0|² per point; scale once at the end. Values
   * within 1e-12 (relative) of the best so far are ties, and a tie goes to the point met first
   * along the body: on a symmetric vehicle the two ends are equal up to rounding, and the
   * reported position must not depend on it (the scan of grid_kernel.inc). */
  const int use_grid = grid_usable(s);
  segment_coefficients(s);
  double best;
  size_t best_k;
  /* no pointer arithmetic on the grid buffer when there is none (it is NULL then) */
  const double *gm2 = use_grid ? s->grid_out + 2 * s->grid_stride : NULL;
  if (use_grid && s->grid_dense) {
    /* every point is on the grid, one per index: the kernel scans it, in x order */
    size_t k;
    grid_sweep(s, 1, 1, &best, &k);
    best_k = s->grid_point[k];
  } else {
    if (use_grid) grid_sweep(s, 1, 0, NULL, NULL);
    /* gather |Z/c0|² in x order, off-grid points one by one */
    double *m2 = s->point_m2;
    for (size_t i = 0; i < s->point_count; i++) {
      const size_t p = s->order[i];
      const long k = s->point_k[p];
      if (use_grid && k != EQTUNE_OFF_GRID) {
        m2[i] = gm2[k];
      } else {
        const double complex z = point_response(s, s->points_m[p], s->point_seg[p]);
        m2[i] = creal(z) * creal(z) + cimag(z) * cimag(z);
      }
    }
    best_k = s->order[grid_scan_generic(m2, s->point_count, &best)];
  }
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
    const double complex zb = (Ls * s->Z[i] + Lp * eqt_model_bogie_input(m, i, omega)) / den;
    bogie_reim[2 * i] = creal(qf * zb);
    bogie_reim[2 * i + 1] = cimag(qf * zb);
  }
  for (size_t j = 0; j < v->equipment_count && equipment_reim; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const double complex zb = s->Z[EQTUNE_BOGIE_COUNT + j];
    double complex ze = zb;
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      double k, c;
      eqt_equipment_spring(e, &k, &c);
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
  eqtune_status st = eqt_green_prepare(m, TWO_PI * f_Hz, &gf, err);
  if (st != EQTUNE_OK) return st;
  const double complex v = eqt_green_eval(&gf, x, xi, 0);
  g[0] = creal(v);
  g[1] = cimag(v);
  return EQTUNE_OK;
}

eqtune_status eqtune_green_derivatives(const eqtune_model *m, double f_Hz, double x, double xi,
                                       double *g, eqtune_error *err) {
  eqtune_green_freq gf;
  eqtune_status st = eqt_green_prepare(m, TWO_PI * f_Hz, &gf, err);
  if (st != EQTUNE_OK) return st;
  for (int n = 0; n < 4; n++) {
    const double complex v = eqt_green_eval(&gf, x, xi, n);
    g[2 * n] = creal(v);
    g[2 * n + 1] = cimag(v);
  }
  return EQTUNE_OK;
}
