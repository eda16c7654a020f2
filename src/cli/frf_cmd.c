/* eqtune frf (interface spec §3): the complex response H(x, f) at points of the body, and with
 * --components that of the bogie frames and equipment units. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cli/record.h"
#include "cli/session.h"
#include "eqtune/solver.h"

static const cli_option AT = {
    "at", 1, option_text, offsetof(cli_options, at), 0, 0, NULL,
    "  --at X,...             response positions in m (default: the body centre)\n"};

static const cli_option FREQ = {
    "freq", 1, option_text, offsetof(cli_options, freq), 0, 0, NULL,
    "  --freq F,...           frequencies in Hz (default: the band grid of the problem)\n"};

static const cli_option COMPONENTS = {
    "components", 0, option_flag, offsetof(cli_options, components), 0, 0, NULL,
    "  --components           also the bogie frames and equipment units, and their motion\n"
    "                         relative to the body where they are attached\n"};

static const cli_option *const OPTIONS[] = {&AT, &FREQ, &COMPONENTS, NULL};
const command_info frf_info = {
    "frf", "[--at X,...] [--freq F,...] [--components] [options]",
    "Complex frequency response H(x, f) of the body per unit track amplitude, for the problem's\n"
    "quantity (displacement, velocity = i*omega*H, acceleration = -omega^2*H).",
    OPTIONS, ""};

typedef struct {
  char name[EQTUNE_NAME_SIZE];
  double position_m;
  double *abs_reim; /* 2·nf: absolute motion */
  double *rel_reim; /* 2·nf: relative to the body at the attachment */
} component_series;

/* "re", "im", "magnitude", "phase_deg" of a series (stride 2 in reim). */
static void json_series(json_writer *w, size_t nf, const double *reim, size_t stride) {
  json_key(w, "re");
  json_numbers(w, nf, reim, stride);
  json_key(w, "im");
  json_numbers(w, nf, reim + 1, stride);
  json_key(w, "magnitude");
  json_begin_array(w);
  for (size_t i = 0; i < nf; i++) json_number(w, hypot(reim[stride * i], reim[stride * i + 1]));
  json_end_array(w);
  json_key(w, "phase_deg");
  json_begin_array(w);
  for (size_t i = 0; i < nf; i++) json_number(w, phase_deg(reim[stride * i], reim[stride * i + 1]));
  json_end_array(w);
}

int cmd_frf(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &frf_info);
  if (rc >= 0) {
    session_end(&s);
    return rc;
  }
  const eqtune_vehicle *v = &s.problem->vehicle;
  const double L = v->body.length_m;
  const eqtune_quantity q = s.problem->analysis.quantity;
  double *f = NULL, *x = NULL, *h = NULL;
  size_t nf = 0, nx = 0;
  eqtune_solver *solver = NULL;
  component_series *comp = NULL;
  size_t ncomp = 0;
  output o = {0};
  eqtune_error err;
  if ((rc = frequencies(&s, &f, &nf)) != 0) goto done;
  if (s.opt.at) {
    if ((rc = parse_list("frf", "--at", s.opt.at, 0.0, L, "positions on the body in m", &x, &nx)))
      goto done;
  } else {
    x = malloc(sizeof *x);
    if (!x) { rc = EXIT_FAILURE_OTHER; goto done; }
    x[0] = 0.5 * L;
    nx = 1;
  }
  h = malloc(2 * nf * nx * sizeof *h);
  if (!h || eqtune_solver_create(s.model, nx, x, &solver, &err) != EQTUNE_OK) {
    if (h) error_msg("%s: %s", s.opt.problem, err.msg);
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (s.opt.components) {
    ncomp = 2 + v->equipment_count;
    comp = calloc(ncomp, sizeof *comp);
    if (!comp) { rc = EXIT_FAILURE_OTHER; goto done; }
    for (size_t c = 0; c < ncomp; c++) {
      comp[c].abs_reim = malloc(2 * nf * sizeof(double));
      comp[c].rel_reim = malloc(2 * nf * sizeof(double));
      if (!comp[c].abs_reim || !comp[c].rel_reim) { rc = EXIT_FAILURE_OTHER; goto done; }
      if (c < 2) {
        snprintf(comp[c].name, sizeof comp[c].name, "bogie%zu", c + 1);
        comp[c].position_m = v->bogies.positions_m[c];
      } else {
        snprintf(comp[c].name, sizeof comp[c].name, "%s", v->equipment[c - 2].name);
        comp[c].position_m = v->equipment[c - 2].position_m;
      }
    }
  }
  {
    double *bog = malloc(4 * sizeof *bog), *eq = malloc((2 * v->equipment_count + 2) * sizeof *eq),
           *body = malloc((2 * (2 + v->equipment_count)) * sizeof *body);
    int fail = !bog || !eq || !body;
    for (size_t i = 0; i < nf && !fail; i++) {
      if (eqtune_solver_frf(solver, f[i], q, &h[2 * nx * i], &err) != EQTUNE_OK) { fail = 2; break; }
      if (comp) {
        if (eqtune_solver_attachments(solver, f[i], q, bog, eq, body, &err) != EQTUNE_OK) { fail = 2; break; }
        for (size_t c = 0; c < ncomp; c++) {
          const double *a = c < 2 ? &bog[2 * c] : &eq[2 * (c - 2)];
          comp[c].abs_reim[2 * i] = a[0];
          comp[c].abs_reim[2 * i + 1] = a[1];
          comp[c].rel_reim[2 * i] = a[0] - body[2 * c];
          comp[c].rel_reim[2 * i + 1] = a[1] - body[2 * c + 1];
        }
      }
    }
    free(bog);
    free(eq);
    free(body);
    if (fail) {
      if (fail == 2) error_msg("%s: %s", s.opt.problem, err.msg);
      else error_msg("out of memory");
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
  }
  if (output_open(&o) != 0) { rc = EXIT_FAILURE_OTHER; goto done; }
  if (s.opt.format == FORMAT_JSON) {
    json_writer w;
    json_init(&w, &o);
    json_begin_object(&w);
    json_key_string(&w, "quantity", eqtune_quantity_name(q));
    json_key(&w, "frequency_Hz");
    json_numbers(&w, nf, f, 1);
    json_key(&w, "points");
    json_begin_array(&w);
    for (size_t k = 0; k < nx; k++) {
      json_begin_object(&w);
      json_key_number(&w, "x_m", x[k]);
      json_series(&w, nf, &h[2 * k], 2 * nx); /* point k of every frequency */
      json_end_object(&w);
    }
    json_end_array(&w);
    if (comp) {
      for (int kind = 0; kind < 2; kind++) {
        json_key(&w, kind == 0 ? "bogies" : "equipment");
        json_begin_array(&w);
        for (size_t c = 0; c < ncomp; c++) {
          if ((c < 2) != (kind == 0)) continue;
          json_begin_object(&w);
          json_key_string(&w, "name", comp[c].name);
          json_key_number(&w, "position_m", comp[c].position_m);
          json_series(&w, nf, comp[c].abs_reim, 2);
          json_key(&w, "relative");
          json_begin_object(&w);
          json_series(&w, nf, comp[c].rel_reim, 2);
          json_end_object(&w);
          json_end_object(&w);
        }
        json_end_array(&w);
      }
    }
    json_end_object(&w);
    json_finish(&w);
  } else {
    static const record_column body_cols[] = {
        {"frequency_Hz", "%.4f", 0, 12}, {"x_m", "%.3f", 0, 10},      {"re", "%.6e", 0, 13},
        {"im", "%.6e", 0, 13},           {"magnitude", "%.6e", 0, 13}, {"phase_deg", "%.3f", 0, 10}};
    static const record_column comp_cols[] = {
        {"frequency_Hz", "%.4f", 0, 12},      {"item", NULL, 1, 10},
        {"x_m", "%.3f", 0, 10},               {"re", "%.6e", 0, 13},
        {"im", "%.6e", 0, 13},                {"magnitude", "%.6e", 0, 13},
        {"phase_deg", "%.3f", 0, 10},         {"relative_magnitude", "%.6e", 0, 14},
        {"relative_phase_deg", "%.3f", 0, 13}};
    if (s.opt.format == FORMAT_TABLE)
      fprintf(o.mem, "# %s per unit track amplitude [%s]%s\n", eqtune_quantity_name(q),
              quantity_unit(q), comp ? "; relative = motion minus the body's where attached" : "");
    record_table t;
    record_begin(&t, &o, s.opt.format, comp ? 9 : 6, comp ? comp_cols : body_cols, 1);
    for (size_t i = 0; i < nf; i++) {
      for (size_t k = 0; k < nx + ncomp; k++) {
        const double *z = k < nx ? &h[2 * (nx * i + k)] : &comp[k - nx].abs_reim[2 * i];
        record_number(&t, f[i]);
        if (comp) record_text(&t, k < nx ? "body" : comp[k - nx].name);
        record_number(&t, k < nx ? x[k] : comp[k - nx].position_m);
        record_number(&t, z[0]);
        record_number(&t, z[1]);
        record_number(&t, hypot(z[0], z[1]));
        record_number(&t, phase_deg(z[0], z[1]));
        if (comp && k >= nx) {
          const double *r = &comp[k - nx].rel_reim[2 * i];
          record_number(&t, hypot(r[0], r[1]));
          record_number(&t, phase_deg(r[0], r[1]));
        }
        record_end_row(&t);
      }
    }
    record_end(&t);
  }
  rc = finish(&s, &o);
done:
  if (comp)
    for (size_t c = 0; c < ncomp; c++) { free(comp[c].abs_reim); free(comp[c].rel_reim); }
  free(comp);
  eqtune_solver_destroy(solver);
  free(f);
  free(x);
  free(h);
  session_end(&s);
  return rc;
}
