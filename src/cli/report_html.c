/* index.html of --report DIR: one page with inline CSS and no script, nothing from the network:
 * the problem summary, the before/after comparison, the plots (the SVG files beside it, walked
 * from report_plots), the command's result as tables and the list of files. */
#include "cli/report_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "eqtune/version.h"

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
void report_num_text(char *buf, size_t size, double v) {
  if (!isfinite(v)) snprintf(buf, size, "\xe2\x80\x94");
  else if (v == floor(v) && fabs(v) < 1e12) snprintf(buf, size, "%.0f", v);
  else snprintf(buf, size, "%.6g", v);
}

/* <tr><th>label</th><td>before</td><td>after</td></tr>, the after cell marked when it differs. */
static void row2(FILE *f, const char *label, const char *before, const char *after) {
  fputs("<tr><th>", f);
  svg_escape(f, label);
  fputs("</th><td class=\"num\">", f);
  svg_escape(f, before);
  fprintf(f, "</td><td class=\"num%s\">", strcmp(before, after) ? " changed" : "");
  svg_escape(f, after);
  fputs("</td></tr>\n", f);
}

static void row2_num(FILE *f, const char *label, double before, double after) {
  char b[64], a[64];
  report_num_text(b, sizeof b, before);
  report_num_text(a, sizeof a, after);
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

static void html_analysis(FILE *f, const report_context *r) {
  const report_input *in = r->in;
  const eqtune_analysis *an = in->analysis;
  const eqtune_constraint_spec *cs = in->constraints;
  fputs("<table class=\"kv\">\n<thead><tr><th colspan=\"2\">analysis</th></tr></thead>\n", f);
  fprintf(f, "<tr><th>band (Hz)</th><td>%.6g to %.6g</td></tr>\n", an->band_Hz[0], an->band_Hz[1]);
  fprintf(f, "<tr><th>frequency step (Hz)</th><td>%.6g</td></tr>\n", an->step_Hz);
  fprintf(f, "<tr><th>response points every (m)</th><td>%.6g</td></tr>\n", an->response_step_m);
  fputs("<tr><th>quantity</th><td>", f);
  svg_escape(f, r->quantity_label);
  fprintf(f, " per unit track displacement (%s)</td></tr>\n", r->quantity_unit);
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
    const eqtune_equipment *e = &a->equipment[i], *o = report_find_unit(b, e->name);
    if (!o) o = e;
    char s[2][64];
    fputs("<tr><th>", f);
    svg_escape(f, e->name);
    fputs("</th>", f);
    report_num_text(s[0], sizeof s[0], e->mass_kg);
    fprintf(f, "<td class=\"num%s\">%s</td>", o->mass_kg != e->mass_kg ? " changed" : "", s[0]);
    report_num_text(s[0], sizeof s[0], e->length_m);
    fprintf(f, "<td class=\"num\">%s</td>", s[0]);
    report_num_text(s[0], sizeof s[0], o->position_m);
    report_num_text(s[1], sizeof s[1], e->position_m);
    fprintf(f, "<td class=\"num\">%s</td><td class=\"num%s\">%s</td>", s[0],
            strcmp(s[0], s[1]) ? " changed" : "", s[1]);
    const char *mb = eqtune_mount_name(o->mount), *ma = eqtune_mount_name(e->mount);
    fprintf(f, "<td>%s</td><td%s>%s</td>", mb ? mb : "?", o->mount != e->mount ? " class=\"changed\"" : "",
            ma ? ma : "?");
    if (o->mount == EQTUNE_MOUNT_ELASTIC) report_num_text(s[0], sizeof s[0], eqtune_equipment_mount_values(o).frequency_Hz);
    else snprintf(s[0], sizeof s[0], "\xe2\x80\x94");
    if (e->mount == EQTUNE_MOUNT_ELASTIC) report_num_text(s[1], sizeof s[1], eqtune_equipment_mount_values(e).frequency_Hz);
    else snprintf(s[1], sizeof s[1], "\xe2\x80\x94");
    fprintf(f, "<td class=\"num\">%s</td><td class=\"num%s\">%s</td>", s[0],
            strcmp(s[0], s[1]) ? " changed" : "", s[1]);
    if (e->mount == EQTUNE_MOUNT_ELASTIC) report_num_text(s[0], sizeof s[0], eqtune_equipment_mount_values(e).damping_ratio);
    else snprintf(s[0], sizeof s[0], "\xe2\x80\x94");
    fprintf(f, "<td class=\"num\">%s</td></tr>\n", s[0]);
  }
  fputs("</tbody></table></div>\n", f);
}

/* One row of the comparison: before, after, the change, and the change in percent (heights). */
static void compare_row(FILE *f, const char *label, int has_b, double b, int has_a, double a,
                        int percent) {
  char sb[64], sa[64];
  report_num_text(sb, sizeof sb, has_b ? b : NAN);
  report_num_text(sa, sizeof sa, has_a ? a : NAN);
  fputs("<tr><th>", f);
  svg_escape(f, label);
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

static void html_comparison(FILE *f, const report_context *r) {
  const curves *c = r->c;
  const eqtune_envelope_summary *b = &c->before.result, *a = &c->after.result;
  const char *u = r->quantity_unit;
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

/* The page's head, its heading and the navigation. */
static void index_head(FILE *f, const report_context *r, const char *cmd) {
  const report_names *nm = r->nm;
  const char *title = r->title;
  fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>", f);
  svg_escape(f, title);
  fprintf(f, "</title>\n<style>\n%s</style>\n</head>\n<body>\n<header>\n<h1>eqtune %s: ", INDEX_CSS, cmd);
  svg_escape(f, nm->vehicle);
  fputs("</h1>\n<p class=\"cmd\"><code>", f);
  svg_escape(f, title);
  fprintf(f, "</code> &middot; eqtune %s</p>\n</header>\n", eqtune_version());
  fputs("<nav><a href=\"#problem\">Problem</a><a href=\"#comparison\">Before and after</a>"
        "<a href=\"#plots\">Plots</a><a href=\"#result\">Result</a><a href=\"#files\">Files</a></nav>\n",
        f);
}

/* The problem: what before and after are, the vehicle, the analysis and the equipment. */
static void index_problem(FILE *f, const report_context *r, const char *cmd) {
  const report_input *in = r->in;
  const report_names *nm = r->nm;
  fputs("<section id=\"problem\">\n<h2>Problem</h2>\n<p>Problem file: <code>", f);
  svg_escape(f, nm->problem[0] ? nm->problem : "?");
  fputs("</code>. <span class=\"before\">Before</span>: the vehicle as given; "
        "<span class=\"after\">after</span>: ", f);
  if (strcmp(cmd, "whatif") == 0) fputs("with the <code>--set</code> changes", f);
  else if (strcmp(cmd, "pareto") == 0 && in->pareto_chosen && in->pareto_chosen == in->pareto_knee)
    fprintf(f, "the knee of the front, design %zu (the design nearest the ideal point in objectives "
               "normalised by their range on the front; <code>--design N</code> picks another)",
            in->pareto_chosen);
  else if (strcmp(cmd, "pareto") == 0 && in->pareto_chosen)
    fprintf(f, "design %zu of the front (<code>--design %zu</code>; the knee is design %zu)",
            in->pareto_chosen, in->pareto_chosen, in->pareto_knee);
  else if (strcmp(cmd, "pareto") == 0) fputs("design 1 of the front", f);
  else fputs("the proposed design", f);
  fputs(". Changed values are highlighted.</p>\n<div class=\"cols\">\n", f);
  html_vehicle(f, in);
  html_analysis(f, r);
  fputs("</div>\n<h3>Equipment</h3>\n", f);
  html_equipment(f, in);
  fputs("</section>\n", f);
}

static void index_comparison(FILE *f, const report_context *r) {
  const report_input *in = r->in;
  fputs("<section id=\"comparison\">\n<h2>Before and after</h2>\n", f);
  if (in->after == in->before) fputs("<p>No change proposed: before and after are the same vehicle.</p>\n", f);
  html_comparison(f, r);
  fputs("<p>Envelope: the largest response over the response points at each frequency; peak1 and "
        "peak2 are its two most prominent peaks (peak1 the lower in frequency). A negative change "
        "of a height is an improvement.</p>\n</section>\n", f);
}

int report_index_html(FILE *f, const report_context *r) {
  const char *cmd = r->nm->command[0] ? r->nm->command : "report";
  index_head(f, r, cmd);
  index_problem(f, r, cmd);
  index_comparison(f, r);

  fputs("<section id=\"plots\">\n<h2>Plots</h2>\n", f);
  for (size_t p = 0; p < report_plot_count; p++)
    if (report_plot_wanted(&report_plots[p], r->in)) report_plots[p].figure(f, r);
  fputs("</section>\n", f);

  fprintf(f, "<section id=\"result\">\n<h2>Result of eqtune %s</h2>\n", cmd);
  if (report_result_html(f, r)) return -1;
  fputs("</section>\n", f);

  fputs("<section id=\"files\">\n<h2>Files</h2>\n<ul>\n"
        "<li><a href=\"result.json\">result.json</a>: the command's JSON document</li>\n"
        "<li><a href=\"envelope.csv\">envelope.csv</a>: the envelopes before and after</li>\n<li>", f);
  const char *sep = "";
  for (size_t p = 0; p < report_plot_count; p++)
    if (report_plot_wanted(&report_plots[p], r->in)) {
      fprintf(f, "%s<a href=\"%s\">%s</a>", sep, report_plots[p].file, report_plots[p].file);
      sep = ", ";
    }
  fputs(": the plots</li>\n</ul>\n</section>\n</body>\n</html>\n", f);
  return 0;
}
