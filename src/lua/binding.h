/*
** binding.h — the Lua binding of the demon engine, as the programs that
** embed it see it (the demon command, the terminal view).
**
** demon_openlibs is all a program needs: it opens Lua's standard
** libraries, makes `require "demon"` and the embedded modules of lua/
** available, and sets the global `demon`.
**
** Interrupts.  One Ctrl-C must stop whatever runs, Lua or engine.  While
** demon_sigint_catch is in force, SIGINT sets demon_interrupted (which
** every dm_run of the binding watches through dm_limits.interrupt) and a
** Lua hook that raises "interrupted" at the next Lua instruction.  The
** handler is reset on delivery, so a second Ctrl-C kills the process if
** the first one could not be heard.
*/
#ifndef DEMON_BINDING_H
#define DEMON_BINDING_H

#include <signal.h>
#include <lua.h>
#include "demon.h"

#define DEMON_SIM "demon.sim"     /* the metatable (and type name) of a sim */

/* Set by SIGINT; cleared by whoever raises the "interrupted" error. */
extern volatile sig_atomic_t demon_interrupted;

int luaopen_demon(lua_State *L);
/* Raises a Lua error on failure (it runs lua/prelude.lua): call it in
   protected mode, as the demon command does. */
void demon_openlibs(lua_State *L);

/* The engine's simulation inside the value at index i, or NULL if that is
   not an open demon.sim.  For C code that shows or measures a sim made
   by a script. */
dm_sim *demon_tosim(lua_State *L, int i);

void demon_sigint_catch(lua_State *L);
void demon_sigint_release(void);
/* Raise the "interrupted" error in L, clearing the flag and the hook. */
int demon_interrupt_error(lua_State *L);

#endif
