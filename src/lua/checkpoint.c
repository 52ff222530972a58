/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** checkpoint.c — sim:save(path) and demon.load(path): the complete state
** in a file, so that a loaded sim continues bit for bit as if it had
** never stopped (the engine's dm_save / dm_load).  The run record of
** sim:run{ checkpoint = ..., resume = true } is the engine's too
** (src/engine/record.c, used by dm_drive).
*/
#include <string.h>
#include "internal.h"

void dl_refuse_in_sandbox(lua_State *L, const char *fn) {
  if (demon_sandboxed(L))
    luaL_error(L, "%s: not allowed under demon --safe (a shared script may not read or write "
                  "files)", fn);
}

const char *dl_check_path(lua_State *L, int idx, const dl_place *p) {
  size_t len;
  if (lua_type(L, idx) != LUA_TSTRING) dl_expected(L, p, idx, "a file name (a string)");
  const char *path = lua_tolstring(L, idx, &len);
  if (len == 0 || strlen(path) != len)
    dl_error(L, p, "expected a file name, got an empty string or one with a zero byte");
  return path;
}

int dl_save(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_refuse_in_sandbox(L, "sim:save");
  dl_place p = dl_place_of("sim:save");
  const char *path = dl_check_path(L, 2, &p);
  char err[DM_ERR_MAX] = "";
  dm_status st = dm_save(s, path, err, sizeof err);
  if (st != DM_OK) return dl_engine_error(L, &p, err, st);
  return 0;
}

int dl_load(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.load");
  dl_place p = dl_place_of("demon.load");
  const char *path = dl_check_path(L, 1, &p);
  dl_box *box = dl_newbox(L);
  char err[DM_ERR_MAX] = "";
  box->sim = dm_load(path, err, sizeof err);
  if (box->sim == NULL) return dl_engine_error(L, &p, err, DM_EFORMAT);
  dl_account(L, box->sim);
  return 1;
}

/* sim:copy(): a new sim in the same state, continuing bit for bit as
   this one does; allowed under --safe (no file is touched). */
int dl_copy(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:copy");
  if (lua_gettop(L) > 1) dl_error(L, &p, "expected no argument (sim:copy())");
  dl_box *box = dl_newbox(L);
  char err[DM_ERR_MAX] = "";
  box->sim = dm_copy(s, err, sizeof err);
  if (box->sim == NULL) return dl_engine_error(L, &p, err, DM_ENOMEM);
  dl_account(L, box->sim);
  return 1;
}
