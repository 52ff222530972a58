/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** cast.c — recording what the view shows as an asciicast v2 file
** (`asciinema play FILE` replays it; --cast FILE, the m key).
**
** The file is a JSON header line ({"version": 2, "width", "height",
** "timestamp", "title"}), then one line a screen update, [seconds since
** the start, "o", "what a terminal must be sent"].  The updates are not
** copied from curses' output (curses writes straight to the terminal's
** descriptor, which must stay the terminal) but made from the screen
** curses holds: after each drawing, every cell that differs from the
** last update is sent as cursor motion, attributes and its character in
** UTF-8.  The first update is the whole screen, so a recording started
** in the middle of a lesson replays from a full screen; a recording
** keeps the size it began with (a larger terminal is cut to it).
*/
#define _XOPEN_SOURCE 700               /* wcwidth */
#include <curses.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <wchar.h>
#include "tui.h"

/* ** The output of one update, as a growing buffer ********************** */

typedef struct {
  char *s;
  size_t n, cap;
} buf_t;

static void buf_add(buf_t *b, const char *s, size_t n) {
  if (b->n + n + 1 > b->cap) {
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->n + n + 1) cap *= 2;
    char *p = realloc(b->s, cap);
    if (p == NULL) return;                       /* the update is cut short, nothing worse */
    b->s = p, b->cap = cap;
  }
  memcpy(b->s + b->n, s, n);
  b->n += n;
  b->s[b->n] = '\0';
}

static void buf_printf(buf_t *b, const char *fmt, ...) {
  char tmp[128];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
  va_end(ap);
  if (n > 0) buf_add(b, tmp, (size_t)n < sizeof tmp ? (size_t)n : sizeof tmp - 1);
}

/* ** JSON *************************************************************** */

/* A JSON string of the UTF-8 bytes s: quotes, backslashes and control
   characters escaped, the rest as it is (the updates are made here, of
   whole characters encoded by utf8_encode, so the bytes are valid UTF-8
   and no character is split between two events). */
/* The length of the UTF-8 character at s (n bytes left), 0 if the bytes
   are none (a title from a script may hold anything). */
static size_t utf8_length(const unsigned char *s, size_t n) {
  size_t len = s[0] >= 0xc2 && s[0] <= 0xdf ? 2 : s[0] >= 0xe0 && s[0] <= 0xef ? 3 : s[0] >= 0xf0 && s[0] <= 0xf4 ? 4 : 0;
  if (len == 0 || len > n) return 0;
  for (size_t k = 1; k < len; k++)
    if ((s[k] & 0xc0) != 0x80) return 0;
  return len;
}

static void json_string(FILE *f, const char *s, size_t n) {
  const unsigned char *u = (const unsigned char *)s;
  fputc('"', f);
  for (size_t i = 0; i < n; i++) {
    unsigned char c = u[i];
    if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
    else if (c == '\n') fputs("\\n", f);
    else if (c == '\r') fputs("\\r", f);
    else if (c < 0x20 || c == 0x7f) fprintf(f, "\\u%04x", c);
    else if (c < 0x80) fputc(c, f);
    else {
      size_t len = utf8_length(u + i, n - i);
      if (len == 0) fputc('?', f);            /* not UTF-8: JSON could not hold it */
      else fwrite(u + i, 1, len, f), i += len - 1;
    }
  }
  fputc('"', f);
}

/* ** Cells and their attributes ***************************************** */

/* The SGR parameters of a colour: the 8 basic ones, the bright ones, the
   256 others; -1 is the terminal's own. */
static void sgr_colour(buf_t *b, short c, int bg) {
  if (c < 0) buf_printf(b, ";%d", bg ? 49 : 39);
  else if (c < 8) buf_printf(b, ";%d", (bg ? 40 : 30) + c);
  else if (c < 16) buf_printf(b, ";%d", (bg ? 100 : 90) + c - 8);
  else buf_printf(b, ";%d;5;%d", bg ? 48 : 38, c);
}

static void sgr(buf_t *b, attr_t a, short pair) {
  buf_add(b, "\033[0", 3);
  if (a & A_BOLD) buf_add(b, ";1", 2);
  if (a & A_DIM) buf_add(b, ";2", 2);
  if (a & A_UNDERLINE) buf_add(b, ";4", 2);
  if (a & A_REVERSE) buf_add(b, ";7", 2);
  short fg, bg;
  if (pair > 0 && pair_content(pair, &fg, &bg) == OK) {
    sgr_colour(b, fg, 0);
    sgr_colour(b, bg, 1);
  }
  buf_add(b, "m", 1);
}

/* The code point in UTF-8 whatever the locale (a cast is UTF-8 JSON);
   no character a terminal could show becomes '?'.  The bytes used. */
static size_t utf8_encode(unsigned long c, char *out) {
  if (c < 0x80) return out[0] = (char)c, 1;
  if (c < 0x800) {
    out[0] = (char)(0xc0 | (c >> 6)), out[1] = (char)(0x80 | (c & 0x3f));
    return 2;
  }
  if (c >= 0xd800 && c < 0xe000) return out[0] = '?', 1;       /* a surrogate is no character */
  if (c < 0x10000) {
    out[0] = (char)(0xe0 | (c >> 12)), out[1] = (char)(0x80 | ((c >> 6) & 0x3f));
    out[2] = (char)(0x80 | (c & 0x3f));
    return 3;
  }
  if (c > 0x10ffff) return out[0] = '?', 1;
  out[0] = (char)(0xf0 | (c >> 18)), out[1] = (char)(0x80 | ((c >> 12) & 0x3f));
  out[2] = (char)(0x80 | ((c >> 6) & 0x3f)), out[3] = (char)(0x80 | (c & 0x3f));
  return 4;
}

static int same(const wt_cell *a, const wt_cell *b) {
  return a->ch == b->ch && a->attr == b->attr && a->pair == b->pair;
}

static void read_cell(int y, int x, wt_cell *c) {
  cchar_t cc;
  wchar_t wch[CCHARW_MAX + 1] = {L' '};
  attr_t a = 0;
  short pair = 0;
  c->ch = L' ', c->attr = 0, c->pair = 0;
  if (mvin_wch(y, x, &cc) != OK || getcchar(&cc, wch, &a, &pair, NULL) == ERR) return;
  c->ch = wch[0] ? wch[0] : L' ';
  c->attr = a & (A_BOLD | A_DIM | A_UNDERLINE | A_REVERSE);
  c->pair = pair;
}

/* ** Recording ********************************************************** */

int cast_open(wt_state *w, const char *path) {
  w->cast.f = fopen(path, "w");
  if (w->cast.f == NULL) return -1;
  snprintf(w->cast.path, sizeof w->cast.path, "%s", path);
  return 0;
}

void cast_begin(wt_state *w) {
  wt_cast *c = &w->cast;
  if (c->f == NULL) return;
  c->w = COLS, c->h = LINES;
  c->t0 = term_now();
  free(c->cells);
  c->cells = calloc((size_t)c->w * (size_t)c->h, sizeof *c->cells);
  c->full = 1;
  fprintf(c->f, "{\"version\": 2, \"width\": %d, \"height\": %d, \"timestamp\": %lld, \"title\": ", c->w, c->h,
          (long long)time(NULL));
  char title[160];
  int n = snprintf(title, sizeof title, "demon watch: %s", w->title[0] ? w->title : w->script);
  json_string(c->f, title, (size_t)(n < (int)sizeof title ? n : (int)sizeof title - 1));
  const char *term = getenv("TERM");
  fputs(", \"env\": {\"TERM\": ", c->f);
  json_string(c->f, term ? term : "xterm-256color", strlen(term ? term : "xterm-256color"));
  fputs("}}\n", c->f);
  fflush(c->f);
}

int cast_recording(const wt_state *w) { return w->cast.f != NULL && w->cast.cells != NULL; }

/* Updates CAST_INTERVAL apart at least: a screen whose grains all move
   changes most of its cells every frame, so the size of a recording
   goes with the updates a second, not with how far the grains went
   between them.  Five a second replay smoothly enough for a lesson and
   halve the file (docs/watch.md: its size per minute); a skipped
   update's cells go with the next, since each compares with the last
   sent. */
#define CAST_INTERVAL 0.19

/* The cells that changed since the last update (all of them the first
   time), as one output event. */
void cast_frame(wt_state *w) {
  wt_cast *c = &w->cast;
  if (!cast_recording(w)) return;
  double now_t = term_now();
  if (!c->full && now_t - c->last < CAST_INTERVAL) return;
  buf_t b = {NULL, 0, 0};
  if (c->full) buf_add(&b, "\033[?25l\033[0m\033[2J", 14);
  int cy = -1, cx = -1;                          /* the replaying terminal's cursor */
  wt_cell style = {0, (attr_t)-1, -1};
  int h = LINES < c->h ? LINES : c->h, wd = COLS < c->w ? COLS : c->w;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < wd; x++) {
      wt_cell now, *old = &c->cells[(size_t)y * (size_t)c->w + (size_t)x];
      read_cell(y, x, &now);
      if (!c->full && same(&now, old)) continue;
      *old = now;
      int cw = wcwidth(now.ch);
      if (cw < 1 || (cw == 2 && x + 1 >= wd)) now.ch = L' ', cw = 1;   /* nothing a terminal could place */
      if (y != cy || x != cx) buf_printf(&b, "\033[%d;%dH", y + 1, x + 1);
      if (now.attr != style.attr || now.pair != style.pair) sgr(&b, now.attr, now.pair), style = now;
      char mb[4];
      buf_add(&b, mb, utf8_encode((unsigned long)now.ch, mb));
      cy = y, cx = x + cw;
      if (cw == 2) x++;                          /* its right half: nothing of its own */
    }
  c->full = 0;
  if (b.n > 0) {
    c->last = now_t;
    fprintf(c->f, "[%.6f, \"o\", ", now_t - c->t0);
    json_string(c->f, b.s, b.n);
    fputs("]\n", c->f);
    fflush(c->f);
  }
  free(b.s);
}

/* Ends the recording; the seconds it lasted, or -1 if the file could
   not be written whole. */
double cast_stop(wt_state *w) {
  wt_cast *c = &w->cast;
  if (c->f == NULL) return 0;
  double secs = c->cells ? term_now() - c->t0 : 0;
  if (c->cells) {
    fprintf(c->f, "[%.6f, \"o\", \"\\u001b[0m\\u001b[?25h\"]\n", secs);   /* the replaying terminal as it was */
  }
  int bad = ferror(c->f);
  if (fclose(c->f) != 0) bad = 1;
  c->f = NULL;
  free(c->cells);
  c->cells = NULL;
  return bad ? -1 : secs;
}
