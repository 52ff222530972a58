/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** term.c — the terminal while the view owns it.
**
** term_open checks that there is a terminal that can place the cursor,
** starts curses on a copy of standard output, and then points file
** descriptors 1 and 2 at a pipe, so that nothing else — a script's
** io.stdout:write, a child of os.execute, a library's warning — can
** write over the screen: the view drains the pipe into its message pane.
**
** Signals.  SIGINT, SIGTERM, SIGHUP and SIGQUIT ask the view to stop: the
** handler records the signal and hands it to the binding's interrupt
** (demon_interrupt_by: demon_interrupted, which every dm_run watches, set
** to the signal's number, and a hook that raises "interrupted" in the Lua
** code that runs), and the frame loop then restores the terminal and
** exits with 128 + the signal.  A second one while the first is pending,
** or a crash (SIGSEGV, SIGABRT, ...), puts the terminal back with
** async-signal-safe calls only — the saved termios and the terminal's own
** reset strings — and dies of the signal.  term_close also runs at exit, for os.exit.
*/
#include <curses.h>
#include <term.h>
#include <errno.h>
#include <fcntl.h>
#include <langinfo.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>
#include "binding.h"
#include "tui.h"
#include "util/clock.h"

static struct {
  int active;                  /* curses is on and the output captured */
  SCREEN *screen;
  FILE *out;                   /* the terminal, for curses */
  int tty;                     /* fileno(out) */
  int saved_out, saved_err;    /* descriptors 1 and 2 as they were */
  int pipe_r;                  /* the other end of 1 and 2 meanwhile */
  struct termios tio;
  int have_tio;
  char reset[512];             /* rmkx rmcup cnorm sgr0, for a crash */
  size_t reset_len;
  int atexit_done;
} T = {0, NULL, NULL, -1, -1, -1, -1, {0}, 0, {0}, 0, 0};

static volatile sig_atomic_t stop_signal = 0;

/* ** Signals ************************************************************ */

/* Put the terminal back without curses: safe inside a signal handler. */
static void emergency_restore(void) {
  if (!T.active) return;
  if (T.reset_len > 0) {
    ssize_t r = write(T.tty, T.reset, T.reset_len);
    (void)r;
  }
  if (T.have_tio) tcsetattr(T.tty, TCSANOW, &T.tio);
  if (T.saved_out >= 0) dup2(T.saved_out, STDOUT_FILENO);
  if (T.saved_err >= 0) dup2(T.saved_err, STDERR_FILENO);
}

static void die_of(int sig) {
  emergency_restore();
  signal(sig, SIG_DFL);
  raise(sig);
  _exit(128 + sig);
}

/* The binding's interrupt (binding.h) stops the engine and the Lua code
   that runs, as under the demon command. */
static void on_stop(int sig) {
  if (stop_signal) die_of(sig);        /* the first one went unheard */
  stop_signal = sig;
  demon_interrupt_by(sig);
}

static void on_crash(int sig) { die_of(sig); }

static void catch_signals(void (*stop)(int), void (*crash)(int)) {
  static const int stops[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
  static const int crashes[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = stop;
  for (size_t i = 0; i < sizeof stops / sizeof *stops; i++) sigaction(stops[i], &sa, NULL);
  sa.sa_handler = crash;
  for (size_t i = 0; i < sizeof crashes / sizeof *crashes; i++) sigaction(crashes[i], &sa, NULL);
}

int term_signal(void) { return stop_signal; }

void term_lua(lua_State *L) { demon_interrupt_target(L); }

/* ** Opening and closing ************************************************ */

static void add_reset(const char *cap) {
  const char *s = tigetstr(cap);
  if (s == NULL || s == (const char *)-1) return;
  size_t n = strlen(s);
  if (T.reset_len + n >= sizeof T.reset) return;
  memcpy(T.reset + T.reset_len, s, n);
  T.reset_len += n;
}

/* Descriptors 1 and 2 into a pipe the view drains. */
static int capture_output(void) {
  int p[2];
  if (pipe(p) != 0) return -1;
  fcntl(p[0], F_SETFL, fcntl(p[0], F_GETFL) | O_NONBLOCK);
  fcntl(p[1], F_SETFL, fcntl(p[1], F_GETFL) | O_NONBLOCK);  /* a flood is lost, never a hang */
  fcntl(p[0], F_SETFD, FD_CLOEXEC);
  fflush(stdout);
  fflush(stderr);
  T.saved_out = fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 3);
  T.saved_err = fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3);
  if (T.saved_out < 0 || T.saved_err < 0 || dup2(p[1], STDOUT_FILENO) < 0 ||
      dup2(p[1], STDERR_FILENO) < 0) {
    close(p[0]);
    close(p[1]);
    return -1;
  }
  close(p[1]);
  T.pipe_r = p[0];
  return 0;
}

static void restore_output(void) {
  fflush(stdout);
  fflush(stderr);
  if (T.saved_out >= 0) dup2(T.saved_out, STDOUT_FILENO), close(T.saved_out);
  if (T.saved_err >= 0) dup2(T.saved_err, STDERR_FILENO), close(T.saved_err);
  if (T.pipe_r >= 0) close(T.pipe_r);
  T.saved_out = T.saved_err = T.pipe_r = -1;
}

static void set_modes(void) {
  cbreak();                    /* Ctrl-C still sends SIGINT */
  noecho();
  nonl();
  keypad(stdscr, TRUE);
  intrflush(stdscr, FALSE);
  curs_set(0);
  set_escdelay(25);
}

static int fail(char *err, size_t errlen, const char *msg, const char *term) {
  snprintf(err, errlen, msg, term ? term : "");
  return -1;
}

static void detect(wt_caps *caps, int force_ascii, int force_mono) {
  caps->utf8 = !force_ascii && strcmp(nl_langinfo(CODESET), "UTF-8") == 0;
  const char *nc = getenv("NO_COLOR");
  caps->colour = !force_mono && has_colors() && !(nc && nc[0]);
  caps->colours256 = caps->default_bg = 0;
  if (caps->colour) {
    start_color();
    caps->default_bg = use_default_colors() == OK;
    caps->colours256 = COLORS >= 256;
  }
}

int term_open(wt_caps *caps, int force_ascii, int force_mono, char *err, size_t errlen) {
  if (!isatty(STDIN_FILENO) || !isatty(STDOUT_FILENO))
    return fail(err, errlen, "needs a terminal: standard input and output must be one "
                             "(for tests and recordings run it inside tmux)%s", NULL);
  const char *term = getenv("TERM");
  if (term == NULL || term[0] == '\0')
    return fail(err, errlen, "TERM is not set: say which terminal this is (e.g. TERM=xterm-256color)%s", NULL);
  int fd = dup(STDOUT_FILENO);
  T.out = fd >= 0 ? fdopen(fd, "w") : NULL;
  if (T.out == NULL) return fail(err, errlen, "cannot open the terminal: %s", strerror(errno));
  T.tty = fd;
  T.have_tio = tcgetattr(T.tty, &T.tio) == 0;
  catch_signals(on_stop, on_crash);    /* before curses, which then keeps its hands off */
  T.screen = newterm(NULL, T.out, stdin);
  if (T.screen == NULL) {
    fclose(T.out);
    catch_signals(SIG_DFL, SIG_DFL);
    return fail(err, errlen, "cannot use the terminal type '%s' (is TERM right?)", term);
  }
  const char *cup = tigetstr("cup");
  if (cup == NULL || cup == (const char *)-1) {
    endwin();
    delscreen(T.screen);
    fclose(T.out);
    catch_signals(SIG_DFL, SIG_DFL);
    return fail(err, errlen, "the terminal '%s' cannot place the cursor; use a full-screen terminal", term);
  }
  T.reset_len = 0;
  add_reset("rmkx");
  add_reset("rmcup");
  add_reset("cnorm");
  add_reset("sgr0");
  set_modes();
  detect(caps, force_ascii, force_mono);
  T.active = 1;
  if (capture_output() != 0) {
    term_close();
    return fail(err, errlen, "cannot capture the output: %s", strerror(errno));
  }
  if (!T.atexit_done) atexit(term_close);
  T.atexit_done = 1;
  return 0;
}

void term_close(void) {
  if (!T.active) return;
  T.active = 0;
  restore_output();
  endwin();
  fflush(T.out);
  delscreen(T.screen);
  fclose(T.out);
  T.screen = NULL;
  T.out = NULL;
  demon_interrupt_target(NULL);
  catch_signals(SIG_DFL, SIG_DFL);
}

size_t term_drain(char *buf, size_t n) {
  if (T.pipe_r < 0) return 0;
  fflush(stdout);
  fflush(stderr);
  ssize_t got = read(T.pipe_r, buf, n);
  return got > 0 ? (size_t)got : 0;
}

double term_now(void) { return util_monotonic_seconds(); }

int term_key_waiting(void) {
  struct pollfd p = {STDIN_FILENO, POLLIN, 0};
  return poll(&p, 1, 0) > 0 && (p.revents & POLLIN);
}

/* A resize between curses reading the terminal's size and catching
   SIGWINCH (the moment a test resizes a terminal it has just started)
   would go unnoticed, and every frame be drawn for the old size: so the
   size is compared with the terminal's own once a frame. */
void term_sync_size(void) {
  struct winsize ws;
  if (!T.active || ioctl(T.tty, TIOCGWINSZ, &ws) != 0 || ws.ws_row == 0 || ws.ws_col == 0) return;
  if (ws.ws_row != LINES || ws.ws_col != COLS) resizeterm(ws.ws_row, ws.ws_col);
}
