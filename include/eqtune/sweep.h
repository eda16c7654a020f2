/* eqtune: parameter sweeps — the objective evaluation on every point of a grid of designs.
 *
 * A sweep varies up to EQTUNE_SWEEP_MAX_AXES design targets (the targets of optimizer.h:
 * `eq1.position_m`, `*.frequency_Hz`, `eq1,eq3.mass_kg`), each over a list of values (an axis).
 * The grid is the Cartesian product of the axes, in row-major order: row i decodes into one
 * index per axis with the LAST axis varying fastest,
 *
 *     idx[a] = (i / stride[a]) % count[a],   stride[last] = 1,  stride[a] = stride[a+1]·count[a+1],
 *
 * so the rows of `--vary A=1,2 --vary B=10,20,30` are (1,10) (1,20) (1,30) (2,10) (2,20) (2,30).
 *
 * Every row is evaluated independently: the base vehicle with the row's values applied
 * (eqtune_design_apply), its envelope and peaks (the same computation as
 * eqtune_objective_evaluate, so a row equals a direct evaluation of its vehicle bit for bit),
 * whether it satisfies the layout constraints, and optionally the largest response at fixed
 * body positions. A row's result depends on nothing but its index: the same rows come out of
 * any number of threads, any block size, any order of blocks.
 *
 * Life cycle: fill an eqtune_sweep_spec; eqtune_sweep_create (validates everything: targets,
 * values, grid size, so that a caller can refuse bad input before writing anything);
 * eqtune_sweep_eval on blocks [i0, i1) of rows, as many times as wanted, from any number of
 * threads at once (the sweep is read-only after creation); eqtune_sweep_destroy.
 *
 * Computing and writing are separate on purpose. A caller streams a grid of any size in
 * bounded memory by evaluating blocks in order and writing each before the next. A distributed
 * caller (MPI) creates the same sweep on every rank from the same inputs (creation is
 * deterministic), lets rank r evaluate the blocks b = r, r + N, r + 2N, … (rows
 * [b·B, min((b+1)·B, rows))), and sends them to rank 0, which writes the blocks in order; the
 * output is then the serial output byte for byte. eqtune_sweep_row and eqtune_sweep_at are
 * plain data (no pointers): a block can be sent as raw bytes between identical binaries.
 *
 * Threads: eqtune_sweep_eval runs one block on `threads` OpenMP threads when the library is
 * built with OpenMP (CMake finds it; -DEQTUNE_OPENMP=OFF builds without), else on the calling
 * thread. The library keeps no global state.
 */
#ifndef EQTUNE_SWEEP_H
#define EQTUNE_SWEEP_H

#include <stddef.h>

#include "eqtune/envelope.h"
#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/objective.h"
#include "eqtune/optimizer.h"

#ifdef __cplusplus
extern "C" {
#endif

#define EQTUNE_SWEEP_MAX_AXES 5
#define EQTUNE_SWEEP_MAX_AXIS_VALUES 10000000 /* values per axis, 1e7 */
#define EQTUNE_SWEEP_MAX_ROWS 1000000000      /* grid points, 1e9 */
#define EQTUNE_SWEEP_TARGET_SIZE 256          /* as eqtune_variable_spec.target */

/* ---- axes ------------------------------------------------------------------------------ */

typedef struct {
  char target[EQTUNE_SWEEP_TARGET_SIZE]; /* "eq1.position_m", "*.frequency_Hz", "eq1,eq3.mass_kg" */
  size_t count;                          /* 1 .. EQTUNE_SWEEP_MAX_AXIS_VALUES */
  double *values;                        /* [count], finite, in grid order; owned by the axis */
} eqtune_sweep_axis;

/* Parse the values of an axis (the text after '=' of `--vary`):
 *   "START:STOP:STEP"  START + k·STEP for k = 0, 1, … while START + k·STEP <= STOP + 1e-9·STEP,
 *                      each computed from k (never accumulated); a last value that lands beyond
 *                      STOP (by at most 1e-9·STEP, rounding) is STOP itself, so that 0:0.3:0.1
 *                      gives 0, 0.1, 0.2, 0.3 and never a value past the range the user wrote.
 *                      STEP > 0, START <= STOP, all finite.
 *   "v1,v2,..."        the values as listed (any order; one value is a list of one).
 * At most EQTUNE_SWEEP_MAX_AXIS_VALUES values (checked before anything is allocated).
 * On success *values is a new array (free()) of *count values. On failure (EQTUNE_EINVAL with a
 * message that quotes the text, EQTUNE_ENOMEM) the outputs are untouched. */
eqtune_status eqtune_sweep_values_parse(const char *text, double **values, size_t *count,
                                        eqtune_error *err);

/* Parse "TARGET=VALUES" into `axis` (target copied; values as eqtune_sweep_values_parse).
 * The target is checked for form only (non-empty, shorter than EQTUNE_SWEEP_TARGET_SIZE);
 * whether it names units of the vehicle is checked by eqtune_sweep_create. On failure the axis
 * is untouched. */
eqtune_status eqtune_sweep_axis_parse(const char *text, eqtune_sweep_axis *axis,
                                      eqtune_error *err);

/* Free an axis' values and zero it. NULL does nothing. */
void eqtune_sweep_axis_free(eqtune_sweep_axis *axis);

/* ---- the sweep --------------------------------------------------------------------------- */

typedef struct {
  const eqtune_vehicle *vehicle;   /* the base vehicle (copied); must be valid */
  const eqtune_analysis *analysis; /* copied; must be valid for the body */
  /* Layout constraints that decide eqtune_sweep_row.feasible (copied, keep-out zones too);
   * NULL: every row is feasible. */
  const eqtune_constraint_spec *constraints;
  size_t axis_count;               /* 1 .. EQTUNE_SWEEP_MAX_AXES */
  const eqtune_sweep_axis *axes;   /* [axis_count] (copied) */
  size_t at_count;                 /* body positions for eqtune_sweep_at; 0 = none */
  const double *at_m;              /* [at_count], each in [0, L] (copied) */
  /* An objective of the objective table to evaluate on every row (eqtune_sweep_row.objective;
   * copied; a comfort kind's track and comfort settings are borrowed and must outlive the
   * sweep); NULL: none (the row's objective is NaN). */
  const eqtune_objective_spec *objective;
} eqtune_sweep_spec;

/* All zero / NULL: fill in vehicle, analysis and the axes. */
eqtune_sweep_spec eqtune_sweep_spec_default(void);

typedef struct eqtune_sweep eqtune_sweep;

/* Validate and build a sweep. Refused with EQTUNE_EINVAL and a message naming the target:
 * no axis or more than EQTUNE_SWEEP_MAX_AXES; an axis without values or with non-finite ones;
 * a target that does not resolve (unknown unit, unknown parameter, a rigid unit's
 * frequency_Hz); two axes that set the same parameter of the same unit; a value that makes the
 * vehicle invalid (a position off the body, a mass <= 0, …: every value range is checked, so
 * that no row can fail validation later); a grid of more than EQTUNE_SWEEP_MAX_ROWS points;
 * an --at position off the body; an invalid base vehicle or analysis. On failure *out is
 * untouched. */
eqtune_status eqtune_sweep_create(const eqtune_sweep_spec *spec, eqtune_sweep **out,
                                  eqtune_error *err);
void eqtune_sweep_destroy(eqtune_sweep *sweep); /* NULL does nothing */

size_t eqtune_sweep_row_count(const eqtune_sweep *sweep);  /* product of the axis counts */
size_t eqtune_sweep_axis_count(const eqtune_sweep *sweep);
const eqtune_sweep_axis *eqtune_sweep_axis_at(const eqtune_sweep *sweep, size_t a); /* borrowed */
size_t eqtune_sweep_at_count(const eqtune_sweep *sweep);
const double *eqtune_sweep_at_points(const eqtune_sweep *sweep); /* [at_count], borrowed */
int eqtune_sweep_has_constraints(const eqtune_sweep *sweep);

/* Row `row` (< row count) decoded: one index per axis (idx[axis_count]) and the values
 * (values[axis_count]). Either pointer may be NULL. */
void eqtune_sweep_row_decode(const eqtune_sweep *sweep, size_t row, size_t *idx, double *values);

/* One evaluated row. Plain data: no pointers, padding zeroed (rows can be compared with
 * memcmp and sent as bytes). */
typedef struct {
  size_t index;                          /* the row number in grid order */
  double values[EQTUNE_SWEEP_MAX_AXES];  /* [axis_count] used, the rest 0 */
  eqtune_envelope_summary result;        /* envelope_max, peak1, peak2 (eqtune_envelope_summarize) */
  int feasible;                          /* 1 if the row's vehicle satisfies the constraints
                                          * (always 1 without constraints), else 0 */
  double objective;                      /* the spec's objective (eqtune_objective_evaluate),
                                          * NaN without one */
  long violated_first;                   /* the first violated constraint, an index into
                                          * eqtune_constraints_eval's values; -1 if feasible */
  size_t violated_count;                 /* how many are violated */
} eqtune_sweep_row;

/* The largest response at one --at position: max over the band grid (not refined) of
 * |H(x, f)| of the analysis quantity, and the grid frequency where it sits (the lowest one if
 * several tie exactly). */
typedef struct {
  double max;           /* units of the analysis quantity */
  double frequency_Hz;
} eqtune_sweep_at;

/* The number of threads eqtune_sweep_eval uses for `threads`: 1 if the library was built
 * without OpenMP; else `threads` if > 0, and every processor (omp_get_num_procs) if <= 0. */
int eqtune_sweep_threads(int threads);

/* Evaluate rows [i0, i1) (i0 <= i1 <= row count) into rows[i1 − i0] and, when the sweep has
 * --at points, at[(i1 − i0)·at_count] (row r's points at at[(r − i0)·at_count + k]; NULL when
 * at_count is 0). `threads` as eqtune_sweep_threads (1 = the calling thread only). Rows are
 * handed out to the threads dynamically; each thread allocates its scratch once per call (plus
 * what building a row's model and workspace takes), never shares it, and writes only its own
 * rows, so the output does not depend on the number of threads.
 * Failure (a numerical failure of some row, EQTUNE_ENOMEM): the error of the lowest failing
 * row index is reported, naming the row and its values; the contents of rows/at are then
 * unspecified. */
eqtune_status eqtune_sweep_eval(const eqtune_sweep *sweep, size_t i0, size_t i1, int threads,
                                eqtune_sweep_row *rows, eqtune_sweep_at *at, eqtune_error *err);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_SWEEP_H */
