/* The "Result" section of index.html: the command's JSON document as tables, from the values the
 * command wrote (report_doc, built by its json_writer: report.h), not from parsing its text.
 * An object's flat members go in a two-column table, each deeper member in a subsection; an array of objects is a grid with a
 * column per key (a member that is a flat object in every row split into one column per
 * sub-key), its rows numbered. */
#include "cli/report_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/output.h"

/* ---- the document, built as the command writes it ---------------------------------------- */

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

enum { DOC_MAX_DEPTH = 64 };

struct report_doc {
  jn root;
  jn *open[DOC_MAX_DEPTH]; /* the containers being written, outermost first */
  int depth;
  int started;             /* the root value has begun */
  char *key;               /* the key of the next member */
  int failed;              /* out of memory, or not one well-formed value */
};

report_doc *report_doc_create(void) { return calloc(1, sizeof(report_doc)); }

void report_doc_destroy(report_doc *d) {
  if (!d) return;
  jn_free(&d->root);
  free(d->key);
  free(d);
}

static char *text_copy(const char *s) {
  const size_t n = strlen(s) + 1;
  char *p = malloc(n);
  if (p) memcpy(p, s, n);
  return p;
}

/* The node of the next value: the root, or a new element or member of the innermost open
 * container; NULL (and the document failed) when there is no place for one. */
static jn *next_node(report_doc *d) {
  if (d->failed) return NULL;
  if (d->depth == 0) {
    if (d->started) goto bad;
    d->started = 1;
    return &d->root;
  }
  jn *c = d->open[d->depth - 1];
  const int object = c->type == JN_OBJECT;
  if (object && !d->key) goto bad;
  if ((c->count & (c->count - 1)) == 0) { /* 0, 1, 2, 4, ...: grow to the next power of two */
    const size_t cap = c->count ? 2 * c->count : 1;
    jn *items = realloc(c->items, cap * sizeof *items);
    if (!items) goto bad;
    c->items = items;
    if (object) {
      char **keys = realloc(c->keys, cap * sizeof *keys);
      if (!keys) goto bad;
      c->keys = keys;
    }
  }
  jn *n = &c->items[c->count];
  memset(n, 0, sizeof *n);
  if (object) c->keys[c->count] = d->key, d->key = NULL;
  c->count++;
  return n;
bad:
  d->failed = 1;
  return NULL;
}

void report_doc_open(report_doc *d, int object) {
  jn *n = next_node(d);
  if (!n) return;
  n->type = object ? JN_OBJECT : JN_ARRAY;
  if (d->depth == DOC_MAX_DEPTH) {
    d->failed = 1;
    return;
  }
  d->open[d->depth++] = n;
}

void report_doc_close(report_doc *d) {
  if (d->depth > 0) d->depth--;
  else d->failed = 1;
}

void report_doc_key(report_doc *d, const char *key) {
  free(d->key);
  if (!(d->key = text_copy(key))) d->failed = 1;
}

static void scalar(report_doc *d, jn_type type, const char *text) {
  jn *n = next_node(d);
  if (!n) return;
  n->type = type;
  if (text && !(n->text = text_copy(text))) d->failed = 1;
}

/* A number as result.json has it (shortest round trip; non-finite: null). */
void report_doc_number(report_doc *d, double x) {
  char b[40];
  if (!isfinite(x)) {
    scalar(d, JN_NULL, NULL);
    return;
  }
  format_number(b, sizeof b, x);
  scalar(d, JN_NUMBER, b);
}

void report_doc_integer(report_doc *d, long long x) {
  char b[32];
  snprintf(b, sizeof b, "%lld", x);
  scalar(d, JN_NUMBER, b);
}

void report_doc_string(report_doc *d, const char *s) { scalar(d, JN_STRING, s); }
void report_doc_bool(report_doc *d, int b) { scalar(d, b ? JN_TRUE : JN_FALSE, NULL); }
void report_doc_null(report_doc *d) { scalar(d, JN_NULL, NULL); }

/* ---- the document as tables ---------------------------------------------------------------- */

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
  const report_doc *d = r->in->result;
  if (d) {
    if (d->failed || !d->started || d->depth != 0) return -1;
    if (d->root.type == JN_OBJECT) return html_object(f, &d->root, 3);
    return html_json_section(f, "result", &d->root, 3);
  }
  /* no document given: the JSON text as it is */
  fputs("<pre>", f);
  svg_escape(f, r->in->json);
  fputs("</pre>\n", f);
  return 0;
}
