/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** watchdog.c — the binding's watchdog (demon_watchdog_arm), as the
** terminal view uses it: Lua code that loops forever is stopped, by a
** deadline or by a poll function, with the poll's message; the watchdog
** disarms itself when it trips; disarmed it stops nothing; a coroutine
** made after arming is watched too; and a signal and the watchdog share
** the one hook without undoing each other.  Built and run by
** tests/cli/watchdog.sh; exit status 0 when every check holds.
*/
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <lauxlib.h>
#include <lualib.h>
#include "binding.h"

static int failures;

#define CHECK(cond, ...)                                   \
  do {                                                     \
    if (!(cond)) {                                         \
      failures++;                                          \
      printf("FAIL line %d: ", __LINE__);                  \
      printf(__VA_ARGS__);                                 \
      printf("\n");                                        \
    }                                                      \
  } while (0)

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run code in protected mode; the error message, or "" on success. */
static const char *run(lua_State *L, const char *code, char *buf, size_t n) {
  int st = luaL_loadstring(L, code);
  if (st == LUA_OK) st = lua_pcall(L, 0, 0, 0);
  snprintf(buf, n, "%s", st == LUA_OK ? "" : lua_tostring(L, -1));
  if (st != LUA_OK) lua_pop(L, 1);
  return buf;
}

static int polls, stop_at, signal_at;

static const char *poll(lua_State *L, void *ud) {
  (void)L;
  polls++;
  if (polls == signal_at) raise(SIGINT);
  return polls == stop_at ? (const char *)ud : NULL;
}

int main(void) {
  lua_State *L = luaL_newstate();
  luaL_openlibs(L);
  char msg[512];
  const char *forever = "while true do end";

  /* 1. a deadline */
  double t0 = now();
  demon_watchdog_arm(L, 1000, 0.2, NULL, NULL);
  run(L, forever, msg, sizeof msg);
  double took = now() - t0;
  CHECK(strstr(msg, "stopped by the watchdog: the Lua code ran for more than 0.2 s"), "deadline: '%s'", msg);
  CHECK(took >= 0.2 && took < 5, "deadline: took %.3f s", took);
  /* tripped, so disarmed: code that takes longer than 0.2 s now runs on */
  t0 = now();
  run(L, "local x = 0; local t = os.clock(); while os.clock() - t < 0.3 do x = x + 1 end", msg, sizeof msg);
  CHECK(msg[0] == '\0' && now() - t0 >= 0.3, "after a trip: '%s'", msg);

  /* 2. a poll, with its message, called every `instructions` */
  polls = 0, stop_at = 5, signal_at = -1;
  demon_watchdog_arm(L, 100, 0, poll, "stopped: q pressed");
  run(L, forever, msg, sizeof msg);
  CHECK(strstr(msg, "stopped: q pressed") && polls == 5, "poll: '%s' after %d polls", msg, polls);
  CHECK(run(L, "for i = 1, 1e5 do end", msg, sizeof msg)[0] == '\0' && polls == 5,
        "a tripped watchdog polls no more: %d", polls);

  /* 3. disarmed, it stops nothing */
  demon_watchdog_arm(L, 100, 0.05, poll, "never");
  demon_watchdog_disarm(L);
  run(L, "local t = os.clock(); while os.clock() - t < 0.2 do end", msg, sizeof msg);
  CHECK(msg[0] == '\0', "disarmed: '%s'", msg);

  /* 4. a coroutine made after arming is watched */
  polls = 0, stop_at = 3;
  demon_watchdog_arm(L, 1000, 0, poll, "stopped in a coroutine");
  run(L, "local co = coroutine.wrap(function() while true do end end); co()", msg, sizeof msg);
  CHECK(strstr(msg, "stopped in a coroutine"), "coroutine: '%s'", msg);

  /* 5. a signal while the watchdog is armed: the signal's error first,
        then the watchdog still in place */
  demon_sigint_catch(L);
  polls = 0, signal_at = 3, stop_at = 10;
  demon_watchdog_arm(L, 1000, 0, poll, "the watchdog after the signal");
  run(L, forever, msg, sizeof msg);
  CHECK(strstr(msg, "interrupted") && demon_last_signal == SIGINT, "signal: '%s'", msg);
  CHECK(demon_interrupted == 0, "the flag is cleared by the error");
  run(L, forever, msg, sizeof msg);
  CHECK(strstr(msg, "the watchdog after the signal") && polls == 10, "after the signal: '%s', %d polls", msg, polls);
  demon_sigint_release();

  lua_close(L);
  printf("watchdog: %s\n", failures ? "FAILED" : "all checks hold");
  return failures != 0;
}
