#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# docs/lesson_screens.sh — the lesson's history on one screen, for
# docs/classroom.md: classroom.lua from 260 grains, `+` pressed four
# times (260 -> 286 -> 314 -> 346 -> 380) every STEP collisions per
# particle, then the run on until one side has filled; captured paused,
# with its charts and labelled markers, then the split in large type (b).
#
#   bash docs/lesson_screens.sh build/demon [COLSxROWS] [STEP]   > lesson.md
#
# Needs tmux and a UTF-8 locale.  Waits on coll/part (the screen), never
# on seconds; at 500 collisions per particle per second it takes about a
# minute.  The numbers differ from run to run, the layout does not.
set -euo pipefail
demon=$(cd "$(dirname "${1:?usage: bash docs/lesson_screens.sh path/to/demon [COLSxROWS] [STEP]}")" && pwd)/$(basename "$1")
size=${2:-80x24}
step=${3:-1500}
here=$(cd "$(dirname "$0")/.." && pwd)
sock="demon-lesson-$$"
T() { tmux -L "$sock" "$@"; }
trap 'T kill-server 2>/dev/null || true' EXIT
utf8=$(locale -a 2>/dev/null | grep -iE '^(c|en_us)\.utf-?8$' | head -1)
T new-session -d -s keeper -x 20 -y 5 "sleep 900"
T new-session -d -s v -x "${size%x*}" -y "${size#*x}" \
  "env TERM=xterm-256color LC_ALL=${utf8:-C.UTF-8} $demon watch --speed 500 $here/scenarios/classroom.lua; sleep 900"
screen() { T capture-pane -p -t v; }
cpp() { screen | grep -E '^N=' | grep -oE '(coll/part|c/p)=[0-9]+' | head -1 | cut -d= -f2; }
until_cpp() {                          # until coll/part reaches $1 (10 minutes at most)
  for _ in $(seq 6000); do
    c=$(cpp || true)
    [ -n "$c" ] && [ "$c" -ge "$1" ] && return 0
    sleep 0.1
  done
  echo "docs/lesson_screens.sh: coll/part never reached $1" >&2
  exit 1
}
show() {
  printf '%s (%s):\n\n```\n' "$1" "$size"
  screen | sed 's/ *$//'
  printf '```\n\n'
}
until_cpp "$step"
for _ in 1 2 3 4; do
  T send-keys -t v +
  c=$(cpp)
  until_cpp $((c + step))
done
c=$(cpp)
until_cpp $((c + step))
T send-keys -t v ' '
for _ in $(seq 100); do screen | grep -q PAUSED && break; sleep 0.1; done
show "The whole lesson: 260 grains, then + four times ($step collisions per grain apart), paused"
T send-keys -t v b
for _ in $(seq 100); do screen | grep -q 'back to the box' && break; sleep 0.1; done
show "The split in large type (b)"
