/*
** demon.c — the `demon` module (demon.new, demon.load, demon.version),
** and the one call that gives a Lua state everything (demon_openlibs).
*/
#include <lauxlib.h>
#include <lualib.h>
#include "internal.h"

static const luaL_Reg functions[] = {
  {"new", dl_new},
  {"load", dl_load},
  {NULL, NULL}
};

int luaopen_demon(lua_State *L) {
  dl_createmeta(L);
  dl_fields_createmeta(L);
  luaL_newlib(L, functions);
  lua_pushliteral(L, DEMON_VERSION);
  lua_setfield(L, -2, "version");
  luaL_getmetatable(L, DEMON_SIM);
  lua_getfield(L, -1, "__index");
  dl_run_prelude(L, -3, -1);
  lua_pop(L, 2);
  return 1;
}

/* Raises on failure (the prelude runs): call it in protected mode. */
void demon_openlibs(lua_State *L) {
  luaL_openlibs(L);
  luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
  lua_pushcfunction(L, luaopen_demon);
  lua_setfield(L, -2, "demon");
  lua_pop(L, 1);
  dl_preload_embedded(L);
  lua_getglobal(L, "require");
  lua_pushliteral(L, "demon");
  lua_call(L, 1, 1);
  lua_setglobal(L, "demon");
}
