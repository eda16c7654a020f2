/* Internals of the problem-file reader, shared by problem.c (reading, validation) and
 * overrides.c (--set). libconfig.h is included here and only in src/config/.
 */
#ifndef EQTUNE_CONFIG_INTERNAL_H
#define EQTUNE_CONFIG_INTERNAL_H

#include <libconfig.h>
#include <stddef.h>

#include "eqtune/config.h"
#include "util/format.h"

/* ---- source text (problem.c) ------------------------------------------------------------
 *
 * libconfig 1.5 (Debian) reads integer literals with atoi: 5301000000 silently becomes
 * 1006032704, and it refuses arrays that mix 3 and 25.0 ("mismatched element type"). The spec
 * accepts integers wherever reals are expected, so before libconfig sees the text we rewrite
 * integer tokens (inside [arrays]: as reals; elsewhere: out-of-range ones as int64 or real).
 * To apply the same rewrite to @include'd files, the includes are expanded here too, with the
 * origin (file, line) of every line of the combined text kept for messages.
 */
typedef struct {
  unsigned file; /* index into eqtune_cfg_source.files */
  unsigned line; /* 1-based line in that file */
  unsigned site; /* line of the @include in the top file that pulled this line in; 0 = top */
} eqtune_cfg_origin;

typedef struct {
  char *text; /* combined, rewritten text, NUL-terminated */
  size_t len, cap;
  eqtune_cfg_origin *lines; /* origin of each line of `text` */
  size_t line_count, line_cap;
  char **files; /* files[0] is the top file's display name */
  size_t file_count, file_cap;
  char *include_dir; /* directory relative @include names resolve in; NULL = working dir */
  int allow_include;
  int at_line_start;
  int bracket_depth;
} eqtune_cfg_source;

/* Build `src` from the problem file `path` ("-" = standard input), expanding @include.
 * Errors: EQTUNE_EIO (the top file cannot be read), EQTUNE_EPARSE (NUL byte, bad or missing
 * include, integer out of range), EQTUNE_ENOMEM. `src` must be freed in every case. */
eqtune_status eqtune_cfg_source_load(eqtune_cfg_source *src, const char *path, const char *display,
                                     eqtune_error *err);
/* Build `src` from a string (no @include), e.g. an override value. */
eqtune_status eqtune_cfg_source_text(eqtune_cfg_source *src, const char *text, const char *display,
                                     eqtune_error *err);
void eqtune_cfg_source_free(eqtune_cfg_source *src);

/* ---- overrides (overrides.c) ------------------------------------------------------------ */

/* Apply "KEY=VALUE" to the tree of `cfg`, before validation. Settings it creates are marked
 * (their hook points at `text`, which must outlive `cfg`). Errors: EQTUNE_EINVAL with one
 * message starting "--set KEY=VALUE: ", EQTUNE_ENOMEM. */
eqtune_status eqtune_cfg_apply_override(config_t *cfg, const char *text, eqtune_error *err);

/* The override text that created `s`, or NULL if it comes from the file. */
const char *eqtune_cfg_override_origin(const config_setting_t *s);

/* The equipment unit of the list `equipment` that `component` names: a unit name or "[N]"
 * (0-based index). With several units of that name, `occurrence` picks which (0 = first).
 * NULL if there is none. */
config_setting_t *eqtune_cfg_find_unit(const config_setting_t *equipment, const char *component,
                                       int occurrence);

/* The deepest setting that exists along a dotted problem-file key ("equipment.eq2.mass_kg",
 * "optimize.variables.[0].min"); `root` when not even the first component exists. */
const config_setting_t *eqtune_cfg_resolve_key(const config_setting_t *root, const char *key);

/* Equipment names: 1 to EQTUNE_NAME_SIZE-1 letters, digits, '_' or '-', so that every unit
 * can be addressed in targets ("eq1,eq3.mass_kg") and --set keys ("equipment.eq1.mass_kg"). */
int eqtune_cfg_valid_unit_name(const char *name);

#endif /* EQTUNE_CONFIG_INTERNAL_H */
