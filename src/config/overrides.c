/* --set KEY=VALUE overrides, applied to the libconfig tree before validation, and the
 * dotted-key navigation that validation messages share with them.
 *
 * Rules (docs/problem-format.md, "Overrides"):
 *  - KEY is a dotted path from the top of the file; an equipment unit is addressed by its name
 *    ("equipment.eq1.position_m") or by its 0-based index ("equipment.[1].position_m"); an
 *    element of another list by index ("optimize.variables.[0].max").
 *  - VALUE is libconfig value syntax (25, 2.5e9, "text", true, [3, 25], ( ... ), { ... }); a bare
 *    word such as velocity is taken as the string "velocity".
 *  - An existing setting is replaced (its type may change); missing groups and leaves are
 *    created. Keys that the problem format does not know are created too, and then refused by
 *    validation like a typo in the file, with "--set ..." in place of the line number.
 *  - excitation has exactly one meaningful form: setting excitation.speed_kmh removes
 *    excitation.coherent, and setting excitation.coherent = true removes excitation.speed_kmh,
 *    so that `--set excitation.speed_kmh=250` works on a file that says coherent = true.
 *  - An elastic unit states its spring by frequency_Hz or stiffness_N_m and its damper by
 *    damping_ratio or damping_Ns_m: setting one of a pair removes the other, so that
 *    `--set equipment.eq1.stiffness_N_m=2.5e6` works on a file that gives frequency_Hz.
 *  - Overrides apply in the order given; a later one wins.
 *
 * Settings created here carry the override text in their libconfig hook (the config has no
 * destructor, so libconfig never frees it): that is how messages say "--set ..." instead of
 * a line number, which libconfig reports as 0 for settings it did not parse.
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config_internal.h"

enum { MAX_KEY_SIZE = 256, MAX_COMPONENTS = 32 };

const char *eqt_cfg_override_origin(const config_setting_t *s) {
  return (const char *)config_setting_get_hook(s);
}

int eqt_cfg_valid_unit_name(const char *name) {
  size_t n = 0;
  for (const char *c = name; *c; c++, n++) {
    const int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                   (*c >= '0' && *c <= '9') || *c == '_' || *c == '-';
    if (!ok || n + 1 >= EQTUNE_NAME_SIZE) return 0;
  }
  return n > 0;
}

/* "[N]" with N decimal digits: an element index. */
static int parse_index(const char *comp, unsigned *index) {
  size_t n = strlen(comp);
  unsigned long v = 0;
  if (n < 3 || comp[0] != '[' || comp[n - 1] != ']') return 0;
  for (size_t i = 1; i + 1 < n; i++) {
    if (comp[i] < '0' || comp[i] > '9') return 0;
    v = v * 10 + (unsigned long)(comp[i] - '0');
    if (v > 0xFFFFFFFFul) return 0;
  }
  *index = (unsigned)v;
  return 1;
}

/* libconfig's own rule for setting names ([A-Za-z*][-A-Za-z0-9_*]*): config_setting_add
 * refuses others, and we want to say why. */
static int valid_setting_name(const char *name) {
  if (!((*name >= 'a' && *name <= 'z') || (*name >= 'A' && *name <= 'Z') || *name == '*')) return 0;
  for (const char *c = name + 1; *c; c++) {
    const int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                   (*c >= '0' && *c <= '9') || *c == '_' || *c == '-' || *c == '*';
    if (!ok) return 0;
  }
  return 1;
}

config_setting_t *eqt_cfg_find_unit(const config_setting_t *equipment, const char *component,
                                       int occurrence) {
  unsigned index;
  if (!equipment || !config_setting_is_aggregate(equipment)) return NULL;
  if (parse_index(component, &index)) return config_setting_get_elem(equipment, index);
  const int n = config_setting_length(equipment);
  for (int i = 0; i < n; i++) {
    config_setting_t *unit = config_setting_get_elem(equipment, (unsigned)i);
    const char *name = NULL;
    if (!config_setting_is_group(unit) || !config_setting_lookup_string(unit, "name", &name))
      continue;
    if (strcmp(name, component) == 0 && occurrence-- == 0) return unit;
  }
  return NULL;
}

static int is_equipment_list(const config_setting_t *s) {
  const config_setting_t *parent = config_setting_parent(s);
  return parent && config_setting_is_root(parent) && config_setting_name(s) &&
         strcmp(config_setting_name(s), "equipment") == 0 &&
         (config_setting_is_list(s) || config_setting_is_array(s));
}

/* Split a dotted key into at most MAX_COMPONENTS components (in place). Returns the count,
 * or 0 if a component is empty or there are too many. */
static int split_key(char *key, char **comp) {
  int n = 0;
  for (char *p = key;;) {
    char *dot = strchr(p, '.');
    if (n == MAX_COMPONENTS) return 0;
    comp[n++] = p;
    if (!dot) break;
    *dot = '\0';
    p = dot + 1;
  }
  for (int i = 0; i < n; i++)
    if (!comp[i][0]) return 0;
  return n;
}

const config_setting_t *eqt_cfg_resolve_key(const config_setting_t *root, const char *key) {
  char buf[MAX_KEY_SIZE];
  char *comp[MAX_COMPONENTS];
  unsigned index;
  const config_setting_t *cur = root;
  snprintf(buf, sizeof buf, "%s", key);
  const int n = split_key(buf, comp);
  for (int i = 0; i < n && cur; i++) {
    const config_setting_t *next = NULL;
    if (is_equipment_list(cur)) {
      /* eqtune_vehicle_check reports a repeated name at the second unit that bears it
       * ("equipment.eq1.name"), so point there rather than at the first. */
      const int name_leaf = i + 2 == n && strcmp(comp[i + 1], "name") == 0;
      next = name_leaf ? eqt_cfg_find_unit(cur, comp[i], 1) : NULL;
      if (!next) next = eqt_cfg_find_unit(cur, comp[i], 0);
    } else if (config_setting_is_group(cur)) {
      next = config_setting_get_member(cur, comp[i]);
    } else if (config_setting_is_aggregate(cur) && parse_index(comp[i], &index)) {
      next = config_setting_get_elem(cur, index);
    }
    if (!next) break;
    cur = next;
  }
  return cur;
}

static const char *type_phrase(const config_setting_t *s) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT:
  case CONFIG_TYPE_INT64:
  case CONFIG_TYPE_FLOAT: return "a number";
  case CONFIG_TYPE_STRING: return "a string";
  case CONFIG_TYPE_BOOL: return "a boolean";
  case CONFIG_TYPE_ARRAY: return "an array";
  case CONFIG_TYPE_LIST: return "a list";
  case CONFIG_TYPE_GROUP: return "a group";
  default: return "a value";
  }
}

static void mark(config_setting_t *s, const char *text) {
  config_setting_set_hook(s, (void *)(uintptr_t)text);
  if (config_setting_is_aggregate(s)) {
    const int n = config_setting_length(s);
    for (int i = 0; i < n; i++) mark(config_setting_get_elem(s, (unsigned)i), text);
  }
}

/* Deep copy of `from` as member `name` of `parent` (name ignored for list/array parents). */
static config_setting_t *copy_setting(config_setting_t *parent, const char *name,
                                      const config_setting_t *from) {
  const int type = config_setting_type(from);
  config_setting_t *to = config_setting_add(parent, name, type);
  if (!to) return NULL;
  switch (type) {
  case CONFIG_TYPE_INT: config_setting_set_int(to, config_setting_get_int(from)); break;
  case CONFIG_TYPE_INT64: config_setting_set_int64(to, config_setting_get_int64(from)); break;
  case CONFIG_TYPE_FLOAT: config_setting_set_float(to, config_setting_get_float(from)); break;
  case CONFIG_TYPE_BOOL: config_setting_set_bool(to, config_setting_get_bool(from)); break;
  case CONFIG_TYPE_STRING:
    if (!config_setting_set_string(to, config_setting_get_string(from))) return NULL;
    break;
  default: {
    const int n = config_setting_length(from);
    for (int i = 0; i < n; i++) {
      const config_setting_t *child = config_setting_get_elem(from, (unsigned)i);
      if (!copy_setting(to, type == CONFIG_TYPE_GROUP ? config_setting_name(child) : NULL, child))
        return NULL;
    }
  }
  }
  return to;
}

static int bare_word(const char *v) {
  if (!((*v >= 'a' && *v <= 'z') || (*v >= 'A' && *v <= 'Z') || *v == '_')) return 0;
  for (const char *c = v + 1; *c; c++) {
    const int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                   (*c >= '0' && *c <= '9') || *c == '_' || *c == '-';
    if (!ok) return 0;
  }
  return 1;
}

/* Parse VALUE into `tmp` (initialised here, destroyed by the caller) as the setting "v".
 * Returns the setting, or NULL with `why` filled. */
static const config_setting_t *parse_value(const char *value, config_t *tmp, char *why,
                                           size_t why_size) {
  config_init(tmp);
  snprintf(why, why_size, "cannot parse the value");
  size_t n = strlen(value);
  while (n > 0 && (value[n - 1] == ' ' || value[n - 1] == '\t')) n--;
  if (n == 0) {
    snprintf(why, why_size, "empty value, expected a number, \"string\", true/false or [array]");
    return NULL;
  }
  for (size_t i = 0; i < n; i++) {
    /* A newline could smuggle in a second setting or an @include line. */
    if ((unsigned char)value[i] < 0x20 || value[i] == 0x7f) {
      snprintf(why, why_size, "control character in the value");
      return NULL;
    }
  }
  /* text = "v = VALUE;\n" and, after it, the bare VALUE (for the bare-word case). */
  char *text = malloc(2 * n + 9);
  if (!text) {
    snprintf(why, why_size, "out of memory");
    return NULL;
  }
  char *plain = text + n + 8;
  memcpy(text, "v = ", 4);
  memcpy(text + 4, value, n);
  memcpy(text + 4 + n, ";\n", 3);
  memcpy(plain, value, n);
  plain[n] = '\0';

  /* The same integer rewrite as for files, so "[3, 25.5]" and "5301000000" mean what they say. */
  eqtune_cfg_source src;
  eqtune_error local;
  int parsed = 0;
  if (eqt_cfg_source_text(&src, text, "--set", &local) == EQTUNE_OK) {
    parsed = config_read_string(tmp, src.text) == CONFIG_TRUE;
    if (!parsed && config_error_text(tmp))
      snprintf(why, why_size,
               "cannot parse the value: %s (a string needs \"quotes\" unless it is one word)",
               config_error_text(tmp));
  } else {
    /* local.msg reads "--set:1: syntax error: WHY"; the prefix would only repeat "--set". */
    const char *tail = strstr(local.msg, "syntax error: ");
    snprintf(why, why_size, "cannot parse the value: %.200s", tail ? tail + 14 : local.msg);
  }
  eqt_cfg_source_free(&src);

  const config_setting_t *result = NULL;
  config_setting_t *root = config_root_setting(tmp);
  if (parsed) {
    if (config_setting_length(root) == 1 && config_setting_get_member(root, "v"))
      result = config_setting_get_member(root, "v");
    else
      snprintf(why, why_size, "expected one value, found several settings");
  } else if (bare_word(plain)) {
    /* A bare word (quantity=velocity): the shell ate the quotes, take it as a string. */
    config_destroy(tmp);
    config_init(tmp);
    config_setting_t *s = config_setting_add(config_root_setting(tmp), "v", CONFIG_TYPE_STRING);
    if (s && config_setting_set_string(s, plain))
      result = s;
    else
      snprintf(why, why_size, "out of memory");
  }
  free(text);
  return result;
}

static eqtune_status fail(eqtune_error *err, const char *text, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static eqtune_status fail(eqtune_error *err, const char *text, const char *fmt, ...) {
  char why[400], shown[220];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, sizeof why, fmt, ap);
  va_end(ap);
  eqt_escape_text(shown, sizeof shown, text);
  return eqtune_error_set(err, EQTUNE_EINVAL, "--set %s: %s", shown, why);
}

/* "eq1, eq2" for messages (truncated). */
static void unit_names(const config_setting_t *equipment, char *buf, size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  const int n = equipment ? config_setting_length(equipment) : 0;
  for (int i = 0; i < n && used + 1 < size; i++) {
    const char *name = NULL;
    config_setting_t *unit = config_setting_get_elem(equipment, (unsigned)i);
    if (!config_setting_is_group(unit) || !config_setting_lookup_string(unit, "name", &name))
      continue;
    int w = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", name);
    if (w < 0) break;
    used += (size_t)w;
  }
  if (used >= size && size > 4) memcpy(buf + size - 4, "...", 4);
}

/* The dotted path of components [0, count) for messages. */
static void path_of(char *const *comp, int count, char *buf, size_t size) {
  size_t used = 0;
  buf[0] = '\0';
  for (int i = 0; i < count && used + 1 < size; i++) {
    int w = snprintf(buf + used, size - used, "%s%s", i ? "." : "", comp[i]);
    if (w < 0) break;
    used += (size_t)w;
  }
}

eqtune_status eqt_cfg_apply_override(config_t *cfg, const char *text, eqtune_error *err) {
  char key[MAX_KEY_SIZE], where[MAX_KEY_SIZE], why[300];
  char *comp[MAX_COMPONENTS];
  unsigned index;
  const char *eq = strchr(text, '=');
  if (!eq) return fail(err, text, "expected KEY=VALUE, e.g. body.length_m=25 (no '=' found)");
  /* Trim blanks around the key: "--set 'body.length_m = 25'" means the obvious thing. */
  const char *k0 = text, *k1 = eq;
  while (k0 < k1 && (*k0 == ' ' || *k0 == '\t')) k0++;
  while (k1 > k0 && (k1[-1] == ' ' || k1[-1] == '\t')) k1--;
  if (k0 == k1) return fail(err, text, "empty key, expected KEY=VALUE, e.g. body.length_m=25");
  if ((size_t)(k1 - k0) >= sizeof key)
    return fail(err, text, "key longer than %zu characters", sizeof key - 1);
  memcpy(key, k0, (size_t)(k1 - k0));
  key[k1 - k0] = '\0';
  const int n = split_key(key, comp);
  if (n == 0)
    return fail(err, text,
                "expected a dotted key such as body.length_m (empty component or "
                "more than %d levels)",
                MAX_COMPONENTS);
  const char *value = eq + 1;
  while (*value == ' ' || *value == '\t') value++;

  /* Walk to the parent group of the leaf, creating missing groups. */
  config_setting_t *cur = config_root_setting(cfg);
  for (int i = 0; i < n - 1; i++) {
    config_setting_t *next;
    path_of(comp, i, where, sizeof where); /* the path of cur */
    if (is_equipment_list(cur)) {
      next = eqt_cfg_find_unit(cur, comp[i], 0);
      if (!next) {
        char names[200];
        unit_names(cur, names, sizeof names);
        return fail(err, text, "no equipment named \"%.64s\" (%s%s)", comp[i],
                    names[0] ? "the units are " : "the problem has no equipment", names);
      }
    } else if (!config_setting_is_group(cur)) {
      if (!parse_index(comp[i], &index) || !(next = config_setting_get_elem(cur, index)))
        return fail(err, text, "%s is a list of %d elements; address one as %s.[N], N from 0",
                    where, config_setting_length(cur), where);
    } else {
      next = config_setting_get_member(cur, comp[i]);
      if (!next && config_setting_is_root(cur) && strcmp(comp[i], "equipment") == 0)
        return fail(err, text, "no equipment named \"%.64s\" (the problem has no equipment)",
                    comp[i + 1]);
      if (!next) {
        if (!valid_setting_name(comp[i]))
          return fail(err, text, "\"%.64s\" is not a valid key name", comp[i]);
        next = config_setting_add(cur, comp[i], CONFIG_TYPE_GROUP);
        if (!next) return eqtune_error_set(err, EQTUNE_ENOMEM, "--set %.200s: out of memory", text);
        mark(next, text);
      }
    }
    path_of(comp, i + 1, where, sizeof where); /* the path of next */
    if (!config_setting_is_aggregate(next))
      return fail(err, text, "%s is %s, not a group", where, type_phrase(next));
    if (config_setting_is_root(cur) && strcmp(comp[i], "equipment") == 0 &&
        !is_equipment_list(next))
      return fail(err, text, "equipment is %s, not a list of units", type_phrase(next));
    cur = next;
  }

  const char *leaf = comp[n - 1];
  path_of(comp, n - 1, where, sizeof where);
  if (is_equipment_list(cur))
    return fail(err, text,
                "a whole unit cannot be replaced; set its keys one by one, "
                "e.g. %s.%s.mass_kg=1200",
                where, leaf);
  if (!config_setting_is_group(cur)) {
    if (parse_index(leaf, &index))
      return fail(err, text,
                  "one element of %s cannot be replaced; set the whole of it, "
                  "e.g. %s=[...]",
                  where, where);
    return fail(err, text, "%s is a list of %d elements; address one as %s.[N], N from 0", where,
                config_setting_length(cur), where);
  }
  if (!valid_setting_name(leaf)) return fail(err, text, "\"%.64s\" is not a valid key name", leaf);

  config_t tmp;
  const config_setting_t *parsed = parse_value(value, &tmp, why, sizeof why);
  if (!parsed) {
    config_destroy(&tmp);
    return fail(err, text, "%s", why);
  }
  if (config_setting_get_member(cur, leaf)) config_setting_remove(cur, leaf);
  config_setting_t *made = copy_setting(cur, leaf, parsed);
  const int is_true =
      config_setting_type(parsed) == CONFIG_TYPE_BOOL && config_setting_get_bool(parsed);
  config_destroy(&tmp);
  if (!made) return eqtune_error_set(err, EQTUNE_ENOMEM, "--set %.200s: out of memory", text);
  mark(made, text);

  /* The coherent/speed swap (see the top of this file). */
  const config_setting_t *parent = config_setting_parent(cur);
  if (parent && config_setting_is_root(parent) &&
      strcmp(config_setting_name(cur), "excitation") == 0) {
    if (strcmp(leaf, "speed_kmh") == 0 && config_setting_get_member(cur, "coherent"))
      config_setting_remove(cur, "coherent");
    else if (strcmp(leaf, "coherent") == 0 && is_true &&
             config_setting_get_member(cur, "speed_kmh"))
      config_setting_remove(cur, "speed_kmh");
  }
  /* The pairs of a unit's mount (see the top of this file). */
  static const char *const pairs[][2] = {{"frequency_Hz", "stiffness_N_m"},
                                         {"damping_ratio", "damping_Ns_m"}};
  if (parent && is_equipment_list(parent))
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++)
      for (int w = 0; w < 2; w++)
        if (strcmp(leaf, pairs[i][w]) == 0 && config_setting_get_member(cur, pairs[i][!w]))
          config_setting_remove(cur, pairs[i][!w]);
  return EQTUNE_OK;
}
