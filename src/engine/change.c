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
**
** This file owns "what a change can touch": the DM_CHANGE_* bits, the
** names the front ends give them (dm_change_key) and the fingerprint of
** the set-up they change (dm_setup_fingerprint), so that the binding's
** sim:set, the view's `r` and its markers of changes list nothing of
** their own.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/budget.h"
#include "util/hash.h"

/* In the order of the bits. */
static const char *const change_keys[DM_NCHANGES + 1] = {
  "separators", "walls", "restitution", "tc", "gravity", "flux", "collapse_guard", "drag",
  "roughness", NULL};

const char *const *dm_change_keys(void) { return change_keys; }

const char *dm_change_key(unsigned bit) {
  for (int i = 0; i < DM_NCHANGES; i++)
    if (bit == 1u << i) return change_keys[i];
  return NULL;
}

/* ** The fingerprint of the set-up ************************************* */

static void mix(uint64_t *h, const void *data, size_t n) { *h = util_fnv1a(*h, data, n); }

static void mix_walls(uint64_t *h, const dm_sim *s) {
  for (int side = 0; side < DM_NSIDES; side++) {
    const dm_wall *w = &s->walls[side];   /* field by field: no padding hashed */
    mix(h, &w->kind, sizeof w->kind);
    mix(h, &w->v0, sizeof w->v0);
    mix(h, &w->T, sizeof w->T);
    mix(h, &w->grip, sizeof w->grip);
    if (w->kind == DM_WALL_VIBRATING) {   /* (the other kinds hash as they did) */
      mix(h, &w->amplitude, sizeof w->amplitude);
      mix(h, &w->frequency, sizeof w->frequency);
      mix(h, &w->phase, sizeof w->phase);
      mix(h, &w->loss, sizeof w->loss);
      mix(h, &w->waveform, sizeof w->waveform);
    }
  }
}

static void mix_separators(uint64_t *h, const dm_sim *s) {
  for (int k = 0; k < s->nsep; k++) {
    dm_separator sp = dm_separator_get(s, k);
    mix(h, &sp.x, sizeof sp.x);
    mix(h, &sp.y_from, sizeof sp.y_from);
    mix(h, &sp.y_to, sizeof sp.y_to);
  }
}

/* The laws other than constant (whose alpha is mixed above): a set-up of
   constant laws keeps the fingerprint it had before there were laws. */
static void mix_laws(uint64_t *h, const dm_sim *s) {
  for (int k = 0; s->law && k < s->nspecies * s->nspecies; k++) {
    const dm_law *l = &s->law[k];
    if (l->kind == DM_LAW_CONSTANT) continue;
    int kind = (int)l->kind;
    mix(h, &k, sizeof k);
    mix(h, &kind, sizeof kind);
    mix(h, &l->threshold, sizeof l->threshold);
    mix(h, &l->beta, sizeof l->beta);
  }
}

/* Every field of dm_change, and the counts that dm_add and dm_remove
   change: what a change set, a setter or a scenario's key can touch. */
uint64_t dm_setup_fingerprint(const dm_sim *s) {
  uint64_t h = UTIL_FNV1A_BASIS;
  int ns = s->nspecies;
  mix(&h, &ns, sizeof ns);
  for (int a = 0; a < ns; a++) mix(&h, &s->species[a].count, sizeof s->species[a].count);
  mix(&h, s->alpha, (size_t)ns * (size_t)ns * sizeof *s->alpha);
  mix(&h, s->beta, (size_t)ns * (size_t)ns * sizeof *s->beta);
  mix_laws(&h, s);
  mix_walls(&h, s);
  mix(&h, &s->nsep, sizeof s->nsep);
  mix_separators(&h, s);
  mix(&h, &s->tc, sizeof s->tc);
  mix(&h, &s->gravity, sizeof s->gravity);
  mix(&h, &s->drag, sizeof s->drag);
  mix(&h, &s->flux_on, sizeof s->flux_on);
  mix(&h, &s->guard.window, sizeof s->guard.window);
  mix(&h, &s->guard.min_fraction, sizeof s->guard.min_fraction);
  mix(&h, &s->guard.automatic, sizeof s->guard.automatic);
  return h;
}

/* ** Applying a change set ********************************************** */

static dm_status apply(dm_sim *s, unsigned what, const dm_change *c) {
  switch (what) {
  case DM_CHANGE_SEPARATORS: return dm_set_separators(s, c->nseparators, c->separators);
  case DM_CHANGE_WALLS: return dm_set_walls(s, c->walls);
  case DM_CHANGE_RESTITUTION:
    return c->laws ? dm_set_restitution_laws(s, c->laws) : dm_set_restitution(s, c->restitution);
  case DM_CHANGE_TC: return dm_set_tc(s, c->tc);
  case DM_CHANGE_GRAVITY: return dm_set_gravity(s, c->gravity);
  case DM_CHANGE_FLUX: return dm_flux_enable(s, c->flux);
  case DM_CHANGE_DRAG: return dm_set_drag(s, c->drag);
  case DM_CHANGE_ROUGHNESS: return dm_set_roughness(s, c->roughness);
  default:
    dm_set_collapse_guard(s, c->guard_events, c->guard_fraction);
    return DM_OK;
  }
}

/* Separators and gravity need a bottom and top that are not periodic, and
   periodic ones need neither: change first whichever makes room.  Drag
   and gravity exclude each other: a drag turned off goes before gravity,
   one turned on after it.  The guard cannot fail once dm_set has checked
   it, so it comes once the others are in. */
static void order_of(const dm_sim *s, const dm_change *c, unsigned order[DM_NCHANGES]) {
  const dm_wall *bottom = c->what & DM_CHANGE_WALLS ? &c->walls[DM_BOTTOM] : &s->walls[DM_BOTTOM];
  int to_periodic = bottom->kind == DM_WALL_PERIODIC;
  int drag_off = (c->what & DM_CHANGE_DRAG) && c->drag == 0;
  unsigned walls_first[DM_NCHANGES] = {DM_CHANGE_DRAG, DM_CHANGE_WALLS, DM_CHANGE_SEPARATORS,
                                       DM_CHANGE_GRAVITY, DM_CHANGE_RESTITUTION,
                                       DM_CHANGE_ROUGHNESS, DM_CHANGE_TC, DM_CHANGE_FLUX,
                                       DM_CHANGE_GUARD};
  memcpy(order, walls_first, sizeof walls_first);
  if (to_periodic) {
    order[1] = DM_CHANGE_SEPARATORS;
    order[2] = DM_CHANGE_GRAVITY;
    order[3] = DM_CHANGE_WALLS;
  }
  if (!drag_off) {                           /* drag just after gravity */
    int g = order[2] == DM_CHANGE_GRAVITY ? 2 : 3;
    memmove(order, order + 1, (size_t)g * sizeof *order);
    order[g] = DM_CHANGE_DRAG;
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
