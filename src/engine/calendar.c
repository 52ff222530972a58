/*
** calendar.c — the event calendar: which particle has the soonest event.
**
** One entry per particle, keyed by the time of its soonest event, in an
** indexed binary min-heap: pos[id] says where particle id sits, so its
** key can be changed in place in O(log N) without any search.  The keys
** sit in the heap array itself so that sifting reads contiguous memory.
** Ties are broken by particle index, which makes the order of
** simultaneous events — and so the whole run — deterministic.
*/
#include <stdlib.h>
#include "sim.h"

static inline int before(const cal_entry *a, const cal_entry *b) {
  return a->key < b->key || (a->key == b->key && a->id < b->id);
}

int cal_init(calendar *c, long cap) {
  c->heap = NULL;
  c->pos = NULL;
  c->n = c->cap = 0;
  return cal_reserve(c, cap);
}

void cal_free(calendar *c) {
  free(c->heap);
  free(c->pos);
  c->heap = NULL;
  c->pos = NULL;
  c->n = c->cap = 0;
}

int cal_reserve(calendar *c, long cap) {
  if (cap <= c->cap) return 0;
  cal_entry *h = realloc(c->heap, (size_t)cap * sizeof *h);
  if (!h) return -1;
  c->heap = h;
  int32_t *p = realloc(c->pos, (size_t)cap * sizeof *p);
  if (!p) return -1;
  c->pos = p;
  for (long i = c->cap; i < cap; i++) p[i] = -1;
  c->cap = cap;
  return 0;
}

void cal_clear(calendar *c) {
  for (long k = 0; k < c->n; k++) c->pos[c->heap[k].id] = -1;
  c->n = 0;
}

static void sift_up(calendar *c, long k) {
  cal_entry e = c->heap[k];
  while (k > 0) {
    long parent = (k - 1) / 2;
    if (!before(&e, &c->heap[parent])) break;
    c->heap[k] = c->heap[parent];
    c->pos[c->heap[k].id] = (int32_t)k;
    k = parent;
  }
  c->heap[k] = e;
  c->pos[e.id] = (int32_t)k;
}

static void sift_down(calendar *c, long k) {
  cal_entry e = c->heap[k];
  long n = c->n;
  for (;;) {
    long child = 2 * k + 1;
    if (child >= n) break;
    if (child + 1 < n && before(&c->heap[child + 1], &c->heap[child])) child++;
    if (!before(&c->heap[child], &e)) break;
    c->heap[k] = c->heap[child];
    c->pos[c->heap[k].id] = (int32_t)k;
    k = child;
  }
  c->heap[k] = e;
  c->pos[e.id] = (int32_t)k;
}

/* Give particle id the key `key`, inserting it if it is not filed yet. */
void cal_set(calendar *c, int32_t id, double key) {
  long k = c->pos[id];
  if (k < 0) {
    k = c->n++;
    c->heap[k].id = id;
    c->heap[k].key = key;
    sift_up(c, k);
    return;
  }
  double old = c->heap[k].key;
  c->heap[k].key = key;
  if (key < old) sift_up(c, k);
  else sift_down(c, k);
}

void cal_remove(calendar *c, int32_t id) {
  long k = c->pos[id];
  if (k < 0) return;
  c->pos[id] = -1;
  c->n--;
  if (k == c->n) return;
  int32_t moved = c->heap[c->n].id;    /* the last entry fills the hole */
  c->heap[k] = c->heap[c->n];
  c->pos[moved] = (int32_t)k;
  sift_up(c, k);
  sift_down(c, c->pos[moved]);
}
