/*
** particles.c — particles and species: storage, free flight, and the
** running kinetic tensor.
*/
#define _POSIX_C_SOURCE 200809L  /* posix_memalign */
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

/* How long until a body at height y, rising at vy, falls through height
   Y <= y (or is already below it, moving down: now)?  With g > 0 this
   always happens; with g = 0 only if it moves down. */
double flight_down_to(double y, double vy, double g, double Y) {
  double h = y - Y;
  if (h <= 0 && vy <= 0) return 0;
  if (g == 0) return vy < 0 ? h / -vy : NEVER;
  double disc = vy * vy + 2 * g * h;
  if (disc <= 0) return 0;                   /* sunk by round-off: now */
  double root = sqrt(disc);
  if (vy > 0) return (vy + root) / g;        /* up, over the top, down */
  return h > 0 ? 2 * h / (root - vy) : 0;
}

/* How long until a body at height y, rising at vy, reaches height Y >= y
   on its way up, or NEVER if its flight tops out below Y. */
double flight_up_to(double y, double vy, double g, double Y) {
  double d = Y - y;
  if (d <= 0 && vy >= 0) return 0;
  if (vy <= 0) return NEVER;
  if (g == 0) return d / vy;
  double disc = vy * vy - 2 * g * d;
  if (disc < 0) return NEVER;
  return 2 * d / (vy + sqrt(disc));
}

double body_mass(const dm_sim *s, long i) {
  return s->species[s->b[i].species].mass;
}

/* Recompute the kinetic tensor from scratch, removing the round-off that
   incremental updates collect over a long run. */
void kin_recompute(dm_sim *s) {
  memset(s->kin, 0, sizeof s->kin);
  memset(s->mom, 0, sizeof s->mom);
  s->mass = 0;
  for (long i = 0; i < s->n; i++) {
    kin_add(s, i, 1);
    s->mass += body_mass(s, i);
  }
}
