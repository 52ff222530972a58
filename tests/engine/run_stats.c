/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** run_stats.c — the statistics of a stretch of run (dm_run_stats_since).
**
** Counts are differences of the totals, exactly; collisions per particle
** 2 C / N.  The pressure of an elastic hard-disk gas in a periodic box
** obeys the equation of state, here Henderson's (Mol. Phys. 30, 971
** (1975)), Z = P A / (N T) = (1 + eta^2 / 8) / (1 - eta)^2, good to 0.1 %
** at eta = 0.1, with T = E / N in two dimensions.  The tolerance, 1 %,
** covers the finite N (a few 1/N) and the noise of the collisional part
** (about (Z - 1) / sqrt(C) relative).
*/
#include <math.h>
#include "check.h"

int main(void) {
  check_setup u;
  double eta = 0.1;
  check_setup_gas(&u, 600, eta, 1);
  dm_sim *s = check_make(&u);
  if (!s) return 1;
  CHECK(check_run_collisions(s, 60000) == DM_OK, "equilibrates");
  dm_totals t0 = *dm_totals_get(s);
  CHECK(check_run_collisions(s, 600000) == DM_OK, "runs");
  dm_run_stats r;
  dm_run_stats_since(s, &t0, &r);
  const dm_totals *t1 = dm_totals_get(s);
  CHECK(r.collisions == t1->collisions - t0.collisions && r.collisions >= 600000, "collisions");
  CHECK(r.events == t1->events - t0.events && r.time == t1->time - t0.time, "events and time");
  CHECK(r.per_particle == 2.0 * (double)r.collisions / 600, "per particle = 2 C / N");
  CHECK(r.energy_in == 0 && r.energy_lost == 0, "elastic and closed: no energy in or out");
  double w, h;
  dm_box(s, &w, &h);
  double Z = 0.5 * (r.pressure[0][0] + r.pressure[1][1]) * w * h / dm_kinetic_energy(s);
  double henderson = (1 + eta * eta / 8) / ((1 - eta) * (1 - eta));
  CHECK(fabs(Z / henderson - 1) < 0.01, "Z = %.5f, Henderson %.5f", Z, henderson);
  fprintf(stderr, "Z = %.5f, Henderson %.5f\n", Z, henderson);
  CHECK(r.pressure[0][1] == r.pressure[1][0], "symmetric");
  CHECK(fabs(r.pressure[0][1]) < 0.01 * r.pressure[0][0], "no shear stress at rest: %g", r.pressure[0][1]);
  dm_free(s);
  return check_done();
}
