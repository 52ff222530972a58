/*
** draw.c — the screen.
**
**   title bar                                            seed, state
**   the scenario's line for the class (its caption), if it has one
**   ┌──────────────┐  left  n=… T=…   right  n=… T=…
**   │ the box:     │  heavy  97 ████   heavy 103 █████
**   │ grains,      │  α=0.90  opening: open (y0=0.40 L)
**   │ separator,   │  what the picture shows (dots, grains, density)
**   │ walls        │  ε(t) strip chart
**   │              │  histogram of ε
**   └──────────────┘
**   message pane (script output, errors, what keys did)
**   the latest message
**   status line: N=…  ε=…  ε_i  coll/part  t  coll/s  speed
**   key bar
**
** Everything is drawn afresh each frame into curses' buffer and sent with
** one refresh, so the terminal only receives what changed.  UTF-8
** terminals get braille dots, block bars and box lines; the others ASCII.
** Colours come from pairs; without colours (or with NO_COLOR) species
** are told apart by bold and plain.
*/
#define _XOPEN_SOURCE 700               /* wcwidth */
#include <ctype.h>
#include <curses.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>
#include "tui.h"

#define MIN_W 80
#define MIN_H 24
#define SIDE_MIN 44                      /* the side panel's least width */
#define NCOLOURS 6                       /* species colours, then they repeat */

typedef struct {
  attr_t a;
  short pair;
} style;

enum { P_SPECIES = 1, P_TITLE = P_SPECIES + NCOLOURS, P_LABEL, P_ERROR, P_INFO, P_DIM, P_NPAIRS };

static wt_caps caps;
static cv_canvas box_cv, chart_cv;
static gr_grid box_grid;
static double last_loading;

/* ** Styles ************************************************************* */

void dr_init(const wt_caps *c) {
  caps = *c;
  if (!caps.colour) return;
  static const short basic[NCOLOURS] = {COLOR_YELLOW, COLOR_CYAN, COLOR_MAGENTA, COLOR_GREEN,
                                        COLOR_RED, COLOR_BLUE};
  /* On 256 colours: orange and blue first, told apart by most eyes. */
  static const short rich[NCOLOURS] = {208, 39, 170, 76, 160, 111};
  short bg = caps.default_bg ? -1 : COLOR_BLACK;
  for (int k = 0; k < NCOLOURS; k++)
    init_pair((short)(P_SPECIES + k), caps.colours256 ? rich[k] : basic[k], bg);
  init_pair(P_TITLE, COLOR_BLACK, COLOR_CYAN);
  init_pair(P_LABEL, COLOR_BLACK, COLOR_CYAN);
  init_pair(P_ERROR, COLOR_RED, bg);
  init_pair(P_INFO, COLOR_GREEN, bg);
  init_pair(P_DIM, 244, bg);                /* used with 256 colours only */
}

static style mk(attr_t a, short pair) {
  style s = {a, pair};
  return s;
}

static const style plain = {A_NORMAL, 0};

static style st_title(void) { return caps.colour ? mk(A_NORMAL, P_TITLE) : mk(A_REVERSE, 0); }
static style st_label(void) { return caps.colour ? mk(A_NORMAL, P_LABEL) : mk(A_REVERSE, 0); }
static style st_key(void) { return mk(A_BOLD, 0); }
static style st_bold(void) { return mk(A_BOLD, 0); }
static style st_dim(void) { return caps.colours256 ? mk(A_NORMAL, P_DIM) : mk(A_DIM, 0); }
static style st_error(void) { return caps.colour ? mk(A_BOLD, P_ERROR) : mk(A_BOLD, 0); }
static style st_info(void) { return caps.colour ? mk(A_BOLD, P_INFO) : mk(A_BOLD, 0); }

static style st_species(int k) {
  if (caps.colour) return mk(A_NORMAL, (short)(P_SPECIES + k % NCOLOURS));
  return k % 2 == 0 ? mk(A_BOLD, 0) : plain;
}

static style st_kind(int kind) {
  return kind == MSG_ERROR ? st_error() : kind == MSG_INFO ? st_info() : plain;
}

/* The UTF-8 string, or its ASCII stand-in. */
static const char *U(const char *utf8, const char *ascii) { return caps.utf8 ? utf8 : ascii; }

/* ** Text *************************************************************** */

/* Put one cell: a wide character needs a cchar_t. */
static void cell(int y, int x, wchar_t ch, style s) {
  if (ch < 0x80) {
    mvaddch(y, x, (chtype)ch | s.a | COLOR_PAIR(s.pair));
    return;
  }
  wchar_t w[2] = {ch, L'\0'};
  cchar_t cc;
  setcchar(&cc, w, s.a, s.pair, NULL);
  mvadd_wch(y, x, &cc);
}

/* Put UTF-8 text at (y, x) in at most maxw columns; returns the columns
   used.  Without UTF-8 anything that is not ASCII shows as '?'. */
static int put_text(int y, int x, int maxw, style s, const char *text) {
  mbstate_t mb;
  memset(&mb, 0, sizeof mb);
  int used = 0;
  size_t len = strlen(text);
  while (len > 0 && used < maxw) {
    wchar_t wc;
    size_t n = caps.utf8 ? mbrtowc(&wc, text, len, &mb) : 1;
    if (!caps.utf8) wc = (unsigned char)*text < 0x80 ? (wchar_t)*text : L'?';
    if (wc == L'\t') wc = L' ';
    if (n == (size_t)-1 || n == (size_t)-2 || n == 0) {
      wc = L'?';
      n = 1;
      memset(&mb, 0, sizeof mb);
    }
    int cw = wcwidth(wc);
    if (cw < 0) wc = L'?', cw = 1;
    if (used + cw > maxw) break;
    if (cw > 0) cell(y, x + used, wc, s);
    used += cw;
    text += n;
    len -= n;
  }
  return used;
}

static int put(int y, int x, int maxw, style s, const char *fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return put_text(y, x, maxw, s, buf);
}

/* Columns the UTF-8 text takes. */
static int text_width(const char *text) {
  if (!caps.utf8) return (int)strlen(text);
  int w = 0;
  for (const unsigned char *p = (const unsigned char *)text; *p; p++)
    if ((*p & 0xc0) != 0x80) w++;
  return w;
}

static void fill(int y, int x, int w, style s) {
  for (int i = 0; i < w; i++) cell(y, x + i, L' ', s);
}

/* ** Layout ************************************************************* */

typedef struct {
  int y, x, h, w;
} rect;

static int keybar_rows(const wt_state *w);

typedef struct {
  int caption;               /* the caption's row, -1: none */
  rect box;                  /* the picture inside its walls */
  rect side;                 /* compartments, geometry, chart, histogram */
  rect pane;                 /* message history */
  int latest, status, keys;  /* rows (keys: the first of the key bar's) */
} layout;

static layout make_layout(const wt_state *w) {
  layout l;
  int H = LINES, W = COLS;
  int pane = H >= 34 ? 5 : H >= 28 ? 3 : 2;
  int kr = keybar_rows(w);
  l.keys = H - kr;
  l.status = H - kr - 1;
  l.latest = H - kr - 2;
  l.pane = (rect){l.latest - pane, 0, pane, W};
  l.caption = w->sim && w->caption[0] ? 1 : -1;
  int top = l.caption > 0 ? 2 : 1;
  int main_h = l.pane.y - top;         /* rows top .. pane.y - 1 */
  double width = 1, height = 1;
  if (w->sim) dm_box(w->sim, &width, &height);
  double aspect = height / width;
  /* Braille dots (2 x 4 a cell) and ASCII cells (1 x 2 in shape) are
     both square when a cell is twice as tall as it is wide. */
  int max_w = W - 3 - SIDE_MIN;
  int pw = (int)floor((main_h - 2) * 2 / aspect);
  if (pw > max_w) pw = max_w;
  if (pw < 4) pw = 4;
  int ph = (int)lround(aspect * pw / 2);
  if (ph < 2) ph = 2;
  if (ph > main_h - 2) ph = main_h - 2;
  l.box = (rect){top + 1, 1, ph, pw};
  l.side = (rect){top, pw + 3, main_h, W - pw - 3};
  return l;
}

/* ** The box ************************************************************ */

static const wchar_t ascii_glyph[] = L"@o+x%*";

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

/* The cells of a canvas at (y, x); colour 0 is `zero`, colour k + 1 is
   species k (or the chart's series), `last` the guides. */
static void blit(const cv_canvas *cv, int y, int x, style zero, wchar_t zero_glyph, int last) {
  for (int cy = 0; cy < cv->h; cy++)
    for (int cx = 0; cx < cv->w; cx++) {
      unsigned mask = cv_mask(cv, cx, cy);
      if (mask == 0) continue;
      int c = cv_colour(cv, cx, cy);
      style s = c == 0 ? zero : c == last ? st_dim() : st_species(c - 1);
      wchar_t ch;
      if (cv->sx == 2) ch = (wchar_t)(0x2800 + mask);
      else ch = c == 0 ? zero_glyph : c == last ? L'.' : ascii_glyph[(c - 1) % NCOLOURS];
      cell(y + cy, x + cx, ch, s);
    }
}

/* A saw-tooth wall rises (the floor) or falls (the ceiling) through the
   four dot rows of its cell, then jumps back: the wall's motion, slowed
   down so that the eye can follow it. */
static wchar_t wall_glyph(dm_wall wl, int floor_side, long phase) {
  static const wchar_t rows[4] = {0x2809, 0x2812, 0x2824, 0x28c0};  /* dot row 0 .. 3 */
  if (wl.kind == DM_WALL_PERIODIC) return caps.utf8 ? L'┄' : L'.';
  if (wl.kind != DM_WALL_SAWTOOTH) return caps.utf8 ? L'─' : L'-';
  int p = wl.v0 > 0 ? (int)(phase % 4) : 0;
  if (!caps.utf8) return (floor_side ? L"_-~^" : L"^~-_")[p];
  return rows[floor_side ? 3 - p : p];
}

static void draw_walls(const wt_state *w, rect b) {
  dm_wall side[DM_NSIDES];
  for (int k = 0; k < DM_NSIDES; k++) side[k] = dm_wall_get(w->sim, k);
  style ws = st_bold();
  wchar_t top = wall_glyph(side[DM_TOP], 0, w->wall_phase);
  wchar_t bottom = wall_glyph(side[DM_BOTTOM], 1, w->wall_phase);
  for (int x = 0; x < b.w; x++) {
    cell(b.y - 1, b.x + x, top, ws);
    cell(b.y + b.h, b.x + x, bottom, ws);
  }
  for (int y = 0; y < b.h; y++) {
    wchar_t l = side[DM_LEFT].kind == DM_WALL_PERIODIC ? (caps.utf8 ? L'┆' : L':') : (caps.utf8 ? L'│' : L'|');
    cell(b.y + y, b.x - 1, l, ws);
    cell(b.y + y, b.x + b.w, l, ws);
  }
  cell(b.y - 1, b.x - 1, caps.utf8 ? L'┌' : L'+', ws);
  cell(b.y - 1, b.x + b.w, caps.utf8 ? L'┐' : L'+', ws);
  cell(b.y + b.h, b.x - 1, caps.utf8 ? L'└' : L'+', ws);
  cell(b.y + b.h, b.x + b.w, caps.utf8 ? L'┘' : L'+', ws);
}

static void draw_dots(const wt_state *w, rect b) {
  double width, height;
  dm_box(w->sim, &width, &height);
  if (cv_resize(&box_cv, b.w, b.h, caps.utf8, 1 + NCOLOURS) != 0) return;
  plot_separators(w, &box_cv, width, height);
  plot_grains(w, &box_cv, width, height);
  blit(&box_cv, b.y, b.x, st_bold(), caps.utf8 ? L'│' : L'|', -1);
}

/* A large grain: a disc per species with UTF-8; in ASCII the species'
   initial in capitals (H, L), when no other species shares it. */
static wchar_t grain_glyph(const dm_sim *s, int k) {
  static const wchar_t discs[NCOLOURS] = {L'●', L'○', L'◆', L'◇', L'■', L'□'};
  if (caps.utf8) return discs[k % NCOLOURS];
  int ns = dm_nspecies(s);
  unsigned char c = (unsigned char)toupper((unsigned char)dm_species_get(s, k)->name[0]);
  if (!isalnum(c)) return ascii_glyph[k % NCOLOURS];
  for (int j = 0; j < ns; j++)
    if (j != k && toupper((unsigned char)dm_species_get(s, j)->name[0]) == c) return ascii_glyph[k % NCOLOURS];
  return (wchar_t)c;
}

static void draw_wall_cells(const gr_grid *g, rect b) {
  for (int cy = 0; cy < g->h; cy++)
    for (int cx = 0; cx < g->w; cx++)
      if (g->wall[(size_t)cy * (size_t)g->w + (size_t)cx]) cell(b.y + cy, b.x + cx, caps.utf8 ? L'│' : L'|', st_bold());
}

/* One character a grain, in its species' colour: readable from the back
   of a room.  Two in a cell show the heavier, the one that gathers. */
static void draw_large(const wt_state *w, rect b) {
  if (gr_fill(&box_grid, w->sim, b.w, b.h, 0) != 0) return;
  draw_wall_cells(&box_grid, b);
  for (int cy = 0; cy < b.h; cy++)
    for (int cx = 0; cx < b.w; cx++) {
      int k = gr_heaviest(&box_grid, w->sim, cx, cy);
      if (k >= 0) cell(b.y + cy, b.x + cx, grain_glyph(w->sim, k), st_species(k));
    }
}

/* The shades of the density picture: the lower bound of each, as a
   multiple of the box's mean packing (geometric, so the dense side and
   the dilute one are as many shades from the mean). */
static const double shade_from[4] = {0.5, 0.8, 1.25, 2.0};

static int shade_level(double packing, double mean) {
  int level = 0;
  while (level < 4 && mean > 0 && packing >= shade_from[level] * mean) level++;
  return level;
}

static wchar_t shade_glyph(int level) {
  return (caps.utf8 ? L" ░▒▓█" : L" .:*#")[level];
}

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

static void draw_box(const wt_state *w, rect b) {
  if (w->view == WT_GRAINS) draw_large(w, b);
  else if (w->view == WT_DENSITY) draw_density(w, b);
  else draw_dots(w, b);
  draw_walls(w, b);
}

/* Without a choice (v), the picture the class reads best at this size:
   one character a grain while the box has two cells a grain or more (few
   cells then hold two), else the density, which shows the dense side
   however many grains there are. */
static int default_view(const wt_state *w, rect b) {
  return dm_count(w->sim) * 2 <= (long)b.w * b.h ? WT_GRAINS : WT_DENSITY;
}

/* ** The compartments *************************************************** */

/* A bar of frac x width columns, in eighths with UTF-8. */
static void bar(int y, int x, int width, double frac, style s) {
  static const wchar_t eighths[8] = {L' ', 0x258f, 0x258e, 0x258d, 0x258c, 0x258b, 0x258a, 0x2589};
  if (frac < 0) frac = 0;
  if (frac > 1) frac = 1;
  int units = (int)lround(frac * width * (caps.utf8 ? 8 : 1));
  int full = caps.utf8 ? units / 8 : units;
  for (int i = 0; i < full; i++) cell(y, x + i, caps.utf8 ? 0x2588 : L'#', s);
  if (caps.utf8 && units % 8 && full < width) cell(y, x + full, eighths[units % 8], s);
}

static const char *compartment_name(int c, int n, char buf[16]) {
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
    if (bw_left > 0) bar(y + 1 + k, x + used, bw_left, sp->count > 0 ? (double)n / (double)sp->count : 0,
                         st_species(k));
  }
}

/* Returns the rows used. */
static int draw_compartments(const wt_state *w, rect r) {
  const dm_sim *s = w->sim;
  int ns = dm_nspecies(s), nc = dm_ncompartments(s);
  if (ns > WT_MAXSPECIES) ns = WT_MAXSPECIES;
  long *counts = malloc((size_t)nc * (size_t)dm_nspecies(s) * sizeof *counts);
  if (counts == NULL) return 0;
  dm_counts(s, counts);
  int per_row = r.w / 21;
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

static void draw_geometry(const wt_state *w, int y, int x, int width) {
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

/* What the picture shows, on a row of the side panel. */
static void draw_legend(const wt_state *w, int y, int x, int width) {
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
    const char *tail = ": one a cell, two: the heavier";
    if (used + text_width(tail) <= width) put(y, x + used, width - used, st_dim(), "%s", tail);
    return;
  }
  char buf[160];
  int n = snprintf(buf, sizeof buf, "packing");
  for (int i = 0; i < 4; i++) {
    wchar_t g[2] = {shade_glyph(i + 1), L'\0'};
    char glyph[8];
    if (wcstombs(glyph, g, sizeof glyph) == (size_t)-1) snprintf(glyph, sizeof glyph, "#");
    n += snprintf(buf + n, sizeof buf - (size_t)n, " %s%.2g%%", glyph, 100 * shade_from[i] * box_grid.mean);
  }
  used = put(y, x, width, plain, "%s", buf);
  /* each compartment's own packing, if it fits whole */
  char comp[96] = "";
  int m = 0;
  for (int c = 0; c < box_grid.ncomp && m < (int)sizeof comp - 24; c++) {
    char nb[16];
    m += snprintf(comp + m, sizeof comp - (size_t)m, "  %s %.2g%%", compartment_name(c, box_grid.ncomp, nb),
                  100 * box_grid.comp_mean[c]);
  }
  if (used + text_width(comp) <= width) put(y, x + used, width - used, st_dim(), "%s", comp);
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
    char glyph[2] = {(char)ascii_glyph[k % NCOLOURS], '\0'};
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
  rect c = {r.y + 1, r.x + 4, r.h - 1, r.w - 4};
  if (dm_ncompartments(w->sim) != 2) {
    put(c.y, c.x, c.w, st_dim(), "(%s needs exactly two compartments)", U("ε", "eps"));
    return;
  }
  put(c.y, r.x, 4, st_dim(), "%s", U("+½", "+.5"));
  put(c.y + c.h / 2, r.x, 4, st_dim(), " 0");
  put(c.y + c.h - 1, r.x, 4, st_dim(), "%s", U("-½", "-.5"));
  if (cv_resize(&chart_cv, c.w, c.h, caps.utf8, ns + 2) != 0) return;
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
      wchar_t ch = s > 0 ? (right ? L'.' : ascii_glyph[(s - 1) % NCOLOURS]) : (right ? L'o' : L'*');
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
    char glyph[2] = {(char)ascii_glyph[(s - 1) % NCOLOURS], '\0'};
    used += put(y, x + used, width - used, st_species(s - 1), " %s %s", U("━", glyph),
                dm_species_get(w->sim, s - 1)->name);
  }
  const char *tail = caps.utf8 ? "  right ┅" : "  right .";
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
  rect c = {r.y + 1, r.x + 4, r.h - 1, r.w - 4};
  int first, last;
  pop_series(w, &first, &last);
  if (cv_resize(&chart_cv, c.w, c.h, caps.utf8, pop_colour(last, 1) + 1) != 0) return;
  int lo, hi;
  pop_range(w, c.w * chart_cv.sx, &lo, &hi);
  put(c.y, r.x, 4, st_dim(), "%3d", hi);
  if (c.h > 1) put(c.y + c.h - 1, r.x, 4, st_dim(), "%3d", lo);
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
    double eps = (double)(h->n - 2 * nl) / (2.0 * (double)h->n);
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
      wchar_t ch = caps.utf8 ? blocks[level > 8 ? 8 : level] : (level >= 4 ? L'#' : L'_');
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
  put(c.y, x, 4, st_dim(), share >= 9.95 ? "%3.0f%%" : "%3.1f%%", share);
  if (c.h > 1) put(c.y + c.h - 1, x, 4, st_dim(), "  0");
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
  rect c = {r.y + 1, r.x + 4, r.h - 2, r.w - 4};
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
  cell(axis, c.x + at, caps.utf8 ? L'▲' : L'^', st_info());
}

/* ** The status line **************************************************** */

typedef struct {
  char text[96];
  int prio;                      /* dropped first: the highest */
  int tight;                     /* one space before it, not two */
  style s;
} field;

static void human(char *buf, size_t n, double x) {
  if (x >= 1e9) snprintf(buf, n, "%.2fG", x / 1e9);
  else if (x >= 1e6) snprintf(buf, n, "%.2fM", x / 1e6);
  else if (x >= 1e3) snprintf(buf, n, "%.1fk", x / 1e3);
  else snprintf(buf, n, "%.0f", x);
}

static field *add_field(field *f, int *n, int prio, style s, const char *fmt, ...) {
  field *x = &f[(*n)++];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(x->text, sizeof x->text, fmt, ap);
  va_end(ap);
  x->prio = prio;
  x->tight = 0;
  x->s = s;
  return x;
}

/* The speed asked for, and what the computer gives when that is less:
   the class should not wait for a symmetry breaking the screen promised
   at 2000/s while it runs at 490/s.  Below LAG_SHOWN of the speed only,
   so that frame-to-frame jitter says nothing. */
#define LAG_SHOWN 0.85

static const char *per_second(char *buf, size_t len, double x) {
  snprintf(buf, len, x < 10 ? "%.2g" : "%.0f", x);
  return buf;
}

static void speed_field(const wt_state *w, const ser_point *p, field *f, int *n) {
  char buf[32];
  double got = p->n >= 2 && w->coll_rate > 0 && !w->paused ? 2 * w->coll_rate / (double)p->n : 0;
  if (w->speed == ADV_MAX) {
    if (got > 0) add_field(f, n, 3, plain, "speed max (%s/s)", per_second(buf, sizeof buf, got));
    else add_field(f, n, 3, plain, "speed max");
    return;
  }
  double asked = adv_speeds[w->speed];
  if (got > 0 && got < LAG_SHOWN * asked)        /* kept before coll/part: it matters more now */
    add_field(f, n, 1, st_error(), "speed %g/s (getting %s/s)", asked, per_second(buf, sizeof buf, got));
  else add_field(f, n, 3, plain, "speed %g/s", asked);
}

/* N, ε and the ε_i stay longest, then the pause, collisions per
   particle, the speed and the time; the rate goes first. */
static int status_fields(const wt_state *w, const ser_point *p, int has_eps, field *f) {
  int n = 0, ns = dm_nspecies(w->sim);
  add_field(f, &n, 0, st_bold(), "N=%ld", p->n);
  if (has_eps) {
    add_field(f, &n, 0, st_bold(), "%s=%+.3f", U("ε", "eps"), (double)p->eps[0]);
    for (int k = 0; ns > 1 && k < ns && k < WT_MAXSPECIES; k++)
      add_field(f, &n, 1, st_species(k), "%.6s %+.3f", dm_species_get(w->sim, k)->name,
                (double)p->eps[1 + k])->tight = 1;
  }
  if (w->paused) add_field(f, &n, 0, st_title(), "PAUSED");
  add_field(f, &n, 2, plain, p->cpp < 100 ? "coll/part=%.1f" : "coll/part=%.0f", p->cpp);
  speed_field(w, p, f, &n);
  add_field(f, &n, 3, plain, p->time < 1000 ? "t=%.1f" : p->time < 1e7 ? "t=%.0f" : "t=%.4g", p->time);
  char rate[32];
  human(rate, sizeof rate, w->paused ? 0 : w->coll_rate);
  add_field(f, &n, 4, st_dim(), "%s coll/s", rate);
  return n;
}

static void draw_status(const wt_state *w, int y, const ser_point *p, int has_eps) {
  field f[WT_MAXSPECIES + 8];
  int n = status_fields(w, p, has_eps, f);
  int drop = 5;
  for (; drop > 1; drop--) {
    int total = 0;
    for (int i = 0; i < n; i++)
      if (f[i].prio < drop) total += text_width(f[i].text) + (f[i].tight ? 1 : 2);
    if (total <= COLS + 2) break;
  }
  int x = 0;
  for (int i = 0; i < n && x < COLS; i++) {
    if (f[i].prio >= drop) continue;
    if (x > 0) x += f[i].tight ? 1 : 2;
    if (x < COLS) x += put(y, x, COLS - x, f[i].s, "%s", f[i].text);
  }
}

/* ** Messages *********************************************************** */

/* The bytes of text that fill at most `width` columns, ending at a space
   when there is one to end at: lines are wrapped, not cut mid-word. */
static size_t wrap_len(const char *text, int width) {
  size_t i = 0, at_space = 0;
  int cols = 0;
  while (text[i]) {
    if (((unsigned char)text[i] & 0xc0) != 0x80) {
      if (cols == width) break;
      cols++;
    }
    if (text[i] == ' ') at_space = i;
    i++;
  }
  while (((unsigned char)text[i] & 0xc0) == 0x80) i++;
  if (text[i] == '\0' || at_space == 0) return i;
  return at_space;
}

#define WRAP_MAX 8            /* rows one message may take in the pane */

/* The message's rows (a start and length each), the later ones indented. */
static int wrap_rows(const char *text, int width, const char **start, int *len) {
  int n = 0;
  while (*text && n < WRAP_MAX) {
    int w = n == 0 ? width : width - 2;
    if (w < 8) w = 8;
    size_t k = wrap_len(text, w);
    start[n] = text, len[n++] = (int)k;
    text += k;
    while (*text == ' ') text++;
  }
  return n;
}

static void to_ascii(const char *in, char *out, size_t len);

/* A message as the terminal can show it: ε spelt out without UTF-8. */
static const char *shown(const char *text, char *buf, size_t len) {
  if (caps.utf8) return text;
  to_ascii(text, buf, len);
  return buf;
}

static void draw_pane(const wt_state *w, rect r, int latest) {
  int skip = 0;                     /* the latest message has a row of its own */
  const msg_line *newest = msg_get(&w->log, 0);
  if (newest && newest->kind != MSG_OUTPUT && strcmp(newest->text, w->log.latest.text) == 0) skip = 1;
  int bottom = r.y + r.h - 1;
  for (int i = 0; bottom >= r.y; i++) {
    const msg_line *l = msg_get(&w->log, skip + i);
    if (l == NULL) break;
    const char *start[WRAP_MAX];
    int len[WRAP_MAX];
    char buf[2 * MSG_LEN];
    int n = wrap_rows(shown(l->text, buf, sizeof buf), COLS, start, len);
    style st = l->kind == MSG_OUTPUT ? plain : st_kind(l->kind);
    for (int j = n - 1; j >= 0 && bottom >= r.y; j--, bottom--)
      put(bottom, j ? 2 : 0, COLS, st, "%.*s", len[j], start[j]);
    if (n == 0) bottom--;
  }
  if (w->log.latest.text[0]) {
    int used = put(latest, 0, COLS, st_kind(w->log.latest.kind), "%s ", U("»", ">"));
    char buf[2 * MSG_LEN];
    const char *t = shown(w->log.latest.text, buf, sizeof buf);
    size_t k = wrap_len(t, COLS - used);
    if (t[k]) k = wrap_len(t, COLS - used - 1);        /* room for the ellipsis */
    used += put(latest, used, COLS - used, st_kind(w->log.latest.kind), "%.*s", (int)k, t);
    if (t[k]) put(latest, used, COLS - used, st_kind(w->log.latest.kind), "%s", U("…", "~"));
  }
}

/* ** The key bar ******************************************************** */

typedef struct {
  char key[8], label[24];
  int prio;
} barkey;

/* The view's keys from the table (keys.c), the scenario's before the
   last ones; without a sim, only those that act then. */
static int bar_keys(const wt_state *w, barkey *b) {
  int n = 0;
  for (int i = 0; i < keys_count; i++) {
    const wt_command *c = &keys_table[i];
    if (c->bar == NULL || (w->sim == NULL && !(c->flags & KEY_BAR_WITHOUT_SIM))) continue;
    if (w->sim && (c->flags & KEY_BAR_LAST) && !(i > 0 && (keys_table[i - 1].flags & KEY_BAR_LAST)))
      for (int k = 0; k < w->nkeys; k++) {
        b[n].key[0] = (char)w->keys[k].ch, b[n].key[1] = '\0';
        snprintf(b[n].label, sizeof b[n].label, "%s", w->keys[k].label);
        b[n++].prio = 1;
      }
    snprintf(b[n].key, sizeof b[n].key, "%s", c->bar);
    snprintf(b[n].label, sizeof b[n].label, "%s", keys_label(c, w));
    b[n++].prio = w->sim ? c->prio : 0;
  }
  return n;
}

static int entry_width(const barkey *b) { return (int)strlen(b->key) + text_width(b->label) + 2; }

/* Lay the entries of priority below `drop` out in rows of `width`, in
   order, a new row where the next does not fit; row[i] is entry i's (-1:
   dropped).  The number of rows used. */
static int pack(const barkey *b, int n, int drop, int width, int *row) {
  int r = 0, x = 0;
  for (int i = 0; i < n; i++) {
    row[i] = -1;
    if (b[i].prio >= drop) continue;
    int ew = entry_width(&b[i]);
    if (x > 0 && x + ew > width) r++, x = 0;
    row[i] = r;
    x += ew;
  }
  return x > 0 || r > 0 ? r + 1 : 1;
}

/* One row if every key fits in it, else two (80 columns need two for
   the lesson's keys); keys are dropped, least needed first, only when
   two rows are not enough. */
static int keybar_rows(const wt_state *w) {
  barkey b[WT_MAXKEYS + 16];
  int row[WT_MAXKEYS + 16];
  int n = bar_keys(w, b);
  return pack(b, n, 5, COLS, row) > 1 ? 2 : 1;
}

static void draw_keybar(const wt_state *w, int y) {
  barkey b[WT_MAXKEYS + 16];
  int row[WT_MAXKEYS + 16];
  int n = bar_keys(w, b), rows = keybar_rows(w), drop = 5;
  while (drop > 1 && pack(b, n, drop, COLS, row) > rows) drop--;
  pack(b, n, drop, COLS, row);
  for (int r = 0; r < rows; r++) {
    int x = 0;
    for (int i = 0; i < n && x < COLS; i++) {
      if (row[i] != r) continue;
      x += put(y + r, x, COLS - x, st_key(), "%s", b[i].key);
      x += put(y + r, x, COLS - x, st_label(), "%s ", b[i].label);
      if (x < COLS) x += put(y + r, x, COLS - x, plain, " ");
    }
    fill(y + r, x, COLS - x, st_label());
  }
}

/* ** Help *************************************************************** */

static void frame(int y0, int x0, int h, int w) {
  style s = st_bold();
  for (int x = 1; x < w - 1; x++) {
    cell(y0, x0 + x, caps.utf8 ? L'─' : L'-', s);
    cell(y0 + h - 1, x0 + x, caps.utf8 ? L'─' : L'-', s);
  }
  for (int y = 1; y < h - 1; y++) {
    cell(y0 + y, x0, caps.utf8 ? L'│' : L'|', s);
    cell(y0 + y, x0 + w - 1, caps.utf8 ? L'│' : L'|', s);
  }
  cell(y0, x0, caps.utf8 ? L'┌' : L'+', s);
  cell(y0, x0 + w - 1, caps.utf8 ? L'┐' : L'+', s);
  cell(y0 + h - 1, x0, caps.utf8 ? L'└' : L'+', s);
  cell(y0 + h - 1, x0 + w - 1, caps.utf8 ? L'┘' : L'+', s);
}

static void draw_help(const wt_state *w) {
  int nl = keys_count;
  int h = nl + w->nkeys + 7, wd = COLS - 8 < 76 ? COLS - 8 : 76;
  if (h > LINES - 2) h = LINES - 2;
  int y0 = (LINES - h) / 2, x0 = (COLS - wd) / 2;
  for (int y = 0; y < h; y++) fill(y0 + y, x0, wd, plain);
  frame(y0, x0, h, wd);
  put(y0, x0 + 2, wd - 4, st_title(), " demon watch: keys ");
  int y = y0 + 2;
  for (int i = 0; i < nl && y < y0 + h - 1; i++, y++) {
    put(y, x0 + 2, 7, st_key(), "%s", keys_table[i].name);
    put(y, x0 + 10, wd - 12, plain, "%s", keys_table[i].help);
  }
  if (w->nkeys > 0 && y < y0 + h - 1) put(y++, x0 + 2, wd - 4, st_bold(), "this scenario:");
  for (int i = 0; i < w->nkeys && y < y0 + h - 1; i++, y++) {
    put(y, x0 + 2, 7, st_key(), "%c", w->keys[i].ch);
    put(y, x0 + 10, wd - 12, plain, "%s", w->keys[i].help);
  }
  if (y < y0 + h - 1)
    put(++y, x0 + 2, wd - 4, st_dim(), "%s = (N - 2 N_left) / (2N): 0 when both sides hold as many grains",
        U("ε", "eps"));
}

/* ** Whole screens ****************************************************** */

static void draw_title(const wt_state *w) {
  fill(0, 0, COLS, st_title());
  int used = put(0, 1, COLS - 2, st_title(), "demon watch %s %s", U("·", "-"), w->title);
  char right[128] = "";
  if (cast_recording(w)) snprintf(right, sizeof right, "%s  ", U("● REC", "* REC"));
  if (w->sim && w->task) snprintf(right + strlen(right), sizeof right - strlen(right), "[%c running: %c stops]  ", w->task_key,
             w->task_key);
  if (w->sim && !w->paused && w->coll_rate > 0) {
    char rate[32];
    human(rate, sizeof rate, w->coll_rate);
    snprintf(right + strlen(right), sizeof right - strlen(right), "%s coll/s  ", rate);
  }
  if (w->sim && w->seed_known)
    snprintf(right + strlen(right), sizeof right - strlen(right), "seed %lu  ", w->seed);
  if (w->sim) strncat(right, w->paused ? "paused" : "running", sizeof right - strlen(right) - 1);
  int rw = (int)strlen(right);
  if (used + rw + 3 < COLS) put(0, COLS - rw - 1, rw, st_title(), "%s", right);
}

/* ASCII for the characters a caption is likely to hold (ε, ½, …): a
   line for the class in question marks would say nothing. */
static void to_ascii(const char *in, char *out, size_t len) {
  static const char *const map[][2] = {
    {"ε", "eps"}, {"α", "alpha"}, {"½", "1/2"}, {"¼", "1/4"}, {"±", "+-"}, {"→", "->"},
    {"…", "..."}, {"—", "-"}, {"–", "-"}, {"·", "-"}, {"×", "x"}, {"’", "'"}, {"≈", "~"},
  };
  size_t n = 0;
  while (*in && n + 6 < len) {
    if ((unsigned char)*in < 0x80) {
      out[n++] = *in++;
      continue;
    }
    size_t i = 0, nmap = sizeof map / sizeof *map;
    while (i < nmap && strncmp(in, map[i][0], strlen(map[i][0])) != 0) i++;
    if (i < nmap) {
      n += (size_t)snprintf(out + n, len - n, "%s", map[i][1]);
      in += strlen(map[i][0]);
    } else {
      out[n++] = '?';
      for (in++; ((unsigned char)*in & 0xc0) == 0x80; in++) continue;
    }
  }
  out[n] = '\0';
}

/* The scenario's line for the class, on a row of its own: whole if it
   fits, else cut at a word and ended with an ellipsis. */
static void draw_caption(const wt_state *w, int y) {
  char text[sizeof w->caption * 2];
  if (caps.utf8) snprintf(text, sizeof text, "%s", w->caption);
  else to_ascii(w->caption, text, sizeof text);
  for (char *p = text; *p; p++)
    if (*p == '\n' || *p == '\t' || *p == '\r') *p = ' ';
  int width = COLS - 1;
  size_t k = wrap_len(text, width);
  if (text[k]) k = wrap_len(text, width - 1);         /* room for the ellipsis */
  int used = put(y, 1, width, st_bold(), "%.*s", (int)k, text);
  if (text[k]) put(y, 1 + used, width - used, st_bold(), "%s", U("…", "~"));
}

int dr_too_small(void) { return COLS < MIN_W || LINES < MIN_H; }

/* Short lines: the terminal may be very narrow. */
static void draw_too_small(void) {
  put(LINES / 2 - 1, 0, COLS, st_bold(), "demon watch needs at least %dx%d", MIN_W, MIN_H);
  put(LINES / 2, 0, COLS, plain, "(this terminal is %dx%d)", COLS, LINES);
  put(LINES / 2 + 1, 0, COLS, plain, "paused until it grows; q quits");
}

static void draw_error(const wt_state *w, const layout *l) {
  put(2, 2, COLS - 4, st_error(), "The script could not give a simulation:");
  int y = 4, x = 2, width = COLS - 4;
  const char *s = w->error;
  while (*s && y < l->pane.y - 2) {          /* the message, wrapped */
    size_t n = strcspn(s, "\n");
    char line[1024];
    snprintf(line, sizeof line, "%.*s", (int)n, s);
    const char *p = line;
    do {
      int used = put_text(y++, x, width, plain, p);
      size_t skip = 0;
      for (int cols = 0; p[skip] && cols < used; skip++)
        if (((unsigned char)p[skip] & 0xc0) != 0x80) cols++;
      while (((unsigned char)p[skip] & 0xc0) == 0x80) skip++;
      p += skip;
    } while (*p && y < l->pane.y - 2);
    s += n;
    if (*s == '\n') s++;
  }
  put(l->pane.y - 1, 2, COLS - 4, st_bold(), "Edit the script and press r to run it again, or q to quit.");
}

/* ε(t), the populations with the time axis under them, the histogram:
   at 80 x 24 (11 rows) 4 + 3 + 1 + 3. */
static void draw_charts(const wt_state *w, rect r, const ser_point *now) {
  int hist_h = r.h * 3 / 10 < 3 ? 3 : r.h * 3 / 10;
  int charts = r.h - hist_h - 1;
  int eps_h = (charts + 1) / 2, pop_h = charts - eps_h;
  draw_chart(w, (rect){r.y, r.x, eps_h, r.w});
  draw_populations(w, (rect){r.y + eps_h, r.x, pop_h, r.w});
  if (pop_h >= 2 && dm_ncompartments(w->sim) == 2)
    draw_time_axis(w, r.y + eps_h + pop_h, (rect){0, r.x + 4, 1, r.w - 4}, caps.utf8 ? 2 : 1);
  draw_hist(w, (rect){r.y + charts + 1, r.x, hist_h, r.w}, now);
}

void dr_screen(wt_state *w) {
  erase();
  if (dr_too_small()) {
    draw_too_small();
    cast_frame(w);
    refresh();
    return;
  }
  layout l = make_layout(w);
  draw_title(w);
  if (l.caption >= 0) draw_caption(w, l.caption);
  if (w->sim == NULL) {
    draw_error(w, &l);
  } else {
    ser_point now;
    int has_eps = adv_point(w, &now);
    if (!w->view_chosen) w->view = default_view(w, l.box);
    draw_box(w, l.box);
    rect side = l.side;
    int used = draw_compartments(w, side);
    draw_geometry(w, side.y + used, side.x, side.w);
    draw_legend(w, side.y + used + 1, side.x, side.w);
    used += 2;
    draw_charts(w, (rect){side.y + used, side.x, side.h - used, side.w}, &now);
    draw_status(w, l.status, &now, has_eps);
  }
  draw_pane(w, l.pane, l.latest);
  draw_keybar(w, l.keys);
  if (w->help_open && w->sim) draw_help(w);
  cast_frame(w);
  refresh();
}

void dr_loading(wt_state *w) {
  double now = term_now();
  if (w->loading && now - last_loading < WT_FRAME) return;   /* prints come fast */
  last_loading = now;
  char buf[4096];
  size_t n;
  while ((n = term_drain(buf, sizeof buf)) > 0) msg_output(&w->log, buf, n);
  erase();
  draw_title(w);
  int pane_h = LINES - 6;
  put(2, 2, COLS - 4, st_bold(), "running %s ...", w->script);
  draw_pane(w, (rect){3, 0, pane_h > 1 ? pane_h : 1, COLS}, LINES - 2);
  fill(LINES - 1, 0, COLS, st_label());
  put(LINES - 1, 0, COLS, st_label(), "Ctrl-C stops");
  cast_frame(w);
  refresh();
}
