# SPDX-License-Identifier: GPL-3.0-or-later
# watch_missing.sh — a script watch cannot read (issue 10, point 7):
# `demon watch nope.lua` exits 1 with the same message as `demon nope.lua`,
# on standard error, without taking over the screen — in a terminal and
# without one.  (A script that fails when it runs is another matter: the
# view shows its error and `r` runs it again after an edit.)
# Usage: bash watch_missing.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

cd "$tmp" || exit 1
mkdir adir
for script in nope.lua adir; do
  plain=$("$demon" "$script" 2>&1 >/dev/null)
  watched=$("$demon" watch "$script" 2>&1 >/dev/null </dev/null)
  st=$?
  check "demon watch $script (no terminal) exits 1 (got $st)" '[ "$st" = 1 ]'
  check "... with the message of demon $script ('$plain', got '$watched')" \
    '[ -n "$plain" ] && [ "$watched" = "$plain" ]'

  # In a terminal: the message on stderr (kept in a file), nothing drawn.
  start missing -- "$script"
  status=$(wait_exit 10)
  check "in a terminal, demon watch $script exits 1 (got $status)" '[ "$status" = 1 ]'
  check "... and does not take over the screen" \
    "! screen | grep -qE 'Edit the script|Quit|demon watch ·|demon watch -'"
  check "... and says what demon $script says" "screen | grep -qF -- '$plain'"
  stop
done

finish
