/* SPDX-License-Identifier: GPL-3.0-or-later */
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
** What it keeps: everything else, including require of the modules
** built into demon and of Lua files beside the script (in text form
** only: NAME.lua in the script's folder, whatever package.path says, so
** that require cannot read a file from anywhere else: the file must be a
** regular one — never a FIFO, a device or a folder — whose real path,
** after every symbolic link, lies inside the script's folder).
**
** Each library is removed from package.loaded as well as from the
** globals, so that require "io" cannot bring it back.  Memory and CPU
** time are limited by limits.c and interrupt.c.
*/
#define _DEFAULT_SOURCE          /* realpath, O_NOFOLLOW, O_CLOEXEC */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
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

/* The folder of the script file (nil if none): "." for "x.lua". */
static void push_folder(lua_State *L, const char *script) {
  if (script == NULL) {
    lua_pushnil(L);
    return;
  }
  const char *slash = strrchr(script, '/');
  if (slash == NULL) lua_pushliteral(L, ".");
  else if (slash == script) lua_pushliteral(L, "/");
  else lua_pushlstring(L, script, (size_t)(slash - script));
}

/* Is name a module name made of words (letters, digits, _) joined by
   dots?  Nothing else can climb out of the script's folder. */
static int plain_module_name(const char *name) {
  int word = 0;
  for (const char *c = name; *c; c++) {
    if (isalnum((unsigned char)*c) || *c == '_') word++;
    else if (*c == '.' && word > 0) word = 0;
    else return 0;
  }
  return word > 0;
}

/* Read the module `file` (FOLDER/NAME.lua) into a string on the stack if
   it is a regular file whose real path lies inside folder's; otherwise
   push why not (naming only `file`, never where a link leads) and return
   0.  The file is found by its real path, checked as a regular file,
   then opened without following a link and without waiting (a FIFO must
   not block) and checked to be the very file found, so that no link
   swapped in between can lead elsewhere. */
static int read_beside(lua_State *L, const char *folder, const char *file) {
  char real_folder[PATH_MAX], real[PATH_MAX];
  size_t n = 0;
  int inside = realpath(folder, real_folder) != NULL && realpath(file, real) != NULL &&
               strncmp(real, real_folder, n = strlen(real_folder)) == 0 &&
               (real[n] == '/' || n == 1);
  if (!inside) {          /* one message for both: it must not tell what exists elsewhere */
    lua_pushfstring(L, "no file '%s' beside the script (demon --safe looks nowhere else, and "
                       "follows no link out of the script's folder)", file);
    return 0;
  }
  struct stat found, opened;
  if (stat(real, &found) != 0 || !S_ISREG(found.st_mode)) {
    lua_pushfstring(L, "'%s' is not a regular file (demon --safe reads no FIFO, device or "
                       "folder)", file);
    return 0;
  }
  int fd = open(real, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0 || fstat(fd, &opened) != 0 || opened.st_dev != found.st_dev ||
      opened.st_ino != found.st_ino || !S_ISREG(opened.st_mode)) {
    if (fd >= 0) close(fd);
    lua_pushfstring(L, "'%s' changed while it was opened (demon --safe reads it only as found)",
                    file);
    return 0;
  }
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  ssize_t got;
  do {
    char *space = luaL_prepbuffer(&b);
    while ((got = read(fd, space, LUAL_BUFFERSIZE)) < 0 && errno == EINTR) {}
    if (got > 0) luaL_addsize(&b, (size_t)got);
  } while (got > 0);
  int error = got < 0 ? errno : 0;
  close(fd);
  luaL_pushresult(&b);
  if (error) {
    lua_pop(L, 1);
    lua_pushfstring(L, "cannot read '%s': %s", file, strerror(error));
    return 0;
  }
  return 1;
}

/* A package.searchers entry for Lua files beside the script, loaded as
   text only: NAME as FOLDER/NAME.lua, a.b as FOLDER/a/b.lua.  It reads
   neither package.path nor package.searchpath, which the script may
   change.  Upvalue 1: the script's folder, or nil when there is no
   script file (-e, standard input). */
static int beside_searcher(lua_State *L) {
  const char *name = luaL_checkstring(L, 1);
  if (lua_isnil(L, lua_upvalueindex(1))) {
    lua_pushliteral(L, "no Lua file is looked for: demon --safe runs no script file here, so "
                       "require finds only the modules built into demon");
    return 1;
  }
  const char *folder = lua_tostring(L, lua_upvalueindex(1));
  if (!plain_module_name(name)) {
    lua_pushliteral(L, "demon --safe looks beside the script only for names of letters, "
                       "digits and _ (dots for subfolders)");
    return 1;
  }
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  luaL_addstring(&b, folder);
  luaL_addchar(&b, '/');
  for (const char *c = name; *c; c++) luaL_addchar(&b, *c == '.' ? '/' : *c);
  luaL_addstring(&b, ".lua");
  luaL_pushresult(&b);
  const char *file = lua_tostring(L, -1);
  if (!read_beside(L, folder, file)) return 1;
  size_t len;
  const char *text = lua_tolstring(L, -1, &len);
  if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) text += 3, len -= 3;  /* a BOM */
  if (len > 0 && text[0] == '#')                 /* a first line "#!...": skipped, as lua does */
    while (len > 0 && *text != '\n') text++, len--;
  lua_pushfstring(L, "@%s", file);
  int status = luaL_loadbufferx(L, text, len, lua_tostring(L, -1), "t");
  if (status != LUA_OK)          /* a file the script may run anyway: its own error */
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

/* package.searchers = { the preload searcher, beside_searcher }; no
   package.loadlib or package.searchpath (it would tell which files
   exist anywhere), and package.path and package.cpath empty, since
   nothing reads them. */
static void restrict_require(lua_State *L, const char *script) {
  lua_getglobal(L, "package");
  int package = lua_gettop(L);
  lua_getfield(L, package, "searchers");
  lua_createtable(L, 2, 0);
  lua_rawgeti(L, -2, 1);                        /* package.preload: the built-in modules */
  lua_rawseti(L, -2, 1);
  push_folder(L, script);
  lua_pushcclosure(L, beside_searcher, 1);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, package, "searchers");
  lua_pop(L, 1);
  lua_pushnil(L);
  lua_setfield(L, package, "loadlib");
  lua_pushnil(L);
  lua_setfield(L, package, "searchpath");
  lua_pushliteral(L, "");
  lua_setfield(L, package, "path");
  lua_pushliteral(L, "");
  lua_setfield(L, package, "cpath");
  lua_pop(L, 1);
}

void demon_sandbox(lua_State *L, const char *script) {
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
  restrict_require(L, script);
  lua_pushboolean(L, 1);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &sandbox_key);
}
