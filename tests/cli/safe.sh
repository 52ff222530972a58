# SPDX-License-Identifier: GPL-3.0-or-later
# safe.sh — demon --safe runs a shared script without the means to harm:
# no io, no os but clock and time, no debug, no dofile/loadfile, no binary
# chunks (through load, require or as the script itself), no C modules,
# no demon function that reads or writes files — each refused with a
# clear message — while everything else works, and Ctrl-C still stops it.
# require finds the built-in modules and Lua files beside the script, and
# nothing else: not through package.path, package.searchpath or a name
# that climbs out, nor a symbolic link that leads out of the folder; never
# a FIFO, a device or a folder; and its errors never quote a file from
# elsewhere.
# Without --safe, the same names are all there (so the test can fail).
# Usage: bash safe.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# expect NAME STATUS PATTERN ARGS...: stdout or stderr matches PATTERN.
expect() { expect_run "out err" 20 "$@"; }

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
printf 'print(require("textmod").answer)\n' >usetext.lua
printf 'require "binmod"\n' >usebin.lua
expect "a Lua module in text, beside the script" 0 "^42$" --safe usetext.lua
expect "a Lua module in binary" 1 "^	attempt to load a binary chunk \(mode is 't'\)" --safe usebin.lua
mkdir -p sub elsewhere
printf 'return { where = "sub" }\n' >sub/mod.lua
printf 'print(require("sub.mod").where, require("demon.output") ~= nil)\n' >usesub.lua
expect "a module in a subfolder, and a built-in one" 0 "^sub	true$" --safe usesub.lua
expect "a built-in module with no script" 0 "^true$" --safe -e 'print(require("demon.output") ~= nil)'
printf 'x = = 1\n' >broken.lua
printf 'require "broken"\n' >usebroken.lua
expect "(a module beside the script with a mistake says where)" 1 "broken.lua:1: .*near" \
  --safe usebroken.lua

# A file elsewhere (outside the script's folder shared/), Lua or not, is out
# of reach however require is asked.
printf 'secret = "hunter2"\nreturn { secret = secret }\n' >elsewhere/secret.lua
cp elsewhere/secret.lua elsewhere/secret.txt
printf 'one two three\n' >elsewhere/priv.txt
tricks='package.path = "'"$tmp"'/elsewhere/?.txt;'"$tmp"'/elsewhere/?.lua"
        print("searchpath", package.searchpath == nil)
        for _, name in ipairs { "secret", "priv", "elsewhere.secret", "../elsewhere/secret",
                                "./elsewhere/secret", "'"$tmp"'/elsewhere/secret" } do
          print(name, pcall(require, name))
        end
        print("searcher", package.searchers[2]("secret"))
        package.searchers[3] = package.searchers[2]
        print("twice", pcall(require, "priv"))
        print("global", secret)'
mkdir -p shared
printf '%s\n' "$tricks" >shared/tricks.lua
expect "require reaches no file elsewhere" 0 "^global	nil$" --safe shared/tricks.lua
grep -q "^searchpath	true$" out && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: package.searchpath is there: $(cat out)"; }
grep -q "hunter2\|one two\|\.txt" out err &&
  { failed=$((failed + 1)); echo "FAIL: an error quotes a file elsewhere: $(cat out err)"; }
grep -c "	false	module '.*' not found" out | grep -qx 7 && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: every trick is 'not found': $(cat out)"; }
"$demon" -e "$tricks" >out 2>&1
grep -q "^global	hunter2$" out && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: without --safe, package.path reaches the file: $(cat out)"; }

# Nor through a symbolic link: require opens only a regular file whose real
# path, after every link, lies inside the script's folder.  Before, each of
# these ran or quoted the file elsewhere, and the FIFO blocked require for
# ever (expect's 20 s are a hang guard only).
printf 'one two three\n' >elsewhere/priv.lua
ln -s "$tmp/elsewhere" shared/out          # as `ln -s / root` would reach every file
ln -s ../elsewhere/secret.lua shared/linked.lua
ln -s "$tmp/elsewhere/priv.lua" shared/leak.lua
ln -s /dev/zero shared/zero.lua
mkfifo shared/fifo.lua
mkdir shared/folder.lua
printf 'return { where = "inside" }\n' >shared/inside.lua
ln -s inside.lua shared/alias.lua
links='for _, name in ipairs { "out.secret", "linked", "leak", "zero",
                            "fifo", "folder", "alias" } do
         local ok, got = pcall(require, name)
         print(name, ok, type(got) == "table" and got.where or got)
       end
       print("global", secret)'
printf '%s\n' "$links" >shared/links.lua
expect "require follows no link out of the folder" 0 "^global	nil$" --safe shared/links.lua
grep -q "hunter2\|one two" out err &&
  { failed=$((failed + 1)); echo "FAIL: a file elsewhere ran or was quoted: $(cat out err)"; }
grep -c "	false	module '.*' not found" out | grep -qx 6 && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: every link out, the FIFO and the folder are 'not found': $(cat out)"; }
grep -q "'shared/fifo.lua' is not a regular file (demon --safe reads no FIFO, device or folder)" out &&
  grep -q "'shared/folder.lua' is not a regular file" out &&
  grep -q "no file 'shared/linked.lua' beside the script (demon --safe looks nowhere else, and follows no link out of the script's folder)" out &&
  grep -q "^alias	true	inside$" out && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: the messages, and a link inside the folder: $(cat out)"; }
if mknod shared/null.lua c 1 3 2>/dev/null; then    # as root (CI): a device inside the folder
  printf 'require "null"\n' >shared/usenull.lua
  expect "a device beside the script" 1 "'shared/null.lua' is not a regular file" --safe shared/usenull.lua
fi
ln -s shared through
expect "a script reached through a link to its folder" 0 "^alias	true	inside$" --safe through/links.lua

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
# every model of the engine runs in the sandbox: drag, rough disks and sides,
# impact-speed laws, vibrating plates
models='local s = demon.new { species = { { name = "a", count = 20 }, { name = "b", mass = 2, count = 20 } },
  packing = 0.05, roughness = 0.3, restitution = { { 0.9, { viscoelastic = 0.05 } },
  { { viscoelastic = 0.05 }, { threshold = 0.01, alpha = 0.8 } } }, drag = 0.001,
  walls = { bottom = { vibrating = { amplitude = 0.2, frequency = 1 } }, top = { sawtooth = 1, roughness = 0.5 } } }
s:run { collisions = 2000 }; print("models", s:overlaps(), s:walls().bottom.vibrating.amplitude)'
expect "the new models" 0 "^models	0	0.2$" --safe -e "$models"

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

finish safe
