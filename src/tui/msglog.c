/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** msglog.c — the message pane: what the script printed, what each key
** did, and the errors, as a ring of short lines.
**
** Nothing here touches the terminal.  Text is cleaned on the way in —
** control characters and escape sequences become '?' or vanish — so that
** whatever a script prints can never move the cursor or change colours
** on the screen curses owns.
*/
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "tui.h"

/* Copy n bytes of s into a line: tabs as spaces, ANSI escape sequences
   (colours a script meant for a plain terminal) dropped, other controls
   as '?'. */
static void clean(char *dst, const char *s, size_t n) {
  size_t j = 0;
  for (size_t i = 0; i < n && j + 1 < MSG_LEN; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c == 0x1b) {
      if (i + 1 < n && s[i + 1] == '[')
        for (i += 2; i < n && !(s[i] >= 0x40 && s[i] <= 0x7e); i++) {}
      continue;
    }
    if (c == '\t') c = ' ';
    else if (c == '\r') continue;
    else if (c < 0x20 || c == 0x7f) c = '?';
    dst[j++] = (char)c;
  }
  /* A line cut short must not end inside a UTF-8 sequence. */
  if (j + 1 >= MSG_LEN)
    while (j > 0 && ((unsigned char)dst[j - 1] & 0xc0) == 0x80) j--;
  if (j > 0 && ((unsigned char)dst[j - 1] & 0xc0) == 0xc0) j--;
  dst[j] = '\0';
}

static void push(msg_log *g, int kind, int detail, const char *s, size_t n) {
  msg_line *l = &g->line[g->head];
  clean(l->text, s, n);
  l->kind = kind;
  l->detail = detail;
  l->seq = ++g->seq;
  g->head = (g->head + 1) % MSG_LINES;
  if (g->count < MSG_LINES) g->count++;
}

/* Each line of text as a line of the pane, those after the first its
   detail; returns the seq of the first (the headline). */
static long push_lines(msg_log *g, int kind, const char *text) {
  const char *s = text;
  long first = g->seq + 1;
  for (;;) {
    const char *nl = strchr(s, '\n');
    size_t n = nl ? (size_t)(nl - s) : strlen(s);
    if (n > 0 || nl) push(g, kind, g->seq >= first, s, n);
    if (!nl) break;
    s = nl + 1;
  }
  return first;
}

/* Whether a one-line message says again what the same key said last,
   with nothing after it ("a: α 0.89 -> 0.88" after "a: α 0.90 ->
   0.89"): then it takes that line's place, so that ten presses of a key
   leave one line and push nothing else out of the pane. */
static int repeats_key(const msg_log *g, const char *text) {
  const msg_line *last = msg_get(g, 0);
  if (last == NULL || last->seq != g->latest_seq || strchr(text, '\n')) return 0;
  if (text[0] == '\0' || text[1] != ':' || text[2] != ' ') return 0;
  return strncmp(last->text, text, 3) == 0;
}

void msg_add(msg_log *g, int kind, const char *fmt, ...) {
  char buf[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  msg_flush(g);
  if (kind != MSG_OUTPUT && repeats_key(g, buf)) g->head = (g->head - 1 + MSG_LINES) % MSG_LINES, g->count--;
  long headline = push_lines(g, kind, buf);
  if (kind != MSG_OUTPUT) {
    g->latest_seq = headline;
    size_t n = strcspn(buf, "\n");
    clean(g->latest.text, buf, n);
    g->latest.kind = kind;
  }
}

void msg_output(msg_log *g, const char *s, size_t n) {
  for (size_t i = 0; i < n; i++) {
    if (s[i] == '\n') {
      push(g, MSG_OUTPUT, 0, g->partial, g->plen);
      g->plen = 0;
    } else if (g->plen + 1 < MSG_LEN) {
      g->partial[g->plen++] = s[i];
    }
  }
}

void msg_flush(msg_log *g) {
  if (g->plen == 0) return;
  push(g, MSG_OUTPUT, 0, g->partial, g->plen);
  g->plen = 0;
}

const msg_line *msg_get(const msg_log *g, int k) {
  if (k < 0 || k >= g->count) return NULL;
  return &g->line[(g->head - 1 - k + 2 * MSG_LINES) % MSG_LINES];
}

void msg_hint(msg_log *g, const char *text) {
  if (text == NULL) g->hint.text[0] = '\0';
  else clean(g->hint.text, text, strlen(text));
  g->hint.kind = MSG_ERROR;
}
