/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** shares.c — the tallies per compartment and species add up to the box's.
**
** In a ring of three compartments (periodic sides, three separators with
** openings), two species, under gravity (floor and ceiling saw-tooth):
**  - the crossings per compartment, species and way add up to
**    totals.gate_crossings, and both ways are used (a ring has no end);
**  - the partial kinetic integrals and virials add up to the totals'
**    kinetic_integral and virial, to M x DBL_EPSILON relative (M terms);
**  - with the flux turned off for a while and on again, the partial
**    integrals stop and go on: their increase over the runs with the flux
**    on is the totals' increase over those runs, and nothing while off;
**  - particles added between runs (a rebuild with the same compartments)
**    keep the shares, which go on adding up;
**  - the joint tallies of one compartment: its time over (a, b) is the
**    time since they began, and its departures those of the 1-D tallies.
*/
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include "check.h"

typedef struct {
  double kin[2][2], vir[2][2];
  uint64_t crossings;
} sums;

static sums sum_shares(const dm_sim *s) {
  sums t = {{{0}}, {{0}}, 0};
  for (int c = 0; c < dm_ncompartments(s); c++)
    for (int k = 0; k < dm_nspecies(s); k++) {
      double a[2][2], b[2][2];
      uint64_t l, r;
      dm_partial_pressure(s, c, k, a, b);
      dm_gate_crossings(s, c, k, &l, &r);
      t.crossings += l + r;
      for (int u = 0; u < 2; u++)
        for (int v = 0; v < 2; v++) {
          t.kin[u][v] += a[u][v];
          t.vir[u][v] += b[u][v];
        }
    }
  return t;
}

/* a and b agree to 4 M eps of the size of b's diagonal. */
static int tensors_agree(const double a[2][2], const double b[2][2], double terms) {
  double tol = 4 * terms * DBL_EPSILON * (fabs(b[0][0]) + fabs(b[1][1]));
  for (int u = 0; u < 2; u++)
    for (int v = 0; v < 2; v++)
      if (!(fabs(a[u][v] - b[u][v]) <= tol)) return 0;
  return 1;
}

static void check_sums(const dm_sim *s, const char *when) {
  const dm_totals *t = dm_totals_get(s);
  sums q = sum_shares(s);
  CHECK(q.crossings == t->gate_crossings, "%s: crossings %llu, totals %llu", when,
        (unsigned long long)q.crossings, (unsigned long long)t->gate_crossings);
  CHECK(tensors_agree(q.kin, t->kinetic_integral, (double)t->events),
        "%s: kinetic integral yy %.17g, totals %.17g", when, q.kin[1][1], t->kinetic_integral[1][1]);
  CHECK(tensors_agree(q.vir, t->virial, (double)t->collisions), "%s: virial yy %.17g, totals %.17g",
        when, q.vir[1][1], t->virial[1][1]);
}

static dm_sim *ring_mixture(void) {
  check_setup u;
  check_setup_gas(&u, 300, 0.04, 1);
  u.sp[0].count = 180;
  u.sp[0].mass = 3;
  u.sp[1] = u.sp[0];
  snprintf(u.sp[1].name, DM_NAME_MAX, "light");
  u.sp[1].mass = 1;
  u.sp[1].diameter = 0.8;
  u.sp[1].count = 120;
  u.c.nspecies = 2;
  for (int k = 0; k < 4; k++) u.alpha[k] = 0.9;
  u.c.walls[DM_BOTTOM].kind = u.c.walls[DM_TOP].kind = DM_WALL_SAWTOOTH;
  u.c.walls[DM_BOTTOM].v0 = u.c.walls[DM_TOP].v0 = 1;
  u.c.gravity = 0.02;
  for (int k = 0; k < 3; k++) {
    u.sep[k].x = (0.2 + 0.3 * k) * u.c.width;
    u.sep[k].y_from = 0.3 * u.c.height;
    u.sep[k].y_to = u.c.height;
  }
  u.c.nseparators = 3;
  return check_make(&u);
}

static void ring(void) {
  dm_sim *s = ring_mixture();
  CHECK(s && dm_ncompartments(s) == 3, "a ring of three compartments");
  CHECK(dm_flux_enable(s, 1) == DM_OK, "flux on");
  CHECK(check_run_collisions(s, 60000) == DM_OK, "run");
  check_sums(s, "after a run");
  uint64_t left = 0, right = 0;
  for (int c = 0; c < 3; c++)
    for (int k = 0; k < 2; k++) {
      uint64_t l, r;
      dm_gate_crossings(s, c, k, &l, &r);
      left += l;
      right += r;
    }
  CHECK(left > 100 && right > 100, "a ring is left both ways (%llu, %llu)", (unsigned long long)left,
        (unsigned long long)right);
  /* mid-way in time: the open intervals count too */
  dm_limits lim = {0};
  lim.time = dm_time(s) + 0.37;
  CHECK(dm_run(s, &lim) == DM_OK, "run in time");
  check_sums(s, "mid-way in time");
  /* added particles: the same compartments, the shares kept */
  CHECK(dm_add(s, 1, 10, 1, -1) == DM_OK, "add");
  CHECK(check_run_collisions(s, 20000) == DM_OK, "run");
  check_sums(s, "after adding");

  /* the joint tallies of compartment 0 */
  long n1, n2;
  CHECK(dm_flux_joint(s, &n1, &n2) && n1 == 180 && n2 == 130, "joint tallies for N1, N2 = %ld, %ld",
        n1, n2);
  double t0 = dm_time(s);
  dm_flux_reset(s);
  CHECK(check_run_collisions(s, 30000) == DM_OK, "run");
  size_t m = (size_t)(n1 + 1) * (size_t)(n2 + 1);
  double *time = malloc(m * sizeof *time), *out = malloc(2 * m * sizeof *out);
  double *tn = malloc((size_t)(n1 + n2 + 1) * sizeof *tn), *on = malloc((size_t)(n1 + n2 + 1) * sizeof *on);
  dm_flux_joint_get(s, 0, time, out);
  dm_flux_get(s, 0, -1, tn, on);
  double total = 0, departures = 0, one_d = 0;
  for (size_t q = 0; q < m; q++) {
    total += time[q];
    departures += out[q] + out[m + q];
  }
  for (long n = 0; n <= n1 + n2; n++) one_d += on[n];
  CHECK(fabs(total - (dm_time(s) - t0)) <= 1e-12 * dm_time(s), "joint time %.17g, elapsed %.17g", total,
        dm_time(s) - t0);
  CHECK(departures == one_d && departures > 100, "joint departures %g, 1-D %g", departures, one_d);
  free(time);
  free(out);
  free(tn);
  free(on);

  /* the flux off for a while: the integrals stop, and go on when it is on */
  sums before = sum_shares(s);
  dm_totals off_start = *dm_totals_get(s);
  CHECK(dm_flux_enable(s, 0) == DM_OK, "flux off");
  CHECK(check_run_collisions(s, 20000) == DM_OK, "run");
  dm_totals off_end = *dm_totals_get(s);
  sums frozen = sum_shares(s);
  CHECK(memcmp(frozen.kin, before.kin, sizeof frozen.kin) == 0 &&
        memcmp(frozen.vir, before.vir, sizeof frozen.vir) == 0, "the flux off: the integrals stop");
  CHECK(frozen.crossings == off_end.gate_crossings, "the flux off: the crossings go on");
  CHECK(dm_flux_enable(s, 1) == DM_OK, "flux on again");
  CHECK(check_run_collisions(s, 20000) == DM_OK, "run");
  const dm_totals *t = dm_totals_get(s);
  sums after = sum_shares(s);
  double on_kin[2][2], on_vir[2][2], d_kin[2][2], d_vir[2][2];
  for (int u = 0; u < 2; u++)
    for (int v = 0; v < 2; v++) {
      on_kin[u][v] = off_start.kinetic_integral[u][v] + t->kinetic_integral[u][v] -
                     off_end.kinetic_integral[u][v];
      on_vir[u][v] = off_start.virial[u][v] + t->virial[u][v] - off_end.virial[u][v];
      d_kin[u][v] = after.kin[u][v];
      d_vir[u][v] = after.vir[u][v];
    }
  CHECK(tensors_agree(d_kin, on_kin, (double)t->events), "flux on again: kinetic yy %.17g vs %.17g",
        d_kin[1][1], on_kin[1][1]);
  CHECK(tensors_agree(d_vir, on_vir, (double)t->collisions), "flux on again: virial yy %.17g vs %.17g",
        d_vir[1][1], on_vir[1][1]);
  dm_free(s);
}

int main(void) {
  ring();
  return check_done();
}
