/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** demon.h — the public face of the demon engine.
**
** Exact event-driven molecular dynamics of inelastic hard disks in a
** rectangular box with vibrating, elastic or periodic sides and vertical
** separating walls.  This header is everything the Lua binding, the
** terminal view and the benchmark may use; the engine's internals live in
** sim.h.
**
** The engine is pure C11: it never prints, never exits, never touches a
** terminal.  Every function that can fail returns a dm_status and, where
** a message helps, writes one into the simulation's error buffer
** (dm_error) or into a caller's buffer.
**
** Units: the user's.  Lengths in the units of the diameters, masses in
** the units of the masses, time such that velocities are lengths per time.
** Granular temperature T = <m v^2>/d with d = 2.
*/
#ifndef DEMON_H
#define DEMON_H

#include <stddef.h>
#include <stdint.h>
#include <signal.h>

#define DM_NAME_MAX 32        /* longest species name, with its NUL */
#define DM_ERR_MAX 256        /* longest error message, with its NUL */
#define DM_PI 3.14159265358979323846

/* What the arithmetic can carry (docs/lua-api.md, "Limits").  Every mass,
   diameter, side of the box, temperature (initial and of a thermal wall),
   saw-tooth speed and gravity lies in [DM_SCALE_MIN, DM_SCALE_MAX] (or is
   0 where 0 means none): a speed sqrt(T/m) is then at most 1e30, an energy
   at the start 1e30 a disk, a time between events at most 1e60.  A side
   of the box is at most DM_BOX_PER_DIAMETER of the smallest diameter, so
   that a position's round-off (2^-53 of the side) stays below the overlap
   tolerance (1e-9 of a diameter).  A run of 2^64 events cannot carry a
   disk's m v^2 above 1e130 (a saw-tooth adds at most 2 v0 a hit), nor a
   running total above 1e240 (2^30 disks, 2^64 events of at most 1e60 in
   time), so a loaded state whose disk carries more than
   DM_ENERGY_CARRY, or a total above DM_TOTAL_CARRY, is no state a run
   makes.  A guard window set by hand has at least DM_GUARD_MIN_WINDOW
   events (a shorter one judges the clock on a handful of events). */
#define DM_SCALE_MIN 1e-30
#define DM_SCALE_MAX 1e30
#define DM_BOX_PER_DIAMETER 1e6
#define DM_ENERGY_CARRY 1e150
#define DM_TOTAL_CARRY 1e250
#define DM_GUARD_MIN_WINDOW 1000

typedef enum {
  DM_OK = 0,
  DM_EINVAL,        /* a parameter is out of its range */
  DM_ENOMEM,        /* out of memory */
  DM_EPLACE,        /* particles could not be placed without overlap */
  DM_EBLOCKED,      /* a wall or separator would cut through particles */
  DM_EINTERRUPTED,  /* the run stopped because *interrupt was set */
  DM_ECOLLAPSE,     /* inelastic collapse: events pile up, time stands */
  DM_EIO,           /* reading or writing a file failed */
  DM_EFORMAT        /* a file is not a valid demon state */
} dm_status;

/* The four sides of the box, in this order everywhere. */
enum { DM_LEFT = 0, DM_RIGHT = 1, DM_BOTTOM = 2, DM_TOP = 3, DM_NSIDES = 4 };

typedef enum {
  DM_WALL_ELASTIC = 0,  /* specular reflection */
  DM_WALL_PERIODIC,     /* wraps to the opposite side (both must be so) */
  DM_WALL_SAWTOOTH,     /* vibrating at zero amplitude with speed v0:
                           bottom v_y' = 2 v0 - v_y, top v_y' = -2 v0 - v_y */
  DM_WALL_THERMAL,      /* at temperature T: a disk of mass m leaves with a
                           fresh velocity, normal speed Rayleigh and
                           tangential Gaussian of scale sqrt(T/m) */
  DM_WALL_VIBRATING     /* bottom or top only: a plate that moves at finite
                           amplitude (plate.c; docs/model.md, "A plate that
                           really shakes") */
} dm_wall_kind;

/* How a vibrating plate moves in its period: as a sine, or as a saw-tooth
   that rises at the constant speed 2 A f and drops back at once (the
   paper's wall at finite amplitude). */
typedef enum { DM_WAVE_SINE = 0, DM_WAVE_SAWTOOTH } dm_waveform;

typedef struct {
  dm_wall_kind kind;
  double v0;            /* saw-tooth speed (>= 0); ignored otherwise */
  double T;             /* thermal wall temperature (> 0); ignored otherwise */
  double grip;          /* a rough saw-tooth side: 1 + beta, its tangential
                           restitution with the disks' contact points
                           (0: smooth, the default; 2: perfectly rough) */
  /* A vibrating plate (bottom or top).  The bottom's surface is at
     y(t) = A (1 + w(2 pi f t + phase)), w = sin or the saw-tooth, so that
     it sweeps [0, 2 A] about its mean height A; the top is its mirror
     image, L - A (1 + w(...)), so that the same parameters on both drive
     the gas symmetrically, as the paper's two saw-tooth walls do. */
  double amplitude;     /* A > 0 */
  double frequency;     /* f > 0 */
  double phase;         /* phase at t = 0, radians */
  double loss;          /* 1 - e, e the restitution of a disk on the plate
                           (0: elastic, the default) */
  dm_waveform waveform;
} dm_wall;

/* A vertical wall of zero thickness at x, spanning [y_from, y_to]
   (absolute units).  Both faces reflect; each end that is not on the
   floor or the ceiling is a fixed point disks bounce off. */
typedef struct {
  double x, y_from, y_to;
} dm_separator;

typedef struct {
  char name[DM_NAME_MAX];
  double mass;          /* > 0 */
  double diameter;      /* > 0 */
  long count;           /* >= 0 particles at the start */
  double inertia;       /* q of the moment of inertia I = q m (d/2)^2, in (0, 1]
                           (rough disks); 0: 1/2, a uniform disk */
} dm_species;

/* A pair's restitution law: how the coefficient alpha of a collision
   depends on the normal impact speed g.n (restitution.c; docs/model.md,
   "Restitution that depends on the impact speed"). */
typedef enum {
  DM_LAW_CONSTANT = 0,  /* alpha at every speed (the paper's model) */
  DM_LAW_THRESHOLD,     /* 1 (elastic) when g.n < threshold, alpha from it on */
  DM_LAW_VISCOELASTIC   /* Hertzian viscoelastic spheres: eps(g.n) of the
                           material constant beta (Mueller & Poeschel's
                           closed form of Schwager & Poeschel's series) */
} dm_law_kind;
typedef struct {
  dm_law_kind kind;
  double alpha;         /* constant and threshold: in [0, 1]; viscoelastic: 1 */
  double threshold;     /* threshold: v_c >= 0, in velocity units; else 0 */
  double beta;          /* viscoelastic: > 0, in velocity^(-1/5); else 0 */
} dm_law;
/* The law's coefficient at normal impact speed gn >= 0 (no TC model). */
double dm_law_alpha(const dm_law *law, double gn);

typedef struct {
  int nspecies;
  const dm_species *species;
  double width, height;           /* the box, S x L */
  const double *restitution;      /* nspecies x nspecies, symmetric, in [0,1] */
  const double *roughness;        /* tangential restitution beta, nspecies x
                                     nspecies, symmetric, in [-1, 1]; NULL: -1
                                     (smooth disks, which never spin) */
  const dm_law *laws;             /* nspecies x nspecies, symmetric: the pairs'
                                     laws, or NULL: every pair the constant
                                     law of `restitution` (then ignored) */
  dm_wall walls[DM_NSIDES];
  int nseparators;
  const dm_separator *separators;
  double temperature;             /* initial granular temperature (>= 0) */
  unsigned long seed;
  double cell_size;               /* 0: chosen from the density */
  double gravity;                 /* g >= 0, pulling along -y (0: none) */
  double drag;                    /* plate friction gamma >= 0: between events
                                     dv/dt = -gamma v (0: none; not with gravity) */
} dm_config;

/* Kinds of wall events, counted separately. */
enum {
  DM_HIT_LEFT = 0, DM_HIT_RIGHT, DM_HIT_BOTTOM, DM_HIT_TOP,
  DM_HIT_FACE,          /* a separator's face */
  DM_HIT_TIP,           /* a separator's free end */
  DM_NHITS
};

/* Running totals since the simulation was made.  Tensors are indexed
   [a][b] with 0 = x, 1 = y. */
typedef struct {
  double time;                    /* simulated time */
  uint64_t events;                /* every event, stale ones included */
  uint64_t collisions;            /* disk-disk collisions */
  uint64_t cell_crossings;
  uint64_t stale;                 /* events found out of date */
  uint64_t gate_crossings;        /* passages from one compartment to another */
  uint64_t hits[DM_NHITS];        /* wall events by kind */
  double energy_in;               /* given by the saw-tooth and thermal walls */
  double energy_lost;             /* dissipated in collisions */
  double wall_impulse[DM_NSIDES][2]; /* momentum given to each side */
  double virial[2][2];            /* sum over collisions of r_ij (x) dp_j,
                                     r_ij = r_j - r_i, dp_j = m_j dv_j */
  double kinetic_integral[2][2];  /* exact time integral of sum m v (x) v */
  double wall_energy[DM_NSIDES];  /* energy given by each side (energy_in is
                                     their sum, kept apart; counted from
                                     checkpoint format 3 on) */
  double energy_drag;             /* taken by the plates' friction (drag) */
} dm_totals;

/* When a run stops.  Zero or infinity means "no limit" for that field;
   the run stops at the first limit reached. */
typedef struct {
  uint64_t collisions;            /* stop once totals.collisions >= this */
  uint64_t events;                /* stop once totals.events >= this */
  double time;                    /* advance exactly to this time */
  volatile sig_atomic_t *interrupt; /* checked every few thousand events */
} dm_limits;

typedef struct dm_sim dm_sim;

/* ** Life cycle ********************************************************* */

/* Make a simulation from a configuration: places the particles without
   overlap and draws Maxwellian velocities.  On failure returns NULL and
   writes why into err (errlen bytes). */
dm_sim *dm_new(const dm_config *cfg, char *err, size_t errlen);
void dm_free(dm_sim *s);
const char *dm_error(const dm_sim *s);   /* the last error message */

/* ** A configuration in the model's words (config.c) ********************
** The papers' way of giving a system: N disks at a mean packing fraction
** eta = sum_k N_k pi d_k^2 / 4 / (S L) in a box of aspect ratio L/S, and
** separators in fractions of the box. */

/* Set cfg->width and cfg->height from cfg's species, the packing
   fraction (0 < eta < 1) and the aspect ratio L/S (> 0):
   S = sqrt(sum N pi d^2/4 / eta / aspect), L = aspect S.  DM_EINVAL, with
   why in err, for no particles or an impossible box. */
dm_status dm_box_from_packing(dm_config *cfg, double packing, double aspect, char *err,
                              size_t errlen);
/* A separator at x of the width, from `from` to `to` of the height, in
   the absolute units of a width x height box; and separator k of s in
   those fractions. */
dm_separator dm_separator_from_fractions(double width, double height, double x, double from,
                                         double to);
void dm_separator_fractions(const dm_sim *s, int k, double *x, double *from, double *to);

/* ** Running ************************************************************ */

dm_status dm_run(dm_sim *s, const dm_limits *lim);

/* What a stretch of run did: the differences of the totals since t0 (a
   copy of dm_totals_get taken at its start), and the pressure tensor
   averaged over it, P = (int sum m v (x) v dt + sum r_ij (x) dp_j) /
   (time x area) (virial theorem, docs/model.md), symmetrised: P[0][1] =
   P[1][0] is the mean of the two.  P = 0 when no time passed. */
typedef struct {
  uint64_t collisions, events;
  double time, per_particle;      /* per_particle of the particles now */
  double energy_in, energy_lost, energy_drag;
  double pressure[2][2];
} dm_run_stats;
void dm_run_stats_since(const dm_sim *s, const dm_totals *t0, dm_run_stats *out);

/* ** Driving a run (driver.c) *********************************************
** What a front end asks for when it runs a simulation for a while: an
** amount in one of three units, a callback after every chunk of it,
** checkpoints to a file, resume from them, interruption.  Every chunk is
** one dm_run to an absolute target, so a callback that runs or changes the
** sim does not shift the end, and a chunked run is one long run, bit for
** bit.  With a checkpoint PATH the state is saved every checkpoint_every,
** at the end, and when *interrupt is set (then at the next boundary:
** after the callback running, never halfway), and a small run record
** PATH.run beside it says which run it belongs to and which boundaries are
** still due; with resume, a run whose checkpoint is there goes on from it
** exactly as if it had never stopped (docs/reliability.md).  Saves and
** calls are boundaries fixed when the run starts; at one that is both,
** the call comes first. */
typedef enum {
  DM_RUN_PER_PARTICLE = 0,   /* collisions per particle: ceil(x N / 2) collisions */
  DM_RUN_COLLISIONS,         /* disk-disk collisions (whole numbers) */
  DM_RUN_TIME,               /* simulated time */
  DM_NUNITS
} dm_run_unit;
const char *dm_run_unit_name(dm_run_unit u);   /* "per_particle", "collisions", "time" */

typedef struct {
  dm_run_unit unit;
  double amount;             /* how much more to run, >= 0, in unit */
  double every;              /* call `call` after each stretch of this (> 0, needs
                                call); 0: one chunk, no calls */
  /* After each chunk, with the sim as it is; DM_OK goes on, another status
     stops the run with it.  It may run or change the sim (the driver
     reads *sim again after it) and may also not return (a Lua error):
     the driver holds no memory or file while it runs. */
  dm_status (*call)(dm_sim *s, void *ud);
  const char *checkpoint;    /* the file to save to; NULL: no checkpoints */
  double checkpoint_every;   /* > 0, in unit; 0: at the end (and on interrupt) only */
  int resume;                /* go on from checkpoint if this run saved it */
  volatile sig_atomic_t *interrupt;  /* set by a signal: stop (NULL: never) */
  /* Optional hooks of the front end: resumed after the loaded sim has
     replaced *sim (the old one is freed, its fields accumulator moved
     over); saving(1, ud) before a checkpoint's files are written and
     saving(what it returned, ud) after (the binding holds its signal's
     grace period then). */
  void (*resumed)(void *ud);
  int (*saving)(int on, void *ud);
  void *ud;
  /* The names messages use for this run and for loading a checkpoint
     (NULL: "dm_drive", "dm_load"). */
  const char *run_name, *load_name;
} dm_drive_spec;

/* Run *sim as spec says; *sim may be replaced by resume.  On success the
   run's statistics, from the state the call began with to the end, go to
   *stats (if not NULL).  Otherwise a status and why in err, in the words
   of spec's fields ("every is too small: ...", "checkpoint: cannot write
   ...", "resume: F belongs to another run: ..."): DM_EINVAL for a spec
   that cannot be run (nothing ran), DM_EINTERRUPTED when *interrupt
   stopped it (with a checkpoint: saved, at a boundary), DM_EIO or
   DM_EFORMAT for the files, and what dm_run returned, with dm_error's
   message, when the engine failed. */
dm_status dm_drive(dm_sim **sim, const dm_drive_spec *spec, dm_run_stats *stats, char *err,
                   size_t errlen);

/* Two states with the same fingerprint (a hash of the totals and of every
   particle's position, velocity and species, bit for bit) are the same. */
uint64_t dm_fingerprint(const dm_sim *s);
/* The fingerprint of the set-up alone (change.c): the species' counts,
   the restitution, the walls (kind, saw-tooth speed, temperature), the
   separators, tc, gravity, whether the flux is tallied and the collapse
   guard, all that dm_set, its setters, dm_add and dm_remove can change,
   and nothing that a run changes.  Equal before and after some code:
   that code changed no set-up (the view's markers of changes). */
uint64_t dm_setup_fingerprint(const dm_sim *s);

/* Inelastic collapse detection: a run fails with DM_ECOLLAPSE when a
   window of `events` events advances the time by less than
   `min_fraction` of the time a disk at the rms speed takes to cross its
   diameter (the clock has stalled), and, when the run waits for a number
   of collisions, fails with DM_EINVAL when a window sees none.  The
   windows run on from one dm_run to the next (and are saved with the
   state), so a run cut into short chunks stops where one long run would.
   events = 0 turns the guard off (a window set by hand has at least
   DM_GUARD_MIN_WINDOW events: dm_set refuses fewer, the reader too);
   DM_GUARD_AUTO (the default) sizes the
   window to the particles, DM_GUARD_PER_PARTICLE N + DM_GUARD_BASE events,
   and resizes it when N changes; min_fraction <= 0 means the default,
   DM_GUARD_FRACTION.  Setting the guard starts a new window. */
#define DM_GUARD_AUTO UINT64_MAX
#define DM_GUARD_PER_PARTICLE 10
#define DM_GUARD_BASE 1000000
#define DM_GUARD_FRACTION 1e-6
void dm_set_collapse_guard(dm_sim *s, uint64_t events, double min_fraction);
/* The yardstick of a stalled clock (events.c), for the guard above and
   the view's alike: the time a disk at the rms speed, sqrt(sum m v^2 /
   sum m), takes to cross the largest diameter of the species; 0 when
   nothing moves.  The largest, not the mean: it belongs to the set-up
   alone (the cells are sized by it too), not to how many grains of each
   species there are now, and either is as good a yardstick: they differ
   at most by the ratio of the diameters, nothing beside the 10^-6 of it
   that a window must advance (a collapse stalls the clock by many
   orders of magnitude; docs/model.md). */
double dm_crossing_time(const dm_sim *s);

/* The TC model's duration, advised (tc.c): the policy of demon watch when
   α is lowered, for scripts too.  dm_mean_free_time is the mean time
   between two collisions of one grain over the run so far, N t / (2 C)
   (the crossing time before any collision; 0 if nothing moves either).
   dm_tc_advised(tau, tc) is DM_TC_FRACTION tau for a sim whose tc is
   below that; for one whose tc is at least that already (its grains
   stuck together all the same), ten times tc, but never more than
   DM_TC_MAX_FRACTION tau unless tc already is.  0 unless tau > 0. */
#define DM_TC_FRACTION 0.01
#define DM_TC_MAX_FRACTION 0.1
double dm_mean_free_time(const dm_sim *s);
double dm_tc_advised(double tau, double tc);

/* ** Reading the state (none of these changes the trajectory) ************ */

long dm_count(const dm_sim *s);
/* Collisions per particle: each collision is one for each of its two
   partners, so C collisions among N particles are 2 C / N per particle
   (0 without particles).  dm_collisions_for is the inverse, N x / 2
   collisions for x per particle, not rounded. */
double dm_per_particle(uint64_t collisions, long n);
double dm_collisions_for(double per_particle, long n);
/* The whole collisions that make at least x per particle, ceil(N x / 2),
   forgiving round-off (0.3 x 10 / 2 is 3, not 4): how dm_drive and the
   view turn collisions per particle into a target (driver.c). */
double dm_collisions_at_least(double per_particle, long n);
void dm_box(const dm_sim *s, double *width, double *height);
const dm_totals *dm_totals_get(const dm_sim *s);
double dm_time(const dm_sim *s);
int dm_nspecies(const dm_sim *s);
const dm_species *dm_species_get(const dm_sim *s, int k); /* count = now */
int dm_species_find(const dm_sim *s, const char *name);   /* -1 if none */
/* The pair's alpha: the constant law's, the threshold law's above v_c,
   1 for the viscoelastic law (its limit at small speeds); and its law. */
double dm_restitution(const dm_sim *s, int a, int b);
double dm_roughness(const dm_sim *s, int a, int b);
double dm_inertia(const dm_sim *s, int species);    /* q: I = q m (d/2)^2 */
/* Disk i's angular velocity (counter-clockwise > 0); 0 for smooth disks. */
double dm_spin(const dm_sim *s, long i);
/* sum I omega^2 / 2 */
double dm_rotational_energy(const dm_sim *s);
/* The rotational temperature T_rot = <I omega^2> of the particles of
   `species` (-1: all) in `compartment` (-1: all); returns how many. */
long dm_rotational_temperature(const dm_sim *s, int species, int compartment, double *T_rot);
dm_law dm_restitution_law(const dm_sim *s, int a, int b);
dm_wall dm_wall_get(const dm_sim *s, int side);
/* Where the surface of side `side` (bottom or top) is now, and how fast it
   moves along y: a vibrating plate's, else 0 or L and 0. */
void dm_plate_now(const dm_sim *s, int side, double *y, double *vy);
int dm_nseparators(const dm_sim *s);
dm_separator dm_separator_get(const dm_sim *s, int k);
/* Separator k's counters since it was installed: hits on its left and
   right faces, on its bottom and top tips, and the momentum given to it. */
void dm_separator_stats(const dm_sim *s, int k, uint64_t faces[2], uint64_t tips[2],
                        double impulse[2]);
double dm_tc(const dm_sim *s);
double dm_cell_size(const dm_sim *s);

/* Compartments are the strips between neighbouring separators (sorted by
   x), or a separator and a side.  Separators at the same x (a wall with a
   window) make one boundary; with periodic sides the strips form a ring,
   so there are as many compartments as boundaries (at least one). */
int dm_ncompartments(const dm_sim *s);
int dm_compartment_of(const dm_sim *s, double x);
/* counts[c * nspecies + k]: particles of species k in compartment c.
   Kept exact at every instant: a particle changes compartment only through
   an opening, and that passage is an event (a "gate", gates.c). */
void dm_counts(const dm_sim *s, long *counts);
/* The asymmetry of two compartments: eps = (N - 2 N_left) / (2 N) of the
   N particles of species k (-1: all), N_left of them in compartment 0.
   0 when both hold as many, +1/2 when all are on the right, -1/2 when all
   are on the left, 0 when there are none.  DM_EINVAL, *eps untouched,
   unless there are exactly two compartments.  dm_asymmetry_of is the
   formula itself, for populations counted elsewhere (a histogram of
   N_left). */
dm_status dm_asymmetry(const dm_sim *s, int species, double *eps);
double dm_asymmetry_of(long n, long n_left);

/* The flux function, tallied only when enabled (it costs memory of order
   compartments x species x N): for compartment c, time_at[n] is the time it has held
   exactly n particles and out[n] the number of particles of species k
   (-1: all) that left it while it held n, for n = 0 .. dm_flux_nmax(s),
   since the last change of particles or geometry or dm_flux_reset.
   F_c(n) = out[n] / time_at[n] is the rate of departures at population n. */
dm_status dm_flux_enable(dm_sim *s, int on);   /* starts the tallies afresh */
long dm_flux_nmax(const dm_sim *s);              /* -1 when not enabled */
void dm_flux_get(const dm_sim *s, int c, int k, double *time_at, double *out);
void dm_flux_reset(dm_sim *s);

/* The joint tallies, kept with the flux when there are at most two
   species: for compartment c in the state (a, b) — a particles of species
   0 and b of species 1 (always 0 with one species) — time[a (n2 + 1) + b]
   is the time c has held exactly (a, b), and out[k (n1 + 1)(n2 + 1) +
   a (n2 + 1) + b] the particles of species k (0, 1) that left it then;
   n1, n2 are the species counts at the last change of particles (arrays
   of (n1 + 1)(n2 + 1) and twice that).  Restarted as the flux tallies are.
   Memory: 3 (n1 + 1)(n2 + 1) doubles a compartment.  dm_flux_joint gives
   0 (and n1 = n2 = -1) when they are not kept: flux off, or more than two
   species. */
int dm_flux_joint(const dm_sim *s, long *n1, long *n2);
void dm_flux_joint_get(const dm_sim *s, int c, double *time, double *out);

/* Per compartment c and species k, since the simulation was made (or
   since the number of compartments last changed, which starts them
   afresh): the particles that left c through its left boundary (moving
   to -x) and through its right one; summed over c, k and both ways they
   are totals.gate_crossings (counted since the same moment). */
void dm_gate_crossings(const dm_sim *s, int c, int k, uint64_t *left, uint64_t *right);
/* The same split of totals.kinetic_integral and totals.virial: the exact
   time integral of sum m v (x) v over the particles of species k in
   compartment c, and the virial of collisions, each partner's half of
   r_ij (x) dp_j given to its own compartment and species (docs/model.md).
   Summed over c and k they are the totals, to round-off. */
void dm_partial_pressure(const dm_sim *s, int c, int k, double kinetic_integral[2][2],
                         double virial[2][2]);

/* Particle i at the current time. */
void dm_particle(const dm_sim *s, long i, double *x, double *y,
                 double *vx, double *vy, int *species);

double dm_kinetic_energy(const dm_sim *s);
double dm_potential_energy(const dm_sim *s);   /* sum m g y (0 without gravity) */
void dm_momentum(const dm_sim *s, double *px, double *py);
/* Temperature of the particles of `species` (-1: all) in `compartment`
   (-1: all): T = (Tx + Ty)/2 with Tx = <m vx^2>, Ty = <m vy^2>.
   Returns the number of particles averaged over (0 gives T = 0). */
long dm_temperature(const dm_sim *s, int species, int compartment,
                    double *T, double *Tx, double *Ty);
long dm_overlaps(const dm_sim *s);   /* overlapping pairs, and disks
                                        cutting a wall */

/* ** Changing the system between runs ************************************
** Each of these brings every particle to the current time, applies the
** change and predicts all events anew.  On failure nothing changes. */

/* Add count particles of species k in compartment c (-1: anywhere),
   placed at random without overlap, with Maxwellian velocities at
   temperature T (T < 0: the current temperature of that species, or 1). */
dm_status dm_add(dm_sim *s, int species, long count, int compartment,
                 double T);
/* Remove up to count (< 0: all) particles of species k (-1: any) from
   compartment c (-1: any), chosen at random.  *removed gets how many. */
dm_status dm_remove(dm_sim *s, int species, int compartment, long count,
                    long *removed);
/* Every pair the constant law of matrix; or the laws of an nspecies x
   nspecies symmetric matrix of them. */
dm_status dm_set_restitution(dm_sim *s, const double *matrix);
/* The tangential restitution (symmetric, in [-1, 1]); the spins are kept. */
dm_status dm_set_roughness(dm_sim *s, const double *matrix);
dm_status dm_set_restitution_laws(dm_sim *s, const dm_law *laws);
dm_status dm_set_walls(dm_sim *s, const dm_wall walls[DM_NSIDES]);
dm_status dm_set_separators(dm_sim *s, int n, const dm_separator *seps);
/* The TC model (Luding & McNamara): a collision is elastic when either
   partner collided less than tc ago.  tc = 0 turns it off. */
dm_status dm_set_tc(dm_sim *s, double tc);
/* Gravity g >= 0 along -y; needs a floor and a ceiling that are not
   periodic. */
dm_status dm_set_gravity(dm_sim *s, double g);
double dm_gravity(const dm_sim *s);
/* The plates' friction gamma (>= 0; refused with gravity, and gravity
   with it): the clock's origin moves to the present and every event is
   predicted anew. */
dm_status dm_set_drag(dm_sim *s, double gamma);
double dm_drag(const dm_sim *s);
/* Multiply every velocity by factor (> 0). */
dm_status dm_scale_velocities(dm_sim *s, double factor);

/* Rotate every velocity by angle (>= 0, radians) times a standard
   Gaussian, one per disk, drawn from a generator of its own seeded with
   seed (the sim's generator untouched): every speed is kept to round-off.
   What makes exact copies of a state diverge under the deterministic
   saw-tooth walls (rare-event sampling, lua/flips.lua). */
dm_status dm_perturb(dm_sim *s, unsigned long seed, double angle);

/* Several changes at once, all or nothing (change.c).  A change set names
   in `what` the fields it gives (DM_CHANGE_* bits); the others are not
   read.  dm_set applies them in an order that works (separators and
   gravity before the floor and ceiling turn periodic, after they stop
   being so), the collapse guard last.  If one is refused it returns that
   status with its bit in *refused and why in dm_error, and puts the
   simulation back as it was, bit for bit: it takes an image of the state
   first, as a checkpoint would (about the memory of the particles again),
   and restores it.  DM_ENOMEM with *refused = 0 when there is no memory
   for the image (nothing changed) or, after a refusal, for putting it
   back (then the state is that of the changes up to the refused one). */
enum {
  DM_CHANGE_SEPARATORS = 1 << 0, DM_CHANGE_WALLS = 1 << 1, DM_CHANGE_RESTITUTION = 1 << 2,
  DM_CHANGE_TC = 1 << 3, DM_CHANGE_GRAVITY = 1 << 4, DM_CHANGE_FLUX = 1 << 5,
  DM_CHANGE_GUARD = 1 << 6, DM_CHANGE_DRAG = 1 << 7, DM_CHANGE_ROUGHNESS = 1 << 8,
  DM_NCHANGES = 9
};
typedef struct {
  unsigned what;                  /* which of the fields below to apply */
  int nseparators;
  const dm_separator *separators;
  dm_wall walls[DM_NSIDES];
  const double *restitution;      /* nspecies x nspecies */
  const double *roughness;        /* nspecies x nspecies */
  const dm_law *laws;             /* or these, if not NULL (restitution ignored) */
  double tc, gravity, drag;
  int flux;                       /* dm_flux_enable */
  uint64_t guard_events;          /* dm_set_collapse_guard */
  double guard_fraction;
} dm_change;
dm_status dm_set(dm_sim *s, const dm_change *c, unsigned *refused);
/* The front ends' name of a DM_CHANGE_* bit ("separators", "walls",
   "restitution", "tc", "gravity", "flux", "collapse_guard", "drag", "roughness"; NULL for
   anything else), and all of them in the order of the bits, NULL last. */
const char *dm_change_key(unsigned bit);
const char *const *dm_change_keys(void);

/* ** Coarse-grained fields (fields.c) *************************************
** An accumulator of time averages on an nx x ny grid of equal bins over
** the box.  Snapshots give densities, temperatures and the kinetic
** pressure; while attached to a simulation, every collision adds its
** momentum transfer along the line of centres to the bins it crosses
** (the collisional pressure).  Mirrored samples and collisions are
** reflected x -> S - x.  An accumulator is not part of a checkpoint. */
typedef struct dm_fields dm_fields;
typedef struct {
  double number;          /* mean number of particles in the bin */
  double packing;         /* mean packing fraction of the bin */
  double T, Tx, Ty;       /* <m v^2>/2, <m vx^2>, <m vy^2> over its particles */
  double kinetic[2][2];   /* sum m v v / bin area, averaged over snapshots */
  double collisional[2][2]; /* collisional transfer / (time attached x area);
                             all species only (zero for one species) */
} dm_field_bin;

dm_fields *dm_fields_new(const dm_sim *s, int nx, int ny);   /* NULL: bad size */
void dm_fields_free(dm_fields *f);
void dm_fields_sample(dm_fields *f, const dm_sim *s, int mirror);
void dm_fields_attach(dm_sim *s, dm_fields *f);   /* NULL detaches; one at a time */
dm_fields *dm_fields_attached(const dm_sim *s);
void dm_fields_set_mirror(dm_fields *f, int mirror);
void dm_fields_reset(dm_fields *f);
void dm_fields_size(const dm_fields *f, int *nx, int *ny, long *samples);
/* Bin (ix, iy), 0-based from the bottom-left, for species k (-1: all).
   s is the simulation it is attached to (for the time), or NULL. */
void dm_fields_bin(const dm_fields *f, const dm_sim *s, int ix, int iy, int k, dm_field_bin *out);

/* ** Checkpoints ********************************************************
** The complete state, so that a loaded simulation continues bit for bit
** as if it had never stopped (docs/reliability.md).  dm_save writes a
** temporary file beside `path`, flushes it to disk and renames it over
** `path`.  dm_load refuses — with a message naming the file and what is
** wrong — an empty, truncated, corrupt, foreign or future-version file. */
dm_status dm_save(const dm_sim *s, const char *path, char *err, size_t errlen);
dm_sim *dm_load(const char *path, char *err, size_t errlen);
/* An exact copy of the state in memory (state.c): the copy continues bit
   for bit as s does, as a checkpoint saved and loaded would, without the
   file.  Attached fields are not part of it.  NULL, with why in err, when
   the memory budget has no room for the image or the copy. */
dm_sim *dm_copy(const dm_sim *s, char *err, size_t errlen);

/* ** Helpers ************************************************************ */

const char *dm_status_string(dm_status st);
const char *dm_version(void);   /* "0.1.0": CMake's project() version */
size_t dm_bytes_per_particle(const dm_sim *s);
/* The memory budget (util/budget.h): every block the engine allocates —
   its tables, particle arrays, cells, calendar, generator, scratch and
   state images — is taken from it before it is made (an allocation that
   does not fit fails as DM_ENOMEM). */

/* ** The instruction set of the candidate search (search.c) *************
** The search tests a cell's candidates several at a time, with the widest
** instructions the processor has: "avx512", "avx2", "sse2" (every
** x86-64 has it) or the portable "scalar".  Every path gives the same run to the last bit.  The path is
** chosen once, at the first search, from the processor, unless the
** environment variable DEMON_SIMD names one; dm_simd_select forces one
** (DM_EINVAL if unknown or not on this processor), for every simulation
** of the process. */
dm_status dm_simd_select(const char *name);
const char *dm_simd_name(void);                  /* the path in use */
int dm_simd_paths(const char **names, int max);  /* those that run here, best first */
const char *dm_simd_known(void);                 /* every name, for messages */

#endif
