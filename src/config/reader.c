/* The typed reader of problem files: where a setting comes from, the one message
 * FILE:LINE: KEY: found WHAT, expected WHAT, and typed access to the members of a group
 * (config_internal.h). The section readers (vehicle.c, optimize_section.c, ...) are built
 * from these. */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"
#include "util/names.h"

/* ---- validation messages ------------------------------------------------------------------ */


/* Where a setting comes from: "FILE:LINE", "FILE: --set KEY=VALUE", or the nearest enclosing
 * setting that has a line (a missing key is reported at its group). */
void eqt_cfg_locate(const eqtune_cfg_reader *rd, const config_setting_t *at, char *loc, size_t loc_size,
                   char *suffix, size_t suffix_size) {
  suffix[0] = '\0';
  for (const config_setting_t *s = at; s; s = config_setting_parent(s)) {
    const char *override = eqt_cfg_override_origin(s);
    if (override) {
      char shown[170];
      eqt_escape_text(shown, sizeof shown, override);
      snprintf(loc, loc_size, "%s: --set %s", rd->src->files[0], shown);
      return;
    }
    const unsigned line = config_setting_source_line(s);
    if (line > 0) {
      eqt_cfg_origin_text(rd->src, eqt_cfg_source_origin(rd->src, line), loc, loc_size, suffix, suffix_size);
      return;
    }
  }
  snprintf(loc, loc_size, "%s", rd->src->files[0]);
}

int eqt_cfg_vfail_at(const eqtune_cfg_reader *rd, const config_setting_t *at, const char *key,
                    const char *found, const char *fmt, va_list ap) {
  char loc[320], suffix[320], expected[400];
  vsnprintf(expected, sizeof expected, fmt, ap);
  eqt_cfg_locate(rd, at, loc, sizeof loc, suffix, sizeof suffix);
  eqtune_error_set(rd->err, EQTUNE_EINVAL, "%s: %s: found %s, expected %s%s", loc, key, found,
                   expected, suffix);
  return 0;
}


/* Report at setting `at`; always returns 0 (= failed) so callers can `return eqt_cfg_fail_at(...)`. */
int eqt_cfg_fail_at(const eqtune_cfg_reader *rd, const config_setting_t *at, const char *key, const char *found,
                   const char *fmt, ...) EQTUNE_PRINTF(5, 6);
int eqt_cfg_fail_at(const eqtune_cfg_reader *rd, const config_setting_t *at, const char *key, const char *found,
                   const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  eqt_cfg_vfail_at(rd, at, key, found, fmt, ap);
  va_end(ap);
  return 0;
}

/* What a setting is, for "found ...": the number, "true", "\"text\"", "a group", ... */
void eqt_cfg_describe(const config_setting_t *s, char *buf, size_t size) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT: snprintf(buf, size, "%d", config_setting_get_int(s)); break;
  case CONFIG_TYPE_INT64: snprintf(buf, size, "%lld", config_setting_get_int64(s)); break;
  case CONFIG_TYPE_FLOAT: eqt_format_real(buf, size, config_setting_get_float(s)); break;
  case CONFIG_TYPE_BOOL:
    snprintf(buf, size, "%s", config_setting_get_bool(s) ? "true" : "false");
    break;
  case CONFIG_TYPE_STRING: {
    /* Escaped as in C (\n, \t, \x1b): a string echoed in a message must not be able to
     * move the user's cursor or clear the screen. */
    const char *str = config_setting_get_string(s);
    char text[200];
    size_t n = 0, used = 0;
    for (; str[n] && n < 40; n++) {
      const unsigned char c = (unsigned char)str[n];
      if (c == '\n') used += (size_t)snprintf(text + used, sizeof text - used, "\\n");
      else if (c == '\t') used += (size_t)snprintf(text + used, sizeof text - used, "\\t");
      else if (c == '\r') used += (size_t)snprintf(text + used, sizeof text - used, "\\r");
      else if (c < 0x20 || c == 0x7f) used += (size_t)snprintf(text + used, sizeof text - used, "\\x%02x", c);
      else if (c == '"' || c == '\\') used += (size_t)snprintf(text + used, sizeof text - used, "\\%c", c);
      else text[used++] = (char)c;
    }
    text[used] = '\0';
    snprintf(buf, size, "\"%s%s\"", text, str[n] ? "..." : "");
    break;
  }
  case CONFIG_TYPE_GROUP: snprintf(buf, size, "a group"); break;
  case CONFIG_TYPE_ARRAY:
  case CONFIG_TYPE_LIST: {
    const int n = config_setting_length(s);
    const char *kind = config_setting_is_array(s) ? "array" : "list";
    if (n == 0)
      snprintf(buf, size, "an empty %s", kind);
    else
      snprintf(buf, size, "a%s %s of %d element%s", kind[0] == 'a' ? "n" : "", kind, n,
               n == 1 ? "" : "s");
    break;
  }
  default: snprintf(buf, size, "a value of unknown type"); break;
  }
}

/* Optimal-string-alignment distance (Levenshtein plus adjacent transposition: "lenght" is one
 * edit from "length"). Names are compared on their first 63 characters. */
/* ---- typed access, one group ("section") at a time ------------------------------------------ */


/* prefix.name into buf, cut at `size` (a key from a hostile file may be any length). */
void eqt_cfg_join_key(char *buf, size_t size, const char *prefix, const char *name) {
  size_t used = 0;
  const char *parts[3] = {prefix, prefix[0] ? "." : "", name};
  for (int i = 0; i < 3; i++)
    for (const char *c = parts[i]; *c && used + 1 < size; c++) buf[used++] = *c;
  buf[used] = '\0';
}

const config_setting_t *eqt_cfg_member(const eqtune_cfg_section *sec, const char *name) {
  return sec->group ? config_setting_get_member(sec->group, name) : NULL;
}

static int vsec_fail(const eqtune_cfg_section *sec, const char *name, const char *near, const char *found,
                     const char *fmt, va_list ap) {
  char key[256];
  const config_setting_t *at = eqt_cfg_member(sec, near);
  eqt_cfg_join_key(key, sizeof key, sec->prefix, name);
  return eqt_cfg_vfail_at(sec->rd, at ? at : sec->group ? sec->group : sec->rd->root, key, found, fmt, ap);
}

/* Fail at member `name` (or at the group when the member is absent). */
int eqt_cfg_sec_fail(const eqtune_cfg_section *sec, const char *name, const char *found, const char *fmt, ...)
    EQTUNE_PRINTF(4, 5);
int eqt_cfg_sec_fail(const eqtune_cfg_section *sec, const char *name, const char *found, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsec_fail(sec, name, name, found, fmt, ap);
  va_end(ap);
  return 0;
}

/* A key that is missing because of member `cause` (mount = "elastic" needs frequency_Hz):
 * name the missing key, point at the cause, which may be a --set. */
int eqt_cfg_sec_fail_missing(const eqtune_cfg_section *sec, const char *name, const char *cause,
                            const char *fmt, ...) EQTUNE_PRINTF(4, 5);
int eqt_cfg_sec_fail_missing(const eqtune_cfg_section *sec, const char *name, const char *cause,
                            const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsec_fail(sec, name, cause, "nothing", fmt, ap);
  va_end(ap);
  return 0;
}

void eqt_cfg_sec_init(eqtune_cfg_section *sec, const eqtune_cfg_reader *rd, const config_setting_t *group,
                     const char *prefix) {
  sec->rd = rd;
  sec->group = group;
  snprintf(sec->prefix, sizeof sec->prefix, "%s", prefix);
}

/* Child section `name` of `parent`: must be a group when present. */
int eqt_cfg_sec_open(eqtune_cfg_section *child, const eqtune_cfg_section *parent, const char *name, int required,
                    const char *expected) {
  char key[256], found[96];
  const config_setting_t *s = eqt_cfg_member(parent, name);
  eqt_cfg_join_key(key, sizeof key, parent->prefix, name);
  eqt_cfg_sec_init(child, parent->rd, NULL, key);
  if (!s) return required ? eqt_cfg_sec_fail(parent, name, "nothing", "%s", expected) : 1;
  if (!config_setting_is_group(s)) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_sec_fail(parent, name, found, "%s", expected);
  }
  child->group = s;
  return 1;
}

/* Every member must be one of `known` (NULL-terminated); else name the nearest. */
int eqt_cfg_sec_known(const eqtune_cfg_section *sec, const char *const *known) {
  if (!sec->group) return 1;
  const int n = config_setting_length(sec->group);
  for (int i = 0; i < n; i++) {
    const config_setting_t *m = config_setting_get_elem(sec->group, (unsigned)i);
    const char *name = config_setting_name(m);
    size_t k;
    for (k = 0; known[k] && strcmp(known[k], name) != 0; k++) {
    }
    if (known[k]) continue;
    char list[320], key[256];
    size_t used = 0;
    list[0] = '\0';
    size_t count = 0;
    while (known[count]) count++;
    const char *nearest = eqt_nearest_name(name, known, count, NULL);
    for (k = 0; known[k]; k++) {
      int w = snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", known[k]);
      if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
    }
    eqt_cfg_join_key(key, sizeof key, sec->prefix, name);
    return eqt_cfg_fail_at(sec->rd, m, key, "an unknown key", "one of %s (did you mean %s?)", list,
                   nearest);
  }
  return 1;
}

static int number_value(const config_setting_t *s, double *out) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT: *out = config_setting_get_int(s); return 1;
  case CONFIG_TYPE_INT64: *out = (double)config_setting_get_int64(s); return 1;
  case CONFIG_TYPE_FLOAT: *out = config_setting_get_float(s); return 1;
  default: return 0; /* booleans are not numbers */
  }
}

/* A finite number at `s` (whose key is `key`). */
int eqt_cfg_read_number_at(const eqtune_cfg_reader *rd, const config_setting_t *s, const char *key,
                          const char *unit, double *out) {
  char found[96];
  double v;
  if (!number_value(s, &v)) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_fail_at(rd, s, key, found, "a number%s", unit);
  }
  if (!isfinite(v)) {
    eqt_format_real(found, sizeof found, v);
    return eqt_cfg_fail_at(rd, s, key, found, "a finite number%s", unit);
  }
  *out = v;
  return 1;
}

/* Member `name` as a finite real (integers accepted). Absent: error if required, else *out
 * keeps its default. `unit` is appended to "a number", e.g. " (kg)". */
int eqt_cfg_get_real(const eqtune_cfg_section *sec, const char *name, int required, const char *unit,
                    double *out) {
  char key[256];
  const config_setting_t *s = eqt_cfg_member(sec, name);
  if (!s) return required ? eqt_cfg_sec_fail(sec, name, "nothing", "a number%s", unit) : 1;
  eqt_cfg_join_key(key, sizeof key, sec->prefix, name);
  return eqt_cfg_read_number_at(sec->rd, s, key, unit, out);
}

/* Member `name` as [a, b] (array or list of exactly two finite numbers). */
int eqt_cfg_get_pair(const eqtune_cfg_section *sec, const char *name, int required, const char *what,
                    double out[2]) {
  char key[256], elem_key[270], found[96];
  const config_setting_t *s = eqt_cfg_member(sec, name);
  if (!s) return required ? eqt_cfg_sec_fail(sec, name, "nothing", "%s", what) : 1;
  eqt_cfg_join_key(key, sizeof key, sec->prefix, name);
  if (!(config_setting_is_array(s) || config_setting_is_list(s)) || config_setting_length(s) != 2) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_fail_at(sec->rd, s, key, found, "%s", what);
  }
  double v[2];
  for (unsigned i = 0; i < 2; i++) {
    snprintf(elem_key, sizeof elem_key, "%s.[%u]", key, i);
    if (!eqt_cfg_read_number_at(sec->rd, config_setting_get_elem(s, i), elem_key, "", &v[i])) return 0;
  }
  out[0] = v[0];
  out[1] = v[1];
  return 1;
}

int eqt_cfg_get_bool(const eqtune_cfg_section *sec, const char *name, int *present, int *out) {
  char found[96];
  const config_setting_t *s = eqt_cfg_member(sec, name);
  *present = s != NULL;
  if (!s) return 1;
  if (config_setting_type(s) != CONFIG_TYPE_BOOL) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_sec_fail(sec, name, found, "true or false");
  }
  *out = config_setting_get_bool(s);
  return 1;
}

int eqt_cfg_get_string(const eqtune_cfg_section *sec, const char *name, int required, const char *what,
                      const char **out) {
  char found[96];
  const config_setting_t *s = eqt_cfg_member(sec, name);
  if (!s) return required ? eqt_cfg_sec_fail(sec, name, "nothing", "%s", what) : 1;
  if (config_setting_type(s) != CONFIG_TYPE_STRING) {
    eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_sec_fail(sec, name, found, "%s", what);
  }
  *out = config_setting_get_string(s);
  return 1;
}

/* A string into a fixed buffer; too long is an error, not a silent cut. */
int eqt_cfg_get_string_buf(const eqtune_cfg_section *sec, const char *name, const char *what, char *buf,
                          size_t size) {
  const char *v = NULL;
  char found[96];
  if (!eqt_cfg_get_string(sec, name, 0, what, &v)) return 0;
  if (!v) return 1;
  if (strlen(v) >= size) {
    snprintf(found, sizeof found, "a string of %zu characters", strlen(v));
    return eqt_cfg_sec_fail(sec, name, found, "%s of at most %zu characters", what, size - 1);
  }
  memcpy(buf, v, strlen(v) + 1);
  return 1;
}

/* One of `names[0..count)`; *present tells whether it was given. */
int eqt_cfg_get_enum(const eqtune_cfg_section *sec, const char *name, int required, const char *const *names,
                    int count, int *present, int *out) {
  const char *v = NULL;
  char list[200], found[96];
  size_t used = 0;
  list[0] = '\0';
  for (int i = 0; i < count; i++) {
    int w = snprintf(list + used, sizeof list - used, "%s\"%s\"", i ? ", " : "", names[i]);
    if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
  }
  if (!eqt_cfg_get_string(sec, name, required, "one of", &v)) {
    /* Rewrite the message with the list of allowed values. */
    const config_setting_t *s = eqt_cfg_member(sec, name);
    if (s) eqt_cfg_describe(s, found, sizeof found);
    return eqt_cfg_sec_fail(sec, name, s ? found : "nothing", "one of %s", list);
  }
  if (present) *present = v != NULL;
  if (!v) return 1;
  for (int i = 0; i < count; i++) {
    if (strcmp(v, names[i]) == 0) {
      *out = i;
      return 1;
    }
  }
  eqt_cfg_describe(eqt_cfg_member(sec, name), found, sizeof found);
  return eqt_cfg_sec_fail(sec, name, found, "one of %s", list);
}

/* An integer in [lo, hi]; a real with an integral value (3000.0, 3e3) is accepted too. */
int eqt_cfg_get_integer(const eqtune_cfg_section *sec, const char *name, long long lo, long long hi,
                       const char *what, long long *out) {
  char found[96];
  const config_setting_t *s = eqt_cfg_member(sec, name);
  long long v;
  if (!s) return 1;
  eqt_cfg_describe(s, found, sizeof found);
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT: v = config_setting_get_int(s); break;
  case CONFIG_TYPE_INT64: v = config_setting_get_int64(s); break;
  case CONFIG_TYPE_FLOAT: {
    const double d = config_setting_get_float(s);
    /* 9e18 < 2^63: the cast below stays defined; the range check follows. */
    if (!(d == floor(d) && fabs(d) < 9e18)) return eqt_cfg_sec_fail(sec, name, found, "%s", what);
    v = (long long)d;
    break;
  }
  default: return eqt_cfg_sec_fail(sec, name, found, "%s", what);
  }
  if (v < lo || v > hi) return eqt_cfg_sec_fail(sec, name, found, "%s", what);
  *out = v;
  return 1;
}

/* A number rule the config module owns (optimize section): report `v` at member `name`. */
int eqt_cfg_sec_fail_real(const eqtune_cfg_section *sec, const char *name, double v, const char *expected) {
  char found[40];
  eqt_format_real(found, sizeof found, v);
  return eqt_cfg_sec_fail(sec, name, found, "%s", expected);
}

/* A plausibility finding (eqtune_vehicle_plausibility) as a warning at its line: the message
 * of eqt_cfg_fail_issue, written into buf instead of the error. */
void eqt_cfg_warn_issue(const eqtune_cfg_reader *rd, const eqtune_issue *is, char *buf, size_t size) {
  char loc[320], suffix[320];
  eqt_cfg_locate(rd, eqt_cfg_resolve_key(rd->root, is->key), loc, sizeof loc, suffix, sizeof suffix);
  snprintf(buf, size, "%s: %s: found %s, expected %s%s", loc, is->key, is->found, is->expected, suffix);
}

/* Point a finding of eqtune_vehicle_check / eqtune_analysis_check at its line. */
int eqt_cfg_fail_issue(const eqtune_cfg_reader *rd, const eqtune_issue *is) {
  char found[96];
  char *end;
  const config_setting_t *at = eqt_cfg_resolve_key(rd->root, is->key);
  /* model.c prints reals with %.17g; show the shortest form, as for everything else. */
  const double v = strtod(is->found, &end);
  if (end != is->found && *end == '\0')
    eqt_format_real(found, sizeof found, v);
  else
    snprintf(found, sizeof found, "%s", is->found);
  return eqt_cfg_fail_at(rd, at, is->key, found, "%s", is->expected);
}

