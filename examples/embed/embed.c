/* examples/embed: eqtune as a library. Loads a problem file, evaluates the envelope of the
 * body's response over the analysis band and prints its two main peaks.
 *
 *   embed PROBLEM.cfg [KEY=VALUE ...]     e.g. embed problems/paper.cfg equipment.eq1.frequency_Hz=9
 *
 * Build it against an installed eqtune with CMake (CMakeLists.txt: find_package(eqtune)) or
 * with make (Makefile: pkg-config eqtune). */
#include <stdio.h>

#include <eqtune/eqtune.h>

static void print_peak(const char *name, int has, const eqtune_peak *p, const char *unit) {
  if (!has) {
    printf("%-6s none\n", name);
    return;
  }
  printf("%-6s %8.3f Hz  %.6g %s at x = %.2f m (prominence %.3g)\n", name, p->frequency_Hz,
         p->value, unit, p->position_m, p->prominence);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s PROBLEM.cfg [KEY=VALUE ...]\n", argv[0]);
    return 2;
  }
  eqtune_error err;
  eqtune_problem *problem = NULL;
  if (eqtune_problem_load(argv[1], (size_t)(argc - 2), (const char *const *)(argv + 2), &problem,
                          &err) != EQTUNE_OK) {
    fprintf(stderr, "embed: %s\n", err.msg);
    return 2;
  }
  const eqtune_objective_spec spec = {.kind = EQTUNE_OBJECTIVE_ENVELOPE_MAX, .weights = {1, 1}};
  double value;
  eqtune_envelope_summary r;
  if (eqtune_objective_evaluate(&problem->vehicle, &problem->analysis, &spec, &value, &r, &err) !=
      EQTUNE_OK) {
    fprintf(stderr, "embed: %s\n", err.msg);
    eqtune_problem_destroy(problem);
    return 1;
  }
  static const char *const units[] = {"m/m", "(m/s)/m", "(m/s^2)/m"};
  const int q = (int)problem->analysis.quantity;
  const char *unit = q >= 0 && q < 3 ? units[q] : "";
  printf("eqtune %s (headers %s): %s, %s, %.4g-%.4g Hz\n", eqtune_version(),
         EQTUNE_VERSION_STRING, problem->path, eqtune_quantity_name(problem->analysis.quantity),
         problem->analysis.band_Hz[0], problem->analysis.band_Hz[1]);
  print_peak("peak1", r.has_peak1, &r.peak1, unit);
  print_peak("peak2", r.has_peak2, &r.peak2, unit);
  printf("envelope_max %.6g %s at %.3f Hz, x = %.2f m; %zu peaks\n", r.envelope_max, unit,
         r.envelope_max_frequency_Hz, r.envelope_max_position_m, r.peak_count);
  eqtune_problem_destroy(problem);
  return 0;
}
