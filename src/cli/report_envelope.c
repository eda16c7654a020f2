/* The envelopes of both vehicles of --report DIR and the two documents made of them:
 * envelope.csv (frequency_Hz, envelope before, position before, envelope after, position after)
 * and envelope.svg (both curves over the band with peak1 and peak2 of each marked). */
#include "cli/report_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/output.h"

/* ---- the data: envelope curves and peaks of both vehicles ------------------------------ */

void report_curves_free(curves *c) {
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
  if (st == EQTUNE_OK) st = eqtune_envelope_summarize(ws, &out->result, NULL, err);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}

int report_curves_compute(const report_input *in, curves *c, char *msg, size_t msg_size) {
  eqtune_error err;
  eqtune_error_clear(&err);
  if (envelope_of(in->before, in->analysis, c, &c->before, &err) != EQTUNE_OK) {
    report_msg(msg, msg_size, "report: the vehicle as given: %s", err.msg);
    return -1;
  }
  if (in->after == in->before) { /* nothing proposed: the same curve twice */
    c->after.value = malloc(c->count * sizeof *c->after.value);
    c->after.position_m = malloc(c->count * sizeof *c->after.position_m);
    if (!c->after.value || !c->after.position_m) {
      report_msg(msg, msg_size, "report: out of memory");
      return -1;
    }
    memcpy(c->after.value, c->before.value, c->count * sizeof *c->after.value);
    memcpy(c->after.position_m, c->before.position_m, c->count * sizeof *c->after.position_m);
    c->after.result = c->before.result;
    return 0;
  }
  if (envelope_of(in->after, in->analysis, c, &c->after, &err) != EQTUNE_OK) {
    report_msg(msg, msg_size, "report: the proposed vehicle: %s", err.msg);
    return -1;
  }
  return 0;
}
/* ---- envelope.csv ---------------------------------------------------------------------- */

int report_write_csv(FILE *f, const report_context *r) {
  const curves *c = r->c;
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
  return 0;
}
/* ---- envelope.svg ---------------------------------------------------------------------- */

/* The curve in pixels (finite points only); returns the count. */
static size_t curve_pixels(const frame *fr, const curves *c, const double *value, double *x,
                           double *y) {
  size_t n = 0;
  for (size_t i = 0; i < c->count; i++) {
    if (!isfinite(value[i])) continue;
    x[n] = svg_px(fr, c->frequency_Hz[i]);
    y[n] = svg_py(fr, value[i]);
    n++;
  }
  return n;
}

typedef struct {
  const eqtune_peak *p;
  const char *which, *curve_name, *colour;
} peak_mark;

int report_envelope_svg(FILE *f, const report_context *r) {
  const report_input *in = r->in;
  const curves *c = r->c;
  frame fr = {.left = 90, .top = 58, .width = 690, .height = 330};
  fr.xlo = in->analysis->band_Hz[0];
  fr.xhi = in->analysis->band_Hz[1];
  double top = 0.0;
  const curve *both[2] = {&c->before, &c->after};
  for (int k = 0; k < 2; k++) {
    for (size_t i = 0; i < c->count; i++)
      if (isfinite(both[k]->value[i]) && both[k]->value[i] > top) top = both[k]->value[i];
    const eqtune_envelope_summary *r = &both[k]->result;
    if (r->has_peak1 && isfinite(r->peak1.value) && r->peak1.value > top) top = r->peak1.value;
    if (r->has_peak2 && isfinite(r->peak2.value) && r->peak2.value > top) top = r->peak2.value;
  }
  fr.ylo = 0.0;
  fr.yhi = 1.12 * top; /* room above the highest peak for its label */
  svg_nice_range(&fr.xlo, &fr.xhi, 10, 0);
  svg_nice_range(&fr.ylo, &fr.yhi, 6, 1);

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
  report_capitalised(qcap, sizeof qcap, r->quantity_label);
  snprintf(heading, sizeof heading, "%s envelope over the body, before and after: %s", qcap,
           r->nm->vehicle);
  svg_open(f, 800, 450, heading, r->title);
  snprintf(ylabel, sizeof ylabel, "%s envelope (%s)", r->quantity_label, r->quantity_unit);
  svg_axes(f, &fr, "frequency (Hz)", ylabel);
  /* "after" first and solid, "before" on top of it dashed, so that equal curves both show */
  svg_polyline(f, o.ln[1], cx[1], cy[1], COLOUR_AFTER, NULL);
  svg_polyline(f, o.ln[0], cx[0], cy[0], COLOUR_BEFORE, same ? "5 4" : NULL);

  peak_mark marks[4];
  int nmark = 0;
  for (int k = 0; k < 2; k++) {
    const eqtune_envelope_summary *r = &both[k]->result;
    const char *name = k == 0 ? "before" : "after";
    const char *colour = k == 0 ? COLOUR_BEFORE : COLOUR_AFTER;
    if (r->has_peak1 && isfinite(r->peak1.frequency_Hz) && isfinite(r->peak1.value))
      marks[nmark++] = (peak_mark){&r->peak1, "peak1", name, colour};
    if (r->has_peak2 && isfinite(r->peak2.frequency_Hz) && isfinite(r->peak2.value))
      marks[nmark++] = (peak_mark){&r->peak2, "peak2", name, colour};
  }
  /* markers are obstacles for every label */
  for (int i = 0; i < nmark; i++) {
    const double x = svg_px(&fr, marks[i].p->frequency_Hz), y = svg_py(&fr, marks[i].p->value);
    if (svg_obstacles_add(&o, (box){x - 5, y - 5, x + 5, y + 5})) goto done;
  }
  const char *names[2] = {"before", "after"}, *colours[2] = {COLOUR_BEFORE, COLOUR_AFTER};
  svg_legend(f, &fr, &o, 2, names, colours);
  const box area = {fr.left + 2, fr.top + 2, fr.left + fr.width - 2, fr.top + fr.height - 2};
  for (int i = 0; i < nmark; i++) {
    const peak_mark *m = &marks[i];
    const double x = svg_px(&fr, m->p->frequency_Hz), y = svg_py(&fr, m->p->value);
    char v[40], pos[40], text[64];
    format_number(v, sizeof v, m->p->value);
    format_number(pos, sizeof pos, m->p->position_m);
    snprintf(text, sizeof text, "%s %.2f Hz", m->which, m->p->frequency_Hz);
    const label_spot s = svg_place_label(&o, &area, x, y, strlen(text));
    if (s.leader)
      fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
                 "stroke-width=\"0.8\"/>\n", x, y, s.lead_x, s.lead_y, m->colour);
    fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"white\" stroke=\"%s\" "
               "stroke-width=\"1.5\"><title>%s %s: %.4f Hz, %s %s at x = %s m</title></circle>\n",
            x, y, m->colour, m->curve_name, m->which, m->p->frequency_Hz, v, r->quantity_unit, pos);
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"%s\" fill=\"%s\" font-size=\"11\">%s</text>\n",
            s.x, s.y, svg_anchor(s.anchor), m->colour, text);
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

void report_envelope_figure(FILE *f, const report_context *r) {
  char qcap[64];
  report_capitalised(qcap, sizeof qcap, r->quantity_label);
  fprintf(f, "<figure><img src=\"envelope.svg\" width=\"800\" height=\"450\" alt=\"%s envelope "
             "before and after\"><figcaption>%s envelope over the band, before and after, with peak1 "
             "and peak2 of each (<a href=\"envelope.csv\">envelope.csv</a>).</figcaption></figure>\n",
          qcap, qcap);
}
