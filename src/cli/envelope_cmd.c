/* eqtune envelope (interface spec §3): the upper envelope of the response over the body on the
 * band grid (or --freq), with the position of each maximum. */
#define _POSIX_C_SOURCE 200809L
#include <stddef.h>
#include <stdlib.h>

#include "cli/record.h"
#include "cli/session.h"

static const cli_option FREQ = {
    "freq", 1, option_text, offsetof(cli_options, freq), 0, 0, NULL,
    "  --freq F,...           frequencies in Hz (default: the band grid of the problem)\n"};

static const cli_option *const OPTIONS[] = {&FREQ, NULL};
const command_info envelope_info = {
    "envelope", "[--freq F,...] [options]",
    "Upper envelope E(f) = max over the response points of |H(x_k, f)|, with the position of\n"
    "the maximum; response points every analysis.response_step_m, both ends included.",
    OPTIONS, ""};

int cmd_envelope(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &envelope_info, NULL);
  if (rc >= 0) return rc;
  double *f = NULL, *val = NULL, *pos = NULL;
  size_t nf = 0;
  output o = {0};
  eqtune_error err;
  s.progress.what = "envelope, frequency";
  if ((rc = frequencies(&s, &f, &nf)) != 0) goto done;
  val = malloc(nf * sizeof *val);
  pos = malloc(nf * sizeof *pos);
  if (!val || !pos || output_open(&o) != 0) {
    error_msg("out of memory");
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_envelope_at(s.ws, nf, f, val, pos, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  if (s.opt.format == FORMAT_JSON) {
    json_writer w;
    json_init(&w, &o);
    json_begin_object(&w);
    json_key(&w, "frequency_Hz");
    json_numbers(&w, nf, f, 1);
    json_key(&w, "value");
    json_numbers(&w, nf, val, 1);
    json_key(&w, "position_m");
    json_numbers(&w, nf, pos, 1);
    json_end_object(&w);
    json_finish(&w);
  } else {
    const eqtune_quantity q = s.problem->analysis.quantity;
    /* the CSV's column names; the unit in the title line */
    const record_column cols[] = {{"frequency_Hz", "%.4f", 0, 12}, {"value", "%.6e", 0, 16},
                                  {"position_m", "%.3f", 0, 10}};
    if (s.opt.format == FORMAT_TABLE)
      fprintf(o.mem, "# upper envelope of the %s over the body [%s]\n", eqtune_quantity_name(q),
              eqtune_quantity_unit(q));
    record_table t;
    record_begin(&t, &o, s.opt.format, 3, cols, 1);
    for (size_t i = 0; i < nf; i++) {
      record_number(&t, f[i]);
      record_number(&t, val[i]);
      record_number(&t, pos[i]);
      record_end_row(&t);
    }
    record_end(&t);
  }
  rc = finish(&s, &o);
done:
  free(f);
  free(val);
  free(pos);
  session_end(&s);
  return rc;
}
