# SPDX-License-Identifier: GPL-3.0-or-later
# watch_watchdog.sh — a scenario's key whose function loops forever is
# stopped by the watchdog (after 2 s) with a message, and the view lives
# on: the simulation keeps running, the other keys and the same key still
# work, q exits with status 0.
# Usage: bash watch_watchdog.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

cat >"$tmp/loops.lua" <<'EOF'
local sim = demon.new{ species = { { name = "a", count = 100 } }, width = 50, height = 50,
  restitution = 0.95, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }
local presses = 0
return { sim = sim, keys = {
  l = { help = "loop forever", fn = function() while true do end end },
  p = { help = "say alive", fn = function() presses = presses + 1; return "alive " .. presses end },
} }
EOF
start loops -- loops.lua
wait_for 'N=100' 20
keys l
check "a key that loops is stopped with the watchdog's message" \
  "wait_for 'l: .*stopped by the watchdog: the Lua code ran for more than 2' 15"
t1=$(stat t=)
check "the simulation runs on (t= grows from $t1)" \
  "wait_until '[ \"\$(stat t=)\" != \"$t1\" ] && [ -n \"\$(stat t=)\" ]' 10"
keys p
check "another key works after it" "wait_for 'p: alive 1' 10"
keys l
check "the same key is stopped again" \
  "wait_until '[ \$(screen | grep -c \"l: .*stopped by the watchdog\") -ge 2 ]' 15"
screen | sed 's/^/  | /' | tail -12
keys p
check "and the view still answers" "wait_for 'p: alive 2' 10"
keys q
status=$(wait_exit 10)
check "q exits with status 0 (got $status)" '[ "$status" = 0 ]'
check "the terminal is restored" restored
finish
