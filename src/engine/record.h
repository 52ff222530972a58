/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** record.h — the run record of dm_drive (driver.c), the small text file
** PATH.run beside a run's checkpoint PATH (record.c explains it).
*/
#ifndef DEMON_RECORD_H
#define DEMON_RECORD_H

#include <stddef.h>
#include <stdint.h>
#include "demon.h"

/* A mark is a checkpoint: its state's fingerprint (dm_fingerprint) and
   the 1-based indices of the next callback and the next save of its run. */
typedef struct {
  int valid;
  uint64_t fp;
  long long next_call, next_save;
} rec_mark;

typedef struct {
  char unit[16];                    /* dm_run_unit_name: "per_particle", ... */
  double start, amount, every, save_every;  /* collisions (or time) */
  uint64_t origin;                  /* the state the run started from */
  rec_mark previous, current;
} rec_record;

/* 0 read, 1 no such file, -1 unreadable or malformed (err says why). */
int rec_read(const char *path, rec_record *r, char *err, size_t errlen);
/* 0 written (src/util/atomic.c), or -1 with why in err. */
int rec_write(const char *path, const rec_record *r, char *err, size_t errlen);

int rec_file_exists(const char *path);
/* Is path there but no demon checkpoint?  1 (a folder, another kind of
   file, unreadable) or 2 (empty), with what it is in why ("F is a folder,
   not a demon checkpoint"); 0 if it is not there or starts as a
   checkpoint does. */
int rec_not_checkpoint(const char *path, char *why, size_t len);

#endif
