/* libFuzzer target: the problem reader (eqtune_problem_load with --set overrides) and, for a
 * problem it accepts, one bounded evaluation of the objective (docs/testing.md, "Fuzzing").
 *
 * Input: the text of a problem file, optionally followed by a line "%%set" and then one
 * override "KEY=VALUE" per line, as `--set` would pass them:
 *
 *     body = { length_m = 25.0; ... };
 *     %%set
 *     equipment.eq1.position_m=17
 *
 * The reader takes a path, so the text goes to a file in a private temporary directory (one
 * per process, rewritten for every input). Inputs that name /dev, /proc or /sys are skipped:
 * an @include of /dev/stdin or a FIFO would block the fuzzer, not find a bug.
 *
 * The evaluation is capped so that one input costs milliseconds, not the seconds of a real
 * study: at most 50 frequencies, 20 response points and 8 units. The loaded values are
 * otherwise used as read, so the solver still sees whatever the validation let through. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "eqtune/config.h"
#include "eqtune/objective.h"

enum { MAX_OVERRIDES = 16, MAX_UNITS = 8, MAX_FREQUENCIES = 50, MAX_POINTS = 20 };

static char problem_path[4096];

static void remove_workdir(void) {
  char dir[sizeof problem_path];
  snprintf(dir, sizeof dir, "%s", problem_path);
  char *slash = strrchr(dir, '/');
  unlink(problem_path);
  if (slash) {
    *slash = '\0';
    rmdir(dir);
  }
}

static int setup(void) {
  const char *base = getenv("TMPDIR");
  char dir[2048];
  snprintf(dir, sizeof dir, "%s/eqtune-fuzz-XXXXXX", base && base[0] ? base : "/tmp");
  if (!mkdtemp(dir)) {
    perror("fuzz_problem: mkdtemp");
    abort();
  }
  snprintf(problem_path, sizeof problem_path, "%s/problem.cfg", dir);
  atexit(remove_workdir);
  return 1;
}

static int contains(const uint8_t *d, size_t n, const char *s) {
  const size_t m = strlen(s);
  for (size_t i = 0; i + m <= n; i++)
    if (memcmp(d + i, s, m) == 0) return 1;
  return 0;
}

static void evaluate(eqtune_problem *pb) {
  eqtune_analysis a = pb->analysis;
  const double band = a.band_Hz[1] - a.band_Hz[0];
  if (a.step_Hz < band / MAX_FREQUENCIES) a.step_Hz = band / MAX_FREQUENCIES;
  const double L = pb->vehicle.body.length_m;
  if (a.response_step_m < L / MAX_POINTS) a.response_step_m = L / MAX_POINTS;
  eqtune_vehicle v = pb->vehicle;
  if (v.equipment_count > MAX_UNITS) v.equipment_count = MAX_UNITS;
  /* The adaptive scan follows the wheelbase filter, whose period in frequency is 1/delay: at
   * walking pace (0.8 km/h: delays of 2 minutes) a 1-50 Hz band holds thousands of genuine
   * peaks, seconds of work under the sanitizers, not a bug. Keep the capped evaluation capped. */
  if (!v.excitation.coherent && v.excitation.speed_kmh < 20.0) v.excitation.speed_kmh = 20.0;
  /* likewise a long body (or wheelbase): at most 50 periods of the filter in the band */
  if (!v.excitation.coherent) {
    const double span_m = v.body.length_m + 2.0 * v.bogies.wheelset_half_spacing_m;
    const double min_kmh = 3.6 * span_m * band / 50.0;
    if (isfinite(min_kmh) && v.excitation.speed_kmh < min_kmh) v.excitation.speed_kmh = min_kmh;
  }
  eqtune_objective_spec spec = {.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX, .weights = {1.0, 1.0}};
  double value;
  eqtune_envelope_summary res;
  eqtune_error err;
  /* EINVAL etc. are fine (e.g. a band above the solver's limit); crashes, sanitizer reports
   * and hangs are what the fuzzer looks for */
  (void)eqtune_objective_evaluate(&v, &a, &spec, &value, &res, &err);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static int ready = 0;
  if (!ready) ready = setup();
  if (contains(data, size, "/dev") || contains(data, size, "/proc") ||
      contains(data, size, "/sys"))
    return 0;
  /* split at the first "%%set" line */
  size_t text_len = size, sets_at = size;
  static const char marker[] = "%%set\n";
  for (size_t i = 0; i + sizeof marker - 1 <= size; i++) {
    if ((i == 0 || data[i - 1] == '\n') && memcmp(data + i, marker, sizeof marker - 1) == 0) {
      text_len = i;
      sets_at = i + sizeof marker - 1;
      break;
    }
  }
  FILE *f = fopen(problem_path, "wb");
  if (!f) abort();
  if (text_len && fwrite(data, 1, text_len, f) != text_len) abort();
  if (fclose(f) != 0) abort();

  /* the overrides: NUL-terminated copies of the lines after the marker */
  char *sets_buf = malloc(size - sets_at + 1);
  if (!sets_buf) return 0;
  memcpy(sets_buf, data + sets_at, size - sets_at);
  sets_buf[size - sets_at] = '\0';
  const char *sets[MAX_OVERRIDES];
  size_t n_sets = 0;
  for (char *p = sets_buf; *p && n_sets < MAX_OVERRIDES;) {
    char *nl = strchr(p, '\n');
    if (nl) *nl = '\0';
    sets[n_sets++] = p;
    if (!nl) break;
    p = nl + 1;
  }
  /* an embedded NUL ends an override early, as it would on a command line */

  eqtune_problem *pb = NULL;
  eqtune_error err;
  if (eqtune_problem_load(problem_path, n_sets, sets, &pb, &err) == EQTUNE_OK) evaluate(pb);
  eqtune_problem_destroy(pb);
  free(sets_buf);
  return 0;
}
