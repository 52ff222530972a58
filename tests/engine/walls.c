/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** walls.c — the sides of the box: the saw-tooth and elastic rules, wall
** times, a lone disk bouncing, and periodic wrapping.
**
** What.
**  1. geo_wall_hit on hand-made states: saw-tooth bottom v_y' = 2 v0 - v_y,
**     top v_y' = -2 v0 - v_y (and the same along x for saw-tooth sides);
**     each hit adds exactly v0 |dp| to energy_in and exactly -dp to
**     wall_impulse; v0 = 0 and elastic sides reflect exactly; the energy
**     given equals the kinetic energy gained; the hit counters.
**  2. geo_wall_time on random states against the analytic
**     (L - sigma/2 - y)/v_y and friends, including the wall it names.
**  3. A lone disk in a closed box, run one event at a time: every wall
**     hit at its analytic time, at the wall, with the right velocity
**     after; with saw-tooth floor and ceiling, the speed grows by 2 v0 per
**     hit and the energy balance closes.  Also a lone disk whose first
**     hit comes very soon after the start and the next one a bucket turn
**     later (the calendar once dropped that event in a time-limited run).
**  4. A lone disk in a periodic box comes back to its start after
**     S/v_x (and after whole periods in y) and crosses exactly the
**     expected number of cell boundaries.
**
** Tolerances.  eps = 2^-53.  The rules are single roundings, computed here
** by the same expression, so they are compared exactly; the accumulators
** are zeroed before a hit so that an increment is not a difference of
** running sums.  The kinetic-energy change is compared to 16 eps times
** the energies.  A wall time (edge - y)/v takes three roundings, each
** relative to L/|v|: compared to 8 eps (L + |y|)/|v|.  Along a run, each
** event adds at most a few roundings of the size of the box (positions)
** and of the clock (times), so after k events the clock is good to
** 8 k eps (t + L/|v|) and positions to 8 k eps L; a missed or misplaced
** hit is off by O(L/|v|).
*/
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include "check_sim.h"

#define EPS (DBL_EPSILON / 2)

static uint64_t rng_state = 777;
static double rnd(void) {
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

/* One disk of mass m and diameter d in a W x H box with the given walls. */
static dm_sim *lone(double m, double d, double W, double H, const dm_wall walls[4]) {
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  u.sp[0].mass = m;
  u.sp[0].diameter = d;
  u.c.width = W;
  u.c.height = H;
  for (int k = 0; k < 4; k++) u.c.walls[k] = walls[k];
  return check_make(&u);
}

/* ** 1. The rules ********************************************************* */

static void one_hit(dm_sim *s, int side, double v0, int sawtooth) {
  const double m = s->species[0].mass, r = s->half_diameter[0];
  const int axis = side == DM_LEFT || side == DM_RIGHT ? 0 : 1;
  const double inward = side == DM_LEFT || side == DM_BOTTOM ? 1 : -1;
  double vn = -inward * (0.01 + 3 * rnd());        /* moving into the wall */
  double vt = 4 * rnd() - 2;
  double x = axis == 0 ? (side == DM_LEFT ? r : s->width - r) : s->width * (0.1 + 0.8 * rnd());
  double y = axis == 1 ? (side == DM_BOTTOM ? r : s->height - r) : s->height * (0.1 + 0.8 * rnd());
  check_put(s, 0, x, y, axis == 0 ? vn : vt, axis == 0 ? vt : vn);
  s->tot.energy_in = 0;
  memset(s->tot.wall_impulse, 0, sizeof s->tot.wall_impulse);
  uint64_t hits = s->tot.hits[side];
  uint32_t nc = s->b[0].ncoll;
  double e0 = 0.5 * m * (vn * vn + vt * vt);
  geo_wall_hit(s, 0, side);
  const body *b = &s->b[0];
  double vn1 = axis == 0 ? b->vx : b->vy, vt1 = axis == 0 ? b->vy : b->vx;
  double want = !sawtooth ? -vn : inward > 0 ? 2 * v0 - vn : -2 * v0 - vn;
  CHECK(vn1 == want, "side %d (saw-tooth %d, v0 %g): v_n %.17g -> %.17g, rule %.17g", side,
        sawtooth, v0, vn, vn1, want);
  CHECK(vt1 == vt, "side %d: tangential velocity unchanged", side);
  double dp = m * (vn1 - vn);                      /* momentum the disk gained */
  double u = sawtooth ? v0 : 0;
  CHECK(s->tot.energy_in == u * fabs(dp), "side %d: energy in %.17g, v0 |dp| = %.17g", side,
        s->tot.energy_in, u * fabs(dp));
  if (!sawtooth || v0 == 0)
    CHECK(s->tot.energy_in == 0 && vn1 == -vn, "side %d: elastic, exactly nothing in", side);
  double e1 = 0.5 * m * (vn1 * vn1 + vt1 * vt1);
  CHECK(fabs((e1 - e0) - s->tot.energy_in) <= 16 * EPS * (e0 + e1),
        "side %d: kinetic energy gained %.17g, energy in %.17g", side, e1 - e0, s->tot.energy_in);
  /* the textbook form: dp = 2 m (u - v_n) along the inward normal */
  double dp_law = 2 * m * (inward * u - vn);
  CHECK(fabs(dp - dp_law) <= 8 * EPS * fabs(dp_law), "side %d: dp %.17g, 2 m (v0 - v_n) %.17g",
        side, dp, dp_law);
  CHECK(s->tot.wall_impulse[side][axis] == -dp && s->tot.wall_impulse[side][1 - axis] == 0,
        "side %d: wall impulse %.17g, expected -dp = %.17g", side,
        s->tot.wall_impulse[side][axis], -dp);
  for (int o = 0; o < 4; o++)
    if (o != side)
      CHECK(s->tot.wall_impulse[o][0] == 0 && s->tot.wall_impulse[o][1] == 0,
            "side %d: no impulse on side %d", side, o);
  CHECK(s->tot.hits[side] == hits + 1 && b->ncoll == nc + 1, "side %d: counters", side);
}

static void rules(void) {
  dm_wall w[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_SAWTOOTH, .v0 = 0.7},
                  {.kind = DM_WALL_SAWTOOTH, .v0 = 1.3}};
  dm_sim *s = lone(2.5, 1, 10, 12, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  for (int k = 0; k < 200; k++) {
    one_hit(s, DM_BOTTOM, 0.7, 1);
    one_hit(s, DM_TOP, 1.3, 1);
    one_hit(s, DM_LEFT, 0, 0);
    one_hit(s, DM_RIGHT, 0, 0);
  }
  dm_free(s);
  /* saw-tooth on the sides too, and a saw-tooth at rest (v0 = 0) */
  dm_wall w2[4] = {{.kind = DM_WALL_SAWTOOTH, .v0 = 0.25}, {.kind = DM_WALL_SAWTOOTH, .v0 = 2}, {.kind = DM_WALL_SAWTOOTH},
                   {.kind = DM_WALL_ELASTIC}};
  s = lone(0.3, 0.5, 7, 9, w2);
  CHECK(s != NULL, "make");
  if (!s) return;
  for (int k = 0; k < 200; k++) {
    one_hit(s, DM_LEFT, 0.25, 1);
    one_hit(s, DM_RIGHT, 2, 1);
    one_hit(s, DM_BOTTOM, 0, 1);
    one_hit(s, DM_TOP, 0, 0);
  }
  dm_free(s);
  /* bad walls are refused */
  dm_wall w3[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_SAWTOOTH, .v0 = -1},
                   {.kind = DM_WALL_ELASTIC}};
  char err[DM_ERR_MAX] = "";
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  memcpy(u.c.walls, w3, sizeof w3);
  CHECK(dm_new(&u.c, err, sizeof err) == NULL && strstr(err, "saw-tooth"),
        "a negative saw-tooth speed is refused: '%s'", err);
  u.c.walls[DM_BOTTOM] = (dm_wall){.kind = DM_WALL_PERIODIC};
  err[0] = 0;
  CHECK(dm_new(&u.c, err, sizeof err) == NULL && strstr(err, "periodic"),
        "periodic bottom with an elastic top is refused: '%s'", err);
}

/* ** 2. Wall times ******************************************************** */

static void wall_times(void) {
  dm_wall w[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_SAWTOOTH, .v0 = 1},
                  {.kind = DM_WALL_SAWTOOTH, .v0 = 1}};
  const double W = 13, H = 17, d = 1.5, r = d / 2;
  dm_sim *s = lone(1, d, W, H, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  long bad = 0;
  for (int k = 0; k < 20000; k++) {
    double x = r + (W - d) * rnd(), y = r + (H - d) * rnd();
    double vx = 6 * rnd() - 3, vy = 6 * rnd() - 3;
    if (k % 7 == 0) vx = 0;                     /* along one axis only */
    if (k % 11 == 0) vy = 0;
    s->now = 5 * rnd();
    check_put(s, 0, x, y, vx, vy);
    int wall;
    double t = geo_wall_time(s, &s->b[0], &wall);
    long double tx = vx > 0 ? ((long double)W - r - x) / vx : vx < 0 ? ((long double)r - x) / vx : INFINITY;
    long double ty = vy > 0 ? ((long double)H - r - y) / vy : vy < 0 ? ((long double)r - y) / vy : INFINITY;
    int wx = vx > 0 ? DM_RIGHT : DM_LEFT, wy = vy > 0 ? DM_TOP : DM_BOTTOM;
    long double want = tx < ty ? tx : ty;
    int want_wall = vx == 0 && vy == 0 ? WALL_NONE : tx < ty ? wx : wy;
    /* the rounding of the time to the wall that wins (a tie: either) */
    double inv = 0;
    if (vx != 0 && tx <= ty) inv = fmax(inv, 1 / fabs(vx));
    if (vy != 0 && ty <= tx) inv = fmax(inv, 1 / fabs(vy));
    if (vx != 0 && vy != 0 && fabsl(tx - ty) <= 8 * EPS * (W + H) * (1 / fabs(vx) + 1 / fabs(vy)))
      inv = 1 / fabs(vx) + 1 / fabs(vy);
    double tol = 8 * EPS * (W + H) * inv + 4 * EPS * s->now;
    int ok = isinf(want) ? (isinf(t) && wall == WALL_NONE)
                         : fabsl(t - s->now - want) <= tol &&
                               (wall == want_wall || fabsl(tx - ty) <= tol);
    if (!ok && bad++ < 5)
      CHECK(ok, "wall time from (%.17g, %.17g) at (%.17g, %.17g): %.17g on wall %d, analytic "
            "%.17Lg on wall %d", x, y, vx, vy, t - s->now, wall, want, want_wall);
  }
  CHECK(bad == 0, "%ld of 20000 wall times off", bad);
  /* touching a wall and moving in: now; moving out: not that wall */
  s->now = 1;
  check_put(s, 0, r, 5, -1, 0);
  int wall;
  double t = geo_wall_time(s, &s->b[0], &wall);
  CHECK(t == 1 && wall == DM_LEFT, "touching the left side, moving in: hit now (%g, %d)", t, wall);
  check_put(s, 0, r - 1e-14, 5, -1, 0);                   /* a hair beyond by round-off */
  t = geo_wall_time(s, &s->b[0], &wall);
  CHECK(t == 1 && wall == DM_LEFT, "a hair beyond the left side, moving in: now (%g, %d)", t,
        wall);
  check_put(s, 0, r, 5, 1, 0);
  t = geo_wall_time(s, &s->b[0], &wall);
  CHECK(wall == DM_RIGHT && fabs(t - 1 - (W - d)) < 1e-13, "leaving the left side: the right "
        "one next (%g, %d)", t, wall);
  check_put(s, 0, 5, 5, 0, 0);
  t = geo_wall_time(s, &s->b[0], &wall);
  CHECK(isinf(t) && wall == WALL_NONE, "at rest: never");
  dm_free(s);
}

/* ** 3. A lone disk bouncing ********************************************** */

/* Run one event at a time until `nhits` wall hits, comparing each with
   the analytic sequence of an elastic box: x-hits at tx0 + k Tx, y-hits
   at ty0 + k Ty. */
static void bounce_elastic(double x0, double y0, double vx, double vy, int nhits) {
  dm_wall w[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC},
                  {.kind = DM_WALL_ELASTIC}};
  const double W = 9, H = 6, d = 1, r = 0.5;
  dm_sim *s = lone(1, d, W, H, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = 0;
  check_put(s, 0, x0, y0, vx, vy);
  check_restart(s);
  long double tx = vx > 0 ? (W - r - (long double)x0) / vx : vx < 0 ? (r - (long double)x0) / vx : INFINITY;
  long double ty = vy > 0 ? (H - r - (long double)y0) / vy : vy < 0 ? (r - (long double)y0) / vy : INFINITY;
  long double Tx = (W - d) / fabsl(vx), Ty = (H - d) / fabsl(vy);
  double svx = vx, svy = vy;                     /* the velocity expected after each hit */
  int bad = 0;
  const dm_totals *t = dm_totals_get(s);
  for (int k = 1; k <= nhits && !bad; k++) {
    uint64_t hits0 = t->hits[DM_HIT_LEFT] + t->hits[DM_HIT_RIGHT] + t->hits[DM_HIT_BOTTOM] +
                     t->hits[DM_HIT_TOP];
    dm_limits lim = {0};
    for (int guard = 0; guard < 100; guard++) {   /* skip cell crossings, if any */
      lim.events = t->events + 1;
      CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
      if (t->hits[DM_HIT_LEFT] + t->hits[DM_HIT_RIGHT] + t->hits[DM_HIT_BOTTOM] +
          t->hits[DM_HIT_TOP] > hits0) break;
    }
    int xhit = tx <= ty;
    long double want = xhit ? tx : ty;
    if (xhit) { tx += Tx; svx = -svx; } else { ty += Ty; svy = -svy; }
    double vmin = vx == 0 ? fabs(vy) : vy == 0 ? fabs(vx) : fmin(fabs(vx), fabs(vy));
    double tol = 8 * k * EPS * ((double)want + (W + H) / vmin);
    double x, y, ux, uy;
    int sp;
    dm_particle(s, 0, &x, &y, &ux, &uy, &sp);
    double wall_at = xhit ? (ux > 0 ? r : W - r) : (uy > 0 ? r : H - r);
    double along = xhit ? x : y;
    if (fabsl(dm_time(s) - want) > tol || fabs(along - wall_at) > 8 * k * EPS * (W + H) ||
        ux != svx || uy != svy) {
      bad = 1;
      CHECK(0, "hit %d from (%g, %g) v (%g, %g): at t = %.17g, analytic %.17Lg; at %.17g, wall "
            "at %.17g; v (%.17g, %.17g), expected (%.17g, %.17g)", k, x0, y0, vx, vy, dm_time(s),
            want, along, wall_at, ux, uy, svx, svy);
    }
  }
  CHECK(!bad && dm_overlaps(s) == 0, "bounce from (%g, %g) v (%g, %g): %d hits on time", x0, y0,
        vx, vy, nhits);
  dm_free(s);
}

/* Saw-tooth floor and ceiling, vertical motion: each hit adds 2 v0 to the
   speed, and 2 m v0 (v0 + |v|) to the energy. */
static void bounce_sawtooth(void) {
  const double v0 = 0.375, W = 5, H = 40, m = 2, d = 1, r = 0.5;
  dm_wall w[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_SAWTOOTH, .v0 = v0},
                  {.kind = DM_WALL_SAWTOOTH, .v0 = v0}};
  dm_sim *s = lone(m, d, W, H, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = 0;
  const double y0 = 10, speed0 = 0.5;
  check_put(s, 0, 2.5, y0, 0, -speed0);
  check_restart(s);
  long double when = (y0 - r) / speed0, speed = speed0, ein = 0;
  int bad = 0;
  const dm_totals *t = dm_totals_get(s);
  double e0 = dm_kinetic_energy(s);
  for (int k = 1; k <= 300 && !bad; k++) {
    uint64_t h0 = t->hits[DM_HIT_BOTTOM] + t->hits[DM_HIT_TOP];
    dm_limits lim = {0};
    for (int guard = 0; guard < 100 && t->hits[DM_HIT_BOTTOM] + t->hits[DM_HIT_TOP] == h0; guard++) {
      lim.events = t->events + 1;
      CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
    }
    int bottom = k % 2 == 1;
    ein += 2 * m * v0 * (v0 + speed);
    speed += 2 * v0;
    double x, y, ux, uy;
    int sp;
    dm_particle(s, 0, &x, &y, &ux, &uy, &sp);
    double tol = 8 * k * EPS * ((double)when + H / speed0);
    if (fabsl(dm_time(s) - when) > tol || fabsl(uy - (bottom ? speed : -speed)) > 8 * k * EPS * speed ||
        (t->hits[DM_HIT_BOTTOM] != (uint64_t)(k + 1) / 2) || ux != 0 ||
        fabs(y - (bottom ? r : H - r)) > 8 * k * EPS * H) {
      bad = 1;
      CHECK(0, "saw-tooth hit %d: t = %.17g (analytic %.17Lg), v_y %.17g (analytic %.17Lg), "
            "y %.17g", k, dm_time(s), when, uy, bottom ? speed : -speed, y);
    }
    when += (H - d) / speed;
  }
  double e = dm_kinetic_energy(s);
  CHECK(!bad, "saw-tooth bounce: 300 hits on time");
  CHECK(fabsl(t->energy_in - ein) <= 300 * 8 * EPS * ein, "energy in %.17g, analytic %.17Lg",
        t->energy_in, ein);
  CHECK(fabs((e - e0) - t->energy_in) <= 300 * 8 * EPS * e, "energy balance: dE %.17g, in %.17g",
        e - e0, t->energy_in);
  dm_free(s);
}

/* A lone disk 0.05 from the right side moving right at speed 1 in a box
   3 wide: hits at 0.05, 2.05, 4.05, ...  The calendar sized its buckets
   from the first, short, wait, and the second event then lay beyond a
   turn of the buckets; the calendar once lost it, and a time-limited run
   let the disk fly out of the box. */
static void soon_then_far(double W, double gap, double t_end) {
  dm_wall w[4] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC},
                  {.kind = DM_WALL_ELASTIC}};
  dm_sim *s = lone(1, 1, W, 3, w);
  CHECK(s != NULL, "make");
  if (!s) return;
  s->now = 0;
  check_put(s, 0, W - 0.5 - gap, 1.5, 1, 0);
  check_restart(s);
  dm_limits lim = {0};
  lim.time = t_end;
  CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
  const double T = W - 1;                        /* time between hits */
  long expect = t_end < gap ? 0 : 1 + (long)floor((t_end - gap) / T);
  const dm_totals *t = dm_totals_get(s);
  uint64_t hits = t->hits[DM_HIT_LEFT] + t->hits[DM_HIT_RIGHT];
  double x, y, vx, vy;
  int sp;
  dm_particle(s, 0, &x, &y, &vx, &vy, &sp);
  /* where it should be: the unfolded path W - 0.5 - gap + t folded into [0.5, W - 0.5] */
  double u = fmod(t_end - gap, 2 * T);
  double want = u < T ? W - 0.5 - u : 0.5 + (u - T);
  CHECK(hits == (uint64_t)expect && fabs(x - want) < 1e-12 && dm_overlaps(s) == 0,
        "lone disk %g from the side in a box %g wide, run to t = %g: %llu hits (expected %ld), "
        "x = %.17g (expected %.17g), overlaps %ld", gap, W, t_end, (unsigned long long)hits,
        expect, x, want, dm_overlaps(s));
  dm_free(s);
}

/* ** 4. Periodic wrapping ************************************************** */

static void periodic(double S, double L, double x0, double y0, double vx, double vy, int periods,
                     double ty_periods) {
  dm_wall w[4] = {{.kind = DM_WALL_PERIODIC}, {.kind = DM_WALL_PERIODIC}, {.kind = DM_WALL_PERIODIC},
                  {.kind = DM_WALL_PERIODIC}};
  dm_sim *s = lone(1, 1, S, L, w);
  CHECK(s != NULL, "make periodic");
  if (!s) return;
  s->now = 0;
  check_put(s, 0, x0, y0, vx, vy);
  check_restart(s);
  const double T = S / fabs(vx);                 /* one period along x */
  const dm_totals *t = dm_totals_get(s);
  int nx = s->cells.nx, ny = s->cells.ny;
  for (int p = 1; p <= periods; p++) {
    dm_limits lim = {0};
    lim.time = p * T;
    CHECK(dm_run(s, &lim) == DM_OK, "run: %s", dm_error(s));
    double x, y, ux, uy;
    int sp;
    dm_particle(s, 0, &x, &y, &ux, &uy, &sp);
    uint64_t ev = t->events;
    double tolx = 8 * (double)(ev + 1) * EPS * S, toly = 8 * (double)(ev + 1) * EPS * L;
    /* back at the start, modulo the box (either image of an edge) */
    double dx = fabs(x - x0), dy = fabs(y - y0);
    dx = fmin(dx, fabs(dx - S));
    dy = fmin(dy, fabs(dy - L));
    uint64_t want_cross = (uint64_t)p * (uint64_t)nx + (uint64_t)llround(p * ty_periods) * (uint64_t)ny;
    CHECK(dx <= tolx && dy <= toly && ux == vx && uy == vy,
          "periodic %gx%g, v (%g, %g), after %d periods: at (%.17g, %.17g), started at "
          "(%.17g, %.17g)", S, L, vx, vy, p, x, y, x0, y0);
    CHECK(t->cell_crossings == want_cross, "periodic %gx%g (%dx%d cells), v (%g, %g), %d periods:"
          " %llu crossings, expected %llu", S, L, nx, ny, vx, vy, p,
          (unsigned long long)t->cell_crossings, (unsigned long long)want_cross);
    CHECK(x >= -tolx && x <= S + tolx && y >= -toly && y <= L + toly,
          "the position is kept inside the box: (%.17g, %.17g)", x, y);
    CHECK(t->hits[0] + t->hits[1] + t->hits[2] + t->hits[3] == 0 && t->collisions == 0,
          "nothing to hit in an empty periodic box");
  }
  dm_free(s);
}

int main(void) {
  rules();
  wall_times();
  bounce_elastic(4.2, 3.1, 1.3, -0.7, 200);
  bounce_elastic(0.5, 0.5, -2, -2, 50);          /* starting in a corner, moving in */
  bounce_elastic(1.234, 5.5, 0.3, 0, 100);       /* along x only */
  bounce_elastic(8.4, 2.2, 1e-3, 1.7, 100);      /* nearly vertical */
  for (int k = 0; k < 20; k++)
    bounce_elastic(0.5 + 8 * rnd(), 0.5 + 5 * rnd(), 4 * rnd() - 2, 4 * rnd() - 2, 60);
  bounce_sawtooth();
  soon_then_far(3, 0.05, 10);
  soon_then_far(3, 0.05, 1.0);
  soon_then_far(2.2, 1e-3, 7);
  for (double g = 0.01; g < 0.2; g += 0.013) soon_then_far(3.7, g, 20);
  periodic(20, 20, 3.3, 7.7, 1, 0, 5, 0);
  periodic(20, 20, 3.3, 7.7, -0.75, 0, 3, 0);
  periodic(20, 20, 3.3, 7.7, 1, 2, 4, 2);        /* y goes round twice per x period */
  periodic(31, 13, 30.9, 0.1, 1.5, -1.5 * 13 / 31.0 * 3, 3, 3);
  periodic(3.5, 3.5, 1.75, 1.75, 2.5, 0, 50, 0); /* the narrowest periodic box: 3 cells */
  return check_done();
}
