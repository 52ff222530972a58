#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# docs/screens.sh — the screens of docs/classroom.md and docs/watch.md,
# captured from the running view in tmux, as Markdown code blocks.
#
#   bash docs/screens.sh build/demon [COLSxROWS] [N]   > screens.md
#   bash docs/screens.sh build/demon [COLSxROWS] lesson  > lesson.md
#
# At 80x24 (default) with classroom.lua and N grains (default 380, just
# past the threshold): it runs 700 collisions per particle, pauses, and captures each picture of the box (density, dots, large
# grains: v), then the populations by species (n).  Needs tmux and a
# UTF-8 locale.  The numbers differ from run to run (the frames fall at
# other times), the layout does not.
#
# With `lesson` instead of N: the lesson's history on one screen (for
# docs/classroom.md): from 260 grains at 500/s, `+` four times (260 ->
# 286 -> 314 -> 346 -> 380) every 1500 collisions per particle, 1500 more,
# then paused: the charts with their labelled markers, then the split in
# large type (b).  It waits on coll/part, never on seconds.
set -euo pipefail
demon=$(cd "$(dirname "${1:?usage: bash docs/screens.sh path/to/demon [COLSxROWS] [N]}")" && pwd)/$(basename "$1")
size=${2:-80x24}
n=${3:-380}
here=$(cd "$(dirname "$0")/.." && pwd)
sock="demon-screens-$$"
T() { tmux -L "$sock" "$@"; }
trap 'T kill-server 2>/dev/null || true' EXIT
utf8=$(locale -a 2>/dev/null | grep -iE '^(c|en_us)\.utf-?8$' | head -1)
T new-session -d -s keeper -x 20 -y 5 "sleep 600"
speed=200 arg=$n
[ "$n" = lesson ] && speed=500 arg=260
T new-session -d -s v -x "${size%x*}" -y "${size#*x}" \
  "env TERM=xterm-256color LC_ALL=${utf8:-C.UTF-8} $demon watch --speed $speed $here/scenarios/classroom.lua $arg; sleep 900"
screen() { T capture-pane -p -t v; }
until_screen() {                      # until the screen matches the regex (60 s at most)
  for _ in $(seq 600); do screen | grep -qE -- "$1" && return 0; sleep 0.1; done
  echo "docs/screens.sh: the screen never showed /$1/" >&2
  exit 1
}
show() {                               # a heading, then the screen as a code block
  printf '%s (%s%s):\n\n```\n' "$1" "$size" "$([ "$n" = lesson ] || echo ", N = $n")"
  screen | sed 's/ *$//'
  printf '```\n\n'
}
cpp() { screen | grep -E '^N=' | grep -oE '(coll/part|c/p)=[0-9]+' | head -1 | cut -d= -f2; }
until_cpp() {                          # until coll/part reaches $1 (10 minutes at most)
  for _ in $(seq 6000); do
    c=$(cpp || true)
    [ -n "$c" ] && [ "$c" -ge "$1" ] && return 0
    sleep 0.1
  done
  echo "docs/screens.sh: coll/part never reached $1" >&2
  exit 1
}
lesson() {
  local step=1500
  until_cpp $step
  for k in 1 2 3 4 5; do             # four + presses, then the run on
    [ "$k" -le 4 ] && T send-keys -t v +
    c=$(cpp)
    until_cpp $((c + step))
  done
  T send-keys -t v ' '
  until_screen 'PAUSED'
  show "The whole lesson: 260 grains, then + four times ($step collisions per grain apart), paused"
  T send-keys -t v b
  until_screen 'back to the box'
  show "The split in large type (b)"
  exit 0
}
[ "$n" = lesson ] && lesson
until_cpp 700                                 # one side has filled up (at 380)
T send-keys -t v ' '
until_screen 'PAUSED'
picture=$(screen | grep -oE 'packing|a dot a grain|a grain a cell' | head -1 || true)
for _ in 1 2 3; do
  case "$picture" in
    packing) show "Density (the box shaded by local packing)" ;;
    "a dot a grain") show "Dots (a braille dot a grain)" ;;
    "a grain a cell") show "Large grains (one character a grain)" ;;
  esac
  T send-keys -t v v
  sleep 0.3
  picture=$(screen | grep -oE 'packing|a dot a grain|a grain a cell' | head -1 || true)
done
T send-keys -t v n
until_screen 'N\(t\) by species'
show "The populations by species (n)"
