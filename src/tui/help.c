/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** help.c — the help (?): a framed window over the screen listing every
** key, the view's from the key table (keys.c) and then the scenario's,
** what ε is and what the title's rate is.  Any key closes it.
*/
#include "draw.h"

#define HELP_MAX_W 76          /* the window's width, at most: 60 columns of text at 80 */
#define HELP_MARGIN 2          /* columns inside the frame, before the keys */
#define HELP_KEY_W 7           /* the keys' column: "Ctrl-L" */
#define HELP_TEXT_AT (HELP_MARGIN + HELP_KEY_W + 1)   /* where a key's line starts */

static void frame(int y0, int x0, int h, int w) {
  style s = st_bold();
  for (int x = 1; x < w - 1; x++) {
    cell(y0, x0 + x, glyph_of(G_HLINE), s);
    cell(y0 + h - 1, x0 + x, glyph_of(G_HLINE), s);
  }
  for (int y = 1; y < h - 1; y++) {
    cell(y0 + y, x0, glyph_of(G_VLINE), s);
    cell(y0 + y, x0 + w - 1, glyph_of(G_VLINE), s);
  }
  cell(y0, x0, glyph_of(G_TOP_LEFT), s);
  cell(y0, x0 + w - 1, glyph_of(G_TOP_RIGHT), s);
  cell(y0 + h - 1, x0, glyph_of(G_BOTTOM_LEFT), s);
  cell(y0 + h - 1, x0 + w - 1, glyph_of(G_BOTTOM_RIGHT), s);
}

/* What the title's rate is: the teacher who knows `demon bench`'s
   millions a second sees thousands, or a third of them on a busy machine. */
static const char rate_text[] =
    "coll/s (title): collisions per second of the wall clock, at most N/2 times the speed; "
    "CPU n% beside it: the share of a processor the view got (less on a busy machine)";

/* rate_text wrapped to `width` columns from row y, drawn if `draw`; the
   rows it takes (0 if not even a word fits). */
static int rate_lines(int y, int x, int width, int draw) {
  int rows = 0;
  for (const char *t = rate_text; *t; rows++) {
    size_t k = wrap_len(t, width);
    if (k == 0) return 0;
    if (draw) put(y + rows, x, width, st_dim(), "%.*s", (int)k, t);
    t += k;
    while (*t == ' ') t++;
  }
  return rows;
}

/* The rows besides the keys' that fit in `spare`: the heading of the
   scenario's keys first, then the line on ε (with a blank row before
   it) and the lines on the rate, then a blank row under the title; at
   80 x 24 every key's row comes before them. */
typedef struct {
  int heading, eps, rate, gap;
} help_extras;

static help_extras extras(const wt_state *w, int spare, int text_w) {
  help_extras e = {0, 0, 0, 0};
  if (w->nkeys > 0 && spare >= 1) e.heading = 1, spare--;
  if (spare >= 2) e.eps = 1, spare -= 2;
  int r = rate_lines(0, 0, text_w, 0);
  if (e.eps && r > 0 && spare >= r) e.rate = r, spare -= r;
  if (spare >= 1) e.gap = 1;
  return e;
}

void draw_help(const wt_state *w) {
  int key_rows = keys_count + w->nkeys, wd = COLS - 8 < HELP_MAX_W ? COLS - 8 : HELP_MAX_W;
  help_extras e = extras(w, LINES - 2 - 2 - key_rows, wd - 2 * HELP_MARGIN);
  int h = 2 + key_rows + e.heading + 2 * e.eps + e.rate + e.gap;
  if (h > LINES - 2) h = LINES - 2;
  int y0 = (LINES - h) / 2, x0 = (COLS - wd) / 2, last = y0 + h - 1;
  int text_w = wd - HELP_TEXT_AT - HELP_MARGIN;
  for (int y = 0; y < h; y++) fill(y0 + y, x0, wd, plain);
  frame(y0, x0, h, wd);
  put(y0, x0 + HELP_MARGIN, wd - 2 * HELP_MARGIN, st_title(), " demon watch: keys ");
  int y = y0 + 1 + e.gap;
  for (int i = 0; i < keys_count && y < last; i++, y++) {
    put(y, x0 + HELP_MARGIN, HELP_KEY_W, st_key(), "%s", keys_table[i].name);
    put(y, x0 + HELP_TEXT_AT, text_w, plain, "%s", keys_table[i].help);
  }
  if (e.heading && y < last) put(y++, x0 + HELP_MARGIN, wd - 2 * HELP_MARGIN, st_bold(), "this scenario:");
  for (int i = 0; i < w->nkeys && y < last; i++, y++) {
    put(y, x0 + HELP_MARGIN, HELP_KEY_W, st_key(), "%c", w->keys[i].ch);
    put(y, x0 + HELP_TEXT_AT, text_w, plain, "%s", w->keys[i].help);
  }
  if (e.eps && y + 1 < last)
    put(++y, x0 + HELP_MARGIN, wd - 2 * HELP_MARGIN, st_dim(),
        "%s = (N - 2 N_left) / (2N): 0 when both sides hold as many grains", U("ε", "eps"));
  if (e.rate && y + e.rate < last) rate_lines(y + 1, x0 + HELP_MARGIN, wd - 2 * HELP_MARGIN, 1);
}
