/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** atomic.c — the module demon.atomic: src/util/atomic.c for the Lua
** library, so that every file demon writes whole is written one way
** (a temporary name no other process uses, fsync, rename; no temporary
** left when it fails; the umask's mode).
**
**   local atomic = require "demon.atomic"
**   atomic.write(path, text)         --> true | nil, "cannot write PATH: why"
**   atomic(path, text)               -- the same (the module is callable)
**   local f = atomic.open(path)      --> file | nil, message
**   f:write(s, ...)  f:flush()       --> f | nil, message
**   f:close()                        --> true | nil, message: now PATH is the new file
**   f:abandon()                      -- PATH stays as it was
**
** A file that is collected, or a <close> variable left by an error, is
** abandoned: nothing half-written ever takes PATH's place.  Refused under
** demon --safe.
*/
#include <stdlib.h>
#include <lauxlib.h>
#include "internal.h"
#include "util/atomic.h"

#define DEMON_ATOMIC_FILE "demon.atomic.file"

static int push_failure(lua_State *L, const char *err) {
  luaL_pushfail(L);
  lua_pushstring(L, err);
  return 2;
}

/* (path, text) at idx, idx + 1; fn names the refusal under --safe. */
static int write_whole(lua_State *L, int idx, const char *fn) {
  dl_refuse_in_sandbox(L, fn);
  const char *path = luaL_checkstring(L, idx);
  size_t len;
  const char *text = luaL_checklstring(L, idx + 1, &len);
  char err[DM_ERR_MAX] = "";
  if (util_atomic_write(path, text, len, err, sizeof err) != 0) return push_failure(L, err);
  lua_pushboolean(L, 1);
  return 1;
}

static int atomic_write(lua_State *L) { return write_whole(L, 1, "demon.atomic.write"); }

/* atomic(path, text): the module called; its message under --safe is the
   one demon.output has always given. */
static int atomic_call(lua_State *L) { return write_whole(L, 2, "demon.output"); }

/* ** A file written piece by piece **************************************/

static util_atomic *check_open(lua_State *L) {
  util_atomic *a = luaL_checkudata(L, 1, DEMON_ATOMIC_FILE);
  if (!util_atomic_is_open(a)) luaL_error(L, "attempt to use a finished demon.atomic file");
  return a;
}

static int atomic_open(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.atomic.open");
  const char *path = luaL_checkstring(L, 1);
  util_atomic *a = lua_newuserdatauv(L, sizeof *a, 0);
  a->f = NULL;                            /* finished, should open fail */
  luaL_setmetatable(L, DEMON_ATOMIC_FILE);
  char err[DM_ERR_MAX] = "";
  if (util_atomic_open(a, path, err, sizeof err) != 0) return push_failure(L, err);
  return 1;
}

static int file_write(lua_State *L) {
  util_atomic *a = check_open(L);
  int n = lua_gettop(L);
  char err[DM_ERR_MAX] = "";
  for (int i = 2; i <= n; i++) {
    size_t len;
    const char *s = luaL_checklstring(L, i, &len);
    if (util_atomic_put(a, s, len, err, sizeof err) != 0) return push_failure(L, err);
  }
  lua_settop(L, 1);
  return 1;
}

static int file_flush(lua_State *L) {
  util_atomic *a = check_open(L);
  char err[DM_ERR_MAX] = "";
  if (util_atomic_flush(a, err, sizeof err) != 0) return push_failure(L, err);
  lua_settop(L, 1);
  return 1;
}

static int file_close(lua_State *L) {
  util_atomic *a = check_open(L);
  char err[DM_ERR_MAX] = "";
  if (util_atomic_commit(a, err, sizeof err) != 0) return push_failure(L, err);
  lua_pushboolean(L, 1);
  return 1;
}

static int file_abandon(lua_State *L) {
  util_atomic_abandon(luaL_checkudata(L, 1, DEMON_ATOMIC_FILE));
  return 0;
}

/* A <close> variable: committed when its block ends normally, abandoned
   when an error leaves it; a failed commit raises. */
static int file_leave(lua_State *L) {
  util_atomic *a = luaL_checkudata(L, 1, DEMON_ATOMIC_FILE);
  if (!util_atomic_is_open(a)) return 0;
  if (!lua_isnil(L, 2)) {
    util_atomic_abandon(a);
    return 0;
  }
  char err[DM_ERR_MAX] = "";
  if (util_atomic_commit(a, err, sizeof err) != 0) return luaL_error(L, "%s", err);
  return 0;
}

static int file_tostring(lua_State *L) {
  util_atomic *a = luaL_checkudata(L, 1, DEMON_ATOMIC_FILE);
  if (util_atomic_is_open(a)) lua_pushfstring(L, "demon.atomic file (%s)", a->path);
  else lua_pushliteral(L, "demon.atomic file (finished)");
  return 1;
}

static const luaL_Reg file_methods[] = {
  {"write", file_write}, {"flush", file_flush}, {"close", file_close},
  {"abandon", file_abandon}, {NULL, NULL}};

static const luaL_Reg functions[] = {{"write", atomic_write}, {"open", atomic_open}, {NULL, NULL}};

static const luaL_Reg file_metamethods[] = {
  {"__gc", file_abandon}, {"__close", file_leave}, {"__tostring", file_tostring}, {NULL, NULL}};

int dl_open_atomic(lua_State *L) {
  dl_newclass(L, DEMON_ATOMIC_FILE, file_methods, file_metamethods);
  luaL_newlib(L, functions);
  lua_newtable(L);                        /* callable, as it was a function */
  lua_pushcfunction(L, atomic_call);
  lua_setfield(L, -2, "__call");
  lua_setmetatable(L, -2);
  return 1;
}
