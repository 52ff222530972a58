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
** leave a compartment of population n.
**
** Boundaries are the distinct x of the separators, sorted; compartment c
** lies between boundary c - 1 and boundary c (the sides closing the
** first and the last), or, with periodic sides, compartment 0 wraps round
** from the last boundary to the first.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"

/* The distinct separator positions: bounds[0 .. nb-1]. */
static int bounds(const dm_sim *s, double *out) {
  int n = 0;
  for (int k = 0; k < s->nsep; k++)
    if (k == 0 || s->sep[k].x != s->sep[k - 1].x) out[n++] = s->sep[k].x;
  return n;
}

static int ring(const dm_sim *s) { return s->walls[DM_LEFT].kind == DM_WALL_PERIODIC; }

/* Is height y at boundary x open (no separator there)? */
static int open_at(const dm_sim *s, double x, double y) {
  for (int k = 0; k < s->nsep; k++)
    if (s->sep[k].x == x && y >= s->sep[k].y_from && y <= s->sep[k].y_to) return 0;
  return 1;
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
  if (ring(s) && dist < -0.5 * s->width) dist += s->width;   /* round the ring */
  double dt = dist / fabs(b->vx);
  if (dt < 0) dt = 0;
  if (!open_at(s, xb, fly_y(b, dt, s->gravity))) return NEVER; /* a face comes first */
  return b->t + dt;
}

/* Close the time accumulator of compartment c at the current time. */
static void tally_time(dm_sim *s, int c) {
  long n = s->comp_total[c];
  if (s->flux_time && n >= 0 && n <= s->flux_nmax) s->flux_time[c * (s->flux_nmax + 1) + n] +=
      dm_time(s) - s->comp_since[c];
  s->comp_since[c] = dm_time(s);
}

/* Particle i goes through its gate now: into the next compartment the way
   it moves. */
void gate_cross(dm_sim *s, int32_t i) {
  plan *p = &s->p[i];
  int to, k = s->b[i].species, ns = s->nspecies, from = p->comp;
  gate_time(s, &s->b[i], from, &to);
  long n = s->comp_total[from];
  if (s->flux_out && n <= s->flux_nmax)
    s->flux_out[((size_t)from * ns + k) * (s->flux_nmax + 1) + n] += 1;
  tally_time(s, from);
  tally_time(s, to);
  s->comp_count[from * ns + k]--;
  s->comp_count[to * ns + k]++;
  s->comp_total[from]--;
  s->comp_total[to]++;
  p->comp = (int16_t)to;
  s->tot.gate_crossings++;
}

/* After any change of particles or geometry: every particle's compartment
   from its position (unless keep_comps: a loaded checkpoint has them), the
   populations counted, the flux accumulators emptied and sized for the
   present N.  Particles are at the current time.  -1: out of memory; -2:
   a compartment out of range (a bad checkpoint). */
int gates_rebuild(dm_sim *s, int keep_comps) {
  int nc = dm_ncompartments(s), ns = s->nspecies;
  gates_free(s);
  s->gate_col = calloc((size_t)s->cells.nx, 1);
  s->gate_x = malloc((size_t)(s->nsep + 1) * sizeof *s->gate_x);
  s->comp_count = calloc((size_t)nc * ns, sizeof *s->comp_count);
  s->comp_total = calloc((size_t)nc, sizeof *s->comp_total);
  s->comp_since = calloc((size_t)nc, sizeof *s->comp_since);
  s->flux_time = s->flux_out = NULL;
  s->flux_nmax = s->flux_on ? s->n : -1;
  if (s->flux_on) {
    s->flux_time = calloc((size_t)nc * (s->flux_nmax + 1), sizeof *s->flux_time);
    s->flux_out = calloc((size_t)nc * ns * (s->flux_nmax + 1), sizeof *s->flux_out);
  }
  if (!s->gate_col || !s->gate_x || !s->comp_count || !s->comp_total || !s->comp_since ||
      (s->flux_on && (!s->flux_time || !s->flux_out)))
    return -1;
  s->ngates = bounds(s, s->gate_x);
  s->ncomp = nc;
  /* A gate can only be crossed from a column the boundary runs through
     (or touches: a boundary on a cell edge marks both columns). */
  for (int k = 0; k < s->ngates; k++)
    for (int side = -1; side <= 1; side += 2) {
      double x = s->gate_x[k] + side * 1e-9 * s->width;
      int c = (int)floor(x / s->cells.wx);
      if (c >= 0 && c < s->cells.nx) s->gate_col[c] = 1;
    }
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

void gates_free(dm_sim *s) {
  free(s->gate_col);
  free(s->gate_x);
  free(s->comp_count);
  free(s->comp_total);
  free(s->comp_since);
  free(s->flux_time);
  free(s->flux_out);
}

/* ** Public face ********************************************************** */

void dm_counts(const dm_sim *s, long *counts) {
  memcpy(counts, s->comp_count, (size_t)dm_ncompartments(s) * s->nspecies * sizeof *counts);
}

long dm_flux_nmax(const dm_sim *s) { return s->flux_nmax; }

dm_status dm_flux_enable(dm_sim *s, int on) {
  int was = s->flux_on;
  s->flux_on = on != 0;
  if (was == s->flux_on) return DM_OK;
  /* the kept counts and every particle's compartment stay as they are */
  if (gates_rebuild(s, 1)) {
    s->flux_on = was;
    return sim_fail(s, DM_ENOMEM, "out of memory");
  }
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
  for (int c = 0; c < nc; c++) s->comp_since[c] = dm_time(s);
}
