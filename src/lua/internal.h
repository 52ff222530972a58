/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** internal.h — what the files of the Lua binding share among themselves.
**
** Files:  check.c  argument checking and error messages
**         config.c demon.new, and the parts of a configuration that
**                  sim:set can change too (restitution, walls, separators)
**         sim.c    the demon.sim userdata: metatable, life cycle, tostring;
**                  dl_newclass, the one way every metatable here is made
**         query.c  the methods that read a sim
**         tallies.c the tallies per compartment and species, gravity
**         change.c sim:add, sim:remove, sim:set
**         run.c    sim:run (the engine's dm_drive)
**         checkpoint.c  sim:save, demon.load
**         safe.c   the sandbox of demon --safe
**         limits.c the memory cap of --max-memory
**         demon.c  the module table and demon_openlibs
**         embedded.c  the Lua modules of lua/, built into the binary
**         interrupt.c SIGINT and SIGTERM, the flag, the hook, the watchdog
**         fields.c coarse-grained fields (demon.fields) and the flux function
**         stats.c  demon.stats: GSL histograms, means, kernel densities
**         chain.c  demon.chain: birth-death chains on a 2-D lattice
**         atomic.c demon.atomic: files written whole (src/util/atomic.c)
**         sys.c    demon.sys: folders, processes, cores
**         report.c how an error that no pcall caught is shown
**
** The binding checks the shape of what a script gives — types, tables
** and their keys, lists and their lengths, names of species and
** compartments, numbers finite and integers integral — and says what was
** wrong in the words of the Lua API (dl_place: "fn: key: expected ...,
** got ...").  The values themselves are the engine's to check, once for
** demon.new, its setters and the checkpoint reader (src/engine/bounds.c,
** geometry.c): its messages name the key in the same words, and
** dl_engine_error puts them in place.  A sign or an interval that a
** value's meaning gives (a mass > 0, a count >= 0, a fraction of the box
** in [0, 1]) is also said here, where the message can say what was
** expected rather than the range the engine's arithmetic carries; the
** engine's check behind it is the one that holds for every caller.
*/
#ifndef DEMON_LUA_INTERNAL_H
#define DEMON_LUA_INTERNAL_H

#include <math.h>
#include <stdint.h>
#include <lua.h>
#include <lauxlib.h>
#include "util/budget.h"
#include "demon.h"
#include "binding.h"

/* ** Places and messages (check.c) ************************************** */

#define DL_PATHMAX 96

/* Where a value came from, so that a message can name it:
   "demon.new: species[2].mass: expected a number > 0, got string". */
typedef struct {
  const char *fn;            /* the Lua function: "demon.new", "sim:run" */
  char path[DL_PATHMAX];     /* inside its argument; "" for the argument */
} dl_place;

dl_place dl_place_of(const char *fn);
dl_place dl_key(const dl_place *p, const char *key);      /* path.key */
dl_place dl_item(const dl_place *p, lua_Integer i);       /* path[i] */

/* Raise "fn: path: message".  Return int so that callers can write
   `return dl_error(...)`, as with luaL_error. */
int dl_error(lua_State *L, const dl_place *p, const char *fmt, ...);
/* Raise "fn: path: expected WHAT, got DESCRIPTION-OF-VALUE-AT-idx". */
int dl_expected(lua_State *L, const dl_place *p, int idx, const char *what);

/* Remember error and assert, for demon_msghandler (report.c): call once
   the base library is open. */
void dl_report_init(lua_State *L);

/* ** Tables ************************************************************* */

void dl_checktable(lua_State *L, int idx, const dl_place *p, const char *what);
/* Every key of the table at idx must be one of keys (NULL-terminated). */
void dl_checkkeys(lua_State *L, int idx, const dl_place *p, const char *const keys[]);
/* The table at idx must be a list (keys 1..n only); returns n. */
lua_Integer dl_checklist(lua_State *L, int idx, const dl_place *p, const char *what);
/* Push t[key] (t at idx) and return its type. */
int dl_field(lua_State *L, int idx, const char *key);

/* ** Numbers ************************************************************ */

/* An interval; hi = HUGE_VAL means no upper bound.  Numbers are always
   required to be finite. */
typedef struct {
  double lo, hi;
  int lo_open, hi_open;
} dl_range;

#define DL_POSITIVE   ((dl_range){0, HUGE_VAL, 1, 1})
#define DL_NONNEG     ((dl_range){0, HUGE_VAL, 0, 1})
#define DL_UNIT       ((dl_range){0, 1, 0, 0})
/* Any finite number: the shape alone, for a value the engine checks. */
#define DL_FINITE     ((dl_range){-HUGE_VAL, HUGE_VAL, 1, 1})

double dl_number(lua_State *L, int idx, const dl_place *p, dl_range r);
/* Any number, infinities and NaN too (a histogram's x: outside it). */
double dl_anynumber(lua_State *L, int idx, const dl_place *p);
/* A string (not a number), or raise "expected WHAT"; *len if not NULL. */
const char *dl_string(lua_State *L, int idx, const dl_place *p, const char *what, size_t *len);
lua_Integer dl_integer(lua_State *L, int idx, const dl_place *p,
                       lua_Integer lo, lua_Integer hi);
/* t[key] checked as above, or def when absent (nil). */
double dl_optnumber(lua_State *L, int t, const char *key, const dl_place *p,
                    dl_range r, double def);
lua_Integer dl_optinteger(lua_State *L, int t, const char *key, const dl_place *p,
                          lua_Integer lo, lua_Integer hi, lua_Integer def);

/* ** Names of things in a sim ******************************************* */

/* The species named by the string at idx (0-based). */
int dl_species(lua_State *L, int idx, const dl_place *p, const dm_sim *s);
/* The compartment numbered (from 1) by the integer at idx; 0-based. */
int dl_compartment(lua_State *L, int idx, const dl_place *p, const dm_sim *s);
/* t[key] as a species or compartment, or -1 (engine: "all") if absent. */
int dl_optspecies(lua_State *L, int t, const char *key, const dl_place *p, const dm_sim *s);
int dl_optcompartment(lua_State *L, int t, const char *key, const dl_place *p,
                      const dm_sim *s);

/* ** The sim userdata (sim.c) ******************************************* */

typedef struct {
  dm_sim *sim;               /* NULL once closed */
} dl_box;

dl_box *dl_newbox(lua_State *L);          /* push a closed box */
dm_sim *check_sim(lua_State *L, int i);   /* an open sim, or raise */
void dl_createmeta(lua_State *L);         /* the metatable, made once */
/* The metatable `name` (if the state has none yet): the metamethods, and
   the methods (NULL: none) as its __index.  Every class of the binding is
   made so. */
void dl_newclass(lua_State *L, const char *name, const luaL_Reg *methods,
                 const luaL_Reg *metamethods);
/* Tell the collector about the engine's memory behind a new sim. */
void dl_account(lua_State *L, const dm_sim *s);
/* Raise the engine's message msg (or, if empty, st's name), prefixed by
   p unless msg names p's key already. */
int dl_engine_error(lua_State *L, const dl_place *p, const char *msg, dm_status st);

/* ** The memory cap (limits.c) ******************************************
** No-ops without one.  dl_memory_check raises, in p's words, if
** `particles` more would not fit.  Every block the engine allocates is
** taken from the same budget before it is made (util/budget.h). */
void dl_memory_check(lua_State *L, const dl_place *p, long particles);
/* The reason the budget (util/budget.h) last refused an allocation, if
   not yet reported (then NULL until the next refusal). */
const char *dl_memory_why(lua_State *L);
/* Take `bytes` from the budget for a block of the binding, or raise in
   p's words; give them back with util_budget_give when it is freed. */
void dl_memory_take(lua_State *L, const dl_place *p, size_t bytes);

/* ** Configuration (config.c) ******************************************* */

int dl_new(lua_State *L);
/* Each reads the value at idx into its out parameter(s). */
void dl_restitution(lua_State *L, int idx, const dl_place *p, int nspecies, dm_law *laws);
void dl_roughness(lua_State *L, int idx, const dl_place *p, int nspecies, double *matrix);
/* walls holds the sides not given (defaults, or the current walls). */
void dl_walls(lua_State *L, int idx, const dl_place *p, dm_wall walls[DM_NSIDES]);
/* Pushes a userdata holding the array (so that an error frees it). */
dm_separator *dl_separators(lua_State *L, int idx, const dl_place *p,
                            double width, double height, int *n);
extern const char *const dl_side_names[DM_NSIDES];

/* ** Methods ************************************************************ */

/* query.c */
int dl_count(lua_State *L);
int dl_box_size(lua_State *L);
int dl_time(lua_State *L);
int dl_cell_size(lua_State *L);
int dl_collisions(lua_State *L);
int dl_per_particle(lua_State *L);
int dl_events(lua_State *L);
int dl_counts(lua_State *L);
int dl_asymmetry(lua_State *L);
int dl_energy(lua_State *L);
int dl_momentum(lua_State *L);
int dl_temperature(lua_State *L);
int dl_overlaps(lua_State *L);
int dl_particles(lua_State *L);
int dl_totals(lua_State *L);
int dl_species_list(lua_State *L);
int dl_walls_get(lua_State *L);
int dl_plate(lua_State *L);
int dl_separators_get(lua_State *L);
int dl_restitution_get(lua_State *L);
int dl_roughness_get(lua_State *L);
int dl_spin_temperature(lua_State *L);
int dl_rotational_energy(lua_State *L);
int dl_tc(lua_State *L);
int dl_mean_free_time(lua_State *L);
int dl_advised_tc(lua_State *L);
/* fields.c */
int dl_fields_new(lua_State *L);
void dl_fields_createmeta(lua_State *L);
int dl_flux(lua_State *L);
int dl_flux_reset(lua_State *L);
/* tallies.c */
int dl_flux_joint(lua_State *L);
int dl_gate_crossings(lua_State *L);
int dl_partial_pressure(lua_State *L);
int dl_gravity(lua_State *L);
int dl_drag(lua_State *L);
int dl_potential_energy(lua_State *L);
int dl_compartment_of(lua_State *L);
/* t[key] = value, t the table on the top of the stack */
void dl_setnumber(lua_State *L, const char *key, double x);
void dl_setcount(lua_State *L, const char *key, uint64_t n);
void dl_settensor(lua_State *L, const char *key, const double t[2][2]);   /* { xx =, xy =, yx =, yy = } */

/* change.c */
int dl_add(lua_State *L);
int dl_remove(lua_State *L);
int dl_set(lua_State *L);
int dl_perturb(lua_State *L);

/* run.c */
int dl_run(lua_State *L);

/* checkpoint.c */
int dl_save(lua_State *L);
int dl_load(lua_State *L);
int dl_copy(lua_State *L);
/* Raise "fn: not allowed under demon --safe ..." in a sandboxed state. */
void dl_refuse_in_sandbox(lua_State *L, const char *fn);
/* The file name at idx: a non-empty string without zero bytes. */
const char *dl_check_path(lua_State *L, int idx, const dl_place *p);

/* stats.c: the module demon.stats (preloaded by demon_openlibs) */
int dl_open_stats(lua_State *L);
/* chain.c: the module demon.chain (src/analysis/chain.h in Lua) */
int dl_open_chain(lua_State *L);
/* atomic.c: the module demon.atomic (whole files, src/util/atomic.c) */
int dl_open_atomic(lua_State *L);
/* sys.c: the module demon.sys (folders, processes, cores) */
int dl_open_sys(lua_State *L);

/* embedded.c */
void dl_preload_embedded(lua_State *L);
void dl_run_prelude(lua_State *L, int module, int methods);
/* Is file[0..len) "lua/NAME.lua", the name a file of the library runs
   under (its short_src)? */
int dl_embedded_file(const char *file, size_t len);

#endif
