# SPDX-License-Identifier: GPL-3.0-or-later
# watch_options.sh — the rest of `demon watch`: --frames, --record,
# --ascii, NO_COLOR, no terminal, a terminal that cannot place the
# cursor, signals, the keys a A [ ] < > - r s, and command-line mistakes.
# Usage: bash watch_options.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"
classroom="$scenarios/classroom.lua"

# ** The command line, without a terminal **************************** #
"$demon" watch --help >"$tmp/out" 2>&1 </dev/null
check "--help prints the usage and exits 0" '[ $? -eq 0 ] && grep -q "usage: demon watch" "$tmp/out"'
"$demon" watch >"$tmp/out" 2>&1 </dev/null
check "no script is a usage error (2)" '[ $? -eq 2 ] && grep -q "which script" "$tmp/out"'
"$demon" watch --frames many "$classroom" >"$tmp/out" 2>&1 </dev/null
check "a bad --frames is a usage error (2)" '[ $? -eq 2 ] && grep -q "frames" "$tmp/out"'
"$demon" watch --bogus "$classroom" >"$tmp/out" 2>&1 </dev/null
check "an unknown option is a usage error (2)" '[ $? -eq 2 ] && grep -q "unknown option" "$tmp/out"'
"$demon" watch "$classroom" >"$tmp/out" 2>"$tmp/err" </dev/null
check "without a terminal: exit 2 and a clear message" '[ $? -eq 2 ] && grep -q "needs a terminal" "$tmp/err"'

# ** --frames and --record ******************************************* #
start frames -- --frames 15 --record eps.dat "$classroom"
status=$(wait_exit 20)
check "--frames 15 exits by itself with status 0 (got $status)" '[ "$status" = 0 ]'
check "the terminal is restored" restored
check "--record writes a header naming the columns" \
  "grep -q '^# time coll_per_particle N eps eps_heavy eps_light' '$tmp/eps.dat'"
check "the header records the seed" "grep -q '^# seed 1' '$tmp/eps.dat'"
rows=$(grep -vc '^#' "$tmp/eps.dat")
check "one row per frame ($rows rows for 15 frames)" '[ "$rows" -ge 14 ] && [ "$rows" -le 15 ]'
check "rows have 6 numeric columns, N=260" \
  "grep -v '^#' '$tmp/eps.dat' | awk 'NF != 6 || \$3 != 260 { bad = 1 } END { exit bad }'"

# ** --ascii and NO_COLOR ******************************************** #
start ascii -- --ascii "$classroom"
wait_for 'N=[0-9]+' 20
check "--ascii draws without braille" "wait_for 'eps=' 5 && ! screen | LC_ALL=C grep -q \$'\\xe2[\\xa0-\\xa3]'"
check "--ascii draws the walls in ASCII" "screen | grep -qE '^\\+[-_^~]+\\+'"
colours=$(T capture-pane -e -p -t ascii | grep -cE $'\e\\[[0-9;]*(3[0-7]|4[0-7]|38;5)')
check "with colours the screen has colour codes" '[ "$colours" -gt 0 ]'
stop
start mono NO_COLOR=1 -- "$classroom"
wait_for 'N=[0-9]+' 20
colours=$(T capture-pane -e -p -t mono | grep -cE $'\e\\[[0-9;]*(3[0-7]|4[0-7]|38;5)')
check "NO_COLOR: no colour codes at all ($colours lines with some)" '[ "$colours" -eq 0 ]'
stop

# ** A terminal that cannot place the cursor ************************* #
start dumb TERM=dumb -- "$classroom"
status=$(wait_exit 20)
check "TERM=dumb: exit 2 (got $status)" '[ "$status" = 2 ]'
check "TERM=dumb: a message says why" "screen | grep -q 'cannot place the cursor'"
stop

# ** Signals ********************************************************* #
pid_of_watch() { pgrep -P "$(T display-message -p -t "$session" '#{pane_pid}')" | head -1; }
start term -- "$classroom"
wait_for 'N=[0-9]+' 20
pid=$(pid_of_watch)
[ -n "$pid" ] && kill -TERM "$pid"
status=$(wait_exit 10)
check "SIGTERM: exit 143 (got $status)" '[ "$status" = 143 ]'
check "SIGTERM: the terminal is restored" restored
start int -- "$classroom"
wait_for 'N=[0-9]+' 20
keys C-c
status=$(wait_exit 10)
check "Ctrl-C: exit 130 (got $status)" '[ "$status" = 130 ]'
check "Ctrl-C: the terminal is restored" restored

# ** Keys ************************************************************ #
start keys -- "$classroom"
wait_for 'N=[0-9]+' 20
keys a
wait_for '=0\.89 ' 10
check "a lowers the restitution (0.89)" "screen | grep -q '=0.89 '"
keys A A
wait_for '=0\.91 ' 10
check "A raises it (0.91)" "screen | grep -q '=0.91 '"
keys ']'
wait_for 'y0=0\.45' 10
check "] raises y0 (0.45)" "screen | grep -q 'y0=0.45'"
keys '['
wait_for 'y0=0\.40' 20
check "[ lowers it again (0.40)" "screen | grep -q 'y0=0.40'"
keys '<'
wait_for 'speed 50/s' 10
check "< slows down (speed 50/s)" "screen | grep -q 'speed 50/s'"
keys '>' '>'
wait_for 'speed 200/s' 10
check "> speeds up (speed 200/s)" "screen | grep -q 'speed 200/s'"
before=$(stat 'N=')
keys -
wait_until '[ "$(stat "N=")" -lt "$before" ]' 10
check "- lowers N ($before -> $(stat 'N='))" '[ "$(stat "N=")" -lt "$before" ]'
keys s
wait_for 'saved .*snapshot-1\.dat' 10
check "s says where it saved" "screen | grep -q 'saved .*snapshot-1.dat and snapshot-1.demon'"
check "s writes the positions (x y vx vy species)" \
  "grep -q '^# x y vx vy species' '$tmp/snapshot-1.dat' && [ \$(grep -vc '^#' '$tmp/snapshot-1.dat') -gt 100 ]"
check "s writes a checkpoint that demon.load reads" \
  "'$demon' -e 'print(demon.load(\"$tmp/snapshot-1.demon\"):count())' 2>/dev/null | grep -qE '^[0-9]+$'"
keys s
wait_for 'snapshot-2\.dat' 10
check "a second s does not overwrite the first" "[ -s '$tmp/snapshot-2.dat' ] && [ -s '$tmp/snapshot-1.dat' ]"
n_class=$(stat 'N=')
keys r
# The message line says "restarting with seed 2" before the title does: wait
# for the title, which changes only once the new run is on the screen.
wait_until "screen | head -1 | grep -q 'seed 2'" 20
check "r restarts with a new seed (seed 2)" "screen | head -1 | grep -q 'seed 2'"
check "r keeps the class's N ($n_class, got $(stat 'N='))" '[ "$(stat "N=")" = "$n_class" ]'
keys R
wait_until "screen | head -1 | grep -q 'seed 1'" 20
check "R starts again from the scenario's N (260, got $(stat 'N='))" '[ "$(stat "N=")" = 260 ]'
keys q
status=$(wait_exit 10)
check "q exits with status 0 (got $status)" '[ "$status" = 0 ]'

finish
