/* The record writer (record.h): JSON documents, CSV and aligned tables, in one place. */
#define _POSIX_C_SOURCE 200809L
#include "cli/record.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/report.h"

/* ---- JSON ------------------------------------------------------------------------------- */

void json_init(json_writer *w, output *o) {
  memset(w, 0, sizeof *w);
  w->o = o;
}

/* Before a value or a key: the separator from the previous element of this level. */
static void json_separate(json_writer *w) {
  FILE *f = w->o->mem;
  if (w->after_key) {
    w->after_key = 0;
    return;
  }
  if (w->depth > 0) {
    const int d = w->depth - 1;
    if (w->has_items[d]) fputs(w->lines[d] ? ",\n" : ", ", f);
    else if (w->lines[d]) fputc('\n', f);
    w->has_items[d] = 1;
  }
}

static void json_open(json_writer *w, char c, int lines) {
  json_separate(w);
  fputc(c, w->o->mem);
  if (w->depth < JSON_MAX_DEPTH) {
    w->has_items[w->depth] = 0;
    w->lines[w->depth] = (unsigned char)lines;
  }
  w->depth++;
}

static void json_close(json_writer *w, char c) {
  w->depth--;
  if (w->depth < JSON_MAX_DEPTH && w->lines[w->depth] && w->has_items[w->depth])
    fputc('\n', w->o->mem);
  fputc(c, w->o->mem);
}

void json_begin_object(json_writer *w) {
  json_open(w, '{', 0);
  if (w->doc) report_doc_open(w->doc, 1);
}
void json_end_object(json_writer *w) {
  json_close(w, '}');
  if (w->doc) report_doc_close(w->doc);
}
void json_begin_array(json_writer *w) {
  json_open(w, '[', 0);
  if (w->doc) report_doc_open(w->doc, 0);
}
void json_begin_array_lines(json_writer *w) {
  json_open(w, '[', 1);
  if (w->doc) report_doc_open(w->doc, 0);
}
void json_end_array(json_writer *w) {
  json_close(w, ']');
  if (w->doc) report_doc_close(w->doc);
}

static void json_quoted(FILE *f, const char *s) {
  fputc('"', f);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
    else if (*p < 0x20 || *p == 0x7f) fprintf(f, "\\u%04x", *p);
    else fputc(*p, f);
  }
  fputc('"', f);
}

void json_key(json_writer *w, const char *key) {
  json_separate(w);
  json_quoted(w->o->mem, key);
  fputs(": ", w->o->mem);
  w->after_key = 1;
  if (w->doc) report_doc_key(w->doc, key);
}

void json_number(json_writer *w, double x) {
  char b[40];
  json_separate(w);
  format_number(b, sizeof b, x); /* "null" when not finite */
  fputs(b, w->o->mem);
  if (w->doc) report_doc_number(w->doc, x);
}

void json_integer(json_writer *w, long long x) {
  json_separate(w);
  fprintf(w->o->mem, "%lld", x);
  if (w->doc) report_doc_integer(w->doc, x);
}

void json_string(json_writer *w, const char *s) {
  json_separate(w);
  json_quoted(w->o->mem, s);
  if (w->doc) report_doc_string(w->doc, s);
}

void json_bool(json_writer *w, int b) {
  json_separate(w);
  fputs(b ? "true" : "false", w->o->mem);
  if (w->doc) report_doc_bool(w->doc, b);
}

void json_null(json_writer *w) {
  json_separate(w);
  fputs("null", w->o->mem);
  if (w->doc) report_doc_null(w->doc);
}

void json_numbers(json_writer *w, size_t n, const double *x, size_t stride) {
  json_begin_array(w);
  for (size_t i = 0; i < n; i++) json_number(w, x[i * stride]);
  json_end_array(w);
}

void json_finish(json_writer *w) { fputc('\n', w->o->mem); }

void json_key_number(json_writer *w, const char *key, double x) {
  json_key(w, key);
  json_number(w, x);
}
void json_key_integer(json_writer *w, const char *key, long long x) {
  json_key(w, key);
  json_integer(w, x);
}
void json_key_string(json_writer *w, const char *key, const char *s) {
  json_key(w, key);
  json_string(w, s);
}
void json_key_bool(json_writer *w, const char *key, int b) {
  json_key(w, key);
  json_bool(w, b);
}

/* ---- records ------------------------------------------------------------------------------ */

void csv_field(output *o, const char *s) {
  FILE *f = o->mem;
  if (!strpbrk(s, ",\"\r\n")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s, f);
  }
  fputc('"', f);
}

/* Control characters in table text (unit names are plain, targets may not be) are shown as
 * '?': a table is for a terminal. */
static void table_text(FILE *f, const char *s, int width, int left) {
  const int len = (int)strlen(s);
  if (!left)
    for (int i = len; i < width; i++) fputc(' ', f);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++)
    fputc(*p < 0x20 || *p == 0x7f ? '?' : *p, f);
  if (left)
    for (int i = len; i < width; i++) fputc(' ', f);
}

static int column_width(const record_column *c) {
  const int w = (int)strlen(c->name);
  return w > c->min_width ? w : c->min_width;
}

static void header_row(record_table *t, const int *widths) {
  FILE *f = t->o->mem;
  for (size_t c = 0; c < t->ncol; c++) {
    if (t->format == FORMAT_CSV) {
      if (c) fputc(',', f);
      csv_field(t->o, t->cols[c].name);
    } else {
      if (c) fputc(' ', f);
      /* the last column is not padded on the right */
      const int left = t->cols[c].left;
      table_text(f, t->cols[c].name, left && c + 1 == t->ncol ? 0 : widths[c], left);
    }
  }
  fputc('\n', f);
}

void record_begin(record_table *t, output *o, output_format format, size_t ncol,
                  const record_column *cols, int streamed) {
  memset(t, 0, sizeof *t);
  t->o = o;
  t->format = format == FORMAT_CSV ? FORMAT_CSV : FORMAT_TABLE;
  t->ncol = ncol;
  t->cols = cols;
  t->streamed = t->format == FORMAT_CSV || streamed;
  if (t->streamed) {
    int widths[64];
    for (size_t c = 0; c < ncol && c < 64; c++) widths[c] = column_width(&cols[c]);
    header_row(t, widths);
  }
}

/* One cell's text: written at once (CSV, streamed tables) or kept for the aligned table. */
static void cell(record_table *t, const char *text, int is_number) {
  FILE *f = t->o->mem;
  const size_t c = t->col++;
  if (c >= t->ncol) return; /* more cells than columns: a bug in the caller, not written */
  if (t->format == FORMAT_CSV) {
    if (c) fputc(',', f);
    if (is_number) fputs(text, f);
    else csv_field(t->o, text);
    return;
  }
  if (t->streamed) {
    if (c) fputc(' ', f);
    const int left = t->cols[c].left && !is_number;
    table_text(f, text, left && c + 1 == t->ncol ? 0 : column_width(&t->cols[c]), left);
    return;
  }
  if (t->failed) return;
  if (t->cell_count == t->cell_cap) {
    const size_t cap = t->cell_cap ? 2 * t->cell_cap : 64;
    char **cells = realloc(t->cells, cap * sizeof *cells);
    if (!cells) {
      t->failed = 1;
      return;
    }
    t->cells = cells;
    t->cell_cap = cap;
  }
  const size_t n = strlen(text) + 1;
  char *copy = malloc(n);
  if (!copy) {
    t->failed = 1;
    return;
  }
  memcpy(copy, text, n);
  t->cells[t->cell_count++] = copy;
}

void record_number(record_table *t, double x) {
  char b[64];
  if (!isfinite(x)) {
    cell(t, t->format == FORMAT_CSV ? "" : "-", 1);
    return;
  }
  const size_t c = t->col;
  if (t->format == FORMAT_TABLE && c < t->ncol && t->cols[c].format)
    snprintf(b, sizeof b, t->cols[c].format, x);
  else
    format_number(b, sizeof b, x);
  cell(t, b, 1);
}

void record_integer(record_table *t, long long x) {
  char b[32];
  snprintf(b, sizeof b, "%lld", x);
  cell(t, b, 1);
}

void record_text(record_table *t, const char *s) { cell(t, s, 0); }

void record_empty(record_table *t) { cell(t, t->format == FORMAT_CSV ? "" : "-", 0); }

void record_end_row(record_table *t) {
  /* short rows get empty cells, so that every row has every column */
  while (t->col < t->ncol) record_empty(t);
  t->col = 0;
  if (t->streamed) fputc('\n', t->o->mem);
}

int record_end(record_table *t) {
  int rc = t->failed ? -1 : 0;
  if (!t->streamed) {
    FILE *f = t->o->mem;
    int widths[64];
    const size_t ncol = t->ncol < 64 ? t->ncol : 64;
    for (size_t c = 0; c < ncol; c++) widths[c] = column_width(&t->cols[c]);
    for (size_t i = 0; i < t->cell_count; i++) {
      const int w = (int)strlen(t->cells[i]);
      if (w > widths[i % t->ncol]) widths[i % t->ncol] = w;
    }
    header_row(t, widths);
    for (size_t i = 0; i < t->cell_count; i++) {
      const size_t c = i % t->ncol;
      if (c) fputc(' ', f);
      const int left = t->cols[c].left;
      table_text(f, t->cells[i], left && c + 1 == t->ncol ? 0 : widths[c], left);
      if (c + 1 == t->ncol) fputc('\n', f);
    }
  }
  for (size_t i = 0; i < t->cell_count; i++) free(t->cells[i]);
  free(t->cells);
  t->cells = NULL;
  t->cell_count = t->cell_cap = 0;
  return rc;
}
