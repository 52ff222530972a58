/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** advance.c — moving the simulation on between frames, in bounded slices.
**
** A frame asks for speed x N/2 x WT_FRAME collisions (the speed setting
** is in collisions per particle per second) but computes only until its
** deadline (the frame's end less the time drawing takes), in slices
** bounded by the event rate measured so far, and stops early for a key.
** At `speed max` the view thus computes all the time but while drawing:
** within a few per cent of the engine alone (docs/watch.md).  On the way it stops at every
** collision per particle to add a sample to the histogram of ε, so the
** histogram is a time average whatever the speed and frame rate.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "binding.h"
#include "tui.h"

const double adv_speeds[] = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, HUGE_VAL};
const int adv_nspeeds = (int)(sizeof adv_speeds / sizeof *adv_speeds);

/* ** Reading ε ********************************************************** */

/* Populations of the left compartment by species, and in all. */
static int left_counts(const dm_sim *s, long *left, long *all, int ns) {
  if (dm_ncompartments(s) != 2) return 0;
  long *c = malloc(2 * (size_t)ns * sizeof *c);
  if (c == NULL) return 0;
  dm_counts(s, c);
  left[0] = all[0] = 0;
  for (int k = 0; k < ns; k++) {
    left[1 + k] = c[k];
    all[1 + k] = c[k] + c[ns + k];
    left[0] += c[k];
    all[0] += all[1 + k];
  }
  free(c);
  return 1;
}

int adv_point(const wt_state *w, ser_point *p) {
  const dm_sim *s = w->sim;
  memset(p, 0, sizeof *p);
  p->time = dm_time(s);
  p->n = dm_count(s);
  p->cpp = dm_per_particle(dm_totals_get(s)->collisions, p->n);
  int ns = dm_nspecies(s);
  int shown = ns < WT_MAXSPECIES ? ns : WT_MAXSPECIES;
  long *left = malloc(2 * (size_t)(ns + 1) * sizeof *left);
  if (left == NULL) return 0;
  long *all = left + ns + 1;
  int ok = left_counts(s, left, all, ns);
  if (ok)
    for (int k = 0; k <= shown; k++) {
      p->eps[k] = (float)dm_asymmetry_of(all[k], left[k]);
      p->left[k] = (int)left[k];
      p->right[k] = (int)(all[k] - left[k]);
    }
  free(left);
  return ok;
}

static void sample(wt_state *w) {
  long n = dm_count(w->sim);
  int ns = dm_nspecies(w->sim);
  long *left = malloc(2 * (size_t)(ns + 1) * sizeof *left);
  if (left == NULL) return;
  if (left_counts(w->sim, left, left + ns + 1, ns)) ser_hist_add(&w->hist, left[0], n);
  free(left);
}

/* ** The markers' labels ************************************************
** A marker says what its burst of changes did, from the system as the
** chart showed it before the burst (w->before) to the system now. */

/* The opening's lower end, a fraction of L: 0 closed, -1 no separator. */
static double opening_of(const dm_sim *s) {
  if (dm_nseparators(s) == 0) return -1;
  double width, height;
  dm_box(s, &width, &height);
  double from = dm_separator_get(s, 0).y_from / height;
  return from > 0 ? from : 0;
}

void adv_remember(wt_state *w) {
  if (w->sim == NULL) return;
  w->before.n = dm_count(w->sim);
  w->before.alpha = dm_restitution(w->sim, 0, 0);
  w->before.y0 = opening_of(w->sim);
  w->before.v0 = dm_wall_get(w->sim, DM_BOTTOM).v0;
  w->before.g = dm_gravity(w->sim);
}

static void append_part(char *buf, size_t len, const char *fmt, double x) {
  size_t n = strlen(buf);
  if (n > 0 && n + 1 < len) buf[n++] = ' ', buf[n] = '\0';
  snprintf(buf + n, len - n, fmt, x);
}

/* "+26", "α 0.80", "closed", "open", "y0 0.45", "v0 2", "g 0.5",
   together when a burst did several; "change" when it was none of them
   (a scenario's key that changed something else: dm_setup_fingerprint
   tells that something did). */
static void change_label(const wt_state *w, char *buf, size_t len) {
  const dm_sim *s = w->sim;
  double a = dm_restitution(s, 0, 0), y0 = opening_of(s), v0 = dm_wall_get(s, DM_BOTTOM).v0;
  long dn = dm_count(s) - w->before.n;
  buf[0] = '\0';
  if (dn != 0) append_part(buf, len, "%+.0f", (double)dn);
  if (fabs(a - w->before.alpha) > 1e-9) append_part(buf, len, "α %.2f", a);
  if (y0 == 0 && w->before.y0 > 0) append_part(buf, len, "closed", 0);
  else if (y0 > 0 && w->before.y0 == 0) append_part(buf, len, "open", 0);
  else if (fabs(y0 - w->before.y0) > 1e-9) append_part(buf, len, "y0 %.2f", y0);
  if (fabs(v0 - w->before.v0) > 1e-9) append_part(buf, len, "v0 %g", v0);
  if (dm_gravity(s) != w->before.g) append_part(buf, len, "g %g", dm_gravity(s));
  if (buf[0] == '\0') snprintf(buf, len, "change");
}

void adv_changed(wt_state *w) {
  char label[SER_LABEL];
  ser_hist_reset(&w->hist);
  change_label(w, label, sizeof label);
  ser_mark(&w->ring, label);
  w->next_sample = 0;
}

void adv_sync_geometry(wt_state *w) {
  if (w->sim == NULL || w->pending || dm_nseparators(w->sim) == 0) return;
  double width, height;
  dm_box(w->sim, &width, &height);
  dm_separator sp = dm_separator_get(w->sim, 0);
  w->closed = sp.y_from <= 0;
  if (!w->closed) w->y0 = sp.y_from / height;
}

void adv_pending(wt_state *w) {
  if (!w->pending || w->sim == NULL) return;
  dm_status st = dm_set_separators(w->sim, w->ntarget, w->target);
  if (st == DM_EBLOCKED) return;               /* grains in the way: next frame */
  w->pending = 0;
  if (st != DM_OK) {
    msg_add(&w->log, MSG_ERROR, "the separator cannot move: %s", dm_error(w->sim));
    return;
  }
  msg_add(&w->log, MSG_INFO, w->closed ? "opening closed: the compartments are isolated"
                                       : "separator moved: y0 = %.2f L", w->y0);
  adv_changed(w);
}

/* ** A frame ************************************************************ */

static uint64_t frame_target(const wt_state *w, uint64_t now, long n) {
  double speed = adv_speeds[w->speed];
  if (!isfinite(speed)) return UINT64_MAX;
  double want = dm_collisions_at_least(speed * WT_FRAME, n);   /* as sim:run converts */
  return now + (uint64_t)(want < 1 ? 1 : want);
}

static void measure(wt_state *w, uint64_t events, double seconds) {
  if (seconds < 1e-3 || events < 100) return;
  double rate = (double)events / seconds;
  w->event_rate = w->event_rate > 0 ? 0.7 * w->event_rate + 0.3 * rate : rate;
}

/* The events one slice may do: as many as fit in the time left at the
   rate measured, so that a slice of a large system cannot overrun the
   frame; a few thousand at least, so that every frame moves on. */
static uint64_t slice_events(const wt_state *w, uint64_t now, double left) {
  double rate = w->event_rate > 0 ? w->event_rate : 2e5;
  return now + (uint64_t)fmax(2000, rate * left);
}

int adv_frame(wt_state *w, double until) {
  dm_sim *s = w->sim;
  long n = dm_count(s);
  if (n < 2) return 0;                        /* nothing can collide */
  const dm_totals *t = dm_totals_get(s);
  uint64_t c0 = t->collisions, e0 = t->events;
  uint64_t target = frame_target(w, c0, n);
  uint64_t per_sample = (uint64_t)dm_collisions_at_least(1, n);
  if (w->next_sample <= c0 || w->next_sample > c0 + per_sample) w->next_sample = c0 + per_sample;
  double start = term_now();
  for (;;) {
    dm_limits lim;
    memset(&lim, 0, sizeof lim);
    lim.collisions = target < w->next_sample ? target : w->next_sample;
    lim.events = slice_events(w, t->events, until - term_now());
    lim.interrupt = &demon_interrupted;
    double t_run = term_now();
    dm_status st = dm_run(s, &lim);
    w->cost.compute += term_now() - t_run;
    w->cost.runs++;
    if (st == DM_EINTERRUPTED) return 0;      /* a signal: the loop will stop */
    if (st == DM_ECOLLAPSE) {
      col_collapsed(w, dm_error(s));
      return -1;
    }
    if (st != DM_OK) {
      w->paused = 1;
      msg_add(&w->log, MSG_ERROR, "paused: %s", dm_error(s));
      return -1;
    }
    if (t->collisions >= w->next_sample) {
      double t_sample = term_now();
      sample(w);
      w->cost.sample += term_now() - t_sample;
      w->next_sample += per_sample;
    }
    if (t->collisions >= target) break;
    if (term_now() >= until || term_key_waiting()) break;   /* a key is answered at once */
  }
  measure(w, t->events - e0, term_now() - start);
  return 0;
}
