/* Mode shapes, kinetic-energy shares and labels of the undamped modes (include/eqtune/modes.h,
 * docs/model.md "Mode labels").
 *
 * At a natural frequency ω the undamped attachment system (I − G T) Z = 0 of solver.c is
 * singular. Its null vector (the right singular vector of the smallest singular value, after
 * scaling every column to unit length so that a unit close to its own frequency, whose T is
 * large, does not swamp the others) is the body displacement at the attachments; F = T Z are
 * the attachment forces and the body shape is Z(x) = Σ_a F_a G(x, l_a) (eq. (18)). The bogie
 * frames move as K_s Z(l_b) = k_s/(k_s + 2k_p − m_b ω²)·Z(l_b) (eq. (9), wheelsets fixed),
 * an elastic unit as k/(k − m ω²)·Z(l_j), a rigid one with the body.
 *
 * The body's kinetic energy ∫ρ Z² dx, and its rigid-body part (the ρ-weighted projection onto
 * 1 and x − L/2), are integrated with 8-point Gauss–Legendre on the pieces between the body
 * ends and the attachments (where Z''' jumps), each piece cut to at most min(L/64, 1/κ): Z is
 * smooth there, so the rule is exact to rounding for every mode the FE brackets can find.
 *
 * The undamped G and T are real (κ real); the solver computes them in complex arithmetic and
 * the imaginary parts are rounding only, so the real parts are used.
 */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/modes.h"
#include "solver/solver_internal.h"

static const double TWO_PI = 6.283185307179586476925286766559;

/* Thresholds of the labelling rule (documented in modes.h and docs/model.md). */
#define RIGID_SHARE_MIN 0.5      /* body rigid-body share for bounce/pitch */
#define BOGIE_FRAME_MIN (2.0 / 3.0) /* one frame's part of the bogie energy for order 1|2 */
#define NODE_TOL 1e-3            /* |flexible part| below this × its maximum is no sign */
#define NAMED_SHARE_MIN 0.25     /* an elastic unit's share of the mode's energy to be named */

const char *eqtune_mode_kind_name(eqtune_mode_kind kind) {
  switch (kind) {
  case EQTUNE_MODE_BODY_BOUNCE: return "body_bounce";
  case EQTUNE_MODE_BODY_PITCH: return "body_pitch";
  case EQTUNE_MODE_BODY_BENDING: return "body_bending";
  case EQTUNE_MODE_BOGIE: return "bogie";
  case EQTUNE_MODE_EQUIPMENT: return "equipment";
  default: return NULL;
  }
}

/* The shape of one mode: everything the shares, the label and the normalised shape need. */
typedef struct {
  const eqtune_model *model;
  eqtune_solver *solver;
  size_t A;
  double *M;    /* A×A real system, column-major, scaled */
  double *VT;   /* A×A right singular vectors */
  double *S;    /* A singular values */
  double *colscale; /* A */
  double *Z;    /* A body displacement at the attachments */
  double *F;    /* A attachment forces */
  double *zu;   /* equipment displacements */
  double zb[EQTUNE_BOGIE_COUNT];
  double omega;
  /* body integrals: ∫Z², ∫Z, ∫Z (x − L/2) */
  double I0, I1, I2;
} shape_ws;

static void ws_free(shape_ws *w) {
  eqtune_solver_destroy(w->solver);
  free(w->M);
  free(w->VT);
  free(w->S);
  free(w->colscale);
  free(w->Z);
  free(w->F);
  free(w->zu);
}

static eqtune_status ws_init(shape_ws *w, const eqtune_model *m, eqtune_error *err) {
  memset(w, 0, sizeof *w);
  w->model = m;
  w->A = m->attachment_count;
  const size_t A = w->A, n = m->vehicle.equipment_count;
  eqtune_status st = eqtune_solver_create(m, 0, NULL, &w->solver, err);
  if (st != EQTUNE_OK) return st;
  w->M = malloc(A * A * sizeof *w->M);
  w->VT = malloc(A * A * sizeof *w->VT);
  w->S = malloc(A * sizeof *w->S);
  w->colscale = malloc(A * sizeof *w->colscale);
  w->Z = malloc(A * sizeof *w->Z);
  w->F = malloc(A * sizeof *w->F);
  w->zu = malloc((n ? n : 1) * sizeof *w->zu);
  if (!w->M || !w->VT || !w->S || !w->colscale || !w->Z || !w->F || !w->zu) {
    ws_free(w);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "mode shapes: out of memory");
  }
  return EQTUNE_OK;
}

/* Body displacement Z(x) = Σ_a F_a G(x, l_a) of the current shape. */
static double body_at(const shape_ws *w, double x) {
  const eqtune_model *m = w->model;
  double z = 0.0;
  for (size_t a = 0; a < w->A; a++)
    z += w->F[a] * creal(eqt_green_eval(&w->solver->green, x, m->attachment_x_m[a], 0));
  return z;
}

/* 8-point Gauss–Legendre on [−1, 1]. */
static const double GL_X[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                               0.7966664774136267,  0.9602898564975363};
static const double GL_W[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                               0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763};

static void body_integrals(shape_ws *w) {
  const eqtune_model *m = w->model;
  const double L = m->vehicle.body.length_m, xc = 0.5 * L;
  const double kappa = creal(w->solver->green.kappa);
  const double hmax = fmin(L / 64.0, kappa > 0.0 ? 1.0 / kappa : L);
  double I0 = 0.0, I1 = 0.0, I2 = 0.0;
  double p = 0.0;
  for (size_t k = 0; k <= w->A; k++) {
    const double q = k < w->A ? m->attachment_x_m[m->attachment_order[k]] : L;
    if (q > p) {
      const size_t pieces = (size_t)ceil((q - p) / hmax);
      const double h = (q - p) / (double)pieces;
      for (size_t i = 0; i < pieces; i++) {
        const double mid = p + (i + 0.5) * h;
        for (int g = 0; g < 8; g++) {
          const double x = mid + 0.5 * h * GL_X[g], wt = 0.5 * h * GL_W[g];
          const double z = body_at(w, x);
          I0 += wt * z * z;
          I1 += wt * z;
          I2 += wt * z * (x - xc);
        }
      }
      p = q;
    }
  }
  w->I0 = I0;
  w->I1 = I1;
  w->I2 = I2;
}

static int all_finite(const double complex *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!isfinite(creal(v[i])) || !isfinite(cimag(v[i]))) return 0;
  return 1;
}

/* The null vector of the undamped system at f_Hz and everything that follows from it. At a
 * frequency where T or G has a pole (a unit exactly at its own frequency, a bare-body
 * frequency) the system is not finite; the shape is then taken 1e-10 (then 1e-8) away, where
 * the smallest singular vector is the same to that order. */
static eqtune_status compute_shape(shape_ws *w, double f_Hz, eqtune_error *err) {
  const eqtune_model *m = w->model;
  const eqtune_vehicle *v = &m->vehicle;
  const size_t A = w->A;
  eqtune_solver *s = w->solver;
  static const double nudge[5] = {0.0, 1e-10, -1e-10, 1e-8, -1e-8};
  int ok = 0;
  for (int t = 0; t < 5 && !ok; t++) {
    w->omega = TWO_PI * f_Hz * (1.0 + nudge[t]);
    eqtune_status st = eqt_solver_prepare_attachments(s, w->omega, 1, err);
    if (st != EQTUNE_OK) return st;
    s->have_solution = 0; /* the attachment state now holds the undamped system */
    ok = all_finite(s->system, A * A) && all_finite(s->T, A);
  }
  if (!ok)
    return eqtune_error_set(err, EQTUNE_ENUMERIC,
                            "mode shapes: the undamped system is not finite near %.17g Hz", f_Hz);
  /* scaled real system and its smallest singular vector */
  for (size_t b = 0; b < A; b++) {
    double nrm = 0.0;
    for (size_t a = 0; a < A; a++) nrm = hypot(nrm, creal(s->system[a + A * b]));
    w->colscale[b] = nrm > 0.0 ? 1.0 / nrm : 1.0;
    for (size_t a = 0; a < A; a++) w->M[a + A * b] = creal(s->system[a + A * b]) * w->colscale[b];
  }
  double *superb = malloc((A > 1 ? A - 1 : 1) * sizeof *superb);
  if (!superb) return eqtune_error_set(err, EQTUNE_ENOMEM, "mode shapes: out of memory");
  lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'A', (lapack_int)A, (lapack_int)A, w->M,
                                   (lapack_int)A, w->S, NULL, 1, w->VT, (lapack_int)A, superb);
  free(superb);
  if (info != 0)
    return eqtune_error_set(err, info < 0 ? EQTUNE_ELAPACK : EQTUNE_ENUMERIC,
                            "mode shapes: dgesvd failed at %.17g Hz (info %d)", f_Hz, (int)info);
  /* null vector: the last row of VT, unscaled, normalised to max |Z| = 1 */
  double zmax = 0.0;
  for (size_t a = 0; a < A; a++) {
    w->Z[a] = w->VT[(A - 1) + A * a] * w->colscale[a];
    zmax = fmax(zmax, fabs(w->Z[a]));
  }
  if (!(zmax > 0.0) || !isfinite(zmax))
    return eqtune_error_set(err, EQTUNE_ENUMERIC, "mode shapes: no finite shape at %.17g Hz", f_Hz);
  /* sign: the first attachment (bogies first, then units) with |Z| >= zmax/2 moves up */
  double sign = 1.0;
  for (size_t a = 0; a < A; a++)
    if (fabs(w->Z[a]) >= 0.5 * zmax) {
      sign = w->Z[a] > 0.0 ? 1.0 : -1.0;
      break;
    }
  for (size_t a = 0; a < A; a++) {
    w->Z[a] *= sign / zmax;
    w->F[a] = creal(s->T[a]) * w->Z[a];
  }
  const double w2 = w->omega * w->omega;
  const eqtune_bogies *bg = &v->bogies;
  const double Ks = bg->secondary.stiffness_N_m /
                    (bg->secondary.stiffness_N_m + 2.0 * bg->primary.stiffness_N_m - bg->mass_kg * w2);
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++) w->zb[i] = Ks * w->Z[i];
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const double zj = w->Z[EQTUNE_BOGIE_COUNT + j];
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      double k, c;
      eqt_equipment_spring(e, &k, &c);
      w->zu[j] = k / (k - e->mass_kg * w2) * zj;
    } else {
      w->zu[j] = zj;
    }
  }
  body_integrals(w);
  if (!isfinite(w->I0) || !isfinite(Ks))
    return eqtune_error_set(err, EQTUNE_ENUMERIC, "mode shapes: non-finite shape at %.17g Hz", f_Hz);
  return EQTUNE_OK;
}

/* Sign changes of the flexible part Z − a − b (x − L/2) on a uniform grid. */
static int flexible_nodes(const shape_ws *w) {
  const double L = w->model->vehicle.body.length_m, xc = 0.5 * L;
  const double a = w->I1 / L, b = 12.0 * w->I2 / (L * L * L);
  const double kL = creal(w->solver->green.kappa) * L;
  size_t N = 1024;
  if (64.0 * kL > (double)N) N = (size_t)(64.0 * kL);
  double *r = malloc(N * sizeof *r);
  if (!r) return -1;
  double rmax = 0.0;
  for (size_t k = 0; k < N; k++) {
    const double x = L * (double)k / (double)(N - 1);
    r[k] = body_at(w, x) - a - b * (x - xc);
    rmax = fmax(rmax, fabs(r[k]));
  }
  int nodes = 0, last = 0;
  for (size_t k = 0; k < N; k++) {
    if (fabs(r[k]) <= NODE_TOL * rmax) continue;
    const int sg = r[k] > 0.0 ? 1 : -1;
    if (last != 0 && sg != last) nodes++;
    last = sg;
  }
  free(r);
  return nodes;
}

/* Shares and label of the current shape. */
static eqtune_status classify(const shape_ws *w, double f_Hz, eqtune_mode_info *info,
                              double *unit_share, eqtune_error *err) {
  const eqtune_vehicle *v = &w->model->vehicle;
  const size_t n = v->equipment_count;
  const double L = v->body.length_m, rho = w->model->rho_kg_m;
  const double e_body = rho * w->I0;
  const double e_bounce = rho * w->I1 * w->I1 / L, e_pitch = rho * w->I2 * w->I2 * 12.0 / (L * L * L);
  double e_bogie[EQTUNE_BOGIE_COUNT], total = e_body;
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++) {
    e_bogie[i] = v->bogies.mass_kg * w->zb[i] * w->zb[i];
    total += e_bogie[i];
  }
  for (size_t j = 0; j < n; j++) total += v->equipment[j].mass_kg * w->zu[j] * w->zu[j];
  if (!(total > 0.0) || !isfinite(total))
    return eqtune_error_set(err, EQTUNE_ENUMERIC, "mode shapes: zero kinetic energy at %.17g Hz", f_Hz);
  info->frequency_Hz = f_Hz;
  info->energy_body = e_body / total;
  for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++) info->energy_bogie[i] = e_bogie[i] / total;
  info->energy_unit = n ? unit_share : NULL;
  double g_body = info->energy_body, g_eq = 0.0, best_unit = -1.0;
  int unit = -1;
  for (size_t j = 0; j < n; j++) {
    const double sj = v->equipment[j].mass_kg * w->zu[j] * w->zu[j] / total;
    unit_share[j] = sj;
    if (v->equipment[j].mount == EQTUNE_MOUNT_RIGID) {
      g_body += sj;
    } else {
      g_eq += sj;
      if (sj > best_unit * (1.0 + 1e-9)) {
        best_unit = sj;
        unit = (int)j;
      }
    }
  }
  const double g_bogie = info->energy_bogie[0] + info->energy_bogie[1];
  info->body_rigid_share = e_body > 0.0 ? fmin(1.0, (e_bounce + e_pitch) / e_body) : 0.0;
  const int nodes = flexible_nodes(w);
  if (nodes < 0) return eqtune_error_set(err, EQTUNE_ENOMEM, "mode shapes: out of memory");
  info->body_nodes = nodes;
  info->order = 0;
  info->unit = -1;
  info->bogie_phase = 0;
  if (g_body >= g_bogie && g_body >= g_eq) {
    if (info->body_rigid_share >= RIGID_SHARE_MIN) {
      info->kind = e_bounce >= e_pitch ? EQTUNE_MODE_BODY_BOUNCE : EQTUNE_MODE_BODY_PITCH;
    } else {
      info->kind = EQTUNE_MODE_BODY_BENDING;
      info->order = nodes > 1 ? nodes - 1 : 1;
    }
  } else if (g_bogie >= g_eq) {
    info->kind = EQTUNE_MODE_BOGIE;
    if (info->energy_bogie[0] >= BOGIE_FRAME_MIN * g_bogie) info->order = 1;
    else if (info->energy_bogie[1] >= BOGIE_FRAME_MIN * g_bogie) info->order = 2;
    else info->bogie_phase = w->zb[0] * w->zb[1] >= 0.0 ? 1 : -1;
  } else {
    info->kind = EQTUNE_MODE_EQUIPMENT;
    info->unit = unit;
  }
  return EQTUNE_OK;
}

/* Whether the label of `info` names unit j: an elastic unit holding at least a quarter of the
 * mode's kinetic energy moves in it visibly, whatever the dominant part is (the split modes of
 * a heavy elastic unit and the first bending mode, and a pair of equal units moving together,
 * as in the seed paper's Table 2 vehicle); an equipment mode names at least its largest unit. */
static int names_unit(const eqtune_vehicle *v, const eqtune_mode_info *info, size_t j) {
  if ((int)j == info->unit) return 1;
  return v->equipment[j].mount == EQTUNE_MOUNT_ELASTIC && info->energy_unit &&
         info->energy_unit[j] >= NAMED_SHARE_MIN;
}

size_t eqtune_mode_named_units(const eqtune_model *model, const eqtune_mode_info *info,
                               size_t *units) {
  const eqtune_vehicle *v = &model->vehicle;
  size_t n = 0;
  for (size_t j = 0; j < v->equipment_count; j++)
    if (names_unit(v, info, j)) units[n++] = j;
  return n;
}

/* Append text to buf[size] at *used (cut at the end, always terminated); *used counts what a
 * large enough buffer would hold. */
static void append(char *buf, size_t size, size_t *used, const char *text) {
  const size_t n = strlen(text);
  if (*used < size) {
    const size_t room = size - 1 - *used, k = n < room ? n : room;
    memcpy(buf + *used, text, k);
    buf[*used + k] = '\0';
  }
  *used += n;
}

size_t eqtune_mode_label(const eqtune_model *model, const eqtune_mode_info *info, char *buf,
                         size_t size) {
  const eqtune_vehicle *v = &model->vehicle;
  size_t used = 0, named = 0;
  char head[48];
  if (size) buf[0] = '\0';
  if (info->kind != EQTUNE_MODE_EQUIPMENT) {
    const char *kind = eqtune_mode_kind_name(info->kind);
    if (info->order > 0) snprintf(head, sizeof head, "%s %d", kind ? kind : "?", info->order);
    else snprintf(head, sizeof head, "%s", kind ? kind : "?");
    append(buf, size, &used, head);
  }
  for (size_t j = 0; j < v->equipment_count; j++) {
    if (!names_unit(v, info, j)) continue;
    append(buf, size, &used, named ? "+" : info->kind != EQTUNE_MODE_EQUIPMENT ? " + " : "");
    append(buf, size, &used, v->equipment[j].name);
    named++;
  }
  if (info->kind == EQTUNE_MODE_EQUIPMENT && named == 0) append(buf, size, &used, "equipment");
  return used;
}

static eqtune_status check_frequency(double f_Hz, eqtune_error *err) {
  if (!(f_Hz > 0.0) || !isfinite(f_Hz))
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "mode shapes: frequency %g Hz (expected a finite number > 0)", f_Hz);
  return EQTUNE_OK;
}

eqtune_status eqtune_modes_describe(const eqtune_model *model, size_t count,
                                    const double *frequencies_Hz, eqtune_mode_info *out,
                                    double *unit_energy, eqtune_error *err) {
  if (!model || (count && (!frequencies_Hz || !out)) ||
      (count && model->vehicle.equipment_count && !unit_energy))
    return eqtune_error_set(err, EQTUNE_EINVAL, "modes describe: NULL argument");
  for (size_t k = 0; k < count; k++) {
    eqtune_status st = check_frequency(frequencies_Hz[k], err);
    if (st != EQTUNE_OK) return st;
  }
  if (count == 0) return EQTUNE_OK;
  shape_ws w;
  eqtune_status st = ws_init(&w, model, err);
  if (st != EQTUNE_OK) return st;
  const size_t n = model->vehicle.equipment_count;
  for (size_t k = 0; k < count && st == EQTUNE_OK; k++) {
    st = compute_shape(&w, frequencies_Hz[k], err);
    if (st == EQTUNE_OK)
      st = classify(&w, frequencies_Hz[k], &out[k], n ? unit_energy + k * n : NULL, err);
  }
  ws_free(&w);
  return st;
}

eqtune_status eqtune_mode_shape(const eqtune_model *model, double frequency_Hz, size_t n,
                                const double *x_m, double *body, double *bogie, double *unit,
                                eqtune_error *err) {
  if (!model || (n && body && !x_m))
    return eqtune_error_set(err, EQTUNE_EINVAL, "mode shape: NULL argument");
  eqtune_status st = check_frequency(frequency_Hz, err);
  if (st != EQTUNE_OK) return st;
  const eqtune_vehicle *v = &model->vehicle;
  const double L = v->body.length_m;
  for (size_t k = 0; k < n && body; k++)
    if (!(x_m[k] >= 0.0 && x_m[k] <= L))
      return eqtune_error_set(err, EQTUNE_EINVAL,
                              "mode shape: position %g m is off the body (expected 0 <= x <= %g m)",
                              x_m[k], L);
  shape_ws w;
  if ((st = ws_init(&w, model, err)) != EQTUNE_OK) return st;
  st = compute_shape(&w, frequency_Hz, err);
  if (st == EQTUNE_OK) {
    double mm = model->rho_kg_m * w.I0;
    for (int i = 0; i < EQTUNE_BOGIE_COUNT; i++) mm += v->bogies.mass_kg * w.zb[i] * w.zb[i];
    for (size_t j = 0; j < v->equipment_count; j++) mm += v->equipment[j].mass_kg * w.zu[j] * w.zu[j];
    if (!(mm > 0.0) || !isfinite(mm)) {
      st = eqtune_error_set(err, EQTUNE_ENUMERIC, "mode shape: zero kinetic energy at %.17g Hz",
                            frequency_Hz);
    } else {
      const double scale = 1.0 / sqrt(mm);
      for (size_t k = 0; k < n && body; k++) body[k] = scale * body_at(&w, x_m[k]);
      for (int i = 0; i < EQTUNE_BOGIE_COUNT && bogie; i++) bogie[i] = scale * w.zb[i];
      for (size_t j = 0; j < v->equipment_count && unit; j++) unit[j] = scale * w.zu[j];
    }
  }
  ws_free(&w);
  return st;
}

eqtune_status eqtune_first_bending_Hz(const eqtune_model *model, double *f_Hz, eqtune_error *err) {
  if (!model || !f_Hz) return eqtune_error_set(err, EQTUNE_EINVAL, "first bending: NULL argument");
  const eqtune_vehicle *v = &model->vehicle;
  const size_t n = v->equipment_count;
  enum { MAX_MODES = 64 };
  eqtune_equipment *eq = malloc((n ? n : 1) * sizeof *eq);
  double *freq = malloc(MAX_MODES * sizeof *freq);
  eqtune_mode_info *info = malloc(MAX_MODES * sizeof *info);
  double *shares = malloc((n ? n : 1) * MAX_MODES * sizeof *shares);
  eqtune_model *rigid = NULL;
  eqtune_status st = EQTUNE_OK;
  if (!eq || !freq || !info || !shares) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "first bending: out of memory");
    goto done;
  }
  for (size_t j = 0; j < n; j++) {
    eq[j] = v->equipment[j];
    eq[j].mount = EQTUNE_MOUNT_RIGID;
  }
  eqtune_vehicle rv = *v;
  rv.equipment = n ? eq : NULL;
  if ((st = eqtune_model_create(&rv, &rigid, err)) != EQTUNE_OK) goto done;
  /* the bending mode sits above bounce, pitch and the two bogie modes in any realistic
   * vehicle; ask for a few modes and widen the search only if it is not among them */
  for (size_t want = 8;; want *= 2) {
    if (want > MAX_MODES) want = MAX_MODES;
    size_t found = 0;
    if ((st = eqtune_modes(rigid, want, 0.0, freq, &found, err)) != EQTUNE_OK) goto done;
    if ((st = eqtune_modes_describe(rigid, found, freq, info, shares, err)) != EQTUNE_OK) goto done;
    for (size_t k = 0; k < found; k++)
      if (info[k].kind == EQTUNE_MODE_BODY_BENDING && info[k].order == 1) {
        *f_Hz = freq[k];
        goto done;
      }
    if (found < want || want == MAX_MODES) {
      st = eqtune_error_set(err, EQTUNE_ENUMERIC,
                            "first bending: no mode labelled body_bending of order 1 among the "
                            "first %zu modes with every unit rigid", found);
      goto done;
    }
  }
done:
  eqtune_model_destroy(rigid);
  free(eq);
  free(freq);
  free(info);
  free(shares);
  return st;
}
