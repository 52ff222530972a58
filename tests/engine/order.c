/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** order.c — the particles sorted in memory along the cells (order.c of
** the engine) change their numbers and nothing else.
**
** A large system sorts its particles along the Z-order curve of the cells
** at every rebase.  Here the threshold is lowered so that small systems do
** it too (the default is 65 536 particles), and each run is set against
** the same run that keeps its numbering:
**  - right after the first rebase the particles are in the order of the
**    curve, every plan is one the engine could have made under the new
**    numbers (partners renamed), and the cell lists are whole and linked
**    both ways: the sort did happen (the numbering differs from the run
**    that kept it) and left a consistent state;
**  - the two runs are the same motion, bit for bit: the same totals
**    (collisions, events, time, energy in and lost, the virial, ...) and
**    the same set of particles (position, velocity, species) over several
**    rebases, a dense periodic gas and the paper's box with its separator;
**    no overlap, the compartments' counts the same.  Only the time
**    integral of the kinetic tensor differs, by round-off (1e-12
**    relative): each rebase adds up m v (x) v afresh over the particles,
**    in the order of their numbers;
**  - the sort is a deterministic function of the state: a run saved
**    between two rebases and resumed is the same run, particle by
**    particle in the same order.
*/
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "check_sim.h"

static const char *path = "order_test.demon";

/* Run to `events` events exactly (a rebase due then is carried out). */
static dm_status run_to_events(dm_sim *s, uint64_t events) {
  dm_limits lim = {0};
  lim.events = events;
  return dm_run(s, &lim);
}

static int in_curve_order(const dm_sim *s) {
  for (long i = 1; i < s->n; i++)
    if (order_key(s->p[i - 1].cx, s->p[i - 1].cy) > order_key(s->p[i].cx, s->p[i].cy)) return 0;
  return 1;
}

/* Every cell's chunks hold particles of that cell, each lane naming the
   particle whose slot it is, and the cells hold every particle once; every
   chunk of a cell is full but its open one (the first beyond its home, or
   the home), and a home left empty has nothing beyond it. */
static int cells_whole(const dm_sim *s) {
  const cellgrid *g = &s->cells;
  long filed = 0;
  for (long c = 0; c < (long)g->nx * g->ny; c++)
    for (int32_t k = (int32_t)c; k >= 0; k = g->chunks[k].next) {
      int32_t open = g->chunks[c].next >= 0 ? g->chunks[c].next : (int32_t)c;
      if (k != open && g->chunks[k].n != LANES) return 0;
      for (int l = 0; l < g->chunks[k].n; l++) {
        int32_t j = g->chunks[k].id[l];
        if (j < 0 || j >= s->n || plan_cell(g, &s->p[j]) != c || s->b[j].slot != k * LANES + l ||
            ++filed > s->n)
          return 0;
      }
    }
  return filed == s->n;
}

/* How many particles have other numbers in a than in b. */
static long renumbered(const dm_sim *a, const dm_sim *b) {
  long k = 0;
  for (long i = 0; i < a->n; i++)
    k += memcmp(&a->b[i].x, &b->b[i].x, 4 * sizeof(double)) != 0;
  return k;
}

typedef struct {
  double x, y, vx, vy;
  int species;
} state;

static int by_state(const void *p, const void *q) {
  const state *a = p, *b = q;
  if (a->x != b->x) return a->x < b->x ? -1 : 1;
  if (a->y != b->y) return a->y < b->y ? -1 : 1;
  return memcmp(a, b, sizeof *a);
}

/* The same particles, bit for bit, whatever their numbers. */
static int same_set(const dm_sim *a, const dm_sim *b) {
  long n = dm_count(a);
  if (n != dm_count(b)) return 0;
  state *sa = calloc((size_t)n, sizeof *sa), *sb = calloc((size_t)n, sizeof *sb);
  int same = sa && sb;
  for (long i = 0; same && i < n; i++) {
    dm_particle(a, i, &sa[i].x, &sa[i].y, &sa[i].vx, &sa[i].vy, &sa[i].species);
    dm_particle(b, i, &sb[i].x, &sb[i].y, &sb[i].vx, &sb[i].vy, &sb[i].species);
  }
  if (same) {
    qsort(sa, (size_t)n, sizeof *sa, by_state);
    qsort(sb, (size_t)n, sizeof *sb, by_state);
    same = memcmp(sa, sb, (size_t)n * sizeof *sa) == 0;
  }
  free(sa);
  free(sb);
  return same;
}

/* The same totals, bit for bit, but for the time integral of the kinetic
   tensor, which agrees to round-off: it integrates the sum of m v (x) v
   over the particles, which each rebase adds up afresh (kin_recompute),
   in the order of the particles' numbers. */
static int same_totals(const dm_sim *a, const dm_sim *b) {
  dm_totals ta = *dm_totals_get(a), tb = *dm_totals_get(b);
  for (int i = 0; i < 2; i++)
    for (int j = 0; j < 2; j++) {
      double x = ta.kinetic_integral[i][j], y = tb.kinetic_integral[i][j];
      if (!(fabs(x - y) <= 1e-12 * (fabs(x) + fabs(y)))) return 0;
      ta.kinetic_integral[i][j] = tb.kinetic_integral[i][j] = 0;
    }
  return memcmp(&ta, &tb, sizeof ta) == 0;
}

static int same_counts(const dm_sim *a, const dm_sim *b) {
  long ca[16], cb[16];
  int nc = dm_ncompartments(a) * dm_nspecies(a);
  if (nc > 16 || nc != dm_ncompartments(b) * dm_nspecies(b)) return 0;
  dm_counts(a, ca);
  dm_counts(b, cb);
  return memcmp(ca, cb, (size_t)nc * sizeof *ca) == 0;
}

static void against_held(const char *name, check_setup *u, int rebases) {
  dm_sim *held = check_make(u), *sorted = check_make(u);
  if (!held || !sorted) {
    CHECK(0, "%s: made", name);
    dm_free(held);
    dm_free(sorted);
    return;
  }
  held->order_from = LONG_MAX;
  sorted->order_from = 1;
  uint64_t every = sorted->rebase_every;
  CHECK(run_to_events(held, every) == DM_OK && run_to_events(sorted, every) == DM_OK,
        "%s: ran to the first rebase", name);
  CHECK(in_curve_order(sorted), "%s: after the rebase the particles follow the curve", name);
  long moved = renumbered(held, sorted);
  CHECK(moved > 0, "%s: the sort renumbered %ld of %ld particles", name, moved, dm_count(sorted));
  CHECK(ev_first_bad_plan(sorted) < 0, "%s: every plan holds under the new numbers", name);
  CHECK(cells_whole(sorted), "%s: the cells hold every particle once, each lane its own", name);
  CHECK(same_set(held, sorted) && same_totals(held, sorted),
        "%s: at the rebase, the same particles and totals as the run that kept its numbers", name);
  int same = 1;
  for (int k = 2; k <= rebases && same; k++) {
    uint64_t at = (uint64_t)k * every + (uint64_t)k * 7;   /* a little past each rebase */
    same = run_to_events(held, at) == DM_OK && run_to_events(sorted, at) == DM_OK &&
           same_set(held, sorted) && same_totals(held, sorted) && same_counts(held, sorted);
  }
  CHECK(same, "%s: %d rebases on, still the same motion bit for bit (totals, particles, counts)",
        name, rebases);
  CHECK(dm_overlaps(sorted) == 0, "%s: no overlap", name);
  dm_free(held);
  dm_free(sorted);
}

/* Saved between rebases and resumed: the same particles in the same
   order, so the next sorts are the same too. */
static void across_checkpoint(check_setup *u) {
  dm_sim *a = check_make(u);
  if (!a) {
    CHECK(0, "checkpoint: made");
    return;
  }
  a->order_from = 1;
  uint64_t every = a->rebase_every;
  CHECK(run_to_events(a, every + every / 2) == DM_OK, "checkpoint: ran past a sort");
  char err[DM_ERR_MAX];
  CHECK(dm_save(a, path, err, sizeof err) == DM_OK, "checkpoint: saved (%s)", err);
  dm_sim *b = dm_load(path, err, sizeof err);
  CHECK(b != NULL, "checkpoint: loaded (%s)", b ? "" : err);
  if (b) {
    b->order_from = 1;
    int ok = run_to_events(a, 4 * every) == DM_OK && run_to_events(b, 4 * every) == DM_OK;
    CHECK(ok && check_same_particles(a, b) && check_same_totals(a, b),
          "checkpoint: resumed, two sorts on, the same run particle by particle");
    dm_free(b);
  }
  remove(path);
  dm_free(a);
}

int main(void) {
  check_setup u;
  check_setup_gas(&u, 1200, 0.3, 1);
  for (int k = 0; k < 4; k++) u.alpha[k] = 0.95;
  u.c.seed = 11;
  against_held("dense", &u, 5);
  check_setup_paper(&u, 1000, 3, 0.9, 5);
  against_held("paper", &u, 5);
  across_checkpoint(&u);
  return check_done();
}
