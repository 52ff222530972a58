/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** enskog.c — the equation of state and the collision frequency of the
** elastic hard-disk fluid, at packing 0.05, 0.2 and 0.3 (N = 2000,
** periodic, mass 1, diameter 1, T = 1).
**
** Laws (physics-notes.md).  With chi the contact value of the pair
** distribution,
**   Z = P/(n T) = 1 + 2 eta chi                     (virial theorem, exact)
**   omega = 2 n sigma chi sqrt(pi T/m)               (collisions per particle
**                                                    per time, exact in
**                                                    equilibrium)
** so that also omega/(Z - 1) = 4 sqrt(T/(pi m))/sigma, whatever chi is;
** and the pressure tensor is isotropic: P_xx = P_yy, P_xy = 0.
**
** Measured: P_ab A dt = delta kinetic_integral[a][b] + delta virial[a][b]
** over a run of dt (dm_totals), Z = (P_xx + P_yy)/(2 n T); omega = 2
** delta collisions/(N dt).
**
** Theory for chi.  Z from the virial series of hard disks, B_2 .. B_10,
** from N. Clisby and B. M. McCoy, J. Stat. Phys. 122, 15 (2006), Table 1
** (B_3, B_4 exact): Z = 1 + sum_k b_k (2 eta)^(k-1), b_k = B_k/B_2^(k-1).
** The tail beyond B_10 is estimated as a geometric series with the ratio
** of the last two terms and added; its size is taken as the model error
** (1e-4 in Z at eta = 0.3, 1e-6 at 0.2, 1e-12 at 0.05).  Henderson's chi
** is printed for comparison (it is 0.03 % high in Z at 0.3).
**
** Finite size.  A microcanonical N = 2000 system with fixed momentum is
** off the thermodynamic limit by O(1/N): the fixed momentum raises the
** variance of a pair's relative velocity by N/(N-1), which raises omega by
** 1/(2N) and Z - 1 by 1/N and lowers omega/(Z - 1) by 1/(2N); the
** microcanonical shape of the velocity marginals and the fixed-N pair
** correlation (Lebowitz-Percus) add corrections of the same order.
** Allowed: 2/N relative for Z and omega, 1/N for omega/(Z - 1).
**
** Tolerances.  After 50 collisions per particle from the random initial
** placement, 20 blocks of 100 000 collisions (100 collisions per particle,
** far longer than any correlation time of these observables at these
** densities); the standard error of each quantity is the scatter of its
** block values / sqrt(20), and the test allows 4 standard errors plus the
** model and finite-size allowances above.
*/
#include <math.h>
#include "check.h"

#define N 2000
#ifndef NBLOCK
#define NBLOCK 20
#endif
#ifndef BLOCK
#define BLOCK 100000
#endif

/* Z of hard disks from the virial series (Clisby & McCoy 2006); *tail gets
   the estimated size of the truncation (already included in the value). */
static double z_virial(double eta, double *tail) {
  static const double b[] = {1, 1, 0.78200443, 0.53223180, 0.33355604, 0.1988425,
                             0.1148728, 0.0649930, 0.0362193, 0.0199537};
  double x = 2 * eta, z = 1, p = 1;
  for (int k = 1; k < 10; k++) {
    p *= x;
    z += b[k] * p;                 /* b_{k+1} (2 eta)^k */
  }
  double q = b[9] / b[8] * x;      /* ratio of the last two terms */
  *tail = b[9] * p * q / (1 - q);
  return z + *tail;
}

static double henderson_chi(double eta) { return (1 - 7 * eta / 16) / ((1 - eta) * (1 - eta)); }

static void one(double eta) {
  check_setup u;
  check_setup_gas(&u, N, eta, 1);
  u.c.seed = 3;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make eta=%g", eta);
  if (!s) return;
  double A = u.c.width * u.c.height, T, Tx, Ty;
  CHECK(check_run_collisions(s, 50 * N / 2) == DM_OK, "equilibrate: %s", dm_error(s));
  dm_temperature(s, -1, -1, &T, &Tx, &Ty);
  double nT = N / A * T;
  static double z[NBLOCK], w[NBLOCK], ratio[NBLOCK], aniso[NBLOCK], shear[NBLOCK];
  dm_totals a = *dm_totals_get(s);
  for (int k = 0; k < NBLOCK; k++) {
    CHECK(check_run_collisions(s, BLOCK) == DM_OK, "run: %s", dm_error(s));
    dm_totals b = *dm_totals_get(s);
    double dt = b.time - a.time, P[2][2];
    for (int i = 0; i < 2; i++)
      for (int j = 0; j < 2; j++)
        P[i][j] = ((b.kinetic_integral[i][j] - a.kinetic_integral[i][j]) +
                   (b.virial[i][j] - a.virial[i][j])) / (dt * A);
    z[k] = (P[0][0] + P[1][1]) / (2 * nT);
    w[k] = 2.0 * (double)(b.collisions - a.collisions) / (N * dt);
    ratio[k] = w[k] / (z[k] - 1);
    aniso[k] = (P[0][0] - P[1][1]) / nT;
    shear[k] = 0.5 * (P[0][1] + P[1][0]) / nT;
    a = b;
  }
  double tail, zt = z_virial(eta, &tail);
  double chi = (zt - 1) / (2 * eta), n = N / A;
  double wt = 2 * n * chi * sqrt(DM_PI * T);
  double rt = 4 * sqrt(T / DM_PI);
  double fs = 2.0 / N;             /* finite-size allowance, relative */
  double zm = check_mean(z, NBLOCK), zse = check_blocked_se(z, NBLOCK, NBLOCK);
  double wm = check_mean(w, NBLOCK), wse = check_blocked_se(w, NBLOCK, NBLOCK);
  double rm = check_mean(ratio, NBLOCK), rse = check_blocked_se(ratio, NBLOCK, NBLOCK);
  double am = check_mean(aniso, NBLOCK), ase = check_blocked_se(aniso, NBLOCK, NBLOCK);
  double sm = check_mean(shear, NBLOCK), sse = check_blocked_se(shear, NBLOCK, NBLOCK);
  /* chi enters omega and Z - 1 linearly: its error is tail/(Z - 1) relative */
  double ztol = 4 * zse + tail + fs * zt;
  double wtol = 4 * wse + wt * (tail / (zt - 1) + fs);
  double rtol = 4 * rse + rt * fs / 2;
  CHECK(fabs(zm - zt) < ztol, "eta %g: Z = %.5f +- %.5f, theory %.5f (tolerance %.5f)", eta, zm,
        zse, zt, ztol);
  CHECK(fabs(wm - wt) < wtol, "eta %g: omega = %.5f +- %.5f, Enskog %.5f (tolerance %.5f)", eta,
        wm, wse, wt, wtol);
  CHECK(fabs(rm - rt) < rtol, "eta %g: omega/(Z-1) = %.5f +- %.5f, expected 4 sqrt(T/pi) = %.5f",
        eta, rm, rse, rt);
  CHECK(fabs(am) < 4 * ase, "eta %g: (P_xx - P_yy)/(nT) = %.2e +- %.2e", eta, am, ase);
  CHECK(fabs(sm) < 4 * sse, "eta %g: P_xy/(nT) = %.2e +- %.2e", eta, sm, sse);
  printf("eta %.2f: Z %.5f +- %.5f vs %.5f (Henderson %.5f) tol %.5f | omega %.5f +- %.5f vs "
         "%.5f tol %.5f | omega/(Z-1) %.5f +- %.5f vs %.5f | Pxx-Pyy %.1e +- %.1e, Pxy %.1e "
         "+- %.1e\n", eta, zm, zse, zt, 1 + 2 * eta * henderson_chi(eta), ztol, wm, wse, wt, wtol,
         rm, rse, rt, am, ase, sm, sse);
  dm_free(s);
}

int main(void) {
  one(0.05);
  one(0.2);
  one(0.3);
  return check_done();
}
