/*
** check.h — the smallest test harness: CHECK(cond, fmt, ...) records a
** pass or a failure with a message; check_done() prints the tally and
** gives the exit status.
*/
#ifndef DEMON_CHECK_H
#define DEMON_CHECK_H
#include <stdio.h>
#include <string.h>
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
#endif
