/* --report DIR (report.h): the table of plots and the writer that walks it.
 *
 * Order of work, so that a failure leaves as little behind as possible: the envelopes of both
 * vehicles are computed first, then every document is built in memory, and only then is DIR
 * touched, whole or not at all (report_write_files). A new plot is one row of report_plots:
 * its file, its writer, whether this report has it, and its figure in index.html; the writer
 * below and index.html's plots and files sections walk the table. */
#define _POSIX_C_SOURCE 200809L
#include "cli/report_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

const report_plot_doc report_plots[] = {
    {"envelope.svg", report_envelope_svg, NULL, report_envelope_figure},
    {"layout.svg", report_layout_svg, NULL, report_layout_figure},
    {"pareto.svg", report_pareto_svg, report_pareto_wanted, report_pareto_figure},
};
const size_t report_plot_count = sizeof report_plots / sizeof report_plots[0];

int report_plot_wanted(const report_plot_doc *p, const report_input *in) {
  return !p->wanted || p->wanted(in);
}

/* The command and the problem file from a title "eqtune COMMAND PATH". */
static void names_of(const char *title, report_names *n) {
  memset(n, 0, sizeof *n);
  if (strncmp(title, "eqtune ", 7) == 0) {
    const char *cmd = title + 7, *sp = strchr(cmd, ' ');
    if (sp && (size_t)(sp - cmd) < sizeof n->command) {
      memcpy(n->command, cmd, (size_t)(sp - cmd));
      snprintf(n->problem, sizeof n->problem, "%s", sp + 1);
    }
  }
  const char *base = strrchr(n->problem, '/');
  base = base ? base + 1 : n->problem;
  if (base[0]) snprintf(n->vehicle, sizeof n->vehicle, "the vehicle of %s", base);
  else snprintf(n->vehicle, sizeof n->vehicle, "the vehicle");
}

static int write_json(FILE *f, const report_context *r) {
  fputs(r->in->json, f);
  return 0;
}

enum { FIXED_DOCS = 3, MAX_DOCS = FIXED_DOCS + sizeof report_plots / sizeof report_plots[0] };

/* The documents of this report, in the order they are written: result.json, envelope.csv, the
 * plots it has, and index.html last, the page that links them. */
static size_t report_docs(const report_input *in, const char **names, report_writer *writers) {
  size_t n = 0;
  names[n] = "result.json", writers[n++] = write_json;
  names[n] = "envelope.csv", writers[n++] = report_write_csv;
  for (size_t p = 0; p < report_plot_count; p++)
    if (report_plot_wanted(&report_plots[p], in))
      names[n] = report_plots[p].file, writers[n++] = report_plots[p].write;
  names[n] = "index.html", writers[n++] = report_index_html;
  return n;
}

/* Every document in memory: 0, or -1 with a message (the buffers are the caller's to free). */
static int build_docs(const char *dir, const report_context *r, size_t n, const char *const *names,
                      const report_writer *writers, char **bufs, size_t *lens, char *msg,
                      size_t msg_size) {
  for (size_t d = 0; d < n; d++) {
    FILE *f = open_memstream(&bufs[d], &lens[d]);
    if (!f) {
      report_msg(msg, msg_size, "%s: cannot build %s: %s", dir, names[d], strerror(errno));
      return -1;
    }
    int bad = writers[d](f, r);
    if (ferror(f)) bad = -1;
    if (fclose(f) != 0) bad = -1;
    if (bad) {
      report_msg(msg, msg_size, "%s: cannot build %s: out of memory", dir, names[d]);
      return -1;
    }
  }
  return 0;
}

int report_write(const char *dir, const report_input *in, char *msg, size_t msg_size) {
  if (!dir || !dir[0]) {
    report_msg(msg, msg_size, "report: found an empty directory name, expected a path");
    return -1;
  }
  if (!in || !in->before || !in->after || !in->analysis || !in->json) {
    report_msg(msg, msg_size, "%s: cannot create: the report input is incomplete", dir);
    return -1;
  }
  const eqtune_quantity q = in->analysis->quantity;
  if (!eqtune_quantity_name(q) || !eqtune_quantity_unit(q)) {
    report_msg(msg, msg_size, "%s: cannot create: found analysis quantity %d, expected "
               "displacement, velocity or acceleration", dir, (int)q);
    return -1;
  }
  const char *title = in->title && in->title[0] ? in->title : "eqtune report";
  report_names nm;
  names_of(title, &nm);
  const char *names[MAX_DOCS];
  report_writer writers[MAX_DOCS];
  char *bufs[MAX_DOCS] = {0};
  size_t lens[MAX_DOCS] = {0};
  const size_t n = report_docs(in, names, writers);
  curves c = {0};
  const report_context r = {.in = in, .nm = &nm, .title = title, .c = &c,
                            .quantity_label = eqtune_quantity_name(q),
                            .quantity_unit = eqtune_quantity_unit(q)};
  int rc = -1;
  if (report_curves_compute(in, &c, msg, msg_size) != 0) goto done;
  if (build_docs(dir, &r, n, names, writers, bufs, lens, msg, msg_size) != 0) goto done;
  if (report_write_files(dir, n, names, bufs, lens, msg, msg_size) != 0) goto done;
  /* A plot this report does not have (pareto.svg without a front): the file of an earlier run
   * would not belong to it. */
  for (size_t p = 0; p < report_plot_count; p++) {
    if (report_plot_wanted(&report_plots[p], in)) continue;
    char *old = report_join(dir, report_plots[p].file);
    if (old) unlink(old);
    free(old);
  }
  rc = 0;
done:
  for (size_t d = 0; d < n; d++) free(bufs[d]);
  report_curves_free(&c);
  return rc;
}
