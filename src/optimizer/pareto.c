/* Pareto fronts (eqtune/optimizer.h, "Pareto fronts"): dominance, exact hypervolume in 1-3 objectives, the archive,
 * and the front search on the engine of search_internal.h. */
#include "eqtune/optimizer.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* The front's extremes: coordinate scans after the multistart (es_scan), this many values per
 * variable and local searches of this many evaluations (tried: 6, 8, 12 values, 10 and 20
 * evaluations, docs/search.md) */
#define ES_EXTREME_SCAN_LEVELS 8
#define ES_EXTREME_SCAN_LOCAL 10

int eqtune_pareto_dominates(size_t m, const double *a, const double *b) {
  int strict = 0;
  for (size_t k = 0; k < m; k++) {
    if (!(a[k] <= b[k])) return 0; /* NaN: false */
    if (a[k] < b[k]) strict = 1;
  }
  return strict;
}

static int has_nan(size_t m, const double *f) {
  for (size_t k = 0; k < m; k++)
    if (isnan(f[k])) return 1;
  return 0;
}

size_t eqtune_pareto_filter(size_t count, size_t m, const double *f, int *keep) {
  size_t kept = 0;
  for (size_t i = 0; i < count; i++) {
    int k = !has_nan(m, f + i * m);
    for (size_t j = 0; j < count && k; j++) {
      if (j == i) continue;
      if (eqtune_pareto_dominates(m, f + j * m, f + i * m)) k = 0;
      else if (j < i && memcmp(f + j * m, f + i * m, m * sizeof *f) == 0) k = 0;
    }
    keep[i] = k;
    kept += (size_t)k;
  }
  return kept;
}

/* ---- hypervolume ---------------------------------------------------------------------------- */

typedef struct {
  double a, b;
} pair;

static int cmp_pair(const void *p, const void *q) {
  const pair *x = p, *y = q;
  if (x->a < y->a) return -1;
  if (x->a > y->a) return 1;
  return (x->b > y->b) - (x->b < y->b);
}

/* 2-D: points sorted by the first objective; each adds the strip below the lowest second
 * objective so far. */
static double hv2(pair *p, size_t count, double r0, double r1) {
  qsort(p, count, sizeof *p, cmp_pair);
  double hv = 0.0, low = r1;
  for (size_t i = 0; i < count; i++) {
    if (p[i].b < low) {
      hv += (r0 - p[i].a) * (low - p[i].b);
      low = p[i].b;
    }
  }
  return hv;
}

typedef struct {
  double f[3];
} triple;

static int cmp_third(const void *p, const void *q) {
  const triple *x = p, *y = q;
  return (x->f[2] > y->f[2]) - (x->f[2] < y->f[2]);
}

eqtune_status eqtune_hypervolume(size_t count, size_t m, const double *f, const double *ref,
                                 double *hv, eqtune_error *err) {
  if (m == 0 || m > 3)
    return eqtune_error_set(err, EQTUNE_EINVAL,
                            "hypervolume: %zu objectives; exact only for 1 to 3 (no approximation)", m);
  if (count > 0 && (!f || !ref)) return eqtune_error_set(err, EQTUNE_EINVAL, "hypervolume: NULL argument");
  /* the points strictly better than ref in every objective */
  size_t n = 0;
  triple *t = malloc((count ? count : 1) * sizeof *t);
  pair *p = malloc((count ? count : 1) * sizeof *p);
  if (!t || !p) {
    free(t);
    free(p);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "hypervolume: out of memory");
  }
  for (size_t i = 0; i < count; i++) {
    int in = 1;
    for (size_t k = 0; k < m; k++) in &= f[i * m + k] < ref[k];
    if (!in) continue;
    for (size_t k = 0; k < 3; k++) t[n].f[k] = k < m ? f[i * m + k] : 0.0;
    n++;
  }
  double v = 0.0;
  if (m == 1) {
    double lo = ref[0];
    for (size_t i = 0; i < n; i++) lo = fmin(lo, t[i].f[0]);
    v = ref[0] - lo;
  } else if (m == 2) {
    for (size_t i = 0; i < n; i++) p[i] = (pair){t[i].f[0], t[i].f[1]};
    v = hv2(p, n, ref[0], ref[1]);
  } else {
    /* slabs [f3_k, f3_{k+1}) along the third objective: the 2-D volume of the points at or
     * below the slab's lower face */
    qsort(t, n, sizeof *t, cmp_third);
    for (size_t k = 0; k < n; k++) {
      const double top = k + 1 < n ? t[k + 1].f[2] : ref[2];
      if (!(top > t[k].f[2])) continue;
      for (size_t i = 0; i <= k; i++) p[i] = (pair){t[i].f[0], t[i].f[1]};
      v += (top - t[k].f[2]) * hv2(p, k + 1, ref[0], ref[1]);
    }
  }
  free(t);
  free(p);
  *hv = v;
  return EQTUNE_OK;
}

/* ---- the archive ---------------------------------------------------------------------------- */

struct eqtune_pareto_archive {
  size_t dim, m, count, cap;
  double *x, *f; /* [cap * dim], [cap * m] */
  size_t *tag;
};

eqtune_status eqtune_pareto_archive_create(size_t dimension, size_t m, eqtune_pareto_archive **out,
                                           eqtune_error *err) {
  *out = NULL;
  if (m < 1 || m > 8) return eqtune_error_set(err, EQTUNE_EINVAL, "pareto archive: %zu objectives, expected 1 to 8", m);
  eqtune_pareto_archive *a = calloc(1, sizeof *a);
  if (!a) return eqtune_error_set(err, EQTUNE_ENOMEM, "pareto archive: out of memory");
  a->dim = dimension;
  a->m = m;
  *out = a;
  return EQTUNE_OK;
}

void eqtune_pareto_archive_destroy(eqtune_pareto_archive *a) {
  if (!a) return;
  free(a->x);
  free(a->f);
  free(a->tag);
  free(a);
}

static int lex_less(size_t m, const double *a, const double *b) {
  for (size_t k = 0; k < m; k++) {
    if (a[k] < b[k]) return 1;
    if (a[k] > b[k]) return 0;
  }
  return 0;
}

eqtune_status eqtune_pareto_archive_offer(eqtune_pareto_archive *a, const double *x,
                                          const double *f, size_t tag, int *added,
                                          eqtune_error *err) {
  if (added) *added = 0;
  const size_t m = a->m, dim = a->dim;
  if (has_nan(m, f)) return EQTUNE_OK;
  for (size_t i = 0; i < a->count; i++) {
    const double *g = a->f + i * m;
    if (eqtune_pareto_dominates(m, g, f) || memcmp(g, f, m * sizeof *f) == 0) return EQTUNE_OK;
  }
  if (a->count == a->cap) {
    const size_t cap = a->cap ? 2 * a->cap : 32;
    double *nx = malloc(cap * (dim ? dim : 1) * sizeof *nx);
    double *nf = malloc(cap * m * sizeof *nf);
    size_t *nt = malloc(cap * sizeof *nt);
    if (!nx || !nf || !nt) {
      free(nx);
      free(nf);
      free(nt);
      return eqtune_error_set(err, EQTUNE_ENOMEM, "pareto archive: out of memory");
    }
    if (a->count) {
      memcpy(nx, a->x, a->count * dim * sizeof *nx);
      memcpy(nf, a->f, a->count * m * sizeof *nf);
      memcpy(nt, a->tag, a->count * sizeof *nt);
    }
    free(a->x);
    free(a->f);
    free(a->tag);
    a->x = nx;
    a->f = nf;
    a->tag = nt;
    a->cap = cap;
  }
  /* drop the members f dominates, keeping the order */
  size_t w = 0;
  for (size_t i = 0; i < a->count; i++) {
    if (eqtune_pareto_dominates(m, f, a->f + i * m)) continue;
    if (w != i) {
      memmove(a->x + w * dim, a->x + i * dim, dim * sizeof *a->x);
      memmove(a->f + w * m, a->f + i * m, m * sizeof *a->f);
      a->tag[w] = a->tag[i];
    }
    w++;
  }
  a->count = w;
  /* insert in lexicographic order */
  size_t pos = a->count;
  while (pos > 0 && lex_less(m, f, a->f + (pos - 1) * m)) pos--;
  memmove(a->x + (pos + 1) * dim, a->x + pos * dim, (a->count - pos) * dim * sizeof *a->x);
  memmove(a->f + (pos + 1) * m, a->f + pos * m, (a->count - pos) * m * sizeof *a->f);
  memmove(a->tag + pos + 1, a->tag + pos, (a->count - pos) * sizeof *a->tag);
  if (dim) memcpy(a->x + pos * dim, x, dim * sizeof *x);
  memcpy(a->f + pos * m, f, m * sizeof *f);
  a->tag[pos] = tag;
  a->count++;
  if (added) *added = 1;
  return EQTUNE_OK;
}

size_t eqtune_pareto_archive_count(const eqtune_pareto_archive *a) { return a ? a->count : 0; }
const double *eqtune_pareto_archive_x(const eqtune_pareto_archive *a, size_t i) { return a->x + i * a->dim; }
const double *eqtune_pareto_archive_f(const eqtune_pareto_archive *a, size_t i) { return a->f + i * a->m; }
size_t eqtune_pareto_archive_tag(const eqtune_pareto_archive *a, size_t i) { return a->tag[i]; }

/* ---- the front search ----------------------------------------------------------------------- */

eqtune_pareto_settings eqtune_pareto_settings_default(void) {
  eqtune_pareto_settings s;
  memset(&s, 0, sizeof s);
  s.search = eqtune_optimizer_settings_default();
  s.objectives[0] = EQTUNE_OBJECTIVE_PEAK1;
  s.objectives[1] = EQTUNE_OBJECTIVE_PEAK2;
  s.reference[0] = s.reference[1] = NAN;
  return s;
}

typedef struct {
  es_main *m;
  const eqtune_pareto_settings *set;
  eqtune_objective_spec spec[2];
  eqtune_pareto_archive *arch;
  size_t feasible;
  eqtune_status status;
  eqtune_error *err;
} front_ctx;

static int front_on_record(void *user, size_t index) {
  front_ctx *c = user;
  const es_eval *ev = &c->m->arch.ev[index];
  if (ev->layout_ok) {
    c->feasible++;
    const double f[2] = {eqtune_objective_value_of(&c->spec[0], &ev->o),
                         eqtune_objective_value_of(&c->spec[1], &ev->o)};
    eqtune_status st = eqtune_pareto_archive_offer(c->arch, es_x(&c->m->arch, index), f, index, NULL, c->err);
    if (st != EQTUNE_OK) {
      c->status = st;
      return 1;
    }
  }
  if (c->set->search.progress)
    return c->set->search.progress(c->set->search.progress_user, c->m->arch.count,
                                   (double)eqtune_pareto_archive_count(c->arch));
  return 0;
}

/* A gap between neighbours on the front, keyed by the archive indices of its two ends. */
typedef struct {
  size_t a, b;
  unsigned attempts;
} gap_try;

void eqtune_pareto_front_free(eqtune_pareto_front *f) {
  if (!f) return;
  for (size_t i = 0; i < f->count; i++) free(f->points[i].x);
  free(f->points);
  free(f->cloud_f);
  memset(f, 0, sizeof *f);
}

/* ---- the front search, in stages ------------------------------------------------------------ */

/* What the stages of the front search share. */
typedef struct {
  es_main *m;
  const es_problem *pb;
  front_ctx *fc;
  es_scalar s[2];  /* each objective alone (the extremes) */
  size_t n, total; /* variables; the whole budget */
  double *x;       /* [n] */
  double *x0s, *steps; /* [ES_BATCH * n]: the gap searches' starts and steps */
  size_t *optima;      /* [ES_PARETO_OPTIMA] */
  gap_try *tries;      /* the gaps tried, by the tags of their two ends */
  size_t n_tries, cap_tries;
  size_t ext_used[2], gap_jobs, gap_used, knee_used;
} pareto_ctx;

#define ES_PARETO_OPTIMA 256

static size_t p_left(const pareto_ctx *c) { return c->m->budget > c->m->evaluations ? c->m->budget - c->m->evaluations : 0; }
static int p_stopped(const pareto_ctx *c) { return c->m->stopped || c->m->interrupted || c->fc->status != EQTUNE_OK; }

/* 1. The extremes: each objective alone, the multistart, then coordinate scans from its best
 * when the share is more than twice their cost: an extreme often lies on a bound or in another
 * basin of one variable, which Latin-hypercube starts reach late (measured, docs/search.md: the
 * 2-variable comfort front at 1000 evaluations 0.945 -> 1.009 of a 1681-point grid's
 * hypervolume, paper-pareto-4var seeds 1-4 at 3000 on average 1.113 -> 1.172 of a 24 336-point
 * grid's), then a COBYLA polish. */
static eqtune_status pareto_extreme(pareto_ctx *c, int k, eqtune_error *err) {
  es_main *m = c->m;
  const size_t n = c->n, before = m->evaluations;
  size_t n_opt = 0;
  es_multistart_report rep;
  const size_t scan_cost = n > 1 ? ES_EXTREME_SCAN_LEVELS * n + ES_BATCH * ES_EXTREME_SCAN_LOCAL : 0;
  const size_t share = c->total / 5;
  const int with_scan = scan_cost > 0 && share > 2 * scan_cost;
  const size_t ms_budget = with_scan ? share - scan_cost : share;
  eqtune_status st = es_multistart(m, &c->s[k], ms_budget, ES_JOB_COBYLA, c->optima, ES_PARETO_OPTIMA, &n_opt, &rep, err);
  if (st != EQTUNE_OK || c->fc->status != EQTUNE_OK) return st;
  size_t b = n_opt > 0 ? c->optima[0] : SIZE_MAX;
  if (with_scan && b != SIZE_MAX && !p_stopped(c)) {
    size_t used = 0;
    st = es_scan(m, &c->s[k], &b, ES_EXTREME_SCAN_LEVELS, ES_EXTREME_SCAN_LOCAL, ES_JOB_COBYLA, &used, err);
    if (st != EQTUNE_OK || c->fc->status != EQTUNE_OK) return st;
  }
  if (b != SIZE_MAX && !p_stopped(c)) {
    memcpy(c->x, es_x(&m->arch, b), n * sizeof *c->x);
    es_job jp = {.kind = ES_JOB_COBYLA, .scal = c->s[k], .x0 = c->x, .step_frac = 0.01, .budget = 10 * n + 10,
                 .xtol_rel = 1e-8};
    if ((st = es_run_jobs(m, &jp, 1, err)) != EQTUNE_OK) return st;
  }
  c->ext_used[k] = m->evaluations - before;
  return EQTUNE_OK;
}

/* The Chebyshev scalarisation from the ideal point (z0, z1) with weights (w0, w1). */
static es_scalar chebyshev(const front_ctx *fc, double z0, double z1, double w0, double w1) {
  es_scalar s;
  memset(&s, 0, sizeof s);
  s.kind = ES_SCALAR_CHEBYSHEV;
  s.f[0] = fc->spec[0];
  s.f[1] = fc->spec[1];
  s.z[0] = z0;
  s.z[1] = z1;
  s.w[0] = w0;
  s.w[1] = w1;
  s.rho = 0.01;
  return s;
}

/* How often the gap between the front members tagged ta and tb was tried. */
static unsigned gap_attempts(const pareto_ctx *c, size_t ta, size_t tb) {
  unsigned att = 0;
  for (size_t t = 0; t < c->n_tries; t++)
    if (c->tries[t].a == ta && c->tries[t].b == tb) att = c->tries[t].attempts;
  return att;
}

/* The (up to ES_BATCH) largest normalised gaps of the front (R0, R1 its extent), the less tried
 * first: their lower members' indices into pick, best first; returns how many. */
static size_t pick_gaps(const pareto_ctx *c, double R0, double R1, size_t *pick) {
  const eqtune_pareto_archive *arch = c->fc->arch;
  const size_t F = eqtune_pareto_archive_count(arch);
  size_t take = 0;
  double score[ES_BATCH];
  for (size_t g = 0; g + 1 < F; g++) {
    const double *A = eqtune_pareto_archive_f(arch, g), *B = eqtune_pareto_archive_f(arch, g + 1);
    const unsigned att = gap_attempts(c, eqtune_pareto_archive_tag(arch, g), eqtune_pareto_archive_tag(arch, g + 1));
    const double sc = (B[0] - A[0]) / R0 * ((A[1] - B[1]) / R1) / (1.0 + (double)att * att);
    if (!(sc > 1e-12)) continue;
    /* insert into the top ES_BATCH (ties: the lower gap first) */
    size_t p = take < ES_BATCH ? take++ : ES_BATCH;
    if (p == ES_BATCH) {
      if (!(sc > score[ES_BATCH - 1])) continue;
      p = ES_BATCH - 1;
    }
    while (p > 0 && sc > score[p - 1]) {
      score[p] = score[p - 1];
      pick[p] = pick[p - 1];
      p--;
    }
    score[p] = sc;
    pick[p] = g;
  }
  return take;
}

/* The job aimed at the gap above front member g, its k-th in the batch: first from the midpoint
 * of the two ends' designs, then from each end in turn. 0 when out of memory. */
static int gap_job(pareto_ctx *c, size_t g, size_t k, size_t share, es_job *j) {
  const eqtune_pareto_archive *arch = c->fc->arch;
  const size_t n = c->n;
  const double *A = eqtune_pareto_archive_f(arch, g), *B = eqtune_pareto_archive_f(arch, g + 1);
  const double *xa = eqtune_pareto_archive_x(arch, g), *xb = eqtune_pareto_archive_x(arch, g + 1);
  const size_t ta = eqtune_pareto_archive_tag(arch, g), tb = eqtune_pareto_archive_tag(arch, g + 1);
  size_t t = 0;
  while (t < c->n_tries && !(c->tries[t].a == ta && c->tries[t].b == tb)) t++;
  if (t == c->n_tries) {
    if (c->n_tries == c->cap_tries) {
      const size_t c2 = c->cap_tries ? 2 * c->cap_tries : 64;
      gap_try *nt = realloc(c->tries, c2 * sizeof *nt);
      if (!nt) return 0;
      c->tries = nt;
      c->cap_tries = c2;
    }
    c->tries[c->n_tries++] = (gap_try){ta, tb, 0};
  }
  const unsigned att = c->tries[t].attempts++;
  memset(j, 0, sizeof *j);
  j->kind = ES_JOB_COBYLA;
  j->scal = chebyshev(c->fc, A[0], B[1], 1.0 / (B[0] - A[0]), 1.0 / (A[1] - B[1]));
  double *x0 = c->x0s + k * n, *st0 = c->steps + k * n;
  for (size_t i = 0; i < n; i++) {
    const double r = c->pb->ub[i] - c->pb->lb[i];
    x0[i] = att == 0 ? 0.5 * (xa[i] + xb[i]) : (att % 2 ? xa[i] : xb[i]);
    st0[i] = fmax(0.5 * fabs(xa[i] - xb[i]), 0.01 * r);
    if (att > 0) st0[i] = fmax(st0[i], 0.05 * r);
  }
  j->x0 = x0;
  j->step = st0;
  j->budget = share;
  j->xtol_rel = 1e-6;
  return 1;
}

/* 2. Gap filling: batches of Chebyshev sub-searches aimed at the largest normalised gaps, while
 * more than the knee's reserve is left. */
static eqtune_status pareto_gaps(pareto_ctx *c, eqtune_error *err) {
  es_main *m = c->m;
  const size_t n = c->n;
  const size_t knee_reserve = c->total / 20 < 20 * n ? c->total / 20 : 20 * n;
  const size_t job_budget = 15 * n + 10;
  while (!p_stopped(c) && p_left(c) > knee_reserve + n + 2) {
    const eqtune_pareto_archive *arch = c->fc->arch;
    const size_t F = eqtune_pareto_archive_count(arch);
    if (F < 2) break;
    const double *fa = eqtune_pareto_archive_f(arch, 0), *fz = eqtune_pareto_archive_f(arch, F - 1);
    const double R0 = fz[0] - fa[0], R1 = fa[1] - fz[1];
    if (!(R0 > 0) || !(R1 > 0)) break;
    size_t pick[ES_BATCH];
    const size_t take = pick_gaps(c, R0, R1, pick);
    if (take == 0) break;
    size_t share = (p_left(c) - knee_reserve) / take;
    if (share > job_budget) share = job_budget;
    if (share < n + 2) break;
    es_job jobs[ES_BATCH];
    for (size_t k = 0; k < take; k++)
      if (!gap_job(c, pick[k], k, share, &jobs[k])) return eqtune_error_set(err, EQTUNE_ENOMEM, "pareto: out of memory");
    const size_t before = m->evaluations;
    eqtune_status st = es_run_jobs(m, jobs, take, err);
    if (st != EQTUNE_OK || c->fc->status != EQTUNE_OK) return st;
    c->gap_used += m->evaluations - before;
    c->gap_jobs += take;
    if (m->evaluations == before) break; /* everything came from the cache: nothing more to learn */
  }
  return EQTUNE_OK;
}

/* 3. The knee: the member nearest the ideal point (normalised), polished with what is left. */
static eqtune_status pareto_knee(pareto_ctx *c, eqtune_error *err) {
  const eqtune_pareto_archive *arch = c->fc->arch;
  if (p_stopped(c) || p_left(c) == 0 || eqtune_pareto_archive_count(arch) < 2) return EQTUNE_OK;
  const size_t F = eqtune_pareto_archive_count(arch);
  const double *fa = eqtune_pareto_archive_f(arch, 0), *fz = eqtune_pareto_archive_f(arch, F - 1);
  const double R0 = fz[0] - fa[0], R1 = fa[1] - fz[1];
  if (!(R0 > 0 && R1 > 0)) return EQTUNE_OK;
  /* the members are stored one after the other: the archive's f is the front's f[F][2] */
  const size_t knee = eqtune_pareto_knee(F, fa, NULL);
  memcpy(c->x, eqtune_pareto_archive_x(arch, knee), c->n * sizeof *c->x);
  es_job jk;
  memset(&jk, 0, sizeof jk);
  jk.kind = ES_JOB_COBYLA;
  jk.scal = chebyshev(c->fc, fa[0], fz[1], 1.0 / R0, 1.0 / R1);
  jk.x0 = c->x;
  jk.step_frac = 0.02;
  jk.budget = p_left(c);
  jk.xtol_rel = 1e-8;
  const size_t before = c->m->evaluations;
  eqtune_status st = es_run_jobs(c->m, &jk, 1, err);
  c->knee_used = c->m->evaluations - before;
  return st;
}

/* The front from the archive: its members, the cloud of every feasible evaluation of the main
 * archive (workers' evaluations are merged into it in job order, so it is the same for any thread
 * count), the reference point and the hypervolume. */
static eqtune_status pareto_result(const pareto_ctx *c, const eqtune_pareto_settings *set, eqtune_pareto_front *out,
                                   eqtune_error *err) {
  const es_main *m = c->m;
  const front_ctx *fc = c->fc;
  const size_t n = c->n, F = eqtune_pareto_archive_count(fc->arch);
  out->dimension = n;
  out->evaluations = m->evaluations;
  out->feasible_evaluations = fc->feasible;
  out->interrupted = m->interrupted;
  out->points = calloc(F ? F : 1, sizeof *out->points);
  double *fs = malloc((F ? F : 1) * 2 * sizeof *fs);
  out->cloud_f = malloc((m->arch.count ? m->arch.count : 1) * 2 * sizeof *out->cloud_f);
  if (!out->points || !fs || !out->cloud_f) goto oom;
  double worst[2] = {-INFINITY, -INFINITY};
  for (size_t i = 0; i < F; i++) {
    eqtune_pareto_point *p = &out->points[i];
    p->x = malloc((n ? n : 1) * sizeof *p->x);
    if (!p->x) goto oom;
    out->count++;
    if (n) memcpy(p->x, eqtune_pareto_archive_x(fc->arch, i), n * sizeof *p->x);
    memcpy(p->f, eqtune_pareto_archive_f(fc->arch, i), sizeof p->f);
    p->result = m->arch.ev[eqtune_pareto_archive_tag(fc->arch, i)].o.envelope;
    fs[2 * i] = p->f[0];
    fs[2 * i + 1] = p->f[1];
    worst[0] = fmax(worst[0], p->f[0]);
    worst[1] = fmax(worst[1], p->f[1]);
  }
  for (size_t i = 0; i < m->arch.count; i++) {
    const es_eval *ev = &m->arch.ev[i];
    if (!ev->layout_ok) continue;
    const double f0 = eqtune_objective_value_of(&fc->spec[0], &ev->o), f1 = eqtune_objective_value_of(&fc->spec[1], &ev->o);
    if (!isfinite(f0) || !isfinite(f1)) continue;
    out->cloud_f[2 * out->cloud_count] = f0;
    out->cloud_f[2 * out->cloud_count + 1] = f1;
    out->cloud_count++;
  }
  for (int k = 0; k < 2; k++)
    out->reference[k] = isnan(set->reference[k]) ? (F ? worst[k] + 0.05 * fabs(worst[k]) : NAN) : set->reference[k];
  out->hypervolume = 0.0;
  eqtune_status st = F > 0 ? eqtune_hypervolume(F, 2, fs, out->reference, &out->hypervolume, err) : EQTUNE_OK;
  free(fs);
  if (st != EQTUNE_OK) return st;
  snprintf(out->stages, sizeof out->stages,
           "extremes %s %zu + %s %zu evaluations (multistart, coordinate scans); %zu Chebyshev gap searches, "
           "%zu evaluations; knee polish %zu evaluations",
           eqtune_objective_kind_name(set->objectives[0]), c->ext_used[0],
           eqtune_objective_kind_name(set->objectives[1]), c->ext_used[1], c->gap_jobs, c->gap_used, c->knee_used);
  return EQTUNE_OK;
oom:
  free(fs);
  return eqtune_error_set(err, EQTUNE_ENOMEM, "pareto: out of memory");
}

/* The settings checked before anything is allocated. */
static eqtune_status pareto_check(const eqtune_design *d, const eqtune_analysis *an,
                                  const eqtune_pareto_settings *set, eqtune_pareto_front *out, eqtune_error *err) {
  if (!out) return eqtune_error_set(err, EQTUNE_EINVAL, "pareto: NULL argument");
  memset(out, 0, sizeof *out);
  if (!set) return eqtune_error_set(err, EQTUNE_EINVAL, "pareto: NULL argument");
  if (set->search.max_evaluations <= 0)
    return eqtune_error_set(err, EQTUNE_EINVAL, "optimize.algorithm.max_evaluations: found %ld, expected > 0",
                            set->search.max_evaluations);
  for (int k = 0; k < 2; k++)
    if ((int)set->objectives[k] < 0 || set->objectives[k] >= EQTUNE_OBJECTIVE_COUNT)
      return eqtune_error_set(err, EQTUNE_EINVAL, "pareto: objective %d: unknown kind %d", k + 1, (int)set->objectives[k]);
  if (set->objectives[0] == set->objectives[1])
    return eqtune_error_set(err, EQTUNE_EINVAL, "pareto: both objectives are %s; expected two different kinds",
                            eqtune_objective_kind_name(set->objectives[0]));
  if (!d || !an) return eqtune_error_set(err, EQTUNE_EINVAL, "pareto: NULL argument");
  return EQTUNE_OK;
}

/* The start design, then the stages: the extremes, the gaps, the knee; then the front. */
static eqtune_status pareto_stages(pareto_ctx *c, const eqtune_design *d, const eqtune_pareto_settings *set,
                                   eqtune_pareto_front *out, eqtune_error *err) {
  eqtune_design_start(d, c->x);
  es_job j0 = {.kind = ES_JOB_EVAL, .scal = c->s[0], .x0 = c->x, .budget = 1};
  eqtune_status st = es_run_jobs(c->m, &j0, 1, err);
  if (st != EQTUNE_OK || c->fc->status != EQTUNE_OK) return st != EQTUNE_OK ? st : c->fc->status;
  c->total = c->m->budget;
  if (c->n > 0) {
    for (int k = 0; k < 2 && !p_stopped(c); k++)
      if ((st = pareto_extreme(c, k, err)) != EQTUNE_OK || c->fc->status != EQTUNE_OK) goto end;
    if ((st = pareto_gaps(c, err)) != EQTUNE_OK || c->fc->status != EQTUNE_OK) goto end;
    if ((st = pareto_knee(c, err)) != EQTUNE_OK) goto end;
  }
end:
  if (st != EQTUNE_OK) return st;
  if (c->fc->status != EQTUNE_OK) return c->fc->status;
  return pareto_result(c, set, out, err);
}

eqtune_status eqtune_pareto_search(const eqtune_design *d, const eqtune_analysis *an,
                                   const eqtune_pareto_settings *set, eqtune_pareto_front *out,
                                   eqtune_error *err) {
  eqtune_status st = pareto_check(d, an, set, out, err);
  if (st != EQTUNE_OK) return st;
  es_problem pb;
  es_main m;
  if ((st = es_problem_init(&pb, d, an, &set->search.constraints, err)) != EQTUNE_OK) return st;
  pb.seed = set->search.seed;
  pb.threads = set->search.threads > 0 ? set->search.threads : 1;
  pb.stop_flag = set->search.stop;
  pb.robust = set->search.objective.robust; /* robust */
  if (set->search.max_time_s > 0) pb.deadline = es_now() + set->search.max_time_s;
  es_main_init(&m, &pb, es_clamp_budget(set->search.max_evaluations), err);
  const size_t n = pb.n;
  front_ctx fc = {&m, set, {{0}}, NULL, 0, EQTUNE_OK, err};
  for (int k = 0; k < 2; k++) {
    fc.spec[k].kind = set->objectives[k];
    fc.spec[k].weights[0] = set->search.objective.weights[0];
    fc.spec[k].weights[1] = set->search.objective.weights[1];
    fc.spec[k].track = set->search.objective.track; /* a comfort kind's settings */
    fc.spec[k].comfort = set->search.objective.comfort;
    fc.spec[k].strokes = set->search.objective.strokes;
    if (es_needs_comfort(fc.spec[k].kind)) pb.comfort = &fc.spec[k];
  }
  if (!pb.comfort && !isnan(set->search.constraints.max_mount_stroke_mm))
    pb.comfort = &set->search.constraints.stroke_settings;
  pareto_ctx c = {.m = &m, .pb = &pb, .fc = &fc, .n = n};
  for (int k = 0; k < 2; k++) {
    c.s[k].kind = ES_SCALAR_OBJECTIVE;
    c.s[k].f[0] = fc.spec[k];
  }
  c.x = malloc((n ? n : 1) * sizeof *c.x);
  c.x0s = malloc(ES_BATCH * (n ? n : 1) * sizeof *c.x0s);
  c.steps = malloc(ES_BATCH * (n ? n : 1) * sizeof *c.steps);
  c.optima = malloc(ES_PARETO_OPTIMA * sizeof *c.optima);
  if (!c.x || !c.x0s || !c.steps || !c.optima) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "pareto: out of memory");
  } else if ((st = eqtune_pareto_archive_create(n, 2, &fc.arch, err)) == EQTUNE_OK) {
    m.on_record = front_on_record;
    m.user = &fc;
    st = pareto_stages(&c, d, set, out, err);
  }
  if (st != EQTUNE_OK) eqtune_pareto_front_free(out);
  eqtune_pareto_archive_destroy(fc.arch);
  free(c.tries);
  free(c.x);
  free(c.x0s);
  free(c.steps);
  free(c.optima);
  es_main_free(&m);
  es_problem_free(&pb);
  return st;
}

/* ---- a front for people ------------------------------------------------------------------ */

/* The best value and the range of each objective over the used points; 0 when none is used. */
static size_t used_ranges(size_t count, const double *f, const int *use, double lo[2], double range[2]) {
  size_t used = 0;
  lo[0] = lo[1] = INFINITY;
  double hi[2] = {-INFINITY, -INFINITY};
  for (size_t i = 0; i < count; i++) {
    if (use && !use[i]) continue;
    used++;
    for (int k = 0; k < 2; k++) {
      lo[k] = fmin(lo[k], f[2 * i + k]);
      hi[k] = fmax(hi[k], f[2 * i + k]);
    }
  }
  for (int k = 0; k < 2; k++) range[k] = used ? hi[k] - lo[k] : 0.0;
  return used;
}

size_t eqtune_pareto_knee(size_t count, const double *f, const int *use) {
  double lo[2], range[2];
  if (used_ranges(count, f, use, lo, range) == 0) return (size_t)-1;
  size_t knee = (size_t)-1;
  double best = INFINITY;
  for (size_t i = 0; i < count; i++) {
    if (use && !use[i]) continue;
    double d = 0.0;
    for (int k = 0; k < 2; k++)
      if (range[k] > 0) d = fmax(d, (f[2 * i + k] - lo[k]) / range[k]);
    if (knee == (size_t)-1 || d < best) {
      best = d;
      knee = i;
    }
  }
  return knee;
}

size_t eqtune_pareto_spread(size_t count, const double *f, const int *use, size_t max_shown,
                            int *shown) {
  for (size_t i = 0; i < count; i++) shown[i] = 0;
  double lo[2], range[2];
  const size_t used = used_ranges(count, f, use, lo, range);
  if (used == 0 || max_shown == 0) return 0;
  if (used <= max_shown) {
    for (size_t i = 0; i < count; i++) shown[i] = !use || use[i];
    return used;
  }
  /* arc length at each used point, normalised objectives (a zero range adds nothing) */
  const double w0 = range[0] > 0 ? 1.0 / range[0] : 0.0, w1 = range[1] > 0 ? 1.0 / range[1] : 0.0;
  double total = 0.0;
  size_t prev = (size_t)-1, first = (size_t)-1;
  for (size_t i = 0; i < count; i++) {
    if (use && !use[i]) continue;
    if (prev != (size_t)-1)
      total += hypot((f[2 * i] - f[2 * prev]) * w0, (f[2 * i + 1] - f[2 * prev + 1]) * w1);
    else
      first = i;
    prev = i;
  }
  if (!(total > 0) || max_shown == 1) {
    shown[first] = 1;
    return 1;
  }
  /* walk the used points once; division point m sits at m * total / (max_shown - 1) */
  size_t m = 0, n = 0;
  double s = 0.0, s_prev = 0.0;
  prev = (size_t)-1;
  for (size_t i = 0; i < count && m < max_shown; i++) {
    if (use && !use[i]) continue;
    if (prev != (size_t)-1)
      s += hypot((f[2 * i] - f[2 * prev]) * w0, (f[2 * i + 1] - f[2 * prev + 1]) * w1);
    /* every division point between the previous used point and this one goes to the nearer */
    for (; m < max_shown; m++) {
      const double t = m + 1 == max_shown ? total : total * (double)m / (double)(max_shown - 1);
      if (t > s) break;
      const size_t pick = prev != (size_t)-1 && t - s_prev < s - t ? prev : i;
      n += !shown[pick];
      shown[pick] = 1;
    }
    s_prev = s;
    prev = i;
  }
  for (; m < max_shown; m++) { /* rounding left the last division point past the end */
    n += !shown[prev];
    shown[prev] = 1;
  }
  return n;
}

void eqtune_pareto_peak_jumps(const eqtune_pareto_front *front, const eqtune_design *design,
                              double band_width_Hz, unsigned check_mask, unsigned *jumps) {
  const size_t n = eqtune_design_dimension(design);
  for (size_t i = 0; i < front->count; i++) jumps[i] = 0;
  for (size_t i = 0; i + 1 < front->count; i++) {
    const eqtune_pareto_point *a = &front->points[i], *b = &front->points[i + 1];
    double d = 0.0;
    for (size_t v = 0; v < n; v++) {
      const eqtune_variable_spec *s = eqtune_design_variable(design, v);
      d = fmax(d, fabs(a->x[v] - b->x[v]) / (s->max - s->min));
    }
    for (unsigned k = 0; k < 2; k++) {
      if (!(check_mask & (1u << k))) continue;
      const int ha = k ? a->result.has_peak2 : a->result.has_peak1;
      const int hb = k ? b->result.has_peak2 : b->result.has_peak1;
      const double fa = k ? a->result.peak2.frequency_Hz : a->result.peak1.frequency_Hz;
      const double fb = k ? b->result.peak2.frequency_Hz : b->result.peak1.frequency_Hz;
      const int jump = ha != hb || (ha && fabs(fa - fb) > 0.1 + band_width_Hz * d);
      if (jump) {
        jumps[i] |= 1u << k;
        jumps[i + 1] |= 1u << k;
      }
    }
  }
}
