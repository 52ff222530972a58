/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** binding.h — the Lua binding of the demon engine, as the programs that
** embed it see it (the demon command, the terminal view).
**
** demon_openlibs is all a program needs: it opens Lua's standard
** libraries, makes `require "demon"` and the embedded modules of lua/
** available, and sets the global `demon`.
**
** Interrupts.  One Ctrl-C (or SIGTERM) must stop whatever runs, Lua or
** engine.  While demon_sigint_catch is in force, SIGINT and SIGTERM set
** demon_interrupted to the signal's number (every dm_run of the binding
** watches it through dm_limits.interrupt) and a Lua hook that raises
** "interrupted" at the next Lua instruction.  The handler is reset on
** delivery, so a second signal kills the process if the first one could
** not be heard.  A sim:run that writes checkpoints saves one before it
** raises (docs/reliability.md).
**
** The watchdog.  For a program that must stay responsive while a script's
** callback runs (the terminal view): demon_watchdog_arm installs a count
** hook that every `instructions` Lua instructions calls poll (if not NULL)
** and checks a deadline `seconds` after arming (if > 0).  When poll
** returns a message, or the deadline has passed, the hook disarms the
** watchdog and raises a Lua error with that message ("stopped by the
** watchdog: ..." for the deadline) in the running Lua code, which unwinds
** to the nearest pcall.  Only Lua code is watched: the engine inside
** sim:run is stopped by setting demon_interrupted instead (which a poll
** function may do too).  The hook lives in the thread L and in coroutines
** created after arming.  Signals and the watchdog share the one hook.
*/
#ifndef DEMON_BINDING_H
#define DEMON_BINDING_H

#include <signal.h>
#include <lua.h>
#include "demon.h"

#define DEMON_SIM "demon.sim"     /* the metatable (and type name) of a sim */

/* Set to the signal's number by SIGINT or SIGTERM; cleared by whoever
   raises the "interrupted" error.  demon_last_signal is never cleared: a
   script that fails after a signal exits with 128 + that number. */
extern volatile sig_atomic_t demon_interrupted;
extern volatile sig_atomic_t demon_last_signal;

int luaopen_demon(lua_State *L);
/* Raises a Lua error on failure (it runs lua/prelude.lua): call it in
   protected mode, as the demon command does. */
void demon_openlibs(lua_State *L);

/* The engine's simulation inside the value at index i, or NULL if that is
   not an open demon.sim.  For C code that shows or measures a sim made
   by a script. */
dm_sim *demon_tosim(lua_State *L, int i);

/* Catch SIGINT, SIGTERM and SIGHUP (despite the name) into L; put back the
   default actions. */
void demon_sigint_catch(lua_State *L);
void demon_sigint_release(void);
/* The interrupt target: the Lua state whose running code a signal stops
   (demon_sigint_catch sets it; a program with signal handlers of its own,
   the terminal view, points it at the code it is about to run; NULL:
   none).  demon_interrupt_by(sig), async-signal-safe, is what a signal
   does to it: demon_interrupted and demon_last_signal to sig, and the
   hook that raises "interrupted" at its next instruction (unless
   deferred).  One place for both the demon command and the view. */
void demon_interrupt_target(lua_State *L);
/* coroutine.resume and coroutine.wrap that a signal reaches inside the
   coroutine too (after luaL_openlibs). */
void demon_coroutine_targets(lua_State *L);
void demon_interrupt_by(int sig);
/* Raise the "interrupted" error in L, clearing the flag and the hook. */
int demon_interrupt_error(lua_State *L);
/* While on, a signal sets only the flag, and whoever turned it on must
   look at demon_interrupted and raise.  Returns the previous setting. */
int demon_defer_interrupts(int on);
const char *demon_signal_name(int sig);     /* "SIGTERM" */

/* The grace period (interrupt.c): with demon_grace_mode(DEMON_GRACE_ON),
   a first signal not acted on within DEMON_GRACE_SECONDS ends the process
   with 128 + the signal (a fixed message, nothing saved).
   demon_signal_acted_on(sig) stops the alarm (whoever raises the
   signal's error calls it), unless the grace is DEMON_GRACE_STICKY
   (--safe: a script that catches "interrupted" still ends).  Off by
   default: demon sweep waits for its runs inside os.execute, and must
   hear how they ended.
   demon_grace_hold(1) holds the alarm while a checkpoint is written, 0
   gives a whole grace again; returns the previous setting. */
#define DEMON_GRACE_SECONDS 3
#define DEMON_GRACE_TEXT "3"                 /* the same, for fixed messages */
void demon_signal_acted_on(int sig);
int demon_grace_hold(int on);
enum { DEMON_GRACE_OFF, DEMON_GRACE_ON, DEMON_GRACE_STICKY };
void demon_grace_mode(int mode);

/* The limits of --safe.  Exit statuses of the demon command when one
   stops a script (docs/lua-api.md). */
#define DEMON_EXIT_MEMORY 3
#define DEMON_EXIT_CPU 4
/* CPU time (interrupt.c): RLIMIT_CPU of `seconds`; at the limit the
   running Lua code or engine stops with "stopped: the script used more
   than N s of CPU time ...", or after the grace the process exits with
   DEMON_EXIT_CPU.  Returns -1 with a message in err if it cannot be set. */
int demon_cpu_limit(long seconds, char *err, size_t errlen);
int demon_cpu_limit_hit(void);
/* Memory (limits.c): from now on L's allocations and the engine's memory
   behind its sims count against `bytes`.  demon_memory_limit_of says the
   cap (0: none); demon_memory_refusal(L, msg) returns the reason when
   msg is the error of a demon.new or sim:add refused by the cap (an
   allocation Lua itself was refused ends with LUA_ERRMEM instead).
   demon_memory_size formats bytes ("64 MiB"). */
void demon_memory_limit(lua_State *L, size_t bytes);
size_t demon_memory_limit_of(lua_State *L);
const char *demon_memory_refusal(lua_State *L, const char *msg);
const char *demon_memory_size(char buf[32], double bytes);

/* The watchdog (above).  poll returns NULL to let the code go on, or the
   message of the error that stops it. */
typedef const char *(*demon_watchdog_poll)(lua_State *L, void *ud);
void demon_watchdog_arm(lua_State *L, int instructions, double seconds,
                        demon_watchdog_poll poll, void *ud);
void demon_watchdog_disarm(lua_State *L);

/* The message handler of the demon command (report.c), for lua_pcall
   (and, as demon.errorhandler, for xpcall): the message alone, in one
   line, for a mistake in a call that the binding or the library reports
   at the caller's line; with a traceback for an error inside the Lua files of lua/,
   an error the script's own code raised at a place, or when the
   environment variable DEMON_TRACEBACK is set (not "" or "0"). */
int demon_msghandler(lua_State *L);

/* The sandbox of `demon --safe` (safe.c): call after demon_openlibs.
   Removes io, os (but os.clock and os.time), debug, dofile, loadfile,
   binary chunks and C modules, and makes every demon function that reads
   or writes a file refuse; require finds the built-in modules and Lua
   files beside `script` (the script's path; NULL: none). */
void demon_sandbox(lua_State *L, const char *script);
/* Is L sandboxed?  For binding code that touches files. */
int demon_sandboxed(lua_State *L);

#endif
