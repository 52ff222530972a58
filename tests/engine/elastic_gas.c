/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** elastic_gas.c — an elastic hard-disk gas keeps energy and momentum to
** round-off over a million collisions and never overlaps, at low and high
** density, in a periodic box and in a closed one.
*/
#include <math.h>
#include "check.h"

static void one(long n, double packing, int periodic, uint64_t collisions) {
  check_setup u;
  check_setup_gas(&u, n, packing, periodic);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make n=%ld packing=%g", n, packing);
  if (!s) return;
  CHECK(dm_overlaps(s) == 0, "initial overlaps at packing %g: %ld", packing, dm_overlaps(s));
  double e0 = dm_kinetic_energy(s), px0, py0;
  dm_momentum(s, &px0, &py0);
  CHECK(fabs(e0 - (double)n) < 1e-9 * n, "initial energy %.17g, expected N T = %ld", e0, n);
  for (int chunk = 0; chunk < 10; chunk++) {
    dm_status st = check_run_collisions(s, collisions / 10);
    CHECK(st == DM_OK, "run: %s", dm_error(s));
    CHECK(dm_overlaps(s) == 0, "overlaps after chunk %d at packing %g: %ld", chunk, packing,
          dm_overlaps(s));
  }
  double e1 = dm_kinetic_energy(s), px1, py1;
  dm_momentum(s, &px1, &py1);
  /* Round-off: each collision changes E by ~1e-16 relative, randomly:
     after 1e6 collisions ~1e-13; allow 1e-10. */
  CHECK(fabs(e1 - e0) < 1e-10 * e0, "energy drift %.3g relative (packing %g, periodic %d)",
        (e1 - e0) / e0, packing, periodic);
  if (periodic)
    CHECK(fabs(px1 - px0) < 1e-9 * sqrt((double)n) && fabs(py1 - py0) < 1e-9 * sqrt((double)n),
          "momentum drift %.3g %.3g", px1 - px0, py1 - py0);
  const dm_totals *t = dm_totals_get(s);
  CHECK(t->energy_lost == 0 && t->energy_in == 0, "elastic: nothing lost or injected");
  CHECK(t->collisions >= collisions, "collisions %llu", (unsigned long long)t->collisions);
  dm_free(s);
}

int main(void) {
  one(1000, 0.015, 1, 1000000);
  one(1000, 0.3, 1, 1000000);
  one(500, 0.6, 1, 300000);
  one(1000, 0.1, 0, 500000);
  return check_done();
}
