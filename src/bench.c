/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** bench.c — `demon bench`: disk-disk collisions per second on one core.
**
** Each workload is built, warmed up (so that the state is a typical one,
** not the initial lattice or Maxwellian), then run for a fixed number of
** collisions several times; the figure reported is the median over the
** repeats of collisions per second of CPU time (robust to a busy
** machine).  Also reported: events per collision (the cost of cell
** crossings, walls and stale predictions) and bytes per particle.
**
** Besides the table of workloads:
**   --scaling         the elastic gas at packing 0.3 from N = 10^3 to 10^6
**                     (where the particles stop fitting in the caches)
**   --against OTHER   this build against another, interleaved (bench_against.c)
**   --one             one repeat of one workload, one machine-readable line
**                     (what --against runs in each child)
*/
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "bench.h"
#include "bench_internal.h"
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

/* --scaling: the same gas at four sizes.  Each size runs about 2 x 10^6
   timed collisions, so that each point weighs the same and the whole
   curve takes about a minute; the warm-up shrinks per particle as N
   grows (the largest is the slowest to build and to warm). */
static const workload scaling[] = {
  {"N=1000", "elastic, periodic, packing 0.3", 1000, 0.3, 0, 50, 4000, 3},
  {"N=10000", "elastic, periodic, packing 0.3", 10000, 0.3, 0, 20, 400, 3},
  {"N=100000", "elastic, periodic, packing 0.3", 100000, 0.3, 0, 5, 40, 3},
  {"N=1000000", "elastic, periodic, packing 0.3", 1000000, 0.3, 0, 2, 4, 3},
};
enum { NSCALING = sizeof scaling / sizeof scaling[0] };

int bench_nworkloads(void) { return NWORK; }
const char *bench_workload_name(int k) { return workloads[k].name; }
int bench_workload_repeats(int k) { return workloads[k].repeats; }

static double cpu_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double bench_median(double *x, int n) {
  qsort(x, (size_t)n, sizeof x[0], cmp_double);
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* ** Progress *********************************************************** */

void progress_init(bench_progress *p, int quiet) {
  p->tty = isatty(STDERR_FILENO);
  p->quiet = quiet;
  p->width = 0;
}

void progress_bar(bench_progress *p, const char *name, const char *step, double fraction) {
  if (p->quiet || !p->tty) return;
  enum { BAR = 30 };
  char bar[BAR + 1] = "";
  int w;
  if (fraction >= 0) {
    int full = (int)(fraction * BAR + 0.5);
    for (int k = 0; k < BAR; k++) bar[k] = k < full ? '#' : '.';
    bar[BAR] = 0;
    w = fprintf(stderr, "\r%-8s %-14s [%s] %3.0f%%", name, step, bar, 100 * fraction);
  } else {
    w = fprintf(stderr, "\r%-8s %-14s", name, step);
  }
  /* Blank what a longer previous line left at the end. */
  if (w < p->width) fprintf(stderr, "%*s", p->width - w, "");
  if (w > p->width) p->width = w;
  fflush(stderr);
}

void progress_note(bench_progress *p, const char *fmt, ...) {
  if (p->quiet || p->tty) return;
  va_list ap;
  va_start(ap, fmt);
  fputs("demon bench: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  fflush(stderr);
}

void progress_clear(bench_progress *p) {
  if (p->quiet || !p->tty || !p->width) return;
  fprintf(stderr, "\r%*s\r", p->width, "");
  fflush(stderr);
  p->width = 0;
}

/* ** One workload ******************************************************* */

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

typedef struct {
  double rate, events_per_collision;
  size_t bytes;
  uint64_t collisions;       /* timed, over all repeats */
  double cpu;                /* seconds of CPU time, over all repeats */
} result;

/* Run `count` more collisions in slices, so that a terminal sees the bar
   move; only the engine's time is counted (*cpu), not the drawing. */
enum { SLICES = 20 };
static int run_timed(dm_sim *s, uint64_t count, bench_progress *p, const char *name,
                     const char *step, double *cpu) {
  uint64_t start = dm_totals_get(s)->collisions;
  dm_limits lim = {0};
  *cpu = 0;
  for (int k = 1; k <= SLICES; k++) {
    lim.collisions = start + count * (uint64_t)k / SLICES;
    if (lim.collisions == dm_totals_get(s)->collisions) continue;
    double t0 = cpu_seconds();
    dm_status st = dm_run(s, &lim);
    *cpu += cpu_seconds() - t0;
    if (st != DM_OK) return -1;
    progress_bar(p, name, step, (double)k / SLICES);
  }
  return 0;
}

static int repeats_of(const workload *w, const bench_opts *o) {
  return o->repeats ? o->repeats : w->repeats;
}

/* Collisions per repeat: the workload's length split over its repeats
   (--repeats changes the split, not the total), or --collisions. */
static uint64_t per_repeat(const workload *w, long n, const bench_opts *o) {
  if (o->collisions) return o->collisions;
  return (uint64_t)(w->run_per_particle * n / 2 * o->scale / repeats_of(w, o)) + 1;
}

static int measure(const workload *w, const bench_opts *o, bench_progress *p, result *out) {
  char err[DM_ERR_MAX], step[32];
  progress_bar(p, w->name, "building", -1);
  progress_note(p, "%s: %s: building, warming up", w->name, w->what);
  dm_sim *s = build(w, err, sizeof err);
  if (!s) {
    progress_clear(p);
    fprintf(stderr, "demon bench: %s: %s\n", w->name, err);
    return -1;
  }
  long n = dm_count(s);
  int repeats = repeats_of(w, o);
  double rates[BENCH_MAX_REPEATS], cpu;
  if (run_timed(s, (uint64_t)(w->warm_per_particle * n / 2 * o->scale) + 1, p, w->name, "warm-up",
                &cpu))
    goto fail;
  uint64_t ev0 = dm_totals_get(s)->events, co0 = dm_totals_get(s)->collisions;
  out->cpu = 0;
  for (int r = 0; r < repeats; r++) {
    uint64_t before = dm_totals_get(s)->collisions;
    snprintf(step, sizeof step, "repeat %d/%d", r + 1, repeats);
    if (run_timed(s, per_repeat(w, n, o), p, w->name, step, &cpu)) goto fail;
    rates[r] = (double)(dm_totals_get(s)->collisions - before) / (cpu > 0 ? cpu : 1e-9);
    out->cpu += cpu;
    progress_note(p, "%s: repeat %d/%d: %.4g collisions/s", w->name, r + 1, repeats, rates[r]);
  }
  out->rate = bench_median(rates, repeats);
  out->collisions = dm_totals_get(s)->collisions - co0;
  out->events_per_collision = (double)(dm_totals_get(s)->events - ev0) / (double)out->collisions;
  out->bytes = dm_bytes_per_particle(s);
  progress_clear(p);
  dm_free(s);
  return 0;
fail:
  progress_clear(p);
  fprintf(stderr, "demon bench: %s: %s\n", w->name, dm_error(s));
  dm_free(s);
  return -1;
}

/* ** The reports ******************************************************** */

/* The table (or JSON object) of the chosen workloads.  The JSON is what
   older builds print too: bench_against.c reads it from them. */
static int report_workloads(const int *chosen, int any, const bench_opts *o, bench_progress *p) {
  if (!o->json)
    printf("search: %s\n%-8s %14s %12s %10s\n", dm_simd_name(), "workload", "collisions/s",
           "events/coll", "bytes/part");
  else printf("{\n  \"search\": \"%s\",", dm_simd_name());
  fflush(stdout);
  int first = 1, status = 0;
  for (int k = 0; k < NWORK; k++) {
    if (any && !chosen[k]) continue;
    result r;
    if (measure(&workloads[k], o, p, &r)) { status = 1; continue; }
    if (o->json)
      printf("%s\n  \"%s\": {\"collisions_per_s\": %.6g, \"events_per_collision\": %.4g, "
             "\"bytes_per_particle\": %zu}", first ? "" : ",", workloads[k].name, r.rate,
             r.events_per_collision, r.bytes);
    else
      printf("%-8s %14.4g %12.3f %10zu\n", workloads[k].name, r.rate, r.events_per_collision,
             r.bytes);
    fflush(stdout);
    first = 0;
  }
  if (o->json) printf("\n}\n");
  return status;
}

/* --one: a single repeat of one workload, as one line of key=value
   fields after a tag and a format version (bench_against.c parses it). */
static int report_one(int k, const bench_opts *o, bench_progress *p) {
  bench_opts one = *o;
  one.repeats = 1;
  result r;
  if (measure(&workloads[k], &one, p, &r)) return 1;
  printf("bench-one 1 workload=%s collisions=%llu cpu_s=%.6g collisions_per_s=%.6g "
         "events_per_collision=%.4g bytes_per_particle=%zu\n",
         workloads[k].name, (unsigned long long)r.collisions, r.cpu, r.rate,
         r.events_per_collision, r.bytes);
  return 0;
}

/* --scaling: collisions/s against N, and the ratio to the smallest N —
   where it drops, the particles and cells no longer fit in a cache. */
static int report_scaling(const bench_opts *o, bench_progress *p) {
  if (o->json) printf("{");
  else printf("elastic gas, packing 0.3, periodic; median of repeats, CPU time; search: %s\n"
              "%-9s %14s %12s %10s %10s\n", dm_simd_name(), "N", "collisions/s", "events/coll",
              "bytes/part", "ratio");
  fflush(stdout);
  double base = 0;
  int status = 0;
  for (int k = 0; k < NSCALING; k++) {
    result r;
    if (measure(&scaling[k], o, p, &r)) { status = 1; continue; }
    if (k == 0) base = r.rate;
    double ratio = base > 0 ? r.rate / base : NAN;
    if (o->json)
      printf("%s\n  \"%ld\": {\"collisions_per_s\": %.6g, \"events_per_collision\": %.4g, "
             "\"bytes_per_particle\": %zu, \"ratio\": %.4g}", k ? "," : "", scaling[k].n, r.rate,
             r.events_per_collision, r.bytes, ratio);
    else
      printf("%-9ld %14.4g %12.3f %10zu %10.3f\n", scaling[k].n, r.rate, r.events_per_collision,
             r.bytes, ratio);
    fflush(stdout);
  }
  if (o->json) printf("\n}\n");
  return status;
}

/* ** The command line *************************************************** */

static void usage(FILE *f) {
  fprintf(f,
          "usage: demon bench [OPTIONS] [WORKLOAD...]\n"
          "       demon bench --scaling [OPTIONS]\n"
          "       demon bench --against OTHER_DEMON [OPTIONS] [WORKLOAD...]\n"
          "Disk-disk collisions per second on one core (median of repeats, CPU time).\n"
          "Workloads (all of them if none is named):\n");
  for (int k = 0; k < NWORK; k++) fprintf(f, "  %-7s %s\n", workloads[k].name, workloads[k].what);
  fprintf(f,
          "Options:\n"
          "  --json           the figures as a JSON object on stdout\n"
          "  --quick          a tenth of the collisions (rougher figures)\n"
          "  --repeats R      R repeats (1..%d) instead of each workload's own; with\n"
          "                   --against, R rounds of the two builds\n"
          "  --collisions K   K timed collisions per repeat (the warm-up is unchanged)\n"
          "  --quiet          no progress on stderr\n"
          "  --scaling        the elastic gas at packing 0.3, N = 10^3 .. 10^6 (about a\n"
          "                   minute): collisions/s, bytes/particle, ratio to N = 10^3\n"
          "  --against OTHER  this build and the demon OTHER, interleaved run by run,\n"
          "                   each in a process of its own: both medians and the\n"
          "                   median of the ratios this/other, both on the core it starts\n"
          "                   on (taskset chooses it).  A demon OTHER older than\n"
          "                   --one runs whole (OTHER bench --json WORKLOAD) each round\n"
          "  --one            one repeat of one workload, printed as one line\n"
          "                   \"bench-one 1 workload=... collisions_per_s=...\" (for\n"
          "                   --against and tests/perf/instructions.sh)\n"
          "Progress goes to stderr: a bar on a terminal, a line per step otherwise.\n"
          "See docs/performance.md.\n",
          BENCH_MAX_REPEATS);
}

static int find_workload(const char *name) {
  for (int k = 0; k < NWORK; k++)
    if (!strcmp(name, workloads[k].name)) return k;
  return -1;
}

/* A whole number in [lo, hi] for option `opt`, or -1 with a message. */
static long long parse_count(const char *opt, const char *text, long long lo, long long hi) {
  char *end;
  long long v = text ? strtoll(text, &end, 10) : 0;
  if (!text || *end || end == text || v < lo || v > hi) {
    fprintf(stderr, "demon bench: %s: expected a whole number from %lld to %lld, got '%s'\n", opt,
            lo, hi, text ? text : "(nothing)");
    return -1;
  }
  return v;
}

typedef struct {
  bench_opts o;
  int chosen[NWORK], any, scaling, one;
  const char *against;
} command_line;

/* Returns -1 to go on, else the exit status (--help, a mistake). */
static int parse(int argc, char **argv, command_line *c) {
  memset(c, 0, sizeof *c);
  c->o.scale = 1;
  for (int a = 1; a < argc; a++) {
    const char *s = argv[a];
    long long v;
    if (!strcmp(s, "--json")) c->o.json = 1;
    else if (!strcmp(s, "--quick")) c->o.scale = 0.1;
    else if (!strcmp(s, "--quiet")) c->o.quiet = 1;
    else if (!strcmp(s, "--scaling")) c->scaling = 1;
    else if (!strcmp(s, "--one")) c->one = 1;
    else if (!strcmp(s, "--help") || !strcmp(s, "-h")) { usage(stdout); return 0; }
    else if (!strcmp(s, "--repeats")) {
      if ((v = parse_count(s, a + 1 < argc ? argv[++a] : NULL, 1, BENCH_MAX_REPEATS)) < 0) return 2;
      c->o.repeats = (int)v;
    } else if (!strcmp(s, "--collisions")) {
      if ((v = parse_count(s, a + 1 < argc ? argv[++a] : NULL, 1, (long long)1e15)) < 0) return 2;
      c->o.collisions = (uint64_t)v;
    } else if (!strcmp(s, "--against")) {
      if (a + 1 >= argc) {
        fprintf(stderr, "demon bench: --against needs the path of another demon build\n");
        return 2;
      }
      c->against = argv[++a];
    } else {
      int k = find_workload(s);
      if (k < 0) {
        fprintf(stderr, "demon bench: unknown workload '%s'\n", s);
        usage(stderr);
        return 2;
      }
      c->chosen[k] = c->any = 1;
    }
  }
  return -1;
}

/* The options that do not go together. */
static int check(const command_line *c) {
  int nchosen = 0;
  for (int k = 0; k < NWORK; k++) nchosen += c->chosen[k];
  const char *clash = NULL;
  if (c->scaling + c->one + (c->against != NULL) > 1)
    clash = "--scaling, --against and --one go one at a time";
  else if (c->scaling && c->any) clash = "--scaling runs its own gas: name no workload";
  else if (c->one && nchosen != 1) clash = "--one runs exactly one workload: name it";
  else if (c->one && c->o.repeats) clash = "--one runs one repeat: --repeats does not apply";
  else if (c->against && c->o.json) clash = "--against prints a table only (no --json)";
  if (!clash) return 0;
  fprintf(stderr, "demon bench: %s\n", clash);
  return 2;
}

int demon_bench(int argc, char **argv) {
  command_line c;
  int st = parse(argc, argv, &c);
  if (st >= 0) return st;
  if ((st = check(&c))) return st;
  bench_progress p;
  progress_init(&p, c.o.quiet || c.one);   /* a child of --against: its parent reports */
  if (c.against) return bench_against(c.against, c.chosen, &c.o);
  if (c.scaling) return report_scaling(&c.o, &p);
  if (c.one) {
    int k = 0;
    while (!c.chosen[k]) k++;
    return report_one(k, &c.o, &p);
  }
  return report_workloads(c.chosen, c.any, &c.o, &p);
}
