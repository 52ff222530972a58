/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** draw.h — what the files that draw the screen share (draw.c, text.c,
** box.c, panels.c, bars.c, help.c); the rest of the view sees only the
** dr_ functions of tui.h.
**
** (big.c draws the split in large type over the box and the panel.)
**
** The screen is drawn afresh each frame into curses' buffer: text.c puts
** styled text and glyphs in cells (UTF-8 or ASCII, one table of the
** glyphs either way), the others draw their part of the screen in a
** rect of cells that draw.c's layout gives them.
*/
#ifndef DEMON_DRAW_H
#define DEMON_DRAW_H

#include <wchar.h>
#include "tui.h"

#define NCOLOURS 6                       /* species colours, then they repeat */

typedef struct {
  attr_t a;
  short pair;
} style;

typedef struct {
  int y, x, h, w;
} rect;

/* ** text.c: the terminal's abilities, styles, glyphs, text ************ */

extern wt_caps dr_caps;                  /* as dr_init was given them */

extern const style plain;
style st_title(void);
style st_label(void);
style st_key(void);
style st_bold(void);
style st_dim(void);
style st_error(void);
style st_info(void);
style st_mark(void);                     /* a change's marker on the charts */
style st_species(int k);                 /* species k's colour (or bold / plain) */
style st_kind(int kind);                 /* a message's: MSG_INFO, MSG_ERROR, plain */

/* The glyphs that have an ASCII stand-in: glyph_of(G_...) gives the one
   the terminal shows. */
typedef enum {
  G_HLINE, G_VLINE, G_TOP_LEFT, G_TOP_RIGHT, G_BOTTOM_LEFT, G_BOTTOM_RIGHT,
  G_PERIODIC_H, G_PERIODIC_V,            /* a periodic wall: grains go through */
  G_SEPARATOR,                           /* a separating wall, in the box */
  G_BLOCK,                               /* a full cell of a bar */
  G_MARKER,                              /* under the histogram: ε now */
  G_SHADE1, G_SHADE2, G_SHADE3, G_SHADE4,   /* the density picture, sparse to dense */
  G_NGLYPHS
} glyph_id;

wchar_t glyph_of(glyph_id g);
/* Species k on an ASCII picture or chart ('@', 'o', ...). */
wchar_t species_ascii(int k);
/* The UTF-8 string, or its ASCII stand-in. */
const char *U(const char *utf8, const char *ascii);

/* Put one cell: a wide character needs a cchar_t. */
void cell(int y, int x, wchar_t ch, style s);
/* Put UTF-8 text at (y, x) in at most maxw columns; returns the columns
   used.  Without UTF-8 anything that is not ASCII shows as '?'. */
int put_text(int y, int x, int maxw, style s, const char *text);
int put(int y, int x, int maxw, style s, const char *fmt, ...);
void fill(int y, int x, int w, style s);
/* Columns the text takes as put_text shows it (wide characters two,
   combining ones none). */
int text_width(const char *text);
/* The bytes of the text put_text shows in `width` columns. */
size_t text_fit(const char *text, int width);
/* The bytes of text that fill at most `width` columns, ending at a space
   when there is one to end at: lines are wrapped, not cut mid-word. */
size_t wrap_len(const char *text, int width);
/* ASCII for the characters a caption is likely to hold (ε, ½, …). */
void to_ascii(const char *in, char *out, size_t len);
/* A message as the terminal can show it: ε spelt out without UTF-8. */
const char *shown(const char *text, char *buf, size_t len);
/* The cells of a canvas at (y, x); colour 0 is `zero`, colour k + 1 is
   species k (or the chart's series), `last` the guides. */
void blit(const cv_canvas *cv, int y, int x, style zero, wchar_t zero_glyph, int last);

/* ** box.c: the picture of the box ************************************* */

void draw_box(const wt_state *w, rect b);
int default_view(const wt_state *w, rect b);
void draw_legend(const wt_state *w, int y, int x, int width);   /* what the picture shows */

/* ** panels.c: the side panel ****************************************** */

int draw_compartments(const wt_state *w, rect r);   /* the rows used */
void draw_geometry(const wt_state *w, int y, int x, int width);
void draw_charts(const wt_state *w, rect r, const ser_point *now);
const char *compartment_name(int c, int n, char buf[16]);

/* ** big.c: the split in large type (b) ******************************** */

void draw_big(rect a, const ser_point *p, int has_eps);

/* ** bars.c: the title bar, the status line, the key bar *************** */

void draw_title(const wt_state *w);
void draw_status(const wt_state *w, int y, const ser_point *p, int has_eps);
int keybar_rows(const wt_state *w);
void draw_keybar(const wt_state *w, int y);

/* ** pane.c: the message pane ***************************************** */

/* The messages in r (the hint on its last rows); returns where { (PgUp) pages
   back to from what it shows (0: the newest again). */
long draw_pane(const wt_state *w, rect r);

/* ** help.c ************************************************************ */

void draw_help(const wt_state *w);

#endif
