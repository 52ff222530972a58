/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** keep.c — what `r` carries over to its new start.
**
** `r` runs the script again with the next seed: a new random start of
** the system the class has set up, so the grains (per species) and, in
** the engine's words, the change set (dm_change) of the system — the
** restitution, the separators (h, [ ], a scenario's key), the walls and
** gravity (a scenario's key) — and the TC model the view turned on are
** put back on the new sim; the speed is the view's own and stays anyway.
** `R` (watch.c) keeps nothing.  Only a scenario with the same species
** (names, in order) gets them: an edited script starts as written.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "tui.h"

void kp_free(wt_kept *k) {
  free(k->count);
  free(k->laws);
  free(k->names);
  free(k->sep);
  memset(k, 0, sizeof *k);
}

int kp_save(const wt_state *w, wt_kept *k) {
  memset(k, 0, sizeof *k);
  const dm_sim *s = w->sim;
  if (s == NULL) return 0;
  int ns = dm_nspecies(s);
  k->count = malloc((size_t)ns * sizeof *k->count);
  k->laws = malloc((size_t)ns * (size_t)ns * sizeof *k->laws);
  k->names = calloc((size_t)ns, DM_NAME_MAX);
  if (k->count == NULL || k->laws == NULL || k->names == NULL) {
    kp_free(k);
    return 0;
  }
  k->ns = ns;
  for (int a = 0; a < ns; a++) {
    const dm_species *sp = dm_species_get(s, a);
    k->count[a] = sp->count;
    memcpy(k->names + (size_t)a * DM_NAME_MAX, sp->name, DM_NAME_MAX);
    for (int b = 0; b < ns; b++) k->laws[a * ns + b] = dm_restitution_law(s, a, b);
  }
  /* The separators as asked: a closing that waits is still the class's. */
  k->nsep = w->pending ? w->ntarget : dm_nseparators(s);
  k->sep = malloc((size_t)(k->nsep > 0 ? k->nsep : 1) * sizeof *k->sep);
  if (k->sep == NULL) {
    kp_free(k);
    return 0;
  }
  for (int i = 0; i < k->nsep; i++) k->sep[i] = w->pending ? w->target[i] : dm_separator_get(s, i);
  k->closed = w->closed;
  k->y0 = w->y0;
  k->tc = w->tc_auto;
  for (int side = 0; side < DM_NSIDES; side++) k->walls[side] = dm_wall_get(s, side);
  k->gravity = dm_gravity(s);
  return 1;
}

/* ** Putting it back **************************************************** */

static int same_species(const dm_sim *s, const wt_kept *k) {
  if (dm_nspecies(s) != k->ns) return 0;
  for (int a = 0; a < k->ns; a++)
    if (strncmp(dm_species_get(s, a)->name, k->names + (size_t)a * DM_NAME_MAX, DM_NAME_MAX)) return 0;
  return 1;
}

static void note(char *buf, size_t len, const char *what) {
  size_t used = strlen(buf);
  if (used < len) snprintf(buf + used, len - used, "%s%s", used ? ", " : "", what);
}

/* ** The change set ****************************************************
** What differs from the new sim's start, as one dm_change: dm_set puts
** it all back or, refusing one, nothing. */

static int same_walls(const dm_wall *a, const dm_wall *b) {
  return a->kind == b->kind && a->v0 == b->v0 && a->T == b->T && a->grip == b->grip &&
         a->amplitude == b->amplitude && a->frequency == b->frequency && a->phase == b->phase &&
         a->loss == b->loss && a->waveform == b->waveform;
}

/* The separators as asked, in w->target (a closing that waits there). */
static void want_separators(wt_state *w, const wt_kept *k, dm_change *c, char *said, size_t len) {
  int n = dm_nseparators(w->sim);
  if (n != k->nsep || act_reserve_target(w, n) != 0) return;
  int differs = w->closed != k->closed || fabs(w->y0 - k->y0) > 1e-9;
  for (int i = 0; i < n; i++) {
    dm_separator now = dm_separator_get(w->sim, i);
    differs |= memcmp(&now, &k->sep[i], sizeof now) != 0;
    w->target[i] = k->sep[i];
  }
  if (!differs) return;
  w->ntarget = n;
  w->closed = k->closed;
  w->y0 = k->y0;
  c->what |= DM_CHANGE_SEPARATORS;
  c->nseparators = n;
  c->separators = w->target;
  char what[48];
  if (k->closed) snprintf(what, sizeof what, "opening closed");
  else snprintf(what, sizeof what, "y0=%.2f L", k->y0);
  note(said, len, what);
}

static int same_law(dm_law a, dm_law b) {
  return a.kind == b.kind && a.alpha == b.alpha && a.threshold == b.threshold && a.beta == b.beta;
}

/* The laws as kept (a threshold or viscoelastic law too, not only its α). */
static void want_alpha(const wt_state *w, const wt_kept *k, dm_change *c, char *said, size_t len) {
  int ns = k->ns, differs = 0;
  double lo = 1, hi = 0;
  for (int i = 0; i < ns * ns; i++) {
    differs |= !same_law(dm_restitution_law(w->sim, i / ns, i % ns), k->laws[i]);
    lo = fmin(lo, k->laws[i].alpha);
    hi = fmax(hi, k->laws[i].alpha);
  }
  if (!differs) return;
  c->what |= DM_CHANGE_RESTITUTION;
  c->laws = k->laws;
  char what[48];
  if (lo == hi) snprintf(what, sizeof what, "α %.2f", lo);
  else snprintf(what, sizeof what, "α %.2f .. %.2f", lo, hi);
  note(said, len, what);
}

static void want_walls_gravity(const wt_state *w, const wt_kept *k, dm_change *c, char *said,
                               size_t len) {
  for (int side = 0; side < DM_NSIDES; side++) {
    c->walls[side] = k->walls[side];
    dm_wall now = dm_wall_get(w->sim, side);
    if (!same_walls(&now, &k->walls[side])) c->what |= DM_CHANGE_WALLS;
  }
  if (c->what & DM_CHANGE_WALLS) note(said, len, "walls");
  if (dm_gravity(w->sim) == k->gravity) return;
  c->what |= DM_CHANGE_GRAVITY;
  c->gravity = k->gravity;
  char what[32];
  snprintf(what, sizeof what, "g %g", k->gravity);
  note(said, len, what);
}

/* Separators blocked by grains wait, as a closing by h does: the rest
   goes in without them. */
static void put_change(wt_state *w, dm_change *c) {
  unsigned refused;
  dm_status st = dm_set(w->sim, c, &refused);
  if (st == DM_EBLOCKED && refused == DM_CHANGE_SEPARATORS) {
    w->pending = 1;
    c->what &= ~(unsigned)DM_CHANGE_SEPARATORS;
    st = c->what ? dm_set(w->sim, c, &refused) : DM_OK;
  }
  if (st == DM_OK) return;
  const char *key = dm_change_key(refused);
  msg_add(&w->log, MSG_ERROR, "r: cannot put %s back: %s", key ? key : "the set-up", dm_error(w->sim));
  if (c->what & DM_CHANGE_SEPARATORS) adv_sync_geometry(w);   /* they did not go in */
}

static void put_grains(wt_state *w, const wt_kept *k, char *said, size_t len) {
  dm_sim *s = w->sim;
  int changed = 0;
  for (int a = 0; a < k->ns; a++) {
    long d = k->count[a] - dm_species_get(s, a)->count, removed = 0;
    if (d == 0) continue;
    dm_status st = d > 0 ? dm_add(s, a, d, -1, -1.0) : dm_remove(s, a, -1, -d, &removed);
    if (st != DM_OK) {
      msg_add(&w->log, MSG_ERROR, "r: cannot put the grains back: %s", dm_error(s));
      break;
    }
    changed = 1;
  }
  char what[32];
  snprintf(what, sizeof what, "N=%ld", dm_count(s));
  if (changed) note(said, len, what);
}

int kp_apply(wt_state *w, const wt_kept *k, char *said, size_t len) {
  said[0] = '\0';
  if (w->sim == NULL || k->ns == 0) return 0;
  if (!same_species(w->sim, k)) return -1;
  dm_change c;
  memset(&c, 0, sizeof c);
  want_separators(w, k, &c, said, len);   /* before the grains: the fewer, the likelier the way is clear */
  want_alpha(w, k, &c, said, len);
  want_walls_gravity(w, k, &c, said, len);
  if (c.what) put_change(w, &c);
  put_grains(w, k, said, len);
  col_keep_tc(w, k->tc);
  return said[0] != '\0';
}
