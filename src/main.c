/*
** main.c — the demon command.
**
**   demon SCRIPT.lua [ARGS...]   run a script with the demon module
**   demon -e CODE ...            run a chunk given on the command line
**   demon --safe SCRIPT ...      run a script someone shared, sandboxed
**   demon --traceback SCRIPT ... a traceback with every error
**   demon COMMAND [ARGS...]      run a subcommand (bench, ...)
**
** Scripts run as under the lua interpreter: the same global `arg`, the
** arguments as `...`.  An error is reported in one line when it is a
** mistake in a call (a traceback adds nothing but C frames), with a
** traceback when it is a bug (src/lua/report.c says which is which).
** Exit status:
** 0 success, 1 an error in the Lua code (or in opening it), 2 a bad
** command line, 128 + N when signal N (SIGINT, SIGTERM) stopped it.
*/
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>
#include "binding.h"
#include "bench.h"
#include "watch.h"

#ifndef DEMON_VERSION
#define DEMON_VERSION DM_VERSION
#endif

#define EXIT_USAGE 2

static const char *progname = "demon";

/* ** Subcommands ******************************************************** */

/* `demon NAME ARGS...` calls run(argc, argv) with argv[0] = NAME; its
   return value is the exit status.  Adding a command is adding a line. */
static int lua_command(int argc, char **argv);   /* commands written in Lua */
static const struct command {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *help;
} commands[] = {
  {"bench", demon_bench, "measure the engine's speed (demon bench --help)"},
  {"watch", demon_watch, "the live terminal view of a scenario (demon watch --help)"},
  {"sweep", lua_command, "run a script over a grid of parameters and seeds (demon sweep --help)"},
  {"merge", lua_command, "gather the results of a sweep into one table (demon merge DIR)"},
  {NULL, NULL, NULL}
};

static const struct command *find_command(const char *name) {
  for (const struct command *c = commands; c->name; c++)
    if (strcmp(c->name, name) == 0) return c;
  return NULL;
}

static void usage(FILE *f) {
  fprintf(f,
          "usage: %s SCRIPT.lua [ARGS...]        run a Lua script (\"-\": standard input)\n"
          "       %s -e CODE [SCRIPT [ARGS...]]  run CODE, then the script if one is given\n"
          "       %s --safe [-e CODE] SCRIPT ...  the same without io, os, debug, binary\n"
          "                                      chunks, C modules or file access (a shared script)\n"
          "       %s --traceback ...             show the traceback of every error (also:\n"
          "                                      DEMON_TRACEBACK=1 in the environment, which\n"
          "                                      reaches demon sweep and demon merge too)\n"
          "       %s COMMAND [ARGS...]           run a command (below)\n"
          "       %s --help | --version\n"
          "commands:\n",
          progname, progname, progname, progname, progname, progname);
  for (const struct command *c = commands; c->name; c++)
    fprintf(f, "  %-10s %s\n", c->name, c->help);
  fprintf(f, "Scripts see the module as the global `demon` (or require \"demon\");\n"
             "see docs/lua-api.md.\n");
}

/* ** Messages *********************************************************** */

static void message(const char *msg) {
  fprintf(stderr, "%s: %s\n", progname, msg);
  fflush(stderr);
}

/* Print the error on top of the stack, if status says there is one. */
static int report(lua_State *L, int status) {
  if (status != LUA_OK) {
    const char *msg = lua_tostring(L, -1);
    message(msg ? msg : "(error object is not a string)");
    lua_pop(L, 1);
  }
  return status;
}

/* Call the function below its narg arguments, catching Ctrl-C meanwhile;
   demon_msghandler decides whether the message gets a traceback. */
static int docall(lua_State *L, int narg) {
  int base = lua_gettop(L) - narg;
  lua_pushcfunction(L, demon_msghandler);
  lua_insert(L, base);
  demon_sigint_catch(L);
  int status = lua_pcall(L, narg, 0, base);
  demon_sigint_release();
  lua_remove(L, base);
  return status;
}

/* ** The command line *************************************************** */

typedef struct {
  int script;              /* index of the script in argv, 0 if none */
  int has_code;            /* some -e */
  int safe;                /* --safe: the sandbox */
} options;

/* Check the options before the script; exit on --help, --version or a
   mistake. */
static options collect(int argc, char **argv) {
  options o = {0, 0, 0};
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (a[0] != '-' || strcmp(a, "-") == 0) {
      o.script = i;
      return o;
    }
    if (strcmp(a, "--") == 0) {
      o.script = i + 1 < argc ? i + 1 : 0;
      return o;
    }
    if (strcmp(a, "-e") == 0) {
      if (++i >= argc) {
        message("'-e' needs an argument (the Lua code to run)");
        exit(EXIT_USAGE);
      }
      o.has_code = 1;
    } else if (strcmp(a, "--safe") == 0) {
      o.safe = 1;
    } else if (strcmp(a, "--traceback") == 0) {
      setenv("DEMON_TRACEBACK", "1", 1);     /* for the programs it starts too */
    } else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage(stdout);
      exit(EXIT_SUCCESS);
    } else if (strcmp(a, "--version") == 0 || strcmp(a, "-v") == 0) {
      printf("demon %s (%s)\n", DEMON_VERSION, LUA_RELEASE);
      exit(EXIT_SUCCESS);
    } else {
      fprintf(stderr, "%s: unknown option '%s'\n", progname, a);
      usage(stderr);
      exit(EXIT_USAGE);
    }
  }
  return o;
}

/* The global `arg`, as lua sets it: the script at 0, its arguments at
   1, 2, ..., the command and its options at negative indices (with no
   script, the command is at 0). */
static void create_arg(lua_State *L, char **argv, int argc, int script) {
  lua_createtable(L, argc - script - 1 > 0 ? argc - script - 1 : 0, script + 1);
  for (int i = 0; i < argc; i++) {
    lua_pushstring(L, argv[i]);
    lua_rawseti(L, -2, i - script);
  }
  lua_setglobal(L, "arg");
}

static int run_code(lua_State *L, const char *code) {
  int status = luaL_loadbufferx(L, code, strlen(code), "=(command line)", "t");
  if (status == LUA_OK) status = docall(L, 0);
  return report(L, status);
}

/* The script argv[0] with the arguments argv[1..] as `...`.  A sandboxed
   script must be text: a binary chunk can crash the Lua VM. */
static int run_script(lua_State *L, char **argv, int safe) {
  const char *fname = argv[0];
  if (strcmp(fname, "-") == 0 && strcmp(argv[-1], "--") != 0) fname = NULL;  /* stdin */
  int status = luaL_loadfilex(L, fname, safe ? "t" : NULL);
  if (status == LUA_OK) {
    int n = 0;
    while (argv[n + 1]) n++;
    luaL_checkstack(L, n, "too many arguments to the script");
    for (int i = 1; i <= n; i++) lua_pushstring(L, argv[i]);
    status = docall(L, n);
  }
  return report(L, status);
}

/* Everything that touches Lua, in protected mode: the -e chunks in order,
   then the script.  Leaves true on success. */
static int pmain(lua_State *L) {
  int argc = (int)lua_tointeger(L, 1);
  char **argv = lua_touserdata(L, 2);
  const options *o = lua_touserdata(L, 3);
  luaL_checkversion(L);
  demon_openlibs(L);
  if (o->safe) demon_sandbox(L);
  create_arg(L, argv, argc, o->script);
  lua_gc(L, LUA_GCRESTART);
  lua_gc(L, LUA_GCGEN, 0, 0);
  int last = o->script ? o->script : argc;
  for (int i = 1; i < last; i++)
    if (strcmp(argv[i], "-e") == 0 && run_code(L, argv[++i]) != LUA_OK) return 0;
  if (o->script && run_script(L, argv + o->script, o->safe) != LUA_OK) return 0;
  lua_pushboolean(L, 1);
  return 1;
}

/* ** Commands written in Lua ******************************************** */

/* require("demon.NAME").main(NAME, ARGS...) for `demon NAME ARGS...`
   (lua/sweep.lua serves sweep and merge); its result is the exit status. */
static int pcommand(lua_State *L) {
  int argc = (int)lua_tointeger(L, 1);
  char **argv = lua_touserdata(L, 2);
  luaL_checkversion(L);
  demon_openlibs(L);
  lua_gc(L, LUA_GCRESTART);
  lua_getglobal(L, "require");
  lua_pushliteral(L, "demon.sweep");
  lua_call(L, 1, 1);
  lua_getfield(L, -1, "main");
  for (int i = 0; i < argc; i++) lua_pushstring(L, argv[i]);
  int base = lua_gettop(L) - argc;
  lua_pushcfunction(L, demon_msghandler);
  lua_insert(L, base);
  demon_sigint_catch(L);
  int status = lua_pcall(L, argc, 1, base);
  demon_sigint_release();
  if (status != LUA_OK) return lua_error(L);
  return 1;
}

static int lua_command(int argc, char **argv) {
  lua_State *L = luaL_newstate();
  if (L == NULL) {
    message("cannot create a Lua state: not enough memory");
    return EXIT_FAILURE;
  }
  lua_gc(L, LUA_GCSTOP);
  lua_pushcfunction(L, pcommand);
  lua_pushinteger(L, argc);
  lua_pushlightuserdata(L, argv);
  int status = report(L, lua_pcall(L, 2, 1, 0));
  int code = status == LUA_OK && lua_isinteger(L, -1) ? (int)lua_tointeger(L, -1) : EXIT_FAILURE;
  lua_close(L);
  if (status != LUA_OK && demon_last_signal) return 128 + demon_last_signal;
  return code;
}

int main(int argc, char **argv) {
  /* A file that outgrows the file size limit (ulimit -f) would otherwise
     kill the process silently with SIGXFSZ, in the middle of a write;
     ignored, the write fails with EFBIG and is reported, naming the file,
     and the previous file stays whole (docs/reliability.md). */
  signal(SIGXFSZ, SIG_IGN);
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  const struct command *c = find_command(argv[1]);
  if (c) return c->run(argc - 1, argv + 1);
  options o = collect(argc, argv);
  if (!o.script && !o.has_code) {
    usage(stderr);
    return EXIT_USAGE;
  }
  lua_State *L = luaL_newstate();
  if (L == NULL) {
    message("cannot create a Lua state: not enough memory");
    return EXIT_FAILURE;
  }
  lua_gc(L, LUA_GCSTOP);       /* no collection while the libraries load */
  lua_pushcfunction(L, pmain);
  lua_pushinteger(L, argc);
  lua_pushlightuserdata(L, argv);
  lua_pushlightuserdata(L, &o);
  int status = lua_pcall(L, 3, 1, 0);
  int ok = lua_toboolean(L, -1);
  report(L, status);
  lua_close(L);                /* closes, and so flushes, every file the script left open */
  if (status == LUA_OK && ok) return EXIT_SUCCESS;
  /* A script that a signal stopped ends as the shell expects of one
     killed by it (130 for Ctrl-C, 143 for SIGTERM). */
  return demon_last_signal ? 128 + demon_last_signal : EXIT_FAILURE;
}
