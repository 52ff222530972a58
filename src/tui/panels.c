/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** panels.c — the side panel, beside the box: each compartment's grains
** by species (bars of their share) and temperature, the geometry (α, the
** opening, the walls' speed), and the charts — ε(t), the populations
** N(t) over the same time axis, and the histogram of ε since the last
** change.
*/
#include <math.h>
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
  char nb[16], tb[16];
  put(y, x, bw, st_bold(), "%-5s n=%-4ld T=%s", compartment_name(c, nc, nb), total, num(tb, sizeof tb, T));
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
  /* a law that depends on the impact speed says so, not its alpha of 1 */
  int speed_laws = 0;
  for (int i = 0; i < ns; i++)
    for (int j = 0; j < ns; j++) speed_laws |= dm_restitution_law(s, i, j).kind != DM_LAW_CONSTANT;
  int used = speed_laws ? put(y, x, width, plain, "%s", U("α(v)", "alpha(v)"))
                        : put(y, x, width, plain, uniform ? "%s=%.2f" : "%s=%.2f..", U("α", "alpha"), a);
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
  char vb[16];
  if (bottom.kind == DM_WALL_SAWTOOTH) put(y, x + used, width - used, st_dim(), "  v0=%s", num(vb, sizeof vb, bottom.v0));
  if (bottom.kind == DM_WALL_VIBRATING) {
    char fb[16];
    put(y, x + used, width - used, st_dim(), "  plate A=%s f=%s", num(vb, sizeof vb, bottom.amplitude),
        num(fb, sizeof fb, bottom.frequency));
  }
}

/* ** The time axis of the charts ****************************************
** Both charts span the whole run, from its first point to a round
** number of collisions per particle at or past now: the curve grows to
** the right and the scale steps out (by a third at most) when it reaches
** the end, so the labels stand still between steps and what happened at
** the start of the lesson stays on the screen. */

typedef struct {
  double start, end;           /* collisions per particle at the left and right edges */
  int dw;                      /* dot columns */
} tscale;

/* The smallest of 1, 1.5, 2, 3, 4, 5, 6, 8 x 10^k at least x (and 10). */
static double round_span(double x) {
  static const double steps[] = {1, 1.5, 2, 3, 4, 5, 6, 8};
  if (!(x > 10)) return 10;
  double p = pow(10, floor(log10(x)));
  for (size_t i = 0; i < sizeof steps / sizeof *steps; i++)
    if (steps[i] * p >= x) return steps[i] * p;
  return 10 * p;
}

static tscale time_scale(const ser_ring *r, int dw) {
  tscale t = {r->start, r->start + round_span(r->clock - r->start), dw};
  return t;
}

static int dot_x(const tscale *t, double clock) {
  int x = (int)lround((clock - t->start) / (t->end - t->start) * (t->dw - 1));
  return x < 0 ? 0 : x >= t->dw ? t->dw - 1 : x;
}

typedef enum { V_EPS, V_LEFT, V_RIGHT } series_kind;

static double bucket_value(const ser_bucket *b, series_kind kind, int s) {
  return kind == V_EPS ? b->eps[s] : kind == V_LEFT ? b->left[s] : b->right[s];
}

/* Each dot column's mean of the buckets that fall in it, weighted by
   their frames (so a column is the mean over its frames, however
   compressed), NAN where none does. */
static void column_means(const ser_ring *r, const tscale *t, series_kind kind, int s, double *col, double *weight) {
  for (int x = 0; x < t->dw; x++) col[x] = 0, weight[x] = 0;
  for (int k = 0; k < ser_nbuckets(r); k++) {
    const ser_bucket *b = ser_bucket_at(r, k);
    int x = dot_x(t, b->clock);
    col[x] += b->frames * bucket_value(b, kind, s);
    weight[x] += b->frames;
  }
  for (int x = 0; x < t->dw; x++) col[x] = weight[x] > 0 ? col[x] / weight[x] : NAN;
}

/* A series as a line through its columns (across the empty ones, while
   the run is shorter than the chart is wide), or dotted: every other
   column. */
static void plot_columns(cv_canvas *cv, const double *col, int dw, int dotted, int colour,
                         int (*row_of)(double v, const void *ctx), const void *ctx) {
  int prev_x = -1, prev_row = 0;
  for (int x = 0; x < dw; x++) {
    if (isnan(col[x])) continue;
    int row = row_of(col[x], ctx);
    if (dotted) {
      if (x % 2 == 0) cv_dot(cv, x, row, colour);
    } else if (prev_x >= 0) {
      cv_line(cv, prev_x, prev_row, x, row, colour);
    } else {
      cv_dot(cv, x, row, colour);
    }
    prev_x = x, prev_row = row;
  }
}

/* Collisions per particle at the left edge, the middle and the right
   edge, under both charts. */
static void draw_time_axis(const tscale *t, int y, int x, int width) {
  if (width < 12) return;
  char end[48], first[24], mid[24];
  int n = snprintf(end, sizeof end, "%.0f coll/part", t->end);
  int m = snprintf(first, sizeof first, "%.0f", t->start);
  int k = snprintf(mid, sizeof mid, "%.0f", (t->start + t->end) / 2);
  if (n + m + 1 > width) return;
  put(y, x, m, st_dim(), "%s", first);
  put(y, x + width - n, n, st_dim(), "%s", end);
  int at = width / 2 - k / 2;
  if (at > m + 1 && at + k + 1 < width - n) put(y, x + at, k, st_dim(), "%s", mid);
}

/* ** The markers of changes *********************************************
** A change (a burst of them) is a column of the marker's colour through
** both charts, full height, readable from the back of the room, with
** what it did written at its top. */

/* The column of each marker in the cells of a chart at (y, x), where
   the curves leave the cell free (the guide of ε = 0 gives way). */
static void marker_columns(const wt_state *w, const cv_canvas *cv, const tscale *t, int y, int x, int guide) {
  for (int i = 0; i < w->ring.nmarks; i++) {
    int cx = dot_x(t, w->ring.mark[i].clock) / cv->sx;
    for (int cy = 0; cy < cv->h; cy++)
      if (cv_mask(cv, cx, cy) == 0 || cv_colour(cv, cx, cy) == guide) cell(y + cy, x + cx, glyph_of(G_VLINE), st_mark());
  }
}

/* The curves' cells a label of lw columns at (row, at) would hide. */
static int covered(const cv_canvas *cv, int row, int at, int lw, int guide) {
  int n = 0;
  for (int x = at; x < at + lw && x < cv->w; x++) n += cv_mask(cv, x, row) != 0 && cv_colour(cv, x, row) != guide;
  return n;
}

/* The columns from `at` on that hold no other marker's column: a label
   must not hide a change. */
static int clear_run(const wt_state *w, const tscale *t, int sx, int self, int at, int lw) {
  int run = lw;
  for (int i = 0; i < w->ring.nmarks; i++) {
    int cx = dot_x(t, w->ring.mark[i].clock) / sx;
    if (i != self && cx >= at && cx - at < run) run = cx - at;
  }
  return run;
}

/* Where marker i's label goes: right of its column, else left of it,
   else right and cut short to the next column (3 columns at least);
   -1 if nowhere.  *lw is cut to what is shown. */
static int label_at(const wt_state *w, const tscale *t, int sx, int width, int i, int *lw) {
  int cx = dot_x(t, w->ring.mark[i].clock) / sx;
  int right = cx + 1 + *lw <= width ? clear_run(w, t, sx, i, cx + 1, *lw) : 0;
  if (right == *lw) return cx + 1;
  if (cx - *lw >= 0 && clear_run(w, t, sx, i, cx - *lw, *lw) == *lw) return cx - *lw;
  int room = clear_run(w, t, sx, i, cx + 1, width - cx - 1);
  if (room < 3) return -1;
  *lw = room < *lw ? room - 1 : *lw;
  return cx + 1;
}

/* The labels on the chart's top or bottom row (or its second, from five
   rows), whichever hides less of the curves (a split puts ε near ±¼,
   under one of them); a label that would cover the one before it on
   every row is left out (its column stays). */
static void marker_labels(const wt_state *w, const cv_canvas *cv, const tscale *t, rect c, int guide) {
  int rows[3] = {0, c.h - 1, 1}, nrows = c.h >= 5 ? 3 : c.h >= 2 ? 2 : 1, free_from[3] = {0, 0, 0};
  for (int i = 0; i < w->ring.nmarks; i++) {
    char buf[2 * SER_LABEL];
    const char *label = shown(w->ring.mark[i].label, buf, sizeof buf);
    int lw = text_width(label), at = label_at(w, t, cv->sx, c.w, i, &lw), best = -1;
    if (at < 0) continue;
    for (int r = 0; r < nrows; r++)
      if (at >= free_from[r] && (best < 0 || covered(cv, rows[r], at, lw, guide) < covered(cv, rows[best], at, lw, guide)))
        best = r;
    if (best < 0) continue;
    put(c.y + rows[best], c.x + at, lw, st_mark(), "%s", label);
    free_from[best] = at + lw + 1;
  }
}

/* ** The strip chart of ε(t) ******************************************* */

static int eps_row(double eps, int dh) {
  int r = (int)lround((0.5 - eps) * (dh - 1));
  return r < 0 ? 0 : r >= dh ? dh - 1 : r;
}

static int eps_row_of(double v, const void *ctx) { return eps_row(v, *(const int *)ctx); }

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

static void plot_series(const wt_state *w, cv_canvas *cv, const tscale *t, int ns, double *col, double *weight) {
  int dh = cv->h * cv->sy, guide = ns + 1;
  for (int x = 0; x < t->dw; x += 2) cv_dot(cv, x, eps_row(0, dh), guide);
  for (int s = ns > 1 ? ns : 0; s >= 0; s--) {   /* the total last: it wins the cell */
    column_means(&w->ring, t, V_EPS, s, col, weight);
    plot_columns(cv, col, t->dw, 0, s, eps_row_of, &dh);
  }
}

static void draw_chart(const wt_state *w, rect r, const tscale *t, double *col, double *weight) {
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
  plot_series(w, &chart_cv, t, ns, col, weight);
  blit(&chart_cv, c.y, c.x, st_bold(), L'*', ns + 1);
  marker_columns(w, &chart_cv, t, c.y, c.x, ns + 1);
  marker_labels(w, &chart_cv, t, c, ns + 1);
}

/* ** The populations over time *****************************************
** On a scale from 0 to the most grains a series had: two equal sides are
** two flat lines together at the middle, and a split parts them. */

/* Canvas colours of the populations chart: for series s (0: all grains,
   1 + k: species k), 1 + 2 s its left compartment, 2 + 2 s its right. */
static int pop_colour(int s, int right) { return 1 + 2 * s + right; }

/* The series shown: all grains, or each species (n). */
static void pop_series(const wt_state *w, int *first, int *last) {
  int ns = dm_nspecies(w->sim);
  if (ns > WT_MAXSPECIES) ns = WT_MAXSPECIES;
  *first = *last = 0;
  if (w->by_species && ns > 1) *first = 1, *last = ns;
}

/* The most grains of a series shown (both sides together), over the
   run and now: the top of the scale. */
static int pop_top(const wt_state *w, const ser_point *now) {
  int first, last;
  pop_series(w, &first, &last);
  double top = 1;
  for (int s = first; s <= last; s++) {
    top = fmax(top, now->left[s] + now->right[s]);
    for (int k = 0; k < ser_nbuckets(&w->ring); k++) {
      const ser_bucket *b = ser_bucket_at(&w->ring, k);
      top = fmax(top, b->left[s] + b->right[s]);
    }
  }
  return (int)ceil(top - 1e-6);
}

typedef struct {
  int top, dh;
} pop_scale;

static int pop_row_of(double v, const void *ctx) {
  const pop_scale *p = ctx;
  int r = (int)lround((p->top - v) / p->top * (p->dh - 1));
  return r < 0 ? 0 : r >= p->dh ? p->dh - 1 : r;
}

/* Each compartment's line, the right one dotted when it shares its
   colour with the left (by species): told apart without a colour. */
static void plot_populations(const wt_state *w, cv_canvas *cv, const tscale *t, int top, double *col, double *weight) {
  int first, last;
  pop_scale ps = {top, cv->h * cv->sy};
  pop_series(w, &first, &last);
  for (int s = last; s >= first; s--)
    for (int right = 1; right >= 0; right--) {
      column_means(&w->ring, t, right ? V_RIGHT : V_LEFT, s, col, weight);
      plot_columns(cv, col, t->dw, right && s > 0, pop_colour(s, right), pop_row_of, &ps);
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

static void draw_populations(const wt_state *w, rect r, const tscale *t, const ser_point *now, double *col,
                             double *weight) {
  if (r.h < 2 || dm_ncompartments(w->sim) != 2) return;
  pop_legend(w, r.y, r.x, r.w);
  rect c = {r.y + 1, r.x + AXIS_W, r.h - 1, r.w - AXIS_W};
  int first, last;
  pop_series(w, &first, &last);
  if (cv_resize(&chart_cv, c.w, c.h, dr_caps.utf8, pop_colour(last, 1) + 1) != 0) return;
  int top = pop_top(w, now);
  put(c.y, r.x, AXIS_W, st_dim(), "%3d", top);
  if (c.h > 1) put(c.y + c.h - 1, r.x, AXIS_W, st_dim(), "  0");
  plot_populations(w, &chart_cv, t, top, col, weight);
  pop_blit(&chart_cv, c.y, c.x);
  marker_columns(w, &chart_cv, t, c.y, c.x, -1);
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
  int sx = dr_caps.utf8 ? 2 : 1, dw = (r.w - AXIS_W) * sx;
  double *col = dw > 0 ? malloc(2 * (size_t)dw * sizeof *col) : NULL;
  if (col != NULL) {
    tscale t = w->ring.pushed > 0 ? time_scale(&w->ring, dw) : (tscale){0, 10, dw};
    draw_chart(w, (rect){r.y, r.x, eps_h, r.w}, &t, col, col + dw);
    draw_populations(w, (rect){r.y + eps_h, r.x, pop_h, r.w}, &t, now, col, col + dw);
    if (pop_h >= 2 && dm_ncompartments(w->sim) == 2 && w->ring.pushed > 0)
      draw_time_axis(&t, r.y + eps_h + pop_h, r.x + AXIS_W, r.w - AXIS_W);
  }
  free(col);
  draw_hist(w, (rect){r.y + charts + 1, r.x, hist_h, r.w}, now);
}
