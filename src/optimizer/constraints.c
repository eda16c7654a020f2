/* Layout constraints (docs/constraints.md): footprints on the body, gaps between footprints,
 * keep-out zones, balance over the bogies, total equipment mass; the service limits (static
 * deflection, mount stroke, first bending frequency: interface spec §5); and the check, before
 * a search, for conflicts that no design within the variable bounds can resolve.
 *
 * Every constraint is a slack in its own unit (m, kg, mm, Hz), >= 0 when satisfied. Evaluation
 * fills in the names too, so a report of the violated constraints needs nothing but the values.
 * The layout constraints and the deflection allocate nothing; the bending frequency (a modes
 * computation) and the stroke (a comfort pass, unless the evaluation at hand has it) do, and a
 * failure there is a violated slack (−DBL_MAX), never an unreported error. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/constraints.h"
#include "eqtune/modes.h"
#include "eqtune/robust.h"
#include "optimizer/constraints_internal.h"
#include "util/format.h"


/* Unit names in pair names are cut to this many bytes so that "gap A-B >= g m" fits in
 * EQTUNE_CONSTRAINT_NAME_SIZE. */
#define PAIR_NAME_MAX 45

eqtune_constraint_spec eqtune_constraint_spec_default(void) {
  eqtune_constraint_spec s;
  memset(&s, 0, sizeof s);
  s.min_gap_m = NAN;
  s.balance_tolerance_m = NAN;
  s.total_mass_kg = NAN;
  s.keep_out_count = 0;
  s.keep_out_m = NULL;
  s.footprints_on_body = 1;
  s.max_static_deflection_mm = NAN;
  s.max_mount_stroke_mm = NAN;
  s.min_bending_frequency_Hz = NAN;
  s.stroke_settings.track = NULL;
  s.stroke_settings.comfort = NULL;
  s.fixed_bending_Hz = NAN;
  return s;
}

double eqtune_static_deflection_mm(double frequency_Hz) { return sag_mm(frequency_Hz); }

int eqtune_constraints_have_service_limits(const eqtune_constraint_spec *s) {
  return s && (!isnan(s->max_static_deflection_mm) || !isnan(s->max_mount_stroke_mm) ||
               !isnan(s->min_bending_frequency_Hz));
}



static size_t count_footprints(const eqtune_constraint_spec *s, size_t n) {
  return s->footprints_on_body ? n : 0;
}
static size_t count_gaps(const eqtune_constraint_spec *s, size_t n) {
  return !isnan(s->min_gap_m) && n > 1 ? n * (n - 1) / 2 : 0;
}
static size_t count_keep_out(const eqtune_constraint_spec *s, size_t n) { return n * zone_count(s); }
/* ---- evaluation ------------------------------------------------------------------------ */

/* Slacks reach NLopt, which must never see NaN or Inf: an overflow saturates at ±DBL_MAX and a
 * NaN (only from non-finite input, or Inf − Inf after an overflow) becomes −DBL_MAX, violated. */
static double finite_slack(double s) {
  if (isnan(s)) return -DBL_MAX;
  if (s > DBL_MAX) return DBL_MAX;
  if (s < -DBL_MAX) return -DBL_MAX;
  return s;
}


/* Shortest round-trip text ("0.5", "1.9"); distinct numbers give distinct text, which keeps
 * the constraint names distinct. */
#define REAL_TEXT_SIZE 32
static const char *real_text(char buf[REAL_TEXT_SIZE], double x) {
  eqt_format_number(buf, REAL_TEXT_SIZE, x);
  return buf;
}

#if defined(__GNUC__)
__attribute__((format(printf, 6, 7)))
#endif
static void set_value(eqtune_constraint_value *v, double slack, const char *unit, int equality,
                      double tolerance, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(v->name, sizeof v->name, fmt, ap);
  va_end(ap);
  v->slack = finite_slack(slack);
  v->equality = equality;
  v->tolerance = tolerance;
  snprintf(v->unit, sizeof v->unit, "%s", unit);
}

/* A service limit's value: the limit holds to SERVICE_RTOL of itself. */
static size_t service_value(eqtune_constraint_value *out, double slack, const char *what,
                            double limit, const char *unit) {
  char t1[REAL_TEXT_SIZE];
  set_value(out, slack, unit, 0, SERVICE_RTOL * fabs(limit), "%s %s %s", what,
            real_text(t1, limit), unit);
  return 1;
}


/* 1 if an earlier zone is written the same as zone k: listing an interval twice must still give
 * distinct names, so the repeats get their number. */
static int earlier_duplicate(const eqtune_constraint_spec *s, size_t k) {
  for (size_t i = 0; i < k; i++)
    if (s->keep_out_m[i][0] == s->keep_out_m[k][0] && s->keep_out_m[i][1] == s->keep_out_m[k][1])
      return 1;
  return 0;
}


static size_t eval_footprints(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                              eqtune_constraint_value *out) {
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  const double L = v->body.length_m;
  const int NAME = EQTUNE_NAME_SIZE - 1; /* names need not be NUL-terminated to be printed */
  char t1[REAL_TEXT_SIZE];
  size_t k = 0;
  if (s->footprints_on_body) {
    real_text(t1, L);
    for (size_t j = 0; j < n; j++) {
      const double half = 0.5 * e[j].length_m;
      const double left = e[j].position_m - half, right = e[j].position_m + half;
      set_value(&out[k++], min2(left, L - right), "m", 0, LENGTH_TOLERANCE(v->body.length_m),
                "%.*s footprint within the body [0, %s] m", NAME, e[j].name, t1);
    }
  }
  return k;
}

static size_t eval_gaps(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                        eqtune_constraint_value *out) {
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  char t1[REAL_TEXT_SIZE];
  size_t k = 0;
  const double g = s->min_gap_m;
  real_text(t1, g);
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++) {
      const double gap = fabs(e[i].position_m - e[j].position_m) -
                         0.5 * (e[i].length_m + e[j].length_m);
      set_value(&out[k++], gap - g, "m", 0, LENGTH_TOLERANCE(v->body.length_m),
                "gap %.*s-%.*s >= %s m", PAIR_NAME_MAX, e[i].name, PAIR_NAME_MAX, e[j].name, t1);
    }
  return k;
}

static size_t eval_keep_out(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                            eqtune_constraint_value *out) {
  const size_t n = v->equipment_count, nz = zone_count(s);
  const eqtune_equipment *e = v->equipment;
  const int NAME = EQTUNE_NAME_SIZE - 1; /* names need not be NUL-terminated to be printed */
  char t1[REAL_TEXT_SIZE], t2[REAL_TEXT_SIZE];
  size_t k = 0;
  for (size_t j = 0; j < n; j++) {
    const double half = 0.5 * e[j].length_m;
    const double left = e[j].position_m - half, right = e[j].position_m + half;
    for (size_t z = 0; z < nz; z++) {
      double a, b;
      zone(s, z, &a, &b);
      /* Entirely left of the zone, or entirely right of it; touching is allowed. */
      const double slack = max2(a - right, left - b);
      char number[32] = "";
      if (earlier_duplicate(s, z)) snprintf(number, sizeof number, " (zone %zu)", z + 1);
      set_value(&out[k++], slack, "m", 0, LENGTH_TOLERANCE(v->body.length_m), "%.*s outside keep-out [%s, %s] m%s", NAME,
                e[j].name, real_text(t1, s->keep_out_m[z][0]), real_text(t2, s->keep_out_m[z][1]),
                number);
    }
  }
  return k;
}

static size_t eval_balance(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                           eqtune_constraint_value *out) {
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  char t1[REAL_TEXT_SIZE], t2[REAL_TEXT_SIZE];
  const double tol = s->balance_tolerance_m;
  const double mid = 0.5 * (v->bogies.positions_m[0] + v->bogies.positions_m[1]);
  double m = 0.0, mp = 0.0;
  for (size_t j = 0; j < n; j++) {
    m += e[j].mass_kg;
    mp += e[j].mass_kg * e[j].position_m;
  }
  /* No equipment (or no mass): nothing to balance. */
  const double slack = m == 0.0 ? tol : tol - fabs(mp / m - mid);
  set_value(&out[0], slack, "m", 0, LENGTH_TOLERANCE(v->body.length_m),
            "centre of mass within %s m of bogie midpoint %s m", real_text(t1, tol),
            real_text(t2, mid));
  return 1;
}

static size_t eval_total_mass(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                              eqtune_constraint_value *out) {
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  char t1[REAL_TEXT_SIZE];
  const double total = s->total_mass_kg;
  double m = 0.0, m_abs = 0.0;
  for (size_t j = 0; j < n; j++) {
    m += e[j].mass_kg;
    m_abs += fabs(e[j].mass_kg);
  }
  set_value(&out[0], m - total, "kg", 1, total_mass_tolerance(total, m_abs, n),
            "total equipment mass = %s kg", real_text(t1, total));
  return 1;
}

static size_t eval_deflection(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                              eqtune_constraint_value *out) {
  const double limit = s->max_static_deflection_mm;
  /* the softest mount sags most; no elastic unit: nothing sags (the reader refuses the limit
   * then, docs/constraints.md) */
  double worst = 0.0;
  for (size_t j = 0; j < v->equipment_count; j++)
    if (v->equipment[j].mount == EQTUNE_MOUNT_ELASTIC)
      worst = max2(worst, sag_mm(v->equipment[j].frequency_Hz));
  return service_value(out, limit - worst, "static deflection <=", limit, "mm");
}

static size_t eval_stroke_with(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                               const eqtune_objective_evaluation *ev, eqtune_constraint_value *out) {
  const double limit = s->max_mount_stroke_mm;
  double worst = NAN; /* not computable (no track settings, a failed pass): violated */
  if (ev && ev->has_stroke) {
    worst = ev->stroke.stroke_mm;
  } else if (s->stroke_settings.track && s->stroke_settings.comfort) {
    eqtune_stroke_worst w;
    if (eqtune_objective_stroke(v, &s->stroke_settings, &w, NULL, 0, NULL, NULL) == EQTUNE_OK)
      worst = w.stroke_mm;
  }
  return service_value(out, limit - worst, "mount stroke <=", limit, "mm");
}

/* The first bending frequency with every unit rigid (spec §5), NAN when it cannot be found. */
double eqt_constraints_bending_Hz(const eqtune_vehicle *v) {
  eqtune_model *m = NULL;
  double f = NAN;
  if (eqtune_model_create(v, &m, NULL) == EQTUNE_OK && eqtune_first_bending_Hz(m, &f, NULL) != EQTUNE_OK)
    f = NAN;
  eqtune_model_destroy(m);
  return f;
}

static size_t eval_bending(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                           eqtune_constraint_value *out) {
  const double limit = s->min_bending_frequency_Hz;
  const double f = isnan(s->fixed_bending_Hz) ? eqt_constraints_bending_Hz(v) : s->fixed_bending_Hz;
  return service_value(out, f - limit, "first bending frequency >=", limit, "Hz");
}

/* ---- the kinds of constraint, in one table ------------------------------------------------
 *
 * Each kind says how many scalar constraints it contributes (fixed by the spec and the unit
 * count, so NLopt is told once), evaluates them in that order, and checks before a search for
 * conflicts no design can resolve. The order of the table is the order of the values
 * (optimizer.h, docs/constraints.md); a new kind is one entry (docs/architecture.md). The
 * precheck of the footprints covers the keep-out zones too: where a unit can lie depends on
 * both at once. */
typedef struct {
  const char *name; /* the problem-file key (optimize.constraints.*) or the built-in rule */
  /* how many; NULL: one when the spec's double at limit_offset is set (not NaN) */
  size_t (*count)(const eqtune_constraint_spec *s, size_t unit_count);
  size_t limit_offset;
  size_t (*eval)(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                 eqtune_constraint_value *out);
  void (*precheck)(precheck_ctx *x);
} constraint_kind;

#define ONE_IF_SET(field) NULL, offsetof(eqtune_constraint_spec, field)
static const constraint_kind KINDS[] = {
    {"footprints on the body", count_footprints, 0, eval_footprints, eqt_precheck_placement},
    {"min_gap_m", count_gaps, 0, eval_gaps, eqt_precheck_pairs},
    {"keep_out_m", count_keep_out, 0, eval_keep_out, NULL}, /* checked with the footprints */
    {"balance_tolerance_m", ONE_IF_SET(balance_tolerance_m), eval_balance, eqt_precheck_balance},
    {"total_mass_kg", ONE_IF_SET(total_mass_kg), eval_total_mass, eqt_precheck_total_mass},
    {"max_static_deflection_mm", ONE_IF_SET(max_static_deflection_mm), eval_deflection,
     eqt_precheck_deflection},
    {"max_mount_stroke_mm", ONE_IF_SET(max_mount_stroke_mm), NULL, /* eval_stroke_with */
     eqt_precheck_stroke},
    {"min_bending_frequency_Hz", ONE_IF_SET(min_bending_frequency_Hz), eval_bending,
     eqt_precheck_bending},
};
#undef ONE_IF_SET
enum { KIND_COUNT = sizeof KINDS / sizeof KINDS[0] };

static size_t kind_count(const constraint_kind *kind, const eqtune_constraint_spec *s, size_t n) {
  if (kind->count) return kind->count(s, n);
  double limit;
  memcpy(&limit, (const char *)s + kind->limit_offset, sizeof limit);
  return !isnan(limit);
}

size_t eqtune_constraint_count(const eqtune_constraint_spec *s, size_t n) {
  if (!s) return 0;
  size_t c = 0;
  for (size_t i = 0; i < KIND_COUNT; i++) c += kind_count(&KINDS[i], s, n);
  return c;
}

/* The service limits: the last three kinds of the table, one value each (tests/cli/
 * robust_opt_test.py finds each limit's slack in every case by its name). */
enum { FIRST_SERVICE_KIND = KIND_COUNT - 3 };

/* With s->cases: each service limit's slack in out (from the design's own vehicle v) lowered
 * to the smallest over every case's vehicle with the design's values (spec §5: with cases, a
 * limit must hold in every case). The cases' bending frequencies differ from the design's
 * (a laden body bends lower), so fixed_bending_Hz is not used for them. A case that cannot be
 * built (no memory) leaves every limit violated, −DBL_MAX, as a failed stroke pass does. */
static void service_limits_over_cases(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                                      eqtune_constraint_value *service) {
  const eqtune_robust_objective *ro = s->cases;
  const size_t n = v->equipment_count;
  eqtune_equipment *eq = malloc((n ? n : 1) * sizeof *eq);
  eqtune_constraint_spec in_case = *s;
  in_case.fixed_bending_Hz = NAN;
  for (size_t c = 0; c < ro->spec.case_count; c++) {
    size_t k = 0;
    eqtune_vehicle vc;
    if (eq) eqtune_robust_case_vehicle(ro, v, c, &vc, eq);
    for (size_t i = FIRST_SERVICE_KIND; i < KIND_COUNT; i++) {
      if (kind_count(&KINDS[i], s, n) == 0) continue;
      eqtune_constraint_value one;
      if (!eq) one.slack = -DBL_MAX;
      else if (KINDS[i].eval) KINDS[i].eval(&in_case, &vc, &one);
      else eval_stroke_with(&in_case, &vc, NULL, &one);
      if (!(one.slack >= service[k].slack)) service[k].slack = one.slack; /* NaN: lower too */
      k++;
    }
  }
  free(eq);
}

void eqtune_constraints_eval_with(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                                  const eqtune_objective_evaluation *ev,
                                  eqtune_constraint_value *out) {
  if (!s || !v || !out) return;
  size_t k = 0, first_service = 0;
  for (size_t i = 0; i < KIND_COUNT; i++) {
    if (i == FIRST_SERVICE_KIND) first_service = k;
    if (kind_count(&KINDS[i], s, v->equipment_count) == 0) continue; /* evals need no guard */
    k += KINDS[i].eval ? KINDS[i].eval(s, v, out + k) : eval_stroke_with(s, v, ev, out + k);
  }
  if (s->cases && k > first_service && s->cases->base &&
      s->cases->base->equipment_count == v->equipment_count)
    service_limits_over_cases(s, v, out + first_service);
}

void eqtune_constraints_eval(const eqtune_constraint_spec *s, const eqtune_vehicle *v,
                             eqtune_constraint_value *out) {
  eqtune_constraints_eval_with(s, v, NULL, out);
}

int eqtune_constraints_satisfied(size_t n, const eqtune_constraint_value *values) {
  for (size_t k = 0; k < n; k++) {
    const eqtune_constraint_value *v = &values[k];
    /* Written so that NaN fails either test. */
    if (v->equality ? !(fabs(v->slack) <= v->tolerance) : !(v->slack >= -v->tolerance)) return 0;
  }
  return 1;
}

/* ---- precheck (the kinds' checks: constraints_precheck.c) ---------------------------- */

size_t eqtune_constraints_precheck(const eqtune_constraint_spec *s, const eqtune_design *d,
                                   char *msg, size_t msg_size) {
  conflicts c = {msg, msg_size, 0, 0};
  if (msg && msg_size > 0) msg[0] = '\0';
  if (!s || !d) return 0;
  const double L = eqtune_design_base(d)->body.length_m;
  precheck_ctx x = {s, d, PRECHECK_RTOL * fmax(1.0, fabs(L)), INFINITY, &c};
  for (size_t i = 0; i < KIND_COUNT; i++)
    if (KINDS[i].precheck) KINDS[i].precheck(&x);
  return c.count;
}
