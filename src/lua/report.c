/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** report.c — how an error that reaches the top of a script is shown:
** the message handler of the demon command, also demon.errorhandler.
**
** A traceback helps whoever must find a bug, and buries the message of a
** mistake in a call: `demon.new: unknown key 'pakcing'` under lines of
** [C] frames.  So the handler tells them apart by where the error came
** from, and adds lua's traceback only for
**   - an error whose place (the "FILE:LINE:" in front of the message) is
**     inside demon's own Lua library (the files of lua/, which run under
**     the names lua/NAME.lua): a bug there shows where;
**   - an error the script's own Lua code raised with a place: error("x")
**     or a runtime error such as indexing nil — as the lua interpreter
**     does, the traceback shows how the code got there;
**   - "assertion failed!", which says nothing else;
**   - any error when the environment variable DEMON_TRACEBACK is set (to
**     anything but "" or "0"; demon --traceback sets it).
** Every other error is one line: a mistake that a C function (the
** binding, a standard function) or the library reported in the caller's
** words, at the caller's line, and messages raised with error(msg, 0).
**
** The decision looks at two levels of the stack at most, and Lua's
** traceback at a few dozen: lua_getstack(L, n) walks n frames, so a walk
** of every level would take time quadratic in the depth (minutes for the
** half a million levels of a runaway recursion).
*/
#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"
#include "util/lua_call.h"

#define ERROR_KEY "demon.report.error"     /* the base library's error */
#define ASSERT_KEY "demon.report.assert"   /* and assert */

void dl_report_init(lua_State *L) {
  lua_getglobal(L, "error");
  lua_setfield(L, LUA_REGISTRYINDEX, ERROR_KEY);
  lua_getglobal(L, "assert");
  lua_setfield(L, LUA_REGISTRYINDEX, ASSERT_KEY);
}

static int requested(void) {
  const char *e = getenv("DEMON_TRACEBACK");
  return e && *e && strcmp(e, "0") != 0;
}

static int library(const lua_Debug *ar) {
  return strncmp(ar->source, "=lua/", 5) == 0;
}

/* The length of the FILE of msg's place "FILE:LINE:", 0 if none. */
static size_t place_file(const char *msg) {
  const char *colon = strchr(msg, ':');
  if (colon == NULL || colon == msg || memchr(msg, '\n', (size_t)(colon - msg))) return 0;
  const char *d = colon + 1;
  if (!isdigit((unsigned char)*d)) return 0;
  while (isdigit((unsigned char)*d)) d++;
  return *d == ':' ? (size_t)(colon - msg) : 0;
}

static int has_place(const char *msg) { return place_file(msg) > 0; }

/* Is the function just pushed (and now popped) error or assert? */
static int thrower(lua_State *L) {
  lua_getfield(L, LUA_REGISTRYINDEX, ERROR_KEY);
  int is = lua_rawequal(L, -1, -2);
  lua_getfield(L, LUA_REGISTRYINDEX, ASSERT_KEY);
  is = is || lua_rawequal(L, -1, -3);
  lua_pop(L, 3);
  return is;
}

static int wants_traceback(lua_State *L, const char *msg) {
  if (requested() || strcmp(msg, "assertion failed!") == 0) return 1;
  if (dl_embedded_file(msg, place_file(msg))) return 1;
  lua_Debug ar;
  /* Who raised it: level 1, or the caller of error or assert. */
  if (!lua_getstack(L, 1, &ar)) return 0;
  lua_getinfo(L, "Sf", &ar);
  if (thrower(L) && !(lua_getstack(L, 2, &ar) && lua_getinfo(L, "S", &ar))) return 0;
  return *ar.what != 'C' && !library(&ar) && has_place(msg);
}

int demon_msghandler(lua_State *L) {
  const char *msg;
  if (util_error_text(L, &msg)) return 1;
  if (wants_traceback(L, msg)) luaL_traceback(L, L, msg, 1);
  else lua_pushstring(L, msg);
  return 1;
}
