/* Peaks of the envelope: sampling of the band (the step_Hz grid or the adaptive scan),
 * refinement to 1e-4 Hz, topographic prominence, and the objective evaluation (interface spec
 * §1, "Peaks", "envelope_max"; docs/model.md §3 and §3.1). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "envelope/envelope_internal.h"

/* Refinement tolerance in frequency. The spec asks for 1e-4 Hz; Brent's method reaches this
 * absolute tolerance in ~15–25 evaluations, so we ask for 100x better at little cost. */
static const double PEAK_TOL_HZ = 1e-6;

/* ---- the adaptive scan's constants (docs/model.md §3.1 gives the reasoning) ---------------- */

/* Initial spacing as a fraction of f·η_min(f), the narrowest half-power width any resonance
 * can have. At 1.0 a resonance of exactly that width still gets two samples within its
 * half-power band (one on each side, both above 1/√2 of the peak) and so shows as a local
 * maximum of the samples; the bisection below takes care of peaks that sit on a shoulder. */
static const double SCAN_ALPHA = 1.0;
/* With a running speed the input is a sum of wheelset terms e^{−iωτ_w}: it is modulated with
 * period 1/τ_max in f (τ_max the lead-to-trailing wheelset delay). At most this fraction of a
 * period between samples, so that every lobe between two interference minima gets samples. */
static const double SCAN_DELAY_FRACTION = 0.125;
/* No spacing wider than this (Hz), whatever the damping: heavily damped vehicles still get a
 * few dozen samples over a 22 Hz band. */
static const double SCAN_MAX_SPACING_HZ = 0.5;
/* The floor on the loss factor the spacing assumes: an undamped body (η = 0) or undamped
 * mounts would otherwise ask for a zero spacing. Below this the spacing is that of
 * η = 1e-3, or step_Hz when that is finer: the scan is then at least as dense as the grid. */
static const double SCAN_ETA_FLOOR = 1e-3;
/* Bisection of intervals that may hide an extremum stops at this fraction of the local
 * initial spacing (two halvings). */
static const double SCAN_REFINE_FRACTION = 0.25;
/* Intervals where the maximising response point changes are bisected down to this fraction of
 * the local spacing: the kink is located to within it, so that a peak of the curve on one side
 * just before the other takes over shows as a fall of the samples into the kink. */
static const double SCAN_KINK_FRACTION = 1.0 / 64.0;
/* The slope probes beside a located kink, at this fraction of the local spacing outside it
 * (4x less than the kink's location: the probe and its sample stay on the same curve). */
static const double SCAN_PROBE_FRACTION = 1.0 / 256.0;
/* More samples than this is a problem file that should use the grid (a walking-pace speed
 * with a fine band): refuse rather than allocate without bound. */
static const double SCAN_MAX_SAMPLES = EQTUNE_SCAN_MAX_SAMPLES;

typedef struct eqtune_scan_sample sample;

/* The samples the peak search runs on: the band grid or the adaptive scan's. */
typedef struct {
  size_t n;
  const double *f, *E, *pos;
} samples;

static eqtune_status eval(eqtune_envelope_ws *ws, double f, sample *s, eqtune_error *err) {
  s->f = f;
  ws->evaluations++;
  return eqt_envelope_point(ws, f, &s->value, &s->position, err);
}

/* Maximise (sign = +1) or minimise (sign = −1) E on [a, b] around the sampled extremum `best`
 * (a <= best.f <= b) by Brent's minimisation of −sign·E (golden section with parabolic steps;
 * R. P. Brent, Algorithms for Minimization without Derivatives, 1973, ch. 5). E is continuous
 * but has kinks where the maximising response point changes; Brent's method falls back to
 * golden-section steps there. The result is never worse than the sampled value.
 * `lo`, `hi` (may be NULL): the samples at a and b. The grid passes NULL (the original start:
 * a golden-section first step). The adaptive scan's brackets are up to ~0.5 Hz wide, so it
 * starts Brent with the parabola through the three samples it already has: the state
 * (x, w, v) = (best, better end, other end) with the last two steps as long as the bracket,
 * which is a valid Brent state and saves the first few golden steps. */
static eqtune_status refine_extremum(eqtune_envelope_ws *ws, double a, double b, double sign,
                                     sample *best, const sample *lo, const sample *hi,
                                     eqtune_error *err) {
  const double golden = 0.3819660112501051;
  sample x = *best, w = *best, v = *best, u;
  double d = 0.0, e = 0.0;
  if (lo && hi && lo->f < x.f && x.f < hi->f) {
    const int lo_better = sign * lo->value >= sign * hi->value;
    w = lo_better ? *lo : *hi;
    v = lo_better ? *hi : *lo;
    d = e = b - a;
  }
  for (int iter = 0; iter < 100; iter++) {
    const double m = 0.5 * (a + b);
    const double tol = PEAK_TOL_HZ + 1e-12 * fabs(x.f), tol2 = 2.0 * tol;
    if (fabs(x.f - m) <= tol2 - 0.5 * (b - a)) break;
    int golden_step = 1;
    if (fabs(e) > tol) {
      /* parabola through x, w, v (on −E) */
      const double fx = -sign * x.value, fw = -sign * w.value, fv = -sign * v.value;
      double r = (x.f - w.f) * (fx - fv);
      double q = (x.f - v.f) * (fx - fw);
      double p = (x.f - v.f) * q - (x.f - w.f) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = fabs(q);
      const double etemp = e;
      e = d;
      if (fabs(p) < fabs(0.5 * q * etemp) && p > q * (a - x.f) && p < q * (b - x.f)) {
        d = p / q;
        const double uf = x.f + d;
        if (uf - a < tol2 || b - uf < tol2) d = x.f < m ? tol : -tol;
        golden_step = 0;
      }
    }
    if (golden_step) {
      e = (x.f >= m ? a : b) - x.f;
      d = golden * e;
    }
    const double uf = fabs(d) >= tol ? x.f + d : x.f + (d > 0 ? tol : -tol);
    eqtune_status st = eval(ws, uf, &u, err);
    if (st != EQTUNE_OK) return st;
    if (sign * u.value >= sign * x.value) {
      if (u.f >= x.f) a = x.f; else b = x.f;
      v = w; w = x; x = u;
    } else {
      if (u.f < x.f) a = u.f; else b = u.f;
      if (sign * u.value >= sign * w.value || w.f == x.f) {
        v = w; w = u;
      } else if (sign * u.value >= sign * v.value || v.f == x.f || v.f == w.f) {
        v = u;
      }
    }
  }
  *best = x;
  return EQTUNE_OK;
}

/* Scratch arrays of the peak search for `n` samples. */
static eqtune_status ensure_scratch(eqtune_envelope_ws *ws, size_t n, eqtune_error *err) {
  if (n <= ws->scratch_count) return EQTUNE_OK;
  double *work = realloc(ws->work, n * sizeof *work);
  if (work) ws->work = work;
  double *valley = realloc(ws->valley, n * sizeof *valley);
  if (valley) ws->valley = valley;
  eqtune_peak *peaks = realloc(ws->peaks, (n / 2 + 1) * sizeof *peaks);
  if (peaks) ws->peaks = peaks;
  size_t *index = realloc(ws->peak_index, (n / 2 + 1) * sizeof *index);
  if (index) ws->peak_index = index;
  if (!work || !valley || !peaks || !index)
    return eqtune_error_set(err, EQTUNE_ENOMEM, "envelope: out of memory");
  ws->scratch_count = n;
  return EQTUNE_OK;
}

/* The lowest envelope value near sample j, refined between the neighbouring samples (at a band
 * edge, between the edge and its neighbour: the minimum may be the edge itself). Valleys are
 * often kinks where the maximising point changes, so the sampled value can sit well above the
 * true minimum. `valley` caches refined minima by sample index (NAN = not yet). */
static eqtune_status valley_value(eqtune_envelope_ws *ws, const samples *S, size_t j,
                                  int seeded, double *valley, double *out, eqtune_error *err) {
  const size_t n = S->n;
  if (isnan(valley[j])) {
    sample low = {S->f[j], S->E[j], S->pos[j]};
    const size_t ja = j > 0 ? j - 1 : 0, jb = j + 1 < n ? j + 1 : n - 1;
    const sample lo = {S->f[ja], S->E[ja], S->pos[ja]}, hi = {S->f[jb], S->E[jb], S->pos[jb]};
    eqtune_status st = refine_extremum(ws, S->f[ja], S->f[jb], -1.0, &low, seeded ? &lo : NULL,
                                       seeded ? &hi : NULL, err);
    if (st != EQTUNE_OK) return st;
    valley[j] = low.value;
  }
  *out = valley[j];
  return EQTUNE_OK;
}

/* How far below sample j (a local minimum of the samples) the envelope can reach between its
 * neighbours if it is convex there (valleys are: each |H(x_k, f)| is smooth and the maximum
 * over k only adds convex kinks): the secant through the left neighbour and j, extended over
 * the right interval, bounds it from below, and vice versa. At a band edge, with one
 * neighbour, the drop to that neighbour mirrored. */
static double valley_lower_bound(const double *f, const double *h, size_t n, size_t j) {
  if (j == 0) return h[0] - (h[1] - h[0]);
  if (j + 1 >= n) return h[j] - (h[j - 1] - h[j]);
  const double wl = f[j] - f[j - 1], wr = f[j + 1] - f[j];
  return h[j] - fmax((h[j - 1] - h[j]) * wr / wl, (h[j + 1] - h[j]) * wl / wr);
}

/* ---- prominence -------------------------------------------------------------------------
 * Each peak's prominence is its height above the higher of the lowest points on its two sides,
 * a side reaching from the peak to the first sample above it (or the band edge). Walking out
 * from every peak costs peaks × samples, hours when a slow train's wheelbase filter puts tens
 * of thousands of nearly equal peaks in the band; here one pass each way with a stack finds
 * every peak's side and its lowest sample (O(samples)), and the adaptive scan's branch and
 * bound over the side's local minima runs on a segment tree (O(log) a query and a refinement).
 * The prominences are those of the walk: the same sides, the same lowest samples (ties: the
 * sample nearest the peak), the same minimum over the same refined valleys. */

#define NO_INDEX ((size_t)-1) /* no sample */

/* Of two candidate samples (NO_INDEX: none) the lower; equal heights: the one nearer the peak
 * (peak_on_left: the smaller index, else the larger). */
static size_t lower_of(const double *h, size_t a, size_t b, int peak_on_left) {
  if (a == NO_INDEX) return b;
  if (b == NO_INDEX) return a;
  if (h[a] != h[b]) return h[b] < h[a] ? b : a;
  return peak_on_left ? (a < b ? a : b) : (a > b ? a : b);
}

/* One direction of the stack pass: for each peak p, end[p] = the last sample of its side (the
 * one next to the first sample above the peak, or the band edge) and low[p] = the lowest
 * sample of the side (NO_INDEX when the side is empty). dir = +1 walks the samples upward (the
 * left sides), −1 downward (the right sides). The stack holds samples of strictly falling
 * height; beside each, the lowest sample between it and the one below it on the stack. */
static void side_pass(const double *h, size_t n, const size_t *peak_index, size_t peak_count,
                      int dir, size_t *stack, size_t *stack_low, size_t *end, size_t *low) {
  size_t top = 0, p = dir > 0 ? 0 : peak_count;
  for (size_t step = 0; step < n; step++) {
    const size_t i = dir > 0 ? step : n - 1 - step;
    size_t between = NO_INDEX; /* lowest sample strictly between the new stack top and i */
    while (top > 0 && h[stack[top - 1]] <= h[i]) {
      top--;
      between = lower_of(h, between, lower_of(h, stack_low[top], stack[top], dir < 0), dir < 0);
    }
    const int is_peak = dir > 0 ? (p < peak_count && peak_index[p] == i)
                                : (p > 0 && peak_index[p - 1] == i);
    if (is_peak) {
      const size_t q = dir > 0 ? p++ : --p;
      end[q] = top > 0 ? (dir > 0 ? stack[top - 1] + 1 : stack[top - 1] - 1) : (dir > 0 ? 0 : n - 1);
      low[q] = between;
    }
    stack[top] = i;
    stack_low[top] = between;
    top++;
  }
}

/* Segment tree over the local minima: each node the leaf of least key (a refined valley, or
 * the lower bound of one not yet refined), ties to the left leaf. */
typedef struct {
  size_t size;       /* leaves, a power of two */
  size_t *node;      /* [2 size]: node 1 the root, leaves from size */
  double *key;       /* [leaf count] */
} min_tree;

static size_t tree_pick(const min_tree *t, size_t a, size_t b) {
  if (a == NO_INDEX) return b;
  if (b == NO_INDEX) return a;
  return t->key[b] < t->key[a] ? b : a;
}

static void tree_update(min_tree *t, size_t leaf) {
  for (size_t v = (t->size + leaf) / 2; v >= 1; v /= 2) t->node[v] = tree_pick(t, t->node[2 * v], t->node[2 * v + 1]);
}

/* the leaf of least key among leaves [lo, hi] */
static size_t tree_query(const min_tree *t, size_t lo, size_t hi) {
  size_t a = NO_INDEX, b = NO_INDEX;
  for (size_t l = lo + t->size, r = hi + t->size + 1; l < r; l /= 2, r /= 2) {
    if (l & 1) a = tree_pick(t, a, t->node[l++]);
    if (r & 1) b = tree_pick(t, t->node[--r], b);
  }
  return tree_pick(t, a, b);
}

/* first entry of the sorted lm[0..m) that is >= x */
static size_t lower_bound_index(const size_t *lm, size_t m, size_t x) {
  size_t lo = 0, hi = m;
  while (lo < hi) {
    const size_t mid = lo + (hi - lo) / 2;
    if (lm[mid] < x) lo = mid + 1; else hi = mid;
  }
  return lo;
}

/* The lowest point of a side, samples [from, to] with lowest sample `lowest`. Grid: that
 * sample, refined (the original rule; on a 0.01 Hz grid the sample nearest the true minimum
 * is nearly always the lowest). Adaptive: samples are up to ~0.5 Hz apart, so a basin whose
 * lowest sample is higher may still hold the lowest point: the least refined valley over every
 * sampled local minimum of the side, by branch and bound (refine the local minimum of least
 * key until the least key is a refined value: every other key is a refined value or a lower
 * bound above it). */
static eqtune_status side_low(eqtune_envelope_ws *ws, const samples *S, min_tree *t,
                              const size_t *lm, size_t m, size_t from, size_t to, size_t lowest,
                              int adaptive, double *out, eqtune_error *err) {
  if (!adaptive) return valley_value(ws, S, lowest, 0, ws->valley, out, err);
  const size_t lo = lower_bound_index(lm, m, from), hi = lower_bound_index(lm, m, to + 1);
  if (lo >= hi) return valley_value(ws, S, lowest, 1, ws->valley, out, err); /* not reached */
  for (;;) {
    const size_t k = tree_query(t, lo, hi - 1), j = lm[k];
    if (!isnan(ws->valley[j])) {
      *out = ws->valley[j];
      return EQTUNE_OK;
    }
    double v;
    eqtune_status st = valley_value(ws, S, j, 1, ws->valley, &v, err);
    if (st != EQTUNE_OK) return st;
    t->key[k] = v;
    tree_update(t, k);
  }
}

/* Topographic prominence of each peak within the band: its height above the higher of the two
 * lowest points reached, on either side, before E rises above the peak (or the band edge).
 * "Rises above" compares with the refined heights of the other peaks. */
static eqtune_status prominences(eqtune_envelope_ws *ws, const samples *S, int adaptive,
                                 eqtune_error *err) {
  const size_t n = S->n, P = ws->peak_count;
  if (n > ws->prom_capacity) {
    size_t *iwork = realloc(ws->iwork, (9 * n + 16) * sizeof *iwork);
    if (iwork) ws->iwork = iwork;
    double *dwork = realloc(ws->dwork, n * sizeof *dwork);
    if (dwork) ws->dwork = dwork;
    if (!iwork || !dwork) return eqtune_error_set(err, EQTUNE_ENOMEM, "envelope: out of memory");
    ws->prom_capacity = n;
  }
  double *h = ws->work;
  for (size_t i = 0; i < n; i++) h[i] = S->E[i];
  for (size_t p = 0; p < P; p++) h[ws->peak_index[p]] = ws->peaks[p].value;
  for (size_t i = 0; i < n; i++) ws->valley[i] = NAN;
  /* index scratch (9n + 16): two stacks [n], the sides' ends and lowest samples
   * [4 (n/2 + 1)], then the tree [<= 4n] */
  size_t *stack = ws->iwork, *stack_low = stack + n;
  size_t *left_end = stack_low + n, *left_low = left_end + (n / 2 + 1);
  size_t *right_end = left_low + (n / 2 + 1), *right_low = right_end + (n / 2 + 1);
  side_pass(h, n, ws->peak_index, P, +1, stack, stack_low, left_end, left_low);
  side_pass(h, n, ws->peak_index, P, -1, stack, stack_low, right_end, right_low);
  /* the sampled local minima (as the walk's rule: no higher neighbour), their keys, the tree;
   * the stacks are free again and hold them */
  size_t *lm = stack, m = 0;
  double *key = ws->dwork;
  min_tree t = {1, NULL, key};
  if (adaptive) {
    for (size_t j = 0; j < n; j++) {
      const int local_min = (j == 0 || h[j] <= h[j - 1]) && (j + 1 >= n || h[j] <= h[j + 1]);
      if (local_min) {
        lm[m] = j;
        key[m] = n >= 2 ? valley_lower_bound(S->f, h, n, j) : h[j];
        m++;
      }
    }
    while (t.size < m) t.size *= 2;
    t.node = right_low + (n / 2 + 1); /* [2 size], size < 2m <= 2n */
    for (size_t i = 0; i < t.size; i++) t.node[t.size + i] = i < m ? i : NO_INDEX;
    for (size_t v = t.size; v-- > 1;) t.node[v] = tree_pick(&t, t.node[2 * v], t.node[2 * v + 1]);
  }
  for (size_t p = 0; p < P; p++) {
    const size_t ip = ws->peak_index[p];
    const double top = ws->peaks[p].value;
    double low_left = top, low_right = top;
    eqtune_status st;
    const size_t jl = left_low[p], jr = right_low[p];
    if (jl != NO_INDEX && h[jl] < top &&
        (st = side_low(ws, S, &t, lm, m, left_end[p], ip - 1, jl, adaptive, &low_left, err)) != EQTUNE_OK)
      return st;
    if (jr != NO_INDEX && h[jr] < top &&
        (st = side_low(ws, S, &t, lm, m, ip + 1, right_end[p], jr, adaptive, &low_right, err)) != EQTUNE_OK)
      return st;
    ws->peaks[p].prominence = top - fmax(low_left, low_right);
  }
  return EQTUNE_OK;
}

/* Interior local maxima of the samples, each refined between its neighbours; a plateau counts
 * once, refined over its whole extent. */
static eqtune_status find_peaks(eqtune_envelope_ws *ws, const samples *S, int seeded,
                                eqtune_error *err) {
  const size_t n = S->n;
  const double *E = S->E;
  ws->peak_count = 0;
  for (size_t i = 1; i + 1 < n;) {
    if (!(E[i] > E[i - 1])) { i++; continue; }
    size_t j = i;
    while (j + 1 < n && E[j + 1] == E[i]) j++;
    if (j + 1 < n && E[j + 1] < E[i]) {
      sample best = {S->f[i], E[i], S->pos[i]};
      const sample lo = {S->f[i - 1], E[i - 1], S->pos[i - 1]};
      const sample hi = {S->f[j + 1], E[j + 1], S->pos[j + 1]};
      eqtune_status st = refine_extremum(ws, S->f[i - 1], S->f[j + 1], 1.0, &best,
                                         seeded && j == i ? &lo : NULL,
                                         seeded && j == i ? &hi : NULL, err);
      if (st != EQTUNE_OK) return st;
      ws->peak_index[ws->peak_count] = i;
      ws->peaks[ws->peak_count++] =
          (eqtune_peak){.frequency_Hz = best.f, .value = best.value, .position_m = best.position};
    }
    i = j + 1;
  }
  return EQTUNE_OK;
}

/* ---- the adaptive scan ---------------------------------------------------------------------- */

/* The spacing rule's ingredients for one vehicle: η_min(f) = min(eta_const, eta_slope·f)
 * (every loss factor of the model is either constant or proportional to f), and the cap from
 * the wheelset delays. */
typedef struct {
  double eta_const, eta_slope, delay_cap_Hz, step_Hz;
} scan_rule;

static scan_rule make_rule(const eqtune_envelope_ws *ws) {
  const eqtune_vehicle *v = eqtune_model_vehicle(ws->model);
  const double two_pi = 6.283185307179586;
  scan_rule r = {INFINITY, INFINITY, INFINITY, ws->analysis.step_Hz};
  const eqtune_body *b = &v->body;
  switch (b->damping_model) {
  case EQTUNE_DAMPING_KELVIN_VOIGT: /* η = ω μI / EI */
    r.eta_slope = fmin(r.eta_slope, two_pi * b->damping_value / b->bending_stiffness_Nm2);
    break;
  case EQTUNE_DAMPING_MODAL_RATIO: /* η = ω 2ζ / (2π f_ref) */
    r.eta_slope = fmin(r.eta_slope, 2.0 * b->damping_value / b->damping_reference_Hz);
    break;
  case EQTUNE_DAMPING_LOSS_FACTOR:
  default:
    r.eta_const = b->damping_value;
    break;
  }
  /* a viscous damper on a spring: η = c ω / k */
  r.eta_slope = fmin(r.eta_slope, two_pi * v->bogies.primary.damping_Ns_m / v->bogies.primary.stiffness_N_m);
  r.eta_slope = fmin(r.eta_slope, two_pi * v->bogies.secondary.damping_Ns_m / v->bogies.secondary.stiffness_N_m);
  for (size_t j = 0; j < v->equipment_count; j++) {
    const eqtune_equipment *e = &v->equipment[j];
    if (e->mount == EQTUNE_MOUNT_ELASTIC) /* c ω / k = 2ζ f / f_j */
      r.eta_slope = fmin(r.eta_slope, 2.0 * e->damping_ratio / e->frequency_Hz);
  }
  if (!v->excitation.coherent) {
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < 2; k++)
      for (int s = -1; s <= 1; s += 2) {
        const double x = v->bogies.positions_m[k] + s * v->bogies.wheelset_half_spacing_m;
        lo = fmin(lo, x);
        hi = fmax(hi, x);
      }
    const double tau_max = (hi - lo) / (v->excitation.speed_kmh / 3.6);
    if (tau_max > 0.0) r.delay_cap_Hz = SCAN_DELAY_FRACTION / tau_max;
  }
  return r;
}

/* Initial spacing at f (Hz): α·f·η_min(f), floored (zero damping) and capped. f·η_min(f) never
 * decreases with f, so the spacing taken at the left end of an interval holds across it. */
static double spacing(const scan_rule *r, double f) {
  const double eta = fmin(r->eta_const, r->eta_slope * f);
  double h = SCAN_ALPHA * f * eta;
  h = fmax(h, fmin(r->step_Hz, SCAN_ALPHA * f * SCAN_ETA_FLOOR));
  return fmin(h, fmin(SCAN_MAX_SPACING_HZ, r->delay_cap_Hz));
}

static int by_frequency(const void *a, const void *b) {
  const double x = ((const sample *)a)->f, y = ((const sample *)b)->f;
  return (x > y) - (x < y);
}

static eqtune_status reserve_scan(eqtune_envelope_ws *ws, size_t n, eqtune_error *err) {
  if (n <= ws->scan_capacity) return EQTUNE_OK;
  size_t cap = ws->scan_capacity ? ws->scan_capacity : 256;
  while (cap < n) cap *= 2;
  sample *s = realloc(ws->scan, cap * sizeof *s);
  if (s) ws->scan = s;
  sample *t = realloc(ws->merge, cap * sizeof *t);
  if (t) ws->merge = t;
  double *f = realloc(ws->scan_f, cap * sizeof *f);
  if (f) ws->scan_f = f;
  double *v = realloc(ws->scan_value, cap * sizeof *v);
  if (v) ws->scan_value = v;
  double *p = realloc(ws->scan_position, cap * sizeof *p);
  if (p) ws->scan_position = p;
  if (!s || !t || !f || !v || !p) return eqtune_error_set(err, EQTUNE_ENOMEM, "envelope: out of memory");
  ws->scan_capacity = cap;
  return EQTUNE_OK;
}

/* Evaluate E at samples [from, to) of ws->scan (their f already set), reporting progress. */
static eqtune_status eval_samples(eqtune_envelope_ws *ws, size_t from, size_t to, size_t total,
                                  eqtune_error *err) {
  for (size_t i = from; i < to; i++) {
    eqtune_status st = eval(ws, ws->scan[i].f, &ws->scan[i], err);
    if (st != EQTUNE_OK) return st;
    /* `total` is the initial sample count; refinement samples report it as done */
    if (ws->progress && (i + 1) % 256 == 0 &&
        ws->progress(ws->progress_user, i + 1 < total ? i + 1 : total, total))
      return eqtune_error_set(err, EQTUNE_EINTERRUPTED, "interrupted");
  }
  return EQTUNE_OK;
}

/* Along a monotone run of samples, is interval [i, i+1] flatter than both neighbours? */
static int slope_dip(const sample *S, size_t n, size_t i) {
  if (i < 1 || i + 2 >= n) return 0;
  const double s0 = (S[i].value - S[i - 1].value) / (S[i].f - S[i - 1].f);
  const double s1 = (S[i + 1].value - S[i].value) / (S[i + 1].f - S[i].f);
  const double s2 = (S[i + 2].value - S[i + 1].value) / (S[i + 2].f - S[i + 1].f);
  const int monotone = (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
  return monotone && fabs(s1) < fabs(s0) && fabs(s1) < fabs(s2);
}

/* The number of initial samples of the adaptive scan (the spacing rule plus the band edge and
 * the two edge probes), counted up to just above SCAN_MAX_SAMPLES. */
static double initial_sample_count(const scan_rule *rule, double f_lo, double f_hi) {
  double n = 3.0;
  for (double f = f_lo; f < f_hi && n <= SCAN_MAX_SAMPLES; f += spacing(rule, f)) n += 1.0;
  return n;
}

double eqtune_envelope_summarize_cost(const eqtune_envelope_ws *ws) {
  if (ws->analysis.scan == EQTUNE_SCAN_GRID) return 1.1 * (double)ws->grid_count;
  const scan_rule rule = make_rule(ws);
  /* Refinement: about 30 evaluations per peak and valley (Brent to 1e-4 Hz), and where the
   * peaks are densest (the wheelbase filter's period 1/τ) the rule puts 8 samples per period:
   * about 4 more evaluations per initial sample there (a slow train: 1 400 524 for 259 779
   * initial samples), far fewer where the peaks are few (the paper vehicle in phase: 222 for
   * 146). 3.5 is between the two (`eqtune_bench --scan` prints both counts). */
  const double n = initial_sample_count(&rule, ws->analysis.band_Hz[0], ws->analysis.band_Hz[1]);
  return n > SCAN_MAX_SAMPLES ? INFINITY : 3.5 * n;
}

/* Samples of E over the band such that every local maximum is a local maximum of the samples
 * (docs/model.md §3.1): the spacing rule, two probes next to the band edges, then bisection of
 * the intervals where the samples suggest a hidden extremum. Leaves them sorted in ws->scan,
 * and their count in *count. */
static eqtune_status adaptive_samples(eqtune_envelope_ws *ws, size_t *count, eqtune_error *err) {
  const scan_rule rule = make_rule(ws);
  const double f_lo = ws->analysis.band_Hz[0], f_hi = ws->analysis.band_Hz[1];
  /* size the initial samples first: refuse the absurd before allocating */
  const double n_est = initial_sample_count(&rule, f_lo, f_hi);
  if (n_est > SCAN_MAX_SAMPLES)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "adaptive scan: more than %.0f samples for this damping and speed "
                            "(use the grid scan)", SCAN_MAX_SAMPLES);
  eqtune_status st = reserve_scan(ws, (size_t)n_est + 2, err);
  if (st != EQTUNE_OK) return st;
  size_t n = 0;
  /* f_i + h(f_i) while short of f_hi by more than a quarter spacing (else the last interval
   * would be a sliver), then f_hi itself */
  for (double f = f_lo; f < f_hi;) {
    ws->scan[n++].f = f;
    const double h = spacing(&rule, f);
    if (f + 1.25 * h >= f_hi) break;
    f += h;
  }
  if (n == 1) ws->scan[n++].f = 0.5 * (f_lo + f_hi); /* a band narrower than the spacing */
  ws->scan[n++].f = f_hi;
  /* A peak between the band edge and the first sample inside would show only as a fall from
   * the edge. A probe very near each edge turns it into a local maximum of the samples; what
   * remains hidden (within the probe distance of the edge) rises less than the edge's slope
   * times 1e-3 of a spacing. */
  const double probe_lo = 1e-3 * spacing(&rule, f_lo), probe_hi = 1e-3 * spacing(&rule, f_hi);
  const double first_inside = ws->scan[1].f, last_inside = ws->scan[n - 2].f;
  if (n >= 3 && first_inside - f_lo > 2.0 * probe_lo) ws->scan[n++].f = f_lo + probe_lo;
  if (n >= 3 && f_hi - last_inside > 2.0 * probe_hi) ws->scan[n++].f = f_hi - probe_hi;
  const size_t total = n;
  if ((st = eval_samples(ws, 0, n, total, err)) != EQTUNE_OK) return st;
  qsort(ws->scan, n, sizeof *ws->scan, by_frequency);

  /* Bisection, in passes until nothing is flagged. E is the maximum of smooth curves
   * |H(x_k, f)|; where two cross it has a kink, always a valley, so every peak is a smooth
   * maximum of one curve. What the spacing rule alone can hide: (1) a shoulder or a small bump:
   * along a monotone run the slope |ΔE/Δf| of a resolved curve rises and falls once (steepest
   * between a valley and a peak), a hidden bump makes it dip and recover; (2) another curve
   * poking above the top one where that dips (beside a sampled valley); (3) a curve's maximum
   * right next to where another takes over. (1) and (2) are halved down to
   * SCAN_REFINE_FRACTION of the local spacing, (3) is located to SCAN_KINK_FRACTION and then
   * probed on both sides. */
  for (int pass = 0; pass < 64; pass++) {
    const size_t before = n;
    /* room for the pass: at most three new samples per interval */
    if ((st = reserve_scan(ws, 4 * before, err)) != EQTUNE_OK) return st;
    int dip_prev = 0, dip_here = slope_dip(ws->scan, before, 0);
    for (size_t i = 0; i + 1 < before; i++) {
      const sample *S = ws->scan, *b = &S[i], *c = &S[i + 1];
      const double width = c->f - b->f, local = spacing(&rule, b->f);
      /* a dip of the slope, or next to one: the hidden bump that flattens the run may sit
       * in the flattest interval or beside it */
      const int dip_next = slope_dip(S, before, i + 1);
      const int dip = dip_prev || dip_here || dip_next;
      dip_prev = dip_here;
      dip_here = dip_next;
      /* beside a sampled valley (another curve may poke above there: E is the maximum of
       * curves, and a valley is where the top one dips) or a sampled peak (its bracket for
       * Brent may hold a second, lower peak on the shoulder of the first) */
      const int valley =
          (i >= 1 && ((b->value < S[i - 1].value && b->value <= c->value) ||
                      (b->value > S[i - 1].value && b->value >= c->value))) ||
          (i + 2 < before && ((c->value <= b->value && c->value < S[i + 2].value) ||
                              (c->value >= b->value && c->value > S[i + 2].value)));
      const int kink = b->position != c->position;
      if (((dip || valley) && width > SCAN_REFINE_FRACTION * local) ||
          (kink && width > SCAN_KINK_FRACTION * local)) {
        ws->scan[n++].f = 0.5 * (b->f + c->f);
      } else if (kink) {
        /* The kink is located. A peak of the curve on either side close to it (the curve
         * still rising toward the kink, or rising away from it) is a local maximum the
         * samples only show if they see that slope: one probe a little outside each side. */
        const double eps = SCAN_PROBE_FRACTION * local;
        if (i >= 1 && b->f - S[i - 1].f > 2.0 * eps) ws->scan[n++].f = b->f - eps;
        if (i + 2 < before && S[i + 2].f - c->f > 2.0 * eps) ws->scan[n++].f = c->f + eps;
      }
    }
    if (n == before) break;
    if ((st = eval_samples(ws, before, n, total, err)) != EQTUNE_OK) return st;
    /* The new samples came out nearly in order (insertion sort), then one merge with the
     * sorted ones into the other buffer; two refinements may ask for the same frequency:
     * keep one (a zero-width interval would divide by zero above). */
    sample *S = ws->scan, *out = ws->merge;
    for (size_t k = before + 1; k < n; k++) {
      const sample x = S[k];
      size_t j = k;
      for (; j > before && S[j - 1].f > x.f; j--) S[j] = S[j - 1];
      S[j] = x;
    }
    size_t a = 0, b = before, m = 0;
    while (a < before || b < n) {
      const sample *next = b >= n || (a < before && S[a].f <= S[b].f) ? &S[a++] : &S[b++];
      if (m == 0 || next->f > out[m - 1].f) out[m++] = *next;
    }
    ws->merge = S;
    ws->scan = out;
    n = m;
  }
  *count = n;
  return EQTUNE_OK;
}

/* ---- the objective evaluation ---------------------------------------------------------------- */

eqtune_status eqtune_envelope_summarize(eqtune_envelope_ws *ws, eqtune_envelope_summary *res,
                                    const eqtune_peak **peaks_out, eqtune_error *err) {
  eqtune_status st;
  samples S;
  /* every byte defined, padding included: sweeps compare results byte for byte */
  memset(res, 0, sizeof *res);
  const int adaptive = ws->analysis.scan == EQTUNE_SCAN_ADAPTIVE;
  ws->evaluations = 0;
  if (adaptive) {
    size_t n = 0;
    if ((st = adaptive_samples(ws, &n, err)) != EQTUNE_OK) return st;
    ws->scan_count = n;
    if ((st = ensure_scratch(ws, n, err)) != EQTUNE_OK) return st;
    for (size_t i = 0; i < n; i++) {
      ws->scan_f[i] = ws->scan[i].f;
      ws->scan_value[i] = ws->scan[i].value;
      ws->scan_position[i] = ws->scan[i].position;
    }
    S = (samples){n, ws->scan_f, ws->scan_value, ws->scan_position};
  } else {
    if ((st = eqtune_envelope_compute(ws, NULL, NULL, NULL, NULL, err)) != EQTUNE_OK) return st;
    ws->evaluations = ws->grid_count;
    S = (samples){ws->grid_count, ws->grid_Hz, ws->value, ws->position_m};
  }
  const size_t n = S.n;
  const double *E = S.E;

  if ((st = find_peaks(ws, &S, adaptive, err)) != EQTUNE_OK) return st;
  if ((st = prominences(ws, &S, adaptive, err)) != EQTUNE_OK) return st;

  /* envelope_max over the closed band: the band edges or a refined interior peak. */
  res->envelope_max = E[0];
  res->envelope_max_frequency_Hz = S.f[0];
  res->envelope_max_position_m = S.pos[0];
  if (E[n - 1] > res->envelope_max) {
    res->envelope_max = E[n - 1];
    res->envelope_max_frequency_Hz = S.f[n - 1];
    res->envelope_max_position_m = S.pos[n - 1];
  }
  for (size_t p = 0; p < ws->peak_count; p++) {
    if (ws->peaks[p].value > res->envelope_max) {
      res->envelope_max = ws->peaks[p].value;
      res->envelope_max_frequency_Hz = ws->peaks[p].frequency_Hz;
      res->envelope_max_position_m = ws->peaks[p].position_m;
    }
  }

  /* Drop peaks below the prominence threshold (relative to envelope_max). */
  const double threshold = ws->analysis.min_prominence * res->envelope_max;
  size_t kept = 0;
  for (size_t p = 0; p < ws->peak_count; p++) {
    if (ws->peaks[p].prominence >= threshold) {
      ws->peaks[kept] = ws->peaks[p];
      ws->peak_index[kept] = ws->peak_index[p];
      kept++;
    }
  }
  ws->peak_count = kept;

  /* peak_max: the highest kept peak, strictly inside the band (spec §1's peaks), so that a
   * resonance outside the band, whose tail sets envelope_max at a band edge, cannot set it */
  res->has_peak_max = 0;
  memset(&res->peak_max, 0, sizeof res->peak_max);
  for (size_t p = 0; p < kept; p++)
    if (!res->has_peak_max || ws->peaks[p].value > res->peak_max.value) {
      res->peak_max = ws->peaks[p];
      res->has_peak_max = 1;
    }

  /* peak1, peak2: the two most prominent (ties: the higher, then the lower frequency), ordered
   * by frequency; or, with BENDING_SPLIT, the highest below and the highest above the first
   * bending frequency of the vehicle with its units rigid (envelope.h). */
  long first = -1, second = -1;
  if (ws->analysis.peak_pair == EQTUNE_PEAK_PAIR_BENDING_SPLIT) {
    for (size_t p = 0; p < kept; p++) {
      const eqtune_peak *c = &ws->peaks[p];
      long *side = c->frequency_Hz < ws->first_bending_Hz ? &first : &second;
      if (*side < 0 || c->value > ws->peaks[*side].value) *side = (long)p;
    }
    res->has_peak1 = first >= 0;
    res->has_peak2 = second >= 0;
    if (first >= 0) res->peak1 = ws->peaks[first];
    if (second >= 0) res->peak2 = ws->peaks[second];
    res->peak_count = kept;
    res->evaluations = ws->evaluations;
    if (peaks_out) *peaks_out = ws->peaks;
    return EQTUNE_OK;
  }
  for (size_t p = 0; p < kept; p++) {
    const eqtune_peak *c = &ws->peaks[p];
#define BETTER(a, b) ((a)->prominence > (b)->prominence || \
                      ((a)->prominence == (b)->prominence && (a)->value > (b)->value))
    if (first < 0 || BETTER(c, &ws->peaks[first])) {
      second = first;
      first = (long)p;
    } else if (second < 0 || BETTER(c, &ws->peaks[second])) {
      second = (long)p;
    }
#undef BETTER
  }
  res->has_peak1 = first >= 0;
  res->has_peak2 = second >= 0;
  if (first >= 0 && second >= 0 && second < first) {
    long t = first; first = second; second = t;
  }
  if (first >= 0) res->peak1 = ws->peaks[first];
  if (second >= 0) res->peak2 = ws->peaks[second];
  res->peak_count = kept;
  res->evaluations = ws->evaluations;
  if (peaks_out) *peaks_out = ws->peaks;
  return EQTUNE_OK;
}
