/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** counting.c — the model's two counts, kept by the engine alone:
** collisions per particle and the asymmetry of two compartments.
**
** Collisions per particle: a collision counts once for each partner, so
** C collisions among N particles make 2 C / N per particle, and N x / 2
** collisions make x per particle.  The asymmetry of the Maxwell demon
** (Barrat & Trizac 2003): eps = (N - 2 N_left) / (2 N), for all the
** particles and for each species; N eps = sum_k N_k eps_k exactly in
** integers, since both sides are N/2 - N_left.
*/
#include <math.h>
#include "check.h"

static void per_particle_is_two_c_over_n(void) {
  CHECK(dm_per_particle(0, 10) == 0, "no collisions: 0 per particle");
  CHECK(dm_per_particle(5, 10) == 1, "5 collisions among 10: each partner once, 1 each");
  CHECK(dm_per_particle(3, 4) == 1.5, "3 among 4: 6 partners, 1.5 each");
  CHECK(dm_per_particle(7, 0) == 0, "no particles: 0, not a division by zero");
  CHECK(dm_collisions_for(1, 10) == 5, "1 per particle among 10 is 5 collisions");
  CHECK(dm_collisions_for(3, 7) == 10.5, "3 per particle among 7 is 10.5 (not rounded)");
  for (long n = 1; n <= 1000; n += 37)   /* inverse of each other (x 2 and / 2 are exact) */
    CHECK(dm_per_particle((uint64_t)dm_collisions_for(2 * 13, n), n) == 26,
          "dm_per_particle undoes dm_collisions_for at N = %ld", n);
}

static void asymmetry_formula(void) {
  CHECK(dm_asymmetry_of(10, 5) == 0, "as many on each side: eps = 0");
  CHECK(dm_asymmetry_of(10, 0) == 0.5, "all on the right: eps = +1/2");
  CHECK(dm_asymmetry_of(10, 10) == -0.5, "all on the left: eps = -1/2");
  CHECK(dm_asymmetry_of(8, 2) == 0.25, "2 of 8 on the left: (8 - 4) / 16 = 1/4");
  CHECK(dm_asymmetry_of(0, 0) == 0, "no particles: eps = 0");
}

/* The paper's box has two compartments; a sim:asymmetry reads its exact
   populations. */
static void asymmetry_of_a_simulation(void) {
  check_setup u;
  check_setup_paper(&u, 200, 3, 0.9, 5);
  dm_sim *s = check_make(&u);
  if (!s) return;
  CHECK(check_run_collisions(s, 5000) == DM_OK, "the paper's box runs");
  long c[4];
  dm_counts(s, c);                            /* [compartment][species], heavy first */
  long n = c[0] + c[1] + c[2] + c[3], left = c[0] + c[1];
  double eps, heavy, light;
  CHECK(dm_asymmetry(s, -1, &eps) == DM_OK && eps == dm_asymmetry_of(n, left),
        "eps of all from the populations: %g", eps);
  CHECK(dm_asymmetry(s, 0, &heavy) == DM_OK && heavy == dm_asymmetry_of(c[0] + c[2], c[0]),
        "eps of the heavy species from its populations: %g", heavy);
  CHECK(dm_asymmetry(s, 1, &light) == DM_OK && light == dm_asymmetry_of(c[1] + c[3], c[1]),
        "eps of the light species from its populations: %g", light);
  double mixed = ((double)(c[0] + c[2]) * heavy + (double)(c[1] + c[3]) * light) / (double)n;
  CHECK(fabs(mixed - eps) <= 4 * 2.2e-16, "N eps = sum N_k eps_k: %.17g vs %.17g", mixed, eps);
  CHECK(dm_asymmetry(s, 2, &eps) == DM_EINVAL, "no third species");
  long removed;
  CHECK(dm_remove(s, -1, 0, -1, &removed) == DM_OK && removed == left, "empty the left");
  CHECK(dm_asymmetry(s, -1, &eps) == DM_OK && eps == 0.5, "all on the right: +1/2, got %g", eps);
  dm_free(s);
}

static void asymmetry_needs_two_compartments(void) {
  check_setup u;
  check_setup_gas(&u, 50, 0.05, 0);
  dm_sim *s = check_make(&u);
  if (!s) return;
  double eps = 7;
  CHECK(dm_asymmetry(s, -1, &eps) == DM_EINVAL && eps == 7, "one compartment: refused, untouched");
  dm_free(s);
  /* A wall with a window is two separators at one x: one boundary. */
  u.sep[0] = (dm_separator){0.5 * u.c.width, 0, 0.3 * u.c.height};
  u.sep[1] = (dm_separator){0.5 * u.c.width, 0.6 * u.c.height, u.c.height};
  u.c.nseparators = 2;
  s = check_make(&u);
  if (!s) return;
  CHECK(dm_ncompartments(s) == 2, "a window in one wall: 2 compartments, got %d", dm_ncompartments(s));
  CHECK(dm_asymmetry(s, -1, &eps) == DM_OK && fabs(eps) <= 0.5, "two compartments: eps = %g", eps);
  dm_free(s);
}

int main(void) {
  per_particle_is_two_c_over_n();
  asymmetry_formula();
  asymmetry_of_a_simulation();
  asymmetry_needs_two_compartments();
  return check_done();
}
