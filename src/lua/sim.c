/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** sim.c — the demon.sim userdata: its metatable, life cycle and name.
**
** A sim is a box holding a dm_sim pointer.  The engine's memory goes back
** when the box is collected, closed (a `local sim <close>` going out of
** scope) or closed explicitly with sim:close(); a closed sim refuses every
** method but close and tostring.
*/
#include <stdio.h>
#include <string.h>
#include "internal.h"

dl_box *dl_newbox(lua_State *L) {
  dl_box *box = lua_newuserdatauv(L, sizeof *box, 0);
  box->sim = NULL;
  luaL_setmetatable(L, DEMON_SIM);
  return box;
}

/* The name the running method was called by, for messages. */
static const char *method_name(lua_State *L) {
  lua_Debug ar;
  if (lua_getstack(L, 0, &ar) && lua_getinfo(L, "n", &ar) && ar.name) return ar.name;
  return "?";
}

static dl_box *check_box(lua_State *L, int i) {
  dl_box *box = luaL_testudata(L, i, DEMON_SIM);
  if (box == NULL)
    luaL_error(L, "sim:%s: expected a demon.sim as self, got %s (call methods with a colon: "
                  "sim:%s{...})", method_name(L), luaL_typename(L, i), method_name(L));
  return box;
}

dm_sim *check_sim(lua_State *L, int i) {
  dl_box *box = check_box(L, i);
  if (box->sim == NULL) luaL_error(L, "sim:%s: attempt to use a closed demon.sim", method_name(L));
  return box->sim;
}

dm_sim *demon_tosim(lua_State *L, int i) {
  dl_box *box = luaL_testudata(L, i, DEMON_SIM);
  return box ? box->sim : NULL;
}

/* The collector sees only the small box: a step of collection as large
   as the engine's memory, so that sims made in a loop and dropped are
   freed in time. */
void dl_account(lua_State *L, const dm_sim *s) {
  size_t kb = dm_bytes_per_particle(s) * (size_t)dm_count(s) / 1024;
  lua_gc(L, LUA_GCSTEP, kb > 0x7fffffff ? 0x7fffffff : (int)kb);
}

/* Does msg start with "word:" (or "word[", "word.": a part of it)?  Then
   the engine has named the thing. */
static int starts_with(const char *msg, const char *word, size_t n) {
  return n > 0 && strncmp(msg, word, n) == 0 && (msg[n] == ':' || msg[n] == '[' || msg[n] == '.');
}

int dl_engine_error(lua_State *L, const dl_place *p, const char *msg, dm_status st) {
  const char *why = st == DM_ENOMEM ? dl_memory_why(L) : NULL;
  if (why) return dl_error(L, p, "%s", why);       /* the memory limit, not the machine */
  if (msg == NULL || msg[0] == '\0') msg = dm_status_string(st);
  const char *method = strpbrk(p->fn, ":.");
  method = method ? method + 1 : p->fn;
  if (starts_with(msg, method, strlen(method))) {   /* "add: ..." from sim:add */
    msg += strlen(method) + 1;
    while (*msg == ' ') msg++;
  }
  if (starts_with(msg, p->path, strlen(p->path))) {
    dl_place top = dl_place_of(p->fn);    /* "separators: ..." names the key */
    return dl_error(L, &top, "%s", msg);
  }
  return dl_error(L, p, "%s", msg);
}

/* __gc, __close and sim:close: free the engine's memory, once. */
static int sim_close(lua_State *L) {
  dl_box *box = check_box(L, 1);
  if (box->sim) {
    dm_fields_attach(box->sim, NULL);   /* the fields live on, detached */
    dm_free(box->sim);
    box->sim = NULL;
  }
  return 0;
}

/* A length to four figures, never in exponent form for a box size. */
static const char *length(char buf[32], double x) {
  snprintf(buf, 32, x >= 1e4 && x < 1e15 ? "%.0f" : "%.4g", x);
  return buf;
}

/* "demon.sim: N=1000, 2 species, box 228.8 x 228.8, t=12.5" */
static int sim_tostring(lua_State *L) {
  dl_box *box = check_box(L, 1);
  if (box->sim == NULL) {
    lua_pushliteral(L, "demon.sim (closed)");
    return 1;
  }
  char buf[160], wb[32], hb[32];
  double w, h;
  dm_box(box->sim, &w, &h);
  snprintf(buf, sizeof buf, "demon.sim: N=%ld, %d species, box %s x %s, t=%.6g",
           dm_count(box->sim), dm_nspecies(box->sim), length(wb, w), length(hb, h),
           dm_time(box->sim));
  lua_pushstring(L, buf);
  return 1;
}

static const luaL_Reg sim_methods[] = {
  {"run", dl_run},
  {"count", dl_count},
  {"box", dl_box_size},
  {"time", dl_time},
  {"cell_size", dl_cell_size},
  {"collisions", dl_collisions},
  {"per_particle", dl_per_particle},
  {"events", dl_events},
  {"counts", dl_counts},
  {"asymmetry", dl_asymmetry},
  {"energy", dl_energy},
  {"momentum", dl_momentum},
  {"temperature", dl_temperature},
  {"overlaps", dl_overlaps},
  {"particles", dl_particles},
  {"totals", dl_totals},
  {"species", dl_species_list},
  {"walls", dl_walls_get},
  {"plate", dl_plate},
  {"separators", dl_separators_get},
  {"restitution", dl_restitution_get},
  {"roughness", dl_roughness_get},
  {"rotational_temperature", dl_spin_temperature},
  {"rotational_energy", dl_rotational_energy},
  {"tc", dl_tc},
  {"mean_free_time", dl_mean_free_time},
  {"advised_tc", dl_advised_tc},
  {"gravity", dl_gravity},
  {"drag", dl_drag},
  {"potential_energy", dl_potential_energy},
  {"fields", dl_fields_new},
  {"flux", dl_flux},
  {"flux_reset", dl_flux_reset},
  {"flux_joint", dl_flux_joint},
  {"gate_crossings", dl_gate_crossings},
  {"partial_pressure", dl_partial_pressure},
  {"compartment_of", dl_compartment_of},
  {"add", dl_add},
  {"remove", dl_remove},
  {"set", dl_set},
  {"perturb", dl_perturb},
  {"save", dl_save},
  {"copy", dl_copy},
  {"close", sim_close},
  {NULL, NULL}
};

static const luaL_Reg sim_metamethods[] = {
  {"__gc", sim_close},
  {"__close", sim_close},
  {"__tostring", sim_tostring},
  {NULL, NULL}
};

/* As Lua's own io library makes its files' (liolib's createmeta): the
   metamethods, and the methods as __index.  Made once per state. */
void dl_newclass(lua_State *L, const char *name, const luaL_Reg *methods,
                 const luaL_Reg *metamethods) {
  if (luaL_newmetatable(L, name)) {
    luaL_setfuncs(L, metamethods, 0);
    if (methods) {
      lua_newtable(L);
      luaL_setfuncs(L, methods, 0);
      lua_setfield(L, -2, "__index");
    }
  }
  lua_pop(L, 1);
}

void dl_createmeta(lua_State *L) { dl_newclass(L, DEMON_SIM, sim_methods, sim_metamethods); }
