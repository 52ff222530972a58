/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** chain.h — continuous-time birth–death chains on a 2-D lattice, solved
** exactly: stationary law, mean first-passage times, entrance laws and
** mean residence times; and Gillespie trajectories of the same chain.
**
** The states are (i, j), i = 0..n1, j = 0..n2 (n2 = 0: a 1-D chain).  From
** (i, j) the chain jumps to (i+1, j) at rate up1, to (i-1, j) at rate
** down1, to (i, j+1) at rate up2, to (i, j-1) at rate down2.  Each layer i
** may keep only the window jlo(i) <= j <= jhi(i) of states; a jump out of
** the windows is dropped (the walls of the windows reflect).
**
** Lattice-wide arrays (rates in, laws and times out) have (n1+1)(n2+1)
** entries, state (i, j) at index i*(n2+1) + j, windows or not.
**
** Pure C and GSL: nothing here prints or exits.  Every function that can
** fail returns a status and writes the reason into err.
*/
#ifndef DEMON_CHAIN_H
#define DEMON_CHAIN_H

#include <signal.h>
#include <stddef.h>

typedef enum {
  MC_OK = 0,
  MC_EINVAL,        /* a parameter is out of its range */
  MC_ENOMEM,        /* out of memory, or more than MC_FACTOR_MAX_BYTES */
  MC_EREDUCIBLE,    /* the chain is not irreducible on its windows */
  MC_EUNREACHABLE,  /* a target set some state cannot reach */
  MC_ENUMERIC,      /* the numbers left the range of a double */
  MC_EINTERRUPTED,  /* *interrupt was set during a Gillespie run */
  MC_ELIMIT         /* a Gillespie run made more than its jumps allowed */
} mc_status;

#define MC_ERR_MAX 256
/* The dense factors of the solver take sum_i m_i^2 doubles (m_i: the
   window of layer i); beyond this they are refused rather than let the
   machine swap. */
#define MC_FACTOR_MAX_BYTES (2048.0 * 1024 * 1024)

typedef struct {
  int n1, n2;
  /* the rates, each a lattice-wide array; finite, >= 0, and 0 where the
     jump would leave the lattice (up1 at i = n1, down1 at i = 0, ...) */
  const double *up1, *down1, *up2, *down2;
  const int *jlo, *jhi;      /* n1+1 each, or both NULL: the whole lattice */
} mc_spec;

typedef struct mc_chain mc_chain;

/* Validates and copies the specification; NULL with *st and err set. */
mc_chain *mc_new(const mc_spec *spec, mc_status *st, char *err, size_t errlen);
void mc_free(mc_chain *c);

void mc_shape(const mc_chain *c, int *n1, int *n2);
long mc_lattice_size(const mc_chain *c);       /* (n1+1)(n2+1) */
long mc_window_size(const mc_chain *c);        /* the states in the windows */
int mc_in_window(const mc_chain *c, int i, int j);

/* The stationary law pi (lattice-wide, 0 outside the windows), and if
   logpi is not NULL its natural logarithm (-inf outside), which keeps the
   values below the smallest double.  *residual: the largest relative
   imbalance |inflow - outflow| / max(inflow, outflow) of a state, from
   log pi (about 1e-13; above 1e-8, MC_ENUMERIC).  MC_EREDUCIBLE if the
   chain is not irreducible. */
mc_status mc_stationary(const mc_chain *c, double *pi, double *logpi, double *residual,
                        char *err, size_t errlen);

/* target: lattice-wide, non-zero for the states of the target set (only
   those in the windows count).  tau: the mean first-passage time into the
   target from each state (0 on it, NAN outside the windows).
   MC_EUNREACHABLE if some state cannot reach the target. */
mc_status mc_mfpt(const mc_chain *c, const unsigned char *target, double *tau,
                  char *err, size_t errlen);

/* The law of the state by which the chain first enters the target, started
   from the law `from` (lattice-wide weights >= 0, normalised here).  into
   is lattice-wide (0 off the target); occupation, if not NULL, receives
   the mean time spent in each state before that entrance. */
mc_status mc_entrance(const mc_chain *c, const unsigned char *target, const double *from,
                      double *into, double *occupation, char *err, size_t errlen);

/* Residence times between two disjoint sets A and B: the chain alternates
   "entered A, coming from B" and "entered B, coming from A".  The entrance
   laws of that alternation (entrance_a on A, entrance_b on B, lattice-wide)
   are the fixed point of entering A from entrance_b, then B from
   entrance_a; time_a is the mean time from entering A to entering B,
   time_b the mean time back. */
typedef struct {
  double time_a, time_b;
  double *entrance_a, *entrance_b;   /* caller's lattice-wide arrays */
  int iterations;                    /* out: rounds to settle to 1e-13 in L1 */
} mc_residence;
mc_status mc_residence_times(const mc_chain *c, const unsigned char *a, const unsigned char *b,
                             mc_residence *r, char *err, size_t errlen);

/* ** Gillespie trajectories (chain_sample.c) **************************** */

typedef struct {
  int i, j;                      /* the starting state (in the windows) */
  unsigned long seed;            /* GSL's mt19937 */
  double max_jumps;              /* give up (MC_ELIMIT) past this many */
  const volatile sig_atomic_t *interrupt;   /* stop (MC_EINTERRUPTED) when set; may be NULL */
} mc_walk;

/* A trajectory of duration `time`, its state recorded at t = 0, step,
   2 step, ... (nsamples = floor(time/step) + 1 values in si, sj) and the
   exact time it spent in each state (occupancy, lattice-wide). */
mc_status mc_sample(const mc_chain *c, const mc_walk *w, double time, double step, int *si,
                    int *sj, long nsamples, double *occupancy, double *jumps, char *err,
                    size_t errlen);

/* count independent first-passage times from (w->i, w->j) into the target,
   one after the other from one random stream. */
mc_status mc_passage_times(const mc_chain *c, const mc_walk *w, const unsigned char *target,
                           long count, double *times, char *err, size_t errlen);

#endif
