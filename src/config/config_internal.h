/* Internals of the problem-file reader, shared by problem.c (reading, validation) and
 * overrides.c (--set). libconfig.h is included here and only in src/config/.
 */
#ifndef EQTUNE_CONFIG_INTERNAL_H
#define EQTUNE_CONFIG_INTERNAL_H

#include <libconfig.h>
#include <stdarg.h>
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
eqtune_status eqt_cfg_source_load(eqtune_cfg_source *src, const char *path, const char *display,
                                     eqtune_error *err);
/* Build `src` from a string (no @include), e.g. an override value. */
eqtune_status eqt_cfg_source_text(eqtune_cfg_source *src, const char *text, const char *display,
                                     eqtune_error *err);
void eqt_cfg_source_free(eqtune_cfg_source *src);

/* ---- overrides (overrides.c) ------------------------------------------------------------ */

/* Apply "KEY=VALUE" to the tree of `cfg`, before validation. Settings it creates are marked
 * (their hook points at `text`, which must outlive `cfg`). Errors: EQTUNE_EINVAL with one
 * message starting "--set KEY=VALUE: ", EQTUNE_ENOMEM. */
eqtune_status eqt_cfg_apply_override(config_t *cfg, const char *text, eqtune_error *err);

/* The override text that created `s`, or NULL if it comes from the file. */
const char *eqt_cfg_override_origin(const config_setting_t *s);

/* The equipment unit of the list `equipment` that `component` names: a unit name or "[N]"
 * (0-based index). With several units of that name, `occurrence` picks which (0 = first).
 * NULL if there is none. */
config_setting_t *eqt_cfg_find_unit(const config_setting_t *equipment, const char *component,
                                       int occurrence);

/* The deepest setting that exists along a dotted problem-file key ("equipment.eq2.mass_kg",
 * "optimize.variables.[0].min"); `root` when not even the first component exists. */
const config_setting_t *eqt_cfg_resolve_key(const config_setting_t *root, const char *key);

/* Equipment names: 1 to EQTUNE_NAME_SIZE-1 letters, digits, '_' or '-', so that every unit
 * can be addressed in targets ("eq1,eq3.mass_kg") and --set keys ("equipment.eq1.mass_kg"). */
int eqt_cfg_valid_unit_name(const char *name);


/* ---- the typed reader (reader.c), shared by the section readers ------------------------------
 *
 * A reader is one problem being read: its source (for line numbers), libconfig's tree and the
 * error record that receives the one message. A section is one group of the tree with its
 * dotted key ("bogies.primary"). Every eqtune_cfg_get_* reads member `name` of a section:
 * absent and not required leaves *out at its default; wrong type, non-finite number or an
 * out-of-range integer fails with FILE:LINE: KEY: found X, expected Y. All return 1 on success
 * and 0 after filling the error, so that readers chain them with &&. */

#if defined(__GNUC__)
#define EQTUNE_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define EQTUNE_PRINTF(a, b)
#endif

typedef struct {
  const eqtune_cfg_source *src;
  const config_setting_t *root;
  eqtune_error *err;
} eqtune_cfg_reader;

typedef struct {
  const eqtune_cfg_reader *rd;
  const config_setting_t *group; /* NULL when the section is absent */
  char prefix[256];              /* dotted key of the group; "" for the top level */
} eqtune_cfg_section;

/* "FILE:LINE" of line `line` of the combined text, and the " (in a file included from ...)"
 * suffix (source.c). */
eqtune_cfg_origin eqt_cfg_source_origin(const eqtune_cfg_source *s, unsigned line);
void eqt_cfg_origin_text(const eqtune_cfg_source *s, eqtune_cfg_origin o, char *loc,
                            size_t loc_size, char *suffix, size_t suffix_size);

/* Where setting `at` comes from ("FILE:LINE", "FILE: --set K=V", or its nearest ancestor). */
void eqt_cfg_locate(const eqtune_cfg_reader *rd, const config_setting_t *at, char *loc,
                       size_t loc_size, char *suffix, size_t suffix_size);
int eqt_cfg_vfail_at(const eqtune_cfg_reader *rd, const config_setting_t *at, const char *key,
                        const char *found, const char *fmt, va_list ap);
/* A plausibility finding as a warning "FILE:LINE: KEY: found X, expected Y" into buf. */
void eqt_cfg_warn_issue(const eqtune_cfg_reader *rd, const eqtune_issue *is, char *buf, size_t size);
/* Report at setting `at`; returns 0. */
int eqt_cfg_fail_at(const eqtune_cfg_reader *rd, const config_setting_t *at, const char *key,
                       const char *found, const char *fmt, ...) EQTUNE_PRINTF(5, 6);
/* What a setting is, for "found ...": the number, "true", "\"text\"" (control characters
 * escaped), "a group", "an array of 3 elements". */
void eqt_cfg_describe(const config_setting_t *s, char *buf, size_t size);
/* prefix.name into buf, cut at `size`. */
void eqt_cfg_join_key(char *buf, size_t size, const char *prefix, const char *name);
const config_setting_t *eqt_cfg_member(const eqtune_cfg_section *sec, const char *name);
int eqt_cfg_sec_fail(const eqtune_cfg_section *sec, const char *name, const char *found,
                        const char *fmt, ...) EQTUNE_PRINTF(4, 5);
/* A key missing because of member `cause` (mount = "elastic" needs frequency_Hz). */
int eqt_cfg_sec_fail_missing(const eqtune_cfg_section *sec, const char *name,
                                const char *cause, const char *fmt, ...) EQTUNE_PRINTF(4, 5);
int eqt_cfg_sec_fail_real(const eqtune_cfg_section *sec, const char *name, double v,
                             const char *expected);
void eqt_cfg_sec_init(eqtune_cfg_section *sec, const eqtune_cfg_reader *rd,
                         const config_setting_t *group, const char *prefix);
/* Child section `name` of `parent` (must be a group when present). */
int eqt_cfg_sec_open(eqtune_cfg_section *child, const eqtune_cfg_section *parent,
                        const char *name, int required, const char *expected);
/* Every member must be one of `known` (NULL-terminated); else name the nearest. */
int eqt_cfg_sec_known(const eqtune_cfg_section *sec, const char *const *known);
int eqt_cfg_read_number_at(const eqtune_cfg_reader *rd, const config_setting_t *s,
                              const char *key, const char *unit, double *out);
int eqt_cfg_get_real(const eqtune_cfg_section *sec, const char *name, int required,
                        const char *unit, double *out);
int eqt_cfg_get_pair(const eqtune_cfg_section *sec, const char *name, int required,
                        const char *what, double out[2]);
int eqt_cfg_get_bool(const eqtune_cfg_section *sec, const char *name, int *present, int *out);
int eqt_cfg_get_string(const eqtune_cfg_section *sec, const char *name, int required,
                          const char *what, const char **out);
int eqt_cfg_get_string_buf(const eqtune_cfg_section *sec, const char *name, const char *what,
                              char *buf, size_t size);
int eqt_cfg_get_enum(const eqtune_cfg_section *sec, const char *name, int required,
                        const char *const *names, int count, int *present, int *out);
int eqt_cfg_get_integer(const eqtune_cfg_section *sec, const char *name, long long lo,
                           long long hi, const char *what, long long *out);
/* Point a finding of a module's own check (eqtune_vehicle_check, eqtune_analysis_check, ...)
 * at its line. */
int eqt_cfg_fail_issue(const eqtune_cfg_reader *rd, const eqtune_issue *is);

/* ---- the sections (vehicle.c, optimize_section.c) ------------------------------------------ */

/* body, bogies, equipment, excitation into p->vehicle; analysis into p->analysis. */
int eqt_cfg_read_vehicle(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                            eqtune_problem *p);
int eqt_cfg_read_analysis(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                             eqtune_problem *p);
/* The optimize section, after the vehicle (targets are resolved against it). */
void eqt_cfg_optimize_default(eqtune_optimize_spec *o);
int eqt_cfg_read_optimize(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                             eqtune_problem *p);
/* cases, scatter and optimize.cases (robust_section.c), after the optimize section (a case may
 * not set a design variable's target). */
int eqt_cfg_read_robust(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                           eqtune_problem *p);
void eqt_cfg_robust_free(eqtune_problem *p);
/* optimize.robust (robust_objective.c), after every other section: the robust objective. */
int eqt_cfg_read_robust_objective(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                                     eqtune_problem *p);
/* After every section: an objective's needs (a comfort objective: the track and a speed). */
int eqt_cfg_check_objective_needs(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                                     eqtune_problem *p);

/* The track and comfort sections (comfort_section.c), after the vehicle (the comfort speeds
 * fall back on its excitation). _default before reading; _free from eqtune_problem_destroy. */
void eqt_cfg_comfort_default(eqtune_problem *p);
int eqt_cfg_read_comfort(const eqtune_cfg_reader *rd, const eqtune_cfg_section *top,
                            eqtune_problem *p);
void eqt_cfg_comfort_free(eqtune_problem *p);

#endif /* EQTUNE_CONFIG_INTERNAL_H */
