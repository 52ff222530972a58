/*
** collide.c — two disks: when they meet, and what happens when they do.
**
** When.  With r = r_b - r_a and v = v_b - v_a at a common time, the disks
** touch when |r + v t| = d, d the sum of the radii:
**     v.v t^2 + 2 (r.v) t + (r.r - d^2) = 0.
** Only approaching pairs (r.v < 0) can meet; the sooner root is taken in
** the form c / (-b + sqrt(b^2 - v.v c)), which loses no digits when the
** disks are close.  A pair found touching or overlapping by round-off
** while approaching collides at once, so overlaps never grow.
**
** What.  The rule of the paper (eqs. coll1-coll2): with n the unit vector
** from i to j and g = v_i - v_j,
**     v_i' = v_i - m_j/(m_i + m_j) (1 + alpha) (g.n) n
**     v_j' = v_j + m_i/(m_i + m_j) (1 + alpha) (g.n) n
** i.e. an impulse J = mu (1 + alpha) (g.n) along n, mu the reduced mass.
** Momentum is kept, the normal relative velocity is reversed and scaled
** by alpha, and the energy lost is (1 - alpha^2) mu (g.n)^2 / 2.
*/
#include "sim.h"

/* The time (local, absolute) at which body b meets body a, or NEVER.
   a->t is the reference time: b is extrapolated to it.  `bound` is the
   soonest event a already has: anything later is not worth the root. */
double coll_pair_time(const dm_sim *s, const body *a, const body *b, double bound) {
  double dtb = a->t - b->t;
  double rx = b->x + b->vx * dtb - a->x, ry = b->y + b->vy * dtb - a->y;
  geo_min_image(s, &rx, &ry);
  double vx = b->vx - a->vx, vy = b->vy - a->vy;
  double rv = rx * vx + ry * vy;
  if (rv >= 0) return NEVER;                       /* separating */
  double c = rx * rx + ry * ry - s->contact2[a->species * s->nspecies + b->species];
  if (c <= 0) return a->t;                         /* touching, approaching */
  double v2 = vx * vx + vy * vy;
  /* Cheap rejection before the square root: if at time T (before the
     closest approach) the distance is still more than d, they meet later. */
  double T = bound - a->t;
  if (T < -rv / v2 && (v2 * T + 2 * rv) * T + c > 0) return NEVER;
  double disc = rv * rv - v2 * c;
  if (disc < 0) return NEVER;                      /* they miss */
  double dt = c / (-rv + sqrt(disc));
  if (s->nsep > 0) {
    double xa = a->x + a->vx * dt, ya = a->y + a->vy * dt;
    if (geo_blocks_contact(s, xa, ya, xa + rx + vx * dt, ya + ry + vy * dt)) return NEVER;
  }
  return a->t + dt;
}

/* Collide i and j, both standing at the current time. */
void coll_pair(dm_sim *s, int32_t i, int32_t j) {
  body *a = &s->b[i], *b = &s->b[j];
  double rx = b->x - a->x, ry = b->y - a->y;
  geo_min_image(s, &rx, &ry);
  double dist = sqrt(rx * rx + ry * ry);
  double nx = rx / dist, ny = ry / dist;
  double gn = (a->vx - b->vx) * nx + (a->vy - b->vy) * ny;   /* > 0: approaching */
  double alpha = s->alpha[a->species * s->nspecies + b->species];
  if (s->tc > 0 && (s->now - s->t_last[i] < s->tc || s->now - s->t_last[j] < s->tc))
    alpha = 1;                                  /* TC model: no dissipation */
  double mi = s->species[a->species].mass, mj = s->species[b->species].mass;
  double mu = mi * mj / (mi + mj);
  double J = mu * (1 + alpha) * gn;            /* impulse on j along n */

  kin_add(s, i, -1);
  kin_add(s, j, -1);
  a->vx -= J / mi * nx;
  a->vy -= J / mi * ny;
  b->vx += J / mj * nx;
  b->vy += J / mj * ny;
  kin_add(s, i, 1);
  kin_add(s, j, 1);

  s->tot.energy_lost += 0.5 * (1 - alpha * alpha) * mu * gn * gn;
  s->tot.virial[0][0] += rx * J * nx;
  s->tot.virial[0][1] += rx * J * ny;
  s->tot.virial[1][0] += ry * J * nx;
  s->tot.virial[1][1] += ry * J * ny;
  a->ncoll++;
  b->ncoll++;
  s->t_last[i] = s->t_last[j] = s->now;
  s->tot.collisions++;
}
