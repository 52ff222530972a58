/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** record.c — the run record that lets dm_drive pick a run up where it
** stopped, and the fingerprint that tells states apart.
**
** The engine's checkpoint holds the state, not the run that was making
** it: where it started, how far it goes, which callbacks and saves are
** still due.  dm_drive keeps that in a small text file beside the
** checkpoint, PATH.run, and identifies states by a fingerprint (a hash of
** the totals and of every particle's position, velocity and species, bit
** for bit).  The record is written before each checkpoint and names both
** the checkpoint it is about to write and the one before, so that a crash
** between the two renames still leaves a pair that matches: the record's
** "previous" one.
**
** Only the public API (demon.h) is used here.
*/
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "record.h"
#include "util/atomic.h"
#include "util/hash.h"

/* ** Fingerprints ********************************************************/

/* Two states with the same fingerprint are the same state, bit for bit,
   as far as anything a caller can see (and so, being made by the same
   deterministic engine from the same history, in the rest too). */
uint64_t dm_fingerprint(const dm_sim *s) {
  uint64_t h = UTIL_FNV1A_DEMON_START;     /* as run records have always had it */
  long n = dm_count(s);
  const dm_totals *t = dm_totals_get(s);
  h = util_fnv1a(h, &n, sizeof n);
  h = util_fnv1a(h, t, sizeof *t);
  for (long i = 0; i < n; i++) {
    double v[4];
    int k;
    dm_particle(s, i, &v[0], &v[1], &v[2], &v[3], &k);
    h = util_fnv1a(h, v, sizeof v);
    h = util_fnv1a(h, &k, sizeof k);
  }
  return h;
}

/* ** Writing *************************************************************/

#define RECORD_MAGIC "demon run record 1"

/* Appends to text (of size cap, holding len bytes); returns the new len. */
static size_t put_mark(char *text, size_t len, size_t cap, const char *name, const rec_mark *m) {
  if (m->valid)
    return len + (size_t)snprintf(text + len, cap - len, "%s %016llx %lld %lld\n", name,
                                  (unsigned long long)m->fp, (long long)m->next_call,
                                  (long long)m->next_save);
  return len + (size_t)snprintf(text + len, cap - len, "%s none\n", name);
}

int rec_write(const char *path, const rec_record *r, char *err, size_t errlen) {
  char text[1024];      /* the longest record is under 400 bytes */
  size_t len = (size_t)snprintf(text, sizeof text,
                                RECORD_MAGIC "\nunit %s\nstart %a\namount %a\nevery %a\n"
                                             "checkpoint_every %a\norigin %016llx\n",
                                r->unit, r->start, r->amount, r->every, r->save_every,
                                (unsigned long long)r->origin);
  len = put_mark(text, len, sizeof text, "previous", &r->previous);
  len = put_mark(text, len, sizeof text, "current", &r->current);
  return util_atomic_write(path, text, len, err, errlen) == 0 ? 0 : -1;
}

/* ** Reading *************************************************************/

/* A whole number >= 1 that fits, in decimal, ending at a space or the end
   (*next: past it); -1 otherwise. */
static int get_count(const char *value, long long *x, const char **next) {
  char *end;
  if (*value < '0' || *value > '9') return -1;
  errno = 0;
  *x = strtoll(value, &end, 10);
  if (errno == ERANGE || *x < 1 || (*end != ' ' && *end != '\0')) return -1;
  *next = *end == ' ' ? end + 1 : end;
  return 0;
}

/* "none", or as put_mark writes it: 16 hex digits, then two counts. */
static int get_mark(const char *value, rec_mark *m) {
  m->valid = 0;
  if (strcmp(value, "none") == 0) return 0;
  if (strspn(value, "0123456789abcdef") != 16 || value[16] != ' ') return -1;
  unsigned long long fp = strtoull(value, NULL, 16);
  long long call, save;
  const char *rest = value + 17;
  if (get_count(rest, &call, &rest) || get_count(rest, &save, &rest) || *rest != '\0') return -1;
  m->fp = fp;
  m->next_call = call;
  m->next_save = save;
  m->valid = 1;
  return 0;
}

static int get_number(const char *value, double *x) {
  char *end;
  *x = strtod(value, &end);
  return end != value && *end == '\0' ? 0 : -1;
}

/* One "key value" line into r; -1 if it is not one of the record's. */
static int get_line(char *line, rec_record *r, unsigned *seen) {
  static const char *const keys[] = {"unit", "start", "amount", "every", "checkpoint_every",
                                     "origin", "previous", "current", NULL};
  char *value = strchr(line, ' ');
  if (!value) return -1;
  *value++ = '\0';
  int k = 0;
  while (keys[k] && strcmp(keys[k], line) != 0) k++;
  if (!keys[k] || (*seen & (1u << k))) return -1;
  *seen |= 1u << k;
  unsigned long long fp;
  char tail;
  switch (k) {
  case 0:                                    /* one of the driver's units */
    for (int u = 0; u < DM_NUNITS; u++)
      if (strcmp(value, dm_run_unit_name((dm_run_unit)u)) == 0 && strlen(value) < sizeof r->unit) {
        strcpy(r->unit, value);
        return 0;
      }
    return -1;
  case 1: return get_number(value, &r->start);
  case 2: return get_number(value, &r->amount);
  case 3: return get_number(value, &r->every);
  case 4: return get_number(value, &r->save_every);
  case 5:
    if (sscanf(value, "%16llx%c", &fp, &tail) != 1) return -1;
    r->origin = fp;
    return 0;
  case 6: return get_mark(value, &r->previous);
  default: return get_mark(value, &r->current);
  }
}

int rec_read(const char *path, rec_record *r, char *err, size_t errlen) {
  FILE *f = fopen(path, "r");
  if (!f) {
    if (errno == ENOENT) return 1;
    snprintf(err, errlen, "cannot open %s: %s", path, strerror(errno));
    return -1;
  }
  char line[256];
  unsigned seen = 0;
  int lineno = 0, bad = 0;
  memset(r, 0, sizeof *r);
  while (!bad && fgets(line, sizeof line, f)) {
    lineno++;
    size_t n = strlen(line);
    if (n == 0 || line[n - 1] != '\n') bad = 1;
    else line[n - 1] = '\0';
    if (!bad) bad = lineno == 1 ? strcmp(line, RECORD_MAGIC) != 0 : get_line(line, r, &seen) != 0;
  }
  int failed = ferror(f);
  fclose(f);
  if (failed) snprintf(err, errlen, "cannot read %s (is it a folder?)", path);
  else if (lineno == 0) snprintf(err, errlen, "%s: the run record is empty", path);
  else if (bad) snprintf(err, errlen, "%s:%d: not a line of a demon run record", path, lineno);
  else if (seen != 0xffu) snprintf(err, errlen, "%s: the run record is incomplete", path);
  return failed || bad || lineno == 0 || seen != 0xffu ? -1 : 0;
}

/* ** The files beside it *************************************************/

int rec_file_exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

/* The first bytes of every checkpoint (state.c, the header). */
#define CHECKPOINT_MAGIC "DEMONSIM"

int rec_not_checkpoint(const char *path, char *why, size_t len) {
  struct stat st;
  if (stat(path, &st) != 0) return 0;
  if (S_ISDIR(st.st_mode)) {
    snprintf(why, len, "%s is a folder, not a demon checkpoint", path);
    return 1;
  }
  FILE *f = fopen(path, "rb");
  if (f == NULL) {
    snprintf(why, len, "cannot read %s: %s", path, strerror(errno));
    return 1;
  }
  char head[8];
  size_t n = fread(head, 1, sizeof head, f);
  fclose(f);
  if (n == 0) {
    snprintf(why, len, "%s is empty, not a demon checkpoint", path);
    return 2;
  }
  if (n < sizeof head || memcmp(head, CHECKPOINT_MAGIC, sizeof head) != 0)
    snprintf(why, len, "%s is not a demon checkpoint (it does not start with %s)", path,
             CHECKPOINT_MAGIC);
  else return 0;
  return 1;
}
