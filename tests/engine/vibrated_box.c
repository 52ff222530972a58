/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** vibrated_box.c — the paper's set-up: a binary mixture between two
** saw-tooth walls with a separator.  The energy balance closes to
** round-off (E(t) - E(0) = injected - dissipated), no disk overlaps
** another or cuts a wall, every saw-tooth hit injects v0 . dp, and the
** momentum given to the walls balances the particles' momentum change.
*/
#include <math.h>
#include "check.h"

int main(void) {
  check_setup u;
  check_setup_paper(&u, 1000, 3, 0.9, 7);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make");
  if (!s) return check_done();
  double e0 = dm_kinetic_energy(s), px0, py0;
  dm_momentum(s, &px0, &py0);
  for (int chunk = 0; chunk < 20; chunk++) {
    CHECK(check_run_collisions(s, 10000) == DM_OK, "run: %s", dm_error(s));
    const dm_totals *t = dm_totals_get(s);
    double e = dm_kinetic_energy(s);
    double scale = t->energy_in + t->energy_lost + e0;
    /* each event adds one rounding of relative size 1e-16 to the sums */
    CHECK(fabs((e - e0) - (t->energy_in - t->energy_lost)) < 1e-11 * scale,
          "energy balance: dE = %.17g, in - lost = %.17g", e - e0, t->energy_in - t->energy_lost);
    CHECK(dm_overlaps(s) == 0, "overlaps: %ld", dm_overlaps(s));
  }
  const dm_totals *t = dm_totals_get(s);
  CHECK(t->hits[DM_HIT_BOTTOM] > 0 && t->hits[DM_HIT_TOP] > 0 && t->hits[DM_HIT_FACE] > 0 &&
        t->hits[DM_HIT_TIP] > 0, "every kind of wall is hit");
  /* Saw-tooth: energy in = v0 * (momentum given by the particles to the
     walls, with sign): bottom pushes up (particle gains +dp_y), top down. */
  double v0 = 1;
  double pin = -t->wall_impulse[DM_BOTTOM][1] + t->wall_impulse[DM_TOP][1];
  CHECK(fabs(t->energy_in - v0 * pin) < 1e-9 * t->energy_in, "energy in %.17g vs v0 dp %.17g",
        t->energy_in, v0 * pin);
  /* Momentum: the particles' change equals minus what the walls got. */
  double px, py, wx = 0, wy = 0;
  dm_momentum(s, &px, &py);
  for (int k = 0; k < DM_NSIDES; k++) {
    wx += t->wall_impulse[k][0];
    wy += t->wall_impulse[k][1];
  }
  uint64_t faces[2], tips[2];
  double imp[2];
  dm_separator_stats(s, 0, faces, tips, imp);
  wx += imp[0];
  wy += imp[1];
  double scale = fabs(t->wall_impulse[DM_BOTTOM][1]) + 1;
  CHECK(fabs((py - py0) + wy) < 1e-9 * scale, "y momentum: particles %.17g, walls %.17g",
        py - py0, wy);
  CHECK(fabs((px - px0) + wx) < 1e-9 * scale, "x momentum: particles %.17g, walls %.17g",
        px - px0, wx);
  CHECK(faces[0] + faces[1] == t->hits[DM_HIT_FACE] && tips[0] + tips[1] == t->hits[DM_HIT_TIP],
        "separator counters add up");
  CHECK(tips[1] == 0, "the top end of the separator is on the ceiling: no tip there");
  long counts[4];
  dm_counts(s, counts);
  CHECK(counts[0] + counts[1] + counts[2] + counts[3] == 1000, "counts add up");
  dm_free(s);
  return check_done();
}
