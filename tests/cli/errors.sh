# SPDX-License-Identifier: GPL-3.0-or-later
# errors.sh — every kind of bad input is refused with the right exit status
# and a message that names the key and what was expected.
# Usage: bash errors.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# expect NAME STATUS PATTERN ARGS...: run demon ARGS; the exit status must
# be STATUS and stderr must match the extended regular expression PATTERN.
expect() { expect_run err 20 "$@"; }

# lua NAME PATTERN CODE: CODE must fail (exit 1) with PATTERN in stderr.
# CODE can use ok{...} (a valid configuration with the keys given replaced)
# and S, a small sim with two species and a separator.
prelude='
local function ok(t)
  local c = { species = { { name = "a", count = 4 }, { name = "b", mass = 2, count = 4 } },
              packing = 0.05, seed = 1 }
  for k, v in pairs(t or {}) do c[k] = v end
  return c
end
local S = demon.new(ok { separators = { { x = 0.5 } } })
'
lua() {
  expect "$1" 1 "$2" -e "$prelude $3"
}

# ** demon.new: unknown keys, at every level ********************************
lua "unknown key" "demon.new: unknown key 'pakcing' \(did you mean 'packing'\?\)" \
  'demon.new { species = { { name = "a", count = 4 } }, pakcing = 0.1 }'
lua "unknown key in a species" "species\[2\]: unknown key 'mas'" \
  'demon.new(ok { species = { { name = "a" }, { name = "b", mas = 2 } } })'
lua "unknown key in walls" "walls: unknown key 'lfet'" \
  'demon.new(ok { walls = { lfet = "elastic" } })'
lua "unknown key in a wall" "walls.top: unknown key 'sawtoth'" \
  'demon.new(ok { walls = { top = { sawtoth = 1 } } })'
lua "unknown key in a separator" "separators\[1\]: unknown key 'form'" \
  'demon.new(ok { separators = { { x = 0.5, form = 0.1 } } })'
lua "list entry where keys go" "demon.new: unexpected entry \[1\]" \
  'demon.new { { name = "a", count = 4 } }'

# ** demon.new: types and ranges ********************************************
lua "not a table" "demon.new: expected a configuration table" 'demon.new(3)'
lua "wrong type" "species\[2\]\.mass: expected a number > 0, got string" \
  'demon.new(ok { species = { { name = "a" }, { name = "b", mass = "3" } } })'
lua "mass = 0" "species\[1\]\.mass: expected a number > 0, got 0" \
  'demon.new(ok { species = { { name = "a", mass = 0 } } })'
lua "mass < 0" "species\[1\]\.mass: expected a number > 0, got -1" \
  'demon.new(ok { species = { { name = "a", mass = -1 } } })'
lua "mass NaN" "species\[1\]\.mass: expected a number > 0, got nan" \
  'demon.new(ok { species = { { name = "a", mass = 0/0 } } })'
lua "diameter <= 0" "species\[1\]\.diameter: expected a number > 0, got -0.5" \
  'demon.new(ok { species = { { name = "a", diameter = -0.5 } } })'
lua "count not an integer" "species\[1\]\.count: expected an integer >= 0, got 2.5" \
  'demon.new(ok { species = { { name = "a", count = 2.5 } } })'
lua "count < 0" "species\[1\]\.count: expected an integer >= 0, got -3" \
  'demon.new(ok { species = { { name = "a", count = -3 } } })'
lua "no name" "species\[1\]\.name: expected a name" \
  'demon.new(ok { species = { { count = 3 } } })'
lua "empty name" "species\[1\]\.name: expected a name of 1 to 31 bytes" \
  'demon.new(ok { species = { { name = "" } } })'
lua "long name" "species\[1\]\.name: expected a name of 1 to 31 bytes" \
  'demon.new(ok { species = { { name = string.rep("x", 32) } } })'
lua "duplicate name" "species\[2\]\.name: 'a' is already the name of species\[1\]" \
  'demon.new(ok { species = { { name = "a" }, { name = "a" } } })'
lua "reserved name" "species\[1\]\.name: 'total' is reserved" \
  'demon.new(ok { species = { { name = "total" } } })'
lua "no species" "demon.new: species is missing" 'demon.new { packing = 0.1 }'
lua "empty species" "species: expected at least one species" 'demon.new(ok { species = {} })'
lua "species not a list" "species: expected a list of species tables, got a table with key 'name'" \
  'demon.new(ok { species = { name = "a" } })'
lua "temperature inf" "demon.new: temperature: expected a number >= 0, got inf" \
  'demon.new(ok { temperature = math.huge })'
lua "seed negative" "demon.new: seed: expected an integer >= 0, got -1" 'demon.new(ok { seed = -1 })'
lua "tc negative" "demon.new: tc: expected a number >= 0, got -1" 'demon.new(ok { tc = -1 })'
lua "cell_size 0" "demon.new: cell_size: expected a number > 0, got 0" 'demon.new(ok { cell_size = 0 })'

# ** restitution ************************************************************
lua "alpha > 1" "restitution: expected a number in \[0, 1\], got 1.5" \
  'demon.new(ok { restitution = 1.5 })'
lua "alpha < 0" "restitution: expected a number in \[0, 1\], got -0.1" \
  'demon.new(ok { restitution = -0.1 })'
lua "matrix entry > 1" "restitution\[1\]\[2\]: expected a number in \[0, 1\], got 1.2" \
  'demon.new(ok { restitution = { { 1, 1.2 }, { 1.2, 1 } } })'
lua "non-symmetric matrix" "restitution: expected a symmetric matrix, but \[1\]\[2\] = 0.8 and \[2\]\[1\] = 0.7" \
  'demon.new(ok { restitution = { { 1, 0.8 }, { 0.7, 1 } } })'
lua "matrix of the wrong size" "restitution: expected 2 rows \(one per species\), got 1" \
  'demon.new(ok { restitution = { { 1 } } })'
lua "matrix row of the wrong size" "restitution\[2\]: expected 2 numbers or laws \(one per species\), got 3" \
  'demon.new(ok { restitution = { { 1, 1 }, { 1, 1, 1 } } })'
lua "restitution string" "restitution: expected a number in \[0, 1\], a law \{ threshold = v_c, alpha = a \} or \{ viscoelastic = beta \} or a symmetric 2x2 matrix of them, got string" \
  'demon.new(ok { restitution = "high" })'

# ** restitution laws (issue 25, item 3) *************************************
law='a law \{ threshold = v_c, alpha = a \} or \{ viscoelastic = beta \}'
lua "law: unknown key" "demon.new: restitution: unknown key 'treshold' \(did you mean 'threshold'\?\)" \
  'demon.new(ok { restitution = { treshold = 0.1, alpha = 0.5 } })'
lua "law: threshold < 0" "demon.new: restitution.threshold: expected a speed >= 0: -1 is outside" \
  'demon.new(ok { restitution = { threshold = -1, alpha = 0.5 } })'
lua "law: threshold inf" "demon.new: restitution.threshold: expected a finite number, got inf" \
  'demon.new(ok { restitution = { threshold = math.huge, alpha = 0.5 } })'
lua "law: threshold a string" "demon.new: restitution.threshold: expected a finite number, got string" \
  'demon.new(ok { restitution = { threshold = "slow", alpha = 0.5 } })'
lua "law: alpha > 1" "demon.new: restitution.alpha: expected a number in \[0, 1\], got 1.5" \
  'demon.new(ok { restitution = { threshold = 0.1, alpha = 1.5 } })'
lua "law: no alpha" "demon.new: restitution: a threshold law needs alpha too: expected $law" \
  'demon.new(ok { restitution = { threshold = 0.1 } })'
lua "law: alpha alone" "demon.new: restitution: alpha goes with threshold \(a number alone is the constant law\)" \
  'demon.new(ok { restitution = { alpha = 0.5 } })'
lua "law: empty" "demon.new: restitution: an empty law: expected $law" 'demon.new(ok { restitution = {} })'
lua "law: viscoelastic 0" "demon.new: restitution.viscoelastic: expected a constant > 0: 0 is outside" \
  'demon.new(ok { restitution = { viscoelastic = 0 } })'
lua "law: viscoelastic NaN" "demon.new: restitution.viscoelastic: expected a finite number, got nan" \
  'demon.new(ok { restitution = { viscoelastic = 0/0 } })'
lua "law: viscoelastic with alpha" "demon.new: restitution: viscoelastic goes alone: expected $law" \
  'demon.new(ok { restitution = { viscoelastic = 0.1, alpha = 0.5 } })'
lua "law: matrix entry" "demon.new: restitution\[1\]\[2\]\.alpha: expected a number in \[0, 1\], got 2" \
  'demon.new(ok { restitution = { { 1, { threshold = 0.1, alpha = 2 } }, { { threshold = 0.1, alpha = 2 }, 1 } } })'
lua "law: matrix entry of the wrong type" "demon.new: restitution\[2\]\[1\]: expected a number in \[0, 1\] or $law, got boolean" \
  'demon.new(ok { restitution = { { 1, 1 }, { true, 1 } } })'
lua "law: matrix not symmetric" "demon.new: restitution: expected a symmetric matrix, but \[1\]\[2\] and \[2\]\[1\] are different laws" \
  'demon.new(ok { restitution = { { 1, { viscoelastic = 0.1 } }, { { viscoelastic = 0.2 }, 1 } } })'
lua "law: sim:set" "sim:set: restitution\.alpha: expected a number in \[0, 1\], got -1" \
  'S:set { restitution = { threshold = 0.1, alpha = -1 } }'
lua "law: sim:set, a key" "sim:set: restitution\[1\]\[1\]: unknown key 'viscoelastc'" \
  'S:set { restitution = { { { viscoelastc = 1 }, 1 }, { 1, 1 } } }'
lua "law: sim:restitution(speed < 0)" "sim:restitution: expected a number >= 0, got -1" 'S:restitution(-1)'

# ** the box ****************************************************************
lua "packing >= 0.9" "demon.new: packing: expected a number in \(0, 0.9\), got 0.95" \
  'demon.new(ok { packing = 0.95 })'
lua "packing <= 0" "demon.new: packing: expected a number in \(0, 0.9\), got 0" \
  'demon.new(ok { packing = 0 })'
lua "aspect <= 0" "demon.new: aspect: expected a number > 0, got -1" 'demon.new(ok { aspect = -1 })'
lua "packing and width" "give either packing \(and aspect\) or width and height, not both" \
  'demon.new(ok { width = 10, height = 10 })'
lua "no box" "the box is missing" \
  'demon.new { species = { { name = "a", count = 2 } } }'
lua "width alone" "width and height go together \(got only width\)" \
  'demon.new { species = { { name = "a", count = 2 } }, width = 10 }'
lua "aspect with width" "aspect goes with packing" \
  'demon.new { species = { { name = "a", count = 2 } }, width = 10, height = 10, aspect = 2 }'
lua "packing without particles" "packing: there are no particles" \
  'demon.new { species = { { name = "a" } }, packing = 0.1 }'
lua "too many particles for the box" "demon.new: " \
  'demon.new { species = { { name = "a", count = 1000 } }, width = 5, height = 5 }'

# ** walls and separators ***************************************************
lua "periodic on one side" "walls: left is periodic, so right must be too" \
  'demon.new(ok { walls = { left = "periodic" } })'
lua "periodic on the other side" "walls: top is periodic, so bottom must be too" \
  'demon.new(ok { walls = { top = "periodic" } })'
lua "unknown wall kind" "walls.top: expected \"elastic\", \"periodic\", \{ sawtooth = v0 \}, \{ thermal = T \} or \{ vibrating = \{ ... \} \}, got string 'sticky'" \
  'demon.new(ok { walls = { top = "sticky" } })'
lua "negative saw-tooth" "walls.bottom.sawtooth: expected a number >= 0, got -1" \
  'demon.new(ok { walls = { bottom = { sawtooth = -1 } } })'
lua "negative thermal wall" "walls.bottom.thermal: expected a number > 0, got -1" \
  'demon.new(ok { walls = { bottom = { thermal = -1 } } })'
lua "zero thermal wall" "walls.left.thermal: expected a number > 0, got 0" \
  'demon.new(ok { walls = { left = { thermal = 0 } } })'
lua "thermal wall not a number" "walls.top.thermal: expected a number > 0, got string 'hot'" \
  'demon.new(ok { walls = { top = { thermal = "hot" } } })'
lua "thermal wall not finite" "walls.right.thermal: expected a number > 0, got inf" \
  'demon.new(ok { walls = { right = { thermal = math.huge } } })'
lua "thermal and saw-tooth" "walls.bottom: give either sawtooth = v0 or thermal = T, not both" \
  'demon.new(ok { walls = { bottom = { thermal = 1, sawtooth = 1 } } })'
lua "empty wall table" "walls.bottom: expected \{ sawtooth = v0 \}, \{ thermal = T \} or \{ vibrating = \{ amplitude = A, frequency = f \} \}, got an empty table" \
  'demon.new(ok { walls = { bottom = {} } })'
lua "unknown key beside thermal" "walls.top: unknown key 'temperature'" \
  'demon.new(ok { walls = { top = { temperature = 1 } } })'
lua "bad thermal wall in set" "sim:set: walls.bottom.thermal: expected a number > 0, got -2" \
  'S:set { walls = { bottom = { thermal = -2 } } }'
lua "separator outside the box" "separators\[1\]\.x: expected a number in \(0, 1\), got 1.5" \
  'demon.new(ok { separators = { { x = 1.5 } } })'
lua "separator on the wall" "separators\[1\]\.x: expected a number in \(0, 1\), got 0" \
  'demon.new(ok { separators = { { x = 0 } } })'
lua "separator above the box" "separators\[2\]\.to: expected a number in \(0, 1\], got 1.2" \
  'demon.new(ok { separators = { { x = 0.3 }, { x = 0.5, to = 1.2 } } })'
lua "separator upside down" "separators\[1\]: from \(0.6\) must be below to \(0.4\)" \
  'demon.new(ok { separators = { { x = 0.5, from = 0.6, to = 0.4 } } })'
lua "separator without x" "separators\[1\]: x is missing" \
  'demon.new(ok { separators = { { from = 0.5 } } })'
lua "separators not a list" "separators: expected a list of separators" \
  'demon.new(ok { separators = { x = 0.5 } })'

# ** methods: species, compartments, keys ***********************************
lua "unknown species in add" "sim:add: species: no species named 'c' \(the species are 'a', 'b'\)" \
  'S:add { species = "c", count = 1 }'
lua "unknown species in remove" "sim:remove: species: no species named 'c'" \
  'S:remove { species = "c", count = 1 }'
lua "unknown species in temperature" "sim:temperature: species: no species named 'c'" \
  'S:temperature { species = "c" }'
lua "compartment out of range" "sim:temperature: compartment: expected an integer in \[1, 2\], got 3" \
  'S:temperature { compartment = 3 }'
lua "unknown key in add" "sim:add: unknown key 'cuont' \(did you mean 'count'\?\)" \
  'S:add { species = "a", cuont = 1 }'
lua "add without count" "sim:add: count is missing" 'S:add { species = "a" }'
lua "add without species" "sim:add: species is missing" 'S:add { count = 1 }'
lua "add a negative count" "sim:add: count: expected an integer >= 0, got -1" 'S:add { species = "a", count = -1 }'
lua "add too many" "sim:add: count must be between 0 and [0-9]+" 'S:add { species = "a", count = 2^40 }'
lua "unknown key in remove" "sim:remove: unknown key 'compartement'" 'S:remove { compartement = 1 }'
lua "unknown key in temperature" "sim:temperature: unknown key 'specie'" 'S:temperature { specie = "a" }'
lua "unknown key in set" "sim:set: unknown key 'restitusion' \(did you mean 'restitution'\?\)" \
  'S:set { restitusion = 0.5 }'
lua "bad restitution in set" "sim:set: restitution: expected a number in \[0, 1\], got 2" \
  'S:set { restitution = 2 }'
lua "periodic one side in set" "sim:set: walls: right is periodic, so left must be too" \
  'S:set { walls = { right = "periodic" } }'
lua "separator outside in set" "sim:set: separators\[1\]\.x: expected a number in \(0, 1\), got -0.5" \
  'S:set { separators = { { x = -0.5 } } }'
lua "separator cutting particles" "sim:set: separators: the new walls? would cut through [0-9]+ particles?" \
  'local s = demon.new { species = { { name = "a", count = 300 } }, packing = 0.4, seed = 3 }
   local ok, err = pcall(s.set, s, { separators = { { x = 0.5 } } })
   assert(#s:separators() == 0, "a refused set changes nothing")
   error(err, 0)'
lua "load a file that is not there" "demon.load: .*no-such-file" 'demon.load("/nonexistent/no-such-file")'
lua "save without a path" "sim:save: expected a file name \(a string\), got no value" 'S:save()'
lua "asymmetry without a separator" "sim:asymmetry: needs exactly 2 compartments" \
  'demon.new(ok {}):asymmetry()'
lua "compartment_of outside" "sim:compartment_of: x: expected a number in \[0, 1\], got 2" \
  'S:compartment_of(2)'
lua "method called with a dot" "sim:run: expected a demon.sim as self, got table \(call methods with a colon: sim:run" \
  'S.run { time = 1 }'
lua "closed sim" "sim:count: attempt to use a closed demon.sim" 'S:close(); S:count()'

# ** run ********************************************************************
lua "run without amount" "sim:run: give one of per_particle, collisions or time" 'S:run {}'
lua "run with two amounts" "sim:run: give only one of per_particle, collisions or time, not per_particle and time" \
  'S:run { per_particle = 1, time = 1 }'
lua "unknown key in run" "sim:run: unknown key 'per_particel' \(did you mean 'per_particle'\?\)" \
  'S:run { per_particel = 1 }'
lua "run not a table" "sim:run: expected a table like \{ per_particle = 100 \}, got 100" 'S:run(100)'
lua "negative per_particle" "sim:run: per_particle: expected a number >= 0, got -1" \
  'S:run { per_particle = -1 }'
lua "fractional collisions" "sim:run: collisions: expected an integer in \[0, " \
  'S:run { collisions = 1.5 }'
lua "infinite time" "sim:run: time: expected a number >= 0, got inf" 'S:run { time = math.huge }'
lua "every without call" "sim:run: every needs call" 'S:run { time = 1, every = 0.1 }'
lua "call without every" "sim:run: call needs every" 'S:run { time = 1, call = print }'
lua "call not a function" "sim:run: call: expected a function" \
  'S:run { time = 1, every = 0.5, call = "print" }'
lua "every = 0" "sim:run: every: expected a number > 0, got 0" \
  'S:run { time = 1, every = 0, call = print }'
lua "collisions with one particle" "sim:run: collisions: collisions need at least 2 particles" \
  'demon.new { species = { { name = "a", count = 1 } }, width = 5, height = 5 }:run { collisions = 5 }'
lua "error inside call" "\(command line\):[0-9]+: inside call" \
  'S:run { time = 1, every = 0.5, call = function() error("inside call") end }'
expect "error inside call has a traceback" 1 "in function <\(command line\):" \
  -e 'local S = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
      S:run { time = 1, every = 0.5, call = function() error("inside call") end }'

# ** scripts and the command line *******************************************
printf 'local x = 1\nlocal y = = 2\n' >"$tmp/syntax.lua"
expect "syntax error" 1 "^demon: .*syntax\.lua:2:" "$tmp/syntax.lua"
printf 'local x = 1\n\nerror("boom")\n' >"$tmp/runtime.lua"
expect "runtime error names file:line" 1 "^demon: .*runtime\.lua:3: boom" "$tmp/runtime.lua"
expect "runtime error has a traceback" 1 "stack traceback" "$tmp/runtime.lua"
printf 'demon.new { species = { { name = "a", count = 4 } }, pakcing = 0.1 }\n' >"$tmp/key.lua"
expect "binding error names the script line" 1 "key\.lua:1: demon\.new: unknown key 'pakcing'" "$tmp/key.lua"
expect "missing script" 1 "cannot open .*no-such-script\.lua" "$tmp/no-such-script.lua"
expect "no arguments" 2 "usage: demon"
expect "unknown option" 2 "unknown option '-x'" -x
expect "unknown long option" 2 "unknown option '--frobnicate'" --frobnicate
expect "-e without code" 2 "'-e' needs an argument" -e
expect "error object not a string" 1 "error object is a table value" -e 'error({})'

finish errors
