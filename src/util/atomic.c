/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** atomic.c — a whole file through a temporary one (atomic.h says why).
*/
#define _POSIX_C_SOURCE 200809L  /* mkstemp, fdopen, fsync, fchmod */
#include "atomic.h"
#include "budget.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int say(char *err, size_t errlen, int why, const char *path) {
  if (errlen == 0) return why;
  if (why == ENOMEM) snprintf(err, errlen, "%s: out of memory", path);
  else snprintf(err, errlen, "cannot write %s: %s", path, strerror(why));
  return why;
}

static int not_open(char *err, size_t errlen) {
  if (errlen) snprintf(err, errlen, "the file is already finished (committed or abandoned)");
  return EBADF;
}

/* mkstemp makes the file private (0600); give it the mode any new file
   would have.  The umask can only be read by setting it. */
static void give_new_file_mode(int fd) {
  mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
}

static void forget(util_atomic *a) {
  util_free(a->path);
  util_free(a->tmp);
  a->path = a->tmp = NULL;
  a->f = NULL;
}

int util_atomic_open(util_atomic *a, const char *path, char *err, size_t errlen) {
  size_t n = strlen(path);
  a->f = NULL;
  a->error = 0;
  a->path = util_alloc(n + 1, 1);
  a->tmp = util_alloc(n + sizeof ".tmp.XXXXXX", 1);
  if (!a->path || !a->tmp) {
    forget(a);
    return say(err, errlen, ENOMEM, path);
  }
  memcpy(a->path, path, n + 1);
  snprintf(a->tmp, n + sizeof ".tmp.XXXXXX", "%s.tmp.XXXXXX", path);
  int fd = mkstemp(a->tmp);
  if (fd < 0) {
    int why = errno;
    forget(a);
    return say(err, errlen, why, path);
  }
  give_new_file_mode(fd);
  a->f = fdopen(fd, "wb");
  if (!a->f) {
    int why = errno;
    close(fd);
    unlink(a->tmp);
    forget(a);
    return say(err, errlen, why, path);
  }
  return 0;
}

int util_atomic_is_open(const util_atomic *a) { return a->f != NULL; }

int util_atomic_put(util_atomic *a, const void *data, size_t len, char *err, size_t errlen) {
  if (!a->f) return not_open(err, errlen);
  if (!a->error && len > 0 && fwrite(data, 1, len, a->f) != len) a->error = errno ? errno : EIO;
  return a->error ? say(err, errlen, a->error, a->path) : 0;
}

int util_atomic_flush(util_atomic *a, char *err, size_t errlen) {
  if (!a->f) return not_open(err, errlen);
  if (!a->error && fflush(a->f) != 0) a->error = errno ? errno : EIO;
  return a->error ? say(err, errlen, a->error, a->path) : 0;
}

int util_atomic_commit(util_atomic *a, char *err, size_t errlen) {
  if (!a->f) return not_open(err, errlen);
  int why = a->error;
  if (!why && (fflush(a->f) != 0 || fsync(fileno(a->f)) != 0)) why = errno;
  if (fclose(a->f) != 0 && !why) why = errno;
  if (!why && rename(a->tmp, a->path) != 0) why = errno;
  if (why) {
    unlink(a->tmp);
    say(err, errlen, why, a->path);
  }
  forget(a);
  return why;
}

void util_atomic_abandon(util_atomic *a) {
  if (!a->f) return;
  fclose(a->f);
  unlink(a->tmp);
  forget(a);
}

int util_atomic_write(const char *path, const void *data, size_t len, char *err, size_t errlen) {
  util_atomic a;
  int why = util_atomic_open(&a, path, err, errlen);
  if (why) return why;
  util_atomic_put(&a, data, len, NULL, 0);
  return util_atomic_commit(&a, err, errlen);
}
