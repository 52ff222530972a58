/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** tallies.c — the tallies per compartment and species, in Lua.
**
**   sim:flux_joint{ compartment = 1 }     -- time and departures by (n1, n2)
**   sim:gate_crossings{ compartment = 1, species = "heavy" }  --> left, right
**   sim:partial_pressure{ compartment = 1, species = "heavy" }
**
** The engine keeps them (gates.c); here they are read and handed over as
** plain tables.  A compartment or species left out means all of them,
** summed.
*/
#include <stdlib.h>
#include <string.h>
#include "internal.h"

/* The argument table of `what` at stack index 2 (nil: empty), its keys
   checked; *c and *k the compartment and species given (-1: not given). */
static void read_where(lua_State *L, const dl_place *p, const dm_sim *s, int *c, int *k) {
  static const char *const keys[] = {"compartment", "species", NULL};
  if (lua_isnoneornil(L, 2)) lua_newtable(L);
  else dl_checktable(L, 2, p, "a table like { compartment = 1, species = \"heavy\" }");
  lua_settop(L, 2);
  dl_checkkeys(L, 2, p, keys);
  *c = dl_optcompartment(L, 2, "compartment", p, s);
  *k = dl_optspecies(L, 2, "species", p, s);
}

/* Does q (-1: any) take in i? */
static int takes(int q, int i) { return q < 0 || q == i; }

/* ** The joint flux tallies ************************************************ */

static void push_column(lua_State *L, const char *name, const double *v, size_t n) {
  lua_createtable(L, (int)n, 0);
  for (size_t i = 0; i < n; i++) {
    lua_pushnumber(L, v[i]);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  lua_setfield(L, -2, name);
}

/* The states of a joint table with a time or a departure, in order of
   (n1, n2), as parallel columns. */
static void push_joint(lua_State *L, const double *time, const double *out, long n1, long n2) {
  size_t m = (size_t)(n1 + 1) * (size_t)(n2 + 1), used = 0;
  double *col = malloc(5 * m * sizeof *col);
  if (!col) luaL_error(L, "sim:flux_joint: out of memory");
  for (size_t q = 0; q < m; q++) {
    if (time[q] == 0 && out[q] == 0 && out[m + q] == 0) continue;
    col[used] = (double)(q / (size_t)(n2 + 1));
    col[m + used] = (double)(q % (size_t)(n2 + 1));
    col[2 * m + used] = time[q];
    col[3 * m + used] = out[q];
    col[4 * m + used] = out[m + q];
    used++;
  }
  static const char *const names[] = {"n1", "n2", "time", "out1", "out2"};
  for (int j = 0; j < 5; j++) push_column(L, names[j], col + j * m, used);
  free(col);
}

/* sim:flux_joint{ compartment = } -> { n1, n2, time, out1, out2, species, N1, N2 } */
int dl_flux_joint(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:flux_joint");
  int c, k;
  read_where(L, &p, s, &c, &k);
  if (k >= 0) return dl_error(L, &p, "species: the joint tallies hold both species at once");
  if (c < 0) c = 0;
  long n1, n2;
  if (!dm_flux_joint(s, &n1, &n2)) {
    if (dm_flux_nmax(s) < 0) return dl_error(L, &p, "the flux is not tallied: set flux = true first");
    return dl_error(L, &p, "the joint tallies are kept for one or two species only (there are %d)",
                    dm_nspecies(s));
  }
  size_t m = (size_t)(n1 + 1) * (size_t)(n2 + 1);
  double *t = malloc(3 * m * sizeof *t);
  if (!t) return luaL_error(L, "sim:flux_joint: out of memory");
  dm_flux_joint_get(s, c, t, t + m);
  lua_createtable(L, 0, 8);
  push_joint(L, t, t + m, n1, n2);
  free(t);
  lua_createtable(L, 2, 0);
  for (int j = 0; j < dm_nspecies(s); j++) {
    lua_pushstring(L, dm_species_get(s, j)->name);
    lua_rawseti(L, -2, j + 1);
  }
  lua_setfield(L, -2, "species");
  dl_setcount(L, "N1", (uint64_t)n1);
  dl_setcount(L, "N2", (uint64_t)n2);
  return 1;
}

/* ** Crossings and pressure per compartment and species ******************* */

/* sim:gate_crossings{ compartment =, species = } -> left, right */
int dl_gate_crossings(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:gate_crossings");
  int c, k;
  read_where(L, &p, s, &c, &k);
  uint64_t left = 0, right = 0;
  for (int ci = 0; ci < dm_ncompartments(s); ci++)
    for (int ki = 0; ki < dm_nspecies(s); ki++) {
      if (!takes(c, ci) || !takes(k, ki)) continue;
      uint64_t l, r;
      dm_gate_crossings(s, ci, ki, &l, &r);
      left += l;
      right += r;
    }
  lua_pushinteger(L, (lua_Integer)left);
  lua_pushinteger(L, (lua_Integer)right);
  return 2;
}

/* sim:partial_pressure{ compartment =, species = }
   -> { kinetic_integral = tensor, virial = tensor } */
int dl_partial_pressure(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:partial_pressure");
  int c, k;
  read_where(L, &p, s, &c, &k);
  double kin[2][2] = {{0, 0}, {0, 0}}, vir[2][2] = {{0, 0}, {0, 0}};
  for (int ci = 0; ci < dm_ncompartments(s); ci++)
    for (int ki = 0; ki < dm_nspecies(s); ki++) {
      if (!takes(c, ci) || !takes(k, ki)) continue;
      double a[2][2], b[2][2];
      dm_partial_pressure(s, ci, ki, a, b);
      for (int u = 0; u < 2; u++)
        for (int v = 0; v < 2; v++) {
          kin[u][v] += a[u][v];
          vir[u][v] += b[u][v];
        }
    }
  lua_createtable(L, 0, 2);
  dl_settensor(L, "kinetic_integral", kin);
  dl_settensor(L, "virial", vir);
  return 1;
}
