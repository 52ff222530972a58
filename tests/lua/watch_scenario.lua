-- SPDX-License-Identifier: GPL-3.0-or-later
-- watch_scenario.lua — lua/watch.lua, the scenario's side of `demon watch`:
-- the seed hook gives demon.new the seed asked for without touching the
-- script's table, and says which seed was used; watch.scenario accepts what
-- docs/watch.md allows (sorted keys, labels defaulting to the help's first
-- word) and refuses everything else with the field named.
-- Run as `demon watch_scenario.lua`; any failed assert is a failure.

local watch = require "demon.watch"

local test = require "testlib"
local eq = test.eq

-- ** The seed hook, on a stand-in demon whose new returns its table ******

local fake = { new = function(t) return t end }
local seen = watch.hook_seed(fake, 42)
local asked = { seed = 7, packing = 0.1 }
local got = fake.new(asked)
eq(got.seed, 42, "an override replaces the script's seed")
eq(got.packing, 0.1, "and keeps the rest")
eq(asked.seed, 7, "the script's own table is left as it was")
eq(seen.used, 42, "the seed used is reported")

fake = { new = function(t) return t end }
seen = watch.hook_seed(fake, nil)
fake.new({ seed = 9 })
eq(seen.used, 9, "without an override, the script's seed")
fake.new({})
eq(seen.used, 1, "and without one, demon.new's default (1)")

-- ** What a script may return *******************************************

local SIM = setmetatable({}, { __name = "sim stand-in" })
local function is_sim(v) return v == SIM end
local own = { chars = " .+=-aAh[]<>rRsvnm?q\f", written = "space . + = - a A ...", max = 3 }
local function scenario(v) return watch.scenario(v, own, is_sim) end

local s = scenario(SIM)
eq(s.sim, SIM, "a bare sim is a scenario")
eq(#s.keys, 0, "without keys")

s = scenario { sim = SIM, title = "T", caption = "C", keys = {
  z = { help = "zoom in, slowly", fn = print },
  b = { help = "", fn = print, label = "Bee" },
  c = print,
} }
eq(s.title, "T", "title")
eq(s.caption, "C", "caption")
eq(#s.keys, 3, "three keys")
eq(s.keys[1].char .. s.keys[2].char .. s.keys[3].char, "bcz", "sorted by character")
eq(s.keys[1].label, "Bee", "a label given is kept")
eq(s.keys[2].help, "the scenario's key c", "a bare function gets a help")
eq(s.keys[2].label, "c", "and its character as label")
eq(s.keys[3].label, "Zoom", "the default label: the help's first word, capitalised")
eq(s.keys[3].fn, print, "the function is the scenario's")

local function refused(v, words)
  local err = test.fails_plain(words, scenario, v)
  test.check(err == nil or err:sub(1, 7) == "watch: ", "the error starts with 'watch: ', got %s", err)
end

refused(nil, "the script returned nothing")
refused(3, "the script returned number")
refused({ sim = SIM, colour = 1 }, "unknown key 'colour' (expected sim, title, caption, keys)")
refused({ title = "no sim" }, "needs sim = a demon.sim (an open one), got nil")
refused({ sim = SIM, title = 5 }, "the script's table.title: expected a string")
refused({ sim = SIM, caption = {} }, "the script's table.caption: expected a string")
refused({ sim = SIM, keys = 5 }, "keys: expected a table")
refused({ sim = SIM, keys = { ab = print } }, "each key must be a single character, got 'ab'")
refused({ sim = SIM, keys = { [1] = print } }, "each key must be a single character, got 'number'")
refused({ sim = SIM, keys = { v = print } }, "keys['v']: that key is one of watch's own (space . + = - a A ...)")
refused({ sim = SIM, keys = { [" "] = print } }, "keys[' ']: that key is one of watch's own")
refused({ sim = SIM, keys = { ["\t"] = print } }, "one of watch's own")
refused({ sim = SIM, keys = { i = 5 } }, "keys['i']: expected a function or a table")
refused({ sim = SIM, keys = { i = { fn = print, colour = 1 } } }, "keys['i']: unknown key 'colour' (expected help, fn, label)")
refused({ sim = SIM, keys = { i = { help = "no fn" } } }, "keys['i'].fn: expected a function")
refused({ sim = SIM, keys = { i = { fn = print, help = 1 } } }, "keys['i'].help: expected a string")
refused({ sim = SIM, keys = { i = { fn = print, label = 1 } } }, "keys['i'].label: expected a string")
refused({ sim = SIM, keys = { b = print, c = print, d = print, e = print } }, "keys: at most 3 keys")

test.done()
