#!/bin/bash
# docs/screens.sh — the screens of docs/classroom.md and docs/watch.md,
# captured from the running view in tmux, as Markdown code blocks.
#
#   bash docs/screens.sh build/demon [COLSxROWS] [N]   > screens.md
#
# At 80x24 (default) with classroom.lua and N grains (default 380, just
# past the threshold): it runs until the charts span their width (the
# time axis shows its oldest label), pauses, and captures each picture of the box (density, dots, large
# grains: v), then the populations by species (n).  Needs tmux and a
# UTF-8 locale.  The numbers differ from run to run (the frames fall at
# other times), the layout does not.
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
T new-session -d -s v -x "${size%x*}" -y "${size#*x}" \
  "env TERM=xterm-256color LC_ALL=${utf8:-C.UTF-8} $demon watch --speed 200 $here/scenarios/classroom.lua $n; sleep 600"
screen() { T capture-pane -p -t v; }
until_screen() {                      # until the screen matches the regex (60 s at most)
  for _ in $(seq 600); do screen | grep -qE -- "$1" && return 0; sleep 0.1; done
  echo "docs/screens.sh: the screen never showed /$1/" >&2
  exit 1
}
show() {                               # a heading, then the screen as a code block
  printf '%s (%s, N = %s):\n\n```\n' "$1" "$size" "$n"
  screen | sed 's/ *$//'
  printf '```\n\n'
}
until_screen '[0-9]+ +[0-9]+ coll/part'      # the time axis has its oldest label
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
