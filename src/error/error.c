#include "eqtune/error.h"

#include <stdarg.h>
#include <stdio.h>

#ifndef EQTUNE_VERSION_STRING
#define EQTUNE_VERSION_STRING "unknown"
#endif

const char *eqtune_strerror(eqtune_status code) {
  switch (code) {
#define EQTUNE_X_CASE(name, value, text) \
  case name:                             \
    return text;
    EQTUNE_STATUS_TABLE(EQTUNE_X_CASE)
#undef EQTUNE_X_CASE
  default:
    return "unknown status";
  }
}

void eqtune_error_clear(eqtune_error *err) {
  if (!err) return;
  err->code = EQTUNE_OK;
  err->msg[0] = '\0';
}

eqtune_status eqtune_error_set(eqtune_error *err, eqtune_status code, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    err->code = code;
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
  }
  return code;
}

const char *eqtune_version(void) { return EQTUNE_VERSION_STRING; }
