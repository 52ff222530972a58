/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** walled_cells.c — a disk in a cell that no wall can reach leaves the
** cell before it touches a wall.
**
** The engine searches a disk's wall only in the cells a wall can reach
** (cellgrid.walled: the columns near a side or a separator's face or tip,
** or their images round a periodic side; the rows near a floor, a
** ceiling or a plate's sweep), and on the crossing into one.  That is
** exact only if, from every other cell, the first wall a disk's path
** meets comes after it leaves the cell.  Here, in gases built to go near
** every kind of wall — the paper's box with its separator's tip, a ring
** whose separator stands by the periodic side, two separators making a
** window, two diameters, a sine plate under gravity, two plates with drag
** — and at many moments of each run, every disk in a cell that is not
** walled has its true wall searched (geo_wall_time) and its crossing
** checked to come first.  The tally of such disks shows that the test
** looked at many of them, and that the walled cells are not all the grid.
*/
#include <math.h>
#include "check_sim.h"

static dm_wall sine_plate(double amplitude, double frequency) {
  dm_wall w = {.kind = DM_WALL_VIBRATING, .amplitude = amplitude, .frequency = frequency,
               .loss = 0, .waveform = DM_WAVE_SINE};
  return w;
}

typedef struct {
  long clear, walled;     /* disks seen in cells that are not walled, and are */
  long missed;            /* ... in a cell not walled, whose wall comes first */
  double worst;           /* the least (wall - crossing) / crossing time ahead */
} tally;

/* Every disk now: in a cell no wall reaches, its path's first wall no
   sooner than its crossing out of the cell. */
static void look(dm_sim *s, tally *t) {
  for (long i = 0; i < s->n; i++) {
    const plan *p = &s->p[i];
    if (cell_walled(&s->cells, p->cx, p->cy)) {
      t->walled++;
      continue;
    }
    t->clear++;
    body b = s->b[i];
    body_move_to(&b, s->now, s->gravity);
    int wall;
    double tw = geo_wall_time(s, &b, &wall), ahead = p->t_cross - s->now;
    double margin = (tw - p->t_cross) / (ahead > 0 ? ahead : 1);
    if (margin < t->worst) t->worst = margin;
    if (tw < p->t_cross - 1e-9 * (fabs(p->t_cross) + ahead)) t->missed++;
  }
}

static void watch(const char *name, dm_sim *s, int looks, uint64_t collisions_between) {
  if (!s) {
    CHECK(0, "%s: made", name);
    return;
  }
  tally t = {0, 0, 0, INFINITY};
  for (int k = 0; k < looks; k++) {
    CHECK(check_run_collisions(s, collisions_between) == DM_OK, "%s: runs (%s)", name, dm_error(s));
    look(s, &t);
  }
  printf("%s: %ld disks seen in cells no wall reaches, %ld in walled cells; worst margin %.3g\n",
         name, t.clear, t.walled, t.worst);
  CHECK(t.missed == 0, "%s: %ld disks in cells no wall reaches would meet a wall before leaving",
        name, t.missed);
  CHECK(t.clear > 1000 && t.walled > 1000,
        "%s: the test saw disks in both kinds of cell (%ld, %ld)", name, t.clear, t.walled);
  dm_free(s);
}

int main(void) {
  check_setup u;

  check_setup_paper(&u, 400, 3, 0.9, 11);        /* the separator's tip at 0.4 L */
  watch("paper box", check_make(&u), 40, 2000);

  check_setup_paper(&u, 300, 2, 0.9, 12);        /* a ring: periodic sides, the separator by one */
  u.c.walls[DM_LEFT].kind = u.c.walls[DM_RIGHT].kind = DM_WALL_PERIODIC;
  u.sep[0].x = 0.3;
  watch("ring", check_make(&u), 40, 2000);

  check_setup_paper(&u, 300, 4, 0.8, 13);        /* a window: two separators at one x */
  u.sp[1].diameter = 1.7;
  u.sep[0].y_from = 0.6 * u.c.height;
  u.sep[1] = (dm_separator){0.5 * u.c.width, 0, 0.45 * u.c.height};
  u.c.nseparators = 2;
  watch("window, two diameters", check_make(&u), 40, 2000);

  check_setup_paper(&u, 300, 4, 0.9, 14);        /* a sine floor under gravity */
  u.c.gravity = 0.05;
  u.c.walls[DM_BOTTOM] = sine_plate(0.6, 0.3);
  u.c.walls[DM_TOP].kind = DM_WALL_ELASTIC;
  watch("sine floor, gravity", check_make(&u), 40, 2000);

  check_setup_paper(&u, 300, 4, 0.9, 15);        /* two plates and drag */
  u.c.drag = 0.002;
  u.c.walls[DM_BOTTOM] = sine_plate(0.5, 0.4);
  u.c.walls[DM_TOP] = sine_plate(0.4, 0.7);
  watch("two plates, drag", check_make(&u), 40, 2000);
  return check_done();
}
