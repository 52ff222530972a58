/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** series.c — what the view remembers of ε: the history of the charts
** (one point a frame, the whole run, compressed as it grows), the
** markers of changes, the histogram (one sample every collision per
** particle, since the last change) and the --record file.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "tui.h"

/* ** The history of the charts ******************************************
** A frame's point is added to the bucket that is filling; a bucket is
** full at `stride` frames.  When SER_CAP are full, neighbours merge two
** by two and the stride doubles: the whole run stays, at a resolution
** that halves as it grows (a 20-minute lesson at 10 frames a second is
** 12000 frames in 750 to 1500 buckets, more than the widest chart has
** dots). */

static void bucket_add(ser_bucket *into, const ser_bucket *b) {
  double wa = into->frames, wb = b->frames, sum = wa + wb;
  if (sum <= 0) return;
  for (int k = 0; k <= WT_MAXSPECIES; k++) {
    into->eps[k] = (float)((wa * into->eps[k] + wb * b->eps[k]) / sum);
    into->left[k] = (float)((wa * into->left[k] + wb * b->left[k]) / sum);
    into->right[k] = (float)((wa * into->right[k] + wb * b->right[k]) / sum);
  }
  into->frames = sum;
  into->clock = b->clock;
}

static void compress(ser_ring *r) {
  for (int i = 0; i < r->count / 2; i++) {
    ser_bucket m = r->b[2 * i];
    bucket_add(&m, &r->b[2 * i + 1]);
    r->b[i] = m;
  }
  r->count /= 2;
  r->stride *= 2;
}

static ser_bucket bucket_of(const ser_point *p) {
  ser_bucket b;
  memset(&b, 0, sizeof b);
  b.clock = p->clock;
  b.frames = 1;
  for (int k = 0; k <= WT_MAXSPECIES; k++) {
    b.eps[k] = p->eps[k];
    b.left[k] = (float)p->left[k];
    b.right[k] = (float)p->right[k];
  }
  return b;
}

/* The clock counts each frame's collisions over that frame's N: the
   status line's 2 C / N falls when grains are added, and a time axis
   must not run back. */
static double advance_clock(ser_ring *r, const ser_point *p, uint64_t collisions) {
  if (r->clock < 0 || collisions < r->coll) return p->cpp;
  return r->clock + dm_per_particle(collisions - r->coll, p->n);
}

void ser_push(ser_ring *r, ser_point *p, uint64_t collisions) {
  p->clock = advance_clock(r, p, collisions);
  if (r->pushed == 0) r->start = p->clock;
  for (int i = 0; i < r->nmarks; i++)          /* changes before the first point */
    if (r->mark[i].clock < 0) r->mark[i].clock = p->clock;
  r->clock = p->clock;
  r->coll = collisions;
  r->pushed++;
  ser_bucket b = bucket_of(p);
  bucket_add(&r->acc, &b);
  if (r->acc.frames < (double)r->stride) return;
  if (r->count == SER_CAP) compress(r);
  r->b[r->count++] = r->acc;
  memset(&r->acc, 0, sizeof r->acc);
}

int ser_nbuckets(const ser_ring *r) { return r->count + (r->acc.frames > 0); }

const ser_bucket *ser_bucket_at(const ser_ring *r, int k) {
  if (k < 0 || k >= ser_nbuckets(r)) return NULL;
  return k < r->count ? &r->b[k] : &r->acc;
}

int ser_new_burst(const ser_ring *r) {
  return !(r->last_change >= 0 && r->pushed - r->last_change < SER_BURST && r->nmarks > 0);
}

/* One marker per burst: ten presses of `a` in two seconds are one
   change to the eye, and ten lines would hide the curve; the burst's
   label says what it changed in all. */
void ser_mark(ser_ring *r, const char *label) {
  int burst = !ser_new_burst(r);
  r->last_change = r->pushed;
  if (!burst) {
    if (r->nmarks == SER_MARKS) memmove(r->mark, r->mark + 1, (SER_MARKS - 1) * sizeof *r->mark);
    else r->nmarks++;
    r->mark[r->nmarks - 1].clock = r->clock;
  }
  snprintf(r->mark[r->nmarks - 1].label, SER_LABEL, "%s", label);
}

void ser_clear(ser_ring *r) {
  r->count = 0;
  memset(&r->acc, 0, sizeof r->acc);
  r->stride = 1;
  r->clock = r->start = -1;
  r->coll = 0;
  r->nmarks = 0;
  r->pushed = 0;
  r->last_change = -1;
}

/* ** The histogram *****************************************************
** Exact: one bin per possible population of the left compartment, so
** drawing it at any width can spread the bins evenly over the columns. */

void ser_hist_reset(ser_hist *h) {
  if (h->bins) memset(h->bins, 0, (size_t)(h->n + 1) * sizeof *h->bins);
  h->samples = 0;
}

void ser_hist_free(ser_hist *h) {
  free(h->bins);
  h->bins = NULL;
  h->n = -1;
  h->samples = 0;
}

void ser_hist_add(ser_hist *h, long n_left, long n) {
  if (n <= 0 || n_left < 0 || n_left > n) return;
  if (h->bins == NULL || h->n != n) {
    long *bins = calloc((size_t)n + 1, sizeof *bins);
    if (bins == NULL) return;           /* no histogram is better than none at all */
    free(h->bins);
    h->bins = bins;
    h->n = n;
    h->samples = 0;
  }
  h->bins[n_left]++;
  h->samples++;
}

/* ** The --record file **************************************************
** Whitespace columns with a `#` header (gnuplot and numpy.loadtxt read
** it as it is), one row per frame the simulation advanced, flushed each
** time so that a run cut short keeps what it showed. */

int ser_record_open(wt_state *w) {
  w->record = fopen(w->record_path, "w");
  if (w->record == NULL) return -1;
  return 0;
}

/* The header of a (re)started simulation: what it is and every column. */
void ser_record_header(wt_state *w) {
  FILE *f = w->record;
  if (f == NULL || w->sim == NULL) return;
  time_t now = time(NULL);
  char when[32];
  strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S", localtime(&now));
  double width, height;
  dm_box(w->sim, &width, &height);
  fprintf(f, "# demon %s watch: %s (%s), started %s\n", dm_version(), w->title, w->script, when);
  if (w->seed_known) fprintf(f, "# seed %lu\n", w->seed);
  else fprintf(f, "# seed unknown (the script did not make its sim with demon.new)\n");
  fprintf(f, "# box %.6g x %.6g, N = %ld, species:", width, height, dm_count(w->sim));
  int ns = dm_nspecies(w->sim);
  for (int k = 0; k < ns; k++) {
    const dm_species *sp = dm_species_get(w->sim, k);
    fprintf(f, " %s (mass %g, diameter %g, %ld)", sp->name, sp->mass, sp->diameter, sp->count);
  }
  fprintf(f, "\n# eps = (N - 2 N_left) / (2 N), eps_<species> the same for one species\n");
  fprintf(f, "# time coll_per_particle N eps");
  for (int k = 0; k < ns && k < WT_MAXSPECIES; k++)
    fprintf(f, " eps_%s", dm_species_get(w->sim, k)->name);
  fprintf(f, "\n");
  fflush(f);
}

void ser_record_row(wt_state *w, const ser_point *p) {
  FILE *f = w->record;
  if (f == NULL || w->sim == NULL) return;
  int ns = dm_nspecies(w->sim);
  fprintf(f, "%.10g %.8g %ld %.6f", p->time, p->cpp, p->n, (double)p->eps[0]);
  for (int k = 0; k < ns && k < WT_MAXSPECIES; k++) fprintf(f, " %.6f", (double)p->eps[1 + k]);
  fprintf(f, "\n");
  fflush(f);
}
