/* Problem-file source text: reading, @include expansion and the integer rewrite that makes
 * libconfig 1.5 read every number as written (config_internal.h, "source text"). */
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

void eqt_cfg_source_free(eqtune_cfg_source *s) {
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
eqtune_cfg_origin eqt_cfg_source_origin(const eqtune_cfg_source *s, unsigned line) {
  eqtune_cfg_origin o = {0, line, 0};
  if (line == 0 || s->line_count == 0) return o;
  if (line <= s->line_count) return s->lines[line - 1];
  o = s->lines[s->line_count - 1];
  o.line += line - (unsigned)s->line_count;
  return o;
}

/* "FILE:LINE" and, for included files, " (in a file included from TOP:LINE)". */
void eqt_cfg_origin_text(const eqtune_cfg_source *s, eqtune_cfg_origin o, char *loc, size_t loc_size,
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
  eqt_cfg_origin_text(s, o, loc, sizeof loc, suffix, sizeof suffix);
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

eqtune_status eqt_cfg_source_text(eqtune_cfg_source *s, const char *text, const char *display,
                                     eqtune_error *err) {
  source_init(s, 0);
  if (!source_add_file(s, display))
    return eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
  eqtune_status st = expand(s, text, strlen(text), 0, 0, 0, err);
  return st != EQTUNE_OK ? st : source_finish(s, err);
}

eqtune_status eqt_cfg_source_load(eqtune_cfg_source *s, const char *path, const char *display,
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

