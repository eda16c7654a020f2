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

/* The response of the body at the points, and of the components with --components. */
typedef struct {
  const eqtune_vehicle *v;
  eqtune_quantity q;
  double *f, *x, *h; /* [nf], [nx], [2 nf nx]: point k of frequency i at h[2 (nx i + k)] */
  size_t nf, nx;
  component_series *comp; /* [ncomp]: the bogie frames, then the units; NULL without --components */
  size_t ncomp;
} frf_result;

static void frf_free(frf_result *z) {
  for (size_t c = 0; z->comp && c < z->ncomp; c++) {
    free(z->comp[c].abs_reim);
    free(z->comp[c].rel_reim);
  }
  free(z->comp);
  free(z->f);
  free(z->x);
  free(z->h);
}

/* The frequencies, the positions (--at, default the body centre) and the component series. 0 or
 * the exit status. */
static int frf_prepare(session *s, frf_result *z) {
  const double L = z->v->body.length_m;
  int rc = frequencies(s, &z->f, &z->nf);
  if (rc != 0) return rc;
  if (s->opt.at) {
    if ((rc = parse_list("frf", "--at", s->opt.at, 0.0, L, "positions on the body in m", &z->x, &z->nx))) return rc;
  } else {
    if (!(z->x = malloc(sizeof *z->x))) return EXIT_FAILURE_OTHER;
    z->x[0] = 0.5 * L;
    z->nx = 1;
  }
  if (!(z->h = malloc(2 * z->nf * z->nx * sizeof *z->h))) return EXIT_FAILURE_OTHER;
  if (!s->opt.components) return 0;
  z->ncomp = 2 + z->v->equipment_count;
  if (!(z->comp = calloc(z->ncomp, sizeof *z->comp))) return EXIT_FAILURE_OTHER;
  for (size_t c = 0; c < z->ncomp; c++) {
    component_series *k = &z->comp[c];
    k->abs_reim = malloc(2 * z->nf * sizeof(double));
    k->rel_reim = malloc(2 * z->nf * sizeof(double));
    if (!k->abs_reim || !k->rel_reim) return EXIT_FAILURE_OTHER;
    if (c < 2) {
      snprintf(k->name, sizeof k->name, "bogie%zu", c + 1);
      k->position_m = z->v->bogies.positions_m[c];
    } else {
      snprintf(k->name, sizeof k->name, "%s", z->v->equipment[c - 2].name);
      k->position_m = z->v->equipment[c - 2].position_m;
    }
  }
  return 0;
}

/* The body at every frequency, and each component's motion, absolute and relative to the body
 * where it is attached. 0, 1 after a solver failure (err), 2 out of memory. */
static int frf_solve(eqtune_solver *solver, frf_result *z, eqtune_error *err) {
  const size_t ne = z->v->equipment_count;
  double *bog = malloc(4 * sizeof *bog), *eq = malloc((2 * ne + 2) * sizeof *eq),
         *body = malloc((2 * (2 + ne)) * sizeof *body);
  int fail = !bog || !eq || !body ? 2 : 0;
  for (size_t i = 0; i < z->nf && !fail; i++) {
    if (eqtune_solver_frf(solver, z->f[i], z->q, &z->h[2 * z->nx * i], err) != EQTUNE_OK) fail = 1;
    if (fail || !z->comp) continue;
    if (eqtune_solver_attachments(solver, z->f[i], z->q, bog, eq, body, err) != EQTUNE_OK) {
      fail = 1;
      continue;
    }
    for (size_t c = 0; c < z->ncomp; c++) {
      const double *a = c < 2 ? &bog[2 * c] : &eq[2 * (c - 2)];
      z->comp[c].abs_reim[2 * i] = a[0];
      z->comp[c].abs_reim[2 * i + 1] = a[1];
      z->comp[c].rel_reim[2 * i] = a[0] - body[2 * c];
      z->comp[c].rel_reim[2 * i + 1] = a[1] - body[2 * c + 1];
    }
  }
  free(bog);
  free(eq);
  free(body);
  return fail;
}

static void frf_json(output *o, const frf_result *z) {
  json_writer w;
  json_init(&w, o);
  json_begin_object(&w);
  json_key_string(&w, "quantity", eqtune_quantity_name(z->q));
  json_key(&w, "frequency_Hz");
  json_numbers(&w, z->nf, z->f, 1);
  json_key(&w, "points");
  json_begin_array(&w);
  for (size_t k = 0; k < z->nx; k++) {
    json_begin_object(&w);
    json_key_number(&w, "x_m", z->x[k]);
    json_series(&w, z->nf, &z->h[2 * k], 2 * z->nx); /* point k of every frequency */
    json_end_object(&w);
  }
  json_end_array(&w);
  for (int kind = 0; z->comp && kind < 2; kind++) {
    json_key(&w, kind == 0 ? "bogies" : "equipment");
    json_begin_array(&w);
    for (size_t c = 0; c < z->ncomp; c++) {
      if ((c < 2) != (kind == 0)) continue;
      json_begin_object(&w);
      json_key_string(&w, "name", z->comp[c].name);
      json_key_number(&w, "position_m", z->comp[c].position_m);
      json_series(&w, z->nf, z->comp[c].abs_reim, 2);
      json_key(&w, "relative");
      json_begin_object(&w);
      json_series(&w, z->nf, z->comp[c].rel_reim, 2);
      json_end_object(&w);
      json_end_object(&w);
    }
    json_end_array(&w);
  }
  json_end_object(&w);
  json_finish(&w);
}

/* One row per frequency and point (then component): re, im, magnitude, phase. */
static void frf_records(output *o, output_format format, const frf_result *z) {
  static const record_column body_cols[] = {
      {"frequency_Hz", "%.4f", 0, 12}, {"x_m", "%.3f", 0, 10},      {"re", "%.6e", 0, 13},
      {"im", "%.6e", 0, 13},           {"magnitude", "%.6e", 0, 13}, {"phase_deg", "%.3f", 0, 10}};
  static const record_column comp_cols[] = {
      {"frequency_Hz", "%.4f", 0, 12},      {"item", NULL, 1, 10},
      {"x_m", "%.3f", 0, 10},               {"re", "%.6e", 0, 13},
      {"im", "%.6e", 0, 13},                {"magnitude", "%.6e", 0, 13},
      {"phase_deg", "%.3f", 0, 10},         {"relative_magnitude", "%.6e", 0, 14},
      {"relative_phase_deg", "%.3f", 0, 13}};
  const size_t nx = z->nx;
  const component_series *comp = z->comp;
  if (format == FORMAT_TABLE)
    fprintf(o->mem, "# %s per unit track amplitude [%s]%s\n", eqtune_quantity_name(z->q), eqtune_quantity_unit(z->q),
            comp ? "; relative = motion minus the body's where attached" : "");
  record_table t;
  record_begin(&t, o, format, comp ? 9 : 6, comp ? comp_cols : body_cols, 1);
  for (size_t i = 0; i < z->nf; i++) {
    for (size_t k = 0; k < nx + z->ncomp; k++) {
      const double *h = k < nx ? &z->h[2 * (nx * i + k)] : &comp[k - nx].abs_reim[2 * i];
      record_number(&t, z->f[i]);
      if (comp) record_text(&t, k < nx ? "body" : comp[k - nx].name);
      record_number(&t, k < nx ? z->x[k] : comp[k - nx].position_m);
      record_number(&t, h[0]);
      record_number(&t, h[1]);
      record_number(&t, hypot(h[0], h[1]));
      record_number(&t, phase_deg(h[0], h[1]));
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

int cmd_frf(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &frf_info, NULL);
  if (rc >= 0) return rc;
  frf_result z = {.v = &s.problem->vehicle, .q = s.problem->analysis.quantity};
  eqtune_solver *solver = NULL;
  output o = {0};
  eqtune_error err;
  if ((rc = frf_prepare(&s, &z)) != 0) goto done;
  if (eqtune_solver_create(s.model, z.nx, z.x, &solver, &err) != EQTUNE_OK) {
    error_msg("%s: %s", s.opt.problem, err.msg);
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  const int fail = frf_solve(solver, &z, &err);
  if (fail) {
    if (fail == 1) error_msg("%s: %s", s.opt.problem, err.msg);
    else error_msg("out of memory");
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (s.opt.format == FORMAT_JSON) frf_json(&o, &z);
  else frf_records(&o, s.opt.format, &z);
  rc = finish(&s, &o);
done:
  eqtune_solver_destroy(solver);
  frf_free(&z);
  session_end(&s);
  return rc;
}
