# SPDX-License-Identifier: GPL-3.0-or-later
# watch_reset.sh — the two restarts (issue 10, point 8).  `r` starts
# afresh with a new seed and keeps what the class changed (the grains, α,
# the opening, the speed); `R` returns everything — speed, α, opening,
# y0, N — to the scenario's start.  Both are in the help.
# Usage: bash watch_reset.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

alpha() { screen | grep -oE 'α=[0-9.]+' | head -1 | sed 's/^α=//'; }
speed() { screen | grep -oE 'speed [0-9]+/s' | head -1 | grep -oE '[0-9]+'; }
seed() { screen | head -1 | grep -oE 'seed [0-9]+' | grep -oE '[0-9]+'; }

start main -- "$scenarios/classroom.lua"
T resize-window -t main -x 120 -y 36
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
check "the start: N=260, α=0.90, speed 100/s, seed 1" \
  '[ "$(stat N=)" = 260 ] && [ "$(alpha)" = 0.90 ] && [ "$(speed)" = 100 ] && [ "$(seed)" = 1 ]'

# The class's changes: α down 3, faster, more grains, the opening closed, y0 up.
keys a a a '>' + ']'
wait_until '[ "$(alpha)" = 0.87 ] && [ "$(speed)" = 200 ] && [ "$(stat N=)" = 286 ] && screen | grep -q "y0=0.45"' 10 ||
  fail "a a a > + ] change α, speed, N and y0"
keys h
wait_for 'opening: closed' 20 || fail "h closes the opening"

keys r
wait_for 'restarted with seed 2' 20 || fail "r restarts with the next seed"
check "r: a new seed (2)" '[ "$(seed)" = 2 ]'
check "r keeps N (286, got $(stat N=))" '[ "$(stat N=)" = 286 ]'
check "r keeps α (0.87, got $(alpha))" '[ "$(alpha)" = 0.87 ]'
check "r keeps the speed (200/s, got $(speed))" '[ "$(speed)" = 200 ]'
check "r keeps the opening closed" "wait_for 'opening: closed' 20"
keys h
wait_for 'opening: open' 10
check "... and y0 (0.45)" "screen | grep -q 'y0=0.45 L'"
check "r says what it kept" "screen | grep -qE 'kept.*N=286'"

keys R
# "R: back to the scenario's start ..." comes a draw before the reset is done;
# the message with the colon says what it went back to, once it has.
wait_for 'the scenario.s start:' 20 || fail "R says it went back to the start"
check "R: N back to 260 (got $(stat N=))" '[ "$(stat N=)" = 260 ]'
check "R: α back to 0.90 (got $(alpha))" '[ "$(alpha)" = 0.90 ]'
check "R: speed back to 100/s (got $(speed))" '[ "$(speed)" = 100 ]'
check "R: the opening open at y0 = 0.40" "screen | grep -q 'opening: open (y0=0.40 L)'"
check "R: the scenario's own seed (1, got $(seed))" '[ "$(seed)" = 1 ]'
check "R: the TC model off" "! screen | grep -q 'α=0.90 TC'"

keys '?'
wait_for 'demon watch: keys' 10
check "the help lists r (a new seed, keeping the changes)" "screen | grep -qE '│ r +restart.*new seed'"
check "the help lists R (back to the scenario's start)" "screen | grep -qE '│ R +reset.*start'"
keys x
stop

# --speed is the start that R returns to.
start fast -- --speed 500 "$scenarios/classroom.lua"
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
keys '<' '<'
wait_until '[ "$(speed)" = 100 ]' 10
keys R
wait_for 'the scenario.s start:' 20
check "R goes back to the --speed given (500, got $(speed))" '[ "$(speed)" = 500 ]'
stop

finish
