/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** fields.c — coarse-grained fields and the flux function, in Lua.
**
**   local f = sim:fields{ nx = 40, ny = 40 }   -- attached: collisions feed it
**   f:sample()  /  f:sample{ mirror = true }  -- one snapshot
**   f:grid{ species = "heavy" }               -- every bin, as arrays
**   sim:flux{ compartment = 1, species = "heavy" }
**
** A fields userdata keeps its sim alive (its user value) and is detached
** from it when collected or closed.  The arrays cross to Lua in bulk, one
** table per quantity, row-major from the bottom-left bin.
*/
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define DEMON_FIELDS "demon.fields"

typedef struct {
  dm_fields *f;              /* NULL once closed */
} fields_box;

static fields_box *check_fields(lua_State *L, int i) {
  fields_box *b = luaL_checkudata(L, i, DEMON_FIELDS);
  if (!b->f) luaL_error(L, "attempt to use a closed demon.fields");
  return b;
}

/* The sim a fields userdata belongs to (its user value), open, or raise. */
static dm_sim *owner(lua_State *L, int i) {
  lua_getiuservalue(L, i, 1);
  dm_sim *s = demon_tosim(L, -1);
  lua_pop(L, 1);
  if (!s) luaL_error(L, "the simulation of this demon.fields is closed");
  return s;
}

static int fields_close(lua_State *L) {
  fields_box *b = luaL_checkudata(L, 1, DEMON_FIELDS);
  if (!b->f) return 0;
  lua_getiuservalue(L, 1, 1);
  dm_sim *s = demon_tosim(L, -1);
  if (s && dm_fields_attached(s) == b->f) dm_fields_attach(s, NULL);
  dm_fields_free(b->f);
  b->f = NULL;
  return 0;
}

static const char *const new_keys[] = {"nx", "ny", "attach", NULL};

/* sim:fields{ nx =, ny =, attach = true } */
int dl_fields_new(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:fields");
  dl_checktable(L, 2, &p, "a table like { nx = 40, ny = 40 }");
  dl_checkkeys(L, 2, &p, new_keys);
  int nx = (int)dl_optinteger(L, 2, "nx", &p, 1, 4096, 20);
  int ny = (int)dl_optinteger(L, 2, "ny", &p, 1, 4096, 20);
  int attach = 1;
  if (dl_field(L, 2, "attach") != LUA_TNIL) {
    dl_place q = dl_key(&p, "attach");
    if (!lua_isboolean(L, -1)) return dl_expected(L, &q, -1, "true or false");
    attach = lua_toboolean(L, -1);
  }
  lua_pop(L, 1);
  fields_box *b = lua_newuserdatauv(L, sizeof *b, 1);
  b->f = NULL;
  luaL_setmetatable(L, DEMON_FIELDS);
  lua_pushvalue(L, 1);
  lua_setiuservalue(L, -2, 1);
  if (!(b->f = dm_fields_new(s, nx, ny))) {
    const char *why = dl_memory_why(L);               /* the memory limit */
    return dl_error(L, &p, "%s", why ? why : "out of memory");
  }
  if (attach) dm_fields_attach(s, b->f);
  return 1;
}

static int fields_sample(lua_State *L) {
  fields_box *b = check_fields(L, 1);
  dm_sim *s = owner(L, 1);
  int mirror = 0;
  if (!lua_isnoneornil(L, 2)) {
    dl_place p = dl_place_of("fields:sample");
    static const char *const keys[] = {"mirror", NULL};
    dl_checktable(L, 2, &p, "a table like { mirror = true }");
    dl_checkkeys(L, 2, &p, keys);
    dl_field(L, 2, "mirror");
    mirror = lua_toboolean(L, -1);
    lua_pop(L, 1);
  }
  dm_fields_sample(b->f, s, mirror);
  return 0;
}

static int fields_mirror(lua_State *L) {
  fields_box *b = check_fields(L, 1);
  luaL_checktype(L, 2, LUA_TBOOLEAN);
  dm_fields_set_mirror(b->f, lua_toboolean(L, 2));
  return 0;
}

static int fields_attach(lua_State *L) {
  fields_box *b = check_fields(L, 1);
  dm_fields_attach(owner(L, 1), b->f);
  return 0;
}

static int fields_detach(lua_State *L) {
  fields_box *b = check_fields(L, 1);
  dm_sim *s = owner(L, 1);
  if (dm_fields_attached(s) == b->f) dm_fields_attach(s, NULL);
  return 0;
}

static int fields_reset(lua_State *L) {
  dm_fields_reset(check_fields(L, 1)->f);
  return 0;
}

static int fields_size(lua_State *L) {
  int nx, ny;
  long samples;
  dm_fields_size(check_fields(L, 1)->f, &nx, &ny, &samples);
  lua_pushinteger(L, nx);
  lua_pushinteger(L, ny);
  lua_pushinteger(L, samples);
  return 3;
}

/* The quantities of a bin, in the order of the grid's arrays. */
static const char *const quantities[] = {
  "number", "packing", "T", "Tx", "Ty", "Pkin_xx", "Pkin_yy", "Pkin_xy",
  "Pcoll_xx", "Pcoll_yy", "Pcoll_xy", NULL};

static void bin_values(const dm_field_bin *b, double v[11]) {
  double w[11] = {b->number, b->packing, b->T, b->Tx, b->Ty,
                  b->kinetic[0][0], b->kinetic[1][1], b->kinetic[0][1],
                  b->collisional[0][0], b->collisional[1][1], b->collisional[0][1]};
  memcpy(v, w, sizeof w);
}

/* f:grid{ species = } -> { nx =, ny =, samples =, number = {...}, ... } */
static int fields_grid(lua_State *L) {
  fields_box *b = check_fields(L, 1);
  dm_sim *s = owner(L, 1);
  dl_place p = dl_place_of("fields:grid");
  int k = -1;
  if (!lua_isnoneornil(L, 2)) {
    static const char *const keys[] = {"species", NULL};
    dl_checktable(L, 2, &p, "a table like { species = \"heavy\" }");
    dl_checkkeys(L, 2, &p, keys);
    k = dl_optspecies(L, 2, "species", &p, s);
  }
  int nx, ny;
  long samples;
  dm_fields_size(b->f, &nx, &ny, &samples);
  lua_createtable(L, 0, 14);
  dl_setcount(L, "nx", (uint64_t)nx);
  dl_setcount(L, "ny", (uint64_t)ny);
  dl_setcount(L, "samples", (uint64_t)samples);
  int out = lua_gettop(L);
  for (int q = 0; quantities[q]; q++) lua_createtable(L, nx * ny, 0);
  for (int iy = 0; iy < ny; iy++)
    for (int ix = 0; ix < nx; ix++) {
      dm_field_bin bin;
      double v[11];
      dm_fields_bin(b->f, s, ix, iy, k, &bin);
      bin_values(&bin, v);
      for (int q = 0; quantities[q]; q++) {
        lua_pushnumber(L, v[q]);
        lua_rawseti(L, out + 1 + q, (lua_Integer)iy * nx + ix + 1);
      }
    }
  for (int q = 10; q >= 0; q--) lua_setfield(L, out, quantities[q]);
  return 1;
}

static const luaL_Reg fields_methods[] = {
  {"sample", fields_sample}, {"mirror", fields_mirror}, {"attach", fields_attach},
  {"detach", fields_detach}, {"reset", fields_reset},   {"size", fields_size},
  {"grid", fields_grid},     {"close", fields_close},   {NULL, NULL}};

static const luaL_Reg fields_metamethods[] = {
  {"__gc", fields_close}, {"__close", fields_close}, {NULL, NULL}};

void dl_fields_createmeta(lua_State *L) {
  dl_newclass(L, DEMON_FIELDS, fields_methods, fields_metamethods);
}

/* ** The flux function ***************************************************** */

/* sim:flux{ compartment = 1, species = } -> { time = {...}, out = {...} },
   index n + 1 for population n = 0 .. N. */
int dl_flux(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:flux");
  static const char *const keys[] = {"compartment", "species", NULL};
  if (lua_isnoneornil(L, 2)) lua_newtable(L);
  else dl_checktable(L, 2, &p, "a table like { compartment = 1 }");
  lua_settop(L, 2);
  dl_checkkeys(L, 2, &p, keys);
  int c = dl_optcompartment(L, 2, "compartment", &p, s);
  int k = dl_optspecies(L, 2, "species", &p, s);
  if (c < 0) c = 0;
  long m = dm_flux_nmax(s);
  if (m < 0) return dl_error(L, &p, "the flux is not tallied: set flux = true first");
  double *t = malloc((size_t)(m + 1) * 2 * sizeof *t);
  if (!t) return luaL_error(L, "sim:flux: out of memory");
  dm_flux_get(s, c, k, t, t + m + 1);
  lua_createtable(L, 0, 2);
  for (int which = 0; which < 2; which++) {
    lua_createtable(L, (int)(m + 1), 0);
    for (long n = 0; n <= m; n++) {
      lua_pushnumber(L, t[which * (m + 1) + n]);
      lua_rawseti(L, -2, n + 1);
    }
    lua_setfield(L, -2, which ? "out" : "time");
  }
  free(t);
  return 1;
}

int dl_flux_reset(lua_State *L) {
  dm_flux_reset(check_sim(L, 1));
  return 0;
}
