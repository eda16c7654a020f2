/* The --report writer (src/cli/report.c): the files it writes, the CSV read back against the
 * band grid, SVG that is well-formed enough to open, escaping of user text, and the failures
 * (DIR is a regular file, DIR cannot be created, a file cannot be replaced) leaving no
 * temporaries behind. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/record.h"
#include "cli/report.h"
#include "eqtune/envelope.h"
#include "eqtune/model.h"
#include "test_util.h"
#include "test_vehicles.h"

/* problems/paper.cfg: Table 2 of the seed paper (test_vehicles.h) with the units' footprints. */
static eqtune_vehicle paper(eqtune_equipment eq[3]) {
  eqtune_vehicle v = paper_vehicle(eq, 1);
  const double len[3] = {2.0, 3.0, 2.0};
  for (int i = 0; i < 3; i++) eq[i].length_m = len[i];
  return v;
}

/* The whole file, NUL-terminated (NULL if it cannot be read). */
static char *slurp(const char *dir, const char *name) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, len = 0;
  char *buf = malloc(cap);
  size_t got;
  while (buf && (got = fread(buf + len, 1, cap - len - 1, f)) > 0) {
    len += got;
    if (cap - len < 2) {
      char *bigger = realloc(buf, cap *= 2);
      if (!bigger) free(buf);
      buf = bigger;
    }
  }
  fclose(f);
  if (buf) buf[len] = '\0';
  return buf;
}

static int exists(const char *dir, const char *name) {
  char path[512];
  struct stat st;
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Entries of dir whose name contains ".tmp". */
static int temporaries(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return -1;
  int n = 0;
  for (struct dirent *e; (e = readdir(d));) n += strstr(e->d_name, ".tmp") != NULL;
  closedir(d);
  return n;
}

static size_t count_of(const char *s, const char *what) {
  size_t n = 0;
  for (const char *p = s; (p = strstr(p, what)); p += strlen(what)) n++;
  return n;
}

/* Well-formed enough: one root <svg ...> ... </svg>, as many '<' as '>', every '&' starts an
 * entity. */
static int svg_ok(const char *s) {
  if (!s || strncmp(s, "<svg", 4) != 0) return 0;
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == ' ')) n--;
  if (n < 6 || strncmp(s + n - 6, "</svg>", 6) != 0) return 0;
  if (count_of(s, "<") != count_of(s, ">")) return 0;
  if (count_of(s, "<svg") != 1 || count_of(s, "</svg>") != 1) return 0;
  static const char *const entities[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
  for (const char *p = s; (p = strchr(p, '&')); p++) {
    int known = 0;
    for (size_t k = 0; k < sizeof entities / sizeof *entities; k++)
      known |= strncmp(p, entities[k], strlen(entities[k])) == 0;
    if (!known) return 0;
  }
  return 1;
}

/* envelope.csv read back: header, then one row per band-grid frequency with five numbers, the
 * frequencies exactly those of eqtune_band_grid (round-trip precision). Returns the rows read
 * or 0 on any format error; *differs is set if before and after differ anywhere. */
static size_t read_csv(const char *csv, const double *grid, size_t grid_count, int *differs) {
  const char *header = "frequency_Hz,before,before_position_m,after,after_position_m\n";
  if (!csv || strncmp(csv, header, strlen(header)) != 0) return 0;
  const char *p = csv + strlen(header);
  size_t rows = 0;
  *differs = 0;
  while (*p) {
    double v[5];
    for (int k = 0; k < 5; k++) {
      char *end;
      v[k] = strtod(p, &end);
      if (end == p || !isfinite(v[k]) || *end != (k < 4 ? ',' : '\n')) return 0;
      p = end + 1;
    }
    if (rows >= grid_count || v[0] != grid[rows] || !(v[1] > 0) || !(v[3] > 0)) return 0;
    if (v[2] < 0 || v[2] > 25 || v[4] < 0 || v[4] > 25) return 0;
    if (v[1] != v[3]) *differs = 1;
    rows++;
  }
  return rows;
}

/* Coordinate pairs in the first <polyline points="..."> of s. */
static size_t polyline_points(const char *s) {
  const char *p = strstr(s, "<polyline");
  if (!p || !(p = strstr(p, "points=\""))) return 0;
  p += strlen("points=\"");
  size_t n = 0;
  for (; *p && *p != '"'; p++) n += *p == ',';
  return n;
}

int main(void) {
  char base[] = "/tmp/eqtune_test_report_XXXXXX";
  if (!mkdtemp(base)) {
    perror("mkdtemp");
    return 1;
  }
  char dir[256], msg[512];
  snprintf(dir, sizeof dir, "%s/report", base);

  eqtune_equipment eq_before[3], eq_after[3];
  const eqtune_vehicle before = paper(eq_before);
  eqtune_vehicle after = paper(eq_after);
  eq_after[0].position_m = 17.0;
  const eqtune_analysis an = eqtune_analysis_default();
  const double keep_out[1][2] = {{1.9, 5.1}};
  eqtune_constraint_spec cs = eqtune_constraint_spec_default();
  cs.keep_out_count = 1;
  cs.keep_out_m = keep_out;
  /* a front of three designs, its reference point, and the cloud: the front's three and one
   * dominated design */
  eqtune_pareto_point points[3] = {{.f = {1.5, 0.8}}, {.f = {1.2, 1.1}}, {.f = {1.0, 1.4}}};
  double cloud[8] = {1.5, 0.8, 1.2, 1.1, 1.0, 1.4, 1.6, 1.5};
  const eqtune_pareto_front front = {.count = 3, .points = points, .reference = {2.0, 2.0},
                                     .cloud_count = 4, .cloud_f = cloud};
  /* the command's document, written as a command writes it: text and values at once */
  output js = {0};
  report_doc *doc = report_doc_create();
  TEST_COND("a document and its memory stream open", doc && output_open(&js) == 0);
  json_writer w;
  json_init(&w, &js);
  w.doc = doc;
  json_begin_object(&w);
  json_key_string(&w, "command", "optimize");
  json_key(&w, "best");
  json_begin_object(&w);
  json_key_number(&w, "eq1.position_m", 17);
  json_end_object(&w);
  json_key(&w, "alternatives");
  json_begin_array(&w);
  for (int k = 0; k < 2; k++) {
    json_begin_object(&w);
    json_key_integer(&w, "rank", k + 2);
    json_key_number(&w, "objective", k == 0 ? 0.1 + 0.2 : NAN);
    json_key(&w, "x");
    json_numbers(&w, 2, (const double[]){1.5, 2.5}, 1);
    json_end_object(&w);
  }
  json_end_array(&w);
  json_end_object(&w);
  json_finish(&w);
  fflush(js.mem);
  const char *json = js.buf;
  report_input in = {
      .title = "eqtune optimize problems/paper.cfg",
      .before = &before,
      .after = &after,
      .analysis = &an,
      .constraints = &cs,
      .front = &front,
      .json = json,
      .result = doc,
  };

  /* ---- a full report into a directory that does not exist yet ---- */
  msg[0] = '\0';
  int rc = report_write(dir, &in, msg, sizeof msg);
  TEST_COND("report_write succeeds into a new directory", rc == 0);
  if (rc != 0) printf("  message: %s\n", msg);
  const char *names[6] = {"result.json", "envelope.csv", "envelope.svg", "layout.svg", "pareto.svg",
                          "index.html"};
  for (int i = 0; i < 6; i++) {
    char label[64];
    snprintf(label, sizeof label, "%s is written", names[i]);
    TEST_COND(label, exists(dir, names[i]));
  }
  TEST_COND("no temporaries are left", temporaries(dir) == 0);

  char *text = slurp(dir, "result.json");
  TEST_COND("result.json is the JSON text as given", text && strcmp(text, json) == 0);
  free(text);

  const size_t grid_count = eqtune_band_grid(an.band_Hz, an.step_Hz, NULL);
  double *grid = malloc(grid_count * sizeof *grid);
  eqtune_band_grid(an.band_Hz, an.step_Hz, grid);
  text = slurp(dir, "envelope.csv");
  int differs = 0;
  const size_t rows = read_csv(text, grid, grid_count, &differs);
  TEST_COND("envelope.csv has one row per band-grid frequency, each parsing back", rows == grid_count);
  TEST_COND("envelope.csv has header + grid rows lines", text && count_of(text, "\n") == grid_count + 1);
  TEST_COND("moving eq1 changes the envelope", differs);
  free(text);

  text = slurp(dir, "envelope.svg");
  TEST_COND("envelope.svg is well-formed", svg_ok(text));
  TEST_COND("envelope.svg draws two curves", text && count_of(text, "<polyline") == 2);
  TEST_COND("envelope.svg's curve has every grid point", text && polyline_points(text) == grid_count);
  TEST_COND("envelope.svg marks peak1 and peak2 of both curves",
            text && count_of(text, ">peak1 ") == 2 && count_of(text, ">peak2 ") == 2);
  TEST_COND("envelope.svg labels the axes with units",
            text && strstr(text, "frequency (Hz)") && strstr(text, "displacement envelope (m/m)"));
  TEST_COND("envelope.svg has a legend", text && strstr(text, ">before<") && strstr(text, ">after<"));
  free(text);

  text = slurp(dir, "layout.svg");
  TEST_COND("layout.svg is well-formed", svg_ok(text));
  TEST_COND("layout.svg draws the keep-out zone", text && strstr(text, "keep-out [1.9, 5.1] m"));
  TEST_COND("layout.svg names every unit before and after",
            text && count_of(text, ">eq1<") == 2 && count_of(text, ">eq2<") == 2 &&
                count_of(text, ">eq3<") == 2);
  TEST_COND("layout.svg draws four wheelsets before and four after", text && count_of(text, "<circle") == 8);
  TEST_COND("layout.svg gives each unit's mass and suspension frequency",
            text && count_of(text, ">1000 kg<") + count_of(text, ">5000 kg<") == 6 &&
                count_of(text, " Hz<") == 6);
  free(text);

  text = slurp(dir, "pareto.svg");
  TEST_COND("pareto.svg is well-formed", svg_ok(text));
  TEST_COND("pareto.svg has the three points, the cloud's four and the reference",
            text && count_of(text, "<circle") == 3 + 4 && count_of(text, "r=\"1.6\"") == 4 &&
                strstr(text, "reference point (2, 2)"));
  TEST_COND("pareto.svg says what the grey cloud is",
            text && strstr(text, "grey: 4 feasible designs evaluated"));
  TEST_COND("pareto.svg joins the front with a step line", text && strstr(text, "<path"));
  free(text);

  text = slurp(dir, "index.html");
  TEST_COND("index.html is an HTML page with its CSS inline",
            text && strncmp(text, "<!DOCTYPE html>", 15) == 0 && strstr(text, "<style>") &&
                strstr(text, "</html>\n"));
  TEST_COND("index.html shows the three plots beside it",
            text && strstr(text, "src=\"envelope.svg\"") && strstr(text, "src=\"layout.svg\"") &&
                strstr(text, "src=\"pareto.svg\""));
  TEST_COND("index.html refers to nothing on the network",
            text && !strstr(text, "http:") && !strstr(text, "https:") && !strstr(text, "<script"));
  TEST_COND("index.html tables the JSON document",
            text && strstr(text, "<th>command</th><td>optimize</td>") &&
                strstr(text, "eq1.position_m: 17"));
  /* result.json has 0.1 + 0.2 to the last digit, the table six significant digits; a NaN is
   * null in both; an array of objects is a grid, its rows numbered */
  TEST_COND("result.json has the shortest round-trip number and null",
            json && strstr(json, "0.30000000000000004") && strstr(json, "\"objective\": null"));
  TEST_COND("index.html grids the array of objects, numbers to six digits",
            text && strstr(text, "<th>#</th><th>rank</th><th>objective</th><th>x</th>") &&
                strstr(text, "<tr><th>1</th><td class=\"num\">2</td><td class=\"num\">0.3</td>"
                             "<td>1.5, 2.5</td></tr>") &&
                strstr(text, "<tr><th>2</th><td class=\"num\">3</td><td><span class=\"null\">"
                             "null</span></td>"));
  TEST_COND("index.html compares before and after", text && strstr(text, "peak1 height (m/m)") &&
                                                       strstr(text, "<td class=\"num changed\">17</td>"));
  free(text);

  /* ---- user text is escaped ---- */
  snprintf(eq_before[1].name, sizeof eq_before[1].name, "a<b&c\"d");
  snprintf(eq_after[1].name, sizeof eq_after[1].name, "a<b&c\"d");
  in.title = "R&D <draft>";
  in.front = NULL;
  in.after = &before; /* nothing proposed */
  rc = report_write(dir, &in, msg, sizeof msg);
  TEST_COND("report_write succeeds into an existing directory", rc == 0);
  if (rc != 0) printf("  message: %s\n", msg);
  TEST_COND("without a front, the old pareto.svg is removed", !exists(dir, "pareto.svg"));
  text = slurp(dir, "layout.svg");
  TEST_COND("layout.svg stays well-formed with '<', '&' and '\"' in a name", svg_ok(text));
  TEST_COND("the name is escaped", text && strstr(text, ">a&lt;b&amp;c&quot;d<") && !strstr(text, "a<b"));
  TEST_COND("the title is escaped", text && strstr(text, "R&amp;D &lt;draft&gt;"));
  free(text);
  text = slurp(dir, "envelope.svg");
  TEST_COND("envelope.svg stays well-formed with '<' and '&' in the title", svg_ok(text));
  free(text);
  text = slurp(dir, "envelope.csv");
  TEST_COND("after == before gives equal curves", read_csv(text, grid, grid_count, &differs) == grid_count && !differs);
  free(text);

  /* ---- failures ---- */
  char file[512];
  snprintf(file, sizeof file, "%s/plain", base);
  FILE *f = fopen(file, "w");
  if (f) fputs("x", f), fclose(f);
  msg[0] = '\0';
  rc = report_write(file, &in, msg, sizeof msg);
  TEST_COND("a regular file as DIR fails", rc == -1);
  TEST_COND("... with DIR: cannot create", strstr(msg, file) && strstr(msg, "cannot create"));
  TEST_COND("... and leaves the file alone", (text = slurp(base, "plain")) && strcmp(text, "x") == 0);
  free(text);

  char deep[300];
  snprintf(deep, sizeof deep, "%s/missing/report", base);
  msg[0] = '\0';
  rc = report_write(deep, &in, msg, sizeof msg);
  TEST_COND("a DIR whose parent is missing fails with a message",
            rc == -1 && strstr(msg, "cannot create") && strstr(msg, "No such file"));

  /* envelope.csv cannot be replaced (it is a directory): nothing half-written stays behind */
  char blocker[300];
  snprintf(blocker, sizeof blocker, "%s/blocked", base);
  mkdir(blocker, 0777);
  snprintf(file, sizeof file, "%s/envelope.csv", blocker);
  mkdir(file, 0777);
  msg[0] = '\0';
  rc = report_write(blocker, &in, msg, sizeof msg);
  TEST_COND("a file that cannot be replaced fails", rc == -1 && strstr(msg, "envelope.csv"));
  TEST_COND("... and removes the temporaries", temporaries(blocker) == 0);

  msg[0] = '\0';
  in.json = NULL;
  TEST_COND("incomplete input fails", report_write(dir, &in, msg, sizeof msg) == -1 && msg[0]);
  in.json = json;
  TEST_COND("an empty DIR fails", report_write("", &in, msg, sizeof msg) == -1);

  /* a document that is not one value (a second root) cannot be tabled: index.html fails, and
   * nothing is written */
  report_doc *two = report_doc_create();
  report_doc_open(two, 1);
  report_doc_close(two);
  report_doc_null(two);
  in.result = two;
  snprintf(deep, sizeof deep, "%s/two-roots", base);
  msg[0] = '\0';
  rc = report_write(deep, &in, msg, sizeof msg);
  TEST_COND("a document of two values fails at index.html",
            rc == -1 && strstr(msg, "index.html") && !exists(base, "two-roots"));
  report_doc_destroy(two);
  /* no document as values: the result section is the JSON text, escaped */
  in.result = NULL;
  snprintf(deep, sizeof deep, "%s/text-only", base);
  rc = report_write(deep, &in, msg, sizeof msg);
  text = rc == 0 ? slurp(deep, "index.html") : NULL;
  TEST_COND("without the document as values, index.html shows the JSON text",
            text && strstr(text, "<pre>{&quot;command&quot;: &quot;optimize&quot;"));
  free(text);
  in.result = doc;

  /* a vehicle the model rejects: an error, and DIR is not created */
  eqtune_equipment eq_bad[3];
  eqtune_vehicle bad = paper(eq_bad);
  eq_bad[2].mass_kg = -1.0;
  in.before = in.after = &bad;
  snprintf(deep, sizeof deep, "%s/never", base);
  msg[0] = '\0';
  rc = report_write(deep, &in, msg, sizeof msg);
  struct stat st;
  TEST_COND("an invalid vehicle fails before DIR is touched",
            rc == -1 && strstr(msg, "mass") && stat(deep, &st) != 0);

  /* clean up */
  const char *all[] = {"result.json", "envelope.csv", "envelope.svg", "layout.svg", "pareto.svg"};
  for (int i = 0; i < 5; i++) {
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, all[i]);
    unlink(path);
    snprintf(path, sizeof path, "%s/%s", blocker, all[i]);
    unlink(path);
  }
  rmdir(file);
  rmdir(blocker);
  rmdir(dir);
  snprintf(file, sizeof file, "%s/text-only", base);
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    char path[600];
    snprintf(path, sizeof path, "%s/%s", file, names[i]);
    unlink(path);
  }
  rmdir(file);
  report_doc_destroy(doc);
  output_discard(&js);
  snprintf(file, sizeof file, "%s/plain", base);
  unlink(file);
  rmdir(base);
  free(grid);
  return test_report();
}
