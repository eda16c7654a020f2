/* Output for the command line: a document is written to memory first and goes to stdout or to
 * --output FILE only when complete, so that a failure leaves no partial output (the file is
 * written to a temporary beside it and renamed). Numbers are written in the shortest form that
 * reads back to the same double. */
#ifndef EQTUNE_CLI_OUTPUT_H
#define EQTUNE_CLI_OUTPUT_H

#include <stddef.h>
#include <stdio.h>

typedef enum { FORMAT_TABLE = 0, FORMAT_CSV, FORMAT_JSON } output_format;

typedef struct {
  FILE *mem; /* open_memstream */
  char *buf;
  size_t len;
} output;

int output_open(output *o);
/* Write the document to `path` (NULL or "-" = stdout) and free it. Returns 0 on success; on
 * failure fills msg and leaves no file behind. */
int output_commit(output *o, const char *path, char *msg, size_t msg_size);
void output_discard(output *o);

/* Write buf into a new temporary file beside `path` (path.tmpXXXXXX, with the permissions of
 * any new file, not mkstemp's 0600); returns its name (free it) for the caller to rename over
 * `path`, or NULL with a message and nothing left behind. */
char *output_write_temporary(const char *path, const char *buf, size_t len, char *msg,
                             size_t msg_size);

/* Shortest round-trip decimal for a finite double; "null" for NaN/Inf (never expected). */
void format_number(char *buf, size_t size, double x);
void out_num(output *o, double x);
/* A JSON string literal (escapes quotes, backslashes and control characters). */
void out_json_string(output *o, const char *s);
/* A JSON array of n numbers. */
void out_json_array(output *o, size_t n, const double *x, size_t stride);

#endif
