/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** limits.c — the memory cap of `demon --safe --max-memory`.
**
** The cap counts every allocation a script can cause against one budget:
**   - every block the Lua state allocates, through an allocator that
**     refuses to grow past the budget (Lua then collects and retries,
**     and when that is not enough raises "not enough memory",
**     LUA_ERRMEM, which the demon command reports as the limit);
**   - every block of the engine, the analysis and the binding outside
**     Lua (a sim's particle arrays and tables, its species matrices,
**     the flux and joint flux tables, a field's grid, a histogram's
**     bins, a chain's matrices), through the process's one budget
**     (util/budget.h), which this file installs: each is taken from the
**     budget before it is allocated, and an allocation that does not fit
**     fails as out of memory, which the binding reports with the reason
**     (dl_memory_why) and exit status 3 — the engine's cells, calendar,
**     generator, scratch and state images included (the engine calls no
**     other allocator: tests/cli/one_budget.sh).
** Before the engine places particles, demon.new and sim:add refuse a
** count that cannot fit at the per-particle estimate of
** docs/performance.md, with a message that says how many particles.
** CPU time is limited in interrupt.c.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <lauxlib.h>
#include "internal.h"
#include "util/budget.h"

/* What demon.new and sim:add assume before the engine says:
   docs/performance.md measures 230-245 bytes a particle (two 64-byte
   records and the cells' chunks, which the cost model keeps under 112
   bytes).  The exact count is charged as the engine allocates. */
#define ESTIMATED_BYTES_PER_PARTICLE 240

typedef struct {
  size_t limit;              /* bytes */
  size_t used;               /* Lua's blocks, the budget's, the grids' charges */
  int engine_refused;        /* an allocation outside Lua was refused */
  int fresh;                 /* ... and not yet reported (dl_memory_why) */
  char why[200];             /* the message of the refusal */
} memory_cap;

static memory_cap cap;       /* one Lua state per demon command */

/* Does `bytes` more fit? */
static int fits(const memory_cap *c, size_t bytes) {
  return bytes <= (c->used < c->limit ? c->limit - c->used : 0);
}

static void *capped_alloc(void *ud, void *ptr, size_t osize, size_t nsize) {
  memory_cap *c = ud;
  if (ptr == NULL) osize = 0;                    /* then osize is the kind of object */
  if (nsize == 0) {
    free(ptr);
    c->used -= osize;
    return NULL;
  }
  if (nsize > osize && !fits(c, nsize - osize)) return NULL;
  void *p = realloc(ptr, nsize);
  if (p != NULL) c->used = c->used - osize + nsize;
  return p;
}

/* The budget of util/budget.h: everything outside the Lua state. */
static int budget_take(void *ud, size_t bytes) {
  memory_cap *c = ud;
  if (fits(c, bytes)) {
    c->used += bytes;
    return 1;
  }
  char a[32], b[32], left[32];
  snprintf(c->why, sizeof c->why,
           "out of memory: about %s more is needed, more than the memory limit leaves (%s of "
           "--max-memory %s)",
           demon_memory_size(a, (double)bytes),
           demon_memory_size(left, (double)(c->used < c->limit ? c->limit - c->used : 0)),
           demon_memory_size(b, (double)c->limit));
  c->engine_refused = 1;
  c->fresh = 1;
  return 0;
}

static void budget_give(void *ud, size_t bytes) {
  memory_cap *c = ud;
  c->used -= bytes;
}

static memory_cap *cap_of(lua_State *L) {
  void *ud;
  return lua_getallocf(L, &ud) == capped_alloc ? ud : NULL;
}

void demon_memory_limit(lua_State *L, size_t bytes) {
  cap.limit = bytes;
  /* Lua's own count of what it holds now, so that frees balance */
  cap.used = (size_t)lua_gc(L, LUA_GCCOUNT) * 1024 + (size_t)lua_gc(L, LUA_GCCOUNTB);
  cap.engine_refused = 0;
  cap.fresh = 0;
  cap.why[0] = '\0';
  lua_setallocf(L, capped_alloc, &cap);
  util_budget_install(budget_take, budget_give, &cap);
}

const char *dl_memory_why(lua_State *L) {
  memory_cap *c = cap_of(L);
  if (c == NULL || !c->fresh) return NULL;
  c->fresh = 0;
  return c->why;
}

void dl_memory_take(lua_State *L, const dl_place *p, size_t bytes) {
  if (!util_budget_take(bytes)) {
    const char *why = dl_memory_why(L);
    dl_error(L, p, "%s", why ? why : "out of memory");
  }
}

size_t demon_memory_limit_of(lua_State *L) {
  memory_cap *c = cap_of(L);
  return c ? c->limit : 0;
}

const char *demon_memory_refusal(lua_State *L, const char *msg) {
  memory_cap *c = cap_of(L);
  if (c == NULL || !c->engine_refused || msg == NULL) return NULL;
  return strstr(msg, c->why) ? c->why : NULL;
}

/* "64 MiB", "1.5 GiB": a size for a message. */
const char *demon_memory_size(char buf[32], double bytes) {
  static const char *const units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
  int u = 0;
  while (bytes >= 1024 && u < 5) bytes /= 1024, u++;
  snprintf(buf, 32, u == 0 ? "%.0f %s" : "%.4g %s", bytes, units[u]);
  return buf;
}

/* Refuse, in p's words: the message is also what demon_memory_refusal
   looks for. */
static int refuse(lua_State *L, memory_cap *c, const dl_place *p, long particles, double need) {
  char a[32], b[32], left[32];
  double room = c->used < c->limit ? (double)(c->limit - c->used) : 0;
  snprintf(c->why, sizeof c->why,
           "%ld particles need about %s, more than the memory limit leaves (%s of "
           "--max-memory %s)",
           particles, demon_memory_size(a, need), demon_memory_size(left, room),
           demon_memory_size(b, (double)c->limit));
  c->engine_refused = 1;
  return dl_error(L, p, "%s", c->why);
}

void dl_memory_check(lua_State *L, const dl_place *p, long particles) {
  memory_cap *c = cap_of(L);
  if (c == NULL || particles <= 0) return;
  double need = (double)particles * ESTIMATED_BYTES_PER_PARTICLE;
  double room = c->used < c->limit ? (double)(c->limit - c->used) : 0;
  if (need > room) refuse(L, c, p, particles, need);
}

