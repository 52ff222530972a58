/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** bench_internal.h — what bench.c and bench_against.c share: the
** options, the workloads by name, the progress line and the median.
*/
#ifndef DEMON_BENCH_INTERNAL_H
#define DEMON_BENCH_INTERNAL_H

#include <stdint.h>

#define BENCH_MAX_REPEATS 99

/* The command line, once read. */
typedef struct {
  double scale;            /* 1, or 0.1 with --quick */
  int repeats;             /* 0: each workload's own */
  uint64_t collisions;     /* timed collisions per repeat; 0: each workload's own */
  int json, quiet;
} bench_opts;

/* What the user sees while a benchmark runs, on stderr.  On a terminal
   one line is redrawn in place (\r); otherwise, so that logs stay
   readable, a plain line per step; with quiet, nothing. */
typedef struct {
  int tty, quiet;
  int width;               /* characters of the line drawn, to blank it */
} bench_progress;

void progress_init(bench_progress *p, int quiet);
/* On a terminal: "NAME  STEP  [####......]  40%" (no bar if fraction < 0). */
void progress_bar(bench_progress *p, const char *name, const char *step, double fraction);
/* Off a terminal: "demon bench: ..." on a line of its own. */
void progress_note(bench_progress *p, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* Blank the terminal line, before stdout prints a row of the table. */
void progress_clear(bench_progress *p);

/* The median of x[0..n-1] (n > 0); sorts x. */
double bench_median(double *x, int n);

/* The workloads, by index. */
int bench_nworkloads(void);
const char *bench_workload_name(int k);
int bench_workload_repeats(int k);

/* `demon bench --against OTHER`: chosen[k] for each workload (all zero:
   the default set).  Returns the exit status. */
int bench_against(const char *other, const int *chosen, const bench_opts *o);

#endif
