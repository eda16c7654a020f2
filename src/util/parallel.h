/* One parallel loop over indexed jobs, for every module that runs independent jobs on threads
 * (the rows of a sweep, the cases and samples of a robust evaluation). */
#ifndef EQTUNE_UTIL_PARALLEL_H
#define EQTUNE_UTIL_PARALLEL_H

#include <stddef.h>

#include "eqtune/error.h"

/* Job i of the loop on thread `thread` (0 <= thread < the loop's thread count: the index of the
 * caller's per-thread scratch). Writes only what belongs to job i and to thread's scratch. */
typedef eqtune_status (*eqtune_parallel_job)(void *user, size_t i, size_t thread,
                                             eqtune_error *err);

/* Runs job(user, i, thread, err) for i in [0, n) on `threads` threads (OpenMP, jobs handed out
 * one at a time: they cost milliseconds and vary; one thread, or a build without OpenMP: in
 * the caller, in index order, stopping at the first failure). A job above a failing index
 * already found may be skipped.
 *
 * Returns EQTUNE_OK when every job succeeded; otherwise the status of the lowest failing index,
 * its error in *err and the index in *failed (both when not NULL). The lowest, not the first
 * in time: the outcome does not depend on the scheduling or the thread count. */
eqtune_status eqt_parallel_for(size_t n, size_t threads, eqtune_parallel_job job, void *user,
                                  size_t *failed, eqtune_error *err);

#endif
