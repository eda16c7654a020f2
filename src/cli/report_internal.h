/* The pieces of --report DIR (report.h) shared by its files:
 *
 *  - report_svg.c: the SVG primitives (canvas, frame, "nice" ticks and axes, polylines, legend,
 *    label placement that crosses no curve, marker or other label) and report_plot_svg;
 *  - report_envelope.c: the envelopes of both vehicles, envelope.csv and envelope.svg;
 *  - report_layout.c: layout.svg; report_pareto.c: pareto.svg;
 *  - report_html.c: index.html; report_result.c: the command's result as tables in it;
 *  - report_files.c: the whole-or-nothing writing of the files into DIR;
 *  - report_robust.c: eqtune robust's report (report_robust.h), on the primitives above;
 *  - report.c: the table of plots (report_plots) and report_write, which walks it.
 *
 * Colours: "before" blue, "after" orange, keep-out zones red, in every plot and in index.html. */
#ifndef EQTUNE_CLI_REPORT_INTERNAL_H
#define EQTUNE_CLI_REPORT_INTERNAL_H

#include <stddef.h>
#include <stdio.h>

#include "cli/report.h"

#define COLOUR_BEFORE "#1f77b4"
#define COLOUR_AFTER "#ff7f0e"
#define COLOUR_KEEP_OUT "#d62728"

#define CHAR_PX 6.4 /* a rough width of one character at font-size 11 */

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void report_msg(char *msg, size_t msg_size, const char *fmt, ...);

/* ---- SVG primitives (report_svg.c) --------------------------------------------------------- */

/* Text or attribute value: the five XML specials escaped; control characters, which XML 1.0
 * does not allow, become '?'. */
void svg_escape(FILE *f, const char *s);
/* The canvas, a <title>, the heading (what is plotted) and under it, smaller, the subtitle (the
 * command that made it). */
void svg_open(FILE *f, int width, int height, const char *heading, const char *subtitle);
/* 1, 2 or 5 x 10^k, about span/target. */
double svg_nice_step(double span, int target);
/* A tick label with as many decimals as the step needs ("0.5", "12", "2e-05"). */
void svg_tick_label(char *buf, size_t size, double v, double step);

/* A plot frame: the area in pixels and the data range it shows. */
typedef struct {
  double left, top, width, height; /* px */
  double xlo, xhi, ylo, yhi;       /* data; xlo < xhi, ylo < yhi */
} frame;

double svg_px(const frame *fr, double x);
double svg_py(const frame *fr, double y);
/* A data range widened so that it is not empty and, if `round_out`, ends on ticks. */
void svg_nice_range(double *lo, double *hi, int target, int round_out);
/* Ticks at the multiples of `step` within [lo, hi] (computed as k*step, not accumulated). */
void svg_ticks(double lo, double hi, double step, long *k0, long *k1);
/* Grid, frame, ticks with labels, and the two axis labels. */
void svg_axes(FILE *f, const frame *fr, const char *xlabel, const char *ylabel);
void svg_polyline(FILE *f, size_t n, const double *x, const double *y, const char *colour,
                  const char *dash);

typedef struct {
  double x0, y0, x1, y1;
} box;

/* What labels must not cross: polylines (pixel coordinates) and boxes (markers, legend, labels
 * already placed). */
typedef struct {
  size_t nline;
  const double *lx[4], *ly[4];
  size_t ln[4];
  box *boxes;
  size_t nbox, capbox;
} obstacles;

int svg_obstacles_add(obstacles *o, box b); /* 0, or -1: out of memory */
/* How many obstacles the box runs into. */
size_t svg_collisions(const obstacles *o, const box *b);

/* Where a label goes (svg_place_label). */
typedef struct {
  double x, y;       /* text position (baseline) */
  int anchor;        /* -1 end, 0 middle, 1 start */
  int leader;        /* 1: draw a line from (lead_x, lead_y) to the point */
  double lead_x, lead_y;
} label_spot;

/* Place a one-line label of `chars` characters for the point (x, y) inside `area`: the nearest
 * of a ring of positions around the point, going further out, that crosses nothing; else the
 * one that crosses least. Returns the text's anchor position and alignment, and whether the
 * label sits away from the point (the caller draws a leader line). The label's box becomes an
 * obstacle. */
label_spot svg_place_label(obstacles *o, const box *area, double x, double y, size_t chars);
const char *svg_anchor(int anchor); /* "start", "middle", "end" */
/* A legend box in the corner of the frame that crosses the curves least: one line sample per
 * entry. The box becomes an obstacle. */
void svg_legend(FILE *f, const frame *fr, obstacles *o, size_t n, const char *const *names,
                const char *const *colours);

/* ---- what the documents are made from ------------------------------------------------------ */

/* "Displacement" for "displacement". */
void report_capitalised(char *buf, size_t size, const char *s);

/* The command and the problem file from a title "eqtune COMMAND PATH" (either may be empty
 * when the title has another form); the vehicle is named after the problem file. */
typedef struct {
  char command[32];
  char problem[1024];
  char vehicle[1100]; /* "the vehicle of paper.cfg" */
} report_names;

/* The envelope curve and peaks of one vehicle over the band grid. */
typedef struct {
  double *value, *position_m; /* [count] */
  eqtune_envelope_summary result;
} curve;

typedef struct {
  size_t count;
  double *frequency_Hz; /* [count], the band grid */
  curve before, after;
} curves;

/* Both vehicles' envelopes (report_envelope.c); 0, or -1 with a message. */
int report_curves_compute(const report_input *in, curves *c, char *msg, size_t msg_size);
void report_curves_free(curves *c);

/* Everything a document of the report is written from. */
typedef struct {
  const report_input *in;
  const report_names *nm;
  const char *title; /* the command line that made the report */
  const curves *c;
  const char *quantity_label; /* eqtune_quantity_name */
  const char *quantity_unit;  /* eqtune_quantity_unit */
} report_context;

/* A document writer: 0, or -1 (out of memory). */
typedef int (*report_writer)(FILE *f, const report_context *r);

/* One plot of the report: its file, the writer, whether this report has it, and its <figure>
 * in index.html (an <img> of the file and a caption saying what it shows). */
typedef struct {
  const char *file;
  report_writer write;
  int (*wanted)(const report_input *in); /* NULL: every report */
  void (*figure)(FILE *f, const report_context *r);
} report_plot_doc;

/* The plots in the order index.html shows them (report.c). */
extern const report_plot_doc report_plots[];
extern const size_t report_plot_count;
int report_plot_wanted(const report_plot_doc *p, const report_input *in);

int report_write_csv(FILE *f, const report_context *r);      /* envelope.csv */
int report_envelope_svg(FILE *f, const report_context *r);   /* envelope.svg */
void report_envelope_figure(FILE *f, const report_context *r);
int report_layout_svg(FILE *f, const report_context *r);     /* layout.svg */
void report_layout_figure(FILE *f, const report_context *r);
int report_pareto_svg(FILE *f, const report_context *r);     /* pareto.svg */
void report_pareto_figure(FILE *f, const report_context *r);
int report_index_html(FILE *f, const report_context *r);     /* index.html */
/* The command's result as tables, the "Result" section of index.html (report_result.c). */
int report_result_html(FILE *f, const report_context *r);

/* A number as table text: six significant digits, integers as they are, "—" for a missing one. */
void report_num_text(char *buf, size_t size, double v);
/* "DIR/NAME" (malloc'd), or NULL: out of memory. */
char *report_join(const char *dir, const char *name);
int report_pareto_wanted(const report_input *in);

/* The unit of `name` in `v`, or NULL. */
const eqtune_equipment *report_find_unit(const eqtune_vehicle *v, const char *name);

#endif
