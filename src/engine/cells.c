/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** cells.c — the cell grid that finds a particle's possible partners.
**
** The box is cut into nx x ny cells no smaller than the largest diameter,
** so a disk can only touch disks in its own cell and the eight around it.
** A cell keeps its particles as chunks of LANES lanes in structure-of-
** arrays form (sim.h), each lane a copy of one particle's body, so that
** the search tests a chunk at once (search.c).  Every cell has a chunk of
** its own, its home: the pool's first nx ny chunks, in the order of the
** cells, so that a search finds a cell's first candidates without looking
** anything up, and the cells of a row lie side by side in memory.  A cell
** of more than LANES particles links more chunks from the rest of the
** pool after its home; only the first of the list beyond the home (or the
** home, when there is none) may be partly full.  A particle leaving takes
** that chunk's last lane into its place, and a chunk beyond the home left
** empty goes back to the pool.  A particle leaving its cell is an event of
** its own: the "cell crossing".
**
** The cell size decides the speed.  Small cells mean few candidates per
** prediction but many crossings; large cells the reverse.  With n the
** number density, c = n l^2 particles per cell and lambda the mean free
** path, the cost of a collision in units of one pair test of the scalar
** search is about
**     C(l) = 2.2 * 9 V(c)  +  X(l) (3 V(c) + E),   X = 2.55 lambda / l,
**     V(c) = k + q E[max(1, ceil(K / LANES))],  K Poisson of mean c
** (2.2 full predictions of nine cells per collision, X crossings of three
** new cells each; a visit costs k = 0.7 and q = 2 per chunk, the rest of
** an event E = 12; X from the free flights of the two partners,
** 2 (4/pi) lambda / l, checked against the engine's counts).  cell_choose
** takes the l that minimises C, never below the largest diameter, and
** never so small that the chunks' half-empty lanes cost more than
** CHUNK_BYTES_PER_PARTICLE: about 3 particles per cell (l ~ 12 sigma) in
** the dilute gas of the paper, where `demon bench` finds the optimum flat
** from 10 to 17 sigma; at packing 0.3 the memory bound, l ~ 2.3 sigma (the
** speed is flat from 1 to 2.5).  That is for the mean density.  A gas that
** gathers (a dense compartment, a layer under gravity) is denser where its
** particles are, so at each rebase cell_better_grid measures how much
** (crowding) and the grid is chosen again for the density the particles
** see.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/budget.h"

/* The cost model above. */
#define COST_CELL 0.7
#define COST_CHUNK 2.0
#define COST_EVENT 12.0
/* Never more cells than this many per particle: it bounds the memory of
   the grid's homes for a nearly empty box, or cells asked smaller than
   the gas needs. */
#define CELL_MAX_PER_PARTICLE 4.0
/* The chunks' share of a particle's memory, at most (bytes): with its two
   64-byte records, a particle stays under 256 bytes in all (the budget of
   docs/performance.md).  Sparse cells waste lanes, so this bounds the
   cells from below in a dense gas. */
#define CHUNK_BYTES_PER_PARTICLE 112.0

static int cells_along(double length, double size, int periodic) {
  long k = (long)floor(length / size);
  if (periodic && k < 3) k = 3;   /* minimum image needs three cells */
  if (k < 1) k = 1;
  if (k > 1 << 15) k = 1 << 15;
  return (int)k;
}

/* The chunks a cell holds on average when its particles are a Poisson
   number of mean c: E[max(1, ceil(K / LANES))] (an empty cell has its
   home). */
static double chunks_per_cell(double c) {
  if (c > 64) return c / LANES + (LANES - 1) / (2.0 * LANES);
  double p = exp(-c), sum = p;
  int last = (int)(c + 12 * sqrt(c) + 12);   /* the terms beyond are below 1e-20 */
  for (int k = 1; k <= last; k++) {
    p *= c / k;
    sum += p * ((k + LANES - 1) / LANES);
  }
  return sum;
}

/* The cost model above at cell side l, for number density n and mean
   free path lambda (in units of one pair test of the scalar search). */
static double model_cost(double l, double n, double lambda) {
  double c = n * l * l, visit = COST_CELL + COST_CHUNK * chunks_per_cell(c);
  return 2.2 * 9 * visit + 2.55 * lambda / l * (3 * visit + COST_EVENT);
}

/* The chunks' bytes per particle at cell side l, the particles seeing
   density n, `crowding` times the mean: a home for every cell of the box,
   and the chunks beyond the homes of cells as full as the particles see
   them (the pool keeps an eighth more of those than it uses). */
static double model_bytes(double l, double n, double crowding) {
  double c = n * l * l;
  double homes = crowding / c, beyond = 1.125 * (chunks_per_cell(c) - 1) / c;
  return (double)sizeof(chunk) * (homes + beyond);
}

/* The density the model is given, and its mean free path: the mean
   density times `crowding` (1 for a uniform gas; see cell_better_grid). */
static void model_density(const dm_sim *s, double crowding, double *n_out, double *lambda_out) {
  double area = s->width * s->height, n = (double)(s->n > 0 ? s->n : 1) / area;
  double sigma = 0, eta = 0;                 /* mean diameter, packing */
  for (long i = 0; i < s->n; i++) {
    double d = s->species[s->b[i].species].diameter;
    sigma += d;
    eta += DM_PI * d * d / 4;
  }
  sigma = s->n ? sigma / (double)s->n : s->max_diameter;
  n *= crowding;
  eta = eta / area * crowding;
  if (eta > 0.6) eta = 0.6;
  double chi = (1 - 7 * eta / 16) / ((1 - eta) * (1 - eta));   /* Henderson */
  *n_out = n;
  *lambda_out = 1 / (2 * sqrt(2.0) * n * sigma * chi);
}

/* The cell size of least cost C(l) (above), for the model's density n
   (`crowding` times the mean) and mean free path lambda. */
static double best_size(double floor_size, double n, double lambda, double crowding) {
  double best = floor_size, cost_best = HUGE_VAL;
  for (double l = floor_size; l < 64 * floor_size + 4 * lambda; l *= 1.02) {
    if (model_bytes(l, n, crowding) > CHUNK_BYTES_PER_PARTICLE) continue;
    double cost = model_cost(l, n, lambda);
    if (cost < cost_best) {
      cost_best = cost;
      best = l;
    }
  }
  return best;
}

/* The grid for a cell size: never smaller than the largest diameter, and
   never more than CELL_MAX_PER_PARTICLE cells a particle. */
static void grid_for_size(const dm_sim *s, double size, int *nx, int *ny) {
  long n = s->n > 0 ? s->n : 1;
  double floor_size = s->max_diameter * (1 + 1e-9);
  if (size < floor_size) size = floor_size;
  /* Bound the number of cells for a nearly empty box. */
  double min_size = sqrt(s->width * s->height / (CELL_MAX_PER_PARTICLE * (double)n + 64));
  if (size < min_size) size = min_size;
  *nx = cells_along(s->width, size, s->walls[DM_LEFT].kind == DM_WALL_PERIODIC);
  *ny = cells_along(s->height, size, s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC);
}

/* Choose the grid from the mean density and the diameters (or the user's
   request), never smaller than the largest diameter. */
void cell_choose(dm_sim *s) {
  cellgrid *g = &s->cells;
  double size = s->cell_size_request;
  if (!(size > 0)) {
    double n, lambda;
    model_density(s, 1, &n, &lambda);
    size = best_size(s->max_diameter * (1 + 1e-9), n, lambda, 1);
  }
  grid_for_size(s, size, &g->nx, &g->ny);
  g->periodic_x = s->walls[DM_LEFT].kind == DM_WALL_PERIODIC;
  g->periodic_y = s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC;
  g->wx = s->width / g->nx;
  g->wy = s->height / g->ny;
}

/* How much denser than the mean the gas is where its particles are: the
   pairs that share a block of cells, over what particles placed at random
   would give.  A block holding k particles holds k (k - 1) ordered pairs;
   at random (multinomial counts) that is N (N - 1) f^2 on average for a
   block of a fraction f of the box, so the ratio is 1 for a uniform gas
   whatever the blocks.  A gas that gathers in part of the box — a cold
   dense compartment, a layer over the floor under gravity — gives more,
   and its searches meet that many more candidates.  The blocks are at
   least CROWD_BLOCK diameters across: within a diameter or two, disks
   exclude each other, and a dense uniform gas would read as sparse. */
#define CROWD_BLOCK 5.0
static double crowding(const dm_sim *s) {
  const cellgrid *g = &s->cells;
  int b = (int)ceil(CROWD_BLOCK * s->max_diameter / fmin(g->wx, g->wy));
  if (b < 1) b = 1;
  double ncell = (double)g->nx * g->ny, pairs = 0, random = 0;
  for (int y0 = 0; y0 < g->ny; y0 += b)
    for (int x0 = 0; x0 < g->nx; x0 += b) {
      long k = 0, cells = 0;
      for (int cy = y0; cy < y0 + b && cy < g->ny; cy++)
        for (int cx = x0; cx < x0 + b && cx < g->nx; cx++, cells++)
          k += cell_count(g, cy * g->nx + cx);
      double f = (double)cells / ncell;
      pairs += (double)k * (double)(k - 1);
      random += f * f;
    }
  return pairs / (random * (double)s->n * (double)(s->n - 1));
}

static long pool_needed(const dm_sim *s, const cellgrid *g, int by_plan);

/* The chunks' bytes a particle on an nx x ny grid, counted from where the
   particles stand: the model's Poisson cells are an average, and a gas
   that has gathered fills some cells far fuller. */
static double grid_bytes_per_particle(const dm_sim *s, int nx, int ny) {
  cellgrid shape = {.nx = nx, .ny = ny, .wx = s->width / nx, .wy = s->height / ny};
  long ncap = pool_needed(s, &shape, 0);
  return ncap < 0 ? HUGE_VAL : (double)ncap * (double)sizeof(chunk) / (double)s->n;
}

/* The grid the model chooses, made coarser (a tenth at a time) until its
   chunks, counted, fit the memory bound. */
static void grid_within_bound(const dm_sim *s, double size, int *nx, int *ny) {
  grid_for_size(s, size, nx, ny);
  for (int k = 0; k < 64 && grid_bytes_per_particle(s, *nx, *ny) > CHUNK_BYTES_PER_PARTICLE; k++)
    grid_for_size(s, size *= 1.1, nx, ny);
}

/* Once the gas has had time to gather, is another grid worth a full
   prediction of every particle?  The model is given the density the
   particles see (the mean times crowding(), never less than the mean:
   the model is only trusted to shrink the cells for a gas that gathers,
   and to bring them back as it spreads again) instead of the mean: if the
   grid it then chooses is not the present one and costs, by the model,
   at least 5% less (so that the round-off of the estimate does not make
   the grid go back and forth), *nx and *ny get it — and in any case when
   the present grid's chunks, counted, are over the memory bound and the
   bounded choice is another grid.  Never when the user
   chose the cell size, or with fewer than 64 particles (too few pairs
   to estimate anything). */
int cell_better_grid(const dm_sim *s, int *nx, int *ny) {
  const cellgrid *g = &s->cells;
  if (s->cell_size_request > 0 || s->n < 64) return 0;
  double crowd = crowding(s);
  if (!isfinite(crowd)) return 0;
  if (crowd < 1) crowd = 1;       /* sparser than uniform is the blocks' noise */
  double n, lambda;
  model_density(s, crowd, &n, &lambda);
  grid_within_bound(s, best_size(s->max_diameter * (1 + 1e-9), n, lambda, crowd), nx, ny);
  if (*nx == g->nx && *ny == g->ny) return 0;
  if (grid_bytes_per_particle(s, g->nx, g->ny) > CHUNK_BYTES_PER_PARTICLE) return 1;   /* over it */
  double now = model_cost(sqrt(g->wx * g->wy), n, lambda);
  double then = model_cost(sqrt(s->width / *nx * (s->height / *ny)), n, lambda);
  return now > 1.05 * then;
}

/* The n + 1 edges of n cells of width w along a side of `length`
   (see cellgrid). */
static double *edges_along(int n, double w, double length, int periodic) {
  double *e = util_alloc((size_t)n + 1, sizeof *e);
  if (!e) return NULL;
  for (int k = 0; k < n; k++) e[k] = k * w;
  e[n] = length;
  if (!periodic) {
    e[0] = -INFINITY;
    e[n] = INFINITY;
  }
  return e;
}

/* The walled columns, then rows, of a grid of nx x ny cells of wx x wy
   (cellgrid.walled).  A grid is installed anew whenever the walls or the
   separators change (sim.c's refresh), so the marks follow them. */
static unsigned char *walled_marks(const dm_sim *s, int nx, int ny, double wx, double wy) {
  unsigned char *m = util_alloc((size_t)nx + (size_t)ny, 1);
  if (!m) return NULL;
  for (int k = 0; k < nx; k++) m[k] = (unsigned char)geo_column_walled(s, k * wx, (k + 1) * wx);
  for (int k = 0; k < ny; k++) m[nx + k] = (unsigned char)geo_row_walled(s, k * wy, (k + 1) * wy);
  return m;
}

/* The pool is sized exactly for a filing: before the particles are filed,
   each cell's particles are counted (by position, or by the plans'
   cells), and a cell of k particles needs ceil(k / LANES) - 1 chunks
   beyond its home (only one of its chunks is ever partly full).  The pool
   holds the homes, those, and an eighth more of those, and grows by an
   eighth if a crossing or a placing finds it empty. */
static long pool_size_for(long ncell, long beyond) { return ncell + beyond + beyond / 8 + 16; }

/* The pool a filing into grid g needs: by where the bodies stand, or by
   the cells of the plans.  -1 out of memory (for the count). */
static long pool_needed(const dm_sim *s, const cellgrid *g, int by_plan) {
  long ncell = (long)g->nx * g->ny, beyond = 0;
  int32_t *count = util_alloc((size_t)ncell, sizeof *count);
  if (!count) return -1;
  for (long i = 0; i < s->n; i++)
    count[by_plan ? plan_cell(g, &s->p[i]) : cell_of(g, s->b[i].x, s->b[i].y)]++;
  for (long c = 0; c < ncell; c++)
    if (count[c] > LANES) beyond += (count[c] + LANES - 1) / LANES - 1;
  util_free(count);
  return pool_size_for(ncell, beyond);
}

static void chunk_clear(chunk *c) {
  for (int l = 0; l < LANES; l++) {
    c->x[l] = c->y[l] = NAN;              /* fails every comparison */
    c->vx[l] = c->vy[l] = c->r[l] = 0;
    c->id[l] = -1;
  }
  c->n = 0;
}

/* Every cell empty: the homes with nothing beyond them, every other
   chunk free, linked from the first. */
static void chunks_reset(cellgrid *g) {
  long nhome = (long)g->nx * g->ny;
  for (long k = 0; k < g->ncap; k++) {
    chunk_clear(&g->chunks[k]);
    g->chunks[k].next = k >= nhome && k + 1 < g->ncap ? (int32_t)(k + 1) : -1;
  }
  g->free_chunk = nhome < g->ncap ? (int32_t)nhome : -1;
}

/* The grid's big array (the chunks) is taken from the memory
   budget (util/budget.h) before they are made, and given back when freed. */
static void *grid_block(size_t bytes) {
  if (!util_budget_take(bytes)) return NULL;
  void *m = big_alloc(bytes);
  if (!m) util_budget_give(bytes);
  return m;
}

static void grid_block_free(void *m, size_t bytes) {
  if (!m) return;
  free(m);
  util_budget_give(bytes);
}

/* The pool for the particles spread evenly over ncell cells (the model's
   Poisson cells), before they are filed. */
static long pool_for_even(const dm_sim *s, long ncell) {
  double c = (double)s->n / (double)ncell;
  return pool_size_for(ncell, (long)ceil((double)ncell * (chunks_per_cell(c) - 1)));
}

/* Give the grid nx x ny cells of wx x wy, empty: its edges and a pool of
   ncap chunks (the homes and what is beyond them), or the pool it has if
   that has as many homes and ncap is 0.  Everything is allocated before
   anything is freed: out of memory, the grid stays as it was and -1 is
   returned. */
static int grid_install(dm_sim *s, int nx, int ny, double wx, double wy, long ncap) {
  cellgrid *g = &s->cells;
  long nhome = (long)nx * ny;
  int keep = ncap == 0 && g->chunks && g->nhome == nhome;
  if (!keep && ncap == 0) ncap = pool_for_even(s, nhome);
  chunk *chunks = keep ? g->chunks
                  : ncap > nhome && ncap <= INT32_MAX / LANES
                      ? grid_block((size_t)ncap * sizeof *chunks) : NULL;
  double *xedge = edges_along(nx, wx, s->width, g->periodic_x);
  double *yedge = edges_along(ny, wy, s->height, g->periodic_y);
  unsigned char *walled = walled_marks(s, nx, ny, wx, wy);
  if (!chunks || !xedge || !yedge || !walled) {
    if (chunks && !keep) grid_block_free(chunks, (size_t)ncap * sizeof *chunks);
    util_free(xedge);
    util_free(yedge);
    util_free(walled);
    return -1;
  }
  if (keep) {
    ncap = g->ncap;
    g->chunks = NULL;                        /* kept from cell_free */
  }
  cell_free(g);
  g->nx = nx;
  g->ny = ny;
  g->wx = wx;
  g->wy = wy;
  g->chunks = chunks;
  g->ncap = ncap;
  g->nhome = nhome;
  g->xedge = xedge;
  g->yedge = yedge;
  g->walled = walled;
  chunks_reset(g);
  return 0;
}

/* The arrays of the grid its fields describe (cell_choose, or a file),
   its cells empty, for the particles spread evenly: the filing that
   follows grows the pool if they are not (cell_rebuild, cell_restore).
   A pool with as many homes serves again. */
int cell_alloc(dm_sim *s) {
  const cellgrid *g = &s->cells;
  return grid_install(s, g->nx, g->ny, g->wx, g->wy, 0);
}

/* Change the grid to nx x ny and file every particle anew in it; the
   plans' cells follow, their crossings do not (predict them again).  Out
   of memory, the old grid stays as it was and -1 is returned. */
int cell_resize(dm_sim *s, int nx, int ny) {
  cellgrid shape = {.nx = nx, .ny = ny, .wx = s->width / nx, .wy = s->height / ny};
  long ncap = (long)nx * ny <= INT32_MAX / LANES ? pool_needed(s, &shape, 0) : -1;
  if (ncap < 0 || grid_install(s, nx, ny, shape.wx, shape.wy, ncap)) return -1;
  return cell_rebuild(s);
}

/* At least `need` chunks in the pool, those in use carried over.  -1 out
   of memory (nothing changed). */
static int pool_grow(cellgrid *g, long need) {
  if (need <= g->ncap) return 0;
  if (need > INT32_MAX / LANES) return -1;
  chunk *more = grid_block((size_t)need * sizeof *more);
  if (!more) return -1;
  if (g->ncap) memcpy(more, g->chunks, (size_t)g->ncap * sizeof *more);
  grid_block_free(g->chunks, (size_t)g->ncap * sizeof *more);
  g->chunks = more;
  for (long k = g->ncap; k < need; k++) {
    chunk_clear(&more[k]);
    more[k].next = k + 1 < need ? (int32_t)(k + 1) : g->free_chunk;
  }
  g->free_chunk = (int32_t)g->ncap;
  g->ncap = need;
  return 0;
}

/* A free chunk, the pool grown by an eighth if there is none.  -1 out of
   memory. */
static int32_t pool_take(cellgrid *g) {
  if (g->free_chunk < 0 && pool_grow(g, g->ncap + g->ncap / 8 + 16)) return -1;
  int32_t f = g->free_chunk;
  g->free_chunk = g->chunks[f].next;
  return f;
}

void cell_free(cellgrid *g) {
  grid_block_free(g->chunks, (size_t)g->ncap * sizeof(chunk));
  util_free(g->xedge);
  util_free(g->yedge);
  util_free(g->walled);
  g->chunks = NULL;
  g->ncap = 0;
  g->nhome = 0;
  g->free_chunk = -1;
  g->xedge = g->yedge = NULL;
  g->walled = NULL;
}

size_t cell_bytes(const cellgrid *g) {
  return (size_t)g->ncap * sizeof(chunk);
}

static int clamp_index(double q, double w, int n) {
  double k = floor(q / w);
  return k < 0 ? 0 : k >= n ? n - 1 : (int)k;
}

/* The cell holding (x, y).  Positions are kept inside the box (periodic
   ones are wrapped at each crossing), so clamping only absorbs round-off
   at the far edges. */
int cell_of(const cellgrid *g, double x, double y) {
  return clamp_index(y, g->wy, g->ny) * g->nx + clamp_index(x, g->wx, g->nx);
}

/* The chunk of `cell` that may be partly full: the first beyond its home,
   or its home if there is none. */
static inline int32_t open_chunk(const cellgrid *g, int cell) {
  int32_t h = g->chunks[cell].next;
  return h >= 0 ? h : cell;
}

/* Does filing a particle in `cell` take a new chunk? */
static inline int needs_chunk(const cellgrid *g, int cell) {
  return g->chunks[open_chunk(g, cell)].n == LANES;
}

/* Particle i, of radius r, into the next lane of chunk h. */
static void fill_lane(dm_sim *s, int32_t i, int32_t h, double r) {
  chunk *c = &s->cells.chunks[h];
  int l = c->n++;
  c->id[l] = i;
  c->r[l] = r;
  s->b[i].slot = h * LANES + l;
  cell_sync(s, i);
}

/* File particle i, of radius r, in cell (cx, cy): the next lane of the
   cell's open chunk, or the first of a new one, linked next to the home,
   when that is full.  -1 out of memory (nothing changed). */
static int link_first(dm_sim *s, int32_t i, int cx, int cy, double r) {
  cellgrid *g = &s->cells;
  int cell = cy * g->nx + cx;
  if (needs_chunk(g, cell)) {
    int32_t f = pool_take(g);
    if (f < 0) return -1;
    g->chunks[f].next = g->chunks[cell].next;
    g->chunks[cell].next = f;
  }
  fill_lane(s, i, open_chunk(g, cell), r);
  s->p[i].cx = (uint16_t)cx;
  s->p[i].cy = (uint16_t)cy;
  return 0;
}

/* A particle filed outside the event loop (placing, loading).  -1 out of
   memory. */
int cell_insert(dm_sim *s, int32_t i, int cell) {
  return link_first(s, i, cell % s->cells.nx, cell / s->cells.nx,
                    s->half_diameter[s->b[i].species]);
}

/* Is there room to file a particle in cell (cx, cy)?  The pool grows by
   an eighth if the cell needs a chunk and none is free.  -1 out of memory. */
int cell_room(dm_sim *s, int cx, int cy) {
  cellgrid *g = &s->cells;
  if (!needs_chunk(g, cy * g->nx + cx) || g->free_chunk >= 0) return 0;
  return pool_grow(g, g->ncap + g->ncap / 8 + 16);
}

/* From its cell into cell (cx, cy), which the caller knows and has made
   room in (cell_room): a crossing. */
void cell_move(dm_sim *s, int32_t i, int cx, int cy) {
  cellgrid *g = &s->cells;
  int32_t slot = s->b[i].slot;
  double r = g->chunks[slot_chunk(slot)].r[slot_lane(slot)];
  cell_unlink(s, i);
  (void)link_first(s, i, cx, cy, r);       /* room was made: no failure */
}

/* Take particle i out of its cell: the last lane of the cell's open chunk
   takes its place, and an open chunk beyond the home left empty goes back
   to the pool. */
void cell_unlink(dm_sim *s, int32_t i) {
  cellgrid *g = &s->cells;
  int cell = plan_cell(g, &s->p[i]);
  int32_t h = open_chunk(g, cell), slot = s->b[i].slot;
  chunk *open = &g->chunks[h], *c = &g->chunks[slot_chunk(slot)];
  int last = open->n - 1, l = slot_lane(slot);
  if (open != c || l != last) {
    int32_t j = open->id[last];
    c->x[l] = open->x[last];
    c->y[l] = open->y[last];
    c->vx[l] = open->vx[last];
    c->vy[l] = open->vy[last];
    c->r[l] = open->r[last];
    c->id[l] = j;
    s->b[j].slot = slot;
  }
  open->x[last] = open->y[last] = NAN;
  open->id[last] = -1;
  if (--open->n == 0 && h != cell) {
    g->chunks[cell].next = open->next;
    open->next = g->free_chunk;
    g->free_chunk = h;
  }
}

/* Every lane a copy of its body again, and its radius its species' (after
   the bodies were moved or changed outside the event loop). */
void cell_sync_all(dm_sim *s) {
  for (long i = 0; i < s->n; i++) {
    const body *b = &s->b[i];
    cell_sync(s, (int32_t)i);
    s->cells.chunks[slot_chunk(b->slot)].r[slot_lane(b->slot)] = s->half_diameter[b->species];
  }
}

/* The particles in a cell. */
long cell_count(const cellgrid *g, int cell) {
  long k = 0;
  for (int32_t c = cell; c >= 0; c = g->chunks[c].next) k += g->chunks[c].n;
  return k;
}

/* Grow the pool if the particles need more chunks than it has, and empty
   every cell (the chunks free, in order): the first step of a filing.  -1
   out of memory, the pool as it was. */
static int start_filing(dm_sim *s, int by_plan) {
  cellgrid *g = &s->cells;
  long need = pool_needed(s, g, by_plan);
  int fail = need < 0 || (need > g->ncap && pool_grow(g, need));
  chunks_reset(g);
  return fail ? -1 : 0;
}

int cell_rebuild(dm_sim *s) {
  cellgrid *g = &s->cells;
  if (start_filing(s, 0)) return -1;
  for (long i = 0; i < s->n; i++)
    (void)cell_insert(s, (int32_t)i, cell_of(g, s->b[i].x, s->b[i].y));   /* room made */
  return 0;
}

/* File every particle again in the cell of its plan, in the order of the
   particles: after they were sorted along the curve of the cells
   (order.c), the chunks follow the same curve through memory.  Each cell
   needs as many chunks as before, so the pool serves as it is. */
void cell_refile(dm_sim *s) {
  chunks_reset(&s->cells);
  for (long i = 0; i < s->n; i++)
    (void)link_first(s, (int32_t)i, s->p[i].cx, s->p[i].cy, s->half_diameter[s->b[i].species]);
}

/* The particles cell by cell, each cell's chunk by chunk from its home:
   the layout-free record of the grid that a checkpoint keeps (the search
   breaks ties by particle number, so the order within a cell decides
   nothing but where each lane is).  `order` holds n indices. */
void cell_order(const dm_sim *s, int32_t *order) {
  const cellgrid *g = &s->cells;
  long ncell = (long)g->nx * g->ny, k = 0;
  for (long c = 0; c < ncell; c++)
    for (cell_iter it = cell_begin(g, (int)c); cell_more(&it); cell_step(&it))
      order[k++] = cell_id(&it);
}

/* File the particles so that cell_order gives back `order` (grouped by
   cell, as it gives them): a cell of k particles fills its home, then its
   open chunk with what is left over a multiple of LANES, then full chunks
   — the shape every cell has.  The cells are those of the plans.  The
   radii are not known yet when a state is loaded: the loader sets them
   (cell_sync_all) once the species are checked.  -1 out of memory. */
int cell_restore(dm_sim *s, const int32_t *order) {
  cellgrid *g = &s->cells;
  if (start_filing(s, 1)) return -1;
  for (long a = 0, b; a < s->n; a = b) {
    int cell = plan_cell(g, &s->p[order[a]]);
    for (b = a + 1; b < s->n && plan_cell(g, &s->p[order[b]]) == cell; b++) continue;
    long k = b - a, nchunk = (k + LANES - 1) / LANES, m = a;
    int32_t last = cell;
    for (long q = 0; q < nchunk; q++) {
      long lanes = nchunk == 1 ? k : q == 1 ? k - LANES * (nchunk - 1) : LANES;
      int32_t h = cell;
      if (q > 0) {                         /* room made: no failure */
        h = pool_take(g);
        g->chunks[h].next = -1;
        g->chunks[last].next = h;
        last = h;
      }
      for (long e = m + lanes; m < e; m++) fill_lane(s, order[m], h, 0);
    }
  }
  return 0;
}

/* One axis of cell_exit_time: when does coordinate q, moving at v, leave
   cell k, whose sides are edge[k] and edge[k + 1]?  The far side of the
   last cell is the box's side exactly, so periodic wrapping meets it
   without round-off; a side that is not periodic is infinitely far. */
DM_INLINE double exit_along(double q, double v, int k, const double *edge) {
  if (v == 0) return NEVER;
  double dt = (edge[k + (v > 0)] - q) / v;
  return dt > 0 ? dt : 0;
}

/* Under gravity: up through the top of row cy if the flight gets there,
   else down through its bottom, the row's sides read from the same table
   of edges.  (The floor and the ceiling are never periodic under gravity:
   their edges are at -inf and +inf, never reached.) */
static double exit_vertical_gravity(const body *b, int cy, const double *edge, double g,
                                    int *up) {
  double top = edge[cy + 1], bottom = edge[cy];
  double t = isfinite(top) ? flight_up_to(b->y, b->vy, g, top) : NEVER;
  *up = isfinite(t);
  if (*up) return t;
  return isfinite(bottom) ? flight_down_to(b->y, b->vy, g, bottom) : NEVER;
}

/* The time at which a body leaves `cell`, and which way (*dir). */
double cell_exit_time(const dm_sim *s, const body *b, int cx, int cy, int *dir) {
  const cellgrid *g = &s->cells;
  int up = b->vy > 0;
  double tx = exit_along(b->x, b->vx, cx, g->xedge);
  double ty = s->gravity == 0
                  ? exit_along(b->y, b->vy, cy, g->yedge)
                  : exit_vertical_gravity(b, cy, g->yedge, s->gravity, &up);
  if (tx <= ty) {
    *dir = b->vx > 0 ? CROSS_XP : CROSS_XM;
    return b->t + tx;
  }
  *dir = up ? CROSS_YP : CROSS_YM;
  return b->t + ty;
}
