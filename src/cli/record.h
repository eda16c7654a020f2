/* One record writer for the three output formats of every command (interface spec §3):
 *
 *  - JSON (json_writer): objects, arrays, keys, numbers, strings, booleans and null, with the
 *    separators placed by the writer, strings escaped, numbers in the shortest form that reads
 *    back to the same double (non-finite numbers, never expected, become null);
 *  - records (record_table): rows of cells under named columns, written as RFC 4180 CSV
 *    (fields with commas, quotes or line breaks quoted, quotes doubled; numbers shortest
 *    round-trip; a missing value is an empty field) or as an aligned table for people
 *    (numbers in the column's printf format; columns as wide as their widest cell, or, for a
 *    streamed table, as wide as the header and the column's minimum).
 *
 * Both write into an `output` (output.h), which decides where the bytes go. A command builds
 * its JSON document with one json_writer and its CSV/table with one record_table; free text of
 * the table format (the "# ..." title lines, notes) is written to the output directly. */
#ifndef EQTUNE_CLI_RECORD_H
#define EQTUNE_CLI_RECORD_H

#include <stddef.h>

#include "cli/output.h"

/* ---- JSON ------------------------------------------------------------------------------- */

enum { JSON_MAX_DEPTH = 32 };

typedef struct {
  output *o;
  int depth;
  unsigned char has_items[JSON_MAX_DEPTH]; /* this level has an element already */
  unsigned char lines[JSON_MAX_DEPTH];     /* array whose elements start on new lines */
  int after_key;                           /* a key was written; its value comes next */
  struct report_doc *doc; /* set after json_init: the document also built as values (report.h) */
} json_writer;

void json_init(json_writer *w, output *o);
void json_begin_object(json_writer *w);
void json_end_object(json_writer *w);
void json_begin_array(json_writer *w);
/* An array whose elements each start on a line of their own (long streamed arrays). */
void json_begin_array_lines(json_writer *w);
void json_end_array(json_writer *w);
void json_key(json_writer *w, const char *key);
void json_number(json_writer *w, double x);
void json_integer(json_writer *w, long long x);
void json_string(json_writer *w, const char *s);
void json_bool(json_writer *w, int b);
void json_null(json_writer *w);
/* An array of n numbers x[0], x[stride], ... */
void json_numbers(json_writer *w, size_t n, const double *x, size_t stride);
/* End the document: a newline. */
void json_finish(json_writer *w);

/* Shorthands: key and value. */
void json_key_number(json_writer *w, const char *key, double x);
void json_key_integer(json_writer *w, const char *key, long long x);
void json_key_string(json_writer *w, const char *key, const char *s);
void json_key_bool(json_writer *w, const char *key, int b);

/* ---- records: CSV and tables ---------------------------------------------------------------- */

typedef struct {
  const char *name;    /* header (CSV header field, table heading) */
  const char *format;  /* table: printf format of a number cell, e.g. "%.6e"; NULL = shortest */
  int left;            /* table: left-align (text columns); numbers are right-aligned */
  int min_width;       /* table: at least this wide */
} record_column;

typedef struct {
  output *o;
  output_format format;       /* FORMAT_CSV or FORMAT_TABLE */
  size_t ncol;
  const record_column *cols;
  int streamed;               /* table: write each row at once, widths fixed by the header */
  size_t col;                 /* cells written in the current row */
  /* buffered table: every cell's text, row-major */
  char **cells;
  size_t cell_count, cell_cap;
  int failed;                 /* out of memory while buffering: the table is cut */
} record_table;

/* Start a table of `ncol` columns (cols must outlive the table). `streamed` only matters for
 * FORMAT_TABLE. The header row is written at once for CSV and streamed tables. */
void record_begin(record_table *t, output *o, output_format format, size_t ncol,
                  const record_column *cols, int streamed);
void record_number(record_table *t, double x);  /* non-finite: an empty cell */
void record_integer(record_table *t, long long x);
void record_text(record_table *t, const char *s);
void record_empty(record_table *t);
void record_end_row(record_table *t);
/* Write a buffered table (header and rows, aligned) and free it. Returns -1 if buffering ran
 * out of memory (the table is then incomplete), else 0. */
int record_end(record_table *t);

/* A CSV field (RFC 4180): as is, or quoted when it holds a comma, a quote, CR or LF. */
void csv_field(output *o, const char *s);

#endif
