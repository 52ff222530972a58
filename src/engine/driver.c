/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** driver.c — dm_drive: advance a simulation by an amount, in chunks, with
** a callback after each chunk, checkpoints, and resume after a stop.
**
** The amount is relative ("this many more"), in one of three units:
** collisions per particle, collisions, or time.  Collisions per particle
** become collisions at the start (2 collisions make 1 per particle for
** each of 2 particles: collisions = ceil(per_particle * N / 2)).  Every
** chunk is one dm_run to an absolute target, so that a callback between
** chunks that runs or changes the sim itself does not shift the end.
** The statistics are the differences of the engine's totals over the run.
**
** Checkpoints.  With a checkpoint file the run saves its state there
** every checkpoint_every (in the run's unit), at its end, and when the
** interrupt flag is set: the engine stops within a few thousand events,
** or the callback running then finishes, and only then is the state saved
** and DM_EINTERRUPTED returned, so a checkpoint always falls where the
** run is whole — after a callback, never halfway through one.  Saves and
** callbacks are both boundaries of the run, fixed when it starts; at a
** boundary that is both, the callback comes first.  With resume, a run
** whose checkpoint is there picks up from it: the run record beside it
** (record.c) says which boundaries are still due, and proves the
** checkpoint is this run's.
**
** The callback may also not return (a Lua error unwinding to its pcall):
** nothing here holds memory or a file while it runs.  Only the public API
** (demon.h) is used.
*/
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "demon.h"
#include "record.h"

#define MAX_EXACT 9007199254740992.0     /* 2^53: counts stay exact as doubles */
#define PATH_LIMIT 4096                  /* the longest checkpoint name, as Linux's PATH_MAX */

static const char *const unit_names[DM_NUNITS] = {"per_particle", "collisions", "time"};

const char *dm_run_unit_name(dm_run_unit u) {
  return u >= 0 && u < DM_NUNITS ? unit_names[u] : "no unit";
}

/* ceil, forgiving the round-off of a product like 0.3 * 10 / 2. */
static double ceil_tol(double v) {
  double r = round(v);
  return fabs(v - r) <= 1e-12 * fmax(1, fabs(v)) ? r : ceil(v);
}

double dm_collisions_at_least(double per_particle, long n) {
  return ceil_tol(dm_collisions_for(per_particle, n));
}

/* A number in a message as sim:run's have always shown it (Lua's "%f"):
   %.14g, and a whole number with ".0" so that it reads as a real one. */
static const char *number_text(char buf[40], double x) {
  int len = snprintf(buf, 40, "%.14g", x);
  if (buf[strspn(buf, "-0123456789")] == '\0' && len < 38) strcpy(buf + len, ".0");
  return buf;
}

/* A run, in collisions or in time from `start`: `chunks` chunks, the k-th
   ending at start + k every, the last one at start + amount; and `saves`
   checkpoints, the j-th at start + j save_every, the last at the end. */
typedef struct {
  int by_time;
  double start, amount;     /* in collisions, or time */
  double every;             /* chunk length, same unit; 0: one chunk */
  long chunks;
  double save_every;        /* 0: save at the end only */
  long saves;               /* 0: no checkpoints */
} plan;

/* Where a run with checkpoints is. */
typedef struct {
  const char *path;                 /* NULL: no checkpoints */
  char record_path[PATH_LIMIT + 8]; /* path.run */
  rec_record rec;                   /* as last written (or loaded) */
  int saved;                        /* rec.current is the state now */
  long long next_call, next_save;   /* the next boundaries due, from 1 */
} keeper;

/* A run under way: everything its steps share. */
typedef struct {
  dm_sim **sim;                     /* where the sim is (a callback may move it) */
  const dm_drive_spec *spec;
  plan pl;
  keeper kp;
  char *err;
  size_t errlen;
} drive;

static dm_status fail(const drive *d, dm_status st, const char *fmt, ...) {
  if (d->errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->err, d->errlen, fmt, ap);
    va_end(ap);
  }
  return st;
}

/* ** What was asked ********************************************************/

static dm_status check_amount(const drive *d, const char *key, double x, int positive) {
  const char *unit = unit_names[d->spec->unit];
  if (d->spec->unit == DM_RUN_COLLISIONS && (x != floor(x) || !(x >= 0 && x <= MAX_EXACT)))
    return fail(d, DM_EINVAL, "%s: expected a whole number of collisions in [0, 2^53], got %g",
                key, x);
  if (!isfinite(x) || x < 0)
    return fail(d, DM_EINVAL, "%s: expected a finite number >= 0 (%s), got %g", key, unit, x);
  if (positive && x == 0) return fail(d, DM_EINVAL, "%s: expected a number > 0 (%s)", key, unit);
  return DM_OK;
}

/* The contract of the spec itself; the front end has said most of this in
   its own words already. */
static dm_status check_spec(const drive *d) {
  const dm_drive_spec *sp = d->spec;
  if (!(sp->unit >= 0 && sp->unit < DM_NUNITS))
    return fail(d, DM_EINVAL, "unit: expected per_particle, collisions or time");
  dm_status st = check_amount(d, unit_names[sp->unit], sp->amount, 0);
  if (st == DM_OK && sp->every != 0) st = check_amount(d, "every", sp->every, 1);
  if (st == DM_OK && sp->checkpoint_every != 0)
    st = check_amount(d, "checkpoint_every", sp->checkpoint_every, 1);
  if (st != DM_OK) return st;
  if (sp->every > 0 && !sp->call)
    return fail(d, DM_EINVAL, "every needs call (the function to call after each chunk)");
  if (sp->call && !(sp->every > 0))
    return fail(d, DM_EINVAL, "call needs every (how often to call it)");
  if (sp->checkpoint_every > 0 && !sp->checkpoint)
    return fail(d, DM_EINVAL, "checkpoint_every needs checkpoint (the file to save to)");
  if (sp->resume && !sp->checkpoint)
    return fail(d, DM_EINVAL, "resume needs checkpoint (the file to resume from)");
  if (sp->checkpoint && sp->checkpoint[0] == '\0')
    return fail(d, DM_EINVAL, "checkpoint: expected a file name, got an empty string");
  if (sp->checkpoint && strlen(sp->checkpoint) > PATH_LIMIT)
    return fail(d, DM_EINVAL, "checkpoint: the file name is longer than %d bytes", PATH_LIMIT);
  return DM_OK;
}

/* A file that is no checkpoint is not resumed from, nor replaced unless
   it is empty (a name from mktemp or os.tmpname). */
static dm_status check_checkpoint_file(const drive *d) {
  if (!d->spec->checkpoint) return DM_OK;
  char why[PATH_LIMIT + 128];
  int kind = rec_not_checkpoint(d->spec->checkpoint, why, sizeof why);
  if (kind && d->spec->resume) return fail(d, DM_EINVAL, "resume: %s", why);
  if (kind == 1)
    return fail(d, DM_EINVAL, "checkpoint: %s; a run would replace it (give another file name)",
                why);
  return DM_OK;
}

static dm_status count_chunks(const drive *d, double amount, double every, const char *key,
                              long *n) {
  if (every == 0) {
    *n = amount > 0;
    return DM_OK;
  }
  double k = ceil_tol(amount / every);
  char num[40];
  if (k > 1e12) return fail(d, DM_EINVAL, "%s is too small: %s chunks", key, number_text(num, k));
  *n = (long)k;
  return DM_OK;
}

static dm_status make_plan(drive *d) {
  const dm_drive_spec *sp = d->spec;
  const dm_sim *s = *d->sim;
  const char *unit = unit_names[sp->unit];
  plan *pl = &d->pl;
  pl->by_time = sp->unit == DM_RUN_TIME;
  double amount = sp->amount, every = sp->every, save_every = sp->checkpoint_every;
  dm_status st = count_chunks(d, amount, every, "every", &pl->chunks);
  pl->saves = 0;
  if (st == DM_OK && sp->checkpoint)
    st = count_chunks(d, amount, save_every, "checkpoint_every", &pl->saves);
  if (st != DM_OK) return st;
  const dm_totals *t = dm_totals_get(s);
  pl->start = pl->by_time ? t->time : (double)t->collisions;
  long n = dm_count(s);
  if (sp->unit == DM_RUN_PER_PARTICLE) {
    amount = dm_collisions_at_least(amount, n);
    every = dm_collisions_for(every, n);
    save_every = dm_collisions_for(save_every, n);
  }
  if (!pl->by_time && amount + pl->start > MAX_EXACT)
    return fail(d, DM_EINVAL, "%s: too many collisions", unit);
  if (pl->by_time && !isfinite(pl->start + amount))
    return fail(d, DM_EINVAL, "time: the end of the run is not a finite time");
  if (!pl->by_time && amount > 0 && n < 2)
    return fail(d, DM_EINVAL, "%s: collisions need at least 2 particles, and there %s %ld; run by time",
                unit, n == 1 ? "is" : "are", n);
  pl->amount = amount;
  pl->every = every;
  pl->save_every = save_every;
  return DM_OK;
}

/* ** Running to a boundary *************************************************/

/* The absolute end of the k-th (1-based) of n steps of length `step`. */
static double boundary(const plan *pl, double step, long n, long long k) {
  if (k >= n) return pl->start + pl->amount;
  double x = pl->by_time ? (double)k * step : ceil_tol((double)k * step);
  return pl->start + fmin(x, pl->amount);
}

static int reached(const dm_sim *s, const plan *pl, double target) {
  return pl->by_time ? dm_time(s) >= target : (double)dm_totals_get(s)->collisions >= target;
}

/* One dm_run to an absolute target; nothing to do if already there.  With
   checkpoints an interrupt is answered at the boundary, so one that came
   as the target was reached is no stop yet. */
static dm_status run_to(const drive *d, double target) {
  dm_sim *s = *d->sim;
  const plan *pl = &d->pl;
  dm_limits lim;
  memset(&lim, 0, sizeof lim);
  lim.interrupt = d->spec->interrupt;
  if (pl->by_time) {
    if (!(target > dm_time(s))) return DM_OK;
    lim.time = target;
  } else {
    if (!(target > (double)dm_totals_get(s)->collisions)) return DM_OK;
    lim.collisions = (uint64_t)target;
  }
  dm_status st = dm_run(s, &lim);
  if (st == DM_EINTERRUPTED && d->kp.path && reached(s, pl, target)) return DM_OK;
  if (st != DM_OK && st != DM_EINTERRUPTED) fail(d, st, "%s", dm_error(s));
  return st;
}

static int interrupted(const drive *d) {
  return d->spec->interrupt && *d->spec->interrupt;
}

/* ** Checkpoints ***********************************************************/

static void keeper_init(drive *d) {
  keeper *kp = &d->kp;
  memset(kp, 0, sizeof *kp);
  kp->next_call = kp->next_save = 1;
  if (!d->spec->checkpoint) return;
  kp->path = d->spec->checkpoint;
  snprintf(kp->record_path, sizeof kp->record_path, "%s.run", kp->path);
  snprintf(kp->rec.unit, sizeof kp->rec.unit, "%s", unit_names[d->spec->unit]);
  kp->rec.start = d->pl.start;
  kp->rec.amount = d->pl.amount;
  kp->rec.every = d->pl.every;
  kp->rec.save_every = d->pl.save_every;
  kp->rec.origin = dm_fingerprint(*d->sim);
}

/* Save the state now, unless that very state is the last one saved: the
   record first (naming the checkpoint before as "previous"), then the
   checkpoint.  The front end's hook holds what must not break in between
   (the binding's grace alarm). */
static dm_status save_checkpoint(drive *d) {
  keeper *kp = &d->kp;
  const dm_sim *s = *d->sim;
  rec_mark now = {1, dm_fingerprint(s), kp->next_call, kp->next_save};
  const rec_mark *last = &kp->rec.current;
  if (kp->saved && last->fp == now.fp && last->next_call == now.next_call &&
      last->next_save == now.next_save)
    return DM_OK;
  rec_record r = kp->rec;
  r.previous = r.current;
  r.current = now;
  char why[PATH_LIMIT + 128] = "";
  const dm_drive_spec *sp = d->spec;
  int held = sp->saving ? sp->saving(1, sp->ud) : 0;
  int failed = rec_write(kp->record_path, &r, why, sizeof why) != 0;
  dm_status st = failed ? DM_OK : dm_save(s, kp->path, why, sizeof why);
  if (sp->saving) sp->saving(held, sp->ud);
  if (failed) return fail(d, DM_EIO, "checkpoint: %s", why);
  if (st != DM_OK) return fail(d, st, "checkpoint: %s", why[0] ? why : dm_status_string(st));
  kp->rec = r;
  kp->saved = 1;
  return DM_OK;
}

/* A run starting afresh writes its record at once (with no checkpoint
   yet), so that a checkpoint that cannot be written is an error now, not
   after the first hours of the run. */
static dm_status start_record(const drive *d) {
  char why[PATH_LIMIT + 128] = "";
  if (rec_write(d->kp.record_path, &d->kp.rec, why, sizeof why) != 0)
    return fail(d, DM_EIO, "checkpoint: %s", why);
  return DM_OK;
}

/* An interrupt with checkpoints: save, then stop. */
static dm_status stop(drive *d) {
  dm_status st = save_checkpoint(d);
  if (st != DM_OK) return st;
  return fail(d, DM_EINTERRUPTED, "interrupted; the run is saved in %s", d->kp.path);
}

static dm_status not_this_run(const drive *d, const char *why) {
  const keeper *kp = &d->kp;
  return fail(d, DM_EINVAL,
              "resume: %s belongs to another run: %s; use one checkpoint file per run, or delete "
              "%s and %s to start afresh",
              kp->path, why, kp->path, kp->record_path);
}

/* Is the record's run this run? */
static dm_status check_same_run(const drive *d, const rec_record *r) {
  const rec_record *me = &d->kp.rec;
  if (strcmp(r->unit, me->unit) != 0 || r->amount != me->amount) {
    char why[160], a[40], b[40];
    snprintf(why, sizeof why, "it runs for %s (%s), this one for %s (%s)",
             number_text(a, r->amount), r->unit, number_text(b, me->amount), me->unit);
    return not_this_run(d, why);
  }
  if (r->origin != me->origin || r->start != me->start)
    return not_this_run(d, "it started from another state (another seed, configuration, or "
                           "script before this run)");
  if (r->every != me->every || r->save_every != me->save_every)
    return not_this_run(d, "its every or checkpoint_every differ from this run's");
  return DM_OK;
}

/* Put the loaded sim t where the sim is, in place of the one there,
   taking its fields accumulator along (not part of a checkpoint). */
static void swap_in(drive *d, dm_sim *t) {
  dm_sim *old = *d->sim;
  dm_fields *f = dm_fields_attached(old);
  if (f) dm_fields_attach(old, NULL);
  dm_free(old);
  *d->sim = t;
  if (f) dm_fields_attach(t, f);
  if (d->spec->resumed) d->spec->resumed(d->spec->ud);
}

/* resume: continue from the checkpoint, if this run wrote one. */
static dm_status resume(drive *d) {
  keeper *kp = &d->kp;
  char why[PATH_LIMIT + 128] = "";
  rec_record r;
  int rc = rec_read(kp->record_path, &r, why, sizeof why);
  int have = rec_file_exists(kp->path);
  if (rc < 0) return fail(d, DM_EFORMAT, "resume: %s", why);
  if (rc == 1 && have)
    return fail(d, DM_EFORMAT, "resume: %s has no run record %s, so it was not saved by %s; "
                               "load it with %s, or delete it", kp->path, kp->record_path,
                d->spec->run_name ? d->spec->run_name : "dm_drive",
                d->spec->load_name ? d->spec->load_name : "dm_load");
  if (rc == 1) return DM_OK;                /* nothing saved yet: start afresh */
  dm_status st = check_same_run(d, &r);
  if (st != DM_OK) return st;
  /* "previous" is none only before the run's first checkpoint is in place */
  if (!have && !r.previous.valid) return DM_OK;
  if (!have)
    return fail(d, DM_EIO, "resume: %s is missing (its record %s is there)", kp->path,
                kp->record_path);
  dm_sim *t = dm_load(kp->path, why, sizeof why);
  if (!t) return fail(d, DM_EFORMAT, "resume: %s", why);
  uint64_t fp = dm_fingerprint(t);
  const rec_mark *m = fp == r.current.fp ? &r.current
                    : r.previous.valid && fp == r.previous.fp ? &r.previous : NULL;
  if (!m) {
    dm_free(t);
    if (!r.previous.valid) return DM_OK;    /* a stranger's file: this run never saved */
    return fail(d, DM_EFORMAT, "resume: %s does not match its record %s (was one of them replaced?)",
                kp->path, kp->record_path);
  }
  kp->next_call = m->next_call;
  kp->next_save = m->next_save;
  r.current = *m;
  kp->rec = r;
  kp->saved = 1;
  swap_in(d, t);
  return DM_OK;
}

/* ** The run ***************************************************************/

static dm_status call_back(const drive *d) {
  const dm_drive_spec *sp = d->spec;
  if (!sp->call) return DM_OK;
  dm_status st = sp->call(*d->sim, sp->ud);
  if (st != DM_OK) return fail(d, st, "call: stopped the run (%s)", dm_status_string(st));
  if (*d->sim == NULL) return fail(d, DM_EINVAL, "call closed the sim");
  return DM_OK;
}

/* From boundary to boundary — callbacks and saves — to the end. */
static dm_status run_boundaries(drive *d) {
  const plan *pl = &d->pl;
  keeper *kp = &d->kp;
  int deferred = kp->path != NULL;
  for (;;) {
    int calls_due = kp->next_call <= pl->chunks, saves_due = kp->next_save <= pl->saves;
    if (!calls_due && !saves_due) return DM_OK;
    double a = calls_due ? boundary(pl, pl->every, pl->chunks, kp->next_call) : HUGE_VAL;
    double b = saves_due ? boundary(pl, pl->save_every, pl->saves, kp->next_save) : HUGE_VAL;
    double target = fmin(a, b);
    dm_status st = run_to(d, target);
    if (st == DM_EINTERRUPTED && deferred) return stop(d);
    if (st != DM_OK) return st;
    if (a == target) {
      kp->next_call++;
      if ((st = call_back(d)) != DM_OK) return st;
    }
    if (b == target) {
      kp->next_save++;
      if ((st = save_checkpoint(d)) != DM_OK) return st;
    }
    if (deferred && interrupted(d)) return stop(d);
  }
}

dm_status dm_drive(dm_sim **sim, const dm_drive_spec *spec, dm_run_stats *stats, char *err,
                   size_t errlen) {
  drive d;
  memset(&d, 0, sizeof d);
  d.sim = sim;
  d.spec = spec;
  d.err = err;
  d.errlen = errlen;
  if (errlen) err[0] = '\0';
  if (sim == NULL || *sim == NULL || spec == NULL)
    return fail(&d, DM_EINVAL, "dm_drive: no simulation or no spec");
  dm_status st = check_spec(&d);
  if (st == DM_OK) st = check_checkpoint_file(&d);
  if (st == DM_OK) st = make_plan(&d);
  if (st != DM_OK) return st;
  keeper_init(&d);
  dm_totals t0 = *dm_totals_get(*sim);
  if (spec->resume && (st = resume(&d)) != DM_OK) return st;
  if (d.kp.path && !d.kp.saved && (st = start_record(&d)) != DM_OK) return st;
  if ((st = run_boundaries(&d)) != DM_OK) return st;
  if (stats) dm_run_stats_since(*sim, &t0, stats);
  return DM_OK;
}
