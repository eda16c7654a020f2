/* The files of a report written into DIR whole or not at all (report_write_files, report.h).
 *
 * Each document goes to a temporary file beside its destination (output_dest_open, which also
 * follows a symbolic link and writes a FIFO or device in place); only when all of them are
 * written are they renamed into place, so a failed write replaces nothing. (A failed rename,
 * which needs a concurrent change of DIR, can leave the earlier files of the report replaced and
 * the later ones not; every file is still whole.) */
#define _POSIX_C_SOURCE 200809L
#include "cli/report_internal.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/output.h"

void report_msg(char *msg, size_t msg_size, const char *fmt, ...) {
  if (!msg || msg_size == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, msg_size, fmt, ap);
  va_end(ap);
}

char *report_join(const char *dir, const char *name) {
  const size_t n = strlen(dir) + 1 + strlen(name) + 1;
  char *p = malloc(n);
  if (p) snprintf(p, n, "%s/%s", dir, name);
  return p;
}

/* DIR itself: an existing directory is used as it is; a missing one is created (its parent must
 * exist). */
static int prepare_dir(const char *dir, char *msg, size_t msg_size) {
  struct stat st;
  if (stat(dir, &st) != 0) {
    if (errno != ENOENT) {
      report_msg(msg, msg_size, "%s: cannot create: %s", dir, strerror(errno));
      return -1;
    }
    if (mkdir(dir, 0777) == 0) return 0;
    if (errno != EEXIST || stat(dir, &st) != 0) { /* EEXIST: someone made it meanwhile */
      report_msg(msg, msg_size, "%s: cannot create: %s", dir, strerror(errno));
      return -1;
    }
  }
  if (!S_ISDIR(st.st_mode)) {
    report_msg(msg, msg_size, "%s: cannot create: it exists and is not a directory", dir);
    return -1;
  }
  return 0;
}

int report_write_files(const char *dir, size_t count, const char *const *names,
                       char *const *bufs, const size_t *lens, char *msg, size_t msg_size) {
  char **path = calloc(count ? count : 1, sizeof *path);
  output_dest *dest = calloc(count ? count : 1, sizeof *dest);
  int *opened = calloc(count ? count : 1, sizeof *opened);
  int rc = -1;
  if (!path || !dest || !opened) {
    report_msg(msg, msg_size, "%s: out of memory", dir);
    goto done;
  }
  if (prepare_dir(dir, msg, msg_size) != 0) goto done;
  for (size_t d = 0; d < count; d++) {
    if (!(path[d] = report_join(dir, names[d]))) {
      report_msg(msg, msg_size, "%s: out of memory", dir);
      goto done;
    }
    if (output_dest_open(&dest[d], path[d], msg, msg_size) != 0) goto done;
    opened[d] = 1;
    if (lens[d] && fwrite(bufs[d], 1, lens[d], dest[d].f) != lens[d]) {
      /* the error stays in the stream: output_dest_finish reports it */
    }
    if (output_dest_finish(&dest[d], msg, msg_size) != 0) goto done;
  }
  for (size_t d = 0; d < count; d++) {
    opened[d] = 0;
    if (output_dest_commit(&dest[d], msg, msg_size) != 0) goto done;
  }
  rc = 0;
done:
  for (size_t d = 0; path && d < count; d++) {
    if (opened && opened[d]) output_dest_abandon(&dest[d]);
    free(path[d]);
  }
  free(path);
  free(dest);
  free(opened);
  return rc;
}
