/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** regrid.c — the cell grid follows the gas as it gathers (cells.c,
** cell_better_grid; events.c, rebase), and nothing else changes.
**
**  - A gas that gathers: under gravity the disks settle in a layer over
**    the saw-tooth floor, a few scale heights T / (m g) thick in a box
**    much taller, so the density the particles see is several times the
**    mean (for an exponential profile, H / 2h of it).  By the first
**    rebases the cells have become smaller than the mean density chose,
**    and the run stays exact through the change: no overlap at any of the
**    checks, d(KE + PE) = injected - dissipated to round-off, and the
**    compartments' counts, kept by the gates of an opening at the floor
**    (whose columns the new grid marks anew), match the positions.
**  - A uniform gas keeps the grid the mean density chose, dilute and dense,
**    over tens of rebases: its crowding is 1 up to the noise of the counts,
**    which the 5% margin of the model's cost absorbs.
**  - A cell size the user asked for is never changed.
**  - Across a change of grid a run is the same bit for bit when it is cut
**    and saved to a checkpoint: before the change (the resumed run makes
**    the same change at the same rebase) and after it (the saved grid is
**    the changed one).
*/
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "check.h"

static const char *path = "regrid_test.demon";

/* The gravity layer of the check: 600 disks at packing 0.02 in a box
   three times as tall as wide, g = 0.05, a saw-tooth floor, alpha 0.95. */
static void setup_layer(check_setup *u, double cell_size) {
  check_setup_gas(u, 600, 0.02, 0);
  for (int k = 0; k < 4; k++) u->alpha[k] = 0.95;
  /* Twice as tall as wide: every cell has a chunk of its own (cells.c), so
     a gas gathered in a thin layer of a much taller box could not have
     finer cells within the memory bound. */
  u->c.height = 2 * u->c.width;
  u->c.width /= 2;               /* the same area, so the same packing */
  u->c.gravity = 0.05;
  u->c.walls[DM_BOTTOM].kind = DM_WALL_SAWTOOTH;
  u->c.walls[DM_BOTTOM].v0 = 1;
  u->sep[0].x = 0.5 * u->c.width;        /* a wall with an opening at the floor: */
  u->sep[0].y_from = 0.1 * u->c.height;  /* passages through it are gate events */
  u->sep[0].y_to = u->c.height;
  u->c.nseparators = 1;
  u->c.cell_size = cell_size;
}

/* The compartments' counts, kept by the gates, against the positions. */
static int counts_hold(const dm_sim *s) {
  long c[2], left = 0;
  double w, h;
  dm_box(s, &w, &h);
  dm_counts(s, c);
  for (long i = 0; i < dm_count(s); i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    left += x < 0.5 * w;
  }
  return c[0] == left && c[1] == dm_count(s) - left;
}

static int same_run(const dm_sim *a, const dm_sim *b) {
  return dm_time(a) == dm_time(b) && check_same_totals(a, b) && check_same_particles(a, b);
}

static void gathering_gas(void) {
  check_setup u;
  setup_layer(&u, 0);
  dm_sim *s = check_make(&u);
  if (!s) return;
  double l0 = dm_cell_size(s), e0 = dm_kinetic_energy(s) + dm_potential_energy(s);
  for (int c = 0; c < 20; c++) {
    CHECK(check_run_collisions(s, 5000) == DM_OK, "run: %s", dm_error(s));
    CHECK(dm_overlaps(s) == 0, "no disk overlaps a disk or cuts a wall: %ld", dm_overlaps(s));
    CHECK(counts_hold(s), "the gates' counts of each compartment match the positions");
  }
  CHECK(dm_totals_get(s)->gate_crossings > 0, "disks pass the opening (%llu times)",
        (unsigned long long)dm_totals_get(s)->gate_crossings);
  double l1 = dm_cell_size(s);
  CHECK(l1 < 0.9 * l0, "the layer over the floor makes the cells smaller: %.4g from %.4g", l1, l0);
  /* the budget of docs/performance.md: two 64-byte records, at most 112
     bytes of chunks counted at the rebase that chose the grid, the
     calendar's buckets */
  CHECK(dm_bytes_per_particle(s) <= 256, "the gathered gas keeps to 256 bytes a particle: %zu",
        dm_bytes_per_particle(s));
  const dm_totals *t = dm_totals_get(s);
  double e1 = dm_kinetic_energy(s) + dm_potential_energy(s);
  CHECK(fabs((e1 - e0) - (t->energy_in - t->energy_lost)) <
            1e-10 * (e0 + t->energy_in + t->energy_lost),
        "through the change of grid, d(KE+PE) %.17g = in - lost %.17g", e1 - e0,
        t->energy_in - t->energy_lost);
  dm_free(s);
}

static void uniform_gas(const char *label, double packing, uint64_t collisions) {
  check_setup u;
  check_setup_gas(&u, 1024, packing, 1);
  dm_sim *s = check_make(&u);
  if (!s) return;
  double l0 = dm_cell_size(s);
  for (int c = 0; c < 10; c++) {
    CHECK(check_run_collisions(s, collisions / 10) == DM_OK, "%s: run: %s", label, dm_error(s));
    CHECK(dm_cell_size(s) == l0, "%s: a uniform gas keeps its grid (cell %.17g, was %.17g)", label,
          dm_cell_size(s), l0);
  }
  dm_free(s);
}

static void user_size(void) {
  check_setup u;
  setup_layer(&u, 6.0);
  dm_sim *s = check_make(&u);
  if (!s) return;
  double l0 = dm_cell_size(s);
  CHECK(check_run_collisions(s, 100000) == DM_OK, "run: %s", dm_error(s));
  CHECK(dm_cell_size(s) == l0 && l0 >= 6.0, "the cell size asked for stays (%.17g, was %.17g)",
        dm_cell_size(s), l0);
  dm_free(s);
}

/* Save at `at` collisions, load, run both to `end`: the same run. */
static void resumed(uint64_t at, uint64_t end, const char *when) {
  check_setup u;
  setup_layer(&u, 0);
  dm_sim *whole = check_make(&u), *cut = check_make(&u);
  if (!whole || !cut) return;
  double l0 = dm_cell_size(whole);
  char err[DM_ERR_MAX];
  CHECK(check_run_collisions(cut, at) == DM_OK, "%s: run: %s", when, dm_error(cut));
  int changed_before = dm_cell_size(cut) != l0;
  CHECK(dm_save(cut, path, err, sizeof err) == DM_OK, "%s: save: %s", when, err);
  dm_free(cut);
  cut = dm_load(path, err, sizeof err);
  CHECK(cut != NULL, "%s: load: %s", when, err);
  if (!cut) {
    dm_free(whole);
    return;
  }
  CHECK(check_run_collisions(cut, end - at) == DM_OK, "%s: resumed run: %s", when, dm_error(cut));
  CHECK(check_run_collisions(whole, end) == DM_OK, "%s: whole run: %s", when, dm_error(whole));
  CHECK(dm_cell_size(whole) != l0, "%s: the grid changed within the run", when);
  CHECK(changed_before == (strcmp(when, "after the change") == 0),
        "%s: the checkpoint was taken %s", when, when);
  CHECK(same_run(whole, cut), "%s: a run saved and resumed %s is the same bit for bit", when,
        when);
  dm_free(whole);
  dm_free(cut);
  remove(path);
}

int main(void) {
  gathering_gas();
  uniform_gas("dilute", 0.015, 200000);
  uniform_gas("dense", 0.3, 200000);
  user_size();
  resumed(100, 60000, "before the change");
  resumed(60000, 100000, "after the change");
  return check_done();
}
