/*
** particles.c — particles and species: storage, free flight, and the
** running kinetic tensor.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"

/* Grow every per-particle array to hold at least n particles.  Done only
   between runs, never in the event loop. */
dm_status body_reserve(dm_sim *s, long n) {
  if (n <= s->cap) return DM_OK;
  long cap = s->cap ? s->cap : n;             /* exact at first, then doubling */
  while (cap < n) cap *= 2;
  /* bodies on cache-line boundaries: one line per particle */
  void *mem = NULL;
  if (posix_memalign(&mem, 64, (size_t)cap * sizeof(body))) return DM_ENOMEM;
  if (s->n) memcpy(mem, s->b, (size_t)s->n * sizeof(body));
  free(s->b);
  s->b = mem;
  plan *p = realloc(s->p, (size_t)cap * sizeof *p);
  if (!p) return DM_ENOMEM;
  s->p = p;
  if (cal_reserve(&s->cal, cap)) return DM_ENOMEM;
  s->cap = cap;
  return DM_OK;
}

/* Free flight: bring a particle's position forward to time t.  This is
   the only place positions move, so a field (gravity) would go here and
   in the flight-time functions of geometry.c and cells.c. */
void body_move_to(body *b, double t) {
  double dt = t - b->t;
  b->x += b->vx * dt;
  b->y += b->vy * dt;
  b->t = t;
}

double body_mass(const dm_sim *s, long i) {
  return s->species[s->b[i].species].mass;
}

/* The sum of m v (x) v over the particles is kept current, so that its
   exact time integral is a product at each event.  kin_add(s, i, -1)
   before a particle's velocity changes, kin_add(s, i, +1) after. */
void kin_add(dm_sim *s, long i, double sign) {
  const body *b = &s->b[i];
  double m = sign * body_mass(s, i);
  s->kin[0][0] += m * b->vx * b->vx;
  s->kin[0][1] += m * b->vx * b->vy;
  s->kin[1][1] += m * b->vy * b->vy;
  s->kin[1][0] = s->kin[0][1];
}

/* Recompute the kinetic tensor from scratch, removing the round-off that
   incremental updates collect over a long run. */
void kin_recompute(dm_sim *s) {
  memset(s->kin, 0, sizeof s->kin);
  for (long i = 0; i < s->n; i++) kin_add(s, i, 1);
}
