#include "util/format.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

/* The reference: %.15g, %.16g, %.17g, the first that reads back as x. */
static void format_number_reference(char *buf, size_t size, double x) {
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, x);
    if (prec == 17 || strtod(buf, NULL) == x) return;
  }
}

#if defined(__SIZEOF_INT128__)
typedef unsigned __int128 u128;

static const uint64_t POW10[20] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL,
                                   10000000ULL, 100000000ULL, 1000000000ULL, 10000000000ULL,
                                   100000000000ULL, 1000000000000ULL, 10000000000000ULL,
                                   100000000000000ULL, 1000000000000000ULL,
                                   10000000000000000ULL, 100000000000000000ULL,
                                   1000000000000000000ULL, 10000000000000000000ULL};

/* The same text as the reference for 1e-4 <= |x| < 1e15, in exact integer arithmetic: with
 * x = m·2^−s (m < 2^53, 3 <= s <= 66 in this range) and k = 16 − E (E the decimal exponent,
 * 2 <= k <= 20), V = m·10^k < 2^120 is x·10^k·2^s exactly, so the 17 leading digits, the
 * correctly rounded 15-, 16- and 17-digit decimals (ties to even, as glibc's printf in the
 * default rounding mode) and whether each reads back as x (strtod: nearest, ties to even) are
 * all exact comparisons of 128-bit integers. Returns 0 where it does not apply. */
static int format_number_fast(char *buf, size_t size, double x) {
  const double a = fabs(x);
  if (!(a >= 1e-4 && a < 1e15) || size < 32) return 0;
  int e2;
  const double fr = frexp(a, &e2); /* a = fr·2^e2, fr in [0.5, 1) */
  const uint64_t m = (uint64_t)ldexp(fr, 53);
  const int s = 53 - e2;
  if (s < 3 || s > 66) return 0;
  int E = (int)floor(log10(a)); /* may be off by one near powers of 10: checked below */
  u128 V, q;
  for (int tries = 0;; tries++) {
    const int k = 16 - E;
    if (k < 1 || k > 21 || tries > 2) return 0;
    V = k <= 19 ? (u128)m * POW10[k] : (u128)m * POW10[19] * (k == 20 ? 10u : 100u);
    q = V >> s; /* floor(x·10^k): 17 digits when E is right */
    if (q < (u128)POW10[16]) E--;
    else if (q >= (u128)POW10[17]) E++;
    else break;
  }
  const int k = 16 - E;
  const u128 rem = V - (q << s);
  const uint64_t q64 = (uint64_t)q; /* < 10^17: 64-bit divisions below */
  const u128 tenk = k <= 19 ? (u128)POW10[k] : (u128)POW10[19] * (k == 20 ? 10u : 100u);
  uint64_t digits = 0;
  int p = 15, X = E;
  for (; p <= 17; p++) {
    /* correctly rounded p digits: N = round(q / D) with D = 10^{17−p}, in units of 2^−s */
    const uint64_t D = POW10[17 - p];
    uint64_t N = q64 / D;
    const u128 r = (u128)(q64 % D) << s | rem; /* V − N·D·2^s: rem < 2^s */
    const u128 half = (u128)D << s;                     /* compared with 2r */
    if (2 * r > half || (2 * r == half && (N & 1))) N++;
    /* read back: the decimal N·D vs x, both ×10^k·2^s: |N·D·2^s − V| against half the gap to
     * the neighbouring double (10^k/2 in these units; 10^k/4 below a power of two) */
    const u128 d = ((u128)N * D) << s;
    const int below = d < V;
    const u128 diff = below ? V - d : d - V;
    const int pow2 = m == (1ULL << 52);
    int back;
    if (below && pow2) back = 4 * diff < tenk || (4 * diff == tenk && !(m & 1));
    else back = 2 * diff < tenk || (2 * diff == tenk && !(m & 1));
    if (back || p == 17) {
      digits = N;
      X = E;
      if (N == POW10[p]) { /* rounded up to a new digit: 10^p → 1 followed by zeros */
        digits = POW10[p - 1];
        X = E + 1;
      }
      break;
    }
  }
  /* %.{p}g: p significant digits, exponent form when X < −4 or X >= p, trailing zeros (and a
   * bare point) removed */
  char dig[24];
  for (int i = p - 1; i >= 0; i--) {
    dig[i] = (char)('0' + digits % 10);
    digits /= 10;
  }
  int nd = p;
  while (nd > 1 && dig[nd - 1] == '0') nd--;
  char *o = buf;
  if (x < 0) *o++ = '-';
  if (X < -4 || X >= p) {
    *o++ = dig[0];
    if (nd > 1) {
      *o++ = '.';
      for (int i = 1; i < nd; i++) *o++ = dig[i];
    }
    *o++ = 'e';
    *o++ = X < 0 ? '-' : '+';
    const int ax = X < 0 ? -X : X;
    if (ax >= 100) *o++ = (char)('0' + ax / 100);
    *o++ = (char)('0' + ax / 10 % 10);
    *o++ = (char)('0' + ax % 10);
  } else if (X >= 0) {
    for (int i = 0; i <= X; i++) *o++ = i < nd ? dig[i] : '0';
    if (nd > X + 1) {
      *o++ = '.';
      for (int i = X + 1; i < nd; i++) *o++ = dig[i];
    }
  } else {
    *o++ = '0';
    *o++ = '.';
    for (int i = 0; i < -X - 1; i++) *o++ = '0';
    for (int i = 0; i < nd; i++) *o++ = dig[i];
  }
  *o = '\0';
  return 1;
}
#else
static int format_number_fast(char *buf, size_t size, double x) {
  (void)buf, (void)size, (void)x;
  return 0;
}
#endif

void eqt_format_number(char *buf, size_t size, double x) {
  if (!isfinite(x)) {
    snprintf(buf, size, "%s", isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
    return;
  }
  if (x == 0.0) { /* "0", as %.15g writes it; no "-0" */
    if (size >= 2) {
      buf[0] = '0';
      buf[1] = '\0';
    } else if (size == 1) {
      buf[0] = '\0';
    }
    return;
  }
  if (format_number_fast(buf, size, x)) return;
  format_number_reference(buf, size, x);
}

void eqt_format_real(char *buf, size_t size, double x) {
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

void eqt_escape_text(char *buf, size_t size, const char *s) {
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
