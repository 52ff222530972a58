/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** order.c — the particles kept in memory in the order of space.
**
** An event reads the records of a particle and of the disks in the nine
** cells around it.  When those records lie far apart in memory, every
** one is a cache miss as soon as the system outgrows the caches (a
** record is 128 bytes: a body and a plan; at N = 10^6 they fill 128 MB).
** So the particles are stored along a space-filling curve of the cells:
** the Z-order (Morton) curve, which visits the cells block by block,
** 2 x 2, then 4 x 4, ..., so that the disks near a disk lie near it in
** memory at every scale — those of its own row and those of the rows
** above and below alike, which a row-by-row order cannot give.
**
** The order is made when the particles are first placed (sim.c: at N =
** 10^6, 5% faster than a random order), and made again at every rebase
** of a large system (events.c), since the disks wander away from their
** neighbours of the last sort.  Sorting
** changes the particles' numbers, never their motion: the plans, the
** cell lists and the calendar are carried over under the new numbers,
** and everything else a particle owns is in its two records.  The sort
** is a deterministic function of the state (the key is the cell on the
** curve, ties broken by the old number), so a run stays the same run,
** bit for bit, across checkpoints.
*/
#include <stdlib.h>
#include "sim.h"
#include "util/budget.h"

/* The bits of v spread to the even places: b15 ... b1 b0 becomes
   0 b15 ... 0 b1 0 b0. */
static uint32_t spread_bits(uint32_t v) {
  v &= 0xffff;
  v = (v | (v << 8)) & 0x00ff00ff;
  v = (v | (v << 4)) & 0x0f0f0f0f;
  v = (v | (v << 2)) & 0x33333333;
  v = (v | (v << 1)) & 0x55555555;
  return v;
}

uint32_t order_key(int cx, int cy) {
  return spread_bits((uint32_t)cx) | (spread_bits((uint32_t)cy) << 1);
}

static int ascending(const void *a, const void *b) {
  uint64_t p = *(const uint64_t *)a, q = *(const uint64_t *)b;
  return (p > q) - (p < q);
}

/* Every reference to a particle by number, renamed old -> new[old]: the
   cells' lanes and the collision partners (a body keeps its lane, and
   carries it when it moves).  The calendar's lists are rebuilt after the
   sort (ev_schedule_all). */
static void rename_references(dm_sim *s, const int32_t *new_of) {
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    s->cells.chunks[slot_chunk(b->slot)].id[slot_lane(b->slot)] = new_of[i];
    if (s->p[i].partner >= 0) s->p[i].partner = new_of[s->p[i].partner];
  }
}

/* Move the records so that the particle numbered old_of[k] becomes k,
   one cycle of the permutation at a time (no copy of the arrays: at
   N = 10^6 a copy would be another 128 MB).  old_of is used up. */
static void permute_records(dm_sim *s, int32_t *old_of) {
  for (long k = 0; k < s->n; k++) {
    if (old_of[k] < 0 || old_of[k] == k) continue;
    body b = s->b[k];
    plan p = s->p[k];
    double w = s->spin[k];
    long j = k;
    for (;;) {
      long from = old_of[j];
      old_of[j] = -1;                          /* done */
      if (from == k) {
        s->b[j] = b;
        s->p[j] = p;
        s->spin[j] = w;
        break;
      }
      s->b[j] = s->b[from];
      s->p[j] = s->p[from];
      s->spin[j] = s->spin[from];
      j = from;
    }
  }
}

int order_particles(dm_sim *s) {
  long n = s->n;
  if (n < 2) return 0;
  uint64_t *key = util_alloc((size_t)n, sizeof *key);
  int32_t *old_of = util_alloc((size_t)n, sizeof *old_of);
  int32_t *new_of = util_alloc((size_t)n, sizeof *new_of);
  if (!key || !old_of || !new_of) {
    util_free(key);
    util_free(old_of);
    util_free(new_of);
    return -1;
  }
  for (long i = 0; i < n; i++)
    key[i] = (uint64_t)order_key(s->p[i].cx, s->p[i].cy) << 32 | (uint64_t)i;
  qsort(key, (size_t)n, sizeof *key, ascending);
  for (long k = 0; k < n; k++) {
    old_of[k] = (int32_t)(key[k] & 0xffffffffu);
    new_of[old_of[k]] = (int32_t)k;
  }
  util_free(key);
  rename_references(s, new_of);
  permute_records(s, old_of);
  util_free(old_of);
  util_free(new_of);
  return 0;
}
