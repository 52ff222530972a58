/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** robustness.c — degenerate contacts, dense and driven runs, changes
** between runs, and the edge cases of making and running a simulation.
**
** What.
**  1. Two disks exactly at contact and approaching collide at once (at
**     the same clock, before anything else), also when round-off has put
**     them a hair inside each other, or a visible 1e-3 inside: overlaps
**     never grow.
**  2. Grazing at impact parameter sigma (1 - 1e-12): the collision is
**     found, at the analytic time, with the analytic (tiny) deflection;
**     at sigma (1 + 1e-12) it is not.
**  3. Simultaneous events: a disk reaching the floor exactly when another
**     disk reaches it (the two impulses are orthogonal, so the outcome is
**     exact whatever the order); a disk reaching a corner; three and ten
**     disks touching in a row (Newton's cradle).
**  4. An elastic gas at packing 0.7 from a lattice, 2e5 collisions: no
**     overlap, energy kept.  An inelastic (alpha = 0.8) dense (0.3) gas
**     between saw-tooth walls, 1e5 collisions: no overlap, the energy
**     balance dE = energy_in - energy_lost closes.
**  5. Changes between runs (dm_add, dm_remove, dm_set_separators,
**     dm_set_walls): the counts are exact per species and compartment;
**     the old particles keep their velocities exactly; the energy jumps by
**     exactly the kinetic energy added or removed and not at all for
**     walls and separators; the running totals are not disturbed; the
**     energy balance of every run between changes closes.  A change that
**     fails (separators cutting a disk, walls cutting a disk, periodic
**     floor with separators) returns its error and changes nothing: a twin
**     simulation that never saw the call runs on the same trajectory.
**  6. dm_new with more than close packing fails with a clear message; zero
**     particles; one particle; every particle at rest; an inelastic
**     collapse — runs with a time limit return DM_OK at that time, runs
**     that wait for collisions return an error, never hang; an interrupt
**     stops a run; a time limit already past leaves the clock alone.
**  7. dm_add into the compartment of a periodic ring that wraps round the
**     seam fills both of its strips.
**
** Tolerances.  eps = 2^-53.  Hand-made contacts along an axis are exact
** (dyadic positions and velocities).  A grazing contact at b = sigma
** (1 - x) is ill-conditioned: the discriminant v^2 h^2, h = sigma sqrt(2x),
** comes from cancelling terms of size (D v)^2 (D the distance flown), so
** the contact time is good to ~dt eps D / h and the normal to ~eps D^2 /
** h^2: 1e-9 and 1e-3 relative here; allowed 1e-7 and 2e-2.  Energies over
** a run: each event adds a rounding of relative size eps to E and to the
** sums, randomly, so 1e5-1e6 events give ~1e-13; allowed 1e-10 (elastic)
** and 1e-11 of E + in + lost (driven).  Positions compared across twin
** runs: ulp differences amplified by the collisions of a few hundred
** events in a dilute gas stay far below 1e-9.
*/
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include "check_sim.h"

#define EPS (DBL_EPSILON / 2)

/* ** Hand-made states **************************************************** */

/* n disks of mass 1 and diameter 1 in a 40 x 40 elastic box. */
static dm_sim *make_n(long n, double alpha) {
  check_setup u;
  check_setup_gas(&u, n, 0.01, 0);
  u.c.width = u.c.height = 40;
  for (int k = 0; k < 16; k++) u.alpha[k] = alpha;
  return check_make(&u);
}

static void get(const dm_sim *s, long i, double *x, double *y, double *vx, double *vy) {
  int sp;
  dm_particle(s, i, x, y, vx, vy, &sp);
}

static dm_status run_events(dm_sim *s, uint64_t more) {
  dm_limits lim = {0};
  lim.events = dm_totals_get(s)->events + more;
  return dm_run(s, &lim);
}

static dm_status run_for(dm_sim *s, double dt) {
  dm_limits lim = {0};
  lim.time = dm_time(s) + dt;
  return dm_run(s, &lim);
}

/* ** 1. At contact ******************************************************** */

static void at_contact(double gap, const char *what) {
  dm_sim *s = make_n(2, 1);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = s->clock = 0;
  check_put(s, 0, 10, 20, 0.5, 0);
  check_put(s, 1, 11 + gap, 20, -0.25, 0);
  check_restart(s);
  double t0 = dm_time(s);
  const dm_totals *t = dm_totals_get(s);
  CHECK(run_events(s, 1) == DM_OK, "run: %s", dm_error(s));
  double x0, y0, vx0, vy0, x1, y1, vx1, vy1;
  get(s, 0, &x0, &y0, &vx0, &vy0);
  get(s, 1, &x1, &y1, &vx1, &vy1);
  /* equal masses, elastic, head on: they swap velocities, to the round-off
     of the rule (applied along r, not a unit vector: a few ulps) */
  int swapped = fabs(vx0 + 0.25) <= 4 * DBL_EPSILON * 0.5 && fabs(vx1 - 0.5) <= 4 * DBL_EPSILON * 0.5;
  CHECK(t->collisions == 1 && dm_time(s) == t0 && swapped,
        "%s: the first event is the collision, at once (collisions %llu, dt %.3g, v %.17g %.17g)",
        what, (unsigned long long)t->collisions, dm_time(s) - t0, vx0, vx1);
  CHECK(run_for(s, 5) == DM_OK, "run: %s", dm_error(s));
  get(s, 0, &x0, &y0, &vx0, &vy0);
  get(s, 1, &x1, &y1, &vx1, &vy1);
  CHECK(t->collisions == 1 && x1 - x0 > 1, "%s: they part (distance %.17g)", what, x1 - x0);
  CHECK(dm_overlaps(s) == 0, "%s: no overlap afterwards", what);
  dm_free(s);
}

/* A pair approaching at an angle, a hair inside each other: collide now. */
static void inside_at_angle(void) {
  dm_sim *s = make_n(2, 0.7);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = s->clock = 0;
  double th = 0.3, d = 1 - 1e-14;
  check_put(s, 0, 15, 15, 1, 0.2);
  check_put(s, 1, 15 + d * cos(th), 15 + d * sin(th), -0.3, 0.1);
  check_restart(s);
  double t0 = dm_time(s);
  CHECK(run_events(s, 1) == DM_OK && dm_totals_get(s)->collisions == 1 && dm_time(s) == t0,
        "a hair inside, approaching at an angle: collide at once");
  CHECK(run_for(s, 3) == DM_OK && dm_overlaps(s) == 0, "and part");
  dm_free(s);
}

/* ** 2. Grazing ********************************************************** */

static void grazing(double x, double alpha) {
  dm_sim *s = make_n(2, alpha);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = s->clock = 0;
  const double D = 5, v = 1.5, b = 1 + x;       /* x < 0: hits, x > 0: misses */
  check_put(s, 0, 10, 20, v, 0);
  check_put(s, 1, 10 + D, 20 + b, 0, 0);
  check_restart(s);
  double t0 = dm_time(s);
  const dm_totals *t = dm_totals_get(s);
  dm_limits lim = {0};
  lim.time = t0 + 2 * D / v;
  lim.collisions = 1;
  CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
  if (x > 0) {
    CHECK(t->collisions == 0, "impact parameter sigma (1 + %g): no collision", x);
    dm_free(s);
    return;
  }
  long double h = sqrtl(1 - (long double)b * b);
  long double tc = (D - h) / v;
  CHECK(t->collisions == 1 && fabsl(dm_time(s) - t0 - tc) <= 1e-7 * tc,
        "impact parameter sigma (1 - %g): collision at %.17g, analytic %.17Lg", -x, dm_time(s) - t0,
        tc);
  double x0, y0, vx0, vy0, x1, y1, vx1, vy1;
  get(s, 0, &x0, &y0, &vx0, &vy0);
  get(s, 1, &x1, &y1, &vx1, &vy1);
  /* j gets (1 + alpha)/2 g.n along n, g.n = v h (n = (h, b), |n| = 1) */
  long double dv = 0.5L * (1 + alpha) * v * h;
  long double want_x = dv * h, want_y = dv * b;
  CHECK(fabsl(vx1 - want_x) <= 2e-2 * fabsl(want_x) + 1e-300 &&
            fabsl(vy1 - want_y) <= 2e-2 * fabsl(want_y),
        "grazing deflection (%.17g, %.17g), analytic (%.17Lg, %.17Lg)", vx1, vy1, want_x, want_y);
  CHECK(fabs(vx0 + vx1 - v) <= 4 * EPS * v && fabs(vy0 + vy1) <= 4 * EPS * v,
        "grazing: momentum kept (%.3g, %.3g)", vx0 + vx1 - v, vy0 + vy1);
  double e = 0.5 * (vx0 * vx0 + vy0 * vy0 + vx1 * vx1 + vy1 * vy1);
  CHECK(fabs(0.5 * v * v - e - t->energy_lost) <= 8 * EPS * v * v,
        "grazing: energy balance (%.3g)", 0.5 * v * v - e - t->energy_lost);
  CHECK(run_for(s, 20) == DM_OK && dm_overlaps(s) == 0, "grazing: no overlap after");
  dm_free(s);
}

/* ** 3. Simultaneous events ********************************************* */

static void wall_and_disk(void) {
  dm_sim *s = make_n(2, 1);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = s->clock = 0;
  check_put(s, 0, 5, 1.5, 0, -1);                      /* reaches the floor (y = 0.5) at t = 1 */
  check_put(s, 1, 8, 0.5, -2, 0);                      /* along the floor, reaches x = 6 at t = 1 */
  check_restart(s);
  CHECK(run_for(s, 1.5) == DM_OK, "run: %s", dm_error(s));
  double x0, y0, vx0, vy0, x1, y1, vx1, vy1;
  get(s, 0, &x0, &y0, &vx0, &vy0);
  get(s, 1, &x1, &y1, &vx1, &vy1);
  const dm_totals *t = dm_totals_get(s);
  CHECK(vx0 == -2 && vy0 == 1 && vx1 == 0 && vy1 == 0 && t->collisions == 1 &&
            t->hits[DM_HIT_BOTTOM] == 1,
        "floor and disk at once: A (%.17g, %.17g), B (%.17g, %.17g), expected (-2, 1) and (0, 0)",
        vx0, vy0, vx1, vy1);
  CHECK(x0 == 4 && y0 == 1 && x1 == 6 && y1 == 0.5 && dm_overlaps(s) == 0,
        "floor and disk at once: A at (%.17g, %.17g), B at (%.17g, %.17g)", x0, y0, x1, y1);
  /* a corner: both walls at the same instant */
  s->now = s->clock = 0;
  check_put(s, 0, 1.5, 1.5, -1, -1);
  check_put(s, 1, 30, 30, 0, 0);
  check_restart(s);
  CHECK(run_for(s, 2) == DM_OK, "run: %s", dm_error(s));
  get(s, 0, &x0, &y0, &vx0, &vy0);
  CHECK(vx0 == 1 && vy0 == 1 && x0 == 1.5 && y0 == 1.5 && dm_overlaps(s) == 0,
        "corner: back out along the diagonal, at (%.17g, %.17g) v (%.17g, %.17g)", x0, y0, vx0, vy0);
  dm_free(s);
}

/* k disks touching in a row, the first moving into the rest. */
static void cradle(long k, double alpha) {
  dm_sim *s = make_n(k, alpha);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = s->clock = 0;
  for (long i = 0; i < k; i++) check_put(s, i, 5 + (double)i, 20, i == 0 ? 1 : 0, 0);
  check_restart(s);
  CHECK(run_for(s, 10) == DM_OK, "run: %s", dm_error(s));
  const dm_totals *t = dm_totals_get(s);
  double p = 0, e = 0, vprev = -INFINITY, xprev = -INFINITY;
  int ordered = 1, exact = 1;
  for (long i = 0; i < k; i++) {
    double x, y, vx, vy;
    get(s, i, &x, &y, &vx, &vy);
    p += vx;
    e += 0.5 * vx * vx;
    if (vx < vprev || x - xprev < 1 - 1e-12 || vy != 0 || y != 20) ordered = 0;
    if (alpha == 1 && vx != (i == k - 1 ? 1 : 0)) exact = 0;
    vprev = vx;
    xprev = x;
  }
  CHECK(ordered && dm_overlaps(s) == 0, "cradle of %ld (alpha %g): in order, apart, on the line",
        k, alpha);
  CHECK(fabs(p - 1) <= 8 * (double)k * EPS, "cradle of %ld: momentum %.17g", k, p);
  CHECK(fabs(0.5 - e - t->energy_lost) <= 8 * (double)k * EPS, "cradle of %ld: energy balance "
        "%.3g", k, 0.5 - e - t->energy_lost);
  if (alpha == 1)
    CHECK(exact && t->collisions == (uint64_t)(k - 1),
          "elastic cradle of %ld: the last one leaves at v, the rest at rest, exactly (%llu "
          "collisions)", k, (unsigned long long)t->collisions);
  dm_free(s);
}

/* ** 4. Long runs ********************************************************* */

static void elastic_dense(void) {
  check_setup u;
  check_setup_gas(&u, 400, 0.7, 1);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make at packing 0.7");
  if (!s) return;
  CHECK(dm_overlaps(s) == 0, "packing 0.7: no overlap at the start");
  double e0 = dm_kinetic_energy(s);
  for (int c = 0; c < 10; c++) {
    CHECK(check_run_collisions(s, 20000) == DM_OK, "run: %s", dm_error(s));
    CHECK(dm_overlaps(s) == 0, "packing 0.7: overlaps after chunk %d: %ld", c, dm_overlaps(s));
  }
  double e = dm_kinetic_energy(s);
  CHECK(fabs(e - e0) <= 1e-10 * e0, "packing 0.7: energy drift %.3g relative", (e - e0) / e0);
  CHECK(dm_totals_get(s)->energy_lost == 0, "elastic: nothing lost");
  dm_free(s);
}

static void driven_dense(void) {
  check_setup u;
  check_setup_gas(&u, 400, 0.3, 0);
  for (int k = 0; k < 16; k++) u.alpha[k] = 0.8;
  u.c.walls[DM_BOTTOM] = (dm_wall){.kind = DM_WALL_SAWTOOTH, .v0 = 1};
  u.c.walls[DM_TOP] = (dm_wall){.kind = DM_WALL_SAWTOOTH, .v0 = 1};
  u.c.seed = 11;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make driven dense");
  if (!s) return;
  double e0 = dm_kinetic_energy(s);
  const dm_totals *t = dm_totals_get(s);
  for (int c = 0; c < 10; c++) {
    dm_status st = check_run_collisions(s, 10000);
    CHECK(st == DM_OK, "driven dense run: %s", dm_error(s));
    if (st != DM_OK) break;
    double e = dm_kinetic_energy(s);
    double scale = e0 + t->energy_in + t->energy_lost;
    CHECK(fabs((e - e0) - (t->energy_in - t->energy_lost)) <= 1e-11 * scale,
          "driven dense: dE %.17g, in - lost %.17g", e - e0, t->energy_in - t->energy_lost);
    CHECK(dm_overlaps(s) == 0, "driven dense: overlaps %ld", dm_overlaps(s));
  }
  CHECK(t->energy_in > 0 && t->energy_lost > 0, "driven: energy flows in and out");
  dm_free(s);
}

/* ** 5. Changes between runs ********************************************* */

typedef struct {
  double x, y, vx, vy;
  int sp;
} snap;

static int by_velocity(const void *a, const void *b) {
  const snap *p = a, *q = b;
  if (p->vx != q->vx) return p->vx < q->vx ? -1 : 1;
  if (p->vy != q->vy) return p->vy < q->vy ? -1 : 1;
  return p->sp - q->sp;
}

static snap *take(const dm_sim *s, long *n) {
  *n = dm_count(s);
  snap *a = malloc((size_t)(*n > 0 ? *n : 1) * sizeof *a);
  for (long i = 0; a && i < *n; i++) dm_particle(s, i, &a[i].x, &a[i].y, &a[i].vx, &a[i].vy, &a[i].sp);
  if (a) qsort(a, (size_t)*n, sizeof *a, by_velocity);
  return a;
}

/* Is every particle of `small` in `big` with the same velocity (exactly)
   and the same place (to round-off)?  The ones of `big` left over are
   marked in `extra` (1). */
static int subset(const snap *small, long ns, const snap *big, long nb, char *extra) {
  for (long k = 0; k < nb; k++) extra[k] = 1;
  long j = 0;
  for (long i = 0; i < ns; i++) {
    while (j < nb && by_velocity(&big[j], &small[i]) < 0) j++;
    if (j == nb || by_velocity(&big[j], &small[i]) != 0) return 0;
    if (fabs(big[j].x - small[i].x) > 1e-11 || fabs(big[j].y - small[i].y) > 1e-11) return 0;
    extra[j++] = 0;
  }
  return 1;
}

static double ke_of(const dm_sim *s, const snap *a, long n, const char *mask) {
  double e = 0;
  for (long i = 0; i < n; i++)
    if (!mask || mask[i]) e += 0.5 * s->species[a[i].sp].mass * (a[i].vx * a[i].vx + a[i].vy * a[i].vy);
  return e;
}

static dm_sim *mixture(unsigned long seed) {
  check_setup u;
  check_setup_gas(&u, 300, 0.05, 0);
  u.c.nspecies = 2;
  u.sp[0].mass = 2;
  u.sp[0].count = 150;
  snprintf(u.sp[1].name, DM_NAME_MAX, "small");
  u.sp[1].mass = 0.5;
  u.sp[1].diameter = 0.7;
  u.sp[1].count = 150;
  for (int k = 0; k < 4; k++) u.alpha[k] = 0.9;
  u.c.walls[DM_BOTTOM] = (dm_wall){.kind = DM_WALL_SAWTOOTH, .v0 = 1};
  u.c.walls[DM_TOP] = (dm_wall){.kind = DM_WALL_SAWTOOTH, .v0 = 1};
  u.sep[0] = (dm_separator){0.5 * u.c.width, 0.4 * u.c.height, u.c.height};
  u.c.nseparators = 1;
  u.c.seed = seed;
  return check_make(&u);
}

/* The energy balance of one run: E(end) - E(start) = in - lost over it. */
static void balanced_run(dm_sim *s, uint64_t collisions, const char *after) {
  const dm_totals *t = dm_totals_get(s);
  double e0 = dm_kinetic_energy(s), in0 = t->energy_in, lost0 = t->energy_lost;
  uint64_t c0 = t->collisions;
  dm_status st = check_run_collisions(s, collisions);
  CHECK(st == DM_OK, "run after %s: %s", after, dm_error(s));
  double e = dm_kinetic_energy(s), din = t->energy_in - in0, dlost = t->energy_lost - lost0;
  CHECK(fabs((e - e0) - (din - dlost)) <= 1e-11 * (e0 + t->energy_in + t->energy_lost),
        "after %s: dE %.17g, in - lost %.17g", after, e - e0, din - dlost);
  CHECK(t->collisions >= c0 + collisions, "after %s: the collision counter runs on", after);
  CHECK(dm_overlaps(s) == 0, "after %s: overlaps %ld", after, dm_overlaps(s));
}

/* Counts per compartment and species add up to the species counts and N. */
static void counts_consistent(const dm_sim *s, const char *what) {
  long counts[64] = {0};
  int nc = dm_ncompartments(s), ns = dm_nspecies(s);
  dm_counts(s, counts);
  long total = 0;
  for (int k = 0; k < ns; k++) {
    long sum = 0;
    for (int c = 0; c < nc; c++) sum += counts[c * ns + k];
    CHECK(sum == dm_species_get(s, k)->count, "%s: species %d counted %ld, says %ld", what, k,
          sum, dm_species_get(s, k)->count);
    total += sum;
  }
  CHECK(total == dm_count(s), "%s: %ld counted, %ld particles", what, total, dm_count(s));
}

static void changes(void) {
  dm_sim *s = mixture(5);
  CHECK(s != NULL, "make mixture");
  if (!s) return;
  const dm_totals *t = dm_totals_get(s);
  balanced_run(s, 5000, "the start");
  counts_consistent(s, "start");
  long counts0[4], counts1[4];

  /* dm_add: 25 small ones in compartment 0 at T = 2 */
  dm_counts(s, counts0);
  long n0, n1;
  snap *before = take(s, &n0);
  double e0 = dm_kinetic_energy(s);
  dm_totals tot0 = *t;
  CHECK(dm_add(s, 1, 25, 0, 2.0) == DM_OK, "add: %s", dm_error(s));
  snap *after = take(s, &n1);
  char *extra = malloc((size_t)n1 + 1);
  CHECK(n1 == n0 + 25 && dm_species_get(s, 1)->count == 150 + 25, "add: %ld particles", n1);
  dm_counts(s, counts1);
  CHECK(counts1[0 * 2 + 1] == counts0[0 * 2 + 1] + 25 && counts1[0] == counts0[0] &&
            counts1[2] == counts0[2] && counts1[3] == counts0[3],
        "add: 25 more of species 1 in compartment 0, nothing else");
  CHECK(subset(before, n0, after, n1, extra), "add: the old particles are untouched");
  long added_in_0 = 0;
  for (long i = 0; i < n1; i++)
    if (extra[i] && dm_compartment_of(s, after[i].x) == 0 && after[i].sp == 1) added_in_0++;
  CHECK(added_in_0 == 25, "add: the new ones are small and in compartment 0 (%ld)", added_in_0);
  double eadd = ke_of(s, after, n1, extra);
  /* init_velocities scales the new velocities so that their temperature
     is exactly T: kinetic energy N T (d = 2) */
  CHECK(fabs(eadd - 25 * 2.0) <= 64 * EPS * 50, "add: new kinetic energy %.17g, N T = 50", eadd);
  CHECK(fabs(dm_kinetic_energy(s) - (e0 + eadd)) <= 16 * EPS * (e0 + eadd),
        "add: the energy jumps by exactly what came in");
  CHECK(t->energy_in == tot0.energy_in && t->energy_lost == tot0.energy_lost &&
            t->collisions == tot0.collisions && t->events == tot0.events,
        "add: the running totals are not disturbed");
  CHECK(dm_overlaps(s) == 0, "add: no overlap");
  free(before);
  free(after);
  free(extra);
  counts_consistent(s, "after add");
  balanced_run(s, 5000, "dm_add");

  /* dm_add with T < 0: at the current temperature of the species */
  double T1, Tx, Ty;
  dm_temperature(s, 0, -1, &T1, &Tx, &Ty);
  e0 = dm_kinetic_energy(s);
  CHECK(dm_add(s, 0, 4, -1, -1) == DM_OK, "add at the current temperature: %s", dm_error(s));
  CHECK(fabs(dm_kinetic_energy(s) - e0 - 4 * T1) <= 1e-12 * (e0 + 4 * T1),
        "add at T = -1: 4 T_species = %.17g came in, saw %.17g", 4 * T1, dm_kinetic_energy(s) - e0);
  counts_consistent(s, "after add at T < 0");

  /* dm_remove: 15 of any species from compartment 1 */
  dm_counts(s, counts0);
  before = take(s, &n0);
  e0 = dm_kinetic_energy(s);
  long removed = -1;
  CHECK(dm_remove(s, -1, 1, 15, &removed) == DM_OK && removed == 15, "remove: %s (%ld)",
        dm_error(s), removed);
  after = take(s, &n1);
  extra = malloc((size_t)n0 + 1);
  CHECK(n1 == n0 - 15, "remove: %ld particles left of %ld", n1, n0);
  dm_counts(s, counts1);
  CHECK(counts1[2] + counts1[3] == counts0[2] + counts0[3] - 15 && counts1[0] == counts0[0] &&
            counts1[1] == counts0[1],
        "remove: 15 fewer in compartment 1, compartment 0 untouched");
  CHECK(subset(after, n1, before, n0, extra), "remove: those left are untouched");
  long gone_in_1 = 0;
  for (long i = 0; i < n0; i++)
    if (extra[i] && dm_compartment_of(s, before[i].x) == 1) gone_in_1++;
  CHECK(gone_in_1 == 15, "remove: the removed ones were in compartment 1 (%ld)", gone_in_1);
  double egone = ke_of(s, before, n0, extra);
  CHECK(fabs(dm_kinetic_energy(s) - (e0 - egone)) <= 16 * EPS * e0,
        "remove: the energy drops by exactly what left");
  free(before);
  free(after);
  free(extra);
  counts_consistent(s, "after remove");
  /* more than there are: all of them */
  long have = dm_species_get(s, 1)->count;
  CHECK(dm_remove(s, 1, -1, have + 1000, &removed) == DM_OK && removed == have &&
            dm_species_get(s, 1)->count == 0,
        "remove more than there are: all %ld (%ld)", have, removed);
  CHECK(dm_remove(s, 1, -1, 5, &removed) == DM_OK && removed == 0, "remove from none: 0");
  CHECK(dm_remove(s, 7, -1, 5, &removed) != DM_OK && removed == 0, "remove: bad species refused");
  counts_consistent(s, "after removing a species");
  CHECK(dm_add(s, 1, 40, -1, 1.0) == DM_OK, "add back: %s", dm_error(s));
  balanced_run(s, 5000, "dm_remove");

  /* dm_set_separators: lower the tip, if nothing is in the way */
  dm_separator sep = dm_separator_get(s, 0);
  e0 = dm_kinetic_energy(s);
  tot0 = *t;
  sep.y_from *= 0.9;
  dm_status st = dm_set_separators(s, 1, &sep);
  CHECK(st == DM_OK || st == DM_EBLOCKED, "set separators: %s", dm_error(s));
  CHECK(dm_kinetic_energy(s) == e0 && t->energy_in == tot0.energy_in &&
            t->collisions == tot0.collisions,
        "set separators: no energy and no totals change");
  counts_consistent(s, "after set separators");
  balanced_run(s, 5000, "dm_set_separators");

  /* dm_set_walls: faster saw-tooth, then elastic floor and ceiling */
  dm_wall w[4] = {dm_wall_get(s, 0), dm_wall_get(s, 1), {.kind = DM_WALL_SAWTOOTH, .v0 = 2}, {.kind = DM_WALL_SAWTOOTH, .v0 = 2}};
  e0 = dm_kinetic_energy(s);
  CHECK(dm_set_walls(s, w) == DM_OK && dm_wall_get(s, DM_BOTTOM).v0 == 2, "set walls: %s",
        dm_error(s));
  CHECK(dm_kinetic_energy(s) == e0, "set walls: no energy change");
  balanced_run(s, 5000, "dm_set_walls (v0 = 2)");
  w[2] = w[3] = (dm_wall){.kind = DM_WALL_ELASTIC};
  CHECK(dm_set_walls(s, w) == DM_OK, "set walls elastic: %s", dm_error(s));
  double in0 = t->energy_in;
  balanced_run(s, 3000, "dm_set_walls (elastic)");
  CHECK(t->energy_in == in0, "elastic walls inject nothing");
  dm_free(s);
}

/* A failing change changes nothing: compare with a twin that never saw
   it, right after the call (the same clock and totals exactly) and after
   running on (the same sequence of events, so the same counters exactly;
   the positions, clocks and sums to the ulp-level differences that
   bringing the particles to the current time leaves, amplified by the
   collisions since — a factor ~ mean free path / sigma each in a dilute
   gas — so 1e-6 after 200 collisions among 300 disks, where a corrupted
   plan, cell or calendar would put a disk O(sigma) off). */
static void same_state(dm_sim *a, dm_sim *b, const char *what, double tol) {
  double ta_ = dm_time(a), tb_ = dm_time(b);
  int same = dm_count(a) == dm_count(b) && fabs(ta_ - tb_) <= 1e-9 * fabs(tb_) &&
             dm_nseparators(a) == dm_nseparators(b);
  double worst = 0;
  for (long i = 0; same && i < dm_count(a); i++) {
    double xa, ya, vxa, vya, xb, yb, vxb, vyb;
    get(a, i, &xa, &ya, &vxa, &vya);
    get(b, i, &xb, &yb, &vxb, &vyb);
    worst = fmax(worst, fmax(fabs(xa - xb), fabs(ya - yb)));
    worst = fmax(worst, fmax(fabs(vxa - vxb), fabs(vya - vyb)));
  }
  for (int k = 0; same && k < dm_nseparators(a); k++) {
    dm_separator p = dm_separator_get(a, k), q = dm_separator_get(b, k);
    same = p.x == q.x && p.y_from == q.y_from && p.y_to == q.y_to;
  }
  for (int side = 0; same && side < 4; side++)
    same = dm_wall_get(a, side).kind == dm_wall_get(b, side).kind &&
           dm_wall_get(a, side).v0 == dm_wall_get(b, side).v0;
  const dm_totals *ta = dm_totals_get(a), *tb = dm_totals_get(b);
  same = same && ta->collisions == tb->collisions && ta->events == tb->events &&
         ta->stale == tb->stale && ta->cell_crossings == tb->cell_crossings &&
         fabs(ta->energy_in - tb->energy_in) <= 1e-9 * tb->energy_in &&
         fabs(ta->energy_lost - tb->energy_lost) <= 1e-9 * tb->energy_lost;
  CHECK(same && worst <= tol, "%s: the state differs from the twin's (worst %.3g)", what, worst);
}

static void failing_changes(void) {
  dm_sim *a = mixture(9), *b = mixture(9);
  CHECK(a && b, "make twins");
  if (!a || !b) return;
  CHECK(check_run_collisions(a, 3000) == DM_OK && check_run_collisions(b, 3000) == DM_OK, "run");
  /* a separator through a particle */
  double x, y, vx, vy;
  get(a, 7, &x, &y, &vx, &vy);
  dm_separator seps[2] = {dm_separator_get(a, 0), {x, fmax(0, y - 1), fmin(y + 1, 1e9)}};
  double W, H;
  dm_box(a, &W, &H);
  seps[1].y_to = fmin(seps[1].y_to, H);
  if (fabs(seps[1].x - seps[0].x) < 1e-9) seps[1].x += 1e-6;    /* not the same x as the first */
  dm_status st = dm_set_separators(a, 2, seps);
  CHECK(st == DM_EBLOCKED && strstr(dm_error(a), "cut"), "a separator through particle 7: "
        "DM_EBLOCKED (%d: %s)", st, dm_error(a));
  same_state(a, b, "after the refused separators", 1e-12);
  /* periodic floor with a separator: refused */
  dm_wall w[4] = {dm_wall_get(a, 0), dm_wall_get(a, 1), {.kind = DM_WALL_PERIODIC}, {.kind = DM_WALL_PERIODIC}};
  st = dm_set_walls(a, w);
  CHECK(st == DM_EINVAL, "periodic floor and ceiling with a separator: refused (%d: %s)", st,
        dm_error(a));
  same_state(a, b, "after the refused walls", 1e-12);
  /* restitution out of range: refused */
  double bad[4] = {0.9, 1.5, 1.5, 0.9};
  CHECK(dm_set_restitution(a, bad) == DM_EINVAL, "restitution 1.5 refused");
  double asym[4] = {0.9, 0.8, 0.7, 0.9};
  CHECK(dm_set_restitution(a, asym) == DM_EINVAL, "asymmetric restitution refused");
  CHECK(dm_restitution(a, 0, 1) == 0.9, "restitution unchanged");
  CHECK(dm_add(a, 5, 1, -1, 1) == DM_EINVAL && dm_add(a, 0, 1, 9, 1) == DM_EINVAL &&
            dm_add(a, 0, -3, -1, 1) == DM_EINVAL,
        "dm_add with a bad species, compartment or count: refused");
  same_state(a, b, "after the refused changes", 1e-12);
  CHECK(check_run_collisions(a, 200) == DM_OK && check_run_collisions(b, 200) == DM_OK, "run on");
  same_state(a, b, "200 collisions after the refused changes", 1e-6);
  dm_free(a);
  dm_free(b);
  /* a box periodic along x: making the sides elastic again is refused
     while a disk straddles the seam */
  check_setup u;
  check_setup_gas(&u, 200, 0.2, 0);
  u.c.walls[DM_LEFT].kind = u.c.walls[DM_RIGHT].kind = DM_WALL_PERIODIC;
  a = check_make(&u);
  b = check_make(&u);
  CHECK(a && b, "make periodic twins");
  if (!a || !b) return;
  int straddles = 0;
  dm_box(a, &W, &H);
  for (int k = 0; k < 2000 && !straddles; k++) {
    run_events(a, 1);
    run_events(b, 1);
    for (long i = 0; i < dm_count(a); i++) {
      get(a, i, &x, &y, &vx, &vy);
      if (x < 0.5 - 1e-9 || x > W - 0.5 + 1e-9) straddles = 1;
    }
  }
  CHECK(straddles, "some disk straddles the seam");
  dm_wall el[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}};
  st = dm_set_walls(a, el);
  CHECK(st == DM_EBLOCKED, "elastic sides through a straddling disk: DM_EBLOCKED (%d: %s)", st,
        dm_error(a));
  same_state(a, b, "after the refused elastic sides", 1e-12);
  CHECK(check_run_collisions(a, 200) == DM_OK && check_run_collisions(b, 200) == DM_OK, "run on");
  same_state(a, b, "200 collisions after the refused elastic sides", 1e-6);
  dm_free(a);
  dm_free(b);
}

/* ** 6. Edge cases ******************************************************** */

static void impossible(void) {
  for (int periodic = 0; periodic < 2; periodic++) {
    check_setup u;
    check_setup_gas(&u, 400, 0.95, periodic);         /* beyond close packing, 0.9069 */
    char err[DM_ERR_MAX] = "";
    dm_sim *s = dm_new(&u.c, err, sizeof err);
    CHECK(s == NULL && strstr(err, "place") != NULL, "packing 0.95 (periodic %d): NULL with a "
          "message about placing, got '%s'", periodic, err);
    dm_free(s);
    check_setup_gas(&u, 400, 0.85, periodic);
    err[0] = 0;
    s = dm_new(&u.c, err, sizeof err);
    CHECK(s ? dm_overlaps(s) == 0 : strstr(err, "place") != NULL,
          "packing 0.85 (periodic %d): made without overlap, or refused with a message ('%s')",
          periodic, err);
    dm_free(s);
    /* one disk bigger than the box */
    check_setup_gas(&u, 1, 0.01, periodic);
    u.c.width = u.c.height = periodic ? 5 : 0.9;
    u.sp[0].diameter = periodic ? 2 : 1;
    err[0] = 0;
    s = dm_new(&u.c, err, sizeof err);
    CHECK(s == NULL && err[0], "a disk that does not fit (periodic %d): refused ('%s')", periodic,
          err);
    dm_free(s);
  }
}

static void edge_runs(long n, double T, const char *what) {
  check_setup u;
  check_setup_gas(&u, n, 0.1, 0);
  if (n == 0) u.c.width = u.c.height = 10;
  u.c.temperature = T;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "%s: make", what);
  if (!s) return;
  CHECK(dm_count(s) == n && dm_overlaps(s) == 0, "%s: %ld particles", what, dm_count(s));
  dm_limits lim = {0};
  lim.time = 7.5;
  dm_status st = dm_run(s, &lim);
  CHECK(st == DM_OK && dm_time(s) == 7.5, "%s: a run to t = 7.5 returns OK at 7.5 (%d, %.17g)",
        what, st, dm_time(s));
  if (T == 0) CHECK(dm_totals_get(s)->events == 0, "%s: nothing happened", what);
  lim.time = 0;
  lim.collisions = dm_totals_get(s)->collisions + 10;
  st = dm_run(s, &lim);
  CHECK(st != DM_OK && dm_error(s)[0], "%s: a run for 10 collisions fails, not hangs (%d: %s)",
        what, st, dm_error(s));
  lim.collisions = 0;
  lim.events = dm_totals_get(s)->events + 10;
  st = dm_run(s, &lim);
  CHECK(n > 0 && T > 0 ? st == DM_OK : st != DM_OK, "%s: a run for 10 events (%d: %s)", what,
        st, dm_error(s));
  dm_limits none = {0};
  CHECK(dm_run(s, &none) == DM_EINVAL, "%s: a run without a limit is refused", what);
  double Tm, Tx, Ty;
  CHECK(dm_temperature(s, -1, -1, &Tm, &Tx, &Ty) == n && (n > 0 || Tm == 0),
        "%s: temperature over %ld", what, n);
  CHECK(dm_overlaps(s) == 0, "%s: no overlap", what);
  dm_free(s);
}

/* A time limit that is already past must not move the clock back: the
   particles would be carried backwards along their present velocities,
   through the collisions they had, into each other. */
static void past_time_limit(void) {
  check_setup u;
  check_setup_gas(&u, 300, 0.3, 0);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make");
  if (!s) return;
  dm_limits lim = {0};
  lim.time = 10;
  CHECK(dm_run(s, &lim) == DM_OK && dm_time(s) == 10, "run to t = 10");
  double K = dm_totals_get(s)->kinetic_integral[0][0];
  uint64_t ev = dm_totals_get(s)->events;
  lim.time = 5;
  dm_status st = dm_run(s, &lim);
  CHECK(st == DM_OK || st == DM_EINVAL, "a run to t = 5 at t = 10: OK (nothing to do) or refused, "
        "got %d", st);
  CHECK(dm_time(s) == 10 && dm_totals_get(s)->kinetic_integral[0][0] == K &&
            dm_totals_get(s)->events == ev,
        "a run to a time already past leaves the clock at %.17g (was 10) and the kinetic "
        "integral at %.17g (was %.17g)", dm_time(s), dm_totals_get(s)->kinetic_integral[0][0], K);
  CHECK(dm_overlaps(s) == 0, "a run to a time already past: overlaps %ld", dm_overlaps(s));
  lim.time = 15;
  CHECK(dm_run(s, &lim) == DM_OK && dm_time(s) == 15 && dm_overlaps(s) == 0,
        "and on to t = 15 without overlap (%ld)", dm_overlaps(s));
  dm_free(s);
}

/* In a box periodic along x, compartment 0 is the strip that wraps round
   the seam: [last separator, S) joined to [0, first separator).  dm_add
   into it must use all of it (here two strips of equal size). */
static void ring_add(void) {
  check_setup u;
  check_setup_gas(&u, 0, 0.1, 0);
  u.c.width = 40;
  u.c.height = 20;
  u.c.walls[DM_LEFT].kind = u.c.walls[DM_RIGHT].kind = DM_WALL_PERIODIC;
  u.sep[0] = (dm_separator){10, 0, 20};
  u.sep[1] = (dm_separator){30, 0, 20};
  u.c.nseparators = 2;
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make ring");
  if (!s) return;
  CHECK(dm_ncompartments(s) == 2 && dm_compartment_of(s, 35) == 0 && dm_compartment_of(s, 5) == 0,
        "the ring has two compartments, and 0 wraps round the seam");
  CHECK(dm_add(s, 0, 100, 0, 1) == DM_OK, "add: %s", dm_error(s));
  long left = 0, right = 0, other = 0;
  for (long i = 0; i < dm_count(s); i++) {
    double x, y, vx, vy;
    get(s, i, &x, &y, &vx, &vy);
    if (x < 10) left++;
    else if (x > 30) right++;
    else other++;
  }
  /* binomial(100, 1/2): 20 or fewer on one side has probability ~1e-9 */
  CHECK(other == 0 && left > 20 && right > 20, "dm_add into the wrapping compartment: %ld in "
        "[0, 10], %ld in [30, 40], %ld elsewhere", left, right, other);
  dm_free(s);
}

static void interrupt(void) {
  check_setup u;
  check_setup_gas(&u, 100, 0.1, 1);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "make");
  if (!s) return;
  volatile sig_atomic_t flag = 1;
  dm_limits lim = {0};
  lim.collisions = 1000000000;
  lim.interrupt = &flag;
  dm_status st = dm_run(s, &lim);
  CHECK(st == DM_EINTERRUPTED && dm_totals_get(s)->events <= 8192,
        "an interrupt stops the run within a few thousand events (%d, %llu events)", st,
        (unsigned long long)dm_totals_get(s)->events);
  flag = 0;
  lim.collisions = dm_totals_get(s)->collisions + 100;
  CHECK(dm_run(s, &lim) == DM_OK, "and the run goes on after it");
  dm_free(s);
}

/* Three disks on a line, the middle one at rest, the outer ones coming in
   symmetrically, alpha = 0.05 < 7 - 4 sqrt(3): in one dimension they
   collide infinitely often in a finite time (inelastic collapse).  The
   run must end with an error or with the disks at rest, never hang. */
static void collapse(void) {
  dm_sim *s = make_n(3, 0.05);
  CHECK(s != NULL, "make");
  if (!s) return;
  dm_set_collapse_guard(s, 20000, 1e-6);
  s->now = s->clock = 0;
  check_put(s, 0, 10, 20, 1, 0);
  check_put(s, 1, 12, 20, 0, 0);
  check_put(s, 2, 14, 20, -1, 0);
  check_restart(s);
  dm_limits lim = {0};
  lim.collisions = 100000000;
  dm_status st = dm_run(s, &lim);
  CHECK(st == DM_ECOLLAPSE || st == DM_EINVAL, "collapse: the run ends with an error (%d: %s)",
        st, dm_error(s));
  printf("collapse: %s after %llu collisions, %llu events, t = %.17g\n", dm_status_string(st),
         (unsigned long long)dm_totals_get(s)->collisions,
         (unsigned long long)dm_totals_get(s)->events, dm_time(s));
  CHECK(dm_overlaps(s) == 0, "collapse: no overlap");
  double e = dm_kinetic_energy(s);
  CHECK(fabs(1 - e - dm_totals_get(s)->energy_lost) <= 1e-12, "collapse: energy balance");
  dm_free(s);
}

int main(void) {
  at_contact(0, "exactly at contact");
  at_contact(-1e-15, "a hair inside");
  at_contact(-1e-3, "1e-3 inside");
  inside_at_angle();
  grazing(-1e-12, 1);
  grazing(-1e-12, 0.5);
  grazing(-1e-6, 1);
  grazing(1e-12, 1);
  wall_and_disk();
  cradle(3, 1);
  cradle(10, 1);
  cradle(3, 0.5);
  cradle(10, 0.8);
  elastic_dense();
  driven_dense();
  changes();
  failing_changes();
  impossible();
  edge_runs(0, 1, "no particles");
  edge_runs(1, 1, "one particle");
  edge_runs(50, 0, "all at rest");
  interrupt();
  collapse();
  past_time_limit();
  ring_add();
  return check_done();
}
