/* eqtune comfort (interface spec §4): ride-comfort indices under track irregularity at every
 * response point and speed, their worst seats, and the worst over speeds.
 *
 * The command connects the track spectrum (track.h) to the comfort indices (comfort.h), which
 * are peers in the module order. `--speeds V,...` is the same as
 * `--set comfort.speeds_kmh=[V,...]` (given last, so it wins over an earlier --set).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/record.h"
#include "cli/report.h"
#include "cli/session.h"
#include "eqtune/comfort.h"
#include "eqtune/optimizer.h"
#include "eqtune/track.h"

#define NI EQTUNE_COMFORT_INDEX_COUNT

/* --speeds V,...: the same as --set comfort.speeds_kmh=[V,...], applied after every --set so
 * that it wins over an earlier one */
static int option_speeds(const cli_option *opt, const char *command, const char *value, cli_options *o) {
  double *v = NULL;
  size_t count = 0;
  const int rc = parse_list(command, "--speeds", value, 1e-3, 1e4, "speeds in km/h", &v, &count);
  free(v);
  if (rc != 0) return rc;
  const size_t len = strlen(value) + 32;
  char *set = malloc(len);
  if (!set) {
    error_msg("out of memory");
    return EXIT_FAILURE_OTHER;
  }
  snprintf(set, len, "comfort.speeds_kmh=[%s]", value);
  free(*(char **)(void *)((char *)o + opt->field));
  *(char **)(void *)((char *)o + opt->field) = set;
  return 0;
}

static const cli_option SPEEDS = {
    "speeds", 1, option_speeds, offsetof(cli_options, implied_set), 0, 0, NULL,
    "  --speeds V,...         running speeds in km/h (default comfort.speeds_kmh, else\n"
    "                         excitation.speed_kmh)\n"};

static const cli_option REPORT = {
    "report", 1, option_path, offsetof(cli_options, report_dir), 0, 0, "directory name",
    "  --report DIR           also write comfort.json, comfort.csv, an SVG of each index along\n"
    "                         the body at every speed and the track spectrum (spectrum.svg)\n"};

static const cli_option *const OPTIONS[] = {&SPEEDS, &REPORT, NULL};
const command_info comfort_info = {
    "comfort", "[--speeds V,...] [options]",
    "Ride comfort under the track irregularity of the `track` section: at every comfort\n"
    "point and running speed the body's acceleration rms, the EN 12299 W_b and ISO 2631-1\n"
    "W_k weighted rms (m/s^2) and Sperling's Wz, over comfort.band_Hz (default 0.5-40 Hz),\n"
    "with the wheelset delays at each speed; per speed the worst seat of each index and the\n"
    "value at the body centre L/2, and the worst over speeds. The points: comfort.points =\n"
    "\"en12299\" (the floor over each bogie centre and at L/2), comfort.points_m = [...], or\n"
    "the analysis' response points (default; within comfort.passenger_area_m = [a, b] if\n"
    "given). Each elastic unit's mount stroke (3 sigma, mm) per speed and its static\n"
    "deflection. Formulas: docs/comfort.md, docs/constraints.md.",
    OPTIONS, ""};

static void write_json(output *o, const char *spectrum, const eqtune_comfort_result *r,
                       const eqtune_vehicle *v);
static void write_csv(output *o, const eqtune_comfort_result *r);

/* --report DIR: the documents of the command, each index along the body with one
 * curve per speed (up to four speeds per plot), and the spectrum as log10 S_n over log10 n
 * within its support. Written whole or not at all (report_write_files). */
static int write_report(const char *dir, const char *problem, const char *spectrum,
                        const eqtune_track *track, const eqtune_comfort_result *r,
                        const eqtune_vehicle *v) {
  enum { NDOC = 2 + NI + 1 };
  const char *names[NDOC] = {"comfort.json", "comfort.csv", "a_rms_m_s2.svg", "wb_rms_m_s2.svg",
                             "wk_rms_m_s2.svg", "sperling_wz.svg", "spectrum.svg"};
  char *bufs[NDOC] = {0};
  size_t lens[NDOC] = {0};
  int rc = -1;
  char msg[512], heading[512], labels[4][48];
  const char *label_ptr[4];
  const size_t ns = r->speed_count < 4 ? r->speed_count : 4;
  double *y = malloc((r->point_count ? r->point_count : 1) * 4 * sizeof *y);
  if (!y) goto done;
  for (size_t s = 0; s < ns; s++) {
    snprintf(labels[s], sizeof labels[s], "%g km/h", r->speeds_kmh[s]);
    label_ptr[s] = labels[s];
  }
  for (int d = 0; d < NDOC; d++) {
    output o = {0};
    if (output_open(&o) != 0) goto done;
    if (d == 0) write_json(&o, spectrum, r, v);
    else if (d == 1) write_csv(&o, r);
    else if (d < 2 + NI) {
      const eqtune_comfort_index i = (eqtune_comfort_index)(d - 2);
      for (size_t s = 0; s < ns; s++)
        for (size_t k = 0; k < r->point_count; k++)
          y[s * r->point_count + k] = eqtune_comfort_value(r, s, i, k);
      snprintf(heading, sizeof heading, "%s along the body, track %s",
               eqtune_comfort_index_name(i), spectrum);
      const report_plot p = {heading, problem, "position along the body x (m)",
                             i == EQTUNE_COMFORT_SPERLING ? "Sperling Wz (-)"
                             : i == EQTUNE_COMFORT_A_RMS  ? "rms acceleration (m/s^2)"
                                                          : "weighted rms acceleration (m/s^2)",
                             ns, r->point_count, label_ptr, r->points_m, y};
      if (report_plot_svg(o.mem, &p) != 0) { output_discard(&o); goto done; }
    } else {
      enum { NS = 200 };
      double n_lohi[2], xs[NS], ys[NS];
      eqtune_track_support_n_per_m(track, n_lohi);
      const double lo = log10(n_lohi[0] > 0 ? n_lohi[0] : 1e-3);
      const double hi = log10(isfinite(n_lohi[1]) && n_lohi[1] > n_lohi[0] ? n_lohi[1] : 10.0);
      for (int k = 0; k < NS; k++) {
        const double ln = lo + (hi - lo) * k / (NS - 1);
        const double S = eqtune_track_psd(track, pow(10.0, ln));
        xs[k] = ln;
        ys[k] = S > 0 ? log10(S) : NAN;
      }
      const char *one[1] = {spectrum};
      snprintf(heading, sizeof heading, "Track spectrum %s (vertical, one-sided)", spectrum);
      const report_plot p = {heading, problem, "log10 spatial frequency n (cycle/m)",
                             "log10 S_n (m^2/(cycle/m))", 1, NS, one, xs, ys};
      if (report_plot_svg(o.mem, &p) != 0) { output_discard(&o); goto done; }
    }
    fflush(o.mem);
    if (ferror(o.mem) || fclose(o.mem) != 0) { o.mem = NULL; output_discard(&o); goto done; }
    o.mem = NULL;
    bufs[d] = o.buf;
    lens[d] = o.len;
  }
  if (report_write_files(dir, NDOC, names, bufs, lens, msg, sizeof msg) != 0) {
    error_msg("%s", msg);
    goto done;
  }
  rc = 0;
done:
  if (rc != 0 && !y) error_msg("out of memory");
  for (int d = 0; d < NDOC; d++) free(bufs[d]);
  free(y);
  return rc;
}

/* argv without --speeds, plus "--set comfort.speeds_kmh=[...]" when it was given. Returns -1
 * to go on, else the exit status. */
/* 1 if the vehicle has an elastic unit: then the outputs list the mounts (spec §5). */
static int has_mounts(const eqtune_vehicle *v) {
  for (size_t j = 0; j < v->equipment_count; j++)
    if (v->equipment[j].mount == EQTUNE_MOUNT_ELASTIC) return 1;
  return 0;
}

/* The 3σ stroke of unit u at speed s, mm (spec §5: 3 · sqrt(∫ |H_u − H(x_u)|² S_t df)). */
static double stroke_mm(const eqtune_comfort_result *r, size_t s, size_t u) {
  return 3000.0 * r->stroke_rms_m[s * r->unit_count + u];
}

/* "mounts": each elastic unit's static deflection and its stroke at every speed. */
static void write_json_mounts(json_writer *w, const eqtune_comfort_result *r,
                              const eqtune_vehicle *v) {
  json_key(w, "mounts");
  json_begin_array_lines(w);
  for (size_t u = 0; u < v->equipment_count && u < r->unit_count; u++) {
    const eqtune_equipment *e = &v->equipment[u];
    if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
    json_begin_object(w);
    json_key_string(w, "name", e->name);
    json_key_number(w, "frequency_Hz", e->frequency_Hz);
    json_key_number(w, "static_deflection_mm", eqtune_static_deflection_mm(e->frequency_Hz));
    json_key(w, "stroke_mm");
    json_begin_array(w);
    for (size_t s = 0; s < r->speed_count; s++) json_number(w, stroke_mm(r, s, u));
    json_end_array(w);
    json_end_object(w);
  }
  json_end_array(w);
}

static void write_json(output *o, const char *spectrum, const eqtune_comfort_result *r,
                       const eqtune_vehicle *v) {
  json_writer w;
  json_init(&w, o);
  json_begin_object(&w);
  json_key_string(&w, "spectrum", spectrum);
  json_key(&w, "points_m");
  json_numbers(&w, r->point_count, r->points_m, 1);
  json_key(&w, "results");
  json_begin_array_lines(&w);
  for (size_t s = 0; s < r->speed_count; s++) {
    json_begin_object(&w);
    json_key_number(&w, "speed_kmh", r->speeds_kmh[s]);
    for (int i = 0; i < NI; i++) {
      json_key(&w, eqtune_comfort_index_name((eqtune_comfort_index)i));
      json_numbers(&w, r->point_count, r->values + (s * NI + (size_t)i) * r->point_count, 1);
    }
    json_key(&w, "worst");
    json_begin_object(&w);
    for (int i = 0; i < NI; i++) {
      const eqtune_comfort_worst *x = &r->per_speed[s * NI + (size_t)i];
      json_key(&w, eqtune_comfort_index_name((eqtune_comfort_index)i));
      json_begin_object(&w);
      json_key_number(&w, "value", x->value);
      json_key_number(&w, "position_m", x->position_m);
      json_end_object(&w);
    }
    json_end_object(&w);
    json_end_object(&w);
  }
  json_end_array(&w);
  json_key(&w, "worst");
  json_begin_object(&w);
  for (int i = 0; i < NI; i++) {
    json_key(&w, eqtune_comfort_index_name((eqtune_comfort_index)i));
    json_begin_object(&w);
    json_key_number(&w, "value", r->worst[i].value);
    json_key_number(&w, "position_m", r->worst[i].position_m);
    json_key_number(&w, "speed_kmh", r->worst[i].speed_kmh);
    json_end_object(&w);
  }
  json_end_object(&w);
  if (has_mounts(v)) write_json_mounts(&w, r, v);
  json_end_object(&w);
  json_finish(&w);
}

/* CSV: one row per speed and point. */
static void write_csv(output *o, const eqtune_comfort_result *r) {
  static const record_column cols[] = {{"speed_kmh", NULL, 0, 0}, {"x_m", NULL, 0, 0},
                                       {"a_rms_m_s2", NULL, 0, 0}, {"wb_rms_m_s2", NULL, 0, 0},
                                       {"wk_rms_m_s2", NULL, 0, 0}, {"sperling_wz", NULL, 0, 0}};
  record_table t;
  record_begin(&t, o, FORMAT_CSV, 6, cols, 1);
  for (size_t s = 0; s < r->speed_count; s++)
    for (size_t k = 0; k < r->point_count; k++) {
      record_number(&t, r->speeds_kmh[s]);
      record_number(&t, r->points_m[k]);
      for (int i = 0; i < NI; i++) record_number(&t, eqtune_comfort_value(r, s, (eqtune_comfort_index)i, k));
      record_end_row(&t);
    }
  record_end(&t);
}

/* A verdict where a standard gives one (only in the table, for people):
 *  - Sperling Wz, ride quality: 1 very good, 2 good, 3 satisfactory, 4 acceptable for running,
 *    4.5 not acceptable, 5 dangerous (Sperling; as in UIC 513 background and GB 5599), split at
 *    the midpoints between the grades;
 *  - W_k rms, ISO 2631-1:1997 Annex C.2.3 comfort reactions: < 0.315 m/s² not uncomfortable,
 *    0.315-0.63 a little, 0.5-1 fairly, 0.8-1.6 uncomfortable, 1.25-2.5 very, > 2 extremely
 *    (overlapping bands: the lower grade until the next band's midpoint);
 *  - a_rms and W_b rms: none (EN 12299's comfort indices are statistics over 5 minutes of
 *    running, not one spectral rms). */
static const char *verdict(eqtune_comfort_index i, double v) {
  if (i == EQTUNE_COMFORT_SPERLING)
    return v < 1.5 ? "very good" : v < 2.5 ? "good" : v < 3.5 ? "satisfactory"
         : v < 4.25 ? "acceptable" : v < 4.75 ? "not acceptable" : "dangerous";
  if (i == EQTUNE_COMFORT_WK_RMS)
    return v < 0.315 ? "not uncomfortable" : v < 0.5 ? "a little uncomfortable"
         : v < 0.9 ? "fairly uncomfortable" : v < 1.4 ? "uncomfortable"
         : v < 2.25 ? "very uncomfortable" : "extremely uncomfortable";
  return "";
}

/* The mounts for people: per speed each elastic unit's 3σ stroke, and its static sag. */
static void write_table_mounts(output *o, const eqtune_comfort_result *r, const eqtune_vehicle *v) {
  static const record_column cols[] = {{"speed_kmh", "%.1f", 0, 9}, {"unit", NULL, 1, 12},
                                       {"frequency_Hz", "%.4f", 0, 12},
                                       {"stroke_3sigma_mm", "%.6e", 0, 16},
                                       {"static_deflection_mm", "%.6e", 0, 20}};
  fputs("# mounts: relative displacement unit - body (3 sigma) and static sag\n", o->mem);
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 5, cols, 0);
  for (size_t s = 0; s < r->speed_count; s++)
    for (size_t u = 0; u < v->equipment_count && u < r->unit_count; u++) {
      const eqtune_equipment *e = &v->equipment[u];
      if (e->mount != EQTUNE_MOUNT_ELASTIC) continue;
      record_number(&t, r->speeds_kmh[s]);
      record_text(&t, e->name);
      record_number(&t, e->frequency_Hz);
      record_number(&t, stroke_mm(r, s, u));
      record_number(&t, eqtune_static_deflection_mm(e->frequency_Hz));
      record_end_row(&t);
    }
  record_end(&t);
}

/* Table for people: per speed the worst seat of each index and the value at the body centre
 * L/2 (centre[s * NI + i]), with a verdict where a standard gives one; then the worst over
 * speeds. */
static void write_table(output *o, const char *spectrum, double length_m,
                        const eqtune_comfort_result *r, const double *centre,
                        const eqtune_vehicle *v) {
  static const record_column cols[] = {{"speed_kmh", "%.1f", 0, 9}, {"index", NULL, 1, 12},
                                       {"worst", "%.6e", 0, 12},  {"x_m", "%.3f", 0, 8},
                                       {"centre", "%.6e", 0, 12}, {"verdict (worst)", NULL, 1, 0}};
  fprintf(o->mem, "# ride comfort, track spectrum %s; centre = x %.3f m\n", spectrum,
          0.5 * length_m);
  record_table t;
  record_begin(&t, o, FORMAT_TABLE, 6, cols, 0);
  for (size_t s = 0; s < r->speed_count; s++)
    for (int i = 0; i < NI; i++) {
      const eqtune_comfort_worst *x = &r->per_speed[s * NI + (size_t)i];
      record_number(&t, r->speeds_kmh[s]);
      record_text(&t, eqtune_comfort_index_name((eqtune_comfort_index)i));
      record_number(&t, x->value);
      record_number(&t, x->position_m);
      record_number(&t, centre[s * NI + (size_t)i]);
      record_text(&t, verdict((eqtune_comfort_index)i, x->value));
      record_end_row(&t);
    }
  record_end(&t);
  fputs("# worst over speeds\n", o->mem);
  static const record_column wcols[] = {{"index", NULL, 1, 12}, {"worst", "%.6e", 0, 12},
                                        {"x_m", "%.3f", 0, 8}, {"speed_kmh", "%.1f", 0, 9},
                                        {"verdict", NULL, 1, 0}};
  record_begin(&t, o, FORMAT_TABLE, 5, wcols, 0);
  for (int i = 0; i < NI; i++) {
    record_text(&t, eqtune_comfort_index_name((eqtune_comfort_index)i));
    record_number(&t, r->worst[i].value);
    record_number(&t, r->worst[i].position_m);
    record_number(&t, r->worst[i].speed_kmh);
    record_text(&t, verdict((eqtune_comfort_index)i, r->worst[i].value));
    record_end_row(&t);
  }
  record_end(&t);
  if (has_mounts(v)) write_table_mounts(o, r, v);
}

int cmd_comfort(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &comfort_info, NULL);
  if (rc >= 0) return rc;
  output o = {0};
  eqtune_error err;
  eqtune_issue is;
  eqtune_track *track = NULL;
  eqtune_comfort_ws *ws = NULL, *ws_centre = NULL;
  double *x = NULL, *breaks = NULL, *centre = NULL;
  const eqtune_problem *p = s.problem;
  /* §4: a comfort command needs a track and a speed (exit 2) */
  if (!p->has_track) {
    error_msg("%s: track: found nothing, expected a section track = { spectrum = \"german_low\"; } "
              "for the comfort command",
              s.opt.problem);
    rc = EXIT_USAGE;
    goto done;
  }
  if (!eqtune_comfort_check(&p->comfort, &p->vehicle.excitation, &is)) {
    error_msg("%s: %s: found %s, expected %s", s.opt.problem, is.key, is.found, is.expected);
    rc = EXIT_USAGE;
    goto done;
  }
  const double L = p->vehicle.body.length_m;
  /* the comfort points: the analysis' response points, or the seats (comfort.points) */
  const size_t np = eqtune_comfort_points(&p->comfort, &p->vehicle, p->analysis.response_step_m, NULL);
  double support[2];
  if (!(x = malloc(np * sizeof *x))) {
    error_msg("out of memory");
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  eqtune_comfort_points(&p->comfort, &p->vehicle, p->analysis.response_step_m, x);
  const eqtune_comfort_result *r = NULL;
  eqtune_comfort_spec cs = p->comfort;
  if (eqtune_track_create(&p->track, &track, &err) == EQTUNE_OK) {
    /* the spectrum's breaks: the comfort quadrature splits there (comfort.h) */
    cs.spectrum_break_count = eqtune_track_breaks_n_per_m(track, 0, NULL);
    if (cs.spectrum_break_count > 0 && !(breaks = malloc(cs.spectrum_break_count * sizeof *breaks))) {
      error_msg("out of memory");
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
    eqtune_track_breaks_n_per_m(track, cs.spectrum_break_count, breaks);
    cs.spectrum_breaks_n_per_m = breaks;
  }
  if (!track ||
      (eqtune_track_support_n_per_m(track, support),
       eqtune_comfort_ws_create(&cs, &p->vehicle.excitation, np, x, eqtune_track_psd_cb,
                                track, support, &ws, &err)) != EQTUNE_OK) {
    error_msg("%s: %s", s.opt.problem, err.msg);
    rc = err.code == EQTUNE_EINVAL ? EXIT_USAGE : EXIT_FAILURE_OTHER;
    goto done;
  }
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  eqtune_comfort_ws_set_strokes(ws, 1); /* the mounts' strokes, listed after the indices */
  if (eqtune_comfort_eval(ws, &p->vehicle, &r, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  const char *spectrum = eqtune_spectrum_name(p->track.kind);
  if (s.opt.format == FORMAT_JSON)
    write_json(&o, spectrum, r, &p->vehicle);
  else if (s.opt.format == FORMAT_CSV)
    write_csv(&o, r);
  else {
    /* the table's centre column: exactly L/2, one more point's evaluation when it is not one
     * of the response points */
    const size_t nc = r->speed_count * NI;
    if (!(centre = malloc(nc * sizeof *centre))) {
      output_discard(&o);
      error_msg("out of memory");
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
    size_t kc = np;
    for (size_t k = 0; k < np; k++)
      if (x[k] == 0.5 * L) kc = k;
    const eqtune_comfort_result *rc_res = r;
    size_t kk = kc;
    if (kc == np) {
      const double xc = 0.5 * L;
      if (eqtune_comfort_ws_create(&cs, &p->vehicle.excitation, 1, &xc, eqtune_track_psd_cb, track,
                                   support, &ws_centre, &err) != EQTUNE_OK ||
          eqtune_comfort_eval(ws_centre, &p->vehicle, &rc_res, &err) != EQTUNE_OK) {
        rc = compute_failed(&s, &o, &err);
        goto done;
      }
      kk = 0;
    }
    for (size_t sp = 0; sp < r->speed_count; sp++)
      for (int i = 0; i < NI; i++)
        centre[sp * NI + (size_t)i] = eqtune_comfort_value(rc_res, sp, (eqtune_comfort_index)i, kk);
    write_table(&o, spectrum, L, r, centre, &p->vehicle);
  }
  if (s.opt.report_dir && write_report(s.opt.report_dir, s.opt.problem, spectrum, track, r, &p->vehicle) != 0) {
    output_discard(&o);
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  rc = finish(&s, &o);
done:
  eqtune_comfort_ws_destroy(ws);
  eqtune_comfort_ws_destroy(ws_centre);
  eqtune_track_destroy(track);
  free(breaks);
  free(centre);
  free(x);
  session_end(&s);
  return rc;
}
