/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** hash.c — src/util/hash.h against FNV-1a's published test vectors, and
** demon's checkpoints against their own checksums.
**
**   * the 64-bit FNV-1a of "", "a" and "foobar" from the offset basis are
**     cbf29ce484222325, af63dc4c8601ec8c, 85944171f73967e8 (Fowler, Noll
**     and Vo's test suite); the basis is the hash of nothing;
**   * hashing in pieces is hashing the bytes end to end;
**   * the checkpoints in tests/data (formats 1 and 2, written by earlier
**     demons) carry in their header the hash of their payload from
**     UTIL_FNV1A_DEMON_START: the start every checkpoint was written with.
** Usage: test_hash DATA_DIR
*/
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "check.h"
#include "util/hash.h"

static uint64_t of(const char *s) { return util_fnv1a(UTIL_FNV1A_BASIS, s, strlen(s)); }

static void vectors(void) {
  CHECK(of("") == 0xcbf29ce484222325ull, "fnv1a(\"\") = %016llx", (unsigned long long)of(""));
  CHECK(of("a") == 0xaf63dc4c8601ec8cull, "fnv1a(\"a\") = %016llx", (unsigned long long)of("a"));
  CHECK(of("foobar") == 0x85944171f73967e8ull, "fnv1a(\"foobar\") = %016llx",
        (unsigned long long)of("foobar"));
  uint64_t h = util_fnv1a(UTIL_FNV1A_BASIS, "foo", 3);
  CHECK(util_fnv1a(h, "bar", 3) == of("foobar"), "in pieces: the same as whole");
}

/* The 64-byte header's checksum (bytes 40..47) against the payload's. */
static void checkpoint(const char *dir, const char *name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "rb");
  CHECK(f != NULL, "cannot open %s", path);
  if (!f) return;
  unsigned char *d = malloc(1 << 24);
  size_t n = fread(d, 1, 1 << 24, f);
  fclose(f);
  uint64_t sum, len;
  memcpy(&len, d + 32, 8);
  memcpy(&sum, d + 40, 8);
  CHECK(n > 64 && len == n - 64, "%s: the payload is %llu bytes, the file %zu", name,
        (unsigned long long)len, n);
  uint64_t h = util_fnv1a(UTIL_FNV1A_DEMON_START, d + 64, n - 64);
  CHECK(h == sum, "%s: checksum %016llx, the header says %016llx", name, (unsigned long long)h,
        (unsigned long long)sum);
  free(d);
}

int main(int argc, char **argv) {
  vectors();
  const char *dir = argc > 1 ? argv[1] : "tests/data";
  checkpoint(dir, "checkpoint-format1.demon");
  checkpoint(dir, "checkpoint-format2.demon");
  return check_done();
}
