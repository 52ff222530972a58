/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** grid.c — the box at the resolution of character cells, for the two
** projector pictures: how many grains of each species each cell holds
** (large grains), and the local packing fraction around each cell
** (density).  No curses here: draw.c decides the glyphs.
**
** Cells are addressed from the top-left, x to the right, y down, as the
** box is drawn.  A cell a separator is drawn in belongs to the wall: a
** grain that falls in it is shown in the next cell on its own side, so
** that the wall stays whole and every grain stays in its compartment.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "tui.h"

#define GR_PI 3.14159265358979323846

int gr_resize(gr_grid *g, int w, int h, int ns) {
  if (w < 1) w = 1;
  if (h < 1) h = 1;
  size_t cells = (size_t)w * (size_t)h, sat = (size_t)(w + 1) * (size_t)(h + 1);
  if (cells > g->cap || ns > g->ns_cap) {
    unsigned short *count = malloc(cells * (size_t)ns * sizeof *count);
    unsigned char *wall = malloc(cells), *comp = malloc(cells);
    double *area = malloc(cells * sizeof *area), *packing = malloc(cells * sizeof *packing);
    double *sum = malloc(2 * sat * sizeof *sum);
    if (!count || !wall || !comp || !area || !packing || !sum) {
      free(count), free(wall), free(comp), free(area), free(packing), free(sum);
      return -1;
    }
    gr_free(g);
    g->count = count, g->wall = wall, g->comp = comp;
    g->area = area, g->packing = packing, g->sum = sum;
    g->cap = cells, g->ns_cap = ns;
  }
  g->w = w, g->h = h, g->ns = ns;
  memset(g->count, 0, cells * (size_t)ns * sizeof *g->count);
  memset(g->wall, 0, cells);
  memset(g->area, 0, cells * sizeof *g->area);
  return 0;
}

void gr_free(gr_grid *g) {
  free(g->count), free(g->wall), free(g->comp);
  free(g->area), free(g->packing), free(g->sum);
  memset(g, 0, sizeof *g);
}

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

/* The separators' cells: wall[cell] = 1 + the separator's index. */
static void mark_walls(gr_grid *g, const dm_sim *s, double width, double height) {
  int nsep = dm_nseparators(s);
  for (int k = 0; k < nsep && k < 255; k++) {
    dm_separator sp = dm_separator_get(s, k);
    int x = clampi((int)lround(sp.x / width * g->w), 0, g->w - 1);
    int top = clampi((int)floor((height - sp.y_to) / height * g->h), 0, g->h - 1);
    int bottom = clampi((int)ceil((height - sp.y_from) / height * g->h) - 1, 0, g->h - 1);
    for (int y = top; y <= bottom; y++) g->wall[(size_t)y * (size_t)g->w + (size_t)x] = (unsigned char)(1 + k);
  }
}

/* Each cell's compartment, from its centre; a wall cell takes the side of
   the compartment on its right, which only matters to the mean. */
static void mark_compartments(gr_grid *g, const dm_sim *s, double width) {
  for (int x = 0; x < g->w; x++) {
    int c = dm_compartment_of(s, (x + 0.5) * width / g->w);
    for (int y = 0; y < g->h; y++) g->comp[(size_t)y * (size_t)g->w + (size_t)x] = (unsigned char)clampi(c, 0, 255);
  }
}

static void bin_grains(gr_grid *g, const dm_sim *s, double width, double height) {
  long n = dm_count(s);
  for (long i = 0; i < n; i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    int cx = clampi((int)(x / width * g->w), 0, g->w - 1);
    int cy = clampi((int)((height - y) / height * g->h), 0, g->h - 1);
    size_t c = (size_t)cy * (size_t)g->w + (size_t)cx;
    if (g->wall[c]) {                          /* beside the wall, on the grain's side */
      dm_separator sp = dm_separator_get(s, g->wall[c] - 1);
      int nx = x < sp.x ? cx - 1 : cx + 1;
      if (nx >= 0 && nx < g->w) c = (size_t)cy * (size_t)g->w + (size_t)nx;
    }
    if (k < 0 || k >= g->ns) continue;
    unsigned short *m = &g->count[c * (size_t)g->ns + (size_t)k];
    if (*m < 0xffff) (*m)++;
    double d = dm_species_get(s, k)->diameter;
    g->area[c] += 0.25 * GR_PI * d * d;
  }
}

/* Summed-area tables of the grains' area and of the cells of compartment
   c (wall cells left out): any rectangle's sums in four look-ups. */
static void tables(gr_grid *g, int c) {
  int W = g->w + 1;
  double *a = g->sum, *n = g->sum + (size_t)W * (size_t)(g->h + 1);
  for (int x = 0; x < W; x++) a[x] = n[x] = 0;
  for (int y = 0; y < g->h; y++) {
    double ra = 0, rn = 0;
    a[(size_t)(y + 1) * W] = n[(size_t)(y + 1) * W] = 0;
    for (int x = 0; x < g->w; x++) {
      size_t cell = (size_t)y * (size_t)g->w + (size_t)x;
      int in = g->comp[cell] == c && !g->wall[cell];
      ra += in ? g->area[cell] : 0;
      rn += in;
      a[(size_t)(y + 1) * W + (size_t)x + 1] = a[(size_t)y * W + (size_t)x + 1] + ra;
      n[(size_t)(y + 1) * W + (size_t)x + 1] = n[(size_t)y * W + (size_t)x + 1] + rn;
    }
  }
}

static double rect_sum(const double *t, int W, int x0, int y0, int x1, int y1) {
  return t[(size_t)y1 * W + x1] - t[(size_t)y0 * W + x1] - t[(size_t)y1 * W + x0] + t[(size_t)y0 * W + x0];
}

/* The packing around each cell, over cells of its own compartment only:
   the separator is a wall, and the shading must not leak through it. */
static void local_packing(gr_grid *g, const dm_sim *s, double width, double height) {
  double cell_area = width * height / ((double)g->w * g->h), total = 0;
  for (size_t c = 0; c < (size_t)g->w * (size_t)g->h; c++) total += g->area[c];
  g->mean = total / (width * height);
  long n = dm_count(s);
  double per_area = n > 0 ? (double)n / (width * height) : 1;
  double r = sqrt(GR_KERNEL_GRAINS / per_area) / 2;      /* half the side of the rectangle */
  int rx = (int)lround(r / (width / g->w)), ry = (int)lround(r / (height / g->h));
  rx = rx < 1 ? 1 : rx, ry = ry < 1 ? 1 : ry;
  int W = g->w + 1, nc = dm_ncompartments(s);
  if (nc > GR_MAXCOMP) nc = GR_MAXCOMP;
  g->ncomp = nc;
  const double *a = g->sum, *m = g->sum + (size_t)W * (size_t)(g->h + 1);
  for (int c = 0; c < nc; c++) {
    tables(g, c);
    double cells = rect_sum(m, W, 0, 0, g->w, g->h);
    g->comp_mean[c] = cells > 0 ? rect_sum(a, W, 0, 0, g->w, g->h) / (cells * cell_area) : 0;
    for (int y = 0; y < g->h; y++)
      for (int x = 0; x < g->w; x++) {
        size_t cell = (size_t)y * (size_t)g->w + (size_t)x;
        if (g->comp[cell] != c) continue;
        int x0 = clampi(x - rx, 0, g->w), x1 = clampi(x + rx + 1, 0, g->w);
        int y0 = clampi(y - ry, 0, g->h), y1 = clampi(y + ry + 1, 0, g->h);
        double k = rect_sum(m, W, x0, y0, x1, y1);
        g->packing[cell] = k > 0 ? rect_sum(a, W, x0, y0, x1, y1) / (k * cell_area) : 0;
      }
  }
}

int gr_fill(gr_grid *g, const dm_sim *s, int w, int h, int density) {
  int ns = dm_nspecies(s);
  if (gr_resize(g, w, h, ns) != 0) return -1;
  double width, height;
  dm_box(s, &width, &height);
  mark_walls(g, s, width, height);
  mark_compartments(g, s, width);
  bin_grains(g, s, width, height);
  if (density) local_packing(g, s, width, height);
  return 0;
}

/* The heaviest species in the cell (ties: the first), or -1 if empty. */
int gr_heaviest(const gr_grid *g, const dm_sim *s, int cx, int cy) {
  const unsigned short *m = &g->count[((size_t)cy * (size_t)g->w + (size_t)cx) * (size_t)g->ns];
  int best = -1;
  for (int k = 0; k < g->ns; k++)
    if (m[k] > 0 && (best < 0 || dm_species_get(s, k)->mass > dm_species_get(s, best)->mass)) best = k;
  return best;
}
