/* --report DIR: a self-contained report of an optimize / tune / pareto / whatif run.
 *
 * Writes into DIR (created if missing; files replaced whole, each through a temporary file and
 * a rename): index.html (one page to open in a browser, inline CSS, no script, nothing from the
 * network: the problem summary, the before/after comparison, the plots below, and the JSON
 * document as tables), result.json (the command's JSON document as given), envelope.csv
 * (frequency_Hz, envelope before, position before, envelope after, position after),
 * envelope.svg (both envelope curves over the band with peak1/peak2 marked), layout.svg (the
 * body from the side, before and after, with the bogies and wheelsets, the keep-out zones and
 * every unit hanging under the body with its mass and suspension frequency), and pareto.svg
 * when a front is given (the points numbered in the order given, as the front table of
 * index.html). No plotting program is needed. The title is "eqtune COMMAND PROBLEM"; the plots
 * name the vehicle after PROBLEM. The plots are one table, report_plots (report.c), that both
 * the writer and index.html walk. */
#ifndef EQTUNE_CLI_REPORT_H
#define EQTUNE_CLI_REPORT_H

#include <stddef.h>
#include <stdio.h>

#include "eqtune/envelope.h"
#include "eqtune/model.h"
#include "eqtune/optimizer.h"

/* The command's JSON document as a tree of the values it wrote, for the result tables of
 * index.html: a json_writer whose `doc` is set (record.h) builds it while it writes the text, so
 * the report reads the command's values rather than parsing its text. The events follow the
 * writer's calls; a document that is not one well-formed value, or that ran out of memory, makes
 * report_write fail. */
typedef struct report_doc report_doc;
report_doc *report_doc_create(void); /* NULL: out of memory */
void report_doc_destroy(report_doc *d);
void report_doc_open(report_doc *d, int object); /* an object (1) or an array (0) begins */
void report_doc_close(report_doc *d);
void report_doc_key(report_doc *d, const char *key);
void report_doc_number(report_doc *d, double x); /* non-finite: null, as the JSON text has it */
void report_doc_integer(report_doc *d, long long x);
void report_doc_string(report_doc *d, const char *s);
void report_doc_bool(report_doc *d, int b);
void report_doc_null(report_doc *d);

typedef struct {
  const char *title;                     /* e.g. "eqtune optimize problems/paper.cfg" */
  const eqtune_vehicle *before;          /* the vehicle as given */
  const eqtune_vehicle *after;           /* the proposed vehicle (may equal before) */
  const eqtune_analysis *analysis;       /* band, step, response points, quantity */
  const eqtune_constraint_spec *constraints; /* keep-out zones, for layout.svg; may be NULL */
  const eqtune_pareto_front *front;      /* the pareto run's front (its points, reference point
                                            and dominated cloud); NULL or empty: no pareto.svg */
  const char *pareto_names[2];           /* the front's two objectives (NULL: peak1, peak2) */
  const int *pareto_shown;               /* [front->count] 1: in the front table and labelled
                                            in pareto.svg; NULL: every point */
  size_t pareto_knee, pareto_chosen;     /* 1-based numbers of the knee and of "after"; 0: none */
  const char *json;                      /* the command's JSON document (NUL-terminated):
                                            result.json */
  const report_doc *result;              /* the same document as values: the result tables of
                                            index.html (NULL: the JSON text shown as it is) */
} report_input;

/* Returns 0, or -1 with a one-sentence message in msg. */
int report_write(const char *dir, const report_input *in, char *msg, size_t msg_size);

/* One line plot of up to 4 series (y[s * n + i] over x[i]; non-finite points skipped), for the
 * reports of other commands (eqtune comfort): an SVG document with the report's axes, legend
 * and title style, written into the memory stream f. Returns 0 or -1 (out of memory). */
typedef struct {
  const char *heading, *subtitle, *xlabel, *ylabel;
  size_t series, n;
  const char *const *names; /* [series] */
  const double *x;          /* [n] */
  const double *y;          /* [series · n] */
} report_plot;
int report_plot_svg(FILE *f, const report_plot *p);

/* Write the named documents (name[i], text buf[i] of len[i] bytes) into DIR whole or not at all:
 * DIR is created if missing, each file goes through a temporary beside it and is renamed only
 * when every one is written. Returns 0, or -1 with a message. */
int report_write_files(const char *dir, size_t count, const char *const *names,
                       char *const *bufs, const size_t *lens, char *msg, size_t msg_size);

#endif
