/* eqtune: vertical track irregularity spectra (interface spec §4, "Track spectrum").
 *
 * Every spectrum is returned one-sided, per cycle/m: S_n(n) in m²/(cycle/m), n the spatial
 * frequency in cycles/m. Spectra stated per rad/m are converted at Ω = 2πn as
 * S_n(n) = 2π S_Ω(2πn); mm² and cm² become m² (×1e-6, ×1e-4). Each spectrum is zero outside
 * its wavelength range (by default the range it is stated for; for `table`, the table's own
 * range). Formulas and sources: docs/comfort.md.
 *
 * A track is built from a plain spec (eqtune_track_spec_default, then set fields) by
 * eqtune_track_create into an immutable object that any number of threads may read.
 * track and comfort are peers: comfort.h takes the spectrum as a callback of the form of
 * eqtune_track_psd_cb, and the objective layer connects the two.
 */
#ifndef EQTUNE_TRACK_H
#define EQTUNE_TRACK_H

#include <stddef.h>

#include "eqtune/error.h"
#include "eqtune/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  EQTUNE_SPECTRUM_GERMAN_LOW = 0,     /* German high-speed, low disturbance */
  EQTUNE_SPECTRUM_GERMAN_HIGH = 1,    /* German high-speed, high disturbance */
  EQTUNE_SPECTRUM_CHINA_BALLASTLESS = 2, /* TB/T 3352-2014 ballastless track, vertical */
  EQTUNE_SPECTRUM_FRA1 = 3,           /* US FRA track classes 1..6 */
  EQTUNE_SPECTRUM_FRA2 = 4,
  EQTUNE_SPECTRUM_FRA3 = 5,
  EQTUNE_SPECTRUM_FRA4 = 6,
  EQTUNE_SPECTRUM_FRA5 = 7,
  EQTUNE_SPECTRUM_FRA6 = 8,
  EQTUNE_SPECTRUM_TABLE = 9,          /* user table, log-log interpolation */
  EQTUNE_SPECTRUM_COUNT
} eqtune_spectrum_kind;

/* Problem-file spelling ("german_low", ..., "fra6", "table"); NULL when out of range. */
const char *eqtune_spectrum_name(eqtune_spectrum_kind kind);
/* The kind spelled `name`. Returns 1 and sets *out; else 0 and *out is untouched. */
int eqtune_spectrum_from_name(const char *name, eqtune_spectrum_kind *out);
/* "\"german_low\", \"german_high\", ..., \"table\"": the accepted names, for messages. */
const char *eqtune_spectrum_names_text(void);

typedef struct {
  eqtune_spectrum_kind kind;
  /* [min, max] in m, 0 < min < max; {0, 0} (the default) = the range the spectrum is stated
   * for (table: 1/n_last .. 1/n_first). */
  double wavelength_m[2];
  /* table only: `table_count` >= 2 entries each, borrowed (eqtune_track_create copies them);
   * n ascending and > 0, S > 0. */
  size_t table_count;
  const double *table_n_per_m;
  const double *table_psd_m2_per_cycle_m;
} eqtune_track_spec;

/* german_low, stated wavelength range, no table. */
eqtune_track_spec eqtune_track_spec_default(void);

/* The wavelength range (m) a named spectrum is stated for: german 3–150, china_ballastless
 * 2–200, fra 1.524–304.8. Returns 0 for `table` and out-of-range kinds (out untouched). */
int eqtune_spectrum_stated_wavelength_m(eqtune_spectrum_kind kind, double out_m[2]);

/* Returns 1 if `spec` is valid, else 0 and (if not NULL) fills `issue` with keys
 * "track.spectrum", "track.wavelength_m", "track.table_n_per_m",
 * "track.table_psd_m2_per_cycle_m". */
int eqtune_track_check(const eqtune_track_spec *spec, eqtune_issue *issue);

typedef struct eqtune_track eqtune_track;

/* Validate and build. Errors: EQTUNE_EINVAL (message "KEY: found X, expected Y"),
 * EQTUNE_ENOMEM. On failure *out is untouched. */
eqtune_status eqtune_track_create(const eqtune_track_spec *spec, eqtune_track **out,
                                  eqtune_error *err);
void eqtune_track_destroy(eqtune_track *track); /* NULL does nothing */

eqtune_spectrum_kind eqtune_track_kind(const eqtune_track *track);
/* The effective support: S_n is zero for n outside [n_lo, n_hi] (cycles/m), i.e. outside the
 * effective wavelength range (intersected with the table's range for `table`). */
void eqtune_track_support_n_per_m(const eqtune_track *track, double n_lo_hi[2]);

/* The spatial frequencies strictly inside the support where S_n is not smooth: the breaks of
 * the piecewise china_ballastless fit (0.0187, 0.0474, 0.1533 cycle/m, where the rounded
 * published pieces jump by up to 0.4 %) and a table's nodes (kinks in log-log); none for the
 * closed-form spectra. Writes up to `cap` of them, ascending, to `out` (may be NULL) and
 * returns how many there are. A quadrature splits there (comfort.h). */
size_t eqtune_track_breaks_n_per_m(const eqtune_track *track, size_t cap, double *out);

/* S_n(n) in m²/(cycle/m); 0 outside the support and for n <= 0. Never fails. */
double eqtune_track_psd(const eqtune_track *track, double n_cycles_per_m);
/* The same with the signature of eqtune_spatial_psd_fn (comfort.h); `user` is the track. */
double eqtune_track_psd_cb(const void *user, double n_cycles_per_m);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_TRACK_H */
