/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** help.c — the help (?): a framed window over the screen listing every
** key, the view's from the key table (keys.c) and then the scenario's,
** and what ε is.  Any key closes it.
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

/* The rows besides the keys' that fit in `spare`: the heading of the
   scenario's keys first, then the line on ε (with a blank row before
   it), then a blank row under the title; at 80 x 24 every key's row
   comes before them. */
typedef struct {
  int heading, eps, gap;
} help_extras;

static help_extras extras(const wt_state *w, int spare) {
  help_extras e = {0, 0, 0};
  if (w->nkeys > 0 && spare >= 1) e.heading = 1, spare--;
  if (spare >= 2) e.eps = 1, spare -= 2;
  if (spare >= 1) e.gap = 1;
  return e;
}

void draw_help(const wt_state *w) {
  int key_rows = keys_count + w->nkeys, wd = COLS - 8 < HELP_MAX_W ? COLS - 8 : HELP_MAX_W;
  help_extras e = extras(w, LINES - 2 - 2 - key_rows);
  int h = 2 + key_rows + e.heading + 2 * e.eps + e.gap;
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
}
