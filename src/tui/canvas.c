/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** canvas.c — a grid of dots for pictures: the box with its grains, the
** strip chart.  With braille each character cell holds 2 x 4 dots
** (U+2800 + a bit per dot); without it, one dot per cell.  Dots have a
** colour index; a cell shows one colour: colour 0 if it has any dot of
** it (walls, the total of a chart), otherwise the commonest.
**
** Dots are addressed from the top-left, x to the right, y down.
*/
#include <stdlib.h>
#include <string.h>
#include "tui.h"

/* Bit of the dot at column dx (0, 1), row dy (0..3) of a braille cell. */
static const unsigned char braille_bit[4][2] = {
  {0x01, 0x08}, {0x02, 0x10}, {0x04, 0x20}, {0x40, 0x80}
};

int cv_resize(cv_canvas *c, int w, int h, int braille, int ncolours) {
  if (w < 1) w = 1;
  if (h < 1) h = 1;
  size_t cells = (size_t)w * (size_t)h;
  if (cells > c->cap || ncolours > c->ncolours_cap) {
    unsigned char *mask = malloc(cells);
    unsigned short *count = malloc(cells * (size_t)ncolours * sizeof *count);
    if (mask == NULL || count == NULL) {
      free(mask);
      free(count);
      return -1;
    }
    free(c->mask);
    free(c->count);
    c->mask = mask;
    c->count = count;
    c->cap = cells;
    c->ncolours_cap = ncolours;
  }
  c->w = w;
  c->h = h;
  c->sx = braille ? 2 : 1;
  c->sy = braille ? 4 : 1;
  c->ncolours = ncolours;
  cv_clear(c);
  return 0;
}

void cv_clear(cv_canvas *c) {
  size_t cells = (size_t)c->w * (size_t)c->h;
  memset(c->mask, 0, cells);
  memset(c->count, 0, cells * (size_t)c->ncolours * sizeof *c->count);
}

void cv_dot(cv_canvas *c, int x, int y, int colour) {
  if (x < 0 || y < 0 || x >= c->w * c->sx || y >= c->h * c->sy) return;
  if (colour < 0 || colour >= c->ncolours) colour = c->ncolours - 1;
  size_t cell = (size_t)(y / c->sy) * (size_t)c->w + (size_t)(x / c->sx);
  c->mask[cell] |= c->sx == 2 ? braille_bit[y % 4][x % 2] : 1;
  unsigned short *n = &c->count[cell * (size_t)c->ncolours + (size_t)colour];
  if (*n < 0xffff) (*n)++;
}

/* A straight line of dots from (x0, y0) to (x1, y1), ends included. */
void cv_line(cv_canvas *c, int x0, int y0, int x1, int y1, int colour) {
  int dx = abs(x1 - x0), dy = -abs(y1 - y0);
  int stepx = x0 < x1 ? 1 : -1, stepy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    cv_dot(c, x0, y0, colour);
    if (x0 == x1 && y0 == y1) break;
    int e2 = 2 * err;
    if (e2 >= dy) { err += dy; x0 += stepx; }
    if (e2 <= dx) { err += dx; y0 += stepy; }
  }
}

unsigned cv_mask(const cv_canvas *c, int cx, int cy) {
  return c->mask[(size_t)cy * (size_t)c->w + (size_t)cx];
}

int cv_colour(const cv_canvas *c, int cx, int cy) {
  const unsigned short *n = &c->count[((size_t)cy * (size_t)c->w + (size_t)cx) * (size_t)c->ncolours];
  if (n[0] > 0) return 0;
  int best = 0;
  for (int k = 1; k < c->ncolours; k++)
    if (n[k] > n[best]) best = k;
  return best;
}
