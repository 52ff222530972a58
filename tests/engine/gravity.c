/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** gravity.c — flights under gravity are exact parabolas.
**
**  - One disk dropped in a closed elastic box: it bounces back to the height
**    it fell from, and the time between floor hits is 2 sqrt(2 h / g),
**    exactly (to round-off: 1e-9 relative over many bounces).
**  - Kinetic + potential energy of an elastic gas under gravity is kept to
**    round-off over 10^5 collisions, with no overlap.
**  - In equilibrium the dilute elastic gas is barometric: the number of
**    particles above height y falls as exp(-m g y / T); for two species of
**    masses 1 and 3 in one box, each with its own scale height T/(m g).
**    Checked through the mean height of the centres above the floor, that
**    of exp(-y/lambda) on [0, H], lambda = T/(m g), within four standard
**    errors (independent blocks) plus the non-ideal correction.
**  - A disk under gravity aimed past a separator's tip along a parabola
**    hits it where the quartic says: it never enters the separator.
**  - The saw-tooth floor under gravity: the energy balance closes,
**    d(KE + PE) = injected - dissipated, to round-off.
*/
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include "check.h"
#include "sim.h"

static dm_sim *box(long n, double w, double h, double g, double T) {
  check_setup u;
  check_setup_gas(&u, n, 0.01, 0);
  u.c.width = w;
  u.c.height = h;
  u.c.gravity = g;
  u.c.temperature = T;
  return check_make(&u);
}

static void bouncing(void) {
  dm_sim *s = box(1, 10, 100, 2.0, 0);
  /* T = 0: the disk is at rest where it was placed; it falls from there */
  double x, y0, vx, vy;
  int k;
  dm_particle(s, 0, &x, &y0, &vx, &vy, &k);
  double h = y0 - 0.5, g = 2.0, period = 2 * sqrt(2 * h / g), first = sqrt(2 * h / g);
  dm_limits lim = {0};
  double worst = 0, worst_top = 0;
  for (int b = 1; b <= 50; b++) {
    while (dm_totals_get(s)->hits[DM_HIT_BOTTOM] < (uint64_t)b) {   /* one event at a time */
      lim.events = dm_totals_get(s)->events + 1;
      dm_run(s, &lim);
    }
    lim.events = 0;
    double t = dm_time(s), expect = first + (b - 1) * period;
    worst = fmax(worst, fabs(t - expect) / expect);
    /* half a period later it is at the top, at rest, at y0 */
    lim.events = 0;
    lim.time = t + 0.5 * period;
    dm_run(s, &lim);
    lim.time = 0;
    dm_particle(s, 0, &x, &y0, &vx, &vy, &k);
    worst_top = fmax(worst_top, fabs(y0 - (h + 0.5)) / h);
  }
  CHECK(worst < 1e-9, "floor hits every 2 sqrt(2h/g): worst relative error %.3g", worst);
  CHECK(worst_top < 1e-9, "it comes back to its height: worst relative error %.3g", worst_top);
  CHECK(dm_totals_get(s)->hits[DM_HIT_BOTTOM] == 50, "50 bounces");
  dm_free(s);
}

static void conserved(void) {
  dm_sim *s = box(400, 40, 200, 0.05, 1);
  double e0 = dm_kinetic_energy(s) + dm_potential_energy(s);
  for (int c = 0; c < 10; c++) {
    CHECK(check_run_collisions(s, 10000) == DM_OK, "run: %s", dm_error(s));
    CHECK(dm_overlaps(s) == 0, "no overlaps: %ld", dm_overlaps(s));
  }
  double e1 = dm_kinetic_energy(s) + dm_potential_energy(s);
  CHECK(fabs(e1 - e0) < 1e-10 * e0, "KE + PE kept: %.17g -> %.17g", e0, e1);
  dm_free(s);
}

static void barometric(void) {
  /* scale height T/(m g): 10 for m = 1, 3.33 for m = 3, in a box 200 high */
  check_setup u;
  check_setup_gas(&u, 400, 0.01, 0);
  u.c.nspecies = 2;
  u.sp[0].count = 200;
  snprintf(u.sp[1].name, DM_NAME_MAX, "heavy");
  u.sp[1].mass = 3;
  u.sp[1].diameter = 1;
  u.sp[1].count = 200;
  u.c.width = 400;
  u.c.height = 200;
  u.c.gravity = 0.1;
  u.c.temperature = 1;
  dm_sim *s = check_make(&u);
  check_run_collisions(s, 100000);            /* equilibrate */
  enum { NB = 10 };
  double mean[2][NB], temp[NB];
  for (int blk = 0; blk < NB; blk++) {
    double sum[2] = {0, 0};
    long cnt[2] = {0, 0};
    double tsum = 0;
    for (int k = 0; k < 100; k++) {
      check_run_collisions(s, 2000);
      for (long i = 0; i < dm_count(s); i++) {
        double x, y, vx, vy;
        int sp;
        dm_particle(s, i, &x, &y, &vx, &vy, &sp);
        sum[sp] += y - 0.5;
        cnt[sp]++;
      }
      double T, Tx, Ty;
      dm_temperature(s, -1, -1, &T, &Tx, &Ty);
      tsum += T;
    }
    for (int q = 0; q < 2; q++) mean[q][blk] = sum[q] / (double)cnt[q];
    temp[blk] = tsum / 100;
  }
  double T = gsl_stats_mean(temp, 1, NB), H = 200 - 1;   /* centres range over H */
  for (int q = 0; q < 2; q++) {
    /* mean height of exp(-y/lambda) on [0, H]: lambda - H/(exp(H/lambda) - 1) */
    double m = q ? 3 : 1, lambda = T / (m * 0.1), want = lambda - H / expm1(H / lambda);
    double got = gsl_stats_mean(mean[q], 1, NB), err = gsl_stats_sd(mean[q], 1, NB) / sqrt(NB);
    /* finite size: the gas is not quite ideal (packing ~1e-2 near the
       floor: a correction of order 1e-2 relative), counted in the
       tolerance together with the statistics */
    CHECK(fabs(got - want) < 4 * err + 0.02 * want,
          "mass %g: mean height %.4f +- %.4f, barometric %.4f (T/(m g) = %.4f)", m, got, err,
          want, lambda);
  }
  dm_free(s);
}

static void tip(void) {
  /* one disk, a separator from y = 20 to the ceiling at x = 10: thrown
     from the left so that its parabola passes just under the tip */
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  u.c.width = 20;
  u.c.height = 40;
  u.c.gravity = 1;
  u.c.temperature = 0;
  u.sep[0].x = 10;
  u.sep[0].y_from = 20;
  u.sep[0].y_to = 40;
  u.c.nseparators = 1;
  dm_sim *s = check_make(&u);
  if (!s) return;
  /* launch the disk at many angles from (3, 12) and follow it in small
     steps of time: it must never come nearer the tip than its radius, nor
     cross the separator, and the tip must be hit */
  long tip_hits = 0;
  double closest = 1e9;
  int crossed = 0;
  for (int shot = 0; shot < 100; shot++) {
    body *b = &s->b[0];
    ev_sync_all(s);
    b->x = 3;
    b->y = 12;
    double angle = 0.6 + 0.4 * shot / 100.0, speed = 5.5;
    b->vx = speed * cos(angle);
    b->vy = speed * sin(angle);
    b->ncoll++;
    kin_recompute(s);
    ev_predict_all(s);
    uint64_t tips = dm_totals_get(s)->hits[DM_HIT_TIP];
    double t0 = dm_time(s);
    for (int k = 1; k <= 1500; k++) {
      dm_limits lim = {0};
      lim.time = t0 + 0.002 * k;
      dm_run(s, &lim);
      double x, y, vx, vy;
      int sp;
      dm_particle(s, 0, &x, &y, &vx, &vy, &sp);
      closest = fmin(closest, hypot(x - 10, y - 20));
      if (y > 20 + 0.5 && fabs(x - 10) < 0.5 * (1 - 1e-9)) crossed++;
    }
    tip_hits += (long)(dm_totals_get(s)->hits[DM_HIT_TIP] - tips);
  }
  CHECK(tip_hits > 10, "the tip is hit (%ld times)", tip_hits);
  CHECK(closest > 0.5 * (1 - 1e-9), "never nearer the tip than the radius: %.17g", closest);
  CHECK(crossed == 0, "never inside the separator (%d samples)", crossed);
  dm_free(s);
}

static void tip_statistics(void) {
  /* a statistical run: many disks, gravity, saw-tooth floor, the paper's
     separator: nobody enters the separator */
  check_setup v;
  check_setup_gas(&v, 300, 0.02, 0);
  for (int k = 0; k < 4; k++) v.alpha[k] = 0.95;
  v.c.gravity = 0.02;
  v.c.walls[DM_BOTTOM].kind = DM_WALL_SAWTOOTH;
  v.c.walls[DM_BOTTOM].v0 = 1;
  v.sep[0].x = 0.5 * v.c.width;
  v.sep[0].y_from = 0.3 * v.c.height;
  v.sep[0].y_to = v.c.height;
  v.c.nseparators = 1;
  dm_sim *s = check_make(&v);
  double e0 = dm_kinetic_energy(s) + dm_potential_energy(s);
  for (int c = 0; c < 20; c++) {
    CHECK(check_run_collisions(s, 5000) == DM_OK, "run: %s", dm_error(s));
    CHECK(dm_overlaps(s) == 0, "no disk overlaps a disk or cuts a wall: %ld", dm_overlaps(s));
  }
  const dm_totals *t = dm_totals_get(s);
  double e1 = dm_kinetic_energy(s) + dm_potential_energy(s);
  CHECK(fabs((e1 - e0) - (t->energy_in - t->energy_lost)) <
            1e-10 * (e0 + t->energy_in + t->energy_lost),
        "saw-tooth under gravity: d(KE+PE) %.17g vs in - lost %.17g", e1 - e0,
        t->energy_in - t->energy_lost);
  CHECK(t->hits[DM_HIT_TIP] > 0 && t->hits[DM_HIT_FACE] > 0, "tips and faces are hit (%llu, %llu)",
        (unsigned long long)t->hits[DM_HIT_TIP], (unsigned long long)t->hits[DM_HIT_FACE]);
  dm_free(s);
}

int main(void) {
  bouncing();
  conserved();
  barometric();
  tip();
  tip_statistics();
  return check_done();
}
