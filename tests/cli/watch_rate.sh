# SPDX-License-Identifier: GPL-3.0-or-later
# watch_rate.sh — the title's rate explains itself (issue 23, point 6):
# it counts collisions per second of the wall clock, a third of `demon
# bench`'s on a machine that gives the view a third of a CPU, and said
# nothing of why.  When the computer sets it (speed max, or less than
# the speed asked for) the title gives the share of a CPU the view got
# beside it ("567.1k coll/s, CPU 49%"); at a speed the computer keeps up
# with, the rate alone; the help (?) says what both are.
# Usage: bash watch_rate.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

title() { screen | head -1; }

start fast -- --speed max "$scenarios/classroom.lua"
wait_until 'title | grep -qE "coll/s, CPU [0-9]+%"' 30 || fail "at speed max the title gives the CPU share"
s=$(screen)
share=$(head -1 <<<"$s" | grep -oE 'CPU [0-9]+%' | grep -oE '[0-9]+')
check "at speed max: '$(head -1 <<<"$s" | grep -oE '[0-9.]+[kMG]? coll/s, CPU [0-9]+%')', a share of one CPU (1 to 100%)" \
  '[ -n "$share" ] && [ "$share" -ge 1 ] && [ "$share" -le 100 ]'
check "... and the status line says the speed is max" "grep -E '^N=' <<<\"\$s\" | grep -qE 'speed max|max [0-9]'"
keys '?'
wait_for 'demon watch: keys' 20 || fail "? opens the help"
check "the help says what the title's coll/s is" "wait_for 'coll/s \\(title\\): collisions per second of the wall clock' 20"
check "... and what its CPU share is" "wait_for 'CPU n% beside it: the share of a processor' 20"
stop

# At 100/s (13k collisions a second for 260 grains) the speed sets the
# rate, unless the machine cannot give even that: the title gives the
# CPU share only when the status line shows the lag.  Waited for on one
# screen that has both (a capture in the middle of a frame can hold the
# title of one frame and the status of the one before).
start paced -- "$scenarios/classroom.lua"
lagging() { grep -E '^N=' <<<"$1" | grep -qE 'getting|[0-9] of 100/s'; }
with_cpu() { head -1 <<<"$1" | grep -qE 'coll/s, CPU'; }
consistent() {
  local s
  s=$(screen)
  head -1 <<<"$s" | grep -qE '[0-9][kMG]? coll/s' && { lagging "$s" || ! with_cpu "$s"; }
}
check "at 100/s: the rate in the title, with a CPU share only if the status shows a lag" 'wait_until consistent 30'
stop

finish
