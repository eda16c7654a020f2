/* Mutation test of the problem-file reader: a valid file, damaged a few thousand times with a
 * fixed-seed PRNG (bytes flipped, deleted, inserted), must each time either load (and then every
 * number is finite and the model builds) or fail with a message naming the file. The same for
 * damaged --set texts. It must never crash, hang or leak (run it under -DEQTUNE_SANITIZE=ON too).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "eqtune/config.h"
#include "test_util.h"

enum { ROUNDS = 2000 };

/* libconfig 1.5's parser does not free a string token when a syntax error follows it (its
 * grammar has no %destructor): a few bytes per refused file, inside libconfig. LeakSanitizer
 * reads this hook. libconfig is built without frame pointers, so the stack ends at its string
 * buffer, strbuf_append; only those buffers are excused: a leaked setting tree (a missing
 * config_destroy) is still reported through its setting structs. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:strbuf_append\n"; }
static const char TMP_FILE[] = "config-mutation.cfg";

/* xorshift64*: deterministic across platforms, unlike rand(). */
static uint64_t next_random(uint64_t *state) {
  uint64_t x = *state;
  x ^= x >> 12;
  x ^= x << 25;
  x ^= x >> 27;
  *state = x;
  return x * 0x2545F4914F6CDD1Dull;
}

/* Bytes that matter to the grammar (and to our integer rewrite) come up more often than a
 * uniform choice would give them. */
static char random_byte(uint64_t *rng) {
  static const char interesting[] = "0123456789.-+eELx\"{}[]();=,:#/*\n @\\\0";
  uint64_t r = next_random(rng);
  if (r % 3 == 0) return (char)(r >> 8);
  return interesting[(r >> 8) % (sizeof interesting - 1)];
}

static int all_finite(const eqtune_problem *p) {
  const eqtune_vehicle *v = &p->vehicle;
  const eqtune_optimize_spec *o = &p->optimize;
  double x[] = {v->body.length_m,
                v->body.mass_kg,
                v->body.bending_stiffness_Nm2,
                v->body.damping_value,
                v->body.damping_reference_Hz,
                v->bogies.positions_m[0],
                v->bogies.positions_m[1],
                v->bogies.mass_kg,
                v->bogies.wheelset_half_spacing_m,
                v->bogies.primary.stiffness_N_m,
                v->bogies.primary.damping_Ns_m,
                v->bogies.secondary.stiffness_N_m,
                v->bogies.secondary.damping_Ns_m,
                v->excitation.speed_kmh,
                p->analysis.band_Hz[0],
                p->analysis.band_Hz[1],
                p->analysis.step_Hz,
                p->analysis.response_step_m,
                p->analysis.min_prominence,
                o->weights[0],
                o->weights[1],
                o->max_time_s};
  for (size_t i = 0; i < sizeof x / sizeof x[0]; i++)
    if (!isfinite(x[i])) return 0;
  for (size_t i = 0; i < v->equipment_count; i++) {
    const eqtune_equipment *e = &v->equipment[i];
    if (!isfinite(e->mass_kg) || !isfinite(e->position_m) || !isfinite(e->length_m) ||
        !isfinite(e->frequency_Hz) || !isfinite(e->damping_ratio))
      return 0;
  }
  for (size_t i = 0; i < o->variable_count; i++)
    if (!isfinite(o->variables[i].min) || !isfinite(o->variables[i].max)) return 0;
  for (size_t i = 0; i < o->keep_out_count; i++)
    if (!isfinite(o->keep_out_m[i][0]) || !isfinite(o->keep_out_m[i][1])) return 0;
  /* Constraints not given are NAN by contract; given ones are finite. */
  const double c[] = {o->min_gap_m, o->balance_tolerance_m, o->total_mass_kg};
  for (size_t i = 0; i < 3; i++)
    if (isinf(c[i])) return 0;
  return 1;
}

int main(void) {
  FILE *f = fopen(EQTUNE_TEST_DATA_DIR "/good/base.cfg", "rb");
  static char base[1 << 16];
  size_t base_len = f ? fread(base, 1, sizeof base, f) : 0;
  if (f) fclose(f);
  TEST_COND("the base file can be read", base_len > 0);
  if (base_len == 0) return test_report();

  char *text = malloc(base_len + 64);
  uint64_t rng = 0x9E3779B97F4A7C15ull;
  int loaded = 0, refused = 0, bad_success = 0, bad_failure = 0;
  const clock_t start = clock();
  for (int round = 0; round < ROUNDS && text; round++) {
    size_t len = base_len;
    memcpy(text, base, len);
    const int edits = 1 + (int)(next_random(&rng) % 4);
    for (int k = 0; k < edits && len > 1; k++) {
      const size_t at = (size_t)(next_random(&rng) % len);
      switch (next_random(&rng) % 3) {
      case 0: text[at] = random_byte(&rng); break; /* flip */
      case 1:
        memmove(text + at, text + at + 1, len - at - 1);
        len--;
        break; /* delete */
      default: /* insert */
        memmove(text + at + 1, text + at, len - at);
        text[at] = random_byte(&rng);
        len++;
      }
    }
    FILE *out = fopen(TMP_FILE, "wb");
    if (!out) break;
    fwrite(text, 1, len, out);
    fclose(out);

    eqtune_problem *p = NULL;
    eqtune_error err;
    eqtune_error_clear(&err);
    eqtune_status st = eqtune_problem_load(TMP_FILE, 0, NULL, &p, &err);
    if (st == EQTUNE_OK) {
      eqtune_model *m = NULL;
      const int ok = p && all_finite(p) && eqtune_model_create(&p->vehicle, &m, NULL) == EQTUNE_OK;
      if (ok)
        loaded++;
      else if (bad_success++ < 5)
        printf("  round %d: loaded but not usable\n", round);
      eqtune_model_destroy(m);
      eqtune_problem_destroy(p);
    } else {
      const int ok = !p && err.msg[0] && strstr(err.msg, TMP_FILE) &&
                     (st == EQTUNE_EPARSE || st == EQTUNE_EINVAL);
      if (ok)
        refused++;
      else if (bad_failure++ < 5)
        printf("  round %d: status %d, message '%s'\n", round, (int)st, err.msg);
    }
  }
  remove(TMP_FILE);
  free(text);
  printf("file mutants: %d loaded, %d refused\n", loaded, refused);
  TEST_COND("every mutant that loads is finite and builds a model", bad_success == 0);
  TEST_COND("every mutant that fails says so, naming the file", bad_failure == 0);
  TEST_COND("all rounds ran", loaded + refused + bad_success + bad_failure == ROUNDS);
  TEST_COND("some mutants load and some are refused (the test exercises both)",
            loaded > 0 && refused > 0);

  /* The same for --set texts: the override parser walks and rewrites the tree. */
  static const char *const seeds[] = {
      "equipment.eq1.position_m=17",   "excitation.speed_kmh=250",
      "analysis.band_Hz=[3, 25.5]",    "body.damping={ model = \"loss_factor\"; value = 0.02; }",
      "optimize.variables.[0].max=20", "equipment.[1].mount=\"elastic\""};
  loaded = refused = bad_success = bad_failure = 0;
  for (int round = 0; round < ROUNDS; round++) {
    char ov[128];
    const char *seed = seeds[next_random(&rng) % (sizeof seeds / sizeof seeds[0])];
    size_t len = strlen(seed);
    memcpy(ov, seed, len + 1);
    const int edits = 1 + (int)(next_random(&rng) % 3);
    for (int k = 0; k < edits && len > 1 && len + 2 < sizeof ov; k++) {
      const size_t at = (size_t)(next_random(&rng) % len);
      char c = random_byte(&rng);
      if (c == '\0') c = '.';
      switch (next_random(&rng) % 3) {
      case 0: ov[at] = c; break;
      case 1:
        memmove(ov + at, ov + at + 1, len - at);
        len--;
        break;
      default:
        memmove(ov + at + 1, ov + at, len - at + 1);
        ov[at] = c;
        len++;
      }
    }
    const char *list[] = {ov};
    eqtune_problem *p = NULL;
    eqtune_error err;
    eqtune_error_clear(&err);
    eqtune_status st =
        eqtune_problem_load(EQTUNE_TEST_DATA_DIR "/good/base.cfg", 1, list, &p, &err);
    if (st == EQTUNE_OK) {
      eqtune_model *m = NULL;
      if (p && all_finite(p) && eqtune_model_create(&p->vehicle, &m, NULL) == EQTUNE_OK)
        loaded++;
      else if (bad_success++ < 5)
        printf("  override '%s': loaded but not usable\n", ov);
      eqtune_model_destroy(m);
      eqtune_problem_destroy(p);
    } else {
      const int ok =
          !p && err.msg[0] && (strncmp(err.msg, "--set ", 6) == 0 || strstr(err.msg, "base.cfg"));
      if (ok)
        refused++;
      else if (bad_failure++ < 5)
        printf("  override '%s': status %d, message '%s'\n", ov, (int)st, err.msg);
    }
  }
  const double seconds = (double)(clock() - start) / CLOCKS_PER_SEC;
  printf("override mutants: %d loaded, %d refused; %.2f s in all\n", loaded, refused, seconds);
  TEST_COND("every override mutant that loads builds a model", bad_success == 0);
  TEST_COND("every override mutant that fails says why", bad_failure == 0);
  TEST_COND("override mutants: both outcomes seen", loaded > 0 && refused > 0);
  return test_report();
}
