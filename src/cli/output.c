#define _POSIX_C_SOURCE 200809L
#include "cli/output.h"

#include "util/format.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int output_open(output *o) {
  o->buf = NULL;
  o->len = 0;
  o->mem = open_memstream(&o->buf, &o->len);
  return o->mem ? 0 : -1;
}

void output_discard(output *o) {
  if (o->mem) fclose(o->mem);
  o->mem = NULL;
  free(o->buf);
  o->buf = NULL;
}

char *output_write_temporary(const char *path, const char *buf, size_t len, char *msg,
                             size_t msg_size) {
  const mode_t mask = umask(0);
  umask(mask);
  const mode_t mode = 0666 & ~mask;
  const size_t n = strlen(path) + sizeof ".tmpXXXXXX";
  char *tmp = malloc(n);
  if (!tmp) {
    snprintf(msg, msg_size, "%s: out of memory", path);
    return NULL;
  }
  snprintf(tmp, n, "%s.tmpXXXXXX", path);
  const int fd = mkstemp(tmp);
  if (fd < 0) {
    snprintf(msg, msg_size, "%s: cannot create: %s", path, strerror(errno));
    free(tmp);
    return NULL;
  }
  /* mkstemp creates 0600; give the file the permissions of any new file */
  int ok = fchmod(fd, mode) == 0;
  FILE *f = ok ? fdopen(fd, "wb") : NULL;
  ok = f && fwrite(buf, 1, len, f) == len && fflush(f) == 0;
  int saved = errno;
  if (f) {
    if (fclose(f) != 0 && ok) ok = 0, saved = errno;
  } else {
    close(fd);
  }
  if (!ok) {
    snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(saved));
    unlink(tmp);
    free(tmp);
    return NULL;
  }
  return tmp;
}

int output_commit(output *o, const char *path, char *msg, size_t msg_size) {
  if (fclose(o->mem) != 0) {
    o->mem = NULL;
    snprintf(msg, msg_size, "cannot build the output: %s", strerror(errno));
    output_discard(o);
    return -1;
  }
  o->mem = NULL;
  int rc = 0;
  if (!path || strcmp(path, "-") == 0) {
    if (fwrite(o->buf, 1, o->len, stdout) != o->len || fflush(stdout) != 0) {
      snprintf(msg, msg_size, "cannot write to standard output: %s", strerror(errno));
      rc = -1;
    }
  } else {
    /* a temporary file in the same directory, then rename: readers never see half a file */
    char *tmp = output_write_temporary(path, o->buf, o->len, msg, msg_size);
    if (!tmp) {
      rc = -1;
    } else {
      if (rename(tmp, path) != 0) {
        snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(errno));
        unlink(tmp);
        rc = -1;
      }
      free(tmp);
    }
  }
  free(o->buf);
  o->buf = NULL;
  return rc;
}

void format_number(char *buf, size_t size, double x) {
  if (!isfinite(x)) {
    snprintf(buf, size, "null");
    return;
  }
  eqtune_format_number(buf, size, x);
}

void out_num(output *o, double x) {
  char b[40];
  format_number(b, sizeof b, x);
  fputs(b, o->mem);
}

void out_json_string(output *o, const char *s) {
  fputc('"', o->mem);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p == '"' || *p == '\\') fprintf(o->mem, "\\%c", *p);
    else if (*p < 0x20) fprintf(o->mem, "\\u%04x", *p);
    else fputc(*p, o->mem);
  }
  fputc('"', o->mem);
}

void out_json_array(output *o, size_t n, const double *x, size_t stride) {
  fputc('[', o->mem);
  for (size_t i = 0; i < n; i++) {
    if (i) fputs(", ", o->mem);
    out_num(o, x[i * stride]);
  }
  fputc(']', o->mem);
}
