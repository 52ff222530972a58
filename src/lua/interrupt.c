/*
** interrupt.c — stopping Lua code and the engine: Ctrl-C, SIGTERM, and a
** watchdog for callbacks that must not run away.
**
** As in lua.c, a signal handler cannot raise a Lua error itself; it sets
** a hook that raises "interrupted" at the next Lua instruction.  It also
** sets demon_interrupted (to the signal's number), which every dm_run
** watches, so that a long run stops within a few thousand events.
** Whoever raises the error clears the flag, so one signal raises one
** error; demon_last_signal keeps it for the exit status.
**
** A run that writes checkpoints defers the hook (demon_defer_interrupts):
** the signal only sets the flag, and the run itself stops, saves and
** raises at a point where the state is whole — never halfway through a
** callback.
**
** There is one hook function for both uses, so the watchdog and a signal
** never undo each other: the signal makes the hook fire at once, and once
** the signal is dealt with the watchdog's hook is put back.
*/
#include <signal.h>
#include <time.h>
#include <lauxlib.h>
#include "binding.h"

volatile sig_atomic_t demon_interrupted = 0;
volatile sig_atomic_t demon_last_signal = 0;
static volatile sig_atomic_t deferred = 0;

static lua_State *watched;            /* the state a signal's hook goes into */

/* The watchdog (one at a time). */
static struct {
  int armed;
  int instructions;                   /* the hook's period */
  double deadline;                    /* monotonic seconds; 0: none */
  double seconds;                     /* as armed, for the message */
  demon_watchdog_poll poll;
  void *ud;
} dog;

static double monotonic(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void hook(lua_State *L, lua_Debug *ar);

/* The hook as it should be when no signal is pending.  A hook that is
   not ours (the terminal view may set its own) is left alone. */
static void settle_hook(lua_State *L) {
  if (dog.armed) lua_sethook(L, hook, LUA_MASKCOUNT, dog.instructions);
  else if (lua_gethook(L) == hook) lua_sethook(L, NULL, 0, 0);
}

static void check_watchdog(lua_State *L) {
  const char *why = dog.poll ? dog.poll(L, dog.ud) : NULL;
  double seconds = dog.seconds;
  int late = !why && dog.deadline > 0 && monotonic() > dog.deadline;
  if (!why && !late) return;
  demon_watchdog_disarm(L);          /* one trip, one error */
  if (why) luaL_error(L, "%s", why);
  luaL_error(L, "stopped by the watchdog: the Lua code ran for more than %f s", (lua_Number)seconds);
}

static void hook(lua_State *L, lua_Debug *ar) {
  (void)ar;
  if (demon_interrupted && !deferred) demon_interrupt_error(L);
  if (dog.armed) check_watchdog(L);
}

int demon_interrupt_error(lua_State *L) {
  int sig = demon_interrupted;
  demon_interrupted = 0;
  settle_hook(L);
  /* Ctrl-C is the usual case and says "interrupted", as lua.c does; a
     flag set by other code (the terminal view's keys) is not a signal. */
  if (sig != SIGTERM) return luaL_error(L, "interrupted");
  return luaL_error(L, "interrupted by %s", demon_signal_name(sig));
}

const char *demon_signal_name(int sig) {
  switch (sig) {
  case SIGINT: return "SIGINT";
  case SIGTERM: return "SIGTERM";
  default: return "a signal";
  }
}

/* SA_RESETHAND has already put back the default action, so a second
   signal kills the process if this one goes unheard. */
static void on_signal(int sig) {
  demon_interrupted = sig;
  demon_last_signal = sig;
  if (!deferred)
    lua_sethook(watched, hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKLINE | LUA_MASKCOUNT, 1);
}

static void set_handler(int sig, void (*handler)(int), int flags) {
  struct sigaction sa;
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = flags;
  sigaction(sig, &sa, NULL);
}

void demon_sigint_catch(lua_State *L) {
  watched = L;
  set_handler(SIGINT, on_signal, SA_RESETHAND);
  set_handler(SIGTERM, on_signal, SA_RESETHAND);
}

void demon_sigint_release(void) {
  set_handler(SIGINT, SIG_DFL, 0);
  set_handler(SIGTERM, SIG_DFL, 0);
}

int demon_defer_interrupts(int on) {
  int was = deferred;
  deferred = on;
  if (!on && demon_interrupted && watched)    /* a signal nobody dealt with: raise it now */
    lua_sethook(watched, hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKLINE | LUA_MASKCOUNT, 1);
  return was;
}

/* ** The watchdog ******************************************************* */

void demon_watchdog_arm(lua_State *L, int instructions, double seconds, demon_watchdog_poll poll,
                        void *ud) {
  dog.instructions = instructions > 0 ? instructions : 10000;
  dog.seconds = seconds;
  dog.deadline = seconds > 0 ? monotonic() + seconds : 0;
  dog.poll = poll;
  dog.ud = ud;
  dog.armed = 1;
  if (!demon_interrupted || deferred) settle_hook(L);
}

void demon_watchdog_disarm(lua_State *L) {
  dog.armed = 0;
  if (!demon_interrupted || deferred) settle_hook(L);
}
