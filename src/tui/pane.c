/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** pane.c — the message pane as drawn: the rows above the status line.
**
** Messages read top to bottom in the order they came, each headline
** before its detail lines (indented), every line wrapped to the width at
** a word.  The newest message's headline is marked `»`; when it and its
** detail are more than the pane holds, the headline stays and the detail
** is cut at the bottom, so what happened is never the part that scrolls
** out.  A hint (the keys that answer a state, e.g. a collapse) keeps the
** pane's last rows.  { (PgUp) pages back, a pane at a time, and } (PgDn,
** or { at the oldest) comes back to the newest; paged back, the top row
** says so.
*/
#include <string.h>
#include "draw.h"

#define WRAP_MAX 8            /* rows one line may take */
#define DETAIL_X 2            /* a detail line's column; its wrapped rows +2 */

typedef struct {
  const msg_line *line;
  const char *text;           /* the row's part of the line as shown */
  int len, x;
  int j, first;               /* the row in its line; whether it is the first */
} pane_row;

static char shown_text[MSG_LINES][2 * MSG_LEN];   /* the lines as the terminal shows them */
static pane_row rows[MSG_LINES * WRAP_MAX];

/* The rows of a text in `width` columns, the later ones 2 narrower. */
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

/* The line's rows appended to rows[n..]; returns the new n. */
static int add_rows(const msg_log *g, const msg_line *l, char *buf, int n) {
  const char *t = shown(l->text, buf, sizeof shown_text[0]);
  int x = l->detail || l->seq == g->latest_seq ? DETAIL_X : 0;
  const char *start[WRAP_MAX];
  int len[WRAP_MAX];
  int k = wrap_rows(t, COLS - x, start, len);
  if (k == 0) start[0] = t, len[0] = 0, k = 1;    /* an empty line is a row too */
  for (int j = 0; j < k; j++)
    rows[n++] = (pane_row){l, start[j], len[j], x + (j ? 2 : 0), j, j == 0};
  return n;
}

/* Every line of the ring as rows, oldest first; returns their number. */
static int layout_rows(const msg_log *g) {
  int n = 0;
  for (int k = g->count - 1; k >= 0; k--) n = add_rows(g, msg_get(g, k), shown_text[k], n);
  return n;
}

/* The hint on the pane's last rows, wrapped, its first row (the one
   that names the key) kept first; returns the rows it takes. */
static int draw_hint(const wt_state *w, rect r) {
  if (!w->log.hint.text[0] || r.h < 1) return 0;
  const char *start[WRAP_MAX];
  int len[WRAP_MAX];
  char buf[2 * MSG_LEN];
  int n = wrap_rows(shown(w->log.hint.text, buf, sizeof buf), COLS - 2, start, len);
  if (n > r.h) n = r.h;
  for (int j = 0; j < n; j++)
    put(r.y + r.h - n + j, j ? 4 : 2, COLS, st_kind(w->log.hint.kind), "%.*s", len[j], start[j]);
  return n;
}

/* A row's place, as { remembers it: its line and the row in the line
   (a line of more rows than the pane pages through them too). */
static long row_key(int i) { return i < 0 ? 0 : rows[i].line->seq * 16 + rows[i].j; }

static int starts_message(int i) { return rows[i].first && !rows[i].line->detail; }

/* Not paged: from the newest message up, each message's first rows (its
   headline first, then as much detail as there is room for), so the
   top of the pane is a headline, never a detail cut from its own.  The
   rows shown into idx, top to bottom; *back where { goes. */
static int newest_rows(int n, int room, int *idx, long *back) {
  int count = 0, end = n;
  *back = 0;
  while (end > 0 && count < room) {
    int b0 = end - 1;
    while (b0 > 0 && !starts_message(b0)) b0--;
    int take = end - b0 < room - count ? end - b0 : room - count;
    memmove(idx + take, idx, (size_t)count * sizeof *idx);
    for (int j = 0; j < take; j++) idx[j] = b0 + j;
    count += take;
    *back = take < end - b0 ? row_key(end - 1) : row_key(b0 - 1);   /* a cut message: its rest first */
    end = b0;
  }
  return count;
}

/* Paged back: the rows that end at the one { went to (the oldest page
   if it has gone out of the ring). */
static int paged_rows(const wt_state *w, int n, int room, int *idx, long *back) {
  int end = n < room ? n : room;
  for (int i = n - 1; i >= 0; i--)
    if (row_key(i) == w->log_anchor) {
      end = i + 1;
      break;
    }
  int start = end - room > 0 ? end - room : 0;
  for (int i = start; i < end; i++) idx[i - start] = i;
  *back = row_key(start - 1);
  return end - start;
}

static void draw_row(const wt_state *w, const pane_row *p, int y) {
  const msg_line *l = p->line;
  style st = l->kind == MSG_OUTPUT ? plain : st_kind(l->kind);
  if (p->first && l->seq == w->log.latest_seq) put(y, 0, 2, st, "%s ", U("»", ">"));
  put(y, p->x, COLS - p->x, st, "%.*s", p->len, p->text);
}

/* The pane in r; returns where { goes from here (0: the newest again). */
long draw_pane(const wt_state *w, rect r) {
  static int idx[MSG_LINES * WRAP_MAX];
  int room = r.h - draw_hint(w, r), n = layout_rows(&w->log);
  long back;
  int count;
  if (w->log_anchor > 0 && room > 1) {
    put(r.y, 0, COLS, st_dim(), "%s",
        U("▲ earlier messages: { (PgUp) further back, } (PgDn) the newest",
          "^ earlier messages: { (PgUp) further back, } (PgDn) the newest"));
    count = paged_rows(w, n, room - 1, idx, &back);
    r.y++, room--;
  } else {
    count = newest_rows(n, room, idx, &back);
  }
  for (int i = 0; i < count; i++) draw_row(w, &rows[idx[i]], r.y + room - count + i);
  return back;
}
