/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** plate.c — a bottom or top wall that really vibrates.
**
** The paper's walls vibrate at zero amplitude: they stay at y = 0 and
** y = L and only their speed at a hit matters.  A vibrating plate moves:
** the bottom's surface is at
**     Y(t) = A (1 + w(theta)),   theta = 2 pi (f t) + phase,
** with w = sin, or the saw-tooth w = 2 frac(theta / 2 pi) - 1 (a rise at
** the constant speed 2 A f, then a drop back at once), so that it sweeps
** [0, 2 A] and never leaves the box; the top's is its mirror image,
** L - A (1 + w(theta)).  Both are handled in the plate's own coordinate q,
** the height above the plate's lowest point along the plate's inward
** normal (q = y at the bottom, L - y at the top), where the two read the
** same.  A disk of radius r touches the plate when its gap
**     h(t) = q(t) - r - Y(t)
** falls to zero; q(t) is the disk's flight (a line, a parabola under
** gravity, or a line in the flight variable under drag) and Y(t) a sine:
** the contact is the root of a transcendental equation.
**
** Finding it exactly, never missing it (plate_time).  Between the plate's
** extreme heights the search steps forward in time by conservative
** advancement: with M a bound on |h''| (g, plus gamma |v| under drag, plus
** A (2 pi f)^2 for the sine),
**     h(t + d) >= h(t) + h'(t) d - M d^2 / 2,
** so that no contact can come before the first root d of the right-hand
** side.  Each step goes there; the steps never pass the root, and near a
** simple root they converge on it quadratically (the bound is a parabola
** tangent to h).  The search starts where the disk comes down into the
** plate's reach (q - r = 2 A, reached along its flight in closed form),
** stops where it leaves it for good, or where another event of the disk
** comes first, and after PLATE_STEPS steps gives back the time it has got
** to: a "look again" event, which changes nothing (plate_hit sees no disk
** going in) and makes the disk predict anew from there.  So the cost of a
** prediction is bounded, and the contact is never passed.
**
** Touching.  A disk within tol of the plate (tol the round-off of h) is
** in contact unless it leaves fast enough to be sure to clear it: at the
** rate sqrt(2 M (tol - h)), which takes it above tol whatever the plate
** does.  One that does is let go until it has (the time the bound above
** first reaches tol); one that does not is hit now, and plate_hit sends
** it off at least at that rate.  So a disk never sinks below the plate
** by more than round-off, however often it touches it: one resting on a
** plate that accelerates upwards faster than it falls hops on it by hops
** of ~ tol (rides it), and leaves it where the plate's deceleration
** overtakes gravity (Y'' < -g), with the plate's velocity.  Each such hop
** costs an event: a gas whose disks rest on an inelastic plate for long
** runs slowly (the TC model, tc > 0, makes a plate hit within tc of a
** disk's last collision elastic, as it does a collision).
**
** The rule on impact (plate_hit), in q with u = Y'(t) the plate's speed:
**     v_q' = u - e (v_q - u)
** (e = 1 - loss), or the rate that clears the plate if that is more: the
** plate's work u dp goes into the energy in, (1 - e^2) m (v_q - u)^2 / 2
** (of the rule) into the energy lost.
**
** The phase is kept, for each side, in cycles at local time 0
** (plate_cycles, in [0, 1)): the plate's position at local time t is a
** function of frac(cycles + f t) only, with t of the size of one interval
** between rebases, so the phase keeps full precision however long the run;
** a rebase carries it on (plate_shift_phases).
*/
#include <float.h>
#include "sim.h"

#define PLATE_STEPS 64
#define PLATE_EPS (DBL_EPSILON / 2)

static inline int is_plate(const dm_sim *s, int side) {
  return s->walls[side].kind == DM_WALL_VIBRATING;
}

/* frac(c + f t), with f t formed exactly (its rounding error recovered by
   a fused multiply-add), so that a large t loses no cycles. */
static double cycles_at(double c, double f, double t) {
  double p = f * t, e = fma(f, t, -p);
  double x = (c - floor(c)) + (p - floor(p));
  x += e;
  return x - floor(x);
}

/* The height above its lowest point, the speed and a bound on the
   acceleration of plate w, whose phase at local time 0 is c0 cycles, at
   local time t (along the inward normal q). */
static void wall_motion(const dm_wall *w, double c0, double t, double *Y, double *U, double *Mw) {
  double c = cycles_at(c0, w->frequency, t), A = w->amplitude;
  if (w->waveform == DM_WAVE_SAWTOOTH) {
    *Y = 2 * A * c;                          /* A (1 + (2 c - 1)) */
    *U = 2 * A * w->frequency;
    *Mw = 0;                                 /* a drop only moves it away */
  } else {
    double omega = 2 * DM_PI * w->frequency, theta = 2 * DM_PI * c;
    *Y = A * (1 + sin(theta));
    *U = A * omega * cos(theta);
    *Mw = A * omega * omega;
  }
}

static void plate_motion(const dm_sim *s, int side, double t, double *Y, double *U, double *Mw) {
  wall_motion(&s->walls[side], s->plate_cycles[side], t, Y, U, Mw);
}

/* The phase, in cycles, of plate w at local time 0. */
static double phase_at_base(const dm_sim *s, const dm_wall *w) {
  return cycles_at(w->phase / (2 * DM_PI), w->frequency, s->base);
}

/* Where side `side`'s surface would be at local time t, were its wall w. */
double plate_surface(const dm_sim *s, const dm_wall *w, int side, double t) {
  double Y = 0, U, Mw;
  if (w->kind == DM_WALL_VIBRATING) wall_motion(w, phase_at_base(s, w), t, &Y, &U, &Mw);
  return side == DM_BOTTOM ? Y : s->height - Y;
}

void plate_at(const dm_sim *s, int side, double t, double *y, double *vy) {
  double Y = 0, U = 0, Mw;
  if (is_plate(s, side)) plate_motion(s, side, t, &Y, &U, &Mw);
  *y = side == DM_BOTTOM ? Y : s->height - Y;
  *vy = side == DM_BOTTOM ? U : -U;
}

void dm_plate_now(const dm_sim *s, int side, double *y, double *vy) {
  *y = *vy = 0;
  if (side != DM_BOTTOM && side != DM_TOP) return;
  plate_at(s, side, s->clock, y, vy);
}

/* The disk at local time t (true time), t0 being the body's own clock in
   true time: its height and true vertical velocity, as body_move_to would
   place it (fly_y, in the flight variable under drag).  At t0 the flight
   variable is the clock itself, not s(t(clock)), so that the search's
   first look and plate_hit see the same numbers. */
static void disk_at(const dm_sim *s, const body *b, double t0, double t, double *y, double *vy) {
  double sv = t;                             /* the flight variable at t: t without drag */
  if (s->drag > 0) sv = t == t0 ? b->t : drag_s_of(s, t);
  *y = fly_y(b, sv - b->t, s->gravity);
  *vy = s->drag > 0 ? b->vy * (1 - s->drag * sv) : fly_vy(b, sv - b->t, s->gravity);
}

/* Everything the search needs at local time t, the disk at height y with
   true vertical velocity vy. */
typedef struct {
  double q, vq;       /* the disk along the plate's normal */
  double h, hv;       /* the gap, and its rate v_q - u */
  double u;           /* the plate's speed along q */
  double M;           /* bound on |h''| from t on */
  double tol, tolv;   /* round-off of h and of hv */
} gap_state;

static void gap_of(const dm_sim *s, int side, double r, double t, double y, double vy,
                   gap_state *g) {
  double Y, U, Mw;
  plate_motion(s, side, t, &Y, &U, &Mw);
  double L = side == DM_TOP ? s->height : 0;
  g->q = side == DM_BOTTOM ? y : L - y;
  g->vq = side == DM_BOTTOM ? vy : -vy;
  g->h = g->q - r - Y;
  g->hv = g->vq - U;
  g->u = U;
  g->M = s->gravity + s->drag * fabs(g->vq) + Mw;
  g->tolv = 8 * PLATE_EPS * (fabs(g->vq) + fabs(U));
  /* the round-off of the positions, and what the gap moves in a few ulps
     of the clock (a contact closer than that is one now) */
  g->tol = 16 * PLATE_EPS * (fabs(y) + L + r + Y) + 4 * PLATE_EPS * fabs(t) * (fabs(g->vq) + fabs(U));
}

static void gap_at(const dm_sim *s, const body *b, double t0, int side, double r, double t,
                   gap_state *g) {
  double y, vy;
  disk_at(s, b, t0, t, &y, &vy);
  gap_of(s, side, r, t, y, vy, g);
}

/* The rate at which a disk at gap h <= tol must leave the plate to be sure
   to come back above tol (|h''| <= M): sqrt(2 M (tol - h)). */
static inline double rate_to_clear(const gap_state *g) {
  return sqrt(2 * g->M * (g->tol - g->h));
}

/* A disk within tol of the plate (or under it by round-off) is in contact
   unless it leaves fast enough to clear it. */
static inline int in_contact(const gap_state *g) {
  return g->h <= g->tol && g->hv < rate_to_clear(g);
}

/* From local true time t on, when does the disk's flight first come
   down to q = reach, the top of the plate's sweep?  t itself if it is
   within it, NEVER if it never comes. */
static double reach_time(const dm_sim *s, const body *b, double t0, int side, double reach,
                         double t) {
  double y, vy;
  disk_at(s, b, t0, t, &y, &vy);
  double q = side == DM_BOTTOM ? y : s->height - y;
  if (q <= reach) return t;
  double g = s->gravity;
  if (g == 0) {                              /* a line, in t or in the flight variable */
    double uq = side == DM_BOTTOM ? b->vy : -b->vy, qb = side == DM_BOTTOM ? b->y : s->height - b->y;
    return uq < 0 ? drag_time_of(s, b->t + (reach - qb) / uq) : NEVER;
  }
  double dt = side == DM_BOTTOM ? flight_down_to(y, vy, g, reach)
                                : flight_up_to(y, vy, g, s->height - reach);
  return isfinite(dt) ? t + dt : NEVER;
}

/* The first root d > 0 of level-gap + hv d - M d^2 / 2, gap above level:
   the longest step that cannot pass a contact (each form free of
   cancellation). */
static double safe_step(double d, double hv, double M) {
  double root = sqrt(hv * hv + 2 * M * d);
  if (hv > 0) return M > 0 ? (root + hv) / M : NEVER;
  return 2 * d / (root - hv);
}

/* The soonest contact of body b with vibrating side `side`, as a time
   after the body's clock in local units (flight variable under drag), or
   NEVER; `bound` (same units) is the soonest other event of the disk. */
double plate_time(const dm_sim *s, const body *b, int side, double bound) {
  const dm_wall *w = &s->walls[side];
  double r = s->half_diameter[b->species], reach = r + 2 * w->amplitude;
  double t0 = drag_time_of(s, b->t);                      /* the body's clock, true time */
  double t_end = isfinite(bound) ? drag_time_of(s, b->t + bound) : NEVER;
  double t = reach_time(s, b, t0, side, reach, t0);
  if (!(t < t_end)) return NEVER;
  gap_state g;
  for (int step = 0; step < PLATE_STEPS; step++) {
    gap_at(s, b, t0, side, r, t, &g);
    double d;
    if (g.h <= g.tol) {
      if (in_contact(&g)) break;                         /* now */
      /* Leaving fast enough: the soonest it can be back is after it has
         cleared tol, where the bound h + hv d - M d^2 / 2 first reaches it. */
      double c = g.tol - g.h, root = sqrt(fmax(g.hv * g.hv - 2 * g.M * c, 0));
      d = fmax(2 * c / (g.hv + root), nextafter(t, NEVER) - t);   /* at least one tick */
    } else if (g.q > reach + g.tol && g.vq >= 0) {       /* out of its reach, moving away */
      if (side == DM_TOP || s->gravity == 0) return NEVER;
      double back = reach_time(s, b, t0, side, reach, t);   /* gravity brings it down again */
      if (!(back > t)) return NEVER;                     /* (cannot happen) */
      d = back - t;
    } else {
      d = safe_step(g.h, g.hv, g.M);
    }
    if (!(t + d > t)) break;                             /* at the contact to round-off */
    t += d;
    if (!(t < t_end)) return NEVER;
  }
  return fmax(drag_s_of(s, t) - b->t, 0);   /* (under drag s(t(s)) may round below s) */
}

/* A disk meets the plate, standing at the point of impact (velocities
   true): the same numbers as plate_time's first look at it (disk_at at
   the body's own clock is its height and velocity).  Nothing happens
   unless it is in contact (a "look again" leaves it as it is).  Then
   v_q - u' = -e (v_q - u), and at least the rate that clears the plate:
   a disk resting on it, or pressed into it by round-off, is sent off by a
   hop of ~ tol, so that it never sinks (the energy of such a kick, of
   order m M tol, is the plate's work like the rest: the books close). */
void plate_hit(dm_sim *s, body *b, int side, double m) {
  const dm_wall *w = &s->walls[side];
  gap_state g;
  gap_of(s, side, s->half_diameter[b->species], s->clock, b->y, b->vy, &g);
  if (!in_contact(&g)) return;
  /* the TC model: a hit within tc of the disk's last one is elastic */
  int tc_now = s->tc > 0 && s->clock - b->t_last < s->tc;
  b->t_last = s->clock;
  double e = tc_now ? 1 : 1 - w->loss, U = g.u;
  double hv_after = fmax(-e * g.hv, 1.125 * rate_to_clear(&g) + 2 * g.tolv);
  double vq_after = U + hv_after;
  double sign = side == DM_BOTTOM ? 1 : -1, dp = m * (vq_after - g.vq);
  double given = U * dp, lost = 0.5 * m * (g.hv * g.hv - (vq_after - U) * (vq_after - U));
  b->vy = sign * vq_after;
  s->tot.wall_impulse[side][1] -= sign * dp;             /* the side gains what the disk loses */
  s->tot.energy_in += given;
  s->tot.wall_energy[side] += given;
  s->tot.energy_lost += lost;
  s->tot.hits[DM_HIT_LEFT + side]++;
}

/* The phases at local time 0 from the walls' own, at the current base. */
void plate_set_phases(dm_sim *s) {
  for (int side = 0; side < DM_NSIDES; side++) {
    const dm_wall *w = &s->walls[side];
    s->plate_cycles[side] = is_plate(s, side) ? phase_at_base(s, w) : 0;
  }
}

/* Local time 0 moves to local time t (a rebase). */
void plate_shift_phases(dm_sim *s, double t) {
  for (int side = 0; side < DM_NSIDES; side++)
    if (is_plate(s, side))
      s->plate_cycles[side] = cycles_at(s->plate_cycles[side], s->walls[side].frequency, t);
}

/* How far into the box a side's surface can come: 2 A for a plate. */
double plate_reach(const dm_wall w[DM_NSIDES], int side) {
  return w[side].kind == DM_WALL_VIBRATING ? 2 * w[side].amplitude : 0;
}

/* What is wrong with a vibrating wall's parameters, or NULL (that it is
   the bottom or the top is the caller's test). */
const char *plate_invalid(const dm_wall *w) {
  if (!(w->amplitude >= DM_SCALE_MIN && w->amplitude <= DM_SCALE_MAX))
    return "vibrating.amplitude must be a number in [1e-30, 1e+30]";
  if (!(w->frequency >= DM_SCALE_MIN && w->frequency <= DM_SCALE_MAX))
    return "vibrating.frequency must be a number in [1e-30, 1e+30]";
  if (!(fabs(w->phase) <= 1e6)) return "vibrating.phase must be a number of radians in [-1e6, 1e6]";
  if (!(w->loss >= 0 && w->loss <= 1)) return "vibrating.restitution must be a number in [0, 1]";
  if (w->waveform != DM_WAVE_SINE && w->waveform != DM_WAVE_SAWTOOTH)
    return "vibrating.waveform must be \"sine\" or \"sawtooth\"";
  return NULL;
}

/* A separator's free end within a plate's sweep would be struck by it, and
   a disk between the two squeezed: each tip must stand a diameter clear of
   the sweep.  NULL, or what is wrong. */
const char *plate_clear_of_tips(const dm_sim *s, const dm_wall w[DM_NSIDES], const separator *sep,
                                int n) {
  double low = plate_reach(w, DM_BOTTOM), high = plate_reach(w, DM_TOP);
  if (low == 0 && high == 0) return NULL;
  for (int k = 0; k < n; k++) {
    if (sep[k].tip_from && low > 0 && sep[k].y_from < low + s->max_diameter)
      return "a separator's lower end stands within a diameter of the vibrating bottom's "
             "sweep [0, 2 amplitude]";
    if (sep[k].tip_to && high > 0 && sep[k].y_to > s->height - high - s->max_diameter)
      return "a separator's upper end stands within a diameter of the vibrating top's sweep "
             "[L - 2 amplitude, L]";
  }
  if (low + high + 2 * s->max_diameter > s->height)
    return "the plates' sweeps leave less than two diameters of the box";
  return NULL;
}
