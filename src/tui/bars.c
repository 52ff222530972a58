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

/* ** Fields that give way ***********************************************
** The title's right side and the status line are rows of fields, each
** with a short form; a narrow terminal takes the short forms first, then
** drops the fields that can go (prio > 0, the highest first); the others
** (time, speed, REC, running or paused) always stay. */

typedef struct {
  char text[96], brief[96];      /* the field, and its short form ("" : none) */
  int prio;                      /* 0: never dropped; else dropped first: the highest */
  int tight;                     /* one space before it, not two */
  style s;
} field;

#define MAX_PRIO 4

static field *add_field(field *f, int *n, int prio, style s, const char *fmt, ...) {
  field *x = &f[(*n)++];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(x->text, sizeof x->text, fmt, ap);
  va_end(ap);
  x->brief[0] = '\0';
  x->prio = prio;
  x->tight = 0;
  x->s = s;
  return x;
}

static void set_brief(field *x, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(x->brief, sizeof x->brief, fmt, ap);
  va_end(ap);
}

static const char *field_text(const field *x, int brief) { return brief && x->brief[0] ? x->brief : x->text; }

/* The columns the fields take: short forms if `brief`, without those of
   prio >= drop. */
static int fields_width(const field *f, int n, int drop, int brief) {
  int total = 0;
  for (int i = 0; i < n; i++)
    if (f[i].prio == 0 || f[i].prio < drop) total += text_width(field_text(&f[i], brief)) + (f[i].tight ? 1 : 2);
  return total;
}

/* The way of showing them that fits `width`, the first of: every field
   at length; without the nice-to-have ones (prio 3 and up: the rate,
   which the title shows too); short forms; short and without the rest
   that can go, the highest prio first. */
static void fields_fit(const field *f, int n, int width, int *drop, int *brief) {
  static const int ways[][2] = {{0, MAX_PRIO + 1}, {0, 4}, {0, 3}, {1, 3}, {1, 2}, {1, 1}};
  int k = 0, last = (int)(sizeof ways / sizeof *ways) - 1;
  while (k < last && fields_width(f, n, ways[k][1], ways[k][0]) > width) k++;
  *brief = ways[k][0], *drop = ways[k][1];
}

/* The fields from column x on, in at most width columns; the columns used. */
static int draw_fields(const field *f, int n, int y, int x, int width) {
  int drop, brief, used = 0;
  fields_fit(f, n, width + 2, &drop, &brief);     /* the first field has no space before it */
  for (int i = 0; i < n && used < width; i++) {
    if (f[i].prio != 0 && f[i].prio >= drop) continue;
    if (used > 0) used += f[i].tight ? 1 : 2;
    if (used < width) used += put(y, x + used, width - used, f[i].s, "%s", field_text(&f[i], brief));
  }
  return used;
}

/* The speed asked for, and what the computer gives when that is less:
   the class should not wait for a symmetry breaking the screen promised
   at 2000/s while it runs at 490/s.  Below LAG_SHOWN of the speed only,
   so that frame-to-frame jitter says nothing. */
#define LAG_SHOWN 0.85

/* Collisions per particle per second as computed (0 while unknown). */
static double speed_got(const wt_state *w) {
  long n = w->sim ? dm_count(w->sim) : 0;
  return n >= 2 && w->coll_rate > 0 && !w->paused ? 2 * w->coll_rate / (double)n : 0;
}

/* Whether the computer, not the speed asked for, sets the rate: at speed
   max, or when it gives less than LAG_SHOWN of the speed. */
static int compute_bound(const wt_state *w) {
  double got = speed_got(w);
  return got > 0 && (w->speed == ADV_MAX || got < LAG_SHOWN * adv_speeds[w->speed]);
}

static const char *per_second(char *buf, size_t len, double x) {
  snprintf(buf, len, x < 10 ? "%.2g" : "%.0f", x);
  return buf;
}

/* ** The title bar ******************************************************
** Left the scenario's title, right the state: REC and paused / running
** always, the key that runs, the seed and the rate as room allows.  The
** title gives way before them: cut at a word, with an ellipsis. */

static int title_fields(const wt_state *w, field *f) {
  int n = 0;
  if (cast_recording(w)) add_field(f, &n, 0, st_title(), "%s", U("● REC", "* REC"));
  if (w->sim && w->task) {
    field *t = add_field(f, &n, 1, st_title(), "[%c running: %c stops]", w->task_key, w->task_key);
    set_brief(t, "[%c running]", w->task_key);
  }
  if (w->sim && !w->paused && w->coll_rate > 0) {
    char rate[32];
    human(rate, sizeof rate, w->coll_rate);
    /* collisions per second of the wall clock: when the computer sets
       them, the share of a CPU it gave says why they are fewer than
       `demon bench`'s (the help says what both are) */
    if (compute_bound(w)) add_field(f, &n, 3, st_title(), "%s coll/s, CPU %.0f%%", rate, 100 * w->cpu_share);
    else add_field(f, &n, 3, st_title(), "%s coll/s", rate);
  }
  if (w->sim && w->seed_known) add_field(f, &n, 2, st_title(), "seed %lu", w->seed);
  if (w->sim) add_field(f, &n, 0, st_title(), "%s", w->paused ? "paused" : "running");
  return n;
}

void draw_title(const wt_state *w) {
  field f[8];
  int n = title_fields(w, f), drop, brief;
  char title[160], cut[160];
  snprintf(title, sizeof title, "demon watch %s %s", U("·", "-"), w->title);
  const char *t = shown(title, cut, sizeof cut);
  fill(0, 0, COLS, st_title());
  /* the state in what the whole title leaves; if even its least does not
     fit there, the title is cut for it */
  int least = fields_width(f, n, 1, 1), beside = COLS - 4 - text_width(t);
  fields_fit(f, n, beside > least ? beside : least, &drop, &brief);
  int rw = fields_width(f, n, drop, brief) - 2;
  int right = rw > 0 ? draw_fields(f, n, 0, COLS - rw - 1, rw) : 0;
  int room = COLS - 2 - (right > 0 ? right + 2 : 0);
  size_t k = wrap_len(t, room);
  if (t[k]) k = wrap_len(t, room - 1);            /* room for the ellipsis */
  int used = put(0, 1, room, st_title(), "%.*s", (int)k, t);
  if (t[k]) put(0, 1 + used, room - used, st_title(), "%s", U("…", "~"));
}

/* ** The status line ****************************************************
** N, ε and the pause, the collisions per particle, the speed and the
** time always (short forms at 80 columns); each species' ε and the rate
** as room allows, the rate first to go. */

static void speed_field(const wt_state *w, field *f, int *n) {
  char buf[32];
  double got = speed_got(w);
  if (w->speed == ADV_MAX) {
    if (got > 0) {
      field *x = add_field(f, n, 0, plain, "speed max (%s/s)", per_second(buf, sizeof buf, got));
      set_brief(x, "max %s/s", buf);
    } else {
      set_brief(add_field(f, n, 0, plain, "speed max"), "max");
    }
    return;
  }
  double asked = adv_speeds[w->speed];
  if (got > 0 && got < LAG_SHOWN * asked) {
    field *x = add_field(f, n, 0, st_error(), "speed %g/s (getting %s/s)", asked, per_second(buf, sizeof buf, got));
    set_brief(x, "%s of %g/s", buf, asked);
  } else {
    set_brief(add_field(f, n, 0, plain, "speed %g/s", asked), "%g/s", asked);
  }
}

/* A count that grows through the lesson (coll/part, t): one decimal
   below `fine`, whole up to 10^7 (10^5 in the short form), then 12.3M. */
static void counter(char full[24], char brief[24], double x, double fine) {
  if (x < fine) snprintf(full, 24, "%.1f", x);
  else if (x < 1e7) snprintf(full, 24, "%.0f", x);
  else num(full, 24, x);
  if (x < 1e5) snprintf(brief, 24, "%s", full);
  else num(brief, 24, x);
}

static int status_fields(const wt_state *w, const ser_point *p, int has_eps, field *f) {
  int n = 0, ns = dm_nspecies(w->sim);
  add_field(f, &n, 0, st_bold(), "N=%ld", p->n);
  if (has_eps) {
    add_field(f, &n, 0, st_bold(), "%s=%+.3f", U("ε", "eps"), (double)p->eps[0]);
    for (int k = 0; ns > 1 && k < ns && k < WT_MAXSPECIES; k++) {
      const char *name = dm_species_get(w->sim, k)->name;
      field *x = add_field(f, &n, 1, st_species(k), "%.6s %+.3f", name, (double)p->eps[1 + k]);
      x->tight = 1;
      set_brief(x, "%.1s%+.2f", name, (double)p->eps[1 + k]);
    }
  }
  if (w->paused) add_field(f, &n, 0, st_title(), "PAUSED");
  char full[24], brief[24];
  counter(full, brief, p->cpp, 100);
  set_brief(add_field(f, &n, 0, plain, "coll/part=%s", full), "c/p=%s", brief);
  speed_field(w, f, &n);
  counter(full, brief, p->time, 1000);
  set_brief(add_field(f, &n, 0, plain, "t=%s", full), "t=%s", brief);
  char rate[32];
  human(rate, sizeof rate, w->paused ? 0 : w->coll_rate);
  add_field(f, &n, MAX_PRIO, st_dim(), "%s coll/s", rate);
  return n;
}

void draw_status(const wt_state *w, int y, const ser_point *p, int has_eps) {
  field f[WT_MAXSPECIES + 8];
  int n = status_fields(w, p, has_eps, f);
  draw_fields(f, n, y, 0, COLS);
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
