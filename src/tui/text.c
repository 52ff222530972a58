/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** text.c — what every part of the screen is drawn with: the styles
** (colour pairs, or bold and plain without colours), the glyph table
** (each glyph with its ASCII stand-in), and text put in cells.
**
** Text is measured as it is shown: put_text, text_width, text_fit and
** wrap_len read it with the same next_char, so a column counted is a
** column drawn (a wide character takes two, a combining one none, and
** without UTF-8 every byte one).
*/
#define _XOPEN_SOURCE 700               /* wcwidth */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>
#include "draw.h"

enum { P_SPECIES = 1, P_TITLE = P_SPECIES + NCOLOURS, P_LABEL, P_ERROR, P_INFO, P_DIM, P_MARK, P_NPAIRS };

wt_caps dr_caps;

/* ** Styles ************************************************************* */

void dr_init(const wt_caps *c) {
  dr_caps = *c;
  if (!dr_caps.colour) return;
  static const short basic[NCOLOURS] = {COLOR_YELLOW, COLOR_CYAN, COLOR_MAGENTA, COLOR_GREEN,
                                        COLOR_RED, COLOR_BLUE};
  /* On 256 colours: orange and blue first, told apart by most eyes. */
  static const short rich[NCOLOURS] = {208, 39, 170, 76, 160, 111};
  short bg = dr_caps.default_bg ? -1 : COLOR_BLACK;
  for (int k = 0; k < NCOLOURS; k++)
    init_pair((short)(P_SPECIES + k), dr_caps.colours256 ? rich[k] : basic[k], bg);
  init_pair(P_TITLE, COLOR_BLACK, COLOR_CYAN);
  init_pair(P_LABEL, COLOR_BLACK, COLOR_CYAN);
  init_pair(P_ERROR, COLOR_RED, bg);
  init_pair(P_INFO, COLOR_GREEN, bg);
  init_pair(P_DIM, 244, bg);                /* used with 256 colours only */
  /* The markers of changes: bright yellow on 256 colours, a colour no
     species and no curve of the charts has; magenta on eight. */
  init_pair(P_MARK, dr_caps.colours256 ? 226 : COLOR_MAGENTA, bg);
}

static style mk(attr_t a, short pair) {
  style s = {a, pair};
  return s;
}

const style plain = {A_NORMAL, 0};

style st_title(void) { return dr_caps.colour ? mk(A_NORMAL, P_TITLE) : mk(A_REVERSE, 0); }
style st_label(void) { return dr_caps.colour ? mk(A_NORMAL, P_LABEL) : mk(A_REVERSE, 0); }
style st_key(void) { return mk(A_BOLD, 0); }
style st_bold(void) { return mk(A_BOLD, 0); }
style st_dim(void) { return dr_caps.colours256 ? mk(A_NORMAL, P_DIM) : mk(A_DIM, 0); }
style st_error(void) { return dr_caps.colour ? mk(A_BOLD, P_ERROR) : mk(A_BOLD, 0); }
style st_info(void) { return dr_caps.colour ? mk(A_BOLD, P_INFO) : mk(A_BOLD, 0); }
style st_mark(void) { return dr_caps.colour ? mk(A_BOLD, P_MARK) : mk(A_BOLD, 0); }

style st_species(int k) {
  if (dr_caps.colour) return mk(A_NORMAL, (short)(P_SPECIES + k % NCOLOURS));
  return k % 2 == 0 ? mk(A_BOLD, 0) : plain;
}

style st_kind(int kind) {
  return kind == MSG_ERROR ? st_error() : kind == MSG_INFO ? st_info() : plain;
}

/* ** Glyphs *************************************************************
** Each glyph of the pictures with its ASCII stand-in: the one table of
** the choice. */

static const wchar_t glyphs[G_NGLYPHS][2] = {
  [G_HLINE] = {L'─', L'-'},        [G_VLINE] = {L'│', L'|'},
  [G_TOP_LEFT] = {L'┌', L'+'},     [G_TOP_RIGHT] = {L'┐', L'+'},
  [G_BOTTOM_LEFT] = {L'└', L'+'},  [G_BOTTOM_RIGHT] = {L'┘', L'+'},
  [G_PERIODIC_H] = {L'┄', L'.'},   [G_PERIODIC_V] = {L'┆', L':'},
  [G_SEPARATOR] = {L'│', L'|'},    [G_BLOCK] = {0x2588, L'#'},
  [G_MARKER] = {L'▲', L'^'},
  [G_SHADE1] = {L'░', L'.'},       [G_SHADE2] = {L'▒', L':'},
  [G_SHADE3] = {L'▓', L'*'},       [G_SHADE4] = {L'█', L'#'},
};

wchar_t glyph_of(glyph_id g) { return glyphs[g][dr_caps.utf8 ? 0 : 1]; }

/* The species on an ASCII picture: told apart by shape, not colour. */
wchar_t species_ascii(int k) {
  static const wchar_t shapes[NCOLOURS] = {L'@', L'o', L'+', L'x', L'%', L'*'};
  return shapes[k % NCOLOURS];
}

/* The UTF-8 string, or its ASCII stand-in. */
const char *U(const char *utf8, const char *ascii) { return dr_caps.utf8 ? utf8 : ascii; }

/* ** Text *************************************************************** */

void cell(int y, int x, wchar_t ch, style s) {
  if (ch < 0x80) {
    mvaddch(y, x, (chtype)ch | s.a | COLOR_PAIR(s.pair));
    return;
  }
  wchar_t w[2] = {ch, L'\0'};
  cchar_t cc;
  setcchar(&cc, w, s.a, s.pair, NULL);
  mvadd_wch(y, x, &cc);
}

/* The character at text (len bytes of it left) as it is shown: into
   *wc, its columns into *width; returns the bytes it takes.  Without
   UTF-8 a byte is a character, '?' if it is not ASCII; a tab shows as a
   space, a byte that starts no character or a control one as '?'. */
static size_t next_char(const char *text, size_t len, mbstate_t *mb, wchar_t *wc, int *width) {
  size_t n = 1;
  if (dr_caps.utf8) {
    n = mbrtowc(wc, text, len, mb);
    if (n == (size_t)-1 || n == (size_t)-2 || n == 0) {
      *wc = L'?';
      n = 1;
      memset(mb, 0, sizeof *mb);
    }
  } else {
    *wc = (unsigned char)*text < 0x80 ? (wchar_t)*text : L'?';
  }
  if (*wc == L'\t') *wc = L' ';
  *width = wcwidth(*wc);
  if (*width < 0) *wc = L'?', *width = 1;
  return n;
}

int put_text(int y, int x, int maxw, style s, const char *text) {
  mbstate_t mb;
  memset(&mb, 0, sizeof mb);
  int used = 0;
  size_t len = strlen(text);
  while (len > 0 && used < maxw) {
    wchar_t wc;
    int cw;
    size_t n = next_char(text, len, &mb, &wc, &cw);
    if (used + cw > maxw) break;
    if (cw > 0) cell(y, x + used, wc, s);
    used += cw;
    text += n;
    len -= n;
  }
  return used;
}

int put(int y, int x, int maxw, style s, const char *fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return put_text(y, x, maxw, s, buf);
}

int text_width(const char *text) {
  mbstate_t mb;
  memset(&mb, 0, sizeof mb);
  int cols = 0;
  size_t len = strlen(text);
  while (len > 0) {
    wchar_t wc;
    int cw;
    size_t n = next_char(text, len, &mb, &wc, &cw);
    cols += cw;
    text += n;
    len -= n;
  }
  return cols;
}

size_t text_fit(const char *text, int width) {
  mbstate_t mb;
  memset(&mb, 0, sizeof mb);
  size_t i = 0, len = strlen(text);
  int cols = 0;
  while (i < len && cols < width) {
    wchar_t wc;
    int cw;
    size_t n = next_char(text + i, len - i, &mb, &wc, &cw);
    if (cols + cw > width) break;
    cols += cw;
    i += n;
  }
  return i;
}

void fill(int y, int x, int w, style s) {
  for (int i = 0; i < w; i++) cell(y, x + i, L' ', s);
}

/* The same measure as put_text's, remembering the last space: a
   character of no width after the last column (a combining accent) still
   belongs to the line. */
size_t wrap_len(const char *text, int width) {
  mbstate_t mb;
  memset(&mb, 0, sizeof mb);
  size_t i = 0, at_space = 0, len = strlen(text);
  int cols = 0;
  while (i < len) {
    wchar_t wc;
    int cw;
    size_t n = next_char(text + i, len - i, &mb, &wc, &cw);
    if (cols + cw > width) break;
    cols += cw;
    if (text[i] == ' ') at_space = i;
    i += n;
  }
  if (i == len || at_space == 0) return i;
  return at_space;
}

/* ** Numbers a class reads **********************************************
** Three significant digits and never an exponent: 9.75e+06 says nothing
** to a class; 9.75M, 1234 and 0.0326 do. */

static void strip_zeros(char *buf) {
  char *dot = strchr(buf, '.');
  if (dot == NULL) return;
  char *end = buf + strlen(buf);
  while (end > dot + 1 && end[-1] == '0') *--end = '\0';
  if (end == dot + 1) *dot = '\0';
}

const char *num(char *buf, size_t len, double x) {
  static const char suffix[] = "kMGTPE";
  double a = fabs(x);
  if (!(a > 0) || !isfinite(x)) {
    snprintf(buf, len, isfinite(x) ? "0" : "%s", isnan(x) ? "?" : x > 0 ? "inf" : "-inf");
    return buf;
  }
  if (a >= 1e4) {                               /* %.3g of 999.7 would be 1e+03 */
    int k = 0;
    while (a >= 999.5 && k < (int)sizeof suffix - 1) a /= 1e3, x /= 1e3, k++;
    snprintf(buf, len, a >= 999.5 ? "%.0f%c" : "%.3g%c", x, suffix[k - 1]);
  } else if (a >= 999.5) {
    snprintf(buf, len, "%.0f", x);
  } else if (a >= 1) {
    snprintf(buf, len, "%.3g", x);
  } else {
    int decimals = 2 - (int)floor(log10(a));
    snprintf(buf, len, "%.*f", decimals > 15 ? 15 : decimals, x);
    strip_zeros(buf);
  }
  return buf;
}

/* A line for the class in question marks would say nothing. */
void to_ascii(const char *in, char *out, size_t len) {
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

const char *shown(const char *text, char *buf, size_t len) {
  if (dr_caps.utf8) return text;
  to_ascii(text, buf, len);
  return buf;
}

/* ** Canvases *********************************************************** */

void blit(const cv_canvas *cv, int y, int x, style zero, wchar_t zero_glyph, int last) {
  for (int cy = 0; cy < cv->h; cy++)
    for (int cx = 0; cx < cv->w; cx++) {
      unsigned mask = cv_mask(cv, cx, cy);
      if (mask == 0) continue;
      int c = cv_colour(cv, cx, cy);
      style s = c == 0 ? zero : c == last ? st_dim() : st_species(c - 1);
      wchar_t ch;
      if (cv->sx == 2) ch = (wchar_t)(0x2800 + mask);
      else ch = c == 0 ? zero_glyph : c == last ? L'.' : species_ascii(c - 1);
      cell(y + cy, x + cx, ch, s);
    }
}
