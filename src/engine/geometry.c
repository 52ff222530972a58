/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** geometry.c — the box, its walls and the separators.
**
** A disk of radius r touches a side when its centre is r from it, a face
** of a separator when its centre is r from the separator's line while
** level with the separator, and a free end ("tip") of a separator when its
** centre comes within r of that point.  These are the single-particle
** events: they depend on one trajectory only, so they never go stale
** until that particle's own velocity changes.
**
** The rules on impact:
**   elastic side        v_n' = -v_n
**   saw-tooth side      v_n' = 2 u - v_n, u = v0 along the inward normal;
**                       the energy given is u . dp exactly (paper, sec. II)
**   thermal side        a new velocity from the flux-weighted Maxwellian
**                       at the wall's T; the energy given is the kinetic
**                       energy gained
**   separator face      v_x' = -v_x
**   tip                 specular reflection about the line from the tip to
**                       the centre
*/
#include <float.h>
#include <gsl/gsl_randist.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/budget.h"

int geo_nwalls(const dm_sim *s) { return DM_NSIDES + 4 * s->nsep; }

static inline int face_id(int k, int right) { return DM_NSIDES + 2 * k + right; }
static inline int tip_id(const dm_sim *s, int k, int top) {
  return DM_NSIDES + 2 * s->nsep + 2 * k + top;
}

/* Time to travel from q to the plane q = edge at speed v, never negative
   (a disk found a hair beyond its wall by round-off hits it at once). */
static inline double to_plane(double q, double edge, double v) {
  double dt = (edge - q) / v;
  return dt > 0 ? dt : 0;
}

/* The body's centre relative to a tip, and how fast it closes on it.
   hit_tip computes both the same way, so that the prediction and the
   event agree on the sign: a contact predicted as "going in now" is
   reflected, never left as it is to be predicted again. */
static inline double tip_dot(double rx, double ry, double vx, double vy) {
  return rx * vx + ry * vy;
}

/* When does the body first touch a fixed point at distance r, its centre
   being at (rx, ry) from it?  Same algebra as two disks (consider() in
   events.c), with a partner at rest. */
DM_INLINE double point_time(const body *b, double rx, double ry, double r) {
  double bb = tip_dot(rx, ry, b->vx, b->vy);
  if (bb >= 0) return NEVER;                 /* moving away */
  double c = rx * rx + ry * ry - r * r;
  if (c <= 0) return 0;                      /* touching: now */
  double v2 = b->vx * b->vx + b->vy * b->vy;
  double disc = bb * bb - v2 * c;
  if (disc < 0) return NEVER;                /* passes by */
  return c / (-bb + sqrt(disc));
}

DM_INLINE void keep_sooner(double dt, int id, double *best, int *wall) {
  if (dt < *best) {
    *best = dt;
    *wall = id;
  }
}

DM_INLINE void sides_time(const dm_sim *s, const body *b, double r, double *best, int *wall) {
  if (s->walls[DM_LEFT].kind != DM_WALL_PERIODIC) {
    if (b->vx < 0) keep_sooner(to_plane(b->x, r, b->vx), DM_LEFT, best, wall);
    else if (b->vx > 0) keep_sooner(to_plane(b->x, s->width - r, b->vx), DM_RIGHT, best, wall);
  }
  if (s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC) return;
  int low = s->walls[DM_BOTTOM].kind != DM_WALL_VIBRATING;   /* a plane floor, a plane ceiling */
  int high = s->walls[DM_TOP].kind != DM_WALL_VIBRATING;     /* (plates: plate_time) */
  if (s->gravity == 0) {
    if (b->vy < 0 && low) keep_sooner(to_plane(b->y, r, b->vy), DM_BOTTOM, best, wall);
    else if (b->vy > 0 && high) keep_sooner(to_plane(b->y, s->height - r, b->vy), DM_TOP, best, wall);
  } else {                                   /* the ceiling if it gets there, else the floor */
    double up = high ? flight_up_to(b->y, b->vy, s->gravity, s->height - r) : NEVER;
    if (isfinite(up)) keep_sooner(up, DM_TOP, best, wall);
    else if (low) keep_sooner(flight_down_to(b->y, b->vy, s->gravity, r), DM_BOTTOM, best, wall);
  }
}

/* A face is reached when the centre meets the plane x = xs -+ r while
   level with the separator.  A centre already between that plane and the
   line, level with it, has been pushed there by round-off: it hits at
   once.  With periodic sides a disk beyond the separator meets it again
   after going round, one box width further. */
DM_INLINE void face_time(const dm_sim *s, const separator *sp, int k, const body *b, double r,
                         double *best, int *wall) {
  if (b->vx == 0) return;
  int right = b->vx > 0, periodic = s->cells.periodic_x;
  double d = right ? (sp->x - r) - b->x : b->x - (sp->x + r);   /* to the plane ahead */
  int beyond = right ? b->x > sp->x : b->x < sp->x;
  if (beyond) {
    if (!periodic) return;                   /* moving away */
    d += s->width;
  }
  if (d < 0) {                               /* between the plane and the line */
    if (b->y >= sp->y_from && b->y <= sp->y_to) d = 0;
    else if (periodic) d += s->width;
    else return;
  }
  double dt = d / fabs(b->vx);
  double y = fly_y(b, dt, s->gravity);
  if (y >= sp->y_from && y <= sp->y_to) keep_sooner(dt, face_id(k, !right), best, wall);
}

/* ** A tip under gravity *************************************************
** The centre flies along R(t) = (rx + vx t, ry + vy t - g t^2/2) relative
** to the tip, and touches it where f(t) = |R(t)|^2 - r^2 falls to zero.
** f is a quartic, but its expanded coefficients are no way to find the
** contact: they are of size v^2, v^3/g, ..., and at the contact they
** cancel down to r^2, so that round-off of the coefficients alone looks
** like a contact to a fast disk (a disk leaving a tip at |v| = 10^4 was
** seen to hit it again "now", for ever).  Instead:
**   - f is only ever evaluated in the form of the positions, X^2 + Y^2 - r^2
**     with X, Y as body_move_to would place the centre, so its error is that
**     of the positions (times 2r), whatever the speed;
**   - the times where f' = 0 (a cubic, in a time scaled by g so that its
**     coefficients are speeds: no overflow for small g, no loss for large
**     v) cut [0, bound] into pieces on which f is monotone; each root of
**     the cubic is polished by Newton's method on f' in the same form;
**   - the contact is the first piece on which f goes from > 0 to <= 0, and
**     the time returned is the last one found with f > 0: the disk is
**     reflected a hair outside, never inside.
** What happens at t = 0 is decided by the sign of R.v (tip_dot), with a
** tolerance for its round-off, tol = 8 eps (|rx| + |ry|)(|vx| + |vy|)
** (at least 8 eps |R||v|, without a square root):
**   - touching (f(0) <= 0) and going in by more than tol: now;
**   - touching to round-off (f(0) <= tolf, tolf = 16 eps (|R|^2 + r^2)) and
**     not going in: the contact is one just processed (or a tangent one);
**     it is skipped until f has become positive, so a disk leaving a tip
**     never meets it again at once.  Skipping loses at most a dip of f of
**     tolf below the highest f seen since (a graze at |R.v| <= tol sinks by
**     ~ r (tol / |R||v|)^2 only); a deeper dip before f gets positive means
**     that gravity presses the disk on the tip while it touches it (a disk
**     resting or sliding on top of a tip, v^2 < g r n_y, n the normal): the
**     contact is taken where f has sunk tolf below that highest value.  The
**     disk then bounces off with a normal speed of ~ sqrt(g tolf / r): it
**     hops on the tip, each hop taken tolf below the top of the last
**     (elastic: as high as the last, to round-off, which adds up slowly,
**     ~1e-16 r a hop in tests/engine/gravity_tip.c), and the clock moves on
**     by ~ 1e-7 sqrt(r/g) a hop instead of stalling on a contact with no
**     normal speed (what a disk resting on an elastic floor does).  Hops
**     can still shrink until the clock crawls (seen once, from a contrived
**     start); the collapse guard then reports it;
**   - otherwise the search starts at 0.
** After a reflection R.v' = -R.v to within ~4 eps |R||v|, so a contact
** taken as "going in" leaves with R.v' > -tol: no event is taken twice at
** one time. */

#define TIP_EPS (DBL_EPSILON / 2)

/* f(t) and f'(t)/2, f''(t)/2 in the form of the positions. */
static inline double tip_f(const body *b, double rx, double ry, double g, double r, double t) {
  double X = rx + b->vx * t, Y = ry + (b->vy - 0.5 * g * t) * t;
  return X * X + Y * Y - r * r;
}
static inline double tip_df(const body *b, double rx, double ry, double g, double t) {
  double X = rx + b->vx * t, Y = ry + (b->vy - 0.5 * g * t) * t;
  return X * b->vx + Y * (b->vy - g * t);
}
static inline double tip_ddf(const body *b, double ry, double g, double t) {
  double Y = ry + (b->vy - 0.5 * g * t) * t, wy = b->vy - g * t;
  return b->vx * b->vx + wy * wy - g * Y;
}

/* The time in (lo, hi] where f falls to `level`, f(lo) > level >= f(hi),
   f monotone between: regula falsi with the Illinois modification and a
   bisection every few steps, until the bracket is two neighbouring
   doubles.  Returns lo: the last time known to be above the level (for
   level 0, outside: the disk is reflected a hair outside, never inside). */
static double tip_refine(const body *b, double rx, double ry, double g, double r, double level,
                         double lo, double hi) {
  double flo = tip_f(b, rx, ry, g, r, lo) - level, fhi = tip_f(b, rx, ry, g, r, hi) - level;
  int side = 0;
  for (int it = 0; it < 200 && flo > 0; it++) {
    double m = lo + (hi - lo) * (flo / (flo - fhi));
    if (!(m > lo && m < hi) || it % 8 == 7) m = lo + 0.5 * (hi - lo);   /* keep it shrinking */
    if (!(m > lo && m < hi)) break;          /* neighbouring doubles */
    double fm = tip_f(b, rx, ry, g, r, m) - level;
    if (fm > 0) {
      lo = m;
      flo = fm;
      if (side == 1) fhi *= 0.5;             /* Illinois: the stuck end's weight halves */
      side = 1;
    } else {
      hi = m;
      fhi = fm;
      if (side == -1) flo *= 0.5;
      side = -1;
    }
  }
  return lo;
}

static double point_time_gravity(const body *b, double rx, double ry, double r, double g,
                                 double bound) {
  double vx = b->vx, vy = b->vy;
  double dot = tip_dot(rx, ry, vx, vy);
  double tol = 8 * TIP_EPS * (fabs(rx) + fabs(ry)) * (fabs(vx) + fabs(vy));
  double f0 = rx * rx + ry * ry - r * r;
  if (f0 <= 0 && dot < -tol) return 0;       /* touching, going in: now */
  /* Cheap rejection: the box swept by the flight until `bound` misses the
     point by more than r. */
  if (isfinite(bound)) {
    double x1 = rx + vx * bound, y1 = ry + (vy - 0.5 * g * bound) * bound;
    double ymin = fmin(ry, y1), ymax = fmax(ry, y1);
    double tapex = vy / g;
    if (tapex > 0 && tapex < bound) ymax = fmax(ymax, ry + 0.5 * vy * tapex);
    if (fmin(rx, x1) > r || fmax(rx, x1) < -r || ymin > r || ymax < -r) return NEVER;
  }
  /* The times where f' = 0.  In s = g t, 2 g f'/2 = s^3 - 3 vy s^2 + 2 c2 s
     + 2 g R.v with c2 = v^2 - g ry: speeds, whatever g. */
  double c2 = vx * vx + vy * vy - g * ry, s[3];
  int ns = gsl_poly_solve_cubic(-3 * vy, 2 * c2, 2 * g * dot, &s[0], &s[1], &s[2]);
  if (ns == 1) {                             /* and the real part of the other two */
    s[1] = 0.5 * (3 * vy - s[0]);
    ns = 2;
  }
  double cut[4];
  int ncut = 0;
  for (int k = 0; k < ns; k++) {
    double t = s[k] / g;
    if (!isfinite(t)) continue;
    double d = tip_df(b, rx, ry, g, t);
    for (int it = 0; it < 4 && d != 0; it++) {   /* polish, while it helps */
      double dd = tip_ddf(b, ry, g, t);
      if (dd == 0) break;
      double tn = t - d / dd, dn = tip_df(b, rx, ry, g, tn);
      if (!(fabs(dn) < fabs(d))) break;
      t = tn;
      d = dn;
    }
    if (t > 0 && t < bound) cut[ncut++] = t;
  }
  for (int i = 1; i < ncut; i++)             /* sort (at most three) */
    for (int j = i; j > 0 && cut[j] < cut[j - 1]; j--) {
      double x = cut[j];
      cut[j] = cut[j - 1];
      cut[j - 1] = x;
    }
  if (isfinite(bound)) cut[ncut++] = bound;  /* past the last cut f only grows */
  /* Round-off of f near the contact, in the units of f (r^2). */
  double tolf = 16 * TIP_EPS * (rx * rx + ry * ry + r * r);
  int outside = !(f0 <= tolf && dot >= -tol);
  double a = 0, fa = f0, highest = f0;
  for (int k = 0; k < ncut; k++) {
    double bk = cut[k], fb = tip_f(b, rx, ry, g, r, bk);
    if (!outside) {                          /* in contact, not going in */
      if (fb > 0) {
        outside = 1;                         /* it has left */
      } else if (fb < highest - tolf) {      /* pressed in: take it where it sinks tolf */
        double level = highest - tolf;
        return fa <= level ? a : tip_refine(b, rx, ry, g, r, level, a, bk);
      } else {
        highest = fmax(highest, fb);
      }
    } else if (fa > 0 && fb <= 0) {
      return tip_refine(b, rx, ry, g, r, 0, a, bk);
    }
    a = bk;
    fa = fb;
  }
  return NEVER;
}

static inline double tip_point_time(const dm_sim *s, const body *b, double rx, double ry,
                                    double r, double bound) {
  return s->gravity == 0 ? point_time(b, rx, ry, r)
                         : point_time_gravity(b, rx, ry, r, s->gravity, bound);
}

/* A tip, and with periodic sides its images one box width either side.
   The centre's offset from each is formed as geo_min_image forms it for
   hit_tip: the same numbers, so the same sign of R.v. */
DM_INLINE void tip_time(const dm_sim *s, const body *b, double x, double y, double r, int id,
                        double *best, int *wall) {
  double rx = b->x - x, ry = b->y - y;
  keep_sooner(tip_point_time(s, b, rx, ry, r, *best), id, best, wall);
  if (s->cells.periodic_x) {
    keep_sooner(tip_point_time(s, b, rx - s->width, ry, r, *best), id, best, wall);
    keep_sooner(tip_point_time(s, b, rx + s->width, ry, r, *best), id, best, wall);
  }
}

/* Can a disk whose centre stays between x0 and x1 (or y0 and y1) touch a
   wall?  Its centre comes to within its radius of a side, a separator's
   face or tip, or of the highest point of a plate's sweep.  The reach is
   the largest radius with a margin of 1e-9 of the box, far above the
   round-off of a centre's position against its cell's edges.  A
   separator's column is walled whatever its rows: its faces and tips
   reach only some of them, but the test stays simple and errs on the safe
   side. */
static double wall_reach(const dm_sim *s) {
  return 0.5 * s->max_diameter + 1e-9 * (s->width + s->height);
}

int geo_column_walled(const dm_sim *s, double x0, double x1) {
  double reach = wall_reach(s);
  int periodic = s->walls[DM_LEFT].kind == DM_WALL_PERIODIC;
  if (!periodic && (x0 <= reach || x1 >= s->width - reach)) return 1;
  for (int k = 0; k < s->nsep; k++)        /* round a periodic side, its images too */
    for (int image = periodic ? -1 : 0; image <= (periodic ? 1 : 0); image++) {
      double x = s->sep[k].x + image * s->width;
      if (x0 <= x + reach && x1 >= x - reach) return 1;
    }
  return 0;
}

int geo_row_walled(const dm_sim *s, double y0, double y1) {
  if (s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC) return 0;
  double reach = wall_reach(s);
  return y0 <= reach + plate_reach(s->walls, DM_BOTTOM) ||
         y1 >= s->height - reach - plate_reach(s->walls, DM_TOP);
}

/* The soonest wall event of a body, as an absolute (local) time. */
double geo_wall_time(const dm_sim *s, const body *b, int *wall) {
  double r = s->half_diameter[b->species];
  double best = NEVER;
  *wall = WALL_NONE;
  sides_time(s, b, r, &best, wall);
  for (int k = 0; k < s->nsep; k++) {
    const separator *sp = &s->sep[k];
    face_time(s, sp, k, b, r, &best, wall);
    if (sp->tip_from) tip_time(s, b, sp->x, sp->y_from, r, tip_id(s, k, 0), &best, wall);
    if (sp->tip_to) tip_time(s, b, sp->x, sp->y_to, r, tip_id(s, k, 1), &best, wall);
  }
  for (int side = DM_BOTTOM; side <= DM_TOP; side++)   /* last: the others bound the search */
    if (s->walls[side].kind == DM_WALL_VIBRATING)
      keep_sooner(plate_time(s, b, side, best), side, &best, wall);
  return b->t + best;
}

/* A thermal wall forgets the disk's velocity and sends it back with one
   drawn from the flux-weighted Maxwellian at the wall's temperature T:
   the velocities of the disks that cross a plane in a gas at rest at T,
   so that a gas at T next to the wall stays at T.  Normal speed of density
   (m/T) v exp(-m v^2/2T), a Rayleigh law; tangential velocity Gaussian of
   variance T/m.  Drawn from the simulation's generator, normal first. */
static void thermal_draw(dm_sim *s, double T, double m, double normal, double *vn, double *vt) {
  double scale = sqrt(T / m);
  *vn = normal * gsl_ran_rayleigh(s->rng, scale);
  *vt = gsl_ran_gaussian(s->rng, scale);
}

/* A side of the box: reflect, reflect off a wall moving at u along the
   inward normal, or leave a thermal wall afresh.  `normal` is +1 for
   left/bottom, -1 for right/top.  The energy given is u . dp for the
   moving wall (exactly the kinetic energy gained), the kinetic energy
   gained for the thermal one. */
/* The tangential part of a hit on a rough side (the side does not move
   along itself).  With n the inward normal, the contact point is at -R n
   from the centre and moves at v_t + c R omega along the side's axis t,
   c = -(z x n).t = the sign that makes the bottom's g_t = v_x + R omega;
   it is reversed and scaled by beta (grip = 1 + beta): an impulse -J on
   the disk along t, J = grip g_t / K with K = 1/m + R^2/I (the wall's mass
   infinite), and omega' = omega - c R J / I.  What the rubbing takes,
   (1 - beta^2) g_t^2 / (2K), is dissipated (energy_lost). */
static void rough_side(dm_sim *s, int side, body *b, double m, double normal, int axis) {
  const dm_wall *w = &s->walls[side];
  const dm_species *sp = &s->species[b->species];
  long i = b - s->b;
  double R = s->half_diameter[b->species], I = sp->inertia * m * R * R;
  double c = axis == 1 ? normal : -normal;     /* bottom +1, top -1, left -1, right +1 */
  double *vt = axis == 0 ? &b->vy : &b->vx;
  double gt = *vt + c * R * s->spin[i], K = 1 / m + R * R / I, beta = w->grip - 1;
  double J = w->grip * gt / K;
  *vt -= J / m;
  s->spin[i] -= c * R * J / I;
  s->tot.wall_impulse[side][1 - axis] += J;    /* the side gains J along t (the disk -J) */
  s->tot.energy_lost += 0.5 * (1 - beta * beta) * gt * gt / K;
}

static void hit_side(dm_sim *s, int side, body *b, double m) {
  const dm_wall *w = &s->walls[side];
  if (w->kind == DM_WALL_VIBRATING) {
    plate_hit(s, b, side, m);
    return;
  }
  double normal = (side == DM_LEFT || side == DM_BOTTOM) ? 1 : -1;
  int axis = side == DM_LEFT || side == DM_RIGHT ? 0 : 1;
  double *vn = axis == 0 ? &b->vx : &b->vy, *vt = axis == 0 ? &b->vy : &b->vx;
  double before = *vn, given;
  if (w->kind == DM_WALL_THERMAL) {
    double vt_before = *vt;
    thermal_draw(s, w->T, m, normal, vn, vt);
    s->tot.wall_impulse[side][1 - axis] -= m * (*vt - vt_before);
    given = 0.5 * m * ((*vn * *vn - before * before) + (*vt * *vt - vt_before * vt_before));
  } else {
    double u = w->kind == DM_WALL_SAWTOOTH ? normal * w->v0 : 0;
    *vn = 2 * u - before;
    given = u * (m * (*vn - before));
  }
  s->tot.wall_impulse[side][axis] -= m * (*vn - before);   /* the momentum the disk gains */
  s->tot.energy_in += given;
  s->tot.wall_energy[side] += given;
  s->tot.hits[DM_HIT_LEFT + side]++;
  if (w->grip > 0) rough_side(s, side, b, m, normal, axis);
}

static void hit_tip(dm_sim *s, body *b, separator *sp, int top, double m) {
  double rx = b->x - sp->x, ry = b->y - (top ? sp->y_to : sp->y_from);
  geo_min_image(s, &rx, &ry);
  double nx = rx, ny = ry, d = sqrt(nx * nx + ny * ny);
  if (d > 0) {
    nx /= d;
    ny /= d;
  } else {                                   /* cannot happen; be safe */
    nx = 0;
    ny = top ? 1 : -1;
  }
  double vn = b->vx * nx + b->vy * ny;
  if (tip_dot(rx, ry, b->vx, b->vy) < 0) {   /* the prediction's test, same numbers */
    b->vx -= 2 * vn * nx;
    b->vy -= 2 * vn * ny;
    sp->impulse[0] += 2 * m * vn * nx;
    sp->impulse[1] += 2 * m * vn * ny;
  }
  sp->hits_tip[top]++;
  s->tot.hits[DM_HIT_TIP]++;
}

/* Apply wall `wall` to particle i, which stands at the point of impact. */
void geo_wall_hit(dm_sim *s, int32_t i, int wall) {
  body *b = &s->b[i];
  double m = s->species[b->species].mass;
  kin_add(s, i, -1);
  if (wall < DM_NSIDES) {
    hit_side(s, wall, b, m);
  } else if (wall < DM_NSIDES + 2 * s->nsep) {
    int k = (wall - DM_NSIDES) / 2, right = (wall - DM_NSIDES) % 2;
    separator *sp = &s->sep[k];
    sp->impulse[0] += 2 * m * b->vx;
    b->vx = -b->vx;
    sp->hits_face[right]++;
    s->tot.hits[DM_HIT_FACE]++;
  } else {
    int k = (wall - DM_NSIDES - 2 * s->nsep) / 2, top = (wall - DM_NSIDES - 2 * s->nsep) % 2;
    hit_tip(s, b, &s->sep[k], top, m);
  }
  kin_add(s, i, 1);
  b->ncoll++;
}

/* ** Compartments ******************************************************* */

/* The compartment boundaries, the distinct x of the separators in
   increasing order, into x[0 ..] (unless x is NULL); returns how many.
   With periodic sides the strips form a ring, and the last strip joins
   the first. */
int geo_boundaries(const dm_sim *s, double *x) {
  int n = 0;
  for (int k = 0; k < s->nsep; k++)
    if (geo_first_at_x(s, k)) {
      if (x) x[n] = s->sep[k].x;
      n++;
    }
  return n;
}

int dm_ncompartments(const dm_sim *s) {
  int n = geo_boundaries(s, NULL);
  return s->walls[DM_LEFT].kind == DM_WALL_PERIODIC && n > 0 ? n : n + 1;
}

int geo_compartment(const dm_sim *s, double x) {
  int c = 0;
  for (int k = 0; k < s->nsep; k++)
    if (geo_first_at_x(s, k) && x > s->sep[k].x) c++;
  if (c == dm_ncompartments(s)) c = 0;       /* the ring closes */
  return c;
}

int dm_compartment_of(const dm_sim *s, double x) { return geo_compartment(s, x); }

/* ** Geometric tests ***************************************************** */

void geo_min_image(const dm_sim *s, double *dx, double *dy) {
  if (s->cells.periodic_x) {
    if (*dx > 0.5 * s->width) *dx -= s->width;
    else if (*dx < -0.5 * s->width) *dx += s->width;
  }
  if (s->cells.periodic_y) {
    if (*dy > 0.5 * s->height) *dy -= s->height;
    else if (*dy < -0.5 * s->height) *dy += s->height;
  }
}

/* Would two disks centred at a and b touch through a separator?  They can
   only be at contact across a wall where the segment between their
   centres crosses it, so that contact is not a collision. */
int geo_blocks_contact(const dm_sim *s, double xa, double ya, double xb, double yb) {
  for (int k = 0; k < s->nsep; k++) {
    const separator *sp = &s->sep[k];
    double xs = sp->x;                       /* its image nearest a */
    if (s->cells.periodic_x) {
      if (xs - xa > 0.5 * s->width) xs -= s->width;
      else if (xa - xs > 0.5 * s->width) xs += s->width;
    }
    double da = xa - xs, db = xb - xs;
    if (da * db >= 0) continue;              /* same side */
    double y = ya + (yb - ya) * (da / (da - db));
    if (y >= sp->y_from && y <= sp->y_to) return 1;
  }
  return 0;
}

/* Does a disk at (x, y) of radius r cut a wall or a separator?  Returns
   how deep (0 if not). */
double geo_wall_overlap(const dm_sim *s, double x, double y, double r) {
  double worst = 0;
  if (s->walls[DM_LEFT].kind != DM_WALL_PERIODIC) {
    worst = fmax(worst, r - x);
    worst = fmax(worst, x - (s->width - r));
  }
  if (s->walls[DM_BOTTOM].kind != DM_WALL_PERIODIC) {
    double low, high, v;                     /* where the plates are now */
    plate_at(s, DM_BOTTOM, s->clock, &low, &v);
    plate_at(s, DM_TOP, s->clock, &high, &v);
    worst = fmax(worst, low + r - y);
    worst = fmax(worst, y - (high - r));
  }
  for (int k = 0; k < s->nsep; k++) {
    const separator *sp = &s->sep[k];
    double dy = y < sp->y_from ? sp->y_from - y : y > sp->y_to ? y - sp->y_to : 0;
    double dx = x - sp->x, no_dy = 0;
    geo_min_image(s, &dx, &no_dy);
    double d = sqrt(dx * dx + dy * dy);
    worst = fmax(worst, r - d);
  }
  return worst;
}

/* ** Changing the geometry ********************************************** */

static int by_x(const void *a, const void *b) {
  const separator *p = a, *q = b;
  if (p->x != q->x) return p->x < q->x ? -1 : 1;
  return p->y_from < q->y_from ? -1 : p->y_from > q->y_from;
}

/* What is wrong with a set of separators in s's box, or NULL: the one
   test of a set, for geo_set_separators and the checkpoint reader.  Each
   stands inside the box, upright (y_from < y_to), its free ends (not on
   the floor or the ceiling) marked as tips, its counters finite; the set
   is sorted by x and, at one x, by y, without two touching; and the bottom
   and top are not periodic.  *which (if not NULL) is the one at fault,
   left as it was when the fault is the set's. */
const char *geo_separators_invalid(const dm_sim *s, const separator *sep, int n, int *which) {
  if (n > 0 && s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC)
    return "they need a bottom and a top that are not periodic";
  const char *plates = plate_clear_of_tips(s, s->walls, sep, n);
  if (plates) return plates;
  for (int k = 0; k < n; k++) {
    const separator *p = &sep[k], *before = k > 0 ? &sep[k - 1] : NULL;
    const char *why = NULL;
    if (!(p->x > 0 && p->x < s->width && p->y_from >= 0 && p->y_from < p->y_to &&
          p->y_to <= s->height))
      why = "not inside the box with from < to";
    else if (p->tip_from != (p->y_from > 0) || p->tip_to != (p->y_to < s->height))
      why = "its free ends are not its tips";
    else if (!isfinite(p->impulse[0]) || !isfinite(p->impulse[1]))
      why = "its impulse is not finite";
    else if (before && (p->x < before->x || (p->x == before->x && p->y_from < before->y_from)))
      why = "not sorted by x";
    else if (before && p->x == before->x && p->y_from <= before->y_to)
      why = "it overlaps or touches the one before it at that x";
    if (why) {
      if (which) *which = k;
      return why;
    }
  }
  return NULL;
}

/* Check and install a set of separators (absolute units).  Particles must
   be at the current time.  Fails, changing nothing, if one is outside the
   box, if two overlap, or if one would cut through a disk. */
dm_status geo_set_separators(dm_sim *s, int n, const dm_separator *seps) {
  if (n < 0 || n > 1 << 16) return sim_fail(s, DM_EINVAL, "separators: at most 65536");
  separator *sep = n ? util_alloc((size_t)n, sizeof *sep) : NULL;
  if (n && !sep) return sim_fail(s, DM_ENOMEM, "out of memory");
  for (int k = 0; k < n; k++) {
    const dm_separator *d = &seps[k];
    sep[k].x = d->x;
    sep[k].y_from = d->y_from;
    sep[k].y_to = d->y_to;
    sep[k].tip_from = d->y_from > 0;
    sep[k].tip_to = d->y_to < s->height;
  }
  if (n > 1) qsort(sep, (size_t)n, sizeof *sep, by_x);
  int bad = -1;
  const char *why = geo_separators_invalid(s, sep, n, &bad);
  if (why) {
    if (bad >= 0)
      sim_fail(s, DM_EINVAL, "separators: the one at x = %g from %g to %g (in the %g x %g box): %s",
               sep[bad].x, sep[bad].y_from, sep[bad].y_to, s->width, s->height, why);
    else
      sim_fail(s, DM_EINVAL, "separators: %s", why);
    util_free(sep);
    return DM_EINVAL;
  }
  /* Would the new walls cut a disk?  Test with the new set in place. */
  separator *old = s->sep;
  int oldn = s->nsep;
  s->sep = sep;
  s->nsep = n;
  long blocked = 0;
  for (long i = 0; i < s->n; i++)
    if (geo_wall_overlap(s, s->b[i].x, s->b[i].y, s->half_diameter[s->b[i].species]) >
        2e-12 * s->half_diameter[s->b[i].species])
      blocked++;
  if (blocked) {
    s->sep = old;
    s->nsep = oldn;
    util_free(sep);
    return sim_fail(s, DM_EBLOCKED, "separators: the new walls would cut through %ld particle%s",
                    blocked, blocked == 1 ? "" : "s");
  }
  util_free(old);
  return DM_OK;
}

/* What is wrong with one wall on its own, or NULL (also the checkpoint
   reader's test). */
const char *geo_wall_invalid(const dm_wall *w) {
  if (w->kind < DM_WALL_ELASTIC || w->kind > DM_WALL_VIBRATING) return "unknown kind of wall";
  if (w->kind == DM_WALL_VIBRATING) {
    const char *why = plate_invalid(w);
    if (why) return why;
  }
  if (w->kind == DM_WALL_SAWTOOTH && !(w->v0 >= 0 && w->v0 <= DM_SCALE_MAX))
    return "saw-tooth speed must be a number in [0, 1e+30] (DM_SCALE_MAX: the range the "
           "engine's arithmetic carries)";
  if (w->kind == DM_WALL_THERMAL && !(w->T >= DM_SCALE_MIN && w->T <= DM_SCALE_MAX))
    return "thermal wall temperature must be a number in [1e-30, 1e+30] (DM_SCALE_MIN to "
           "DM_SCALE_MAX: the range the engine's arithmetic carries)";
  if (!(w->grip >= 0 && w->grip <= 2))
    return "roughness must be a number in [-1, 1]";
  if (w->grip != 0 && w->kind != DM_WALL_SAWTOOTH)
    return "roughness goes with a saw-tooth side ({ sawtooth = v0, roughness = beta }; "
           "sawtooth = 0 is an elastic one)";
  return NULL;
}

/* Check a set of walls against the box and the particles. */
dm_status geo_check_walls(dm_sim *s, const dm_wall w[DM_NSIDES]) {
  static const char *names[DM_NSIDES] = {"left", "right", "bottom", "top"};
  for (int side = 0; side < DM_NSIDES; side++) {
    const char *why = geo_wall_invalid(&w[side]);
    if (why) return sim_fail(s, DM_EINVAL, "walls.%s: %s", names[side], why);
  }
  for (int side = 0; side < DM_NSIDES; side += 2) {
    int a = w[side].kind == DM_WALL_PERIODIC, b = w[side + 1].kind == DM_WALL_PERIODIC;
    if (a != b)
      return sim_fail(s, DM_EINVAL, "walls: %s is periodic, so %s must be too",
                      names[a ? side : side + 1], names[a ? side + 1 : side]);
  }
  if (w[DM_LEFT].kind == DM_WALL_PERIODIC && s->width < 3 * s->max_diameter)
    return sim_fail(s, DM_EINVAL, "walls: a periodic width must be at least 3 diameters");
  if (w[DM_BOTTOM].kind == DM_WALL_PERIODIC && s->height < 3 * s->max_diameter)
    return sim_fail(s, DM_EINVAL, "walls: a periodic height must be at least 3 diameters");
  if (w[DM_BOTTOM].kind == DM_WALL_PERIODIC && s->nsep > 0)
    return sim_fail(s, DM_EINVAL, "walls: bottom and top cannot be periodic with separators");
  if (w[DM_LEFT].kind == DM_WALL_VIBRATING || w[DM_RIGHT].kind == DM_WALL_VIBRATING)
    return sim_fail(s, DM_EINVAL, "walls.%s: only the bottom and the top can vibrate",
                    names[w[DM_LEFT].kind == DM_WALL_VIBRATING ? DM_LEFT : DM_RIGHT]);
  const char *why = plate_clear_of_tips(s, w, s->sep, s->nsep);
  if (why) return sim_fail(s, DM_EINVAL, "walls: %s", why);
  /* A side that stops being periodic must not cut a disk (by more than
     round-off: 10^-12 of a diameter, whatever the unit of length). */
  long blocked = 0;
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    double r = s->half_diameter[b->species], e = 2e-12 * r, t = drag_time_of(s, b->t);
    double low = plate_surface(s, &w[DM_BOTTOM], DM_BOTTOM, t);   /* the new plates, at */
    double high = plate_surface(s, &w[DM_TOP], DM_TOP, t);        /* the disk's clock */
    if (w[DM_LEFT].kind != DM_WALL_PERIODIC && (b->x < r - e || b->x > s->width - r + e))
      blocked++;
    else if (w[DM_BOTTOM].kind != DM_WALL_PERIODIC &&
             (b->y < low + r - e || b->y > high - r + e))
      blocked++;
  }
  if (blocked)
    return sim_fail(s, DM_EBLOCKED, "walls: the new walls would cut through %ld particle%s",
                    blocked, blocked == 1 ? "" : "s");
  return DM_OK;
}
