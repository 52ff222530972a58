/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** compartments.c — exact compartment populations and the flux tallies.
**
** The engine keeps every compartment's population per species through
** "gate" events (a centre passing through an opening).  Checked:
**  - the kept counts equal the counts from the positions at every sample,
**    but for particles within 1e-9 of a boundary, whose side is decided
**    by round-off (a gate at this very instant);
**  - exact bookkeeping of the flux tallies: the time tallied over all
**    populations is the elapsed time; the departures tallied are the gate
**    crossings; and with two compartments, departures from the left minus
**    departures from the right equal the loss of the left compartment;
**  - in a ring of three compartments (periodic sides), the same counts.
*/
#include <math.h>
#include <stdlib.h>
#include "check.h"

static int near_boundary(const dm_sim *s, double x) {
  for (int k = 0; k < dm_nseparators(s); k++)
    if (fabs(x - dm_separator_get(s, k).x) < 1e-9) return 1;
  return 0;
}

static long count_mismatches(const dm_sim *s) {
  int nc = dm_ncompartments(s), ns = dm_nspecies(s);
  long *kept = calloc((size_t)nc * ns, sizeof *kept), *seen = calloc((size_t)nc * ns, sizeof *seen);
  long hair = 0, bad = 0;
  dm_counts(s, kept);
  for (long i = 0; i < dm_count(s); i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    if (near_boundary(s, x)) hair++;
    seen[dm_compartment_of(s, x) * ns + k]++;
  }
  for (int q = 0; q < nc * ns; q++) bad += labs(kept[q] - seen[q]);
  free(kept);
  free(seen);
  return bad > 2 * hair ? bad : 0;
}

static void two_compartments(void) {
  check_setup u;
  check_setup_gas(&u, 600, 0.015, 0);          /* one species, in the paper's box */
  check_setup_paper_box(&u, 0.9);
  dm_sim *s = check_make(&u);
  CHECK(dm_flux_nmax(s) == -1, "the flux tallies are off by default");
  CHECK(dm_flux_enable(s, 1) == DM_OK && dm_flux_nmax(s) == 600, "flux tallies on");
  long c0[2], c1[2];
  dm_counts(s, c0);
  double t0 = dm_time(s);
  uint64_t g0 = dm_totals_get(s)->gate_crossings;
  long bad = 0;
  for (int k = 0; k < 1000; k++) {
    dm_limits lim = {0};
    lim.events = dm_totals_get(s)->events + 1013;
    CHECK(dm_run(s, &lim) == DM_OK, "run");
    bad += count_mismatches(s) > 0;
  }
  CHECK(bad == 0, "kept counts agree with positions (%ld samples disagree)", bad);
  dm_counts(s, c1);
  long m = dm_flux_nmax(s);
  double *tt = malloc((size_t)(m + 1) * sizeof *tt), *out = malloc((size_t)(m + 1) * sizeof *out);
  double time = 0, out0 = 0, out1 = 0;
  dm_flux_get(s, 0, -1, tt, out);
  for (long n = 0; n <= m; n++) {
    time += tt[n];
    out0 += out[n];
  }
  dm_flux_get(s, 1, -1, tt, out);
  for (long n = 0; n <= m; n++) out1 += out[n];
  uint64_t gates = dm_totals_get(s)->gate_crossings - g0;
  CHECK(fabs(time - (dm_time(s) - t0)) < 1e-9 * dm_time(s), "time tallied %.17g vs %.17g", time,
        dm_time(s) - t0);
  CHECK(out0 + out1 == (double)gates, "departures %g + %g = gate crossings %llu", out0, out1,
        (unsigned long long)gates);
  CHECK(out0 - out1 == (double)(c0[0] - c1[0]), "left lost %ld, departures left - right %g",
        c0[0] - c1[0], out0 - out1);
  CHECK(gates > 1000, "particles do pass through the opening (%llu)", (unsigned long long)gates);
  free(tt);
  free(out);
  dm_free(s);
}

static void ring(void) {
  check_setup u;
  check_setup_gas(&u, 600, 0.03, 1);
  u.c.walls[DM_BOTTOM].kind = u.c.walls[DM_TOP].kind = DM_WALL_ELASTIC;
  for (int k = 0; k < 3; k++) {
    u.sep[k].x = (0.2 + 0.3 * k) * u.c.width;
    u.sep[k].y_from = 0.3 * u.c.height;
    u.sep[k].y_to = u.c.height;
  }
  u.c.nseparators = 3;
  dm_sim *s = check_make(&u);
  CHECK(dm_ncompartments(s) == 3, "three separators in a ring make three compartments");
  long bad = 0;
  for (int k = 0; k < 500; k++) {
    dm_limits lim = {0};
    lim.events = dm_totals_get(s)->events + 1013;
    CHECK(dm_run(s, &lim) == DM_OK, "run");
    bad += count_mismatches(s) > 0;
  }
  CHECK(bad == 0, "ring: kept counts agree with positions (%ld samples disagree)", bad);
  CHECK(dm_totals_get(s)->gate_crossings > 1000, "ring: particles pass");
  dm_free(s);
}

int main(void) {
  two_compartments();
  ring();
  return check_done();
}
