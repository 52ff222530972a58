/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** state.c — saving and loading the complete state of a simulation.
**
** A loaded simulation continues bit for bit as if it had never stopped, so
** everything that affects the future is written: particles with their
** clocks and the order of each cell's particles (which decides exact ties),
** every particle's plan, the counters, the accumulators, the geometry, the
** species, and the random generator's state.  The calendar is not written:
** it is a priority queue ordered by (time, particle), so rebuilt from the
** plans it pops the same sequence.
**
** Format 2 writes each field by name, not the engine's structs, so the
** in-memory layout can change without changing the file: one list per
** struct (below, "The fields of the file") drives both the writer and the
** reader, and fails to compile when a struct or the file's layout changes
** without it.  Format 1 (the structs of demon 0.1 as they were) is still
** read.  Format 3 adds the
** thermal wall's temperature and the energy given by each side; walls and
** totals are written by name too, and formats 1 and 2 are read with their
** walls and totals as they were (kind, padding, v0; no energy per side).
** Format 4 adds the joint flux tallies (sparse: only the states visited
** or departed from) and the shares per compartment and species; an older
** file loads with the shares counted afresh from its particles and their
** integrals and counters, like its joint tallies, starting at zero.
** Format 5 adds the plates' friction (drag), the local time of the clock
** (which the flight variable `now` stands for under drag, sim.h) and the
** energy the drag took (an older file has no drag); the species' inertias
** and the roughness after the restitution, and every disk's spin after the
** particles (an older file's disks are smooth); and each pair's
** restitution law (its kind, threshold and viscoelastic constant; its
** alpha is the table of the set-up) after the tallies, before the random
** generator's state (an older file loads with every pair the constant law
** of its alpha, as it ran).
**
** The file: a 64-byte header, then the payload.
**   magic "DEMONSIM", format version (u32), byte-order mark (u32),
**   demon version (16 bytes), payload length (u64), FNV-1a 64 checksum of
**   the payload (u64), zero padding.
** Native byte order and IEEE doubles; a file from a machine of the other
** byte order is refused by the byte-order mark.  Saving writes a temporary
** file in the same folder, flushes it to disk and renames it over the old
** one, so a crash while saving never destroys the previous checkpoint.
*/
#include <errno.h>
#include <float.h>
#include <gsl/gsl_rng.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "bounds.h"
#include "util/atomic.h"
#include "util/budget.h"
#include "util/hash.h"

#define MAGIC "DEMONSIM"
#define FORMAT_VERSION 6u
#define BYTE_ORDER_MARK 0x01020304u
#define HEADER_SIZE 64

/* ** A growable byte buffer, and a bounded reader **************************/

typedef struct {
  unsigned char *data;
  size_t len, cap;
  int failed;
} writer;

static void put(writer *w, const void *p, size_t n) {
  if (w->failed || n == 0) return;          /* an empty array may be NULL */
  if (w->len + n > w->cap) {
    size_t cap = w->cap ? w->cap : 4096;
    while (cap < w->len + n) cap *= 2;
    unsigned char *d = util_realloc(w->data, cap, 1);
    if (!d) {
      w->failed = 1;
      return;
    }
    w->data = d;
    w->cap = cap;
  }
  memcpy(w->data + w->len, p, n);
  w->len += n;
}

typedef struct {
  const unsigned char *data;
  size_t len, pos;
  int failed;
} reader;

static int get(reader *r, void *p, size_t n) {
  if (n == 0) return !r->failed;            /* an empty array may be NULL */
  if (r->failed || n > r->len - r->pos) {
    r->failed = 1;
    memset(p, 0, n);
    return 0;
  }
  memcpy(p, r->data + r->pos, n);
  r->pos += n;
  return 1;
}

/* The checksum of a payload (src/util/hash.h: FNV-1a from demon's start). */
static uint64_t checksum(const unsigned char *p, size_t n) {
  return util_fnv1a(UTIL_FNV1A_DEMON_START, p, n);
}

/* ** The fields of the file ***********************************************
** One list per struct names every field the file keeps, in the file's
** order, with its type on disk; put_* and get_* both expand the same list,
** so the writer and the reader cannot drift apart, and the engine's
** structs may change layout without changing the file.  An entry is
**   F(type, field)          one number of that type on disk (asserted to
**                           be the field's size: a widened field fails to
**                           compile rather than be cut short in the file)
**   A(type, field, count)   an array of count of them (asserted to be the
**                           struct's array, element for element)
** Each list also names the struct's fields the file does not keep
** (*_UNSAVED, with the struct's padding): a field added to a struct, or
** one whose size changes, fails to compile (LIST_COVERS) until the list
** says whether it is saved.  And each list's bytes on disk are asserted
** (LIST_BYTES) to be those of the present format: a saved field added or
** dropped fails to compile until FORMAT_VERSION is raised and the reader
** taught the old layout, as get_walls and get_totals are. */

typedef double f64;
typedef uint64_t u64;
typedef int64_t i64;
typedef uint32_t u32;
typedef int32_t i32;
typedef uint16_t u16;
typedef int16_t i16;
typedef int8_t i8;
typedef char ch;              /* a species name's bytes */

#define SCALAR_IO(type)                                                        \
  static void put_##type(writer *w, type v) { put(w, &v, sizeof v); }         \
  static type get_##type(reader *r) {                                          \
    type v;                                                                    \
    get(r, &v, sizeof v);                                                      \
    return v;                                                                  \
  }
SCALAR_IO(f64) SCALAR_IO(u64) SCALAR_IO(i64) SCALAR_IO(u32) SCALAR_IO(i32)
SCALAR_IO(u16) SCALAR_IO(i16) SCALAR_IO(i8)

/* A run of doubles (the restitution, the flux tables): the prototype
   checks that they are doubles. */
static void put_f64s(writer *w, const double *p, size_t n) { put(w, p, n * sizeof *p); }
static void get_f64s(reader *r, double *p, size_t n) { get(r, p, n * sizeof *p); }

/* The expansions of an entry, on the fields of `o`. */
#define ARRAY_IS(type, field, count)                                           \
  _Static_assert(sizeof(o->field) == (count) * sizeof(type) &&                 \
                 sizeof(o->field[0]) % sizeof(type) == 0,                      \
                 "the array " #field " is not " #count " " #type " any more");
#define FIELD_IS(type, field)                                                  \
  _Static_assert(sizeof(o->field) == sizeof(type),                             \
                 "the field " #field " is not a " #type " any more: its type on disk "  \
                 "stays (convert), or FORMAT_VERSION is raised");
#define PUT_F(type, field) FIELD_IS(type, field) put_##type(w, o->field);
#define PUT_A(type, field, count) ARRAY_IS(type, field, count) put(w, o->field, sizeof o->field);
#define GET_F(type, field) FIELD_IS(type, field) o->field = get_##type(r);
#define GET_A(type, field, count) ARRAY_IS(type, field, count) get(r, o->field, sizeof o->field);

/* Compile-time sums over a list: the bytes the struct's fields take in
   memory (of LIST_T), and the bytes they take in the file. */
#define MEM_F(type, field) +sizeof(((LIST_T *)0)->field)
#define MEM_A(type, field, count) MEM_F(type, field)
#define MEM_U(field) MEM_F(, field)
#define DISK_F(type, field) +sizeof(type)
#define DISK_A(type, field, count) +(count) * sizeof(type)
#define LIST_COVERS(SAVED, UNSAVED, padding)                                   \
  _Static_assert(0 SAVED(MEM_F, MEM_A) UNSAVED(MEM_U) + (padding) == sizeof(LIST_T), \
                 "a field of the struct is in neither of its lists: say whether the " \
                 "checkpoint keeps it (and if so raise FORMAT_VERSION)")
#define LIST_BYTES(SAVED, bytes)                                               \
  _Static_assert(0 SAVED(DISK_F, DISK_A) == (bytes),                           \
                 "the file's layout changed: raise FORMAT_VERSION, read the old one too, " \
                 "and update the bytes here")
#define NO_FIELDS(U)

/* A particle: its body, then its plan (the cell is written as one number,
   plan_cell, between the plan's two parts). */
#define BODY_SAVED(F, A)                                                       \
  F(f64, x) F(f64, y) F(f64, vx) F(f64, vy) F(f64, t) F(f64, t_last)           \
  F(u32, ncoll) F(u16, species)
#define BODY_UNSAVED(U) U(mark) U(slot) U(spare)   /* rebuilt: cell_restore */
#define PLAN_SAVED_BEFORE_CELL(F, A)                                           \
  F(f64, t_coll) F(f64, t_wall) F(f64, t_cross) F(i32, partner) F(u32, partner_ncoll)
#define PLAN_SAVED_AFTER_CELL(F, A) F(i16, wall) F(i8, cross) F(i16, comp)
#define PLAN_SAVED(F, A) PLAN_SAVED_BEFORE_CELL(F, A) PLAN_SAVED_AFTER_CELL(F, A)
/* the calendar's own (rebuilt), the cell (written as one number), spare */
#define PLAN_UNSAVED(U) U(key) U(next) U(prev) U(where) U(cx) U(cy) U(spare)
#define LIST_T body
LIST_COVERS(BODY_SAVED, BODY_UNSAVED, 0);
#undef LIST_T
#define LIST_T plan
LIST_COVERS(PLAN_SAVED, PLAN_UNSAVED, 0);
#undef LIST_T
/* body, plan, the cell (i32) and the cell order (i32): formats 2 to 4 */
#define PARTICLE_BYTES (0 BODY_SAVED(DISK_F, DISK_A) PLAN_SAVED(DISK_F, DISK_A) + 2 * sizeof(i32))
_Static_assert(PARTICLE_BYTES == 99, "the file's particle changed: raise FORMAT_VERSION, "
                                     "read the old one too, and update the bytes here");

#define SPECIES_SAVED(F, A) A(ch, name, 32) F(f64, mass) F(f64, diameter) F(i64, count)
/* the inertia: from format 5 on, after the restitution (put_setup) */
#define SPECIES_UNSAVED(U) U(inertia)
#define LIST_T dm_species
LIST_COVERS(SPECIES_SAVED, SPECIES_UNSAVED, 0);
#undef LIST_T
LIST_BYTES(SPECIES_SAVED, 56);

#define SEPARATOR_SAVED(F, A)                                                  \
  F(f64, x) F(f64, y_from) F(f64, y_to) F(i32, tip_from) F(i32, tip_to)        \
  A(u64, hits_face, 2) A(u64, hits_tip, 2) A(f64, impulse, 2)
#define LIST_T separator
LIST_COVERS(SEPARATOR_SAVED, NO_FIELDS, 0);
#undef LIST_T
LIST_BYTES(SEPARATOR_SAVED, 80);

/* A side from format 3 on (get_walls reads formats 1 and 2). */
#define WALL_SAVED(F, A) F(i32, kind) F(f64, v0) F(f64, T)
/* A vibrating plate's own, from format 6 on, after the four walls. */
#define WALL_SAVED_SINCE_V6(F, A)                                              \
  F(f64, amplitude) F(f64, frequency) F(f64, phase) F(f64, loss) F(i32, waveform)
#define WALL_ALL_SAVED(F, A) WALL_SAVED(F, A) WALL_SAVED_SINCE_V6(F, A)
/* the grip: from format 5 on, after the clock (put_state) */
#define WALL_UNSAVED(U) U(grip)
#define LIST_T dm_wall
LIST_COVERS(WALL_ALL_SAVED, WALL_UNSAVED,
            2 * (sizeof(double) - sizeof(dm_wall_kind)));   /* after kind and waveform */
#undef LIST_T
LIST_BYTES(WALL_SAVED, 20);
LIST_BYTES(WALL_SAVED_SINCE_V6, 36);

/* The totals; formats 1 and 2 stop before wall_energy. */
#define TOTALS_SAVED_SINCE_V1(F, A)                                            \
  F(f64, time) F(u64, events) F(u64, collisions) F(u64, cell_crossings)        \
  F(u64, stale) F(u64, gate_crossings) A(u64, hits, DM_NHITS)                  \
  F(f64, energy_in) F(f64, energy_lost) A(f64, wall_impulse, 2 * DM_NSIDES)    \
  A(f64, virial, 4) A(f64, kinetic_integral, 4)
#define TOTALS_SAVED_SINCE_V3(F, A) A(f64, wall_energy, DM_NSIDES)
#define TOTALS_SAVED_SINCE_V5(F, A) F(f64, energy_drag)
#define TOTALS_SAVED(F, A)                                                     \
  TOTALS_SAVED_SINCE_V1(F, A) TOTALS_SAVED_SINCE_V3(F, A) TOTALS_SAVED_SINCE_V5(F, A)
#define LIST_T dm_totals
LIST_COVERS(TOTALS_SAVED, NO_FIELDS, 0);
#undef LIST_T
LIST_BYTES(TOTALS_SAVED, 280);

/* The collapse guard; format 1 kept its first two fields only. */
#define GUARD_SAVED_SINCE_V1(F, A) F(u64, window) F(f64, min_fraction)
#define GUARD_SAVED_SINCE_V2(F, A) F(i32, automatic) F(u64, count) F(f64, start) F(u64, collisions)
#define GUARD_SAVED(F, A) GUARD_SAVED_SINCE_V1(F, A) GUARD_SAVED_SINCE_V2(F, A)
#define LIST_T collapse_guard
LIST_COVERS(GUARD_SAVED, NO_FIELDS, sizeof(uint64_t) - sizeof(int));   /* after automatic */
#undef LIST_T
LIST_BYTES(GUARD_SAVED, 44);

/* A pair's restitution law (format 5): its alpha is the table before. */
#define LAW_SAVED(F, A) F(i32, kind) F(f64, threshold) F(f64, beta)
#define LAW_UNSAVED(U) U(alpha)
#define LIST_T dm_law
LIST_COVERS(LAW_SAVED, LAW_UNSAVED, sizeof(double) - sizeof(dm_law_kind));   /* after kind */
#undef LIST_T
#define LAW_BYTES 20
LIST_BYTES(LAW_SAVED, LAW_BYTES);

/* A share of a compartment and species (format 4). */
#define SHARE_SAVED(F, A)                                                      \
  A(f64, kin, 3) A(f64, mom, 2) F(f64, mass) F(f64, since) A(f64, kinetic, 3)  \
  A(f64, virial, 4) F(u64, left) F(u64, right)
#define LIST_T share
LIST_COVERS(SHARE_SAVED, NO_FIELDS, 0);
#undef LIST_T
LIST_BYTES(SHARE_SAVED, 128);

/* Of the simulation itself: the box, the cell grid, the clock and sums. */
#define BOX_SAVED(F, A) F(f64, width) F(f64, height)
#define GRID_SAVED(F, A)                                                       \
  F(f64, cell_size_request) F(i32, cells.nx) F(i32, cells.ny) F(f64, cells.wx) F(f64, cells.wy)
#define CLOCK_SAVED(F, A)                                                      \
  F(f64, base) F(f64, now) F(u64, rebase_every) F(u64, events_since_rebase)    \
  F(f64, tc) F(f64, gravity) A(f64, kin, 4) A(f64, mom, 2) F(f64, mass)
LIST_BYTES(BOX_SAVED, 16);
LIST_BYTES(GRID_SAVED, 32);
#define CLOCK_SAVED_SINCE_V5(F, A) F(f64, drag) F(f64, clock)
LIST_BYTES(CLOCK_SAVED, 104);
LIST_BYTES(CLOCK_SAVED_SINCE_V5, 16);

/* ** Writing **************************************************************/

/* Has joint state q any time or departure? */
static int joint_used(const double *time, const double *out, int ns, uint64_t m, uint64_t q) {
  int used = time[q] != 0;
  for (int k = 0; k < ns; k++) used |= out[k * m + q] != 0;
  return used;
}

static void put_body(writer *w, const body *o) { BODY_SAVED(PUT_F, PUT_A) }

static void put_plan(writer *w, const cellgrid *g, const plan *o) {
  PLAN_SAVED_BEFORE_CELL(PUT_F, PUT_A)
  put_i32(w, plan_cell(g, o));
  PLAN_SAVED_AFTER_CELL(PUT_F, PUT_A)
}

/* Every particle's state and plan, then the cell order. */
static void put_particles(writer *w, const dm_sim *s) {
  put_i64(w, s->n);
  for (long i = 0; i < s->n; i++) {
    put_body(w, &s->b[i]);
    put_plan(w, &s->cells, &s->p[i]);
  }
  int32_t *order = util_alloc((size_t)(s->n > 0 ? s->n : 1), sizeof *order);
  if (!order) {
    w->failed = 1;
    return;
  }
  cell_order(s, order);
  put(w, order, (size_t)s->n * sizeof *order);
  util_free(order);
  put_f64s(w, s->spin, (size_t)s->n);                   /* the spins: format 5 */
}

/* A name's bytes past its end are written as zeros: they are whatever the
   caller's struct held, and the same run must give the same file. */
static void put_species(writer *w, const dm_species *sp) {
  dm_species clean = *sp;
  size_t len = strnlen(clean.name, sizeof clean.name);
  memset(clean.name + len, 0, sizeof clean.name - len);
  const dm_species *o = &clean;
  SPECIES_SAVED(PUT_F, PUT_A)
}
static void put_separator(writer *w, const separator *o) { SEPARATOR_SAVED(PUT_F, PUT_A) }
static void put_wall(writer *w, const dm_wall *o) { WALL_SAVED(PUT_F, PUT_A) }
static void put_plate(writer *w, const dm_wall *o) { WALL_SAVED_SINCE_V6(PUT_F, PUT_A) }
static void put_totals(writer *w, const dm_totals *o) { TOTALS_SAVED(PUT_F, PUT_A) }
static void put_guard(writer *w, const collapse_guard *o) { GUARD_SAVED(PUT_F, PUT_A) }
static void put_share(writer *w, const share *o) { SHARE_SAVED(PUT_F, PUT_A) }
static void put_law(writer *w, const dm_law *o) { LAW_SAVED(PUT_F, PUT_A) }

/* The species, their restitution, the box, its sides and separators, and
   the cell grid. */
static void put_setup(writer *w, const dm_sim *s) {
  const dm_sim *o = s;
  put_i32(w, s->nspecies);
  for (int k = 0; k < s->nspecies; k++) put_species(w, &s->species[k]);
  put_f64s(w, s->alpha, (size_t)s->nspecies * s->nspecies);
  for (int k = 0; k < s->nspecies; k++) put_f64(w, s->species[k].inertia);     /* format 5 */
  put_f64s(w, s->beta, (size_t)s->nspecies * s->nspecies);
  BOX_SAVED(PUT_F, PUT_A)
  for (int k = 0; k < DM_NSIDES; k++) put_wall(w, &s->walls[k]);
  for (int k = 0; k < DM_NSIDES; k++) put_plate(w, &s->walls[k]);   /* format 6 */
  put_i32(w, s->nsep);
  for (int k = 0; k < s->nsep; k++) put_separator(w, &s->sep[k]);
  GRID_SAVED(PUT_F, PUT_A)
}

/* The joint tallies, compartment by compartment: how many states have a
   time or a departure, then each one's index, time and departures per
   species.  (At N = 1600 the full tables are 15 MB a compartment, the
   states a run visits a small part of them.) */
static void put_joint(writer *w, const dm_sim *s) {
  put_i64(w, s->joint_n1);
  put_i64(w, s->joint_n2);
  if (!s->joint_time) return;
  uint64_t m = (uint64_t)(s->joint_n1 + 1) * (uint64_t)(s->joint_n2 + 1);
  for (int c = 0; c < s->ncomp; c++) {
    const double *time = s->joint_time + c * m, *out = s->joint_out + c * s->nspecies * m;
    uint64_t used = 0;
    for (uint64_t q = 0; q < m; q++) used += joint_used(time, out, s->nspecies, m, q);
    put_u64(w, used);
    for (uint64_t q = 0; q < m; q++) {
      if (!joint_used(time, out, s->nspecies, m, q)) continue;
      put_u64(w, q);
      put_f64(w, time[q]);
      for (int k = 0; k < s->nspecies; k++) put_f64(w, out[k * m + q]);
    }
  }
}

/* The compartments' tallies: the flux function's, the joint ones, the
   shares. */
static void put_tallies(writer *w, const dm_sim *s) {
  int nc = dm_ncompartments(s);
  put_i32(w, s->flux_on);
  put_f64s(w, s->comp_since, (size_t)nc);
  if (s->flux_on) {
    put_f64s(w, s->flux_time, (size_t)nc * (s->flux_nmax + 1));
    put_f64s(w, s->flux_out, (size_t)nc * s->nspecies * (s->flux_nmax + 1));
  }
  put_joint(w, s);
  for (int q = 0; q < s->nshares * s->nspecies; q++) put_share(w, &s->shares[q]);
}

static void put_state(writer *w, const dm_sim *s) {
  const dm_sim *o = s;
  put_setup(w, s);
  put_particles(w, s);
  CLOCK_SAVED(PUT_F, PUT_A)
  CLOCK_SAVED_SINCE_V5(PUT_F, PUT_A)
  for (int k = 0; k < DM_NSIDES; k++) put_f64(w, s->walls[k].grip);   /* format 5 */
  put_f64s(w, s->plate_cycles, DM_NSIDES);                            /* format 6 */
  put_totals(w, &s->tot);
  put_guard(w, &s->guard);
  put_tallies(w, s);
  for (int a = 0; a < s->nspecies; a++)
    for (int b = 0; b < s->nspecies; b++) {
      dm_law law = dm_restitution_law(s, a, b);
      put_law(w, &law);
    }
  uint64_t rng_size = gsl_rng_size(s->rng);
  put_u64(w, rng_size);
  put(w, gsl_rng_state(s->rng), rng_size);
}

static void put_header(unsigned char *h, size_t payload_len, uint64_t sum) {
  memset(h, 0, HEADER_SIZE);
  uint32_t version = FORMAT_VERSION, bom = BYTE_ORDER_MARK;
  uint64_t len = payload_len;
  memcpy(h, MAGIC, 8);
  memcpy(h + 8, &version, 4);
  memcpy(h + 12, &bom, 4);
  strncpy((char *)h + 16, dm_version(), 15);
  memcpy(h + 32, &len, 8);
  memcpy(h + 40, &sum, 8);
}

static dm_status fail(char *err, size_t errlen, dm_status st, const char *fmt, const char *path,
                      const char *why) {
  if (errlen) snprintf(err, errlen, fmt, path, why);
  return st;
}

/* The header and the payload through src/util/atomic.c: a temporary file
   beside `path`, flushed to disk and renamed over it. */
static dm_status write_atomically(const char *path, const unsigned char *head,
                                  const unsigned char *data, size_t len, char *err,
                                  size_t errlen) {
  util_atomic a;
  int why = util_atomic_open(&a, path, err, errlen);
  if (!why) {
    util_atomic_put(&a, head, HEADER_SIZE, NULL, 0);    /* a failure waits for commit */
    util_atomic_put(&a, data, len, NULL, 0);
    why = util_atomic_commit(&a, err, errlen);
  }
  return why == 0 ? DM_OK : why == ENOMEM ? DM_ENOMEM : DM_EIO;
}

dm_status dm_save(const dm_sim *s, const char *path, char *err, size_t errlen) {
  writer w = {0};
  put_state(&w, s);
  if (w.failed) {
    util_free(w.data);
    return fail(err, errlen, DM_ENOMEM, "%s: %s", path, "out of memory");
  }
  unsigned char head[HEADER_SIZE];
  put_header(head, w.len, checksum(w.data, w.len));
  dm_status st = write_atomically(path, head, w.data, w.len, err, errlen);
  util_free(w.data);
  return st;
}

/* ** Reading ************************************************************** */

static unsigned char *slurp(const char *path, size_t *len, char *err, size_t errlen) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fail(err, errlen, DM_EIO, "cannot open %s: %s", path, strerror(errno));
    return NULL;
  }
  size_t cap = 1 << 16, n = 0;
  unsigned char *buf = util_alloc(cap, 1);
  for (;;) {
    if (!buf) break;
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap) break;
    unsigned char *grown = cap < ((size_t)1 << 40) ? util_realloc(buf, cap * 2, 1) : NULL;
    if (!grown) {
      util_free(buf);
      buf = NULL;
      break;
    }
    buf = grown;
    cap *= 2;
  }
  int bad = ferror(f);
  fclose(f);
  if (!buf || bad) {
    util_free(buf);
    fail(err, errlen, DM_EIO, "cannot read %s: %s", path, bad ? "read error (is it a folder?)"
                                                             : "out of memory");
    return NULL;
  }
  *len = n;
  return buf;
}

/* Check the header; on success the payload is data[HEADER_SIZE..]. */
static dm_status check_header(const unsigned char *d, size_t len, const char *path,
                              uint32_t *format, char *err, size_t errlen) {
  if (len < HEADER_SIZE || memcmp(d, MAGIC, 8) != 0)
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path,
                len == 0 ? "the file is empty" : "not a demon checkpoint (wrong magic number)");
  uint32_t version, bom;
  uint64_t plen, sum;
  memcpy(&version, d + 8, 4);
  memcpy(&bom, d + 12, 4);
  memcpy(&plen, d + 32, 8);
  memcpy(&sum, d + 40, 8);
  if (bom != BYTE_ORDER_MARK)
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path,
                "written on a machine of the other byte order");
  *format = version;
  if (version < 1 || version > FORMAT_VERSION) {
    char why[96];
    snprintf(why, sizeof why, "format version %u, but this demon reads versions 1 to %u%s",
             version, FORMAT_VERSION, version > FORMAT_VERSION ? " (written by a newer demon)" : "");
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path, why);
  }
  if (plen != len - HEADER_SIZE)
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path,
                plen > len - HEADER_SIZE ? "truncated (shorter than its header says)"
                                         : "has trailing bytes after its data");
  if (checksum(d + HEADER_SIZE, (size_t)plen) != sum)
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path, "corrupt (checksum does not match)");
  return DM_OK;
}

/* Is every index in the loaded state within its range?  A checkpoint that
   passes the checksum but lies (a bug, or a forged file) must not make the
   engine read out of bounds. */
static int finite_pos(double x) { return isfinite(x) && x > 0; }

/* A time of a plan: at or after the particle's clock, or NEVER. */
static int plan_time_ok(double t, double clock) { return t == NEVER || (isfinite(t) && t >= clock); }

/* The neighbour search looks one cell around: a cell is at least the
   largest diameter, unless the box is too small for that (one cell, or the
   three a periodic side needs), as cell_choose makes it. */
static int grid_fits(int n, double w, int periodic, double max_diameter) {
  if (periodic && n < 3) return 0;
  return w >= max_diameter || n == (periodic ? 3 : 1);
}

/* The engine never makes a grid of more cells than the box's area over
   4 N + 64 allows (cells.c: a cell no smaller than that, three a side at
   least where it is periodic): the grid cell_choose picks for the smallest
   cell it may be asked for is the finest it can make for n particles.  A
   loaded grid finer than that is refused before it is allocated (one disk
   could otherwise ask for 32768 x 32768 cells, 4 GiB). */
static const char *grid_within_cap(const dm_sim *s, long n) {
  dm_sim finest = *s;                 /* cell_choose writes only finest.cells */
  finest.n = n;
  finest.max_diameter = 0;            /* the grid's floor is checked apart */
  finest.cell_size_request = DBL_MIN;
  cell_choose(&finest);
  if (s->cells.nx > finest.cells.nx || s->cells.ny > finest.cells.ny)
    return "bad cell grid (finer than the engine makes for its particles)";
  return NULL;
}

/* Is every double of d[0..n) finite, and no larger than a run carries a
   running total (DM_TOTAL_CARRY, demon.h)? */
static int all_finite(const double *d, size_t n) {
  for (size_t k = 0; k < n; k++)
    if (!(fabs(d[k]) <= DM_TOTAL_CARRY)) return 0;
  return 1;
}

/* Particle i's terms of the running sums at the present (its vy carried
   from its own clock under gravity), added to q: kin xx, xy, yy, mom x, y,
   mass, and the sizes of the terms, m v^2 and m (|vx| + |vy|); returns
   its m v^2. */
enum { TERMS = 8 };
static double add_terms(const dm_sim *s, long i, double q[TERMS]) {
  const body *b = &s->b[i];
  double f = drag_velocity_factor(s);      /* the true velocity, with drag */
  double m = s->species[b->species].mass, vx = f * b->vx,
         vy = f * (b->vy - s->gravity * (s->now - b->t));
  q[0] += m * vx * vx;
  q[1] += m * vx * vy;
  q[2] += m * vy * vy;
  q[3] += m * vx;
  q[4] += m * vy;
  q[5] += m;
  q[6] += m * (vx * vx + vy * vy);
  q[7] += m * (fabs(vx) + fabs(vy));
  return m * (vx * vx + vy * vy);
}

/* The running sums of each compartment and species, kept while the flux
   is tallied (gates.c): those of its particles (by the compartment each
   particle is in), once carried from the share's `since` to the present,
   to the tolerances of the box's own sums, as they are kept by the same
   increments. */
static const char *shares_invalid(const dm_sim *s, double tol_kin, double tol_mom, double tol_mass) {
  if (!s->flux_on || s->nshares == 0) return NULL;
  size_t nq = (size_t)s->nshares * (size_t)s->nspecies;
  double *sum = util_alloc(nq * TERMS, sizeof *sum);
  if (!sum) return "out of memory";
  for (long i = 0; i < s->n; i++)
    if (s->p[i].comp >= 0 && s->p[i].comp < s->nshares)           /* checked elsewhere */
      add_terms(s, i, sum + TERMS * ((size_t)s->p[i].comp * (size_t)s->nspecies + s->b[i].species));
  const char *why = NULL;
  for (size_t k = 0; k < nq && !why; k++) {
    share now = s->shares[k], *h = &now;   /* kept at its `since`: carried to the present */
    share_advance(h, s->now, s->gravity, s->drag);
    const double *q = sum + TERMS * k;
    if (fabs(h->kin[0] - q[0]) > tol_kin || fabs(h->kin[1] - q[1]) > tol_kin ||
        fabs(h->kin[2] - q[2]) > tol_kin || fabs(h->mom[0] - q[3]) > tol_mom ||
        fabs(h->mom[1] - q[4]) > tol_mom || fabs(h->mass - q[5]) > tol_mass)
      why = "a compartment's running sums (kinetic tensor, momentum, mass) are not those of its "
            "particles";
  }
  util_free(sum);
  return why;
}

/* The running sums: every total finite, and the kinetic tensor, momentum
   and mass of the clock block those of the particles (each disk's vy
   carried from its own clock to the present under gravity, as the run
   keeps them), to 10^-6 of the sum of the terms' sizes: the run adds to
   them event by event and recomputes them at each rebase, so that they
   drift by round-off only. */
static const char *sums_invalid(const dm_sim *s) {
  const dm_totals *t = &s->tot;
  if (!all_finite(&t->energy_in, 1) || !all_finite(&t->energy_lost, 1) ||
      !all_finite(&t->energy_drag, 1) ||
      !all_finite(&t->wall_impulse[0][0], 2 * DM_NSIDES) || !all_finite(&t->virial[0][0], 4) ||
      !all_finite(&t->kinetic_integral[0][0], 4) || !all_finite(t->wall_energy, DM_NSIDES))
    return "a running total is not finite (or above 1e250, more than a run carries)";
  for (int q = 0; q < s->nshares * s->nspecies; q++) {
    const share *h = &s->shares[q];
    if (!all_finite(h->kin, 3) || !all_finite(h->mom, 2) || !all_finite(&h->mass, 1) ||
        !all_finite(&h->since, 1) || !all_finite(h->kinetic, 3) || !all_finite(&h->virial[0][0], 4))
      return "a compartment's running sums are not finite";
  }
  double q[TERMS] = {0};
  for (long i = 0; i < s->n; i++)
    if (!(add_terms(s, i, q) <= DM_ENERGY_CARRY))
      return "a particle's m v^2 is above 1e150, more than a run gives a disk (DM_ENERGY_CARRY)";
  const double *kin = q, *mom = q + 3, mass = q[5], size_kin = q[6], size_mom = q[7];
  const double tol = 1e-6;
  if (!all_finite(&s->kin[0][0], 4) || !all_finite(s->mom, 2) || !isfinite(s->mass) ||
      !isfinite(size_kin) || !isfinite(size_mom) || !isfinite(mass))
    return "the running sums are not finite";
  if (s->kin[0][1] != s->kin[1][0] || fabs(s->kin[0][0] - kin[0]) > tol * size_kin ||
      fabs(s->kin[0][1] - kin[1]) > tol * size_kin || fabs(s->kin[1][1] - kin[2]) > tol * size_kin ||
      fabs(s->mom[0] - mom[0]) > tol * size_mom || fabs(s->mom[1] - mom[1]) > tol * size_mom ||
      fabs(s->mass - mass) > tol * mass)
    return "the running sums (kinetic tensor, momentum, mass) are not those of the particles";
  return shares_invalid(s, tol * size_kin, tol * size_mom, tol * mass);
}

/* A particle's position at its clock lies in the cell it is filed in (up
   to round-off: one on a boundary may be filed on either side). */
static int in_its_cell(const dm_sim *s, long i) {
  const cellgrid *g = &s->cells;
  int cx = s->p[i].cx, cy = s->p[i].cy;
  double ex = 1e-9 * g->wx, ey = 1e-9 * g->wy, x = s->b[i].x, y = s->b[i].y;
  return x >= cx * g->wx - ex && x <= (cx + 1) * g->wx + ex && y >= cy * g->wy - ey &&
         y <= (cy + 1) * g->wy + ey;
}

static const char *check_state(dm_sim *s) {
  long ncell = (long)s->cells.nx * s->cells.ny;
  if (!finite_pos(s->width) || !finite_pos(s->height) || !finite_pos(s->cells.wx) ||
      !finite_pos(s->cells.wy) || fabs(s->cells.wx * s->cells.nx - s->width) > 1e-9 * s->width ||
      fabs(s->cells.wy * s->cells.ny - s->height) > 1e-9 * s->height)
    return "the box or its cell grid is invalid";
  /* The time a run reaches starts at 0 and grows; the rebase period is
     the one refresh (sim.c) sets for N. */
  if (!(s->base >= 0 && s->base <= DM_TOTAL_CARRY) || !(s->now >= 0 && s->now <= DM_TOTAL_CARRY) ||
      !isfinite(s->cell_size_request) || s->rebase_every != 32 * (uint64_t)s->n + 1024 ||
      s->tot.time != s->base + s->clock)    /* the engine keeps them so, exactly */
    return "the clock is invalid";
  if (geo_separators_invalid(s, s->sep, s->nsep, NULL)) return "a separator is invalid";
  /* Every rule of demon.new and the setters on the set-up (bounds.c). */
  if (bnd_check_setup(s) != DM_OK) return s->err;
  if (!grid_fits(s->cells.nx, s->cells.wx, s->cells.periodic_x, s->max_diameter) ||
      !grid_fits(s->cells.ny, s->cells.wy, s->cells.periodic_y, s->max_diameter))
    return "the cell grid is finer than the largest disk";
  for (long c = 0; c < ncell; c++)
    if (s->cells.chunks[c].next < -1 || s->cells.chunks[c].next >= s->cells.ncap)
      return "a cell list is broken";
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    const plan *p = &s->p[i];
    if (b->species >= s->nspecies || b->slot < 0 || b->slot >= s->cells.ncap * LANES ||
        s->cells.chunks[slot_chunk(b->slot)].id[slot_lane(b->slot)] != i)
      return "a particle is invalid";
    if (p->cx >= s->cells.nx || p->cy >= s->cells.ny || p->partner < -1 || p->partner >= s->n ||
        p->wall < WALL_NONE || p->wall >= geo_nwalls(s) || p->cross < 0 || p->cross > CROSS_GATE)
      return "a particle's plan is invalid";
    if (p->partner < 0 && isfinite(p->t_coll)) return "a particle's plan is invalid";
    if (!isfinite(b->x) || !isfinite(b->y) || !isfinite(b->vx) || !isfinite(b->vy) ||
        !isfinite(b->t) || b->t > s->now || isnan(b->t_last))
      return "a particle's state is invalid";
    if (!plan_time_ok(p->t_coll, s->now) || !plan_time_ok(p->t_wall, s->now) ||
        !plan_time_ok(p->t_cross, s->now))
      return "a particle's plan is invalid";
    if (p->wall == WALL_NONE && isfinite(p->t_wall)) return "a particle's plan is invalid";
    if (!in_its_cell(s, i)) return "a particle is outside the cell it is filed in";
  }
  const char *why = sums_invalid(s);
  if (why) return why;
  /* Last, as it needs every particle in its cell: disks that overlap each
     other or a wall are no state the engine makes. */
  if (dm_overlaps(s) != 0) return "disks overlap (each other or a wall)";
  return NULL;
}

/* The particles' fields and the cell order, read into place. */
/* File the particles in their cells in the saved order, once it is known
   to list each particle exactly once, cell by cell. */
static const char *restore_cells(dm_sim *s, const int32_t *order) {
  unsigned char *seen = util_alloc((size_t)(s->n > 0 ? s->n : 1), 1);
  if (!seen) return "out of memory";
  const char *why = NULL;
  for (long k = 0; k < s->n && !why; k++) {
    int32_t j = order[k];
    if (j < 0 || j >= s->n || seen[j] ||
        (k > 0 && plan_cell(&s->cells, &s->p[j]) < plan_cell(&s->cells, &s->p[order[k - 1]])))
      why = "a cell list is broken";
    else seen[j] = 1;
  }
  util_free(seen);
  if (!why && cell_restore(s, order)) why = "out of memory";
  return why;
}

static void get_body(reader *r, body *o) { BODY_SAVED(GET_F, GET_A) }

/* A plan, and the cell it is filed in (-1 if the file is short). */
static int32_t get_plan(reader *r, plan *o) {
  PLAN_SAVED_BEFORE_CELL(GET_F, GET_A)
  int32_t cell = get_i32(r);
  PLAN_SAVED_AFTER_CELL(GET_F, GET_A)
  return r->failed ? -1 : cell;
}

static const char *get_particles(reader *r, dm_sim *s, size_t ncell, uint32_t version) {
  long n = (long)get_i64(r);
  if (r->failed || n < 0 || n > INT32_MAX / 2) return "bad particle count";
  if ((size_t)n * PARTICLE_BYTES > r->len - r->pos) return "truncated";
  const char *grid = grid_within_cap(s, n);
  if (grid) return grid;
  if (body_reserve(s, n > 0 ? n : 1)) return "out of memory";
  if (cell_alloc(s)) return "out of memory";
  s->n = n;
  for (long i = 0; i < n; i++) {
    body *b = &s->b[i];
    plan *p = &s->p[i];
    memset(b, 0, sizeof *b);
    memset(p, 0, sizeof *p);
    s->spin[i] = 0;
    get_body(r, b);
    int32_t cell = get_plan(r, p);
    if (cell < 0 || (size_t)cell >= ncell) return "a particle's plan is invalid";
    plan_set_cell(&s->cells, p, cell);
  }
  int32_t *order = util_alloc((size_t)(n > 0 ? n : 1), sizeof *order);
  if (!order) return "out of memory";
  get(r, order, (size_t)n * sizeof *order);
  const char *why = r->failed ? "truncated" : restore_cells(s, order);
  util_free(order);
  if (why) return why;
  if (version >= 5) {                                   /* the spins */
    if ((size_t)n * sizeof(double) > r->len - r->pos) return "truncated";
    get_f64s(r, s->spin, (size_t)n);
    for (long i = 0; i < n; i++)
      if (!isfinite(s->spin[i])) return "a particle's spin is invalid";
  }
  return NULL;
}

/* Format 1: the structs of demon 0.1, and the cell lists threaded through
   them.  Read as they were laid out, then moved field by field. */
typedef struct {
  double x, y, vx, vy, t, t_last;
  uint32_t ncoll;
  uint16_t species, mark;
  int32_t cell_next, cell_prev;
} body_v1;
typedef struct {
  double t_coll, t_wall, t_cross;
  int32_t partner;
  uint32_t partner_ncoll;
  int32_t cell;
  int16_t wall;
  int8_t cross, spare;
  int16_t comp;
} plan_v1;
_Static_assert(sizeof(body_v1) == 64 && sizeof(plan_v1) == 48,
               "format 1's particle records are the structs of demon 0.1, byte for byte");

static const char *get_particles_v1(reader *r, dm_sim *s, size_t ncell) {
  if (ncell * sizeof(int32_t) > r->len - r->pos) return "truncated";
  int32_t *head = util_alloc(ncell, sizeof *head);
  if (!head) return "out of memory";
  get(r, head, ncell * sizeof *head);
  long n = (long)get_i64(r);
  const char *why = NULL;
  body_v1 *b = NULL;
  plan_v1 *p = NULL;
  int32_t *order = NULL;
  if (r->failed || n < 0 || n > INT32_MAX / 2) why = "bad particle count";
  else if ((size_t)n * (sizeof *b + sizeof *p) > r->len - r->pos) why = "truncated";
  else if ((why = grid_within_cap(s, n)) != NULL) {}
  else if (body_reserve(s, n > 0 ? n : 1) ||
           cell_alloc(s) ||
           !(b = util_alloc((size_t)(n > 0 ? n : 1), sizeof *b)) ||
           !(p = util_alloc((size_t)(n > 0 ? n : 1), sizeof *p)) ||
           !(order = util_alloc((size_t)(n > 0 ? n : 1), sizeof *order)))
    why = "out of memory";
  if (!why) {
    s->n = n;
    get(r, b, (size_t)n * sizeof *b);
    get(r, p, (size_t)n * sizeof *p);
    for (long i = 0; i < n; i++) {
      s->spin[i] = 0;
      s->b[i] = (body){.x = b[i].x, .y = b[i].y, .vx = b[i].vx, .vy = b[i].vy, .t = b[i].t,
                       .t_last = b[i].t_last, .ncoll = b[i].ncoll, .species = b[i].species};
      s->p[i] = (plan){.t_coll = p[i].t_coll, .t_wall = p[i].t_wall, .t_cross = p[i].t_cross,
                       .partner = p[i].partner, .partner_ncoll = p[i].partner_ncoll,
                       .wall = p[i].wall, .cross = p[i].cross, .comp = p[i].comp};
      if (p[i].cell < 0 || (size_t)p[i].cell >= ncell) why = "a particle's plan is invalid";
      else plan_set_cell(&s->cells, &s->p[i], p[i].cell);
    }
    /* The lists, walked from their heads: at most n steps in all, so a
       forged cycle ends as a broken list. */
    long k = 0;
    for (size_t c = 0; c < ncell && !why; c++)
      for (int32_t j = head[c]; j != -1 && !why; j = b[j].cell_next) {
        if (j < -1 || j >= n || k >= n) why = "a cell list is broken";
        else order[k++] = j;
      }
    if (!why && k != n) why = "a cell list is broken";
    if (!why) why = restore_cells(s, order);
  }
  util_free(head);
  util_free(b);
  util_free(p);
  util_free(order);
  return why;
}

static void get_wall(reader *r, dm_wall *o) { WALL_SAVED(GET_F, GET_A) }
static void get_plate(reader *r, dm_wall *o) { WALL_SAVED_SINCE_V6(GET_F, GET_A) }

/* Formats 1 and 2 saved the struct of their day: a 4-byte kind, 4 bytes
   of padding, the saw-tooth speed. */
static void get_walls(reader *r, dm_sim *s, uint32_t version) {
  for (int k = 0; k < DM_NSIDES; k++) {
    dm_wall *w = &s->walls[k];
    if (version >= 3) {
      get_wall(r, w);
    } else {
      w->kind = (dm_wall_kind)get_i32(r);
      (void)get_i32(r);                           /* the padding */
      w->v0 = get_f64(r);
      w->T = 0;
    }
  }
  for (int k = 0; k < DM_NSIDES; k++) {          /* no plates before format 6 */
    dm_wall *w = &s->walls[k];
    w->amplitude = w->frequency = w->phase = w->loss = 0;
    w->waveform = DM_WAVE_SINE;
    if (version >= 6) get_plate(r, w);
  }
}

static void get_totals(reader *r, dm_totals *o, uint32_t version) {
  TOTALS_SAVED_SINCE_V1(GET_F, GET_A)
  memset(o->wall_energy, 0, sizeof o->wall_energy);   /* not kept before format 3 */
  if (version >= 3) {
    TOTALS_SAVED_SINCE_V3(GET_F, GET_A)
  }
  o->energy_drag = 0;                                 /* no drag before format 5 */
  if (version >= 5) {
    TOTALS_SAVED_SINCE_V5(GET_F, GET_A)
  }
}

/* Format 1's windows began at each run. */
static void get_guard(reader *r, collapse_guard *o, uint32_t version, const dm_totals *t) {
  GUARD_SAVED_SINCE_V1(GET_F, GET_A)
  if (version >= 2) {
    GUARD_SAVED_SINCE_V2(GET_F, GET_A)
  } else {
    o->start = t->time;
    o->collisions = t->collisions;
  }
}

/* The count of each species is that of its particles. */
static const char *species_counts_ok(const dm_sim *s) {
  long *n = util_alloc((size_t)s->nspecies, sizeof *n);
  if (!n) return "out of memory";
  const char *why = NULL;
  for (long i = 0; i < s->n && !why; i++)
    if (s->b[i].species >= s->nspecies) why = "a particle is invalid";
    else n[s->b[i].species]++;
  for (int k = 0; k < s->nspecies && !why; k++)
    if (s->species[k].count != n[k]) why = "a species count does not match its particles";
  util_free(n);
  return why;
}

/* The joint tallies as put_joint wrote them, into the tables
   gates_rebuild made for the same species counts. */
static const char *get_joint(reader *r, dm_sim *s) {
  long n1 = (long)get_i64(r), n2 = (long)get_i64(r);
  if (r->failed) return "truncated";
  if (n1 != s->joint_n1 || n2 != s->joint_n2) return "bad joint flux tallies";
  if (!s->joint_time) return NULL;
  uint64_t m = (uint64_t)(n1 + 1) * (uint64_t)(n2 + 1);
  for (int c = 0; c < s->ncomp; c++) {
    double *time = s->joint_time + c * m, *out = s->joint_out + c * s->nspecies * m;
    uint64_t used = get_u64(r);
    if (r->failed) return "truncated";
    if (used > m) return "bad joint flux tallies";
    if (used * (16 + 8 * (uint64_t)s->nspecies) > r->len - r->pos) return "truncated";
    uint64_t last = 0;
    for (uint64_t u = 0; u < used; u++) {
      uint64_t q = get_u64(r);
      if (q >= m || (u > 0 && q <= last)) return "bad joint flux tallies";
      last = q;
      time[q] = get_f64(r);
      for (int k = 0; k < s->nspecies; k++) out[k * m + q] = get_f64(r);
      if (!(time[q] >= 0 && time[q] <= DM_TOTAL_CARRY)) return "bad joint flux tallies";
      for (int k = 0; k < s->nspecies; k++)
        if (!(out[k * m + q] >= 0 && out[k * m + q] <= DM_TOTAL_CARRY)) return "bad joint flux tallies";
    }
  }
  return r->failed ? "truncated" : NULL;
}

static void get_share(reader *r, share *o) { SHARE_SAVED(GET_F, GET_A) }

static const char *get_shares(reader *r, dm_sim *s) {
  for (int q = 0; q < s->nshares * s->nspecies; q++) {
    share *h = &s->shares[q];
    get_share(r, h);
    if (r->failed) return "truncated";
    if (!(isfinite(h->since) && h->since <= s->now) || !isfinite(h->mass)) return "bad per-compartment tallies";
  }
  return NULL;
}

static void get_species(reader *r, dm_species *o) { SPECIES_SAVED(GET_F, GET_A) }
static void get_law(reader *r, dm_law *o) { LAW_SAVED(GET_F, GET_A) }

/* The laws of format 5 with the alpha of the table, kept if one is not
   constant (as the engine keeps them, sim.c); before format 5, every pair
   the constant law.  The reader's checks (bounds.c) judge them. */
static const char *get_laws(reader *r, dm_sim *s, size_t npairs, uint32_t version) {
  if (version < 5) return NULL;
  if (npairs * LAW_BYTES > r->len - r->pos) return "truncated";
  if (!(s->law = util_alloc(npairs, sizeof *s->law))) return "out of memory";
  int constant = 1;
  for (size_t k = 0; k < npairs; k++) {
    dm_law *l = &s->law[k];
    l->alpha = s->alpha[k];
    get_law(r, l);
    constant &= l->kind == DM_LAW_CONSTANT && l->threshold == 0 && l->beta == 0;
  }
  if (constant) {
    util_free(s->law);
    s->law = NULL;
  }
  return NULL;
}
static void get_separator(reader *r, separator *o) { SEPARATOR_SAVED(GET_F, GET_A) }

/* The species, their restitution, the box, its sides and separators, and
   the cell grid, each checked before anything uses it. */
static const char *get_setup(reader *r, dm_sim *s, uint32_t version) {
  dm_sim *o = s;
  s->nspecies = get_i32(r);
  if (r->failed || s->nspecies < 1 || s->nspecies > 1 << 12) return "bad species count";
  size_t ns = (size_t)s->nspecies;
  s->species = util_alloc(ns, sizeof *s->species);
  s->alpha = util_alloc(ns * ns, sizeof *s->alpha);
  s->beta = util_alloc(ns * ns, sizeof *s->beta);
  s->contact2 = util_alloc(ns * ns, sizeof *s->contact2);
  s->half_diameter = util_alloc(ns, sizeof *s->half_diameter);
  if (!s->species || !s->alpha || !s->beta || !s->contact2 || !s->half_diameter)
    return "out of memory";
  for (size_t k = 0; k < ns; k++) get_species(r, &s->species[k]);
  sim_derive_diameters(s);   /* now: the grid made for the particles (its walled cells) needs them */
  get_f64s(r, s->alpha, ns * ns);
  for (size_t k = 0; k < ns; k++) s->species[k].inertia = 0.5;   /* smooth before format 5 */
  for (size_t k = 0; k < ns * ns; k++) s->beta[k] = -1;
  if (version >= 5) {
    for (size_t k = 0; k < ns; k++) s->species[k].inertia = get_f64(r);
    get_f64s(r, s->beta, ns * ns);
  }
  sim_roughness_changed(s);
  BOX_SAVED(GET_F, GET_A)
  get_walls(r, s, version);
  if (r->failed) return "truncated";     /* not a field read from the zeros after the end */
  for (int k = 0; k < DM_NSIDES; k++)
    if (geo_wall_invalid(&s->walls[k]) ||
        (s->walls[k].kind == DM_WALL_VIBRATING && k != DM_BOTTOM && k != DM_TOP))
      return "a wall is invalid";
  s->nsep = get_i32(r);
  if (r->failed || s->nsep < 0 || s->nsep > 1 << 16) return "bad separator count";
  if (s->nsep && !(s->sep = util_alloc((size_t)s->nsep, sizeof *s->sep))) return "out of memory";
  for (int k = 0; k < s->nsep; k++) get_separator(r, &s->sep[k]);
  if (r->failed) return "truncated";
  if (geo_separators_invalid(s, s->sep, s->nsep, NULL)) return "a separator is invalid";
  GRID_SAVED(GET_F, GET_A)
  if (r->failed || s->cells.nx < 1 || s->cells.ny < 1 || s->cells.nx > 1 << 15 ||
      s->cells.ny > 1 << 15 || !finite_pos(s->width) || !finite_pos(s->height) ||
      !finite_pos(s->cells.wx) || !finite_pos(s->cells.wy) ||
      fabs(s->cells.wx * s->cells.nx - s->width) > 1e-9 * s->width ||
      fabs(s->cells.wy * s->cells.ny - s->height) > 1e-9 * s->height)
    return "bad cell grid";
  s->cells.periodic_x = s->walls[DM_LEFT].kind == DM_WALL_PERIODIC;
  s->cells.periodic_y = s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC;
  return NULL;
}

/* The compartments' tallies: the compartments rebuilt from the positions,
   each particle's own from its plan, and the tallies from the file. */
static const char *get_tallies(reader *r, dm_sim *s, uint32_t version) {
  s->flux_on = get_i32(r);
  if (r->failed || (s->flux_on != 0 && s->flux_on != 1)) return "bad flux tallies";
  const char *why_counts = species_counts_ok(s);   /* they size the joint tallies */
  if (why_counts) return why_counts;
  int bad = gates_rebuild(s, 1);
  if (bad) return bad == -1 ? "out of memory" : "a particle's compartment is invalid";
  int nc = dm_ncompartments(s);
  get_f64s(r, s->comp_since, (size_t)nc);
  /* When each compartment's population last changed: a time of the run
     so far (a later one would tally a negative time held, which the next
     load refuses). */
  for (int c = 0; c < nc; c++)
    if (!(s->comp_since[c] >= 0 && s->comp_since[c] <= s->base + s->clock)) return "bad flux tallies";
  if (s->flux_on) {
    long m = s->flux_nmax + 1;
    if ((size_t)nc * (1 + s->nspecies) * m * sizeof(double) > r->len - r->pos) return "truncated";
    get_f64s(r, s->flux_time, (size_t)nc * m);
    get_f64s(r, s->flux_out, (size_t)nc * s->nspecies * m);
    /* times held and departures: counts of the run, >= 0 and within what it carries */
    for (size_t k = 0; k < (size_t)nc * m; k++)
      if (!(s->flux_time[k] >= 0 && s->flux_time[k] <= DM_TOTAL_CARRY)) return "bad flux tallies";
    for (size_t k = 0; k < (size_t)nc * s->nspecies * m; k++)
      if (!(s->flux_out[k] >= 0 && s->flux_out[k] <= DM_TOTAL_CARRY)) return "bad flux tallies";
  }
  if (version < 4) {
    shares_recompute(s);           /* not kept before format 4 */
    return NULL;
  }
  const char *why = get_joint(r, s);
  return why ? why : get_shares(r, s);
}

static const char *get_state(reader *r, dm_sim *s, uint32_t version) {
  dm_sim *o = s;
  const char *why = get_setup(r, s, version);
  if (why) return why;
  size_t ncell = (size_t)s->cells.nx * (size_t)s->cells.ny;
  why = version == 1 ? get_particles_v1(r, s, ncell) : get_particles(r, s, ncell, version);
  if (why) return why;
  CLOCK_SAVED(GET_F, GET_A)
  if (!(s->gravity >= 0 && isfinite(s->gravity))) return "bad gravity";
  s->drag = 0;                                         /* no drag before format 5 */
  s->clock = s->now;
  for (int k = 0; k < DM_NSIDES; k++) s->walls[k].grip = 0;   /* smooth before format 5 */
  if (version >= 5) {
    CLOCK_SAVED_SINCE_V5(GET_F, GET_A)
    for (int k = 0; k < DM_NSIDES; k++) s->walls[k].grip = get_f64(r);
    for (int k = 0; k < DM_NSIDES; k++)
      if (geo_wall_invalid(&s->walls[k])) return "a wall is invalid";
    if (version >= 6) {
      get_f64s(r, s->plate_cycles, DM_NSIDES);
      for (int k = 0; k < DM_NSIDES; k++)
        if (!(s->plate_cycles[k] >= 0 && s->plate_cycles[k] < 1) ||
            (s->walls[k].kind != DM_WALL_VIBRATING && s->plate_cycles[k] != 0))
          return "bad plate phase";
    }
    char why_drag[DM_ERR_MAX];
    if (bnd_scale(s->drag, 1, why_drag) || (s->drag > 0 && s->gravity > 0)) return "bad drag";
    /* the flight variable stays below 1 / drag; the clock is its time */
    if (s->drag > 0 ? !(s->drag * s->now < 1 && s->clock >= 0 && isfinite(s->clock))
                    : s->clock != s->now)
      return "bad clock";
  }
  get_totals(r, &s->tot, version);
  get_guard(r, &s->guard, version, &s->tot);
  if (r->failed || !(s->guard.min_fraction > 0) || !isfinite(s->guard.start) ||
      (s->guard.automatic != 0 && s->guard.automatic != 1))
    return "bad collapse guard";
  why = get_tallies(r, s, version);
  if (why) return why;
  why = get_laws(r, s, (size_t)s->nspecies * (size_t)s->nspecies, version);
  if (why) return why;
  uint64_t rng_size = get_u64(r);
  if (r->failed) return "truncated";
  if (!(s->rng = sim_rng_new())) return "out of memory";
  if (rng_size != gsl_rng_size(s->rng)) return "bad random generator state";
  get(r, gsl_rng_state(s->rng), rng_size);
  if (r->failed) return "truncated";
  if (r->pos != r->len) return "has trailing bytes after its data";
  return NULL;
}

/* A simulation from a payload of the given format, every field checked;
   NULL and *why when it cannot be (a message of the set-up's checks,
   written into the sim, is copied to buf[DM_ERR_MAX] before it is freed). */
static dm_sim *from_payload(const unsigned char *data, size_t len, uint32_t format,
                            const char **why, char *buf) {
  dm_sim *s = util_alloc(1, sizeof *s);
  *why = s ? NULL : "out of memory";
  if (s && cal_init(&s->cal, 0)) *why = "out of memory";
  if (!*why) {
    reader r = {data, len, 0, 0};
    *why = get_state(&r, s, format);
  }
  if (!*why) *why = check_state(s);
  if (!*why) cell_sync_all(s);   /* the lanes' radii: known once derived */
  if (!*why && ev_first_bad_plan(s) >= 0)
    *why = "a particle's predicted events are not those of its path (a forged plan)";
  if (!*why) *why = ev_schedule_all(s) ? "out of memory" : NULL;
  if (*why) {
    if (s && *why == s->err) *why = memcpy(buf, s->err, DM_ERR_MAX);
    dm_free(s);
    return NULL;
  }
  return s;
}

dm_sim *dm_load(const char *path, char *err, size_t errlen) {
  size_t len;
  unsigned char *data = slurp(path, &len, err, errlen);
  if (!data) return NULL;
  uint32_t format;
  if (check_header(data, len, path, &format, err, errlen) != DM_OK) {
    util_free(data);
    return NULL;
  }
  const char *why;
  char buf[DM_ERR_MAX];
  dm_sim *s = from_payload(data + HEADER_SIZE, len - HEADER_SIZE, format, &why, buf);
  util_free(data);
  if (!s) fail(err, errlen, DM_EFORMAT, "%s: %s", path, why);
  return s;
}

/* ** An image in memory ****************************************************
** The payload of a checkpoint without the file: what dm_set puts back
** when a change fails, so that the simulation goes on as if it had never
** been touched (the checkpoint's own guarantee). */

void *state_image(const dm_sim *s, size_t *len) {
  writer w = {0};
  put_state(&w, s);
  if (w.failed) {
    util_free(w.data);
    return NULL;
  }
  *len = w.len;
  return w.data ? w.data : util_alloc(1, 1);
}

dm_sim *state_from_image(const void *image, size_t len) {
  const char *why;
  char buf[DM_ERR_MAX];
  return from_payload(image, len, FORMAT_VERSION, &why, buf);
}

/* An exact copy: the state through its image, as a checkpoint would take
   it, so that the copy continues bit for bit as the original does (the
   image and the copy are taken from the memory budget like every block).
   What is not part of the state is not copied: attached fields, the error
   message. */
dm_sim *dm_copy(const dm_sim *s, char *err, size_t errlen) {
  size_t len;
  void *image = state_image(s, &len);
  if (!image) {
    fail(err, errlen, DM_ENOMEM, "%s: %s", "copy", "out of memory (for the image of the state)");
    return NULL;
  }
  const char *why;
  char buf[DM_ERR_MAX];
  dm_sim *c = from_payload(image, len, FORMAT_VERSION, &why, buf);
  util_free(image);
  if (!c) fail(err, errlen, DM_ENOMEM, "%s: %s", "copy", why);
  return c;
}
