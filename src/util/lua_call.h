/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** lua_call.h — calling Lua in protected mode with a message handler: the
** one part of src/util/ that knows Lua (the rest is plain C, for the
** engine too).  The demon command (src/main.c) and the terminal view
** (src/tui/script.c) run their scripts through it.
*/
#ifndef DEMON_UTIL_LUA_CALL_H
#define DEMON_UTIL_LUA_CALL_H

#include <lua.h>

/* lua_pcall of the function below its narg arguments, with handler as the
   message handler (inserted under the function, removed after): the
   status, and nres results or the handled message on top. */
int util_pcall(lua_State *L, int narg, int nres, lua_CFunction handler);

/* The start of every message handler: the error object (index 1) as
   text, as lua.c reads it.  Sets *msg and returns 0; or returns 1 with
   the handler's final result already pushed (what the object's
   __tostring gave: returned as it is, without traceback). */
int util_error_text(lua_State *L, const char **msg);

/* A message handler: the message with a traceback of where it was raised. */
int util_traceback_handler(lua_State *L);

#endif
