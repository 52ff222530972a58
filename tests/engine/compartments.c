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
**  - in a ring (periodic sides) of three compartments, of two of which one
**    holds the seam by three quarters of the ring, and of one separator
**    alone (one compartment), the same counts, and a clock that goes on.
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

/* A ring (periodic sides) of separators at fractions xs of its width,
   each from 0.3 of the height to the ceiling (an opening below). */
static void ring(const char *name, int nsep, const double *xs) {
  check_setup u;
  check_setup_gas(&u, 600, 0.03, 1);
  u.c.walls[DM_BOTTOM].kind = u.c.walls[DM_TOP].kind = DM_WALL_ELASTIC;
  for (int k = 0; k < nsep; k++) {
    u.sep[k].x = xs[k] * u.c.width;
    u.sep[k].y_from = 0.3 * u.c.height;
    u.sep[k].y_to = u.c.height;
  }
  u.c.nseparators = nsep;
  dm_sim *s = check_make(&u);
  CHECK(dm_ncompartments(s) == nsep, "%s: %d separators in a ring make as many compartments", name,
        nsep);
  long bad = 0, still = 0;
  for (int k = 0; k < 500; k++) {
    dm_limits lim = {0};
    lim.events = dm_totals_get(s)->events + 1013;
    double t = dm_time(s);
    CHECK(dm_run(s, &lim) == DM_OK, "%s: run (%s)", name, dm_error(s));
    bad += count_mismatches(s) > 0;
    still += !(dm_time(s) > t);   /* 1013 events of a gas, all at one instant: a loop */
  }
  CHECK(bad == 0, "%s: kept counts agree with positions (%ld samples disagree)", name, bad);
  CHECK(dm_totals_get(s)->gate_crossings > 1000, "%s: particles pass", name);
  CHECK(still == 0, "%s: the clock goes on (%ld stretches of 1013 events at one instant)", name,
        still);
  dm_free(s);
}

/* Three compartments of which none holds the seam by more than half the
   ring; one that holds it by three quarters (a disk in it left of the
   first separator, going left, heads for the last one round the seam);
   and one separator alone: the ring is one compartment, whose two ends
   are the one boundary (a disk that has just crossed it goes round). */
static void rings(void) {
  const double three[] = {0.2, 0.5, 0.8}, wide[] = {0.05, 0.3}, one[] = {0.3};
  ring("ring of three", 3, three);
  ring("ring with a wide compartment across the seam", 2, wide);
  ring("ring of one gate", 1, one);
}

int main(void) {
  two_compartments();
  rings();
  return check_done();
}
