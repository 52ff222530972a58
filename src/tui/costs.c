/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** costs.c — where the frame loop's time goes (--stats FILE).
**
** The loop adds up the wall time it spends computing (dm_run), taking
** the histogram's samples, drawing and waiting for keys; at the end the
** file gets these with the collisions computed, the CPU time, and the
** time spent waiting for a CPU (the runqueue, from /proc/self/schedstat
** where Linux gives it): on a shared machine, collisions per second of
** (wall - runqueue) is the rate the view would reach alone, and the
** engine's own rate is the yardstick (docs/watch.md, tests/perf/watch_cost.sh).
*/
#include <stdio.h>
#include <sys/resource.h>
#include "tui.h"

double cost_cpu_seconds(void) {
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
         1e-6 * (double)ru.ru_stime.tv_usec;
}

/* Seconds spent runnable but waiting for a CPU; 0 where unknown. */
static double runqueue_seconds(void) {
  FILE *f = fopen("/proc/self/schedstat", "r");
  if (f == NULL) return 0;
  unsigned long long on_cpu = 0, waiting = 0;
  int n = fscanf(f, "%llu %llu", &on_cpu, &waiting);
  fclose(f);
  return n == 2 ? 1e-9 * (double)waiting : 0;
}

void cost_begin(wt_state *w) {
  wt_costs *c = &w->cost;
  c->compute = c->draw = c->keys = c->sample = 0;
  c->runs = 0;
  c->wall0 = term_now();
  c->cpu0 = cost_cpu_seconds();
  c->runq0 = runqueue_seconds();
  c->frame0 = w->frame;
  c->coll0 = w->sim ? dm_totals_get(w->sim)->collisions : 0;
  c->sim0 = w->sim;
}

int cost_open(wt_state *w) {
  if (w->stats_path == NULL) return 0;
  w->stats = fopen(w->stats_path, "w");
  return w->stats ? 0 : -1;
}

int cost_write(wt_state *w) {
  FILE *f = w->stats;
  if (f == NULL) return 0;
  w->stats = NULL;
  const wt_costs *c = &w->cost;
  double wall = term_now() - c->wall0;
  double runq = runqueue_seconds() - c->runq0, cpu = cost_cpu_seconds() - c->cpu0;
  uint64_t coll = w->sim && w->sim == c->sim0 ? dm_totals_get(w->sim)->collisions - c->coll0 : 0;
  fprintf(f, "# demon watch --stats: where the frame loop's time went (seconds of wall time)\n");
  fprintf(f, "frames %ld\nn %ld\ncollisions %llu\nwall %.6f\n", w->frame - c->frame0,
          w->sim ? dm_count(w->sim) : 0L, (unsigned long long)coll, wall);
  fprintf(f, "compute %.6f\nsample %.6f\ndraw %.6f\nkeys %.6f\nother %.6f\n", c->compute, c->sample, c->draw,
          c->keys, wall - c->compute - c->sample - c->draw - c->keys);
  fprintf(f, "runs %ld\n", c->runs);                /* slices: the engine was called this often */
  fprintf(f, "cpu %.6f\nrunq %.6f\n", cpu, runq);
  /* the rate per second of wall time, and per second it was not kept
     from a CPU by other processes: what it would reach alone */
  fprintf(f, "rate_wall %.0f\nrate_alone %.0f\n", wall > 0 ? (double)coll / wall : 0,
          wall - runq > 0 ? (double)coll / (wall - runq) : 0);
  return fclose(f) == 0 ? 0 : -1;
}
