/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** change.c — several changes of a simulation at once, all or nothing.
**
** Each setter on its own changes nothing when it refuses, but once one of
** a set has been applied, undoing it by setting the old value again would
** not give back the same bits: every setter first brings the particles to
** the present time and predicts their events anew.  So dm_set takes an
** image of the whole state first (the payload of a checkpoint, state.c)
** and, if a change is refused, restores the simulation from it: the run
** then goes on exactly as if dm_set had not been called.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/budget.h"

static dm_status apply(dm_sim *s, unsigned what, const dm_change *c) {
  switch (what) {
  case DM_CHANGE_SEPARATORS: return dm_set_separators(s, c->nseparators, c->separators);
  case DM_CHANGE_WALLS: return dm_set_walls(s, c->walls);
  case DM_CHANGE_RESTITUTION: return dm_set_restitution(s, c->restitution);
  case DM_CHANGE_TC: return dm_set_tc(s, c->tc);
  case DM_CHANGE_GRAVITY: return dm_set_gravity(s, c->gravity);
  case DM_CHANGE_FLUX: return dm_flux_enable(s, c->flux);
  default:
    dm_set_collapse_guard(s, c->guard_events, c->guard_fraction);
    return DM_OK;
  }
}

/* Separators and gravity need a bottom and top that are not periodic, and
   periodic ones need neither: change first whichever makes room.  The
   guard cannot fail once dm_set has checked it, so it comes once the
   others are in. */
static void order_of(const dm_sim *s, const dm_change *c, unsigned order[DM_NCHANGES]) {
  const dm_wall *bottom = c->what & DM_CHANGE_WALLS ? &c->walls[DM_BOTTOM] : &s->walls[DM_BOTTOM];
  int to_periodic = bottom->kind == DM_WALL_PERIODIC;
  unsigned walls_first[DM_NCHANGES] = {DM_CHANGE_WALLS, DM_CHANGE_SEPARATORS, DM_CHANGE_GRAVITY,
                                       DM_CHANGE_RESTITUTION, DM_CHANGE_TC, DM_CHANGE_FLUX,
                                       DM_CHANGE_GUARD};
  memcpy(order, walls_first, sizeof walls_first);
  if (to_periodic) {
    order[0] = DM_CHANGE_SEPARATORS;
    order[1] = DM_CHANGE_GRAVITY;
    order[2] = DM_CHANGE_WALLS;
  }
}

/* Only these can leave a mark when they refuse (the particles brought to
   the present, tallies reallocated), or follow others that succeeded. */
static int needs_image(unsigned what) {
  unsigned fallible = what & ~(unsigned)DM_CHANGE_GUARD;
  int several = (fallible & (fallible - 1)) != 0;
  return several || (what & (DM_CHANGE_SEPARATORS | DM_CHANGE_WALLS | DM_CHANGE_FLUX));
}

/* Make s the simulation of the image again, keeping what is not part of
   the state: the attached fields and the error message. */
static int put_back(dm_sim *s, const void *image, size_t len) {
  dm_sim *before = state_from_image(image, len);
  if (!before) return -1;
  dm_sim after = *s;
  *s = *before;
  *before = after;
  s->fields = after.fields;
  memcpy(s->err, after.err, sizeof s->err);
  dm_free(before);
  return 0;
}

dm_status dm_set(dm_sim *s, const dm_change *c, unsigned *refused) {
  *refused = 0;
  /* The guard is checked before anything changes, as it is applied last. */
  uint64_t e = c->guard_events;
  if (c->what & DM_CHANGE_GUARD && e != 0 && e != DM_GUARD_AUTO && e < DM_GUARD_MIN_WINDOW) {
    *refused = DM_CHANGE_GUARD;
    return sim_fail(s, DM_EINVAL, "collapse_guard.events: expected 0 (off) or at least %d, got %llu",
                    DM_GUARD_MIN_WINDOW, (unsigned long long)e);
  }
  size_t len = 0;
  void *image = NULL;
  if (needs_image(c->what) && !(image = state_image(s, &len)))
    return sim_fail(s, DM_ENOMEM, "out of memory (for the image of the state to put back)");
  unsigned order[DM_NCHANGES];
  order_of(s, c, order);
  dm_status st = DM_OK;
  for (int i = 0; i < DM_NCHANGES && st == DM_OK; i++)
    if (c->what & order[i] && (st = apply(s, order[i], c)) != DM_OK) *refused = order[i];
  if (st != DM_OK && image && put_back(s, image, len) != 0) {
    char why[DM_ERR_MAX];
    memcpy(why, s->err, sizeof why);
    *refused = 0;
    st = sim_fail(s, DM_ENOMEM, "out of memory (putting back the state after: %s)", why);
  }
  util_free(image);
  return st;
}
