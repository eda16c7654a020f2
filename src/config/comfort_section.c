/* The `track` and `comfort` sections (interface spec §4):
 *   track   = { spectrum = "german_low"; wavelength_m = [3.0, 150.0];
 *               table_n_per_m = [...]; table_psd_m2_per_cycle_m = [...]; };
 *   comfort = { band_Hz = [0.5, 40.0]; speeds_kmh = [250.0, 300.0];
 *               points = "en12299";  (or points_m = [...]; or passenger_area_m = [a, b];
 *               points = "analysis" | "list" | "en12299", default "analysis")
 *               step_Hz = 0.01; quadrature = "adaptive"; };     # the last two: extensions
 * Both are optional. The rules of the values are the track and comfort modules' own
 * (eqtune_track_check, eqtune_comfort_check); this file reads the keys and points their
 * findings at a line. Runs after the vehicle (the comfort speeds fall back on its excitation).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"

/* Member `name` as an array of numbers (integers accepted) of any length >= 1, into a new
 * array *out of *count entries (the caller frees it). Absent: *out stays NULL, *count 0. */
static int get_real_array(const eqtune_cfg_section *sec, const char *name, const char *unit,
                          double **out, size_t *count) {
  char key[256], elem_key[280], found[96];
  const config_setting_t *s = eqt_cfg_member(sec, name);
  if (!s) return 1;
  eqt_cfg_join_key(key, sizeof key, sec->prefix, name);
  if (!(config_setting_is_array(s) || config_setting_is_list(s)) || config_setting_length(s) < 1) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_fail_at(sec->rd, s, key, found, "an array of numbers%s, e.g. [1.0, 2.0]",
                              unit);
  }
  const size_t n = (size_t)config_setting_length(s);
  double *v = calloc(n, sizeof *v);
  if (!v) {
    eqtune_error_set(sec->rd->err, EQTUNE_ENOMEM, "%s: out of memory", sec->rd->src->files[0]);
    return 0;
  }
  for (size_t i = 0; i < n; i++) {
    snprintf(elem_key, sizeof elem_key, "%s.[%zu]", key, i);
    if (!eqt_cfg_read_number_at(sec->rd, config_setting_get_elem(s, (unsigned)i), elem_key,
                                   unit, &v[i])) {
      free(v);
      return 0;
    }
  }
  *out = v;
  *count = n;
  return 1;
}

static int read_track(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                      eqtune_problem *p) {
  static const char *const known[] = {"spectrum", "wavelength_m", "table_n_per_m",
                                      "table_psd_m2_per_cycle_m", NULL};
  const char *names[EQTUNE_SPECTRUM_COUNT];
  eqtune_cfg_section sec;
  eqtune_issue is;
  char found[96];
  int kind = (int)p->track.kind;
  for (int i = 0; i < EQTUNE_SPECTRUM_COUNT; i++)
    names[i] = eqtune_spectrum_name((eqtune_spectrum_kind)i);
  if (!eqt_cfg_sec_open(&sec, top, "track", 0,
                           "a group track = { spectrum = \"german_low\"; }"))
    return 0;
  if (!sec.group) return 1;
  p->has_track = 1;
  double *tn = NULL, *ts = NULL;
  size_t cn = 0, cs = 0;
  if (!eqt_cfg_sec_known(&sec, known) ||
      !eqt_cfg_get_enum(&sec, "spectrum", 1, names, EQTUNE_SPECTRUM_COUNT, NULL, &kind) ||
      !eqt_cfg_get_pair(&sec, "wavelength_m", 0,
                           "an array [min, max] of 2 numbers (m), e.g. [3.0, 150.0]",
                           p->track.wavelength_m))
    return 0;
  p->track.kind = (eqtune_spectrum_kind)kind;
  /* The arrays are the problem's from here on (freed by eqtune_problem_destroy). */
  if (!get_real_array(&sec, "table_n_per_m", " (cycles/m)", &tn, &cn)) return 0;
  p->track.table_n_per_m = tn;
  p->track.table_count = cn;
  if (!get_real_array(&sec, "table_psd_m2_per_cycle_m", " (m^2/(cycle/m))", &ts, &cs)) return 0;
  p->track.table_psd_m2_per_cycle_m = ts;
  if (p->track.kind != EQTUNE_SPECTRUM_TABLE && (tn || ts)) {
    const char *k = tn ? "table_n_per_m" : "table_psd_m2_per_cycle_m";
    snprintf(found, sizeof found, "a table with spectrum = \"%s\"", names[kind]);
    return eqt_cfg_sec_fail(&sec, k, found, "a table only with spectrum = \"table\"");
  }
  if (p->track.kind == EQTUNE_SPECTRUM_TABLE) {
    if (!tn)
      return eqt_cfg_sec_fail_missing(&sec, "table_n_per_m", "spectrum",
                                         "an array of spatial frequencies (cycles/m) with "
                                         "spectrum = \"table\"");
    if (!ts)
      return eqt_cfg_sec_fail_missing(&sec, "table_psd_m2_per_cycle_m", "spectrum",
                                         "an array of PSD values (m^2/(cycle/m)) with "
                                         "spectrum = \"table\"");
    if (cs != cn) {
      snprintf(found, sizeof found, "%zu values", cs);
      return eqt_cfg_sec_fail(&sec, "table_psd_m2_per_cycle_m", found,
                                 "%zu values, one per entry of table_n_per_m", cn);
    }
  }
  if (!eqtune_track_check(&p->track, &is)) return eqt_cfg_fail_issue(rd, &is);
  return 1;
}

static int read_comfort(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                        eqtune_problem *p) {
  static const char *const known[] = {"band_Hz",  "step_Hz",  "quadrature",       "speeds_kmh",
                                      "points",   "points_m", "passenger_area_m", NULL};
  /* comfort.points: "analysis", "list" (the points_m given) or "en12299"; points_m alone
   * means "list" */
  const char *point_names[EQTUNE_COMFORT_POINTS_COUNT];
  for (int i = 0; i < EQTUNE_COMFORT_POINTS_COUNT; i++)
    point_names[i] = eqtune_comfort_points_name((eqtune_comfort_points_kind)i);
  int points = 0, has_points = 0;
  const char *rules[EQTUNE_COMFORT_QUADRATURE_COUNT];
  eqtune_cfg_section sec;
  eqtune_issue is;
  int rule = (int)p->comfort.quadrature;
  for (int i = 0; i < EQTUNE_COMFORT_QUADRATURE_COUNT; i++)
    rules[i] = eqtune_comfort_quadrature_name((eqtune_comfort_quadrature)i);
  if (!eqt_cfg_sec_open(&sec, top, "comfort", 0,
                           "a group comfort = { band_Hz = [0.5, 40.0]; speeds_kmh = [...]; }"))
    return 0;
  if (!sec.group) return 1;
  p->has_comfort = 1;
  double *v = NULL;
  size_t n = 0;
  if (!eqt_cfg_sec_known(&sec, known) ||
      !eqt_cfg_get_pair(&sec, "band_Hz", 0,
                           "an array [lo, hi] of 2 numbers (Hz), e.g. [0.5, 40.0]",
                           p->comfort.band_Hz) ||
      !eqt_cfg_get_real(&sec, "step_Hz", 0, " (Hz)", &p->comfort.step_Hz) ||
      !eqt_cfg_get_enum(&sec, "quadrature", 0, rules, EQTUNE_COMFORT_QUADRATURE_COUNT, NULL,
                           &rule) ||
      !get_real_array(&sec, "speeds_kmh", " (km/h)", &v, &n))
    return 0;
  p->comfort.quadrature = (eqtune_comfort_quadrature)rule;
  p->comfort.speeds_kmh = v;
  p->comfort.speed_count = n;
  double *pts = NULL;
  size_t npts = 0;
  if (!eqt_cfg_get_enum(&sec, "points", 0, point_names, EQTUNE_COMFORT_POINTS_COUNT,
                           &has_points, &points) ||
      !get_real_array(&sec, "points_m", " (m)", &pts, &npts))
    return 0;
  p->comfort.points_m = pts; /* the problem's from here on */
  p->comfort.point_count = npts;
  if (pts && has_points && points != EQTUNE_COMFORT_POINTS_LIST) {
    char found[96];
    snprintf(found, sizeof found, "a list with points = \"%s\"", point_names[points]);
    return eqt_cfg_sec_fail(&sec, "points_m", found,
                               "a list only without points or with points = \"list\"");
  }
  if (!pts && has_points && points == EQTUNE_COMFORT_POINTS_LIST)
    return eqt_cfg_sec_fail_missing(&sec, "points_m", "points",
                                       "a list of positions (m) with points = \"list\"");
  p->comfort.points_kind = pts ? EQTUNE_COMFORT_POINTS_LIST : (eqtune_comfort_points_kind)points;
  if (!eqt_cfg_get_pair(&sec, "passenger_area_m", 0,
                           "an array [a, b] of 2 numbers (m), e.g. [2.0, 23.0]",
                           p->comfort.passenger_area_m))
    return 0;
  if (!eqtune_comfort_check_points(&p->comfort, &p->vehicle, &is)) return eqt_cfg_fail_issue(rd, &is);
  /* §4: without speeds_kmh the excitation's speed is used; a coherent one has none (exit 2
   * naming comfort.speeds_kmh). */
  if (!eqtune_comfort_check(&p->comfort, &p->vehicle.excitation, &is))
    return eqt_cfg_fail_issue(rd, &is);
  return 1;
}

void eqt_cfg_comfort_default(eqtune_problem *p) {
  p->has_track = 0;
  p->track = eqtune_track_spec_default();
  p->has_comfort = 0;
  p->comfort = eqtune_comfort_spec_default();
}

void eqt_cfg_comfort_free(eqtune_problem *p) {
  free((void *)p->track.table_n_per_m);
  free((void *)p->track.table_psd_m2_per_cycle_m);
  free((void *)p->comfort.speeds_kmh);
  free((void *)p->comfort.points_m);
}

int eqt_cfg_read_comfort(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                            eqtune_problem *p) {
  return read_track(rd, top, p) && read_comfort(rd, top, p);
}
