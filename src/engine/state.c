/*
** state.c — saving and loading the complete state of a simulation.
**
** A loaded simulation continues bit for bit as if it had never stopped, so
** everything that affects the future is written: particles with their
** clocks and cell links (the order of a cell's list decides exact ties),
** every particle's plan, the counters, the accumulators, the geometry, the
** species, and the random generator's state.  The calendar is not written:
** it is a priority queue ordered by (time, particle), so rebuilt from the
** plans it pops the same sequence.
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
#define _POSIX_C_SOURCE 200809L  /* mkstemp, fdopen, fsync */
#include <errno.h>
#include <gsl/gsl_rng.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "sim.h"

#define MAGIC "DEMONSIM"
#define FORMAT_VERSION 1u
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

static uint64_t fnv1a(const unsigned char *p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

/* ** Writing **************************************************************/

static void put_state(writer *w, const dm_sim *s) {
  PUT(w, s->nspecies);
  put(w, s->species, (size_t)s->nspecies * sizeof *s->species);
  put(w, s->alpha, (size_t)s->nspecies * s->nspecies * sizeof *s->alpha);
  PUT(w, s->width);
  PUT(w, s->height);
  put(w, s->walls, sizeof s->walls);
  PUT(w, s->nsep);
  put(w, s->sep, (size_t)s->nsep * sizeof *s->sep);
  PUT(w, s->cell_size_request);
  PUT(w, s->cells.nx);
  PUT(w, s->cells.ny);
  PUT(w, s->cells.wx);
  PUT(w, s->cells.wy);
  put(w, s->cells.head, (size_t)s->cells.nx * s->cells.ny * sizeof *s->cells.head);
  PUT(w, s->n);
  put(w, s->b, (size_t)s->n * sizeof *s->b);
  put(w, s->p, (size_t)s->n * sizeof *s->p);
  PUT(w, s->base);
  PUT(w, s->now);
  PUT(w, s->rebase_every);
  PUT(w, s->events_since_rebase);
  PUT(w, s->tc);
  PUT(w, s->gravity);
  put(w, s->kin, sizeof s->kin);
  put(w, s->mom, sizeof s->mom);
  PUT(w, s->mass);
  PUT(w, s->tot);
  PUT(w, s->guard_events);
  PUT(w, s->guard_time);
  int nc = dm_ncompartments(s);
  PUT(w, s->flux_on);
  put(w, s->comp_since, (size_t)nc * sizeof *s->comp_since);
  if (s->flux_on) {
    put(w, s->flux_time, (size_t)nc * (s->flux_nmax + 1) * sizeof *s->flux_time);
    put(w, s->flux_out, (size_t)nc * s->nspecies * (s->flux_nmax + 1) * sizeof *s->flux_out);
  }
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
  strncpy((char *)h + 16, DM_VERSION, 15);
  memcpy(h + 32, &len, 8);
  memcpy(h + 40, &sum, 8);
}

static dm_status fail(char *err, size_t errlen, dm_status st, const char *fmt, const char *path,
                      const char *why) {
  if (errlen) snprintf(err, errlen, fmt, path, why);
  return st;
}

/* Write `len` bytes to a new temporary file beside `path`, flush it to
   disk, and rename it over `path`. */
static dm_status write_atomically(const char *path, const unsigned char *head,
                                  const unsigned char *data, size_t len, char *err,
                                  size_t errlen) {
  size_t plen = strlen(path);
  char *tmp = malloc(plen + 16);
  if (!tmp) return fail(err, errlen, DM_ENOMEM, "%s: %s", path, "out of memory");
  snprintf(tmp, plen + 16, "%s.tmp.XXXXXX", path);
  int fd = mkstemp(tmp);
  if (fd < 0) {
    dm_status st = fail(err, errlen, DM_EIO, "cannot write %s: %s", path, strerror(errno));
    free(tmp);
    return st;
  }
  FILE *f = fdopen(fd, "wb");
  int ok = f && fwrite(head, 1, HEADER_SIZE, f) == HEADER_SIZE &&
           fwrite(data, 1, len, f) == len && fflush(f) == 0 && fsync(fd) == 0;
  int saved_errno = errno;
  if (f) ok = (fclose(f) == 0) && ok;
  else close(fd);
  if (!ok || rename(tmp, path) != 0) {
    if (ok) saved_errno = errno;
    unlink(tmp);
    free(tmp);
    return fail(err, errlen, DM_EIO, "cannot write %s: %s", path, strerror(saved_errno));
  }
  free(tmp);
  return DM_OK;
}

dm_status dm_save(const dm_sim *s, const char *path, char *err, size_t errlen) {
  writer w = {0};
  put_state(&w, s);
  if (w.failed) {
    free(w.data);
    return fail(err, errlen, DM_ENOMEM, "%s: %s", path, "out of memory");
  }
  unsigned char head[HEADER_SIZE];
  put_header(head, w.len, fnv1a(w.data, w.len));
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
static dm_status check_header(const unsigned char *d, size_t len, const char *path, char *err,
                              size_t errlen) {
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
  if (version != FORMAT_VERSION) {
    char why[96];
    snprintf(why, sizeof why, "format version %u, but this demon reads version %u%s", version,
             FORMAT_VERSION, version > FORMAT_VERSION ? " (written by a newer demon)" : "");
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path, why);
  }
  if (plen != len - HEADER_SIZE)
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path,
                plen > len - HEADER_SIZE ? "truncated (shorter than its header says)"
                                         : "has trailing bytes after its data");
  if (fnv1a(d + HEADER_SIZE, (size_t)plen) != sum)
    return fail(err, errlen, DM_EFORMAT, "%s: %s", path, "corrupt (checksum does not match)");
  return DM_OK;
}

/* Is every index in the loaded state within its range?  A checkpoint that
   passes the checksum but lies (a bug, or a forged file) must not make the
   engine read out of bounds. */
static int finite_pos(double x) { return isfinite(x) && x > 0; }

/* A time of a plan: at or after the particle's clock, or NEVER. */
static int plan_time_ok(double t, double clock) { return t == NEVER || (isfinite(t) && t >= clock); }

static const char *check_state(const dm_sim *s) {
  long ncell = (long)s->cells.nx * s->cells.ny;
  if (!finite_pos(s->width) || !finite_pos(s->height) || !finite_pos(s->cells.wx) ||
      !finite_pos(s->cells.wy) || fabs(s->cells.wx * s->cells.nx - s->width) > 1e-9 * s->width ||
      fabs(s->cells.wy * s->cells.ny - s->height) > 1e-9 * s->height)
    return "the box or its cell grid is invalid";
  if (!isfinite(s->base) || !isfinite(s->now) || s->now < 0 || !(s->tc >= 0 && isfinite(s->tc)) ||
      !isfinite(s->cell_size_request) || s->rebase_every == 0)
    return "the clock is invalid";
  for (int k = 0; k < DM_NSIDES; k++)
    if (s->walls[k].kind < DM_WALL_ELASTIC || s->walls[k].kind > DM_WALL_SAWTOOTH ||
        !(s->walls[k].v0 >= 0 && isfinite(s->walls[k].v0)))
      return "a wall is invalid";
  for (int k = 0; k < s->nsep; k++)
    if (!(s->sep[k].x > 0 && s->sep[k].x < s->width && s->sep[k].y_from >= 0 &&
          s->sep[k].y_from < s->sep[k].y_to && s->sep[k].y_to <= s->height))
      return "a separator is invalid";
  for (int k = 0; k < s->nspecies * s->nspecies; k++)
    if (!(s->alpha[k] >= 0 && s->alpha[k] <= 1)) return "the restitution is invalid";
  for (int k = 0; k < s->nspecies; k++)
    if (!(s->species[k].mass > 0) || !(s->species[k].diameter > 0) ||
        memchr(s->species[k].name, 0, DM_NAME_MAX) == NULL)
      return "a species is invalid";
  for (long c = 0; c < ncell; c++)
    if (s->cells.head[c] < -1 || s->cells.head[c] >= s->n) return "a cell list is broken";
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    const plan *p = &s->p[i];
    if (b->species >= s->nspecies || b->cell_next < -1 || b->cell_next >= s->n ||
        b->cell_prev < -1 || b->cell_prev >= s->n)
      return "a particle is invalid";
    if (p->cell < 0 || p->cell >= ncell || p->partner < -1 || p->partner >= s->n ||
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
  }
  return NULL;
}

static const char *get_state(reader *r, dm_sim *s) {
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
  get(r, s->walls, sizeof s->walls);
  if (!GET(r, s->nsep) || s->nsep < 0 || s->nsep > 1 << 16) return "bad separator count";
  if (s->nsep && !(s->sep = calloc((size_t)s->nsep, sizeof *s->sep))) return "out of memory";
  get(r, s->sep, (size_t)s->nsep * sizeof *s->sep);
  for (int k = 0; k < s->nsep; k++)            /* before anything uses them */
    if (!(s->sep[k].x > 0 && s->sep[k].x < s->width && s->sep[k].y_from >= 0 &&
          s->sep[k].y_from < s->sep[k].y_to && s->sep[k].y_to <= s->height))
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
  if (ncell * sizeof(int32_t) > r->len - r->pos) return "truncated";
  if (!(s->cells.head = malloc(ncell * sizeof *s->cells.head))) return "out of memory";
  get(r, s->cells.head, ncell * sizeof *s->cells.head);
  long n;
  if (!GET(r, n) || n < 0 || n > INT32_MAX / 2) return "bad particle count";
  if ((size_t)n * (sizeof(body) + sizeof(plan)) > r->len - r->pos) return "truncated";
  if (body_reserve(s, n > 0 ? n : 1)) return "out of memory";
  s->n = n;
  get(r, s->b, (size_t)n * sizeof *s->b);
  get(r, s->p, (size_t)n * sizeof *s->p);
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
  GET(r, s->tot);
  GET(r, s->guard_events);
  GET(r, s->guard_time);
  /* compartments: rebuilt from the positions, then each particle's own
     compartment from its plan, and the flux tallies from the file */
  if (!GET(r, s->flux_on) || (s->flux_on != 0 && s->flux_on != 1)) return "bad flux tallies";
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
  uint64_t rng_size;
  GET(r, rng_size);
  if (r->failed) return "truncated";
  if (!(s->rng = gsl_rng_alloc(gsl_rng_mt19937))) return "out of memory";
  if (!(s->quartic = gsl_poly_complex_workspace_alloc(5))) return "out of memory";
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

dm_sim *dm_load(const char *path, char *err, size_t errlen) {
  size_t len;
  unsigned char *data = slurp(path, &len, err, errlen);
  if (!data) return NULL;
  if (check_header(data, len, path, err, errlen) != DM_OK) {
    free(data);
    return NULL;
  }
  dm_sim *s = calloc(1, sizeof *s);
  const char *why = s ? NULL : "out of memory";
  if (s && cal_init(&s->cal, 16)) why = "out of memory";
  if (!why) {
    reader r = {data + HEADER_SIZE, len - HEADER_SIZE, 0, 0};
    why = get_state(&r, s);
  }
  if (!why) {
    derive(s);
    why = check_state(s);
  }
  if (!why) why = ev_schedule_all(s) ? "out of memory" : NULL;
  free(data);
  if (why) {
    fail(err, errlen, DM_EFORMAT, "%s: %s", path, why);
    dm_free(s);
    return NULL;
  }
  return s;
}
