# SPDX-License-Identifier: GPL-3.0-or-later
# readme.sh — the README's first command, run as it stands (apt-get, cmake
# and build/demon replaced by stubs that log their arguments): as root on a
# machine without sudo it calls apt-get itself, for a user with sudo it
# goes through sudo; then it builds and runs the flagship scenario.  The
# packages it installs are those .ci/run installs.
# Usage: bash readme.sh path/to/demon   (the binary is not used)
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# The first command of the README's set-up section.
cmd=$(awk '/^## Set up and run/ { s = 1 } s && /^```sh/ { getline; print; exit }' "$src/README.md")
[ -n "$cmd" ] && ok || { echo "FAIL: no command under '## Set up and run' in README.md"; exit 1; }

# stub NAME: a command that logs its name and arguments; sudo runs the rest.
stub() {
  printf '#!/bin/sh\necho "${0##*/} $*" >>"%s/log"\n%s\n' "$tmp" "${2:-}" >"$1"
  chmod +x "$1"
}
mkdir -p "$tmp/bin" "$tmp/work/build"
stub "$tmp/bin/apt-get"
stub "$tmp/bin/cmake"
stub "$tmp/work/build/demon"
cp -r "$tmp/bin" "$tmp/bin-sudo"
stub "$tmp/bin-sudo/sudo" 'exec "$@"'

# run PATH: the command in a shell that finds only the stubs.
run() {
  : >"$tmp/log"
  (cd "$tmp/work" && PATH=$1 /bin/sh -c "$cmd") >"$tmp/out" 2>&1
}
run "$tmp/bin"
status=$?
[ $status -eq 0 ] && ok || fail "as root without sudo: exit status $status: $(cat "$tmp/out")"
grep -q '^apt-get update$' "$tmp/log" && grep -q '^apt-get install -y ' "$tmp/log" && ok \
  || fail "as root without sudo, apt-get is not run: $(cat "$tmp/log")"
grep -q '^cmake --build build' "$tmp/log" && grep -q '^demon scenarios/maxwell_demon\.lua' "$tmp/log" && ok \
  || fail "as root without sudo, nothing is built and run: $(cat "$tmp/log")"

run "$tmp/bin-sudo"
status=$?
[ $status -eq 0 ] && ok || fail "with sudo: exit status $status: $(cat "$tmp/out")"
[ "$(grep -c '^sudo apt-get ' "$tmp/log")" -eq 2 ] && ok || fail "with sudo, apt-get is not run through it: $(cat "$tmp/log")"

# The same packages as CI's.
sed -n 's/^apt-get install -y //p' "$tmp/log" | head -1 | tr ' ' '\n' | sed '/^$/d' | sort -u >"$tmp/readme-packages"
sed -n '/^packages=(/,/)/p' "$src/.ci/run" | sed 's/^packages=(//; s/)//' | tr ' ' '\n' | sed '/^$/d' | sort -u >"$tmp/ci-packages"
if cmp -s "$tmp/readme-packages" "$tmp/ci-packages"; then ok
else fail "README and .ci/run install different packages: README only: $(comm -23 "$tmp/readme-packages" "$tmp/ci-packages" | tr '\n' ' ')" \
          ".ci/run only: $(comm -13 "$tmp/readme-packages" "$tmp/ci-packages" | tr '\n' ' ')"; fi

finish
