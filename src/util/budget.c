/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** budget.c — the one memory budget of the process (budget.h).
*/
#include "budget.h"
#include <stdint.h>
#include <stdlib.h>

static util_take_fn take_fn;
static util_give_fn give_fn;
static void *budget_ud;

void util_budget_install(util_take_fn take, util_give_fn give, void *ud) {
  take_fn = take;
  give_fn = give;
  budget_ud = ud;
}

int util_budget_take(size_t bytes) { return take_fn == NULL || take_fn(budget_ud, bytes); }

void util_budget_give(size_t bytes) {
  if (give_fn) give_fn(budget_ud, bytes);
}

/* The header before each block: its size, and the alignment malloc gives. */
typedef union {
  size_t bytes;
  max_align_t align;
} header;

void *util_alloc(size_t n, size_t size) {
  if (size && n > (SIZE_MAX - sizeof(header)) / size) return NULL;
  size_t bytes = n * size + sizeof(header);
  if (!util_budget_take(bytes)) return NULL;
  header *h = calloc(1, bytes);
  if (h == NULL) {
    util_budget_give(bytes);
    return NULL;
  }
  h->bytes = bytes;
  return h + 1;
}

void util_free(void *p) {
  if (p == NULL) return;
  header *h = (header *)p - 1;
  util_budget_give(h->bytes);
  free(h);
}

void *util_realloc(void *p, size_t n, size_t size) {
  if (p == NULL) return util_alloc(n, size);
  if (size && n > (SIZE_MAX - sizeof(header)) / size) return NULL;
  header *h = (header *)p - 1;
  size_t old = h->bytes, bytes = n * size + sizeof(header);
  if (bytes > old && !util_budget_take(bytes - old)) return NULL;
  header *grown = realloc(h, bytes);
  if (grown == NULL) {
    if (bytes > old) util_budget_give(bytes - old);
    return NULL;
  }
  if (bytes < old) util_budget_give(old - bytes);
  grown->bytes = bytes;
  return grown + 1;
}
