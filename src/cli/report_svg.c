/* The SVG primitives of --report DIR (report_internal.h) and report_plot_svg (report.h).
 *
 * The SVG is written by hand: a fixed canvas, one plot frame with "nice" ticks (1, 2, 5 x 10^k),
 * pixel coordinates with two decimals. Text from the user (title, unit names) is XML-escaped.
 * Every plot is titled with what it shows above the command line that made it; units are in
 * parentheses everywhere. Labels are placed where they cross no curve, no marker and no other
 * label (svg_place_label; a leader line joins a label moved away from its point). */
#include "cli/report_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Text or attribute value: the five XML specials escaped; control characters, which XML 1.0
 * does not allow, become '?'. */
void svg_escape(FILE *f, const char *s) {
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
void svg_open(FILE *f, int width, int height, const char *heading, const char *subtitle) {
  fprintf(f,
          "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
          "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n",
          width, height, width, height);
  fputs("<title>", f);
  svg_escape(f, heading);
  fputs("</title>\n", f);
  fprintf(f, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", width, height);
  fprintf(f, "<text x=\"%d\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">",
          width / 2);
  svg_escape(f, heading);
  fputs("</text>\n", f);
  if (subtitle && subtitle[0]) {
    fprintf(f, "<text x=\"%d\" y=\"39\" text-anchor=\"middle\" font-size=\"11\" fill=\"#555\">",
            width / 2);
    svg_escape(f, subtitle);
    fputs("</text>\n", f);
  }
}

/* 1, 2 or 5 x 10^k, about span/target. */
double svg_nice_step(double span, int target) {
  const double raw = span / target;
  const double mag = pow(10.0, floor(log10(raw)));
  const double r = raw / mag;
  return (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
}

/* A tick label with as many decimals as the step needs ("0.5", "12", "2e-05"). */
void svg_tick_label(char *buf, size_t size, double v, double step) {
  if (fabs(v) < 1e-9 * step) v = 0.0; /* no "-0" */
  if (step < 1e-3 || fabs(v) >= 1e6) {
    snprintf(buf, size, "%g", v);
    return;
  }
  const int decimals = step >= 1.0 ? 0 : (int)ceil(-log10(step) - 1e-9);
  snprintf(buf, size, "%.*f", decimals, v);
}

double svg_px(const frame *fr, double x) {
  return fr->left + (x - fr->xlo) / (fr->xhi - fr->xlo) * fr->width;
}
double svg_py(const frame *fr, double y) {
  return fr->top + fr->height - (y - fr->ylo) / (fr->yhi - fr->ylo) * fr->height;
}

/* A data range widened so that it is not empty and, if `round_out`, ends on ticks. */
void svg_nice_range(double *lo, double *hi, int target, int round_out) {
  if (!(*hi > *lo)) {
    const double d = *lo != 0.0 ? 0.1 * fabs(*lo) : 1.0;
    *lo -= d;
    *hi += d;
  }
  if (round_out) {
    const double step = svg_nice_step(*hi - *lo, target);
    *lo = floor(*lo / step + 1e-9) * step;
    *hi = ceil(*hi / step - 1e-9) * step;
  }
}

/* Ticks at the multiples of `step` within [lo, hi] (computed as k*step, not accumulated). */
void svg_ticks(double lo, double hi, double step, long *k0, long *k1) {
  *k0 = (long)ceil(lo / step - 1e-9);
  *k1 = (long)floor(hi / step + 1e-9);
}

/* Grid, frame, ticks with labels, and the two axis labels. */
void svg_axes(FILE *f, const frame *fr, const char *xlabel, const char *ylabel) {
  const double xstep = svg_nice_step(fr->xhi - fr->xlo, 10), ystep = svg_nice_step(fr->yhi - fr->ylo, 6);
  const double bottom = fr->top + fr->height, right = fr->left + fr->width;
  char label[64];
  long k0, k1;
  fputs("<g stroke=\"#e0e0e0\" stroke-width=\"1\">\n", f);
  svg_ticks(fr->xlo, fr->xhi, xstep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double x = svg_px(fr, (double)k * xstep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", x, fr->top, x, bottom);
  }
  svg_ticks(fr->ylo, fr->yhi, ystep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double y = svg_py(fr, (double)k * ystep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", fr->left, y, right, y);
  }
  fputs("</g>\n", f);
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
          "stroke=\"black\"/>\n",
          fr->left, fr->top, fr->width, fr->height);

  fputs("<g stroke=\"black\">\n", f);
  svg_ticks(fr->xlo, fr->xhi, xstep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double x = svg_px(fr, (double)k * xstep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", x, bottom, x, bottom + 5);
  }
  svg_ticks(fr->ylo, fr->yhi, ystep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    const double y = svg_py(fr, (double)k * ystep);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", fr->left - 5, y, fr->left, y);
  }
  fputs("</g>\n", f);

  fputs("<g text-anchor=\"middle\">\n", f);
  svg_ticks(fr->xlo, fr->xhi, xstep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    svg_tick_label(label, sizeof label, (double)k * xstep, xstep);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">%s</text>\n", svg_px(fr, (double)k * xstep), bottom + 18,
            label);
  }
  fputs("</g>\n<g text-anchor=\"end\">\n", f);
  svg_ticks(fr->ylo, fr->yhi, ystep, &k0, &k1);
  for (long k = k0; k <= k1; k++) {
    svg_tick_label(label, sizeof label, (double)k * ystep, ystep);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">%s</text>\n", fr->left - 8, svg_py(fr, (double)k * ystep) + 4,
            label);
  }
  fputs("</g>\n", f);

  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\">", fr->left + 0.5 * fr->width,
          bottom + 40);
  svg_escape(f, xlabel);
  fputs("</text>\n", f);
  const double cy = fr->top + 0.5 * fr->height, cx = fr->left - 58;
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" transform=\"rotate(-90 %.2f %.2f)\">",
          cx, cy, cx, cy);
  svg_escape(f, ylabel);
  fputs("</text>\n", f);
}

/* "Displacement" for "displacement". */
void report_capitalised(char *buf, size_t size, const char *s) {
  snprintf(buf, size, "%s", s);
  if (buf[0] >= 'a' && buf[0] <= 'z') buf[0] = (char)(buf[0] - 'a' + 'A');
}

/* ---- label placement --------------------------------------------------------------------- */

int svg_obstacles_add(obstacles *o, box b) {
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
size_t svg_collisions(const obstacles *o, const box *b) {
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
label_spot svg_place_label(obstacles *o, const box *area, double x, double y, size_t chars) {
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
      const size_t hits = svg_collisions(o, &margin);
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
  svg_obstacles_add(o, best_box);
  return best;
}

const char *svg_anchor(int anchor) {
  return anchor > 0 ? "start" : anchor < 0 ? "end" : "middle";
}

/* A legend box in the corner of the frame that crosses the curves least: one line sample per
 * entry. The box becomes an obstacle. */
void svg_legend(FILE *f, const frame *fr, obstacles *o, size_t n, const char *const *names,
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
      const size_t hits = svg_collisions(o, &b);
      if (hits < best_hits) best_hits = hits, best = b;
    }
  svg_obstacles_add(o, best);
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
    svg_escape(f, names[i]);
    fputs("</text>\n", f);
  }
}

void svg_polyline(FILE *f, size_t n, const double *x, const double *y, const char *colour,
                  const char *dash) {
  fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\"%s%s%s points=\"", colour,
          dash ? " stroke-dasharray=\"" : "", dash ? dash : "", dash ? "\"" : "");
  for (size_t i = 0; i < n; i++)
    fprintf(f, "%s%.2f,%.2f", i == 0 ? "" : i % 8 == 0 ? "\n" : " ", x[i], y[i]);
  fputs("\"/>\n", f);
}

/* ---- a line plot for the reports of other commands (report.h) ----------------------------- */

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
  svg_nice_range(&fr.xlo, &fr.xhi, 10, 0);
  svg_nice_range(&fr.ylo, &fr.yhi, 6, 1);
  double *px_ = malloc((p->n ? p->n : 1) * ns * sizeof *px_), *py_ = malloc((p->n ? p->n : 1) * ns * sizeof *py_);
  obstacles o = {0};
  if (!px_ || !py_) {
    free(px_);
    free(py_);
    return -1;
  }
  svg_open(f, 800, 450, p->heading, p->subtitle);
  svg_axes(f, &fr, p->xlabel, p->ylabel);
  for (size_t s = 0; s < ns; s++) {
    size_t k = 0;
    double *xs = px_ + s * p->n, *ys = py_ + s * p->n;
    for (size_t i = 0; i < p->n; i++) {
      const double y = p->y[s * p->n + i];
      if (!isfinite(y) || !isfinite(p->x[i])) continue;
      xs[k] = svg_px(&fr, p->x[i]);
      ys[k] = svg_py(&fr, y);
      k++;
    }
    svg_polyline(f, k, xs, ys, colours[s], NULL);
    if (o.nline < 4) {
      o.lx[o.nline] = xs;
      o.ly[o.nline] = ys;
      o.ln[o.nline] = k;
      o.nline++;
    }
  }
  if (ns > 0) svg_legend(f, &fr, &o, ns, p->names, colours);
  fputs("</svg>\n", f);
  free(o.boxes);
  free(px_);
  free(py_);
  return ferror(f) ? -1 : 0;
}
