/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** lua_call.c — protected calls with a message handler (lua_call.h).
*/
#include "lua_call.h"
#include <lauxlib.h>

int util_pcall(lua_State *L, int narg, int nres, lua_CFunction handler) {
  int base = lua_gettop(L) - narg;
  lua_pushcfunction(L, handler);
  lua_insert(L, base);
  int status = lua_pcall(L, narg, nres, base);
  lua_remove(L, base);
  return status;
}

int util_error_text(lua_State *L, const char **msg) {
  *msg = lua_tostring(L, 1);
  if (*msg) return 0;
  if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
  *msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  return 0;
}

int util_traceback_handler(lua_State *L) {
  const char *msg;
  if (util_error_text(L, &msg)) return 1;
  luaL_traceback(L, L, msg, 1);
  return 1;
}
