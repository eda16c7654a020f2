/* Problem files: read (libconfig), apply --set overrides, validate, map to eqtune_problem.
 *
 * The key list, defaults and rules are documented for users in docs/problem-format.md; keep
 * the two in step. Physical rules of the vehicle and the analysis are not repeated here:
 * eqtune_vehicle_check (model.c) and eqtune_analysis_check (analysis.c) decide, and this file
 * only points their findings at a line.
 *
 * Every message has the form  FILE:LINE: KEY: found WHAT, expected WHAT  (spec §3, exit 2).
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"

enum { MAX_INCLUDE_DEPTH = 10 };            /* libconfig's own limit */
#define MAX_SOURCE_BYTES ((size_t)64 << 20) /* a problem file is a few kB; this stops runaways */

/* ---- small helpers ------------------------------------------------------------------------ */

static char *dup_string(const char *s) {
  const size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

static int is_alpha(int c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
static int is_digit(int c) { return c >= '0' && c <= '9'; }
static int is_xdigit(int c) {
  return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}

/* ---- source text: reading, @include expansion, integer rewrite ----------------------------- */

void eqtune_cfg_source_free(eqtune_cfg_source *s) {
  free(s->text);
  free(s->lines);
  for (size_t i = 0; i < s->file_count; i++) free(s->files[i]);
  free(s->files);
  free(s->include_dir);
  memset(s, 0, sizeof *s);
}

static int source_add_file(eqtune_cfg_source *s, const char *name) {
  if (s->file_count == s->file_cap) {
    size_t cap = s->file_cap ? 2 * s->file_cap : 4;
    char **files = realloc(s->files, cap * sizeof *files);
    if (!files) return 0;
    s->files = files;
    s->file_cap = cap;
  }
  if (!(s->files[s->file_count] = dup_string(name))) return 0;
  s->file_count++;
  return 1;
}

/* The origin of line `line` (1-based) of the combined text. libconfig may report the line
 * after the last one (an error at the end of the text). */
static eqtune_cfg_origin source_origin(const eqtune_cfg_source *s, unsigned line) {
  eqtune_cfg_origin o = {0, line, 0};
  if (line == 0 || s->line_count == 0) return o;
  if (line <= s->line_count) return s->lines[line - 1];
  o = s->lines[s->line_count - 1];
  o.line += line - (unsigned)s->line_count;
  return o;
}

/* "FILE:LINE" and, for included files, " (in a file included from TOP:LINE)". */
static void origin_text(const eqtune_cfg_source *s, eqtune_cfg_origin o, char *loc, size_t loc_size,
                        char *suffix, size_t suffix_size) {
  const char *file = o.file < s->file_count ? s->files[o.file] : "?";
  if (o.line)
    snprintf(loc, loc_size, "%s:%u", file, o.line);
  else
    snprintf(loc, loc_size, "%s", file);
  if (o.site && o.file != 0 && s->file_count)
    snprintf(suffix, suffix_size, " (in a file included from %s:%u)", s->files[0], o.site);
  else
    suffix[0] = '\0';
}

static eqtune_status source_error(const eqtune_cfg_source *s, eqtune_cfg_origin o,
                                  eqtune_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static eqtune_status source_error(const eqtune_cfg_source *s, eqtune_cfg_origin o,
                                  eqtune_error *err, const char *fmt, ...) {
  char loc[320], suffix[320], what[300];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  origin_text(s, o, loc, sizeof loc, suffix, sizeof suffix);
  return eqtune_error_set(err, EQTUNE_EPARSE, "%s: syntax error: %s%s", loc, what, suffix);
}

/* Append one character that comes from `o`; a new output line records its origin. */
static int put(eqtune_cfg_source *s, char c, eqtune_cfg_origin o) {
  if (s->len + 2 > s->cap) {
    if (s->len + 2 > MAX_SOURCE_BYTES) return 0;
    size_t cap = s->cap ? 2 * s->cap : 4096;
    char *text = realloc(s->text, cap);
    if (!text) return 0;
    s->text = text;
    s->cap = cap;
  }
  if (s->at_line_start) {
    if (s->line_count == s->line_cap) {
      size_t cap = s->line_cap ? 2 * s->line_cap : 256;
      eqtune_cfg_origin *lines = realloc(s->lines, cap * sizeof *lines);
      if (!lines) return 0;
      s->lines = lines;
      s->line_cap = cap;
    }
    s->lines[s->line_count++] = o;
    s->at_line_start = 0;
  }
  s->text[s->len++] = c;
  s->text[s->len] = '\0';
  if (c == '\n') s->at_line_start = 1;
  return 1;
}

static int put_text(eqtune_cfg_source *s, const char *t, size_t n, eqtune_cfg_origin o) {
  for (size_t i = 0; i < n; i++)
    if (!put(s, t[i], o)) return 0;
  return 1;
}

typedef enum { NUM_NONE, NUM_INT, NUM_INT64, NUM_HEX, NUM_HEX64, NUM_FLOAT } num_kind;

static size_t skip_digits(const char *p, size_t n, size_t i) {
  while (i < n && is_digit(p[i])) i++;
  return i;
}

static size_t skip_exponent(const char *p, size_t n, size_t i) {
  if (i < n && (p[i] == 'e' || p[i] == 'E')) {
    size_t k = i + 1;
    if (k < n && (p[k] == '+' || p[k] == '-')) k++;
    size_t m = skip_digits(p, n, k);
    if (m > k) return m;
  }
  return i;
}

/* Length of the number token at p, by the longest-match rules of libconfig's scanner:
 *   integer [-+]?[0-9]+   integer64 [-+]?[0-9]+L(L)?   hex 0[Xx][0-9A-Fa-f]+   hex64 hex L(L)?
 *   float ([-+]?([0-9]*)?\.[0-9]*([eE][-+]?[0-9]+)?)|([-+]?([0-9]+)(\.[0-9]*)?[eE][-+]?[0-9]+) */
static size_t number_token(const char *p, size_t n, num_kind *kind) {
  size_t best = 0;
  *kind = NUM_NONE;
  const size_t s = (n > 0 && (p[0] == '-' || p[0] == '+')) ? 1 : 0;
  const size_t d = skip_digits(p, n, s);
  if (d > s) {
    best = d;
    *kind = NUM_INT;
    if (d < n && p[d] == 'L') {
      best = d + 1 + (d + 1 < n && p[d + 1] == 'L');
      *kind = NUM_INT64;
    }
  }
  if (n > 2 && p[0] == '0' && (p[1] == 'x' || p[1] == 'X') && is_xdigit(p[2])) {
    size_t h = 2;
    while (h < n && is_xdigit(p[h])) h++;
    num_kind k = NUM_HEX;
    if (h < n && p[h] == 'L') {
      h += 1 + (h + 1 < n && p[h + 1] == 'L');
      k = NUM_HEX64;
    }
    if (h > best) best = h, *kind = k;
  }
  if (d < n && p[d] == '.') { /* float, first form */
    size_t f = skip_exponent(p, n, skip_digits(p, n, d + 1));
    if (f > best) best = f, *kind = NUM_FLOAT;
  }
  if (d > s) { /* float, second form: the exponent is required */
    size_t k = d;
    if (k < n && p[k] == '.') k = skip_digits(p, n, k + 1);
    size_t f = skip_exponent(p, n, k);
    if (f > k && f > best) best = f, *kind = NUM_FLOAT;
  }
  return best;
}

/* Emit the number token t[0..len) so that libconfig 1.5 reads its true value:
 *  - inside [ ] every integer becomes a real ("3" -> "3.0"), as arrays must not mix types;
 *  - elsewhere an integer beyond 32 bits becomes int64 ("5301000000" -> "5301000000L"), or a
 *    real beyond 64 bits; hex beyond 32 bits gets its L (libconfig would wrap it).
 * Returns 0 (with *overflow = 1 for hex beyond int64) when the token cannot be kept. */
static int put_number(eqtune_cfg_source *s, const char *t, size_t len, num_kind kind,
                      eqtune_cfg_origin o, int *overflow) {
  char digits[72];
  size_t body = len;
  *overflow = 0;
  if (kind == NUM_FLOAT) return put_text(s, t, len, o);
  while (body > 0 && t[body - 1] == 'L') body--;
  const int in_array = s->bracket_depth > 0;
  const int fits = body < sizeof digits;
  if (fits) {
    memcpy(digits, t, body);
    digits[body] = '\0';
  }
  if (kind == NUM_HEX || kind == NUM_HEX64) {
    errno = 0;
    unsigned long long v = fits ? strtoull(digits, NULL, 16) : ULLONG_MAX;
    if (!fits || errno == ERANGE || v > (unsigned long long)LLONG_MAX) {
      *overflow = 1;
      return 0;
    }
    if (in_array) {
      char real[40];
      int w = snprintf(real, sizeof real, "%llu.0", v);
      return put_text(s, real, (size_t)w, o);
    }
    if (!put_text(s, t, len, o)) return 0;
    return kind == NUM_HEX && v > (unsigned long long)INT_MAX ? put(s, 'L', o) : 1;
  }
  /* Decimal. */
  errno = 0;
  long long v = fits ? strtoll(digits, NULL, 10) : 0;
  const int fits64 = fits && errno != ERANGE;
  if (!put_text(s, t, in_array || !fits64 ? body : len, o)) return 0;
  if (in_array || !fits64) return put_text(s, ".0", 2, o);
  if (kind == NUM_INT && (v < INT_MIN || v > INT_MAX)) return put(s, 'L', o);
  return 1;
}

typedef enum { ST_INITIAL, ST_STRING, ST_BLOCK_COMMENT, ST_LINE_COMMENT } lex_state;

static eqtune_status expand(eqtune_cfg_source *s, const char *buf, size_t len, unsigned file,
                            unsigned site, int depth, eqtune_error *err);

static eqtune_status too_large(const eqtune_cfg_source *s, eqtune_cfg_origin o, eqtune_error *err) {
  if (s->len + 2 > MAX_SOURCE_BYTES)
    return source_error(s, o, err, "the problem text (with its @include files) exceeds %zu MiB",
                        MAX_SOURCE_BYTES >> 20);
  return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", s->files[0]);
}

typedef enum { READ_OK, READ_IO, READ_NOMEM, READ_TOO_LARGE } read_result;

/* Read a whole stream. On READ_IO, *error_number is errno. */
static read_result read_stream(FILE *fp, char **out, size_t *out_len, int *error_number) {
  size_t len = 0, cap = 0;
  char *buf = NULL;
  for (;;) {
    if (cap - len < 4096) {
      if (cap >= MAX_SOURCE_BYTES) {
        free(buf);
        return READ_TOO_LARGE;
      }
      size_t ncap = cap ? 2 * cap : 8192;
      char *nbuf = realloc(buf, ncap);
      if (!nbuf) {
        free(buf);
        return READ_NOMEM;
      }
      buf = nbuf;
      cap = ncap;
    }
    errno = 0;
    size_t got = fread(buf + len, 1, cap - len - 1, fp);
    len += got;
    if (got == 0) break;
  }
  if (ferror(fp)) {
    *error_number = errno ? errno : EIO;
    free(buf);
    return READ_IO;
  }
  buf[len] = '\0';
  *out = buf;
  *out_len = len;
  return READ_OK;
}

/* @include "NAME" at the start of a line (libconfig: ^[ \t]*@include[ \t]+\"). Returns the
 * offset after the closing quote, or 0 if this line is not an include. */
static size_t include_directive(const char *buf, size_t len, size_t i, char *name, size_t name_size,
                                int *bad) {
  size_t j = i, k, used = 0;
  *bad = 0;
  while (j < len && (buf[j] == ' ' || buf[j] == '\t')) j++;
  if (len - j < 8 || memcmp(buf + j, "@include", 8) != 0) return 0;
  k = j + 8;
  while (k < len && (buf[k] == ' ' || buf[k] == '\t')) k++;
  if (k == j + 8 || k >= len || buf[k] != '"') return 0;
  for (k++; k < len && buf[k] != '"'; k++) {
    char c = buf[k];
    if (c == '\\' && k + 1 < len && (buf[k + 1] == '\\' || buf[k + 1] == '"')) c = buf[++k];
    if (c == '\n' || used + 1 >= name_size) break;
    name[used++] = c;
  }
  name[used] = '\0';
  if (k >= len || buf[k] != '"' || used == 0) {
    *bad = 1;
    return 0;
  }
  return k + 1;
}

static eqtune_status include_file(eqtune_cfg_source *s, const char *name, eqtune_cfg_origin at,
                                  int depth, eqtune_error *err) {
  char path[4096];
  char *data = NULL;
  size_t len = 0;
  int error_number = 0;
  if (depth + 1 > MAX_INCLUDE_DEPTH)
    return source_error(s, at, err, "include file nesting too deep (more than %d levels)",
                        MAX_INCLUDE_DEPTH);
  /* Relative names resolve in the top problem file's directory, as libconfig does with its
   * include_dir set to that directory. */
  if (name[0] == '/' || !s->include_dir)
    snprintf(path, sizeof path, "%s", name);
  else
    snprintf(path, sizeof path, "%s/%s", s->include_dir, name);
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    const char *why = strerror(errno);
    if (strcmp(path, name) == 0)
      return source_error(s, at, err, "cannot open include file \"%.200s\": %s", name, why);
    return source_error(s, at, err, "cannot open include file \"%.200s\" (%.200s): %s", name, path,
                        why);
  }
  read_result r = read_stream(fp, &data, &len, &error_number);
  fclose(fp);
  if (r == READ_IO)
    return source_error(s, at, err, "cannot read include file \"%.200s\": %s", name,
                        strerror(error_number));
  if (r == READ_TOO_LARGE)
    return source_error(s, at, err, "include file \"%.200s\" exceeds %zu MiB", name,
                        MAX_SOURCE_BYTES >> 20);
  if (r == READ_NOMEM || !source_add_file(s, path)) {
    free(data);
    return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", s->files[0]);
  }
  const unsigned child = (unsigned)(s->file_count - 1);
  eqtune_status st = expand(s, data, len, child, at.site ? at.site : at.line, depth + 1, err);
  free(data);
  /* The rest of the @include line continues on a line of its own. */
  if (st == EQTUNE_OK && !s->at_line_start && !put(s, '\n', at)) st = too_large(s, at, err);
  return st;
}

/* Copy one file into the combined text, expanding includes and rewriting integers. The lexer
 * mirrors libconfig's start conditions (strings, comments) so that neither an @include nor a
 * number is seen where libconfig would not see one. */
static eqtune_status expand(eqtune_cfg_source *s, const char *buf, size_t len, unsigned file,
                            unsigned site, int depth, eqtune_error *err) {
  eqtune_cfg_origin o = {file, 1, site};
  lex_state state = ST_INITIAL;
  unsigned opened = 0; /* line where the current string or comment began */
  int line_start = 1;
  const char *nul = memchr(buf, '\0', len);
  if (nul) {
    for (const char *c = buf; c < nul; c++) o.line += *c == '\n';
    return source_error(s, o, err, "NUL byte in the file (is it a text file?)");
  }
  for (size_t i = 0; i < len;) {
    char c = buf[i];
    if (line_start && state == ST_INITIAL && s->allow_include) {
      char name[1024];
      int bad;
      size_t next = include_directive(buf, len, i, name, sizeof name, &bad);
      if (bad)
        return source_error(s, o, err, "@include needs a file name in \"quotes\" on one line");
      if (next) {
        eqtune_status st = include_file(s, name, o, depth, err);
        if (st != EQTUNE_OK) return st;
        i = next;
        line_start = 0;
        continue;
      }
    }
    line_start = 0;
    switch (state) {
    case ST_STRING:
      if (c == '\\' && i + 1 < len && buf[i + 1] != '\n') {
        if (!put(s, c, o)) return too_large(s, o, err);
        c = buf[++i];
      } else if (c == '"') {
        state = ST_INITIAL;
      }
      break;
    case ST_BLOCK_COMMENT:
      if (c == '*' && i + 1 < len && buf[i + 1] == '/') {
        if (!put(s, c, o)) return too_large(s, o, err);
        c = buf[++i];
        state = ST_INITIAL;
      }
      break;
    case ST_LINE_COMMENT:
      if (c == '\n') state = ST_INITIAL;
      break;
    case ST_INITIAL: {
      const char next = i + 1 < len ? buf[i + 1] : '\0';
      num_kind kind;
      size_t n;
      if (c == '"') {
        state = ST_STRING;
        opened = o.line;
      } else if (c == '#' || (c == '/' && next == '/')) {
        state = ST_LINE_COMMENT;
      } else if (c == '/' && next == '*') {
        if (!put(s, c, o)) return too_large(s, o, err);
        c = buf[++i];
        state = ST_BLOCK_COMMENT;
        opened = o.line;
      } else if (c == '[') {
        s->bracket_depth++;
      } else if (c == ']') {
        if (s->bracket_depth > 0) s->bracket_depth--;
      } else if (is_alpha(c) || c == '*') {
        /* A name ([A-Za-z*][-A-Za-z0-9_*]*): its digits and '-' are not numbers. */
        size_t j = i + 1;
        while (j < len && (is_alpha(buf[j]) || is_digit(buf[j]) || buf[j] == '-' || buf[j] == '_' ||
                           buf[j] == '*'))
          j++;
        if (!put_text(s, buf + i, j - i, o)) return too_large(s, o, err);
        i = j;
        continue;
      } else if ((is_digit(c) || c == '-' || c == '+' || c == '.') &&
                 (n = number_token(buf + i, len - i, &kind)) > 0) {
        int overflow;
        if (!put_number(s, buf + i, n, kind, o, &overflow)) {
          if (overflow)
            return source_error(s, o, err, "integer %.*s is out of range (at most 64 bits)",
                                (int)(n < 40 ? n : 40), buf + i);
          return too_large(s, o, err);
        }
        i += n;
        continue;
      }
      break;
    }
    }
    if (!put(s, c, o)) return too_large(s, o, err);
    if (c == '\n') {
      o.line++;
      line_start = 1;
    }
    i++;
  }
  /* libconfig would take an unclosed comment as the end of the file, silently dropping what
   * follows, and an unclosed string spills into the including file. */
  if (state == ST_STRING || state == ST_BLOCK_COMMENT) {
    o.line = opened;
    return source_error(s, o, err, "%s opened here is never closed",
                        state == ST_STRING ? "the string" : "the /* comment");
  }
  return EQTUNE_OK;
}

static void source_init(eqtune_cfg_source *s, int allow_include) {
  memset(s, 0, sizeof *s);
  s->allow_include = allow_include;
  s->at_line_start = 1;
}

static eqtune_status source_finish(eqtune_cfg_source *s, eqtune_error *err) {
  eqtune_cfg_origin o = {0, 0, 0};
  /* An empty text still needs its terminating NUL. */
  if (!s->text) {
    s->text = calloc(1, 1);
    if (!s->text) return too_large(s, o, err);
    s->cap = 1;
  }
  return EQTUNE_OK;
}

eqtune_status eqtune_cfg_source_text(eqtune_cfg_source *s, const char *text, const char *display,
                                     eqtune_error *err) {
  source_init(s, 0);
  if (!source_add_file(s, display))
    return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
  eqtune_status st = expand(s, text, strlen(text), 0, 0, 0, err);
  return st != EQTUNE_OK ? st : source_finish(s, err);
}

eqtune_status eqtune_cfg_source_load(eqtune_cfg_source *s, const char *path, const char *display,
                                     eqtune_error *err) {
  char *data = NULL;
  size_t len = 0;
  int error_number = 0;
  source_init(s, 1);
  if (!source_add_file(s, display))
    return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
  const int is_stdin = strcmp(path, "-") == 0;
  const char *slash = is_stdin ? NULL : strrchr(path, '/');
  if (slash) {
    const size_t n = slash == path ? 1 : (size_t)(slash - path);
    if (!(s->include_dir = malloc(n + 1)))
      return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
    memcpy(s->include_dir, path, n);
    s->include_dir[n] = '\0';
  }
  FILE *fp = is_stdin ? stdin : fopen(path, "rb");
  if (!fp)
    return eqtune_error_set(err, EQTUNE_EIO, "%s: cannot read: %s", display, strerror(errno));
  read_result r = read_stream(fp, &data, &len, &error_number);
  if (!is_stdin) fclose(fp);
  switch (r) {
  case READ_IO:
    return eqtune_error_set(err, EQTUNE_EIO, "%s: cannot read: %s", display,
                            strerror(error_number));
  case READ_TOO_LARGE:
    return eqtune_error_set(err, EQTUNE_EIO, "%s: cannot read: larger than %zu MiB", display,
                            MAX_SOURCE_BYTES >> 20);
  case READ_NOMEM: return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
  case READ_OK: break;
  }
  eqtune_status st = expand(s, data, len, 0, 0, 0, err);
  free(data);
  return st != EQTUNE_OK ? st : source_finish(s, err);
}

/* ---- validation messages ------------------------------------------------------------------ */

typedef struct {
  const eqtune_cfg_source *src;
  const config_setting_t *root;
  eqtune_error *err;
} reader;

/* Where a setting comes from: "FILE:LINE", "FILE: --set KEY=VALUE", or the nearest enclosing
 * setting that has a line (a missing key is reported at its group). */
static void locate(const reader *rd, const config_setting_t *at, char *loc, size_t loc_size,
                   char *suffix, size_t suffix_size) {
  suffix[0] = '\0';
  for (const config_setting_t *s = at; s; s = config_setting_parent(s)) {
    const char *override = eqtune_cfg_override_origin(s);
    if (override) {
      snprintf(loc, loc_size, "%s: --set %.160s", rd->src->files[0], override);
      return;
    }
    const unsigned line = config_setting_source_line(s);
    if (line > 0) {
      origin_text(rd->src, source_origin(rd->src, line), loc, loc_size, suffix, suffix_size);
      return;
    }
  }
  snprintf(loc, loc_size, "%s", rd->src->files[0]);
}

static int vfail_at(const reader *rd, const config_setting_t *at, const char *key,
                    const char *found, const char *fmt, va_list ap) {
  char loc[320], suffix[320], expected[400];
  vsnprintf(expected, sizeof expected, fmt, ap);
  locate(rd, at, loc, sizeof loc, suffix, sizeof suffix);
  eqtune_error_set(rd->err, EQTUNE_EINVAL, "%s: %s: found %s, expected %s%s", loc, key, found,
                   expected, suffix);
  return 0;
}

#if defined(__GNUC__)
#define EQTUNE_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define EQTUNE_PRINTF(a, b)
#endif

/* Report at setting `at`; always returns 0 (= failed) so callers can `return fail_at(...)`. */
static int fail_at(const reader *rd, const config_setting_t *at, const char *key, const char *found,
                   const char *fmt, ...) EQTUNE_PRINTF(5, 6);
static int fail_at(const reader *rd, const config_setting_t *at, const char *key, const char *found,
                   const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vfail_at(rd, at, key, found, fmt, ap);
  va_end(ap);
  return 0;
}

/* What a setting is, for "found ...": the number, "true", "\"text\"", "a group", ... */
static void describe(const config_setting_t *s, char *buf, size_t size) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT: snprintf(buf, size, "%d", config_setting_get_int(s)); break;
  case CONFIG_TYPE_INT64: snprintf(buf, size, "%lld", config_setting_get_int64(s)); break;
  case CONFIG_TYPE_FLOAT: eqtune_format_real(buf, size, config_setting_get_float(s)); break;
  case CONFIG_TYPE_BOOL:
    snprintf(buf, size, "%s", config_setting_get_bool(s) ? "true" : "false");
    break;
  case CONFIG_TYPE_STRING: {
    const char *str = config_setting_get_string(s);
    char text[48];
    size_t n = 0;
    for (; str[n] && n < 40; n++)
      text[n] = ((unsigned char)str[n] < 0x20 || str[n] == 0x7f) ? '?' : str[n];
    text[n] = '\0';
    snprintf(buf, size, "\"%s%s\"", text, str[n] ? "..." : "");
    break;
  }
  case CONFIG_TYPE_GROUP: snprintf(buf, size, "a group"); break;
  case CONFIG_TYPE_ARRAY:
  case CONFIG_TYPE_LIST: {
    const int n = config_setting_length(s);
    const char *kind = config_setting_is_array(s) ? "array" : "list";
    if (n == 0)
      snprintf(buf, size, "an empty %s", kind);
    else
      snprintf(buf, size, "a%s %s of %d element%s", kind[0] == 'a' ? "n" : "", kind, n,
               n == 1 ? "" : "s");
    break;
  }
  default: snprintf(buf, size, "a value of unknown type"); break;
  }
}

/* Optimal-string-alignment distance (Levenshtein plus adjacent transposition: "lenght" is one
 * edit from "length"). Names are compared on their first 63 characters. */
static int edit_distance(const char *a, const char *b) {
  enum { N = 64 };
  int d[N][N];
  size_t m = strlen(a), n = strlen(b);
  if (m > N - 1) m = N - 1;
  if (n > N - 1) n = N - 1;
  for (size_t i = 0; i <= m; i++) d[i][0] = (int)i;
  for (size_t j = 0; j <= n; j++) d[0][j] = (int)j;
  for (size_t i = 1; i <= m; i++) {
    for (size_t j = 1; j <= n; j++) {
      const int cost = a[i - 1] != b[j - 1];
      int v = d[i - 1][j] + 1;
      if (d[i][j - 1] + 1 < v) v = d[i][j - 1] + 1;
      if (d[i - 1][j - 1] + cost < v) v = d[i - 1][j - 1] + cost;
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && d[i - 2][j - 2] + 1 < v)
        v = d[i - 2][j - 2] + 1;
      d[i][j] = v;
    }
  }
  return d[m][n];
}

/* ---- typed access, one group ("section") at a time ------------------------------------------ */

typedef struct {
  const reader *rd;
  const config_setting_t *group; /* NULL when the section is absent */
  char prefix[256];              /* dotted key of the group; "" for the top level */
} section;

/* prefix.name into buf, cut at `size` (a key from a hostile file may be any length). */
static void join_key(char *buf, size_t size, const char *prefix, const char *name) {
  size_t used = 0;
  const char *parts[3] = {prefix, prefix[0] ? "." : "", name};
  for (int i = 0; i < 3; i++)
    for (const char *c = parts[i]; *c && used + 1 < size; c++) buf[used++] = *c;
  buf[used] = '\0';
}

static const config_setting_t *member(const section *sec, const char *name) {
  return sec->group ? config_setting_get_member(sec->group, name) : NULL;
}

static int vsec_fail(const section *sec, const char *name, const char *near, const char *found,
                     const char *fmt, va_list ap) {
  char key[256];
  const config_setting_t *at = member(sec, near);
  join_key(key, sizeof key, sec->prefix, name);
  return vfail_at(sec->rd, at ? at : sec->group ? sec->group : sec->rd->root, key, found, fmt, ap);
}

/* Fail at member `name` (or at the group when the member is absent). */
static int sec_fail(const section *sec, const char *name, const char *found, const char *fmt, ...)
    EQTUNE_PRINTF(4, 5);
static int sec_fail(const section *sec, const char *name, const char *found, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsec_fail(sec, name, name, found, fmt, ap);
  va_end(ap);
  return 0;
}

/* A key that is missing because of member `cause` (mount = "elastic" needs frequency_Hz):
 * name the missing key, point at the cause, which may be a --set. */
static int sec_fail_missing(const section *sec, const char *name, const char *cause,
                            const char *fmt, ...) EQTUNE_PRINTF(4, 5);
static int sec_fail_missing(const section *sec, const char *name, const char *cause,
                            const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsec_fail(sec, name, cause, "nothing", fmt, ap);
  va_end(ap);
  return 0;
}

static void sec_init(section *sec, const reader *rd, const config_setting_t *group,
                     const char *prefix) {
  sec->rd = rd;
  sec->group = group;
  snprintf(sec->prefix, sizeof sec->prefix, "%s", prefix);
}

/* Child section `name` of `parent`: must be a group when present. */
static int sec_open(section *child, const section *parent, const char *name, int required,
                    const char *expected) {
  char key[256], found[96];
  const config_setting_t *s = member(parent, name);
  join_key(key, sizeof key, parent->prefix, name);
  sec_init(child, parent->rd, NULL, key);
  if (!s) return required ? sec_fail(parent, name, "nothing", "%s", expected) : 1;
  if (!config_setting_is_group(s)) {
    describe(s, found, sizeof found);
    return sec_fail(parent, name, found, "%s", expected);
  }
  child->group = s;
  return 1;
}

/* Every member must be one of `known` (NULL-terminated); else name the nearest. */
static int sec_known(const section *sec, const char *const *known) {
  if (!sec->group) return 1;
  const int n = config_setting_length(sec->group);
  for (int i = 0; i < n; i++) {
    const config_setting_t *m = config_setting_get_elem(sec->group, (unsigned)i);
    const char *name = config_setting_name(m);
    size_t k;
    for (k = 0; known[k] && strcmp(known[k], name) != 0; k++) {
    }
    if (known[k]) continue;
    char list[320], key[256];
    size_t used = 0;
    const char *nearest = known[0];
    int best = INT_MAX;
    list[0] = '\0';
    for (k = 0; known[k]; k++) {
      const int dist = edit_distance(name, known[k]);
      if (dist < best) best = dist, nearest = known[k];
      int w = snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", known[k]);
      if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
    }
    join_key(key, sizeof key, sec->prefix, name);
    return fail_at(sec->rd, m, key, "an unknown key", "one of %s (did you mean %s?)", list,
                   nearest);
  }
  return 1;
}

static int number_value(const config_setting_t *s, double *out) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT: *out = config_setting_get_int(s); return 1;
  case CONFIG_TYPE_INT64: *out = (double)config_setting_get_int64(s); return 1;
  case CONFIG_TYPE_FLOAT: *out = config_setting_get_float(s); return 1;
  default: return 0; /* booleans are not numbers */
  }
}

/* A finite number at `s` (whose key is `key`). */
static int read_number_at(const reader *rd, const config_setting_t *s, const char *key,
                          const char *unit, double *out) {
  char found[96];
  double v;
  if (!number_value(s, &v)) {
    describe(s, found, sizeof found);
    return fail_at(rd, s, key, found, "a number%s", unit);
  }
  if (!isfinite(v)) {
    eqtune_format_real(found, sizeof found, v);
    return fail_at(rd, s, key, found, "a finite number%s", unit);
  }
  *out = v;
  return 1;
}

/* Member `name` as a finite real (integers accepted). Absent: error if required, else *out
 * keeps its default. `unit` is appended to "a number", e.g. " (kg)". */
static int get_real(const section *sec, const char *name, int required, const char *unit,
                    double *out) {
  char key[256];
  const config_setting_t *s = member(sec, name);
  if (!s) return required ? sec_fail(sec, name, "nothing", "a number%s", unit) : 1;
  join_key(key, sizeof key, sec->prefix, name);
  return read_number_at(sec->rd, s, key, unit, out);
}

/* Member `name` as [a, b] (array or list of exactly two finite numbers). */
static int get_pair(const section *sec, const char *name, int required, const char *what,
                    double out[2]) {
  char key[256], elem_key[270], found[96];
  const config_setting_t *s = member(sec, name);
  if (!s) return required ? sec_fail(sec, name, "nothing", "%s", what) : 1;
  join_key(key, sizeof key, sec->prefix, name);
  if (!(config_setting_is_array(s) || config_setting_is_list(s)) || config_setting_length(s) != 2) {
    describe(s, found, sizeof found);
    return fail_at(sec->rd, s, key, found, "%s", what);
  }
  double v[2];
  for (unsigned i = 0; i < 2; i++) {
    snprintf(elem_key, sizeof elem_key, "%s.[%u]", key, i);
    if (!read_number_at(sec->rd, config_setting_get_elem(s, i), elem_key, "", &v[i])) return 0;
  }
  out[0] = v[0];
  out[1] = v[1];
  return 1;
}

static int get_bool(const section *sec, const char *name, int *present, int *out) {
  char found[96];
  const config_setting_t *s = member(sec, name);
  *present = s != NULL;
  if (!s) return 1;
  if (config_setting_type(s) != CONFIG_TYPE_BOOL) {
    describe(s, found, sizeof found);
    return sec_fail(sec, name, found, "true or false");
  }
  *out = config_setting_get_bool(s);
  return 1;
}

static int get_string(const section *sec, const char *name, int required, const char *what,
                      const char **out) {
  char found[96];
  const config_setting_t *s = member(sec, name);
  if (!s) return required ? sec_fail(sec, name, "nothing", "%s", what) : 1;
  if (config_setting_type(s) != CONFIG_TYPE_STRING) {
    describe(s, found, sizeof found);
    return sec_fail(sec, name, found, "%s", what);
  }
  *out = config_setting_get_string(s);
  return 1;
}

/* A string into a fixed buffer; too long is an error, not a silent cut. */
static int get_string_buf(const section *sec, const char *name, const char *what, char *buf,
                          size_t size) {
  const char *v = NULL;
  char found[96];
  if (!get_string(sec, name, 0, what, &v)) return 0;
  if (!v) return 1;
  if (strlen(v) >= size) {
    snprintf(found, sizeof found, "a string of %zu characters", strlen(v));
    return sec_fail(sec, name, found, "%s of at most %zu characters", what, size - 1);
  }
  memcpy(buf, v, strlen(v) + 1);
  return 1;
}

/* One of `names[0..count)`; *present tells whether it was given. */
static int get_enum(const section *sec, const char *name, int required, const char *const *names,
                    int count, int *present, int *out) {
  const char *v = NULL;
  char list[200], found[96];
  size_t used = 0;
  list[0] = '\0';
  for (int i = 0; i < count; i++) {
    int w = snprintf(list + used, sizeof list - used, "%s\"%s\"", i ? ", " : "", names[i]);
    if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
  }
  if (!get_string(sec, name, required, "one of", &v)) {
    /* Rewrite the message with the list of allowed values. */
    const config_setting_t *s = member(sec, name);
    if (s) describe(s, found, sizeof found);
    return sec_fail(sec, name, s ? found : "nothing", "one of %s", list);
  }
  if (present) *present = v != NULL;
  if (!v) return 1;
  for (int i = 0; i < count; i++) {
    if (strcmp(v, names[i]) == 0) {
      *out = i;
      return 1;
    }
  }
  describe(member(sec, name), found, sizeof found);
  return sec_fail(sec, name, found, "one of %s", list);
}

/* An integer in [lo, hi]; a real with an integral value (3000.0, 3e3) is accepted too. */
static int get_integer(const section *sec, const char *name, long long lo, long long hi,
                       const char *what, long long *out) {
  char found[96];
  const config_setting_t *s = member(sec, name);
  long long v;
  if (!s) return 1;
  describe(s, found, sizeof found);
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT: v = config_setting_get_int(s); break;
  case CONFIG_TYPE_INT64: v = config_setting_get_int64(s); break;
  case CONFIG_TYPE_FLOAT: {
    const double d = config_setting_get_float(s);
    /* 9e18 < 2^63: the cast below stays defined; the range check follows. */
    if (!(d == floor(d) && fabs(d) < 9e18)) return sec_fail(sec, name, found, "%s", what);
    v = (long long)d;
    break;
  }
  default: return sec_fail(sec, name, found, "%s", what);
  }
  if (v < lo || v > hi) return sec_fail(sec, name, found, "%s", what);
  *out = v;
  return 1;
}

/* A number rule the config module owns (optimize section): report `v` at member `name`. */
static int sec_fail_real(const section *sec, const char *name, double v, const char *expected) {
  char found[40];
  eqtune_format_real(found, sizeof found, v);
  return sec_fail(sec, name, found, "%s", expected);
}

/* Point a finding of eqtune_vehicle_check / eqtune_analysis_check at its line. */
static int fail_issue(const reader *rd, const eqtune_issue *is) {
  char found[96];
  char *end;
  const config_setting_t *at = eqtune_cfg_resolve_key(rd->root, is->key);
  /* model.c prints reals with %.17g; show the shortest form, as for everything else. */
  const double v = strtod(is->found, &end);
  if (end != is->found && *end == '\0')
    eqtune_format_real(found, sizeof found, v);
  else
    snprintf(found, sizeof found, "%s", is->found);
  return fail_at(rd, at, is->key, found, "%s", is->expected);
}

/* ---- the sections ------------------------------------------------------------------------ */

static int read_body(const section *top, eqtune_body *b) {
  static const char *const known[] = {"length_m", "mass_kg", "bending_stiffness_Nm2", "damping",
                                      NULL};
  static const char *const damping_known[] = {"model", "value", "reference_Hz", NULL};
  const char *models[EQTUNE_DAMPING_COUNT];
  section sec, d;
  int model = 0;
  double ignored = 0.0;
  for (int i = 0; i < EQTUNE_DAMPING_COUNT; i++)
    models[i] = eqtune_damping_model_name((eqtune_damping_model)i);
  if (!sec_open(&sec, top, "body", 1,
                "a group body = { length_m = ...; mass_kg = ...; bending_stiffness_Nm2 = ...; "
                "damping = { ... }; }") ||
      !sec_known(&sec, known) || !get_real(&sec, "length_m", 1, " (m)", &b->length_m) ||
      !get_real(&sec, "mass_kg", 1, " (kg)", &b->mass_kg) ||
      !get_real(&sec, "bending_stiffness_Nm2", 1, " (N*m^2)", &b->bending_stiffness_Nm2))
    return 0;
  /* Required: a body without a stated damping reading would be ambiguous. */
  if (!sec_open(&d, &sec, "damping", 1,
                "a group such as damping = { model = \"loss_factor\"; value = 0.015; }") ||
      !sec_known(&d, damping_known) ||
      !get_enum(&d, "model", 1, models, EQTUNE_DAMPING_COUNT, NULL, &model))
    return 0;
  b->damping_model = (eqtune_damping_model)model;
  const char *value_unit = model == EQTUNE_DAMPING_KELVIN_VOIGT ? " (mu*I, N*m^2*s)"
                           : model == EQTUNE_DAMPING_LOSS_FACTOR
                               ? " (loss factor, dimensionless)"
                               : " (damping ratio, dimensionless)";
  if (!get_real(&d, "value", 1, value_unit, &b->damping_value)) return 0;
  /* reference_Hz belongs to modal_ratio; with another model it is type-checked and ignored, so
   * that `--set body.damping.model=loss_factor` works on a modal_ratio file. */
  if (model == EQTUNE_DAMPING_MODAL_RATIO) {
    if (!member(&d, "reference_Hz"))
      return sec_fail_missing(&d, "reference_Hz", "model",
                              "a number (Hz), required with model = \"modal_ratio\"");
    return get_real(&d, "reference_Hz", 1, " (Hz)", &b->damping_reference_Hz);
  }
  b->damping_reference_Hz = 0.0;
  return get_real(&d, "reference_Hz", 0, " (Hz)", &ignored);
}

static int read_suspension(const section *bogies, const char *name, eqtune_suspension *s) {
  static const char *const known[] = {"stiffness_N_m", "damping_Ns_m", NULL};
  section sec;
  char expected[160];
  snprintf(expected, sizeof expected, "a group %s = { stiffness_N_m = ...; damping_Ns_m = ...; }",
           name);
  return sec_open(&sec, bogies, name, 1, expected) && sec_known(&sec, known) &&
         get_real(&sec, "stiffness_N_m", 1, " (N/m)", &s->stiffness_N_m) &&
         get_real(&sec, "damping_Ns_m", 1, " (N*s/m)", &s->damping_Ns_m);
}

static int read_bogies(const section *top, eqtune_bogies *b) {
  static const char *const known[] = {"positions_m", "mass_kg",   "wheelset_half_spacing_m",
                                      "primary",     "secondary", NULL};
  section sec;
  return sec_open(&sec, top, "bogies", 1,
                  "a group bogies = { positions_m = [..., ...]; mass_kg = ...; "
                  "wheelset_half_spacing_m = ...; primary = { ... }; secondary = { ... }; }") &&
         sec_known(&sec, known) &&
         get_pair(&sec, "positions_m", 1, "an array of exactly 2 numbers (m), e.g. [21.5, 3.5]",
                  b->positions_m) &&
         get_real(&sec, "mass_kg", 1, " (kg)", &b->mass_kg) &&
         get_real(&sec, "wheelset_half_spacing_m", 1, " (m)", &b->wheelset_half_spacing_m) &&
         read_suspension(&sec, "primary", &b->primary) &&
         read_suspension(&sec, "secondary", &b->secondary);
}

static const char UNIT_NAME_RULE[] = "a name of 1 to 63 letters, digits, '_' or '-'";

static int read_unit(const reader *rd, const config_setting_t *s, unsigned index,
                     eqtune_equipment *e) {
  static const char *const known[] = {"name",  "mass_kg",      "position_m",    "length_m",
                                      "mount", "frequency_Hz", "damping_ratio", NULL};
  const char *mounts[2] = {eqtune_mount_name(EQTUNE_MOUNT_RIGID),
                           eqtune_mount_name(EQTUNE_MOUNT_ELASTIC)};
  char prefix[96], found[96];
  const char *name = NULL;
  section sec;
  int mount = EQTUNE_MOUNT_RIGID, mount_given = 0;
  /* Keys name the unit when it has a usable name, else its 0-based index. */
  if (config_setting_is_group(s) && config_setting_lookup_string(s, "name", &name) &&
      eqtune_cfg_valid_unit_name(name))
    snprintf(prefix, sizeof prefix, "equipment.%s", name);
  else
    snprintf(prefix, sizeof prefix, "equipment.[%u]", index);
  if (!config_setting_is_group(s)) {
    describe(s, found, sizeof found);
    return fail_at(rd, s, prefix, found,
                   "a group { name = \"...\"; mass_kg = ...; position_m = ...; }");
  }
  sec_init(&sec, rd, s, prefix);
  *e = eqtune_equipment_default();
  e->mass_kg = 0.0;
  if (!sec_known(&sec, known) || !get_string(&sec, "name", 1, UNIT_NAME_RULE, &name)) return 0;
  if (!eqtune_cfg_valid_unit_name(name)) {
    describe(member(&sec, "name"), found, sizeof found);
    return sec_fail(&sec, "name", found, "%s", UNIT_NAME_RULE);
  }
  memcpy(e->name, name, strlen(name) + 1);
  if (!get_real(&sec, "mass_kg", 1, " (kg)", &e->mass_kg) ||
      !get_real(&sec, "position_m", 1, " (m)", &e->position_m) ||
      !get_real(&sec, "length_m", 0, " (m)", &e->length_m) ||
      !get_enum(&sec, "mount", 0, mounts, 2, &mount_given, &mount) ||
      !get_real(&sec, "frequency_Hz", 0, " (Hz)", &e->frequency_Hz) ||
      !get_real(&sec, "damping_ratio", 0, " (dimensionless)", &e->damping_ratio))
    return 0;
  const int has_frequency = member(&sec, "frequency_Hz") != NULL;
  /* mount defaults to "rigid". A unit that gives elastic parameters without saying how it is
   * mounted is ambiguous (forgot mount = "elastic"?), so it is refused rather than guessed. */
  if (!mount_given && (has_frequency || member(&sec, "damping_ratio"))) {
    const char *cause = has_frequency ? "frequency_Hz" : "damping_ratio";
    return sec_fail_missing(&sec, "mount", cause,
                            "mount = \"elastic\" or \"rigid\" stated, since %s is given (mount "
                            "defaults to \"rigid\", which has no spring)",
                            cause);
  }
  e->mount = (eqtune_mount)mount;
  if (e->mount == EQTUNE_MOUNT_ELASTIC && !has_frequency)
    return sec_fail_missing(&sec, "frequency_Hz", "mount", "a number (Hz) for an elastic mount");
  return 1;
}

static int read_equipment(const reader *rd, eqtune_problem *p) {
  const config_setting_t *list = config_setting_get_member(rd->root, "equipment");
  char found[96];
  if (!list) return 1;
  /* `equipment = []` (an empty array) is accepted as well as `()`. */
  if (!(config_setting_is_list(list) ||
        (config_setting_is_array(list) && config_setting_length(list) == 0))) {
    describe(list, found, sizeof found);
    return fail_at(rd, list, "equipment", found,
                   "a list of units ( { name = \"eq1\"; mass_kg = ...; position_m = ...; }, ... ),"
                   " or () for none");
  }
  const unsigned n = (unsigned)config_setting_length(list);
  if (n == 0) return 1;
  eqtune_equipment *units = calloc(n, sizeof *units);
  if (!units) {
    eqtune_error_set(rd->err, EQTUNE_ENOMEM, "%s: out of memory", rd->src->files[0]);
    return 0;
  }
  p->vehicle.equipment = units;
  p->vehicle.equipment_count = n;
  for (unsigned i = 0; i < n; i++)
    if (!read_unit(rd, config_setting_get_elem(list, i), i, &units[i])) return 0;
  return 1;
}

static int read_excitation(const section *top, eqtune_excitation *x) {
  static const char *const known[] = {"coherent", "speed_kmh", NULL};
  section sec;
  int has_coherent = 0, coherent = 1;
  double speed = 0.0;
  char found[40];
  if (!sec_open(&sec, top, "excitation", 0,
                "a group excitation = { coherent = true; } or { speed_kmh = ...; }") ||
      !sec_known(&sec, known) || !get_bool(&sec, "coherent", &has_coherent, &coherent) ||
      !get_real(&sec, "speed_kmh", 0, " (km/h)", &speed))
    return 0;
  const int has_speed = member(&sec, "speed_kmh") != NULL;
  if (has_coherent && coherent && has_speed) {
    eqtune_format_real(found, sizeof found, speed);
    return sec_fail(&sec, "speed_kmh", found, "either coherent = true or speed_kmh, not both");
  }
  if (has_coherent && !coherent && !has_speed)
    return sec_fail_missing(&sec, "speed_kmh", "coherent", "a number (km/h) when coherent = false");
  x->coherent = !has_speed; /* default: coherent */
  x->speed_kmh = has_speed ? speed : 0.0;
  return 1;
}

static int read_analysis(const section *top, eqtune_analysis *a) {
  static const char *const known[] = {"band_Hz",  "step_Hz",        "response_step_m",
                                      "quantity", "min_prominence", NULL};
  const char *quantities[EQTUNE_QUANTITY_COUNT];
  section sec;
  int q = (int)a->quantity;
  for (int i = 0; i < EQTUNE_QUANTITY_COUNT; i++)
    quantities[i] = eqtune_quantity_name((eqtune_quantity)i);
  if (!sec_open(&sec, top, "analysis", 0, "a group analysis = { band_Hz = [3.0, 25.0]; ... }") ||
      !sec_known(&sec, known) ||
      !get_pair(&sec, "band_Hz", 0, "an array of exactly 2 numbers (Hz), e.g. [3.0, 25.0]",
                a->band_Hz) ||
      !get_real(&sec, "step_Hz", 0, " (Hz)", &a->step_Hz) ||
      !get_real(&sec, "response_step_m", 0, " (m)", &a->response_step_m) ||
      !get_enum(&sec, "quantity", 0, quantities, EQTUNE_QUANTITY_COUNT, NULL, &q) ||
      !get_real(&sec, "min_prominence", 0, " (fraction of envelope_max)", &a->min_prominence))
    return 0;
  a->quantity = (eqtune_quantity)q;
  return 1;
}

/* ---- optimize ------------------------------------------------------------------------------ */

/* the design parameters, spelled as in targets (optimizer.h) */
enum { PARAM_POSITION = EQTUNE_PARAM_POSITION, PARAM_MASS = EQTUNE_PARAM_MASS,
       PARAM_FREQUENCY = EQTUNE_PARAM_FREQUENCY, PARAM_DAMPING = EQTUNE_PARAM_DAMPING,
       PARAM_COUNT = EQTUNE_PARAM_COUNT };
#define PARAM_NAME(p) eqtune_param_name((eqtune_param)(p))

static double *param_field(eqtune_equipment *e, int param) {
  return eqtune_equipment_param(e, (eqtune_param)param);
}

static int find_unit_index(const eqtune_vehicle *v, const char *name, size_t len) {
  for (size_t i = 0; i < v->equipment_count; i++)
    if (strlen(v->equipment[i].name) == len && memcmp(v->equipment[i].name, name, len) == 0)
      return (int)i;
  return -1;
}

static void list_units(const eqtune_vehicle *v, int elastic_only, char *buf, size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  for (size_t i = 0; i < v->equipment_count && used + 1 < size; i++) {
    if (elastic_only && v->equipment[i].mount != EQTUNE_MOUNT_ELASTIC) continue;
    int w = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", v->equipment[i].name);
    if (w < 0) break;
    used += (size_t)w;
  }
  if (used >= size && size > 4) memcpy(buf + size - 4, "...", 4);
  if (!buf[0]) snprintf(buf, size, "none");
}

/* Parse a target (NAME.param, *.param, a,b.param) into the units it sets (hit[i] = 1) and
 * the parameter. */
static int parse_target(const section *var, const eqtune_vehicle *v, const char *target,
                        unsigned char *hit, int *param) {
  char found[300], units[200];
  const char *dot = strchr(target, '.');
  snprintf(found, sizeof found, "\"%.200s\"", target);
  if (!dot || strchr(dot + 1, '.'))
    return sec_fail(var, "target", found,
                    "NAME.param, *.param or NAME1,NAME2.param with param one of position_m, "
                    "mass_kg, frequency_Hz, damping_ratio");
  for (*param = 0; *param < PARAM_COUNT && strcmp(dot + 1, PARAM_NAME(*param)) != 0; ++*param) {
  }
  if (*param == PARAM_COUNT)
    return sec_fail(var, "target", found,
                    "a parameter after the '.' that is one of position_m, mass_kg, frequency_Hz, "
                    "damping_ratio");
  if (v->equipment_count == 0)
    return sec_fail(var, "target", found, "a target that names equipment (the problem has none)");
  const int elastic_only = *param == PARAM_FREQUENCY || *param == PARAM_DAMPING;
  memset(hit, 0, v->equipment_count);
  list_units(v, elastic_only, units, sizeof units);
  if (dot - target == 1 && target[0] == '*') {
    /* Every unit that has the parameter (spec §2). */
    int any = 0;
    for (size_t i = 0; i < v->equipment_count; i++) {
      if (elastic_only && v->equipment[i].mount != EQTUNE_MOUNT_ELASTIC) continue;
      hit[i] = 1;
      any = 1;
    }
    if (!any)
      return sec_fail(var, "target", found,
                      "a target that matches at least one %s unit (%s has "
                      "none)",
                      elastic_only ? "elastic" : "equipment", "the problem");
    return 1;
  }
  for (const char *p = target; p < dot;) {
    const char *comma = memchr(p, ',', (size_t)(dot - p));
    const char *end = comma ? comma : dot;
    const char *a = p, *b = end;
    while (a < b && *a == ' ') a++;
    while (b > a && b[-1] == ' ') b--;
    if (a == b)
      return sec_fail(var, "target", found, "unit names separated by commas before the '.'");
    const int u = find_unit_index(v, a, (size_t)(b - a));
    if (u < 0)
      return sec_fail(var, "target", found, "equipment names from %s (or *) before the '.'", units);
    if (hit[u])
      return sec_fail(var, "target", found, "each unit named once (%s is repeated)",
                      v->equipment[u].name);
    if (elastic_only && v->equipment[u].mount != EQTUNE_MOUNT_ELASTIC)
      return sec_fail(var, "target", found,
                      "elastic units for %s (%s is rigid; the elastic ones are %s)",
                      PARAM_NAME(*param), v->equipment[u].name, units);
    hit[u] = 1;
    p = comma ? comma + 1 : dot;
    if (comma && p == dot)
      return sec_fail(var, "target", found, "unit names separated by commas before the '.'");
  }
  return 1;
}

/* A bound must be a value the vehicle accepts; eqtune_vehicle_check decides, on a copy with the
 * targeted parameter set to the bound. */
static int check_bound(const section *var, const char *which, const eqtune_vehicle *v,
                       eqtune_equipment *scratch, const unsigned char *hit, int param,
                       double bound) {
  eqtune_issue is;
  char found[40];
  eqtune_vehicle trial = *v;
  memcpy(scratch, v->equipment, v->equipment_count * sizeof *scratch);
  for (size_t i = 0; i < v->equipment_count; i++)
    if (hit[i]) *param_field(&scratch[i], param) = bound;
  trial.equipment = scratch;
  if (eqtune_vehicle_check(&trial, &is)) return 1;
  eqtune_format_real(found, sizeof found, bound);
  return sec_fail(var, which, found, "%s, as it sets %s", is.expected, is.key);
}

static int read_variables(const section *opt, eqtune_problem *p) {
  static const char *const known[] = {"target", "min", "max", NULL};
  const eqtune_vehicle *v = &p->vehicle;
  eqtune_optimize_spec *o = &p->optimize;
  const config_setting_t *list = member(opt, "variables");
  char found[96], prefix[64];
  int ok = 0;
  if (!list) return 1;
  if (!(config_setting_is_list(list) ||
        (config_setting_is_array(list) && config_setting_length(list) == 0))) {
    describe(list, found, sizeof found);
    return sec_fail(opt, "variables", found,
                    "a list ( { target = \"eq1.position_m\"; min = ...; max = ...; }, ... )");
  }
  const size_t n = (size_t)config_setting_length(list), units = v->equipment_count;
  if (n == 0) return 1;
  /* owner[u * PARAM_COUNT + param]: 1 + the variable that sets it, so that two variables
   * cannot fight over one parameter. */
  o->variables = calloc(n, sizeof *o->variables);
  int *owner = calloc(units * PARAM_COUNT + 1, sizeof *owner);
  unsigned char *hit = malloc(units + 1);
  eqtune_equipment *scratch = malloc((units + 1) * sizeof *scratch);
  if (!o->variables || !owner || !hit || !scratch) {
    eqtune_error_set(opt->rd->err, EQTUNE_ENOMEM, "%s: out of memory", opt->rd->src->files[0]);
    goto done;
  }
  for (size_t i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(list, (unsigned)i);
    eqtune_variable_spec *var = &o->variables[o->variable_count];
    const char *target = NULL;
    section vs;
    int param = 0;
    snprintf(prefix, sizeof prefix, "optimize.variables.[%zu]", i);
    if (!config_setting_is_group(s)) {
      describe(s, found, sizeof found);
      fail_at(opt->rd, s, prefix, found, "a group { target = \"...\"; min = ...; max = ...; }");
      goto done;
    }
    sec_init(&vs, opt->rd, s, prefix);
    var->min = var->max = NAN;
    if (!sec_known(&vs, known) ||
        !get_string(&vs, "target", 1, "a target string such as \"eq1.position_m\"", &target))
      goto done;
    if (strlen(target) >= sizeof var->target) {
      snprintf(found, sizeof found, "a string of %zu characters", strlen(target));
      sec_fail(&vs, "target", found, "a target of at most %zu characters", sizeof var->target - 1);
      goto done;
    }
    if (!parse_target(&vs, v, target, hit, &param) ||
        !get_real(&vs, "min", 1, " (the lower bound)", &var->min) ||
        !get_real(&vs, "max", 1, " (the upper bound)", &var->max))
      goto done;
    memcpy(var->target, target, strlen(target) + 1);
    if (!(var->min < var->max)) {
      char lo[32];
      eqtune_format_real(found, sizeof found, var->max);
      eqtune_format_real(lo, sizeof lo, var->min);
      sec_fail(&vs, "max", found, "a number greater than min = %s", lo);
      goto done;
    }
    for (size_t u = 0; u < units; u++) {
      int *who = &owner[u * PARAM_COUNT + (size_t)param];
      if (!hit[u]) continue;
      if (*who) {
        snprintf(found, sizeof found, "\"%.60s\"", target);
        sec_fail(&vs, "target", found,
                 "a parameter no other variable sets (%s.%s is already set by "
                 "optimize.variables.[%d])",
                 v->equipment[u].name, PARAM_NAME(param), *who - 1);
        goto done;
      }
      *who = (int)i + 1;
    }
    if (!check_bound(&vs, "min", v, scratch, hit, param, var->min) ||
        !check_bound(&vs, "max", v, scratch, hit, param, var->max))
      goto done;
    o->variable_count++;
  }
  ok = 1;
done:
  free(owner);
  free(hit);
  free(scratch);
  return ok;
}

static int read_keep_out(const section *con, eqtune_optimize_spec *o) {
  const config_setting_t *list = member(con, "keep_out_m");
  char found[96], key[64];
  static const char what[] = "a list of [lo, hi] intervals (m), e.g. ( [1.9, 5.1], [19.9, 23.1] )";
  if (!list) return 1;
  if (!(config_setting_is_list(list) ||
        (config_setting_is_array(list) && config_setting_length(list) == 0))) {
    describe(list, found, sizeof found);
    return sec_fail(con, "keep_out_m", found, "%s", what);
  }
  const size_t n = (size_t)config_setting_length(list);
  if (n == 0) return 1;
  if (!(o->keep_out_m = calloc(n, sizeof *o->keep_out_m))) {
    eqtune_error_set(con->rd->err, EQTUNE_ENOMEM, "%s: out of memory", con->rd->src->files[0]);
    return 0;
  }
  for (size_t i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(list, (unsigned)i);
    double pair[2];
    snprintf(key, sizeof key, "optimize.constraints.keep_out_m.[%zu]", i);
    if (!(config_setting_is_array(s) || config_setting_is_list(s)) ||
        config_setting_length(s) != 2) {
      describe(s, found, sizeof found);
      return fail_at(con->rd, s, key, found, "an interval [lo, hi] of 2 numbers (m)");
    }
    for (unsigned k = 0; k < 2; k++) {
      char elem_key[80];
      snprintf(elem_key, sizeof elem_key, "%s.[%u]", key, k);
      if (!read_number_at(con->rd, config_setting_get_elem(s, k), elem_key, " (m)", &pair[k]))
        return 0;
    }
    if (!(pair[0] < pair[1])) {
      char lo[32], hi[32];
      eqtune_format_real(lo, sizeof lo, pair[0]);
      eqtune_format_real(hi, sizeof hi, pair[1]);
      snprintf(found, sizeof found, "[%s, %s]", lo, hi);
      return fail_at(con->rd, s, key, found, "an interval [lo, hi] with lo < hi (m)");
    }
    o->keep_out_m[i][0] = pair[0];
    o->keep_out_m[i][1] = pair[1];
    o->keep_out_count++;
  }
  return 1;
}

static int read_optimize(const section *top, eqtune_problem *p) {
  static const char *const known[] = {"objective", "weights", "variables", "constraints",
                                      "algorithm", "pareto",  NULL};
  static const char *const objectives[] = {"envelope_max", "peak1", "peak2", "weighted"};
  static const char *const constraints_known[] = {"min_gap_m", "balance_tolerance_m", "keep_out_m",
                                                  "total_mass_kg", NULL};
  static const char *const algorithm_known[] = {"global",     "local", "max_evaluations",
                                                "max_time_s", "seed",  NULL};
  static const char *const pareto_known[] = {"points", NULL};
  eqtune_optimize_spec *o = &p->optimize;
  section sec, con, alg, par;
  int objective = 0;
  long long evaluations = o->max_evaluations, seed = (long long)o->seed, points = o->pareto_points;
  char found[96];

  if (!sec_open(&sec, top, "optimize", 0, "a group optimize = { objective = ...; ... }")) return 0;
  o->present = sec.group != NULL;
  if (!o->present) return 1;
  if (!sec_known(&sec, known) || !get_enum(&sec, "objective", 0, objectives, 4, NULL, &objective) ||
      !get_pair(&sec, "weights", 0, "an array of exactly 2 numbers [w1, w2]", o->weights))
    return 0;
  snprintf(o->objective, sizeof o->objective, "%s", objectives[objective]);
  if (!(o->weights[0] >= 0.0 && o->weights[1] >= 0.0 && o->weights[0] + o->weights[1] > 0.0)) {
    char a[32], b[32];
    eqtune_format_real(a, sizeof a, o->weights[0]);
    eqtune_format_real(b, sizeof b, o->weights[1]);
    snprintf(found, sizeof found, "[%s, %s]", a, b);
    return sec_fail(&sec, "weights", found, "two numbers >= 0, not both 0");
  }
  if (!read_variables(&sec, p)) return 0;

  if (!sec_open(&con, &sec, "constraints", 0, "a group constraints = { min_gap_m = ...; ... }") ||
      !sec_known(&con, constraints_known) ||
      !get_real(&con, "min_gap_m", 0, " (m)", &o->min_gap_m) ||
      !get_real(&con, "balance_tolerance_m", 0, " (m)", &o->balance_tolerance_m) ||
      !get_real(&con, "total_mass_kg", 0, " (kg)", &o->total_mass_kg) || !read_keep_out(&con, o))
    return 0;
  if (o->min_gap_m < 0.0)
    return sec_fail_real(&con, "min_gap_m", o->min_gap_m, "a number >= 0 (m)");
  if (o->balance_tolerance_m < 0.0)
    return sec_fail_real(&con, "balance_tolerance_m", o->balance_tolerance_m, "a number >= 0 (m)");
  if (o->total_mass_kg <= 0.0)
    return sec_fail_real(&con, "total_mass_kg", o->total_mass_kg, "a number > 0 (kg)");

  /* Algorithm names are checked by the optimizer module, which knows NLopt's list. */
  if (!sec_open(&alg, &sec, "algorithm", 0, "a group algorithm = { global = \"GN_ISRES\"; ... }") ||
      !sec_known(&alg, algorithm_known) ||
      !get_string_buf(&alg, "global", "an NLopt algorithm name such as \"GN_ISRES\", or \"\"",
                      o->global_algorithm, sizeof o->global_algorithm) ||
      !get_string_buf(&alg, "local", "an NLopt algorithm name such as \"LN_COBYLA\", or \"\"",
                      o->local_algorithm, sizeof o->local_algorithm) ||
      !get_integer(&alg, "max_evaluations", 1, LONG_MAX, "an integer >= 1", &evaluations) ||
      !get_real(&alg, "max_time_s", 0, " (s)", &o->max_time_s) ||
      !get_integer(&alg, "seed", 0, LLONG_MAX, "an integer >= 0", &seed))
    return 0;
  if (!o->global_algorithm[0] && !o->local_algorithm[0])
    return sec_fail(&alg, member(&alg, "local") ? "local" : "global", "\"\"",
                    "a global or a local algorithm (both are empty)");
  if (o->max_time_s < 0.0)
    return sec_fail_real(&alg, "max_time_s", o->max_time_s, "a number >= 0 (s), 0 = no limit");
  o->max_evaluations = (long)evaluations;
  o->seed = (unsigned long)seed;

  if (!sec_open(&par, &sec, "pareto", 0, "a group pareto = { points = 15; }") ||
      !sec_known(&par, pareto_known) ||
      !get_integer(&par, "points", 2, INT_MAX, "an integer >= 2", &points))
    return 0;
  o->pareto_points = (int)points;
  return 1;
}

static void optimize_default(eqtune_optimize_spec *o) {
  memset(o, 0, sizeof *o);
  snprintf(o->objective, sizeof o->objective, "envelope_max");
  o->weights[0] = o->weights[1] = 1.0;
  o->min_gap_m = o->balance_tolerance_m = o->total_mass_kg = NAN;
  snprintf(o->global_algorithm, sizeof o->global_algorithm, "GN_ISRES");
  snprintf(o->local_algorithm, sizeof o->local_algorithm, "LN_COBYLA");
  o->max_evaluations = 3000;
  o->max_time_s = 0.0;
  o->seed = 1;
  o->pareto_points = 15;
}

/* The whole mapping, in file order: vehicle sections, their physical check, analysis and its
 * check, optimize. */
static int read_problem(const reader *rd, eqtune_problem *p) {
  static const char *const known[] = {"body",     "bogies",   "equipment", "excitation",
                                      "analysis", "optimize", NULL};
  section top;
  eqtune_issue is;
  sec_init(&top, rd, rd->root, "");
  if (!sec_known(&top, known) || !read_body(&top, &p->vehicle.body) ||
      !read_bogies(&top, &p->vehicle.bogies) || !read_equipment(rd, p) ||
      !read_excitation(&top, &p->vehicle.excitation))
    return 0;
  if (!eqtune_vehicle_check(&p->vehicle, &is)) return fail_issue(rd, &is);
  if (!read_analysis(&top, &p->analysis)) return 0;
  if (!eqtune_analysis_check(&p->analysis, p->vehicle.body.length_m, &is))
    return fail_issue(rd, &is);
  return read_optimize(&top, p);
}

/* ---- public ------------------------------------------------------------------------------ */

void eqtune_problem_destroy(eqtune_problem *p) {
  if (!p) return;
  /* The equipment array is the problem's own (allocated in read_equipment). */
  free((void *)(uintptr_t)p->vehicle.equipment);
  free(p->optimize.variables);
  free(p->optimize.keep_out_m);
  free(p);
}

eqtune_status eqtune_problem_load(const char *path, size_t override_count,
                                  const char *const *overrides, eqtune_problem **out,
                                  eqtune_error *err) {
  eqtune_cfg_source src;
  config_t cfg;
  eqtune_problem *p = NULL;
  eqtune_status st;
  eqtune_error local;
  if (!err) err = &local; /* the status of a failed read is taken from the record */
  if (!path || !out || (override_count && !overrides))
    return eqtune_error_set(err, EQTUNE_EINVAL, "problem_load: NULL argument");
  for (size_t i = 0; i < override_count; i++)
    if (!overrides[i]) return eqtune_error_set(err, EQTUNE_EINVAL, "--set: NULL override");
  const char *display = strcmp(path, "-") == 0 ? "<stdin>" : path;

  config_init(&cfg);
  st = eqtune_cfg_source_load(&src, path, display, err);
  if (st != EQTUNE_OK) goto done;
  /* Includes were expanded above, so libconfig sees none; should it ever find one we missed,
   * it resolves it where we would. */
  if (src.include_dir) config_set_include_dir(&cfg, src.include_dir);
  if (!config_read_string(&cfg, src.text)) {
    char loc[320], suffix[320];
    eqtune_cfg_origin o = source_origin(&src, (unsigned)config_error_line(&cfg));
    const char *text = config_error_text(&cfg) ? config_error_text(&cfg) : "unknown error";
    if (config_error_file(&cfg)) {
      snprintf(loc, sizeof loc, "%s:%d", config_error_file(&cfg), config_error_line(&cfg));
      suffix[0] = '\0';
    } else {
      origin_text(&src, o, loc, sizeof loc, suffix, sizeof suffix);
    }
    /* libconfig's text is often just "syntax error": do not say it twice. */
    if (strcmp(text, "syntax error") == 0)
      st = eqtune_error_set(err, EQTUNE_EPARSE, "%s: syntax error%s", loc, suffix);
    else
      st = eqtune_error_set(err, EQTUNE_EPARSE, "%s: syntax error: %s%s", loc, text, suffix);
    goto done;
  }
  for (size_t i = 0; i < override_count; i++) {
    st = eqtune_cfg_apply_override(&cfg, overrides[i], err);
    if (st != EQTUNE_OK) goto done;
  }

  if (!(p = calloc(1, sizeof *p))) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
    goto done;
  }
  snprintf(p->path, sizeof p->path, "%s", path);
  p->vehicle = eqtune_vehicle_default();
  p->analysis = eqtune_analysis_default();
  optimize_default(&p->optimize);
  reader rd = {&src, config_root_setting(&cfg), err};
  if (!read_problem(&rd, p)) {
    st = err->code;
    goto done;
  }
  *out = p;
  p = NULL;
  st = EQTUNE_OK;
done:
  eqtune_problem_destroy(p);
  config_destroy(&cfg);
  eqtune_cfg_source_free(&src);
  return st;
}
