/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** gates.c — compartments as the engine keeps them: exact populations, and
** the flux of particles through the openings.
**
** A particle changes compartment only when its centre crosses a
** compartment boundary (the x of a separator) where the separator is not:
** through an opening.  That crossing is an event of its own, a "gate",
** like a cell crossing: it changes no velocity, so nothing is predicted
** anew.  Each particle knows its compartment (plan.comp); the engine keeps
** the population of every compartment per species, exact at every
** instant, and for the flux function of Eggers' picture it accumulates,
** for every compartment c and population n:
**     time_at[c][n]        the time c has held exactly n particles
**     out[c][k][n]         crossings of species k out of c while it held n
** so that F_c(n) = out / time_at is the measured rate at which particles
** leave a compartment of population n.  With at most two species it also
** keeps the joint tallies, by the pair (a, b) of populations of species 1
** and 2:
**     joint_time[c][a][b]  the time c has held exactly (a, b)
**     joint_out[c][k][a][b] crossings of species k out of c while it held (a, b)
** which give the two-species flux map F_k(a, b) = joint_out / joint_time.
**
** Apart from the flux tallies, always kept: per compartment and species
** (a "share", sim.h), the grains that left through each boundary, the
** exact time integral of sum m v (x) v and the collisional virial.
**
** Boundaries are the distinct x of the separators, sorted; compartment c
** lies between boundary c - 1 and boundary c (the sides closing the
** first and the last), or, with periodic sides, compartment 0 wraps round
** from the last boundary to the first.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/budget.h"

static int ring(const dm_sim *s) { return s->walls[DM_LEFT].kind == DM_WALL_PERIODIC; }

/* Is height y at boundary x open (no separator there)? */
static int open_at(const dm_sim *s, double x, double y) {
  for (int k = 0; k < s->nsep; k++)
    if (s->sep[k].x == x && y >= s->sep[k].y_from && y <= s->sep[k].y_to) return 0;
  return 1;
}

/* Round the ring, how far a disk of compartment comp has to go to the
   boundary it heads for, `dist` along its way as the plain difference of
   the two x.  Compartment c runs to the right from its left boundary
   (gate c - 1, or the last for c = 0) to gate c, a width w: along the ring
   the boundary ahead is about 0 to w away (a round-off more, for a disk
   that has just come in through the other end).  A distance round the
   ring nearer W, a round-off short of a full turn, is a disk a round-off
   past the boundary it heads for: it crosses now (0, as in a box, where
   such a distance is negative); the two are told apart halfway between
   w and W.  With one gate the ring is one compartment, whose two ends are
   the one boundary: a disk on it, to 1e-9 of the ring, has just crossed it
   and goes round (never a distance of 0 or of a round-off, which would
   cross it again at once, for ever). */
static double ring_distance(const dm_sim *s, int comp, double dist) {
  double W = s->width;
  int nb = s->ngates;
  double d = fmod(dist, W);
  if (nb == 1) return d > 1e-9 * W ? d : d + W;
  if (d < 0) d += W;
  double left = s->gate_x[comp > 0 ? comp - 1 : nb - 1];
  double w = fmod(s->gate_x[comp] - left + W, W);
  return d <= 0.5 * (w + W) ? d : 0;
}

/* The next gate of body b, in compartment comp: its (local, absolute)
   time, and the compartment it leads to (*to). */
double gate_time(const dm_sim *s, const body *b, int comp, int *to) {
  *to = comp;
  int nb = s->ngates;
  if (nb == 0 || b->vx == 0) return NEVER;
  int nc = s->ncomp, right = b->vx > 0;
  int bi;                                    /* the boundary it heads for */
  if (right) {
    if (!ring(s) && comp == nc - 1) return NEVER;
    bi = comp < nb ? comp : 0;
    *to = (comp + 1) % nc;
  } else {
    if (!ring(s) && comp == 0) return NEVER;
    bi = comp > 0 ? comp - 1 : nb - 1;
    *to = (comp + nc - 1) % nc;
  }
  double xb = s->gate_x[bi];
  double dist = right ? xb - b->x : b->x - xb;
  if (ring(s)) dist = ring_distance(s, comp, dist);
  double dt = dist / fabs(b->vx);
  if (dt < 0) dt = 0;
  if (!open_at(s, xb, fly_y(b, dt, s->gravity))) return NEVER; /* a face comes first */
  return b->t + dt;
}

/* The joint tallies' states per compartment: (N_1 + 1)(N_2 + 1). */
static size_t joint_states(const dm_sim *s) {
  return (size_t)(s->joint_n1 + 1) * (size_t)(s->joint_n2 + 1);
}

/* The index of compartment c's present state (a, b) in its joint table,
   or -1 without joint tallies. */
static long joint_index(const dm_sim *s, int c) {
  if (!s->joint_time) return -1;
  long a = s->comp_count[c * s->nspecies], b = s->nspecies > 1 ? s->comp_count[c * s->nspecies + 1] : 0;
  if (a < 0 || a > s->joint_n1 || b < 0 || b > s->joint_n2) return -1;
  return a * (s->joint_n2 + 1) + b;
}

/* Close the time accumulators of compartment c at the current time. */
static void tally_time(dm_sim *s, int c) {
  long n = s->comp_total[c], q = joint_index(s, c);
  double held = dm_time(s) - s->comp_since[c];
  if (s->flux_time && n >= 0 && n <= s->flux_nmax) s->flux_time[c * (s->flux_nmax + 1) + n] += held;
  if (q >= 0) s->joint_time[c * joint_states(s) + (size_t)q] += held;
  s->comp_since[c] = dm_time(s);
}

/* A departure of species k from compartment c, in its present state. */
static void tally_out(dm_sim *s, int c, int k) {
  long n = s->comp_total[c], q = joint_index(s, c);
  if (s->flux_out && n <= s->flux_nmax)
    s->flux_out[((size_t)c * s->nspecies + k) * (s->flux_nmax + 1) + n] += 1;
  if (q >= 0) s->joint_out[((size_t)c * s->nspecies + k) * joint_states(s) + (size_t)q] += 1;
}

/* Particle i's kinetic share moves with it from one compartment to
   another, as its population does. */
static void move_share(dm_sim *s, int32_t i, int from, int to) {
  const body *b = &s->b[i];
  int k = b->species, ns = s->nspecies;
  double m = s->species[k].mass;
  share *q_from = &s->shares[from * ns + k], *q_to = &s->shares[to * ns + k];
  if (s->flux_on) {                  /* (b's velocity is the true one: events.c) */
    share_add(q_from, b->vx, b->vy, -m, s);
    q_from->mass -= m;
    share_add(q_to, b->vx, b->vy, m, s);
    q_to->mass += m;
  }
  if (b->vx > 0) q_from->right++;
  else q_from->left++;
}

/* Particle i goes through its gate now: into the next compartment the way
   it moves. */
void gate_cross(dm_sim *s, int32_t i) {
  plan *p = &s->p[i];
  int to, k = s->b[i].species, ns = s->nspecies, from = p->comp;
  gate_time(s, &s->b[i], from, &to);
  tally_out(s, from, k);
  tally_time(s, from);
  tally_time(s, to);
  move_share(s, i, from, to);
  s->comp_count[from * ns + k]--;
  s->comp_count[to * ns + k]++;
  s->comp_total[from]--;
  s->comp_total[to]++;
  p->comp = (int16_t)to;
  s->tot.gate_crossings++;
}

/* ** Shares: per compartment and species ********************************* */

/* Particle i, standing at the current time with its true velocity
   (kin_add). */
void share_kin_add(dm_sim *s, long i, double sign) {
  share_add(share_of(s, i), s->b[i].vx, s->b[i].vy, sign * body_mass(s, i), s);
}

/* Every share's kinetic integral brought to now. */
static void shares_flush(dm_sim *s) {
  if (!s->flux_on) return;
  for (int q = 0; q < s->nshares * s->nspecies; q++)
    share_advance(&s->shares[q], s->now, s->gravity, s->drag);
}

/* The present kinetic tensors, momenta and masses of the shares counted
   from the particles (which need not stand at the current time). */
static void shares_count(dm_sim *s) {
  for (int q = 0; q < s->nshares * s->nspecies; q++) {
    share *h = &s->shares[q];
    memset(h->kin, 0, sizeof h->kin);
    memset(h->mom, 0, sizeof h->mom);
    h->mass = 0;
    h->since = s->now;
  }
  double f = drag_velocity_factor(s);         /* the true velocities */
  for (long i = 0; i < s->n; i++) {          /* each at its own clock: its vy now */
    const body *b = &s->b[i];
    double m = body_mass(s, i), vy = fly_vy(b, s->now - b->t, s->gravity);
    share_add(share_of(s, i), f * b->vx, f * vy, m, s);
    share_of(s, i)->mass += m;
  }
}

/* After a change, and at a rebase to shed round-off: the integrals
   brought to now, the present tensors counted afresh. */
void shares_recompute(dm_sim *s) {
  if (!s->flux_on) return;
  shares_flush(s);
  shares_count(s);
}

/* Before the local clock goes back to zero (ev_rebase): integrals to now,
   and `since` measured from the new origin. */
void shares_rebase(dm_sim *s) {
  shares_flush(s);                   /* nothing without the flux: count() sets them */
  for (int q = 0; q < s->nshares * s->nspecies; q++) s->shares[q].since = 0;
}

static void gates_release(dm_sim *s);

/* The shares survive a rebuild while the compartments stay as many (a
   moved separator, particles added or removed); a new number of
   compartments starts them afresh.  -1: out of memory. */
static int shares_fit(dm_sim *s, int nc) {
  if (s->shares && s->nshares == nc) return 0;
  util_free(s->shares);
  s->shares = util_alloc((size_t)nc * s->nspecies, sizeof *s->shares);
  s->nshares = s->shares ? nc : 0;
  for (int q = 0; s->shares && q < nc * s->nspecies; q++) s->shares[q].since = s->now;
  return s->shares ? 0 : -1;
}

/* The joint tables, sized from the present species counts; none when
   flux is off or there are more than two species. */
static int joint_alloc(dm_sim *s, int nc) {
  s->joint_time = s->joint_out = NULL;
  s->joint_n1 = s->joint_n2 = -1;
  if (!s->flux_on || s->nspecies > 2) return 0;
  s->joint_n1 = s->species[0].count;
  s->joint_n2 = s->nspecies > 1 ? s->species[1].count : 0;
  size_t m = joint_states(s);
  s->joint_time = util_alloc((size_t)nc * m, sizeof *s->joint_time);
  s->joint_out = util_alloc((size_t)nc * s->nspecies * m, sizeof *s->joint_out);
  return s->joint_time && s->joint_out ? 0 : -1;
}

/* A gate can only be crossed from a column the boundary runs through
   (or touches: a boundary on a cell edge marks both columns), of a grid
   of nx columns of width wx. */
static void mark_gate_columns(const dm_sim *s, unsigned char *col, int nx, double wx) {
  for (int k = 0; k < s->ngates; k++)
    for (int side = -1; side <= 1; side += 2) {
      double x = s->gate_x[k] + side * 1e-9 * s->width;
      int c = (int)floor(x / wx);
      if (c >= 0 && c < nx) col[c] = 1;
    }
}

/* The gate columns of another grid, nx columns across (NULL if out of
   memory), for the caller to install with the grid. */
unsigned char *gates_columns_for(const dm_sim *s, int nx) {
  unsigned char *col = util_alloc((size_t)nx, 1);
  if (col) mark_gate_columns(s, col, nx, s->width / nx);
  return col;
}

/* After any change of particles or geometry: every particle's compartment
   from its position (unless keep_comps: a loaded checkpoint has them), the
   populations counted, the flux accumulators emptied and sized for the
   present N.  Particles are at the current time.  -1: out of memory; -2:
   a compartment out of range (a bad checkpoint). */
int gates_rebuild(dm_sim *s, int keep_comps) {
  int nc = dm_ncompartments(s), ns = s->nspecies;
  gates_release(s);
  s->gate_col = util_alloc((size_t)s->cells.nx, 1);
  s->gate_x = util_alloc((size_t)(s->nsep + 1), sizeof *s->gate_x);
  s->comp_count = util_alloc((size_t)nc * ns, sizeof *s->comp_count);
  s->comp_total = util_alloc((size_t)nc, sizeof *s->comp_total);
  s->comp_since = util_alloc((size_t)nc, sizeof *s->comp_since);
  s->flux_time = s->flux_out = NULL;
  s->flux_nmax = s->flux_on ? s->n : -1;
  if (s->flux_on) {
    s->flux_time = util_alloc((size_t)nc * (s->flux_nmax + 1), sizeof *s->flux_time);
    s->flux_out = util_alloc((size_t)nc * ns * (s->flux_nmax + 1), sizeof *s->flux_out);
  }
  if (!s->gate_col || !s->gate_x || !s->comp_count || !s->comp_total || !s->comp_since ||
      (s->flux_on && (!s->flux_time || !s->flux_out)) || joint_alloc(s, nc) || shares_fit(s, nc))
    return -1;
  s->ngates = geo_boundaries(s, s->gate_x);
  s->ncomp = nc;
  mark_gate_columns(s, s->gate_col, s->cells.nx, s->cells.wx);
  for (int c = 0; c < nc; c++) s->comp_since[c] = dm_time(s);
  if (!keep_comps)
    for (long i = 0; i < s->n; i++) s->p[i].comp = (int16_t)geo_compartment(s, s->b[i].x);
  for (long i = 0; i < s->n; i++) {
    int c = s->p[i].comp;
    if (c < 0 || c >= nc || s->b[i].species >= ns) return -2;
    s->comp_count[c * ns + s->b[i].species]++;
    s->comp_total[c]++;
  }
  return 0;
}

/* Everything a rebuild makes anew (the shares are kept: shares_fit). */
static void gates_release(dm_sim *s) {
  util_free(s->gate_col);
  util_free(s->gate_x);
  util_free(s->comp_count);
  util_free(s->comp_total);
  util_free(s->comp_since);
  util_free(s->flux_time);
  util_free(s->flux_out);
  util_free(s->joint_time);
  util_free(s->joint_out);
  s->joint_time = s->joint_out = NULL;
}

void gates_free(dm_sim *s) {
  gates_release(s);
  util_free(s->shares);
  s->shares = NULL;
  s->nshares = 0;
}

/* ** Public face ********************************************************** */

void dm_counts(const dm_sim *s, long *counts) {
  memcpy(counts, s->comp_count, (size_t)dm_ncompartments(s) * s->nspecies * sizeof *counts);
}

long dm_flux_nmax(const dm_sim *s) { return s->flux_nmax; }

/* What the joint tallies would take, in MB (at most two species). */
static double joint_megabytes(const dm_sim *s) {
  if (s->nspecies > 2) return 0;
  double n1 = (double)s->species[0].count, n2 = s->nspecies > 1 ? (double)s->species[1].count : 0;
  return 3.0 * 8 * (n1 + 1) * (n2 + 1) * dm_ncompartments(s) / 1e6;
}

dm_status dm_flux_enable(dm_sim *s, int on) {
  int was = s->flux_on;
  if (was == (on != 0)) return DM_OK;
  if (was) shares_flush(s);          /* their integrals stop here */
  s->flux_on = on != 0;
  /* the kept counts and every particle's compartment stay as they are */
  if (gates_rebuild(s, 1)) {
    s->flux_on = was;
    gates_rebuild(s, 1);             /* as it was (its tables were smaller) */
    return sim_fail(s, DM_ENOMEM, "out of memory for the flux tallies (%ld particles, %d "
                    "compartments; with two species the joint tallies take %.3g MB)", s->n,
                    dm_ncompartments(s), joint_megabytes(s));
  }
  if (!was) shares_count(s);         /* they go on from now */
  return DM_OK;
}

void dm_flux_get(const dm_sim *s, int c, int k, double *time_at, double *out) {
  if (!s->flux_on) return;
  long m = s->flux_nmax + 1;
  memcpy(time_at, s->flux_time + (size_t)c * m, (size_t)m * sizeof *time_at);
  /* the open interval since the last change counts too */
  long n = s->comp_total[c];
  time_at[n] += dm_time(s) - s->comp_since[c];
  for (long q = 0; q < m; q++) {
    double sum = 0;
    for (int j = 0; j < s->nspecies; j++)
      if (k < 0 || j == k) sum += s->flux_out[((size_t)c * s->nspecies + j) * m + q];
    out[q] = sum;
  }
}

void dm_flux_reset(dm_sim *s) {
  if (!s->flux_on) return;
  int nc = dm_ncompartments(s);
  memset(s->flux_time, 0, (size_t)nc * (s->flux_nmax + 1) * sizeof *s->flux_time);
  memset(s->flux_out, 0, (size_t)nc * s->nspecies * (s->flux_nmax + 1) * sizeof *s->flux_out);
  if (s->joint_time) {
    memset(s->joint_time, 0, (size_t)nc * joint_states(s) * sizeof *s->joint_time);
    memset(s->joint_out, 0, (size_t)nc * s->nspecies * joint_states(s) * sizeof *s->joint_out);
  }
  for (int c = 0; c < nc; c++) s->comp_since[c] = dm_time(s);
}

int dm_flux_joint(const dm_sim *s, long *n1, long *n2) {
  *n1 = s->joint_n1;
  *n2 = s->joint_n2;
  return s->joint_time != NULL;
}

void dm_flux_joint_get(const dm_sim *s, int c, double *time, double *out) {
  if (!s->joint_time) return;
  size_t m = joint_states(s);
  memcpy(time, s->joint_time + (size_t)c * m, m * sizeof *time);
  long q = joint_index(s, c);       /* the open interval since the last change */
  if (q >= 0) time[q] += dm_time(s) - s->comp_since[c];
  memset(out, 0, 2 * m * sizeof *out);
  memcpy(out, s->joint_out + (size_t)c * s->nspecies * m, s->nspecies * m * sizeof *out);
}

void dm_gate_crossings(const dm_sim *s, int c, int k, uint64_t *left, uint64_t *right) {
  const share *q = &s->shares[c * s->nspecies + k];
  *left = q->left;
  *right = q->right;
}

void dm_partial_pressure(const dm_sim *s, int c, int k, double kinetic_integral[2][2],
                         double virial[2][2]) {
  share q = s->shares[c * s->nspecies + k];
  if (s->flux_on) share_advance(&q, s->now, s->gravity, s->drag);   /* a copy: reading changes nothing */
  kinetic_integral[0][0] = q.kinetic[0];
  kinetic_integral[0][1] = kinetic_integral[1][0] = q.kinetic[1];
  kinetic_integral[1][1] = q.kinetic[2];
  memcpy(virial, q.virial, sizeof q.virial);
}
