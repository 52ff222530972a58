/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** interrupt.c — stopping Lua code and the engine: Ctrl-C, SIGTERM (and
** SIGHUP, the terminal gone, handled as SIGTERM), and a watchdog for
** callbacks that must not run away.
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
**
** The grace period.  A hook fires only between Lua instructions, and the
** engine looks at the flag only between events: time spent inside one
** call of C code (string.find with a pathological pattern, a sort of a
** huge table) escapes both.  So the first signal also starts an alarm of
** DEMON_GRACE_SECONDS; if it rings before the signal was acted on, the
** handler writes a fixed message and _exits with 128 + the signal — only
** async-signal-safe calls, no checkpoint (the state may be halfway
** through an update; the last checkpoint on disk stays whole).  Acting on
** the signal (the hook's error, a checkpointed run's stop) stops the
** alarm, except under --safe, where a script that catches "interrupted"
** still ends when the grace runs out.  Saving a checkpoint holds the
** alarm until the file is in place (demon_grace_hold).
**
** The CPU limit of --safe --max-seconds: RLIMIT_CPU, whose soft limit
** sends SIGXCPU, which is handled like a signal (the flag, the hook, the
** error "... CPU time ..." and a grace of its own, CPU_GRACE_SECONDS),
** except that nothing stops its alarm; the hard limit, a second later
** than the grace, is the kernel's SIGKILL should even that fail.  A
** script that waits (a write to a pipe nobody reads, a read that never
** returns) uses no CPU time, so the same limit counts wall-clock time too,
** twice the CPU time's (WALL_PER_CPU: a busy machine may give a script
** half a core): a POSIX timer on the monotonic clock sends WALL_SIGNAL,
** handled as SIGXCPU, with a message of its own; a call it interrupts
** returns EINTR (no SA_RESTART), and the grace ends the process if the
** script does not stop.
*/
#define _POSIX_C_SOURCE 200809L   /* timer_create */
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>
#include <errno.h>
#include <lauxlib.h>
#include <lualib.h>
#include "binding.h"
#include "util/clock.h"

volatile sig_atomic_t demon_interrupted = 0;
volatile sig_atomic_t demon_last_signal = 0;
static volatile sig_atomic_t deferred = 0;

static lua_State *volatile watched;   /* the state a signal's hook goes into (the target) */
static volatile sig_atomic_t catching = 0;    /* demon_sigint_catch is in force */

/* The grace period: what to say and the exit status when it runs out. */
static volatile sig_atomic_t grace_status = 0;  /* 0: no grace is running */
static volatile sig_atomic_t grace_held = 0;
static volatile sig_atomic_t grace_mode = DEMON_GRACE_OFF;
static const char *volatile grace_message = "";
static char cpu_message[160];             /* the error of the CPU limit */
static char cpu_exit_message[200];        /* written when even the grace ran out */
static volatile sig_atomic_t cpu_hit = 0;
static char wall_message[200];            /* the error of the wall-clock limit */
static char wall_exit_message[240];
#define WALL_SIGNAL (SIGRTMIN + 1)
#define WALL_PER_CPU 2
#define WALL_EXTRA 10

/* A signal of a time limit: CPU or wall-clock. */
static int time_signal(int sig) { return sig == SIGXCPU || sig == WALL_SIGNAL; }

/* The watchdog (one at a time). */
static struct {
  int armed;
  int instructions;                   /* the hook's period */
  double deadline;                    /* monotonic seconds; 0: none */
  double seconds;                     /* as armed, for the message */
  demon_watchdog_poll poll;
  void *ud;
} dog;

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
  int late = !why && dog.deadline > 0 && util_monotonic_seconds() > dog.deadline;
  if (!why && !late) return;
  demon_watchdog_disarm(L);          /* one trip, one error */
  if (why) luaL_error(L, "%s", why);
  luaL_error(L, "stopped by the watchdog: the Lua code ran for more than %f s", (lua_Number)seconds);
}

/* ** The grace period ************************************************** */

static const char sigint_message[] =
  "demon: interrupted, and still busy " DEMON_GRACE_TEXT " s later (inside one long call of C "
  "code?): stopped at once, nothing saved\n";
static const char sigterm_message[] =
  "demon: SIGTERM, and still busy " DEMON_GRACE_TEXT " s later (inside one long call of C "
  "code?): stopped at once, nothing saved\n";
static const char sighup_message[] =
  "demon: SIGHUP, and still busy " DEMON_GRACE_TEXT " s later (inside one long call of C "
  "code?): stopped at once, nothing saved\n";

static void on_alarm(int sig) {
  (void)sig;
  if (grace_held || !grace_status) return;
  ssize_t w = write(STDERR_FILENO, grace_message, strlen(grace_message));
  (void)w;
  _exit(grace_status);
}

/* In a signal handler: start the grace, once. */
static void start_grace(int status, const char *msg, unsigned seconds) {
  if (grace_status) return;
  grace_message = msg;
  grace_status = status;
  if (!grace_held) alarm(seconds);
}

/* The signal was acted on: stop the alarm, unless nothing may stop it. */
void demon_signal_acted_on(int sig) {
  if (time_signal(sig) || grace_mode == DEMON_GRACE_STICKY || grace_held) return;
  alarm(0);
  grace_status = 0;
}

int demon_grace_hold(int on) {
  int was = grace_held;
  grace_held = on;
  if (on) alarm(0);
  else if (grace_status) alarm(DEMON_GRACE_SECONDS);   /* a whole grace after the save */
  return was;
}

void demon_grace_mode(int mode) { grace_mode = mode; }

static void hook(lua_State *L, lua_Debug *ar) {
  (void)ar;
  if (demon_interrupted && !deferred) demon_interrupt_error(L);
  if (dog.armed) check_watchdog(L);
}

/* The hook at the next instruction of the target, unless the signal is
   deferred (or there is no Lua code to stop). */
static void raise_soon(void) {
  lua_State *L = watched;
  if (!deferred && L) lua_sethook(L, hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKLINE | LUA_MASKCOUNT, 1);
}

void demon_interrupt_target(lua_State *L) { watched = L; }

void demon_interrupt_by(int sig) {
  demon_interrupted = sig;
  demon_last_signal = sig;
  raise_soon();
}

static unsigned long interrupts_raised = 0;   /* by demon_interrupt_error, ever */

int demon_interrupt_error(lua_State *L) {
  int sig = demon_interrupted;
  demon_interrupted = 0;
  interrupts_raised++;
  settle_hook(L);
  demon_signal_acted_on(sig);
  if (sig == SIGXCPU) return luaL_error(L, "%s", cpu_message);
  if (sig == WALL_SIGNAL) return luaL_error(L, "%s", wall_message);
  /* Ctrl-C is the usual case and says "interrupted", as lua.c does; a
     flag set by other code (the terminal view's keys) is not a signal. */
  if (sig != SIGTERM && sig != SIGHUP) return luaL_error(L, "interrupted");
  return luaL_error(L, "interrupted by %s", demon_signal_name(sig));
}

const char *demon_signal_name(int sig) {
  switch (sig) {
  case SIGINT: return "SIGINT";
  case SIGTERM: return "SIGTERM";
  case SIGHUP: return "SIGHUP";
  default: return "a signal";
  }
}

/* SA_RESETHAND has already put back the default action, so a second
   signal kills the process if this one goes unheard. */
static void on_signal(int sig) {
  if (grace_mode != DEMON_GRACE_OFF)
    start_grace(128 + sig,
                sig == SIGINT ? sigint_message : sig == SIGHUP ? sighup_message : sigterm_message,
                DEMON_GRACE_SECONDS);
  demon_interrupt_by(sig);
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
  set_handler(SIGALRM, on_alarm, 0);        /* stays: a grace outlives the call */
  set_handler(SIGINT, on_signal, SA_RESETHAND);
  set_handler(SIGTERM, on_signal, SA_RESETHAND);
  set_handler(SIGHUP, on_signal, SA_RESETHAND);
  catching = 1;
}

void demon_sigint_release(void) {
  catching = 0;
  set_handler(SIGINT, SIG_DFL, 0);
  set_handler(SIGTERM, SIG_DFL, 0);
  set_handler(SIGHUP, SIG_DFL, 0);
}

/* ** Coroutines ********************************************************
** A signal's hook goes into the target thread only, and a coroutine is a
** thread of its own: a loop inside one would run on until the grace ran
** out.  So coroutine.resume and coroutine.wrap are replaced by versions
** that make the coroutine the target while it runs and put the resumer
** back when it yields or ends.  An interrupt raised inside a coroutine
** ends it, and its resumer raises the same error in turn, up to the main
** script: the coroutine cannot swallow a Ctrl-C by ignoring what resume
** returns.  The rest is lcorolib's: the same results and messages. */

/* Resume co with the n values on top of L: results (or the error) on L,
   their count returned, -1 after an error (its message on top). */
static int resume_as_target(lua_State *L, lua_State *co, int n) {
  if (!lua_checkstack(co, n)) {
    lua_pushliteral(L, "too many arguments to resume");
    return -1;
  }
  lua_xmove(L, co, n);
  lua_State *was = watched;
  unsigned long raised = interrupts_raised;
  watched = co;
  if (demon_interrupted && !deferred) raise_soon();   /* a signal the resumer had not met */
  int nres, status = lua_resume(co, L, n, &nres);
  watched = was;
  if (demon_interrupted && !deferred) raise_soon();   /* met by neither yet: the resumer's */
  if (status == LUA_OK || status == LUA_YIELD) {
    if (!lua_checkstack(L, nres + 1)) {
      lua_pop(co, nres);
      lua_pushliteral(L, "too many results to resume");
      return -1;
    }
    lua_xmove(co, L, nres);
    return nres;
  }
  lua_xmove(co, L, 1);                        /* the error */
  if (interrupts_raised != raised) {          /* an interrupt ended it: on up */
    lua_resetthread(co);
    lua_error(L);
  }
  return -1;
}

static int co_resume(lua_State *L) {
  lua_State *co = lua_tothread(L, 1);
  luaL_argexpected(L, co, 1, "coroutine");
  int r = resume_as_target(L, co, lua_gettop(L) - 1);
  if (r < 0) {
    lua_pushboolean(L, 0);
    lua_insert(L, -2);
    return 2;
  }
  lua_pushboolean(L, 1);
  lua_insert(L, -(r + 1));
  return r + 1;
}

static int co_wrapped(lua_State *L) {
  lua_State *co = lua_tothread(L, lua_upvalueindex(1));
  int r = resume_as_target(L, co, lua_gettop(L));
  if (r >= 0) return r;
  int status = lua_status(co);
  if (status != LUA_OK && status != LUA_YIELD) {   /* an error: close its variables */
    lua_resetthread(co);
    lua_xmove(co, L, 1);
  }
  if (lua_type(L, -1) == LUA_TSTRING) {        /* the error's place, as lcorolib adds it */
    luaL_where(L, 1);
    lua_insert(L, -2);
    lua_concat(L, 2);
  }
  return lua_error(L);
}

static int co_wrap(lua_State *L) {
  luaL_checktype(L, 1, LUA_TFUNCTION);
  lua_State *co = lua_newthread(L);
  lua_pushvalue(L, 1);
  lua_xmove(L, co, 1);
  lua_pushcclosure(L, co_wrapped, 1);
  return 1;
}

void demon_coroutine_targets(lua_State *L) {
  lua_getglobal(L, LUA_COLIBNAME);
  if (lua_istable(L, -1)) {
    lua_pushcfunction(L, co_resume);
    lua_setfield(L, -2, "resume");
    lua_pushcfunction(L, co_wrap);
    lua_setfield(L, -2, "wrap");
  }
  lua_pop(L, 1);
}

/* ** The CPU limit ***************************************************** */

/* Enough for the hook or the engine to unwind; none of it is for saving
   (nothing is saved under --safe). */
#define CPU_GRACE_SECONDS 1

/* Again every second past the soft limit: only the first one counts.
   Outside demon_sigint_catch (lua_close running a finalizer) there is no
   hook to set, only the grace. */
static void on_cpu_limit(int sig) {
  if (cpu_hit) return;
  cpu_hit = 1;
  start_grace(DEMON_EXIT_CPU, sig == SIGXCPU ? cpu_exit_message : wall_exit_message,
              CPU_GRACE_SECONDS);
  if (!catching) return;
  demon_interrupted = sig;
  raise_soon();
}

/* The wall-clock limit: one shot of a timer on the monotonic clock (the
   process's only one; alarm() stays the grace's). */
static int wall_limit(long seconds, char *err, size_t errlen) {
  long wall = seconds * WALL_PER_CPU + WALL_EXTRA;
  snprintf(wall_message, sizeof wall_message,
           "stopped: the script took more than %ld s of wall-clock time, waiting (demon "
           "--max-seconds %ld: %ld s of CPU time, %ld s in all)", wall, seconds, seconds, wall);
  snprintf(wall_exit_message, sizeof wall_exit_message, "demon: %s\n", wall_message);
  set_handler(WALL_SIGNAL, on_cpu_limit, 0);
  struct sigevent ev;
  memset(&ev, 0, sizeof ev);
  ev.sigev_notify = SIGEV_SIGNAL;
  ev.sigev_signo = WALL_SIGNAL;
  timer_t timer;
  struct itimerspec at;
  memset(&at, 0, sizeof at);
  at.it_value.tv_sec = (time_t)wall;
  if (timer_create(CLOCK_MONOTONIC, &ev, &timer) != 0 || timer_settime(timer, 0, &at, NULL) != 0) {
    snprintf(err, errlen, "cannot limit the wall-clock time to %ld s: %s", wall, strerror(errno));
    return -1;
  }
  return 0;
}

int demon_cpu_limit(long seconds, char *err, size_t errlen) {
  snprintf(cpu_message, sizeof cpu_message,
           "stopped: the script used more than %ld s of CPU time (demon --max-seconds %ld)",
           seconds, seconds);
  snprintf(cpu_exit_message, sizeof cpu_exit_message, "demon: %s\n", cpu_message);
  struct rlimit r;
  if (getrlimit(RLIMIT_CPU, &r) != 0) r.rlim_max = RLIM_INFINITY;
  rlim_t hard = (rlim_t)seconds + CPU_GRACE_SECONDS + 1;
  if (r.rlim_max != RLIM_INFINITY && r.rlim_max < hard) hard = r.rlim_max;
  r.rlim_cur = (rlim_t)seconds < hard ? (rlim_t)seconds : hard;
  r.rlim_max = hard;
  set_handler(SIGALRM, on_alarm, 0);
  set_handler(SIGXCPU, on_cpu_limit, 0);
  if (setrlimit(RLIMIT_CPU, &r) != 0) {
    snprintf(err, errlen, "cannot limit the CPU time to %ld s: %s", seconds, strerror(errno));
    return -1;
  }
  return wall_limit(seconds, err, errlen);
}

int demon_cpu_limit_hit(void) { return cpu_hit; }

int demon_defer_interrupts(int on) {
  int was = deferred;
  deferred = on;
  if (!on && demon_interrupted) raise_soon();    /* a signal nobody dealt with: raise it now */
  return was;
}

/* ** The watchdog ******************************************************* */

void demon_watchdog_arm(lua_State *L, int instructions, double seconds, demon_watchdog_poll poll,
                        void *ud) {
  dog.instructions = instructions > 0 ? instructions : 10000;
  dog.seconds = seconds;
  dog.deadline = seconds > 0 ? util_monotonic_seconds() + seconds : 0;
  dog.poll = poll;
  dog.ud = ud;
  dog.armed = 1;
  if (!demon_interrupted || deferred) settle_hook(L);
}

void demon_watchdog_disarm(lua_State *L) {
  dog.armed = 0;
  if (!demon_interrupted || deferred) settle_hook(L);
}
