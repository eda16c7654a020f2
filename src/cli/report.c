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
 * pixel coordinates with two decimals. Text from the user (title, unit names) is XML-escaped. */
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

static void svg_open(FILE *f, int width, int height, const char *title) {
  fprintf(f,
          "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
          "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n",
          width, height, width, height);
  fputs("<title>", f);
  xml_text(f, title);
  fputs("</title>\n", f);
  fprintf(f, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", width, height);
  fprintf(f, "<text x=\"%d\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">", width / 2);
  xml_text(f, title);
  fputs("</text>\n", f);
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

/* A legend box in the top right corner of the frame: one line sample per entry. */
static void draw_legend(FILE *f, const frame *fr, size_t n, const char *const *names,
                        const char *const *colours) {
  const double w = 110, h = 8 + 18.0 * (double)n;
  const double x = fr->left + fr->width - w - 10, y = fr->top + 10;
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"white\" "
          "fill-opacity=\"0.85\" stroke=\"#999\"/>\n",
          x, y, w, h);
  for (size_t i = 0; i < n; i++) {
    const double ly = y + 16 + 18.0 * (double)i;
    fprintf(f,
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
            "stroke-width=\"2\"/>\n",
            x + 8, ly - 4, x + 36, ly - 4, colours[i]);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">", x + 44, ly);
    xml_text(f, names[i]);
    fputs("</text>\n", f);
  }
}

static const char *quantity_unit(eqtune_quantity q) {
  switch (q) {
  case EQTUNE_QUANTITY_VELOCITY: return "1/s";
  case EQTUNE_QUANTITY_ACCELERATION: return "1/s^2";
  default: return "-"; /* displacement per unit track displacement */
  }
}

static const char *quantity_label(eqtune_quantity q) {
  const char *name = eqtune_quantity_name(q);
  return name ? name : "response";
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

static void draw_curve(FILE *f, const frame *fr, const curves *c, const double *value,
                       const char *colour) {
  fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" points=\"", colour);
  size_t written = 0;
  for (size_t i = 0; i < c->count; i++) {
    if (!isfinite(value[i])) continue;
    fprintf(f, "%s%.2f,%.2f", written == 0 ? "" : written % 8 == 0 ? "\n" : " ",
            px(fr, c->frequency_Hz[i]), py(fr, value[i]));
    written++;
  }
  fputs("\"/>\n", f);
}

/* A small circle on the peak and "peak1 7.49 Hz" beside it: above for `before`, below for
 * `after`, so that the labels of nearby peaks of the two curves do not overwrite each other. */
static void draw_peak(FILE *f, const frame *fr, const eqtune_peak *p, const char *which,
                      const char *curve_name, const char *colour, int below) {
  if (!isfinite(p->frequency_Hz) || !isfinite(p->value)) return;
  const double x = px(fr, p->frequency_Hz), y = py(fr, p->value);
  char v[40], pos[40];
  format_number(v, sizeof v, p->value);
  format_number(pos, sizeof pos, p->position_m);
  fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"white\" stroke=\"%s\" stroke-width=\"1.5\">",
          x, y, colour);
  fprintf(f, "<title>%s %s: %.4f Hz, %s at x = %s m</title></circle>\n", curve_name, which,
          p->frequency_Hz, v, pos);
  double ly = below ? y + 16 : y - 8;
  if (ly < fr->top + 12) ly = fr->top + 12;
  if (ly > fr->top + fr->height - 4) ly = fr->top + fr->height - 4;
  const int at_right = x > fr->left + fr->width - 100;
  /* a white halo keeps the label readable where a curve runs through it */
  fprintf(f,
          "<text x=\"%.2f\" y=\"%.2f\" fill=\"%s\" font-size=\"11\" stroke=\"white\" "
          "stroke-width=\"3\" paint-order=\"stroke\"%s>%s %.2f Hz</text>\n",
          at_right ? x - 6 : x + 6, ly, colour, at_right ? " text-anchor=\"end\"" : "", which,
          p->frequency_Hz);
}

static void write_envelope_svg(FILE *f, const char *title, const report_input *in,
                               const curves *c) {
  const eqtune_quantity q = in->analysis->quantity;
  frame fr = {.left = 90, .top = 45, .width = 690, .height = 340};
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
  fr.yhi = 1.05 * top;
  nice_range(&fr.xlo, &fr.xhi, 10, 0);
  nice_range(&fr.ylo, &fr.yhi, 6, 1);

  svg_open(f, 800, 450, title);
  char ylabel[96];
  snprintf(ylabel, sizeof ylabel, "%s envelope (%s)", quantity_label(q), quantity_unit(q));
  draw_axes(f, &fr, "frequency (Hz)", ylabel);
  draw_curve(f, &fr, c, c->before.value, COLOUR_BEFORE);
  draw_curve(f, &fr, c, c->after.value, COLOUR_AFTER);
  for (int k = 0; k < 2; k++) {
    const eqtune_objective_result *r = &both[k]->result;
    const char *name = k == 0 ? "before" : "after";
    const char *colour = k == 0 ? COLOUR_BEFORE : COLOUR_AFTER;
    if (r->has_peak1) draw_peak(f, &fr, &r->peak1, "peak1", name, colour, k);
    if (r->has_peak2) draw_peak(f, &fr, &r->peak2, "peak2", name, colour, k);
  }
  const char *names[2] = {"before", "after"}, *colours[2] = {COLOUR_BEFORE, COLOUR_AFTER};
  draw_legend(f, &fr, 2, names, colours);
  fputs("</svg>\n", f);
}

/* ---- layout.svg ------------------------------------------------------------------------ */

#define LABEL_LEVELS 3
#define LABEL_LINE_PX 13.0
#define CHAR_PX 6.6 /* a rough width of one character at font-size 11 */

/* The footprint of a unit: [lo, hi] (lo == hi for a point unit). */
static void footprint(const eqtune_equipment *e, double *lo, double *hi) {
  const double half = e->length_m > 0 ? 0.5 * e->length_m : 0.0;
  *lo = e->position_m - half;
  *hi = e->position_m + half;
}

typedef struct {
  double position_m;
  size_t index;
} unit_place;

static int by_position(const void *a, const void *b) {
  const unit_place *x = a, *y = b;
  return (x->position_m > y->position_m) - (x->position_m < y->position_m);
}

/* Name labels above the footprints, on up to LABEL_LEVELS lines: each label takes the lowest
 * line where it does not run into the label before it. Writes level[i] per unit; returns the
 * number of lines used. */
static int label_levels(const frame *fr, const eqtune_vehicle *v, unit_place *order, int *level) {
  const size_t n = v->equipment_count;
  for (size_t i = 0; i < n; i++) order[i] = (unit_place){v->equipment[i].position_m, i};
  qsort(order, n, sizeof *order, by_position);
  double right[LABEL_LEVELS];
  for (int l = 0; l < LABEL_LEVELS; l++) right[l] = -INFINITY;
  int used = n > 0 ? 1 : 0;
  for (size_t k = 0; k < n; k++) {
    const eqtune_equipment *e = &v->equipment[order[k].index];
    const double w = CHAR_PX * (double)strlen(e->name);
    const double x = px(fr, e->position_m);
    int best = 0;
    for (int l = 0; l < LABEL_LEVELS; l++) {
      if (right[l] + 4 <= x - 0.5 * w) { best = l; break; }
      if (right[l] < right[best]) best = l; /* none is free: the one that ends first */
    }
    level[order[k].index] = best;
    right[best] = x + 0.5 * w;
    if (best + 1 > used) used = best + 1;
  }
  return used;
}

static const eqtune_equipment *find_unit(const eqtune_vehicle *v, const char *name) {
  for (size_t i = 0; i < v->equipment_count; i++)
    if (strcmp(v->equipment[i].name, name) == 0) return &v->equipment[i];
  return NULL;
}

/* One row of footprints: rectangles of length_m centred at position_m (a thin bar for a point
 * unit) with the names above, on the lines label_levels chose. `top` is the row's upper edge;
 * the rectangles sit at top + lines*LABEL_LINE_PX. */
static void draw_units(FILE *f, const frame *fr, const eqtune_vehicle *v, const int *level,
                       int lines, double top, const char *row, const char *colour) {
  const double rect_top = top + lines * LABEL_LINE_PX + 4, rect_h = 18;
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\">%s</text>\n", fr->left - 12,
          rect_top + 13, row);
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i];
    if (!isfinite(e->position_m)) continue;
    double lo, hi;
    footprint(e, &lo, &hi);
    double x0 = px(fr, lo), w = px(fr, hi) - x0;
    if (w < 2) { /* a point unit: a thin marker */
      x0 = px(fr, e->position_m) - 1;
      w = 2;
    }
    char m[40], pos[40], len[40];
    format_number(m, sizeof m, e->mass_kg);
    format_number(pos, sizeof pos, e->position_m);
    format_number(len, sizeof len, e->length_m);
    fprintf(f,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" "
            "fill-opacity=\"0.35\" stroke=\"%s\">",
            x0, rect_top, w, rect_h, colour, colour);
    fputs("<title>", f);
    xml_text(f, e->name);
    fprintf(f, ": %s kg at %s m, %s m long, %s</title></rect>\n", m, pos, len,
            eqtune_mount_name(e->mount) ? eqtune_mount_name(e->mount) : "?");
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"11\">",
            px(fr, e->position_m), rect_top - 4 - LABEL_LINE_PX * level[i]);
    xml_text(f, e->name);
    fputs("</text>\n", f);
  }
}

static int write_layout_svg(FILE *f, const char *title, const report_input *in) {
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
  const double pad = 0.02 * (xhi - xlo);
  frame fr = {.left = 70, .width = 810, .xlo = xlo - pad, .xhi = xhi + pad, .ylo = 0, .yhi = 1};

  const size_t nb = before->equipment_count, na = after->equipment_count;
  const size_t n_max = nb > na ? nb : na;
  unit_place *order = malloc((n_max ? n_max : 1) * sizeof *order);
  int *level_b = malloc((nb ? nb : 1) * sizeof *level_b);
  int *level_a = malloc((na ? na : 1) * sizeof *level_a);
  if (!order || !level_b || !level_a) {
    free(order);
    free(level_b);
    free(level_a);
    return -1;
  }
  const int lines_b = label_levels(&fr, before, order, level_b);
  const int lines_a = label_levels(&fr, after, order, level_a);
  const int lines = lines_b > lines_a ? lines_b : lines_a;
  free(order);

  /* rows from the top: title, legend, before, after, body, bogies, axis */
  const double row_h = lines * LABEL_LINE_PX + 4 + 18 + 10;
  const double row_before = 62, row_after = row_before + row_h;
  const double body_top = row_after + row_h + 6, body_h = 26;
  const double frame_y = body_top + body_h + 16, wheel_y = frame_y + 14;
  const double axis_y = wheel_y + 28;
  const int height = (int)ceil(axis_y + 48);

  svg_open(f, 900, height, title);
  fprintf(f,
          "<defs><pattern id=\"hatch\" patternUnits=\"userSpaceOnUse\" width=\"8\" height=\"8\" "
          "patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" stroke=\"%s\" "
          "stroke-width=\"2\" stroke-opacity=\"0.6\"/></pattern></defs>\n",
          COLOUR_KEEP_OUT);

  /* legend */
  fprintf(f,
          "<g font-size=\"11\"><rect x=\"70\" y=\"36\" width=\"14\" height=\"10\" fill=\"%s\" "
          "fill-opacity=\"0.35\" stroke=\"%s\"/><text x=\"90\" y=\"45\">before</text>\n"
          "<rect x=\"150\" y=\"36\" width=\"14\" height=\"10\" fill=\"%s\" fill-opacity=\"0.35\" "
          "stroke=\"%s\"/><text x=\"170\" y=\"45\">after</text>\n"
          "<line x1=\"220\" y1=\"41\" x2=\"240\" y2=\"41\" stroke=\"#555\" "
          "stroke-dasharray=\"3 2\"/><text x=\"246\" y=\"45\">moved</text>\n",
          COLOUR_BEFORE, COLOUR_BEFORE, COLOUR_AFTER, COLOUR_AFTER);
  if (zones)
    fprintf(f,
            "<rect x=\"300\" y=\"36\" width=\"14\" height=\"10\" fill=\"url(#hatch)\" "
            "stroke=\"%s\"/><text x=\"320\" y=\"45\">keep-out zone</text>\n",
            COLOUR_KEEP_OUT);
  fputs("</g>\n", f);

  /* keep-out zones, across both rows and the body */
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
    const double x0 = px(&fr, a), w = px(&fr, b) - x0, h = body_top + body_h - row_before;
    fprintf(f,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" "
            "fill-opacity=\"0.08\"/>\n",
            x0, row_before, w, h, COLOUR_KEEP_OUT);
    fprintf(f,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"url(#hatch)\" "
            "stroke=\"%s\"><title>keep-out [%s, %s] m</title></rect>\n",
            x0, row_before, w, h, COLOUR_KEEP_OUT, sa, sb);
  }

  /* the body, the bogies (secondary suspension, frame) and the wheelsets */
  char sl[40];
  format_number(sl, sizeof sl, L);
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#d9d9d9\" "
          "stroke=\"#444\"/>\n<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\">body, L = %s m</text>\n",
          px(&fr, 0), body_top, px(&fr, L) - px(&fr, 0), body_h, px(&fr, 0.5 * L), body_top + 17, sl);
  const double a = before->bogies.wheelset_half_spacing_m;
  for (int k = 0; k < 2; k++) {
    const double p = before->bogies.positions_m[k];
    if (!isfinite(p)) continue;
    char sp[40];
    format_number(sp, sizeof sp, p);
    fprintf(f, "<g><title>bogie at %s m</title>\n", sp);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444\"/>\n", px(&fr, p),
            body_top + body_h, px(&fr, p), frame_y);
    fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"6\" fill=\"#777\"/>\n",
            px(&fr, p - a), frame_y, px(&fr, p + a) - px(&fr, p - a));
    for (int s = -1; s <= 1; s += 2)
      fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"6\" fill=\"white\" stroke=\"#444\" "
                 "stroke-width=\"1.5\"/>\n",
              px(&fr, p + s * a), wheel_y);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"10\">%s m</text>\n",
            px(&fr, p), wheel_y + 20, sp);
    fputs("</g>\n", f);
  }

  /* the units, before and after; a dashed line joins the two places of a moved unit */
  draw_units(f, &fr, before, level_b, lines, row_before, "before", COLOUR_BEFORE);
  draw_units(f, &fr, after, level_a, lines, row_after, "after", COLOUR_AFTER);
  const double rect_off = lines * LABEL_LINE_PX + 4;
  for (size_t i = 0; i < na; i++) {
    const eqtune_equipment *e = &after->equipment[i], *o = find_unit(before, e->name);
    if (!o || o->position_m == e->position_m || !isfinite(o->position_m) || !isfinite(e->position_m))
      continue;
    fprintf(f,
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#555\" "
            "stroke-dasharray=\"3 2\"/>\n",
            px(&fr, o->position_m), row_before + rect_off + 18, px(&fr, e->position_m),
            row_after + rect_off);
  }
  free(level_b);
  free(level_a);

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
          fr.left + 0.5 * fr.width, axis_y + 38);
  fputs("</svg>\n", f);
  return 0;
}

/* ---- pareto.svg ------------------------------------------------------------------------ */

typedef struct {
  double p1, p2;
} pareto_point;

static int by_peak1(const void *a, const void *b) {
  const pareto_point *x = a, *y = b;
  if (x->p1 != y->p1) return x->p1 > y->p1 ? 1 : -1;
  return (x->p2 > y->p2) - (x->p2 < y->p2);
}

static int write_pareto_svg(FILE *f, const char *title, const report_input *in) {
  pareto_point *pt = malloc(in->pareto_count * sizeof *pt);
  if (!pt) return -1;
  size_t n = 0;
  for (size_t i = 0; i < in->pareto_count; i++)
    if (isfinite(in->pareto_peak1[i]) && isfinite(in->pareto_peak2[i]))
      pt[n++] = (pareto_point){in->pareto_peak1[i], in->pareto_peak2[i]};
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
  const double dx = 0.05 * (xhi - xlo), dy = 0.05 * (yhi - ylo);
  xlo -= dx, xhi += dx, ylo -= dy, yhi += dy;
  frame fr = {.left = 90, .top = 45, .width = 690, .height = 340};
  fr.xlo = xlo, fr.xhi = xhi, fr.ylo = ylo, fr.yhi = yhi;
  nice_range(&fr.xlo, &fr.xhi, 8, 1);
  nice_range(&fr.ylo, &fr.yhi, 6, 1);

  const eqtune_quantity q = in->analysis->quantity;
  char xlabel[96], ylabel[96];
  snprintf(xlabel, sizeof xlabel, "peak1 %s envelope (%s)", quantity_label(q), quantity_unit(q));
  snprintf(ylabel, sizeof ylabel, "peak2 %s envelope (%s)", quantity_label(q), quantity_unit(q));
  svg_open(f, 800, 450, title);
  draw_axes(f, &fr, xlabel, ylabel);

  /* the attainment boundary of the front: right along peak1, then down to the next point */
  if (n > 1) {
    fprintf(f, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" d=\"M%.2f,%.2f", COLOUR_BEFORE,
            px(&fr, pt[0].p1), py(&fr, pt[0].p2));
    for (size_t i = 1; i < n; i++)
      fprintf(f, "%sH%.2fV%.2f", i % 8 == 0 ? "\n" : " ", px(&fr, pt[i].p1), py(&fr, pt[i].p2));
    fputs("\"/>\n", f);
  }
  for (size_t i = 0; i < n; i++) {
    char a[40], b[40];
    format_number(a, sizeof a, pt[i].p1);
    format_number(b, sizeof b, pt[i].p2);
    fprintf(f,
            "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"%s\" stroke=\"white\">"
            "<title>peak1 %s, peak2 %s</title></circle>\n",
            px(&fr, pt[i].p1), py(&fr, pt[i].p2), COLOUR_BEFORE, a, b);
  }
  if (has_ref) {
    const double x = px(&fr, ref[0]), y = py(&fr, ref[1]);
    char a[40], b[40];
    format_number(a, sizeof a, ref[0]);
    format_number(b, sizeof b, ref[1]);
    fprintf(f,
            "<g stroke=\"%s\" stroke-width=\"2\"><title>reference point (%s, %s)</title>"
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>"
            "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/></g>\n",
            COLOUR_KEEP_OUT, a, b, x - 5, y - 5, x + 5, y + 5, x - 5, y + 5, x + 5, y - 5);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" fill=\"%s\" font-size=\"11\" text-anchor=\"end\">"
               "reference</text>\n",
            x - 8, y - 8, COLOUR_KEEP_OUT);
  }
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" font-size=\"11\">%zu designs</text>\n",
          fr.left + fr.width - 8, fr.top + 16, n);
  fputs("</svg>\n", f);
  free(pt);
  return 0;
}

/* ---- files ----------------------------------------------------------------------------- */

enum { DOC_JSON, DOC_CSV, DOC_ENVELOPE, DOC_LAYOUT, DOC_PARETO, DOC_COUNT };
static const char *const doc_names[DOC_COUNT] = {"result.json", "envelope.csv", "envelope.svg",
                                                 "layout.svg", "pareto.svg"};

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
    case DOC_ENVELOPE: write_envelope_svg(f, title, in, &c); break;
    case DOC_LAYOUT: bad = write_layout_svg(f, title, in); break;
    case DOC_PARETO: bad = write_pareto_svg(f, title, in); break;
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
