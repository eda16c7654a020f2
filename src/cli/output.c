#define _POSIX_C_SOURCE 200809L
#include "cli/output.h"

#include "util/format.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#if defined(__linux__)
#include <linux/magic.h> /* PROC_SUPER_MAGIC */
#include <sys/vfs.h>     /* statfs */
#endif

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

/* ---- the table of temporary files (for the signal handlers) ---------------------------------
 *
 * A handler may only read what cannot change under it: each entry is a fixed buffer that is
 * written while the three signals are blocked, and then marked in use (a sig_atomic_t). mkstemp
 * creates the file with those signals blocked, so no signal can arrive between the file's
 * creation and its name being in the table; the entry is released, again with them blocked,
 * after the rename or unlink that ends the temporary's life. Eight entries: the report writes
 * five files at once, the other commands one. */

enum { TEMPORARY_SLOTS = 8 };
static char temporary_name[TEMPORARY_SLOTS][PATH_MAX];
static volatile sig_atomic_t temporary_used[TEMPORARY_SLOTS];

static const int CLEANUP_SIGNALS[] = {SIGHUP, SIGINT, SIGTERM};
enum { CLEANUP_SIGNAL_COUNT = sizeof CLEANUP_SIGNALS / sizeof CLEANUP_SIGNALS[0] };
/* which of CLEANUP_SIGNALS have output.c's own handler (they had the default disposition) */
static int own_handler[CLEANUP_SIGNAL_COUNT];

void output_remove_temporaries(void) {
  for (int i = 0; i < TEMPORARY_SLOTS; i++)
    if (temporary_used[i]) unlink(temporary_name[i]); /* unlink is async-signal-safe */
}

/* For a signal that would have killed the process: remove the temporaries, then die of it. */
static void on_fatal_signal(int sig) {
  output_remove_temporaries();
  signal(sig, SIG_DFL);
  raise(sig);
}

static void block_cleanup_signals(sigset_t *old) {
  sigset_t set;
  sigemptyset(&set);
  for (int i = 0; i < CLEANUP_SIGNAL_COUNT; i++) sigaddset(&set, CLEANUP_SIGNALS[i]);
  sigprocmask(SIG_BLOCK, &set, old);
}

static void restore_signals(const sigset_t *old) { sigprocmask(SIG_SETMASK, old, NULL); }

/* With the signals blocked: give every signal still at its default (which would kill the process
 * and leave the file) output.c's handler, while any temporary exists. Signals that are ignored
 * (nohup) or that the command handles itself (cli_install_stop_handlers) are left alone. */
static void take_default_signals(void) {
  for (int i = 0; i < CLEANUP_SIGNAL_COUNT; i++) {
    struct sigaction old;
    if (own_handler[i] || sigaction(CLEANUP_SIGNALS[i], NULL, &old) != 0) continue;
    if (!(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_DFL) {
      struct sigaction sa;
      memset(&sa, 0, sizeof sa);
      sa.sa_handler = on_fatal_signal;
      sigemptyset(&sa.sa_mask);
      for (int j = 0; j < CLEANUP_SIGNAL_COUNT; j++) sigaddset(&sa.sa_mask, CLEANUP_SIGNALS[j]);
      if (sigaction(CLEANUP_SIGNALS[i], &sa, NULL) == 0) own_handler[i] = 1;
    }
  }
}

/* With the signals blocked, once the last temporary is gone: the defaults back. */
static void release_signals_if_idle(void) {
  for (int i = 0; i < TEMPORARY_SLOTS; i++)
    if (temporary_used[i]) return;
  for (int i = 0; i < CLEANUP_SIGNAL_COUNT; i++) {
    if (!own_handler[i]) continue;
    signal(CLEANUP_SIGNALS[i], SIG_DFL);
    own_handler[i] = 0;
  }
}

/* Create a temporary file from `template` (ending in XXXXXX) and enter it in the table.
 * Returns the descriptor and sets *slot, or -1 with errno set. */
static int create_temporary(const char *template, int *slot) {
  if (strlen(template) >= PATH_MAX) {
    errno = ENAMETOOLONG;
    return -1;
  }
  sigset_t old;
  block_cleanup_signals(&old);
  int i = 0;
  while (i < TEMPORARY_SLOTS && temporary_used[i]) i++;
  if (i == TEMPORARY_SLOTS) {
    restore_signals(&old);
    errno = EMFILE;
    return -1;
  }
  strcpy(temporary_name[i], template);
  const int fd = mkstemp(temporary_name[i]);
  const int saved = errno;
  if (fd >= 0) {
    temporary_used[i] = 1;
    take_default_signals();
    *slot = i;
  }
  restore_signals(&old);
  errno = saved;
  return fd;
}

/* End a temporary's life: rename it to `to` (not NULL) or remove it, and release its entry.
 * Returns rename's result (0 or -1 with errno). */
static int retire_temporary(int slot, const char *to) {
  sigset_t old;
  block_cleanup_signals(&old);
  int rc = 0, saved = 0;
  if (to) {
    rc = rename(temporary_name[slot], to);
    saved = errno;
  }
  if (!to || rc != 0) unlink(temporary_name[slot]);
  temporary_used[slot] = 0;
  release_signals_if_idle();
  restore_signals(&old);
  errno = saved;
  return rc;
}

/* ---- resolving the destination -------------------------------------------------------------- */

typedef enum { DEST_NEW, DEST_REGULAR, DEST_IN_PLACE } dest_kind;

/* The directory part of `path` ("" when it has none), as a new string. */
static char *directory_of(const char *path) {
  const char *slash = strrchr(path, '/');
  const size_t n = slash ? (size_t)(slash - path) + 1 : 0; /* keeps the '/': "/x" -> "/" */
  char *dir = malloc(n + 1);
  if (dir) {
    memcpy(dir, path, n);
    dir[n] = '\0';
  }
  return dir;
}

/* A link in /proc (/proc/self/fd/1, where /dev/stdout leads) is not a name but a handle on an
 * open file: its "target" (pipe:[123], a deleted file) cannot be resolved as a path, and a
 * rename there would not reach the file. Such a link is opened as it is. */
static int is_kernel_link(const char *link) {
#if defined(__linux__)
  char *dir = directory_of(link);
  struct statfs fs;
  const int r = dir && statfs(dir[0] ? dir : ".", &fs) == 0 && fs.f_type == PROC_SUPER_MAGIC;
  free(dir);
  return r;
#else
  (void)link;
  return 0;
#endif
}

/* Follow `path` through its symbolic links to what is to be written: a new name or a regular
 * file (*target: the name the temporary will replace, new string; *st for a regular file), or
 * a file to be written in place (*target: the name to open). Returns 0, or -1 with msg. */
static int resolve(const char *path, dest_kind *kind, char **target, struct stat *st, char *msg,
                   size_t msg_size) {
  char *cur = strdup(path);
  for (int hops = 0; cur; hops++) {
    if (hops > 40) {
      snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(ELOOP));
      free(cur);
      return -1;
    }
    if (lstat(cur, st) != 0) {
      if (errno == ENOENT) { /* a new name (or a dangling link's target): created */
        *kind = DEST_NEW;
        *target = cur;
        return 0;
      }
      snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(errno));
      free(cur);
      return -1;
    }
    if (S_ISREG(st->st_mode)) {
      *kind = DEST_REGULAR;
      *target = cur;
      return 0;
    }
    if (S_ISDIR(st->st_mode)) {
      snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(EISDIR));
      free(cur);
      return -1;
    }
    if (!S_ISLNK(st->st_mode) || is_kernel_link(cur)) {
      *kind = DEST_IN_PLACE; /* FIFO, device, socket, /proc link: never renamed over */
      *target = cur;
      return 0;
    }
    /* a symbolic link: continue at its target, relative to the link's directory */
    char link[PATH_MAX];
    const ssize_t n = readlink(cur, link, sizeof link - 1);
    if (n < 0 || n == (ssize_t)sizeof link - 1) {
      snprintf(msg, msg_size, "%s: cannot write: cannot read the link %s: %s", path, cur,
               strerror(n < 0 ? errno : ENAMETOOLONG));
      free(cur);
      return -1;
    }
    link[n] = '\0';
    char *next;
    if (link[0] == '/') {
      next = strdup(link);
    } else {
      char *dir = directory_of(cur);
      next = dir ? malloc(strlen(dir) + (size_t)n + 1) : NULL;
      if (next) sprintf(next, "%s%s", dir, link);
      free(dir);
    }
    free(cur);
    cur = next;
  }
  snprintf(msg, msg_size, "%s: out of memory", path);
  return -1;
}

/* ---- destinations ------------------------------------------------------------------------- */

int output_dest_open(output_dest *d, const char *path, char *msg, size_t msg_size) {
  memset(d, 0, sizeof *d);
  d->slot = -1;
  if (!path || strcmp(path, "-") == 0) {
    d->f = stdout;
    return 0;
  }
  d->path = path;
  dest_kind kind;
  struct stat st;
  char *target = NULL;
  if (resolve(path, &kind, &target, &st, msg, msg_size) != 0) return -1;
  if (kind == DEST_IN_PLACE) {
    /* O_APPEND: through /dev/stdout this continues what the shell set up (`>` or `>>`) */
    const int fd = open(target, O_WRONLY | O_APPEND | O_NOCTTY | O_CLOEXEC);
    if (fd < 0 || !(d->f = fdopen(fd, "wb"))) {
      snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(errno));
      if (fd >= 0) close(fd);
      free(target);
      return -1;
    }
    free(target);
    return 0;
  }
  /* an existing file that `> FILE` could not write is not replaced behind its owner's back */
  if (kind == DEST_REGULAR && access(target, W_OK) != 0 && errno == EACCES) {
    snprintf(msg, msg_size, "%s: cannot write: %s", path, strerror(EACCES));
    free(target);
    return -1;
  }
  /* a short name, so that a FILE name near NAME_MAX still leaves room for it */
  char *dir = directory_of(target);
  char *template = dir ? malloc(strlen(dir) + sizeof ".eqtXXXXXX") : NULL;
  if (!template) {
    snprintf(msg, msg_size, "%s: out of memory", path);
    free(dir);
    free(target);
    return -1;
  }
  sprintf(template, "%s.eqtXXXXXX", dir);
  const int fd = create_temporary(template, &d->slot);
  if (fd < 0) {
    snprintf(msg, msg_size, "%s: cannot create a temporary file in %s: %s", path,
             dir[0] ? dir : "the current directory", strerror(errno));
    free(template);
    free(dir);
    free(target);
    return -1;
  }
  free(template);
  free(dir);
  int ok;
  if (kind == DEST_REGULAR) {
    /* the replaced file's owner and group where permitted (root; or a group one belongs to),
     * then its mode (after fchown, which may clear set-id bits) */
    if (fchown(fd, st.st_uid, st.st_gid) != 0 && fchown(fd, (uid_t)-1, st.st_gid) != 0) {
      /* not permitted: the file becomes the writer's, as any new file would */
    }
    ok = fchmod(fd, st.st_mode & 07777) == 0;
  } else {
    /* mkstemp creates 0600; give the file the permissions of any new file */
    const mode_t mask = umask(0);
    umask(mask);
    ok = fchmod(fd, 0666 & ~mask) == 0;
  }
  if (!ok || !(d->f = fdopen(fd, "wb"))) {
    snprintf(msg, msg_size, "%s: cannot create: %s", path, strerror(errno));
    close(fd);
    retire_temporary(d->slot, NULL);
    d->slot = -1;
    free(target);
    return -1;
  }
  d->target = target;
  return 0;
}

int output_dest_finish(output_dest *d, char *msg, size_t msg_size) {
  if (d->finished || !d->f) return 0;
  d->finished = 1;
  if (d->f == stdout) {
    if (fflush(stdout) != 0 || ferror(stdout)) {
      snprintf(msg, msg_size, "cannot write to standard output: %s", strerror(errno ? errno : EIO));
      return -1;
    }
    return 0;
  }
  int saved = 0;
  errno = 0;
  if (fflush(d->f) != 0 || ferror(d->f)) saved = errno ? errno : EIO;
  /* on the disk before it replaces the old file, so that a crash leaves one of the two */
  if (!saved && d->slot >= 0 && fsync(fileno(d->f)) != 0 && errno != EINVAL) saved = errno;
  if (fclose(d->f) != 0 && !saved) saved = errno ? errno : EIO;
  d->f = NULL;
  if (saved) {
    snprintf(msg, msg_size, "%s: cannot write: %s", d->path, strerror(saved));
    return -1;
  }
  return 0;
}

int output_dest_commit(output_dest *d, char *msg, size_t msg_size) {
  if (output_dest_finish(d, msg, msg_size) != 0) {
    output_dest_abandon(d);
    return -1;
  }
  int rc = 0;
  if (d->slot >= 0) {
    /* the target was a regular file or a new name when resolved; if it has since become
     * something else (a FIFO, a directory, a link), it is not renamed over */
    struct stat st;
    if (lstat(d->target, &st) == 0 && !S_ISREG(st.st_mode)) {
      snprintf(msg, msg_size, "%s: cannot write: %s is no longer a regular file", d->path,
               d->target);
      retire_temporary(d->slot, NULL);
      rc = -1;
    } else if (retire_temporary(d->slot, d->target) != 0) {
      snprintf(msg, msg_size, "%s: cannot write: %s", d->path, strerror(errno));
      rc = -1;
    }
    d->slot = -1;
  }
  free(d->target);
  d->target = NULL;
  return rc;
}

void output_dest_abandon(output_dest *d) {
  if (d->f && !d->finished) {
    if (d->f == stdout) fflush(stdout);
    else fclose(d->f);
  }
  d->f = NULL;
  d->finished = 1;
  if (d->slot >= 0) retire_temporary(d->slot, NULL);
  d->slot = -1;
  free(d->target);
  d->target = NULL;
}

/* ---- documents ----------------------------------------------------------------------------- */

int output_commit(output *o, const char *path, char *msg, size_t msg_size) {
  if (fclose(o->mem) != 0) {
    o->mem = NULL;
    snprintf(msg, msg_size, "cannot build the output: %s", strerror(errno));
    output_discard(o);
    return -1;
  }
  o->mem = NULL;
  output_dest d;
  int rc = output_dest_open(&d, path, msg, msg_size);
  if (rc == 0) {
    if (o->len && fwrite(o->buf, 1, o->len, d.f) != o->len) {
      /* the error stays in the stream: output_dest_finish reports it */
    }
    rc = output_dest_commit(&d, msg, msg_size);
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
  eqt_format_number(buf, size, x);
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
