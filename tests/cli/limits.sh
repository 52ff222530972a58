# limits.sh — a shared script cannot exhaust the machine, and one signal
# always stops demon:
#   - under --safe --max-memory, a table that grows without end and a
#     demon.new of 10^9 disks both end with the memory message and exit
#     status 3, the first with its peak memory near the cap (not the
#     16 GB it asks for); a sim that fits is made, one that does not is
#     refused, and so is a sim:add past the cap;
#   - under --safe --max-seconds, Lua code that loops (even catching the
#     error) and a pathological pattern stuck inside one call of
#     string.find end with the CPU message and exit status 4 (the last
#     within 2.5 s of CPU time);
#   - one SIGTERM ends a script stuck in string.find, with or without
#     --safe, with 143 after the grace period (3 s), and one that loops
#     in Lua at once; under --safe a script that catches "interrupted"
#     still ends within the grace;
#   - bad values of the options are refused (exit 2, naming the option).
# Usage: bash limits.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# expect NAME STATUS PATTERN ARGS...: run demon (at most 60 s: a loaded
# machine, a sanitizer build), check the exit status and that stderr
# matches (PATTERN "-": that it is empty).
expect() { expect_run err 60 "$@"; }

# ** Memory *****************************************************************
bomb='local t = {} for i = 1, 1e9 do t[i] = i end'
/usr/bin/time -f "%M" -o rss timeout -k 1 20 "$demon" --safe --max-memory 64M -e "$bomb" >out 2>err
got=$?
rss_kib=$(tail -1 rss)
# 64 MiB of Lua, the program and its libraries; 512 MiB leaves room for a
# sanitizer's quarantine, and is far below what the bomb asks (16 GB)
if [ "$got" -eq 3 ] && grep -q "out of memory: the script needs more than the memory limit allows (demon --max-memory 64 MiB)" err &&
   [ "$rss_kib" -lt $((512 * 1024)) ]; then passed=$((passed + 1))
else fail "the memory bomb: exit $got (expected 3), peak $rss_kib KiB; $(cat err)"
fi

disks() { echo "local s = demon.new { species = { { name = 'a', count = $1 } }, packing = 0.01 }"; }
expect "10^9 disks, at the default cap" 3 "demon.new: 1000000000 particles need about 139.7 GiB, more than the memory limit leaves \(.* of --max-memory 1 GiB\)" \
  --safe -e "$(disks 1000000000)"
expect "10^6 disks in 64 MiB" 3 "demon.new: 1000000 particles need about 143.1 MiB" \
  --safe --max-memory 64M -e "$(disks 1000000)"
expect "10^4 disks in 64 MiB" 0 - --safe --max-memory 64M -e "$(disks 10000); print(s:count())"
grep -qx 10000 out && passed=$((passed + 1)) || fail "10^4 disks: $(cat out)"
expect "sim:add past the cap" 3 "sim:add: 1000000 particles need about" \
  --safe --max-memory 64M -e "$(disks 10000); s:add { species = 'a', count = 20000 }; print(s:count())
                              s:add { species = 'a', count = 1000000 }"
grep -qx 30000 out && passed=$((passed + 1)) || fail "sim:add within the cap: $(cat out)"
# 15 MiB each: two fit in 32 MiB, so the third needs the first one's share back
expect "sims closed free their share" 0 - --safe --max-memory 32M \
  -e "for i = 1, 6 do $(disks 100000); s:close() end"
expect "sims left open keep theirs" 3 "demon.new: 100000 particles need about 14.31 MiB" \
  --safe --max-memory 32M -e "local all = {} for i = 1, 6 do $(disks 100000); all[i] = s end"
expect "a string of 32 MiB in 16 MiB" 3 "out of memory" --safe --max-memory 16M -e 'local s = string.rep("x", 2^25)'
expect "no cap: 0" 0 - --safe --max-memory 0 -e 'local s = string.rep("x", 2^25)'


# ** CPU time ***************************************************************
expect "a Lua loop" 4 "stopped: the script used more than 1 s of CPU time \(demon --max-seconds 1\)" \
  --safe --max-seconds 1 -e 'while true do end'
expect "a Lua loop that catches the error" 4 "the script used more than 1 s of CPU time" \
  --safe --max-seconds 1 -e 'while true do pcall(function() while true do end end) end'
/usr/bin/time -f "%U %S" -o cpu timeout -k 1 60 "$demon" --safe --max-seconds 1 \
  -e 'string.find(string.rep("a", 3000), ".-.-.-.-b")' >out 2>err
got=$?
cpu=$(tail -1 cpu | awk '{ print $1 + $2 }')
# 1 s of CPU, then at most the 1 s of the grace (wall time, so CPU time too)
if [ "$got" -eq 4 ] && grep -q "the script used more than 1 s of CPU time" err &&
   awk -v c="$cpu" 'BEGIN { exit !(c <= 2.5) }'; then passed=$((passed + 1))
else fail "a pattern stuck in string.find: exit $got (expected 4) after $cpu s of CPU (2.5 at most); $(cat err)"
fi

# ** One SIGTERM ************************************************************
# signal_ends NAME STATUS MIN_MS MAX_MS ARGS...: start demon, SIGTERM it once
# 0.5 s later, and check the status and the time it took to end after.
signal_ends() {
  local name=$1 want=$2 min=$3 max=$4
  shift 4
  "$demon" "$@" >out 2>err </dev/null &
  local pid=$! waited=0
  sleep 0.5
  local start
  start=$(date +%s%N)
  kill -TERM "$pid"
  while kill -0 "$pid" 2>/dev/null && [ $waited -lt 150 ]; do sleep 0.05; waited=$((waited + 1)); done
  local ms=$((($(date +%s%N) - start) / 1000000))
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid"
    wait "$pid" 2>/dev/null
    fail "$name: still running ${ms} ms after one SIGTERM"
    return
  fi
  wait "$pid"
  local got=$?
  if [ "$got" -eq "$want" ] && [ "$ms" -ge "$min" ] && [ "$ms" -le "$max" ]; then passed=$((passed + 1))
  else fail "$name: exit $got (expected $want) after $ms ms (expected $min to $max); $(cat err)"
  fi
}
pattern='string.find(string.rep("a", 3000), ".-.-.-.-b")'
signal_ends "SIGTERM in string.find" 143 2900 6000 -e "$pattern"
grep -q "SIGTERM, and still busy 3 s later" err && passed=$((passed + 1)) || fail "the grace's message: $(cat err)"
signal_ends "SIGTERM in string.find, --safe" 143 2900 6000 --safe -e "$pattern"
signal_ends "SIGTERM in a Lua loop" 143 0 1500 -e 'while true do end'
grep -q "interrupted by SIGTERM" err && passed=$((passed + 1)) || fail "SIGTERM in a Lua loop: $(cat err)"
signal_ends "SIGTERM caught by the script, --safe" 143 2900 6000 \
  --safe -e 'while true do pcall(function() while true do end end) end'

# ** Bad values *************************************************************
expect "--max-memory abc" 2 "'--max-memory' expects a size in bytes, or with K, M or G .*got 'abc'" \
  --safe --max-memory abc -e 'print(1)'
expect "--max-memory -1M" 2 "got '-1M'" --safe --max-memory -1M -e 'print(1)'
expect "--max-seconds 1.5" 2 "'--max-seconds' expects a whole number of seconds .*got '1.5'" \
  --safe --max-seconds 1.5 -e 'print(1)'
expect "--max-seconds with no value" 2 "'--max-seconds' needs an argument" --safe --max-seconds
expect "a limit without --safe" 2 "'--max-memory' is a limit of --safe: give --safe too" \
  --max-memory 1G -e 'print(1)'

finish limits
