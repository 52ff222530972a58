# SPDX-License-Identifier: GPL-3.0-or-later
# watch_cast.sh — recording the lesson (issue 10): --cast FILE (and the m
# key) write what the view shows as an asciicast v2 file, which
# `asciinema play` replays: a JSON header with the terminal's width and
# height, then [seconds, "o", text] lines with the time never going back,
# the first one a whole screen; what they write together holds what the
# screen showed (the title, the key bar).  m starts a recording in the
# middle of a session, from a whole screen, and stops it.
# Usage: bash watch_cast.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

if ! command -v python3 >/dev/null; then
  echo "FAIL: this test needs python3 (to read the JSON lines)"
  exit 1
fi

# validate FILE WIDTH HEIGHT: prints what is wrong, or "ok" and then the
# text the events write (their concatenation) into FILE.text.
validate() {
  python3 - "$@" <<'PY'
import json, sys
path, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
lines = open(path, encoding="utf-8").read().splitlines()
head = json.loads(lines[0])
if head.get("version") != 2: sys.exit("not version 2: %r" % head)
if (head.get("width"), head.get("height")) != (width, height):
    sys.exit("size %sx%s, the terminal was %dx%d" % (head.get("width"), head.get("height"), width, height))
if not isinstance(head.get("timestamp"), int): sys.exit("no timestamp")
last, text, n = 0.0, [], 0
for k, line in enumerate(lines[1:], 2):
    t, kind, data = json.loads(line)
    if kind != "o" or not isinstance(data, str): sys.exit("line %d: not an output event" % k)
    if t < last: sys.exit("line %d: the time goes back (%g < %g)" % (k, t, last))
    last, n = t, n + 1
    text.append(data)
if n < 5: sys.exit("only %d events" % n)
if "\x1b[2J" not in text[0]: sys.exit("the first event is not a whole screen")
import re
plain = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", "".join(text))    # the characters, without the escapes
open(path + ".text", "w", encoding="utf-8").write(plain)
print("ok %d events over %.1f s" % (n, last))
PY
}

start main -- --cast "$tmp/lesson.cast" --frames 40 "$scenarios/classroom.lua"
st=$(wait_exit 60)
check "--cast --frames 40: ends with status 0 ($st)" '[ "$st" = 0 ]'
v=$(validate "$tmp/lesson.cast" 100 30 2>&1)
check "the cast parses: a 100x30 header, timed output events ($v)" '[ "${v%% *}" = ok ]'
check "the events hold the title the view showed" "grep -q \"Maxwell's demon for a class\" $tmp/lesson.cast.text"
check "and the key bar, in UTF-8 (α on it)" "grep -q 'aAα' $tmp/lesson.cast.text"
check "and say where the recording went, after the screen is given back" \
  "screen | grep -q 'recorded [0-9.]* s to $tmp/lesson.cast'"
if command -v asciinema >/dev/null; then
  # in a terminal of its own: asciinema opens /dev/tty
  T new-session -d -s cat -x 100 -y 30 "asciinema cat $tmp/lesson.cast > $tmp/cat.out 2>&1; echo \$? > $tmp/cat.status"
  wait_until "[ -s $tmp/cat.status ]" 20
  check "asciinema cat reads it (status $(cat $tmp/cat.status 2>/dev/null))" \
    "[ \"\$(cat $tmp/cat.status)\" = 0 ] && grep -q 'Maxwell' $tmp/cat.out"
else
  echo "note: asciinema is not installed; asciinema cat not tried"
fi
stop

# m in the middle of a session: from a whole screen, until m again.
start key -- "$scenarios/classroom.lua"
wait_for '^N=' 20 || fail "the view draws"
keys m
wait_for 'm: recording to demon-1.cast' 10 || fail "m starts a recording (demon-1.cast)"
check "the title bar says it records" "screen | head -1 | grep -q '● REC'"
wait_until "[ \$(wc -l < $tmp/demon-1.cast) -ge 10 ]" 20
keys m
wait_for 'm: recorded [0-9.]+ s to demon-1.cast' 10 || fail "m again stops it"
check "the title bar no longer says REC" "! screen | head -1 | grep -q 'REC'"
v=$(validate "$tmp/demon-1.cast" 100 30 2>&1)
check "the recording made with m parses, from a whole screen ($v)" '[ "${v%% *}" = ok ]'
check "its text holds the caption" "grep -q 'Add grains: see one side fill up' $tmp/demon-1.cast.text"
keys m
wait_for 'm: recording to demon-2.cast' 10
check "m a third time records to a new file (demon-2.cast)" "[ -s $tmp/demon-2.cast ]"
wait_until "[ \$(wc -l < $tmp/demon-2.cast) -ge 10 ]" 20
keys q
wait_exit 10 >/dev/null
check "q while recording ends the file properly" "[ \"\$(validate $tmp/demon-2.cast 100 30 2>&1 | cut -d' ' -f1)\" = ok ]"
stop

# A title that is not all UTF-8 (a script may give any bytes): the
# header still parses, the UTF-8 in it kept, the other bytes a '?'.
printf 'return { sim = demon.new{ species = { { name = "a", count = 20 } }, width = 20, height = 20 },\n  title = "caf\\xc3\\xa9 \\xff\\xfe!" }\n' >"$tmp/title.lua"
start title -- --cast "$tmp/title.cast" --frames 8 "$tmp/title.lua"
wait_exit 30 >/dev/null
v=$(validate "$tmp/title.cast" 100 30 2>&1)
t=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).readline())["title"])' "$tmp/title.cast" 2>&1)
check "a title with bytes that are not UTF-8: the cast parses ($v), the title kept ($t)" \
  "[ \"\${v%% *}\" = ok ] && [ \"\$t\" = 'demon watch: café ??!' ]"
stop

# Cheaper recordings (issue 23, point 6): updates at most five a second
# (0.19 s apart at least; the view draws ten frames a second and a
# skipped frame's cells go with the next update), so a running lesson
# records half the bytes; the last screen is still the one shown.
start rate -- --cast "$tmp/rate.cast" --frames 40 "$scenarios/classroom.lua"
wait_exit 60 >/dev/null
gap=$(python3 -c '
import json, sys
ts = [json.loads(l)[0] for l in open(sys.argv[1], encoding="utf-8").read().splitlines()[1:-1]]
print("%.3f %d" % (min(b - a for a, b in zip(ts, ts[1:])), len(ts)))' "$tmp/rate.cast" 2>&1)
check "a recording's updates are 0.19 s apart at least (shortest gap, updates: $gap)" \
  "awk -v g='${gap%% *}' -v n='${gap##* }' 'BEGIN { exit !(g >= 0.185 && n >= 10) }'"
stop

# A file it cannot write: exit 2 at once, the file named.
msg=$("$demon" watch --cast /nonexistent/x.cast "$scenarios/classroom.lua" 2>&1 </dev/null)
st=$?
check "--cast into a folder that does not exist: exit 2 ($st), named" \
  "[ $st = 2 ] && echo \"\$msg\" | grep -q 'cannot write the cast file /nonexistent/x.cast'"

finish
