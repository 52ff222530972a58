/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** transactional_set.c — dm_set applies a change set all or nothing.
**
** Two copies of the paper's box from the same seed are the same run, bit
** for bit (tests/engine/determinism.c).  On one, a change set whose last
** change is refused (a separator through the grains); a good restitution
** and walls come before it.  Refused, the set must leave no trace at
** all: the two copies then run on to the same totals and the same
** particles, compared bit for bit, not to a tolerance.
**
** The set-up's fingerprint (dm_setup_fingerprint) is what tells the view
** that a scenario's key changed the system: a run must leave it as it
** is, and each kind of change (every DM_CHANGE_* and the counts) must
** move it.
*/
#include <math.h>
#include "check.h"

/* Restitution 0.8 everywhere, thermal ceiling, and a separator across
   the whole height through the centre of grain 0: refused. */
static dm_change refused_set(const dm_sim *s, double *alpha, dm_separator *sep) {
  double w, h;
  dm_box(s, &w, &h);
  dm_change c;
  memset(&c, 0, sizeof c);
  for (int i = 0; i < 4; i++) alpha[i] = 0.8;
  c.restitution = alpha;
  for (int side = 0; side < DM_NSIDES; side++) c.walls[side] = dm_wall_get(s, side);
  c.walls[DM_TOP] = (dm_wall){.kind = DM_WALL_THERMAL, .T = 2};
  double x, y, vx, vy;
  int k;
  dm_particle(s, 0, &x, &y, &vx, &vy, &k);
  *sep = (dm_separator){x, 0, h};
  c.nseparators = 1;
  c.separators = sep;
  c.what = DM_CHANGE_RESTITUTION | DM_CHANGE_WALLS | DM_CHANGE_SEPARATORS | DM_CHANGE_GUARD;
  c.guard_events = 0;
  return c;
}

/* Each change in turn, on a sim whose walls are not periodic (gravity
   needs a floor and a ceiling). */
static void fingerprint_moves(dm_sim *s) {
  uint64_t fp = dm_setup_fingerprint(s);
  CHECK(check_run_collisions(s, 5000) == DM_OK && dm_setup_fingerprint(s) == fp,
        "a run leaves the set-up's fingerprint as it is");
  dm_wall walls[DM_NSIDES];
  for (int side = 0; side < DM_NSIDES; side++) walls[side] = dm_wall_get(s, side);
  walls[DM_TOP].T *= 1.5;               /* the thermal ceiling's temperature alone */
  double alpha[4] = {0.7, 0.7, 0.7, 0.7};
  dm_separator sep = dm_separator_get(s, 0);
  sep.y_from += 0.25 * (sep.y_to - sep.y_from);   /* a shorter wall: it cuts through no grain */
  const char *what[] = {"tc", "gravity", "a wall's temperature", "the flux tallies", "the guard",
                        "the restitution", "the separators", "a grain more"};
  for (int i = 0; i < 8; i++) {
    dm_status st = i == 0 ? dm_set_tc(s, 1e-3)
                   : i == 1 ? dm_set_gravity(s, 0.01)
                   : i == 2 ? dm_set_walls(s, walls)
                   : i == 3 ? dm_flux_enable(s, 1)
                   : i == 4 ? (dm_set_collapse_guard(s, 2 * DM_GUARD_MIN_WINDOW, 0), DM_OK)
                   : i == 5 ? dm_set_restitution(s, alpha)
                   : i == 6 ? dm_set_separators(s, 1, &sep)
                            : dm_add(s, 0, 1, -1, -1);
    uint64_t now = dm_setup_fingerprint(s);
    CHECK(st == DM_OK && now != fp, "changing %s moves the set-up's fingerprint (%s: %s)", what[i],
          dm_status_string(st), dm_error(s));
    fp = now;
  }
}

int main(void) {
  check_setup u;
  check_setup_paper(&u, 400, 3, 0.9, 11);
  dm_sim *a = check_make(&u), *b = check_make(&u);
  if (!a || !b) return 1;
  CHECK(check_run_collisions(a, 20000) == DM_OK && check_run_collisions(b, 20000) == DM_OK,
        "both copies run");
  double alpha[4];
  dm_separator sep;
  dm_change c = refused_set(a, alpha, &sep);
  unsigned refused = 99;
  uint64_t setup = dm_setup_fingerprint(a);
  dm_status st = dm_set(a, &c, &refused);
  CHECK(st == DM_EBLOCKED && refused == DM_CHANGE_SEPARATORS,
        "the separator through the grains is refused (%s, bit %u): %s", dm_status_string(st),
        refused, dm_error(a));
  CHECK(dm_restitution(a, 0, 1) == 0.9 && dm_wall_get(a, DM_TOP).kind == DM_WALL_SAWTOOTH &&
        dm_nseparators(a) == 1, "the restitution and the walls applied before it are put back");
  CHECK(check_same_totals(a, b) && check_same_particles(a, b), "refused: the state is as it was");
  CHECK(dm_setup_fingerprint(a) == setup, "and so is the set-up's fingerprint");
  CHECK(check_run_collisions(a, 30000) == DM_OK && check_run_collisions(b, 30000) == DM_OK,
        "both run on");
  CHECK(check_same_totals(a, b) && check_same_particles(a, b),
        "and stay one run, bit for bit (%.17g vs %.17g)", dm_time(a), dm_time(b));

  /* Without the separator the same set goes through, as the setters one
     by one would have done it. */
  c.what &= ~(unsigned)DM_CHANGE_SEPARATORS;
  CHECK(dm_set(a, &c, &refused) == DM_OK && refused == 0, "accepted: %s", dm_error(a));
  CHECK(dm_set_restitution(b, alpha) == DM_OK && dm_set_walls(b, c.walls) == DM_OK, "one by one");
  dm_set_collapse_guard(b, 0, 0);
  CHECK(check_run_collisions(a, 30000) == DM_OK && check_run_collisions(b, 30000) == DM_OK,
        "both run on after the change");
  CHECK(check_same_totals(a, b) && check_same_particles(a, b), "dm_set is the setters in its order");
  fingerprint_moves(a);
  dm_free(a);
  dm_free(b);
  return check_done();
}
