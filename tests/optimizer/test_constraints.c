/* Layout constraints: hand-computed slacks for every kind (touching = 0, overlapping < 0, the
 * equality tolerance), count == values written for 0..6 units and every spec combination, finite
 * values, distinct NUL-terminated names, satisfied(), and every precheck conflict with its
 * numbers in the message (plus feasible problems that must give none). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/optimizer.h"
#include "eqtune/sweep.h"
#include "test_util.h"

/* ---- fixtures -------------------------------------------------------------------------- */

typedef struct {
  eqtune_vehicle v;
  eqtune_equipment eq[8];
} fixture;

static void add_unit(fixture *f, const char *name, double mass_kg, double position_m,
                     double length_m) {
  eqtune_equipment *e = &f->eq[f->v.equipment_count++];
  *e = eqtune_equipment_default();
  snprintf(e->name, sizeof e->name, "%s", name);
  e->mass_kg = mass_kg;
  e->position_m = position_m;
  e->length_m = length_m;
  e->mount = EQTUNE_MOUNT_ELASTIC;
  e->frequency_Hz = 8.0;
  f->v.equipment = f->eq;
}

/* The body and bogies of problems/paper.cfg (L = 25 m, bogies at 21.5 and 3.5 m), no units. */
static void empty_vehicle(fixture *f) {
  memset(f, 0, sizeof *f);
  f->v = eqtune_vehicle_default();
  f->v.equipment = f->eq;
}

/* problems/paper.cfg: eq1 1 t at 15 m (2 m), eq2 5 t at 12.5 m (3 m), eq3 1 t at 10 m (2 m). */
static void paper(fixture *f) {
  empty_vehicle(f);
  add_unit(f, "eq1", 1000.0, 15.0, 2.0);
  add_unit(f, "eq2", 5000.0, 12.5, 3.0);
  add_unit(f, "eq3", 1000.0, 10.0, 2.0);
}

static const double PAPER_ZONES[2][2] = {{1.9, 5.1}, {19.9, 23.1}};

static eqtune_constraint_spec paper_spec(void) {
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.min_gap_m = 0.5;
  s.balance_tolerance_m = 0.3;
  s.keep_out_count = 2;
  s.keep_out_m = PAPER_ZONES;
  return s;
}

static eqtune_variable_spec var(const char *target, double min, double max) {
  eqtune_variable_spec v;
  memset(&v, 0, sizeof v);
  snprintf(v.target, sizeof v.target, "%s", target);
  v.min = min;
  v.max = max;
  return v;
}

/* Run the precheck of `s` on the design (f, vars); the message goes to msg. */
static size_t precheck(const eqtune_constraint_spec *s, const fixture *f, size_t nvars,
                       const eqtune_variable_spec *vars, char *msg, size_t msg_size) {
  eqtune_design *d = NULL;
  eqtune_error err;
  if (eqtune_design_create(&f->v, nvars, vars, &d, &err) != EQTUNE_OK) {
    printf("  design_create failed: %s\n", err.msg);
    TEST_COND("the test's design is accepted", 0);
    return (size_t)-1;
  }
  const size_t n = eqtune_constraints_precheck(s, d, msg, msg_size);
  eqtune_design_destroy(d);
  return n;
}

/* A check that prints the message when it fails. */
#define EXPECT_CONFLICTS(descr, got, want, msg)                                    \
  do {                                                                             \
    TEST_COND(descr, (got) == (want));                                             \
    if ((got) != (want)) printf("  got %zu conflicts, want %d: \"%s\"\n", (size_t)(got), (want), msg); \
  } while (0)

static void expect_in(const char *msg, const char *part) {
  char d[256];
  snprintf(d, sizeof d, "the message says \"%s\"", part);
  TEST_COND(d, strstr(msg, part) != NULL);
  if (!strstr(msg, part)) printf("  message: \"%s\"\n", msg);
}

static const eqtune_constraint_value *find(const eqtune_constraint_value *v, size_t n,
                                           const char *name) {
  for (size_t k = 0; k < n; k++)
    if (strcmp(v[k].name, name) == 0) return &v[k];
  printf("  no constraint named \"%s\"\n", name);
  return NULL;
}

/* ---- evaluation: hand-computed slacks ---------------------------------------------------- */

static void test_default_spec(void) {
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  TEST_COND("default spec: footprints on the body, nothing else",
            s.footprints_on_body && isnan(s.min_gap_m) && isnan(s.balance_tolerance_m) &&
                isnan(s.total_mass_kg) && s.keep_out_count == 0 && s.keep_out_m == NULL);
  TEST_COND("default spec, 3 units: 3 constraints", eqtune_constraint_count(&s, 3) == 3);
  TEST_COND("NULL spec: no constraints", eqtune_constraint_count(NULL, 3) == 0);
}

static void test_small_vehicle(void) {
  /* eq1 [0.5, 2.5], eq2 [9, 11], eq3 [11, 13] (touches eq2), eq4 [23.5, 25.5] (0.5 m off the
   * right end); 5000 kg at x_cm = (1500 + 20000 + 12000 + 24500)/5000 = 11.6 m; mid 12.5 m. */
  fixture f;
  empty_vehicle(&f);
  add_unit(&f, "eq1", 1000.0, 1.5, 2.0);
  add_unit(&f, "eq2", 2000.0, 10.0, 2.0);
  add_unit(&f, "eq3", 1000.0, 12.0, 2.0);
  add_unit(&f, "eq4", 1000.0, 24.5, 2.0);
  eqtune_constraint_spec s = paper_spec();
  s.total_mass_kg = 7000.0;
  const size_t n = eqtune_constraint_count(&s, 4);
  TEST_COND("4 units, every kind: 4 + 6 + 8 + 1 + 1 constraints", n == 20);
  eqtune_constraint_value c[20];
  eqtune_constraints_eval(&s, &f.v, c);

  const struct {
    const char *name;
    double slack;
  } want[20] = {
      {"eq1 footprint within the body [0, 25] m", 0.5},
      {"eq2 footprint within the body [0, 25] m", 9.0},
      {"eq3 footprint within the body [0, 25] m", 11.0},
      {"eq4 footprint within the body [0, 25] m", -0.5},
      {"gap eq1-eq2 >= 0.5 m", 6.0},
      {"gap eq1-eq3 >= 0.5 m", 8.0},
      {"gap eq1-eq4 >= 0.5 m", 20.5},
      {"gap eq2-eq3 >= 0.5 m", -0.5},
      {"gap eq2-eq4 >= 0.5 m", 12.0},
      {"gap eq3-eq4 >= 0.5 m", 10.0},
      {"eq1 outside keep-out [1.9, 5.1] m", -0.6},
      {"eq1 outside keep-out [19.9, 23.1] m", 17.4},
      {"eq2 outside keep-out [1.9, 5.1] m", 3.9},
      {"eq2 outside keep-out [19.9, 23.1] m", 8.9},
      {"eq3 outside keep-out [1.9, 5.1] m", 5.9},
      {"eq3 outside keep-out [19.9, 23.1] m", 6.9},
      {"eq4 outside keep-out [1.9, 5.1] m", 18.4},
      {"eq4 outside keep-out [19.9, 23.1] m", 0.4},
      {"centre of mass within 0.3 m of bogie midpoint 12.5 m", -0.6},
      {"total equipment mass = 7000 kg", -2000.0},
  };
  for (size_t k = 0; k < 20; k++) {
    char d[200];
    snprintf(d, sizeof d, "constraint %zu is \"%s\"", k, want[k].name);
    TEST_COND(d, strcmp(c[k].name, want[k].name) == 0);
    if (strcmp(c[k].name, want[k].name) != 0) printf("  got \"%s\"\n", c[k].name);
    CHECK_CLOSE(c[k].slack, want[k].slack, 0.0, 1e-12, "slack of %s", want[k].name);
    const int is_mass = k == 19;
    TEST_COND("unit m for lengths, kg for the mass", strcmp(c[k].unit, is_mass ? "kg" : "m") == 0);
    TEST_COND("only the total mass is an equality", c[k].equality == is_mass);
    if (!is_mass) TEST_COND("length inequalities hold to 1e-9 * max(1, L) m (L = 25 m)", c[k].tolerance == 1e-9 * 25.0);
  }
  CHECK_CLOSE(c[19].tolerance, 7e-3, 1e-8, 0.0, "total mass tolerance 1e-6 * 7000 kg");
  TEST_COND("this layout is not satisfied", !eqtune_constraints_satisfied(20, c));
}

static void test_exact_zeros(void) {
  /* Dyadic numbers: these slacks are exactly 0 or exactly negative. */
  fixture f;
  empty_vehicle(&f);
  add_unit(&f, "a", 1000.0, 1.0, 2.0);   /* [0, 2]: touches the left end and zone [2, 5] */
  add_unit(&f, "b", 1000.0, 10.0, 2.0);  /* [9, 11] */
  add_unit(&f, "c", 1000.0, 12.0, 2.0);  /* [11, 13]: touches b */
  add_unit(&f, "d", 1000.0, 24.0, 2.0);  /* [23, 25]: touches the right end and zone [20, 23] */
  static const double zones[2][2] = {{2.0, 5.0}, {20.0, 23.0}};
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.min_gap_m = 0.0;
  s.keep_out_count = 2;
  s.keep_out_m = zones;
  const size_t n = eqtune_constraint_count(&s, 4);
  eqtune_constraint_value c[32];
  eqtune_constraints_eval(&s, &f.v, c);
  const eqtune_constraint_value *x;
  x = find(c, n, "a footprint within the body [0, 25] m");
  TEST_COND("footprint touching the left end: slack exactly 0", x && x->slack == 0.0);
  x = find(c, n, "d footprint within the body [0, 25] m");
  TEST_COND("footprint touching the right end: slack exactly 0", x && x->slack == 0.0);
  x = find(c, n, "gap b-c >= 0 m");
  TEST_COND("touching footprints, min gap 0: slack exactly 0", x && x->slack == 0.0);
  x = find(c, n, "a outside keep-out [2, 5] m");
  TEST_COND("footprint touching a zone from the left: slack exactly 0", x && x->slack == 0.0);
  x = find(c, n, "d outside keep-out [20, 23] m");
  TEST_COND("footprint touching a zone from the right: slack exactly 0", x && x->slack == 0.0);
  TEST_COND("all touching, nothing overlapping: satisfied", eqtune_constraints_satisfied(n, c));

  f.eq[2].position_m = 11.5; /* c [10.5, 12.5] overlaps b [9, 11] by 0.5 m */
  eqtune_constraints_eval(&s, &f.v, c);
  x = find(c, n, "gap b-c >= 0 m");
  TEST_COND("overlapping footprints by 0.5 m: slack -0.5", x && x->slack == -0.5);
  f.eq[2].position_m = 10.0; /* c on top of b: the gap is the same whichever is left */
  eqtune_constraints_eval(&s, &f.v, c);
  x = find(c, n, "gap b-c >= 0 m");
  TEST_COND("coincident footprints: slack -(2 + 2)/2", x && x->slack == -2.0);
  f.eq[2].position_m = 8.5; /* c left of b, overlapping by 0.5 m */
  eqtune_constraints_eval(&s, &f.v, c);
  x = find(c, n, "gap b-c >= 0 m");
  TEST_COND("overlap from the other side: slack -0.5", x && x->slack == -0.5);
  f.eq[0].position_m = 3.0; /* a [2, 4] inside zone [2, 5] */
  eqtune_constraints_eval(&s, &f.v, c);
  x = find(c, n, "a outside keep-out [2, 5] m");
  TEST_COND("footprint inside a zone: slack -(least move out) = -2", x && x->slack == -2.0);
  f.eq[0].position_m = 0.5; /* a [-0.5, 1.5] */
  eqtune_constraints_eval(&s, &f.v, c);
  x = find(c, n, "a footprint within the body [0, 25] m");
  TEST_COND("footprint 0.5 m past the left end: slack -0.5", x && x->slack == -0.5);

  /* A zone written high-to-low is the same zone. */
  static const double reversed[1][2] = {{5.0, 2.0}};
  eqtune_constraint_spec r = eqtune_constraint_spec_default();
  r.keep_out_count = 1;
  r.keep_out_m = reversed;
  f.eq[0].position_m = 3.0;
  eqtune_constraints_eval(&r, &f.v, c);
  x = find(c, eqtune_constraint_count(&r, 4), "a outside keep-out [5, 2] m");
  TEST_COND("a zone [5, 2] acts as [2, 5]", x && x->slack == -2.0);
}

static void test_balance_and_mass(void) {
  fixture f;
  paper(&f);
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.footprints_on_body = 0;
  s.balance_tolerance_m = 0.3;
  s.total_mass_kg = 7000.0;
  eqtune_constraint_value c[2];
  TEST_COND("balance + total mass: 2 constraints", eqtune_constraint_count(&s, 3) == 2);
  eqtune_constraints_eval(&s, &f.v, c);
  /* (1000·15 + 5000·12.5 + 1000·10)/7000 = 12.5 = (21.5 + 3.5)/2 */
  CHECK_CLOSE(c[0].slack, 0.3, 0.0, 1e-12, "paper layout is balanced: slack = tolerance");
  TEST_COND("paper masses sum to 7000 kg exactly", c[1].slack == 0.0);
  TEST_COND("paper layout satisfies both", eqtune_constraints_satisfied(2, c));

  f.eq[1].position_m = 13.0; /* x_cm = 90000/7000 */
  eqtune_constraints_eval(&s, &f.v, c);
  CHECK_CLOSE(c[0].slack, 0.3 - (90000.0 / 7000.0 - 12.5), 0.0, 1e-12, "cm right of the midpoint");
  f.eq[1].position_m = 12.0; /* x_cm = 85000/7000 */
  eqtune_constraints_eval(&s, &f.v, c);
  CHECK_CLOSE(c[0].slack, 0.3 - (12.5 - 85000.0 / 7000.0), 0.0, 1e-12, "cm left of the midpoint");
  TEST_COND("0.357 m off, tolerance 0.3: violated", !eqtune_constraints_satisfied(1, c));
  {
    fixture g = f;
    g.v.equipment = g.eq;
    g.v.bogies.positions_m[0] = 3.5;
    g.v.bogies.positions_m[1] = 21.5;
    eqtune_constraint_value c2[2];
    eqtune_constraints_eval(&s, &g.v, c2);
    TEST_COND("bogie order does not matter", c2[0].slack == c[0].slack);
  }

  /* Equality tolerance 1e-6 · 7000 = 7e-3 kg. */
  f.eq[1].position_m = 12.5;
  f.eq[0].mass_kg = 1000.006;
  eqtune_constraints_eval(&s, &f.v, c);
  CHECK_CLOSE(c[1].slack, 0.006, 1e-6, 0.0, "total mass residual +0.006 kg");
  TEST_COND("+0.006 kg is within the 0.007 kg tolerance", eqtune_constraints_satisfied(1, &c[1]));
  f.eq[0].mass_kg = 1000.008;
  eqtune_constraints_eval(&s, &f.v, c);
  TEST_COND("+0.008 kg is not", !eqtune_constraints_satisfied(1, &c[1]));
  f.eq[0].mass_kg = 999.992;
  eqtune_constraints_eval(&s, &f.v, c);
  TEST_COND("-0.008 kg is not either (|residual|)", !eqtune_constraints_satisfied(1, &c[1]) &&
                                                        c[1].slack < 0.0);

  /* No equipment: balance trivially satisfied (slack = tol); total mass is -total. */
  fixture none;
  empty_vehicle(&none);
  eqtune_constraints_eval(&s, &none.v, c);
  TEST_COND("no equipment: balance slack = tolerance", c[0].slack == 0.3);
  TEST_COND("no equipment: total mass residual = -7000", c[1].slack == -7000.0);
}

/* ---- evaluation: count, names, finiteness ------------------------------------------------ */

static int all_finite(size_t n, const eqtune_constraint_value *c) {
  for (size_t k = 0; k < n; k++)
    if (!isfinite(c[k].slack) || !isfinite(c[k].tolerance)) return 0;
  return 1;
}

static int names_ok(size_t n, const eqtune_constraint_value *c) {
  for (size_t k = 0; k < n; k++) {
    if (!memchr(c[k].name, '\0', sizeof c[k].name) || !c[k].name[0]) return 0;
    if (!memchr(c[k].unit, '\0', sizeof c[k].unit)) return 0;
    for (size_t i = 0; i < k; i++)
      if (strcmp(c[i].name, c[k].name) == 0) {
        printf("  two constraints named \"%s\"\n", c[k].name);
        return 0;
      }
  }
  return 1;
}

static void test_count_matches(void) {
  static const double zones[3][2] = {{1.9, 5.1}, {19.9, 23.1}, {1.9, 5.1}}; /* one repeated */
  enum { SPARE = 4 };
  int all_ok = 1, finite_ok = 1, distinct_ok = 1, combos = 0;
  for (size_t n = 0; n <= 6; n++) {
    fixture f;
    empty_vehicle(&f);
    for (size_t j = 0; j < n; j++) {
      char name[16];
      snprintf(name, sizeof name, "unit%zu", j + 1);
      add_unit(&f, name, 500.0 * (double)(j + 1), 2.0 + 3.5 * (double)j, 1.0 + 0.25 * (double)j);
    }
    for (int flags = 0; flags < 16; flags++)
      for (int zc = 0; zc <= 4; zc++) {
        eqtune_constraint_spec s = eqtune_constraint_spec_default();
        s.footprints_on_body = flags & 1;
        s.min_gap_m = (flags & 2) ? 0.5 : NAN;
        s.balance_tolerance_m = (flags & 4) ? 0.3 : NAN;
        s.total_mass_kg = (flags & 8) ? 7000.0 : NAN;
        s.keep_out_count = zc < 4 ? (size_t)zc : 3;
        s.keep_out_m = zc < 4 ? zones : NULL; /* zc == 4: a count but no array = no zones */
        const size_t count = eqtune_constraint_count(&s, n);
        const size_t nz = zc < 4 ? (size_t)zc : 0;
        const size_t expect = (s.footprints_on_body ? n : 0) +
                              ((flags & 2) ? n * (n > 0 ? n - 1 : 0) / 2 : 0) + n * nz +
                              ((flags & 4) ? 1 : 0) + ((flags & 8) ? 1 : 0);
        eqtune_constraint_value *c = malloc((count + SPARE) * sizeof *c);
        eqtune_constraint_value *canary = malloc(SPARE * sizeof *canary);
        memset(c, 0xA5, (count + SPARE) * sizeof *c);
        memset(canary, 0xA5, SPARE * sizeof *canary);
        eqtune_constraints_eval(&s, &f.v, c);
        int ok = count == expect && memcmp(c + count, canary, SPARE * sizeof *c) == 0;
        for (size_t k = 0; k < count; k++)
          ok = ok && memchr(c[k].name, '\0', sizeof c[k].name) && c[k].name[0] &&
               (strcmp(c[k].unit, "m") == 0 || strcmp(c[k].unit, "kg") == 0);
        if (!ok) printf("  n=%zu flags=%d zones=%d: count %zu (want %zu)\n", n, flags, zc, count, expect);
        all_ok = all_ok && ok;
        finite_ok = finite_ok && all_finite(count, c);
        distinct_ok = distinct_ok && ok && names_ok(count, c);
        combos++;
        free(c);
        free(canary);
      }
  }
  TEST_COND("count == values written (nothing beyond), 0..6 units x every spec", all_ok);
  TEST_COND("every value finite", finite_ok);
  TEST_COND("names NUL-terminated, non-empty and distinct (a repeated zone included)", distinct_ok);
  TEST_COND("7 x 16 x 5 combinations ran", combos == 7 * 16 * 5);
}

static void test_extremes(void) {
  fixture f;
  empty_vehicle(&f);
  /* Finite but absurd: every slack must still be finite (saturated). */
  add_unit(&f, "huge", DBL_MAX, DBL_MAX, DBL_MAX);
  add_unit(&f, "tiny", DBL_MAX, -DBL_MAX, DBL_MAX);
  static const double zones[1][2] = {{-DBL_MAX, DBL_MAX}};
  eqtune_constraint_spec s = paper_spec();
  s.min_gap_m = DBL_MAX;
  s.keep_out_m = zones;
  s.keep_out_count = 1;
  s.total_mass_kg = DBL_MAX;
  const size_t n = eqtune_constraint_count(&s, 2);
  eqtune_constraint_value c[16];
  eqtune_constraints_eval(&s, &f.v, c);
  TEST_COND("overflowing finite input: every value finite", all_finite(n, c));

  /* A NaN in the vehicle makes its constraints violated, not NaN. */
  paper(&f);
  f.eq[0].position_m = NAN;
  s = paper_spec();
  eqtune_constraints_eval(&s, &f.v, c);
  const size_t m = eqtune_constraint_count(&s, 3);
  TEST_COND("NaN position: values finite", all_finite(m, c));
  TEST_COND("NaN position: not satisfied", !eqtune_constraints_satisfied(m, c));

  /* Long unit names: names still NUL-terminated within the field. */
  empty_vehicle(&f);
  char long_name[EQTUNE_NAME_SIZE];
  memset(long_name, 'x', sizeof long_name - 1);
  long_name[sizeof long_name - 1] = '\0';
  add_unit(&f, long_name, 1000.0, 5.0, 1.0);
  long_name[0] = 'y';
  add_unit(&f, long_name, 1000.0, 15.0, 1.0);
  s = paper_spec();
  s.min_gap_m = 0.123456789012345678;
  eqtune_constraints_eval(&s, &f.v, c);
  TEST_COND("63-byte unit names: names NUL-terminated and distinct",
            names_ok(eqtune_constraint_count(&s, 2), c));
}

static void test_satisfied(void) {
  eqtune_constraint_value c[3];
  memset(c, 0, sizeof c);
  TEST_COND("no constraints: satisfied", eqtune_constraints_satisfied(0, NULL));
  c[0].slack = 0.0;
  c[1].slack = 1.0;
  TEST_COND("slack 0 and 1: satisfied", eqtune_constraints_satisfied(2, c));
  c[1].slack = -1e-300;
  TEST_COND("any negative slack: not satisfied", !eqtune_constraints_satisfied(2, c));
  c[1].slack = NAN;
  TEST_COND("NaN slack: not satisfied", !eqtune_constraints_satisfied(2, c));
  c[1].slack = 1.0;
  c[2].equality = 1;
  c[2].tolerance = 0.01;
  c[2].slack = -0.01;
  TEST_COND("equality at -tol: satisfied", eqtune_constraints_satisfied(3, c));
  c[2].slack = 0.0100001;
  TEST_COND("equality beyond +tol: not satisfied", !eqtune_constraints_satisfied(3, c));
  c[2].slack = 5.0;
  c[2].equality = 0;
  TEST_COND("the same slack as an inequality: satisfied", eqtune_constraints_satisfied(3, c));
  c[2].equality = 1;
  c[2].slack = NAN;
  c[2].tolerance = INFINITY;
  TEST_COND("NaN equality residual: not satisfied", !eqtune_constraints_satisfied(3, c));
}

/* ---- precheck -------------------------------------------------------------------------- */

/* Two 4.9 m units a (at 2.45 m) and b (at 7.55 m) either side of the keep-out zone [4.9, 5.1]
 * of a 10 m body, with the minimum gap min_gap_m: where a gap spans a zone. */
static eqtune_constraint_spec units_either_side_of_zone(fixture *t, double min_gap_m) {
  static const double mid_zone[1][2] = {{4.9, 5.1}};
  empty_vehicle(t);
  t->v.body.length_m = 10.0;
  t->v.bogies.positions_m[0] = 8.0;
  t->v.bogies.positions_m[1] = 2.0;
  add_unit(t, "a", 1000.0, 2.45, 4.9);
  add_unit(t, "b", 1000.0, 7.55, 4.9);
  eqtune_constraint_spec z = eqtune_constraint_spec_default();
  z.min_gap_m = min_gap_m;
  z.keep_out_count = 1;
  z.keep_out_m = mid_zone;
  return z;
}

static void test_precheck_feasible(void) {
  char msg[1024];
  fixture f;
  paper(&f);
  eqtune_constraint_spec s = paper_spec();
  const eqtune_variable_spec vars[] = {var("eq1.position_m", 13.5, 20.5),
                                       var("eq2.position_m", 6.0, 19.0),
                                       var("eq3.position_m", 6.0, 19.0),
                                       var("*.frequency_Hz", 4.0, 14.0)};
  size_t n = precheck(&s, &f, 4, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("paper units, all movable, paper constraints: no conflict", n, 0, msg);
  TEST_COND("no conflict: empty message", msg[0] == '\0');

  s.total_mass_kg = 7000.0;
  n = precheck(&s, &f, 4, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("... with total_mass_kg = 7000 (the fixed masses): no conflict", n, 0, msg);

  /* Gaps over a keep-out zone count once: two 4.9 m units either side of [4.9, 5.1] on a 10 m
   * body with min gap 0.2 fit exactly (footprints [0, 4.9] and [5.1, 10]); counting the gap in
   * the free length as well would call this infeasible. */
  fixture t;
  eqtune_constraint_spec z = units_either_side_of_zone(&t, 0.2);
  const eqtune_variable_spec tv[] = {var("a.position_m", 0.0, 10.0), var("b.position_m", 0.0, 10.0)};
  n = precheck(&z, &t, 2, tv, msg, sizeof msg);
  EXPECT_CONFLICTS("two 4.9 m units either side of a 0.2 m zone, gap 0.2 m: no conflict", n, 0, msg);
  /* ... and that layout really is feasible */
  eqtune_constraint_value c[8];
  const size_t nc = eqtune_constraint_count(&z, 2);
  eqtune_constraints_eval(&z, &t.v, c);
  int fits = nc == 5;
  for (size_t k = 0; k < nc; k++) fits = fits && c[k].slack > -1e-12;
  TEST_COND("the layout that fits satisfies the constraints to rounding", fits);

  /* A unit of length 0 may sit between two touching zones. */
  fixture p;
  empty_vehicle(&p);
  add_unit(&p, "dot", 1000.0, 1.0, 0.0);
  static const double touching[2][2] = {{0.0, 2.0}, {2.0, 25.0}};
  eqtune_constraint_spec tz = eqtune_constraint_spec_default();
  tz.min_gap_m = 0.0;
  tz.keep_out_count = 2;
  tz.keep_out_m = touching;
  const eqtune_variable_spec pv[] = {var("dot.position_m", 0.0, 25.0)};
  n = precheck(&tz, &p, 1, pv, msg, sizeof msg);
  EXPECT_CONFLICTS("zero-length unit, touching zones [0, 2] [2, 25]: it fits at 0, 2 or 25", n, 0, msg);

  /* No design, no spec, no buffer. */
  TEST_COND("NULL spec or design: 0 conflicts", eqtune_constraints_precheck(NULL, NULL, msg, sizeof msg) == 0 &&
                                                   msg[0] == '\0');
}

static void test_precheck_lengths(void) {
  char msg[1024];
  fixture f;
  /* The free length of the body: the zones leave [10, 16.2] = 6.2 m for 2 + 3 + 2 m of footprints
   * and 2 gaps of 0.5 m (8 m). */
  paper(&f);
  static const double zones[2][2] = {{-1.0, 10.0}, {16.2, 30.0}};
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.min_gap_m = 0.5;
  s.keep_out_count = 2;
  s.keep_out_m = zones;
  const eqtune_variable_spec vars[] = {var("eq1.position_m", 0.0, 25.0),
                                       var("eq2.position_m", 0.0, 25.0),
                                       var("eq3.position_m", 0.0, 25.0)};
  size_t n = precheck(&s, &f, 3, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("footprints and gaps longer than the free length: 1 conflict", n, 1, msg);
  expect_in(msg, "the 3 footprints (7 m) and 2 gaps of 0.5 m need 8 m");
  expect_in(msg, "6.2 m outside the keep-out zones");

  /* Without zones, against the body length: a 7.5 m body. */
  fixture g;
  empty_vehicle(&g);
  g.v.body.length_m = 7.5;
  g.v.bogies.positions_m[0] = 6.0;
  g.v.bogies.positions_m[1] = 1.5;
  add_unit(&g, "eq1", 1000.0, 1.0, 2.0);
  add_unit(&g, "eq2", 1000.0, 3.5, 3.0);
  add_unit(&g, "eq3", 1000.0, 6.5, 2.0);
  eqtune_constraint_spec b = eqtune_constraint_spec_default();
  b.min_gap_m = 0.5;
  const eqtune_variable_spec gv[] = {var("eq1.position_m", 0.0, 7.5), var("eq2.position_m", 0.0, 7.5),
                                     var("eq3.position_m", 0.0, 7.5)};
  n = precheck(&b, &g, 3, gv, msg, sizeof msg);
  EXPECT_CONFLICTS("7 m of footprints and 1 m of gaps on a 7.5 m body: 1 conflict", n, 1, msg);
  expect_in(msg, "need 8 m but the body is 7.5 m long");
  b.min_gap_m = 0.25; /* 7.5 m: fits exactly */
  n = precheck(&b, &g, 3, gv, msg, sizeof msg);
  EXPECT_CONFLICTS("... with gaps of 0.25 m it fits exactly: no conflict", n, 0, msg);

  /* A gap that spans a zone saves only what the zone covers: 4.9 + 4.9 + 0.5 − 0.2 > 9.8. */
  fixture t;
  eqtune_constraint_spec z = units_either_side_of_zone(&t, 0.5);
  const eqtune_variable_spec tv[] = {var("a.position_m", 0.0, 10.0), var("b.position_m", 0.0, 10.0)};
  n = precheck(&z, &t, 2, tv, msg, sizeof msg);
  EXPECT_CONFLICTS("gap 0.5 m across a 0.2 m zone between two 4.9 m units on 10 m: 1 conflict", n,
                   1, msg);
  expect_in(msg, "the 2 footprints (9.8 m) and 1 gap of 0.5 m need 10.3 m");
  expect_in(msg, "at most 0.2 m can lie over keep-out zones");
  expect_in(msg, "9.8 m outside the keep-out zones");

  /* A unit longer than every stretch between zones (5, 4 and 6 m). */
  paper(&f);
  f.v.equipment_count = 1;
  f.eq[0].length_m = 6.5;
  static const double zones3[2][2] = {{5.0, 10.0}, {14.0, 19.0}};
  eqtune_constraint_spec l = eqtune_constraint_spec_default();
  l.min_gap_m = 0.5;
  l.keep_out_count = 2;
  l.keep_out_m = zones3;
  const eqtune_variable_spec lv[] = {var("eq1.position_m", 0.0, 25.0)};
  n = precheck(&l, &f, 1, lv, msg, sizeof msg);
  EXPECT_CONFLICTS("a 6.5 m unit, stretches of at most 6 m: 1 conflict", n, 1, msg);
  expect_in(msg, "the footprint of eq1 (6.5 m) is longer than the longest stretch of the body "
                 "outside the keep-out zones (6 m)");
  /* Stretches too short for any unit do not count as room (1.9 m ends, 2 m units). */
  paper(&f);
  eqtune_constraint_spec ps = paper_spec();
  static const double wide[2][2] = {{1.9, 9.0}, {16.0, 23.1}}; /* middle 7 m, ends 1.9 m */
  ps.keep_out_m = wide;
  const eqtune_variable_spec pv[] = {var("eq1.position_m", 0.0, 25.0), var("eq2.position_m", 0.0, 25.0),
                                     var("eq3.position_m", 0.0, 25.0)};
  n = precheck(&ps, &f, 3, pv, msg, sizeof msg);
  EXPECT_CONFLICTS("7 m of units + 1 m of gaps, one usable 7 m stretch: 1 conflict", n, 1, msg);
  expect_in(msg, "need 8 m but the body has 7 m outside the keep-out zones in stretches long enough "
                 "for a unit");
}

static void test_precheck_fixed(void) {
  char msg[1024];
  fixture f;
  /* The interface spec's example problem on paper.cfg: only eq1 moves, and eq2 [11, 14] and
   * eq3 [9, 11] are fixed touching, closer than the 0.5 m gap. */
  paper(&f);
  eqtune_constraint_spec s = paper_spec();
  const eqtune_variable_spec vars[] = {var("eq1.position_m", 13.5, 20.5),
                                       var("*.frequency_Hz", 4.0, 14.0)};
  size_t n = precheck(&s, &f, 2, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("interface example on paper.cfg: eq2/eq3 fixed too close", n, 1, msg);
  expect_in(msg, "the fixed units eq2 (at 12.5 m) and eq3 (at 10 m) leave 0 m between their "
                 "footprints, less than min_gap_m = 0.5 m");

  /* A fixed unit in a keep-out zone. */
  static const double zone[1][2] = {{9.5, 10.5}};
  eqtune_constraint_spec k = eqtune_constraint_spec_default();
  k.keep_out_count = 1;
  k.keep_out_m = zone;
  const eqtune_variable_spec kv[] = {var("eq1.position_m", 13.5, 20.5),
                                     var("eq2.position_m", 11.5, 19.0)};
  n = precheck(&k, &f, 2, kv, msg, sizeof msg);
  EXPECT_CONFLICTS("fixed eq3 [9, 11] over zone [9.5, 10.5]: 1 conflict", n, 1, msg);
  expect_in(msg, "eq3 is fixed at 10 m and its footprint [9, 11] m overlaps the keep-out zone "
                 "[9.5, 10.5] m");
  /* touching the zone is allowed */
  static const double touch[1][2] = {{11.0, 11.0 + 1e-3}};
  k.keep_out_m = touch;
  n = precheck(&k, &f, 2, kv, msg, sizeof msg);
  EXPECT_CONFLICTS("fixed eq3 [9, 11] touching zone [11, 11.001]: no conflict", n, 0, msg);

  /* A fixed unit past an end of the body. */
  paper(&f);
  f.eq[0].position_m = 24.5; /* [23.5, 25.5] */
  f.eq[2].position_m = 0.5;  /* [-0.5, 1.5] */
  eqtune_constraint_spec e = eqtune_constraint_spec_default();
  const eqtune_variable_spec ev[] = {var("eq2.position_m", 6.0, 19.0)};
  n = precheck(&e, &f, 1, ev, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 past the right end, eq3 past the left end: 2 conflicts", n, 2, msg);
  expect_in(msg, "eq1 is fixed at 24.5 m and its footprint [23.5, 25.5] m extends past the right "
                 "end of the body (25 m)");
  expect_in(msg, "; eq3 is fixed at 0.5 m and its footprint [-0.5, 1.5] m extends past the left "
                 "end of the body (0 m)");
  e.footprints_on_body = 0;
  n = precheck(&e, &f, 1, ev, msg, sizeof msg);
  EXPECT_CONFLICTS("... not a conflict when footprints may leave the body", n, 0, msg);
}

static void test_precheck_movable(void) {
  char msg[1024];
  fixture f;
  paper(&f);
  eqtune_constraint_spec s = paper_spec();
  /* Tied: one variable places eq1 and eq3, so they coincide. */
  const eqtune_variable_spec tied[] = {var("eq1,eq3.position_m", 6.0, 20.0),
                                       var("eq2.position_m", 6.0, 19.0)};
  size_t n = precheck(&s, &f, 2, tied, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1,eq3.position_m: 1 conflict", n, 1, msg);
  expect_in(msg, "eq1 and eq3 are both placed by \"eq1,eq3.position_m\", so always at one "
                 "position, but their footprints and min_gap_m need 2.5 m between their centres");

  /* Bounds that keep two units too close: eq1 in [14, 15], eq2 in [12.5, 13] are at most 2.5 m
   * apart; 1 + 1.5 + 0.5 = 3 m needed. eq2 against fixed eq3 (10 m) is exactly 3 m: fine. */
  const eqtune_variable_spec close[] = {var("eq1.position_m", 14.0, 15.0),
                                        var("eq2.position_m", 12.5, 13.0)};
  n = precheck(&s, &f, 2, close, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 [14, 15] and eq2 [12.5, 13]: 1 conflict", n, 1, msg);
  expect_in(msg, "eq1 and eq2 can be at most 2.5 m apart within their position bounds, but their "
                 "footprints and min_gap_m need 3 m between their centres");

  /* A movable unit whose bounds lie where a zone blocks it: eq1 (2 m) in [2, 4] vs [1.9, 5.1]. */
  const eqtune_variable_spec blocked[] = {var("eq1.position_m", 2.0, 4.0),
                                          var("eq2.position_m", 6.0, 19.0),
                                          var("eq3.position_m", 6.0, 19.0)};
  n = precheck(&s, &f, 3, blocked, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 in [2, 4] always in zone [1.9, 5.1]: 1 conflict", n, 1, msg);
  expect_in(msg, "eq1 cannot be placed: no position in its bounds [2, 4] m puts its 2 m footprint "
                 "on the body clear of the keep-out zones");
  /* ... but [2, 6.1] reaches 6.1, where the footprint [5.1, 7.1] just touches the zone */
  const eqtune_variable_spec edge[] = {var("eq1.position_m", 2.0, 6.1),
                                       var("eq2.position_m", 6.0, 19.0),
                                       var("eq3.position_m", 6.0, 19.0)};
  n = precheck(&s, &f, 3, edge, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 in [2, 6.1] reaches the zone's edge: no conflict", n, 0, msg);
  /* and a body end: eq1 (2 m) in [24.2, 25] never fits on the body */
  const eqtune_variable_spec end[] = {var("eq1.position_m", 24.2, 25.0),
                                      var("eq2.position_m", 6.0, 19.0),
                                      var("eq3.position_m", 6.0, 19.0)};
  eqtune_constraint_spec e = eqtune_constraint_spec_default();
  n = precheck(&e, &f, 3, end, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 in [24.2, 25], length 2 m, body 25 m: 1 conflict", n, 1, msg);
  expect_in(msg, "no position in its bounds [24.2, 25] m puts its 2 m footprint on the body");
}

static void test_precheck_mass(void) {
  char msg[1024];
  fixture f;
  paper(&f);
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.total_mass_kg = 9000.0;
  const eqtune_variable_spec vars[] = {var("eq1,eq3.mass_kg", 500.0, 1500.0)};
  size_t n = precheck(&s, &f, 1, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("total 9000 kg, reach 5000 + 2 x [500, 1500]: 1 conflict", n, 1, msg);
  expect_in(msg, "total_mass_kg = 9000 kg is outside [6000, 8000] kg, the range the mass "
                 "variables reach");
  s.total_mass_kg = 8000.0;
  n = precheck(&s, &f, 1, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("total 8000 kg at the top of the range: no conflict", n, 0, msg);
  s.total_mass_kg = 8000.01; /* tolerance 8e-3 kg */
  n = precheck(&s, &f, 1, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("total 8000.01 kg, beyond the tolerance: 1 conflict", n, 1, msg);
  s.total_mass_kg = 5900.0;
  n = precheck(&s, &f, 1, vars, msg, sizeof msg);
  EXPECT_CONFLICTS("total 5900 kg below the range: 1 conflict", n, 1, msg);

  s.total_mass_kg = 7500.0;
  const eqtune_variable_spec pos[] = {var("eq1.position_m", 13.5, 20.5)};
  n = precheck(&s, &f, 1, pos, msg, sizeof msg);
  EXPECT_CONFLICTS("no mass variable, 7000 kg fixed, total 7500: 1 conflict", n, 1, msg);
  expect_in(msg, "the equipment mass is fixed at 7000 kg (no mass variable), not total_mass_kg = "
                 "7500 kg");
}

/* The centre of mass at every vertex of the (position, mass) box, by brute force. */
static void brute_cm_range(const fixture *f, const double lo_p[], const double hi_p[],
                           const double lo_m[], const double hi_m[], double *lo, double *hi) {
  const size_t n = f->v.equipment_count;
  *lo = INFINITY;
  *hi = -INFINITY;
  for (unsigned mask = 0; mask < (1u << (2 * n)); mask++) {
    double num = 0.0, den = 0.0;
    for (size_t j = 0; j < n; j++) {
      const double p = (mask >> j) & 1 ? hi_p[j] : lo_p[j];
      const double m = (mask >> (n + j)) & 1 ? hi_m[j] : lo_m[j];
      num += m * p;
      den += m;
    }
    *lo = fmin(*lo, num / den);
    *hi = fmax(*hi, num / den);
  }
}

static void test_precheck_balance(void) {
  char msg[1024];
  fixture f;
  paper(&f);
  f.eq[1].position_m = 12.0; /* x_cm = 85000/7000 = 12.142857 m, 0.357 m from 12.5 */
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.balance_tolerance_m = 0.3;
  const eqtune_variable_spec freq[] = {var("*.frequency_Hz", 4.0, 14.0)};
  size_t n = precheck(&s, &f, 1, freq, msg, sizeof msg);
  EXPECT_CONFLICTS("nothing moves the centre of mass, 0.357 m off: 1 conflict", n, 1, msg);
  expect_in(msg, "the equipment centre of mass is fixed at 12.1428571429 m, 0.357142857143 m");
  expect_in(msg, "from the bogie midpoint 12.5 m, more than balance_tolerance_m = 0.3 m");
  s.balance_tolerance_m = 0.4;
  n = precheck(&s, &f, 1, freq, msg, sizeof msg);
  EXPECT_CONFLICTS("... within a 0.4 m tolerance: no conflict", n, 0, msg);

  /* Positions vary: eq1 in [13.5, 14], eq2 at 11, eq3 at 10: x_cm in [78500, 79000]/7000. */
  s.balance_tolerance_m = 0.3;
  f.eq[1].position_m = 11.0;
  const eqtune_variable_spec pos[] = {var("eq1.position_m", 13.5, 14.0)};
  n = precheck(&s, &f, 1, pos, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 in [13.5, 14]: x_cm in [11.21, 11.29], misses [12.2, 12.8]", n, 1, msg);
  expect_in(msg, "within the variable bounds the equipment centre of mass stays in "
                 "[11.2142857143, 11.2857142857] m, which misses the bogie midpoint 12.5 m");

  /* Masses vary too: compare the reported range with the brute-force vertex range. */
  const eqtune_variable_spec mix[] = {var("eq1.position_m", 13.5, 14.0),
                                      var("eq1.mass_kg", 500.0, 1500.0),
                                      var("eq3.mass_kg", 800.0, 3000.0),
                                      var("eq3.position_m", 2.0, 6.0)};
  n = precheck(&s, &f, 4, mix, msg, sizeof msg);
  const double lo_p[3] = {13.5, 11.0, 2.0}, hi_p[3] = {14.0, 11.0, 6.0};
  const double lo_m[3] = {500.0, 5000.0, 800.0}, hi_m[3] = {1500.0, 5000.0, 3000.0};
  double blo, bhi;
  brute_cm_range(&f, lo_p, hi_p, lo_m, hi_m, &blo, &bhi);
  EXPECT_CONFLICTS("positions and masses vary, range below the midpoint: 1 conflict", n, 1, msg);
  const char *at = strstr(msg, "stays in [");
  double rlo = NAN, rhi = NAN;
  TEST_COND("the range is in the message",
            at && sscanf(at, "stays in [%lf, %lf]", &rlo, &rhi) == 2);
  CHECK_CLOSE(rlo, blo, 1e-11, 0.0, "lowest centre of mass = brute force over the vertices");
  CHECK_CLOSE(rhi, bhi, 1e-11, 0.0, "highest centre of mass = brute force over the vertices");
  /* wider eq1 mass: the range reaches the tolerance band */
  const eqtune_variable_spec wide[] = {var("eq1.position_m", 13.5, 20.0),
                                       var("eq1.mass_kg", 500.0, 5000.0)};
  n = precheck(&s, &f, 2, wide, msg, sizeof msg);
  EXPECT_CONFLICTS("eq1 heavier and farther: reaches the midpoint, no conflict", n, 0, msg);

  /* No equipment: nothing to balance. Negative tolerance: never satisfied. */
  fixture none;
  empty_vehicle(&none);
  n = precheck(&s, &none, 0, NULL, msg, sizeof msg);
  EXPECT_CONFLICTS("no equipment: no balance conflict", n, 0, msg);
  s.balance_tolerance_m = -0.1;
  n = precheck(&s, &f, 1, pos, msg, sizeof msg);
  EXPECT_CONFLICTS("negative tolerance: 1 conflict", n, 1, msg);
  expect_in(msg, "balance_tolerance_m = -0.1 m is negative");
}

static void test_precheck_message(void) {
  /* Several conflicts: one sentence each, "; " between; a short buffer is cut but terminated. */
  fixture f;
  paper(&f);
  f.eq[1].position_m = 12.0;
  eqtune_constraint_spec s = paper_spec();
  s.total_mass_kg = 9000.0;
  const eqtune_variable_spec vars[] = {var("*.frequency_Hz", 4.0, 14.0)};
  char msg[2048];
  const size_t n = precheck(&s, &f, 1, vars, msg, sizeof msg);
  /* eq2 [10.5, 13.5] overlaps eq3 [9, 11] (eq1 [14, 16] is exactly 0.5 m from eq2: fine); the
   * fixed 7000 kg is not 9000 kg; the centre of mass is 0.357 m off. */
  EXPECT_CONFLICTS("three conflicts (gap eq2-eq3, total mass, balance)", n, 3, msg);
  size_t separators = 0;
  for (const char *p = msg; (p = strstr(p, "; ")) != NULL; p += 2) separators++;
  TEST_COND("n - 1 separators", separators == n - 1);
  TEST_COND("no trailing separator or newline",
            msg[strlen(msg) - 1] != ' ' && msg[strlen(msg) - 1] != ';' && !strchr(msg, '\n'));

  char small[16];
  memset(small, 'z', sizeof small);
  const size_t m = precheck(&s, &f, 1, vars, small, sizeof small);
  TEST_COND("a 16-byte buffer: same count", m == n);
  TEST_COND("a 16-byte buffer: cut and NUL-terminated", memchr(small, '\0', sizeof small) &&
                                                            strlen(small) == sizeof small - 1 &&
                                                            strncmp(small, msg, 15) == 0);
  TEST_COND("no buffer: same count", precheck(&s, &f, 1, vars, NULL, 0) == n);
  char one[1] = {'z'};
  TEST_COND("a 1-byte buffer: same count, empty string",
            precheck(&s, &f, 1, vars, one, 1) == n && one[0] == '\0');
}

/* No false conflicts: on random small problems, whenever a grid over the variables finds a
 * feasible design, the precheck must report nothing. (The converse need not hold: the precheck
 * is a necessary condition.) */
static double lcg(unsigned long *state) {
  *state = *state * 6364136223846793005UL + 1442695040888963407UL;
  return (double)((*state >> 11) & ((1UL << 53) - 1)) / 9007199254740992.0;
}

static void test_precheck_no_false_conflicts(void) {
  unsigned long rng = 12345;
  enum { GRID = 21 };
  int wrong = 0, feasible_problems = 0, flagged = 0;
  for (int trial = 0; trial < 400; trial++) {
    fixture f;
    empty_vehicle(&f);
    const size_t n = 1 + (size_t)(lcg(&rng) * 3.0);
    for (size_t j = 0; j < n; j++) {
      char name[24];
      snprintf(name, sizeof name, "u%zu", j);
      add_unit(&f, name, 500.0 + 4000.0 * lcg(&rng), 25.0 * lcg(&rng),
               lcg(&rng) < 0.2 ? 0.0 : 6.0 * lcg(&rng));
    }
    double zones[2][2];
    eqtune_constraint_spec s = eqtune_constraint_spec_default();
    s.footprints_on_body = lcg(&rng) < 0.8;
    s.keep_out_count = (size_t)(lcg(&rng) * 3.0);
    for (size_t k = 0; k < s.keep_out_count; k++) {
      zones[k][0] = -2.0 + 27.0 * lcg(&rng);
      zones[k][1] = zones[k][0] + 5.0 * lcg(&rng);
    }
    s.keep_out_m = (const double(*)[2])zones;
    s.min_gap_m = lcg(&rng) < 0.7 ? lcg(&rng) : NAN;
    s.balance_tolerance_m = lcg(&rng) < 0.5 ? 0.2 + 3.0 * lcg(&rng) : NAN;
    eqtune_variable_spec vars[3];
    size_t nv = 0;
    for (size_t j = 0; j < n; j++) {
      const double r = lcg(&rng);
      if (r < 0.25) continue; /* fixed */
      if (r < 0.35 && nv > 0) { /* tied to the previous variable */
        char *target = vars[nv - 1].target, *suffix = strstr(target, ".position_m");
        const size_t room = sizeof vars[nv - 1].target - (size_t)(suffix - target);
        if (snprintf(suffix, room, ",u%zu.position_m", j) >= (int)room) continue; /* cannot happen: short names */
        continue;
      }
      const double a = 25.0 * lcg(&rng), w = (25.0 - a) * lcg(&rng) + 1e-3;
      char t[64];
      snprintf(t, sizeof t, "u%zu.position_m", j);
      vars[nv++] = var(t, a, fmin(25.0, a + w));
    }
    eqtune_design *d = NULL;
    if (eqtune_design_create(&f.v, nv, vars, &d, NULL) != EQTUNE_OK) {
      TEST_COND("random design accepted", 0);
      continue;
    }
    const size_t nc = eqtune_constraint_count(&s, n);
    eqtune_constraint_value c[32];
    eqtune_vehicle v;
    eqtune_equipment eq[8];
    double x[3];
    int any = 0;
    size_t points = 1;
    for (size_t i = 0; i < nv; i++) points *= GRID;
    for (size_t p = 0; p < points && !any; p++) {
      size_t q = p;
      for (size_t i = 0; i < nv; i++, q /= GRID)
        x[i] = vars[i].min + (vars[i].max - vars[i].min) * (double)(q % GRID) / (GRID - 1);
      eqtune_design_apply(d, x, &v, eq);
      eqtune_constraints_eval(&s, &v, c);
      any = eqtune_constraints_satisfied(nc, c);
    }
    char msg[1024];
    const size_t conflicts = eqtune_constraints_precheck(&s, d, msg, sizeof msg);
    feasible_problems += any;
    flagged += conflicts > 0;
    if (any && conflicts > 0) {
      wrong++;
      printf("  trial %d: a feasible design exists, but: %s\n", trial, msg);
    }
    eqtune_design_destroy(d);
  }
  TEST_COND("no conflict reported for a problem with a feasible design (400 random problems)",
            wrong == 0);
  TEST_COND("the random problems include feasible and flagged ones",
            feasible_problems > 20 && flagged > 20);
  printf("random problems: %d with a feasible grid design, %d flagged by the precheck\n",
         feasible_problems, flagged);
}


/* A layout exactly at min_gap_m is feasible for any decimal positions (its slack comes
 * out as -4e-16 and the like in binary), 1e-4 m inside it is not; in the constraint evaluation
 * and in the sweep's feasibility column alike. */
static void test_exactly_at_the_gap_limit(void) {
  eqtune_equipment eq[2];
  eqtune_vehicle v = eqtune_vehicle_default();
  for (int i = 0; i < 2; i++) {
    eq[i] = eqtune_equipment_default();
    snprintf(eq[i].name, sizeof eq[i].name, "u%d", i + 1);
  }
  eq[0].length_m = 3.0;
  eq[1].length_m = 2.0;
  v.equipment = eq;
  v.equipment_count = 2;
  eqtune_constraint_spec s = eqtune_constraint_spec_default();
  s.min_gap_m = 0.5;
  eqtune_constraint_value c[8];
  const size_t n = eqtune_constraint_count(&s, 2);
  int at_limit_ok = 1, inside_refused = 1, rounding_seen = 0;
  for (int k = 0; k <= 1500; k++) {
    const double p = 3.0 + 0.01 * k; /* 3.00, 3.01, ..., 18.00 */
    eq[0].position_m = p;
    eq[1].position_m = p + 3.0; /* 1.5 + 0.5 + 1.0: exactly at the limit in decimal */
    eqtune_constraints_eval(&s, &v, c);
    rounding_seen |= c[2].slack < 0.0;
    at_limit_ok &= eqtune_constraints_satisfied(n, c);
    eq[1].position_m = p + 3.0 - 1e-4;
    eqtune_constraints_eval(&s, &v, c);
    inside_refused &= !eqtune_constraints_satisfied(n, c);
  }
  TEST_COND("binary rounding makes some slacks at the limit negative (the case matters)", rounding_seen);
  TEST_COND("layouts exactly at min_gap_m are feasible, for 1501 decimal positions", at_limit_ok);
  TEST_COND("1e-4 m inside min_gap_m is infeasible, for every position", inside_refused);
  /* the case that showed it: units at 13.15 m and 16.15 m */
  eq[0].position_m = 13.15;
  eq[1].position_m = 16.15;
  eqtune_constraints_eval(&s, &v, c);
  TEST_COND("13.15 m and 16.15 m with 3 m + 2 m footprints and a 0.5 m gap are feasible",
            eqtune_constraints_satisfied(n, c));
  /* the sweep's feasible column: positions of u2 exactly at the limit of u1 at 13.15 m */
  eq[0].position_m = 13.15;
  eq[1].position_m = 20.0;
  eqtune_sweep_axis axis;
  TEST_COND("axis", eqtune_sweep_axis_parse("u2.position_m=16.15,16.1499", &axis, NULL) == EQTUNE_OK);
  eqtune_analysis an = eqtune_analysis_default();
  an.band_Hz[0] = 5.0;
  an.band_Hz[1] = 6.0;
  an.step_Hz = 0.5;
  an.response_step_m = 5.0;
  eqtune_sweep_spec spec = eqtune_sweep_spec_default();
  spec.vehicle = &v;
  spec.analysis = &an;
  spec.constraints = &s;
  spec.axis_count = 1;
  spec.axes = &axis;
  eqtune_sweep *sw = NULL;
  eqtune_sweep_row rows[2];
  TEST_COND("sweep", eqtune_sweep_create(&spec, &sw, NULL) == EQTUNE_OK &&
                         eqtune_sweep_eval(sw, 0, 2, 1, rows, NULL, NULL) == EQTUNE_OK);
  TEST_COND("sweep: at the limit feasible, 1e-4 m inside infeasible", sw && rows[0].feasible && !rows[1].feasible);
  eqtune_sweep_destroy(sw);
  eqtune_sweep_axis_free(&axis);
}

int main(void) {
  test_exactly_at_the_gap_limit();
  test_default_spec();
  test_small_vehicle();
  test_exact_zeros();
  test_balance_and_mass();
  test_count_matches();
  test_extremes();
  test_satisfied();
  test_precheck_feasible();
  test_precheck_lengths();
  test_precheck_fixed();
  test_precheck_movable();
  test_precheck_mass();
  test_precheck_balance();
  test_precheck_message();
  test_precheck_no_false_conflicts();
  return test_report();
}
