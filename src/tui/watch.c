/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** watch.c — `demon watch`: the command line and the frame loop (the
** keys are keys.c's).
**
** Each frame (WT_FRAME seconds) advances the simulation by the speed
** setting, computing until the frame's end less the time drawing takes
** (or a key is waiting), draws the screen, then waits for keys until the
** frame's time is up; a key is acted on and shown at once.  At speed max
** the wait is nearly nothing: the view computes all but its drawing.
** --frames K stops after K frames (for tests and recordings), --stats
** says where the time went, --cast records the screen.
*/
#include <curses.h>
#include <errno.h>
#include <lauxlib.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tui.h"
#include "watch.h"

#define EXIT_USAGE 2
#define DRAW_MARGIN 0.002              /* seconds left over for the frame's end */
#define DEFAULT_SPEED 6                /* adv_speeds[6] = 100 per second */
#define USAGE_WIDTH 76                 /* columns of the usage's lines */

/* ** The command line *************************************************** */

static void usage(FILE *f) {
  fprintf(f,
    "usage: demon watch [OPTIONS] SCRIPT.lua [ARGS...]\n"
    "The live terminal view: the script builds a simulation and returns it\n"
    "(or { sim = sim, title = \"...\", caption = \"...\", keys = { ... } });\n"
    "watch shows it running.\n"
    "options (anywhere before a `--`; the other arguments go to the script):\n"
    "  --frames K     draw K frames, then exit (tests, recordings)\n"
    "  --record FILE  write the eps series shown, one row per frame\n"
    "  --stats FILE   at the end, where the frame loop's time went\n"
    "  --cast FILE    record what the view shows (asciicast v2: asciinema play FILE)\n"
    "  --view V       the picture of the box: dots, grains or density (default: by size)\n"
    "  --speed S      start at S collisions per particle per second (or max)\n"
    "  --ascii        no UTF-8 (ASCII pictures), even if the terminal has it\n"
    "  --mono         no colours (as with NO_COLOR set)\n"
    "  --help         this text\n");
  keys_usage(f, USAGE_WIDTH);
  fprintf(f, "See docs/watch.md.\n");
}

static int bad(const char *msg, const char *arg) {
  fprintf(stderr, "demon watch: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
  usage(stderr);
  return EXIT_USAGE;
}

/* The speed level nearest to "S" (or max); -1 if S is no speed. */
static int speed_level(const char *s) {
  if (strcmp(s, "max") == 0) return ADV_MAX;
  char *end;
  double v = strtod(s, &end);
  if (end == s || *end || !(v > 0)) return -1;
  int best = 0;
  for (int i = 0; i < ADV_MAX; i++)
    if (fabs(log(adv_speeds[i] / v)) < fabs(log(adv_speeds[best] / v))) best = i;
  return best;
}

/* The picture --view names, or -1. */
static int view_named(const char *s) {
  static const char *const names[WT_NVIEWS] = {"dots", "grains", "density"};
  for (int k = 0; k < WT_NVIEWS; k++)
    if (strcmp(s, names[k]) == 0) return k;
  return -1;
}

/* Known options are taken wherever they are (until `--`); the rest is
   the script and its arguments.  Returns -1 after --help, or the exit
   status of a mistake (> 0), or 0. */
static int parse(wt_state *w, int argc, char **argv) {
  int dashdash = 0;
  w->args = calloc((size_t)argc + 1, sizeof *w->args);
  if (w->args == NULL) return 1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    int opt = !dashdash && a[0] == '-' && a[1] != '\0';
    if (opt && strcmp(a, "--") == 0) {
      dashdash = 1;
    } else if (opt && (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0)) {
      usage(stdout);
      return -1;
    } else if (opt && strcmp(a, "--frames") == 0) {
      char *end;
      if (i + 1 >= argc) return bad("--frames needs a number of frames", NULL);
      w->frames_max = strtol(argv[++i], &end, 10);
      if (*end || w->frames_max <= 0) return bad("--frames needs a number > 0, got", argv[i]);
    } else if (opt && strcmp(a, "--record") == 0) {
      if (i + 1 >= argc) return bad("--record needs a file name", NULL);
      w->record_path = argv[++i];
    } else if (opt && strcmp(a, "--view") == 0) {
      if (i + 1 >= argc) return bad("--view needs a picture: dots, grains or density", NULL);
      w->view = view_named(argv[++i]);
      if (w->view < 0) return bad("--view needs dots, grains or density, got", argv[i]);
      w->view_chosen = 1;
    } else if (opt && strcmp(a, "--cast") == 0) {
      if (i + 1 >= argc) return bad("--cast needs a file name", NULL);
      w->cast_path = argv[++i];
    } else if (opt && strcmp(a, "--stats") == 0) {
      if (i + 1 >= argc) return bad("--stats needs a file name", NULL);
      w->stats_path = argv[++i];
    } else if (opt && strcmp(a, "--speed") == 0) {
      if (i + 1 >= argc) return bad("--speed needs a speed", NULL);
      w->speed = speed_level(argv[++i]);
      if (w->speed < 0) return bad("--speed needs collisions per particle per second > 0, or max, got", argv[i]);
    } else if (opt && strcmp(a, "--ascii") == 0) {
      w->force_ascii = 1;
    } else if (opt && (strcmp(a, "--mono") == 0 || strcmp(a, "--no-color") == 0)) {
      w->force_mono = 1;
    } else if (opt && w->script == NULL) {
      return bad("unknown option", a);
    } else if (w->script == NULL) {
      w->script = a;
    } else {
      w->args[w->nargs++] = argv[i];
    }
  }
  if (w->script == NULL) return bad("which script? (e.g. demon watch scenarios/classroom.lua)", NULL);
  if (strcmp(w->script, "-") == 0) return bad("the script must be a file (standard input is the keyboard)", NULL);
  return 0;
}

/* ** Loading and restarting ********************************************* */

/* A script that cannot be opened or read ends the command as it ends
   `demon SCRIPT` (the same words, status 1) before the screen is taken:
   there is nothing to edit and press r for.  Lua's own loader is asked,
   so the message is the one it gives; a script that fails to compile or
   run is shown in the view instead (edit it, press r). */
static int script_unreadable(const char *script) {
  lua_State *L = luaL_newstate();
  if (L == NULL) return 0;                     /* the load will say so */
  int unreadable = luaL_loadfile(L, script) == LUA_ERRFILE;
  if (unreadable) fprintf(stderr, "demon: %s\n", lua_tostring(L, -1));
  lua_close(L);
  return unreadable;
}

/* The controls from the new sim: the opening as the script made it. */
static void init_controls(wt_state *w) {
  w->pending = 0;
  w->closed = 0;
  w->y0 = 0.4;
  w->next_sample = 0;
  w->coll_rate = 0;
  w->help_open = 0;
  ser_clear(&w->ring);
  ser_hist_reset(&w->hist);
  adv_remember(w);
  col_reset(w);
  if (w->sim == NULL || dm_nseparators(w->sim) == 0) return;
  double width, height;
  dm_box(w->sim, &width, &height);
  double from = dm_separator_get(w->sim, 0).y_from / height;
  w->closed = from <= 0;
  if (!w->closed) w->y0 = from;
}

/* Run the script (with `seed` instead of its own if override); 1 if it
   gave a sim, else its error is the latest message. */
static int load(wt_state *w, int override, unsigned long seed) {
  dr_loading(w);
  int ok = scr_load(w, override, seed) == 0;
  init_controls(w);
  if (!ok) {
    const char *nl = strchr(w->error, '\n');
    msg_add(&w->log, MSG_ERROR, "%.*s", nl ? (int)(nl - w->error) : (int)strlen(w->error), w->error);
    return 0;
  }
  ser_record_header(w);
  return 1;
}

static const char *speed_name(int level, char *buf, size_t len) {
  if (level == ADV_MAX) snprintf(buf, len, "max");
  else snprintf(buf, len, "%g/s", adv_speeds[level]);
  return buf;
}

/* r: the next seed, and what the class changed put back (keep.c).
   After an error: the script again as it is. */
void wt_restart(wt_state *w) {
  if (w->sim == NULL) {
    msg_add(&w->log, MSG_INFO, "r: running %s again ...", w->script);
    if (load(w, 0, 0)) msg_add(&w->log, MSG_INFO, "r: %s: N=%ld", w->title, dm_count(w->sim));
    return;
  }
  unsigned long seed = w->seed_known ? w->seed + 1 : 1;
  wt_kept kept;
  kp_save(w, &kept);
  msg_add(&w->log, MSG_INFO, "r: restarting with seed %lu ...", seed);
  if (load(w, 1, seed)) {
    char said[160];
    int r = kp_apply(w, &kept, said, sizeof said);
    if (r < 0) msg_add(&w->log, MSG_INFO, "r: restarted with seed %lu: the scenario's species changed, "
                                          "so it starts as written: N=%ld", w->seed, dm_count(w->sim));
    else if (r > 0) msg_add(&w->log, MSG_INFO, "r: restarted with seed %lu, kept %s (R: the start)", w->seed, said);
    else msg_add(&w->log, MSG_INFO, "r: restarted with seed %lu: N=%ld", w->seed, dm_count(w->sim));
  }
  kp_free(&kept);
}

/* R: everything as when the view started — the script as written (its
   own seed), the speed of the command line. */
void wt_reset(wt_state *w) {
  char sp[16];
  msg_add(&w->log, MSG_INFO, "R: back to the scenario's start ...");
  w->speed = w->speed0;
  if (!load(w, 0, 0)) return;
  char seed[32] = "";
  if (w->seed_known) snprintf(seed, sizeof seed, "seed %lu, ", w->seed);
  msg_add(&w->log, MSG_INFO, "R: back to the scenario's start: %sN=%ld, α %.2f, speed %s", seed,
          dm_count(w->sim), dm_restitution(w->sim, 0, 0), speed_name(w->speed, sp, sizeof sp));
}

/* ** Frames ************************************************************* */

static void drain_output(wt_state *w) {
  char buf[4096];
  size_t n;
  while ((n = term_drain(buf, sizeof buf)) > 0) msg_output(&w->log, buf, n);
  msg_flush(&w->log);
}

/* Collisions per second of wall time, over about half a second of
   running at one speed: a window that spans a pause, a too-small
   terminal or a change of speed would say the computer is slower than it
   is (and the status line would show a lag that is not there).  With it
   the share of a CPU the view got meanwhile: on a busy machine the rate
   is what that share computes, a third of `demon bench`'s with a third
   of a CPU, and the title says so. */
static void measure_rate(wt_state *w, int running) {
  static double t_last, cpu_last;
  static uint64_t c_last;
  static const dm_sim *s_last;
  static int speed_last = -1;
  double now = term_now();
  uint64_t c = dm_totals_get(w->sim)->collisions;
  if (!running || w->sim != s_last || c < c_last || w->speed != speed_last) {
    if (!running || w->speed != speed_last) w->coll_rate = 0;
    s_last = w->sim, c_last = c, t_last = now, speed_last = w->speed;
    cpu_last = cost_cpu_seconds();
    return;
  }
  if (now - t_last < 0.5) return;
  double cpu = cost_cpu_seconds();
  w->coll_rate = (double)(c - c_last) / (now - t_last);
  w->cpu_share = (cpu - cpu_last) / (now - t_last);
  c_last = c, t_last = now, cpu_last = cpu;
}

/* One frame's worth of simulation (computing until `until` at most), and
   what the view keeps of it. */
void wt_step(wt_state *w, double until) {
  double t0 = dm_time(w->sim);
  uint64_t c0 = dm_totals_get(w->sim)->collisions;
  col_guard(w);
  if (adv_frame(w, until) != 0 || term_signal()) return;
  col_frame(w, t0, c0);
  scr_tick(w);
  if (w->sim == NULL) return;
  ser_point p;
  adv_point(w, &p);
  ser_push(&w->ring, &p, dm_totals_get(w->sim)->collisions);
  if (ser_new_burst(&w->ring)) adv_remember(w);   /* a marker's label starts from here */
  ser_record_row(w, &p);
  w->wall_phase++;
}

/* ** Keys *************************************************************** */

/* Keys until the frame's time is up, each shown at once. */
static void wait_keys(wt_state *w, double deadline) {
  for (;;) {
    if (term_signal() || w->quit) return;
    double left = deadline - term_now();
    timeout(left > 0 ? (int)ceil(left * 1000) : 0);
    int ch = getch();
    if (ch == ERR) {
      if (left <= 0 || deadline - term_now() <= 0) return;
      continue;
    }
    wt_redraw redraw = keys_press(w, ch);
    if (w->quit) return;
    drain_output(w);
    if (redraw == WT_DRAW_REPAINT) clearok(curscr, TRUE);
    if (redraw != WT_DRAW_NOTHING) dr_screen(w);
  }
}

/* The screen, and how long it took (the next frame leaves it room). */
static void draw_frame(wt_state *w) {
  double t0 = term_now();
  dr_screen(w);
  double took = term_now() - t0;
  w->cost.draw += took;
  w->draw_time = w->draw_time > 0 ? 0.8 * w->draw_time + 0.2 * took : took;
}

static void run(wt_state *w) {
  cost_begin(w);
  while (!w->quit && !term_signal()) {
    double start = term_now();
    term_sync_size();
    int small = dr_too_small();               /* too small: paused until it grows */
    if (w->sim && !small) {
      adv_pending(w);
      /* compute until the frame's end less the drawing: at speed max
         the view then computes all but the time it draws */
      if (!w->paused) wt_step(w, start + WT_FRAME - w->draw_time - DRAW_MARGIN);
    }
    if (w->sim) measure_rate(w, !w->paused && !small);
    drain_output(w);
    draw_frame(w);
    w->frame++;
    if (w->frames_max && w->frame >= w->frames_max) break;
    double t_keys = term_now();
    wait_keys(w, start + WT_FRAME);
    w->cost.keys += term_now() - t_keys;
  }
}

/* ** The command ******************************************************** */

static int finish(wt_state *w) {
  int sig = term_signal();
  term_close();
  int status = sig ? 128 + sig : w->sim ? 0 : 1;
  if (cast_recording(w)) {
    char path[sizeof w->cast.path];
    snprintf(path, sizeof path, "%s", w->cast.path);
    double secs = cast_stop(w);
    if (secs >= 0) fprintf(stderr, "demon watch: recorded %.1f s to %s (asciinema play %s)\n", secs, path, path);
    else fprintf(stderr, "demon watch: the recording %s could not be written whole\n", path);
    if (secs < 0 && status == 0) status = 1;
  }
  if (cost_write(w) != 0) {
    fprintf(stderr, "demon watch: cannot write the stats file %s\n", w->stats_path);
    if (status == 0) status = 1;
  }
  if (w->sim == NULL && w->error[0] && !sig) fprintf(stderr, "demon watch: %s\n", w->error);
  scr_close(w);
  col_free(w);
  if (w->record) fclose(w->record);
  ser_hist_free(&w->hist);
  free(w->target);
  free(w->args);
  free(w);
  return status;
}

int demon_watch(int argc, char **argv) {
  wt_state *w = calloc(1, sizeof *w);
  if (w == NULL) return 1;
  w->speed = DEFAULT_SPEED;
  w->hist.n = -1;
  w->value_ref = w->sim_ref = w->keys_ref = w->task_ref = LUA_NOREF;
  int st = parse(w, argc, argv);
  w->speed0 = w->speed;
  if (st != 0) {
    free(w->args);
    free(w);
    return st < 0 ? 0 : st;
  }
  if (script_unreadable(w->script)) {
    free(w->args);
    free(w);
    return 1;
  }
  setlocale(LC_ALL, "");
  setlocale(LC_NUMERIC, "C");           /* Lua's numbers keep their decimal point */
  if (w->record_path && ser_record_open(w) != 0) {
    fprintf(stderr, "demon watch: cannot write the record file %s\n", w->record_path);
    free(w->args);
    free(w);
    return EXIT_USAGE;
  }
  if (w->cast_path && cast_open(w, w->cast_path) != 0) {
    fprintf(stderr, "demon watch: cannot write the cast file %s: %s\n", w->cast_path, strerror(errno));
    if (w->record) fclose(w->record);
    free(w->args);
    free(w);
    return EXIT_USAGE;
  }
  if (cost_open(w) != 0) {
    fprintf(stderr, "demon watch: cannot write the stats file %s: %s\n", w->stats_path, strerror(errno));
    if (w->record) fclose(w->record);
    free(w->args);
    free(w);
    return EXIT_USAGE;
  }
  char err[256];
  if (term_open(&w->caps, w->force_ascii, w->force_mono, err, sizeof err) != 0) {
    fprintf(stderr, "demon watch: %s\n", err);
    if (w->record) fclose(w->record);
    free(w->args);
    free(w);
    return EXIT_USAGE;
  }
  dr_init(&w->caps);
  if (load(w, 0, 0))
    msg_add(&w->log, MSG_INFO, "%s: N=%ld; press ? for the keys", w->title, dm_count(w->sim));
  cast_begin(w);                        /* --cast: from the first screen on (the title known) */
  run(w);
  return finish(w);
}
