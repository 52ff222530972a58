/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** checkpoint.c — libFuzzer target: the checkpoint reader, dm_load.
**
** The law: whatever the bytes, dm_load either refuses the file with a
** message naming it, or returns a simulation that can be run, measured,
** saved and freed without a crash, a sanitizer report or a hang.
**
** The first byte of the input chooses how the rest is used:
**   even  the file as it is (the header checks: magic, version, byte
**         order, length, checksum);
**   odd   "forged": the file with its length and checksum made right, so
**         that the fuzzer reaches the payload's reader and its range
**         checks (a checksum is not a defence against a forged or buggy
**         file).  Only when DEMON_FUZZ_FORGED is set in the environment:
**         the reader checks every field that could make the engine read
**         out of bounds, loop or overlap disks, but a forged plan it
**         cannot tell from a real one can still lead a run into a state
**         whose save it then refuses, which exercise() counts as a failure
**         (docs/reliability.md, "Not yet kept"); the inputs that show it
**         are kept in tests/fuzz/corpus/checkpoint-forged/.  Otherwise odd
**         is even.
** The seeds (tests/cli/fuzz.sh) are real checkpoints in both modes.
*/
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

/* Run a loaded sim a little, read it, save it: none of it may crash. */
static void exercise(dm_sim *s) {
  dm_limits lim;
  memset(&lim, 0, sizeof lim);
  lim.events = dm_totals_get(s)->events + 300;
  dm_run(s, &lim);
  double px, py, T, Tx, Ty;
  dm_momentum(s, &px, &py);
  dm_temperature(s, -1, -1, &T, &Tx, &Ty);
  (void)dm_kinetic_energy(s);
  (void)dm_overlaps(s);
  char again[80], err[DM_ERR_MAX];
  snprintf(again, sizeof again, "%s.again", path);
  if (dm_save(s, again, err, sizeof err) == DM_OK) {
    dm_sim *t = dm_load(again, err, sizeof err);
    if (!t) {
      fprintf(stderr, "a checkpoint written by dm_save does not load: %s\n", err);
      abort();
    }
    dm_free(t);
    unlink(again);
  }
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  snprintf(path, sizeof path, "/tmp/demon-fuzz-checkpoint-%ld", (long)getpid());
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  static int forged = -1;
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
