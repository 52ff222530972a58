/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** chain.c — the module demon.chain: birth–death chains on a 2-D lattice
** (src/analysis/chain.h), solved exactly or sampled.
**
**   local chain = require "demon.chain"
**   local c = chain.new{ n1 = 40, n2 = 40, rates = function(i, j) return u1, d1, u2, d2 end }
**   local pi = c:stationary()               -- or chain.new{ up1 = {...}, ... }
**   local tau = c:mfpt(function(i, j) return i == 0 end)
**   local r = c:residence(A, B)              -- r.a, r.b: mean residence times
**   local run = c:sample{ start = { 20, 20 }, time = 1e4, step = 1, seed = 1 }
**
** Lattice-wide lists (rates, laws, times, targets) hold (n1+1)(n2+1)
** values, state (i, j) at index i*(n2+1) + j + 1.
*/
#include <stdlib.h>
#include <string.h>
#include "chain.h"
#include "internal.h"

#define DEMON_CHAIN "demon.chain"

typedef struct {
  mc_chain *c;               /* NULL once closed */
} chain_box;

static mc_chain *check_chain(lua_State *L, int i) {
  chain_box *b = luaL_checkudata(L, i, DEMON_CHAIN);
  if (!b->c) luaL_error(L, "attempt to use a closed demon.chain");
  return b->c;
}

/* A scratch buffer of n items owned by a userdata left on the stack, so
   that an error frees it. */
static void *scratch(lua_State *L, size_t n, size_t size) {
  return lua_newuserdatauv(L, (n ? n : 1) * size, 0);
}

/* Raise the solver's message in p's words; an interrupt as the binding
   raises every interrupt. */
static int chain_error(lua_State *L, const dl_place *p, mc_status st, const char *err) {
  if (st == MC_EINTERRUPTED) return demon_interrupt_error(L);
  const char *why = st == MC_ENOMEM ? dl_memory_why(L) : NULL;   /* the memory limit */
  return dl_error(L, p, "%s", why ? why : err);
}

static void push_list(lua_State *L, const double *x, long n) {
  lua_createtable(L, (int)n, 0);
  for (long k = 0; k < n; k++) {
    lua_pushnumber(L, x[k]);
    lua_rawseti(L, -2, (lua_Integer)k + 1);
  }
}

/* A number per state of the lattice: scratch for the solver, then its
   result as a Lua list. */
static double *lattice_scratch(lua_State *L, const mc_chain *c) {
  return scratch(L, (size_t)mc_lattice_size(c), sizeof(double));
}

static void push_lattice(lua_State *L, const mc_chain *c, const double *x) {
  push_list(L, x, mc_lattice_size(c));
}

/* ** chain.new ********************************************************** */

static const char *const new_keys[] = {"n1", "n2", "up1", "down1", "up2", "down2", "rates",
                                       "jlo", "jhi", NULL};

/* t[key], a list of exactly n numbers, into x; absent: zeros if optional. */
static void rate_list(lua_State *L, int t, const char *key, const dl_place *p, long n,
                      int optional, double *x) {
  dl_place q = dl_key(p, key);
  if (dl_field(L, t, key) == LUA_TNIL && optional) {
    for (long k = 0; k < n; k++) x[k] = 0;
    lua_pop(L, 1);
    return;
  }
  dl_checktable(L, -1, &q, "a list of rates, one per state (i, j) at index i*(n2+1)+j+1");
  lua_Integer len = dl_checklist(L, -1, &q, "a list of rates");
  if (len != n) dl_error(L, &q, "expected %I rates ((n1+1)(n2+1)), got %I", (lua_Integer)n, len);
  for (long k = 0; k < n; k++) {
    lua_rawgeti(L, -1, (lua_Integer)k + 1);
    if (lua_type(L, -1) != LUA_TNUMBER) {
      dl_place r = dl_item(&q, (lua_Integer)k + 1);
      dl_expected(L, &r, -1, "a number");
    }
    x[k] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

/* rates(i, j) -> up1, down1, up2, down2 (a missing result is 0), for every
   state of the lattice. */
static void rate_function(lua_State *L, int t, const dl_place *p, int n1, int n2, double *x[4]) {
  dl_place q = dl_key(p, "rates");
  dl_field(L, t, "rates");
  if (!lua_isfunction(L, -1)) dl_expected(L, &q, -1, "a function (i, j) -> up1, down1, up2, down2");
  for (int i = 0; i <= n1; i++)
    for (int j = 0; j <= n2; j++) {
      long at = (long)i * (n2 + 1) + j;
      lua_pushvalue(L, -1);
      lua_pushinteger(L, i);
      lua_pushinteger(L, j);
      lua_call(L, 2, 4);
      for (int k = 0; k < 4; k++) {
        int idx = -4 + k;
        if (lua_isnil(L, idx)) x[k][at] = 0;
        else if (lua_type(L, idx) == LUA_TNUMBER) x[k][at] = lua_tonumber(L, idx);
        else {
          char what[64];
          snprintf(what, sizeof what, "result %d of rates(%d, %d)", k + 1, i, j);
          dl_place r = dl_key(p, what);
          dl_expected(L, &r, idx, "a number");
        }
      }
      lua_pop(L, 4);
    }
  lua_pop(L, 1);
}

/* jlo and jhi, lists of n1+1 integers, or both absent (*given = 0). */
static void windows(lua_State *L, int t, const dl_place *p, int n1, int n2, int *jlo, int *jhi,
                    int *given) {
  int has_lo = dl_field(L, t, "jlo") != LUA_TNIL, has_hi = dl_field(L, t, "jhi") != LUA_TNIL;
  lua_pop(L, 2);
  *given = has_lo || has_hi;
  if (!*given) return;
  if (!has_lo || !has_hi) dl_error(L, p, "jlo and jhi: give both or neither");
  const char *keys[2] = {"jlo", "jhi"};
  int *out[2] = {jlo, jhi};
  for (int w = 0; w < 2; w++) {
    dl_place q = dl_key(p, keys[w]);
    dl_field(L, t, keys[w]);
    dl_checktable(L, -1, &q, "a list of n1+1 integers, one per layer i");
    lua_Integer len = dl_checklist(L, -1, &q, "a list of integers");
    if (len != n1 + 1) dl_error(L, &q, "expected n1+1 = %d integers, got %I", n1 + 1, len);
    for (int i = 0; i <= n1; i++) {
      lua_rawgeti(L, -1, i + 1);
      dl_place r = dl_item(&q, i + 1);
      out[w][i] = (int)dl_integer(L, -1, &r, 0, n2);
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
}

static int chain_new(lua_State *L) {
  dl_place p = dl_place_of("chain.new");
  dl_checktable(L, 1, &p, "a table like { n1 = 10, n2 = 0, up1 = {...}, down1 = {...} }");
  dl_checkkeys(L, 1, &p, new_keys);
  lua_settop(L, 1);
  dl_field(L, 1, "n1");
  dl_place q = dl_key(&p, "n1");
  int n1 = (int)dl_integer(L, -1, &q, 0, 100000);
  lua_pop(L, 1);
  int n2 = (int)dl_optinteger(L, 1, "n2", &p, 0, 100000, 0);
  double states = (double)(n1 + 1) * (n2 + 1);
  if (states > 1e7) return dl_error(L, &p, "(n1+1)(n2+1) = %f: more than 1e7 states", states);
  long n = (long)(n1 + 1) * (n2 + 1);
  double *x[4];
  for (int k = 0; k < 4; k++) x[k] = scratch(L, (size_t)n, sizeof(double));
  int *jlo = scratch(L, (size_t)n1 + 1, sizeof(int)), *jhi = scratch(L, (size_t)n1 + 1, sizeof(int));
  if (dl_field(L, 1, "rates") != LUA_TNIL) {
    const char *lists[4] = {"up1", "down1", "up2", "down2"};
    for (int k = 0; k < 4; k++)
      if (dl_field(L, 1, lists[k]) != LUA_TNIL)
        return dl_error(L, &p, "give rates (a function) or the lists up1, down1, up2, down2, not both");
      else lua_pop(L, 1);
    lua_pop(L, 1);
    rate_function(L, 1, &p, n1, n2, x);
  } else {
    lua_pop(L, 1);
    rate_list(L, 1, "up1", &p, n, 0, x[0]);
    rate_list(L, 1, "down1", &p, n, 0, x[1]);
    rate_list(L, 1, "up2", &p, n, n2 == 0, x[2]);
    rate_list(L, 1, "down2", &p, n, n2 == 0, x[3]);
  }
  int given;
  windows(L, 1, &p, n1, n2, jlo, jhi, &given);
  mc_spec spec = {n1, n2, x[0], x[1], x[2], x[3], given ? jlo : NULL, given ? jhi : NULL};
  chain_box *b = lua_newuserdatauv(L, sizeof *b, 0);
  b->c = NULL;
  luaL_setmetatable(L, DEMON_CHAIN);
  mc_status st;
  char err[MC_ERR_MAX];
  if (!(b->c = mc_new(&spec, &st, err, sizeof err))) return chain_error(L, &p, st, err);
  return 1;
}

/* ** Targets and states ************************************************* */

/* A target at idx: a lattice-wide list of booleans, or a function (i, j)
   -> truthy, asked for the states of the windows only. */
static unsigned char *target_set(lua_State *L, int idx, const mc_chain *c, const dl_place *p) {
  idx = lua_absindex(L, idx);
  int n1, n2;
  mc_shape(c, &n1, &n2);
  long n = mc_lattice_size(c);
  unsigned char *t = scratch(L, (size_t)n, 1);
  memset(t, 0, (size_t)n);
  if (lua_isfunction(L, idx)) {
    for (int i = 0; i <= n1; i++)
      for (int j = 0; j <= n2; j++) {
        if (!mc_in_window(c, i, j)) continue;
        lua_pushvalue(L, idx);
        lua_pushinteger(L, i);
        lua_pushinteger(L, j);
        lua_call(L, 2, 1);
        t[(long)i * (n2 + 1) + j] = (unsigned char)lua_toboolean(L, -1);
        lua_pop(L, 1);
      }
    return t;
  }
  dl_checktable(L, idx, p, "a list of booleans, one per state, or a function (i, j) -> boolean");
  lua_Integer len = dl_checklist(L, idx, p, "a list of booleans");
  if (len != n) dl_error(L, p, "expected %I booleans ((n1+1)(n2+1)), got %I", (lua_Integer)n, len);
  for (long k = 0; k < n; k++) {
    lua_rawgeti(L, idx, (lua_Integer)k + 1);
    if (!lua_isboolean(L, -1)) {
      dl_place r = dl_item(p, (lua_Integer)k + 1);
      dl_expected(L, &r, -1, "true or false");
    }
    t[k] = (unsigned char)lua_toboolean(L, -1);
    lua_pop(L, 1);
  }
  return t;
}

/* A lattice-wide list of weights >= 0 at idx (the solver checks them). */
static double *weight_list(lua_State *L, int idx, const mc_chain *c, const dl_place *p) {
  long n = mc_lattice_size(c);
  dl_checktable(L, idx, p, "a list of weights, one per state");
  lua_Integer len = dl_checklist(L, idx, p, "a list of weights");
  if (len != n) dl_error(L, p, "expected %I weights ((n1+1)(n2+1)), got %I", (lua_Integer)n, len);
  double *w = scratch(L, (size_t)n, sizeof *w);
  for (long k = 0; k < n; k++) {
    lua_rawgeti(L, idx, (lua_Integer)k + 1);
    if (lua_type(L, -1) != LUA_TNUMBER) {
      dl_place r = dl_item(p, (lua_Integer)k + 1);
      dl_expected(L, &r, -1, "a number");
    }
    w[k] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  return w;
}

/* t[key] = { i, j }, a state of the windows. */
static void state_arg(lua_State *L, int t, const char *key, const mc_chain *c, const dl_place *p,
                      int *i, int *j) {
  dl_place q = dl_key(p, key);
  dl_field(L, t, key);
  dl_checktable(L, -1, &q, "a state { i, j }");
  if (dl_checklist(L, -1, &q, "a state { i, j }") != 2) dl_error(L, &q, "expected a state { i, j }");
  int n1, n2;
  mc_shape(c, &n1, &n2);
  lua_rawgeti(L, -1, 1);
  lua_rawgeti(L, -2, 2);
  dl_place qi = dl_item(&q, 1), qj = dl_item(&q, 2);
  *i = (int)dl_integer(L, -2, &qi, 0, n1);
  *j = (int)dl_integer(L, -1, &qj, 0, n2);
  lua_pop(L, 3);
  if (!mc_in_window(c, *i, *j)) dl_error(L, &q, "(%d, %d) is outside the windows jlo..jhi", *i, *j);
}

/* ** Methods ************************************************************ */

/* c:stationary{ log = false } -> pi (or log pi), residual */
static int chain_stationary(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  dl_place p = dl_place_of("chain:stationary");
  static const char *const keys[] = {"log", NULL};
  int want_log = 0;
  if (!lua_isnoneornil(L, 2)) {
    dl_checktable(L, 2, &p, "a table like { log = true }");
    dl_checkkeys(L, 2, &p, keys);
    if (dl_field(L, 2, "log") != LUA_TNIL) {
      dl_place q = dl_key(&p, "log");
      if (!lua_isboolean(L, -1)) dl_expected(L, &q, -1, "true or false");
      want_log = lua_toboolean(L, -1);
    }
    lua_pop(L, 1);
  }
  double *pi = lattice_scratch(L, c), *logpi = lattice_scratch(L, c);
  double residual;
  char err[MC_ERR_MAX];
  mc_status st = mc_stationary(c, pi, logpi, &residual, err, sizeof err);
  if (st) return chain_error(L, &p, st, err);
  push_lattice(L, c, want_log ? logpi : pi);
  lua_pushnumber(L, residual);
  return 2;
}

/* c:mfpt(target) -> tau */
static int chain_mfpt(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  dl_place p = dl_place_of("chain:mfpt");
  dl_place q = dl_key(&p, "target");
  unsigned char *target = target_set(L, 2, c, &q);
  double *tau = lattice_scratch(L, c);
  char err[MC_ERR_MAX];
  mc_status st = mc_mfpt(c, target, tau, err, sizeof err);
  if (st) return chain_error(L, &p, st, err);
  push_lattice(L, c, tau);
  return 1;
}

/* c:entrance(target, from) -> law of the entrance state, mean occupation */
static int chain_entrance(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  dl_place p = dl_place_of("chain:entrance");
  dl_place qt = dl_key(&p, "target"), qf = dl_key(&p, "from");
  unsigned char *target = target_set(L, 2, c, &qt);
  double *from = weight_list(L, 3, c, &qf);
  double *into = lattice_scratch(L, c), *occ = lattice_scratch(L, c);
  char err[MC_ERR_MAX];
  mc_status st = mc_entrance(c, target, from, into, occ, err, sizeof err);
  if (st) return chain_error(L, &p, st, err);
  push_lattice(L, c, into);
  push_lattice(L, c, occ);
  return 2;
}

/* c:residence(A, B) -> { a =, b =, entrance_a =, entrance_b =, rounds = } */
static int chain_residence(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  dl_place p = dl_place_of("chain:residence");
  dl_place qa = dl_key(&p, "A"), qb = dl_key(&p, "B");
  unsigned char *a = target_set(L, 2, c, &qa), *b = target_set(L, 3, c, &qb);
  mc_residence r = {0, 0, lattice_scratch(L, c), lattice_scratch(L, c), 0};
  char err[MC_ERR_MAX];
  mc_status st = mc_residence_times(c, a, b, &r, err, sizeof err);
  if (st) return chain_error(L, &p, st, err);
  lua_createtable(L, 0, 5);
  dl_setnumber(L, "a", r.time_a);
  dl_setnumber(L, "b", r.time_b);
  push_lattice(L, c, r.entrance_a);
  lua_setfield(L, -2, "entrance_a");
  push_lattice(L, c, r.entrance_b);
  lua_setfield(L, -2, "entrance_b");
  lua_pushinteger(L, r.iterations);
  lua_setfield(L, -2, "rounds");
  return 1;
}

/* The table of a walk (argument 2, keys the allowed ones) and its common
   keys: start, seed, max_jumps. */
static mc_walk walk_arg(lua_State *L, const mc_chain *c, const dl_place *p,
                        const char *const keys[], const char *example) {
  dl_checktable(L, 2, p, example);
  dl_checkkeys(L, 2, p, keys);
  lua_settop(L, 2);
  mc_walk w = {0, 0, 0, 1e10, &demon_interrupted};
  state_arg(L, 2, "start", c, p, &w.i, &w.j);
  w.seed = (unsigned long)dl_optinteger(L, 2, "seed", p, 0, 4294967295LL, 1);
  w.max_jumps = dl_optnumber(L, 2, "max_jumps", p, DL_POSITIVE, 1e10);
  return w;
}

/* t[key], a number > 0 that must be there. */
static double positive_number(lua_State *L, int t, const char *key, const dl_place *p) {
  dl_field(L, t, key);
  dl_place q = dl_key(p, key);
  double x = dl_number(L, -1, &q, DL_POSITIVE);
  lua_pop(L, 1);
  return x;
}

/* c:sample{ start = { i, j }, time =, step =, seed = 1, max_jumps = 1e10 }
   -> { i = {...}, j = {...}, occupancy = {...}, jumps = } */
static int chain_sample(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  dl_place p = dl_place_of("chain:sample");
  static const char *const keys[] = {"start", "time", "step", "seed", "max_jumps", NULL};
  mc_walk w = walk_arg(L, c, &p, keys, "a table like { start = { 0, 0 }, time = 1e4, step = 1, seed = 1 }");
  double time = positive_number(L, 2, "time", &p), step = positive_number(L, 2, "step", &p);
  if (time / step > 1e8) return dl_error(L, &p, "time/step = %f: more than 1e8 samples", time / step);
  long ns = (long)floor(time / step) + 1;
  int *si = scratch(L, (size_t)ns, sizeof *si), *sj = scratch(L, (size_t)ns, sizeof *sj);
  double *occ = lattice_scratch(L, c), jumps;
  char err[MC_ERR_MAX];
  mc_status st = mc_sample(c, &w, time, step, si, sj, ns, occ, &jumps, err, sizeof err);
  if (st) return chain_error(L, &p, st, err);
  lua_createtable(L, 0, 4);
  const int *ij[2] = {si, sj};
  const char *names[2] = {"i", "j"};
  for (int k = 0; k < 2; k++) {
    lua_createtable(L, (int)ns, 0);
    for (long q = 0; q < ns; q++) {
      lua_pushinteger(L, ij[k][q]);
      lua_rawseti(L, -2, (lua_Integer)q + 1);
    }
    lua_setfield(L, -2, names[k]);
  }
  push_lattice(L, c, occ);
  lua_setfield(L, -2, "occupancy");
  lua_pushnumber(L, jumps);
  lua_setfield(L, -2, "jumps");
  return 1;
}

/* c:passage{ start = { i, j }, target =, count =, seed = 1, max_jumps = 1e10 }
   -> a list of count first-passage times */
static int chain_passage(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  dl_place p = dl_place_of("chain:passage");
  static const char *const keys[] = {"start", "target", "count", "seed", "max_jumps", NULL};
  mc_walk w = walk_arg(L, c, &p, keys, "a table like { start = { 0, 0 }, target = t, count = 1000, seed = 1 }");
  dl_field(L, 2, "count");
  dl_place qc = dl_key(&p, "count");
  long count = (long)dl_integer(L, -1, &qc, 1, 100000000);
  lua_pop(L, 1);
  dl_place qt = dl_key(&p, "target");
  dl_field(L, 2, "target");
  unsigned char *target = target_set(L, -1, c, &qt);
  double *times = scratch(L, (size_t)count, sizeof *times);
  char err[MC_ERR_MAX];
  mc_status st = mc_passage_times(c, &w, target, count, times, err, sizeof err);
  if (st) return chain_error(L, &p, st, err);
  push_list(L, times, count);
  return 1;
}

/* c:index(i, j) -> the list index of state (i, j) */
static int chain_index(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  int n1, n2;
  mc_shape(c, &n1, &n2);
  dl_place fn = dl_place_of("chain:index"), pi = dl_key(&fn, "i"), pj = dl_key(&fn, "j");
  lua_Integer i = dl_integer(L, 2, &pi, 0, n1), j = dl_integer(L, 3, &pj, 0, n2);
  lua_pushinteger(L, i * (n2 + 1) + j + 1);
  return 1;
}

/* c:shape() -> n1, n2, the number of states in the windows */
static int chain_shape(lua_State *L) {
  mc_chain *c = check_chain(L, 1);
  int n1, n2;
  mc_shape(c, &n1, &n2);
  lua_pushinteger(L, n1);
  lua_pushinteger(L, n2);
  lua_pushinteger(L, mc_window_size(c));
  return 3;
}

static int chain_close(lua_State *L) {
  chain_box *b = luaL_checkudata(L, 1, DEMON_CHAIN);
  mc_free(b->c);
  b->c = NULL;
  return 0;
}

static int chain_tostring(lua_State *L) {
  chain_box *b = luaL_checkudata(L, 1, DEMON_CHAIN);
  if (!b->c) {
    lua_pushliteral(L, "demon.chain (closed)");
    return 1;
  }
  int n1, n2;
  mc_shape(b->c, &n1, &n2);
  lua_pushfstring(L, "demon.chain: n1 = %d, n2 = %d, %I states in the windows", n1, n2,
                  (lua_Integer)mc_window_size(b->c));
  return 1;
}

static const luaL_Reg chain_methods[] = {
  {"stationary", chain_stationary}, {"mfpt", chain_mfpt},     {"entrance", chain_entrance},
  {"residence", chain_residence},   {"sample", chain_sample}, {"passage", chain_passage},
  {"index", chain_index},           {"shape", chain_shape},   {"close", chain_close},
  {NULL, NULL}};

static const luaL_Reg functions[] = {{"new", chain_new}, {NULL, NULL}};

static const luaL_Reg chain_metamethods[] = {
  {"__gc", chain_close}, {"__close", chain_close}, {"__tostring", chain_tostring}, {NULL, NULL}};

int dl_open_chain(lua_State *L) {
  dl_newclass(L, DEMON_CHAIN, chain_methods, chain_metamethods);
  luaL_newlib(L, functions);
  return 1;
}
