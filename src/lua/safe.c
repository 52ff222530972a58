/*
** safe.c — the sandbox of `demon --safe`, for running a script someone
** shared.
**
** What a script loses: the io library; os except os.clock and os.time;
** debug (it reaches every upvalue and the registry, so it would undo the
** rest); dofile and loadfile (they read files, and load binary chunks);
** binary chunks through load (a malformed one can crash the Lua VM); C
** modules through require (native code); and the demon functions that
** read or write files (sim:save, demon.load, sim:run's checkpoints).
** What it keeps: everything else, including require of Lua modules — in
** text form only — and the modules built into demon.
**
** Each library is removed from package.loaded as well as from the
** globals, so that require "io" cannot bring it back.  What is not
** limited: memory and time (Ctrl-C stops a script that loops).
*/
#include <lauxlib.h>
#include <lualib.h>
#include "internal.h"

static const char sandbox_key = 0;      /* its address keys the registry */

int demon_sandboxed(lua_State *L) {
  lua_rawgetp(L, LUA_REGISTRYINDEX, &sandbox_key);
  int on = lua_toboolean(L, -1);
  lua_pop(L, 1);
  return on;
}

/* load(chunk [, chunkname [, mode [, env]]]) with mode forced to "t".
   Upvalue 1: the original load. */
static int text_load(lua_State *L) {
  lua_settop(L, 4);
  lua_pushliteral(L, "t");
  lua_replace(L, 3);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, 4, LUA_MULTRET);
  return lua_gettop(L);
}

/* A package.searchers entry for Lua files on package.path, loaded as
   text only.  Upvalue 1: the package table. */
static int text_searcher(lua_State *L) {
  const char *name = luaL_checkstring(L, 1);
  lua_getfield(L, lua_upvalueindex(1), "searchpath");
  lua_pushvalue(L, 1);
  lua_getfield(L, lua_upvalueindex(1), "path");
  if (lua_type(L, -1) != LUA_TSTRING) return luaL_error(L, "'package.path' must be a string");
  lua_call(L, 2, 2);
  if (lua_isnil(L, -2)) return 1;                /* the message of where it looked */
  const char *file = lua_tostring(L, -2);
  if (luaL_loadfilex(L, file, "t") != LUA_OK)
    return luaL_error(L, "error loading module '%s' from file '%s':\n\t%s", name, file,
                      lua_tostring(L, -1));
  lua_pushstring(L, file);
  return 2;
}

/* Remove global `name` and package.loaded[name] (t: package.loaded). */
static void drop(lua_State *L, int loaded, const char *name) {
  lua_pushnil(L);
  lua_setglobal(L, name);
  lua_pushnil(L);
  lua_setfield(L, loaded, name);
}

static void restrict_os(lua_State *L, int loaded) {
  lua_getglobal(L, "os");
  lua_createtable(L, 0, 2);
  lua_getfield(L, -2, "clock");
  lua_setfield(L, -2, "clock");
  lua_getfield(L, -2, "time");
  lua_setfield(L, -2, "time");
  lua_pushvalue(L, -1);
  lua_setglobal(L, "os");
  lua_setfield(L, loaded, "os");
  lua_pop(L, 1);
}

/* package.searchers = { the preload searcher, text_searcher }; no
   package.loadlib, no package.cpath. */
static void restrict_require(lua_State *L) {
  lua_getglobal(L, "package");
  int package = lua_gettop(L);
  lua_getfield(L, package, "searchers");
  lua_createtable(L, 2, 0);
  lua_rawgeti(L, -2, 1);                        /* package.preload: the built-in modules */
  lua_rawseti(L, -2, 1);
  lua_pushvalue(L, package);
  lua_pushcclosure(L, text_searcher, 1);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, package, "searchers");
  lua_pop(L, 1);
  lua_pushnil(L);
  lua_setfield(L, package, "loadlib");
  lua_pushliteral(L, "");
  lua_setfield(L, package, "cpath");
  lua_pop(L, 1);
}

void demon_sandbox(lua_State *L) {
  luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
  int loaded = lua_gettop(L);
  drop(L, loaded, "io");
  drop(L, loaded, "debug");
  restrict_os(L, loaded);
  lua_pop(L, 1);
  lua_pushnil(L);
  lua_setglobal(L, "dofile");
  lua_pushnil(L);
  lua_setglobal(L, "loadfile");
  lua_getglobal(L, "load");
  lua_pushcclosure(L, text_load, 1);
  lua_setglobal(L, "load");
  restrict_require(L);
  lua_pushboolean(L, 1);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &sandbox_key);
}
