/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** check_sim.h — hand-made states, for the tests that reach inside the
** engine (sim.h): put a disk where a law is to be watched, then make the
** engine take the state as if it had come there itself.
*/
#ifndef DEMON_CHECK_SIM_H
#define DEMON_CHECK_SIM_H
#include "check.h"
#include "sim.h"

/* Disk i at (x, y) with velocity (vx, vy), as of now: its own clock is set
   to the sim's, so nothing is drifted.  The cells, the kinetic tensor and
   the calendar do not know yet (check_restart). */
static inline void check_put(dm_sim *s, long i, double x, double y, double vx, double vy) {
  body *b = &s->b[i];
  b->x = x;
  b->y = y;
  b->vx = vx;
  b->vy = vy;
  b->t = s->now;
}

/* Make the engine take a hand-made state: refile the cells, recompute the
   kinetic tensor, predict anew (what a change through the API does). */
static inline void check_restart(dm_sim *s) {
  cell_rebuild(s);
  kin_recompute(s);
  CHECK(ev_predict_all(s) == 0, "predict");
}

#endif
