# checks.bash — what the shell tests of installing share (sourced, not a
# test itself): the source tree as $src, a scratch folder $tmp removed on
# exit, and the count of checks: `CONDITION && ok || fail WHY`, then finish.
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { passed=$((passed + 1)); }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
