/* SPDX-License-Identifier: GPL-3.0-or-later */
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
**   message pane (script output, errors, what keys did), the newest
**   message at its foot, its headline marked »
**   status line: N=…  ε=…  ε_i  coll/part  t  coll/s  speed
**   key bar
**
** Everything is drawn afresh each frame into curses' buffer and sent with
** one refresh, so the terminal only receives what changed.  UTF-8
** terminals get braille dots, block bars and box lines; the others ASCII.
** Colours come from pairs; without colours (or with NO_COLOR) species
** are told apart by bold and plain.
**
** This file lays the screen out and draws the whole of it; the parts are
** drawn by box.c (the box), panels.c (beside it), bars.c (the title
** bar, the status line, the key bar) and help.c, all with text.c's
** styles, glyphs and text (draw.h).
*/
#include <math.h>
#include <string.h>
#include "draw.h"

#define MIN_W 80
#define MIN_H 24
#define SIDE_MIN 44                      /* the side panel's least width */

static double last_loading;

/* ** Layout ************************************************************* */

typedef struct {
  int caption;               /* the caption's row, -1: none */
  rect box;                  /* the picture inside its walls */
  rect side;                 /* compartments, geometry, chart, histogram */
  rect pane;                 /* message history, the newest at its foot (pane.c) */
  int status, keys;          /* rows (keys: the first of the key bar's) */
} layout;

static layout make_layout(const wt_state *w) {
  layout l;
  int H = LINES, W = COLS;
  int pane = H >= 34 ? 5 : H >= 28 ? 3 : 2;
  int kr = keybar_rows(w);
  l.keys = H - kr;
  l.status = H - kr - 1;
  l.pane = (rect){l.status - 1 - pane, 0, pane + 1, W};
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

/* The scenario's line for the class, on a row of its own: whole if it
   fits, else cut at a word and ended with an ellipsis. */
static void draw_caption(const wt_state *w, int y) {
  char text[sizeof w->caption * 2];
  if (dr_caps.utf8) snprintf(text, sizeof text, "%s", w->caption);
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
      put_text(y++, x, width, plain, p);
      size_t shown_bytes = text_fit(p, width);
      p += shown_bytes > 0 ? shown_bytes : 1;      /* on, even past what cannot be shown */
    } while (*p && y < l->pane.y - 2);
    s += n;
    if (*s == '\n') s++;
  }
  put(l->pane.y - 1, 2, COLS - 4, st_bold(), "Edit the script and press r to run it again, or q to quit.");
}

/* The box and, beside it, the compartments, the geometry and the charts. */
static void draw_main(const wt_state *w, const layout *l, const ser_point *now) {
  draw_box(w, l->box);
  rect side = l->side;
  int used = draw_compartments(w, side);
  draw_geometry(w, side.y + used, side.x, side.w);
  draw_legend(w, side.y + used + 1, side.x, side.w);
  used += 2;
  draw_charts(w, (rect){side.y + used, side.x, side.h - used, side.w}, now);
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
    if (w->big) draw_big((rect){l.side.y, 0, l.side.h, COLS}, &now, has_eps);
    else draw_main(w, &l, &now);
    draw_status(w, l.status, &now, has_eps);
  }
  w->log_top = draw_pane(w, l.pane);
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
  int pane_h = LINES - 4;
  put(2, 2, COLS - 4, st_bold(), "running %s ...", w->script);
  draw_pane(w, (rect){3, 0, pane_h > 1 ? pane_h : 1, COLS});
  fill(LINES - 1, 0, COLS, st_label());
  put(LINES - 1, 0, COLS, st_label(), "Ctrl-C stops");
  cast_frame(w);
  refresh();
}
