/* eqtune peaks (interface spec §3): the envelope's peaks, peak1/peak2 and envelope_max. */
#define _POSIX_C_SOURCE 200809L
#include <stddef.h>
#include <stdlib.h>

#include "cli/record.h"
#include "cli/session.h"

static const cli_option AT = {
    "at", 1, option_text, offsetof(cli_options, at), 0, 0, NULL,
    "  --at X,...             the envelope over these positions (m) only, instead of every\n"
    "                         analysis.response_step_m; one position gives the peaks of that\n"
    "                         point's own response curve\n"};

static const cli_option *const OPTIONS[] = {&AT, NULL};
const command_info peaks_info = {
    "peaks", "[--at X,...] [options]",
    "Peaks of the envelope inside the band, each refined to 1e-4 Hz or better, with its\n"
    "topographic prominence; peak1 and peak2 (the two most prominent, by frequency) and\n"
    "envelope_max (the maximum over the closed band).",
    OPTIONS, ""};

int cmd_peaks(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &peaks_info, NULL);
  if (rc >= 0) return rc;
  output o = {0};
  eqtune_error err;
  eqtune_envelope_summary r;
  const eqtune_peak *peaks;
  eqtune_envelope_ws *ws = s.ws;
  double *at = NULL;
  size_t n_at = 0;
  s.progress.what = "envelope, frequency";
  if (s.opt.at) {
    /* the envelope over the given points only */
    if ((rc = parse_list("peaks", "--at", s.opt.at, 0.0, s.problem->vehicle.body.length_m,
                         "positions on the body in m", &at, &n_at)) != 0)
      goto done;
    eqtune_envelope_ws *w = NULL;
    if (eqtune_envelope_ws_create_at(s.model, &s.problem->analysis, n_at, at, &w, &err) != EQTUNE_OK) {
      error_msg("%s: %s", s.opt.problem, err.msg);
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
    eqtune_envelope_ws_destroy(s.ws);
    s.ws = ws = w;
  }
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_envelope_summarize(ws, &r, &peaks, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  char warnings[8][WARNING_SIZE];
  /* the objective of the optimize section, if any: no band-edge warning for a comfort one */
  eqtune_objective_spec objective = {.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX};
  if (s.problem->optimize.present) eqtune_objective_kind_from_name(s.problem->optimize.objective, &objective.kind);
  band_edge_finding edge;
  band_edge_find(s.model, ws, &s.problem->analysis, &r, &edge);
  const size_t nw = envelope_warnings(&s.problem->analysis, &r, peaks, &edge, &objective, warnings, 8);
  if (s.opt.format == FORMAT_JSON) {
    json_writer w;
    json_init(&w, &o);
    json_begin_object(&w);
    json_key(&w, "peaks");
    json_begin_array(&w);
    for (size_t i = 0; i < r.peak_count; i++) json_write_peak(&w, &peaks[i]);
    json_end_array(&w);
    json_write_peak_pair(&w, &r);
    json_key_number(&w, "envelope_max", r.envelope_max);
    /* which scan produced the peaks, and how many envelope evaluations it took */
    json_key_string(&w, "scan", eqtune_scan_name(s.problem->analysis.scan));
    json_key_integer(&w, "evaluations", (long long)r.evaluations);
    json_write_warnings(&w, nw, warnings);
    json_end_object(&w);
    json_finish(&w);
  } else {
    const eqtune_analysis *an = &s.problem->analysis;
    const int csv = s.opt.format == FORMAT_CSV;
    static const record_column cols[] = {{"label", NULL, 1, 6},
                                         {"frequency_Hz", "%.4f", 0, 12},
                                         {"value", "%.6e", 0, 14},
                                         {"position_m", "%.3f", 0, 10},
                                         {"prominence", "%.6e", 0, 14}};
    if (!csv)
      fprintf(o.mem, "# envelope peaks of the %s, band %g-%g Hz (%s scan, %zu evaluations)\n",
              eqtune_quantity_name(an->quantity), an->band_Hz[0], an->band_Hz[1],
              eqtune_scan_name(an->scan), r.evaluations);
    record_table t;
    record_begin(&t, &o, s.opt.format, 5, cols, 0);
    for (size_t i = 0; i < r.peak_count; i++) {
      record_text(&t, peak_label(&r, &peaks[i]));
      record_number(&t, peaks[i].frequency_Hz);
      record_number(&t, peaks[i].value);
      record_number(&t, peaks[i].position_m);
      record_number(&t, peaks[i].prominence);
      record_end_row(&t);
    }
    if (csv) { /* the maximum as a last record (spec: envelope_max) */
      record_text(&t, "envelope_max");
      record_number(&t, r.envelope_max_frequency_Hz);
      record_number(&t, r.envelope_max);
      record_number(&t, r.envelope_max_position_m);
      record_end_row(&t);
    }
    record_end(&t);
    if (!csv) {
      if (r.peak_count == 0) fputs("(no peak inside the band)\n", o.mem);
      fprintf(o.mem, "envelope_max = %.6e [%s] at %.4f Hz, x = %.3f m\n", r.envelope_max,
              eqtune_quantity_unit(an->quantity), r.envelope_max_frequency_Hz, r.envelope_max_position_m);
    }
  }
  rc = finish(&s, &o);
  if (rc == EXIT_OK) print_warnings(s.opt.problem, nw, warnings);
done:
  free(at);
  session_end(&s);
  return rc;
}
