#include "util/format.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

void eqtune_format_number(char *buf, size_t size, double x) {
  if (!isfinite(x)) {
    snprintf(buf, size, "%s", isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
    return;
  }
  if (x == 0.0) x = 0.0; /* no "-0" */
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, x);
    if (prec == 17 || strtod(buf, NULL) == x) return;
  }
}

void eqtune_format_real(char *buf, size_t size, double x) {
  int digits = 1;
  for (; digits < 17; digits++) {
    snprintf(buf, size, "%.*g", digits, x);
    if (!isfinite(x) || strtod(buf, NULL) == x) break;
  }
  /* %g would write 300 as "3e+02": keep every integer digit of moderate numbers. */
  const double a = fabs(x);
  if (a >= 1.0 && a < 1e6) {
    int integer_digits = 1;
    for (double t = a; t >= 10.0; t /= 10.0) integer_digits++;
    if (integer_digits > digits) digits = integer_digits;
  }
  snprintf(buf, size, "%.*g", digits, x);
}

void eqtune_escape_text(char *buf, size_t size, const char *s) {
  size_t used = 0;
  if (size == 0) return;
  for (; *s && used + 5 < size; s++) {
    const unsigned char c = (unsigned char)*s;
    if (c == '\n') used += (size_t)snprintf(buf + used, size - used, "\\n");
    else if (c == '\t') used += (size_t)snprintf(buf + used, size - used, "\\t");
    else if (c == '\r') used += (size_t)snprintf(buf + used, size - used, "\\r");
    else if (c < 0x20 || c == 0x7f) used += (size_t)snprintf(buf + used, size - used, "\\x%02x", c);
    else buf[used++] = (char)c;
  }
  buf[used] = '\0';
}
