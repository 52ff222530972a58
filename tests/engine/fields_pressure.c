/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** fields_pressure.c — the coarse-grained pressure tensor.
**
** 1. An exact identity: the collisional transfer spread over the bins adds
**    up to the engine's total collisional virial (to round-off).
** 2. Momentum balance in the vibrated box (no gravity, no separator): in a
**    steady state with no flow, d(P_yy)/dy = 0 after averaging over x, so
**    every row of bins carries the same P_yy = kinetic + collisional, equal
**    to the mean force per unit length on the bottom wall.  Tolerance: four
**    standard errors, estimated from independent blocks of the run.
** 3. A uniform elastic gas has flat density profiles: each row's packing
**    is the mean packing within four standard errors (blocks again).
*/
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include "check.h"

#define NB 8        /* blocks */
#define NY 6        /* rows of bins */

static void identity(void) {
  check_setup u;
  check_setup_gas(&u, 600, 0.15, 1);
  dm_sim *s = check_make(&u);
  dm_fields *f = dm_fields_new(s, 5, 7);
  double v0 = dm_totals_get(s)->virial[0][0] + dm_totals_get(s)->virial[1][1];
  double t0 = dm_time(s);
  dm_fields_attach(s, f);
  check_run_collisions(s, 100000);
  double v1 = dm_totals_get(s)->virial[0][0] + dm_totals_get(s)->virial[1][1];
  double sum = 0, w, h;
  dm_box(s, &w, &h);
  for (int iy = 0; iy < 7; iy++)
    for (int ix = 0; ix < 5; ix++) {
      dm_field_bin b;
      dm_fields_bin(f, s, ix, iy, -1, &b);
      sum += (b.collisional[0][0] + b.collisional[1][1]) * (w / 5) * (h / 7) * (dm_time(s) - t0);
    }
  CHECK(fabs(sum - (v1 - v0)) < 1e-9 * fabs(v1 - v0), "bins add up to the virial: %.17g vs %.17g",
        sum, v1 - v0);
  dm_fields_attach(s, NULL);
  dm_fields_free(f);
  dm_free(s);
}

static dm_sim *vibrated(void) {
  check_setup u;
  check_setup_gas(&u, 800, 0.05, 0);
  for (int k = 0; k < 4; k++) u.alpha[k] = 0.9;
  u.c.walls[DM_BOTTOM].kind = u.c.walls[DM_TOP].kind = DM_WALL_SAWTOOTH;
  u.c.walls[DM_BOTTOM].v0 = u.c.walls[DM_TOP].v0 = 1;
  return check_make(&u);
}

static void balance(void) {
  dm_sim *s = vibrated();
  double w, h;
  dm_box(s, &w, &h);
  check_run_collisions(s, 200000);                  /* reach the steady state */
  double row[NY][NB], wall[NB];
  for (int blk = 0; blk < NB; blk++) {
    dm_fields *f = dm_fields_new(s, 1, NY);
    double t0 = dm_time(s), p0 = dm_totals_get(s)->wall_impulse[DM_BOTTOM][1];
    dm_fields_attach(s, f);
    for (int k = 0; k < 200; k++) {
      check_run_collisions(s, 400);
      dm_fields_sample(f, s, 0);
    }
    dm_fields_attach(s, NULL);
    double dt = dm_time(s) - t0;
    wall[blk] = -(dm_totals_get(s)->wall_impulse[DM_BOTTOM][1] - p0) / (dt * w);
    for (int iy = 0; iy < NY; iy++) {
      dm_field_bin b;
      dm_fields_bin(f, s, 0, iy, -1, &b);
      row[iy][blk] = b.kinetic[1][1] + b.collisional[1][1];
    }
    dm_fields_free(f);
  }
  double fw = gsl_stats_mean(wall, 1, NB), ew = gsl_stats_sd(wall, 1, NB) / sqrt(NB);
  for (int iy = 0; iy < NY; iy++) {
    double m = gsl_stats_mean(row[iy], 1, NB), e = gsl_stats_sd(row[iy], 1, NB) / sqrt(NB);
    double tol = 4 * sqrt(e * e + ew * ew);
    CHECK(fabs(m - fw) < tol, "row %d: P_yy = %.5g +- %.2g, wall force per length %.5g +- %.2g",
          iy, m, e, fw, ew);
  }
  dm_free(s);
}

static void flat(void) {
  check_setup u;
  check_setup_gas(&u, 1000, 0.1, 1);
  dm_sim *s = check_make(&u);
  double rows[NY][NB];
  for (int blk = 0; blk < NB; blk++) {
    dm_fields *f = dm_fields_new(s, 3, NY);
    for (int k = 0; k < 100; k++) {
      check_run_collisions(s, 2000);
      dm_fields_sample(f, s, 0);
    }
    for (int iy = 0; iy < NY; iy++) {
      double sum = 0;
      for (int ix = 0; ix < 3; ix++) {
        dm_field_bin b;
        dm_fields_bin(f, s, ix, iy, -1, &b);
        sum += b.packing / 3;
      }
      rows[iy][blk] = sum;
    }
    dm_fields_free(f);
  }
  for (int iy = 0; iy < NY; iy++) {
    double m = gsl_stats_mean(rows[iy], 1, NB), e = gsl_stats_sd(rows[iy], 1, NB) / sqrt(NB);
    CHECK(fabs(m - 0.1) < 4 * e + 1e-12, "row %d packing %.5f +- %.5f, mean 0.1", iy, m, e);
    CHECK(e > 0 && e < 0.01, "row %d: the error is a real, small one (%.3g)", iy, e);
  }
  dm_free(s);
}

int main(void) {
  identity();
  balance();
  flat();
  return check_done();
}
