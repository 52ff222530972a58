/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** gravity_tip.c — a separator's tip under gravity, at every speed.
**
**  1. The reproducer (issue 11, point 2): a disk of |v| = 10^4 under g = 1,
**     just off a tip and moving away from it.  The old prediction took the
**     root of the contact quartic at which the disk had *entered* the tip's
**     circle a moment before (t ~ -2 r cos/|v|, inside a tolerance of
**     1e-12 times the quartic's coefficients, which grows as v^2) and
**     clamped it to "now": the same tip event again and again, the clock
**     frozen.  Now: the time advances and the disk never comes nearer the
**     tip than r.
**  2. A sweep: speeds 10^-3 .. 10^5, disks started beside the top tip of a
**     lower separator and the bottom tip of an upper one (a wall with a
**     window), from above and below, approaching (aimed within r),
**     grazing (aimed at r (1 +- 1e-9)), tangent at contact, and moving
**     away from contact at several angles; with walls at the sides and,
**     for some, periodic sides with the tip beside the seam.  Each run of
**     a few hundred events: never two tip hits at the same time, never
**     nearer a tip than r along the exact flights between events, never
**     inside the separators, and kinetic + potential energy kept.
**  3. A disk pressed on a tip with no normal speed (tangent, slow, on its
**     upper half): it hops on the tip at round-off height, the clock moving
**     on at every hop, sinking at most 16 eps r a hop.
**
** Tolerances.  eps = 2^-53.  The engine's positions are good to a few eps
** times the box size X, plus what the clock's rounding does: an event at
** local time T is reached by a flight of (T - t_last) rounded to eps T, so
** |v| eps T in position, and the flight itself adds eps |v| dt.  The
** contact is found by evaluating |r(t) - tip|^2 - r^2 in the form of the
** positions (no expanded quartic), so its error is that of the positions
** times 2r.  Hence the no-touch margin per flight
**     delta = 64 eps (X + |v| (T + dt) + g dt^2),
** a factor ~10 above the sum of those roundings; a real miss (a tip
** crossed, a root skipped) costs O(r).  Energy: each event changes v^2 by
** a few eps v^2 and m g y by eps m g X, so after n events
**     |dE| <= 16 eps n (KE_max + m g X).
** The flights between events are checked exactly: the distance to a tip
** along a parabola is extreme where a cubic vanishes; its roots (GSL's
** companion-matrix solver, another method than the engine's) are polished
** by Newton in long double and the distance taken there and at the ends.
** TIP_DEBUG=1 in the environment prints each offending flight.
*/
#include <float.h>
#include <gsl/gsl_poly.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include "check_sim.h"

#define EPS (DBL_EPSILON / 2)

static const double W = 50, H = 60, XS = 25, R = 0.5, G = 1;
static const double LOW_TOP = 20, HIGH_BOTTOM = 24;   /* the window's edges: two tips */

/* A lone disk of diameter 1 in a W x H box under gravity, a wall at XS
   with a window [LOW_TOP, HIGH_BOTTOM] (or only the upper separator), and
   elastic walls (periodic sides if asked). */
static dm_sim *make(int window, int periodic, double xs) {
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  u.c.width = W;
  u.c.height = H;
  u.c.gravity = G;
  u.c.temperature = 1;
  if (periodic) u.c.walls[DM_LEFT].kind = u.c.walls[DM_RIGHT].kind = DM_WALL_PERIODIC;
  int n = 0;
  if (window) u.sep[n++] = (dm_separator){xs, 0, LOW_TOP};
  u.sep[n++] = (dm_separator){xs, HIGH_BOTTOM, H};
  u.c.nseparators = n;
  return check_make(&u);
}

/* The lone disk, by hand, taken by the engine. */
static void put(dm_sim *s, double x, double y, double vx, double vy) {
  check_put(s, 0, x, y, vx, vy);
  s->b[0].ncoll++;
  check_restart(s);
}

/* ** The exact flight between events ************************************* */

static long double fl_f(long double rx, long double ry, long double vx, long double vy,
                        long double t) {
  long double X = rx + vx * t, Y = ry + (vy - 0.5L * G * t) * t;
  return sqrtl(X * X + Y * Y);
}

/* Least distance from (px, py) of the flight from (x, y) at (vx, vy) over
   [0, dt]. */
static double flight_min(double x, double y, double vx, double vy, double dt, double px,
                         double py) {
  long double rx = (long double)x - px, ry = (long double)y - py;
  long double best = fminl(fl_f(rx, ry, vx, vy, 0), fl_f(rx, ry, vx, vy, dt));
  /* d/dt |r|^2 / 2 = a0 + a1 t + a2 t^2 + a3 t^3 */
  long double a[4] = {rx * vx + ry * vy, (long double)vx * vx + (long double)vy * vy - G * ry,
                      -1.5L * G * vy, 0.5L * G * G};
  double ad[4] = {(double)a[0], (double)a[1], (double)a[2], (double)a[3]}, z[6];
  gsl_poly_complex_workspace *w = gsl_poly_complex_workspace_alloc(4);
  int ok = gsl_poly_complex_solve(ad, 4, w, z) == 0;
  gsl_poly_complex_workspace_free(w);
  for (int k = 0; ok && k < 3; k++) {
    long double t = z[2 * k];
    for (int it = 0; it < 8; it++) {
      long double p = ((a[3] * t + a[2]) * t + a[1]) * t + a[0];
      long double dp = (3 * a[3] * t + 2 * a[2]) * t + a[1];
      if (dp == 0) break;
      long double nt = t - p / dp;
      if (!isfinite((double)nt)) break;
      t = nt;
    }
    /* the real part, polished or not, and its neighbourhood */
    long double cand[3] = {t, z[2 * k], t * (1 + 1e-9L)};
    for (int c = 0; c < 3; c++)
      if (cand[c] > 0 && cand[c] < dt) best = fminl(best, fl_f(rx, ry, vx, vy, cand[c]));
  }
  return (double)best;
}

/* ** A run, checked ******************************************************* */

typedef struct {
  long tip_hits, same_time, events, crossed;
  double worst_gap;   /* max over flights of (r - least distance) / delta: must stay < 1 */
  double worst_e;     /* max |dE| / tolerance: must stay < 1 */
  double closest;     /* least distance to a tip seen, over r */
} tally;

static void run_checked(dm_sim *s, int nevents, tally *t) {
  double tips[2][2] = {{XS, LOW_TOP}, {XS, HIGH_BOTTOM}};
  int ntips = s->nsep == 2 ? 2 : 1, first = 2 - ntips;
  double xs = s->sep[0].x;
  tips[0][0] = tips[1][0] = xs;
  double X = W + H, m = 1;
  double e0 = dm_kinetic_energy(s) + dm_potential_energy(s), kmax = dm_kinetic_energy(s);
  double last_tip_time = -1, tmax = fabs(s->now);
  for (int e = 0; e < nevents; e++) {
    double x, y, vx, vy;
    int sp;
    dm_particle(s, 0, &x, &y, &vx, &vy, &sp);
    double now0 = s->now, base0 = s->base;
    uint64_t tips0 = s->tot.hits[DM_HIT_TIP];
    dm_limits one = {0};
    one.events = s->tot.events + 1;
    dm_status st = dm_run(s, &one);
    CHECK(st == DM_OK, "run: %s", dm_error(s));
    if (st != DM_OK) return;
    t->events++;
    /* the flight time from the local clock (dm_time adds a base that
       grows over the sweep and would cost its rounding here) */
    double dt = (s->base - base0) + (s->now - now0), v = hypot(vx, vy) + G * dt;
    /* an event predicted on a clock at T and reached after a rebase is
       off by eps T in time: the largest local clock so far bounds it */
    tmax = fmax(tmax, fabs(s->now));
    double delta = 64 * EPS * (X + v * (tmax + dt) + G * dt * dt);
    for (int k = first; k < 2; k++)
      for (int img = -1; img <= 1; img++) {
        if (img && !s->cells.periodic_x) continue;
        double d = flight_min(x, y, vx, vy, dt, tips[k][0] + img * W, tips[k][1]);
        t->closest = fmin(t->closest, d / R);
        t->worst_gap = fmax(t->worst_gap, (R - d) / delta);
        if (getenv("TIP_DEBUG") && (R - d) / delta > 1)
          fprintf(stderr, "event %d tip %d img %d: from (%.17g, %.17g) v (%.17g, %.17g) dt %.17g "
                  "d/r %.17g now %g base %g; hits tip %llu face %llu\n", e, k, img, x, y, vx, vy, dt, d / R, now0, s->base,
                  (unsigned long long)s->tot.hits[DM_HIT_TIP], (unsigned long long)s->tot.hits[DM_HIT_FACE]);
      }
    if (s->tot.hits[DM_HIT_TIP] > tips0) {
      t->tip_hits++;
      if (dm_time(s) == last_tip_time) t->same_time++;
      last_tip_time = dm_time(s);
    } else if (dm_time(s) != last_tip_time) {
      last_tip_time = -1;                       /* another event came between */
    }
    dm_particle(s, 0, &x, &y, &vx, &vy, &sp);
    /* inside a separator: within r of its line, level with it */
    double dx = x - xs;
    geo_min_image(s, &dx, &(double){0});
    int level = (y >= HIGH_BOTTOM) || (ntips == 2 && y <= LOW_TOP);
    if (level && fabs(dx) < R - 64 * EPS * (X + hypot(vx, vy) * tmax)) {
      t->crossed++;
      if (getenv("TIP_DEBUG"))
        fprintf(stderr, "event %d: inside at (%.17g, %.17g) v (%.17g, %.17g) now %.17g\n", e, x, y,
                vx, vy, s->now);
    }
    kmax = fmax(kmax, dm_kinetic_energy(s));
    double e1 = dm_kinetic_energy(s) + dm_potential_energy(s);
    double re = fabs(e1 - e0) / (32 * EPS * (e + 1) * (kmax + m * G * X));
    if (getenv("TIP_DEBUG") && re > t->worst_e && re > 0.5)
      fprintf(stderr, "event %d: dE %.3g of %.3g (%.3g of the tolerance) tips %llu\n", e, e1 - e0, e0, re,
              (unsigned long long)s->tot.hits[DM_HIT_TIP]);
    t->worst_e = fmax(t->worst_e, re);
  }
}

static void report(const char *what, const tally *t) {
  CHECK(t->same_time == 0, "%s: no two tip hits at one time (%ld of %ld tip hits)", what,
        t->same_time, t->tip_hits);
  CHECK(t->worst_gap < 1, "%s: never nearer a tip than r - delta (worst (r - d)/delta %.3g, "
        "closest d/r = %.17g)", what, t->worst_gap, t->closest);
  CHECK(t->crossed == 0, "%s: never inside a separator (%ld)", what, t->crossed);
  CHECK(t->worst_e < 1, "%s: KE + PE kept (worst |dE| / tolerance %.3g; %ld tip hits in %ld events)", what, t->worst_e, t->tip_hits, t->events);
}

/* ** 1. The reproducer **************************************************** */

static void reproducer(void) {
  dm_sim *s = make(0, 0, XS);
  CHECK(s != NULL, "make");
  if (!s) return;
  /* touching the bottom tip (XS, 24) from below-left, leaving it at
     |v| = 1e4 at 0.5 rad off the outward normal */
  double phi = 0.3, theta = 0.5, speed = 1e4;
  double nx = -sin(phi), ny = -cos(phi);                       /* tip -> centre */
  double ux = nx * cos(theta) - ny * sin(theta), uy = nx * sin(theta) + ny * cos(theta);
  put(s, XS + R * nx, HIGH_BOTTOM + R * ny, speed * ux, speed * uy);
  tally t = {0};
  t.closest = INFINITY;
  double t0 = dm_time(s);
  run_checked(s, 2000, &t);
  CHECK(dm_time(s) > t0 + 1e-3, "the clock advances: %.17g -> %.17g over %ld events", t0,
        dm_time(s), t.events);
  report("reproducer (|v| = 1e4, leaving the tip)", &t);
  dm_free(s);
}

/* ** 2. The sweep *********************************************************
** kind: 0 approaching (aimed at impact parameter 0.6 r), 1 grazing inside
** (aimed at r (1 - 1e-9)), 2 grazing outside (r (1 + 1e-9)), 3 tangent at
** contact, 4..6 leaving contact at 0, 0.8 and 1.45 rad off the normal. */

enum { KINDS = 7 };

static void start(dm_sim *s, int which_tip, double phi, int kind, double speed, double xs) {
  double px = xs, py = which_tip ? HIGH_BOTTOM : LOW_TOP;
  double nx = sin(phi), ny = cos(phi);                         /* tip -> centre */
  if (kind >= 3) {
    /* at contact (a hair outside: 4 eps of the position), tangent or leaving */
    double a = kind == 3 ? 0.5 * DM_PI : kind == 4 ? 0 : kind == 5 ? 0.8 : 1.45;
    double d = R * (1 + 4 * EPS * (W + H));
    double ux = nx * cos(a) - ny * sin(a), uy = nx * sin(a) + ny * cos(a);
    put(s, px + d * nx, py + d * ny, speed * ux, speed * uy);
    return;
  }
  /* approaching from a distance: start at D along the normal, aim at
     impact parameter b; slow disks start close, so that gravity bends the
     path little before it gets there (or they would miss by design) */
  double b = kind == 0 ? 0.6 * R : kind == 1 ? R * (1 - 1e-9) : R * (1 + 1e-9);
  double D = fmin(3 * R, R + 0.01 * speed * speed / G);
  double cx = px + D * nx, cy = py + D * ny;
  /* aimed at the point b beside the tip, across the line to it: the
     straight path then passes the tip at b D / sqrt(D^2 + b^2), so b is
     scaled up to give that impact parameter */
  double bb = b * D / sqrt(D * D - b * b);
  double tx = (px - bb * ny) - cx, ty = (py + bb * nx) - cy, l = hypot(tx, ty);
  put(s, cx, cy, speed * tx / l, speed * ty / l);
}

static void sweep(void) {
  static const double speeds[] = {1e-3, 1e-2, 1e-1, 1, 10, 100, 1e3, 1e4, 3e4, 1e5};
  /* polar angles around the tip, 0 = straight above: above, beside (the
     side away from the wall's line is where a tip is free), below */
  static const double phis[] = {0.05, 0.7, 1.3, 1.9, 2.5, 3.1, -0.7, -1.9, -2.9};
  long runs = 0;
  tally all = {0};
  all.closest = INFINITY;
  for (int periodic = 0; periodic < 2; periodic++) {
    double xs = periodic ? 0.3 : XS;            /* beside the seam: its images matter */
    for (int which = 0; which < 2; which++)
      for (size_t p = 0; p < sizeof phis / sizeof *phis; p++) {
        /* the lower separator's top tip is free above it; the upper one's
           bottom tip below it: start on the free side of the wall's line
           within the window, or beside it */
        double phi = phis[p];
        double up = cos(phi);
        if (which == 0 && up < -0.2) continue;    /* inside the lower separator's line */
        if (which == 1 && up > 0.2) continue;
        for (int kind = 0; kind < KINDS; kind++)
          for (size_t v = 0; v < sizeof speeds / sizeof *speeds; v++) {
            if (periodic && (v % 3 || kind % 2)) continue;   /* a sample is enough */
            dm_sim *s = make(1, periodic, xs);  /* fresh: its clock starts at 0 */
            CHECK(s != NULL, "make");
            if (!s) return;
            start(s, which, phi, kind, speeds[v], xs);
            tally t = {0};
            t.closest = INFINITY;
            run_checked(s, 300, &t);
            dm_free(s);
            char what[160];
            snprintf(what, sizeof what, "%s tip, phi %.2f, kind %d, |v| %g%s",
                     which ? "bottom" : "top", phi, kind, speeds[v], periodic ? ", periodic" : "");
            if (t.same_time || t.worst_gap >= 1 || t.crossed || t.worst_e >= 1) report(what, &t);
            all.same_time += t.same_time;
            all.crossed += t.crossed;
            all.tip_hits += t.tip_hits;
            all.worst_gap = fmax(all.worst_gap, t.worst_gap);
            all.worst_e = fmax(all.worst_e, t.worst_e);
            all.closest = fmin(all.closest, t.closest);
            runs++;
          }
      }
  }
  report("sweep, all runs", &all);
  printf("sweep: %ld runs, %ld tip hits, closest d/r %.17g, worst (r - d)/delta %.3g, "
         "worst |dE|/tol %.3g\n", runs, all.tip_hits, all.closest, all.worst_gap, all.worst_e);
  CHECK(all.tip_hits > runs, "the tips are hit (%ld in %ld runs)", all.tip_hits, runs);
}

/* ** 3. Pressed on a tip ***************************************************
** A disk set on a tip's upper half, tangent and slow (v^2 < g r cos phi),
** is pressed on it with no normal speed: the hard-disk limit is sliding on
** the circle of radius r about the tip, which the engine follows as hops
** of round-off height (geometry.c).  Over 20 000 events: every hop moves
** the clock on (no two tip hits at one time) and the energy stays.  Each
** hop is taken at most tolf = 16 eps (|R|^2 + r^2) below the height of the
** last one (~16 eps r in distance), and the hops' rounding can add up, so
** the depth is bounded by 16 eps r per hop, not per flight (seen: ~1e-16 r
** a hop; 2e-12 r after 20 000 hops on top of the tip). */
static void pressed(void) {
  static const double phis[] = {0, 0.3, 0.6, 1.0};
  for (size_t k = 0; k < sizeof phis / sizeof *phis; k++) {
    dm_sim *s = make(1, 0, XS);
    CHECK(s != NULL, "make");
    if (!s) return;
    double phi = phis[k], v0 = 0.01, nx = sin(phi), ny = cos(phi);
    double d = R * (1 + 4 * EPS * (W + H));
    put(s, XS + d * nx, LOW_TOP + d * ny, v0 * ny, -v0 * nx);
    tally t = {0};
    t.closest = INFINITY;
    double t0 = dm_time(s);
    run_checked(s, 20000, &t);
    char what[80];
    snprintf(what, sizeof what, "pressed on the tip at phi %.1f", phi);
    CHECK(t.same_time == 0, "%s: no two tip hits at one time (%ld)", what, t.same_time);
    CHECK(t.crossed == 0, "%s: never inside the separator (%ld)", what, t.crossed);
    CHECK(t.worst_e < 1, "%s: KE + PE kept (worst |dE| / tolerance %.3g)", what, t.worst_e);
    CHECK(t.closest > 1 - 16 * EPS * (double)t.events, "%s: sinks at most 16 eps r a hop: "
          "closest d/r %.17g after %ld events", what, t.closest, t.events);
    CHECK(t.tip_hits > 1000 && dm_time(s) > t0, "%s: it hops (%ld tip hits, time %.3g)", what,
          t.tip_hits, dm_time(s) - t0);
    dm_free(s);
  }
}

int main(void) {
  reproducer();
  sweep();
  pressed();
  return check_done();
}
