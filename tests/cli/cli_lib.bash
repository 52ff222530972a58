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
