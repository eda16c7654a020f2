/* Mode shapes, energy shares and labels (eqtune_modes_describe, eqtune_mode_shape,
 * eqtune_first_bending_Hz; docs/model.md "Mode labels").
 *
 *  - Table 2, rigid units: bounce, pitch, bogie, bogie, bending 1, 2, 3 at the errata's
 *    frequencies (docs/model.md §5); first bending 9.235 Hz.
 *  - Table 2, units elastic at 8 Hz: the modes near 8 Hz are the units', labelled with them;
 *    shares sum to 1; the shares agree with the FE model's eigenvector (its resonance shape,
 *    an independent FE model written here (plain nodal, LAPACK dsygv).
 *  - An asymmetric vehicle: every share against the FE eigenvectors.
 *  - A light unit on a soft mount far from every body mode: an equipment mode, share > 0.9.
 *  - A bare body on stiff suspension: bending orders 1, 2, 3 in order.
 *  - The units a label names (elastic units with >= 25 % of the energy): Table 2's modes 6-7
 *    are eq1+eq3, the trailer's split modes body_bending 1 + transformer, against the rule
 *    applied to the FE eigenvectors' shares.
 *  - The mass-normalised shape, argument errors, the kind names.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "eqtune/fe.h"
#include "eqtune/modes.h"
#include "test_util.h"
#include "test_vehicles.h"

enum { MAXM = 16, MAXU = 8 };

static const char *label(const eqtune_mode_info *mi, char *buf, size_t size) {
  if (mi->kind == EQTUNE_MODE_BODY_BENDING || (mi->kind == EQTUNE_MODE_BOGIE && mi->order))
    snprintf(buf, size, "%s %d", eqtune_mode_kind_name(mi->kind), mi->order);
  else if (mi->kind == EQTUNE_MODE_EQUIPMENT)
    snprintf(buf, size, "%s unit %d", eqtune_mode_kind_name(mi->kind), mi->unit);
  else if (mi->kind == EQTUNE_MODE_BOGIE)
    snprintf(buf, size, "%s (%s)", eqtune_mode_kind_name(mi->kind),
             mi->bogie_phase > 0 ? "in phase" : "antiphase");
  else
    snprintf(buf, size, "%s", eqtune_mode_kind_name(mi->kind));
  return buf;
}

static void print_modes(const char *title, size_t n, const eqtune_mode_info *mi, size_t units) {
  printf("%s\n  %-10s %-26s %7s %7s %7s", title, "f (Hz)", "label", "body", "bogie1", "bogie2");
  for (size_t j = 0; j < units; j++) printf("   unit%zu", j);
  printf("  rigid nodes\n");
  for (size_t k = 0; k < n; k++) {
    char buf[64];
    printf("  %-10.4f %-26s %7.4f %7.4f %7.4f", mi[k].frequency_Hz, label(&mi[k], buf, sizeof buf),
           mi[k].energy_body, mi[k].energy_bogie[0], mi[k].energy_bogie[1]);
    for (size_t j = 0; j < units; j++) printf(" %7.4f", mi[k].energy_unit[j]);
    printf("  %5.3f %d\n", mi[k].body_rigid_share, mi[k].body_nodes);
  }
}

static double share_sum(const eqtune_mode_info *mi, size_t units) {
  double s = mi->energy_body + mi->energy_bogie[0] + mi->energy_bogie[1];
  for (size_t j = 0; j < units; j++) s += mi->energy_unit[j];
  return s;
}

/* Modes and their descriptions; returns the number found. */
static size_t describe(const eqtune_model *m, size_t count, double *f, eqtune_mode_info *mi,
                       double *shares) {
  eqtune_error err = {0};
  size_t found = 0;
  eqtune_status st = eqtune_modes(m, count, 0.0, f, &found, &err);
  TEST_COND("modes found", st == EQTUNE_OK && found == count);
  if (st != EQTUNE_OK) printf("  %s\n", err.msg);
  st = eqtune_modes_describe(m, found, f, mi, shares, &err);
  TEST_COND("modes described", st == EQTUNE_OK);
  if (st != EQTUNE_OK) printf("  %s\n", err.msg);
  return st == EQTUNE_OK ? found : 0;
}

/* The model of `v` (a check named `what` that it builds), its `count` lowest modes described
 * (*n of them) and printed under `title` with `units` unit columns. The caller destroys it. */
static eqtune_model *modes_of(const eqtune_vehicle *v, const char *what, const char *title,
                              size_t count, size_t units, double *f, eqtune_mode_info *mi,
                              double *shares, size_t *n) {
  eqtune_model *m = NULL;
  eqtune_error err = {0};
  TEST_COND(what, eqtune_model_create(v, &m, &err) == EQTUNE_OK);
  *n = describe(m, count, f, mi, shares);
  print_modes(title, *n, mi, units);
  return m;
}

static void test_table2_rigid(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 0);
  double f[MAXM], shares[MAXM * MAXU];
  eqtune_mode_info mi[MAXM];
  size_t n = 0;
  eqtune_model *m = modes_of(&v, "Table 2 rigid model", "Table 2, rigid units", 7, 3, f, mi,
                             shares, &n);
  static const double want_f[7] = {0.577, 0.797, 7.003, 7.006, 9.235, 27.68, 49.97};
  /* to the printed digits; 27.68 (and 28.61 below) are 27.67497 (28.60493) rounded twice
   * (tests/fe/test_fe.c, tests/solver/test_solver_vs_fe.c), hence 1e-2 there */
  static const double want_tol[7] = {5e-4, 5e-4, 5e-4, 5e-4, 5e-4, 1e-2, 5e-3};
  static const eqtune_mode_kind want_kind[7] = {
      EQTUNE_MODE_BODY_BOUNCE, EQTUNE_MODE_BODY_PITCH,   EQTUNE_MODE_BOGIE,       EQTUNE_MODE_BOGIE,
      EQTUNE_MODE_BODY_BENDING, EQTUNE_MODE_BODY_BENDING, EQTUNE_MODE_BODY_BENDING};
  static const int want_order[7] = {0, 0, 0, 0, 1, 2, 3};
  for (size_t k = 0; k < n && k < 7; k++) {
    CHECK_CLOSE(mi[k].frequency_Hz, want_f[k], 0.0, want_tol[k], "rigid mode %zu frequency", k);
    TEST_COND("rigid: kind as ERRATA's list", mi[k].kind == want_kind[k]);
    TEST_COND("rigid: order", mi[k].order == want_order[k]);
    if (mi[k].kind != want_kind[k] || mi[k].order != want_order[k])
      printf("  mode %zu: %s order %d\n", k, eqtune_mode_kind_name(mi[k].kind), mi[k].order);
    CHECK_CLOSE(share_sum(&mi[k], 3), 1.0, 0.0, 1e-9, "rigid mode %zu shares sum", k);
    TEST_COND("rigid: no unit named", mi[k].unit == -1);
  }
  /* symmetric vehicle: both frames move equally in the bogie modes, in and out of phase */
  TEST_COND("bogie pair: one in phase, one in antiphase",
            n >= 4 && mi[2].bogie_phase * mi[3].bogie_phase == -1);
  for (size_t k = 2; k < 4 && k < n; k++)
    CHECK_CLOSE(mi[k].energy_bogie[0], mi[k].energy_bogie[1], 1e-6, 1e-9, "bogie mode %zu symmetric", k);
  /* bounce and pitch: the body moves nearly rigidly */
  TEST_COND("bounce, pitch: rigid share > 0.99", n >= 2 && mi[0].body_rigid_share > 0.99 &&
                                                     mi[1].body_rigid_share > 0.99);
  double fb = 0.0;
  eqtune_error err = {0};
  eqtune_status st = eqtune_first_bending_Hz(m, &fb, &err);
  TEST_COND("first bending found", st == EQTUNE_OK);
  CHECK_CLOSE(fb, 9.235, 0.0, 1e-3, "first bending, Table 2 rigid (ERRATA 9.235 Hz)");
  eqtune_model_destroy(m);
}

/* An independent plain nodal FE model written here (Hermite cubic elements, consistent mass,
 * uniform mesh with `ne` elements that must put a node on every attachment; bogie frames and
 * elastic units as extra degrees of freedom, wheelsets fixed): its M-orthonormal eigenvectors
 * (LAPACK dsygv) and the kinetic-energy shares of each part, for the `count` lowest modes.
 * shares[k*(3+n) + 0] body, + 1, 2 the bogie frames, + 3 + j unit j. Returns 0 on failure. */
static int fe_mode_shares(const eqtune_vehicle *v, int ne, size_t count, double *f_Hz,
                          double *shares) {
  const double L = v->body.length_m, h = L / ne, rho = v->body.mass_kg / L;
  const double EI = v->body.bending_stiffness_Nm2;
  const size_t nu = v->equipment_count, nb = 2 * (size_t)(ne + 1);
  size_t extra[MAXU], N = nb + 2;
  int node[2 + MAXU];
  for (size_t a = 0; a < 2 + nu; a++) {
    const double x = a < 2 ? v->bogies.positions_m[a] : v->equipment[a - 2].position_m;
    const double r = x / h;
    if (fabs(r - floor(r + 0.5)) > 1e-9) return 0; /* not on a node */
    node[a] = (int)floor(r + 0.5);
  }
  for (size_t j = 0; j < nu; j++) extra[j] = v->equipment[j].mount == EQTUNE_MOUNT_ELASTIC ? N++ : 0;
  double *K = calloc(N * N, sizeof *K), *M = calloc(N * N, sizeof *M), *Mb = calloc(nb * nb, sizeof *Mb);
  double *w = malloc(N * sizeof *w);
  if (!K || !M || !Mb || !w) return 0;
#define AT(A, n, i, j) A[(size_t)(i) + (size_t)(n) * (size_t)(j)]
  const double ke[4][4] = {{12, 6 * h, -12, 6 * h},
                           {6 * h, 4 * h * h, -6 * h, 2 * h * h},
                           {-12, -6 * h, 12, -6 * h},
                           {6 * h, 2 * h * h, -6 * h, 4 * h * h}};
  const double me[4][4] = {{156, 22 * h, 54, -13 * h},
                           {22 * h, 4 * h * h, 13 * h, -3 * h * h},
                           {54, 13 * h, 156, -22 * h},
                           {-13 * h, -3 * h * h, -22 * h, 4 * h * h}};
  for (int e = 0; e < ne; e++)
    for (int i = 0; i < 4; i++)
      for (int j = 0; j < 4; j++) {
        AT(K, N, 2 * e + i, 2 * e + j) += EI / (h * h * h) * ke[i][j];
        AT(M, N, 2 * e + i, 2 * e + j) += rho * h / 420.0 * me[i][j];
        AT(Mb, nb, 2 * e + i, 2 * e + j) += rho * h / 420.0 * me[i][j];
      }
  const double ks = v->bogies.secondary.stiffness_N_m, kp = v->bogies.primary.stiffness_N_m;
  for (int b = 0; b < 2; b++) {
    const size_t zw = 2 * (size_t)node[b], zb = nb + (size_t)b;
    AT(K, N, zw, zw) += ks;
    AT(K, N, zb, zb) += ks + 2 * kp;
    AT(K, N, zw, zb) -= ks;
    AT(K, N, zb, zw) -= ks;
    AT(M, N, zb, zb) += v->bogies.mass_kg;
  }
  for (size_t j = 0; j < nu; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    const size_t zw = 2 * (size_t)node[2 + j];
    if (e->mount == EQTUNE_MOUNT_RIGID) {
      AT(M, N, zw, zw) += e->mass_kg;
    } else {
      const double k = e->mass_kg * pow(6.283185307179586 * e->frequency_Hz, 2.0);
      AT(K, N, zw, zw) += k;
      AT(K, N, extra[j], extra[j]) += k;
      AT(K, N, zw, extra[j]) -= k;
      AT(K, N, extra[j], zw) -= k;
      AT(M, N, extra[j], extra[j]) += e->mass_kg;
    }
  }
  const int info = LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', (lapack_int)N, K, (lapack_int)N, M,
                                 (lapack_int)N, w);
  int ok = info == 0;
  for (size_t k = 0; ok && k < count && k < N; k++) {
    const double *phi = &K[N * k]; /* eigenvectors overwrite K, φᵀ M φ = 1 */
    f_Hz[k] = sqrt(w[k]) / 6.283185307179586;
    double *sh = &shares[k * (3 + nu)], eb = 0.0;
    for (size_t i = 0; i < nb; i++)
      for (size_t j = 0; j < nb; j++) eb += phi[i] * AT(Mb, nb, i, j) * phi[j];
    sh[0] = eb;
    for (int b = 0; b < 2; b++) sh[1 + b] = v->bogies.mass_kg * phi[nb + (size_t)b] * phi[nb + (size_t)b];
    for (size_t j = 0; j < nu; j++) {
      const double z = v->equipment[j].mount == EQTUNE_MOUNT_RIGID ? phi[2 * (size_t)node[2 + j]] : phi[extra[j]];
      sh[3 + j] = v->equipment[j].mass_kg * z * z;
    }
  }
#undef AT
  free(K);
  free(M);
  free(Mb);
  free(w);
  return ok;
}

/* The shares of `n` described modes against the FE eigenvectors (100 elements). In a pair of
 * modes closer than 2e-3 (the bogie pair and the eq1/eq3 pair of the symmetric Table 2) the
 * FE eigenvectors come out rotated within the pair by round-off (dsygv's eigenvector error
 * grows as 1/gap), which breaks the symmetry by up to 1e-3 in the shares; there each mode is
 * compared to 2e-3 and the pair's summed shares, which do not depend on the rotation (the
 * diagonal of the pair's M-orthogonal projector), to 1e-5. Elsewhere each share to 1e-5. */
static void check_against_fe(const eqtune_vehicle *v, size_t n, const double *f,
                             const eqtune_mode_info *mi) {
  const size_t nu = v->equipment_count, stride = 3 + nu;
  double f_fe[MAXM], sh_fe[MAXM * (3 + MAXU)], mine[MAXM * (3 + MAXU)];
  TEST_COND("FE eigenvectors", fe_mode_shares(v, 100, n, f_fe, sh_fe));
  for (size_t k = 0; k < n; k++) {
    mine[k * stride] = mi[k].energy_body;
    for (int i = 0; i < 2; i++) mine[k * stride + 1 + i] = mi[k].energy_bogie[i];
    for (size_t j = 0; j < nu; j++) mine[k * stride + 3 + j] = mi[k].energy_unit[j];
  }
  double worst = 0.0, worst_pair = 0.0;
  for (size_t k = 0; k < n; k++) {
    CHECK_CLOSE(f_fe[k], f[k], 1e-5, 0.0, "mode %zu: FE frequency", k);
    const int paired = (k > 0 && f[k] - f[k - 1] < 2e-3 * f[k]) ||
                       (k + 1 < n && f[k + 1] - f[k] < 2e-3 * f[k]);
    double d = 0.0;
    for (size_t i = 0; i < stride; i++) d = fmax(d, fabs(sh_fe[k * stride + i] - mine[k * stride + i]));
    CHECK_CLOSE(d, 0.0, 0.0, paired ? 2e-3 : 1e-5, "mode %zu (%.4f Hz): shares against the FE eigenvector", k, f[k]);
    if (!paired) worst = fmax(worst, d);
    if (paired && k + 1 < n && f[k + 1] - f[k] < 2e-3 * f[k]) {
      double dp = 0.0;
      for (size_t i = 0; i < stride; i++)
        dp = fmax(dp, fabs(sh_fe[k * stride + i] + sh_fe[(k + 1) * stride + i] - mine[k * stride + i] -
                           mine[(k + 1) * stride + i]));
      CHECK_CLOSE(dp, 0.0, 0.0, 1e-5, "modes %zu, %zu: summed shares against the FE pair", k, k + 1);
      worst_pair = fmax(worst_pair, dp);
    }
    if (getenv("SHOWFE")) {
      printf("  FE %.6f:", f_fe[k]);
      for (size_t i = 0; i < stride; i++) printf(" %.6f", sh_fe[k * stride + i]);
      printf("\n");
    }
  }
  printf("  shares against the FE eigenvectors (100 elements): worst %.2e single, %.2e pair sums\n",
         worst, worst_pair);
}

/* Table 2 with every damper removed (the modes do not depend on damping; the FE resonance
 * shape needs an undamped model), wheelsets excited with a delay so that every mode is. */
static eqtune_vehicle undamped(eqtune_vehicle v) {
  v.body.damping_value = 0.0;
  v.bogies.primary.damping_Ns_m = 0.0;
  v.bogies.secondary.damping_Ns_m = 0.0;
  v.excitation.coherent = 0;
  v.excitation.speed_kmh = 200.0;
  return v;
}

static void test_table2_elastic(void) {
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  for (int j = 0; j < 3; j++) eq[j].damping_ratio = 0.0;
  v = undamped(v);
  double f[MAXM], shares[MAXM * MAXU];
  eqtune_mode_info mi[MAXM];
  size_t n = 0;
  eqtune_model *m = modes_of(&v, "Table 2 elastic model", "Table 2, units elastic at 8 Hz", 10, 3, f, mi,
                             shares, &n);
  static const double want_f[10] = {0.577, 0.797, 6.998, 7.006, 7.502,
                                    8.005, 8.006, 12.230, 28.61, 56.15};
  for (size_t k = 0; k < n && k < 10; k++) {
    CHECK_CLOSE(mi[k].frequency_Hz, want_f[k], 0.0, k < 8 ? 5e-4 : 1e-2, "elastic mode %zu frequency", k);
    CHECK_CLOSE(share_sum(&mi[k], 3), 1.0, 0.0, 1e-9, "elastic mode %zu shares sum", k);
  }
  if (n == 10) {
    TEST_COND("elastic: bounce, pitch", mi[0].kind == EQTUNE_MODE_BODY_BOUNCE &&
                                            mi[1].kind == EQTUNE_MODE_BODY_PITCH);
    TEST_COND("elastic: two bogie modes near 7 Hz",
              mi[2].kind == EQTUNE_MODE_BOGIE && mi[3].kind == EQTUNE_MODE_BOGIE);
    /* 8.005/8.006 Hz: the two 1000 kg units (eq1 at 15 m, eq3 at 10 m) in and out of phase
     * on a symmetric vehicle; each pair member is labelled with one of them */
    for (size_t k = 5; k < 7; k++) {
      TEST_COND("elastic: 8.005/8.006 Hz are equipment modes", mi[k].kind == EQTUNE_MODE_EQUIPMENT);
      TEST_COND("elastic: ... of eq1 or eq3", mi[k].unit == 0 || mi[k].unit == 2);
      TEST_COND("elastic: ... the units hold > 0.98 of the energy",
                mi[k].energy_unit[0] + mi[k].energy_unit[1] + mi[k].energy_unit[2] > 0.98);
      TEST_COND("elastic: ... eq1 and eq3 equally (symmetric vehicle)",
                fabs(mi[k].energy_unit[0] - mi[k].energy_unit[2]) < 1e-6);
    }
    /* 7.502 Hz: the 5000 kg eq2 at the centre, with the body's first bending */
    TEST_COND("elastic: 7.502 Hz is eq2's mode",
              mi[4].kind == EQTUNE_MODE_EQUIPMENT && mi[4].unit == 1);
    TEST_COND("elastic: 12.230 Hz is the first bending",
              mi[7].kind == EQTUNE_MODE_BODY_BENDING && mi[7].order == 1);
    TEST_COND("elastic: 28.61 Hz is the second bending",
              mi[8].kind == EQTUNE_MODE_BODY_BENDING && mi[8].order == 2);
    TEST_COND("elastic: 56.15 Hz is the third bending",
              mi[9].kind == EQTUNE_MODE_BODY_BENDING && mi[9].order == 3);
  }
  check_against_fe(&v, n, f, mi);

  /* the mass-normalised shape: Σ m z² + ∫ρZ² = 1, and the bogie frames as K_s Z(l_b) */
  double xb[2] = {v.bogies.positions_m[0], v.bogies.positions_m[1]}, zbody[2], zb[2], zu[3];
  eqtune_error err = {0};
  eqtune_status st = eqtune_mode_shape(m, f[7], 2, xb, zbody, zb, zu, &err);
  TEST_COND("mode shape", st == EQTUNE_OK);
  if (st == EQTUNE_OK) {
    const double w2 = pow(6.283185307179586 * f[7], 2.0);
    const double Ks = v.bogies.secondary.stiffness_N_m /
                      (v.bogies.secondary.stiffness_N_m + 2 * v.bogies.primary.stiffness_N_m -
                       v.bogies.mass_kg * w2);
    for (int i = 0; i < 2; i++) CHECK_CLOSE(zb[i], Ks * zbody[i], 1e-12, 0.0, "bogie %d = K_s Z(l_b)", i);
    CHECK_CLOSE(v.bogies.mass_kg * zb[0] * zb[0], mi[7].energy_bogie[0], 1e-9, 0.0,
                "normalised shape: bogie energy is the share");
    CHECK_CLOSE(eq[1].mass_kg * zu[1] * zu[1], mi[7].energy_unit[1], 1e-9, 0.0,
                "normalised shape: unit energy is the share");
  }
  eqtune_model_destroy(m);
}

/* An asymmetric vehicle (no close pairs): every share against the FE eigenvector. */
static void test_asymmetric(void) {
  eqtune_vehicle v = eqtune_vehicle_default();
  v.bogies.positions_m[0] = 20.0;
  v.bogies.positions_m[1] = 4.0;
  eqtune_equipment eq[3];
  const double mass[3] = {800.0, 3000.0, 1500.0}, pos[3] = {6.25, 11.5, 17.75}, fr[3] = {6.0, 9.5, 0.0};
  for (int j = 0; j < 3; j++) {
    eq[j] = eqtune_equipment_default();
    snprintf(eq[j].name, sizeof eq[j].name, "u%d", j);
    eq[j].mass_kg = mass[j];
    eq[j].position_m = pos[j];
    eq[j].mount = fr[j] > 0.0 ? EQTUNE_MOUNT_ELASTIC : EQTUNE_MOUNT_RIGID;
    eq[j].frequency_Hz = fr[j] > 0.0 ? fr[j] : 8.0;
  }
  v.equipment = eq;
  v.equipment_count = 3;
  double f[MAXM], shares[MAXM * MAXU];
  eqtune_mode_info mi[MAXM];
  size_t n = 0;
  eqtune_model *m = modes_of(&v, "asymmetric model", "asymmetric vehicle (u0 elastic 6 Hz, u1 elastic 9.5 Hz, u2 rigid)", 10, 3, f, mi,
                             shares, &n);
  for (size_t k = 0; k < n; k++)
    CHECK_CLOSE(share_sum(&mi[k], 3), 1.0, 0.0, 1e-9, "asymmetric mode %zu shares sum", k);
  check_against_fe(&v, n, f, mi);
  int u0 = 0, u1 = 0;
  for (size_t k = 0; k < n; k++) {
    u0 += mi[k].kind == EQTUNE_MODE_EQUIPMENT && mi[k].unit == 0;
    u1 += mi[k].kind == EQTUNE_MODE_EQUIPMENT && mi[k].unit == 1;
    TEST_COND("asymmetric: the rigid unit never labels a mode",
              !(mi[k].kind == EQTUNE_MODE_EQUIPMENT && mi[k].unit == 2));
  }
  TEST_COND("asymmetric: one mode each for the elastic units", u0 == 1 && u1 == 1);
  eqtune_model_destroy(m);
}

/* The trailer of the new-user case (26.5 m, 38 t, four units elastic at 9 Hz, the 2.8 t
 * transformer at the centre), built here from its description. */
static eqtune_vehicle trailer(eqtune_equipment eq[4]) {
  eqtune_vehicle v = eqtune_vehicle_default();
  v.body.length_m = 26.5;
  v.body.mass_kg = 38000.0;
  v.body.bending_stiffness_Nm2 = 4.5e9;
  v.body.damping_value = 0.02;
  v.bogies.positions_m[0] = 4.5;
  v.bogies.positions_m[1] = 22.0;
  v.bogies.mass_kg = 2600.0;
  v.bogies.wheelset_half_spacing_m = 1.25;
  v.bogies.primary.stiffness_N_m = 1.8e6;
  v.bogies.primary.damping_Ns_m = 2.0e4;
  v.bogies.secondary.stiffness_N_m = 3.0e5;
  v.bogies.secondary.damping_Ns_m = 2.5e4;
  static const char *const names[4] = {"transformer", "converter", "water_tank", "battery"};
  const double mass[4] = {2800.0, 900.0, 600.0, 400.0}, pos[4] = {13.25, 9.0, 17.5, 19.2},
               len[4] = {3.0, 2.0, 1.5, 1.0};
  for (int j = 0; j < 4; j++) {
    eq[j] = eqtune_equipment_default();
    snprintf(eq[j].name, sizeof eq[j].name, "%s", names[j]);
    eq[j].mass_kg = mass[j];
    eq[j].position_m = pos[j];
    eq[j].length_m = len[j];
    eq[j].mount = EQTUNE_MOUNT_ELASTIC;
    eq[j].frequency_Hz = 9.0;
    eq[j].damping_ratio = 0.06;
  }
  v.equipment = eq;
  v.equipment_count = 4;
  v.excitation.coherent = 0;
  v.excitation.speed_kmh = 300.0;
  return v;
}

/* The units a label names: "eq1+eq3" for the in-phase and anti-phase modes of Table 2's two
 * 1 t units, "body_bending 1 + transformer" for the trailer's split modes; the rule (elastic
 * units with >= 25 % of the energy) checked against the FE eigenvectors' shares. */
static void test_named_units(void) {
  char buf[128];
  size_t named[MAXU];
  eqtune_error err = {0};
  {
    eqtune_equipment eq[3];
    eqtune_vehicle v = paper_vehicle(eq, 1);
    eqtune_model *m = NULL;
    TEST_COND("Table 2 elastic model", eqtune_model_create(&v, &m, &err) == EQTUNE_OK);
    double f[MAXM], shares[MAXM * MAXU];
    eqtune_mode_info mi[MAXM];
    const size_t n = describe(m, 10, f, mi, shares);
    if (n == 10) {
      for (size_t k = 5; k < 7; k++) {
        const size_t nn = eqtune_mode_named_units(m, &mi[k], named);
        eqtune_mode_label(m, &mi[k], buf, sizeof buf);
        snprintf(buf + 64, 64, "Table 2 mode %zu (%.3f Hz) is eq1+eq3", k + 1, f[k]);
        TEST_COND(buf + 64, nn == 2 && named[0] == 0 && named[1] == 2 && strcmp(buf, "eq1+eq3") == 0);
        if (strcmp(buf, "eq1+eq3") != 0) printf("  got \"%s\"\n", buf);
      }
      eqtune_mode_label(m, &mi[4], buf, sizeof buf);
      TEST_COND("Table 2 mode 5 (7.502 Hz) is eq2", strcmp(buf, "eq2") == 0);
      eqtune_mode_label(m, &mi[0], buf, sizeof buf);
      TEST_COND("Table 2 mode 1 is body_bounce, no unit with 25 %", strcmp(buf, "body_bounce") == 0);
      eqtune_mode_label(m, &mi[7], buf, sizeof buf);
      TEST_COND("Table 2 mode 8 is body_bending 1, no unit with 25 %", strcmp(buf, "body_bending 1") == 0);
      /* a short buffer: cut, terminated, the whole length returned */
      char small[5];
      const size_t len = eqtune_mode_label(m, &mi[5], small, sizeof small);
      TEST_COND("a label cut to its buffer, with its whole length returned",
                len == strlen("eq1+eq3") && strcmp(small, "eq1+") == 0);
    }
    eqtune_model_destroy(m);
  }
  {
    eqtune_equipment eq[4];
    eqtune_vehicle v = trailer(eq);
    /* the labels with the trailer's damping; the FE comparison below on its undamped twin */
    eqtune_model *md = NULL;
    TEST_COND("trailer model (damped)", eqtune_model_create(&v, &md, &err) == EQTUNE_OK);
    {
      double f[MAXM], shares[MAXM * MAXU];
      eqtune_mode_info mi[MAXM];
      const size_t n = describe(md, 10, f, mi, shares);
      int split = 0;
      for (size_t k = 0; k < n; k++) {
        if (!(fabs(f[k] - 7.7) < 0.1 || fabs(f[k] - 11.0) < 0.1)) continue;
        split++;
        eqtune_mode_label(md, &mi[k], buf, sizeof buf);
        snprintf(buf + 64, 64, "trailer %.2f Hz is body_bending 1 + transformer", f[k]);
        TEST_COND(buf + 64, strcmp(buf, "body_bending 1 + transformer") == 0);
        if (strcmp(buf, "body_bending 1 + transformer") != 0) printf("  got \"%s\"\n", buf);
        CHECK_CLOSE(mi[k].energy_unit[0], 0.4, 0.0, 0.1, "trailer %.2f Hz: transformer's share", f[k]);
      }
      TEST_COND("the trailer has its two split modes near 7.7 and 11.0 Hz", split == 2);
    }
    eqtune_model_destroy(md);
    for (int j = 0; j < 4; j++) eq[j].damping_ratio = 0.0;
    v = undamped(v);
    eqtune_model *m = NULL;
    TEST_COND("trailer model", eqtune_model_create(&v, &m, &err) == EQTUNE_OK);
    double f[MAXM], shares[MAXM * MAXU];
    eqtune_mode_info mi[MAXM];
    const size_t n = describe(m, 10, f, mi, shares);
    print_modes("the trailer, undamped (four units elastic at 9 Hz)", n, mi, 4);
    /* the rule from the FE eigenvectors. 530 elements put every attachment on a node; so fine
     * a mesh makes dsygv's eigenpairs inexact (frequencies to 3e-3 for the rigid-body modes,
     * unit shares to 6e-3: the stiffness matrix's condition grows as ne^4), so the FE decides
     * only the rule's outcome, and every FE share must lie at least 0.02 from 25 % for that
     * outcome to be its own. */
    double f_fe[MAXM], sh_fe[MAXM * (3 + MAXU)];
    const int fe_ok = fe_mode_shares(&v, 530, n, f_fe, sh_fe);
    TEST_COND("trailer FE eigenvectors", fe_ok);
    for (size_t k = 0; fe_ok && k < n; k++) {
      size_t want[MAXU], nw = 0;
      for (size_t j = 0; j < 4; j++)
        if (sh_fe[k * 7 + 3 + j] >= 0.25 || (int)j == mi[k].unit) want[nw++] = j;
      const size_t nn = eqtune_mode_named_units(m, &mi[k], named);
      snprintf(buf, sizeof buf, "trailer mode %zu (%.3f Hz): the named units are the FE's >= 25 %%", k + 1, f[k]);
      TEST_COND(buf, nn == nw && memcmp(named, want, nn * sizeof *named) == 0);
      double d = 0.0, margin = 1.0;
      for (size_t j = 0; j < 4; j++) {
        d = fmax(d, fabs(sh_fe[k * 7 + 3 + j] - mi[k].energy_unit[j]));
        margin = fmin(margin, fabs(sh_fe[k * 7 + 3 + j] - 0.25));
      }
      snprintf(buf, sizeof buf, "trailer mode %zu: every FE unit share >= 0.02 from 25 %%", k + 1);
      TEST_COND(buf, margin >= 0.02);
      printf("  trailer mode %zu: FE %.6f Hz, exact %.6f Hz, unit shares differ by %.2e\n", k + 1, f_fe[k], f[k], d);
    }
    eqtune_model_destroy(m);
  }
}

static void test_light_unit(void) {
  eqtune_vehicle v = eqtune_vehicle_default();
  eqtune_equipment e = eqtune_equipment_default();
  snprintf(e.name, sizeof e.name, "light");
  e.mass_kg = 100.0;
  e.position_m = 8.0;
  e.mount = EQTUNE_MOUNT_ELASTIC;
  e.frequency_Hz = 3.0;
  v.equipment = &e;
  v.equipment_count = 1;
  eqtune_model *m = NULL;
  eqtune_error err = {0};
  TEST_COND("light unit model", eqtune_model_create(&v, &m, &err) == EQTUNE_OK);
  double f[MAXM], shares[MAXM];
  eqtune_mode_info mi[MAXM];
  const size_t n = describe(m, 4, f, mi, shares);
  print_modes("a 100 kg unit at 3 Hz on the Table 2 body", n, mi, 1);
  int seen = 0;
  for (size_t k = 0; k < n; k++) {
    CHECK_CLOSE(share_sum(&mi[k], 1), 1.0, 0.0, 1e-9, "light unit mode %zu shares sum", k);
    if (fabs(mi[k].frequency_Hz - 3.0) < 0.1) {
      seen = 1;
      TEST_COND("the 3 Hz mode is the unit's", mi[k].kind == EQTUNE_MODE_EQUIPMENT && mi[k].unit == 0);
      TEST_COND("... with share > 0.9", mi[k].energy_unit[0] > 0.9);
    } else {
      TEST_COND("the other modes are not the unit's", mi[k].kind != EQTUNE_MODE_EQUIPMENT);
    }
  }
  TEST_COND("a mode near 3 Hz", seen);
  eqtune_model_destroy(m);
}

static void test_bare_body(void) {
  eqtune_vehicle v = eqtune_vehicle_default();
  v.bogies.secondary.stiffness_N_m = 2.0e7;
  v.bogies.primary.stiffness_N_m = 1.0e8;
  eqtune_model *m = NULL;
  eqtune_error err = {0};
  TEST_COND("bare body model", eqtune_model_create(&v, &m, &err) == EQTUNE_OK);
  double f[MAXM];
  eqtune_mode_info mi[MAXM];
  const size_t n = describe(m, 9, f, mi, NULL);
  print_modes("bare body, stiff suspension", n, mi, 0);
  int next = 1;
  for (size_t k = 0; k < n; k++) {
    CHECK_CLOSE(share_sum(&mi[k], 0), 1.0, 0.0, 1e-9, "bare body mode %zu shares sum", k);
    if (mi[k].kind != EQTUNE_MODE_BODY_BENDING) continue;
    if (next <= 3) {
      TEST_COND("bare body: bending orders 1, 2, 3 in order", mi[k].order == next);
      if (mi[k].order != next) printf("  mode %zu: order %d, want %d\n", k, mi[k].order, next);
    }
    next++;
  }
  TEST_COND("bare body: at least three bending modes", next > 3);
  double fb = 0.0;
  TEST_COND("bare body: first bending", eqtune_first_bending_Hz(m, &fb, &err) == EQTUNE_OK);
  for (size_t k = 0; k < n; k++)
    if (mi[k].kind == EQTUNE_MODE_BODY_BENDING && mi[k].order == 1) {
      CHECK_CLOSE(fb, mi[k].frequency_Hz, 1e-12, 0.0, "bare body: first bending is the labelled one");
      break;
    }
  eqtune_model_destroy(m);
}

static void test_errors(void) {
  eqtune_vehicle v = eqtune_vehicle_default();
  eqtune_model *m = NULL;
  eqtune_error err = {0};
  eqtune_model_create(&v, &m, &err);
  eqtune_mode_info mi[1];
  double f = -1.0, fb;
  TEST_COND("describe: negative frequency is EINVAL",
            eqtune_modes_describe(m, 1, &f, mi, NULL, &err) == EQTUNE_EINVAL && strstr(err.msg, "-1"));
  TEST_COND("describe: NULL model is EINVAL",
            eqtune_modes_describe(NULL, 1, &f, mi, NULL, &err) == EQTUNE_EINVAL);
  f = 1.0;
  TEST_COND("describe: NULL output is EINVAL",
            eqtune_modes_describe(m, 1, &f, NULL, NULL, &err) == EQTUNE_EINVAL);
  TEST_COND("describe: count 0 is fine", eqtune_modes_describe(m, 0, NULL, NULL, NULL, &err) == EQTUNE_OK);
  double x = 30.0, z;
  TEST_COND("shape: point off the body is EINVAL",
            eqtune_mode_shape(m, 1.0, 1, &x, &z, NULL, NULL, &err) == EQTUNE_EINVAL);
  TEST_COND("first bending: NULL is EINVAL", eqtune_first_bending_Hz(m, NULL, &err) == EQTUNE_EINVAL &&
                                                 eqtune_first_bending_Hz(NULL, &fb, &err) == EQTUNE_EINVAL);
  /* a unit with equipment needs the share buffer */
  eqtune_equipment e[3];
  eqtune_vehicle pv = paper_vehicle(e, 0);
  eqtune_model *pm = NULL;
  eqtune_model_create(&pv, &pm, &err);
  TEST_COND("describe: no share buffer with equipment is EINVAL",
            eqtune_modes_describe(pm, 1, &f, mi, NULL, &err) == EQTUNE_EINVAL);
  eqtune_model_destroy(pm);
  eqtune_model_destroy(m);
  static const char *names[] = {"body_bounce", "body_pitch", "body_bending", "bogie", "equipment"};
  for (int k = 0; k < EQTUNE_MODE_KIND_COUNT; k++)
    TEST_COND("kind names", eqtune_mode_kind_name((eqtune_mode_kind)k) &&
                                strcmp(eqtune_mode_kind_name((eqtune_mode_kind)k), names[k]) == 0);
  TEST_COND("kind name out of range is NULL", eqtune_mode_kind_name(EQTUNE_MODE_KIND_COUNT) == NULL);
}

int main(void) {
  test_table2_rigid();
  test_table2_elastic();
  test_asymmetric();
  test_named_units();
  test_light_unit();
  test_bare_body();
  test_errors();
  return test_report();
}
