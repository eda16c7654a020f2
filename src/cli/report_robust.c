/* --report DIR of eqtune robust (report_robust.h): the envelope's band over the scatter samples
 * and the empirical CDF of the optimised kind, per operating case. */
#define _POSIX_C_SOURCE 200809L
#include "cli/report_robust.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/output.h"
#include "cli/report_internal.h"
#include "util/sort.h"

#define COLOUR_BAND "#1f77b4"
#define COLOUR_NOMINAL "#ff7f0e"

/* The band: per case the curves p05, p50, p95, nominal on the grid frequency_Hz. */
enum { BAND_P05 = 0, BAND_P50, BAND_P95, BAND_NOMINAL, BAND_CURVES };
typedef struct {
  size_t count, cases;
  double *frequency_Hz; /* [count] */
  double *curve;        /* [cases][BAND_CURVES][count] */
} band;

static double *band_curve(const band *b, size_t c, int k) {
  return b->curve + (c * BAND_CURVES + (size_t)k) * b->count;
}

/* The envelope of the case's vehicle, scattered by `factors` (NULL: nominal), into env[count]. */
static eqtune_status envelope_sample(const report_robust_input *in, size_t c, const double *factors,
                                     eqtune_equipment *eq, band *b, double *env, eqtune_error *err) {
  const eqtune_robust_case *cs = &in->cases[c];
  eqtune_vehicle v = cs->vehicle;
  if (v.equipment_count) memcpy(eq, cs->vehicle.equipment, v.equipment_count * sizeof *eq);
  v.equipment = eq;
  if (factors) eqtune_scatter_apply(in->scatter, factors, &v, eq);
  eqtune_model *m = NULL;
  eqtune_envelope_ws *ws = NULL;
  const double *f = NULL, *value = NULL, *position = NULL;
  size_t n = 0;
  eqtune_status st = eqtune_model_create(&v, &m, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_ws_create(m, in->analysis, &ws, err);
  if (st == EQTUNE_OK) st = eqtune_envelope_compute(ws, &f, &value, &position, &n, err);
  if (st == EQTUNE_OK && b->frequency_Hz && n != b->count)
    st = eqtune_error_set(err, EQTUNE_EINVAL, "the band grids of the samples differ");
  if (st == EQTUNE_OK && !b->frequency_Hz) {
    b->count = n;
    b->frequency_Hz = malloc((n ? n : 1) * sizeof *f);
    b->curve = malloc((b->cases * BAND_CURVES * n + 1) * sizeof *b->curve);
    if (!b->frequency_Hz || !b->curve) st = eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory");
    else memcpy(b->frequency_Hz, f, n * sizeof *f);
  }
  if (st == EQTUNE_OK && env) memcpy(env, value, n * sizeof *value);
  eqtune_envelope_ws_destroy(ws);
  eqtune_model_destroy(m);
  return st;
}

/* Every case: the nominal envelope, then each sample's, and the quantiles at each frequency
 * (NumPy's linear ones, as the robust statistics are). */
static eqtune_status band_compute(const report_robust_input *in, band *b, eqtune_error *err) {
  const eqtune_robust_result *r = in->r;
  const size_t ns = r->samples, ne = in->cases[0].vehicle.equipment_count;
  eqtune_equipment *eq = malloc((ne + 1) * sizeof *eq);
  double *all = NULL, *col = malloc((ns + 1) * sizeof *col);
  eqtune_status st = eq && col ? EQTUNE_OK : eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory");
  b->cases = r->case_count;
  for (size_t c = 0; st == EQTUNE_OK && c < r->case_count; c++) {
    if (!b->frequency_Hz) st = envelope_sample(in, c, NULL, eq, b, NULL, err); /* the grid */
    if (st == EQTUNE_OK && !all && !(all = malloc((ns * b->count + 1) * sizeof *all)))
      st = eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory");
    if (st == EQTUNE_OK) st = envelope_sample(in, c, NULL, eq, b, band_curve(b, c, BAND_NOMINAL), err);
    for (size_t i = 0; st == EQTUNE_OK && i < ns; i++)
      st = envelope_sample(in, c, &r->factors[i * r->draw_count], eq, b, all + i * b->count, err);
    for (size_t j = 0; st == EQTUNE_OK && j < b->count; j++) {
      for (size_t i = 0; i < ns; i++) col[i] = all[i * b->count + j];
      eqt_sort_ascending(col, ns);
      band_curve(b, c, BAND_P05)[j] = eqtune_quantile_sorted(col, ns, 0.05);
      band_curve(b, c, BAND_P50)[j] = eqtune_quantile_sorted(col, ns, 0.5);
      band_curve(b, c, BAND_P95)[j] = eqtune_quantile_sorted(col, ns, 0.95);
    }
  }
  free(all);
  free(col);
  free(eq);
  return st;
}

static int band_csv(FILE *f, const report_robust_input *in, const band *b) {
  char num[40];
  fputs("case,frequency_Hz,p05,p50,p95,nominal\n", f);
  for (size_t c = 0; c < b->cases; c++)
    for (size_t j = 0; j < b->count; j++) {
      fputs(in->cases[c].name, f);
      format_number(num, sizeof num, b->frequency_Hz[j]);
      fprintf(f, ",%s", num);
      for (int k = 0; k < BAND_CURVES; k++) {
        format_number(num, sizeof num, band_curve(b, c, k)[j]);
        fprintf(f, ",%s", num);
      }
      fputc('\n', f);
    }
  return ferror(f) ? -1 : 0;
}

/* One panel: the frame of case c at `top`, its curves (x, y in data), the legend. */
static int panel(FILE *f, frame *fr, const char *xlabel, const char *ylabel, size_t ncurve,
                 const size_t *n, const double *const *x, const double *const *y,
                 const char *const *names, const char *const *colours, const char *const *dashes) {
  size_t total = 1;
  for (size_t s = 0; s < ncurve; s++) total += n[s];
  double *px = malloc(total * sizeof *px), *py = malloc(total * sizeof *py);
  obstacles o = {0};
  if (!px || !py) {
    free(px);
    free(py);
    return -1;
  }
  svg_axes(f, fr, xlabel, ylabel);
  for (size_t s = 0, at = 0; s < ncurve; at += n[s], s++) {
    double *xs = px + at, *ys = py + at;
    for (size_t i = 0; i < n[s]; i++) xs[i] = svg_px(fr, x[s][i]), ys[i] = svg_py(fr, y[s][i]);
    svg_polyline(f, n[s], xs, ys, colours[s], dashes[s]);
    if (o.nline < 4) o.lx[o.nline] = xs, o.ly[o.nline] = ys, o.ln[o.nline++] = n[s];
  }
  svg_legend(f, fr, &o, ncurve, names, colours);
  free(o.boxes);
  free(px);
  free(py);
  return 0;
}

enum { PANEL_H = 300, PANEL_GAP = 70, TOP = 58 };

static int band_svg(FILE *f, const report_robust_input *in, const band *b, const char *ylabel) {
  static const char *const names[] = {"p05 (dashed)", "p50", "p95 (dashed)", "nominal"};
  static const char *const colours[] = {COLOUR_BAND, COLOUR_BAND, COLOUR_BAND, COLOUR_NOMINAL};
  static const char *const dashes[] = {"4 3", NULL, "4 3", NULL};
  char heading[256];
  snprintf(heading, sizeof heading, "Envelope band over %zu scatter samples (p05, p50, p95) and nominal",
           in->r->samples);
  svg_open(f, 800, TOP + (int)b->cases * (PANEL_H + PANEL_GAP), heading, in->title);
  for (size_t c = 0; c < b->cases; c++) {
    frame fr = {.left = 90, .top = TOP + 24 + (double)c * (PANEL_H + PANEL_GAP), .width = 690,
                .height = PANEL_H - 24, .xlo = b->frequency_Hz[0], .xhi = b->frequency_Hz[b->count - 1]};
    fr.ylo = 0;
    fr.yhi = 0;
    for (int k = 0; k < BAND_CURVES; k++)
      for (size_t j = 0; j < b->count; j++)
        if (band_curve(b, c, k)[j] > fr.yhi) fr.yhi = band_curve(b, c, k)[j];
    svg_nice_range(&fr.xlo, &fr.xhi, 10, 0);
    svg_nice_range(&fr.ylo, &fr.yhi, 6, 1);
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-weight=\"bold\">case ", fr.left, fr.top - 8);
    svg_escape(f, in->cases[c].name);
    fputs("</text>\n", f);
    const double *x[BAND_CURVES], *y[BAND_CURVES];
    size_t n[BAND_CURVES];
    for (int k = 0; k < BAND_CURVES; k++) x[k] = b->frequency_Hz, y[k] = band_curve(b, c, k), n[k] = b->count;
    if (panel(f, &fr, "frequency f (Hz)", ylabel, BAND_CURVES, n, x, y, names, colours, dashes) != 0)
      return -1;
  }
  fputs("</svg>\n", f);
  return ferror(f) ? -1 : 0;
}

/* The empirical CDF of the optimised kind per case: the sorted sample values as a staircase,
 * (v_(i), i/n), and the case's robust value as a vertical line. */
static int ecdf_svg(FILE *f, const report_robust_input *in, const char *kind) {
  const eqtune_robust_result *r = in->r;
  const size_t n = r->samples, m = 2 * n + 2;
  double *x = malloc(m * sizeof *x), *y = malloc(m * sizeof *y);
  char heading[256], xlabel[160], label[200];
  int rc = x && y ? 0 : -1;
  snprintf(heading, sizeof heading, "Empirical CDF of %s over %zu scatter samples", kind, n);
  snprintf(xlabel, sizeof xlabel, "%s", kind);
  if (rc == 0) svg_open(f, 800, TOP + (int)r->case_count * (PANEL_H + PANEL_GAP), heading, in->title);
  for (size_t c = 0; rc == 0 && c < r->case_count; c++) {
    const eqtune_robust_case_result *cr = &r->cases[c];
    for (size_t i = 0; i < n; i++) x[i] = cr->values[i * EQTUNE_OBJECTIVE_COUNT + in->kind];
    eqt_sort_ascending(x, n);
    frame fr = {.left = 90, .top = TOP + 24 + (double)c * (PANEL_H + PANEL_GAP), .width = 690,
                .height = PANEL_H - 24, .xlo = x[0], .xhi = x[n - 1], .ylo = 0, .yhi = 1};
    const double robust = cr->robust[in->kind];
    if (robust < fr.xlo) fr.xlo = robust;
    if (robust > fr.xhi) fr.xhi = robust;
    svg_nice_range(&fr.xlo, &fr.xhi, 8, 1);
    for (size_t i = n; i-- > 0;) { /* staircase, built from the end so x stays in place */
      x[2 * i + 2] = x[i], y[2 * i + 2] = (double)(i + 1) / (double)n;
      x[2 * i + 1] = x[i], y[2 * i + 1] = (double)i / (double)n;
    }
    x[0] = fr.xlo, y[0] = 0;
    x[2 * n + 1] = fr.xhi, y[2 * n + 1] = 1;
    fprintf(f, "<text x=\"%.0f\" y=\"%.0f\" font-weight=\"bold\">case ", fr.left, fr.top - 8);
    svg_escape(f, in->cases[c].name);
    fputs("</text>\n", f);
    snprintf(label, sizeof label, "%s %s = %.6g", in->statistic, kind, robust);
    const double xr[2] = {robust, robust}, yr[2] = {0, 1};
    const double *xs[2] = {x, xr}, *ys[2] = {y, yr};
    const char *names[2] = {"ECDF of the samples", label};
    const char *colours[2] = {COLOUR_BAND, COLOUR_NOMINAL}, *dashes[2] = {NULL, "5 3"};
    const size_t ns[2] = {m, 2};
    if (panel(f, &fr, xlabel, "fraction of samples \xe2\x89\xa4 value", 2, ns, xs, ys, names, colours, dashes) != 0)
      rc = -1;
  }
  if (rc == 0) fputs("</svg>\n", f);
  free(x);
  free(y);
  return rc == 0 && !ferror(f) ? 0 : -1;
}

static int index_html(FILE *f, const report_robust_input *in, const char *kind) {
  const eqtune_robust_result *r = in->r;
  char num[64];
  fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>", f);
  svg_escape(f, in->title);
  fputs("</title>\n<style>\nbody{font-family:sans-serif;margin:1.5em auto;max-width:1000px;padding:0 1em;"
        "color:#222}\ntable{border-collapse:collapse}th,td{border:1px solid #ccc;padding:.2em .5em;"
        "text-align:left}td.num{text-align:right}\nfigure img{max-width:100%;height:auto;"
        "border:1px solid #ddd}figcaption{color:#555;font-size:.9em}\n</style>\n</head>\n<body>\n<h1>",
        f);
  svg_escape(f, in->title);
  fprintf(f, "</h1>\n<p>%zu operating case%s, %zu scatter samples, statistic %s, optimised kind "
          "<code>%s</code>.</p>\n<table>\n<thead><tr><th>case</th><th>nominal</th><th>%s</th></tr></thead>\n",
          r->case_count, r->case_count == 1 ? "" : "s", r->samples, in->statistic, kind, in->statistic);
  for (size_t c = 0; c < r->case_count; c++) {
    fputs("<tr><td>", f);
    svg_escape(f, in->cases[c].name);
    report_num_text(num, sizeof num, r->cases[c].nominal[in->kind]);
    fprintf(f, "</td><td class=\"num\">%s</td>", num);
    report_num_text(num, sizeof num, r->cases[c].robust[in->kind]);
    fprintf(f, "<td class=\"num\">%s</td></tr>\n", num);
  }
  report_num_text(num, sizeof num, r->value);
  fprintf(f, "</table>\n<p>value = %s</p>\n", num);
  fprintf(f, "<figure><img src=\"band.svg\" alt=\"envelope band\"><figcaption>The envelope E(f) over the "
          "analysis band per case: the 5 %%, 50 %% and 95 %% quantiles over the samples at each "
          "frequency (dashed: p05 and p95) and the nominal envelope (band.csv).</figcaption></figure>\n"
          "<figure><img src=\"ecdf.svg\" alt=\"ECDF\"><figcaption>The empirical CDF of %s over the "
          "samples per case, the robust value (%s) marked.</figcaption></figure>\n", kind, in->statistic);
  fputs("<h2>Files</h2>\n<ul>\n<li><a href=\"result.json\">result.json</a>: the command's JSON document</li>\n"
        "<li><a href=\"band.csv\">band.csv</a>: case, frequency_Hz, p05, p50, p95, nominal</li>\n"
        "<li><a href=\"band.svg\">band.svg</a>, <a href=\"ecdf.svg\">ecdf.svg</a>: the plots</li>\n"
        "</ul>\n</body>\n</html>\n", f);
  return ferror(f) ? -1 : 0;
}

enum { NDOC = 5 };

/* Document d into a memory buffer: 0, or -1 (out of memory). */
static int build_doc(int d, const report_robust_input *in, const band *b, char **buf, size_t *len) {
  FILE *f = open_memstream(buf, len);
  if (!f) return -1;
  const char *kind = eqtune_objective_kind_name(in->kind);
  char ylabel[160];
  const char *q = eqtune_quantity_name(in->analysis->quantity), *u = eqtune_quantity_unit(in->analysis->quantity);
  snprintf(ylabel, sizeof ylabel, "envelope E(f), %s (%s)", q ? q : "response", u ? u : "m/m");
  int bad = d == 0   ? (fputs(in->json, f) < 0 ? -1 : 0)
            : d == 1 ? band_csv(f, in, b)
            : d == 2 ? band_svg(f, in, b, ylabel)
            : d == 3 ? ecdf_svg(f, in, kind)
                     : index_html(f, in, kind);
  if (ferror(f)) bad = -1;
  if (fclose(f) != 0) bad = -1;
  return bad;
}

int report_robust_write(const char *dir, const report_robust_input *in, char *msg, size_t msg_size,
                        int *dir_failed) {
  static const char *const names[NDOC] = {"result.json", "band.csv", "band.svg", "ecdf.svg", "index.html"};
  char *bufs[NDOC] = {0};
  size_t lens[NDOC] = {0};
  band b = {0};
  eqtune_error err;
  eqtune_error_clear(&err);
  int rc = -1;
  *dir_failed = 0;
  if (!dir || !dir[0]) {
    report_msg(msg, msg_size, "report: found an empty directory name, expected a path");
    *dir_failed = 1;
    return -1;
  }
  if (band_compute(in, &b, &err) != EQTUNE_OK) {
    report_msg(msg, msg_size, "%s: the envelope band: %s", dir, err.msg);
    goto done;
  }
  for (int d = 0; d < NDOC; d++)
    if (build_doc(d, in, &b, &bufs[d], &lens[d]) != 0) {
      report_msg(msg, msg_size, "%s: cannot build %s: out of memory", dir, names[d]);
      goto done;
    }
  if (report_write_files(dir, NDOC, names, bufs, lens, msg, msg_size) != 0) {
    *dir_failed = 1;
    goto done;
  }
  rc = 0;
done:
  for (int d = 0; d < NDOC; d++) free(bufs[d]);
  free(b.frequency_Hz);
  free(b.curve);
  return rc;
}
