# SPDX-License-Identifier: GPL-3.0-or-later
# watchdog.sh — builds tests/harness/watchdog.c against the engine and the
# binding (from the sources, with the build's embedded Lua) and runs it:
# the watchdog the terminal view uses to stay responsive.
# Usage: bash watchdog.sh path/to/demon
demon=${1:?usage: bash watchdog.sh path/to/demon}
demon=$(cd "$(dirname "$demon")" && pwd)/$(basename "$demon")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../fuzz/build.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cc=${CC:-cc}
flags="-O0 -g -Wall -Wextra -Wshadow -fsanitize=address,undefined -fno-sanitize-recover=undefined"
build_objects "$cc" "$flags" "$tmp/obj" "$demon" >"$tmp/build.log" 2>&1 &&
  link_with "$cc" "$flags" "$tmp/obj" "$fuzz_root/tests/harness/watchdog.c" "$tmp/watchdog" \
    >>"$tmp/build.log" 2>&1 || { echo "FAIL: building the watchdog test:"; cat "$tmp/build.log"; exit 1; }
grep -q "warning:" "$tmp/build.log" && { echo "FAIL: warnings:"; grep -A3 "warning:" "$tmp/build.log"; exit 1; }
ASAN_OPTIONS=detect_leaks=1 "$tmp/watchdog"
