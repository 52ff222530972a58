/*
** checkpoint.c — sim:save(path) and demon.load(path): the complete state
** in a file, so that a loaded sim continues bit for bit as if it had
** never stopped (the engine's dm_save / dm_load).
*/
#include <string.h>
#include "internal.h"

static const char *check_path(lua_State *L, int idx, const char *fn) {
  dl_place p = dl_place_of(fn);
  size_t len;
  if (lua_type(L, idx) != LUA_TSTRING) dl_expected(L, &p, idx, "a file name (a string)");
  const char *path = lua_tolstring(L, idx, &len);
  if (len == 0 || strlen(path) != len) dl_error(L, &p, "expected a file name, got an empty or odd string");
  return path;
}

int dl_save(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  const char *path = check_path(L, 2, "sim:save");
  char err[DM_ERR_MAX] = "";
  dm_status st = dm_save(s, path, err, sizeof err);
  if (st != DM_OK) {
    dl_place p = dl_place_of("sim:save");
    return dl_engine_error(L, &p, err, st);
  }
  return 0;
}

int dl_load(lua_State *L) {
  const char *path = check_path(L, 1, "demon.load");
  dl_box *box = dl_newbox(L);
  char err[DM_ERR_MAX] = "";
  box->sim = dm_load(path, err, sizeof err);
  if (box->sim == NULL) {
    dl_place p = dl_place_of("demon.load");
    return dl_engine_error(L, &p, err, DM_EIO);
  }
  dl_account(L, box->sim);
  return 1;
}
