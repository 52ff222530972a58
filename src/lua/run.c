/*
** run.c — sim:run: advance the simulation by an amount, in chunks.
**
** The amount is relative ("this many more"), in one of three units:
** collisions per particle, collisions, or time.  Collisions per particle
** become collisions at the start (2 collisions make 1 per particle for
** each of 2 particles: collisions = ceil(per_particle * N / 2)).  Every
** chunk is one dm_run to an absolute target, so that a call(sim) between
** chunks that runs or changes the sim itself does not shift the end.
** The result is the difference of the engine's totals over the run.
*/
#include <math.h>
#include <string.h>
#include "internal.h"

enum { BY_PER_PARTICLE, BY_COLLISIONS, BY_TIME, NUNITS };
static const char *const unit_names[NUNITS] = {"per_particle", "collisions", "time"};
static const char *const run_keys[] = {"per_particle", "collisions", "time", "every", "call", NULL};

#define MAX_EXACT 9007199254740992.0     /* 2^53: counts stay exact as doubles */

/* A run, in collisions or in time from `start`: `chunks` chunks, the k-th
   ending at start + step(k), the last one at start + amount. */
typedef struct {
  int unit, by_time;
  double start, amount;     /* in collisions, or time */
  double every;             /* chunk length, same unit; 0: one chunk */
  long chunks;
} plan;

/* ceil, forgiving the round-off of a product like 0.3 * 10 / 2. */
static double ceil_tol(double v) {
  double r = round(v);
  return fabs(v - r) <= 1e-12 * fmax(1, fabs(v)) ? r : ceil(v);
}

/* Which unit was given (exactly one). */
static int read_unit(lua_State *L, const dl_place *p) {
  int unit = -1;
  for (int u = 0; u < NUNITS; u++) {
    int present = dl_field(L, 2, unit_names[u]) != LUA_TNIL;
    lua_pop(L, 1);
    if (!present) continue;
    if (unit >= 0)
      dl_error(L, p, "give only one of per_particle, collisions or time, not %s and %s",
               unit_names[unit], unit_names[u]);
    unit = u;
  }
  if (unit < 0) dl_error(L, p, "give one of per_particle, collisions or time (how much to run)");
  return unit;
}

static double read_amount(lua_State *L, const char *key, int unit, const dl_place *p,
                          int positive) {
  dl_place q = dl_key(p, key);
  dl_field(L, 2, key);
  double x;
  if (unit == BY_COLLISIONS)
    x = (double)dl_integer(L, -1, &q, positive, (lua_Integer)MAX_EXACT);
  else
    x = dl_number(L, -1, &q, positive ? DL_POSITIVE : DL_NONNEG);
  lua_pop(L, 1);
  return x;
}

/* every and call come together. */
static int read_call(lua_State *L, const dl_place *p) {
  int every = dl_field(L, 2, "every") != LUA_TNIL;
  int call = dl_field(L, 2, "call") != LUA_TNIL;
  if (call && !lua_isfunction(L, -1)) {
    dl_place q = dl_key(p, "call");
    dl_expected(L, &q, -1, "a function (called as call(sim) after each chunk)");
  }
  lua_pop(L, 2);
  if (every && !call) dl_error(L, p, "every needs call (the function to call after each chunk)");
  if (call && !every) dl_error(L, p, "call needs every (how often to call it)");
  return call;
}

static long count_chunks(lua_State *L, const dl_place *p, double amount, double every) {
  if (every == 0) return amount > 0;
  double n = ceil_tol(amount / every);
  if (n > 1e12) dl_error(L, p, "every is too small: %f chunks", n);
  return (long)n;
}

static plan read_plan(lua_State *L, const dl_place *p, const dm_sim *s) {
  plan pl;
  pl.unit = read_unit(L, p);
  pl.by_time = pl.unit == BY_TIME;
  double amount = read_amount(L, unit_names[pl.unit], pl.unit, p, 0);
  int call = read_call(L, p);
  double every = call ? read_amount(L, "every", pl.unit, p, 1) : 0;
  pl.chunks = count_chunks(L, p, amount, every);
  const dm_totals *t = dm_totals_get(s);
  pl.start = pl.by_time ? t->time : (double)t->collisions;
  if (pl.unit == BY_PER_PARTICLE) {
    double half = (double)dm_count(s) / 2;
    amount = ceil_tol(amount * half);
    every *= half;
  }
  if (!pl.by_time && amount + pl.start > MAX_EXACT)
    dl_error(L, p, "%s: too many collisions", unit_names[pl.unit]);
  if (pl.by_time && !isfinite(pl.start + amount))
    dl_error(L, p, "time: the end of the run is not a finite time");
  if (!pl.by_time && amount > 0 && dm_count(s) < 2)
    dl_error(L, p, "%s: collisions need at least 2 particles, and there %s %I; run by time",
             unit_names[pl.unit], dm_count(s) == 1 ? "is" : "are", (lua_Integer)dm_count(s));
  pl.amount = amount;
  pl.every = every;
  return pl;
}

/* The absolute end of chunk k (1-based). */
static double chunk_end(const plan *pl, long k) {
  if (k >= pl->chunks) return pl->start + pl->amount;
  double step = pl->by_time ? k * pl->every : ceil_tol(k * pl->every);
  return pl->start + fmin(step, pl->amount);
}

/* One dm_run to an absolute target; nothing to do if already there. */
static void run_to(lua_State *L, dm_sim *s, const plan *pl, double target) {
  dm_limits lim;
  memset(&lim, 0, sizeof lim);
  lim.interrupt = &demon_interrupted;
  if (pl->by_time) {
    if (!(target > dm_time(s))) return;
    lim.time = target;
  } else {
    if (!(target > (double)dm_totals_get(s)->collisions)) return;
    lim.collisions = (uint64_t)target;
  }
  dm_status st = dm_run(s, &lim);
  if (st == DM_EINTERRUPTED) demon_interrupt_error(L);
  if (st != DM_OK) {
    dl_place p = dl_place_of("sim:run");
    dl_engine_error(L, &p, dm_error(s), st);
  }
}

/* The stats of a run: differences of the totals. */
static void push_stats(lua_State *L, const dm_sim *s, const dm_totals *t0) {
  const dm_totals *t1 = dm_totals_get(s);
  uint64_t collisions = t1->collisions - t0->collisions;
  double dt = t1->time - t0->time, w, h;
  dm_box(s, &w, &h);
  lua_createtable(L, 0, 7);
  lua_pushinteger(L, (lua_Integer)collisions);
  lua_setfield(L, -2, "collisions");
  lua_pushinteger(L, (lua_Integer)(t1->events - t0->events));
  lua_setfield(L, -2, "events");
  lua_pushnumber(L, dt);
  lua_setfield(L, -2, "time");
  lua_pushnumber(L, dl_per_particle_of(collisions, dm_count(s)));
  lua_setfield(L, -2, "per_particle");
  lua_pushnumber(L, t1->energy_in - t0->energy_in);
  lua_setfield(L, -2, "energy_in");
  lua_pushnumber(L, t1->energy_lost - t0->energy_lost);
  lua_setfield(L, -2, "energy_lost");
  /* P = (time integral of sum m v v + sum r_ij dp_j) / (time * area) */
  double p[2][2] = {{0, 0}, {0, 0}};
  if (dt > 0)
    for (int a = 0; a < 2; a++)
      for (int b = 0; b < 2; b++)
        p[a][b] = (t1->kinetic_integral[a][b] - t0->kinetic_integral[a][b] +
                   t1->virial[a][b] - t0->virial[a][b]) / (dt * w * h);
  lua_createtable(L, 0, 3);
  lua_pushnumber(L, p[0][0]);
  lua_setfield(L, -2, "xx");
  lua_pushnumber(L, p[1][1]);
  lua_setfield(L, -2, "yy");
  lua_pushnumber(L, (p[0][1] + p[1][0]) / 2);
  lua_setfield(L, -2, "xy");
  lua_setfield(L, -2, "pressure");
}

int dl_run(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:run");
  dl_checktable(L, 2, &p, "a table like { per_particle = 100 }");
  lua_settop(L, 2);
  dl_checkkeys(L, 2, &p, run_keys);
  plan pl = read_plan(L, &p, s);
  dl_field(L, 2, "call");                        /* index 3: the function, or nil */
  dm_totals t0 = *dm_totals_get(s);
  for (long k = 1; k <= pl.chunks; k++) {
    run_to(L, s, &pl, chunk_end(&pl, k));
    if (lua_isnil(L, 3)) continue;
    lua_pushvalue(L, 3);
    lua_pushvalue(L, 1);
    lua_call(L, 1, 0);                           /* errors go through, traceback and all */
    if (demon_tosim(L, 1) == NULL)
      return luaL_error(L, "sim:run: call closed the sim");
  }
  push_stats(L, s, &t0);
  return 1;
}
