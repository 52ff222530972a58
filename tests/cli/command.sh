# SPDX-License-Identifier: GPL-3.0-or-later
# command.sh — the demon command: options, the arg table and `...` as lua
# sets them, standard input, exit statuses, subcommands and Ctrl-C.
# Usage: bash command.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# expect NAME STATUS STDOUT-PATTERN ARGS...: exit status and stdout.
expect() { expect_run out 20 "$@"; }

expect "--version" 0 "^demon [0-9]+\.[0-9]+\.[0-9]+ \(commit ([0-9a-f]+(-dirty)?|unknown), Lua 5\.4" --version
expect "--version names the search path" 0 ", search (avx512|avx2|sse2|scalar) of [a-z0-9 ]*scalar\)$" --version
DEMON_SIMD=scalar expect "DEMON_SIMD forces the portable path" 0 "search scalar of" --version
DEMON_SIMD=scalar expect "DEMON_SIMD forces it for scripts too" 0 "^scalar$" -e 'print(demon.search_path())'
DEMON_SIMD=sse9 expect "DEMON_SIMD naming nothing is refused" 2 "" --version
env DEMON_SIMD=sse9 "$demon" --version 2>&1 >/dev/null | grep -q "DEMON_SIMD=sse9: expected one of .*scalar" \
  && ok || fail "DEMON_SIMD=sse9: the message names the variable and what was expected"
expect "--help" 0 "^usage: demon SCRIPT\.lua" --help
expect "--help lists bench" 0 "^  bench " --help
expect "-e" 0 "^42$" -e 'print(6 * 7)'
expect "several -e run in order" 0 "^12$" -e 'x = 1' -e 'x = x .. 2' -e 'print(x)'
expect "the global demon is the module" 0 "^true$" -e 'print(demon == require "demon")'
expect "demon.version" 0 "^0\.1\.0$" -e 'print(demon.version)'
expect "os.exit status" 3 "" -e 'os.exit(3)'
expect "an unknown module" 1 "" -e 'require "demon.nonexistent"'

cat >"$tmp/args.lua" <<'EOF'
local n = select("#", ...)
print(n, table.concat({ ... }, "|"), arg[0]:match("args%.lua$") ~= nil, arg[1], arg[2], #arg)
print("negative", arg[-1], arg[-2], arg[-3])
EOF
expect "arg and ..." 0 "^2	a\|b c	true	a	b c	2$" "$tmp/args.lua" a "b c"
expect "arg[-1] is the command" 0 "^negative	.*demon	nil	nil$" "$tmp/args.lua"
expect "options go to negative indices" 0 "^negative	print\(1\)	-e	.*demon$" -e 'print(1)' "$tmp/args.lua"
expect "-- ends the options" 0 "^1	-x	true	-x" -- "$tmp/args.lua" -x
expect "-e without a script: the command at 0" 0 "^true	-e$" -e 'print(arg[0] == arg[0]:match(".*demon$"), arg[1])'

printf 'print("stdin", ...)\n' >"$tmp/stdin.lua"
timeout 20 "$demon" - x y <"$tmp/stdin.lua" >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 0 ] && grep -q "^stdin	x	y$" "$tmp/out"; then passed=$((passed + 1))
else failed=$((failed + 1)); echo "FAIL: script on standard input"; cat "$tmp/out" "$tmp/err"; fi

expect "a script that succeeds" 0 "^done$" -e 'local s = demon.new { species = { { name = "a", count = 10 } }, packing = 0.05 }
  s:run { per_particle = 2 }; print("done")'
expect "bench is a subcommand" 0 "usage: demon bench" bench --help

# sigint_and_wait NAME PID TENTHS WHAT: Ctrl-C to PID, then wait until it is
# gone (at most TENTHS tenths of a second: a hang guard, WHAT in the
# message); its exit status in $got, or a failure if it is still there.
sigint_and_wait() {
  local name=$1 pid=$2 limit=$3 what=$4 waited=0
  kill -INT "$pid"
  while kill -0 "$pid" 2>/dev/null && [ $waited -lt "$limit" ]; do sleep 0.1; waited=$((waited + 1)); done
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid"
    failed=$((failed + 1)); echo "FAIL: $name: still running $what after Ctrl-C"
    return 1
  fi
  wait "$pid"
  got=$?
}

# Ctrl-C: once in the engine, once in Lua code.  Each must stop the
# script with "interrupted" and exit status 130 (128 + SIGINT), quickly.
interrupt() {
  local name=$1 code=$2
  "$demon" -e "$code" >"$tmp/out" 2>"$tmp/err" &
  local pid=$!
  sleep 1
  sigint_and_wait "$name" "$pid" 50 "5 s" || return
  if [ "$got" -eq 130 ] && grep -q "interrupted" "$tmp/err"; then passed=$((passed + 1))
  else failed=$((failed + 1)); echo "FAIL: $name: exit status $got"; cat "$tmp/err"; fi
}
interrupt "Ctrl-C in the engine" \
  'local s = demon.new { species = { { name = "a", count = 500 } }, packing = 0.2 }
   s:run { per_particle = 1e9 }'
interrupt "Ctrl-C in Lua" 'while true do end'
interrupt "Ctrl-C in a call between chunks" \
  'local s = demon.new { species = { { name = "a", count = 50 } }, packing = 0.2 }
   s:run { per_particle = 1e9, every = 1, call = function() for i = 1, 1e6 do end end }'

# Ctrl-C in a loop inside a coroutine: the coroutine is the signal's target
# while it runs, so the hook raises "interrupted" there at once — not the
# grace's "still busy ... s later" that ends the process with nothing
# flushed — and the error goes on up through resume, which cannot swallow
# it.  The script says when it loops; the test waits for that, not for a
# time, and a row a file holds in its buffer reaches the disk.
interrupt_coroutine() {
  local name=$1 code=$2
  rm -f "$tmp/out" "$tmp/err" "$tmp/rows"
  "$demon" -e "${code//ROWS/$tmp/rows}" >"$tmp/out" 2>"$tmp/err" &
  local pid=$! waited=0
  while ! grep -q '^looping$' "$tmp/out" 2>/dev/null && kill -0 "$pid" 2>/dev/null && [ $waited -lt 600 ]; do
    sleep 0.1; waited=$((waited + 1))
  done
  sigint_and_wait "$name" "$pid" 600 "a minute" || return
  if [ "$got" -eq 130 ] && grep -qx "demon: interrupted" "$tmp/err" && grep -qx "row 1" "$tmp/rows"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1)); echo "FAIL: $name: exit status $got, rows '$(cat "$tmp/rows" 2>/dev/null)'"; cat "$tmp/err"
  fi
}
loop='io.stdout:write("looping\n") io.stdout:flush() while true do end'
interrupt_coroutine "Ctrl-C in a loop inside coroutine.wrap" \
  "local f = io.open('ROWS', 'w') f:write('row 1\n')
   coroutine.wrap(function() $loop end)()"
interrupt_coroutine "Ctrl-C inside a coroutine whose resume is not looked at" \
  "local f = io.open('ROWS', 'w') f:write('row 1\n')
   coroutine.resume(coroutine.create(function() $loop end)) while true do end"
interrupt_coroutine "Ctrl-C two coroutines deep" \
  "local f = io.open('ROWS', 'w') f:write('row 1\n')
   coroutine.wrap(function() coroutine.wrap(function() $loop end)() end)()"

finish command
