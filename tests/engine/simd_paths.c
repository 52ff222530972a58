/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** simd_paths.c — the candidate search gives the same run on every
** instruction set, to the last bit.
**
** Each path the processor runs (AVX-512, AVX2, the portable one) carries
** out the same runs: the paper's set-up; a mixture of two diameters and
** masses under gravity, with a separator whose tip the grains go round;
** a dense elastic gas.  Every particle (position, velocity, counters) and
** every running total must be the same bit for bit as on the portable
** path: the paths do the same arithmetic in the same order and break ties
** by particle number, so any difference is a defect.  A path that does not
** run here is named and skipped (the portable one always runs).
*/
#include "check.h"

static void setup_gravity_mixture(check_setup *u) {
  check_setup_paper(u, 300, 2, 0.85, 7);
  u->sp[1].diameter = 0.6;
  u->c.gravity = 0.004;   /* v0^2 / 2g = 125: grains reach the tip */
  u->c.walls[DM_TOP].kind = DM_WALL_ELASTIC;
  u->sep[0].y_from = 0.3 * u->c.height;
  u->sep[0].y_to = u->c.height;
}

typedef struct {
  const char *name;
  void (*setup)(check_setup *u);
  uint64_t collisions;
} workload;

static void setup_paper(check_setup *u) { check_setup_paper(u, 400, 3, 0.9, 3); }
static void setup_dense(check_setup *u) { check_setup_gas(u, 500, 0.35, 1); }

static const workload workloads[] = {
  {"the paper's set-up", setup_paper, 60000},
  {"a mixture of two diameters under gravity, with a separator", setup_gravity_mixture, 60000},
  {"a dense elastic gas", setup_dense, 60000},
};

int main(void) {
  const char *names[8];
  int npaths = dm_simd_paths(names, 8);
  CHECK(npaths >= 1 && !strcmp(names[npaths - 1], "scalar"), "the portable path always runs");
  printf("paths on this processor: ");
  for (int k = 0; k < npaths; k++) printf("%s%s", k ? ", " : "", names[k]);
  printf(" (known: %s)\n", dm_simd_known());
  CHECK(dm_simd_select("nosuch") == DM_EINVAL, "an unknown path is refused");
  for (size_t w = 0; w < sizeof workloads / sizeof workloads[0]; w++) {
    dm_sim *ref = NULL;
    for (int k = npaths - 1; k >= 0; k--) {   /* the portable path first */
      CHECK(dm_simd_select(names[k]) == DM_OK && !strcmp(dm_simd_name(), names[k]),
            "%s selected", names[k]);
      check_setup u;
      workloads[w].setup(&u);
      dm_sim *s = check_make(&u);
      if (!s) return 1;
      CHECK(check_run_collisions(s, workloads[w].collisions) == DM_OK, "%s, %s: runs: %s",
            workloads[w].name, names[k], dm_error(s));
      CHECK(dm_overlaps(s) == 0, "%s, %s: no overlap", workloads[w].name, names[k]);
      if (!ref) {
        ref = s;
        continue;
      }
      CHECK(check_same_particles(ref, s) && check_same_totals(ref, s),
            "%s: %s gives the run of the portable path, bit for bit (t = %.17g vs %.17g)",
            workloads[w].name, names[k], dm_time(s), dm_time(ref));
      dm_free(s);
    }
    dm_free(ref);
  }
  return check_done();
}
