/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** calendar.c — the event calendar: which particle has the soonest event.
**
** One entry per particle, keyed by the time of its soonest event.  The
** calendar is a bucket queue in the manner of Paul (J. Comput. Phys. 221,
** 615 (2007)): time is cut into buckets of width w, and
**   - the entries of the current bucket and of the next nb - 1 buckets
**     sit, unsorted, in singly linked lists, one per bucket (bucket k in
**     list k % nb);
**   - entries further ahead (and entries that never happen) sit in an
**     overflow list, doubly linked, sorted out once per turn of the nb
**     buckets.
** The soonest entry is found by a scan of the current bucket's list, and
** remembered until that entry leaves or a sooner one arrives.  With w
** about twice the mean time between events a bucket holds one or two
** entries, so the scan costs less than keeping them in a heap would;
** filing and moving an entry is O(1), removing one O(1) on average (a
** walk along its bucket), and finding the soonest O(1) amortised.
**
** w is chosen again at each cal_rebuild from the spread of the keys.
** Ties are broken by particle index, so the order of simultaneous
** events — and the whole run — is deterministic, and depends on the keys
** alone: a calendar rebuilt from the same keys pops the same sequence.
**
** Its memory is taken from the budget (util/budget.h) before it is
** allocated, like every table of the engine: the buckets through
** util_alloc, the entries of a calendar of its own (aligned, without a
** header) by their size.
*/
#include <stdlib.h>
#include "sim.h"
#include "util/budget.h"

enum { UNFILED = -3 };      /* where[]: a list (0..nb - 1; nb is the overflow) */
enum { TOP_UNKNOWN = -2 };

static inline int before(const calendar *c, int32_t a, int32_t b) {
  return c->node[a].key < c->node[b].key || (c->node[a].key == c->node[b].key && a < b);
}

/* ** Lists ************************************************************** */

static inline int32_t current_list(const calendar *c) {
  return (int32_t)(c->current & (c->nbucket - 1));
}

/* The bucket lists are linked one way, the overflow list both ways.  A
   push onto a bucket thus writes only the entry and the bucket's head:
   not the entry that was first, another particle's record, which in a
   large system is a cache miss at every push (three or four a
   collision).  Taking an entry out of a bucket walks the list from its
   head to it, over the one or two entries a bucket holds; the overflow,
   which can hold a good part of the particles, keeps its back links so
   that an entry leaves it at once. */
DM_INLINE int is_overflow(const calendar *c, int32_t list) { return list == c->nbucket; }

DM_INLINE void list_push(calendar *c, int32_t list, int32_t id) {
  plan *e = &c->node[id];
  int32_t h = c->head[list];
  e->next = h;
  e->prev = -1;
  e->where = list;
  c->head[list] = id;
  if (!is_overflow(c, list)) {
    c->nlisted++;
  } else if (h >= 0) {
    c->node[h].prev = id;
  }
}

DM_INLINE void list_remove(calendar *c, int32_t id) {
  const plan *e = &c->node[id];
  int32_t nx = e->next;
  if (!is_overflow(c, e->where)) {
    int32_t *link = &c->head[e->where];
    while (*link != id) link = &c->node[*link].next;
    *link = nx;
    c->nlisted--;
    return;
  }
  int32_t pv = e->prev;
  if (pv >= 0) c->node[pv].next = nx;
  else c->head[e->where] = nx;
  if (nx >= 0) c->node[nx].prev = pv;
}

/* The bucket of time t, counted from zero.  Times beyond the range of a
   64-bit count, and NEVER, are far future. */
static inline int64_t bucket_of(const calendar *c, double t) {
  double k = t * c->inv_width;
  return k < 4e18 ? (int64_t)k : INT64_MAX;
}

/* File an entry by its key.  A key in the current bucket (or, by
   round-off, before it) joins the current list, and replaces the
   remembered soonest entry if it comes first. */
DM_INLINE void file(calendar *c, int32_t id) {
  c->count++;
  int64_t k = bucket_of(c, c->node[id].key);
  if (k <= c->current) {
    list_push(c, current_list(c), id);
    if (c->top >= 0 && before(c, id, c->top)) c->top = id;
  } else if (k < c->current + c->nbucket) {
    list_push(c, (int32_t)(k & (c->nbucket - 1)), id);
  } else {
    list_push(c, (int32_t)c->nbucket, id);      /* the overflow list */
  }
}

DM_INLINE void unfile(calendar *c, int32_t id) {
  list_remove(c, id);
  if (c->top == id) c->top = TOP_UNKNOWN;
  c->node[id].where = UNFILED;
  c->count--;
}

/* ** Life cycle ********************************************************* */

/* A calendar for ids 0 .. cap - 1 with entries of its own (cap may be 0:
   then cal_share gives it the sim's). */
int cal_init(calendar *c, long cap) {
  *c = (calendar){0};
  c->top = TOP_UNKNOWN;
  if (cap > 0) {
    size_t bytes = (size_t)cap * sizeof *c->node;
    if (!util_budget_take(bytes)) return -1;
    c->node = big_alloc(bytes);
    if (!c->node) {
      util_budget_give(bytes);
      return -1;
    }
    c->owned = 1;
  }
  c->cap = cap;
  for (long i = 0; i < cap; i++) c->node[i].where = UNFILED;
  return 0;
}

/* Use the particles' plans as the entries, ids 0 .. cap - 1 (after they
   were allocated or moved); those from `from` on are not filed. */
static void free_owned(calendar *c) {
  if (!c->owned) return;
  free(c->node);
  util_budget_give((size_t)c->cap * sizeof *c->node);
}

void cal_share(calendar *c, plan *entries, long from, long cap) {
  free_owned(c);
  c->owned = 0;
  c->node = entries;
  c->cap = cap;
  for (long i = from; i < cap; i++) c->node[i].where = UNFILED;
}

void cal_free(calendar *c) {
  free_owned(c);
  util_free(c->head);
  *c = (calendar){0};
}

/* Empty the calendar and size its buckets for n particles whose events
   are spread over `horizon` (the mean time to each particle's next
   event): about two entries per bucket, and a turn of the buckets that
   covers a few horizons. */
int cal_rebuild(calendar *c, long n, double horizon) {
  long nb = 16;
  while (nb < n) nb *= 2;
  if (nb != c->nbucket) {                     /* every head is set below */
    int32_t *h = util_alloc((size_t)nb + 1, sizeof *h);
    if (!h) return -1;
    util_free(c->head);
    c->head = h;
    c->nbucket = nb;
  }
  for (long k = 0; k <= nb; k++) c->head[k] = -1;
  for (long i = 0; i < c->cap; i++) c->node[i].where = UNFILED;
  c->count = 0;
  c->nlisted = 0;
  c->top = TOP_UNKNOWN;
  double width = horizon > 0 && isfinite(horizon) ? 2 * horizon / (double)(n > 0 ? n : 1) : 1;
  c->inv_width = 1 / width;
  c->current = 0;
  return 0;
}

/* Give particle id the key `key`, filing it if it is not filed yet.  An
   entry that stays in its bucket only changes its key. */
void cal_set(calendar *c, int32_t id, double key) {
  plan *e = &c->node[id];
  if (e->where != UNFILED) {
    if (e->where == current_list(c) && bucket_of(c, key) <= c->current) {
      e->key = key;                                /* stays in the current bucket */
      if (c->top == id) c->top = TOP_UNKNOWN;
      else if (c->top >= 0 && before(c, id, c->top)) c->top = id;
      return;
    }
    unfile(c, id);
  }
  e->key = key;
  file(c, id);
}

void cal_remove(calendar *c, int32_t id) {
  if (c->node[id].where != UNFILED) unfile(c, id);
}

/* ** Finding the soonest ************************************************ */

/* Sort the overflow list out: what now falls within a turn goes to its
   bucket.  If nothing at all is in the buckets, jump the current bucket
   to the soonest overflow entry first. */
static void spill_overflow(calendar *c, int jump) {
  int32_t id = c->head[c->nbucket];
  if (jump) {
    double soonest = NEVER;
    for (int32_t j = id; j >= 0; j = c->node[j].next)
      if (c->node[j].key < soonest) soonest = c->node[j].key;
    if (!isfinite(soonest)) return;          /* nothing will ever happen */
    c->current = bucket_of(c, soonest);
  }
  c->head[c->nbucket] = -1;
  while (id >= 0) {
    int32_t nx = c->node[id].next;
    c->count--;                              /* file() counts it again */
    file(c, id);
    id = nx;
  }
}

/* Move on to the first bucket that holds anything: bucket by bucket while
   the lists hold anything (it is then less than a turn away), else jump
   straight to the soonest entry of the overflow.  Entries that never
   happen stay in the overflow.  Returns 0 if only those are left. */
static int advance(calendar *c) {
  while (c->head[current_list(c)] < 0) {
    if (c->nlisted == 0) {
      if (c->count == 0) return 0;
      spill_overflow(c, 1);
      if (c->nlisted == 0) return 0;         /* only NEVER is left */
      continue;
    }
    c->current++;
    if ((c->current & (c->nbucket - 1)) == 0) spill_overflow(c, 0);
  }
  return 1;
}

/* The least (key, id) of the current bucket's list. */
DM_INLINE int32_t scan_current(const calendar *c) {
  int32_t best = c->head[current_list(c)];
  for (int32_t id = c->node[best].next; id >= 0; id = c->node[id].next)
    if (before(c, id, best)) best = id;
  return best;
}

/* The entry with the soonest (key, id); -1 only if the calendar is empty.
   When nothing will ever happen, the never-entry of lowest id (a scan of
   the overflow, which only happens when a run is about to stop). */
int32_t cal_top(calendar *c) {
  if (c->top >= 0) return c->top;
  if (advance(c)) return c->top = scan_current(c);
  int32_t best = -1;
  for (int32_t id = c->head[c->nbucket]; id >= 0; id = c->node[id].next)
    if (best < 0 || id < best) best = id;
  return best;
}
