/* Sweeps (include/eqtune/sweep.h): axis parsing (ranges with float steps, lists, refusals with
 * messages), the grid order, rows against a direct eqtune_objective_evaluate of the same
 * vehicle, feasibility and --at maxima against direct evaluations, and the same bytes from 1,
 * 2 and 3 threads and from any split into blocks. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/objective.h"
#include "eqtune/solver.h"
#include "eqtune/sweep.h"
#include "test_util.h"
#include "test_vehicles.h"

/* A small analysis keeps a row at about a millisecond. */
static eqtune_analysis small_analysis(void) {
  eqtune_analysis an = eqtune_analysis_default();
  an.step_Hz = 0.05;
  an.response_step_m = 0.5;
  return an;
}

static int contains(const char *s, const char *needle) { return strstr(s, needle) != NULL; }

/* ---- values ------------------------------------------------------------------------------ */

static void test_ranges(void) {
  double *v = NULL;
  size_t n = 0;
  eqtune_error err;
  TEST_COND("0:1:0.25 parses", eqtune_sweep_values_parse("0:1:0.25", &v, &n, &err) == EQTUNE_OK);
  TEST_COND("0:1:0.25 has 5 values", n == 5 && v[0] == 0 && v[2] == 0.5 && v[4] == 1.0);
  free(v);

  /* a float step: each value is START + k*STEP (not a running sum), the last one is STOP */
  TEST_COND("0:1:0.1 parses", eqtune_sweep_values_parse("0:1:0.1", &v, &n, &err) == EQTUNE_OK);
  TEST_COND("0:1:0.1 has 11 values", n == 11);
  int from_k = 1;
  for (size_t k = 0; k + 1 < n; k++) from_k &= v[k] == 0.0 + (double)k * 0.1;
  TEST_COND("0:1:0.1: values are START + k*STEP", from_k);
  TEST_COND("0:1:0.1 ends at 1", v[n - 1] == 1.0);
  /* a running sum would drift: 0.1 added ten times is 0.9999999999999999 */
  double acc = 0.0;
  for (int k = 0; k < 10; k++) acc += 0.1;
  TEST_COND("(the running sum differs from 10*0.1)", acc != 1.0);
  free(v);

  /* 3*0.1 = 0.30000000000000004 > 0.3, within the 1e-9 step slack: included, as STOP itself */
  TEST_COND("0:0.3:0.1 parses", eqtune_sweep_values_parse("0:0.3:0.1", &v, &n, &err) == EQTUNE_OK);
  TEST_COND("0:0.3:0.1 has 4 values, the last exactly 0.3", n == 4 && v[3] == 0.3 && v[1] == 0.1);
  free(v);
  TEST_COND("13.5:20.5:0.5", eqtune_sweep_values_parse("13.5:20.5:0.5", &v, &n, &err) == EQTUNE_OK &&
                                 n == 15 && v[0] == 13.5 && v[14] == 20.5 && v[7] == 17.0);
  free(v);
  TEST_COND("7:9.05:0.7 stops below STOP", eqtune_sweep_values_parse("7:9.05:0.7", &v, &n, &err) == EQTUNE_OK &&
                                              n == 3 && v[2] == 7.0 + 2 * 0.7);
  free(v);
  TEST_COND("5:5:1 is one value", eqtune_sweep_values_parse("5:5:1", &v, &n, &err) == EQTUNE_OK &&
                                      n == 1 && v[0] == 5);
  free(v);
  TEST_COND("-2:2:2 with blanks", eqtune_sweep_values_parse(" -2 : 2 : 2 ", &v, &n, &err) == EQTUNE_OK &&
                                      n == 3 && v[0] == -2 && v[2] == 2);
  free(v);
  /* 1e-9 of a step beyond the last value is still in; more is not */
  TEST_COND("0:2.0000000001:1 has 3", eqtune_sweep_values_parse("0:2.0000000001:1", &v, &n, &err) == EQTUNE_OK && n == 3);
  free(v);
  TEST_COND("0:1.999999:1 has 2", eqtune_sweep_values_parse("0:1.999999:1", &v, &n, &err) == EQTUNE_OK && n == 2);
  free(v);
  TEST_COND("0:1.9999999999:1 has 3 (within 1e-9 step), last is STOP",
            eqtune_sweep_values_parse("0:1.9999999999:1", &v, &n, &err) == EQTUNE_OK && n == 3 &&
                v[2] == 1.9999999999);
  free(v);

  /* lists */
  TEST_COND("list parses", eqtune_sweep_values_parse("1,2.5,-3", &v, &n, &err) == EQTUNE_OK &&
                               n == 3 && v[0] == 1 && v[1] == 2.5 && v[2] == -3);
  free(v);
  TEST_COND("one value", eqtune_sweep_values_parse("7", &v, &n, &err) == EQTUNE_OK && n == 1 && v[0] == 7);
  free(v);
  TEST_COND("list with blanks", eqtune_sweep_values_parse("6, 8 ,10", &v, &n, &err) == EQTUNE_OK && n == 3 && v[1] == 8);
  free(v);

  /* refused, with a message; the outputs untouched */
  const struct { const char *text, *needle; } bad[] = {
      {"", "expected"},        {"1:2", "START:STOP:STEP"},   {"1:2:3:4", "START:STOP:STEP"},
      {"a:2:1", "START"},      {"1:b:1", "STOP"},            {"1:2:", "STEP"},
      {"2:1:1", "START 2 > STOP 1"}, {"0:1:0", "STEP > 0"},   {"0:1:-1", "STEP > 0"},
      {"nan:1:1", "START"},    {"0:inf:1", "STOP"},          {"0:1:nan", "STEP"},
      {"1,,2", "item 2"},      {"1,x", "item 2"},            {"1e999", "item 1"},
      {",1", "item 1"},        {"1,", "item 2"},             {"0:1e7:1", "at most 10000000"},
      {"0:1:1e-8", "at most 10000000"}, {"0:1e300:1e-300", "at most"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    double *keep = (double *)&bad[i];
    size_t count = 12345;
    v = keep;
    eqtune_error_clear(&err);
    const eqtune_status st = eqtune_sweep_values_parse(bad[i].text, &v, &count, &err);
    TEST_COND(bad[i].text, st == EQTUNE_EINVAL && v == keep && count == 12345 && err.code == EQTUNE_EINVAL);
    if (!contains(err.msg, bad[i].needle))
      printf("FAIL values \"%s\": message \"%s\" lacks \"%s\"\n", bad[i].text, err.msg, bad[i].needle);
    TEST_COND("the message names the problem", contains(err.msg, bad[i].needle));
  }
  /* the largest axis is accepted (1e7 values) */
  TEST_COND("1e7 values accepted", eqtune_sweep_values_parse("1:1e7:1", &v, &n, &err) == EQTUNE_OK &&
                                       n == 10000000 && v[n - 1] == 1e7);
  free(v);
}

static void test_axis_parse(void) {
  eqtune_sweep_axis ax;
  eqtune_error err;
  TEST_COND("axis parses", eqtune_sweep_axis_parse("eq1,eq3.mass_kg=800:1200:200", &ax, &err) == EQTUNE_OK);
  TEST_COND("axis target and values", strcmp(ax.target, "eq1,eq3.mass_kg") == 0 && ax.count == 3 &&
                                          ax.values[2] == 1200);
  eqtune_sweep_axis_free(&ax);
  TEST_COND("axis freed and zeroed", ax.values == NULL && ax.count == 0);
  eqtune_sweep_axis_free(NULL);
  memset(&ax, 0x5a, sizeof ax);
  const unsigned char before = ((unsigned char *)&ax)[0];
  TEST_COND("no '=' refused", eqtune_sweep_axis_parse("eq1.position_m", &ax, &err) == EQTUNE_EINVAL &&
                                  contains(err.msg, "TARGET=START:STOP:STEP"));
  TEST_COND("no target refused", eqtune_sweep_axis_parse("=1,2", &ax, &err) == EQTUNE_EINVAL &&
                                     contains(err.msg, "no target"));
  TEST_COND("bad values refused", eqtune_sweep_axis_parse("eq1.position_m=5:1:1", &ax, &err) == EQTUNE_EINVAL &&
                                      contains(err.msg, "START 5 > STOP 1"));
  char longt[400];
  memset(longt, 'a', 300);
  strcpy(longt + 300, ".mass_kg=1");
  TEST_COND("long target refused", eqtune_sweep_axis_parse(longt, &ax, &err) == EQTUNE_EINVAL &&
                                       contains(err.msg, "longer than"));
  TEST_COND("failed parses leave the axis untouched", ((unsigned char *)&ax)[0] == before);
}

/* ---- the sweep --------------------------------------------------------------------------- */

static eqtune_sweep_axis axis(const char *text) {
  eqtune_sweep_axis ax;
  memset(&ax, 0, sizeof ax);
  if (eqtune_sweep_axis_parse(text, &ax, NULL) != EQTUNE_OK) printf("FAIL axis %s\n", text);
  return ax;
}

/* Create a sweep over `n` axes of the paper vehicle (elastic or rigid units). */
static eqtune_status make(const char *const *texts, size_t n, int elastic,
                          const eqtune_constraint_spec *cons, size_t at_count, const double *at,
                          eqtune_sweep **out, eqtune_error *err) {
  eqtune_equipment eq[3];
  const eqtune_vehicle v = paper_vehicle(eq, elastic);
  const eqtune_analysis an = small_analysis();
  eqtune_sweep_axis axes[8];
  for (size_t a = 0; a < n; a++) axes[a] = axis(texts[a]);
  eqtune_sweep_spec spec = eqtune_sweep_spec_default();
  spec.vehicle = &v;
  spec.analysis = &an;
  spec.constraints = cons;
  spec.axis_count = n;
  spec.axes = axes;
  spec.at_count = at_count;
  spec.at_m = at;
  const eqtune_status st = eqtune_sweep_create(&spec, out, err);
  for (size_t a = 0; a < n; a++) eqtune_sweep_axis_free(&axes[a]); /* the sweep copied them */
  return st;
}

static void test_refused(void) {
  struct { const char *axes[7]; size_t n; int elastic; const char *needle; } bad[] = {
      {{"eqX.position_m=1,2"}, 1, 1, "equipment names from eq1, eq2, eq3"},
      {{"eq1.height_m=1,2"}, 1, 1, "a parameter after the '.' that is one of"},
      {{"eq1position_m=1,2"}, 1, 1, "NAME.param, *.param"},
      {{"eq1.frequency_Hz=6,8"}, 1, 0, "rigid"},
      {{"*.frequency_Hz=6,8"}, 1, 0, "at least one elastic unit"},
      {{"eq1.position_m=14,15", "*.position_m=1,2"}, 2, 1, "both set eq1.position_m"},
      {{"eq1,eq3.mass_kg=1,2", "eq3.mass_kg=1,2"}, 2, 1, "both set eq3.mass_kg"},
      {{"eq1.position_m=20:30:1"}, 1, 1, "equipment.eq1.position_m: found 30"},
      {{"eq1.position_m=-1,3"}, 1, 1, "equipment.eq1.position_m: found -1"},
      {{"*.mass_kg=0,1000"}, 1, 1, "mass_kg: found 0"},
      {{"eq2.frequency_Hz=0:10:5"}, 1, 1, "equipment.eq2.frequency_Hz: found 0"},
      {{"eq2.damping_ratio=-0.1,0.1"}, 1, 1, "damping_ratio"},
      {{"eq1.position_m=1:1000:1", "eq2.position_m=1:1000:1", "eq3.position_m=1:1000:1",
        "eq1.mass_kg=1:1000:1"},
       4, 1, "more than 1000000000 points (1000 x 1000 x 1000 x 1000)"},
      {{"eq1.position_m=1", "eq2.position_m=1", "eq3.position_m=1", "eq1.mass_kg=1", "eq2.mass_kg=1",
        "eq3.mass_kg=1"},
       6, 1, "expected 1 to 5"},
      {{""}, 0, 1, "expected 1 to 5"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    eqtune_sweep *sw = (eqtune_sweep *)&bad[i];
    eqtune_error err;
    eqtune_error_clear(&err);
    const eqtune_status st = make(bad[i].axes, bad[i].n, bad[i].elastic, NULL, 0, NULL, &sw, &err);
    TEST_COND("refused with EINVAL, *out untouched", st == EQTUNE_EINVAL && sw == (eqtune_sweep *)&bad[i]);
    if (!contains(err.msg, bad[i].needle))
      printf("FAIL sweep %zu: message \"%s\" lacks \"%s\"\n", i, err.msg, bad[i].needle);
    TEST_COND("the message names the problem", contains(err.msg, bad[i].needle));
  }
  /* --at off the body */
  const char *ok[] = {"eq1.position_m=14,15"};
  const double at[] = {3.0, 26.0};
  eqtune_sweep *sw = NULL;
  eqtune_error err;
  TEST_COND("--at off the body refused", make(ok, 1, 1, NULL, 2, at, &sw, &err) == EQTUNE_EINVAL &&
                                             sw == NULL && contains(err.msg, "26"));
  /* an invalid base vehicle */
  eqtune_equipment eq[3];
  eqtune_vehicle v = paper_vehicle(eq, 1);
  eq[1].mass_kg = -1;
  const eqtune_analysis an = small_analysis();
  eqtune_sweep_axis ax = axis("eq1.position_m=14,15");
  eqtune_sweep_spec spec = eqtune_sweep_spec_default();
  spec.vehicle = &v;
  spec.analysis = &an;
  spec.axis_count = 1;
  spec.axes = &ax;
  TEST_COND("invalid base vehicle refused", eqtune_sweep_create(&spec, &sw, &err) == EQTUNE_EINVAL &&
                                                contains(err.msg, "mass_kg"));
  eqtune_sweep_axis_free(&ax);
  TEST_COND("NULL spec refused", eqtune_sweep_create(NULL, &sw, &err) == EQTUNE_EINVAL);
  eqtune_sweep_destroy(NULL);
}

static void test_grid_order(void) {
  const char *texts[] = {"eq1.position_m=14,15", "eq3.position_m=8,9,10"};
  eqtune_sweep *sw = NULL;
  TEST_COND("2-axis sweep created", make(texts, 2, 1, NULL, 0, NULL, &sw, NULL) == EQTUNE_OK);
  if (!sw) return;
  TEST_COND("6 rows", eqtune_sweep_row_count(sw) == 6 && eqtune_sweep_axis_count(sw) == 2);
  const double want[6][2] = {{14, 8}, {14, 9}, {14, 10}, {15, 8}, {15, 9}, {15, 10}};
  for (size_t i = 0; i < 6; i++) {
    double v[2];
    size_t idx[2];
    eqtune_sweep_row_decode(sw, i, idx, v);
    TEST_COND("the last axis varies fastest", v[0] == want[i][0] && v[1] == want[i][1] &&
                                                  idx[0] == i / 3 && idx[1] == i % 3);
  }
  eqtune_sweep_destroy(sw);

  /* three axes, the general formula: row = ((i0·n1) + i1)·n2 + i2 */
  const char *t3[] = {"eq1.position_m=14,15,16,17", "eq2.frequency_Hz=6:10:2", "eq3.mass_kg=900,1000"};
  TEST_COND("3-axis sweep created", make(t3, 3, 1, NULL, 0, NULL, &sw, NULL) == EQTUNE_OK);
  if (!sw) return;
  int all = eqtune_sweep_row_count(sw) == 24;
  for (size_t a = 0; a < 4; a++)
    for (size_t b = 0; b < 3; b++)
      for (size_t c = 0; c < 2; c++) {
        size_t idx[3];
        double v[3];
        eqtune_sweep_row_decode(sw, (a * 3 + b) * 2 + c, idx, v);
        all &= idx[0] == a && idx[1] == b && idx[2] == c && v[0] == 14.0 + (double)a &&
               v[1] == 6.0 + 2.0 * (double)b && v[2] == (c ? 1000.0 : 900.0);
      }
  TEST_COND("3 axes decode row-major, last fastest", all);
  eqtune_sweep_destroy(sw);
}

/* Rows against direct evaluations of the same vehicles. */
static void test_rows_direct(void) {
  const char *texts[] = {"eq1.position_m=14:18:2", "*.frequency_Hz=6,9"};
  const double at_m[] = {0.0, 12.5, 25.0};
  eqtune_constraint_spec cons = eqtune_constraint_spec_default();
  const double zones[1][2] = {{15.5, 16.5}}; /* eq1 (2 m long) at 16 overlaps it; 14, 18 do not */
  cons.keep_out_count = 1;
  cons.keep_out_m = zones;
  eqtune_sweep *sw = NULL;
  eqtune_error err;
  TEST_COND("sweep created", make(texts, 2, 1, &cons, 3, at_m, &sw, &err) == EQTUNE_OK);
  if (!sw) return;
  TEST_COND("has constraints and --at", eqtune_sweep_has_constraints(sw) && eqtune_sweep_at_count(sw) == 3);
  const size_t n = eqtune_sweep_row_count(sw);
  eqtune_sweep_row rows[6];
  eqtune_sweep_at at[6 * 3];
  TEST_COND("6 rows evaluated", n == 6 && eqtune_sweep_eval(sw, 0, n, 1, rows, at, &err) == EQTUNE_OK);

  const eqtune_analysis an = small_analysis();
  const eqtune_objective_spec obj = {.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX, .weights = {1, 1}};
  const size_t nf = eqtune_band_grid(an.band_Hz, an.step_Hz, NULL);
  double *grid = malloc(nf * sizeof *grid);
  eqtune_band_grid(an.band_Hz, an.step_Hz, grid);
  for (size_t i = 0; i < n; i++) {
    eqtune_equipment eq[3];
    eqtune_vehicle v = paper_vehicle(eq, 1);
    const double pos = 14.0 + 2.0 * (double)(i / 2), f = i % 2 ? 9.0 : 6.0;
    eq[0].position_m = pos;
    for (int k = 0; k < 3; k++) eq[k].frequency_Hz = f;
    eqtune_envelope_summary r;
    memset(&r, 0, sizeof r);
    TEST_COND("direct evaluation", eqtune_objective_evaluate(&v, &an, &obj, NULL, &r, &err) == EQTUNE_OK);
    TEST_COND("row index and values", rows[i].index == i && rows[i].values[0] == pos &&
                                          rows[i].values[1] == f && rows[i].values[2] == 0);
    TEST_COND("row result == eqtune_objective_evaluate, bit for bit",
              memcmp(&rows[i].result, &r, sizeof r) == 0);
    TEST_COND("the row has both peaks", rows[i].result.has_peak1 && rows[i].result.has_peak2);
    eqtune_constraint_value cv[64];
    const size_t nc = eqtune_constraint_count(&cons, 3);
    eqtune_constraints_eval(&cons, &v, cv);
    TEST_COND("feasible == the constraints evaluated directly",
              rows[i].feasible == eqtune_constraints_satisfied(nc, cv));
    TEST_COND("feasible: eq1 at 16 overlaps the zone, 14 and 18 do not",
              rows[i].feasible == (pos != 16.0));
    /* --at: max over the band grid of |H| at each point, directly */
    eqtune_model *m = NULL;
    eqtune_solver *s = NULL;
    eqtune_model_create(&v, &m, NULL);
    eqtune_solver_create(m, 3, at_m, &s, NULL);
    double best[3] = {-1, -1, -1}, best_f[3] = {0, 0, 0}, h[6];
    for (size_t j = 0; j < nf; j++) {
      eqtune_solver_frf(s, grid[j], an.quantity, h, NULL);
      for (int k = 0; k < 3; k++) {
        const double mag = hypot(h[2 * k], h[2 * k + 1]);
        if (mag > best[k]) { best[k] = mag; best_f[k] = grid[j]; }
      }
    }
    for (int k = 0; k < 3; k++)
      TEST_COND("--at max and frequency == direct FRF", at[i * 3 + (size_t)k].max == best[k] &&
                                                          at[i * 3 + (size_t)k].frequency_Hz == best_f[k]);
    /* the envelope bounds the response at each point (the ends are response points) */
    TEST_COND("--at max at an end <= envelope_max", at[i * 3].max <= rows[i].result.envelope_max * (1 + 1e-12));
    eqtune_solver_destroy(s);
    eqtune_model_destroy(m);
  }
  free(grid);

  /* no constraints: every row feasible */
  eqtune_sweep *free_sw = NULL;
  TEST_COND("sweep without constraints", make(texts, 2, 1, NULL, 0, NULL, &free_sw, NULL) == EQTUNE_OK);
  if (free_sw) {
    eqtune_sweep_row r2[6];
    eqtune_sweep_eval(free_sw, 0, 6, 1, r2, NULL, NULL);
    int all = 1;
    for (int i = 0; i < 6; i++) all &= r2[i].feasible == 1;
    TEST_COND("without constraints every row is feasible", all);
    eqtune_sweep_destroy(free_sw);
  }

  /* argument checks */
  TEST_COND("rows past the grid refused", eqtune_sweep_eval(sw, 2, 7, 1, rows, at, &err) == EQTUNE_EINVAL);
  TEST_COND("i0 > i1 refused", eqtune_sweep_eval(sw, 3, 2, 1, rows, at, &err) == EQTUNE_EINVAL);
  TEST_COND("an empty range does nothing", eqtune_sweep_eval(sw, 4, 4, 1, NULL, NULL, &err) == EQTUNE_OK);
  TEST_COND("missing --at buffer refused", eqtune_sweep_eval(sw, 0, 1, 1, rows, NULL, &err) == EQTUNE_EINVAL);
  eqtune_sweep_destroy(sw);
}

/* 1, 2 and 3 threads, and blocks of any size, give the same bytes. */
static void test_threads(void) {
  const char *texts[] = {"eq1.position_m=13.5:20.5:1", "eq3.position_m=6,10", "eq2.frequency_Hz=7,9"};
  const double at_m[] = {12.5};
  eqtune_sweep *sw = NULL;
  TEST_COND("sweep created", make(texts, 3, 1, NULL, 1, at_m, &sw, NULL) == EQTUNE_OK);
  if (!sw) return;
  const size_t n = eqtune_sweep_row_count(sw);
  TEST_COND("32 rows", n == 32);
  eqtune_sweep_row *r[4];
  eqtune_sweep_at *a[4];
  const int threads[4] = {1, 2, 3, 0};
  for (int t = 0; t < 4; t++) {
    r[t] = malloc(n * sizeof *r[t]);
    a[t] = malloc(n * sizeof *a[t]);
    memset(r[t], 0xa5, n * sizeof *r[t]); /* every byte must be written, padding too */
    eqtune_error err;
    const eqtune_status st = eqtune_sweep_eval(sw, 0, n, threads[t], r[t], a[t], &err);
    TEST_COND("evaluated", st == EQTUNE_OK);
  }
  for (int t = 1; t < 4; t++) {
    TEST_COND("rows: threads N == serial, memcmp", memcmp(r[0], r[t], n * sizeof *r[0]) == 0);
    TEST_COND("--at: threads N == serial, memcmp", memcmp(a[0], a[t], n * sizeof *a[0]) == 0);
  }
  /* blocks of 5 on 2 threads, last one short */
  eqtune_sweep_row *rb = malloc(n * sizeof *rb);
  eqtune_sweep_at *ab = malloc(n * sizeof *ab);
  memset(rb, 0x3c, n * sizeof *rb);
  int ok = 1;
  for (size_t i0 = 0; i0 < n; i0 += 5) {
    const size_t i1 = i0 + 5 < n ? i0 + 5 : n;
    ok &= eqtune_sweep_eval(sw, i0, i1, 2, rb + i0, ab + i0, NULL) == EQTUNE_OK;
  }
  TEST_COND("blocks evaluated", ok);
  TEST_COND("blocks of 5 == one call", memcmp(r[0], rb, n * sizeof *rb) == 0 &&
                                           memcmp(a[0], ab, n * sizeof *ab) == 0);
  /* blocks in reverse order (as ranks would finish) */
  memset(rb, 0x77, n * sizeof *rb);
  for (size_t i0 = (n - 1) / 7 * 7;; i0 -= 7) {
    const size_t i1 = i0 + 7 < n ? i0 + 7 : n;
    eqtune_sweep_eval(sw, i0, i1, 3, rb + i0, ab + i0, NULL);
    if (i0 == 0) break;
  }
  TEST_COND("blocks in reverse order == one call", memcmp(r[0], rb, n * sizeof *rb) == 0);
  free(rb);
  free(ab);
  for (int t = 0; t < 4; t++) {
    free(r[t]);
    free(a[t]);
  }
  TEST_COND("threads(1) == 1", eqtune_sweep_threads(1) == 1);
  TEST_COND("threads(0) >= 1", eqtune_sweep_threads(0) >= 1);
  eqtune_sweep_destroy(sw);
}

int main(void) {
  test_ranges();
  test_axis_parse();
  test_refused();
  test_grid_order();
  test_rows_direct();
  test_threads();
  return test_report();
}
