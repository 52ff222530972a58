/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** sys.c — the module demon.sys: the few things the Lua library needs of
** the system (folders, processes, cores), without a shell in between.
**
**   local sys = require "demon.sys"
**   sys.mkdir(path)                  --> true | nil, message   (as mkdir -p)
**   sys.list(path)                   --> { names, sorted } | nil, message
**   sys.cores()                      --> the cores this process may use
**   sys.isatty(io.stderr)            --> true when that file is a terminal
**   sys.clock()                      --> seconds of the monotonic clock
**   sys.spawn(argv [, { log = FILE, dir = DIR }])  --> pid | nil, message
**   sys.wait(pid or { pids } [, seconds])  --> pid, code, signal | nil (time out)
**   sys.kill(pid [, "TERM"])         --> true | nil, message
**
** A spawned process leads a session and process group of its own (as
** setsid(1) makes it), reads /dev/null, and writes both its outputs to
** FILE when given, and runs in the folder DIR when given (FILE is named
** from where demon runs, before it moves): a Ctrl-C at the terminal reaches only this process,
** which decides what to stop, and sys.kill reaches the whole group.
** sys.wait reaps only the processes it is given — never a child of
** io.popen — and sleeps until one of them ends (SIGCHLD), a signal
** interrupts it ("interrupted", as everywhere), or `seconds` pass.
**
** Mistakes in the arguments raise; what the system refuses comes back as
** nil and a message naming the file or process and the reason
** ("cannot make the folder out/x: Permission denied").  Refused under
** demon --safe, but sys.cores, sys.isatty and sys.clock.
*/
#define _GNU_SOURCE              /* sched_getaffinity, CPU_COUNT */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <lauxlib.h>
#include "internal.h"
#include "util/clock.h"

static int fail_errno(lua_State *L, const char *what, const char *name, int why) {
  luaL_pushfail(L);
  lua_pushfstring(L, "%s %s: %s", what, name, strerror(why));
  return 2;
}

/* ** Folders ************************************************************/

/* One folder of the path: made, or there already as a folder. */
static int make_one(const char *path) {
  if (mkdir(path, 0777) == 0) return 0;
  int why = errno;
  struct stat st;
  if (why == EEXIST) return stat(path, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : ENOTDIR;
  return why;
}

static int sys_mkdir(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.sys.mkdir");
  size_t len;
  dl_place fn = dl_place_of("demon.sys.mkdir"), p = dl_key(&fn, "path");
  const char *path = dl_string(L, 1, &p, "a folder name", &len);
  if (len == 0) return dl_error(L, &p, "expected a folder name, got an empty string");
  char *prefix = lua_newuserdatauv(L, len + 1, 0);
  memcpy(prefix, path, len + 1);
  for (size_t i = 1; i <= len; i++) {         /* each folder on the way, then the last */
    if (prefix[i] != '/' && prefix[i] != '\0') continue;
    if (prefix[i - 1] == '/') continue;         /* "a//b", a trailing "/" */
    char c = prefix[i];
    prefix[i] = '\0';
    int why = make_one(prefix);
    prefix[i] = c;
    if (why) return fail_errno(L, "cannot make the folder", path, why);
  }
  lua_pushboolean(L, 1);
  return 1;
}

static int by_name(const void *a, const void *b) {
  return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The names, sorted byte by byte (the same order everywhere). */
static int sys_list(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.sys.list");
  dl_place fn = dl_place_of("demon.sys.list"), p = dl_key(&fn, "path");
  const char *path = dl_string(L, 1, &p, "a folder name", NULL);
  DIR *d = opendir(path);
  if (!d) return fail_errno(L, "cannot list", path, errno);
  lua_newtable(L);
  int n = 0;
  struct dirent *e;
  errno = 0;
  while ((e = readdir(d)) != NULL) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    lua_pushstring(L, e->d_name);
    lua_rawseti(L, -2, ++n);
  }
  int why = errno;
  closedir(d);
  if (why) return fail_errno(L, "cannot list", path, why);
  const char **names = lua_newuserdatauv(L, (size_t)(n > 0 ? n : 1) * sizeof *names, 0);
  for (int i = 0; i < n; i++) {
    lua_rawgeti(L, -2, i + 1);
    names[i] = lua_tostring(L, -1);            /* anchored by the table */
    lua_pop(L, 1);
  }
  qsort(names, (size_t)n, sizeof *names, by_name);
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    lua_pushstring(L, names[i]);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

/* ** Cores **************************************************************/

/* As nproc counts them: the processors this process may run on (a batch
   system's affinity mask), else those online. */
static int sys_cores(lua_State *L) {
  long n = 0;
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) n = CPU_COUNT(&set);
  if (n < 1) n = sysconf(_SC_NPROCESSORS_ONLN);
  lua_pushinteger(L, n > 0 ? n : 1);
  return 1;
}

/* ** Terminals **********************************************************/

/* Whether a Lua file (io.stderr, io.stdout, ...) is a terminal: the
   library draws a progress line in place there, and writes whole lines
   to a log. */
static int sys_isatty(lua_State *L) {
  dl_place fn = dl_place_of("demon.sys.isatty"), p = dl_key(&fn, "file");
  luaL_Stream *stream = luaL_testudata(L, 1, LUA_FILEHANDLE);
  if (stream == NULL) return dl_expected(L, &p, 1, "a Lua file (io.stdout, io.stderr, ...)");
  if (stream->closef == NULL) return dl_error(L, &p, "expected an open file, got a closed one");
  lua_pushboolean(L, isatty(fileno(stream->f)));
  return 1;
}

/* The monotonic clock (util/clock.c), for how long something took: it
   never jumps with the wall clock. */
static int sys_clock(lua_State *L) {
  lua_pushnumber(L, util_monotonic_seconds());
  return 1;
}

/* ** Signals by name ****************************************************/

static const struct {
  const char *name;
  int sig;
} signals[] = {{"TERM", SIGTERM}, {"INT", SIGINT},   {"KILL", SIGKILL}, {"HUP", SIGHUP},
               {"QUIT", SIGQUIT}, {"USR1", SIGUSR1}, {"USR2", SIGUSR2}, {"STOP", SIGSTOP},
               {"CONT", SIGCONT}, {"SEGV", SIGSEGV}, {"ABRT", SIGABRT}, {"BUS", SIGBUS},
               {"FPE", SIGFPE},   {"ILL", SIGILL},   {"PIPE", SIGPIPE}, {"XCPU", SIGXCPU},
               {"XFSZ", SIGXFSZ}, {"ALRM", SIGALRM}};
#define NSIGNALS (sizeof signals / sizeof *signals)

static void push_signal_name(lua_State *L, int sig) {
  for (size_t i = 0; i < NSIGNALS; i++)
    if (signals[i].sig == sig) {
      lua_pushfstring(L, "SIG%s", signals[i].name);
      return;
    }
  lua_pushfstring(L, "signal %d", sig);
}

static int check_signal(lua_State *L, int idx, const dl_place *fn) {
  dl_place p = dl_key(fn, "signal");
  const char *given = lua_isnoneornil(L, idx) ? "TERM" : dl_string(L, idx, &p, "a signal name", NULL);
  const char *name = strncmp(given, "SIG", 3) == 0 ? given + 3 : given;
  for (size_t i = 0; i < NSIGNALS; i++)
    if (strcmp(signals[i].name, name) == 0) return signals[i].sig;
  return dl_error(L, &p, "unknown signal '%s' (TERM, INT, KILL, HUP, ...)", given);
}

/* A process id at idx, named by p in messages. */
static pid_t check_pid(lua_State *L, int idx, const dl_place *p) {
  int ok = 0;
  lua_Integer pid = lua_type(L, idx) == LUA_TNUMBER ? lua_tointegerx(L, idx, &ok) : 0;
  if (!ok || pid < 1 || (lua_Integer)(pid_t)pid != pid) dl_expected(L, p, idx, "a process id (> 0)");
  return (pid_t)pid;
}

/* ** Processes **********************************************************/

/* What the child tells the parent through the pipe when it cannot start:
   which step failed and errno.  Nothing comes when exec succeeds (the
   pipe closes on exec). */
typedef struct {
  int step;                      /* 0: the log file, 1: exec, 2: the folder */
  int why;
} start_failure;

/* The options of sys.spawn: where its outputs go, where it runs. */
typedef struct {
  const char *log, *dir;
} spawn_options;

/* In the child, which never returns to Lua: exec, or _exit after saying
   why not (demon has one thread, so any call is safe after fork). */
static void become(char *const argv[], spawn_options o, int report) {
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, NULL);
  setsid();
  start_failure f = {0, 0};
  int in = open("/dev/null", O_RDONLY);
  if (in >= 0 && in != STDIN_FILENO) {
    dup2(in, STDIN_FILENO);
    close(in);
  }
  int out = o.log ? open(o.log, O_WRONLY | O_CREAT | O_TRUNC, 0666) : -1;
  if (o.log && out < 0) {
    f.why = errno;
  } else if (o.dir && chdir(o.dir) != 0) {
    f.step = 2;
    f.why = errno;
  } else {
    if (o.log) {
      dup2(out, STDOUT_FILENO);
      dup2(out, STDERR_FILENO);
      if (out > STDERR_FILENO) close(out);
    }
    execvp(argv[0], argv);
    f.step = 1;
    f.why = errno;
  }
  ssize_t w = write(report, &f, sizeof f);
  (void)w;                                     /* nobody to tell if it fails */
  _exit(127);
}

/* The list at idx as argv: its strings stay on the stack (above it, n
   of them, then the array) so that nothing collects them meanwhile. */
static char **check_argv(lua_State *L, int idx, const dl_place *fn) {
  dl_place p = dl_key(fn, "argv");
  dl_checktable(L, idx, &p, "a list { program, arguments... }");
  lua_Integer n = (lua_Integer)lua_rawlen(L, idx);
  if (n < 1) dl_error(L, &p, "expected a list { program, arguments... }, got an empty list");
  if (n > 100000) dl_error(L, &p, "too many arguments (%I, at most 100000)", n);
  if (!lua_checkstack(L, (int)n + 2)) dl_error(L, &p, "too many arguments to spawn");
  for (lua_Integer i = 1; i <= n; i++) {
    int t = lua_rawgeti(L, idx, i);
    if (t != LUA_TSTRING && t != LUA_TNUMBER) {
      dl_place q = dl_item(&p, i);
      dl_expected(L, &q, -1, "a string");
    }
    lua_tostring(L, -1);                       /* a number becomes its text, in place */
  }
  char **argv = lua_newuserdatauv(L, (size_t)(n + 1) * sizeof *argv, 0);
  for (lua_Integer i = 0; i < n; i++) argv[i] = (char *)lua_tostring(L, -1 - (int)n + (int)i);
  argv[n] = NULL;
  return argv;
}

/* A file or folder name of the options table at idx, or NULL. */
static const char *optional_name(lua_State *L, int idx, const char *key, const dl_place *p,
                                 const char *expected) {
  dl_place q = dl_key(p, key);
  lua_getfield(L, idx, key);
  const char *name = lua_tostring(L, -1);
  if (!lua_isnil(L, -1) && (lua_type(L, -1) != LUA_TSTRING || *name == '\0'))
    dl_expected(L, &q, -1, expected);
  lua_pop(L, 1);                               /* still in the table */
  return name;
}

static spawn_options check_spawn_options(lua_State *L, int idx, const dl_place *fn) {
  spawn_options o = {NULL, NULL};
  if (lua_isnoneornil(L, idx)) return o;
  dl_place p = dl_key(fn, "options");
  dl_checktable(L, idx, &p, "a table like { log = 'file', dir = 'folder' }");
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    const char *k = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "";
    if (strcmp(k, "log") != 0 && strcmp(k, "dir") != 0)
      dl_error(L, &p, "unknown option '%s' (the options are log, dir)", luaL_tolstring(L, -1, NULL));
  }
  o.log = optional_name(L, idx, "log", &p, "a file name");
  o.dir = optional_name(L, idx, "dir", &p, "a folder name");
  return o;
}

/* A SIGCHLD ignored (inherited so) or SA_NOCLDWAIT would let the kernel
   reap children at once, and sys.wait find none: the default keeps them
   to be waited for. */
static void allow_waiting(void) {
  struct sigaction sa;
  if (sigaction(SIGCHLD, NULL, &sa) == 0 && (sa.sa_handler == SIG_IGN || (sa.sa_flags & SA_NOCLDWAIT))) {
    sa.sa_handler = SIG_DFL;
    sa.sa_flags &= ~SA_NOCLDWAIT;
    sigaction(SIGCHLD, &sa, NULL);
  }
}

static int sys_spawn(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.sys.spawn");
  dl_place fn = dl_place_of("demon.sys.spawn");
  spawn_options o = check_spawn_options(L, 2, &fn);
  char **argv = check_argv(L, 1, &fn);
  allow_waiting();
  int report[2];
  if (pipe(report) != 0) return fail_errno(L, "cannot run", argv[0], errno);
  fcntl(report[0], F_SETFD, FD_CLOEXEC);
  fcntl(report[1], F_SETFD, FD_CLOEXEC);
  pid_t pid = fork();
  if (pid == 0) become(argv, o, report[1]);
  int why = errno;
  close(report[1]);
  if (pid < 0) {
    close(report[0]);
    return fail_errno(L, "cannot run", argv[0], why);
  }
  start_failure f;
  ssize_t got;
  do got = read(report[0], &f, sizeof f);
  while (got < 0 && errno == EINTR);
  close(report[0]);
  if (got == (ssize_t)sizeof f) {              /* it never started: reap it */
    while (waitpid(pid, NULL, 0) < 0 && errno == EINTR) {}
    if (f.step == 0) return fail_errno(L, "cannot write", o.log, f.why);
    if (f.step == 2) return fail_errno(L, "cannot run in the folder", o.dir, f.why);
    return fail_errno(L, "cannot run", argv[0], f.why);
  }
  lua_pushinteger(L, pid);
  return 1;
}

/* The processes to wait for, from a pid or a list of them. */
static pid_t *check_pids(lua_State *L, int idx, int *n, const dl_place *fn) {
  dl_place p = dl_key(fn, "pids");
  if (lua_type(L, idx) != LUA_TTABLE) {
    pid_t *one = lua_newuserdatauv(L, sizeof *one, 0);
    *one = check_pid(L, idx, &p);
    *n = 1;
    return one;
  }
  lua_Integer len = (lua_Integer)lua_rawlen(L, idx);
  if (len < 1 || len > 1000000)
    dl_error(L, &p, "expected a process id or a list of 1 to 1000000 of them, got a list of %I", len);
  pid_t *pids = lua_newuserdatauv(L, (size_t)len * sizeof *pids, 0);
  for (lua_Integer i = 1; i <= len; i++) {
    dl_place q = dl_item(&p, i);
    lua_rawgeti(L, idx, i);
    pids[i - 1] = check_pid(L, -1, &q);
    lua_pop(L, 1);
  }
  *n = (int)len;
  return pids;
}

static void on_child(int sig) { (void)sig; }

/* Has one of them ended?  Its pid (and *status), 0 if none, -1 (errno)
   if one is no child of ours. */
static pid_t reap_one(const pid_t *pids, int n, int *status, pid_t *bad) {
  for (int i = 0; i < n; i++) {
    pid_t r = waitpid(pids[i], status, WNOHANG);
    if (r == pids[i]) return r;
    if (r < 0 && errno != EINTR) {
      *bad = pids[i];
      return -1;
    }
  }
  return 0;
}

static int push_ended(lua_State *L, pid_t pid, int status) {
  lua_pushinteger(L, pid);
  if (WIFSIGNALED(status)) {
    lua_pushinteger(L, 128 + WTERMSIG(status));      /* as the shell reports it */
    push_signal_name(L, WTERMSIG(status));
    return 3;
  }
  lua_pushinteger(L, WEXITSTATUS(status));
  return 2;
}

/* Signals stay blocked while we look, and are let in only inside
   pselect: one that comes between the look and the sleep is not lost. */
static int sys_wait(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.sys.wait");
  dl_place fn = dl_place_of("demon.sys.wait"), ps = dl_key(&fn, "seconds");
  double seconds = lua_isnoneornil(L, 2) ? -1 : dl_anynumber(L, 2, &ps);   /* math.huge: no limit */
  if (!lua_isnoneornil(L, 2) && !(seconds >= 0)) dl_expected(L, &ps, 2, "a number of seconds >= 0");
  lua_settop(L, 2);
  int n;
  const pid_t *pids = check_pids(L, 1, &n, &fn);
  struct sigaction child, old_child;
  memset(&child, 0, sizeof child);
  child.sa_handler = on_child;
  sigemptyset(&child.sa_mask);
  child.sa_flags = SA_NOCLDSTOP | SA_RESTART;
  sigaction(SIGCHLD, &child, &old_child);
  sigset_t block, old_mask;
  sigemptyset(&block);
  sigaddset(&block, SIGCHLD);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigaddset(&block, SIGHUP);
  sigaddset(&block, SIGXCPU);
  sigprocmask(SIG_BLOCK, &block, &old_mask);
  double deadline = seconds >= 0 ? util_monotonic_seconds() + seconds : INFINITY;
  int status = 0;
  pid_t bad = 0, ended;
  for (;;) {
    ended = reap_one(pids, n, &status, &bad);
    if (ended != 0 || demon_interrupted) break;
    double left = deadline - util_monotonic_seconds();
    if (left <= 0) break;
    struct timespec ts = {0, 0};
    if (isfinite(left)) ts = (struct timespec){(time_t)left, (long)((left - floor(left)) * 1e9)};
    pselect(0, NULL, NULL, NULL, isfinite(left) ? &ts : NULL, &old_mask);
  }
  int why = errno;
  sigprocmask(SIG_SETMASK, &old_mask, NULL);
  sigaction(SIGCHLD, &old_child, NULL);
  if (ended > 0) return push_ended(L, ended, status);
  if (ended < 0) {
    char name[32];
    snprintf(name, sizeof name, "%ld", (long)bad);
    return fail_errno(L, "cannot wait for process", name, why);
  }
  if (demon_interrupted) return demon_interrupt_error(L);
  luaL_pushfail(L);                            /* the time ran out */
  return 1;
}

/* The process group the pid leads (every spawned process leads one), or
   the process alone if it leads none. */
static int sys_kill(lua_State *L) {
  dl_refuse_in_sandbox(L, "demon.sys.kill");
  dl_place fn = dl_place_of("demon.sys.kill"), pp = dl_key(&fn, "pid");
  pid_t pid = check_pid(L, 1, &pp);
  int sig = check_signal(L, 2, &fn);
  if (kill(-pid, sig) == 0 || (errno == ESRCH && kill(pid, sig) == 0)) {
    lua_pushboolean(L, 1);
    return 1;
  }
  char name[32];
  snprintf(name, sizeof name, "%ld", (long)pid);
  return fail_errno(L, "cannot signal process", name, errno);
}

static const luaL_Reg functions[] = {
  {"mkdir", sys_mkdir}, {"list", sys_list}, {"cores", sys_cores}, {"isatty", sys_isatty}, {"clock", sys_clock},
  {"spawn", sys_spawn},
  {"wait", sys_wait},   {"kill", sys_kill}, {NULL, NULL}};

int dl_open_sys(lua_State *L) {
  luaL_newlib(L, functions);
  return 1;
}
