/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** chain_internal.h — what chain.c and chain_sample.c share: the chain as
** the solver keeps it.
**
** The states of the windows are numbered layer after layer (i = 0..n1),
** j increasing inside a layer: state (i, j) is number first[i] + j - jlo[i].
** The rates are kept per numbered state, with every jump that would leave
** the windows already set to 0, so a positive rate always leads to a state.
*/
#ifndef DEMON_CHAIN_INTERNAL_H
#define DEMON_CHAIN_INTERNAL_H

#include <stdarg.h>
#include <stdio.h>
#include "chain.h"
#include "util/budget.h"

struct mc_chain {
  int n1, n2;
  long lattice, nstates;
  int *jlo, *jhi;                 /* n1 + 1 each */
  long *first;                    /* n1 + 2: first[n1 + 1] = nstates */
  double *up1, *down1, *up2, *down2;   /* per numbered state */
};

static inline long mc_layer_size(const mc_chain *c, int i) { return c->jhi[i] - c->jlo[i] + 1; }

static inline int mc_window_has(const mc_chain *c, int i, int j) {
  return i >= 0 && i <= c->n1 && j >= c->jlo[i] && j <= c->jhi[i];
}

/* The number of state (i, j), which must be in the windows. */
static inline long mc_state(const mc_chain *c, int i, int j) { return c->first[i] + j - c->jlo[i]; }

static inline long mc_lattice_index(const mc_chain *c, int i, int j) {
  return (long)i * (c->n2 + 1) + j;
}

static inline double mc_out_rate(const mc_chain *c, long s) {
  return c->up1[s] + c->down1[s] + c->up2[s] + c->down2[s];
}

/* Every numbered state s of layer i, with its j. */
#define MC_FOR_LAYER(c, i, s, j) \
  for (long s = (c)->first[i], j = (c)->jlo[i]; s < (c)->first[(i) + 1]; s++, j++)

static inline mc_status mc_fail(mc_status st, char *err, size_t errlen, const char *fmt, ...) {
  if (err && errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return st;
}

/* The states the chain can go to from the numbered states where
   mark[s] = 1 (forward), or can come from (backward), marked 1 too;
   -1 if out of memory. */
int mc_reach(const mc_chain *c, unsigned char *mark, int forward);

/* The target (lattice-wide) as a mark per numbered state, in a new array;
   MC_EUNREACHABLE if some state of the windows cannot reach it. */
mc_status mc_target_marks(const mc_chain *c, const unsigned char *target, unsigned char **out,
                          char *err, size_t errlen);

#endif
