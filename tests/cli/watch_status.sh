# SPDX-License-Identifier: GPL-3.0-or-later
# watch_status.sh — 80 columns keep what the teacher needs (issue 23,
# point 5): once coll/part has five digits the status line still has the
# time and the speed (short forms: c/p=12345, max 4200/s), the title
# still says REC and running or paused while recording, and nothing a
# class reads is in scientific notation (T=9.75M, not T=9.75e+06).
# Usage: bash watch_status.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

status_line() { screen | grep -E '^N=[0-9]'; }
title() { screen | head -1; }
cpp() { status_line | grep -oE '(coll/part|c/p)=[0-9.]+[kM]?' | head -1 | cut -d= -f2; }

start main -- --speed max --cast "$tmp/lesson.cast" "$scenarios/classroom.lua"
T resize-window -t main -x 80 -y 24
drawn 80 24 || fail "the view draws at 80x24"
wait_until "cpp | grep -qE '^[0-9]{5}'" 120 || fail "coll/part reaches five digits (at $(cpp))"
check "with five digits of coll/part the status keeps the time ($(status_line))" "status_line | grep -qE ' t=[0-9.]+[kM]?( |$)'"
check "... and the speed" "status_line | grep -qE ' max( [0-9.]+/s)?( |$)| speed max'"
check "the title keeps REC while recording" "title | grep -q 'REC'"
check "... and running" "title | grep -qE 'running *$'"
keys Space
wait_for PAUSED 20 || fail "space pauses"
check "paused: the title says so ($(title))" "title | grep -qE 'REC .*paused *$'"
check "... and the status keeps the time and the speed ($(status_line))" \
  "status_line | grep -qE ' t=[0-9.]+[kM]?( |$)' && status_line | grep -qE ' (speed )?max( |$)'"
stop

# Grains shaken hard and bouncing without loss grow hot: T in the
# millions and beyond (12.3M, 4.5G, 62.1P), shown without an exponent.
cat > "$tmp/hot.lua" <<'LUA'
return demon.new{ species = { { name = "a", count = 40 } }, width = 40, height = 40,
  restitution = 1, walls = { bottom = { sawtooth = 3000 }, top = { sawtooth = 3000 } },
  separators = { { x = 0.5, from = 0.4 } } }
LUA
start hot -- --speed max "$tmp/hot.lua"
T resize-window -t hot -x 80 -y 24
drawn 80 24 || fail "the hot view draws at 80x24"
check "T in the millions and beyond shows as such (T=$(value 'T='))" "wait_for 'T=[0-9.]+[MGTPE] ' 60"
check "nothing on the screen is in scientific notation" "! screen | grep -E '[0-9]e[+-]?[0-9]'"
stop

finish
