/* The "Result" section of index.html: the command's JSON document rendered as tables (a small
 * parser; a document it cannot parse is shown as text). An object's flat members go in a
 * two-column table, each deeper member in a subsection; an array of objects is a grid with a
 * column per key (a member that is a flat object in every row split into one column per
 * sub-key), its rows numbered. */
#include "cli/report_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- the command's JSON document as tables (index.html) ------------------------------------ */

typedef enum { JN_NULL, JN_FALSE, JN_TRUE, JN_NUMBER, JN_STRING, JN_ARRAY, JN_OBJECT } jn_type;

typedef struct jn {
  jn_type type;
  char *text;       /* a number as written, a string decoded to UTF-8 */
  size_t count;     /* elements or members */
  struct jn *items; /* [count] */
  char **keys;      /* [count], objects only */
} jn;

static void jn_free(jn *n) {
  if (!n) return;
  for (size_t i = 0; i < n->count; i++) {
    jn_free(&n->items[i]);
    if (n->keys) free(n->keys[i]);
  }
  free(n->items);
  free(n->keys);
  free(n->text);
  memset(n, 0, sizeof *n);
}

static void jp_space(const char **p) {
  while (**p == ' ' || **p == '\t' || **p == '\n' || **p == '\r') (*p)++;
}

static void utf8_put(char *out, size_t *len, unsigned long c) {
  if (c < 0x80) {
    out[(*len)++] = (char)c;
  } else if (c < 0x800) {
    out[(*len)++] = (char)(0xC0 | (c >> 6));
    out[(*len)++] = (char)(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    out[(*len)++] = (char)(0xE0 | (c >> 12));
    out[(*len)++] = (char)(0x80 | ((c >> 6) & 0x3F));
    out[(*len)++] = (char)(0x80 | (c & 0x3F));
  } else {
    out[(*len)++] = (char)(0xF0 | (c >> 18));
    out[(*len)++] = (char)(0x80 | ((c >> 12) & 0x3F));
    out[(*len)++] = (char)(0x80 | ((c >> 6) & 0x3F));
    out[(*len)++] = (char)(0x80 | (c & 0x3F));
  }
}

static int hex4(const char *s, unsigned long *v) {
  *v = 0;
  for (int i = 0; i < 4; i++) {
    const char c = s[i];
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
                : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return -1;
    *v = *v * 16 + (unsigned long)d;
  }
  return 0;
}

/* A JSON string at *p (at the opening quote), decoded; NULL on a syntax error. */
static char *jp_string(const char **p) {
  const char *s = *p + 1;
  size_t cap = 16, len = 0;
  for (const char *q = s; *q && *q != '"'; q++) cap++;
  char *out = malloc(4 * cap);
  if (!out) return NULL;
  while (*s && *s != '"') {
    if ((unsigned char)*s < 0x20) break;
    if (*s != '\\') {
      out[len++] = *s++;
      continue;
    }
    s++;
    unsigned long c;
    switch (*s) {
    case '"': case '\\': case '/': out[len++] = *s; s++; break;
    case 'b': out[len++] = '\b'; s++; break;
    case 'f': out[len++] = '\f'; s++; break;
    case 'n': out[len++] = '\n'; s++; break;
    case 'r': out[len++] = '\r'; s++; break;
    case 't': out[len++] = '\t'; s++; break;
    case 'u':
      if (hex4(s + 1, &c)) goto bad;
      s += 5;
      if (c >= 0xD800 && c < 0xDC00 && s[0] == '\\' && s[1] == 'u') {
        unsigned long lo;
        if (hex4(s + 2, &lo) == 0 && lo >= 0xDC00 && lo < 0xE000) {
          c = 0x10000 + ((c - 0xD800) << 10) + (lo - 0xDC00);
          s += 6;
        }
      }
      utf8_put(out, &len, c);
      break;
    default: goto bad;
    }
  }
  if (*s != '"') goto bad;
  out[len] = '\0';
  *p = s + 1;
  return out;
bad:
  free(out);
  return NULL;
}

static int jp_value(const char **p, jn *out, int depth);

/* Elements of an array or members of an object (at the opening bracket). */
static int jp_container(const char **p, jn *out, int depth, int object) {
  const char close = object ? '}' : ']';
  out->type = object ? JN_OBJECT : JN_ARRAY;
  (*p)++;
  jp_space(p);
  if (**p == close) {
    (*p)++;
    return 0;
  }
  size_t cap = 0;
  for (;;) {
    if (out->count == cap) {
      cap = cap ? 2 * cap : 8;
      jn *items = realloc(out->items, cap * sizeof *items);
      if (!items) return -1;
      out->items = items;
      if (object) {
        char **keys = realloc(out->keys, cap * sizeof *keys);
        if (!keys) return -1;
        out->keys = keys;
      }
    }
    jn *item = &out->items[out->count];
    memset(item, 0, sizeof *item);
    if (object) {
      jp_space(p);
      if (**p != '"') return -1;
      char *key = jp_string(p);
      if (!key) return -1;
      out->keys[out->count] = key;
      jp_space(p);
      if (**p != ':') {
        out->count++;
        return -1;
      }
      (*p)++;
    }
    out->count++;
    if (jp_value(p, item, depth + 1)) return -1;
    jp_space(p);
    if (**p == ',') {
      (*p)++;
      continue;
    }
    if (**p == close) {
      (*p)++;
      return 0;
    }
    return -1;
  }
}

static int jp_value(const char **p, jn *out, int depth) {
  if (depth > 64) return -1;
  jp_space(p);
  const char c = **p;
  if (c == '{' || c == '[') return jp_container(p, out, depth, c == '{');
  if (c == '"') {
    out->type = JN_STRING;
    return (out->text = jp_string(p)) ? 0 : -1;
  }
  static const struct {
    const char *word;
    jn_type type;
  } words[3] = {{"null", JN_NULL}, {"true", JN_TRUE}, {"false", JN_FALSE}};
  for (int i = 0; i < 3; i++)
    if (strncmp(*p, words[i].word, strlen(words[i].word)) == 0) {
      out->type = words[i].type;
      *p += strlen(words[i].word);
      return 0;
    }
  char *end;
  const double v = strtod(*p, &end);
  (void)v;
  if (end == *p || (c != '-' && (c < '0' || c > '9'))) return -1;
  out->type = JN_NUMBER;
  out->text = malloc((size_t)(end - *p) + 1);
  if (!out->text) return -1;
  memcpy(out->text, *p, (size_t)(end - *p));
  out->text[end - *p] = '\0';
  *p = end;
  return 0;
}

/* The whole document; -1 (and nothing to free) unless it is one JSON value. */
static int jn_parse(const char *text, jn *out) {
  memset(out, 0, sizeof *out);
  const char *p = text;
  if (jp_value(&p, out, 0) == 0) {
    jp_space(&p);
    if (*p == '\0') return 0;
  }
  jn_free(out);
  return -1;
}

static int jn_scalar(const jn *n) { return n->type != JN_ARRAY && n->type != JN_OBJECT; }

/* An object whose members are all scalars, or an array of scalars: fits in one cell. */
static int jn_flat(const jn *n) {
  if (jn_scalar(n)) return 1;
  for (size_t i = 0; i < n->count; i++)
    if (!jn_scalar(&n->items[i])) return 0;
  return 1;
}

static const jn *jn_member(const jn *n, const char *key) {
  if (n->type != JN_OBJECT) return NULL;
  for (size_t i = 0; i < n->count; i++)
    if (strcmp(n->keys[i], key) == 0) return &n->items[i];
  return NULL;
}

static void html_scalar(FILE *f, const jn *n) {
  switch (n->type) {
  case JN_NULL: fputs("<span class=\"null\">null</span>", f); break;
  case JN_TRUE: fputs("true", f); break;
  case JN_FALSE: fputs("false", f); break;
  case JN_NUMBER: {
    char b[64];
    report_num_text(b, sizeof b, strtod(n->text, NULL));
    fputs(b, f);
    break;
  }
  case JN_STRING: svg_escape(f, n->text); break;
  default: break;
  }
}

/* One cell: a scalar, or a flat object/array on one line ("a: 1, b: 2"), or deeper structure
 * as a nested definition list. */
static void html_cell(FILE *f, const jn *n) {
  if (jn_scalar(n)) {
    html_scalar(f, n);
    return;
  }
  if (n->count == 0) {
    fputs(n->type == JN_ARRAY ? "<span class=\"null\">none</span>" : "", f);
    return;
  }
  for (size_t i = 0; i < n->count; i++) {
    if (i) fputs(n->type == JN_OBJECT && !jn_flat(n) ? "<br>" : ", ", f);
    if (n->type == JN_OBJECT) {
      svg_escape(f, n->keys[i]);
      fputs(": ", f);
    }
    html_cell(f, &n->items[i]);
  }
}

/* The columns of an array of objects: every key in order of first appearance; a member that
 * is a flat object in every row is split into one column per sub-key. */
typedef struct {
  const char *key, *sub;
} column;

static int column_has(const column *c, size_t n, const char *key, const char *sub) {
  for (size_t i = 0; i < n; i++)
    if (strcmp(c[i].key, key) == 0 && ((!sub && !c[i].sub) || (sub && c[i].sub && strcmp(c[i].sub, sub) == 0)))
      return 1;
  return 0;
}

static int html_array_table(FILE *f, const jn *a, int numbered) {
  size_t cap = 0, n = 0;
  for (size_t r = 0; r < a->count; r++)
    for (size_t k = 0; k < a->items[r].count; k++) {
      const jn *v = &a->items[r].items[k];
      cap += v->type == JN_OBJECT && jn_flat(v) ? v->count : 1;
    }
  column *cols = malloc((cap ? cap : 1) * sizeof *cols);
  if (!cols) return -1;
  for (size_t r = 0; r < a->count; r++) {
    const jn *row = &a->items[r];
    for (size_t k = 0; k < row->count; k++) {
      const char *key = row->keys[k];
      /* "shown" selects the rows and "number" labels them (below): no columns of their own */
      if (numbered && (strcmp(key, "shown") == 0 || strcmp(key, "number") == 0)) continue;
      /* split only if no row has this member as anything but a flat object */
      int split = 1;
      for (size_t s = 0; s < a->count && split; s++) {
        const jn *v = jn_member(&a->items[s], key);
        if (v && !(v->type == JN_OBJECT && jn_flat(v))) split = 0;
      }
      if (split) {
        const jn *v = &row->items[k];
        for (size_t j = 0; j < v->count; j++)
          if (!column_has(cols, n, key, v->keys[j])) cols[n++] = (column){key, v->keys[j]};
      } else if (!column_has(cols, n, key, NULL)) {
        cols[n++] = (column){key, NULL};
      }
    }
  }
  fputs("<div class=\"wide\"><table class=\"grid\">\n<thead><tr>", f);
  if (numbered) fputs("<th>#</th>", f);
  for (size_t c = 0; c < n; c++) {
    fputs("<th>", f);
    svg_escape(f, cols[c].key);
    if (cols[c].sub) {
      fputs("<br><span class=\"sub\">", f);
      svg_escape(f, cols[c].sub);
      fputs("</span>", f);
    }
    fputs("</th>", f);
  }
  fputs("</tr></thead>\n<tbody>\n", f);
  /* rows marked "shown": false (the designs of a front that its table leaves out) are left
   * out here too, and rows with a "number" are labelled by it */
  size_t hidden = 0;
  for (size_t r = 0; r < a->count; r++) {
    const jn *row = &a->items[r];
    const jn *sh = jn_member(row, "shown"), *num = jn_member(row, "number");
    if (sh && sh->type == JN_FALSE) {
      hidden++;
      continue;
    }
    fputs("<tr>", f);
    if (numbered && num && num->type == JN_NUMBER) fprintf(f, "<th>%s</th>", num->text);
    else if (numbered) fprintf(f, "<th>%zu</th>", r + 1);
    for (size_t c = 0; c < n; c++) {
      const jn *v = jn_member(row, cols[c].key);
      if (v && cols[c].sub) v = jn_member(v, cols[c].sub);
      fputs(v && (v->type == JN_NUMBER) ? "<td class=\"num\">" : "<td>", f);
      if (v) html_cell(f, v);
      fputs("</td>", f);
    }
    fputs("</tr>\n", f);
  }
  fputs("</tbody></table></div>\n", f);
  if (hidden)
    fprintf(f, "<p>%zu of the %zu rows shown; every row is in <a href=\"result.json\">result.json</a>.</p>\n",
            a->count - hidden, a->count);
  free(cols);
  return 0;
}

static int html_json_section(FILE *f, const char *key, const jn *n, int level);

/* An object: its flat members in a two-column table, then a subsection per deeper member. */
static int html_object(FILE *f, const jn *o, int level) {
  int any = 0;
  for (size_t i = 0; i < o->count; i++) {
    if (!jn_flat(&o->items[i])) continue;
    if (!any) fputs("<table class=\"kv\">\n", f);
    any = 1;
    fputs("<tr><th>", f);
    svg_escape(f, o->keys[i]);
    fputs("</th><td>", f);
    html_cell(f, &o->items[i]);
    fputs("</td></tr>\n", f);
  }
  if (any) fputs("</table>\n", f);
  for (size_t i = 0; i < o->count; i++)
    if (!jn_flat(&o->items[i]) && html_json_section(f, o->keys[i], &o->items[i], level + 1)) return -1;
  return 0;
}

static int html_json_section(FILE *f, const char *key, const jn *n, int level) {
  const int h = level < 6 ? level : 6;
  fprintf(f, "<h%d id=\"result-", h);
  for (const char *k = key; *k; k++) fputc((*k >= 'a' && *k <= 'z') || (*k >= '0' && *k <= '9') ? *k : '-', f);
  fprintf(f, "\">");
  svg_escape(f, key);
  fprintf(f, "</h%d>\n", h);
  if (n->type == JN_OBJECT) return html_object(f, n, level);
  if (n->type == JN_ARRAY) {
    int objects = n->count > 0;
    for (size_t i = 0; i < n->count; i++) objects &= n->items[i].type == JN_OBJECT;
    if (objects) return html_array_table(f, n, 1);
    /* a list of anything else: numbered items */
    fputs("<ol>\n", f);
    for (size_t i = 0; i < n->count; i++) {
      fputs("<li>", f);
      if (n->items[i].type == JN_OBJECT) {
        if (html_object(f, &n->items[i], level + 1)) return -1;
      } else {
        html_cell(f, &n->items[i]);
      }
      fputs("</li>\n", f);
    }
    fputs("</ol>\n", f);
    return 0;
  }
  fputs("<p>", f);
  html_scalar(f, n);
  fputs("</p>\n", f);
  return 0;
}

int report_result_html(FILE *f, const report_context *r) {
  jn doc;
  if (jn_parse(r->in->json, &doc) == 0) {
    int bad = 0;
    if (doc.type == JN_OBJECT) bad = html_object(f, &doc, 3);
    else bad = html_json_section(f, "result", &doc, 3);
    jn_free(&doc);
    return bad;
  }
  fputs("<pre>", f);
  svg_escape(f, r->in->json);
  fputs("</pre>\n", f);
  return 0;
}
