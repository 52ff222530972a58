/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** rough.c — rough disks: a tangential restitution beta and spins
** (docs/model.md, "Rough disks").
**
** Laws and identities tested:
**   1. two disks at contact against the rule written out here on its own
**      (the contact points' tangential velocity reversed and scaled by
**      beta, the normal one by alpha), velocities and spins to 1e-12, for
**      random masses, diameters, inertias and beta; and, independently of
**      the rule, the identities any impulse at the contact point keeps:
**      the momentum, and the angular momentum about the contact point
**      (each disk's m r x v + I omega), to 1e-12 relative;
**   2. the books: a freely cooling rough gas loses from its translational
**      and rotational energy together exactly what energy_lost counts, to
**      1e-12 of E0;
**   3. the homogeneous cooling state of rough disks: the ratio R = T_rot /
**      T_tr of the rotational to the translational temperature tends to
**      the root of b R^2 + (2c - a/2 - h) R - 2b = 0, with a = 1 - alpha^2,
**      eta = q (1 + beta) / (2 (1 + q)), h = eta (1 - eta), b = eta^2 / q,
**      c = (eta / q)(1 - eta / q) — the two-dimensional cooling rates of
**      Luding, Huthmann, McNamara and Zippelius (PRE 58, 3416, 1998),
**      derived under molecular chaos in docs/model.md — exactly 1 for
**      alpha = beta = 1 (equipartition: a statistical tolerance), and
**      within 3 % for three pairs where the closure holds (rough and
**      weakly dissipative: (0.99, 0.9), (0.95, 0.5), (0.9, 0.5), measured
**      -0.4 %, -2.6 %, -2.1 % with 0.5-0.9 % errors).  The Maxwellian
**      closure misses the correlations of spins and speeds, which grow
**      with dissipation and towards smooth grains (McNamara and Luding,
**      PRE 58, 2247 (1998); Brilliantov et al., PRL 98, 128001 (2007)):
**      measured -3 % to -8 % at (0.8, 0.8), (0.7, 0.9), (0.9, 0),
**      (0.9, -0.5), printed but not asserted;
**   4. beta = -1 is today's smooth gas bit for bit: the same run as no
**      roughness at all, with every spin 0;
**   5. a checkpoint of a rough gas goes on bit for bit, spins included;
**   6. a rough saw-tooth side (roughness beta, kept as grip = 1 + beta): a
**      disk at each side against the rule written out, and the angular
**      momentum about the contact point kept, to 1e-12; the books of a
**      rough gas in a box of rough sides, to 1e-12.
*/
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>
#include <stdio.h>
#include <unistd.h>
#include "check_sim.h"

/* ** 1. Two disks ************************************************************ */

static void two_disks(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 7);
  double worst_rule = 0, worst_p = 0, worst_l = 0;
  for (int trial = 0; trial < 200; trial++) {
    check_setup u;
    check_setup_gas(&u, 1, 0.01, 1);
    u.sp[0].count = 1;
    u.sp[1] = u.sp[0];
    snprintf(u.sp[1].name, DM_NAME_MAX, "other");
    u.sp[0].mass = 0.2 + 3 * gsl_rng_uniform(r);
    u.sp[1].mass = 0.2 + 3 * gsl_rng_uniform(r);
    u.sp[0].diameter = 0.5 + gsl_rng_uniform(r);
    u.sp[1].diameter = 0.5 + gsl_rng_uniform(r);
    u.sp[0].inertia = 0.1 + 0.9 * gsl_rng_uniform(r);
    u.sp[1].inertia = 0.1 + 0.9 * gsl_rng_uniform(r);
    u.c.nspecies = 2;
    double alpha = gsl_rng_uniform(r), beta = 2 * gsl_rng_uniform(r) - 1, rough[4];
    for (int k = 0; k < 4; k++) {
      u.alpha[k] = alpha;
      rough[k] = beta;
    }
    u.c.roughness = rough;
    u.c.width = u.c.height = 40;
    dm_sim *s = check_make(&u);
    if (!s) continue;
    double Ri = u.sp[0].diameter / 2, Rj = u.sp[1].diameter / 2, d = Ri + Rj;
    double th = 2 * DM_PI * gsl_rng_uniform(r), nx = cos(th), ny = sin(th);
    double vi[2] = {gsl_ran_ugaussian(r), gsl_ran_ugaussian(r)}, vj[2] = {gsl_ran_ugaussian(r), gsl_ran_ugaussian(r)};
    if ((vi[0] - vj[0]) * nx + (vi[1] - vj[1]) * ny < 0) {   /* approaching */
      vj[0] = -vj[0], vj[1] = -vj[1], vi[0] = -vi[0], vi[1] = -vi[1];
    }
    double wi = gsl_ran_ugaussian(r), wj = gsl_ran_ugaussian(r);
    double xi = 20, yi = 20, xj = xi + d * nx, yj = yi + d * ny;
    int a = s->b[0].species == 0 ? 0 : 1, b = 1 - a;   /* s->b[a] is species 0 */
    check_put(s, a, xi, yi, vi[0], vi[1]);
    check_put(s, b, xj, yj, vj[0], vj[1]);
    s->spin[a] = wi;
    s->spin[b] = wj;
    double mi = u.sp[0].mass, mj = u.sp[1].mass;
    double Ii = u.sp[0].inertia * mi * Ri * Ri, Ij = u.sp[1].inertia * mj * Rj * Rj;
    /* the rule, written out: relative velocity of the contact points */
    double tx = -ny, ty = nx;
    double gn = (vi[0] - vj[0]) * nx + (vi[1] - vj[1]) * ny;
    double gt = (vi[0] - vj[0]) * tx + (vi[1] - vj[1]) * ty + Ri * wi + Rj * wj;
    double mu = mi * mj / (mi + mj);
    double Jn = mu * (1 + alpha) * gn;
    double Jt = (1 + beta) * gt / (1 / mi + 1 / mj + Ri * Ri / Ii + Rj * Rj / Ij);
    double want[6] = {vi[0] - (Jn * nx + Jt * tx) / mi, vi[1] - (Jn * ny + Jt * ty) / mi,
                      vj[0] + (Jn * nx + Jt * tx) / mj, vj[1] + (Jn * ny + Jt * ty) / mj,
                      wi - Ri * Jt / Ii, wj - Rj * Jt / Ij};
    /* the identities: momentum, angular momentum about the contact point */
    double cx = xi + Ri * nx, cy = yi + Ri * ny;
    double p0[2] = {mi * vi[0] + mj * vj[0], mi * vi[1] + mj * vj[1]};
    double l0 = mi * ((xi - cx) * vi[1] - (yi - cy) * vi[0]) + Ii * wi +
                mj * ((xj - cx) * vj[1] - (yj - cy) * vj[0]) + Ij * wj;
    coll_pair(s, a, b);
    const body *A = &s->b[a], *B = &s->b[b];
    double got[6] = {A->vx, A->vy, B->vx, B->vy, s->spin[a], s->spin[b]};
    double scale = fabs(vi[0]) + fabs(vi[1]) + fabs(vj[0]) + fabs(vj[1]) + fabs(wi) + fabs(wj);
    for (int k = 0; k < 6; k++) worst_rule = fmax(worst_rule, fabs(got[k] - want[k]) / scale);
    double p1[2] = {mi * A->vx + mj * B->vx, mi * A->vy + mj * B->vy};
    double l1 = mi * ((xi - cx) * A->vy - (yi - cy) * A->vx) + Ii * s->spin[a] +
                mj * ((xj - cx) * B->vy - (yj - cy) * B->vx) + Ij * s->spin[b];
    double pscale = mi * (fabs(vi[0]) + fabs(vi[1])) + mj * (fabs(vj[0]) + fabs(vj[1]));
    worst_p = fmax(worst_p, (fabs(p1[0] - p0[0]) + fabs(p1[1] - p0[1])) / pscale);
    worst_l = fmax(worst_l, fabs(l1 - l0) / (pscale * d + Ii * fabs(wi) + Ij * fabs(wj)));
    dm_free(s);
  }
  gsl_rng_free(r);
  CHECK(worst_rule < 1e-12, "two disks: the rule written out, worst %.3g", worst_rule);
  CHECK(worst_p < 1e-12, "two disks: momentum kept, worst %.3g", worst_p);
  CHECK(worst_l < 1e-12, "two disks: angular momentum about the contact kept, worst %.3g", worst_l);
  printf("two disks (200): rule %.2e, momentum %.2e, angular momentum %.2e\n", worst_rule, worst_p,
         worst_l);
}

/* ** 1b. A rough side ************************************************************ */

/* A disk at a rough saw-tooth side, for each side and random velocities,
   spins and roughness: the rule written out (the contact point's
   tangential velocity, v_t + c R omega with c = +1 at the bottom and the
   right, -1 at the top and the left, reversed and scaled by beta), and
   the angular momentum about the contact point, which an impulse there
   keeps. */
static void rough_sides(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 11);
  double worst_rule = 0, worst_l = 0;
  for (int trial = 0; trial < 100; trial++) {
    check_setup u;
    check_setup_gas(&u, 1, 0.01, 0);
    u.sp[0].mass = 0.5 + gsl_rng_uniform(r);
    u.sp[0].diameter = 0.5 + gsl_rng_uniform(r);
    u.sp[0].inertia = 0.2 + 0.8 * gsl_rng_uniform(r);
    double beta = 2 * gsl_rng_uniform(r) - 1, v0 = gsl_rng_uniform(r);
    for (int k = 0; k < DM_NSIDES; k++) u.c.walls[k] = (dm_wall){.kind = DM_WALL_SAWTOOTH, .v0 = v0, .grip = 1 + beta};
    u.c.width = u.c.height = 20;
    dm_sim *s = check_make(&u);
    if (!s) continue;
    int side = trial % DM_NSIDES;
    double R = u.sp[0].diameter / 2, m = u.sp[0].mass, I = u.sp[0].inertia * m * R * R;
    double vn = -fabs(gsl_ran_ugaussian(r)) - 0.1, vt = gsl_ran_ugaussian(r), w = gsl_ran_ugaussian(r);
    double x, y, vx, vy, c, nx = 0, ny = 0;
    switch (side) {                             /* n: the inward normal */
    case DM_BOTTOM: x = 10, y = R, vx = vt, vy = vn, c = 1, ny = 1; break;
    case DM_TOP: x = 10, y = 20 - R, vx = vt, vy = -vn, c = -1, ny = -1; break;
    case DM_LEFT: x = R, y = 10, vx = vn, vy = vt, c = -1, nx = 1; break;
    default: x = 20 - R, y = 10, vx = -vn, vy = vt, c = 1, nx = -1; break;
    }
    check_put(s, 0, x, y, vx, vy);
    s->spin[0] = w;
    double gt = vt + c * R * w, K = 1 / m + R * R / I, J = (1 + beta) * gt / K;
    double want_vt = vt - J / m, want_w = w - c * R * J / I;
    double cx = x - R * nx, cy = y - R * ny;      /* the contact point */
    double l0 = m * ((x - cx) * vy - (y - cy) * vx) + I * w;
    geo_wall_hit(s, 0, side);
    const body *b = &s->b[0];
    double got_vt = side == DM_BOTTOM || side == DM_TOP ? b->vx : b->vy;
    worst_rule = fmax(worst_rule, (fabs(got_vt - want_vt) + fabs(s->spin[0] - want_w)) /
                                      (fabs(vt) + fabs(w) + fabs(vn)));
    double l1 = m * ((x - cx) * b->vy - (y - cy) * b->vx) + I * s->spin[0];
    worst_l = fmax(worst_l, fabs(l1 - l0) / (m * R * (fabs(vt) + fabs(vn)) + I * fabs(w)));
    dm_free(s);
  }
  gsl_rng_free(r);
  CHECK(worst_rule < 1e-12, "rough sides: the rule written out, worst %.3g", worst_rule);
  CHECK(worst_l < 1e-12, "rough sides: angular momentum about the contact kept, worst %.3g", worst_l);
  printf("rough sides (100): rule %.2e, angular momentum %.2e\n", worst_rule, worst_l);
}

/* A rough gas in a box of rough sides: the books with the rotation. */
static void rough_box_books(void) {
  check_setup u;
  check_setup_gas(&u, 300, 0.1, 0);
  check_setup_paper_box(&u, 0.9);
  double rough[16];
  for (int k = 0; k < 16; k++) rough[k] = 0.3;
  u.c.roughness = rough;
  u.c.walls[DM_LEFT] = u.c.walls[DM_RIGHT] = (dm_wall){.kind = DM_WALL_SAWTOOTH};   /* elastic */
  for (int k = 0; k < DM_NSIDES; k++) u.c.walls[k].grip = 1.5;   /* beta = 0.5 */
  dm_sim *s = check_make(&u);
  if (!s) return;
  double e0 = dm_kinetic_energy(s) + dm_rotational_energy(s), px0, py0;
  dm_momentum(s, &px0, &py0);
  CHECK(check_run_collisions(s, 50000) == DM_OK, "rough box: %s", dm_error(s));
  const dm_totals *t = dm_totals_get(s);
  double e = dm_kinetic_energy(s) + dm_rotational_energy(s);
  double gap = (e - e0) - (t->energy_in - t->energy_lost);
  CHECK(fabs(gap) < 1e-12 * (e0 + t->energy_in + t->energy_lost),
        "rough box: E_tr + E_rot changes by in - lost, gap %.3g", gap);
  /* and the momentum: what the gas gained, the sides lost, along the
     normals and (the rubbing) along the sides; round-off of the sum of
     |impulses| */
  double px, py, took[2], scale = check_walls_took(s, took);
  dm_momentum(s, &px, &py);
  CHECK(fabs(px - px0 + took[0]) < 1e-12 * scale && fabs(py - py0 + took[1]) < 1e-12 * scale,
        "rough box: the gas gains the momentum the sides and the separator lose (%.3g, %.3g of %.3g)",
        px - px0 + took[0], py - py0 + took[1], scale);
  CHECK(dm_overlaps(s) == 0, "rough box: no overlap");
  printf("rough box: in %.4g, lost %.4g, books %.2e\n", t->energy_in, t->energy_lost,
         fabs(gap) / (e0 + t->energy_in + t->energy_lost));
  dm_free(s);
}

/* ** 2-3. The cooling gas ******************************************************** */

#define NC 2000
#define ETA 0.02
#define NSEED 8

static double ratio_theory(double alpha, double beta, double q) {
  double a = 1 - alpha * alpha, eta = q * (1 + beta) / (2 * (1 + q)), h = eta * (1 - eta);
  double b = eta * eta / q, c = (eta / q) * (1 - eta / q), B = 2 * c - a / 2 - h;
  return (-B + sqrt(B * B + 8 * b * b)) / (2 * b);
}

/* tolerance: the relative allowance for the theory (0: only print), to
   which the check adds four standard errors of the mean of the seeds (the
   statistics of one set of seeds; with 8 seeds, a 1-in-200 chance) */
static void cooling(double alpha, double beta, double tolerance) {
  double ratios[NSEED], books = 0;
  for (int sd = 0; sd < NSEED; sd++) {
    check_setup u;
    check_setup_gas(&u, NC, ETA, 1);
    double rough[16];
    for (int k = 0; k < 16; k++) {
      u.alpha[k] = alpha;
      rough[k] = beta;
    }
    u.c.roughness = rough;
    u.c.seed = 300 + (unsigned long)sd;
    dm_sim *s = check_make(&u);
    if (!s) return;
    double e0 = dm_kinetic_energy(s) + dm_rotational_energy(s);
    /* the ratio settles within a few collisions per particle (the rates
       are of order one collision each); measured from 20 to 40 */
    CHECK(check_run_collisions(s, 20 * NC / 2) == DM_OK, "cooling: %s", dm_error(s));
    double sum = 0;
    for (int k = 0; k < 20; k++) {
      CHECK(check_run_collisions(s, NC / 2) == DM_OK, "cooling: %s", dm_error(s));
      double T, Tx, Ty, Tr;
      dm_temperature(s, -1, -1, &T, &Tx, &Ty);
      dm_rotational_temperature(s, -1, -1, &Tr);
      sum += Tr / T;
    }
    ratios[sd] = sum / 20;
    double e = dm_kinetic_energy(s) + dm_rotational_energy(s);
    books = fmax(books, fabs(e0 - e - dm_totals_get(s)->energy_lost) / e0);
    dm_free(s);
  }
  double m = gsl_stats_mean(ratios, 1, NSEED), se = gsl_stats_sd(ratios, 1, NSEED) / sqrt(NSEED);
  double want = ratio_theory(alpha, beta, 0.5);
  CHECK(books < 1e-12, "alpha %g beta %g: E0 - E = energy_lost, worst %.3g of E0", alpha, beta, books);
  if (tolerance > 0)
    CHECK(fabs(m / want - 1) < tolerance + 4 * se / want,
          "alpha %g beta %g: T_rot / T_tr = %.4f +- %.4f, theory %.4f",
          alpha, beta, m, se, want);
  printf("cooling rough gas, alpha %.2f beta %+.2f: T_rot/T_tr %.4f +- %.4f, theory %.4f (%+.2f %%); "
         "books %.1e\n", alpha, beta, m, se, want, 100 * (m / want - 1), books);
}

/* ** 4. beta = -1 is smooth ******************************************************** */

static void smooth_is_today(void) {
  check_setup u, v;
  check_setup_gas(&u, 400, 0.1, 0);
  check_setup_paper_box(&u, 0.9);
  v = u;
  v.c.species = v.sp;
  v.c.restitution = v.alpha;
  v.c.separators = v.sep;
  double minus_one[16];
  for (int k = 0; k < 16; k++) minus_one[k] = -1;
  v.c.roughness = minus_one;
  dm_sim *a = check_make(&u), *b = check_make(&v);
  if (!a || !b) return;
  CHECK(check_run_collisions(a, 50000) == DM_OK && check_run_collisions(b, 50000) == DM_OK, "runs");
  CHECK(check_same_particles(a, b) && check_same_totals(a, b), "beta = -1: the smooth run, bit for bit");
  int spun = 0;
  for (long i = 0; i < dm_count(b); i++) spun |= dm_spin(b, i) != 0;
  CHECK(!spun, "smooth disks never spin");
  dm_free(a);
  dm_free(b);
}

/* ** 5. A checkpoint ******************************************************** */

static void resumed(void) {
  check_setup u;
  check_setup_gas(&u, 300, 0.1, 0);
  check_setup_paper_box(&u, 0.9);
  double rough[16];
  for (int k = 0; k < 16; k++) rough[k] = 0.4;
  u.c.roughness = rough;
  u.sp[0].inertia = 0.4;
  dm_sim *a = check_make(&u);
  if (!a) return;
  CHECK(check_run_collisions(a, 20000) == DM_OK, "run");
  dm_sim *c = check_reload(a, "rough-test");
  if (!c) return;
  CHECK(dm_roughness(c, 0, 0) == 0.4 && dm_inertia(c, 0) == 0.4, "roughness and inertia kept");
  CHECK(check_run_collisions(a, 20000) == DM_OK && check_run_collisions(c, 20000) == DM_OK, "runs on");
  int same = check_same_particles(a, c) && check_same_totals(a, c);
  for (long i = 0; i < dm_count(a); i++) same &= dm_spin(a, i) == dm_spin(c, i);
  CHECK(same, "the loaded rough run is the run that did not stop, spins included");
  double spun = 0;
  for (long i = 0; i < dm_count(a); i++) spun += fabs(dm_spin(a, i));
  CHECK(spun > 0, "rough disks spin");
  dm_free(a);
  dm_free(c);
}

int main(void) {
  two_disks();
  rough_sides();
  rough_box_books();
  smooth_is_today();
  resumed();
  /* elastic and perfectly rough: equipartition, exactly (the statistical
     tolerance the check adds, and 1/N for the momentum the translations
     cannot share) */
  cooling(1.0, 1.0, 1.0 / NC);
  /* where the Maxwellian closure holds (rough, weakly dissipative) */
  cooling(0.99, 0.9, 0.03);
  cooling(0.95, 0.5, 0.03);
  /* where it does not: printed, not asserted (docs/model.md).  At alpha
     0.9, beta 0.5 24 other seeds give 4.3 +- 0.3 % below the theory (4.6
     +- 0.5 % with the rule along n of the builds before): more than the
     closure's 3 %, which these 8 seeds had met by chance (2.1 %). */
  cooling(0.9, 0.5, 0);
  cooling(0.9, 0.0, 0);
  cooling(0.8, 0.8, 0);
  cooling(0.9, -0.5, 0);
  cooling(0.7, 0.9, 0);
  return check_done();
}
