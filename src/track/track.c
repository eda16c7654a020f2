/* Vertical track irregularity spectra (interface spec §4; formulas and sources in
 * docs/comfort.md). All spectra are returned as one-sided S_n(n) in m²/(cycle/m).
 */
#include "eqtune/track.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/format.h"

#define TWO_PI 6.283185307179586476925286766559

struct eqtune_track {
  eqtune_track_spec spec; /* table pointers point into `table` below */
  double n_lo, n_hi;      /* support, cycles/m */
  size_t table_count;
  double *log_n, *log_s;  /* table in natural logs (one block: log_s = log_n + count) */
};

static const char *const spectrum_names[EQTUNE_SPECTRUM_COUNT] = {
    "german_low", "german_high", "china_ballastless", "fra1", "fra2",
    "fra3",       "fra4",        "fra5",              "fra6", "table"};

const char *eqtune_spectrum_name(eqtune_spectrum_kind kind) {
  return (kind >= 0 && kind < EQTUNE_SPECTRUM_COUNT) ? spectrum_names[kind] : NULL;
}

int eqtune_spectrum_from_name(const char *name, eqtune_spectrum_kind *out) {
  if (!name) return 0;
  for (int i = 0; i < EQTUNE_SPECTRUM_COUNT; i++)
    if (strcmp(name, spectrum_names[i]) == 0) {
      *out = (eqtune_spectrum_kind)i;
      return 1;
    }
  return 0;
}

const char *eqtune_spectrum_names_text(void) {
  return "\"german_low\", \"german_high\", \"china_ballastless\", \"fra1\", \"fra2\", "
         "\"fra3\", \"fra4\", \"fra5\", \"fra6\" or \"table\"";
}

eqtune_track_spec eqtune_track_spec_default(void) {
  eqtune_track_spec s;
  memset(&s, 0, sizeof s);
  s.kind = EQTUNE_SPECTRUM_GERMAN_LOW;
  return s;
}

int eqtune_spectrum_stated_wavelength_m(eqtune_spectrum_kind kind, double out_m[2]) {
  switch (kind) {
  case EQTUNE_SPECTRUM_GERMAN_LOW:
  case EQTUNE_SPECTRUM_GERMAN_HIGH: /* §4: stated for wavelengths 3–150 m */
    out_m[0] = 3.0;
    out_m[1] = 150.0;
    return 1;
  case EQTUNE_SPECTRUM_CHINA_BALLASTLESS: /* §4: n = 0.005–0.5 cycle/m, i.e. 2–200 m */
    out_m[0] = 2.0;
    out_m[1] = 200.0;
    return 1;
  case EQTUNE_SPECTRUM_FRA1:
  case EQTUNE_SPECTRUM_FRA2:
  case EQTUNE_SPECTRUM_FRA3:
  case EQTUNE_SPECTRUM_FRA4:
  case EQTUNE_SPECTRUM_FRA5:
  case EQTUNE_SPECTRUM_FRA6: /* §4: 1.524–304.8 m (5–1000 ft) */
    out_m[0] = 1.524;
    out_m[1] = 304.8;
    return 1;
  default: return 0;
  }
}

/* Shortest text of x for "found ..." (util/format.h). */
static const char *num(char *buf, size_t size, double x) {
  eqt_format_real(buf, size, x);
  return buf;
}

/* the problem-file terms of a finding (model.h) */
#define issue_set eqtune_issue_set

int eqtune_track_check(const eqtune_track_spec *spec, eqtune_issue *issue) {
  char found[128], t1[40], t2[40];
  if (!spec) return issue_set(issue, "track", "nothing", "a track section");
  if (!(spec->kind >= 0 && spec->kind < EQTUNE_SPECTRUM_COUNT)) {
    snprintf(found, sizeof found, "kind %d", (int)spec->kind);
    return issue_set(issue, "track.spectrum", found, eqtune_spectrum_names_text());
  }
  const double *w = spec->wavelength_m;
  const int w_default = w[0] == 0.0 && w[1] == 0.0;
  if (!w_default && !(isfinite(w[0]) && isfinite(w[1]) && w[0] > 0.0 && w[0] < w[1])) {
    char a[40], b[40];
    snprintf(found, sizeof found, "[%s, %s]", num(a, sizeof a, w[0]), num(b, sizeof b, w[1]));
    return issue_set(issue, "track.wavelength_m", found,
                     "[min, max] with 0 < min < max (m)");
  }
  if (spec->kind == EQTUNE_SPECTRUM_TABLE) {
    const size_t m = spec->table_count;
    if (m < 2 || !spec->table_n_per_m || !spec->table_psd_m2_per_cycle_m) {
      snprintf(found, sizeof found, "%zu entries", m);
      return issue_set(issue, "track.table_n_per_m", found,
                       "at least 2 spatial frequencies (cycles/m), with as many PSD values");
    }
    for (size_t i = 0; i < m; i++) {
      const double n = spec->table_n_per_m[i];
      if (!(isfinite(n) && n > 0.0)) {
        snprintf(found, sizeof found, "%s at [%zu]", num(t1, sizeof t1, n), i);
        return issue_set(issue, "track.table_n_per_m", found, "numbers > 0 (cycles/m)");
      }
      if (i > 0 && !(n > spec->table_n_per_m[i - 1])) {
        snprintf(found, sizeof found, "%s after %s at [%zu]", num(t1, sizeof t1, n),
                 num(t2, sizeof t2, spec->table_n_per_m[i - 1]), i);
        return issue_set(issue, "track.table_n_per_m", found,
                         "strictly ascending spatial frequencies (cycles/m)");
      }
      const double s = spec->table_psd_m2_per_cycle_m[i];
      if (!(isfinite(s) && s > 0.0)) {
        snprintf(found, sizeof found, "%s at [%zu]", num(t1, sizeof t1, s), i);
        return issue_set(issue, "track.table_psd_m2_per_cycle_m", found,
                         "numbers > 0 (m^2/(cycle/m)), for log-log interpolation");
      }
    }
  }
  return 1;
}

eqtune_status eqtune_track_create(const eqtune_track_spec *spec, eqtune_track **out,
                                  eqtune_error *err) {
  eqtune_issue is;
  if (!out) return eqtune_error_set(err, EQTUNE_EINVAL, "eqtune_track_create: out is NULL");
  if (!eqtune_track_check(spec, &is))
    return eqtune_error_set(err, EQTUNE_EINVAL, "%s: found %s, expected %s", is.key, is.found,
                            is.expected);
  eqtune_track *t = calloc(1, sizeof *t);
  if (!t) return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the track");
  t->spec = *spec;
  t->spec.table_n_per_m = NULL;
  t->spec.table_psd_m2_per_cycle_m = NULL;
  double w[2] = {3.0, 150.0};
  if (spec->wavelength_m[0] == 0.0 && spec->wavelength_m[1] == 0.0) {
    if (spec->kind == EQTUNE_SPECTRUM_TABLE) {
      w[0] = 1.0 / spec->table_n_per_m[spec->table_count - 1];
      w[1] = 1.0 / spec->table_n_per_m[0];
    } else {
      eqtune_spectrum_stated_wavelength_m(spec->kind, w);
    }
  } else {
    w[0] = spec->wavelength_m[0];
    w[1] = spec->wavelength_m[1];
  }
  t->n_lo = 1.0 / w[1];
  t->n_hi = 1.0 / w[0];
  if (spec->kind == EQTUNE_SPECTRUM_TABLE) {
    const size_t m = spec->table_count;
    t->table_count = m;
    t->log_n = malloc(2 * m * sizeof *t->log_n);
    if (!t->log_n) {
      free(t);
      return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory for the track table");
    }
    t->log_s = t->log_n + m;
    for (size_t i = 0; i < m; i++) {
      t->log_n[i] = log(spec->table_n_per_m[i]);
      t->log_s[i] = log(spec->table_psd_m2_per_cycle_m[i]);
    }
    /* zero outside the table as well as outside wavelength_m (§4) */
    if (spec->table_n_per_m[0] > t->n_lo) t->n_lo = spec->table_n_per_m[0];
    if (spec->table_n_per_m[m - 1] < t->n_hi) t->n_hi = spec->table_n_per_m[m - 1];
  }
  *out = t;
  return EQTUNE_OK;
}

void eqtune_track_destroy(eqtune_track *track) {
  if (!track) return;
  free(track->log_n);
  free(track);
}

eqtune_spectrum_kind eqtune_track_kind(const eqtune_track *track) { return track->spec.kind; }

void eqtune_track_support_n_per_m(const eqtune_track *track, double n_lo_hi[2]) {
  n_lo_hi[0] = track->n_lo;
  n_lo_hi[1] = track->n_hi;
}

size_t eqtune_track_breaks_n_per_m(const eqtune_track *track, size_t cap, double *out) {
  static const double china_brk[3] = {0.0187, 0.0474, 0.1533}; /* china_mm2's breaks */
  size_t n = 0;
  const double *list = NULL;
  size_t count = 0;
  if (track->spec.kind == EQTUNE_SPECTRUM_CHINA_BALLASTLESS) {
    list = china_brk;
    count = 3;
  }
  for (size_t i = 0; i < count; i++)
    if (list[i] > track->n_lo && list[i] < track->n_hi) {
      if (n < cap && out) out[n] = list[i];
      n++;
    }
  if (track->spec.kind == EQTUNE_SPECTRUM_TABLE)
    for (size_t i = 0; i < track->table_count; i++) {
      /* the table's nodes, to rounding: its first and last are (or lie beyond) the support's
       * edges, hence the margin */
      const double b = exp(track->log_n[i]);
      if (b > track->n_lo * (1.0 + 1e-12) && b < track->n_hi * (1.0 - 1e-12)) {
        if (n < cap && out) out[n] = b;
        n++;
      }
    }
  return n;
}

/* German high-speed spectra, per rad/m (§4): S_Ω = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)). */
static double german_omega(double a_v, double omega) {
  const double oc = 0.8246, orr = 0.0206;
  const double w2 = omega * omega;
  return a_v * oc * oc / ((w2 + orr * orr) * (w2 + oc * oc));
}

/* FRA classes, per rad/m in cm² (§4): S_Ω = 0.25 A_v Ω_c² / (Ω² (Ω² + Ω_c²)). */
static double fra_omega_cm2(double a_v, double omega) {
  const double oc = 0.8245;
  const double w2 = omega * omega;
  return 0.25 * a_v * oc * oc / (w2 * (w2 + oc * oc));
}

/* TB/T 3352-2014 vertical (§4): S_n = A / n^k mm²/(cycle/m), four pieces. */
static double china_mm2(double n) {
  static const double brk[3] = {0.0187, 0.0474, 0.1533};
  static const double a[4] = {1.0544e-5, 3.5588e-3, 1.9784e-2, 3.9488e-4};
  static const double k[4] = {3.3891, 1.9271, 1.3643, 3.4516};
  int i = 0;
  while (i < 3 && n >= brk[i]) i++;
  return a[i] / pow(n, k[i]);
}

static double table_value(const eqtune_track *t, double n) {
  const double ln = log(n);
  const size_t m = t->table_count;
  /* binary search for the segment [lo, lo+1] holding ln */
  size_t lo = 0, hi = m - 1;
  if (ln <= t->log_n[0]) return exp(t->log_s[0]);
  if (ln >= t->log_n[m - 1]) return exp(t->log_s[m - 1]);
  while (hi - lo > 1) {
    const size_t mid = lo + (hi - lo) / 2;
    if (t->log_n[mid] <= ln)
      lo = mid;
    else
      hi = mid;
  }
  const double u = (ln - t->log_n[lo]) / (t->log_n[hi] - t->log_n[lo]);
  return exp(t->log_s[lo] + u * (t->log_s[hi] - t->log_s[lo]));
}

double eqtune_track_psd(const eqtune_track *track, double n) {
  if (!(n > 0.0) || n < track->n_lo || n > track->n_hi) return 0.0;
  const double omega = TWO_PI * n;
  static const double fra_av[6] = {1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339};
  switch (track->spec.kind) {
  /* per rad/m → per cycle/m at Ω = 2πn: S_n = 2π S_Ω (§4) */
  case EQTUNE_SPECTRUM_GERMAN_LOW: return TWO_PI * german_omega(4.032e-7, omega);
  case EQTUNE_SPECTRUM_GERMAN_HIGH: return TWO_PI * german_omega(1.080e-6, omega);
  case EQTUNE_SPECTRUM_CHINA_BALLASTLESS: return 1e-6 * china_mm2(n); /* mm² → m² */
  case EQTUNE_SPECTRUM_FRA1:
  case EQTUNE_SPECTRUM_FRA2:
  case EQTUNE_SPECTRUM_FRA3:
  case EQTUNE_SPECTRUM_FRA4:
  case EQTUNE_SPECTRUM_FRA5:
  case EQTUNE_SPECTRUM_FRA6: /* cm² → m², per rad/m → per cycle/m */
    return 1e-4 * TWO_PI *
           fra_omega_cm2(fra_av[track->spec.kind - EQTUNE_SPECTRUM_FRA1], omega);
  case EQTUNE_SPECTRUM_TABLE: return table_value(track, n);
  default: return 0.0;
  }
}

double eqtune_track_psd_cb(const void *user, double n_cycles_per_m) {
  return eqtune_track_psd((const eqtune_track *)user, n_cycles_per_m);
}
