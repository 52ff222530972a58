/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** demon.c — the `demon` module (demon.new, demon.load, demon.version,
** demon.errorhandler, demon.asymmetry_of, demon.search_path),
** and the one call that gives a Lua state everything (demon_openlibs).
*/
#include <limits.h>
#include <unistd.h>
#include <lauxlib.h>
#include <lualib.h>
#include "internal.h"

/* The absolute path of the running program (Linux: /proc/self/exe), so
   that scripts can start more of it (demon sweep); nil where unknown. */
static void push_executable(lua_State *L) {
  char path[4096];
  ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
  if (n > 0) lua_pushlstring(L, path, (size_t)n);
  else lua_pushnil(L);
}

/* demon.asymmetry_of(N, N_left): eps of a population counted elsewhere
   (a histogram of N_left), by the engine's one formula. */
static int asymmetry_of(lua_State *L) {
  dl_place fn = dl_place_of("demon.asymmetry_of"), pn = dl_key(&fn, "N"), pl = dl_key(&fn, "N_left");
  lua_Integer n = dl_integer(L, 1, &pn, 0, LONG_MAX);
  lua_Integer left = dl_integer(L, 2, &pl, 0, n);
  lua_pushnumber(L, dm_asymmetry_of((long)n, (long)left));
  return 1;
}

/* demon.search_path(): the instruction set of the collision search
   ("avx512", "avx2", "sse2" or "scalar"; every one gives the same run), for a
   data file's header. */
static int search_path(lua_State *L) {
  lua_pushstring(L, dm_simd_name());
  return 1;
}

static const luaL_Reg functions[] = {
  {"new", dl_new},
  {"search_path", search_path},
  {"asymmetry_of", asymmetry_of},
  {"load", dl_load},
  {"errorhandler", demon_msghandler},
  {NULL, NULL}
};

int luaopen_demon(lua_State *L) {
  dl_createmeta(L);
  dl_fields_createmeta(L);
  luaL_newlib(L, functions);
  lua_pushstring(L, dm_version());
  lua_setfield(L, -2, "version");
  push_executable(L);
  lua_setfield(L, -2, "executable");
  luaL_getmetatable(L, DEMON_SIM);
  lua_getfield(L, -1, "__index");
  dl_run_prelude(L, -3, -1);
  lua_pop(L, 2);
  return 1;
}

/* Raises on failure (the prelude runs): call it in protected mode. */
void demon_openlibs(lua_State *L) {
  luaL_openlibs(L);
  demon_coroutine_targets(L);
  dl_report_init(L);
  luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
  lua_pushcfunction(L, luaopen_demon);
  lua_setfield(L, -2, "demon");
  lua_pushcfunction(L, dl_open_stats);
  lua_setfield(L, -2, "demon.stats");
  lua_pushcfunction(L, dl_open_chain);
  lua_setfield(L, -2, "demon.chain");
  lua_pushcfunction(L, dl_open_atomic);
  lua_setfield(L, -2, "demon.atomic");
  lua_pushcfunction(L, dl_open_sys);
  lua_setfield(L, -2, "demon.sys");
  lua_pop(L, 1);
  dl_preload_embedded(L);
  lua_getglobal(L, "require");
  lua_pushliteral(L, "demon");
  lua_call(L, 1, 1);
  lua_setglobal(L, "demon");
}
