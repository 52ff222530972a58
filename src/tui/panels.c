/*
** panels.c — the side panel, beside the box: each compartment's grains
** by species (bars of their share) and temperature, the geometry (α, the
** opening, the walls' speed), and the charts — ε(t), the populations
** N(t) over the same time axis, and the histogram of ε since the last
** change.
*/
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "draw.h"

#define COMPARTMENT_MIN_W 21             /* a compartment's block: "right n=130  T=0.25" */
#define AXIS_W 4                         /* the charts' labels, left of them: "+½", "100" */

static cv_canvas chart_cv;               /* ε(t) and N(t), one after the other */

/* ** The compartments *************************************************** */

/* A bar of frac x width columns, in eighths with UTF-8. */
static void share_bar(int y, int x, int width, double frac, style s) {
  static const wchar_t eighths[8] = {L' ', 0x258f, 0x258e, 0x258d, 0x258c, 0x258b, 0x258a, 0x2589};
  if (frac < 0) frac = 0;
  if (frac > 1) frac = 1;
  int units = (int)lround(frac * width * (dr_caps.utf8 ? 8 : 1));
  int full = dr_caps.utf8 ? units / 8 : units;
  for (int i = 0; i < full; i++) cell(y, x + i, glyph_of(G_BLOCK), s);
  if (dr_caps.utf8 && units % 8 && full < width) cell(y, x + full, eighths[units % 8], s);
}

const char *compartment_name(int c, int n, char buf[16]) {
  if (n == 2) return c == 0 ? "left" : "right";
  snprintf(buf, 16, "#%d", c + 1);
  return buf;
}

/* One compartment in a block bw wide: a header, then a row per species. */
static void draw_compartment(const wt_state *w, int c, const long *counts, int y, int x, int bw) {
  const dm_sim *s = w->sim;
  int ns = dm_nspecies(s), nc = dm_ncompartments(s);
  long total = 0;
  for (int k = 0; k < ns; k++) total += counts[c * ns + k];
  double T = 0, Tx, Ty;
  dm_temperature(s, -1, c, &T, &Tx, &Ty);
  char nb[16];
  put(y, x, bw, st_bold(), "%-5s n=%-4ld T=%.3g", compartment_name(c, nc, nb), total, T);
  int namew = 0;
  for (int k = 0; k < ns; k++) {
    int l = (int)strlen(dm_species_get(s, k)->name);
    if (l > namew) namew = l;
  }
  int most = bw / 3 < 12 ? bw / 3 : 12;
  if (namew > most) namew = most < 5 ? 5 : most;
  for (int k = 0; k < ns && 1 + k < 1 + WT_MAXSPECIES; k++) {
    const dm_species *sp = dm_species_get(s, k);
    long n = counts[c * ns + k];
    int used = put(y + 1 + k, x, bw, st_species(k), "%-*.*s %4ld ", namew, namew, sp->name, n);
    int bw_left = bw - used - 1;
    if (bw_left > 0) share_bar(y + 1 + k, x + used, bw_left, sp->count > 0 ? (double)n / (double)sp->count : 0,
                         st_species(k));
  }
}

/* Returns the rows used. */
int draw_compartments(const wt_state *w, rect r) {
  const dm_sim *s = w->sim;
  int ns = dm_nspecies(s), nc = dm_ncompartments(s);
  if (ns > WT_MAXSPECIES) ns = WT_MAXSPECIES;
  long *counts = malloc((size_t)nc * (size_t)dm_nspecies(s) * sizeof *counts);
  if (counts == NULL) return 0;
  dm_counts(s, counts);
  int per_row = r.w / COMPARTMENT_MIN_W;
  if (per_row > nc) per_row = nc;
  if (per_row < 1) per_row = 1;
  int bw = r.w / per_row, rows = 0;
  for (int c = 0; c < nc; c++) {
    int y = r.y + (c / per_row) * (1 + ns), x = r.x + (c % per_row) * bw;
    if (y + ns >= r.y + r.h) break;
    draw_compartment(w, c, counts, y, x, bw - 1);
    rows = (c / per_row + 1) * (1 + ns);
  }
  free(counts);
  return rows;
}

void draw_geometry(const wt_state *w, int y, int x, int width) {
  const dm_sim *s = w->sim;
  double a = dm_restitution(s, 0, 0);
  int uniform = 1, ns = dm_nspecies(s);
  for (int i = 0; i < ns; i++)
    for (int j = 0; j < ns; j++) uniform &= dm_restitution(s, i, j) == a;
  int used = put(y, x, width, plain, uniform ? "%s=%.2f" : "%s=%.2f..", U("α", "alpha"), a);
  if (dm_tc(s) > 0) used += put(y, x + used, width - used, st_bold(), " TC");   /* the TC model is on */
  used += put(y, x + used, width - used, plain, "  ");
  const char *state;
  if (dm_nseparators(s) == 0) state = "no separator";
  else if (w->pending) state = w->closed ? "opening: closing..." : "opening: moving...";
  else state = w->closed ? "opening: closed" : "opening: open";
  used += put(y, x + used, width - used, st_bold(), "%s", state);
  if (dm_nseparators(s) > 0 && !(w->closed && !w->pending))
    used += put(y, x + used, width - used, plain, " (y0=%.2f L)", w->y0);
  dm_wall bottom = dm_wall_get(s, DM_BOTTOM);
  if (bottom.kind == DM_WALL_SAWTOOTH) put(y, x + used, width - used, st_dim(), "  v0=%g", bottom.v0);
}

/* ** The strip chart of ε(t) ******************************************* */

static int eps_row(double eps, int dh) {
  int r = (int)lround((0.5 - eps) * (dh - 1));
  return r < 0 ? 0 : r >= dh ? dh - 1 : r;
}

static void chart_legend(const wt_state *w, int y, int x, int width) {
  int ns = dm_nspecies(w->sim);
  int used = put(y, x, width, st_bold(), "%s  ", U("ε(t)", "eps(t)"));
  used += put(y, x + used, width - used, st_bold(), "%s all ", U("━", "*"));
  for (int k = 0; ns > 1 && k < ns && k < WT_MAXSPECIES && used < width; k++) {
    char glyph[2] = {(char)species_ascii(k), '\0'};
    used += put(y, x + used, width - used, st_species(k), "%s %s ", U("━", glyph),
                dm_species_get(w->sim, k)->name);
  }
}

static void plot_series(const wt_state *w, cv_canvas *cv, int ns) {
  int dw = cv->w * cv->sx, dh = cv->h * cv->sy;
  int guide = ns + 1;
  for (int x = 0; x < dw; x += 2) cv_dot(cv, x, eps_row(0, dh), guide);
  for (int s = ns > 1 ? ns : 0; s >= 0; s--) {   /* the total last: it wins the cell */
    int colour = s == 0 ? 0 : s;
    int prev = -1;
    for (int i = 0; i < dw; i++) {
      const ser_point *p = ser_get(&w->ring, dw - 1 - i);
      if (p == NULL) {
        prev = -1;
        continue;
      }
      int row = eps_row(p->eps[s], dh);
      if (s == 0 && p->mark)
        for (int yy = 0; yy < dh; yy += 2) cv_dot(cv, i, yy, guide);
      if (prev >= 0) cv_line(cv, i - 1, prev, i, row, colour);
      else cv_dot(cv, i, row, colour);
      prev = row;
    }
  }
}

static void draw_chart(const wt_state *w, rect r) {
  if (r.h < 3) return;
  chart_legend(w, r.y, r.x, r.w);
  int ns = dm_nspecies(w->sim);
  if (ns > WT_MAXSPECIES) ns = WT_MAXSPECIES;
  rect c = {r.y + 1, r.x + AXIS_W, r.h - 1, r.w - AXIS_W};
  if (dm_ncompartments(w->sim) != 2) {
    put(c.y, c.x, c.w, st_dim(), "(%s needs exactly two compartments)", U("ε", "eps"));
    return;
  }
  put(c.y, r.x, AXIS_W, st_dim(), "%s", U("+½", "+.5"));
  put(c.y + c.h / 2, r.x, AXIS_W, st_dim(), " 0");
  put(c.y + c.h - 1, r.x, AXIS_W, st_dim(), "%s", U("-½", "-.5"));
  if (cv_resize(&chart_cv, c.w, c.h, dr_caps.utf8, ns + 2) != 0) return;
  plot_series(w, &chart_cv, ns);
  blit(&chart_cv, c.y, c.x, st_bold(), L'*', ns + 1);
}

/* ** The populations over time ***************************************** */

/* Canvas colours of the populations chart: for series s (0: all grains,
   1 + k: species k), 1 + 2 s its left compartment, 2 + 2 s its right. */
static int pop_colour(int s, int right) { return 1 + 2 * s + right; }

static int pop_value(const ser_point *p, int s, int right) { return right ? p->right[s] : p->left[s]; }

/* The series shown: all grains, or each species (n). */
static void pop_series(const wt_state *w, int *first, int *last) {
  int ns = dm_nspecies(w->sim);
  if (ns > WT_MAXSPECIES) ns = WT_MAXSPECIES;
  *first = *last = 0;
  if (w->by_species && ns > 1) *first = 1, *last = ns;
}

/* The smallest and largest population over the points shown, at least
   four grains apart so that a steady state is not a noisy full height. */
static void pop_range(const wt_state *w, int npoints, int *lo, int *hi) {
  int first, last;
  pop_series(w, &first, &last);
  *lo = INT32_MAX, *hi = 0;
  for (int i = 0; i < npoints; i++) {
    const ser_point *p = ser_get(&w->ring, i);
    if (p == NULL) break;
    for (int s = first; s <= last; s++)
      for (int right = 0; right < 2; right++) {
        int v = pop_value(p, s, right);
        if (v < *lo) *lo = v;
        if (v > *hi) *hi = v;
      }
  }
  if (*lo > *hi) *lo = *hi = 0;
  if (*hi - *lo < 4) {
    int mid = (*hi + *lo) / 2;
    *lo = mid - 2 < 0 ? 0 : mid - 2;
    *hi = *lo + 4;
  }
}

static int pop_row(int v, int lo, int hi, int dh) {
  int r = (int)lround((double)(hi - v) / (double)(hi - lo) * (dh - 1));
  return r < 0 ? 0 : r >= dh ? dh - 1 : r;
}

/* Each compartment's line, the right one dotted when it shares its
   colour with the left (by species): told apart without a colour. */
static void plot_populations(const wt_state *w, cv_canvas *cv, int lo, int hi) {
  int dw = cv->w * cv->sx, dh = cv->h * cv->sy, first, last;
  pop_series(w, &first, &last);
  for (int s = last; s >= first; s--)
    for (int right = 1; right >= 0; right--) {
      int dotted = right && s > 0, prev = -1;
      for (int i = 0; i < dw; i++) {
        const ser_point *p = ser_get(&w->ring, dw - 1 - i);
        if (p == NULL) {
          prev = -1;
          continue;
        }
        int row = pop_row(pop_value(p, s, right), lo, hi, dh), colour = pop_colour(s, right);
        if (dotted) {
          if (i % 2 == 0) cv_dot(cv, i, row, colour);
        } else if (prev >= 0) {
          cv_line(cv, i - 1, prev, i, row, colour);
        } else {
          cv_dot(cv, i, row, colour);
        }
        prev = row;
      }
    }
}

static void pop_blit(const cv_canvas *cv, int y, int x) {
  for (int cy = 0; cy < cv->h; cy++)
    for (int cx = 0; cx < cv->w; cx++) {
      unsigned mask = cv_mask(cv, cx, cy);
      if (mask == 0) continue;
      int c = cv_colour(cv, cx, cy) - 1, s = c / 2, right = c % 2;
      style st = s > 0 ? st_species(s - 1) : right ? st_info() : st_bold();
      wchar_t ch = s > 0 ? (right ? L'.' : species_ascii(s - 1)) : (right ? L'o' : L'*');
      if (cv->sx == 2) ch = (wchar_t)(0x2800 + mask);
      cell(y + cy, x + cx, ch, st);
    }
}

static void pop_legend(const wt_state *w, int y, int x, int width) {
  int first, last;
  pop_series(w, &first, &last);
  if (first == 0) {
    int used = put(y, x, width, st_bold(), "N(t)  %s left ", U("━", "*"));
    put(y, x + used, width - used, st_info(), "%s right", U("━", "o"));
    return;
  }
  int used = put(y, x, width, st_bold(), "N(t) by species:");
  for (int s = first; s <= last && used < width; s++) {
    char glyph[2] = {(char)species_ascii(s - 1), '\0'};
    used += put(y, x + used, width - used, st_species(s - 1), " %s %s", U("━", glyph),
                dm_species_get(w->sim, s - 1)->name);
  }
  const char *tail = U("  right ┅", "  right .");
  if (used + text_width(tail) <= width) put(y, x + used, width - used, st_dim(), "%s", tail);
}

/* Under the charts: collisions per particle at the oldest point shown,
   the middle one and now (the charts are one point a frame, so the
   scale follows the speed). */
static void draw_time_axis(const wt_state *w, int y, rect c, int sx) {
  int dw = c.w * sx, shown = w->ring.count < dw ? w->ring.count : dw;
  if (shown < 1) return;
  char row[512];
  int width = c.w < (int)sizeof row - 1 ? c.w : (int)sizeof row - 1;
  memset(row, ' ', (size_t)width);
  row[width] = '\0';
  char now[48];
  int n = snprintf(now, sizeof now, "%.0f coll/part", ser_get(&w->ring, 0)->cpp);
  if (n >= width) return;
  memcpy(row + width - n, now, (size_t)n);
  int limit = width - n - 2;                   /* labels must end before it */
  int at_k[2] = {shown / 2, shown - 1};        /* the middle, then the oldest */
  for (int i = 0; i < 2; i++) {
    int k = at_k[i];
    if (k <= 0 || (i == 1 && k == at_k[0])) continue;
    char label[24];
    int m = snprintf(label, sizeof label, "%.0f", ser_get(&w->ring, k)->cpp);
    int at = (dw - 1 - k) / sx - (i == 0 ? m / 2 : 0);
    if (at < 0 || at + m > limit) continue;
    memcpy(row + at, label, (size_t)m);
    limit = at - 2;
  }
  put(y, c.x, c.w, st_dim(), "%s", row);
}

static void draw_populations(const wt_state *w, rect r) {
  if (r.h < 2 || dm_ncompartments(w->sim) != 2) return;
  pop_legend(w, r.y, r.x, r.w);
  rect c = {r.y + 1, r.x + AXIS_W, r.h - 1, r.w - AXIS_W};
  int first, last;
  pop_series(w, &first, &last);
  if (cv_resize(&chart_cv, c.w, c.h, dr_caps.utf8, pop_colour(last, 1) + 1) != 0) return;
  int lo, hi;
  pop_range(w, c.w * chart_cv.sx, &lo, &hi);
  put(c.y, r.x, AXIS_W, st_dim(), "%3d", hi);
  if (c.h > 1) put(c.y + c.h - 1, r.x, AXIS_W, st_dim(), "%3d", lo);
  plot_populations(w, &chart_cv, lo, hi);
  pop_blit(&chart_cv, c.y, c.x);
}

/* ** The histogram of ε ************************************************ */

/* Spread the exact bins (one per n_left) over the columns: each column
   the mean of the bins that fall in it, so no column is favoured. */
static double column_heights(const ser_hist *h, double *col, int width) {
  int *nvals = calloc((size_t)width, sizeof *nvals);
  if (nvals == NULL) return 0;
  for (int c = 0; c < width; c++) col[c] = 0;
  for (long nl = 0; nl <= h->n; nl++) {
    double eps = dm_asymmetry_of(h->n, nl);
    int c = (int)floor((eps + 0.5) * width);
    if (c >= width) c = width - 1;
    col[c] += (double)h->bins[nl];
    nvals[c]++;
  }
  double top = 0;
  for (int c = 0; c < width; c++) {
    if (nvals[c] > 0) col[c] /= nvals[c];
    if (col[c] > top) top = col[c];
  }
  free(nvals);
  return top;
}

/* The bars; returns the tallest column's height (in samples). */
static double draw_hist_bars(const wt_state *w, rect c) {
  static const wchar_t blocks[9] = {L' ', 0x2581, 0x2582, 0x2583, 0x2584, 0x2585, 0x2586, 0x2587, 0x2588};
  double *col = malloc((size_t)c.w * sizeof *col);
  if (col == NULL) return 0;
  double top = column_heights(&w->hist, col, c.w);
  for (int x = 0; x < c.w && top > 0; x++) {
    int units = (int)lround(col[x] / top * c.h * 8);
    for (int row = 0; row < c.h; row++) {
      int level = units - 8 * row;            /* row 0 is the bottom one */
      if (level <= 0) break;
      wchar_t ch = dr_caps.utf8 ? blocks[level > 8 ? 8 : level] : (level >= 4 ? glyph_of(G_BLOCK) : L'_');
      cell(c.y + c.h - 1 - row, c.x + x, ch, st_bold());
    }
  }
  free(col);
  return top;
}

/* The y scale, left of the bars: the tallest column's share of the
   samples (a column is the mean over the values of N_left it holds, so
   the share is that of one value of N_left), and 0 at the bottom. */
static void hist_scale(const wt_state *w, rect c, double top, int x) {
  double share = 100 * top / (double)w->hist.samples;
  put(c.y, x, AXIS_W, st_dim(), share >= 9.95 ? "%3.0f%%" : "%3.1f%%", share);
  if (c.h > 1) put(c.y + c.h - 1, x, AXIS_W, st_dim(), "  0");
}

/* The longest caption that fits whole: a caption cut mid-word reads
   as nonsense from the back of a room. */
static void hist_caption(const wt_state *w, int y, int x, int width) {
  static const char *const forms[] = {
    "  %ld samples, one per collision per particle, since the last change",
    "  %ld samples, one per coll/part, since the last change",
    "  %ld samples since the last change",
    "  %ld samples",
  };
  char buf[128];
  for (size_t i = 0; i < sizeof forms / sizeof *forms; i++) {
    snprintf(buf, sizeof buf, forms[i], w->hist.samples);
    if (text_width(buf) <= width) {
      put(y, x, width, st_dim(), "%s", buf);
      return;
    }
  }
}

static void draw_hist(const wt_state *w, rect r, const ser_point *now) {
  if (r.h < 3 || dm_ncompartments(w->sim) != 2) return;
  int used = put(r.y, r.x, r.w, st_bold(), "histogram of %s", U("ε", "eps"));
  hist_caption(w, r.y, r.x + used, r.w - used);
  rect c = {r.y + 1, r.x + AXIS_W, r.h - 2, r.w - AXIS_W};
  if (w->hist.bins && w->hist.samples > 0) {
    double top = draw_hist_bars(w, c);
    if (top > 0) hist_scale(w, c, top, r.x);
  }
  int axis = r.y + r.h - 1;
  put(axis, c.x, 4, st_dim(), "%s", U("-½", "-.5"));
  put(axis, c.x + c.w / 2, 2, st_dim(), "0");
  put(axis, c.x + c.w - 3, 3, st_dim(), "%s", U(" +½", "+.5"));
  int at = (int)floor((now->eps[0] + 0.5) * c.w);
  if (at >= c.w) at = c.w - 1;
  if (at < 0) at = 0;
  cell(axis, c.x + at, glyph_of(G_MARKER), st_info());
}

/* ε(t), the populations with the time axis under them, the histogram:
   at 80 x 24 (11 rows) 4 + 3 + 1 + 3. */
void draw_charts(const wt_state *w, rect r, const ser_point *now) {
  int hist_h = r.h * 3 / 10 < 3 ? 3 : r.h * 3 / 10;
  int charts = r.h - hist_h - 1;
  int eps_h = (charts + 1) / 2, pop_h = charts - eps_h;
  draw_chart(w, (rect){r.y, r.x, eps_h, r.w});
  draw_populations(w, (rect){r.y + eps_h, r.x, pop_h, r.w});
  if (pop_h >= 2 && dm_ncompartments(w->sim) == 2)
    draw_time_axis(w, r.y + eps_h + pop_h, (rect){0, r.x + AXIS_W, 1, r.w - AXIS_W}, dr_caps.utf8 ? 2 : 1);
  draw_hist(w, (rect){r.y + charts + 1, r.x, hist_h, r.w}, now);
}
