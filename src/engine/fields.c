/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** fields.c — coarse-grained fields: time-averaged densities, temperatures
** and the pressure tensor on an nx x ny grid over the box.
**
** Two kinds of average meet here.
**  - Snapshots (dm_fields_sample): each particle adds, to its bin and its
**    species, one count and its m vx^2, m vy^2, m vx vy.  Averaged over
**    the snapshots this gives partial packing fractions, temperatures
**    T_ix = <m vx^2>, T_iy, and the kinetic pressure sum m v v / area.
**  - Collisions, while the accumulator is attached (dm_fields_attach):
**    each collision adds r_ij (x) dp_j to the bins the line of centres
**    crosses, in proportion to its length in each (the Irving-Kirkwood
**    form of the collisional transfer).  Divided by the time attached and
**    the bin area, this is the collisional pressure tensor.  Summed over
**    the bins it is exactly the engine's total virial.
** "Mirrored" samples and collisions are reflected x -> S - x, so that runs
** whose dense compartment changes side can still be averaged.
*/
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "util/budget.h"

typedef struct {
  double count, mvx2, mvy2, mvxy;
} fbin;

struct dm_fields {
  int nx, ny, nspecies;
  double width, height, bx, by;      /* box and bin sizes */
  double *area_factor;               /* pi sigma_k^2 / 4 per species */
  fbin *bins;                        /* [iy][ix][k] */
  double *coll;                      /* [iy][ix][3]: xx, yy, xy */
  long samples;
  int mirror;
  double attached_time;              /* total time spent attached */
  double attached_since;             /* when attached, or -1 */
};

dm_fields *dm_fields_new(const dm_sim *s, int nx, int ny) {
  if (nx < 1 || ny < 1 || nx > 4096 || ny > 4096) return NULL;
  dm_fields *f = util_alloc(1, sizeof *f);
  if (!f) return NULL;
  f->nx = nx;
  f->ny = ny;
  f->nspecies = s->nspecies;
  f->width = s->width;
  f->height = s->height;
  f->bx = s->width / nx;
  f->by = s->height / ny;
  f->area_factor = util_alloc((size_t)s->nspecies, sizeof *f->area_factor);
  f->bins = util_alloc((size_t)nx * ny * s->nspecies, sizeof *f->bins);
  f->coll = util_alloc((size_t)nx * ny * 3, sizeof *f->coll);
  if (!f->area_factor || !f->bins || !f->coll) {
    dm_fields_free(f);
    return NULL;
  }
  for (int k = 0; k < s->nspecies; k++)
    f->area_factor[k] = DM_PI * s->species[k].diameter * s->species[k].diameter / 4;
  f->attached_since = -1;
  return f;
}

void dm_fields_free(dm_fields *f) {
  if (!f) return;
  util_free(f->area_factor);
  util_free(f->bins);
  util_free(f->coll);
  util_free(f);
}

static inline int bin_index(double q, double size, int n) {
  int k = (int)floor(q / size);
  return k < 0 ? 0 : k >= n ? n - 1 : k;
}

void dm_fields_sample(dm_fields *f, const dm_sim *s, int mirror) {
  for (long i = 0; i < s->n; i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    if (mirror) {
      x = s->width - x;
      vx = -vx;
    }
    double m = s->species[k].mass;
    fbin *b = &f->bins[((size_t)bin_index(y, f->by, f->ny) * f->nx +
                        (size_t)bin_index(x, f->bx, f->nx)) * f->nspecies + k];
    b->count += 1;
    b->mvx2 += m * vx * vx;
    b->mvy2 += m * vy * vy;
    b->mvxy += m * vx * vy;
  }
  f->samples++;
}

/* ** The collisional transfer ******************************************** */

static void add_coll(dm_fields *f, int ix, int iy, double w, const double t[3]) {
  if (ix < 0) ix += f->nx;                   /* periodic images */
  if (ix >= f->nx) ix -= f->nx;
  if (iy < 0) iy += f->ny;
  if (iy >= f->ny) iy -= f->ny;
  if (ix < 0 || ix >= f->nx || iy < 0 || iy >= f->ny) return;
  double *c = &f->coll[((size_t)iy * f->nx + ix) * 3];
  c[0] += w * t[0];
  c[1] += w * t[1];
  c[2] += w * t[2];
}

/* Walk the bins crossed by the segment from (x0, y0) along (dx, dy),
   giving each the tensor t times the fraction of the length inside it
   (a grid traversal in the manner of Amanatides & Woo). */
static void spread(dm_fields *f, double x0, double y0, double dx, double dy, const double t[3]) {
  int ix = (int)floor(x0 / f->bx), iy = (int)floor(y0 / f->by);
  int stepx = dx > 0 ? 1 : -1, stepy = dy > 0 ? 1 : -1;
  double tx = dx != 0 ? ((ix + (dx > 0)) * f->bx - x0) / dx : NEVER;
  double ty = dy != 0 ? ((iy + (dy > 0)) * f->by - y0) / dy : NEVER;
  double ddx = dx != 0 ? f->bx / fabs(dx) : NEVER, ddy = dy != 0 ? f->by / fabs(dy) : NEVER;
  double s = 0;
  for (int guard = 0; guard < 2 * (f->nx + f->ny) + 4; guard++) {
    double next = fmin(fmin(tx, ty), 1.0);
    if (next > s) add_coll(f, ix, iy, next - s, t);
    s = next;
    if (s >= 1) return;
    if (tx <= ty) {
      ix += stepx;
      tx += ddx;
    } else {
      iy += stepy;
      ty += ddy;
    }
  }
}

/* Called by coll_pair: particle i at (xi, yi), its partner at
   (xi + rx, yi + ry), and the impulse (jx, jy) given to the partner. */
void fields_collision(dm_fields *f, double xi, double yi, double rx, double ry, double jx,
                      double jy) {
  if (f->mirror) {
    xi = f->width - xi;
    rx = -rx;
    jx = -jx;
  }
  double t[3] = {rx * jx, ry * jy, rx * jy};
  spread(f, xi, yi, rx, ry, t);
}

void dm_fields_attach(dm_sim *s, dm_fields *f) {
  if (s->fields && s->fields->attached_since >= 0) {
    s->fields->attached_time += dm_time(s) - s->fields->attached_since;
    s->fields->attached_since = -1;
  }
  s->fields = f;
  if (f) f->attached_since = dm_time(s);
}

dm_fields *dm_fields_attached(const dm_sim *s) { return s->fields; }

void dm_fields_set_mirror(dm_fields *f, int mirror) { f->mirror = mirror != 0; }

void dm_fields_reset(dm_fields *f) {
  memset(f->bins, 0, (size_t)f->nx * f->ny * f->nspecies * sizeof *f->bins);
  memset(f->coll, 0, (size_t)f->nx * f->ny * 3 * sizeof *f->coll);
  f->samples = 0;
  f->attached_time = 0;
}

/* ** Reading the averages ************************************************ */

void dm_fields_size(const dm_fields *f, int *nx, int *ny, long *samples) {
  *nx = f->nx;
  *ny = f->ny;
  *samples = f->samples;
}

/* The averages in bin (ix, iy) for species k (-1: all). */
void dm_fields_bin(const dm_fields *f, const dm_sim *s, int ix, int iy, int k, dm_field_bin *out) {
  memset(out, 0, sizeof *out);
  double area = f->bx * f->by, n = 0, sx = 0, sy = 0, sxy = 0, cover = 0;
  for (int q = 0; q < f->nspecies; q++) {
    if (k >= 0 && q != k) continue;
    const fbin *b = &f->bins[((size_t)iy * f->nx + ix) * f->nspecies + q];
    n += b->count;
    sx += b->mvx2;
    sy += b->mvy2;
    sxy += b->mvxy;
    cover += b->count * f->area_factor[q];
  }
  double ns = f->samples > 0 ? (double)f->samples : 1;
  out->number = n / ns;
  out->packing = cover / ns / area;
  out->Tx = n > 0 ? sx / n : 0;
  out->Ty = n > 0 ? sy / n : 0;
  out->T = 0.5 * (out->Tx + out->Ty);
  out->kinetic[0][0] = sx / ns / area;
  out->kinetic[1][1] = sy / ns / area;
  out->kinetic[0][1] = out->kinetic[1][0] = sxy / ns / area;
  double time = f->attached_time;
  if (f->attached_since >= 0 && s) time += dm_time(s) - f->attached_since;
  if (k < 0 && time > 0) {
    const double *c = &f->coll[((size_t)iy * f->nx + ix) * 3];
    out->collisional[0][0] = c[0] / (time * area);
    out->collisional[1][1] = c[1] / (time * area);
    out->collisional[0][1] = out->collisional[1][0] = c[2] / (time * area);
  }
}
