# SPDX-License-Identifier: GPL-3.0-or-later
# cli_lib.bash — the preamble the shell tests of tests/cli share (the
# tests of `demon watch` add watch_lib.bash's terminal to it): the demon
# binary made absolute, the source tree as $src, a private folder $tmp
# that the test starts in (removed at the end, after `cleanup_hook` if the
# test defines one), and the tally of checks: `CONDITION && ok || fail WHY`,
# then `finish NAME` as the last command (its status is the test's).
#
# Sourced by a test run as `bash tests/cli/NAME.sh path/to/demon`.
# (Not named *.sh, so CTest does not take it for a test.)
demon=${1:?usage: bash NAME.sh path/to/demon}
case $demon in /*) ;; *) demon=$PWD/$demon ;; esac
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
tmp=$(mktemp -d)
passed=0 failed=0
cleanup() {
  declare -F cleanup_hook >/dev/null && cleanup_hook
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp" || exit 1
ok() { passed=$((passed + 1)); }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }
# finish [NAME]: the tally, and the exit status (0 when nothing failed).
finish() {
  echo "${1:+$1: }$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}

# expect_run STREAMS SECONDS NAME STATUS PATTERN ARGS...: run demon ARGS
# with no input (killed after SECONDS), into $tmp/out and $tmp/err; the
# exit status must be STATUS and STREAMS ("out", "err" or "out err": either)
# must match the extended regular expression PATTERN ("": anything; "-":
# STREAMS empty).  On a failure both streams are shown.
expect_run() {
  local streams=$1 seconds=$2 name=$3 want=$4 pattern=$5
  shift 5
  timeout -k 1 "$seconds" "$demon" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
  local got=$? said=0 files=() stream f
  for stream in $streams; do files+=("$tmp/$stream"); done
  if [ "$pattern" = - ]; then
    said=1
    for f in "${files[@]}"; do [ -s "$f" ] && said=0; done
  elif [ -z "$pattern" ] || grep -qE -- "$pattern" "${files[@]}"; then said=1
  fi
  if [ "$got" -eq "$want" ] && [ $said -eq 1 ]; then passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $name: exit status $got (expected $want)"
    echo "  stdout:"; sed 's/^/    /' "$tmp/out"
    echo "  stderr:"; sed 's/^/    /' "$tmp/err"
    echo "  (expected $streams to match: $pattern)"
  fi
}

# blocked_run SECONDS ARGS...: run demon ARGS (killed after SECONDS) with
# its standard output into a pipe that is held open and never read, so
# that a script that prints enough blocks for good, using no CPU; its exit
# status in $got, its standard error in $tmp/err.
blocked_run() {
  local seconds=$1
  shift
  mkfifo "$tmp/unread"
  exec 3<>"$tmp/unread"
  timeout -k 1 "$seconds" "$demon" "$@" >"$tmp/unread" 2>"$tmp/err" </dev/null
  got=$?
  exec 3>&-
  rm -f "$tmp/unread"
}
