/*
** run.c — sim:run: advance the simulation by an amount, in chunks.
**
** The amount is relative ("this many more"), in one of three units:
** collisions per particle, collisions, or time.  Collisions per particle
** become collisions at the start (2 collisions make 1 per particle for
** each of 2 particles: collisions = ceil(per_particle * N / 2)).  Every
** chunk is one dm_run to an absolute target, so that a call(sim) between
** chunks that runs or changes the sim itself does not shift the end.
** The result is the difference of the engine's totals over the run.
**
** Checkpoints.  With checkpoint = PATH the run saves its state to PATH
** every checkpoint_every (in the run's unit), at its end, and when SIGINT
** or SIGTERM arrives.  Signals are deferred meanwhile (interrupt.c): the
** engine stops within a few thousand events, or the callback running then
** finishes, and only then is the state saved and the error raised, so a
** checkpoint always falls where the run is whole — after a callback,
** never halfway through one.  Saves and callbacks are both boundaries of
** the run, fixed when it starts; at a boundary that is both, the callback
** comes first.  With resume = true, a run whose checkpoint is there picks
** up from it: the run record beside it (checkpoint.c) says which
** boundaries are still due, and proves the checkpoint is this run's.
*/
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include "internal.h"

enum { BY_PER_PARTICLE, BY_COLLISIONS, BY_TIME, NUNITS };
static const char *const unit_names[NUNITS] = {"per_particle", "collisions", "time"};
static const char *const run_keys[] = {"per_particle", "collisions", "time", "every", "call",
                                       "checkpoint", "checkpoint_every", "resume", NULL};

/* The stack of dl_run. */
enum { SIM = 1, OPTS, CALL, CKPATH, RECPATH };

#define MAX_EXACT 9007199254740992.0     /* 2^53: counts stay exact as doubles */

/* A run, in collisions or in time from `start`: `chunks` chunks, the k-th
   ending at start + k every, the last one at start + amount; and `saves`
   checkpoints, the j-th at start + j save_every, the last at the end. */
typedef struct {
  int unit, by_time;
  double start, amount;     /* in collisions, or time */
  double every;             /* chunk length, same unit; 0: one chunk */
  long chunks;
  double save_every;        /* 0: save at the end only */
  long saves;               /* 0: no checkpoints */
} plan;

/* Where a run with checkpoints is. */
typedef struct {
  const char *path, *record_path;   /* NULL: no checkpoints */
  dl_record rec;                    /* as last written (or loaded) */
  int saved;                        /* rec.current is the state now */
  long long next_call, next_save;   /* the next boundaries due, from 1 */
} keeper;

/* ceil, forgiving the round-off of a product like 0.3 * 10 / 2. */
static double ceil_tol(double v) {
  double r = round(v);
  return fabs(v - r) <= 1e-12 * fmax(1, fabs(v)) ? r : ceil(v);
}

/* Which unit was given (exactly one). */
static int read_unit(lua_State *L, const dl_place *p) {
  int unit = -1;
  for (int u = 0; u < NUNITS; u++) {
    int present = dl_field(L, 2, unit_names[u]) != LUA_TNIL;
    lua_pop(L, 1);
    if (!present) continue;
    if (unit >= 0)
      dl_error(L, p, "give only one of per_particle, collisions or time, not %s and %s",
               unit_names[unit], unit_names[u]);
    unit = u;
  }
  if (unit < 0) dl_error(L, p, "give one of per_particle, collisions or time (how much to run)");
  return unit;
}

static double read_amount(lua_State *L, const char *key, int unit, const dl_place *p,
                          int positive) {
  dl_place q = dl_key(p, key);
  dl_field(L, 2, key);
  double x;
  if (unit == BY_COLLISIONS)
    x = (double)dl_integer(L, -1, &q, positive, (lua_Integer)MAX_EXACT);
  else
    x = dl_number(L, -1, &q, positive ? DL_POSITIVE : DL_NONNEG);
  lua_pop(L, 1);
  return x;
}

/* every and call come together. */
static int read_call(lua_State *L, const dl_place *p) {
  int every = dl_field(L, 2, "every") != LUA_TNIL;
  int call = dl_field(L, 2, "call") != LUA_TNIL;
  if (call && !lua_isfunction(L, -1)) {
    dl_place q = dl_key(p, "call");
    dl_expected(L, &q, -1, "a function (called as call(sim) after each chunk)");
  }
  lua_pop(L, 2);
  if (every && !call) dl_error(L, p, "every needs call (the function to call after each chunk)");
  if (call && !every) dl_error(L, p, "call needs every (how often to call it)");
  return call;
}

static long count_chunks(lua_State *L, const dl_place *p, double amount, double every,
                         const char *key) {
  if (every == 0) return amount > 0;
  double n = ceil_tol(amount / every);
  if (n > 1e12) dl_error(L, p, "%s is too small: %f chunks", key, n);
  return (long)n;
}

/* checkpoint_every, which needs checkpoint. */
static double read_save_every(lua_State *L, const dl_place *p, int unit) {
  int given = dl_field(L, OPTS, "checkpoint_every") != LUA_TNIL;
  lua_pop(L, 1);
  if (given && lua_isnil(L, CKPATH))
    dl_error(L, p, "checkpoint_every needs checkpoint (the file to save to)");
  return given ? read_amount(L, "checkpoint_every", unit, p, 1) : 0;
}

static plan read_plan(lua_State *L, const dl_place *p, const dm_sim *s) {
  plan pl;
  pl.unit = read_unit(L, p);
  pl.by_time = pl.unit == BY_TIME;
  double amount = read_amount(L, unit_names[pl.unit], pl.unit, p, 0);
  int call = read_call(L, p);
  double every = call ? read_amount(L, "every", pl.unit, p, 1) : 0;
  double save_every = read_save_every(L, p, pl.unit);
  pl.chunks = count_chunks(L, p, amount, every, "every");
  pl.saves = lua_isnil(L, CKPATH) ? 0 : count_chunks(L, p, amount, save_every, "checkpoint_every");
  const dm_totals *t = dm_totals_get(s);
  pl.start = pl.by_time ? t->time : (double)t->collisions;
  if (pl.unit == BY_PER_PARTICLE) {
    long n = dm_count(s);
    amount = ceil_tol(dm_collisions_for(amount, n));
    every = dm_collisions_for(every, n);
    save_every = dm_collisions_for(save_every, n);
  }
  if (!pl.by_time && amount + pl.start > MAX_EXACT)
    dl_error(L, p, "%s: too many collisions", unit_names[pl.unit]);
  if (pl.by_time && !isfinite(pl.start + amount))
    dl_error(L, p, "time: the end of the run is not a finite time");
  if (!pl.by_time && amount > 0 && dm_count(s) < 2)
    dl_error(L, p, "%s: collisions need at least 2 particles, and there %s %I; run by time",
             unit_names[pl.unit], dm_count(s) == 1 ? "is" : "are", (lua_Integer)dm_count(s));
  pl.amount = amount;
  pl.every = every;
  pl.save_every = save_every;
  return pl;
}

/* The absolute end of the k-th (1-based) of n steps of length `step`. */
static double boundary(const plan *pl, double step, long n, long long k) {
  if (k >= n) return pl->start + pl->amount;
  double d = pl->by_time ? (double)k * step : ceil_tol((double)k * step);
  return pl->start + fmin(d, pl->amount);
}

static int reached(const dm_sim *s, const plan *pl, double target) {
  return pl->by_time ? dm_time(s) >= target : (double)dm_totals_get(s)->collisions >= target;
}

/* One dm_run to an absolute target; nothing to do if already there.
   Returns 0 if a deferred signal stopped it before the target. */
static int run_to(lua_State *L, dm_sim *s, const plan *pl, double target, int deferred) {
  dm_limits lim;
  memset(&lim, 0, sizeof lim);
  lim.interrupt = &demon_interrupted;
  if (pl->by_time) {
    if (!(target > dm_time(s))) return 1;
    lim.time = target;
  } else {
    if (!(target > (double)dm_totals_get(s)->collisions)) return 1;
    lim.collisions = (uint64_t)target;
  }
  dm_status st = dm_run(s, &lim);
  if (st == DM_EINTERRUPTED && !deferred) demon_interrupt_error(L);
  if (st == DM_EINTERRUPTED) return reached(s, pl, target);
  if (st != DM_OK) {
    dl_place p = dl_place_of("sim:run");
    dl_engine_error(L, &p, dm_error(s), st);
  }
  return 1;
}

/* The stats of a run (dm_run_stats_since) as a table. */
static void push_stats(lua_State *L, const dm_sim *s, const dm_totals *t0) {
  dm_run_stats r;
  dm_run_stats_since(s, t0, &r);
  lua_createtable(L, 0, 7);
  lua_pushinteger(L, (lua_Integer)r.collisions);
  lua_setfield(L, -2, "collisions");
  lua_pushinteger(L, (lua_Integer)r.events);
  lua_setfield(L, -2, "events");
  lua_pushnumber(L, r.time);
  lua_setfield(L, -2, "time");
  lua_pushnumber(L, r.per_particle);
  lua_setfield(L, -2, "per_particle");
  lua_pushnumber(L, r.energy_in);
  lua_setfield(L, -2, "energy_in");
  lua_pushnumber(L, r.energy_lost);
  lua_setfield(L, -2, "energy_lost");
  lua_createtable(L, 0, 3);
  lua_pushnumber(L, r.pressure[0][0]);
  lua_setfield(L, -2, "xx");
  lua_pushnumber(L, r.pressure[1][1]);
  lua_setfield(L, -2, "yy");
  lua_pushnumber(L, r.pressure[0][1]);
  lua_setfield(L, -2, "xy");
  lua_setfield(L, -2, "pressure");
}

/* ** Checkpoints *********************************************************/

/* checkpoint = PATH (at CKPATH) and resume = true|false: pushes the
   record's path at RECPATH (nil without checkpoints). */
static int read_checkpoint(lua_State *L, const dl_place *p) {
  dl_place q = dl_key(p, "checkpoint");
  int given = !lua_isnil(L, CKPATH);
  if (given) {
    dl_refuse_in_sandbox(L, "sim:run: checkpoint");
    lua_pushfstring(L, "%s.run", dl_check_path(L, CKPATH, &q));
  } else {
    lua_pushnil(L);
  }
  q = dl_key(p, "resume");
  int t = dl_field(L, OPTS, "resume");
  if (t != LUA_TNIL && t != LUA_TBOOLEAN) dl_expected(L, &q, -1, "true or false");
  int resume = lua_toboolean(L, -1);
  lua_pop(L, 1);
  if (resume && !given) dl_error(L, p, "resume needs checkpoint (the file to resume from)");
  /* A file that is no checkpoint is not resumed from, nor replaced
     unless it is empty (a name from mktemp or os.tmpname). */
  char why[512];
  int kind = given ? dl_not_checkpoint(lua_tostring(L, CKPATH), why, sizeof why) : 0;
  if (kind && resume) dl_error(L, &q, "%s", why);
  if (kind == 1) {
    q = dl_key(p, "checkpoint");
    dl_error(L, &q, "%s; a run would replace it (give another file name)", why);
  }
  return resume;
}

static void keeper_init(lua_State *L, keeper *kp, const plan *pl, const dm_sim *s) {
  memset(kp, 0, sizeof *kp);
  kp->next_call = kp->next_save = 1;
  if (lua_isnil(L, CKPATH)) return;
  kp->path = lua_tostring(L, CKPATH);
  kp->record_path = lua_tostring(L, RECPATH);
  snprintf(kp->rec.unit, sizeof kp->rec.unit, "%s", unit_names[pl->unit]);
  kp->rec.start = pl->start;
  kp->rec.amount = pl->amount;
  kp->rec.every = pl->every;
  kp->rec.save_every = pl->save_every;
  kp->rec.origin = dl_fingerprint(s);
}

/* Save the state now, unless that very state is the last one saved: the
   record first (naming the checkpoint before as "previous"), then the
   checkpoint. */
static void save_checkpoint(lua_State *L, keeper *kp, const dm_sim *s) {
  dl_mark now = {1, dl_fingerprint(s), kp->next_call, kp->next_save};
  const dl_mark *last = &kp->rec.current;
  if (kp->saved && last->fp == now.fp && last->next_call == now.next_call &&
      last->next_save == now.next_save)
    return;
  dl_record r = kp->rec;
  r.previous = r.current;
  r.current = now;
  char err[DM_ERR_MAX + 64] = "";
  int held = demon_grace_hold(1);       /* a signal's grace waits for the files */
  int failed = dl_record_write(L, kp->record_path, &r, err, sizeof err) != 0;
  dm_status st = failed ? DM_OK : dm_save(s, kp->path, err, sizeof err);
  demon_grace_hold(held);
  if (failed) luaL_error(L, "sim:run: checkpoint: %s", err);
  if (st != DM_OK) luaL_error(L, "sim:run: checkpoint: %s", err[0] ? err : dm_status_string(st));
  kp->rec = r;
  kp->saved = 1;
}

/* A run starting afresh writes its record at once (with no checkpoint
   yet), so that a checkpoint that cannot be written is an error now, not
   after the first hours of the run. */
static void start_record(lua_State *L, const keeper *kp) {
  char err[DM_ERR_MAX + 64] = "";
  if (dl_record_write(L, kp->record_path, &kp->rec, err, sizeof err) != 0)
    luaL_error(L, "sim:run: checkpoint: %s", err);
}

/* A deferred signal: save, then raise. */
static int stop(lua_State *L, keeper *kp, const dm_sim *s) {
  save_checkpoint(L, kp, s);
  int sig = demon_interrupted;
  demon_interrupted = 0;
  demon_signal_acted_on(sig);
  const char *by = sig == SIGTERM ? " by SIGTERM" : "";
  return luaL_error(L, "interrupted%s; the run is saved in %s (t = %f, %I collisions): run the "
                       "script again, with resume = true, to go on",
                    by, kp->path, dm_time(s), (lua_Integer)dm_totals_get(s)->collisions);
}

static void not_this_run(lua_State *L, const keeper *kp, const char *why) {
  luaL_error(L, "sim:run: resume: %s belongs to another run: %s; use one checkpoint file per "
                "run, or delete %s and %s to start afresh",
             kp->path, why, kp->path, kp->record_path);
}

/* Is the record's run this run? */
static void check_same_run(lua_State *L, const keeper *kp, const dl_record *r) {
  const dl_record *me = &kp->rec;
  if (strcmp(r->unit, me->unit) != 0 || r->amount != me->amount)
    not_this_run(L, kp, lua_pushfstring(L, "it runs for %f (%s), this one for %f (%s)", r->amount,
                                        r->unit, me->amount, me->unit));
  if (r->origin != me->origin || r->start != me->start)
    not_this_run(L, kp, "it started from another state (another seed, configuration, or "
                        "script before this run)");
  if (r->every != me->every || r->save_every != me->save_every)
    not_this_run(L, kp, "its every or checkpoint_every differ from this run's");
}

/* Put the loaded sim t in the box at SIM in place of the one there,
   taking its fields accumulator along (not part of a checkpoint). */
static void swap_in(lua_State *L, dm_sim *t) {
  dl_box *box = luaL_checkudata(L, SIM, DEMON_SIM);
  dm_fields *f = dm_fields_attached(box->sim);
  if (f) dm_fields_attach(box->sim, NULL);
  dm_free(box->sim);
  box->sim = t;
  if (f) dm_fields_attach(t, f);
  dl_account(L, t);
  dl_place p = dl_place_of("sim:run");
  dl_memory_charge(L, box, &p);
}

/* resume = true: continue from the checkpoint, if this run wrote one. */
static void resume(lua_State *L, keeper *kp) {
  char err[DM_ERR_MAX + 64] = "";
  dl_record r;
  int rc = dl_record_read(kp->record_path, &r, err, sizeof err);
  int have = dl_file_exists(kp->path);
  if (rc < 0) luaL_error(L, "sim:run: resume: %s", err);
  if (rc == 1 && have)
    luaL_error(L, "sim:run: resume: %s has no run record %s, so it was not saved by sim:run; "
                  "load it with demon.load, or delete it", kp->path, kp->record_path);
  if (rc == 1) return;                      /* nothing saved yet: start afresh */
  check_same_run(L, kp, &r);
  /* "previous" is none only before the run's first checkpoint is in place */
  if (!have && !r.previous.valid) return;
  if (!have) luaL_error(L, "sim:run: resume: %s is missing (its record %s is there)", kp->path,
                        kp->record_path);
  dm_sim *t = dm_load(kp->path, err, sizeof err);
  if (!t) luaL_error(L, "sim:run: resume: %s", err);
  uint64_t fp = dl_fingerprint(t);
  const dl_mark *m = fp == r.current.fp ? &r.current
                   : r.previous.valid && fp == r.previous.fp ? &r.previous : NULL;
  if (!m) {
    dm_free(t);
    if (!r.previous.valid) return;          /* a stranger's file: this run never saved */
    luaL_error(L, "sim:run: resume: %s does not match its record %s (was one of them replaced?)",
               kp->path, kp->record_path);
  }
  swap_in(L, t);
  kp->next_call = m->next_call;
  kp->next_save = m->next_save;
  r.current = *m;
  kp->rec = r;
  kp->saved = 1;
}

/* ** The run **************************************************************/

/* While a run with checkpoints goes on, signals only set the flag; a
   to-be-closed value puts back the old setting however the run ends. */
static int undefer(lua_State *L) {
  demon_defer_interrupts(*(int *)lua_touserdata(L, 1));
  return 0;
}

static void defer_interrupts(lua_State *L) {
  int *was = lua_newuserdatauv(L, sizeof *was, 0);
  *was = 0;
  if (luaL_newmetatable(L, "demon.run.defer")) {
    lua_pushcfunction(L, undefer);
    lua_setfield(L, -2, "__close");
  }
  lua_setmetatable(L, -2);
  lua_toclose(L, -1);
  *was = demon_defer_interrupts(1);
}

static void call_back(lua_State *L) {
  lua_pushvalue(L, CALL);
  lua_pushvalue(L, SIM);
  lua_call(L, 1, 0);                             /* errors go through, traceback and all */
  if (demon_tosim(L, SIM) == NULL) luaL_error(L, "sim:run: call closed the sim");
}

/* From boundary to boundary — callbacks and saves — to the end. */
static void run_boundaries(lua_State *L, const plan *pl, keeper *kp) {
  int deferred = kp->path != NULL;
  for (;;) {
    int calls_due = kp->next_call <= pl->chunks, saves_due = kp->next_save <= pl->saves;
    if (!calls_due && !saves_due) return;
    double a = calls_due ? boundary(pl, pl->every, pl->chunks, kp->next_call) : HUGE_VAL;
    double b = saves_due ? boundary(pl, pl->save_every, pl->saves, kp->next_save) : HUGE_VAL;
    double target = fmin(a, b);
    if (!run_to(L, check_sim(L, SIM), pl, target, deferred)) stop(L, kp, check_sim(L, SIM));
    if (a == target) {
      kp->next_call++;
      if (!lua_isnil(L, CALL)) call_back(L);
    }
    if (b == target) {
      kp->next_save++;
      save_checkpoint(L, kp, check_sim(L, SIM));
    }
    if (deferred && demon_interrupted) stop(L, kp, check_sim(L, SIM));
  }
}

int dl_run(lua_State *L) {
  dm_sim *s = check_sim(L, SIM);
  dl_place p = dl_place_of("sim:run");
  dl_checktable(L, OPTS, &p, "a table like { per_particle = 100 }");
  lua_settop(L, OPTS);
  dl_checkkeys(L, OPTS, &p, run_keys);
  dl_field(L, OPTS, "call");                     /* CALL: the function, or nil */
  dl_field(L, OPTS, "checkpoint");               /* CKPATH */
  int want_resume = read_checkpoint(L, &p);      /* RECPATH */
  plan pl = read_plan(L, &p, s);
  keeper kp;
  keeper_init(L, &kp, &pl, s);
  dm_totals t0 = *dm_totals_get(s);
  if (kp.path) defer_interrupts(L);
  if (want_resume) resume(L, &kp);
  if (kp.path && !kp.saved) start_record(L, &kp);
  run_boundaries(L, &pl, &kp);
  push_stats(L, check_sim(L, SIM), &t0);
  return 1;
}
