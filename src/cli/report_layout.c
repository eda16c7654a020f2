/* layout.svg of --report DIR: two panels, before and after, each the body seen from the side
 * with the bogies under its ends (secondary spring, frame, two wheelsets on the rail) and every
 * unit hanging under the body (on a spring when elastically mounted, on a rigid link otherwise),
 * drawn as long as its footprint; under each unit its name, mass and suspension frequency. In
 * the after panel a dashed outline and an arrow show where a moved unit was. Keep-out zones are
 * hatched. */
#include "cli/report_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/output.h"

#define LINE_PX 12.0       /* one line of a unit's label */
#define LABEL_MAX_LEVELS 4

/* The footprint of a unit: [lo, hi] (lo == hi for a point unit). */
static void footprint(const eqtune_equipment *e, double *lo, double *hi) {
  const double half = e->length_m > 0 ? 0.5 * e->length_m : 0.0;
  *lo = e->position_m - half;
  *hi = e->position_m + half;
}

const eqtune_equipment *report_find_unit(const eqtune_vehicle *v, const char *name) {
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
    const eqtune_equipment *o = ref ? report_find_unit(ref, e->name) : NULL;
    label_block *b = &blocks[n++];
    memset(b, 0, sizeof *b);
    b->x = svg_px(fr, e->position_m);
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
    b->x = svg_px(fr, p);
    b->lines = 2;
    snprintf(b->text[0], sizeof b->text[0], "bogie");
    snprintf(b->text[1], sizeof b->text[1], "%s m", sp);
    b->width = CHAR_PX * (double)(strlen(b->text[1]) > 5 ? strlen(b->text[1]) : 5);
    b->item_bottom = r->rail_y;
  }
  return n;
}

static double level_height(void) { return 3 * LINE_PX + 8; }

/* Keep-out zones: the space under the floor where no unit may hang, hatched. */
static void draw_keep_out(FILE *f, const frame *fr, const eqtune_constraint_spec *cs,
                          const panel_rows *rp) {
  const size_t zones = cs && cs->keep_out_m ? cs->keep_out_count : 0;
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
            svg_px(fr, a), rp->body_bottom, svg_px(fr, b) - svg_px(fr, a), rp->rail_y - rp->body_bottom,
            COLOUR_KEEP_OUT, sa, sb);
  }
}

/* The rail, the bogies (secondary spring, frame, two wheelsets) and the body. */
static void draw_running_gear(FILE *f, const frame *fr, const eqtune_vehicle *v,
                              const panel_rows *rp) {
  const double L = v->body.length_m;
  fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#888\" stroke-width=\"2\"/>\n",
          svg_px(fr, 0) - 10, rp->rail_y, svg_px(fr, L) + 10, rp->rail_y);
  const double a = v->bogies.wheelset_half_spacing_m;
  for (int k = 0; k < 2; k++) {
    const double p = v->bogies.positions_m[k];
    if (!isfinite(p)) continue;
    char sp[40];
    format_number(sp, sizeof sp, p);
    fprintf(f, "<g><title>bogie at %s m: secondary suspension, frame, two wheelsets</title>\n", sp);
    draw_spring(f, svg_px(fr, p), rp->body_bottom, rp->frame_y, "#444");
    fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"6\" fill=\"#777\"/>\n",
            svg_px(fr, p - a), rp->frame_y, svg_px(fr, p + a) - svg_px(fr, p - a));
    for (int s = -1; s <= 1; s += 2)
      fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"6\" fill=\"white\" stroke=\"#444\" "
                 "stroke-width=\"1.5\"/>\n",
              svg_px(fr, p + s * a), rp->wheel_y);
    fputs("</g>\n", f);
  }
  char sl[40], sm[40];
  format_number(sl, sizeof sl, L);
  format_number(sm, sizeof sm, v->body.mass_kg / 1000.0);
  fprintf(f,
          "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#d9d9d9\" "
          "stroke=\"#444\"/>\n<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" fill=\"#333\">"
          "car body, L = %s m, %s t</text>\n",
          svg_px(fr, 0), rp->body_top, svg_px(fr, L) - svg_px(fr, 0), rp->body_bottom - rp->body_top,
          svg_px(fr, 0.5 * L), rp->body_top + 15, sl, sm);
}

/* Where the units that moved were: a dashed outline and an arrow (the after panel). */
static void draw_moved(FILE *f, const frame *fr, const eqtune_vehicle *v, const eqtune_vehicle *ref,
                       const panel_rows *rp) {
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i], *o = report_find_unit(ref, e->name);
    if (!o || !isfinite(o->position_m) || !isfinite(e->position_m) || o->position_m == e->position_m)
      continue;
    double lo, hi;
    footprint(o, &lo, &hi);
    double x0 = svg_px(fr, lo), w = svg_px(fr, hi) - x0;
    if (w < 8) x0 = svg_px(fr, o->position_m) - 4, w = 8;
    char pos[40];
    format_number(pos, sizeof pos, o->position_m);
    fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
               "stroke=\"%s\" stroke-dasharray=\"3 2\"><title>", x0, rp->unit_top, w,
            rp->unit_bottom - rp->unit_top, COLOUR_BEFORE);
    svg_escape(f, e->name);
    fprintf(f, " before: at %s m</title></rect>\n", pos);
    const double xa = svg_px(fr, o->position_m), xb = svg_px(fr, e->position_m);
    const double dir = xb > xa ? 1.0 : -1.0, ym = 0.5 * (rp->unit_top + rp->unit_bottom);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#555\" "
               "stroke-dasharray=\"3 2\" marker-end=\"url(#arrow)\"/>\n",
            xa, ym, xb - dir * 6, ym);
  }
}

/* The units hanging under the body: on a spring when elastically mounted, on a rigid link
 * otherwise, drawn as long as their footprint. */
static void draw_units(FILE *f, const frame *fr, const eqtune_vehicle *v, const panel_rows *rp,
                       const char *colour) {
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i];
    if (!isfinite(e->position_m)) continue;
    double lo, hi;
    footprint(e, &lo, &hi);
    double x0 = svg_px(fr, lo), w = svg_px(fr, hi) - x0;
    if (w < 8) x0 = svg_px(fr, e->position_m) - 4, w = 8; /* a point unit: a small box */
    const double xc = svg_px(fr, e->position_m);
    if (e->mount == EQTUNE_MOUNT_ELASTIC) {
      draw_spring(f, xc, rp->body_bottom, rp->unit_top, colour);
    } else {
      fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"4\" height=\"%.2f\" fill=\"%s\"/>\n", xc - 2,
              rp->body_bottom, rp->unit_top - rp->body_bottom, colour);
    }
    char m[40], pos[40], len[40];
    format_number(m, sizeof m, e->mass_kg);
    format_number(pos, sizeof pos, e->position_m);
    format_number(len, sizeof len, e->length_m);
    fprintf(f,
            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" "
            "fill-opacity=\"0.45\" stroke=\"%s\"><title>",
            x0, rp->unit_top, w, rp->unit_bottom - rp->unit_top, colour, colour);
    svg_escape(f, e->name);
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
}

/* The labels, with a leader line from each unit or bogie. */
static void draw_labels(FILE *f, const label_block *blocks, size_t nb, const panel_rows *rp) {
  for (size_t i = 0; i < nb; i++) {
    const label_block *b = &blocks[i];
    const double y = rp->labels_y + level_height() * b->level;
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#aaa\" "
               "stroke-width=\"0.8\"/>\n", b->x, b->item_bottom + 1, b->x, y - 10);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"11\">", b->x, y);
    for (int l = 0; l < b->lines; l++) {
      fprintf(f, "<tspan x=\"%.2f\"%s%s%s>", b->x, l ? " dy=\"12\"" : "",
              l == 0 ? " font-weight=\"bold\"" : "", b->bold[l] ? " font-weight=\"bold\" fill=\"#b35900\"" : "");
      svg_escape(f, b->text[l]);
      fputs("</tspan>", f);
    }
    fputs("</text>\n", f);
  }
}

/* One panel; returns its height. */
static double draw_panel(FILE *f, const frame *fr, const report_input *in, const eqtune_vehicle *v,
                         const eqtune_vehicle *ref, double top, const char *name,
                         const char *colour, label_block *blocks) {
  const panel_rows r = rows_at(top);
  const size_t nb = panel_blocks(fr, v, ref, &r, blocks);
  int levels = block_levels(blocks, nb);
  if (levels < 1) levels = 1;

  fprintf(f, "<g><text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" font-weight=\"bold\" fill=\"%s\">%s</text>\n",
          fr->left - 10, r.body_top + 15, colour, name);

  draw_keep_out(f, fr, in->constraints, &r);
  draw_running_gear(f, fr, v, &r);
  if (ref) draw_moved(f, fr, v, ref, &r);
  draw_units(f, fr, v, &r, colour);
  draw_labels(f, blocks, nb, &r);
  fputs("</g>\n", f);
  return r.labels_y - r.body_top + level_height() * levels;
}

int report_layout_svg(FILE *f, const report_context *r) {
  const report_input *in = r->in;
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
  svg_nice_range(&xlo, &xhi, 10, 0);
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
  snprintf(heading, sizeof heading, "Equipment under the body, before and after: %s", r->nm->vehicle);
  svg_open(f, 900, height, heading, r->title);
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
  const double step = svg_nice_step(xhi - xlo, 10);
  long k0, k1;
  svg_ticks(fr.xlo, fr.xhi, step, &k0, &k1);
  fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"black\"/>\n",
          fr.left, axis_y, fr.left + fr.width, axis_y);
  fputs("<g text-anchor=\"middle\">\n", f);
  for (long k = k0; k <= k1; k++) {
    char label[64];
    const double x = svg_px(&fr, (double)k * step);
    svg_tick_label(label, sizeof label, (double)k * step, step);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"black\"/>"
               "<text x=\"%.2f\" y=\"%.2f\">%s</text>\n",
            x, axis_y, x, axis_y + 5, x, axis_y + 18, label);
  }
  fprintf(f, "<text x=\"%.2f\" y=\"%.2f\">position along the body x (m)</text>\n</g>\n",
          fr.left + 0.5 * fr.width, axis_y + 36);
  fputs("</svg>\n", f);
  return 0;
}

void report_layout_figure(FILE *f, const report_context *r) {
  (void)r;
  fputs("<figure><img src=\"layout.svg\" alt=\"equipment layout before and after\"><figcaption>The "
        "units under the body, before and after: mass and suspension frequency under each, moved "
        "units with an arrow from where they were, keep-out zones hatched.</figcaption></figure>\n",
        f);
}
