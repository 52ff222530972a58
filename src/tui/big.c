/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** big.c — the split in large type (b): "LEFT 29%" over "RIGHT 71%" in
** block letters as large as the screen's main area allows, for the back
** row of a classroom, who cannot read `n=309` beside the box.
**
** A letter is 3 x 5 pixels; a pixel is k columns by k half-rows (UTF-8
** half blocks, so a pixel is square on a cell twice as tall as wide), or
** k columns by (k + 1) / 2 rows of '#' in ASCII.  k is the largest that
** fits both lines.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "draw.h"

#define FONT_W 3
#define FONT_H 5
#define LINE_CHARS 9                     /* "RIGHT 71%": both lines as wide */
#define LINE_PIXELS (LINE_CHARS * (FONT_W + 1) - 1)
#define GAP_PIXELS 2                     /* between the two lines */
#define TEXT_PIXELS (2 * FONT_H + GAP_PIXELS)

/* ** The font ************************************************************
** Rows top to bottom, '#' a pixel: what the two lines can hold. */

typedef struct {
  char ch;
  const char *rows[FONT_H];
} glyph;

static const glyph font[] = {
  {'0', {"###", "# #", "# #", "# #", "###"}}, {'1', {" # ", "## ", " # ", " # ", "###"}},
  {'2', {"###", "  #", "###", "#  ", "###"}}, {'3', {"###", "  #", " ##", "  #", "###"}},
  {'4', {"# #", "# #", "###", "  #", "  #"}}, {'5', {"###", "#  ", "###", "  #", "###"}},
  {'6', {"###", "#  ", "###", "# #", "###"}}, {'7', {"###", "  #", " # ", " # ", " # "}},
  {'8', {"###", "# #", "###", "# #", "###"}}, {'9', {"###", "# #", "###", "  #", "###"}},
  {'%', {"# #", "  #", " # ", "#  ", "# #"}}, {'L', {"#  ", "#  ", "#  ", "#  ", "###"}},
  {'E', {"###", "#  ", "## ", "#  ", "###"}}, {'F', {"###", "#  ", "## ", "#  ", "#  "}},
  {'T', {"###", " # ", " # ", " # ", " # "}}, {'R', {"## ", "# #", "## ", "# #", "# #"}},
  {'I', {"###", " # ", " # ", " # ", "###"}}, {'G', {"###", "#  ", "# #", "# #", "###"}},
  {'H', {"# #", "# #", "###", "# #", "# #"}}, {'N', {"# #", "###", "###", "# #", "# #"}},
  {'O', {"###", "# #", "# #", "# #", "###"}}, {'-', {"   ", "   ", "###", "   ", "   "}},
};

static const glyph *glyph_for(char ch) {
  for (size_t i = 0; i < sizeof font / sizeof *font; i++)
    if (font[i].ch == ch) return &font[i];
  return NULL;                                    /* a space */
}

/* Whether pixel (px, py) of the line's text is set. */
static int pixel(const char *text, int px, int py) {
  int i = px / (FONT_W + 1), x = px % (FONT_W + 1);
  if (py < 0 || py >= FONT_H || x == FONT_W || i >= (int)strlen(text)) return 0;
  const glyph *g = glyph_for(text[i]);
  return g && g->rows[py][x] == '#';
}

/* ** Drawing ************************************************************* */

/* The largest scale at which both lines fit in w x h cells. */
static int big_scale(int w, int h) {
  int by_w = w / LINE_PIXELS;
  int by_h = dr_caps.utf8 ? 2 * h / TEXT_PIXELS : h / ((TEXT_PIXELS + 1) / 2);
  int k = by_w < by_h ? by_w : by_h;
  return k;
}

/* One line of text at pixel scale k, its top-left cell at (y, x). */
static void big_line(const char *text, int y, int x, int k, style s) {
  int rows = dr_caps.utf8 ? (FONT_H * k + 1) / 2 : FONT_H * ((k + 1) / 2);
  for (int r = 0; r < rows; r++)
    for (int c = 0; c < LINE_PIXELS * k; c++) {
      int px = c / k;
      wchar_t ch;
      if (dr_caps.utf8) {
        int top = pixel(text, px, 2 * r / k), bottom = pixel(text, px, (2 * r + 1) / k);
        ch = top && bottom ? 0x2588 : top ? 0x2580 : bottom ? 0x2584 : 0;
      } else {
        ch = pixel(text, px, r / ((k + 1) / 2)) ? L'#' : 0;
      }
      if (ch) cell(y + r, x + c, ch, s);
    }
}

/* The share of each side in whole per cent, adding up to 100. */
static void shares(long left, long n, int *l, int *r) {
  *l = (int)lround(100.0 * (double)left / (double)n);
  *r = 100 - *l;
}

/* The small line under the big ones: the counts they come from. */
static void big_caption(const ser_point *p, int y, rect a) {
  char buf[160];
  snprintf(buf, sizeof buf, "left n=%d  |  right n=%d  |  N=%ld  %s=%+.2f  (b: back to the box)",
           p->left[0], p->right[0], p->n, U("ε", "eps"), (double)p->eps[0]);
  int tw = text_width(buf);
  put(y, a.x + (a.w > tw ? (a.w - tw) / 2 : 0), a.w, st_dim(), "%s", buf);
}

void draw_big(rect a, const ser_point *p, int has_eps) {
  if (!has_eps || p->n <= 0) {
    const char *why = has_eps ? "no grains: + adds some" : "the split needs exactly two compartments";
    put(a.y + a.h / 2, a.x + 2, a.w - 4, st_bold(), "%s  (b: back to the box)", why);
    return;
  }
  int l, r;
  shares(p->left[0], p->n, &l, &r);
  char top[16], bottom[16];
  snprintf(top, sizeof top, "LEFT  %2d%%", l);
  snprintf(bottom, sizeof bottom, "RIGHT %2d%%", r);
  int k = big_scale(a.w, a.h - 2);
  if (k < 1) {                                     /* no room: in plain type */
    put(a.y + a.h / 2, a.x + 2, a.w - 4, st_bold(), "%s | %s", top, bottom);
    return;
  }
  int line_rows = dr_caps.utf8 ? (FONT_H * k + 1) / 2 : FONT_H * ((k + 1) / 2);
  int gap = dr_caps.utf8 ? (GAP_PIXELS * k + 1) / 2 : (k + 1) / 2;
  int text_h = 2 * line_rows + gap, text_w = LINE_PIXELS * k;
  int y = a.y + (a.h - 2 - text_h) / 2, x = a.x + (a.w - text_w) / 2;
  big_line(top, y, x, k, st_bold());
  big_line(bottom, y + line_rows + gap, x, k, st_info());
  big_caption(p, y + text_h + 1, a);
}
