/*
** interrupt.c — Ctrl-C: stop the Lua code or the engine, whichever runs.
**
** As in lua.c, the signal handler cannot raise a Lua error itself; it
** sets a hook that raises "interrupted" at the next Lua instruction.  It
** also sets demon_interrupted, which every dm_run watches, so that a long
** run stops within a few thousand events.  Whoever raises the error
** clears both, so that one Ctrl-C raises one error.
*/
#include <signal.h>
#include <lauxlib.h>
#include "binding.h"

volatile sig_atomic_t demon_interrupted = 0;

static lua_State *watched;            /* the state the hook goes into */

static void stop_hook(lua_State *L, lua_Debug *ar) {
  (void)ar;
  demon_interrupt_error(L);
}

int demon_interrupt_error(lua_State *L) {
  if (lua_gethook(L) == stop_hook) lua_sethook(L, NULL, 0, 0);
  demon_interrupted = 0;
  return luaL_error(L, "interrupted");
}

/* SA_RESETHAND has already put back the default action, so a second
   Ctrl-C kills the process if this one goes unheard. */
static void on_sigint(int sig) {
  (void)sig;
  demon_interrupted = 1;
  lua_sethook(watched, stop_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKLINE | LUA_MASKCOUNT, 1);
}

void demon_sigint_catch(lua_State *L) {
  struct sigaction sa;
  watched = L;
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, NULL);
}

void demon_sigint_release(void) {
  struct sigaction sa;
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, NULL);
}
