/*
** calendar.c — the event calendar: which particle has the soonest event.
**
** One entry per particle, keyed by the time of its soonest event.  The
** calendar is a bucket queue in the manner of Paul (J. Comput. Phys. 221,
** 615 (2007)): time is cut into buckets of width w, and
**   - the entries of the current bucket sit in a small binary heap,
**   - the entries of the next nb - 1 buckets sit, unsorted, in doubly
**     linked lists, one per bucket (bucket k of the future in list k % nb),
**   - entries further ahead (and entries that never happen) sit in an
**     overflow list, sorted out once per turn of the nb buckets.
** Filing, moving and removing an entry is O(1) outside the current bucket
** and O(log m) inside it, m its few entries; finding the soonest entry
** is O(1) amortised.  With w about twice the mean time between events a
** bucket holds one or two entries, and the heap stays tiny.
**
** w is chosen again at each cal_rebuild from the spread of the keys.
** Ties are broken by particle index, so the order of simultaneous
** events — and the whole run — is deterministic.
*/
#include <stdlib.h>
#include "sim.h"

enum { IN_HEAP = -1, UNFILED = -3 };   /* where[]; >= 0: a bucket list */

static inline int before(const calendar *c, int32_t a, int32_t b) {
  return c->node[a].key < c->node[b].key || (c->node[a].key == c->node[b].key && a < b);
}

/* ** The heap of the current bucket ************************************* */

static void heap_up(calendar *c, long k) {
  int32_t e = c->heap[k];
  while (k > 0) {
    long parent = (k - 1) / 2;
    if (!before(c, e, c->heap[parent])) break;
    c->heap[k] = c->heap[parent];
    c->node[c->heap[k]].hpos = (int32_t)k;
    k = parent;
  }
  c->heap[k] = e;
  c->node[e].hpos = (int32_t)k;
}

static void heap_down(calendar *c, long k) {
  int32_t e = c->heap[k];
  long n = c->nheap;
  for (;;) {
    long child = 2 * k + 1;
    if (child >= n) break;
    if (child + 1 < n && before(c, c->heap[child + 1], c->heap[child])) child++;
    if (!before(c, c->heap[child], e)) break;
    c->heap[k] = c->heap[child];
    c->node[c->heap[k]].hpos = (int32_t)k;
    k = child;
  }
  c->heap[k] = e;
  c->node[e].hpos = (int32_t)k;
}

static void heap_push(calendar *c, int32_t id) {
  c->node[id].where = IN_HEAP;
  c->heap[c->nheap] = id;
  heap_up(c, c->nheap++);
}

static void heap_remove(calendar *c, int32_t id) {
  long k = c->node[id].hpos;
  int32_t last = c->heap[--c->nheap];
  if (k == c->nheap) return;
  c->heap[k] = last;
  c->node[last].hpos = (int32_t)k;
  heap_up(c, k);
  heap_down(c, c->node[last].hpos);
}

/* ** Bucket lists ******************************************************* */

static void list_push(calendar *c, int32_t list, int32_t id) {
  int32_t h = c->head[list];
  c->node[id].next = h;
  c->node[id].prev = -1;
  if (h >= 0) c->node[h].prev = id;
  c->head[list] = id;
  c->node[id].where = list;
  if (list < c->nbucket) c->nlisted++;
}

static void list_remove(calendar *c, int32_t id) {
  int32_t nx = c->node[id].next, pv = c->node[id].prev;
  if (pv >= 0) c->node[pv].next = nx;
  else c->head[c->node[id].where] = nx;
  if (nx >= 0) c->node[nx].prev = pv;
  if (c->node[id].where < c->nbucket) c->nlisted--;
}

/* The bucket of time t, counted from zero.  Times beyond the range of a
   64-bit count, and NEVER, are far future. */
static inline int64_t bucket_of(const calendar *c, double t) {
  double k = t * c->inv_width;
  return k < 4e18 ? (int64_t)k : INT64_MAX;
}

static void file(calendar *c, int32_t id) {
  c->count++;
  int64_t k = bucket_of(c, c->node[id].key);
  if (k <= c->current) heap_push(c, id);
  else if (k < c->current + c->nbucket) list_push(c, (int32_t)(k & (c->nbucket - 1)), id);
  else list_push(c, (int32_t)c->nbucket, id);      /* the overflow list */
}

static void unfile(calendar *c, int32_t id) {
  if (c->node[id].where == IN_HEAP) heap_remove(c, id);
  else list_remove(c, id);
  c->node[id].where = UNFILED;
  c->count--;
}

/* ** Life cycle ********************************************************* */

int cal_init(calendar *c, long cap) {
  *c = (calendar){0};
  return cal_reserve(c, cap);
}

void cal_free(calendar *c) {
  free(c->node);
  free(c->heap);
  free(c->head);
  *c = (calendar){0};
}

#define GROW(p, n)                                              \
  do {                                                          \
    void *grown = realloc((p), (size_t)(n) * sizeof *(p));      \
    if (!grown) return -1;                                      \
    (p) = grown;                                                \
  } while (0)

int cal_reserve(calendar *c, long cap) {
  if (cap <= c->cap) return 0;
  GROW(c->node, cap);
  GROW(c->heap, cap);
  for (long i = c->cap; i < cap; i++) c->node[i].where = UNFILED;
  c->cap = cap;
  return 0;
}

/* Empty the calendar and size its buckets for n particles whose events
   are spread over `horizon` (the mean time to each particle's next
   event): about two entries per bucket, and a turn of the buckets that
   covers a few horizons. */
int cal_rebuild(calendar *c, long n, double horizon) {
  long nb = 16;
  while (nb < n) nb *= 2;
  if (nb != c->nbucket) {
    int32_t *h = realloc(c->head, (size_t)(nb + 1) * sizeof *h);
    if (!h) return -1;
    c->head = h;
    c->nbucket = nb;
  }
  for (long k = 0; k <= nb; k++) c->head[k] = -1;
  for (long i = 0; i < c->cap; i++) c->node[i].where = UNFILED;
  c->nheap = 0;
  c->count = 0;
  c->nlisted = 0;
  double width = horizon > 0 && isfinite(horizon) ? 2 * horizon / (double)(n > 0 ? n : 1) : 1;
  c->inv_width = 1 / width;
  c->current = 0;
  return 0;
}

/* Give particle id the key `key`, filing it if it is not filed yet. */
void cal_set(calendar *c, int32_t id, double key) {
  if (c->node[id].where != UNFILED) {
    if (c->node[id].where == IN_HEAP && bucket_of(c, key) <= c->current) {
      double old = c->node[id].key;               /* stays in the heap: re-sift */
      c->node[id].key = key;
      if (key < old) heap_up(c, c->node[id].hpos);
      else heap_down(c, c->node[id].hpos);
      return;
    }
    unfile(c, id);
  }
  c->node[id].key = key;
  file(c, id);
}

void cal_remove(calendar *c, int32_t id) {
  if (c->node[id].where != UNFILED) unfile(c, id);
}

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

static void load_list(calendar *c, int32_t list) {
  int32_t id = c->head[list];
  c->head[list] = -1;
  while (id >= 0) {
    int32_t nx = c->node[id].next;
    if (list < c->nbucket) c->nlisted--;
    heap_push(c, id);
    id = nx;
  }
}

/* Make the heap hold the soonest entries: move on bucket by bucket while
   the buckets hold anything (it is then less than a turn away), else jump
   straight to the soonest entry of the overflow.  Entries that never
   happen stay in the overflow: the heap holds only the current bucket. */
static void advance(calendar *c) {
  while (c->nheap == 0 && c->count > 0) {
    if (c->nlisted == 0) {
      spill_overflow(c, 1);
      if (c->nheap == 0 && c->nlisted == 0) return;   /* only NEVER is left */
      continue;
    }
    c->current++;
    if ((c->current & (c->nbucket - 1)) == 0) spill_overflow(c, 0);
    load_list(c, (int32_t)(c->current & (c->nbucket - 1)));
  }
}

/* The entry with the soonest (key, id); -1 only if the calendar is empty.
   When nothing will ever happen, the never-entry of lowest id (a scan of
   the overflow, which only happens when a run is about to stop). */
int32_t cal_top(calendar *c) {
  if (c->nheap == 0) advance(c);
  if (c->nheap) return c->heap[0];
  int32_t best = -1;
  for (int32_t id = c->head[c->nbucket]; id >= 0; id = c->node[id].next)
    if (best < 0 || id < best) best = id;
  return best;
}
