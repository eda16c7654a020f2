/* The check, before a search, for conflicts that no design within the variable bounds can
 * resolve (docs/constraints.md, "Before a search"): one function per kind of constraint, called
 * from the table in constraints.c. Necessary conditions only: a conflict means no design
 * satisfies the constraints; no conflict promises nothing. Also what every design of a search
 * shares (eqtune_constraints_prepare). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/constraints.h"
#include "eqtune/objective.h"
#include "optimizer/constraints_internal.h"

/* Past w more bytes written, or to the end of the buffer when they were cut. */
static void advance(conflicts *c, int w) {
  if (w > 0) c->used += (size_t)w < c->size - c->used ? (size_t)w : c->size - 1 - c->used;
}

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void conflict(conflicts *c, const char *fmt, ...) {
  if (c->msg && c->size > 0 && c->used + 1 < c->size) {
    if (c->count > 0) {
      advance(c, snprintf(c->msg + c->used, c->size - c->used, "; "));
    }
    va_list ap;
    va_start(ap, fmt);
    advance(c, vsnprintf(c->msg + c->used, c->size - c->used, fmt, ap));
    va_end(ap);
  }
  c->count++;
}

/* Numbers in the sentences: 12 significant digits, enough for the input values ("0.5", "6.2")
 * without the noise of computed ones (5.1 - 4.9 = 0.1999999999999993 prints as 0.2). */
#define R "%.12g"

/* Unit names in the sentences: they need not be NUL-terminated to be printed. */
enum { NAME = EQTUNE_NAME_SIZE - 1 };

/* What the variables can do to one parameter of one unit: the hull [lo, hi] of the bounds of
 * every variable that sets it (the unit's base value if none does), how many do, and the last
 * of them. When two variables set the same unit, eqtune_design_apply lets the last one win;
 * the hull is then wider than what can happen, which keeps the precheck a necessary check. */
typedef struct {
  double lo, hi;
  size_t vars, var;
} reach;

static reach unit_reach(const eqtune_design *d, size_t j, eqtune_param p, double base_value) {
  reach r = {base_value, base_value, 0, 0};
  for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
    if (eqtune_design_param(d, i) != p) continue;
    size_t count = 0;
    const size_t *units = eqtune_design_units(d, i, &count);
    for (size_t u = 0; u < count; u++) {
      if (units[u] != j) continue;
      const eqtune_variable_spec *b = eqtune_design_variable(d, i);
      const double lo = fmin(b->min, b->max), hi = fmax(b->min, b->max);
      r.lo = r.vars ? fmin(r.lo, lo) : lo;
      r.hi = r.vars ? fmax(r.hi, hi) : hi;
      r.vars++;
      r.var = i;
      break;
    }
  }
  return r;
}

/* Zone k clipped to the body [0, L]; 0 if it has no effect there (NaN, or wholly beyond an end:
 * a zone that merely touches an end cannot be overlapped by a footprint on the body). */
static int body_zone(const eqtune_constraint_spec *s, size_t k, double L, double *a, double *b) {
  zone(s, k, a, b);
  if (isnan(*a) || isnan(*b) || *b <= 0.0 || *a >= L) return 0;
  *a = fmax(*a, 0.0);
  *b = fmin(*b, L);
  return 1;
}

/* The stretches of the body outside the keep-out zones: the closed intervals between zones
 * (touching zones leave a stretch of length 0 between them: a unit of length 0 fits there). Only
 * stretches at least `min_len` long ("usable": can hold the shortest unit) count. */
typedef struct {
  double free_m;       /* total length of all stretches: L minus the zones */
  double usable_m;     /* total length of the usable ones */
  double longest_m;    /* the longest stretch */
  double barrier_m;    /* between the first and the last usable stretch, what is not usable */
  size_t usable_count; /* how many usable stretches */
  size_t zones_on_body;
} stretches;

static void add_stretch(stretches *st, double from, double to, double min_len, double eps,
                        double *first, double *last) {
  const double len = to - from;
  st->free_m += len;
  if (len > st->longest_m) st->longest_m = len;
  if (len + eps < min_len) return;
  st->usable_m += len;
  st->usable_count++;
  if (st->usable_count == 1) *first = from;
  *last = to;
}

/* Sweep the zones in order of their lower ends (selection by (lower end, index), O(K²) and no
 * allocation; K is a handful). */
static stretches body_stretches(const eqtune_constraint_spec *s, double L, double min_len,
                                double eps) {
  stretches st = {0.0, 0.0, 0.0, 0.0, 0, 0};
  const size_t nz = zone_count(s);
  double cursor = 0.0, first = 0.0, last = 0.0;
  int have_prev = 0;
  double prev_a = 0.0;
  size_t prev_k = 0;
  for (;;) {
    int found = 0;
    double best_a = 0.0, best_b = 0.0;
    size_t best_k = 0;
    for (size_t k = 0; k < nz; k++) {
      double a, b;
      if (!body_zone(s, k, L, &a, &b)) continue;
      if (have_prev && (a < prev_a || (a == prev_a && k <= prev_k))) continue;
      if (!found || a < best_a || (a == best_a && k < best_k)) {
        found = 1;
        best_a = a;
        best_b = b;
        best_k = k;
      }
    }
    if (!found) break;
    st.zones_on_body++;
    if (best_a >= cursor) add_stretch(&st, cursor, best_a, min_len, eps, &first, &last);
    if (best_b > cursor) cursor = best_b;
    have_prev = 1;
    prev_a = best_a;
    prev_k = best_k;
  }
  add_stretch(&st, cursor, L, min_len, eps, &first, &last);
  if (st.usable_count > 0) st.barrier_m = fmax(0.0, (last - first) - st.usable_m);
  return st;
}

/* Is there a position p in [lo, hi] where a footprint of length len lies on the body (if
 * on_body) and overlaps no keep-out zone? Moves p right past each zone that blocks it. */
static int placeable(const eqtune_constraint_spec *s, double L, int on_body, double len, double lo,
                     double hi, double eps) {
  const double half = 0.5 * len;
  double p = lo, p_max = hi;
  if (on_body) {
    p = fmax(p, half);
    p_max = fmin(p_max, L - half);
  }
  const size_t nz = zone_count(s);
  for (int moved = 1; moved && p <= p_max + eps;) {
    moved = 0;
    for (size_t k = 0; k < nz; k++) {
      double a, b;
      zone(s, k, &a, &b);
      if (isnan(a) || isnan(b)) continue;
      if (a - half + eps < p && p < b + half - eps) {
        p = b + half;
        moved = 1;
      }
    }
  }
  return p <= p_max + eps;
}

/* A fixed unit against the body ends and the zones: one sentence per violation. */
static void check_fixed_unit(const eqtune_constraint_spec *s, double L, const eqtune_equipment *e,
                             double eps, conflicts *c) {
  const double half = 0.5 * e->length_m;
  const double left = e->position_m - half, right = e->position_m + half;
  if (s->footprints_on_body && left < -eps)
    conflict(c, "%.*s is fixed at " R " m and its footprint [" R ", " R "] m extends past the "
             "left end of the body (0 m)", NAME, e->name, e->position_m, left, right);
  if (s->footprints_on_body && right > L + eps)
    conflict(c, "%.*s is fixed at " R " m and its footprint [" R ", " R "] m extends past the "
             "right end of the body (" R " m)", NAME, e->name, e->position_m, left, right, L);
  for (size_t k = 0; k < zone_count(s); k++) {
    double a, b;
    zone(s, k, &a, &b);
    if (isnan(a) || isnan(b)) continue;
    if (a - right < -eps && left - b < -eps)
      conflict(c, "%.*s is fixed at " R " m and its footprint [" R ", " R "] m overlaps the "
               "keep-out zone [" R ", " R "] m", NAME, e->name, e->position_m, left, right, a, b);
  }
}

/* The extreme centre of mass of the equipment over the variable bounds (positions and masses
 * independent in their hulls, ties between units ignored: an outer bound). For the minimum,
 * every position at its lower bound; the mass is then at its upper bound for units left of the
 * optimum and at its lower bound right of it (a linear-fractional function is extreme at a
 * vertex, and this one at a threshold vertex), so trying every threshold finds it. */
static double centre_of_mass_extreme(const eqtune_design *d, int want_max) {
  const eqtune_vehicle *v = eqtune_design_base(d);
  const size_t n = v->equipment_count;
  double best = want_max ? -INFINITY : INFINITY;
  for (size_t t = 0; t <= n; t++) {
    /* threshold t == n: no unit heavy; else units at or beyond position of unit t are heavy */
    double tau = 0.0;
    if (t < n) {
      const reach p = unit_reach(d, t, EQTUNE_PARAM_POSITION, v->equipment[t].position_m);
      tau = want_max ? p.hi : p.lo;
    }
    double num = 0.0, den = 0.0;
    for (size_t j = 0; j < n; j++) {
      const reach p = unit_reach(d, j, EQTUNE_PARAM_POSITION, v->equipment[j].position_m);
      const reach m = unit_reach(d, j, EQTUNE_PARAM_MASS, v->equipment[j].mass_kg);
      const double x = want_max ? p.hi : p.lo;
      const int heavy = t < n && (want_max ? x >= tau : x <= tau);
      const double mass = heavy ? m.hi : m.lo;
      num += mass * x;
      den += mass;
    }
    const double cm = num / den;
    if (want_max ? cm > best : cm < best) best = cm;
  }
  return best;
}

static void precheck_lengths(precheck_ctx *x) {
  const eqtune_constraint_spec *s = x->s;
  const eqtune_vehicle *v = eqtune_design_base(x->d);
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  const double L = v->body.length_m;
  const int gap_set = !isnan(s->min_gap_m);
  const double g = s->min_gap_m;
  /* 1. Lengths: each footprint in one stretch of the body free of keep-out zones, and all of
   *    them with their gaps in the free length. Lengths are never variables, so this holds for
   *    every design. */
  if (s->footprints_on_body && n > 0) {
    double min_len = INFINITY, sum_len = 0.0;
    for (size_t j = 0; j < n; j++) {
      min_len = fmin(min_len, fmax(0.0, e[j].length_m));
      sum_len += fmax(0.0, e[j].length_m);
    }
    const stretches st = body_stretches(s, L, min_len, x->eps);
    x->longest = st.longest_m;
    for (size_t j = 0; j < n; j++)
      if (e[j].length_m > st.longest_m + x->eps)
        conflict(x->c, "the footprint of %.*s (" R " m) is longer than the longest stretch of the "
                 "body %s(" R " m)", NAME, e[j].name, e[j].length_m,
                 st.zones_on_body ? "outside the keep-out zones " : "", st.longest_m);
    /* Sorted along the body, consecutive units are >= g apart. A gap between units in one
     * stretch uses g of it; one that spans a zone uses g minus what it spans, and the spanned
     * parts add up to at most `barrier_m`, at most g each, one per crossing
     * (docs/constraints.md). A necessary condition; for g < 0 footprints may overlap and it
     * says nothing. */
    if (gap_set && g >= 0.0 && st.usable_count > 0) {
      const size_t gaps = n - 1, crossings = n - 1 < st.usable_count - 1 ? n - 1 : st.usable_count - 1;
      const double saved = fmin((double)crossings * g, st.barrier_m);
      const double need = sum_len + (double)gaps * g - saved;
      if (need > st.usable_m + x->eps) {
        char room[160];
        if (!st.zones_on_body)
          snprintf(room, sizeof room, "the body is " R " m long", L);
        else if (st.usable_m < st.free_m)
          snprintf(room, sizeof room, "the body has " R " m outside the keep-out zones in "
                   "stretches long enough for a unit", st.usable_m);
        else
          snprintf(room, sizeof room, "the body has " R " m outside the keep-out zones",
                   st.usable_m);
        if (saved > 0.0)
          conflict(x->c, "the %zu footprints (" R " m) and %zu gap%s of " R " m need " R " m, of "
                   "which at most " R " m can lie over keep-out zones, but %s", n, sum_len, gaps,
                   gaps == 1 ? "" : "s", g, sum_len + (double)gaps * g, saved, room);
        else
          conflict(x->c, "the %zu footprint%s (" R " m) and %zu gap%s of " R " m need " R " m but %s",
                   n, n == 1 ? "" : "s", sum_len, gaps, gaps == 1 ? "" : "s", g, need, room);
      }
    }
  }
}

static void precheck_units(precheck_ctx *x) {
  const eqtune_constraint_spec *s = x->s;
  const eqtune_design *d = x->d;
  const eqtune_vehicle *v = eqtune_design_base(x->d);
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  const double L = v->body.length_m;
  /* 2. Each unit on its own: a fixed one where it is; a movable one somewhere in its bounds.
   *    (A unit too long for any stretch is reported once, above.) */
  for (size_t j = 0; j < n; j++) {
    if (s->footprints_on_body && e[j].length_m > x->longest + x->eps) continue;
    const reach p = unit_reach(d, j, EQTUNE_PARAM_POSITION, e[j].position_m);
    if (p.vars == 0) {
      check_fixed_unit(s, L, &e[j], x->eps, x->c);
      continue;
    }
    int ok = 0;
    for (size_t i = 0; i < eqtune_design_dimension(d) && !ok; i++) {
      if (eqtune_design_param(d, i) != EQTUNE_PARAM_POSITION) continue;
      size_t count = 0;
      const size_t *units = eqtune_design_units(d, i, &count);
      for (size_t u = 0; u < count && !ok; u++) {
        if (units[u] != j) continue;
        const eqtune_variable_spec *b = eqtune_design_variable(d, i);
        ok = placeable(s, L, s->footprints_on_body, e[j].length_m, fmin(b->min, b->max),
                       fmax(b->min, b->max), x->eps);
      }
    }
    if (!ok)
      conflict(x->c, "%.*s cannot be placed: no position in its bounds [" R ", " R "] m puts its "
               R " m footprint %s", NAME, e[j].name, p.lo, p.hi, e[j].length_m,
               s->footprints_on_body ? (zone_count(s) ? "on the body clear of the keep-out zones"
                                                      : "on the body")
                                     : "clear of the keep-out zones");
  }
}

void eqt_precheck_pairs(precheck_ctx *x) {
  if (isnan(x->s->min_gap_m)) return;
  const eqtune_design *d = x->d;
  const eqtune_vehicle *v = eqtune_design_base(x->d);
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  const double g = x->s->min_gap_m;
  /* 3. Pairs: the farthest apart two units can be against what their footprints and the gap
   *    need between their centres. */
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++) {
      const reach pi = unit_reach(d, i, EQTUNE_PARAM_POSITION, e[i].position_m);
      const reach pj = unit_reach(d, j, EQTUNE_PARAM_POSITION, e[j].position_m);
      const double need = 0.5 * (e[i].length_m + e[j].length_m) + g;
      if (pi.vars == 0 && pj.vars == 0) {
        const double gap = fabs(e[i].position_m - e[j].position_m) -
                           0.5 * (e[i].length_m + e[j].length_m);
        if (gap < g - x->eps)
          conflict(x->c, "the fixed units %.*s (at " R " m) and %.*s (at " R " m) leave " R " m "
                   "between their footprints, less than min_gap_m = " R " m", NAME, e[i].name,
                   e[i].position_m, NAME, e[j].name, e[j].position_m, gap, g);
      } else if (pi.vars == 1 && pj.vars == 1 && pi.var == pj.var) {
        if (need > x->eps)
          conflict(x->c, "%.*s and %.*s are both placed by \"%s\", so always at one position, "
                   "but their footprints and min_gap_m need " R " m between their centres",
                   NAME, e[i].name, NAME, e[j].name, eqtune_design_variable(d, pi.var)->target,
                   need);
      } else {
        const double reach_m = fmax(pi.hi - pj.lo, pj.hi - pi.lo);
        if (reach_m < need - x->eps)
          conflict(x->c, "%.*s and %.*s can be at most " R " m apart within their position "
                   "bounds, but their footprints and min_gap_m need " R " m between their "
                   "centres", NAME, e[i].name, NAME, e[j].name, reach_m, need);
      }
    }
}

void eqt_precheck_total_mass(precheck_ctx *x) {
  if (isnan(x->s->total_mass_kg)) return;
  const eqtune_vehicle *v = eqtune_design_base(x->d);
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  /* 4. Total mass: the fixed masses plus each mass variable's range times its units. */
  const double total = x->s->total_mass_kg;
  double lo = 0.0, hi = 0.0;
  size_t varied = 0;
  for (size_t j = 0; j < n; j++) {
    const reach m = unit_reach(x->d, j, EQTUNE_PARAM_MASS, e[j].mass_kg);
    lo += m.lo;
    hi += m.hi;
    varied += m.vars > 0;
  }
  const double tol = total_mass_tolerance(total, fmax(fabs(lo), fabs(hi)), n);
  if (!isfinite(total) || total < lo - tol || total > hi + tol) {
    if (varied == 0)
      conflict(x->c, "the equipment mass is fixed at " R " kg (no mass variable), not "
               "total_mass_kg = " R " kg", lo, total);
    else
      conflict(x->c, "total_mass_kg = " R " kg is outside [" R ", " R "] kg, the range the mass "
               "variables reach", total, lo, hi);
  }
}

void eqt_precheck_balance(precheck_ctx *x) {
  if (isnan(x->s->balance_tolerance_m)) return;
  const eqtune_constraint_spec *s = x->s;
  const eqtune_design *d = x->d;
  const eqtune_vehicle *v = eqtune_design_base(x->d);
  const size_t n = v->equipment_count;
  const eqtune_equipment *e = v->equipment;
  /* 5. Balance: the reachable range of the centre of mass (each unit's position and mass
   *    independently in its bounds) must meet [mid − tol, mid + tol]. Necessary, not
   *    sufficient: the other constraints may leave only part of that range. */
  const double tol = s->balance_tolerance_m;
  const double mid = 0.5 * (v->bogies.positions_m[0] + v->bogies.positions_m[1]);
  int positive = 1, varied = 0;
  for (size_t j = 0; j < n; j++) {
    const reach p = unit_reach(d, j, EQTUNE_PARAM_POSITION, e[j].position_m);
    const reach m = unit_reach(d, j, EQTUNE_PARAM_MASS, e[j].mass_kg);
    positive = positive && m.lo > 0.0 && isfinite(m.hi);
    varied = varied || p.vars > 0 || m.vars > 0;
  }
  if (tol < 0.0) {
    conflict(x->c, "balance_tolerance_m = " R " m is negative", tol);
  } else if (n > 0 && positive) {
    const double lo = centre_of_mass_extreme(d, 0), hi = centre_of_mass_extreme(d, 1);
    if (hi < mid - tol - x->eps || lo > mid + tol + x->eps) {
      if (!varied)
        conflict(x->c, "the equipment centre of mass is fixed at " R " m, " R " m from the bogie "
                 "midpoint " R " m, more than balance_tolerance_m = " R " m", lo,
                 fabs(lo - mid), mid, tol);
      else
        conflict(x->c, "within the variable bounds the equipment centre of mass stays in [" R
                 ", " R "] m, which misses the bogie midpoint " R " m by more than "
                 "balance_tolerance_m = " R " m", lo, hi, mid, tol);
    }
  }
}

/* 6. Static deflection: a unit's sag falls with its frequency, so the top of its frequency
 *    reach decides (closed form, exact). */
void eqt_precheck_deflection(precheck_ctx *x) {
  const eqtune_constraint_spec *s = x->s;
  if (isnan(s->max_static_deflection_mm)) return;
  const double limit = s->max_static_deflection_mm;
  const eqtune_vehicle *v = eqtune_design_base(x->d);
  const double f_min = frequency_for_sag_Hz(limit);
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    const reach f = unit_reach(x->d, j, EQTUNE_PARAM_FREQUENCY, e->frequency_Hz);
    if (sag_mm(f.hi) <= limit * (1.0 + SERVICE_RTOL)) continue;
    if (f.vars == 0)
      conflict(x->c, "%.*s is mounted at " R " Hz (no frequency variable) and sags %.3g mm, more "
               "than max_static_deflection_mm = " R " mm (which needs at least %.4g Hz)", NAME,
               e->name, f.hi, sag_mm(f.hi), limit, f_min);
    else
      conflict(x->c, "every frequency of %.*s in [" R ", " R "] Hz sags more than " R " mm (at "
               R " Hz: %.3g mm; max_static_deflection_mm = " R " mm needs at least %.4g Hz)",
               NAME, e->name, f.lo, f.hi, limit, f.hi, sag_mm(f.hi), limit, f_min);
  }
}

/* Whether any variable moves or weighs a unit. */
static int layout_varies(const eqtune_design *d) {
  for (size_t i = 0; i < eqtune_design_dimension(d); i++) {
    const eqtune_param p = eqtune_design_param(d, i);
    if (p == EQTUNE_PARAM_POSITION || p == EQTUNE_PARAM_MASS) return 1;
  }
  return 0;
}

void eqtune_constraints_prepare(eqtune_constraint_spec *s, const eqtune_design *d) {
  if (!s || !d || isnan(s->min_bending_frequency_Hz) || layout_varies(d)) return;
  /* frequencies and damping ratios do not change it: the units are rigid for this limit */
  s->fixed_bending_Hz = eqt_constraints_bending_Hz(eqtune_design_base(d));
}

/* 7. Bending frequency: it depends on the masses and positions of the (rigidly attached) units
 *    only. With none varied it is one number. Otherwise an upper bound: by Rayleigh's principle
 *    taking mass off the body raises its natural frequencies, so the body with every movable
 *    unit left out and every mass variable at its minimum bends at least as high as any design
 *    (docs/constraints.md); below the limit there, no design meets it. */
void eqt_precheck_bending(precheck_ctx *x) {
  const eqtune_constraint_spec *s = x->s;
  if (isnan(s->min_bending_frequency_Hz)) return;
  const double limit = s->min_bending_frequency_Hz;
  const eqtune_design *d = x->d;
  const eqtune_vehicle *base = eqtune_design_base(d);
  const size_t n = base->equipment_count;
  eqtune_equipment *eq = malloc((n ? n : 1) * sizeof *eq);
  if (!eq) return; /* no room to check: the search finds out */
  size_t kept = 0, left_out = 0;
  for (size_t j = 0; j < n; j++) {
    const reach p = unit_reach(d, j, EQTUNE_PARAM_POSITION, base->equipment[j].position_m);
    const reach m = unit_reach(d, j, EQTUNE_PARAM_MASS, base->equipment[j].mass_kg);
    if (p.vars > 0) {
      left_out++;
      continue;
    }
    eq[kept] = base->equipment[j];
    eq[kept].mass_kg = m.lo;
    kept++;
  }
  eqtune_vehicle v = *base;
  v.equipment = eq;
  v.equipment_count = kept;
  const double f = eqt_constraints_bending_Hz(&v);
  free(eq);
  if (!(f < limit * (1.0 - SERVICE_RTOL))) return; /* NaN: not known, the search finds out */
  if (!layout_varies(d))
    conflict(x->c, "the first bending frequency with every unit rigid is %.4g Hz (no variable "
             "moves or weighs a unit), below min_bending_frequency_Hz = " R " Hz", f, limit);
  else
    conflict(x->c, "no design reaches min_bending_frequency_Hz = " R " Hz: even with %s the "
             "first bending frequency is %.4g Hz", limit,
             left_out ? "the units the variables move left out and the mass variables at their "
                        "minimum"
                      : "every mass variable at its minimum",
             f);
}

/* 8. Mount stroke: evaluated at the stiffest mounts the variables allow (every elastic unit at
 *    the top of its frequency and damping-ratio reach), when no variable moves or weighs a
 *    unit. Softer or less damped mounts swing further under the track, whose spectrum puts its
 *    energy below the mounts' frequencies (docs/constraints.md says where this stops holding);
 *    above the limit there, the problem is refused. A layout variable changes the body's motion
 *    under the units in ways no single design bounds: then the search finds out. */
void eqt_precheck_stroke(precheck_ctx *x) {
  const eqtune_constraint_spec *s = x->s;
  if (isnan(s->max_mount_stroke_mm) || !s->stroke_settings.track || !s->stroke_settings.comfort)
    return;
  const double limit = s->max_mount_stroke_mm;
  const eqtune_design *d = x->d;
  if (layout_varies(d)) return;
  const eqtune_vehicle *base = eqtune_design_base(d);
  const size_t n = base->equipment_count;
  eqtune_equipment *eq = malloc((n ? n : 1) * sizeof *eq);
  if (!eq) return;
  int varied = 0;
  for (size_t j = 0; j < n; j++) {
    eq[j] = base->equipment[j];
    if (eq[j].mount != EQTUNE_MOUNT_ELASTIC) continue;
    const reach f = unit_reach(d, j, EQTUNE_PARAM_FREQUENCY, eq[j].frequency_Hz);
    const reach z = unit_reach(d, j, EQTUNE_PARAM_DAMPING, eq[j].damping_ratio);
    eq[j].frequency_Hz = f.hi;
    eq[j].damping_ratio = z.hi;
    varied = varied || f.vars > 0 || z.vars > 0;
  }
  eqtune_vehicle v = *base;
  v.equipment = eq;
  eqtune_stroke_worst w;
  const eqtune_status st = eqtune_objective_stroke(&v, &s->stroke_settings, &w, NULL, 0, NULL, NULL);
  if (st == EQTUNE_OK && w.unit < n && w.stroke_mm > limit * (1.0 + SERVICE_RTOL)) {
      if (varied)
      conflict(x->c, "even with the stiffest mounts the variables allow (%.*s at " R " Hz, "
               "damping ratio " R ") the mount stroke of %.*s at " R " km/h is %.4g mm, more "
               "than max_mount_stroke_mm = " R " mm", NAME, eq[w.unit].name,
               eq[w.unit].frequency_Hz, eq[w.unit].damping_ratio, NAME, eq[w.unit].name,
               w.speed_kmh, w.stroke_mm, limit);
    else
      conflict(x->c, "the mount stroke of %.*s at " R " km/h is %.4g mm (no variable changes a "
               "unit), more than max_mount_stroke_mm = " R " mm", NAME, eq[w.unit].name,
               w.speed_kmh, w.stroke_mm, limit);
  }
  free(eq);
}

/* Where the units can lie: the lengths against the free stretches, then each unit. */
void eqt_precheck_placement(precheck_ctx *x) {
  precheck_lengths(x);
  precheck_units(x);
}

