/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** tc.c — the TC model's duration, advised: the policy that demon watch
** uses when a class lowers α, and that scripts can use too (sim:advised_tc).
**
** The TC model (Luding & McNamara) makes a collision elastic when a
** partner collided less than tc before.  tc must be short beside the
** time τ between two collisions of one grain, or it changes the
** dissipation of the gas (every collision within tc of the last one is
** elastic); and long enough to break the chains of collisions a
** cluster piles up in a vanishing time.  A hundredth of τ does both in
** the view's lessons (docs/watch.md, "When the grains stick together");
** if the grains stick together even so, ten times as much, but never
** more than a tenth of τ, beyond which the gas would no longer be the
** inelastic one asked for.
*/
#include <math.h>
#include "demon.h"

double dm_mean_free_time(const dm_sim *s) {
  uint64_t c = dm_totals_get(s)->collisions;
  double t = dm_time(s);
  if (c > 0 && t > 0) return (double)dm_count(s) * t / (2.0 * (double)c);
  return dm_crossing_time(s);
}

double dm_tc_advised(double tau, double tc) {
  if (!(tau > 0) || !isfinite(tau)) return 0;
  double base = DM_TC_FRACTION * tau;
  if (tc < base) return base;
  return fmin(10 * tc, fmax(tc, DM_TC_MAX_FRACTION * tau));
}
