/* eqtune modes (interface spec §3): the undamped natural frequencies of the whole system. */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>

#include "cli/record.h"
#include "cli/session.h"
#include "eqtune/modes.h"

static const command_info MODES_INFO = {
    "modes", "[--count N] [--max-Hz F] [options]",
    "Undamped natural frequencies of the whole system (body, bogies, elastic equipment;\n"
    "wheelsets fixed), ascending: exact roots of the Green's-function characteristic\n"
    "determinant, bracketed by an independent finite-element model.",
    "  --count N              how many (default 10, at most 1000)\n"
    "  --max-Hz F             only frequencies up to F Hz\n",
    0, 0, 1, 0, 0, 0};

int cmd_modes(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &MODES_INFO);
  if (rc >= 0) {
    session_end(&s);
    return rc;
  }
  output o = {0};
  eqtune_error err;
  double *fr = malloc((size_t)s.opt.count * sizeof *fr);
  size_t n = 0;
  if (!fr || output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_modes(s.model, (size_t)s.opt.count, s.opt.max_Hz, fr, &n, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  if (s.opt.format == FORMAT_JSON) {
    json_writer w;
    json_init(&w, &o);
    json_begin_object(&w);
    json_key(&w, "frequencies_Hz");
    json_numbers(&w, n, fr, 1);
    json_end_object(&w);
    json_finish(&w);
  } else {
    static const record_column cols[] = {{"mode", NULL, 0, 4}, {"frequency_Hz", "%.6f", 0, 14}};
    if (s.opt.format == FORMAT_TABLE)
      fputs("# undamped natural frequencies (wheelsets fixed)\n", o.mem);
    record_table t;
    record_begin(&t, &o, s.opt.format, 2, cols, 1);
    for (size_t i = 0; i < n; i++) {
      record_integer(&t, (long long)(i + 1));
      record_number(&t, fr[i]);
      record_end_row(&t);
    }
    record_end(&t);
  }
  rc = finish(&s, &o);
done:
  free(fr);
  session_end(&s);
  return rc;
}
