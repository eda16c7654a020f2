/* pareto.svg of --report DIR: the front of the two objectives of a pareto run, its attainment
 * boundary, the dominated cloud of every other feasible design evaluated behind it, the
 * reference point of the hypervolume, the points numbered as in the front table of index.html
 * and the knee (and the report's design, when another) ringed. */
#include "cli/report_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/output.h"

typedef struct {
  double p1, p2;
  size_t number; /* 1-based, the order given: the row of the front in index.html */
} pareto_point;

static int by_peak1(const void *a, const void *b) {
  const pareto_point *x = a, *y = b;
  if (x->p1 != y->p1) return x->p1 > y->p1 ? 1 : -1;
  return (x->p2 > y->p2) - (x->p2 < y->p2);
}

/* What the plot is drawn from and what it has placed so far. */
typedef struct {
  const report_input *in;
  const eqtune_pareto_front *front;
  pareto_point *pt; /* the finite points, by peak1 */
  size_t n;
  int *label;       /* [n] 1: numbered */
  frame fr;
  obstacles o;
  double *sx, *sy;  /* the attainment boundary in pixels */
  int has_ref;
  double rx, ry;    /* the reference point in pixels */
  const char *name1, *name2;
  size_t knee, chosen; /* 1-based; 0: none */
  size_t cloud_beyond;
} pareto_plot;

/* The axes: the points and the reference point with 8 % to spare, ending on ticks. */
static void pareto_frame(pareto_plot *pp) {
  const double *ref = pp->front->reference;
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (size_t i = 0; i < pp->n; i++) {
    xlo = fmin(xlo, pp->pt[i].p1), xhi = fmax(xhi, pp->pt[i].p1);
    ylo = fmin(ylo, pp->pt[i].p2), yhi = fmax(yhi, pp->pt[i].p2);
  }
  if (pp->has_ref) {
    xlo = fmin(xlo, ref[0]), xhi = fmax(xhi, ref[0]);
    ylo = fmin(ylo, ref[1]), yhi = fmax(yhi, ref[1]);
  }
  if (!(xhi >= xlo)) xlo = 0, xhi = 1; /* nothing finite to show */
  if (!(yhi >= ylo)) ylo = 0, yhi = 1;
  const double dx = 0.08 * (xhi - xlo), dy = 0.08 * (yhi - ylo);
  xlo -= dx, xhi += dx, ylo -= dy, yhi += dy;
  frame fr = {.left = 90, .top = 58, .width = 690, .height = 330};
  fr.xlo = xlo, fr.xhi = xhi, fr.ylo = ylo, fr.yhi = yhi;
  svg_nice_range(&fr.xlo, &fr.xhi, 8, 1);
  svg_nice_range(&fr.ylo, &fr.yhi, 6, 1);
  pp->fr = fr;
}

/* The canvas, the heading and the axes, named after the two objectives. */
static void pareto_open(FILE *f, const report_context *r, const pareto_plot *pp) {
  const int peaks = strcmp(pp->name1, "peak1") == 0 && strcmp(pp->name2, "peak2") == 0;
  char heading[1400], xlabel[96], ylabel[96];
  if (peaks) {
    snprintf(heading, sizeof heading, "Trade-off between the two peaks of the %s envelope: %s",
             r->quantity_label, r->nm->vehicle);
    snprintf(xlabel, sizeof xlabel, "peak1 height (%s)", r->quantity_unit);
    snprintf(ylabel, sizeof ylabel, "peak2 height (%s)", r->quantity_unit);
  } else {
    /* names from the objective table ([a-z0-9_]): nothing to escape */
    snprintf(heading, sizeof heading, "Trade-off between %s and %s: %s", pp->name1, pp->name2,
             r->nm->vehicle);
    snprintf(xlabel, sizeof xlabel, "%s", pp->name1);
    snprintf(ylabel, sizeof ylabel, "%s", pp->name2);
  }
  svg_open(f, 800, 450, heading, r->title);
  svg_axes(f, &pp->fr, xlabel, ylabel);
}

/* The dominated cloud first, behind the front: every feasible design the search evaluated
 * (within the axes; those beyond them are counted in the note). */
static void pareto_cloud(FILE *f, pareto_plot *pp) {
  const eqtune_pareto_front *fp = pp->front;
  const frame *fr = &pp->fr;
  size_t cloud_shown = 0;
  if (fp->cloud_count == 0 || !fp->cloud_f) return;
  fputs("<g fill=\"#b8b8b8\" fill-opacity=\"0.6\">"
        "<title>designs evaluated by the search, feasible</title>\n", f);
  for (size_t i = 0; i < fp->cloud_count; i++) {
    const double a = fp->cloud_f[2 * i], b = fp->cloud_f[2 * i + 1];
    if (!(a >= fr->xlo && a <= fr->xhi && b >= fr->ylo && b <= fr->yhi)) {
      pp->cloud_beyond++;
      continue;
    }
    fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\"/>%s", svg_px(fr, a), svg_py(fr, b),
            ++cloud_shown % 8 == 0 ? "\n" : "");
  }
  fputs("</g>\n", f);
}

/* The attainment boundary of the front: right along peak1, then down to the next point; it,
 * the markers and the reference point are obstacles for the labels. */
static int pareto_boundary(FILE *f, pareto_plot *pp) {
  const frame *fr = &pp->fr;
  const pareto_point *pt = pp->pt;
  const size_t n = pp->n;
  size_t ns = 0;
  if (n > 0) pp->sx[ns] = svg_px(fr, pt[0].p1), pp->sy[ns++] = svg_py(fr, pt[0].p2);
  for (size_t i = 1; i < n; i++) {
    pp->sx[ns] = svg_px(fr, pt[i].p1), pp->sy[ns++] = svg_py(fr, pt[i - 1].p2);
    pp->sx[ns] = svg_px(fr, pt[i].p1), pp->sy[ns++] = svg_py(fr, pt[i].p2);
  }
  pp->o.nline = 1, pp->o.lx[0] = pp->sx, pp->o.ly[0] = pp->sy, pp->o.ln[0] = ns;
  if (n > 1) {
    fprintf(f, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" d=\"M%.2f,%.2f", COLOUR_BEFORE,
            pp->sx[0], pp->sy[0]);
    for (size_t i = 1; i < n; i++)
      fprintf(f, "%sH%.2fV%.2f", i % 8 == 0 ? "\n" : " ", svg_px(fr, pt[i].p1), svg_py(fr, pt[i].p2));
    fputs("\"/>\n", f);
  }
  for (size_t i = 0; i < n; i++) {
    const double x = svg_px(fr, pt[i].p1), y = svg_py(fr, pt[i].p2);
    if (svg_obstacles_add(&pp->o, (box){x - 5, y - 5, x + 5, y + 5})) return -1;
  }
  if (pp->has_ref) {
    pp->rx = svg_px(fr, pp->front->reference[0]), pp->ry = svg_py(fr, pp->front->reference[1]);
    if (svg_obstacles_add(&pp->o, (box){pp->rx - 6, pp->ry - 6, pp->rx + 6, pp->ry + 6})) return -1;
  }
  return 0;
}

/* Which points get a number: the ones of the front table (pareto_shown), else PARETO_LABELS
 * evenly along the front (both ends included), and the ringed ones; every point keeps its
 * tooltip. Returns how many. */
static size_t pareto_choose_labels(pareto_plot *pp) {
  enum { PARETO_LABELS = 12 };
  const size_t n = pp->n;
  size_t next_label = 0, labelled = 0, count = 0;
  for (size_t i = 0; i < n; i++) {
    if (pp->in->pareto_shown) pp->label[i] = pp->in->pareto_shown[pp->pt[i].number - 1] != 0;
    else if (n <= PARETO_LABELS) pp->label[i] = 1;
    else if (i == next_label) {
      pp->label[i] = 1;
      next_label = (size_t)llround((double)(++labelled) * (double)(n - 1) / (PARETO_LABELS - 1));
    }
    pp->label[i] |= pp->pt[i].number == pp->knee || pp->pt[i].number == pp->chosen;
  }
  for (size_t i = 0; i < n; i++) count += (size_t)pp->label[i];
  return count;
}

typedef struct {
  char text[3][160];
  size_t count;
  double width, height;
  box at;
} pareto_notes;

/* The notes: in the corner of the frame that crosses the front, its markers and the cloud
 * least (the corner below the front is empty of designs: none dominates the front). */
static int pareto_place_notes(pareto_plot *pp, size_t n_labelled, pareto_notes *nt) {
  const eqtune_pareto_front *fp = pp->front;
  const frame *fr = &pp->fr;
  nt->count = 0;
  snprintf(nt->text[nt->count++], sizeof nt->text[0], "%zu designs, %zu numbered as in the front table",
           pp->n, n_labelled);
  if (pp->knee)
    snprintf(nt->text[nt->count++], sizeof nt->text[0], "ringed: the knee (design %zu)%s", pp->knee,
             pp->chosen && pp->chosen != pp->knee ? ", the report's design" : "");
  if (fp->cloud_count > 0) {
    if (pp->cloud_beyond > 0)
      snprintf(nt->text[nt->count++], sizeof nt->text[0],
               "grey: %zu feasible designs evaluated (%zu beyond the axes)", fp->cloud_count,
               pp->cloud_beyond);
    else
      snprintf(nt->text[nt->count++], sizeof nt->text[0], "grey: %zu feasible designs evaluated",
               fp->cloud_count);
  }
  size_t longest = 0;
  for (size_t k = 0; k < nt->count; k++)
    longest = strlen(nt->text[k]) > longest ? strlen(nt->text[k]) : longest;
  nt->width = CHAR_PX * (double)longest + 8, nt->height = 14.0 * (double)nt->count + 6;
  const double xs[2] = {fr->left + fr->width - nt->width - 6, fr->left + 6};
  const double ys[2] = {fr->top + 6, fr->top + fr->height - nt->height - 6};
  /* bottom left first: below the front */
  static const int order[4][2] = {{1, 1}, {0, 0}, {1, 0}, {0, 1}};
  size_t best_hits = (size_t)-1;
  nt->at = (box){0, 0, 0, 0};
  for (int c = 0; c < 4; c++) {
    const box b = {xs[order[c][0]], ys[order[c][1]], xs[order[c][0]] + nt->width,
                   ys[order[c][1]] + nt->height};
    size_t hits = 4 * svg_collisions(&pp->o, &b);
    for (size_t i = 0; i < fp->cloud_count && fp->cloud_f; i++) {
      const double a = svg_px(fr, fp->cloud_f[2 * i]), bb = svg_py(fr, fp->cloud_f[2 * i + 1]);
      hits += a >= b.x0 && a <= b.x1 && bb >= b.y0 && bb <= b.y1;
    }
    if (hits < best_hits) best_hits = hits, nt->at = b;
  }
  return svg_obstacles_add(&pp->o, nt->at);
}

/* Every point with its tooltip, the ringed ones ringed. */
static void pareto_points(FILE *f, const pareto_plot *pp) {
  for (size_t i = 0; i < pp->n; i++) {
    const pareto_point *p = &pp->pt[i];
    const double x = svg_px(&pp->fr, p->p1), y = svg_py(&pp->fr, p->p2);
    char a[40], b[40];
    format_number(a, sizeof a, p->p1);
    format_number(b, sizeof b, p->p2);
    fprintf(f,
            "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%s\" fill=\"%s\" stroke=\"white\">"
            "<title>design %zu%s: %s %s, %s %s</title></circle>\n",
            x, y, pp->label[i] ? "4" : "3", COLOUR_BEFORE, p->number,
            p->number == pp->knee ? " (the knee)" : "", pp->name1, a, pp->name2, b);
    if (p->number == pp->knee || p->number == pp->chosen)
      fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"8\" fill=\"none\" stroke=\"%s\" "
                 "stroke-width=\"2\"%s/>\n",
              x, y, COLOUR_AFTER, p->number == pp->knee ? "" : " stroke-dasharray=\"3 2\"");
  }
}

/* The numbers, the ringed points' first: they get the nearest free places. */
static void pareto_labels(FILE *f, pareto_plot *pp, const box *area) {
  for (int pass = 0; pass < 2; pass++)
    for (size_t i = 0; i < pp->n; i++) {
      const pareto_point *p = &pp->pt[i];
      if (!pp->label[i]) continue;
      const int ringed = p->number == pp->knee || p->number == pp->chosen;
      if (ringed != (pass == 0)) continue;
      const double x = svg_px(&pp->fr, p->p1), y = svg_py(&pp->fr, p->p2);
      char num[40];
      if (p->number == pp->knee) snprintf(num, sizeof num, "%zu knee", p->number);
      else snprintf(num, sizeof num, "%zu", p->number);
      const label_spot sp = svg_place_label(&pp->o, area, x, y, strlen(num));
      if (sp.leader)
        fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#777\" "
                   "stroke-width=\"0.8\"/>\n", x, y, sp.lead_x, sp.lead_y);
      fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"%s\" font-size=\"11\"%s>%s</text>\n",
              sp.x, sp.y, svg_anchor(sp.anchor), ringed ? " font-weight=\"bold\"" : "", num);
    }
}

/* The reference point of the hypervolume: a cross and its label. */
static void pareto_reference(FILE *f, pareto_plot *pp, const box *area) {
  const double *ref = pp->front->reference, rx = pp->rx, ry = pp->ry;
  char a[40], b[40];
  format_number(a, sizeof a, ref[0]);
  format_number(b, sizeof b, ref[1]);
  fprintf(f,
          "<g stroke=\"%s\" stroke-width=\"2\"><title>reference point (%s, %s)</title>"
          "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>"
          "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/></g>\n",
          COLOUR_KEEP_OUT, a, b, rx - 5, ry - 5, rx + 5, ry + 5, rx - 5, ry + 5, rx + 5, ry - 5);
  const label_spot s = svg_place_label(&pp->o, area, rx, ry, 27);
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" fill=\"%s\" font-size=\"11\" text-anchor=\"%s\">"
             "reference of the hypervolume</text>\n",
          s.x, s.y, COLOUR_KEEP_OUT, svg_anchor(s.anchor));
}

static void pareto_draw_notes(FILE *f, const pareto_plot *pp, const pareto_notes *nt) {
  fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"white\" "
             "fill-opacity=\"0.9\" stroke=\"#999\"/>\n", nt->at.x0, nt->at.y0, nt->width, nt->height);
  for (size_t k = 0; k < nt->count; k++)
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\"%s>%s</text>\n", nt->at.x0 + 4,
            nt->at.y0 + 14 + 14.0 * (double)k,
            k + 1 == nt->count && pp->front->cloud_count ? " fill=\"#777\"" : "", nt->text[k]);
}

int report_pareto_svg(FILE *f, const report_context *r) {
  const report_input *in = r->in;
  const eqtune_pareto_front *fp = in->front;
  const size_t count = fp ? fp->count : 0;
  pareto_plot pp = {.in = in, .front = fp};
  pp.pt = malloc((count ? count : 1) * sizeof *pp.pt);
  pp.sx = malloc((2 * count + 1) * sizeof *pp.sx);
  pp.sy = malloc((2 * count + 1) * sizeof *pp.sy);
  pp.label = calloc(count ? count : 1, sizeof *pp.label);
  int rc = -1;
  if (!fp || !pp.pt || !pp.sx || !pp.sy || !pp.label) goto done;
  for (size_t i = 0; i < count; i++) {
    const double *fv = fp->points[i].f;
    if (isfinite(fv[0]) && isfinite(fv[1])) pp.pt[pp.n++] = (pareto_point){fv[0], fv[1], i + 1};
  }
  qsort(pp.pt, pp.n, sizeof *pp.pt, by_peak1);
  pp.has_ref = isfinite(fp->reference[0]) && isfinite(fp->reference[1]);
  pp.name1 = in->pareto_names[0] ? in->pareto_names[0] : "peak1";
  pp.name2 = in->pareto_names[1] ? in->pareto_names[1] : "peak2";
  pp.knee = in->pareto_knee, pp.chosen = in->pareto_chosen;
  pareto_frame(&pp);
  pareto_open(f, r, &pp);
  pareto_cloud(f, &pp);
  if (pareto_boundary(f, &pp)) goto done;
  const size_t n_labelled = pareto_choose_labels(&pp);
  pareto_notes notes;
  if (pareto_place_notes(&pp, n_labelled, &notes)) goto done;
  const box area = {pp.fr.left + 2, pp.fr.top + 2, pp.fr.left + pp.fr.width - 2,
                    pp.fr.top + pp.fr.height - 2};
  pareto_points(f, &pp);
  pareto_labels(f, &pp, &area);
  if (pp.has_ref) pareto_reference(f, &pp, &area);
  pareto_draw_notes(f, &pp, &notes);
  rc = 0;
done:
  fputs("</svg>\n", f);
  free(pp.pt);
  free(pp.sx);
  free(pp.sy);
  free(pp.label);
  free(pp.o.boxes);
  return rc;
}

int report_pareto_wanted(const report_input *in) { return in->front && in->front->count > 0; }

void report_pareto_figure(FILE *f, const report_context *r) {
  const report_input *in = r->in;
  const char *name1 = in->pareto_names[0] ? in->pareto_names[0] : "peak1";
  const char *name2 = in->pareto_names[1] ? in->pareto_names[1] : "peak2";
  fprintf(f, "<figure><img src=\"pareto.svg\" width=\"800\" height=\"450\" alt=\"Pareto front of %s "
             "and %s\"><figcaption>The front of %s against %s; each design is numbered as in "
             "the table <a href=\"#result-front\">front</a> below%s.</figcaption></figure>\n",
          name1, name2, name1, name2,
          in->front->cloud_count ? "; in grey every other feasible design the search evaluated (the "
                                   "dominated cloud)" : "");
}
