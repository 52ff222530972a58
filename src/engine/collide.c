/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** collide.c — two disks at contact: what happens when they meet.
**
** What.  The rule of the paper (eqs. coll1-coll2): with n the unit vector
** from i to j and g = v_i - v_j,
**     v_i' = v_i - m_j/(m_i + m_j) (1 + alpha) (g.n) n
**     v_j' = v_j + m_i/(m_i + m_j) (1 + alpha) (g.n) n
** i.e. an impulse J = mu (1 + alpha) (g.n) along n, mu the reduced mass.
** Momentum is kept, the normal relative velocity is reversed and scaled
** by alpha, and the energy lost is (1 - alpha^2) mu (g.n)^2 / 2.  alpha
** is the pair's restitution law at the impact speed g.n (restitution.c),
** or 1 under the TC model.
**
** Rough disks (a roughness beta > -1, docs/model.md): the disks also spin
** (omega, counter-clockwise), and the tangential velocity of the contact
** points, with t = (-n_y, n_x) (z x n),
**     g_t = (v_i - v_j).t + R_i omega_i + R_j omega_j,
** is reversed and scaled by beta (Walton's constant tangential
** restitution: -1 smooth, 0 sticking, 1 perfectly rough).  A tangential
** impulse J_t t on j (and -J_t t on i), applied at the contact, turns both
** disks the same way: omega_i' = omega_i - R_i J_t / I_i and likewise for
** j, so that g_t changes by -J_t K with
**     K = 1/m_i + 1/m_j + R_i^2/I_i + R_j^2/I_j,  I = q m R^2,
** and J_t = (1 + beta) g_t / K.  The translational and tangential parts
** are orthogonal, so the energy lost adds: (1 - beta^2) g_t^2 / (2 K)
** more, shared between translation and rotation.  The TC model makes the
** collision smooth as well as elastic.
*/
#include "sim.h"

/* The momentum J (ux, uy) given to j (and its opposite to i) across r (i
   to j): the virial r (x) dp, for the box and the shares, and the fields'
   collisional transfer (each product in the order of the smooth engine's,
   r J u, so that its totals stay the same to the last bit). */
static void add_transfer(dm_sim *s, int32_t i, int32_t j, double rx, double ry, double J,
                         double ux, double uy) {
  double w[2][2] = {{rx * J * ux, rx * J * uy}, {ry * J * ux, ry * J * uy}};
  for (int u = 0; u < 2; u++)
    for (int v = 0; v < 2; v++) s->tot.virial[u][v] += w[u][v];
  if (s->flux_on) share_virial(s, i, j, w);
  if (s->fields) fields_collision(s->fields, s->b[i].x, s->b[i].y, rx, ry, J * ux, J * uy);
}

/* Velocity changes along (ux, uy): -ci u to i and +cj u to j, with the
   kinetic sums kept. */
DM_INLINE void kick_pair(dm_sim *s, int32_t i, int32_t j, double ci, double cj, double ux,
                         double uy) {
  body *a = &s->b[i], *b = &s->b[j];
  kin_add(s, i, -1);
  kin_add(s, j, -1);
  a->vx -= ci * ux;
  a->vy -= ci * uy;
  b->vx += cj * ux;
  b->vy += cj * uy;
  kin_add(s, i, 1);
  kin_add(s, j, 1);
}

/* An impulse J along the unit vector (ux, uy) on j, and its opposite on
   i. */
DM_INLINE void kick(dm_sim *s, int32_t i, int32_t j, double J, double ux, double uy, double mi,
                    double mj) {
  kick_pair(s, i, j, J / mi, J / mj, ux, uy);
}

/* The tangential part of a collision of rough disks, after the normal
   one: i and j at contact along n (unit, i to j), r from i to j. */
static void coll_tangential(dm_sim *s, int32_t i, int32_t j, double rx, double ry, double nx,
                            double ny) {
  body *a = &s->b[i], *b = &s->b[j];
  double beta = s->beta[a->species * s->nspecies + b->species];
  if (beta == -1) return;
  double mi = s->species[a->species].mass, mj = s->species[b->species].mass;
  double qi = s->species[a->species].inertia, qj = s->species[b->species].inertia;
  double Ri = s->half_diameter[a->species], Rj = s->half_diameter[b->species];
  double tx = -ny, ty = nx;
  double gt = (a->vx - b->vx) * tx + (a->vy - b->vy) * ty + Ri * s->spin[i] + Rj * s->spin[j];
  double K = (1 + 1 / qi) / mi + (1 + 1 / qj) / mj;
  double Jt = (1 + beta) * gt / K;             /* impulse on j along t */
  kick(s, i, j, Jt, tx, ty, mi, mj);
  s->spin[i] -= Jt / (qi * mi * Ri);           /* R J_t / I, I = q m R^2 */
  s->spin[j] -= Jt / (qj * mj * Rj);
  s->tot.energy_lost += 0.5 * (1 - beta * beta) * gt * gt / K;
  add_transfer(s, i, j, rx, ry, Jt, tx, ty);
}

/* Collide i and j, both standing at the current time with their true
   velocities (events.c: under drag the bodies keep their lines').

   The rule is applied along r itself, not along n = r / |r|: with
       q = g.r / r.r,   so that (g.n) n = q r,
   j's velocity changes by (1 + alpha) q m_i/(m_i + m_j) r and i's by the
   opposite share, the impulse on j is mu (1 + alpha) q r, and the energy
   lost (1 - alpha^2) mu (g.r) q / 2.  It is the same rule with no square
   root and one division on the path from the contact to the next
   searches, which wait for the new velocities (|r| is taken only for a
   law that needs the impact speed g.n, and for rough disks). */
void coll_pair(dm_sim *s, int32_t i, int32_t j) {
  body *a = &s->b[i], *b = &s->b[j];
  double rx = b->x - a->x, ry = b->y - a->y;
  geo_min_image(s, &rx, &ry);
  double r2 = rx * rx + ry * ry;
  double gr = (a->vx - b->vx) * rx + (a->vy - b->vy) * ry;   /* > 0: approaching */
  double q = gr / r2;
  int pair = a->species * s->nspecies + b->species;
  double alpha = s->alpha[pair];                /* the constant law: as it always was */
  if (s->law && s->law[pair].kind != DM_LAW_CONSTANT)
    alpha = dm_law_alpha(&s->law[pair], gr / sqrt(r2));
  int tc_now = s->tc > 0 && (s->clock - a->t_last < s->tc || s->clock - b->t_last < s->tc);
  if (tc_now) alpha = 1;                        /* TC model: no dissipation */
  double mi = s->species[a->species].mass, mj = s->species[b->species].mass;
  double M = mi + mj, f = (1 + alpha) * q, mu = mi * mj / M;
  kick_pair(s, i, j, f * (mj / M), f * (mi / M), rx, ry);

  double k = mu * f;                           /* the impulse on j: k r */
  s->tot.energy_lost += 0.5 * (1 - alpha * alpha) * mu * gr * q;
  add_transfer(s, i, j, rx, ry, k, rx, ry);
  if (s->rough && !tc_now) {
    double dist = sqrt(r2);
    coll_tangential(s, i, j, rx, ry, rx / dist, ry / dist);
  }
  a->ncoll++;
  b->ncoll++;
  a->t_last = b->t_last = s->clock;          /* local time, not s, under drag */
  s->tot.collisions++;
}
