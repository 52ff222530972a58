/*
** change.c — the methods that change a sim between runs: sim:add,
** sim:remove and sim:set.
**
** Each engine setter changes nothing when it fails.  sim:set may change
** several things at once; it checks all of them first, then applies them
** one by one and, if the engine refuses one (a separator that would cut a
** particle, say), puts back those already applied, so that sim:set too
** is all or nothing.
*/
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include "internal.h"

/* The species of an add: required, unless there is only one. */
static int add_species(lua_State *L, int t, const dl_place *p, const dm_sim *s) {
  int k = dl_optspecies(L, t, "species", p, s);
  if (k < 0 && dm_nspecies(s) == 1) k = 0;
  if (k < 0) dl_error(L, p, "species is missing (which species to add)");
  return k;
}

int dl_add(lua_State *L) {
  static const char *const keys[] = {"species", "count", "compartment", "temperature", NULL};
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:add");
  dl_checktable(L, 2, &p, "a table like { species = 'a', count = 10 }");
  dl_checkkeys(L, 2, &p, keys);
  int species = add_species(L, 2, &p, s);
  if (dl_field(L, 2, "count") == LUA_TNIL) dl_error(L, &p, "count is missing (how many to add)");
  lua_pop(L, 1);
  long count = (long)dl_optinteger(L, 2, "count", &p, 0, LONG_MAX, 0);  /* the engine has a limit */
  int compartment = dl_optcompartment(L, 2, "compartment", &p, s);
  double T = dl_optnumber(L, 2, "temperature", &p, DL_NONNEG, -1);
  if (count > 0) {
    dl_memory_check(L, &p, count);
    dm_status st = dm_add(s, species, count, compartment, T);
    if (st != DM_OK) return dl_engine_error(L, &p, dm_error(s), st);
    dl_memory_charge(L, luaL_checkudata(L, 1, DEMON_SIM), &p);
  }
  lua_pushinteger(L, count);
  return 1;
}

int dl_remove(lua_State *L) {
  static const char *const keys[] = {"species", "compartment", "count", NULL};
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:remove");
  dl_checktable(L, 2, &p, "a table like { species = 'a', count = 10 } or { compartment = 2 }");
  dl_checkkeys(L, 2, &p, keys);
  int species = dl_optspecies(L, 2, "species", &p, s);
  int compartment = dl_optcompartment(L, 2, "compartment", &p, s);
  long count = (long)dl_optinteger(L, 2, "count", &p, 0, LUA_MAXINTEGER, -1);
  long removed = 0;
  if (count != 0) {
    dm_status st = dm_remove(s, species, compartment, count, &removed);
    if (st != DM_OK) return dl_engine_error(L, &p, dm_error(s), st);
  }
  lua_pushinteger(L, removed);
  return 1;
}

/* ** sim:set ************************************************************ */

/* One configuration: what sim:set may change, as the engine takes it. */
typedef struct {
  double *restitution;
  dm_wall walls[DM_NSIDES];
  int nseparators;
  dm_separator *separators;
  double tc;
  double gravity;
  int flux;
} settings;

enum { SET_SEPARATORS, SET_WALLS, SET_RESTITUTION, SET_TC, SET_GRAVITY, SET_FLUX, NSET };
/* collapse_guard comes after the NSET keys: it cannot fail, so it is set
   last, once the others are in. */
static const char *const set_keys[] = {"separators", "walls", "restitution", "tc", "gravity",
                                       "flux", "collapse_guard", NULL};

/* The current configuration; arrays are scratch userdata on the stack. */
static void current(lua_State *L, const dm_sim *s, settings *now) {
  int ns = dm_nspecies(s);
  now->restitution = lua_newuserdatauv(L, (size_t)ns * (size_t)ns * sizeof(double), 0);
  for (int a = 0; a < ns; a++)
    for (int b = 0; b < ns; b++) now->restitution[a * ns + b] = dm_restitution(s, a, b);
  for (int side = 0; side < DM_NSIDES; side++) now->walls[side] = dm_wall_get(s, side);
  now->nseparators = dm_nseparators(s);
  now->separators = lua_newuserdatauv(L, (size_t)now->nseparators * sizeof(dm_separator) + 1, 0);
  for (int k = 0; k < now->nseparators; k++) now->separators[k] = dm_separator_get(s, k);
  now->tc = dm_tc(s);
  now->gravity = dm_gravity(s);
  now->flux = dm_flux_nmax(s) >= 0;
}

/* Read the keys of the table at t over a copy of the current settings;
   given[] says which were there. */
static void read_settings(lua_State *L, int t, const dl_place *p, const dm_sim *s,
                          settings *want, int given[NSET]) {
  int ns = dm_nspecies(s);
  double w, h;
  dm_box(s, &w, &h);
  for (int i = 0; i < NSET; i++) {
    given[i] = dl_field(L, t, set_keys[i]) != LUA_TNIL;
    int v = lua_gettop(L);
    dl_place q = dl_key(p, set_keys[i]);
    if (given[i] && i == SET_SEPARATORS)
      want->separators = dl_separators(L, v, &q, w, h, &want->nseparators);
    else if (given[i] && i == SET_WALLS)
      dl_walls(L, v, &q, want->walls);
    else if (given[i] && i == SET_RESTITUTION) {
      want->restitution = lua_newuserdatauv(L, (size_t)ns * (size_t)ns * sizeof(double), 0);
      dl_restitution(L, v, &q, ns, want->restitution);
    } else if (given[i] && i == SET_TC)
      want->tc = dl_number(L, v, &q, DL_NONNEG);
    else if (given[i] && i == SET_GRAVITY)
      want->gravity = dl_number(L, v, &q, DL_NONNEG);
    else if (given[i] && i == SET_FLUX) {
      if (!lua_isboolean(L, v)) dl_expected(L, &q, v, "true or false");
      want->flux = lua_toboolean(L, v);
    }
    lua_remove(L, v);         /* keep the scratch arrays, drop the value */
  }
}

static dm_status apply(dm_sim *s, int what, const settings *c) {
  switch (what) {
  case SET_SEPARATORS: return dm_set_separators(s, c->nseparators, c->separators);
  case SET_WALLS: return dm_set_walls(s, c->walls);
  case SET_RESTITUTION: return dm_set_restitution(s, c->restitution);
  case SET_GRAVITY: return dm_set_gravity(s, c->gravity);
  case SET_FLUX: return dm_flux_enable(s, c->flux);
  default: return dm_set_tc(s, c->tc);
  }
}

/* collapse_guard = false | true | { events = n, fraction = f }: the
   engine's inelastic-collapse guard, off, the default, or tuned.  Returns
   whether it was given. */
static int read_guard(lua_State *L, int t, const dl_place *p, uint64_t *events,
                      double *fraction) {
  dl_place q = dl_key(p, "collapse_guard");
  int type = dl_field(L, t, "collapse_guard");
  int v = lua_gettop(L);
  *events = DM_GUARD_AUTO;                   /* the engine's defaults */
  *fraction = 0;
  if (type == LUA_TBOOLEAN && !lua_toboolean(L, v)) *events = 0;
  else if (type == LUA_TTABLE) {
    static const char *const keys[] = {"events", "fraction", NULL};
    dl_checkkeys(L, v, &q, keys);
    lua_Integer e = dl_optinteger(L, v, "events", &q, 1, LUA_MAXINTEGER, 0);
    if (e > 0) *events = (uint64_t)e;
    *fraction = dl_optnumber(L, v, "fraction", &q, DL_POSITIVE, *fraction);
  } else if (type != LUA_TNIL && type != LUA_TBOOLEAN)
    dl_expected(L, &q, v, "false, true or a table like { events = 1e6, fraction = 1e-6 }");
  lua_pop(L, 1);
  return type != LUA_TNIL;
}

int dl_set(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:set");
  dl_checktable(L, 2, &p, "a table like { restitution = 0.8 }");
  lua_settop(L, 2);
  dl_checkkeys(L, 2, &p, set_keys);
  settings old, want;
  int given[NSET];
  current(L, s, &old);
  want = old;
  read_settings(L, 2, &p, s, &want, given);
  uint64_t guard_events;
  double guard_fraction;
  int guard = read_guard(L, 2, &p, &guard_events, &guard_fraction);
  /* Separators and gravity need a bottom and top that are not periodic,
     and periodic ones need neither: change first whichever makes room. */
  int order[NSET] = {SET_WALLS, SET_SEPARATORS, SET_GRAVITY, SET_RESTITUTION, SET_TC, SET_FLUX};
  if (want.walls[DM_BOTTOM].kind == DM_WALL_PERIODIC) {
    order[0] = SET_SEPARATORS;
    order[1] = SET_GRAVITY;
    order[2] = SET_WALLS;
  }
  for (int i = 0; i < NSET; i++) {
    int what = order[i];
    if (!given[what]) continue;
    dm_status st = apply(s, what, &want);
    if (st != DM_OK) {
      char msg[DM_ERR_MAX];
      snprintf(msg, sizeof msg, "%s", dm_error(s));
      while (--i >= 0)        /* put back what was applied; it was valid */
        if (given[order[i]]) apply(s, order[i], &old);
      dl_place q = dl_key(&p, set_keys[what]);
      return dl_engine_error(L, &q, msg, st);
    }
  }
  if (guard) dm_set_collapse_guard(s, guard_events, guard_fraction);
  return 0;
}
