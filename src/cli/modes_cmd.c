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

/* The modes found and their description from the shape (modes.h). */
typedef struct {
  const eqtune_model *model;
  const eqtune_vehicle *v;
  double *fr;             /* [n] Hz, ascending */
  size_t n;
  eqtune_mode_info *info; /* [n] */
  double *unit_energy;    /* [n nu]: the scratch info's shares point into */
  size_t *named;          /* [nu]: the units a label names */
  char *label;
  size_t label_size;
} modes_result;

static void modes_json(output *o, const modes_result *z) {
  const eqtune_vehicle *v = z->v;
  json_writer w;
  json_init(&w, o);
  json_begin_object(&w);
  json_key(&w, "frequencies_Hz");
  json_numbers(&w, z->n, z->fr, 1);
  json_key(&w, "modes");
  json_begin_array(&w);
  for (size_t i = 0; i < z->n; i++) {
    const eqtune_mode_info *m = &z->info[i];
    json_begin_object(&w);
    json_key_number(&w, "frequency_Hz", z->fr[i]);
    json_key_string(&w, "kind", eqtune_mode_kind_name(m->kind));
    json_key_integer(&w, "order", m->order);
    json_key(&w, "unit");
    if (m->unit >= 0) json_string(&w, v->equipment[m->unit].name);
    else json_null(&w);
    json_key(&w, "units");
    json_begin_array(&w);
    const size_t nn = eqtune_mode_named_units(z->model, m, z->named);
    for (size_t k = 0; k < nn; k++) json_string(&w, v->equipment[z->named[k]].name);
    json_end_array(&w);
    eqtune_mode_label(z->model, m, z->label, z->label_size);
    json_key_string(&w, "label", z->label);
    json_key(&w, "energy_share");
    json_begin_object(&w);
    json_key_number(&w, "body", m->energy_body);
    json_key_number(&w, "bogie1", m->energy_bogie[0]);
    json_key_number(&w, "bogie2", m->energy_bogie[1]);
    for (size_t j = 0; j < v->equipment_count; j++) json_key_number(&w, v->equipment[j].name, m->energy_unit[j]);
    json_end_object(&w);
    json_end_object(&w);
  }
  json_end_array(&w);
  json_end_object(&w);
  json_finish(&w);
}

/* The units the label of mode m names, "eq1+eq3", into z->label. */
static void named_units_text(const modes_result *z, const eqtune_mode_info *m) {
  size_t used = 0;
  const size_t nn = eqtune_mode_named_units(z->model, m, z->named);
  z->label[0] = '\0';
  for (size_t k = 0; k < nn; k++) {
    const int wr = snprintf(z->label + used, z->label_size - used, "%s%s", k ? "+" : "", z->v->equipment[z->named[k]].name);
    if (wr > 0) used += (size_t)wr;
  }
}

static void modes_records(output *o, output_format format, const modes_result *z) {
  static const record_column cols[] = {{"mode", NULL, 0, 4},       {"frequency_Hz", "%.4f", 0, 14},
                                       {"kind", NULL, 1, 12},      {"order", NULL, 0, 5},
                                       {"unit", NULL, 1, 4},       {"body_share", "%.3f", 0, 10},
                                       {"bogie_share", "%.3f", 0, 11}, {"unit_share", "%.3f", 0, 10}};
  if (format == FORMAT_TABLE)
    fputs("# undamped natural frequencies (wheelsets fixed), labelled from the mode shape; shares\n"
          "# of the kinetic energy: body (with rigid units), both bogie frames, the elastic units\n", o->mem);
  record_table t;
  record_begin(&t, o, format, 8, cols, 0);
  for (size_t i = 0; i < z->n; i++) {
    const eqtune_mode_info *m = &z->info[i];
    double units = 0.0;
    for (size_t j = 0; j < z->v->equipment_count; j++) units += m->energy_unit[j];
    record_integer(&t, (long long)(i + 1));
    record_number(&t, z->fr[i]);
    record_text(&t, eqtune_mode_kind_name(m->kind));
    record_integer(&t, m->order);
    named_units_text(z, m);
    record_text(&t, z->label);
    record_number(&t, m->energy_body);
    record_number(&t, m->energy_bogie[0] + m->energy_bogie[1]);
    record_number(&t, units);
    record_end_row(&t);
  }
  record_end(&t);
}

/* Room for the description of the n modes found: a label names at most every unit (room for
 * all the names, the separators and the kind). 0 or EXIT_FAILURE_OTHER. */
static int modes_alloc(modes_result *z) {
  const size_t n = z->n, nu = z->v->equipment_count;
  z->info = calloc(n ? n : 1, sizeof *z->info);
  z->unit_energy = calloc((n ? n : 1) * (nu ? nu : 1), sizeof *z->unit_energy);
  z->label_size = 64;
  for (size_t j = 0; j < nu; j++) z->label_size += strlen(z->v->equipment[j].name) + 3;
  z->named = malloc((nu ? nu : 1) * sizeof *z->named);
  z->label = malloc(z->label_size);
  return z->info && z->unit_energy && z->named && z->label ? 0 : EXIT_FAILURE_OTHER;
}

int cmd_modes(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &modes_info, NULL);
  if (rc >= 0) return rc;
  output o = {0};
  eqtune_error err;
  modes_result z = {.model = s.model, .v = &s.problem->vehicle};
  z.fr = malloc((size_t)s.opt.count * sizeof *z.fr);
  if (!z.fr || output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_modes(s.model, (size_t)s.opt.count, s.opt.max_Hz, z.fr, &z.n, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  /* fewer modes exist below --max-Hz and the solver's limit than asked for: not an error (the
   * list is complete up to there), but say so, since the document alone cannot tell */
  if (z.n < (size_t)s.opt.count)
    fprintf(stderr, "eqtune: note: found %zu modes, fewer than the %ld asked for: the next lies "
            "above %sthe highest frequency the solver handles for this body (kappa*L = 300)\n",
            z.n, s.opt.count, s.opt.max_Hz > 0 ? "--max-Hz or " : "");
  if ((rc = modes_alloc(&z)) != 0) goto done;
  /* each mode labelled from its shape, with the kinetic-energy shares (modes.h) */
  if (z.n && eqtune_modes_describe(s.model, z.n, z.fr, z.info, z.unit_energy, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  if (s.opt.format == FORMAT_JSON) modes_json(&o, &z);
  else modes_records(&o, s.opt.format, &z);
  rc = finish(&s, &o);
done:
  free(z.info);
  free(z.unit_energy);
  free(z.named);
  free(z.label);
  free(z.fr);
  session_end(&s);
  return rc;
}
