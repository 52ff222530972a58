/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** drag.c — the plates' friction: between events dv/dt = -gamma v
** (docs/model.md, "Friction with the plates").
**
** Laws and identities tested:
**   1. a lone disk: v(t) = v0 e^(-gamma t) and x(t) = x0 + v0 (1 - e^(-gamma t)) / gamma,
**      across cells, periodic sides and the engine's rebases (which start
**      the flight variable again whenever e^(-gamma t) halves): to
**      round-off, 1e-12 of the speed and of the distance v0 / gamma;
**   2. an elastic gas with drag: collisions keep the energy and the drag
**      takes the same fraction from every disk, so E(t) = E0 e^(-2 gamma t)
**      exactly, whatever the collisions did: to 1e-12 relative, with no
**      overlap;
**   3. the books: the energy the walls gave, minus what the collisions
**      and the drag took, is the change of the kinetic energy, to
**      round-off (1e-12 of the energy that went through), in the paper's
**      vibrated box with its separator (with a drag weak enough that the
**      gas lives: a disk at rest beside a plate of zero amplitude is never
**      kicked, so where 2 v0 / gamma is not well above the height the
**      drag stops the whole gas);
**   4. the freely cooling inelastic gas with drag: with d = 2, Haff's
**      cooling and the friction add, dT/dt = -2 gamma T - zeta0 T^(3/2),
**      zeta0 sqrt(T0) = 2 / t0 (haff.c's t0 = 4 / (eps omega0)), and with
**      y = T^(-1/2), dy/dt = gamma y + zeta0 / 2, so
**          T(t) = T0 / ((1 + a) e^(gamma t) - a)^2,  a = 1 / (gamma t0),
**      which is Haff's law for gamma -> 0 and e^(-2 gamma t) for a -> 0.
**      The drag scales every velocity alike, so it leaves the shape of the
**      distribution, and with it the first Sonine correction of the
**      cooling rate (1 + 3 a2 / 16, van Noije & Ernst), as it is without
**      drag: its allowance is the change of T(t) when zeta0 is multiplied
**      by it; the statistical error is the scatter over 60 seeds, times
**      Student's two-sided p = 1e-4 quantile (haff.c's set-up otherwise);
**   5. a checkpoint in the middle of a run with drag, and a copy, go on
**      bit for bit as the run that did not stop;
**   6. drag and gravity together are refused, with a message that says
**      why; a negative drag too.
*/
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>
#include <stdio.h>
#include <unistd.h>
#include "check.h"

static dm_status run_to_time(dm_sim *s, double t) {
  dm_limits lim = {0};
  lim.time = t;
  return dm_run(s, &lim);
}

/* 1. One disk in a periodic box it crosses several times before it stops. */
static void lone_disk(void) {
  check_setup u;
  check_setup_gas(&u, 1, 1e-3, 1);
  const double gamma = 0.2;
  u.c.drag = gamma;
  u.c.temperature = 400;
  dm_sim *s = check_make(&u);
  if (!s) return;
  double x0, y0, vx0, vy0, L = u.c.width;
  int k;
  dm_particle(s, 0, &x0, &y0, &vx0, &vy0, &k);
  double v0 = hypot(vx0, vy0), worst_v = 0, worst_x = 0;
  for (double t = 0.25; t <= 200; t *= 1.5) {
    CHECK(run_to_time(s, t) == DM_OK, "lone disk: run to %g: %s", t, dm_error(s));
    double x, y, vx, vy, decay = exp(-gamma * t), reach = -expm1(-gamma * t) / gamma;
    dm_particle(s, 0, &x, &y, &vx, &vy, &k);
    double dx = remainder(x - (x0 + vx0 * reach), L), dy = remainder(y - (y0 + vy0 * reach), L);
    worst_v = fmax(worst_v, hypot(vx - vx0 * decay, vy - vy0 * decay) / v0);
    worst_x = fmax(worst_x, hypot(dx, dy) / (v0 / gamma));
  }
  const dm_totals *tot = dm_totals_get(s);
  CHECK(tot->cell_crossings > 10, "the disk crossed cells (%llu)",
        (unsigned long long)tot->cell_crossings);
  CHECK(v0 / gamma > 2 * L, "it went round the box (reach %g, box %g)", v0 / gamma, L);
  CHECK(worst_v < 1e-12, "v(t) = v0 e^(-gamma t): worst error %.3g of v0", worst_v);
  CHECK(worst_x < 1e-12, "x(t): worst error %.3g of v0 / gamma", worst_x);
  double e0 = 0.5 * v0 * v0;
  CHECK(fabs(tot->energy_drag - e0 * -expm1(-2 * gamma * dm_time(s))) < 1e-12 * e0,
        "energy_drag %.17g, expected %.17g", tot->energy_drag, e0 * -expm1(-2 * gamma * dm_time(s)));
  printf("lone disk: %llu crossings, worst |v - v0 e^-gt| %.2e v0, |x - x(t)| %.2e v0/g\n",
         (unsigned long long)tot->cell_crossings, worst_v, worst_x);
  dm_free(s);
}

/* 2. The elastic gas: every disk loses the same fraction. */
static void elastic_gas(void) {
  check_setup u;
  check_setup_gas(&u, 1000, 0.2, 1);
  const double gamma = 0.05;
  u.c.drag = gamma;
  dm_sim *s = check_make(&u);
  if (!s) return;
  double e0 = dm_kinetic_energy(s), worst = 0, books = 0;
  for (int step = 1; step <= 20; step++) {
    double t = 2.5 * step;
    CHECK(run_to_time(s, t) == DM_OK, "elastic gas: %s", dm_error(s));
    double e = dm_kinetic_energy(s);
    worst = fmax(worst, fabs(e / (e0 * exp(-2 * gamma * t)) - 1));
    books = fmax(books, fabs(e0 - e - dm_totals_get(s)->energy_drag) / e0);
  }
  uint64_t coll = dm_totals_get(s)->collisions;
  CHECK(coll > 10000, "collisions happened (%llu)", (unsigned long long)coll);
  CHECK(worst < 1e-12, "E(t) = E0 e^(-2 gamma t): worst relative error %.3g", worst);
  CHECK(books < 1e-12, "E0 - E = energy_drag: worst %.3g of E0", books);
  CHECK(dm_overlaps(s) == 0, "no overlap");
  printf("elastic gas: %llu collisions, E/E0 e^-2gt - 1 worst %.2e, books %.2e\n",
         (unsigned long long)coll, worst, books);
  dm_free(s);
}

/* 3. The paper's vibrated box, inelastic, with drag. */
static void vibrated_books(void) {
  check_setup u;
  check_setup_gas(&u, 400, 0.05, 0);
  check_setup_paper_box(&u, 0.9);
  u.c.drag = 0.002;           /* a kicked disk (2 v0) goes 2 v0 / gamma = 13 L before it stops */
  dm_sim *s = check_make(&u);
  if (!s) return;
  double e0 = dm_kinetic_energy(s), worst = 0;
  for (int step = 0; step < 10; step++) {
    CHECK(check_run_collisions(s, 20000) == DM_OK, "vibrated box: %s", dm_error(s));
    const dm_totals *t = dm_totals_get(s);
    double through = t->energy_in + t->energy_lost + t->energy_drag + e0;
    double gap = dm_kinetic_energy(s) - (e0 + t->energy_in - t->energy_lost - t->energy_drag);
    worst = fmax(worst, fabs(gap) / through);
  }
  const dm_totals *t = dm_totals_get(s);
  CHECK(t->energy_drag > 0.05 * t->energy_in, "the drag took a part (%g of %g given)",
        t->energy_drag, t->energy_in);
  CHECK(worst < 1e-12, "E - E0 = in - lost - drag: worst %.3g of the energy through", worst);
  CHECK(dm_overlaps(s) == 0, "no overlap");
  printf("vibrated box: in %.4g = lost %.4g + drag %.4g + change; books worst %.2e\n",
         t->energy_in, t->energy_lost, t->energy_drag, worst);
  dm_free(s);
}

/* 4. Haff's law with friction. */
#define NC 2000
#define ETA 0.02
#define ALPHA 0.9
#define NSEED 60
#define NSTEP 6

/* T(t) / T0 with drag gamma and Haff's time t0 (zeta0 scaled by z). */
static double cooling(double t, double gamma, double t0, double z) {
  double a = z / (gamma * t0), y = (1 + a) * exp(gamma * t) - a;
  return 1 / (y * y);
}

static void haff_with_drag(void) {
  double eps = 1 - ALPHA * ALPHA, chi = (1 - 7 * ETA / 16) / ((1 - ETA) * (1 - ETA));
  static double ratio[NSTEP + 1][NSEED];
  double t0 = 0, gamma = 0;
  for (int sd = 0; sd < NSEED; sd++) {
    check_setup u;
    check_setup_gas(&u, NC, ETA, 1);
    for (int k = 0; k < 16; k++) u.alpha[k] = ALPHA;
    u.c.seed = 2000 + (unsigned long)sd;
    double A = u.c.width * u.c.height, w0 = 2 * (NC / A) * chi * sqrt(DM_PI * 1.0);
    t0 = 4 / (eps * w0);
    gamma = 1 / t0;                  /* friction and collisions alike at the start */
    u.c.drag = gamma;
    dm_sim *s = check_make(&u);
    if (!s) return;
    double T0, Tx, Ty;
    dm_temperature(s, -1, -1, &T0, &Tx, &Ty);
    for (int k = 1; k <= NSTEP; k++) {
      double t = 0.5 * k * t0, T;
      CHECK(run_to_time(s, t) == DM_OK, "cooling: %s", dm_error(s));
      dm_temperature(s, -1, -1, &T, &Tx, &Ty);
      ratio[k][sd] = T / (T0 * cooling(t, gamma, t0, 1));
    }
    dm_free(s);
  }
  double q = gsl_cdf_tdist_Qinv(0.5e-4, NSEED - 1), sonine = 1 + 3 * check_a2_sonine(ALPHA, 2) / 16;
  for (int k = 1; k <= NSTEP; k++) {
    double t = 0.5 * k * t0;
    double m = gsl_stats_mean(ratio[k], 1, NSEED), se = gsl_stats_sd(ratio[k], 1, NSEED) / sqrt(NSEED);
    double allow = fabs(cooling(t, gamma, t0, sonine) / cooling(t, gamma, t0, 1) - 1);
    double tol = q * se + allow;
    CHECK(fabs(m - 1) < tol, "t = %.1f t0: T / T_theory = %.5f +- %.5f (tolerance %.5f)", t / t0,
          m, se, tol);
    printf("cooling with drag, t = %.1f t0: T/T0 theory %.4f (Haff alone %.4f, drag alone %.4f); "
           "measured/theory %.5f +- %.5f, tolerance %.5f\n", t / t0, cooling(t, gamma, t0, 1),
           1 / ((1 + t / t0) * (1 + t / t0)), exp(-2 * gamma * t), m, se, tol);
  }
}

/* 5. Stopped and resumed, or copied, it goes on as it would have. */
static void resumed(void) {
  check_setup u;
  check_setup_gas(&u, 300, 0.1, 0);
  check_setup_paper_box(&u, 0.8);
  u.c.drag = 0.003;
  dm_sim *a = check_make(&u), *b = check_make(&u);
  if (!a || !b) return;
  CHECK(check_run_collisions(a, 30000) == DM_OK && check_run_collisions(b, 30000) == DM_OK, "runs");
  dm_sim *c = check_reload(a, "drag-test");
  if (!c) return;
  CHECK(dm_drag(c) == 0.003, "the drag is kept (%g)", dm_drag(c));
  for (int k = 0; k < 3; k++) {
    CHECK(check_run_collisions(a, 20000) == DM_OK && check_run_collisions(c, 20000) == DM_OK,
          "runs on");
    CHECK(run_to_time(a, dm_time(a) + 7.5) == DM_OK && run_to_time(c, dm_time(c) + 7.5) == DM_OK,
          "runs to a time");
  }
  CHECK(check_same_particles(a, c) && check_same_totals(a, c),
        "the loaded run is the run that did not stop, bit for bit");
  CHECK(run_to_time(b, dm_time(a)) == DM_OK, "b");
  CHECK(dm_totals_get(b)->collisions == dm_totals_get(a)->collisions &&
        check_same_particles(a, b), "a run cut into pieces is the same run");
  dm_free(a);
  dm_free(b);
  dm_free(c);
}

/* 6. What is refused. */
static void refused(void) {
  check_setup u;
  check_setup_gas(&u, 10, 0.05, 0);
  u.c.gravity = 1;
  u.c.drag = 0.1;
  char err[DM_ERR_MAX];
  dm_sim *s = dm_new(&u.c, err, sizeof err);
  CHECK(s == NULL && strstr(err, "drag with gravity") && strstr(err, "transcendental"),
        "drag with gravity refused, saying why: %s", s ? "(made)" : err);
  dm_free(s);
  u.c.gravity = 0;
  u.c.drag = -1;
  s = dm_new(&u.c, err, sizeof err);
  CHECK(s == NULL && strstr(err, "drag"), "a negative drag refused: %s", s ? "(made)" : err);
  dm_free(s);
  u.c.drag = 0.1;
  s = dm_new(&u.c, err, sizeof err);
  CHECK(s != NULL, "drag alone is made");
  if (!s) return;
  CHECK(dm_set_gravity(s, 1) == DM_EINVAL && strstr(dm_error(s), "drag with gravity"),
        "gravity refused while the drag is on: %s", dm_error(s));
  CHECK(dm_set_drag(s, 0) == DM_OK && dm_set_gravity(s, 1) == DM_OK, "drag off, then gravity");
  CHECK(dm_set_drag(s, 0.1) == DM_EINVAL, "drag refused under gravity");
  dm_free(s);
}

int main(void) {
  lone_disk();
  elastic_gas();
  vibrated_books();
  resumed();
  refused();
  haff_with_drag();
  return check_done();
}
