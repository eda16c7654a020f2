/* --report DIR (report.h).
 *
 * Order of work, so that a failure leaves as little behind as possible: the envelopes of both
 * vehicles are computed first, then every document is built in memory, and only then is DIR
 * touched. Each document goes to a temporary file beside its destination (output_dest_open,
 * which also follows a symbolic link and writes a FIFO or device in place); only when all of
 * them are written are they renamed into place, so a failed write replaces nothing. (A failed rename, which needs a
 * concurrent change of DIR, can leave the earlier files of the report replaced and the later
 * ones not; every file is still whole.)
 *
 * The SVG is written by hand: a fixed canvas, one plot frame with "nice" ticks (1, 2, 5 x 10^k),
 * pixel coordinates with two decimals. Text from the user (title, unit names) is XML-escaped.
 * Every plot is titled with what it shows (quantity, vehicle) above the command line that made
 * it; units are in parentheses everywhere. Labels are placed where they cross no curve, no
 * marker and no other label (place_label; a leader line joins a label moved away from its
 * point). index.html is one page with inline CSS and no script: the problem summary, the
 * before/after comparison, the plots (the SVG files beside it) and the command's JSON document
 * rendered as tables (json_* below: a small parser; a document it cannot parse is shown as
 * text). */
#define _POSIX_C_SOURCE 200809L
#include "cli/report.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/output.h"

#define COLOUR_BEFORE "#1f77b4"
#define COLOUR_AFTER "#ff7f0e"
#define COLOUR_KEEP_OUT "#d62728"

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void set_msg(char *msg, size_t msg_size, const char *fmt, ...) {
  if (!msg || msg_size == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, msg_size, fmt, ap);
  va_end(ap);
}

/* ---- the data: envelope curves and peaks of both vehicles ------------------------------ */

typedef struct {
  double *value, *position_m; /* [count] */
  eqtune_objective_result result;
} curve;

typedef struct {
  size_t count;
  double *frequency_Hz; /* [count], the band grid */
  curve before, after;
} curves;

static void curves_free(curves *c) {
  free(c->frequency_Hz);
  free(c->before.value);
  free(c->before.position_m);
  free(c->after.value);
  free(c->after.position_m);
}

/* The envelope over the band grid and the peaks of one vehicle. The envelope is copied before
 * the peaks are evaluated: its pointers are only valid until the next call on the workspace. */
static eqtune_status envelope_of(const eqtune_vehicle *v, const eqtune_analysis *an, curves *c,
                                 curve *out, eqtune_error *err) {
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  const double *f = NULL, *value = NULL, *position = NULL;
  size_t n = 0;
  eqtune_status st = eqtune_model_create(v, &m, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_ws_create(m, an, &ws, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_compute(ws, &f, &value, &position, &n, err);
  if (st == EQTUNE_OK && c->frequency_Hz && n != c->count)
    st = eqtune_error_set(err, EQTUNE_EINVAL, "the band grids of the two vehicles differ");
  if (st == EQTUNE_OK) {
    out->value = malloc(n * sizeof *out->value);
    out->position_m = malloc(n * sizeof *out->position_m);
    if (!c->frequency_Hz) {
      c->frequency_Hz = malloc(n * sizeof *c->frequency_Hz);
      if (c->frequency_Hz) memcpy(c->frequency_Hz, f, n * sizeof *f);
      c->count = n;
    }
    if (!out->value || !out->position_m || !c->frequency_Hz) {
      st = eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory");
    } else {
      memcpy(out->value, value, n * sizeof *value);
      memcpy(out->position_m, position, n * sizeof *position);
    }
  }
  if (st == EQTUNE_OK) st = eqtune_objective_eval(ws, &out->result, NULL, err);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}

static int compute_curves(const report_input *in, curves *c, char *msg, size_t msg_size) {
  eqtune_error err;
  eqtune_error_clear(&err);
  if (envelope_of(in->before, in->analysis, c, &c->before, &err) != EQTUNE_OK) {
    set_msg(msg, msg_size, "report: the vehicle as given: %s", err.msg);
    return -1;
  }
  if (in->after == in->before) { /* nothing proposed: the same curve twice */
    c->after.value = malloc(c->count * sizeof *c->after.value);
    c->after.position_m = malloc(c->count * sizeof *c->after.position_m);
    if (!c->after.value || !c->after.position_m) {
      set_msg(msg, msg_size, "report: out of memory");
      return -1;
    }
    memcpy(c->after.value, c->before.value, c->count * sizeof *c->after.value);
    memcpy(c->after.position_m, c->before.position_m, c->count * sizeof *c->after.position_m);
    c->after.result = c->before.result;
    return 0;
  }
  if (envelope_of(in->after, in->analysis, c, &c->after, &err) != EQTUNE_OK) {
    set_msg(msg, msg_size, "report: the proposed vehicle: %s", err.msg);
    return -1;
  }
  return 0;
}

/* ---- SVG helpers ----------------------------------------------------------------------- */

/* Text or attribute value: the five XML specials escaped; control characters, which XML 1.0
 * does not allow, become '?'. */
static void xml_text(FILE *f, const char *s) {
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    switch (*p) {
    case '&': fputs("&amp;", f); break;
    case '<': fputs("&lt;", f); break;
    case '>': fputs("&gt;", f); break;
    case '"': fputs("&quot;", f); break;
    case '\'': fputs("&apos;", f); break;
    default:
      if (*p < 0x20 && *p != '\t' && *p != '\n') fputc('?', f);
      else fputc(*p, f);
    }
  }
}

/* The canvas, a <title>, the heading (what is plotted) and under it, smaller, the subtitle (the
 * command that made it). */
static void svg_open(FILE *f, int width, int height, const char *heading, const char *subtitle) {
  fprintf(f,
          "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
          "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n",
          width, height, width, height);
  fputs("<title>", f);
  xml_text(f, heading);
  fputs("</title>\n", f);
  fprintf(f, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", width, height);
  fprintf(f, "<text x=\"%d\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">",
          width / 2);
  xml_text(f, heading);
  fputs("</text>\n", f);
  if (subtitle && subtitle[0]) {
    fprintf(f, "<text x=\"%d\" y=\"39\" text-anchor=\"middle\" font-size=\"11\" fill=\"#555\">",
            width / 2);
    xml_text(f, subtitle);
    fputs("</text>\n", f);
  }
}

/* 1, 2 or 5 x 10^k, about span/target. */
static double nice_step(double span, int target) {
  const double raw = span / target;
  const double mag = pow(10.0, floor(log10(raw)));
  const double r = raw / mag;
  return (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
}

/* A tick label with as many decimals as the step needs ("0.5", "12", "2e-05"). */
static void tick_label(char *buf, size_t size, double v, double step) {
  if (fabs(v) < 1e-9 * step) v = 0.0; /* no "-0" */
  if (step < 1e-3 || fabs(v) >= 1e6) {
    snprintf(buf, size, "%g", v);
    return;
  }
  const int decimals = step >= 1.0 ? 0 : (int)ceil(-log10(step) - 1e-9);
  snprintf(buf, size, "%.*f", decimals, v);
}

/* A plot frame: the area in pixels and the data range it shows. */
typedef struct {
  double left, top, width, height; /* px */
  double xlo, xhi, ylo, yhi;       /* data; xlo < xhi, ylo < yhi */
} frame;

static double px(const frame *fr, double x) {
  return fr->left + (x - fr->xlo) / (fr->xhi - fr->xlo) * fr->width;
}
static double py(const frame *fr, double y) {
  return fr->top + fr->height - (y - fr->ylo) / (fr->yhi - fr->ylo) * fr->height;
}

/* A data range widened so that it is not empty and, if `round_out`, ends on ticks. */
static void nice_range(double *lo, double *hi, int target, int round_out) {
  if (!(*hi > *lo)) {
    const double d = *lo != 0.0 ? 0.1 * fabs(*lo) : 1.0;
    *lo -= d;
    *hi += d;
  }
  if (round_out) {
    const double step = nice_step(*hi - *lo, target);
    *lo = floor(*lo / step + 1e-9) * step;
    *hi = ceil(*hi / step - 1e-9) * step;
  }
}

/* Ticks at the multiples of `step` within [lo, hi] (computed as k*step, not accumulated). */
static void ticks(double lo, double hi, double step, long *k0, long *k1) {
  *k0 = (long)ceil(lo / step - 1e-9);
  *k1 = (long)floor(hi / step + 1e-9);
}

/* Grid, frame, ticks with labels, and the two axis labels. */
static void draw_axes(FILE *f, const frame *fr, const char *xlabel, const char *ylabel) {
  const double xstep = nice_step(fr->xhi - fr->xlo, 10), ystep = nice_step(fr->yhi - fr->ylo, 6);
  const double bottom = fr->top + fr->height, right = fr->left + fr->width;
  char label[64];
  long k0, k1;
  fputs("<g stroke=\"#e0e0e0\" stroke-width=\"1\">\n", f);
  ticks(fr->xlo, fr->xhi, xstep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double x = px(fr, (double)k * xstep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", x, fr->top, x, bottom);
  }
  ticks(fr->ylo, fr->yhi, ystep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double y = py(fr, (double)k * ystep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", fr->left, y, right, y);
  }
  fputs("</g>\n", f);
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
          "stroke=\"black\"/>\n",
          fr->left, fr->top, fr->width, fr->height);

  fputs("<g stroke=\"black\">\n", f);
  ticks(fr->xlo, fr->xhi, xstep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double x = px(fr, (double)k * xstep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", x, bottom, x, bottom + 5);
  }
  ticks(fr->ylo, fr->yhi, ystep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double y = py(fr, (double)k * ystep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", fr->left - 5, y, fr->left, y);
  }
  fputs("</g>\n", f);

  fputs("<g text-anchor=\"middle\">\n", f);
  ticks(fr->xlo, fr->xhi, xstep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    tick_label(label, sizeof label, (double)k * xstep, xstep);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">%s</text>\n", px(fr, (double)k * xstep), bottom + 18,
            label);
  }
  fputs("</g>\n<g text-anchor=\"end\">\n", f);
  ticks(fr->ylo, fr->yhi, ystep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    tick_label(label, sizeof label, (double)k * ystep, ystep);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">%s</text>\n", fr->left - 8, py(fr, (double)k * ystep) + 4,
            label);
  }
  fputs("</g>\n", f);

  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\">", fr->left + 0.5 * fr->width,
          bottom + 40);
  xml_text(f, xlabel);
  fputs("</text>\n", f);
  const double cy = fr->top + 0.5 * fr->height, cx = fr->left - 58;
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" transform=\"rotate(-90 %.2f %.2f)\">",
          cx, cy, cx, cy);
  xml_text(f, ylabel);
  fputs("</text>\n", f);
}

/* ---- what is plotted: quantity, units, vehicle ---------------------------------------------- */

/* Units of the envelope: the response per unit track displacement. */
static const char *quantity_unit(eqtune_quantity q) {
  switch (q) {
  case EQTUNE_QUANTITY_VELOCITY: return "(m/s)/m";
  case EQTUNE_QUANTITY_ACCELERATION: return "(m/s\xc2\xb2)/m";
  default: return "m/m";
  }
}

static const char *quantity_label(eqtune_quantity q) {
  const char *name = eqtune_quantity_name(q);
  return name ? name : "response";
}

/* "Displacement" for "displacement". */
static void capitalised(char *buf, size_t size, const char *s) {
  snprintf(buf, size, "%s", s);
  if (buf[0] >= 'a' && buf[0] <= 'z') buf[0] = (char)(buf[0] - 'a' + 'A');
}

/* The command and the problem file from a title "eqtune COMMAND PATH" (either may be empty
 * when the title has another form); the vehicle is named after the problem file. */
typedef struct {
  char command[32];
  char problem[1024];
  char vehicle[1100]; /* "the vehicle of paper.cfg" */
} report_names;

static void names_of(const char *title, report_names *n) {
  memset(n, 0, sizeof *n);
  if (strncmp(title, "eqtune ", 7) == 0) {
    const char *cmd = title + 7, *sp = strchr(cmd, ' ');
    if (sp && (size_t)(sp - cmd) < sizeof n->command) {
      memcpy(n->command, cmd, (size_t)(sp - cmd));
      snprintf(n->problem, sizeof n->problem, "%s", sp + 1);
    }
  }
  const char *base = strrchr(n->problem, '/');
  base = base ? base + 1 : n->problem;
  if (base[0]) snprintf(n->vehicle, sizeof n->vehicle, "the vehicle of %s", base);
  else snprintf(n->vehicle, sizeof n->vehicle, "the vehicle");
}

/* ---- label placement --------------------------------------------------------------------- */

#define CHAR_PX 6.4 /* a rough width of one character at font-size 11 */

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

static int obstacles_add(obstacles *o, box b) {
  if (o->nbox == o->capbox) {
    const size_t cap = o->capbox ? 2 * o->capbox : 32;
    box *p = realloc(o->boxes, cap * sizeof *p);
    if (!p) return -1;
    o->boxes = p;
    o->capbox = cap;
  }
  o->boxes[o->nbox++] = b;
  return 0;
}

static int boxes_overlap(const box *a, const box *b) {
  return a->x0 < b->x1 && b->x0 < a->x1 && a->y0 < b->y1 && b->y0 < a->y1;
}

/* Does the segment (x0,y0)-(x1,y1) pass through the box? (Liang-Barsky clipping) */
static int segment_hits(double x0, double y0, double x1, double y1, const box *b) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - b->x0, b->x1 - x0, y0 - b->y0, b->y1 - y0};
  for (int i = 0; i < 4; i++) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return 0;
    } else {
      const double t = q[i] / p[i];
      if (p[i] < 0.0) {
        if (t > t1) return 0;
        if (t > t0) t0 = t;
      } else {
        if (t < t0) return 0;
        if (t < t1) t1 = t;
      }
    }
  }
  return 1;
}

/* How many obstacles the box runs into. */
static size_t collisions(const obstacles *o, const box *b) {
  size_t n = 0;
  for (size_t k = 0; k < o->nline; k++)
    for (size_t i = 0; i + 1 < o->ln[k]; i++) {
      const double *x = o->lx[k], *y = o->ly[k];
      if ((x[i] < b->x0 && x[i + 1] < b->x0) || (x[i] > b->x1 && x[i + 1] > b->x1)) continue;
      if ((y[i] < b->y0 && y[i + 1] < b->y0) || (y[i] > b->y1 && y[i + 1] > b->y1)) continue;
      n += (size_t)segment_hits(x[i], y[i], x[i + 1], y[i + 1], b);
    }
  for (size_t i = 0; i < o->nbox; i++) n += (size_t)boxes_overlap(&o->boxes[i], b);
  return n;
}

/* Place a one-line label of `chars` characters for the point (x, y) inside `area`: the nearest
 * of a ring of positions around the point, going further out, that crosses nothing; else the
 * one that crosses least. Writes the text's anchor position and alignment; returns 1 when the
 * label sits away from the point (the caller draws a leader line to *lead_x, *lead_y). The
 * label's box becomes an obstacle. */
typedef struct {
  double x, y;       /* text position (baseline) */
  int anchor;        /* -1 end, 0 middle, 1 start */
  int leader;        /* 1: draw a line from (lead_x, lead_y) to the point */
  double lead_x, lead_y;
} label_spot;

static label_spot place_label(obstacles *o, const box *area, double x, double y, size_t chars) {
  const double w = CHAR_PX * (double)chars + 4, h = 13;
  static const double dirs[8][2] = {{1, -1}, {-1, -1}, {1, 1}, {-1, 1},
                                    {0, -1}, {0, 1},   {1, 0}, {-1, 0}};
  static const double dist[6] = {6, 18, 32, 50, 75, 110};
  label_spot best = {x + 6, y - 6, 1, 0, x, y};
  box best_box = {x + 4, y - 19, x + 4 + w, y - 6};
  size_t best_hits = (size_t)-1;
  for (int d = 0; d < 6 && best_hits; d++)
    for (int k = 0; k < 8 && best_hits; k++) {
      const double dx = dirs[k][0] * dist[d], dy = dirs[k][1] * dist[d];
      /* the box corner nearest to the point sits at (x+dx, y+dy) */
      box b;
      if (dirs[k][0] > 0) b.x0 = x + dx, b.x1 = b.x0 + w;
      else if (dirs[k][0] < 0) b.x1 = x + dx, b.x0 = b.x1 - w;
      else b.x0 = x - 0.5 * w, b.x1 = x + 0.5 * w;
      if (dirs[k][1] < 0) b.y1 = y + dy, b.y0 = b.y1 - h;
      else if (dirs[k][1] > 0) b.y0 = y + dy, b.y1 = b.y0 + h;
      else b.y0 = y - 0.5 * h, b.y1 = y + 0.5 * h;
      if (b.x0 < area->x0 || b.x1 > area->x1 || b.y0 < area->y0 || b.y1 > area->y1) continue;
      const box margin = {b.x0 - 2, b.y0 - 2, b.x1 + 2, b.y1 + 2}; /* keep clear of the curves */
      const size_t hits = collisions(o, &margin);
      if (hits < best_hits) {
        best_hits = hits;
        best_box = b;
        best.anchor = dirs[k][0] > 0 ? 1 : dirs[k][0] < 0 ? -1 : 0;
        best.x = best.anchor > 0 ? b.x0 + 2 : best.anchor < 0 ? b.x1 - 2 : 0.5 * (b.x0 + b.x1);
        best.y = b.y1 - 3;
        best.leader = d >= 2;
        /* the leader ends at the middle of the box side that faces the point */
        best.lead_x = fmin(fmax(x, b.x0), b.x1);
        best.lead_y = fmin(fmax(y, b.y0), b.y1);
      }
    }
  obstacles_add(o, best_box);
  return best;
}

static const char *anchor_attr(int anchor) {
  return anchor > 0 ? "start" : anchor < 0 ? "end" : "middle";
}

/* A legend box in the corner of the frame that crosses the curves least: one line sample per
 * entry. The box becomes an obstacle. */
static void draw_legend(FILE *f, const frame *fr, obstacles *o, size_t n, const char *const *names,
                        const char *const *colours) {
  size_t longest = 0;
  for (size_t i = 0; i < n; i++)
    if (strlen(names[i]) > longest) longest = strlen(names[i]);
  const double w = 52 + CHAR_PX * (double)longest, h = 8 + 18.0 * (double)n;
  const double xs[2] = {fr->left + fr->width - w - 10, fr->left + 10};
  const double ys[2] = {fr->top + 10, fr->top + fr->height - h - 10};
  box best = {xs[0], ys[0], xs[0] + w, ys[0] + h};
  size_t best_hits = (size_t)-1;
  for (int j = 0; j < 2; j++)
    for (int i = 0; i < 2; i++) {
      const box b = {xs[i], ys[j], xs[i] + w, ys[j] + h};
      const size_t hits = collisions(o, &b);
      if (hits < best_hits) best_hits = hits, best = b;
    }
  obstacles_add(o, best);
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"white\" "
          "fill-opacity=\"0.9\" stroke=\"#999\"/>\n",
          best.x0, best.y0, w, h);
  for (size_t i = 0; i < n; i++) {
    const double ly = best.y0 + 16 + 18.0 * (double)i;
    fprintf(f,
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
            "stroke-width=\"2\"/>\n",
            best.x0 + 8, ly - 4, best.x0 + 36, ly - 4, colours[i]);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">", best.x0 + 44, ly);
    xml_text(f, names[i]);
    fputs("</text>\n", f);
  }
}

/* ---- envelope.csv ---------------------------------------------------------------------- */

static void write_csv(FILE *f, const curves *c) {
  char b[5][40];
  fputs("frequency_Hz,before,before_position_m,after,after_position_m\n", f);
  for (size_t i = 0; i < c->count; i++) {
    format_number(b[0], sizeof b[0], c->frequency_Hz[i]);
    format_number(b[1], sizeof b[1], c->before.value[i]);
    format_number(b[2], sizeof b[2], c->before.position_m[i]);
    format_number(b[3], sizeof b[3], c->after.value[i]);
    format_number(b[4], sizeof b[4], c->after.position_m[i]);
    fprintf(f, "%s,%s,%s,%s,%s\n", b[0], b[1], b[2], b[3], b[4]);
  }
}

/* ---- envelope.svg ---------------------------------------------------------------------- */

/* The curve in pixels (finite points only); returns the count. */
static size_t curve_pixels(const frame *fr, const curves *c, const double *value, double *x,
                           double *y) {
  size_t n = 0;
  for (size_t i = 0; i < c->count; i++) {
    if (!isfinite(value[i])) continue;
    x[n] = px(fr, c->frequency_Hz[i]);
    y[n] = py(fr, value[i]);
    n++;
  }
  return n;
}

static void draw_polyline(FILE *f, size_t n, const double *x, const double *y, const char *colour,
                          const char *dash) {
  fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\"%s%s%s points=\"", colour,
          dash ? " stroke-dasharray=\"" : "", dash ? dash : "", dash ? "\"" : "");
  for (size_t i = 0; i < n; i++)
    fprintf(f, "%s%.2f,%.2f", i == 0 ? "" : i % 8 == 0 ? "\n" : " ", x[i], y[i]);
  fputs("\"/>\n", f);
}

typedef struct {
  const eqtune_peak *p;
  const char *which, *curve_name, *colour;
} peak_mark;

static int write_envelope_svg(FILE *f, const report_names *nm, const char *title,
                              const report_input *in, const curves *c) {
  const eqtune_quantity q = in->analysis->quantity;
  frame fr = {.left = 90, .top = 58, .width = 690, .height = 330};
  fr.xlo = in->analysis->band_Hz[0];
  fr.xhi = in->analysis->band_Hz[1];
  double top = 0.0;
  const curve *both[2] = {&c->before, &c->after};
  for (int k = 0; k < 2; k++) {
    for (size_t i = 0; i < c->count; i++)
      if (isfinite(both[k]->value[i]) && both[k]->value[i] > top) top = both[k]->value[i];
    const eqtune_objective_result *r = &both[k]->result;
    if (r->has_peak1 && isfinite(r->peak1.value) && r->peak1.value > top) top = r->peak1.value;
    if (r->has_peak2 && isfinite(r->peak2.value) && r->peak2.value > top) top = r->peak2.value;
  }
  fr.ylo = 0.0;
  fr.yhi = 1.12 * top; /* room above the highest peak for its label */
  nice_range(&fr.xlo, &fr.xhi, 10, 0);
  nice_range(&fr.ylo, &fr.yhi, 6, 1);

  const size_t n_alloc = c->count ? c->count : 1;
  double *cx[2] = {malloc(n_alloc * sizeof(double)), malloc(n_alloc * sizeof(double))};
  double *cy[2] = {malloc(n_alloc * sizeof(double)), malloc(n_alloc * sizeof(double))};
  obstacles o = {0};
  int rc = -1;
  if (!cx[0] || !cx[1] || !cy[0] || !cy[1]) goto done;
  const int same = in->after == in->before;
  for (int k = 0; k < 2; k++) {
    o.ln[k] = curve_pixels(&fr, c, both[k]->value, cx[k], cy[k]);
    o.lx[k] = cx[k];
    o.ly[k] = cy[k];
  }
  o.nline = 2;

  char heading[1400], qcap[64], ylabel[96];
  capitalised(qcap, sizeof qcap, quantity_label(q));
  snprintf(heading, sizeof heading, "%s envelope over the body, before and after: %s", qcap,
           nm->vehicle);
  svg_open(f, 800, 450, heading, title);
  snprintf(ylabel, sizeof ylabel, "%s envelope (%s)", quantity_label(q), quantity_unit(q));
  draw_axes(f, &fr, "frequency (Hz)", ylabel);
  /* "after" first and solid, "before" on top of it dashed, so that equal curves both show */
  draw_polyline(f, o.ln[1], cx[1], cy[1], COLOUR_AFTER, NULL);
  draw_polyline(f, o.ln[0], cx[0], cy[0], COLOUR_BEFORE, same ? "5 4" : NULL);

  peak_mark marks[4];
  int nmark = 0;
  for (int k = 0; k < 2; k++) {
    const eqtune_objective_result *r = &both[k]->result;
    const char *name = k == 0 ? "before" : "after";
    const char *colour = k == 0 ? COLOUR_BEFORE : COLOUR_AFTER;
    if (r->has_peak1 && isfinite(r->peak1.frequency_Hz) && isfinite(r->peak1.value))
      marks[nmark++] = (peak_mark){&r->peak1, "peak1", name, colour};
    if (r->has_peak2 && isfinite(r->peak2.frequency_Hz) && isfinite(r->peak2.value))
      marks[nmark++] = (peak_mark){&r->peak2, "peak2", name, colour};
  }
  /* markers are obstacles for every label */
  for (int i = 0; i < nmark; i++) {
    const double x = px(&fr, marks[i].p->frequency_Hz), y = py(&fr, marks[i].p->value);
    if (obstacles_add(&o, (box){x - 5, y - 5, x + 5, y + 5})) goto done;
  }
  const char *names[2] = {"before", "after"}, *colours[2] = {COLOUR_BEFORE, COLOUR_AFTER};
  draw_legend(f, &fr, &o, 2, names, colours);
  const box area = {fr.left + 2, fr.top + 2, fr.left + fr.width - 2, fr.top + fr.height - 2};
  for (int i = 0; i < nmark; i++) {
    const peak_mark *m = &marks[i];
    const double x = px(&fr, m->p->frequency_Hz), y = py(&fr, m->p->value);
    char v[40], pos[40], text[64];
    format_number(v, sizeof v, m->p->value);
    format_number(pos, sizeof pos, m->p->position_m);
    snprintf(text, sizeof text, "%s %.2f Hz", m->which, m->p->frequency_Hz);
    const label_spot s = place_label(&o, &area, x, y, strlen(text));
    if (s.leader)
      fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
                 "stroke-width=\"0.8\"/>\n", x, y, s.lead_x, s.lead_y, m->colour);
    fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"white\" stroke=\"%s\" "
               "stroke-width=\"1.5\"><title>%s %s: %.4f Hz, %s %s at x = %s m</title></circle>\n",
            x, y, m->colour, m->curve_name, m->which, m->p->frequency_Hz, v, quantity_unit(q), pos);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"%s\" fill=\"%s\" font-size=\"11\">%s</text>\n",
            s.x, s.y, anchor_attr(s.anchor), m->colour, text);
  }
  if (same)
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\" fill=\"#555\">no change proposed: "
               "the two curves are one</text>\n", fr.left + 8, fr.top + fr.height + 58);
  rc = 0;
done:
  fputs("</svg>\n", f);
  for (int k = 0; k < 2; k++) {
    free(cx[k]);
    free(cy[k]);
  }
  free(o.boxes);
  return rc;
}

/* ---- layout.svg ------------------------------------------------------------------------ */
/* Two panels, before and after, each the body seen from the side with the bogies under its
 * ends (secondary spring, frame, two wheelsets on the rail) and every unit hanging under the
 * body (on a spring when elastically mounted, on a rigid link otherwise), drawn as long as its
 * footprint; under each unit its name, mass and suspension frequency. In the after panel a
 * dashed outline and an arrow show where a moved unit was. Keep-out zones are hatched. */

#define LINE_PX 12.0       /* one line of a unit's label */
#define LABEL_MAX_LEVELS 4

/* The footprint of a unit: [lo, hi] (lo == hi for a point unit). */
static void footprint(const eqtune_equipment *e, double *lo, double *hi) {
  const double half = e->length_m > 0 ? 0.5 * e->length_m : 0.0;
  *lo = e->position_m - half;
  *hi = e->position_m + half;
}

static const eqtune_equipment *find_unit(const eqtune_vehicle *v, const char *name) {
  for (size_t i = 0; i < v->equipment_count; i++)
    if (strcmp(v->equipment[i].name, name) == 0) return &v->equipment[i];
  return NULL;
}

/* A label block under the panel: up to three lines, centred at x, on a level below the rail. */
typedef struct {
  double x, width;
  int level;
  int lines;
  char text[3][96];
  int bold[3];
  double item_bottom; /* where the leader line starts */
} label_block;

static int by_block_x(const void *a, const void *b) {
  const label_block *x = *(label_block *const *)a, *y = *(label_block *const *)b;
  return (x->x > y->x) - (x->x < y->x);
}

/* Levels for the label blocks: each takes the first level where it does not run into the block
 * before it on that level (else the level that ends first). Returns the number of levels. */
static int block_levels(label_block *blocks, size_t n) {
  label_block **order = malloc((n ? n : 1) * sizeof *order);
  if (!order) return -1;
  for (size_t i = 0; i < n; i++) order[i] = &blocks[i];
  qsort(order, n, sizeof *order, by_block_x);
  double right[LABEL_MAX_LEVELS];
  for (int l = 0; l < LABEL_MAX_LEVELS; l++) right[l] = -INFINITY;
  int used = n ? 1 : 0;
  for (size_t k = 0; k < n; k++) {
    label_block *b = order[k];
    int best = 0;
    for (int l = 0; l < LABEL_MAX_LEVELS; l++) {
      if (right[l] + 8 <= b->x - 0.5 * b->width) { best = l; break; }
      if (right[l] < right[best]) best = l;
    }
    b->level = best;
    right[best] = b->x + 0.5 * b->width;
    if (best + 1 > used) used = best + 1;
  }
  free(order);
  return used;
}

/* A vertical zigzag spring from y0 down to y1 at x. */
static void draw_spring(FILE *f, double x, double y0, double y1, const char *colour) {
  const int turns = 4;
  const double h = (y1 - y0) / (2 * turns + 2);
  fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.2\" points=\"%.2f,%.2f %.2f,%.2f",
          colour, x, y0, x, y0 + h);
  for (int i = 0; i < 2 * turns; i++)
    fprintf(f, " %.2f,%.2f", x + (i % 2 ? -4.0 : 4.0), y0 + h * (i + 1.5));
  fprintf(f, " %.2f,%.2f %.2f,%.2f\"/>\n", x, y1 - h, x, y1);
}

typedef struct {
  double body_top, body_bottom, unit_top, unit_bottom, frame_y, wheel_y, rail_y, labels_y;
} panel_rows;

static panel_rows rows_at(double top) {
  panel_rows r;
  r.body_top = top;
  r.body_bottom = top + 22;
  r.unit_top = r.body_bottom + 14;
  r.unit_bottom = r.unit_top + 18;
  r.frame_y = r.body_bottom + 18;
  r.wheel_y = r.frame_y + 13;
  r.rail_y = r.wheel_y + 6;
  r.labels_y = r.rail_y + 20;
  return r;
}

/* The label blocks of one panel: one per unit (name; mass; frequency or "rigid"), then one per
 * bogie. In the after panel a value that differs from before is bold. */
static size_t panel_blocks(const frame *fr, const eqtune_vehicle *v, const eqtune_vehicle *ref,
                           const panel_rows *r, label_block *blocks) {
  size_t n = 0;
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i];
    if (!isfinite(e->position_m)) continue;
    const eqtune_equipment *o = ref ? find_unit(ref, e->name) : NULL;
    label_block *b = &blocks[n++];
    memset(b, 0, sizeof *b);
    b->x = px(fr, e->position_m);
    b->lines = 3;
    char m[40], fq[40];
    format_number(m, sizeof m, e->mass_kg);
    snprintf(b->text[0], sizeof b->text[0], "%s", e->name);
    snprintf(b->text[1], sizeof b->text[1], "%s kg", m);
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      snprintf(fq, sizeof fq, "%.3g", eqtune_equipment_mount_values(e).frequency_Hz);
      snprintf(b->text[2], sizeof b->text[2], "%s Hz", fq);
    } else {
      snprintf(b->text[2], sizeof b->text[2], "rigid");
    }
    if (o) {
      b->bold[1] = o->mass_kg != e->mass_kg;
      b->bold[2] = o->mount != e->mount ||
                   (e->mount == EQTUNE_MOUNT_ELASTIC && eqtune_equipment_mount_values(o).frequency_Hz !=
                                                           eqtune_equipment_mount_values(e).frequency_Hz);
    }
    size_t w = 0;
    for (int l = 0; l < 3; l++)
      if (strlen(b->text[l]) > w) w = strlen(b->text[l]);
    b->width = CHAR_PX * (double)w;
    b->item_bottom = r->unit_bottom;
  }
  for (int k = 0; k < 2; k++) {
    const double p = v->bogies.positions_m[k];
    if (!isfinite(p)) continue;
    label_block *b = &blocks[n++];
    memset(b, 0, sizeof *b);
    char sp[40];
    format_number(sp, sizeof sp, p);
    b->x = px(fr, p);
    b->lines = 2;
    snprintf(b->text[0], sizeof b->text[0], "bogie");
    snprintf(b->text[1], sizeof b->text[1], "%s m", sp);
    b->width = CHAR_PX * (double)(strlen(b->text[1]) > 5 ? strlen(b->text[1]) : 5);
    b->item_bottom = r->rail_y;
  }
  return n;
}

static double level_height(void) { return 3 * LINE_PX + 8; }

/* One panel; returns its height. */
static double draw_panel(FILE *f, const frame *fr, const report_input *in, const eqtune_vehicle *v,
                         const eqtune_vehicle *ref, double top, const char *name,
                         const char *colour, label_block *blocks) {
  const panel_rows r = rows_at(top);
  const double L = v->body.length_m;
  const eqtune_constraint_spec *cs = in->constraints;
  const size_t zones = cs && cs->keep_out_m ? cs->keep_out_count : 0;
  const size_t nb = panel_blocks(fr, v, ref, &r, blocks);
  int levels = block_levels(blocks, nb);
  if (levels < 1) levels = 1;

  fprintf(f, "<g><text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" font-weight=\"bold\" fill=\"%s\">%s</text>\n",
          fr->left - 10, r.body_top + 15, colour, name);

  /* keep-out zones: the space under the floor where no unit may hang */
  for (size_t z = 0; z < zones; z++) {
    double a = cs->keep_out_m[z][0], b = cs->keep_out_m[z][1];
    if (!isfinite(a) || !isfinite(b)) continue;
    if (a > b) {
      const double t = a;
      a = b;
      b = t;
    }
    char sa[40], sb[40];
    format_number(sa, sizeof sa, a);
    format_number(sb, sizeof sb, b);
    fprintf(f,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"url(#hatch)\" "
            "stroke=\"%s\" stroke-opacity=\"0.6\"><title>keep-out [%s, %s] m</title></rect>\n",
            px(fr, a), r.body_bottom, px(fr, b) - px(fr, a), r.rail_y - r.body_bottom,
            COLOUR_KEEP_OUT, sa, sb);
  }

  /* the rail, the bogies, the body */
  fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#888\" stroke-width=\"2\"/>\n",
          px(fr, 0) - 10, r.rail_y, px(fr, L) + 10, r.rail_y);
  const double a = v->bogies.wheelset_half_spacing_m;
  for (int k = 0; k < 2; k++) {
    const double p = v->bogies.positions_m[k];
    if (!isfinite(p)) continue;
    char sp[40];
    format_number(sp, sizeof sp, p);
    fprintf(f, "<g><title>bogie at %s m: secondary suspension, frame, two wheelsets</title>\n", sp);
    draw_spring(f, px(fr, p), r.body_bottom, r.frame_y, "#444");
    fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"6\" fill=\"#777\"/>\n",
            px(fr, p - a), r.frame_y, px(fr, p + a) - px(fr, p - a));
    for (int s = -1; s <= 1; s += 2)
      fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"6\" fill=\"white\" stroke=\"#444\" "
                 "stroke-width=\"1.5\"/>\n",
              px(fr, p + s * a), r.wheel_y);
    fputs("</g>\n", f);
  }
  char sl[40], sm[40];
  format_number(sl, sizeof sl, L);
  format_number(sm, sizeof sm, v->body.mass_kg / 1000.0);
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#d9d9d9\" "
          "stroke=\"#444\"/>\n<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" fill=\"#333\">"
          "car body, L = %s m, %s t</text>\n",
          px(fr, 0), r.body_top, px(fr, L) - px(fr, 0), r.body_bottom - r.body_top,
          px(fr, 0.5 * L), r.body_top + 15, sl, sm);

  /* where moved units were (after panel only) */
  if (ref)
    for (size_t i = 0; i < v->equipment_count; i++) {
      const eqtune_equipment *e = &v->equipment[i], *o = find_unit(ref, e->name);
      if (!o || !isfinite(o->position_m) || !isfinite(e->position_m) || o->position_m == e->position_m)
        continue;
      double lo, hi;
      footprint(o, &lo, &hi);
      double x0 = px(fr, lo), w = px(fr, hi) - x0;
      if (w < 8) x0 = px(fr, o->position_m) - 4, w = 8;
      char pos[40];
      format_number(pos, sizeof pos, o->position_m);
      fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
                 "stroke=\"%s\" stroke-dasharray=\"3 2\"><title>", x0, r.unit_top, w,
              r.unit_bottom - r.unit_top, COLOUR_BEFORE);
      xml_text(f, e->name);
      fprintf(f, " before: at %s m</title></rect>\n", pos);
      const double xa = px(fr, o->position_m), xb = px(fr, e->position_m);
      const double dir = xb > xa ? 1.0 : -1.0, ym = 0.5 * (r.unit_top + r.unit_bottom);
      fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#555\" "
                 "stroke-dasharray=\"3 2\" marker-end=\"url(#arrow)\"/>\n",
              xa, ym, xb - dir * 6, ym);
    }

  /* the units hanging under the body */
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i];
    if (!isfinite(e->position_m)) continue;
    double lo, hi;
    footprint(e, &lo, &hi);
    double x0 = px(fr, lo), w = px(fr, hi) - x0;
    if (w < 8) x0 = px(fr, e->position_m) - 4, w = 8; /* a point unit: a small box */
    const double xc = px(fr, e->position_m);
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      draw_spring(f, xc, r.body_bottom, r.unit_top, colour);
    } else {
      fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"4\" height=\"%.2f\" fill=\"%s\"/>\n", xc - 2,
              r.body_bottom, r.unit_top - r.body_bottom, colour);
    }
    char m[40], pos[40], len[40];
    format_number(m, sizeof m, e->mass_kg);
    format_number(pos, sizeof pos, e->position_m);
    format_number(len, sizeof len, e->length_m);
    fprintf(f,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" "
            "fill-opacity=\"0.45\" stroke=\"%s\"><title>",
            x0, r.unit_top, w, r.unit_bottom - r.unit_top, colour, colour);
    xml_text(f, e->name);
    fprintf(f, ": %s kg at %s m, %s m long, ", m, pos, len);
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      /* the unit may state k and c instead: its f and zeta follow from them */
      const eqtune_mount_values mv = eqtune_equipment_mount_values(e);
      fprintf(f, "elastic, %.4g Hz, damping ratio %.3g</title></rect>\n", mv.frequency_Hz,
              mv.damping_ratio);
    }
    else
      fputs("rigid</title></rect>\n", f);
  }

  /* the labels, with a leader line from each unit or bogie */
  for (size_t i = 0; i < nb; i++) {
    const label_block *b = &blocks[i];
    const double y = r.labels_y + level_height() * b->level;
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#aaa\" "
               "stroke-width=\"0.8\"/>\n", b->x, b->item_bottom + 1, b->x, y - 10);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"11\">", b->x, y);
    for (int l = 0; l < b->lines; l++) {
      fprintf(f, "<tspan x=\"%.2f\"%s%s%s>", b->x, l ? " dy=\"12\"" : "",
              l == 0 ? " font-weight=\"bold\"" : "", b->bold[l] ? " font-weight=\"bold\" fill=\"#b35900\"" : "");
      xml_text(f, b->text[l]);
      fputs("</tspan>", f);
    }
    fputs("</text>\n", f);
  }
  fputs("</g>\n", f);
  return r.labels_y - r.body_top + level_height() * levels;
}

static int write_layout_svg(FILE *f, const report_names *nm, const char *title,
                            const report_input *in) {
  const eqtune_vehicle *before = in->before, *after = in->after;
  const double L = before->body.length_m;
  const eqtune_constraint_spec *cs = in->constraints;
  const size_t zones = cs && cs->keep_out_m ? cs->keep_out_count : 0;

  /* the x range: the body, and whatever of the footprints and zones sticks out of it */
  double xlo = 0.0, xhi = L;
  const eqtune_vehicle *both[2] = {before, after};
  for (int k = 0; k < 2; k++)
    for (size_t i = 0; i < both[k]->equipment_count; i++) {
      double lo, hi;
      footprint(&both[k]->equipment[i], &lo, &hi);
      if (isfinite(lo) && lo < xlo) xlo = lo;
      if (isfinite(hi) && hi > xhi) xhi = hi;
    }
  for (size_t z = 0; z < zones; z++)
    for (int e = 0; e < 2; e++) {
      const double x = cs->keep_out_m[z][e];
      if (isfinite(x) && x < xlo) xlo = x;
      if (isfinite(x) && x > xhi) xhi = x;
    }
  nice_range(&xlo, &xhi, 10, 0);
  const double pad = 0.03 * (xhi - xlo);
  frame fr = {.left = 80, .width = 790, .xlo = xlo - pad, .xhi = xhi + pad, .ylo = 0, .yhi = 1};

  const size_t nmax = (before->equipment_count > after->equipment_count ? before->equipment_count
                                                                         : after->equipment_count) + 2;
  label_block *blocks = malloc(nmax * sizeof *blocks);
  if (!blocks) return -1;
  /* the height: lay the panels out once without drawing */
  FILE *null = fopen("/dev/null", "w");
  double h_before = 0, h_after = 0;
  if (null) {
    h_before = draw_panel(null, &fr, in, before, NULL, 0, "before", COLOUR_BEFORE, blocks);
    h_after = draw_panel(null, &fr, in, after, before, 0, "after", COLOUR_AFTER, blocks);
    fclose(null);
  } else {
    h_before = h_after = 60 + LABEL_MAX_LEVELS * level_height();
  }
  const double top_before = 78, top_after = top_before + h_before + 16;
  const double axis_y = top_after + h_after + 8;
  const int height = (int)ceil(axis_y + 44);

  char heading[1400];
  snprintf(heading, sizeof heading, "Equipment under the body, before and after: %s", nm->vehicle);
  svg_open(f, 900, height, heading, title);
  fprintf(f,
          "<defs><pattern id=\"hatch\" patternUnits=\"userSpaceOnUse\" width=\"8\" height=\"8\" "
          "patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" stroke=\"%s\" "
          "stroke-width=\"2\" stroke-opacity=\"0.45\"/></pattern>"
          "<marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" "
          "markerHeight=\"7\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#555\"/></marker>"
          "</defs>\n",
          COLOUR_KEEP_OUT);

  /* legend */
  fprintf(f,
          "<g font-size=\"11\"><rect x=\"80\" y=\"50\" width=\"14\" height=\"10\" fill=\"%s\" "
          "fill-opacity=\"0.45\" stroke=\"%s\"/><text x=\"100\" y=\"59\">unit before</text>\n"
          "<rect x=\"180\" y=\"50\" width=\"14\" height=\"10\" fill=\"%s\" fill-opacity=\"0.45\" "
          "stroke=\"%s\"/><text x=\"200\" y=\"59\">unit after</text>\n"
          "<rect x=\"275\" y=\"50\" width=\"14\" height=\"10\" fill=\"none\" stroke=\"%s\" "
          "stroke-dasharray=\"3 2\"/><text x=\"295\" y=\"59\">moved from</text>\n"
          "<text x=\"380\" y=\"59\">under each unit: name, mass, suspension frequency "
          "(bold: changed)</text>\n",
          COLOUR_BEFORE, COLOUR_BEFORE, COLOUR_AFTER, COLOUR_AFTER, COLOUR_BEFORE);
  if (zones)
    fprintf(f,
            "<rect x=\"745\" y=\"50\" width=\"14\" height=\"10\" fill=\"url(#hatch)\" "
            "stroke=\"%s\"/><text x=\"765\" y=\"59\">keep-out zone</text>\n",
            COLOUR_KEEP_OUT);
  fputs("</g>\n", f);

  draw_panel(f, &fr, in, before, NULL, top_before, "before", COLOUR_BEFORE, blocks);
  draw_panel(f, &fr, in, after, before, top_after, "after", COLOUR_AFTER, blocks);
  free(blocks);

  /* the x axis in metres */
  const double step = nice_step(xhi - xlo, 10);
  long k0, k1;
  ticks(fr.xlo, fr.xhi, step, &k0, &k1);
  fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"black\"/>\n",
          fr.left, axis_y, fr.left + fr.width, axis_y);
  fputs("<g text-anchor=\"middle\">\n", f);
  for (long k = k0; k <= k1; k++) {
    char label[64];
    const double x = px(&fr, (double)k * step);
    tick_label(label, sizeof label, (double)k * step, step);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"black\"/>"
               "<text x=\"%.2f\" y=\"%.2f\">%s</text>\n",
            x, axis_y, x, axis_y + 5, x, axis_y + 18, label);
  }
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">position along the body x (m)</text>\n</g>\n",
          fr.left + 0.5 * fr.width, axis_y + 36);
  fputs("</svg>\n", f);
  return 0;
}

/* ---- pareto.svg ------------------------------------------------------------------------ */

typedef struct {
  double p1, p2;
  size_t number; /* 1-based, the order given: the row of the front in index.html */
} pareto_point;

static int by_peak1(const void *a, const void *b) {
  const pareto_point *x = a, *y = b;
  if (x->p1 != y->p1) return x->p1 > y->p1 ? 1 : -1;
  return (x->p2 > y->p2) - (x->p2 < y->p2);
}

static int write_pareto_svg(FILE *f, const report_names *nm, const char *title,
                            const report_input *in) {
  pareto_point *pt = malloc((in->pareto_count ? in->pareto_count : 1) * sizeof *pt);
  double *sx = malloc((2 * in->pareto_count + 1) * sizeof *sx);
  double *sy = malloc((2 * in->pareto_count + 1) * sizeof *sy);
  obstacles o = {0};
  int rc = -1;
  if (!pt || !sx || !sy) goto done;
  size_t n = 0;
  for (size_t i = 0; i < in->pareto_count; i++)
    if (isfinite(in->pareto_peak1[i]) && isfinite(in->pareto_peak2[i]))
      pt[n++] = (pareto_point){in->pareto_peak1[i], in->pareto_peak2[i], i + 1};
  qsort(pt, n, sizeof *pt, by_peak1);
  const double *ref = in->reference_point;
  const int has_ref = ref && isfinite(ref[0]) && isfinite(ref[1]);

  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (size_t i = 0; i < n; i++) {
    xlo = fmin(xlo, pt[i].p1), xhi = fmax(xhi, pt[i].p1);
    ylo = fmin(ylo, pt[i].p2), yhi = fmax(yhi, pt[i].p2);
  }
  if (has_ref) {
    xlo = fmin(xlo, ref[0]), xhi = fmax(xhi, ref[0]);
    ylo = fmin(ylo, ref[1]), yhi = fmax(yhi, ref[1]);
  }
  if (!(xhi >= xlo)) xlo = 0, xhi = 1; /* nothing finite to show */
  if (!(yhi >= ylo)) ylo = 0, yhi = 1;
  const double dx = 0.08 * (xhi - xlo), dy = 0.08 * (yhi - ylo);
  xlo -= dx, xhi += dx, ylo -= dy, yhi += dy;
  frame fr = {.left = 90, .top = 58, .width = 690, .height = 330};
  fr.xlo = xlo, fr.xhi = xhi, fr.ylo = ylo, fr.yhi = yhi;
  nice_range(&fr.xlo, &fr.xhi, 8, 1);
  nice_range(&fr.ylo, &fr.yhi, 6, 1);

  const eqtune_quantity q = in->analysis->quantity;
  const char *name1 = in->pareto_names[0] ? in->pareto_names[0] : "peak1";
  const char *name2 = in->pareto_names[1] ? in->pareto_names[1] : "peak2";
  const int peaks = strcmp(name1, "peak1") == 0 && strcmp(name2, "peak2") == 0;
  char heading[1400], xlabel[96], ylabel[96];
  if (peaks) {
    snprintf(heading, sizeof heading, "Trade-off between the two peaks of the %s envelope: %s",
             quantity_label(q), nm->vehicle);
    snprintf(xlabel, sizeof xlabel, "peak1 height (%s)", quantity_unit(q));
    snprintf(ylabel, sizeof ylabel, "peak2 height (%s)", quantity_unit(q));
  } else {
    /* names from the objective table ([a-z0-9_]): nothing to escape */
    snprintf(heading, sizeof heading, "Trade-off between %s and %s: %s", name1, name2, nm->vehicle);
    snprintf(xlabel, sizeof xlabel, "%s", name1);
    snprintf(ylabel, sizeof ylabel, "%s", name2);
  }
  svg_open(f, 800, 450, heading, title);
  draw_axes(f, &fr, xlabel, ylabel);

  /* the dominated cloud first, behind the front: every feasible design the search evaluated
   * (within the axes; those beyond them are counted in the note) */
  size_t cloud_shown = 0, cloud_beyond = 0;
  if (in->cloud_count > 0 && in->cloud_f) {
    fputs("<g fill=\"#b8b8b8\" fill-opacity=\"0.6\">"
          "<title>designs evaluated by the search, feasible</title>\n", f);
    for (size_t i = 0; i < in->cloud_count; i++) {
      const double a = in->cloud_f[2 * i], b = in->cloud_f[2 * i + 1];
      if (!(a >= fr.xlo && a <= fr.xhi && b >= fr.ylo && b <= fr.yhi)) {
        cloud_beyond++;
        continue;
      }
      fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\"/>%s", px(&fr, a), py(&fr, b),
              ++cloud_shown % 8 == 0 ? "\n" : "");
    }
    fputs("</g>\n", f);
  }

  /* the attainment boundary of the front: right along peak1, then down to the next point */
  size_t ns = 0;
  if (n > 0) sx[ns] = px(&fr, pt[0].p1), sy[ns++] = py(&fr, pt[0].p2);
  for (size_t i = 1; i < n; i++) {
    sx[ns] = px(&fr, pt[i].p1), sy[ns++] = py(&fr, pt[i - 1].p2);
    sx[ns] = px(&fr, pt[i].p1), sy[ns++] = py(&fr, pt[i].p2);
  }
  o.nline = 1, o.lx[0] = sx, o.ly[0] = sy, o.ln[0] = ns;
  if (n > 1) {
    fprintf(f, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" d=\"M%.2f,%.2f", COLOUR_BEFORE,
            sx[0], sy[0]);
    for (size_t i = 1; i < n; i++)
      fprintf(f, "%sH%.2fV%.2f", i % 8 == 0 ? "\n" : " ", px(&fr, pt[i].p1), py(&fr, pt[i].p2));
    fputs("\"/>\n", f);
  }
  for (size_t i = 0; i < n; i++) {
    const double x = px(&fr, pt[i].p1), y = py(&fr, pt[i].p2);
    if (obstacles_add(&o, (box){x - 5, y - 5, x + 5, y + 5})) goto done;
  }
  double rx = 0, ry = 0;
  if (has_ref) {
    rx = px(&fr, ref[0]), ry = py(&fr, ref[1]);
    if (obstacles_add(&o, (box){rx - 6, ry - 6, rx + 6, ry + 6})) goto done;
  }
  if (obstacles_add(&o, (box){fr.left + fr.width - 200, fr.top + 4, fr.left + fr.width - 4,
                              fr.top + (in->cloud_count ? 64 : 36)}))
    goto done;
  const box area = {fr.left + 2, fr.top + 2, fr.left + fr.width - 2, fr.top + fr.height - 2};
  /* a dense front gets numbers at PARETO_LABELS chosen points, evenly along it (both ends
   * included); every point keeps its tooltip and its row in index.html */
  enum { PARETO_LABELS = 12 };
  size_t next_label = 0, labelled = 0;
  for (size_t i = 0; i < n; i++) {
    const double x = px(&fr, pt[i].p1), y = py(&fr, pt[i].p2);
    char a[40], b[40], num[24];
    format_number(a, sizeof a, pt[i].p1);
    format_number(b, sizeof b, pt[i].p2);
    snprintf(num, sizeof num, "%zu", pt[i].number);
    int label = 1;
    if (n > PARETO_LABELS) {
      label = i == next_label;
      if (label) next_label = (size_t)llround((double)(++labelled) * (double)(n - 1) / (PARETO_LABELS - 1));
    }
    fprintf(f,
            "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%s\" fill=\"%s\" stroke=\"white\">"
            "<title>design %zu: %s %s, %s %s</title></circle>\n",
            x, y, label ? "4" : "3", COLOUR_BEFORE, pt[i].number, name1, a, name2, b);
    if (!label) continue;
    const label_spot s = place_label(&o, &area, x, y, strlen(num));
    if (s.leader)
      fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#777\" "
                 "stroke-width=\"0.8\"/>\n", x, y, s.lead_x, s.lead_y);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"%s\" font-size=\"11\">%s</text>\n", s.x,
            s.y, anchor_attr(s.anchor), num);
  }
  if (has_ref) {
    char a[40], b[40];
    format_number(a, sizeof a, ref[0]);
    format_number(b, sizeof b, ref[1]);
    fprintf(f,
            "<g stroke=\"%s\" stroke-width=\"2\"><title>reference point (%s, %s)</title>"
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>"
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/></g>\n",
            COLOUR_KEEP_OUT, a, b, rx - 5, ry - 5, rx + 5, ry + 5, rx - 5, ry + 5, rx + 5, ry - 5);
    const label_spot s = place_label(&o, &area, rx, ry, 27);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" fill=\"%s\" font-size=\"11\" text-anchor=\"%s\">"
               "reference of the hypervolume</text>\n",
            s.x, s.y, COLOUR_KEEP_OUT, anchor_attr(s.anchor));
  }
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" font-size=\"11\">%zu designs%s, "
             "numbered as in</text>\n<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" "
             "font-size=\"11\">the front table of index.html</text>\n",
          fr.left + fr.width - 8, fr.top + 16, n, n > PARETO_LABELS ? " (12 labelled)" : "",
          fr.left + fr.width - 8, fr.top + 30);
  if (in->cloud_count > 0) {
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" font-size=\"11\" fill=\"#777\">"
               "grey: %zu feasible designs evaluated</text>\n",
            fr.left + fr.width - 8, fr.top + 46, in->cloud_count);
    if (cloud_beyond > 0)
      fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" font-size=\"11\" fill=\"#777\">"
                 "(%zu of them beyond the axes)</text>\n",
              fr.left + fr.width - 8, fr.top + 60, cloud_beyond);
  }
  rc = 0;
done:
  fputs("</svg>\n", f);
  free(pt);
  free(sx);
  free(sy);
  free(o.boxes);
  return rc;
}

/* ---- the command's JSON document as tables (index.html) ------------------------------------ */

typedef enum { JN_NULL, JN_FALSE, JN_TRUE, JN_NUMBER, JN_STRING, JN_ARRAY, JN_OBJECT } jn_type;

typedef struct jn {
  jn_type type;
  char *text;       /* a number as written, a string decoded to UTF-8 */
  size_t count;     /* elements or members */
  struct jn *items; /* [count] */
  char **keys;      /* [count], objects only */
} jn;

static void jn_free(jn *n) {
  if (!n) return;
  for (size_t i = 0; i < n->count; i++) {
    jn_free(&n->items[i]);
    if (n->keys) free(n->keys[i]);
  }
  free(n->items);
  free(n->keys);
  free(n->text);
  memset(n, 0, sizeof *n);
}

static void jp_space(const char **p) {
  while (**p == ' ' || **p == '\t' || **p == '\n' || **p == '\r') (*p)++;
}

static void utf8_put(char *out, size_t *len, unsigned long c) {
  if (c < 0x80) {
    out[(*len)++] = (char)c;
  } else if (c < 0x800) {
    out[(*len)++] = (char)(0xC0 | (c >> 6));
    out[(*len)++] = (char)(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    out[(*len)++] = (char)(0xE0 | (c >> 12));
    out[(*len)++] = (char)(0x80 | ((c >> 6) & 0x3F));
    out[(*len)++] = (char)(0x80 | (c & 0x3F));
  } else {
    out[(*len)++] = (char)(0xF0 | (c >> 18));
    out[(*len)++] = (char)(0x80 | ((c >> 12) & 0x3F));
    out[(*len)++] = (char)(0x80 | ((c >> 6) & 0x3F));
    out[(*len)++] = (char)(0x80 | (c & 0x3F));
  }
}

static int hex4(const char *s, unsigned long *v) {
  *v = 0;
  for (int i = 0; i < 4; i++) {
    const char c = s[i];
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
                : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return -1;
    *v = *v * 16 + (unsigned long)d;
  }
  return 0;
}

/* A JSON string at *p (at the opening quote), decoded; NULL on a syntax error. */
static char *jp_string(const char **p) {
  const char *s = *p + 1;
  size_t cap = 16, len = 0;
  for (const char *q = s; *q && *q != '"'; q++) cap++;
  char *out = malloc(4 * cap);
  if (!out) return NULL;
  while (*s && *s != '"') {
    if ((unsigned char)*s < 0x20) break;
    if (*s != '\\') {
      out[len++] = *s++;
      continue;
    }
    s++;
    unsigned long c;
    switch (*s) {
    case '"': case '\\': case '/': out[len++] = *s; s++; break;
    case 'b': out[len++] = '\b'; s++; break;
    case 'f': out[len++] = '\f'; s++; break;
    case 'n': out[len++] = '\n'; s++; break;
    case 'r': out[len++] = '\r'; s++; break;
    case 't': out[len++] = '\t'; s++; break;
    case 'u':
      if (hex4(s + 1, &c)) goto bad;
      s += 5;
      if (c >= 0xD800 && c < 0xDC00 && s[0] == '\\' && s[1] == 'u') {
        unsigned long lo;
        if (hex4(s + 2, &lo) == 0 && lo >= 0xDC00 && lo < 0xE000) {
          c = 0x10000 + ((c - 0xD800) << 10) + (lo - 0xDC00);
          s += 6;
        }
      }
      utf8_put(out, &len, c);
      break;
    default: goto bad;
    }
  }
  if (*s != '"') goto bad;
  out[len] = '\0';
  *p = s + 1;
  return out;
bad:
  free(out);
  return NULL;
}

static int jp_value(const char **p, jn *out, int depth);

/* Elements of an array or members of an object (at the opening bracket). */
static int jp_container(const char **p, jn *out, int depth, int object) {
  const char close = object ? '}' : ']';
  out->type = object ? JN_OBJECT : JN_ARRAY;
  (*p)++;
  jp_space(p);
  if (**p == close) {
    (*p)++;
    return 0;
  }
  size_t cap = 0;
  for (;;) {
    if (out->count == cap) {
      cap = cap ? 2 * cap : 8;
      jn *items = realloc(out->items, cap * sizeof *items);
      if (!items) return -1;
      out->items = items;
      if (object) {
        char **keys = realloc(out->keys, cap * sizeof *keys);
        if (!keys) return -1;
        out->keys = keys;
      }
    }
    jn *item = &out->items[out->count];
    memset(item, 0, sizeof *item);
    if (object) {
      jp_space(p);
      if (**p != '"') return -1;
      char *key = jp_string(p);
      if (!key) return -1;
      out->keys[out->count] = key;
      jp_space(p);
      if (**p != ':') {
        out->count++;
        return -1;
      }
      (*p)++;
    }
    out->count++;
    if (jp_value(p, item, depth + 1)) return -1;
    jp_space(p);
    if (**p == ',') {
      (*p)++;
      continue;
    }
    if (**p == close) {
      (*p)++;
      return 0;
    }
    return -1;
  }
}

static int jp_value(const char **p, jn *out, int depth) {
  if (depth > 64) return -1;
  jp_space(p);
  const char c = **p;
  if (c == '{' || c == '[') return jp_container(p, out, depth, c == '{');
  if (c == '"') {
    out->type = JN_STRING;
    return (out->text = jp_string(p)) ? 0 : -1;
  }
  static const struct {
    const char *word;
    jn_type type;
  } words[3] = {{"null", JN_NULL}, {"true", JN_TRUE}, {"false", JN_FALSE}};
  for (int i = 0; i < 3; i++)
    if (strncmp(*p, words[i].word, strlen(words[i].word)) == 0) {
      out->type = words[i].type;
      *p += strlen(words[i].word);
      return 0;
    }
  char *end;
  const double v = strtod(*p, &end);
  (void)v;
  if (end == *p || (c != '-' && (c < '0' || c > '9'))) return -1;
  out->type = JN_NUMBER;
  out->text = malloc((size_t)(end - *p) + 1);
  if (!out->text) return -1;
  memcpy(out->text, *p, (size_t)(end - *p));
  out->text[end - *p] = '\0';
  *p = end;
  return 0;
}

/* The whole document; -1 (and nothing to free) unless it is one JSON value. */
static int jn_parse(const char *text, jn *out) {
  memset(out, 0, sizeof *out);
  const char *p = text;
  if (jp_value(&p, out, 0) == 0) {
    jp_space(&p);
    if (*p == '\0') return 0;
  }
  jn_free(out);
  return -1;
}

static int jn_scalar(const jn *n) { return n->type != JN_ARRAY && n->type != JN_OBJECT; }

/* An object whose members are all scalars, or an array of scalars: fits in one cell. */
static int jn_flat(const jn *n) {
  if (jn_scalar(n)) return 1;
  for (size_t i = 0; i < n->count; i++)
    if (!jn_scalar(&n->items[i])) return 0;
  return 1;
}

static const jn *jn_member(const jn *n, const char *key) {
  if (n->type != JN_OBJECT) return NULL;
  for (size_t i = 0; i < n->count; i++)
    if (strcmp(n->keys[i], key) == 0) return &n->items[i];
  return NULL;
}

/* ---- index.html ---------------------------------------------------------------------------- */

static void html_text(FILE *f, const char *s) { xml_text(f, s); }

/* A number for people: six significant digits (integers as they are). */
static void html_number(FILE *f, double v) {
  if (!isfinite(v)) {
    fputs("\xe2\x80\x94", f);
    return;
  }
  if (v == floor(v) && fabs(v) < 1e12) fprintf(f, "%.0f", v);
  else fprintf(f, "%.6g", v);
}

static void html_scalar(FILE *f, const jn *n) {
  switch (n->type) {
  case JN_NULL: fputs("<span class=\"null\">null</span>", f); break;
  case JN_TRUE: fputs("true", f); break;
  case JN_FALSE: fputs("false", f); break;
  case JN_NUMBER: html_number(f, strtod(n->text, NULL)); break;
  case JN_STRING: html_text(f, n->text); break;
  default: break;
  }
}

/* One cell: a scalar, or a flat object/array on one line ("a: 1, b: 2"), or deeper structure
 * as a nested definition list. */
static void html_cell(FILE *f, const jn *n) {
  if (jn_scalar(n)) {
    html_scalar(f, n);
    return;
  }
  if (n->count == 0) {
    fputs(n->type == JN_ARRAY ? "<span class=\"null\">none</span>" : "", f);
    return;
  }
  for (size_t i = 0; i < n->count; i++) {
    if (i) fputs(n->type == JN_OBJECT && !jn_flat(n) ? "<br>" : ", ", f);
    if (n->type == JN_OBJECT) {
      html_text(f, n->keys[i]);
      fputs(": ", f);
    }
    html_cell(f, &n->items[i]);
  }
}

/* The columns of an array of objects: every key in order of first appearance; a member that
 * is a flat object in every row is split into one column per sub-key. */
typedef struct {
  const char *key, *sub;
} column;

static int column_has(const column *c, size_t n, const char *key, const char *sub) {
  for (size_t i = 0; i < n; i++)
    if (strcmp(c[i].key, key) == 0 && ((!sub && !c[i].sub) || (sub && c[i].sub && strcmp(c[i].sub, sub) == 0)))
      return 1;
  return 0;
}

static int html_array_table(FILE *f, const jn *a, int numbered) {
  size_t cap = 0, n = 0;
  for (size_t r = 0; r < a->count; r++)
    for (size_t k = 0; k < a->items[r].count; k++) {
      const jn *v = &a->items[r].items[k];
      cap += v->type == JN_OBJECT && jn_flat(v) ? v->count : 1;
    }
  column *cols = malloc((cap ? cap : 1) * sizeof *cols);
  if (!cols) return -1;
  for (size_t r = 0; r < a->count; r++) {
    const jn *row = &a->items[r];
    for (size_t k = 0; k < row->count; k++) {
      const char *key = row->keys[k];
      /* split only if no row has this member as anything but a flat object */
      int split = 1;
      for (size_t s = 0; s < a->count && split; s++) {
        const jn *v = jn_member(&a->items[s], key);
        if (v && !(v->type == JN_OBJECT && jn_flat(v))) split = 0;
      }
      if (split) {
        const jn *v = &row->items[k];
        for (size_t j = 0; j < v->count; j++)
          if (!column_has(cols, n, key, v->keys[j])) cols[n++] = (column){key, v->keys[j]};
      } else if (!column_has(cols, n, key, NULL)) {
        cols[n++] = (column){key, NULL};
      }
    }
  }
  fputs("<div class=\"wide\"><table class=\"grid\">\n<thead><tr>", f);
  if (numbered) fputs("<th>#</th>", f);
  for (size_t c = 0; c < n; c++) {
    fputs("<th>", f);
    html_text(f, cols[c].key);
    if (cols[c].sub) {
      fputs("<br><span class=\"sub\">", f);
      html_text(f, cols[c].sub);
      fputs("</span>", f);
    }
    fputs("</th>", f);
  }
  fputs("</tr></thead>\n<tbody>\n", f);
  for (size_t r = 0; r < a->count; r++) {
    const jn *row = &a->items[r];
    fputs("<tr>", f);
    if (numbered) fprintf(f, "<th>%zu</th>", r + 1);
    for (size_t c = 0; c < n; c++) {
      const jn *v = jn_member(row, cols[c].key);
      if (v && cols[c].sub) v = jn_member(v, cols[c].sub);
      fputs(v && (v->type == JN_NUMBER) ? "<td class=\"num\">" : "<td>", f);
      if (v) html_cell(f, v);
      fputs("</td>", f);
    }
    fputs("</tr>\n", f);
  }
  fputs("</tbody></table></div>\n", f);
  free(cols);
  return 0;
}

static int html_json_section(FILE *f, const char *key, const jn *n, int level);

/* An object: its flat members in a two-column table, then a subsection per deeper member. */
static int html_object(FILE *f, const jn *o, int level) {
  int any = 0;
  for (size_t i = 0; i < o->count; i++) {
    if (!jn_flat(&o->items[i])) continue;
    if (!any) fputs("<table class=\"kv\">\n", f);
    any = 1;
    fputs("<tr><th>", f);
    html_text(f, o->keys[i]);
    fputs("</th><td>", f);
    html_cell(f, &o->items[i]);
    fputs("</td></tr>\n", f);
  }
  if (any) fputs("</table>\n", f);
  for (size_t i = 0; i < o->count; i++)
    if (!jn_flat(&o->items[i]) && html_json_section(f, o->keys[i], &o->items[i], level + 1)) return -1;
  return 0;
}

static int html_json_section(FILE *f, const char *key, const jn *n, int level) {
  const int h = level < 6 ? level : 6;
  fprintf(f, "<h%d id=\"result-", h);
  for (const char *k = key; *k; k++) fputc((*k >= 'a' && *k <= 'z') || (*k >= '0' && *k <= '9') ? *k : '-', f);
  fprintf(f, "\">");
  html_text(f, key);
  fprintf(f, "</h%d>\n", h);
  if (n->type == JN_OBJECT) return html_object(f, n, level);
  if (n->type == JN_ARRAY) {
    int objects = n->count > 0;
    for (size_t i = 0; i < n->count; i++) objects &= n->items[i].type == JN_OBJECT;
    if (objects) return html_array_table(f, n, 1);
    /* a list of anything else: numbered items */
    fputs("<ol>\n", f);
    for (size_t i = 0; i < n->count; i++) {
      fputs("<li>", f);
      if (n->items[i].type == JN_OBJECT) {
        if (html_object(f, &n->items[i], level + 1)) return -1;
      } else {
        html_cell(f, &n->items[i]);
      }
      fputs("</li>\n", f);
    }
    fputs("</ol>\n", f);
    return 0;
  }
  fputs("<p>", f);
  html_scalar(f, n);
  fputs("</p>\n", f);
  return 0;
}

static const char *const INDEX_CSS =
    "body{font-family:sans-serif;margin:1.5em auto;max-width:1000px;padding:0 1em;color:#222;"
    "line-height:1.35}\n"
    "h1{font-size:1.5em;margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;"
    "margin-top:1.6em}h3{margin-bottom:.3em}h4,h5,h6{margin-bottom:.2em}\n"
    ".cmd{color:#555}code{background:#f3f3f3;padding:0 .25em}\n"
    "nav a{margin-right:1em}\n"
    "table{border-collapse:collapse;margin:.4em 0 1em}th,td{border:1px solid #ccc;"
    "padding:.2em .5em;vertical-align:top;text-align:left}\n"
    "thead th{background:#eef2f7}table.kv th{background:#f6f6f6;font-weight:normal}\n"
    "td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
    "td.changed{background:#fff1dd;font-weight:bold}.sub{font-weight:normal;color:#555}\n"
    ".better{color:#0a6b1f}.worse{color:#b00020}.null{color:#888}\n"
    ".cols{display:flex;flex-wrap:wrap;gap:1.5em}.wide{overflow-x:auto}\n"
    "figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}\n"
    "figcaption{color:#555;font-size:.9em}\n"
    ".before{color:" COLOUR_BEFORE ";font-weight:bold}.after{color:" COLOUR_AFTER ";font-weight:bold}\n"
    "@media print{nav{display:none}}\n";

/* A number as table text ("—" for a missing one). */
static void num_text(char *buf, size_t size, double v) {
  if (!isfinite(v)) snprintf(buf, size, "\xe2\x80\x94");
  else if (v == floor(v) && fabs(v) < 1e12) snprintf(buf, size, "%.0f", v);
  else snprintf(buf, size, "%.6g", v);
}

/* <tr><th>label</th><td>before</td><td>after</td></tr>, the after cell marked when it differs. */
static void row2(FILE *f, const char *label, const char *before, const char *after) {
  fputs("<tr><th>", f);
  html_text(f, label);
  fputs("</th><td class=\"num\">", f);
  html_text(f, before);
  fprintf(f, "</td><td class=\"num%s\">", strcmp(before, after) ? " changed" : "");
  html_text(f, after);
  fputs("</td></tr>\n", f);
}

static void row2_num(FILE *f, const char *label, double before, double after) {
  char b[64], a[64];
  num_text(b, sizeof b, before);
  num_text(a, sizeof a, after);
  row2(f, label, b, a);
}

static void excitation_text(char *buf, size_t size, const eqtune_excitation *x) {
  if (x->coherent) snprintf(buf, size, "coherent (every wheelset in phase)");
  else snprintf(buf, size, "%.6g km/h", x->speed_kmh);
}

static void html_vehicle(FILE *f, const report_input *in) {
  const eqtune_vehicle *b = in->before, *a = in->after;
  char sb[160], sa[160];
  fputs("<table class=\"kv\">\n<thead><tr><th>vehicle</th><th>before</th><th>after</th></tr></thead>\n", f);
  row2_num(f, "body length (m)", b->body.length_m, a->body.length_m);
  row2_num(f, "body mass (kg)", b->body.mass_kg, a->body.mass_kg);
  row2_num(f, "bending stiffness EI (N\xc2\xb7m\xc2\xb2)", b->body.bending_stiffness_Nm2,
           a->body.bending_stiffness_Nm2);
  const char *db = eqtune_damping_model_name(b->body.damping_model);
  const char *da = eqtune_damping_model_name(a->body.damping_model);
  snprintf(sb, sizeof sb, "%s %.4g", db ? db : "?", b->body.damping_value);
  snprintf(sa, sizeof sa, "%s %.4g", da ? da : "?", a->body.damping_value);
  row2(f, "body damping", sb, sa);
  snprintf(sb, sizeof sb, "%.6g, %.6g", b->bogies.positions_m[0], b->bogies.positions_m[1]);
  snprintf(sa, sizeof sa, "%.6g, %.6g", a->bogies.positions_m[0], a->bogies.positions_m[1]);
  row2(f, "bogie positions (m)", sb, sa);
  row2_num(f, "bogie frame mass (kg)", b->bogies.mass_kg, a->bogies.mass_kg);
  row2_num(f, "wheelset half spacing (m)", b->bogies.wheelset_half_spacing_m,
           a->bogies.wheelset_half_spacing_m);
  row2_num(f, "primary stiffness per wheelset (N/m)", b->bogies.primary.stiffness_N_m,
           a->bogies.primary.stiffness_N_m);
  row2_num(f, "primary damping per wheelset (N\xc2\xb7s/m)", b->bogies.primary.damping_Ns_m,
           a->bogies.primary.damping_Ns_m);
  row2_num(f, "secondary stiffness per bogie (N/m)", b->bogies.secondary.stiffness_N_m,
           a->bogies.secondary.stiffness_N_m);
  row2_num(f, "secondary damping per bogie (N\xc2\xb7s/m)", b->bogies.secondary.damping_Ns_m,
           a->bogies.secondary.damping_Ns_m);
  excitation_text(sb, sizeof sb, &b->excitation);
  excitation_text(sa, sizeof sa, &a->excitation);
  row2(f, "excitation", sb, sa);
  fputs("</table>\n", f);
}

static void html_analysis(FILE *f, const report_input *in) {
  const eqtune_analysis *an = in->analysis;
  const eqtune_constraint_spec *cs = in->constraints;
  fputs("<table class=\"kv\">\n<thead><tr><th colspan=\"2\">analysis</th></tr></thead>\n", f);
  fprintf(f, "<tr><th>band (Hz)</th><td>%.6g to %.6g</td></tr>\n", an->band_Hz[0], an->band_Hz[1]);
  fprintf(f, "<tr><th>frequency step (Hz)</th><td>%.6g</td></tr>\n", an->step_Hz);
  fprintf(f, "<tr><th>response points every (m)</th><td>%.6g</td></tr>\n", an->response_step_m);
  fputs("<tr><th>quantity</th><td>", f);
  html_text(f, quantity_label(an->quantity));
  fprintf(f, " per unit track displacement (%s)</td></tr>\n", quantity_unit(an->quantity));
  fprintf(f, "<tr><th>minimum prominence</th><td>%.6g of envelope_max</td></tr>\n",
          an->min_prominence);
  if (cs && cs->keep_out_m && cs->keep_out_count) {
    fputs("<tr><th>keep-out zones (m)</th><td>", f);
    for (size_t z = 0; z < cs->keep_out_count; z++)
      fprintf(f, "%s%.6g to %.6g", z ? "; " : "", cs->keep_out_m[z][0], cs->keep_out_m[z][1]);
    fputs("</td></tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void html_equipment(FILE *f, const report_input *in) {
  const eqtune_vehicle *b = in->before, *a = in->after;
  fputs("<div class=\"wide\"><table class=\"grid\">\n<thead><tr><th rowspan=\"2\">unit</th>"
        "<th rowspan=\"2\">mass (kg)</th><th rowspan=\"2\">length (m)</th>"
        "<th colspan=\"2\">position (m)</th><th colspan=\"2\">mount</th>"
        "<th colspan=\"2\">suspension frequency (Hz)</th><th rowspan=\"2\">damping ratio</th></tr>\n"
        "<tr><th>before</th><th>after</th><th>before</th><th>after</th><th>before</th>"
        "<th>after</th></tr></thead>\n<tbody>\n", f);
  for (size_t i = 0; i < a->equipment_count; i++) {
    const eqtune_equipment *e = &a->equipment[i], *o = find_unit(b, e->name);
    if (!o) o = e;
    char s[2][64];
    fputs("<tr><th>", f);
    html_text(f, e->name);
    fputs("</th>", f);
    num_text(s[0], sizeof s[0], e->mass_kg);
    fprintf(f, "<td class=\"num%s\">%s</td>", o->mass_kg != e->mass_kg ? " changed" : "", s[0]);
    num_text(s[0], sizeof s[0], e->length_m);
    fprintf(f, "<td class=\"num\">%s</td>", s[0]);
    num_text(s[0], sizeof s[0], o->position_m);
    num_text(s[1], sizeof s[1], e->position_m);
    fprintf(f, "<td class=\"num\">%s</td><td class=\"num%s\">%s</td>", s[0],
            strcmp(s[0], s[1]) ? " changed" : "", s[1]);
    const char *mb = eqtune_mount_name(o->mount), *ma = eqtune_mount_name(e->mount);
    fprintf(f, "<td>%s</td><td%s>%s</td>", mb ? mb : "?", o->mount != e->mount ? " class=\"changed\"" : "",
            ma ? ma : "?");
    if (o->mount == EQTUNE_MOUNT_ELASTIC) num_text(s[0], sizeof s[0], eqtune_equipment_mount_values(o).frequency_Hz);
    else snprintf(s[0], sizeof s[0], "\xe2\x80\x94");
    if (e->mount == EQTUNE_MOUNT_ELASTIC) num_text(s[1], sizeof s[1], eqtune_equipment_mount_values(e).frequency_Hz);
    else snprintf(s[1], sizeof s[1], "\xe2\x80\x94");
    fprintf(f, "<td class=\"num\">%s</td><td class=\"num%s\">%s</td>", s[0],
            strcmp(s[0], s[1]) ? " changed" : "", s[1]);
    if (e->mount == EQTUNE_MOUNT_ELASTIC) num_text(s[0], sizeof s[0], eqtune_equipment_mount_values(e).damping_ratio);
    else snprintf(s[0], sizeof s[0], "\xe2\x80\x94");
    fprintf(f, "<td class=\"num\">%s</td></tr>\n", s[0]);
  }
  fputs("</tbody></table></div>\n", f);
}

/* One row of the comparison: before, after, the change, and the change in percent (heights). */
static void compare_row(FILE *f, const char *label, int has_b, double b, int has_a, double a,
                        int percent) {
  char sb[64], sa[64];
  num_text(sb, sizeof sb, has_b ? b : NAN);
  num_text(sa, sizeof sa, has_a ? a : NAN);
  fputs("<tr><th>", f);
  html_text(f, label);
  fprintf(f, "</th><td class=\"num\">%s</td><td class=\"num\">%s</td>", sb, sa);
  if (has_a && has_b && isfinite(a) && isfinite(b)) {
    const double d = a - b;
    const char *cls = !percent || d == 0 ? "" : d < 0 ? " better" : " worse";
    fprintf(f, "<td class=\"num%s\">%+.4g</td>", cls, d);
    if (percent && b != 0) fprintf(f, "<td class=\"num%s\">%+.1f %%</td>", cls, 100.0 * d / b);
    else fputs("<td></td>", f);
  } else {
    fputs("<td></td><td></td>", f);
  }
  fputs("</tr>\n", f);
}

static void html_comparison(FILE *f, const report_input *in, const curves *c) {
  const eqtune_objective_result *b = &c->before.result, *a = &c->after.result;
  const char *u = quantity_unit(in->analysis->quantity);
  char l[96];
  fputs("<table class=\"grid\">\n<thead><tr><th></th><th class=\"before\">before</th>"
        "<th class=\"after\">after</th><th>change</th><th>change (%)</th></tr></thead>\n<tbody>\n", f);
  snprintf(l, sizeof l, "envelope_max (%s)", u);
  compare_row(f, l, 1, b->envelope_max, 1, a->envelope_max, 1);
  compare_row(f, "envelope_max frequency (Hz)", 1, b->envelope_max_frequency_Hz, 1,
              a->envelope_max_frequency_Hz, 0);
  compare_row(f, "envelope_max position (m)", 1, b->envelope_max_position_m, 1,
              a->envelope_max_position_m, 0);
  for (int k = 1; k <= 2; k++) {
    const int hb = k == 1 ? b->has_peak1 : b->has_peak2, ha = k == 1 ? a->has_peak1 : a->has_peak2;
    const eqtune_peak *pb = k == 1 ? &b->peak1 : &b->peak2, *pa = k == 1 ? &a->peak1 : &a->peak2;
    snprintf(l, sizeof l, "peak%d height (%s)", k, u);
    compare_row(f, l, hb, pb->value, ha, pa->value, 1);
    snprintf(l, sizeof l, "peak%d frequency (Hz)", k);
    compare_row(f, l, hb, pb->frequency_Hz, ha, pa->frequency_Hz, 0);
    snprintf(l, sizeof l, "peak%d position (m)", k);
    compare_row(f, l, hb, pb->position_m, ha, pa->position_m, 0);
    snprintf(l, sizeof l, "peak%d prominence (%s)", k, u);
    compare_row(f, l, hb, pb->prominence, ha, pa->prominence, 0);
  }
  compare_row(f, "peaks in the band", 1, (double)b->peak_count, 1, (double)a->peak_count, 0);
  fputs("</tbody></table>\n", f);
}

static int write_index_html(FILE *f, const report_names *nm, const char *title,
                            const report_input *in, const curves *c, int with_pareto) {
  const char *cmd = nm->command[0] ? nm->command : "report";
  fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>", f);
  html_text(f, title);
  fprintf(f, "</title>\n<style>\n%s</style>\n</head>\n<body>\n<header>\n<h1>eqtune %s: ", INDEX_CSS, cmd);
  html_text(f, nm->vehicle);
  fputs("</h1>\n<p class=\"cmd\"><code>", f);
  html_text(f, title);
  fprintf(f, "</code> &middot; eqtune %s</p>\n</header>\n", eqtune_version());
  fputs("<nav><a href=\"#problem\">Problem</a><a href=\"#comparison\">Before and after</a>"
        "<a href=\"#plots\">Plots</a><a href=\"#result\">Result</a><a href=\"#files\">Files</a></nav>\n",
        f);

  fputs("<section id=\"problem\">\n<h2>Problem</h2>\n<p>Problem file: <code>", f);
  html_text(f, nm->problem[0] ? nm->problem : "?");
  fputs("</code>. <span class=\"before\">Before</span>: the vehicle as given; "
        "<span class=\"after\">after</span>: ", f);
  if (strcmp(cmd, "whatif") == 0) fputs("with the <code>--set</code> changes", f);
  else if (strcmp(cmd, "pareto") == 0) fputs("design 1 of the front", f);
  else fputs("the proposed design", f);
  fputs(". Changed values are highlighted.</p>\n<div class=\"cols\">\n", f);
  html_vehicle(f, in);
  html_analysis(f, in);
  fputs("</div>\n<h3>Equipment</h3>\n", f);
  html_equipment(f, in);
  fputs("</section>\n", f);

  fputs("<section id=\"comparison\">\n<h2>Before and after</h2>\n", f);
  if (in->after == in->before) fputs("<p>No change proposed: before and after are the same vehicle.</p>\n", f);
  html_comparison(f, in, c);
  fputs("<p>Envelope: the largest response over the response points at each frequency; peak1 and "
        "peak2 are its two most prominent peaks (peak1 the lower in frequency). A negative change "
        "of a height is an improvement.</p>\n</section>\n", f);

  char qcap[64];
  capitalised(qcap, sizeof qcap, quantity_label(in->analysis->quantity));
  fputs("<section id=\"plots\">\n<h2>Plots</h2>\n", f);
  fprintf(f, "<figure><img src=\"envelope.svg\" width=\"800\" height=\"450\" alt=\"%s envelope "
             "before and after\"><figcaption>%s envelope over the band, before and after, with peak1 "
             "and peak2 of each (<a href=\"envelope.csv\">envelope.csv</a>).</figcaption></figure>\n",
          qcap, qcap);
  fputs("<figure><img src=\"layout.svg\" alt=\"equipment layout before and after\"><figcaption>The "
        "units under the body, before and after: mass and suspension frequency under each, moved "
        "units with an arrow from where they were, keep-out zones hatched.</figcaption></figure>\n",
        f);
  if (with_pareto)
    fprintf(f, "<figure><img src=\"pareto.svg\" width=\"800\" height=\"450\" alt=\"Pareto front of %s "
               "and %s\"><figcaption>The front of %s against %s; each design is numbered as in "
               "the table <a href=\"#result-front\">front</a> below%s.</figcaption></figure>\n",
            in->pareto_names[0] ? in->pareto_names[0] : "peak1",
            in->pareto_names[1] ? in->pareto_names[1] : "peak2",
            in->pareto_names[0] ? in->pareto_names[0] : "peak1",
            in->pareto_names[1] ? in->pareto_names[1] : "peak2",
            in->cloud_count ? "; in grey every other feasible design the search evaluated (the "
                              "dominated cloud)" : "");
  fputs("</section>\n", f);

  fprintf(f, "<section id=\"result\">\n<h2>Result of eqtune %s</h2>\n", cmd);
  jn doc;
  if (jn_parse(in->json, &doc) == 0) {
    int bad = 0;
    if (doc.type == JN_OBJECT) bad = html_object(f, &doc, 3);
    else bad = html_json_section(f, "result", &doc, 3);
    jn_free(&doc);
    if (bad) return -1;
  } else {
    fputs("<pre>", f);
    html_text(f, in->json);
    fputs("</pre>\n", f);
  }
  fputs("</section>\n", f);

  fputs("<section id=\"files\">\n<h2>Files</h2>\n<ul>\n"
        "<li><a href=\"result.json\">result.json</a>: the command's JSON document</li>\n"
        "<li><a href=\"envelope.csv\">envelope.csv</a>: the envelopes before and after</li>\n"
        "<li><a href=\"envelope.svg\">envelope.svg</a>, <a href=\"layout.svg\">layout.svg</a>", f);
  if (with_pareto) fputs(", <a href=\"pareto.svg\">pareto.svg</a>", f);
  fputs(": the plots</li>\n</ul>\n</section>\n</body>\n</html>\n", f);
  return 0;
}

/* ---- files ----------------------------------------------------------------------------- */

/* pareto.svg last: it is the one left out without a front */
enum { DOC_JSON, DOC_CSV, DOC_ENVELOPE, DOC_LAYOUT, DOC_INDEX, DOC_PARETO, DOC_COUNT };
static const char *const doc_names[DOC_COUNT] = {"result.json", "envelope.csv", "envelope.svg",
                                                 "layout.svg", "index.html", "pareto.svg"};

static char *join(const char *dir, const char *name) {
  const size_t n = strlen(dir) + 1 + strlen(name) + 1;
  char *p = malloc(n);
  if (p) snprintf(p, n, "%s/%s", dir, name);
  return p;
}

/* DIR itself: an existing directory is used as it is; a missing one is created (its parent must
 * exist). */
static int prepare_dir(const char *dir, char *msg, size_t msg_size) {
  struct stat st;
  if (stat(dir, &st) != 0) {
    if (errno != ENOENT) {
      set_msg(msg, msg_size, "%s: cannot create: %s", dir, strerror(errno));
      return -1;
    }
    if (mkdir(dir, 0777) == 0) return 0;
    if (errno != EEXIST || stat(dir, &st) != 0) { /* EEXIST: someone made it meanwhile */
      set_msg(msg, msg_size, "%s: cannot create: %s", dir, strerror(errno));
      return -1;
    }
  }
  if (!S_ISDIR(st.st_mode)) {
    set_msg(msg, msg_size, "%s: cannot create: it exists and is not a directory", dir);
    return -1;
  }
  return 0;
}

int report_write(const char *dir, const report_input *in, char *msg, size_t msg_size) {
  if (!dir || !dir[0]) {
    set_msg(msg, msg_size, "report: found an empty directory name, expected a path");
    return -1;
  }
  if (!in || !in->before || !in->after || !in->analysis || !in->json ||
      (in->pareto_count > 0 && (!in->pareto_peak1 || !in->pareto_peak2))) {
    set_msg(msg, msg_size, "%s: cannot create: the report input is incomplete", dir);
    return -1;
  }
  const char *title = in->title && in->title[0] ? in->title : "eqtune report";
  report_names nm;
  names_of(title, &nm);
  const int want_pareto = in->pareto_count > 0;
  const int ndocs = want_pareto ? DOC_COUNT : DOC_PARETO;
  char *buf[DOC_COUNT] = {0};
  size_t len[DOC_COUNT] = {0};
  char *path[DOC_COUNT] = {0};
  output_dest dest[DOC_COUNT];
  int opened[DOC_COUNT] = {0};
  int rc = -1;
  curves c = {0};

  if (compute_curves(in, &c, msg, msg_size) != 0) goto done;

  /* every document in memory */
  for (int d = 0; d < ndocs; d++) {
    FILE *f = open_memstream(&buf[d], &len[d]);
    if (!f) {
      set_msg(msg, msg_size, "%s: cannot build %s: %s", dir, doc_names[d], strerror(errno));
      goto done;
    }
    int bad = 0;
    switch (d) {
    case DOC_JSON: fputs(in->json, f); break;
    case DOC_CSV: write_csv(f, &c); break;
    case DOC_ENVELOPE: bad = write_envelope_svg(f, &nm, title, in, &c); break;
    case DOC_LAYOUT: bad = write_layout_svg(f, &nm, title, in); break;
    case DOC_INDEX: bad = write_index_html(f, &nm, title, in, &c, want_pareto); break;
    case DOC_PARETO: bad = write_pareto_svg(f, &nm, title, in); break;
    }
    if (ferror(f)) bad = -1;
    if (fclose(f) != 0) bad = -1;
    if (bad) {
      set_msg(msg, msg_size, "%s: cannot build %s: out of memory", dir, doc_names[d]);
      goto done;
    }
  }

  if (prepare_dir(dir, msg, msg_size) != 0) goto done;
  for (int d = 0; d < ndocs; d++) {
    if (!(path[d] = join(dir, doc_names[d]))) {
      set_msg(msg, msg_size, "%s: out of memory", dir);
      goto done;
    }
    if (output_dest_open(&dest[d], path[d], msg, msg_size) != 0) goto done;
    opened[d] = 1;
    if (len[d] && fwrite(buf[d], 1, len[d], dest[d].f) != len[d]) {
      /* the error stays in the stream: output_dest_finish reports it */
    }
    if (output_dest_finish(&dest[d], msg, msg_size) != 0) goto done;
  }
  for (int d = 0; d < ndocs; d++) {
    opened[d] = 0; /* commit ends this one either way; the later ones are abandoned at done */
    if (output_dest_commit(&dest[d], msg, msg_size) != 0) goto done;
  }
  /* No front this time: a pareto.svg of an earlier run would not belong to this report. */
  if (!want_pareto) {
    char *old = join(dir, doc_names[DOC_PARETO]);
    if (old) unlink(old);
    free(old);
  }
  rc = 0;

done:
  for (int d = 0; d < DOC_COUNT; d++) {
    if (opened[d]) output_dest_abandon(&dest[d]);
    free(path[d]);
    free(buf[d]);
  }
  curves_free(&c);
  return rc;
}

/* ---- plots and files for other commands (report.h) ------------------------------------------ */

int report_plot_svg(FILE *f, const report_plot *p) {
  static const char *const colours[4] = {COLOUR_BEFORE, COLOUR_AFTER, "#2ca02c", "#9467bd"};
  const size_t ns = p->series < 4 ? p->series : 4;
  frame fr = {.left = 90, .top = 58, .width = 690, .height = 330};
  int have = 0;
  for (size_t i = 0; i < p->n; i++) {
    if (!isfinite(p->x[i])) continue;
    if (!have || p->x[i] < fr.xlo) fr.xlo = p->x[i];
    if (!have || p->x[i] > fr.xhi) fr.xhi = p->x[i];
    have = 1;
  }
  int yhave = 0;
  for (size_t s = 0; s < ns; s++)
    for (size_t i = 0; i < p->n; i++) {
      const double y = p->y[s * p->n + i];
      if (!isfinite(y)) continue;
      if (!yhave || y < fr.ylo) fr.ylo = y;
      if (!yhave || y > fr.yhi) fr.yhi = y;
      yhave = 1;
    }
  if (!have || !(fr.xhi > fr.xlo)) { fr.xlo = have ? fr.xlo - 1 : 0; fr.xhi = fr.xlo + 2; }
  if (!yhave || !(fr.yhi > fr.ylo)) { fr.ylo = yhave ? fr.ylo - 1 : 0; fr.yhi = fr.ylo + 2; }
  const double span = fr.yhi - fr.ylo;
  fr.yhi += 0.08 * span; /* room for the legend */
  if (fr.ylo > 0 && fr.ylo < 0.5 * span) fr.ylo = 0.0;
  nice_range(&fr.xlo, &fr.xhi, 10, 0);
  nice_range(&fr.ylo, &fr.yhi, 6, 1);
  double *px_ = malloc((p->n ? p->n : 1) * ns * sizeof *px_), *py_ = malloc((p->n ? p->n : 1) * ns * sizeof *py_);
  obstacles o = {0};
  if (!px_ || !py_) {
    free(px_);
    free(py_);
    return -1;
  }
  svg_open(f, 800, 450, p->heading, p->subtitle);
  draw_axes(f, &fr, p->xlabel, p->ylabel);
  for (size_t s = 0; s < ns; s++) {
    size_t k = 0;
    double *xs = px_ + s * p->n, *ys = py_ + s * p->n;
    for (size_t i = 0; i < p->n; i++) {
      const double y = p->y[s * p->n + i];
      if (!isfinite(y) || !isfinite(p->x[i])) continue;
      xs[k] = px(&fr, p->x[i]);
      ys[k] = py(&fr, y);
      k++;
    }
    draw_polyline(f, k, xs, ys, colours[s], NULL);
    if (o.nline < 4) {
      o.lx[o.nline] = xs;
      o.ly[o.nline] = ys;
      o.ln[o.nline] = k;
      o.nline++;
    }
  }
  if (ns > 0) draw_legend(f, &fr, &o, ns, p->names, colours);
  fputs("</svg>\n", f);
  free(o.boxes);
  free(px_);
  free(py_);
  return ferror(f) ? -1 : 0;
}

int report_write_files(const char *dir, size_t count, const char *const *names,
                       char *const *bufs, const size_t *lens, char *msg, size_t msg_size) {
  char **path = calloc(count ? count : 1, sizeof *path);
  output_dest *dest = calloc(count ? count : 1, sizeof *dest);
  int *opened = calloc(count ? count : 1, sizeof *opened);
  int rc = -1;
  if (!path || !dest || !opened) {
    set_msg(msg, msg_size, "%s: out of memory", dir);
    goto done;
  }
  if (prepare_dir(dir, msg, msg_size) != 0) goto done;
  for (size_t d = 0; d < count; d++) {
    if (!(path[d] = join(dir, names[d]))) {
      set_msg(msg, msg_size, "%s: out of memory", dir);
      goto done;
    }
    if (output_dest_open(&dest[d], path[d], msg, msg_size) != 0) goto done;
    opened[d] = 1;
    if (lens[d] && fwrite(bufs[d], 1, lens[d], dest[d].f) != lens[d]) {
      /* the error stays in the stream: output_dest_finish reports it */
    }
    if (output_dest_finish(&dest[d], msg, msg_size) != 0) goto done;
  }
  for (size_t d = 0; d < count; d++) {
    opened[d] = 0;
    if (output_dest_commit(&dest[d], msg, msg_size) != 0) goto done;
  }
  rc = 0;
done:
  for (size_t d = 0; path && d < count; d++) {
    if (opened && opened[d]) output_dest_abandon(&dest[d]);
    free(path[d]);
  }
  free(path);
  free(dest);
  free(opened);
  return rc;
}
