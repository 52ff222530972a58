# SPDX-License-Identifier: GPL-3.0-or-later
# bench.sh — `demon bench`: the table and the progress lines off a
# terminal, --json, --one, --against (another build, an older build, a
# path that is no demon) and its mistakes.  No timing is ever checked:
# the machine may be busy; only that the figures are there and parse.
# Usage: bash bench.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
num='[0-9][0-9.e+-]*'

# check NAME FILE PATTERN: FILE has a line matching the extended regex.
check() {
  if grep -qE -- "$3" "$2"; then passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $1: no line matches: $3"
    echo "  stdout:"; sed 's/^/    /' "$tmp/out"
    echo "  stderr:"; sed 's/^/    /' "$tmp/err"
  fi
}

# status NAME WANT GOT
status() {
  if [ "$3" -eq "$2" ]; then passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $1: exit status $3 (expected $2)"; sed 's/^/    /' "$tmp/err"
  fi
}

# bench ARGS...: stdout in $tmp/out, stderr (a file: not a terminal) in $tmp/err.
bench() { timeout 120 "$demon" bench "$@" >"$tmp/out" 2>"$tmp/err" </dev/null; }

bench --quick dense
status "bench --quick dense" 0 $?
check "the table's header" "$tmp/out" "^workload +collisions/s +events/coll +bytes/part$"
check "the table's row" "$tmp/out" "^dense +$num +$num +[0-9]+$"
check "a plain line as the workload starts" "$tmp/err" "^demon bench: dense: .*warming up$"
for r in 1 2 3 4 5; do
  check "a plain line per repeat ($r)" "$tmp/err" "^demon bench: dense: repeat $r/5: $num collisions/s$"
done
if grep -q $'\r' "$tmp/err"; then
  failed=$((failed + 1)); echo "FAIL: off a terminal, the progress has no carriage return"
else passed=$((passed + 1)); fi

bench --quick --quiet --repeats 2 dense
check "--quiet: the table" "$tmp/out" "^dense +$num"
if [ -s "$tmp/err" ]; then failed=$((failed + 1)); echo "FAIL: --quiet printed:"; cat "$tmp/err"
else passed=$((passed + 1)); fi

# --json: turned into a Lua table constructor and loaded by demon itself
# (no JSON parser needed), then every field checked to be a number.
bench --json --quick --repeats 1 dilute dense
status "bench --json" 0 $?
cat >"$tmp/json.lua" <<'EOF'
local f = assert(io.open(arg[1])); local text = f:read("a"); f:close()
local chunk = assert(load("return " .. text:gsub('"([%w_]+)"%s*:', '["%1"] =')), "not a JSON object")
local t = chunk()
for _, w in ipairs { "dilute", "dense" } do
  local r = assert(t[w], "no workload " .. w)
  for _, k in ipairs { "collisions_per_s", "events_per_collision", "bytes_per_particle" } do
    assert(math.type(r[k]) and r[k] > 0, w .. "." .. k .. " is not a positive number")
  end
end
assert(t.paper == nil and t.large == nil, "workloads that were not asked for")
print("json ok")
EOF
"$demon" "$tmp/json.lua" "$tmp/out" >"$tmp/lua" 2>&1
check "--json parses and has the fields" "$tmp/lua" "^json ok$"
check "--json: the object opens the output" "$tmp/out" "^\{$"

bench --one --collisions 2000 dense
status "--one" 0 $?
check "--one: one line" "$tmp/out" "^bench-one 1 workload=dense collisions=2000 cpu_s=$num collisions_per_s=$num events_per_collision=$num bytes_per_particle=[0-9]+$"

# --against this very build: the ratio column, one row per workload.
bench --against "$demon" --quick --repeats 3 dense
status "--against itself" 0 $?
check "--against: the header" "$tmp/out" "^workload +this_coll/s +other_coll/s +this/other +min +max +rounds$"
# both builds on the core it started on (or, where the system cannot bind
# a process, it says so)
check "--against: the core" "$tmp/out" "^core:  ([0-9]+ \(both builds\)|any \(this system does not bind a process to a core\))$"
check "--against: the row" "$tmp/out" "^dense +$num +$num +$num +$num +$num +3$"
check "--against: a line per round" "$tmp/err" "^demon bench: dense: round 3/3: this $num, other $num collisions/s, ratio $num$"

# An older build, which knows neither --one nor the new options: the
# real one behind a wrapper that answers as the old one did.
cat >"$tmp/old-demon" <<EOF
#!/bin/sh
if [ "\$2" = --help ]; then echo "usage: demon bench [--json] [--quick] [WORKLOAD...]"; exit 0; fi
for a in "\$@"; do case \$a in --one|--collisions|--repeats|--quiet)
  echo "demon bench: unknown workload '\$a'" >&2; exit 2;; esac; done
exec "$demon" "\$@"
EOF
chmod +x "$tmp/old-demon"
bench --against "$tmp/old-demon" --quick --repeats 1 dense
status "--against an older build" 0 $?
check "--against an older build: it says so" "$tmp/out" "older build"
check "--against an older build: the row" "$tmp/out" "^dense +$num +$num +$num +$num +$num +1$"

bench --against /nonexistent dense
got=$?
[ $got -ne 0 ]; status "--against /nonexistent fails" 0 $?
check "--against /nonexistent: the message" "$tmp/err" "/nonexistent: cannot execute it .*expected the path of another build of demon"

printf '#!/bin/sh\necho "usage: demon bench --one"\n' >"$tmp/liar"
chmod +x "$tmp/liar"
bench --against "$tmp/liar" --quick --repeats 1 dense
[ $? -ne 0 ]; status "--against a program that prints nonsense fails" 0 $?
check "--against nonsense: the message" "$tmp/err" "liar bench --one --quick dense\` printed nothing parsable .*expected a line"

bench --against /bin/sh dense
[ $? -ne 0 ]; status "--against a program that is no demon fails" 0 $?
check "--against no demon: the message" "$tmp/err" "did not print demon bench's usage.*expected a build of demon"

bench --repeats 0 dense
status "--repeats 0" 2 $?
check "--repeats 0: the message" "$tmp/err" "--repeats: expected a whole number from 1 to 99, got '0'"
bench --one dense paper
status "--one with two workloads" 2 $?
bench --scaling dense
status "--scaling with a workload" 2 $?
bench --help
check "--help documents --against" "$tmp/out" "^  --against OTHER"
check "--help documents --scaling" "$tmp/out" "^  --scaling"

finish bench
