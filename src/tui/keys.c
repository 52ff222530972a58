/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** keys.c — the keys of the view, in one table.
**
** The rule: a key is added in one place, the table below.  Its row gives
** the characters that press it, how the help writes it, its entry on the
** key bar, its line in the help, its words in `demon watch --help` and the
** function that acts; the key switch (keys_press), the key bar and the help
** (bars.c, help.c), the usage (watch.c) and the keys a scenario may not
** take (script.c) all read the table, so none of them can forget a key.
** (docs/watch.md describes each key at more length: its row there too.)
**
** A handler acts and returns what to draw again: the screen (most keys),
** the whole terminal afresh (Ctrl-L), or nothing; a key that only acts
** (r, R, h, s) names the action itself, and the screen is drawn again.
*/
#include <errno.h>
#include <string.h>
#include "tui.h"

#define STEP_BUDGET (0.6 * WT_FRAME)   /* computing, for one step (.) */

/* ** The view's own keys ************************************************ */

static wt_redraw on_pause(wt_state *w, int ch) {
  (void)ch;
  if (col_resume(w, 1)) return WT_DRAW_SCREEN;  /* after a collapse: on, with TC */
  w->paused = !w->paused;
  msg_add(&w->log, MSG_INFO, w->paused ? "paused (space runs, . steps)" : "running");
  return WT_DRAW_SCREEN;
}

static wt_redraw on_step(wt_state *w, int ch) {
  (void)ch;
  if (!w->paused) {
    msg_add(&w->log, MSG_INFO, ".: steps one frame while paused (space pauses)");
    return WT_DRAW_SCREEN;
  }
  col_resume(w, 0);                            /* after a collapse: loosen, TC on, stay paused */
  double before = dm_time(w->sim);
  wt_step(w, term_now() + STEP_BUDGET);
  if (w->sim) msg_add(&w->log, MSG_INFO, ".: one step: t %.1f -> %.1f", before, dm_time(w->sim));
  return WT_DRAW_SCREEN;
}

/* v: the next picture; from then on the class's choice, not the size's. */
static wt_redraw on_view(wt_state *w, int ch) {
  static const char *const said[WT_NVIEWS] = {
    "v: dots, a braille dot a grain (v: large grains)",
    "v: large grains, one character a grain (v: density)",
    "v: density, each cell shaded by the packing around it (v: dots)",
  };
  (void)ch;
  w->view = (w->view + 1) % WT_NVIEWS;
  w->view_chosen = 1;
  msg_add(&w->log, MSG_INFO, "%s", said[w->view]);
  return WT_DRAW_SCREEN;
}

/* A key that flips a way of showing: the flag, and the words of the
   state it goes to. */
static wt_redraw toggle(wt_state *w, int *flag, const char *on, const char *off) {
  *flag = !*flag;
  msg_add(&w->log, MSG_INFO, "%s", *flag ? on : off);
  return WT_DRAW_SCREEN;
}

/* n: the populations chart in all, or a pair of lines a species. */
static wt_redraw on_populations(wt_state *w, int ch) {
  (void)ch;
  return toggle(w, &w->by_species, "n: populations by species, left and right (n: in all)",
                "n: populations of the two sides in all (n: by species)");
}

/* b: the split in large type, for the back of the room, or the box again. */
static wt_redraw on_big(wt_state *w, int ch) {
  (void)ch;
  return toggle(w, &w->big, "b: the split in large type (b: the box again)",
                "b: the box and the charts again (b: the split in large type)");
}

/* { (PgUp): the page of messages before the one shown (after the
   oldest: the newest again); } (PgDn): the newest.  Not letters: a
   scenario's keys are letters, and its l or p would clash. */
static wt_redraw on_log(wt_state *w, int ch) {
  w->log_anchor = ch == '{' ? w->log_top : 0;
  return WT_DRAW_SCREEN;
}

/* m: start or stop recording (a movie).  The first recording goes to --cast's
   file if it was given and is not used yet, the others to
   demon-<n>.cast here, for the first n that overwrites nothing. */
static wt_redraw on_cast(wt_state *w, int ch) {
  (void)ch;
  if (cast_recording(w)) {
    char path[sizeof w->cast.path];
    snprintf(path, sizeof path, "%s", w->cast.path);
    double secs = cast_stop(w);
    if (secs < 0) msg_add(&w->log, MSG_ERROR, "m: the recording %s could not be written whole", path);
    else msg_add(&w->log, MSG_INFO, "m: recorded %.1f s to %s (asciinema play %s)", secs, path, path);
    return WT_DRAW_SCREEN;
  }
  char path[64];
  for (int n = 1; n < 10000; n++) {
    snprintf(path, sizeof path, "demon-%d.cast", n);
    FILE *f = fopen(path, "r");
    if (f == NULL) break;
    fclose(f);
  }
  if (cast_open(w, path) != 0) {
    msg_add(&w->log, MSG_ERROR, "m: cannot write %s here: %s", path, strerror(errno));
    return WT_DRAW_SCREEN;
  }
  cast_begin(w);
  msg_add(&w->log, MSG_INFO, "m: recording to %s (m stops)", path);
  return WT_DRAW_SCREEN;
}

static wt_redraw on_help(wt_state *w, int ch) {
  (void)ch;
  w->help_open = 1;
  return WT_DRAW_SCREEN;
}

static wt_redraw on_quit(wt_state *w, int ch) {
  (void)ch;
  w->quit = 1;
  return WT_DRAW_NOTHING;
}

static wt_redraw on_repaint(wt_state *w, int ch) {
  (void)w, (void)ch;
  return WT_DRAW_REPAINT;
}

/* ** The keys that change the simulation (actions.c) ******************* */

static wt_redraw on_grains(wt_state *w, int ch) {
  act_grains(w, ch != '-');
  return WT_DRAW_SCREEN;
}

static wt_redraw on_alpha(wt_state *w, int ch) {
  act_alpha(w, ch == 'a' ? -0.01 : +0.01);
  if (ch == 'A') col_resume(w, 1);             /* after a collapse: raising α goes on */
  return WT_DRAW_SCREEN;
}

static wt_redraw on_y0(wt_state *w, int ch) {
  act_y0(w, ch == '[' ? -0.05 : +0.05);
  return WT_DRAW_SCREEN;
}

static wt_redraw on_speed(wt_state *w, int ch) {
  act_speed(w, ch == '<' ? -1 : +1);
  return WT_DRAW_SCREEN;
}

/* ** Labels that follow the state *************************************** */

static const char *pause_label(const wt_state *w) { return w->paused ? "Run" : "Pause"; }
static const char *alpha_label(const wt_state *w) { return w->caps.utf8 ? "α" : "Alpha"; }
static const char *restart_label(const wt_state *w) { return w->sim ? "Restart" : "Run again"; }

/* ** The table ***********************************************************
** In the order of the help; the key bar keeps it too, with the
** scenario's keys before the KEY_BAR_LAST ones.  A help line is at most
** 60 columns: the width of the help at 80 columns. */

const wt_command keys_table[] = {
  {" ", "space", "Spc", "Pause", pause_label, 0, "pause",
   "pause / run (after grains stuck: loosen them, TC on)", 0, on_pause, NULL},
  {".", ".", ".", "Step", NULL, 4, "step",
   "one step (a frame's worth) while paused", 0, on_step, NULL},
  {"+=-", "+ -", "+-", "Grains", NULL, 0, "grains",
   "add / remove grains: 10% of each species (= adds too)", 0, on_grains, NULL},
  {"aA", "a A", "aA", "Alpha", alpha_label, 2, "alpha",
   "lower / raise the restitution α by 0.01 (TC below start)", 0, on_alpha, NULL},
  {"h", "h", "h", "Opening", NULL, 0, "opening",
   "close / open the opening under the separator", 0, NULL, act_opening},
  {"[]", "[ ]", "[]", "y0", NULL, 3, "y0",
   "lower / raise the separator's lower end y0 by 0.05 L", 0, on_y0, NULL},
  {"<>", "< >", "<>", "Speed", NULL, 1, "speed",
   "slower / faster (collisions per particle per second)", 0, on_speed, NULL},
  {"r", "r", "r", "Restart", restart_label, 2, "restart (new seed, same set-up)",
   "restart: a new seed, the same N, α, opening and speed", KEY_WITHOUT_SIM | KEY_BAR_WITHOUT_SIM,
   NULL, wt_restart},
  {"R", "R", "R", "Reset", NULL, 2, "reset (the scenario's start)",
   "reset: all back to the scenario's start (its seed too)", KEY_WITHOUT_SIM, NULL, wt_reset},
  {"s", "s", "s", "Save", NULL, 3, "snapshot",
   "save a snapshot here: positions (.dat), checkpoint (.demon)", 0, NULL, act_snapshot},
  {"v", "v", "v", "View", NULL, 2, "picture (dots, large grains, density)",
   "the picture: dots, large grains, density (cycles)", 0, on_view, NULL},
  {"n", "n", "n", "N(t)", NULL, 3, "populations by species",
   "the populations chart: in all / by species", 0, on_populations, NULL},
  {"b", "b", "b", "Big", NULL, 2, "the split in large type",
   "the split in large type: LEFT 29% | RIGHT 71% (toggles)", 0, on_big, NULL},
  {"{}", "{ }", "{}", "Log", NULL, 3, "earlier messages / the newest (PgUp, PgDn)",
   "page back through the messages / the newest (PgUp PgDn)", 0, on_log, NULL},
  {"m", "m", "m", "Rec", NULL, 3, "record (asciicast)",
   "record / stop: what the screen shows, for asciinema play", 0, on_cast, NULL},
  {"?", "?", "?", "Help", NULL, 0, "help",
   "this help (any key closes it)", KEY_BAR_LAST, on_help, NULL},
  {"q", "q", "q", "Quit", NULL, 0, "quit",
   "quit", KEY_ANY_TIME | KEY_WITHOUT_SIM | KEY_BAR_LAST | KEY_BAR_WITHOUT_SIM, on_quit, NULL},
  {"\f", "Ctrl-L", NULL, NULL, NULL, 0, "repaint",
   "repaint the screen", KEY_ANY_TIME | KEY_WITHOUT_SIM, on_repaint, NULL},
};

const int keys_count = (int)(sizeof keys_table / sizeof *keys_table);

const wt_command *keys_find(int ch) {
  if (ch <= 0 || ch > 0x7f) return NULL;
  for (int i = 0; i < keys_count; i++)
    if (strchr(keys_table[i].chars, ch)) return &keys_table[i];
  return NULL;
}

const char *keys_label(const wt_command *c, const wt_state *w) {
  return c->label_now ? c->label_now(w) : c->label;
}

/* ** The switch ********************************************************** */

static wt_redraw act(const wt_command *c, wt_state *w, int ch) {
  if (c->act) return c->act(w, ch);
  c->does(w);
  return WT_DRAW_SCREEN;
}

wt_redraw keys_press(wt_state *w, int ch) {
  if (ch == KEY_RESIZE) return WT_DRAW_SCREEN;          /* at the new size */
  if (ch == KEY_PPAGE || ch == KEY_NPAGE) ch = ch == KEY_PPAGE ? '{' : '}';   /* the pane's keys */
  if (ch != '{') w->log_anchor = 0;     /* any other key: the pane shows what it did */
  const wt_command *c = keys_find(ch);
  if (c && (c->flags & KEY_ANY_TIME)) return act(c, w, ch);
  if (dr_too_small()) return WT_DRAW_NOTHING;           /* nobody sees what a key would do */
  if (w->help_open) {                                   /* any key closes it */
    w->help_open = 0;
    return WT_DRAW_SCREEN;
  }
  if (w->sim == NULL) return c && (c->flags & KEY_WITHOUT_SIM) ? act(c, w, ch) : WT_DRAW_NOTHING;
  if (c) return act(c, w, ch);
  if (!scr_key(w, ch) && ch > 0x20 && ch < 0x7f)
    msg_add(&w->log, MSG_INFO, "%c: not a key here (? lists them)", ch);
  return WT_DRAW_SCREEN;
}

/* ** What the others write of the keys ********************************* */

/* Every character of the view's keys, e.g. " .+=-aA...": those a
   scenario may not take. */
const char *keys_chars(void) {
  static char all[128];
  if (all[0]) return all;
  size_t n = 0;
  for (int i = 0; i < keys_count; i++)
    for (const char *p = keys_table[i].chars; *p && n + 1 < sizeof all; p++) all[n++] = *p;
  all[n] = '\0';
  return all;
}

/* The same, printable ones as the help writes them: "space . + = - a A ...". */
const char *keys_written(void) {
  static char all[256];
  if (all[0]) return all;
  size_t n = 0;
  for (const char *p = keys_chars(); *p; p++) {
    if (*p != ' ' && (*p < 0x21 || *p > 0x7e)) continue;
    n += (size_t)snprintf(all + n, sizeof all - n, "%s%s", n ? " " : "", *p == ' ' ? "space" : (char[2]){*p, 0});
  }
  return all;
}

/* "keys: space pause, . step, ..." wrapped at `width` columns, an entry
   never split. */
void keys_usage(FILE *f, int width) {
  static const char lead[] = "keys: ", indent[] = "      ";
  int col = fprintf(f, "%s", lead);
  for (int i = 0; i < keys_count; i++) {
    const wt_command *c = &keys_table[i];
    char entry[96];
    int n = snprintf(entry, sizeof entry, "%s %s%s", c->name, c->usage, i + 1 < keys_count ? "," : "");
    if (col > (int)strlen(lead) && col + 1 + n > width) col = fprintf(f, "\n%s", indent) - 1;
    else if (col > (int)strlen(lead)) col += fprintf(f, " ");
    col += fprintf(f, "%s", entry);
  }
  fprintf(f, "\n");
}
