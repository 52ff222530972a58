/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** query.c — the methods that read a sim; none of them changes it.
**
** Results come back in the words of the Lua API: species by name,
** compartments numbered from 1, separators in fractions of the box, and
** arrays built in one go.
*/
#include <string.h>
#include "internal.h"

/* ** Totals ************************************************************* */

int dl_count(lua_State *L) {
  lua_pushinteger(L, dm_count(check_sim(L, 1)));
  return 1;
}

int dl_box_size(lua_State *L) {
  double w, h;
  dm_box(check_sim(L, 1), &w, &h);
  lua_pushnumber(L, w);
  lua_pushnumber(L, h);
  return 2;
}

int dl_time(lua_State *L) {
  lua_pushnumber(L, dm_time(check_sim(L, 1)));
  return 1;
}

int dl_cell_size(lua_State *L) {
  lua_pushnumber(L, dm_cell_size(check_sim(L, 1)));
  return 1;
}

int dl_collisions(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)dm_totals_get(check_sim(L, 1))->collisions);
  return 1;
}

int dl_per_particle(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  lua_pushnumber(L, dm_per_particle(dm_totals_get(s)->collisions, dm_count(s)));
  return 1;
}

int dl_events(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)dm_totals_get(check_sim(L, 1))->events);
  return 1;
}

void dl_setnumber(lua_State *L, const char *key, double x) {
  lua_pushnumber(L, x);
  lua_setfield(L, -2, key);
}

void dl_setcount(lua_State *L, const char *key, uint64_t n) {
  lua_pushinteger(L, (lua_Integer)n);
  lua_setfield(L, -2, key);
}

/* key = { xx =, xy =, yx =, yy = } */
void dl_settensor(lua_State *L, const char *key, const double t[2][2]) {
  lua_createtable(L, 0, 4);
  dl_setnumber(L, "xx", t[0][0]);
  dl_setnumber(L, "xy", t[0][1]);
  dl_setnumber(L, "yx", t[1][0]);
  dl_setnumber(L, "yy", t[1][1]);
  lua_setfield(L, -2, key);
}

/* Per separator, in the engine's order (by x):
   { faces = { left =, right = }, tips = { bottom =, top = }, impulse = { x =, y = } } */
static void push_separator_stats(lua_State *L, const dm_sim *s) {
  int n = dm_nseparators(s);
  lua_createtable(L, n, 0);
  for (int k = 0; k < n; k++) {
    uint64_t faces[2], tips[2];
    double impulse[2];
    dm_separator_stats(s, k, faces, tips, impulse);
    lua_createtable(L, 0, 3);
    lua_createtable(L, 0, 2);
    dl_setcount(L, "left", faces[0]);
    dl_setcount(L, "right", faces[1]);
    lua_setfield(L, -2, "faces");
    lua_createtable(L, 0, 2);
    dl_setcount(L, "bottom", tips[0]);
    dl_setcount(L, "top", tips[1]);
    lua_setfield(L, -2, "tips");
    lua_createtable(L, 0, 2);
    dl_setnumber(L, "x", impulse[0]);
    dl_setnumber(L, "y", impulse[1]);
    lua_setfield(L, -2, "impulse");
    lua_rawseti(L, -2, k + 1);
  }
}

int dl_totals(lua_State *L) {
  static const char *const hit_names[DM_NHITS] = {"left", "right", "bottom", "top", "face", "tip"};
  dm_sim *s = check_sim(L, 1);
  const dm_totals *t = dm_totals_get(s);
  lua_createtable(L, 0, 16);
  dl_setnumber(L, "time", t->time);
  dl_setcount(L, "events", t->events);
  dl_setcount(L, "collisions", t->collisions);
  dl_setcount(L, "cell_crossings", t->cell_crossings);
  dl_setcount(L, "stale", t->stale);
  dl_setcount(L, "gate_crossings", t->gate_crossings);
  lua_createtable(L, 0, DM_NHITS);
  for (int k = 0; k < DM_NHITS; k++) dl_setcount(L, hit_names[k], t->hits[k]);
  lua_setfield(L, -2, "hits");
  dl_setnumber(L, "energy_in", t->energy_in);
  dl_setnumber(L, "energy_lost", t->energy_lost);
  dl_setnumber(L, "energy_drag", t->energy_drag);
  lua_createtable(L, 0, DM_NSIDES);
  for (int side = 0; side < DM_NSIDES; side++) {
    lua_createtable(L, 0, 2);
    dl_setnumber(L, "x", t->wall_impulse[side][0]);
    dl_setnumber(L, "y", t->wall_impulse[side][1]);
    lua_setfield(L, -2, dl_side_names[side]);
  }
  lua_setfield(L, -2, "wall_impulse");
  lua_createtable(L, 0, DM_NSIDES);
  for (int side = 0; side < DM_NSIDES; side++) dl_setnumber(L, dl_side_names[side], t->wall_energy[side]);
  lua_setfield(L, -2, "wall_energy");
  dl_settensor(L, "virial", t->virial);
  dl_settensor(L, "kinetic_integral", t->kinetic_integral);
  push_separator_stats(L, s);
  lua_setfield(L, -2, "separators");
  return 1;
}

/* ** Where the particles are ******************************************** */

int dl_counts(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int nc = dm_ncompartments(s), ns = dm_nspecies(s);
  long *counts = lua_newuserdatauv(L, (size_t)nc * (size_t)ns * sizeof *counts, 0);
  dm_counts(s, counts);
  lua_createtable(L, nc, 0);
  for (int c = 0; c < nc; c++) {
    long total = 0;
    lua_createtable(L, 0, ns + 1);
    for (int k = 0; k < ns; k++) {
      total += counts[c * ns + k];
      lua_pushinteger(L, counts[c * ns + k]);
      lua_setfield(L, -2, dm_species_get(s, k)->name);
    }
    lua_pushinteger(L, total);
    lua_setfield(L, -2, "total");
    lua_rawseti(L, -2, c + 1);
  }
  return 1;
}

/* eps = (N - 2 N_left) / (2 N), all and by species (dm_asymmetry). */
/* The engine says when there is no asymmetry to give (DM_EINVAL: not two
   compartments); the binding only puts that in words. */
static int no_asymmetry(lua_State *L, const dm_sim *s) {
  int nc = dm_ncompartments(s);
  dl_place p = dl_place_of("sim:asymmetry");
  return dl_error(L, &p, "needs exactly 2 compartments (one separator, or one wall with "
                         "windows), but there %s %d", nc == 1 ? "is" : "are", nc);
}

int dl_asymmetry(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int ns = dm_nspecies(s);
  double eps;
  if (dm_asymmetry(s, -1, &eps) != DM_OK) return no_asymmetry(L, s);
  lua_pushnumber(L, eps);
  lua_createtable(L, 0, ns);
  for (int k = 0; k < ns; k++) {
    if (dm_asymmetry(s, k, &eps) != DM_OK) return no_asymmetry(L, s);
    lua_pushnumber(L, eps);
    lua_setfield(L, -2, dm_species_get(s, k)->name);
  }
  return 2;
}

int dl_compartment_of(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place fn = dl_place_of("sim:compartment_of"), p = dl_key(&fn, "x");
  double x = dl_number(L, 2, &p, DL_UNIT), w, h;
  dm_box(s, &w, &h);
  lua_pushinteger(L, dm_compartment_of(s, x * w) + 1);
  return 1;
}

/* ** Energies and temperatures ****************************************** */

int dl_energy(lua_State *L) {
  lua_pushnumber(L, dm_kinetic_energy(check_sim(L, 1)));
  return 1;
}

int dl_momentum(lua_State *L) {
  double px, py;
  dm_momentum(check_sim(L, 1), &px, &py);
  lua_pushnumber(L, px);
  lua_pushnumber(L, py);
  return 2;
}

/* The optional { species =, compartment = } at 2: -1 for all. */
static void read_which(lua_State *L, dm_sim *s, const char *fn, int *species, int *compartment) {
  static const char *const keys[] = {"species", "compartment", NULL};
  dl_place p = dl_place_of(fn);
  *species = *compartment = -1;
  if (lua_isnoneornil(L, 2)) return;
  dl_checktable(L, 2, &p, "a table like { species = 'a', compartment = 1 }, or nothing");
  dl_checkkeys(L, 2, &p, keys);
  *species = dl_optspecies(L, 2, "species", &p, s);
  *compartment = dl_optcompartment(L, 2, "compartment", &p, s);
}

int dl_temperature(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int species, compartment;
  read_which(L, s, "sim:temperature", &species, &compartment);
  double T, Tx, Ty;
  long n = dm_temperature(s, species, compartment, &T, &Tx, &Ty);
  lua_pushnumber(L, T);
  lua_pushnumber(L, Tx);
  lua_pushnumber(L, Ty);
  lua_pushinteger(L, n);
  return 4;
}

/* sim:rotational_temperature{ species =, compartment = }: <I omega^2>, n;
   and sim:rotational_energy(): sum I omega^2 / 2. */
int dl_spin_temperature(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int species, compartment;
  read_which(L, s, "sim:rotational_temperature", &species, &compartment);
  double T;
  long n = dm_rotational_temperature(s, species, compartment, &T);
  lua_pushnumber(L, T);
  lua_pushinteger(L, n);
  return 2;
}

int dl_rotational_energy(lua_State *L) {
  lua_pushnumber(L, dm_rotational_energy(check_sim(L, 1)));
  return 1;
}

int dl_overlaps(lua_State *L) {
  lua_pushinteger(L, dm_overlaps(check_sim(L, 1)));
  return 1;
}

/* ** Particles ********************************************************** */

/* { x =, y =, vx =, vy =, species = names, compartment = numbers }, each
   an array of N: the five arrays are filled in one pass. */
int dl_particles(lua_State *L) {
  static const char *const fields[] = {"x", "y", "vx", "vy", "species", "compartment", "omega"};
  dm_sim *s = check_sim(L, 1);
  long n = dm_count(s);
  if (n > 0x7fffffff) return luaL_error(L, "sim:particles: too many particles for Lua tables");
  int ns = dm_nspecies(s);
  lua_createtable(L, ns, 0);              /* the species names, pushed once */
  int names = lua_gettop(L);
  for (int k = 0; k < ns; k++) {
    lua_pushstring(L, dm_species_get(s, k)->name);
    lua_rawseti(L, names, k + 1);
  }
  int first = lua_gettop(L) + 1;
  for (int f = 0; f < 7; f++) lua_createtable(L, (int)n, 0);
  for (long i = 0; i < n; i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    lua_pushnumber(L, x);
    lua_rawseti(L, first, i + 1);
    lua_pushnumber(L, y);
    lua_rawseti(L, first + 1, i + 1);
    lua_pushnumber(L, vx);
    lua_rawseti(L, first + 2, i + 1);
    lua_pushnumber(L, vy);
    lua_rawseti(L, first + 3, i + 1);
    lua_rawgeti(L, names, k + 1);
    lua_rawseti(L, first + 4, i + 1);
    lua_pushinteger(L, dm_compartment_of(s, x) + 1);
    lua_rawseti(L, first + 5, i + 1);
    lua_pushnumber(L, dm_spin(s, i));
    lua_rawseti(L, first + 6, i + 1);
  }
  lua_createtable(L, 0, 7);
  for (int f = 6; f >= 0; f--) {
    lua_insert(L, -2);
    lua_setfield(L, -2, fields[f]);
  }
  return 1;
}

/* ** The configuration ************************************************** */

int dl_species_list(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int ns = dm_nspecies(s);
  lua_createtable(L, ns, 0);
  for (int k = 0; k < ns; k++) {
    const dm_species *sp = dm_species_get(s, k);
    lua_createtable(L, 0, 5);
    lua_pushstring(L, sp->name);
    lua_setfield(L, -2, "name");
    dl_setnumber(L, "mass", sp->mass);
    dl_setnumber(L, "diameter", sp->diameter);
    lua_pushinteger(L, sp->count);
    lua_setfield(L, -2, "count");
    dl_setnumber(L, "inertia", sp->inertia);
    lua_rawseti(L, -2, k + 1);
  }
  return 1;
}

/* In the form demon.new takes, so that walls = sim:walls() round-trips. */
int dl_walls_get(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  lua_createtable(L, 0, DM_NSIDES);
  for (int side = 0; side < DM_NSIDES; side++) {
    dm_wall w = dm_wall_get(s, side);
    if (w.kind == DM_WALL_VIBRATING) {
      lua_createtable(L, 0, 1);
      lua_createtable(L, 0, 5);
      dl_setnumber(L, "amplitude", w.amplitude);
      dl_setnumber(L, "frequency", w.frequency);
      dl_setnumber(L, "phase", w.phase);
      dl_setnumber(L, "restitution", 1 - w.loss);
      lua_pushstring(L, w.waveform == DM_WAVE_SAWTOOTH ? "sawtooth" : "sine");
      lua_setfield(L, -2, "waveform");
      lua_setfield(L, -2, "vibrating");
    } else if (w.kind == DM_WALL_SAWTOOTH || w.kind == DM_WALL_THERMAL) {
      lua_createtable(L, 0, 2);
      if (w.kind == DM_WALL_SAWTOOTH) dl_setnumber(L, "sawtooth", w.v0);
      else dl_setnumber(L, "thermal", w.T);
      if (w.grip > 0) dl_setnumber(L, "roughness", w.grip - 1);
    } else {
      lua_pushstring(L, w.kind == DM_WALL_PERIODIC ? "periodic" : "elastic");
    }
    lua_setfield(L, -2, dl_side_names[side]);
  }
  return 1;
}

/* sim:plate(side): where the bottom's or top's surface is now, and its
   velocity (a still side: 0 or L, and 0). */
int dl_plate(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:plate");
  const char *name = lua_type(L, 2) == LUA_TSTRING ? lua_tostring(L, 2) : NULL;
  if (!name || (strcmp(name, "bottom") != 0 && strcmp(name, "top") != 0))
    dl_expected(L, &p, 2, "\"bottom\" or \"top\"");
  int side = strcmp(name, "bottom") == 0 ? DM_BOTTOM : DM_TOP;
  double y, vy;
  dm_plate_now(s, side, &y, &vy);
  lua_pushnumber(L, y);
  lua_pushnumber(L, vy);
  return 2;
}

int dl_separators_get(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int n = dm_nseparators(s);
  lua_createtable(L, n, 0);
  for (int k = 0; k < n; k++) {
    double x, from, to;
    dm_separator_fractions(s, k, &x, &from, &to);
    lua_createtable(L, 0, 3);
    dl_setnumber(L, "x", x);
    dl_setnumber(L, "from", from);
    dl_setnumber(L, "to", to);
    lua_rawseti(L, -2, k + 1);
  }
  return 1;
}

/* A law as restitution takes it: a number for the constant law, else its
   table, so that sim:set { restitution = sim:restitution() } keeps it. */
static void push_law(lua_State *L, dm_law law) {
  if (law.kind == DM_LAW_CONSTANT) {
    lua_pushnumber(L, law.alpha);
    return;
  }
  lua_createtable(L, 0, 2);
  if (law.kind == DM_LAW_THRESHOLD) {
    dl_setnumber(L, "threshold", law.threshold);
    dl_setnumber(L, "alpha", law.alpha);
  } else {
    dl_setnumber(L, "viscoelastic", law.beta);
  }
}

/* sim:restitution(): the matrix of laws; sim:restitution(g): the matrix
   of the coefficients at normal impact speed g (no TC model). */
int dl_restitution_get(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int at_speed = !lua_isnoneornil(L, 2);
  double g = 0;
  if (at_speed) {
    dl_place p = dl_place_of("sim:restitution");
    g = dl_number(L, 2, &p, DL_NONNEG);
  }
  int n = dm_nspecies(s);
  lua_createtable(L, n, 0);
  for (int a = 0; a < n; a++) {
    lua_createtable(L, n, 0);
    for (int b = 0; b < n; b++) {
      dm_law law = dm_restitution_law(s, a, b);
      if (at_speed) lua_pushnumber(L, dm_law_alpha(&law, g));
      else push_law(L, law);
      lua_rawseti(L, -2, b + 1);
    }
    lua_rawseti(L, -2, a + 1);
  }
  return 1;
}

/* sim:roughness(): the matrix of beta. */
int dl_roughness_get(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  int n = dm_nspecies(s);
  lua_createtable(L, n, 0);
  for (int a = 0; a < n; a++) {
    lua_createtable(L, n, 0);
    for (int b = 0; b < n; b++) {
      lua_pushnumber(L, dm_roughness(s, a, b));
      lua_rawseti(L, -2, b + 1);
    }
    lua_rawseti(L, -2, a + 1);
  }
  return 1;
}

int dl_tc(lua_State *L) {
  lua_pushnumber(L, dm_tc(check_sim(L, 1)));
  return 1;
}

int dl_mean_free_time(lua_State *L) {
  lua_pushnumber(L, dm_mean_free_time(check_sim(L, 1)));
  return 1;
}

/* sim:advised_tc([tau]): the engine's advice (tc.c), from the run's own
   mean free time unless the script measured one. */
int dl_advised_tc(lua_State *L) {
  dm_sim *s = check_sim(L, 1);
  dl_place p = dl_place_of("sim:advised_tc");
  double tau = lua_isnoneornil(L, 2) ? dm_mean_free_time(s) : dl_number(L, 2, &p, DL_POSITIVE);
  lua_pushnumber(L, dm_tc_advised(tau, dm_tc(s)));
  return 1;
}

int dl_gravity(lua_State *L) {
  lua_pushnumber(L, dm_gravity(check_sim(L, 1)));
  return 1;
}

int dl_drag(lua_State *L) {
  lua_pushnumber(L, dm_drag(check_sim(L, 1)));
  return 1;
}

int dl_potential_energy(lua_State *L) {
  lua_pushnumber(L, dm_potential_energy(check_sim(L, 1)));
  return 1;
}
