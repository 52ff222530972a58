/*
** bench.c — `demon bench`: disk-disk collisions per second on one core.
**
** Each workload is built, warmed up (so that the state is a typical one,
** not the initial lattice or Maxwellian), then run for a fixed number of
** collisions several times; the figure reported is the median over the
** repeats of collisions per second of CPU time (robust to a busy
** machine).  Also reported: events per collision (the cost of cell
** crossings, walls and stale predictions) and bytes per particle.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "bench.h"
#include "demon.h"

typedef struct {
  const char *name, *what;
  long n;
  double packing;
  int paper;                 /* the paper's two-compartment mixture */
  double warm_per_particle, run_per_particle;
  int repeats;
} workload;

static const workload workloads[] = {
  {"paper", "N=1000 mixture 3:1, packing 0.015, alpha 0.9, saw-tooth, separator", 1000, 0.015, 1,
   50, 2000, 5},
  {"dilute", "N=1024 elastic, periodic, packing 0.015", 1024, 0.015, 0, 50, 2000, 5},
  {"dense", "N=1024 elastic, periodic, packing 0.3", 1024, 0.3, 0, 50, 4000, 5},
  {"large", "N=1000000 elastic, periodic, packing 0.3", 1000000, 0.3, 0, 1, 4, 3},
};
enum { NWORK = sizeof workloads / sizeof workloads[0] };

static double cpu_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static dm_sim *build(const workload *w, char *err, size_t errlen) {
  dm_species sp[2];
  memset(sp, 0, sizeof sp);
  int ns = w->paper ? 2 : 1;
  for (int k = 0; k < ns; k++) {
    snprintf(sp[k].name, sizeof sp[k].name, "%s", w->paper ? (k ? "light" : "heavy") : "disk");
    sp[k].mass = w->paper && k == 0 ? 3 : 1;
    sp[k].diameter = 1;
    sp[k].count = w->n / ns;
  }
  double alpha[4] = {1, 1, 1, 1};
  if (w->paper) alpha[0] = alpha[1] = alpha[2] = alpha[3] = 0.9;
  double side = sqrt((double)w->n * DM_PI / 4 / w->packing);   /* aspect 1 */
  dm_config c;
  memset(&c, 0, sizeof c);
  c.nspecies = ns;
  c.species = sp;
  c.width = c.height = side;
  c.restitution = alpha;
  c.temperature = 1;
  c.seed = 1;
  dm_separator sep = {0.5 * side, 0.4 * side, side};
  for (int k = 0; k < DM_NSIDES; k++) c.walls[k].kind = w->paper ? DM_WALL_ELASTIC : DM_WALL_PERIODIC;
  if (w->paper) {
    c.walls[DM_BOTTOM].kind = c.walls[DM_TOP].kind = DM_WALL_SAWTOOTH;
    c.walls[DM_BOTTOM].v0 = c.walls[DM_TOP].v0 = 1;
    c.nseparators = 1;
    c.separators = &sep;
  }
  return dm_new(&c, err, errlen);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

typedef struct {
  double rate, events_per_collision;
  size_t bytes;
} result;

static int measure(const workload *w, double scale, result *out) {
  char err[DM_ERR_MAX];
  dm_sim *s = build(w, err, sizeof err);
  if (!s) {
    fprintf(stderr, "demon bench: %s: %s\n", w->name, err);
    return -1;
  }
  long n = dm_count(s);
  dm_limits lim = {0};
  lim.collisions = dm_totals_get(s)->collisions + (uint64_t)(w->warm_per_particle * n / 2 * scale) + 1;
  if (dm_run(s, &lim) != DM_OK) goto fail;
  double rates[16];
  uint64_t ev0 = dm_totals_get(s)->events, co0 = dm_totals_get(s)->collisions;
  for (int r = 0; r < w->repeats; r++) {
    uint64_t before = dm_totals_get(s)->collisions;
    lim.collisions = before + (uint64_t)(w->run_per_particle * n / 2 * scale / w->repeats) + 1;
    double t0 = cpu_seconds();
    if (dm_run(s, &lim) != DM_OK) goto fail;
    double dt = cpu_seconds() - t0;
    rates[r] = (double)(dm_totals_get(s)->collisions - before) / (dt > 0 ? dt : 1e-9);
  }
  qsort(rates, (size_t)w->repeats, sizeof rates[0], cmp_double);
  out->rate = rates[w->repeats / 2];
  out->events_per_collision = (double)(dm_totals_get(s)->events - ev0) /
                              (double)(dm_totals_get(s)->collisions - co0);
  out->bytes = dm_bytes_per_particle(s);
  dm_free(s);
  return 0;
fail:
  fprintf(stderr, "demon bench: %s: %s\n", w->name, dm_error(s));
  dm_free(s);
  return -1;
}

static void usage(FILE *f) {
  fprintf(f, "usage: demon bench [--json] [--quick] [WORKLOAD...]\n"
             "Disk-disk collisions per second on one core (median of repeats, CPU time).\n"
             "Workloads:\n");
  for (int k = 0; k < NWORK; k++) fprintf(f, "  %-7s %s\n", workloads[k].name, workloads[k].what);
  fprintf(f, "--quick runs a tenth of the collisions (rougher figures).\n");
}

int demon_bench(int argc, char **argv) {
  int json = 0, chosen[NWORK] = {0}, any = 0;
  double scale = 1;
  for (int a = 1; a < argc; a++) {
    if (!strcmp(argv[a], "--json")) json = 1;
    else if (!strcmp(argv[a], "--quick")) scale = 0.1;
    else if (!strcmp(argv[a], "--help") || !strcmp(argv[a], "-h")) { usage(stdout); return 0; }
    else {
      int k;
      for (k = 0; k < NWORK && strcmp(argv[a], workloads[k].name); k++) {}
      if (k == NWORK) {
        fprintf(stderr, "demon bench: unknown workload '%s'\n", argv[a]);
        usage(stderr);
        return 2;
      }
      chosen[k] = any = 1;
    }
  }
  if (!json) printf("%-8s %14s %12s %10s\n", "workload", "collisions/s", "events/coll", "bytes/part");
  else printf("{");
  int first = 1, status = 0;
  for (int k = 0; k < NWORK; k++) {
    if (any && !chosen[k]) continue;
    result r;
    if (measure(&workloads[k], scale, &r)) { status = 1; continue; }
    if (json)
      printf("%s\n  \"%s\": {\"collisions_per_s\": %.6g, \"events_per_collision\": %.4g, "
             "\"bytes_per_particle\": %zu}", first ? "" : ",", workloads[k].name, r.rate,
             r.events_per_collision, r.bytes);
    else
      printf("%-8s %14.4g %12.3f %10zu\n", workloads[k].name, r.rate, r.events_per_collision,
             r.bytes);
    fflush(stdout);
    first = 0;
  }
  if (json) printf("\n}\n");
  return status;
}
