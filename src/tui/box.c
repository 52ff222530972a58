/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** box.c — the picture of the box, in its walls: the grains as braille
** dots (or ASCII cells), as one character a grain, or as the local
** packing in shades (v cycles through them); and the row of the side
** panel that says what the picture shows.
*/
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include "draw.h"

static cv_canvas box_cv;
static gr_grid box_grid;               /* the cells of the last grains or density picture */

/* ** Dots *************************************************************** */

/* Grains as dots (or discs when a grain is wider than two dots). */
static void plot_grains(const wt_state *w, cv_canvas *cv, double width, double height) {
  int dw = cv->w * cv->sx, dh = cv->h * cv->sy;
  long n = dm_count(w->sim);
  double per_dot = dw / width;
  for (long i = 0; i < n; i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(w->sim, i, &x, &y, &vx, &vy, &k);
    int cx = (int)(x * per_dot), cy = (int)((height - y) * dh / height);
    if (cx >= dw) cx = dw - 1;
    if (cy >= dh) cy = dh - 1;
    double r = 0.5 * dm_species_get(w->sim, k)->diameter * per_dot;
    int colour = 1 + k % NCOLOURS;
    if (r < 1) {
      cv_dot(cv, cx, cy, colour);
      continue;
    }
    int ri = (int)r;
    for (int dy = -ri; dy <= ri; dy++)
      for (int dx = -ri; dx <= ri; dx++)
        if (dx * dx + dy * dy <= r * r) cv_dot(cv, cx + dx, cy + dy, colour);
  }
}

static void plot_separators(const wt_state *w, cv_canvas *cv, double width, double height) {
  int dw = cv->w * cv->sx, dh = cv->h * cv->sy;
  for (int k = 0; k < dm_nseparators(w->sim); k++) {
    dm_separator sp = dm_separator_get(w->sim, k);
    int x = (int)lround(sp.x / width * dw);
    if (x >= dw) x = dw - 1;
    int top = (int)floor((height - sp.y_to) / height * dh);
    int bottom = (int)ceil((height - sp.y_from) / height * dh) - 1;
    cv_line(cv, x, top < 0 ? 0 : top, x, bottom >= dh ? dh - 1 : bottom, 0);
  }
}

static void draw_dots(const wt_state *w, rect b) {
  double width, height;
  dm_box(w->sim, &width, &height);
  if (cv_resize(&box_cv, b.w, b.h, dr_caps.utf8, 1 + NCOLOURS) != 0) return;
  plot_separators(w, &box_cv, width, height);
  plot_grains(w, &box_cv, width, height);
  blit(&box_cv, b.y, b.x, st_bold(), glyph_of(G_SEPARATOR), -1);
}

/* ** The walls ********************************************************* */

/* A saw-tooth wall rises (the floor) or falls (the ceiling) through the
   four dot rows of its cell, then jumps back: the wall's motion, slowed
   down so that the eye can follow it.  A vibrating plate stands in the
   dot row of where it really is in its sweep (plate_row). */
static int plate_row(const dm_sim *s, dm_wall wl, int side) {
  double y, vy, L, width;
  dm_box(s, &width, &L);
  dm_plate_now(s, side, &y, &vy);
  double through = (side == DM_BOTTOM ? y : L - y) / (2 * wl.amplitude);   /* 0 .. 1 */
  int p = (int)(4 * through);
  return p < 0 ? 0 : p > 3 ? 3 : p;
}

static wchar_t wall_glyph(const dm_sim *s, dm_wall wl, int floor_side, long phase) {
  static const wchar_t rows[4] = {0x2809, 0x2812, 0x2824, 0x28c0};  /* dot row 0 .. 3 */
  if (wl.kind == DM_WALL_PERIODIC) return glyph_of(G_PERIODIC_H);
  if (wl.kind != DM_WALL_SAWTOOTH && wl.kind != DM_WALL_VIBRATING) return glyph_of(G_HLINE);
  int p = wl.kind == DM_WALL_VIBRATING ? plate_row(s, wl, floor_side ? DM_BOTTOM : DM_TOP)
          : wl.v0 > 0                  ? (int)(phase % 4)
                                       : 0;
  if (!dr_caps.utf8) return (floor_side ? L"_-~^" : L"^~-_")[p];
  return rows[floor_side ? 3 - p : p];
}

static void draw_walls(const wt_state *w, rect b) {
  dm_wall side[DM_NSIDES];
  for (int k = 0; k < DM_NSIDES; k++) side[k] = dm_wall_get(w->sim, k);
  style ws = st_bold();
  wchar_t top = wall_glyph(w->sim, side[DM_TOP], 0, w->wall_phase);
  wchar_t bottom = wall_glyph(w->sim, side[DM_BOTTOM], 1, w->wall_phase);
  for (int x = 0; x < b.w; x++) {
    cell(b.y - 1, b.x + x, top, ws);
    cell(b.y + b.h, b.x + x, bottom, ws);
  }
  for (int y = 0; y < b.h; y++) {
    wchar_t l = side[DM_LEFT].kind == DM_WALL_PERIODIC ? glyph_of(G_PERIODIC_V) : glyph_of(G_VLINE);
    cell(b.y + y, b.x - 1, l, ws);
    cell(b.y + y, b.x + b.w, l, ws);
  }
  cell(b.y - 1, b.x - 1, glyph_of(G_TOP_LEFT), ws);
  cell(b.y - 1, b.x + b.w, glyph_of(G_TOP_RIGHT), ws);
  cell(b.y + b.h, b.x - 1, glyph_of(G_BOTTOM_LEFT), ws);
  cell(b.y + b.h, b.x + b.w, glyph_of(G_BOTTOM_RIGHT), ws);
}

/* ** Large grains ****************************************************** */

/* A large grain: a disc per species with UTF-8; in ASCII the species'
   initial in capitals (H, L), when no other species shares it. */
static wchar_t grain_glyph(const dm_sim *s, int k) {
  static const wchar_t discs[NCOLOURS] = {L'●', L'○', L'◆', L'◇', L'■', L'□'};
  if (dr_caps.utf8) return discs[k % NCOLOURS];
  int ns = dm_nspecies(s);
  unsigned char c = (unsigned char)toupper((unsigned char)dm_species_get(s, k)->name[0]);
  if (!isalnum(c)) return species_ascii(k);
  for (int j = 0; j < ns; j++)
    if (j != k && toupper((unsigned char)dm_species_get(s, j)->name[0]) == c) return species_ascii(k);
  return (wchar_t)c;
}

static void draw_wall_cells(const gr_grid *g, rect b) {
  for (int cy = 0; cy < g->h; cy++)
    for (int cx = 0; cx < g->w; cx++)
      if (g->wall[(size_t)cy * (size_t)g->w + (size_t)cx]) cell(b.y + cy, b.x + cx, glyph_of(G_SEPARATOR), st_bold());
}

/* A cell that holds grains of two species or more: neither kind's
   glyph, or the dense side (136 heavy, 119 light) would look all heavy
   at 80 x 24, where many cells hold two. */
static wchar_t mixed_glyph(void) { return dr_caps.utf8 ? L'◐' : L'&'; }

/* Whether cell (cx, cy) holds more than one species. */
static int mixed(const gr_grid *g, int cx, int cy) {
  const unsigned short *m = &g->count[((size_t)cy * (size_t)g->w + (size_t)cx) * (size_t)g->ns];
  int kinds = 0;
  for (int k = 0; k < g->ns; k++) kinds += m[k] > 0;
  return kinds > 1;
}

/* One character a grain, in its species' colour: readable from the back
   of a room.  Two of a kind in a cell show as one; two kinds as ◐. */
static void draw_large(const wt_state *w, rect b) {
  if (gr_fill(&box_grid, w->sim, b.w, b.h, 0) != 0) return;
  draw_wall_cells(&box_grid, b);
  for (int cy = 0; cy < b.h; cy++)
    for (int cx = 0; cx < b.w; cx++) {
      int k = gr_heaviest(&box_grid, w->sim, cx, cy);
      if (k < 0) continue;
      if (mixed(&box_grid, cx, cy)) cell(b.y + cy, b.x + cx, mixed_glyph(), st_bold());
      else cell(b.y + cy, b.x + cx, grain_glyph(w->sim, k), st_species(k));
    }
}

/* ** The density ******************************************************* */

/* The shades of the density picture: the lower bound of each, as a
   multiple of the box's mean packing (geometric, so the dense side and
   the dilute one are as many shades from the mean). */
static const double shade_from[4] = {0.5, 0.8, 1.25, 2.0};

static int shade_level(double packing, double mean) {
  int level = 0;
  while (level < 4 && mean > 0 && packing >= shade_from[level] * mean) level++;
  return level;
}

/* Level 1 .. 4 (0 is left blank). */
static wchar_t shade_glyph(int level) { return glyph_of((glyph_id)(G_SHADE1 + level - 1)); }

static void draw_density(const wt_state *w, rect b) {
  if (gr_fill(&box_grid, w->sim, b.w, b.h, 1) != 0) return;
  draw_wall_cells(&box_grid, b);
  for (int cy = 0; cy < b.h; cy++)
    for (int cx = 0; cx < b.w; cx++) {
      size_t c = (size_t)cy * (size_t)b.w + (size_t)cx;
      if (box_grid.wall[c]) continue;
      int level = shade_level(box_grid.packing[c], box_grid.mean);
      if (level > 0) cell(b.y + cy, b.x + cx, shade_glyph(level), level == 4 ? st_bold() : plain);
    }
}

/* ** The picture ******************************************************* */

void draw_box(const wt_state *w, rect b) {
  if (w->view == WT_GRAINS) draw_large(w, b);
  else if (w->view == WT_DENSITY) draw_density(w, b);
  else draw_dots(w, b);
  draw_walls(w, b);
  long n = dm_count(w->sim);
  if (n < 2) {                  /* nothing can collide: say so, not a still box */
    const char *say = n == 0 ? "no grains: + adds some" : "one grain: + adds more";
    if (text_width(say) > b.w) say = n == 0 ? "no grains" : "one grain";
    int x = b.x + (b.w - text_width(say)) / 2;
    put(b.y + b.h / 2, x > b.x ? x : b.x, b.w, st_bold(), "%s", say);
  }
}

/* Without a choice (v), the picture the class reads best at this size
   and N: one character a grain while the box has between GRAINS_CROWDED
   and GRAINS_SPARSE cells a grain; the density where they would crowd
   (many cells holding two) or be specks in an empty box (at 200 x 60,
   260 grains ink one cell in 18: the eye finds no dense side).  The
   density averages over about GR_KERNEL_GRAINS grains around a cell, so
   with fewer than DENSITY_LEAST grains it would be noise: one character
   a grain then, however sparse. */
#define GRAINS_CROWDED 2
#define GRAINS_SPARSE 8
#define DENSITY_LEAST (4 * GR_KERNEL_GRAINS)

int default_view(const wt_state *w, rect b) {
  long n = dm_count(w->sim), cells = (long)b.w * b.h;
  if (n < DENSITY_LEAST) return WT_GRAINS;
  return n * GRAINS_CROWDED <= cells && n * GRAINS_SPARSE >= cells ? WT_GRAINS : WT_DENSITY;
}

/* ** What it shows ***************************************************** */

/* What the picture shows, on a row of the side panel. */
void draw_legend(const wt_state *w, int y, int x, int width) {
  const dm_sim *s = w->sim;
  if (w->view == WT_DOTS) {
    put(y, x, width, st_dim(), "picture: a dot a grain (v: large grains, density)");
    return;
  }
  int used = 0, ns = dm_nspecies(s);
  if (w->view == WT_GRAINS) {
    for (int k = 0; k < ns && k < WT_MAXSPECIES && used < width; k++) {
      wchar_t g[2] = {grain_glyph(s, k), L'\0'};
      char glyph[8];
      if (wcstombs(glyph, g, sizeof glyph) == (size_t)-1) snprintf(glyph, sizeof glyph, "?");
      used += put(y, x + used, width - used, st_species(k), "%s%s %s", k ? " " : "", glyph,
                  dm_species_get(s, k)->name);
    }
    if (ns > 1) used += put(y, x + used, width - used, st_bold(), " %s", U("◐ both", "& both"));
    const char *tail = ": a grain a cell";
    if (used + text_width(tail) <= width) put(y, x + used, width - used, st_dim(), "%s", tail);
    return;
  }
  char buf[160];
  int n = snprintf(buf, sizeof buf, "packing");
  for (int i = 0; i < 4; i++) {
    wchar_t g[2] = {shade_glyph(i + 1), L'\0'};
    char glyph[8];
    if (wcstombs(glyph, g, sizeof glyph) == (size_t)-1) snprintf(glyph, sizeof glyph, "#");
    char pb[16];
    n += snprintf(buf + n, sizeof buf - (size_t)n, " %s%s%%", glyph, num(pb, sizeof pb, 100 * shade_from[i] * box_grid.mean));
  }
  used = put(y, x, width, plain, "%s", buf);
  /* each compartment's own packing, if it fits whole */
  char comp[96] = "";
  int m = 0;
  for (int c = 0; c < box_grid.ncomp && m < (int)sizeof comp - 24; c++) {
    char nb[16], pb[16];
    m += snprintf(comp + m, sizeof comp - (size_t)m, "  %s %s%%", compartment_name(c, box_grid.ncomp, nb),
                  num(pb, sizeof pb, 100 * box_grid.comp_mean[c]));
  }
  if (used + text_width(comp) <= width) put(y, x + used, width - used, st_dim(), "%s", comp);
}
