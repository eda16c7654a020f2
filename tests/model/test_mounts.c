/* Mounts stated by their stiffness (stiffness_N_m, damping_Ns_m) or by their frequency and
 * damping ratio (frequency_Hz, damping_ratio); include/eqtune/model.h.
 *
 *  - Both forms against the closed form of the paper's eqs. (33), (34): k = m (2π f)²,
 *    c = 2 ζ √(k m), each solved for the unstated number.
 *  - A pair of vehicles, one stating f and ζ, the other k and c with k = m (2π f)² and
 *    c = 2 ζ √(k m) exact in doubles (constructed here): the same model bit for bit (every
 *    mount field, the FRF at every point, the natural frequencies and their energy shares).
 *  - Stiffness-stated units with an arbitrary k: the FRF equals that of the frequency-stated
 *    twin f = √(k/m) / 2π to rounding.
 *  - The problem file: stiffness_N_m and damping_Ns_m read; --set of one of a pair replaces
 *    the other; a mass change keeps the stated k (f follows) or the stated f (k follows).
 *  - The design variable NAME.stiffness_N_m: its start value from a frequency-stated unit, and
 *    a design sets k as stated.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/config.h"
#include "eqtune/modes.h"
#include "eqtune/optimizer.h"
#include "eqtune/solver.h"
#include "test_util.h"
#include "test_vehicles.h"

static const double TWO_PI = 6.283185307179586476925286766559;
static const char *const DATA = EQTUNE_TEST_DATA_DIR;

enum { NPTS = 251, NFREQ = 60, NMODES = 10, MAXU = 3 };

static void test_closed_form(void) {
  eqtune_equipment e = eqtune_equipment_default();
  e.mount = EQTUNE_MOUNT_ELASTIC;
  e.mass_kg = 2800.0;
  e.spring = EQTUNE_SPRING_BY_STIFFNESS;
  e.stiffness_N_m = 8.95e6;
  e.damper = EQTUNE_DAMPER_BY_COEFFICIENT;
  e.damping_Ns_m = 1.9e4;
  eqtune_mount_values mv = eqtune_equipment_mount_values(&e);
  /* f = √(k/m)/2π: (2π f)² m must give k back */
  CHECK_CLOSE(mv.stiffness_N_m, 8.95e6, 0, 0, "stated k kept");
  CHECK_CLOSE(2800.0 * pow(TWO_PI * mv.frequency_Hz, 2), 8.95e6, 1e-14, 0, "m (2 pi f)^2 = k");
  CHECK_CLOSE(mv.frequency_Hz, 8.999, 1e-3, 0, "f of 8.95e6 N/m under 2800 kg is about 9 Hz");
  CHECK_CLOSE(mv.damping_Ns_m, 1.9e4, 0, 0, "stated c kept");
  CHECK_CLOSE(2.0 * mv.damping_ratio * sqrt(8.95e6 * 2800.0), 1.9e4, 1e-14, 0, "2 zeta sqrt(k m) = c");

  e.spring = EQTUNE_SPRING_BY_FREQUENCY;
  e.frequency_Hz = 7.5;
  e.damper = EQTUNE_DAMPER_BY_RATIO;
  e.damping_ratio = 0.06;
  mv = eqtune_equipment_mount_values(&e);
  CHECK_CLOSE(mv.frequency_Hz, 7.5, 0, 0, "stated f kept");
  CHECK_CLOSE(mv.stiffness_N_m, 2800.0 * pow(TWO_PI * 7.5, 2), 1e-15, 0, "k = m (2 pi f)^2");
  CHECK_CLOSE(mv.damping_Ns_m, 0.12 * sqrt(mv.stiffness_N_m * 2800.0), 1e-15, 0, "c = 2 zeta sqrt(k m)");
  /* a heavier box on the same rubber: k stays, f falls as 1/sqrt(m) */
  e.spring = EQTUNE_SPRING_BY_STIFFNESS;
  e.stiffness_N_m = mv.stiffness_N_m;
  e.mass_kg = 3400.0;
  const eqtune_mount_values heavy = eqtune_equipment_mount_values(&e);
  CHECK_CLOSE(heavy.frequency_Hz, 7.5 * sqrt(2800.0 / 3400.0), 1e-14, 0, "f = f0 sqrt(m0/m) at equal k");
}

/* A spring stated both ways whose derived numbers are exact in doubles: f near f0 such that
 * k = m (2π f)² gives √(k/m)/2π == f, and ζ near z0 such that c = 2 ζ √(k m) gives back ζ.
 * Returns 0 when none is found among the candidates tried (the test then fails). */
static int exact_pair(double m, double f0, double z0, double *f, double *k, double *z, double *c) {
  for (int i = 0; i < 4096; i++) {
    const double fi = f0 + i * 0x1p-20, w = TWO_PI * fi, ki = m * w * w;
    if (sqrt(ki / m) / TWO_PI != fi) continue;
    for (int j = 0; j < 4096; j++) {
      const double zj = z0 + j * 0x1p-30, s = sqrt(ki * m), cj = 2.0 * zj * s;
      if (cj / (2.0 * s) != zj) continue;
      *f = fi, *k = ki, *z = zj, *c = cj;
      return 1;
    }
  }
  return 0;
}

static int same_doubles(const double *a, const double *b, size_t n) {
  return memcmp(a, b, n * sizeof *a) == 0;
}

/* FRF at NFREQ frequencies and NPTS points, modes and shares of vehicle v. */
typedef struct {
  double h[NFREQ][2 * NPTS];
  double modes[NMODES];
  double shares[NMODES * MAXU];
  double energy_body[NMODES];
  size_t found;
  double mount[MAXU][4];
} response;

static int respond(const eqtune_vehicle *v, response *r) {
  eqtune_model *m = NULL;
  eqtune_solver *s = NULL;
  eqtune_error err = {0};
  double x[NPTS];
  eqtune_mode_info mi[NMODES];
  memset(r, 0, sizeof *r);
  for (int i = 0; i < NPTS; i++) x[i] = v->body.length_m * i / (NPTS - 1);
  int ok = eqtune_model_create(v, &m, &err) == EQTUNE_OK &&
           eqtune_solver_create(m, NPTS, x, &s, &err) == EQTUNE_OK;
  for (int k = 0; ok && k < NFREQ; k++)
    ok = eqtune_solver_frf(s, 3.0 + 0.37 * k, EQTUNE_QUANTITY_DISPLACEMENT, r->h[k], &err) == EQTUNE_OK;
  ok = ok && eqtune_modes(m, NMODES, 0.0, r->modes, &r->found, &err) == EQTUNE_OK &&
       eqtune_modes_describe(m, r->found, r->modes, mi, r->shares, &err) == EQTUNE_OK;
  for (size_t k = 0; ok && k < r->found; k++) r->energy_body[k] = mi[k].energy_body;
  for (size_t j = 0; ok && j < v->equipment_count; j++) {
    const eqtune_equipment *e = &eqtune_model_vehicle(m)->equipment[j];
    r->mount[j][0] = e->frequency_Hz;
    r->mount[j][1] = e->stiffness_N_m;
    r->mount[j][2] = e->damping_ratio;
    r->mount[j][3] = e->damping_Ns_m;
  }
  if (!ok) printf("  %s\n", err.msg);
  eqtune_solver_destroy(s);
  eqtune_model_destroy(m);
  return ok;
}

static void test_bit_for_bit(void) {
  eqtune_equipment ef[3], ek[3], mixed[3];
  eqtune_vehicle vf = paper_vehicle(ef, 1), vk = paper_vehicle(ek, 1), vm = paper_vehicle(mixed, 1);
  int found = 1;
  for (int j = 0; j < 3; j++) {
    double f = NAN, k = NAN, z = NAN, c = NAN;
    found &= exact_pair(ef[j].mass_kg, 8.0 - 0.25 * j, 0.06, &f, &k, &z, &c);
    ef[j].frequency_Hz = f;
    ef[j].damping_ratio = z;
    ek[j].spring = EQTUNE_SPRING_BY_STIFFNESS;
    ek[j].stiffness_N_m = k;
    ek[j].damper = EQTUNE_DAMPER_BY_COEFFICIENT;
    ek[j].damping_Ns_m = c;
    ek[j].frequency_Hz = ek[j].damping_ratio = -1.0; /* not stated: must not be read */
    /* each pair stated differently: k with ζ, f with c */
    mixed[j].spring = j % 2 ? EQTUNE_SPRING_BY_STIFFNESS : EQTUNE_SPRING_BY_FREQUENCY;
    mixed[j].damper = j % 2 ? EQTUNE_DAMPER_BY_RATIO : EQTUNE_DAMPER_BY_COEFFICIENT;
    mixed[j].frequency_Hz = j % 2 ? -1.0 : f;
    mixed[j].stiffness_N_m = j % 2 ? k : -1.0;
    mixed[j].damping_ratio = j % 2 ? z : -1.0;
    mixed[j].damping_Ns_m = j % 2 ? -1.0 : c;
  }
  TEST_COND("exact (f, k) and (zeta, c) pairs constructed for the three units", found);
  static response rf, rk, rm;
  const int ok = respond(&vf, &rf) && respond(&vk, &rk) && respond(&vm, &rm);
  TEST_COND("the three vehicles solve", ok);
  if (!ok) return;
  TEST_COND("ten modes found", rf.found == NMODES && rk.found == NMODES && rm.found == NMODES);
  const response *other[2] = {&rk, &rm};
  const char *what[2] = {"k and c stated", "k/zeta and f/c stated"};
  for (int o = 0; o < 2; o++) {
    char d[160];
    snprintf(d, sizeof d, "%s: every mount field of the model bit for bit", what[o]);
    TEST_COND(d, same_doubles(&rf.mount[0][0], &other[o]->mount[0][0], MAXU * 4));
    snprintf(d, sizeof d, "%s: FRF at %d frequencies x %d points bit for bit", what[o], NFREQ, NPTS);
    TEST_COND(d, same_doubles(&rf.h[0][0], &other[o]->h[0][0], NFREQ * 2 * NPTS));
    snprintf(d, sizeof d, "%s: natural frequencies and energy shares bit for bit", what[o]);
    TEST_COND(d, same_doubles(rf.modes, other[o]->modes, NMODES) &&
                     same_doubles(rf.shares, other[o]->shares, NMODES * MAXU) &&
                     same_doubles(rf.energy_body, other[o]->energy_body, NMODES));
  }
  /* the comparison can fail: a spring 1 ulp stiffer changes the response */
  ek[1].stiffness_N_m = nextafter(ek[1].stiffness_N_m, INFINITY);
  static response r1;
  TEST_COND("a 1-ulp stiffer spring solves", respond(&vk, &r1));
  TEST_COND("a 1-ulp stiffer spring does not give the same FRF bits",
            !same_doubles(&rf.h[0][0], &r1.h[0][0], NFREQ * 2 * NPTS));
}

static void test_arbitrary_stiffness(void) {
  eqtune_equipment ef[3], ek[3];
  eqtune_vehicle vf = paper_vehicle(ef, 1), vk = paper_vehicle(ek, 1);
  const double k[3] = {2.31e6, 1.377e7, 3.3e6}, c[3] = {4.1e3, 1.7e4, 0.0};
  for (int j = 0; j < 3; j++) {
    ek[j].spring = EQTUNE_SPRING_BY_STIFFNESS;
    ek[j].stiffness_N_m = k[j];
    ek[j].damper = EQTUNE_DAMPER_BY_COEFFICIENT;
    ek[j].damping_Ns_m = c[j];
    ef[j].frequency_Hz = sqrt(k[j] / ef[j].mass_kg) / TWO_PI;
    ef[j].damping_ratio = c[j] / (2.0 * sqrt(k[j] * ef[j].mass_kg));
  }
  static response rf, rk;
  const int ok = respond(&vf, &rf) && respond(&vk, &rk);
  TEST_COND("stiffness-stated and frequency-stated twins solve", ok);
  if (!ok) return;
  double worst = 0.0, scale = 0.0;
  for (int i = 0; i < NFREQ; i++)
    for (int p = 0; p < 2 * NPTS; p++) {
      worst = fmax(worst, fabs(rf.h[i][p] - rk.h[i][p]));
      scale = fmax(scale, fabs(rf.h[i][p]));
    }
  CHECK_CLOSE(worst / scale, 0.0, 0, 1e-12, "FRF of k-stated units vs their f-stated twins (max diff / max |H|)");
  for (size_t k2 = 0; k2 < rf.found; k2++)
    CHECK_CLOSE(rk.modes[k2], rf.modes[k2], 1e-12, 0, "mode %zu of the twins", k2 + 1);
}

static eqtune_problem *load_base(size_t n, const char *const *ov) {
  eqtune_problem *p = NULL;
  eqtune_error err = {0};
  char path[1024];
  snprintf(path, sizeof path, "%s/good/base.cfg", DATA);
  if (eqtune_problem_load(path, n, ov, &p, &err) != EQTUNE_OK) printf("  (%s)\n", err.msg);
  return p;
}

/* k, f of base.cfg's eq1 (1000 kg, elastic at 8 Hz in the file) as the model sees it. */
static int model_mount(const eqtune_problem *p, eqtune_mount_values *mv) {
  eqtune_model *m = NULL;
  eqtune_error err = {0};
  if (eqtune_model_create(&p->vehicle, &m, &err) != EQTUNE_OK) return 0;
  const eqtune_equipment *e = &eqtune_model_vehicle(m)->equipment[0];
  mv->frequency_Hz = e->frequency_Hz;
  mv->stiffness_N_m = e->stiffness_N_m;
  mv->damping_ratio = e->damping_ratio;
  mv->damping_Ns_m = e->damping_Ns_m;
  eqtune_model_destroy(m);
  return 1;
}

static void test_problem_file(void) {
  eqtune_mount_values mv;
  {
    const char *ov[] = {"equipment.eq1.stiffness_N_m=2.5e6", "equipment.eq1.damping_Ns_m=3000"};
    eqtune_problem *p = load_base(2, ov);
    TEST_COND("--set stiffness_N_m and damping_Ns_m replace frequency_Hz and damping_ratio", p != NULL);
    if (p) {
      const eqtune_equipment *e = &p->vehicle.equipment[0];
      TEST_COND("the unit states its stiffness and its damping coefficient",
                e->spring == EQTUNE_SPRING_BY_STIFFNESS && e->damper == EQTUNE_DAMPER_BY_COEFFICIENT &&
                    e->stiffness_N_m == 2.5e6 && e->damping_Ns_m == 3000.0);
      TEST_COND("the model of it", model_mount(p, &mv));
      CHECK_CLOSE(mv.stiffness_N_m, 2.5e6, 0, 0, "model k as stated");
      CHECK_CLOSE(mv.frequency_Hz, sqrt(2.5e6 / 1000.0) / TWO_PI, 1e-15, 0, "model f = sqrt(k/m)/2pi");
      CHECK_CLOSE(mv.damping_ratio, 3000.0 / (2.0 * sqrt(2.5e6 * 1000.0)), 1e-15, 0, "model zeta = c/(2 sqrt(k m))");
    }
    eqtune_problem_destroy(p);
  }
  {
    /* the what-if of a heavier box: k stated stays; f stated stays */
    const char *ok[] = {"equipment.eq1.stiffness_N_m=2.5e6", "equipment.eq1.mass_kg=1300"};
    eqtune_problem *p = load_base(2, ok);
    TEST_COND("a k-stated unit made heavier loads", p && model_mount(p, &mv));
    if (p) {
      CHECK_CLOSE(mv.stiffness_N_m, 2.5e6, 0, 0, "heavier k-stated unit keeps k");
      CHECK_CLOSE(mv.frequency_Hz, sqrt(2.5e6 / 1300.0) / TWO_PI, 1e-15, 0, "and its f follows the mass");
      CHECK_CLOSE(mv.damping_ratio, 0.06, 0, 0, "and its stated zeta");
    }
    eqtune_problem_destroy(p);
    const char *of[] = {"equipment.eq1.mass_kg=1300"};
    p = load_base(1, of);
    TEST_COND("an f-stated unit made heavier loads", p && model_mount(p, &mv));
    if (p) {
      CHECK_CLOSE(mv.frequency_Hz, 8.0, 0, 0, "heavier f-stated unit keeps f");
      CHECK_CLOSE(mv.stiffness_N_m, 1300.0 * pow(TWO_PI * 8.0, 2), 1e-15, 0, "and its k follows the mass");
    }
    eqtune_problem_destroy(p);
  }
  {
    /* back to frequency_Hz after stiffness_N_m: a later --set wins */
    const char *ov[] = {"equipment.eq1.stiffness_N_m=2.5e6", "equipment.eq1.frequency_Hz=9"};
    eqtune_problem *p = load_base(2, ov);
    TEST_COND("--set frequency_Hz after stiffness_N_m states f again",
              p && p->vehicle.equipment[0].spring == EQTUNE_SPRING_BY_FREQUENCY &&
                  p->vehicle.equipment[0].frequency_Hz == 9.0);
    eqtune_problem_destroy(p);
  }
}

static void test_variable(void) {
  eqtune_equipment eq[3], out[3];
  eqtune_vehicle v = paper_vehicle(eq, 1), applied;
  eqtune_variable_spec spec = {"eq1,eq3.stiffness_N_m", 1.0e6, 5.0e6};
  eqtune_design *d = NULL;
  eqtune_error err = {0};
  TEST_COND("a design over eq1,eq3.stiffness_N_m", eqtune_design_create(&v, 1, &spec, &d, &err) == EQTUNE_OK);
  if (!d) { printf("  %s\n", err.msg); return; }
  TEST_COND("its parameter is stiffness_N_m", eqtune_design_param(d, 0) == EQTUNE_PARAM_STIFFNESS &&
                                                  strcmp(eqtune_param_name(EQTUNE_PARAM_STIFFNESS), "stiffness_N_m") == 0);
  double x = 0.0;
  eqtune_design_start(d, &x);
  CHECK_CLOSE(x, 1000.0 * pow(TWO_PI * 8.0, 2), 1e-15, 0, "start: k of the 8 Hz mounts, m (2 pi f)^2");
  x = 3.0e6;
  eqtune_design_apply(d, &x, &applied, out);
  TEST_COND("eq1 and eq3 state k = 3e6, eq2 keeps its frequency",
            out[0].spring == EQTUNE_SPRING_BY_STIFFNESS && out[0].stiffness_N_m == 3.0e6 &&
                out[2].spring == EQTUNE_SPRING_BY_STIFFNESS && out[2].stiffness_N_m == 3.0e6 &&
                out[1].spring == EQTUNE_SPRING_BY_FREQUENCY && out[1].frequency_Hz == 8.0);
  eqtune_design_destroy(d);
  TEST_COND("frequency_Hz and stiffness_N_m are one property; damping_ratio another",
            eqtune_param_same_property(EQTUNE_PARAM_FREQUENCY, EQTUNE_PARAM_STIFFNESS) &&
                !eqtune_param_same_property(EQTUNE_PARAM_DAMPING, EQTUNE_PARAM_STIFFNESS));
  eq[1].mount = EQTUNE_MOUNT_RIGID;
  spec = (eqtune_variable_spec){"eq2.stiffness_N_m", 1.0e6, 5.0e6};
  TEST_COND("stiffness_N_m of a rigid unit is refused",
            eqtune_design_create(&v, 1, &spec, &d, &err) == EQTUNE_EINVAL && strstr(err.msg, "eq2 is rigid"));
}

int main(void) {
  test_closed_form();
  test_bit_for_bit();
  test_arbitrary_stiffness();
  test_problem_file();
  test_variable();
  return test_report();
}
