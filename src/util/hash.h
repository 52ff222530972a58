/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** hash.h — FNV-1a, 64 bits: the checksum of checkpoints and the
** fingerprints of states.
**
** Fowler, Noll and Vo's hash: for each byte, h = (h XOR byte) * prime,
** starting from the offset basis.  Not a cryptographic hash: it tells
** accidents (a cut or corrupted file, a changed state) from none, quickly.
** Feeding data in pieces gives the hash of the pieces end to end.
*/
#ifndef DEMON_UTIL_HASH_H
#define DEMON_UTIL_HASH_H

#include <stddef.h>
#include <stdint.h>

#define UTIL_FNV1A_BASIS 14695981039346656037ull   /* the hash of nothing */
#define UTIL_FNV1A_PRIME 1099511628211ull
/* The start of demon's own checksums and fingerprints since the first
   checkpoint format: the offset basis with its last digit lost.  A hash is
   as good from any start; this one stays so that the checkpoints and run
   records already written still check. */
#define UTIL_FNV1A_DEMON_START 1469598103934665603ull

/* h continued over n bytes of data: util_fnv1a(UTIL_FNV1A_BASIS, p, n) is
   the hash of those bytes. */
static inline uint64_t util_fnv1a(uint64_t h, const void *data, size_t n) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * UTIL_FNV1A_PRIME;
  return h;
}

#endif
