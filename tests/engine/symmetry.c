/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** symmetry.c — the paper's two-compartment box far below the symmetry
** breaking: the left-right asymmetry averages to zero and fluctuates
** about as much as for independent grains.
**
** Set-up: the paper's box (check_setup_paper) with N = 100 (50 heavy of
** mass 3, 50 light of mass 1), alpha = 0.9, packing 0.015, saw-tooth
** v0 = 1 top and bottom, a separator at S/2 from 0.4 L to L.  After 100
** collisions per particle, epsilon = (N - 2 N_left)/(2N) and the same per
** species, epsilon_i = (N_i - 2 N_i_left)/(2 N_i), are sampled (dm_counts)
** every collision per particle, 20 000 times.
**
** Laws.
**   1. The box is mirror-symmetric, and below the threshold N* the
**      stationary state is too: <epsilon> = 0 and <epsilon_i> = 0.
**      Tolerance: 4 standard errors of the time average, by blocking
**      (check_blocked_se, at least 16 blocks; the correlation time of
**      epsilon is about 10 collisions per particle, so the blocks hold
**      ~100 correlation times).
**   2. The spread of epsilon is of the order of that of independent grains
**      split at random, 1/(2 sqrt(N)) (1/(2 sqrt(N_i)) per species):
**      accepted between 0.5 and 3 times that.  Why these bounds: hard-core
**      exclusion at packing 0.015 lowers number fluctuations only by the
**      compressibility factor S(0) = (1 - eta)^3/(1 + eta) = 0.94 (a factor
**      0.97 in the spread), so a spread below 0.5 would need an
**      anticorrelation that nothing in a dilute gas provides (or a
**      window that lets nothing through: then the spread is 0).  A
**      spread of 3/(2 sqrt(N)) = 0.15 at N = 100 means one compartment
**      typically holding 65 % of the grains: that is the broken state
**      ("one compartment strongly overpopulated", paper section III),
**      not the symmetric one (here the spread is about 1.1 times the
**      independent value).  The spread's own statistical error (~3 %, from
**      some 1000 independent samples) is far inside the band.
*/
#include <math.h>
#include "check.h"

#define N 100
#define NSAMPLE 20000

int main(void) {
  check_setup u;
  check_setup_paper(&u, N, 3, 0.9, 1);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make");
  if (!s) return check_done();
  CHECK(dm_ncompartments(s) == 2, "two compartments, got %d", dm_ncompartments(s));
  CHECK(check_run_collisions(s, 100 * N / 2) == DM_OK, "settle: %s", dm_error(s));
  static double eps[3][NSAMPLE];
  long n_i[2] = {dm_species_get(s, 0)->count, dm_species_get(s, 1)->count};
  for (long k = 0; k < NSAMPLE; k++) {
    dm_status st = check_run_collisions(s, N / 2);
    if (st != DM_OK) {
      CHECK(0, "run: %s", dm_error(s));
      break;
    }
    long c[4];          /* [compartment * 2 + species]; compartment 0 is the left */
    dm_counts(s, c);
    eps[0][k] = ((double)N - 2.0 * (double)(c[0] + c[1])) / (2.0 * N);
    for (int i = 0; i < 2; i++)
      eps[1 + i][k] = ((double)n_i[i] - 2.0 * (double)c[i]) / (2.0 * (double)n_i[i]);
  }
  const char *name[3] = {"all", "heavy", "light"};
  for (int a = 0; a < 3; a++) {
    long n = a == 0 ? N : n_i[a - 1];
    double m = check_mean(eps[a], NSAMPLE), se = check_blocked_se(eps[a], NSAMPLE, 16), v = 0;
    for (long k = 0; k < NSAMPLE; k++) v += (eps[a][k] - m) * (eps[a][k] - m);
    double sd = sqrt(v / (NSAMPLE - 1)), indep = 1 / (2 * sqrt((double)n));
    CHECK(fabs(m) < 4 * se, "%s: <epsilon> = %.5f +- %.5f, expected 0", name[a], m, se);
    CHECK(sd > 0.5 * indep && sd < 3 * indep,
          "%s: std(epsilon) = %.4f, %.2f times the independent-grains value %.4f", name[a], sd,
          sd / indep, indep);
    printf("%-5s: <epsilon> %+.5f +- %.5f | std %.4f = %.3f x 1/(2 sqrt(%ld))\n", name[a], m, se,
           sd, sd / indep, n);
  }
  dm_free(s);
  return check_done();
}
