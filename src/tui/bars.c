/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** bars.c — the rows across the screen: the title bar (the scenario, the
** recording, a running key, the rate, the seed, paused or running), the
** status line (N, ε and each species' ε, the collisions per particle,
** the speed, the time, the rate: the least needed dropped first on a
** narrow terminal) and the key bar (from the key table, keys.c).
*/
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "draw.h"

/* 1234567 as 1.23M: a rate read at a glance. */
static void human(char *buf, size_t n, double x) {
  if (x >= 1e9) snprintf(buf, n, "%.2fG", x / 1e9);
  else if (x >= 1e6) snprintf(buf, n, "%.2fM", x / 1e6);
  else if (x >= 1e3) snprintf(buf, n, "%.1fk", x / 1e3);
  else snprintf(buf, n, "%.0f", x);
}

/* ** The title bar ****************************************************** */

void draw_title(const wt_state *w) {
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

/* ** The status line **************************************************** */

typedef struct {
  char text[96];
  int prio;                      /* dropped first: the highest */
  int tight;                     /* one space before it, not two */
  style s;
} field;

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

void draw_status(const wt_state *w, int y, const ser_point *p, int has_eps) {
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
int keybar_rows(const wt_state *w) {
  barkey b[WT_MAXKEYS + 16];
  int row[WT_MAXKEYS + 16];
  int n = bar_keys(w, b);
  return pack(b, n, 5, COLS, row) > 1 ? 2 : 1;
}

void draw_keybar(const wt_state *w, int y) {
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
