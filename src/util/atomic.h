/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** atomic.h — writing a whole file so that it is never half there.
**
** The bytes go to a new temporary file beside the target (PATH.tmp.XXXXXX,
** a name no other process uses: mkstemp), are flushed to the disk (fsync)
** and the temporary file is renamed over PATH.  Whoever reads PATH, at any
** moment and after any crash, finds either all of its old contents or all
** of the new; a write that fails removes its temporary file and leaves PATH
** as it was.  (A process killed between mkstemp and rename leaves its
** temporary file behind: nothing else can remove it.)
**
** One mode for every file: the one a new file gets from the umask (0666
** less the umask), as if the shell or fopen had made it — checkpoints and
** run records included.  Nothing a run writes is a secret, and a sweep's
** folder is often read by a group; a user who wants private files sets the
** umask.  A file written over keeps no mode of its own: it is a new file.
**
** Errors are "cannot write PATH: reason" (the system's strerror) or
** "PATH: out of memory", in err (errlen bytes, may be 0); the functions
** return 0 on success, or the errno of the failure (ENOMEM when out of
** memory) so that a caller can tell the two apart.  Pure C: no printing,
** no exit; it may be used by the engine.
*/
#ifndef DEMON_UTIL_ATOMIC_H
#define DEMON_UTIL_ATOMIC_H

#include <stddef.h>
#include <stdio.h>

/* A file being written: open, put any number of times, then commit (or
   abandon).  After the first failed put the others do nothing and return
   the same failure, and so does commit. */
typedef struct {
  char *path;          /* the target, a copy */
  char *tmp;           /* the temporary file beside it */
  FILE *f;             /* NULL once committed or abandoned */
  int error;           /* errno of the first failed put, 0 if none */
} util_atomic;

int util_atomic_open(util_atomic *a, const char *path, char *err, size_t errlen);
int util_atomic_put(util_atomic *a, const void *data, size_t len, char *err, size_t errlen);
/* What is written so far on its way to the file (fflush): 0 or errno. */
int util_atomic_flush(util_atomic *a, char *err, size_t errlen);
/* Flush, fsync, close and rename over the target; on any failure the
   temporary file is removed.  Either way a is finished. */
int util_atomic_commit(util_atomic *a, char *err, size_t errlen);
/* Give up: close and remove the temporary file (nothing if finished). */
void util_atomic_abandon(util_atomic *a);
int util_atomic_is_open(const util_atomic *a);

/* The whole file at once: open, put, commit. */
int util_atomic_write(const char *path, const void *data, size_t len, char *err, size_t errlen);

#endif
