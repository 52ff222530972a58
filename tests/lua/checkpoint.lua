-- SPDX-License-Identifier: GPL-3.0-or-later
-- checkpoint.lua — restarts are exact, seen from Lua.
--
-- The identity: running A then B equals running A, saving, loading and
-- running B, bit for bit.  "Equal" is the whole visible state written with
-- %a (every bit of every double): each particle's position, velocity and
-- species, every running total (time, counters, energies, impulses,
-- virial, kinetic integral, separator tallies) and the configuration.
-- Checked at several points: after a run, just after adding or removing
-- particles, after changing the restitution, the TC model, the walls or
-- the separators, under gravity, with periodic sides, with thermal walls
-- (with and without gravity), with the flux
-- tallies on (the joint tallies, crossings and partial pressures per
-- compartment and species are part of the state compared), and for a file loaded, run and saved again; and the random
-- generator's state, by adding particles after the restart.
--
-- Then sim:run's own checkpoints: a run that saves as it goes is the same
-- run as one that does not; a run that dies (an error in its callback)
-- and is resumed with resume = true ends in the same state as one that
-- never died, its callbacks called once each after the last checkpoint;
-- a crash between writing the run record and the checkpoint still
-- resumes; another run's checkpoint is refused by name.

local files = {}
local function tmpname()
  local f = os.tmpname()
  files[#files + 1] = f
  files[#files + 1] = f .. ".run"
  return f
end

local T = require "testlib"

-- The tallies per compartment and species: crossings each way, partial
-- pressures, and the joint flux tallies when kept.
local function tallies(sim)
  local t = {}
  for c = 1, #sim:counts() do
    for _, sp in ipairs(sim:species()) do
      t[#t + 1] = { sim:gate_crossings { compartment = c, species = sp.name } }
      t[#t + 1] = sim:partial_pressure { compartment = c, species = sp.name }
    end
    local ok, joint = pcall(sim.flux_joint, sim, { compartment = c })
    t[#t + 1] = ok and joint or "no joint tallies"
  end
  return t
end

local function state(sim)
  local s = { sim:particles(), sim:totals(), sim:species(), sim:walls(), sim:separators(),
              sim:restitution(), sim:tc(), sim:gravity(), sim:counts(), tallies(sim) }
  return T.text(s)
end

local function same(a, b, what)
  local sa, sb = state(a), state(b)
  if sa ~= sb then
    local i = 1
    while sa:sub(i, i) == sb:sub(i, i) do i = i + 1 end
    error(string.format("%s: the states differ from byte %d:\n  %s\n  %s", what, i,
                        sa:sub(math.max(1, i - 40), i + 80), sb:sub(math.max(1, i - 40), i + 80)), 2)
  end
end

local function mixture(extra)
  local c = {
    species = { { name = "heavy", mass = 3, count = 60 }, { name = "light", mass = 1, diameter = 0.8, count = 60 } },
    packing = 0.1, restitution = { { 0.9, 0.85 }, { 0.85, 0.8 } },
    walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 0.5 } },
    separators = { { x = 0.5, from = 0.3 } },
    seed = 11,
  }
  for k, v in pairs(extra or {}) do c[k] = v end
  return demon.new(c)
end

-- ** A then B == A, save, load, B ******************************************

-- change(sim) is the last thing A does before the save; B is a run.
local function restart(what, sim, change, b)
  change(sim)
  local path = tmpname()
  sim:save(path)
  local copy = demon.load(path)
  same(sim, copy, what .. ": the loaded state")
  sim:run(b)
  copy:run(b)
  same(sim, copy, what .. ": after running on")
  -- the random generator was saved too: adding draws the same particles
  sim:add { species = "light", count = 3 }
  copy:add { species = "light", count = 3 }
  same(sim, copy, what .. ": after adding with the random generator")
  -- and once more, from a file written by a loaded sim
  copy:save(path)
  local again = demon.load(path)
  sim:run { collisions = 300 }
  again:run { collisions = 300 }
  same(sim, again, what .. ": after a second restart")
end

local nothing = function() end
local sim = mixture()
sim:run { per_particle = 20 }
restart("after a run", sim, nothing, { per_particle = 20 })
restart("just after adding", sim, function(s) s:add { species = "light", count = 7, compartment = 2 } end,
        { collisions = 2000 })
restart("just after removing", sim, function(s) s:remove { species = "heavy", count = 5 } end,
        { collisions = 2000 })
restart("just after changing alpha", sim, function(s) s:set { restitution = 0.5 } end,
        { collisions = 2000 })
restart("just after setting tc", sim, function(s) s:set { tc = 1e-3 } end, { collisions = 2000 })
restart("just after changing walls and separators", sim, function(s)
  s:set { walls = { top = "elastic" }, separators = {} }
end, { collisions = 2000 })
restart("mid-way in time", sim, function(s) s:run { time = 0.37 } end, { time = 1.25 })
restart("with the flux tallies", sim, function(s) s:set { flux = true } end, { collisions = 2000 })
restart("the joint tallies and partial pressures under gravity",
        mixture { flux = true, gravity = 0.05, separators = { { x = 0.5, from = 0.2 } } },
        function(s) s:run { collisions = 3000 } end, { time = 3 })
restart("under gravity", mixture { gravity = 0.05, separators = {} }, function(s) s:run { collisions = 900 } end,
        { time = 3 })
restart("periodic sides", mixture { walls = { left = "periodic", right = "periodic" }, separators = {} },
        function(s) s:run { collisions = 900 } end, { collisions = 3000 })
restart("a fresh sim", mixture(), nothing, { collisions = 1500 })
-- thermal walls draw from the generator at every hit; their temperatures
-- and the energy each side gave are part of the state
restart("thermal walls", mixture { walls = { bottom = { thermal = 1.3 }, top = { thermal = 0.45 },
                                             left = { thermal = 0.7 } } },
        function(s) s:run { collisions = 900 } end, { collisions = 3000 })
restart("a thermal floor under gravity", mixture { gravity = 0.05, walls = { bottom = { thermal = 1.3 } } },
        function(s) s:run { collisions = 900 } end, { time = 3 })
do                                   -- sim:walls() is the form demon.new takes
  local s = mixture { walls = { bottom = { thermal = 1.3 }, top = { sawtooth = 0.5 } } }
  local w = s:walls()
  assert(w.bottom.thermal == 1.3 and w.bottom.sawtooth == nil and w.top.sawtooth == 0.5, "sim:walls()")
  s:set { walls = w }
  same(s, mixture { walls = w }, "walls = sim:walls() round-trips")
end

-- ** sim:run's checkpoints *************************************************

local run = { collisions = 20000, every = 1000 }

-- Saving as it goes changes nothing.
do
  local plain, saving = mixture(), mixture()
  local calls = 0
  plain:run { collisions = run.collisions, every = run.every, call = function() end }
  local path = tmpname()
  saving:run { collisions = run.collisions, every = run.every, call = function() calls = calls + 1 end,
               checkpoint = path, checkpoint_every = 3000 }
  same(plain, saving, "a run that saves as it goes")
  assert(calls == 20, "20 callbacks, got " .. calls)
  same(saving, demon.load(path), "the checkpoint at the end of the run")
end

-- A run that dies after its 13th callback, resumed.
local function dying_run(path, calls, die_at, resume)
  local sim = mixture()
  local ok, err = pcall(sim.run, sim, {
    collisions = run.collisions, every = run.every, checkpoint = path, checkpoint_every = 4000,
    resume = resume,
    call = function(s)
      calls[#calls + 1] = s:collisions()
      if #calls == die_at then error("dies here") end
    end })
  return sim, ok, err
end

do
  local whole = mixture()
  whole:run { collisions = run.collisions, every = run.every, call = function() end }
  local path = tmpname()
  local calls = {}
  local _, ok, err = dying_run(path, calls, 13)
  assert(not ok and err:match("dies here"), "the run died: " .. tostring(err))
  local first = #calls
  local resumed = dying_run(path, calls, -1, true)
  same(whole, resumed, "a run resumed from its checkpoint")
  -- the last checkpoint before the 13th callback was at 12000 collisions:
  -- the callbacks from there on are called again, each once
  assert(first == 13 and #calls == 13 + 8, "callbacks: " .. #calls)
  for i = 14, #calls do assert(calls[i] == (i - 14 + 13) * 1000, "callback " .. i .. " at " .. calls[i]) end
  -- and a finished run resumed does nothing more
  local n = #calls
  local done = dying_run(path, calls, -1, true)
  same(whole, done, "a finished run resumed")
  assert(#calls == n, "a finished run calls nothing")
end

-- A crash between the record and the checkpoint: the record names the
-- checkpoint about to be written; the one on disk is its "previous".  Made
-- by hand: the checkpoint saved at 8000 collisions with the record written
-- for the save at 12000.
do
  local function cp(from, to)
    local f = assert(io.open(from, "rb"))
    local data = f:read("a")
    f:close()
    f = assert(io.open(to, "wb"))
    f:write(data)
    f:close()
  end
  local path, at8000, record12000 = tmpname(), tmpname(), tmpname()
  local sim = mixture()
  local ok = pcall(sim.run, sim, {
    collisions = run.collisions, every = run.every, checkpoint = path, checkpoint_every = 4000,
    call = function(s)
      if s:collisions() == 10000 then cp(path, at8000) end
      if s:collisions() == 13000 then
        cp(path .. ".run", record12000)
        error("stop")
      end
    end })
  assert(not ok)
  cp(at8000, path)
  cp(record12000, path .. ".run")
  local calls = {}
  local resumed = mixture()
  resumed:run { collisions = run.collisions, every = run.every, checkpoint = path, checkpoint_every = 4000,
                resume = true, call = function(s) calls[#calls + 1] = s:collisions() end }
  local whole = mixture()
  whole:run { collisions = run.collisions, every = run.every, call = function() end }
  same(whole, resumed, "resumed from the previous checkpoint of the record")
  assert(#calls == 12 and calls[1] == 9000, "callbacks after 8000: " .. #calls .. ", first " .. calls[1])
  -- a checkpoint that matches neither: refused by name
  cp(at8000, path)
  local f = assert(io.open(path .. ".run", "rb"))
  local text = f:read("a"):gsub("previous %x+", "previous 0123456789abcdef")
  f:close()
  f = assert(io.open(path .. ".run", "wb"))
  f:write(text)
  f:close()
  local again = mixture()
  local err
  ok, err = pcall(again.run, again, { collisions = run.collisions, every = run.every, checkpoint = path,
                                      checkpoint_every = 4000, resume = true, call = function() end })
  assert(not ok and err:find(path, 1, true) and err:match("does not match its record"), tostring(err))
end

-- Another run's checkpoint is refused, naming the file.
do
  local path = tmpname()
  mixture():run { collisions = 3000, checkpoint = path }
  local other = mixture { seed = 12 }
  local ok, err = pcall(other.run, other, { collisions = 3000, checkpoint = path, resume = true })
  assert(not ok and err:find(path, 1, true) and err:match("belongs to another run")
         and err:match("another state"), "another seed: " .. tostring(err))
  local longer = mixture()
  ok, err = pcall(longer.run, longer, { collisions = 4000, checkpoint = path, resume = true })
  assert(not ok and err:match("belongs to another run") and err:match("runs for 3000"),
         "another length: " .. tostring(err))
  ok, err = pcall(longer.run, longer, { collisions = 4000, resume = true })
  assert(not ok and err:match("resume needs checkpoint"), tostring(err))
  ok, err = pcall(longer.run, longer, { collisions = 4000, checkpoint_every = 10 })
  assert(not ok and err:match("checkpoint_every needs checkpoint"), tostring(err))
  ok, err = pcall(longer.run, longer, { collisions = 4000, checkpoint = "" })
  assert(not ok and err:match("checkpoint: expected a file name"), tostring(err))
  -- a checkpoint that cannot be written fails at once, before running
  local c0 = longer:collisions()
  ok, err = pcall(longer.run, longer, { collisions = 4000, checkpoint = path .. ".no/such/dir/x.demon" })
  assert(not ok and err:match("sim:run: checkpoint: cannot write .*no/such/dir/x.demon.run"), tostring(err))
  assert(longer:collisions() == c0, "nothing ran")
end

for _, f in ipairs(files) do os.remove(f) end
print("checkpoint: all restarts exact")
