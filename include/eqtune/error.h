/* eqtune: status codes and the error record every fallible call fills.
 *
 * Every fallible library call returns an eqtune_status and takes `eqtune_error *err` as its
 * last argument. `err` may be NULL. On failure the call fills err->code and err->msg with one
 * sentence that names what was wrong; outputs are left untouched unless the function says
 * otherwise. The library never prints and never exits.
 */
#ifndef EQTUNE_ERROR_H
#define EQTUNE_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

/* One table builds the enum and the messages (the SUNDIALS pattern). */
#define EQTUNE_STATUS_TABLE(X)                                                       \
  X(EQTUNE_OK, 0, "success")                                                         \
  X(EQTUNE_EINVAL, 1, "invalid argument or problem definition")                      \
  X(EQTUNE_ENOMEM, 2, "out of memory")                                               \
  X(EQTUNE_EIO, 3, "input/output failure")                                           \
  X(EQTUNE_ENUMERIC, 4, "numerical failure (singular system or non-finite result)")  \
  X(EQTUNE_ELAPACK, 5, "LAPACK reported an error")                                   \
  X(EQTUNE_EPARSE, 6, "problem file could not be parsed")                            \
  X(EQTUNE_EINFEASIBLE, 7, "no design satisfies the constraints")                    \
  X(EQTUNE_EINTERRUPTED, 8, "interrupted")

typedef enum {
#define EQTUNE_X_ENUM(name, value, text) name = value,
  EQTUNE_STATUS_TABLE(EQTUNE_X_ENUM)
#undef EQTUNE_X_ENUM
  EQTUNE_STATUS_COUNT
} eqtune_status;

#define EQTUNE_ERROR_MSG_SIZE 512

typedef struct eqtune_error {
  eqtune_status code;
  char msg[EQTUNE_ERROR_MSG_SIZE]; /* one sentence, no trailing newline */
} eqtune_error;

/* Static text for a status code; never NULL. */
const char *eqtune_strerror(eqtune_status code);

/* Clear an error record (code = EQTUNE_OK, empty message). NULL does nothing. */
void eqtune_error_clear(eqtune_error *err);

/* Fill `err` (if not NULL) with `code` and a printf-formatted message; returns `code` so that
 * callers can write `return eqtune_error_set(err, EQTUNE_EINVAL, "...", ...);`. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
eqtune_status eqtune_error_set(eqtune_error *err, eqtune_status code, const char *fmt, ...);

/* The library version, e.g. "0.1.0". */
const char *eqtune_version(void);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_ERROR_H */
