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
** in-memory layout can change without changing the file; format 1 (the
** structs of demon 0.1 as they were) is still read.  Format 3 adds the
** thermal wall's temperature and the energy given by each side; walls and
** totals are written by name too, and formats 1 and 2 are read with their
** walls and totals as they were (kind, padding, v0; no energy per side).
** Format 4 adds the joint flux tallies (sparse: only the states visited
** or departed from) and the shares per compartment and species; an older
** file loads with the shares counted afresh from its particles and their
** integrals and counters, like its joint tallies, starting at zero.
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
#include <gsl/gsl_rng.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/atomic.h"
#include "util/hash.h"

#define MAGIC "DEMONSIM"
#define FORMAT_VERSION 4u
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
    unsigned char *d = realloc(w->data, cap);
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

#define PUT(w, x) put((w), &(x), sizeof(x))
#define GET(r, x) get((r), &(x), sizeof(x))

/* The checksum of a payload (src/util/hash.h: FNV-1a from demon's start). */
static uint64_t checksum(const unsigned char *p, size_t n) {
  return util_fnv1a(UTIL_FNV1A_DEMON_START, p, n);
}

/* ** Writing **************************************************************/

/* Has joint state q any time or departure? */
static int joint_used(const double *time, const double *out, int ns, uint64_t m, uint64_t q) {
  int used = time[q] != 0;
  for (int k = 0; k < ns; k++) used |= out[k * m + q] != 0;
  return used;
}

/* Every particle's state and plan, field by field, then the cell order. */
static void put_particles(writer *w, const dm_sim *s) {
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    const plan *p = &s->p[i];
    PUT(w, b->x); PUT(w, b->y); PUT(w, b->vx); PUT(w, b->vy);
    PUT(w, b->t); PUT(w, b->t_last); PUT(w, b->ncoll); PUT(w, b->species);
    PUT(w, p->t_coll); PUT(w, p->t_wall); PUT(w, p->t_cross);
    int32_t cell = plan_cell(&s->cells, p);
    PUT(w, p->partner); PUT(w, p->partner_ncoll); PUT(w, cell);
    PUT(w, p->wall); PUT(w, p->cross); PUT(w, p->comp);
  }
  int32_t *order = malloc((size_t)(s->n > 0 ? s->n : 1) * sizeof *order);
  if (!order) {
    w->failed = 1;
    return;
  }
  cell_order(s, order);
  put(w, order, (size_t)s->n * sizeof *order);
  free(order);
}

/* The four sides: kind, saw-tooth speed, thermal temperature. */
static void put_walls(writer *w, const dm_sim *s) {
  for (int k = 0; k < DM_NSIDES; k++) {
    int32_t kind = (int32_t)s->walls[k].kind;
    PUT(w, kind);
    PUT(w, s->walls[k].v0);
    PUT(w, s->walls[k].T);
  }
}

/* The running totals, field by field; formats 1 and 2 stop before
   wall_energy (their struct had no padding, so these are its bytes). */
#define TOTALS_FIELDS(IO, f, t)                                               \
  do {                                                                        \
    IO(f, (t)->time); IO(f, (t)->events); IO(f, (t)->collisions);             \
    IO(f, (t)->cell_crossings); IO(f, (t)->stale); IO(f, (t)->gate_crossings); \
    IO(f, (t)->hits); IO(f, (t)->energy_in); IO(f, (t)->energy_lost);         \
    IO(f, (t)->wall_impulse); IO(f, (t)->virial); IO(f, (t)->kinetic_integral); \
  } while (0)

static void put_totals(writer *w, const dm_totals *t) {
  TOTALS_FIELDS(PUT, w, t);
  PUT(w, t->wall_energy);
}

/* The joint tallies, compartment by compartment: how many states have a
   time or a departure, then each one's index, time and departures per
   species.  (At N = 1600 the full tables are 15 MB a compartment, the
   states a run visits a small part of them.) */
static void put_joint(writer *w, const dm_sim *s) {
  PUT(w, s->joint_n1);
  PUT(w, s->joint_n2);
  if (!s->joint_time) return;
  uint64_t m = (uint64_t)(s->joint_n1 + 1) * (uint64_t)(s->joint_n2 + 1);
  for (int c = 0; c < s->ncomp; c++) {
    const double *time = s->joint_time + c * m, *out = s->joint_out + c * s->nspecies * m;
    uint64_t used = 0;
    for (uint64_t q = 0; q < m; q++) used += joint_used(time, out, s->nspecies, m, q);
    PUT(w, used);
    for (uint64_t q = 0; q < m; q++) {
      if (!joint_used(time, out, s->nspecies, m, q)) continue;
      PUT(w, q);
      PUT(w, time[q]);
      for (int k = 0; k < s->nspecies; k++) PUT(w, out[k * m + q]);
    }
  }
}

/* The shares, field by field (SHARE_FIELDS: the same list to read). */
#define SHARE_FIELDS(IO, f, q)                                                 \
  do {                                                                         \
    IO(f, (q)->kin); IO(f, (q)->mom); IO(f, (q)->mass); IO(f, (q)->since);     \
    IO(f, (q)->kinetic); IO(f, (q)->virial); IO(f, (q)->left); IO(f, (q)->right); \
  } while (0)

static void put_shares(writer *w, const dm_sim *s) {
  for (int q = 0; q < s->nshares * s->nspecies; q++) SHARE_FIELDS(PUT, w, &s->shares[q]);
}

static void put_state(writer *w, const dm_sim *s) {
  PUT(w, s->nspecies);
  put(w, s->species, (size_t)s->nspecies * sizeof *s->species);
  put(w, s->alpha, (size_t)s->nspecies * s->nspecies * sizeof *s->alpha);
  PUT(w, s->width);
  PUT(w, s->height);
  put_walls(w, s);
  PUT(w, s->nsep);
  put(w, s->sep, (size_t)s->nsep * sizeof *s->sep);
  PUT(w, s->cell_size_request);
  PUT(w, s->cells.nx);
  PUT(w, s->cells.ny);
  PUT(w, s->cells.wx);
  PUT(w, s->cells.wy);
  PUT(w, s->n);
  put_particles(w, s);
  PUT(w, s->base);
  PUT(w, s->now);
  PUT(w, s->rebase_every);
  PUT(w, s->events_since_rebase);
  PUT(w, s->tc);
  PUT(w, s->gravity);
  put(w, s->kin, sizeof s->kin);
  put(w, s->mom, sizeof s->mom);
  PUT(w, s->mass);
  put_totals(w, &s->tot);
  PUT(w, s->guard.window);
  PUT(w, s->guard.min_fraction);
  PUT(w, s->guard.automatic);
  PUT(w, s->guard.count);
  PUT(w, s->guard.start);
  PUT(w, s->guard.collisions);
  int nc = dm_ncompartments(s);
  PUT(w, s->flux_on);
  put(w, s->comp_since, (size_t)nc * sizeof *s->comp_since);
  if (s->flux_on) {
    put(w, s->flux_time, (size_t)nc * (s->flux_nmax + 1) * sizeof *s->flux_time);
    put(w, s->flux_out, (size_t)nc * s->nspecies * (s->flux_nmax + 1) * sizeof *s->flux_out);
  }
  put_joint(w, s);
  put_shares(w, s);
  uint64_t rng_size = gsl_rng_size(s->rng);
  PUT(w, rng_size);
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
    free(w.data);
    return fail(err, errlen, DM_ENOMEM, "%s: %s", path, "out of memory");
  }
  unsigned char head[HEADER_SIZE];
  put_header(head, w.len, checksum(w.data, w.len));
  dm_status st = write_atomically(path, head, w.data, w.len, err, errlen);
  free(w.data);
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
  unsigned char *buf = malloc(cap);
  for (;;) {
    if (!buf) break;
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap) break;
    unsigned char *grown = cap < ((size_t)1 << 40) ? realloc(buf, cap * 2) : NULL;
    if (!grown) {
      free(buf);
      buf = NULL;
      break;
    }
    buf = grown;
    cap *= 2;
  }
  int bad = ferror(f);
  fclose(f);
  if (!buf || bad) {
    free(buf);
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

/* A particle's position at its clock lies in the cell it is filed in (up
   to round-off: one on a boundary may be filed on either side). */
static int in_its_cell(const dm_sim *s, long i) {
  const cellgrid *g = &s->cells;
  int cx = s->p[i].cx, cy = s->p[i].cy;
  double ex = 1e-9 * g->wx, ey = 1e-9 * g->wy, x = s->b[i].x, y = s->b[i].y;
  return x >= cx * g->wx - ex && x <= (cx + 1) * g->wx + ex && y >= cy * g->wy - ey &&
         y <= (cy + 1) * g->wy + ey;
}

static const char *check_state(const dm_sim *s) {
  long ncell = (long)s->cells.nx * s->cells.ny;
  if (!finite_pos(s->width) || !finite_pos(s->height) || !finite_pos(s->cells.wx) ||
      !finite_pos(s->cells.wy) || fabs(s->cells.wx * s->cells.nx - s->width) > 1e-9 * s->width ||
      fabs(s->cells.wy * s->cells.ny - s->height) > 1e-9 * s->height)
    return "the box or its cell grid is invalid";
  if (!isfinite(s->base) || !isfinite(s->now) || s->now < 0 || !(s->tc >= 0 && isfinite(s->tc)) ||
      !isfinite(s->cell_size_request) || s->rebase_every == 0 ||
      s->tot.time != s->base + s->now)      /* the engine keeps them so, exactly */
    return "the clock is invalid";
  for (int k = 0; k < DM_NSIDES; k++)
    if (geo_wall_invalid(&s->walls[k])) return "a wall is invalid";
  for (int k = 0; k < s->nsep; k++)
    if (!geo_separator_fits(s, s->sep[k].x, s->sep[k].y_from, s->sep[k].y_to))
      return "a separator is invalid";
  for (int k = 0; k < s->nspecies * s->nspecies; k++)
    if (!(s->alpha[k] >= 0 && s->alpha[k] <= 1)) return "the restitution is invalid";
  for (int k = 0; k < s->nspecies; k++)
    if (!finite_pos(s->species[k].mass) || !finite_pos(s->species[k].diameter) ||
        memchr(s->species[k].name, 0, DM_NAME_MAX) == NULL)
      return "a species is invalid";
  if (!grid_fits(s->cells.nx, s->cells.wx, s->cells.periodic_x, s->max_diameter) ||
      !grid_fits(s->cells.ny, s->cells.wy, s->cells.periodic_y, s->max_diameter))
    return "the cell grid is finer than the largest disk";
  for (long c = 0; c < ncell; c++)
    if (s->cells.head[c] < -1 || s->cells.head[c] >= s->n) return "a cell list is broken";
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    const plan *p = &s->p[i];
    if (b->species >= s->nspecies || b->cell_next < -1 || b->cell_next >= s->n ||
        b->cell_prev < -1 || b->cell_prev >= s->n)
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
  /* Last, as it needs every particle in its cell: disks that overlap each
     other or a wall are no state the engine makes. */
  if (dm_overlaps(s) != 0) return "disks overlap (each other or a wall)";
  return NULL;
}

/* The particles' fields and the cell order, read into place. */
/* File the particles in their cells in the saved order, once it is known
   to list each particle exactly once, cell by cell. */
static const char *restore_cells(dm_sim *s, const int32_t *order) {
  unsigned char *seen = calloc((size_t)(s->n > 0 ? s->n : 1), 1);
  if (!seen) return "out of memory";
  const char *why = NULL;
  for (long k = 0; k < s->n && !why; k++) {
    int32_t j = order[k];
    if (j < 0 || j >= s->n || seen[j] ||
        (k > 0 && plan_cell(&s->cells, &s->p[j]) < plan_cell(&s->cells, &s->p[order[k - 1]])))
      why = "a cell list is broken";
    else seen[j] = 1;
  }
  free(seen);
  if (!why) cell_restore(s, order);
  return why;
}

static const char *get_particles(reader *r, dm_sim *s, size_t ncell) {
  long n;
  if (!GET(r, n) || n < 0 || n > INT32_MAX / 2) return "bad particle count";
  if ((size_t)n * 99 > r->len - r->pos) return "truncated";    /* 99 bytes a particle */
  if (body_reserve(s, n > 0 ? n : 1)) return "out of memory";
  if (cell_alloc(s)) return "out of memory";
  s->n = n;
  for (long i = 0; i < n; i++) {
    body *b = &s->b[i];
    plan *p = &s->p[i];
    memset(b, 0, sizeof *b);
    memset(p, 0, sizeof *p);
    GET(r, b->x); GET(r, b->y); GET(r, b->vx); GET(r, b->vy);
    GET(r, b->t); GET(r, b->t_last); GET(r, b->ncoll); GET(r, b->species);
    GET(r, p->t_coll); GET(r, p->t_wall); GET(r, p->t_cross);
    int32_t cell = -1;
    GET(r, p->partner); GET(r, p->partner_ncoll); GET(r, cell);
    GET(r, p->wall); GET(r, p->cross); GET(r, p->comp);
    if (cell < 0 || (size_t)cell >= ncell) return "a particle's plan is invalid";
    plan_set_cell(&s->cells, p, cell);
  }
  int32_t *order = malloc((size_t)(n > 0 ? n : 1) * sizeof *order);
  if (!order) return "out of memory";
  get(r, order, (size_t)n * sizeof *order);
  const char *why = r->failed ? "truncated" : restore_cells(s, order);
  free(order);
  return why;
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

static const char *get_particles_v1(reader *r, dm_sim *s, size_t ncell) {
  if (ncell * sizeof(int32_t) > r->len - r->pos) return "truncated";
  int32_t *head = malloc(ncell * sizeof *head);
  if (!head) return "out of memory";
  get(r, head, ncell * sizeof *head);
  long n;
  const char *why = NULL;
  body_v1 *b = NULL;
  plan_v1 *p = NULL;
  int32_t *order = NULL;
  if (!GET(r, n) || n < 0 || n > INT32_MAX / 2) why = "bad particle count";
  else if ((size_t)n * (sizeof *b + sizeof *p) > r->len - r->pos) why = "truncated";
  else if (body_reserve(s, n > 0 ? n : 1) ||
           cell_alloc(s) ||
           !(b = malloc((size_t)(n > 0 ? n : 1) * sizeof *b)) ||
           !(p = malloc((size_t)(n > 0 ? n : 1) * sizeof *p)) ||
           !(order = malloc((size_t)(n > 0 ? n : 1) * sizeof *order)))
    why = "out of memory";
  if (!why) {
    s->n = n;
    get(r, b, (size_t)n * sizeof *b);
    get(r, p, (size_t)n * sizeof *p);
    for (long i = 0; i < n; i++) {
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
  free(head);
  free(b);
  free(p);
  free(order);
  return why;
}

/* Formats 1 and 2 saved the struct of their day: a 4-byte kind, 4 bytes
   of padding, the saw-tooth speed. */
static void get_walls(reader *r, dm_sim *s, uint32_t version) {
  for (int k = 0; k < DM_NSIDES; k++) {
    int32_t kind, padding;
    GET(r, kind);
    if (version < 3) GET(r, padding);
    GET(r, s->walls[k].v0);
    s->walls[k].T = 0;
    if (version >= 3) GET(r, s->walls[k].T);
    s->walls[k].kind = (dm_wall_kind)kind;
  }
}

static void get_totals(reader *r, dm_totals *t, uint32_t version) {
  TOTALS_FIELDS(GET, r, t);
  memset(t->wall_energy, 0, sizeof t->wall_energy);   /* not kept before format 3 */
  if (version >= 3) GET(r, t->wall_energy);
}

/* The count of each species is that of its particles. */
static const char *species_counts_ok(const dm_sim *s) {
  long *n = calloc((size_t)s->nspecies, sizeof *n);
  if (!n) return "out of memory";
  const char *why = NULL;
  for (long i = 0; i < s->n && !why; i++)
    if (s->b[i].species >= s->nspecies) why = "a particle is invalid";
    else n[s->b[i].species]++;
  for (int k = 0; k < s->nspecies && !why; k++)
    if (s->species[k].count != n[k]) why = "a species count does not match its particles";
  free(n);
  return why;
}

/* The joint tallies as put_joint wrote them, into the tables
   gates_rebuild made for the same species counts. */
static const char *get_joint(reader *r, dm_sim *s) {
  long n1, n2;
  GET(r, n1);
  GET(r, n2);
  if (r->failed) return "truncated";
  if (n1 != s->joint_n1 || n2 != s->joint_n2) return "bad joint flux tallies";
  if (!s->joint_time) return NULL;
  uint64_t m = (uint64_t)(n1 + 1) * (uint64_t)(n2 + 1);
  for (int c = 0; c < s->ncomp; c++) {
    double *time = s->joint_time + c * m, *out = s->joint_out + c * s->nspecies * m;
    uint64_t used;
    if (!GET(r, used)) return "truncated";
    if (used > m) return "bad joint flux tallies";
    if (used * (16 + 8 * (uint64_t)s->nspecies) > r->len - r->pos) return "truncated";
    uint64_t last = 0;
    for (uint64_t u = 0; u < used; u++) {
      uint64_t q;
      GET(r, q);
      if (q >= m || (u > 0 && q <= last)) return "bad joint flux tallies";
      last = q;
      GET(r, time[q]);
      for (int k = 0; k < s->nspecies; k++) GET(r, out[k * m + q]);
      if (!(time[q] >= 0)) return "bad joint flux tallies";
    }
  }
  return r->failed ? "truncated" : NULL;
}

static const char *get_shares(reader *r, dm_sim *s) {
  for (int q = 0; q < s->nshares * s->nspecies; q++) {
    share *h = &s->shares[q];
    SHARE_FIELDS(GET, r, h);
    if (r->failed) return "truncated";
    if (!(isfinite(h->since) && h->since <= s->now) || !isfinite(h->mass)) return "bad per-compartment tallies";
  }
  return NULL;
}

static const char *get_state(reader *r, dm_sim *s, uint32_t version) {
  if (!GET(r, s->nspecies) || s->nspecies < 1 || s->nspecies > 1 << 12) return "bad species count";
  size_t ns = (size_t)s->nspecies;
  s->species = calloc(ns, sizeof *s->species);
  s->alpha = calloc(ns * ns, sizeof *s->alpha);
  s->contact2 = calloc(ns * ns, sizeof *s->contact2);
  s->half_diameter = calloc(ns, sizeof *s->half_diameter);
  if (!s->species || !s->alpha || !s->contact2 || !s->half_diameter) return "out of memory";
  get(r, s->species, ns * sizeof *s->species);
  get(r, s->alpha, ns * ns * sizeof *s->alpha);
  GET(r, s->width);
  GET(r, s->height);
  get_walls(r, s, version);
  for (int k = 0; k < DM_NSIDES; k++)            /* before anything uses them */
    if (geo_wall_invalid(&s->walls[k])) return "a wall is invalid";
  if (!GET(r, s->nsep) || s->nsep < 0 || s->nsep > 1 << 16) return "bad separator count";
  if (s->nsep && !(s->sep = calloc((size_t)s->nsep, sizeof *s->sep))) return "out of memory";
  get(r, s->sep, (size_t)s->nsep * sizeof *s->sep);
  for (int k = 0; k < s->nsep; k++)            /* before anything uses them */
    if (!geo_separator_fits(s, s->sep[k].x, s->sep[k].y_from, s->sep[k].y_to))
      return "a separator is invalid";
  GET(r, s->cell_size_request);
  GET(r, s->cells.nx);
  GET(r, s->cells.ny);
  GET(r, s->cells.wx);
  GET(r, s->cells.wy);
  if (r->failed || s->cells.nx < 1 || s->cells.ny < 1 || s->cells.nx > 1 << 15 ||
      s->cells.ny > 1 << 15 || !finite_pos(s->width) || !finite_pos(s->height) ||
      !finite_pos(s->cells.wx) || !finite_pos(s->cells.wy) ||
      fabs(s->cells.wx * s->cells.nx - s->width) > 1e-9 * s->width ||
      fabs(s->cells.wy * s->cells.ny - s->height) > 1e-9 * s->height)
    return "bad cell grid";
  s->cells.periodic_x = s->walls[DM_LEFT].kind == DM_WALL_PERIODIC;
  s->cells.periodic_y = s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC;
  size_t ncell = (size_t)s->cells.nx * (size_t)s->cells.ny;
  const char *why = version == 1 ? get_particles_v1(r, s, ncell) : get_particles(r, s, ncell);
  if (why) return why;
  GET(r, s->base);
  GET(r, s->now);
  GET(r, s->rebase_every);
  GET(r, s->events_since_rebase);
  GET(r, s->tc);
  GET(r, s->gravity);
  if (!(s->gravity >= 0 && isfinite(s->gravity))) return "bad gravity";
  get(r, s->kin, sizeof s->kin);
  get(r, s->mom, sizeof s->mom);
  GET(r, s->mass);
  get_totals(r, &s->tot, version);
  if (version == 1) {                /* windows began at each run then */
    GET(r, s->guard.window);
    GET(r, s->guard.min_fraction);
    s->guard.start = s->tot.time;
    s->guard.collisions = s->tot.collisions;
  } else {
    GET(r, s->guard.window);
    GET(r, s->guard.min_fraction);
    GET(r, s->guard.automatic);
    GET(r, s->guard.count);
    GET(r, s->guard.start);
    GET(r, s->guard.collisions);
  }
  if (r->failed || !(s->guard.min_fraction > 0) || !isfinite(s->guard.start) ||
      (s->guard.automatic != 0 && s->guard.automatic != 1))
    return "bad collapse guard";
  /* compartments: rebuilt from the positions, then each particle's own
     compartment from its plan, and the flux tallies from the file */
  if (!GET(r, s->flux_on) || (s->flux_on != 0 && s->flux_on != 1)) return "bad flux tallies";
  const char *why_counts = species_counts_ok(s);   /* they size the joint tallies */
  if (why_counts) return why_counts;
  int bad = gates_rebuild(s, 1);
  if (bad) return bad == -1 ? "out of memory" : "a particle's compartment is invalid";
  int nc = dm_ncompartments(s);
  get(r, s->comp_since, (size_t)nc * sizeof *s->comp_since);
  if (s->flux_on) {
    long m = s->flux_nmax + 1;
    if ((size_t)nc * (1 + s->nspecies) * m * sizeof(double) > r->len - r->pos) return "truncated";
    get(r, s->flux_time, (size_t)nc * m * sizeof *s->flux_time);
    get(r, s->flux_out, (size_t)nc * s->nspecies * m * sizeof *s->flux_out);
  }
  if (version >= 4) {
    const char *why_tallies = get_joint(r, s);
    if (!why_tallies) why_tallies = get_shares(r, s);
    if (why_tallies) return why_tallies;
  } else {
    shares_recompute(s);           /* not kept before format 4 */
  }
  uint64_t rng_size;
  GET(r, rng_size);
  if (r->failed) return "truncated";
  if (!(s->rng = gsl_rng_alloc(gsl_rng_mt19937))) return "out of memory";
  if (rng_size != gsl_rng_size(s->rng)) return "bad random generator state";
  get(r, gsl_rng_state(s->rng), rng_size);
  if (r->failed) return "truncated";
  if (r->pos != r->len) return "has trailing bytes after its data";
  return NULL;
}

/* Derived quantities, recomputed rather than stored. */
static void derive(dm_sim *s) {
  int ns = s->nspecies;
  s->max_diameter = 0;
  for (int k = 0; k < ns; k++) {
    s->half_diameter[k] = 0.5 * s->species[k].diameter;
    s->max_diameter = fmax(s->max_diameter, s->species[k].diameter);
  }
  for (int a = 0; a < ns; a++)
    for (int b = 0; b < ns; b++) {
      double d = s->half_diameter[a] + s->half_diameter[b];
      s->contact2[a * ns + b] = d * d;
    }
}

/* A simulation from a payload of the given format, every field checked;
   NULL and *why when it cannot be. */
static dm_sim *from_payload(const unsigned char *data, size_t len, uint32_t format,
                            const char **why) {
  dm_sim *s = calloc(1, sizeof *s);
  *why = s ? NULL : "out of memory";
  if (s && cal_init(&s->cal, 0)) *why = "out of memory";
  if (!*why) {
    reader r = {data, len, 0, 0};
    *why = get_state(&r, s, format);
  }
  if (!*why) {
    derive(s);
    *why = check_state(s);
  }
  if (!*why && ev_first_bad_plan(s) >= 0)
    *why = "a particle's predicted events are not those of its path (a forged plan)";
  if (!*why) *why = ev_schedule_all(s) ? "out of memory" : NULL;
  if (*why) {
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
    free(data);
    return NULL;
  }
  const char *why;
  dm_sim *s = from_payload(data + HEADER_SIZE, len - HEADER_SIZE, format, &why);
  free(data);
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
    free(w.data);
    return NULL;
  }
  *len = w.len;
  return w.data ? w.data : malloc(1);
}

dm_sim *state_from_image(const void *image, size_t len) {
  const char *why;
  return from_payload(image, len, FORMAT_VERSION, &why);
}
