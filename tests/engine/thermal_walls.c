/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** thermal_walls.c — a wall at temperature T sends every disk back with a
** velocity drawn from the flux-weighted Maxwellian at T, and so holds a
** gas, or a lone grain under gravity, at T.
**
** Laws.  Scale s = sqrt(T/m).  A disk leaving the wall has a normal speed
** of density (v/s^2) exp(-v^2/2s^2) (Rayleigh) and a Gaussian tangential
** velocity of variance s^2, independent: so exp(-v_n^2/2s^2) and
** Phi(v_t/s) are independent and uniform on (0, 1).  Its mean kinetic
** energy is (2 s^2 + s^2) m/2 = 3T/2, with variance T^2 (normal part,
** exponential) + T^2/2 (tangential, T/2 chi^2_1) = 3T^2/2.  The wall is
** the canonical boundary condition: the Boltzmann distribution
** exp(-(m v^2/2 + m g y)/T) is stationary, so
**   1. in a gas between two walls at T (elastic sides, elastic
**      collisions) each species ends Maxwellian at T: E = m v^2/2 is
**      exponential of mean T, the direction of v uniform;
**   2. a lone grain on a thermal floor under gravity has, in time
**      average, <m v_x^2> = <m v_y^2> = T and a mean height T/(m g) above
**      contact (the ceiling e^-38 of the way up in probability) — where a
**      saw-tooth floor would pump it without bound;
**   3. a lone disk between walls at T1 (bottom) and T2 (top), elastic
**      sides, carries to each wall the energy the other one gave it: the
**      top gives 3/2 (T2 - T1) a hit on average, the bottom the opposite,
**      each hit an independent difference of two emissions (variance
**      3/2 (T1^2 + T2^2));
**   4. in a gas between walls at T1 != T2 the heat is carried through:
**      the energy the hot wall gives and the cold wall takes are equal and
**      opposite up to the change of the gas's energy, which stays bounded
**      (a few sqrt(N) T), the flux is the same in the first and the second
**      half of the run, and E(t) - E(0) = energy given - dissipated exactly
**      (inelastic gas), with energy_in the sum of the four sides'.
** Also the hand-made hits: on every side, the tallies of one hit are the
** kinetic energy gained and the momentum given, for both components.
**
** Sampling.  Snapshots are taken at fixed times, never at a count of
** collisions: the walls let the gas's energy fluctuate, and a count of
** collisions comes sooner when the gas is hot, so snapshots taken at
** collision counts overweight hot moments (a 2-3 % excess of T was seen).
** The snapshots of law 1 are 200 time units apart (about 18 mean free
** times, and longer than the gas's energy takes to relax): with 20 apart
** they were correlated enough to fail the chi-square (p ~ 1e-6).
**
** Tolerances.  eps = 2^-53.  Distributions: chi-square against the
** uniform grid of the transforms above, rejected at p < 1e-3 (fixed
** seeds; gsl_cdf_chisq_Q; over 8 seeds the p-values of law 1 spread over
** (0.008, 0.98)).  Means: 4 standard errors, from the known variance for
** independent samples (laws 2 heights, 3, and the floor of law 1's), or
** by blocking with at least 16 blocks (laws 1, 2 time averages, 4).  The balance: each event changes the
** energy sums by a few roundings of the energies involved, so after n
** events the residual is below 8 eps n (E + given + lost) for sure and,
** the roundings being of random sign, below 8 eps sqrt(n) (E + given +
** lost) in practice: that is the bound (1.1e-12 for the 1.6e6 events);
** 1.6e-15 and 3.7e-15 were measured.
*/
#include <float.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include "check.h"
#include "sim.h"

#define EPS (DBL_EPSILON / 2)
#define PVALUE 1e-3

/* The incoming velocities and places of the hand-made hits. */
static gsl_rng *draws;
static double rnd(void) { return gsl_rng_uniform(draws); }

static dm_wall thermal(double T) { return (dm_wall){.kind = DM_WALL_THERMAL, .T = T}; }
static dm_wall elastic(void) { return (dm_wall){.kind = DM_WALL_ELASTIC}; }

/* ** A chi-square grid of two uniforms ********************************** */

#define GRID_MAX 128
typedef struct {
  int nu, nv;
  long count[GRID_MAX];
  long n;
} grid;

static void grid_add(grid *g, double u, double v) {
  int iu = (int)(u * g->nu), iv = (int)(v * g->nv);
  iu = iu < 0 ? 0 : iu >= g->nu ? g->nu - 1 : iu;
  iv = iv < 0 ? 0 : iv >= g->nv ? g->nv - 1 : iv;
  g->count[iu * g->nv + iv]++;
  g->n++;
}

/* The p-value of the grid against equal probabilities. */
static double grid_p(const grid *g) {
  int cells = g->nu * g->nv;
  double expect = (double)g->n / cells, chi2 = 0;
  for (int k = 0; k < cells; k++) chi2 += (g->count[k] - expect) * (g->count[k] - expect) / expect;
  return gsl_cdf_chisq_Q(chi2, cells - 1);
}

/* ** 1. The rule, hit by hit ******************************************** */

static dm_sim *lone(double m, double W, double H, double g, const dm_wall walls[4]) {
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  u.sp[0].mass = m;
  u.c.width = W;
  u.c.height = H;
  u.c.gravity = g;
  for (int k = 0; k < 4; k++) u.c.walls[k] = walls[k];
  return check_make(&u);
}

/* Hits on `side` from random incoming velocities: the outgoing pair
   (v_n, v_t) against the law, and each hit's tallies. */
static void hits_on(dm_sim *s, int side, double T, int nhits) {
  const double m = s->species[0].mass, r = s->half_diameter[0], scale = sqrt(T / m);
  const int axis = side == DM_LEFT || side == DM_RIGHT ? 0 : 1;
  const double inward = side == DM_LEFT || side == DM_BOTTOM ? 1 : -1;
  grid g = {10, 10, {0}, 0};
  long outward = 0, bad_energy = 0, bad_impulse = 0;
  for (int k = 0; k < nhits; k++) {
    double vn = -inward * (0.01 + 5 * rnd()), vt = 6 * rnd() - 3;
    body *b = &s->b[0];
    b->x = axis == 0 ? (side == DM_LEFT ? r : s->width - r) : s->width * (0.1 + 0.8 * rnd());
    b->y = axis == 1 ? (side == DM_BOTTOM ? r : s->height - r) : s->height * (0.1 + 0.8 * rnd());
    b->vx = axis == 0 ? vn : vt;
    b->vy = axis == 0 ? vt : vn;
    b->t = s->now;
    memset(&s->tot, 0, sizeof s->tot);
    geo_wall_hit(s, 0, side);
    double vn1 = axis == 0 ? b->vx : b->vy, vt1 = axis == 0 ? b->vy : b->vx;
    if (!(inward * vn1 > 0)) outward++;
    grid_add(&g, exp(-vn1 * vn1 / (2 * scale * scale)), gsl_cdf_ugaussian_P(vt1 / scale));
    double e0 = 0.5 * m * (vn * vn + vt * vt), e1 = 0.5 * m * (vn1 * vn1 + vt1 * vt1);
    if (!(fabs(s->tot.energy_in - (e1 - e0)) <= 16 * EPS * (e0 + e1) &&
          s->tot.wall_energy[side] == s->tot.energy_in))
      bad_energy++;
    if (!(fabs(s->tot.wall_impulse[side][axis] + m * (vn1 - vn)) <= 4 * EPS * m * (fabs(vn) + fabs(vn1)) &&
          fabs(s->tot.wall_impulse[side][1 - axis] + m * (vt1 - vt)) <= 4 * EPS * m * (fabs(vt) + fabs(vt1)) &&
          s->tot.hits[side] == 1))
      bad_impulse++;
  }
  double p = grid_p(&g);
  CHECK(outward == 0, "side %d: %ld of %d disks sent outwards", side, outward, nhits);
  CHECK(p > PVALUE, "side %d, m = %g, T = %g: the outgoing (v_n, v_t) are not the flux-weighted "
        "Maxwellian (chi-square p = %.2g)", side, m, T, p);
  CHECK(bad_energy == 0, "side %d: %ld hits whose energy tally is not the kinetic energy gained",
        side, bad_energy);
  CHECK(bad_impulse == 0, "side %d: %ld hits whose impulse tally is not -m dv", side, bad_impulse);
}

static void rules(void) {
  dm_wall w[4] = {thermal(0.7), thermal(2.5), thermal(1.3), thermal(0.2)};
  dm_sim *s = lone(2.5, 10, 12, 0, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  hits_on(s, DM_LEFT, 0.7, 20000);
  hits_on(s, DM_RIGHT, 2.5, 20000);
  hits_on(s, DM_BOTTOM, 1.3, 20000);
  hits_on(s, DM_TOP, 0.2, 20000);
  dm_free(s);
}

/* ** 2. A gas between two walls at T reaches T ************************** */

/* The snapshot's energies and directions, into one grid per species, and
   the species' kinetic temperatures <m v^2/2>. */
static void gas_snapshot(const dm_sim *s, double T, grid g[2], double temp[2]) {
  double sum[2] = {0, 0};
  long n[2] = {0, 0};
  for (long i = 0; i < dm_count(s); i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    double e = 0.5 * dm_species_get(s, k)->mass * (vx * vx + vy * vy);
    grid_add(&g[k], exp(-e / T), (atan2(vy, vx) + DM_PI) / (2 * DM_PI));
    sum[k] += e;
    n[k]++;
  }
  for (int k = 0; k < 2; k++) temp[k] = sum[k] / (double)n[k];
}

#define NSNAP 100
static void gas_reaches_T(void) {
  const double T = 1.5;
  check_setup u;
  check_setup_gas(&u, 400, 0.02, 0);
  u.c.nspecies = 2;
  u.sp[0].count = u.sp[1].count = 200;
  u.sp[1] = u.sp[0];
  u.sp[1].mass = 3;
  snprintf(u.sp[1].name, DM_NAME_MAX, "heavy");
  u.c.temperature = 0.4;                      /* far from T: the walls must bring it there */
  u.c.walls[DM_BOTTOM] = u.c.walls[DM_TOP] = thermal(T);
  u.c.seed = 11;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make");
  if (!s) return;
  dm_limits lim = {0};
  lim.time = 4000;                            /* some 300 collisions a particle */
  CHECK(dm_run(s, &lim) == DM_OK, "equilibrate: %s", dm_error(s));
  grid g[2] = {{10, 8, {0}, 0}, {10, 8, {0}, 0}};
  double temp[2][NSNAP];
  for (int k = 0; k < NSNAP; k++) {
    lim.time = dm_time(s) + 200;
    CHECK(dm_run(s, &lim) == DM_OK, "run");
    double t2[2];
    gas_snapshot(s, T, g, t2);
    temp[0][k] = t2[0];
    temp[1][k] = t2[1];
  }
  for (int sp = 0; sp < 2; sp++) {
    double p = grid_p(&g[sp]);
    CHECK(p > PVALUE, "species %d: velocities are not Maxwellian at T = %g (chi-square p = %.2g)",
          sp, T, p);
    double mean = check_mean(temp[sp], NSNAP);
    double se = fmax(check_blocked_se(temp[sp], NSNAP, 16), T / sqrt(200.0 * NSNAP));
    CHECK(fabs(mean - T) < 4 * se, "species %d: kinetic temperature %.4f, walls at %g (+- %.4f)",
          sp, mean, T, se);
    printf("gas between walls at T = %g: species %d T = %.4f +- %.4f, chi-square p = %.3f\n", T,
           sp, mean, se, p);
  }
  dm_free(s);
}

/* ** 3. A lone grain on a thermal floor under gravity ********************* */

#define NCHUNK 4000
static void lone_grain_gravity(void) {
  const double T = 1.5, m = 2, g = 1, H = 30, dt = 10;
  dm_wall w[4] = {elastic(), elastic(), thermal(T), elastic()};
  dm_sim *s = lone(m, 10, H, g, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  dm_limits lim = {0};
  lim.time = 50;
  CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
  static double kxx[NCHUNK], kyy[NCHUNK], height[NCHUNK];
  const dm_totals *t = dm_totals_get(s);
  double emax = 0;
  for (int k = 0; k < NCHUNK; k++) {
    double ixx = t->kinetic_integral[0][0], iyy = t->kinetic_integral[1][1];
    lim.time = dm_time(s) + dt;
    CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
    kxx[k] = (t->kinetic_integral[0][0] - ixx) / dt;
    kyy[k] = (t->kinetic_integral[1][1] - iyy) / dt;
    double x, y, vx, vy;
    int sp;
    dm_particle(s, 0, &x, &y, &vx, &vy, &sp);
    height[k] = y - 0.5;
    emax = fmax(emax, dm_kinetic_energy(s) + dm_potential_energy(s));
  }
  double mx = check_mean(kxx, NCHUNK), my = check_mean(kyy, NCHUNK), mh = check_mean(height, NCHUNK);
  double sx = check_blocked_se(kxx, NCHUNK, 16), sy = check_blocked_se(kyy, NCHUNK, 16);
  double sh = T / (m * g) / sqrt((double)NCHUNK);   /* exponential: sd = mean, samples apart */
  CHECK(fabs(mx - T) < 4 * sx, "lone grain: <m vx^2> = %.4f, floor at T = %g (+- %.4f)", mx, T, sx);
  CHECK(fabs(my - T) < 4 * sy, "lone grain: <m vy^2> = %.4f, floor at T = %g (+- %.4f)", my, T, sy);
  CHECK(fabs(mh - T / (m * g)) < 4 * sh, "lone grain: mean height above contact %.4f, T/(m g) = %g "
        "(+- %.4f)", mh, T / (m * g), sh);
  CHECK(emax < 40 * T, "lone grain: its energy stays bounded (largest seen %.3g T)", emax / T);
  printf("lone grain on a floor at T = %g: <m vx^2> = %.4f +- %.4f, <m vy^2> = %.4f +- %.4f, "
         "<y - r> = %.4f +- %.4f (T/mg = %g), largest energy %.1f T\n", T, mx, sx, my, sy, mh,
         sh, T / (m * g), emax / T);
  dm_free(s);
}

/* ** 4. A lone disk between two walls: energy per hit ******************** */

static void lone_between(void) {
  const double T1 = 0.5, T2 = 2, m = 1.5;
  dm_wall w[4] = {elastic(), elastic(), thermal(T1), thermal(T2)};
  dm_sim *s = lone(m, 7, 9, 0, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  dm_limits lim = {0};
  lim.events = 100;
  CHECK(dm_run(s, &lim) == DM_OK, "run");
  const dm_totals *t = dm_totals_get(s);
  double wb = t->wall_energy[DM_BOTTOM], wt = t->wall_energy[DM_TOP];
  uint64_t hb = t->hits[DM_HIT_BOTTOM], ht = t->hits[DM_HIT_TOP];
  lim.events = 600000;
  CHECK(dm_run(s, &lim) == DM_OK, "run");
  double nb = (double)(t->hits[DM_HIT_BOTTOM] - hb), nt = (double)(t->hits[DM_HIT_TOP] - ht);
  double per_top = (t->wall_energy[DM_TOP] - wt) / nt, per_bottom = (t->wall_energy[DM_BOTTOM] - wb) / nb;
  double want = 1.5 * (T2 - T1), sd = sqrt(1.5 * (T1 * T1 + T2 * T2));
  CHECK(fabs(per_top - want) < 4 * sd / sqrt(nt), "lone disk: the top gives %.4f a hit, "
        "3/2 (T2 - T1) = %g (+- %.4f)", per_top, want, sd / sqrt(nt));
  CHECK(fabs(per_bottom + want) < 4 * sd / sqrt(nb), "lone disk: the bottom gives %.4f a hit, "
        "-3/2 (T2 - T1) = %g (+- %.4f)", per_bottom, -want, sd / sqrt(nb));
  CHECK(t->wall_energy[DM_LEFT] == 0 && t->wall_energy[DM_RIGHT] == 0, "elastic sides give nothing");
  printf("lone disk between %g and %g: %.4f and %.4f a hit (+- %.4f), 3/2 dT = %g\n", T1, T2,
         per_top, per_bottom, sd / sqrt(nt), want);
  dm_free(s);
}

/* ** 5. Heat through a gas between walls at T1 != T2 ********************* */

#define NBLOCK 64
static void heat_flux(double alpha) {
  const double T1 = 1, T2 = 4;
  const long n = 200;
  check_setup u;
  check_setup_gas(&u, n, 0.02, 0);
  for (int k = 0; k < 4; k++) u.alpha[k] = alpha;
  u.c.walls[DM_BOTTOM] = thermal(T1);
  u.c.walls[DM_TOP] = thermal(T2);
  u.c.temperature = 0.5 * (T1 + T2);
  u.c.seed = 5;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make");
  if (!s) return;
  double e0 = dm_kinetic_energy(s);
  const dm_totals *t = dm_totals_get(s);
  dm_limits lim = {0};
  lim.time = 3000;                            /* some 100 collisions a particle */
  CHECK(dm_run(s, &lim) == DM_OK, "transient: %s", dm_error(s));
  double e1 = dm_kinetic_energy(s), top1 = t->wall_energy[DM_TOP], bot1 = t->wall_energy[DM_BOTTOM];
  double lost1 = t->energy_lost, time1 = t->time;
  double rate[NBLOCK];
  for (int k = 0; k < NBLOCK; k++) {
    double top = t->wall_energy[DM_TOP], time = t->time;
    lim.time = time + 400;
    CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
    rate[k] = (t->wall_energy[DM_TOP] - top) / (t->time - time);
  }
  double qtop = t->wall_energy[DM_TOP] - top1, qbot = t->wall_energy[DM_BOTTOM] - bot1;
  double lost = t->energy_lost - lost1, de = dm_kinetic_energy(s) - e1;
  /* the gas's energy: fluctuations of a few sqrt(N) T about its mean */
  double bound = 5 * sqrt(2.0 * n) * T2;
  CHECK(qtop > 20 * bound && qbot < 0, "alpha %g: heat flows from the hot wall (%.4g) to the cold "
        "one (%.4g), much more than the gas's energy can change (%.3g)", alpha, qtop, qbot, bound);
  if (alpha == 1)
    CHECK(fabs(qtop + qbot) < bound, "elastic: the walls give %.6g and %.6g, equal and opposite "
          "to within the change of the gas's energy (< %.3g)", qtop, qbot, bound);
  else
    CHECK(fabs(qtop + qbot - lost) < bound, "alpha %g: the walls give %.6g net, the collisions "
          "dissipate %.6g, equal to within %.3g", alpha, qtop + qbot, lost, bound);
  double first = check_mean(rate, NBLOCK / 2), second = check_mean(rate + NBLOCK / 2, NBLOCK / 2);
  double se = check_blocked_se(rate, NBLOCK, 16) * sqrt(2.0);   /* of a half's mean, roughly */
  CHECK(fabs(first - second) < 4 * sqrt(2.0) * se, "alpha %g: the flux is steady: %.5g in the "
        "first half, %.5g in the second (+- %.3g each)", alpha, first, second, se);
  /* the exact balance, from the start */
  double e = dm_kinetic_energy(s), in = t->energy_in, out = t->energy_lost;
  double sides = t->wall_energy[0] + t->wall_energy[1] + t->wall_energy[2] + t->wall_energy[3];
  double scale = e0 + fabs(t->wall_energy[DM_TOP]) + fabs(t->wall_energy[DM_BOTTOM]) + out;
  double tol = 8 * EPS * sqrt((double)t->events) * scale;
  double resid = fabs((e - e0) - (in - out));
  CHECK(resid <= tol, "alpha %g: E - E0 = %.17g, given - lost = %.17g (residual %.3g, allowed %.3g)",
        alpha, e - e0, in - out, resid / scale, tol / scale);
  CHECK(fabs(sides - in) <= tol, "alpha %g: the sides' energies add up to energy_in (%.17g, %.17g)",
        alpha, sides, in);
  printf("alpha %g, walls at %g and %g: flux %.5g (first half %.5g, second %.5g, +- %.2g), "
         "top %.6g, bottom %.6g, lost %.6g, dE %.4g; balance residual %.2g relative over %llu "
         "events\n", alpha, T1, T2, qtop / (t->time - time1), first, second, se, qtop, qbot, lost,
         de, resid / scale, (unsigned long long)t->events);
  dm_free(s);
}

/* ** 6. Refused walls ****************************************************** */

static void refused(void) {
  const double bad[] = {0, -1, NAN, INFINITY};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    check_setup u;
    check_setup_gas(&u, 4, 0.01, 0);
    u.c.walls[DM_TOP] = thermal(bad[k]);
    char err[DM_ERR_MAX] = "";
    dm_sim *s = dm_new(&u.c, err, sizeof err);
    CHECK(s == NULL && strstr(err, "walls.top") && strstr(err, "temperature"),
          "a thermal wall at T = %g is refused: '%s'", bad[k], err);
    dm_free(s);
    u.c.walls[DM_TOP] = thermal(1);
    s = dm_new(&u.c, err, sizeof err);
    CHECK(s != NULL, "a thermal wall at T = 1 is taken: %s", err);
    if (!s) continue;
    dm_wall w[4] = {elastic(), elastic(), elastic(), thermal(bad[k])};
    CHECK(dm_set_walls(s, w) == DM_EINVAL && strstr(dm_error(s), "walls.top") &&
          dm_wall_get(s, DM_TOP).T == 1, "dm_set_walls refuses T = %g and keeps the old walls", bad[k]);
    dm_free(s);
  }
}

int main(void) {
  draws = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(draws, 4242);
  rules();
  gas_reaches_T();
  lone_grain_gravity();
  lone_between();
  heat_flux(1);
  heat_flux(0.9);
  refused();
  gsl_rng_free(draws);
  return check_done();
}
