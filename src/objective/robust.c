/* Robust evaluation (include/eqtune/robust.h, interface spec §5): operating cases, Latin
 * hypercube scatter samples and the statistics over them.
 *
 * Each evaluation (a case as given, or a case under one sample's factors) goes through the
 * objective table (eqtune_objective_evaluate_all, eqtune_objective_value_of), so every kind is
 * computed exactly as a nominal evaluation computes it: a factor of exactly 1 reproduces the
 * nominal values bit for bit.
 */
#include "eqtune/robust.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "util/parallel.h"

/* ---- vehicle fields ------------------------------------------------------------------------ */

double *eqtune_vehicle_field_of(eqtune_vehicle *v, eqtune_equipment *eq, eqtune_vehicle_field f,
                                size_t unit) {
  switch (f) {
  case EQTUNE_FIELD_BODY_MASS: return &v->body.mass_kg;
  case EQTUNE_FIELD_BODY_BENDING: return &v->body.bending_stiffness_Nm2;
  case EQTUNE_FIELD_BODY_DAMPING: return &v->body.damping_value;
  case EQTUNE_FIELD_UNIT_POSITION: return &eq[unit].position_m;
  case EQTUNE_FIELD_UNIT_MASS: return &eq[unit].mass_kg;
  case EQTUNE_FIELD_UNIT_FREQUENCY: return &eq[unit].frequency_Hz;
  case EQTUNE_FIELD_UNIT_STIFFNESS: return &eq[unit].stiffness_N_m;
  default: return &eq[unit].damping_ratio;
  }
}

/* ---- statistics ---------------------------------------------------------------------------- */

const char *const eqtune_statistic_names[] = {"mean", "max", "p50", "p90", "p95", "p99",
                                              "mean+1std", "mean+2std", "mean+3std", NULL};

int eqtune_statistic_parse(const char *name, eqtune_statistic *out) {
  static const struct {
    eqtune_statistic_kind kind;
    double q, k;
  } TABLE[] = {{EQTUNE_STAT_MEAN, 0, 0},       {EQTUNE_STAT_MAX, 0, 0},
               {EQTUNE_STAT_QUANTILE, 0.5, 0}, {EQTUNE_STAT_QUANTILE, 0.9, 0},
               {EQTUNE_STAT_QUANTILE, 0.95, 0}, {EQTUNE_STAT_QUANTILE, 0.99, 0},
               {EQTUNE_STAT_MEAN_KSTD, 0, 1},  {EQTUNE_STAT_MEAN_KSTD, 0, 2},
               {EQTUNE_STAT_MEAN_KSTD, 0, 3}};
  for (size_t i = 0; eqtune_statistic_names[i]; i++)
    if (strcmp(name, eqtune_statistic_names[i]) == 0) {
      out->kind = TABLE[i].kind;
      out->q = TABLE[i].q;
      out->k = TABLE[i].k;
      strncpy(out->name, name, sizeof out->name - 1);
      out->name[sizeof out->name - 1] = '\0';
      return 1;
    }
  return 0;
}

/* NumPy's pairwise summation (numpy/core/src/umath/loops_utils.h.src, pairwise_sum), so that a
 * mean compares with NumPy's exactly rather than within a rounding error. */
static double pairwise_sum(const double *a, size_t n) {
  if (n < 8) {
    double res = 0.0;
    for (size_t i = 0; i < n; i++) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    size_t i;
    for (int j = 0; j < 8; j++) r[j] = a[j];
    for (i = 8; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; j++) r[j] += a[i + (size_t)j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; i++) res += a[i];
    return res;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

static int all_equal(const double *v, size_t n) {
  for (size_t i = 1; i < n; i++)
    if (v[i] != v[0]) return 0;
  return 1;
}

double eqtune_sample_mean(const double *v, size_t n) {
  if (all_equal(v, n)) return v[0]; /* n copies of x: x itself, not a rounded n·x / n */
  return pairwise_sum(v, n) / (double)n;
}

double eqtune_sample_std(const double *v, size_t n, double *scratch) {
  if (n < 2 || all_equal(v, n)) return 0.0;
  const double mean = pairwise_sum(v, n) / (double)n;
  for (size_t i = 0; i < n; i++) {
    const double d = v[i] - mean;
    scratch[i] = d * d;
  }
  return sqrt(pairwise_sum(scratch, n) / (double)(n - 1));
}

double eqtune_quantile_sorted(const double *s, size_t n, double q) {
  /* NumPy's "linear" method: virtual index (n − 1) q, and its _lerp (from the upper point when
   * the fraction is at least 1/2, for symmetry). */
  const double h = (double)(n - 1) * q;
  double lo_d = floor(h);
  size_t lo = (size_t)lo_d;
  if (lo >= n - 1) return s[n - 1];
  const double t = h - lo_d;
  const double a = s[lo], b = s[lo + 1], diff = b - a;
  return t >= 0.5 ? b - diff * (1.0 - t) : a + diff * t;
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double eqtune_statistic_value(const eqtune_statistic *s, const double *v, size_t n, double *scratch) {
  switch (s->kind) {
  case EQTUNE_STAT_MEAN: return eqtune_sample_mean(v, n);
  case EQTUNE_STAT_MAX: {
    double m = v[0];
    for (size_t i = 1; i < n; i++)
      if (v[i] > m) m = v[i];
    return m;
  }
  case EQTUNE_STAT_QUANTILE:
    memcpy(scratch, v, n * sizeof *v);
    qsort(scratch, n, sizeof *scratch, cmp_double);
    return eqtune_quantile_sorted(scratch, n, s->q);
  default: {
    const double mean = eqtune_sample_mean(v, n);
    return mean + s->k * eqtune_sample_std(v, n, scratch);
  }
  }
}

/* Average ranks (1-based) of v into rank; `index` scratch of n. */
static void ranks(const double *v, size_t n, double *rank, size_t *index) {
  /* insertion sort of indices: n is the sample count (tens to thousands), and qsort would need
   * the values through a global */
  for (size_t i = 0; i < n; i++) {
    size_t j = i;
    while (j > 0 && v[index[j - 1]] > v[i]) {
      index[j] = index[j - 1];
      j--;
    }
    index[j] = i;
  }
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j + 1 < n && v[index[j + 1]] == v[index[i]]) j++;
    const double r = 0.5 * (double)(i + j) + 1.0;
    for (size_t k = i; k <= j; k++) rank[index[k]] = r;
    i = j + 1;
  }
}

double eqtune_spearman(const double *a, const double *b, size_t n, double *scratch, size_t *index) {
  double *ra = scratch, *rb = scratch + n;
  if (n < 2) return NAN;
  ranks(a, n, ra, index);
  ranks(b, n, rb, index);
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; i++) {
    ma += ra[i];
    mb += rb[i];
  }
  ma /= (double)n;
  mb /= (double)n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; i++) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  if (!(saa > 0.0 && sbb > 0.0)) return NAN;
  return sab / sqrt(saa * sbb);
}

/* ---- samples ------------------------------------------------------------------------------- */

/* xoshiro256** seeded by splitmix64: fixed, portable, no global state */
typedef struct {
  uint64_t s[4];
} rng;

static uint64_t splitmix64(uint64_t *x) {
  uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
static uint64_t rng_next(rng *r) {
  uint64_t *s = r->s;
  const uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}
static double rng_unit(rng *r) { return (double)(rng_next(r) >> 11) * 0x1.0p-53; } /* [0, 1) */
static size_t rng_below(rng *r, size_t n) { /* uniform in [0, n), rejection against modulo bias */
  const uint64_t lim = UINT64_MAX - UINT64_MAX % (uint64_t)n;
  uint64_t x;
  do x = rng_next(r);
  while (x >= lim);
  return (size_t)(x % (uint64_t)n);
}

static double normal_cdf(double x) { return 0.5 * erfc(-x / sqrt(2.0)); }

/* The standard normal quantile: Acklam's rational approximation (relative error 1.15e-9),
 * polished by one Halley step on erfc to full double precision. */
static double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double plow = 0.02425;
  double x;
  if (p < plow) {
    const double q = sqrt(-2 * log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = sqrt(-2 * log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double e = normal_cdf(x) - p;
  const double u = e * 2.5066282746310002 * exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

eqtune_status eqtune_scatter_factors(const eqtune_scatter_spec *s, double *factors, eqtune_error *err) {
  const size_t n = s->samples, d = s->draw_count;
  if (n < 2) return eqtune_error_set(err, EQTUNE_EINVAL, "scatter: %zu samples, expected >= 2", n);
  size_t *perm = malloc(n * sizeof *perm);
  if (!perm) return eqtune_error_set(err, EQTUNE_ENOMEM, "scatter: out of memory");
  uint64_t seed = (uint64_t)s->seed;
  rng r;
  for (int k = 0; k < 4; k++) r.s[k] = splitmix64(&seed);
  /* the normal truncated at ±3σ: its quantile over [Φ(−3), Φ(3)] */
  const double p_lo = normal_cdf(-3.0), p_hi = normal_cdf(3.0);
  for (size_t j = 0; j < d; j++) {
    /* one stratum per sample in each draw (Latin hypercube): a random permutation of the
     * strata, then a uniform point inside each */
    for (size_t i = 0; i < n; i++) perm[i] = i;
    for (size_t i = n - 1; i > 0; i--) {
      const size_t k = rng_below(&r, i + 1), t = perm[i];
      perm[i] = perm[k];
      perm[k] = t;
    }
    const eqtune_scatter_draw *dr = &s->draws[j];
    for (size_t i = 0; i < n; i++) {
      const double u = ((double)perm[i] + rng_unit(&r)) / (double)n;
      double z;
      if (dr->distribution == EQTUNE_SCATTER_UNIFORM) {
        z = 2.0 * u - 1.0;
      } else {
        z = normal_quantile(p_lo + u * (p_hi - p_lo));
        if (z < -3.0) z = -3.0;
        if (z > 3.0) z = 3.0;
      }
      factors[i * d + j] = 1.0 + dr->relative * z;
    }
  }
  free(perm);
  return EQTUNE_OK;
}

void eqtune_scatter_apply(const eqtune_scatter_spec *s, const double *f, eqtune_vehicle *v,
                          eqtune_equipment *eq) {
  for (size_t k = 0; k < s->param_count; k++) {
    const eqtune_scatter_param *p = &s->params[k];
    double *x = eqtune_vehicle_field_of(v, eq, p->field, p->unit);
    *x *= f[p->draw];
  }
}

/* ---- evaluation ---------------------------------------------------------------------------- */

void eqtune_robust_result_destroy(eqtune_robust_result *r) {
  if (!r) return;
  if (r->cases)
    for (size_t c = 0; c < r->case_count; c++) free(r->cases[c].values);
  free(r->cases);
  free(r->factors);
  free(r);
}

typedef struct {
  const eqtune_robust_spec *spec;
  eqtune_design_fn design;
  void *user;
  const eqtune_objective_spec *comfort; /* NULL: envelope kinds only */
  eqtune_robust_result *r;
} job;

/* The values of task t in r: its case's nominal values or its sample's row. */
static double *task_values(const eqtune_robust_result *r, size_t t) {
  const size_t per = r->samples + 1, c = t / per, i = t % per;
  return i == 0 ? r->cases[c].nominal : &r->cases[c].values[(i - 1) * EQTUNE_OBJECTIVE_COUNT];
}

/* Task t: case t / (samples + 1); sample t % (samples + 1) − 1, or the nominal for 0. */
/* Case cs's vehicle into *v, its units into eq (writable), with the design applied (NULL: the
 * case as given): what every task of the case starts from, before the scatter. */
static void case_with_design(const eqtune_robust_case *cs, eqtune_design_fn design, void *user,
                             eqtune_vehicle *v, eqtune_equipment *eq) {
  *v = cs->vehicle;
  if (v->equipment_count) memcpy(eq, cs->vehicle.equipment, v->equipment_count * sizeof *eq);
  v->equipment = eq;
  if (design) design(user, v, eq);
}

static eqtune_status run_task(const job *jb, size_t t, eqtune_equipment *eq, eqtune_error *err) {
  const eqtune_robust_spec *sp = jb->spec;
  const size_t per = jb->r->samples + 1, c = t / per, i = t % per;
  eqtune_vehicle v;
  case_with_design(&sp->cases[c], jb->design, jb->user, &v, eq);
  if (i > 0) eqtune_scatter_apply(sp->scatter, &jb->r->factors[(i - 1) * jb->r->draw_count], &v, eq);
  eqtune_objective_evaluation ev;
  const eqtune_status st = eqtune_objective_evaluate_all(&v, sp->analysis, jb->comfort, &ev, NULL, 0, NULL, err);
  if (st != EQTUNE_OK) return st;
  double *out = task_values(jb->r, t);
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
    eqtune_objective_spec ks = *sp->objective;
    ks.kind = (eqtune_objective_kind)k;
    out[k] = eqtune_objective_value_of(&ks, &ev);
  }
  return EQTUNE_OK;
}

/* The tasks of this process as jobs of eqt_parallel_for: job j is task first + j·stride (all
 * tasks, or a share's); thread t's units are eq_all + t·ne. */
typedef struct {
  const job *jb;
  eqtune_equipment *eq_all;
  size_t ne, first, stride;
} task_loop;

static eqtune_status run_task_on(void *user, size_t j, size_t thread, eqtune_error *err) {
  const task_loop *tl = user;
  return run_task(tl->jb, tl->first + j * tl->stride, tl->eq_all + thread * tl->ne, err);
}

enum { SHARE_ROW = EQTUNE_OBJECTIVE_COUNT + 1 }; /* a task's values, then 1 if it failed */

/* The shares of every process into r (eqtune_robust_share): this one's tasks below own_fail
 * (its lowest failing task, SIZE_MAX for none) and the flag of own_fail, every other entry zero
 * bits; combined, the values of every task, and in *fail_task the lowest failing task of all
 * (SIZE_MAX for none): the tasks of a process below its failure have all run. */
static eqtune_status combine_shares(const eqtune_robust_share *sh, eqtune_robust_result *r, size_t tasks,
                                    size_t own_fail, size_t *fail_task, eqtune_error *err) {
  double *buf = calloc(tasks * SHARE_ROW, sizeof *buf); /* all-zero bits: +0.0 */
  if (!buf) return eqtune_error_set(err, EQTUNE_ENOMEM, "robust: out of memory");
  for (size_t t = sh->rank; t < tasks && t <= own_fail; t += sh->size) {
    if (t == own_fail) buf[t * SHARE_ROW + EQTUNE_OBJECTIVE_COUNT] = 1.0;
    else memcpy(&buf[t * SHARE_ROW], task_values(r, t), EQTUNE_OBJECTIVE_COUNT * sizeof *buf);
  }
  const eqtune_status st = sh->combine(sh->user, buf, tasks * SHARE_ROW, err);
  *fail_task = SIZE_MAX;
  for (size_t t = 0; st == EQTUNE_OK && t < tasks; t++) {
    if (buf[t * SHARE_ROW + EQTUNE_OBJECTIVE_COUNT] != 0.0) {
      *fail_task = t;
      break;
    }
    memcpy(task_values(r, t), &buf[t * SHARE_ROW], EQTUNE_OBJECTIVE_COUNT * sizeof *buf);
  }
  free(buf);
  return st;
}

/* Every task into r: here on nt threads, or this process' share and then the combination.
 * EQTUNE_OK; or the lowest failing task's status, its number in *fail_task and its error in
 * *fail_err (the same on every process: a task another process failed is run again here for
 * its message); or, *fail_task SIZE_MAX, the combination's failure in *err. */
static eqtune_status run_tasks(const job *jb, size_t tasks, size_t nt, size_t ne, size_t *fail_task,
                               eqtune_error *fail_err, eqtune_error *err) {
  const eqtune_robust_share *sh = jb->spec->share;
  const int shared = sh && sh->size > 1 && sh->combine;
  const size_t first = shared ? sh->rank : 0, stride = shared ? sh->size : 1;
  const size_t mine = first < tasks ? (tasks - first + stride - 1) / stride : 0;
  if (nt > mine) nt = mine > 0 ? mine : 1;
  eqtune_equipment *eq_all = malloc(nt * (ne ? ne : 1) * sizeof *eq_all);
  if (!eq_all) return eqtune_error_set(err, EQTUNE_ENOMEM, "robust: out of memory");
  task_loop tl = {jb, eq_all, ne ? ne : 1, first, stride};
  size_t failed_job = SIZE_MAX;
  eqtune_status st = eqt_parallel_for(mine, nt, run_task_on, &tl, &failed_job, fail_err);
  *fail_task = failed_job == SIZE_MAX ? SIZE_MAX : first + failed_job * stride;
  if (shared) {
    const size_t own_fail = *fail_task;
    const eqtune_status cst = combine_shares(sh, jb->r, tasks, own_fail, fail_task, err);
    if (cst != EQTUNE_OK) {
      *fail_task = SIZE_MAX;
      st = cst;
    } else if (*fail_task != SIZE_MAX && *fail_task != own_fail) {
      eqtune_error_clear(fail_err);
      st = run_task(jb, *fail_task, eq_all, fail_err);
      if (st == EQTUNE_OK) st = eqtune_error_set(fail_err, EQTUNE_EINVAL, "failed on another process");
    } else if (*fail_task == SIZE_MAX) {
      st = EQTUNE_OK;
    }
  }
  free(eq_all);
  return st;
}

eqtune_status eqtune_robust_evaluate(const eqtune_robust_spec *sp, eqtune_design_fn design, void *user,
                                     eqtune_robust_result **out, eqtune_error *err) {
  if (!sp || !out || !sp->cases || sp->case_count == 0 || !sp->analysis || !sp->objective)
    return eqtune_error_set(err, EQTUNE_EINVAL, "robust: NULL argument or no case");
  const eqtune_scatter_spec *sc = sp->scatter;
  const size_t n = sc ? sc->samples : 0, ne = sp->cases[0].vehicle.equipment_count;
  if (sc && (n < 2 || n > EQTUNE_SCATTER_MAX_SAMPLES))
    return eqtune_error_set(err, EQTUNE_EINVAL, "scatter.samples: found %zu, expected 2 to %d", n,
                            EQTUNE_SCATTER_MAX_SAMPLES);
  for (size_t c = 0; c < sp->case_count; c++)
    if (sp->cases[c].vehicle.equipment_count != ne)
      return eqtune_error_set(err, EQTUNE_EINVAL, "robust: the cases have different units");
  eqtune_robust_result *r = calloc(1, sizeof *r);
  if (!r) return eqtune_error_set(err, EQTUNE_ENOMEM, "robust: out of memory");
  r->case_count = sp->case_count;
  r->samples = n;
  r->draw_count = sc ? sc->draw_count : 0;
  r->cases = calloc(sp->case_count, sizeof *r->cases);
  eqtune_status st = r->cases ? EQTUNE_OK : EQTUNE_ENOMEM;
  if (st == EQTUNE_OK && sc) {
    r->factors = malloc((n * r->draw_count > 0 ? n * r->draw_count : 1) * sizeof *r->factors);
    st = r->factors ? EQTUNE_OK : EQTUNE_ENOMEM;
    for (size_t c = 0; st == EQTUNE_OK && c < sp->case_count; c++)
      if (!(r->cases[c].values = malloc(n * EQTUNE_OBJECTIVE_COUNT * sizeof *r->cases[c].values)))
        st = EQTUNE_ENOMEM;
  }
  if (st != EQTUNE_OK) {
    eqtune_robust_result_destroy(r);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "robust: out of memory");
  }
  if (sc && (st = eqtune_scatter_factors(sc, r->factors, err)) != EQTUNE_OK) {
    eqtune_robust_result_destroy(r);
    return st;
  }
  /* with the comfort pass, the mount strokes as well when a unit is elastic: stroke_max_mm is a
   * kind like the others (its value as eqtune_objective_evaluate gives it) */
  eqtune_objective_spec with_strokes = *sp->objective;
  for (size_t u = 0; u < sp->cases[0].vehicle.equipment_count; u++)
    if (sp->cases[0].vehicle.equipment[u].mount == EQTUNE_MOUNT_ELASTIC) with_strokes.strokes = 1;
  const eqtune_objective_spec *o = &with_strokes;
  job jb = {sp, design, user, (o->track && o->comfort) ? o : NULL, r};
  r->has_comfort = jb.comfort != NULL;

  const size_t tasks = sp->case_count * (n + 1);
  size_t nt = sp->threads > 1 ? (size_t)sp->threads : 1;
  if (nt > tasks) nt = tasks;
  /* the lowest failing task reports: the message does not depend on the scheduling */
  size_t fail_task = SIZE_MAX;
  eqtune_error fail_err;
  eqtune_error_clear(&fail_err);
  const eqtune_status fail_st = run_tasks(&jb, tasks, nt, ne, &fail_task, &fail_err, err);
  if (fail_st != EQTUNE_OK && fail_task == SIZE_MAX) {
    eqtune_robust_result_destroy(r);
    return fail_st;
  }
  if (fail_task != SIZE_MAX) {
    eqtune_robust_result_destroy(r);
    const size_t per = n + 1, c = fail_task / per, i = fail_task % per;
    if (i == 0)
      return eqtune_error_set(err, fail_st, "case \"%s\": %s", sp->cases[c].name, fail_err.msg);
    return eqtune_error_set(err, fail_st, "case \"%s\", sample %zu: %s", sp->cases[c].name, i - 1,
                            fail_err.msg);
  }

  /* the statistics, serially (cheap beside the evaluations) */
  double *col = malloc(2 * (n ? n : 1) * sizeof *col);
  if (!col) {
    eqtune_robust_result_destroy(r);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "robust: out of memory");
  }
  double worst = -INFINITY, wsum = 0.0, wtotal = 0.0;
  for (size_t c = 0; c < sp->case_count; c++) {
    eqtune_robust_case_result *cr = &r->cases[c];
    for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++) {
      if (!sc || isnan(cr->nominal[k])) {
        cr->robust[k] = cr->nominal[k];
        continue;
      }
      for (size_t i = 0; i < n; i++) col[i] = cr->values[i * EQTUNE_OBJECTIVE_COUNT + (size_t)k];
      cr->robust[k] = eqtune_statistic_value(&sp->statistic, col, n, col + n);
    }
    const double v = cr->robust[o->kind];
    if (v > worst || c == 0) worst = v;
    wsum += sp->cases[c].weight * v;
    wtotal += sp->cases[c].weight;
  }
  free(col);
  /* one case: its value itself (a weighted mean of one would round w·v / w) */
  r->value = sp->case_count == 1 ? r->cases[0].robust[o->kind] : sp->cases_mean ? wsum / wtotal : worst;
  *out = r;
  return EQTUNE_OK;
}

/* ---- the robust objective of a search ------------------------------------------------------- */

/* The design's values into a case: each field in which the design's vehicle differs from the
 * base (compared bit for bit) is a design variable's; the others keep the case's value. */
typedef struct {
  const eqtune_vehicle *base, *design;
} design_diff;

static void take_if_changed(void *to, const void *base, const void *design, size_t size) {
  if (memcmp(base, design, size) != 0) memcpy(to, design, size);
}

#define TAKE(to, b, d, field) take_if_changed(&(to)->field, &(b)->field, &(d)->field, sizeof (to)->field)

static void apply_design_diff(void *user, eqtune_vehicle *v, eqtune_equipment *eq) {
  const design_diff *dd = user;
  const eqtune_vehicle *b = dd->base, *d = dd->design;
  TAKE(v, b, d, body.length_m);
  TAKE(v, b, d, body.mass_kg);
  TAKE(v, b, d, body.bending_stiffness_Nm2);
  TAKE(v, b, d, body.damping_value);
  TAKE(v, b, d, bogies.positions_m);
  for (size_t u = 0; u < v->equipment_count; u++) {
    const eqtune_equipment *bu = &b->equipment[u], *du = &d->equipment[u];
    eqtune_equipment *to = &eq[u];
    TAKE(to, bu, du, mass_kg);
    TAKE(to, bu, du, position_m);
    TAKE(to, bu, du, mount);
    TAKE(to, bu, du, spring);
    TAKE(to, bu, du, frequency_Hz);
    TAKE(to, bu, du, stiffness_N_m);
    TAKE(to, bu, du, damper);
    TAKE(to, bu, du, damping_ratio);
    TAKE(to, bu, du, damping_Ns_m);
  }
}

eqtune_status eqtune_robust_evaluate_design(const eqtune_robust_objective *ro, const eqtune_vehicle *design,
                                            eqtune_robust_result **out, eqtune_error *err) {
  if (!ro || !ro->base || !design || design->equipment_count != ro->base->equipment_count)
    return eqtune_error_set(err, EQTUNE_EINVAL, "robust: the design's vehicle does not match the problem's");
  design_diff dd = {ro->base, design};
  return eqtune_robust_evaluate(&ro->spec, apply_design_diff, &dd, out, err);
}

void eqtune_robust_case_vehicle(const eqtune_robust_objective *ro, const eqtune_vehicle *design, size_t c,
                                eqtune_vehicle *vehicle, eqtune_equipment *equipment) {
  design_diff dd = {ro->base, design};
  case_with_design(&ro->spec.cases[c], apply_design_diff, &dd, vehicle, equipment);
}

double eqtune_robust_over_cases(const eqtune_robust_spec *sp, const eqtune_robust_result *r,
                                eqtune_objective_kind kind) {
  /* one case: its value itself (a weighted mean of one would round w·v / w) */
  if (r->case_count == 1) return r->cases[0].robust[kind];
  double worst = -INFINITY, wsum = 0.0, wtotal = 0.0;
  for (size_t c = 0; c < r->case_count; c++) {
    const double v = r->cases[c].robust[kind];
    if (isnan(v)) return NAN;
    if (v > worst) worst = v;
    wsum += sp->cases[c].weight * v;
    wtotal += sp->cases[c].weight;
  }
  return sp->cases_mean ? wsum / wtotal : worst;
}

eqtune_status eqtune_objective_robust(const eqtune_robust_objective *ro, const eqtune_vehicle *design,
                                      eqtune_objective_evaluation *ev, eqtune_error *err) {
  if (!ro) return EQTUNE_OK;
  eqtune_robust_result *r = NULL;
  const eqtune_status st = eqtune_robust_evaluate_design(ro, design, &r, err);
  if (st != EQTUNE_OK) return st;
  for (int k = 0; k < EQTUNE_OBJECTIVE_COUNT; k++)
    ev->robust[k] = eqtune_robust_over_cases(&ro->spec, r, (eqtune_objective_kind)k);
  ev->has_robust = 1;
  eqtune_robust_result_destroy(r);
  return EQTUNE_OK;
}
