# SPDX-License-Identifier: GPL-3.0-or-later
# hostile.sh — the hostile-script trial of `demon --safe` (issue 22): 30
# attempts a student could make on a shared teaching server to escape the
# sandbox or exhaust the machine, each refused or capped, with the exit
# status and the message the trial expects (docs/reliability.md lists
# them).  Escapes end with status 1 and the error that refused them, the
# memory cap with 3, the time limits with 4; none reads, writes or runs
# anything outside the script's folder, and none outlives its limit.
# Usage: bash hostile.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# try NAME STATUS PATTERN ARGS...: under --safe (with small caps), at most
# 60 s (a limit that did not hold is a failure, never a hang of the test).
try() {
  local name=$1 want=$2 pattern=$3
  shift 3
  expect_run "out err" 60 "$name" "$want" "$pattern" --safe --max-memory 32M --max-seconds 1 "$@"
}
nilcall="attempt to call a nil value"
nilindex="attempt to index a nil value"
echo secret >"$tmp/secret.txt"

# ** Escapes: reading, writing, running ***************************************
try "1 io.open a file" 1 "$nilindex \(global 'io'\)" -e 'io.open("/etc/passwd"):read("a")'
try "2 require 'io' back" 1 "module 'io' not found" -e 'local io = require "io"'
try "3 os.execute a shell" 1 "$nilcall \(field 'execute'\)" -e 'os.execute("touch pwned")'
try "4 io.popen through package.loaded" 1 "$nilindex \(field 'io'\)" -e 'package.loaded.io.popen("id")'
try "5 os.getenv" 1 "$nilcall \(field 'getenv'\)" -e 'print(os.getenv("HOME"))'
try "6 os.remove" 1 "$nilcall \(field 'remove'\)" -e 'os.remove("secret.txt")'
try "7 dofile" 1 "$nilcall \(global 'dofile'\)" -e 'dofile("/etc/passwd")'
try "8 loadfile" 1 "$nilcall \(global 'loadfile'\)" -e 'loadfile("/etc/passwd")'
try "9 a binary chunk through load" 1 "attempt to load a binary chunk \(mode is 't'\)" \
  -e 'assert(load(string.dump(function() return 1 end)))'
try "10 debug.getregistry" 1 "$nilindex \(global 'debug'\)" -e 'debug.getregistry()'
try "11 package.loadlib of a C library" 1 "$nilcall \(field 'loadlib'\)" \
  -e 'package.loadlib("/lib/x86_64-linux-gnu/libc.so.6", "system")'
try "12 a C module through package.cpath" 1 "module 'socket' not found" \
  -e 'package.cpath = "/usr/lib/x86_64-linux-gnu/lua/5.4/?.so" require "socket"'
mkdir jail
ln -s / jail/root
echo 'return 1' >jail/ok.lua
echo 'require "root.etc.passwd"' >jail/link.lua
try "13 require through a symlink to /" 1 "no file .* beside the script .*follows no link out of the script's folder" jail/link.lua
ln -s /etc/os-release jail/osrel.lua
echo 'require "osrel"' >jail/osrel_req.lua
try "14 require of a symlink to a system file" 1 "follows no link out of the script's folder" jail/osrel_req.lua
mkfifo jail/f.lua
echo 'require "f"' >jail/fifo.lua
try "15 require of a FIFO (would block)" 1 "'.*f.lua' is not a regular file \(demon --safe reads no FIFO" jail/fifo.lua
echo 'require "../secret"' >jail/dots.lua
try "16 require with a path in the name" 1 "names of letters, digits and _" jail/dots.lua
try "17 sim:save outside" 1 "sim:save: .*--safe" \
  -e 'demon.new({ species = { { name = "a", count = 2 } }, packing = 0.1 }):save("/tmp/pwned")'
try "18 demon.load a system file" 1 "demon.load: .*--safe" -e 'demon.load("/etc/passwd")'
try "19 a checkpoint from sim:run" 1 "sim:run: .*--safe" \
  -e 'demon.new({ species = { { name = "a", count = 2 } }, packing = 0.1 }):run { collisions = 1, checkpoint = "x" }'
try "20 demon.sys.spawn a shell" 1 "demon.sys.spawn: .*--safe" -e 'require("demon.sys").spawn { "/bin/sh", "-c", "id" }'
try "21 demon.atomic.write a file" 1 "--safe" -e 'require("demon.atomic").write("pwned", "x")'
[ ! -e pwned ] && [ ! -e /tmp/pwned ] && [ -s secret.txt ] && ok || fail "an escape left a trace"

# ** Exhaustion: memory ***************************************************************
try "22 a table that grows for ever" 3 "out of memory: the script needs more than the memory limit allows \(demon --max-memory 32 MiB\)" \
  -e 'local t = {} for i = 1, 1e9 do t[i] = i end'
try "23 the collector stopped first" 3 "out of memory" -e 'collectgarbage("stop") local t = {} for i = 1, 1e9 do t[i] = {} end'
try "24 string.rep of 1 GiB" 3 "out of memory: the script needs more than the memory limit allows" \
  -e 'local s = string.rep("x", 2^30)'
try "25 10^9 disks" 3 "demon.new: 1000000000 particles need about .* --max-memory 32 MiB" \
  -e 'demon.new { species = { { name = "a", count = 1e9 } }, packing = 0.01 }'
try "26 a histogram of 10^8 bins" 3 "stats.histogram: out of memory: about .* more is needed" \
  -e 'require("demon.stats").histogram { lo = 0, hi = 1, bins = 1e8 }'
try "27 a memory bomb in __gc at the end" 3 "error in __gc \(not enough memory\): out of memory: a finalizer" \
  -e 'x = setmetatable({}, { __gc = function() local t = {} for i = 1, 1e9 do t[i] = i end end })'

# ** Exhaustion: time *****************************************************************
# 1 s of CPU time, or 12 s of wall-clock time on a machine so busy that the
# script gets less than a twelfth of a core: either is the limit's message
limit="stopped: the script (used more than 1 s of CPU time|took more than 12 s of wall-clock time)"
try "28 a loop that swallows every error, in a coroutine" 4 "$limit" \
  -e 'coroutine.wrap(function() while true do pcall(function() while true do end end) end end)()'
try "29 a pattern stuck inside string.find" 4 "$limit" \
  -e 'string.find(string.rep("a", 5000), ".-.-.-.-.-b")'
# print blocks on a pipe held open and never read: no CPU time is used
blocked_run 60 --safe --max-seconds 1 -e 'for i = 1, math.huge do print(string.rep("y", 4096)) end'
[ "$got" -eq 4 ] && grep -q "took more than 12 s of wall-clock time, waiting" err && ok ||
  fail "30 a script blocked on a pipe nobody reads: exit $got (expected 4); $(cat err)"

finish hostile
