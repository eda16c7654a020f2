/* Output for the command line: a document is written to memory first and goes to stdout or to
 * --output FILE only when complete, so that a failure leaves no partial output. Numbers are
 * written in the shortest form that reads back to the same double.
 *
 * Every file the command writes (documents, sweep rows, --report files) goes through an
 * output_dest, which decides how FILE is written:
 *   - a new name, or an existing regular file: a temporary file ".eqtXXXXXX" in the same
 *     directory, renamed over FILE when complete (readers see the old file or the new one, never
 *     half of one); an existing file keeps its mode and, where permitted, its owner and group;
 *   - a symbolic link: written through, the link kept; its final target is replaced as above,
 *     with the temporary in the target's directory (a rename is atomic only there);
 *   - anything else (a FIFO, a terminal, a device such as /dev/full, /dev/stdout): opened and
 *     written in place, never renamed over, so a write error (ENOSPC) is reported as such;
 *   - a directory: an error.
 * Nothing is ever renamed onto anything but a regular file or a new name.
 *
 * The temporary names are kept, while the files exist, in a small static table so that SIGHUP,
 * SIGINT and SIGTERM can remove them (output_remove_temporaries, async-signal-safe). This is the
 * CLI's one piece of global state besides cli_stop_requested (session.h); the library has none.
 * When no handler of the command's own is installed for those signals (cli_install_stop_handlers),
 * output.c installs one for as long as a temporary exists: it removes the temporaries and then
 * dies of the signal as it would have. */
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
/* Write the document to `path` (NULL or "-" = stdout; see above) and free it. Returns 0 on
 * success; on failure fills msg (naming the path) and leaves no file behind. */
int output_commit(output *o, const char *path, char *msg, size_t msg_size);
void output_discard(output *o);

/* A destination being written, for output streamed as it is computed (sweep) or for several
 * files replaced together (report). */
typedef struct {
  FILE *f;          /* write here (stdout, the temporary file, or the file itself) */
  const char *path; /* as given, for messages; NULL for stdout */
  char *target;     /* the regular file or new name the temporary replaces; NULL otherwise */
  int slot;         /* the temporary's entry in the table of temporaries, -1 if none */
  int finished;     /* f flushed and closed (output_dest_finish) */
} output_dest;

/* Open the destination for `path` (NULL or "-": stdout). Returns 0, or -1 with msg filled and
 * nothing created. */
int output_dest_open(output_dest *d, const char *path, char *msg, size_t msg_size);
/* Flush and close what was written; a write error (ENOSPC, EIO) is reported here. The
 * temporary, if any, is not yet in place: output_dest_commit or _abandon must follow. Returns
 * 0, or -1 with msg filled (the destination is still to be abandoned). */
int output_dest_finish(output_dest *d, char *msg, size_t msg_size);
/* output_dest_finish if not done yet, then rename the temporary over the target. Returns 0,
 * or -1 with msg filled and the temporary removed. */
int output_dest_commit(output_dest *d, char *msg, size_t msg_size);
/* Give up: remove the temporary (the target keeps its old contents); stdout or a file written
 * in place keeps what was written. Safe after commit (does nothing). */
void output_dest_abandon(output_dest *d);

/* Remove every temporary file that output_dest_open created and that is not yet renamed or
 * removed. Async-signal-safe: for the CLI's signal handlers. */
void output_remove_temporaries(void);

/* Shortest round-trip decimal for a finite double; "null" for NaN/Inf (never expected). */
void format_number(char *buf, size_t size, double x);
void out_num(output *o, double x);
/* A JSON string literal (escapes quotes, backslashes and control characters). */
void out_json_string(output *o, const char *s);
/* A JSON array of n numbers. */
void out_json_array(output *o, size_t n, const double *x, size_t stride);

#endif
