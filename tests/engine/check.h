/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** check.h — the smallest test harness: CHECK(cond, fmt, ...) records a
** pass or a failure with a message; check_done() prints the tally and
** gives the exit status.
*/
#ifndef DEMON_CHECK_H
#define DEMON_CHECK_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "demon.h"

static int check_passed, check_failed;

#define CHECK(cond, ...)                                             \
  do {                                                               \
    if (cond) check_passed++;                                        \
    else {                                                           \
      check_failed++;                                                \
      fprintf(stderr, "%s:%d: FAILED: ", __FILE__, __LINE__);        \
      fprintf(stderr, __VA_ARGS__);                                  \
      fputc('\n', stderr);                                           \
    }                                                                \
  } while (0)

static inline int check_done(void) {
  printf("%d passed, %d failed\n", check_passed, check_failed);
  return check_failed ? 1 : 0;
}

/* A one-species configuration to start from: n disks of diameter 1 and
   mass 1 in a periodic square box at the given packing, temperature 1. */
typedef struct {
  dm_config c;
  dm_species sp[4];
  double alpha[16];
  dm_separator sep[4];
} check_setup;

static inline void check_setup_gas(check_setup *u, long n, double packing, int periodic) {
  memset(u, 0, sizeof *u);
  snprintf(u->sp[0].name, DM_NAME_MAX, "disk");
  u->sp[0].mass = 1;
  u->sp[0].diameter = 1;
  u->sp[0].count = n;
  for (int k = 0; k < 16; k++) u->alpha[k] = 1;
  u->c.nspecies = 1;
  u->c.species = u->sp;
  u->c.restitution = u->alpha;
  u->c.width = u->c.height = sqrt((double)n * DM_PI / 4 / packing);
  u->c.temperature = 1;
  u->c.seed = 1;
  for (int k = 0; k < DM_NSIDES; k++) u->c.walls[k].kind = periodic ? DM_WALL_PERIODIC : DM_WALL_ELASTIC;
  u->c.separators = u->sep;
}

static inline dm_sim *check_make(check_setup *u) {
  char err[DM_ERR_MAX];
  dm_sim *s = dm_new(&u->c, err, sizeof err);
  if (!s) fprintf(stderr, "dm_new failed: %s\n", err);
  return s;
}

static inline dm_status check_run_collisions(dm_sim *s, uint64_t more) {
  dm_limits lim = {0};
  lim.collisions = dm_totals_get(s)->collisions + more;
  return dm_run(s, &lim);
}

/* ** Comparing runs ******************************************************** */

/* Every particle the same, bit for bit: position, velocity, species. */
static inline int check_same_particles(const dm_sim *a, const dm_sim *b) {
  if (dm_count(a) != dm_count(b)) return 0;
  for (long i = 0; i < dm_count(a); i++) {
    double pa[4], pb[4];
    int ka, kb;
    dm_particle(a, i, &pa[0], &pa[1], &pa[2], &pa[3], &ka);
    dm_particle(b, i, &pb[0], &pb[1], &pb[2], &pb[3], &kb);
    if (memcmp(pa, pb, sizeof pa) != 0 || ka != kb) return 0;
  }
  return 1;
}

/* Every total the same, bit for bit. */
static inline int check_same_totals(const dm_sim *a, const dm_sim *b) {
  return memcmp(dm_totals_get(a), dm_totals_get(b), sizeof(dm_totals)) == 0;
}

/* s saved to a checkpoint of its own (NAME-PID.demon, removed after) and
   loaded back: NULL, with the failure counted, if either step fails. */
static inline dm_sim *check_reload(const dm_sim *s, const char *name) {
  char path[96], err[DM_ERR_MAX] = "";
  snprintf(path, sizeof path, "%s-%ld.demon", name, (long)getpid());
  dm_sim *c = dm_save(s, path, err, sizeof err) == DM_OK ? dm_load(path, err, sizeof err) : NULL;
  remove(path);
  CHECK(c != NULL, "%s: save and load: %s", name, err);
  return c;
}

/* The momentum the gas gave the walls so far, the sides' and the
   separators' impulses added up into sum[2]; returns the sum of their
   sizes, the scale of that sum's round-off. */
static inline double check_walls_took(const dm_sim *s, double sum[2]) {
  const dm_totals *t = dm_totals_get(s);
  double scale = 0;
  sum[0] = sum[1] = 0;
  for (int k = 0; k < DM_NSIDES; k++)
    for (int a = 0; a < 2; a++) {
      sum[a] += t->wall_impulse[k][a];
      scale += fabs(t->wall_impulse[k][a]);
    }
  for (int k = 0; k < dm_nseparators(s); k++) {
    uint64_t faces[2], tips[2];
    double imp[2];
    dm_separator_stats(s, k, faces, tips, imp);
    for (int a = 0; a < 2; a++) {
      sum[a] += imp[a];
      scale += fabs(imp[a]);
    }
  }
  return scale;
}

/* ** Statistics helpers ***************************************************** */

/* The standard error of the mean of x[0..n-1], correlated samples, by
   blocking (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)): average
   neighbours pairwise again and again; the naive error of the block means
   grows until the blocks are longer than the correlation time and then
   stays flat.  Returns the largest estimate over the levels that keep at
   least min_blocks blocks (>= 8 is sensible): conservative, at the price
   of the noise of the estimate at the coarsest level, about
   1/sqrt(2 (min_blocks - 1)) relative.  x is left unchanged. */
static inline double check_blocked_se(const double *x, long n, long min_blocks) {
  if (n < 2) return INFINITY;
  double *b = malloc((size_t)n * sizeof *b);
  if (!b) return INFINITY;
  memcpy(b, x, (size_t)n * sizeof *b);
  double best = 0;
  for (long m = n; m >= min_blocks && m >= 2; m /= 2) {
    double mean = 0, var = 0;
    for (long i = 0; i < m; i++) mean += b[i];
    mean /= (double)m;
    for (long i = 0; i < m; i++) var += (b[i] - mean) * (b[i] - mean);
    var /= (double)(m - 1);
    double se = sqrt(var / (double)m);
    if (se > best) best = se;
    for (long i = 0; i < m / 2; i++) b[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
  }
  free(b);
  return best;
}

/* The Sonine coefficient a2 of the homogeneous cooling state in the first
   Sonine approximation (T. van Noije and M. Ernst, Granular Matter 1, 57
   (1998)), restitution a, dimension d. */
static inline double check_a2_sonine(double a, double d) {
  return 16 * (1 - a) * (1 - 2 * a * a) / (9 + 24 * d - a * (41 - 8 * d) + 30 * a * a * (1 - a));
}

static inline double check_mean(const double *x, long n) {
  double m = 0;
  for (long i = 0; i < n; i++) m += x[i];
  return n ? m / (double)n : 0;
}

/* The paper's box (Barrat & Trizac 2003) around whatever gas u holds:
   all restitutions alpha, saw-tooth floor and ceiling with v0 = 1, the
   sides as check_setup_gas left them, and a separator at x = S/2 from
   0.4 L up to the ceiling. */
static inline void check_setup_paper_box(check_setup *u, double alpha) {
  for (int k = 0; k < 4; k++) u->alpha[k] = alpha;
  u->c.walls[DM_BOTTOM].kind = u->c.walls[DM_TOP].kind = DM_WALL_SAWTOOTH;
  u->c.walls[DM_BOTTOM].v0 = u->c.walls[DM_TOP].v0 = 1;
  u->sep[0].x = 0.5 * u->c.width;
  u->sep[0].y_from = 0.4 * u->c.height;
  u->sep[0].y_to = u->c.height;
  u->c.nseparators = 1;
}

/* The paper's system: an equimolar binary mixture of n disks of diameter
   1, masses mass_ratio and 1 ("heavy", "light"), packing 0.015 in a
   square box with elastic sides, in the paper's box above. */
static inline void check_setup_paper(check_setup *u, long n, double mass_ratio, double alpha,
                                     unsigned long seed) {
  check_setup_gas(u, n, 0.015, 0);
  u->c.nspecies = 2;
  u->sp[0].mass = mass_ratio;
  u->sp[0].count = n / 2;
  snprintf(u->sp[0].name, DM_NAME_MAX, "heavy");
  snprintf(u->sp[1].name, DM_NAME_MAX, "light");
  u->sp[1].mass = 1;
  u->sp[1].diameter = 1;
  u->sp[1].count = n - n / 2;
  check_setup_paper_box(u, alpha);
  u->c.seed = seed;
}
#endif
