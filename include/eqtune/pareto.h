/* eqtune: Pareto fronts (part of the optimiser module; <eqtune/optimizer.h> includes it).
 *
 * A capability of the optimiser module: the front search runs the optimiser's searches. The
 * module order puts a separate "pareto" module beside the optimiser, not above it, so these
 * declarations are part of the optimiser's headers.
 *
 * Dominance, hypervolume, an archive of non-dominated designs, and the
 * front search between two objective kinds (docs/search.md).
 *
 * Every objective is minimised. A point f dominates g when f_k <= g_k for every k and f_k < g_k
 * for at least one. The hypervolume of a set against a reference point r is the Lebesgue measure
 * of the region { y : y <= r, y dominated by or equal to some point of the set }; points not
 * strictly better than r in every objective contribute nothing.
 */
#ifndef EQTUNE_PARETO_H
#define EQTUNE_PARETO_H

#include <stddef.h>

#include "eqtune/design.h"
#include "eqtune/error.h"
#include "eqtune/optimizer.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 1 if a dominates b (m objectives, minimised). NaN compares false: a NaN never dominates. */
int eqtune_pareto_dominates(size_t m, const double *a, const double *b);

/* The non-dominated points of f[count][m] (row-major): keep[i] = 1 when no other point dominates
 * point i and no earlier point is equal to it in every objective, else 0. Returns the number
 * kept. O(count^2 m); a point with a NaN objective is never kept. */
size_t eqtune_pareto_filter(size_t count, size_t m, const double *f, int *keep);

/* The hypervolume of f[count][m] against ref[m], exact for m = 1, 2, 3 (2-D: one sweep over the
 * points sorted by the first objective, O(count log count); 3-D: slabs along the third objective,
 * O(count^2 log count)). Dominated and duplicate points may be included (they add nothing).
 * m = 0 or m > 3: EQTUNE_EINVAL, *hv untouched (no approximation is offered). */
eqtune_status eqtune_hypervolume(size_t count, size_t m, const double *f, const double *ref,
                                 double *hv, eqtune_error *err);

/* ---- an archive of non-dominated points ------------------------------------------------------- */

typedef struct eqtune_pareto_archive eqtune_pareto_archive;

/* dimension: length of each design x (may be 0); m: objectives, 1..8. */
eqtune_status eqtune_pareto_archive_create(size_t dimension, size_t m, eqtune_pareto_archive **out,
                                           eqtune_error *err);
void eqtune_pareto_archive_destroy(eqtune_pareto_archive *a); /* NULL does nothing */

/* Offer a point (x and f are copied; tag is the caller's number kept with it, e.g. an index into
 * its own records). It is added (*added = 1) when no member dominates it or equals it in every
 * objective; the members it dominates are removed. A NaN objective is refused (*added = 0).
 * On EQTUNE_ENOMEM the archive is unchanged. added may be NULL. */
eqtune_status eqtune_pareto_archive_offer(eqtune_pareto_archive *a, const double *x,
                                          const double *f, size_t tag, int *added,
                                          eqtune_error *err);

/* Members, sorted by the first objective (then the second, ...). Pointers are borrowed until the
 * next offer. */
size_t eqtune_pareto_archive_count(const eqtune_pareto_archive *a);
const double *eqtune_pareto_archive_x(const eqtune_pareto_archive *a, size_t i);
const double *eqtune_pareto_archive_f(const eqtune_pareto_archive *a, size_t i);
size_t eqtune_pareto_archive_tag(const eqtune_pareto_archive *a, size_t i);

/* ---- the front search --------------------------------------------------------------------------- */

typedef struct {
  /* constraints, max_evaluations (the whole front, all stages together, strict), max_time_s,
   * seed, threads, stop, progress (evaluations, number of front points as a double) and
   * objective.weights (for a weighted objective) are used; objective.kind, the algorithm names
   * and alternatives are ignored. */
  eqtune_optimizer_settings search;
  eqtune_objective_kind objectives[2]; /* default peak1, peak2; must differ */
  /* hypervolume reference point; NAN (default) = per objective, the worst value on the front
   * plus 5 % of its magnitude (1.05 × worst for positive values, as `eqtune pareto` reports) */
  double reference[2];
} eqtune_pareto_settings;

eqtune_pareto_settings eqtune_pareto_settings_default(void);

typedef struct {
  double *x;                      /* [dimension] */
  double f[2];                    /* the two objectives */
  eqtune_envelope_summary result; /* the whole evaluation */
} eqtune_pareto_point;

typedef struct {
  size_t dimension;
  size_t count;
  eqtune_pareto_point *points; /* every non-dominated feasible design evaluated, by f[0] ascending */
  double reference[2];         /* the reference point used */
  double hypervolume;          /* of points against reference */
  size_t evaluations;          /* <= search.max_evaluations */
  size_t feasible_evaluations;
  /* both objectives of every feasible design evaluated (the front's among them), in the order
   * evaluated: the dominated cloud behind the front in a report; finite values only */
  size_t cloud_count;
  double *cloud_f;             /* [2 × cloud_count] */
  int interrupted;
  char stages[256];            /* what ran */
} eqtune_pareto_front;

/* Search for the front of objectives[0] vs objectives[1] over the design:
 *  1. the two single-objective extremes (the multistart of global = "auto", 1/5 of the budget
 *     each; the second reuses the first's samples from the evaluation cache);
 *  2. gap filling: augmented Chebyshev sub-searches (COBYLA, a few dozen evaluations each) aimed
 *     at the diagonal of the largest hypervolume gaps between neighbours on the archive front,
 *     ES_BATCH at a time;
 *  3. a polish of the knee (the point of the front nearest the ideal point, normalised).
 * Every evaluation of every stage is offered to the archive; the result is the archive.
 * Returns EQTUNE_OK also when no feasible design was found (count 0) or when interrupted.
 * For a given seed the front is the same bit for bit for any thread count (without max_time_s,
 * which makes it depend on the machine's speed). */
eqtune_status eqtune_pareto_search(const eqtune_design *design, const eqtune_analysis *analysis,
                                   const eqtune_pareto_settings *settings,
                                   eqtune_pareto_front *front, eqtune_error *err);
void eqtune_pareto_front_free(eqtune_pareto_front *front); /* NULL does nothing */

/* ---- a front for people ------------------------------------------------------------------
 *
 * A search keeps every non-dominated design it evaluates: hundreds of points, many a hair
 * apart. These pick the few an engineer reads (docs/cli.md, "eqtune pareto"). `use` (NULL: every
 * point) leaves out points, e.g. designs equal at the printed precision to a neighbour. */

/* The knee of f[count][2] (two minimised objectives, any order): the point nearest the ideal
 * point (the best value of each objective among the used points) in objectives normalised by
 * their range over the used points, in the Chebyshev distance max_k (f_k - best_k) / range_k
 * (an objective of zero range counts 0); the first such point on a tie. (size_t)-1 when no
 * point is used. */
size_t eqtune_pareto_knee(size_t count, const double *f, const int *use);

/* Up to max_shown used points of f[count][2], sorted by f[0] (a front), spread evenly along it:
 * the arc length of the front's polyline through the used points, in objectives normalised by
 * their range, is divided into max_shown - 1 equal parts, and the used point nearest each of
 * the max_shown division points (both ends included) is shown (shown[i] = 1, else 0); at most
 * max_shown points, fewer where two division points fall nearest the same point. Every used
 * point is shown when there are at most max_shown. Returns the number shown. */
size_t eqtune_pareto_spread(size_t count, const double *f, const int *use, size_t max_shown,
                            int *shown);

/* Neighbours on a front whose peak1 or peak2 is not the same peak: the labelling of the two
 * most prominent peaks changed between them (a third peak overtook one), so the objectives
 * jump without a trade-off. For points i and i+1 of the front (by f[0]), peak k changed
 * identity when one has it and the other not, or when its frequency moved by more than
 * 0.1 Hz + band_width_Hz * d, with d the largest change of a design variable as a fraction of
 * its range: a peak that follows the design moves at most about the band over the whole range
 * of a variable. jumps[i] gets bit 0 (peak1) and bit 1 (peak2) set for both points of such a
 * pair; check_mask selects the peaks looked at (bit 0 peak1, bit 1 peak2). */
void eqtune_pareto_peak_jumps(const eqtune_pareto_front *front, const eqtune_design *design,
                              double band_width_Hz, unsigned check_mask, unsigned *jumps);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_PARETO_H */
