# SPDX-License-Identifier: GPL-3.0-or-later
# watch_screen.sh — `demon watch` in a real terminal (tmux): the screen
# draws, the populations shown add up to N, + adds grains, h closes the
# opening, pause stops the time, a resize to 80x24 still draws, and q
# exits with status 0 and gives the terminal back.
# Usage: bash watch_screen.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

cpp() { screen | grep -E '^N=[0-9]' | grep -oE '(coll/part|c/p)=[0-9.]+' | head -1 | cut -d= -f2; }

# The sum of the numbers after a label (e.g. "n=") on the screen.
sum_of() { screen | grep -oE -- "$1[0-9]+" | sed "s/^$1//" | awk '{ s += $1 } END { print s + 0 }'; }
# The species rows of the compartments: "heavy   97 ████", "light  103 ###".
species_sum() { screen | grep -oE '(heavy|light) +[0-9]+ ' | awk '{ s += $2 } END { print s + 0 }'; }

start main -- "$scenarios/classroom.lua"
if wait_for 'N=[0-9]+' 20; then ok "the screen draws (N= on the status line)"; else fail "the screen draws"; fi
check "the title names the scenario" "screen | head -1 | grep -q 'Maxwell'"
check "the key bar is on the last line" "screen | tail -1 | grep -q 'Quit'"
check "both compartments are shown" "screen | grep -qE 'left +n=[0-9]+' && screen | grep -qE 'right +n=[0-9]+'"

# Paused, the screen stands still, so one capture is one frame.
keys Space
wait_for 'PAUSED' 10 || fail "space pauses (PAUSED shown)"
n=$(stat 'N=')
check "the compartments' populations sum to N ($n)" '[ "$(sum_of "n=")" -eq "$n" ]'
check "the species rows sum to N ($n)" '[ "$(species_sum)" -eq "$n" ]'

t1=$(stat 't=')
frames_pass 10            # a second of frames, counted on a second view
t2=$(stat 't=')
check "pause stops the time (t=$t1, then t=$t2 ten frames later)" '[ -n "$t1" ] && [ "$t1" = "$t2" ] && screen | grep -q PAUSED'
keys .
wait_until '[ "$(stat "t=")" != "$t2" ]' 10
check "a step while paused moves the time on (t=$t2 -> $(stat 't='))" '[ "$(stat "t=")" != "$t2" ]'

keys Space
wait_until '! screen | grep -q PAUSED' 10
t3=$(stat 't=')
wait_until '[ "$(stat "t=")" != "$t3" ]' 10
check "space runs again (t moves on)" '[ "$(stat "t=")" != "$t3" ]'

before=$(stat 'N=')
keys +
wait_until '[ "$(stat "N=")" -gt "$before" ]' 10
after=$(stat 'N=')
check "+ raises N (N=$before -> N=$after)" '[ "$after" -gt "$before" ]'
check "+ says what it did" "screen | grep -qE 'added [0-9]+ heavy, [0-9]+ light'"

check "the opening starts open" "screen | grep -q 'opening: open'"
keys h
wait_for 'opening: closed' 20
check "h closes the opening (the separator reaches the floor)" "screen | grep -q 'opening: closed'"
# Closed, no grain can change sides: the left population stays put.
left1=$(value 'left +n=')
c1=$(cpp)
# 20 collisions per particle: thousands of grains' chances to cross.
wait_until 'awk -v c="$(cpp)" -v c1="$c1" "BEGIN { exit !(c >= c1 + 20) }"' 30 ||
  fail "closed, the run goes on (coll/part $c1, then $(cpp))"
left2=$(value 'left +n=')
check "closed, the left population stays put over 20 coll/part ($left1, $left2)" '[ -n "$left1" ] && [ "$left1" = "$left2" ]'
keys h
wait_for 'opening: open' 10
check "h opens it again" "screen | grep -q 'opening: open'"

T resize-window -t main -x 80 -y 24
wait_until '[ "$(screen | wc -l)" -eq 24 ] && screen | tail -1 | grep -q Quit && screen | grep -q "N="' 10
check "after a resize to 80x24 it still draws" \
  '[ "$(screen | wc -l)" -eq 24 ] && screen | grep -q "N=" && screen | tail -1 | grep -q Quit && ! screen | grep -q "needs at least"'
T resize-window -t main -x 60 -y 20
wait_for 'needs at least 80x24' 10
check "below 80x24 it says so" "screen | grep -q 'needs at least 80x24'"
T resize-window -t main -x 100 -y 30
wait_for 'N=[0-9]+' 10
check "and draws again when the terminal grows" "screen | grep -qE 'N=[0-9]+'"

keys '?'
wait_for 'demon watch: keys' 10
check "? shows the help, with the scenario's keys" "screen | grep -q 'until the symmetry breaks'"
keys x
wait_until '! screen | grep -q "demon watch: keys"' 10
check "any key closes the help" '! screen | grep -q "demon watch: keys"'

keys q
status=$(wait_exit 10)
check "q exits with status 0 (got $status)" '[ "$status" = 0 ]'
check "the terminal is restored (icanon, echo, the screen gone)" restored

finish
