# SPDX-License-Identifier: GPL-3.0-or-later
# watch_grow.sh — g (grow, in classroom.lua) says at each stage what it
# just did and what it waits for (issue 10, "a line for the class"): at
# once what it watches for, after each addition how many grains it added
# and the new N, and at the end where the symmetry broke — each message
# whole in the message line at 80 columns.  At 200 collisions per
# particle per second a stage (600) takes 3 s at least (more on a loaded
# machine, which gives the view fewer collisions a second), and each
# stage's message stays on the pane for the next stage too: the test
# reads it from one capture, taken when it first shows.
# Usage: bash watch_grow.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The status message (the row starting with »), without its mark.
latest() { screen | grep -E '^» ' | sed 's/^» //'; }
whole() { ! latest | grep -q '…$'; }     # not cut (an ellipsis ends a cut one)

start main -- --speed 200 "$scenarios/classroom.lua"
wait_for '^N=' 20 || fail "the view draws"
T resize-window -t main -x 80 -y 24
wait_until '[ "$(screen | wc -l)" -eq 24 ] && screen | grep -q "^N="' 20 || fail "the view draws at 80x24"
keys g
wait_for '^» g: watching ε for 600 coll/part at N=260: broken if \|ε\| > 0\.15 80% of it' 10
check "g says at once what it waits for ($(latest))" \
  "latest | grep -qE '^g: watching ε for 600 coll/part at N=260: broken if \|ε\| > 0\.15 80% of it$'"

# The first addition: 5% of 130 heavy and 130 light is 7 each.
wait_for 'added [0-9]+ grains' 30 || fail "g adds grains when the system stays symmetric"
shot=$(screen)
msg=$(printf '%s\n' "$shot" | grep -oE 'g: still symmetric: added [0-9]+ grains \(N = [0-9]+\); watching 600 coll/part' | head -1)
check "the first stage says what it did and waits for ($msg)" \
  "[ \"\$msg\" = 'g: still symmetric: added 14 grains (N = 274); watching 600 coll/part' ]"
check "the message is whole at 80 columns" "! printf '%s\n' \"\$shot\" | grep -E '^» ' | grep -q '…\$'"

# At the end: where it broke, both sides described in the pane.
wait_for 'symmetry broken at N=' 120 || fail "g ends when the symmetry breaks"
n_end=$(screen | grep -oE 'symmetry broken at N=[0-9]+' | grep -oE '[0-9]+$')
check "it ends at the N on the status line ($n_end)" "screen | grep -qE '^N=$n_end '"
check "and describes the dense side" "screen | grep -qE 'side \(dense\): [0-9]+ grains'"
# A break is announced only once one side has been fuller for a stated
# share of a stated time (issue 23, point 6: a swing at N ~ 346 used to
# be called a break, and the class saw it undone within seconds).
share=$(screen | grep -oE 'broken at N=[0-9]+: \|ε\| > 0\.15 for [0-9]+% of 600 coll/part' | grep -oE '[0-9]+%' | tr -d '%')
check "it says for how long one side was fuller: ${share:-?}% of 600 coll/part, 80% at least" \
  "[ -n '$share' ] && [ '$share' -ge 80 ]"
stop

# Without UTF-8 the messages spell ε out, as the caption does.
start ascii -- --ascii "$scenarios/classroom.lua"
wait_for '^N=' 20 || fail "the view draws in ASCII"
keys g
check "in ASCII: 'eps', not a question mark" \
  "wait_for '^> g: watching eps for 600 coll/part at N=260: broken if \|eps\| > 0\.15 80% of it' 10"
stop

finish
