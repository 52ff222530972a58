/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** check.c — argument checking for the Lua binding.
**
** Every message names the function, the key inside its argument and what
** was expected, and describes what came instead:
**   demon.new: species[2].mass: expected a number > 0, got string
**   demon.new: unknown key 'pakcing' (did you mean 'packing'?)
** Checks are strict: a number is a Lua number (not a numeric string), an
** integer is a number with an integral value, NaN and infinities are
** refused everywhere.
*/
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "internal.h"

/* ** Places ************************************************************* */

dl_place dl_place_of(const char *fn) {
  dl_place p;
  p.fn = fn;
  p.path[0] = '\0';
  return p;
}

/* Append to a place's path; a path too long is cut short, which only
   shortens a message. */
static void append(dl_place *q, const char *fmt, ...) {
  size_t used = strlen(q->path);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(q->path + used, sizeof q->path - used, fmt, ap);
  va_end(ap);
}

dl_place dl_key(const dl_place *p, const char *key) {
  dl_place q = *p;
  append(&q, q.path[0] ? ".%s" : "%s", key);
  return q;
}

dl_place dl_item(const dl_place *p, lua_Integer i) {
  dl_place q = *p;
  append(&q, "[%lld]", (long long)i);
  return q;
}

/* ** Messages *********************************************************** */

int dl_error(lua_State *L, const dl_place *p, const char *fmt, ...) {
  va_list ap;
  luaL_where(L, 1);          /* the Lua code that called the binding */
  lua_pushstring(L, p->fn);
  lua_pushstring(L, ": ");
  if (p->path[0]) {
    lua_pushstring(L, p->path);
    lua_pushstring(L, ": ");
  }
  va_start(ap, fmt);
  lua_pushvfstring(L, fmt, ap);
  va_end(ap);
  lua_concat(L, p->path[0] ? 6 : 4);
  return lua_error(L);
}

/* Push a short description of the value at idx: numbers by value (so
   that "got -1" says what was wrong), short strings quoted, other values
   by type. */
static const char *push_description(lua_State *L, int idx) {
  switch (lua_type(L, idx)) {
  case LUA_TNONE:
    return lua_pushliteral(L, "no value");
  case LUA_TNUMBER:
    if (lua_isinteger(L, idx)) return lua_pushfstring(L, "%I", lua_tointeger(L, idx));
    else {
      double x = lua_tonumber(L, idx);
      if (isnan(x)) return lua_pushliteral(L, "nan");
      if (isinf(x)) return lua_pushstring(L, x > 0 ? "inf" : "-inf");
      return lua_pushfstring(L, "%f", x);
    }
  case LUA_TSTRING: {
    size_t len;
    const char *s = lua_tolstring(L, idx, &len);
    if (len <= 24 && strlen(s) == len) return lua_pushfstring(L, "string '%s'", s);
    return lua_pushliteral(L, "string");
  }
  case LUA_TBOOLEAN:
    return lua_pushstring(L, lua_toboolean(L, idx) ? "boolean true" : "boolean false");
  default:
    return lua_pushstring(L, luaL_typename(L, idx));
  }
}

int dl_expected(lua_State *L, const dl_place *p, int idx, const char *what) {
  idx = lua_absindex(L, idx);
  const char *got = push_description(L, idx);
  return dl_error(L, p, "expected %s, got %s", what, got);
}

/* ** Tables ************************************************************* */

void dl_checktable(lua_State *L, int idx, const dl_place *p, const char *what) {
  if (lua_type(L, idx) != LUA_TTABLE) dl_expected(L, p, idx, what);
}

/* Edit distance between short strings, for "did you mean" hints. */
static size_t distance(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b), row[64];
  if (la >= 64 || lb >= 64) return (size_t)-1;
  for (size_t j = 0; j <= lb; j++) row[j] = j;
  for (size_t i = 1; i <= la; i++) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      size_t up = row[j];
      size_t best = diag + (a[i - 1] != b[j - 1]);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

static const char *closest(const char *key, const char *const keys[]) {
  const char *best = NULL;
  size_t bestd = 3;          /* suggest only close misspellings */
  for (int i = 0; keys[i]; i++) {
    size_t d = distance(key, keys[i]);
    if (d < bestd && d < strlen(keys[i])) {
      bestd = d;
      best = keys[i];
    }
  }
  return best;
}

static int is_key(const char *key, const char *const keys[]) {
  for (int i = 0; keys[i]; i++)
    if (strcmp(key, keys[i]) == 0) return 1;
  return 0;
}

static int unknown_key(lua_State *L, const dl_place *p, int key, const char *const keys[]) {
  if (lua_type(L, key) != LUA_TSTRING) {
    const char *what = push_description(L, key);
    return dl_error(L, p, "unexpected entry [%s] (this table takes named keys only)", what);
  }
  const char *name = lua_tostring(L, key);
  const char *hint = closest(name, keys);
  if (hint) return dl_error(L, p, "unknown key '%s' (did you mean '%s'?)", name, hint);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (int i = 0; keys[i]; i++) {
    if (i > 0) luaL_addstring(&b, ", ");
    luaL_addstring(&b, keys[i]);
  }
  luaL_pushresult(&b);
  return dl_error(L, p, "unknown key '%s' (the keys are %s)", name, lua_tostring(L, -1));
}

void dl_checkkeys(lua_State *L, int idx, const dl_place *p, const char *const keys[]) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING || !is_key(lua_tostring(L, -1), keys))
      unknown_key(L, p, lua_gettop(L), keys);
  }
}

lua_Integer dl_checklist(lua_State *L, int idx, const dl_place *p, const char *what) {
  idx = lua_absindex(L, idx);
  dl_checktable(L, idx, p, what);
  lua_Integer n = 0, max = 0;
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    if (!lua_isinteger(L, -1) || lua_tointeger(L, -1) < 1) {
      const char *key = lua_type(L, -1) == LUA_TSTRING ? lua_pushfstring(L, "'%s'", lua_tostring(L, -1))
                                                       : push_description(L, -1);
      dl_error(L, p, "expected %s, got a table with key %s", what, key);
    }
    n++;
    if (lua_tointeger(L, -1) > max) max = lua_tointeger(L, -1);
  }
  if (max != n) dl_error(L, p, "expected %s, got a table with holes", what);
  return n;
}

int dl_field(lua_State *L, int idx, const char *key) {
  return lua_getfield(L, idx, key);
}

/* The optional fields: push t[key]; 1, with *q the key's place, when it is
   there, 0 when it is nil (the caller keeps its default).  The caller
   pops it either way. */
static int opt_field(lua_State *L, int t, const char *key, const dl_place *p, dl_place *q) {
  if (dl_field(L, t, key) == LUA_TNIL) return 0;
  *q = dl_key(p, key);
  return 1;
}

/* ** Numbers ************************************************************ */

static int in_range(double x, dl_range r) {
  if (!isfinite(x)) return 0;
  if (r.lo_open ? !(x > r.lo) : !(x >= r.lo)) return 0;
  if (r.hi == HUGE_VAL) return 1;
  return r.hi_open ? x < r.hi : x <= r.hi;
}

/* "a number > 0", "a number in [0, 1]" */
static const char *push_range(lua_State *L, dl_range r) {
  char buf[96];
  if (r.lo == -HUGE_VAL && r.hi == HUGE_VAL)
    snprintf(buf, sizeof buf, "a finite number");
  else if (r.hi == HUGE_VAL)
    snprintf(buf, sizeof buf, "a number %s %.14g", r.lo_open ? ">" : ">=", r.lo);
  else
    snprintf(buf, sizeof buf, "a number in %c%.14g, %.14g%c", r.lo_open ? '(' : '[', r.lo,
             r.hi, r.hi_open ? ')' : ']');
  return lua_pushstring(L, buf);
}

double dl_number(lua_State *L, int idx, const dl_place *p, dl_range r) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TNUMBER || !in_range(lua_tonumber(L, idx), r))
    dl_expected(L, p, idx, push_range(L, r));
  return lua_tonumber(L, idx);
}

const char *dl_string(lua_State *L, int idx, const dl_place *p, const char *what, size_t *len) {
  if (lua_type(L, idx) != LUA_TSTRING) dl_expected(L, p, idx, what);
  return lua_tolstring(L, idx, len);
}

double dl_anynumber(lua_State *L, int idx, const dl_place *p) {
  if (lua_type(L, idx) != LUA_TNUMBER) dl_expected(L, p, idx, "a number");
  return lua_tonumber(L, idx);
}

lua_Integer dl_integer(lua_State *L, int idx, const dl_place *p,
                       lua_Integer lo, lua_Integer hi) {
  int ok = 0;
  lua_Integer v = 0;
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) == LUA_TNUMBER) v = lua_tointegerx(L, idx, &ok);
  if (!ok || v < lo || v > hi) {
    const char *what = hi == LUA_MAXINTEGER ? lua_pushfstring(L, "an integer >= %I", lo)
                                            : lua_pushfstring(L, "an integer in [%I, %I]", lo, hi);
    dl_expected(L, p, idx, what);
  }
  return v;
}

double dl_optnumber(lua_State *L, int t, const char *key, const dl_place *p,
                    dl_range r, double def) {
  dl_place q;
  if (opt_field(L, t, key, p, &q)) def = dl_number(L, -1, &q, r);
  lua_pop(L, 1);
  return def;
}

lua_Integer dl_optinteger(lua_State *L, int t, const char *key, const dl_place *p,
                          lua_Integer lo, lua_Integer hi, lua_Integer def) {
  dl_place q;
  if (opt_field(L, t, key, p, &q)) def = dl_integer(L, -1, &q, lo, hi);
  lua_pop(L, 1);
  return def;
}

/* ** Species and compartments ******************************************* */

static const char *push_species_names(lua_State *L, const dm_sim *s) {
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (int k = 0; k < dm_nspecies(s); k++) {
    if (k > 0) luaL_addstring(&b, ", ");
    luaL_addchar(&b, '\'');
    luaL_addstring(&b, dm_species_get(s, k)->name);
    luaL_addchar(&b, '\'');
  }
  luaL_pushresult(&b);
  return lua_tostring(L, -1);
}

int dl_species(lua_State *L, int idx, const dl_place *p, const dm_sim *s) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TSTRING) dl_expected(L, p, idx, "a species name");
  size_t len;
  const char *name = lua_tolstring(L, idx, &len);
  int k = strlen(name) == len ? dm_species_find(s, name) : -1;
  if (k < 0) {
    const char *names = push_species_names(L, s);
    dl_error(L, p, "no species named '%s' (the species are %s)", name, names);
  }
  return k;
}

int dl_compartment(lua_State *L, int idx, const dl_place *p, const dm_sim *s) {
  return (int)dl_integer(L, idx, p, 1, dm_ncompartments(s)) - 1;
}

int dl_optspecies(lua_State *L, int t, const char *key, const dl_place *p, const dm_sim *s) {
  int k = -1;
  dl_place q;
  if (opt_field(L, t, key, p, &q)) k = dl_species(L, -1, &q, s);
  lua_pop(L, 1);
  return k;
}

int dl_optcompartment(lua_State *L, int t, const char *key, const dl_place *p,
                      const dm_sim *s) {
  int c = -1;
  dl_place q;
  if (opt_field(L, t, key, p, &q)) c = dl_compartment(L, -1, &q, s);
  lua_pop(L, 1);
  return c;
}
