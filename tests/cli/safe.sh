# safe.sh — demon --safe runs a shared script without the means to harm:
# no io, no os but clock and time, no debug, no dofile/loadfile, no binary
# chunks (through load, require or as the script itself), no C modules,
# no demon function that reads or writes files — each refused with a
# clear message — while everything else works, and Ctrl-C still stops it.
# Without --safe, the same names are all there (so the test can fail).
# Usage: bash safe.sh path/to/demon
demon=${1:?usage: bash safe.sh path/to/demon}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
passed=0 failed=0

# expect NAME STATUS PATTERN ARGS...
expect() {
  local name=$1 want=$2 pattern=$3
  shift 3
  timeout 20 "$demon" "$@" >out 2>err </dev/null
  local got=$?
  if [ "$got" -eq "$want" ] && grep -qE -- "$pattern" out err; then passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $name: exit status $got (expected $want); stdout: $(cat out); stderr: $(cat err)"
  fi
}

gone='for _, n in ipairs { "io", "debug", "dofile", "loadfile" } do print(n, _G[n] == nil) end
      print("os", os.clock ~= nil, os.time ~= nil, os.exit == nil, os.execute == nil, os.getenv == nil,
            os.remove == nil, os.rename == nil)
      print("loaded", package.loaded.io == nil, package.loaded.debug == nil, package.loaded.os == os)
      print("loadlib", package.loadlib == nil, package.cpath == "")'
expect "the dangerous names are gone" 0 \
  "^io	true
debug	true
dofile	true
loadfile	true
os	true	true	true	true	true	true	true
loaded	true	true	true
loadlib	true	true$" --safe -e "$gone"
"$demon" -e "$gone" >out 2>&1
grep -q "^io	false" out && grep -q "^os	true	true	false" out && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: without --safe the names are there: $(cat out)"; }

expect "require 'io' cannot bring it back" 1 "module 'io' not found" --safe -e 'require "io"'
expect "a binary chunk through load" 0 "^nil	.*attempt to load a binary chunk \(mode is 't'\)" \
  --safe -e 'print(load(string.dump(function() return 1 end), "x", "b"))'
expect "text chunks load" 0 "^42$" --safe -e 'print(load("return 42")())'

printf 'return { answer = 42 }\n' >textmod.lua
"$demon" -e 'local f = io.open("binmod.lua", "wb"); f:write(string.dump(function() return {} end)); f:close()
             f = io.open("binscript.lua", "wb"); f:write(string.dump(function() print("ran") end)); f:close()'
printf 'junk' >cmod.so
expect "a Lua module in text" 0 "^42$" --safe -e 'package.path = "./?.lua"; print(require("textmod").answer)'
expect "a Lua module in binary" 1 "^	attempt to load a binary chunk \(mode is 't'\)" \
  --safe -e 'package.path = "./?.lua"; require "binmod"'
expect "a C module" 1 "module 'cmod' not found" --safe -e 'package.cpath = "./?.so"; require "cmod"'
expect "a binary script" 1 "attempt to load a binary chunk" --safe binscript.lua
expect "(a binary script without --safe runs)" 0 "^ran$" binscript.lua

sim='local s = demon.new { species = { { name = "a", count = 10 } }, packing = 0.1 }'
expect "sim:save" 1 "sim:save: not allowed under demon --safe" --safe -e "$sim; s:save('x.demon')"
expect "demon.load" 1 "demon.load: not allowed under demon --safe" --safe -e "demon.load('x.demon')"
expect "checkpoints" 1 "sim:run: checkpoint: not allowed under demon --safe" \
  --safe -e "$sim; s:run { collisions = 10, checkpoint = 'x.demon' }"
expect "demon.output" 1 "demon.output.atomic_write: not available under demon --safe" \
  --safe -e 'require("demon.output").atomic_write("x.txt", "x")'
expect "demon.atomic" 1 "demon.output: not allowed under demon --safe" \
  --safe -e 'require("demon.atomic")("x.txt", "x")'
[ -e x.demon ] || [ -e x.txt ] && { failed=$((failed + 1)); echo "FAIL: a file was written"; }
expect "the rest works" 0 "^ok	10	[0-9]" --safe -e "$sim; s:run { collisions = 100 }
  print('ok', s:count(), os.clock(), string.format('%d', os.time()), math.pi, coroutine.running())"

# Ctrl-C stops a sandboxed script that loops
"$demon" --safe -e 'while true do end' >out 2>err &
pid=$!
sleep 1
kill -INT "$pid"
waited=0
while kill -0 "$pid" 2>/dev/null && [ $waited -lt 50 ]; do sleep 0.1; waited=$((waited + 1)); done
if kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid"; failed=$((failed + 1)); echo "FAIL: Ctrl-C under --safe"
else
  wait "$pid"
  got=$?
  [ "$got" -eq 130 ] && grep -q interrupted err && passed=$((passed + 1)) ||
    { failed=$((failed + 1)); echo "FAIL: Ctrl-C under --safe: exit $got, $(cat err)"; }
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
