-- SPDX-License-Identifier: GPL-3.0-or-later
-- api_changes.lua — sim:set, sim:add and sim:remove at their edges, and
-- sim:run when call(sim) changes or runs the sim between chunks.
-- A refused change must leave the sim exactly as it was.

local test = require "testlib"
local eq, fails = test.eq, test.fails

local function dense(seed)
  return demon.new {
    species = { { name = "a", count = 300 }, { name = "b", mass = 2, count = 10 } },
    packing = 0.4, seed = seed, restitution = 0.9,
  }
end

-- ** sim:set is all or nothing ********************************************

local s = dense(3)
fails("separators: the new walls? would cut through %d+ particles?",
      s.set, s, { walls = { bottom = { sawtooth = 2 } }, restitution = 0.5,
                  separators = { { x = 0.5 } } })
eq(s:walls().bottom, "elastic", "walls put back after the separators were refused")
eq(s:restitution()[1][1], 0.9, "restitution untouched after a refused set")
eq(#s:separators(), 0, "separators untouched after a refused set")
local t0 = s:time()
s:run { collisions = 100 }
assert(s:time() > t0, "the sim still runs after a refused set")
eq(s:overlaps(), 0, "no overlaps after a refused set")

-- A separator with a window that no disk is in the way of (at the very top).
s:set { separators = { { x = 0.5, from = 0.999, to = 1 } }, walls = { top = { sawtooth = 1 } },
        restitution = 0.8, tc = 0 }
eq(#s:separators(), 1, "set of all four at once")
eq(s:walls().top.sawtooth, 1, "set of all four: walls")
eq(s:restitution()[2][2], 0.8, "set of all four: restitution")

-- Periodic sides and separators: going from one to the other in one set.
local p = demon.new {
  species = { { name = "a", count = 20 } }, packing = 0.02,
  walls = { left = "periodic", right = "periodic", bottom = "periodic", top = "periodic" },
}
fails("periodic", p.set, p, { separators = { { x = 0.5 } } })
eq(#p:separators(), 0, "no separators with periodic bottom and top")

-- ** add and remove ********************************************************

local r = demon.new { species = { { name = "a", count = 20 }, { name = "b", count = 20 } },
                      packing = 0.05, separators = { { x = 0.5 } } }
eq(r:add { species = "a", count = 0 }, 0, "adding none is fine")
eq(r:remove { species = "b", count = 0 }, 0, "removing none is fine")
eq(r:remove { species = "b" }, 20, "remove without count removes them all")
eq(r:species()[2].count, 0, "species b is gone")
eq(r:remove { species = "b", count = 5 }, 0, "removing from nothing removes nothing")
local left = r:counts()[1].a
eq(r:remove { species = "a", compartment = 1, count = 1000 }, left, "remove at most what is there")
eq(r:counts()[1].total, 0, "compartment 1 emptied")
local e, eb = r:asymmetry()
eq(e, 0.5, "all on the right: eps = 1/2")
eq(eb.b, 0, "a species with no particles has eps = 0")
r:add { species = "b", count = 4, compartment = 1, temperature = 0 }
local T, _, _, n = r:temperature { species = "b" }
eq(n, 4, "four b added")
eq(T, 0, "added at temperature 0")
fails("compartment: expected an integer in %[1, 2%], got 0", r.add, r, { species = "a", count = 1, compartment = 0 })
fails("temperature: expected a number >= 0", r.add, r, { species = "a", count = 1, temperature = -1 })

-- ** run: call(sim) may run or change the sim ******************************

local q = demon.new { species = { { name = "a", count = 40 } }, packing = 0.05 }
local start = q:time()
local calls = 0
q:run { time = 2, every = 1, call = function(sim)
  calls = calls + 1
  if calls == 1 then sim:run { time = 0.25 } end   -- a nested run
  if calls == 1 then sim:add { count = 5 } end
end }
eq(calls, 2, "two chunks")
assert(math.abs(q:time() - (start + 2)) < 1e-9, "the run ends at its absolute target: " .. q:time() - start)
eq(q:count(), 45, "the add in call took effect")

-- An error in call goes through, and the sim is still usable afterwards.
local ok, err = pcall(q.run, q, { time = 1, every = 0.5, call = function() error("stop here") end })
assert(not ok and err:match("stop here"), "an error in call propagates: " .. tostring(err))
q:run { time = 0.1 }

-- Closing the sim inside call is an error, not a crash.
fails("call closed the sim", q.run, q, { time = 1, every = 0.5, call = function(sim) sim:close() end })
fails("closed", q.count, q)

-- ** Checkpoints: a loaded sim continues exactly as the original ***********

do
  local path = os.tmpname()
  local a = demon.new { species = { { name = "a", count = 30 }, { name = "b", mass = 2, count = 30 } },
                        packing = 0.05, restitution = 0.9, separators = { { x = 0.5, from = 0.3 } },
                        walls = { bottom = { sawtooth = 1 } }, seed = 11 }
  a:run { collisions = 200 }
  a:save(path)
  local b = demon.load(path)
  os.remove(path)
  eq(tostring(b), tostring(a), "the loaded sim looks the same")
  eq(b:species()[2].name, "b", "species names survive a checkpoint")
  a:run { collisions = 300 }
  b:run { collisions = 300 }
  eq(b:time(), a:time(), "same time after the same run")
  eq(b:energy(), a:energy(), "same energy after the same run")
  eq(b:counts()[1].a, a:counts()[1].a, "same counts after the same run")
  fails("demon.load: .*no%-such%-file", demon.load, "/nonexistent/no-such-file")
  fails("sim:save: expected a file name", a.save, a, 3)
end

-- ** Many sims, never closed: the collector keeps up with the engine's memory
for i = 1, 50 do
  demon.new { species = { { name = "a", count = 2000 } }, packing = 0.1, seed = i }
end

test.done()
