# SPDX-License-Identifier: GPL-3.0-or-later
# watch_scripts.sh — what a script does cannot break the screen of
# `demon watch`: an error in the script is shown as a message (and r runs
# it again), whatever it prints lands in the message pane, a key of the
# scenario that fails is reported and the view goes on.
# Usage: bash watch_scripts.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# A small sim, as a Lua expression.
small='demon.new{ species = { { name = "a", count = 100 } }, width = 50, height = 50,
  restitution = 0.95, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
  separators = { { x = 0.5, from = 0.4 } } }'

# ** A script that raises an error ********************************** #
cat >"$tmp/broken.lua" <<'EOF'
print("before the error")
local function build() error("boom: the scenario is broken") end
build()
EOF
start broken -- broken.lua
wait_for 'boom: the scenario is broken' 20
check "an error in the script is shown on the screen" "screen | grep -q 'boom: the scenario is broken'"
check "with its traceback" "screen | grep -q 'in local .build.'"
check "the screen keeps its frame (title, key bar)" \
  "screen | head -1 | grep -q 'demon watch' && screen | tail -1 | grep -q 'Run again'"
check "what it printed first is in the pane" "screen | grep -q 'before the error'"
# Fix the script and run it again with r.
printf 'print("fixed")\nreturn %s\n' "$small" >"$tmp/broken.lua"
keys r
wait_for 'N=100' 20
check "r runs the script again once it is fixed" "screen | grep -q 'N=100'"
keys q
status=$(wait_exit 10)
check "q then exits with status 0 (got $status)" '[ "$status" = 0 ]'
check "the terminal is restored" restored

start broken2 -- "$tmp/nonexistent.lua"
wait_for 'cannot open' 20
check "a missing script is an error message, not a crash" "screen | grep -q 'cannot open'"
keys q
status=$(wait_exit 10)
check "q after a failed script exits with status 1 (got $status)" '[ "$status" = 1 ]'
check "the terminal is restored" restored

# A typo on the lesson's command line (demon.args): shown on the screen,
# naming the argument, never taken for the default; q exits with status 1
# (watch's own line on the restored terminal repeats it).
start typo -- "$scenarios/classroom.lua" quik
wait_for "argument 1 \\(N\\) 'quik': expected a whole number" 20
check "classroom.lua quik: the refusal is on the screen" "screen | grep -q \"argument 1 (N) 'quik'\""
check "... and no simulation runs" "! screen | grep -qE '^N=[0-9]'"
keys q
status=$(wait_exit 10)
check "q after the refusal exits with status 1 (got $status)" '[ "$status" = 1 ]'
stop

cat >"$tmp/notasim.lua" <<'EOF'
return 42
EOF
start notasim -- notasim.lua
wait_for 'must end with' 20
check "a script that returns no sim says what it must return" "screen | grep -q 'return sim'"
stop

# ** A script that prints ******************************************** #
cat >"$tmp/chatty.lua" <<EOF
print("PRINTED while loading", 42)
io.write("WRITTEN with io.write\n")
io.stdout:write("STDOUT directly\n")
io.stderr:write("STDERR directly\n")
os.execute("echo CHILD process output")
print("\27[2J\27[31mESCAPES\27[0m cleaned")
local sim = $small
return { sim = sim, title = "chatty", keys = {
  p = { help = "print a line", fn = function(s) print("KEYPRINT at", s:count()) end },
  e = { help = "fail", fn = function(s) error("KEYFAIL on purpose") end },
  w = { help = "wait then print", fn = function(s)
        coroutine.yield(5, "WAITING")
        for i = 1, 200 do print("flood", i) end
        return "DONE waiting" end },
} }
EOF
start chatty -- chatty.lua
wait_for 'N=100' 20
check "the view runs" "screen | grep -q 'N=100'"
check "the title stays on the first line" "screen | head -1 | grep -q 'demon watch.*chatty'"
check "the key bar stays on the last line" "screen | tail -1 | grep -q 'Quit'"
wait_for 'STDOUT directly' 5
check "print goes to the pane" "screen | grep -q 'CHILD process output' || screen | grep -q 'STDOUT directly'"
check "captured output goes to the pane, nowhere else" "! screen | head -2 | grep -qE 'PRINTED|WRITTEN|STDOUT|STDERR|CHILD'"
check "escape sequences are stripped" "! screen | grep -q '\[31m'"
keys p
wait_for 'KEYPRINT at 100' 10
check "a key's print goes to the pane" "screen | grep -q 'KEYPRINT at 100'"
keys e
wait_for 'KEYFAIL on purpose' 10
check "a key's error is shown" "screen | grep -q 'KEYFAIL on purpose'"
t1=$(stat 't=')
wait_until '[ "$(stat "t=")" != "$t1" ]' 10
check "and the simulation goes on after it" '[ "$(stat "t=")" != "$t1" ]'
keys w
wait_for 'DONE waiting' 20
check "a key can wait (a coroutine) and finish later" "screen | grep -q 'DONE waiting'"
check "a flood of prints leaves the frame whole" \
  "screen | head -1 | grep -q 'demon watch' && screen | tail -1 | grep -q 'Quit' && screen | grep -q '^N=100'"
keys q
status=$(wait_exit 10)
check "q exits with status 0 (got $status)" '[ "$status" = 0 ]'
check "the terminal is restored" restored

# ** Bad keys tables and a closed sim ********************************* #
printf 'return { sim = %s, keys = { q = function() end } }\n' "$small" >"$tmp/badkeys.lua"
start badkeys -- badkeys.lua
wait_for "one of watch's own" 20
check "a scenario may not take watch's own keys" "screen | grep -q \"one of watch's own\""
stop

printf 'local s = %s\nreturn { sim = s, keys = { c = { help = "close", fn = function(x) x:close() end } } }\n' \
  "$small" >"$tmp/closer.lua"
start closer -- closer.lua
wait_for 'N=100' 20
keys c
wait_for 'closed its simulation' 10
check "a key that closes the sim is an error message, not a crash" "screen | grep -q 'closed its simulation'"
keys q
status=$(wait_exit 10)
check "q exits (status $status)" '[ -n "$status" ]'

finish
