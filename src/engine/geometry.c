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
**   separator face      v_x' = -v_x
**   tip                 specular reflection about the line from the tip to
**                       the centre
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"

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

/* When does the body first touch a fixed point (px, py) at distance r?
   Same algebra as two disks (collide.c), with a partner at rest. */
static double point_time(const body *b, double px, double py, double r) {
  double rx = b->x - px, ry = b->y - py;
  double bb = rx * b->vx + ry * b->vy;
  if (bb >= 0) return NEVER;                 /* moving away */
  double c = rx * rx + ry * ry - r * r;
  if (c <= 0) return 0;                      /* touching: now */
  double v2 = b->vx * b->vx + b->vy * b->vy;
  double disc = bb * bb - v2 * c;
  if (disc < 0) return NEVER;                /* passes by */
  return c / (-bb + sqrt(disc));
}

static void keep_sooner(double dt, int id, double *best, int *wall) {
  if (dt < *best) {
    *best = dt;
    *wall = id;
  }
}

static void sides_time(const dm_sim *s, const body *b, double r, double *best, int *wall) {
  if (s->walls[DM_LEFT].kind != DM_WALL_PERIODIC) {
    if (b->vx < 0) keep_sooner(to_plane(b->x, r, b->vx), DM_LEFT, best, wall);
    else if (b->vx > 0) keep_sooner(to_plane(b->x, s->width - r, b->vx), DM_RIGHT, best, wall);
  }
  if (s->walls[DM_BOTTOM].kind != DM_WALL_PERIODIC) {
    if (s->gravity == 0) {
      if (b->vy < 0) keep_sooner(to_plane(b->y, r, b->vy), DM_BOTTOM, best, wall);
      else if (b->vy > 0) keep_sooner(to_plane(b->y, s->height - r, b->vy), DM_TOP, best, wall);
    } else {                                 /* the ceiling if it gets there, else the floor */
      double up = flight_up_to(b->y, b->vy, s->gravity, s->height - r);
      if (isfinite(up)) keep_sooner(up, DM_TOP, best, wall);
      else keep_sooner(flight_down_to(b->y, b->vy, s->gravity, r), DM_BOTTOM, best, wall);
    }
  }
}

/* A face is reached when the centre meets the plane x = xs -+ r while
   level with the separator.  A centre already between that plane and the
   line, level with it, has been pushed there by round-off: it hits at
   once.  With periodic sides a disk beyond the separator meets it again
   after going round, one box width further. */
static void face_time(const dm_sim *s, const separator *sp, int k, const body *b, double r,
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

/* Under gravity a disk meets a fixed point when the quartic
     |(rx + vx t, ry + vy t - g t^2/2)|^2 - r^2 = 0
   has its first root going in.  GSL's polynomial solver finds the roots
   (the workspace is the simulation's, allocated once); each real one is
   polished by Newton's method on the quartic itself. */
static double point_time_gravity(const dm_sim *s, const body *b, double px, double py, double r,
                                 double bound) {
  double g = s->gravity, rx = b->x - px, ry = b->y - py;
  double c[5] = {rx * rx + ry * ry - r * r, 2 * (rx * b->vx + ry * b->vy),
                 b->vx * b->vx + b->vy * b->vy - g * ry, -g * b->vy, 0.25 * g * g};
  if (c[0] <= 0 && c[1] < 0) return 0;        /* touching, going in: now */
  /* Cheap rejection: the box swept by the flight until `bound` misses the
     point by more than r. */
  if (isfinite(bound)) {
    double x1 = b->x + b->vx * bound, y1 = fly_y(b, bound, g);
    double ymax = b->y, ymin = fmin(b->y, y1);
    ymax = fmax(ymax, y1);
    double tapex = b->vy / g;
    if (tapex > 0 && tapex < bound) ymax = fmax(ymax, fly_y(b, tapex, g));
    if (px < fmin(b->x, x1) - r || px > fmax(b->x, x1) + r || py < ymin - r || py > ymax + r)
      return NEVER;
  }
  double z[8];
  if (gsl_poly_complex_solve(c, 5, s->quartic, z) != 0) return NEVER;
  double best = NEVER, scale = fabs(c[1]) + fabs(c[2]) + fabs(c[3]) + fabs(c[4]) + 1e-300;
  for (int k = 0; k < 4; k++) {
    double t = z[2 * k];
    if (fabs(z[2 * k + 1]) > 1e-6 * (1 + fabs(t))) continue;   /* not real */
    for (int it = 0; it < 3; it++) {                            /* polish */
      double f = (((c[4] * t + c[3]) * t + c[2]) * t + c[1]) * t + c[0];
      double df = ((4 * c[4] * t + 3 * c[3]) * t + 2 * c[2]) * t + c[1];
      if (df == 0) break;
      t -= f / df;
    }
    double df = ((4 * c[4] * t + 3 * c[3]) * t + 2 * c[2]) * t + c[1];
    if (t >= -1e-12 * scale && df < 0 && t < best) best = t > 0 ? t : 0;
  }
  return best;
}

static inline double tip_point_time(const dm_sim *s, const body *b, double px, double py, double r,
                             double bound) {
  return s->gravity == 0 ? point_time(b, px, py, r) : point_time_gravity(s, b, px, py, r, bound);
}

/* A tip, and with periodic sides its images one box width either side. */
static void tip_time(const dm_sim *s, const body *b, double x, double y, double r, int id,
                     double *best, int *wall) {
  keep_sooner(tip_point_time(s, b, x, y, r, *best), id, best, wall);
  if (s->cells.periodic_x) {
    keep_sooner(tip_point_time(s, b, x - s->width, y, r, *best), id, best, wall);
    keep_sooner(tip_point_time(s, b, x + s->width, y, r, *best), id, best, wall);
  }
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
  return b->t + best;
}

/* A side of the box: reflect, or reflect off a wall moving at u along
   the inward normal.  `normal` is +1 for left/bottom, -1 for right/top. */
static void hit_side(dm_sim *s, int side, double *v, double m) {
  const dm_wall *w = &s->walls[side];
  double normal = (side == DM_LEFT || side == DM_BOTTOM) ? 1 : -1;
  double u = w->kind == DM_WALL_SAWTOOTH ? normal * w->v0 : 0;
  double before = *v;
  *v = 2 * u - before;
  double dp = m * (*v - before);              /* momentum the disk gains */
  int axis = side == DM_LEFT || side == DM_RIGHT ? 0 : 1;
  s->tot.wall_impulse[side][axis] -= dp;
  s->tot.energy_in += u * dp;
  s->tot.hits[DM_HIT_LEFT + side]++;
}

static void hit_tip(dm_sim *s, body *b, separator *sp, int top, double m) {
  double nx = b->x - sp->x, ny = b->y - (top ? sp->y_to : sp->y_from);
  geo_min_image(s, &nx, &ny);
  double d = sqrt(nx * nx + ny * ny);
  if (d > 0) {
    nx /= d;
    ny /= d;
  } else {                                   /* cannot happen; be safe */
    nx = 0;
    ny = top ? 1 : -1;
  }
  double vn = b->vx * nx + b->vy * ny;
  if (vn < 0) {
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
    hit_side(s, wall, wall == DM_LEFT || wall == DM_RIGHT ? &b->vx : &b->vy, m);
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

/* The compartment boundaries are the distinct x of the separators (a wall
   with a window is two separators at one x).  With periodic sides the
   strips form a ring, and the last strip joins the first. */
static int nbounds(const dm_sim *s) {
  int n = 0;
  for (int k = 0; k < s->nsep; k++)
    if (k == 0 || s->sep[k].x != s->sep[k - 1].x) n++;
  return n;
}

int dm_ncompartments(const dm_sim *s) {
  int n = nbounds(s);
  return s->walls[DM_LEFT].kind == DM_WALL_PERIODIC && n > 0 ? n : n + 1;
}

int geo_compartment(const dm_sim *s, double x) {
  int c = 0;
  for (int k = 0; k < s->nsep; k++) {
    if (k > 0 && s->sep[k].x == s->sep[k - 1].x) continue;
    if (x > s->sep[k].x) c++;
  }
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
    worst = fmax(worst, r - y);
    worst = fmax(worst, y - (s->height - r));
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

/* Check and install a set of separators (absolute units).  Particles must
   be at the current time.  Fails, changing nothing, if one is outside the
   box, if two overlap, or if one would cut through a disk. */
dm_status geo_set_separators(dm_sim *s, int n, const dm_separator *seps) {
  if (n < 0 || n > 1 << 16) return sim_fail(s, DM_EINVAL, "separators: at most 65536");
  if (n > 0 && (s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC))
    return sim_fail(s, DM_EINVAL, "separators need a bottom and a top that are not periodic");
  separator *sep = n ? calloc((size_t)n, sizeof *sep) : NULL;
  if (n && !sep) return sim_fail(s, DM_ENOMEM, "out of memory");
  for (int k = 0; k < n; k++) {
    const dm_separator *d = &seps[k];
    if (!(d->x > 0 && d->x < s->width && d->y_from >= 0 && d->y_from < d->y_to &&
          d->y_to <= s->height)) {
      free(sep);
      return sim_fail(s, DM_EINVAL,
                      "separator %d (x = %g, from %g to %g) is not inside the %g x %g box "
                      "with from < to", k + 1, d->x, d->y_from, d->y_to, s->width, s->height);
    }
    sep[k].x = d->x;
    sep[k].y_from = d->y_from;
    sep[k].y_to = d->y_to;
    sep[k].tip_from = d->y_from > 0;
    sep[k].tip_to = d->y_to < s->height;
  }
  if (n > 1) qsort(sep, (size_t)n, sizeof *sep, by_x);
  for (int k = 1; k < n; k++)
    if (sep[k].x == sep[k - 1].x && sep[k].y_from <= sep[k - 1].y_to) {
      double x = sep[k].x;
      free(sep);
      return sim_fail(s, DM_EINVAL, "two separators at x = %g overlap", x);
    }
  /* Would the new walls cut a disk?  Test with the new set in place. */
  separator *old = s->sep;
  int oldn = s->nsep;
  s->sep = sep;
  s->nsep = n;
  long blocked = 0;
  for (long i = 0; i < s->n; i++)
    if (geo_wall_overlap(s, s->b[i].x, s->b[i].y, s->half_diameter[s->b[i].species]) > 1e-12)
      blocked++;
  if (blocked) {
    s->sep = old;
    s->nsep = oldn;
    free(sep);
    return sim_fail(s, DM_EBLOCKED, "separators: the new walls would cut through %ld particle%s",
                    blocked, blocked == 1 ? "" : "s");
  }
  free(old);
  return DM_OK;
}

/* Check a set of walls against the box and the particles. */
dm_status geo_check_walls(dm_sim *s, const dm_wall w[DM_NSIDES]) {
  static const char *names[DM_NSIDES] = {"left", "right", "bottom", "top"};
  for (int side = 0; side < DM_NSIDES; side++) {
    if (w[side].kind == DM_WALL_SAWTOOTH && !(w[side].v0 >= 0 && isfinite(w[side].v0)))
      return sim_fail(s, DM_EINVAL, "walls.%s: saw-tooth speed must be a finite number >= 0",
                      names[side]);
    if (w[side].kind < DM_WALL_ELASTIC || w[side].kind > DM_WALL_SAWTOOTH)
      return sim_fail(s, DM_EINVAL, "walls.%s: unknown kind of wall", names[side]);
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
  /* A side that stops being periodic must not cut a disk. */
  long blocked = 0;
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    double r = s->half_diameter[b->species];
    if (w[DM_LEFT].kind != DM_WALL_PERIODIC && (b->x < r - 1e-12 || b->x > s->width - r + 1e-12))
      blocked++;
    else if (w[DM_BOTTOM].kind != DM_WALL_PERIODIC &&
             (b->y < r - 1e-12 || b->y > s->height - r + 1e-12))
      blocked++;
  }
  if (blocked)
    return sim_fail(s, DM_EBLOCKED, "walls: the new walls would cut through %ld particle%s",
                    blocked, blocked == 1 ? "" : "s");
  return DM_OK;
}
