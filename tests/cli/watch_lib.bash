# SPDX-License-Identifier: GPL-3.0-or-later
# watch_lib.bash — what the tests of `demon watch` (tests/cli/watch_*.sh)
# share: a private tmux server to run the view in a real terminal, and
# polling the screen with a deadline (never a blind sleep).
#
# Sourced by a test run as `bash tests/cli/watch_NAME.sh path/to/demon`.
# (Not named *.sh, so CTest does not take it for a test.)

demon=${1:?usage: bash watch_NAME.sh path/to/demon}
demon="$(cd "$(dirname "$demon")" && pwd)/$(basename "$demon")"
if ! command -v tmux >/dev/null; then
  echo "FAIL: these tests need tmux (apt-get install tmux)"
  exit 1
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
scenarios="$(cd "$here/../../scenarios" && pwd)"
tmp=$(mktemp -d)
sock="demon-test-$$"
passed=0 failed=0
session=""

T() { tmux -L "$sock" "$@"; }
cleanup() {
  T kill-server 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
# A session that keeps the server up between the tests' own sessions (a
# server with no session exits, and a new one could race with it).
T new-session -d -s keeper -x 20 -y 5 "sleep 3600"

# UTF-8 if the system has such a locale (the view falls back to ASCII otherwise).
utf8=$(locale -a 2>/dev/null | grep -iE '^(c|en_us)\.utf-?8$' | head -1)

ok() { passed=$((passed + 1)); echo "ok: $1"; }
fail() {
  failed=$((failed + 1))
  echo "FAIL: $1"
  if [ -n "$session" ] && T has-session -t "$session" 2>/dev/null; then
    echo "  the screen was:"
    screen | sed 's/^/  | /'
  fi
}
check() { if eval "$2"; then ok "$1"; else fail "$1"; fi; }

# start NAME [VAR=VALUE...] -- ARGS...: run `demon watch ARGS` in a new
# 100x30 session (SIZE=WxH before start: that size from the first frame,
# no resize).  When it ends, the shell writes its exit status to
# $tmp/NAME.status and the terminal's modes (stty -a) to $tmp/NAME.stty.
start() {
  session=$1
  shift
  local envs=(TERM=xterm-256color)
  [ -n "$utf8" ] && envs+=("LC_ALL=$utf8")
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do envs+=("$1"); shift; done
  shift
  local cmd
  cmd="cd $(printf '%q' "$tmp") && env $(printf '%q ' "${envs[@]}") $(printf '%q' "$demon") watch $(printf '%q ' "$@")"
  cmd="$cmd; echo EXIT=\$? > $tmp/$session.status; stty -a > $tmp/$session.stty 2>&1; exec sleep 600"
  rm -f "$tmp/$session.status" "$tmp/$session.stty"
  local size=${SIZE:-100x30}
  T new-session -d -s "$session" -x "${size%x*}" -y "${size#*x}" "$cmd"
}

screen() { T capture-pane -p -t "$session"; }

# Every wait is on a condition; its deadline is only how long a failure
# takes to show, never a duration the test relies on.  So that a loaded
# machine (two CPU hogs on two cores) cannot reach it while the condition
# is on its way, no deadline is shorter than PATIENCE seconds.
PATIENCE=${DEMON_TEST_PATIENCE:-30}
deadline_of() { local s=${1:-20}; [ "$s" -lt "$PATIENCE" ] && s=$PATIENCE; echo $((SECONDS + s)); }

# wait_for PATTERN [SECONDS]: until the screen matches the extended regex.
wait_for() {
  local pattern=$1
  local deadline
  deadline=$(deadline_of "$2")
  while [ $SECONDS -lt $deadline ]; do
    screen 2>/dev/null | grep -qE -- "$pattern" && return 0
    sleep 0.1
  done
  return 1
}

# wait_until COMMAND [SECONDS]: until COMMAND (a shell string) succeeds.
wait_until() {
  local cond=$1
  local deadline
  deadline=$(deadline_of "$2")
  while [ $SECONDS -lt $deadline ]; do
    eval "$cond" && return 0
    sleep 0.1
  done
  return 1
}

# wait_exit [SECONDS]: until the program has ended; prints its status.
wait_exit() {
  wait_until "[ -s $tmp/$session.status ]" "${1:-20}" || { echo "still running"; return 1; }
  sed 's/^EXIT=//' "$tmp/$session.status"
}

keys() { T send-keys -t "$session" "$@"; }

# frames_pass K: until K frames have passed, counted on a metronome: a
# second view, of four grains, whose --record file gets a row a frame (a
# frame lasts 0.1 s at least).  For a check that something does NOT
# happen (a paused view's clock stays put): it waits for the chance to
# happen to have come, in frames that a loaded machine gives as slowly as
# it gives the view under test, not for a number of seconds.
frames_pass() {
  local rows0
  if ! T has-session -t metronome 2>/dev/null; then
    printf 'return demon.new{ species = { { name = "a", count = 4 } }, width = 10, height = 10,\n  walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }\n' >"$tmp/metronome.lua"
    T new-session -d -s metronome -x 80 -y 24 \
      "env TERM=xterm-256color $(printf '%q' "$demon") watch --record $(printf '%q' "$tmp/metronome.dat") $(printf '%q' "$tmp/metronome.lua"); exec sleep 600"
  fi
  rows0=$(grep -cv '^#' "$tmp/metronome.dat" 2>/dev/null)
  wait_until "[ \"\$(grep -cv '^#' '$tmp/metronome.dat' 2>/dev/null)\" -ge $((${rows0:-0} + $1)) ]" 60 ||
    { echo "the metronome did not tick $1 frames"; return 1; }
}

# drawn W H: until the terminal is W x H and the view has drawn it whole
# at that size: its status line (N=...) and, on the last row, the key
# bar's last entry (q).
drawn() {
  wait_until "[ \"\$(T display -p -t '$session' '#{pane_width}x#{pane_height}')\" = '$1x$2' ] &&
    [ \"\$(screen | wc -l)\" -eq $2 ] && screen | grep -q '^N=' && screen | tail -1 | grep -qE 'qQuit *\$'" 20
}

# The side panel (right of the box): the screen from the column of
# "left  n=" on, so that the box's walls are no part of what is read.
side() {
  local s col
  s=$(screen)
  col=$(awk '{ i = index($0, "left  n="); if (i) { print i; exit } }' <<<"$s")
  cut -c"${col:-1}"- <<<"$s"
}

# The box: the rows between the ┌ and └ rows, the columns between the
# walls (the width read off the top wall).  Printed one row a line.  In
# UTF-8 only, with LC_ALL a UTF-8 locale in the test (bash then counts
# characters, not bytes).  box_size: its width and height in cells.
box() {
  local width=-1 line
  while IFS= read -r line; do
    if [ "$width" -lt 0 ]; then
      [ "${line:0:1}" = "┌" ] || continue
      local left=${line%%┐*}
      width=$((${#left} - 1))
      continue
    fi
    [ "${line:0:1}" = "└" ] && break
    printf '%s\n' "${line:1:$width}"
  done < <(screen)
}
box_size() { local b; b=$(box); echo "$(printf '%s\n' "$b" | head -1 | { IFS= read -r l; echo ${#l}; }) $(printf '%s\n' "$b" | wc -l)"; }
# The number after a label on the screen, e.g. value 'left +n=' -> 130.
value() { screen | grep -oE -- "$1[+-]?[0-9.]+" | head -1 | sed "s/^$1//"; }
# The same on the status line (the one that starts with N=): stat t= -> 431.5
stat() { screen | grep -E '^N=[0-9]' | grep -oE -- "(^| )$1[+-]?[0-9.]+" | head -1 | sed "s/^ *$1//"; }

# The terminal was given back: canonical mode and echo on, and the
# program's screen gone (the alternate screen left).
restored() {
  wait_until "[ -s $tmp/$session.stty ]" 5 && grep -qE '(^| )icanon( |$)' "$tmp/$session.stty" &&
    grep -qE '(^| )echo( |$)' "$tmp/$session.stty" && ! screen | grep -q 'Quit'
}

stop() {
  [ -n "$session" ] && T kill-session -t "$session" 2>/dev/null
  session=""
}

finish() {
  stop
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
