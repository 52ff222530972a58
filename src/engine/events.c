/* SPDX-License-Identifier: GPL-3.0-or-later */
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
**
** When.  With r = r_b - r_a and v = v_b - v_a at a common time, the disks
** touch when |r + v t| = d, d the sum of the radii:
**     v.v t^2 + 2 (r.v) t + (r.r - d^2) = 0.
** Only approaching pairs (r.v < 0) can meet; the sooner root is taken in
** the form c / (-b + sqrt(b^2 - v.v c)), which loses no digits when the
** disks are close.  A pair found touching or overlapping by round-off
** while approaching collides at once, so overlaps never grow.
**
*/
#include <stdlib.h>
#include "sim.h"
#include "util/budget.h"

/* Is the contact of a and b, dt after a's clock, through a separator? */
int ev_blocked(const dm_sim *s, const body *a, const body *b, double sx, double sy, double dt) {
  double g = s->gravity, tb = a->t + dt - b->t;
  return geo_blocks_contact(s, a->x + a->vx * dt, fly_y(a, dt, g), b->x + sx + b->vx * tb,
                            fly_y(b, tb, g) + sy);
}

/* The cells a search visits, and the shift that brings each one's
   particles next to the prober across a periodic side. */
static inline void cells_add(cell_set *c, const cellgrid *g, int cx, int cy, int dx, int dy) {
  double sx, sy;
  int k = cell_neighbour_shift(g, cx, cy, dx, dy, &sx, &sy);
  if (k < 0) return;
  c->cell[c->n] = k;
  c->sx[c->n] = sx;
  c->sy[c->n] = sy;
  c->n++;
  c->shifted |= sx != 0 || sy != 0;
}

/* Is cell (cx, cy) away from the sides of the box (no neighbour wraps)? */
static inline int interior(const cellgrid *g, int cx, int cy) {
  return (unsigned)(cx - 1) < (unsigned)(g->nx - 2) && (unsigned)(cy - 1) < (unsigned)(g->ny - 2);
}

/* The nine cells around (cx, cy), itself included, row by row.  Away from
   the sides of the box they are a plain 3 x 3 block with no shifts. */
static void neighbourhood(const cellgrid *g, int cx, int cy, cell_set *cs) {
  cs->shifted = 0;
  if (interior(g, cx, cy)) {
    cs->form = CELLS_BLOCK;
    cs->n = 9;
    cs->cell[0] = (cy - 1) * g->nx + cx - 1;
    cs->stride = g->nx;
    return;
  }
  cs->form = CELLS_LISTED;
  cs->n = 0;
  for (int dy = -1; dy <= 1; dy++)
    for (int dx = -1; dx <= 1; dx++) cells_add(cs, g, cx, cy, dx, dy);
}

/* The three cells that come into reach when a particle moves from its
   cell into (cx, cy) one step along (ddx, ddy): the row or column one step
   further the way it went. */
static void new_neighbours(const cellgrid *g, int cx, int cy, int ddx, int ddy, cell_set *cs) {
  cs->shifted = 0;
  if (interior(g, cx, cy)) {
    int nx = g->nx, far = (cy + ddy) * nx + cx + ddx;
    cs->form = CELLS_LINE;
    cs->n = 3;
    cs->stride = ddx ? nx : 1;
    cs->cell[0] = far - cs->stride;
    return;
  }
  cs->form = CELLS_LISTED;
  cs->n = 0;
  for (int k = -1; k <= 1; k++) {
    if (ddx) cells_add(cs, g, cx, cy, ddx, k);
    else cells_add(cs, g, cx, cy, k, ddy);
  }
}

/* A probe for i's search, bounded by the soonest event it already has
   (a collision or a wall: a crossing does not end the search, since the
   partners it finds stay partners beyond it).  Its position and velocity
   are brought from its own lane, as the search brings every candidate's
   (search.c), by the same operations: the two of a pair are reckoned
   alike, and i's own lane is exactly where i is, never a partner. */
static inline probe probe_start(const dm_sim *s, int32_t i) {
  const body *bi = &s->b[i];
  const plan *pi = &s->p[i];
  const chunk *c = &s->cells.chunks[slot_chunk(bi->slot)];
  int l = slot_lane(bi->slot);
  double t0 = bi->t, g = s->gravity, half_gt = 0.5 * g * t0, gt = g * t0;
  double ay = g == 0 ? c->y[l] + c->vy[l] * t0 : c->y[l] + (c->vy[l] - half_gt) * t0;
  double avy = g == 0 ? c->vy[l] : c->vy[l] - gt;
  probe pr = {c->x[l] + c->vx[l] * t0, ay, c->vx[l], avy, t0, s->half_diameter[bi->species],
              half_gt, gt, (pi->t_coll < pi->t_wall ? pi->t_coll : pi->t_wall) - t0, i, -1};
  return pr;
}

/* Is the partner a search found, in one of its cells, met through a
   separator?  (Each cell appears once in a set: the grid has at least
   three cells along a periodic side.) */
static int found_blocked(const dm_sim *s, const probe *pr, const cell_set *cs) {
  if (!cs->shifted)                          /* no cell of the set is shifted */
    return ev_blocked(s, &s->b[pr->self], &s->b[pr->best], 0, 0, pr->bound);
  int cell = plan_cell(&s->cells, &s->p[pr->best]);   /* a shifted set is a listed one */
  for (int k = 0; k < cs->n; k++)
    if (cs->cell[k] == cell)
      return ev_blocked(s, &s->b[pr->self], &s->b[pr->best], cs->sx[k], cs->sy[k], pr->bound);
  return 0;
}

/* Look for a sooner collision of i with the particles of a set of cells
   (i stands at its clock), keeping the one it already has if sooner.  The
   running-minimum search finds the soonest contact of all; a separator
   between the two (rare: the pair must straddle it) sends the search
   again through the path that refuses such contacts one by one. */
static void scan_cells(dm_sim *s, int32_t i, const cell_set *cs) {
  probe pr = probe_start(s, i);
  (s->gravity == 0 ? search_flat_least : search_falling_least)(s, &pr, cs);
  if (pr.best >= 0 && s->nsep > 0 && found_blocked(s, &pr, cs)) {
    pr = probe_start(s, i);
    (s->gravity == 0 ? search_flat : search_falling)(s, &pr, cs);
  }
  if (pr.best >= 0) {
    plan *pi = &s->p[i];
    pi->t_coll = pr.t0 + pr.bound;
    pi->partner = pr.best;
    pi->partner_ncoll = s->b[pr.best].ncoll;
  }
}

/* i's search over the nine cells around its own (cx, cy). */
static void scan_neighbourhood(dm_sim *s, int32_t i, int cx, int cy) {
  cell_set cs;
  neighbourhood(&s->cells, cx, cy, &cs);
  scan_cells(s, i, &cs);
}

/* The same over the three cells that come into reach when i moves into
   (cx, cy) one step along (ddx, ddy). */
static void scan_new_neighbours(dm_sim *s, int32_t i, int cx, int cy, int ddx, int ddy) {
  cell_set cs;
  new_neighbours(&s->cells, cx, cy, ddx, ddy, &cs);
  scan_cells(s, i, &cs);
}

static inline double plan_key(const plan *p) {
  double t = p->t_coll < p->t_wall ? p->t_coll : p->t_wall;
  return p->t_cross < t ? p->t_cross : t;
}

void ev_schedule(dm_sim *s, int32_t i) { cal_set(&s->cal, i, plan_key(&s->p[i])); }

/* The next single-particle event that changes no velocity: leaving the
   cell, or going through a gate into the next compartment. */
static void next_crossing(dm_sim *s, int32_t i) {
  const body *b = &s->b[i];
  plan *p = &s->p[i];
  int dir, to;
  p->t_cross = cell_exit_time(s, b, p->cx, p->cy, &dir);
  p->cross = (int8_t)dir;
  if (s->ngates && s->gate_col[p->cx]) {
    double tg = gate_time(s, b, p->comp, &to);
    if (tg < p->t_cross) {
      p->t_cross = tg;
      p->cross = CROSS_GATE;
    }
  }
}

/* Particle i's wall, searched only where it can meet one before it
   leaves its cell: in a cell that is not walled (cellgrid.walled) it has
   none yet, and finds it on entering a walled one (do_crossing). */
static void plan_wall(dm_sim *s, int32_t i) {
  plan *pi = &s->p[i];
  int wall = WALL_NONE;
  pi->t_wall = cell_walled(&s->cells, pi->cx, pi->cy) ? geo_wall_time(s, &s->b[i], &wall) : NEVER;
  pi->wall = (int16_t)wall;
}

/* Particle i's events that involve no other particle, from scratch: its
   wall and its crossing; no collision yet. */
static void plan_alone(dm_sim *s, int32_t i) {
  plan *pi = &s->p[i];
  plan_wall(s, i);
  next_crossing(s, i);
  pi->t_coll = NEVER;
  pi->partner = -1;
}

/* Everything particle i (standing at the current time) will do next. */
static void predict_plan(dm_sim *s, int32_t i) {
  plan *pi = &s->p[i];
  plan_alone(s, i);
  scan_neighbourhood(s, i, pi->cx, pi->cy);
}

void ev_predict(dm_sim *s, int32_t i) {
  predict_plan(s, i);
  ev_schedule(s, i);
}

/* ** Checking plans that come from outside (a checkpoint) ***************
** The event loop trusts every plan: a crossing, a wall or a collision
** carried out at the wrong time or in the wrong direction files a disk
** in a cell it is not in, reflects it where there is no wall, or lets it
** through another disk.  A loaded state's plans are therefore checked
** against a fresh prediction of each particle, made from where it stands
** now.  With "full" the sooner of a plan's collision and wall (the events
** after which a particle predicts everything again), a plan holds if
**   - its wall, when it comes before its collision, is the fresh one: the
**     same wall at the same time (full <= the fresh wall in any case);
**   - its crossing, when it comes first, is the fresh one: the same side
**     (or gate) at the same time;
**   - its collision, when it comes before its wall and the partner has not
**     changed velocity since, brings the two into contact;
**   - no collision of the fresh search comes before both partners' full.
** Saved times were reckoned from where a particle stood, fresh ones from
** where it stands, so they agree to round-off only: SLACK of the time
** ahead, and of a diameter for a contact. */
#define SLACK 1e-9

static inline double full_of(const plan *p) { return p->t_coll < p->t_wall ? p->t_coll : p->t_wall; }

/* How far apart a saved and a fresh time of one path may be: SLACK of the
   time ahead, or the time in which the disk moves SLACK of the box: a
   slow disk's times carry the round-off of its position divided by its
   speed, which can be far more than SLACK of the time ahead.  The disk
   moves by at most v dt + g dt^2 / 2 in dt, so by e = SLACK (L_x + L_y)
   in dt = 2 e / (v + sqrt(v^2 + 2 g e)). */
typedef struct {
  double speed, g, reach;   /* the disk's speed now, gravity, SLACK (L_x + L_y) */
} path_slack;

static double slack_of(const path_slack *ps, double fresh, double now) {
  double by_time = SLACK * (fabs(fresh) + fabs(fresh - now));
  double v = ps->speed, e = ps->reach, q = v + sqrt(v * v + 2 * ps->g * e);
  double by_place = q > 0 ? 2 * e / q : INFINITY;
  return by_time > by_place ? by_time : by_place;
}

static int same_time(double saved, double fresh, double now, const path_slack *ps) {
  if (!isfinite(fresh) || !isfinite(saved)) return saved == fresh;
  return fabs(saved - fresh) <= slack_of(ps, fresh, now);
}

static int later_than(double saved, double fresh, double now, const path_slack *ps) {
  return isfinite(fresh) && saved > fresh + slack_of(ps, fresh, now);
}

/* Where q stands from a at (local) time t, the minimum image, and the
   distance at which the two touch. */
static double separation_at(const dm_sim *s, const body *a, const body *q, double t, double *rx,
                            double *ry) {
  double g = s->gravity;
  *rx = q->x + q->vx * (t - q->t) - (a->x + a->vx * (t - a->t));
  *ry = fly_y(q, t - q->t, g) - fly_y(a, t - a->t, g);
  geo_min_image(s, rx, ry);
  return sqrt(s->contact2[a->species * s->nspecies + q->species]);
}

/* Does i's predicted collision, unless stale, bring it into contact? */
static int collision_holds(const dm_sim *s, long i, const plan *p) {
  const body *a = &s->b[i], *q = &s->b[p->partner];
  if (q->ncoll != p->partner_ncoll) return 1;  /* stale: it only predicts again */
  double rx, ry, d = separation_at(s, a, q, p->t_coll, &rx, &ry);
  return fabs(sqrt(rx * rx + ry * ry) - d) <= 1e6 * SLACK * d;
}

/* A collision of i and j at t that neither will look at before `until`:
   how deep do they go into each other meanwhile?  Too deep if more than
   SLACK of a diameter — a pair that touches and approaches only by
   round-off (as in a collapsing cluster) goes no deeper than round-off,
   which the engine allows, since it collides such pairs whenever it
   meets them. */
static int too_deep(const dm_sim *s, long i, int32_t j, double t, double until) {
  if (!(until > t)) return 0;
  const body *a = &s->b[i], *q = &s->b[j];
  double g = s->gravity, rx, ry, d = separation_at(s, a, q, t, &rx, &ry);
  double r = sqrt(rx * rx + ry * ry);
  if (!(r > 0)) return 0;
  /* under gravity both fall alike: the relative velocity is constant */
  double closing = -((q->vx - a->vx) * rx + (fly_vy(q, t - q->t, g) - fly_vy(a, t - a->t, g)) * ry) / r;
  if (!(closing > 0)) return 0;
  return closing * (until - t) > SLACK * d;
}

/* Is particle i's plan one the engine could have made? */
static int plan_holds(dm_sim *s, long i) {
  body held = s->b[i];
  plan saved = s->p[i];
  body_move_to(&s->b[i], s->now, s->gravity);     /* on a copy: put back below */
  predict_plan(s, (int32_t)i);
  plan fresh = s->p[i];
  /* Away from the walls (a cell not walled) a plan has no wall, or the
     one it found before it left a walled cell (do_crossing keeps it), or,
     from a build that searched every wall everywhere, its wall: the true
     one, searched here. */
  if (!cell_walled(&s->cells, fresh.cx, fresh.cy) && isfinite(saved.t_wall)) {
    int wall;
    fresh.t_wall = geo_wall_time(s, &s->b[i], &wall);
    fresh.wall = (int16_t)wall;
  }
  const body *m = &s->b[i];
  path_slack ps = {sqrt(m->vx * m->vx + m->vy * m->vy), s->gravity, SLACK * (s->width + s->height)};
  s->b[i] = held;
  s->p[i] = saved;
  double now = s->now, full = full_of(&saved);
  if (later_than(full, fresh.t_wall, now, &ps)) return 0;
  if (saved.t_wall <= saved.t_coll && isfinite(saved.t_wall) &&
      !(same_time(saved.t_wall, fresh.t_wall, now, &ps) && saved.wall == fresh.wall))
    return 0;
  /* (a gate on a cell's side is met at the time of the side, and which of
     the two comes first is round-off: either is carried out, then the
     other at once) */
  if (saved.t_cross <= full &&
      !(same_time(saved.t_cross, fresh.t_cross, now, &ps) &&
        (saved.cross == fresh.cross || saved.cross == CROSS_GATE || fresh.cross == CROSS_GATE)))
    return 0;
  if (saved.t_coll < saved.t_wall && isfinite(saved.t_coll) && !collision_holds(s, i, &saved))
    return 0;
  if (fresh.partner >= 0 && fresh.t_coll < NEVER) {
    double other = full_of(&s->p[fresh.partner]);
    if (too_deep(s, i, fresh.partner, fresh.t_coll, full < other ? full : other)) return 0;
  }
  return 1;
}

long ev_first_bad_plan(dm_sim *s) {
  for (long i = 0; i < s->n; i++)
    if (!plan_holds(s, i)) return i;
  return -1;
}

/* File every particle's plan in a calendar sized for the spread of the
   events ahead.  Fails (-1) only if the calendar must grow and cannot. */
int ev_schedule_all(dm_sim *s) {
  double sum = 0;
  long finite = 0;
  for (long i = 0; i < s->n; i++) {
    double k = plan_key(&s->p[i]);
    if (isfinite(k)) {
      sum += k - s->now;
      finite++;
    }
  }
  if (cal_rebuild(&s->cal, s->n, finite ? sum / (double)finite : 0)) return -1;
  for (long i = 0; i < s->n; i++) ev_schedule(s, (int32_t)i);
  return 0;
}

int ev_predict_all(dm_sim *s) {
  cell_sync_all(s);
  for (long i = 0; i < s->n; i++) predict_plan(s, (int32_t)i);
  return ev_schedule_all(s);
}

/* Bring every particle to the current time (between runs, and at a
   rebase).  Does not change the trajectories, only where they are
   written down. */
void ev_sync_all(dm_sim *s) {
  for (long i = 0; i < s->n; i++) body_move_to(&s->b[i], s->now, s->gravity);
  cell_sync_all(s);
}

/* ** Carrying out events ************************************************ */

/* Particle i leaves its cell: file it in the next one, wrapping around a
   periodic side, and look at the cells that have come into reach. */
static void do_crossing(dm_sim *s, int32_t i) {
  body *b = &s->b[i];
  plan *p = &s->p[i];
  const cellgrid *g = &s->cells;
  body_move_to(b, s->now, s->gravity);
  int cx = p->cx, cy = p->cy;
  int ddx = 0, ddy = 0;
  double wrap_x = 0, wrap_y = 0;
  switch (p->cross) {
  case CROSS_XP: ddx = 1; if (++cx == g->nx) { cx = 0; wrap_x = -s->width; } break;
  case CROSS_XM: ddx = -1; if (--cx < 0) { cx = g->nx - 1; wrap_x = s->width; } break;
  case CROSS_YP: ddy = 1; if (++cy == g->ny) { cy = 0; wrap_y = -s->height; } break;
  default: ddy = -1; if (--cy < 0) { cy = g->ny - 1; wrap_y = s->height; } break;
  }
  if (cell_room(s, cx, cy)) {                /* no memory for the cell: stop the run */
    s->out_of_memory = 1;                    /* (nothing changed: the event comes again) */
    return;
  }
  if (wrap_x != 0) b->x += wrap_x;
  if (wrap_y != 0) b->y += wrap_y;
  cell_move(s, i, cx, cy);
  /* A disk with no wall ahead entering a walled cell looks for one: in a
     cell that is not walled its wall was not searched (plan_wall).  One
     that has a wall ahead keeps it: it was searched on this path. */
  if (p->t_wall == NEVER && cell_walled(g, cx, cy)) {
    plan_wall(s, i);
  } else if (s->nsep > 0 && ddx != 0 && (cx == 0 || cx == g->nx - 1) && g->periodic_x) {
    /* Round a periodic side, the separators are met anew: their images
       were reckoned from where it stood. */
    int wall;
    double tw = geo_wall_time(s, b, &wall);
    if (tw < p->t_wall) {
      p->t_wall = tw;
      p->wall = (int16_t)wall;
    }
  }
  s->tot.cell_crossings++;
  scan_new_neighbours(s, i, cx, cy, ddx, ddy);
  next_crossing(s, i);
  ev_schedule(s, i);
}

/* A rule that changes velocities works on the true ones: under drag the
   bodies keep their lines' (sim.h, "Plate friction"), made true before
   the rule and brought back after it. */
static inline void make_true(dm_sim *s, int32_t i) {
  if (s->drag > 0) drag_make_true(&s->b[i], drag_factor(s));
}
static inline void make_line(dm_sim *s, int32_t i) {
  if (s->drag > 0) drag_make_line(&s->b[i], drag_factor(s));
}

static void do_gate(dm_sim *s, int32_t i) {
  body_move_to(&s->b[i], s->now, s->gravity);
  cell_sync(s, i);
  make_true(s, i);                           /* the shares take true velocities */
  gate_cross(s, i);
  make_line(s, i);
  next_crossing(s, i);
  ev_schedule(s, i);
}

static void do_wall(dm_sim *s, int32_t i) {
  body_move_to(&s->b[i], s->now, s->gravity);
  make_true(s, i);
  geo_wall_hit(s, i, s->p[i].wall);
  make_line(s, i);
  cell_sync(s, i);
  ev_predict(s, i);
}

static void do_collision(dm_sim *s, int32_t i) {
  plan *p = &s->p[i];
  int32_t j = p->partner;
  body_move_to(&s->b[i], s->now, s->gravity);
  if (s->b[j].ncoll != p->partner_ncoll) {     /* the partner has moved on */
    s->tot.stale++;
    cell_sync(s, i);
    ev_predict(s, i);
    return;
  }
  body_move_to(&s->b[j], s->now, s->gravity);
  make_true(s, i);
  make_true(s, j);
  coll_pair(s, i, j);
  make_line(s, i);
  make_line(s, j);
  cell_sync(s, i);
  cell_sync(s, j);
  ev_predict(s, i);
  ev_predict(s, j);
}

/* Advance the clock to local time t, integrating the kinetic tensor
   exactly.  Without gravity it is constant between events.  Under gravity
   K_xy(t) = K_xy - g P_x t and K_yy(t) = K_yy - 2 g P_y t + g^2 M t^2,
   with P the total momentum and M the total mass, so the integral is
   still exact, and K and P are carried forward with the clock. */
static void advance_dragged(dm_sim *s, double t);
static inline void advance_to(dm_sim *s, double t) {
  if (s->drag > 0) {
    advance_dragged(s, t);
    return;
  }
  double dt = t - s->now, g = s->gravity;
  double (*I)[2] = s->tot.kinetic_integral;
  if (g == 0) {
    I[0][0] += s->kin[0][0] * dt;
    I[0][1] += s->kin[0][1] * dt;
    I[1][1] += s->kin[1][1] * dt;
  } else {
    double px = s->mom[0], py = s->mom[1], m = s->mass;
    I[0][0] += s->kin[0][0] * dt;
    I[0][1] += (s->kin[0][1] - 0.5 * g * px * dt) * dt;
    I[1][1] += (s->kin[1][1] - g * py * dt + g * g * m * dt * dt / 3) * dt;
    s->kin[0][1] -= g * px * dt;
    s->kin[1][0] = s->kin[0][1];
    s->kin[1][1] += (-2 * g * py + g * g * m * dt) * dt;
    s->mom[1] -= g * m * dt;
  }
  I[1][0] = I[0][1];
  s->now = t;
  s->clock = t;
  s->tot.time = s->base + t;
}

/* The same under drag (no gravity with it), from flight variable s1 = now
   to s2 = t.  Every velocity decays by r = f2 / f1 (f = 1 - gamma s, linear
   in s), so K(s) = K1 (f / f1)^2 and, with dt = ds / f, the integral over
   the time is K1 / f1^2 times the integral of f ds, exactly
   K1 (s2 - s1) (f1 + f2) / (2 f1^2); the drag takes (1 - r^2) of the
   kinetic energy (totals.energy_drag). */
#if defined(__GNUC__)
__attribute__((noinline))   /* out of the loop that runs without drag */
#endif
static void advance_dragged(dm_sim *s, double t) {
  double w, r = drag_step(s->drag, s->now, t, &w);
  double (*I)[2] = s->tot.kinetic_integral;
  I[0][0] += s->kin[0][0] * w;
  I[0][1] += s->kin[0][1] * w;
  I[1][1] += s->kin[1][1] * w;
  I[1][0] = I[0][1];
  s->tot.energy_drag += 0.5 * (s->kin[0][0] + s->kin[1][1]) * (1 - r * r);
  for (int a = 0; a < 2; a++) {
    for (int b = 0; b < 2; b++) s->kin[a][b] *= r * r;
    s->mom[a] *= r;
  }
  s->now = t;
  s->clock = drag_time_of(s, t);
  s->tot.time = s->base + s->clock;
}

/* At a rebase every particle stands at the same time: the moment to move
   to a grid that fits where the gas has gathered better (cell_better_grid),
   and to predict every particle anew in it.  Out of memory, the old grid
   serves on (it is only slower). */
static void regrid_if_it_pays(dm_sim *s) {
  int nx, ny;
  if (!cell_better_grid(s, &nx, &ny)) return;
  unsigned char *col = gates_columns_for(s, nx);
  if (!col) return;
  if (cell_resize(s, nx, ny)) {
    util_free(col);
    return;
  }
  util_free(s->gate_col);
  s->gate_col = col;
  for (long i = 0; i < s->n; i++) predict_plan(s, (int32_t)i);
}

/* Local time 0 moved to the present: every particle brought there, its
   clock and its plan's times shifted, the base taken up.  Under drag the
   flight variable starts again from 0 at the present s_r: from there
   s' = (s - s_r) / f_r (f_r = 1 - gamma s_r), a linear map, so every
   straight line stays one and every prediction holds; the lines'
   velocities become u f_r, the true ones (f is 1 again at s' = 0), and
   the TC model's times, local times, shift by the time t(s_r).  Without
   drag f_r is exactly 1 and the map a plain shift (the division and the
   product by 1 change no bit).  A rebase comes before f falls below
   DRAG_REBASE, so that u never outgrows v by more than a factor of two
   (the lanes' positions at s = 0, x - u s, keep their digits). */
#define DRAG_REBASE 0.5
static void restart_clock(dm_sim *s) {
  double shift = s->now, f = drag_velocity_factor(s);
  shares_rebase(s);
  ev_sync_all(s);
  for (long i = 0; i < s->n; i++) {
    body *b = &s->b[i];
    plan *p = &s->p[i];
    b->t = 0;
    drag_make_true(b, f);
    p->t_coll = (p->t_coll - shift) / f;
    p->t_wall = (p->t_wall - shift) / f;
    p->t_cross = (p->t_cross - shift) / f;
    b->t_last -= s->clock;
  }
  plate_shift_phases(s, s->clock);
  s->base += s->clock;
  s->now = 0;
  s->clock = 0;
  s->tot.time = s->base;
}

/* Local time 0 moved to the present, between runs (a new drag: the
   flight variable then starts from the true velocities); the plans are
   predicted anew by the caller. */
void ev_restart_clock(dm_sim *s) {
  restart_clock(s);
  kin_recompute(s);
}

/* From this many particles on, the records outgrow the caches, and a
   rebase sorts them again along the cells (order.c). */
#define ORDER_FROM 65536

/* Bring the local clock back to zero: every particle to now, every time
   shifted by the same amount, the grid fitted again to the gas, the
   particles of a large system sorted again in memory, the calendar
   rebuilt, and the kinetic tensor recomputed to shed accumulated
   round-off.  Kept out of the event loop (it runs once in 32 N + 1024
   events): inlined, it costs the loop a few per cent in registers. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void rebase(dm_sim *s) {
  restart_clock(s);
  cell_sync_all(s);
  regrid_if_it_pays(s);
  if (s->n >= (s->order_from > 0 ? s->order_from : ORDER_FROM) && order_particles(s) == 0)
    cell_refile(s);                          /* the chunks in the new order too */
  ev_schedule_all(s);                        /* same n: the buckets do not grow */
  s->tot.time = s->base;
  kin_recompute(s);
  s->events_since_rebase = 0;
}

/* One event: particle i's, the soonest of the calendar, at local time t. */
static void do_event(dm_sim *s, int32_t i, double t) {
  const plan *p = &s->p[i];
  advance_to(s, t);
  s->tot.events++;
  if (p->t_cross <= p->t_coll && p->t_cross <= p->t_wall)
    p->cross == CROSS_GATE ? do_gate(s, i) : do_crossing(s, i);
  else if (p->t_wall <= p->t_coll) do_wall(s, i);
  else do_collision(s, i);
}

/* ** The run ************************************************************* */

/* Start a new window at the present time. */
static void guard_restart(dm_sim *s) {
  s->guard.count = 0;
  s->guard.start = s->tot.time;
  s->guard.collisions = s->tot.collisions;
}

void guard_size(dm_sim *s) {
  if (s->guard.automatic)
    s->guard.window = DM_GUARD_PER_PARTICLE * (uint64_t)s->n + DM_GUARD_BASE;
}

void dm_set_collapse_guard(dm_sim *s, uint64_t events, double min_fraction) {
  s->guard.automatic = events == DM_GUARD_AUTO;
  s->guard.window = events;
  s->guard.min_fraction = min_fraction > 0 ? min_fraction : DM_GUARD_FRACTION;
  guard_size(s);
  guard_restart(s);
}

/* The time scale against which a stalled clock is judged (demon.h). */
double dm_crossing_time(const dm_sim *s) {
  double mass = 0;
  for (long i = 0; i < s->n; i++) mass += body_mass(s, i);
  double e = s->kin[0][0] + s->kin[1][1];
  return e > 0 ? s->max_diameter / sqrt(e / mass) : 0;
}

/* At the end of each window: has the clock stalled, or (when the run
   waits for collisions) have collisions stopped?  Either way a new window
   begins, so that a run that goes on after the error (with the TC model
   turned on, say) is judged afresh. */
static dm_status check_guard(dm_sim *s, const dm_limits *lim) {
  double advanced = s->tot.time - s->guard.start;
  double scale = dm_crossing_time(s);
  uint64_t window = s->guard.window, coll_at_start = s->guard.collisions;
  guard_restart(s);
  if (scale > 0 && advanced < s->guard.min_fraction * scale)
    return sim_fail(s, DM_ECOLLAPSE,
                    "inelastic collapse: %llu events advanced the time by only %.3g "
                    "(at t = %.6g); raise the restitution, lower the density, or use "
                    "the TC model (tc = a small time, e.g. 1e-3 of the collision time)",
                    (unsigned long long)window, advanced, s->tot.time);
  if (lim->collisions && s->tot.collisions == coll_at_start)
    return sim_fail(s, DM_EINVAL,
                    "no collision in the last %llu events, so %llu collisions will not be "
                    "reached; run for a time instead",
                    (unsigned long long)window, (unsigned long long)lim->collisions);
  return DM_OK;
}

/* How many events the loop may carry out before it must look at anything
   but the calendar: a rebase, the interrupt flag (every 4096 events), the
   end of a collapse-guard window, the event limit.  Counted once, so that
   an event costs the loop one test of the collision limit and one of the
   time. */
static uint64_t events_to_next_check(const dm_sim *s, const dm_limits *lim) {
  uint64_t n = s->events_since_rebase < s->rebase_every
                   ? s->rebase_every - s->events_since_rebase : 0;
  if (lim->interrupt) {
    uint64_t to_flag = 4096 - (s->tot.events & 4095);
    if (to_flag < n) n = to_flag;
  }
  if (s->guard.window) {
    uint64_t to_window = s->guard.count < s->guard.window ? s->guard.window - s->guard.count : 0;
    if (to_window < n) n = to_window;
  }
  if (lim->events && lim->events - s->tot.events < n) n = lim->events - s->tot.events;
  return n;
}

/* From this many particles on, the records of the next events are
   rarely in any cache (a large system's 64-byte body and plan per
   particle outgrow the last level from about 10^5). */
#define PREFETCH_FROM 65536

/* While this event (particle i's) is carried out, ask the memory for the
   records it and the next one will read: its partner's, and those of the
   entry most likely to come next (the next in i's bucket, or the first
   of the next bucket).  A hint: it changes nothing but the speed. */
#if defined(__GNUC__)
__attribute__((noinline))   /* out of the small system's loop */
#endif
static void prefetch_around(const dm_sim *s, int32_t i) {
  const calendar *c = &s->cal;
  const plan *p = &c->node[i];
  if (p->partner >= 0) {
    DM_PREFETCH(&s->b[p->partner]);
    DM_PREFETCH(&s->p[p->partner]);
  }
  int32_t next = p->next >= 0 ? p->next : c->head[(c->current + 1) & (c->nbucket - 1)];
  if (next >= 0) {
    DM_PREFETCH(&s->b[next]);
    DM_PREFETCH(&s->p[next]);
  }
}

/* Why a stretch of events stopped before its count. */
enum { RAN_ALL, RAN_TO_LIMIT, RAN_TO_END, RAN_OUT, RAN_TO_REBASE };

/* Under drag, must the run stop before an event at s = t?  It never
   happens from s = 1 / gamma on (s_never): the disks have come to rest.
   A run to a time (t_end finite) stops at its end, once that comes before
   the point where f = DRAG_REBASE (s_rebase); before that point it stops
   for a rebase, which begins the flight variable again from 0. */
static int drag_stop(double t, double s_end, double s_rebase, double s_never, double t_end) {
  if (t >= s_never && !isfinite(t_end)) return RAN_OUT;
  if (t > s_end && s_end <= s_rebase) return RAN_TO_END;
  if (t > s_rebase) return RAN_TO_REBASE;
  return RAN_ALL;
}

/* Up to n events, each the calendar's soonest, while the collisions stay
   below `collisions` and the events come no later than t_end (absolute).
   *done gets how many were carried out. */
static int run_events(dm_sim *s, uint64_t n, uint64_t collisions, double t_end, uint64_t *done) {
  uint64_t k = 0;
  int why = RAN_ALL, dragged = s->drag > 0;
  double s_end = dragged ? drag_s_of(s, t_end - s->base) : NEVER;
  double s_never = dragged ? 1 / s->drag : NEVER, s_rebase = (1 - DRAG_REBASE) * s_never;
  for (; k < n; k++) {
    if (s->tot.collisions >= collisions) { why = RAN_TO_LIMIT; break; }
    int32_t i = cal_top(&s->cal);
    double t = i >= 0 ? s->cal.node[i].key : NEVER;
    if (dragged) {
      if ((why = drag_stop(t, s_end, s_rebase, s_never, t_end)) != RAN_ALL) break;
    } else {
      if (s->base + t > t_end) { why = RAN_TO_END; break; }   /* t_end is finite here */
      if (!isfinite(t)) { why = RAN_OUT; break; }
    }
    if (s->n >= PREFETCH_FROM) prefetch_around(s, i);
    do_event(s, i, t);
  }
  *done = k;
  return why;
}

/* The end of a run at time t_end (absolute), with no event before it. */
static void run_to_end(dm_sim *s, double t_end) {
  if (s->drag == 0) {
    advance_to(s, t_end - s->base);
    return;
  }
  advance_to(s, drag_s_of(s, t_end - s->base));
  s->clock = t_end - s->base;                /* exactly, as without drag */
  s->tot.time = s->base + s->clock;
}

dm_status dm_run(dm_sim *s, const dm_limits *lim) {
  double t_end = lim->time > 0 ? lim->time : NEVER;
  if (!lim->collisions && !lim->events && !isfinite(t_end))
    return sim_fail(s, DM_EINVAL, "a run needs a limit: collisions, events or time");
  if (t_end < s->base + s->clock) return DM_OK;   /* that time is past: nothing to do */
  uint64_t collisions = lim->collisions ? lim->collisions : UINT64_MAX;
  for (;;) {
    if (s->tot.collisions >= collisions) return DM_OK;
    if (lim->events && s->tot.events >= lim->events) return DM_OK;
    uint64_t done;
    int why = run_events(s, events_to_next_check(s, lim), collisions, t_end, &done);
    s->events_since_rebase += done;
    if (s->guard.window) s->guard.count += done;
    if (why == RAN_TO_END) {
      run_to_end(s, t_end);
      return DM_OK;
    }
    if (why == RAN_TO_REBASE) {              /* no event before s_rebase: the clock goes there */
      double s_rebase = (1 - DRAG_REBASE) / s->drag;
      if (s->now < s_rebase) advance_to(s, s_rebase);
      rebase(s);
      continue;
    }
    if (why == RAN_OUT)
      return sim_fail(s, DM_EINVAL,
                      !s->n ? "no event will ever happen: there are no particles"
                      : s->drag > 0 ? "no event will ever happen: the drag brings every particle "
                                      "to rest before its next event"
                                    : "no event will ever happen: every particle is at rest");
    if (why == RAN_TO_LIMIT) return DM_OK;
    /* RAN_ALL: one of the checks is due, in the order of one event's */
    if (s->out_of_memory) {
      s->out_of_memory = 0;
      return sim_fail(s, DM_ENOMEM, "out of memory: the cell grid could not grow");
    }
    if (s->events_since_rebase >= s->rebase_every) rebase(s);
    if ((s->tot.events & 4095) == 0 && lim->interrupt && *lim->interrupt)
      return sim_fail(s, DM_EINTERRUPTED, "interrupted");
    if (s->guard.window && s->guard.count >= s->guard.window) {
      dm_status st = check_guard(s, lim);
      if (st != DM_OK) return st;
    }
  }
}
