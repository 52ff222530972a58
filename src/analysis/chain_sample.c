/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** chain_sample.c — Gillespie trajectories of the chain of chain.h.
**
** The exact stochastic simulation of a continuous-time Markov chain: in
** state s the chain waits an exponential time of rate out(s), the sum of
** its four rates, then makes the jump of kind k with probability
** rate_k/out(s).  GSL's mt19937 seeded with the walk's seed gives the same
** trajectory for the same seed on every machine.
*/
#include <math.h>
#include <stdlib.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include "chain_internal.h"

/* How often a walk looks at the interrupt flag. */
#define CHECK_EVERY 65536

typedef struct {
  const mc_chain *c;
  const mc_walk *w;
  gsl_rng *rng;
  double jumps;
} walker;

/* The state reached by one jump from s (whose out rate is positive). */
static long jump(walker *k, long s, int *i, int *j) {
  const mc_chain *c = k->c;
  const double rates[4] = {c->up1[s], c->down1[s], c->up2[s], c->down2[s]};
  double u = gsl_rng_uniform(k->rng) * mc_out_rate(c, s), sum = 0;
  int kind = -1;
  for (int q = 0; q < 4; q++)
    if (rates[q] > 0) {
      kind = q;                          /* the last possible one, if u rounds past the sum */
      sum += rates[q];
      if (u < sum) break;
    }
  const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
  *i += di[kind];
  *j += dj[kind];
  k->jumps++;
  return mc_state(c, *i, *j);
}

/* MC_OK to go on, or why not. */
static mc_status keep_going(const walker *k, char *err, size_t errlen) {
  if (k->jumps > k->w->max_jumps)
    return mc_fail(MC_ELIMIT, err, errlen, "the walk made more than %.0f jumps", k->w->max_jumps);
  if (fmod(k->jumps, CHECK_EVERY) == 0 && k->w->interrupt && *k->w->interrupt)
    return mc_fail(MC_EINTERRUPTED, err, errlen, "interrupted");
  return MC_OK;
}

static mc_status start_walk(walker *k, const mc_chain *c, const mc_walk *w, char *err, size_t errlen) {
  *k = (walker){c, w, NULL, 0};
  if (!mc_window_has(c, w->i, w->j))
    return mc_fail(MC_EINVAL, err, errlen, "start (%d, %d): not a state of the chain's windows", w->i, w->j);
  if (!(k->rng = gsl_rng_alloc(gsl_rng_mt19937))) return mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  gsl_rng_set(k->rng, w->seed);
  return MC_OK;
}

mc_status mc_sample(const mc_chain *c, const mc_walk *w, double time, double step, int *si,
                    int *sj, long nsamples, double *occupancy, double *jumps, char *err,
                    size_t errlen) {
  if (!(time > 0) || !isfinite(time) || !(step > 0) || !isfinite(step))
    return mc_fail(MC_EINVAL, err, errlen, "time and step: expected finite numbers > 0");
  if (nsamples != (long)floor(time / step) + 1)
    return mc_fail(MC_EINVAL, err, errlen, "expected room for floor(time/step) + 1 = %ld samples",
                   (long)floor(time / step) + 1);
  walker k;
  mc_status st = start_walk(&k, c, w, err, errlen);
  if (st) return st;
  for (long q = 0; q < c->lattice; q++) occupancy[q] = 0;
  int i = w->i, j = w->j;
  long s = mc_state(c, i, j), next = 0;
  double t = 0;
  for (;;) {
    double out = mc_out_rate(c, s);
    double leave = out > 0 ? t + gsl_ran_exponential(k.rng, 1 / out) : INFINITY;
    double until = leave < time ? leave : time;
    for (; next < nsamples && ((double)next * step < leave || leave >= time); next++) {
      si[next] = i;
      sj[next] = j;
    }
    occupancy[mc_lattice_index(c, i, j)] += until - t;
    if (leave >= time) break;
    t = leave;
    s = jump(&k, s, &i, &j);
    if ((st = keep_going(&k, err, errlen))) break;
  }
  *jumps = k.jumps;
  gsl_rng_free(k.rng);
  return st;
}

mc_status mc_passage_times(const mc_chain *c, const mc_walk *w, const unsigned char *target,
                           long count, double *times, char *err, size_t errlen) {
  unsigned char *marks;
  mc_status st = mc_target_marks(c, target, &marks, err, errlen);
  if (st) return st;
  walker k;
  if ((st = start_walk(&k, c, w, err, errlen))) {
    util_free(marks);
    return st;
  }
  for (long n = 0; n < count && !st; n++) {
    int i = w->i, j = w->j;
    long s = mc_state(c, i, j);
    double t = 0;
    while (!marks[s] && !st) {
      t += gsl_ran_exponential(k.rng, 1 / mc_out_rate(c, s));
      s = jump(&k, s, &i, &j);
      st = keep_going(&k, err, errlen);
    }
    times[n] = t;
  }
  util_free(marks);
  gsl_rng_free(k.rng);
  return st;
}
