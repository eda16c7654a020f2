/* eqtune modes (interface spec §3): the undamped natural frequencies of the whole system. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/record.h"
#include "cli/session.h"
#include "eqtune/modes.h"

static const cli_option COUNT = {
    "count", 1, option_integer, offsetof(cli_options, count), 1, 1000, "an integer from 1 to 1000",
    "  --count N              how many (default 10, at most 1000)\n"};

static const cli_option MAX_HZ = {
    "max-Hz", 1, option_real, offsetof(cli_options, max_Hz), 0, INFINITY, "a frequency > 0",
    "  --max-Hz F             only frequencies up to F Hz\n"};

static const cli_option *const OPTIONS[] = {&COUNT, &MAX_HZ, NULL};
const command_info modes_info = {
    "modes", "[--count N] [--max-Hz F] [options]",
    "Undamped natural frequencies of the whole system (body, bogies, elastic equipment;\n"
    "wheelsets fixed), ascending: exact roots of the Green's-function characteristic\n"
    "determinant, bracketed by an independent finite-element model.",
    OPTIONS, ""};

int cmd_modes(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &modes_info);
  if (rc >= 0) {
    session_end(&s);
    return rc;
  }
  output o = {0};
  eqtune_error err;
  double *fr = malloc((size_t)s.opt.count * sizeof *fr);
  eqtune_mode_info *info = NULL;
  double *unit_energy = NULL;
  size_t *named = NULL;
  char *label = NULL;
  size_t n = 0;
  if (!fr || output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_modes(s.model, (size_t)s.opt.count, s.opt.max_Hz, fr, &n, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  /* fewer modes exist below --max-Hz and the solver's limit than asked for: not an error (the
   * list is complete up to there), but say so, since the document alone cannot tell */
  if (n < (size_t)s.opt.count)
    fprintf(stderr, "eqtune: note: found %zu modes, fewer than the %ld asked for: the next lies "
            "above %sthe highest frequency the solver handles for this body (kappa*L = 300)\n",
            n, s.opt.count, s.opt.max_Hz > 0 ? "--max-Hz or " : "");
  /* each mode labelled from its shape, with the kinetic-energy shares (modes.h) */
  const eqtune_vehicle *v = &s.problem->vehicle;
  const size_t nu = v->equipment_count;
  info = calloc(n ? n : 1, sizeof *info);
  unit_energy = calloc((n ? n : 1) * (nu ? nu : 1), sizeof *unit_energy);
  /* a label names at most every unit: room for all the names, the separators and the kind */
  size_t label_size = 64;
  for (size_t j = 0; j < nu; j++) label_size += strlen(v->equipment[j].name) + 3;
  named = malloc((nu ? nu : 1) * sizeof *named);
  label = malloc(label_size);
  if (!info || !unit_energy || !named || !label) { rc = EXIT_FAILURE_OTHER; goto done; }
  if (n && eqtune_modes_describe(s.model, n, fr, info, unit_energy, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  if (s.opt.format == FORMAT_JSON) {
    json_writer w;
    json_init(&w, &o);
    json_begin_object(&w);
    json_key(&w, "frequencies_Hz");
    json_numbers(&w, n, fr, 1);
    json_key(&w, "modes");
    json_begin_array(&w);
    for (size_t i = 0; i < n; i++) {
      json_begin_object(&w);
      json_key_number(&w, "frequency_Hz", fr[i]);
      json_key_string(&w, "kind", eqtune_mode_kind_name(info[i].kind));
      json_key_integer(&w, "order", info[i].order);
      json_key(&w, "unit");
      if (info[i].unit >= 0) json_string(&w, v->equipment[info[i].unit].name);
      else json_null(&w);
      json_key(&w, "units");
      json_begin_array(&w);
      const size_t nn = eqtune_mode_named_units(s.model, &info[i], named);
      for (size_t k = 0; k < nn; k++) json_string(&w, v->equipment[named[k]].name);
      json_end_array(&w);
      eqtune_mode_label(s.model, &info[i], label, label_size);
      json_key_string(&w, "label", label);
      json_key(&w, "energy_share");
      json_begin_object(&w);
      json_key_number(&w, "body", info[i].energy_body);
      json_key_number(&w, "bogie1", info[i].energy_bogie[0]);
      json_key_number(&w, "bogie2", info[i].energy_bogie[1]);
      for (size_t j = 0; j < nu; j++) json_key_number(&w, v->equipment[j].name, info[i].energy_unit[j]);
      json_end_object(&w);
      json_end_object(&w);
    }
    json_end_array(&w);
    json_end_object(&w);
    json_finish(&w);
  } else {
    static const record_column cols[] = {{"mode", NULL, 0, 4},       {"frequency_Hz", "%.4f", 0, 14},
                                         {"kind", NULL, 1, 12},      {"order", NULL, 0, 5},
                                         {"unit", NULL, 1, 4},       {"body_share", "%.3f", 0, 10},
                                         {"bogie_share", "%.3f", 0, 11}, {"unit_share", "%.3f", 0, 10}};
    if (s.opt.format == FORMAT_TABLE)
      fputs("# undamped natural frequencies (wheelsets fixed), labelled from the mode shape; shares\n"
            "# of the kinetic energy: body (with rigid units), both bogie frames, the elastic units\n", o.mem);
    record_table t;
    record_begin(&t, &o, s.opt.format, 8, cols, 0);
    for (size_t i = 0; i < n; i++) {
      double units = 0.0;
      for (size_t j = 0; j < nu; j++) units += info[i].energy_unit[j];
      record_integer(&t, (long long)(i + 1));
      record_number(&t, fr[i]);
      record_text(&t, eqtune_mode_kind_name(info[i].kind));
      record_integer(&t, info[i].order);
      /* the units the label names, "eq1+eq3" */
      size_t used = 0;
      const size_t nn = eqtune_mode_named_units(s.model, &info[i], named);
      label[0] = '\0';
      for (size_t k = 0; k < nn; k++) {
        const int wr = snprintf(label + used, label_size - used, "%s%s", k ? "+" : "",
                                v->equipment[named[k]].name);
        if (wr > 0) used += (size_t)wr;
      }
      record_text(&t, label);
      record_number(&t, info[i].energy_body);
      record_number(&t, info[i].energy_bogie[0] + info[i].energy_bogie[1]);
      record_number(&t, units);
      record_end_row(&t);
    }
    record_end(&t);
  }
  rc = finish(&s, &o);
done:
  free(info);
  free(unit_energy);
  free(named);
  free(label);
  free(fr);
  session_end(&s);
  return rc;
}
