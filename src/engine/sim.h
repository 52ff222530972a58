/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** sim.h — the engine's internals, shared by the files of src/engine/.
**
** How the engine works, in one paragraph.  Every particle carries its own
** clock: its position is stored at the time it was last touched, and it
** is moved only when it takes part in an event ("lazy positions").  Every
** particle also keeps its own next events — the soonest collision with a
** neighbour, the soonest wall, and the next crossing of a cell boundary —
** and the calendar orders the particles by the soonest of the three.  A
** predicted collision remembers its partner's velocity-change counter; if
** the partner's counter has moved on when the event comes up, the
** prediction is stale and is simply redone ("lazy invalidation").  Nothing
** is allocated while running.
**
** Prefixes: dm_ public (demon.h), and one per file for internals (the
** inline helpers of this header carry the prefix of the file they belong to):
**   body_/big_/kin_/flight_/fly_ particles.c   geo_ geometry.c   cal_ calendar.c
**   plate_ plate.c   cell_/plan_ cells.c   search_ search.c   coll_ collide.c   ev_/guard_ events.c   init_ init.c
**   gate_/gates_/share_/shares_ gates.c   fields_ fields.c   sim_ sim.c
**   order_ order.c   state_ state.c   (config.c, change.c and observe.c: dm_ only)
*/
#ifndef DEMON_SIM_H
#define DEMON_SIM_H

#include <gsl/gsl_poly.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdint.h>
#include "demon.h"

#define NEVER INFINITY

/* For the few hot helpers the compiler must not leave out of line. */
#if defined(__GNUC__)
#define DM_INLINE static inline __attribute__((always_inline))
#define DM_PREFETCH(address) __builtin_prefetch(address)
#else
#define DM_INLINE static inline
#define DM_PREFETCH(address) ((void)(address))
#endif

/* ** Particles ********************************************************** */

/* What the hot loops read, one cache line (64 bytes) per particle. */
typedef struct {
  double x, y;          /* position at the particle's clock t */
  double vx, vy;        /* velocity, constant between events */
  double t;             /* the particle's clock (local time, see dm_sim) */
  double t_last;        /* local time of its last collision (TC model) */
  uint32_t ncoll;       /* velocity changes so far: stale-event detector */
  uint16_t species;
  uint16_t mark;        /* scratch flag for dm_remove, kept zero */
  int32_t slot;         /* its lane in the cell grid: chunk LANES + lane */
  int32_t spare;
} body;

/* What a particle expects next, and its entry in the calendar: one cache
   line (64 bytes), so that an event reads two lines of its particle (this
   and the body), not three.  The calendar key is the soonest of the three
   times. */
enum { WALL_NONE = -1 };
/* Which way it leaves its cell, or through a gate (an opening, gates.c). */
enum { CROSS_XM = 0, CROSS_XP, CROSS_YM, CROSS_YP, CROSS_GATE };
/* cx of a particle not filed in any cell (while particles are placed). */
#define CELL_UNFILED UINT16_MAX
typedef struct {
  double t_coll;        /* soonest predicted collision, or NEVER */
  double t_wall;        /* soonest wall, separator face or tip */
  double t_cross;       /* next crossing: of its cell's boundary, or a gate */
  double key;           /* calendar: the time of its soonest event */
  int32_t partner;      /* the collision partner */
  uint32_t partner_ncoll; /* the partner's counter when predicted */
  int32_t next, prev;   /* calendar: its bucket list */
  int32_t where;        /* calendar: the list it is in, or unfiled */
  int16_t wall;         /* which wall (see geometry.c), or WALL_NONE */
  int16_t comp;         /* the compartment it is in */
  uint16_t cx, cy;      /* its cell's column and row (cell = cy nx + cx) */
  int8_t cross;         /* CROSS_* */
  int8_t spare[3];
} plan;
_Static_assert(sizeof(plan) == 64, "a plan and its calendar entry fill one cache line");

/* ** The event calendar (calendar.c): a bucket queue ******************** */

/* The calendar's entries are the particles' plans (only key, next, prev
   and where are its own); standing alone (tests), it owns its array. */
typedef struct {
  plan *node;           /* one per particle */
  int owned;            /* node allocated by cal_init (else the sim's) */
  int32_t *head;        /* nbucket lists, then the overflow list */
  long count, cap, nbucket;
  long nlisted;         /* entries in the bucket lists (not the overflow) */
  int64_t current;      /* the bucket being taken, counted from time 0 */
  double inv_width;     /* 1 / bucket width */
  int32_t top;          /* the soonest entry, once known (else < 0) */
} calendar;

/* ** The cell grid (cells.c) ******************************************** */

/* A cell's particles are kept as structure-of-arrays chunks of LANES
   lanes: each lane an exact copy of one particle's body (position, velocity
   and clock) with its radius and number, so that a search tests LANES
   candidates at once with no branch on their data (search.c).  The lanes
   of a chunk not in use hold NaN positions, which fail every comparison.
   Cell c's chunks form a list from its home, chunk c of the pool; only
   one of them, the first beyond the home or else the home, may be partly
   full (cells.c). */
enum { LANES = 4 };
typedef struct {
  double x[LANES], y[LANES];     /* position at local time 0 (cell_sync) */
  double vx[LANES], vy[LANES];   /* velocity there */
  double r[LANES];               /* its radius: contact at r_a + r_b */
  int32_t id[LANES];             /* the particle */
  int32_t next;                  /* the cell's next chunk, or -1 */
  int32_t n;                     /* lanes in use */
} __attribute__((aligned(32))) chunk;

/* A filed particle's slot (body.slot, never negative) as its chunk and
   its lane, in unsigned arithmetic: a shift and a mask. */
static inline int32_t slot_chunk(int32_t slot) { return (int32_t)((uint32_t)slot / LANES); }
static inline int slot_lane(int32_t slot) { return (int)((uint32_t)slot % LANES); }

typedef struct {
  int nx, ny;           /* cells per side */
  double wx, wy;        /* cell size */
  int periodic_x, periodic_y;
  chunk *chunks;        /* the pool of chunks, ncap of them: the nx ny
                           homes first, in the order of the cells */
  long ncap;
  long nhome;           /* the homes of the pool (nx ny when installed) */
  int32_t free_chunk;   /* the first unused chunk, linked by next */
  /* The cells' edges along each axis, edge[k] the low side of cell k and
     edge[n] the box's far side exactly; a side of the box that is not
     periodic is at -inf (edge[0]) or +inf (edge[n]), so that a particle
     never leaves through it: the exit time needs no test of where its
     cell is.  (nx + 1 and ny + 1 entries.) */
  double *xedge, *yedge;
  /* Can a disk meet a wall in the cell?  nx flags of the columns (a side,
     a separator's face or tip within reach), then ny of the rows (a floor
     or a ceiling, and the sweep of a plate, within reach): a cell is
     walled if its column or its row is (cell_walled).  In a cell that is
     not, a disk leaves the cell before it can touch any wall, so its
     wall is not searched until it enters a walled cell (events.c). */
  unsigned char *walled;
} cellgrid;
static inline int cell_walled(const cellgrid *g, int cx, int cy) {
  return g->walled[cx] | g->walled[g->nx + cy];
}

/* The particles of a cell one by one, outside the hot loop:
     for (cell_iter it = cell_begin(g, c); cell_more(&it); cell_step(&it))
       use cell_id(&it) */
typedef struct {
  const cellgrid *g;
  int32_t k;            /* the chunk, -1 at the end */
  int lane;
} cell_iter;
static inline cell_iter cell_begin(const cellgrid *g, int cell) {
  cell_iter it = {g, g->chunks[cell].n ? cell : -1, 0};   /* an empty home: nothing beyond */
  return it;
}
static inline int cell_more(const cell_iter *it) { return it->k >= 0; }
static inline int32_t cell_id(const cell_iter *it) { return it->g->chunks[it->k].id[it->lane]; }
static inline void cell_step(cell_iter *it) {
  if (++it->lane >= it->g->chunks[it->k].n) {
    it->k = it->g->chunks[it->k].next;
    it->lane = 0;
  }
}

/* ** The candidate search (search.c) *********************************** */

/* One particle's search for its soonest collision: its state at its own
   clock t0, and the soonest event found so far, dt after t0. */
typedef struct {
  double ax, ay, avx, avy;  /* position and velocity at its clock */
  double t0, r;             /* its clock and its radius */
  double half_gt, gt;       /* g t0 / 2 and g t0: a fall from local time 0 */
  double bound;             /* the soonest event found, from t0 */
  int32_t self, best;       /* the particle; the partner found, or -1 */
} probe;

/* The candidates of one chunk: the time from t0 at which each lane's
   particle would touch the prober's (its image shifted by sx, sy), NaN
   where it never will (separating, missing, or an empty lane), and the
   lanes whose time is <= bound as a bit mask.  Each instruction set has
   its own version, all with the same arithmetic in the same order, so
   that every path gives the same times to the last bit. */
/* The cells a search visits, each with the shift that brings its
   particles next to the prober across a periodic side.  Away from the
   sides no cell is shifted and the cells are a regular pattern of the
   grid, which the searches walk with loops of fixed length and nothing to
   subtract: the 3 x 3 block of rows `stride` (nx) apart from cell[0], its
   lower left (CELLS_BLOCK), or a line of three from cell[0], `stride` (1
   or nx) apart (CELLS_LINE); only a set near a side lists its cells, and
   its shifts if any (CELLS_LISTED; shifted = 0 when all are zero). */
enum { CELLS_LISTED, CELLS_BLOCK, CELLS_LINE };
typedef struct {
  int form, n, cell[9];
  int stride;
  int shifted;
  double sx[9], sy[9];
} cell_set;

/* A search over a set of cells, each chunk's lanes tested at once.  The
   _least searches compute every lane's time and keep a running minimum
   with no branch; the others look at the few lanes no later than the bound
   one by one, and refuse contacts through a separator.  Each instruction
   set has its own versions (search.c), all with the same arithmetic in the
   same order, so that every path gives the same run to the last bit.  The
   _falling ones are those under gravity. */
typedef void (*search_fn)(const dm_sim *s, probe *pr, const cell_set *cs);
extern search_fn search_flat, search_falling;
extern search_fn search_flat_least, search_falling_least;
/* Is the contact of a and b, dt after a's clock, through a separator?
   (b's image shifted by sx, sy; events.c) */
int ev_blocked(const dm_sim *s, const body *a, const body *b, double sx, double sy, double dt);

/* ** Geometry (geometry.c) ********************************************** */

/* Walls are numbered: 0..3 the sides; then 4 + 2k and 5 + 2k the left and
   right faces of separator k; then 4 + 2 nsep + 2k and 5 + 2 nsep + 2k the
   bottom and top tips of separator k. */
typedef struct {
  double x, y_from, y_to;
  int tip_from, tip_to;     /* is that end free (not on floor/ceiling)? */
  uint64_t hits_face[2], hits_tip[2];
  double impulse[2];        /* momentum given to the separator */
} separator;

/* ** The inelastic-collapse guard (events.c) ***************************
** Its window belongs to the simulation, not to a run: a run cut into
** chunks of any size sees the same windows as one long run. */

typedef struct {
  uint64_t window;          /* events per window; 0 = off */
  double min_fraction;      /* of the crossing time a window must advance */
  int automatic;            /* window = DM_GUARD_PER_PARTICLE N + DM_GUARD_BASE */
  uint64_t count;           /* events so far in the present window */
  double start;             /* the time when it began */
  uint64_t collisions;      /* the collisions when it began */
} collapse_guard;

/* ** Per compartment and species (gates.c) *****************************
** What the totals keep for the whole box, split by where and whose:
** compartment c, species k.  The kinetic tensor of the share is kept
** current like the box's (kin_add), and integrated lazily: only when it
** changes, or is read, is the piece since `since` added to the integral
** (exactly, as advance_to does for the box).  The kinetic tensors and the
** virials are kept while the flux is tallied (flux_on), the crossings
** always. */

typedef struct {
  double kin[3];            /* current sum of m v (x) v: xx, xy, yy */
  double mom[2];            /* current sum of m v (carried under gravity) */
  double mass;              /* sum of m */
  double since;             /* local time up to which `kinetic` is integrated */
  double kinetic[3];        /* exact time integral of kin: xx, xy, yy */
  double virial[2][2];      /* each partner's half of r_ij (x) dp_j */
  uint64_t left, right;     /* grains that left through the left / right boundary */
} share;

/* ** The simulation ***************************************************** */

struct dm_sim {
  /* species */
  int nspecies;
  dm_species *species;      /* count is kept current */
  double *alpha;            /* restitution, nspecies^2 (law[k].alpha) */
  dm_law *law;              /* the pairs' laws, nspecies^2; NULL: all constant */
  double *beta;             /* roughness (tangential restitution), nspecies^2 */
  int rough;                /* some beta > -1: collisions turn the spins */
  double *contact2;         /* squared contact distance, nspecies^2 */
  double *half_diameter;    /* nspecies */
  double max_diameter;

  /* particles */
  long n, cap;
  body *b;
  plan *p;
  double *spin;             /* angular velocities (rough disks), constant between events */

  /* geometry */
  double width, height;
  dm_wall walls[DM_NSIDES];
  double plate_cycles[DM_NSIDES]; /* a vibrating plate's phase at local time 0,
                               in cycles, in [0, 1) (plate.c) */
  int nsep;
  separator *sep;           /* sorted by x */

  /* machinery */
  calendar cal;
  cellgrid cells;
  double cell_size_request; /* 0 = automatic */
  int out_of_memory;        /* a crossing found no chunk (cells.c): dm_run stops */
  gsl_rng *rng;

  /* Time is kept as base + now, and `now` is brought back near zero every
     so often (ev_rebase) so that positions keep full precision. */
  double base, now;
  uint64_t rebase_every, events_since_rebase;
  long order_from;          /* sort the particles at rebases from this N on;
                               0: ORDER_FROM (events.c; tests set it lower) */

  double tc;                /* TC model duration, 0 = off */
  double gravity;           /* g >= 0, along -y */
  double drag;              /* plate friction gamma >= 0: dv/dt = -gamma v (0 = off) */
  double clock;             /* the local time of `now`: now itself without drag,
                               t(now) with it (see "Plate friction" below) */
  double kin[2][2];         /* current sum of m v (x) v, updated at each change */
  double mom[2];            /* current sum of m v */
  double mass;              /* sum of m */
  dm_totals tot;
  collapse_guard guard;     /* carried from run to run (events.c) */

  dm_fields *fields;        /* collisions feed it when attached (fields.c) */

  /* compartments (gates.c) */
  int ngates;
  int ncomp;                /* compartments (dm_ncompartments, kept here) */
  double *gate_x;           /* the distinct separator positions */
  unsigned char *gate_col;  /* per cell column: does a boundary run through it? */
  long *comp_count;         /* [c * nspecies + k] */
  long *comp_total;         /* [c] */
  double *comp_since;       /* when comp_total[c] last changed */
  int flux_on;              /* tally the flux function? */
  long flux_nmax;           /* populations 0 .. flux_nmax are tallied */
  double *flux_time;        /* [c][n] */
  double *flux_out;         /* [c][k][n] */
  /* the joint tallies, with flux on and at most two species: states
     (n1, n2) = (a, b) of compartment c at index a (joint_n2 + 1) + b */
  long joint_n1, joint_n2;  /* N_1 and N_2 at the last rebuild; -1: none */
  double *joint_time;       /* [c][a][b] */
  double *joint_out;        /* [c][k][a][b] */
  share *shares;            /* [c * nspecies + k] */
  int nshares;              /* compartments the shares were made for */

  char err[DM_ERR_MAX];
};

/* ** Free flight under gravity g >= 0 along -y (particles.c) ************
** Heights along a parabola y(t) = y + vy t - g t^2 / 2.  Every root is
** taken in the form that loses no digits, and "already there" (round-off)
** means "now". */

/* Position and vertical velocity of a body dt after its clock. */
static inline double fly_y(const body *b, double dt, double g) {
  return g == 0 ? b->y + b->vy * dt : b->y + (b->vy - 0.5 * g * dt) * dt;
}
static inline double fly_vy(const body *b, double dt, double g) { return b->vy - g * dt; }

double flight_down_to(double y, double vy, double g, double Y);
double flight_up_to(double y, double vy, double g, double Y);

/* ** Plate friction: flights that are straight lines in s ***************
** With a drag gamma (the friction of a slab's plates, docs/model.md) every
** velocity decays between events as e^(-gamma t), the same factor for
** every disk, so that a disk's flight from (x, v) at time t_0 is
**     x(t) = x + v (1 - e^(-gamma (t - t_0))) / gamma,
** a straight line in the flight variable s(t) = (1 - e^(-gamma t)) / gamma
** (t the local time), walked at the velocity u = v e^(gamma t_0) that the
** disk would have had at local time 0.  With drag on, the engine therefore
** keeps its local clock in s, not in t: `now`, the particles' clocks, the
** plans' times and the calendar's keys are values of s, and a body's
** velocity is its u.  Every prediction — pairs, walls, tips, cells, gates,
** the vector search — is then the straight-line one, unchanged; s never
** reaches 1 / gamma, and an event predicted there never happens (the disks
** have come to rest first).  What is physical is reckoned where it is
** needed: the true velocity is v = f u, with f = 1 - gamma s = e^(-gamma t)
** the decay since local time 0, so a rule that changes velocities (a
** collision, a wall) works on the true ones (made true before it, brought
** back after), the kinetic tensor is kept true at `now`, and the time is
** t(s) = -log1p(-gamma s) / gamma.  A rebase (events.c) brings s back to
** 0, where u = v again, before f falls below one half (DRAG_REBASE). */
static inline double drag_factor(const dm_sim *s) { return 1 - s->drag * s->now; }
/* The local time at flight variable sv; NEVER from 1 / gamma on. */
static inline double drag_time_of(const dm_sim *s, double sv) {
  if (s->drag == 0) return sv;
  return s->drag * sv < 1 ? -log1p(-s->drag * sv) / s->drag : NEVER;
}
/* The flight variable at local time t (1 / gamma for NEVER). */
static inline double drag_s_of(const dm_sim *s, double t) {
  if (s->drag == 0) return t;
  return isfinite(t) ? -expm1(-s->drag * t) / s->drag : 1 / s->drag;
}
/* A body's velocity multiplied by f (made true, f = drag_factor) or
   divided by it (back to its line's). */
static inline void drag_make_true(body *b, double f) {
  b->vx *= f;
  b->vy *= f;
}
static inline void drag_make_line(body *b, double f) {
  b->vx /= f;
  b->vy /= f;
}
/* From flight variable s1 to s2 under drag: the factor r = f2 / f1 by
   which every velocity decays (f = 1 - drag s), returned, and in *w the
   weight that turns a kinetic tensor K1 at s1 into its exact time
   integral, K1 w: with K(s) = K1 (f / f1)^2 and dt = ds / f, the integral
   of f ds / f1^2, w = (s2 - s1)(f1 + f2) / (2 f1^2) (events.c's
   advance_to for the box, share_advance for a compartment's share). */
static inline double drag_step(double drag, double s1, double s2, double *w) {
  double f1 = 1 - drag * s1, f2 = 1 - drag * s2;
  *w = (s2 - s1) * (f1 + f2) / (2 * f1 * f1);
  return f2 / f1;
}

/* Why drag and gravity are not taken together. */
#define DRAG_WITH_GRAVITY                                                        \
  "drag with gravity: a disk slowed by drag meets the floor at a time that solves a " \
  "transcendental equation, which demon does not solve yet; use drag with gravity = 0, " \
  "or gravity with drag = 0"
/* f, or exactly 1 without drag (a product with it then changes nothing). */
static inline double drag_velocity_factor(const dm_sim *s) {
  return s->drag > 0 ? drag_factor(s) : 1;
}

/* state.c: the state as a checkpoint's payload in memory, and back
   (NULL: out of memory) */
void *state_image(const dm_sim *s, size_t *len);
dm_sim *state_from_image(const void *image, size_t len);

/* the generator, its bytes taken from the memory budget (sim.c) */
gsl_rng *sim_rng_new(void);
void sim_rng_free(gsl_rng *r);

/* sim.c: s->rough from the roughness matrix */
void sim_roughness_changed(dm_sim *s);
void sim_derive_diameters(dm_sim *s);

/* errors (sim.c) */
dm_status sim_fail(dm_sim *s, dm_status st, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;

/* particles.c */
void *big_alloc(size_t bytes);
void *big_grow(void *old, size_t used, size_t bytes);
dm_status body_reserve(dm_sim *s, long n);
double body_mass(const dm_sim *s, long i);
void kin_recompute(dm_sim *s);

/* Free flight: bring a particle forward to time t, along a straight line,
   or a parabola under gravity.  This is the only place positions move.
   With g = 0 it is exactly x += v dt: the terms of gravity are skipped,
   not multiplied by zero (IEEE arithmetic forbids the compiler to drop
   them, and the results are the same for any finite dt). */
static inline void body_move_to(body *b, double t, double g) {
  double dt = t - b->t;
  b->x += b->vx * dt;
  if (g == 0) {
    b->y += b->vy * dt;
  } else {
    b->y += (b->vy - 0.5 * g * dt) * dt;
    b->vy -= g * dt;
  }
  b->t = t;
}

/* The sums of m v (x) v and of m v over the particles are kept current,
   so that the exact time integral of the first is a product at each event
   (a polynomial under gravity, events.c).  kin_add(s, i, -1) before a
   particle's velocity changes, kin_add(s, i, +1) after. */
/* The integral of a share's kinetic tensor from its `since` to local
   time t, exact as advance_to's (a polynomial under gravity), with the
   tensor and the momentum carried forward to t. */
static inline void share_advance(share *q, double t, double g, double drag) {
  double dt = t - q->since;
  if (drag > 0) {                 /* (no gravity with drag): as advance_to's */
    double w, r = drag_step(drag, q->since, t, &w);
    for (int k = 0; k < 3; k++) {
      q->kinetic[k] += q->kin[k] * w;
      q->kin[k] *= r * r;
    }
    q->mom[0] *= r;
    q->mom[1] *= r;
    q->since = t;
    return;
  }
  q->kinetic[0] += q->kin[0] * dt;
  if (g == 0) {
    q->kinetic[1] += q->kin[1] * dt;
    q->kinetic[2] += q->kin[2] * dt;
  } else {
    double px = q->mom[0], py = q->mom[1], m = q->mass;
    q->kinetic[1] += (q->kin[1] - 0.5 * g * px * dt) * dt;
    q->kinetic[2] += (q->kin[2] - g * py * dt + g * g * m * dt * dt / 3) * dt;
    q->kin[1] -= g * px * dt;
    q->kin[2] += (-2 * g * py + g * g * m * dt) * dt;
    q->mom[1] -= g * m * dt;
  }
  q->since = t;
}

/* A particle's m v (x) v and m v (v its true velocity now), added (m > 0)
   or taken (m < 0) from the share of its compartment and species, brought
   to now first. */
static inline void share_add(share *q, double vx, double vy, double m, const dm_sim *s) {
  share_advance(q, s->now, s->gravity, s->drag);
  q->kin[0] += m * vx * vx;
  q->kin[1] += m * vx * vy;
  q->kin[2] += m * vy * vy;
  q->mom[0] += m * vx;
  q->mom[1] += m * vy;
}

static inline share *share_of(dm_sim *s, long i) {
  return &s->shares[s->p[i].comp * s->nspecies + s->b[i].species];
}

/* A collision's virial w = r_ij (x) dp_j: half to the share of each
   partner (its compartment and species). */
static inline void share_virial(dm_sim *s, long i, long j, const double w[2][2]) {
  share *qi = share_of(s, i), *qj = share_of(s, j);
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++) {
      qi->virial[a][b] += 0.5 * w[a][b];
      qj->virial[a][b] += 0.5 * w[a][b];
    }
}

static inline void kin_add_box(dm_sim *s, long i, double sign) {
  const body *b = &s->b[i];
  double m = sign * s->species[b->species].mass;
  s->kin[0][0] += m * b->vx * b->vx;
  s->kin[0][1] += m * b->vx * b->vy;
  s->kin[1][1] += m * b->vy * b->vy;
  s->kin[1][0] = s->kin[0][1];
  s->mom[0] += m * b->vx;
  s->mom[1] += m * b->vy;
}

/* The shares' kinetic tensors and virials are kept only while the flux
   is tallied: kept always they cost 6% of a collision (instructions).
   Out of line (gates.c), so that kin_add stays as small as it was. */
void share_kin_add(dm_sim *s, long i, double sign);
static inline void kin_add(dm_sim *s, long i, double sign) {
  kin_add_box(s, i, sign);
  if (s->flux_on) share_kin_add(s, i, sign);
}

/* calendar.c */
int cal_init(calendar *c, long cap);
void cal_share(calendar *c, plan *entries, long from, long cap);
void cal_free(calendar *c);
int cal_rebuild(calendar *c, long n, double horizon);
void cal_set(calendar *c, int32_t id, double key);
void cal_remove(calendar *c, int32_t id);
int32_t cal_top(calendar *c);

/* cells.c */
void cell_choose(dm_sim *s);
int cell_alloc(dm_sim *s);
void cell_free(cellgrid *g);
int cell_of(const cellgrid *g, double x, double y);
int cell_insert(dm_sim *s, int32_t i, int cell);
int cell_room(dm_sim *s, int cx, int cy);
void cell_move(dm_sim *s, int32_t i, int cx, int cy);
void cell_unlink(dm_sim *s, int32_t i);
int cell_better_grid(const dm_sim *s, int *nx, int *ny);
int cell_resize(dm_sim *s, int nx, int ny);
static inline int plan_cell(const cellgrid *g, const plan *p) { return p->cy * g->nx + p->cx; }
static inline void plan_set_cell(const cellgrid *g, plan *p, int cell) {
  p->cx = (uint16_t)(cell % g->nx);
  p->cy = (uint16_t)(cell / g->nx);
}
int cell_rebuild(dm_sim *s);
void cell_refile(dm_sim *s);
void cell_sync_all(dm_sim *s);
long cell_count(const cellgrid *g, int cell);
static inline void cell_sync(dm_sim *s, int32_t i) {
  const body *b = &s->b[i];
  chunk *c = &s->cells.chunks[slot_chunk(b->slot)];
  int l = slot_lane(b->slot);
  double t = b->t, g = s->gravity;
  c->x[l] = b->x - b->vx * t;                    /* the flight back to local time 0 */
  c->y[l] = b->y - (b->vy + 0.5 * g * t) * t;
  c->vx[l] = b->vx;
  c->vy[l] = b->vy + g * t;
}size_t cell_bytes(const cellgrid *g);
void cell_order(const dm_sim *s, int32_t *order);
int cell_restore(dm_sim *s, const int32_t *order);

/* order.c: the particles in memory along the Z-order curve of the cells */
uint32_t order_key(int cx, int cy);    /* cell (cx, cy)'s place on the curve */
int order_particles(dm_sim *s);        /* renumber them so; -1: no memory, order kept */
double cell_exit_time(const dm_sim *s, const body *b, int cx, int cy, int *dir);
/* Neighbour cell (cx + dx, cy + dy), or -1 outside a non-periodic box.
   Across a periodic side, *sx and *sy get the shift that brings that
   cell's particles next to cell (cx, cy): the minimum image without a
   test per pair. */
static inline int cell_neighbour_shift(const cellgrid *g, int cx, int cy, int dx, int dy,
                                       double *sx, double *sy) {
  cx += dx;
  cy += dy;
  *sx = *sy = 0;
  if (cx < 0 || cx >= g->nx) {
    if (!g->periodic_x) return -1;
    *sx = cx < 0 ? -g->wx * g->nx : g->wx * g->nx;
    cx = cx < 0 ? cx + g->nx : cx - g->nx;
  }
  if (cy < 0 || cy >= g->ny) {
    if (!g->periodic_y) return -1;
    *sy = cy < 0 ? -g->wy * g->ny : g->wy * g->ny;
    cy = cy < 0 ? cy + g->ny : cy - g->ny;
  }
  return cy * g->nx + cx;
}

static inline int cell_neighbour(const cellgrid *g, int cx, int cy, int dx, int dy) {
  double sx, sy;
  return cell_neighbour_shift(g, cx, cy, dx, dy, &sx, &sy);
}

/* geometry.c */

/* Is separator k (sorted by x) the first at its x?  The compartment
   boundaries are the distinct x of the separators: a wall with a window
   is two separators at one x, one boundary. */
static inline int geo_first_at_x(const dm_sim *s, int k) {
  return k == 0 || s->sep[k].x != s->sep[k - 1].x;
}

int geo_boundaries(const dm_sim *s, double *x);
const char *geo_separators_invalid(const dm_sim *s, const separator *sep, int n, int *which);
int geo_nwalls(const dm_sim *s);
double geo_wall_time(const dm_sim *s, const body *b, int *wall);
int geo_column_walled(const dm_sim *s, double x0, double x1);
int geo_row_walled(const dm_sim *s, double y0, double y1);
void geo_wall_hit(dm_sim *s, int32_t i, int wall);
int geo_compartment(const dm_sim *s, double x);
int geo_blocks_contact(const dm_sim *s, double xa, double ya, double xb, double yb);
double geo_wall_overlap(const dm_sim *s, double x, double y, double r);
dm_status geo_set_separators(dm_sim *s, int n, const dm_separator *seps);
dm_status geo_check_walls(dm_sim *s, const dm_wall w[DM_NSIDES]);
const char *geo_wall_invalid(const dm_wall *w);

/* plate.c: the vibrating plates */
double plate_time(const dm_sim *s, const body *b, int side, double bound);
void plate_hit(dm_sim *s, body *b, int side, double m);
void plate_at(const dm_sim *s, int side, double t, double *y, double *vy);
void plate_set_phases(dm_sim *s);
void plate_shift_phases(dm_sim *s, double t);
const char *plate_invalid(const dm_wall *w);
double plate_surface(const dm_sim *s, const dm_wall *w, int side, double t);
const char *plate_clear_of_tips(const dm_sim *s, const dm_wall w[DM_NSIDES], const separator *sep,
                                int n);
double plate_reach(const dm_wall w[DM_NSIDES], int side);
void geo_min_image(const dm_sim *s, double *dx, double *dy);

/* collide.c */
void coll_pair(dm_sim *s, int32_t i, int32_t j);

/* fields.c */
void fields_collision(dm_fields *f, double xi, double yi, double rx, double ry, double jx,
                      double jy);

/* gates.c */
double gate_time(const dm_sim *s, const body *b, int comp, int *to);
void gate_cross(dm_sim *s, int32_t i);
int gates_rebuild(dm_sim *s, int keep_comps);
unsigned char *gates_columns_for(const dm_sim *s, int nx);
void gates_free(dm_sim *s);
void shares_recompute(dm_sim *s);
void shares_rebase(dm_sim *s);

/* events.c */
void guard_size(dm_sim *s);
void ev_predict(dm_sim *s, int32_t i);
int ev_predict_all(dm_sim *s);
int ev_schedule_all(dm_sim *s);
void ev_sync_all(dm_sim *s);
void ev_restart_clock(dm_sim *s);
void ev_schedule(dm_sim *s, int32_t i);
long ev_first_bad_plan(dm_sim *s);

/* init.c */
dm_status init_place(dm_sim *s, long first, long count, int compartment);
void init_velocities(dm_sim *s, long first, long count, double T, int zero_momentum);

#endif
