/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** determinism.c — a run is a function of its configuration and seed,
** bit for bit.
**
** Identities (exact, so compared with memcmp / ==, no tolerance):
**   1. two simulations made from the same configuration and seed and run
**      for 10^5 collisions end in the same state: the same time, kinetic
**      energy, totals (every field of dm_totals) and, for every particle,
**      the same position, velocity and species;
**   2. cutting the run into pieces by collision count (several dm_run
**      calls of uneven lengths, 1 collision to tens of thousands), or by
**      event count, gives that same state: the engine stops only between
**      events and a stop changes nothing.  Reading the state between the
**      pieces (dm_counts, dm_temperature, dm_kinetic_energy, dm_momentum,
**      dm_overlaps, dm_particle) must not change the trajectory either;
**   3. a different seed gives a different run (different initial state,
**      different final state and totals).
** Runs cut by *time* are not compared: a stop at a time splits the
** kinetic integral into two products, which round differently.
**
** Two configurations, to cover the code paths: the paper's box (mixture,
** alpha = 0.9, saw-tooth walls, a separator, elastic sides; N = 200) and
** a dense elastic periodic gas (N = 1000, packing 0.3).
*/
#include <math.h>
#include <stdlib.h>
#include "check.h"

#define TOTAL 100000

typedef struct {
  double x, y, vx, vy;
  int species;
} state;

static state *snap(const dm_sim *s) {
  long n = dm_count(s);
  state *p = calloc((size_t)n, sizeof *p);   /* calloc: the padding is zero too */
  for (long i = 0; i < n; i++)
    dm_particle(s, i, &p[i].x, &p[i].y, &p[i].vx, &p[i].vy, &p[i].species);
  return p;
}

/* Everything one can read, to show that reading changes nothing. */
static void look(const dm_sim *s) {
  long c[64];
  double T, Tx, Ty, px, py;
  state *p = snap(s);
  if (dm_ncompartments(s) * dm_nspecies(s) <= 64) dm_counts(s, c);
  dm_temperature(s, -1, -1, &T, &Tx, &Ty);
  dm_temperature(s, 0, 0, &T, &Tx, &Ty);
  (void)dm_kinetic_energy(s);
  dm_momentum(s, &px, &py);
  (void)dm_overlaps(s);
  free(p);
}

/* 0: the same as a; 1: it differs. */
static int differs(const dm_sim *a, const dm_sim *b, const char *label, int report) {
  long n = dm_count(a);
  if (n != dm_count(b)) return 1;
  state *pa = snap(a), *pb = snap(b);
  long bad = 0;
  for (long i = 0; i < n; i++) bad += memcmp(&pa[i], &pb[i], sizeof pa[i]) != 0;
  int d = bad || dm_time(a) != dm_time(b) || dm_kinetic_energy(a) != dm_kinetic_energy(b) ||
          memcmp(dm_totals_get(a), dm_totals_get(b), sizeof(dm_totals)) != 0;
  if (d && report)
    fprintf(stderr, "%s: %ld of %ld particles differ; time %.17g vs %.17g; collisions %llu vs "
            "%llu\n", label, bad, n, dm_time(a), dm_time(b),
            (unsigned long long)dm_totals_get(a)->collisions,
            (unsigned long long)dm_totals_get(b)->collisions);
  free(pa);
  free(pb);
  return d;
}

static void one(const char *label, check_setup *u) {
  dm_sim *whole = check_make(u), *twin = check_make(u), *cut = check_make(u), *byev = check_make(u);
  CHECK(whole && twin && cut && byev, "%s: make", label);
  if (!whole || !twin || !cut || !byev) return;
  CHECK(!differs(whole, cut, label, 1), "%s: the same seed makes the same initial state", label);

  CHECK(check_run_collisions(whole, TOTAL) == DM_OK, "%s: run: %s", label, dm_error(whole));
  CHECK(check_run_collisions(twin, TOTAL) == DM_OK, "%s: run: %s", label, dm_error(twin));
  CHECK(!differs(whole, twin, "same seed, one run each", 1), "%s: two runs from the same seed "
        "differ", label);

  /* Pieces of uneven length, looked at in between. */
  static const uint64_t piece[] = {1, 2, 997, 12345, 3, 40000, 7777};
  uint64_t done = 0;
  for (size_t k = 0; k < sizeof piece / sizeof piece[0]; k++) {
    CHECK(check_run_collisions(cut, piece[k]) == DM_OK, "%s: piece: %s", label, dm_error(cut));
    CHECK(dm_totals_get(cut)->collisions == done + piece[k], "%s: a run for %llu collisions "
          "stops at exactly that count", label, (unsigned long long)piece[k]);
    done += piece[k];
    look(cut);
  }
  CHECK(check_run_collisions(cut, TOTAL - done) == DM_OK, "%s: last piece: %s", label,
        dm_error(cut));
  CHECK(!differs(whole, cut, "cut by collisions", 1), "%s: a run cut into %zu pieces by "
        "collisions differs from one run", label, sizeof piece / sizeof piece[0] + 1);

  /* Cut by events, up to the events the whole run took, then by collisions
     (a run that stops on an event count may stop between two collisions). */
  uint64_t ev_total = dm_totals_get(whole)->events;
  for (int k = 1; k <= 9; k++) {
    dm_limits lim = {0};
    lim.events = ev_total * (uint64_t)k / 10 + (uint64_t)k;
    CHECK(dm_run(byev, &lim) == DM_OK, "%s: run by events: %s", label, dm_error(byev));
    CHECK(dm_totals_get(byev)->events == lim.events, "%s: a run stops at its event count",
          label);
    look(byev);
  }
  dm_limits lim = {0};
  lim.collisions = TOTAL;
  CHECK(dm_run(byev, &lim) == DM_OK, "%s: finish: %s", label, dm_error(byev));
  CHECK(!differs(whole, byev, "cut by events", 1), "%s: a run cut by events differs from one "
        "run", label);

  /* Another seed: another run. */
  unsigned long seed = u->c.seed;
  u->c.seed = seed + 1;
  dm_sim *other = check_make(u);
  u->c.seed = seed;
  CHECK(other != NULL, "%s: make", label);
  if (other) {
    dm_sim *fresh = check_make(u);
    CHECK(fresh && differs(fresh, other, label, 0), "%s: another seed, another initial state",
          label);
    CHECK(check_run_collisions(other, TOTAL) == DM_OK, "%s: run: %s", label, dm_error(other));
    CHECK(differs(whole, other, label, 0), "%s: another seed, the same run", label);
    CHECK(dm_time(whole) != dm_time(other) &&
          dm_totals_get(whole)->virial[0][0] != dm_totals_get(other)->virial[0][0],
          "%s: another seed, the same time and virial", label);
    dm_free(fresh);
    dm_free(other);
  }
  printf("%s: %llu collisions, %llu events, t = %.17g: identical when run whole, twice, cut by "
         "collisions and by events\n", label, (unsigned long long)dm_totals_get(whole)->collisions,
         (unsigned long long)dm_totals_get(whole)->events, dm_time(whole));
  dm_free(whole);
  dm_free(twin);
  dm_free(cut);
  dm_free(byev);
}

int main(void) {
  check_setup u;
  check_setup_paper(&u, 200, 3, 0.9, 5);
  one("paper box", &u);
  check_setup_gas(&u, 1000, 0.3, 1);
  u.c.seed = 9;
  one("dense periodic gas", &u);
  return check_done();
}
