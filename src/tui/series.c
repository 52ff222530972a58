/*
** series.c — what the view remembers of ε: the points of the strip
** chart (one a frame), the histogram (one sample every collision per
** particle, since the last change) and the --record file.
*/
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "tui.h"

/* ** The strip chart's points ****************************************** */

void ser_push(ser_ring *r, const ser_point *p) {
  ser_point *q = &r->p[r->head];
  *q = *p;
  q->mark = (unsigned char)r->pending_mark;
  r->pending_mark = 0;
  r->pushed++;
  r->head = (r->head + 1) % SER_CAP;
  if (r->count < SER_CAP) r->count++;
}

const ser_point *ser_get(const ser_ring *r, int k) {
  if (k < 0 || k >= r->count) return NULL;
  return &r->p[(r->head - 1 - k + 2 * SER_CAP) % SER_CAP];
}

/* One marker per burst: ten presses of `a` in two seconds are one
   change to the eye, and ten dotted lines would hide the curve. */
void ser_mark(ser_ring *r) {
  int burst = r->last_change >= 0 && r->pushed - r->last_change < SER_BURST;
  r->last_change = r->pushed;
  if (!burst) r->pending_mark = 1;
}

void ser_clear(ser_ring *r) {
  r->head = r->count = 0;
  r->pending_mark = 0;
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
