/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** event_calendar.c — the bucket-queue calendar (src/engine/calendar.c)
** against a brute-force reference.
**
** What.  The calendar must behave as a priority queue of (key, id) pairs
** with ties broken by id: after every operation, cal_top() must be the
** filed entry with the least (key, id), or -1 when nothing is filed.  The
** reference keeps the keys in a plain array and finds that minimum by a
** linear scan; the two are compared after every one of ~10^5 random
** operations per scenario: pops (cal_top, then the popped entry is given
** a later key, as the engine does after carrying out an event), updates,
** removals and re-insertions, and now and then a cal_rebuild with all
** keys filed again (as schedule_all does).  Keys include ties (time steps
** of 0 and quantised steps), NEVER, steps from a hair to thousands of
** bucket turns, keys so far ahead that their bucket number leaves the
** 64-bit range, and bucket widths (cal_rebuild horizons) from 1e-12 to
** 1e12, 0 and infinity.  Three special scenarios: everything far in the
** future (only whole empty turns between events), every key NEVER, and
** keys landing one to three turns ahead (the overflow list).
**
** Why no tolerance.  The calendar only compares keys, it never computes
** with them, so the popped id must be exactly the reference's; the popped
** keys must be non-decreasing exactly (every key is set >= the last one
** popped).
*/
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include "check.h"
#include "sim.h"

/* ** A small deterministic generator (splitmix64) ************************ */

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static uint64_t rnd64(void) {
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
static double rnd(void) { return (double)(rnd64() >> 11) * 0x1.0p-53; } /* [0, 1) */
static long rnd_int(long n) { return (long)(rnd64() % (uint64_t)n); }

/* ** The reference ******************************************************** */

typedef struct {
  long n;
  double *key;
  int *filed;
} ref_queue;

static int32_t ref_top(const ref_queue *r) {
  int32_t best = -1;
  for (long i = 0; i < r->n; i++) {
    if (!r->filed[i]) continue;
    if (best < 0 || r->key[i] < r->key[best]) best = (int32_t)i; /* ties: lower id kept */
  }
  return best;
}

static long ref_count(const ref_queue *r) {
  long k = 0;
  for (long i = 0; i < r->n; i++) k += r->filed[i];
  return k;
}

/* ** One scenario ********************************************************** */

typedef enum {
  MIX,          /* everything at once */
  FAR,          /* every step far beyond a turn of the buckets */
  ALL_NEVER,    /* every key NEVER, then finite keys come back */
  NEAR_TURN     /* steps of one to three turns: the overflow list */
} scenario;

typedef struct {
  calendar c;
  ref_queue r;
  double now;           /* the last key popped */
  double horizon;
  long mismatches, disorder, badcount;
  char first[512];      /* the first mismatch, described */
} bench;

static double turn_of(const calendar *c) { return (double)c->nbucket / c->inv_width; }

/* A step ahead of now, drawn from a mixture of scales. */
static double draw_step(bench *b, scenario sc) {
  double turn = turn_of(&b->c), u = rnd();
  switch (sc) {
  case FAR: return turn * (2 + 1e3 * rnd());
  case NEAR_TURN: return turn * (0.9 + 2.2 * rnd());
  case ALL_NEVER: return u < 0.7 ? NEVER : turn * 0.1 * rnd();
  case MIX: break;
  }
  if (u < 0.08) return 0;                                    /* a tie with now */
  if (u < 0.20) return 0.25 * (double)rnd_int(4);            /* quantised: ties */
  if (u < 0.55) return -log1p(-rnd());                       /* exponential, mean 1 */
  if (u < 0.80) return turn * pow(10, -3 + 6 * rnd());       /* 1e-3 .. 1e3 turns */
  if (u < 0.88) return pow(10, 3 + 9 * rnd());               /* far ahead */
  if (u < 0.91) return 1e300;                                /* beyond the 64-bit buckets */
  return NEVER;
}

static void fail_once(bench *b, const char *what, const char *name, long step, int32_t got,
                      int32_t want) {
  if (b->first[0]) return;
  snprintf(b->first, sizeof b->first,
           "%s: %s at step %ld: cal_top = %d (key %.17g), reference = %d (key %.17g); "
           "now %.17g, n %ld, width %.3g, nbucket %ld",
           name, what, step, (int)got, got >= 0 ? b->r.key[got] : NAN, (int)want,
           want >= 0 ? b->r.key[want] : NAN, b->now, b->r.n, 1 / b->c.inv_width,
           b->c.nbucket);
}

/* Is `got` an acceptable top when the reference says `want`?  The same
   id; or, when the least key is NEVER, any filed entry whose key is NEVER
   (the engine stops at a NEVER top, so which one is immaterial; among
   finite keys the order of ties is part of the contract). */
static int same_top(const ref_queue *r, int32_t got, int32_t want) {
  if (got == want) return 1;
  return want >= 0 && got >= 0 && got < r->n && r->filed[got] && r->key[want] == NEVER &&
         r->key[got] == NEVER;
}

static void compare(bench *b, const char *name, long step) {
  int32_t got = cal_top(&b->c), want = ref_top(&b->r);
  if (!same_top(&b->r, got, want)) {
    b->mismatches++;
    fail_once(b, "wrong top", name, step, got, want);
  }
  if (b->c.count != ref_count(&b->r)) {
    b->badcount++;
    fail_once(b, "wrong count", name, step, got, want);
  }
}

static void set_key(bench *b, int32_t id, double key) {
  cal_set(&b->c, id, key);
  b->r.key[id] = key;
  b->r.filed[id] = 1;
}

/* Empty the calendar and file every entry of the reference again, as
   schedule_all does after predicting every event. */
static void rebuild(bench *b) {
  cal_rebuild(&b->c, b->r.n, b->horizon);
  for (long i = 0; i < b->r.n; i++)
    if (b->r.filed[i]) cal_set(&b->c, (int32_t)i, b->r.key[i]);
}

static void run(long n, double horizon, scenario sc, long steps, const char *name) {
  bench b;
  memset(&b, 0, sizeof b);
  b.horizon = horizon;
  b.r.n = n;
  b.r.key = calloc((size_t)n, sizeof *b.r.key);
  b.r.filed = calloc((size_t)n, sizeof *b.r.filed);
  CHECK(b.r.key && b.r.filed && cal_init(&b.c, n) == 0 && cal_rebuild(&b.c, n, horizon) == 0,
        "%s: setup", name);
  if (!b.r.key || !b.r.filed) return;
  for (long i = 0; i < n; i++) {
    double k = sc == ALL_NEVER ? NEVER : sc == FAR ? draw_step(&b, FAR) : draw_step(&b, MIX);
    set_key(&b, (int32_t)i, k);
  }
  compare(&b, name, -1);
  double last_key = -INFINITY;
  int32_t last_id = -1;
  for (long step = 0; step < steps; step++) {
    double u = rnd();
    if (u < 0.6) {                                  /* pop, then advance the popped one */
      int32_t id = cal_top(&b.c), want = ref_top(&b.r);
      if (!same_top(&b.r, id, want)) {
        b.mismatches++;
        fail_once(&b, "wrong pop", name, step, id, want);
      }
      if (id >= 0) {
        double k = b.r.key[id];
        if (k < last_key) {
          b.disorder++;
          fail_once(&b, "popped key went back in time", name, step, id, last_id);
        }
        if (isfinite(k)) {            /* a NEVER on top means "nothing will happen" */
          last_key = b.now = k;
          last_id = id;
        }
        set_key(&b, id, b.now + draw_step(&b, sc));
      }
    } else if (u < 0.85) {                          /* update any entry */
      set_key(&b, (int32_t)rnd_int(n), b.now + draw_step(&b, sc));
    } else if (u < 0.97) {                          /* remove one */
      int32_t id = (int32_t)rnd_int(n);
      cal_remove(&b.c, id);
      b.r.filed[id] = 0;
    } else if (u < 0.995) {                         /* re-file a removed one */
      int32_t id = (int32_t)rnd_int(n);
      if (!b.r.filed[id]) set_key(&b, id, b.now + draw_step(&b, sc));
    } else {
      rebuild(&b);
    }
    compare(&b, name, step);
  }
  /* Drain: pop everything that is finite in order, removing it. */
  for (;;) {
    int32_t id = cal_top(&b.c), want = ref_top(&b.r);
    if (!same_top(&b.r, id, want)) {
      b.mismatches++;
      fail_once(&b, "wrong pop while draining", name, steps, id, want);
      break;
    }
    if (id < 0) break;
    if (b.r.key[id] < last_key) b.disorder++;
    if (isfinite(b.r.key[id])) last_key = b.r.key[id];
    cal_remove(&b.c, id);
    b.r.filed[id] = 0;
  }
  CHECK(b.mismatches == 0 && b.badcount == 0 && b.disorder == 0,
        "%s (n %ld, horizon %g): %ld wrong tops, %ld wrong counts, %ld out of order; first: %s",
        name, n, horizon, b.mismatches, b.badcount, b.disorder, b.first);
  cal_free(&b.c);
  free(b.r.key);
  free(b.r.filed);
}

/* ** Hand-made cases ******************************************************* */

/* n equal keys come out in increasing id, whatever the width. */
static void ties(long n, double horizon) {
  calendar c;
  CHECK(cal_init(&c, n) == 0 && cal_rebuild(&c, n, horizon) == 0, "ties: setup");
  for (long i = n - 1; i >= 0; i--) cal_set(&c, (int32_t)i, 3.5);
  long ok = 1;
  for (long i = 0; i < n; i++) {
    int32_t id = cal_top(&c);
    if (id != i) ok = 0;
    if (id >= 0) cal_set(&c, id, 7.25);          /* advance: later than all the ties */
  }
  for (long i = 0; i < n; i++) {                 /* the second round of ties, again by id */
    int32_t id = cal_top(&c);
    if (id != i) ok = 0;
    if (id >= 0) cal_remove(&c, id);
  }
  CHECK(ok && cal_top(&c) == -1, "ties (n %ld, horizon %g) must come out by id", n, horizon);
  cal_free(&c);
}

/* Every key NEVER: some entry is on top (not -1: they are filed); when
   one key becomes finite again it must be the top, and when every other
   one is removed, the one left. */
static void all_never(long n, double horizon) {
  calendar c;
  CHECK(cal_init(&c, n) == 0 && cal_rebuild(&c, n, horizon) == 0, "never: setup");
  for (long i = 0; i < n; i++) cal_set(&c, (int32_t)i, NEVER);
  int32_t t1 = cal_top(&c);
  CHECK(t1 >= 0 && t1 < n, "all NEVER (n %ld): top %d, expected an entry", n, (int)t1);
  if (t1 >= 0) cal_set(&c, t1, NEVER);           /* "advancing" a NEVER leaves it NEVER */
  t1 = cal_top(&c);
  CHECK(t1 >= 0 && t1 < n, "all NEVER: still an entry on top after re-setting it");
  long j = n - 1;
  cal_set(&c, (int32_t)j, 12.0);                 /* one particle starts moving */
  int32_t t2 = cal_top(&c);
  CHECK(t2 == j, "all NEVER then key %ld = 12 (n %ld, horizon %g): top %d, expected %ld", j, n,
        horizon, (int)t2, j);
  for (long i = 0; i < n - 1; i++) cal_remove(&c, (int32_t)i);
  cal_set(&c, (int32_t)j, NEVER);
  t2 = cal_top(&c);
  CHECK(t2 == j, "all NEVER, one left: top %d, expected %ld", (int)t2, j);
  cal_remove(&c, (int32_t)j);
  CHECK(cal_top(&c) == -1 && c.count == 0, "all removed: top -1");
  cal_free(&c);
}

/* One entry far in the future of the buckets: the top must be found after
   whole empty turns, and -1 once it is removed. */
static void lone_far(double horizon, double key) {
  calendar c;
  CHECK(cal_init(&c, 4) == 0 && cal_rebuild(&c, 4, horizon) == 0, "lone: setup");
  cal_set(&c, 2, key);
  int32_t t = cal_top(&c);
  CHECK(t == 2, "a lone key %g (horizon %g, width %g, nbucket %ld): top %d, expected 2", key,
        horizon, 1 / c.inv_width, c.nbucket, (int)t);
  cal_remove(&c, 2);
  CHECK(cal_top(&c) == -1, "an empty calendar has no top");
  cal_free(&c);
}

/* The engine's pattern for a lone particle: an event just after the
   start, then one a little more than a turn later. */
static void pop_then_beyond_turn(double factor) {
  calendar c;
  CHECK(cal_init(&c, 1) == 0 && cal_rebuild(&c, 1, 0.05) == 0, "beyond: setup");
  cal_set(&c, 0, 0.05);
  int32_t t = cal_top(&c);
  CHECK(t == 0, "first pop");
  double later = 0.05 + factor * turn_of(&c);
  cal_set(&c, 0, later);
  t = cal_top(&c);
  CHECK(t == 0, "a lone entry set %.3g turns ahead after a pop (key %g, width %g): top %d, "
        "expected 0", factor, later, 1 / c.inv_width, (int)t);
  cal_free(&c);
}

int main(void) {
  /* Hand-made cases. */
  static const double horizons[] = {0, 1e-12, 1e-6, 1e-2, 1, 1e2, 1e6, 1e12, INFINITY};
  const int nh = (int)(sizeof horizons / sizeof *horizons);
  for (int h = 0; h < nh; h++) {
    ties(1, horizons[h]);
    ties(37, horizons[h]);
    all_never(1, horizons[h]);
    all_never(20, horizons[h]);
    lone_far(horizons[h], 1.0);
    lone_far(horizons[h], 1e9);
    lone_far(horizons[h], 1e300);
  }
  for (double f = 0.5; f <= 4.0; f += 0.25) pop_then_beyond_turn(f);

  /* Random operations against the reference. */
  static const long sizes[] = {1, 2, 7, 16, 17, 100, 300};
  for (int k = 0; k < (int)(sizeof sizes / sizeof *sizes); k++) {
    long n = sizes[k];
    long steps = n >= 100 ? 20000 : 60000;
    for (int h = 0; h < nh; h++) run(n, horizons[h], MIX, steps, "mixed keys");
    run(n, 1, FAR, steps / 4, "far future");
    run(n, 1e-6, FAR, steps / 4, "far future, narrow buckets");
    run(n, 1, NEAR_TURN, steps / 2, "one to three turns ahead");
    run(n, 1, ALL_NEVER, steps / 4, "mostly NEVER");
  }
  return check_done();
}
