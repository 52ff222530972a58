/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** bench_against.c — `demon bench --against OTHER`: this build against
** another one, on the same machine at the same moment.
**
** A busy machine changes the speed of both builds alike only if they run
** at the same time, so the two alternate: round k runs workload w once in
** this build, once in OTHER (the order flips every round, so that a drift
** favours neither), each in a fresh process of its own — this build too,
** so that neither inherits the other's heap or caches.  The figure is the
** median over rounds of the ratio of the two rates of one round.
**
** Both builds run on one core: the one this process starts on, to which
** it binds itself (and so its children) where the system allows it.  The
** cores of a virtual machine need not run at one speed (docs/performance.md
** measured one 40 % slower than the other for an afternoon), and a
** comparison whose processes landed on either would measure the cores.
** `taskset -c K demon bench --against ...` chooses the core.
**
** Builds that know `bench --one` print one line per run.  Older ones only
** know `bench --json WORKLOAD`, which runs all the workload's repeats and
** prints their median; then each round runs that whole, in both builds
** alike.  `OTHER bench --help` tells which: only the newer lists --one.
*/
#define _GNU_SOURCE        /* sched_getcpu, sched_setaffinity */
#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "bench_internal.h"
#include "demon.h"

typedef enum { RUN_ONE, RUN_WHOLE } interface;

/* What a child printed, and how it ended. */
typedef struct {
  char out[16384], err[1024];
  int status;                /* exit status, 128 + N for signal N */
} child_output;

/* Read fd to its end, keeping the first len - 1 bytes (NUL-terminated). */
static void slurp(int fd, char *buf, size_t len) {
  size_t used = 0;
  char sink[4096];
  for (;;) {
    char *to = used + 1 < len ? buf + used : sink;
    size_t room = used + 1 < len ? len - 1 - used : sizeof sink;
    ssize_t got = read(fd, to, room);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    if (to == buf + used) used += (size_t)got;
  }
  buf[used] = 0;
}

/* Run argv (argv[0] a path) with stdout in a pipe and stderr in a
   temporary file, and wait for it.  -1 if it could not even start. */
static int run_child(char *const argv[], child_output *c) {
  int fd[2];
  FILE *err = tmpfile();
  if (!err || pipe(fd)) {
    if (err) fclose(err);
    snprintf(c->err, sizeof c->err, "cannot make a pipe or a temporary file: %s", strerror(errno));
    return -1;
  }
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid < 0) {
    snprintf(c->err, sizeof c->err, "cannot fork: %s", strerror(errno));
    close(fd[0]), close(fd[1]), fclose(err);
    return -1;
  }
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    dup2(fileno(err), STDERR_FILENO);
    close(fd[0]), close(fd[1]);
    execv(argv[0], argv);
    fprintf(stderr, "cannot execute %s: %s\n", argv[0], strerror(errno));
    _exit(127);
  }
  close(fd[1]);
  slurp(fd[0], c->out, sizeof c->out);
  close(fd[0]);
  int ws;
  while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {}
  c->status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
  rewind(err);
  size_t n = fread(c->err, 1, sizeof c->err - 1, err);
  c->err[n] = 0;
  fclose(err);
  return 0;
}

/* The first line of text, for a message. */
static const char *first_line(const char *text, char *buf, size_t len) {
  while (*text == '\n' || *text == '\r') text++;
  size_t n = strcspn(text, "\r\n");
  snprintf(buf, len, "%.*s", (int)(n < len ? n : len - 1), text);
  return *buf ? buf : "(nothing)";
}

/* Is path something we can run?  Explains why not. */
static int check_executable(const char *path) {
  struct stat st;
  const char *why = NULL;
  if (stat(path, &st)) why = strerror(errno);
  else if (S_ISDIR(st.st_mode)) why = "it is a directory";
  else if (access(path, X_OK)) why = strerror(errno);
  if (!why) return 0;
  fprintf(stderr, "demon bench: --against %s: cannot execute it (%s); expected the path of "
                  "another build of demon, e.g. ../main/build/demon\n", path, why);
  return -1;
}

/* Which interface OTHER speaks, from its `bench --help`. */
static int probe(const char *path, interface *how) {
  char *argv[] = {(char *)path, "bench", "--help", NULL}, line[200];
  child_output c;
  if (run_child(argv, &c)) {
    fprintf(stderr, "demon bench: --against %s: %s\n", path, c.err);
    return -1;
  }
  if (strstr(c.out, "usage: demon bench")) {
    *how = strstr(c.out, "--one") ? RUN_ONE : RUN_WHOLE;
    return 0;
  }
  fprintf(stderr,
          "demon bench: --against %s: `%s bench --help` did not print demon bench's usage "
          "(exit status %d; it printed: %s); expected a build of demon\n",
          path, path, c.status, first_line(*c.out ? c.out : c.err, line, sizeof line));
  return -1;
}

/* ** One run ************************************************************ */

/* The rate in a `bench-one 1 ...` line of text, or -1. */
static double parse_one(const char *out, const char *name) {
  char want[64];
  snprintf(want, sizeof want, " workload=%s ", name);
  for (const char *l = strstr(out, "bench-one 1 "); l; l = strstr(l + 1, "bench-one 1 ")) {
    const char *end = l + strcspn(l, "\n"), *r = strstr(l, " collisions_per_s=");
    const char *w = strstr(l, want);
    if (w && w < end && r && r < end) return strtod(r + strlen(" collisions_per_s="), NULL);
  }
  return -1;
}

/* The rate of workload `name` in the JSON object of `bench --json`:
   "name": {"collisions_per_s": RATE, ...}, or -1. */
static double parse_json(const char *out, const char *name) {
  char key[64];
  snprintf(key, sizeof key, "\"%s\":", name);
  const char *k = strstr(out, key);
  if (!k) return -1;
  const char *r = strstr(k, "\"collisions_per_s\":");
  const char *close = strchr(k, '}');
  if (!r || !close || r > close) return -1;
  char *end;
  double v = strtod(r + strlen("\"collisions_per_s\":"), &end);
  return end == r + strlen("\"collisions_per_s\":") ? -1 : v;
}

/* One run of workload `name` by the build at `exe`: its rate, or -1
   after a message that names the command and what was expected. */
static double run_once(const char *exe, interface how, const char *name, const bench_opts *o) {
  char collisions[32], *argv[10], cmd[600], line[200];
  int n = 0;
  argv[n++] = (char *)exe;
  argv[n++] = "bench";
  argv[n++] = how == RUN_ONE ? "--one" : "--json";
  if (o->scale < 1) argv[n++] = "--quick";
  if (how == RUN_ONE && o->collisions) {
    snprintf(collisions, sizeof collisions, "%llu", (unsigned long long)o->collisions);
    argv[n++] = "--collisions";
    argv[n++] = collisions;
  }
  argv[n++] = (char *)name;
  argv[n] = NULL;
  cmd[0] = 0;
  for (int k = 0; k < n; k++)
    snprintf(cmd + strlen(cmd), sizeof cmd - strlen(cmd), "%s%s", k ? " " : "", argv[k]);
  child_output c;
  if (run_child(argv, &c)) {
    fprintf(stderr, "demon bench: --against: `%s`: %s\n", cmd, c.err);
    return -1;
  }
  double rate = how == RUN_ONE ? parse_one(c.out, name) : parse_json(c.out, name);
  if (rate > 0 && c.status == 0) return rate;
  fprintf(stderr,
          "demon bench: --against: `%s` printed nothing parsable (exit status %d); expected %s. "
          "It printed: %s\n",
          cmd, c.status,
          how == RUN_ONE ? "a line \"bench-one 1 workload=... collisions_per_s=...\""
                         : "a JSON object with \"WORKLOAD\": {\"collisions_per_s\": ...}",
          first_line(*c.out ? c.out : c.err, line, sizeof line));
  return -1;
}

/* ** The comparison ***************************************************** */

typedef struct {
  const char *self, *other;
  interface how;
  const bench_opts *o;
  bench_progress *p;
} pair;

/* Round after round of workload k in both builds; prints its row. */
static int compare(const pair *b, int k) {
  const char *name = bench_workload_name(k);
  int rounds = b->o->repeats ? b->o->repeats : b->how == RUN_ONE ? bench_workload_repeats(k) : 3;
  double mine[BENCH_MAX_REPEATS], theirs[BENCH_MAX_REPEATS], ratio[BENCH_MAX_REPEATS];
  char step[40];
  for (int r = 0; r < rounds; r++) {
    for (int turn = 0; turn < 2; turn++) {
      int other_now = (turn + r) % 2;        /* round 0: this first, round 1: other first */
      snprintf(step, sizeof step, "round %d/%d %s", r + 1, rounds, other_now ? "other" : "this");
      progress_bar(b->p, name, step, (double)(2 * r + turn) / (2 * rounds));
      double v = run_once(other_now ? b->other : b->self, b->how, name, b->o);
      if (v < 0) return -1;
      *(other_now ? &theirs[r] : &mine[r]) = v;
    }
    ratio[r] = mine[r] / theirs[r];
    progress_note(b->p, "%s: round %d/%d: this %.4g, other %.4g collisions/s, ratio %.3f", name,
                  r + 1, rounds, mine[r], theirs[r], ratio[r]);
  }
  double lo = ratio[0], hi = ratio[0];
  for (int r = 1; r < rounds; r++) {
    if (ratio[r] < lo) lo = ratio[r];
    if (ratio[r] > hi) hi = ratio[r];
  }
  double m = bench_median(mine, rounds), t = bench_median(theirs, rounds);
  progress_clear(b->p);
  printf("%-8s %12.4g %12.4g %10.3f %9.3f %9.3f %6d\n", name, m, t, bench_median(ratio, rounds),
         lo, hi, rounds);
  fflush(stdout);
  return 0;
}

/* Bind this process (and so the builds it starts) to the core it runs
   on.  The core, or -1 where it cannot (then the system places each run,
   as it would have). */
static int pin_to_this_core(void) {
#if defined(__linux__)
  int cpu = sched_getcpu();
  if (cpu < 0) return -1;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  return sched_setaffinity(0, sizeof one, &one) == 0 ? cpu : -1;
#else
  return -1;
#endif
}

int bench_against(const char *other, const int *chosen, const bench_opts *o) {
  static char self[4096];
  ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) {
    fprintf(stderr, "demon bench: --against: cannot find this program's own path "
                    "(/proc/self/exe: %s)\n", strerror(errno));
    return 1;
  }
  self[len] = 0;
  bench_progress p;
  progress_init(&p, o->quiet);
  pair b = {self, other, RUN_ONE, o, &p};
  if (check_executable(other) || probe(other, &b.how)) return 1;
  if (b.how == RUN_WHOLE && o->collisions)
    fprintf(stderr, "demon bench: --against %s: it predates --collisions, so neither build "
                    "gets it\n", other);
  int cpu = pin_to_this_core();
  printf("this:  %s (search: %s)\nother: %s%s\n", self, dm_simd_name(), other,
         b.how == RUN_WHOLE ? " (an older build: each round runs `bench --json WORKLOAD` whole, "
                              "in both)" : "");
  if (cpu >= 0) printf("core:  %d (both builds)\n", cpu);
  else printf("core:  any (this system does not bind a process to a core)\n");
  printf("%-8s %12s %12s %10s %9s %9s %6s\n", "workload", "this_coll/s", "other_coll/s",
         "this/other", "min", "max", "rounds");
  fflush(stdout);
  int any = 0, status = 0;
  for (int k = 0; k < bench_nworkloads(); k++) any |= chosen[k];
  for (int k = 0; k < bench_nworkloads(); k++)
    if ((!any || chosen[k]) && compare(&b, k)) {
      progress_clear(&p);
      status = 1;
    }
  return status;
}
