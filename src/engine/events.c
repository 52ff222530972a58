/*
** events.c — predicting events and carrying them out: the event loop.
**
** Three kinds of events, each owned by one particle (sim.h):
**   a collision with a neighbour   — stale if the partner's counter moved
**   a wall, face or tip            — never stale: the particle's own path
**   a cell crossing                — never stale, and cheap: only the
**                                    cells that come into the neighbourhood
**                                    are searched, and the collision
**                                    already predicted is kept
** The calendar holds each particle once, keyed by its soonest event.
*/
#include "sim.h"

static inline double plan_key(const plan *p) {
  double t = p->t_coll < p->t_wall ? p->t_coll : p->t_wall;
  return p->t_cross < t ? p->t_cross : t;
}

void ev_schedule(dm_sim *s, int32_t i) { cal_set(&s->cal, i, plan_key(&s->p[i])); }

/* Look for a sooner collision of i with the particles of one cell. */
static void scan_cell(dm_sim *s, int32_t i, int cell) {
  body *bi = &s->b[i];
  plan *pi = &s->p[i];
  double bound = pi->t_coll < pi->t_wall ? pi->t_coll : pi->t_wall;
  for (int32_t j = s->cells.head[cell]; j >= 0; j = s->cells.next[j]) {
    if (j == i) continue;
    double t = coll_pair_time(s, bi, &s->b[j], bound);
    if (t < bound) {
      bound = t;
      pi->t_coll = t;
      pi->partner = j;
      pi->partner_ncoll = s->b[j].ncoll;
    }
  }
}

/* Everything particle i (standing at the current time) will do next. */
void ev_predict(dm_sim *s, int32_t i) {
  body *bi = &s->b[i];
  plan *pi = &s->p[i];
  int wall, dir;
  pi->t_wall = geo_wall_time(s, bi, &wall);
  pi->wall = (int16_t)wall;
  pi->t_cross = cell_exit_time(s, bi, pi->cell, &dir);
  pi->cross = (int16_t)dir;
  pi->t_coll = NEVER;
  pi->partner = -1;
  const cellgrid *g = &s->cells;
  int cx = pi->cell % g->nx, cy = pi->cell / g->nx;
  for (int dy = -1; dy <= 1; dy++)
    for (int dx = -1; dx <= 1; dx++) {
      int c = cell_neighbour(g, cx, cy, dx, dy);
      if (c >= 0) scan_cell(s, i, c);
    }
  ev_schedule(s, i);
}

void ev_predict_all(dm_sim *s) {
  cal_clear(&s->cal);
  for (long i = 0; i < s->n; i++) ev_predict(s, (int32_t)i);
}

/* Bring every particle to the current time (between runs, and at a
   rebase).  Does not change the trajectories, only where they are
   written down. */
void ev_sync_all(dm_sim *s) {
  for (long i = 0; i < s->n; i++) body_move_to(&s->b[i], s->now);
}

/* ** Carrying out events ************************************************ */

/* Particle i leaves its cell: file it in the next one, wrapping around a
   periodic side, and look at the cells that have come into reach. */
static void do_crossing(dm_sim *s, int32_t i) {
  body *b = &s->b[i];
  plan *p = &s->p[i];
  const cellgrid *g = &s->cells;
  body_move_to(b, s->now);
  int cx = p->cell % g->nx, cy = p->cell / g->nx;
  int ddx = 0, ddy = 0;
  switch (p->cross) {
  case CROSS_XP: ddx = 1; if (++cx == g->nx) { cx = 0; b->x -= s->width; } break;
  case CROSS_XM: ddx = -1; if (--cx < 0) { cx = g->nx - 1; b->x += s->width; } break;
  case CROSS_YP: ddy = 1; if (++cy == g->ny) { cy = 0; b->y -= s->height; } break;
  default: ddy = -1; if (--cy < 0) { cy = g->ny - 1; b->y += s->height; } break;
  }
  cell_unlink(s, i);
  cell_insert(s, i, cy * g->nx + cx);
  s->tot.cell_crossings++;
  /* The newly adjacent row or column: one step further the way it went. */
  for (int k = -1; k <= 1; k++) {
    int c = ddx ? cell_neighbour(g, cx, cy, ddx, k) : cell_neighbour(g, cx, cy, k, ddy);
    if (c >= 0) scan_cell(s, i, c);
  }
  int dir;
  p->t_cross = cell_exit_time(s, b, p->cell, &dir);
  p->cross = (int16_t)dir;
  ev_schedule(s, i);
}

static void do_wall(dm_sim *s, int32_t i) {
  body_move_to(&s->b[i], s->now);
  geo_wall_hit(s, i, s->p[i].wall);
  ev_predict(s, i);
}

static void do_collision(dm_sim *s, int32_t i) {
  plan *p = &s->p[i];
  int32_t j = p->partner;
  body_move_to(&s->b[i], s->now);
  if (s->b[j].ncoll != p->partner_ncoll) {     /* the partner has moved on */
    s->tot.stale++;
    ev_predict(s, i);
    return;
  }
  body_move_to(&s->b[j], s->now);
  coll_pair(s, i, j);
  ev_predict(s, i);
  ev_predict(s, j);
}

/* Advance the clock to local time t, integrating the kinetic tensor
   exactly: it is constant between events. */
static inline void advance_to(dm_sim *s, double t) {
  double dt = t - s->now;
  s->tot.kinetic_integral[0][0] += s->kin[0][0] * dt;
  s->tot.kinetic_integral[0][1] += s->kin[0][1] * dt;
  s->tot.kinetic_integral[1][1] += s->kin[1][1] * dt;
  s->tot.kinetic_integral[1][0] = s->tot.kinetic_integral[0][1];
  s->now = t;
  s->tot.time = s->base + t;
}

/* Bring the local clock back to zero: every particle to now, every time
   shifted by the same amount, the calendar rebuilt, and the kinetic tensor
   recomputed to shed accumulated round-off. */
static void rebase(dm_sim *s) {
  double shift = s->now;
  ev_sync_all(s);
  cal_clear(&s->cal);
  for (long i = 0; i < s->n; i++) {
    s->b[i].t = 0;
    s->p[i].t_coll -= shift;
    s->p[i].t_wall -= shift;
    s->p[i].t_cross -= shift;
    s->t_last[i] -= shift;
    ev_schedule(s, (int32_t)i);
  }
  s->base += shift;
  s->now = 0;
  s->tot.time = s->base;
  kin_recompute(s);
  s->events_since_rebase = 0;
}

/* One event: the soonest of the calendar. */
static void do_next_event(dm_sim *s) {
  int32_t i = cal_top(&s->cal);
  const plan *p = &s->p[i];
  advance_to(s, cal_top_key(&s->cal));
  s->tot.events++;
  if (p->t_cross <= p->t_coll && p->t_cross <= p->t_wall) do_crossing(s, i);
  else if (p->t_wall <= p->t_coll) do_wall(s, i);
  else do_collision(s, i);
}

/* ** The run ************************************************************* */

void dm_set_collapse_guard(dm_sim *s, uint64_t events, double min_fraction) {
  s->guard_events = events;
  s->guard_time = min_fraction;
}

/* The time scale against which a stalled clock is judged: the time a disk
   at the rms speed takes to cross its own diameter. */
static double crossing_time(const dm_sim *s) {
  double mass = 0;
  for (long i = 0; i < s->n; i++) mass += body_mass(s, i);
  double e = s->kin[0][0] + s->kin[1][1];
  return e > 0 ? s->max_diameter / sqrt(e / mass) : NEVER;
}

/* Called every guard window: has the clock stalled, or (when the run waits
   for collisions) have collisions stopped? */
static dm_status check_guard(dm_sim *s, const dm_limits *lim, uint64_t coll_at_window) {
  double advanced = s->tot.time - s->guard_start;
  double scale = crossing_time(s);
  if (isfinite(scale) && advanced < s->guard_time * scale)
    return sim_fail(s, DM_ECOLLAPSE,
                    "inelastic collapse: %llu events advanced the time by only %.3g "
                    "(at t = %.6g); raise the restitution, lower the density, or use "
                    "the TC model (tc = a small time, e.g. 1e-3 of the collision time)",
                    (unsigned long long)s->guard_events, advanced, s->tot.time);
  if (lim->collisions && s->tot.collisions == coll_at_window)
    return sim_fail(s, DM_EINVAL,
                    "no collision in the last %llu events, so %llu collisions will not be "
                    "reached; run for a time instead",
                    (unsigned long long)s->guard_events, (unsigned long long)lim->collisions);
  s->guard_start = s->tot.time;
  return DM_OK;
}

dm_status dm_run(dm_sim *s, const dm_limits *lim) {
  double t_end = lim->time > 0 ? lim->time : NEVER;
  if (!lim->collisions && !lim->events && !isfinite(t_end))
    return sim_fail(s, DM_EINVAL, "a run needs a limit: collisions, events or time");
  uint64_t coll_at_window = s->tot.collisions;
  s->guard_count = 0;
  s->guard_start = s->tot.time;
  for (;;) {
    if (lim->collisions && s->tot.collisions >= lim->collisions) return DM_OK;
    if (lim->events && s->tot.events >= lim->events) return DM_OK;
    double next = s->base + cal_top_key(&s->cal);
    if (next > t_end) {                      /* t_end is finite here */
      advance_to(s, t_end - s->base);
      return DM_OK;
    }
    if (!isfinite(next))
      return sim_fail(s, DM_EINVAL, "no event will ever happen: every particle is at rest");
    do_next_event(s);
    if (++s->events_since_rebase >= s->rebase_every) rebase(s);
    if ((s->tot.events & 4095) == 0 && lim->interrupt && *lim->interrupt)
      return sim_fail(s, DM_EINTERRUPTED, "interrupted");
    if (s->guard_events && ++s->guard_count >= s->guard_events) {
      dm_status st = check_guard(s, lim, coll_at_window);
      if (st != DM_OK) return st;
      s->guard_count = 0;
      coll_at_window = s->tot.collisions;
    }
  }
}
