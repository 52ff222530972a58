/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** script.c — the Lua side of the view: run the script, keep what it
** returned, and call the scenario's own keys.
**
** The script runs as under the demon command (the global `arg`, the
** arguments as `...`, errors with a traceback) with two differences:
** print and io.write go to the message pane instead of the terminal, and
** demon.new can be told to use another seed (for `r`, restart).  It
** returns a demon.sim, or { sim = sim, title = "...", caption = "...",
** keys = {...} } (caption: a line for the class, under the title) where
** keys maps a character to { help = "...", fn = function(sim) end }
** (or just a function), optionally with a short `label` for the key bar.
** What a scenario may return, and the seed hook, are checked and written
** in Lua: lua/watch.lua (require "demon.watch"), run in the script's state.
**
** A key's function runs as a coroutine: it may return at once, or
** yield to let the simulation go on and be resumed later —
** coroutine.yield(n) waits n collisions per particle, coroutine.yield()
** one frame; a string yielded or returned is shown as the key's message.
** Pressing the key again stops it.  Each resumption runs under the
** binding's watchdog: a key whose Lua code runs for more than
** KEY_SECONDS without yielding (a loop that never ends) is stopped with
** an error in the message pane, and the view goes on.
*/
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <lauxlib.h>
#include <lualib.h>
#include "binding.h"
#include "tui.h"
#include "util/lua_call.h"

#define WATCH_MODULE "demon.watch"    /* lua/watch.lua, also in the registry */
#define WATCH_REG "demon.watch.seed"  /* the registry table: the seed demon.new used */

/* How long a key's function may run before it yields or returns: far
   more than any key needs between frames, short enough that a class
   does not wait long for a frozen view. */
#define KEY_SECONDS 2.0
#define KEY_HOOK_INSTRUCTIONS 10000   /* how often the watchdog looks */

/* ** Output into the pane ********************************************** */

static wt_state *state_of(lua_State *L) {
  return lua_touserdata(L, lua_upvalueindex(1));
}

/* While the script is still building its sim, show what it prints. */
static void loading_progress(wt_state *w) {
  if (w->loading) dr_loading(w);
}

static int l_print(lua_State *L) {
  wt_state *w = state_of(L);
  int n = lua_gettop(L);
  for (int i = 1; i <= n; i++) {
    size_t len;
    const char *s = luaL_tolstring(L, i, &len);
    if (i > 1) msg_output(&w->log, "\t", 1);
    msg_output(&w->log, s, len);
    lua_pop(L, 1);
  }
  msg_output(&w->log, "\n", 1);
  loading_progress(w);
  return 0;
}

/* io.write: the same values io.write takes; returns io.stdout, as it does. */
static int l_write(lua_State *L) {
  wt_state *w = state_of(L);
  int n = lua_gettop(L);
  for (int i = 1; i <= n; i++) {
    size_t len;
    const char *s = luaL_checklstring(L, i, &len);
    msg_output(&w->log, s, len);
  }
  loading_progress(w);
  lua_pushvalue(L, lua_upvalueindex(2));
  return 1;
}

static void capture_print(lua_State *L, wt_state *w) {
  lua_pushlightuserdata(L, w);
  lua_pushcclosure(L, l_print, 1);
  lua_setglobal(L, "print");
  lua_getglobal(L, "io");
  lua_pushlightuserdata(L, w);
  lua_getfield(L, -2, "stdout");
  lua_pushcclosure(L, l_write, 2);
  lua_setfield(L, -2, "write");
  lua_pop(L, 1);
}

/* ** The seed of demon.new *********************************************
** lua/watch.lua wraps demon.new (watch.hook_seed); the table it returns
** says which seed the script's sim got, and is kept in the registry. */

static void install_seed_hook(lua_State *L, int override, unsigned long seed) {
  lua_getglobal(L, "require");
  lua_pushliteral(L, WATCH_MODULE);
  lua_call(L, 1, 1);
  lua_pushvalue(L, -1);
  lua_setfield(L, LUA_REGISTRYINDEX, WATCH_MODULE);
  lua_getfield(L, -1, "hook_seed");
  lua_getglobal(L, "demon");
  if (override) lua_pushinteger(L, (lua_Integer)seed);
  else lua_pushnil(L);
  lua_call(L, 2, 1);
  lua_setfield(L, LUA_REGISTRYINDEX, WATCH_REG);
  lua_pop(L, 1);
}

/* ** Calling Lua ******************************************************** */

/* With a traceback always (src/util/lua_call.c), into L's running code
   the interrupts of the terminal (term.c). */
static int docall(lua_State *L, int narg, int nres) {
  term_lua(L);
  return util_pcall(L, narg, nres, util_traceback_handler);
}

/* Everything before the script, in protected mode. */
static int prepare(lua_State *L) {
  wt_state *w = lua_touserdata(L, 1);
  int override = lua_toboolean(L, 2);
  unsigned long seed = (unsigned long)lua_tointeger(L, 3);
  luaL_checkversion(L);
  demon_openlibs(L);
  capture_print(L, w);
  install_seed_hook(L, override, seed);
  lua_createtable(L, w->nargs, 3);
  lua_pushliteral(L, "demon");
  lua_rawseti(L, -2, -2);
  lua_pushliteral(L, "watch");
  lua_rawseti(L, -2, -1);
  lua_pushstring(L, w->script);
  lua_rawseti(L, -2, 0);
  for (int i = 0; i < w->nargs; i++) {
    lua_pushstring(L, w->args[i]);
    lua_rawseti(L, -2, i + 1);
  }
  lua_setglobal(L, "arg");
  return 0;
}

static void set_error(wt_state *w, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(w->error, sizeof w->error, fmt, ap);
  va_end(ap);
}

/* ** What the script returned ****************************************** */

/* A string field of the table at t, copied into out ("" if nil). */
static void copy_string(lua_State *L, int t, const char *key, char *out, size_t outlen) {
  if (lua_getfield(L, t, key) == LUA_TSTRING) snprintf(out, outlen, "%s", lua_tostring(L, -1));
  lua_pop(L, 1);
}

/* The keys of watch.scenario's answer (at t): checked and sorted there. */
static void copy_keys(lua_State *L, int t, wt_state *w) {
  lua_getfield(L, t, "keys");
  int n = (int)lua_rawlen(L, -1);
  for (int i = 1; i <= n && w->nkeys < WT_MAXKEYS; i++) {
    lua_rawgeti(L, -1, i);
    wt_key *k = &w->keys[w->nkeys++];
    memset(k, 0, sizeof *k);
    lua_getfield(L, -1, "char");
    k->ch = (unsigned char)lua_tostring(L, -1)[0];
    lua_pop(L, 1);
    copy_string(L, lua_gettop(L), "help", k->help, sizeof k->help);
    copy_string(L, lua_gettop(L), "label", k->label, sizeof k->label);
    lua_pop(L, 1);
  }
  w->keys_ref = luaL_ref(L, LUA_REGISTRYINDEX);
}

static int l_is_sim(lua_State *L) {
  lua_pushboolean(L, demon_tosim(L, 1) != NULL);
  return 1;
}

/* The script's result at the top of the stack, read through
   watch.scenario (lua/watch.lua): the checks of what a scenario may
   return live there, with the view's own keys (keys.c) given to it. */
static int read_result(lua_State *L, wt_state *w) {
  lua_pushvalue(L, -1);
  w->value_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  lua_getfield(L, LUA_REGISTRYINDEX, WATCH_MODULE);
  lua_getfield(L, -1, "scenario");
  lua_remove(L, -2);
  lua_insert(L, -2);
  lua_createtable(L, 0, 3);
  lua_pushstring(L, keys_chars());
  lua_setfield(L, -2, "chars");
  lua_pushstring(L, keys_written());
  lua_setfield(L, -2, "written");
  lua_pushinteger(L, WT_MAXKEYS);
  lua_setfield(L, -2, "max");
  lua_pushcfunction(L, l_is_sim);
  if (lua_pcall(L, 3, 1, 0) != LUA_OK) {           /* its words, without a traceback */
    const char *msg = lua_tostring(L, -1);
    set_error(w, "%s", msg ? msg : "watch: the script's result could not be read");
    return -1;
  }
  int t = lua_gettop(L);
  lua_getfield(L, t, "sim");
  w->sim_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  copy_string(L, t, "title", w->title, sizeof w->title);
  copy_string(L, t, "caption", w->caption, sizeof w->caption);
  copy_keys(L, t, w);
  lua_pop(L, 1);
  return 0;
}

static void read_seed(lua_State *L, wt_state *w) {
  lua_getfield(L, LUA_REGISTRYINDEX, WATCH_REG);
  lua_getfield(L, -1, "used");
  w->seed_known = lua_isinteger(L, -1) && lua_tointeger(L, -1) >= 0;
  if (w->seed_known) w->seed = (unsigned long)lua_tointeger(L, -1);
  lua_pop(L, 2);
}

/* ** Life cycle ********************************************************* */

void scr_close(wt_state *w) {
  w->sim = NULL;
  w->task = NULL;
  w->nkeys = 0;
  w->value_ref = w->sim_ref = w->keys_ref = w->task_ref = LUA_NOREF;
  if (w->L) {
    term_lua(NULL);
    lua_close(w->L);
    w->L = NULL;
  }
}

static const char *basename_of(const char *path) {
  const char *slash = strrchr(path, '/');
  return slash ? slash + 1 : path;
}

int scr_load(wt_state *w, int override, unsigned long seed) {
  scr_close(w);
  w->error[0] = '\0';
  snprintf(w->title, sizeof w->title, "%s", basename_of(w->script));
  w->caption[0] = '\0';
  lua_State *L = luaL_newstate();
  if (L == NULL) {
    set_error(w, "watch: cannot create a Lua state: not enough memory");
    return -1;
  }
  w->L = L;
  lua_gc(L, LUA_GCSTOP);
  lua_pushcfunction(L, prepare);
  lua_pushlightuserdata(L, w);
  lua_pushboolean(L, override);
  lua_pushinteger(L, (lua_Integer)seed);
  int status = docall(L, 3, 0);
  lua_gc(L, LUA_GCRESTART);
  lua_gc(L, LUA_GCGEN, 0, 0);
  if (status == LUA_OK) status = luaL_loadfile(L, w->script);
  if (status == LUA_OK) {
    luaL_checkstack(L, w->nargs, "too many arguments to the script");
    for (int i = 0; i < w->nargs; i++) lua_pushstring(L, w->args[i]);
    w->loading = 1;
    status = docall(L, w->nargs, 1);
    w->loading = 0;
  }
  msg_flush(&w->log);
  if (status != LUA_OK) {
    const char *msg = lua_tostring(L, -1);
    set_error(w, "%s", msg ? msg : "(error object is not a string)");
    scr_close(w);
    return -1;
  }
  if (read_result(L, w) != 0) {
    scr_close(w);
    return -1;
  }
  read_seed(L, w);
  lua_settop(L, 0);
  return scr_check_sim(w) ? 0 : -1;
}

int scr_check_sim(wt_state *w) {
  if (w->L == NULL) return 0;
  lua_rawgeti(w->L, LUA_REGISTRYINDEX, w->sim_ref);
  w->sim = demon_tosim(w->L, -1);
  lua_pop(w->L, 1);
  if (w->sim) return 1;
  set_error(w, "watch: the scenario closed its simulation (sim:close()); press r to run the script again");
  scr_close(w);
  return 0;
}

/* ** The scenario's keys *********************************************** */

static const wt_key *find_key(const wt_state *w, int ch) {
  for (int i = 0; i < w->nkeys; i++)
    if (w->keys[i].ch == ch) return &w->keys[i];
  return NULL;
}

void scr_cancel_task(wt_state *w, const char *why) {
  if (w->task == NULL) return;
  const wt_key *k = find_key(w, w->task_key);
  if (why && k) msg_add(&w->log, MSG_INFO, "%c: %s: %s", k->ch, k->help, why);
  luaL_unref(w->L, LUA_REGISTRYINDEX, w->task_ref);
  w->task = NULL;
  w->task_ref = LUA_NOREF;
}

/* Waits and messages the task yielded (nres values on co). */
static void read_yield(wt_state *w, lua_State *co, int nres, const wt_key *k) {
  double wait = 0;
  for (int i = 1; i <= nres; i++) {
    if (lua_type(co, i) == LUA_TNUMBER) wait = lua_tonumber(co, i);
    else if (lua_type(co, i) == LUA_TSTRING) msg_add(&w->log, MSG_INFO, "%c: %s", k->ch, lua_tostring(co, i));
  }
  lua_pop(co, nres);
  w->task_wake = 0;
  if (w->sim && wait > 0 && isfinite(wait)) {
    long n = dm_count(w->sim);
    w->task_wake = dm_totals_get(w->sim)->collisions + (uint64_t)dm_collisions_at_least(wait, n);
  }
}

/* Run the task until it yields, returns or fails. */
static void resume(wt_state *w, int nargs) {
  lua_State *co = w->task;
  const wt_key *k = find_key(w, w->task_key);
  uint64_t before = w->sim ? dm_setup_fingerprint(w->sim) : 0;
  int nres = 0;
  term_lua(co);
  demon_watchdog_arm(co, KEY_HOOK_INSTRUCTIONS, KEY_SECONDS, NULL, NULL);
  int status = lua_resume(co, w->L, nargs, &nres);
  demon_watchdog_disarm(co);
  term_lua(w->L);
  if (status == LUA_YIELD) {
    read_yield(w, co, nres, k);
  } else if (status == LUA_OK) {
    if (nres > 0 && lua_type(co, -nres) == LUA_TSTRING)
      msg_add(&w->log, MSG_INFO, "%c: %s", k->ch, lua_tostring(co, -nres));
    else
      msg_add(&w->log, MSG_INFO, "%c: %s", k->ch, k->help);
    scr_cancel_task(w, NULL);
  } else {
    const char *msg = lua_tostring(co, -1);
    luaL_traceback(w->L, co, msg ? msg : "(error object is not a string)", 0);
    msg_add(&w->log, MSG_ERROR, "%c: %s", k->ch, lua_tostring(w->L, -1));
    lua_pop(w->L, 1);
    scr_cancel_task(w, NULL);
  }
  if (!scr_check_sim(w)) return;
  adv_sync_geometry(w);
  if (dm_setup_fingerprint(w->sim) != before) adv_changed(w);
}

int scr_key(wt_state *w, int ch) {
  const wt_key *k = find_key(w, ch);
  if (k == NULL || w->L == NULL) return 0;
  if (w->task && w->task_key == ch) {
    scr_cancel_task(w, "stopped");
    return 1;
  }
  scr_cancel_task(w, w->task ? "stopped" : NULL);
  lua_State *L = w->L;
  lua_State *co = lua_newthread(L);
  w->task_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  w->task = co;
  w->task_key = ch;
  lua_rawgeti(L, LUA_REGISTRYINDEX, w->keys_ref);   /* as w->keys: { char, help, label, fn } */
  lua_rawgeti(L, -1, (lua_Integer)(k - w->keys) + 1);
  lua_getfield(L, -1, "fn");
  lua_xmove(L, co, 1);
  lua_settop(L, 0);
  lua_rawgeti(L, LUA_REGISTRYINDEX, w->sim_ref);
  lua_xmove(L, co, 1);
  resume(w, 1);
  return 1;
}

void scr_tick(wt_state *w) {
  if (w->task == NULL || w->sim == NULL) return;
  if (dm_totals_get(w->sim)->collisions < w->task_wake) return;
  resume(w, 0);
}
