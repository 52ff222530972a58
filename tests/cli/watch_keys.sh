# SPDX-License-Identifier: GPL-3.0-or-later
# watch_keys.sh — the key table (src/tui/keys.c) is the one list of the
# view's keys: every key the help lists is in `demon watch --help` and
# acts when pressed, and every other printable key says it is not a key
# here (so a key cannot act unlisted, nor be listed and do nothing).
# Usage: bash watch_keys.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

cat >"$tmp/plain.lua" <<'LUA'
return demon.new{ species = { { name = "a", count = 60 } }, width = 40, height = 40,
  restitution = 0.95, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
  separators = { { x = 0.5, from = 0.4 } } }
LUA
"$demon" watch --help >"$tmp/usage" 2>&1 </dev/null
usage=$(awk '/^keys:/ { on = 1 } /^See / { on = 0 } on' "$tmp/usage" | tr -s ' \n' ' ')

# The help, in ASCII: its key column (after "| ", 7 wide) names the keys.
start keys -- --ascii plain.lua
wait_for '^N=' 20 || fail "the view starts"
keys ' '
wait_for 'paused' 10
keys '?'
wait_for 'demon watch: keys' 10 || fail "? opens the help"
names=$(screen | awk '/demon watch: keys/ { on = 1; next } on && /eps = / { on = 0 } on' |
        cut -c15-21 | sed 's/ *$//' | grep -v '^$' | grep -v -- '-+-')
keys x
check "the help lists 18 keys (got $(echo "$names" | wc -l))" '[ "$(echo "$names" | wc -l)" -eq 18 ]'
listed=""
while IFS= read -r name; do
  check "the usage has the help's '$name'" "printf '%s' \"\$usage\" | grep -qF -- ', $name ' || printf '%s' \"\$usage\" | grep -qF -- 'keys: $name '"
  case $name in
    space) listed+=" " ;;
    Ctrl-L) ;;
    *) listed+=$(printf '%s' "$name" | tr -d ' ') ;;
  esac
done <<<"$names"

# Press k, then x (not a key): k's own message must come before x's.
acts() {
  local k=$1
  keys -l "$k"
  keys x                   # after k: the terminal keeps the order
  wait_for '> x: not a key here' 10 && ! screen | grep -qF -- "$k: not a key here"
}
for k in . + = - a A h '[' ']' '<' '>' s v n b '{' '}' m; do
  check "the listed key '$k' acts" "acts '$k'"
done
# Every other printable character is not a key here.
for code in $(seq 33 126); do
  c=$(printf "\\$(printf '%03o' "$code")")
  case "$listed=" in *"$c"*) continue ;; esac
  if [ "$c" = ';' ]; then keys '\;'; else keys -l "$c"; fi    # tmux's command separator
  pat="> [$(printf '%s' "$c" | sed 's/[]\\^[]/\\&/g')]: not a key here"
  check "'$c' (not listed) says it is not a key here" 'wait_for "$pat" 5'
done
keys q
status=$(wait_exit 10)
check "q quits (status $status)" '[ "$status" = 0 ]'
finish
