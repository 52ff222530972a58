# cli_lib.bash — what the crash and write-failure tests (crash.sh,
# write_fail.sh, sweep_crash.sh, forged.sh) share: the demon binary made
# absolute, a private folder to work in (removed at the end, after
# `cleanup_hook` if the test defines one), and the tally of checks.
#
# Sourced by a test run as `bash tests/cli/NAME.sh path/to/demon`.
# (Not named *.sh, so CTest does not take it for a test.)
demon=${1:?usage: bash NAME.sh path/to/demon}
case $demon in /*) ;; *) demon=$PWD/$demon ;; esac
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
# finish NAME: the tally, and the exit status (0 when nothing failed).
finish() {
  echo "$1: $passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
