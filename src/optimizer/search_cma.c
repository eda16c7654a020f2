/* The CMA-ES stages of the auto strategy (search_internal.h, docs/search.md): the race of
 * CMA-ES runs from distinct basins (Hansen's (mu/mu_w, lambda) with the active update, successive
 * halving) and the final approach, a (1+1)-CMA-ES with constraint and "wall" handling (Arnold &
 * Hansen 2012).
 *
 * The linear algebra here (eigen-decomposition of the covariance, its Cholesky factor, A^-1 v)
 * is written out rather than taken from LAPACK: the matrices have at most ES_CMA_MAX_N rows, and
 * the search turns a last-bit difference in them into another trajectory and often another
 * basin. Through LAPACK the result of a search would depend on which BLAS the machine provides
 * (reference or OpenBLAS), on OpenBLAS's CPU kernel and on its thread count; with these few
 * lines it is a function of the design problem and the seed alone, in every build. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "optimizer/search_internal.h"

/* ---- small dense linear algebra ---------------------------------------------------------------- */

/* C = B diag(D) B^T by the cyclic Jacobi method (Golub & Van Loan, "Matrix Computations",
 * 4th ed., Algorithm 8.5.3): rotations that zero each off-diagonal entry in turn, sweep after
 * sweep, until the off-diagonal part is below the rounding of the diagonal. Quadratically
 * convergent; for a covariance matrix of n <= 32 rows a handful of sweeps, and accurate to a few
 * ulps in every eigenvalue relative to the largest (as dsyev). c[n*n] (row-major, symmetric) is
 * overwritten by the eigenvectors as columns, d[n] gets the eigenvalues in ascending order.
 * Returns nonzero if it did not converge in ES_JACOBI_SWEEPS sweeps (not seen). n <= ES_CMA_MAX_N. */
#define ES_JACOBI_SWEEPS 60

static int sym_eigen(size_t n, double *c, double *d) {
  double v[ES_CMA_MAX_N * ES_CMA_MAX_N];
  for (size_t i = 0; i < n * n; i++) v[i] = (i % (n + 1) == 0);
  int converged = 0;
  for (int sweep = 0; sweep < ES_JACOBI_SWEEPS && !converged; sweep++) {
    double off = 0.0, diag = 0.0;
    for (size_t i = 0; i < n; i++) {
      diag += c[i * n + i] * c[i * n + i];
      for (size_t j = i + 1; j < n; j++) off += c[i * n + j] * c[i * n + j];
    }
    if (off <= 1e-32 * diag || off == 0.0) {
      converged = 1;
      break;
    }
    for (size_t p = 0; p + 1 < n; p++)
      for (size_t q = p + 1; q < n; q++) {
        const double apq = c[p * n + q];
        if (apq == 0.0) continue;
        /* the rotation (cs, sn) that zeroes c[p][q]: tan of the angle the smaller root of
         * t^2 + 2 theta t - 1 = 0 (Golub & Van Loan's sym.schur2) */
        const double theta = (c[q * n + q] - c[p * n + p]) / (2.0 * apq);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
        const double cs = 1.0 / sqrt(t * t + 1.0), sn = t * cs;
        for (size_t k = 0; k < n; k++) { /* columns p and q */
          const double ckp = c[k * n + p], ckq = c[k * n + q];
          c[k * n + p] = cs * ckp - sn * ckq;
          c[k * n + q] = sn * ckp + cs * ckq;
        }
        for (size_t k = 0; k < n; k++) { /* rows p and q */
          const double cpk = c[p * n + k], cqk = c[q * n + k];
          c[p * n + k] = cs * cpk - sn * cqk;
          c[q * n + k] = sn * cpk + cs * cqk;
        }
        c[p * n + q] = c[q * n + p] = 0.0;
        for (size_t k = 0; k < n; k++) {
          const double vkp = v[k * n + p], vkq = v[k * n + q];
          v[k * n + p] = cs * vkp - sn * vkq;
          v[k * n + q] = sn * vkp + cs * vkq;
        }
      }
  }
  if (!converged) return 1;
  /* eigenvalues ascending, their vectors with them (insertion sort: n is small) */
  size_t order[ES_CMA_MAX_N];
  for (size_t i = 0; i < n; i++) {
    d[i] = c[i * n + i];
    order[i] = i;
  }
  for (size_t i = 1; i < n; i++) {
    const size_t k = order[i];
    size_t j = i;
    while (j > 0 && d[order[j - 1]] > d[k]) {
      order[j] = order[j - 1];
      j--;
    }
    order[j] = k;
  }
  double dv[ES_CMA_MAX_N];
  for (size_t j = 0; j < n; j++) dv[j] = d[order[j]];
  for (size_t j = 0; j < n; j++) {
    d[j] = dv[j];
    for (size_t i = 0; i < n; i++) c[i * n + j] = v[i * n + order[j]];
  }
  return 0;
}

/* The lower Cholesky factor of a symmetric positive definite a[n*n] (row-major) in place: the
 * entries on and below the diagonal become L (L L^T = a); those above are left as they were.
 * Returns nonzero if a is not positive definite (a pivot <= 0). */
static int cholesky_lower(size_t n, double *a) {
  for (size_t j = 0; j < n; j++) {
    double djj = a[j * n + j];
    for (size_t k = 0; k < j; k++) djj -= a[j * n + k] * a[j * n + k];
    if (!(djj > 0.0)) return 1;
    const double ljj = sqrt(djj);
    a[j * n + j] = ljj;
    for (size_t i = j + 1; i < n; i++) {
      double s = a[i * n + j];
      for (size_t k = 0; k < j; k++) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / ljj;
    }
  }
  return 0;
}

/* v = A^{-1} u by Gaussian elimination with partial pivoting (A[n*n] row-major, not triangular
 * after the (1+1)-CMA-ES's rank-one updates). Returns nonzero if A is singular. */
static int solve_a(size_t n, const double *A, const double *u, double *v) {
  double lu[ES_CMA_MAX_N * ES_CMA_MAX_N];
  memcpy(lu, A, n * n * sizeof *lu);
  memcpy(v, u, n * sizeof *v);
  for (size_t k = 0; k < n; k++) {
    size_t piv = k;
    for (size_t i = k + 1; i < n; i++)
      if (fabs(lu[i * n + k]) > fabs(lu[piv * n + k])) piv = i;
    if (lu[piv * n + k] == 0.0) return 1;
    if (piv != k) {
      for (size_t j = 0; j < n; j++) {
        const double t = lu[k * n + j];
        lu[k * n + j] = lu[piv * n + j];
        lu[piv * n + j] = t;
      }
      const double t = v[k];
      v[k] = v[piv];
      v[piv] = t;
    }
    for (size_t i = k + 1; i < n; i++) {
      const double f = lu[i * n + k] / lu[k * n + k];
      for (size_t j = k + 1; j < n; j++) lu[i * n + j] -= f * lu[k * n + j];
      v[i] -= f * v[k];
    }
  }
  for (size_t k = n; k-- > 0;) {
    double s = v[k];
    for (size_t j = k + 1; j < n; j++) s -= lu[k * n + j] * v[j];
    v[k] = s / lu[k * n + k];
  }
  return 0;
}

/* ---- the layout constraints alone ------------------------------------------------------------ */

/* Buffers for evaluating the layout constraints without the objective (cheap: no solver). */
typedef struct {
  eqtune_vehicle vehicle;
  eqtune_equipment *equipment;
  eqtune_constraint_value *cv;
} es_layout_checker;

static int layout_checker_init(es_layout_checker *r, const es_problem *pb) {
  memset(r, 0, sizeof *r);
  r->equipment = malloc((pb->units ? pb->units : 1) * sizeof *r->equipment);
  r->cv = malloc((pb->n_cons ? pb->n_cons : 1) * sizeof *r->cv);
  return r->equipment && r->cv;
}

static void layout_checker_free(es_layout_checker *r) {
  free(r->equipment);
  free(r->cv);
}

static void layout_eval(const es_problem *pb, es_layout_checker *r, const double *x, eqtune_constraint_value *cv) {
  eqtune_design_apply(pb->design, x, &r->vehicle, r->equipment);
  /* with a stroke limit this is a comfort pass of its own before the evaluation proper */
  eqtune_constraints_eval(pb->constraints, &r->vehicle, cv);
}

static double rng_normal(uint64_t *s) {
  double u = es_rng_uniform(s);
  if (u < 1e-300) u = 1e-300;
  return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * es_rng_uniform(s));
}

/* One CMA-ES run (Hansen 2016, "The CMA Evolution Strategy: A Tutorial"), in the unit cube of the
 * variable ranges. */
typedef struct {
  double *mean, *C, *B, *D, *pc, *ps, *y; /* y: [lambda * n] this generation's samples */
  double sigma;
  size_t gen, best; /* best: main-archive index of the best point this run saw */
  es_merit best_m;
  int alive;
  uint64_t rng;
} cma_run;

typedef struct {
  size_t n, lambda, mu;
  double w[64], mueff, cc, cs, c1, cmu, damps, chiN;
  double wneg[128]; /* active CMA-ES: weights (<= 0) of ranks mu..lambda-1 */
} cma_params;

static void cma_params_init(cma_params *p, size_t n, size_t lambda) {
  p->n = n;
  p->lambda = lambda;
  p->mu = lambda / 2;
  double sw = 0.0, sw2 = 0.0;
  for (size_t i = 0; i < p->mu; i++) {
    p->w[i] = log((double)p->mu + 0.5) - log((double)i + 1.0);
    sw += p->w[i];
  }
  for (size_t i = 0; i < p->mu; i++) {
    p->w[i] /= sw;
    sw2 += p->w[i] * p->w[i];
  }
  const double N = (double)n;
  p->mueff = 1.0 / sw2;
  p->cc = (4.0 + p->mueff / N) / (N + 4.0 + 2.0 * p->mueff / N);
  p->cs = (p->mueff + 2.0) / (N + p->mueff + 5.0);
  p->c1 = 2.0 / ((N + 1.3) * (N + 1.3) + p->mueff);
  p->cmu = fmin(1.0 - p->c1, 2.0 * (p->mueff - 2.0 + 1.0 / p->mueff) / ((N + 2.0) * (N + 2.0) + p->mueff));
  p->damps = 1.0 + 2.0 * fmax(0.0, sqrt((p->mueff - 1.0) / (N + 1.0)) - 1.0) + p->cs;
  p->chiN = sqrt(N) * (1.0 - 1.0 / (4.0 * N) + 1.0 / (21.0 * N * N));
  /* active update (Hansen 2016, "The CMA Evolution Strategy: A Tutorial", eqs. 49-53): the worst
   * samples get negative weights, so the covariance shrinks along the directions that made things
   * worse, e.g. across the thin valley's walls */
  memset(p->wneg, 0, sizeof p->wneg);
  if (lambda > p->mu) {
    double sn = 0.0, sn2 = 0.0;
    for (size_t i = p->mu; i < lambda; i++) {
      p->wneg[i] = log(((double)lambda + 1.0) / 2.0) - log((double)i + 1.0);
      if (p->wneg[i] > 0.0) p->wneg[i] = 0.0;
      sn += p->wneg[i];
      sn2 += p->wneg[i] * p->wneg[i];
    }
    if (sn < 0.0) {
      const double mueff_neg = sn * sn / sn2;
      const double a_mu = 1.0 + p->c1 / p->cmu, a_eff = 1.0 + 2.0 * mueff_neg / (p->mueff + 2.0);
      const double a_pd = (1.0 - p->c1 - p->cmu) / (N * p->cmu);
      const double target = fmin(a_mu, fmin(a_eff, a_pd));
      for (size_t i = p->mu; i < lambda; i++) p->wneg[i] *= target / -sn;
    }
  }
}

static int cma_run_init(cma_run *r, const cma_params *p, const double *y0, double sigma0, uint64_t seed) {
  const size_t n = p->n;
  memset(r, 0, sizeof *r);
  r->mean = malloc(n * sizeof *r->mean);
  r->C = calloc(n * n, sizeof *r->C);
  r->B = calloc(n * n, sizeof *r->B);
  r->D = malloc(n * sizeof *r->D);
  r->pc = calloc(n, sizeof *r->pc);
  r->ps = calloc(n, sizeof *r->ps);
  r->y = malloc(p->lambda * n * sizeof *r->y);
  if (!r->mean || !r->C || !r->B || !r->D || !r->pc || !r->ps || !r->y) return 0;
  memcpy(r->mean, y0, n * sizeof *y0);
  for (size_t i = 0; i < n; i++) {
    r->C[i * n + i] = r->B[i * n + i] = 1.0;
    r->D[i] = 1.0;
  }
  r->sigma = sigma0;
  r->alive = 1;
  r->best = SIZE_MAX;
  r->rng = seed;
  return 1;
}

static void cma_run_free(cma_run *r) {
  free(r->mean);
  free(r->C);
  free(r->B);
  free(r->D);
  free(r->pc);
  free(r->ps);
  free(r->y);
}

/* Draw the generation into r->y (unit cube, clipped to it). */
static void cma_sample(cma_run *r, const cma_params *p) {
  const size_t n = p->n;
  double z[64];
  for (size_t k = 0; k < p->lambda; k++) {
    double *y = r->y + k * n;
    for (size_t i = 0; i < n; i++) z[i] = r->D[i] * rng_normal(&r->rng);
    for (size_t i = 0; i < n; i++) {
      double v = r->mean[i];
      for (size_t j = 0; j < n; j++) v += r->sigma * r->B[i * n + j] * z[j];
      y[i] = fmin(1.0, fmax(0.0, v));
    }
  }
}

/* The update from the generation's samples ranked best first (rank[0..lambda-1]). */
static void cma_update(cma_run *r, const cma_params *p, const size_t *rank) {
  const size_t n = p->n;
  double old[64], dm[64], t[64];
  memcpy(old, r->mean, n * sizeof *old);
  for (size_t i = 0; i < n; i++) {
    double v = 0.0;
    for (size_t k = 0; k < p->mu; k++) v += p->w[k] * r->y[rank[k] * n + i];
    r->mean[i] = v;
    dm[i] = (v - old[i]) / r->sigma;
  }
  /* C^(-1/2) dm = B diag(1/D) B^T dm */
  for (size_t j = 0; j < n; j++) {
    double v = 0.0;
    for (size_t i = 0; i < n; i++) v += r->B[i * n + j] * dm[i];
    t[j] = v / r->D[j];
  }
  const double cs = p->cs, cc = p->cc;
  double psn = 0.0;
  for (size_t i = 0; i < n; i++) {
    double v = 0.0;
    for (size_t j = 0; j < n; j++) v += r->B[i * n + j] * t[j];
    r->ps[i] = (1.0 - cs) * r->ps[i] + sqrt(cs * (2.0 - cs) * p->mueff) * v;
    psn += r->ps[i] * r->ps[i];
  }
  psn = sqrt(psn);
  r->gen++;
  const int hsig = psn / sqrt(1.0 - pow(1.0 - cs, 2.0 * (double)r->gen)) / p->chiN < 1.4 + 2.0 / ((double)n + 1.0);
  for (size_t i = 0; i < n; i++) r->pc[i] = (1.0 - cc) * r->pc[i] + (hsig ? sqrt(cc * (2.0 - cc) * p->mueff) * dm[i] : 0.0);
  const double c1 = p->c1, cmu = p->cmu;
  /* negative weights act on n / ||C^{-1/2} y_k||^2 -scaled vectors (keeps C positive definite) */
  double nscale[128];
  for (size_t k = p->mu; k < p->lambda; k++) {
    const double *y = r->y + rank[k] * n;
    double q = 0.0;
    for (size_t jj = 0; jj < n; jj++) {
      double v = 0.0;
      for (size_t i = 0; i < n; i++) v += r->B[i * n + jj] * (y[i] - old[i]) / r->sigma;
      q += v * v / (r->D[jj] * r->D[jj]);
    }
    nscale[k] = q > 0.0 ? (double)n / q : 0.0;
  }
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j <= i; j++) {
      double rmu = 0.0;
      for (size_t k = 0; k < p->mu; k++) {
        const double *y = r->y + rank[k] * n;
        rmu += p->w[k] * (y[i] - old[i]) * (y[j] - old[j]);
      }
      double sumw = 1.0;
      for (size_t k = p->mu; k < p->lambda; k++) {
        const double *y = r->y + rank[k] * n;
        rmu += p->wneg[k] * nscale[k] * (y[i] - old[i]) * (y[j] - old[j]);
        sumw += p->wneg[k];
      }
      rmu /= r->sigma * r->sigma;
      const double v = (1.0 - c1 - cmu * sumw) * r->C[i * n + j] +
                       c1 * (r->pc[i] * r->pc[j] + (hsig ? 0.0 : cc * (2.0 - cc) * r->C[i * n + j])) + cmu * rmu;
      r->C[i * n + j] = r->C[j * n + i] = v;
    }
  r->sigma *= exp((cs / p->damps) * (psn / p->chiN - 1.0));
  /* a failed decomposition (Jacobi did not converge: not seen) keeps the previous B and D, which
   * still sample a valid normal distribution; C goes on being updated */
  double cb[ES_CMA_MAX_N * ES_CMA_MAX_N], ev[ES_CMA_MAX_N];
  memcpy(cb, r->C, n * n * sizeof *cb);
  if (sym_eigen(n, cb, ev) == 0) {
    memcpy(r->B, cb, n * n * sizeof *cb);
    for (size_t i = 0; i < n; i++) r->D[i] = sqrt(fmax(ev[i], 1e-30));
  }
  if (r->sigma > 1.0) r->sigma = 1.0;
}

/* Rank archive indices idx[0..cnt-1] best first into rank (positions), ties by archive index. */
static void rank_indices(const es_main *m, const es_scalar *s, const size_t *idx, size_t cnt, size_t *rank) {
  es_merit mm[256];
  for (size_t k = 0; k < cnt; k++) {
    rank[k] = k;
    mm[k] = es_merit_of(m->pb, s, &m->arch.ev[idx[k]]);
  }
  for (size_t i = 1; i < cnt; i++) {
    const size_t t = rank[i];
    size_t j = i;
    while (j > 0) {
      const size_t q = rank[j - 1];
      const int tb = es_better(&mm[t], &mm[q]) || (!es_better(&mm[q], &mm[t]) && idx[t] < idx[q]);
      if (!tb) break;
      rank[j] = q;
      j--;
    }
    rank[j] = t;
  }
}


/* A race of CMA-ES runs, one from each start (main-archive indices, distinct basins): every
 * generation of every live run is one batch of jobs (so the result does not depend on the thread
 * count); after each phase the worse half of the runs is dropped (successive halving), the phases
 * sharing the budget equally; a run that has converged (step below 1e-5 of the ranges) is
 * restarted from the best design with a smaller step. Comparisons only (Deb's rules for the
 * constraints): not misled where the objective jumps. */
eqtune_status es_cma_race(es_main *m, const es_scalar *s, const size_t *starts, size_t nstarts,
                          double sigma0, size_t lambda, size_t budget, size_t *best_io,
                          size_t *gens_out, size_t fin_cap, size_t *fin_best, size_t *fin_count,
                          double *C_out, double *sigma_out, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n;
  const size_t limit = m->evaluations + (budget < m->budget - m->evaluations ? budget : m->budget - m->evaluations);
  size_t gens = 0;
  eqtune_status st = EQTUNE_OK;
  if (nstarts > ES_CMA_MAX_RUNS) nstarts = ES_CMA_MAX_RUNS;
  if (n == 0 || n > ES_CMA_MAX_N || nstarts == 0) goto out;
  if (lambda > 2 * 64) lambda = 128;
  cma_params p;
  cma_params_init(&p, n, lambda);
  cma_run runs[ES_CMA_MAX_RUNS];
  size_t nr = 0;
  double *xs = malloc(nstarts * lambda * n * sizeof *xs), *y0 = malloc(n * sizeof *y0);
  es_job *jobs = calloc(nstarts * lambda, sizeof *jobs);
  size_t *idx = malloc(lambda * sizeof *idx), *rank = malloc(lambda * sizeof *rank);
  int ok = xs && y0 && jobs && idx && rank;
  for (size_t k = 0; k < nstarts && ok; k++) {
    const double *x = es_x(&m->arch, starts[k]);
    for (size_t i = 0; i < n; i++) y0[i] = (x[i] - pb->lb[i]) / (pb->ub[i] - pb->lb[i]);
    ok = cma_run_init(&runs[k], &p, y0, sigma0, (uint64_t)pb->seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL * (k + 1));
    nr = k + 1;
    if (ok) {
      runs[k].best = starts[k];
      runs[k].best_m = es_merit_of(pb, s, &m->arch.ev[starts[k]]);
    }
  }
  if (!ok) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  size_t alive = nr, phase_start = m->evaluations;
  size_t phases_left = 1;
  for (size_t a = nr; a > 1; a = (a + 1) / 2) phases_left++;
  while (!m->stopped && !m->interrupted) {
    const size_t left = limit > m->evaluations ? limit - m->evaluations : 0;
    /* successive halving: each phase gets an equal share of what was left at its start */
    const size_t phase_share = phases_left ? (limit - phase_start) / phases_left : 0;
    if (alive > 1 && m->evaluations - phase_start >= phase_share) {
      size_t order[ES_CMA_MAX_RUNS], na = 0;
      for (size_t k = 0; k < nr; k++)
        if (runs[k].alive) order[na++] = k;
      for (size_t i = 1; i < na; i++) { /* best first; ties: lower run index */
        const size_t t = order[i];
        size_t j = i;
        while (j > 0 && es_better(&runs[t].best_m, &runs[order[j - 1]].best_m)) {
          order[j] = order[j - 1];
          j--;
        }
        order[j] = t;
      }
      const size_t keep = (na + 1) / 2;
      for (size_t i = keep; i < na; i++) runs[order[i]].alive = 0;
      alive = keep;
      phase_start = m->evaluations;
      if (phases_left > 1) phases_left--;
      continue;
    }
    if (left < lambda) break;
    size_t cnt = 0, who[ES_CMA_MAX_RUNS], nw = 0;
    for (size_t k = 0; k < nr && cnt + lambda <= left; k++) {
      if (!runs[k].alive) continue;
      cma_sample(&runs[k], &p);
      for (size_t q = 0; q < lambda; q++) {
        double *x = xs + (cnt + q) * n;
        const double *y = runs[k].y + q * n;
        for (size_t i = 0; i < n; i++) x[i] = fmin(pb->ub[i], fmax(pb->lb[i], pb->lb[i] + y[i] * (pb->ub[i] - pb->lb[i])));
        jobs[cnt + q] = (es_job){.kind = ES_JOB_EVAL, .scal = *s, .x0 = x, .budget = 1};
      }
      cnt += lambda;
      who[nw++] = k;
    }
    if (cnt == 0) break;
    if ((st = es_run_jobs(m, jobs, cnt, err)) != EQTUNE_OK) goto done;
    gens++;
    for (size_t w = 0; w < nw; w++) {
      cma_run *r = &runs[who[w]];
      int all = 1;
      for (size_t q = 0; q < lambda && all; q++) {
        idx[q] = es_find(&m->arch, xs + (w * lambda + q) * n);
        all = idx[q] != SIZE_MAX;
      }
      if (!all) { /* interrupted inside the batch */
        r->alive = 0;
        continue;
      }
      rank_indices(m, s, idx, lambda, rank);
      const es_merit mb = es_merit_of(pb, s, &m->arch.ev[idx[rank[0]]]);
      if (es_better(&mb, &r->best_m)) {
        r->best_m = mb;
        r->best = idx[rank[0]];
      }
      cma_update(r, &p, rank);
      double dmax = 0.0;
      for (size_t i = 0; i < n; i++) dmax = fmax(dmax, r->D[i]);
      if (r->sigma * dmax < 1e-5 || !isfinite(r->sigma)) { /* converged: restart around its best */
        const double *x = es_x(&m->arch, r->best);
        for (size_t i = 0; i < n; i++) y0[i] = (x[i] - pb->lb[i]) / (pb->ub[i] - pb->lb[i]);
        const size_t b = r->best;
        const es_merit bm = r->best_m;
        const uint64_t rs = r->rng;
        cma_run_free(r);
        if (!cma_run_init(r, &p, y0, 0.25 * sigma0, rs)) {
          st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
          goto done;
        }
        r->best = b;
        r->best_m = bm;
      }
    }
  }
  for (size_t k = 0; k < nr; k++) {
    if (runs[k].best == SIZE_MAX) continue;
    const es_merit cur = es_merit_of(pb, s, &m->arch.ev[*best_io]);
    if (es_better(&runs[k].best_m, &cur)) *best_io = runs[k].best;
  }
  /* the finalists (up to fin_cap: the runs alive at the end first, then by merit) with what they
   * have learnt (C, sigma), for the final approach */
  {
    size_t order[ES_CMA_MAX_RUNS], na = 0;
    for (size_t k = 0; k < nr; k++)
      if (runs[k].best != SIZE_MAX) order[na++] = k;
    for (size_t i = 1; i < na; i++) {
      const size_t t = order[i];
      size_t j = i;
      while (j > 0 && (runs[t].alive > runs[order[j - 1]].alive ||
                       (runs[t].alive == runs[order[j - 1]].alive && es_better(&runs[t].best_m, &runs[order[j - 1]].best_m)))) {
        order[j] = order[j - 1];
        j--;
      }
      order[j] = t;
    }
    size_t nf = na < fin_cap ? na : fin_cap;
    for (size_t f = 0; f < nf; f++) {
      const cma_run *r = &runs[order[f]];
      if (fin_best) fin_best[f] = r->best;
      if (C_out) memcpy(C_out + f * n * n, r->C, n * n * sizeof *C_out);
      if (sigma_out) sigma_out[f] = r->sigma;
    }
    if (fin_count) *fin_count = nf;
  }
done:
  for (size_t k = 0; k < nr; k++) cma_run_free(&runs[k]);
  free(xs);
  free(y0);
  free(jobs);
  free(idx);
  free(rank);
out:
  if (gens_out) *gens_out = gens;
  return st;
}

/* ---- final approach: (1+1)-CMA-ES with active constraint handling --------------------------- */

/* Peaks changing identity between a parent and a worse offspring: peak1 or peak2 appearing,
 * vanishing or moving by more than this. The objective jumps there (peak2 becomes another body
 * mode); the step to it is treated as a constraint violation, so the search learns to step along
 * that wall instead of into it. At the final approach's steps (about 1 % of a mount frequency's
 * range) a peak that keeps its identity moves by a few hundredths of a hertz. */
#define ES_WALL_HZ 0.25

static int peak_moved(int ha, const eqtune_peak *a, int hb, const eqtune_peak *b) {
  if (ha != hb) return 1;
  return ha && fabs(a->frequency_Hz - b->frequency_Hz) > ES_WALL_HZ;
}

/* (1+1)-CMA-ES with active covariance update and constraint handling (Arnold & Hansen 2012,
 * "A (1+1)-CMA-ES for constrained optimisation", GECCO), in the unit cube, from the best design
 * with the covariance C0 the race's winner learnt (NULL: identity) and step sigma0. The bounds
 * and the layout constraints are checked before a sample is evaluated (constraints alone, no
 * objective evaluation): an infeasible sample costs nothing and reduces the variance along the
 * violated constraint's normal, so the search moves along the active constraints (the emu
 * optimum lies on the battery's bound, its keep-out edge and the balance limit). A worse
 * offspring whose peaks changed identity (a jump of the objective) is handled the same way, as a
 * violated "wall" constraint. One evaluation per batch: independent of the thread count. */
eqtune_status es_cma11(es_main *m, const es_scalar *s, size_t budget, double sigma0, const double *C0,
                       size_t *best_io, size_t *used, eqtune_error *err) {
  const es_problem *pb = m->pb;
  const size_t n = pb->n, before = m->evaluations;
  const size_t limit = m->evaluations + (budget < m->budget - m->evaluations ? budget : m->budget - m->evaluations);
  eqtune_status st = EQTUNE_OK;
  *used = 0;
  if (n == 0 || n > ES_CMA_MAX_N || limit <= m->evaluations) return EQTUNE_OK;
  const size_t nv = pb->n_cons + 2 * n + 2; /* layout constraints, bounds (lower, upper), 2 walls */
  const int peak_walls = !es_needs_comfort(s->f[0].kind) && (s->kind == ES_SCALAR_OBJECTIVE || !es_needs_comfort(s->f[1].kind));
  double *A = malloc(n * n * sizeof *A), *V = calloc(nv * n, sizeof *V), *W = malloc(nv * n * sizeof *W);
  double *y = malloc(n * sizeof *y), *yc = malloc(n * sizeof *yc), *xc = malloc(n * sizeof *xc);
  unsigned char *viol = malloc(nv);
  es_layout_checker rp;
  int ok = layout_checker_init(&rp, pb) && A && V && W && y && yc && xc && viol;
  if (!ok) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "optimizer: out of memory");
    goto done;
  }
  /* A: Cholesky factor of C0 (A A^T = C0), normalised to unit mean variance; the step takes the
   * scale (sigma0 is the step of the run that learnt C0) */
  double a_scale = 1.0;
  for (size_t i = 0; i < n * n; i++) A[i] = C0 ? C0[i] : (i % (n + 1) == 0);
  {
    double tr = 0.0;
    for (size_t i = 0; i < n; i++) tr += A[i * n + i];
    if (C0 && cholesky_lower(n, A) == 0 && tr > 0) {
      for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) A[i * n + j] = j <= i ? A[i * n + j] / sqrt(tr / (double)n) : 0.0;
      a_scale = sqrt(tr / (double)n);
    } else {
      for (size_t i = 0; i < n * n; i++) A[i] = (i % (n + 1) == 0);
    }
  }
  const double N = (double)n;
  const double d = 1.0 + N / 2.0, c = 2.0 / (N + 2.0), cp = 1.0 / 12.0, pt = 2.0 / 11.0;
  const double cplus = 2.0 / (N * N + 6.0), cminus0 = 0.4 / (pow(N, 1.6) + 1.0);
  const double cc = 1.0 / (N + 2.0), beta = 0.1 / (N + 2.0);
  double sigma = sigma0 * a_scale, psucc = pt, spath[ES_CMA_MAX_N] = {0}, z[ES_CMA_MAX_N], az[ES_CMA_MAX_N];
  es_merit hist[5]; /* the last five parents' merits: the active update's reference */
  size_t nh = 0;
  size_t parent = *best_io;
  /* the constraint handling keeps a feasible parent feasible; from an infeasible one every
   * sample might be rejected before it could move towards feasibility: left to the other stages */
  if (!m->arch.ev[parent].layout_ok) goto done;
  /* an equality layout constraint (total mass) would reject almost every sample: not run */
  if (pb->n_eq > 0) goto done;
  es_merit pm = es_merit_of(pb, s, &m->arch.ev[parent]);
  for (size_t i = 0; i < n; i++) y[i] = (es_x(&m->arch, parent)[i] - pb->lb[i]) / (pb->ub[i] - pb->lb[i]);
  uint64_t rng = (uint64_t)pb->seed * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL;
  /* rejected samples cost no evaluation: bound the run of them in a row, so a start whose
   * neighbourhood is all infeasible (or a step too large for it) cannot loop; the stop flag and
   * the deadline are looked at by the evaluations only */
  const size_t max_rejected = 100 * n + 1000;
  size_t rejected = 0;
  for (; m->evaluations < limit && !m->stopped && !m->interrupted && rejected < max_rejected;) {
    if (!(sigma > 1e-9) || !isfinite(sigma)) break;
    for (size_t i = 0; i < n; i++) z[i] = rng_normal(&rng);
    for (size_t i = 0; i < n; i++) {
      double v = 0.0;
      for (size_t j = 0; j < n; j++) v += A[i * n + j] * z[j];
      az[i] = v;
      yc[i] = y[i] + sigma * v;
    }
    /* constraints first: no evaluation for an infeasible sample */
    size_t nviol = 0;
    memset(viol, 0, nv);
    for (size_t i = 0; i < n; i++) {
      if (yc[i] < 0.0) viol[pb->n_cons + i] = 1, nviol++;
      if (yc[i] > 1.0) viol[pb->n_cons + n + i] = 1, nviol++;
    }
    if (nviol == 0) {
      for (size_t i = 0; i < n; i++) xc[i] = pb->lb[i] + yc[i] * (pb->ub[i] - pb->lb[i]);
      if (pb->layout_varies && pb->n_cons > 0) {
        layout_eval(pb, &rp, xc, rp.cv);
        for (size_t k = 0; k < pb->n_cons; k++) {
          const eqtune_constraint_value *cv = &rp.cv[k];
          const int bad = cv->equality ? !(fabs(cv->slack) <= cv->tolerance) : !(cv->slack >= -cv->tolerance);
          if (bad) viol[k] = 1, nviol++;
        }
      }
    }
    int wall = 0;
    rejected = nviol ? rejected + 1 : 0;
    if (nviol == 0) {
      es_job j = {.kind = ES_JOB_EVAL, .scal = *s, .x0 = xc, .budget = 1};
      if ((st = es_run_jobs(m, &j, 1, err)) != EQTUNE_OK) goto done;
      if (j.best == SIZE_MAX) break; /* interrupted or out of budget */
      const es_merit cm = es_merit_of(pb, s, &m->arch.ev[j.best]);
      if (!es_better(&pm, &cm)) { /* success (ties included: moves along plateaus) */
        if (nh < 5) hist[nh++] = pm;
        else {
          memmove(hist, hist + 1, 4 * sizeof *hist);
          hist[4] = pm;
        }
        parent = j.best;
        pm = cm;
        memcpy(y, yc, n * sizeof *y);
        psucc = (1.0 - cp) * psucc + cp;
        for (size_t i = 0; i < n; i++) spath[i] = (1.0 - c) * spath[i] + sqrt(c * (2.0 - c)) * az[i];
        double w[ES_CMA_MAX_N], ww = 0.0;
        if (solve_a(n, A, spath, w) == 0) {
          for (size_t i = 0; i < n; i++) ww += w[i] * w[i];
          if (ww > 0.0 && isfinite(ww)) {
            const double a = sqrt(1.0 - cplus), b = a / ww * (sqrt(1.0 + cplus * ww / (1.0 - cplus)) - 1.0);
            for (size_t i = 0; i < n; i++)
              for (size_t k = 0; k < n; k++) A[i * n + k] = a * A[i * n + k] + b * spath[i] * w[k];
          }
        }
      } else {
        const eqtune_envelope_summary *rp0 = &m->arch.ev[parent].o.envelope, *rc = &m->arch.ev[j.best].o.envelope;
        /* walls are where a peak objective jumps; a comfort index is an integral over the
         * band and has none */
        if (peak_walls && peak_moved(rp0->has_peak1, &rp0->peak1, rc->has_peak1, &rc->peak1)) viol[pb->n_cons + 2 * n] = 1, wall = 1;
        if (peak_walls && peak_moved(rp0->has_peak2, &rp0->peak2, rc->has_peak2, &rc->peak2)) viol[pb->n_cons + 2 * n + 1] = 1, wall = 1;
        /* a wall is handled as a constraint: no step-size update (measured: updating it there
         * made the step collapse, two thirds of the offspring near the valley are walls) */
        if (!wall) psucc = (1.0 - cp) * psucc;
        if (!wall && nh == 5 && es_better(&hist[0], &cm)) { /* active update: worse than the 5th ancestor */
          double zz = 0.0;
          for (size_t i = 0; i < n; i++) zz += z[i] * z[i];
          double cm_ = cminus0;
          if (zz > 1.0 && cm_ > 1.0 / (2.0 * zz - 1.0)) cm_ = 1.0 / (2.0 * zz - 1.0);
          const double a = sqrt(1.0 + cm_), b = a / zz * (sqrt(1.0 - cm_ * zz / (1.0 + cm_)) - 1.0);
          for (size_t i = 0; i < n; i++)
            for (size_t k = 0; k < n; k++) A[i * n + k] = a * A[i * n + k] + b * az[i] * z[k];
        }
      }
      if (!wall) {
        sigma *= exp((psucc - pt) / (d * (1.0 - pt)));
        continue;
      }
    }
    /* constraint handling: fade the violated constraints' vectors in, shrink A along them */
    size_t nvi = 0;
    for (size_t k = 0; k < nv; k++) {
      if (!viol[k]) continue;
      for (size_t i = 0; i < n; i++) V[k * n + i] = (1.0 - cc) * V[k * n + i] + cc * az[i];
      if (solve_a(n, A, V + k * n, W + k * n) != 0) viol[k] = 0;
      else nvi++;
    }
    if (nvi == 0) continue;
    for (size_t k = 0; k < nv; k++) {
      if (!viol[k]) continue;
      double ww = 0.0;
      for (size_t i = 0; i < n; i++) ww += W[k * n + i] * W[k * n + i];
      if (!(ww > 0.0) || !isfinite(ww)) continue;
      const double f = beta / (double)nvi / ww;
      for (size_t i = 0; i < n; i++)
        for (size_t q = 0; q < n; q++) A[i * n + q] -= f * V[k * n + i] * W[k * n + q];
    }
  }
  *best_io = parent;
done:
  *used = m->evaluations - before;
  layout_checker_free(&rp);
  free(A);
  free(V);
  free(W);
  free(y);
  free(yc);
  free(xc);
  free(viol);
  return st;
}
