/*
** cells.c — the cell grid that finds a particle's possible partners.
**
** The box is cut into nx x ny cells no smaller than the largest diameter,
** so a disk can only touch disks in its own cell and the eight around it.
** Each cell holds a doubly linked list threaded through the particles
** (no allocation while running).  A particle leaving its cell is an event
** of its own: the "cell crossing".
**
** The cell size decides the speed.  Small cells mean few candidates per
** prediction but many crossings; large cells the reverse.  With n the
** number density, c = n l^2 particles per cell and lambda the mean free
** path, the cost of a collision in units of one pair test is about
**     C(l) = 2.2 * 9 (c + k)  +  X(l) (3 (c + k) + E),   X = 2.55 lambda / l
** (2.2 full predictions of nine cells per collision, X crossings of three
** new cells each; k = 0.7 the cost of visiting a cell, E = 12 the rest of
** an event, both measured with callgrind; X from the free flights of the two
** partners, 2 (4/pi) lambda / l, checked against the engine's counts).
** cell_choose takes the l that minimises C, never below the largest
** diameter: about 1.4 particles per cell in the dilute gas of the paper
** (l ~ 9 sigma), one diameter at packing 0.3 — the optima `demon bench`
** measures.  That is for the mean density.  A gas that gathers (a dense
** compartment, a layer under gravity) is denser where its particles are,
** so at each rebase cell_better_grid measures how much (crowding) and
** the grid is chosen again for the density the particles see.
*/
#include <stdlib.h>
#include "sim.h"

/* The cost model above. */
#define COST_CELL 0.7
#define COST_EVENT 12.0
/* Never more cells than this many per particle: it bounds the memory of
   the grid (16 bytes a particle) for a nearly empty box.  A dense gas wants
   about three (cells of one diameter at packing 0.3), so the bound never
   overrides the cost model there. */
#define CELL_MAX_PER_PARTICLE 4.0

static int cells_along(double length, double size, int periodic) {
  long k = (long)floor(length / size);
  if (periodic && k < 3) k = 3;   /* minimum image needs three cells */
  if (k < 1) k = 1;
  if (k > 1 << 15) k = 1 << 15;
  return (int)k;
}

/* The cost model above at cell side l, for number density n and mean
   free path lambda (in units of one pair test). */
static double model_cost(double l, double n, double lambda) {
  double c = n * l * l;
  return 2.2 * 9 * (c + COST_CELL) + 2.55 * lambda / l * (3 * (c + COST_CELL) + COST_EVENT);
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
   and mean free path lambda. */
static double best_size(double floor_size, double n, double lambda) {
  double best = floor_size, cost_best = HUGE_VAL;
  for (double l = floor_size; l < 64 * floor_size + 4 * lambda; l *= 1.02) {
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
    size = best_size(s->max_diameter * (1 + 1e-9), n, lambda);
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
          for (int32_t j = g->head[cy * g->nx + cx]; j >= 0; j = s->b[j].cell_next) k++;
      double f = (double)cells / ncell;
      pairs += (double)k * (double)(k - 1);
      random += f * f;
    }
  return pairs / (random * (double)s->n * (double)(s->n - 1));
}

/* Once the gas has had time to gather, is another grid worth a full
   prediction of every particle?  The model is given the density the
   particles see (the mean times crowding(), never less than the mean:
   the model is only trusted to shrink the cells for a gas that gathers,
   and to bring them back as it spreads again) instead of the mean: if the
   grid it then chooses is not the present one and costs, by the model,
   at least 5% less (so that the round-off of the estimate does not make
   the grid go back and forth), *nx and *ny get it.  Never when the user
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
  grid_for_size(s, best_size(s->max_diameter * (1 + 1e-9), n, lambda), nx, ny);
  if (*nx == g->nx && *ny == g->ny) return 0;
  double now = model_cost(sqrt(g->wx * g->wy), n, lambda);
  double then = model_cost(sqrt(s->width / *nx * (s->height / *ny)), n, lambda);
  return now > 1.05 * then;
}

/* The union of the neighbourhoods of a's cell and of b's, (dx, dy) from
   it, row by row: what a joint search of both visits (events.c). */
static void pair_cells_for(pair_cells *pc, int nx, int dx, int dy) {
  pc->n = 0;
  for (int y = (dy < 0 ? dy : 0) - 1; y <= (dy > 0 ? dy : 0) + 1; y++)
    for (int x = (dx < 0 ? dx : 0) - 1; x <= (dx > 0 ? dx : 0) + 1; x++) {
      int near = (abs(x) <= 1 && abs(y) <= 1 ? NEAR_A : 0) |
                 (abs(x - dx) <= 1 && abs(y - dy) <= 1 ? NEAR_B : 0);
      if (!near) continue;                   /* a corner of the box, near neither */
      pc->offset[pc->n] = y * nx + x;
      pc->near[pc->n] = (uint8_t)near;
      pc->n++;
    }
}

/* The n + 1 edges of n cells of width w along a side of `length`
   (see cellgrid). */
static double *edges_along(int n, double w, double length, int periodic) {
  double *e = malloc((size_t)(n + 1) * sizeof *e);
  if (!e) return NULL;
  for (int k = 0; k < n; k++) e[k] = k * w;
  e[n] = length;
  if (!periodic) {
    e[0] = -INFINITY;
    e[n] = INFINITY;
  }
  return e;
}

/* Give the grid nx x ny cells of wx x wy: its heads (not yet filed), its
   edges and its tables of shared cells.  Everything is allocated before
   anything is freed: out of memory, the grid stays as it was and -1 is
   returned. */
static int grid_install(dm_sim *s, int nx, int ny, double wx, double wy) {
  cellgrid *g = &s->cells;
  int32_t *head = big_alloc((size_t)nx * (size_t)ny * sizeof *head);
  double *xedge = edges_along(nx, wx, s->width, g->periodic_x);
  double *yedge = edges_along(ny, wy, s->height, g->periodic_y);
  if (!head || !xedge || !yedge) {
    free(head);
    free(xedge);
    free(yedge);
    return -1;
  }
  cell_free(g);
  g->nx = nx;
  g->ny = ny;
  g->wx = wx;
  g->wy = wy;
  g->head = head;
  g->xedge = xedge;
  g->yedge = yedge;
  for (int dy = -1; dy <= 1; dy++)
    for (int dx = -1; dx <= 1; dx++) pair_cells_for(&g->pair[(dy + 1) * 3 + dx + 1], nx, dx, dy);
  return 0;
}

/* The arrays of the grid its fields describe (cell_choose, or a file). */
int cell_alloc(dm_sim *s) {
  const cellgrid *g = &s->cells;
  return grid_install(s, g->nx, g->ny, g->wx, g->wy);
}

/* Change the grid to nx x ny and file every particle anew in it; the
   plans' cells follow, their crossings do not (predict them again).  Out
   of memory, the old grid stays as it was and -1 is returned. */
int cell_resize(dm_sim *s, int nx, int ny) {
  if (grid_install(s, nx, ny, s->width / nx, s->height / ny)) return -1;
  cell_rebuild(s);
  return 0;
}

void cell_free(cellgrid *g) {
  free(g->head);
  free(g->xedge);
  free(g->yedge);
  g->head = NULL;
  g->xedge = g->yedge = NULL;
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

static inline void link_first(dm_sim *s, int32_t i, int cx, int cy) {
  cellgrid *g = &s->cells;
  int cell = cy * g->nx + cx;
  int32_t h = g->head[cell];
  s->b[i].cell_next = h;
  s->b[i].cell_prev = -1;
  if (h >= 0) s->b[h].cell_prev = i;
  g->head[cell] = i;
  s->p[i].cx = (uint16_t)cx;
  s->p[i].cy = (uint16_t)cy;
}

void cell_insert(dm_sim *s, int32_t i, int cell) {
  link_first(s, i, cell % s->cells.nx, cell / s->cells.nx);
}

/* From its cell into cell (cx, cy), which the caller knows: a crossing. */
void cell_move(dm_sim *s, int32_t i, int cx, int cy) {
  cell_unlink(s, i);
  link_first(s, i, cx, cy);
}

void cell_unlink(dm_sim *s, int32_t i) {
  int32_t nx = s->b[i].cell_next, pv = s->b[i].cell_prev;
  if (pv >= 0) s->b[pv].cell_next = nx;
  else s->cells.head[plan_cell(&s->cells, &s->p[i])] = nx;
  if (nx >= 0) s->b[nx].cell_prev = pv;
}

/* File every particle anew (after a change of grid or of particles). */
void cell_rebuild(dm_sim *s) {
  cellgrid *g = &s->cells;
  long ncell = (long)g->nx * g->ny;
  for (long c = 0; c < ncell; c++) g->head[c] = -1;
  for (long i = 0; i < s->n; i++)
    cell_insert(s, (int32_t)i, cell_of(g, s->b[i].x, s->b[i].y));
}

/* The particles cell by cell, each cell's in the order a search meets
   them (which decides exact ties): the layout-free record of the grid
   that a checkpoint keeps.  `order` holds n indices. */
void cell_order(const dm_sim *s, int32_t *order) {
  const cellgrid *g = &s->cells;
  long ncell = (long)g->nx * g->ny, k = 0;
  for (long c = 0; c < ncell; c++)
    for (int32_t j = g->head[c]; j >= 0; j = s->b[j].cell_next) order[k++] = j;
}

/* File the particles so that cell_order gives back `order`: each cell's
   list is built from its end (cell_insert puts a particle first).  The
   cells are those of the plans. */
void cell_restore(dm_sim *s, const int32_t *order) {
  cellgrid *g = &s->cells;
  long ncell = (long)g->nx * g->ny;
  for (long c = 0; c < ncell; c++) g->head[c] = -1;
  for (long k = s->n - 1; k >= 0; k--) cell_insert(s, order[k], plan_cell(g, &s->p[order[k]]));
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
