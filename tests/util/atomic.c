/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** atomic.c — src/util/atomic.c: a whole file, or the old one, never part.
**
** The laws, each in the case that makes it fail if it can:
**   * a write gives exactly the bytes, and leaves no temporary file;
**   * the mode is the umask's (0666 less it), for a new file and for one
**     written over (whatever mode that had), under two umasks;
**   * a write that fails — past the file size limit (EFBIG, with SIGXFSZ
**     ignored as the demon command does), into a missing folder, over a
**     folder — leaves the old file byte for byte, no temporary file, and
**     says "cannot write PATH: reason" and returns that errno;
**   * piece by piece: an abandoned file changes nothing; after a failed
**     put, puts and commit give the same failure; a finished file refuses.
** Usage: test_atomic (in a scratch folder: it writes under ./atomic.d).
*/
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <math.h>
#include "check.h"
#include "util/atomic.h"

#define DIR_ "atomic.d"

/* The whole file, or NULL (*len its length). */
static char *slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  char *buf = malloc(1 << 20);
  *len = fread(buf, 1, 1 << 20, f);
  fclose(f);
  return buf;
}

static int holds(const char *path, const char *text) {
  size_t len;
  char *got = slurp(path, &len);
  int same = got && len == strlen(text) && memcmp(got, text, len) == 0;
  free(got);
  return same;
}

/* Files in DIR_ whose name starts with "NAME.tmp.". */
static int temporaries(const char *name) {
  char prefix[256];
  snprintf(prefix, sizeof prefix, "%s.tmp.", name);
  DIR *d = opendir(DIR_);
  int n = 0;
  for (struct dirent *e; d && (e = readdir(d));) n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
  if (d) closedir(d);
  return n;
}

static mode_t mode_of(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 ? st.st_mode & 07777 : (mode_t)-1;
}

static void whole_writes(void) {
  char err[256];
  for (int k = 0; k < 2; k++) {
    mode_t mask = k ? 077 : 022;
    umask(mask);
    unlink(DIR_ "/new");
    CHECK(util_atomic_write(DIR_ "/new", "abc\n", 4, err, sizeof err) == 0, "write: %s", err);
    CHECK(holds(DIR_ "/new", "abc\n"), "the new file holds the text");
    CHECK(mode_of(DIR_ "/new") == (0666 & ~mask), "new file, umask %03o: mode %03o, expected %03o",
          (unsigned)mask, (unsigned)mode_of(DIR_ "/new"), (unsigned)(0666 & ~mask));
    chmod(DIR_ "/new", 0640);
    CHECK(util_atomic_write(DIR_ "/new", "de", 2, err, sizeof err) == 0, "overwrite: %s", err);
    CHECK(holds(DIR_ "/new", "de"), "overwritten whole");
    CHECK(mode_of(DIR_ "/new") == (0666 & ~mask), "written over, umask %03o: mode %03o",
          (unsigned)mask, (unsigned)mode_of(DIR_ "/new"));
    CHECK(temporaries("new") == 0, "no temporary file left");
  }
  umask(022);
  CHECK(util_atomic_write(DIR_ "/empty", "", 0, err, sizeof err) == 0 && holds(DIR_ "/empty", ""),
        "an empty file");
}

/* A write that fails leaves OLD at path and no temporary file. */
static void check_failure(const char *what, const char *path, const char *name, int rc,
                          const char *err, int why, const char *old) {
  char want[256];
  snprintf(want, sizeof want, "cannot write %s: %s", path, strerror(why));
  CHECK(rc == why, "%s: returned %d (%s), expected %d", what, rc, strerror(rc), why);
  CHECK(strcmp(err, want) == 0, "%s: message '%s', expected '%s'", what, err, want);
  if (old) CHECK(holds(path, old), "%s: the old file changed", what);
  CHECK(temporaries(name) == 0, "%s: a temporary file left", what);
}

static void failures(void) {
  char err[256];
  util_atomic_write(DIR_ "/old", "old text\n", 9, err, sizeof err);
  /* Past the file size limit: the write fails with EFBIG, not a signal. */
  signal(SIGXFSZ, SIG_IGN);
  struct rlimit saved, small;
  getrlimit(RLIMIT_FSIZE, &saved);
  small = saved;
  small.rlim_cur = 4096;
  setrlimit(RLIMIT_FSIZE, &small);
  static char big[1 << 16];
  memset(big, 'x', sizeof big);
  int rc = util_atomic_write(DIR_ "/old", big, sizeof big, err, sizeof err);
  check_failure("the file size limit", DIR_ "/old", "old", rc, err, EFBIG, "old text\n");
  util_atomic a;
  CHECK(util_atomic_open(&a, DIR_ "/old", err, sizeof err) == 0, "open: %s", err);
  int first = util_atomic_put(&a, big, sizeof big, err, sizeof err);
  first = first ? first : util_atomic_flush(&a, err, sizeof err);
  CHECK(first == EFBIG, "put past the limit: %d, expected EFBIG", first);
  CHECK(util_atomic_put(&a, "y", 1, err, sizeof err) == EFBIG, "a put after the failure fails alike");
  rc = util_atomic_commit(&a, err, sizeof err);
  check_failure("piece by piece past the limit", DIR_ "/old", "old", rc, err, EFBIG, "old text\n");
  setrlimit(RLIMIT_FSIZE, &saved);

  rc = util_atomic_write(DIR_ "/missing/x", "x", 1, err, sizeof err);
  check_failure("a missing folder", DIR_ "/missing/x", "x", rc, err, ENOENT, NULL);
  mkdir(DIR_ "/folder", 0777);
  mkdir(DIR_ "/folder/inside", 0777);
  rc = util_atomic_write(DIR_ "/folder", "x", 1, err, sizeof err);
  CHECK(rc == EISDIR || rc == ENOTEMPTY || rc == EEXIST, "over a folder: %d (%s)", rc, strerror(rc));
  CHECK(strncmp(err, "cannot write " DIR_ "/folder: ", strlen("cannot write " DIR_ "/folder: ")) == 0,
        "over a folder: message '%s'", err);
  CHECK(temporaries("folder") == 0, "over a folder: a temporary file left");
  CHECK(util_atomic_write(DIR_ "/missing/x", "x", 1, NULL, 0) == ENOENT, "no room for a message");
}

static void pieces(void) {
  char err[256];
  util_atomic a;
  CHECK(util_atomic_open(&a, DIR_ "/old", err, sizeof err) == 0, "open: %s", err);
  CHECK(util_atomic_put(&a, "new", 3, err, sizeof err) == 0, "put: %s", err);
  CHECK(temporaries("old") == 1, "one temporary file while writing");
  util_atomic_abandon(&a);
  CHECK(holds(DIR_ "/old", "old text\n") && temporaries("old") == 0, "abandoned: nothing changed");
  CHECK(util_atomic_commit(&a, err, sizeof err) == EBADF, "an abandoned file cannot be committed");
  CHECK(util_atomic_open(&a, DIR_ "/old", err, sizeof err) == 0, "open: %s", err);
  util_atomic_put(&a, "one ", 4, err, sizeof err);
  util_atomic_put(&a, "two\n", 4, err, sizeof err);
  CHECK(holds(DIR_ "/old", "old text\n"), "the old file until the commit");
  CHECK(util_atomic_commit(&a, err, sizeof err) == 0, "commit: %s", err);
  CHECK(holds(DIR_ "/old", "one two\n") && temporaries("old") == 0, "committed: the pieces in order");
  CHECK(util_atomic_put(&a, "x", 1, err, sizeof err) == EBADF, "a committed file refuses more");
}

int main(void) {
  if (system("rm -rf " DIR_) != 0 || mkdir(DIR_, 0777) != 0) {
    perror(DIR_);
    return 1;
  }
  whole_writes();
  failures();
  pieces();
  return check_done();
}
