/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** checkpoint.c — libFuzzer target: the checkpoint reader, dm_load.
**
** The law: whatever the bytes, dm_load either refuses the file with a
** message naming it, or returns a simulation that passes the reader's
** check as it stands (its save loads again), runs 10^3 collisions with
** every total finite, and can be measured, saved and freed without a
** crash, a sanitizer report or a hang.
**
** The first byte of the input chooses how the rest is used:
**   even  the file as it is (the header checks: magic, version, byte
**         order, length, checksum);
**   odd   "forged": the file with its length and checksum made right, so
**         that the fuzzer reaches the payload's reader and its range
**         checks (a checksum is not a defence against a forged or buggy
**         file).  Only when DEMON_FUZZ_FORGED is set in the environment
**         (tests/cli/fuzz.sh sets it): the reader checks every field that
**         could make the engine read out of bounds, loop, overlap disks or
**         overflow a total, and every rule of demon.new; a forged plan it
**         cannot tell from a real one can still lead a run into a state
**         whose save it then refuses (docs/reliability.md, "Not yet
**         kept"), which exercise() lets pass; the inputs that once failed
**         are kept in tests/fuzz/corpus/checkpoint-forged/.  Otherwise odd
**         is even.
** The seeds (tests/cli/fuzz.sh) are real checkpoints in both modes.
*/
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "demon.h"

#define HEADER 64

static char path[64];

static uint64_t fnv1a(const unsigned char *p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

static int write_file(const uint8_t *data, size_t size) {
  FILE *f = fopen(path, "wb");
  if (!f) return -1;
  int ok = fwrite(data, 1, size, f) == size;
  return fclose(f) == 0 && ok ? 0 : -1;
}

static int forged = -1;   /* DEMON_FUZZ_FORGED: checksums made right */

/* Does the file dm_save writes of s load again?  Aborts when it does not
   and `must`; else says. */
static int reloads(const dm_sim *s, int must, const char *when) {
  char again[80], err[DM_ERR_MAX];
  snprintf(again, sizeof again, "%s.again", path);
  if (dm_save(s, again, err, sizeof err) != DM_OK) return 1;   /* a full disk, say */
  dm_sim *t = dm_load(again, err, sizeof err);
  unlink(again);
  if (!t && must) {
    fprintf(stderr, "a checkpoint written by dm_save %s does not load: %s\n", when, err);
    abort();
  }
  dm_free(t);
  return t != NULL;
}

/* Is every running total finite? */
static int totals_finite(const dm_sim *s) {
  const dm_totals *t = dm_totals_get(s);
  const double *sums[] = {&t->time, &t->energy_in, &t->energy_lost, &t->wall_impulse[0][0],
                          &t->virial[0][0], &t->kinetic_integral[0][0], t->wall_energy};
  const int lengths[] = {1, 1, 1, 2 * DM_NSIDES, 4, 4, DM_NSIDES};
  for (int k = 0; k < 7; k++)
    for (int j = 0; j < lengths[k]; j++)
      if (!isfinite(sums[k][j])) return 0;
  double px, py;
  dm_momentum(s, &px, &py);
  return isfinite(dm_kinetic_energy(s)) && isfinite(px) && isfinite(py);
}

/* The oracle of a loaded state ("loads but makes no sense"): it passes
   the reader's check as it stands (its own save loads: the check a fresh
   sim passes), and 10^3 collisions after it (or the events of a short
   collapse window, for a state with no collision left) keep every total
   finite.  Then it is read and saved: none of it may crash.  Where the
   file was forged, a save after the run may still be refused (a forged
   plan the reader cannot see, docs/reliability.md): not a failure here. */
static void exercise(dm_sim *s) {
  reloads(s, 1, "just after loading");
  dm_set_collapse_guard(s, 2000, 0);
  dm_limits lim;
  memset(&lim, 0, sizeof lim);
  lim.collisions = dm_totals_get(s)->collisions + 1000;
  lim.events = dm_totals_get(s)->events + 20000;
  dm_run(s, &lim);
  if (!totals_finite(s)) {
    fprintf(stderr, "a loaded state's totals are not finite after a run\n");
    abort();
  }
  double T, Tx, Ty;
  dm_temperature(s, -1, -1, &T, &Tx, &Ty);
  (void)dm_overlaps(s);
  reloads(s, !forged, "after a run");
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  snprintf(path, sizeof path, "/tmp/demon-fuzz-checkpoint-%ld", (long)getpid());
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  if (forged < 0) forged = getenv("DEMON_FUZZ_FORGED") != NULL;
  int fix = forged && (data[0] & 1);
  data++, size--;
  unsigned char *file = malloc(size ? size : 1);
  if (!file) return 0;
  memcpy(file, data, size);
  if (fix && size >= HEADER) {
    uint64_t len = size - HEADER, sum = fnv1a(file + HEADER, size - HEADER);
    memcpy(file + 32, &len, 8);
    memcpy(file + 40, &sum, 8);
  }
  if (write_file(file, size) == 0) {
    char err[DM_ERR_MAX] = "";
    dm_sim *s = dm_load(path, err, sizeof err);
    if (s) exercise(s);
    else if (strstr(err, path) == NULL) {
      fprintf(stderr, "a refusal that does not name the file: '%s'\n", err);
      abort();
    }
    dm_free(s);
  }
  free(file);
  unlink(path);
  return 0;
}
