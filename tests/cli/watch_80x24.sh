# SPDX-License-Identifier: GPL-3.0-or-later
# watch_80x24.sh — 80x24 is a first-class size (issue 10, point 3): the
# key bar shows every key the lesson uses (. a h [ r R s v g ? q), nothing
# is cut mid-word (the key bar, the histogram's caption, the help), and
# the help (?) lists every key, Ctrl-L too.
# Usage: bash watch_80x24.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The key bar: the rows below the status line (N=...).
bar() { screen | awk '/^N=[0-9]/ { on = 1; next } on'; }
# A key is on the bar when an entry starts with it: "  .Step", "  aAα".
has_key() { bar | grep -qE "(^| )$(printf '%s' "$1" | sed 's/[].[?]/\\&/g')[^ ]"; }
# The caption of the histogram ends with a whole word at the right edge.
all_keys() { for k in . a h '[' r R s v g '?' q; do has_key "$k" || return 1; done; }
caption() { screen | grep 'histogram of' | sed 's/.*histogram of//'; }

start main -- "$scenarios/classroom.lua"
T resize-window -t main -x 80 -y 24
drawn 80 24 || fail "the view draws at 80x24"
for k in . a h '[' '<' r R s v g i '?' q; do
  check "at 80x24 the key bar shows $k" "has_key '$k'"
done
check "the key bar ends with whole entries (qQuit last)" "bar | tail -1 | grep -qE 'qQuit *$'"
check "the histogram caption is not cut mid-word ($(caption))" \
  "caption | grep -qE '[0-9]+ samples((,| ).*change)? *$'"
check "the status line is whole (N= and ε=)" "screen | grep -qE '^N=[0-9]+ +ε=[+-]'"

keys '?'
wait_for 'demon watch: keys' 10 || fail "? opens the help"
for line in 'space +pause / run' '\. +one step' '\+ - +add / remove grains' 'a A +lower / raise the restitution' \
            'h +close / open' '\[ \] +lower / raise the separator' '< > +slower / faster' \
            'r +restart: a new seed, the same N, α, opening and speed' \
            "R +reset: all back to the scenario.s start \(its seed too\)" \
            's +save a snapshot here: positions \(\.dat\), checkpoint \(\.demon\)' \
            'v +the picture: dots, large grains, density' \
            '\? +this help' 'q +quit' 'Ctrl-L +repaint' 'g +add grains .*breaks' 'i +isolate .*opening\)'; do
  check "the help at 80x24 has the whole line '$line'" "screen | grep -qE -- '$line'"
done
keys x
stop

# Wider terminals: the caption whole too (it ended in "...since" at 120).
for size in 100x30 120x36 160x40; do
  start wide -- "$scenarios/classroom.lua"
  T resize-window -t wide -x "${size%x*}" -y "${size#*x}"
  drawn "${size%x*}" "${size#*x}" || fail "the view draws at $size"
  check "at $size the histogram caption is whole ($(caption))" "caption | grep -qE '[0-9]+ samples((,| ).*change)? *$'"
  check "at $size the key bar has every key" all_keys
  stop
done

finish
