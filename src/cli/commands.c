/* The commands frf, envelope, peaks, modes (interface spec §3). Each parses its options,
 * loads the problem (with --set overrides), computes, and writes one document in the chosen
 * format; every error is one message on stderr and an exit status. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/session.h"
#include "eqtune/modes.h"
#include "eqtune/solver.h"

/* ---- frf ------------------------------------------------------------------------------- */

static const command_info FRF_INFO = {
    "frf", "[--at X,...] [--freq F,...] [--components] [options]",
    "Complex frequency response H(x, f) of the body per unit track amplitude, for the problem's\n"
    "quantity (displacement, velocity = i*omega*H, acceleration = -omega^2*H).",
    "  --at X,...             response positions in m (default: the body centre)\n"
    "  --freq F,...           frequencies in Hz (default: the band grid of the problem)\n"
    "  --components           also the bogie frames and equipment units, and their motion\n"
    "                         relative to the body where they are attached\n",
    1, 1, 0, 1, 0, 0};

typedef struct {
  const char *kind; /* "bogie" or "equipment" */
  char name[EQTUNE_NAME_SIZE];
  double position_m;
  double *abs_reim; /* 2·nf: absolute motion */
  double *rel_reim; /* 2·nf: relative to the body at the attachment */
} component_series;

static void json_series(output *o, size_t nf, const double *reim) {
  FILE *m = o->mem;
  fputs("\"re\": ", m);
  out_json_array(o, nf, reim, 2);
  fputs(", \"im\": ", m);
  out_json_array(o, nf, reim + 1, 2);
  fputs(", \"magnitude\": [", m);
  for (size_t i = 0; i < nf; i++) {
    if (i) fputs(", ", m);
    out_num(o, hypot(reim[2 * i], reim[2 * i + 1]));
  }
  fputs("], \"phase_deg\": [", m);
  for (size_t i = 0; i < nf; i++) {
    if (i) fputs(", ", m);
    out_num(o, phase_deg(reim[2 * i], reim[2 * i + 1]));
  }
  fputc(']', m);
}

static int cmd_frf(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &FRF_INFO);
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
    error_msg("out of memory");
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
        comp[c].kind = "bogie";
        snprintf(comp[c].name, sizeof comp[c].name, "bogie%zu", c + 1);
        comp[c].position_m = v->bogies.positions_m[c];
      } else {
        comp[c].kind = "equipment";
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
  FILE *m = o.mem;
  if (s.opt.format == FORMAT_JSON) {
    fputs("{\"quantity\": ", m);
    out_json_string(&o, eqtune_quantity_name(q));
    fputs(", \"frequency_Hz\": ", m);
    out_json_array(&o, nf, f, 1);
    fputs(", \"points\": [", m);
    for (size_t k = 0; k < nx; k++) {
      fputs(k ? ", {\"x_m\": " : "{\"x_m\": ", m);
      out_num(&o, x[k]);
      fputs(", ", m);
      /* the series of point k: stride 2·nx in h */
      double *series = malloc(2 * nf * sizeof *series);
      if (!series) { output_discard(&o); rc = EXIT_FAILURE_OTHER; goto done; }
      for (size_t i = 0; i < nf; i++) {
        series[2 * i] = h[2 * (nx * i + k)];
        series[2 * i + 1] = h[2 * (nx * i + k) + 1];
      }
      json_series(&o, nf, series);
      free(series);
      fputc('}', m);
    }
    fputc(']', m);
    if (comp) {
      for (int kind = 0; kind < 2; kind++) {
        fputs(kind == 0 ? ", \"bogies\": [" : ", \"equipment\": [", m);
        int first = 1;
        for (size_t c = 0; c < ncomp; c++) {
          if ((c < 2) != (kind == 0)) continue;
          fputs(first ? "{\"name\": " : ", {\"name\": ", m);
          first = 0;
          out_json_string(&o, comp[c].name);
          fputs(", \"position_m\": ", m);
          out_num(&o, comp[c].position_m);
          fputs(", ", m);
          json_series(&o, nf, comp[c].abs_reim);
          fputs(", \"relative\": {", m);
          json_series(&o, nf, comp[c].rel_reim);
          fputs("}}", m);
        }
        fputc(']', m);
      }
    }
    fputs("}\n", m);
  } else {
    const int csv = s.opt.format == FORMAT_CSV;
    if (csv)
      fputs(comp ? "frequency_Hz,item,x_m,re,im,magnitude,phase_deg,relative_magnitude,relative_phase_deg\n"
                 : "frequency_Hz,x_m,re,im,magnitude,phase_deg\n", m);
    else
      fprintf(m, "# %s per unit track amplitude [%s]%s\n%12s %-10s %10s %13s %13s %13s %10s%s\n",
              eqtune_quantity_name(q), quantity_unit(q),
              comp ? "; relative = motion minus the body's where attached" : "", "frequency_Hz",
              comp ? "item" : "", "x_m", "re", "im", "magnitude", "phase_deg",
              comp ? "  rel_magnitude rel_phase_deg" : "");
    for (size_t i = 0; i < nf; i++) {
      for (size_t k = 0; k < nx + ncomp; k++) {
        const double *z = k < nx ? &h[2 * (nx * i + k)] : &comp[k - nx].abs_reim[2 * i];
        const double pos = k < nx ? x[k] : comp[k - nx].position_m;
        const char *item = k < nx ? "body" : comp[k - nx].name;
        const double mag = hypot(z[0], z[1]), ph = phase_deg(z[0], z[1]);
        if (csv) {
          out_num(&o, f[i]);
          if (comp) fprintf(m, ",%s", item);
          fputc(',', m); out_num(&o, pos);
          fputc(',', m); out_num(&o, z[0]);
          fputc(',', m); out_num(&o, z[1]);
          fputc(',', m); out_num(&o, mag);
          fputc(',', m); out_num(&o, ph);
          if (comp) {
            if (k < nx) fputs(",,", m);
            else {
              const double *r = &comp[k - nx].rel_reim[2 * i];
              fputc(',', m); out_num(&o, hypot(r[0], r[1]));
              fputc(',', m); out_num(&o, phase_deg(r[0], r[1]));
            }
          }
          fputc('\n', m);
        } else {
          fprintf(m, "%12.4f %-10.10s %10.3f %13.6e %13.6e %13.6e %10.3f", f[i], comp ? item : "",
                  pos, z[0], z[1], mag, ph);
          if (comp && k >= nx) {
            const double *r = &comp[k - nx].rel_reim[2 * i];
            fprintf(m, " %14.6e %13.3f", hypot(r[0], r[1]), phase_deg(r[0], r[1]));
          }
          fputc('\n', m);
        }
      }
    }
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

/* ---- envelope ---------------------------------------------------------------------------- */

static const command_info ENVELOPE_INFO = {
    "envelope", "[--freq F,...] [options]",
    "Upper envelope E(f) = max over the response points of |H(x_k, f)|, with the position of\n"
    "the maximum; response points every analysis.response_step_m, both ends included.",
    "  --freq F,...           frequencies in Hz (default: the band grid of the problem)\n", 0, 1,
    0, 0, 0, 0};

static int cmd_envelope(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &ENVELOPE_INFO);
  if (rc >= 0) {
    session_end(&s);
    return rc;
  }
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
  FILE *m = o.mem;
  if (s.opt.format == FORMAT_JSON) {
    fputs("{\"frequency_Hz\": ", m);
    out_json_array(&o, nf, f, 1);
    fputs(", \"value\": ", m);
    out_json_array(&o, nf, val, 1);
    fputs(", \"position_m\": ", m);
    out_json_array(&o, nf, pos, 1);
    fputs("}\n", m);
  } else if (s.opt.format == FORMAT_CSV) {
    fputs("frequency_Hz,value,position_m\n", m);
    for (size_t i = 0; i < nf; i++) {
      out_num(&o, f[i]); fputc(',', m);
      out_num(&o, val[i]); fputc(',', m);
      out_num(&o, pos[i]); fputc('\n', m);
    }
  } else {
    const eqtune_quantity q = s.problem->analysis.quantity;
    char head[64];
    snprintf(head, sizeof head, "envelope [%s]", quantity_unit(q));
    fprintf(m, "# upper envelope of the %s over the body\n%12s %16s %10s\n",
            eqtune_quantity_name(q), "frequency_Hz", head, "position_m");
    for (size_t i = 0; i < nf; i++) fprintf(m, "%12.4f %16.6e %10.3f\n", f[i], val[i], pos[i]);
  }
  rc = finish(&s, &o);
done:
  free(f);
  free(val);
  free(pos);
  session_end(&s);
  return rc;
}

/* ---- peaks ------------------------------------------------------------------------------- */

static const command_info PEAKS_INFO = {
    "peaks", "[--at X,...] [options]",
    "Peaks of the envelope inside the band, each refined to 1e-4 Hz or better, with its\n"
    "topographic prominence; peak1 and peak2 (the two most prominent, by frequency) and\n"
    "envelope_max (the maximum over the closed band).",
    "  --at X,...             the envelope over these positions (m) only, instead of every\n"
    "                         analysis.response_step_m; one position gives the peaks of that\n"
    "                         point's own response curve\n",
    1, 0, 0, 0, 0, 0};

static int cmd_peaks(int argc, char **argv) {
  session s;
  int rc = session_begin(&s, argc, argv, &PEAKS_INFO);
  if (rc >= 0) {
    session_end(&s);
    return rc;
  }
  output o = {0};
  eqtune_error err;
  eqtune_objective_result r;
  const eqtune_peak *peaks;
  eqtune_envelope_ws *ws = s.ws;
  double *at = NULL;
  size_t n_at = 0;
  s.progress.what = "envelope, frequency";
  if (s.opt.at) {
    /* the envelope over the given points only */
    if ((rc = parse_list("peaks", "--at", s.opt.at, 0.0, s.problem->vehicle.body.length_m,
                         "positions on the body in m", &at, &n_at)) != 0)
      goto done;
    eqtune_envelope_ws *w = NULL;
    if (eqtune_envelope_ws_create_at(s.model, &s.problem->analysis, n_at, at, &w, &err) != EQTUNE_OK) {
      error_msg("%s: %s", s.opt.problem, err.msg);
      rc = EXIT_FAILURE_OTHER;
      goto done;
    }
    eqtune_envelope_ws_destroy(s.ws);
    s.ws = ws = w;
  }
  if (output_open(&o) != 0) {
    rc = EXIT_FAILURE_OTHER;
    goto done;
  }
  if (eqtune_objective_eval(ws, &r, &peaks, &err) != EQTUNE_OK) {
    rc = compute_failed(&s, &o, &err);
    goto done;
  }
  FILE *m = o.mem;
  if (s.opt.format == FORMAT_JSON) {
    fputs("{\"peaks\": [", m);
    for (size_t i = 0; i < r.peak_count; i++) {
      if (i) fputs(", ", m);
      json_peak(&o, &peaks[i]);
    }
    fputs("], \"peak1\": ", m);
    if (r.has_peak1) json_peak(&o, &r.peak1); else fputs("null", m);
    fputs(", \"peak2\": ", m);
    if (r.has_peak2) json_peak(&o, &r.peak2); else fputs("null", m);
    fputs(", \"envelope_max\": ", m);
    out_num(&o, r.envelope_max);
    fputs("}\n", m);
  } else if (s.opt.format == FORMAT_CSV) {
    fputs("label,frequency_Hz,value,position_m,prominence\n", m);
    for (size_t i = 0; i < r.peak_count; i++) {
      const char *label = r.has_peak1 && same_peak(&peaks[i], &r.peak1)   ? "peak1"
                          : r.has_peak2 && same_peak(&peaks[i], &r.peak2) ? "peak2"
                                                                          : "";
      fprintf(m, "%s,", label);
      out_num(&o, peaks[i].frequency_Hz); fputc(',', m);
      out_num(&o, peaks[i].value); fputc(',', m);
      out_num(&o, peaks[i].position_m); fputc(',', m);
      out_num(&o, peaks[i].prominence); fputc('\n', m);
    }
    fputs("envelope_max,", m);
    out_num(&o, r.envelope_max_frequency_Hz); fputc(',', m);
    out_num(&o, r.envelope_max); fputc(',', m);
    out_num(&o, r.envelope_max_position_m);
    fputs(",\n", m);
  } else {
    const eqtune_analysis *an = &s.problem->analysis;
    const char *unit = quantity_unit(an->quantity);
    fprintf(m, "# envelope peaks of the %s, band %g-%g Hz\n", eqtune_quantity_name(an->quantity),
            an->band_Hz[0], an->band_Hz[1]);
    fprintf(m, "%-6s %12s %14s %10s %14s\n", "", "frequency_Hz", "value", "position_m",
            "prominence");
    for (size_t i = 0; i < r.peak_count; i++) {
      const char *label = r.has_peak1 && same_peak(&peaks[i], &r.peak1)   ? "peak1"
                          : r.has_peak2 && same_peak(&peaks[i], &r.peak2) ? "peak2"
                                                                          : "";
      fprintf(m, "%-6s %12.4f %14.6e %10.3f %14.6e\n", label, peaks[i].frequency_Hz,
              peaks[i].value, peaks[i].position_m, peaks[i].prominence);
    }
    if (r.peak_count == 0) fputs("(no peak inside the band)\n", m);
    fprintf(m, "envelope_max = %.6e [%s] at %.4f Hz, x = %.3f m\n", r.envelope_max, unit,
            r.envelope_max_frequency_Hz, r.envelope_max_position_m);
  }
  rc = finish(&s, &o);
done:
  free(at);
  session_end(&s);
  return rc;
}

/* ---- modes ------------------------------------------------------------------------------- */

static const command_info MODES_INFO = {
    "modes", "[--count N] [--max-Hz F] [options]",
    "Undamped natural frequencies of the whole system (body, bogies, elastic equipment;\n"
    "wheelsets fixed), ascending: exact roots of the Green's-function characteristic\n"
    "determinant, bracketed by an independent finite-element model.",
    "  --count N              how many (default 10, at most 1000)\n"
    "  --max-Hz F             only frequencies up to F Hz\n",
    0, 0, 1, 0, 0, 0};

static int cmd_modes(int argc, char **argv) {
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
  /* fewer modes exist below --max-Hz and the solver's limit than asked for: not an error (the
   * list is complete up to there), but say so, since the document alone cannot tell */
  if (n < (size_t)s.opt.count)
    fprintf(stderr, "eqtune: note: found %zu modes, fewer than the %ld asked for: the next lies "
            "above %sthe highest frequency the solver handles for this body (kappa*L = 300)\n",
            n, s.opt.count, s.opt.max_Hz > 0 ? "--max-Hz or " : "");
  FILE *m = o.mem;
  if (s.opt.format == FORMAT_JSON) {
    fputs("{\"frequencies_Hz\": ", m);
    out_json_array(&o, n, fr, 1);
    fputs("}\n", m);
  } else if (s.opt.format == FORMAT_CSV) {
    fputs("mode,frequency_Hz\n", m);
    for (size_t i = 0; i < n; i++) {
      fprintf(m, "%zu,", i + 1);
      out_num(&o, fr[i]);
      fputc('\n', m);
    }
  } else {
    fputs("# undamped natural frequencies (wheelsets fixed)\n", m);
    fprintf(m, "%4s %14s\n", "mode", "frequency_Hz");
    for (size_t i = 0; i < n; i++) fprintf(m, "%4zu %14.6f\n", i + 1, fr[i]);
  }
  rc = finish(&s, &o);
done:
  free(fr);
  session_end(&s);
  return rc;
}

const command eqtune_commands[] = {
    {"frf", "complex frequency response at points of the body", cmd_frf},
    {"envelope", "upper envelope of the response over the body", cmd_envelope},
    {"peaks", "envelope peaks, peak1/peak2, envelope_max", cmd_peaks},
    {"modes", "undamped natural frequencies", cmd_modes},
    {"optimize", "best design under the layout constraints, with alternatives", cmd_optimize},
    {"tune", "recommended suspension frequencies for the layout as given", cmd_tune},
    {"pareto", "trade-off between peak1 and peak2 (epsilon-constraint sweep)", cmd_pareto},
    {"whatif", "the same evaluation before and after --set changes", cmd_whatif},
    {"sweep", "envelope peaks over a grid of designs (streamed, threads)", cmd_sweep},
};
const int eqtune_command_count = (int)(sizeof eqtune_commands / sizeof eqtune_commands[0]);
