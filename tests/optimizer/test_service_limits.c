/* Service limits (interface spec §5; docs/constraints.md, "Service limits"), each against an
 * independent computation:
 *   - the static deflection constraint against the closed form m g / k;
 *   - the mount stroke of the comfort pass against (a) a rigid body, where the vehicle is five
 *     rigid masses and the stroke FRF is the solution of a 5x5 complex system written out
 *     here, and (b) the finite-element model (src/fe) of the flexible body, each integrated
 *     under the German low-disturbance spectrum written out from §4 with a quadrature of its
 *     own;
 *   - the bending-frequency constraint against the FE eigenvalues of the rigid-unit vehicle;
 *   - the prechecks refusing each limit no design can meet, and passing one that can be met;
 *   - the tuned-absorber estimate's mass ratio against the FE frequency shift of a small added
 *     mass (Rayleigh: ω'² = ω²/(1 + δm φ²) to first order).
 */
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/comfort.h"
#include "eqtune/fe.h"
#include "eqtune/modes.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"
#include "eqtune/solver.h"
#include "eqtune/track.h"
#include "test_util.h"
#include "test_vehicles.h"

#define TWO_PI 6.283185307179586476925286766559

/* German low disturbance, spec §4, written out: S_n(n) = 2π S_Ω(2πn) for wavelengths 3-150 m. */
static double german_low_Sn(double n) {
  if (n < 1.0 / 150.0 || n > 1.0 / 3.0) return 0.0;
  const double Oc = 0.8246, Or = 0.0206, Av = 4.032e-7, O = TWO_PI * n;
  return TWO_PI * Av * Oc * Oc / ((O * O + Or * Or) * (O * O + Oc * Oc));
}

/* ∫ |H_s(f)|² S_t(f) df over the spectrum's support within [0.5, 40] Hz at v m/s, composite
 * Simpson with `panels` (even) panels; stroke(f) returns H_s. */
typedef double complex (*stroke_fn)(void *user, double f_Hz);
static double stroke_rms(stroke_fn h, void *user, double v, int panels) {
  const double lo = fmax(0.5, v / 150.0), hi = fmin(40.0, v / 3.0), step = (hi - lo) / panels;
  double sum = 0.0;
  for (int j = 0; j <= panels; j++) {
    const double f = lo + j * step;
    const double w = (j == 0 || j == panels) ? 1.0 : (j % 2 ? 4.0 : 2.0);
    /* n clamped into the support at the end nodes (rounding must not drop them) */
    const double n = fmin(fmax(f / v, 1.0 / 150.0), 1.0 / 3.0);
    const double complex s = h(user, f);
    sum += w * (creal(s) * creal(s) + cimag(s) * cimag(s)) * german_low_Sn(n) / v;
  }
  return sqrt(sum * step / 3.0);
}

/* The comfort pass's stroke (rms, m) of unit u at one speed. */
static double pass_stroke(const eqtune_vehicle *v, double speed_kmh, size_t u) {
  eqtune_comfort_spec cs = eqtune_comfort_spec_default();
  cs.speed_count = 1;
  cs.speeds_kmh = &speed_kmh;
  eqtune_track_spec ts = eqtune_track_spec_default();
  eqtune_track *track = NULL;
  eqtune_comfort_ws *ws = NULL;
  const eqtune_comfort_result *r = NULL;
  double support[2], x = 0.5 * v->body.length_m, out = NAN;
  eqtune_error err;
  if (eqtune_track_create(&ts, &track, &err) == EQTUNE_OK) {
    eqtune_track_support_n_per_m(track, support);
    if (eqtune_comfort_ws_create(&cs, &v->excitation, 1, &x, eqtune_track_psd_cb, track, support,
                                 &ws, &err) == EQTUNE_OK &&
        (eqtune_comfort_ws_set_strokes(ws, 1), eqtune_comfort_eval(ws, v, &r, &err)) == EQTUNE_OK)
      out = r->stroke_rms_m[u];
  }
  eqtune_comfort_ws_destroy(ws);
  eqtune_track_destroy(track);
  return out;
}

/* ---- (a) the rigid body: five masses ------------------------------------------------------ */

typedef struct {
  const eqtune_vehicle *v;
  double speed_m_s;
} rigid_ctx;

/* Gaussian elimination with partial pivoting on an n x n complex system (n <= 8). */
static void csolve(int n, double complex A[8][8], double complex b[8]) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (cabs(A[r][c]) > cabs(A[p][c])) p = r;
    for (int k = 0; k < n; k++) {
      const double complex t = A[c][k];
      A[c][k] = A[p][k];
      A[p][k] = t;
    }
    const double complex t = b[c];
    b[c] = b[p];
    b[p] = t;
    for (int r = c + 1; r < n; r++) {
      const double complex f = A[r][c] / A[c][c];
      for (int k = c; k < n; k++) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    for (int k = c + 1; k < n; k++) b[c] -= A[c][k] * b[k];
    b[c] /= A[c][c];
  }
}

/* Degrees of freedom: body centre z, body rotation θ (z(x) = z + θ (x − L/2)), the two bogie
 * frames, the unit. Springs and dampers as complex stiffnesses L = k + iωc; each wheelset at
 * p ± a follows the rail, the leading one (largest x) seeing Z_w = 1, one at x_w
 * e^{−iω(x_lead − x_w)/v} (spec §1). Returns H_u − z(x_u). */
static double complex rigid_stroke(void *user, double f_Hz) {
  const rigid_ctx *c = user;
  const eqtune_vehicle *v = c->v;
  const eqtune_equipment *e = &v->equipment[0];
  const double w = TWO_PI * f_Hz, L = v->body.length_m, M = v->body.mass_kg, J = M * L * L / 12.0;
  const double a = v->bogies.wheelset_half_spacing_m, mb = v->bogies.mass_kg;
  const double complex Ls = v->bogies.secondary.stiffness_N_m + I * w * v->bogies.secondary.damping_Ns_m;
  const double complex Lp = v->bogies.primary.stiffness_N_m + I * w * v->bogies.primary.damping_Ns_m;
  const double k = e->mass_kg * (TWO_PI * e->frequency_Hz) * (TWO_PI * e->frequency_Hz);
  const double cu = 2.0 * e->damping_ratio * sqrt(k * e->mass_kg);
  const double complex Lu = k + I * w * cu;
  const double *p = v->bogies.positions_m;
  const double x_lead = fmax(p[0], p[1]) + a;
  double complex A[8][8] = {{0}}, b[8] = {0};
  /* lever arms from the centre */
  const double d[2] = {p[0] - L / 2, p[1] - L / 2}, du = e->position_m - L / 2;
  for (int i = 0; i < 2; i++) {
    /* frame i (row 2+i): −ω² mb zb = Ls (z + θ d − zb) + Lp Σ (w_k − zb) */
    A[2 + i][2 + i] = -w * w * mb + Ls + 2.0 * Lp;
    A[2 + i][0] = -Ls;
    A[2 + i][1] = -Ls * d[i];
    for (int s = -1; s <= 1; s += 2) {
      const double xw = p[i] + s * a;
      b[2 + i] += Lp * cexp(-I * w * (x_lead - xw) / c->speed_m_s);
    }
    /* body: −ω² M z = Σ Ls (zb − z − θ d) + ...; −ω² J θ = Σ Ls (zb − z − θ d) d + ... */
    A[0][0] += Ls;
    A[0][1] += Ls * d[i];
    A[0][2 + i] -= Ls;
    A[1][0] += Ls * d[i];
    A[1][1] += Ls * d[i] * d[i];
    A[1][2 + i] -= Ls * d[i];
  }
  A[0][0] += -w * w * M + Lu;
  A[0][1] += Lu * du;
  A[0][4] -= Lu;
  A[1][0] += Lu * du;
  A[1][1] += -w * w * J + Lu * du * du;
  A[1][4] -= Lu * du;
  /* unit: −ω² m zu = Lu (z + θ du − zu) */
  A[4][4] = -w * w * e->mass_kg + Lu;
  A[4][0] = -Lu;
  A[4][1] = -Lu * du;
  csolve(5, A, b);
  return b[4] - (b[0] + b[1] * du);
}

static void test_stroke_rigid_body(void) {
  eqtune_equipment eq[1];
  eqtune_vehicle v = eqtune_vehicle_default();
  eq[0] = eqtune_equipment_default();
  snprintf(eq[0].name, sizeof eq[0].name, "box");
  eq[0].mass_kg = 2000.0;
  eq[0].position_m = 16.0;
  eq[0].mount = EQTUNE_MOUNT_ELASTIC;
  eq[0].frequency_Hz = 6.0;
  eq[0].damping_ratio = 0.08;
  v.equipment = eq;
  v.equipment_count = 1;
  v.body.bending_stiffness_Nm2 = 1e14; /* first bending above 1 kHz: rigid in 0.5-40 Hz */
  const double speed_kmh = 250.0;
  rigid_ctx c = {&v, speed_kmh / 3.6};
  const double want = stroke_rms(rigid_stroke, &c, c.speed_m_s, 20000);
  const double got = pass_stroke(&v, speed_kmh, 0);
  /* measured 3e-6: the comfort grid (0.01 Hz Simpson) against 20000 Simpson panels */
  CHECK_CLOSE(got, want, 2e-5, 0.0, "stroke rms of a unit on a rigid body, 250 km/h (m)");
  TEST_COND("the rigid-body stroke is not trivially small", want > 1e-5);
}

/* ---- (b) the flexible body: the FE model ----------------------------------------------------- */

typedef struct {
  eqtune_fe *fe;
  size_t unit, units;
  int failed;
} fe_ctx;

static double complex fe_stroke(void *user, double f_Hz) {
  fe_ctx *c = user;
  double unit[2 * 8], body[2 * (2 + 8)];
  eqtune_error err;
  if (eqtune_fe_attachments(c->fe, f_Hz, NULL, unit, body, &err) != EQTUNE_OK) {
    c->failed = 1;
    return 0.0;
  }
  const size_t a = 2 + c->unit;
  return (unit[2 * c->unit] - body[2 * a]) + I * (unit[2 * c->unit + 1] - body[2 * a + 1]);
}

static void test_stroke_fe(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[1].frequency_Hz = 9.0; /* near the first bending: the body's flexibility matters */
  v.excitation.coherent = 0;
  v.excitation.speed_kmh = 300.0;
  eqtune_model *m = NULL;
  eqtune_fe *fe = NULL;
  eqtune_error err;
  TEST_COND("paper vehicle model", eqtune_model_create(&v, &m, &err) == EQTUNE_OK);
  TEST_COND("FE mesh of 200 elements", m && eqtune_fe_create(m, 200, 0, NULL, &fe, &err) == EQTUNE_OK);
  for (size_t u = 0; fe && u < 3; u++) {
    fe_ctx c = {fe, u, 3, 0};
    const double want = stroke_rms(fe_stroke, &c, 300.0 / 3.6, 8000);
    const double got = pass_stroke(&v, 300.0, u);
    TEST_COND("FE frequency solves succeed", !c.failed);
    /* measured 4e-7 to 7e-7 (FE at 200 elements, both quadratures) */
    CHECK_CLOSE(got, want, 1e-5, 0.0, "stroke rms of eq%zu on the flexible body vs FE (m)", u + 1);
  }
  /* the evaluation's largest stroke is the largest of the units, 3 sigma in mm */
  double sp = 300.0;
  eqtune_comfort_spec cs = eqtune_comfort_spec_default();
  cs.speed_count = 1;
  cs.speeds_kmh = &sp;
  eqtune_track_spec ts = eqtune_track_spec_default();
  eqtune_objective_spec os = {EQTUNE_OBJECTIVE_STROKE_MAX_MM, {1, 1}, &ts, &cs, 0, NULL};
  eqtune_stroke_worst w;
  double per[3];
  size_t ns = 0;
  TEST_COND("stroke of the objective", eqtune_objective_stroke(&v, &os, &w, per, 3, &ns, &err) == EQTUNE_OK);
  double big = 0.0;
  for (size_t u = 0; u < 3; u++) big = fmax(big, 3000.0 * pass_stroke(&v, 300.0, u));
  CHECK_CLOSE(w.stroke_mm, big, 1e-12, 0.0, "stroke_max_mm is 3000 x the largest rms");
  TEST_COND("one speed", ns == 1);
  /* the same through the whole evaluation (many response points): bit for bit */
  eqtune_analysis an = eqtune_analysis_default();
  eqtune_objective_evaluation ev;
  TEST_COND("evaluate_all with comfort",
            eqtune_objective_evaluate_all(&v, &an, &os, &ev, NULL, 0, NULL, &err) == EQTUNE_OK);
  TEST_COND("the stroke kind's evaluation has the strokes", ev.has_stroke);
  TEST_COND("the evaluation's stroke equals the one-point pass", ev.stroke.stroke_mm == w.stroke_mm);
  TEST_COND("stroke_max_mm of the evaluation", eqtune_objective_value_of(&os, &ev) == w.stroke_mm);
  eqtune_fe_destroy(fe);
  eqtune_model_destroy(m);
}

/* ---- the static deflection ------------------------------------------------------------------ */

static void test_deflection(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[0].frequency_Hz = 5.36;
  eq[2].mount = EQTUNE_MOUNT_RIGID;
  eq[2].frequency_Hz = 1.0; /* rigid: does not sag on a mount */
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.footprints_on_body = 0;
  s.max_static_deflection_mm = 10.0;
  TEST_COND("one deflection constraint", eqtune_constraint_count(&s, 3) == 1);
  eqtune_constraint_value c[1];
  eqtune_constraints_eval(&s, &v, c);
  /* closed form: the spring k = m (2π f)² carries m g, sagging m g / k */
  const double k = eq[0].mass_kg * pow(TWO_PI * 5.36, 2);
  const double sag_mm = 1000.0 * eq[0].mass_kg * 9.80665 / k;
  CHECK_CLOSE(10.0 - c[0].slack, sag_mm, 1e-12, 0.0, "the softest mount's sag (mm)");
  CHECK_CLOSE(sag_mm, 8.65, 0.0, 0.005, "5.36 Hz sags 8.65 mm (the issue's 8.6 mm)");
  TEST_COND("named", strcmp(c[0].name, "static deflection <= 10 mm") == 0 && strcmp(c[0].unit, "mm") == 0);
  TEST_COND("satisfied at 8.65 mm", eqtune_constraints_satisfied(1, c));
  s.max_static_deflection_mm = 8.0;
  eqtune_constraints_eval(&s, &v, c);
  TEST_COND("violated at 8 mm", !eqtune_constraints_satisfied(1, c));
  /* exactly at the limit: the frequency sqrt(1000 g / limit)/(2π) */
  eq[0].frequency_Hz = sqrt(1000.0 * 9.80665 / 8.0) / TWO_PI;
  eq[1].frequency_Hz = 20.0;
  eqtune_constraints_eval(&s, &v, c);
  TEST_COND("satisfied exactly at the limit", eqtune_constraints_satisfied(1, c));
}

/* ---- the bending frequency ------------------------------------------------------------------ */

static void test_bending(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.footprints_on_body = 0;
  s.min_bending_frequency_Hz = 9.0;
  eqtune_constraint_value c[1];
  eqtune_constraints_eval(&s, &v, c);
  const double f = c[0].slack + 9.0;
  /* independent: the FE eigenvalues of the rigid-unit vehicle; the bending mode is the one
   * nearest (the exact roots are bracketed by FE, 1e-7 at 100 elements) */
  eqtune_equipment rq[3];
  memcpy(rq, eq, sizeof rq);
  for (int j = 0; j < 3; j++) rq[j].mount = EQTUNE_MOUNT_RIGID;
  eqtune_vehicle rv = v;
  rv.equipment = rq;
  eqtune_model *m = NULL;
  eqtune_error err;
  double fe[12];
  size_t found = 0;
  TEST_COND("rigid model", eqtune_model_create(&rv, &m, &err) == EQTUNE_OK);
  TEST_COND("FE modes", m && eqtune_fe_modes(m, 200, 12, fe, &found, &err) == EQTUNE_OK);
  double nearest = NAN;
  for (size_t k = 0; k < found; k++)
    if (isnan(nearest) || fabs(fe[k] - f) < fabs(nearest - f)) nearest = fe[k];
  CHECK_CLOSE(f, nearest, 1e-6, 0.0, "first bending (units rigid) vs the FE eigenvalue");
  CHECK_CLOSE(f, 9.235, 0.0, 5e-4, "Table 2: 9.235 Hz");
  TEST_COND("satisfied at 9 Hz", eqtune_constraints_satisfied(1, c));
  TEST_COND("named", strcmp(c[0].name, "first bending frequency >= 9 Hz") == 0);
  /* the frequencies of the mounts do not matter: the units are rigid for this limit */
  eq[0].frequency_Hz = 4.0;
  eqtune_constraint_value c2[1];
  eqtune_constraints_eval(&s, &v, c2);
  TEST_COND("independent of the mount frequencies", c2[0].slack == c[0].slack);
  s.min_bending_frequency_Hz = 9.5;
  eqtune_constraints_eval(&s, &v, c);
  TEST_COND("violated at 9.5 Hz", !eqtune_constraints_satisfied(1, c));
  /* prepared for a search: computed once when no variable moves or weighs a unit, the same
   * value; left to each evaluation when one does */
  eqtune_variable_spec fv = {"*.frequency_Hz", 4.0, 14.0}, pv = {"eq1.position_m", 14.0, 20.0};
  eqtune_design *d = NULL;
  TEST_COND("design", eqtune_design_create(&v, 1, &fv, &d, &err) == EQTUNE_OK);
  eqtune_constraint_spec prepared = s;
  eqtune_constraints_prepare(&prepared, d);
  eqtune_design_destroy(d);
  TEST_COND("prepared with frequencies only", prepared.fixed_bending_Hz == f);
  eqtune_constraints_eval(&prepared, &v, c2);
  TEST_COND("the prepared constraint's value", c2[0].slack == f - 9.5);
  TEST_COND("design", eqtune_design_create(&v, 1, &pv, &d, &err) == EQTUNE_OK);
  prepared = s;
  eqtune_constraints_prepare(&prepared, d);
  eqtune_design_destroy(d);
  TEST_COND("not prepared when a position varies", isnan(prepared.fixed_bending_Hz));
  eqtune_model_destroy(m);
}

/* ---- prechecks -------------------------------------------------------------------------------- */

static size_t precheck(const eqtune_vehicle *v, size_t nvar, const eqtune_variable_spec *vars,
                       const eqtune_constraint_spec *s, char *msg, size_t size) {
  eqtune_design *d = NULL;
  eqtune_error err;
  if (eqtune_design_create(v, nvar, vars, &d, &err) != EQTUNE_OK) return SIZE_MAX;
  const size_t n = eqtune_constraints_precheck(s, d, msg, size);
  eqtune_design_destroy(d);
  return n;
}

static void test_prechecks(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  char msg[1024];
  eqtune_variable_spec f = {"*.frequency_Hz", 4.0, 6.0};
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  /* deflection: 6 Hz sags 6.9 mm, so 5 mm cannot be met in [4, 6] Hz; 7 mm can */
  s.max_static_deflection_mm = 5.0;
  TEST_COND("deflection: refused", precheck(&v, 1, &f, &s, msg, sizeof msg) == 3);
  TEST_COND("deflection: the reason", strstr(msg, "every frequency of eq1 in [4, 6] Hz sags more than 5 mm") != NULL);
  s.max_static_deflection_mm = 7.0;
  TEST_COND("deflection: 7 mm passes", precheck(&v, 1, &f, &s, msg, sizeof msg) == 0);
  s.max_static_deflection_mm = NAN;
  /* bending: 9.235 Hz with the layout fixed */
  s.min_bending_frequency_Hz = 9.3;
  TEST_COND("bending: refused", precheck(&v, 1, &f, &s, msg, sizeof msg) == 1);
  TEST_COND("bending: the reason", strstr(msg, "9.235 Hz") && strstr(msg, "min_bending_frequency_Hz = 9.3 Hz"));
  s.min_bending_frequency_Hz = 9.2;
  TEST_COND("bending: 9.2 Hz passes", precheck(&v, 1, &f, &s, msg, sizeof msg) == 0);
  /* with a movable unit: the bound leaves it out (eq2, 5000 kg, moved in [10, 15] m) */
  eqtune_variable_spec p = {"eq2.position_m", 10.0, 15.0};
  s.min_bending_frequency_Hz = 9.3;
  TEST_COND("bending: a movable heavy unit may raise it: not refused", precheck(&v, 1, &p, &s, msg, sizeof msg) == 0);
  s.min_bending_frequency_Hz = 30.0;
  TEST_COND("bending: 30 Hz refused even so", precheck(&v, 1, &p, &s, msg, sizeof msg) == 1);
  s.min_bending_frequency_Hz = NAN;
  /* stroke: 0.01 mm at 300 km/h on german_low cannot be met by any mount in [4, 6] Hz */
  double sp = 300.0;
  eqtune_comfort_spec cs = eqtune_comfort_spec_default();
  cs.speed_count = 1;
  cs.speeds_kmh = &sp;
  eqtune_track_spec ts = eqtune_track_spec_default();
  s.stroke_settings.track = &ts;
  s.stroke_settings.comfort = &cs;
  s.max_mount_stroke_mm = 0.01;
  TEST_COND("stroke: refused", precheck(&v, 1, &f, &s, msg, sizeof msg) == 1);
  TEST_COND("stroke: the reason", strstr(msg, "stiffest mounts") && strstr(msg, "at 6 Hz"));
  s.max_mount_stroke_mm = 10.0;
  TEST_COND("stroke: 10 mm passes", precheck(&v, 1, &f, &s, msg, sizeof msg) == 0);
  /* and the stiffest design the precheck evaluates does violate 0.01 mm, while a design in the
   * range meets 10 mm (the constraint itself, not the precheck) */
  eq[0].frequency_Hz = eq[1].frequency_Hz = eq[2].frequency_Hz = 6.0;
  eqtune_constraint_spec one = eqtune_constraint_spec_default();
  one.footprints_on_body = 0;
  one.stroke_settings = s.stroke_settings;
  one.max_mount_stroke_mm = 0.01;
  eqtune_constraint_value c[1];
  eqtune_constraints_eval(&one, &v, c);
  TEST_COND("stroke at 6 Hz above 0.01 mm", c[0].slack < 0.0 && strcmp(c[0].name, "mount stroke <= 0.01 mm") == 0);
}

/* ---- the tuned-absorber estimate ------------------------------------------------------------ */

static void test_fixed_point_mass_ratio(void) {
  /* one 300 kg unit at mid-span of the paper's body */
  eqtune_equipment eq[1];
  eqtune_vehicle v = eqtune_vehicle_default();
  eq[0] = eqtune_equipment_default();
  snprintf(eq[0].name, sizeof eq[0].name, "eq1");
  eq[0].mass_kg = 300.0;
  eq[0].position_m = 12.5;
  eq[0].mount = EQTUNE_MOUNT_ELASTIC;
  eq[0].frequency_Hz = 9.0;
  v.equipment = eq;
  v.equipment_count = 1;
  eqtune_fixed_point fp;
  eqtune_error err;
  TEST_COND("estimate", eqtune_fixed_point_estimate(&v, 0, &fp, &err) == EQTUNE_OK);
  TEST_COND("mu <= 0.02", fp.mass_ratio > 0.0 && fp.mass_ratio <= 0.02);
  CHECK_CLOSE(fp.frequency_Hz, fp.bending_Hz / (1.0 + fp.mass_ratio), 1e-14, 0.0, "f = f_b/(1+mu)");
  CHECK_CLOSE(fp.damping_ratio, sqrt(3.0 * fp.mass_ratio / (8.0 * pow(1.0 + fp.mass_ratio, 3))), 1e-14,
              0.0, "zeta of the fixed points");
  /* FE: the bare vehicle's bending eigenvalue, and with a small rigid mass dm at mid-span;
   * to first order ω'² = ω²/(1 + dm φ²), so φ² = (ω²/ω'² − 1)/dm and μ = m φ² */
  eqtune_vehicle bare = v;
  bare.equipment_count = 0;
  bare.equipment = NULL;
  eqtune_equipment small[1] = {eq[0]};
  small[0].mount = EQTUNE_MOUNT_RIGID;
  const double dm = 5.0;
  small[0].mass_kg = dm;
  eqtune_vehicle loaded = v;
  loaded.equipment = small;
  double f0 = NAN, f1 = NAN;
  for (int pass = 0; pass < 2; pass++) {
    eqtune_model *m = NULL;
    double fe[12];
    size_t found = 0;
    if (eqtune_model_create(pass ? &loaded : &bare, &m, &err) == EQTUNE_OK &&
        eqtune_fe_modes(m, 400, 12, fe, &found, &err) == EQTUNE_OK) {
      double best = NAN;
      for (size_t k = 0; k < found; k++)
        if (isnan(best) || fabs(fe[k] - fp.bending_Hz) < fabs(best - fp.bending_Hz)) best = fe[k];
      if (pass) f1 = best; else f0 = best;
    }
    eqtune_model_destroy(m);
  }
  CHECK_CLOSE(f0, fp.bending_Hz, 1e-6, 0.0, "the primary system's bending frequency vs FE");
  const double phi2 = ((f0 * f0) / (f1 * f1) - 1.0) / dm;
  /* second-order error of the perturbation: O(dm φ²) = 2.5e-4 relative (measured 1.5e-4) */
  CHECK_CLOSE(fp.mass_ratio, eq[0].mass_kg * phi2, 1e-3, 0.0, "mu vs the FE modal mass at mid-span");
  CHECK_CLOSE(fp.modal_mass_kg, 1.0 / phi2, 2e-3, 0.0, "modal mass (kg) vs FE");
  /* a unit at a node of the mode (free-free beam: 0.224 L from an end) has almost no mu */
  eq[0].position_m = 0.2242 * 25.0;
  TEST_COND("estimate at the node", eqtune_fixed_point_estimate(&v, 0, &fp, &err) == EQTUNE_OK);
  TEST_COND("mu near a node is small", fp.mass_ratio < 0.1 * eq[0].mass_kg * phi2);
}

int main(void) {
  test_deflection();
  test_bending();
  test_stroke_rigid_body();
  test_stroke_fe();
  test_prechecks();
  test_fixed_point_mass_ratio();
  return test_report();
}
