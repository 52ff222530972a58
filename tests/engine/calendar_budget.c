/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** calendar_budget.c — the calendar's memory is taken from the budget
** (util/budget.h) before it is allocated (issue 22: its buckets were
** allocated with plain malloc and charged only after the engine had made
** them, so a cap could not refuse them).
**
** What.  Under a budget that counts what it grants: a calendar of its own
** entries holds exactly cap entries' bytes; sizing its buckets for n
** particles takes the next power of two >= max(n, 16), plus the overflow
** list's head, 4 bytes each, plus util_alloc's header (at most 64 bytes:
** a size and malloc's alignment); freeing it gives every byte back.  Under
** a budget with no room left, growing the buckets is refused (-1) and the
** calendar goes on as it was.  A whole sim takes from the budget at
** least its struct, particles, cells and their edges, buckets and
** generator, and gives back all it took when freed; a change whose image
** of the state (to put back on failure) does not fit is refused as out of
** memory and leaves the sim as it was (the image was plain malloc before).
*/
#include <string.h>
#include "check.h"
#include "sim.h"
#include "util/budget.h"

static size_t live, cap = SIZE_MAX;

static int take(void *ud, size_t bytes) {
  (void)ud;
  if (bytes > cap - live) return 0;
  live += bytes;
  return 1;
}

static void give(void *ud, size_t bytes) {
  (void)ud;
  live -= bytes;
}

int main(void) {
  util_budget_install(take, give, NULL);

  calendar c;
  CHECK(cal_init(&c, 1000) == 0, "a calendar of 1000 entries");
  CHECK(live == 1000 * sizeof(plan), "its entries are taken from the budget: %zu bytes, expected %zu",
        live, 1000 * sizeof(plan));
  size_t before = live;
  CHECK(cal_rebuild(&c, 1000, 1.0) == 0, "buckets for 1000");
  size_t buckets = (1024 + 1) * sizeof(int32_t);
  CHECK(live - before >= buckets && live - before <= buckets + 64,
        "1024 buckets and the overflow's head take %zu bytes, expected %zu and a header", live - before,
        buckets);
  for (int32_t id = 0; id < 1000; id++) cal_set(&c, id, 0.5 * id);
  CHECK(cal_top(&c) == 0, "the soonest entry on top");

  /* No room left: growing the buckets is refused before anything is made. */
  cap = live;
  CHECK(cal_rebuild(&c, 5000, 1.0) == -1, "8192 buckets with no room are refused");
  CHECK(c.nbucket == 1024 && live == cap, "the refused calendar keeps its 1024 buckets (%ld), budget %zu",
        (long)c.nbucket, live);
  CHECK(cal_rebuild(&c, 1000, 1.0) == 0, "the same size needs nothing more");
  cap = SIZE_MAX;
  cal_free(&c);
  CHECK(live == 0, "a freed calendar gives back every byte (%zu left)", live);

  /* A whole sim takes from the budget all it holds, and gives it back. */
  check_setup u;
  check_setup_gas(&u, 3000, 0.2, 1);
  dm_sim *s = check_make(&u);
  CHECK(s != NULL, "a sim of 3000 disks");
  if (s) {
    size_t edges = ((size_t)s->cells.nx + (size_t)s->cells.ny + 2) * sizeof(double);
    size_t least = sizeof *s + (size_t)s->cap * (sizeof(body) + sizeof(plan)) +
                   (size_t)s->cells.ncap * sizeof(chunk) + ((size_t)s->cal.nbucket + 1) * sizeof(int32_t) +
                   edges + gsl_rng_mt19937->size;
    CHECK(live >= least, "its struct, particles, cells, edges, buckets and generator: %zu bytes "
          "taken, expected at least %zu", live, least);

    /* A change that keeps an image of the state to put back is refused,
       as out of memory, when the image does not fit; the sim goes on as
       it was. */
    dm_change change = {0};
    change.what = DM_CHANGE_FLUX;                  /* the flux tallies on */
    change.flux = 1;
    unsigned refused;
    double x0 = s->b[0].x, vx0 = s->b[0].vx;
    cap = live;
    CHECK(dm_set(s, &change, &refused) == DM_ENOMEM, "the flux tallies with no room for the image: out of memory");
    CHECK(strstr(dm_error(s), "image") != NULL, "the message says what did not fit: %s", dm_error(s));
    CHECK(!s->flux_on && live == cap && s->b[0].x == x0 && s->b[0].vx == vx0,
          "the refused change leaves the sim as it was (%zu bytes)", live);
    cap = SIZE_MAX;
    CHECK(dm_set(s, &change, &refused) == DM_OK && s->flux_on, "with room, the tallies are on: %s", dm_error(s));
    dm_free(s);
  }
  CHECK(live == 0, "a freed sim gives back every byte it took (%zu left)", live);
  return check_done();
}
