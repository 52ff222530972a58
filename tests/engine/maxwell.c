/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** maxwell.c — collisions make an elastic hard-disk gas Maxwellian, and an
** elastic mixture shares one temperature (equipartition).
**
** Laws.  In equilibrium each velocity component of a disk of mass m is
** Gaussian with variance T/m, whatever the density, and every species has
** the same T.  More exactly, an isolated hard-disk gas is microcanonical:
** w = sqrt(m) (v - U) (U the centre-of-mass velocity) is uniform on the
** sphere |w|^2 = 2 E', so that, per snapshot,
**   - the sample kurtosis n sum w^4 / (sum w^2)^2 of any n of the
**     components (one species, say) has mean 3 n/(n + 2) exactly (the
**     Beta(1/2, (n-1)/2) law of w_i^2/|w|^2), which is 3 - 0.006 for the
**     n = 1000 components of 500 disks: the finite-N shift is kept;
**   - <m_i u_x^2> = T' (1 - m_i/M), M the total mass (two degrees of
**     freedom go to the fixed momentum): the heavy species sits lower by
**     (m_h - m_l)/M = 0.12 %, also kept.
**
** Set-up.  The initial state is made far from Maxwellian on purpose, so
** that the test measures what collisions do, not what dm_new drew:
**   A. one mechanical species split in two names, 500 disks at T = 1 and
**      500 added at T = 9 (dm_add), packing 0.1, periodic: the velocity
**      distribution starts as a mixture of two Gaussians, kurtosis 4.9;
**   B. masses 1 and 4 (500 + 500), the heavy ones added at T = 3, so the
**      two species start at temperatures 1 and 3.
** The same statistics applied to the initial state must reject it (a
** control that the test can fail).  Then 50 collisions per particle of
** equilibration and 800 snapshots 5 collisions per particle apart (the
** Enskog velocity correlation time is one mean free time, so the
** snapshots are nearly independent; the kurtosis and temperature errors
** are estimated by blocking anyway).
**
** Tolerances.  Histogram of x = u sqrt(m/T) (T of the snapshot, all
** disks) in 40 bins of equal probability under the standard normal
** (through the probability-integral transform, Phi(x)), 8e5 values per
** species (1.6e6 pooled in case A): chi-square with 39 degrees of
** freedom, rejected at p < 1e-4 (gsl_cdf_chisq_Qinv).  The power: a 2 %
** error in one species' temperature (1 % in the width) gives a
** non-centrality of about 2 n (0.01)^2 = 160, which fails.  (Each
** snapshot fixes sum x^2 and sum x exactly, which takes about two degrees
** of freedom off: the mean chi-square of 18 histograms (6 seeds) was 37.9:
** the nominal 39 is slightly conservative.)  Kurtosis and equipartition: 4
** standard errors of the mean over snapshots, by blocking with at least
** 16 blocks (the equipartition error is about 0.25 % of T).  The initial
** temperature gap must fail the same equipartition test.
*/
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_histogram.h>
#include <math.h>
#include "check.h"

#define NSNAP 800
#define NBINS 40
#define PVALUE 1e-4

/* One snapshot: the histogram of x per species, its kurtosis per species
   and the species' temperatures (centre-of-mass frame). */
static void snapshot(const dm_sim *s, gsl_histogram *h[2], double kurt[2], double temp[2]) {
  long n = dm_count(s);
  double px, py, mass = 0;
  dm_momentum(s, &px, &py);
  for (int k = 0; k < dm_nspecies(s); k++)
    mass += dm_species_get(s, k)->mass * (double)dm_species_get(s, k)->count;
  double ux = px / mass, uy = py / mass, e2 = 0;
  for (long i = 0; i < n; i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    double m = dm_species_get(s, k)->mass;
    e2 += m * ((vx - ux) * (vx - ux) + (vy - uy) * (vy - uy));
  }
  double T = e2 / (2.0 * (double)n);
  double s2[2] = {0, 0}, s4[2] = {0, 0}, cnt[2] = {0, 0};
  for (long i = 0; i < n; i++) {
    double x, y, v[2];
    int k;
    dm_particle(s, i, &x, &y, &v[0], &v[1], &k);
    double m = dm_species_get(s, k)->mass;
    for (int a = 0; a < 2; a++) {
      double w = (v[a] - (a ? uy : ux)) * sqrt(m / T);
      if (h) gsl_histogram_increment(h[k], gsl_cdf_ugaussian_P(w));
      s2[k] += w * w;
      s4[k] += w * w * w * w;
      cnt[k] += 1;
    }
  }
  for (int k = 0; k < 2; k++) {
    kurt[k] = cnt[k] * s4[k] / (s2[k] * s2[k]);
    temp[k] = T * s2[k] / cnt[k];
  }
}

static double chi_square(const gsl_histogram *h) {
  double n = gsl_histogram_sum(h), e = n / NBINS, c = 0;
  for (size_t b = 0; b < NBINS; b++) {
    double o = gsl_histogram_get(h, b);
    c += (o - e) * (o - e) / e;
  }
  return c;
}

static gsl_histogram *new_hist(void) {
  gsl_histogram *h = gsl_histogram_alloc(NBINS);
  gsl_histogram_set_ranges_uniform(h, 0, 1.0 + 1e-12); /* Phi(x) = 1 falls in the last bin */
  return h;
}

/* pooled: species 0 and 1 are the same disks (case A), tested as one. */
static void one(const char *label, double m1, double T1, int pooled) {
  check_setup u;
  check_setup_gas(&u, 1000, 0.1, 1);
  u.c.nspecies = 2;
  u.sp[0].count = 500;
  u.sp[1] = u.sp[0];
  u.sp[1].count = 0;
  u.sp[1].mass = m1;
  snprintf(u.sp[1].name, DM_NAME_MAX, "other");
  u.c.seed = 11;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "%s: make", label);
  if (!s) return;
  CHECK(dm_add(s, 1, 500, -1, T1) == DM_OK, "%s: add: %s", label, dm_error(s));
  double chi_crit = gsl_cdf_chisq_Qinv(PVALUE, NBINS - 1), T_start[2];
  int nk = pooled ? 1 : 2;

  /* The control: the same statistics must reject the initial state. */
  {
    gsl_histogram *h0[2] = {new_hist(), new_hist()};
    gsl_histogram *hh[2] = {h0[0], pooled ? h0[0] : h0[1]};
    double kurt[2], temp[2];
    snapshot(s, hh, kurt, temp);
    T_start[0] = temp[0];
    T_start[1] = temp[1];
    double c0 = chi_square(h0[0]);
    CHECK(c0 > chi_crit, "%s control: the initial state (species at T = 1 and %g) should fail "
          "the chi-square test: chi2 = %.1f, critical %.1f", label, T1, c0, chi_crit);
    printf("%s initial: chi2 %.1f (critical %.1f), T %.3f %.3f\n", label, c0, chi_crit, temp[0],
           temp[1]);
    gsl_histogram_free(h0[0]);
    gsl_histogram_free(h0[1]);
  }

  CHECK(check_run_collisions(s, 50 * 1000 / 2) == DM_OK, "%s: equilibrate: %s", label,
        dm_error(s));
  gsl_histogram *h[2] = {new_hist(), new_hist()};
  gsl_histogram *hh[2] = {h[0], pooled ? h[0] : h[1]};
  static double kurt[2][NSNAP], temp[2][NSNAP], dtemp[NSNAP];
  for (int t = 0; t < NSNAP; t++) {
    CHECK(check_run_collisions(s, 5 * 1000 / 2) == DM_OK, "%s: run: %s", label, dm_error(s));
    double k2[2], t2[2];
    snapshot(s, hh, k2, t2);
    for (int k = 0; k < 2; k++) {
      kurt[k][t] = k2[k];
      temp[k][t] = t2[k];
    }
  }
  double mh = m1, ml = 1, M = 500 * (mh + ml);
  double r0 = (1 - mh / M) / (1 - ml / M);   /* <T_1>/<T_0> from the momentum constraint */
  for (int t = 0; t < NSNAP; t++) dtemp[t] = temp[1][t] - r0 * temp[0][t];

  for (int k = 0; k < nk; k++) {
    double c = chi_square(h[k]);
    CHECK(c < chi_crit, "%s species %d: v_x sqrt(m/T) is not standard normal: chi2 = %.1f "
          "with %d degrees of freedom, critical (p = %g) %.1f", label, k, c, NBINS - 1, PVALUE,
          chi_crit);
    printf("%s species %d: chi2 %.1f / %d dof (critical %.1f, p = %.3g)\n", label, k, c,
           NBINS - 1, chi_crit, gsl_cdf_chisq_Q(c, NBINS - 1));
  }
  for (int k = 0; k < 2; k++) {
    double n = 1000;                       /* components per species per snapshot */
    double expect = 3 * n / (n + 2);
    double mk = check_mean(kurt[k], NSNAP), se = check_blocked_se(kurt[k], NSNAP, 16);
    CHECK(fabs(mk - expect) < 4 * se, "%s species %d: kurtosis %.4f +- %.4f, expected %.4f",
          label, k, mk, se, expect);
    printf("%s species %d: kurtosis %.4f +- %.4f (expected %.4f)\n", label, k, mk, se, expect);
  }
  double T0m = check_mean(temp[0], NSNAP), T1m = check_mean(temp[1], NSNAP);
  double dm = check_mean(dtemp, NSNAP), dse = check_blocked_se(dtemp, NSNAP, 16);
  CHECK(fabs(dm) < 4 * dse, "%s: equipartition: T = %.4f and %.4f, <T1 - r0 T0> = %.4f +- %.4f",
        label, T0m, T1m, dm, dse);
  double d0 = T_start[1] - r0 * T_start[0];
  CHECK(fabs(d0) > 4 * dse, "%s control: the initial temperatures %.3f and %.3f should fail the "
        "equipartition test", label, T_start[0], T_start[1]);
  printf("%s: T0 %.4f T1 %.4f, T1/T0 %.4f (expected %.4f), <T1 - r0 T0> %.5f +- %.5f\n", label,
         T0m, T1m, T1m / T0m, r0, dm, dse);
  gsl_histogram_free(h[0]);
  gsl_histogram_free(h[1]);
  dm_free(s);
}

int main(void) {
  one("A (one kind, T 1 and 9)", 1, 9, 1);
  one("B (masses 1 and 4)", 4, 3, 0);
  return check_done();
}
