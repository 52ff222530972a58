/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** budget.h — the one memory budget of the process (demon --max-memory).
**
** Every block whose size a script decides — the engine's particle
** arrays and tables, its cells, scratch and state images, the analysis'
** matrices, the binding's histograms — is taken from the budget before
** it is allocated (tests/cli/one_budget.sh: the engine calls no other
** allocator), and given back when
** it is freed.  Whoever sets the cap (src/lua/limits.c) installs the
** two functions; without them every request is granted.  The Lua state's
** own blocks are counted by the same cap, through Lua's allocator.
**
** util_alloc and util_free carry the size in a header, so that what is
** given back is exactly what was taken: a block from util_alloc must be
** freed by util_free, and by nothing else.  For a block that cannot
** carry a header (aligned to a huge page), util_budget_take and
** util_budget_give are called with the same size by its owner.
*/
#ifndef DEMON_UTIL_BUDGET_H
#define DEMON_UTIL_BUDGET_H

#include <stddef.h>

/* take returns 1 when the bytes fit (and counts them), 0 when not. */
typedef int (*util_take_fn)(void *ud, size_t bytes);
typedef void (*util_give_fn)(void *ud, size_t bytes);
void util_budget_install(util_take_fn take, util_give_fn give, void *ud);

/* 1: granted (always, without a budget); 0: over the budget. */
int util_budget_take(size_t bytes);
void util_budget_give(size_t bytes);

/* n * size zeroed bytes, taken from the budget first; NULL when n * size
   overflows, the budget refuses, or the system has no memory. */
void *util_alloc(size_t n, size_t size);
void util_free(void *p);
/* A block from util_alloc grown or shrunk to n * size bytes (what it
   gains taken from the budget first; the new bytes not zeroed), or a new
   one for NULL; NULL, the block untouched, when refused. */
void *util_realloc(void *p, size_t n, size_t size);

#endif
