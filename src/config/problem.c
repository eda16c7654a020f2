/* Problem files (include/eqtune/config.h): load the source text, let libconfig parse it,
 * apply the --set overrides, then map and validate section by section.
 *
 * The key list, defaults and rules are documented for users in docs/problem-format.md; keep
 * the two in step. The files of this module:
 *   source.c            the text: reading, @include, the integer rewrite libconfig 1.5 needs
 *   reader.c            typed access and the one message FILE:LINE: KEY: found X, expected Y
 *   vehicle.c           body, bogies, equipment, excitation, analysis
 *   optimize_section.c  objective, variables, constraints, algorithm, pareto
 *   comfort_section.c   track, comfort (spec §4)
 *   robust_section.c    cases, scatter, optimize.cases (spec §5)
 *   overrides.c         --set KEY=VALUE on the parsed tree
 * Physical rules of the vehicle and the analysis are not repeated here: eqtune_vehicle_check
 * (model.c) and eqtune_analysis_check (envelope/analysis.c) decide, and this module only points
 * their findings at a line (spec §3, exit 2).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"

/* The top-level keys, and the section readers in the order they run: the vehicle first
 * (later sections refer to its units), then the analysis (checked against the body length),
 * then the optimize section. A new top-level section is one key here and one reader. */
static const char *const TOP_KEYS[] = {"body",     "bogies",   "equipment", "excitation",
                                       "analysis", "optimize", "track",    "comfort",
                                       "cases",    "scatter",  NULL};

typedef int (*section_reader)(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                              eqtune_problem *p);
static const section_reader READERS[] = {eqt_cfg_read_vehicle, eqt_cfg_read_analysis,
                                         eqt_cfg_read_optimize, eqt_cfg_read_robust,
                                         eqt_cfg_read_comfort,
                                         eqt_cfg_check_objective_needs,
                                         eqt_cfg_read_robust_objective};

static int read_problem(const eqtune_cfg_reader *rd, eqtune_problem *p) {
  eqtune_cfg_section top;
  eqt_cfg_sec_init(&top, rd, rd->root, "");
  if (!eqt_cfg_sec_known(&top, TOP_KEYS)) return 0;
  for (size_t i = 0; i < sizeof READERS / sizeof READERS[0]; i++)
    if (!READERS[i](rd, &top, p)) return 0;
  return 1;
}

/* ---- public ------------------------------------------------------------------------------ */

void eqtune_problem_destroy(eqtune_problem *p) {
  if (!p) return;
  /* The equipment array is the problem's own (allocated in read_equipment). */
  free((void *)(uintptr_t)p->vehicle.equipment);
  free(p->optimize.variables);
  free(p->optimize.keep_out_m);
  eqt_cfg_comfort_free(p);
  eqt_cfg_robust_free(p);
  free((void *)(uintptr_t)p->path);
  free(p);
}

eqtune_status eqtune_problem_load(const char *path, size_t override_count,
                                  const char *const *overrides, eqtune_problem **out,
                                  eqtune_error *err) {
  eqtune_cfg_source src;
  config_t cfg;
  eqtune_problem *p = NULL;
  eqtune_status st;
  eqtune_error local;
  if (!err) err = &local; /* the status of a failed read is taken from the record */
  if (!path || !out || (override_count && !overrides))
    return eqtune_error_set(err, EQTUNE_EINVAL, "problem_load: NULL argument");
  for (size_t i = 0; i < override_count; i++)
    if (!overrides[i]) return eqtune_error_set(err, EQTUNE_EINVAL, "--set: NULL override");
  const char *display = strcmp(path, "-") == 0 ? "<stdin>" : path;

  config_init(&cfg);
  st = eqt_cfg_source_load(&src, path, display, err);
  if (st != EQTUNE_OK) goto done;
  /* Includes were expanded above, so libconfig sees none; should it ever find one we missed,
   * it resolves it where we would. */
  if (src.include_dir) config_set_include_dir(&cfg, src.include_dir);
  if (!config_read_string(&cfg, src.text)) {
    char loc[320], suffix[320];
    eqtune_cfg_origin o = eqt_cfg_source_origin(&src, (unsigned)config_error_line(&cfg));
    const char *text = config_error_text(&cfg) ? config_error_text(&cfg) : "unknown error";
    if (config_error_file(&cfg)) {
      snprintf(loc, sizeof loc, "%s:%d", config_error_file(&cfg), config_error_line(&cfg));
      suffix[0] = '\0';
    } else {
      eqt_cfg_origin_text(&src, o, loc, sizeof loc, suffix, sizeof suffix);
    }
    /* libconfig's text is often just "syntax error": do not say it twice. */
    if (strcmp(text, "syntax error") == 0)
      st = eqtune_error_set(err, EQTUNE_EPARSE, "%s: syntax error%s", loc, suffix);
    else
      st = eqtune_error_set(err, EQTUNE_EPARSE, "%s: syntax error: %s%s", loc, text, suffix);
    goto done;
  }
  for (size_t i = 0; i < override_count; i++) {
    st = eqt_cfg_apply_override(&cfg, overrides[i], err);
    if (st != EQTUNE_OK) goto done;
  }

  if (!(p = calloc(1, sizeof *p))) {
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
    goto done;
  }
  char *path_copy = malloc(strlen(path) + 1);
  if (!path_copy) {
    free(p);
    p = NULL;
    st = eqtune_error_set(err, EQTUNE_ENOMEM, "%s: out of memory", display);
    goto done;
  }
  memcpy(path_copy, path, strlen(path) + 1);
  p->path = path_copy;
  p->vehicle = eqtune_vehicle_default();
  p->analysis = eqtune_analysis_default();
  eqt_cfg_optimize_default(&p->optimize);
  eqt_cfg_comfort_default(p);
  eqtune_cfg_reader rd = {&src, config_root_setting(&cfg), err};
  if (!read_problem(&rd, p)) {
    st = err->code;
    goto done;
  }
  *out = p;
  p = NULL;
  st = EQTUNE_OK;
done:
  eqtune_problem_destroy(p);
  config_destroy(&cfg);
  eqt_cfg_source_free(&src);
  return st;
}

